//! Passages with an effect nobody declared: a short train at two speeds, records with unknown
//! arrival time and a displacement offset, noise added. The tool aligns the records first
//! (arrival within a sample), then names the effect, recovers its parameter within the stated
//! uncertainty and cuts the error ≥ 5×: a support fixity, and dipped rail joints (which only
//! passages at two speeds can show).
use vbi_core::track::SplitMix;
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_fe::spec::BeamSpec;
use vbi_update::effects::{library, Effect};
use vbi_update::explain::Options;
use vbi_update::model::BeamWithEffects;
use vbi_update::passage::{simulate, Channel, Quantity, Record, TrainSpec};
use vbi_update::passage_loop::explain_passages;

/// A two-coach train (eight axles, 110 kN), shared by the passage tests.
const TRAIN: &str = include_str!("data/two_coaches.csv");

fn base() -> BeamSpec {
    BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() }
}

fn gauss(rng: &mut SplitMix) -> f64 {
    let (u1, u2) = (rng.uniform().max(1e-300), rng.uniform());
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// A record of the truth at `kmh`, first axle 5 m before the bridge at t = 0 (not declared).
fn record(effect: &dyn Effect, p: &[f64], kmh: f64, seed: u64) -> Record {
    let train = Train::parse_csv(TRAIN, "test train").unwrap().remove(0).1;
    let mid = vbi_fe::reference::PONTELAGOSCURO_MIDSPAN;
    let channels = vec![
        Channel { sigma: Some(2e-5), offset: true, drift: true, ..Channel::at("w_mid", mid, Quantity::Displacement, "m") },
        Channel { sigma: Some(0.01), ..Channel::at("a_mid", mid, Quantity::Acceleration, "m/s2") },
    ];
    let spec = TrainSpec::new("test train", VehicleModelKind::SprungMass, kmh);
    let v = kmh / 3.6;
    let dt = 0.005;
    let n = ((5.0 + vbi_fe::reference::PONTELAGOSCURO_SPAN + 51.0) / v / dt) as usize + 100;
    let mut rec = Record::blank(&format!("{kmh} km/h"), dt, n, channels, spec, train);
    let truth = BeamWithEffects { base: base(), effects: vec![effect], frame: None };
    let sim = simulate(&truth.state(p).unwrap(), &rec, v, -5.0, n).unwrap();
    let mut rng = SplitMix::new(seed);
    rec.values = vec![
        // an offset of 1 mm, not declared (the channel allows for an offset and a drift)
        sim[0].iter().map(|w| w + 1e-3 + 2e-5 * gauss(&mut rng)).collect(),
        sim[1].iter().map(|a| a + 0.01 * gauss(&mut rng)).collect(),
    ];
    rec
}

#[test]
fn records_are_aligned_and_an_undeclared_support_fixity_is_found_from_two_passages() {
    use vbi_update::effects::{End, RotationalSpring};
    let e = RotationalSpring(End::Both);
    let truth = [1.0];
    let recs = [record(&e, &truth, 90.0, 1), record(&e, &truth, 120.0, 2)];
    let lib: Vec<Box<dyn Effect>> = library().into_iter().filter(|e| e.structural()).collect();
    let r = explain_passages(&recs, &base(), &lib, &Options { max_effects: 1, max_generations: 40, ..Default::default() }).unwrap();
    // aligned with the declared (wrong) model: within a few samples; with the final model: within one
    for ((name, a), (_, b)) in r.alignments.iter().zip(&r.alignments_final) {
        eprintln!("{name}: arrival {:?} s → {:?} s (truth {:.4})", a.arrival, b.arrival, 5.0 / a.speed);
        assert!((a.arrival.unwrap() - 5.0 / a.speed).abs() <= 3.0 * 0.005, "first alignment within three samples");
        assert!((b.arrival.unwrap() - 5.0 / b.speed).abs() <= 0.005, "final alignment within a sample");
    }
    eprintln!(
        "χ² {:.0} → {:.0} (ν = {}); effects {:?}",
        r.chi2_before,
        r.chi2_after,
        r.n_residuals,
        r.effects.iter().map(|e| &e.1).collect::<Vec<_>>()
    );
    assert_eq!(r.effects[0].0, "rotational-spring-both");
    let fp = &r.effects[0].2[0];
    assert!((fp.value - truth[0]).abs() <= 3.0 * fp.sigma, "{} ± {} vs {}", fp.value, fp.sigma, truth[0]);
    assert!((r.chi2_before / r.chi2_after).sqrt() >= 5.0);
}

#[test]
fn undeclared_dipped_rail_joints_are_found_from_two_passages() {
    use vbi_update::effects::DippedJoints;
    let e = DippedJoints::default();
    // joints every 12 m, 2 mm deep, the first 7.3 m from the left support
    let truth = [12.0, 2e-3, 7.3 / 12.0];
    let recs = [record(&e, &truth, 90.0, 3), record(&e, &truth, 120.0, 4)];
    let t0 = std::time::Instant::now();
    let r = explain_passages(&recs, &base(), &library(), &Options { max_effects: 2, max_generations: 40, ..Default::default() }).unwrap();
    eprintln!("{:.1} s; scan {:?}", t0.elapsed().as_secs_f64(), r.track_scan);
    for ((name, a), (_, b)) in r.alignments.iter().zip(&r.alignments_final) {
        eprintln!("{name}: x0 {} → {} (truth -5)", a.x0, b.x0);
    }
    eprintln!(
        "χ² {:.0} → {:.0} (ν = {}); effects {:?}; steps {:?}",
        r.chi2_before,
        r.chi2_after,
        r.n_residuals,
        r.effects,
        r.steps.iter().map(|s| (&s.added, &s.reason)).collect::<Vec<_>>()
    );
    assert_eq!(r.effects.len(), 1, "one effect");
    assert_eq!(r.effects[0].0, "dipped-joints");
    assert!(r.unique[0], "unique");
    let fp = &r.effects[0].2;
    let first = (fp[2].value * fp[0].value, 7.3);
    for (k, t) in truth.iter().enumerate() {
        assert!((fp[k].value - t).abs() <= 3.0 * fp[k].sigma, "{}: {} ± {} vs {}", fp[k].param.name, fp[k].value, fp[k].sigma, t);
    }
    assert!((first.0 - first.1).abs() < 0.05, "first joint at {} m", first.0);
    assert!((r.chi2_before / r.chi2_after).sqrt() >= 5.0);
}

#[test]
fn an_undeclared_local_dip_is_found_and_noise_alone_adds_nothing() {
    use vbi_update::effects::LocalDip;
    let e = LocalDip::default();
    // a 3 mm dip centred at 0.37 L
    let truth = [0.37, 3e-3];
    let recs = [record(&e, &truth, 90.0, 5), record(&e, &truth, 120.0, 6)];
    let opt = Options { max_effects: 2, max_generations: 40, ..Default::default() };
    let r = explain_passages(&recs, &base(), &library(), &opt).unwrap();
    eprintln!("χ² {:.0} → {:.0} (ν = {}); effects {:?}", r.chi2_before, r.chi2_after, r.n_residuals, r.effects);
    assert_eq!(r.effects.len(), 1, "one effect");
    assert_eq!(r.effects[0].0, "local-dip");
    for (fp, t) in r.effects[0].2.iter().zip(truth) {
        assert!((fp.value - t).abs() <= 3.0 * fp.sigma, "{}: {} ± {} vs {}", fp.param.name, fp.value, fp.sigma, t);
    }
    assert!((r.chi2_before / r.chi2_after).sqrt() >= 5.0);
    // the negative control: the declared model is the truth; noise and the offsets only
    let none = vbi_update::effects::AddedMass;
    let recs = [record(&none, &[0.0], 90.0, 7), record(&none, &[0.0], 120.0, 8)];
    let r = explain_passages(&recs, &base(), &library(), &opt).unwrap();
    eprintln!("control: χ² {:.0} → {:.0} (ν = {}); effects {:?}", r.chi2_before, r.chi2_after, r.n_residuals, r.effects);
    assert!(r.effects.is_empty(), "noise alone adds no effect: {:?}", r.effects);
}

#[test]
fn undeclared_bridge_damping_is_found_from_two_passages() {
    use vbi_update::effects::BridgeDamping;
    let opt = Options { max_effects: 2, max_generations: 40, ..Default::default() };
    // declared 2 %, truth 3.5 %
    let truth = [0.035];
    let recs = [record(&BridgeDamping, &truth, 90.0, 9), record(&BridgeDamping, &truth, 120.0, 10)];
    let r = explain_passages(&recs, &base(), &library(), &opt).unwrap();
    eprintln!("damping: χ² {:.0} → {:.0} (ν = {}); effects {:?}", r.chi2_before, r.chi2_after, r.n_residuals, r.effects);
    assert_eq!(r.effects.len(), 1, "one effect");
    assert_eq!(r.effects[0].0, "bridge-damping");
    let fp = &r.effects[0].2[0];
    assert!((fp.value - truth[0]).abs() <= 3.0 * fp.sigma, "{} ± {} vs {}", fp.value, fp.sigma, truth[0]);
    // the declared model's error is only ~2× the noise here: its excess over the noise (χ² − ν,
    // at least the noise level's spread 2√(2ν)) is what an effect can cut
    let nu = r.n_residuals as f64;
    let excess = |x2: f64| (x2 - nu).max(2.0 * (2.0 * nu).sqrt());
    assert!((excess(r.chi2_before) / excess(r.chi2_after)).sqrt() >= 5.0);
}

/// The control record that once went wrong: its generator used Rayleigh damping of 1.5 % at modes
/// 1 and 3, the declared model Rayleigh 2 % at the first and last FE frequency. The loop must name
/// the damping (a two-parameter Rayleigh curve), not stiffness or dips, and reach the noise.
#[test]
fn rayleigh_damping_at_chosen_modes_is_found_not_stiffness_or_dips() {
    use vbi_update::effects::{BridgeDamping, BridgeRayleigh, GlobalStiffness, LocalDip};
    let truth = [0.015, 0.015];
    let recs = [record(&BridgeRayleigh, &truth, 90.0, 21), record(&BridgeRayleigh, &truth, 120.0, 22)];
    let lib: Vec<Box<dyn Effect>> =
        vec![Box::new(GlobalStiffness), Box::new(LocalDip::default()), Box::new(BridgeDamping), Box::new(BridgeRayleigh)];
    let r = explain_passages(&recs, &base(), &lib, &Options { max_effects: 2, max_generations: 30, ..Default::default() }).unwrap();
    eprintln!("χ² {:.0} → {:.0} (ν = {}); {}; effects {:?}", r.chi2_before, r.chi2_after, r.n_residuals, r.adequacy.verdict, r.effects);
    assert_eq!(r.effects.iter().map(|e| e.0.as_str()).collect::<Vec<_>>(), vec!["bridge-rayleigh"]);
    for (fp, t) in r.effects[0].2.iter().zip(truth) {
        assert!((fp.value - t).abs() <= 3.0 * fp.sigma, "{}: {} ± {} vs {t}", fp.param.name, fp.value, fp.sigma);
    }
    assert!(r.adequacy.adequate, "{}", r.adequacy.verdict);
}

/// A train running right to left over a beam with a spring at its left support reads, at x, what
/// a train running left to right over the mirrored beam (the spring at its right support) reads
/// at L − x — with the rail dip mirrored too; on both paths (the block stepper, the core's
/// monolithic solver), to round-off.
#[test]
fn a_train_running_right_to_left_is_the_mirror_image_of_one_running_left_to_right() {
    use vbi_update::effects::{End, LocalDip, RotationalSpring};
    use vbi_update::passage::{simulate_reference, Travel};
    let (left, right, dip) = (RotationalSpring(End::Left), RotationalSpring(End::Right), LocalDip::default());
    let span = vbi_fe::reference::PONTELAGOSCURO_SPAN;
    let ltr = BeamWithEffects { base: base(), effects: vec![&right, &dip], frame: None };
    let rtl = BeamWithEffects { base: base(), effects: vec![&left, &dip], frame: None };
    // a dip 1 mm deep centred at 0.3 L for the right-to-left run, at 0.7 L for its mirror image
    let (st_ltr, st_rtl) = (ltr.state(&[0.5, 0.7, 1e-3]).unwrap(), rtl.state(&[0.5, 0.3, 1e-3]).unwrap());
    let mut rec = record(&vbi_update::effects::AddedMass, &[0.0], 100.0, 1);
    let n = rec.values[0].len();
    let mut mirror = rec.clone();
    rec.train_spec.direction = Travel::RightToLeft;
    for c in &mut mirror.channels {
        c.x = span - c.x;
    }
    // channels off midspan, so that the mirror moves them
    rec.channels[0].x = 20.0;
    mirror.channels[0].x = span - 20.0;
    for (a, b) in [
        (simulate(&st_rtl, &rec, 100.0 / 3.6, -5.0, n).unwrap(), simulate(&st_ltr, &mirror, 100.0 / 3.6, -5.0, n).unwrap()),
        (
            simulate_reference(&st_rtl, &rec, 100.0 / 3.6, -5.0, n).unwrap(),
            simulate_reference(&st_ltr, &mirror, 100.0 / 3.6, -5.0, n).unwrap(),
        ),
    ] {
        for (ca, cb) in a.iter().zip(&b) {
            let peak = cb.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let worst = ca.iter().zip(cb).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(peak > 0.0 && worst <= 1e-9 * peak, "mirror differs by {worst} of a peak {peak}");
        }
    }
    // and it is not the same passage as left to right over the beam as it is
    rec.train_spec.direction = Travel::LeftToRight;
    let same_way = simulate(&st_rtl, &rec, 100.0 / 3.6, -5.0, n).unwrap();
    let b = simulate(&st_ltr, &mirror, 100.0 / 3.6, -5.0, n).unwrap();
    let peak = b[0].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(same_way[0].iter().zip(&b[0]).any(|(x, y)| (x - y).abs() > 1e-3 * peak));
}

/// Measured modes given with the passages are fitted in the same run: a uniform added mass of
/// 25 % (which passages alone once gave as a point mass, a local loss and 6 % of mass) is named
/// by the two together, with the measured frequencies matched after.
#[test]
fn measured_modes_and_passages_are_fitted_in_one_run() {
    use vbi_update::effects::{AddedMass, GlobalStiffness, PointMassAt};
    use vbi_update::measured::{Direction, ModalData, Sensor};
    let truth = [0.25];
    let recs = [record(&AddedMass, &truth, 90.0, 31), record(&AddedMass, &truth, 120.0, 32)];
    // the truth's first two modes at seven sensors, 0.3 % on the frequencies, 1 % on the shapes
    let mm = BeamWithEffects { base: base(), effects: vec![&AddedMass], frame: None }.modal(&truth, 2).unwrap();
    let l = vbi_fe::reference::PONTELAGOSCURO_SPAN;
    let sensors: Vec<Sensor> =
        (1..=7).map(|k| Sensor { name: format!("S{k}"), x: k as f64 * l / 8.0, y: 0.0, direction: Direction::Vertical }).collect();
    let mut rng = SplitMix::new(33);
    let f: Vec<f64> = mm.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI) * (1.0 + 0.003 * gauss(&mut rng))).collect();
    let mut phi = vec![0.0; 2];
    let mut shapes: Vec<Vec<f64>> = sensors
        .iter()
        .map(|s| {
            mm.shape_at(s.x, &mut phi);
            phi.clone()
        })
        .collect();
    for k in 0..2 {
        let peak = shapes.iter().fold(0.0f64, |m, r| m.max(r[k].abs()));
        shapes.iter_mut().for_each(|r| r[k] += 0.01 * peak * gauss(&mut rng));
    }
    let modes = ModalData {
        name: "synthetic modes".into(),
        damping_ratio: vec![0.02; 2],
        frequency_sigma_hz: Some(f.iter().map(|v| 0.003 * v).collect()),
        frequency_hz: f.clone(),
        sensors,
        shapes,
        shape_sigma: None,
        statics: vec![],
    };
    let lib: Vec<Box<dyn Effect>> = vec![Box::new(AddedMass), Box::new(GlobalStiffness), Box::new(PointMassAt)];
    let opt = Options { max_effects: 1, max_generations: 25, ..Default::default() };
    let r = vbi_update::passage_loop::explain_passages_with_modes(&recs, Some(&modes), &base(), &lib, &opt).unwrap();
    eprintln!("χ² {:.0} → {:.0} (ν = {}); {}; effects {:?}", r.chi2_before, r.chi2_after, r.n_residuals, r.adequacy.verdict, r.effects);
    assert_eq!(r.effects[0].0, "added-mass");
    let fp = &r.effects[0].2[0];
    assert!((fp.value - truth[0]).abs() <= 3.0 * fp.sigma, "{} ± {} vs {}", fp.value, fp.sigma, truth[0]);
    let (before, after) = r.mode_pairs.as_ref().expect("the modes' pairs");
    let samples: usize = recs.iter().map(|r| r.values.len() * r.values[0].len()).sum();
    assert_eq!(r.n_residuals, samples + 2 * (7 + 1), "the modes' residuals counted (a frequency and 7 shape components each)");
    for (b, a) in before.iter().zip(after) {
        // the declared model is 25 % too light: ~11 % too high in frequency; after, within 3σ
        assert!(b.f_error > 0.08 && a.f_error.abs() < 3.0 * 0.003, "mode {}: {:+.4} → {:+.4}", a.measured + 1, b.f_error, a.f_error);
    }
}

