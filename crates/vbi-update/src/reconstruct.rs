//! Reconstructing a frame model from all the evidence: sections, masses and stiffness factors
//! fitted together against measured modes, static tests, the mass and the results of another
//! model of the bridge under that model's assumptions — and what the evidence does and does not
//! fix (identifiability).
//!
//! ## Parameters and priors
//! Each parameter is a property a bridge engineer would vary, with a prior: the value the model
//! file states (a plausible guess) and a standard deviation saying how far that guess may be off.
//! * `thickness(<section>)`, `width(<section>)`: ln of the factors of [`vbi_frame::model::Section::scaled`]
//!   — every plate of a member family thicker, or every plate wider (the section stays a
//!   plausible riveted section: area ∝ t·w, bending ∝ t·w³);
//! * `stiffness(<groups>)`: ln of a factor on E and G (connection slip of riveted angles);
//! * `added_mass(<groups>)`: non-structural mass per metre (kg/m) — track, sleepers, walkways;
//! * `density(<groups>)`: kg/m³ (the seed's update varied two densities).
//!
//! The fit works in the prior-whitened coordinates `z = (x − μ)/σ`, so every parameter's prior is
//! a unit residual.
//!
//! ## Evidence residuals
//! Every item of the [`Evidence`] is compared with our model **under the item's assumptions**
//! ([`variant`]): a frequency of another model "steel only, hinged at both ends" with our model
//! stripped of its non-structural mass and hinged; a static deflection read where the item says;
//! the mass; the measured modes, paired by MAC (the residuals of [`crate::frame::residuals`]). A
//! frequency item names the n-th mode of a kind: the model's modes are classified
//! ([`vbi_frame::Frame::classify`]) and only global modes (more than [`GLOBAL_MIN`] of the motion
//! in the cross-sections' rigid motion) are counted, so a local mode of a bar is never taken for a
//! mode of the bridge. Each residual is `(model − item)/σ`.
//!
//! ## Fit
//! Levenberg–Marquardt on the stacked residuals `[evidence; z]` (a maximum a posteriori estimate
//! under Gaussian errors and priors), the Jacobian by forward differences (columns in parallel),
//! steps clipped to the bounds. It stops when a step lowers the cost by less than 1e-6 of itself
//! (converged), or reports where and why it stopped otherwise ([`Convergence`]).
//!
//! ## Identifiability
//! With `J` the evidence residuals' Jacobian in z, `F = JᵀJ` is the Fisher information relative
//! to the prior, and the Laplace approximation of the posterior in z has covariance
//! `C = (F + I)⁻¹`. Per parameter, `√C_jj` is its posterior standard deviation over its prior one:
//! near 0 the evidence fixes it, near 1 the answer is still the prior's. The eigenvectors of `F`
//! with eigenvalue above 1 are the combinations the evidence determines better than the prior
//! ([`identifiability`]); the others are what the evidence leaves open, and what a fatigue answer
//! built on the model must carry as uncertainty.
use crate::error::{Result, UpdateError};
use crate::evidence::{Assumptions, At, Evidence, Item, ModeKind, Quantity};
use faer::Mat;
use rayon::prelude::*;
use vbi_frame::modes::ModeKind as FrameKind;
use vbi_frame::{Frame, FrameSpec};

/// The share of a mode's motion in the cross-sections' rigid motion above which it counts as a
/// global mode of the bridge.
pub const GLOBAL_MIN: f64 = 0.8;

/// What a parameter changes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Target {
    /// ln of the plate-thickness factor of a section.
    Thickness(String),
    /// ln of the plate-width factor of a section.
    Width(String),
    /// ln of the factor on E and G of groups.
    Stiffness(Vec<String>),
    /// Non-structural mass per metre on groups (kg/m).
    AddedMass(Vec<String>),
    /// Density of groups (kg/m³).
    Density(Vec<String>),
}

