//! Fuzzing every file reader on the stable toolchain (`vbi_tests::fuzz`): mutated inputs must
//! never panic, and every refusal must name the file, the line and the field.
//!
//! CI runs a bounded number of cases per reader; for a long run:
//! `VBI_FUZZ_CASES=200000 cargo test --release -p vbi-tests --test fuzz -- --nocapture`.
use std::path::Path;
use vbi_tests::fuzz::{cases, run, Report};

// Every reader is also run over inputs that must not cost more than their size: a request for
// 10¹¹ channels, 10⁹ cosines or 10⁵ divisions per member is refused by its budget before any
// allocation, so the cases here run in milliseconds.

/// Cases per reader in CI (each reader parses in well under a millisecond; the frame file in a
/// few).
const CI_CASES: usize = 3000;

fn check(reader: &str, r: Report) {
    println!("{reader}: {} cases, {} accepted, {} refused, {} failures", r.cases, r.accepted, r.refused, r.failures.len());
    let mut kinds: Vec<String> = Vec::new();
    for (what, input) in &r.failures {
        let head: String = what.chars().take(90).collect();
        let prefix: String = head.chars().take(40).collect();
        if !kinds.iter().any(|k| k.starts_with(&prefix)) {
            kinds.push(head.clone());
            println!("  {what}\n  <<<{}>>>", input.chars().take(600).collect::<String>());
        }
    }
    if let Some((what, input)) = r.failures.first() {
        let shown: String = input.chars().take(1500).collect();
        panic!("{reader}: {} of {} cases failed; the first: {what}\n--- input ---\n{shown}\n---", r.failures.len(), r.cases);
    }
    assert!(r.refused > 0 && r.accepted > 0, "{reader}: the mutations must both keep and break the file ({r:?})");
}

fn seed(name: &str) -> u64 {
    name.bytes().fold(17, |h, b| h.wrapping_mul(31).wrapping_add(b as u64))
}

fn fuzz(reader: &str, file: &str, seeds: &[&str], n: usize, read: impl Fn(&str) -> Result<(), String>) {
    check(reader, run(&[file], seeds, cases(n), seed(reader), read));
}

#[test]
fn frame_files() {
    let a = include_str!("../../crates/vbi-frame/data/pontelagoscuro.calibrated.frame");
    let small = "vbi-frame,1\nname,small\nmaterial,steel,E=2.1e11,nu=0.3,rho=7850\nsection,s,A=0.01,Iy=1e-4,Iz=1e-4,J=1e-5\n\
                 group,g,material=steel\nnode,a,0,0,0\nnode,b,10,0,0\nmember,m,a,b,section=s,group=g,divide=4\n\
                 support,a,hinge\nsupport,b,roller-x\n";
    fuzz("frame", "x.frame", &[a, small], CI_CASES / 3, |t| {
        vbi_frame::FrameSpec::parse(t, "x.frame").map(|_| ()).map_err(|e| e.to_string())
    });
}

#[test]
fn modal_model_files() {
    let beam = vbi_fe::reference::pontelagoscuro().modal().unwrap().to_text();
    let lateral = "vbi-modal,1\nname,3d\nfrequency_hz,3.0,5.0\ndamping_ratio,0.01,0.01\nstation,0,0,0\nstation,10,0.01,0.02\n\
                   station,20,0,0\nlateral,0,0,0\nlateral,10,0.001,0.002\nlateral,20,0,0\nroll,0,0,0\nroll,10,0.0001,0.0\nroll,20,0,0\n\
                   point,mid,0.01,0.02\n";
    fuzz("modal", "b.modal.csv", &[&beam, lateral], CI_CASES, |t| {
        vbi_fe::modal::ModalModel::parse(t, "b.modal.csv").map(|_| ()).map_err(|e| e.to_string())
    });
}

#[test]
fn vehicle_data_files() {
    let v = include_str!("../../crates/vbi-core/data/vehicles.toml");
    fuzz("vehicles", "v.toml", &[v], CI_CASES, |t| {
        vbi_core::vehicle::Suspensions::parse(t, "v.toml").map(|_| ()).map_err(|e| e.to_string())
    });
}

#[test]
fn traffic_mix_files() {
    let m = "vbi-mix,1\nname,my line\ntrain,ec1-1,12\ntrain,ec1-5,7 # comment\ntrain,ec1-8,6\n";
    fuzz("mix", "m.mix", &[m], CI_CASES, |t| {
        vbi_fatigue::damage::TrafficMix::parse_with(t, "m.mix", |n| {
            vbi_core::train::Train::catalogue(n).map(|_| ()).map_err(|e| e.to_string())
        })
        .map(|_| ())
        .map_err(|e| e.to_string())
    });
}

#[test]
fn measured_modes_files() {
    let m = include_str!("../../crates/vbi-update/data/pontelagoscuro.modes.csv");
    fuzz("modes", "m.modes.csv", &[m], CI_CASES, |t| {
        vbi_update::measured::ModalData::parse(t, "m.modes.csv").map(|_| ()).map_err(|e| e.to_string())
    });
}

#[test]
fn stress_history_files() {
    let s = "chord,diagonal\n1.5,2\n-3,4\n7.25,\n0,\n";
    fuzz("stress", "s.csv", &[s], CI_CASES, |t| vbi_fatigue::histories::parse_csv(t, "s.csv").map(|_| ()).map_err(|e| e.to_string()));
}

