//! `vbi abcd`: the seed's analyses A–D (ch. 8) — trains A–D crossing the calibrated 3D frame of the
//! Pontelagoscuro side span through the master: midspan vertical and lateral displacement and
//! acceleration at the track centre, the response of a car body (A, B: the 2nd vehicle; C, D: the
//! locomotive), beside the seed's values, for the seed's step (0.01 s) and finer ones, and the time
//! per crossing against the same train FMU on the 2D equivalent beam.
//!
//! By default the vehicles are the 27-DOF cars (`--vehicle 27dof`) on the 3D track (lateral and
//! roll coupled), and the bridge starts, as in the seed (§8), from 0.6 × its first lateral
//! mass-normalised mode (`--initial-mode1`); with a planar vehicle (`--vehicle 3dof`) the bridge
//! is the vertical track contract and starts at rest.
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_cosim::run::{run, RunOptions};
use vbi_cosim::scenario::{Scenario, Time};
use vbi_report::write_atomic;

/// Arguments of `vbi abcd`.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(short, long, default_value = "vbi-abcd")]
    out: PathBuf,
    /// Modes of the 3D bridge.
    #[arg(long, default_value_t = 20)]
    modes: usize,
    /// Communication steps (s) compared; the last is the reference.
    #[arg(long, value_delimiter = ',', default_value = "0.01,0.002,0.0005")]
    steps: Vec<f64>,
    /// Vehicle model of the trains.
    #[arg(long, default_value = "27dof")]
    vehicle: VehicleModelKind,
    /// Initial displacement of the first lateral mode, in its mass-normalised coordinate (the
    /// seed's 0.6); spatial vehicles only.
    #[arg(long, default_value_t = 0.6)]
    initial_mode1: f64,
}

/// The seed's values (ch. 8): vertical midspan maximum (mm) of trains A–D.
const SEED_MM: [f64; 4] = [15.0, 11.0, 40.0, 28.0];

#[derive(Default)]
struct Res {
    w_max: f64,
    a_max: f64,
    car_z: f64,
    car_a: f64,
    iters: f64,
    secs: f64,
    t: Vec<f64>,
    w: Vec<f64>,
    /// Lateral (3D track): midspan y and its acceleration, the car body's y and acceleration.
    y: Vec<f64>,
    ay: Vec<f64>,
    car_av: Vec<f64>,
    car_ay: Vec<f64>,
    car_y: f64,
}

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// One crossing; `lateral`: also the lateral outputs; `bridge_p`: the bridge's parameters.
fn crossing(bridge: &Path, fmu: &Path, step: f64, car: usize, lateral: bool, bridge_p: &BTreeMap<String, f64>) -> Result<Res> {
    let time = Time { start: 0.0, step, end: None, free_vibration: 2.0 };
    let mut sc = Scenario::bridge_and_train(bridge, fmu, Default::default(), time);
    sc.fmu[0].parameters = bridge_p.clone();
    sc.record.variables =
        vec!["bridge.midspan.w".into(), "bridge.midspan.a".into(), format!("train.car[{car}].z"), format!("train.car[{car}].a")];
    if lateral {
        sc.record.variables.extend([
            "bridge.midspan_y.w".into(),
            "bridge.midspan_y.a".into(),
            format!("train.car[{car}].y"),
            format!("train.car[{car}].ay"),
        ]);
    }
    let t0 = std::time::Instant::now();
    let r = run(&sc, &RunOptions::default())?;
    let secs = t0.elapsed().as_secs_f64();
    let col = |v: &str| r.column(v).with_context(|| format!("no column {v}"));
    let w = col("bridge.midspan.w")?;
    let car_av = col(&format!("train.car[{car}].a"))?;
    let mut res = Res {
        w_max: amax(&w),
        a_max: amax(&col("bridge.midspan.a")?),
        car_z: amax(&col(&format!("train.car[{car}].z"))?),
        car_a: amax(&car_av),
        iters: r.iterations.iter().sum::<usize>() as f64 / r.iterations.len().max(1) as f64,
        secs,
        t: col("time")?,
        w,
        car_av,
        ..Res::default()
    };
    if lateral {
        res.y = col("bridge.midspan_y.w")?;
        res.ay = col("bridge.midspan_y.a")?;
        res.car_y = amax(&col(&format!("train.car[{car}].y"))?);
        res.car_ay = col(&format!("train.car[{car}].ay"))?;
    }
    Ok(res)
}

/// Lateral amplitude over the last second against the first (the seed: A, B decay, C grows).
fn lateral_trend(t: &[f64], y: &[f64]) -> f64 {
    let t_end = t.last().copied().unwrap_or(0.0);
    let first = amax(&y.iter().zip(t).filter(|(_, t)| **t <= 1.0).map(|(v, _)| *v).collect::<Vec<_>>());
    let last = amax(&y.iter().zip(t).filter(|(_, t)| **t >= t_end - 1.0).map(|(v, _)| *v).collect::<Vec<_>>());
    last / first
}

