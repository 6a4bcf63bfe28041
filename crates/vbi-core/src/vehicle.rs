//! Vehicle models: every model is a builder ([`VehicleModel`]) of one [`LinearVehicle`] per train.
//!
//! ## Formulation (common to all models)
//! * Vertical, positive **downward**; displacements `u` of the vehicle DOFs (bodies, bogies) are
//!   measured from the static equilibrium on a rigid straight rail.
//! * Wheelsets follow the rail (no loss of contact): the wheelset under axle i moves with the rail,
//!   `z_w,i = zᵢ`, `ż_w,i = vzᵢ`, `z̈_w,i = azᵢ`, where `zᵢ, vzᵢ, azᵢ` are the rail's displacement,
//!   velocity and acceleration at the contact point (velocity and acceleration are the bridge's
//!   nodal/modal ones interpolated at xᵢ, as in the seed §4.4: convective terms v·∂/∂x neglected).
//! * Each contact i has springs `s` (stiffness `kₛ`, damping `cₛ`) from a vehicle point `gₛᵀu` (a
//!   linear combination of DOFs, e.g. a bogie's bounce, or a body's bounce ± a·pitch) to the
//!   wheelset. The force on the rail, positive downward, is
//!
//!   `Fᵢ = Qᵢ − m_w,i azᵢ + Σₛ [kₛ (gₛᵀu − zᵢ) + cₛ (gₛᵀu̇ − vzᵢ)]`
//!
//!   (static axle load `Qᵢ` applied directly; wheel inertia included; seed eq. 4.15).
//! * The vehicle DOFs obey `M ü + C u̇ + K u = Σᵢ Σₛ gₛ (kₛ zᵢ + cₛ vzᵢ)`, where `K` and `C`
//!   contain the contact springs' `kₛ gₛgₛᵀ` and the internal springs. `M` is diagonal.
//!   Every internal spring between points `a` and `b` adds `k (gₐ − g_b)(gₐ − g_b)ᵀ`: `K` and `C`
//!   are symmetric positive semi-definite by construction.
//!
//! ## Models
//! * [`MovingLoad`]: no DOFs, `Fᵢ = Qᵢ`.
//! * [`SprungMass`]: per axle one mass `Qᵢ/g − m_w` on a single spring, the series combination of the
//!   primary (per axle) and the axle's share of the secondary stage; unsprung wheel mass `m_w`.
//! * [`TwoDof`]: per vehicle one rigid body with bounce and pitch, carrying the bogie masses, on the
//!   same series springs at each axle. Pitch inertia `I = m r²`, with the radius of gyration of the
//!   ETR500Y body (Table 8.1: r² = I_y2/M₂).
//! * [`ThreeDof`] (seed §4.2, Fig. 4.1c, eqs. 4.2–4.8): per vehicle a body (bounce) resting on its
//!   bogies (bounce) through the secondary stage, each bogie on its wheelsets through the primary
//!   stage. Generalised: a bogie has 2 or 3 axles (`n·K_V + K_VV` on the bogie diagonal); a lone
//!   wheelset (two-axle wagons) is hung from the body by the primary stage alone; a shared
//!   (articulation) bogie carries two bodies, each through half its secondary stage. For a 4-axle
//!   car this is exactly eq. 4.3: bogie `2K_V + K_VV`, body `2K_VV`, coupling `−K_VV`.
//!
//! Body mass: when the train gives it (ETR500Y) it is used; otherwise it is the vehicle's share of
//! `ΣQ/g` less its bogies and wheelsets, so that the static axle loads and the masses agree.
//! Suspension data (seed Table 7.2, per axle / per bogie) per vehicle kind from [`Suspensions`]:
//! by default the ETR500Y locomotive and car data and a typical freight wagon; a vehicle data file
//! gives others.
use crate::error::{invalid, Result};
use crate::train::{Train, VehicleRole};
use crate::G;
use nalgebra::DMatrix;

/// Suspension and mass data of one vehicle class (seed Table 7.2: per axle / per bogie).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspensionData {
    /// Bogie mass M₁ (kg).
    pub bogie_mass: f64,
    /// Wheelset mass M_W (kg).
    pub wheel_mass: f64,
    /// Primary vertical stiffness K_V per axle (N/m).
    pub kp: f64,
    /// Primary vertical damping C_V per axle (N·s/m).
    pub cp: f64,
    /// Secondary vertical stiffness K_VV per bogie (N/m).
    pub ks: f64,
    /// Secondary vertical damping C_VV per bogie (N·s/m).
    pub cs: f64,
    /// Body pitch radius of gyration squared (m²), used by [`TwoDof`] and the spatial model.
    pub pitch_gyration_sq: f64,
    /// What the spatial (27-DOF) model needs besides (`[<kind>.lateral]` in a vehicle data file;
    /// absent: that kind cannot be modelled in 3D).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral: Option<crate::vehicle3d::LateralData>,
}

impl SuspensionData {
    /// ETR500Y locomotive (Table 7.2; r² from Table 8.1).
    pub const ETR500Y_LOCOMOTIVE: Self = Self {
        bogie_mass: 3896.0,
        wheel_mass: 2059.0,
        kp: 1_792_200.0,
        cp: 15_250.0,
        ks: 472_060.0,
        cs: 36_250.0,
        pitch_gyration_sq: 1_643_086.0 / 55_976.0,
        lateral: Some(crate::vehicle3d::LateralData::ETR500Y_LOCOMOTIVE),
    };
    /// ETR500Y passenger car.
    pub const ETR500Y_CAR: Self = Self {
        bogie_mass: 2760.0,
        wheel_mass: 1583.0,
        kp: 808_740.0,
        cp: 7_500.0,
        ks: 180_554.0,
        cs: 16_250.0,
        pitch_gyration_sq: 1_821_521.0 / 34_231.0,
        lateral: Some(crate::vehicle3d::LateralData::ETR500Y_CAR),
    };

