//! The seed's chapter 7 study (§7.4 and §7.5) run through the FMUs and the master.
use anyhow::Result;
use std::path::{Path, PathBuf};
use vbi_core::vehicle::VehicleModelKind;
use vbi_cosim::run::{run, RunOptions, RunResult};
use vbi_cosim::scenario::{Record, Scenario, Time};
use vbi_fe::reference::{beam_34m, pontelagoscuro};
use vbi_pack::{bridge_fmu, train_by_name_or_file, vehicle_fmu, DEFAULT_CHANNELS, DEFAULT_MAX_STEP};
use vbi_report::charts::lines;

/// Which study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Study {
    /// §7.4/§7.5: moving loads against 3-DOF vehicle–bridge interaction.
    MlVsVbi,
}

/// Arguments of `vbi study`.
#[derive(clap::Args)]
pub struct Args {
    /// Which study.
    #[arg(value_enum, default_value_t = Study::MlVsVbi)]
    name: Study,
    /// Output directory.
    #[arg(short, long, default_value = "vbi-study")]
    out: PathBuf,
    /// Communication step (s); the seed used 0.02 s. FMUs sub-step at 1 ms internally.
    #[arg(long, default_value_t = 0.02)]
    dt: f64,
}

/// `vbi study`.
pub fn main(a: Args) -> Result<()> {
    match a.name {
        Study::MlVsVbi => {
            vbi_report::claim_output_dir(&a.out)?;
            let rows = run_study(&a.out, a.dt)?;
            let t = table(&rows);
            vbi_report::write_atomic(&a.out.join("table.md"), t.as_bytes())?;
            println!("{t}");
        }
    }
    Ok(())
}

/// One case of the study.
pub struct Case {
    /// Label.
    pub label: String,
    /// EC1 type.
    pub train: String,
    /// Speed (km/h), None = the train's.
    pub speed_kmh: Option<f64>,
    /// Bridge: 59.4 m (true) or the 34 m beam.
    pub long_bridge: bool,
    /// Suspension scale.
    pub scale: f64,
    /// Seed's values (ML, VBI) in mm, as far as the text gives them.
    pub seed_mm: (Option<f64>, Option<f64>),
}

/// The cases of §7.4 and §7.5.
pub fn cases() -> Vec<Case> {
    let c = |label: &str, ty: u32, v: Option<f64>, long: bool, scale: f64, ml: Option<f64>, vbi: Option<f64>| Case {
        label: label.into(),
        train: format!("ec1-{ty}"),
        speed_kmh: v,
        long_bridge: long,
        scale,
        seed_mm: (ml, vbi),
    };
    vec![
        c("type 1", 1, None, true, 1.0, Some(25.0), Some(27.0)),
        c("type 2", 2, None, true, 1.0, Some(17.0), Some(17.0)),
        c("type 3", 3, None, true, 1.0, Some(18.0), Some(18.0)),
        c("type 5", 5, None, true, 1.0, Some(48.0), Some(56.0)),
        c("type 7", 7, None, true, 1.0, Some(33.0), Some(35.0)),
        c("type 9", 9, None, true, 1.0, Some(14.0), Some(14.0)),
        c("type 10", 10, None, true, 1.0, Some(17.0), Some(17.0)),
        c("type 1, 34 m bridge", 1, None, false, 1.0, Some(12.0), Some(12.0)),
        c("type 5 at 90 km/h", 5, Some(90.0), true, 1.0, None, None),
        c("type 1 at 100 km/h", 1, Some(100.0), true, 1.0, None, None),
        c("type 5, doubled suspension", 5, None, true, 2.0, None, None),
    ]
}

/// Result row.
pub struct Row {
    /// Case label.
    pub label: String,
    /// Speed (km/h).
    pub speed_kmh: f64,
    /// Max midspan deflection, moving loads (mm).
    pub ml_mm: f64,
    /// Max midspan deflection, 3-DOF VBI (mm).
    pub vbi_mm: f64,
    /// Seed values.
    pub seed_mm: (Option<f64>, Option<f64>),
    /// Mean iterations per step (VBI run).
    pub iterations_mean: f64,
}

fn scenario(bridge: &Path, train: &Path, speed: f64, dt: f64) -> Scenario {
    let p = [("speed".to_string(), speed)].into_iter().collect();
    let time = Time { start: 0.0, step: dt, end: None, free_vibration: 2.0 };
    Scenario { record: Record { variables: vec!["bridge.midspan.w".into()] }, ..Scenario::bridge_and_train(bridge, train, p, time) }
}

