//! `vbi assess` end to end on the heavy mix (four trains): the report's damages are the mix's sum
//! of the per-passage damages over the years, and bad options are refused.
use std::process::Command;

fn vbi() -> Command {
    Command::new(vbi_tests::vbi_exe())
}

#[test]
fn assess_sums_the_passages_over_the_mix_and_the_years() {
    let dir = tempfile::tempdir().unwrap();
    let out = vbi().args(["assess", "--bridge", "2d", "--mix", "heavy", "--no-cache", "-o"]).arg(dir.path()).output().unwrap();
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
    let out = vbi().args(["assess", "--mix", "heavy", "-o"]).arg(dir.path()).arg("--cache").arg(dir.path().join("cache")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap()).unwrap();
    let results = r["results"].as_array().unwrap();
    let members: std::collections::BTreeSet<&str> = results.iter().map(|p| p["member"].as_str().unwrap()).collect();
    let expect = ["diagonal_1", "diagonal_2", "floor_beam", "lower_bracing", "lower_chord", "stringer", "upper_bracing", "upper_chord"];
    assert_eq!(members.into_iter().collect::<Vec<_>>(), expect, "the check members of the model file");
    // five stations × four fibre points × two curves per member
    assert_eq!(results.len(), 8 * 5 * 4 * 2);
    let check = r["direct_check"]["summary"].as_str().expect("direct FE check reported");
    assert!(check.contains("Direct FE check") && check.contains("points whose damage is not zero"), "{check}");
    // every point with damage is checked, and where the modal peak is more than 1 % off the
    // direct run's, the direct run is used
    let checked = r["direct_check"]["points"].as_array().unwrap();
    let damaging: std::collections::BTreeSet<&str> =
        results.iter().filter(|p| p["life"]["service"].as_f64().unwrap() > 0.0).map(|p| p["point"].as_str().unwrap()).collect();
    assert_eq!(checked.len(), damaging.len());
    for c in checked {
        assert!(damaging.contains(c["point"].as_str().unwrap()));
        assert_eq!(c["direct_used"].as_bool().unwrap(), c["error"].as_f64().unwrap() > 0.01, "{c}");
    }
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
    // the model as given and each of its two bounds (web-pinned, cleats-released): three bridges
    let bounds = vbi_frame::model::pontelagoscuro_reconstructed().bounds.len();
    assert_eq!(bounds, 2);
    // the model as given with its speed grid (each train at other speeds), and each bound
    let grid = r["speeds"]["passages"].as_u64().unwrap() as usize;
    assert!(grid >= 4 * 4, "each train at least at two grid speeds and two check speeds");
    assert_eq!(cached.len(), 4 * (1 + bounds) + grid, "one cached record per passage: {cached:?}");
    for c in r["speeds"]["checks"].as_array().unwrap() {
        assert!(c["error"].as_f64().unwrap().is_finite(), "{c}");
    }
    assert!(
        md.contains("## Bounds") && md.contains("| web-pinned: D100 / RFL (years) | cleats-released: D100 / RFL (years) |"),
        "the bounds' table"
    );
    assert!(md.contains("## Remaining life as a band") && md.contains("RFL given survival"), "the Monte Carlo's table");
    assert_eq!(r["monte_carlo"]["bands"].as_array().unwrap().len(), 8 * 2, "a band per member and curve");
    assert_eq!(r["bounds"].as_array().unwrap().len(), bounds);
    sensitivity_holds(&r["sensitivity"], bounds);
    assert!(md.contains("## Sensitivity") && dir.path().join("tornado_ec3.svg").is_file());
    let before = std::fs::read_to_string(dir.path().join("results.json")).unwrap();
    let stamp: Vec<_> = cached.iter().map(|p| std::fs::metadata(p).unwrap().modified().unwrap()).collect();
    let again =
        vbi().args(["assess", "--mix", "heavy", "-o"]).arg(dir.path()).arg("--cache").arg(dir.path().join("cache")).output().unwrap();
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    assert_eq!(std::fs::read_to_string(dir.path().join("results.json")).unwrap(), before);
    let stamp2: Vec<_> = cached.iter().map(|p| std::fs::metadata(p).unwrap().modified().unwrap()).collect();
    assert_eq!(stamp, stamp2, "the cache was reused, not rewritten");
}

