//! Stage 7: the traffic Monte Carlo — remaining life as a band, and conditioned on the service
//! record.
//!
//! The deterministic assessment takes one traffic: today's mix every day of the past and the
//! future, each train at its catalogue loads. Here each draw is one possible traffic history:
//!
//! * **Load level per train type** — a factor `a_k` on all of train k's stresses, lognormal with
//!   mean 1 and coefficient of variation `load_cov` (`σ² = ln(1 + cov²)`), drawn once per draw:
//!   the systematic uncertainty of a train type's real axle loads against the catalogue's. (The
//!   passage-to-passage scatter averages out over the ~10⁵ passages of a train type's history;
//!   what does not average out is the level.) The stresses of a passage scale with its axle loads
//!   (the bridge is linear, the vehicles' dynamics change little with their load), so a passage's
//!   cycles scale by `a_k`; the dead load does not. A passage's damage at `a` is the Miner sum of
//!   its scaled cycles ([`scaled_damage`]), interpolated between direct sums on a grid of `ln a`
//!   over the draws' range, linear in `(ln a, ln D)` (a power law is exact) or in D next to a
//!   zero. The grid is **checked where it is worst**: at every cell's midpoint the direct sum is
//!   compared, and a cell off by more than [`GRID_TOL`] is split (a cycle crossing a cut-off or a
//!   knee inside it), up to [`GRID_ROUNDS`] times; a cell that still fails holds a jump (a cycle
//!   crossing a cut-off) and the draws that fall into it are summed directly. The largest verified
//!   midpoint error is reported ([`MemberBand::grid_error`]).
//! * **Passages** — Poisson counts: over the past years the count of train k is
//!   `Poisson(365 n_k ∫₀ᴾ (1+g)^{−t} dt)` (traffic t years ago was today's divided by (1+g)^t:
//!   `growth` g, `P` the past years; g = 0 gives 365 n_k P), and over the rest of the service
//!   life `Poisson(365 n_k (S − P))` at today's level (no future growth is assumed).
//! * **Damage** of a point: `D_past = Σ_k N_k,past D_k(a_k)`, `D_service = D_past + Σ_k
//!   N_k,future D_k(a_k)`, the yearly rate today `D_year = 365 Σ_k n_k D_k(a_k)` and the remaining
//!   life `(1 − D_past)/D_year` (0 once `D_past ≥ 1`). A member's damage in a draw is that of its
//!   worst point in that draw.
//! * **Survival conditioning.** The bridge has stood `P` years without reported fatigue cracks;
//!   a draw in which a member's `D_past ≥ 1` is a history that did not happen. The distribution of
//!   the remaining life over the draws with `D_past < 1` is the survival-conditioned answer
//!   (Bayes with the record as the likelihood: a draw survives or not), given beside the
//!   unconditioned one with the probability of survival. A member whose median `D_past ≥ 1`
//!   contradicts the record: its model stresses are likely too high.
//!
//! Quantiles are the order statistics (nearest rank); the Monte Carlo standard error of the
//! median of `D_service` is from 20 batch medians (`sd/√20`). Every draw comes from one ChaCha8
//! stream seeded by `seed`: the same seed gives the same numbers on any machine.
//!
//! * **The model's open parameters** (a frame with a sensitivity run, [`crate::assess_all`]): the
//!   parameters the evidence leaves open drawn from their posterior, `u ~ N(0, corr)` in posterior
//!   standard deviations, their effect on each point's stresses under each train linearised as in
//!   [`crate::sensitivity`] (`ln a_pk = Σ_j h_pkj u_j`, from the ∓1 sd runs), added to the load
//!   level's `ln a` before the grid (the dead-load stresses stay the model's).
//!
//! * **Speeds** (`speed_cov` > 0): each passage's speed scatters around its train type's
//!   catalogue speed (cov `speed_cov`, truncated at ±2 cov); a history's ~10⁵ passages of a type
//!   give it the expected damage of one passage, so each passage's damage is scaled by the speed
//!   grid's `E[D(s)]/D(1)` ([`crate::speeds`]), the same in every draw.
//!
//! Not drawn (left to the bounds and the sensitivity): the S-N curve's scatter (the curves are the code's characteristic
//! ones; the sensitivity gives the mean curve).
use crate::damage::{cycles_at, StressHistories};
use crate::error::{AssessError, Result};
use rand::SeedableRng;
use rand_distr::{Distribution, Poisson, StandardNormal};
use vbi_fatigue::damage::{TrafficMix, DAYS_PER_YEAR};
use vbi_fatigue::rainflow::{Cycle, Residue};
use vbi_fatigue::sn::SnCurve;

