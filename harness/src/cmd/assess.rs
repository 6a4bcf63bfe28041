//! `vbi assess`: fatigue damage and remaining life under a traffic mix.
//!
//! For every train of the mix (in parallel): its vehicle FMU and the bridge FMU are co-simulated by
//! the master (strong coupling), the modal coordinates and the axles' positions and contact forces
//! recorded; the stress at each point is recovered by modal superposition; rainflow-counted;
//! Miner's damage on EN 1993-1-9 (category 71 by default) and on the riveted stress-ratio curve;
//! summed over the mix per day, year, service life and the past; remaining life.
//!
//! **3D (default)**: the calibrated Pontelagoscuro frame (`vbi_frame::model::pontelagoscuro_calibrated`,
//! or `--frame FILE`) reduced to [`vbi_frame::stress::STRESS_MODES`] modes with Rayleigh damping (1 %
//! at modes 1 and 10), exported as the bridge FMU's modal model (vertical, track centre); stresses at
//! the fibre points of the model's check members (at their stations, five by default) by stress modes plus the
//! static correction (`vbi_frame::stress`). The heaviest-damage passage is re-run by direct FE
//! integration of the whole frame under the recorded contact forces, and the peaks compared.
//!
//! **2D (`--bridge 2d`)**: the equivalent beam, `M(x, t) = −EI Σⱼ φⱼ″(x) qⱼ(t)` (sagging positive).
//!
//! **Points of the 2D chain**: the midspan lower and upper chords. In a truss whose chords carry
//! the bending, the equivalent beam's `EI = E · 2 girders · A_c h²/2`, so the chord stress is
//! `σ = ±M/(2 h A_c) = ±M E h/(2 EI)`: the section modulus `W = 2 EI/(E h)` follows from the
//! equivalent beam itself (h = 7.50 m between chord axes, E = 200 GPa, seed Table 5.3), with
//! no chord area to assume. Stresses from the trains only (no dead load), as the seed's.
use anyhow::{bail, ensure, Context, Result};
use std::path::PathBuf;
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_cosim::run::{run, RunOptions};
use vbi_cosim::scenario::{Scenario, Time};
use vbi_fatigue::damage::{life, miner, Life, TrafficMix};
use vbi_fatigue::rainflow::{count, Residue};
use vbi_fatigue::sn::{Ec3, Factors, Riveted, SnCurve};
use vbi_fe::reference::pontelagoscuro;
use vbi_io::cache::fnv1a64;
use vbi_report::write_atomic;

/// Height between the chord axes of the Pontelagoscuro trusses (m, seed §5.1).
const TRUSS_HEIGHT: f64 = 7.5;
/// Steel's Young's modulus (Pa, seed Table 5.3).
const E_STEEL: f64 = 200e9;

/// Arguments of `vbi assess`.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(short, long, default_value = "vbi-assess")]
    out: PathBuf,
    /// Traffic mix: standard (EN 1991-2 Table D.1), heavy (Table D.2), abcd (the seed's trains
    /// A–D: the standard mix grouped, 24/10/19/14 a day) or a mix file (`vbi-mix,1`, docs/fatigue.md).
    #[arg(long, default_value = "standard")]
    mix: String,
    /// Vehicle model.
    #[arg(long, value_enum, default_value_t = VehicleModelKind::ThreeDof)]
    model: VehicleModelKind,
    /// EN 1993-1-9 detail category (MPa).
    #[arg(long, default_value_t = 71.0)]
    category: f64,
    /// Residue of the rainflow count: half or repeated.
    #[arg(long, default_value = "half")]
    residue: Residue,
    /// Service life (years).
    #[arg(long, default_value_t = 100.0)]
    service_years: f64,
    /// Years in service so far (the same traffic assumed).
    #[arg(long, default_value_t = 65.0)]
    past_years: f64,
    /// Communication step (s).
    #[arg(long, default_value_t = 1e-3)]
    step: f64,
    /// The most communication steps of one passage (a request beyond it is refused before it
    /// runs, with what it would cost).
    #[arg(long, default_value_t = vbi_cosim::run::DEFAULT_MAX_STEPS)]
    max_steps: u64,
    /// Bridge model: 3d (the calibrated frame) or 2d (the equivalent beam).
    #[arg(long, default_value = "3d")]
    bridge: String,
    /// Frame description for --bridge 3d (default: the calibrated Pontelagoscuro side span).
    #[arg(long)]
    frame: Option<PathBuf>,
    /// Modes of the 3D bridge.
    #[arg(long, default_value_t = vbi_frame::stress::STRESS_MODES)]
    modes: usize,
    /// Skip the direct FE check of the 3D stresses.
    #[arg(long)]
    no_direct_check: bool,
    /// Vehicle data per kind (TOML, `vbi_core::vehicle::Suspensions`; default: ETR500Y
    /// locomotive and car, a typical freight wagon).
    #[arg(long)]
    vehicles: Option<PathBuf>,
    /// Do not reuse or write cached passages.
    #[arg(long)]
    no_cache: bool,
    /// The passage cache, shared by runs (safely, also concurrently): each passage's record
    /// carries its whole key (bridge modal model, train, vehicle model and data, step, build) and
    /// a checksum, and is recomputed when it does not verify. Default: `$XDG_CACHE_HOME/vbi/passages`
    /// (`~/.cache/vbi/passages`).
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
}

