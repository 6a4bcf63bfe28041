//! Which evidence items pull against each other: what bringing one item within its stated
//! uncertainty would cost the rest of a fit, linearised at the fit's optimum.
//!
//! ## The constrained step
//! The fit minimises `C(d) = ‖r + J·d‖²` locally (the whitened stacked residuals `r` — evidence,
//! service penalty, priors — and their Jacobian `J` in prior-whitened coordinates), with the
//! Gauss–Newton matrix `H = JᵀJ` (at least the identity: the priors' rows) and the gradient
//! `g = Jᵀr`. The quadratic model's own minimum is `d₀ = −H⁻¹g` (zero at a converged optimum).
//! Asking item `i` to reach the goal `γ` (its residual `±1`: within one standard uncertainty) adds
//! the constraint `r_i + J_i·d = γ`; with a Lagrange multiplier the constrained minimum is
//!
//! `d = d₀ + (γ − r_i − J_i·d₀)/h · H⁻¹J_iᵀ`, with the leverage `h = J_i H⁻¹ J_iᵀ`,
//!
//! and it costs `ΔC = (γ − r_i − J_i·d₀)²/h` over the model's minimum. Of that, the item itself
//! gains `(r_i + J_i·d₀)² − γ²` and the rest loses the sum: the *cost to the rest*, split by row
//! group (an item, a measured mode's frequency or shape, the service check, a parameter's prior)
//! to say who gives. A low leverage means the parameters can hardly move the item without moving
//! much else: the item conflicts with the others under this model's form, and a large cost to the
//! rest is that conflict's size in units of χ².
//!
//! ## Limits
//! The figures are those of the local linear model: exact for a linear model, and for a nonlinear
//! one good while the step moves the residuals by amounts the linearisation follows (docs/bridge-3d.md
//! compares one with the nonlinear fit). Rows with zero derivative stay where they are: service
//! members below the penalty's onset that the step would load are not seen. A parameter at a
//! bound that the step would push beyond it is held there, and the step recomputed without it.
use crate::error::{Result, UpdateError};
use faer::Mat;

/// What bringing one item within its uncertainty costs the rest (module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Tension {
    /// The item (its row group's label).
    pub item: String,
    /// Its whitened residual at the optimum (σ).
    pub residual: f64,
    /// The goal asked of it (σ): ±1.
    pub goal: f64,
    /// Its leverage `h` (0…1, the hat matrix's diagonal): near 1 the parameters move the item
    /// without moving the rest, near 0 not without moving much else.
    pub leverage: f64,
    /// The decrease of the item's own cost, `(r_i + J_i·d₀)² − γ²`.
    pub gain: f64,
    /// The increase of the rest's cost (χ² units: evidence, service and priors but the item).
    pub cost: f64,
    /// The row groups that give most: (label, increase of their cost), largest first (at most
    /// [`GIVERS`]).
    pub gives: Vec<(String, f64)>,
    /// The parameters that move most: (label, move in prior standard deviations), largest first
    /// (at most [`GIVERS`]).
    pub moves: Vec<(String, f64)>,
}

/// How many givers and movers a [`Tension`] lists.
pub const GIVERS: usize = 4;

/// The problem the tensions are computed on: the stacked residuals, their Jacobian, and labels.
#[derive(Debug, Clone, Copy)]
pub struct Linearised<'a> {
    /// Jacobian of `r` in prior-whitened coordinates (rows as `r`, columns as `z`).
    pub j: &'a Mat<f64>,
    /// The whitened stacked residuals.
    pub r: &'a [f64],
    /// The row group of each row of `r` (rows of one group are summed).
    pub groups: &'a [String],
    /// Parameter labels (columns).
    pub params: &'a [String],
    /// Per parameter: the prior-whitened distance to its lower and upper bound (≤ 0, ≥ 0).
    pub room: &'a [(f64, f64)],
}

fn invalid(reason: String) -> UpdateError {
    UpdateError::Invalid(vbi_fe::InvalidValue { field: "tension".into(), value: "J".into(), reason })
}

/// Solve `H_ff y = b_f` over the free columns `free` (H = JᵀJ; at least I from the priors).
fn solve(h: &Mat<f64>, free: &[usize], b: &[f64]) -> Result<Vec<f64>> {
    let n = free.len();
    let a = Mat::<f64>::from_fn(n, n, |p, q| h[(free[p], free[q])]);
    let llt = a.llt(faer::Side::Lower).map_err(|e| invalid(format!("JᵀJ is not positive definite ({e:?})")))?;
    let mut y = Mat::<f64>::from_fn(n, 1, |p, _| b[free[p]]);
    faer::linalg::solvers::Solve::solve_in_place(&llt, y.as_mut());
    let mut out = vec![0.0; h.ncols()];
    for (p, &k) in free.iter().enumerate() {
        out[k] = y[(p, 0)];
    }
    Ok(out)
}

fn times(j: &Mat<f64>, d: &[f64]) -> Vec<f64> {
    (0..j.nrows()).map(|i| (0..j.ncols()).map(|k| j[(i, k)] * d[k]).sum()).collect()
}

/// The model's own minimum `d₀`, the constrained step `d`, the leverage and the row at `d₀`.
type Step = (Vec<f64>, Vec<f64>, f64, f64);

/// The Gauss–Newton matrix `H = JᵀJ` and the descent direction `−g = −Jᵀr`, shared by every row.
struct Normal {
    h: Mat<f64>,
    minus_g: Vec<f64>,
}

