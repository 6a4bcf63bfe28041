//! The loop: residual of the declared model → which effects could explain it → fit them → add the
//! best → refit → repeat until the residual is at the noise level → report.
//!
//! ## Choosing, and knowing when not to
//! Each step fits every remaining candidate effect beside the effects already chosen and scores
//! it by the Bayesian information criterion with the residuals that are independent:
//! `BIC = χ²/τ + k ln(ν/τ)` (ν residuals, k parameters, τ the samples per independent residual
//! of the current model's residual, `crate::noise`: 1 for modal data and for a white residual;
//! a smooth misfit sampled at 200 Hz has τ of tens to hundreds, and χ² summed over it counts the
//! same evidence τ times). An effect must buy more than `ln(ν/τ)` of χ²/τ per parameter, so
//! neither noise nor the detail of a smooth misfit is explained. The best candidate is added if
//! it lowers the BIC by more than [`MIN_GAIN`]; the loop stops when none does, when χ² is at the
//! noise level (`χ² ≤ ν + 2√(2ν)`: a correct model has `E χ² = ν`, standard deviation `√(2ν)`),
//! or at `max_effects`, which the last step then says.
//!
//! **No compensation.** From the second step on, a candidate is admitted only if it was
//! significant alone at the first (it lowered the declared model's BIC by more than
//! [`MIN_GAIN`] by itself): an effect that pays only together with the chosen ones moved to
//! compensate it (a stiffness loss beside a mass loss beside springs) is passed over and named
//! in the step's reason.
//!
//! **Plausibility.** Each effect states the range it plausibly takes on a declared model
//! (`Effect::implausible`: a global stiffness or mass change beyond ±30 %, a local loss beyond
//! 50 %, a point mass beyond 20 % of the span's mass, a damping ratio outside 0.3–5 %, a
//! suspension beyond a factor 2); a fitted value outside it is reported as a finding to question,
//! not a fit ([`Selection::questioned`]). So is a pair of effects whose parameters are correlated
//! beyond [`COMPENSATING_CORRELATION`] at the final model (from the curvature of χ² there): each
//! is named as compensating the other.
//!
//! **Adequacy.** After the last step the RMS residual is compared with the noise (`√(χ²/ν)`, the
//! noise as declared or as read from the record): above [`ADEQUATE_RATIO`] the verdict says that
//! something the library lacks remains and that the effects found are conditional on it
//! ([`Adequacy`]). So it does when the residual is small against the noise but its excess is
//! significant: χ² of noise alone has mean ν and standard deviation `√(2ντ)` for residuals
//! correlated over τ samples, widened by the noise scale's own uncertainty u (an estimated σ² is
//! uncertain by `√(2/n)` from n samples; a default σ by 1), so an excess `(χ² − ν)/√(2ντ + (uν)²)`
//! above [`ADEQUATE_EXCESS_SIGMAS`] is a structure the model does not reproduce — compensating
//! effects fitted to a model-form difference (a beam declared for a truss) leave exactly that.
//!
//! **Screening, then a joint refit.** The first step fits each candidate by DE-Q from random
//! starts in its bounds. Later steps first *screen*: the new effect's parameters by DE-Q with the
//! chosen effects' parameters held at their fitted values (a search of 1–3 dimensions instead of
//! up to 9; its χ² is an upper bound of the joint one). Then the best [`JOINT_REFITS`] candidates
//! have every parameter freed and refined from the screened point (Nelder–Mead,
//! [`crate::optimize::polish`]); if the best of them is added, so has any other whose screened BIC
//! comes within [`AMBIGUITY`] of it, so that the choice and the "equally good" set are made on
//! joint values only. An effect that improves
//! the fit only by moving the chosen ones a long way (compensation, not explanation) is not
//! promoted by screening; one that does so near the chosen values is found by the refit. After an
//! effect is added and the data are read again (passages: re-aligned), the parameters are refined
//! from where they were, not searched again from scratch. Each candidate says whether its χ² is
//! joint ([`Candidate::joint`]). An effect with a declared value inside its bounds
//! ([`Effect::start`]: a frame's `vary` parameters, whose file values the evidence already put near
//! the truth, each eigen-solve of the frame costing tens of milliseconds) is fitted instead by
//! Nelder–Mead from that value: a local update, as model updating from a calibrated model is,
//! rather than a global search of bounds that span factors of four.
//!
//! **Non-unique explanations.** Every candidate whose BIC is within [`AMBIGUITY`] of the best
//! explains the data as well, within the noise. Then the report names them as one non-unique set,
//! each with its fit, and names the measurement that would tell them apart: over a list of
//! observables the data do not contain (frequencies of unmeasured modes, shape components at
//! other points), the one where the candidates' fitted models differ most, in units of its
//! uncertainty. The model carries the best-scoring member, flagged as not unique.
//!
//! **Uncertainty** of a fitted parameter: from the curvature of χ² at the optimum
//! (covariance ≈ 2 H⁻¹, H the Hessian of χ² by central differences at 1 % of each range), with
//! the target's nuisance parameters (a passage's arrival) minimised out at every point
//! ([`Target::chi2_profiled`]): the curvature of the profile is that of the marginal, so a
//! parameter correlated with a nuisance carries its uncertainty. The curvature counts every
//! residual as independent and the noise as stated, so the covariance is scaled by τ (the final
//! residual's correlation time) and, when χ² > ν, by the Birge ratio χ²/ν.
use crate::compare::Pair;
use crate::effects::{Effect, Param};
use crate::error::Result;
use crate::measured::ModalData;
use crate::model::{check, chi2, residuals, static_deflection, BeamWithEffects, DEFAULT_SIGMA_F, DEFAULT_SIGMA_PHI, DEFAULT_SIGMA_STATIC};
use crate::optimize::{minimize, polish, DeOptions, PolishOptions};
use rayon::prelude::*;
use vbi_fe::spec::BeamSpec;