/// How stresses come out of a passage: the 2D beam or the 3D frame.
enum Chain {
    Beam { ei: f64, w: f64, curv: Vec<f64> },
    Frame { frame: Box<vbi_frame::Frame>, stress: vbi_frame::stress::StressModel, a0: f64, a1: f64 },
}

/// One passage's record: time, modal coordinates `q[mode][k]`, axles `x[axle][k]`, `fz[axle][k]`.
struct Record {
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    x: Vec<Vec<f64>>,
    fz: Vec<Vec<f64>>,
}

impl Record {
    /// The columns of the cache record: t, q, x, fz.
    fn columns(&self) -> Vec<Vec<f64>> {
        std::iter::once(&self.t).chain(&self.q).chain(&self.x).chain(&self.fz).cloned().collect()
    }

    /// Store in the cache (`vbi_io::cache`: the whole key and a checksum in the record).
    fn save(&self, path: &std::path::Path, key: &str) -> Result<()> {
        vbi_report::write_unowned(path, &vbi_io::cache::encode(key, &self.columns()))?;
        Ok(())
    }

    /// A cached record made under `key`: `Ok(None)` when absent, `Err(why)` when present but not
    /// usable (corrupt, of other inputs, of another shape): the caller recomputes it.
    fn load(path: &std::path::Path, key: &str, n_modes: usize, n_axles: usize) -> Result<Option<Record>, String> {
        // a record of up to 10⁶ samples of every column (17 minutes at 1 ms) with its header
        let cols = (1 + n_modes + 2 * n_axles) as u64;
        let b = match vbi_io::read_bytes(path, 64 + key.len() as u64 + 8 * cols * 1_000_000) {
            Ok(b) => b,
            Err(vbi_io::ReadError::Io { .. }) if !path.exists() => return Ok(None),
            Err(e) => return Err(e.to_string()),
        };
        let mut cols = vbi_io::cache::decode(&b, key, 1 + n_modes + 2 * n_axles).map_err(|e| e.to_string())?.into_iter();
        let mut take = |n: usize| cols.by_ref().take(n).collect::<Vec<_>>();
        let t = take(1).pop().unwrap_or_default();
        Ok(Some(Record { t, q: take(n_modes), x: take(n_axles), fz: take(n_axles) }))
    }
}

/// The cache directory: `--cache`, else `$XDG_CACHE_HOME/vbi/passages`, else
/// `$HOME/.cache/vbi/passages`, else `<out>/cache`.
fn cache_dir(a: &Args) -> Option<PathBuf> {
    if a.no_cache {
        return None;
    }
    let env = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    Some(
        a.cache
            .clone()
            .or_else(|| env("XDG_CACHE_HOME").map(|d| d.join("vbi/passages")))
            .or_else(|| env("HOME").map(|d| d.join(".cache/vbi/passages")))
            .unwrap_or_else(|| a.out.join("cache")),
    )
}

