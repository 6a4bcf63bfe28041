//! # vbi-models: the two co-simulation models behind the FMI export trait
//!
//! * [`bridge::BridgeModel`] — the modal bridge subsystem, driven by any modal model file
//!   (2D beam or 3D FE model reduced to its track stations).
//! * [`train::TrainModel`] — one train with any vehicle model of the core.
//!
//! Both follow the interface contract in `docs/interface.md`: identical variable names on both
//! sides (`contact[i].x`, `contact[i].Fz`, `contact[i].z`, `contact[i].vz`, `contact[i].az`),
//! vertical quantities positive downward, x from the bridge's left support, **inputs set before
//! `fmi2DoStep(t, h)` are the values at `t + h`** (end of step; linearly interpolated from the
//! previous step's values when the model sub-steps), outputs after the step are the values at `t + h`.
#![deny(missing_docs)]
// index loops mirror the equations in the docs
#![allow(clippy::needless_range_loop)]

pub use error::ModelError;

/// The identity of the sources the FMU libraries are built from (see [`SOURCE_MARKER`]).
pub const FMU_SOURCE_ID: &str = env!("VBI_FMU_SOURCE_ID");

/// The bytes every FMU library carries (an exported static, [`export_source_id!`]) so that the
/// packager can tell a library built from other sources than itself — a stale build cargo did
/// not redo because nothing it was asked to build depends on the cdylib — before packing it:
/// `VBI-FMU-SOURCE:` and the 16 hex digits of [`FMU_SOURCE_ID`], an FNV-1a 64 hash of every file
/// of the crates the libraries are built from (`build/source_id.rs`).
pub const SOURCE_MARKER: [u8; SOURCE_MARKER_LEN] = {
    let s = concat!("VBI-FMU-SOURCE:", env!("VBI_FMU_SOURCE_ID")).as_bytes();
    let mut a = [0u8; SOURCE_MARKER_LEN];
    let mut i = 0;
    while i < SOURCE_MARKER_LEN {
        a[i] = s[i];
        i += 1;
    }
    a
};

/// Length of [`SOURCE_MARKER`].
pub const SOURCE_MARKER_LEN: usize = 15 + 16;

/// Export [`SOURCE_MARKER`] from an FMU library (one line in each cdylib).
#[macro_export]
macro_rules! export_source_id {
    () => {
        /// The sources this library was built from (see `vbi_models::SOURCE_MARKER`).
        #[no_mangle]
        pub static VBI_FMU_SOURCE: [u8; $crate::SOURCE_MARKER_LEN] = $crate::SOURCE_MARKER;
    };
}

pub mod bridge;
mod common;
pub mod config;
mod contact;
pub mod error;
mod last;
pub mod substep;
pub mod train;
