//! The 27-DOF three-dimensional rail vehicle (seed §4.2, Fig. 4.2), derived from its energy.
//!
//! ## Axes, degrees of freedom
//! Right-handed, **x forward, y to the right, z down** (so vertical is positive downward, as in the
//! 2D models and the interface contract). Car body and two bogies: lateral y, vertical z, roll φ
//! (about x), pitch θ (about y), yaw ψ (about z) — 15 DOFs; four wheelsets: lateral, vertical, roll —
//! 12 DOFs; 27 in all. Displacements from the static equilibrium.
//!
//! ## Derivation (Lagrange)
//! A point at offset r = (a, b, h) from a body's centre of gravity (a forward, b right, h down)
//! moves by δ = ω × r with ω = (φ, θ, ψ) for small rotations:
//! `δy = y + aψ − hφ`, `δz = z + bφ − aθ` (δx is not a DOF: no longitudinal motion).
//! Every spring joins a point P of one body to a point Q of another along y or z; its elongation is
//! the linear form `e = gᵀq` with g = (row of δ at P) − (row of δ at Q), its energy `½k e²` and its
//! dissipation `½c ė²`. Lagrange's equations then give `M q̈ + C q̇ + K q = 0` with
//! `K = Σ k g gᵀ`, `C = Σ c g gᵀ` — symmetric positive semi-definite by construction, which is
//! why the seed's printed blocks (eq. 4.11–4.12, with typos) are not needed — and `M` diagonal
//! (masses and the principal inertias about the centres of gravity).
//!
//! Springs, per side s = ±1 (Table 8.1 gives per-side values):
//! * primary, between wheelset w (at a = ±l_b from its bogie's centre) and the bogie: vertical
//!   K_V, C_V and lateral K_H, C_H at (0, s·d₁, 0) on the wheelset (its centre, axle height) and at
//!   (±l_b, s·d₁, z_axle − z_bogie) on the bogie;
//! * secondary, between bogie j (at a = ±l_c from the body's centre) and the body: vertical
//!   K_VV, C_VV and lateral K_HH, C_HH at (0, s·d₂, z_sec − z_bogie) on the bogie and at
//!   (±l_c, s·d₂, z_sec − z_body) on the body.
//!
//! ## On the rail
//! The wheelsets follow the rails (seed eq. 8.5): their DOFs w are prescribed by the rail's lateral
//! displacement, vertical displacement and roll under the axle. Partitioning q = (u, w), u the 15
//! body DOFs: `M_uu ü + C_uu u̇ + K_uu u = −K_uw w − C_uw ẇ`, and the forces of the wheelset on the
//! rail (lateral, vertical, roll moment; z down) are
//! `F_w = F_static − M_ww ẅ − (K_wu u + K_ww w) − (C_wu u̇ + C_ww ẇ)`, F_static = the weight on the
//! wheelset (vertical only).
//!
//! ## Data (seed Table 8.1, per side; what is taken where it is suspect)
//! Table 8.1's values are per side (half of Table 7.2's per-axle/per-bogie values); its labels
//! mix "K_HH" (lateral secondary, given as "vertical") and "H_V" (= K_V). Taken as printed except:
//! the car's primary lateral stiffness K_H = 3750 N/m (it repeats the car's C_V) is replaced by the
//! locomotive's 82 821 N/m scaled by the vertical ratio, 82 821 · 404 370/896 100 = 37 373 N/m; the
//! locomotive bogie's pitch inertia I_y1 = 2059 kg m² (it repeats the wheelset mass) by the car's
//! 2504 kg m² scaled by the bogie masses, 2504 · 3896/2760 = 3535 kg m²; primary lateral damping
//! C_H = 0 as printed (no primary lateral dampers). Geometry is not in the table; taken for the
//! ETR500Y: wheel radius 0.45 m, bogie centre of gravity 0.60 m and secondary springs 0.90 m above
//! the rail, body centre of gravity 1.60 m (locomotive) and 1.80 m (car) above the rail, primary
//! springs ±1.00 m and secondary ±1.00 m from the centreline; bogie-centre and axle spacings from
//! the train's axle positions.
//!
//! ## A whole train ([`Spatial`], the `27dof` vehicle model)
//! [`Spatial`] builds the same energy for any train from the vehicle data per kind
//! ([`crate::vehicle::Suspensions`]: the planar fields plus [`LateralData`]): every vehicle a body
//! with 5 DOFs, every bogie 5 DOFs (any number of axles), every axle a wheelset on the rail.
//! Per side, stiffness and damping are half the per-axle / per-bogie values of the planar data
//! (Table 8.1 = half of Table 7.2), so that the vertical plane is the planar data exactly. A lone
//! wheelset (two-axle wagon) hangs from its body by the primary stage; an articulation bogie
//! carries two bodies, each through half its secondary stage. Bogie centres are the mean of their
//! axles, a body's centre the mean of the centres of the bogies (or lone wheelsets) it rests on.
//! The result is a [`LinearVehicle`] with three rail components per axle: its wheelsets follow
//! the track's (z, y, φ) at rail level (the contract's; the wheelset's centre, H above the rail,
//! then moves laterally by y + Hφ), each spring's wheelset end given by its rail weights
//! ([`crate::vehicle::ContactSpring::rail`]: (0, 1, H) for a lateral spring at the axle centre,
//! (1, 0, ±d₁) for a vertical one at ±d₁) and the wheelset's inertia transformed likewise
//! ([`crate::vehicle::Contact::rail_mass`]). The contact forces are then those of
//! [`Car3d::rail_forces`] moved from the axle centre to rail level (same F_y, F_z;
//! M_x = M + H·F_y; tested for the ETR500Y car).
use crate::error::{invalid, Result};
use crate::train::Train;
use crate::vehicle::{body_masses, validate, wheel_masses, Builder, ContactSpring, LinearVehicle, Suspensions, VehicleModel};
use nalgebra::DMatrix;

