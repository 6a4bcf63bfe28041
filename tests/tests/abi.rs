//! The FMI C ABI of our FMUs, called directly: the misuse suite (≥ 30 cases: wrong state, NULL
//! pointers, unknown value references, NaN/Inf, bad step sizes, wrong GUID, missing or corrupt
//! resources, corrupt serialized state, setting an output) and instance independence.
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

#[test]
fn misuse_suite_returns_errors_with_messages() {
    let fx = fixture();
    let cb = Raw::callbacks();
    let b = &fx.bridge.b;
    let mut cases = 0;
    unsafe {
        // 1. wrong GUID → NULL
        let n = CString::new("m01").unwrap();
        let bad = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let c = b.fmi2Instantiate(n.as_ptr(), 1, bad.as_ptr(), fx.bridge.res.as_ptr(), &cb, 0, 1);
        assert!(c.is_null());
        check("m01", ERROR, ERROR, &["GUID mismatch"]);
        cases += 1;
        // 2. missing resources → NULL
        let n = CString::new("m02").unwrap();
        let nores = CString::new("file:///nonexistent/resources").unwrap();
        assert!(b.fmi2Instantiate(n.as_ptr(), 1, fx.bridge.guid.as_ptr(), nores.as_ptr(), &cb, 0, 1).is_null());
        check("m02", ERROR, ERROR, &["bridge.modal.csv"]);
        cases += 1;
        // 3. corrupt resources → NULL with file and line
        let cdir = fx.bridge.dir.join("corrupt");
        std::fs::create_dir_all(&cdir).unwrap();
        std::fs::copy(fx.bridge.dir.join("resources/bridge.cfg"), cdir.join("bridge.cfg")).unwrap();
        std::fs::write(cdir.join("bridge.modal.csv"), "vbi-modal,1\ninterpolation,linear\nfrequency_hz,3.7,abc\n").unwrap();
        let uri = CString::new(format!("file://{}", cdir.display())).unwrap();
        let n = CString::new("m03").unwrap();
        assert!(b.fmi2Instantiate(n.as_ptr(), 1, fx.bridge.guid.as_ptr(), uri.as_ptr(), &cb, 0, 1).is_null());
        check("m03", ERROR, ERROR, &["bridge.modal.csv:3", "frequency_hz[2]"]);
        cases += 1;
        // 4. NULL resource location → NULL
        let n = CString::new("m04").unwrap();
        assert!(b.fmi2Instantiate(n.as_ptr(), 1, fx.bridge.guid.as_ptr(), null(), &cb, 0, 1).is_null());
        check("m04", ERROR, ERROR, &["no resource location"]);
        cases += 1;
        // 5. Model Exchange requested → NULL
        let n = CString::new("m05").unwrap();
        assert!(b.fmi2Instantiate(n.as_ptr(), 0, fx.bridge.guid.as_ptr(), fx.bridge.res.as_ptr(), &cb, 0, 1).is_null());
        check("m05", ERROR, ERROR, &["Co-Simulation"]);
        cases += 1;
        // 6. NULL callbacks → NULL (nothing to log to)
        let n = CString::new("m06").unwrap();
        assert!(b.fmi2Instantiate(n.as_ptr(), 1, fx.bridge.guid.as_ptr(), fx.bridge.res.as_ptr(), null(), 0, 1).is_null());
        cases += 1;
        // 7. NULL component everywhere → error, no crash
        assert_eq!(b.fmi2DoStep(null_mut(), 0.0, 0.1, 1), ERROR);
        assert_eq!(b.fmi2SetupExperiment(null_mut(), 0, 0.0, 0.0, 0, 0.0), ERROR);
        b.fmi2FreeInstance(null_mut());
        cases += 1;

        // life-cycle errors on a fresh instance
        let c = fx.bridge.instantiate("m08", &cb);
        assert!(!c.is_null());
        let vr_x = fx.bridge.vr("contact[1].x");
        let vr_z = fx.bridge.vr("contact[1].z");
        let mut v = [0.0f64];
        // 8. GetReal before initialization mode
        check("m08", b.fmi2GetReal(c, &vr_z, 1, v.as_mut_ptr()), ERROR, &["fmi2GetReal is not allowed in state Instantiated"]);
        cases += 1;
        // 9. DoStep before initialization
        check("m08", b.fmi2DoStep(c, 0.0, 0.01, 1), ERROR, &["fmi2DoStep is not allowed"]);
        cases += 1;
        // 10. ExitInitializationMode before Enter
        check("m08", b.fmi2ExitInitializationMode(c), ERROR, &["fmi2ExitInitializationMode is not allowed"]);
        cases += 1;
        // 11. Terminate before initialization
        check("m08", b.fmi2Terminate(c), ERROR, &["fmi2Terminate is not allowed"]);
        cases += 1;
        // 12. SetupExperiment with non-finite start
        check("m08", b.fmi2SetupExperiment(c, 0, 0.0, f64::NAN, 0, 0.0), ERROR, &["startTime"]);
        cases += 1;
        assert_eq!(b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(b.fmi2EnterInitializationMode(c), OK);
        // 13. EnterInitializationMode twice
        check("m08", b.fmi2EnterInitializationMode(c), ERROR, &["not allowed in state Initialization"]);
        cases += 1;
        assert_eq!(b.fmi2ExitInitializationMode(c), OK);
        // 14. unknown value reference (get)
        let bogus = 999_999u32;
        check("m08", b.fmi2GetReal(c, &bogus, 1, v.as_mut_ptr()), ERROR, &["unknown value reference 999999"]);
        cases += 1;
        // 15. unknown value reference (set)
        check("m08", b.fmi2SetReal(c, &bogus, 1, [1.0].as_ptr()), ERROR, &["unknown value reference 999999"]);
        cases += 1;
        // 16. NULL value array
        check("m08", b.fmi2GetReal(c, &vr_z, 1, null_mut()), ERROR, &["NULL"]);
        cases += 1;
        // 17. NULL vr array on set
        check("m08", b.fmi2SetReal(c, null(), 1, [1.0].as_ptr()), ERROR, &["NULL"]);
        cases += 1;
        // 18. NaN input
        check("m08", b.fmi2SetReal(c, &vr_x, 1, [f64::NAN].as_ptr()), ERROR, &["not finite"]);
        cases += 1;
        // 19. Inf input
        check("m08", b.fmi2SetReal(c, &vr_x, 1, [f64::INFINITY].as_ptr()), ERROR, &["not finite"]);
        cases += 1;
        // 20. setting an output
        check("m08", b.fmi2SetReal(c, &vr_z, 1, [1.0].as_ptr()), ERROR, &["is an output"]);
        cases += 1;
        // 21. setting a parameter after initialization
        let vr_ms = fx.bridge.vr("max_step");
        check("m08", b.fmi2SetReal(c, &vr_ms, 1, [0.01].as_ptr()), ERROR, &["fixed after initialization"]);
        cases += 1;
        // 22. setting a calculated parameter
        let vr_te = fx.bridge.vr("track.x_end");
        check("m08", b.fmi2SetReal(c, &vr_te, 1, [1.0].as_ptr()), ERROR, &["calculated parameter"]);
        cases += 1;
        // 23. step size zero
        check("m08", b.fmi2DoStep(c, 0.0, 0.0, 1), ERROR, &["communicationStepSize"]);
        cases += 1;
        // 24. negative step size
        check("m08", b.fmi2DoStep(c, 0.0, -0.01, 1), ERROR, &["communicationStepSize"]);
        cases += 1;
        // 25. NaN step
        check("m08", b.fmi2DoStep(c, 0.0, f64::NAN, 1), ERROR, &["communicationStepSize"]);
        cases += 1;
        // 26. communication point not at the current time
        check("m08", b.fmi2DoStep(c, 0.5, 0.01, 1), ERROR, &["not the current time"]);
        cases += 1;
        // a drifted communication point is accepted
        assert_eq!(b.fmi2DoStep(c, 1e-17, 0.01, 1), OK);
        assert_eq!(b.fmi2DoStep(c, 0.010000000000000002, 0.01, 1), OK);
        // 27. Integer/Boolean/String variables do not exist
        let mut iv = [0i32];
        check("m08", b.fmi2GetInteger(c, &vr_z, 1, iv.as_mut_ptr()), ERROR, &["no Integer variables"]);
        cases += 1;
        // 28. unsupported functions answer with an error
        check("m08", b.fmi2GetDirectionalDerivative(c, null(), 0, null(), 0, null(), null_mut()), ERROR, &["not supported"]);
        check("m08", b.fmi2SetTime(c, 0.0), ERROR, &["not supported"]);
        cases += 1;
        // 29. unknown log category
        let cat = CString::new("noSuchCategory").unwrap();
        let cats = [cat.as_ptr()];
        check("m08", b.fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()), ERROR, &["unknown log category"]);
        cases += 1;
        // 30. SetFMUstate with NULL / foreign state
        check("m08", b.fmi2SetFMUstate(c, null_mut()), ERROR, &["NULL or not a state"]);
        let mut junk = [0u64; 8];
        check("m08", b.fmi2SetFMUstate(c, junk.as_mut_ptr() as *mut _), ERROR, &["not a state"]);
        cases += 1;
        // 31. GetFMUstate with NULL out-pointer
        check("m08", b.fmi2GetFMUstate(c, null_mut()), ERROR, &["NULL"]);
        cases += 1;
        // 32. corrupt serialized state: flipped byte, truncated, empty
        let mut s: sys::fmi2FMUstate = null_mut();
        assert_eq!(b.fmi2GetFMUstate(c, &mut s), OK);
        let mut size = 0usize;
        assert_eq!(b.fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        let mut buf = vec![0u8; size];
        assert_eq!(b.fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut _, size), OK);
        let mut bad = buf.clone();
        bad[size / 2] ^= 0x5a;
        let mut out: sys::fmi2FMUstate = null_mut();
        check("m08", b.fmi2DeSerializeFMUstate(c, bad.as_ptr() as *const _, size, &mut out), ERROR, &["checksum"]);
        check("m08", b.fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const _, size - 9, &mut out), ERROR, &["fmi2DeSerializeFMUstate"]);
        check("m08", b.fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const _, 0, &mut out), ERROR, &["too short"]);
        assert!(out.is_null());
        cases += 1;
        // 33. serialize into a too small buffer
        check("m08", b.fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut _, 4), ERROR, &["needed"]);
        cases += 1;
        // 34. a state of the bridge is rejected by the train FMU (other GUID / layout)
        let ct = fx.train.ready("m34", &cb);
        check("m34", fx.train.b.fmi2DeSerializeFMUstate(ct, buf.as_ptr() as *const _, size, &mut out), ERROR, &["another GUID"]);
        cases += 1;
        // 35. train: setting an output and a parameter after init
        let vr_f = fx.train.vr("contact[1].Fz");
        check("m34", fx.train.b.fmi2SetReal(ct, &vr_f, 1, [1.0].as_ptr()), ERROR, &["is an output"]);
        let vr_speed = fx.train.vr("speed");
        check("m34", fx.train.b.fmi2SetReal(ct, &vr_speed, 1, [10.0].as_ptr()), ERROR, &["fixed after initialization"]);
        cases += 1;
        // 36. a rejected SetReal changes nothing (all-or-nothing)
        let vr_z1 = fx.train.vr("contact[1].z");
        let vrs = [vr_z1, vr_f];
        check("m34", fx.train.b.fmi2SetReal(ct, vrs.as_ptr(), 2, [0.5, 1.0].as_ptr()), ERROR, &["is an output"]);
        let mut zz = [1.0];
        assert_eq!(fx.train.b.fmi2GetReal(ct, &vr_z1, 1, zz.as_mut_ptr()), OK);
        assert_eq!(zz[0], 0.0, "rejected call must not set contact[1].z");
        cases += 1;
        // after all of this the bridge instance still works: restore and step
        assert_eq!(b.fmi2SetFMUstate(c, s), OK);
        assert_eq!(b.fmi2DoStep(c, 0.02, 0.01, 1), OK);
        assert_eq!(b.fmi2FreeFMUstate(c, &mut s), OK);
        assert!(s.is_null());
        // Reset returns to Instantiated
        assert_eq!(b.fmi2Reset(c), OK);
        check("m08", b.fmi2DoStep(c, 0.0, 0.01, 1), ERROR, &["not allowed in state Instantiated"]);
        b.fmi2FreeInstance(c);
        fx.train.b.fmi2FreeInstance(ct);
    }
    assert!(cases >= 30, "{cases} cases");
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

