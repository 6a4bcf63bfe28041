//! Lowest modes of a large sparse `K φ = ω² M φ`: shift-invert Lanczos with full
//! re-orthogonalisation in the M-inner product.
//!
//! With a shift σ below the lowest eigenvalue, `A = K − σM` is symmetric positive definite (K
//! positive semi-definite, M positive definite) and is factorised once by faer's sparse Cholesky (with
//! its fill-reducing ordering). The operator `Op = A⁻¹M` is self-adjoint in ⟨x, y⟩_M = xᵀMy and has
//! eigenvalues θ = 1/(λ − σ): the lowest λ become the largest, well-separated θ, which Lanczos finds
//! first. Each step costs one pair of triangular solves and one product with M. Every Lanczos vector
//! is re-orthogonalised twice against all earlier ones (classical Gram–Schmidt, "twice is enough"),
//! so the basis stays M-orthonormal to rounding and no spurious copies appear. After every few steps
//! the tridiagonal T is diagonalised; a Ritz pair (θ, Qs) is converged when its residual estimate
//! `β_m |s_m| ≤ tol·θ` (the exact residual norm of Op in the M-norm). The Ritz vectors are
//! M-normalised, so the result is mass-normalised like [`vbi_fe::eigen::modes`], with the same sign
//! convention (largest-magnitude candidate component positive).
//!
//! No implicit restart: the basis simply grows until the wanted pairs converge (for the lowest tens
//! of modes of a structure, a basis of 3–6× the number of modes). A lucky breakdown (β ≈ 0, an
//! invariant subspace) continues with a fresh random vector M-orthogonal to the basis.
use crate::assemble::{add_scaled, matvec};
use crate::error::{FrameError, Result};
use faer::linalg::solvers::Solve;
use faer::sparse::SparseColMat;
use faer::{Mat, Side};
use vbi_fe::eigen::Modes;

/// Options of [`lowest_modes`].
#[derive(Debug, Clone)]
pub struct Options {
    /// Number of modes wanted.
    pub n_modes: usize,
    /// Shift σ in (rad/s)²; must lie below the lowest eigenvalue.
    pub shift: f64,
    /// Relative residual tolerance.
    pub tol: f64,
    /// Largest basis allowed.
    pub max_basis: usize,
    /// Largest number of Lanczos runs (≥ 2 checks for repeated eigenvalues; 1 trusts the first run,
    /// which finds one copy of a repeated eigenvalue only).
    pub max_runs: usize,
}

impl Options {
    /// `n` modes, σ = −(2π·0.1 Hz)², tol 1e-12, basis up to max(20n, 200), up to 16 runs.
    pub fn new(n: usize) -> Self {
        let w = 2.0 * std::f64::consts::PI * 0.1;
        Options { n_modes: n, shift: -w * w, tol: 1e-12, max_basis: (20 * n).max(200), max_runs: 16 }
    }
}

/// `aᵀb` in eight interleaved partial sums (independent accumulators the compiler vectorises;
/// a single running sum must keep its order and runs one multiply-add at a time). The
/// orthogonalisation against the basis is most of a Lanczos run's work.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    let mut acc = [0.0f64; 8];
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    acc.iter().sum::<f64>() + tail
}

/// A small deterministic generator for the start vector (reproducible runs).
fn start_vector(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
        .collect()
}