/// A candidate must lower the BIC by more than this to be added.
pub const MIN_GAIN: f64 = 2.0;

/// Candidates within this BIC of the best are reported as equally good (about 2σ).
pub const AMBIGUITY: f64 = 4.0;

/// After screening, the best this many candidates have every parameter refitted.
pub const JOINT_REFITS: usize = 3;

/// Settings of [`explain_modes`].
#[derive(Clone)]
pub struct Options<'a> {
    /// Told what the loop is doing (e.g. to drive a progress display).
    pub progress: Option<&'a (dyn Fn(&str) + Sync)>,
    /// Seed of the optimiser.
    pub seed: u64,
    /// Largest number of effects added.
    pub max_effects: usize,
    /// Largest number of DE generations per fit.
    pub max_generations: usize,
    /// Screen every effect by the global search of its bounds (DE), also those with a declared
    /// value to refine from ([`Effect::start`]; module docs, *screening*).
    pub global: bool,
}

impl Default for Options<'_> {
    fn default() -> Self {
        Self { progress: None, seed: 7, max_effects: 3, max_generations: 80, global: false }
    }
}

/// One fitted parameter.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FittedParam {
    /// The parameter.
    pub param: Param,
    /// Value.
    pub value: f64,
    /// Standard uncertainty (from the curvature of χ²).
    pub sigma: f64,
}

/// A candidate at one step.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Candidate {
    /// Effect name.
    pub effect: String,
    /// χ² with this effect added (all parameters refitted when `joint`; otherwise the effects
    /// already chosen held at their values, an upper bound of the joint χ²).
    pub chi2: f64,
    /// BIC.
    pub bic: f64,
    /// Its parameters (the chosen effects' first, then this one's).
    pub params: Vec<f64>,
    /// Description with values.
    pub description: String,
    /// Whether every parameter was refitted (see [`Candidate::chi2`]).
    pub joint: bool,
}

/// One step of the loop.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Step {
    /// χ² and BIC before the step.
    pub chi2_before: f64,
    /// BIC before.
    pub bic_before: f64,
    /// Candidates, best first.
    pub candidates: Vec<Candidate>,
    /// The effect added (None: the loop stopped).
    pub added: Option<String>,
    /// Candidates that explain the data equally well (more than one: not unique).
    pub equally_good: Vec<String>,
    /// The measurement that would tell the equally good ones apart.
    pub discriminating_measurement: Option<String>,
    /// Why the loop went on or stopped.
    pub reason: String,
    /// Samples per independent residual at the start of the step (`crate::noise`).
    pub correlation_time: f64,
    /// The effective number of residuals ν/τ the step scored with.
    pub nu_effective: f64,
}

/// The outcome.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Report {
    /// Residuals ν.
    pub n_residuals: usize,
    /// χ² of the declared model.
    pub chi2_before: f64,
    /// χ² of the final model.
    pub chi2_after: f64,
    /// Mode pairs of the declared model.
    pub pairs_before: Vec<Pair>,
    /// Mode pairs of the final model.
    pub pairs_after: Vec<Pair>,
    /// MAC matrix `[measured][model mode]` of the declared model.
    pub mac_before: Vec<Vec<f64>>,
    /// MAC matrix of the final model.
    pub mac_after: Vec<Vec<f64>>,
    /// Effects found, in order, with fitted values.
    pub effects: Vec<(String, String, Vec<FittedParam>)>,
    /// Whether each found effect is a unique explanation.
    pub unique: Vec<bool>,
    /// Per effect found, why its value is a finding to question, or `None`.
    pub questioned: Vec<Option<String>>,
    /// Whether the final model reaches the data.
    pub adequacy: Adequacy,
    /// The steps.
    pub steps: Vec<Step>,
}

impl Report {
    /// RMS relative frequency error (%) before and after.
    pub fn frequency_rms_percent(&self) -> (f64, f64) {
        let rms = |p: &[Pair]| (p.iter().map(|q| q.f_error * q.f_error).sum::<f64>() / p.len().max(1) as f64).sqrt() * 100.0;
        (rms(&self.pairs_before), rms(&self.pairs_after))
    }
}

/// What the loop fits: a χ² of a model against some data, the effects those data can see, and
/// the observables they lack (for the measurement that would separate equally good explanations).
pub trait Target: Sync {
    /// χ² of the model at p (`+∞` if it cannot be built).
    fn chi2(&self, model: &BeamWithEffects, p: &[f64]) -> f64;
    /// Whether these data can see the effect at all.
    fn accepts(&self, e: &dyn Effect) -> bool;
    /// Observables the data lack, predicted by a model: (label, value, uncertainty).
    fn observables(&self, model: &BeamWithEffects, p: &[f64]) -> Vec<(String, f64, f64)>;
    /// Read the data again through a better model, when how they are read depends on the model
    /// (passages: the alignment); `false` when nothing changed. The loop calls it after each
    /// effect it adds, then refits.
    fn refine(&mut self, _model: &BeamWithEffects, _p: &[f64]) -> Result<bool> {
        Ok(false)
    }
    /// χ² evaluations so far, where the target counts them (for timings; 0 otherwise).
    fn evaluations(&self) -> usize {
        0
    }
    /// χ² with the target's nuisance parameters (passages: the arrivals) minimised out at p: the
    /// uncertainties come from its curvature, so that they carry the nuisances' own. The plain
    /// χ² where there are none.
    fn chi2_profiled(&self, model: &BeamWithEffects, p: &[f64]) -> f64 {
        self.chi2(model, p)
    }
    /// Samples per independent residual of the model at p (`crate::noise`: the residual's
    /// integrated autocorrelation time); 1 where the residuals are independent (modal data).
    fn correlation_time(&self, _model: &BeamWithEffects, _p: &[f64]) -> f64 {
        1.0
    }
    /// The relative uncertainty of the noise scale χ² is measured in: 0 where the noise is
    /// declared, about `√(2/n)` where a σ was estimated from n samples (σ² from n samples is
    /// uncertain by that), 1 where it is a default guess ([`Adequacy`]).
    fn noise_scale_uncertainty(&self) -> f64 {
        0.0
    }
}