/// Initial points of a passage's load-factor grid.
pub const GRID: usize = 17;
/// The largest relative error of the grid at a cell's midpoint that is accepted.
pub const GRID_TOL: f64 = 2e-3;
/// The most rounds of cell splitting.
pub const GRID_ROUNDS: usize = 10;
/// Batches of the standard error.
pub const BATCHES: usize = 20;

/// The settings of the Monte Carlo (see module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct McOptions {
    /// Draws (traffic histories), ≥ [`BATCHES`].
    pub draws: usize,
    /// Seed of the random stream.
    pub seed: u64,
    /// Yearly traffic growth over the past years (0.01 = 1 % a year; > −1).
    pub growth: f64,
    /// Coefficient of variation of each train type's load level (≥ 0).
    pub load_cov: f64,
    /// Coefficient of variation of a train type's speed from passage to passage (0: the catalogue
    /// speeds; the passages are run on a speed grid, `crate::speeds`).
    pub speed_cov: f64,
    /// Verify the speed grid against passages at every `speed_verify` of the catalogue speed over
    /// the grid's span (0: not verified; see [`crate::speeds`]).
    pub speed_verify: f64,
}

impl Default for McOptions {
    /// 2 000 draws, seed 1, no growth, load level cov 10 %, speed cov 5 % (assumptions: the
    /// catalogue trains are nominal, real traffic is not).
    fn default() -> Self {
        Self { draws: 2000, seed: 1, growth: 0.0, load_cov: 0.10, speed_cov: 0.05, speed_verify: 0.0 }
    }
}

impl McOptions {
    /// Refuse settings that cannot be drawn, naming them.
    pub fn check(&self) -> Result<()> {
        let bad = |option: &'static str, value: String, reason: &'static str| Err(AssessError::Option { option, value, reason });
        if self.draws < BATCHES || self.draws > 10_000_000 {
            return bad("--draws", self.draws.to_string(), "must be between 20 and 10⁷ draws");
        }
        if !(self.growth.is_finite() && self.growth > -1.0 && self.growth < 1.0) {
            return bad(
                "--growth",
                self.growth.to_string(),
                "a yearly growth rate in (−1, 1): at −1 or below past traffic would be infinite or negative",
            );
        }
        if !(self.load_cov.is_finite() && (0.0..=1.0).contains(&self.load_cov)) {
            return bad("--load-cov", self.load_cov.to_string(), "a coefficient of variation in [0, 1]");
        }
        if !(self.speed_cov.is_finite() && (0.0..=0.2).contains(&self.speed_cov)) {
            return bad("--speed-cov", self.speed_cov.to_string(), "a coefficient of variation in [0, 0.2] (the grid spans ±2 cov)");
        }
        if !(self.speed_verify.is_finite()
            && (self.speed_verify == 0.0 || (self.speed_verify >= 1e-3 && self.speed_verify <= self.speed_cov)))
        {
            return bad(
                "--verify-speed-grid",
                self.speed_verify.to_string(),
                "a spacing of speed factors in [0.001, --speed-cov] (finer than the grid, coarse enough to run)",
            );
        }
        Ok(())
    }
}

/// P5, P50, P95 of a quantity over the draws.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Band {
    /// 5 % quantile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95 % quantile.
    pub p95: f64,
}

