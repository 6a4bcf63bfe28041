//! The 3D contract through the master: the 27dof train (vehicle FMU) on the calibrated
//! Pontelagoscuro frame (bridge FMU with lateral and roll rows), against the core's monolithic
//! solution of the same equations, and with the lateral coupling off against a planar run.
use std::collections::BTreeMap;
use std::path::Path;
use vbi_core::solve::{monolithic, monolithic_passage, Crossing, ModalBridge, Passage};
use vbi_core::train::Train;
use vbi_core::vehicle::{Contact, ContactSpring, LinearVehicle, Suspensions, VehicleBuilder, VehicleModelKind};
use vbi_core::vehicle3d::Spatial;
use vbi_cosim::master::Coupling;
use vbi_cosim::run::{run, RunOptions, RunResult};
use vbi_cosim::scenario::{Record, Scenario, Time};
use vbi_fe::modal::ModalModel;

const MID: f64 = 29.7;

/// The calibrated frame's modal model with `n` modes (1 % damping), with or without the lateral
/// and roll rows, read back from its text as the bridge FMU reads it; and its first lateral mode.
fn frame_modal(lateral: bool, n: usize) -> (ModalModel, usize) {
    let fr = vbi_frame::Frame::new(vbi_frame::model::pontelagoscuro_calibrated()).unwrap();
    let md = fr.modes(n).unwrap();
    let zeta = vec![0.01; n];
    let m = if lateral { fr.modal_model_3d(&md, &zeta, None) } else { fr.modal_model(&md, &zeta, None) }.unwrap();
    let first_lateral = fr.classify(&md).iter().position(|c| c.kind == vbi_frame::modes::ModeKind::Lateral).unwrap();
    (ModalModel::parse(&m.to_text(), "mem").unwrap(), first_lateral)
}

fn cosim(
    dir: &Path,
    modal: &ModalModel,
    train: &Train,
    model: VehicleModelKind,
    bridge_p: BTreeMap<String, f64>,
    record: &[&str],
) -> RunResult {
    let b = dir.join(format!("b{}.fmu", modal.components()));
    vbi_pack::bridge_fmu(&b, modal, "frame3d", 64, vbi_pack::DEFAULT_MAX_STEP).unwrap();
    let t = dir.join(format!("t_{}.fmu", model.name()));
    vbi_pack::vehicle_fmu(&t, train, &format!("train_{}", model.name()), model, 1.0, vbi_pack::DEFAULT_MAX_STEP).unwrap();
    let p = [("x0".to_string(), 0.0)].into_iter().collect();
    let time = Time { start: 0.0, step: 1e-3, end: Some(1.5), free_vibration: 0.0 };
    let mut s = Scenario {
        coupling: Coupling::default(),
        record: Record { variables: record.iter().map(|s| s.to_string()).collect() },
        ..Scenario::bridge_and_train(&b, &t, p, time)
    };
    s.fmu[0].parameters = bridge_p;
    run(&s, &RunOptions::default()).unwrap()
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

/// max |a − b| / max |b|.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "same number of samples");
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / peak(b)
}

fn crossing(tr: &Train) -> Crossing {
    Crossing { speed: tr.speed, x0: 0.0, dt: 1e-3, t_end: 1.5, newmark: Default::default() }
}

