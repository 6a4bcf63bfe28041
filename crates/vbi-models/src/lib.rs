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

pub mod bridge;
mod common;
pub mod config;
mod contact;
pub mod error;
mod last;
pub mod substep;
pub mod train;
