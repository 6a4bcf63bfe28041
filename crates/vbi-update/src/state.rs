//! What an effect changes: the declared model's state (below both the effects and the model that
//! applies them).
use vbi_fe::beam::BeamModel;

/// What effects change: the FE beam and the declared reference values they scale.
#[derive(Debug, Clone)]
pub struct ModelState {
    /// The FE beam.
    pub beam: BeamModel,
    /// Declared EI (N·m²).
    pub ei0: f64,
    /// Declared mass per length (kg/m).
    pub m0: f64,
    /// Span (m).
    pub span: f64,
    /// Rail profile the wheels follow (track effects; passages only).
    pub profile: vbi_core::track::Profile,
    /// Modal damping ratio of the bridge (passages): the declared spec's `ratio`, or a
    /// `bridge-damping` effect's, which scales every ratio the spec sets by `damping / ratio`.
    pub damping: f64,
    /// The declared `[beam]` spec's damping (kind, anchors, ratios).
    pub damping_spec: vbi_fe::spec::DampingSpec,
    /// A fitted Rayleigh curve: its anchors and the ratios there (`bridge-rayleigh`).
    pub damping_pair: Option<(vbi_fe::modal::RayleighAnchors, f64, f64)>,
    /// Modes of the declared spec (`[beam].modes`): a passage keeps those of them up to the
    /// record's band (`crate::passage::RECORD_BAND`).
    pub modes: usize,
    /// Factors on the vehicles' suspension stiffness and damping, primary and secondary
    /// (passages).
    pub suspension: (f64, f64),
    /// The declared bridge's modes, when it is a frame (`crate::frame_passage`) or a modal model
    /// file (`crate::modal_file`): the beam above is then a placeholder of the track's length that
    /// no effect applied to it changes.
    pub frame: Option<std::sync::Arc<dyn ModalSource>>,
    /// The frame's `vary` parameters the effects set: (index into its parameters, value in the
    /// parameter's own scale); the others stay at the file's values.
    pub frame_x: Vec<(usize, f64)>,
}

impl ModelState {
    /// The modal damping of the state's bridge: the declared spec's, scaled to `damping`, or the
    /// fitted Rayleigh curve.
    pub fn modal_damping(&self) -> vbi_fe::error::Result<vbi_fe::modal::ModalDamping> {
        let declared = self.damping_spec.ratio;
        if declared > 0.0 || self.damping_pair.is_some() {
            return self.damping_spec.modal_damping_scaled(self.damping / declared.max(f64::MIN_POSITIVE), self.damping_pair);
        }
        // an undamped declaration: nothing to scale, so the fitted ratio itself, as the kind says
        let spec = match self.damping_spec.kind {
            vbi_fe::spec::DampingKind::PerMode => {
                vbi_fe::spec::DampingSpec { kind: vbi_fe::spec::DampingKind::Constant, ..self.damping_spec.clone() }
            }
            _ => self.damping_spec.clone(),
        };
        vbi_fe::spec::DampingSpec { ratio: self.damping, ratios: None, ..spec }.modal_damping()
    }
}

/// A declared bridge given by its modes rather than a beam, as the passages see it: a frame
/// (`crate::frame_passage::FramePassage`) or a modal model file (`crate::modal_file::ModalFile`) —
/// the modal model a state gives it and what a load test or a gauge would read.
pub trait ModalSource: std::fmt::Debug + Send + Sync {
    /// The passage modal model of a state (its `frame_x` applied) for records sampled every
    /// `dt`, and the circular frequencies of every mode computed (the damping's anchors).
    fn modal(&self, st: &ModelState, dt: f64) -> crate::Result<(vbi_fe::modal::ModalModel, Vec<f64>)>;
    /// The track's static deflection (m, downward) at `x` (m from the first rail node) under
    /// `load` (N) there.
    fn static_deflection(&self, st: &ModelState, x: f64, load: f64) -> crate::Result<f64>;
    /// Strain gauges a measurement could add: (label, member, station, fibre `[y, z]`).
    fn probes(&self) -> Vec<(String, String, f64, [f64; 2])>;
    /// Whether channels are placed on its nodes and members (a frame) rather than at an `x`
    /// along the track.
    fn has_nodes(&self) -> bool {
        false
    }
}