#[test]
fn the_27dof_train_on_the_3d_frame_equals_the_monolithic_3d_solution() {
    // the seed's §8 start: the bridge released from 0.6 × its first (lateral, mass-normalised)
    // mode as the ETR500Y enters at 250 km/h; lateral and roll coupled both ways
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let (modal, j) = frame_modal(true, 20);
    let py = &modal.points.iter().find(|p| p.name == "midspan_y").unwrap().phi;
    let q0 = 0.6;
    let tr = Train::catalogue("train-b").unwrap();
    let rec =
        ["bridge.midspan.w", "bridge.midspan_y.w", "train.contact[1].Fz", "train.contact[1].Fy", "train.contact[1].Mx", "train.car[1].y"];
    let bp = [(format!("mode[{}].q0", j + 1), q0)].into_iter().collect();
    let r = cosim(tmp.path(), &modal, &tr, VehicleModelKind::Spatial, bp, &rec);
    let veh = Spatial.build(&tr, &Suspensions::default()).unwrap();
    let mut q = vec![0.0; modal.n_modes()];
    q[j] = q0;
    let passage = Passage { record_bridge: true, initial_bridge: q, ..Passage::default() };
    let m = monolithic_passage(&ModalBridge::new(modal.clone()), &veh, &crossing(&tr), MID, &passage).unwrap();
    let y_mono: Vec<f64> = m.bridge_x.iter().map(|x| x.iter().zip(py).map(|(a, b)| a * b).sum()).collect();
    let body_y = veh.body_lateral[0].unwrap();
    let col =
        |k: usize, f: &dyn Fn(&Vec<f64>) -> f64| -> Vec<f64> { [&m.force, &m.lateral_force, &m.roll_moment][k].iter().map(f).collect() };
    let checks: [(&str, Vec<f64>); 6] = [
        ("bridge.midspan.w", m.w_obs.clone()),
        ("bridge.midspan_y.w", y_mono),
        ("train.contact[1].Fz", col(0, &|r| r[0])),
        ("train.contact[1].Fy", col(1, &|r| r[0])),
        ("train.contact[1].Mx", col(2, &|r| r[0])),
        ("train.car[1].y", m.u.iter().map(|u| u[body_y]).collect()),
    ];
    let iters = r.iterations.iter().sum::<usize>() as f64 / r.iterations.len() as f64;
    for (name, want) in &checks {
        let got = r.column(name).unwrap();
        let e = rel(&got, want);
        eprintln!("27dof on the 3D frame: {name} peak {:.3e}, rel err {e:.2e} (mean {iters:.2} iterations)", peak(want));
        // the strong iteration stops when every coupled value moves less than atol + rtol·|v|
        // (rtol 1e-8; atol 1e-3 N / N m for the forces): 1e-6 leaves two orders over rtol, and a
        // small force (the lateral ones: a few hundred N) is held to ten times its atol
        let atol = if name.ends_with(".Fy") || name.ends_with(".Mx") { 1e-3 } else { 0.0 };
        let tol = 1e-6f64.max(10.0 * atol / peak(want));
        assert!(e <= tol, "{name}: {e:.2e} > {tol:.1e}");
    }
    // the lateral coupling is really exercised: the bridge starts displaced, the wheels are pushed
    // sideways, the body sways
    assert!((checks[1].1[0] - q0 * py[j]).abs() <= 1e-12, "starts at 0.6 ψ₁(L/2) = {:.3e} m", q0 * py[j]);
    assert!(peak(&checks[3].1) > 100.0, "lateral wheel force {:.1} N", peak(&checks[3].1));
    assert!(peak(&checks[5].1) > 1e-6, "car body sway {:.2e} m", peak(&checks[5].1));
}

/// A spring: sparse relative displacement, stiffness, damping.
type Spring = (Vec<(usize, f64)>, f64, f64);