/// How a step scores a fit: `BIC = χ²/τ + k ln(ν/τ)` with τ the residual's correlation time
/// (module docs).
#[derive(Debug, Clone, Copy)]
struct Score {
    tau: f64,
    ln: f64,
}

impl Score {
    fn new(nu: usize, tau: f64) -> Self {
        let tau = if tau.is_finite() { tau.max(1.0) } else { 1.0 };
        Self { tau, ln: (nu as f64 / tau).max(1.0).ln() }
    }
    fn bic(&self, chi2: f64, k: usize) -> f64 {
        chi2 / self.tau + k as f64 * self.ln
    }
}

/// Wall time of one stage of a run: (what, seconds, χ² evaluations).
pub type Timing = (String, f64, usize);

/// Time `f` as the stage `what` of `timings`, with the target's evaluations during it.
fn timed<T>(timings: &mut Vec<Timing>, what: String, target: &dyn Target, f: impl FnOnce() -> T) -> T {
    let (t0, e0) = (std::time::Instant::now(), target.evaluations());
    let r = f();
    timings.push((what, t0.elapsed().as_secs_f64(), target.evaluations() - e0));
    r
}

/// Measured modes as a [`Target`].
pub struct ModalTarget<'a>(pub &'a ModalData);

impl Target for ModalTarget<'_> {
    fn chi2(&self, model: &BeamWithEffects, p: &[f64]) -> f64 {
        chi2(model, p, self.0)
    }
    fn accepts(&self, e: &dyn Effect) -> bool {
        e.structural()
    }
    fn observables(&self, model: &BeamWithEffects, p: &[f64]) -> Vec<(String, f64, f64)> {
        observables(model, p, self.0)
    }
    /// Declared uncertainties are taken as given; a default one is a guess.
    fn noise_scale_uncertainty(&self) -> f64 {
        if self.0.frequency_sigma_hz.is_some() && self.0.shape_sigma.is_some() {
            0.0
        } else {
            1.0
        }
    }
}

/// Fit the last effect of `model` with the parameters of the ones before it held at `held`
/// (all of them when `held` is empty): DE-Q over the new parameters only.
fn fit_held(model: &BeamWithEffects, target: &dyn Target, opt: &Options, held: &[f64]) -> Result<(Vec<f64>, f64)> {
    let (lo, hi) = model.bounds();
    let k = held.len().min(lo.len());
    let (lo, hi) = (&lo[k..], &hi[k..]);
    let with = |q: &[f64]| -> Vec<f64> { held.iter().chain(q).copied().collect() };
    if lo.is_empty() {
        return Ok((held.to_vec(), target.chi2(model, held)));
    }
    if let Some(start) = model.effects.last().and_then(|e| e.start()).filter(|s| s.len() == lo.len() && !opt.global) {
        // a declared value to refine from (module docs, *screening*)
        let o = PolishOptions { vtr1: 1e-5, vtr2: 1e-3, max_evaluations: 60 * (lo.len() + 1), ..Default::default() };
        let r = polish(|q| target.chi2_profiled(model, &with(q)), &start, lo, hi, &o)?;
        return Ok((with(&r.x), r.value));
    }
    let de = DeOptions {
        np: (10 * lo.len()).max(15),
        quadratic: true,
        max_generations: opt.max_generations,
        vtr1: 1e-4,
        vtr2: 1e-3,
        seed: opt.seed,
        ..Default::default()
    };
    let r = minimize(|q| target.chi2_profiled(model, &with(q)), lo, hi, &de)?;
    Ok((with(&r.x), r.value))
}

/// Free every parameter of `model` from `start` and refine (Nelder–Mead, [`polish`]) on χ² with
/// the target's nuisances profiled out ([`Target::chi2_profiled`]: a passage's arrival is fitted
/// jointly with the effects, not held at the value the previous model gave): never worse than
/// `start`.
fn refit(model: &BeamWithEffects, target: &dyn Target, start: &[f64]) -> Result<(Vec<f64>, f64)> {
    let (lo, hi) = model.bounds();
    if lo.is_empty() {
        return Ok((vec![], target.chi2(model, &[])));
    }
    let o = PolishOptions { vtr1: 1e-5, vtr2: 1e-3, max_evaluations: 60 * (lo.len() + 1), ..Default::default() };
    let r = polish(|p| target.chi2_profiled(model, p), start, &lo, &hi, &o)?;
    Ok((r.x, r.value))
}

/// A fitted candidate, scored.
fn candidate(c: &dyn Effect, m: &BeamWithEffects, p: Vec<f64>, x2: f64, score: Score, joint: bool) -> Candidate {
    let own = &p[p.len().saturating_sub(c.parameters().len())..];
    Candidate { effect: c.name(), chi2: x2, bic: score.bic(x2, m.n_params()), description: c.describe(own), params: p, joint }
}