/// Lowest `opts.n_modes` eigenpairs of `K φ = λ M φ` (see module docs). `sign_dofs` are the DOFs
/// considered for the sign convention (empty = all).
///
/// **Repeated eigenvalues.** A single-vector Krylov space holds one vector per eigenspace, so one
/// Lanczos run finds one copy of a repeated eigenvalue (symmetric structures have them: identical
/// stringer bays). The pairs found are therefore *locked* and a new run is started from a fresh
/// random vector M-orthogonal to them; its pairs are merged, and runs repeat until one adds nothing
/// below the highest wanted eigenvalue (at most `opts.max_runs` runs).
pub fn lowest_modes(k: &SparseColMat<usize, f64>, m: &SparseColMat<usize, f64>, opts: &Options, sign_dofs: &[usize]) -> Result<Modes> {
    let n = k.nrows();
    let nev = opts.n_modes.min(n);
    if nev == 0 || k.ncols() != n || m.nrows() != n || m.ncols() != n {
        return Err(FrameError::Invalid {
            field: "n_modes".into(),
            value: opts.n_modes.to_string(),
            reason: format!("need ≥ 1 mode of a square system (n = {n})"),
        });
    }
    // the locked vectors and the Krylov basis are dense n-vectors, a few per mode: checked
    // before the first is allocated (`--modes 1000000` on a fine mesh asks for tens of GB)
    vbi_io::Budget::new("mode-vector values (modes × DOFs × 3)", 5e8)
        .check(3.0 * nev as f64 * n as f64, 8.0)
        .map_err(|e| FrameError::Invalid { field: "n_modes".into(), value: opts.n_modes.to_string(), reason: e.to_string() })?;
    let a = add_scaled(k, m, -opts.shift)?;
    let llt = a.sp_cholesky(Side::Lower).map_err(|e| FrameError::LinearAlgebra {
        what: "sparse Cholesky of K − σM".into(),
        reason: format!("{e:?}: K − σM is not positive definite — the shift σ = {} lies above an eigenvalue, or M is singular", opts.shift),
    })?;
    // locked pairs: (λ, x, M x), x M-normalised
    let mut locked: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut steps = 0;
    for run in 0..opts.max_runs.max(1) as u64 {
        let want = nev.min(n - locked.len());
        if want == 0 {
            break;
        }
        let (found, st) = one_run(m, &llt, &locked, want, opts, run + 1)?;
        steps += st;
        let lam_max = if locked.len() >= nev { locked[nev - 1].0 } else { f64::INFINITY };
        let gain = found.iter().filter(|p| p.0 < lam_max * (1.0 - 1e-10)).count();
        let mut all: Vec<(f64, Vec<f64>, Vec<f64>)> = locked.into_iter().chain(found).collect();
        all.sort_by(|x, y| x.0.total_cmp(&y.0));
        all.truncate(nev);
        locked = all;
        if run > 0 && gain == 0 {
            break;
        }
    }
    if locked.len() < nev {
        return Err(FrameError::LinearAlgebra {
            what: "shift-invert Lanczos".into(),
            reason: format!("{} of {nev} modes found (raise the basis)", locked.len()),
        });
    }
    Ok(finish(locked, steps, sign_dofs))
}

/// The number of eigenvalues of `K φ = λ M φ` below `sigma` (a Sturm count): by Sylvester's law
/// of inertia, the number of negative pivots of `K − σM = P L D Lᵀ Pᵀ` (M positive definite, so
/// `λ < σ` exactly where `K − σM` has a negative direction). The factorisation is faer's
/// simplicial LDLᵀ with its fill-reducing ordering and **no pivoting**, so a pivot may be tiny
/// when σ lies on an eigenvalue; `None` when a pivot is zero or not finite (no count can be
/// trusted), and callers use the count as a first guess that they check, never as the answer.
pub fn count_below(k: &SparseColMat<usize, f64>, m: &SparseColMat<usize, f64>, sigma: f64) -> Option<usize> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering};
    use faer::sparse::linalg::SupernodalThreshold;
    let a = add_scaled(k, m, -sigma).ok()?;
    let params = CholeskySymbolicParams { supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL, ..Default::default() };
    let symbolic = factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, params).ok()?;
    let SymbolicCholeskyRaw::Simplicial(simplicial) = symbolic.raw() else { return None };
    let mut values = vec![0.0f64; symbolic.len_val()];
    let par = faer::Par::Seq;
    let mut buf = MemBuffer::new(symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Default::default()));
    symbolic
        .factorize_numeric_ldlt(&mut values, a.as_ref(), Side::Lower, Default::default(), par, MemStack::new(&mut buf), Default::default())
        .ok()?;
    // each column of the simplicial factor starts with its diagonal, which holds D
    let (col_ptr, row_idx) = (simplicial.col_ptr(), simplicial.row_idx());
    let mut negative = 0;
    for j in 0..a.nrows() {
        let at = col_ptr[j];
        if row_idx.get(at) != Some(&j) {
            return None;
        }
        let d = values[at];
        if !d.is_finite() || d == 0.0 {
            return None;
        }
        negative += usize::from(d < 0.0);
    }
    Some(negative)
}

type Pair = (f64, Vec<f64>, Vec<f64>);

