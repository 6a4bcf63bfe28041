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
use vbi_update::model::Model;
use vbi_update::passage::{simulate, simulate_reference, Channel, Quantity, Record, TrainSpec};

const TRAIN: &str = "train_type,description,speed_kmh,vehicle,vehicle_kind,axle,position_m,load_kN
t,two coaches,120,1,coach,1,2.5,110
t,two coaches,120,1,coach,2,5.0,110
t,two coaches,120,1,coach,3,21.5,110
t,two coaches,120,1,coach,4,24.0,110
t,two coaches,120,2,coach,5,29.0,110
t,two coaches,120,2,coach,6,31.5,110
t,two coaches,120,2,coach,7,48.0,110
t,two coaches,120,2,coach,8,50.5,110
";

fn channel(name: &str, x: f64, quantity: Quantity) -> Channel {
    Channel {
        name: name.into(),
        x,
        direction: vbi_update::measured::Direction::Vertical,
        quantity,
        unit: "-".into(),
        sigma: None,
        offset: false,
        drift: false,
        fibre: 1.2,
    }
}

fn record(model: VehicleModelKind, train: Train, n: usize) -> Record {
    let channels = vec![
        channel("w", 29.7, Quantity::Displacement),
        channel("a", 29.7, Quantity::Acceleration),
        channel("w_q", 14.85, Quantity::Displacement),
        channel("e", 20.0, Quantity::Strain),
    ];
    let spec = TrainSpec { name: "t".into(), model, speed_kmh: 100.0, x0: None };
    Record { name: "r".into(), dt: 0.005, values: vec![vec![0.0; n]; 4], channels, train_spec: spec, train, estimate_speed: false }
}

#[test]
fn the_stepper_equals_the_core_monolithic_solver_for_planar_vehicles_profiles_and_departures() {
    let base = BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() };
    let e = SuspensionScale;
    let model = Model { base, effects: vec![&e as &dyn Effect] };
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
                eprintln!("{kind:?} {} axles: stepper {:.4} s, core {:.4} s", train.axles.len(), (t1 - t0).as_secs_f64(), t1.elapsed().as_secs_f64());
                for (c, (f, s)) in fast.iter().zip(&slow).enumerate() {
                    let peak = s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let err = f.iter().zip(s).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    assert!(peak > 0.0);
                    eprintln!("  channel {c}: {:.1e}", err / peak);
                    assert!(err <= 1e-10 * peak, "{kind:?}, {} axles, {prof:?}, channel {c}: error {err:e} of peak {peak:e}", train.axles.len());
                }
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 18);
}
