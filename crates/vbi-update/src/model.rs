//! The parameterised model: a declared 2D beam bridge (a [`BeamSpec`]) with effects applied, and
//! its predictions at the sensors — modes (frequencies, shapes) and their residuals against
//! measured modal data.
//!
//! ## Residuals (what is minimised and what "the noise level" means)
//! For each measured mode i, paired one-to-one with a model mode by MAC ([`crate::compare`]):
//! * frequency: `(f_num − f_exp)/σ_f`, with `σ_f` from the data or, if not given, 0.5 % of f;
//! * shape: the model shape at the vertical sensors scaled to the measured one by least squares
//!   (`α = φ_numᵀφ_exp / φ_numᵀφ_num`), then `(α φ_num − φ_exp)/σ_φ` per sensor, with `σ_φ` from
//!   the data or 2 % of the mode's largest component.
//!
//! `χ² = Σ r²` over all of them. A model that differs from the truth only by measurement noise has
//! `χ² ≈ ν` (the number of residuals) — this is the noise level the explain loop stops at.
use crate::compare::{pair_modes, Pair};
use crate::effects::Effect;
use crate::error::{Result, UpdateError};
use crate::measured::{Direction, ModalData};
use vbi_fe::modal::ModalModel;
use vbi_fe::spec::BeamSpec;

/// Default frequency uncertainty when the data give none (fraction of f).
pub const DEFAULT_SIGMA_F: f64 = 0.005;
/// Default shape uncertainty when the data give none (fraction of the mode's largest component).
pub const DEFAULT_SIGMA_PHI: f64 = 0.02;
/// Extra model modes computed beyond the measured ones (for the pairing).
const EXTRA_MODES: usize = 3;

pub use crate::state::ModelState;

/// A declared model and the effects added to it, with their parameter values.
pub struct BeamWithEffects<'a> {
    /// The declared bridge.
    pub base: BeamSpec,
    /// The effects, each with its slice of the parameter vector.
    pub effects: Vec<&'a dyn Effect>,
    /// The declared frame, when the bridge is one (`crate::frame_passage`; passages only): `base`
    /// is then a placeholder beam of the track's length carrying the declared damping.
    pub frame: Option<std::sync::Arc<dyn crate::state::ModalSource>>,
}

/// Model modes at the sensors.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// Frequencies (Hz).
    pub frequency_hz: Vec<f64>,
    /// `shapes[mode]` at the vertical sensors.
    pub shapes: Vec<Vec<f64>>,
    /// Deflections of the data's static load tests (m).
    pub statics: Vec<f64>,
}

/// Default uncertainty of a static deflection when the data give none (fraction of it).
pub const DEFAULT_SIGMA_STATIC: f64 = 0.02;

/// Static deflection at `x` under a load `load` at `x_load` (K u = f on the FE beam).
pub fn static_deflection(st: &ModelState, x_load: f64, load: f64, x: f64) -> Result<f64> {
    let asm = st.beam.assemble()?;
    let n = asm.n_dof();
    let mut f = faer::Mat::<f64>::zeros(n, 1);
    for (i, w) in asm.load_vector(x_load) {
        f[(i, 0)] += w * load;
    }
    let lu = asm.k.partial_piv_lu();
    let u = faer::linalg::solvers::Solve::solve(&lu, &f);
    Ok(asm.load_vector(x).iter().map(|&(i, w)| w * u[(i, 0)]).sum())
}

impl<'a> BeamWithEffects<'a> {
    /// The declared beam, without effects.
    pub fn declared(base: &BeamSpec) -> Self {
        Self { base: base.clone(), effects: vec![], frame: None }
    }

