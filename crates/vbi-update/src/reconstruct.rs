//! Reconstructing a frame model from all the evidence: sections, masses and stiffness factors
//! fitted together against measured modes, static tests, the mass and the results of another
//! model of the bridge under that model's assumptions — and what the evidence does and does not
//! fix (identifiability).
//!
//! ## Parameters and priors
//! Each parameter is a property a bridge engineer would vary, with a prior: the value the model
//! file states (a plausible guess) and a standard deviation saying how far that guess may be off.
//! * `bending(<section>)`: ln of a factor on the second moments alone (gussets, knee braces: the
//!   racking stiffness of cross-frames);
//! * `thickness(<section>)`, `width(<section>)`: ln of the factors of [`vbi_frame::model::Section::scaled`]
//!   — every plate of a member family thicker, or every plate wider (the section stays a
//!   plausible riveted section: area ∝ t·w, bending ∝ t·w³);
//! * `stiffness(<groups>)`: ln of a factor on E and G (connection slip of riveted angles);
//! * `added_mass(<groups>)`: non-structural mass per metre (kg/m) — track, sleepers, walkways;
//! * `density(<groups>)`: kg/m³ (the seed's update varied two densities);
//! * `log10 k(<nodes> <dof>)`: a bearing's stiffness, a spring in place of the support's fixity
//!   (the "hinged" assumption of another model fixes it again).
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
//! mode of the bridge; where a candidate's named mode lies above its first [`Options::n_modes`],
//! twice as many are computed, up to [`MODES_GROWTH`] times as many. Each residual is
//! `(model − item)/σ`.
//!
//! ## Design sanity
//! With [`Options::service`], every candidate is checked member by member under dead load plus a
//! train ([`vbi_frame::design::service_check`]: yield, flexural buckling); a member above
//! utilisation `1 − tolerance` adds a penalty residual `(u − 1 + tol)/tol`, so a candidate that
//! fails its service check is pushed back and the check of the result is reported. The penalty
//! is not evidence: it is reported apart from χ².
//!
//! ## Fit
//! Levenberg–Marquardt on the stacked residuals `[evidence; z]` (a maximum a posteriori estimate
//! under Gaussian errors and priors), the Jacobian by forward differences (columns in parallel),
//! steps clipped to the bounds; where a column's model fails on the forward side (a mode lost next
//! to the point) the column is taken on the backward side. Where no damped step lowers the cost,
//! or one lowers it by less than [`MIN_DECREASE`] (or 1e-6 of itself), the Gauss–Newton step
//! shortened by halving is tried (the service penalty of a member that the Jacobian sees below its
//! onset can start within the full step and stop every damped one); only when that gains nothing
//! either has the fit stopped. It has then **converged** if the Gauss–Newton step of the linear
//! model predicts a decrease of at most [`STALL_DECREASE`], and has **stalled** (not converged: the
//! cost is not smooth there) if it predicts more; a fit that runs out of iterations says so too
//! ([`Convergence`]). A fit started elsewhere than at the priors' means: [`reconstruct_from`].
//! One evaluation solves its independent problems in parallel (the in-service modes, the modes
//! under another model's assumptions, the service check).
//!
//! The cost is not smooth everywhere — the service penalty has a kink at its onset, the pairing
//! of measured modes by MAC and the classification of modes as global switch — so it has several
//! local optima, and which one a run reaches depends on its path. The staged loop's misfit floor
//! (a fit of every parameter of which only the misfit is used) takes Broyden's secant updates
//! between Jacobians ([`Options::floor_by_secant`]); the stages' fits take differences every
//! iteration, because with secant updates their path ends in a worse optimum (docs/bridge-3d.md).
//!
//! ## Identifiability
//! With `J` the evidence residuals' Jacobian in z, `F = JᵀJ` is the Fisher information relative
//! to the prior, and the Laplace approximation of the posterior in z has covariance
//! `C = (F + I)⁻¹`. When the evidence does not fit within its stated uncertainties (χ² ≫ ν: the
//! model's own error, not noise), F is first divided by the Birge ratio `χ²/ν` — the standard
//! inflation of the uncertainties to what the residual shows — so that a misfit is not counted as
//! information. Per parameter, `√C_jj` is its posterior standard deviation over its prior one:
//! near 0 the evidence fixes it, near 1 the answer is still the prior's. The eigenvectors of `F`
//! with eigenvalue above 1 are the combinations the evidence determines better than the prior
//! ([`identifiability`]); the others are what the evidence leaves open, and what a fatigue answer
//! built on the model must carry as uncertainty.
use crate::error::{Result, UpdateError};
use crate::evidence::{Assumptions, At, Evidence, Item, ModeKind, Quantity};
use faer::Mat;
use rayon::prelude::*;
use vbi_frame::model::VaryWhat;
use vbi_frame::modes::ModeKind as FrameKind;
use vbi_frame::{Frame, FrameSpec};

/// The share of a mode's motion in the cross-sections' rigid motion above which it counts as a
/// global mode of the bridge.
pub const GLOBAL_MIN: f64 = 0.8;

/// A step that lowers the cost (χ² with the priors) by less than this has converged: a change of
/// χ² far below 1 moves no parameter by a noticeable part of its uncertainty.
pub const MIN_DECREASE: f64 = 0.02;

/// A parameter with its prior and bounds (in the parameter's own scale).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Param {
    /// What it changes: the `vary` line's property, by index into the model it was read from.
    #[serde(skip)]
    pub what: VaryWhat,
    /// A label like `thickness(chord)`, with the model's names.
    pub label: String,
    /// Prior mean.
    pub mean: f64,
    /// Prior standard deviation (> 0).
    pub sigma: f64,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// The effect it belongs to (none: a base parameter).
    pub effect: Option<String>,
}

impl Param {
    /// A label like `thickness(chord)`.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// Whether the parameter is the logarithm of a factor (thickness, width, bending, stiffness).
    pub fn is_factor(&self) -> bool {
        matches!(self.what, VaryWhat::Thickness(_) | VaryWhat::Width(_) | VaryWhat::Bending(_) | VaryWhat::Stiffness(_))
    }

    /// The bounds in the prior-whitened coordinate z = (x − μ)/σ.
    pub fn z_bounds(&self) -> (f64, f64) {
        ((self.lo - self.mean) / self.sigma, (self.hi - self.mean) / self.sigma)
    }

    /// The value as an engineer reads it: factors for the log parameters, else the value.
    pub fn display(&self, x: f64) -> f64 {
        if self.is_factor() {
            x.exp()
        } else {
            x
        }
    }
}

/// The parameters a frame file declares (its `vary` lines), with their priors.
pub fn params_of(spec: &FrameSpec) -> Result<Vec<Param>> {
    if spec.vary.is_empty() {
        return Err(invalid("vary", &spec.file, "the model declares nothing a reconstruction may vary (no `vary` lines)".into()));
    }
    Ok(spec
        .vary
        .iter()
        .map(|v| Param {
            what: v.what.clone(),
            label: label_of(spec, &v.what),
            mean: v.mean,
            sigma: v.sigma,
            lo: v.lo,
            hi: v.hi,
            effect: v.effect.clone(),
        })
        .collect())
}

/// The label of a varied property with the model's names.
fn label_of(spec: &FrameSpec, what: &VaryWhat) -> String {
    let groups = |g: &[usize]| g.iter().map(|&k| spec.groups[k].name.as_str()).collect::<Vec<_>>().join("+");
    match what {
        VaryWhat::Thickness(k) => format!("thickness({})", spec.sections[*k].name),
        VaryWhat::Width(k) => format!("width({})", spec.sections[*k].name),
        VaryWhat::Bending(k) => format!("bending({})", spec.sections[*k].name),
        VaryWhat::Stiffness(g) => format!("stiffness({})", groups(g)),
        VaryWhat::AddedMass(g) => format!("added_mass({}) kg/m", groups(g)),
        VaryWhat::Density(g) => format!("density({}) kg/m3", groups(g)),
        VaryWhat::Fixity(g, w) => format!("{}({})", ["fixity_in", "fixity_out"].get(w.unwrap_or(2)).unwrap_or(&"fixity"), groups(g)),
        VaryWhat::Spring { nodes, dof } => {
            let names: Vec<&str> = nodes.iter().map(|&k| spec.nodes[k].name.as_str()).collect();
            format!("log10 k({} {})", names.join("+"), vbi_frame::model::DOF_NAMES[*dof])
        }
    }
}

fn invalid(field: &str, value: &str, reason: String) -> UpdateError {
    UpdateError::Invalid(vbi_fe::InvalidValue { field: field.into(), value: value.into(), reason })
}