/// One Lanczos run in the M-orthogonal complement of `locked`; returns `want` converged pairs.
fn one_run(
    m: &SparseColMat<usize, f64>,
    llt: &faer::sparse::linalg::solvers::Llt<usize, f64>,
    locked: &[Pair],
    want: usize,
    opts: &Options,
    seed: u64,
) -> Result<(Vec<Pair>, usize)> {
    let n = m.nrows();
    let max_basis = opts.max_basis.min(n - locked.len());
    let mut basis = Basis { n, q: Vec::new(), mq: Vec::new() };
    let mut alpha: Vec<f64> = Vec::new();
    let mut beta: Vec<f64> = Vec::new();
    let mut w = start_vector(n, seed);
    let mut mw = vec![0.0; n];
    let mut seed = seed * 1000;
    let mut rhs = Mat::<f64>::zeros(n, 1);
    loop {
        orthogonalise(&mut w, locked, &basis);
        matvec(m, &w, &mut mw);
        let b = dot(&w, &mw).max(0.0).sqrt();
        if !b.is_finite() {
            return Err(FrameError::LinearAlgebra { what: "Lanczos".into(), reason: "a non-finite vector (check K and M)".into() });
        }
        let scale = alpha.iter().fold(0.0f64, |s, a| s.max(a.abs()));
        if basis.len() > 0 && b <= 1e-10 * scale {
            // invariant subspace: continue with a fresh vector, decoupled in T
            if basis.len() >= max_basis {
                break;
            }
            seed += 1;
            w = start_vector(n, seed);
            orthogonalise(&mut w, locked, &basis);
            matvec(m, &w, &mut mw);
            let b2 = dot(&w, &mw).sqrt();
            w.iter_mut().for_each(|x| *x /= b2);
            mw.iter_mut().for_each(|x| *x /= b2);
            beta.push(0.0);
        } else {
            if basis.len() > 0 {
                beta.push(b);
            }
            w.iter_mut().for_each(|x| *x /= b);
            mw.iter_mut().for_each(|x| *x /= b);
        }
        basis.push(&w, &mw);
        let j = basis.len() - 1;
        // w = Op q_j = A⁻¹ M q_j
        for i in 0..n {
            rhs[(i, 0)] = basis.mcol(j)[i];
        }
        llt.solve_in_place(rhs.as_mut());
        w = (0..n).map(|i| rhs[(i, 0)]).collect();
        mw = vec![0.0; n];
        alpha.push(dot(basis.mcol(j), &w));
        let mlen = basis.len();
        if (mlen >= want && mlen.is_multiple_of(5)) || mlen == max_basis {
            // β_m: the M-norm of the next (orthogonalised) vector
            let mut wt = w.clone();
            orthogonalise(&mut wt, locked, &basis);
            let mut mwt = vec![0.0; n];
            matvec(m, &wt, &mut mwt);
            let bm = dot(&wt, &mwt).max(0.0).sqrt();
            if let Some(pairs) = converged(m, &basis, &alpha, &beta, bm, want, mlen == max_basis, opts)? {
                return Ok((pairs, mlen));
            }
        }
    }
    Err(FrameError::LinearAlgebra { what: "shift-invert Lanczos".into(), reason: "basis exhausted".into() })
}

/// The Lanczos vectors and their products with M, column after column in one contiguous block
/// each, so that a Gram–Schmidt pass against the basis is two matrix–vector products.
struct Basis {
    n: usize,
    q: Vec<f64>,
    mq: Vec<f64>,
}

impl Basis {
    fn len(&self) -> usize {
        self.q.len() / self.n
    }

    fn push(&mut self, x: &[f64], mx: &[f64]) {
        self.q.extend_from_slice(x);
        self.mq.extend_from_slice(mx);
    }

    fn col(&self, j: usize) -> &[f64] {
        &self.q[j * self.n..(j + 1) * self.n]
    }

    fn mcol(&self, j: usize) -> &[f64] {
        &self.mq[j * self.n..(j + 1) * self.n]
    }
}

/// Twice (classical Gram–Schmidt, repeated): `w` M-orthogonal to the locked vectors and the basis
/// (`c = (MQ)ᵀw`, `w −= Q c`).
fn orthogonalise(w: &mut [f64], locked: &[Pair], basis: &Basis) {
    use faer::linalg::matmul::matmul;
    use faer::{Accum, MatMut, MatRef, Par};
    let (n, m) = (basis.n, basis.len());
    let mut c = Mat::<f64>::zeros(m, 1);
    for _ in 0..2 {
        for (_, x, mx) in locked {
            let c = dot(mx, w);
            w.iter_mut().zip(x).for_each(|(a, b)| *a -= c * b);
        }
        if m > 0 {
            let (q, mq) = (MatRef::from_column_major_slice(&basis.q, n, m), MatRef::from_column_major_slice(&basis.mq, n, m));
            matmul(c.as_mut(), Accum::Replace, mq.transpose(), MatRef::from_column_major_slice(w, n, 1), 1.0, Par::Seq);
            matmul(MatMut::from_column_major_slice_mut(w, n, 1), Accum::Add, q, c.as_ref(), -1.0, Par::Seq);
        }
    }
}