impl Chain {
    fn points(&self) -> Vec<(String, String)> {
        match self {
            Chain::Beam { .. } => {
                vec![("midspan lower chord".into(), "lower chord".into()), ("midspan upper chord".into(), "upper chord".into())]
            }
            Chain::Frame { stress, .. } => stress.points.iter().map(|p| (p.name.clone(), p.check.clone())).collect(),
        }
    }

    /// Stress histories (MPa) of every point.
    fn stresses(&self, r: &Record) -> Result<Vec<Vec<f64>>> {
        let n = r.t.len();
        match self {
            Chain::Beam { ei, w, curv } => {
                let m: Vec<f64> = (0..n).map(|k| -ei * (0..r.q.len()).map(|j| curv[j] * r.q[j][k]).sum::<f64>()).collect();
                Ok([1.0, -1.0].iter().map(|s| m.iter().map(|m| s * m / w / 1e6).collect()).collect())
            }
            Chain::Frame { stress, .. } => {
                Ok(stress.histories(&r.q, &r.x, &r.fz)?.into_iter().map(|h| h.into_iter().map(|v| v / 1e6).collect()).collect())
            }
        }
    }
}

/// A train's stress histories: (train, time, stress in MPa per point).
type Histories = Vec<(String, Vec<f64>, Vec<Vec<f64>>)>;

/// One point's result.
#[derive(serde::Serialize)]
struct PointResult {
    point: String,
    member: String,
    curve: String,
    per_passage: Vec<(String, f64)>,
    life: Life,
}

