//! The error type of the core. Every variant carries the values that explain it.
use thiserror::Error;

/// Errors of the structural-dynamics core.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoreError {
    /// A parameter is outside its physical or numerical range.
    #[error("invalid {field} = {value}: {reason}")]
    InvalidParameter {
        /// Name of the offending field (as the user writes it).
        field: String,
        /// The value that was given, formatted.
        value: String,
        /// What the field must satisfy.
        reason: String,
    },
    /// A data file could not be parsed or failed validation.
    #[error("{file}:{line}: field '{field}': {reason}")]
    File {
        /// The file (path or built-in name).
        file: String,
        /// 1-based line number (0 if the whole file is concerned).
        line: usize,
        /// The column / field name.
        field: String,
        /// What went wrong.
        reason: String,
    },
    /// A matrix factorisation or eigen-decomposition failed.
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

/// Build an [`CoreError::InvalidParameter`].
pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> CoreError {
    CoreError::InvalidParameter { field: field.into(), value: value.to_string(), reason: reason.into() }
}

/// Check that `value` is finite and strictly positive.
pub fn positive(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(invalid(field, value, "must be finite and > 0"))
    }
}

/// Check that `value` is finite and non-negative.
pub fn non_negative(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(invalid(field, value, "must be finite and >= 0"))
    }
}

/// Check that a damping ratio is in [0, 1).
pub fn damping_ratio(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && (0.0..1.0).contains(&value) {
        Ok(value)
    } else {
        Err(invalid(field, value, "damping ratio must be in [0, 1)"))
    }
}
