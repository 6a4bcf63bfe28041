//! # vbi-report: what every command writes
//!
//! Plots ([`plot`]: SVG line plots without font or system dependencies), CSV tables ([`table`])
//! and files written atomically ([`write_atomic`]: to `<path>.part`, then renamed, so that after
//! a failure no output is left looking complete). Nothing here knows of FMI, of the master or of
//! the physics: a fatigue report draws its SVGs with this crate as the co-simulation does.
#![deny(missing_docs)]

pub mod charts;
pub mod plot;
pub mod table;

use std::io::Write;
use std::path::{Path, PathBuf};

/// A file could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct WriteError {
    /// The path.
    pub path: PathBuf,
    /// The cause.
    pub source: std::io::Error,
}

/// Write a file atomically: to `<path>.part` (synced), then rename over `path`.
pub fn write_atomic(path: &Path, data: &[u8]) -> Result<(), WriteError> {
    let tmp = path.with_extension("part");
    let err = |p: &Path| {
        let p = p.to_path_buf();
        move |source| WriteError { path: p, source }
    };
    {
        let mut f = std::fs::File::create(&tmp).map_err(err(&tmp))?;
        f.write_all(data).map_err(err(&tmp))?;
        f.sync_all().map_err(err(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(err(path))
}

/// A file name from a variable name (`bridge.contact[1].Fz` → `bridge_contact_1__Fz`).
pub fn file_stem(name: &str) -> String {
    name.replace(['[', ']'], "_").replace('.', "_")
}