/// The Hessian of χ² at `p` by central differences with steps `h` (`2n² + 1` evaluations of `f`).
fn hessian(f: &dyn Fn(&[f64]) -> f64, p: &[f64], h: &[f64]) -> faer::Mat<f64> {
    let n = p.len();
    let f0 = f(p);
    let at = |d: &[(usize, f64)]| {
        let mut q = p.to_vec();
        for &(j, s) in d {
            q[j] += s;
        }
        f(&q)
    };
    let mut hess = faer::Mat::<f64>::zeros(n, n);
    for a in 0..n {
        hess[(a, a)] = (at(&[(a, h[a])]) - 2.0 * f0 + at(&[(a, -h[a])])) / (h[a] * h[a]);
        for b in 0..a {
            let v = (at(&[(a, h[a]), (b, h[b])]) - at(&[(a, h[a]), (b, -h[b])]) - at(&[(a, -h[a]), (b, h[b])])
                + at(&[(a, -h[a]), (b, -h[b])]))
                / (4.0 * h[a] * h[b]);
            hess[(a, b)] = v;
            hess[(b, a)] = v;
        }
    }
    hess
}

/// The finite-difference steps of [`hessian`]: 1 % of each parameter's range.
fn steps_of(model: &BeamWithEffects) -> Vec<f64> {
    let (lo, hi) = model.bounds();
    lo.iter().zip(&hi).map(|(l, h)| 0.01 * (h - l)).collect()
}

/// Standard uncertainties from the curvature of χ² at `p` (see module docs) and the parameters'
/// correlation matrix `ρ_ab = C_ab/√(C_aa C_bb)` with `C = 2H⁻¹` (NaN where a parameter is
/// unbounded).
fn uncertainty_and_correlation(model: &BeamWithEffects, p: &[f64], target: &dyn Target) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = p.len();
    let f = |q: &[f64]| target.chi2_profiled(model, q);
    let hess = hessian(&f, p, &steps_of(model));
    // the diagonal of H⁻¹ (LU: the curvature need not be positive away from the optimum); a
    // singular H shows as non-finite entries: every parameter then is unbounded
    let mut inv = faer::Mat::<f64>::identity(n, n);
    faer::linalg::solvers::Solve::solve_in_place(&hess.partial_piv_lu(), inv.as_mut());
    if (0..n).any(|j| !inv[(j, j)].is_finite()) {
        return (vec![f64::INFINITY; n], vec![vec![f64::NAN; n]; n]);
    }
    let corr = (0..n).map(|a| (0..n).map(|b| inv[(a, b)] / (inv[(a, a)] * inv[(b, b)]).abs().sqrt()).collect()).collect();
    ((0..n).map(|j| (2.0 * inv[(j, j)]).abs().sqrt()).collect(), corr)
}

/// Two effects whose parameters are correlated beyond this at the final model compensate each
/// other: the data fix their combination, not each of them.
pub const COMPENSATING_CORRELATION: f64 = 0.9;

/// Observables the data lack, predicted by a model: (label, value, uncertainty).
fn observables(model: &BeamWithEffects, p: &[f64], data: &ModalData) -> Vec<(String, f64, f64)> {
    let mut out = Vec::new();
    let half = 0.5 * model.base.span;
    if let Ok(w) = model.state(p).and_then(|st| static_deflection(&st, half, 1e5, half)) {
        out.push(("the static deflection at midspan under 100 kN at midspan (a load test)".to_string(), w, DEFAULT_SIGMA_STATIC * w.abs()));
    }
    let Ok(pred) = model.predict(p, data) else { return out };
    let (shapes, _) = crate::model::measured_shapes(data);
    let pairs = crate::compare::pair_modes(&data.frequency_hz, &shapes, &pred.frequency_hz, &pred.shapes);
    let used: Vec<usize> = pairs.iter().map(|q| q.model).collect();
    for (j, f) in pred.frequency_hz.iter().enumerate().filter(|(j, _)| !used.contains(j)) {
        out.push((format!("the frequency of the model's mode {} (not measured)", j + 1), *f, DEFAULT_SIGMA_F * f));
    }
    let Ok(mm) = model.modal(p, data.n_modes() + 3) else { return out };
    let mut phi = vec![0.0; mm.n_modes()];
    for q in &pairs {
        // the model shape normalised to its value at the measured sensors (as the data would be)
        let a = &pred.shapes[q.model];
        let b = &shapes[q.measured];
        let alpha = a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>() / a.iter().map(|x| x * x).sum::<f64>().max(f64::MIN_POSITIVE);
        let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 1..20 {
            let x = k as f64 / 20.0 * model.base.span;
            mm.shape_at(x, &mut phi);
            out.push((
                format!("mode {}'s vertical shape at x = {:.2} m", q.measured + 1, x),
                alpha * phi[q.model],
                DEFAULT_SIGMA_PHI * peak,
            ));
        }
    }
    out
}

