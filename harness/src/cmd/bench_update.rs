//! `vbi bench-update`: the optimisers on a two-parameter model update, side by side in one run:
//! DE/rand/1/bin, DE-Q, and scipy's `differential_evolution` (polish off, in the test venv) on the
//! same objective — evaluations and wall time to reach the same objective value. The objective is
//! the seed's eq. 6.18 (w₁ = w₂ = 1) of the 59.4 m beam with two effects (uniform added mass and a
//! rotational spring at both supports) against noise-free modes of a truth with added mass +30 %
//! and kr = 10 EI/L: its minimum is 0. scipy calls the very same Rust objective through
//! `vbi objective` (one process, parameters in and values out over a pipe).
use anyhow::{ensure, Context, Result};
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::time::Instant;
use vbi_fe::spec::BeamSpec;
use vbi_update::compare::{objective, pair_modes};
use vbi_update::effects::{AddedMass, End, RotationalSpring};
use vbi_update::measured::{Direction, ModalData, Sensor};
use vbi_update::model::{measured_shapes, BeamWithEffects};
use vbi_update::optimize::{minimize, DeOptions};

/// Arguments of `vbi bench-update`.
#[derive(clap::Args)]
pub struct Args {
    /// Python interpreter with scipy (default: .venv/bin/python, made by scripts/test.sh).
    #[arg(long, default_value = ".venv/bin/python")]
    python: PathBuf,
    /// Objective value to reach.
    #[arg(long, default_value_t = 1e-8)]
    target: f64,
    /// Seeds (the median is reported).
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// Instead: `vbi explain` on two passage records with the whole effects library (a six-car
    /// train, four channels at 200 Hz), the time of every stage, and the old path (one simulation
    /// per scan grid point, the core's solver per evaluation) measured beside it.
    #[arg(long)]
    passages: bool,
    /// Length of each passage record (s), with `--passages`.
    #[arg(long, default_value_t = 30.0)]
    duration: f64,
    /// Instead: the reconstruction of the Pontelagoscuro frame from its evidence (`vbi explain
    /// --frame --evidence`), on all cores and on one, with the cost of each part of one model
    /// evaluation measured beside it.
    #[arg(long)]
    reconstruct: bool,
    /// Instead: `vbi explain --frame` on two passage records of the reconstructed Pontelagoscuro
    /// frame (20 modes, the whole frame library: its `vary` lines and the library's track, damping
    /// and suspension effects), a truth with a longitudinal spring at the roller and a strain gauge
    /// on the lower chord; the time of every stage.
    #[arg(long)]
    frame_passages: bool,
    /// Skip the old path's scan (it takes minutes), with `--passages`.
    #[arg(long)]
    no_old_scan: bool,
}

/// The truth's modes (4) at seven vertical sensors, noise-free.
fn data(model: &BeamWithEffects) -> ModalData {
    let truth = [0.3, 1.0];
    let mm = model.modal(&truth, 4).expect("the truth builds");
    let l = model.base.span;
    let sensors: Vec<Sensor> =
        (1..=7).map(|k| Sensor { name: format!("S{k}"), x: k as f64 * l / 8.0, y: 0.0, direction: Direction::Vertical }).collect();
    let mut shapes = vec![vec![0.0; 4]; 7];
    let mut phi = vec![0.0; 4];
    for (s, sen) in sensors.iter().enumerate() {
        mm.shape_at(sen.x, &mut phi);
        shapes[s].copy_from_slice(&phi);
    }
    let f = mm.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect();
    ModalData {
        name: "two-parameter update".into(),
        frequency_hz: f,
        damping_ratio: vec![0.02; 4],
        frequency_sigma_hz: None,
        sensors,
        shapes,
        shape_sigma: None,
        statics: vec![],
    }
}

/// Eq. 6.18 of the model at p against the data.
fn h(model: &BeamWithEffects, d: &ModalData, p: &[f64]) -> f64 {
    let Ok(pred) = model.predict(p, d) else { return f64::INFINITY };
    let (shapes, _) = measured_shapes(d);
    objective(&pair_modes(&d.frequency_hz, &shapes, &pred.frequency_hz, &pred.shapes), 1.0, 1.0)
}

/// The problem: the model and the data.
fn problem() -> (AddedMass, RotationalSpring) {
    (AddedMass, RotationalSpring(End::Both))
}