/// Check that every parameter names something of the model (its indices are the model's) and
/// has a usable prior.
pub fn check(base: &FrameSpec, params: &[Param]) -> Result<()> {
    for p in params {
        if !(p.sigma.is_finite() && p.sigma > 0.0 && p.lo < p.hi && (p.lo..=p.hi).contains(&p.mean)) {
            return Err(invalid(
                "prior",
                p.label(),
                format!("needs σ > 0 and lo ≤ mean ≤ hi (σ {}, [{}, {}], mean {})", p.sigma, p.lo, p.hi, p.mean),
            ));
        }
        let within = match &p.what {
            VaryWhat::Thickness(k) | VaryWhat::Width(k) | VaryWhat::Bending(k) => *k < base.sections.len(),
            VaryWhat::Stiffness(g) | VaryWhat::AddedMass(g) | VaryWhat::Density(g) | VaryWhat::Fixity(g, _) => {
                g.iter().all(|&k| k < base.groups.len())
            }
            VaryWhat::Spring { nodes, dof } => *dof < 6 && nodes.iter().all(|&k| k < base.nodes.len()),
        };
        if !within {
            return Err(invalid("parameter", p.label(), format!("names a section, group or node that {} does not have", base.file)));
        }
    }
    Ok(())
}

/// The base model with the parameters at `x` (their own scale; [`check`]ed beforehand).
pub fn apply(base: &FrameSpec, params: &[Param], x: &[f64]) -> FrameSpec {
    let mut m = base.clone();
    let ns = m.sections.len();
    let (mut thick, mut width, mut bend) = (vec![1.0; ns], vec![1.0; ns], vec![1.0; ns]);
    for (p, &v) in params.iter().zip(x) {
        match &p.what {
            VaryWhat::Thickness(k) => thick[*k] *= v.exp(),
            VaryWhat::Width(k) => width[*k] *= v.exp(),
            VaryWhat::Bending(k) => bend[*k] *= v.exp(),
            VaryWhat::Stiffness(g) => g.iter().for_each(|&k| m.groups[k].stiffness *= v.exp()),
            VaryWhat::AddedMass(g) => g.iter().for_each(|&k| m.groups[k].added_mass = v),
            VaryWhat::Density(g) => g.iter().for_each(|&k| m.groups[k].density = v),
            VaryWhat::Fixity(g, w) => {
                for &k in g {
                    match w {
                        Some(i) => m.groups[k].fixity[*i] = v.clamp(0.0, 1.0),
                        None => m.groups[k].fixity = [v.clamp(0.0, 1.0); 2],
                    }
                }
            }
            VaryWhat::Spring { nodes, dof } => nodes.iter().for_each(|&k| m.set_spring(k, *dof, 10f64.powf(v))),
        }
    }
    for (k, s) in m.sections.iter_mut().enumerate() {
        if thick[k] != 1.0 || width[k] != 1.0 {
            *s = s.scaled(thick[k], width[k]);
        }
        if bend[k] != 1.0 {
            *s = s.with_bending(bend[k]);
        }
    }
    m
}

/// The model under an item's assumptions: `steel_only` removes non-structural and point masses and
/// puts every group at its material's density; `hinged` fixes the translations at every support;
/// `roller` fixes them too but frees the one along the span (x) at the supports of the far end
/// (the largest x) and removes the springs on that freedom there (an ideal roller).
pub fn variant(spec: &FrameSpec, a: Assumptions) -> FrameSpec {
    let mut m = spec.clone();
    if a.steel_only {
        for g in &mut m.groups {
            g.added_mass = 0.0;
            g.density = spec.materials[g.material].rho;
        }
        m.masses.clear();
    }
    if a.hinged || a.roller {
        for s in &mut m.supports {
            for d in 0..3 {
                s.fixed[d] = true;
            }
        }
    }
    if a.roller {
        let far_supports = m.supported_at(m.x_range().1);
        for s in &mut m.supports {
            if far_supports.contains(&s.node) {
                s.fixed[0] = false;
            }
        }
        m.springs.retain(|s| !(s.dof == 0 && far_supports.contains(&s.node)));
    }
    m
}

/// The service check a reconstruction must pass: a train and the design settings.
#[derive(Debug, Clone)]
pub struct Service {
    /// The train's name.
    pub train: String,
    /// Its axles: (offset behind the first m, load N).
    pub axles: Vec<(f64, f64)>,
    /// Design settings.
    pub design: vbi_frame::design::DesignOptions,
    /// Width of the penalty: a member at utilisation u adds `max(0, u − (1 − tolerance))/tolerance`
    /// to the residuals — 1 at u = 1, so that the softness of the penalty does not leave the
    /// optimum's members above 1.
    pub tolerance: f64,
    /// The members checked (all when `None`; the others report utilisation 0): a Jacobian's
    /// columns check only those near the penalty (`SERVICE_MARGIN`).
    pub only: Option<Vec<bool>>,
}

impl Service {
    /// The check under a train of the catalogue.
    pub fn with_train(train: &vbi_core::train::Train) -> Self {
        Service {
            train: train.name.clone(),
            axles: train.axles.iter().map(|a| (a.offset, a.load)).collect(),
            design: Default::default(),
            tolerance: 0.01,
            only: None,
        }
    }
}

/// The train of `names` (catalogue) that puts the most load on a span of length `span`: the
/// largest sum of axle loads within any window of that length.
pub fn heaviest_train(names: &[String], span: f64) -> Result<vbi_core::train::Train> {
    let mut best: Option<(f64, vbi_core::train::Train)> = None;
    for n in names {
        let t = vbi_core::train::Train::catalogue(n)?;
        let mut load: f64 = 0.0;
        for (i, a) in t.axles.iter().enumerate() {
            load = load.max(t.axles[i..].iter().take_while(|b| b.offset - a.offset <= span).map(|b| b.load).sum());
        }
        if best.as_ref().is_none_or(|(l, _)| load > *l) {
            best = Some((load, t));
        }
    }
    best.map(|b| b.1).ok_or_else(|| invalid("train", "", "no trains to choose from".into()))
}

/// Settings of a reconstruction.
#[derive(Debug, Clone)]
pub struct Options {
    /// Modes computed per model.
    pub n_modes: usize,
    /// Most Levenberg–Marquardt iterations.
    pub max_iterations: usize,
    /// The service check every candidate must pass (penalised where it fails); none: no check.
    pub service: Option<Service>,
    /// The staged loop's misfit floor (the fit of every parameter at once, of which only the
    /// misfit is used) by Broyden's secant updates between Jacobians (default), or by differences
    /// every iteration. The stages' own fits always take differences: with secant updates their
    /// path ends in another optimum (docs/bridge-3d.md).
    pub floor_by_secant: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options { n_modes: 12, max_iterations: 60, service: None, floor_by_secant: true }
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
    /// The service check of every member, in service (empty without [`Options::service`]).
    pub service: Vec<vbi_frame::design::MemberCheck>,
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

/// The model's variants under the assumptions the evidence asks for, each built once, their
/// modes and the service check solved in parallel (one evaluation is three independent
/// eigen/static problems: the in-service modes, the steel-only modes, the service check).
struct Variants {
    frames: Vec<(Assumptions, Frame, Option<vbi_frame::Modes>)>,
    service: Vec<vbi_frame::design::MemberCheck>,
}

/// How many times [`Options::n_modes`] a variant's modes may grow to when an item's mode is not
/// among the first `n_modes` (a candidate with many local modes below it).
pub const MODES_GROWTH: usize = 4;

impl Variants {
    fn build(spec: &FrameSpec, ev: &Evidence, opt: &Options) -> Result<Self> {
        let mut need: Vec<(Assumptions, bool)> = Vec::new();
        let mut want = |a: Assumptions, modes: bool| match need.iter_mut().find(|(b, _)| *b == a) {
            Some(e) => e.1 |= modes,
            None => need.push((a, modes)),
        };
        for it in &ev.items {
            match it.quantity {
                Quantity::Frequency { .. } => want(it.assumptions, true),
                Quantity::Static { .. } => want(it.assumptions, false),
                Quantity::Mass { .. } => {}
            }
        }
        if ev.modes.is_some() {
            want(Assumptions::default(), true);
        }
        if opt.service.is_some() {
            want(Assumptions::default(), false);
        }
        let frames: Vec<Frame> = need.par_iter().map(|(a, _)| Frame::new(variant(spec, *a))).collect::<vbi_frame::Result<_>>()?;
        // the modes an item names (the n-th global mode of a kind) may lie above the first
        // n_modes when a candidate has many local modes: then twice as many, up to MODES_GROWTH×
        let solve = |fr: &Frame, a: Assumptions| -> vbi_frame::Result<vbi_frame::Modes> {
            let mut n = opt.n_modes;
            loop {
                let md = fr.modes_with(&vbi_frame::lanczos::Options { max_runs: 1, ..vbi_frame::lanczos::Options::new(n) })?;
                let found = ev.items.iter().filter(|it| it.assumptions == a).all(|it| match it.quantity {
                    Quantity::Frequency { mode, n, .. } => nth_mode(fr, &md, mode, n).is_some(),
                    _ => true,
                });
                if found || n >= MODES_GROWTH * opt.n_modes || 2 * n > fr.system.mesh.n_free() {
                    return Ok(md);
                }
                n *= 2;
            }
        };
        let in_service = need.iter().position(|(a, _)| *a == Assumptions::default());
        let (modes, service) = rayon::join(
            || {
                frames
                    .par_iter()
                    .zip(&need)
                    .map(|(fr, (a, m))| if *m { solve(fr, *a).map(Some) } else { Ok(None) })
                    .collect::<vbi_frame::Result<Vec<_>>>()
            },
            || match (&opt.service, in_service) {
                (Some(sv), Some(k)) => vbi_frame::design::service_check_members(&frames[k], &sv.axles, &sv.design, sv.only.as_deref()),
                _ => Ok(vec![]),
            },
        );
        let frames = need.into_iter().zip(frames).zip(modes?).map(|(((a, _), fr), md)| (a, fr, md)).collect();
        Ok(Variants { frames, service: service? })
    }

