//! The FMI C ABI of our FMUs, called directly: the misuse suite (36 cases, one test per case or
//! per pair of closely related cases, numbered `misuse_NN_…`: wrong state, NULL pointers, unknown
//! value references, NaN/Inf, bad step sizes, wrong GUID, missing or corrupt resources, corrupt
//! serialized state, setting an output), the review regressions, and instance independence.
use std::ffi::CString;
use std::ptr::{null, null_mut};
use vbi_tests::*;

const OK: u32 = 0;
const ERROR: u32 = 3;

struct Fx {
    _tmp: tempfile::TempDir,
    bridge: Raw,
    train: Raw,
}

fn fixture() -> Fx {
    init_log();
    let tmp = tempfile::tempdir().unwrap();
    let (b, t) = build(tmp.path(), "ec1-9", "3dof", 8);
    let bridge = Raw::open(&b, &tmp.path().join("b"));
    let train = Raw::open(&t, &tmp.path().join("t"));
    Fx { _tmp: tmp, bridge, train }
}

/// A misuse case: returns (status, instance name whose log must explain it, expected words).
fn check(name: &str, status: u32, want: u32, words: &[&str]) {
    assert_eq!(status, want, "{name}: status");
    let msgs = messages(name).join(" | ").to_lowercase();
    for w in words {
        assert!(msgs.contains(&w.to_lowercase()), "{name}: log should mention '{w}', got: {msgs}");
    }
}

/// An instance of the bridge at the given stage: after instantiation (`init = false`) or after
/// initialization at t = 0.
fn bridge(fx: &Fx, name: &str, init: bool) -> sys::fmi2Component {
    let cb = Raw::callbacks();
    if init {
        fx.bridge.ready(name, &cb)
    } else {
        let c = fx.bridge.instantiate(name, &cb);
        assert!(!c.is_null());
        c
    }
}

/// Instantiate the bridge FMU with `guid`, `resources` and `kind` (1 = co-simulation): must fail
/// with a message containing `words`.
fn instantiate_fails(fx: &Fx, name: &str, kind: u32, guid: Option<&CString>, resources: Option<&CString>, words: &[&str]) {
    let cb = Raw::callbacks();
    let n = CString::new(name).unwrap();
    let g = guid.unwrap_or(&fx.bridge.guid);
    let r = resources.map(|r| r.as_ptr()).unwrap_or(null());
    let c = unsafe { fx.bridge.b.fmi2Instantiate(n.as_ptr(), kind, g.as_ptr(), r, &cb, 0, 1) };
    assert!(c.is_null(), "{name}: instantiation must fail");
    check(name, ERROR, ERROR, words);
}

#[test]
fn misuse_01_wrong_guid() {
    let fx = fixture();
    let bad = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    instantiate_fails(&fx, "m01", 1, Some(&bad), Some(&fx.bridge.res), &["GUID mismatch"]);
}

#[test]
fn misuse_02_missing_resources() {
    let fx = fixture();
    let nores = CString::new("file:///nonexistent/resources").unwrap();
    instantiate_fails(&fx, "m02", 1, None, Some(&nores), &["bridge.modal.csv"]);
}

#[test]
fn misuse_03_corrupt_resources_name_file_line_field() {
    let fx = fixture();
    let cdir = fx.bridge.dir.join("corrupt");
    std::fs::create_dir_all(&cdir).unwrap();
    std::fs::copy(fx.bridge.dir.join("resources/bridge.cfg"), cdir.join("bridge.cfg")).unwrap();
    std::fs::write(cdir.join("bridge.modal.csv"), "vbi-modal,1\ninterpolation,linear\nfrequency_hz,3.7,abc\n").unwrap();
    let uri = CString::new(format!("file://{}", cdir.display())).unwrap();
    instantiate_fails(&fx, "m03", 1, None, Some(&uri), &["bridge.modal.csv:3", "frequency_hz[2]"]);
}

