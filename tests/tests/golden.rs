//! Issue 9: the restructuring changed no result. The default scenario's `timeseries.csv` and the
//! chapter-7 study table are compared with golden files written by the build before the
//! restructuring (`tests/golden/`, reviewable by eye: every 100th row of the time series, and the
//! table).
//!
//! On the machine that wrote them the outputs were bit-identical (checked with `cmp` on the full
//! files, see the closing note of issue 9). Here the comparison allows 1e-12 of each column's
//! peak: faer selects SIMD kernels at run time, so a CPU with other vector units may sum in another
//! order (rounding at 1e-16 relative, amplified by the eigensolve and 8 700 time steps to well below
//! 1e-12). The study table is compared as text (two decimals).
use std::path::Path;
use std::process::Command;

fn vbi(args: &[&str], dir: &Path) {
    let out = Command::new(vbi_tests::vbi_exe()).args(args).current_dir(dir).output().unwrap();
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
        assert!(worst <= 1e-12 * peak, "{name}: differs by {worst:e} (peak {peak:e})");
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
