//! The master over real FMUs against the core's monolithic solver (same modes, same dt).
use std::path::{Path, PathBuf};
use vbi_core::solve::{monolithic, Crossing, ModalBridge};
use vbi_core::vehicle::{model_by_name, Suspensions, VehicleModelKind};
use vbi_cosim::master::{Coupling, Scheme};
use vbi_cosim::run::{run, RunOptions, RunResult};
use vbi_cosim::scenario::{Connection, FmuEntry, Record, Scenario, Time};
use vbi_fe::modal::ModalModel;

const L: f64 = vbi_fe::reference::PONTELAGOSCURO_SPAN;

fn scenario(bridge: &Path, train: &Path, dt: f64, end: f64, coupling: Coupling, record: Vec<String>) -> Scenario {
    scenario_x0(bridge, train, dt, end, coupling, record, 0.0)
}

fn scenario_x0(bridge: &Path, train: &Path, dt: f64, end: f64, coupling: Coupling, record: Vec<String>, x0: f64) -> Scenario {
    let p = [("x0".to_string(), x0)].into_iter().collect();
    let time = Time { start: 0.0, step: dt, end: Some(end), free_vibration: 0.0 };
    Scenario { coupling, record: Record { variables: record }, ..Scenario::bridge_and_train(bridge, train, p, time) }
}

struct Compare {
    w_err: f64,
    f_err: f64,
    iterations_mean: f64,
}

/// Co-simulate and compare with the monolithic modal solver at the same dt.
fn compare(train: &str, model: &str, dt: f64, end: f64, coupling: Coupling) -> Compare {
    compare_x0(train, model, dt, end, coupling, 0.0)
}

