//! # vbi-update: closing the loop with measured data
//!
//! Compare a model with measurements, find the residual, trace it to an effect the model lacks,
//! add that effect, and report the error before and after.
//!
//! * [`evidence`] — an evidence set: measured modes, static tests, the mass, and results of another
//!   model under stated assumptions, each with its source and uncertainty, labelled measurement or model.
//! * [`measured`] — measured modal data (frequencies, damping, shapes at named sensors, with
//!   optional uncertainties); the shipped Pontelagoscuro measurements.
//! * [`compare`] — MAC, NMD, one-to-one mode pairing (Hungarian), the seed's objective (eq. 6.18),
//!   residual spectra.
//! * [`optimize`] — Differential Evolution (rand/1, best/1, current-to-best/1; binomial crossover;
//!   projection on the bounds; the seed's VTR stopping rule) and DE-Q (weighted quadratic response
//!   surface), seeded and deterministic, the population evaluated in parallel; the Nelder–Mead
//!   polish of a known point (`optimize::polish`).
//! * [`model`] — the parameterised model: a declared beam bridge with effects applied; residuals
//!   ([`state`]: what an effect changes).
//! * [`effects`] — the effects library behind one trait ([`effects::Effect`]).
//! * [`passage`] — passage records (sampled channels and a sidecar), their alignment with the
//!   declared model (arrival time, speed, offsets), simulation; [`passage_loop`] — the loop on
//!   passages (alignment of all records, the wavelength signature, the scan, the selection).
//! * [`frame_passage`] — passages on a 3D frame: channels at its nodes and members, its `vary`
//!   lines as effects.
//! * [`modal_file`] — a modal model file as the declared bridge of passages.
//! * [`stepper`] — the planar coupled passage stepped by block elimination, for many load cases
//!   at once (the scan's grid points), equal to the core's monolithic solver to round-off.
//! * [`track_scan`] — a global scan of a passage residual for rail dips (single, periodic), linear
//!   in the profile.
//! * [`explain`] — the loop, with the information criterion, the noise level, non-unique sets and
//!   the measurement that would tell them apart.
//!
//! No FMI here: the models are the FE crate's and the core's.
#![deny(missing_docs)]
#![allow(clippy::needless_range_loop)]

pub mod compare;
pub mod effects;
pub mod error;
pub mod evidence;
pub mod explain;
pub mod frame;
pub mod frame_passage;
pub mod measured;
pub mod modal_file;
pub mod model;
pub mod noise;
pub mod optimize;
pub mod passage;
pub mod passage_loop;
pub mod reconstruct;
pub mod state;
pub mod stepper;
pub mod tension;
pub mod track_scan;

pub use error::{Result, UpdateError};