/// The spatial data of one vehicle kind, beside its planar [`crate::vehicle::SuspensionData`]
/// (`[<kind>.lateral]` in a vehicle data file). Stiffness and damping per axle (primary) and per
/// bogie (secondary), both sides together, like the planar data; heights above the rail.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LateralData {
    /// Body roll radius of gyration squared, I_x/M (m²).
    pub roll_gyration_sq: f64,
    /// Body yaw radius of gyration squared, I_z/M (m²).
    pub yaw_gyration_sq: f64,
    /// Bogie frame inertias about x, y, z (roll, pitch, yaw; kg m²).
    pub bogie_inertia: [f64; 3],
    /// Wheelset roll inertia (kg m²).
    pub wheel_roll_inertia: f64,
    /// Primary lateral stiffness per axle (N/m).
    pub kpy: f64,
    /// Primary lateral damping per axle (N·s/m).
    pub cpy: f64,
    /// Secondary lateral stiffness per bogie (N/m).
    pub ksy: f64,
    /// Secondary lateral damping per bogie (N·s/m).
    pub csy: f64,
    /// Lateral half spacing of the primary springs (m).
    pub primary_half_gauge: f64,
    /// Lateral half spacing of the secondary springs (m).
    pub secondary_half_gauge: f64,
    /// Height of the axles (wheel radius) above the rail (m).
    pub axle_height: f64,
    /// Height of a bogie's centre of gravity above the rail (m).
    pub bogie_height: f64,
    /// Height of the secondary springs above the rail (m).
    pub secondary_height: f64,
    /// Height of the body's centre of gravity above the rail (m).
    pub body_height: f64,
}

