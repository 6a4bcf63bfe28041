//! The vehicle FMU's flat coupling: the contact springs of a [`LinearVehicle`] as flat arrays
//! per channel, for the per-step force and stiffness evaluations.
use super::linear::LinearVehicle;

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
