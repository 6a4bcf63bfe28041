//! `vbi bench-update`: the optimisers on a two-parameter model update, side by side in one run:
//! DE/rand/1/bin, DE-Q, and scipy's `differential_evolution` (polish off, in the test venv) on the
//! same objective — evaluations and wall time to reach the same objective value. The objective is
//! the seed's eq. 6.18 (w₁ = w₂ = 1) of the 59.4 m beam with two effects (uniform added mass and a
//! rotational spring at both supports) against noise-free modes of a truth with added mass +30 %
//! and kr = 10 EI/L: its minimum is 0. scipy calls the very same Rust objective through
//! `vbi objective` (one process, parameters in and values out over a pipe).
use anyhow::{ensure, Context, Result};
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::time::Instant;
use vbi_update::compare::{objective, pair_modes};
use vbi_update::effects::{AddedMass, End, RotationalSpring};
use vbi_update::measured::{Direction, ModalData, Sensor};
use vbi_update::model::{measured_shapes, Model};
use vbi_update::optimize::{minimize, DeOptions};

/// Arguments of `vbi bench-update`.
#[derive(clap::Args)]
pub struct Args {
    /// Python interpreter with scipy (default: .venv/bin/python, made by scripts/test.sh).
    #[arg(long, default_value = ".venv/bin/python")]
    python: PathBuf,
    /// Objective value to reach.
    #[arg(long, default_value_t = 1e-8)]
    target: f64,
    /// Seeds (the median is reported).
    #[arg(long, default_value_t = 5)]
    seeds: u64,
}

/// The truth's modes (4) at seven vertical sensors, noise-free.
fn data(model: &Model) -> ModalData {
    let truth = [0.3, 1.0];
    let mm = model.modal(&truth, 4).expect("the truth builds");
    let l = model.base.span;
    let sensors: Vec<Sensor> =
        (1..=7).map(|k| Sensor { name: format!("S{k}"), x: k as f64 * l / 8.0, y: 0.0, direction: Direction::Vertical }).collect();
    let mut shapes = vec![vec![0.0; 4]; 7];
    let mut phi = vec![0.0; 4];
    for (s, sen) in sensors.iter().enumerate() {
        mm.shape_at(sen.x, &mut phi);
        shapes[s].copy_from_slice(&phi);
    }
    let f = mm.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect();
    ModalData {
        name: "two-parameter update".into(),
        frequency_hz: f,
        damping_ratio: vec![0.02; 4],
        frequency_sigma_hz: None,
        sensors,
        shapes,
        shape_sigma: None,
        statics: vec![],
    }
}

/// Eq. 6.18 of the model at p against the data.
fn h(model: &Model, d: &ModalData, p: &[f64]) -> f64 {
    let Ok(pred) = model.predict(p, d) else { return f64::INFINITY };
    let (shapes, _) = measured_shapes(d);
    objective(&pair_modes(&d.frequency_hz, &shapes, &pred.frequency_hz, &pred.shapes), 1.0, 1.0)
}

/// The problem: the model and the data.
fn problem() -> (AddedMass, RotationalSpring) {
    (AddedMass, RotationalSpring(End::Both))
}

/// `vbi objective`: read parameter vectors (whitespace separated, one per line) from stdin, print
/// the objective of each (for scipy in `vbi bench-update`).
pub fn serve() -> Result<()> {
    let (a, b) = problem();
    let model = Model { base: vbi_fe::reference::pontelagoscuro(), effects: vec![&a, &b] };
    let d = data(&model);
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    for line in stdin.lock().lines() {
        let p: Vec<f64> = line?.split_whitespace().map(|t| t.parse()).collect::<Result<_, _>>().context("parameters")?;
        writeln!(out, "{:e}", h(&model, &d, &p))?;
        out.flush()?;
    }
    Ok(())
}

/// `vbi bench-update`.
pub fn main(a: Args) -> Result<()> {
    ensure!(
        a.python.is_file(),
        "{} not found: run scripts/test.sh first (it creates .venv with scipy), or pass --python",
        a.python.display()
    );
    let (e1, e2) = problem();
    let model = Model { base: vbi_fe::reference::pontelagoscuro(), effects: vec![&e1, &e2] };
    let d = data(&model);
    let (lo, hi) = model.bounds();
    let mut rows = Vec::new();
    for (label, quadratic) in [("DE/rand/1/bin", false), ("DE-Q", true)] {
        let mut runs: Vec<(usize, f64, f64)> = (1..=a.seeds)
            .map(|seed| {
                let o = DeOptions {
                    quadratic,
                    seed,
                    vtr: a.target,
                    vtr1: 0.0,
                    vtr2: 0.0,
                    f_atol: 0.0,
                    max_generations: 2000,
                    ..Default::default()
                };
                let t0 = Instant::now();
                let r = minimize(|p| h(&model, &d, p), &lo, &hi, &o).expect("valid bounds");
                (r.evaluations, t0.elapsed().as_secs_f64(), r.value)
            })
            .collect();
        runs.sort_by_key(|r| r.0);
        rows.push((label.to_string(), runs[runs.len() / 2]));
    }
    eprintln!("running scipy's differential_evolution ...");
    let exe = std::env::current_exe()?;
    let out = std::process::Command::new(&a.python)
        .arg("bench/scipy_de.py")
        .arg(&exe)
        .arg(a.target.to_string())
        .arg(a.seeds.to_string())
        .args(lo.iter().zip(&hi).map(|(l, u)| format!("{l}:{u}")))
        .output()
        .context("running bench/scipy_de.py")?;
    ensure!(out.status.success(), "scipy run failed: {}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    let scipy =
        (j["evaluations"].as_u64().unwrap_or(0) as usize, j["wall_s"].as_f64().unwrap_or(0.0), j["value"].as_f64().unwrap_or(f64::NAN));
    rows.push(("scipy differential_evolution (best1bin, polish off)".into(), scipy));
    let de = rows[0].1 .0 as f64;
    let mut t = format!(
        "Two-parameter update (added mass, rotational spring), objective eq. 6.18 to ≤ {:e}; median of {} seeds\n\n",
        a.target, a.seeds
    );
    t += "| optimiser | evaluations | wall (s) | value | evaluations / DE's |\n|---|---|---|---|---|\n";
    for (label, (n, w, v)) in &rows {
        t += &format!("| {label} | {n} | {w:.3} | {v:.2e} | {:.2} |\n", *n as f64 / de);
    }
    t += "\nscipy's wall time includes the pipe to `vbi objective` for each evaluation.\n";
    println!("{t}");
    Ok(())
}
