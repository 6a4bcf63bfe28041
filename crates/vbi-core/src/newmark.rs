//! Newmark-β time integration.
//!
//! For `M ü + C u̇ + K u = p(t)` with step `h`, the Newmark relations
//!
//! ```text
//!   u₊ = u + h u̇ + h² [(½ − β) ü + β ü₊]
//!   u̇₊ = u̇ + h [(1 − γ) ü + γ ü₊]
//! ```
//!
//! are substituted into the equation of motion at the **end** of the step, giving the
//! acceleration form `(M + γhC + βh²K) ü₊ = p₊ − C ũ̇ − K ũ` with the predictors
//! `ũ = u + hu̇ + h²(½ − β)ü`, `ũ̇ = u̇ + h(1 − γ)ü`. The effective matrix is factorised once
//! when `M, C, K` and `h` are constant ([`Newmark`]). The same form, with the matrix rebuilt every
//! step, is used by the monolithic solver whose matrices change as the train moves.
//!
//! Defaults: average acceleration, β = ¼, γ = ½: unconditionally stable, second order, no numerical
//! damping, conserves the energy of an undamped linear system exactly; the period error grows like
//! `(ωh)²/12`. Only the unconditionally stable family `2β ≥ γ ≥ ½` is accepted.
use crate::error::{invalid, positive, CoreError, Result};
use nalgebra::{DMatrix, DVector};

/// Newmark parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewmarkParams {
    /// β.
    pub beta: f64,
    /// γ.
    pub gamma: f64,
}

impl Default for NewmarkParams {
    fn default() -> Self {
        Self { beta: 0.25, gamma: 0.5 }
    }
}

impl NewmarkParams {
    /// Validated parameters: requires `2β ≥ γ ≥ ½` (unconditional stability) and `β ≤ 1`.
    pub fn new(beta: f64, gamma: f64) -> Result<Self> {
        if !gamma.is_finite() || !(0.5..=1.0).contains(&gamma) {
            return Err(invalid("newmark.gamma", gamma, "must be in [0.5, 1] (γ < ½ is unstable)"));
        }
        if !beta.is_finite() || beta > 1.0 || 2.0 * beta < gamma - 1e-15 {
            return Err(invalid("newmark.beta", beta, format!("must satisfy γ/2 = {} ≤ β ≤ 1 for unconditional stability", gamma / 2.0)));
        }
        Ok(Self { beta, gamma })
    }

    /// Predictors `(ũ, ũ̇)` of one step of size `h`.
    #[inline]
    pub fn predict(&self, h: f64, u: f64, v: f64, a: f64) -> (f64, f64) {
        (u + h * v + h * h * (0.5 - self.beta) * a, v + h * (1.0 - self.gamma) * a)
    }

    /// Correctors: `(u₊, u̇₊)` from the predictors and the new acceleration.
    #[inline]
    pub fn correct(&self, h: f64, up: f64, vp: f64, a_new: f64) -> (f64, f64) {
        (up + self.beta * h * h * a_new, vp + self.gamma * h * a_new)
    }
}

/// State of a discrete system: displacement, velocity, acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// u.
    pub u: DVector<f64>,
    /// u̇.
    pub v: DVector<f64>,
    /// ü.
    pub a: DVector<f64>,
}

impl State {
    /// Zero state of size n.
    pub fn zeros(n: usize) -> Self {
        Self { u: DVector::zeros(n), v: DVector::zeros(n), a: DVector::zeros(n) }
    }
}

/// A factorised linear solve (Cholesky when SPD, LU otherwise).
#[derive(Debug, Clone)]
pub enum Factor {
    /// Cholesky.
    Chol(nalgebra::Cholesky<f64, nalgebra::Dyn>),
    /// LU with partial pivoting.
    Lu(nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>),
}

impl Factor {
    /// Factorise `a`.
    pub fn new(a: DMatrix<f64>, what: &str) -> Result<Self> {
        if let Some(c) = a.clone().cholesky() {
            return Ok(Factor::Chol(c));
        }
        let lu = a.lu();
        if lu.is_invertible() {
            Ok(Factor::Lu(lu))
        } else {
            Err(CoreError::LinearAlgebra { what: what.into(), reason: "singular matrix".into() })
        }
    }