impl Band {
    /// Nearest-rank quantiles of `v` (sorted here); `None` when empty.
    pub fn of(v: &mut [f64]) -> Option<Self> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[(((p * v.len() as f64).ceil() as usize).max(1) - 1).min(v.len() - 1)];
        Some(Band { p5: q(0.05), p50: q(0.5), p95: q(0.95) })
    }
}

/// A member's band on one curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MemberBand {
    /// The member.
    pub member: String,
    /// The curve's label.
    pub curve: String,
    /// Damage over the service life.
    pub service: Band,
    /// Its median's Monte Carlo standard error.
    pub service_p50_se: f64,
    /// Damage over the past years.
    pub past: Band,
    /// Remaining life (years; ∞ where nothing damages).
    pub remaining: Band,
    /// Share of the draws in which the member survived the past years (`D_past < 1`).
    pub survival: f64,
    /// Remaining life over the surviving draws (none survived: `None`).
    pub remaining_given_survival: Option<Band>,
    /// The largest relative error of the load-factor grids of the member's points at their cells'
    /// midpoints (checked; passages whose grid failed were summed directly).
    pub grid_error: f64,
}

/// A passage's damage as a function of ln a: grid points and, per cell, whether it was verified.
struct Grid {
    points: Vec<(f64, f64)>,
    ok: Vec<bool>,
}

impl Grid {
    /// The interpolated damage at `la`, or `None` in a cell that failed its check.
    fn at(&self, la: f64) -> Option<f64> {
        let g = &self.points;
        if g.len() == 1 {
            return Some(g[0].1);
        }
        let i = g.partition_point(|p| p.0 <= la).clamp(1, g.len() - 1) - 1;
        self.ok[i].then(|| interpolate(g[i], g[i + 1], la))
    }
}

fn interpolate((x0, d0): (f64, f64), (x1, d1): (f64, f64), la: f64) -> f64 {
    let w = ((la - x0) / (x1 - x0)).clamp(0.0, 1.0);
    if d0 > 0.0 && d1 > 0.0 {
        (d0.ln() * (1.0 - w) + d1.ln() * w).exp()
    } else {
        d0 * (1.0 - w) + d1 * w
    }
}

/// The checked grid of one passage over `[lo, hi]` of ln a (module docs), and its largest
/// verified midpoint error.
fn grid(cycles: &[Cycle], curve: &dyn SnCurve, dead: f64, lo: f64, hi: f64) -> (Grid, f64) {
    let d = |la: f64| scaled_damage(cycles, curve, dead, la.exp());
    if hi - lo < 1e-12 {
        return (Grid { points: vec![(lo, d(lo))], ok: vec![] }, 0.0);
    }
    let mut g: Vec<(f64, f64)> = (0..GRID).map(|i| lo + (hi - lo) * i as f64 / (GRID - 1) as f64).map(|x| (x, d(x))).collect();
    let mut ok = vec![false; g.len() - 1];
    let mut unchecked: Vec<usize> = (0..g.len() - 1).collect();
    let mut worst = 0.0f64;
    for _ in 0..GRID_ROUNDS {
        let mut split = Vec::new();
        for &i in &unchecked {
            let mid = 0.5 * (g[i].0 + g[i + 1].0);
            let (exact, via) = (d(mid), interpolate(g[i], g[i + 1], mid));
            let err = if exact > 0.0 { (via - exact).abs() / exact } else { via };
            if exact > 0.0 && err > GRID_TOL || exact == 0.0 && via > 0.0 {
                split.push((i, mid, exact));
            } else {
                ok[i] = true;
                worst = worst.max(if exact > 0.0 { err } else { 0.0 });
            }
        }
        if split.is_empty() {
            break;
        }
        // insert from the back so the indices hold; both halves are checked next round
        for &(i, mid, exact) in split.iter().rev() {
            g.insert(i + 1, (mid, exact));
            ok.insert(i + 1, false);
        }
        unchecked.clear();
        for (shift, &(i, _, _)) in split.iter().enumerate() {
            unchecked.extend([i + shift, i + shift + 1]);
        }
    }
    (Grid { points: g, ok }, worst)
}