    /// The frame under `a`, with its modes when the evidence needs them.
    fn get(&self, a: Assumptions) -> Result<(&Frame, Option<&vbi_frame::Modes>)> {
        let (_, fr, md) = self.frames.iter().find(|(b, _, _)| *b == a).ok_or_else(|| UpdateError::Mode {
            mode: 0,
            reason: format!("the model under the assumptions {a:?} was not built (no evidence item asked for it)"),
        })?;
        Ok((fr, md.as_ref()))
    }
}

fn no_modes() -> UpdateError {
    UpdateError::Mode { mode: 0, reason: "modes were not computed".into() }
}

/// Everything the model at `x` predicts for the evidence.
pub fn predict(base: &FrameSpec, params: &[Param], x: &[f64], ev: &Evidence, opt: &Options) -> Result<Prediction> {
    let spec = apply(base, params, x);
    let vs = Variants::build(&spec, ev, opt)?;
    let mut items = Vec::with_capacity(ev.items.len());
    for it in &ev.items {
        let v = match it.quantity {
            Quantity::Frequency { mode, n, .. } => {
                let (fr, md) = vs.get(it.assumptions)?;
                let md = md.ok_or_else(no_modes)?;
                nth_mode(fr, md, mode, n).ok_or_else(|| UpdateError::Mode {
                    mode: n,
                    reason: format!(
                        "no {n} global {mode:?} modes among the model's first {} (line {} of {})",
                        md.frequencies_hz().len(),
                        it.line,
                        ev.file
                    ),
                })?
            }
            Quantity::Static { x_load, load, x, at, .. } => static_deflection(vs.get(it.assumptions)?.0, x_load, load, x, at)?,
            Quantity::Mass { .. } => variant(&spec, it.assumptions).total_mass(),
        };
        items.push(v);
    }
    let (mut pairs, mut modes_residuals) = (vec![], vec![]);
    if let Some(m) = &ev.modes {
        let (fr, md) = vs.get(Assumptions::default())?;
        let md = md.ok_or_else(no_modes)?;
        let shapes = crate::frame::shapes_at_data(fr, md, &m.data)?;
        let (r, p) = crate::frame::residuals(&md.frequencies_hz(), &shapes, &m.data);
        modes_residuals = r;
        pairs = p.iter().map(|q| (q.measured, q.model, q.f_model, q.f_measured, q.mac)).collect();
    }
    let steel = variant(&spec, Assumptions { steel_only: true, ..Assumptions::default() }).total_mass();
    Ok(Prediction { items, pairs, modes_residuals, mass_kg: (spec.total_mass(), steel), service: vs.service })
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
    /// A step lowered the cost by less than [`MIN_DECREASE`], or none could lower it.
    Converged {
        /// Iterations.
        iterations: usize,
    },
    /// The iteration budget ran out while the cost still fell.
    MaxIterations {
        /// The last relative decrease of the cost.
        last_decrease: f64,
    },
    /// No step lowered the cost although the local model (the Jacobian by differences) predicts
    /// a decrease of more than [`STALL_DECREASE`]: the cost is not smooth here (a mode pairing by
    /// MAC, a mode classification or the service penalty switches next to the point), so the
    /// point is where the fit stuck, not an optimum.
    Stalled {
        /// Iterations.
        iterations: usize,
        /// The cost decrease the Gauss–Newton step predicts (χ² units).
        predicted_decrease: f64,
    },
}

/// A fit whose every trial step fails while its Gauss–Newton step predicts a decrease of the
/// cost by more than this has stalled, not converged ([`Convergence::Stalled`]): one unit of χ²
/// is a point one posterior σ away from where it stopped, fifty times [`MIN_DECREASE`].
pub const STALL_DECREASE: f64 = 1.0;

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

/// The parameters' values in a model file itself: 0 for the log factors (the file is the state
/// they multiply), the file's own value for the others (a group's added mass, density or fixity,
/// log10 of a node's spring; the prior mean where the file has none).
pub fn file_values(spec: &FrameSpec, params: &[Param]) -> Vec<f64> {
    params
        .iter()
        .map(|p| match &p.what {
            VaryWhat::Thickness(_) | VaryWhat::Width(_) | VaryWhat::Bending(_) | VaryWhat::Stiffness(_) => 0.0,
            VaryWhat::AddedMass(g) => g.first().map_or(p.mean, |&k| spec.groups[k].added_mass),
            VaryWhat::Density(g) => g.first().map_or(p.mean, |&k| spec.groups[k].density),
            VaryWhat::Fixity(g, w) => g.first().map_or(p.mean, |&k| spec.groups[k].fixity[w.unwrap_or(0)]),
            VaryWhat::Spring { nodes, dof } => {
                nodes.first().and_then(|&n| spec.springs.iter().find(|s| s.node == n && s.dof == *dof)).map_or(p.mean, |s| s.k.log10())
            }
        })
        .collect()
}

/// What the evidence says about a model file's parameters where the file stands.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Posterior {
    /// The file's `vary` parameters.
    pub params: Vec<Param>,
    /// Their values in the file ([`file_values`]).
    pub x: Vec<f64>,
    /// Their identifiability there (Laplace, the Birge ratio applied).
    pub identifiability: Identifiability,
    /// Evidence χ² and residual count at the file.
    pub chi2: f64,
    /// Evidence residuals.
    pub nu: usize,
    /// The Birge ratio.
    pub birge: f64,
}

impl Posterior {
    /// Parameter k's posterior standard deviation in its own scale.
    pub fn sd(&self, k: usize) -> f64 {
        self.identifiability.params[k].ratio * self.params[k].sigma
    }
}

/// The identifiability of a model file's `vary` parameters at the file's values (module docs):
/// the evidence Jacobian there (no service check: the penalty is not evidence), deflated by the
/// Birge ratio. For a file that a reconstruction wrote (its optimum), this is the reconstruction's
/// own posterior.
pub fn posterior_at(spec: &FrameSpec, ev: &Evidence, n_modes: usize) -> Result<Posterior> {
    let params = params_of(spec)?;
    check_all(spec, &params, ev)?;
    let x = file_values(spec, &params);
    let z: Vec<f64> = params.iter().zip(&x).map(|(p, x)| (x - p.mean) / p.sigma).collect();
    let opt = Options { n_modes, service: None, ..Options::default() };
    let (r, u) = stacked(spec, &params, &z, ev, &opt).ok_or_else(|| invalid("model", &spec.file, "fails at its own values".into()))?;
    let all: Vec<usize> = (0..params.len()).collect();
    let j = jacobian(spec, &params, &z, (&r, &u), ev, &opt, &all)?;
    let ne = r.len() - z.len();
    let chi2 = cost(&r[..ne]);
    let birge = (chi2 / ne as f64).max(1.0);
    let je = Mat::<f64>::from_fn(ne, params.len(), |i, k| j[(i, k)] / birge.sqrt());
    let labels: Vec<String> = params.iter().map(|p| p.label.clone()).collect();
    let identifiability = identifiability(&je, &labels)?;
    Ok(Posterior { params, x, identifiability, chi2, nu: ne, birge })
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
    /// The service penalty (Σ of the squared penalty residuals) before and after.
    pub service_penalty: (f64, f64),
    /// Number of evidence residuals.
    pub nu: usize,
    /// The Birge ratio `max(1, χ²/ν)` by which the evidence's information was deflated.
    pub birge: f64,
    /// Why it stopped.
    pub convergence: Convergence,
    /// Identifiability at the optimum.
    pub identifiability: Identifiability,
    /// The held-out peak stresses.
    pub validation: Vec<Validated>,
    /// What bringing each item outside its uncertainty within it would cost the rest
    /// ([`crate::tension`]), the largest first.
    pub tensions: Vec<crate::tension::Tension>,
    /// Model evaluations.
    pub evaluations: usize,
}