/// The `want` largest Ritz pairs of the basis `q` if all have converged (residual
/// `β_m |s_{m,i}| ≤ tol |θᵢ|`), mass-normalised; `None` to go on; an error when the basis is full
/// (`last`) and they have not.
#[allow(clippy::too_many_arguments)]
fn converged(
    m: &SparseColMat<usize, f64>,
    q: &Basis,
    alpha: &[f64],
    beta: &[f64],
    bm: f64,
    want: usize,
    last: bool,
    opts: &Options,
) -> Result<Option<Vec<Pair>>> {
    let (n, mlen) = (m.nrows(), q.len());
    let (theta, s) = tridiag_eigen(alpha, beta)?;
    let mut idx: Vec<usize> = (0..mlen).collect();
    idx.sort_by(|&x, &y| theta[y].total_cmp(&theta[x]));
    let take = want.min(mlen);
    let ok = idx[..take].iter().all(|&i| bm * s[(mlen - 1, i)].abs() <= opts.tol * theta[i].abs());
    if !ok {
        if last {
            return Err(FrameError::LinearAlgebra {
                what: "shift-invert Lanczos".into(),
                reason: format!("{want} modes not converged within a basis of {mlen} (raise the basis or move the shift)"),
            });
        }
        return Ok(None);
    }
    let pairs = idx[..take]
        .iter()
        .map(|&i| {
            let lam = opts.shift + 1.0 / theta[i];
            let mut x = vec![0.0; n];
            for r in 0..mlen {
                let c = s[(r, i)];
                x.iter_mut().zip(q.col(r)).for_each(|(a, b)| *a += c * b);
            }
            let mut mx = vec![0.0; n];
            matvec(m, &x, &mut mx);
            let nrm = dot(&x, &mx).sqrt();
            x.iter_mut().for_each(|v| *v /= nrm);
            mx.iter_mut().for_each(|v| *v /= nrm);
            (lam, x, mx)
        })
        .collect();
    Ok(Some(pairs))
}

/// The sign convention of every mode solver here: ±1 making the largest-magnitude component
/// among `dofs` (all when empty) positive — the first such component on ties to 1e-12.
pub fn sign(x: &[f64], dofs: &[usize]) -> f64 {
    let mut best = 0.0f64;
    let mut look = |i: usize| {
        if x[i].abs() > best.abs() * (1.0 + 1e-12) {
            best = x[i];
        }
    };
    if dofs.is_empty() {
        (0..x.len()).for_each(&mut look);
    } else {
        dofs.iter().for_each(|&i| look(i));
    }
    if best < 0.0 {
        -1.0
    } else {
        1.0
    }
}

fn finish(pairs: Vec<Pair>, steps: usize, sign_dofs: &[usize]) -> Modes {
    let n = pairs.first().map_or(0, |p| p.1.len());
    let mut shapes = Mat::zeros(n, pairs.len());
    let mut lambda = Vec::new();
    for (c, (lam, x, _)) in pairs.iter().enumerate() {
        let sg = sign(x, sign_dofs);
        for i in 0..n {
            shapes[(i, c)] = sg * x[i];
        }
        lambda.push(*lam);
    }
    // λ ≤ 0 (a singular K: rigid-body modes) is ω = 0
    Modes { omega: lambda.iter().map(|l| l.max(0.0).sqrt()).collect(), shapes, steps }
}

/// Eigen-decomposition of the symmetric tridiagonal (α on the diagonal, β off it).
fn tridiag_eigen(alpha: &[f64], beta: &[f64]) -> Result<(Vec<f64>, Mat<f64>)> {
    let m = alpha.len();
    let t = Mat::from_fn(m, m, |i, j| {
        if i == j {
            alpha[i]
        } else if i + 1 == j {
            beta[i]
        } else if j + 1 == i {
            beta[j]
        } else {
            0.0
        }
    });
    let e = t
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| FrameError::LinearAlgebra { what: "tridiagonal eigen".into(), reason: format!("{e:?}") })?;
    let s = e.S();
    Ok(((0..m).map(|i| s[i]).collect(), e.U().to_owned()))
}
