//! Typed errors of the fatigue crate.

/// What can go wrong.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FatigueError {
    /// A data file (traffic mix) is malformed.
    #[error("{file}{}: field '{field}': {reason}", if *line > 0 { format!(":{line}") } else { String::new() })]
    File {
        /// The file.
        file: String,
        /// 1-based line (0: the whole file).
        line: usize,
        /// Field.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A stress history with a value that is not finite.
    #[error("stress history '{history}': sample {} of {len} is {value} (not finite)", index + 1)]
    NotFinite {
        /// Which history.
        history: String,
        /// Sample index (0-based; the message counts from 1, as lines do).
        index: usize,
        /// Samples in the history.
        len: usize,
        /// The value.
        value: f64,
    },
    /// An S-N detail category EN 1993-1-9 does not have.
    #[error("detail category {value} does not exist in EN 1993-1-9 (known: {known})")]
    UnknownCategory {
        /// The category asked for (MPa).
        value: f64,
        /// The categories that exist.
        known: String,
    },
    /// A parameter out of its range.
    #[error("{name} = {value}: {reason}")]
    Invalid {
        /// Parameter.
        name: String,
        /// Value.
        value: f64,
        /// Why.
        reason: String,
    },
    /// A named choice that does not exist (a method or consequence class of EN 1993-1-9).
    #[error("{field} '{value}' does not exist: {reason}")]
    Choice {
        /// What was chosen.
        field: String,
        /// The value given.
        value: String,
        /// What exists.
        reason: String,
    },
    /// A traffic mix entry with a negative or non-finite count.
    #[error("traffic mix '{mix}': train '{train}' runs {count} times a day (must be finite, ≥ 0 and at most 1e4)")]
    NegativeCount {
        /// The mix.
        mix: String,
        /// The train.
        train: String,
        /// The count.
        count: f64,
    },
    /// A traffic mix naming a train nobody has a damage for.
    #[error("traffic mix '{mix}': unknown train '{train}' (known: {known})")]
    UnknownTrain {
        /// The mix.
        mix: String,
        /// The train.
        train: String,
        /// The trains known.
        known: String,
    },
}

/// Result with [`FatigueError`].
pub type Result<T> = std::result::Result<T, FatigueError>;

pub(crate) fn invalid(name: &str, value: f64, reason: &str) -> FatigueError {
    FatigueError::Invalid { name: name.into(), value, reason: reason.into() }
}
