//! Each stage of the assessment on its own, against closed forms and invariants; one real passage
//! through the master and the FMUs, and its cache record.
use vbi_assess::bridge::{E_STEEL, TRUSS_HEIGHT};
use vbi_assess::damage::{damage, StressHistories, Years};
use vbi_assess::{AssessError, Bridge, BridgeInput, Options, Passage, PassageCache, PassageSpec, StressChain};
use vbi_core::train::Train;
use vbi_core::vehicle::{Suspensions, VehicleModelKind};
use vbi_fatigue::damage::TrafficMix;
use vbi_fatigue::rainflow::Residue;
use vbi_fatigue::sn::{Ec3, Factors, SnCurve};

/// A passage of `n` samples with mode 1 at `q1` and the other modes at rest.
fn one_mode(n_modes: usize, q1: f64) -> Passage {
    let mut q = vec![vec![0.0; 3]; n_modes];
    q[0] = vec![0.0, q1, 0.0];
    Passage { t: vec![0.0, 0.1, 0.2], q, x: vec![], fz: vec![] }
}

#[test]
fn beam_chord_stresses_are_the_first_modes_moment_over_the_section_modulus() {
    let b = Bridge::new(BridgeInput::Beam).unwrap();
    assert_eq!(b.points().len(), 2);
    let StressChain::Beam { ei, w, .. } = &b.chain else { panic!("the 2D chain") };
    assert!((w - 2.0 * ei / (E_STEEL * TRUSS_HEIGHT)).abs() <= 1e-15 * w);
    // a beam of any spec: the same chain with its own W; its dead load and span its own
    let mut spec = vbi_fe::reference::pontelagoscuro();
    spec.span = 30.0;
    let short = Bridge::new(BridgeInput::BeamSpec { spec: Box::new(spec.clone()), w: *w }).unwrap();
    assert!((short.span() - 30.0).abs() < 1e-12 && short.title.contains("30.00 m"));
    let m = spec.mass_per_length * 9.81 * 30.0 * 30.0 / 8.0;
    assert!((short.dead_stresses().unwrap()[0] - m / w / 1e6).abs() < 1e-12 * m / w / 1e6);
    assert!(matches!(Bridge::new(BridgeInput::BeamSpec { spec: Box::new(spec), w: 0.0 }), Err(vbi_assess::AssessError::Option { .. })));
    let spec = vbi_fe::reference::pontelagoscuro();
    let (l, m) = (spec.span, spec.mass_per_length);
    // mode 1 of a simply supported beam, mass-normalised: φ = √(2/(mL)) sin(πx/L), so at midspan
    // φ″ = −(π/L)² √(2/(mL)) and M = −EI φ″ q: sagging, the lower chord in tension
    let q1 = 1e-3;
    let s = b.stresses(&one_mode(b.modal.n_modes(), q1)).unwrap();
    let exact = ei * (std::f64::consts::PI / l).powi(2) * (2.0 / (m * l)).sqrt() * q1 / w / 1e6;
    // cubic Hermite elements: the nodal curvature's error is O((πh/L)²/12) = 1.3e-3 for 25 elements
    let tol = 1.5 * (std::f64::consts::PI / spec.elements as f64).powi(2) / 12.0;
    assert!((s[0][1] / exact - 1.0).abs() <= tol, "lower chord {} MPa against {exact} MPa (tolerance {tol:e})", s[0][1]);
    assert_eq!(s[1][1], -s[0][1], "upper chord: the same in compression");
    assert!(s[0][0] == 0.0 && s[0][2] == 0.0, "no motion, no stress");
}

#[test]
fn a_frame_without_check_members_is_refused_by_name() {
    let mut model = vbi_frame::model::pontelagoscuro_calibrated();
    model.checks.clear();
    let e = Bridge::new(BridgeInput::Frame { model: Box::new(model), modes: vbi_assess::ModeSet::Count(20) }).err().unwrap();
    assert!(matches!(e, AssessError::NoCheckPoints { .. }), "{e}");
    let e = Bridge::new(BridgeInput::Frame {
        model: Box::new(vbi_frame::model::pontelagoscuro_calibrated()),
        modes: vbi_assess::ModeSet::Count(1),
    })
    .err()
    .unwrap();
    assert!(e.to_string().starts_with("--modes 1: at least two modes"), "{e}");
}

