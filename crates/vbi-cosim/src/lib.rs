//! # vbi-cosim: the co-simulation master
//!
//! Couples FMI 2.0 co-simulation FMUs that it sees **only through the C ABI** (via the `fmi`
//! import crate; this crate depends on no model code of ours, so the compiler enforces it). Any
//! FMU that follows the interface contract (`docs/interface.md`) runs: ours, a pythonfmu vehicle,
//! another supplier's locomotive.
//!
//! * [`fmu`] — a slave: load, instantiate, get/set, step, save/restore state ([`fmu::Slave`]);
//!   an FMU's interface without instantiating it ([`fmu::Interface`]).
//! * [`connect`] — links from a scenario: by name, explicit connections, channel ranges.
//! * [`master`] — the schemes: strong block Gauss–Seidel with rollback over any number of FMUs
//!   (predictor, Aitken / constant / IQN-ILS relaxation), weak Jacobi and Gauss–Seidel; the exact
//!   time grid `t_k = t₀ + k·Δt`.
//! * [`divergence`] — detection of a diverging run from the coupled values.
//! * [`scenario`] — scenario files (TOML, `docs/scenario.md`).
//! * [`run`] — run a scenario to its end and record variables.
//! * [`ssp`] — a scenario as an SSP 1.0 package for other masters (libcosim, OMSimulator).
//! * [`logsink`] — collects what FMUs log, so that a failed call reports the FMU's explanation.
//! * [`error`] — [`CosimError`]: every failure as a variant with its numbers.
#![deny(missing_docs)]
// index loops mirror the equations in the docs
#![allow(clippy::needless_range_loop)]

pub mod connect;
pub mod divergence;
pub mod error;
pub mod fmu;
pub mod logsink;
pub mod master;
pub mod run;
pub mod scenario;
pub mod ssp;

pub use error::{CosimError, Result};
