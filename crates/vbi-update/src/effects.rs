//! The effects library: each candidate effect the declared model may lack is a parameterised change
//! of the model ([`Effect`]). Adding a new effect is one new type behind this one trait, and one
//! line in [`library`].
//!
//! Parameters are physical (with units) and bounded; stiffness-like parameters that span decades
//! are searched in log10. Signatures (REFERENCE §7): added mass lowers every frequency by about the
//! same ratio and leaves the shapes; a rotational spring at the supports raises the higher modes
//! less than the first (f₂/f₁ falls from 4 towards 2.76); a soft support makes the shapes
//! asymmetric and lowers mostly the low modes; a local stiffness loss shifts the modes unevenly, in
//! a pattern that points at the place; a global stiffness factor scales every frequency by the
//! same ratio (like mass, with the opposite sign) — mass and stiffness factors are indistinguishable
//! from frequencies and shapes alone, which the explain loop reports.
use crate::state::ModelState;
use vbi_fe::beam::{PointMass, SupportKind};

/// One parameter of an effect.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Param {
    /// Name.
    pub name: std::borrow::Cow<'static, str>,
    /// Unit of the value the optimiser searches (e.g. "log10(kr·L/EI)").
    pub unit: &'static str,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// A candidate effect.
pub trait Effect: Send + Sync {
    /// Name (unique in the library, e.g. `rotational-spring-left`).
    fn name(&self) -> String;
    /// The parameters, in the order `apply` reads them.
    fn parameters(&self) -> Vec<Param>;
    /// Change the model.
    fn apply(&self, p: &[f64], m: &mut ModelState);
    /// What the effect does, with its values, for the report.
    fn describe(&self, p: &[f64]) -> String;
    /// Whether modal data can see it (a track irregularity cannot).
    fn structural(&self) -> bool {
        true
    }
    /// Whether it is a rail irregularity (the track scan of passage residuals informs it).
    fn track(&self) -> bool {
        false
    }
    /// A version narrowed by what the diagnosis found (e.g. the wavelength of a residual fixed in
    /// wavelength across speeds), or `None` to use this one as it is.
    fn with_hints(&self, _hints: &Hints) -> Option<Box<dyn Effect>> {
        None
    }
    /// Where a local fit of this effect starts, when the effect has a declared value inside its
    /// bounds (a frame's `vary` parameters: the file's values, near which the evidence put the
    /// model): the loop then screens it by a Nelder–Mead refinement from there instead of a
    /// global search of its bounds (`crate::explain`, *screening*). `None`: search globally.
    fn start(&self) -> Option<Vec<f64>> {
        None
    }
    /// Whether it applies to a 2D beam model.
    fn on_beam(&self) -> bool {
        true
    }
    /// Whether it applies to a bridge given by its modes, a frame (`crate::frame_passage`) or a
    /// modal model file (`crate::modal_file`): the rail profile, the damping and the vehicles'
    /// suspensions do; the beam's structural effects do not.
    fn on_frame(&self) -> bool {
        false
    }
    /// Why fitted values `p` lie outside what this effect plausibly is on a declared model (a
    /// finding to question, not a fit), or `None` (the plausible ranges are in
    /// `docs/measured-data.md`).
    fn implausible(&self, _p: &[f64]) -> Option<String> {
        None
    }
}

/// A global stiffness or mass change beyond this fraction of the declared model's is a finding
/// to question: a declared model is built from drawings whose sections and densities are known
/// much better than that.
pub const PLAUSIBLE_GLOBAL: f64 = 0.3;

/// A local stiffness loss beyond this fraction is damage to inspect for, not a fit.
pub const PLAUSIBLE_LOCAL_LOSS: f64 = 0.5;

/// A point mass beyond this fraction of the span's mass is a finding to question.
pub const PLAUSIBLE_POINT_MASS: f64 = 0.2;

/// Modal damping ratios of steel railway bridges lie within this range (EN 1991-2 §6.4.6.3.1
/// gives 0.5 % to 2 % as lower bounds by span; measured ones rarely exceed 5 %).
pub const PLAUSIBLE_DAMPING: (f64, f64) = (0.003, 0.05);

