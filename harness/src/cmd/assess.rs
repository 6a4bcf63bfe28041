//! `vbi assess`: fatigue damage and remaining life under a traffic mix — on the **2D** equivalent
//! beam for now (the 3D truss model of issue 11 is not built yet).
//!
//! For every train of the mix: its vehicle FMU and the bridge FMU are co-simulated by the master
//! (strong coupling), the modal coordinates recorded; the stress at each point is recovered by
//! modal superposition, `M(x, t) = −EI Σⱼ φⱼ″(x) qⱼ(t)` (sagging positive); rainflow-counted;
//! Miner's damage on EN 1993-1-9 (category 71 by default) and on the riveted stress-ratio curve;
//! summed over the mix per day, year, service life and the past; remaining life.
//!
//! **Points of the 2D chain**: the midspan lower and upper chords. In a truss whose chords carry
//! the bending, the equivalent beam's `EI = E · 2 girders · A_c h²/2`, so the chord stress is
//! `σ = ±M/(2 h A_c) = ±M E h/(2 EI)`: the section modulus `W = 2 EI/(E h)` follows from the
//! equivalent beam itself (h = 7.50 m between chord axes, E = 200 GPa, seed Table 5.3), with
//! no chord area to assume. Stresses from the trains only (no dead load), as the seed's.
use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_cosim::run::{run, RunOptions};
use vbi_cosim::scenario::{Scenario, Time};
use vbi_fatigue::damage::{life, miner, Life, TrafficMix};
use vbi_fatigue::rainflow::{count, Residue};
use vbi_fatigue::sn::{Ec3, Factors, Riveted, SnCurve};
use vbi_fe::reference::pontelagoscuro;
use vbi_report::plot::{svg, Series};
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
    /// Traffic mix: standard (EN 1991-2 Table D.1) or heavy (Table D.2).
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
}

/// A train's stress histories: (train, time, stress in MPa per point).
type Histories = Vec<(String, Vec<f64>, Vec<Vec<f64>>)>;

/// One point's result.
#[derive(serde::Serialize)]
struct PointResult {
    point: String,
    curve: String,
    per_passage: Vec<(String, f64)>,
    life: Life,
}

