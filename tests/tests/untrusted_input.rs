//! Regression tests of what a user or an attacker can hand the readers: each case was a panic, an
//! unbounded allocation, a silent acceptance or a message without its place.
use std::time::Instant;

#[test]
fn a_random_track_takes_a_whole_bounded_number_of_cosines() {
    let row = |n: &str| format!("vbi-track,1\ngerman,1.08e-6,1,80,{n},7\n");
    let parse = |n: &str| vbi_core::track::Profile::parse(&row(n), "rough.profile");
    assert!(parse("200").is_ok());
    for (n, why) in [("1e300", "whole number from 0 to 1e5"), ("1.5", "whole number"), ("-5", "whole number"), ("1e9", "1e5")] {
        let t0 = Instant::now();
        let e = parse(n).unwrap_err().to_string();
        assert!(e.starts_with("rough.profile:2: field 'german[4] (n)'") && e.contains(why), "{n}: {e}");
        assert!(t0.elapsed().as_secs_f64() < 1.0, "{n}: refused before allocating");
    }
    let e = parse("0").unwrap_err().to_string();
    assert!(e.contains("german[4] (n)") && e.contains("1 to 100000"), "{e}");
    // l_max below l_min is named as l_max, on its line
    let e = vbi_core::track::Profile::parse("vbi-track,1\ngerman,1.08e-6,10,5,20,7\n", "r").unwrap_err().to_string();
    assert!(e.starts_with("r:2: field 'german[3] (l_max)'"), "{e}");
}

#[test]
fn a_vehicle_data_error_is_on_its_line() {
    let text = "[locomotive]\nbogie_mass = 3896.0\nwheel_mass = \"heavy\"\n";
    let e = vbi_core::vehicle::Suspensions::parse(text, "v.toml").unwrap_err().to_string();
    assert!(e.starts_with("v.toml:3: field 'wheel_mass'"), "{e}");
}