impl LateralData {
    /// ETR500Y locomotive: [`Car3dData::ETR500Y_LOCOMOTIVE`] and [`Car3dGeometry::etr500y`]
    /// (per side values doubled).
    pub const ETR500Y_LOCOMOTIVE: Self = Self {
        roll_gyration_sq: 53_366.0 / 55_976.0,
        yaw_gyration_sq: 1_630_520.0 / 55_976.0,
        bogie_inertia: [3115.0, 2504.0 * 3896.0 / 2760.0, 8107.0],
        wheel_roll_inertia: 1164.0,
        kpy: 2.0 * 82_821.0,
        cpy: 0.0,
        ksy: 2.0 * 73_035.0,
        csy: 2.0 * 4625.0,
        primary_half_gauge: 1.0,
        secondary_half_gauge: 1.0,
        axle_height: 0.45,
        bogie_height: 0.60,
        secondary_height: 0.90,
        body_height: 1.60,
    };
    /// ETR500Y passenger car: [`Car3dData::ETR500Y_CAR`] and [`Car3dGeometry::etr500y`].
    pub const ETR500Y_CAR: Self = Self {
        roll_gyration_sq: 54_642.0 / 34_231.0,
        yaw_gyration_sq: 1_760_619.0 / 34_231.0,
        bogie_inertia: [2304.0, 2504.0, 4071.0],
        wheel_roll_inertia: 753.0,
        kpy: 2.0 * 82_821.0 * 404_370.0 / 896_100.0,
        cpy: 0.0,
        ksy: 2.0 * 32_054.0,
        csy: 2.0 * 5000.0,
        primary_half_gauge: 1.0,
        secondary_half_gauge: 1.0,
        axle_height: 0.45,
        bogie_height: 0.60,
        secondary_height: 0.90,
        body_height: 1.80,
    };
    /// A typical four-axle freight wagon on Y25 bogies (with
    /// [`crate::vehicle::SuspensionData::FREIGHT_WAGON`]): primary lateral stiffness of the axle
    /// guidance ≈ 1 MN/m per axle box, so 2 MN/m per axle, with an equivalent linear 20 kN·s/m of
    /// the friction damping; the centre bowl and side bearers as a stiff lateral 20 MN/m per
    /// bogie with 50 kN·s/m; body 2.9 m wide and 3 m high: roll gyration² (2.9² + 3²)/12 = 1.45
    /// m², yaw gyration² = 16²/12 m²; bogie frame inertias (roll, pitch, yaw) 1000, 1500, 2000
    /// kg m², wheelset roll inertia 700 kg m²; springs 1.0 m (primary) and 0.9 m (side bearers)
    /// from the centreline, axle 0.46 m, bogie 0.55 m, centre bowl 0.90 m and the laden body's
    /// centre of gravity 1.80 m above the rail. Orders of magnitude for Y25 bogies (Iwnicki, ed.,
    /// *Handbook of Railway Vehicle Dynamics*, CRC 2006), cited from memory and not checked: a
    /// typical set, not measured data.
    pub const FREIGHT_WAGON: Self = Self {
        roll_gyration_sq: (2.9 * 2.9 + 3.0 * 3.0) / 12.0,
        yaw_gyration_sq: 16.0 * 16.0 / 12.0,
        bogie_inertia: [1000.0, 1500.0, 2000.0],
        wheel_roll_inertia: 700.0,
        kpy: 2_000_000.0,
        cpy: 20_000.0,
        ksy: 20_000_000.0,
        csy: 50_000.0,
        primary_half_gauge: 1.0,
        secondary_half_gauge: 0.9,
        axle_height: 0.46,
        bogie_height: 0.55,
        secondary_height: 0.90,
        body_height: 1.80,
    };

    /// The first field out of its range: (name, value, rule).
    pub fn first_invalid(&self) -> Option<(String, f64, &'static str)> {
        let mut pos = vec![
            ("roll_gyration_sq".to_string(), self.roll_gyration_sq),
            ("yaw_gyration_sq".into(), self.yaw_gyration_sq),
            ("wheel_roll_inertia".into(), self.wheel_roll_inertia),
            ("primary_half_gauge".into(), self.primary_half_gauge),
            ("secondary_half_gauge".into(), self.secondary_half_gauge),
            ("axle_height".into(), self.axle_height),
        ];
        for (k, v) in self.bogie_inertia.iter().enumerate() {
            pos.push((format!("bogie_inertia[{k}]"), *v));
        }
        if let Some((f, v)) = pos.into_iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Some((f, v, "must be > 0"));
        }
        let nonneg = [
            ("kpy", self.kpy),
            ("cpy", self.cpy),
            ("ksy", self.ksy),
            ("csy", self.csy),
            ("bogie_height", self.bogie_height),
            ("secondary_height", self.secondary_height),
            ("body_height", self.body_height),
        ];
        nonneg.into_iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)).map(|(f, v)| (f.to_string(), v, "must be >= 0"))
    }
}

/// The 27-DOF model for a whole train (see module docs).
#[derive(Debug, Clone, Copy)]
pub struct Spatial;

/// `a·p + b·q` of two sparse rows.
fn combine(p: &[(usize, f64)], q: &[(usize, f64)], b: f64) -> Vec<(usize, f64)> {
    let mut out: Vec<(usize, f64)> = p.to_vec();
    for &(i, w) in q {
        match out.iter_mut().find(|(j, _)| *j == i) {
            Some(e) => e.1 += b * w,
            None => out.push((i, b * w)),
        }
    }
    out
}

