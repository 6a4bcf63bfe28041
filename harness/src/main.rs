//! `vbi`: run co-simulation scenarios, write them as SSP, the seed's chapter 7 study, the
//! benchmark, and core utilities. One module per subcommand (`cmd/`); the work is done by the
//! library crates (`vbi-cosim` runs the FMUs, `vbi-pack` builds them, `vbi-report` writes).
use anyhow::Result;
use clap::{Parser, Subcommand};

mod cmd;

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
    Run(cmd::run::Args),
    /// Write a scenario (default: the built-in one) as an SSP 1.0 package for other FMI tools
    /// (OMSimulator, libcosim, …): SystemStructure.ssd with components, connections, parameter
    /// values and the step, and the FMUs. The coupling scheme is not part of SSP.
    Ssp(cmd::ssp::Args),
    /// The seed's chapter 7 study: moving loads vs 3-DOF VBI (§7.4) and the §7.5 parameter cases.
    Study(cmd::study::Args),
    /// Benchmark, side by side in one run: EC1 type 5 (96 axles, 3-DOF cars) on the 59.4 m beam
    /// (10 modes), dt = 1 ms: (1) the core's monolithic solver, (2) this master over the FMUs,
    /// (3) a Python Gauss–Seidel loop with rollback in fmpy, (4) libcosim over the same FMUs,
    /// (5) the FMUs' per-step cost under a wobbling step size.
    Bench(cmd::bench::Args),
    /// Close the loop with measured modes: the residual of the declared model, the effects that
    /// explain it (fitted, ranked, with uncertainty; non-unique sets named), error before and after.
    Explain(cmd::explain::Args),
    /// Benchmark of the optimisers on a two-parameter model update: DE, DE-Q and scipy's
    /// differential_evolution on the same objective, evaluations to the same value, one run.
    BenchUpdate(cmd::bench_update::Args),
    /// Benchmark of the eigensolver: the frame's lowest modes (base and refined to ≥ 80 000 DOFs)
    /// by our shift-invert Lanczos and by scipy's eigsh on the same matrices, time and memory.
    BenchEigen(cmd::bench_eigen::Args),
    /// Benchmark of rainflow counting: 10⁷ samples by vbi-fatigue, PyPI rainflow and fatpack.
    BenchRainflow(cmd::bench_rainflow::Args),
    /// Benchmark of the Python package: a passage through the Rust library and through
    /// `vbi` in Python; with --ray, passages a second on a local Ray cluster of 1 and 2 workers.
    BenchPython(cmd::bench_python::Args),
    /// Evaluate the objective of `bench-update` for parameter vectors read from stdin (for scipy).
    #[command(hide = true)]
    Objective,
    /// Print the identity of the sources this binary was built from (`build/source_id.rs`; the
    /// tests refuse a stale binary with it).
    #[command(hide = true)]
    SourceId,
    /// The 3D frame model (default: the Pontelagoscuro side span): lowest modes (sparse Lanczos),
    /// classification, comparison with the measured modes, modal model and Matrix Market export.
    Frame(cmd::frame::Args),
    /// Natural frequencies of a uniform simply supported beam (FE, no FMI).
    Modes(cmd::modes::Args),
    /// Fatigue damage and remaining life under a traffic mix: co-simulated passages over the
    /// calibrated 3D frame (stresses at its check members) or the 2D equivalent beam (the midspan
    /// chords), rainflow, Miner on EN 1993-1-9 and the riveted curve, the report.
    Assess(cmd::assess::Args),
    /// The seed's analyses A–D (ch. 8): trains A–D over the calibrated 3D frame, midspan and car
    /// body response beside the seed's values, the step's effect, time against the 2D crossing.
    Abcd(cmd::abcd::Args),
    /// Rainflow-count stress histories (ASTM E1049-85; one CSV column per history).
    Rainflow(cmd::rainflow::Args),
    /// Monolithic reference solution (core, no FMI): a train on the 59.4 m beam, CSV to stdout or a file.
    Mono(cmd::mono::Args),
}

fn main() {
    let cli = Cli::parse();
    vbi_cosim::logsink::init(cli.verbose);
    let r: Result<()> = match cli.cmd {
        Cmd::Run(a) => cmd::run::main(a),
        Cmd::Ssp(a) => cmd::ssp::main(a),
        Cmd::Study(a) => cmd::study::main(a),
        Cmd::Bench(a) => cmd::bench::main(a),
        Cmd::Explain(a) => cmd::explain::main(a),
        Cmd::BenchUpdate(a) => cmd::bench_update::main(a),
        Cmd::BenchEigen(a) => cmd::bench_eigen::main(a),
        Cmd::BenchRainflow(a) => cmd::bench_rainflow::main(a),
        Cmd::BenchPython(a) => cmd::bench_python::main(a),
        Cmd::Objective => cmd::bench_update::serve(),
        Cmd::SourceId => {
            println!("{}", env!("VBI_SOURCE_ID"));
            Ok(())
        }
        Cmd::Modes(a) => cmd::modes::main(a),
        Cmd::Frame(a) => cmd::frame::main(a),
        Cmd::Mono(a) => cmd::mono::main(a),
        Cmd::Rainflow(a) => cmd::rainflow::main(a),
        Cmd::Assess(a) => cmd::assess::main(a),
        Cmd::Abcd(a) => cmd::abcd::main(a),
    };
    if let Err(e) = r {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