#[test]
fn a_frame_beyond_the_dof_budget_is_refused_before_meshing() {
    let text = include_str!("../../crates/vbi-frame/data/pontelagoscuro.calibrated.frame");
    let huge: String = text
        .lines()
        .map(|l| {
            if l.starts_with("member,") {
                let kept: Vec<&str> = l.split(',').filter(|f| !f.trim().starts_with("divide=")).collect();
                format!("{},divide=100000\n", kept.join(","))
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let t0 = Instant::now();
    let e = vbi_frame::FrameSpec::parse(&huge, "big.frame").unwrap_err().to_string();
    assert!(e.starts_with("big.frame: ") && e.contains("DOFs") && e.contains("the limit is 2.0e6 DOFs") && e.contains("GB"), "{e}");
    assert!(t0.elapsed().as_secs_f64() < 2.0);
    let mut m = vbi_frame::model::pontelagoscuro_calibrated();
    let e = m.refine(4_294_967_296).unwrap_err().to_string();
    assert!(e.contains("refined 4294967296 times") && e.contains("DOFs"), "{e}");
    assert!(m.refine(2).is_ok());
}

#[test]
fn fewer_model_modes_than_measured_is_an_error_not_a_panic() {
    let fr = vbi_frame::Frame::new(vbi_frame::model::pontelagoscuro_calibrated()).unwrap();
    let md = fr.modes(3).unwrap();
    let data = vbi_update::measured::pontelagoscuro();
    let e = vbi_update::frame::pair_with_data(&fr, &md, &data).unwrap_err().to_string();
    assert!(e.contains("the model has 3 modes and the data 4") && e.contains("compute at least 4"), "{e}");
}

#[test]
fn a_bare_shape_row_and_repeated_rows_are_refused_by_line() {
    let base = "vbi-modes,1\nfrequency_hz,3.0\ndamping_ratio,0.01\npoint,A,10,0,vertical\n";
    let e = |extra: &str| vbi_update::measured::ModalData::parse(&format!("{base}{extra}"), "m.csv").unwrap_err().to_string();
    assert!(e("shape\n").starts_with("m.csv:5: field 'shape'"));
    assert!(e("shape_sigma\n").starts_with("m.csv:5: field 'shape_sigma'"));
    assert!(e("shape,A,1\nshape,A,2\n").contains("second shape row for point 'A' (the first is on line 5)"));
    assert!(e("frequency_hz,4.0\nshape,A,1\n").starts_with("m.csv:5: field 'frequency_hz': given twice (first on line 2)"));
}

/// A passage sidecar and its CSV in a scratch directory.
fn passage(dir: &std::path::Path, channel: &str, data: &str) -> Result<vbi_update::passage::Record, String> {
    let sidecar = format!(
        "data = \"{data}\"\n[train]\nname = \"ec1-9\"\nmodel = \"sprung-mass\"\nspeed_kmh = 120.0\n[[channel]]\nname = \"w\"\nx = 29.7\n{channel}"
    );
    let csv: String = std::iter::once("time,w".to_string())
        .chain((0..40).map(|k| format!("{},{}", k as f64 * 0.005, k as f64)))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("p.csv"), csv).unwrap();
    std::fs::write(dir.join("p.toml"), sidecar).unwrap();
    vbi_update::passage::Record::from_file(&dir.join("p.toml")).map_err(|e| e.to_string())
}

#[test]
fn passage_units_are_converted_or_refused() {
    let dir = tempfile::tempdir().unwrap();
    let ok = |ch: &str| passage(dir.path(), ch, "p.csv").unwrap();
    let m = ok("quantity = \"displacement\"\nunit = \"m\"\nsigma = 0.5\n");
    let mm = ok("quantity = \"displacement\"\nunit = \"mm\"\nsigma = 0.5\n");
    assert_eq!(mm.values[0][7], 7e-3, "mm to m");
    assert_eq!(m.values[0][7], 7.0);
    assert_eq!(mm.channels[0].sigma, Some(0.5e-3), "sigma in the channel's unit, converted");
    let g = ok("quantity = \"acceleration\"\nunit = \"g\"\n");
    assert_eq!(g.values[0][2], 2.0 * 9.806_65);
    let ue = ok("quantity = \"strain\"\nunit = \"µε\"\n");
    assert!((ue.values[0][3] - 3e-6).abs() < 1e-20);
    let bad = |ch: &str| passage(dir.path(), ch, "p.csv").unwrap_err();
    let e = bad("quantity = \"displacement\"\nunit = \"furlong\"\n");
    assert!(e.contains("p.toml:10: field 'channel[1].unit'") && e.contains("'furlong' is not a unit of displacement"), "{e}");
    let e = bad("quantity = \"acceleration\"\nunit = \"mm\"\n");
    assert!(e.contains("channel[1].unit"), "{e}");
    for s in ["0", "-1e-5", "nan"] {
        let e = bad(&format!("quantity = \"displacement\"\nunit = \"m\"\nsigma = {s}\n"));
        assert!(e.contains("p.toml:11: field 'channel[1].sigma'") && e.contains("positive"), "{s}: {e}");
    }
    let e = bad("quantity = \"displacement\"\nunit = \"m\"\ndirection = \"lateral\"\n");
    assert!(e.contains("p.toml:11: field 'channel[1].direction'") && e.contains("a beam's channels (at an x) are vertical"), "{e}");
}

#[test]
fn a_passage_reads_regular_files_only() {
    let dir = tempfile::tempdir().unwrap();
    let t0 = Instant::now();
    let e = passage(dir.path(), "quantity = \"displacement\"\nunit = \"m\"\n", "/dev/zero").unwrap_err();
    assert!(e.contains("field 'data'") && e.contains("not a regular file"), "{e}");
    assert!(t0.elapsed().as_secs_f64() < 1.0);
    let e = passage(dir.path(), "quantity = \"displacement\"\nunit = \"m\"\n", "missing.csv").unwrap_err();
    assert!(e.contains("p.toml:1: field 'data'"), "{e}");
    // a TOML error is on its line, not line 0
    std::fs::write(dir.path().join("q.toml"), "data = \"p.csv\"\n[train]\nname = 3\n").unwrap();
    let e = vbi_update::passage::Record::from_file(&dir.path().join("q.toml")).unwrap_err().to_string();
    assert!(e.contains("q.toml:3: field 'name'"), "{e}");
}

#[test]
fn a_rainflow_file_with_a_bad_column_prints_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("s.csv");
    std::fs::write(&f, "good,bad\n1,2\n3,x\n0,1\n").unwrap();
    let out = std::process::Command::new(vbi_tests::vbi_exe()).arg("rainflow").arg(&f).output().unwrap();
    assert!(!out.status.success());
    assert!(out.stdout.is_empty(), "nothing printed before the error: {}", String::from_utf8_lossy(&out.stdout));
    assert!(String::from_utf8_lossy(&out.stderr).contains("s.csv:3: field 'bad': 'x' is not a number"));
    // an empty and a one-sample history under the repeated residue: no cycles, no panic
    std::fs::write(&f, "one,empty\n5,\n").unwrap();
    let out = std::process::Command::new(vbi_tests::vbi_exe()).args(["rainflow", "--residue", "repeated"]).arg(&f).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("# one: 0 cycles"));
}

