//! # vbi-core: the structural-dynamics core of the vehicle–bridge interaction (VBI) tool
//!
//! The time-domain side: Newmark integration, trains, vehicle models and the monolithic coupled
//! reference solver, on the bridge models of `vbi-fe`. Nothing here knows about FMI: the FMU
//! models (`vbi-models`) wrap these modules behind the export layer's trait; the master
//! (`vbi-cosim`) never sees them.
//!
//! ## Conventions (used by every module)
//! * **Vertical displacements and forces are positive downward** (the seed's convention). A static
//!   load `P > 0` pushes the bridge down and produces a positive deflection `w > 0`.
//! * **x** is measured along the track from the bridge's left support (x = 0) to the right one
//!   (x = L). A train runs in +x; axle positions inside a train are measured from its front buffer,
//!   backwards (the first axle has the smallest offset).
//! * SI units throughout: m, kg, N, s. Frequencies `f` in Hz, circular `ω = 2πf` in rad/s.
//! * Vehicle displacements are measured from the **static equilibrium** of the vehicle on a rigid,
//!   straight rail. The static axle load is applied to the rail directly; the suspension transmits
//!   only the dynamic part (see [`vehicle`]).
//!
//! ## Modules
//! * [`newmark`] — Newmark-β for `M ü + C u̇ + K u = p(t)` and for uncoupled modal equations.
//! * [`track`] — track irregularities (rail profiles) that the wheels follow.
//! * [`train`] — train geometry: EC1 fatigue trains 1–12, HSLM-A1…A10, ETR500Y, user trains.
//! * [`vehicle`] — vehicle models behind one trait, assembled into one linear system per train.
//! * [`solve`] — moving-load solvers and the monolithic coupled reference solver (eq. 4.20).
#![deny(missing_docs)]
// index loops mirror the equations in the docs
#![allow(clippy::needless_range_loop)]

pub mod error;
pub mod newmark;
pub mod solve;
pub mod test_models;
pub mod track;
pub mod train;
pub mod vehicle;
pub mod vehicle3d;

pub use error::{CoreError, Result};

/// Standard gravity used to turn axle loads into masses (m/s²).
pub const G: f64 = 9.81;