impl VehicleModel for Spatial {
    fn name(&self) -> &'static str {
        "27dof"
    }

    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let kind = |v: usize| {
            let role = train.vehicles[v].role;
            let d = susp.for_role(role);
            d.lateral.map(|l| (*d, l)).ok_or_else(|| -> crate::CoreError {
                invalid(
                    format!("vehicle data of {:?} (vehicle {} of '{}')", role, v + 1, train.name),
                    "no lateral table",
                    "the 27dof model needs [<kind>.lateral] in the vehicle data",
                )
            })
        };
        let wm = wheel_masses(train, susp);
        let mut b = Builder::new(train, |i| wm[i]);
        let body_m = body_masses(train, susp);
        let bogies = train.bogies();
        let offsets: Vec<f64> = b.contacts.iter().map(|c| c.offset).collect();
        let offset = |i: usize| offsets[i];
        let centre = |axles: &[usize]| axles.iter().map(|&i| offset(i)).sum::<f64>() / axles.len() as f64;
        let nv = train.vehicles.len();
        let mut xc = vec![(0.0, 0usize); nv];
        for bg in &bogies {
            let c = centre(&bg.axles);
            for &v in &bg.vehicles {
                xc[v].0 += c;
                xc[v].1 += 1;
            }
        }
        let xc: Vec<f64> = xc.iter().map(|(s, n)| s / (*n).max(1) as f64).collect();
        let mut bodies = Vec::with_capacity(nv);
        for (v, m) in body_m.iter().enumerate() {
            let (d, l) = kind(v)?;
            let o = b.mass.len();
            let inertia = [*m, *m, m * l.roll_gyration_sq, m * d.pitch_gyration_sq, m * l.yaw_gyration_sq];
            for (j, x) in inertia.iter().enumerate() {
                b.dof(*x, format!("car[{}].body.{}", v + 1, BODY_DOFS[j]));
            }
            bodies.push(o);
        }
        let mut count = vec![0usize; nv];
        for bg in &bogies {
            let v0 = bg.vehicles[0];
            let (d, l) = kind(v0)?;
            let (z_axle, z_bogie, z_sec) = (-l.axle_height, -l.bogie_height, -l.secondary_height);
            // the frame the primary springs hang from: a bogie, or the body for a lone wheelset
            let (frame, c_frame, z_frame) = if bg.is_lone_wheelset() {
                (bodies[v0], xc[v0], -kind(v0)?.1.body_height)
            } else {
                count[v0] += 1;
                let o = b.mass.len();
                let inertia = [d.bogie_mass, d.bogie_mass, l.bogie_inertia[0], l.bogie_inertia[1], l.bogie_inertia[2]];
                for (j, x) in inertia.iter().enumerate() {
                    b.dof(*x, format!("car[{}].bogie[{}].{}", v0 + 1, count[v0], BODY_DOFS[j]));
                }
                (o, centre(&bg.axles), z_bogie)
            };
            for &i in &bg.axles {
                let a = c_frame - offset(i);
                for s in [-1.0, 1.0] {
                    let pb = body_point(frame, a, s * l.primary_half_gauge, z_axle - z_frame);
                    let [lat, vert] = pb;
                    // at the axle centre, H above the rail: it moves laterally by y + Hφ
                    b.contacts[i].springs.push(ContactSpring { g: lat, k: 0.5 * l.kpy, c: 0.5 * l.cpy, rail: [0.0, 1.0, l.axle_height] });
                    b.contacts[i].springs.push(ContactSpring {
                        g: vert,
                        k: 0.5 * d.kp,
                        c: 0.5 * d.cp,
                        rail: [1.0, 0.0, s * l.primary_half_gauge],
                    });
                }
                b.contacts[i].roll_inertia = l.wheel_roll_inertia;
                b.contacts[i].axle_height = l.axle_height;
            }
            if bg.is_lone_wheelset() {
                continue;
            }
            let share = 1.0 / bg.vehicles.len() as f64;
            for &v in &bg.vehicles {
                let z_body = -kind(v)?.1.body_height;
                let a = xc[v] - c_frame;
                for s in [-1.0, 1.0] {
                    let pb = body_point(frame, 0.0, s * l.secondary_half_gauge, z_sec - z_bogie);
                    let pc = body_point(bodies[v], a, s * l.secondary_half_gauge, z_sec - z_body);
                    b.k.push((combine(&pb[0], &pc[0], -1.0), 0.5 * l.ksy * share, 0.5 * l.csy * share));
                    b.k.push((combine(&pb[1], &pc[1], -1.0), 0.5 * d.ks * share, 0.5 * d.cs * share));
                }
            }
        }
        let mut veh = b.finish(self.name(), bodies.iter().map(|o| Some(o + 1)).collect())?;
        veh.components = 3;
        veh.body_lateral = bodies.into_iter().map(Some).collect();
        Ok(veh)
    }
}