/// A run of the bridge and an EC1 type 9 train with the given time settings and train speed.
fn budget_run(end: Option<f64>, step: f64, speed: Option<f64>) -> Result<vbi_cosim::run::RunResult, String> {
    use vbi_cosim::scenario::{Scenario, Time};
    let dir = tempfile::tempdir().unwrap();
    let (b, t) = vbi_tests::build(dir.path(), "ec1-9", "sprung-mass", 48);
    let p = speed.map(|v| ("speed".to_string(), v)).into_iter().collect();
    let sc = Scenario::bridge_and_train(&b, &t, p, Time { start: 0.0, step, end, free_vibration: 0.0 });
    vbi_cosim::run::run(&sc, &vbi_cosim::run::RunOptions::default()).map_err(|e| e.to_string())
}

#[test]
fn a_run_beyond_its_step_budget_is_refused_at_once_with_its_cost() {
    for (end, step, speed, why) in [
        (Some(1e9), 1e-3, None, "time.end = 1000000000 s at time.step = 0.001 s"),
        (Some(10.0), 1e-12, None, "time.step = 0.000000000001 s"),
        (None, 1e-3, Some(0.001 / 3.6), "the slowest contact moves at 2.778e-4 m/s"),
    ] {
        let t0 = Instant::now();
        let e = budget_run(end, step, speed).unwrap_err();
        assert!(
            e.starts_with("the run would be too long (")
                && e.contains(why)
                && e.contains("time steps × ")
                && e.contains("the limit is 1.0e7 time steps; pass --max-steps to raise it"),
            "{e}"
        );
        assert!(t0.elapsed().as_secs_f64() < 20.0, "{why}: refused before it ran ({:.1} s)", t0.elapsed().as_secs_f64());
    }
    assert!(budget_run(Some(0.05), 1e-3, None).is_ok());
    // a train that does not move: our vehicle FMU refuses the speed itself (a third-party one
    // that accepts it gets "time.end is needed: … never leaves the bridge" from the run)
    let e = budget_run(None, 1e-3, Some(0.0)).unwrap_err();
    assert!(e.contains("fmi2SetReal (parameters) failed"), "{e}");
}

#[test]
fn a_channel_range_beyond_the_budget_is_refused_before_it_is_listed() {
    use vbi_cosim::scenario::{Connection, Scenario, Time};
    let dir = tempfile::tempdir().unwrap();
    let (b, t) = vbi_tests::build(dir.path(), "ec1-9", "sprung-mass", 48);
    let mut sc =
        Scenario::bridge_and_train(&b, &t, Default::default(), Time { start: 0.0, step: 1e-3, end: Some(0.01), free_vibration: 0.0 });
    sc.connection = vec![Connection { from: "train.contact[1..99999999999]".into(), to: "bridge.contact[1..99999999999]".into() }];
    let t0 = Instant::now();
    let e = vbi_cosim::run::run(&sc, &vbi_cosim::run::RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("range 1..99999999999") && e.contains("the limit is 10000 channels"), "{e}");
    assert!(t0.elapsed().as_secs_f64() < 10.0);
}