#[test]
fn damage_is_miners_sum_over_the_mix_on_the_closed_form_curve() {
    // 10 full cycles of 100 MPa range (above Δσ_D: slope 3) in train A, 4 of 60 MPa in train B
    let wave = |cycles: usize, amp: f64| -> Vec<f64> {
        let mut v = vec![0.0];
        for _ in 0..cycles {
            v.extend([amp, -amp]);
        }
        v.push(0.0);
        v
    };
    let h =
        |train: &str, s: Vec<f64>| StressHistories { train: train.into(), time: (0..s.len()).map(|k| k as f64).collect(), stress: vec![s] };
    let histories = vec![h("a", wave(10, 50.0)), h("b", wave(4, 30.0))];
    let mix = TrafficMix { name: "test".into(), trains: vec![("a".into(), 3.0), ("b".into(), 5.0)] };
    let ec3 = Ec3::category(71.0, Factors::default()).unwrap();
    let years = Years { service: 100.0, past: 10.0 };
    let points = [("p".to_string(), "m".to_string())];
    let r = damage(&points, &[0.0], &histories, &[&ec3 as &dyn SnCurve], &mix, Residue::Half, years).unwrap();
    assert_eq!(r.len(), 1);
    let n_f = |s: f64| ec3.cycles_to_failure(s, -s / 2.0, s / 2.0);
    assert!(60.0 >= ec3.delta_d(), "both full ranges on the slope-3 branch");
    let closed = |s: f64| 2e6 * (71.0 / s).powi(3);
    assert!((n_f(100.0) / closed(100.0) - 1.0).abs() < 1e-12);
    // a history 0, +A, −A, …, +A, −A, 0 with n pairs holds n − ½ cycles of range 2A and two half
    // cycles of range A (its ends); 2A = 100 and 60 MPa lie on the slope-3 branch, A = 50 and
    // 30 MPa between Δσ_L and Δσ_D on the slope-5 one: N = 5e6 (Δσ_D/Δσ)⁵
    let slope5 = |s: f64| 5e6 * (ec3.delta_d() / s).powi(5);
    assert!(ec3.delta_l() < 30.0 && 50.0 < ec3.delta_d());
    let (ra, rb) = (r[0].per_passage[0].1, r[0].per_passage[1].1);
    let (want_a, want_b) = (9.5 / closed(100.0) + 1.0 / slope5(50.0), 3.5 / closed(60.0) + 1.0 / slope5(30.0));
    assert!((ra / want_a - 1.0).abs() < 1e-12, "train a: {ra} against {want_a}");
    assert!((rb / want_b - 1.0).abs() < 1e-12, "train b: {rb} against {want_b}");
    let per_day = 3.0 * ra + 5.0 * rb;
    assert!((r[0].life.service - 365.0 * 100.0 * per_day).abs() <= 1e-12 * r[0].life.service);
    assert!((r[0].life.remaining_years - (1.0 - 365.0 * 10.0 * per_day) / (365.0 * per_day)).abs() <= 1e-9 * r[0].life.remaining_years);
}

#[test]
fn options_and_mixes_are_refused_before_anything_runs() {
    let bad = |o: Options| o.check().unwrap_err().to_string();
    assert!(bad(Options { years: Years { service: f64::NAN, past: 0.0 }, ..Default::default() }).starts_with("--service-years NaN"));
    assert!(bad(Options { step: 0.0, ..Default::default() }).starts_with("--step 0"));
    assert!(bad(Options { category: 70.0, ..Default::default() }).contains("70"));
    assert!(Options::default().check().is_ok());
    assert!(vbi_assess::mix("no/such/mix.csv").unwrap_err().to_string().starts_with("--mix no/such/mix.csv"));
    assert_eq!(vbi_assess::trains(&vbi_assess::mix("heavy").unwrap()).unwrap().len(), 4);
    let unknown = TrafficMix { name: "m".into(), trains: vec![("ec1-99".into(), 1.0)] };
    assert!(matches!(vbi_assess::trains(&unknown), Err(AssessError::UnknownTrain { .. })));
}

