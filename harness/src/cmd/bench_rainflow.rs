//! `vbi bench-rainflow`: rainflow counting of one 10⁷-sample signal by `vbi-fatigue`, by PyPI
//! `rainflow` (3.2.0) and by `fatpack` (0.7.8), side by side in one run. The signal (a random walk
//! with noise, deterministic) is written once as raw f64 and read by the Python peers; each time
//! covers the count alone (no I/O). The number of cycles and Σn·S³ are compared with `rainflow`'s
//! (the same ASTM E1049 half-cycle residue).
use anyhow::{ensure, Context, Result};
use std::path::PathBuf;
use vbi_fatigue::rainflow::{count, Residue};

/// Arguments of `vbi bench-rainflow`.
#[derive(clap::Args)]
pub struct Args {
    /// Samples.
    #[arg(long, default_value_t = 10_000_000)]
    samples: usize,
    /// Python with rainflow and fatpack (default: the test venv).
    #[arg(long, default_value = ".venv/bin/python")]
    python: PathBuf,
}

/// The benchmark signal: a random walk with white noise on top (xorshift, seed fixed).
pub fn signal(n: usize) -> Vec<f64> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut w = 0.0;
    (0..n)
        .map(|_| {
            w += next();
            w + 3.0 * next()
        })
        .collect()
}

/// `vbi bench-rainflow`.
pub fn main(a: Args) -> Result<()> {
    ensure!(
        a.python.is_file(),
        "{} not found: run scripts/test.sh first (it creates .venv with rainflow and fatpack), or pass --python",
        a.python.display()
    );
    let x = signal(a.samples);
    let dir = tempfile::tempdir()?;
    let f = dir.path().join("signal.f64");
    std::fs::write(&f, x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())?;
    let mut times = Vec::new();
    let mut cycles = Vec::new();
    for _ in 0..3 {
        let t = std::time::Instant::now();
        cycles = count("benchmark signal", &x, Residue::Half)?;
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let ours = times[1];
    let out = std::process::Command::new(&a.python).arg("bench/rainflow_peers.py").arg(&f).output()?;
    ensure!(out.status.success(), "the Python peers failed: {}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&out.stdout).lines().last().context("no output")?)?;
    let (rf, fp) = (j["rainflow_s"].as_f64().context("rainflow_s")?, j["fatpack_s"].as_f64().context("fatpack_s")?);
    let n_ours: f64 = cycles.iter().map(|c| c.count).sum();
    let s3: f64 = cycles.iter().map(|c| c.count * c.range.powi(3)).sum();
    println!("| counter | seconds for {} samples | ratio to vbi-fatigue |\n|---|---|---|", a.samples);
    println!("| vbi-fatigue (median of 3) | {ours:.3} | 1 |");
    println!("| rainflow 3.2.0 (extract_cycles) | {rf:.3} | {:.1} |", rf / ours);
    println!("| fatpack 0.7.8 (find_rainflow_cycles) | {fp:.3} | {:.1} |", fp / ours);
    let n_rf = j["rainflow_cycles"].as_f64().unwrap_or(f64::NAN);
    let s3_rf = j["rainflow_sum_n_s3"].as_f64().unwrap_or(f64::NAN);
    println!("\ncycles: vbi-fatigue {n_ours}, rainflow {n_rf}; Σn·S³ relative difference {:.1e}", ((s3 - s3_rf) / s3_rf).abs());
    Ok(())
}
