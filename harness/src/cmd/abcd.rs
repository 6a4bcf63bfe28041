//! `vbi abcd`: the seed's analyses A–D (ch. 8) on the reconstructed 3D frame — the options, then
//! [`vbi_assess::abcd`] does the work (see there).
use anyhow::Result;
use std::path::PathBuf;
use vbi_assess::abcd::AbcdOptions;
use vbi_core::vehicle::VehicleModelKind;

/// Arguments of `vbi abcd`.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(short, long, default_value = "vbi-abcd")]
    out: PathBuf,
    /// Modes of the 3D bridge.
    #[arg(long, default_value_t = 20)]
    modes: usize,
    /// Communication steps (s) compared; the last is the reference.
    #[arg(long, value_delimiter = ',', default_value = "0.01,0.002,0.0005")]
    steps: Vec<f64>,
    /// Vehicle model of the trains: with 27dof the bridge is the 3D track (lateral and roll
    /// coupled) and starts from --initial-mode1 × its first lateral mode; planar vehicles run on
    /// the vertical track contract from rest.
    #[arg(long, default_value = "27dof")]
    vehicle: VehicleModelKind,
    /// Initial displacement of the first lateral mode, in its mass-normalised coordinate (the
    /// seed's 0.6); spatial vehicles only.
    #[arg(long, default_value_t = 0.6)]
    initial_mode1: f64,
}

/// `vbi abcd`.
pub fn main(a: Args) -> Result<()> {
    vbi_report::claim_output_dir(&a.out)?;
    let opt = AbcdOptions { modes: a.modes, steps: a.steps, vehicle: a.vehicle, initial_mode1: a.initial_mode1 };
    let res = vbi_assess::abcd::run(&opt, &a.out.join("fmus"))?;
    print!("{}", vbi_assess::abcd::write(&res, &a.out)?);
    Ok(())
}
