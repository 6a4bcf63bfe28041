//! Stage 1: the bridge — its modal model (what the bridge FMU is driven by) and how stresses come
//! out of a passage.
//!
//! **3D** ([`BridgeInput::Frame`]): the frame reduced to `n` modes with the chains' Rayleigh
//! damping (`vbi_frame::damping`), exported as the vertical-contract modal model (track centre);
//! stresses at the fibre points of the model's check members (at their stations) by stress modes
//! plus the static correction (`vbi_frame::stress`).
//!
//! **2D** ([`BridgeInput::Beam`]): the seed's equivalent beam (`vbi_fe::reference::pontelagoscuro`),
//! `M(x, t) = −EI Σⱼ φⱼ″(x) qⱼ(t)` (sagging positive) at midspan. In a truss whose chords carry
//! the bending, the equivalent beam's `EI = E · 2 girders · A_c h²/2`, so the chord stress is
//! `σ = ±M/(2 h A_c) = ±M E h/(2 EI)`: the section modulus `W = 2 EI/(E h)` follows from the
//! equivalent beam itself (h = [`TRUSS_HEIGHT`] between chord axes, E = [`E_STEEL`], seed
//! Table 5.3), with no chord area to assume. Stresses from the trains only (no dead load), as the
//! seed's. [`BridgeInput::BeamSpec`]: any beam spec with its section modulus `W` at midspan
//! (the same chain: the bottom and top fibres at ±M/W; for the equivalent beam of a truss of
//! height h, `W = 2 EI/(E h)` as above).
use crate::error::{AssessError, Result};
use crate::passage::Passage;
use vbi_fe::modal::ModalModel;
use vbi_io::cache::fnv1a64;

/// Height between the chord axes of the Pontelagoscuro trusses (m, seed §5.1).
pub const TRUSS_HEIGHT: f64 = 7.5;
/// Steel's Young's modulus (Pa, seed Table 5.3).
pub const E_STEEL: f64 = 200e9;

/// Gravity (m/s²) of the dead load.
pub const GRAVITY: f64 = 9.81;

/// The stress (MPa) at `points` of a frame under its dead load (`vbi_frame::design::dead_load`).
pub fn frame_dead_stresses(frame: &vbi_frame::Frame, points: &[vbi_frame::modes::StressPoint]) -> Result<Vec<f64>> {
    let u = frame.static_displacements(&vbi_frame::design::dead_load(frame, GRAVITY))?;
    Ok(points.iter().map(|p| frame.stress_at(p, &u) / 1e6).collect())
}

/// Which modes a frame's stress chain keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModeSet {
    /// The lowest n.
    Count(usize),
    /// Every mode up to a frequency (Hz), at most `max` ([`vbi_frame::Frame::modes_below`]).
    Below {
        /// Cut-off (Hz).
        hz: f64,
        /// Most modes.
        max: usize,
    },
}

impl Default for ModeSet {
    /// Up to [`vbi_frame::stress::STRESS_CUTOFF_HZ`].
    fn default() -> Self {
        ModeSet::Below { hz: vbi_frame::stress::STRESS_CUTOFF_HZ, max: vbi_frame::stress::STRESS_MAX_MODES }
    }
}

/// Which bridge model to assess.
pub enum BridgeInput {
    /// The seed's 2D equivalent beam of the Pontelagoscuro span (10 modes).
    Beam,
    /// A 2D beam of any spec, its section modulus at midspan (m³).
    BeamSpec {
        /// The beam.
        spec: Box<vbi_fe::spec::BeamSpec>,
        /// Section modulus (m³) of the bottom and top fibres at midspan.
        w: f64,
    },
    /// A frame description (e.g. `vbi_frame::model::pontelagoscuro_reconstructed`) and its modes.
    Frame {
        /// The frame.
        model: Box<vbi_frame::FrameSpec>,
        /// Modes of the modal model.
        modes: ModeSet,
    },
}

/// How stresses come out of a passage (see module docs).
pub enum StressChain {
    /// The equivalent beam: `EI`, the section modulus `W`, and `φⱼ″` at midspan.
    Beam {
        /// The beam.
        spec: Box<vbi_fe::spec::BeamSpec>,
        /// Bending stiffness (N m²).
        ei: f64,
        /// Section modulus (m³).
        w: f64,
        /// Mode curvatures at midspan (1/m²).
        curv: Vec<f64>,
    },
    /// The frame, its stress modes, and its Rayleigh damping (for the direct FE check).
    Frame {
        /// The frame.
        frame: Box<vbi_frame::Frame>,
        /// Stress modes at the check points.
        stress: vbi_frame::stress::StressRecovery,
        /// Rayleigh `a₀` (1/s).
        a0: f64,
        /// Rayleigh `a₁` (s).
        a1: f64,
        /// The modes of the chain (the calibration's fit is drawn from them).
        modes: Box<vbi_frame::Modes>,
    },
}

/// The bridge, ready for passages.
pub struct Bridge {
    /// A title for reports.
    pub title: String,
    /// The modal model the bridge FMU is driven by.
    pub modal: ModalModel,
    /// How stresses come out of a passage.
    pub chain: StressChain,
}

