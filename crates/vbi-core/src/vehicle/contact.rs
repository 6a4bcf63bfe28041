//! The contact of a vehicle with the rail: the springs from vehicle points to a wheelset and the
//! wheelset itself.

/// Rail weights of a vertical spring: the wheelset point moves with the rail's vertical
/// displacement only.
pub const VERTICAL: [f64; 3] = [1.0, 0.0, 0.0];

/// A spring from a vehicle point `gᵀu` to a contact's wheelset.
///
/// The wheelset point is `rᵀw`, w = (z, y, φ) of the rail under the axle (vertical, lateral,
/// roll; `rail` = r). The planar models use [`VERTICAL`]; the spatial one
/// ([`crate::vehicle3d`]) e.g. (1, 0, ±d) for a vertical spring at ±d from the centreline.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSpring {
    /// Point as sparse combination of DOFs.
    pub g: Vec<(usize, f64)>,
    /// Stiffness (N/m).
    pub k: f64,
    /// Damping (N·s/m).
    pub c: f64,
    /// Weights of the rail's vertical, lateral and roll motion at the spring's wheelset end.
    pub rail: [f64; 3],
}

impl ContactSpring {
    /// A vertical spring (the planar models).
    pub fn vertical(g: Vec<(usize, f64)>, k: f64, c: f64) -> Self {
        Self { g, k, c, rail: VERTICAL }
    }
}

/// One wheel–rail contact (one axle).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Offset behind the first axle (m): xᵢ = x₁ − offset.
    pub offset: f64,
    /// Static axle load Qᵢ (N).
    pub static_load: f64,
    /// Wheelset (unsprung) mass (kg).
    pub wheel_mass: f64,
    /// Wheelset roll inertia about its centre (kg m²; zero in the planar models).
    pub roll_inertia: f64,
    /// Height H of the wheelset's centre above the rail (m; zero in the planar models): with the
    /// track's motion (z, y, φ) at rail level the centre moves laterally by `y + Hφ`.
    pub axle_height: f64,
    /// Suspension springs acting on this wheelset.
    pub springs: Vec<ContactSpring>,
}

impl Contact {
    /// A contact of a planar model (no roll inertia, no springs yet).
    pub fn vertical(offset: f64, static_load: f64, wheel_mass: f64) -> Self {
        Self { offset, static_load, wheel_mass, roll_inertia: 0.0, axle_height: 0.0, springs: vec![] }
    }

    /// The wheelset's inertia in the track's (z, y, φ): `Tᵀ diag(m, m, I) T` with T the map to
    /// its centre's (z, y + Hφ, φ), i.e. `[[m, 0, 0], [0, m, mH], [0, mH, I + mH²]]`.
    pub fn rail_mass(&self) -> [[f64; 3]; 3] {
        let (m, h) = (self.wheel_mass, self.axle_height);
        [[m, 0.0, 0.0], [0.0, m, m * h], [0.0, m * h, self.roll_inertia + m * h * h]]
    }
}
