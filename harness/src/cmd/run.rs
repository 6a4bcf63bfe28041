//! `vbi run`: a scenario through the master; writes `timeseries.csv`, `summary.json`, plots.
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use vbi_cosim::run::{run, RunOptions, RunResult};
use vbi_cosim::scenario::Scenario;
use vbi_report::charts::lines;
use vbi_report::{file_stem, table::Table, write_atomic};

/// Arguments of `vbi run`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (default: the built-in scenario).
    scenario: Option<PathBuf>,
    /// Output directory.
    #[arg(short, long, default_value = "vbi-out")]
    out: PathBuf,
    /// The most communication steps the run may take (each records one row of every recorded
    /// variable): a request beyond it is refused before it runs, with what it would cost.
    #[arg(long, default_value_t = vbi_cosim::run::DEFAULT_MAX_STEPS)]
    max_steps: u64,
}

/// The built-in scenario with its FMUs built into `out/fmus`, and its `scenario.toml` written.
fn built_in(out: &Path) -> Result<Scenario> {
    let fdir = out.join("fmus");
    std::fs::create_dir_all(&fdir).with_context(|| format!("creating {}", fdir.display()))?;
    let mut sc = super::default_scenario(&fdir)?;
    let toml_text = toml::to_string_pretty(&sc)?;
    let text = format!(
        "# the built-in default scenario (paths relative to this file's directory)\n{}",
        toml_text.replace("path = \"", "path = \"fmus/")
    );
    write_atomic(&out.join("scenario.toml"), text.as_bytes())?;
    for f in &mut sc.fmu {
        f.path = fdir.join(&f.path);
    }
    eprintln!("default scenario: EC1 type 1 (3-DOF cars) on the 59.4 m Pontelagoscuro equivalent beam; FMUs in {}", fdir.display());
    Ok(sc)
}

/// `vbi run`.
pub fn main(a: Args) -> Result<()> {
    let sc = match &a.scenario {
        Some(p) => Scenario::from_file(p)?,
        None => {
            vbi_report::claim_output_dir(&a.out)?;
            built_in(&a.out)?
        }
    };
    let bar = indicatif::ProgressBar::new_spinner();
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps {msg}") {
        bar.set_style(style);
    }
    let progress = |k: u64, n: Option<u64>, t: f64| {
        if let Some(n) = n {
            bar.set_length(n);
        }
        bar.set_position(k);
        if k.is_multiple_of(500) {
            bar.set_message(format!("t = {t:.2} s"));
        }
    };
    let r = run(&sc, &RunOptions { progress: Some(&progress), max_steps: a.max_steps });
    bar.finish_and_clear();
    let r = r.with_context(|| match &a.scenario {
        Some(p) => format!("running {}", p.display()),
        None => "running the built-in scenario".into(),
    })?;
    write_outputs(&a.out, &sc, &r, a.scenario.as_deref())?;
    let n = r.iterations.len().max(1) as f64;
    eprintln!(
        "{} steps in {:.2} s wall, {:.2} iterations/step (max {}); outputs in {}",
        r.steps,
        r.wall_s,
        r.iterations.iter().sum::<usize>() as f64 / n,
        r.iterations.iter().max().unwrap_or(&0),
        a.out.display()
    );
    for c in r.columns.iter().skip(1) {
        let col = r.column(c).unwrap_or_default();
        let mx = col.iter().copied().fold(f64::MIN, f64::max);
        let mn = col.iter().copied().fold(f64::MAX, f64::min);
        eprintln!("  {c:<28} min {mn:>12.5e}  max {mx:>12.5e}");
    }
    Ok(())
}

/// Write timeseries.csv, summary.json and plots into `dir` (each file atomically).
pub fn write_outputs(dir: &Path, sc: &Scenario, r: &RunResult, scenario_file: Option<&Path>) -> Result<()> {
    // the scenario and its FMUs are inputs, even where an earlier run wrote them into `dir`
    let mut inputs: Vec<&Path> = sc.fmu.iter().map(|f| f.path.as_path()).collect();
    inputs.extend(scenario_file);
    vbi_report::claim_output_dir_keeping(dir, &inputs)?;
    let table = Table { columns: r.columns.clone(), rows: r.rows.clone() };
    let csv = table.to_csv(",master.iterations,master.residual", |k| {
        let (it, res) = if k == 0 { (0, 0.0) } else { (r.iterations[k - 1], r.residuals[k - 1]) };
        format!(",{it},{res:.3e}")
    });
    write_atomic(&dir.join("timeseries.csv"), csv.as_bytes())?;
    write_atomic(&dir.join("summary.json"), serde_json::to_string_pretty(&summary(sc, r))?.as_bytes())?;
    let t = table.column(0);
    for (k, name) in r.columns.iter().enumerate().skip(1) {
        let (scale, unit) = unit_of(name);
        let ys: Vec<f64> = table.column(k).iter().map(|v| v * scale).collect();
        let plot = lines(name, "time (s)", unit, &[(name, &t, &ys)]);
        write_atomic(&dir.join(format!("{}.svg", file_stem(name))), plot.as_bytes())?;
    }
    let it: Vec<f64> = r.iterations.iter().map(|v| *v as f64).collect();
    let plot = lines("iterations per step", "time (s)", "iterations", &[("iterations", &t[1..], &it)]);
    write_atomic(&dir.join("iterations.svg"), plot.as_bytes())?;
    Ok(())
}

fn summary(sc: &Scenario, r: &RunResult) -> serde_json::Value {
    let mut extremes = serde_json::Map::new();
    for (k, name) in r.columns.iter().enumerate().skip(1) {
        let col: Vec<f64> = r.rows.iter().map(|row| row[k]).collect();
        let (imax, max) = col.iter().enumerate().fold((0, f64::NEG_INFINITY), |a, (i, v)| if *v > a.1 { (i, *v) } else { a });
        let (imin, min) = col.iter().enumerate().fold((0, f64::INFINITY), |a, (i, v)| if *v < a.1 { (i, *v) } else { a });
        extremes.insert(name.clone(), serde_json::json!({"max": max, "t_max": r.rows[imax][0], "min": min, "t_min": r.rows[imin][0]}));
    }
    let n = r.iterations.len().max(1);
    serde_json::json!({
        "scenario": sc,
        "steps": r.steps,
        "wall_time_s": r.wall_s,
        "loop_time_s": r.loop_s,
        "scheme": r.scheme,
        "iterations": {"mean": r.iterations.iter().sum::<usize>() as f64 / n as f64, "max": r.iterations.iter().copied().max().unwrap_or(0), "total": r.iterations.iter().sum::<usize>()},
        "residual": {"max": r.residuals.iter().copied().fold(0.0, f64::max), "note": "max over steps of max_i |ũ_i − u_i| / (atol_i + rtol·|ũ_i|); ≤ 1 means converged"},
        "extremes": extremes,
    })
}

fn unit_of(name: &str) -> (f64, &'static str) {
    if name.ends_with(".w") || name.ends_with("].z") {
        (1e3, "mm (downward)")
    } else if name.ends_with(".a") || name.ends_with(".az") {
        (1.0, "m/s²")
    } else if name.ends_with(".Fz") {
        (1e-3, "kN (downward)")
    } else {
        (1.0, "")
    }
}
