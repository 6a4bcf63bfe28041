//! The errors of the FE crate. Every variant carries the values that explain it; the two common
//! shapes ([`InvalidValue`], [`FileError`]) are structs of their own so that the crates above can
//! carry them too (`#[from]`).
use thiserror::Error;

/// A parameter outside its physical or numerical range.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("invalid {field} = {value}: {reason}")]
pub struct InvalidValue {
    /// Name of the offending field (as the user writes it).
    pub field: String,
    /// The value that was given, formatted.
    pub value: String,
    /// What the field must satisfy.
    pub reason: String,
}

pub use vbi_io::fields::FileError;

/// Errors of the FE crate.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FeError {
    /// A parameter is outside its range.
    #[error(transparent)]
    Invalid(#[from] InvalidValue),
    /// A file (modal model, bridge spec) is malformed.
    #[error(transparent)]
    File(#[from] FileError),
    /// A matrix factorisation or eigen-decomposition failed.
    #[error("linear algebra failure in {what}: {reason}")]
    LinearAlgebra {
        /// Which operation.
        what: String,
        /// Why.
        reason: String,
    },
}

/// Result alias of the FE crate.
pub type Result<T, E = FeError> = std::result::Result<T, E>;

/// Build an [`InvalidValue`] (as any error type that carries one).
pub fn invalid<E: From<InvalidValue>>(field: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> E {
    E::from(InvalidValue { field: field.into(), value: value.to_string(), reason: reason.into() })
}

/// Check that `value` is finite and strictly positive.
pub fn positive(field: &str, value: f64) -> Result<f64, InvalidValue> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(invalid(field, value, "must be finite and > 0"))
    }
}

/// Check that `value` is finite and non-negative.
pub fn non_negative(field: &str, value: f64) -> Result<f64, InvalidValue> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(invalid(field, value, "must be finite and >= 0"))
    }
}

/// Check that a damping ratio is in [0, 1).
pub fn damping_ratio(field: &str, value: f64) -> Result<f64, InvalidValue> {
    if value.is_finite() && (0.0..1.0).contains(&value) {
        Ok(value)
    } else {
        Err(invalid(field, value, "damping ratio must be in [0, 1)"))
    }
}
