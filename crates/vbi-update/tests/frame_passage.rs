//! Passages on a frame (`vbi_update::frame_passage`): a 30 m Pratt truss whose roller bearing has
//! a longitudinal spring that its declared model lacks. The spring's arching relieves the lower
//! chord near the support, which a chord stiffness factor cannot do: from displacements alone
//! the two are (nearly) interchangeable, from a strain gauge on the end panel's chord they are not.
use std::sync::Arc;
use vbi_core::track::SplitMix;
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_frame::FrameSpec;
use vbi_update::effects::Effect;
use vbi_update::frame_passage::{declared_model, FramePassage};
use vbi_update::passage::{simulate, Channel, Quantity, Record, TrainSpec};
use vbi_update::passage_loop::explain_passages_on_frame;

const TRAIN: &str = include_str!("data/two_coaches.csv");

/// A 30 m Pratt truss, six 5 m panels, 5 m deep, girders 5 m apart, a floor of cross beams and
/// two stringers under the rails; the roller end free along x (module docs).
fn truss() -> String {
    include_str!("data/pratt-30m.frame").into()
}

fn gauss(rng: &mut SplitMix) -> f64 {
    let (u1, u2) = (rng.uniform().max(1e-300), rng.uniform());
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

fn channel(name: &str, quantity: Quantity, node: Option<&str>, member: Option<&str>, sigma: f64) -> Channel {
    Channel {
        sigma: Some(sigma),
        offset: quantity != Quantity::Acceleration,
        node: node.map(Into::into),
        member: member.map(Into::into),
        station: member.map(|_| 0.5),
        fibre_yz: member.map(|_| [0.0, 0.0]),
        ..Channel::at(name, f64::NAN, quantity, if quantity == Quantity::Strain { "-" } else { "m" })
    }
}

const SIGMA_W: f64 = 1e-4;
const SIGMA_E: f64 = 1e-6;

/// Empty records (their channels and timing) at 100 km/h, the first axle 5 m before the bridge.
fn skeleton(with_strains: bool) -> Record {
    let train = Train::parse_csv(TRAIN, "test train").unwrap().remove(0).1;
    let mut channels = vec![
        channel("w_mid", Quantity::Displacement, Some("La3"), None, SIGMA_W),
        channel("w_q", Quantity::Displacement, Some("Lb2"), None, SIGMA_W),
    ];
    if with_strains {
        channels.push(channel("e_end", Quantity::Strain, None, Some("LCa0"), SIGMA_E));
        channels.push(channel("e_mid", Quantity::Strain, None, Some("LCa3"), SIGMA_E));
    }
    let (v, dt) = (100.0 / 3.6, 0.005);
    let n = ((5.0 + 30.0 + train.length) / v / dt) as usize + 200;
    let spec = TrainSpec::new("test train", VehicleModelKind::SprungMass, 100.0);
    Record::blank(&format!("truss{}", if with_strains { " with gauges" } else { "" }), dt, n, channels, spec, train)
}

/// The record of the truth (the roller's spring 10^7.7 N/m) with white noise.
fn record(with_strains: bool, seed: u64) -> Record {
    let spec = FrameSpec::parse(&truss(), "truss.frame").unwrap();
    let mut rec = skeleton(with_strains);
    let fp = Arc::new(FramePassage::new(spec, 12, 0.01, std::slice::from_ref(&rec)).unwrap());
    let own = fp.effects();
    let spring = own.iter().find(|e| e.name() == "roller-friction").unwrap();
    let mut truth = declared_model(fp).unwrap();
    truth.effects = vec![spring.as_ref() as &dyn Effect];
    let n = rec.values[0].len();
    let sim = simulate(&truth.state(&[7.7]).unwrap(), &rec, 100.0 / 3.6, -5.0, n).unwrap();
    let mut rng = SplitMix::new(seed);
    rec.values = sim.iter().zip(&rec.channels).map(|(s, c)| s.iter().map(|x| x + c.sigma.unwrap() * gauss(&mut rng)).collect()).collect();
    rec
}

fn explain(with_strains: bool) -> vbi_update::passage_loop::PassageReport {
    let rec = record(with_strains, 11);
    let spec = FrameSpec::parse(&truss(), "truss.frame").unwrap();
    let fp = FramePassage::new(spec, 12, 0.01, std::slice::from_ref(&rec)).unwrap();
    let lib = vbi_update::effects::library();
    explain_passages_on_frame(&[rec], fp, &lib, &Default::default()).unwrap()
}

#[test]
fn a_roller_spring_is_told_from_a_chord_stiffness_by_a_strain_gauge_on_the_end_panel() {
    // displacements alone (0.1 mm noise, about 3 % of the peak): the spring and a chord stiffness
    // factor explain them equally well, and the loop names the gauge that separates them
    let disp = explain(false);
    let first = &disp.steps[0];
    assert!(!disp.unique[0], "{:?}", first.reason);
    for e in ["roller-friction", "chord-stiffness"] {
        assert!(first.equally_good.iter().any(|g| g == e), "{:?}", first.equally_good);
    }
    let sep = first.discriminating_measurement.as_deref().unwrap_or("");
    assert!(sep.starts_with("measure the peak strain at lower_chord_end"), "{sep}");
    // with gauges at the end panel's and the middle panel's lower chord (1 µε): the spring alone,
    // at its value (the truth 7.7 within three of its standard deviations), the residual at the
    // noise
    let both = explain(true);
    assert!(both.unique[0] && both.effects.len() == 1, "{:?}", both.steps.iter().map(|s| &s.reason).collect::<Vec<_>>());
    let (name, _, p) = &both.effects[0];
    assert_eq!(name, "roller-friction");
    assert!((p[0].value - 7.7).abs() < 3.0 * p[0].sigma && p[0].sigma < 0.02, "{:?}", p[0]);
    assert!(both.adequacy.adequate && both.adequacy.noise_ratio <= vbi_update::explain::ADEQUATE_RATIO, "{:?}", both.adequacy);
    assert!(both.chi2_after < 1.1 * both.n_residuals as f64, "{} for {}", both.chi2_after, both.n_residuals);
}

/// A sidecar with one channel (`extra` its placement) and a CSV beside it.
fn sidecar(dir: &std::path::Path, extra: &str) -> std::path::PathBuf {
    let unit = if extra.contains("strain") { "-" } else { "m" };
    let mut csv = String::from("time,g\n");
    for i in 0..400 {
        csv += &format!("{},{}\n", 0.01 * i as f64, 0.0);
    }
    std::fs::write(dir.join("p.csv"), csv).unwrap();
    std::fs::write(dir.join("two_coaches.csv"), TRAIN).unwrap();
    let toml = format!(
        "data = \"p.csv\"\n[train]\nname = \"two_coaches.csv\"\nmodel = \"sprung-mass\"\nspeed_kmh = 100.0\n\n\
         [[channel]]\nname = \"g\"\n{extra}\nunit = \"{unit}\"\nsigma = 1e-6\n"
    );
    let p = dir.join("p.toml");
    std::fs::write(&p, toml).unwrap();
    p
}

#[test]
fn frame_channels_the_frame_lacks_are_named_by_file_line_and_field() {
    let dir = std::env::temp_dir().join(format!("vbi-frame-passage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = FrameSpec::parse(&truss(), "truss.frame").unwrap();
    let cases = [
        ("quantity = \"strain\"\nmember = \"LCa9\"\nfibre_yz = [0.0, 0.0]", "channel[1].member", 10, "'LCa9' is not a member"),
        ("quantity = \"strain\"\nmember = \"LCa0\"\nfibre_yz = [0.0, 3.0]", "channel[1].fibre_yz", 11, "outside section 'chord'"),
        ("quantity = \"strain\"\nmember = \"LCa0\"", "channel[1].fibre_yz", 7, "needs its fibre"),
        ("quantity = \"strain\"\nmember = \"LCa0\"\nstation = 1.5\nfibre_yz = [0.0, 0.0]", "channel[1].station", 11, "0 to 1"),
        ("quantity = \"displacement\"\nnode = \"Zz1\"", "channel[1].node", 10, "'Zz1' is not a node"),
    ];
    for (extra, field, line, why) in cases {
        let path = sidecar(&dir, extra);
        let rec = match Record::from_file(&path) {
            Ok(r) => r,
            Err(e) => panic!("{extra}: {e}"),
        };
        let e = FramePassage::new(spec.clone(), 12, 0.01, &[rec]).unwrap_err().to_string();
        assert!(e.contains("p.toml") && e.contains(field) && e.contains(&format!(":{line}")) && e.contains(why), "{extra}: {e}");
    }
    // a beam model refuses a frame's channel, and a beam's channel without x is refused on reading
    let path = sidecar(&dir, "quantity = \"strain\"\nmember = \"LCa0\"\nfibre_yz = [0.0, 0.0]");
    let rec = Record::from_file(&path).unwrap();
    let base = vbi_fe::spec::BeamSpec { span: 30.0, ..vbi_fe::reference::pontelagoscuro() };
    let e = vbi_update::passage_loop::explain_passages(&[rec], &base, &vbi_update::effects::library(), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("channel[1].channel") && e.contains("the model is not a frame"), "{e}");
    let path = sidecar(&dir, "quantity = \"strain\"");
    let e = Record::from_file(&path).unwrap_err().to_string();
    assert!(e.contains("channel[1].x") && e.contains("a frame's: `node` or `member`"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The 2D beam an engineer would declare for the truss: its mass per metre and the EI that gives
/// its first vertical frequency (`f₁ = π/(2L²)·√(EI/m)`), simply supported, 1 % damping.
fn equivalent_beam(spec: &FrameSpec) -> vbi_fe::spec::BeamSpec {
    let fr = vbi_frame::Frame::new(spec.clone()).unwrap();
    let md = fr.modes(12).unwrap();
    let kinds = fr.classify(&md);
    let f1 = (0..md.len())
        .find(|&j| kinds[j].kind == vbi_frame::modes::ModeKind::Vertical && kinds[j].global > 0.8)
        .map(|j| md.frequencies_hz()[j])
        .unwrap();
    let (l, m) = (30.0, spec.total_mass() / 30.0);
    let ei = m * (2.0 * f1 * l * l / std::f64::consts::PI).powi(2);
    vbi_fe::spec::BeamSpec {
        span: l,
        ei,
        mass_per_length: m,
        modes: 10,
        damping: vbi_fe::spec::DampingSpec {
            kind: vbi_fe::spec::DampingKind::Constant,
            ratio: 0.01,
            modes: None,
            frequencies_hz: None,
            ratios: None,
        },
        ..vbi_fe::reference::pontelagoscuro()
    }
}

#[test]
fn a_beam_declared_for_a_frames_records_adds_nothing_or_says_it_is_inadequate() {
    // the frame as declared is the truth (no undeclared effect); the beam reads the same samples
    // at the nodes' x: the beam's own error is the only residual, so any effect it adds must come
    // with the verdict that the model does not reach the noise
    let spec = FrameSpec::parse(&truss(), "truss.frame").unwrap();
    let mut rec = skeleton(false);
    let fp = Arc::new(FramePassage::new(spec.clone(), 12, 0.01, std::slice::from_ref(&rec)).unwrap());
    let truth = declared_model(fp).unwrap();
    let n = rec.values[0].len();
    let sim = simulate(&truth.state(&[]).unwrap(), &rec, 100.0 / 3.6, -5.0, n).unwrap();
    let mut rng = SplitMix::new(3);
    rec.values = sim.iter().zip(&rec.channels).map(|(s, c)| s.iter().map(|x| x + c.sigma.unwrap() * gauss(&mut rng)).collect()).collect();
    // the frame itself adds nothing to its own records and reaches their noise
    let fp = FramePassage::new(spec.clone(), 12, 0.01, std::slice::from_ref(&rec)).unwrap();
    let own = explain_passages_on_frame(std::slice::from_ref(&rec), fp, &vbi_update::effects::library(), &Default::default()).unwrap();
    assert!(own.effects.is_empty() && own.adequacy.adequate, "{:?}: {}", own.effects, own.adequacy.verdict);
    for (c, x) in rec.channels.iter_mut().zip([15.0, 10.0]) {
        (c.x, c.node) = (x, None);
    }
    let r =
        vbi_update::passage_loop::explain_passages(&[rec], &equivalent_beam(&spec), &vbi_update::effects::library(), &Default::default())
            .unwrap();
    eprintln!(
        "beam on frame data: χ² {:.0} → {:.0} (ν {}), {}; effects {:?}",
        r.chi2_before,
        r.chi2_after,
        r.n_residuals,
        r.adequacy.verdict,
        r.effects.iter().map(|e| &e.1).collect::<Vec<_>>()
    );
    assert!(r.effects.is_empty() || !r.adequacy.adequate, "{:?} with the verdict {}", r.effects, r.adequacy.verdict);
    // and effects that only trade against each other are named so
    let named = r.questioned.iter().flatten().filter(|q| q.contains("compensates")).count();
    assert!(r.effects.len() < 2 || named >= 2, "{:?}: {:?}", r.effects, r.questioned);
}

#[test]
fn the_global_screening_finds_the_same_spring_from_the_bounds() {
    // `Options::global` (`vbi explain --global`): the frame's effects screened by DE over their
    // bounds, not from the file's values; on the records with both gauges it must reach what the
    // local screening does (the spring alone, its value within three standard deviations)
    let rec = record(true, 11);
    let spec = FrameSpec::parse(&truss(), "truss.frame").unwrap();
    let fp = FramePassage::new(spec, 12, 0.01, std::slice::from_ref(&rec)).unwrap();
    let lib = vbi_update::effects::library();
    let opt = vbi_update::explain::Options { global: true, ..Default::default() };
    let r = explain_passages_on_frame(&[rec], fp, &lib, &opt).unwrap();
    assert!(r.unique[0] && r.effects.len() == 1, "{:?}", r.steps.iter().map(|s| &s.reason).collect::<Vec<_>>());
    let (name, _, p) = &r.effects[0];
    assert_eq!(name, "roller-friction");
    assert!((p[0].value - 7.7).abs() < 3.0 * p[0].sigma && p[0].sigma < 0.02, "{:?}", p[0]);
}