fn spec(name: &str) -> PassageSpec {
    PassageSpec {
        name: name.into(),
        train: Train::catalogue(name).unwrap(),
        model: VehicleModelKind::ThreeDof,
        vehicles: Suspensions::default(),
        step: 1e-3,
        max_steps: 1_000_000,
        speed_factor: 1.0,
    }
}

#[test]
fn a_passage_key_changes_with_every_input_it_is_a_function_of() {
    let base = spec("ec1-5");
    let k = |s: &PassageSpec, modal: &str, n: usize, build: u64| s.key(modal, n, build);
    let k0 = k(&base, "h", 10, 1);
    let mut keys = vec![k(&base, "g", 10, 1), k(&base, "h", 11, 1), k(&base, "h", 10, 2), k(&spec("ec1-6"), "h", 10, 1)];
    let mut s = base.clone();
    s.model = VehicleModelKind::SprungMass;
    keys.push(k(&s, "h", 10, 1));
    let mut s = base.clone();
    s.vehicles.car.ks *= 1.01;
    keys.push(k(&s, "h", 10, 1));
    let mut s = base.clone();
    s.step = 2e-3;
    keys.push(k(&s, "h", 10, 1));
    let mut s = base.clone();
    s.train.axles[3].load *= 1.001;
    keys.push(k(&s, "h", 10, 1));
    // another speed: another key, and another FMU (a C identifier)
    let fast = base.at_speed(1.1);
    keys.push(k(&fast, "h", 10, 1));
    assert_eq!(fast.fmu_name(), "ec1_5_s110");
    assert!((fast.train.speed / base.train.speed - 1.1).abs() < 1e-15 && (fast.at_speed(1.0).train.speed - base.train.speed).abs() < 1e-12);
    for (i, key) in keys.iter().enumerate() {
        assert_ne!(key, &k0, "input {i} is not in the key");
    }
    assert_eq!(k(&base.clone(), "h", 10, 1), k0, "the same inputs, the same key");
}

#[test]
fn a_real_passage_through_the_master_is_cached_verified_and_refused_when_corrupt() {
    let dir = tempfile::tempdir().unwrap();
    let bridge = Bridge::new(BridgeInput::Beam).unwrap();
    let fmu = dir.path().join("bridge.fmu");
    vbi_pack::bridge_fmu(&fmu, &bridge.modal, "b", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP).unwrap();
    let s = spec("ec1-9");
    let n_modes = bridge.modal.n_modes();
    let p = vbi_assess::passage::simulate(&fmu, n_modes, &s, dir.path()).unwrap();
    let na = s.train.axles.len();
    assert_eq!((p.q.len(), p.x.len(), p.fz.len()), (n_modes, na, na));
    assert!(p.t.windows(2).all(|w| w[1] > w[0]) && p.t.iter().all(|t| t.is_finite()));
    // the last axle leaves, then 3 s of free vibration
    let left = p.x[na - 1].iter().position(|x| *x > 59.4).unwrap();
    assert!((p.t[p.t.len() - 1] - p.t[left] - vbi_assess::passage::FREE_VIBRATION).abs() <= 2e-3);
    // while the whole train is on the span, the contact forces carry its weight (±20 %: the cars bounce)
    let weight: f64 = s.train.axles.iter().map(|a| a.load).sum();
    let on = (0..p.t.len()).filter(|&k| p.x.iter().all(|x| x[k] > 0.0 && x[k] < 59.4)).collect::<Vec<_>>();
    for &k in &on {
        let f: f64 = p.fz.iter().map(|f| f[k]).sum();
        assert!((f / weight - 1.0).abs() < 0.2, "t = {}: {f} N against {weight} N", p.t[k]);
    }
    // the cache: the record read back is the passage; a flipped byte is refused, not used
    let cache = PassageCache::open(&dir.path().join("cache")).unwrap();
    let key = s.key(&bridge.modal_hash(), n_modes, cache.build);
    assert_eq!(cache.load(&s.name, &key, n_modes, na).unwrap(), None, "absent");
    cache.save(&s.name, &key, &p).unwrap();
    assert_eq!(cache.load(&s.name, &key, n_modes, na).unwrap().as_ref(), Some(&p));
    let f = cache.file(&s.name, &key);
    let mut b = std::fs::read(&f).unwrap();
    let k = b.len() - 100;
    b[k] ^= 1;
    std::fs::write(&f, &b).unwrap();
    assert!(cache.load(&s.name, &key, n_modes, na).is_err(), "a flipped bit is refused");
    // another key's record under this key's name (a hash collision, a copied file) is refused
    cache.save(&s.name, &key, &p).unwrap();
    let other = s.key(&bridge.modal_hash(), n_modes, cache.build ^ 1);
    std::fs::copy(cache.file(&s.name, &key), cache.file(&s.name, &other)).unwrap();
    assert!(cache.load(&s.name, &other, n_modes, na).is_err(), "the key inside the record is checked");
}