/// The service penalty residuals: `max(0, u − (1 − tolerance))/tolerance` per member.
pub fn service_residuals(p: &Prediction, opt: &Options) -> Vec<f64> {
    let tol = opt.service.as_ref().map_or(1.0, |s| s.tolerance);
    p.service.iter().map(|c| (c.utilisation - (1.0 - tol)).max(0.0) / tol).collect()
}

/// The whitened residual vector `[evidence; service; z]` at z and the members' service
/// utilisations (none without a check), or None where the model fails.
fn stacked(base: &FrameSpec, params: &[Param], z: &[f64], ev: &Evidence, opt: &Options) -> Option<(Vec<f64>, Vec<f64>)> {
    let x = to_x(params, z);
    let p = predict(base, params, &x, ev, opt).ok()?;
    let mut r = evidence_residuals(&p, ev);
    r.extend(service_residuals(&p, opt));
    r.extend_from_slice(z);
    let u = p.service.iter().map(|c| c.utilisation).collect();
    r.iter().all(|v| v.is_finite()).then_some((r, u))
}

/// How far below the penalty's onset (`1 − tolerance`) every utilisation must lie for the
/// Jacobian to skip the service check: a column's step (1e-3 σ of one parameter) moves a
/// utilisation by about 1e-3·σ·∂ln u/∂ln p ≈ 1e-3 for a section factor, twenty times less than
/// this margin, so the penalty stays zero and its derivative is exactly the 0 the check would give.
pub const SERVICE_MARGIN: f64 = 0.02;

