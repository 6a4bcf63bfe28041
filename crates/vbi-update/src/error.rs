//! The errors of the update crate: each with the numbers or names that explain it.
use std::path::PathBuf;

/// Result with [`UpdateError`].
pub type Result<T, E = UpdateError> = std::result::Result<T, E>;

/// Everything that can go wrong while reading measurements, building models and fitting them.
#[derive(Debug, thiserror::Error)]
pub enum UpdateError {
    /// A data file is malformed: file, line, field.
    #[error(transparent)]
    File(#[from] vbi_fe::FileError),
    /// A file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file that is not a regular file, too large, or unreadable.
    #[error(transparent)]
    Read(#[from] vbi_io::ReadError),
    /// A request beyond a budget (samples, steps, grid points).
    #[error(transparent)]
    Budget(#[from] vbi_io::BudgetError),
    /// From the FE crate.
    #[error(transparent)]
    Fe(#[from] vbi_fe::FeError),
    /// From the core.
    #[error(transparent)]
    Core(#[from] vbi_core::CoreError),
    /// A 3D frame model failed.
    #[error(transparent)]
    Frame(#[from] vbi_frame::FrameError),
    /// From the optimiser (bounds).
    #[error(transparent)]
    Optimizer(#[from] crate::optimize::DeError),
    /// A parameter or setting is out of range.
    #[error(transparent)]
    Invalid(#[from] vbi_fe::InvalidValue),
    /// An effect name that the library does not know.
    #[error("unknown effect '{name}' (known: {known})")]
    UnknownEffect {
        /// The name.
        name: String,
        /// The effects there are.
        known: String,
    },
    /// A sensor outside the bridge.
    #[error("sensor '{sensor}' at x = {x} m is outside the bridge [0, {span}] m")]
    SensorOutside {
        /// Sensor name.
        sensor: String,
        /// Its position.
        x: f64,
        /// Span.
        span: f64,
    },
    /// A measured mode with no model mode to pair it with, or no usable shape components.
    #[error("measured mode {mode}: {reason}")]
    Mode {
        /// Mode number (1-based).
        mode: usize,
        /// Why.
        reason: String,
    },
    /// An output already exists (nothing written).
    #[error("{path} already exists; remove it or choose another directory (nothing was written)")]
    Exists {
        /// The path.
        path: PathBuf,
    },
}

impl UpdateError {
    /// A [`UpdateError::File`].
    pub fn file(file: &str, line: usize, field: &str, reason: String) -> Self {
        UpdateError::File(vbi_fe::FileError { file: file.into(), line, field: field.into(), reason })
    }
    /// A [`UpdateError::Io`].
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        UpdateError::Io { path: path.into(), source }
    }
}
