//! # vbi-harness: the co-simulation master
//!
//! Loads FMUs through the FMI 2.0 C ABI only ([`fmu`], via the `fmi` crate), connects them by the
//! interface contract and the scenario's explicit connections ([`connect`]), and runs strong (iterative, with rollback) or
//! weak coupling ([`master`]). [`scenario`] reads TOML scenarios, [`run`] executes them and writes
//! `timeseries.csv`, `summary.json` and SVG plots. [`study`] is the seed's chapter 7 study.
//!
//! The master module never links model code; [`study`] and the default scenario *build* FMUs
//! with `vbi-pack` before running them through the C ABI like any others.
#![deny(missing_docs)]
// index loops mirror the equations in the docs
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod connect;
pub mod divergence;
pub mod error;
pub mod fmu;
pub mod logsink;
pub mod master;
pub mod plot;
pub mod reference;
pub mod run;
pub mod scenario;
pub mod ssp;
pub mod study;

use std::path::Path;

/// Build the default scenario's FMUs into `dir` and return the scenario: EC1 type 1 with 3-DOF
/// cars crossing the 59.4 m Pontelagoscuro equivalent beam (10 modes), dt = 1 ms, strong coupling.
pub fn default_scenario(dir: &Path) -> anyhow::Result<scenario::Scenario> {
    let b = dir.join("bridge.fmu");
    let t = dir.join("ec1_1_3dof.fmu");
    vbi_pack::bridge_fmu(&b, &vbi_pack::BeamSpec::pontelagoscuro().modal()?, "pontelagoscuro_2d", 128, 1e-3)?;
    vbi_pack::vehicle_fmu(&t, &vbi_core::train::Train::catalogue("ec1-1")?, "ec1_1_3dof", "3dof", 1.0, 1e-3)?;
    let time = scenario::Time { start: 0.0, step: 1e-3, end: None, free_vibration: 3.0 };
    Ok(scenario::Scenario::bridge_and_train(Path::new("bridge.fmu"), Path::new("ec1_1_3dof.fmu"), Default::default(), time))
}