/// Masses, inertias and suspension of one 27-DOF car (per side values, as seed Table 8.1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Car3dData {
    /// Body mass M₂ (kg).
    pub body_mass: f64,
    /// Body inertias about x, y, z (kg m²): I_x2, I_y2, I_z2.
    pub body_inertia: [f64; 3],
    /// Bogie mass M₁ (kg).
    pub bogie_mass: f64,
    /// Bogie inertias about x, y, z (kg m²).
    pub bogie_inertia: [f64; 3],
    /// Wheelset mass M_W (kg).
    pub wheel_mass: f64,
    /// Wheelset roll inertia I_W (kg m²).
    pub wheel_inertia: f64,
    /// Primary vertical stiffness and damping per side (K_V, C_V).
    pub primary_vertical: (f64, f64),
    /// Primary lateral stiffness and damping per side (K_H, C_H).
    pub primary_lateral: (f64, f64),
    /// Secondary vertical stiffness and damping per side (K_VV, C_VV).
    pub secondary_vertical: (f64, f64),
    /// Secondary lateral stiffness and damping per side (K_HH, C_HH).
    pub secondary_lateral: (f64, f64),
}

impl Car3dData {
    /// ETR500Y locomotive (seed Table 8.1, I_y1 corrected, see module docs).
    pub const ETR500Y_LOCOMOTIVE: Self = Self {
        body_mass: 55_976.0,
        body_inertia: [53_366.0, 1_643_086.0, 1_630_520.0],
        bogie_mass: 3896.0,
        bogie_inertia: [3115.0, 2504.0 * 3896.0 / 2760.0, 8107.0],
        wheel_mass: 2059.0,
        wheel_inertia: 1164.0,
        primary_vertical: (896_100.0, 7625.0),
        primary_lateral: (82_821.0, 0.0),
        secondary_vertical: (236_030.0, 18_125.0),
        secondary_lateral: (73_035.0, 4625.0),
    };
    /// ETR500Y passenger car (seed Table 8.1, K_H corrected, see module docs).
    pub const ETR500Y_CAR: Self = Self {
        body_mass: 34_231.0,
        body_inertia: [54_642.0, 1_821_521.0, 1_760_619.0],
        bogie_mass: 2760.0,
        bogie_inertia: [2304.0, 2504.0, 4071.0],
        wheel_mass: 1583.0,
        wheel_inertia: 753.0,
        primary_vertical: (404_370.0, 3750.0),
        primary_lateral: (82_821.0 * 404_370.0 / 896_100.0, 0.0),
        secondary_vertical: (90_277.0, 8125.0),
        secondary_lateral: (32_054.0, 5000.0),
    };

    fn validate(&self) -> Result<()> {
        let pos = |f: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(f, v, "must be finite and > 0"))
            }
        };
        let nonneg = |f: &str, v: f64| -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(invalid(f, v, "must be finite and >= 0"))
            }
        };
        pos("body_mass", self.body_mass)?;
        pos("bogie_mass", self.bogie_mass)?;
        pos("wheel_mass", self.wheel_mass)?;
        pos("wheel_inertia", self.wheel_inertia)?;
        for (k, v) in self.body_inertia.iter().enumerate() {
            pos(&format!("body_inertia[{k}]"), *v)?;
        }
        for (k, v) in self.bogie_inertia.iter().enumerate() {
            pos(&format!("bogie_inertia[{k}]"), *v)?;
        }
        for (f, (k, c)) in [
            ("primary_vertical", self.primary_vertical),
            ("primary_lateral", self.primary_lateral),
            ("secondary_vertical", self.secondary_vertical),
            ("secondary_lateral", self.secondary_lateral),
        ] {
            nonneg(&format!("{f}.k"), k)?;
            nonneg(&format!("{f}.c"), c)?;
        }
        Ok(())
    }
}