/// A suspension's stiffness or damping beyond this factor of the data's (either way) is a finding
/// to question (log10 of the factor).
pub const PLAUSIBLE_SUSPENSION_LOG10: f64 = 0.3;

/// What the diagnosis of a residual found, for effects to narrow their search.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Hints {
    /// The wavelength (m) of a residual peak fixed in wavelength across speeds.
    pub wavelength: Option<f64>,
    /// The track scan's best periodic joints: spacing and first joint (m).
    pub joints: Option<(f64, f64)>,
    /// The track scan's best single dip: where it starts (m).
    pub dip: Option<f64>,
    /// The scan's resolution: grid step and length of the scanned stretch (m).
    pub resolution: Option<(f64, f64)>,
    /// The span (m), to turn positions into the `x/L` of a parameter.
    pub span: Option<f64>,
}

/// Which end of the span.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// x = 0.
    Left,
    /// x = L.
    Right,
    /// Both, with one value.
    Both,
}

impl End {
    fn tag(self) -> &'static str {
        match self {
            End::Left => "left",
            End::Right => "right",
            End::Both => "both",
        }
    }
    fn nodes(self, n_elements: usize) -> Vec<usize> {
        match self {
            End::Left => vec![0],
            End::Right => vec![n_elements],
            End::Both => vec![0, n_elements],
        }
    }
}

/// Uniform non-structural mass: `m → m (1 + a)`.
#[derive(Debug, Clone, Copy)]
pub struct AddedMass;

impl Effect for AddedMass {
    fn name(&self) -> String {
        "added-mass".into()
    }
    fn parameters(&self) -> Vec<Param> {
        vec![Param { name: "ratio".into(), unit: "Δm/m", lo: -0.3, hi: 1.5 }]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        for e in &mut m.beam.elements {
            e.mass_per_length *= 1.0 + p[0];
        }
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("uniform added mass {:+.1} % of the structural mass", 100.0 * p[0])
    }
    fn implausible(&self, p: &[f64]) -> Option<String> {
        (p[0].abs() > PLAUSIBLE_GLOBAL).then(|| {
            format!(
                "a uniform mass change of {:+.0} % is beyond the ±{:.0} % a declared model's mass is plausibly off",
                100.0 * p[0],
                100.0 * PLAUSIBLE_GLOBAL
            )
        })
    }
}

/// Global bending stiffness factor: `EI → EI (1 + a)`.
#[derive(Debug, Clone, Copy)]
pub struct GlobalStiffness;

impl Effect for GlobalStiffness {
    fn name(&self) -> String {
        "global-stiffness".into()
    }
    fn parameters(&self) -> Vec<Param> {
        vec![Param { name: "ratio".into(), unit: "ΔEI/EI", lo: -0.5, hi: 0.5 }]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        for e in &mut m.beam.elements {
            e.ei *= 1.0 + p[0];
        }
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("global bending stiffness {:+.1} %", 100.0 * p[0])
    }
    fn implausible(&self, p: &[f64]) -> Option<String> {
        (p[0].abs() > PLAUSIBLE_GLOBAL).then(|| {
            format!(
                "a global stiffness change of {:+.0} % is beyond the ±{:.0} % a declared model's stiffness is plausibly off",
                100.0 * p[0],
                100.0 * PLAUSIBLE_GLOBAL
            )
        })
    }
}

/// A rotational spring at a support (partial fixity), `kr = 10^p · EI/L`.
#[derive(Debug, Clone, Copy)]
pub struct RotationalSpring(pub End);

impl Effect for RotationalSpring {
    fn name(&self) -> String {
        format!("rotational-spring-{}", self.0.tag())
    }
    fn parameters(&self) -> Vec<Param> {
        vec![Param { name: "log10_kr".into(), unit: "log10(kr·L/EI)", lo: -1.0, hi: 3.0 }]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        let kr = 10f64.powf(p[0]) * m.ei0 / m.span;
        spring_at(m, self.0, f64::NAN, kr);
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("rotational spring at the {} support{}, kr = 10^{:.2} EI/L", self.0.tag(), if self.0 == End::Both { "s" } else { "" }, p[0])
    }
}

