//! `vbi abcd`: the analyses A–D run through the master on the calibrated 3D frame with the 27-DOF
//! cars, converge, order the trains as the seed's values do (C > D > A > B at midspan), start from
//! the seed's lateral initial condition and give lateral responses of the bridge and the car bodies.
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
    let y0 = r[0]["midspan_y_start_m"].as_f64().unwrap();
    for x in &r {
        let it = x["iterations_per_step"].as_f64().unwrap();
        assert!((1.0..20.0).contains(&it), "{x}");
        // every crossing starts from the same lateral deflection (0.6 × mode 1, ~1.6 mm here, the
        // seed's "about 1 mm"), the car bodies sway and the lateral motion stays bounded
        assert_eq!(x["midspan_y_start_m"].as_f64().unwrap(), y0);
        assert!(y0.abs() > 5e-4 && y0.abs() < 5e-3, "{y0}");
        assert!(x["car_y_max_m"].as_f64().unwrap() > 1e-6, "{x}");
        assert!(x["midspan_y_max_m"].as_f64().unwrap() < 10.0 * y0.abs(), "{x}");
    }
    for f in ["midspan_w.svg", "midspan_y.svg", "car_a.svg", "report.md"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
}