fn compare_x0(train: &str, model: &str, dt: f64, end: f64, coupling: Coupling, x0: f64) -> Compare {
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let (b, t) = vbi_tests::build(tmp.path(), train, model, 128);
    let tr = vbi_pack::train_by_name_or_file(train).unwrap();
    let na = tr.axles.len();
    let probes = [1, na / 2, na];
    let mut rec = vec!["bridge.midspan.w".to_string()];
    rec.extend(probes.iter().map(|i| format!("train.contact[{i}].Fz")));
    let r: RunResult = run(&scenario_x0(&b, &t, dt, end, coupling, rec, x0), &RunOptions::default()).unwrap();
    // the monolithic reference with the very modal model inside the FMU
    let modal = ModalModel::parse(&vbi_fe::reference::pontelagoscuro().modal().unwrap().to_text(), "mem").unwrap();
    let veh = model_by_name(model).unwrap().build(&tr, &Suspensions::default()).unwrap();
    let cr = Crossing { speed: tr.speed, x0, dt, t_end: end, newmark: Default::default() };
    let m = monolithic(&ModalBridge::new(modal), &veh, &cr, L / 2.0).unwrap();
    let w = r.column("bridge.midspan.w").unwrap();
    assert_eq!(w.len(), m.w_obs.len(), "same number of samples");
    let wmax = m.w_obs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let w_err = w.iter().zip(&m.w_obs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / wmax;
    let mut f_err = 0.0f64;
    for i in probes.iter() {
        let f = r.column(&format!("train.contact[{i}].Fz")).unwrap();
        let q = tr.axles[i - 1].load;
        for (a, row) in f.iter().zip(&m.force) {
            f_err = f_err.max((a - row[i - 1]).abs() / q);
        }
    }
    let iterations_mean = r.iterations.iter().sum::<usize>() as f64 / r.iterations.len() as f64;
    Compare { w_err, f_err, iterations_mean }
}

#[test]
fn strong_coupling_equals_monolithic_sprung_mass() {
    let c = compare("ec1-9", "sprung-mass", 1e-3, 4.0, Coupling::default());
    eprintln!("sprung mass: midspan rel err {:.2e}, force rel err {:.2e}, {:.2} it/step", c.w_err, c.f_err, c.iterations_mean);
    assert!(c.w_err <= 1e-6 && c.f_err <= 1e-6, "w {:.2e} F {:.2e}", c.w_err, c.f_err);
}

#[test]
fn strong_coupling_equals_monolithic_ec1_type1_3dof_and_weak_is_worse() {
    let strong = compare("ec1-1", "3dof", 1e-3, 7.0, Coupling::default());
    eprintln!(
        "EC1-1 3-DOF strong: midspan rel err {:.2e}, force rel err {:.2e}, {:.2} it/step",
        strong.w_err, strong.f_err, strong.iterations_mean
    );
    assert!(strong.w_err <= 1e-6 && strong.f_err <= 1e-6, "w {:.2e} F {:.2e}", strong.w_err, strong.f_err);
    assert!(strong.iterations_mean > 1.0 && strong.iterations_mean < 10.0);
    let weak = |dt: f64| compare("ec1-1", "3dof", dt, 7.0, Coupling { scheme: Scheme::WeakGaussSeidel, ..Default::default() });
    let (w1, w10) = (weak(1e-3), weak(1e-2));
    eprintln!("EC1-1 weak GS: dt 1 ms: w {:.2e} F {:.2e}; dt 10 ms: w {:.2e} F {:.2e}", w1.w_err, w1.f_err, w10.w_err, w10.f_err);
    assert!(w1.f_err > 100.0 * strong.f_err.max(1e-12), "weak coupling must be visibly worse than strong");
    assert!(w10.f_err > w1.f_err, "weak coupling error grows with dt");
}

#[test]
fn a_train_standing_on_the_bridge_at_the_start_time_matches_monolithic() {
    // the initial exchange in initialization mode is iterated to the consistent start accelerations
    let c = compare_x0("ec1-1", "3dof", 1e-3, 3.0, Coupling::default(), 40.0);
    eprintln!("EC1-1 from x0 = 40 m: midspan rel err {:.2e}, force rel err {:.2e}", c.w_err, c.f_err);
    assert!(c.w_err <= 1e-6 && c.f_err <= 1e-6, "w {:.2e} F {:.2e}", c.w_err, c.f_err);
}

#[test]
fn moving_loads_agree_with_core_solver() {
    let c = compare("ec1-5", "moving-load", 1e-3, 5.0, Coupling::default());
    assert!(c.w_err <= 1e-9 && c.f_err == 0.0, "w {:.2e} F {:.2e}", c.w_err, c.f_err);
    // the contact force of a moving load is the static axle load, so one iteration suffices after the predictor
    assert!(c.iterations_mean < 2.5, "{}", c.iterations_mean);
}

#[test]
fn convergence_failure_names_time_iteration_residual_and_writes_no_csv() {
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let (b, t) = vbi_tests::build(tmp.path(), "ec1-1", "3dof", 128);
    let cpl = Coupling { max_iterations: 1, rtol: 1e-14, predictor: vbi_cosim::master::Predictor::Hold, ..Default::default() };
    let sc = scenario(&b, &t, 1e-3, 2.0, cpl, vec![]);
    match run(&sc, &RunOptions::default()) {
        Err(vbi_cosim::error::CosimError::NotConverged { t, iteration, residual, variable, .. }) => {
            assert!((t - 1e-3).abs() < 1e-12 && iteration == 1 && residual > 1.0, "t {t}, iteration {iteration}, residual {residual}");
            assert!(variable.starts_with("train.contact["), "{variable}");
        }
        other => panic!("expected NotConverged, got {:?}", other.map(|r| r.steps)),
    }
    // the CLI leaves no timeseries.csv behind
    let dir = tmp.path().join("out");
    let toml = format!(
        "[[fmu]]\nname = \"bridge\"\npath = \"{}\"\n[[fmu]]\nname = \"train\"\npath = \"{}\"\n[time]\nstep = 0.001\nend = 2.0\n[coupling]\nmax_iterations = 1\nrtol = 1e-14\npredictor = \"hold\"\n",
        b.display(),
        t.display()
    );
    let sp = tmp.path().join("s.toml");
    std::fs::write(&sp, toml).unwrap();
    let out = std::process::Command::new(vbi_tests::vbi_exe()).arg("run").arg(&sp).arg("-o").arg(&dir).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("did not converge at t ="), "{err}");
    assert!(!dir.join("timeseries.csv").exists(), "no CSV may be presented after a failure");
}

