//! The master over real FMUs against the core's monolithic solver (same modes, same dt).
use std::path::Path;
use vbi_core::modal::ModalModel;
use vbi_core::solve::{monolithic, Crossing, ModalBridge};
use vbi_core::vehicle::{model_by_name, Suspensions};
use vbi_harness::master::{Coupling, Scheme};
use vbi_harness::run::{run, RunOptions, RunResult};
use vbi_harness::scenario::{Record, Scenario, Time};

const L: f64 = 59.4;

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
    let modal = ModalModel::parse(&vbi_pack::BeamSpec::pontelagoscuro().modal().unwrap().to_text(), "mem").unwrap();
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
    let cpl = Coupling { max_iterations: 1, rtol: 1e-14, predictor: vbi_harness::master::Predictor::Hold, ..Default::default() };
    let sc = scenario(&b, &t, 1e-3, 2.0, cpl, vec![]);
    let e = format!("{:#}", run(&sc, &RunOptions::default()).unwrap_err());
    assert!(e.contains("did not converge at t =") && e.contains("iteration 1") && e.contains("residual"), "{e}");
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
    use vbi_harness::master::Relaxation;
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
    let modal = ModalModel::parse(&vbi_pack::BeamSpec::pontelagoscuro().modal().unwrap().to_text(), "mem").unwrap();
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