#[test]
fn train_files() {
    let t = vbi_core::train::Train::catalogue("ec1-5").unwrap().to_csv("mine");
    fuzz("train", "t.csv", &[&t], CI_CASES, |x| vbi_core::train::Train::parse_csv(x, "t.csv").map(|_| ()).map_err(|e| e.to_string()));
}

#[test]
fn track_profile_files() {
    let p = "vbi-track,1\ndips,0.5,18,0.002,1.5\ndip,30,0.001,1.0\ngerman,1.08e-6,1,80,200,7\nsample,0,0\nsample,10,0.001\nsample,20,0\n";
    fuzz("track", "r.profile", &[p], CI_CASES, |t| vbi_core::track::Profile::parse(t, "r.profile").map(|_| ()).map_err(|e| e.to_string()));
}

/// A reader of a file on disk, fuzzed through a scratch file of that name.
fn on_disk(dir: &Path, name: &str, text: &str, read: impl Fn(&Path) -> Result<(), String>) -> Result<(), String> {
    let p = dir.join(name);
    std::fs::write(&p, text).map_err(|e| e.to_string())?;
    read(&p)
}

#[test]
fn scenario_files() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml").display().to_string();
    let s = "[[fmu]]\nname = \"bridge\"\npath = \"bridge.fmu\"\n[[fmu]]\nname = \"train\"\npath = \"train.fmu\"\n[fmu.parameters]\nspeed = 55.0\n\
             [time]\nstart = 0.0\nstep = 0.001\nend = 10.0\nfree_vibration = 3.0\n[coupling]\nscheme = \"strong\"\nmax_iterations = 50\n\
             [[connection]]\nfrom = \"train.contact[1..48]\"\nto = \"bridge.contact[1..48]\"\n";
    fuzz("scenario", &file, &[s], CI_CASES, |t| {
        on_disk(dir.path(), "s.toml", t, |p| vbi_cosim::scenario::Scenario::from_file(p).map(|_| ()).map_err(|e| e.to_string()))
    });
}

#[test]
fn passage_sidecars_and_records() {
    let dir = tempfile::tempdir().unwrap();
    let sidecar = "data = \"p.csv\"\nestimate_speed = false\n[train]\nname = \"ec1-9\"\nmodel = \"sprung-mass\"\nspeed_kmh = 120.0\n\
                   [[channel]]\nname = \"w_mid\"\nx = 29.7\nquantity = \"displacement\"\nunit = \"mm\"\nsigma = 0.02\noffset = true\n\
                   [[channel]]\nname = \"a_mid\"\nx = 29.7\nquantity = \"acceleration\"\nunit = \"g\"\n";
    let csv: String = std::iter::once("time,w_mid,a_mid".to_string())
        .chain((0..40).map(|k| format!("{},{},{}", k as f64 * 0.005, 0.1 * (k as f64 * 0.3).sin(), 0.01 * k as f64)))
        .collect::<Vec<_>>()
        .join("\n");
    let sc_file = dir.path().join("p.toml").display().to_string();
    std::fs::write(dir.path().join("p.csv"), &csv).unwrap();
    // a sidecar's fault may be reported in the data file it names (a channel that is not a column)
    let data_file = dir.path().join("p.csv").display().to_string();
    let r = run(&[&sc_file, &data_file], &[sidecar], cases(CI_CASES / 2), seed("passage sidecar"), |t| {
        on_disk(dir.path(), "p.toml", t, |p| vbi_update::passage::Record::from_file(p).map(|_| ()).map_err(|e| e.to_string()))
    });
    check("passage sidecar", r);
    let dir2 = tempfile::tempdir().unwrap();
    std::fs::write(dir2.path().join("p.toml"), sidecar).unwrap();
    let csv_file = dir2.path().join("p.csv").display().to_string();
    let sc = dir2.path().join("p.toml");
    fuzz("passage csv", &csv_file, &[&csv], CI_CASES / 2, |t| {
        std::fs::write(dir2.path().join("p.csv"), t).map_err(|e| e.to_string())?;
        vbi_update::passage::Record::from_file(&sc).map(|_| ()).map_err(|e| e.to_string())
    });
}

#[test]
fn bridge_spec_files() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("b.toml").display().to_string();
    let s = "name = \"beam\"\nchannels = 48\n[beam]\nspan = 34.0\nei = 9.92e10\nmass_per_length = 11400.0\nelements = 20\nmodes = 4\n";
    fuzz("bridge spec", &file, &[s], CI_CASES / 2, |t| {
        on_disk(dir.path(), "b.toml", t, |p| {
            vbi_pack::BridgeSpec::from_file(p).and_then(|s| s.modal().map(|_| ())).map_err(|e| e.to_string())
        })
    });
}

#[test]
fn evidence_files() {
    let e = include_str!("../../crates/vbi-update/data/pontelagoscuro.evidence");
    fuzz("evidence", "e.evidence", &[e], CI_CASES, |t| {
        vbi_update::evidence::Evidence::parse(t, "e.evidence", |_| Ok((vbi_update::measured::pontelagoscuro(), "m.csv".into())))
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
}

#[test]
fn reconstructed_frame_files() {
    // the vary lines (priors, effects, bearing springs) and the plate sections written back
    let a = include_str!("../../crates/vbi-frame/data/pontelagoscuro.reconstructed.frame");
    fuzz("frame (reconstructed)", "x.frame", &[a], CI_CASES / 3, |t| {
        vbi_frame::FrameSpec::parse(t, "x.frame").map(|_| ()).map_err(|e| e.to_string())
    });
}
