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
    /// Modal damping ratio of the bridge (passages): every mode's, or the Rayleigh ratio at the
    /// first and last FE frequency, as `damping_kind` says (the declared spec's kind).
    pub damping: f64,
    /// How `damping` sets the modes' ratios (the declared `[beam]` spec's `damping.kind`).
    pub damping_kind: vbi_fe::spec::DampingKind,
    /// Modes of the declared spec (`[beam].modes`): a passage keeps those of them up to the
    /// record's band (`crate::passage::RECORD_BAND`).
    pub modes: usize,
    /// Factors on the vehicles' suspension stiffness and damping, primary and secondary
    /// (passages).
    pub suspension: (f64, f64),
}

impl ModelState {
    /// The modal damping of the state's bridge: `damping` as its kind says.
    pub fn modal_damping(&self) -> vbi_fe::modal::ModalDamping {
        match self.damping_kind {
            vbi_fe::spec::DampingKind::Rayleigh => vbi_fe::modal::ModalDamping::RayleighFirstLast(self.damping),
            vbi_fe::spec::DampingKind::Constant => vbi_fe::modal::ModalDamping::Constant(self.damping),
        }
    }
}