/// The observables that separate the fitted models most, ranked by how many of their
/// uncertainties the models' predictions lie apart: the best in full, then the next two.
fn discriminator(models: &[(BeamWithEffects, Vec<f64>)], target: &dyn Target, names: &[String]) -> Option<String> {
    let obs: Vec<Vec<(String, f64, f64)>> = models.iter().map(|(m, p)| target.observables(m, p)).collect();
    let n = obs.iter().map(Vec::len).min()?;
    let mut ranked: Vec<(f64, usize)> = Vec::new();
    for k in 0..n {
        let label = &obs[0][k].0;
        if obs.iter().any(|o| &o[k].0 != label) {
            continue;
        }
        let vals: Vec<f64> = obs.iter().map(|o| o[k].1).collect();
        let sigma = obs[0][k].2.max(f64::MIN_POSITIVE);
        let spread = vals.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)) - vals.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        if (spread / sigma).is_finite() {
            ranked.push((spread / sigma, k));
        }
    }
    ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (best, k) = *ranked.first()?;
    let values = names.iter().zip(&obs).map(|(nm, o)| format!("{nm}: {:.4e}", o[k].1)).collect::<Vec<_>>().join(", ");
    let mut out = format!("measure {} ({values}; {best:.1}σ apart)", obs[0][k].0);
    for &(score, k) in ranked.iter().skip(1).take(2) {
        out += &format!("; next, {} ({score:.1}σ)", obs[0][k].0);
    }
    Some(out)
}

/// The outcome of [`select`]: which effects of the library, their parameters and uncertainties.
pub struct Selection {
    /// χ² of the declared model.
    pub chi2_before: f64,
    /// χ² of the final model.
    pub chi2_after: f64,
    /// Library indices of the effects added, in order.
    pub chosen: Vec<usize>,
    /// Their parameters.
    pub params: Vec<f64>,
    /// Their standard uncertainties.
    pub sigma: Vec<f64>,
    /// Whether each added effect was a unique explanation.
    pub unique: Vec<bool>,
    /// The steps.
    pub steps: Vec<Step>,
    /// Wall time of each fit, re-alignment and the uncertainties.
    pub timings: Vec<Timing>,
    /// Whether the final model reaches the data.
    pub adequacy: Adequacy,
    /// Per effect added, why its fitted value is a finding to question (outside what the effect
    /// plausibly is), or `None`.
    pub questioned: Vec<Option<String>>,
}

/// What one step of [`select`] fits against: the base, the library, the effects chosen so far and
/// their parameters.
struct StepContext<'a, 'e> {
    declared: &'a BeamWithEffects<'a>,
    library: &'a [&'e dyn Effect],
    score: Score,
    chosen: &'a [usize],
    p_cur: &'a [f64],
    step: usize,
}

impl<'e> StepContext<'_, 'e> {
    fn model(&self, extra: usize) -> BeamWithEffects<'e> {
        self.declared.with_effects(self.chosen.iter().chain([&extra]).map(|&i| self.library[i]).collect())
    }
}

/// Each remaining candidate fitted beside the chosen ones, their parameters held (see module docs).
fn screen(ctx: &StepContext, target: &dyn Target, opt: &Options, timings: &mut Vec<Timing>) -> Result<Vec<(Candidate, usize)>> {
    let mut cands = Vec::new();
    let held = if ctx.chosen.is_empty() { "" } else { ", the chosen held" };
    for (ci, c) in ctx.library.iter().enumerate().filter(|(ci, c)| target.accepts(**c) && !ctx.chosen.contains(ci)) {
        let m = ctx.model(ci);
        if let Some(pr) = opt.progress {
            pr(&format!("step {}: fitting {}{held}", ctx.step, c.name()));
        }
        let what = format!("step {}: fit {}{held}", ctx.step, c.name());
        let (p, x2) = timed(timings, what, target, || fit_held(&m, target, opt, ctx.p_cur))?;
        cands.push((candidate(*c, &m, p, x2, ctx.score, ctx.chosen.is_empty()), ci));
    }
    Ok(cands)
}

/// The screened χ² is an upper bound of the joint one: free every parameter of the best few, and
/// of any other that comes within AMBIGUITY of the best joint fit when that one is added.
fn joint_refits(
    ctx: &StepContext,
    target: &dyn Target,
    opt: &Options,
    bic_cur: f64,
    cands: &mut [(Candidate, usize)],
    timings: &mut Vec<Timing>,
) -> Result<()> {
    let (t0, e0) = (std::time::Instant::now(), target.evaluations());
    let mut names = Vec::new();
    loop {
        cands.sort_by(|a, b| a.0.bic.total_cmp(&b.0.bic));
        let best_joint = cands.iter().filter(|c| c.0.joint).map(|c| c.0.bic).fold(f64::INFINITY, f64::min);
        // the rest matter only when the best is added (they may be equally good)
        let adds = best_joint < bic_cur - MIN_GAIN;
        let todo: Vec<usize> = (0..cands.len())
            .filter(|&k| !cands[k].0.joint && (k < JOINT_REFITS || (adds && cands[k].0.bic <= best_joint + AMBIGUITY)))
            .collect();
        if todo.is_empty() {
            break;
        }
        if let Some(pr) = opt.progress {
            let list: Vec<&str> = todo.iter().map(|&k| cands[k].0.effect.as_str()).collect();
            pr(&format!("step {}: every parameter refitted for {}", ctx.step, list.join(", ")));
        }
        let refits: Vec<Result<(Vec<f64>, f64)>> =
            todo.par_iter().map(|&k| refit(&ctx.model(cands[k].1), target, &cands[k].0.params)).collect();
        for (&k, r) in todo.iter().zip(refits) {
            let (p, x2) = r?;
            let ci = cands[k].1;
            names.push(cands[k].0.effect.clone());
            cands[k].0 = candidate(ctx.library[ci], &ctx.model(ci), p, x2, ctx.score, true);
        }
    }
    if !names.is_empty() {
        let what = format!("step {}: every parameter refitted ({})", ctx.step, names.join(", "));
        timings.push((what, t0.elapsed().as_secs_f64(), target.evaluations() - e0));
    }
    Ok(())
}

