//! Errors of the frame crate. Every variant names what it concerns (file and line, node, member).
use thiserror::Error;
pub use vbi_fe::FileError;

/// Errors of the frame crate.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FrameError {
    /// The description file is malformed (names file, line and field).
    #[error(transparent)]
    File(#[from] FileError),
    /// A node is unusable (dangling, duplicated, unsupported mechanism).
    #[error("{file}: node '{node}': {reason}")]
    Node {
        /// The description file.
        file: String,
        /// Node name.
        node: String,
        /// What is wrong.
        reason: String,
    },
    /// A member is unusable (zero length, bad section, bad orientation).
    #[error("{file}: member '{member}': {reason}")]
    Member {
        /// The description file.
        file: String,
        /// Member name.
        member: String,
        /// What is wrong.
        reason: String,
    },
    /// The structure is singular: a mechanism or missing supports.
    #[error("{file}: the structure is singular (unsupported or a mechanism): {reason}")]
    Singular {
        /// The description file.
        file: String,
        /// Where the mechanism shows.
        reason: String,
    },
    /// A factorisation or the eigensolver failed.
    #[error("linear algebra failure in {what}: {reason}")]
    LinearAlgebra {
        /// Which operation.
        what: String,
        /// Why.
        reason: String,
    },
    /// A mesh beyond the DOF budget (checked before anything is allocated).
    #[error("{file}: {source}")]
    Budget {
        /// The model file.
        file: String,
        /// What the mesh would cost.
        source: vbi_io::BudgetError,
    },
    /// A parameter of a call is out of range.
    #[error("invalid {field} = {value}: {reason}")]
    Invalid {
        /// Field.
        field: String,
        /// Value given.
        value: String,
        /// What it must satisfy.
        reason: String,
    },
}

impl From<vbi_fe::FeError> for FrameError {
    fn from(e: vbi_fe::FeError) -> Self {
        match e {
            vbi_fe::FeError::File(f) => FrameError::File(f),
            vbi_fe::FeError::Invalid(v) => FrameError::Invalid { field: v.field, value: v.value, reason: v.reason },
            vbi_fe::FeError::LinearAlgebra { what, reason } => FrameError::LinearAlgebra { what, reason },
        }
    }
}

/// Result alias of the frame crate.
pub type Result<T, E = FrameError> = std::result::Result<T, E>;

pub(crate) fn file_err(file: &str, line: usize, field: &str, reason: impl Into<String>) -> FrameError {
    FrameError::File(FileError { file: file.into(), line, field: field.into(), reason: reason.into() })
}