/// A soft (settling) support: a vertical spring `kv = 10^p · EI/L³` instead of a rigid one.
#[derive(Debug, Clone, Copy)]
pub struct SoftSupport(pub End);

impl Effect for SoftSupport {
    fn name(&self) -> String {
        format!("soft-support-{}", self.0.tag())
    }
    fn parameters(&self) -> Vec<Param> {
        vec![Param { name: "log10_kv".into(), unit: "log10(kv·L³/EI)", lo: 0.5, hi: 4.0 }]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        let kv = 10f64.powf(p[0]) * m.ei0 / m.span.powi(3);
        spring_at(m, self.0, kv, f64::NAN);
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("soft {} support, kv = 10^{:.2} EI/L³", self.0.tag(), p[0])
    }
}

/// Replace the supports at `end` by springs: `kv` (NaN = keep rigid) and `kr` (added to any).
fn spring_at(m: &mut ModelState, end: End, kv: f64, kr: f64) {
    let ne = m.beam.elements.len();
    for node in end.nodes(ne) {
        for s in m.beam.supports.iter_mut().filter(|s| s.node == node) {
            let (kv0, kr0) = match s.kind {
                SupportKind::Spring { kv, kr } => (kv, kr),
                SupportKind::Clamped => (f64::INFINITY, f64::INFINITY),
                _ => (f64::INFINITY, 0.0),
            };
            let kv1 = if kv.is_nan() { kv0 } else { kv };
            let kr1 = if kr.is_nan() { kr0 } else { kr0 + kr };
            // a rigid direction is a very stiff spring: 1e6 × the beam's own stiffness scale
            let rigid = 1e6 * m.ei0 / m.span.powi(3);
            let rigid_r = 1e6 * m.ei0 / m.span;
            s.kind = SupportKind::Spring { kv: if kv1.is_finite() { kv1 } else { rigid }, kr: if kr1.is_finite() { kr1 } else { rigid_r } };
        }
    }
}

/// Local loss of bending stiffness over a tenth of the span centred at `x/L`.
#[derive(Debug, Clone, Copy)]
pub struct LocalStiffnessLoss;

/// Width of the region of [`LocalStiffnessLoss`] as a fraction of the span.
pub const LOSS_WIDTH: f64 = 0.1;

impl Effect for LocalStiffnessLoss {
    fn name(&self) -> String {
        "local-stiffness-loss".into()
    }
    fn parameters(&self) -> Vec<Param> {
        vec![Param { name: "x".into(), unit: "x/L", lo: 0.05, hi: 0.95 }, Param { name: "loss".into(), unit: "ΔEI/EI", lo: 0.0, hi: 0.8 }]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        let (c, half) = (p[0] * m.span, 0.5 * LOSS_WIDTH * m.span);
        let mut x = 0.0;
        for e in &mut m.beam.elements {
            // the overlap of the element with the region scales its EI (smoothly in x)
            let (a, b) = (x, x + e.length);
            let overlap = (b.min(c + half) - a.max(c - half)).max(0.0) / e.length;
            e.ei *= 1.0 - p[1] * overlap;
            x = b;
        }
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("bending stiffness {:.0} % lower over {:.0} % of the span around x = {:.2} L", 100.0 * p[1], 100.0 * LOSS_WIDTH, p[0])
    }
    fn implausible(&self, p: &[f64]) -> Option<String> {
        (p[1] > PLAUSIBLE_LOCAL_LOSS).then(|| {
            format!(
                "a local loss of {:.0} % of the stiffness (more than {:.0} %) is damage to inspect for on site, not a fit to accept",
                100.0 * p[1],
                100.0 * PLAUSIBLE_LOCAL_LOSS
            )
        })
    }
}

/// A point mass at `x/L` (a fraction of the structural mass).
#[derive(Debug, Clone, Copy)]
pub struct PointMassAt;

