//! The seed's analyses A–D (ch. 8) as a library: trains A–D crossing the reconstructed 3D frame of
//! the Pontelagoscuro side span through the master — midspan vertical and lateral displacement
//! and acceleration at the track centre, the response of a car body (A, B: the 2nd vehicle; C, D:
//! the locomotive) — beside the seed's values, for the seed's step (0.01 s) and finer ones, and
//! the time per crossing against the same train FMU on the 2D equivalent beam.
//!
//! Stages, each a function: [`bridges`] (the two bridge FMUs and the frame's initial state) →
//! [`crossing`] (one train at one step on one bridge) → [`run`] (every train and step, typed
//! [`AbcdResults`]) → [`write()`] (Markdown, JSON, SVG).
//!
//! With spatial vehicles (the 27-DOF cars) the bridge is the 3D track contract (lateral and roll
//! coupled) and starts, as in the seed (§8), from `initial_mode1` × its first lateral
//! mass-normalised mode; with a planar vehicle it is the vertical contract and starts at rest.
//! The damping is the 3D chain's ([`vbi_frame::damping::rayleigh`]).
use crate::error::{AssessError, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_cosim::run::{run as cosim, RunOptions};
use vbi_cosim::scenario::{Scenario, Time};
use vbi_frame::damping::Contract;
use vbi_report::write_atomic;

/// The seed's trains of ch. 8, in order.
pub const TRAINS: [&str; 4] = ["train-a", "train-b", "train-c", "train-d"];

/// The seed's values (ch. 8): vertical midspan maximum (mm) of trains A–D.
pub const SEED_MM: [f64; 4] = [15.0, 11.0, 40.0, 28.0];

/// Free vibration after the last axle has left (s).
const FREE_VIBRATION: f64 = 2.0;

/// The options of the analyses (the command line's defaults in [`Default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct AbcdOptions {
    /// Modes of the 3D bridge.
    pub modes: usize,
    /// Communication steps (s) compared; the last is the reference.
    pub steps: Vec<f64>,
    /// Vehicle model of the trains.
    pub vehicle: VehicleModelKind,
    /// Initial displacement of the first lateral mode, in its mass-normalised coordinate (the
    /// seed's 0.6); spatial vehicles only.
    pub initial_mode1: f64,
}

impl Default for AbcdOptions {
    fn default() -> Self {
        Self { modes: 20, steps: vec![0.01, 0.002, 0.0005], vehicle: VehicleModelKind::Spatial, initial_mode1: 0.6 }
    }
}

impl AbcdOptions {
    /// Whether the trains run on the 3D track (lateral and roll coupled).
    pub fn lateral(&self) -> bool {
        self.vehicle == VehicleModelKind::Spatial
    }

    /// Refuse what cannot run, before anything is built.
    pub fn check(&self) -> Result<()> {
        if self.steps.is_empty() || self.steps.iter().any(|h| !(h.is_finite() && *h > 0.0 && *h <= 0.1)) {
            return Err(AssessError::Option {
                option: "--steps",
                value: format!("{:?}", self.steps),
                reason: "must be one or more time steps in (0, 0.1] s",
            });
        }
        if !self.initial_mode1.is_finite() {
            return Err(AssessError::Option { option: "--initial-mode1", value: self.initial_mode1.to_string(), reason: "must be finite" });
        }
        if self.modes == 0 {
            return Err(AssessError::Option { option: "--modes", value: "0".into(), reason: "must be at least 1" });
        }
        Ok(())
    }
}

/// The two bridge FMUs (the reconstructed frame for the vehicles' contract, the 2D beam beside it),
/// the frame's initial lateral displacement (3D) and words for the report.
#[derive(Debug, Clone)]
pub struct AbcdBridges {
    /// The 3D frame's FMU.
    pub frame_fmu: PathBuf,
    /// The 2D equivalent beam's FMU.
    pub beam_fmu: PathBuf,
    /// Start values of the frame FMU's parameters (the initial modal displacement).
    pub params: BTreeMap<String, f64>,
    /// How the frame starts, in words.
    pub initial: String,
    /// The frame, its modes and damping, in words.
    pub title: String,
}