/// Miner's damage of `cycles` with the live stresses scaled by `a` (the dead stress not).
/// Equal to `vbi_fatigue::damage::miner` of the scaled cycles (`tests/monte_carlo.rs`), without
/// building them.
pub fn scaled_damage(cycles: &[Cycle], curve: &dyn SnCurve, dead: f64, a: f64) -> f64 {
    cycles
        .iter()
        .map(|c| {
            let n = curve.cycles_to_failure(a * c.range, dead + a * c.min(), dead + a * c.max());
            if n.is_finite() {
                c.count / n
            } else {
                0.0
            }
        })
        .sum()
}

/// One point's damages on one curve in every draw: service, past, yearly rate today.
struct PointDraws {
    service: Vec<f64>,
    past: Vec<f64>,
    rate: Vec<f64>,
}

/// What scales one point's stresses: the draw's load level of the train, and the model's
/// parameters through the point's slopes `h[train][parameter]` when drawn.
/// Where a point's draws are: its index and curve's, and the speed grid.
struct At<'a> {
    p: usize,
    c: usize,
    speeds: Option<&'a crate::speeds::SpeedGrid>,
}

fn ln_scale(t: &Traffic, k: usize, h: Option<&[Vec<f64>]>) -> f64 {
    t.ln_a[k] + h.map_or(0.0, |h| h[k].iter().zip(&t.u).map(|(a, b)| a * b).sum())
}

fn point_draws(
    cycles: &[Vec<Cycle>],
    curve: &dyn SnCurve,
    dead: f64,
    traffic: &[Traffic],
    mix: &TrafficMix,
    h: Option<&[Vec<f64>]>,
    at: At,
) -> (PointDraws, f64) {
    let n = traffic.len();
    let mut d = PointDraws { service: Vec::with_capacity(n), past: Vec::with_capacity(n), rate: Vec::with_capacity(n) };
    let mut worst = 0.0f64;
    let fns: Vec<Grid> = (0..mix.trains.len())
        .map(|k| {
            let lo = traffic.iter().map(|t| ln_scale(t, k, h)).fold(f64::INFINITY, f64::min);
            let hi = traffic.iter().map(|t| ln_scale(t, k, h)).fold(f64::NEG_INFINITY, f64::max);
            let (f, e) = grid(&cycles[k], curve, dead, lo, hi);
            worst = worst.max(e);
            f
        })
        .collect();
    for t in traffic {
        let (mut s, mut q, mut y) = (0.0, 0.0, 0.0);
        for (k, (_, per_day)) in mix.trains.iter().enumerate() {
            let la = ln_scale(t, k, h);
            let mut dk = fns[k].at(la).unwrap_or_else(|| scaled_damage(&cycles[k], curve, dead, la.exp()));
            if let Some(g) = at.speeds {
                dk *= g.expected[at.c][at.p][k];
            }
            q += t.past[k] * dk;
            s += (t.past[k] + t.future[k]) * dk;
            y += DAYS_PER_YEAR * per_day * dk;
        }
        d.service.push(s);
        d.past.push(q);
        d.rate.push(y);
    }
    (d, worst)
}

/// One passage's damage at `e^{la}` through the checked grid the Monte Carlo builds over
/// `[lo, hi]` (for the tests), and the grid's verified midpoint error.
pub fn grid_damage(cycles: &[Cycle], curve: &dyn SnCurve, dead: f64, (lo, hi): (f64, f64), la: f64) -> (f64, f64) {
    let (g, e) = grid(cycles, curve, dead, lo, hi);
    (g.at(la).unwrap_or_else(|| scaled_damage(cycles, curve, dead, la.exp())), e)
}