impl Bridge {
    /// Build the bridge (see module docs).
    pub fn new(input: BridgeInput) -> Result<Self> {
        match input {
            BridgeInput::Beam => {
                let spec = vbi_fe::reference::pontelagoscuro();
                let w = 2.0 * spec.ei / (E_STEEL * TRUSS_HEIGHT);
                let mut b = Self::beam(spec, w)?;
                b.title = format!("2D equivalent beam ({:.2} m, {} modes)", b.span(), b.modal.n_modes());
                Ok(b)
            }
            BridgeInput::BeamSpec { spec, w } => {
                if !(w.is_finite() && w > 0.0) {
                    return Err(AssessError::Option { option: "w", value: w.to_string(), reason: "a section modulus > 0 m³" });
                }
                let mut b = Self::beam(*spec, w)?;
                b.title = format!("2D beam ({:.2} m, {} modes, W = {w:.4e} m³)", b.span(), b.modal.n_modes());
                Ok(b)
            }
            BridgeInput::Frame { model, modes } => {
                let frame = vbi_frame::Frame::new(*model)?;
                let md = match modes {
                    ModeSet::Count(n) if n < 2 => {
                        let reason = "at least two modes (the Rayleigh damping is anchored at two)";
                        return Err(AssessError::Option { option: "--modes", value: n.to_string(), reason });
                    }
                    ModeSet::Count(n) => frame.modes(n)?,
                    ModeSet::Below { hz, max } => frame.modes_below(hz, max)?,
                };
                let (rayleigh, zeta) = vbi_frame::damping::rayleigh(&md)?;
                let modal = frame.modal_model_for(vbi_frame::damping::Contract::Vertical, &md, &zeta, None)?;
                let stress = vbi_frame::stress::StressRecovery::new(&frame, &md)?;
                if stress.points.is_empty() {
                    return Err(AssessError::NoCheckPoints { file: frame.model.file.clone() });
                }
                let f_last = md.frequencies_hz().last().copied().unwrap_or(0.0);
                let title =
                    format!("{} ({} modes up to {:.1} Hz, {} free DOFs)", frame.model.name, md.len(), f_last, frame.mesh().n_free());
                let chain = StressChain::Frame { frame: Box::new(frame), stress, a0: rayleigh.a0, a1: rayleigh.a1, modes: Box::new(md) };
                Ok(Self { title, modal, chain })
            }
        }
    }

    /// A beam bridge (its title set by the caller).
    fn beam(spec: vbi_fe::spec::BeamSpec, w: f64) -> Result<Self> {
        let modal = spec.modal()?;
        let mut curv = vec![0.0; modal.n_modes()];
        modal.curvature_at(0.5 * spec.span, &mut curv);
        let ei = spec.ei;
        Ok(Self { title: String::new(), modal, chain: StressChain::Beam { spec: Box::new(spec), ei, w, curv } })
    }

    /// The span (m): the beam's, or the frame's extent along x.
    pub fn span(&self) -> f64 {
        match &self.chain {
            StressChain::Beam { spec, .. } => spec.span,
            StressChain::Frame { frame, .. } => {
                let x = frame.model.nodes.iter().map(|n| n.x[0]);
                let (lo, hi) = x.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
                hi - lo
            }
        }
    }

    /// The stress (MPa) of every check point under the dead load, in [`Bridge::points`]' order:
    /// for the frame, its static response to its own weight and non-structural masses
    /// (`vbi_frame::design::dead_load`); for the equivalent beam, `±(μ g L²/8)/W` at midspan
    /// (lower chord in tension).
    pub fn dead_stresses(&self) -> Result<Vec<f64>> {
        match &self.chain {
            StressChain::Beam { spec, w, .. } => {
                let m = spec.mass_per_length * GRAVITY * spec.span * spec.span / 8.0;
                Ok(vec![m / w / 1e6, -m / w / 1e6])
            }
            StressChain::Frame { frame, stress, .. } => frame_dead_stresses(frame, &stress.points),
        }
    }

    /// The check points: (point, member).
    pub fn points(&self) -> Vec<(String, String)> {
        match &self.chain {
            StressChain::Beam { .. } => {
                vec![("midspan lower chord".into(), "lower chord".into()), ("midspan upper chord".into(), "upper chord".into())]
            }
            StressChain::Frame { stress, .. } => stress.points.iter().map(|p| (p.name.clone(), p.check.clone())).collect(),
        }
    }

    /// The identity of the modal model in a passage's key: two FNV-1a 64 hashes of its text.
    pub fn modal_hash(&self) -> String {
        let text = self.modal.to_text();
        format!("{:016x}{:016x}", fnv1a64(&[text.as_bytes()]), fnv1a64(&[b"2", text.as_bytes()]))
    }

    /// Stage 3: the stress histories (MPa) of every point over a passage.
    pub fn stresses(&self, r: &Passage) -> Result<Vec<Vec<f64>>> {
        let n = r.t.len();
        match &self.chain {
            StressChain::Beam { ei, w, curv, .. } => {
                let m: Vec<f64> = (0..n).map(|k| -ei * (0..r.q.len()).map(|j| curv[j] * r.q[j][k]).sum::<f64>()).collect();
                Ok([1.0, -1.0].iter().map(|s| m.iter().map(|m| s * m / w / 1e6).collect()).collect())
            }
            StressChain::Frame { stress, .. } => {
                Ok(stress.histories(&r.q, &r.x, &r.fz)?.into_iter().map(|h| h.into_iter().map(|v| v / 1e6).collect()).collect())
            }
        }
    }
}