    /// A typical four-axle freight wagon on two Y25 bogies (22.5 t axles): the bogie frame with
    /// its bolster ≈ 2.0 t, a wheelset ≈ 1.35 t; primary springs (two nests per axle, laden
    /// stage) ≈ 1.2 MN/m each, so 2.4 MN/m per axle, damped by Lenoir friction dampers taken as an
    /// equivalent linear 30 kN·s/m per axle; no secondary suspension — the body rests on the
    /// centre bowl and side bearers, taken as a stiff 50 MN/m per bogie with 100 kN·s/m; body
    /// pitch radius of gyration² = L²/12 for a 16 m body. Values of the order given for Y25
    /// bogies in S. Iwnicki (ed.), *Handbook of Railway Vehicle Dynamics*, CRC 2006 (freight
    /// bogie chapter) and UIC leaflet 510-2 (wheelsets) — cited from memory, not checked against
    /// the sources: a documented typical set, not measured data.
    pub const FREIGHT_WAGON: Self = Self {
        bogie_mass: 2000.0,
        wheel_mass: 1350.0,
        kp: 2_400_000.0,
        cp: 30_000.0,
        ks: 50_000_000.0,
        cs: 100_000.0,
        pitch_gyration_sq: 16.0 * 16.0 / 12.0,
        lateral: Some(crate::vehicle3d::LateralData::FREIGHT_WAGON),
    };

    /// Scale stiffness and damping (the seed's "doubled suspension" case uses 2).
    pub fn scaled(mut self, factor: f64) -> Self {
        self.kp *= factor;
        self.cp *= factor;
        self.ks *= factor;
        self.cs *= factor;
        if let Some(l) = &mut self.lateral {
            l.kpy *= factor;
            l.cpy *= factor;
            l.ksy *= factor;
            l.csy *= factor;
        }
        self
    }

    fn validate(&self, what: &str) -> Result<()> {
        for (f, v) in [
            ("bogie_mass", self.bogie_mass),
            ("wheel_mass", self.wheel_mass),
            ("kp", self.kp),
            ("cp", self.cp),
            ("ks", self.ks),
            ("cs", self.cs),
            ("pitch_gyration_sq", self.pitch_gyration_sq),
        ] {
            crate::error::non_negative(&format!("{what}.{f}"), v)?;
        }
        if let Some(l) = &self.lateral {
            if let Some((f, v, rule)) = l.first_invalid() {
                return Err(invalid(format!("{what}.lateral.{f}"), v, rule));
            }
        }
        Ok(())
    }
}

/// Suspension and mass data for a whole train, by vehicle kind: the **vehicle data file**
/// (`vbi-fmu vehicle --vehicles V.toml`, `vbi assess --vehicles V.toml`), TOML:
///
/// ```toml
/// [locomotive]            # locomotives
/// bogie_mass = 3896.0     # kg, one bogie frame (M₁)
/// wheel_mass = 2059.0     # kg, one wheelset (M_W, unsprung)
/// kp = 1792200.0          # N/m, primary vertical stiffness per axle (K_V)
/// cp = 15250.0            # N·s/m, primary vertical damping per axle (C_V)
/// ks = 472060.0           # N/m, secondary vertical stiffness per bogie (K_VV)
/// cs = 36250.0            # N·s/m, secondary vertical damping per bogie (C_VV)
/// pitch_gyration_sq = 29.35   # m², body pitch radius of gyration squared (2dof, 27dof)
/// [locomotive.lateral]    # optional: what the 27dof model needs besides
/// roll_gyration_sq = 0.953    # m², body I_x/M
/// yaw_gyration_sq = 29.13     # m², body I_z/M
/// bogie_inertia = [3115.0, 3534.6, 8107.0]   # kg m², bogie roll, pitch, yaw
/// wheel_roll_inertia = 1164.0 # kg m²
/// kpy = 165642.0          # N/m, primary lateral stiffness per axle (both sides)
/// cpy = 0.0               # N·s/m, primary lateral damping per axle
/// ksy = 146070.0          # N/m, secondary lateral stiffness per bogie
/// csy = 9250.0            # N·s/m, secondary lateral damping per bogie
/// primary_half_gauge = 1.0     # m, lateral half spacing of the primary springs
/// secondary_half_gauge = 1.0   # m, of the secondary springs
/// axle_height = 0.45      # m above the rail (wheel radius); bogie_height, secondary_height,
/// bogie_height = 0.6      # body_height: centres of gravity and secondary springs above the rail
/// secondary_height = 0.9
/// body_height = 1.6
/// [car]                   # passenger cars (same fields)
/// [wagon]                 # freight wagons (same fields)
/// ```
/// Every table and every field is required, except the `lateral` tables (a kind without one
/// cannot be modelled with `27dof`); unknown fields are refused; masses and gyration must
/// be > 0, stiffness and damping ≥ 0. The built-in default ([`Suspensions::default`]) is the
/// ETR500Y locomotive and car of seed Table 7.2 and the typical freight wagon
/// [`SuspensionData::FREIGHT_WAGON`]; [`Suspensions::seed`] is the seed's own rule (§7.3: the
/// locomotive's data for freight wagons too), used by the chapter-7 study.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suspensions {
    /// For locomotives.
    pub locomotive: SuspensionData,
    /// For passenger cars.
    pub car: SuspensionData,
    /// For freight wagons.
    pub wagon: SuspensionData,
}

impl Default for Suspensions {
    fn default() -> Self {
        Self { locomotive: SuspensionData::ETR500Y_LOCOMOTIVE, car: SuspensionData::ETR500Y_CAR, wagon: SuspensionData::FREIGHT_WAGON }
    }
}

