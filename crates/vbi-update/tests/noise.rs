//! What a passage record says about its own noise (quiet segments: declared, before the train,
//! after its vibration decays), the sidecar's noise and drift fields refused where the record
//! cannot support them (named by file, line and field), and the loop's verdict when the library
//! cannot reach the noise.
use vbi_core::track::SplitMix;
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_fe::spec::BeamSpec;
use vbi_update::effects::Effect;
use vbi_update::explain::Options;
use vbi_update::model::BeamWithEffects;
use vbi_update::noise::NoiseSource;
use vbi_update::passage::{align, simulate, Channel, Quantity, Record, TrainSpec};
use vbi_update::passage_loop::explain_passages;

const TRAIN: &str = include_str!("data/two_coaches.csv");

fn base() -> BeamSpec {
    BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() }
}

fn gauss(rng: &mut SplitMix) -> f64 {
    let (u1, u2) = (rng.uniform().max(1e-300), rng.uniform());
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

fn channel(name: &str, x: f64, quantity: Quantity, unit: &str) -> Channel {
    Channel { offset: true, ..Channel::at(name, x, quantity, unit) }
}

/// A record of `truth` at 100 km/h, its first axle `lead` metres before the bridge at t = 0, with
/// `tail` seconds after the last axle leaves; white noise of 2e-5 m and 0.01 m/s², no σ declared.
fn record(truth: &BeamWithEffects, p: &[f64], lead: f64, tail: f64, seed: u64) -> Record {
    let train = Train::parse_csv(TRAIN, "test train").unwrap().remove(0).1;
    let mid = vbi_fe::reference::PONTELAGOSCURO_MIDSPAN;
    let channels = vec![
        channel("w_mid", mid, Quantity::Displacement, "m"),
        channel("a_mid", mid, Quantity::Acceleration, "m/s2"),
        Channel { offset: false, ..channel("w_q", 0.5 * mid, Quantity::Displacement, "m") },
    ];
    let v = 100.0 / 3.6;
    let dt = 0.005;
    let n = ((lead + vbi_fe::reference::PONTELAGOSCURO_SPAN + train.length) / v / dt + tail / dt) as usize;
    let spec = TrainSpec::new("test train", VehicleModelKind::SprungMass, 100.0);
    let mut rec = Record::blank(&format!("lead {lead} m"), dt, n, channels, spec, train);
    let sim = simulate(&truth.state(p).unwrap(), &rec, v, -lead, n).unwrap();
    let mut rng = SplitMix::new(seed);
    let sd = [2e-5, 0.01, 2e-5];
    rec.values = sim.iter().zip(sd).map(|(s, sg)| s.iter().map(|x| x + sg * gauss(&mut rng)).collect()).collect();
    // an 18 mm offset on the midspan displacement (an LVDT's zero), declared as an offset
    rec.values[0].iter_mut().for_each(|x| *x += 18e-3);
    rec
}

#[test]
fn the_noise_is_read_from_the_record_where_the_bridge_is_at_rest() {
    let declared = BeamWithEffects { base: base(), effects: vec![], frame: None };
    let decay = {
        let m = vbi_update::passage::passage_modal(&declared.state(&[]).unwrap(), 0.005).unwrap();
        m.zeta[0] * m.omega[0]
    };
    let truth_sd = [2e-5, 0.01, 2e-5];
    // 3 s before the train: its noise is the record's before-entry segment (≈ 540 samples: the
    // sample σ's relative scatter 1/√(2·538) ≈ 3 %, bounded at 4 of it)
    let rec = record(&declared, &[], 3.0 * 100.0 / 3.6, 0.5, 1);
    let al = align(&declared, &rec).unwrap();
    let est = rec.with_noise(&al, base().span, decay);
    for (c, sd) in truth_sd.iter().enumerate() {
        let s = est.channels[c].sigma.unwrap();
        assert!(matches!(est.noise[c], NoiseSource::BeforeEntry { seconds } if seconds > 2.5), "{:?}", est.noise[c]);
        assert!((s / sd - 1.0).abs() < 0.12, "channel {c}: σ {s} vs {sd}");
    }
    // the train at once, a long tail: after the vibration has decayed (ln 100/ζω ≈ 11 s here)
    let rec = record(&declared, &[], 1.0, 100f64.ln() / decay + 3.0, 2);
    let al = align(&declared, &rec).unwrap();
    let est = rec.with_noise(&al, base().span, decay);
    for (c, sd) in truth_sd.iter().enumerate() {
        let s = est.channels[c].sigma.unwrap();
        assert!(matches!(est.noise[c], NoiseSource::AfterExit { .. }), "{:?}", est.noise[c]);
        assert!((s / sd - 1.0).abs() < 0.12, "channel {c}: σ {s} vs {sd}");
    }
    // neither: the default is 2 % of the range, which the 18 mm offset does not enter
    let rec = record(&declared, &[], 1.0, 0.5, 3);
    let al = align(&declared, &rec).unwrap();
    let est = rec.with_noise(&al, base().span, decay);
    assert_eq!(est.noise[0], NoiseSource::Default);
    assert!(est.channels[0].sigma.is_none());
    // declared quiet segments take precedence over the automatic ones
    let mut rec = record(&declared, &[], 3.0 * 100.0 / 3.6, 0.5, 4);
    rec.quiet = vec![(0, 300)];
    let est = rec.with_noise(&align(&declared, &rec).unwrap(), base().span, decay);
    assert!(matches!(est.noise[1], NoiseSource::Quiet { seconds } if (seconds - 1.5).abs() < 1e-9), "{:?}", est.noise[1]);
}

/// Write a sidecar and a CSV of 20 s at 100 Hz into a temporary directory; returns the sidecar.
fn files(dir: &std::path::Path, sidecar_extra: &str, channel_extra: &str, gap: bool) -> std::path::PathBuf {
    let mut csv = String::from("time,w\n");
    for k in 0..2000 {
        if gap && k == 700 {
            continue;
        }
        csv += &format!("{},{}\n", 1.0 + k as f64 * 0.01, 1e-5 * (k as f64 * 0.37).sin());
    }
    std::fs::write(dir.join("p.csv"), csv).unwrap();
    let toml = format!(
        "data = \"p.csv\"\n{sidecar_extra}\n[train]\nname = \"ec1-9\"\nmodel = \"sprung-mass\"\nspeed_kmh = 100.0\n\n[[channel]]\nname = \"w\"\nx = 29.7\nquantity = \"displacement\"\nunit = \"m\"\n{channel_extra}\n"
    );
    let p = dir.join("p.toml");
    std::fs::write(&p, toml).unwrap();
    p
}

/// A temporary directory, removed when dropped.
struct Dir(std::path::PathBuf);
impl Dir {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
}
impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn quiet_segments_drift_orders_and_gaps_are_checked_against_the_record() {
    let dir = std::env::temp_dir().join(format!("vbi-noise-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let dir = Dir(dir);
    let err = |side: &str, ch: &str, gap: bool| match Record::from_file(&files(dir.path(), side, ch, gap)).unwrap_err() {
        vbi_update::UpdateError::File(f) => (f.line, f.field, f.reason),
        e => panic!("{e}"),
    };
    // the CSV's clock starts at 1 s and ends at 20.99 s
    let ok = Record::from_file(&files(dir.path(), "quiet = [[1.0, 2.5], [19.0, 20.99]]", "drift_order = 2", false)).unwrap();
    assert_eq!(ok.quiet, vec![(0, 151), (1800, 2000)]);
    assert_eq!(ok.channels[0].trend_order(), Some(2));
    let (line, field, why) = err("quiet = [[1.0, 1.5]]", "", false);
    assert_eq!((line, field.as_str()), (2, "quiet"), "{why}");
    assert!(why.contains("at least 1 s"), "{why}");
    let (line, field, why) = err("quiet = [[0.0, 2.0]]", "", false);
    assert_eq!((line, field.as_str()), (2, "quiet"));
    assert!(why.contains("outside the record"), "{why}");
    // an analysis window: inside the record, the quiet segments inside it
    let w = Record::from_file(&files(dir.path(), "window = [3.0, 18.0]\nquiet = [[3.0, 4.5]]", "", false)).unwrap();
    assert_eq!(w.values[0].len(), 1501);
    assert!((w.t0 - 3.0).abs() < 1e-9, "{}", w.t0);
    assert_eq!(w.quiet, vec![(0, 151)]);
    let (line, field, why) = err("window = [0.5, 18.0]", "", false);
    assert_eq!((line, field.as_str()), (2, "window"));
    assert!(why.contains("outside the record"), "{why}");
    let (_, field, why) = err("window = [3.0, 18.0]\nquiet = [[1.0, 2.5]]", "", false);
    assert_eq!(field, "quiet");
    assert!(why.contains("outside the record"), "{why}");
    // 20 s of a 135 m train at 100 km/h: T·v/(2 L) = 2.06, so a smooth drift of degree 2 at most
    let (line, field, why) = err("", "drift_order = 3", false);
    assert_eq!((line, field.as_str()), (13, "channel[1].drift_order"), "{why}");
    assert!(why.contains("above what the record supports"), "{why}");
    let (_, field, why) = err("", "drift_order = 9", false);
    assert_eq!(field, "channel[1].drift_order", "{why}");
    // a gap: named by time and line, and resampling offered; with `resample` the record is read
    let (line, field, why) = err("", "", true);
    assert_eq!((line, field.as_str()), (702, "time"), "the sample after the gap");
    assert!(why.contains("from t = 7.99 to t = 8.01") && why.contains("resample = true"), "{why}");
    let r = Record::from_file(&files(dir.path(), "resample = true", "", true)).unwrap();
    assert_eq!(r.values[0].len(), 2000);
    assert!((r.dt - 0.01).abs() < 1e-12);
    // the interpolated sample between its neighbours
    let w = |k: usize| 1e-5 * (k as f64 * 0.37).sin();
    assert!((r.values[0][700] - 0.5 * (w(699) + w(701))).abs() < 1e-15);
}

/// Data the library cannot reach: the truth has an extra mass at midspan and a softer beam, the
/// library only track effects. The verdict must say that something is missing, and the effects
/// (if any) are conditional; the noise is the record's own (not declared).
#[test]
fn a_residual_the_library_cannot_reach_is_reported_as_such() {
    let point = vbi_update::effects::PointMassAt;
    let truth = BeamWithEffects { base: base(), effects: vec![&point], frame: None };
    let p = [0.5, 0.15];
    let recs = [record(&truth, &p, 60.0, 0.5, 11), record(&truth, &p, 60.0, 0.5, 12)];
    let lib: Vec<Box<dyn Effect>> = vec![Box::new(vbi_update::effects::LocalDip::default())];
    let r = explain_passages(&recs, &base(), &lib, &Options { max_effects: 2, max_generations: 25, ..Default::default() }).unwrap();
    eprintln!("{}; effects {:?}; steps {:?}", r.adequacy.verdict, r.effects, r.steps.iter().map(|s| &s.reason).collect::<Vec<_>>());
    assert!(!r.adequacy.adequate, "{}", r.adequacy.verdict);
    assert!(r.adequacy.verdict.contains("something the library lacks remains"), "{}", r.adequacy.verdict);
    // the noise came from the records (2.2 s before the train), within the estimate's scatter
    for n in &r.noise {
        assert!(matches!(n.source, NoiseSource::BeforeEntry { .. }), "{n:?}");
    }
    // a smooth misfit: its residuals are far from independent
    assert!(r.steps[0].correlation_time > 5.0, "τ = {}", r.steps[0].correlation_time);
}