    /// Solve in place.
    pub fn solve_mut(&self, b: &mut DVector<f64>) {
        match self {
            Factor::Chol(c) => c.solve_mut(b),
            Factor::Lu(l) => {
                l.solve_mut(b);
            }
        }
    }
}

/// One independent block of DOFs (a connected component of the sparsity graph of M + C + K).
#[derive(Debug, Clone)]
struct Block {
    dofs: Vec<usize>,
    /// Row-major local C, K and the inverse of the effective matrix M + γhC + βh²K.
    c: Vec<f64>,
    k: Vec<f64>,
    eff_inv: Vec<f64>,
}

impl Block {
    /// ü of the block's DOFs: `E⁻¹ (p − C ṽ − K ũ)` (predictors ũ, ṽ), for a block of N DOFs.
    #[inline]
    fn solve<const N: usize>(&self, p: &[f64], up: &[f64], vp: &[f64], a: &mut [f64]) {
        let mut rhs = [0.0; N];
        let (mut lu, mut lv) = ([0.0; N], [0.0; N]);
        for r in 0..N {
            let i = self.dofs[r];
            rhs[r] = p[i];
            lu[r] = up[i];
            lv[r] = vp[i];
        }
        for r in 0..N {
            for q in 0..N {
                rhs[r] -= self.c[r * N + q] * lv[q] + self.k[r * N + q] * lu[q];
            }
        }
        for r in 0..N {
            let mut x = 0.0;
            for q in 0..N {
                x += self.eff_inv[r * N + q] * rhs[q];
            }
            a[self.dofs[r]] = x;
        }
    }

    /// The same for any size, with a work vector.
    fn solve_any(&self, p: &[f64], up: &[f64], vp: &[f64], a: &mut [f64], rhs: &mut [f64]) {
        let nb = self.dofs.len();
        for (r, &i) in self.dofs.iter().enumerate() {
            let mut acc = p[i];
            for (q, &j) in self.dofs.iter().enumerate() {
                acc -= self.c[r * nb + q] * vp[j] + self.k[r * nb + q] * up[j];
            }
            rhs[r] = acc;
        }
        for (r, &i) in self.dofs.iter().enumerate() {
            let mut x = 0.0;
            for q in 0..nb {
                x += self.eff_inv[r * nb + q] * rhs[q];
            }
            a[i] = x;
        }
    }
}

/// Newmark integrator for constant `M, C, K` and step `h`.
///
/// The DOFs are split into the connected components of the sparsity pattern of `M + C + K`
/// (for a train: one component per vehicle, or per articulated set), and the effective matrix of
/// each component is factorised (Cholesky, or LU if not SPD) and inverted once: a step costs one
/// small dense product per component and allocates nothing.
#[derive(Debug, Clone)]
pub struct Newmark {
    /// Parameters.
    pub params: NewmarkParams,
    /// Step (s).
    pub h: f64,
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    blocks: Vec<Block>,
    m_fac: Factor,
    up: Vec<f64>,
    vp: Vec<f64>,
    rhs: Vec<f64>,
}

fn components(a: &DMatrix<f64>) -> Vec<Vec<usize>> {
    let n = a.nrows();
    let mut comp = vec![usize::MAX; n];
    let mut out = Vec::new();
    for s in 0..n {
        if comp[s] != usize::MAX {
            continue;
        }
        let id = out.len();
        let mut stack = vec![s];
        comp[s] = id;
        let mut members = Vec::new();
        while let Some(i) = stack.pop() {
            members.push(i);
            for j in 0..n {
                if comp[j] == usize::MAX && (a[(i, j)] != 0.0 || a[(j, i)] != 0.0) {
                    comp[j] = id;
                    stack.push(j);
                }
            }
        }
        members.sort_unstable();
        out.push(members);
    }
    out
}

