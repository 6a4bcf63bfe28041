//! `vbi bench-python`: what the Python package costs, side by side in one run.
//!
//! 1. **API overhead**: the same passage (EC1 type 5, 96 axles, 3-DOF cars, on the 2D beam,
//!    dt = 1 ms) through the Rust library (`vbi_assess::passage::simulate`, here) and through
//!    `vbi.Bridge.passage` in Python (`bench/python_passage.py`), the median of `repeat` each.
//! 2. **Ray throughput** (`bench/ray_throughput.py`, with `--ray`): `passages` passages of the
//!    heavy mix's trains at speeds spread over ±10 %, fanned out by `vbi.cluster.run` on a local
//!    Ray cluster of 1 and then 2 workers; passages a second of each, their ratio, and the
//!    per-task overhead (a task's wall time beyond the passages' own time inside it).
use anyhow::{ensure, Context, Result};
use std::path::PathBuf;

/// Arguments of `vbi bench-python`.
#[derive(clap::Args)]
pub struct Args {
    /// Passages timed on each side.
    #[arg(long, default_value_t = 7)]
    repeat: usize,
    /// Also measure Ray's throughput (1 and 2 workers).
    #[arg(long)]
    ray: bool,
    /// Passages of the Ray benchmark.
    #[arg(long, default_value_t = 200)]
    passages: usize,
    /// Python with the vbi package and Ray (default: the test venv).
    #[arg(long, default_value = ".venv/bin/python")]
    python: PathBuf,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `vbi bench-python`.
pub fn main(a: Args) -> Result<()> {
    ensure!(a.python.is_file(), "{} not found: run scripts/test.sh first (it builds the vbi wheel into .venv)", a.python.display());
    ensure!(a.repeat >= 1, "--repeat must be ≥ 1");
    let bridge = vbi_assess::Bridge::new(vbi_assess::BridgeInput::Beam)?;
    let dir = tempfile::tempdir()?;
    let fmu = dir.path().join("bridge.fmu");
    vbi_pack::bridge_fmu(&fmu, &bridge.modal, "pontelagoscuro", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
    let spec = vbi_assess::PassageSpec {
        name: "ec1-5".into(),
        train: vbi_core::train::Train::catalogue("ec1-5")?,
        model: vbi_core::vehicle::VehicleModelKind::ThreeDof,
        vehicles: vbi_core::vehicle::Suspensions::default(),
        step: 1e-3,
        max_steps: vbi_cosim::run::DEFAULT_MAX_STEPS,
        speed_factor: 1.0,
    };
    let mut times = Vec::new();
    for _ in 0..a.repeat {
        let t = std::time::Instant::now();
        vbi_assess::passage::simulate(&fmu, bridge.modal.n_modes(), &spec, dir.path())?;
        times.push(t.elapsed().as_secs_f64());
    }
    let rust = median(times);
    let out = std::process::Command::new(&a.python).arg("bench/python_passage.py").arg(a.repeat.to_string()).output()?;
    ensure!(out.status.success(), "bench/python_passage.py failed: {}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&out.stdout).lines().last().context("no output")?)?;
    let py = j["median_s"].as_f64().context("median_s")?;
    println!("| passage (EC1 type 5, 3-DOF cars, 2D beam, dt = 1 ms) | median of {} (s) | ratio |\n|---|---|---|", a.repeat);
    println!("| Rust library (vbi_assess::passage::simulate) | {rust:.4} | 1 |");
    println!("| Python (vbi.Bridge.passage) | {py:.4} | {:.3} |", py / rust);
    if a.ray {
        let out = std::process::Command::new(&a.python).arg("bench/ray_throughput.py").arg(a.passages.to_string()).output()?;
        ensure!(out.status.success(), "bench/ray_throughput.py failed: {}", String::from_utf8_lossy(&out.stderr));
        print!("\n{}", String::from_utf8_lossy(&out.stdout));
    }
    Ok(())
}