/// Regressions from the code review of the export layer and the models.
#[test]
fn review_regressions() {
    let fx = fixture();
    let cb = Raw::callbacks();
    let (b, t) = (&fx.bridge.b, &fx.train.b);
    unsafe {
        // a finite input that makes an output overflow is caught at ExitInitializationMode
        let c = fx.train.instantiate("rv1", &cb);
        assert_eq!(t.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(t.fmi2EnterInitializationMode(c), OK);
        let vaz = fx.train.vr("contact[1].az");
        assert_eq!(t.fmi2SetReal(c, &vaz, 1, [1e308].as_ptr()), OK);
        check("rv1", t.fmi2ExitInitializationMode(c), ERROR, &["contact[1].Fz", "inf"]);
        t.fmi2FreeInstance(c);
        // ... and at a step, after which GetReal refuses to hand out the bad value
        let c = fx.train.ready("rv1b", &cb);
        assert_eq!(t.fmi2SetReal(c, &vaz, 1, [1e308].as_ptr()), OK);
        check("rv1b", t.fmi2DoStep(c, 0.0, 1e-3, 1), ERROR, &["became"]);
        let vf = fx.train.vr("contact[1].Fz");
        let mut f = [0.0];
        check("rv1b", t.fmi2GetReal(c, &vf, 1, f.as_mut_ptr()), ERROR, &["contact[1].Fz"]);
        t.fmi2FreeInstance(c);

        // outputs in initialization mode are the start-time values (not zeros), from the parameters
        let c = fx.train.instantiate("rv2", &cb);
        assert_eq!(t.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(t.fmi2EnterInitializationMode(c), OK);
        let (vx0, vx1, vf1) = (fx.train.vr("x0"), fx.train.vr("contact[2].x"), fx.train.vr("contact[1].Fz"));
        assert_eq!(t.fmi2SetReal(c, &vx0, 1, [20.0].as_ptr()), OK);
        let mut v = [0.0, 0.0];
        assert_eq!(t.fmi2GetReal(c, [vx1, vf1].as_ptr(), 2, v.as_mut_ptr()), OK);
        let tr = vbi_core::train::Train::catalogue("ec1-9").unwrap();
        assert_eq!(v[0], 20.0 - (tr.axles[1].offset - tr.axles[0].offset));
        assert_eq!(v[1], tr.axles[0].load);
        // a model-level rejection inside one SetReal call changes nothing
        let vspeed = fx.train.vr("speed");
        check("rv2", t.fmi2SetReal(c, [vx0, vspeed].as_ptr(), 2, [5.0, -1.0].as_ptr()), ERROR, &["speed = -1"]);
        let mut x0 = [0.0];
        assert_eq!(t.fmi2GetReal(c, &vx0, 1, x0.as_mut_ptr()), OK);
        assert_eq!(x0[0], 20.0);
        assert_eq!(t.fmi2ExitInitializationMode(c), OK);
        // outputs after a restore are those of the last step, even if next inputs were already set
        let vz1 = fx.train.vr("contact[1].z");
        assert_eq!(t.fmi2DoStep(c, 0.0, 1e-3, 1), OK);
        let mut before = [0.0];
        assert_eq!(t.fmi2GetReal(c, &vf1, 1, before.as_mut_ptr()), OK);
        assert_eq!(t.fmi2SetReal(c, &vz1, 1, [0.01].as_ptr()), OK);
        let mut s: sys::fmi2FMUstate = null_mut();
        assert_eq!(t.fmi2GetFMUstate(c, &mut s), OK);
        assert_eq!(t.fmi2SetFMUstate(c, s), OK);
        let mut after = [0.0];
        assert_eq!(t.fmi2GetReal(c, &vf1, 1, after.as_mut_ptr()), OK);
        assert_eq!(before[0].to_bits(), after[0].to_bits());
        // DeSerializeFMUstate does not touch the instance
        let mut size = 0;
        assert_eq!(t.fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        let mut buf = vec![0u8; size];
        assert_eq!(t.fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut _, size), OK);
        assert_eq!(t.fmi2DoStep(c, 1e-3, 1e-3, 1), OK);
        let mut o1 = [0.0];
        assert_eq!(t.fmi2GetReal(c, &vf1, 1, o1.as_mut_ptr()), OK);
        let mut s2: sys::fmi2FMUstate = null_mut();
        assert_eq!(t.fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const _, size, &mut s2), OK);
        let mut o2 = [0.0];
        assert_eq!(t.fmi2GetReal(c, &vf1, 1, o2.as_mut_ptr()), OK);
        assert_eq!(o1[0].to_bits(), o2[0].to_bits());
        t.fmi2FreeFMUstate(c, &mut s);
        t.fmi2FreeFMUstate(c, &mut s2);
        t.fmi2FreeInstance(c);

        // max_step so small that a step would never end is refused
        let c = fx.bridge.instantiate("rv3", &cb);
        let vms = fx.bridge.vr("max_step");
        check("rv3", b.fmi2SetReal(c, &vms, 1, [1e-300].as_ptr()), ERROR, &["max_step"]);
        b.fmi2FreeInstance(c);
    }
    // a state of a bridge FMU with other resources (another GUID) is refused by SetFMUstate
    let tmp = tempfile::tempdir().unwrap();
    let other = tmp.path().join("other.fmu");
    let spec = vbi_pack::BeamSpec { elements: 10, ..vbi_fe::reference::pontelagoscuro() };
    vbi_pack::bridge_fmu(&other, &spec.modal().unwrap(), "other", 8, 1e-3).unwrap();
    let raw2 = Raw::open(&other, &tmp.path().join("o"));
    let ca = fx.bridge.ready("rv4", &cb);
    let cbb = raw2.ready("rv5", &cb);
    unsafe {
        let mut s: sys::fmi2FMUstate = null_mut();
        assert_eq!(raw2.b.fmi2GetFMUstate(cbb, &mut s), OK);
        check("rv4", b.fmi2SetFMUstate(ca, s), ERROR, &["another GUID"]);
        raw2.b.fmi2FreeFMUstate(cbb, &mut s);
        b.fmi2FreeInstance(ca);
        raw2.b.fmi2FreeInstance(cbb);
    }
}