fn to_x(params: &[Param], z: &[f64]) -> Vec<f64> {
    params.iter().zip(z).map(|(p, z)| (p.mean + p.sigma * z).clamp(p.lo, p.hi)).collect()
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Forward-difference Jacobian of the stacked residuals at z (columns in parallel). With every
/// utilisation at z more than [`SERVICE_MARGIN`] below the penalty (`max_u`), the columns skip the
/// service check and carry its zero derivative.
fn jacobian(
    base: &FrameSpec,
    params: &[Param],
    z: &[f64],
    (r0, u0): (&[f64], &[f64]),
    ev: &Evidence,
    opt: &Options,
    free: &[usize],
) -> Result<Mat<f64>> {
    const H: f64 = 1e-3;
    let max_u = u0.iter().copied().fold(0.0, f64::max);
    let skip = opt.service.as_ref().is_some_and(|s| max_u < 1.0 - s.tolerance - SERVICE_MARGIN);
    let lean = Options { service: None, ..opt.clone() };
    // the members within the margin of the penalty are checked in every column; the others' rows
    // stay zero, as the check would give them (see SERVICE_MARGIN)
    let near = Options {
        service: opt
            .service
            .as_ref()
            .map(|s| Service { only: Some(u0.iter().map(|&u| u >= 1.0 - s.tolerance - SERVICE_MARGIN).collect()), ..s.clone() }),
        ..opt.clone()
    };
    let col_opt = if skip { &lean } else { &near };
    let cols: Vec<Option<Vec<f64>>> = free
        .par_iter()
        .map(|&k| {
            // step inwards at an upper bound; where the model fails on that side (a mode lost
            // next to the point), the other side, if it is within the bounds
            let up = params[k].mean + params[k].sigma * (z[k] + H) <= params[k].hi;
            let down = params[k].mean + params[k].sigma * (z[k] - H) >= params[k].lo;
            let side = |hk: f64| {
                let mut zk = z.to_vec();
                zk[k] += hk;
                let (mut r, _) = stacked(base, params, &zk, ev, col_opt)?;
                if skip {
                    // the service rows sit between the evidence and the prior rows: unchanged
                    let n_service = r0.len().checked_sub(r.len())?;
                    let at = r.len() - z.len();
                    r.splice(at..at, r0[at..at + n_service].iter().copied());
                }
                (r.len() == r0.len()).then_some((hk, r))
            };
            let (hk, r) = if up { side(H).or_else(|| down.then(|| side(-H)).flatten()) } else { side(-H) }?;
            Some(r.iter().zip(r0).map(|(a, b)| (a - b) / hk).collect())
        })
        .collect();
    let mut j = Mat::<f64>::zeros(r0.len(), free.len());
    for (col, c) in cols.into_iter().enumerate() {
        let k = free[col];
        let c: Vec<f64> = c.ok_or_else(|| {
            invalid("parameter", params[k].label(), "the model fails, or loses a mode, next to the current point on both sides".into())
        })?;
        for (i, v) in c.into_iter().enumerate() {
            j[(i, col)] = v;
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

/// The decrease of the cost that the linear model `r + J·d` predicts for the Gauss–Newton step
/// (λ → 0) clipped to the bounds: near 0 at an optimum, large where the cost is not smooth.
fn predicted_decrease(j: &Mat<f64>, r: &[f64], params: &[Param], z: &[f64], free: &[usize]) -> f64 {
    let Some(d) = lm_step(j, r, 1e-9) else { return 0.0 };
    let zt = stepped(params, free, z, &d, 1.0);
    let d: Vec<f64> = free.iter().map(|&k| zt[k] - z[k]).collect();
    model_decrease(j, r, &d)
}

/// z moved by t·d over the free parameters (d indexed like `free`), clipped to the bounds.
fn stepped(params: &[Param], free: &[usize], z: &[f64], d: &[f64], t: f64) -> Vec<f64> {
    let mut zt = z.to_vec();
    for (col, &k) in free.iter().enumerate() {
        let (lo, hi) = params[k].z_bounds();
        zt[k] = (z[k] + t * d[col]).clamp(lo, hi);
    }
    zt
}

/// What one fit holds fixed: the model, its parameters, those free in this fit, the evidence
/// and the options.
struct Problem<'a> {
    base: &'a FrameSpec,
    params: &'a [Param],
    free: &'a [usize],
    ev: &'a Evidence,
    opt: &'a Options,
}

impl Problem<'_> {
    /// The stacked residuals and utilisations at z ([`stacked`]), as a point.
    fn at(&self, z: Vec<f64>) -> Option<Point> {
        stacked(self.base, self.params, &z, self.ev, self.opt).map(|(r, u)| (z, r, u))
    }
}

/// The decrease of the cost that the linear model `r + J·d` predicts for the step d (over the
/// free parameters).
fn model_decrease(j: &Mat<f64>, r: &[f64], d: &[f64]) -> f64 {
    let model: f64 = (0..r.len()).map(|i| (r[i] + (0..d.len()).map(|c| j[(i, c)] * d[c]).sum::<f64>()).powi(2)).sum();
    cost(r) - model
}

/// Consecutive small steps (each lowering the cost by less than [`MIN_DECREASE`], the shortened
/// Gauss–Newton step no better) taken while the local model predicts a gain above
/// [`STALL_DECREASE`], before the fit is called stalled.
const SMALL_STEPS: usize = 3;

/// Halvings of the Gauss–Newton step tried by [`line_search`] (down to 1/64 of it).
const LINE_HALVINGS: usize = 7;

/// The Gauss–Newton step (clipped to the bounds) shortened by halving until it lowers the cost by
/// more than [`MIN_DECREASE`], then once more if that is better: the point, residuals and
/// utilisations, if a gain was found, and the evaluations spent.
fn line_search(pb: &Problem, (z, r): (&[f64], &[f64]), j: &Mat<f64>) -> (Option<Point>, usize) {
    let Some(d) = lm_step(j, r, 1e-9) else { return (None, 0) };
    let c0 = cost(r);
    let at = |t: f64| pb.at(stepped(pb.params, pb.free, z, &d, t));
    let (mut t, mut n) = (1.0, 0);
    for _ in 0..LINE_HALVINGS {
        n += 1;
        if let Some(found) = at(t).filter(|(_, rt, _)| cost(rt) < c0 - MIN_DECREASE) {
            n += 1;
            let shorter = at(t / 2.0).filter(|(_, rs, _)| cost(rs) < cost(&found.1));
            return (Some(shorter.unwrap_or(found)), n);
        }
        t /= 2.0;
    }
    (None, n)
}

/// A Levenberg–Marquardt run.
struct Fit {
    z: Vec<f64>,
    r: Vec<f64>,
    u: Vec<f64>,
    convergence: Convergence,
    evaluations: usize,
}

/// The damping of a fit's first step (relative to the diagonal of JᵀJ).
const LAMBDA_START: f64 = 1e-2;

/// The largest damping (relative to the diagonal of JᵀJ) tried on a fresh Jacobian: the step is
/// then a gradient step a millionth of the Gauss–Newton scale, whose gain no model evaluation can
/// resolve.
const LAMBDA_MAX: f64 = 1e6;

/// Trial steps with a Broyden-updated Jacobian before it is recomputed by differences.
const STALE_TRIALS: usize = 2;

/// How a Levenberg–Marquardt run gets its Jacobians, and its iteration budget.
#[derive(Debug, Clone, Copy)]
struct Budget {
    iterations: usize,
    /// Broyden's secant update between Jacobians by differences (see [`lm`]).
    secant: bool,
}

impl Budget {
    /// A Jacobian by differences every iteration.
    fn differences(iterations: usize) -> Self {
        Budget { iterations, secant: false }
    }
}

/// Broyden's rank-1 update of `j` after the step `d` (free coordinates) changed the residuals
/// from `r0` to `r1`: `J += (Δr − J d) dᵀ / dᵀd`, the least change of J that reproduces the
/// step's secant. Linear rows (the priors) stay exact.
fn broyden(j: &mut Mat<f64>, d: &[f64], r0: &[f64], r1: &[f64]) {
    let dd: f64 = d.iter().map(|v| v * v).sum();
    if dd <= 0.0 {
        return;
    }
    for i in 0..j.nrows() {
        let jd: f64 = (0..d.len()).map(|c| j[(i, c)] * d[c]).sum();
        let e = (r1[i] - r0[i] - jd) / dd;
        for (c, dc) in d.iter().enumerate() {
            j[(i, c)] += e * dc;
        }
    }
}

/// A point of a fit: whitened z, the stacked residuals there and the members' utilisations.
type Point = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Damped Gauss–Newton trials from z: on a fresh Jacobian the damping grows until a step lowers
/// the cost or the step is a vanishing gradient step (λ beyond [`LAMBDA_MAX`]); on an updated one
/// [`STALE_TRIALS`] trials. The step found, if any, and the evaluations spent; λ is updated.
fn damped_step(pb: &Problem, (z, r): (&[f64], &[f64]), j: &Mat<f64>, lambda: &mut f64, fresh: bool) -> (Option<Point>, usize) {
    let c0 = cost(r);
    let (mut trials, mut evaluations) = (0, 0);
    while if fresh { *lambda <= LAMBDA_MAX } else { trials < STALE_TRIALS } {
        trials += 1;
        let Some(d) = lm_step(j, r, *lambda) else {
            *lambda *= 4.0;
            continue;
        };
        evaluations += 1;
        match pb.at(stepped(pb.params, pb.free, z, &d, 1.0)) {
            Some(point) if cost(&point.1) < c0 => {
                *lambda = (*lambda / 3.0).max(1e-7);
                return (Some(point), evaluations);
            }
            _ => *lambda *= 4.0,
        }
    }
    (None, evaluations)
}

/// Where a fit stops: converged if the Gauss–Newton step predicts a decrease of at most
/// [`STALL_DECREASE`], else stalled.
fn stop_verdict(j: &Mat<f64>, r: &[f64], params: &[Param], z: &[f64], free: &[usize], iterations: usize) -> Convergence {
    let predicted_decrease = predicted_decrease(j, r, params, z, free);
    if predicted_decrease > STALL_DECREASE {
        Convergence::Stalled { iterations, predicted_decrease }
    } else {
        Convergence::Converged { iterations }
    }
}

/// Levenberg–Marquardt from `z` over the parameters `free` (the others held), see module docs.
/// With `budget.secant`, the Jacobian is recomputed by differences at the start, whenever
/// [`STALE_TRIALS`] steps with the updated one fail, and before convergence is declared (so
/// convergence is judged on a fresh one); between, Broyden's update keeps it (one evaluation per
/// step instead of one per parameter).
fn lm(base: &FrameSpec, params: &[Param], z: Vec<f64>, free: &[usize], ev: &Evidence, opt: &Options, budget: Budget) -> Result<Fit> {
    let mut z = z;
    let (mut r, mut u) =
        stacked(base, params, &z, ev, opt).ok_or_else(|| invalid("model", &base.file, "fails at the starting point".into()))?;
    let mut evaluations = 1;
    let (mut lambda, mut it, mut last_decrease, mut stuck) = (LAMBDA_START, 0, f64::INFINITY, 0);
    let mut kept: Option<Mat<f64>> = None;
    let pb = Problem { base, params, free, ev, opt };
    let convergence = loop {
        if it == budget.iterations {
            break Convergence::MaxIterations { last_decrease };
        }
        it += 1;
        let fresh = kept.is_none();
        let mut j = match kept.take() {
            Some(j) => j,
            None => {
                evaluations += free.len();
                jacobian(base, params, &z, (&r, &u), ev, opt, free)?
            }
        };
        let c0 = cost(&r);
        let (step, n) = damped_step(&pb, (&z, &r), &j, &mut lambda, fresh);
        evaluations += n;
        // where no step, or only a step lowering the cost by less than MIN_DECREASE, is found on
        // a fresh Jacobian: the Gauss–Newton direction, shortened, may still gain (a member's
        // service penalty that starts within the full step, which the Jacobian cannot see, stops
        // the damped steps); if not, converged where the local model agrees, else stalled
        let small = step.as_ref().is_some_and(|(_, rt, _)| {
            let d = c0 - cost(rt);
            d < 1e-6 * c0 || d < MIN_DECREASE
        });
        if fresh && (step.is_none() || small) {
            let (searched, n) = line_search(&pb, (&z, &r), &j);
            evaluations += n;
            let floor = step.as_ref().map_or(c0, |(_, rt, _)| cost(rt)) - MIN_DECREASE;
            if let Some((zl, rl, ul)) = searched.filter(|(_, rl, _)| cost(rl) < floor) {
                last_decrease = (c0 - cost(&rl)) / c0.max(1e-300);
                (z, r, u, lambda) = (zl, rl, ul, LAMBDA_START);
                continue;
            }
            let verdict = stop_verdict(&j, &r, params, &z, free, it);
            let moved = step.is_some();
            if let Some((zt, rt, ut)) = step {
                (z, r, u) = (zt, rt, ut);
            }
            // a small step where the local model still predicts a gain: judged again on a
            // fresh Jacobian at the new point, a few times, before the fit is called stalled
            if moved && matches!(verdict, Convergence::Stalled { .. }) && stuck < SMALL_STEPS {
                stuck += 1;
                continue;
            }
            break verdict;
        }
        stuck = 0;
        let Some((zt, rt, ut)) = step else {
            // the updated Jacobian no longer leads downhill: recompute it (not an iteration)
            (it, lambda) = (it - 1, lambda / 16.0);
            continue;
        };
        last_decrease = (c0 - cost(&rt)) / c0.max(1e-300);
        if budget.secant && !small {
            let d: Vec<f64> = free.iter().map(|&k| zt[k] - z[k]).collect();
            broyden(&mut j, &d, &r, &rt);
            kept = Some(j);
        }
        // a small step on an updated Jacobian is checked on a fresh one
        (z, r, u) = (zt, rt, ut);
    };
    Ok(Fit { z, r, u, convergence, evaluations })
}

/// The outcome of a fit of `params` at `fit`: predictions, identifiability, validation.
fn finish(base: &FrameSpec, params: &[Param], fit: Fit, ev: &Evidence, opt: &Options) -> Result<Reconstruction> {
    let Fit { z, r, u, convergence, mut evaluations } = fit;
    let n = params.len();
    let before = predict(base, params, &before_x(params), ev, opt)?;
    let x = to_x(params, &z);
    let after = predict(base, params, &x, ev, opt)?;
    let all: Vec<usize> = (0..n).collect();
    let j = jacobian(base, params, &z, (&r, &u), ev, opt, &all)?;
    evaluations += n;
    let ne = evidence_residuals(&after, ev).len();
    // the evidence's information, deflated by the Birge ratio when the residual exceeds the stated
    // uncertainties (module docs)
    let birge = (cost(&r[..ne]) / ne as f64).max(1.0);
    let je = Mat::<f64>::from_fn(ne, n, |i, k| j[(i, k)] / birge.sqrt());
    let labels: Vec<String> = params.iter().map(|p| p.label.clone()).collect();
    let identifiability = identifiability(&je, &labels)?;
    let chi2_before = cost(&evidence_residuals(&before, ev));
    let chi2 = (chi2_before, cost(&r[..ne]), cost(&z));
    let service_penalty = (cost(&service_residuals(&before, opt)), cost(&service_residuals(&after, opt)));
    let validation = validate(base, &before_x(params), &x, params, ev)?;
    let tensions = tensions_at(params, &z, (&j, &r), &after, ev, &labels)?;
    Ok(Reconstruction {
        validation,
        tensions,
        params: params.to_vec(),
        x,
        before,
        after,
        chi2,
        service_penalty,
        nu: ne,
        birge,
        convergence,
        identifiability,
        evaluations,
    })
}

/// Row groups of the stacked residuals (items, measured modes' frequency and shape, the service
/// check, the priors) and the tensions of the scalar items and measured frequencies.
fn tensions_at(
    params: &[Param],
    z: &[f64],
    (j, r): (&Mat<f64>, &[f64]),
    after: &Prediction,
    ev: &Evidence,
    labels: &[String],
) -> Result<Vec<crate::tension::Tension>> {
    let mut groups: Vec<String> = ev.items.iter().map(|it| format!("{} ({})", it.label(), it.assumptions.label())).collect();
    let mut rows: Vec<usize> = (0..groups.len()).collect();
    if let Some(m) = &ev.modes {
        for p in &after.pairs {
            rows.push(groups.len());
            groups.push(format!("measured mode {} frequency", p.0 + 1));
            groups.extend(std::iter::repeat_n(format!("measured mode {} shape", p.0 + 1), m.data.sensors.len()));
        }
    }
    let n_service = r.len().saturating_sub(z.len() + groups.len());
    groups.extend(std::iter::repeat_n("service check".to_string(), n_service));
    groups.extend(labels.iter().map(|l| format!("prior of {l}")));
    let room: Vec<(f64, f64)> = params.iter().zip(z).map(|(p, z)| (p.z_bounds().0 - z, p.z_bounds().1 - z)).collect();
    let lin = crate::tension::Linearised { j, r, groups: &groups, params: labels, room: &room };
    crate::tension::tensions(&lin, &rows)
}

fn check_all(base: &FrameSpec, params: &[Param], ev: &Evidence) -> Result<()> {
    check(base, params)?;
    let (start, end) = base.x_range();
    ev.check_span(start, end)
}

/// Fit every parameter at once to the evidence (module docs).
pub fn reconstruct(base: &FrameSpec, params: &[Param], ev: &Evidence, opt: &Options) -> Result<Reconstruction> {
    check_all(base, params, ev)?;
    let all: Vec<usize> = (0..params.len()).collect();
    let fit = lm(base, params, vec![0.0; params.len()], &all, ev, opt, Budget::differences(opt.max_iterations))?;
    finish(base, params, fit, ev, opt)
}

/// Fit `params` starting from `x0` (their own scale, clamped to the bounds) instead of the prior
/// means: a re-run from a previous result, or another start to test whether a fit's optimum is the
/// cost's lowest (module docs: the cost has several local optima).
pub fn reconstruct_from(base: &FrameSpec, params: &[Param], x0: &[f64], ev: &Evidence, opt: &Options) -> Result<Reconstruction> {
    check_all(base, params, ev)?;
    if x0.len() != params.len() {
        return Err(invalid("x0", &x0.len().to_string(), format!("{} parameters need as many starting values", params.len())));
    }
    let z0: Vec<f64> = params.iter().zip(x0).map(|(p, &x)| (x.clamp(p.lo, p.hi) - p.mean) / p.sigma).collect();
    let all: Vec<usize> = (0..params.len()).collect();
    let fit = lm(base, params, z0, &all, ev, opt, Budget::differences(opt.max_iterations))?;
    finish(base, params, fit, ev, opt)
}

/// One step of the staged loop: the candidates' scores and what was kept.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Stage {
    /// The effect added (none: the base parameters).
    pub added: Option<String>,
    /// Every candidate effect of this step with its score after screening (own parameters only,
    /// the base held); the best [`JOINT_REFITS`] are then refitted jointly.
    pub candidates: Vec<(String, f64)>,
    /// The score after the step's joint fit.
    pub score: f64,
    /// Parameters fitted so far.
    pub k: usize,
}

/// The staged reconstruction: the stages and the final fit.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Staged {
    /// The stages, the base first.
    pub stages: Vec<Stage>,
    /// Effects not added (the evidence does not support them).
    pub not_added: Vec<String>,
    /// The final fit (its parameters: the base and the added effects).
    pub result: Reconstruction,
}