/// The sensitivity's properties that must hold whatever the numbers: the parameters varied are
/// those the evidence leaves open, a stronger S-N curve and lighter trains never damage more, a
/// factor's low and high lie on either side of the model's damage for a monotone factor, and the
/// linearisation is checked on every bound.
fn sensitivity_holds(s: &serde_json::Value, bounds: usize) {
    assert!(s["posterior"].as_str().unwrap().contains("evidence"), "{}", s["posterior"]);
    assert_eq!(s["checks"].as_array().unwrap().len(), bounds);
    let factors = s["factors"].as_array().unwrap();
    let fixed: Vec<&str> = s["fixed"].as_array().unwrap().iter().map(|f| f[0].as_str().unwrap()).collect();
    let d = |m: &serde_json::Value| m["service"].as_f64().unwrap();
    let mut model = 0;
    for f in factors {
        let name = f["name"].as_str().unwrap();
        assert!(!fixed.contains(&name), "{name} is fixed by the evidence but varied");
        model += f["kind"].as_str().unwrap().starts_with("model parameter") as usize;
        for w in f["swings"].as_array().unwrap() {
            let (base, high) = (d(&w["base"]), d(&w["high"]));
            match name {
                "mean S-N curve" => assert!(high <= base, "{w}"),
                "S-N scatter" | "traffic load level" => {
                    let low = d(&w["low"]);
                    let (weak, strong) = if name == "S-N scatter" { (low, high) } else { (high, low) };
                    assert!(strong <= base && base <= weak, "{name}: {w}");
                }
                _ => {}
            }
        }
    }
    assert!(model > 0 && !fixed.is_empty(), "some parameters varied, some fixed by the evidence");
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

#[test]
fn the_speed_grid_is_verified_against_passages_at_every_step_of_the_speed() {
    // two trains on the 2D beam; the grid's expected damage over the passages' speed scatter
    // against the one over passages every 0.02 of the catalogue speed (11 a train)
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("two.mix");
    std::fs::write(&m, "vbi-mix,1\ntrain,ec1-2,12\ntrain,ec1-5,7\n").unwrap();
    let out = vbi()
        .args(["assess", "--bridge", "2d", "--mix"])
        .arg(&m)
        .args(["--verify-speed-grid", "0.02", "-o"])
        .arg(dir.path().join("o"))
        .arg("--cache")
        .arg(dir.path().join("cache"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/results.json")).unwrap()).unwrap();
    let g = &r["speeds"];
    let nodes: Vec<f64> = serde_json::from_value(g["nodes"].clone()).unwrap();
    assert!((nodes[0] - 0.9).abs() < 1e-12 && (nodes[nodes.len() - 1] - 1.1).abs() < 1e-12, "1 ± 2 cov: {nodes:?}");
    let verified = g["verified"].as_array().unwrap();
    assert_eq!(verified.len(), 4, "two members × two curves");
    for v in verified {
        assert_eq!(v["against"], 11, "{v}");
        let (coarse, dense) = (v["coarse"].as_f64().unwrap(), v["refined"].as_f64().unwrap());
        assert!(dense > 0.0 && (coarse / dense - 1.0).abs() <= 0.01, "the grid within 1 % of the dense passages: {v}");
    }
    // the speed grid's passages are cached beside the catalogue ones: 2 trains × (1 + grid + dense)
    let records = std::fs::read_dir(dir.path().join("cache")).unwrap().count();
    assert_eq!(records, g["passages"].as_u64().unwrap() as usize + 2);
    let md = std::fs::read_to_string(dir.path().join("o/report.md")).unwrap();
    assert!(md.contains("verified against passages at every 0.02 of the catalogue speed (11 speeds a train)"), "the report says so");
    // a spacing coarser than the scatter, or negative, is refused before anything runs
    for bad in ["0.2", "-0.01"] {
        let out = vbi()
            .args(["assess", "--bridge", "2d", &format!("--verify-speed-grid={bad}"), "-o"])
            .arg(dir.path().join("x"))
            .output()
            .unwrap();
        assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--verify-speed-grid"), "{bad}");
        assert!(!dir.path().join("x").exists());
    }
}

/// `vbi assess` on the 2D beam and the heavy mix, into `out`, with the passage cache `cache`.
fn assess_2d(out: &std::path::Path, cache: &std::path::Path, extra: &[&str]) -> std::process::Output {
    vbi().args(["assess", "--bridge", "2d", "--mix", "heavy", "-o"]).arg(out).arg("--cache").arg(cache).args(extra).output().unwrap()
}

#[test]
fn the_net_section_scales_every_stress_and_the_dead_load() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let json = |d: &str| -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(dir.path().join(d)).unwrap()).unwrap() };
    for (out, extra) in [("gross", vec![]), ("net", vec!["--net-section", "1.25"])] {
        let o = assess_2d(&dir.path().join(out), &cache, &[&["--no-monte-carlo"][..], &extra].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (g, n) = (json("gross/results.json"), json("net/results.json"));
    assert_eq!(n["rules"]["net_section"], 1.25);
    for (p, d) in g["dead_load_mpa"].as_object().unwrap() {
        let (dg, dn) = (d.as_f64().unwrap(), n["dead_load_mpa"][p].as_f64().unwrap());
        assert!((dn - 1.25 * dg).abs() <= 1e-12 * dg.abs(), "{p}: {dn} against 1.25 × {dg}");
    }
    let (sg, sn) = (json("gross/stresses.json"), json("net/stresses.json"));
    for (hg, hn) in sg.as_array().unwrap().iter().zip(sn.as_array().unwrap()) {
        for (p, v) in hg["stress_mpa"].as_object().unwrap() {
            for (a, b) in v.as_array().unwrap().iter().zip(hn["stress_mpa"][p].as_array().unwrap()) {
                let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
                assert!((b - 1.25 * a).abs() <= 1e-9 * (1.0 + a.abs()), "{p}: {b} against 1.25 × {a}");
            }
        }
    }
    // more damage on the net section, at least the slope-3 ratio 1.25³ at every damaged point
    for (rg, rn) in g["results"].as_array().unwrap().iter().zip(n["results"].as_array().unwrap()) {
        let (dg, dn) = (rg["life"]["service"].as_f64().unwrap(), rn["life"]["service"].as_f64().unwrap());
        assert!(dn >= 1.25f64.powi(3) * dg * (1.0 - 1e-12), "{}: {dn} against {dg}", rg["point"]);
    }
}

#[test]
fn a_refused_run_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad_vehicles = dir.path().join("v.toml");
    std::fs::write(&bad_vehicles, "[locomotive]\nbogie_mass = -1\n").unwrap();
    let v = bad_vehicles.display().to_string();
    for (case, args) in [
        ("a frame that is not there", vec!["--frame", "/nonexistent/x.frame"]),
        ("bad vehicle data", vec!["--vehicles", v.as_str()]),
        ("a NaN step", vec!["--step", "nan"]),
        ("NaN service years", vec!["--service-years", "nan"]),
        ("negative past years", vec!["--past-years", "-1"]),
        ("a device as the mix", vec!["--mix", "/dev/zero"]),
        ("zero Monte Carlo draws", vec!["--draws", "0"]),
        ("a growth that makes past traffic negative", vec!["--growth=-1.5"]),
        ("a negative load spread", vec!["--load-cov=-0.1"]),
        ("a consequence class that does not exist", vec!["--consequence", "medium"]),
        ("a method that does not exist", vec!["--method", "fail-safe"]),
        ("γ_Ff below 1", vec!["--gamma-ff", "0.5"]),
        ("no S-N scatter", vec!["--sn-sd", "0"]),
        ("a negative speed spread", vec!["--speed-cov=-0.05"]),
        ("a net section larger than the gross", vec!["--net-section", "0.8"]),
        ("an evidence file that is not there", vec!["--evidence", "/nonexistent/e.evidence"]),
    ] {
        let out_dir = dir.path().join("out");
        let out = vbi().arg("assess").args(&args).arg("-o").arg(&out_dir).arg("--cache").arg(dir.path().join("cache")).output().unwrap();
        assert!(!out.status.success(), "{case}");
        assert!(!out_dir.exists(), "{case}: the refused run created {}", out_dir.display());
        assert!(!dir.path().join("cache").exists(), "{case}: the refused run created the cache");
    }
}

#[test]
fn a_pdf_without_a_browser_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let out = vbi()
        .args(["assess", "--bridge", "2d", "--pdf", "-o"])
        .arg(&out_dir)
        .env("VBI_CHROMIUM", dir.path().join("no-such-browser"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--pdf needs a headless Chromium") && err.contains("chromium-headless-shell"), "{err}");
    assert!(!out_dir.exists(), "a refused run writes nothing");
}

#[test]
fn a_corrupt_or_foreign_cache_record_is_recomputed_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let (out, cache) = (dir.path().join("out"), dir.path().join("cache"));
    // the catalogue speeds only: one record per train (the speed grid's are other records)
    const NOMINAL: [&str; 2] = ["--speed-cov", "0"];
    let first = assess_2d(&out, &cache, &NOMINAL);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let results = std::fs::read_to_string(out.join("results.json")).unwrap();
    let mut records: Vec<_> = std::fs::read_dir(&cache).unwrap().map(|e| e.unwrap().path()).collect();
    records.sort();
    assert_eq!(records.len(), 4);
    // a flipped bit, a record cut short, another train's record under this one's name, a NaN
    let mut b = std::fs::read(&records[0]).unwrap();
    let k = b.len() - 100;
    b[k] ^= 0x10;
    std::fs::write(&records[0], &b).unwrap();
    let b = std::fs::read(&records[1]).unwrap();
    std::fs::write(&records[1], &b[..b.len() - 8 * 50]).unwrap();
    std::fs::copy(&records[3], &records[2]).unwrap();
    let good3 = std::fs::read(&records[3]).unwrap();
    let again = assess_2d(&out, &cache, &NOMINAL);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{err}");
    for (r, why) in [(&records[0], "checksum"), (&records[1], "bytes where its header needs"), (&records[2], "key is of other inputs")] {
        let name = r.display().to_string();
        assert!(err.lines().any(|l| l.contains(&name) && l.contains(why) && l.contains("recomputing")), "{why}: {err}");
    }
    assert_eq!(std::fs::read_to_string(out.join("results.json")).unwrap(), results, "the same results after recomputing");
    assert_eq!(std::fs::read(&records[3]).unwrap(), good3, "a good record is left alone");
    // the recomputed records verify: a third run reads all four without a warning
    let third = assess_2d(&out, &cache, &NOMINAL);
    assert!(
        third.status.success() && !String::from_utf8_lossy(&third.stderr).contains("warning"),
        "{}",
        String::from_utf8_lossy(&third.stderr)
    );
}

#[test]
fn concurrent_runs_share_one_cache_and_one_output_directory() {
    let dir = tempfile::tempdir().unwrap();
    let (out, cache) = (dir.path().join("out"), dir.path().join("cache"));
    let run = || {
        vbi()
            .args(["assess", "--bridge", "2d", "--mix", "heavy", "-o"])
            .arg(&out)
            .arg("--cache")
            .arg(&cache)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (run(), run());
    for p in [a, b] {
        let o = p.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let left: Vec<String> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(!left.iter().any(|f| f.ends_with(".part")), "no temporary left: {left:?}");
    // the four trains' passages, and their speed grid's for the Monte Carlo
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let grid = r["speeds"]["passages"].as_u64().unwrap() as usize;
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 4 + grid);
}

#[test]
fn a_new_run_removes_what_the_previous_run_wrote_and_only_that() {
    let dir = tempfile::tempdir().unwrap();
    let (out, cache) = (dir.path().join("out"), dir.path().join("cache"));
    assert!(assess_2d(&out, &cache, &["--no-cache"]).status.success());
    assert!(out.join("fmus/ec1_11.fmu").is_file());
    std::fs::write(out.join("my-notes.txt"), "kept").unwrap();
    let m = dir.path().join("one.mix");
    std::fs::write(&m, "vbi-mix,1\ntrain,ec1-5,3\n").unwrap();
    let second = vbi().args(["assess", "--bridge", "2d", "--no-cache", "--mix"]).arg(&m).arg("-o").arg(&out).output().unwrap();
    assert!(second.status.success(), "{}", String::from_utf8_lossy(&second.stderr));
    assert!(!out.join("fmus/ec1_11.fmu").exists(), "the first run's FMU of a train the second run does not have");
    assert!(out.join("fmus/ec1_5.fmu").is_file() && out.join("results.json").is_file());
    assert_eq!(std::fs::read_to_string(out.join("my-notes.txt")).unwrap(), "kept");
}