/// The loop itself (see module docs) for any [`Target`] with `nu` residuals.
pub fn select(target: &mut dyn Target, nu: usize, declared: &BeamWithEffects, library: &[&dyn Effect], opt: &Options) -> Result<Selection> {
    let declared = &declared.with_effects(vec![]);
    // with the target's nuisances profiled out, as every candidate's fit (passages: the arrivals)
    let chi2_before = target.chi2_profiled(declared, &[]);
    let mut chosen: Vec<usize> = Vec::new();
    let (mut p_cur, mut chi2_cur) = (Vec::new(), chi2_before);
    let (mut steps, mut unique) = (Vec::new(), Vec::new());
    let mut timings = Vec::new();
    let noise = nu as f64 + 2.0 * (2.0 * nu as f64).sqrt();
    let model_with =
        |extra: Option<usize>, chosen: &[usize]| declared.with_effects(chosen.iter().chain(extra.iter()).map(|&i| library[i]).collect());
    // each effect's gain alone over the declared model (the first step fits every one alone)
    let mut alone: Vec<f64> = vec![f64::NAN; library.len()];
    for _ in 0..opt.max_effects {
        let tau = target.correlation_time(&model_with(None, &chosen), &p_cur);
        let score = Score::new(nu, tau);
        let bic_cur = score.bic(chi2_cur, p_cur.len());
        let stop = |reason: &str| Step {
            correlation_time: score.tau,
            nu_effective: nu as f64 / score.tau,
            ..stop_step(chi2_cur, bic_cur, reason)
        };
        if chi2_cur <= noise {
            steps.push(stop("the residual is at the noise level"));
            break;
        }
        let ctx = StepContext { declared, library, score, chosen: &chosen, p_cur: &p_cur, step: steps.len() + 1 };
        let cands = candidates(&ctx, &*target, opt, bic_cur, &mut alone, &mut timings)?;
        let (best, bi, equal, skipped) = match decide(&cands, bic_cur, chosen.is_empty(), &alone) {
            Ok(d) => d,
            Err(reason) => {
                let mut s = stop(&reason);
                s.candidates = cands.into_iter().map(|c| c.0).collect();
                steps.push(s);
                break;
            }
        };
        let names: Vec<String> = equal.iter().map(|c| c.0.effect.clone()).collect();
        let models: Vec<(BeamWithEffects, Vec<f64>)> =
            equal.iter().map(|(c, ci)| (model_with(Some(*ci), &chosen), c.params.clone())).collect();
        let disc = (equal.len() > 1).then(|| discriminator(&models, target, &names)).flatten();
        unique.push(equal.len() == 1);
        chosen.push(bi);
        p_cur = best.params.clone();
        chi2_cur = best.chi2;
        // read the data again through the model found (passages: re-align), and refit there
        let (t0, e0) = (std::time::Instant::now(), target.evaluations());
        if let Some((p, x2)) = reread(target, &model_with(None, &chosen), &p_cur)? {
            (p_cur, chi2_cur) = (p, x2);
        }
        timings.push((format!("step {}: re-read the data, refit", steps.len() + 1), t0.elapsed().as_secs_f64(), target.evaluations() - e0));
        let reason = match equal.len() {
            1 => format!("the best candidate, unique{skipped}"),
            k => format!("{k} candidates explain the residual equally well: not unique{skipped}"),
        };
        steps.push(Step {
            chi2_before: steps_last_chi2(&steps, chi2_before),
            bic_before: bic_cur,
            candidates: cands.into_iter().map(|c| c.0).collect(),
            added: Some(best.effect.clone()),
            equally_good: names,
            discriminating_measurement: disc,
            reason,
            correlation_time: score.tau,
            nu_effective: nu as f64 / score.tau,
        });
    }
    let fin = model_with(None, &chosen);
    // the loop ran out of effects to add, not of evidence for them
    if steps.last().is_some_and(|s: &Step| s.added.is_some()) && chosen.len() == opt.max_effects && chi2_cur > noise {
        steps.push(limit_step(&*target, &fin, &p_cur, chi2_cur, nu, opt.max_effects));
    }
    let (sigma, corr, adequacy) =
        timed(&mut timings, "uncertainties".into(), &*target, || uncertainty_and_adequacy(&fin, &p_cur, &*target, chi2_cur, nu));
    let mut questioned = questioned(&chosen, library, &p_cur);
    compensating(&chosen, library, &corr, &mut questioned);
    Ok(Selection { chi2_before, chi2_after: chi2_cur, chosen, params: p_cur, sigma, unique, steps, timings, adequacy, questioned })
}

/// A step's candidates, best first: screened (at the first step each alone, its gain recorded
/// in `alone`), then the best refitted jointly.
fn candidates(
    ctx: &StepContext,
    target: &dyn Target,
    opt: &Options,
    bic_cur: f64,
    alone: &mut [f64],
    timings: &mut Vec<Timing>,
) -> Result<Vec<(Candidate, usize)>> {
    let mut cands = screen(ctx, target, opt, timings)?;
    if ctx.chosen.is_empty() {
        for (c, ci) in &cands {
            alone[*ci] = bic_cur - c.bic;
        }
    } else {
        joint_refits(ctx, target, opt, bic_cur, &mut cands, timings)?;
    }
    cands.sort_by(|a, b| a.0.bic.total_cmp(&b.0.bic));
    Ok(cands)
}

/// Read the data again through the model found (passages: re-align) and, when that changed
/// anything, refit there: the refitted parameters and their χ² with the nuisances at them.
fn reread(target: &mut dyn Target, model: &BeamWithEffects, p: &[f64]) -> Result<Option<(Vec<f64>, f64)>> {
    if !target.refine(model, p)? {
        return Ok(None);
    }
    let (q, _) = refit(model, &*target, p)?;
    // the nuisances at the refitted model (passages: the arrivals), then its χ² with them
    target.refine(model, &q)?;
    let x2 = target.chi2(model, &q);
    Ok(Some((q, x2)))
}

