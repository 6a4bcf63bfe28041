//! `vbi abcd`: the analyses A–D run through the master on the calibrated 3D frame, converge, and
//! order the trains as the seed's values do (C > D > A > B at midspan).
use std::process::Command;

#[test]
fn analyses_a_to_d_converge_and_order_the_trains_as_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(vbi_tests::vbi_exe()).args(["abcd", "--steps", "0.01,0.005", "-o"]).arg(dir.path()).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap()).unwrap();
    assert_eq!(r.len(), 8, "four trains × two steps");
    let w = |t: &str| r.iter().find(|x| x["train"] == t && x["step"] == 0.005).unwrap()["midspan_w_max_m"].as_f64().unwrap();
    let (a, b, c, d) = (w("train-a"), w("train-b"), w("train-c"), w("train-d"));
    assert!(c > d && d > a && a > b, "C {c} D {d} A {a} B {b} (seed: 40 > 28 > 15 > 11 mm)");
    for x in &r {
        let it = x["iterations_per_step"].as_f64().unwrap();
        assert!((1.0..20.0).contains(&it), "{x}");
    }
    assert!(dir.path().join("midspan_w.svg").is_file() && dir.path().join("report.md").is_file());
}