#[test]
fn the_abcd_options_are_refused_before_anything_runs() {
    use vbi_assess::abcd::AbcdOptions;
    assert!(AbcdOptions::default().check().is_ok());
    for bad in [
        AbcdOptions { steps: vec![], ..Default::default() },
        AbcdOptions { steps: vec![0.01, 0.0], ..Default::default() },
        AbcdOptions { steps: vec![f64::NAN], ..Default::default() },
        AbcdOptions { initial_mode1: f64::INFINITY, ..Default::default() },
        AbcdOptions { modes: 0, ..Default::default() },
    ] {
        let e = vbi_assess::abcd::run(&bad, std::path::Path::new("/nonexistent/never-created")).unwrap_err();
        assert!(matches!(e, vbi_assess::AssessError::Option { .. }), "{e}");
    }
}

#[test]
fn the_lateral_trend_of_an_exponential_decay_is_its_decay_over_all_but_one_second() {
    // y = e^{−λt} on [0, T]: the first second's largest |y| is 1 (t = 0), the last second's is
    // e^{−λ(T−1)} (t = T − 1)
    let (lambda, t_end, h) = (0.7, 5.0, 0.01);
    let t: Vec<f64> = (0..=500).map(|i| i as f64 * h).collect();
    let y: Vec<f64> = t.iter().map(|t| (-lambda * t).exp()).collect();
    let r = vbi_assess::abcd::lateral_trend(&t, &y);
    assert!((r - (-lambda * (t_end - 1.0)).exp()).abs() < 1e-12, "{r}");
}

#[test]
fn the_codes_rules_against_hand_calculations() {
    // one full cycle 0 → −80 → 0 (a compressed member) a passage, and its two half cycles
    let h = StressHistories { train: "a".into(), time: vec![0.0, 1.0, 2.0, 3.0], stress: vec![vec![0.0, -80.0, 0.0, -80.0]] };
    let mix = TrafficMix { name: "test".into(), trains: vec![("a".into(), 1.0)] };
    let years = Years { service: 100.0, past: 0.0 };
    let points = [("p".to_string(), "m".to_string())];
    let d = |opt: &Options, dead: f64| {
        let (e, r) = (opt.ec3().unwrap(), opt.riveted().unwrap());
        damage(&points, &[dead], std::slice::from_ref(&h), &[&e as &dyn SnCurve, &r], &mix, Residue::Half, years).unwrap()
    };
    let seed = Options { rules: vbi_assess::CodeRules::seed(), ..Default::default() };
    let code = Options::default();
    // the counted cycles: one of 80 MPa and two halves of 80 MPa (0 → −80 → 0 → −80): 1.5 cycles at 80
    // seed: 1.5/N(80) on category 71 (slope 3); §7.2.1 with σ_G = −40 (wholly compressed, −120 … −40):
    // 0.6 · 80 = 48 MPa, between Δσ_L and Δσ_D: N = 5e6 (Δσ_D/48)⁵
    let ec3 = Ec3::category(71.0, Factors::default()).unwrap();
    let n80 = 2e6 * (71.0f64 / 80.0).powi(3);
    let r = d(&seed, -40.0);
    assert!((r[0].per_passage[0].1 / (1.5 / n80) - 1.0).abs() < 1e-12, "seed rules ignore the dead load: {}", r[0].per_passage[0].1);
    let r = d(&code, -40.0);
    let want = 1.5 / (5e6 * (ec3.delta_d() / 48.0).powi(5));
    assert!((r[0].per_passage[0].1 / want - 1.0).abs() < 1e-12, "§7.2.1: {} against {want}", r[0].per_passage[0].1);
    // with a dead load of +100 MPa the cycles lie in tension (20 … 100): the full range counts, and
    // the riveted curve sees R = 0.2: f = 0.8/0.88, N = 2e6 (f·71/80)⁵
    let r = d(&code, 100.0);
    assert!((r[0].per_passage[0].1 / (1.5 / n80) - 1.0).abs() < 1e-12);
    let f = 0.8 / 0.88;
    assert!((r[1].per_passage[0].1 / (1.5 / (2e6 * (f * 71.0 / 80.0f64).powi(5))) - 1.0).abs() < 1e-12);
    // γ_Mf = 1.35 (safe life, high consequence) on the seed's full range: N = 2e6 (71/1.35/80)³
    let safe = Options {
        rules: vbi_assess::CodeRules {
            method: vbi_assess::Method::SafeLife,
            consequence: vbi_assess::Consequence::High,
            ..vbi_assess::CodeRules::seed()
        },
        ..Default::default()
    };
    let r = d(&safe, 0.0);
    assert!((r[0].per_passage[0].1 / (1.5 / (2e6 * (71.0 / 1.35 / 80.0f64).powi(3))) - 1.0).abs() < 1e-12);
    let bad = Options { rules: vbi_assess::CodeRules { gamma_ff: 0.8, ..Default::default() }, ..Default::default() };
    assert!(bad.check().unwrap_err().to_string().starts_with("--gamma-ff 0.8"));
    assert!(damage(&points, &[], &[h], &[&ec3 as &dyn SnCurve], &mix, Residue::Half, years).is_err());
}