/// Run the study; FMUs are built into `dir/fmus`.
pub fn run_study(dir: &Path, dt: f64) -> Result<Vec<Row>> {
    let fdir = dir.join("fmus");
    let long = fdir.join("bridge_59m.fmu");
    let short = fdir.join("bridge_34m.fmu");
    bridge_fmu(&long, &pontelagoscuro().modal()?, "pontelagoscuro_2d", DEFAULT_CHANNELS, DEFAULT_MAX_STEP)?;
    bridge_fmu(&short, &beam_34m().modal()?, "beam_34m", DEFAULT_CHANNELS, DEFAULT_MAX_STEP)?;
    let mut rows = Vec::new();
    for c in cases() {
        let t = train_by_name_or_file(&c.train)?;
        let speed = c.speed_kmh.map(|v| v / 3.6).unwrap_or(t.speed);
        let tag = c.label.replace([' ', ',', '/'], "_");
        let ml_path: PathBuf = fdir.join(format!("{tag}_ml.fmu"));
        let vbi_path: PathBuf = fdir.join(format!("{tag}_3dof.fmu"));
        vehicle_fmu(&ml_path, &t, &format!("{}_ml", c.train.replace('-', "_")), VehicleModelKind::MovingLoad, 1.0, DEFAULT_MAX_STEP)?;
        // the seed's rule for the suspension data (§7.3: the locomotive's for freight wagons too)
        let seed = vbi_core::vehicle::Suspensions::seed();
        let o = vbi_pack::VehicleOptions {
            model: VehicleModelKind::ThreeDof,
            data: Some(&seed),
            suspension_scale: c.scale,
            max_step: DEFAULT_MAX_STEP,
            profile: None,
        };
        vbi_pack::vehicle_fmu_with(&vbi_path, &t, &format!("{}_3dof", c.train.replace('-', "_")), &o)?;
        let bridge = if c.long_bridge { &long } else { &short };
        let ml: RunResult = run(&scenario(bridge, &ml_path, speed, dt), &RunOptions::default())?;
        let vbi: RunResult = run(&scenario(bridge, &vbi_path, speed, dt), &RunOptions::default())?;
        let wm = ml.column("bridge.midspan.w").unwrap_or_default();
        let wv = vbi.column("bridge.midspan.w").unwrap_or_default();
        let tm = ml.column("time").unwrap_or_default();
        let tv = vbi.column("time").unwrap_or_default();
        let mmax = wm.iter().copied().fold(f64::MIN, f64::max) * 1e3;
        let vmax = wv.iter().copied().fold(f64::MIN, f64::max) * 1e3;
        let to_mm = |v: &[f64]| v.iter().map(|x| x * 1e3).collect::<Vec<_>>();
        let (a, b) = (to_mm(&wm), to_mm(&wv));
        let plot = lines(
            &format!("Midspan displacement, {} ({:.0} km/h)", c.label, speed * 3.6),
            "time (s)",
            "mm (downward)",
            &[("moving loads", &tm, &a), ("3-DOF VBI", &tv, &b)],
        );
        vbi_report::write_atomic(&dir.join(format!("{tag}.svg")), plot.as_bytes())?;
        let im = vbi.iterations.iter().sum::<usize>() as f64 / vbi.iterations.len().max(1) as f64;
        eprintln!("{:<28} {:>6.0} km/h  ML {:>7.2} mm  VBI {:>7.2} mm  ({:.2} it/step)", c.label, speed * 3.6, mmax, vmax, im);
        rows.push(Row { label: c.label, speed_kmh: speed * 3.6, ml_mm: mmax, vbi_mm: vmax, seed_mm: c.seed_mm, iterations_mean: im });
    }
    Ok(rows)
}

/// Markdown table.
pub fn table(rows: &[Row]) -> String {
    let f = |x: Option<f64>| x.map(|v| format!("{v:.0}")).unwrap_or_else(|| "–".into());
    let mut s =
        String::from("| case | km/h | ML max (mm) | VBI max (mm) | seed ML | seed VBI | it/step |\n|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {:.0} | {:.2} | {:.2} | {} | {} | {:.2} |\n",
            r.label,
            r.speed_kmh,
            r.ml_mm,
            r.vbi_mm,
            f(r.seed_mm.0),
            f(r.seed_mm.1),
            r.iterations_mean
        ));
    }
    s
}