/// Geometry of one car (m; heights as z, down positive, so points above the rail are negative).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Car3dGeometry {
    /// Half the distance between the bogie centres (l_c).
    pub half_bogie_spacing: f64,
    /// Half the wheelbase of a bogie (l_b).
    pub half_wheelbase: f64,
    /// Lateral half spacing of the primary springs (d₁).
    pub primary_half_gauge: f64,
    /// Lateral half spacing of the secondary springs (d₂).
    pub secondary_half_gauge: f64,
    /// z of the axles (wheelset centres).
    pub z_axle: f64,
    /// z of a bogie's centre of gravity.
    pub z_bogie: f64,
    /// z of the secondary springs.
    pub z_secondary: f64,
    /// z of the body's centre of gravity.
    pub z_body: f64,
}

impl Car3dGeometry {
    /// The ETR500Y geometry (module docs) with the given spacings.
    pub fn etr500y(half_bogie_spacing: f64, half_wheelbase: f64, locomotive: bool) -> Self {
        Self {
            half_bogie_spacing,
            half_wheelbase,
            primary_half_gauge: 1.0,
            secondary_half_gauge: 1.0,
            z_axle: -0.45,
            z_bogie: -0.60,
            z_secondary: -0.90,
            z_body: if locomotive { -1.60 } else { -1.80 },
        }
    }
}

/// The assembled 27-DOF car.
#[derive(Debug, Clone)]
pub struct Car3d {
    /// Mass (27 × 27, diagonal).
    pub m: DMatrix<f64>,
    /// Damping (symmetric PSD).
    pub c: DMatrix<f64>,
    /// Stiffness (symmetric PSD).
    pub k: DMatrix<f64>,
    /// DOF names.
    pub dof_names: Vec<String>,
    /// Static vertical load of each wheelset on the rail (N).
    pub static_load: [f64; 4],
}

/// DOFs of a rigid body (car body or bogie), in this order.
pub const BODY_DOFS: [&str; 5] = ["y", "z", "roll", "pitch", "yaw"];
/// DOFs of a wheelset, in this order.
pub const WHEEL_DOFS: [&str; 3] = ["y", "z", "roll"];
/// Number of body DOFs (car body and two bogies).
pub const N_BODY: usize = 15;
/// Number of DOFs.
pub const N_DOF: usize = 27;

/// Rows (lateral, vertical) of the displacement of the point (a, b, h) of a rigid body whose DOFs
/// start at `o` (y, z, φ, θ, ψ).
fn body_point(o: usize, a: f64, b: f64, h: f64) -> [Vec<(usize, f64)>; 2] {
    [vec![(o, 1.0), (o + 4, a), (o + 2, -h)], vec![(o + 1, 1.0), (o + 2, b), (o + 3, -a)]]
}

/// The same for a wheelset (y, z, φ) at `o`, point (0, b, h).
fn wheel_point(o: usize, b: f64, h: f64) -> [Vec<(usize, f64)>; 2] {
    [vec![(o, 1.0), (o + 2, -h)], vec![(o + 1, 1.0), (o + 2, b)]]
}

fn add_spring(k: &mut DMatrix<f64>, c: &mut DMatrix<f64>, p: &[(usize, f64)], q: &[(usize, f64)], kk: f64, cc: f64) {
    let mut g = vec![0.0; k.nrows()];
    for &(i, w) in p {
        g[i] += w;
    }
    for &(i, w) in q {
        g[i] -= w;
    }
    for i in 0..g.len() {
        if g[i] == 0.0 {
            continue;
        }
        for j in 0..g.len() {
            if g[j] != 0.0 {
                k[(i, j)] += kk * g[i] * g[j];
                c[(i, j)] += cc * g[i] * g[j];
            }
        }
    }
}

