//! # vbi-fe: the finite-element side of the bridge
//!
//! What a bridge *is* before it becomes a modal subsystem: element models, assembly, supports,
//! the generalised eigenproblem, damping, and the **modal model file** that carries the result to
//! the co-simulation (the bridge FMU reads nothing else). Nothing here knows of FMI or of vehicles.
//! Dense and sparse linear algebra on this side is faer's, only.
//!
//! ## Conventions (shared with `vbi-core`)
//! * **Vertical displacements and forces are positive downward** (the seed's convention). A static
//!   load `P > 0` pushes the bridge down and produces a positive deflection `w > 0`.
//! * **x** is measured along the track from the bridge's left support (x = 0) to the right one
//!   (x = L).
//! * Beam DOFs per node are `(w, θ)` with `θ = dw/dx` (so with w downward, θ is the slope of the
//!   downward deflection).
//! * SI units throughout: m, kg, N, s. Frequencies `f` in Hz, circular `ω = 2πf` in rad/s.
//!
//! ## Modules
//! * [`beam`] — 2D Euler–Bernoulli FE: element matrices, assembly, supports, point masses.
//! * [`shape`] — Hermite shape functions; equivalent nodal loads of a point force (eq. 3.1–3.4 fixed).
//! * [`eigen`] — generalised symmetric eigenproblem `K φ = ω² M φ`, mass-normalised modes.
//! * [`damping`] — Rayleigh damping from two (frequency, ratio) pairs; modal ratios.
//! * [`modal`] — the modal bridge model (stations, mode shapes, Ω, ν) and its validated file format.
//! * [`spec`] — a beam bridge described by data (span, EI, mass, supports, damping, modes).
//! * [`reference`](mod@reference) — the reference problems shared by commands, tests and benchmarks.
//!
//! The 3D frame (its elements, sparse assembly and the shift-invert Lanczos eigensolver) is the
//! `vbi-frame` crate, which builds on this one.
#![deny(missing_docs)]
// index loops mirror the equations in the docs
#![allow(clippy::needless_range_loop)]

pub mod beam;
pub mod damping;
pub mod eigen;
pub mod error;
pub mod modal;
pub mod reference;
pub mod shape;
pub mod spec;

pub use error::{FeError, FileError, InvalidValue, Result};