impl Newmark {
    /// Build and factorise.
    pub fn new(m: DMatrix<f64>, c: DMatrix<f64>, k: DMatrix<f64>, h: f64, params: NewmarkParams) -> Result<Self> {
        positive("dt", h)?;
        let n = m.nrows();
        for (name, x) in [("M", &m), ("C", &c), ("K", &k)] {
            if x.nrows() != n || x.ncols() != n {
                return Err(invalid(name, format!("{}x{}", x.nrows(), x.ncols()), format!("must be {n}x{n}")));
            }
            if x.iter().any(|v| !v.is_finite()) {
                return Err(invalid(name, "non-finite entry", "matrices must be finite"));
            }
        }
        let pattern = m.abs() + c.abs() + k.abs();
        let mut blocks = Vec::new();
        for dofs in components(&pattern) {
            let nb = dofs.len();
            let sub = |x: &DMatrix<f64>| DMatrix::from_fn(nb, nb, |i, j| x[(dofs[i], dofs[j])]);
            let (mb, cb, kb) = (sub(&m), sub(&c), sub(&k));
            let eff = Factor::new(&mb + &cb * (params.gamma * h) + &kb * (params.beta * h * h), "Newmark effective matrix")?;
            let mut inv = DMatrix::<f64>::zeros(nb, nb);
            for j in 0..nb {
                let mut e = DVector::zeros(nb);
                e[j] = 1.0;
                eff.solve_mut(&mut e);
                inv.set_column(j, &e);
            }
            let flat = |x: &DMatrix<f64>| (0..nb * nb).map(|q| x[(q / nb, q % nb)]).collect::<Vec<f64>>();
            blocks.push(Block { c: flat(&cb), k: flat(&kb), eff_inv: flat(&inv), dofs });
        }
        let m_fac = Factor::new(m.clone(), "mass matrix")?;
        Ok(Self { params, h, m, c, k, blocks, m_fac, up: vec![0.0; n], vp: vec![0.0; n], rhs: vec![0.0; n] })
    }

    /// Initial state from u₀, u̇₀ and p₀: ü₀ = M⁻¹(p₀ − C u̇₀ − K u₀).
    pub fn initial(&self, u0: DVector<f64>, v0: DVector<f64>, p0: &DVector<f64>) -> State {
        let mut a = p0 - &self.c * &v0 - &self.k * &u0;
        self.m_fac.solve_mut(&mut a);
        State { u: u0, v: v0, a }
    }

    /// Advance one step with the load at the end of the step, `p₊` (any slice of length n).
    pub fn step(&mut self, s: &mut State, p_new: &[f64]) {
        let (h, b, g) = (self.h, self.params.beta, self.params.gamma);
        let n = s.u.len();
        for i in 0..n {
            self.up[i] = s.u[i] + h * s.v[i] + h * h * (0.5 - b) * s.a[i];
            self.vp[i] = s.v[i] + h * (1.0 - g) * s.a[i];
        }
        for blk in &self.blocks {
            // zero predictors and zero load give exactly ü = 0: skip the block (a train's
            // vehicles at rest before the bridge)
            let idle = blk.dofs.iter().all(|&i| p_new[i] == 0.0 && self.up[i] == 0.0 && self.vp[i] == 0.0);
            if idle {
                for &i in &blk.dofs {
                    s.a[i] = 0.0;
                }
                continue;
            }
            match blk.dofs.len() {
                1 => blk.solve::<1>(p_new, &self.up, &self.vp, s.a.as_mut_slice()),
                2 => blk.solve::<2>(p_new, &self.up, &self.vp, s.a.as_mut_slice()),
                3 => blk.solve::<3>(p_new, &self.up, &self.vp, s.a.as_mut_slice()),
                4 => blk.solve::<4>(p_new, &self.up, &self.vp, s.a.as_mut_slice()),
                5 => blk.solve::<5>(p_new, &self.up, &self.vp, s.a.as_mut_slice()),
                _ => blk.solve_any(p_new, &self.up, &self.vp, s.a.as_mut_slice(), &mut self.rhs),
            }
        }
        for i in 0..n {
            s.u[i] = self.up[i] + b * h * h * s.a[i];
            s.v[i] = self.vp[i] + g * h * s.a[i];
        }
    }

    /// Number of independent blocks.
    pub fn n_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// Total mechanical energy `½u̇ᵀMu̇ + ½uᵀKu`.
    pub fn energy(&self, s: &State) -> f64 {
        0.5 * s.v.dot(&(&self.m * &s.v)) + 0.5 * s.u.dot(&(&self.k * &s.u))
    }
}

