//! Generalised symmetric eigenproblem `K φ = ω² M φ`.
//!
//! With `M = L Lᵀ` (Cholesky, faer) the problem becomes the standard symmetric one
//! `A y = ω² y`, `A = L⁻¹ K L⁻ᵀ`, `φ = L⁻ᵀ y`, solved with faer's self-adjoint eigensolver.
//! Guarantees of [`modes`]:
//! * eigenvalues sorted in non-decreasing order, returned as `ω = √max(λ, 0)` (rad/s);
//! * modes **mass-normalised**: `ΦᵀMΦ = I` to rounding (the `y` are orthonormal);
//! * sign fixed so that the largest-magnitude translational component of each mode is positive
//!   (makes results reproducible across solvers).
//!
//! `M` must be symmetric positive definite (consistent or HRZ-lumped masses are); `K` symmetric.
//! Dense is right for the beam models here (≤ a few hundred DOFs). [`Modes`] is the one modes
//! type of the project: this dense solver and the frame's sparse shift-invert Lanczos
//! (`vbi-frame`) both return it.
use crate::error::{FeError, Result};
use faer::{Mat, Side};

/// Modal data of a discrete model.
#[derive(Debug, Clone)]
pub struct Modes {
    /// Circular frequencies ω (rad/s), non-decreasing.
    pub omega: Vec<f64>,
    /// Mode shapes as columns (n_dof × n_modes), mass-normalised.
    pub shapes: Mat<f64>,
    /// Steps of the iterative solver that found them (Lanczos, `vbi-frame`); 0 for the dense one.
    pub steps: usize,
}

impl Modes {
    /// Frequencies in Hz.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect()
    }

    /// Keep the first `n` modes.
    pub fn truncate(mut self, n: usize) -> Self {
        let n = n.min(self.omega.len());
        self.omega.truncate(n);
        self.shapes = self.shapes.subcols(0, n).to_owned();
        self
    }

    /// Number of modes.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    /// True if no modes.
    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }
}

/// Modal assurance criterion `(aᵀb)² / ((aᵀa)(bᵀb))` of two shape vectors (0 if either is zero).
pub fn mac(a: &[f64], b: &[f64]) -> f64 {
    let ab: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let aa: f64 = a.iter().map(|x| x * x).sum();
    let bb: f64 = b.iter().map(|x| x * x).sum();
    if aa == 0.0 || bb == 0.0 {
        0.0
    } else {
        ab * ab / (aa * bb)
    }
}

/// Solve `K φ = ω² M φ` for all modes (see module docs). `sign_dofs` lists the DOFs considered for
/// the sign convention (e.g. the translational ones); empty means all.
pub fn modes(k: &Mat<f64>, m: &Mat<f64>, sign_dofs: &[usize]) -> Result<Modes> {
    let n = k.nrows();
    if k.ncols() != n || m.nrows() != n || m.ncols() != n || n == 0 {
        return Err(FeError::LinearAlgebra {
            what: "eigen".into(),
            reason: format!("shapes K {}x{}, M {}x{}", k.nrows(), k.ncols(), m.nrows(), m.ncols()),
        });
    }
    let llt = m.llt(Side::Lower).map_err(|e| FeError::LinearAlgebra {
        what: "Cholesky of M".into(),
        reason: format!("{e:?} (mass matrix not positive definite)"),
    })?;
    let l = llt.L();
    // X = L⁻¹ K
    let mut x = k.to_owned();
    l.solve_lower_triangular_in_place(x.as_mut());
    // A = L⁻¹ (L⁻¹ K)ᵀ = L⁻¹ K L⁻ᵀ
    let mut a = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(a.as_mut());
    let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| FeError::LinearAlgebra { what: "symmetric eigensolver".into(), reason: format!("{e:?}") })?;
    let s = evd.S();
    let mut y = evd.U().to_owned();
    // φ = L⁻ᵀ y
    l.transpose().solve_upper_triangular_in_place(y.as_mut());
    let mut omega = Vec::with_capacity(n);
    let mut shapes = Mat::zeros(n, n);
    for j in 0..n {
        let lam = s[j];
        if !lam.is_finite() {
            return Err(FeError::LinearAlgebra { what: "eigen".into(), reason: format!("eigenvalue {j} not finite") });
        }
        omega.push(lam.max(0.0).sqrt());
        let col = y.col(j);
        let candidates: Vec<usize> = if sign_dofs.is_empty() { (0..n).collect() } else { sign_dofs.to_vec() };
        let mut best = 0.0f64;
        for &i in &candidates {
            if col[i].abs() > best.abs() + 1e-12 * best.abs().max(1e-300) {
                best = col[i];
            }
        }
        let sign = if best < 0.0 { -1.0 } else { 1.0 };
        for i in 0..n {
            shapes[(i, j)] = if sign < 0.0 { -col[i] } else { col[i] };
        }
    }
    Ok(Modes { omega, shapes, steps: 0 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam::BeamModel;

    #[test]
    fn mass_normalised_and_orthogonal() {
        let b = BeamModel::simply_supported(20.0, 12, 5e9, 4000.0).unwrap().assemble().unwrap();
        let md = modes(&b.k, &b.m, &[]).unwrap();
        let id = md.shapes.transpose() * &b.m * &md.shapes;
        let kk = md.shapes.transpose() * &b.k * &md.shapes;
        let n = md.len();
        for i in 0..n {
            for j in 0..n {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((id[(i, j)] - e).abs() < 1e-9 * n as f64, "PhiT M Phi[{i},{j}] = {}", id[(i, j)]);
                let ek = if i == j { md.omega[i].powi(2) } else { 0.0 };
                assert!((kk[(i, j)] - ek).abs() < 1e-8 * md.omega[n - 1].powi(2), "PhiT K Phi[{i},{j}]");
            }
        }
        for w in md.omega.windows(2) {
            assert!(w[0] <= w[1]);
        }
    }
}
