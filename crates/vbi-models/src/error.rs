//! The models' error type: what the FMUs report through the importer's logger, and what the
//! packager and the tests can match on.
use vbi_core::CoreError;
use vbi_fe::{FeError, FileError};
use vbi_fmi_export::StateError;

/// Errors of the bridge and train models.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A resource file (configuration) is malformed: file, line, field.
    #[error(transparent)]
    Config(#[from] FileError),
    /// From the core (train data, vehicle models, Newmark).
    #[error(transparent)]
    Core(#[from] CoreError),
    /// From the FE crate (the modal model file).
    #[error(transparent)]
    Fe(#[from] FeError),
    /// A state that cannot be restored.
    #[error(transparent)]
    State(#[from] StateError),
    /// The importer gave no resource location, or a resource cannot be read.
    #[error("resource {name}: {reason}")]
    Resource {
        /// The resource (path, or its name in `resources/`).
        name: String,
        /// Why.
        reason: String,
    },
    /// A parameter value the model cannot take.
    #[error("{name} = {value} {rule}")]
    Parameter {
        /// Variable name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must satisfy.
        rule: &'static str,
    },
    /// The communication step needs more sub-steps than allowed.
    #[error("h / max_step = {count:.3e} sub-steps exceeds {max:e}; increase max_step or reduce the communication step")]
    TooManySubsteps {
        /// Sub-steps needed.
        count: f64,
        /// The limit.
        max: f64,
    },
}

/// Result alias of the models.
pub type Result<T, E = ModelError> = std::result::Result<T, E>;
