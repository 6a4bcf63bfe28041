//! # The planar coupled passage, stepped with many right-hand sides
//!
//! The same equations and the same Newmark scheme (β, γ of [`NewmarkParams::default`], matrices at
//! the end of each step, `M a₀ = p₀` at rest) as the core's monolithic solver
//! (`vbi_core::solve::monolithic_passage`) for a modal bridge and a planar vehicle (one rail
//! component, some DOFs), solved by block elimination instead of a Cholesky factorisation of the
//! whole `(n_b + n_v)²` matrix every step — and for `K` load cases (columns) at once.
//!
//! ## Block elimination
//! With `h` the step, the effective matrix `A = M + γh C + βh² K` splits into the bridge's modes
//! (`b`) and the vehicle DOFs (`v`):
//! * `A_vv = M_v + γh C_v + βh² K_v` is **constant** (the contact springs' `kₛ gₛgₛᵀ` are in the
//!   vehicle's own K and C): factorised once per simulation, its inverse kept (sparse: zero
//!   blocks stay exactly zero);
//! * `A_bv = −Σᵢ yᵢ eᵢᵀ` with the constant `eᵢ = Σₛ (γh cₛ + βh² kₛ) gₛ` of contact i, `yᵢ` its
//!   mode shapes at the wheel (zero off the bridge);
//! * `A_bb = D_b + Σᵢ αᵢ yᵢyᵢᵀ`, `D_b = diag(1 + 2γhζⱼΩⱼ + βh²Ωⱼ²)`, `αᵢ = m_w,i + Σₛ (γh cₛ +
//!   βh² kₛ)`.
//!
//! So the Schur complement is `S = D_b + Y W Yᵀ` with the constant `W = diag α − E A_vv⁻¹ Eᵀ`
//! (contacts × contacts): per step only an `n_b × n_b` matrix (4 × 4) is formed and factorised,
//! and `a_b = S⁻¹ (r_b + Y E A_vv⁻¹ r_v)`, `a_v = A_vv⁻¹ r_v + A_vv⁻¹ Eᵀ Yᵀ a_b`. This is exact
//! algebra: it differs from the factorisation of the whole matrix by round-off only (the tests
//! compare it with the core's solver to 1e-10 of the response's peak,
//! `crates/vbi-update/tests/stepper.rs`).
//!
//! ## Many right-hand sides
//! The matrices depend on the train's position only, not on the loads, so `K` load cases share
//! every `S` and `A_vv⁻¹`: the state is `n × K`. Two kinds of columns need no work:
//! * a column that has had no load yet is exactly zero (the system starts at rest) — the track
//!   scan's dips are met by the leading axle in the order of their position, so the live columns
//!   are a prefix;
//! * once every axle has left the bridge the vehicles no longer act on it: the bridge's modes are
//!   stepped alone (their matrices are diagonal), the vehicles not at all (only bridge channels
//!   are recorded).
use crate::error::Result;
use nalgebra::DMatrix;
use vbi_core::newmark::NewmarkParams;
use vbi_core::vehicle::LinearVehicle;
use vbi_fe::modal::ModalModel;

/// A sparse matrix by rows: `rows[i] = [(j, value)]`.
type Sparse = Vec<Vec<(usize, f64)>>;

fn sparse(m: &DMatrix<f64>) -> Sparse {
    (0..m.nrows()).map(|i| (0..m.ncols()).filter(|&j| m[(i, j)] != 0.0).map(|j| (j, m[(i, j)])).collect()).collect()
}

/// A load on one column at one step, through contact `contact`: the rail profile under the wheel,
/// `(r, v r′, v² r″)` (see `vbi_core::track`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ProfileLoad {
    /// Column.
    pub col: usize,
    /// Contact.
    pub contact: usize,
    /// `(r, v r′, v² r″)`.
    pub r: (f64, f64, f64),
}

