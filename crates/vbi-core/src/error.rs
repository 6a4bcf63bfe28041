//! The error type of the core. Every variant carries the values that explain it; FE errors come
//! through [`CoreError::Fe`].
use thiserror::Error;
pub use vbi_fe::error::{damping_ratio, invalid, non_negative, positive, FileError, InvalidValue};

/// Errors of the structural-dynamics core.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoreError {
    /// From the FE crate (beam, eigen, modal model file).
    #[error(transparent)]
    Fe(#[from] vbi_fe::FeError),
    /// A parameter is outside its physical or numerical range.
    #[error(transparent)]
    Invalid(#[from] InvalidValue),
    /// A data file (train CSV) could not be parsed or failed validation.
    #[error(transparent)]
    File(#[from] FileError),
    /// A matrix factorisation failed.
    #[error("linear algebra failure in {what}: {reason}")]
    LinearAlgebra {
        /// Which operation.
        what: String,
        /// Why.
        reason: String,
    },
    /// A solver produced a non-finite value.
    #[error("non-finite value in {what} at t = {time} s")]
    NonFinite {
        /// Which quantity.
        what: String,
        /// Simulation time.
        time: f64,
    },
    /// An unknown name (train, model, …) was requested.
    #[error("unknown {kind} '{name}' (known: {known})")]
    Unknown {
        /// What kind of thing.
        kind: String,
        /// The name asked for.
        name: String,
        /// The names that exist.
        known: String,
    },
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, CoreError>;

/// A file error (file, line, field) as a [`CoreError`].
pub fn file_error(file: &str, line: usize, field: &str, reason: impl Into<String>) -> CoreError {
    CoreError::from(vbi_fe::FileError { file: file.into(), line, field: field.into(), reason: reason.into() })
}