impl Suspensions {
    /// The seed's rule (§7.3): ETR500Y locomotive data for locomotives and freight wagons, car
    /// data for passenger cars.
    pub fn seed() -> Self {
        Self { locomotive: SuspensionData::ETR500Y_LOCOMOTIVE, car: SuspensionData::ETR500Y_CAR, wagon: SuspensionData::ETR500Y_LOCOMOTIVE }
    }

    /// Data for a role.
    pub fn for_role(&self, r: VehicleRole) -> &SuspensionData {
        match r {
            VehicleRole::Locomotive => &self.locomotive,
            VehicleRole::FreightWagon => &self.wagon,
            VehicleRole::PassengerCar => &self.car,
        }
    }

    /// All scaled (stiffness and damping).
    pub fn scaled(&self, f: f64) -> Self {
        Self { locomotive: self.locomotive.scaled(f), car: self.car.scaled(f), wagon: self.wagon.scaled(f) }
    }

    /// Parse and validate a vehicle data file (see the type's docs); errors name the file, the
    /// line and the field.
    #[deny(clippy::indexing_slicing)]
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let s: Suspensions = vbi_io::parse_toml(text).map_err(|(line, field, msg)| crate::error::file_error(file, line, &field, msg))?;
        for (kind, d) in [("locomotive", &s.locomotive), ("car", &s.car), ("wagon", &s.wagon)] {
            for (f, v, strict) in [
                ("bogie_mass", d.bogie_mass, true),
                ("wheel_mass", d.wheel_mass, true),
                ("kp", d.kp, false),
                ("cp", d.cp, false),
                ("ks", d.ks, false),
                ("cs", d.cs, false),
                ("pitch_gyration_sq", d.pitch_gyration_sq, true),
            ] {
                let ok = v.is_finite() && if strict { v > 0.0 } else { v >= 0.0 };
                if !ok {
                    let line = line_of(text, kind, f);
                    return Err(crate::error::file_error(
                        file,
                        line,
                        &format!("{kind}.{f}"),
                        format!("{v} must be {}", if strict { "> 0" } else { ">= 0" }),
                    ));
                }
            }
            if let Some((f, v, rule)) = d.lateral.as_ref().and_then(|l| l.first_invalid()) {
                let key = f.split('[').next().unwrap_or(&f);
                let line = line_of(text, &format!("{kind}.lateral"), key);
                return Err(crate::error::file_error(file, line, &format!("{kind}.lateral.{f}"), format!("{v} {rule}")));
            }
        }
        Ok(s)
    }

    /// Read a vehicle data file.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let file = path.display().to_string();
        let text =
            vbi_io::read_text(path, vbi_io::MAX_TEXT_BYTES).map_err(|e| crate::error::file_error(&file, 0, "file", e.to_string()))?;
        Self::parse(&text, &file)
    }

    /// The data as a vehicle data file (parses back to the same values).
    pub fn to_text(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }
}

/// The line of `key` inside table `[table]` (0 when not found).
fn line_of(text: &str, table: &str, key: &str) -> usize {
    let mut inside = false;
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if t.starts_with('[') {
            inside = t.trim_start_matches('[').trim_end_matches(']').trim() == table;
        } else if inside && t.split('=').next().map(str::trim) == Some(key) {
            return i + 1;
        }
    }
    0
}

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

/// The assembled linear vehicle system of a whole train (see module docs).
#[derive(Debug, Clone)]
pub struct LinearVehicle {
    /// Model name.
    pub model: String,
    /// Mass matrix (diagonal).
    pub m: DMatrix<f64>,
    /// Damping matrix.
    pub c: DMatrix<f64>,
    /// Stiffness matrix.
    pub k: DMatrix<f64>,
    /// DOF names (e.g. `car[2].body`, `car[2].bogie[1]`).
    pub dof_names: Vec<String>,
    /// Contacts in running order.
    pub contacts: Vec<Contact>,
    /// For each vehicle, the DOF of its body bounce (if the model has one).
    pub body_dofs: Vec<Option<usize>>,
    /// Rail components per contact: 1 (vertical: the planar models) or 3 (vertical, lateral,
    /// roll: the spatial model). Rail values and forces are laid out component by component:
    /// `w[c·n_axles + i]`, forces (F_z, F_y, M_x) likewise.
    pub components: usize,
    /// For each vehicle, the DOF of its body's lateral motion (spatial model; empty otherwise).
    pub body_lateral: Vec<Option<usize>>,
}