/// `vbi objective`: read parameter vectors (whitespace separated, one per line) from stdin, print
/// the objective of each (for scipy in `vbi bench-update`).
pub fn serve() -> Result<()> {
    let (a, b) = problem();
    let model = BeamWithEffects { base: vbi_fe::reference::pontelagoscuro(), effects: vec![&a, &b], frame: None };
    let d = data(&model);
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    for line in stdin.lock().lines() {
        let p: Vec<f64> = line?.split_whitespace().map(|t| t.parse()).collect::<Result<_, _>>().context("parameters")?;
        writeln!(out, "{:e}", h(&model, &d, &p))?;
        out.flush()?;
    }
    Ok(())
}

/// `vbi bench-update`.
pub fn main(a: Args) -> Result<()> {
    if a.passages {
        return passages(&a);
    }
    if a.reconstruct {
        return reconstruct();
    }
    if a.frame_passages {
        return frame_passages();
    }
    ensure!(
        a.python.is_file(),
        "{} not found: run scripts/test.sh first (it creates .venv with scipy), or pass --python",
        a.python.display()
    );
    let (e1, e2) = problem();
    let model = BeamWithEffects { base: vbi_fe::reference::pontelagoscuro(), effects: vec![&e1, &e2], frame: None };
    let d = data(&model);
    let (lo, hi) = model.bounds();
    let mut rows = Vec::new();
    for (label, quadratic) in [("DE/rand/1/bin", false), ("DE-Q", true)] {
        let mut runs: Vec<(usize, f64, f64)> = (1..=a.seeds)
            .map(|seed| {
                let o = DeOptions {
                    quadratic,
                    seed,
                    vtr: a.target,
                    vtr1: 0.0,
                    vtr2: 0.0,
                    f_atol: 0.0,
                    max_generations: 2000,
                    ..Default::default()
                };
                let t0 = Instant::now();
                let r = minimize(|p| h(&model, &d, p), &lo, &hi, &o).expect("valid bounds");
                (r.evaluations, t0.elapsed().as_secs_f64(), r.value)
            })
            .collect();
        runs.sort_by_key(|r| r.0);
        rows.push((label.to_string(), runs[runs.len() / 2]));
    }
    eprintln!("running scipy's differential_evolution ...");
    let exe = std::env::current_exe()?;
    let out = std::process::Command::new(&a.python)
        .arg("bench/scipy_de.py")
        .arg(&exe)
        .arg(a.target.to_string())
        .arg(a.seeds.to_string())
        .args(lo.iter().zip(&hi).map(|(l, u)| format!("{l}:{u}")))
        .output()
        .context("running bench/scipy_de.py")?;
    ensure!(out.status.success(), "scipy run failed: {}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    let scipy =
        (j["evaluations"].as_u64().unwrap_or(0) as usize, j["wall_s"].as_f64().unwrap_or(0.0), j["value"].as_f64().unwrap_or(f64::NAN));
    rows.push(("scipy differential_evolution (best1bin, polish off)".into(), scipy));
    let de = rows[0].1 .0 as f64;
    let mut t = format!(
        "Two-parameter update (added mass, rotational spring), objective eq. 6.18 to ≤ {:e}; median of {} seeds\n\n",
        a.target, a.seeds
    );
    t += "| optimiser | evaluations | wall (s) | value | evaluations / DE's |\n|---|---|---|---|---|\n";
    for (label, (n, w, v)) in &rows {
        t += &format!("| {label} | {n} | {w:.3} | {v:.2e} | {:.2} |\n", *n as f64 / de);
    }
    t += "\nscipy's wall time includes the pipe to `vbi objective` for each evaluation.\n";
    println!("{t}");
    Ok(())
}

fn gauss(rng: &mut vbi_core::track::SplitMix) -> f64 {
    let (u1, u2) = (rng.uniform().max(1e-300), rng.uniform());
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Two records of a truth with dipped rail joints (every 12 m, 2 mm deep, the first 7.3 m from the
/// left support) under ec1-9 (six vehicles, 24 axles, sprung masses) at 90 and 120 km/h, the first
/// axle 40 m before the bridge at t = 0 (not declared), four channels with noise.
fn passage_records(duration: f64) -> Result<Vec<vbi_update::passage::Record>> {
    use vbi_update::passage::{simulate, Channel, Quantity, Record, TrainSpec};
    let e = vbi_update::effects::DippedJoints::default();
    let truth = BeamWithEffects { base: BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() }, effects: vec![&e], frame: None };
    let st = truth.state(&[12.0, 2e-3, 7.3 / 12.0])?;
    let mid = vbi_fe::reference::PONTELAGOSCURO_MIDSPAN;
    let ch = |name: &str, x: f64, quantity: Quantity, sigma: f64, offset: bool, drift: bool| Channel {
        sigma: Some(sigma),
        offset,
        drift,
        fibre: 1.2,
        ..Channel::at(name, x, quantity, "SI")
    };
    let channels = vec![
        ch("w_mid", mid, Quantity::Displacement, 2e-5, true, true),
        ch("a_mid", mid, Quantity::Acceleration, 0.01, false, false),
        ch("w_quarter", 0.5 * mid, Quantity::Displacement, 2e-5, true, false),
        ch("strain_mid", mid, Quantity::Strain, 2e-7, true, false),
    ];
    let dt = 0.005;
    let n = (duration / dt).round() as usize;
    let train = vbi_core::train::Train::catalogue("ec1-9")?;
    let mut rng = vbi_core::track::SplitMix::new(11);
    let mut out = Vec::new();
    for kmh in [90.0, 120.0] {
        let spec = TrainSpec::new("ec1-9", vbi_core::vehicle::VehicleModelKind::SprungMass, kmh);
        let mut rec = Record::blank(&format!("ec1-9 at {kmh} km/h"), dt, n, channels.clone(), spec, train.clone());
        let sim = simulate(&st, &rec, kmh / 3.6, -40.0, n)?;
        rec.values = sim
            .iter()
            .zip(&channels)
            .map(|(s, c)| {
                s.iter()
                    .map(|v| v + if c.offset { 1e-3 * c.sigma.unwrap() / 2e-5 } else { 0.0 } + c.sigma.unwrap() * gauss(&mut rng))
                    .collect()
            })
            .collect();
        out.push(rec);
    }
    Ok(out)
}

/// One χ² evaluation of both records by the new path and the old one (the core's solver, the
/// beam reduced to modes per evaluation), for the declared model and with a rotational spring:
/// (old declared, new declared, old spring, new spring), seconds.
fn eval_times(target: &vbi_update::passage::PassageTarget, base: &BeamSpec) -> Result<(f64, f64, f64, f64)> {
    use vbi_update::explain::Target;
    use vbi_update::passage::simulate_reference;
    let declared = BeamWithEffects { base: base.clone(), effects: vec![], frame: None };
    let spring = vbi_update::effects::RotationalSpring(End::Both);
    let structural = BeamWithEffects { base: base.clone(), effects: vec![&spring], frame: None };
    let per_eval = |old: bool, m: &BeamWithEffects, p: &[f64]| -> Result<f64> {
        let reps = 4;
        let t0 = Instant::now();
        for _ in 0..reps {
            if old {
                let st = m.state(p)?;
                for (rec, al) in &target.records {
                    simulate_reference(&st, rec, al.speed, al.x0, rec.values[0].len())?;
                }
            } else {
                std::hint::black_box(target.chi2(m, p));
            }
        }
        Ok(t0.elapsed().as_secs_f64() / reps as f64)
    };
    Ok((
        per_eval(true, &declared, &[])?,
        per_eval(false, &declared, &[])?,
        per_eval(true, &structural, &[1.0])?,
        per_eval(false, &structural, &[1.0])?,
    ))
}

/// The old scan's findings and the new one's, when both ran.
type ScanPair = Option<(vbi_update::track_scan::TrackScan, Option<vbi_update::track_scan::TrackScan>)>;

/// The table of stages, the old path beside each (the scan measured unless `--no-old-scan`, the
/// fits as evaluations × the old time per evaluation), and both scans' findings.
fn stage_table(
    r: &vbi_update::passage_loop::PassageReport,
    a: &Args,
    target: &vbi_update::passage::PassageTarget,
    declared: &BeamWithEffects,
    total: f64,
    old_d: f64,
) -> Result<(String, ScanPair)> {
    let mut t = String::from("| stage | new: wall (s) | χ² evaluations | old: wall (s) |\n|---|---|---|---|\n");
    let mut old_total = 0.0;
    let mut scan_equal = None;
    for (what, secs, evals) in &r.timings {
        let old = if what == "track scan" {
            if a.no_old_scan {
                None
            } else {
                let t0 = Instant::now();
                let old_scan = vbi_update::track_scan::scan_with(target, declared, vbi_update::track_scan::Method::PerPoint)?;
                scan_equal = Some((old_scan, r.track_scan.clone()));
                Some((t0.elapsed().as_secs_f64(), "measured"))
            }
        } else if *evals > 0 {
            // the old path reduced the beam to modes in every evaluation, whatever the effect
            Some((*evals as f64 * old_d, "evaluations × old time per evaluation"))
        } else {
            Some((*secs, "as new"))
        };
        if let Some((o, _)) = old {
            old_total += o;
        }
        t += &format!(
            "| {what} | {secs:.2} | {evals} | {} |\n",
            old.map(|(o, how)| format!("{o:.1} ({how})")).unwrap_or_else(|| "—".into())
        );
    }
    t += &format!("| **total** | **{total:.1}** | {} | {old_total:.0} |\n", r.timings.iter().map(|x| x.2).sum::<usize>());
    Ok((t, scan_equal))
}

/// `vbi bench-update --passages` (see [`Args::passages`]).
fn passages(a: &Args) -> Result<()> {
    use vbi_update::passage::{align, PassageTarget};
    use vbi_update::passage_loop::explain_passages;
    let base = BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() };
    let records = passage_records(a.duration)?;
    let lib = vbi_update::effects::library();
    let threads = rayon::current_num_threads();
    let samples: usize = records.iter().map(|r| r.values[0].len()).sum();
    println!(
        "Two passages (ec1-9, 24 axles, sprung masses, at 90 and 120 km/h; four channels at 200 Hz, {} s each: {samples} samples per channel in all), the whole effects library ({} effects), {threads} threads\n",
        a.duration,
        lib.len()
    );
    // the old path beside it: the core's solver per evaluation, one simulation per scan point
    let declared = BeamWithEffects { base: base.clone(), effects: vec![], frame: None };
    let aligned = records.iter().map(|rec| Ok((rec, align(&declared, rec)?))).collect::<Result<Vec<_>>>()?;
    let target = PassageTarget::new(aligned, &declared)?;
    let evals = eval_times(&target, &base)?;
    let (old_d, new_d, old_s, new_s) = evals;
    eprintln!(
        "one χ² evaluation (both records): declared model {:.1} ms new, {:.1} ms old; rotational spring {:.1} ms new, {:.1} ms old",
        1e3 * new_d,
        1e3 * old_d,
        1e3 * new_s,
        1e3 * old_s
    );
    let clock = Instant::now();
    let progress = |m: &str| eprintln!("[{:7.1} s] {m}", clock.elapsed().as_secs_f64());
    let t0 = Instant::now();
    let r = explain_passages(&records, &base, &lib, &vbi_update::explain::Options { progress: Some(&progress), ..Default::default() })?;
    let total = t0.elapsed().as_secs_f64();
    let (mut t, scan_equal) = stage_table(&r, a, &target, &declared, total, old_d)?;
    t += &format!(
        "\nOne χ² evaluation (both records): declared model {:.1} ms new, {:.1} ms old (core solver, modes reduced per evaluation); with a rotational spring {:.1} ms new, {:.1} ms old.\n",
        1e3 * new_d,
        1e3 * old_d,
        1e3 * new_s,
        1e3 * old_s
    );
    t += &format!(
        "\nFound: {}; χ² {:.0} → {:.0} (ν = {}).\n",
        r.effects.iter().map(|(n, d, _)| format!("{n} ({d})")).collect::<Vec<_>>().join(", "),
        r.chi2_before,
        r.chi2_after,
        r.n_residuals
    );
    if let Some((old, new)) = scan_equal {
        let f = |s: &Option<vbi_update::track_scan::TrackScan>| {
            s.as_ref().map(|s| format!("dip {:?}; joints {:?}", s.dip, s.joints)).unwrap_or_default()
        };
        t += &format!("\nScan, block pass: {}\nScan, one simulation per point: {}\n", f(&new), f(&Some(old)));
    }
    println!("{t}");
    Ok(())
}

/// `vbi bench-update --reconstruct`: the whole reconstruction on all cores and on one, and one
/// model evaluation's parts on the reconstructed frame, in one run.
fn reconstruct() -> Result<()> {
    use std::time::Instant;
    use vbi_update::evidence::Assumptions;
    use vbi_update::reconstruct as rc;
    let base = vbi_frame::model::pontelagoscuro();
    let ev = vbi_update::evidence::pontelagoscuro();
    let params = rc::params_of(&base)?;
    let ec1: Vec<String> = (1..=12).map(|k| format!("ec1-{k}")).collect();
    let service = rc::Service::with_train(&rc::heaviest_train(&ec1, 59.4)?);
    let opt = rc::Options { service: Some(service.clone()), ..Default::default() };
    // the staged reconstruction (what `vbi explain --frame --evidence` runs), its misfit floor by
    // secant updates (the default) and by differences every iteration, side by side
    println!("| staged reconstruction, misfit floor by | seconds | model evaluations | ms per evaluation | evidence χ² | effects added |\n|---|---|---|---|---|---|");
    for secant in [true, false] {
        let t = Instant::now();
        let st = rc::reconstruct_staged(&base, &params, &ev, &rc::Options { floor_by_secant: secant, ..opt.clone() })?;
        let secs = t.elapsed().as_secs_f64();
        let added: Vec<String> = st.stages.iter().filter_map(|s| s.added.clone()).collect();
        let e = st.result.evaluations;
        println!(
            "| {} | {secs:.1} | {e} | {:.1} | {:.1} | {} |",
            if secant { "secant updates" } else { "differences" },
            1e3 * secs / e as f64,
            st.result.chi2.1,
            added.join(", ")
        );
    }
    println!();
    let mut rows = Vec::new();
    for threads in [0usize, 1] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        let t = Instant::now();
        let rec = pool.install(|| rc::reconstruct(&base, &params, &ev, &opt))?;
        let secs = t.elapsed().as_secs_f64();
        rows.push((if threads == 0 { pool.current_num_threads() } else { 1 }, secs, rec.evaluations, rec.x));
    }
    println!("| threads | seconds | model evaluations | ms per evaluation |\n|---|---|---|---|");
    for (n, s, e, _) in &rows {
        println!("| {n} | {s:.1} | {e} | {:.1} |", 1e3 * s / *e as f64);
    }
    println!("\nparallel Jacobian: {:.2}× faster; same optimum: {}\n", rows[1].1 / rows[0].1, rows[0].3 == rows[1].3);
    // one evaluation's parts, on the reconstructed model (mean of 10)
    let spec = rc::apply(&base, &params, &rows[0].3);
    let reps = 10;
    let time = |f: &mut dyn FnMut() -> Result<()>| -> Result<f64> {
        let t = Instant::now();
        for _ in 0..reps {
            f()?;
        }
        Ok(1e3 * t.elapsed().as_secs_f64() / reps as f64)
    };
    let lz = vbi_frame::lanczos::Options { max_runs: 1, ..vbi_frame::lanczos::Options::new(opt.n_modes) };
    let service_fr = vbi_frame::Frame::new(spec.clone())?;
    let hinged = vbi_frame::Frame::new(rc::variant(&spec, Assumptions { hinged: true, ..Assumptions::default() }))?;
    let parts: Vec<(&str, f64)> = vec![
        ("assembly (one variant)", time(&mut || Ok(vbi_frame::Frame::new(spec.clone()).map(|_| ())?))?),
        ("12 modes, in service", time(&mut || Ok(service_fr.modes_with(&lz).map(|_| ())?))?),
        ("12 modes, steel only and hinged", {
            let so = vbi_frame::Frame::new(rc::variant(&spec, Assumptions { steel_only: true, hinged: true, ..Assumptions::default() }))?;
            time(&mut || Ok(so.modes_with(&lz).map(|_| ())?))?
        }),
        (
            "static deflection, hinged",
            time(&mut || Ok(rc::static_deflection(&hinged, 29.7, 1e5, 29.7, vbi_update::evidence::At::Track).map(|_| ())?))?,
        ),
        (
            "service check (dead load + ec1 train)",
            time(&mut || Ok(vbi_frame::design::service_check(&service_fr, &service.axles, &service.design).map(|_| ())?))?,
        ),
        ("one whole evaluation (predict)", time(&mut || Ok(rc::predict(&base, &params, &rows[0].3, &ev, &opt).map(|_| ())?))?),
    ];
    println!("| part of one evaluation | ms | share of the whole |\n|---|---|---|");
    let whole = parts.last().map_or(1.0, |p| p.1);
    for (what, ms) in &parts {
        println!("| {what} | {ms:.2} | {:.0} % |", 100.0 * ms / whole);
    }
    Ok(())
}

