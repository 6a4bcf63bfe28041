//! `vbi-fmu`: writes bridge and vehicle FMUs.
use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use vbi_core::vehicle::VehicleModelKind;
use vbi_models::substep::DEFAULT_MAX_STEP;
use vbi_pack::*;

#[derive(Parser)]
#[command(name = "vbi-fmu", about = "Build FMI 2.0 co-simulation FMUs of bridges and trains")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// A bridge FMU: from a spec file (TOML: `[beam]` or `modal_file`), or the default Pontelagoscuro beam.
    Bridge {
        /// Bridge spec (TOML). Default: the 59.4 m Pontelagoscuro equivalent beam, 10 modes.
        #[arg(long)]
        spec: Option<PathBuf>,
        /// Output .fmu.
        #[arg(short, long, default_value = "bridge.fmu")]
        out: PathBuf,
        /// Contact channels (overrides the spec).
        #[arg(long)]
        channels: Option<usize>,
    },
    /// A vehicle FMU: a catalogue train (ec1-1..ec1-12, hslm-a1..a10, etr500y, train-a..train-d)
    /// or a train CSV file.
    Vehicle {
        /// Train name or file.
        #[arg(long, default_value = "ec1-1")]
        train: String,
        /// Vehicle model.
        #[arg(long, value_enum, default_value_t = VehicleModelKind::ThreeDof)]
        model: VehicleModelKind,
        /// Scale factor on all suspension stiffness and damping.
        #[arg(long, default_value_t = 1.0)]
        suspension_scale: f64,
        /// A rail profile the wheels follow (a `vbi-track,1` file: dipped joints, a dip, a random
        /// profile; docs/interface.md).
        #[arg(long)]
        irregularity: Option<PathBuf>,
        /// Vehicle data per kind (locomotive, car, wagon: masses, suspension stiffness and
        /// damping; TOML, `vbi_core::vehicle::Suspensions`); default: ETR500Y and a typical wagon.
        #[arg(long)]
        vehicles: Option<PathBuf>,
        /// Output .fmu.
        #[arg(short, long)]
        out: Option<PathBuf>,
    },
    /// Every EC1 fatigue train and the ETR500Y, for one vehicle model, into a directory.
    All {
        /// Output directory.
        #[arg(short, long, default_value = "fmus-out")]
        out: PathBuf,
        /// Vehicle model.
        #[arg(long, value_enum, default_value_t = VehicleModelKind::ThreeDof)]
        model: VehicleModelKind,
    },
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Bridge { spec, out, channels } => {
            let s = match spec {
                Some(p) => BridgeSpec::from_file(&p)?,
                None => BridgeSpec {
                    name: "pontelagoscuro_2d".into(),
                    channels: vbi_models::bridge::DEFAULT_CHANNELS,
                    max_step: DEFAULT_MAX_STEP,
                    beam: Some(vbi_fe::reference::pontelagoscuro()),
                    modal_file: None,
                },
            };
            let m = s.modal()?;
            bridge_fmu(&out, &m, &s.name, channels.unwrap_or(s.channels), s.max_step)?;
            println!("wrote {}", out.display());
        }
        Cmd::Vehicle { train, model, suspension_scale, irregularity, vehicles, out } => {
            let profile = match &irregularity {
                Some(p) => Some(vbi_io::read_text(p, vbi_io::MAX_TEXT_BYTES)?),
                None => None,
            };
            let t = train_by_name_or_file(&train)?;
            let name = format!("{}_{}", sanitize(&train), model.name().replace('-', "_"));
            let out = out.unwrap_or_else(|| PathBuf::from(format!("{name}.fmu")));
            let data = match &vehicles {
                Some(p) => Some(vbi_core::vehicle::Suspensions::load(p)?),
                None => None,
            };
            let file = irregularity.as_ref().map(|p| p.display().to_string()).unwrap_or_default();
            let o = vbi_pack::VehicleOptions {
                model,
                data: data.as_ref(),
                suspension_scale,
                max_step: DEFAULT_MAX_STEP,
                profile: profile.as_deref().map(|t| (t, file.as_str())),
            };
            vbi_pack::vehicle_fmu_with(&out, &t, &name, &o)?;
            println!("wrote {}", out.display());
        }
        Cmd::All { out, model } => {
            let mut names: Vec<String> = (1..=12).map(|i| format!("ec1-{i}")).collect();
            names.push("etr500y".into());
            for n in names {
                let t = train_by_name_or_file(&n)?;
                let name = format!("{}_{}", sanitize(&n), model.name().replace('-', "_"));
                let p = out.join(format!("{name}.fmu"));
                vehicle_fmu(&p, &t, &name, model, 1.0, DEFAULT_MAX_STEP)?;
                println!("wrote {}", p.display());
            }
        }
    }
    Ok(())
}

fn sanitize(s: &str) -> String {
    let base = std::path::Path::new(s).file_stem().map(|x| x.to_string_lossy().to_string()).unwrap_or_else(|| s.to_string());
    base.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect()
}