/// Candidates refitted jointly per step of the staged loop.
pub const JOINT_REFITS: usize = 2;
/// Iterations of a joint refit while choosing (the chosen model is refitted to convergence).
pub const JOINT_ITERATIONS: usize = 8;

/// The score of a fit for the information criterion: `χ²/s² + penalty + Σz² + k ln ν` with s² the
/// Birge ratio of the fit of every parameter — the misfit no effect of the library removes, the
/// model's own error, which must not make every extra parameter look significant.
fn score(r: &[f64], ne: usize, s2: f64, k: usize) -> f64 {
    cost(&r[..ne]) / s2 + cost(&r[ne..]) + k as f64 * (ne as f64).ln()
}

/// The base parameters first, then effects (the `effect=` of the `vary` lines) added one at a
/// time while one lowers the score by more than [`crate::explain::MIN_GAIN`]: each candidate is
/// screened with its own parameters, the best [`JOINT_REFITS`] refitted jointly. The scores'
/// noise level is the Birge ratio of a fit of every parameter at once (the floor of the misfit).
pub fn reconstruct_staged(base: &FrameSpec, params: &[Param], ev: &Evidence, opt: &Options) -> Result<Staged> {
    check_all(base, params, ev)?;
    let mut effects: Vec<String> = Vec::new();
    for p in params.iter().filter_map(|p| p.effect.clone()) {
        if !effects.contains(&p) {
            effects.push(p);
        }
    }
    let subset = |chosen: &[String], extra: Option<&str>| -> Vec<Param> {
        params.iter().filter(|p| p.effect.as_ref().is_none_or(|e| chosen.contains(e) || Some(e.as_str()) == extra)).cloned().collect()
    };
    // the misfit floor: every parameter fitted; its Birge ratio scales every score (module docs)
    let every: Vec<usize> = (0..params.len()).collect();
    let full =
        lm(base, params, vec![0.0; params.len()], &every, ev, opt, Budget { iterations: opt.max_iterations, secant: opt.floor_by_secant })?;
    let ne = evidence_residuals(&predict(base, params, &to_x(params, &full.z), ev, opt)?, ev).len();
    let s2 = (cost(&full.r[..ne]) / ne as f64).max(1.0);
    let mut chosen: Vec<String> = Vec::new();
    let mut active = subset(&chosen, None);
    let all: Vec<usize> = (0..active.len()).collect();
    let mut fit = lm(base, &active, vec![0.0; active.len()], &all, ev, opt, Budget::differences(opt.max_iterations))?;
    let mut current = score(&fit.r, ne, s2, active.len());
    let mut stages = vec![Stage { added: None, candidates: vec![], score: current, k: active.len() }];
    let mut evaluations = full.evaluations + fit.evaluations;
    loop {
        let mut cands = Vec::new();
        for e in effects.iter().filter(|e| !chosen.contains(e)) {
            let ps = subset(&chosen, Some(e));
            // the current optimum, the candidate's parameters at their prior means
            let z0: Vec<f64> = ps.iter().map(|p| active.iter().position(|q| q == p).map_or(0.0, |k| fit.z[k])).collect();
            let own: Vec<usize> = (0..ps.len()).filter(|&k| ps[k].effect.as_ref() == Some(e)).collect();
            let f = lm(base, &ps, z0, &own, ev, opt, Budget::differences(10))?;
            evaluations += f.evaluations;
            cands.push((e.clone(), score(&f.r, ne, s2, ps.len()), ps, f));
        }
        if cands.is_empty() {
            break;
        }
        // screening alone misses what an effect gains once the base parameters move with it:
        // the best JOINT_REFITS candidates are refitted jointly (a few iterations) and compared
        cands.sort_by(|a, b| a.1.total_cmp(&b.1));
        let names: Vec<(String, f64)> = cands.iter().map(|c| (c.0.clone(), c.1)).collect();
        let mut best: Option<(String, f64, Vec<Param>, Fit)> = None;
        for (e, _, ps, f) in cands.into_iter().take(JOINT_REFITS) {
            let all: Vec<usize> = (0..ps.len()).collect();
            let joint = lm(base, &ps, f.z, &all, ev, opt, Budget::differences(JOINT_ITERATIONS))?;
            evaluations += joint.evaluations;
            let sc = score(&joint.r, ne, s2, ps.len());
            if best.as_ref().is_none_or(|b| sc < b.1) {
                best = Some((e, sc, ps, joint));
            }
        }
        let Some((e, sc, ps, joint)) = best else { break };
        if sc >= current - crate::explain::MIN_GAIN {
            stages.push(Stage { added: None, candidates: names, score: current, k: active.len() });
            break;
        }
        current = sc;
        chosen.push(e.clone());
        stages.push(Stage { added: Some(e), candidates: names, score: current, k: ps.len() });
        (active, fit) = (ps, joint);
    }
    // the final model refitted to convergence
    let all: Vec<usize> = (0..active.len()).collect();
    let last = lm(base, &active, fit.z.clone(), &all, ev, opt, Budget::differences(opt.max_iterations))?;
    evaluations += last.evaluations;
    fit = last;
    fit.evaluations = evaluations;
    let result = finish(base, &active, fit, ev, opt)?;
    let not_added = effects.into_iter().filter(|e| !chosen.contains(e)).collect();
    Ok(Staged { stages, not_added, result })
}