impl Effect for PointMassAt {
    fn name(&self) -> String {
        "point-mass".into()
    }
    fn parameters(&self) -> Vec<Param> {
        vec![Param { name: "x".into(), unit: "x/L", lo: 0.05, hi: 0.95 }, Param { name: "mass".into(), unit: "M/(m L)", lo: 0.0, hi: 0.5 }]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        let ne = m.beam.elements.len();
        let node = ((p[0] * ne as f64).round() as usize).clamp(1, ne - 1);
        m.beam.point_masses.push(PointMass { node, mass: p[1] * m.m0 * m.span, rotary_inertia: 0.0 });
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("point mass of {:.1} % of the span's mass at x = {:.2} L", 100.0 * p[1], p[0])
    }
    fn implausible(&self, p: &[f64]) -> Option<String> {
        (p[1] > PLAUSIBLE_POINT_MASS).then(|| {
            format!(
                "a point mass of {:.0} % of the span's mass (more than {:.0} %) is a finding to question",
                100.0 * p[1],
                100.0 * PLAUSIBLE_POINT_MASS
            )
        })
    }
}

/// Width of each dip of [`DippedJoints`] and [`LocalDip`] (m), shaped `depth sin⁴(πs/width)`
/// (`vbi_core::track::Profile::SmoothDip`: continuous curvature, so that the fit's χ² moves
/// smoothly with the dips' positions; a joint's kink is represented by a smooth dip of its depth).
pub const DIP_WIDTH: f64 = 1.5;

/// Periodic dipped rail joints (a track irregularity): spacing, depth and the position of the
/// first joint as a fraction of the spacing. Invisible to modal data; in passages its signature is
/// a residual fixed in wavelength (the spacing) across speeds.
#[derive(Debug, Clone, Copy)]
pub struct DippedJoints {
    /// Bounds of the spacing (m).
    pub spacing: (f64, f64),
    /// Bounds of the phase (first joint / spacing).
    pub phase: (f64, f64),
}

impl Default for DippedJoints {
    fn default() -> Self {
        Self { spacing: (4.0, 30.0), phase: (0.0, 1.0) }
    }
}

fn add_profile(m: &mut ModelState, p: vbi_core::track::Profile) {
    let old = std::mem::replace(&mut m.profile, vbi_core::track::Profile::None);
    m.profile = match old {
        vbi_core::track::Profile::None => p,
        other => vbi_core::track::Profile::Sum(vec![other, p]),
    };
}

impl Effect for DippedJoints {
    fn on_frame(&self) -> bool {
        true
    }
    fn name(&self) -> String {
        "dipped-joints".into()
    }
    fn parameters(&self) -> Vec<Param> {
        vec![
            Param { name: "spacing".into(), unit: "m", lo: self.spacing.0, hi: self.spacing.1 },
            Param { name: "depth".into(), unit: "m", lo: 0.0, hi: 4e-3 },
            Param { name: "phase".into(), unit: "first joint / spacing", lo: self.phase.0, hi: self.phase.1 },
        ]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        add_profile(m, vbi_core::track::Profile::SmoothDips { first: p[2] * p[0], spacing: p[0], depth: p[1], width: DIP_WIDTH });
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("dipped rail joints every {:.2} m, {:.2} mm deep (first at {:.2} m)", p[0], 1e3 * p[1], p[2] * p[0])
    }
    fn structural(&self) -> bool {
        false
    }
    fn track(&self) -> bool {
        true
    }
    /// The track scan's joints (within the declared bounds): spacing within two of the scan's
    /// spacing steps, the first joint within two grid steps; else a residual fixed in
    /// wavelength: λ is the pattern's fundamental or one of its harmonics (spacing/k).
    fn with_hints(&self, hints: &Hints) -> Option<Box<dyn Effect>> {
        if let (Some((s, f)), Some((h, stretch))) = (hints.joints, hints.resolution) {
            if (self.spacing.0..=self.spacing.1).contains(&s) {
                let ds = 2.0 * s * h / stretch;
                let spacing = ((s - ds).max(self.spacing.0), (s + ds).min(self.spacing.1));
                let phase = (((f - 2.0 * h) / spacing.1).max(0.0), ((f + 2.0 * h) / spacing.0).min(1.0));
                return Some(Box::new(DippedJoints { spacing, phase }));
            }
        }
        hints.wavelength.map(|l| Box::new(DippedJoints { spacing: (0.9 * l, (4.1 * l).min(60.0)), phase: self.phase }) as Box<dyn Effect>)
    }
}