/// The two bridge FMUs (the calibrated frame for the vehicles' contract, the 2D beam beside it),
/// the frame's initial lateral displacement (3D) and words for the report.
struct Bridges {
    b3: std::path::PathBuf,
    b2: std::path::PathBuf,
    params: BTreeMap<String, f64>,
    initial: String,
    title: String,
}

fn bridges(a: &Args, fdir: &Path, lateral: bool) -> Result<Bridges> {
    let frame = vbi_frame::Frame::new(vbi_frame::model::pontelagoscuro_calibrated())?;
    let md = frame.modes(a.modes)?;
    let (_, zeta) = vbi_frame::damping::rayleigh(&md)?;
    let contract = if lateral { vbi_frame::damping::Contract::Spatial } else { vbi_frame::damping::Contract::Vertical };
    let modal = frame.modal_model_for(contract, &md, &zeta, None)?;
    let mut params = BTreeMap::new();
    let mut initial = String::from("at rest");
    if lateral {
        let j = frame.classify(&md).iter().position(|c| c.kind == vbi_frame::modes::ModeKind::Lateral).context("no lateral mode")?;
        anyhow::ensure!(a.initial_mode1.is_finite(), "--initial-mode1 must be finite");
        params.insert(format!("mode[{}].q0", j + 1), a.initial_mode1);
        let py = modal.points.iter().find(|p| p.name == "midspan_y").context("no midspan_y point")?;
        initial = format!(
            "from {} × mode {} (lateral, {:.3} Hz): midspan lateral {:.3} mm",
            a.initial_mode1,
            j + 1,
            md.omega[j] / (2.0 * std::f64::consts::PI),
            1e3 * a.initial_mode1 * py.phi[j]
        );
    }
    let (b3, b2) = (fdir.join("bridge3d.fmu"), fdir.join("bridge2d.fmu"));
    vbi_pack::bridge_fmu(&b3, &modal, "pontelagoscuro_3d", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
    let beam = vbi_fe::reference::pontelagoscuro().modal()?;
    vbi_pack::bridge_fmu(&b2, &beam, "pontelagoscuro_2d", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
    Ok(Bridges { b3, b2, params, initial, title: format!("{} ({} modes, Rayleigh 1 % at modes 1 and 10)", frame.model.name, md.len()) })
}

/// The time series of the plots: (label, x, y) per plot.
#[derive(Default)]
struct Series {
    w: Vec<(String, Vec<f64>, Vec<f64>)>,
    y: Vec<(String, Vec<f64>, Vec<f64>)>,
    car: Vec<(String, Vec<f64>, Vec<f64>)>,
}

/// One table row and its JSON record: train `k` at step `h`, 3D and 2D crossings.
#[allow(clippy::too_many_arguments)]
fn row(k: usize, name: &str, speed: f64, h: f64, car: usize, lateral: bool, r3: &Res, r2: &Res) -> (String, serde_json::Value) {
    let (y_max, ay_max, trend) =
        if lateral { (amax(&r3.y), amax(&r3.ay), lateral_trend(&r3.t, &r3.y)) } else { (f64::NAN, f64::NAN, f64::NAN) };
    let car_ay = if lateral { amax(&r3.car_ay) } else { f64::NAN };
    let opt = |x: f64, d: usize| if x.is_finite() { format!("{x:.d$}") } else { "—".into() };
    let car_y = if lateral { r3.car_y } else { f64::NAN };
    let md = format!(
        "| {} | {:.0} | {h} | {:.2} | {} | {:.3} | {} | {} | {} | {car} | {:.2} | {:.3} | {} | {} | {:.2} | {:.3} | {:.3} | {:.2} |\n",
        name,
        speed * 3.6,
        1e3 * r3.w_max,
        SEED_MM[k],
        r3.a_max,
        opt(1e3 * y_max, 3),
        opt(ay_max, 3),
        opt(trend, 2),
        1e3 * r3.car_z,
        r3.car_a,
        opt(1e3 * car_y, 3),
        opt(car_ay, 3),
        r3.iters,
        r3.secs,
        r2.secs,
        r3.secs / r2.secs
    );
    let num = |x: f64| if x.is_finite() { serde_json::json!(x) } else { serde_json::Value::Null };
    let json = serde_json::json!({"train": name, "step": h, "midspan_w_max_m": r3.w_max, "midspan_a_max": r3.a_max,
        "midspan_y_max_m": num(y_max), "midspan_ay_max": num(ay_max), "lateral_end_over_start": num(trend),
        "midspan_y_start_m": num(r3.y.first().copied().unwrap_or(f64::NAN)),
        "car": car, "car_z_max_m": r3.car_z, "car_a_max": r3.car_a, "car_y_max_m": num(car_y),
        "car_ay_max": num(car_ay), "iterations_per_step": r3.iters, "iterations_per_step_2d": r2.iters, "seconds_3d": r3.secs, "seconds_2d": r2.secs, "w_max_2d_m": r2.w_max});
    (md, json)
}

/// The plots of the finest step's crossings.
fn plots(out: &Path, series: &Series) -> Result<()> {
    let s: Vec<(&str, &[f64], &[f64])> = series.w.iter().map(|(n, x, y)| (n.as_str(), x.as_slice(), y.as_slice())).collect();
    let plot =
        vbi_report::charts::lines("midspan vertical displacement (track centre)", "distance run by the first axle (m)", "w (mm, down)", &s);
    write_atomic(&out.join("midspan_w.svg"), plot.as_bytes())?;
    for (file, title, ylabel, data) in [
        ("midspan_y.svg", "midspan lateral displacement (track centre)", "y (mm, right)", &series.y),
        ("car_a.svg", "car body accelerations", "a (m/s²)", &series.car),
    ] {
        if data.is_empty() {
            continue;
        }
        let s: Vec<(&str, &[f64], &[f64])> = data.iter().map(|(n, x, y)| (n.as_str(), x.as_slice(), y.as_slice())).collect();
        write_atomic(&out.join(file), vbi_report::charts::lines(title, "time (s)", ylabel, &s).as_bytes())?;
    }
    Ok(())
}

/// `vbi abcd`.
pub fn main(a: Args) -> Result<()> {
    vbi_report::claim_output_dir(&a.out)?;
    let fdir = a.out.join("fmus");
    std::fs::create_dir_all(&fdir)?;
    let lateral = a.vehicle == VehicleModelKind::Spatial;
    let br = bridges(&a, &fdir, lateral)?;
    let track = if lateral { "vertical, lateral and roll of the track (3D contract)" } else { "vertical at the track centre" };
    let mut md_out = format!(
        "# Analyses A–D (seed ch. 8) on the calibrated 3D frame\n\nBridge: {}, \
         {track}, starting {}; vehicles: {} ({}). Maxima over the crossing and 2 s after; y positive to the \
         right; 'lat. end/start' = lateral amplitude in the last second over the first. The seed: vertical 15 / 11 / 40 / 28 mm, \
         midspan accelerations 0.3–0.4 m/s² in both directions for A and B, the initial lateral oscillation dies out \
         for A and B and grows for C.\n\n\
         | train | km/h | step (s) | w max (mm) | seed (mm) | a max (m/s²) | y max (mm) | a_y max (m/s²) | lat. end/start | car | car z max (mm) | car a max (m/s²) | car y max (mm) | car a_y max (m/s²) | it/step | s per crossing | 2D beam s | 3D/2D |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        br.title,
        br.initial,
        a.vehicle,
        if lateral { "27-DOF cars, seed §4.2" } else { "planar" },
    );
    let mut series = Series::default();
    let mut json = Vec::new();
    for (k, name) in ["train-a", "train-b", "train-c", "train-d"].iter().enumerate() {
        let train = Train::catalogue(name)?;
        let car = if k < 2 { 2 } else { 1 };
        let fmu = fdir.join(format!("{}.fmu", name.replace('-', "_")));
        vbi_pack::vehicle_fmu(&fmu, &train, &name.replace('-', "_"), a.vehicle, 1.0, vbi_pack::DEFAULT_MAX_STEP)?;
        let reference = *a.steps.last().context("no steps")?;
        let mut rows = Vec::new();
        for &h in &a.steps {
            let r3 = crossing(&br.b3, &fmu, h, car, lateral, &br.params)?;
            let r2 = crossing(&br.b2, &fmu, h, car, false, &BTreeMap::new())?;
            let (line, record) = row(k, name, train.speed, h, car, lateral, &r3, &r2);
            md_out += &line;
            json.push(record);
            if h == reference {
                let x: Vec<f64> = r3.t.iter().map(|t| t * train.speed).collect();
                series.w.push((name.to_string(), x, r3.w.iter().map(|w| 1e3 * w).collect()));
                series.car.push((format!("{name} car {car} vertical"), r3.t.clone(), r3.car_av.clone()));
                if lateral {
                    series.y.push((name.to_string(), r3.t.clone(), r3.y.iter().map(|y| 1e3 * y).collect()));
                    series.car.push((format!("{name} car {car} lateral"), r3.t.clone(), r3.car_ay.clone()));
                }
            }
            rows.push(r3.w_max);
        }
        let conv = rows.last().copied().unwrap_or(f64::NAN);
        md_out += &format!(
            "| {name}: the seed's step 0.01 s is off by {:+.2} % of the finest |  |  |  |  |  |  |  |  |  |  |  |  |\n",
            100.0 * (rows[0] - conv) / conv
        );
    }
    plots(&a.out, &series)?;
    write_atomic(&a.out.join("report.md"), md_out.as_bytes())?;
    write_atomic(&a.out.join("results.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    print!("{md_out}");
    Ok(())
}