/// `--frame-passages` (see [`Args::frame_passages`]): ec1-9 at 90 and 120 km/h, the first axle 40 m
/// before the bridge (not declared), the truth's roller spring 10^8 N/m; vertical displacement and
/// acceleration at midspan of the lower chord, a gauge on its middle panel.
fn frame_passage_records(spec: &vbi_frame::FrameSpec) -> Result<Vec<vbi_update::passage::Record>> {
    use vbi_update::frame_passage::{declared_model, FramePassage};
    use vbi_update::passage::{simulate, Channel, Quantity, Record, TrainSpec};
    let ch = |name: &str, quantity: Quantity, node: Option<&str>, member: Option<&str>, sigma: f64| Channel {
        sigma: Some(sigma),
        offset: quantity != Quantity::Acceleration,
        node: node.map(Into::into),
        member: member.map(Into::into),
        station: member.map(|_| 0.5),
        fibre_yz: member.map(|_| [0.0, 0.0]),
        ..Channel::at(name, f64::NAN, quantity, "SI")
    };
    let channels = vec![
        ch("w_mid", Quantity::Displacement, Some("La6"), None, 2e-5),
        ch("a_mid", Quantity::Acceleration, Some("La6"), None, 0.01),
        ch("e_chord", Quantity::Strain, None, Some("LCa5"), 1e-6),
    ];
    let (dt, n) = (0.005, 4000);
    let train = vbi_core::train::Train::catalogue("ec1-9")?;
    let mut records: Vec<Record> = [90.0, 120.0]
        .iter()
        .map(|&kmh| {
            let spec = TrainSpec::new("ec1-9", vbi_core::vehicle::VehicleModelKind::SprungMass, kmh);
            Record::blank(&format!("ec1-9 at {kmh} km/h"), dt, n, channels.clone(), spec, train.clone())
        })
        .collect();
    let fp = std::sync::Arc::new(FramePassage::new(spec.clone(), 20, 0.01, &records)?);
    let own = fp.effects();
    let spring = own.iter().find(|e| e.name() == "roller-friction").ok_or_else(|| anyhow::anyhow!("no roller-friction effect"))?;
    let mut truth = declared_model(fp.clone())?;
    truth.effects = vec![spring.as_ref()];
    let st = truth.state(&[8.0])?;
    let mut rng = vbi_core::track::SplitMix::new(5);
    for r in &mut records {
        let sim = simulate(&st, r, r.train_spec.speed_kmh / 3.6, -40.0, n)?;
        r.values = sim.iter().zip(&r.channels).map(|(s, c)| s.iter().map(|v| v + c.sigma.unwrap() * gauss(&mut rng)).collect()).collect();
    }
    Ok(records)
}