impl Car3d {
    /// Assemble (see module docs).
    pub fn new(d: &Car3dData, g: &Car3dGeometry) -> Result<Self> {
        d.validate()?;
        for (f, v) in [
            ("half_bogie_spacing", g.half_bogie_spacing),
            ("half_wheelbase", g.half_wheelbase),
            ("primary_half_gauge", g.primary_half_gauge),
            ("secondary_half_gauge", g.secondary_half_gauge),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(f, v, "must be finite and > 0"));
            }
        }
        for (f, v) in [("z_axle", g.z_axle), ("z_bogie", g.z_bogie), ("z_secondary", g.z_secondary), ("z_body", g.z_body)] {
            if !v.is_finite() {
                return Err(invalid(f, v, "must be finite"));
            }
        }
        let n = N_DOF;
        let mut m = DMatrix::zeros(n, n);
        let mut k = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        let mut names = Vec::with_capacity(n);
        // bodies: 0 car body, 1 front bogie, 2 rear bogie
        for (bi, label) in ["body", "bogie[1]", "bogie[2]"].iter().enumerate() {
            let (mass, inertia) = if bi == 0 { (d.body_mass, d.body_inertia) } else { (d.bogie_mass, d.bogie_inertia) };
            let o = 5 * bi;
            for (j, v) in [mass, mass, inertia[0], inertia[1], inertia[2]].iter().enumerate() {
                m[(o + j, o + j)] = *v;
                names.push(format!("{label}.{}", BODY_DOFS[j]));
            }
        }
        for w in 0..4 {
            let o = N_BODY + 3 * w;
            for (j, v) in [d.wheel_mass, d.wheel_mass, d.wheel_inertia].iter().enumerate() {
                m[(o + j, o + j)] = *v;
                names.push(format!("wheelset[{}].{}", w + 1, WHEEL_DOFS[j]));
            }
        }
        // secondary: bogie j (front at +l_c) to body
        for j in 0..2 {
            let a = if j == 0 { g.half_bogie_spacing } else { -g.half_bogie_spacing };
            let ob = 5 * (j + 1);
            for s in [-1.0, 1.0] {
                let pb = body_point(ob, 0.0, s * g.secondary_half_gauge, g.z_secondary - g.z_bogie);
                let pc = body_point(0, a, s * g.secondary_half_gauge, g.z_secondary - g.z_body);
                add_spring(&mut k, &mut c, &pb[0], &pc[0], d.secondary_lateral.0, d.secondary_lateral.1);
                add_spring(&mut k, &mut c, &pb[1], &pc[1], d.secondary_vertical.0, d.secondary_vertical.1);
            }
        }
        // primary: wheelsets 1, 2 under the front bogie (front first), 3, 4 under the rear one
        for w in 0..4 {
            let j = w / 2;
            let a = if w % 2 == 0 { g.half_wheelbase } else { -g.half_wheelbase };
            let ob = 5 * (j + 1);
            let ow = N_BODY + 3 * w;
            for s in [-1.0, 1.0] {
                let pw = wheel_point(ow, s * g.primary_half_gauge, 0.0);
                let pb = body_point(ob, a, s * g.primary_half_gauge, g.z_axle - g.z_bogie);
                add_spring(&mut k, &mut c, &pw[0], &pb[0], d.primary_lateral.0, d.primary_lateral.1);
                add_spring(&mut k, &mut c, &pw[1], &pb[1], d.primary_vertical.0, d.primary_vertical.1);
            }
        }
        let q = (d.body_mass / 4.0 + d.bogie_mass / 2.0 + d.wheel_mass) * crate::G;
        Ok(Car3d { m, c, k, dof_names: names, static_load: [q; 4] })
    }

    /// The body block (15 DOFs, wheelsets held by the rail): (M_uu, C_uu, K_uu).
    pub fn body_block(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let v = |a: &DMatrix<f64>| a.view((0, 0), (N_BODY, N_BODY)).into_owned();
        (v(&self.m), v(&self.c), v(&self.k))
    }

    /// The coupling blocks (15 × 12): (C_uw, K_uw).
    pub fn coupling(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let v = |a: &DMatrix<f64>| a.view((0, N_BODY), (N_BODY, N_DOF - N_BODY)).into_owned();
        (v(&self.c), v(&self.k))
    }

    /// Forces of the wheelsets on the rail (12: lateral, vertical, roll moment per wheelset; z
    /// down) for body state (u, u̇) and wheelset motion (w, ẇ, ẅ) (module docs).
    pub fn rail_forces(&self, u: &[f64], ud: &[f64], w: &[f64], wd: &[f64], wdd: &[f64]) -> Vec<f64> {
        let nw = N_DOF - N_BODY;
        (0..nw)
            .map(|r| {
                let i = N_BODY + r;
                let mut f = if r % 3 == 1 { self.static_load[r / 3] } else { 0.0 } - self.m[(i, i)] * wdd[r];
                for j in 0..N_BODY {
                    f -= self.k[(i, j)] * u[j] + self.c[(i, j)] * ud[j];
                }
                for j in 0..nw {
                    f -= self.k[(i, N_BODY + j)] * w[j] + self.c[(i, N_BODY + j)] * wd[j];
                }
                f
            })
            .collect()
    }
}
