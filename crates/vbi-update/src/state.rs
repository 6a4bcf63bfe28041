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
    /// Modal damping ratio of the bridge (passages).
    pub damping: f64,
    /// Factors on the vehicles' suspension stiffness and damping, primary and secondary
    /// (passages).
    pub suspension: (f64, f64),
}