/// The coupled planar system, prepared for stepping (see module docs).
pub(crate) struct Planar<'a> {
    modal: &'a ModalModel,
    veh: &'a LinearVehicle,
    h: f64,
    nm: NewmarkParams,
    nb: usize,
    nv: usize,
    /// `D_b` and the bridge's modal damping and stiffness.
    d_b: Vec<f64>,
    c_b: Vec<f64>,
    k_b: Vec<f64>,
    c_v: Sparse,
    k_v: Sparse,
    /// `A_vv⁻¹`, sparse.
    a_vv_inv: Sparse,
    /// `M_v⁻¹` (for the initial acceleration), sparse.
    m_v_inv: Sparse,
    /// `eᵢ`, sparse over the vehicle DOFs.
    e: Sparse,
    /// `A_vv⁻¹ eᵢ`, sparse.
    b: Sparse,
    /// `W` (contacts × contacts).
    w: DMatrix<f64>,
}

/// Cholesky factor of a small SPD matrix in place (lower triangle, row-major), `false` if not SPD.
fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

fn cholesky_solve(l: &[f64], n: usize, x: &mut [f64]) {
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[i * n + k] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[k * n + i] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
}

fn inverse(m: DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    let n = m.nrows();
    let ch = nalgebra::Cholesky::new(m)
        .ok_or_else(|| vbi_core::CoreError::LinearAlgebra { what: what.into(), reason: "not positive definite".into() })?;
    Ok(ch.solve(&DMatrix::identity(n, n)))
}

impl<'a> Planar<'a> {
    /// `None` when the vehicle is not planar with DOFs (moving loads, spatial vehicles: the core's
    /// solver handles them).
    pub fn new(modal: &'a ModalModel, veh: &'a LinearVehicle, h: f64) -> Result<Option<Self>> {
        if veh.components != 1 || veh.is_moving_load() || veh.n_dof() == 0 || modal.lateral.is_some() {
            return Ok(None);
        }
        let nm = NewmarkParams::default();
        let (g, b) = (nm.gamma * h, nm.beta * h * h);
        let (nb, nv, na) = (modal.n_modes(), veh.n_dof(), veh.contacts.len());
        let c_b: Vec<f64> = (0..nb).map(|j| 2.0 * modal.zeta[j] * modal.omega[j]).collect();
        let k_b: Vec<f64> = modal.omega.iter().map(|w| w * w).collect();
        let d_b = (0..nb).map(|j| 1.0 + g * c_b[j] + b * k_b[j]).collect();
        let a_vv = &veh.m + &veh.c * g + &veh.k * b;
        let a_vv_inv = inverse(a_vv, "vehicle block of the effective matrix")?;
        let m_v_inv = inverse(veh.m.clone(), "vehicle mass matrix")?;
        let mut e_dense = DMatrix::<f64>::zeros(na, nv);
        let mut alpha = vec![0.0; na];
        for (i, ct) in veh.contacts.iter().enumerate() {
            alpha[i] = ct.wheel_mass;
            for s in &ct.springs {
                let f = g * s.c + b * s.k;
                alpha[i] += f;
                for &(d, wd) in &s.g {
                    e_dense[(i, d)] += f * wd;
                }
            }
        }
        let b_dense = &a_vv_inv * e_dense.transpose(); // nv × na
        let mut w = -(&e_dense * &b_dense);
        for i in 0..na {
            w[(i, i)] += alpha[i];
        }
        Ok(Some(Self {
            modal,
            veh,
            h,
            nm,
            nb,
            nv,
            d_b,
            c_b,
            k_b,
            c_v: sparse(&veh.c),
            k_v: sparse(&veh.k),
            a_vv_inv: sparse(&a_vv_inv),
            m_v_inv: sparse(&m_v_inv),
            e: sparse(&e_dense),
            b: sparse(&b_dense.transpose()),
            w,
        }))
    }