fn frame_passages() -> Result<()> {
    use vbi_update::frame_passage::FramePassage;
    let spec = vbi_frame::model::pontelagoscuro_reconstructed();
    let records = frame_passage_records(&spec)?;
    let (dt, n) = (records[0].dt, records[0].values[0].len());
    let lib = vbi_update::effects::library();
    let run = |global: bool| -> Result<(vbi_update::passage_loop::PassageReport, f64)> {
        let clock = std::time::Instant::now();
        let fresh = FramePassage::new(spec.clone(), 20, 0.01, &records)?;
        let progress = |m: &str| eprintln!("[{:.0} s] {}{m}", clock.elapsed().as_secs_f64(), if global { "(global) " } else { "" });
        let opt = vbi_update::explain::Options { progress: Some(&progress), global, ..Default::default() };
        let r = vbi_update::passage_loop::explain_passages_on_frame(&records, fresh, &lib, &opt)?;
        Ok((r, clock.elapsed().as_secs_f64()))
    };
    let (r, total) = run(false)?;
    let (g, total_g) = run(true)?;
    println!("# vbi bench-update --frame-passages\n");
    println!("Two records (ec1-9 at 90 and 120 km/h, {n} samples at {} Hz, 3 channels) on the reconstructed Pontelagoscuro frame, 20 modes, {} threads.\n", 1.0 / dt, rayon::current_num_threads());
    println!("| stage | s | evaluations |\n|---|---|---|");
    for (what, secs, evals) in &r.timings {
        println!("| {what} | {secs:.1} | {evals} |");
    }
    println!("\ntotal {total:.1} s; chi2 {:.1} -> {:.1} for nu = {}", r.chi2_before, r.chi2_after, r.n_residuals);
    for (name, desc, _) in &r.effects {
        println!("* {name}: {desc}");
    }
    let found = |r: &vbi_update::passage_loop::PassageReport| r.effects.iter().map(|e| e.1.clone()).collect::<Vec<_>>().join("; ");
    println!(
        "\nThe frame effects screened by DE over their bounds instead (`explain::Options::global`), the same run: {total_g:.1} s \
         ({:.2}× the local screening's {total:.1} s), χ² {:.1} → {:.1}; found: {}",
        total_g / total,
        g.chi2_before,
        g.chi2_after,
        found(&g)
    );
    Ok(())
}
