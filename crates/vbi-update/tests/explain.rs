//! The loop on data with effects nobody declared: truth models built here with an
//! effect, measurement noise added; the tool is told none of it. It must name the right effect,
//! recover its parameter within its stated uncertainty, cut the error at least 5×, add nothing to
//! noise-only data, and report a non-unique set (with the measurement that separates it) where the
//! data cannot decide — and decide once that measurement is added.
use vbi_core::track::SplitMix;
use vbi_fe::reference::pontelagoscuro;
use vbi_fe::spec::BeamSpec;
use vbi_update::effects::{library, AddedMass, Effect, End, LocalStiffnessLoss, RotationalSpring};
use vbi_update::explain::{explain_modes, Options, Report};
use vbi_update::measured::{Direction, ModalData, Sensor, StaticTest};
use vbi_update::model::{static_deflection, BeamWithEffects};

const SIGMA_F: f64 = 0.003; // relative frequency noise (and declared uncertainty)
const SIGMA_PHI: f64 = 0.01; // shape noise, fraction of each mode's peak

fn base() -> BeamSpec {
    BeamSpec { modes: 10, ..pontelagoscuro() }
}

/// Gaussian noise (Box–Muller on the seeded generator).
fn gauss(rng: &mut SplitMix) -> f64 {
    let (u1, u2) = (rng.uniform().max(1e-300), rng.uniform());
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Measured modes of the truth (the declared beam with `effect` at `p`): `n_modes` modes at seven
/// vertical sensors, noise added; optionally a static load test.
fn measure(effect: Option<(&dyn Effect, &[f64])>, n_modes: usize, with_static: bool, seed: u64) -> ModalData {
    let effects: Vec<&dyn Effect> = effect.iter().map(|e| e.0).collect();
    let p: Vec<f64> = effect.map(|e| e.1.to_vec()).unwrap_or_default();
    let truth = BeamWithEffects { base: base(), effects, frame: None };
    let mm = truth.modal(&p, n_modes).unwrap();
    let l = base().span;
    let sensors: Vec<Sensor> =
        (1..=7).map(|k| Sensor { name: format!("S{k}"), x: k as f64 * l / 8.0, y: 0.0, direction: Direction::Vertical }).collect();
    let mut rng = SplitMix::new(seed);
    let f: Vec<f64> = mm.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI) * (1.0 + SIGMA_F * gauss(&mut rng))).collect();
    let mut shapes = vec![vec![0.0; n_modes]; 7];
    let mut phi = vec![0.0; n_modes];
    for (s, sen) in sensors.iter().enumerate() {
        mm.shape_at(sen.x, &mut phi);
        shapes[s].copy_from_slice(&phi);
    }
    let mut sigma = vec![vec![0.0; n_modes]; 7];
    for k in 0..n_modes {
        let peak = (0..7).map(|s| shapes[s][k].abs()).fold(0.0, f64::max);
        for s in 0..7 {
            shapes[s][k] += SIGMA_PHI * peak * gauss(&mut rng);
            sigma[s][k] = SIGMA_PHI * peak;
        }
    }
    let mut statics = vec![];
    if with_static {
        let w = static_deflection(&truth.state(&p).unwrap(), l / 2.0, 1e5, l / 2.0).unwrap();
        statics.push(StaticTest {
            x_load: l / 2.0,
            load: 1e5,
            x: l / 2.0,
            deflection: w * (1.0 + 0.01 * gauss(&mut rng)),
            sigma: Some(0.01 * w.abs()),
        });
    }
    ModalData {
        name: "synthetic".into(),
        damping_ratio: vec![0.02; n_modes],
        frequency_sigma_hz: Some(f.iter().map(|v| SIGMA_F * v).collect()),
        frequency_hz: f,
        sensors,
        shapes,
        shape_sigma: Some(sigma),
        statics,
    }
}

fn run(data: &ModalData) -> Report {
    let lib = library();
    let r = explain_modes(data, &base(), &lib, &Options::default()).unwrap();
    let (b, a) = r.frequency_rms_percent();
    eprintln!(
        "χ² {:.1} → {:.1} (ν = {}), f rms {b:.2} % → {a:.2} %; effects {:?}, unique {:?}",
        r.chi2_before,
        r.chi2_after,
        r.n_residuals,
        r.effects.iter().map(|e| &e.1).collect::<Vec<_>>(),
        r.unique
    );
    for s in &r.steps {
        eprintln!("  step: {} | equally good {:?} | {:?}", s.reason, s.equally_good, s.discriminating_measurement);
    }
    r
}

/// The error measure: RMS of the normalised residuals, √(χ²/ν).
fn cut(r: &Report) -> f64 {
    (r.chi2_before / r.chi2_after).sqrt()
}

fn assert_found(r: &Report, name: &str, truth: &[f64]) {
    assert_eq!(r.effects.len(), 1, "one effect expected: {:?}", r.effects.iter().map(|e| &e.0).collect::<Vec<_>>());
    assert_eq!(r.effects[0].0, name);
    for (fp, t) in r.effects[0].2.iter().zip(truth) {
        assert!((fp.value - t).abs() <= 3.0 * fp.sigma, "{}: {} ± {} vs truth {t}", fp.param.name, fp.value, fp.sigma);
    }
    assert!(cut(r) >= 5.0, "error cut only {:.1}×", cut(r));
    assert!(r.chi2_after <= r.n_residuals as f64 + 3.0 * (2.0 * r.n_residuals as f64).sqrt(), "not at the noise level");
}

#[test]
fn undeclared_partial_fixity_of_the_supports_is_found() {
    let e = RotationalSpring(End::Both);
    let truth = [1.0]; // kr = 10 EI/L at both ends
    let r = run(&measure(Some((&e, &truth)), 4, false, 1));
    assert_found(&r, "rotational-spring-both", &truth);
    assert!(r.unique[0]);
}

#[test]
fn undeclared_local_stiffness_loss_is_found_at_its_place() {
    let e = LocalStiffnessLoss;
    let truth = [0.3, 0.6];
    let r = run(&measure(Some((&e, &truth)), 5, false, 2));
    assert_found(&r, "local-stiffness-loss", &truth);
}

#[test]
fn added_mass_is_not_unique_from_modes_alone_and_a_load_test_decides() {
    let e = AddedMass;
    let truth = [0.3];
    // modes alone: added mass and a softer beam give the same frequency ratios and shapes
    let r = run(&measure(Some((&e, &truth)), 4, false, 3));
    let s = &r.steps[0];
    assert!(
        s.equally_good.contains(&"added-mass".to_string()) && s.equally_good.contains(&"global-stiffness".to_string()),
        "{:?}",
        s.equally_good
    );
    assert!(!r.unique[0], "a single confident cause here would be wrong");
    let d = s.discriminating_measurement.as_deref().unwrap_or("");
    assert!(d.starts_with("measure the static deflection"), "the measurement that separates them, ranked first: {d}");
    // with the load test the tool picks the right one
    let r = run(&measure(Some((&e, &truth)), 4, true, 3));
    assert_found(&r, "added-mass", &truth);
    assert!(r.unique[0]);
}

#[test]
fn negative_control_noise_only_adds_no_effect() {
    let r = run(&measure(None, 4, true, 4));
    assert!(r.effects.is_empty(), "{:?}", r.effects.iter().map(|e| &e.1).collect::<Vec<_>>());
}