    /// Step `cols` load cases over `n` samples (`n − 1` steps of `h`), the first axle at
    /// `x0 + speed·t`. `statics`: column 0 carries the axles' static loads. `profile(t, xs, out)`
    /// pushes the profile loads at time t (contact positions `xs`). `record(step, col, q, q̈)` is
    /// called with the bridge's modal coordinates of every column that is not identically zero
    /// (the others are zero at that step).
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &self,
        cols: usize,
        n: usize,
        speed: f64,
        x0: f64,
        statics: bool,
        mut profile: impl FnMut(f64, &[f64], &mut Vec<ProfileLoad>),
        mut record: impl FnMut(usize, usize, &[f64], &[f64]),
    ) -> Result<()> {
        let mut w = Work::new(self, cols);
        let mut departed = false;
        for step in 0..n {
            let t = step as f64 * self.h;
            w.contacts(self, x0 + speed * t);
            let x_end = self.modal.track_range().1;
            departed = departed || w.xs.iter().all(|&xi| xi > x_end);
            if departed {
                // the bridge alone: p = 0, diagonal matrices
                for k in 0..w.live {
                    w.free_bridge(self, k);
                    let o = k * w.nn;
                    record(step, k, &w.x[o..o + self.nb], &w.a[o..o + self.nb]);
                }
                continue;
            }
            w.loads.clear();
            profile(t, &w.xs, &mut w.loads);
            w.live = w.assemble_loads(self, statics);
            w.bridge_block(self, step == 0, t)?;
            for k in 0..w.live {
                if step == 0 {
                    w.initial_acceleration(self, k);
                } else {
                    w.step_column(self, k);
                }
                let o = k * w.nn;
                record(step, k, &w.x[o..o + self.nb], &w.a[o..o + self.nb]);
            }
        }
        Ok(())
    }
}

/// The buffers of [`Planar::run`]: the state of every load case (`x`, `v`, `a`, `p`, `nn` per
/// column), the contacts' shapes at this step (`y`, `na × nb`) and the factorised bridge block.
struct Work {
    nn: usize,
    live: usize,
    is_on: Vec<bool>,
    hint: Vec<usize>,
    x: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    p: Vec<f64>,
    y: Vec<f64>,
    on: Vec<usize>,
    xs: Vec<f64>,
    loads: Vec<ProfileLoad>,
    s_mat: Vec<f64>,
    yw: Vec<f64>,
    xp: Vec<f64>,
    vp: Vec<f64>,
    rb: Vec<f64>,
    rv: Vec<f64>,
    u: Vec<f64>,
    zi: Vec<f64>,
    vzi: Vec<f64>,
    eu: Vec<f64>,
    ya: Vec<f64>,
}

impl Work {
    fn new(s: &Planar, cols: usize) -> Self {
        let (nb, nv) = (s.nb, s.nv);
        let nn = nb + nv;
        let na = s.veh.contacts.len();
        Self {
            nn,
            live: 0,
            is_on: vec![false; na],
            hint: vec![0; na],
            x: vec![0.0; nn * cols],
            v: vec![0.0; nn * cols],
            a: vec![0.0; nn * cols],
            p: vec![0.0; nn * cols],
            y: vec![0.0; na * nb],
            on: Vec::with_capacity(na),
            xs: vec![0.0; na],
            loads: Vec::new(),
            s_mat: vec![0.0; nb * nb],
            yw: vec![0.0; na * nb],
            xp: vec![0.0; nn],
            vp: vec![0.0; nn],
            rb: vec![0.0; nb],
            rv: vec![0.0; nv],
            u: vec![0.0; nv],
            zi: vec![0.0; na],
            vzi: vec![0.0; na],
            eu: vec![0.0; na],
            ya: vec![0.0; na],
        }
    }

    /// The contacts on the bridge (`on`) and their shapes (`y`), the first axle at `x_first`.
    fn contacts(&mut self, s: &Planar, x_first: f64) {
        let nb = s.nb;
        let (x_start, x_end) = s.modal.track_range();
        self.on.clear();
        for (i, ct) in s.veh.contacts.iter().enumerate() {
            self.xs[i] = x_first - ct.offset;
            let yi = &mut self.y[i * nb..(i + 1) * nb];
            // off the track the shapes are zero (what `shape_at` gives there, without the search)
            self.is_on[i] = (x_start..=x_end).contains(&self.xs[i]) && s.modal.shape_at_near(self.xs[i], &mut self.hint[i], yi);
            if self.is_on[i] {
                self.on.push(i);
            } else {
                yi.iter_mut().for_each(|q| *q = 0.0);
            }
        }
    }

