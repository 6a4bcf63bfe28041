//! Restructurings change no result. The default scenario's `timeseries.csv` and the
//! chapter-7 study table are compared with golden files written by the build before the
//! restructuring (`tests/golden/`, reviewable by eye: every 100th row of the time series, and the
//! table).
//!
//! On the machine that wrote them the outputs were bit-identical (checked with `cmp` on the full
//! files). Here the comparison allows 1e-11 of each column's peak: faer selects SIMD kernels at
//! run time, so a CPU with other vector units may sum in another order (rounding at 1e-16
//! relative, amplified by the eigensolve, the coupling and 8 700 time steps). Measured: when the
//! bridge FMU's output sums were reordered into four lanes (the same sums, another order), the
//! midspan acceleration moved by 1.43e-12 of its peak and no other physical column by more than
//! 1e-14. `master.residual` is the normalised size of the last coupling correction (≤ 1 when
//! converged): a difference of nearly equal values over the tolerance, which the same reordering
//! moved by 1.0e-7; it is compared to 1e-6. The study table is compared as text (two decimals).
use std::path::Path;
use std::process::Command;

fn vbi(args: &[&str], dir: &Path) {
    // the report's date from SOURCE_DATE_EPOCH (a reproducible report, as reproducible builds do)
    let out = Command::new(vbi_tests::vbi_exe()).args(args).current_dir(dir).env("SOURCE_DATE_EPOCH", "1798761600").output().unwrap();
    assert!(out.status.success(), "vbi {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn parse(csv: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = csv.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn default_scenario_time_series_equals_the_golden_file() {
    let tmp = tempfile::tempdir().unwrap();
    vbi(&["run", "-o", "out"], tmp.path());
    let text = std::fs::read_to_string(tmp.path().join("out/timeseries.csv")).unwrap();
    let sub: String = text.lines().enumerate().filter(|(i, _)| *i == 0 || (i - 1) % 100 == 0).map(|(_, l)| format!("{l}\n")).collect();
    let golden =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("golden/default_scenario_every_100th_row.csv")).unwrap();
    let ((h1, got), (h2, want)) = (parse(&sub), parse(&golden));
    assert_eq!(h1, h2, "columns");
    assert_eq!(got.len(), want.len(), "rows (every 100th of {} samples)", text.lines().count() - 1);
    for (k, name) in h1.iter().enumerate() {
        let peak = want.iter().map(|r| r[k].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        let worst = got.iter().zip(&want).map(|(a, b)| (a[k] - b[k]).abs()).fold(0.0, f64::max);
        let allowed = if name == "master.residual" { 1e-6 } else { 1e-11 * peak };
        assert!(worst <= allowed, "{name}: differs by {worst:e} (peak {peak:e})");
    }
}

#[test]
fn study_table_equals_the_golden_file() {
    let tmp = tempfile::tempdir().unwrap();
    vbi(&["study", "-o", "out"], tmp.path());
    let got = std::fs::read_to_string(tmp.path().join("out/table.md")).unwrap();
    let want = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("golden/study_ml_vs_vbi.md")).unwrap();
    assert_eq!(got, want);
}

/// `results.csv` of `vbi assess` against the one written by the build before the assessment
/// became a library (commit b8f67d6): text columns equal, every number within 1e-9 of itself
/// (summation orders that differ between CPUs move a damage by ~1e-13 relative, amplified by the
/// eigensolve and the S-N slope of 5 well below that) or 1e-15 of its column's peak (a zero); on
/// the machine that wrote them the files were identical. With `report`, `report.md` too, as text.
/// Under `--seed-rules` (the seed's chapter 9: full ranges, no dead load, γ = 1), which the
/// results were written with before EN 1993-1-9's rules became the default; the report was
/// rewritten when it gained the rules' section and the dead-load column, and when the riveted
/// curve's cut-off floor became a named rule (off under `--seed-rules`: the numbers unchanged, 2.5e-11).
fn assess_equals_the_golden_file(args: &[&str], golden: &str, report: Option<&str>) {
    let tmp = tempfile::tempdir().unwrap();
    let mut all = vec!["assess", "--no-cache", "-o", "out"];
    all.extend_from_slice(args);
    vbi(&all, tmp.path());
    let got = std::fs::read_to_string(tmp.path().join("out/results.csv")).unwrap();
    let want = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("golden").join(golden)).unwrap();
    if let Some(r) = report {
        let got = std::fs::read_to_string(tmp.path().join("out/report.md")).unwrap();
        let want = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("golden").join(r)).unwrap();
        assert_eq!(got, want, "report.md");
    }
    let rows = |t: &str| -> Vec<Vec<String>> { t.lines().map(|l| l.split(',').map(str::to_string).collect()).collect() };
    let (got, want) = (rows(&got), rows(&want));
    assert_eq!(got.len(), want.len(), "rows");
    assert_eq!(got[0], want[0], "header");
    for k in 0..want[0].len() {
        let num = |r: &[String]| r[k].parse::<f64>().ok();
        let peak = want[1..].iter().filter_map(|r| num(r)).filter(|v| v.is_finite()).map(f64::abs).fold(0.0, f64::max);
        for (g, w) in got[1..].iter().zip(&want[1..]) {
            match (num(g), num(w)) {
                (Some(a), Some(b)) if a.is_finite() && b.is_finite() => {
                    assert!((a - b).abs() <= 1e-9 * b.abs() + 1e-15 * peak, "{} at {}: {a:e} against {b:e}", want[0][k], w[0])
                }
                _ => assert_eq!(g[k], w[k], "{} at {}", want[0][k], w[0]),
            }
        }
    }
}

#[test]
fn assessment_on_the_2d_beam_equals_the_golden_file() {
    assess_equals_the_golden_file(
        &["--bridge", "2d", "--mix", "heavy", "--seed-rules", "--no-monte-carlo"],
        "assess_2d_heavy_results.csv",
        Some("assess_2d_heavy_report.md"),
    );
}

#[test]
fn assessment_on_the_3d_frame_equals_the_golden_file() {
    assess_equals_the_golden_file(
        &["--mix", "heavy", "--no-direct-check", "--seed-rules", "--no-monte-carlo", "--no-bounds"],
        "assess_3d_heavy_results.csv",
        None,
    );
}