/// `vbi assess`.
pub fn main(a: Args) -> Result<()> {
    let mix = match a.mix.as_str() {
        "standard" => TrafficMix::standard(),
        "heavy" => TrafficMix::heavy(),
        o => bail!("--mix {o}: expected 'standard' or 'heavy'"),
    };
    let ec3 = Ec3::category(a.category, Factors::default())?;
    let riveted = Riveted::default();
    let curves: [&dyn SnCurve; 2] = [&ec3, &riveted];
    let spec = pontelagoscuro();
    let modal = spec.modal()?;
    let half = 0.5 * spec.span;
    let w = 2.0 * spec.ei / (E_STEEL * TRUSS_HEIGHT);
    let mut curv = vec![0.0; modal.n_modes()];
    modal.curvature_at(half, &mut curv);
    let points = [("midspan lower chord", 1.0), ("midspan upper chord", -1.0)];
    let fdir = a.out.join("fmus");
    std::fs::create_dir_all(&fdir).with_context(|| format!("creating {}", fdir.display()))?;
    let bridge = fdir.join("bridge.fmu");
    vbi_pack::bridge_fmu(&bridge, &modal, "pontelagoscuro_2d", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
    let bar = indicatif::ProgressBar::new(mix.trains.len() as u64);
    // per train: stress history (MPa) per point
    let mut histories: Histories = Vec::new();
    for (name, _) in &mix.trains {
        bar.set_message(name.clone());
        let train = Train::catalogue(name)?;
        let fmu = fdir.join(format!("{}.fmu", name.replace('-', "_")));
        vbi_pack::vehicle_fmu(&fmu, &train, &name.replace('-', "_"), a.model, 1.0, vbi_pack::DEFAULT_MAX_STEP)?;
        let time = Time { start: 0.0, step: a.step, end: None, free_vibration: 3.0 };
        let mut sc = Scenario::bridge_and_train(&bridge, &fmu, Default::default(), time);
        sc.record.variables = (1..=modal.n_modes()).map(|j| format!("bridge.mode[{j}].q")).collect();
        let r = run(&sc, &RunOptions { progress: None }).with_context(|| format!("co-simulating {name}"))?;
        let q: Vec<Vec<f64>> = sc.record.variables.iter().map(|v| r.column(v).unwrap_or_default()).collect();
        let t = r.column("time").unwrap_or_default();
        let moment: Vec<f64> = (0..t.len()).map(|k| -spec.ei * (0..q.len()).map(|j| curv[j] * q[j][k]).sum::<f64>()).collect();
        let sig = points.iter().map(|(_, s)| moment.iter().map(|m| s * m / w / 1e6).collect()).collect();
        histories.push((name.clone(), t, sig));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let mut results = Vec::new();
    for (p, (pname, _)) in points.iter().enumerate() {
        for curve in curves {
            let mut per = Vec::new();
            for (train, _, sig) in &histories {
                let cycles = count(&format!("{train} at the {pname}"), &sig[p], a.residue)?;
                per.push((train.clone(), miner(&cycles, curve, 0.0)));
            }
            let l = life(mix.damage_per_day(&per)?, a.service_years, a.past_years);
            results.push(PointResult { point: pname.to_string(), curve: curve.label(), per_passage: per, life: l });
        }
    }
    report(&a, &mix, &results, &histories, &points.map(|p| p.0))
}

fn report(a: &Args, mix: &TrafficMix, results: &[PointResult], histories: &Histories, points: &[&str]) -> Result<()> {
    let out = &a.out;
    let mut md = format!(
        "# Fatigue assessment (2D equivalent beam)\n\nBridge: the Pontelagoscuro side span as its 2D equivalent beam (59.40 m, 10 modes); \
         traffic: {} ({} trains a day); vehicles: {:?}; rainflow residue: {:?}; service life {} years, {} years past.\n\n\
         | point | curve | damage {} y | damage {} y | remaining life (years) |\n|---|---|---|---|---|\n",
        mix.name,
        mix.per_day(),
        a.model,
        a.residue,
        a.service_years,
        a.past_years,
        a.service_years,
        a.past_years
    );
    for r in results {
        md += &format!("| {} | {} | {:.4e} | {:.4e} | {:.4e} |\n", r.point, r.curve, r.life.service, r.life.past, r.life.remaining_years);
    }
    md += "\nDamage per passage:\n\n| point | curve |";
    for (t, _) in &mix.trains {
        md += &format!(" {t} |");
    }
    md += "\n|---|---|";
    md += &"---|".repeat(mix.trains.len());
    md += "\n";
    for r in results {
        md += &format!("| {} | {} |", r.point, r.curve);
        for (_, d) in &r.per_passage {
            md += &format!(" {d:.3e} |");
        }
        md += "\n";
    }
    md += "\nStress histories: `stress_<point>.svg`; every history in `stresses.json`.\n";
    for (p, name) in points.iter().enumerate() {
        let series: Vec<Series> = histories.iter().map(|(t, time, sig)| Series { label: t, x: time, y: &sig[p] }).collect();
        let plot = svg(&format!("stress at the {name}"), "time (s)", "MPa", &series);
        write_atomic(&out.join(format!("stress_{}.svg", name.replace(' ', "_"))), plot.as_bytes())?;
    }
    let hist: Vec<serde_json::Value> = histories
        .iter()
        .map(|(t, time, sig)| serde_json::json!({ "train": t, "time": time, "stress_mpa": points.iter().zip(sig).map(|(p, s)| (p.to_string(), s.clone())).collect::<std::collections::BTreeMap<_, _>>() }))
        .collect();
    write_atomic(&out.join("stresses.json"), serde_json::to_string(&hist)?.as_bytes())?;
    write_atomic(
        &out.join("results.json"),
        serde_json::to_string_pretty(&serde_json::json!({ "mix": mix, "results": results }))?.as_bytes(),
    )?;
    write_atomic(&out.join("report.md"), md.as_bytes())?;
    println!("{md}");
    Ok(())
}
