//! The passage cache: passages computed once, shared by runs (also concurrent ones), never
//! trusted without verification.
//!
//! ## Format (version 1)
//! One file per passage in the cache directory, named `<train>-<h>.bin` with `h` the FNV-1a 64
//! hash of the passage's whole key ([`crate::passage::PassageSpec::key`], 16 hex digits). The key
//! names everything the passage is a function of: the bridge's modal model (two hashes of its
//! text and its number of modes), the train (every axle), the vehicle model and its data, the
//! communication step, the version and the sources of the build ([`this_build`]: another build may
//! have other physics). The file is a `vbi_io::cache` record: magic
//! `VBICACHE`, format version, the key itself, `1 + n_modes + 2 n_axles` columns of equal length
//! (time; the modal coordinates; the axles' positions; their contact forces; little-endian f64)
//! and an FNV-1a 64 checksum of the payload.
//!
//! A record is used only if it verifies: the key it carries equals the one asked for (a hash
//! collision or another train's record is refused), the shape is the expected one, the checksum
//! holds and every value is finite. Otherwise the caller is told why and recomputes it (and
//! overwrites it). Records are written to a unique temporary name and renamed
//! (`vbi_report::write_unowned`), so concurrent runs never read a half-written record.
use crate::error::{AssessError, Result};
use crate::passage::Passage;
use std::path::{Path, PathBuf};
use vbi_io::cache::fnv1a64;

/// The most samples of one column a cached record may hold (17 minutes at 1 ms).
pub const MAX_SAMPLES: u64 = 1_000_000;

/// A passage cache directory (see module docs).
#[derive(Debug, Clone)]
pub struct PassageCache {
    /// The directory.
    pub dir: PathBuf,
    /// The build's identity, part of every key.
    pub build: u64,
}

impl PassageCache {
    /// A cache in `dir` (created), keyed by this build's sources ([`this_build`]).
    pub fn open(dir: &Path) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|cause| AssessError::Directory { path: dir.to_path_buf(), cause })?;
        Ok(Self { dir: dir.to_path_buf(), build: this_build() })
    }

    /// The user-level default: `$XDG_CACHE_HOME/vbi/passages`, else `$HOME/.cache/vbi/passages`.
    pub fn default_dir() -> Option<PathBuf> {
        let env = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
        env("XDG_CACHE_HOME").map(|d| d.join("vbi/passages")).or_else(|| env("HOME").map(|d| d.join(".cache/vbi/passages")))
    }

    /// The file of the passage `train` with `key`.
    pub fn file(&self, train: &str, key: &str) -> PathBuf {
        self.dir.join(format!("{train}-{:016x}.bin", fnv1a64(&[key.as_bytes()])))
    }

    /// A cached passage: `Ok(None)` when absent, `Err(why)` when present but not usable (corrupt,
    /// of other inputs, of another shape): the caller recomputes it.
    pub fn load(&self, train: &str, key: &str, n_modes: usize, n_axles: usize) -> Result<Option<Passage>, String> {
        let path = self.file(train, key);
        let cols = (1 + n_modes + 2 * n_axles) as u64;
        let b = match vbi_io::read_bytes(&path, 64 + key.len() as u64 + 8 * cols * MAX_SAMPLES) {
            Ok(b) => b,
            Err(vbi_io::ReadError::Io { .. }) if !path.exists() => return Ok(None),
            Err(e) => return Err(e.to_string()),
        };
        let cols = vbi_io::cache::decode(&b, key, 1 + n_modes + 2 * n_axles).map_err(|e| e.to_string())?;
        Ok(Some(Passage::from_columns(cols, n_modes, n_axles)))
    }

    /// Store a passage under `key`.
    pub fn save(&self, train: &str, key: &str, p: &Passage) -> Result<()> {
        vbi_report::write_unowned(&self.file(train, key), &vbi_io::cache::encode(key, &p.columns()))?;
        Ok(())
    }
}

/// The identity of the sources this library was built from (`build/source_id.rs` over every
/// crate a passage can depend on: the master, the FMU models and their export layer, the
/// packager, this crate). A program linking it — the `vbi` binary, a Python module — keys its
/// passages by the physics it was built with, not by the executable that happens to run it.
pub fn this_build() -> u64 {
    u64::from_str_radix(env!("VBI_ASSESS_SOURCE_ID"), 16).unwrap_or(0)
}