/// A whole reconstruction as the CLI and the Python package run it ([`run`]).
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The final fit.
    pub result: Reconstruction,
    /// The report (Markdown).
    pub markdown: String,
    /// The result as JSON (the stages and the fit, or the fit).
    pub json: String,
    /// The reconstructed model as a frame file: a header naming `by` and the evidence, the fitted
    /// values as comments ([`fitted_comment`]), the model.
    pub frame_text: String,
}

/// Reconstruct `base` from `ev` with the service check under the heaviest EC1 fatigue train over
/// the span (types 1–12), staged by BIC or (`at_once`) every parameter at once; `by` names the
/// caller in the written frame's header.
pub fn run(base: &FrameSpec, ev: &Evidence, at_once: bool, by: &str) -> Result<Outcome> {
    let params = params_of(base)?;
    let (start, end) = base.x_range();
    let span = end - start;
    let ec1: Vec<String> = (1..=12).map(|k| format!("ec1-{k}")).collect();
    let service = Service::with_train(&heaviest_train(&ec1, span)?);
    let train = service.train.clone();
    let opt = Options { service: Some(service), ..Default::default() };
    let t0 = std::time::Instant::now();
    let json_err = |e: serde_json::Error| invalid("json", "reconstruction", e.to_string());
    let (result, markdown, json) = if at_once {
        let rec = reconstruct(base, &params, ev, &opt)?;
        let md = markdown(&rec, ev, &base.name, t0.elapsed().as_secs_f64(), Some(&train));
        let json = serde_json::to_string_pretty(&rec).map_err(json_err)?;
        (rec, md, json)
    } else {
        let st = reconstruct_staged(base, &params, ev, &opt)?;
        let md = markdown_staged(&st, ev, &base.name, t0.elapsed().as_secs_f64(), Some(&train));
        let json = serde_json::to_string_pretty(&st).map_err(json_err)?;
        (st.result, md, json)
    };
    let model = apply(base, &result.params, &result.x);
    let frame_text = format!("# reconstructed by {by} from {}\n{}{}", ev.name, fitted_comment(&result.params, &result.x), model.to_text());
    Ok(Outcome { result, markdown, json, frame_text })
}

/// The fitted parameters as comment lines of a model file, `# fitted,<label>,<value>` (own
/// scale), which [`fitted_values`] reads back: a reconstructed file records the point it was
/// made from, so a re-run can be compared with it parameter by parameter.
pub fn fitted_comment(params: &[Param], x: &[f64]) -> String {
    let head = "# the fitted parameters in their own scales: ln of the factor for thickness, width, bending and stiffness, log10 of N/m for springs, kg/m for added mass, kg/m³ for density, the fixity factor r itself\n";
    std::iter::once(head.to_string()).chain(params.iter().zip(x).map(|(p, v)| format!("# fitted,{},{v}\n", p.label))).collect()
}

/// The `# fitted,<label>,<value>` lines of a model file's text ([`fitted_comment`]).
pub fn fitted_values(text: &str) -> Vec<(String, f64)> {
    text.lines()
        .filter_map(|l| l.strip_prefix("# fitted,"))
        .filter_map(|l| l.rsplit_once(',').and_then(|(label, v)| Some((label.to_string(), v.trim().parse().ok()?))))
        .collect()
}

fn before_x(params: &[Param]) -> Vec<f64> {
    params.iter().map(|p| p.mean).collect()
}

/// A held-out peak stress beside the model's.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Validated {
    /// Check member.
    pub check: String,
    /// Train.
    pub train: String,
    /// The item's stress (Pa, signed).
    pub item: f64,
    /// The model's extreme of the item's sign, before and after (Pa).
    pub before: f64,
    /// After.
    pub after: f64,
    /// The model's (most negative, most positive) stress after (Pa).
    pub after_range: (f64, f64),
}

/// Time step of the validation passages (s).
const VALIDATION_DT: f64 = 2e-3;

/// The held-out peak stresses of the evidence on the model at `x0` (before) and `x` (after): per
/// item, the model's extreme of the same sign as the item's (moving loads, direct FE,
/// [`vbi_frame::stress::moving_load_extremes`]).
pub fn validate(base: &FrameSpec, x0: &[f64], x: &[f64], params: &[Param], ev: &Evidence) -> Result<Vec<Validated>> {
    let mut trains: Vec<&str> = ev.validation.iter().map(|v| v.train.as_str()).collect();
    trains.sort_unstable();
    trains.dedup();
    let mut out = Vec::new();
    let models = [Frame::new(apply(base, params, x0))?, Frame::new(apply(base, params, x))?];
    for t in trains {
        let train = vbi_core::train::Train::catalogue(t)?;
        let axles: Vec<(f64, f64)> = train.axles.iter().map(|a| (a.offset, a.load)).collect();
        let ext: Vec<Vec<(String, f64, f64)>> = models
            .iter()
            .map(|fr| vbi_frame::stress::moving_load_extremes(fr, &axles, train.speed, VALIDATION_DT))
            .collect::<std::result::Result<_, _>>()?;
        for v in ev.validation.iter().filter(|v| v.train == t) {
            let range = |e: &[(String, f64, f64)]| -> Result<(f64, f64)> {
                let (_, lo, hi) = e.iter().find(|c| c.0 == v.check).ok_or_else(|| {
                    UpdateError::file(&ev.file, v.line, "check", format!("the model {} has no check member '{}'", base.file, v.check))
                })?;
                Ok((*lo, *hi))
            };
            let (b, a) = (range(&ext[0])?, range(&ext[1])?);
            let pick = |r: (f64, f64)| if v.stress < 0.0 { r.0 } else { r.1 };
            out.push(Validated {
                check: v.check.clone(),
                train: t.to_string(),
                item: v.stress,
                before: pick(b),
                after: pick(a),
                after_range: a,
            });
        }
    }
    Ok(out)
}