#[test]
fn iqn_ils_and_constant_relaxation_converge_to_the_same_solution() {
    use vbi_cosim::master::Relaxation;
    for relaxation in [Relaxation::IqnIls, Relaxation::Constant] {
        let c = compare("ec1-9", "3dof", 1e-3, 3.0, Coupling { relaxation, omega: 0.9, ..Default::default() });
        assert!(c.w_err <= 1e-6 && c.f_err <= 1e-6, "{relaxation:?}: w {:.2e} F {:.2e}", c.w_err, c.f_err);
    }
}

#[test]
fn default_scenario_runs_end_to_end_and_writes_its_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let r = std::process::Command::new(vbi_tests::vbi_exe()).arg("run").arg("-o").arg(&out).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in [
        "timeseries.csv",
        "summary.json",
        "scenario.toml",
        "iterations.svg",
        "bridge_midspan_w.svg",
        "bridge_midspan_a.svg",
        "train_contact_1__Fz.svg",
        "train_car_1__a.svg",
        "fmus/bridge.fmu",
        "fmus/ec1_1_3dof.fmu",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("time,bridge.midspan.w,bridge.midspan.a,train.contact[1].Fz"), "{header}");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let wmax = summary["extremes"]["bridge.midspan.w"]["max"].as_f64().unwrap();
    // the same crossing solved monolithically by the core (dt 1 ms, 10 modes): 25.63 mm
    let t = vbi_core::train::Train::catalogue("ec1-1").unwrap();
    let veh = model_by_name("3dof").unwrap().build(&t, &Suspensions::default()).unwrap();
    let modal = ModalModel::parse(&vbi_fe::reference::pontelagoscuro().modal().unwrap().to_text(), "mem").unwrap();
    let cr = Crossing::until_clear(t.speed, 0.0, 1e-3, L, veh.contacts.last().unwrap().offset, 0.0);
    let m = monolithic(&ModalBridge::new(modal), &veh, &cr, L / 2.0).unwrap();
    assert!((wmax - m.max_w()).abs() <= 1e-6 * m.max_w(), "{wmax} vs {}", m.max_w());
    assert!(summary["iterations"]["mean"].as_f64().unwrap() >= 1.0);
    // the written scenario reproduces the run
    let again = tmp.path().join("again");
    let r =
        std::process::Command::new(vbi_tests::vbi_exe()).arg("run").arg(out.join("scenario.toml")).arg("-o").arg(&again).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(std::fs::read_to_string(again.join("timeseries.csv")).unwrap(), csv);
}

/// EC1 type 1 split at a vehicle boundary into two train FMUs (front and rear half; a train FMU's
/// x0 is its first axle, so the rear half starts at x0 = −(the distance from the front half's first
/// axle to its own)).
fn halves(dir: &Path) -> (PathBuf, PathBuf, PathBuf, usize, usize) {
    use vbi_core::train::{Axle, Train};
    let tr = Train::catalogue("ec1-1").unwrap();
    let split = tr.vehicles.len() / 2;
    let half = |vs: std::ops::Range<usize>| Train {
        name: format!("ec1-1 vehicles {}..{}", vs.start + 1, vs.end),
        axles: tr.axles.iter().filter(|a| vs.contains(&a.vehicle)).map(|a| Axle { vehicle: a.vehicle - vs.start, ..*a }).collect(),
        vehicles: tr.vehicles[vs.clone()].to_vec(),
        ..tr.clone()
    };
    let (a, b) = (half(0..split), half(split..tr.vehicles.len()));
    let (pa, pb) = (dir.join("front.fmu"), dir.join("rear.fmu"));
    vbi_pack::vehicle_fmu(&pa, &a, "ec1_1_front", VehicleModelKind::ThreeDof, 1.0, 1e-3).unwrap();
    vbi_pack::vehicle_fmu(&pb, &b, "ec1_1_rear", VehicleModelKind::ThreeDof, 1.0, 1e-3).unwrap();
    let bridge = dir.join("bridge.fmu");
    vbi_pack::bridge_fmu(&bridge, &vbi_fe::reference::pontelagoscuro().modal().unwrap(), "pontelagoscuro_2d", 128, 1e-3).unwrap();
    (bridge, pa, pb, a.axles.len(), b.axles.len())
}

