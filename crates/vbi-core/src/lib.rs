//! # vbi-core: the structural-dynamics core of the vehicle–bridge interaction (VBI) tool
//!
//! Everything numerical lives here and nothing here knows about FMI. The FMUs (`fmus/`) and the
//! master (`harness/`) are thin layers over these modules.
//!
//! ## Conventions (used by every module)
//! * **Vertical displacements and forces are positive downward** (the seed's convention). A static
//!   load `P > 0` pushes the bridge down and produces a positive deflection `w > 0`.
//! * **x** is measured along the track from the bridge's left support (x = 0) to the right one
//!   (x = L). A train runs in +x; axle positions inside a train are measured from its front buffer,
//!   backwards (the first axle has the smallest offset).
//! * Beam DOFs per node are `(w, θ)` with `θ = dw/dx` (so with w downward, θ is the slope of the
//!   downward deflection).
//! * SI units throughout: m, kg, N, s. Frequencies `f` in Hz, circular `ω = 2πf` in rad/s.
//! * Vehicle displacements are measured from the **static equilibrium** of the vehicle on a rigid,
//!   straight rail. The static axle load is applied to the rail directly; the suspension transmits
//!   only the dynamic part (see [`vehicle`]).
//!
//! ## Modules
//! * [`beam`] — 2D Euler–Bernoulli FE: element matrices, assembly, supports, point masses.
//! * [`eigen`] — generalised symmetric eigenproblem `K φ = ω² M φ` (faer), mass-normalised modes.
//! * [`damping`] — Rayleigh damping from two (frequency, ratio) pairs; modal ratios.
//! * [`newmark`] — Newmark-β for `M ü + C u̇ + K u = p(t)` and for uncoupled modal equations.
//! * [`shape`] — Hermite shape functions; equivalent nodal loads of a point force (eq. 3.1–3.4 fixed).
//! * [`modal`] — the modal bridge model (stations, mode shapes, Ω, ν) and its validated file format.
//! * [`train`] — train geometry: EC1 fatigue trains 1–12, HSLM-A1…A10, ETR500Y, user trains.
//! * [`vehicle`] — vehicle models behind one trait, assembled into one linear system per train.
//! * [`solve`] — moving-load solvers and the monolithic coupled reference solver (eq. 4.20).
#![deny(missing_docs)]
// index loops mirror the equations in the docs
#![allow(clippy::needless_range_loop)]

pub mod beam;
pub mod damping;
pub mod eigen;
pub mod error;
pub mod modal;
pub mod newmark;
pub mod shape;
pub mod solve;
pub mod train;
pub mod vehicle;

pub use error::{CoreError, Result};

/// Standard gravity used to turn axle loads into masses (m/s²).
pub const G: f64 = 9.81;
