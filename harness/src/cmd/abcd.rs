//! `vbi abcd`: the seed's analyses A–D (ch. 8) — trains A–D crossing the calibrated 3D frame of the
//! Pontelagoscuro side span through the master: midspan vertical displacement and acceleration at
//! the track centre, the response of a car body (A, B: the 2nd vehicle; C, D: the locomotive),
//! beside the seed's values, for the seed's step (0.01 s) and finer ones, and the time per crossing
//! against the same train on the 2D equivalent beam.
//!
//! The vehicles are the 3-DOF cars of the 2D contract (the 27-DOF cars are not in an FMU yet):
//! these are the vertical analyses, not the seed's lateral ones.
use anyhow::{Context, Result};
use std::path::PathBuf;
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
}

/// The seed's values (ch. 8): vertical midspan maximum (mm) of trains A–D.
const SEED_MM: [f64; 4] = [15.0, 11.0, 40.0, 28.0];

struct Res {
    w_max: f64,
    a_max: f64,
    car_z: f64,
    car_a: f64,
    iters: f64,
    secs: f64,
    t: Vec<f64>,
    w: Vec<f64>,
}

fn crossing(bridge: &std::path::Path, fmu: &std::path::Path, step: f64, car: usize) -> Result<Res> {
    let time = Time { start: 0.0, step, end: None, free_vibration: 2.0 };
    let mut sc = Scenario::bridge_and_train(bridge, fmu, Default::default(), time);
    sc.record.variables =
        vec!["bridge.midspan.w".into(), "bridge.midspan.a".into(), format!("train.car[{car}].z"), format!("train.car[{car}].a")];
    let t0 = std::time::Instant::now();
    let r = run(&sc, &RunOptions { progress: None })?;
    let secs = t0.elapsed().as_secs_f64();
    let col = |v: &str| r.column(v).with_context(|| format!("no column {v}"));
    let amax = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let w = col("bridge.midspan.w")?;
    Ok(Res {
        w_max: amax(&w),
        a_max: amax(&col("bridge.midspan.a")?),
        car_z: amax(&col(&format!("train.car[{car}].z"))?),
        car_a: amax(&col(&format!("train.car[{car}].a"))?),
        iters: r.iterations.iter().sum::<usize>() as f64 / r.iterations.len().max(1) as f64,
        secs,
        t: col("time")?,
        w,
    })
}

/// `vbi abcd`.
pub fn main(a: Args) -> Result<()> {
    std::fs::create_dir_all(&a.out)?;
    let fdir = a.out.join("fmus");
    std::fs::create_dir_all(&fdir)?;
    let frame = vbi_frame::Frame::new(vbi_frame::model::pontelagoscuro_calibrated())?;
    let md = frame.modes(a.modes)?;
    let (_, zeta) = super::frame_rayleigh(&md)?;
    let modal = frame.modal_model(&md, &zeta, None)?;
    let b3 = fdir.join("bridge3d.fmu");
    vbi_pack::bridge_fmu(&b3, &modal, "pontelagoscuro_3d", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
    let b2 = fdir.join("bridge2d.fmu");
    vbi_pack::bridge_fmu(
        &b2,
        &vbi_fe::reference::pontelagoscuro().modal()?,
        "pontelagoscuro_2d",
        vbi_pack::DEFAULT_CHANNELS,
        vbi_pack::DEFAULT_MAX_STEP,
    )?;
    let mut md_out = format!(
        "# Analyses A–D (seed ch. 8) on the calibrated 3D frame\n\nBridge: {} ({} modes, Rayleigh 1 % at modes 1 and 10), \
         vertical at the track centre; vehicles: 3-DOF cars (vertical). Maxima over the crossing and 2 s after.\n\n\
         | train | km/h | step (s) | midspan w max (mm) | seed (mm) | midspan a max (m/s²) | car | car z max (mm) | car a max (m/s²) | it/step | s per crossing | 2D beam s | 3D/2D |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        frame.model.name,
        md.len()
    );
    let mut series: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut json = Vec::new();
    for (k, name) in ["train-a", "train-b", "train-c", "train-d"].iter().enumerate() {
        let train = Train::catalogue(name)?;
        let car = if k < 2 { 2 } else { 1 };
        let fmu = fdir.join(format!("{}.fmu", name.replace('-', "_")));
        vbi_pack::vehicle_fmu(&fmu, &train, &name.replace('-', "_"), VehicleModelKind::ThreeDof, 1.0, vbi_pack::DEFAULT_MAX_STEP)?;
        let reference = *a.steps.last().context("no steps")?;
        let mut rows = Vec::new();
        for &h in &a.steps {
            let r3 = crossing(&b3, &fmu, h, car)?;
            let r2 = crossing(&b2, &fmu, h, car)?;
            md_out += &format!(
                "| {} | {:.0} | {h} | {:.2} | {} | {:.3} | {car} | {:.2} | {:.3} | {:.2} | {:.3} | {:.3} | {:.2} |\n",
                name,
                train.speed * 3.6,
                1e3 * r3.w_max,
                SEED_MM[k],
                r3.a_max,
                1e3 * r3.car_z,
                r3.car_a,
                r3.iters,
                r3.secs,
                r2.secs,
                r3.secs / r2.secs
            );
            json.push(serde_json::json!({"train": name, "step": h, "midspan_w_max_m": r3.w_max, "midspan_a_max": r3.a_max, "car": car, "car_z_max_m": r3.car_z, "car_a_max": r3.car_a, "iterations_per_step": r3.iters, "seconds_3d": r3.secs, "seconds_2d": r2.secs, "w_max_2d_m": r2.w_max}));
            if h == reference {
                series.push((name.to_string(), r3.t.iter().map(|t| t * train.speed).collect(), r3.w.iter().map(|w| 1e3 * w).collect()));
            }
            rows.push(r3.w_max);
        }
        let conv = rows.last().copied().unwrap_or(f64::NAN);
        md_out += &format!(
            "| {name}: the seed's step 0.01 s is off by {:+.2} % of the finest |  |  |  |  |  |  |  |  |  |  |  |  |\n",
            100.0 * (rows[0] - conv) / conv
        );
    }
    let s: Vec<(&str, &[f64], &[f64])> = series.iter().map(|(n, x, y)| (n.as_str(), x.as_slice(), y.as_slice())).collect();
    let plot =
        vbi_report::charts::lines("midspan vertical displacement (track centre)", "distance run by the first axle (m)", "w (mm, down)", &s);
    write_atomic(&a.out.join("midspan_w.svg"), plot.as_bytes())?;
    write_atomic(&a.out.join("report.md"), md_out.as_bytes())?;
    write_atomic(&a.out.join("results.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    print!("{md_out}");
    Ok(())
}