impl LinearVehicle {
    /// One sprung mass `ms` on a spring `k` and damper `c` over an unsprung wheel `mw`; static load
    /// `(ms + mw)·g` (a reference vehicle for tests and third-party FMU checks).
    pub fn single_sprung_mass(ms: f64, mw: f64, k: f64, c: f64) -> Self {
        LinearVehicle {
            model: "sprung-mass".into(),
            m: DMatrix::from_element(1, 1, ms),
            c: DMatrix::from_element(1, 1, c),
            k: DMatrix::from_element(1, 1, k),
            dof_names: vec!["mass".into()],
            contacts: vec![Contact {
                springs: vec![ContactSpring::vertical(vec![(0, 1.0)], k, c)],
                ..Contact::vertical(0.0, (ms + mw) * G, mw)
            }],
            body_dofs: vec![Some(0)],
            components: 1,
            body_lateral: vec![],
        }
    }

    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.m.nrows()
    }

    /// True when there are no DOFs and no wheel inertia (pure moving loads).
    pub fn is_moving_load(&self) -> bool {
        self.n_dof() == 0 && self.contacts.iter().all(|c| c.wheel_mass == 0.0 && c.springs.is_empty())
    }

    /// The rail's motion at a spring's wheelset end, `rᵀwᵢ` (w laid out by component).
    fn rail_point(&self, s: &ContactSpring, i: usize, w: &[f64]) -> f64 {
        if self.components == 1 {
            return w[i];
        }
        let na = self.contacts.len();
        (0..self.components).map(|c| s.rail[c] * w[c * na + i]).sum()
    }

    /// Right-hand side `Σ gₛ (kₛ rₛᵀwᵢ + cₛ rₛᵀẇᵢ)` into `p` (planar: `Σ gₛ (kₛ zᵢ + cₛ vzᵢ)`); `z`,
    /// `vz` hold every component, laid out as in [`LinearVehicle::components`].
    pub fn rhs(&self, z: &[f64], vz: &[f64], p: &mut [f64]) {
        p.iter_mut().for_each(|v| *v = 0.0);
        for (i, c) in self.contacts.iter().enumerate() {
            for s in &c.springs {
                let f = s.k * self.rail_point(s, i, z) + s.c * self.rail_point(s, i, vz);
                for &(d, w) in &s.g {
                    p[d] += w * f;
                }
            }
        }
    }

    /// Forces of contact i on the rail, (F_z, F_y, M_x) (z down, y right, roll about +x), for the
    /// rail's motion w = (z, y, φ), ẇ, ẅ under the axle:
    /// `F = Q e_z − M_w ẅ + Σₛ rₛ [kₛ (gₛᵀu − rₛᵀw) + cₛ (gₛᵀu̇ − rₛᵀẇ)]`, M_w = diag(m_w, m_w, I_w)
    /// (what the springs pull the wheelset by, less its inertia, plus its weight), M_w the
    /// wheelset's inertia in the track's coordinates ([`Contact::rail_mass`]). For a planar model
    /// F_z is [`LinearVehicle::contact_force`] and F_y = M_x = 0.
    pub fn rail_forces(&self, i: usize, u: &[f64], ud: &[f64], w: [f64; 3], wd: [f64; 3], wa: [f64; 3]) -> [f64; 3] {
        let c = &self.contacts[i];
        let mass = c.rail_mass();
        let mut f = [c.static_load, 0.0, 0.0];
        for a in 0..3 {
            for b in 0..3 {
                f[a] -= mass[a][b] * wa[b];
            }
        }
        for s in &c.springs {
            let (mut gu, mut gv) = (0.0, 0.0);
            for &(d, x) in &s.g {
                gu += x * u[d];
                gv += x * ud[d];
            }
            let e = (0..3).map(|k| s.rail[k] * w[k]).sum::<f64>();
            let ed = (0..3).map(|k| s.rail[k] * wd[k]).sum::<f64>();
            let t = s.k * (gu - e) + s.c * (gv - ed);
            for k in 0..3 {
                f[k] += s.rail[k] * t;
            }
        }
        f
    }

    /// Contact force on the rail of contact i (see module docs).
    pub fn contact_force(&self, i: usize, u: &[f64], ud: &[f64], z: f64, vz: f64, az: f64) -> f64 {
        let c = &self.contacts[i];
        let mut f = c.static_load - c.wheel_mass * az;
        for s in &c.springs {
            let (mut gu, mut gv) = (0.0, 0.0);
            for &(d, w) in &s.g {
                gu += w * u[d];
                gv += w * ud[d];
            }
            f += s.k * (gu - z) + s.c * (gv - vz);
        }
        f
    }

    /// The free–free stiffness including the wheelsets as DOFs (vehicle lifted off the rail):
    /// order `[u; wheelsets]`. Its null space holds the rigid-body modes.
    pub fn free_free_stiffness(&self) -> DMatrix<f64> {
        let (n, nc) = (self.n_dof(), self.contacts.len());
        let mut k = DMatrix::zeros(n + nc, n + nc);
        k.view_mut((0, 0), (n, n)).copy_from(&self.k);
        for (i, c) in self.contacts.iter().enumerate() {
            for s in &c.springs {
                k[(n + i, n + i)] += s.k;
                for &(d, w) in &s.g {
                    k[(d, n + i)] -= s.k * w;
                    k[(n + i, d)] -= s.k * w;
                }
            }
        }
        k
    }
}

/// The wheel–rail coupling terms of a [`LinearVehicle`] as two sparse matrices, for the inner loop
/// of a co-simulation step. Expanding the sums over springs,
///
/// `Fᵢ = Qᵢ − m_w,i azᵢ − (Σₛ kₛ) zᵢ − (Σₛ cₛ) vzᵢ + Σₑ (kₛwₑ u_dₑ + cₛwₑ u̇_dₑ)` and
/// `p_d = Σₑ (kₛwₑ z_i + cₛwₑ vz_i)`,
///
/// where `e` runs over the entries `(i, d, wₑ)` of every spring's point combination `gₛ`: one
/// flat list of entries `(i, d, kₛwₑ, cₛwₑ)` serves both (the matrices `G_k`, `G_c` and their
/// transposes). Equal to [`LinearVehicle::rhs`] and [`LinearVehicle::contact_force`] up to the
/// order of the floating-point sums.
///
/// With rail components (the spatial model: vertical, lateral, roll per axle) the same holds per
/// *channel* `ch = c·n_axles + i`: each entry is split over the components its spring's rail
/// weights touch, `(ch, d, kₛwₑr_c, cₛwₑr_c)`, and `Σₛ kₛ` becomes the per-axle block
/// `K_ww,i = Σₛ kₛ rₛrₛᵀ` (likewise C_ww); the wheelset's inertia is diag(m_w, m_w, I_w).
#[derive(Debug, Clone, PartialEq)]
pub struct FlatCoupling {
    /// Rail components (1 or 3).
    nc: usize,
    static_load: Vec<f64>,
    /// Planar: per contact m_w; with components: per axle the nc × nc block of
    /// [`Contact::rail_mass`] (row-major).
    wheel_mass: Vec<f64>,
    /// Per axle, the nc × nc blocks Σ k r rᵀ and Σ c r rᵀ (row-major).
    k_sum: Vec<f64>,
    c_sum: Vec<f64>,
    /// The channel of each entry.
    e_contact: Vec<usize>,
    e_dof: Vec<usize>,
    e_k: Vec<f64>,
    e_c: Vec<f64>,
}