/// Build the bridge FMUs into `fmu_dir` (stage 1).
pub fn bridges(opt: &AbcdOptions, fmu_dir: &Path) -> Result<AbcdBridges> {
    let frame = vbi_frame::Frame::new(vbi_frame::model::pontelagoscuro_reconstructed())?;
    let md = frame.modes(opt.modes)?;
    let (_, zeta) = vbi_frame::damping::rayleigh(&md)?;
    let contract = if opt.lateral() { Contract::Spatial } else { Contract::Vertical };
    let modal = frame.modal_model_for(contract, &md, &zeta, None)?;
    let mut params = BTreeMap::new();
    let mut initial = String::from("at rest");
    if opt.lateral() {
        let j = frame
            .classify(&md)
            .iter()
            .position(|c| c.kind == vbi_frame::modes::ModeKind::Lateral)
            .ok_or(AssessError::Missing { what: format!("a lateral mode among the frame's first {} modes", md.len()) })?;
        params.insert(format!("mode[{}].q0", j + 1), opt.initial_mode1);
        let py = modal
            .points
            .iter()
            .find(|p| p.name == "midspan_y")
            .ok_or(AssessError::Missing { what: "the modal model's midspan_y point".into() })?;
        initial = format!(
            "from {} × mode {} (lateral, {:.3} Hz): midspan lateral {:.3} mm",
            opt.initial_mode1,
            j + 1,
            md.omega[j] / (2.0 * std::f64::consts::PI),
            1e3 * opt.initial_mode1 * py.phi[j]
        );
    }
    std::fs::create_dir_all(fmu_dir).map_err(|cause| AssessError::Directory { path: fmu_dir.to_path_buf(), cause })?;
    let (frame_fmu, beam_fmu) = (fmu_dir.join("bridge3d.fmu"), fmu_dir.join("bridge2d.fmu"));
    vbi_pack::bridge_fmu(&frame_fmu, &modal, "pontelagoscuro_3d", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
    let beam = vbi_fe::reference::pontelagoscuro().modal()?;
    vbi_pack::bridge_fmu(&beam_fmu, &beam, "pontelagoscuro_2d", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
    let title = format!("{} ({} modes, Rayleigh 1 % at modes 1 and 10)", frame.model.name, md.len());
    Ok(AbcdBridges { frame_fmu, beam_fmu, params, initial, title })
}

/// One crossing's response: maxima and the time series of the plots.
#[derive(Debug, Clone, Default)]
pub struct CrossingResult {
    /// Largest |midspan vertical displacement| (m).
    pub w_max: f64,
    /// Largest |midspan vertical acceleration| (m/s²).
    pub a_max: f64,
    /// Largest |car body vertical displacement| (m).
    pub car_z: f64,
    /// Largest |car body vertical acceleration| (m/s²).
    pub car_a: f64,
    /// Mean iterations of the master per step.
    pub iterations: f64,
    /// Wall time of the crossing (s).
    pub seconds: f64,
    /// Time (s).
    pub t: Vec<f64>,
    /// Midspan vertical displacement (m, down).
    pub w: Vec<f64>,
    /// Car body vertical acceleration (m/s²).
    pub car_av: Vec<f64>,
    /// 3D track: midspan lateral displacement (m); empty on the vertical contract.
    pub y: Vec<f64>,
    /// 3D track: midspan lateral acceleration (m/s²).
    pub ay: Vec<f64>,
    /// 3D track: car body lateral acceleration (m/s²).
    pub car_ay: Vec<f64>,
    /// 3D track: largest |car body lateral displacement| (m); NaN on the vertical contract.
    pub car_y: f64,
}

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// One crossing of the train FMU `fmu` over the bridge FMU `bridge` at step `step` (stage 2);
/// `car` is the car body recorded, `lateral` asks for the 3D track's outputs, `bridge_p` sets the
/// bridge's parameters.
pub fn crossing(
    bridge: &Path,
    fmu: &Path,
    step: f64,
    car: usize,
    lateral: bool,
    bridge_p: &BTreeMap<String, f64>,
) -> Result<CrossingResult> {
    let time = Time { start: 0.0, step, end: None, free_vibration: FREE_VIBRATION };
    let mut sc = Scenario::bridge_and_train(bridge, fmu, Default::default(), time);
    sc.fmu[0].parameters = bridge_p.clone();
    let (cz, ca, cy, cay) =
        (format!("train.car[{car}].z"), format!("train.car[{car}].a"), format!("train.car[{car}].y"), format!("train.car[{car}].ay"));
    sc.record.variables = vec!["bridge.midspan.w".into(), "bridge.midspan.a".into(), cz.clone(), ca.clone()];
    if lateral {
        sc.record.variables.extend(["bridge.midspan_y.w".into(), "bridge.midspan_y.a".into(), cy.clone(), cay.clone()]);
    }
    let name = fmu.display().to_string();
    let t0 = std::time::Instant::now();
    let r = cosim(&sc, &RunOptions::default()).map_err(|cause| AssessError::Passage { train: name.clone(), cause: Box::new(cause) })?;
    let seconds = t0.elapsed().as_secs_f64();
    let col = |v: &str| r.column(v).ok_or_else(|| AssessError::MissingColumn { train: name.clone(), column: v.to_string() });
    let w = col("bridge.midspan.w")?;
    let car_av = col(&ca)?;
    let mut res = CrossingResult {
        w_max: amax(&w),
        a_max: amax(&col("bridge.midspan.a")?),
        car_z: amax(&col(&cz)?),
        car_a: amax(&car_av),
        iterations: r.iterations.iter().sum::<usize>() as f64 / r.iterations.len().max(1) as f64,
        seconds,
        t: col("time")?,
        w,
        car_av,
        car_y: f64::NAN,
        ..CrossingResult::default()
    };
    if lateral {
        res.y = col("bridge.midspan_y.w")?;
        res.ay = col("bridge.midspan_y.a")?;
        res.car_y = amax(&col(&cy)?);
        res.car_ay = col(&cay)?;
    }
    Ok(res)
}

/// Lateral amplitude over the last second against the first (the seed: A, B decay, C grows).
pub fn lateral_trend(t: &[f64], y: &[f64]) -> f64 {
    let t_end = t.last().copied().unwrap_or(0.0);
    let window = |keep: &dyn Fn(f64) -> bool| y.iter().zip(t).filter(|(_, t)| keep(**t)).fold(0.0f64, |m, (v, _)| m.max(v.abs()));
    window(&|t| t >= t_end - 1.0) / window(&|t| t <= 1.0)
}

/// One train at one step: the crossing of the frame and of the 2D beam.
#[derive(Debug, Clone)]
pub struct AbcdRow {
    /// Index of the train in [`TRAINS`].
    pub train: usize,
    /// Speed (m/s).
    pub speed: f64,
    /// Communication step (s).
    pub step: f64,
    /// The car body recorded.
    pub car: usize,
    /// On the frame.
    pub frame: CrossingResult,
    /// On the 2D equivalent beam.
    pub beam: CrossingResult,
}

/// Everything the analyses found (stage 3).
#[derive(Debug, Clone)]
pub struct AbcdResults {
    /// The options.
    pub options: AbcdOptions,
    /// The bridges.
    pub bridges: AbcdBridges,
    /// Every train × step, trains in order, steps in the options' order.
    pub rows: Vec<AbcdRow>,
}

/// Run every train at every step (stages 1–2): FMUs in `fmu_dir`.
pub fn run(opt: &AbcdOptions, fmu_dir: &Path) -> Result<AbcdResults> {
    opt.check()?;
    let br = bridges(opt, fmu_dir)?;
    let mut rows = Vec::new();
    for (k, name) in TRAINS.iter().enumerate() {
        let train = Train::catalogue(name)?;
        let car = if k < 2 { 2 } else { 1 };
        let fmu = fmu_dir.join(format!("{}.fmu", name.replace('-', "_")));
        vbi_pack::vehicle_fmu(&fmu, &train, &name.replace('-', "_"), opt.vehicle, 1.0, vbi_pack::DEFAULT_MAX_STEP)?;
        for &step in &opt.steps {
            let frame = crossing(&br.frame_fmu, &fmu, step, car, opt.lateral(), &br.params)?;
            let beam = crossing(&br.beam_fmu, &fmu, step, car, false, &BTreeMap::new())?;
            rows.push(AbcdRow { train: k, speed: train.speed, step, car, frame, beam });
        }
    }
    Ok(AbcdResults { options: opt.clone(), bridges: br, rows })
}

impl AbcdRow {
    /// The table row (Markdown) and the JSON record.
    fn render(&self, lateral: bool) -> (String, serde_json::Value) {
        let (r3, r2, h, car) = (&self.frame, &self.beam, self.step, self.car);
        let (y_max, ay_max, trend) =
            if lateral { (amax(&r3.y), amax(&r3.ay), lateral_trend(&r3.t, &r3.y)) } else { (f64::NAN, f64::NAN, f64::NAN) };
        let car_ay = if lateral { amax(&r3.car_ay) } else { f64::NAN };
        let opt = |x: f64, d: usize| if x.is_finite() { format!("{x:.d$}") } else { "—".into() };
        let md = format!(
            "| {} | {:.0} | {h} | {:.2} | {} | {:.3} | {} | {} | {} | {car} | {:.2} | {:.3} | {} | {} | {:.2} | {:.3} | {:.3} | {:.2} |\n",
            TRAINS[self.train],
            self.speed * 3.6,
            1e3 * r3.w_max,
            SEED_MM[self.train],
            r3.a_max,
            opt(1e3 * y_max, 3),
            opt(ay_max, 3),
            opt(trend, 2),
            1e3 * r3.car_z,
            r3.car_a,
            opt(1e3 * r3.car_y, 3),
            opt(car_ay, 3),
            r3.iterations,
            r3.seconds,
            r2.seconds,
            r3.seconds / r2.seconds
        );
        let num = |x: f64| if x.is_finite() { serde_json::json!(x) } else { serde_json::Value::Null };
        let json = serde_json::json!({"train": TRAINS[self.train], "step": h, "midspan_w_max_m": r3.w_max, "midspan_a_max": r3.a_max,
            "midspan_y_max_m": num(y_max), "midspan_ay_max": num(ay_max), "lateral_end_over_start": num(trend),
            "midspan_y_start_m": num(r3.y.first().copied().unwrap_or(f64::NAN)),
            "car": car, "car_z_max_m": r3.car_z, "car_a_max": r3.car_a, "car_y_max_m": num(r3.car_y),
            "car_ay_max": num(car_ay), "iterations_per_step": r3.iterations, "iterations_per_step_2d": r2.iterations,
            "seconds_3d": r3.seconds, "seconds_2d": r2.seconds, "w_max_2d_m": r2.w_max});
        (md, json)
    }
}

/// The series as the chart API takes them.
fn view(s: &[(String, Vec<f64>, Vec<f64>)]) -> Vec<(&str, &[f64], &[f64])> {
    s.iter().map(|(n, x, y)| (n.as_str(), x.as_slice(), y.as_slice())).collect()
}

/// The plots of the reference (last) step's crossings.
fn plots(out: &Path, res: &AbcdResults) -> Result<()> {
    type Series = Vec<(String, Vec<f64>, Vec<f64>)>;
    let (mut w, mut y, mut car): (Series, Series, Series) = Default::default();
    let reference = res.options.steps.last().copied();
    for r in res.rows.iter().filter(|r| Some(r.step) == reference) {
        let (name, f) = (TRAINS[r.train], &r.frame);
        w.push((name.to_string(), f.t.iter().map(|t| t * r.speed).collect(), f.w.iter().map(|w| 1e3 * w).collect()));
        car.push((format!("{name} car {} vertical", r.car), f.t.clone(), f.car_av.clone()));
        if res.options.lateral() {
            y.push((name.to_string(), f.t.clone(), f.y.iter().map(|y| 1e3 * y).collect()));
            car.push((format!("{name} car {} lateral", r.car), f.t.clone(), f.car_ay.clone()));
        }
    }
    let plot = vbi_report::charts::lines(
        "midspan vertical displacement (track centre)",
        "distance run by the first axle (m)",
        "w (mm, down)",
        &view(&w),
    );
    write_atomic(&out.join("midspan_w.svg"), plot.as_bytes())?;
    for (file, title, ylabel, data) in [
        ("midspan_y.svg", "midspan lateral displacement (track centre)", "y (mm, right)", &y),
        ("car_a.svg", "car body accelerations", "a (m/s²)", &car),
    ] {
        if !data.is_empty() {
            write_atomic(&out.join(file), vbi_report::charts::lines(title, "time (s)", ylabel, &view(data)).as_bytes())?;
        }
    }
    Ok(())
}

/// Write `report.md`, `results.json` and the plots into `out` (stage 4); returns the Markdown.
pub fn write(res: &AbcdResults, out: &Path) -> Result<String> {
    let lateral = res.options.lateral();
    let track = if lateral { "vertical, lateral and roll of the track (3D contract)" } else { "vertical at the track centre" };
    let mut md = format!(
        "# Analyses A–D (seed ch. 8) on the reconstructed 3D frame\n\nBridge: {}, \
         {track}, starting {}; vehicles: {} ({}). Maxima over the crossing and 2 s after; y positive to the \
         right; 'lat. end/start' = lateral amplitude in the last second over the first. The seed: vertical 15 / 11 / 40 / 28 mm, \
         midspan accelerations 0.3–0.4 m/s² in both directions for A and B, the initial lateral oscillation dies out \
         for A and B and grows for C.\n\n\
         | train | km/h | step (s) | w max (mm) | seed (mm) | a max (m/s²) | y max (mm) | a_y max (m/s²) | lat. end/start | car | car z max (mm) | car a max (m/s²) | car y max (mm) | car a_y max (m/s²) | it/step | s per crossing | 2D beam s | 3D/2D |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        res.bridges.title,
        res.bridges.initial,
        res.options.vehicle,
        if lateral { "27-DOF cars, seed §4.2" } else { "planar" },
    );
    let mut json = Vec::new();
    for (k, name) in TRAINS.iter().enumerate() {
        let rows: Vec<&AbcdRow> = res.rows.iter().filter(|r| r.train == k).collect();
        for r in &rows {
            let (line, record) = r.render(lateral);
            md += &line;
            json.push(record);
        }
        let (Some(first), Some(conv)) = (rows.first(), rows.last()) else { continue };
        md += &format!(
            "| {name}: the seed's step 0.01 s is off by {:+.2} % of the finest |  |  |  |  |  |  |  |  |  |  |  |  |\n",
            100.0 * (first.frame.w_max - conv.frame.w_max) / conv.frame.w_max
        );
    }
    plots(out, res)?;
    write_atomic(&out.join("report.md"), md.as_bytes())?;
    write_atomic(&out.join("results.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    Ok(md)
}