/// A parameter with its prior and bounds (in the parameter's own scale).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Param {
    /// What it changes.
    pub target: Target,
    /// Prior mean.
    pub mean: f64,
    /// Prior standard deviation (> 0).
    pub sigma: f64,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Param {
    /// A label like `thickness(chord)`.
    pub fn label(&self) -> String {
        match &self.target {
            Target::Thickness(s) => format!("thickness({s})"),
            Target::Width(s) => format!("width({s})"),
            Target::Stiffness(g) => format!("stiffness({})", g.join("+")),
            Target::AddedMass(g) => format!("added_mass({}) kg/m", g.join("+")),
            Target::Density(g) => format!("density({}) kg/m3", g.join("+")),
        }
    }

    /// The value as an engineer reads it: factors for the log parameters, else the value.
    pub fn display(&self, x: f64) -> f64 {
        match self.target {
            Target::Thickness(_) | Target::Width(_) | Target::Stiffness(_) => x.exp(),
            _ => x,
        }
    }

    /// A log-factor parameter centred on 1 with a prior factor spread `e^σ` and bounds `[1/r, r]`.
    pub fn factor(target: Target, sigma: f64, range: f64) -> Self {
        Param { target, mean: 0.0, sigma, lo: -range.ln(), hi: range.ln() }
    }
}

/// The parameters a frame file declares (its `vary` lines), with their priors.
pub fn params_of(spec: &FrameSpec) -> Result<Vec<Param>> {
    use vbi_frame::model::VaryWhat;
    if spec.vary.is_empty() {
        return Err(invalid("vary", &spec.file, "the model declares nothing a reconstruction may vary (no `vary` lines)".into()));
    }
    let names = |g: &[usize]| g.iter().map(|&k| spec.groups[k].name.clone()).collect::<Vec<_>>();
    Ok(spec
        .vary
        .iter()
        .map(|v| {
            let target = match &v.what {
                VaryWhat::Thickness(k) => Target::Thickness(spec.sections[*k].name.clone()),
                VaryWhat::Width(k) => Target::Width(spec.sections[*k].name.clone()),
                VaryWhat::Stiffness(g) => Target::Stiffness(names(g)),
                VaryWhat::AddedMass(g) => Target::AddedMass(names(g)),
                VaryWhat::Density(g) => Target::Density(names(g)),
            };
            Param { target, mean: v.mean, sigma: v.sigma, lo: v.lo, hi: v.hi }
        })
        .collect())
}

fn invalid(field: &str, value: &str, reason: String) -> UpdateError {
    UpdateError::Invalid(vbi_fe::InvalidValue { field: field.into(), value: value.into(), reason })
}

