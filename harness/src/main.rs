//! `vbi`: run co-simulation scenarios, the seed's chapter 7 study, and core utilities.
use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use vbi_harness::{default_scenario, logsink, run, scenario::Scenario, study};

#[derive(Parser)]
#[command(name = "vbi", version, about = "Vehicle–bridge interaction: FMI co-simulation of trains on bridges")]
struct Cli {
    /// Print FMU log messages.
    #[arg(long, global = true)]
    verbose: bool,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a scenario (TOML); without one, the built-in default (EC1 type 1, 3-DOF cars, 59.4 m beam).
    Run {
        /// Scenario file.
        scenario: Option<PathBuf>,
        /// Output directory.
        #[arg(short, long, default_value = "vbi-out")]
        out: PathBuf,
    },
    /// Write a scenario (default: the built-in one) as an SSP 1.0 package for other FMI tools
    /// (OMSimulator, libcosim, …): SystemStructure.ssd with components, connections, parameter
    /// values and the step, and the FMUs. The coupling scheme is not part of SSP.
    Ssp {
        /// Scenario file.
        scenario: Option<PathBuf>,
        /// The .ssp to write (must not exist).
        #[arg(short, long, default_value = "vbi.ssp")]
        out: PathBuf,
    },
    /// The seed's chapter 7 study: moving loads vs 3-DOF VBI (§7.4) and the §7.5 parameter cases.
    Study {
        /// Which study (ml-vs-vbi).
        #[arg(default_value = "ml-vs-vbi")]
        name: String,
        /// Output directory.
        #[arg(short, long, default_value = "vbi-study")]
        out: PathBuf,
        /// Communication step (s); the seed used 0.02 s. FMUs sub-step at 1 ms internally.
        #[arg(long, default_value_t = 0.02)]
        dt: f64,
    },
    /// Benchmark, side by side in one run: EC1 type 5 (96 axles, 3-DOF cars) on the 59.4 m beam
    /// (10 modes), dt = 1 ms, strong coupling: (1) the core's monolithic solver, (2) this master over
    /// the FMUs, (3) a Python Gauss–Seidel loop with rollback in fmpy (bench/gs_master.py).
    Bench {
        /// Simulate only the first WINDOW seconds in (3) (and time (1), (2) over it too); default: the
        /// full crossing for all three (the Python loop takes about a minute).
        #[arg(long)]
        window: Option<f64>,
        /// Python interpreter with fmpy and libcosimpy (default: .venv/bin/python, made by scripts/test.sh).
        #[arg(long, default_value = ".venv/bin/python")]
        python: PathBuf,
        /// Working directory for the FMUs and bench.json.
        #[arg(short, long, default_value = "vbi-bench")]
        out: PathBuf,
        /// Repetitions of the Rust timings (best of).
        #[arg(long, default_value_t = 3)]
        repeat: usize,
    },
    /// Natural frequencies of a uniform simply supported beam (core, no FMI).
    Modes {
        /// Span (m).
        #[arg(long, default_value_t = 59.4)]
        span: f64,
        /// EI (N·m²).
        #[arg(long, default_value_t = 2e11 * 1.3645)]
        ei: f64,
        /// Mass per length (kg/m).
        #[arg(long, default_value_t = 3790.81)]
        mass: f64,
        /// Elements.
        #[arg(long, default_value_t = 25)]
        elements: usize,
        /// How many to print.
        #[arg(long, default_value_t = 5)]
        modes: usize,
    },
    /// Monolithic reference solution (core, no FMI): a train on the 59.4 m beam, CSV to stdout or a file.
    Mono {
        /// Train (catalogue name or CSV file).
        #[arg(long, default_value = "ec1-1")]
        train: String,
        /// Vehicle model: moving-load | sprung-mass | 2dof | 3dof.
        #[arg(long, default_value = "3dof")]
        model: String,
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
    },
}