/// One local dip of the rail (a track irregularity) centred at `x/L`.
#[derive(Debug, Clone, Copy)]
pub struct LocalDip {
    /// Bounds of its centre (x/L).
    pub x: (f64, f64),
}

impl Default for LocalDip {
    fn default() -> Self {
        Self { x: (0.0, 1.0) }
    }
}

impl Effect for LocalDip {
    fn on_frame(&self) -> bool {
        true
    }
    fn name(&self) -> String {
        "local-dip".into()
    }
    fn parameters(&self) -> Vec<Param> {
        vec![
            Param { name: "x".into(), unit: "x/L", lo: self.x.0, hi: self.x.1 },
            Param { name: "depth".into(), unit: "m", lo: 0.0, hi: 5e-3 },
        ]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        add_profile(m, vbi_core::track::Profile::SmoothDip { at: p[0] * m.span - 0.5 * DIP_WIDTH, depth: p[1], width: DIP_WIDTH });
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("a local rail dip {:.2} mm deep at x = {:.3} L", 1e3 * p[1], p[0])
    }
    fn structural(&self) -> bool {
        false
    }
    fn track(&self) -> bool {
        true
    }
    /// The track scan's single dip: its centre within two grid steps.
    fn with_hints(&self, hints: &Hints) -> Option<Box<dyn Effect>> {
        let (at, (h, _)) = (hints.dip?, hints.resolution?);
        let span = hints.span?;
        let c = (at + 0.5 * DIP_WIDTH) / span;
        let x = ((c - 2.0 * h / span).max(self.x.0), (c + 2.0 * h / span).min(self.x.1));
        (x.0 < x.1).then(|| Box::new(LocalDip { x }) as Box<dyn Effect>)
    }
}

/// The bridge's modal damping ratio differs from the declared one (one ratio for every mode).
/// Invisible to frequencies and shapes; in passages it sets the resonant build-up and the free
/// decay after the train has left.
#[derive(Debug, Clone, Copy)]
pub struct BridgeDamping;

impl Effect for BridgeDamping {
    fn on_frame(&self) -> bool {
        true
    }
    fn name(&self) -> String {
        "bridge-damping".into()
    }
    fn parameters(&self) -> Vec<Param> {
        vec![Param { name: "ratio".into(), unit: "ζ", lo: 0.001, hi: 0.1 }]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        m.damping = p[0];
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("modal damping ratio {:.2} % (the declared kind's ratio: every mode's ratio scaled alike)", 100.0 * p[0])
    }
    fn implausible(&self, p: &[f64]) -> Option<String> {
        let (lo, hi) = PLAUSIBLE_DAMPING;
        (!(lo..=hi).contains(&p[0])).then(|| {
            format!(
                "a damping ratio of {:.2} % is outside the {:.1}–{:.0} % steel railway bridges show",
                100.0 * p[0],
                100.0 * lo,
                100.0 * hi
            )
        })
    }
    fn structural(&self) -> bool {
        false
    }
}

/// The bridge's damping is a Rayleigh curve `ζ(ω) = a₀/2ω + a₁ω/2` other than the declared one:
/// two parameters, the ratios at two anchors — the declared spec's (`modes` or `frequencies_hz`),
/// else modes 1 and 3 (2 when only two are kept). Any two anchors parametrise the same family of
/// curves, so the anchors change the parameters' meaning, not what the effect can fit.
#[derive(Debug, Clone, Copy)]
pub struct BridgeRayleigh;

impl BridgeRayleigh {
    fn anchors(m: &ModelState) -> vbi_fe::modal::RayleighAnchors {
        use vbi_fe::modal::RayleighAnchors;
        match (m.damping_spec.modes, m.damping_spec.frequencies_hz) {
            (Some([i, j]), _) => RayleighAnchors::Modes(i, j),
            (None, Some([a, b])) => RayleighAnchors::Hz(a, b),
            (None, None) => RayleighAnchors::Modes(1, m.modes.clamp(2, 3)),
        }
    }
}

