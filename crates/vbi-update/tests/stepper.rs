//! The block-elimination stepper (`vbi_update::stepper`) against the core's monolithic solver it
//! replaces in passage simulations: the same equations and scheme, so the same response up to
//! round-off. The tolerance, 1e-10 of each channel's peak, is far above the round-off of the two
//! eliminations (≈ 1e-14 of the peak over a few thousand steps of a stable scheme) and far below
//! any effect the loop fits (the noise of a record is ≥ 1e-3 of its peak).
use vbi_core::track::Profile;
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_fe::spec::BeamSpec;
use vbi_update::effects::{Effect, SuspensionScale};
use vbi_update::model::BeamWithEffects;
use vbi_update::passage::{align, simulate, simulate_reference, Alignment, Channel, PassageTarget, Quantity, Record, TrainSpec};
use vbi_update::track_scan::{dip_responses, dip_responses_per_point, scan_with, Method};

/// A two-coach train (eight axles, 110 kN), shared by the passage tests.
const TRAIN: &str = include_str!("data/two_coaches.csv");

fn channel(name: &str, x: f64, quantity: Quantity) -> Channel {
    Channel { sigma: Some(1.0), fibre: 1.2, ..Channel::at(name, x, quantity, "-") }
}

fn record(model: VehicleModelKind, train: Train, n: usize) -> Record {
    let channels = vec![
        channel("w", 29.7, Quantity::Displacement),
        channel("a", 29.7, Quantity::Acceleration),
        channel("w_q", 14.85, Quantity::Displacement),
        channel("e", 20.0, Quantity::Strain),
    ];
    Record::blank("r", 0.005, n, channels, TrainSpec::new("t", model, 100.0), train)
}

#[test]
fn the_stepper_equals_the_core_monolithic_solver_for_planar_vehicles_profiles_and_departures() {
    let base = BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() };
    let e = SuspensionScale;
    let model = BeamWithEffects { base, effects: vec![&e as &dyn Effect], frame: None };
    let two = Train::parse_csv(TRAIN, "t").unwrap().remove(0).1;
    let six = Train::catalogue("ec1-9").unwrap();
    let profiles = [
        Profile::None,
        Profile::Dip { at: -0.5, depth: 1e-3, width: 1.5 },
        Profile::Sum(vec![Profile::dips(2.0, 12.0, 2e-3, 1.5).unwrap(), Profile::Dip { at: 40.0, depth: 1e-3, width: 1.5 }]),
    ];
    let mut cases = 0;
    for kind in [VehicleModelKind::SprungMass, VehicleModelKind::TwoDof, VehicleModelKind::ThreeDof] {
        for (train, n) in [(two.clone(), 2000), (six.clone(), 1200)] {
            for prof in &profiles {
                let rec = record(kind, train.clone(), n);
                let mut st = model.state(&[0.2, -0.3]).unwrap();
                st.profile = prof.clone();
                // a start 3 m before the bridge; 2000 steps at 100 km/h: the train leaves the bridge
                let t0 = std::time::Instant::now();
                let fast = simulate(&st, &rec, 100.0 / 3.6, -3.0, n).unwrap();
                let t1 = std::time::Instant::now();
                let slow = simulate_reference(&st, &rec, 100.0 / 3.6, -3.0, n).unwrap();
                eprintln!(
                    "{kind:?} {} axles: stepper {:.4} s, core {:.4} s",
                    train.axles.len(),
                    (t1 - t0).as_secs_f64(),
                    t1.elapsed().as_secs_f64()
                );
                for (c, (f, s)) in fast.iter().zip(&slow).enumerate() {
                    let peak = s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let err = f.iter().zip(s).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    assert!(peak > 0.0);
                    assert!(
                        err <= 1e-10 * peak,
                        "{kind:?}, {} axles, {prof:?}, channel {c}: error {err:e} of peak {peak:e}",
                        train.axles.len()
                    );
                }
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 18);
}

/// The largest difference of two column sets relative to the largest column's peak: the
/// per-point columns are differences of two simulations that both carry the static response, so
/// their round-off is absolute, the same for every column (≈ 1e-16 of the static response over
/// the unit depth), not relative to each column's own peak.
fn worst(a: &[f64], b: &[f64]) -> f64 {
    let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 0.0);
    a.iter().zip(b).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / peak
}