    /// One step of the free bridge, column `k` (after the train has left).
    fn free_bridge(&mut self, s: &Planar, k: usize) {
        let (h, beta, gamma) = (s.h, s.nm.beta, s.nm.gamma);
        let o = k * self.nn;
        for j in 0..s.nb {
            let xpj = self.x[o + j] + h * self.v[o + j] + h * h * (0.5 - beta) * self.a[o + j];
            let vpj = self.v[o + j] + h * (1.0 - gamma) * self.a[o + j];
            let aj = -(s.c_b[j] * vpj + s.k_b[j] * xpj) / s.d_b[j];
            self.a[o + j] = aj;
            self.x[o + j] = xpj + beta * h * h * aj;
            self.v[o + j] = vpj + gamma * h * aj;
        }
    }

    /// The load vectors `p` of every column this step (static loads in column 0, the profile
    /// loads in theirs); returns how many columns are live from now on.
    fn assemble_loads(&mut self, s: &Planar, statics: bool) -> usize {
        let (nb, nn) = (s.nb, self.nn);
        let mut new_live = self.live;
        if statics && !self.on.is_empty() {
            new_live = new_live.max(1);
        }
        for l in &self.loads {
            if l.r != (0.0, 0.0, 0.0) {
                new_live = new_live.max(l.col + 1);
            }
        }
        self.p[..new_live * nn].iter_mut().for_each(|q| *q = 0.0);
        if statics {
            for &i in &self.on {
                let q = s.veh.contacts[i].static_load;
                for j in 0..nb {
                    self.p[j] += self.y[i * nb + j] * q;
                }
            }
        }
        for l in &self.loads {
            if l.r == (0.0, 0.0, 0.0) {
                continue;
            }
            let ct = &s.veh.contacts[l.contact];
            let (r, vr, ar) = l.r;
            let o = l.col * nn;
            let mut fb = -ct.wheel_mass * ar;
            for sp in &ct.springs {
                let f = sp.k * r + sp.c * vr;
                fb -= f;
                for &(d, wd) in &sp.g {
                    self.p[o + nb + d] += wd * f;
                }
            }
            if self.is_on[l.contact] {
                for j in 0..nb {
                    self.p[o + j] += self.y[l.contact * nb + j] * fb;
                }
            }
        }
        new_live
    }

    /// `S = D_b + Y W Yᵀ` over the contacts on the bridge (at t = 0 the mass matrix's block),
    /// factorised.
    fn bridge_block(&mut self, s: &Planar, first: bool, t: f64) -> Result<()> {
        let nb = s.nb;
        let (y, sm) = (&self.y, &mut self.s_mat);
        sm.iter_mut().for_each(|q| *q = 0.0);
        for j in 0..nb {
            sm[j * nb + j] = if first { 1.0 } else { s.d_b[j] };
        }
        if first {
            for &i in &self.on {
                let m = s.veh.contacts[i].wheel_mass;
                for r in 0..nb {
                    for c in 0..nb {
                        sm[r * nb + c] += m * y[i * nb + r] * y[i * nb + c];
                    }
                }
            }
        } else {
            // yw[i] = Σ_l W_il y_l
            for &i in &self.on {
                for j in 0..nb {
                    self.yw[i * nb + j] = self.on.iter().map(|&l| s.w[(i, l)] * y[l * nb + j]).sum();
                }
            }
            for &i in &self.on {
                for r in 0..nb {
                    for c in 0..nb {
                        sm[r * nb + c] += y[i * nb + r] * self.yw[i * nb + c];
                    }
                }
            }
        }
        if !cholesky(sm, nb) {
            return Err(vbi_core::CoreError::LinearAlgebra {
                what: format!("bridge block of the effective matrix at t = {t}"),
                reason: "not positive definite".into(),
            }
            .into());
        }
        Ok(())
    }

