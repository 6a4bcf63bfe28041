//! Differential Evolution (seed §6.2) and DE-Q, DE with a quadratic response surface (seed §6.4).
//!
//! ## DE (Storn & Price), as the seed uses it — corrected
//! A population of `NP` vectors in the box `[lo, hi]`. Each generation, for every member `xᵢ`:
//! * **mutation** ([`Strategy`]): `rand/1`: `v = x_r1 + F (x_r2 − x_r3)` (the seed's eq. 6.1 prints
//!   the difference wrongly); `best/1`: `v = x_best + F (x_r1 − x_r2)`; `current-to-best/1`:
//!   `v = xᵢ + F (x_best − xᵢ) + F (x_r1 − x_r2)` (eq. 6.3 lacks a "+"); r1, r2, r3 distinct and ≠ i;
//! * **bounds by projection**: each component of `v` outside `[lo, hi]` is set to the nearest
//!   bound (seed Fig. 6.4);
//! * **binomial crossover**: `uⱼ = vⱼ` if `rand < CR` or `j = j_rand`, else `xᵢⱼ` (eqs. 6.4a/b print
//!   "<" for "−");
//! * **greedy selection**: `u` replaces `xᵢ` if `g(u) ≤ g(xᵢ)`.
//!
//! The trial vectors of a generation are drawn first (one seeded generator, in member order) and
//! then evaluated in parallel (rayon): the result is the same for the same seed on any number of
//! threads.
//!
//! **Stopping** (seed §6.4, "VTR on the NC best"): the `NC` best members agree — their objective
//! values within `VTR₁` relative (`g_NC − g_1 ≤ VTR₁·|g_1| + f_atol`) and their parameters within
//! `VTR₂` of the box width in every component — or `g_1 ≤ vtr` (a value to reach), or the budget of
//! generations is spent. The seed's values: NP = 15, NC = 3, VTR₁ = 1e-3, VTR₂ = 1e-2.
//!
//! ## DE-Q
//! Where the objective is smooth near the solution, a quadratic response surface
//! `H(x) = ½ xᵀQx + Lᵀx + β₀` (eq. 6.7; `1 + D + D(D+1)/2` coefficients) fitted to `NS` members
//! predicts the minimum. For member i the sample is the best member and `NS − 1` others drawn at
//! random; the fit is weighted least squares `β = (ZᵀWZ)⁻¹ZᵀWH` (eq. 6.13) with
//! `wₖ = exp(−(gₖ − g_best)/s)`. The seed's `s = g_best` (eq. 6.14) fails as `g_best → 0` (every
//! weight but one vanishes), so here `s = max(g_best, median(gₖ) − g_best, 1e-300)`: weights fall
//! off over the spread of the sample. The coordinates are centred and scaled to the box first (the
//! normal equations are then well conditioned). If `Q` is positive definite (Cholesky succeeds,
//! "convex", Fig. 6.6a) the mutant is the stationary point `x* = −Q⁻¹L`, projected on the box;
//! otherwise the DE mutation is used. Crossover and selection are DE's.
//!
//! ## Polishing from a known point (Nelder–Mead)
//! [`polish`] refines a point that is already near a minimum (a fit with some parameters held,
//! then all of them freed): the Nelder–Mead simplex in coordinates scaled to the box
//! (`u = (x − lo)/(hi − lo)`), the first simplex the point and `D` vertices a step of
//! [`PolishOptions::step`] along each axis (towards the box's interior), reflection 1, expansion 2,
//! contraction ½, shrink ½, every vertex projected on the box. It stops when the simplex's values
//! agree within `VTR₁` relative (as DE) and its vertices within `VTR₂` of the box width, or after
//! `max_evaluations`. Only improvements are accepted, so the result is never worse than the start:
//! a local refinement, not a global search (that is DE's job).
use rayon::prelude::*;
use vbi_core::track::SplitMix;

