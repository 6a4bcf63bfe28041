//! `vbi assess` end to end on the heavy mix (four trains): the report's damages are the mix's sum
//! of the per-passage damages over the years, and bad options are refused.
use std::process::Command;

fn vbi() -> Command {
    Command::new(vbi_tests::vbi_exe())
}

#[test]
fn assess_sums_the_passages_over_the_mix_and_the_years() {
    let dir = tempfile::tempdir().unwrap();
    let out = vbi().args(["assess", "--mix", "heavy", "-o"]).arg(dir.path()).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap()).unwrap();
    let mix: Vec<(String, f64)> = serde_json::from_value(r["mix"]["trains"].clone()).unwrap();
    let results = r["results"].as_array().unwrap();
    assert_eq!(results.len(), 4, "two points × two curves");
    for p in results {
        let per: Vec<(String, f64)> = serde_json::from_value(p["per_passage"].clone()).unwrap();
        let day: f64 = mix.iter().map(|(t, n)| n * per.iter().find(|q| &q.0 == t).unwrap().1).sum();
        let service = p["life"]["service"].as_f64().unwrap();
        assert!(day > 0.0 && (service / (36500.0 * day) - 1.0).abs() < 1e-12, "{p}");
        let past = p["life"]["past"].as_f64().unwrap();
        let rfl = p["life"]["remaining_years"].as_f64().unwrap();
        let expect = if past >= 1.0 { 0.0 } else { (1.0 - past) / (365.0 * day) };
        assert!((rfl - expect).abs() <= 1e-9 * expect.max(1.0), "{p}");
    }
    for f in ["report.md", "stresses.json", "stress_midspan_lower_chord.svg"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let bad = vbi().args(["assess", "--category", "70", "-o"]).arg(dir.path().join("x")).output().unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("detail category 70 does not exist"));
}