/// Check that every parameter names something of the model and has a usable prior.
pub fn check(base: &FrameSpec, params: &[Param]) -> Result<()> {
    for p in params {
        if !(p.sigma.is_finite() && p.sigma > 0.0 && p.lo < p.hi && (p.lo..=p.hi).contains(&p.mean)) {
            return Err(invalid(
                "prior",
                &p.label(),
                format!("needs σ > 0 and lo ≤ mean ≤ hi (σ {}, [{}, {}], mean {})", p.sigma, p.lo, p.hi, p.mean),
            ));
        }
        match &p.target {
            Target::Thickness(s) | Target::Width(s) => {
                if !base.sections.iter().any(|x| &x.name == s) {
                    return Err(invalid("section", s, format!("no section '{s}' in {}", base.file)));
                }
            }
            Target::Stiffness(g) | Target::AddedMass(g) | Target::Density(g) => {
                for name in g {
                    if base.group(name).is_none() {
                        return Err(invalid("group", name, format!("no group '{name}' in {}", base.file)));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The base model with the parameters at `x` (their own scale; [`check`]ed beforehand).
pub fn apply(base: &FrameSpec, params: &[Param], x: &[f64]) -> FrameSpec {
    let mut m = base.clone();
    let (mut thick, mut width) = (vec![1.0; m.sections.len()], vec![1.0; m.sections.len()]);
    for (p, &v) in params.iter().zip(x) {
        let groups = |g: &Vec<String>| g.iter().filter_map(|n| base.group(n)).collect::<Vec<_>>();
        match &p.target {
            Target::Thickness(s) | Target::Width(s) => {
                if let Some(k) = m.sections.iter().position(|x| &x.name == s) {
                    let f = if matches!(p.target, Target::Thickness(_)) { &mut thick } else { &mut width };
                    f[k] *= v.exp();
                }
            }
            Target::Stiffness(g) => groups(g).into_iter().for_each(|k| m.groups[k].stiffness *= v.exp()),
            Target::AddedMass(g) => groups(g).into_iter().for_each(|k| m.groups[k].added_mass = v),
            Target::Density(g) => groups(g).into_iter().for_each(|k| m.groups[k].density = v),
        }
    }
    for (k, s) in m.sections.iter_mut().enumerate() {
        if thick[k] != 1.0 || width[k] != 1.0 {
            *s = s.scaled(thick[k], width[k]);
        }
    }
    m
}

/// The model under an item's assumptions: `steel_only` removes non-structural and point masses and
/// puts every group at its material's density; `hinged` fixes the translations at every support.
pub fn variant(spec: &FrameSpec, a: Assumptions) -> FrameSpec {
    let mut m = spec.clone();
    if a.steel_only {
        for g in &mut m.groups {
            g.added_mass = 0.0;
            g.density = spec.materials[g.material].rho;
        }
        m.masses.clear();
    }
    if a.hinged {
        for s in &mut m.supports {
            for d in 0..3 {
                s.fixed[d] = true;
            }
        }
    }
    m
}

/// Settings of a reconstruction.
#[derive(Debug, Clone)]
pub struct Options {
    /// Modes computed per model.
    pub n_modes: usize,
    /// Most Levenberg–Marquardt iterations.
    pub max_iterations: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options { n_modes: 12, max_iterations: 30 }
    }
}

/// What a model predicts for the evidence.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Prediction {
    /// Per scalar item, the model's value (SI).
    pub items: Vec<f64>,
    /// Measured modes: (measured mode, model mode, model f Hz, measured f Hz, MAC).
    pub pairs: Vec<(usize, usize, f64, f64, f64)>,
    /// Whitened residuals of the measured modes.
    pub modes_residuals: Vec<f64>,
    /// Total mass in service (kg) and steel mass (kg).
    pub mass_kg: (f64, f64),
}

fn kind_of(k: ModeKind) -> FrameKind {
    match k {
        ModeKind::Lateral => FrameKind::Lateral,
        ModeKind::Vertical => FrameKind::Vertical,
        ModeKind::Torsional => FrameKind::Torsional,
    }
}

/// The n-th global mode of a kind: its frequency (Hz).
fn nth_mode(fr: &Frame, md: &vbi_frame::Modes, kind: ModeKind, n: usize) -> Option<f64> {
    let f = md.frequencies_hz();
    fr.classify(md).iter().enumerate().filter(|(_, c)| c.global > GLOBAL_MIN && c.kind == kind_of(kind)).nth(n - 1).map(|(j, _)| f[j])
}

/// Rail nodes and the load/deflection weights of a point at x on the track (linear between the
/// rail nodes either side), both rails: (mesh node, weight), weights summing to 1.
fn track_weights(fr: &Frame, x: f64) -> Result<Vec<(usize, f64)>> {
    let rails = fr.checked_rails()?;
    let mut w = Vec::new();
    for r in &rails {
        let k = r.iter().position(|(xr, _)| *xr >= x - 1e-9).ok_or_else(|| invalid("x", &x.to_string(), "beyond the rails".into()))?;
        if (r[k].0 - x).abs() < 1e-9 || k == 0 {
            w.push((r[k].1, 0.5));
        } else {
            let (a, b) = (r[k - 1], r[k]);
            let t = (x - a.0) / (b.0 - a.0);
            w.push((a.1, 0.5 * (1.0 - t)));
            w.push((b.1, 0.5 * t));
        }
    }
    Ok(w)
}

/// The lower chords' nodes at x: the model nodes there with the lowest z, on the outermost lines.
fn chord_nodes(spec: &FrameSpec, x: f64) -> Result<Vec<(usize, f64)>> {
    let at: Vec<usize> = (0..spec.nodes.len()).filter(|&i| (spec.nodes[i].x[0] - x).abs() < 1e-6).collect();
    let zmin = at.iter().map(|&i| spec.nodes[i].x[2]).fold(f64::INFINITY, f64::min);
    let low: Vec<usize> = at.into_iter().filter(|&i| (spec.nodes[i].x[2] - zmin).abs() < 1e-6).collect();
    let ymax = low.iter().map(|&i| spec.nodes[i].x[1].abs()).fold(0.0, f64::max);
    let chords: Vec<usize> = low.into_iter().filter(|&i| spec.nodes[i].x[1].abs() > 0.99 * ymax && ymax > 0.0).collect();
    if chords.is_empty() {
        return Err(invalid("x", &x.to_string(), format!("no chord nodes at x = {x} m in {}", spec.file)));
    }
    let w = 1.0 / chords.len() as f64;
    Ok(chords.into_iter().map(|i| (i, w)).collect())
}

/// The static deflection (m, downward) of a static item's load case.
pub fn static_deflection(fr: &Frame, x_load: f64, load: f64, x: f64, at: At) -> Result<f64> {
    let loads: Vec<(usize, usize, f64)> = track_weights(fr, x_load)?.into_iter().map(|(n, w)| (n, 2, -w * load)).collect();
    let u = fr.static_displacements(&loads)?;
    let read = match at {
        At::Track => track_weights(fr, x)?,
        At::Chords => chord_nodes(&fr.model, x)?,
    };
    Ok(-read.iter().map(|&(n, w)| w * u[6 * n + 2]).sum::<f64>())
}

/// The model's variants under the assumptions the evidence asks for, built once each.
struct Variants<'a> {
    spec: &'a FrameSpec,
    n_modes: usize,
    frames: Vec<(Assumptions, Frame, Option<vbi_frame::Modes>)>,
}

impl Variants<'_> {
    /// The frame under `a`, with its modes when `modes` is set.
    fn get(&mut self, a: Assumptions, modes: bool) -> Result<(&Frame, Option<&vbi_frame::Modes>)> {
        let k = match self.frames.iter().position(|(b, _, _)| *b == a) {
            Some(k) => k,
            None => {
                self.frames.push((a, Frame::new(variant(self.spec, a))?, None));
                self.frames.len() - 1
            }
        };
        if modes && self.frames[k].2.is_none() {
            let o = vbi_frame::lanczos::Options { max_runs: 1, ..vbi_frame::lanczos::Options::new(self.n_modes) };
            let md = self.frames[k].1.modes_with(&o)?;
            self.frames[k].2 = Some(md);
        }
        let (_, fr, md) = &self.frames[k];
        Ok((fr, md.as_ref()))
    }
}

fn no_modes() -> UpdateError {
    UpdateError::Mode { mode: 0, reason: "modes were not computed".into() }
}

/// Everything the model at `x` predicts for the evidence.
pub fn predict(base: &FrameSpec, params: &[Param], x: &[f64], ev: &Evidence, opt: &Options) -> Result<Prediction> {
    let spec = apply(base, params, x);
    let mut vs = Variants { spec: &spec, n_modes: opt.n_modes, frames: vec![] };
    let mut items = Vec::with_capacity(ev.items.len());
    for it in &ev.items {
        let v = match it.quantity {
            Quantity::Frequency { mode, n, .. } => {
                let (fr, md) = vs.get(it.assumptions, true)?;
                nth_mode(fr, md.ok_or_else(no_modes)?, mode, n).ok_or_else(|| UpdateError::Mode {
                    mode: n,
                    reason: format!(
                        "no {n} global {mode:?} modes among the model's first {} (line {} of {})",
                        opt.n_modes, it.line, ev.file
                    ),
                })?
            }
            Quantity::Static { x_load, load, x, at, .. } => static_deflection(vs.get(it.assumptions, false)?.0, x_load, load, x, at)?,
            Quantity::Mass { .. } => variant(&spec, it.assumptions).total_mass(),
        };
        items.push(v);
    }
    let (mut pairs, mut modes_residuals) = (vec![], vec![]);
    if let Some(m) = &ev.modes {
        let (fr, md) = vs.get(Assumptions::default(), true)?;
        let md = md.ok_or_else(no_modes)?;
        let shapes = crate::frame::shapes_at_data(fr, md, &m.data)?;
        let (r, p) = crate::frame::residuals(&md.frequencies_hz(), &shapes, &m.data);
        modes_residuals = r;
        pairs = p.iter().map(|q| (q.measured, q.model, q.f_model, q.f_measured, q.mac)).collect();
    }
    let steel = variant(&spec, Assumptions { steel_only: true, hinged: false }).total_mass();
    Ok(Prediction { items, pairs, modes_residuals, mass_kg: (spec.total_mass(), steel) })
}

/// Whitened evidence residuals of a prediction: scalar items, then the measured modes.
pub fn evidence_residuals(p: &Prediction, ev: &Evidence) -> Vec<f64> {
    let mut r: Vec<f64> = p.items.iter().zip(&ev.items).map(|(m, it): (&f64, &Item)| (m - it.value()) / it.sigma).collect();
    r.extend_from_slice(&p.modes_residuals);
    r
}

/// Why a fit stopped.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Convergence {
    /// A step lowered the cost by less than 1e-6 of itself, or none could lower it.
    Converged {
        /// Iterations.
        iterations: usize,
    },
    /// The iteration budget ran out while the cost still fell.
    MaxIterations {
        /// The last relative decrease of the cost.
        last_decrease: f64,
    },
}

/// A parameter's identifiability.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ParamIdentifiability {
    /// Label.
    pub label: String,
    /// Posterior standard deviation over the prior's (0: fixed by the evidence, 1: the prior's).
    pub ratio: f64,
    /// In words.
    pub verdict: &'static str,
}