fn three(bridge: &Path, front: &Path, rear: &Path, na: usize, nb: usize, end: f64) -> Scenario {
    let entry = |name: &str, path: &Path, by_name: bool, x0: Option<f64>| FmuEntry {
        name: name.into(),
        path: path.into(),
        parameters: x0.map(|x| ("x0".to_string(), x)).into_iter().collect(),
        connect_by_name: by_name,
    };
    let axles = vbi_core::train::Train::catalogue("ec1-1").unwrap().axles;
    let rear_x0 = -(axles[na].offset - axles[0].offset);
    Scenario {
        fmu: vec![entry("bridge", bridge, true, None), entry("front", front, true, None), entry("rear", rear, false, Some(rear_x0))],
        time: Time { start: 0.0, step: 1e-3, end: Some(end), free_vibration: 0.0 },
        coupling: Coupling::default(),
        connection: vec![Connection { from: format!("rear.contact[1..{nb}]"), to: format!("bridge.contact[{}..{}]", na + 1, na + nb) }],
        record: Record { variables: vec!["bridge.midspan.w".into(), "front.contact[1].Fz".into(), "rear.contact[1].Fz".into()] },
    }
}

#[test]
fn a_bridge_and_two_train_fmus_strongly_coupled_equal_monolithic() {
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let (b, f, r, na, nb) = halves(tmp.path());
    // long enough for both halves to be on the span together (the rear half enters at ~2.4 s)
    let end = 4.5;
    let res = run(&three(&b, &f, &r, na, nb, end), &RunOptions::default()).unwrap();
    let tr = vbi_core::train::Train::catalogue("ec1-1").unwrap();
    let modal = ModalModel::parse(&vbi_fe::reference::pontelagoscuro().modal().unwrap().to_text(), "mem").unwrap();
    let veh = model_by_name("3dof").unwrap().build(&tr, &Suspensions::default()).unwrap();
    let cr = Crossing { speed: tr.speed, x0: 0.0, dt: 1e-3, t_end: end, newmark: Default::default() };
    let m = monolithic(&ModalBridge::new(modal), &veh, &cr, L / 2.0).unwrap();
    let w = res.column("bridge.midspan.w").unwrap();
    assert_eq!(w.len(), m.w_obs.len(), "same number of samples");
    let wmax = m.w_obs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let w_err = w.iter().zip(&m.w_obs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / wmax;
    let mut f_err = 0.0f64;
    for (col, axle) in [("front.contact[1].Fz", 0), ("rear.contact[1].Fz", na)] {
        let q = tr.axles[axle].load;
        for (a, row) in res.column(col).unwrap().iter().zip(&m.force) {
            f_err = f_err.max((a - row[axle]).abs() / q);
        }
    }
    let it = res.iterations.iter().sum::<usize>() as f64 / res.iterations.len() as f64;
    eprintln!("bridge + 2 train FMUs: midspan rel err {w_err:.2e}, force rel err {f_err:.2e}, {it:.2} it/step");
    assert!(w_err <= 1e-6 && f_err <= 1e-6, "w {w_err:.2e} F {f_err:.2e}");
}

#[test]
fn bad_connections_are_typed_errors() {
    use vbi_cosim::error::CosimError;
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let (b, f, r, na, nb) = halves(tmp.path());
    let base = three(&b, &f, &r, na, nb, 0.1);
    let err = |sc: Scenario| run(&sc, &RunOptions::default()).expect_err("must fail");
    // a variable that does not exist
    let mut sc = base.clone();
    sc.connection[0].to = "bridge.contact[500..520]".into();
    sc.connection[0].from = "rear.contact[1..21]".to_string();
    let e = err(sc);
    assert!(matches!(&e, CosimError::UnknownVariable { variable, .. } if variable == "contact[500..520]"), "{e}");
    // a range that runs past the bridge's 128 channels
    let mut sc = base.clone();
    sc.connection[0].to = format!("bridge.contact[{}..{}]", 128 - nb + 2, 129);
    let e = err(sc);
    assert!(matches!(&e, CosimError::UnknownVariable { variable, .. } if variable == "contact[129].x"), "{e}");
    let mut sc = base.clone();
    sc.connection = vec![Connection { from: "rear.contact[1].Fz".into(), to: "bridge.nothing".into() }];
    assert!(matches!(err(sc), CosimError::UnknownVariable { ref variable, .. } if variable == "nothing"));
    // an unknown instance
    let mut sc = base.clone();
    sc.connection[0].from = "nobody.contact[1..2]".into();
    assert!(matches!(err(sc), CosimError::UnknownInstance { ref instance, .. } if instance == "nobody"));
    // a link from an FMU to itself: no scheme can order it
    let mut sc = base.clone();
    sc.connection.push(Connection { from: "rear.contact[1].Fz".into(), to: "rear.contact[1].z".into() });
    assert!(matches!(err(sc), CosimError::SelfLink { .. } | CosimError::AmbiguousSource { .. }));
    let mut sc = base.clone();
    sc.fmu[2].connect_by_name = true;
    sc.connection.clear();
    sc.connection.push(Connection { from: "rear.contact[5].Fz".into(), to: "rear.contact[5].z".into() });
    let e = err(sc);
    assert!(matches!(e, CosimError::SelfLink { .. } | CosimError::AmbiguousSource { .. }), "{e}");
    // two sources by name for one input
    let mut sc = base.clone();
    sc.fmu[2].connect_by_name = true;
    sc.connection.clear();
    let e = err(sc);
    assert!(matches!(&e, CosimError::AmbiguousSource { input, .. } if input == "bridge.contact[1].x"), "{e}");
    // a duplicate instance name
    let mut sc = base.clone();
    sc.fmu[2].name = "front".into();
    assert!(matches!(err(sc), CosimError::Invalid { ref field, .. } if field == "fmu[1].name"));
    // channel ranges of different lengths
    let mut sc = base;
    sc.connection[0].to = format!("bridge.contact[{}..{}]", na + 1, na + nb + 1);
    assert!(matches!(err(sc), CosimError::Invalid { ref reason, .. } if reason.contains("channels against")));
}

#[test]
fn an_unstable_weak_jacobi_run_is_stopped_with_a_diverged_error() {
    use vbi_cosim::error::CosimError;
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let (b, t) = vbi_tests::build(tmp.path(), "ec1-5", "3dof", 128);
    let cpl = Coupling { scheme: Scheme::WeakJacobi, ..Default::default() };
    let sc = scenario(&b, &t, 1e-3, 14.657, cpl, vec![]);
    assert_eq!(sc.steps_to_end(), Some(14_657), "exactly the steps asked for");
    match run(&sc, &RunOptions::default()) {
        Err(CosimError::Diverged { t, variable, to, from, advice, .. }) => {
            eprintln!("diverged at t = {t}: {variable} {from:e} → {to:e}");
            assert!(t < 5.0 && to >= 1e6 * from && to < 1e100, "caught early, orders of magnitude above the run's scale");
            assert!(advice.contains("strong"), "{advice}");
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("an unstable run finished"),
    }
    // the same crossing under weak Gauss–Seidel is stable and is not flagged; the grid makes
    // exactly the steps asked for (end = 14.657, step = 0.001: 14 657 steps, not 14 658)
    let cpl = Coupling { scheme: Scheme::WeakGaussSeidel, ..Default::default() };
    let r = run(&scenario(&b, &t, 1e-3, 14.657, cpl, vec!["bridge.midspan.w".into()]), &RunOptions::default()).unwrap();
    assert_eq!(r.steps, 14_657);
    assert_eq!(r.rows.last().unwrap()[0], 14.657, "the last sample is at t_end = 14 657·0.001");
}

/// A rail profile in the vehicle FMU's contact law. Strong co-simulation with dipped
/// joints equals the core's monolithic solution with the same profile to ≤ 1e-6; the profile
/// changes the response (the test can fail); no profile = today's FMU (the golden test).
#[test]
fn dipped_joints_in_the_vehicle_fmu_equal_monolithic() {
    use vbi_core::solve::{monolithic_passage, Passage};
    use vbi_core::track::Profile;
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let text = "vbi-track,1\ndips,3.0,12.0,0.002,1.5\n";
    let tr = vbi_core::train::Train::catalogue("ec1-9").unwrap();
    let (b, _) = vbi_tests::build(tmp.path(), "ec1-9", "sprung-mass", 128);
    let t = tmp.path().join("rough.fmu");
    let o = vbi_pack::VehicleOptions {
        model: VehicleModelKind::SprungMass,
        max_step: 1e-3,
        profile: Some((text, "rough.profile")),
        ..Default::default()
    };
    vbi_pack::vehicle_fmu_with(&t, &tr, "ec1_9_rough", &o).unwrap();
    let end = 4.0;
    let sc = scenario(&b, &t, 1e-3, end, Coupling::default(), vec!["bridge.midspan.w".into(), "train.contact[1].Fz".into()]);
    let r = run(&sc, &RunOptions::default()).unwrap();
    let modal = ModalModel::parse(&vbi_fe::reference::pontelagoscuro().modal().unwrap().to_text(), "mem").unwrap();
    let veh = model_by_name("sprung-mass").unwrap().build(&tr, &Suspensions::default()).unwrap();
    let cr = Crossing { speed: tr.speed, x0: 0.0, dt: 1e-3, t_end: end, newmark: Default::default() };
    let rough = Passage { irregularity: Profile::parse(text, "t").unwrap(), ..Passage::default() };
    let m = monolithic_passage(&ModalBridge::new(modal.clone()), &veh, &cr, L / 2.0, &rough).unwrap();
    let smooth = monolithic(&ModalBridge::new(modal), &veh, &cr, L / 2.0).unwrap();
    let w = r.column("bridge.midspan.w").unwrap();
    let f = r.column("train.contact[1].Fz").unwrap();
    let wmax = m.w_obs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let w_err = w.iter().zip(&m.w_obs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / wmax;
    let f_err = f.iter().zip(&m.force).map(|(a, row)| (a - row[0]).abs()).fold(0.0, f64::max) / tr.axles[0].load;
    let effect = m.force.iter().zip(&smooth.force).map(|(a, b)| (a[0] - b[0]).abs()).fold(0.0, f64::max) / tr.axles[0].load;
    eprintln!("dipped joints: FMU vs monolithic w {w_err:.2e}, F {f_err:.2e}; the dips change the force by {effect:.2} of the axle load");
    assert!(w_err <= 1e-6 && f_err <= 1e-6, "w {w_err:.2e} F {f_err:.2e}");
    assert!(effect > 0.05, "the profile must matter");
}

#[test]
fn a_vehicle_fmu_built_from_a_vehicle_data_file_equals_the_monolithic_solution_with_that_data() {
    // freight train EC1 type 7 with its wagons' primary suspension doubled and heavier bogies: the
    // data travel in the FMU (resources/vehicles.toml) and the response changes accordingly
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let (b, _) = vbi_tests::build(tmp.path(), "ec1-7", "3dof", 128);
    let tr = vbi_pack::train_by_name_or_file("ec1-7").unwrap();
    let mut data = Suspensions::default();
    data.wagon.kp *= 2.0;
    data.wagon.bogie_mass = 3000.0;
    let t = tmp.path().join("t7_data.fmu");
    vbi_pack::vehicle_fmu_with(&t, &tr, "ec1_7_data", &vbi_pack::VehicleOptions { data: Some(&data), ..Default::default() }).unwrap();
    let (dt, end) = (1e-3, 2.0);
    let r: RunResult =
        run(&scenario_x0(&b, &t, dt, end, Coupling::default(), vec!["bridge.midspan.w".into()], 0.0), &RunOptions::default()).unwrap();
    let modal = ModalModel::parse(&vbi_fe::reference::pontelagoscuro().modal().unwrap().to_text(), "mem").unwrap();
    let cr = Crossing { speed: tr.speed, x0: 0.0, dt, t_end: end, newmark: Default::default() };
    let with =
        monolithic(&ModalBridge::new(modal.clone()), &model_by_name("3dof").unwrap().build(&tr, &data).unwrap(), &cr, L / 2.0).unwrap();
    let without =
        monolithic(&ModalBridge::new(modal), &model_by_name("3dof").unwrap().build(&tr, &Suspensions::default()).unwrap(), &cr, L / 2.0)
            .unwrap();
    let w = r.column("bridge.midspan.w").unwrap();
    let peak = with.w_obs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let err = w.iter().zip(&with.w_obs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / peak;
    let change = with.w_obs.iter().zip(&without.w_obs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / peak;
    assert!(err <= 1e-6, "FMU with the data file vs monolithic with the same data: {err:.2e}");
    assert!(change > 100.0 * err, "the data change the response ({change:.2e}), beyond the coupling error");
}

#[test]
fn strong_coupling_on_the_3d_frame_equals_the_monolithic_solution_on_its_modal_model() {
    // the calibrated Pontelagoscuro frame, 20 modes, as the bridge FMU; EC1 type 2 with 3-DOF cars
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let fr = vbi_frame::Frame::new(vbi_frame::model::pontelagoscuro_calibrated()).unwrap();
    let md = fr.modes(20).unwrap();
    let modal = fr.modal_model(&md, &[0.01; 20], None).unwrap();
    let b = tmp.path().join("b3d.fmu");
    vbi_pack::bridge_fmu(&b, &modal, "frame3d", 128, vbi_pack::DEFAULT_MAX_STEP).unwrap();
    let tr = vbi_pack::train_by_name_or_file("ec1-2").unwrap();
    let t = tmp.path().join("t2.fmu");
    vbi_pack::vehicle_fmu(&t, &tr, "ec1_2_3dof", VehicleModelKind::ThreeDof, 1.0, vbi_pack::DEFAULT_MAX_STEP).unwrap();
    let (dt, end) = (1e-3, 2.0);
    let r: RunResult = run(
        &scenario_x0(&b, &t, dt, end, Coupling::default(), vec!["bridge.midspan.w".into(), "train.contact[1].Fz".into()], 0.0),
        &RunOptions::default(),
    )
    .unwrap();
    // the monolithic reference with the very modal model inside the FMU (its text, read back)
    let modal = ModalModel::parse(&modal.to_text(), "mem").unwrap();
    let veh = model_by_name("3dof").unwrap().build(&tr, &Suspensions::default()).unwrap();
    let cr = Crossing { speed: tr.speed, x0: 0.0, dt, t_end: end, newmark: Default::default() };
    let m = monolithic(&ModalBridge::new(modal), &veh, &cr, 29.7).unwrap();
    let w = r.column("bridge.midspan.w").unwrap();
    let wmax = m.w_obs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let w_err = w.iter().zip(&m.w_obs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / wmax;
    let f = r.column("train.contact[1].Fz").unwrap();
    let q = tr.axles[0].load;
    let f_err = f.iter().zip(&m.force).map(|(a, row)| (a - row[0]).abs()).fold(0.0, f64::max) / q;
    eprintln!("3D frame: midspan rel err {w_err:.2e}, force rel err {f_err:.2e}");
    assert!(wmax > 1e-3, "the train deflects the frame ({wmax} m)");
    assert!(w_err <= 1e-6 && f_err <= 1e-6, "w {w_err:.2e} F {f_err:.2e}");
}