impl Effect for BridgeRayleigh {
    fn on_frame(&self) -> bool {
        true
    }
    fn name(&self) -> String {
        "bridge-rayleigh".into()
    }
    fn parameters(&self) -> Vec<Param> {
        vec![
            Param { name: "ratio_1".into(), unit: "ζ at the first anchor", lo: 0.002, hi: 0.08 },
            Param { name: "ratio_2".into(), unit: "ζ at the second anchor", lo: 0.002, hi: 0.08 },
        ]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        m.damping_pair = Some((Self::anchors(m), p[0], p[1]));
    }
    fn describe(&self, p: &[f64]) -> String {
        format!(
            "Rayleigh damping through {:.2} % and {:.2} % at its two anchors (the declared ones, else modes 1 and 3)",
            100.0 * p[0],
            100.0 * p[1]
        )
    }
    fn implausible(&self, p: &[f64]) -> Option<String> {
        let (lo, hi) = PLAUSIBLE_DAMPING;
        p.iter().find(|z| !(lo..=hi).contains(*z)).map(|z| {
            format!("a damping ratio of {:.2} % is outside the {:.1}–{:.0} % steel railway bridges show", 100.0 * z, 100.0 * lo, 100.0 * hi)
        })
    }
    fn structural(&self) -> bool {
        false
    }
}

/// The vehicles' suspensions differ from the data: stiffness (primary and secondary) scaled by
/// `10^a`, damping by `10^b`. Invisible to modal data; in passages it moves the vehicles' bounce
/// frequencies and so the dynamic part of the contact forces.
#[derive(Debug, Clone, Copy)]
pub struct SuspensionScale;

impl Effect for SuspensionScale {
    fn on_frame(&self) -> bool {
        true
    }
    fn name(&self) -> String {
        "suspension-scale".into()
    }
    fn parameters(&self) -> Vec<Param> {
        vec![
            Param { name: "stiffness".into(), unit: "log10(k/k_data)", lo: -0.7, hi: 0.7 },
            Param { name: "damping".into(), unit: "log10(c/c_data)", lo: -1.0, hi: 1.0 },
        ]
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        m.suspension = (m.suspension.0 * 10f64.powf(p[0]), m.suspension.1 * 10f64.powf(p[1]));
    }
    fn describe(&self, p: &[f64]) -> String {
        format!("vehicle suspensions: stiffness × {:.3}, damping × {:.3}", 10f64.powf(p[0]), 10f64.powf(p[1]))
    }
    fn implausible(&self, p: &[f64]) -> Option<String> {
        let f = PLAUSIBLE_SUSPENSION_LOG10;
        (p.iter().any(|v| v.abs() > f)).then(|| {
            format!(
                "suspension factors ×{:.2} (stiffness) and ×{:.2} (damping) go beyond a factor {:.1} of the vehicle data either way",
                10f64.powf(p[0]),
                10f64.powf(p[1]),
                10f64.powf(f)
            )
        })
    }
    fn structural(&self) -> bool {
        false
    }
}

/// The effects the explain loop tries, by default.
pub fn library() -> Vec<Box<dyn Effect>> {
    vec![
        Box::new(AddedMass),
        Box::new(GlobalStiffness),
        Box::new(RotationalSpring(End::Both)),
        Box::new(RotationalSpring(End::Left)),
        Box::new(RotationalSpring(End::Right)),
        Box::new(SoftSupport(End::Left)),
        Box::new(SoftSupport(End::Right)),
        Box::new(LocalStiffnessLoss),
        Box::new(PointMassAt),
        Box::new(DippedJoints::default()),
        Box::new(LocalDip::default()),
        Box::new(BridgeDamping),
        Box::new(BridgeRayleigh),
        Box::new(SuspensionScale),
    ]
}

/// An effect of the library by name.
pub fn by_name(name: &str) -> crate::Result<Box<dyn Effect>> {
    let lib = library();
    let known = lib.iter().map(|e| e.name()).collect::<Vec<_>>().join(", ");
    lib.into_iter().find(|e| e.name() == name).ok_or(crate::UpdateError::UnknownEffect { name: name.into(), known })
}
