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
    let truth = BeamWithEffects { base: base.clone(), effects: vec![&e as &dyn Effect], frame: None };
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

#[test]
fn explain_on_a_frame_reads_node_and_member_channels_and_finds_the_roller_spring() {
    use vbi_update::frame_passage::{declared_model, FramePassage};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let frame = include_str!("../../crates/vbi-update/tests/data/pratt-30m.frame");
    std::fs::write(dir.join("pratt.frame"), frame).unwrap();
    std::fs::write(dir.join("train.csv"), TRAIN).unwrap();
    let side = "data = \"p.csv\"\n[train]\nname = \"train.csv\"\nmodel = \"sprung-mass\"\nspeed_kmh = 100.0\n\
                [[channel]]\nname = \"w\"\nnode = \"La3\"\nquantity = \"displacement\"\nunit = \"mm\"\nsigma = 0.02\noffset = true\n\
                [[channel]]\nname = \"e\"\nmember = \"LCa0\"\nfibre_yz = [0.0, 0.0]\nquantity = \"strain\"\nunit = \"ue\"\nsigma = 1.0\n";
    std::fs::write(dir.join("p.toml"), side).unwrap();
    // the truth (the roller's spring 10^7.7 N/m, unknown to the file), first axle 4 m before the bridge
    let n = 700;
    let placeholder: String = (0..n).map(|k| format!("{},0,0\n", k as f64 * 0.005)).collect();
    std::fs::write(dir.join("p.csv"), format!("time,w,e\n{placeholder}")).unwrap();
    let rec = Record::from_file(&dir.join("p.toml")).unwrap();
    let spec = vbi_frame::FrameSpec::parse(frame, "pratt.frame").unwrap();
    let fp = std::sync::Arc::new(FramePassage::new(spec, 12, 0.01, std::slice::from_ref(&rec)).unwrap());
    let own = fp.effects();
    let mut truth = declared_model(fp).unwrap();
    truth.effects = vec![own.iter().find(|e| e.name() == "roller-friction").unwrap().as_ref()];
    let s = simulate(&truth.state(&[7.7]).unwrap(), &rec, 100.0 / 3.6, -4.0, n).unwrap();
    let rows: String = (0..n).map(|k| format!("{},{},{}\n", k as f64 * 0.005, 1e3 * s[0][k] + 3.0, 1e6 * s[1][k])).collect();
    std::fs::write(dir.join("p.csv"), format!("time,w,e\n{rows}")).unwrap();
    let out = Command::new(vbi_tests::vbi_exe())
        .args(["explain", "--frame", "pratt.frame", "--frame-modes", "12", "p.toml", "-o", "out"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = std::fs::read_to_string(dir.join("out/report.md")).unwrap();
    assert!(md.contains("**roller-friction**") && md.contains("pratt.frame"), "{md}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap()).unwrap();
    let k = json["report"]["effects"][0][2][0]["value"].as_f64().unwrap();
    assert!((k - 7.7).abs() < 0.01, "log10 k {k}");
    // a channel on a member the frame lacks is refused by file, line and field
    std::fs::write(dir.join("p.toml"), side.replace("LCa0", "LCa9")).unwrap();
    let bad = Command::new(vbi_tests::vbi_exe())
        .args(["explain", "--frame", "pratt.frame", "p.toml", "-o", "out2"])
        .current_dir(dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && err.contains("p.toml:15") && err.contains("channel[2].member"), "{err}");
}

#[test]
fn explain_takes_a_modal_model_file_as_the_declared_bridge_of_passages() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("train.csv"), TRAIN).unwrap();
    // the bridge as the bridge FMU takes it: a modal model file (the 2D beam's first 8 modes, 1 %)
    let damping = vbi_fe::spec::DampingSpec { kind: vbi_fe::spec::DampingKind::Constant, ratio: 0.01, ..Default::default() };
    let spec = vbi_fe::spec::BeamSpec { modes: 8, damping, ..vbi_fe::reference::pontelagoscuro() };
    let beam = spec.beam().unwrap();
    let mm = vbi_fe::modal::ModalModel::from_beam("beam", &beam, 8, &vbi_fe::modal::ModalDamping::Constant(0.01)).unwrap();
    std::fs::write(dir.join("b.modal.csv"), mm.to_text()).unwrap();
    std::fs::write(dir.join("bridge.toml"), "name = \"bridge\"\nmodal_file = \"b.modal.csv\"\n").unwrap();
    let side = "data = \"p.csv\"\n[train]\nname = \"train.csv\"\nmodel = \"sprung-mass\"\nspeed_kmh = 100.0\n\
                [[channel]]\nname = \"a\"\nx = 29.7\nquantity = \"acceleration\"\nunit = \"m/s2\"\nsigma = 0.002\n\
                [[channel]]\nname = \"w\"\nx = 29.7\nquantity = \"displacement\"\nunit = \"m\"\nsigma = 2e-5\n";
    std::fs::write(dir.join("p.toml"), side).unwrap();
    let n = 1200;
    let placeholder: String = (0..n).map(|k| format!("{},0,0\n", k as f64 * 0.005)).collect();
    std::fs::write(dir.join("p.csv"), format!("time,a,w\n{placeholder}")).unwrap();
    let rec = Record::from_file(&dir.join("p.toml")).unwrap();
    // the truth: a 2 mm rail dip at 0.4 L that the file does not know
    let dip = vbi_update::effects::LocalDip::default();
    let truth = BeamWithEffects { base: spec, effects: vec![&dip as &dyn Effect], frame: None };
    let a = simulate(&truth.state(&[0.4, 2e-3]).unwrap(), &rec, 100.0 / 3.6, -4.0, n).unwrap();
    let rows: String = (0..n).map(|k| format!("{},{},{}\n", k as f64 * 0.005, a[0][k], a[1][k])).collect();
    std::fs::write(dir.join("p.csv"), format!("time,a,w\n{rows}")).unwrap();
    let out = Command::new(vbi_tests::vbi_exe())
        .args(["explain", "p.toml", "-m", "bridge.toml", "-o", "out", "--effects", "local-dip,global-stiffness,bridge-damping"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = std::fs::read_to_string(dir.join("out/report.md")).unwrap();
    assert!(md.contains("modal model file") && md.contains("**local-dip**"), "{md}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap()).unwrap();
    let depth = json["report"]["effects"][0][2][1]["value"].as_f64().unwrap();
    assert!((depth - 2e-3).abs() < 0.1e-3, "depth {depth}: {md}");
    // measured modes cannot be explained on a modal model file: said, naming the field
    let bad = Command::new(vbi_tests::vbi_exe()).args(["explain", "-m", "bridge.toml", "-o", "out2"]).current_dir(dir).output().unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && err.contains("modal_file") && err.contains("passage records only"), "{err}");
}