/// What the evidence fixes (module docs).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Identifiability {
    /// Per parameter.
    pub params: Vec<ParamIdentifiability>,
    /// Posterior correlations (Laplace), `[i][j]`.
    pub correlation: Vec<Vec<f64>>,
    /// Eigenvalues of the prior-whitened Fisher information, largest first.
    pub eigenvalues: Vec<f64>,
    /// The combinations the evidence determines (eigenvalue > 1): (eigenvalue, [(label, weight)]
    /// with |weight| ≥ 0.25), largest first.
    pub determined: Vec<(f64, Vec<(String, f64)>)>,
}

/// The verdict for a posterior-over-prior ratio.
pub fn verdict(ratio: f64) -> &'static str {
    if ratio < 0.5 {
        "fixed by the evidence"
    } else if ratio < 0.9 {
        "partly fixed"
    } else {
        "not fixed (the prior's)"
    }
}

/// Identifiability from the evidence Jacobian in prior-whitened coordinates (rows residuals,
/// columns parameters), see module docs.
pub fn identifiability(j: &Mat<f64>, labels: &[String]) -> Result<Identifiability> {
    let n = j.ncols();
    let f = j.transpose() * j;
    let mut a = Mat::<f64>::from_fn(n, n, |r, c| 0.5 * (f[(r, c)] + f[(c, r)]) + if r == c { 1.0 } else { 0.0 });
    let llt = a.llt(faer::Side::Lower).map_err(|e| invalid("fisher", "F + I", format!("not positive definite ({e:?})")))?;
    let mut cov = Mat::<f64>::identity(n, n);
    faer::linalg::solvers::Solve::solve_in_place(&llt, cov.as_mut());
    a = Mat::from_fn(n, n, |r, c| 0.5 * (f[(r, c)] + f[(c, r)]));
    let evd = a.self_adjoint_eigen(faer::Side::Lower).map_err(|e| invalid("fisher", "F", format!("eigensolver failed ({e:?})")))?;
    let (s, u) = (evd.S(), evd.U());
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| s[y].total_cmp(&s[x]));
    let params = (0..n)
        .map(|k| {
            let ratio = cov[(k, k)].max(0.0).sqrt();
            ParamIdentifiability { label: labels[k].clone(), ratio, verdict: verdict(ratio) }
        })
        .collect();
    let correlation = (0..n).map(|r| (0..n).map(|c| cov[(r, c)] / (cov[(r, r)] * cov[(c, c)]).sqrt()).collect()).collect();
    let determined = order
        .iter()
        .filter(|&&k| s[k] > 1.0)
        .map(|&k| {
            let w: Vec<(String, f64)> = (0..n).filter(|&r| u[(r, k)].abs() >= 0.25).map(|r| (labels[r].clone(), u[(r, k)])).collect();
            (s[k], w)
        })
        .collect();
    Ok(Identifiability { params, correlation, eigenvalues: order.iter().map(|&k| s[k].max(0.0)).collect(), determined })
}