/// An independent planar oracle of the 27dof model's vertical plane for trains of four-axle
/// vehicles on two bogies: body and bogies bounce and pitch (pitch positive nose up: a point at
/// `a` ahead of the centre moves `z − aθ`), both sides' springs merged: per axle k_p, per bogie
/// k_s (the planar data), body mass from the train, bogie pitch inertia from the lateral data.
fn planar(tr: &Train, d: &Suspensions) -> LinearVehicle {
    let mut mass = Vec::new();
    let mut names = Vec::new();
    let mut springs: Vec<Spring> = Vec::new();
    let mut contacts: Vec<Contact> = tr
        .axles
        .iter()
        .map(|a| Contact::vertical(a.offset - tr.axles[0].offset, a.load, d.for_role(tr.vehicles[a.vehicle].role).wheel_mass))
        .collect();
    let mut bodies = Vec::new();
    for v in 0..tr.vehicles.len() {
        let s = d.for_role(tr.vehicles[v].role);
        let ax = tr.vehicle_axles(v);
        assert_eq!(ax.len(), 4, "four-axle vehicles only");
        let off: Vec<f64> = ax.iter().map(|&i| contacts[i].offset).collect();
        let centres = [0.5 * (off[0] + off[1]), 0.5 * (off[2] + off[3])];
        let xc = 0.5 * (centres[0] + centres[1]);
        let mb = tr.body_mass.as_ref().unwrap()[v];
        let (zb, pb) = (mass.len(), mass.len() + 1);
        mass.extend([mb, mb * s.pitch_gyration_sq]);
        names.extend([format!("car[{}].z", v + 1), format!("car[{}].pitch", v + 1)]);
        bodies.push(Some(zb));
        for (j, c) in centres.iter().enumerate() {
            let (z, p) = (mass.len(), mass.len() + 1);
            mass.extend([s.bogie_mass, s.lateral.unwrap().bogie_inertia[1]]);
            names.extend([format!("bogie{j}.z"), format!("bogie{j}.pitch")]);
            springs.push((vec![(z, 1.0), (zb, -1.0), (pb, xc - c)], s.ks, s.cs));
            for &i in &ax[2 * j..2 * j + 2] {
                let a = c - contacts[i].offset;
                contacts[i].springs.push(ContactSpring::vertical(vec![(z, 1.0), (p, -a)], s.kp, s.cp));
            }
        }
    }
    let n = mass.len();
    let (mut k, mut c) = (nalgebra::DMatrix::zeros(n, n), nalgebra::DMatrix::zeros(n, n));
    let all = springs.iter().cloned().chain(contacts.iter().flat_map(|ct| ct.springs.iter().map(|s| (s.g.clone(), s.k, s.c))));
    for (g, kk, cc) in all {
        for &(a, wa) in &g {
            for &(b, wb) in &g {
                k[(a, b)] += kk * wa * wb;
                c[(a, b)] += cc * wa * wb;
            }
        }
    }
    LinearVehicle {
        model: "planar".into(),
        m: nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(mass)),
        c,
        k,
        dof_names: names,
        contacts,
        body_dofs: bodies,
        components: 1,
        body_lateral: vec![],
    }
}

#[test]
fn with_the_lateral_coupling_off_the_27dof_train_on_the_3d_frame_equals_the_planar_run() {
    // the 3D bridge reduced to its vertical track contract (no lateral rows: the vehicle FMU's
    // Fy, Mx stay unconnected and its lateral inputs 0) against the planar oracle, monolithic
    vbi_tests::init_log();
    let tmp = tempfile::tempdir().unwrap();
    let tr = Train::catalogue("train-b").unwrap();
    let na = tr.axles.len();
    let (vertical, _) = frame_modal(false, 20);
    let rec = ["bridge.midspan.w", "train.contact[1].Fz", "train.contact[40].Fz"];
    assert_eq!(na, 40);
    let r = cosim(tmp.path(), &vertical, &tr, VehicleModelKind::Spatial, BTreeMap::new(), &rec);
    let plan = monolithic(&ModalBridge::new(vertical.clone()), &planar(&tr, &Suspensions::default()), &crossing(&tr), MID).unwrap();
    let fz = |k: usize| -> Vec<f64> { plan.force.iter().map(|f| f[k]).collect() };
    for (name, want) in [(rec[0], plan.w_obs.clone()), (rec[1], fz(0)), (rec[2], fz(na - 1))] {
        let e = rel(&r.column(name).unwrap(), &want);
        eprintln!("27dof, lateral off, vs planar: {name} rel err {e:.2e}");
        assert!(e <= 1e-6, "{name}: {e:.2e}");
    }
    // the same train on the bridge with its lateral rows coupled, from rest: a symmetric frame and
    // a centred car excite no lateral or roll motion, so the vertical plane is (nearly) the same
    let (lateral, _) = frame_modal(true, 20);
    let tmp2 = tempfile::tempdir().unwrap();
    let r3 = cosim(tmp2.path(), &lateral, &tr, VehicleModelKind::Spatial, BTreeMap::new(), &["bridge.midspan.w", "bridge.midspan_y.w"]);
    let e = rel(&r3.column("bridge.midspan.w").unwrap(), &plan.w_obs);
    let y = peak(&r3.column("bridge.midspan_y.w").unwrap());
    eprintln!("27dof, lateral on, vs planar: midspan w rel err {e:.2e}, midspan lateral peak {y:.2e} m");
    assert!(e <= 1e-6, "lateral on, no lateral excitation: {e:.2e}");
}