#[test]
fn dead_load_stresses_of_the_beam_and_the_frame() {
    // the beam: μ g L²/8 over W, the lower chord in tension
    let b = Bridge::new(BridgeInput::Beam).unwrap();
    let StressChain::Beam { w, .. } = &b.chain else { panic!("the 2D chain") };
    let spec = vbi_fe::reference::pontelagoscuro();
    let m = spec.mass_per_length * 9.81 * spec.span.powi(2) / 8.0;
    let dead = b.dead_stresses().unwrap();
    assert!((dead[0] - m / w / 1e6).abs() < 1e-12 * dead[0] && dead[1] == -dead[0], "{dead:?}");
    // the frame: the two girders' upper chords carry the compression of the span's dead-load moment
    // over the height between chord axes, M/h, less what the upper bracing and struts share with
    // them (their area along x is about a tenth of the chords'); the lower chords share their
    // tension with the stringers and the lower bracing as well
    let fr = Bridge::new(BridgeInput::Frame {
        model: Box::new(vbi_frame::model::pontelagoscuro_reconstructed()),
        modes: vbi_assess::ModeSet::Count(20),
    })
    .unwrap();
    let dead = fr.dead_stresses().unwrap();
    let pts = fr.points();
    let at = |member: &str| -> Vec<f64> { pts.iter().zip(&dead).filter(|((_, m), _)| m == member).map(|(_, d)| *d).collect() };
    let (lower, upper) = (at("lower_chord"), at("upper_chord"));
    assert!(lower.iter().all(|&s| s > 0.0) && upper.iter().all(|&s| s < 0.0), "lower {lower:?} upper {upper:?}");
    assert!(dead.iter().all(|s| s.is_finite() && s.abs() < 235.0));
    let spec = vbi_frame::model::pontelagoscuro_reconstructed();
    let chord = spec.sections.iter().find(|s| s.name == "chord").unwrap().a;
    let w = spec.total_mass() * 9.81 / 59.4;
    let x = 24.75; // the check panel's node nearer the support (the panel UCa5, 24.75 … 29.7 m)
    let m = w * x * (59.4 - x) / 2.0;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let share = -mean(&upper) * 1e6 * chord * 2.0 * 7.5 / m;
    assert!((0.7..1.0).contains(&share), "the upper chords carry {share:.3} of M/h");
    assert!(mean(&lower) < -mean(&upper), "the lower chords share their tension with the floor");
}