#[test]
fn misuse_04_null_resource_location() {
    let fx = fixture();
    instantiate_fails(&fx, "m04", 1, None, None, &["no resource location"]);
}

#[test]
fn misuse_05_model_exchange_requested() {
    let fx = fixture();
    instantiate_fails(&fx, "m05", 0, None, Some(&fx.bridge.res), &["Co-Simulation"]);
}

#[test]
fn misuse_06_null_callbacks_give_null() {
    let fx = fixture();
    let n = CString::new("m06").unwrap();
    let c = unsafe { fx.bridge.b.fmi2Instantiate(n.as_ptr(), 1, fx.bridge.guid.as_ptr(), fx.bridge.res.as_ptr(), null(), 0, 1) };
    assert!(c.is_null());
}

#[test]
fn misuse_07_null_component_is_an_error_not_a_crash() {
    let fx = fixture();
    let b = &fx.bridge.b;
    unsafe {
        assert_eq!(b.fmi2DoStep(null_mut(), 0.0, 0.1, 1), ERROR);
        assert_eq!(b.fmi2SetupExperiment(null_mut(), 0, 0.0, 0.0, 0, 0.0), ERROR);
        b.fmi2FreeInstance(null_mut());
    }
}

#[test]
fn misuse_08_to_11_calls_before_initialization() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m08", false));
    let vr_z = fx.bridge.vr("contact[1].z");
    let mut v = [0.0f64];
    unsafe {
        check("m08", b.fmi2GetReal(c, &vr_z, 1, v.as_mut_ptr()), ERROR, &["fmi2GetReal is not allowed in state Instantiated"]);
        check("m08", b.fmi2DoStep(c, 0.0, 0.01, 1), ERROR, &["fmi2DoStep is not allowed"]);
        check("m08", b.fmi2ExitInitializationMode(c), ERROR, &["fmi2ExitInitializationMode is not allowed"]);
        check("m08", b.fmi2Terminate(c), ERROR, &["fmi2Terminate is not allowed"]);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_12_non_finite_start_time() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m12", false));
    unsafe {
        check("m12", b.fmi2SetupExperiment(c, 0, 0.0, f64::NAN, 0, 0.0), ERROR, &["startTime"]);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_13_enter_initialization_twice() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m13", false));
    unsafe {
        assert_eq!(b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(b.fmi2EnterInitializationMode(c), OK);
        check("m13", b.fmi2EnterInitializationMode(c), ERROR, &["not allowed in state Initialization"]);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_14_15_unknown_value_references() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m14", true));
    let (bogus, mut v) = (999_999u32, [0.0f64]);
    unsafe {
        check("m14", b.fmi2GetReal(c, &bogus, 1, v.as_mut_ptr()), ERROR, &["unknown value reference 999999"]);
        check("m14", b.fmi2SetReal(c, &bogus, 1, [1.0].as_ptr()), ERROR, &["unknown value reference 999999"]);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_16_17_null_arrays() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m16", true));
    let vr_z = fx.bridge.vr("contact[1].z");
    unsafe {
        check("m16", b.fmi2GetReal(c, &vr_z, 1, null_mut()), ERROR, &["NULL"]);
        check("m16", b.fmi2SetReal(c, null(), 1, [1.0].as_ptr()), ERROR, &["NULL"]);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_18_19_non_finite_inputs() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m18", true));
    let vr_x = fx.bridge.vr("contact[1].x");
    unsafe {
        check("m18", b.fmi2SetReal(c, &vr_x, 1, [f64::NAN].as_ptr()), ERROR, &["not finite"]);
        check("m18", b.fmi2SetReal(c, &vr_x, 1, [f64::INFINITY].as_ptr()), ERROR, &["not finite"]);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_20_to_22_setting_outputs_fixed_and_calculated_parameters() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m20", true));
    let (vr_z, vr_ms, vr_te) = (fx.bridge.vr("contact[1].z"), fx.bridge.vr("max_step"), fx.bridge.vr("track.x_end"));
    unsafe {
        check("m20", b.fmi2SetReal(c, &vr_z, 1, [1.0].as_ptr()), ERROR, &["is an output"]);
        check("m20", b.fmi2SetReal(c, &vr_ms, 1, [0.01].as_ptr()), ERROR, &["fixed after initialization"]);
        check("m20", b.fmi2SetReal(c, &vr_te, 1, [1.0].as_ptr()), ERROR, &["calculated parameter"]);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_23_to_26_bad_step_sizes_and_communication_points() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m23", true));
    unsafe {
        for h in [0.0, -0.01, f64::NAN] {
            check("m23", b.fmi2DoStep(c, 0.0, h, 1), ERROR, &["communicationStepSize"]);
        }
        check("m23", b.fmi2DoStep(c, 0.5, 0.01, 1), ERROR, &["not the current time"]);
        // a drifted communication point is accepted
        assert_eq!(b.fmi2DoStep(c, 1e-17, 0.01, 1), OK);
        assert_eq!(b.fmi2DoStep(c, 0.010000000000000002, 0.01, 1), OK);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_27_to_29_other_types_unsupported_calls_unknown_log_category() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m27", true));
    let vr_z = fx.bridge.vr("contact[1].z");
    let mut iv = [0i32];
    let cat = CString::new("noSuchCategory").unwrap();
    let cats = [cat.as_ptr()];
    unsafe {
        check("m27", b.fmi2GetInteger(c, &vr_z, 1, iv.as_mut_ptr()), ERROR, &["no Integer variables"]);
        check("m27", b.fmi2GetDirectionalDerivative(c, null(), 0, null(), 0, null(), null_mut()), ERROR, &["not supported"]);
        check("m27", b.fmi2SetTime(c, 0.0), ERROR, &["not supported"]);
        check("m27", b.fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()), ERROR, &["unknown log category"]);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_30_31_null_and_foreign_states() {
    let fx = fixture();
    let (b, c) = (&fx.bridge.b, bridge(&fx, "m30", true));
    let mut junk = [0u64; 8];
    unsafe {
        check("m30", b.fmi2SetFMUstate(c, null_mut()), ERROR, &["NULL or not a state"]);
        check("m30", b.fmi2SetFMUstate(c, junk.as_mut_ptr() as *mut _), ERROR, &["not a state"]);
        check("m30", b.fmi2GetFMUstate(c, null_mut()), ERROR, &["NULL"]);
        b.fmi2FreeInstance(c);
    }
}

/// A serialized state of an initialized bridge instance (and the instance, and its state handle).
fn serialized_bridge_state(fx: &Fx, name: &str) -> (sys::fmi2Component, sys::fmi2FMUstate, Vec<u8>) {
    let (b, c) = (&fx.bridge.b, bridge(fx, name, true));
    let mut s: sys::fmi2FMUstate = null_mut();
    let mut size = 0usize;
    unsafe {
        assert_eq!(b.fmi2GetFMUstate(c, &mut s), OK);
        assert_eq!(b.fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        let mut buf = vec![0u8; size];
        assert_eq!(b.fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut _, size), OK);
        (c, s, buf)
    }
}

#[test]
fn misuse_32_corrupt_serialized_states_are_rejected() {
    let fx = fixture();
    let b = &fx.bridge.b;
    let (c, mut s, buf) = serialized_bridge_state(&fx, "m32");
    let size = buf.len();
    let mut bad = buf.clone();
    bad[size / 2] ^= 0x5a;
    let mut out: sys::fmi2FMUstate = null_mut();
    unsafe {
        check("m32", b.fmi2DeSerializeFMUstate(c, bad.as_ptr() as *const _, size, &mut out), ERROR, &["checksum"]);
        check("m32", b.fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const _, size - 9, &mut out), ERROR, &["fmi2DeSerializeFMUstate"]);
        check("m32", b.fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const _, 0, &mut out), ERROR, &["too short"]);
        assert!(out.is_null());
        // 33: serialize into a too small buffer
        let mut small = [0u8; 4];
        check("m32", b.fmi2SerializeFMUstate(c, s, small.as_mut_ptr() as *mut _, 4), ERROR, &["needed"]);
        // after all this the instance still works: restore and step
        assert_eq!(b.fmi2SetFMUstate(c, s), OK);
        assert_eq!(b.fmi2DoStep(c, 0.0, 0.01, 1), OK);
        assert_eq!(b.fmi2FreeFMUstate(c, &mut s), OK);
        assert!(s.is_null());
        // Reset returns to Instantiated
        assert_eq!(b.fmi2Reset(c), OK);
        check("m32", b.fmi2DoStep(c, 0.0, 0.01, 1), ERROR, &["not allowed in state Instantiated"]);
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn misuse_34_a_bridge_state_is_rejected_by_the_train() {
    let fx = fixture();
    let (c, mut s, buf) = serialized_bridge_state(&fx, "m34b");
    let ct = fx.train.ready("m34", &Raw::callbacks());
    let mut out: sys::fmi2FMUstate = null_mut();
    unsafe {
        check("m34", fx.train.b.fmi2DeSerializeFMUstate(ct, buf.as_ptr() as *const _, buf.len(), &mut out), ERROR, &["another GUID"]);
        fx.bridge.b.fmi2FreeFMUstate(c, &mut s);
        fx.bridge.b.fmi2FreeInstance(c);
        fx.train.b.fmi2FreeInstance(ct);
    }
}

#[test]
fn misuse_35_36_train_outputs_parameters_and_all_or_nothing_set() {
    let fx = fixture();
    let t = &fx.train.b;
    let ct = fx.train.ready("m35", &Raw::callbacks());
    let (vr_f, vr_speed, vr_z1) = (fx.train.vr("contact[1].Fz"), fx.train.vr("speed"), fx.train.vr("contact[1].z"));
    unsafe {
        check("m35", t.fmi2SetReal(ct, &vr_f, 1, [1.0].as_ptr()), ERROR, &["is an output"]);
        check("m35", t.fmi2SetReal(ct, &vr_speed, 1, [10.0].as_ptr()), ERROR, &["fixed after initialization"]);
        // a rejected SetReal changes nothing
        let vrs = [vr_z1, vr_f];
        check("m35", t.fmi2SetReal(ct, vrs.as_ptr(), 2, [0.5, 1.0].as_ptr()), ERROR, &["is an output"]);
        let mut zz = [1.0];
        assert_eq!(t.fmi2GetReal(ct, &vr_z1, 1, zz.as_mut_ptr()), OK);
        assert_eq!(zz[0], 0.0, "rejected call must not set contact[1].z");
        t.fmi2FreeInstance(ct);
    }
}

fn run_train(raw: &Raw, name: &str, z: f64, steps: usize) -> Vec<f64> {
    let cb = Raw::callbacks();
    let c = raw.ready(name, &cb);
    let vr_f = raw.vr("contact[3].Fz");
    let vr_z = raw.vr("contact[3].z");
    let mut out = Vec::new();
    unsafe {
        for k in 0..steps {
            assert_eq!(raw.b.fmi2SetReal(c, &vr_z, 1, [z * (k as f64 * 0.05).sin()].as_ptr()), OK);
            assert_eq!(raw.b.fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), OK);
            let mut v = [0.0];
            assert_eq!(raw.b.fmi2GetReal(c, &vr_f, 1, v.as_mut_ptr()), OK);
            out.push(v[0]);
        }
        raw.b.fmi2FreeInstance(c);
    }
    out
}

#[test]
fn two_instances_of_one_vehicle_fmu_are_independent() {
    let fx = fixture();
    let alone_a = run_train(&fx.train, "alone-a", 1e-3, 300);
    let alone_b = run_train(&fx.train, "alone-b", -2e-3, 300);
    assert_ne!(alone_a, alone_b);
    // interleaved in one thread
    let cb = Raw::callbacks();
    let (ca, cbb) = (fx.train.ready("ia", &cb), fx.train.ready("ib", &cb));
    let vr_f = fx.train.vr("contact[3].Fz");
    let vr_z = fx.train.vr("contact[3].z");
    unsafe {
        for k in 0..300 {
            for (c, z, alone) in [(ca, 1e-3, &alone_a), (cbb, -2e-3, &alone_b)] {
                assert_eq!(fx.train.b.fmi2SetReal(c, &vr_z, 1, [z * (k as f64 * 0.05).sin()].as_ptr()), OK);
                assert_eq!(fx.train.b.fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), OK);
                let mut v = [0.0];
                assert_eq!(fx.train.b.fmi2GetReal(c, &vr_f, 1, v.as_mut_ptr()), OK);
                assert_eq!(v[0], alone[k], "interleaved instance differs at step {k}");
            }
        }
        fx.train.b.fmi2FreeInstance(ca);
        fx.train.b.fmi2FreeInstance(cbb);
    }
    // and on two threads at once
    let fx = std::sync::Arc::new(fx);
    let hs: Vec<_> = [(1e-3, "thr-a"), (-2e-3, "thr-b")]
        .into_iter()
        .map(|(z, n)| {
            let fx = fx.clone();
            std::thread::spawn(move || run_train(&fx.train, n, z, 300))
        })
        .collect();
    let r: Vec<Vec<f64>> = hs.into_iter().map(|h| h.join().unwrap()).collect();
    assert_eq!(r[0], alone_a);
    assert_eq!(r[1], alone_b);
}

#[test]
fn rollback_replays_a_step_bit_identically() {
    let fx = fixture();
    let cb = Raw::callbacks();
    let b = &fx.bridge.b;
    let c = fx.bridge.ready("rb", &cb);
    let (vx, vf, vw) = (fx.bridge.vr("contact[1].x"), fx.bridge.vr("contact[1].Fz"), fx.bridge.vr("midspan.w"));
    unsafe {
        assert_eq!(b.fmi2SetReal(c, [vx, vf].as_ptr(), 2, [20.0, 1e5].as_ptr()), OK);
        for k in 0..50 {
            assert_eq!(b.fmi2DoStep(c, k as f64 * 2e-3, 2e-3, 1), OK);
        }
        let mut s: sys::fmi2FMUstate = null_mut();
        assert_eq!(b.fmi2GetFMUstate(c, &mut s), OK);
        let step = |x: f64| {
            assert_eq!(b.fmi2SetReal(c, [vx].as_ptr(), 1, [x].as_ptr()), OK);
            assert_eq!(b.fmi2DoStep(c, 0.1, 5e-3, 0), OK); // sub-stepped: 5 internal steps
            let mut w = [0.0];
            assert_eq!(b.fmi2GetReal(c, &vw, 1, w.as_mut_ptr()), OK);
            w[0]
        };
        let first = step(21.0);
        assert_eq!(b.fmi2SetFMUstate(c, s), OK);
        let other = step(35.0);
        assert_ne!(first, other);
        assert_eq!(b.fmi2SetFMUstate(c, s), OK);
        assert_eq!(step(21.0).to_bits(), first.to_bits());
        // serialize → deserialize into a fresh instance gives the same step
        assert_eq!(b.fmi2SetFMUstate(c, s), OK);
        let mut size = 0;
        assert_eq!(b.fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        let mut buf = vec![0u8; size];
        assert_eq!(b.fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut _, size), OK);
        let c2 = fx.bridge.ready("rb2", &cb);
        let mut s2: sys::fmi2FMUstate = null_mut();
        assert_eq!(b.fmi2DeSerializeFMUstate(c2, buf.as_ptr() as *const _, size, &mut s2), OK);
        assert_eq!(b.fmi2SetFMUstate(c2, s2), OK);
        assert_eq!(b.fmi2SetReal(c2, [vx].as_ptr(), 1, [21.0].as_ptr()), OK);
        assert_eq!(b.fmi2DoStep(c2, 0.1, 5e-3, 0), OK);
        let mut w = [0.0];
        assert_eq!(b.fmi2GetReal(c2, &vw, 1, w.as_mut_ptr()), OK);
        assert_eq!(w[0].to_bits(), first.to_bits());
        // in-place overwrite of an existing state
        assert_eq!(b.fmi2GetFMUstate(c, &mut s), OK);
        assert_eq!(b.fmi2FreeFMUstate(c, &mut s), OK);
        assert_eq!(b.fmi2FreeFMUstate(c2, &mut s2), OK);
        b.fmi2FreeInstance(c);
        b.fmi2FreeInstance(c2);
    }
}

/// Regression (review of the export layer): a finite input that makes an output overflow is
/// caught at ExitInitializationMode, and at a step, after which GetReal refuses the bad value.
#[test]
fn regression_overflowing_outputs_are_caught() {
    let fx = fixture();
    let (cb, t) = (Raw::callbacks(), &fx.train.b);
    let vaz = fx.train.vr("contact[1].az");
    unsafe {
        let c = fx.train.instantiate("rv1", &cb);
        assert_eq!(t.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(t.fmi2EnterInitializationMode(c), OK);
        assert_eq!(t.fmi2SetReal(c, &vaz, 1, [1e308].as_ptr()), OK);
        check("rv1", t.fmi2ExitInitializationMode(c), ERROR, &["contact[1].Fz", "inf"]);
        t.fmi2FreeInstance(c);
        let c = fx.train.ready("rv1b", &cb);
        assert_eq!(t.fmi2SetReal(c, &vaz, 1, [1e308].as_ptr()), OK);
        check("rv1b", t.fmi2DoStep(c, 0.0, 1e-3, 1), ERROR, &["became"]);
        let vf = fx.train.vr("contact[1].Fz");
        let mut f = [0.0];
        check("rv1b", t.fmi2GetReal(c, &vf, 1, f.as_mut_ptr()), ERROR, &["contact[1].Fz"]);
        t.fmi2FreeInstance(c);
    }
}

/// The train in initialization mode at t = 0 with x0 = 20 m.
fn train_in_init(fx: &Fx, name: &str) -> sys::fmi2Component {
    let t = &fx.train.b;
    let c = fx.train.instantiate(name, &Raw::callbacks());
    unsafe {
        assert_eq!(t.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(t.fmi2EnterInitializationMode(c), OK);
        assert_eq!(t.fmi2SetReal(c, &fx.train.vr("x0"), 1, [20.0].as_ptr()), OK);
    }
    c
}

/// Regression: outputs in initialization mode are the start-time values (not zeros), from the
/// parameters; a model-level rejection inside one SetReal call changes nothing.
#[test]
fn regression_outputs_in_initialization_mode_and_atomic_parameter_set() {
    let fx = fixture();
    let t = &fx.train.b;
    let c = train_in_init(&fx, "rv2");
    let (vx0, vx1, vf1, vspeed) = (fx.train.vr("x0"), fx.train.vr("contact[2].x"), fx.train.vr("contact[1].Fz"), fx.train.vr("speed"));
    let tr = vbi_core::train::Train::catalogue("ec1-9").unwrap();
    unsafe {
        let mut v = [0.0, 0.0];
        assert_eq!(t.fmi2GetReal(c, [vx1, vf1].as_ptr(), 2, v.as_mut_ptr()), OK);
        assert_eq!(v[0], 20.0 - (tr.axles[1].offset - tr.axles[0].offset));
        assert_eq!(v[1], tr.axles[0].load);
        check("rv2", t.fmi2SetReal(c, [vx0, vspeed].as_ptr(), 2, [5.0, -1.0].as_ptr()), ERROR, &["speed = -1"]);
        let mut x0 = [0.0];
        assert_eq!(t.fmi2GetReal(c, &vx0, 1, x0.as_mut_ptr()), OK);
        assert_eq!(x0[0], 20.0);
        t.fmi2FreeInstance(c);
    }
}

/// Regression: outputs after a restore are those of the last step, even if the next inputs were
/// already set; DeSerializeFMUstate does not touch the instance.
#[test]
fn regression_outputs_after_restore_and_deserialize_leaves_the_instance_alone() {
    let fx = fixture();
    let t = &fx.train.b;
    let c = train_in_init(&fx, "rv3");
    let (vf1, vz1) = (fx.train.vr("contact[1].Fz"), fx.train.vr("contact[1].z"));
    let get = |c| {
        let mut v = [0.0];
        assert_eq!(unsafe { t.fmi2GetReal(c, &vf1, 1, v.as_mut_ptr()) }, OK);
        v[0]
    };
    unsafe {
        assert_eq!(t.fmi2ExitInitializationMode(c), OK);
        assert_eq!(t.fmi2DoStep(c, 0.0, 1e-3, 1), OK);
        let before = get(c);
        assert_eq!(t.fmi2SetReal(c, &vz1, 1, [0.01].as_ptr()), OK);
        let mut s: sys::fmi2FMUstate = null_mut();
        assert_eq!(t.fmi2GetFMUstate(c, &mut s), OK);
        assert_eq!(t.fmi2SetFMUstate(c, s), OK);
        assert_eq!(get(c).to_bits(), before.to_bits());
        let mut size = 0;
        assert_eq!(t.fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        let mut buf = vec![0u8; size];
        assert_eq!(t.fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut _, size), OK);
        assert_eq!(t.fmi2DoStep(c, 1e-3, 1e-3, 1), OK);
        let o1 = get(c);
        let mut s2: sys::fmi2FMUstate = null_mut();
        assert_eq!(t.fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const _, size, &mut s2), OK);
        assert_eq!(get(c).to_bits(), o1.to_bits());
        t.fmi2FreeFMUstate(c, &mut s);
        t.fmi2FreeFMUstate(c, &mut s2);
        t.fmi2FreeInstance(c);
    }
}

/// Regression: a max_step so small that a step would never end is refused.
#[test]
fn regression_tiny_max_step_is_refused() {
    let fx = fixture();
    let c = fx.bridge.instantiate("rv4", &Raw::callbacks());
    let vms = fx.bridge.vr("max_step");
    unsafe {
        check("rv4", fx.bridge.b.fmi2SetReal(c, &vms, 1, [1e-300].as_ptr()), ERROR, &["max_step"]);
        fx.bridge.b.fmi2FreeInstance(c);
    }
}

/// Regression: a state of a bridge FMU with other resources (another GUID) is refused by SetFMUstate.
#[test]
fn regression_a_state_of_another_bridge_is_refused() {
    let fx = fixture();
    let cb = Raw::callbacks();
    let tmp = tempfile::tempdir().unwrap();
    let other = tmp.path().join("other.fmu");
    let spec = vbi_pack::BeamSpec { elements: 10, ..vbi_fe::reference::pontelagoscuro() };
    vbi_pack::bridge_fmu(&other, &spec.modal().unwrap(), "other", 8, 1e-3).unwrap();
    let raw2 = Raw::open(&other, &tmp.path().join("o"));
    let (ca, cbb) = (fx.bridge.ready("rv5", &cb), raw2.ready("rv6", &cb));
    unsafe {
        let mut s: sys::fmi2FMUstate = null_mut();
        assert_eq!(raw2.b.fmi2GetFMUstate(cbb, &mut s), OK);
        check("rv5", fx.bridge.b.fmi2SetFMUstate(ca, s), ERROR, &["another GUID"]);
        raw2.b.fmi2FreeFMUstate(cbb, &mut s);
        fx.bridge.b.fmi2FreeInstance(ca);
        raw2.b.fmi2FreeInstance(cbb);
    }
}
