//! # vbi-fatigue: how much fatigue life is left
//!
//! * [`rainflow`] — rainflow counting per ASTM E1049-85 (three-point rule), with the residue as
//!   half cycles (default) or as a repeated block; ranges, means, histograms.
//! * [`sn`] — EN 1993-1-9 direct-stress curves (detail categories, γ_Ff, γ_Mf) and the riveted
//!   stress-ratio curve of the seed (eqs. 9.6–9.8), with our documented Δσ_C,0, cut-off and
//!   convention for R outside [−1, 1).
//! * [`damage`] — Palmgren–Miner, traffic mixes (EN 1991-2 Tables D.1, D.2, user mixes), damage
//!   per day, year, service life and the past, and the remaining fatigue life.
//!
//! Stresses in MPa, tension positive. No FMI and no structural model here: stress histories come
//! in as numbers (`docs/fatigue.md`).
#![deny(missing_docs)]

pub mod damage;
pub mod error;
pub mod histories;
pub mod rainflow;
pub mod sn;

pub use error::{FatigueError, Result};