/// DE mutation strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Strategy {
    /// `x_r1 + F (x_r2 − x_r3)`.
    Rand1,
    /// `x_best + F (x_r1 − x_r2)`.
    Best1,
    /// `xᵢ + F (x_best − xᵢ) + F (x_r1 − x_r2)`.
    CurrentToBest1,
}

/// Settings of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct DeOptions {
    /// Population size.
    pub np: usize,
    /// Differential weight F.
    pub f: f64,
    /// Crossover probability CR.
    pub cr: f64,
    /// Strategy.
    pub strategy: Strategy,
    /// Use the quadratic response surface (DE-Q).
    pub quadratic: bool,
    /// Members compared by the stopping rule (NC).
    pub nc: usize,
    /// Relative agreement of the NC best objective values (VTR₁).
    pub vtr1: f64,
    /// Agreement of their parameters, as a fraction of the box width (VTR₂).
    pub vtr2: f64,
    /// Absolute slack on the objective agreement.
    pub f_atol: f64,
    /// Stop when the best value is at most this (a value to reach).
    pub vtr: f64,
    /// Largest number of generations.
    pub max_generations: usize,
    /// Seed.
    pub seed: u64,
}

impl Default for DeOptions {
    fn default() -> Self {
        Self {
            np: 15,
            f: 0.7,
            cr: 0.9,
            strategy: Strategy::Rand1,
            quadratic: false,
            nc: 3,
            vtr1: 1e-3,
            vtr2: 1e-2,
            f_atol: 1e-12,
            vtr: f64::NEG_INFINITY,
            max_generations: 500,
            seed: 1,
        }
    }
}

/// The result of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct DeResult {
    /// Best parameters.
    pub x: Vec<f64>,
    /// Best objective value.
    pub value: f64,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Generations.
    pub generations: usize,
    /// Whether the stopping rule (not the budget) ended the run.
    pub converged: bool,
    /// The final population and its values (for uncertainty estimates).
    pub population: Vec<(Vec<f64>, f64)>,
}

/// Bounds violated or inconsistent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeError {
    /// `lo > hi` or non-finite bounds.
    #[error("parameter {index}: bounds [{lo}, {hi}] are invalid (lower must not exceed upper, both finite)")]
    Bounds {
        /// Parameter index.
        index: usize,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Population too small for the strategy.
    #[error("population of {np} is too small (at least 4 and more than NC = {nc})")]
    Population {
        /// NP.
        np: usize,
        /// NC.
        nc: usize,
    },
}

/// Minimise `g` over the box `[lo, hi]` (see module docs). Non-finite objective values count as
/// +∞ (a failed trial is penalised, not fatal).
pub fn minimize<G>(g: G, lo: &[f64], hi: &[f64], opt: &DeOptions) -> Result<DeResult, DeError>
where
    G: Fn(&[f64]) -> f64 + Sync,
{
    for (index, (&l, &h)) in lo.iter().zip(hi).enumerate() {
        if !(l.is_finite() && h.is_finite() && l <= h) {
            return Err(DeError::Bounds { index, lo: l, hi: h });
        }
    }
    if opt.np < 4 || opt.np <= opt.nc {
        return Err(DeError::Population { np: opt.np, nc: opt.nc });
    }
    let d = lo.len();
    let eval = |x: &[f64]| {
        let v = g(x);
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    };
    let mut rng = SplitMix::new(opt.seed);
    let mut pop: Vec<Vec<f64>> = (0..opt.np).map(|_| (0..d).map(|j| lo[j] + rng.uniform() * (hi[j] - lo[j])).collect()).collect();
    let mut val: Vec<f64> = pop.par_iter().map(|x| eval(x)).collect();
    let mut evaluations = opt.np;
    let mut converged = false;
    let mut generations = 0;
    while generations < opt.max_generations {
        if stop(&pop, &val, lo, hi, opt) {
            converged = true;
            break;
        }
        generations += 1;
        let best = argmin(&val);
        let trials: Vec<Vec<f64>> = (0..opt.np).map(|i| trial(i, best, &pop, &val, lo, hi, opt, &mut rng)).collect();
        let tv: Vec<f64> = trials.par_iter().map(|x| eval(x)).collect();
        evaluations += opt.np;
        for (i, (t, v)) in trials.into_iter().zip(tv).enumerate() {
            if v <= val[i] {
                pop[i] = t;
                val[i] = v;
            }
        }
    }
    let b = argmin(&val);
    Ok(DeResult { x: pop[b].clone(), value: val[b], evaluations, generations, converged, population: pop.into_iter().zip(val).collect() })
}