fn normal(lin: &Linearised) -> Normal {
    let (j, r) = (lin.j, lin.r);
    let minus_g = (0..j.ncols()).map(|k| -(0..r.len()).map(|q| j[(q, k)] * r[q]).sum::<f64>()).collect();
    Normal { h: j.transpose() * j, minus_g }
}

/// The constrained step for row `i` to reach `goal` over the free columns (module docs): the
/// step from the model's own minimum and its cost over that minimum; None when the row cannot be
/// moved (zero leverage).
fn constrained(lin: &Linearised, nm: &Normal, i: usize, goal: f64, free: &[usize]) -> Result<Option<Step>> {
    let (j, r, h) = (lin.j, lin.r, &nm.h);
    let n = j.ncols();
    let d0 = solve(h, free, &nm.minus_g)?;
    let ji: Vec<f64> = (0..n).map(|k| if free.contains(&k) { j[(i, k)] } else { 0.0 }).collect();
    let y = solve(h, free, &ji)?;
    let lev: f64 = ji.iter().zip(&y).map(|(a, b)| a * b).sum();
    if lev <= 1e-12 {
        return Ok(None);
    }
    let at0 = r[i] + ji.iter().zip(&d0).map(|(a, b)| a * b).sum::<f64>();
    let mu = (goal - at0) / lev;
    let d: Vec<f64> = d0.iter().zip(&y).map(|(a, b)| a + mu * b).collect();
    Ok(Some((d0, d, lev, at0)))
}

/// What bringing row `i` (an item's only row) to `goal` costs the rest; None when nothing moves
/// it (no parameter sees it, or every one that does is held at a bound).
pub fn tension(lin: &Linearised, i: usize, goal: f64) -> Result<Option<Tension>> {
    check(lin, i)?;
    tension_with(lin, &normal(lin), i, goal)
}

/// The shapes of `lin` agree and row `i` is one of its rows.
fn check(lin: &Linearised, i: usize) -> Result<()> {
    let n = lin.j.ncols();
    if lin.r.len() != lin.j.nrows() || lin.groups.len() != lin.r.len() || lin.params.len() != n || lin.room.len() != n || i >= lin.r.len() {
        return Err(invalid(format!(
            "row {i} of {} residuals, {} row groups, {}×{} Jacobian, {} parameters, {} bounds",
            lin.r.len(),
            lin.groups.len(),
            lin.j.nrows(),
            n,
            lin.params.len(),
            lin.room.len()
        )));
    }
    Ok(())
}

/// [`tension`] with the shapes checked and the normal equations formed.
fn tension_with(lin: &Linearised, nm: &Normal, i: usize, goal: f64) -> Result<Option<Tension>> {
    let n = lin.j.ncols();
    let mut free: Vec<usize> = (0..n).collect();
    // hold a parameter at its bound where the step would push it beyond (an active set)
    let (d0, d, lev, at0) = loop {
        let Some((d0, d, lev, at0)) = constrained(lin, nm, i, goal, &free)? else { return Ok(None) };
        let out: Vec<usize> = free
            .iter()
            .copied()
            .filter(|&k| {
                let (lo, hi) = lin.room[k];
                (lo >= -1e-9 && d[k] < 0.0) || (hi <= 1e-9 && d[k] > 0.0)
            })
            .collect();
        if out.len() == free.len() {
            return Ok(None);
        }
        if out.is_empty() {
            break (d0, d, lev, at0);
        }
        free.retain(|k| !out.contains(k));
    };
    let (a, b) = (times(lin.j, &d0), times(lin.j, &d));
    let mut groups: Vec<(String, f64)> = Vec::new();
    for q in 0..lin.r.len() {
        if q == i {
            continue;
        }
        let delta = (lin.r[q] + b[q]).powi(2) - (lin.r[q] + a[q]).powi(2);
        match groups.iter_mut().find(|(g, _)| *g == lin.groups[q]) {
            Some(e) => e.1 += delta,
            None => groups.push((lin.groups[q].clone(), delta)),
        }
    }
    let cost = groups.iter().map(|(_, v)| v).sum();
    groups.sort_by(|x, y| y.1.total_cmp(&x.1));
    groups.truncate(GIVERS);
    let mut moves: Vec<(String, f64)> = (0..n).map(|k| (lin.params[k].clone(), d[k] - d0[k])).collect();
    moves.sort_by(|x, y| y.1.abs().total_cmp(&x.1.abs()));
    moves.truncate(GIVERS);
    let gain = at0 * at0 - goal * goal;
    Ok(Some(Tension { item: lin.groups[i].clone(), residual: lin.r[i], goal, leverage: lev, gain, cost, gives: groups, moves }))
}

/// The tension of every row in `rows` whose residual lies outside ±1 (its own σ), the largest
/// cost first; an item that nothing moves has an infinite cost and no givers.
pub fn tensions(lin: &Linearised, rows: &[usize]) -> Result<Vec<Tension>> {
    let mut out = Vec::new();
    let Some(&first) = rows.first() else { return Ok(out) };
    // the shapes checked before the normal equations are formed from them
    check(lin, first)?;
    let nm = normal(lin);
    for &i in rows {
        check(lin, i)?;
        let r = lin.r[i];
        if r.abs() > 1.0 {
            let stuck = || Tension {
                item: lin.groups[i].clone(),
                residual: r,
                goal: r.signum(),
                leverage: 0.0,
                gain: r * r - 1.0,
                cost: f64::INFINITY,
                gives: vec![],
                moves: vec![],
            };
            out.push(tension_with(lin, &nm, i, r.signum())?.unwrap_or_else(stuck));
        }
    }
    out.sort_by(|x, y| y.cost.total_cmp(&x.cost));
    Ok(out)
}