/// `vbi assess`.
pub fn main(a: Args) -> Result<()> {
    let mix = match a.mix.as_str() {
        "standard" => TrafficMix::standard(),
        "heavy" => TrafficMix::heavy(),
        "abcd" => TrafficMix::seed_abcd(),
        path => {
            let p = std::path::Path::new(path);
            ensure!(p.exists(), "--mix {path}: not standard, heavy, abcd or a mix file");
            let text = vbi_io::read_text(p, vbi_io::MAX_TEXT_BYTES)?;
            // every train must exist before anything runs: an unknown one is named on its line
            TrafficMix::parse_with(&text, path, |t| Train::catalogue(t).map(|_| ()).map_err(|e| e.to_string()))?
        }
    };
    for (t, _) in &mix.trains {
        Train::catalogue(t).with_context(|| format!("traffic mix '{}'", mix.name))?;
    }
    // every input is checked before anything is written (a refused run leaves no output)
    for (name, v) in [("--service-years", a.service_years), ("--past-years", a.past_years)] {
        ensure!(v.is_finite() && v >= 0.0, "{name} {v}: must be a finite number of years >= 0");
    }
    ensure!(a.step.is_finite() && a.step > 0.0 && a.step <= 0.1, "--step {}: must be a time step in (0, 0.1] s", a.step);
    ensure!(a.modes >= 1, "--modes {}: at least one mode", a.modes);
    let vehicles = match &a.vehicles {
        Some(p) => vbi_core::vehicle::Suspensions::load(p)?,
        None => vbi_core::vehicle::Suspensions::default(),
    };
    let ec3 = Ec3::category(a.category, Factors::default())?;
    let riveted = Riveted::default();
    let curves: [&dyn SnCurve; 2] = [&ec3, &riveted];
    let clock = std::time::Instant::now();
    let mut timing: Vec<(String, f64)> = Vec::new();
    let mut lap = |what: &str| {
        timing.push((what.to_string(), clock.elapsed().as_secs_f64()));
    };
    let (chain, modal, title) = match a.bridge.as_str() {
        "2d" => {
            let spec = pontelagoscuro();
            let modal = spec.modal()?;
            let mut curv = vec![0.0; modal.n_modes()];
            modal.curvature_at(0.5 * spec.span, &mut curv);
            let w = 2.0 * spec.ei / (E_STEEL * TRUSS_HEIGHT);
            (Chain::Beam { ei: spec.ei, w, curv }, modal, "2D equivalent beam (59.40 m, 10 modes)".to_string())
        }
        "3d" => {
            let model = match &a.frame {
                Some(p) => vbi_frame::FrameModel::load(p)?,
                None => vbi_frame::model::pontelagoscuro_calibrated(),
            };
            let frame = vbi_frame::Frame::new(model)?;
            let md = frame.modes(a.modes)?;
            let (rayleigh, zeta) = super::frame_rayleigh(&md)?;
            let (a0, a1) = (rayleigh.a0, rayleigh.a1);
            let modal = frame.modal_model(&md, &zeta, None)?;
            let stress = vbi_frame::stress::StressModel::new(&frame, &md)?;
            ensure!(
                !stress.points.is_empty(),
                "{}: the model has no check members (`check,<name>,member=...` lines): nothing to assess",
                frame.model.file
            );
            let title = format!("{} ({} modes, {} free DOFs)", frame.model.name, md.len(), frame.mesh().n_free());
            (Chain::Frame { frame: Box::new(frame), stress, a0, a1 }, modal, title)
        }
        o => bail!("--bridge {o}: expected 3d or 2d"),
    };
    // the inputs hold: from here on the run owns its outputs (an earlier run's are removed)
    vbi_report::claim_output_dir(&a.out)?;
    let fdir = a.out.join("fmus");
    std::fs::create_dir_all(&fdir).with_context(|| format!("creating {}", fdir.display()))?;
    let bridge = fdir.join("bridge.fmu");
    vbi_pack::bridge_fmu(&bridge, &modal, "pontelagoscuro", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
    lap("bridge model, modes, stress modes, bridge FMU");
    vbi_report::record_output(&bridge);
    let points = chain.points();
    let bar = indicatif::ProgressBar::new(mix.trains.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} passages {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let cache_dir = cache_dir(&a);
    // the build itself is part of the key: another binary (other physics) never reuses a record
    let build = std::env::current_exe().ok().and_then(|p| std::fs::read(p).ok()).map_or(0, |b| fnv1a64(&[&b]));
    if let Some(d) = &cache_dir {
        std::fs::create_dir_all(d).with_context(|| format!("creating the passage cache {}", d.display()))?;
    }
    let modal_text = modal.to_text();
    let modal_hash = format!("{:016x}{:016x}", fnv1a64(&[modal_text.as_bytes()]), fnv1a64(&[b"2", modal_text.as_bytes()]));
    let n_modes = modal.n_modes();
    let passages: Vec<Result<(String, Record)>> = {
        use rayon::prelude::*;
        mix.trains
            .par_iter()
            .map(|(name, _)| {
                let train = Train::catalogue(name)?;
                // the whole key, stored in the record; its hash names the file
                let key = format!(
                    "vbi passage|modal {modal_hash} ({} modes)|train {name} {train:?}|model {:?}|vehicles {vehicles:?}|step {:?}|vbi {} build {build:016x}",
                    n_modes,
                    a.model,
                    a.step,
                    env!("CARGO_PKG_VERSION")
                );
                let cached = cache_dir.as_ref().map(|d| d.join(format!("{name}-{:016x}.bin", fnv1a64(&[key.as_bytes()]))));
                if let Some(f) = &cached {
                    match Record::load(f, &key, n_modes, train.axles.len()) {
                        Ok(Some(rec)) => {
                            bar.inc(1);
                            return Ok((name.clone(), rec));
                        }
                        Ok(None) => {}
                        Err(why) => bar.suspend(|| eprintln!("warning: cached passage {}: {why}; recomputing it", f.display())),
                    }
                }
                let fmu = fdir.join(format!("{}.fmu", name.replace('-', "_")));
                let o = vbi_pack::VehicleOptions { model: a.model, data: Some(&vehicles), ..Default::default() };
                vbi_pack::vehicle_fmu_with(&fmu, &train, &name.replace('-', "_"), &o)?;
                vbi_report::record_output(&fmu);
                let time = Time { start: 0.0, step: a.step, end: None, free_vibration: 3.0 };
                let mut sc = Scenario::bridge_and_train(&bridge, &fmu, Default::default(), time);
                let na = train.axles.len();
                sc.record.variables = (1..=n_modes).map(|j| format!("bridge.mode[{j}].q")).collect();
                sc.record.variables.extend((1..=na).map(|i| format!("train.contact[{i}].x")));
                sc.record.variables.extend((1..=na).map(|i| format!("train.contact[{i}].Fz")));
                let r = run(&sc, &RunOptions { max_steps: a.max_steps, ..RunOptions::default() })
                    .with_context(|| format!("co-simulating {name}"))?;
                let col = |v: &str| r.column(v).with_context(|| format!("{name}: no column {v}"));
                let rec = Record {
                    t: col("time")?,
                    q: (1..=n_modes).map(|j| col(&format!("bridge.mode[{j}].q"))).collect::<Result<_>>()?,
                    x: (1..=na).map(|i| col(&format!("train.contact[{i}].x"))).collect::<Result<_>>()?,
                    fz: (1..=na).map(|i| col(&format!("train.contact[{i}].Fz"))).collect::<Result<_>>()?,
                };
                if let Some(f) = &cached {
                    rec.save(f, &key)?;
                }
                bar.inc(1);
                Ok((name.clone(), rec))
            })
            .collect()
    };
    bar.finish_and_clear();
    let mut records = Vec::new();
    for p in passages {
        records.push(p?);
    }
    lap("passages (co-simulation or cache)");
    let histories: Histories = {
        use rayon::prelude::*;
        records.par_iter().map(|(name, rec)| Ok((name.clone(), rec.t.clone(), chain.stresses(rec)?))).collect::<Result<_>>()?
    };
    lap("stress recovery");
    let mut results = Vec::new();
    for (p, (pname, member)) in points.iter().enumerate() {
        // each history counted once, summed on every curve
        let cycles: Vec<_> =
            histories.iter().map(|(train, _, sig)| count(&format!("{train} at {pname}"), &sig[p], a.residue)).collect::<Result<_, _>>()?;
        for curve in curves {
            let per: Vec<(String, f64)> =
                histories.iter().zip(&cycles).map(|((train, _, _), c)| (train.clone(), miner(c, curve, 0.0))).collect();
            let l = life(mix.damage_per_day(&per)?, a.service_years, a.past_years)?;
            results.push(PointResult { point: pname.clone(), member: member.clone(), curve: curve.label(), per_passage: per, life: l });
        }
    }
    lap("rainflow and damage");
    let check = match &chain {
        Chain::Frame { frame, stress, a0, a1 } if !a.no_direct_check => {
            Some(direct_check(frame, stress, *a0, *a1, &records, &histories, &results, ec3.delta_l())?)
        }
        _ => None,
    };
    lap("direct FE check");
    report(&a, &mix, &title, &results, &histories, &points, check.as_deref())?;
    lap("report and plots");
    let mut prev = 0.0;
    let parts: Vec<String> = timing
        .iter()
        .map(|(w, t)| {
            let s = format!("{w} {:.2} s", t - prev);
            prev = *t;
            s
        })
        .collect();
    println!("timing: {} (total {prev:.2} s)", parts.join(", "));
    Ok(())
}

/// Re-run the passage that damages most by direct FE integration of the whole frame under its
/// recorded contact forces (split to the rail nodes as in the modal model) and compare the peak
/// stresses of the points whose peak exceeds Δσ_L/2 of the category (those that can damage).
#[allow(clippy::too_many_arguments)]
fn direct_check(
    frame: &vbi_frame::Frame,
    sm: &vbi_frame::stress::StressModel,
    a0: f64,
    a1: f64,
    records: &[(String, Record)],
    histories: &Histories,
    results: &[PointResult],
    delta_l: f64,
) -> Result<String> {
    let worst = results.iter().max_by(|x, y| x.life.service.total_cmp(&y.life.service)).context("no results")?;
    let (ti, _) = worst.per_passage.iter().enumerate().max_by(|x, y| x.1 .1.total_cmp(&y.1 .1)).context("no passages")?;
    let (name, rec) = &records[ti];
    anyhow::ensure!(rec.t.len() >= 2, "{name}: the record has fewer than two samples");
    let dt = rec.t[1] - rec.t[0];
    let n = rec.t.len() - 1;
    let rails = frame.checked_rails()?;
    let x_end = sm.stations[sm.stations.len() - 1];
    let mut direct = vec![vec![0.0; n + 1]; sm.points.len()];
    vbi_frame::stress::direct_response(
        frame,
        dt,
        n,
        a0,
        a1,
        |k| {
            let mut l = Vec::new();
            for (x, f) in rec.x.iter().zip(&rec.fz) {
                if x[k] >= 0.0 && x[k] <= x_end {
                    vbi_frame::stress::track_loads(&rails, x[k], f[k], &mut l);
                }
            }
            l
        },
        |k, u| {
            for (p, pt) in sm.points.iter().enumerate() {
                direct[p][k] = frame.stress_at(pt, u) / 1e6;
            }
        },
    )?;
    let modal = &histories[ti].2;
    let mut worst_err = (0.0f64, String::new());
    let mut n_cmp = 0;
    for (p, pt) in sm.points.iter().enumerate() {
        let pk = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let (d, m) = (pk(&direct[p]), pk(&modal[p]));
        if d > delta_l / 2.0 {
            n_cmp += 1;
            let e = (m - d).abs() / d;
            if e > worst_err.0 {
                worst_err = (e, pt.name.clone());
            }
        }
    }
    Ok(format!(
        "Direct FE check ({name}, the passage that damages most; {} steps of the whole frame): over the {n_cmp} points whose peak exceeds Δσ_L/2, the modal peak stresses differ from the direct ones by at most {:.2} % ({}).",
        n + 1,
        100.0 * worst_err.0,
        worst_err.1
    ))
}

/// The seed's Table 10.1 (EC3 D100, D65, RFL; riveted D100, D65, RFL) for a check member, when it has one.
fn seed_row(member: &str) -> Option<[f64; 6]> {
    Some(match member {
        "upper chord" | "upper_chord" => [0.043, 0.027, 2.28e3, 0.013, 0.0081, 9.75e3],
        "lower chord" | "lower_chord" => [0.012, 0.008, 8.43e3, 0.0064, 0.0041, 1.55e4],
        "stringer" => [22.4, 14.7, 0.0, 10.6, 6.75, 0.0],
        "floor_beam" => [1.94, 1.26, 0.0, 0.603, 0.386, 102.0],
        m if m.starts_with("diagonal") || m.ends_with("bracing") => [0.009, 0.006, 1.16e4, 0.0, 0.0, f64::INFINITY],
        _ => return None,
    })
}

fn fmt_life(y: f64) -> String {
    if y.is_infinite() {
        "∞".into()
    } else {
        format!("{y:.3e}")
    }
}

#[allow(clippy::too_many_arguments)]
fn report(
    a: &Args,
    mix: &TrafficMix,
    title: &str,
    results: &[PointResult],
    histories: &Histories,
    points: &[(String, String)],
    check: Option<&str>,
) -> Result<()> {
    let out = &a.out;
    let curves: Vec<String> = {
        let mut c: Vec<String> = results.iter().map(|r| r.curve.clone()).collect();
        c.dedup();
        c.truncate(2);
        c
    };
    let members: Vec<String> = {
        let mut m: Vec<String> = Vec::new();
        for (_, mb) in points {
            if !m.contains(mb) {
                m.push(mb.clone());
            }
        }
        m
    };
    // per member and curve: the point with the largest service-life damage
    let worst = |member: &str, curve: &str| {
        results.iter().filter(|r| r.member == member && r.curve == curve).max_by(|x, y| x.life.service.total_cmp(&y.life.service))
    };
    let mut md = format!(
        "# Fatigue assessment\n\nBridge: {title}; traffic: {} ({} trains a day); vehicles: {:?}; rainflow residue: {:?}; \
         service life {} years, {} years past. Per member the point (station.fibre) that damages most.\n\n",
        mix.name,
        mix.per_day(),
        a.model,
        a.residue,
        a.service_years,
        a.past_years
    );
    md += &format!("| member | worst point | {c0} D{s} | D{p} | RFL (y) | {c1} D{s} | D{p} | RFL (y) | seed EC3 D100 / D65 / RFL | seed riveted D100 / D65 / RFL |\n|---|---|---|---|---|---|---|---|---|---|\n", c0 = curves[0], c1 = curves.get(1).cloned().unwrap_or_default(), s = a.service_years, p = a.past_years);
    for m in &members {
        let (Some(e), r) = (worst(m, &curves[0]), curves.get(1).and_then(|c| worst(m, c))) else { continue };
        let cell = |r: Option<&PointResult>| {
            r.map_or("| — | — | — ".to_string(), |r| {
                format!("| {:.3e} | {:.3e} | {} ", r.life.service, r.life.past, fmt_life(r.life.remaining_years))
            })
        };
        let seed = seed_row(m).map_or("| — | — ".into(), |v| {
            format!("| {} / {} / {} | {} / {} / {} ", v[0], v[1], fmt_life(v[2]), v[3], v[4], fmt_life(v[5]))
        });
        md += &format!("| {m} | {} {}{}{}|\n", e.point, cell(Some(e)), cell(r), seed);
    }
    if let Some(c) = check {
        md += &format!("\n{c}\n");
    }
    md += "\nDamage per passage at each member's worst point (first curve):\n\n| member |";
    for (t, _) in &mix.trains {
        md += &format!(" {t} |");
    }
    md += "\n|---|";
    md += &"---|".repeat(mix.trains.len());
    md += "\n";
    for m in &members {
        if let Some(r) = worst(m, &curves[0]) {
            md += &format!("| {m} |");
            for (_, d) in &r.per_passage {
                md += &format!(" {d:.3e} |");
            }
            md += "\n";
        }
    }
    md += "\nPlots: damage per member (`damage_ec3.svg`, `damage_riveted.svg`), stress histories and rainflow histograms (cycles a day) at each member's worst point (`stress_<member>.svg`, `rainflow_<member>.svg`); the worst points' histories in `stresses.json`, every point's damage per passage in `results.json` and `results.csv`; all of it in `report.html`.\n";
    let mut svgs = Vec::new();
    let ec3 = Ec3::category(a.category, Factors::default())?;
    let per_day: std::collections::BTreeMap<&str, f64> = mix.trains.iter().map(|(t, n)| (t.as_str(), *n)).collect();
    for m in &members {
        let Some(r) = worst(m, &curves[0]) else { continue };
        let Some(p) = points.iter().position(|(n, _)| *n == r.point) else { continue };
        let series: Vec<(&str, &[f64], &[f64])> =
            histories.iter().map(|(t, time, sig)| (t.as_str(), time.as_slice(), sig[p].as_slice())).collect();
        let plot = vbi_report::charts::lines(&format!("stress at {} ({m})", r.point), "time (s)", "stress (MPa)", &series);
        write_atomic(&out.join(format!("stress_{}.svg", m.replace(' ', "_"))), plot.as_bytes())?;
        svgs.push((format!("{m}: stress histories at {}", r.point), plot));
        // cycles a day at the worst point, all trains of the mix
        let mut cycles = Vec::new();
        for (t, _, sig) in histories {
            let w = per_day.get(t.as_str()).copied().unwrap_or(0.0);
            for mut c in count(&format!("{t} at {}", r.point), &sig[p], a.residue)? {
                c.count *= w;
                cycles.push(c);
            }
        }
        let (upper, counts) = vbi_fatigue::rainflow::histogram(&cycles, 30);
        let edges: Vec<f64> = std::iter::once(0.0).chain(upper.iter().copied()).collect();
        let h = vbi_report::charts::histogram(
            &format!("rainflow ranges a day at {} ({m})", r.point),
            "stress range (MPa)",
            "cycles a day",
            &edges,
            &counts,
            Some((ec3.delta_l(), "cut-off Δσ_L")),
        );
        write_atomic(&out.join(format!("rainflow_{}.svg", m.replace(' ', "_"))), h.as_bytes())?;
        svgs.push((format!("{m}: rainflow histogram at {}", r.point), h));
    }
    for c in &curves {
        let labels: Vec<String> = members.iter().filter(|m| worst(m, c).is_some()).cloned().collect();
        let values: Vec<f64> = labels.iter().map(|m| worst(m, c).map_or(0.0, |r| r.life.service)).collect();
        let b =
            vbi_report::charts::bars(&format!("damage in {} years, {c}", a.service_years), "Miner damage (log)", &labels, &values, true);
        let file = if c == &curves[0] { "damage_ec3.svg" } else { "damage_riveted.svg" };
        write_atomic(&out.join(file), b.as_bytes())?;
        svgs.insert(0, (format!("damage in {} years per member ({c})", a.service_years), b));
    }
    // the histories of each member's worst points (both curves), per train
    let mut keep: Vec<usize> = Vec::new();
    for m in &members {
        for c in &curves {
            if let Some(p) = worst(m, c).and_then(|r| points.iter().position(|(n, _)| *n == r.point)) {
                if !keep.contains(&p) {
                    keep.push(p);
                }
            }
        }
    }
    let hist: Vec<serde_json::Value> = histories
        .iter()
        .map(|(t, time, sig)| serde_json::json!({ "train": t, "time": time, "stress_mpa": keep.iter().map(|&p| (points[p].0.clone(), sig[p].clone())).collect::<std::collections::BTreeMap<_, _>>() }))
        .collect();
    write_atomic(&out.join("stresses.json"), serde_json::to_string(&hist)?.as_bytes())?;
    write_atomic(
        &out.join("results.json"),
        serde_json::to_string_pretty(&serde_json::json!({ "mix": mix, "bridge": title, "results": results, "direct_check": check }))?
            .as_bytes(),
    )?;
    // the same numbers as a table: one row per point and curve
    let mut csv = String::from("point,member,curve,damage_service,damage_past,remaining_years");
    for (t, _) in &mix.trains {
        csv += &format!(",damage_per_passage_{t}");
    }
    csv.push('\n');
    for r in results {
        csv += &format!(
            "{},{},\"{}\",{:e},{:e},{}",
            r.point,
            r.member,
            r.curve,
            r.life.service,
            r.life.past,
            if r.life.remaining_years.is_infinite() { "inf".to_string() } else { format!("{:e}", r.life.remaining_years) }
        );
        for (_, d) in &r.per_passage {
            csv += &format!(",{d:e}");
        }
        csv.push('\n');
    }
    write_atomic(&out.join("results.csv"), csv.as_bytes())?;
    write_atomic(&out.join("report.md"), md.as_bytes())?;
    write_atomic(&out.join("report.html"), html(&md, &svgs).as_bytes())?;
    println!("{md}");
    Ok(())
}

/// A self-contained HTML page from the report's Markdown (headings, paragraphs, tables) with the
/// plots inline (SVG, no network).
fn html(md: &str, svgs: &[(String, String)]) -> String {
    let esc = |s: &str| s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    let mut h = String::from("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Fatigue assessment</title><style>body{font-family:sans-serif;max-width:1200px;margin:auto}table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;text-align:right}</style></head><body>\n");
    let mut in_table = false;
    for line in md.lines() {
        if let Some(t) = line.strip_prefix("# ") {
            h += &format!("<h1>{}</h1>\n", esc(t));
        } else if line.starts_with('|') {
            if line.starts_with("|---") {
                continue;
            }
            if !in_table {
                h += "<table>\n";
                in_table = true;
            }
            let cells: Vec<&str> = line.trim_matches('|').split('|').collect();
            h += "<tr>";
            for c in cells {
                h += &format!("<td>{}</td>", esc(c.trim()));
            }
            h += "</tr>\n";
        } else {
            if in_table {
                h += "</table>\n";
                in_table = false;
            }
            if !line.trim().is_empty() {
                h += &format!("<p>{}</p>\n", esc(line));
            }
        }
    }
    if in_table {
        h += "</table>\n";
    }
    for (m, s) in svgs {
        h += &format!("<h2>{}</h2>\n", esc(m));
        h += s.trim_start_matches(|c| c != '<').split_once("<svg").map(|(_, r)| format!("<svg{r}")).as_deref().unwrap_or(s);
        h += "\n";
    }
    h += "</body></html>\n";
    h
}