/// The model's open parameters as the Monte Carlo draws them: `ln a_pk = Σ_j h[p][k][j] u_j`
/// scales point p's stresses under train k, with `u` the parameters in posterior standard
/// deviations from the file's values, drawn `N(0, corr)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelUncertainty {
    /// The parameters.
    pub labels: Vec<String>,
    /// `h[point][train][parameter]`.
    pub h: Vec<Vec<Vec<f64>>>,
    /// Their posterior correlations.
    pub corr: Vec<Vec<f64>>,
}

/// What the Monte Carlo needs of an assessment.
pub struct McInput<'a> {
    /// Check points (point, member).
    pub points: &'a [(String, String)],
    /// Their dead-load stresses (MPa).
    pub dead: &'a [f64],
    /// The passages' stress histories, in the mix's order.
    pub histories: &'a [StressHistories],
    /// The curves.
    pub curves: &'a [&'a dyn SnCurve],
    /// The mix.
    pub mix: &'a TrafficMix,
    /// Residue of the rainflow count.
    pub residue: Residue,
    /// Service and past years.
    pub years: crate::Years,
    /// The model's open parameters, drawn from their posterior (none: the model as given).
    pub model: Option<&'a ModelUncertainty>,
    /// The speed grid (none: the catalogue speeds).
    pub speeds: Option<&'a crate::speeds::SpeedGrid>,
}

/// One draw's traffic: per train the log load factor and the past and future counts; the model's
/// parameters in posterior standard deviations.
struct Traffic {
    ln_a: Vec<f64>,
    past: Vec<f64>,
    future: Vec<f64>,
    u: Vec<f64>,
}

/// A factor `L` with `L Lᵀ = corr` (eigen-decomposition, negative eigenvalues of a correlation
/// matrix that is not quite positive semi-definite clipped to 0), row-major.
fn correlation_factor(corr: &[Vec<f64>]) -> Result<Vec<Vec<f64>>> {
    let n = corr.len();
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (corr[i][j] + corr[j][i]));
    let evd = m
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|e| AssessError::Missing { what: format!("an eigen-decomposition of the posterior correlations ({e:?})") })?;
    let (s, u) = (evd.S(), evd.U());
    Ok((0..n).map(|i| (0..n).map(|j| u[(i, j)] * s[j].max(0.0).sqrt()).collect()).collect())
}

fn draw_traffic(
    rng: &mut rand_chacha::ChaCha8Rng,
    mix: &TrafficMix,
    opt: &McOptions,
    years: crate::Years,
    l: &[Vec<f64>],
) -> Result<Traffic> {
    let sigma = (1.0 + opt.load_cov * opt.load_cov).ln().sqrt();
    let g = (1.0 + opt.growth).ln();
    let past_years = if g.abs() < 1e-12 { years.past } else { (1.0 - (-g * years.past).exp()) / g };
    let future_years = (years.service - years.past).max(0.0);
    let poisson = |rng: &mut rand_chacha::ChaCha8Rng, lambda: f64| -> Result<f64> {
        if lambda <= 0.0 {
            return Ok(0.0);
        }
        let p = Poisson::new(lambda).map_err(|e| AssessError::Missing { what: format!("a Poisson count of mean {lambda}: {e}") })?;
        Ok(p.sample(rng))
    };
    let (mut ln_a, mut past, mut future) = (vec![], vec![], vec![]);
    for (_, n) in &mix.trains {
        let z: f64 = StandardNormal.sample(rng);
        ln_a.push(sigma * z - 0.5 * sigma * sigma);
        past.push(poisson(rng, DAYS_PER_YEAR * n * past_years)?);
        future.push(poisson(rng, DAYS_PER_YEAR * n * future_years)?);
    }
    let xi: Vec<f64> = (0..l.len()).map(|_| StandardNormal.sample(rng)).collect();
    let u = l.iter().map(|row| row.iter().zip(&xi).map(|(a, b)| a * b).sum()).collect();
    Ok(Traffic { ln_a, past, future, u })
}