/// Settings of [`polish`].
#[derive(Debug, Clone, PartialEq)]
pub struct PolishOptions {
    /// First simplex step, as a fraction of the box width.
    pub step: f64,
    /// Relative agreement of the simplex's values (as DE's VTR₁).
    pub vtr1: f64,
    /// Agreement of its vertices, as a fraction of the box width (as DE's VTR₂).
    pub vtr2: f64,
    /// Absolute slack on the value agreement.
    pub f_atol: f64,
    /// Largest number of objective evaluations.
    pub max_evaluations: usize,
}

impl Default for PolishOptions {
    fn default() -> Self {
        Self { step: 0.05, vtr1: 1e-4, vtr2: 1e-3, f_atol: 1e-12, max_evaluations: 400 }
    }
}

/// Refine `x0` (inside `[lo, hi]`) by the Nelder–Mead simplex (see module docs). Non-finite values
/// count as +∞. The result's `population` is the final simplex, best first.
pub fn polish<G>(g: G, x0: &[f64], lo: &[f64], hi: &[f64], opt: &PolishOptions) -> Result<DeResult, DeError>
where
    G: Fn(&[f64]) -> f64,
{
    for (index, (&l, &h)) in lo.iter().zip(hi).enumerate() {
        if !(l.is_finite() && h.is_finite() && l <= h) {
            return Err(DeError::Bounds { index, lo: l, hi: h });
        }
    }
    let d = lo.len();
    let w: Vec<f64> = (0..d).map(|j| hi[j] - lo[j]).collect();
    let to_x = |u: &[f64]| -> Vec<f64> { (0..d).map(|j| lo[j] + u[j].clamp(0.0, 1.0) * w[j]).collect() };
    let evaluations = std::cell::Cell::new(0usize);
    let eval = |u: &[f64]| {
        evaluations.set(evaluations.get() + 1);
        let v = g(&to_x(u));
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    };
    let u0: Vec<f64> = (0..d).map(|j| if w[j] > 0.0 { ((x0[j] - lo[j]) / w[j]).clamp(0.0, 1.0) } else { 0.0 }).collect();
    let f0 = eval(&u0);
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![(u0.clone(), f0)];
    for j in 0..d {
        let mut u = u0.clone();
        // a coordinate of zero width is fixed: its vertex stays on the point
        if w[j] > 0.0 {
            u[j] = if u[j] + opt.step <= 1.0 { u[j] + opt.step } else { u[j] - opt.step };
        }
        let v = eval(&u);
        simplex.push((u, v));
    }
    let clamp = |u: Vec<f64>| -> Vec<f64> { u.into_iter().map(|v| v.clamp(0.0, 1.0)).collect() };
    let mut converged = d == 0;
    let mut generations = 0;
    while !converged && evaluations.get() < opt.max_evaluations {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (best, worst) = (simplex[0].1, simplex[d].1);
        let size = simplex.iter().skip(1).flat_map(|(u, _)| u.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs())).fold(0.0, f64::max);
        if worst - best <= opt.vtr1 * best.abs() + opt.f_atol && size <= opt.vtr2 {
            converged = true;
            break;
        }
        generations += 1;
        let centroid: Vec<f64> = (0..d).map(|j| simplex[..d].iter().map(|(u, _)| u[j]).sum::<f64>() / d as f64).collect();
        let along = |t: f64| -> Vec<f64> { clamp((0..d).map(|j| centroid[j] + t * (simplex[d].0[j] - centroid[j])).collect()) };
        let r = along(-1.0);
        let fr = eval(&r);
        if fr < best {
            let e = along(-2.0);
            let fe = eval(&e);
            simplex[d] = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < simplex[d - 1].1 {
            simplex[d] = (r, fr);
        } else {
            // contract outside (towards the reflection) or inside (towards the worst vertex)
            let c = along(if fr < worst { -0.5 } else { 0.5 });
            let fc = eval(&c);
            if fc < worst.min(fr) {
                simplex[d] = (c, fc);
            } else {
                let b = simplex[0].0.clone();
                for k in 1..=d {
                    let u: Vec<f64> = (0..d).map(|j| b[j] + 0.5 * (simplex[k].0[j] - b[j])).collect();
                    let v = eval(&u);
                    simplex[k] = (u, v);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    let population: Vec<(Vec<f64>, f64)> = simplex.iter().map(|(u, v)| (to_x(u), *v)).collect();
    let (x, value) = population[0].clone();
    Ok(DeResult { x, value, evaluations: evaluations.get(), generations, converged, population })
}

fn argmin(v: &[f64]) -> usize {
    (0..v.len()).fold(0, |b, i| if v[i] < v[b] { i } else { b })
}

fn stop(pop: &[Vec<f64>], val: &[f64], lo: &[f64], hi: &[f64], opt: &DeOptions) -> bool {
    let mut idx: Vec<usize> = (0..val.len()).collect();
    idx.sort_by(|&a, &b| val[a].total_cmp(&val[b]));
    let g1 = val[idx[0]];
    if g1 <= opt.vtr {
        return true;
    }
    let top = &idx[..opt.nc.max(1)];
    let gn = val[top[top.len() - 1]];
    let agree = gn - g1 <= opt.vtr1 * g1.abs() + opt.f_atol;
    if !agree {
        return false;
    }
    (0..lo.len()).all(|j| {
        let w = (hi[j] - lo[j]).max(f64::MIN_POSITIVE);
        top.iter().all(|&k| (pop[k][j] - pop[idx[0]][j]).abs() <= opt.vtr2 * w)
    })
}

/// Distinct indices, none equal to `i`.
fn pick(n: usize, i: usize, k: usize, rng: &mut SplitMix) -> Vec<usize> {
    let mut out = Vec::with_capacity(k);
    while out.len() < k {
        let r = (rng.next_u64() % n as u64) as usize;
        if r != i && !out.contains(&r) {
            out.push(r);
        }
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn trial(i: usize, best: usize, pop: &[Vec<f64>], val: &[f64], lo: &[f64], hi: &[f64], opt: &DeOptions, rng: &mut SplitMix) -> Vec<f64> {
    let d = lo.len();
    let r = pick(pop.len(), i, 3, rng);
    let de = || -> Vec<f64> {
        (0..d)
            .map(|j| match opt.strategy {
                Strategy::Rand1 => pop[r[0]][j] + opt.f * (pop[r[1]][j] - pop[r[2]][j]),
                Strategy::Best1 => pop[best][j] + opt.f * (pop[r[0]][j] - pop[r[1]][j]),
                Strategy::CurrentToBest1 => pop[i][j] + opt.f * (pop[best][j] - pop[i][j]) + opt.f * (pop[r[0]][j] - pop[r[1]][j]),
            })
            .collect()
    };
    let mut v = if opt.quadratic {
        let ns = sample_size(d, pop.len());
        let mut sample = vec![best];
        sample.extend(pick(pop.len(), best, ns - 1, rng));
        response_surface_minimum(&sample, pop, val, lo, hi).unwrap_or_else(de)
    } else {
        de()
    };
    for j in 0..d {
        v[j] = v[j].clamp(lo[j], hi[j]);
    }
    let j_rand = (rng.next_u64() % d.max(1) as u64) as usize;
    (0..d).map(|j| if j == j_rand || rng.uniform() < opt.cr { v[j] } else { pop[i][j] }).collect()
}

/// Coefficients of a full quadratic in D variables.
fn n_coef(d: usize) -> usize {
    1 + d + d * (d + 1) / 2
}

/// NS: twice the coefficients where the population allows, at least the coefficients + 1.
fn sample_size(d: usize, np: usize) -> usize {
    (2 * n_coef(d)).min(np - 1).max((n_coef(d) + 1).min(np - 1))
}

/// The minimum of the weighted quadratic fit to the sample, if the fit is convex (see module
/// docs); `None` otherwise.
fn response_surface_minimum(sample: &[usize], pop: &[Vec<f64>], val: &[f64], lo: &[f64], hi: &[f64]) -> Option<Vec<f64>> {
    let d = lo.len();
    let nc = n_coef(d);
    if sample.len() < nc || sample.iter().any(|&k| !val[k].is_finite()) {
        return None;
    }
    // centred, box-scaled coordinates
    let c: Vec<f64> = (0..d).map(|j| 0.5 * (lo[j] + hi[j])).collect();
    let s: Vec<f64> = (0..d).map(|j| (0.5 * (hi[j] - lo[j])).max(f64::MIN_POSITIVE)).collect();
    let y = |x: &[f64]| -> Vec<f64> { (0..d).map(|j| (x[j] - c[j]) / s[j]).collect() };
    let row = |yv: &[f64]| -> Vec<f64> {
        let mut r = vec![1.0];
        r.extend_from_slice(yv);
        for a in 0..d {
            for b in a..d {
                r.push(yv[a] * yv[b]);
            }
        }
        r
    };
    let gs: Vec<f64> = sample.iter().map(|&k| val[k]).collect();
    let g_best = gs.iter().copied().fold(f64::INFINITY, f64::min);
    let mut sorted = gs.clone();
    sorted.sort_by(f64::total_cmp);
    let scale = g_best.max(sorted[sorted.len() / 2] - g_best).max(1e-300);
    let mut ztwz = faer::Mat::<f64>::zeros(nc, nc);
    let mut ztwh = faer::Col::<f64>::zeros(nc);
    for (&k, &gk) in sample.iter().zip(&gs) {
        let z = row(&y(&pop[k]));
        let w = (-(gk - g_best) / scale).exp();
        for a in 0..nc {
            ztwh[a] += w * z[a] * gk;
            for b in 0..nc {
                ztwz[(a, b)] += w * z[a] * z[b];
            }
        }
    }
    // the normal equations are SPD when the sample spans the quadratic's terms; otherwise no fit
    let mut beta = ztwh;
    faer::linalg::solvers::Solve::solve_in_place(&ztwz.llt(faer::Side::Lower).ok()?, beta.as_mut());
    // H = β₀ + Lᵀy + Σ_{a≤b} β_ab y_a y_b  →  ½ yᵀQy with Q_aa = 2β_aa, Q_ab = β_ab
    let mut ystar = faer::Col::<f64>::from_fn(d, |a| -beta[1 + a]);
    let mut q = faer::Mat::<f64>::zeros(d, d);
    let mut k = 1 + d;
    for a in 0..d {
        for b in a..d {
            if a == b {
                q[(a, a)] = 2.0 * beta[k];
            } else {
                q[(a, b)] = beta[k];
                q[(b, a)] = beta[k];
            }
            k += 1;
        }
    }
    // Q y* = −L, a minimum only when Q is positive definite
    faer::linalg::solvers::Solve::solve_in_place(&q.llt(faer::Side::Lower).ok()?, ystar.as_mut());
    let x: Vec<f64> = (0..d).map(|j| c[j] + s[j] * ystar[j]).collect();
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Standard test functions (known minima at 0).
pub mod test_functions {
    /// Sphere `Σ xⱼ²`.
    pub fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }
    /// Rosenbrock `Σ 100 (x_{j+1} − xⱼ²)² + (1 − xⱼ)²`, minimum 0 at (1, …, 1).
    pub fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2).map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2)).sum()
    }
    /// Rastrigin `10 D + Σ (xⱼ² − 10 cos 2πxⱼ)`, minimum 0 at the origin.
    pub fn rastrigin(x: &[f64]) -> f64 {
        10.0 * x.len() as f64 + x.iter().map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos()).sum::<f64>()
    }
}
