//! Sub-stepping inside one communication step equals stepping the sub-steps one by one with the
//! inputs interpolated linearly (the contract, `docs/interface.md`), for both models; and a state
//! taken after new inputs were set (the last step's inputs then differ from the current ones)
//! replays the step bit for bit.
use vbi_fmi_export::{ExportedModel, StateReader, StateWriter};
use vbi_models::bridge::BridgeModel;
use vbi_models::train::TrainModel;

const N: usize = 5; // sub-steps per communication step
const H: f64 = 5e-3; // communication step

/// Values by name.
fn vrs(m: &impl ExportedModel, names: &[String]) -> Vec<u32> {
    names.iter().map(|n| m.description().vr_of(n).unwrap_or_else(|| panic!("no variable {n}"))).collect()
}

fn get(m: &mut impl ExportedModel, vr: &[u32]) -> Vec<f64> {
    vr.iter().map(|&r| m.get_real(r)).collect()
}

fn set(m: &mut impl ExportedModel, vr: &[u32], v: &[f64]) {
    for (&r, &x) in vr.iter().zip(v) {
        m.set_real(r, x).unwrap();
    }
}

/// Drive `coarse` (max_step = H/N, steps of H) and `fine` (steps of H/N, inputs interpolated by
/// this test) with the same inputs; compare `outs` after every coarse step (relative to `scale`).
/// In the middle, replay one coarse step from a state taken after its inputs were set.
fn check<M: ExportedModel>(mut coarse: M, mut fine: M, ins: &[u32], outs: &[u32], input: impl Fn(f64) -> Vec<f64>, scale: f64) -> f64 {
    for m in [&mut coarse, &mut fine] {
        set(m, ins, &input(0.0));
        m.exit_initialization_mode(0.0).unwrap();
    }
    let mut prev = input(0.0);
    let mut worst = 0.0f64;
    for k in 0..40 {
        let t = k as f64 * H;
        let next = input(t + H);
        set(&mut coarse, ins, &next);
        if k == 20 {
            let mut w = StateWriter::default();
            coarse.save_state(&mut w);
            coarse.do_step(t, H).unwrap();
            let first = get(&mut coarse, outs);
            coarse.restore_state(&mut StateReader::new(&w.buf)).unwrap();
            coarse.do_step(t, H).unwrap();
            let again = get(&mut coarse, outs);
            assert!(first.iter().zip(&again).all(|(a, b)| a.to_bits() == b.to_bits()), "replay after a restore differs");
        } else {
            coarse.do_step(t, H).unwrap();
        }
        for s in 1..=N {
            let r = s as f64 / N as f64;
            let u: Vec<f64> = if s == N { next.clone() } else { prev.iter().zip(&next).map(|(p, n)| p + r * (n - p)).collect() };
            set(&mut fine, ins, &u);
            fine.do_step(t + (s - 1) as f64 * H / N as f64, H / N as f64).unwrap();
        }
        let (a, b) = (get(&mut coarse, outs), get(&mut fine, outs));
        for (x, y) in a.iter().zip(&b) {
            worst = worst.max((x - y).abs() / scale);
        }
        prev = next;
    }
    worst
}

#[test]
fn bridge_sub_steps_equal_interpolated_steps() {
    let modal = vbi_fe::reference::pontelagoscuro().modal().unwrap();
    let n = 8;
    let coarse = BridgeModel::new(modal.clone(), "b", n, H / N as f64).unwrap();
    let fine = BridgeModel::new(modal, "b", n, H / N as f64).unwrap();
    let names = |f: &str| (1..=n).map(|i| format!("contact[{i}].{f}")).collect::<Vec<_>>();
    let ins = vrs(&coarse, &[names("x"), names("Fz")].concat());
    let outs = vrs(&coarse, &[names("z"), names("az"), vec!["midspan.w".into()]].concat());
    // axles entering at 30 m/s, 2.5 m apart, forces varying in time
    let input = |t: f64| -> Vec<f64> {
        let x = (0..n).map(|i| 30.0 * t - 2.5 * i as f64 + 1.0);
        let f = (0..n).map(|i| 2e5 * (1.0 + 0.1 * (40.0 * t + i as f64).sin()));
        x.chain(f).collect()
    };
    let e = check(coarse, fine, &ins, &outs, input, 1e-3);
    assert!(e <= 1e-9, "sub-stepped bridge differs from interpolated steps by {e:.2e}");
}

/// A train's rail inputs (`z`, `vz`, `az` per axle) and the outputs compared (`Fz` per axle,
/// the first car's displacement and acceleration).
fn train_io(m: &TrainModel, na: usize) -> (Vec<u32>, Vec<u32>) {
    let names = |f: &str| (1..=na).map(|i| format!("contact[{i}].{f}")).collect::<Vec<_>>();
    let ins = vrs(m, &[names("z"), names("vz"), names("az")].concat());
    let outs = vrs(m, &[names("Fz"), vec!["car[1].z".into(), "car[1].a".into()]].concat());
    (ins, outs)
}