/// Run the Monte Carlo (module docs): one band per member and curve, members in order of first
/// appearance, curves in order within a member.
pub fn run(input: &McInput, opt: &McOptions) -> Result<Vec<MemberBand>> {
    opt.check()?;
    let (points, mix, years) = (input.points, input.mix, input.years);
    if input.dead.len() != points.len() || input.histories.len() != mix.trains.len() {
        return Err(AssessError::Missing { what: "one dead-load stress per point and one passage per train of the mix".into() });
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opt.seed);
    let l = match input.model {
        Some(m) => correlation_factor(&m.corr)?,
        None => vec![],
    };
    let traffic: Vec<Traffic> = (0..opt.draws).map(|_| draw_traffic(&mut rng, mix, opt, years, &l)).collect::<Result<_>>()?;
    // draws[point][curve], with the grids' verified error
    let draws: Vec<Vec<(PointDraws, f64)>> = {
        use rayon::prelude::*;
        (0..points.len())
            .into_par_iter()
            .map(|p| {
                let cycles = cycles_at(input.histories, p, &points[p].0, input.residue)?;
                let h = input.model.map(|m| m.h[p].as_slice());
                Ok(input
                    .curves
                    .iter()
                    .enumerate()
                    .map(|(c, curve)| point_draws(&cycles, *curve, input.dead[p], &traffic, mix, h, At { p, c, speeds: input.speeds }))
                    .collect())
            })
            .collect::<Result<_>>()?
    };
    let mut members: Vec<&str> = vec![];
    for (_, m) in points {
        if !members.contains(&m.as_str()) {
            members.push(m);
        }
    }
    let mut out = Vec::new();
    for m in members {
        let at: Vec<usize> = (0..points.len()).filter(|&p| points[p].1 == m).collect();
        for (c, curve) in input.curves.iter().enumerate() {
            out.push(member_band(m, &curve.label(), &at, &draws, c));
        }
    }
    Ok(out)
}

fn member_band(member: &str, curve: &str, at: &[usize], draws: &[Vec<(PointDraws, f64)>], c: usize) -> MemberBand {
    let n = draws.first().and_then(|d| d.get(c)).map_or(0, |d| d.0.service.len());
    let grid_error = at.iter().map(|&p| draws[p][c].1).fold(0.0, f64::max);
    let (mut service, mut past, mut remaining) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    for r in 0..n {
        // the worst point of the member in this draw
        let (mut ds, mut dp, mut rate) = (0.0f64, 0.0f64, 0.0f64);
        for &p in at {
            let d = &draws[p][c].0;
            if d.service[r] > ds || (d.service[r] == ds && d.past[r] > dp) {
                (ds, dp, rate) = (d.service[r], d.past[r], d.rate[r]);
            }
        }
        service.push(ds);
        past.push(dp);
        remaining.push(if dp >= 1.0 {
            0.0
        } else if rate > 0.0 {
            (1.0 - dp) / rate
        } else {
            f64::INFINITY
        });
    }
    let mut alive: Vec<f64> = past.iter().zip(&remaining).filter(|(d, _)| **d < 1.0).map(|(_, r)| *r).collect();
    let survival = alive.len() as f64 / n as f64;
    let batch = n / BATCHES;
    let mut medians: Vec<f64> =
        (0..BATCHES).filter_map(|b| Band::of(&mut service[b * batch..(b + 1) * batch].to_vec()).map(|x| x.p50)).collect();
    let mean = medians.iter().sum::<f64>() / BATCHES as f64;
    let sd = (medians.iter_mut().map(|x| (*x - mean).powi(2)).sum::<f64>() / (BATCHES - 1) as f64).sqrt();
    let band = |v: &mut Vec<f64>| Band::of(v).unwrap_or(Band { p5: 0.0, p50: 0.0, p95: 0.0 });
    MemberBand {
        member: member.into(),
        curve: curve.into(),
        service: band(&mut service),
        service_p50_se: sd / (BATCHES as f64).sqrt(),
        past: band(&mut past),
        remaining: band(&mut remaining),
        survival,
        remaining_given_survival: Band::of(&mut alive),
        grid_error,
    }
}
