//! `vbi explain` end to end on files: a passage record written as CSV + TOML sidecar (a truth with
//! a rotational spring at the supports, unknown arrival), and the shipped modal data.
use std::process::Command;
use vbi_update::effects::{Effect, End, RotationalSpring};
use vbi_update::model::BeamWithEffects;
use vbi_update::passage::{simulate, Record};

const TRAIN: &str = "train_type,description,speed_kmh,vehicle,vehicle_kind,axle,position_m,load_kN
t,two coaches,120,1,coach,1,2.5,110
t,two coaches,120,1,coach,2,5.0,110
t,two coaches,120,1,coach,3,21.5,110
t,two coaches,120,1,coach,4,24.0,110
";

#[test]
fn explain_reads_passage_files_and_writes_its_report() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("train.csv"), TRAIN).unwrap();
    let side = format!(
        "data = \"p.csv\"\n[train]\nname = \"{}\"\nmodel = \"sprung-mass\"\nspeed_kmh = 100.0\n[[channel]]\nname = \"w\"\nx = 29.7\nquantity = \"displacement\"\nunit = \"m\"\nsigma = 2e-5\noffset = true\n",
        dir.join("train.csv").display()
    );
    std::fs::write(dir.join("p.toml"), &side).unwrap();
    // the truth's record (first axle 4 m before the bridge at t = 0), written to p.csv
    let base = vbi_fe::spec::BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() };
    let e = RotationalSpring(End::Both);
    let truth = BeamWithEffects { base: base.clone(), effects: vec![&e as &dyn Effect] };
    let n = 900;
    let placeholder: String = (0..n).map(|k| format!("{},0\n", k as f64 * 0.005)).collect();
    std::fs::write(dir.join("p.csv"), format!("time,w\n{placeholder}")).unwrap();
    let rec = Record::from_file(&dir.join("p.toml")).unwrap();
    let w = simulate(&truth.state(&[1.0]).unwrap(), &rec, 100.0 / 3.6, -4.0, n).unwrap();
    let rows: String = w[0].iter().enumerate().map(|(k, v)| format!("{},{}\n", k as f64 * 0.005, v + 5e-4)).collect();
    std::fs::write(dir.join("p.csv"), format!("time,w\n{rows}")).unwrap();
    let out = Command::new(vbi_tests::vbi_exe())
        .args(["explain", "p.toml", "-o", "out", "--effects", "added-mass,rotational-spring-both"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = std::fs::read_to_string(dir.join("out/report.md")).unwrap();
    assert!(md.contains("**rotational-spring-both**"), "{md}");
    assert!(
        dir.join("out/residual_p_toml_w.svg").is_file()
            || std::fs::read_dir(dir.join("out")).unwrap().any(|f| f.unwrap().file_name().to_string_lossy().starts_with("residual_"))
    );
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap()).unwrap();
    let arrival = json["report"]["alignments_final"][0][1]["arrival"].as_f64().unwrap();
    assert!((arrival - 4.0 / (100.0 / 3.6)).abs() <= 0.005, "arrival {arrival}");
    // an unknown effect name is refused before anything is written
    let bad = Command::new(vbi_tests::vbi_exe())
        .args(["explain", "p.toml", "-o", "out2", "--effects", "moon-phase"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("unknown effect 'moon-phase'"));
    assert!(!dir.join("out2").exists());
}

#[test]
fn explain_on_the_shipped_data_writes_tables_and_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let out = Command::new(vbi_tests::vbi_exe()).args(["explain", "-o", "out"]).current_dir(tmp.path()).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in ["report.json", "report.md", "frequencies.svg", "mac_before.svg", "mac_after.svg"] {
        assert!(tmp.path().join("out").join(f).is_file(), "{f}");
    }
}
