//! `vbi bench-eigen`: the lowest modes of the Pontelagoscuro frame, base and refined (every member
//! subdivided until ≥ 80 000 DOFs), by this project's shift-invert Lanczos and by scipy's `eigsh`
//! (ARPACK, shift-invert with SuperLU) on the same matrices (Matrix Market), side by side in one
//! run: time of the eigen-solution (factorisation included, assembly and file reading excluded),
//! peak resident memory of each process, and the largest frequency difference.
//!
//! Each solver runs in its own child process (`vbi frame --matrix-market … --solve-only`, and
//! `bench/scipy_eigsh.py`), so the peak RSS is that process's.
use anyhow::{ensure, Context, Result};
use std::path::PathBuf;

/// Arguments of `vbi bench-eigen`.
#[derive(clap::Args)]
pub struct Args {
    /// Modes.
    #[arg(long, default_value_t = 10)]
    modes: usize,
    /// Refinement factors (members subdivided this many times more); 31 gives > 80 000 DOFs.
    #[arg(long, value_delimiter = ',', default_value = "1,31")]
    refine: Vec<usize>,
    /// Python with scipy (default: the test venv).
    #[arg(long, default_value = ".venv/bin/python")]
    python: PathBuf,
    /// Repetitions (the median is reported).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
}

fn json_of(out: std::process::Output, what: &str) -> Result<serde_json::Value> {
    ensure!(out.status.success(), "{what} failed: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().rev().find(|l| l.starts_with('{')).with_context(|| format!("{what}: no JSON in its output"))?;
    Ok(serde_json::from_str(line)?)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `vbi bench-eigen`.
pub fn main(a: Args) -> Result<()> {
    ensure!(
        a.python.is_file(),
        "{} not found: run scripts/test.sh first (it creates .venv with scipy), or pass --python",
        a.python.display()
    );
    let exe = std::env::current_exe()?;
    let dir = tempfile::tempdir()?;
    let sigma = vbi_frame::lanczos::Options::new(a.modes).shift;
    println!("| model | DOFs | ours (s) | scipy eigsh (s) | scipy/ours | ours peak RSS (MiB) | scipy peak RSS (MiB) | max |Δf|/f |");
    println!("|---|---|---|---|---|---|---|---|");
    for &r in &a.refine {
        let d = dir.path().join(format!("r{r}"));
        let mut ours = Vec::new();
        let mut theirs = Vec::new();
        let (mut rss_o, mut rss_s, mut n, mut df) = (0.0, 0.0, 0u64, 0.0f64);
        for rep in 0..a.repeat.max(1) {
            let mut cmd = std::process::Command::new(&exe);
            cmd.args(["frame", "--modes", &a.modes.to_string(), "--refine", &r.to_string(), "--solve-only"]);
            if rep == 0 {
                cmd.arg("--matrix-market").arg(&d);
            }
            let o = json_of(cmd.output()?, "vbi frame")?;
            let s = json_of(
                std::process::Command::new(&a.python)
                    .arg("bench/scipy_eigsh.py")
                    .arg(&d)
                    .arg(a.modes.to_string())
                    .arg(sigma.to_string())
                    .output()?,
                "scipy eigsh",
            )?;
            ours.push(o["seconds"].as_f64().context("seconds")?);
            theirs.push(s["seconds"].as_f64().context("seconds")?);
            rss_o = o["peak_rss_kib"].as_f64().unwrap_or(0.0) / 1024.0;
            rss_s = s["peak_rss_kib"].as_f64().unwrap_or(0.0) / 1024.0;
            n = o["n"].as_u64().unwrap_or(0);
            let fo: Vec<f64> = serde_json::from_value(o["frequencies_hz"].clone())?;
            let fs: Vec<f64> = serde_json::from_value(s["frequencies_hz"].clone())?;
            df = fo.iter().zip(&fs).map(|(x, y)| (x - y).abs() / y).fold(0.0, f64::max);
        }
        let (to, ts) = (median(ours), median(theirs));
        println!("| refine {r} | {n} | {to:.3} | {ts:.3} | {:.2} | {rss_o:.0} | {rss_s:.0} | {df:.1e} |", ts / to);
    }
    Ok(())
}