impl FlatCoupling {
    /// Flatten the contacts of `v`.
    pub fn new(v: &LinearVehicle) -> Self {
        let (nc, na) = (v.components, v.contacts.len());
        if nc == 1 {
            let mut f = FlatCoupling {
                nc,
                static_load: v.contacts.iter().map(|c| c.static_load).collect(),
                wheel_mass: v.contacts.iter().map(|c| c.wheel_mass).collect(),
                k_sum: v.contacts.iter().map(|c| c.springs.iter().map(|s| s.k).sum()).collect(),
                c_sum: v.contacts.iter().map(|c| c.springs.iter().map(|s| s.c).sum()).collect(),
                e_contact: Vec::new(),
                e_dof: Vec::new(),
                e_k: Vec::new(),
                e_c: Vec::new(),
            };
            for (i, c) in v.contacts.iter().enumerate() {
                for s in &c.springs {
                    for &(d, w) in &s.g {
                        f.e_contact.push(i);
                        f.e_dof.push(d);
                        f.e_k.push(s.k * w);
                        f.e_c.push(s.c * w);
                    }
                }
            }
            return f;
        }
        let mut f = FlatCoupling {
            nc,
            static_load: vec![0.0; nc * na],
            wheel_mass: vec![0.0; nc * nc * na],
            k_sum: vec![0.0; nc * nc * na],
            c_sum: vec![0.0; nc * nc * na],
            e_contact: Vec::new(),
            e_dof: Vec::new(),
            e_k: Vec::new(),
            e_c: Vec::new(),
        };
        for (i, c) in v.contacts.iter().enumerate() {
            f.static_load[i] = c.static_load;
            let mass = c.rail_mass();
            for a in 0..nc {
                for b in 0..nc {
                    f.wheel_mass[(i * nc + a) * nc + b] = mass[a][b];
                }
            }
            for s in &c.springs {
                for a in 0..nc {
                    for b in 0..nc {
                        f.k_sum[(i * nc + a) * nc + b] += s.k * s.rail[a] * s.rail[b];
                        f.c_sum[(i * nc + a) * nc + b] += s.c * s.rail[a] * s.rail[b];
                    }
                }
                for &(d, w) in &s.g {
                    for a in (0..nc).filter(|&a| s.rail[a] != 0.0) {
                        f.e_contact.push(a * na + i);
                        f.e_dof.push(d);
                        f.e_k.push(s.k * w * s.rail[a]);
                        f.e_c.push(s.c * w * s.rail[a]);
                    }
                }
            }
        }
        f
    }

    /// Number of contacts (axles).
    pub fn n_contacts(&self) -> usize {
        self.static_load.len() / self.nc
    }

    /// Rail components per contact (1 or 3).
    pub fn components(&self) -> usize {
        self.nc
    }

    /// [`LinearVehicle::rhs`]: `p = G_kᵀ z + G_cᵀ vz`.
    pub fn rhs(&self, z: &[f64], vz: &[f64], p: &mut [f64]) {
        p.iter_mut().for_each(|v| *v = 0.0);
        for e in 0..self.e_dof.len() {
            let i = self.e_contact[e];
            p[self.e_dof[e]] += self.e_k[e] * z[i] + self.e_c[e] * vz[i];
        }
    }

    /// Every contact force ([`LinearVehicle::contact_force`]; with components
    /// [`LinearVehicle::rail_forces`], by channel) into `f`.
    pub fn contact_forces(&self, u: &[f64], ud: &[f64], z: &[f64], vz: &[f64], az: &[f64], f: &mut [f64]) {
        if self.nc > 1 {
            return self.rail_forces(u, ud, z, vz, az, f);
        }
        let n = f.len();
        let (q, mw, ks, cs) = (&self.static_load[..n], &self.wheel_mass[..n], &self.k_sum[..n], &self.c_sum[..n]);
        let (z, vz, az) = (&z[..n], &vz[..n], &az[..n]);
        for i in 0..n {
            f[i] = q[i] - mw[i] * az[i] - ks[i] * z[i] - cs[i] * vz[i];
        }
        for e in 0..self.e_dof.len() {
            let d = self.e_dof[e];
            f[self.e_contact[e]] += self.e_k[e] * u[d] + self.e_c[e] * ud[d];
        }
    }

    fn rail_forces(&self, u: &[f64], ud: &[f64], w: &[f64], wd: &[f64], wa: &[f64], f: &mut [f64]) {
        let (nc, na) = (self.nc, self.n_contacts());
        for i in 0..na {
            for a in 0..nc {
                let ch = a * na + i;
                let blk = &self.k_sum[(i * nc + a) * nc..(i * nc + a + 1) * nc];
                let cblk = &self.c_sum[(i * nc + a) * nc..(i * nc + a + 1) * nc];
                let mblk = &self.wheel_mass[(i * nc + a) * nc..(i * nc + a + 1) * nc];
                let mut x = self.static_load[ch];
                for b in 0..nc {
                    x -= mblk[b] * wa[b * na + i] + blk[b] * w[b * na + i] + cblk[b] * wd[b * na + i];
                }
                f[ch] = x;
            }
        }
        for e in 0..self.e_dof.len() {
            let d = self.e_dof[e];
            f[self.e_contact[e]] += self.e_k[e] * u[d] + self.e_c[e] * ud[d];
        }
    }
}

/// A vehicle model: turns a train (geometry, loads) and suspension data into a [`LinearVehicle`].
pub trait VehicleModel {
    /// Short name (`moving-load`, `sprung-mass`, `2dof`, `3dof`).
    fn name(&self) -> &'static str;
    /// Build the linear system for a whole train.
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle>;
}