    /// `M a₀ = p₀` for column `k` (at rest).
    fn initial_acceleration(&mut self, s: &Planar, k: usize) {
        let (nb, o) = (s.nb, k * self.nn);
        self.rb.copy_from_slice(&self.p[o..o + nb]);
        cholesky_solve(&self.s_mat, nb, &mut self.rb);
        self.a[o..o + nb].copy_from_slice(&self.rb);
        for d in 0..s.nv {
            self.a[o + nb + d] = s.m_v_inv[d].iter().map(|&(e, w)| w * self.p[o + nb + e]).sum();
        }
    }

    /// One Newmark step of column `k` by block elimination (see module docs).
    fn step_column(&mut self, s: &Planar, k: usize) {
        let (nb, nv, nn) = (s.nb, s.nv, self.nn);
        let (h, beta, gamma) = (s.h, s.nm.beta, s.nm.gamma);
        let o = k * nn;
        for d in 0..nn {
            self.xp[d] = self.x[o + d] + h * self.v[o + d] + h * h * (0.5 - beta) * self.a[o + d];
            self.vp[d] = self.v[o + d] + h * (1.0 - gamma) * self.a[o + d];
        }
        self.residual(s, o);
        // u = A_vv⁻¹ r_v; S a_b = r_b + Y E u; a_v = u + B Yᵀ a_b
        for d in 0..nv {
            self.u[d] = s.a_vv_inv[d].iter().map(|&(e, w)| w * self.rv[e]).sum();
        }
        for &i in &self.on {
            self.eu[i] = s.e[i].iter().map(|&(d, w)| w * self.u[d]).sum();
            for j in 0..nb {
                self.rb[j] += self.y[i * nb + j] * self.eu[i];
            }
        }
        cholesky_solve(&self.s_mat, nb, &mut self.rb);
        for &i in &self.on {
            self.ya[i] = self.y[i * nb..(i + 1) * nb].iter().zip(&self.rb).map(|(a, b)| a * b).sum();
        }
        for &i in &self.on {
            for &(d, w) in &s.b[i] {
                self.u[d] += w * self.ya[i];
            }
        }
        self.a[o..o + nb].copy_from_slice(&self.rb);
        self.a[o + nb..o + nn].copy_from_slice(&self.u);
        for d in 0..nn {
            self.x[o + d] = self.xp[d] + beta * h * h * self.a[o + d];
            self.v[o + d] = self.vp[d] + gamma * h * self.a[o + d];
        }
    }

    /// `r = p − C vp − K xp` of the column at offset `o`, the contact springs included.
    fn residual(&mut self, s: &Planar, o: usize) {
        let nb = s.nb;
        let (xp, vp) = (&self.xp, &self.vp);
        for j in 0..nb {
            self.rb[j] = self.p[o + j] - s.c_b[j] * vp[j] - s.k_b[j] * xp[j];
        }
        for d in 0..s.nv {
            let cv: f64 = s.c_v[d].iter().map(|&(e, w)| w * vp[nb + e]).sum();
            let kv: f64 = s.k_v[d].iter().map(|&(e, w)| w * xp[nb + e]).sum();
            self.rv[d] = self.p[o + nb + d] - cv - kv;
        }
        for &i in &self.on {
            let yi = &self.y[i * nb..(i + 1) * nb];
            self.zi[i] = yi.iter().zip(&xp[..nb]).map(|(a, b)| a * b).sum();
            self.vzi[i] = yi.iter().zip(&vp[..nb]).map(|(a, b)| a * b).sum();
            let mut xi = 0.0;
            for sp in &s.veh.contacts[i].springs {
                let (mut gx, mut gv) = (0.0, 0.0);
                for &(d, wd) in &sp.g {
                    gx += wd * xp[nb + d];
                    gv += wd * vp[nb + d];
                    self.rv[d] += wd * (sp.c * self.vzi[i] + sp.k * self.zi[i]);
                }
                xi += sp.c * (self.vzi[i] - gv) + sp.k * (self.zi[i] - gx);
            }
            for j in 0..nb {
                self.rb[j] -= yi[j] * xi;
            }
        }
    }
}