#[test]
fn the_block_scan_pass_equals_one_simulation_per_grid_point() {
    // dips before the bridge (the wheel meets them before it reaches the span), on it, and beyond
    // it (a wheel past the end while its vehicle's other axles are on the span); round-off of
    // either method ≈ 1e-13 of the largest response (measured: ≤ 6e-14), held to 1e-10
    let xs = [-0.75, 0.35, 12.05, 29.7, 59.0, 66.3];
    let base = BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() };
    let declared = BeamWithEffects { base, effects: vec![], frame: None };
    let st = declared.state(&[]).unwrap();
    let modal = vbi_fe::modal::ModalModel::from_beam("t", &st.beam, 4, &st.modal_damping().unwrap()).unwrap();
    let two = Train::parse_csv(TRAIN, "t").unwrap().remove(0).1;
    for kind in [VehicleModelKind::SprungMass, VehicleModelKind::ThreeDof] {
        let rec = record(kind, two.clone(), 1000);
        let al = Alignment { speed: 90.0 / 3.6, x0: -5.0, arrival: None, warnings: vec![] };
        let (block, point) =
            (dip_responses(&rec, &al, &modal, &st, &xs).unwrap(), dip_responses_per_point(&rec, &al, &modal, &st, &xs).unwrap());
        let rows = 1000 * rec.channels.len();
        assert_eq!((block.len(), point.len()), (rows * xs.len(), rows * xs.len()));
        let e = worst(&block, &point);
        if kind == VehicleModelKind::ThreeDof {
            assert!(block.chunks(rows).all(|c| c.iter().any(|v| *v != 0.0)), "with bodies every dip reaches the bridge");
        } else {
            // a dip past the bridge under a sprung mass (no body linking it to axles on the span)
            // leaves the bridge at rest, exactly
            assert!(block[5 * rows..].iter().all(|v| *v == 0.0));
        }
        eprintln!("{kind:?}: block pass against one simulation per point: {e:.1e} of the peak");
        assert!(e <= 1e-10, "{kind:?}: {e:e}");
    }
}

#[test]
fn the_scan_finds_the_same_dips_with_the_block_pass_as_with_one_simulation_per_point() {
    // the scan on a record with dipped joints: the same best patterns, depths and χ² gains (to
    // 1e-9: the Gram matrix is summed in another order, ≈ 1e-13 of its entries)
    let base = BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() };
    let e = vbi_update::effects::DippedJoints::default();
    let truth = BeamWithEffects { base: base.clone(), effects: vec![&e as &dyn Effect], frame: None };
    let st = truth.state(&[12.0, 2e-3, 7.3 / 12.0]).unwrap();
    let two = Train::parse_csv(TRAIN, "t").unwrap().remove(0).1;
    let mut rec = record(VehicleModelKind::SprungMass, two, 900);
    rec.channels.truncate(2);
    rec.channels[0].sigma = Some(2e-5);
    rec.channels[1].sigma = Some(0.01);
    rec.values = simulate(&st, &rec, 100.0 / 3.6, -5.0, 900).unwrap();
    let declared = BeamWithEffects { base, effects: vec![], frame: None };
    let target = PassageTarget::new(vec![(&rec, align(&declared, &rec).unwrap())], &declared).unwrap();
    let (a, b) = (scan_with(&target, &declared, Method::Block).unwrap(), scan_with(&target, &declared, Method::PerPoint).unwrap());
    eprintln!("block {a:?}\nper point {b:?}");
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.abs();
    for (p, q) in [(&a.dip, &b.dip), (&a.joints, &b.joints)] {
        let (p, q) = (p.as_ref().unwrap(), q.as_ref().unwrap());
        assert_eq!((p.spacing, p.first), (q.spacing, q.first));
        assert!(close(p.depth, q.depth) && close(p.chi2_gain, q.chi2_gain), "{p:?} vs {q:?}");
    }
    assert!(close(a.chi2, b.chi2));
}