/// Newmark for uncoupled modal equations `q̈ + 2νΩ q̇ + Ω² q = f` (diagonal, one scalar per mode).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalNewmark {
    /// Parameters.
    pub params: NewmarkParams,
    /// Step (s).
    pub h: f64,
    /// Ω (rad/s).
    pub omega: Vec<f64>,
    /// Modal damping ratios (the seed's ν).
    pub zeta: Vec<f64>,
    inv_eff: Vec<f64>,
}

impl ModalNewmark {
    /// Build for given Ω, ν and step.
    pub fn new(omega: Vec<f64>, zeta: Vec<f64>, h: f64, params: NewmarkParams) -> Result<Self> {
        positive("dt", h)?;
        let inv_eff =
            omega.iter().zip(&zeta).map(|(w, z)| 1.0 / (1.0 + params.gamma * h * 2.0 * z * w + params.beta * h * h * w * w)).collect();
        Ok(Self { params, h, omega, zeta, inv_eff })
    }

    /// Accelerations at rest-free start: `q̈ = f − 2νΩq̇ − Ω²q`.
    pub fn initial_acceleration(&self, q: &[f64], qd: &[f64], f: &[f64], qdd: &mut [f64]) {
        for j in 0..self.omega.len() {
            let w = self.omega[j];
            qdd[j] = f[j] - 2.0 * self.zeta[j] * w * qd[j] - w * w * q[j];
        }
    }