fn main() {
    let cli = Cli::parse();
    logsink::init(cli.verbose);
    if let Err(e) = real_main(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn real_main(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Run { scenario, out } => {
            let sc = match scenario {
                Some(p) => Scenario::from_file(&p)?,
                None => {
                    let fdir = out.join("fmus");
                    let mut sc = default_scenario(&fdir)?;
                    std::fs::create_dir_all(&out)?;
                    let toml_text = toml::to_string_pretty(&sc)?;
                    std::fs::write(
                        out.join("scenario.toml"),
                        format!(
                            "# the built-in default scenario (paths relative to this file's directory)\n{}",
                            toml_text.replace("path = \"", "path = \"fmus/")
                        ),
                    )?;
                    for f in &mut sc.fmu {
                        f.path = fdir.join(&f.path);
                    }
                    eprintln!(
                        "default scenario: EC1 type 1 (3-DOF cars) on the 59.4 m Pontelagoscuro equivalent beam; FMUs in {}",
                        fdir.display()
                    );
                    sc
                }
            };
            let r = run::run(&sc, &run::RunOptions { progress: true })?;
            run::write_outputs(&out, &sc, &r)?;
            let n = r.iterations.len().max(1) as f64;
            eprintln!(
                "{} steps in {:.2} s wall, {:.2} iterations/step (max {}); outputs in {}",
                r.steps,
                r.wall_s,
                r.iterations.iter().sum::<usize>() as f64 / n,
                r.iterations.iter().max().unwrap_or(&0),
                out.display()
            );
            for c in r.columns.iter().skip(1) {
                let col = r.column(c).unwrap_or_default();
                let mx = col.iter().copied().fold(f64::MIN, f64::max);
                let mn = col.iter().copied().fold(f64::MAX, f64::min);
                eprintln!("  {c:<28} min {mn:>12.5e}  max {mx:>12.5e}");
            }
        }
        Cmd::Ssp { scenario, out } => {
            anyhow::ensure!(!out.exists(), "{} already exists; remove it or choose another path (nothing was written)", out.display());
            let tmp = tempfile::tempdir()?;
            let sc = match scenario {
                Some(p) => Scenario::from_file(&p)?,
                None => {
                    let mut sc = default_scenario(tmp.path())?;
                    for f in &mut sc.fmu {
                        f.path = tmp.path().join(&f.path);
                    }
                    sc
                }
            };
            vbi_harness::ssp::write_ssp(&sc, &out)?;
            eprintln!("wrote {} ({} FMUs)", out.display(), sc.fmu.len());
        }
        Cmd::Study { name, out, dt } => {
            anyhow::ensure!(name == "ml-vs-vbi", "unknown study '{name}' (known: ml-vs-vbi)");
            std::fs::create_dir_all(&out)?;
            let rows = study::run_study(&out, dt)?;
            let t = study::table(&rows);
            std::fs::write(out.join("table.md"), &t)?;
            println!("{t}");
        }
        Cmd::Bench { window, python, out, repeat } => {
            let t = vbi_harness::bench::bench(&vbi_harness::bench::BenchOptions { window, python, out, repeat })?;
            println!("{t}");
        }
        Cmd::Modes { span, ei, mass, elements, modes } => {
            let b = vbi_core::beam::BeamModel::simply_supported(span, elements, ei, mass)?.assemble()?;
            let md = vbi_core::eigen::modes(&b.k, &b.m, &[])?;
            println!("mode,frequency_hz,closed_form_hz");
            for (j, f) in md.frequencies_hz().iter().take(modes).enumerate() {
                let jf = (j + 1) as f64;
                let exact = (jf * std::f64::consts::PI / span).powi(2) * (ei / mass).sqrt() / (2.0 * std::f64::consts::PI);
                println!("{},{f:.6},{exact:.6}", j + 1);
            }
        }
        Cmd::Mono { train, model, dt, modes, sprung, speed, out } => {
            use vbi_core::solve::*;
            let t = vbi_pack::train_by_name_or_file(&train)?;
            let veh = match sprung {
                None => vbi_core::vehicle::model_by_name(&model)?.build(&t, &Default::default())?,
                Some(s) => {
                    let v: Vec<f64> = s
                        .split(',')
                        .map(|x| x.trim().parse::<f64>())
                        .collect::<Result<_, _>>()
                        .with_context(|| format!("--sprung '{s}': expected ms,mw,k,c"))?;
                    anyhow::ensure!(
                        v.len() == 4 && v.iter().all(|x| x.is_finite() && *x >= 0.0) && v[0] > 0.0,
                        "--sprung '{s}': expected four non-negative numbers ms,mw,k,c with ms > 0"
                    );
                    vbi_core::vehicle::LinearVehicle::single_sprung_mass(v[0], v[1], v[2], v[3])
                }
            };
            let v = speed.unwrap_or(t.speed);
            let last = veh.contacts.last().map(|c| c.offset).unwrap_or(0.0);
            let cr = Crossing::until_clear(v, 0.0, dt, 59.4, last, 3.0);
            let spec = vbi_pack::BeamSpec::pontelagoscuro();
            let r = if modes == 0 {
                let beam = vbi_core::beam::BeamModel::simply_supported(59.4, 25, spec.ei, spec.mass_per_length)?.assemble()?;
                let md = vbi_core::eigen::modes(&beam.k, &beam.m, &[])?;
                let c = vbi_core::damping::Rayleigh::from_pairs(md.omega[0], 0.02, *md.omega.last().context("modes")?, 0.02)?
                    .matrix(&beam.m, &beam.k);
                monolithic(&FeBridge { beam, c }, &veh, &cr, 29.7)?
            } else {
                let s = vbi_pack::BeamSpec { modes, ..spec };
                monolithic(&ModalBridge::new(s.modal()?), &veh, &cr, 29.7)?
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
            match out {
                Some(p) => std::fs::write(&p, csv).with_context(|| format!("writing {}", p.display()))?,
                None => print!("{csv}"),
            }
            eprintln!("max midspan deflection {:.3} mm", r.max_w() * 1e3);
        }
    }
    Ok(())
}