/// The vehicle models by name (`moving-load`, `sprung-mass`, `2dof`, `3dof`, `27dof`), as used in
/// files, scenario tables and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum VehicleModelKind {
    /// [`MovingLoad`].
    #[serde(rename = "moving-load", alias = "ml")]
    #[cfg_attr(feature = "clap", value(name = "moving-load", alias = "ml"))]
    MovingLoad,
    /// [`SprungMass`].
    #[serde(rename = "sprung-mass", alias = "1dof")]
    #[cfg_attr(feature = "clap", value(name = "sprung-mass", alias = "1dof"))]
    SprungMass,
    /// [`TwoDof`].
    #[serde(rename = "2dof")]
    #[cfg_attr(feature = "clap", value(name = "2dof"))]
    TwoDof,
    /// [`ThreeDof`].
    #[serde(rename = "3dof")]
    #[cfg_attr(feature = "clap", value(name = "3dof"))]
    ThreeDof,
    /// [`crate::vehicle3d::Spatial`]: the 27-DOF car in 3D (lateral, roll and yaw too).
    #[serde(rename = "27dof", alias = "3d")]
    #[cfg_attr(feature = "clap", value(name = "27dof", alias = "3d"))]
    Spatial,
}

impl VehicleModelKind {
    /// Every kind, in order of growing detail.
    pub const ALL: [Self; 5] = [Self::MovingLoad, Self::SprungMass, Self::TwoDof, Self::ThreeDof, Self::Spatial];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::MovingLoad => "moving-load",
            Self::SprungMass => "sprung-mass",
            Self::TwoDof => "2dof",
            Self::ThreeDof => "3dof",
            Self::Spatial => "27dof",
        }
    }

    /// The model.
    pub fn model(self) -> Box<dyn VehicleModel> {
        match self {
            Self::MovingLoad => Box::new(MovingLoad),
            Self::SprungMass => Box::new(SprungMass),
            Self::TwoDof => Box::new(TwoDof),
            Self::ThreeDof => Box::new(ThreeDof),
            Self::Spatial => Box::new(crate::vehicle3d::Spatial),
        }
    }
}

impl std::fmt::Display for VehicleModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for VehicleModelKind {
    type Err = crate::CoreError;
    fn from_str(name: &str) -> Result<Self> {
        match name {
            "moving-load" | "ml" => Ok(Self::MovingLoad),
            "sprung-mass" | "1dof" => Ok(Self::SprungMass),
            "2dof" => Ok(Self::TwoDof),
            "3dof" => Ok(Self::ThreeDof),
            "27dof" | "3d" => Ok(Self::Spatial),
            _ => Err(crate::CoreError::Unknown {
                kind: "vehicle model".into(),
                name: name.into(),
                known: Self::ALL.map(Self::name).join(", "),
            }),
        }
    }
}

/// The model by name (see [`VehicleModelKind`]).
pub fn model_by_name(name: &str) -> Result<Box<dyn VehicleModel>> {
    Ok(name.parse::<VehicleModelKind>()?.model())
}

/// Moving loads.
#[derive(Debug, Clone, Copy)]
pub struct MovingLoad;
/// Sprung mass per axle.
#[derive(Debug, Clone, Copy)]
pub struct SprungMass;
/// Body bounce + pitch per vehicle.
#[derive(Debug, Clone, Copy)]
pub struct TwoDof;
/// The seed's 3-DOF car, generalised.
#[derive(Debug, Clone, Copy)]
pub struct ThreeDof;

/// An internal spring–damper: the relative displacement `Σ wᵢ u_dofᵢ`, stiffness, damping.
pub(crate) type InternalSpring = (Vec<(usize, f64)>, f64, f64);

pub(crate) struct Builder {
    pub(crate) mass: Vec<f64>,
    pub(crate) names: Vec<String>,
    pub(crate) k: Vec<InternalSpring>,
    pub(crate) contacts: Vec<Contact>,
}

impl Builder {
    pub(crate) fn new(train: &Train, wheel_mass: impl Fn(usize) -> f64) -> Self {
        let first = train.axles[0].offset;
        let contacts = train.axles.iter().enumerate().map(|(i, a)| Contact::vertical(a.offset - first, a.load, wheel_mass(i))).collect();
        Self { mass: vec![], names: vec![], k: vec![], contacts }
    }
    pub(crate) fn dof(&mut self, m: f64, name: String) -> usize {
        self.mass.push(m);
        self.names.push(name);
        self.mass.len() - 1
    }
    pub(crate) fn finish(self, model: &str, body_dofs: Vec<Option<usize>>) -> Result<LinearVehicle> {
        let n = self.mass.len();
        for (i, m) in self.mass.iter().enumerate() {
            if !(m.is_finite() && *m > 0.0) {
                return Err(invalid(
                    format!("mass of {}", self.names[i]),
                    m,
                    "must be > 0 (axle loads too small for the bogie and wheelset masses?)",
                ));
            }
        }
        let mut km = DMatrix::zeros(n, n);
        let mut cm = DMatrix::zeros(n, n);
        for (g, k, c) in &self.k {
            for &(a, wa) in g {
                for &(b, wb) in g {
                    km[(a, b)] += k * wa * wb;
                    cm[(a, b)] += c * wa * wb;
                }
            }
        }
        for ct in &self.contacts {
            for s in &ct.springs {
                for &(a, wa) in &s.g {
                    for &(b, wb) in &s.g {
                        km[(a, b)] += s.k * wa * wb;
                        cm[(a, b)] += s.c * wa * wb;
                    }
                }
            }
        }
        Ok(LinearVehicle {
            model: model.into(),
            m: DMatrix::from_diagonal(&nalgebra::DVector::from_vec(self.mass)),
            c: cm,
            k: km,
            dof_names: self.names,
            contacts: self.contacts,
            body_dofs,
            components: 1,
            body_lateral: vec![],
        })
    }
}

