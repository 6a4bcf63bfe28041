//! A vehicle as a linear system: mass, stiffness and damping over its DOFs, its contacts with the
//! rail, and what the solvers need of it.
use super::contact::{Contact, ContactSpring};
use crate::G;
use nalgebra::DMatrix;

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