    /// The same declared bridge (beam or frame) with other effects.
    pub fn with_effects<'b>(&self, effects: Vec<&'b dyn Effect>) -> BeamWithEffects<'b> {
        BeamWithEffects { base: self.base.clone(), effects, frame: self.frame.clone() }
    }

    /// Number of parameters of all effects.
    pub fn n_params(&self) -> usize {
        self.effects.iter().map(|e| e.parameters().len()).sum()
    }

    /// Bounds of all parameters.
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let ps: Vec<_> = self.effects.iter().flat_map(|e| e.parameters()).collect();
        (ps.iter().map(|p| p.lo).collect(), ps.iter().map(|p| p.hi).collect())
    }

    /// The model state with the effects applied at `p`.
    pub fn state(&self, p: &[f64]) -> Result<ModelState> {
        let mut m = ModelState {
            beam: self.base.beam()?,
            ei0: self.base.ei,
            m0: self.base.mass_per_length,
            span: self.base.span,
            profile: vbi_core::track::Profile::None,
            damping: self.base.damping.ratio,
            damping_spec: self.base.damping.clone(),
            damping_pair: None,
            modes: self.base.modes,
            suspension: (1.0, 1.0),
            frame: self.frame.clone(),
            frame_x: Vec::new(),
        };
        let mut k = 0;
        for e in &self.effects {
            let n = e.parameters().len();
            e.apply(&p[k..k + n], &mut m);
            k += n;
        }
        Ok(m)
    }

    /// The modal model (n modes) at `p`.
    pub fn modal(&self, p: &[f64], n_modes: usize) -> Result<ModalModel> {
        let st = self.state(p)?;
        Ok(ModalModel::from_beam("updated", &st.beam, n_modes, &st.modal_damping()?)?)
    }

    /// Modes at the vertical sensors of `data`.
    pub fn predict(&self, p: &[f64], data: &ModalData) -> Result<Prediction> {
        let n = data.n_modes() + EXTRA_MODES;
        let mm = self.modal(p, n.min(2 * self.base.elements))?;
        let xs: Vec<f64> = data.sensors.iter().filter(|s| s.direction == Direction::Vertical).map(|s| s.x).collect();
        let mut shapes = vec![vec![0.0; xs.len()]; mm.n_modes()];
        let mut phi = vec![0.0; mm.n_modes()];
        for (s, &x) in xs.iter().enumerate() {
            mm.shape_at(x, &mut phi);
            for j in 0..mm.n_modes() {
                shapes[j][s] = phi[j];
            }
        }
        let statics = if data.statics.is_empty() {
            vec![]
        } else {
            let st = self.state(p)?;
            data.statics.iter().map(|t| static_deflection(&st, t.x_load, t.load, t.x)).collect::<Result<Vec<_>>>()?
        };
        Ok(Prediction { frequency_hz: mm.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect(), shapes, statics })
    }
}

/// The measured modes' vertical shapes (`[mode][sensor]`) and their uncertainties.
pub fn measured_shapes(data: &ModalData) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let n = data.n_modes();
    let idx: Vec<usize> = (0..data.sensors.len()).filter(|&s| data.sensors[s].direction == Direction::Vertical).collect();
    let shapes: Vec<Vec<f64>> = (0..n).map(|k| idx.iter().map(|&s| data.shapes[s][k]).collect()).collect();
    let sig = (0..n)
        .map(|k| {
            let peak = shapes[k].iter().fold(0.0f64, |a, v| a.max(v.abs())).max(f64::MIN_POSITIVE);
            idx.iter().map(|&s| data.shape_sigma.as_ref().map(|ss| ss[s][k]).unwrap_or(DEFAULT_SIGMA_PHI * peak)).collect()
        })
        .collect();
    (shapes, sig)
}

/// Check that the data fit the declared bridge: sensors on the span, vertical components present.
pub fn check(data: &ModalData, base: &BeamSpec) -> Result<()> {
    for s in &data.sensors {
        if !(0.0..=base.span).contains(&s.x) {
            return Err(UpdateError::SensorOutside { sensor: s.name.clone(), x: s.x, span: base.span });
        }
    }
    for (k, f) in data.frequency_hz.iter().enumerate() {
        if !(f.is_finite() && *f > 0.0) {
            return Err(UpdateError::Mode { mode: k + 1, reason: format!("frequency {f} Hz must be finite and > 0") });
        }
    }
    let (shapes, _) = measured_shapes(data);
    for (k, sh) in shapes.iter().enumerate() {
        if sh.is_empty() || sh.iter().all(|v| *v == 0.0) {
            return Err(UpdateError::Mode {
                mode: k + 1,
                reason: "no vertical shape component (a 2D model sees vertical motion only)".into(),
            });
        }
    }
    Ok(())
}

/// Residuals (see module docs) and the mode pairs.
pub fn residuals(pred: &Prediction, data: &ModalData) -> (Vec<f64>, Vec<Pair>) {
    let (shapes, sig) = measured_shapes(data);
    let pairs = pair_modes(&data.frequency_hz, &shapes, &pred.frequency_hz, &pred.shapes);
    let mut r = Vec::new();
    for p in &pairs {
        let sf = data.frequency_sigma_hz.as_ref().map(|s| s[p.measured]).unwrap_or(DEFAULT_SIGMA_F * p.f_measured);
        r.push((p.f_model - p.f_measured) / sf);
        let (a, b) = (&pred.shapes[p.model], &shapes[p.measured]);
        let num: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        let den: f64 = a.iter().map(|x| x * x).sum::<f64>().max(f64::MIN_POSITIVE);
        let alpha = num / den;
        for ((x, y), s) in a.iter().zip(b).zip(&sig[p.measured]) {
            r.push((alpha * x - y) / s);
        }
    }
    for (t, w) in data.statics.iter().zip(&pred.statics) {
        let s = t.sigma.unwrap_or(DEFAULT_SIGMA_STATIC * t.deflection.abs()).max(f64::MIN_POSITIVE);
        r.push((w - t.deflection) / s);
    }
    (r, pairs)
}

/// χ² of a model at `p` against the data (`+∞` if the model cannot be built).
pub fn chi2(model: &BeamWithEffects, p: &[f64], data: &ModalData) -> f64 {
    match model.predict(p, data) {
        Ok(pred) => residuals(&pred, data).0.iter().map(|r| r * r).sum(),
        Err(_) => f64::INFINITY,
    }
}