/// The reconstruction as Markdown: the evidence (measurements and another model's results kept
/// apart), the parameters with their identifiability, the combinations the evidence determines.
pub fn markdown(rec: &Reconstruction, ev: &Evidence, title: &str, seconds: f64, opt_train: Option<&str>) -> String {
    use std::fmt::Write;
    let mut md = String::new();
    let _ = writeln!(md, "# Reconstruction of {title} from {}\n", ev.name);
    let stop = match &rec.convergence {
        Convergence::Converged { iterations } => format!("converged in {iterations} Levenberg–Marquardt iterations"),
        Convergence::MaxIterations { last_decrease } => {
            format!("**not converged**: stopped at the iteration budget with the cost still falling by {last_decrease:.1e} per step — the values below are where it stopped, not a calibration")
        }
        Convergence::Stalled { iterations, predicted_decrease } => {
            format!("**not converged**: stalled after {iterations} Levenberg–Marquardt iterations — no step lowered the cost although the local model predicts a decrease of {predicted_decrease:.1} (the cost is not smooth here: a mode pairing, mode classification or service penalty switches) — the values below are where it stuck, not a calibration")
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
    md_evidence(&mut md, rec, ev);
    md_tensions(&mut md, rec);
    md_service(&mut md, rec, opt_train);
    md_validation(&mut md, rec);
    md_parameters(&mut md, rec);
    md
}

/// The staged reconstruction as Markdown: the stages, then [`markdown`] of the final fit.
pub fn markdown_staged(st: &Staged, ev: &Evidence, title: &str, seconds: f64, train: Option<&str>) -> String {
    use std::fmt::Write;
    let mut md = markdown(&st.result, ev, title, seconds, train);
    let mut t = String::from("\n## Stages\n\nThe base parameters first, then effects one at a time, each screened with its own parameters and kept when the score `χ²/s² + penalty + Σz² + k ln ν` (s² the Birge ratio of the fit of every parameter at once: the misfit floor, so that a misfit larger than the stated uncertainties does not make every extra parameter look significant) falls by more than ");
    let _ = write!(
        t,
        "{}:\n\n| stage | parameters | score | candidates (score after screening) |\n|---|---|---|---|\n",
        crate::explain::MIN_GAIN
    );
    for (k, s) in st.stages.iter().enumerate() {
        let what = match (&s.added, k) {
            (_, 0) => "base".to_string(),
            (Some(e), _) => format!("+ {e}"),
            (None, _) => "stop: no candidate gains enough".to_string(),
        };
        let c: Vec<String> = s.candidates.iter().map(|(e, v)| format!("{e} {v:.1}")).collect();
        let _ = writeln!(t, "| {what} | {} | {:.1} | {} |", s.k, s.score, if c.is_empty() { "—".into() } else { c.join(", ") });
    }
    if !st.not_added.is_empty() {
        let _ = writeln!(t, "\nNot added (the evidence does not support them): {}.", st.not_added.join(", "));
    }
    // after the first section (title and fit line)
    let cut = md.find("\n## ").unwrap_or(md.len());
    md.insert_str(cut, &t);
    md
}

/// The evidence tables of [`markdown`].
fn md_evidence(md: &mut String, rec: &Reconstruction, ev: &Evidence) {
    use std::fmt::Write;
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
}

/// The tensions of [`markdown`].
fn md_tensions(md: &mut String, rec: &Reconstruction) {
    use std::fmt::Write;
    if rec.tensions.is_empty() {
        return;
    }
    let _ = writeln!(md, "\n## Tensions: what bringing an item within its uncertainty would cost the rest\n\nFor each item outside ±1 σ: the fit's local linear model asked to bring it to ±1 σ with every parameter free (`vbi_update::tension`). *Cost to the rest* is the rise of everything else's χ² (evidence, service penalty, priors); where it exceeds the item's own gain, the evidence pulls against the item under this model's form. Linear: members below the service penalty's onset that the step would load are not seen.\n\n| item | residual (σ) | leverage | item's gain | cost to the rest | who gives (Δχ²) | what moves (prior σ) |\n|---|---|---|---|---|---|---|");
    for t in &rec.tensions {
        if t.cost.is_infinite() {
            let _ = writeln!(
                md,
                "| {} | {:+.2} | 0 | — | ∞ | no parameter moves it (none sees it, or those that do are at their bounds) | — |",
                t.item, t.residual
            );
            continue;
        }
        let gives: Vec<String> = t.gives.iter().filter(|g| g.1 > 0.05).map(|(g, v)| format!("{g} {v:+.1}")).collect();
        let moves: Vec<String> = t.moves.iter().map(|(p, v)| format!("{p} {v:+.2}")).collect();
        let _ = writeln!(
            md,
            "| {} | {:+.2} | {:.2} | {:.1} | {:.1} | {} | {} |",
            t.item,
            t.residual,
            t.leverage,
            t.gain,
            t.cost,
            gives.join(", "),
            moves.join(", ")
        );
    }
}

/// The service check of [`markdown`].
fn md_service(md: &mut String, rec: &Reconstruction, opt_train: Option<&str>) {
    use std::fmt::Write;
    if !rec.after.service.is_empty() {
        let train = opt_train.unwrap_or("the check's train");
        let _ = writeln!(md, "\n## Service check\n\nEvery member under dead load plus {train}, moved along the bridge (static, unfactored; yield at f_y, flexural buckling on curve c with the member's length; `vbi_frame::design`). Penalty Σ {:.2} → {:.2}. Largest utilisation per section:\n", rec.service_penalty.0, rec.service_penalty.1);
        let _ = writeln!(md, "| section | before: utilisation (member, governing) | after: utilisation (member, governing) | after: largest stress (MPa), compression (kN), N_b,Rd (kN) |\n|---|---|---|---|");
        let worst = |p: &Prediction, sec: &str| {
            p.service.iter().filter(|c| c.section == sec).max_by(|a, b| a.utilisation.total_cmp(&b.utilisation)).cloned()
        };
        let mut secs: Vec<String> = rec.after.service.iter().map(|c| c.section.clone()).collect();
        secs.dedup();
        let mut seen = std::collections::BTreeSet::new();
        for sec in secs.into_iter().filter(|s| seen.insert(s.clone())) {
            let (Some(b), Some(a)) = (worst(&rec.before, &sec), worst(&rec.after, &sec)) else { continue };
            let _ = writeln!(
                md,
                "| {sec} | {:.2} ({}, {:?}) | {}{:.2} ({}, {:?}) | {:.0}, {:.0}, {:.0} |",
                b.utilisation,
                b.member,
                b.governing,
                if a.utilisation > 1.0 { "**fails** " } else { "" },
                a.utilisation,
                a.member,
                a.governing,
                a.stress / 1e6,
                a.compression / 1e3,
                a.resistance / 1e3
            );
        }
    }
}

/// The held-out stresses of [`markdown`].
fn md_validation(md: &mut String, rec: &Reconstruction) {
    use std::fmt::Write;
    if !rec.validation.is_empty() {
        let _ = writeln!(md, "\n## Validation: peak stresses held out of the fit\n\nLive load only, moving axle loads at the train's catalogue speed, direct FE time integration of the whole frame (`vbi_frame::stress::moving_load_extremes`); the largest stress of the item's sign over the check member's points. The items are another model's (the seed's VBI analysis with its vehicles), not measurements.\n");
        let _ = writeln!(md, "| check member | train | the item (MPa) | before (MPa) | after (MPa) | after / item | after: range (MPa) |\n|---|---|---|---|---|---|---|");
        for v in &rec.validation {
            let _ = writeln!(
                md,
                "| {} | {} | {:.0} | {:.1} | {:.1} | {:.2} | {:.1} … {:+.1} |",
                v.check,
                v.train,
                v.item / 1e6,
                v.before / 1e6,
                v.after / 1e6,
                v.after / v.item,
                v.after_range.0 / 1e6,
                v.after_range.1 / 1e6
            );
        }
    }
}

/// The parameters and identifiability of [`markdown`].
fn md_parameters(md: &mut String, rec: &Reconstruction) {
    use std::fmt::Write;
    let _ = writeln!(md, "\n## Parameters and identifiability\n\nσ_post/σ_prior from the Laplace approximation at the optimum, the evidence's information divided by the Birge ratio χ²/ν = {:.1} (the residual is larger than the stated uncertainties: the model's own error): below 0.5 the evidence fixes the parameter, above 0.9 the value is still the prior's.\n", rec.birge);
    let _ = writeln!(md, "| parameter | prior | fitted | ± one posterior σ | σ_post/σ_prior | verdict |\n|---|---|---|---|---|---|");
    for ((p, x), id) in rec.params.iter().zip(&rec.x).zip(&rec.identifiability.params) {
        let sp = id.ratio * p.sigma;
        let (prior, fitted, band) = if p.is_factor() {
            (format!("× 1, ln σ {:.3}", p.sigma), format!("× {:.3}", x.exp()), format!("× {:.2} … {:.2}", (x - sp).exp(), (x + sp).exp()))
        } else {
            (format!("{:.0} ± {:.0}", p.mean, p.sigma), format!("{x:.1}"), format!("{:.1} … {:.1}", x - sp, x + sp))
        };
        let _ = writeln!(md, "| {} | {prior} | {fitted} | {band} | {:.2} | {} |", p.label(), id.ratio, id.verdict);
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
}
