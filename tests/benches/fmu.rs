//! Overhead of the FMI boundary: one communication step of the bridge FMU with 96 channels and
//! 10 modes — set all contact inputs (x, Fz), fmi2DoStep, get all contact outputs (z, vz, az),
//! get (in place) and set the FMU state — through the C ABI, against the same sequence on the
//! model called directly in Rust (the model functions the export layer calls for these lists).
use criterion::{criterion_group, criterion_main, Criterion};
use std::ptr::null_mut;
use vbi_fmi_export::{ExportedModel, StateReader, StateWriter};
use vbi_models::bridge::BridgeModel;
use vbi_tests::*;

const N: usize = 96;

fn bench(c: &mut Criterion) {
    init_log();
    let tmp = tempfile::tempdir().unwrap();
    let b = tmp.path().join("bridge.fmu");
    let modal = vbi_fe::reference::pontelagoscuro().modal().unwrap();
    vbi_pack::bridge_fmu(&b, &modal, "bench", N, 1e-3).unwrap();
    let raw = Raw::open(&b, &tmp.path().join("x"));
    // in the order a master connecting by name sends them: every x, then every Fz
    let xin: Vec<u32> = ["x", "Fz"].iter().flat_map(|f| (1..=N).map(move |i| format!("contact[{i}].{f}"))).map(|n| raw.vr(&n)).collect();
    let outs: Vec<u32> =
        ["z", "vz", "az"].iter().flat_map(|f| (1..=N).map(move |i| format!("contact[{i}].{f}"))).map(|n| raw.vr(&n)).collect();
    let vals: Vec<f64> = (0..N).map(|i| 0.6 * i as f64).chain((0..N).map(|_| 2e5)).collect();
    let mut out = vec![0.0; outs.len()];

    // direct
    let mut m = BridgeModel::new(modal.clone(), "bench", N, 1e-3).unwrap();
    m.exit_initialization_mode(0.0).unwrap();
    let mut w = StateWriter::default();
    let mut t = 0.0;
    c.bench_function("bridge_step_direct_rust", |bch| {
        bch.iter(|| {
            // the calls the export layer makes for these value-reference lists: one slice per field
            m.set_real_range(m.contact_vr(1, 0), &vals[..N]).unwrap();
            m.set_real_range(m.contact_vr(1, 1), &vals[N..]).unwrap();
            m.do_step(t, 1e-3).unwrap();
            for (f, o) in out.chunks_mut(N).enumerate() {
                m.get_real_range(m.contact_vr(1, 2 + f), o);
            }
            w.buf.clear();
            m.save_state(&mut w);
            m.restore_state(&mut StateReader::trusted(&w.buf)).unwrap();
            t += 1e-3;
        })
    });

    // through the C ABI
    let cb = Raw::callbacks();
    let comp = raw.ready("bench", &cb);
    let mut state: sys::fmi2FMUstate = null_mut();
    let mut t = 0.0;
    c.bench_function("bridge_step_fmi_c_abi", |bch| {
        bch.iter(|| unsafe {
            assert_eq!(raw.b.fmi2SetReal(comp, xin.as_ptr(), xin.len(), vals.as_ptr()), 0);
            assert_eq!(raw.b.fmi2DoStep(comp, t, 1e-3, 0), 0);
            assert_eq!(raw.b.fmi2GetReal(comp, outs.as_ptr(), outs.len(), out.as_mut_ptr()), 0);
            assert_eq!(raw.b.fmi2GetFMUstate(comp, &mut state), 0);
            assert_eq!(raw.b.fmi2SetFMUstate(comp, state), 0);
            t += 1e-3;
        })
    });
    unsafe {
        raw.b.fmi2FreeFMUstate(comp, &mut state);
        raw.b.fmi2FreeInstance(comp);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
