//! # vbi-frame: 3D frame finite elements of a bridge
//!
//! A truss or girder bridge described by data ([`model`], the `*.frame` file), meshed into 6-DOF
//! beam elements ([`element`]: Euler–Bernoulli or Timoshenko, consistent or lumped mass), assembled
//! sparse ([`assemble`]), and reduced to its lowest modes by shift-invert Lanczos on faer's sparse
//! Cholesky ([`lanczos`]). From the modes ([`modes`]): classification (lateral / vertical /
//! torsional), sensor shapes for comparison with measured modes, the modal bridge model file of the
//! co-simulation (`vbi-fe`'s `ModalModel`, for either track contract, with the chains' damping:
//! [`damping`]) and member stress modes for fatigue.
//!
//! Axes: x along the track, y lateral, z up; SI units. Nothing here knows of FMI or vehicles.
#![deny(missing_docs)]
#![allow(clippy::needless_range_loop)]

pub mod assemble;
pub mod damping;
pub mod design;
pub mod element;
pub mod error;
pub mod lanczos;
pub mod model;
pub mod modes;
pub mod stress;

pub use error::{FrameError, Result};
pub use model::FrameSpec;
pub use modes::{Frame, Modes};