pub(crate) fn validate(train: &Train, susp: &Suspensions) -> Result<()> {
    if train.axles.is_empty() {
        return Err(invalid("train.axles", 0, "a train needs at least one axle"));
    }
    susp.locomotive.validate("suspension.locomotive")?;
    susp.car.validate("suspension.car")?;
    susp.wagon.validate("suspension.wagon")
}

/// The wheelset mass of every axle, by its vehicle's kind.
pub(crate) fn wheel_masses(train: &Train, susp: &Suspensions) -> Vec<f64> {
    train.axles.iter().map(|a| susp.for_role(train.vehicles[a.vehicle].role).wheel_mass).collect()
}

/// Body masses per vehicle (see module docs).
pub(crate) fn body_masses(train: &Train, susp: &Suspensions) -> Vec<f64> {
    let mut m = train.vehicle_static_mass();
    for b in train.bogies() {
        for &v in &b.vehicles {
            let s = susp.for_role(train.vehicles[v].role);
            let share = 1.0 / b.vehicles.len() as f64;
            if !b.is_lone_wheelset() {
                m[v] -= s.bogie_mass * share;
            }
            m[v] -= s.wheel_mass * b.axles.len() as f64 * share;
        }
    }
    if let Some(b) = &train.body_mass {
        for (v, mv) in m.iter_mut().enumerate() {
            if let Some(x) = b.get(v).filter(|x| x.is_finite()) {
                *mv = *x;
            }
        }
    }
    m
}

fn series(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        a * b / (a + b)
    }
}

impl VehicleModel for MovingLoad {
    fn name(&self) -> &'static str {
        "moving-load"
    }
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let b = Builder::new(train, |_| 0.0);
        let nv = train.vehicles.len();
        b.finish(self.name(), vec![None; nv])
    }
}

/// Per-axle series spring of primary and the axle's share of the secondary stage.
fn axle_series(train: &Train, susp: &Suspensions) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0); train.axles.len()];
    for b in train.bogies() {
        let s = susp.for_role(train.vehicles[b.vehicles[0]].role);
        let n = b.axles.len() as f64;
        for &i in &b.axles {
            out[i] = if b.is_lone_wheelset() { (s.kp, s.cp) } else { (series(s.kp, s.ks / n), series(s.cp, s.cs / n)) };
        }
    }
    out
}

impl VehicleModel for SprungMass {
    fn name(&self) -> &'static str {
        "sprung-mass"
    }
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let wm = wheel_masses(train, susp);
        let mut b = Builder::new(train, |i| wm[i]);
        let sp = axle_series(train, susp);
        for (i, a) in train.axles.iter().enumerate() {
            let d = b.dof(a.load / G - wm[i], format!("axle[{}].mass", i + 1));
            b.contacts[i].springs.push(ContactSpring::vertical(vec![(d, 1.0)], sp[i].0, sp[i].1));
        }
        b.finish(self.name(), vec![None; train.vehicles.len()])
    }
}

impl VehicleModel for TwoDof {
    fn name(&self) -> &'static str {
        "2dof"
    }
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let wm = wheel_masses(train, susp);
        let mut b = Builder::new(train, |i| wm[i]);
        let sp = axle_series(train, susp);
        let mut bodies = Vec::new();
        // body + bogie masses: the vehicle's static mass less its wheelsets
        let mut mass = train.vehicle_static_mass();
        for bg in train.bogies() {
            for &v in &bg.vehicles {
                mass[v] -= wm[bg.axles[0]] * bg.axles.len() as f64 / bg.vehicles.len() as f64;
            }
        }
        for v in 0..train.vehicles.len() {
            let s = susp.for_role(train.vehicles[v].role);
            let ax = train.vehicle_axles(v);
            let xc = ax.iter().map(|&i| train.axles[i].offset).sum::<f64>() / ax.len() as f64;
            let zb = b.dof(mass[v], format!("car[{}].body", v + 1));
            let pb = b.dof(mass[v] * s.pitch_gyration_sq, format!("car[{}].pitch", v + 1));
            bodies.push(Some(zb));
            // pitch θ positive when the rear end goes down: the point at offset a behind the
            // centre moves z + a·θ.
            for &i in &ax {
                let a = train.axles[i].offset - xc;
                b.contacts[i].springs.push(ContactSpring::vertical(vec![(zb, 1.0), (pb, a)], sp[i].0, sp[i].1));
            }
        }
        b.finish(self.name(), bodies)
    }
}

impl VehicleModel for ThreeDof {
    fn name(&self) -> &'static str {
        "3dof"
    }
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let wm = wheel_masses(train, susp);
        let mut b = Builder::new(train, |i| wm[i]);
        let body_m = body_masses(train, susp);
        let bodies: Vec<usize> = (0..train.vehicles.len()).map(|v| b.dof(body_m[v], format!("car[{}].body", v + 1))).collect();
        let mut count = vec![0usize; train.vehicles.len()];
        for bg in train.bogies() {
            let v0 = bg.vehicles[0];
            let s = *susp.for_role(train.vehicles[v0].role);
            if bg.is_lone_wheelset() {
                let i = bg.axles[0];
                b.contacts[i].springs.push(ContactSpring::vertical(vec![(bodies[v0], 1.0)], s.kp, s.cp));
                continue;
            }
            count[v0] += 1;
            let d = b.dof(s.bogie_mass, format!("car[{}].bogie[{}]", v0 + 1, count[v0]));
            for &i in &bg.axles {
                b.contacts[i].springs.push(ContactSpring::vertical(vec![(d, 1.0)], s.kp, s.cp));
            }
            let share = 1.0 / bg.vehicles.len() as f64;
            for &v in &bg.vehicles {
                b.k.push((vec![(d, 1.0), (bodies[v], -1.0)], s.ks * share, s.cs * share));
            }
        }
        b.finish(self.name(), bodies.into_iter().map(Some).collect())
    }
}

/// Convenience for tests and examples.
pub trait BuildDefault {
    /// Build with the default (ETR500Y) suspension data, panicking on error.
    fn build_default(&self, train: &Train) -> LinearVehicle;
}

