//! The subcommands, one module each.
pub mod abcd;
pub mod assess;
pub mod bench;
pub mod bench_eigen;
pub mod bench_python;
pub mod bench_rainflow;
pub mod bench_update;
pub mod explain;
pub mod frame;
pub mod modes;
pub mod mono;
pub mod rainflow;
pub mod run;
pub mod ssp;
pub mod study;

use std::path::Path;
use vbi_cosim::scenario::{Scenario, Time};
use vbi_fe::reference::pontelagoscuro;
use vbi_pack::{DEFAULT_CHANNELS, DEFAULT_MAX_STEP};

/// Build the default scenario's FMUs into `dir` and return the scenario (FMU paths relative to
/// `dir`): EC1 type 1 with 3-DOF cars crossing the 59.4 m Pontelagoscuro equivalent beam
/// (10 modes), dt = 1 ms, strong coupling, until the train has left plus 3 s.
pub fn default_scenario(dir: &Path) -> anyhow::Result<Scenario> {
    let b = dir.join("bridge.fmu");
    let t = dir.join("ec1_1_3dof.fmu");
    vbi_pack::bridge_fmu(&b, &pontelagoscuro().modal()?, "pontelagoscuro_2d", DEFAULT_CHANNELS, DEFAULT_MAX_STEP)?;
    let train = vbi_core::train::Train::catalogue("ec1-1")?;
    vbi_pack::vehicle_fmu(&t, &train, "ec1_1_3dof", vbi_core::vehicle::VehicleModelKind::ThreeDof, 1.0, DEFAULT_MAX_STEP)?;
    let time = Time { start: 0.0, step: 1e-3, end: None, free_vibration: 3.0 };
    Ok(Scenario::bridge_and_train(Path::new("bridge.fmu"), Path::new("ec1_1_3dof.fmu"), Default::default(), time))
}
