//! Reference models for tests, kept beside the library as diffsol keeps its test models: the
//! 27-DOF car of the seed's chapter 8 assembled on its own ([`Car3d`]), from its data
//! ([`Car3dData`], seed Table 8.1) and geometry ([`Car3dGeometry`]), by the same energy as
//! `crate::vehicle3d` (see its module docs for the derivation). The tests check the `27dof`
//! vehicle model of a whole train ([`crate::vehicle3d::Spatial`]) against it, and its invariants
//! (symmetry, positive semi-definiteness, rigid-body modes, the static limit) on it.
use crate::error::{invalid, Result};
use crate::vehicle3d::{body_point, wheel_point, BODY_DOFS, WHEEL_DOFS};
use nalgebra::DMatrix;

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

/// Number of body DOFs (car body and two bogies).
pub const N_BODY: usize = 15;
/// Number of DOFs.
pub const N_DOF: usize = 27;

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