#[test]
fn bad_records_are_named_by_line_and_field() {
    let train = Train::parse_csv(TRAIN, "t").unwrap().remove(0).1;
    let ch = vec![Channel::at("w", vbi_fe::reference::PONTELAGOSCURO_MIDSPAN, Quantity::Displacement, "m")];
    let spec =
        TrainSpec { name: "t".into(), model: VehicleModelKind::SprungMass, speed_kmh: 100.0, x0: Some(0.0), direction: Default::default() };
    let csv = |rows: &[&str]| format!("time,w\n{}\n", rows.join("\n"));
    let good: Vec<String> = (0..20).map(|k| format!("{},{}", k as f64 * 0.01, 0.001 * k as f64)).collect();
    let parse = |text: String| Record::parse(&text, "p.csv", ch.clone(), spec.clone(), train.clone(), false, "p.toml");
    assert!(parse(csv(&good.iter().map(String::as_str).collect::<Vec<_>>())).is_ok());
    let field = |text: String| match parse(text).unwrap_err() {
        vbi_update::UpdateError::File(f) => (f.line, f.field),
        e => panic!("{e}"),
    };
    let mut bad = good.clone();
    bad[5] = "0.05,NaN".into();
    assert_eq!(field(csv(&bad.iter().map(String::as_str).collect::<Vec<_>>())), (7, "w".into()));
    let mut bad = good.clone();
    bad[5] = "0.03,0.1".into();
    assert_eq!(field(csv(&bad.iter().map(String::as_str).collect::<Vec<_>>())).1, "time", "time must increase");
    let mut bad = good.clone();
    bad.remove(5);
    // the gap is named where it is: between t = 0.04 (line 6) and t = 0.06 (line 7)
    assert_eq!(field(csv(&bad.iter().map(String::as_str).collect::<Vec<_>>())), (7, "time".into()), "a gap");
    let msg = parse(csv(&bad.iter().map(String::as_str).collect::<Vec<_>>())).unwrap_err().to_string();
    assert!(msg.contains("from t = 0.04 to t = 0.06") && msg.contains("2.0 steps"), "{msg}");
    // a sensor beyond the span, named by its record and channel
    let mut rec = parse(csv(&good.iter().map(String::as_str).collect::<Vec<_>>())).unwrap();
    rec.channels[0].x = 70.0;
    let e = explain_passages(&[rec], &base(), &library(), &Options::default()).unwrap_err().to_string();
    assert!(e.starts_with("p.toml") && e.contains("channel[1].x") && e.contains("'w' at x = 70 m is outside the bridge"), "{e}");
}