/// A rail wave under `na` axles: z, its rate and its acceleration at time t.
fn rail_wave(na: usize) -> impl Fn(f64) -> Vec<f64> {
    move |t| {
        let ph = |i: usize| 25.0 * t + 0.3 * i as f64;
        let z = (0..na).map(|i| 2e-3 * ph(i).sin());
        let vz = (0..na).map(|i| 2e-3 * 25.0 * ph(i).cos());
        let az = (0..na).map(|i| -2e-3 * 625.0 * ph(i).sin());
        z.chain(vz).chain(az).collect()
    }
}

#[test]
fn train_sub_steps_equal_interpolated_steps() {
    let t = vbi_core::train::Train::catalogue("ec1-1").unwrap();
    let coarse = TrainModel::new(&t, "t", vbi_core::vehicle::VehicleModelKind::ThreeDof, 1.0, H / N as f64).unwrap();
    let fine = TrainModel::new(&t, "t", vbi_core::vehicle::VehicleModelKind::ThreeDof, 1.0, H / N as f64).unwrap();
    let na = t.axles.len();
    let (ins, outs) = train_io(&coarse, na);
    let e = check(coarse, fine, &ins, &outs, rail_wave(na), 1e5);
    assert!(e <= 1e-9, "sub-stepped train differs from interpolated steps by {e:.2e}");
}

/// Importers that keep time as integers (libcosim) or take `h = t_{k+1} − t_k` pass
/// `h = Δt·(1 ± 1e-13)`. Drive two instances with the same inputs on the grid t_k = k·Δt, one with
/// the constant Δt, one with such a wobbling h (including steps a hair above `max_step`): every
/// output agrees to 1e-9 of its peak (values below `floor` count as `floor`), i.e. the wobble is
/// not a new step size and is not split into two sub-steps. (The reused integrator's step differs
/// by δ ≈ 1e-13: the phase drifts by δ·ω·t ≈ 1e-13·1400·0.4 ≈ 6e-11 in the highest mode.)
fn wobble<M: ExportedModel>(mut a: M, mut b: M, ins: &[u32], outs: &[u32], input: impl Fn(f64) -> Vec<f64>, floor: f64) -> f64 {
    const DT: f64 = 1e-3;
    for m in [&mut a, &mut b] {
        set(m, ins, &input(0.0));
        m.exit_initialization_mode(0.0).unwrap();
    }
    let (mut diff, mut peak) = (vec![0.0f64; outs.len()], vec![0.0f64; outs.len()]);
    let mut t_b = 0.0;
    for k in 0..400 {
        let t = k as f64 * DT;
        let h_b = DT * (1.0 + [1e-13, -1e-13, 3e-13, 0.0][k % 4]);
        for m in [&mut a, &mut b] {
            set(m, ins, &input(t + DT));
        }
        a.do_step(t, DT).unwrap();
        b.do_step(t_b, h_b).unwrap();
        t_b += h_b;
        for (j, (x, y)) in get(&mut a, outs).iter().zip(&get(&mut b, outs)).enumerate() {
            diff[j] = diff[j].max((x - y).abs());
            peak[j] = peak[j].max(x.abs());
        }
    }
    diff.iter().zip(&peak).map(|(d, p)| d / p.max(floor)).fold(0.0, f64::max)
}

#[test]
fn wobbling_step_sizes_give_the_constant_step_outputs() {
    let modal = vbi_fe::reference::pontelagoscuro().modal().unwrap();
    let n = 8;
    let mk = || BridgeModel::new(modal.clone(), "b", n, 1e-3).unwrap();
    let names = |f: &str| (1..=n).map(|i| format!("contact[{i}].{f}")).collect::<Vec<_>>();
    let (a, b) = (mk(), mk());
    let ins = vrs(&a, &[names("x"), names("Fz")].concat());
    let outs = vrs(&a, &[names("z"), names("az"), vec!["midspan.w".into()]].concat());
    let input = |t: f64| -> Vec<f64> {
        let x = (0..n).map(|i| 30.0 * t - 2.5 * i as f64 + 1.0);
        let f = (0..n).map(|i| 2e5 * (1.0 + 0.1 * (40.0 * t + i as f64).sin()));
        x.chain(f).collect()
    };
    let e = wobble(a, b, &ins, &outs, input, 1e-3);
    assert!(e <= 1e-9, "bridge: wobbling h changes the outputs by {e:.2e}");

    let t = vbi_core::train::Train::catalogue("ec1-5").unwrap();
    let mk = || TrainModel::new(&t, "t", vbi_core::vehicle::VehicleModelKind::ThreeDof, 1.0, 1e-3).unwrap();
    let na = t.axles.len();
    let (a, b) = (mk(), mk());
    let (ins, outs) = train_io(&a, na);
    let e = wobble(a, b, &ins, &outs, rail_wave(na), 1e5);
    assert!(e <= 1e-9, "train: wobbling h changes the outputs by {e:.2e}");
}