/// The outcome of [`reconstruct`].
#[derive(Debug, Clone, serde::Serialize)]
pub struct Reconstruction {
    /// The parameters.
    pub params: Vec<Param>,
    /// Their values (own scale).
    pub x: Vec<f64>,
    /// Prediction at the prior means (the file as given).
    pub before: Prediction,
    /// Prediction at the optimum.
    pub after: Prediction,
    /// Evidence χ² before and after; prior penalty after (Σ z²).
    pub chi2: (f64, f64, f64),
    /// Number of evidence residuals.
    pub nu: usize,
    /// Why it stopped.
    pub convergence: Convergence,
    /// Identifiability at the optimum.
    pub identifiability: Identifiability,
    /// Model evaluations.
    pub evaluations: usize,
}

/// The whitened residual vector `[evidence; z]` at z, or None where the model fails.
fn stacked(base: &FrameSpec, params: &[Param], z: &[f64], ev: &Evidence, opt: &Options) -> Option<Vec<f64>> {
    let x = to_x(params, z);
    let p = predict(base, params, &x, ev, opt).ok()?;
    let mut r = evidence_residuals(&p, ev);
    r.extend_from_slice(z);
    r.iter().all(|v| v.is_finite()).then_some(r)
}

fn to_x(params: &[Param], z: &[f64]) -> Vec<f64> {
    params.iter().zip(z).map(|(p, z)| (p.mean + p.sigma * z).clamp(p.lo, p.hi)).collect()
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Forward-difference Jacobian of the stacked residuals at z (columns in parallel).
fn jacobian(base: &FrameSpec, params: &[Param], z: &[f64], r0: &[f64], ev: &Evidence, opt: &Options) -> Result<Mat<f64>> {
    const H: f64 = 1e-3;
    let cols: Vec<Option<Vec<f64>>> = (0..z.len())
        .into_par_iter()
        .map(|k| {
            let mut zk = z.to_vec();
            // step inwards at an upper bound
            let hk = if params[k].mean + params[k].sigma * (z[k] + H) > params[k].hi { -H } else { H };
            zk[k] += hk;
            stacked(base, params, &zk, ev, opt).map(|r| r.iter().zip(r0).map(|(a, b)| (a - b) / hk).collect())
        })
        .collect();
    let mut j = Mat::<f64>::zeros(r0.len(), z.len());
    for (k, c) in cols.into_iter().enumerate() {
        let c = c.ok_or_else(|| invalid("parameter", &params[k].label(), "the model fails next to the current point".into()))?;
        if c.len() != r0.len() {
            return Err(invalid(
                "parameter",
                &params[k].label(),
                "the residual count changes next to the current point (a mode lost)".into(),
            ));
        }
        for (i, v) in c.into_iter().enumerate() {
            j[(i, k)] = v;
        }
    }
    Ok(j)
}

/// One damped Gauss–Newton step: solve `(JᵀJ + λ·diag(JᵀJ) + λI·1e-9) δ = −Jᵀr`.
fn lm_step(j: &Mat<f64>, r: &[f64], lambda: f64) -> Option<Vec<f64>> {
    let n = j.ncols();
    let jtj = j.transpose() * j;
    let mut g = faer::Col::<f64>::zeros(n);
    for k in 0..n {
        g[k] = -(0..r.len()).map(|i| j[(i, k)] * r[i]).sum::<f64>();
    }
    let a = Mat::<f64>::from_fn(n, n, |p, q| jtj[(p, q)] + if p == q { lambda * jtj[(p, p)].max(1e-9) } else { 0.0 });
    let llt = a.llt(faer::Side::Lower).ok()?;
    faer::linalg::solvers::Solve::solve_in_place(&llt, g.as_mut());
    Some((0..n).map(|k| g[k]).collect())
}

/// Fit the parameters to the evidence (module docs).
pub fn reconstruct(base: &FrameSpec, params: &[Param], ev: &Evidence, opt: &Options) -> Result<Reconstruction> {
    check(base, params)?;
    let span = base.nodes.iter().map(|n| n.x[0]).fold(f64::NEG_INFINITY, f64::max);
    let start = base.nodes.iter().map(|n| n.x[0]).fold(f64::INFINITY, f64::min);
    ev.check_span(start, span)?;
    let n = params.len();
    let mut z = vec![0.0; n];
    let before = predict(base, params, &to_x(params, &z), ev, opt)?;
    let mut r = stacked(base, params, &z, ev, opt).ok_or_else(|| invalid("model", &base.file, "fails at the prior means".into()))?;
    let mut evaluations = 1;
    let (mut lambda, mut it, mut last_decrease) = (1e-2, 0, f64::INFINITY);
    let convergence = loop {
        if it == opt.max_iterations {
            break Convergence::MaxIterations { last_decrease };
        }
        it += 1;
        let j = jacobian(base, params, &z, &r, ev, opt)?;
        evaluations += n;
        let c0 = cost(&r);
        let mut improved = false;
        for _ in 0..8 {
            let Some(d) = lm_step(&j, &r, lambda) else {
                lambda *= 4.0;
                continue;
            };
            let zt: Vec<f64> = z
                .iter()
                .zip(&d)
                .zip(params)
                .map(|((z, d), p)| (z + d).clamp((p.lo - p.mean) / p.sigma, (p.hi - p.mean) / p.sigma))
                .collect();
            evaluations += 1;
            match stacked(base, params, &zt, ev, opt) {
                Some(rt) if cost(&rt) < c0 => {
                    last_decrease = (c0 - cost(&rt)) / c0.max(1e-300);
                    (z, r) = (zt, rt);
                    lambda = (lambda / 3.0).max(1e-7);
                    improved = true;
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !improved || last_decrease < 1e-6 {
            break Convergence::Converged { iterations: it };
        }
    };
    let x = to_x(params, &z);
    let after = predict(base, params, &x, ev, opt)?;
    let j = jacobian(base, params, &z, &r, ev, opt)?;
    evaluations += n;
    let ne = r.len() - n;
    let je = Mat::<f64>::from_fn(ne, n, |i, k| j[(i, k)]);
    let labels: Vec<String> = params.iter().map(Param::label).collect();
    let identifiability = identifiability(&je, &labels)?;
    let chi2_before = cost(&evidence_residuals(&before, ev));
    let chi2 = (chi2_before, cost(&r[..ne]), cost(&z));
    Ok(Reconstruction { params: params.to_vec(), x, before, after, chi2, nu: ne, convergence, identifiability, evaluations })
}

/// The reconstruction as Markdown: the evidence (measurements and another model's results kept
/// apart), the parameters with their identifiability, the combinations the evidence determines.
pub fn markdown(rec: &Reconstruction, ev: &Evidence, title: &str, seconds: f64) -> String {
    use std::fmt::Write;
    let mut md = String::new();
    let _ = writeln!(md, "# Reconstruction of {title} from {}\n", ev.name);
    let stop = match &rec.convergence {
        Convergence::Converged { iterations } => format!("converged in {iterations} Levenberg–Marquardt iterations"),
        Convergence::MaxIterations { last_decrease } => {
            format!("**not converged**: stopped at the iteration budget with the cost still falling by {last_decrease:.1e} per step — the values below are where it stopped, not a calibration")
        }
    };
    let _ = writeln!(
        md,
        "{stop}; {} model evaluations, {seconds:.1} s. Evidence χ² {:.1} → {:.1} for ν = {} residuals; prior penalty Σz² = {:.1} over {} parameters.\n",
        rec.evaluations, rec.chi2.0, rec.chi2.1, rec.nu, rec.chi2.2, rec.params.len()
    );
    let _ = writeln!(
        md,
        "Mass: {:.1} t in service, of which steel {:.1} t (before: {:.1} t, steel {:.1} t).\n",
        rec.after.mass_kg.0 / 1e3,
        rec.after.mass_kg.1 / 1e3,
        rec.before.mass_kg.0 / 1e3,
        rec.before.mass_kg.1 / 1e3
    );
    let _ = writeln!(md, "## The evidence\n\n| item | what it is | assumptions | value ± σ | before | after | after − value (σ) | source (line) |\n|---|---|---|---|---|---|---|---|");
    for (k, it) in ev.items.iter().enumerate() {
        let (v, f) = it.value_and_unit_factor();
        let (b, a) = (rec.before.items[k] * f, rec.after.items[k] * f);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.4} ± {:.4} | {:.4} | {:.4} | {:+.2} | {} ({}) |",
            it.label(),
            it.kind.label(),
            it.assumptions.label(),
            v,
            it.sigma * f,
            b,
            a,
            (a - v) / (it.sigma * f),
            it.source,
            it.line
        );
    }
    if let Some(m) = &ev.modes {
        let _ = writeln!(md, "\nMeasured modes ({}; {}), paired by MAC, in service:\n", m.kind.label(), m.source);
        let _ =
            writeln!(md, "| measured mode | f measured (Hz) | before: f (Hz), error, MAC | after: f (Hz), error, MAC |\n|---|---|---|---|");
        for (b, a) in rec.before.pairs.iter().zip(&rec.after.pairs) {
            let _ = writeln!(
                md,
                "| {} | {:.3} | {:.3}, {:+.2} %, {:.3} | {:.3}, {:+.2} %, {:.3} |",
                a.0 + 1,
                a.3,
                b.2,
                100.0 * (b.2 / b.3 - 1.0),
                b.4,
                a.2,
                100.0 * (a.2 / a.3 - 1.0),
                a.4
            );
        }
    }
    let _ = writeln!(md, "\n## Parameters and identifiability\n\nσ_post/σ_prior from the Laplace approximation at the optimum: below 0.5 the evidence fixes the parameter, above 0.9 the value is still the prior's.\n");
    let _ = writeln!(md, "| parameter | prior | fitted | σ_post/σ_prior | verdict |\n|---|---|---|---|---|");
    for ((p, x), id) in rec.params.iter().zip(&rec.x).zip(&rec.identifiability.params) {
        let prior = match p.target {
            Target::Thickness(_) | Target::Width(_) | Target::Stiffness(_) => format!("× 1, ln σ {:.3}", p.sigma),
            _ => format!("{:.0} ± {:.0}", p.mean, p.sigma),
        };
        let fitted = match p.target {
            Target::Thickness(_) | Target::Width(_) | Target::Stiffness(_) => format!("× {:.3}", p.display(*x)),
            _ => format!("{:.1}", x),
        };
        let _ = writeln!(md, "| {} | {prior} | {fitted} | {:.2} | {} |", p.label(), id.ratio, id.verdict);
    }
    let _ = writeln!(md, "\nCombinations the evidence determines better than the prior (eigenvalue of the prior-whitened Fisher information > 1; the weights of a unit vector in the parameters' prior-whitened coordinates, |w| ≥ 0.25):\n");
    if rec.identifiability.determined.is_empty() {
        let _ = writeln!(md, "* none");
    }
    for (lam, w) in &rec.identifiability.determined {
        let terms: Vec<String> = w.iter().map(|(l, x)| format!("{x:+.2}·{l}")).collect();
        let _ = writeln!(md, "* λ = {lam:.1}: {}", terms.join(" "));
    }
    let open = rec.params.len() - rec.identifiability.determined.len();
    let _ = writeln!(md, "\n{open} of {} directions in parameter space are left to the priors: they are what an answer built on this model must carry as uncertainty.", rec.params.len());
    md
}