/// The passage model is stepped at the model's step and sampled at the record's times.
///
/// * A record at 200 Hz (5 ms) is stepped at 1 ms (the least s with 5 ms/s ≤ T₄/16, mode 4 at
///   ~53 Hz), so its samples are those of a record at 1 kHz (stepped at 1 ms too) at the common
///   times, to round-off.
/// * Against a record at 2 kHz (0.5 ms): Newmark's period error `(ωh)²/12` is 0.9 % on mode 4 at
///   1 ms, and a mode's free vibration drifts in phase by about that error over its decay time
///   `1/(ζω)`, i.e. `ε/ζ` ≈ 0.47 rad at ζ = 2 % — most of mode 4's free response, which carries a
///   few per cent of the midspan acceleration: a difference of a few per cent of the RMS, bounded
///   at 5 % (the co-simulation's own sub-step is 1 ms too).
/// * Stepped at the record's 5 ms (as the tool once did) the accelerations are far off (ωh ≈ 1.7
///   on mode 4): ≥ 10 % here.
#[test]
fn a_passage_is_integrated_at_the_model_step_and_sampled_at_the_record_times() {
    use vbi_core::solve::{monolithic_passage, Crossing, ModalBridge, Passage};
    let spec = BeamSpec { modes: 4, ..vbi_fe::reference::pontelagoscuro() };
    let st = BeamWithEffects { base: spec, effects: vec![], frame: None }.state(&[]).unwrap();
    let kmh = 120.0;
    let v = kmh / 3.6;
    let train = Train::parse_csv(TRAIN, "test train").unwrap().remove(0).1;
    let channel =
        Channel { sigma: Some(0.01), ..Channel::at("a_mid", vbi_fe::reference::PONTELAGOSCURO_MIDSPAN, Quantity::Acceleration, "m/s2") };
    let duration = (5.0 + vbi_fe::reference::PONTELAGOSCURO_SPAN + 51.0) / v + 0.5;
    let at = |dt: f64| {
        let n = (duration / dt) as usize;
        let spec = TrainSpec::new("test train", VehicleModelKind::SprungMass, kmh);
        let rec = Record::blank(&format!("{dt} s"), dt, n, vec![channel.clone()], spec, train.clone());
        let a = simulate(&st, &rec, v, -5.0, n).unwrap().remove(0);
        (rec, a)
    };
    let (coarse_rec, coarse) = at(0.005);
    let (_, same_step) = at(0.001);
    let (_, fine) = at(0.0005);
    let peak = same_step.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, a) in coarse.iter().enumerate().take(same_step.len() / 5) {
        assert!((a - same_step[5 * k]).abs() <= 1e-9 * peak, "sample {k}: {a} against {}", same_step[5 * k]);
    }
    let fine_at: Vec<f64> = fine.iter().step_by(10).take(coarse.len()).copied().collect();
    let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let diff = |a: &[f64], b: &[f64]| rms(&a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>());
    let signal = rms(&fine_at);
    let err = diff(&coarse, &fine_at) / signal;
    // the record's step: the core's solver stepped at 5 ms on the same modes and vehicle
    let modal = vbi_update::passage::passage_modal(&st, 0.005).unwrap();
    assert_eq!(modal.n_modes(), 4, "every declared mode lies within the 80 Hz band");
    let veh = VehicleModelKind::SprungMass.model().build(&train, &Default::default()).unwrap();
    let n = coarse.len();
    let cr = Crossing { speed: v, x0: -5.0, dt: 0.005, t_end: (n - 1) as f64 * 0.005, newmark: Default::default() };
    let passage = Passage { record_bridge: true, ..Passage::default() };
    let r = monolithic_passage(&ModalBridge::new(modal.clone()), &veh, &cr, 0.5 * st.span, &passage).unwrap();
    let mut phi = vec![0.0; 4];
    modal.shape_at(channel.x, &mut phi);
    let old: Vec<f64> = r.bridge_a.iter().take(n).map(|q| q.iter().zip(&phi).map(|(a, b)| a * b).sum()).collect();
    let old_err = diff(&old, &fine_at) / signal;
    eprintln!(
        "acceleration RMS {signal:.4} m/s²: 200 Hz record against 2 kHz {:.2} % (record's step: {:.1} %); {} sub-steps",
        100.0 * err,
        100.0 * old_err,
        vbi_update::passage::substeps(&modal, &veh, coarse_rec.dt)
    );
    assert!(err <= 0.05, "{err}");
    assert!(old_err >= 0.10, "the record's step is far off: {old_err}");
}