impl<T: VehicleModel> BuildDefault for T {
    fn build_default(&self, train: &Train) -> LinearVehicle {
        self.build(train, &Suspensions::default()).expect("catalogue train builds")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sym_psd(a: &DMatrix<f64>) {
        assert!((a - a.transpose()).amax() <= 1e-9 * a.amax().max(1.0));
        let e = a.clone().symmetric_eigen();
        let scale = a.amax().max(1.0);
        assert!(e.eigenvalues.iter().all(|l| *l >= -1e-9 * scale), "eigenvalues {:?}", e.eigenvalues);
    }

    #[test]
    fn flat_coupling_equals_the_nested_form() {
        // same terms, summed in another order: equal to round-off (relative to the largest term)
        for name in Train::catalogue_names() {
            let t = Train::catalogue(&name).unwrap();
            for m in [&MovingLoad as &dyn VehicleModel, &SprungMass, &TwoDof, &ThreeDof] {
                let v = m.build(&t, &Suspensions::default()).unwrap();
                let f = FlatCoupling::new(&v);
                let (n, na) = (v.n_dof(), v.contacts.len());
                assert_eq!(f.n_contacts(), na);
                // arbitrary, distinct values
                let z: Vec<f64> = (0..na).map(|i| 1e-3 * ((i * 7 % 11) as f64 - 5.0)).collect();
                let vz: Vec<f64> = (0..na).map(|i| 1e-2 * ((i * 5 % 13) as f64 - 6.0)).collect();
                let az: Vec<f64> = (0..na).map(|i| 0.1 * ((i * 3 % 7) as f64 - 3.0)).collect();
                let u: Vec<f64> = (0..n).map(|d| 1e-3 * ((d * 3 % 17) as f64 - 8.0)).collect();
                let ud: Vec<f64> = (0..n).map(|d| 1e-2 * ((d * 11 % 19) as f64 - 9.0)).collect();
                let (mut p1, mut p2) = (vec![0.0; n], vec![1.0; n]);
                v.rhs(&z, &vz, &mut p1);
                f.rhs(&z, &vz, &mut p2);
                let scale = p1.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                for d in 0..n {
                    assert!((p1[d] - p2[d]).abs() <= 1e-14 * scale, "{name} {} dof {d}: {} vs {}", m.name(), p1[d], p2[d]);
                }
                let mut fz = vec![0.0; na];
                f.contact_forces(&u, &ud, &z, &vz, &az, &mut fz);
                for i in 0..na {
                    let a = v.contact_force(i, &u, &ud, z[i], vz[i], az[i]);
                    assert!(
                        (a - fz[i]).abs() <= 1e-14 * v.contacts[i].static_load.max(1.0),
                        "{name} {} contact {i}: {a} vs {}",
                        m.name(),
                        fz[i]
                    );
                }
            }
        }
    }

    #[test]
    fn three_dof_car_is_eq_4_3() {
        let t = Train::catalogue("etr500y").unwrap();
        let v = ThreeDof.build(&t, &Suspensions::default()).unwrap();
        assert_eq!(v.n_dof(), 30);
        let (kv, kvv) = (SuspensionData::ETR500Y_LOCOMOTIVE.kp, SuspensionData::ETR500Y_LOCOMOTIVE.ks);
        // dof 0 = body of car 1; bogies follow the 10 bodies
        let body = v.body_dofs[0].unwrap();
        let bogie = v.dof_names.iter().position(|n| n == "car[1].bogie[1]").unwrap();
        assert!((v.k[(body, body)] - 2.0 * kvv).abs() < 1e-6);
        assert!((v.k[(bogie, bogie)] - (2.0 * kv + kvv)).abs() < 1e-6);
        assert!((v.k[(bogie, body)] + kvv).abs() < 1e-6);
        assert!((v.m[(body, body)] - 55976.0).abs() < 1e-9);
    }

    #[test]
    fn matrices_symmetric_psd_and_rigid_body_modes() {
        for name in Train::catalogue_names() {
            let t = Train::catalogue(&name).unwrap();
            for model in [&ThreeDof as &dyn VehicleModel, &TwoDof, &SprungMass] {
                let v = model.build(&t, &Suspensions::default()).unwrap_or_else(|e| panic!("{name}/{}: {e}", model.name()));
                sym_psd(&v.k);
                sym_psd(&v.c);
                assert!(v.m.diagonal().iter().all(|m| *m > 0.0));
                // lifted off the rail: rigid translation (every DOF and wheelset moves by 1) is free
                let kf = v.free_free_stiffness();
                let n = v.n_dof();
                let ones =
                    nalgebra::DVector::from_fn(kf.nrows(), |i, _| if i < n && v.dof_names[i].ends_with("pitch") { 0.0 } else { 1.0 });
                assert!((&kf * &ones).amax() < 1e-6 * kf.amax(), "{name}/{}", model.name());
                sym_psd(&kf);
                // on the rail: positive definite (grounded through the contact springs)
                assert!(v.k.clone().cholesky().is_some(), "{name}/{} K not PD on rail", model.name());
            }
        }
    }

    #[test]
    fn static_axle_loads_on_rigid_rail() {
        let t = Train::catalogue("ec1-5").unwrap();
        let v = ThreeDof.build(&t, &Suspensions::default()).unwrap();
        let z = vec![0.0; v.n_dof()];
        for i in 0..v.contacts.len() {
            assert_eq!(v.contact_force(i, &z, &z, 0.0, 0.0, 0.0), t.axles[i].load);
        }
        // mass balance: vehicle masses + wheelsets = ΣQ/g
        let total: f64 = v.m.diagonal().sum() + v.contacts.iter().map(|c| c.wheel_mass).sum::<f64>();
        assert!((total - t.total_load() / G).abs() < 1e-6 * total);
    }
}
