//! `vbi mono`: the core's monolithic reference solution of a train on the 59.4 m beam.
use anyhow::{Context, Result};
use std::path::PathBuf;
use vbi_core::solve::{monolithic, Crossing, FeBridge, ModalBridge};
use vbi_core::vehicle::{LinearVehicle, VehicleModelKind};
use vbi_fe::reference::{pontelagoscuro, PONTELAGOSCURO_MIDSPAN, PONTELAGOSCURO_SPAN};

/// Arguments of `vbi mono`.
#[derive(clap::Args)]
pub struct Args {
    /// Train (catalogue name or CSV file).
    #[arg(long, default_value = "ec1-1")]
    train: String,
    /// Vehicle model.
    #[arg(long, value_enum, default_value_t = VehicleModelKind::ThreeDof)]
    model: VehicleModelKind,
    /// Time step (s).
    #[arg(long, default_value_t = 0.001)]
    dt: f64,
    /// Modes (0 = real coordinates, 25 elements, Rayleigh 2 %).
    #[arg(long, default_value_t = 10)]
    modes: usize,
    /// Instead of a train: one sprung mass "ms,mw,k,c" (kg, kg, N/m, N·s/m), static load (ms+mw)·g.
    #[arg(long)]
    sprung: Option<String>,
    /// Speed (m/s), default the train's.
    #[arg(long)]
    speed: Option<f64>,
    /// Output CSV (default stdout).
    #[arg(short, long)]
    out: Option<PathBuf>,
}

fn sprung_mass(s: &str) -> Result<LinearVehicle> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--sprung '{s}': expected ms,mw,k,c"))?;
    anyhow::ensure!(
        v.len() == 4 && v.iter().all(|x| x.is_finite() && *x >= 0.0) && v[0] > 0.0,
        "--sprung '{s}': expected four non-negative numbers ms,mw,k,c with ms > 0"
    );
    Ok(LinearVehicle::single_sprung_mass(v[0], v[1], v[2], v[3]))
}

/// `vbi mono`.
pub fn main(a: Args) -> Result<()> {
    let t = vbi_pack::train_by_name_or_file(&a.train)?;
    let veh = match &a.sprung {
        None => a.model.model().build(&t, &Default::default())?,
        Some(s) => sprung_mass(s)?,
    };
    let v = a.speed.unwrap_or(t.speed);
    let last = veh.contacts.last().map(|c| c.offset).unwrap_or(0.0);
    let cr = Crossing::until_clear(v, 0.0, a.dt, PONTELAGOSCURO_SPAN, last, 3.0);
    let spec = pontelagoscuro();
    let r = if a.modes == 0 {
        let beam = spec.beam()?.assemble()?;
        let md = vbi_fe::eigen::modes(&beam.k, &beam.m, &[])?;
        let c =
            vbi_fe::damping::Rayleigh::from_pairs(md.omega[0], 0.02, *md.omega.last().context("modes")?, 0.02)?.matrix(&beam.m, &beam.k);
        monolithic(&FeBridge::new(beam, &c), &veh, &cr, PONTELAGOSCURO_MIDSPAN)?
    } else {
        let s = vbi_fe::spec::BeamSpec { modes: a.modes, ..spec };
        monolithic(&ModalBridge::new(s.modal()?), &veh, &cr, PONTELAGOSCURO_MIDSPAN)?
    };
    let mut csv = String::from("time,midspan.w,midspan.a,contact[1].Fz\n");
    for k in 0..r.time.len() {
        csv.push_str(&format!(
            "{:.6},{:.9e},{:.9e},{:.6e}\n",
            r.time[k],
            r.w_obs[k],
            r.a_obs[k],
            r.force[k].first().copied().unwrap_or(0.0)
        ));
    }
    match &a.out {
        Some(p) => vbi_report::write_atomic(p, csv.as_bytes())?,
        None => print!("{csv}"),
    }
    eprintln!("max midspan deflection {:.3} mm", r.max_w() * 1e3);
    Ok(())
}