/// The step that says the loop stopped at its limit of effects with the residual above the noise.
fn limit_step(target: &dyn Target, fin: &BeamWithEffects, p: &[f64], chi2: f64, nu: usize, max_effects: usize) -> Step {
    let score = Score::new(nu, target.correlation_time(fin, p));
    let reason = format!("stopped at the limit of {max_effects} effects (`max_effects`) with the residual above the noise");
    Step { correlation_time: score.tau, nu_effective: nu as f64 / score.tau, ..stop_step(chi2, score.bic(chi2, p.len()), &reason) }
}

/// The best admissible candidate of a step that passes (module docs: the gain, the rule against
/// compensation), with the equally good ones and a note on the candidates passed over; or why
/// the loop stops.
#[allow(clippy::type_complexity)]
fn decide(
    cands: &[(Candidate, usize)],
    bic_cur: f64,
    first: bool,
    alone: &[f64],
) -> std::result::Result<(Candidate, usize, Vec<(Candidate, usize)>, String), String> {
    // an effect added beside others must have been significant alone (module docs)
    let admissible = |ci: usize| first || alone[ci] > MIN_GAIN;
    let passes = |c: &Candidate| c.bic < bic_cur - MIN_GAIN;
    let Some((best, bi)) = cands.iter().find(|(c, ci)| admissible(*ci) && passes(c)).cloned() else {
        let compensating: Vec<&str> = cands.iter().filter(|(c, ci)| passes(c) && !admissible(*ci)).map(|c| c.0.effect.as_str()).collect();
        return Err(if compensating.is_empty() {
            "no candidate lowers the information criterion by more than its parameters cost".to_string()
        } else {
            format!(
                "only {} lower the criterion, and only together with the effects chosen (not significant alone): compensation, not an explanation",
                compensating.join(", ")
            )
        });
    };
    let skipped: Vec<&str> = cands
        .iter()
        .take_while(|(c, _)| c.bic < best.bic)
        .filter(|(c, ci)| passes(c) && !admissible(*ci))
        .map(|c| c.0.effect.as_str())
        .collect();
    let note = if skipped.is_empty() {
        String::new()
    } else {
        format!("; {} fit better only together with the effects chosen (not significant alone): not accepted", skipped.join(", "))
    };
    let equal = cands.iter().filter(|(c, ci)| admissible(*ci) && c.bic <= best.bic + AMBIGUITY).cloned().collect();
    Ok((best, bi, equal, note))
}

/// The uncertainties at the final model, scaled (the curvature counts every residual as
/// independent and the noise as stated: by the correlation time and, where the residual exceeds
/// the noise, by the Birge ratio), and the adequacy verdict.
fn uncertainty_and_adequacy(
    fin: &BeamWithEffects,
    p: &[f64],
    target: &dyn Target,
    chi2: f64,
    nu: usize,
) -> (Vec<f64>, Vec<Vec<f64>>, Adequacy) {
    let tau = target.correlation_time(fin, p);
    let inflation = (tau.max(1.0) * (chi2 / nu.max(1) as f64).max(1.0)).sqrt();
    let (sigma, corr) = uncertainty_and_correlation(fin, p, target);
    let sigma = sigma.into_iter().map(|s| s * inflation).collect();
    (sigma, corr, Adequacy::of(chi2, nu, tau, fin.effects.len(), target.noise_scale_uncertainty()))
}

/// Per pair of chosen effects whose parameters are correlated beyond
/// [`COMPENSATING_CORRELATION`], a note on each naming the other (appended to `questioned`).
fn compensating(chosen: &[usize], library: &[&dyn Effect], corr: &[Vec<f64>], questioned: &mut [Option<String>]) {
    let mut ranges = Vec::new();
    let mut k = 0;
    for &i in chosen {
        let n = library[i].parameters().len();
        ranges.push(k..k + n);
        k += n;
    }
    for a in 0..chosen.len() {
        for b in 0..chosen.len() {
            let rho = ranges[a]
                .clone()
                .flat_map(|x| ranges[b].clone().map(move |y| (x, y)))
                .filter_map(|(x, y)| corr.get(x).and_then(|r| r.get(y)).copied())
                .filter(|r| r.is_finite())
                .fold(0.0f64, |m, r| if r.abs() > m.abs() { r } else { m });
            if a == b || rho.abs() <= COMPENSATING_CORRELATION {
                continue;
            }
            // |ρ| a little above 1 is a curvature not quite positive there: a full degeneracy
            let note = format!(
                "it compensates {} (parameter correlation {:+.2}): the data fix their combination, not each of them",
                library[chosen[b]].name(),
                rho.clamp(-1.0, 1.0)
            );
            questioned[a] = Some(match questioned[a].take() {
                Some(q) => format!("{q}; {note}"),
                None => note,
            });
        }
    }
}

/// Per chosen effect, why its fitted values are implausible (or `None`).
fn questioned(chosen: &[usize], library: &[&dyn Effect], p: &[f64]) -> Vec<Option<String>> {
    let mut k = 0;
    chosen
        .iter()
        .map(|&i| {
            let n = library[i].parameters().len();
            let q = &p[k.min(p.len())..(k + n).min(p.len())];
            k += n;
            library[i].implausible(q)
        })
        .collect()
}

