//! `vbi assess` end to end on the heavy mix (four trains): the report's damages are the mix's sum
//! of the per-passage damages over the years, and bad options are refused.
use std::process::Command;

fn vbi() -> Command {
    Command::new(vbi_tests::vbi_exe())
}

#[test]
fn assess_sums_the_passages_over_the_mix_and_the_years() {
    let dir = tempfile::tempdir().unwrap();
    let out = vbi().args(["assess", "--bridge", "2d", "--mix", "heavy", "-o"]).arg(dir.path()).output().unwrap();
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
    for f in ["report.md", "report.html", "stresses.json", "stress_lower_chord.svg"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let bad = vbi().args(["assess", "--category", "70", "-o"]).arg(dir.path().join("x")).output().unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("detail category 70 does not exist"));
}

#[test]
fn the_3d_assessment_reports_every_check_member_and_its_direct_fe_check() {
    let dir = tempfile::tempdir().unwrap();
    let out = vbi().args(["assess", "--mix", "heavy", "-o"]).arg(dir.path()).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap()).unwrap();
    let results = r["results"].as_array().unwrap();
    let members: std::collections::BTreeSet<&str> = results.iter().map(|p| p["member"].as_str().unwrap()).collect();
    let expect = ["diagonal_1", "diagonal_2", "floor_beam", "lower_bracing", "lower_chord", "stringer", "upper_bracing", "upper_chord"];
    assert_eq!(members.into_iter().collect::<Vec<_>>(), expect, "the check members of the model file");
    // five stations × four fibre points × two curves per member
    assert_eq!(results.len(), 8 * 5 * 4 * 2);
    let check = r["direct_check"].as_str().expect("direct FE check reported");
    assert!(check.contains("Direct FE check") && check.contains("points whose peak exceeds"), "{check}");
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for m in expect {
        assert!(md.contains(&format!("| {m} |")), "{m} missing from the report");
    }
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("<table>"));
    assert!(!html.contains("<script") && !html.contains("src=") && !html.contains("href="), "the report must be self-contained");
    // the CSV carries the same numbers as the JSON
    let csv = std::fs::read_to_string(dir.path().join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), results.len() + 1);
    let first = csv.lines().nth(1).unwrap();
    let service: f64 = first.split(',').nth(3).unwrap().parse().unwrap();
    assert!((service - results[0]["life"]["service"].as_f64().unwrap()).abs() <= 1e-12 * service.abs().max(1e-300), "{first}");
    for f in ["damage_ec3.svg", "damage_riveted.svg", "rainflow_stringer.svg", "stress_stringer.svg"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    // a restarted run reuses the cached passages and gives the same numbers
    let cached: Vec<_> = std::fs::read_dir(dir.path().join("cache")).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(cached.len(), 4, "one cached record per train of the mix: {cached:?}");
    let before = std::fs::read_to_string(dir.path().join("results.json")).unwrap();
    let stamp: Vec<_> = cached.iter().map(|p| std::fs::metadata(p).unwrap().modified().unwrap()).collect();
    let again = vbi().args(["assess", "--mix", "heavy", "-o"]).arg(dir.path()).output().unwrap();
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    assert_eq!(std::fs::read_to_string(dir.path().join("results.json")).unwrap(), before);
    let stamp2: Vec<_> = cached.iter().map(|p| std::fs::metadata(p).unwrap().modified().unwrap()).collect();
    assert_eq!(stamp, stamp2, "the cache was reused, not rewritten");
}

#[test]
fn a_mix_file_with_an_unknown_train_or_a_negative_count_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.mix");
    std::fs::write(&m, "vbi-mix,1\ntrain,ec1-5,2\ntrain,ec1-77,1\n").unwrap();
    let out = vbi().args(["assess", "--mix"]).arg(&m).arg("-o").arg(dir.path().join("o")).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown train 'ec1-77'"), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::write(&m, "vbi-mix,1\ntrain,ec1-5,-2\n").unwrap();
    let out = vbi().args(["assess", "--mix"]).arg(&m).arg("-o").arg(dir.path().join("o")).output().unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("m.mix:2") && e.contains("per_day"), "{e}");
}