    /// One step with modal forces at the end of the step.
    pub fn step(&self, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64], f_new: &[f64]) {
        let h = self.h;
        for j in 0..self.omega.len() {
            let w = self.omega[j];
            let (up, vp) = self.params.predict(h, q[j], qd[j], qdd[j]);
            let a = (f_new[j] - 2.0 * self.zeta[j] * w * vp - w * w * up) * self.inv_eff[j];
            let (u, v) = self.params.correct(h, up, vp, a);
            q[j] = u;
            qd[j] = v;
            qdd[j] = a;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sdof_exact(t: f64, w: f64, z: f64, u0: f64) -> f64 {
        let wd = w * (1.0 - z * z).sqrt();
        (-z * w * t).exp() * (u0 * (wd * t).cos() + z * w * u0 / wd * (wd * t).sin())
    }

    fn sdof_error(h: f64) -> f64 {
        let (m, k, z) = (2.0f64, 800.0f64, 0.05);
        let w = (k / m).sqrt();
        let c = 2.0 * z * w * m;
        let mut nm = Newmark::new(
            DMatrix::from_element(1, 1, m),
            DMatrix::from_element(1, 1, c),
            DMatrix::from_element(1, 1, k),
            h,
            NewmarkParams::default(),
        )
        .unwrap();
        let mut s = nm.initial(DVector::from_element(1, 0.01), DVector::zeros(1), &DVector::zeros(1));
        let n = (2.0 / h).round() as usize;
        let p = [0.0];
        let mut err: f64 = 0.0;
        for i in 1..=n {
            nm.step(&mut s, &p);
            err = err.max((s.u[0] - sdof_exact(i as f64 * h, w, z, 0.01)).abs());
        }
        err / 0.01
    }

    #[test]
    fn sdof_matches_exact_damped_response_second_order() {
        let w = 20.0f64;
        let (e1, e2) = (sdof_error(0.004), sdof_error(0.002));
        // period error (ωh)²/12 accumulates over ~6 cycles: bound by 2π·6·(ωh)²/12 with margin 2
        let bound = 2.0 * 2.0 * std::f64::consts::PI * 6.4 * (w * 0.004f64).powi(2) / 12.0;
        assert!(e1 < bound, "error {e1} > {bound}");
        let slope = (e1 / e2).log2();
        assert!((slope - 2.0).abs() < 0.1, "convergence slope {slope}");
    }

    #[test]
    fn undamped_average_acceleration_conserves_energy() {
        let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 1.0]);
        let k = DMatrix::from_row_slice(2, 2, &[600.0, -200.0, -200.0, 200.0]);
        let mut nm = Newmark::new(m, DMatrix::zeros(2, 2), k, 0.05, NewmarkParams::default()).unwrap();
        let mut s = nm.initial(DVector::from_vec(vec![0.01, -0.02]), DVector::from_vec(vec![0.3, 0.0]), &DVector::zeros(2));
        let e0 = nm.energy(&s);
        for _ in 0..5000 {
            nm.step(&mut s, &[0.0, 0.0]);
        }
        assert!(((nm.energy(&s) - e0) / e0).abs() < 1e-11);
    }

    #[test]
    fn modal_newmark_equals_matrix_newmark() {
        let (w, z, h) = (15.0f64, 0.02, 0.01);
        let mn = ModalNewmark::new(vec![w], vec![z], h, NewmarkParams::default()).unwrap();
        let mut nm = Newmark::new(
            DMatrix::identity(1, 1),
            DMatrix::from_element(1, 1, 2.0 * z * w),
            DMatrix::from_element(1, 1, w * w),
            h,
            NewmarkParams::default(),
        )
        .unwrap();
        let (mut q, mut qd, mut qdd) = ([0.0], [0.0], [0.0]);
        let mut s = State::zeros(1);
        for i in 0..200 {
            let f = (i as f64 * 0.1).sin();
            mn.step(&mut q, &mut qd, &mut qdd, &[f]);
            nm.step(&mut s, &[f]);
            assert!((q[0] - s.u[0]).abs() < 1e-15 + 1e-12 * s.u[0].abs());
        }
    }

    #[test]
    fn blocks_follow_the_sparsity_and_give_the_dense_answer() {
        // two uncoupled 2-DOF systems interleaved, DOFs {0, 2} and {1, 3}, and a 6-DOF chain
        // {4..9} (the general-size path); {1, 3} stays unloaded and at rest for 50 steps (the
        // skip of idle blocks), then is loaded
        let n = 10;
        let mut k = DMatrix::zeros(n, n);
        let spring = |k: &mut DMatrix<f64>, a: usize, b: Option<usize>, s: f64| {
            k[(a, a)] += s;
            if let Some(b) = b {
                k[(b, b)] += s;
                k[(a, b)] -= s;
                k[(b, a)] -= s;
            }
        };
        spring(&mut k, 0, None, 200.0);
        spring(&mut k, 0, Some(2), 100.0);
        spring(&mut k, 1, None, 30.0);
        spring(&mut k, 1, Some(3), 20.0);
        spring(&mut k, 4, None, 500.0);
        for d in 4..9 {
            spring(&mut k, d, Some(d + 1), 150.0 + 10.0 * d as f64);
        }
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 1.0, 1.0, 3.0, 1.0, 1.5, 2.0, 1.0, 0.5, 1.2]));
        let c = &k * 0.01;
        let mut nm = Newmark::new(m.clone(), c.clone(), k.clone(), 0.01, NewmarkParams::default()).unwrap();
        assert_eq!(nm.n_blocks(), 3);
        let mut s = State::zeros(n);
        // reference: the acceleration-form update with one dense solve
        let eff = (&m + &c * 0.005 + &k * 0.25e-4).cholesky().unwrap();
        let mut r = State::zeros(n);
        for i in 0..100 {
            let on = if i >= 50 { 1.0 } else { 0.0 };
            let mut p = DVector::zeros(n);
            p[0] = (i as f64 * 0.1).sin();
            p[1] = on;
            p[3] = -0.5 * on;
            p[9] = (i as f64 * 0.05).cos();
            nm.step(&mut s, p.as_slice());
            let up = &r.u + &r.v * 0.01 + &r.a * (0.25e-4);
            let vp = &r.v + &r.a * 0.005;
            let a = eff.solve(&(&p - &c * &vp - &k * &up));
            r.u = up + &a * 0.25e-4;
            r.v = vp + &a * 0.005;
            r.a = a;
            assert!((&s.u - &r.u).amax() <= 1e-12 * r.u.amax().max(1e-12), "step {i}");
            assert!((&s.a - &r.a).amax() <= 1e-12 * r.a.amax().max(1e-12), "step {i}");
            if i < 50 {
                assert!(s.u[1] == 0.0 && s.u[3] == 0.0 && s.a[1] == 0.0, "the unloaded block stays at rest");
            }
        }
        assert!(s.u[1] != 0.0);
    }

    #[test]
    fn rejects_unstable_parameters() {
        assert!(NewmarkParams::new(0.25, 0.4).is_err());
        assert!(NewmarkParams::new(0.1, 0.5).is_err());
        assert!(NewmarkParams::new(f64::NAN, 0.5).is_err());
        assert!(NewmarkParams::new(0.3025, 0.6).is_ok());
    }
}