/// The residual after the effects found against the noise: whether the model reaches the data.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Adequacy {
    /// RMS residual in units of the noise, `√(χ²/ν)`: 1 at the noise.
    pub noise_ratio: f64,
    /// Samples per independent residual after the effects (1: white).
    pub correlation_time: f64,
    /// How far χ² lies above ν in standard deviations of a noise-only χ²
    /// (`(χ² − ν)/√(2ντ + (uν)²)`, u the noise scale's uncertainty).
    pub excess_sigmas: f64,
    /// Whether the residual is within [`ADEQUATE_RATIO`] of the noise.
    pub adequate: bool,
    /// The verdict in words.
    pub verdict: String,
}

/// A model whose RMS residual is within this multiple of the noise reaches the data (when its
/// excess is not significant either, [`ADEQUATE_EXCESS_SIGMAS`]).
pub const ADEQUATE_RATIO: f64 = 1.5;

/// A χ² more than this many standard deviations of a noise-only χ² above ν holds structure the
/// model does not reproduce, however small it is against the noise.
pub const ADEQUATE_EXCESS_SIGMAS: f64 = 3.0;

impl Adequacy {
    /// The verdict on χ² for ν residuals correlated over τ samples, after `n_effects` effects,
    /// the noise scale uncertain by the fraction u (module docs, *adequacy*).
    fn of(chi2: f64, nu: usize, tau: f64, n_effects: usize, u: f64) -> Self {
        let nuf = nu.max(1) as f64;
        let ratio = (chi2 / nuf).max(0.0).sqrt();
        let excess = (chi2 - nuf) / (2.0 * nuf * tau.max(1.0) + (u * nuf).powi(2)).sqrt();
        let adequate = ratio <= ADEQUATE_RATIO && excess <= ADEQUATE_EXCESS_SIGMAS;
        let verdict = if adequate {
            format!("the residual after these effects is {ratio:.2}× the noise: the model reaches the data")
        } else if ratio <= ADEQUATE_RATIO {
            let after = if n_effects == 0 { "of the declared model" } else { "after these effects" };
            let tail = if n_effects == 0 {
                "no effect of the library explains it: something the library lacks remains"
            } else {
                "something the library lacks remains, and the effects found are conditional on it, not a clean explanation"
            };
            format!(
                "the residual {after} is {ratio:.2}× the noise but {excess:.1} standard deviations above what noise alone leaves \
                 (χ² {chi2:.0} for ν = {nu}, correlated over {tau:.1} samples): the data hold a structure the model does not reproduce; {tail}"
            )
        } else if n_effects == 0 {
            format!("the residual of the declared model is {ratio:.1}× the noise and no effect of the library explains it: something the library lacks remains")
        } else {
            let corr = if tau > 1.05 { format!(" (correlated over {tau:.0} samples)") } else { String::new() };
            format!(
                "the residual after these effects is {ratio:.1}× the noise{corr}: something the library lacks remains, and the effects found are conditional on it, not a clean explanation"
            )
        };
        Self { noise_ratio: ratio, correlation_time: tau, excess_sigmas: excess, adequate, verdict }
    }
}

/// The effects of a selection with their fitted values, for a report.
pub fn fitted(sel: &Selection, library: &[&dyn Effect]) -> Vec<(String, String, Vec<FittedParam>)> {
    let mut out = Vec::new();
    let mut k = 0;
    for &i in &sel.chosen {
        let e = library[i];
        let ps = e.parameters();
        let n = ps.len();
        let f =
            ps.into_iter().enumerate().map(|(j, param)| FittedParam { param, value: sel.params[k + j], sigma: sel.sigma[k + j] }).collect();
        out.push((e.name(), e.describe(&sel.params[k..k + n]), f));
        k += n;
    }
    out
}

/// Run the loop on modal data with the effects of `library` (see module docs).
pub fn explain_modes(data: &ModalData, base: &BeamSpec, library: &[Box<dyn Effect>], opt: &Options) -> Result<Report> {
    check(data, base)?;
    let declared = BeamWithEffects::declared(base);
    let pred0 = declared.predict(&[], data)?;
    let (r0, pairs_before) = residuals(&pred0, data);
    let (meas, _) = crate::model::measured_shapes(data);
    let library: Vec<&dyn Effect> = library.iter().map(|e| e.as_ref()).collect();
    let sel = select(&mut ModalTarget(data), r0.len(), &declared, &library, opt)?;
    let fin = declared.with_effects(sel.chosen.iter().map(|&i| library[i]).collect());
    let pred1 = fin.predict(&sel.params, data)?;
    let (_, pairs_after) = residuals(&pred1, data);
    Ok(Report {
        n_residuals: r0.len(),
        chi2_before: sel.chi2_before,
        chi2_after: sel.chi2_after,
        pairs_before,
        pairs_after,
        mac_before: crate::compare::mac_matrix(&meas, &pred0.shapes),
        mac_after: crate::compare::mac_matrix(&meas, &pred1.shapes),
        effects: fitted(&sel, &library),
        unique: sel.unique,
        questioned: sel.questioned,
        adequacy: sel.adequacy,
        steps: sel.steps,
    })
}

fn steps_last_chi2(steps: &[Step], first: f64) -> f64 {
    steps.last().map(|s| s.candidates.first().map(|c| c.chi2).unwrap_or(s.chi2_before)).unwrap_or(first)
}

fn stop_step(chi2: f64, bic: f64, reason: &str) -> Step {
    Step {
        chi2_before: chi2,
        bic_before: bic,
        candidates: vec![],
        added: None,
        equally_good: vec![],
        discriminating_measurement: None,
        reason: reason.into(),
        correlation_time: 1.0,
        nu_effective: f64::NAN,
    }
}
