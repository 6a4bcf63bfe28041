//! `vbi assess`: fatigue damage and remaining life under a traffic mix — the options parsed into
//! the library's inputs (`vbi_assess`, where the method is documented), its stages run, the
//! report written.
use anyhow::{bail, Result};
use std::path::PathBuf;
use vbi_assess::{Bridge, BridgeInput, Options, PassageCache, Workspace, Years};
use vbi_core::vehicle::VehicleModelKind;
use vbi_fatigue::rainflow::Residue;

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
    /// Bridge model: 3d (the reconstructed frame: stresses at its check members' fibre points) or
    /// 2d (the equivalent beam: the midspan chords).
    #[arg(long, default_value = "3d")]
    bridge: String,
    /// Frame description for --bridge 3d (default: the Pontelagoscuro side span reconstructed from the evidence).
    #[arg(long)]
    frame: Option<PathBuf>,
    /// Modes of the 3D bridge: every mode up to this frequency (Hz).
    #[arg(long, default_value_t = vbi_frame::stress::STRESS_CUTOFF_HZ)]
    cutoff_hz: f64,
    /// Modes of the 3D bridge as a count instead of a cut-off.
    #[arg(long)]
    modes: Option<usize>,
    /// The seed's chapter 9 rules instead of EN 1993-1-9's for riveted members: full stress ranges
    /// (no §7.2.1 60 % of compression), no dead load in the stresses, γ_Ff = γ_Mf = 1.0, the
    /// riveted curve's cut-off without its floor.
    #[arg(long)]
    seed_rules: bool,
    /// The riveted curve's cut-off follows f(R) to 0 as R → 1 (the seed's curve as published)
    /// instead of stopping at 63/170 of its R = 0 value (the crack-growth threshold at high R).
    #[arg(long)]
    no_riveted_floor: bool,
    /// EN 1993-1-9 Table 3.1 assessment method: damage-tolerant or safe-life.
    #[arg(long, default_value = "damage-tolerant")]
    method: String,
    /// EN 1993-1-9 Table 3.1 consequence of failure: low or high.
    #[arg(long, default_value = "low")]
    consequence: String,
    /// γ_Ff on the stress ranges (EN 1993-1-9 §3(6): 1.0).
    #[arg(long, default_value_t = 1.0)]
    gamma_ff: f64,
    /// Net section at the rivet holes: every stress × this A_gross/A_net (EN 1993-1-9 Table 8.1;
    /// 1 = the gross section, as the seed).
    #[arg(long, default_value_t = 1.0)]
    net_section: f64,
    /// Traffic histories drawn by the Monte Carlo (load level per train type, Poisson counts,
    /// growth): P5/P50/P95 of damage and remaining life, and the life given survival so far.
    #[arg(long, default_value_t = 2000)]
    draws: usize,
    /// Seed of the Monte Carlo (the same seed, the same numbers).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Yearly traffic growth over the past years (0.01 = 1 %: traffic t years ago was today's
    /// divided by 1.01^t).
    #[arg(long, default_value_t = 0.0)]
    growth: f64,
    /// Coefficient of variation of each train type's load level against the catalogue's (an
    /// assumption: 0.10).
    #[arg(long, default_value_t = 0.10)]
    load_cov: f64,
    /// Standard deviation of log10 N of the S-N test data about the curves (the sensitivity's
    /// S-N scatter and mean curve; DNV-RP-C203's 0.20).
    #[arg(long, default_value_t = vbi_fatigue::sn::LOG10_N_SD)]
    sn_sd: f64,
    /// The evidence the sensitivity takes the posterior of the frame's parameters from (a
    /// `vbi-evidence` file, docs/measured-data.md); default: the shipped Pontelagoscuro evidence
    /// for the shipped frame, none (the priors) for a --frame.
    #[arg(long)]
    evidence: Option<PathBuf>,
    /// Skip the sensitivity (3D).
    #[arg(long)]
    no_sensitivity: bool,
    /// Coefficient of variation of a train type's speed from passage to passage in the Monte Carlo
    /// (an assumption: 0.05; each train's passage is also run on a grid of speeds over 1 ± 2 cov
    /// of its catalogue speed; 0: the catalogue speeds).
    #[arg(long, default_value_t = 0.05)]
    speed_cov: f64,
    /// Verify the speed grid against passages at every STEP of the catalogue speed over the
    /// grid's span (e.g. 0.01: 4·cov/STEP more passages a train; off by default).
    #[arg(long, value_name = "STEP", default_value_t = 0.0)]
    verify_speed_grid: f64,
    /// Skip the bounds (the frame's `bound` lines: the assessment repeated with each).
    #[arg(long)]
    no_bounds: bool,
    /// Skip the traffic Monte Carlo.
    #[arg(long)]
    no_monte_carlo: bool,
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
    /// Also print report.html to report.pdf (A4) with a headless Chromium
    /// (`chromium-headless-shell`, `chromium`, … on the PATH, or VBI_CHROMIUM); refused before any
    /// work when there is none.
    #[arg(long)]
    pdf: bool,
}

/// A progress bar over the passages; warnings printed above it.
struct Progress(indicatif::ProgressBar);

impl vbi_assess::Observer for Progress {
    fn passage_done(&self) {
        self.0.inc(1);
    }
    fn warning(&self, message: &str) {
        self.0.suspend(|| eprintln!("warning: {message}"));
    }
}

/// The library's options from the command line, checked.
fn options(a: &Args) -> Result<Options> {
    let years = Years { service: a.service_years, past: a.past_years };
    let (model, step, max_steps, direct_check) = (a.model, a.step, a.max_steps, !a.no_direct_check);
    let method = vbi_fatigue::sn::Method::parse(&a.method)?;
    let consequence = vbi_fatigue::sn::Consequence::parse(&a.consequence)?;
    let base = if a.seed_rules { vbi_assess::CodeRules::seed() } else { vbi_assess::CodeRules::default() };
    let riveted_floor = base.riveted_floor && !a.no_riveted_floor;
    let rules = vbi_assess::CodeRules { method, consequence, gamma_ff: a.gamma_ff, net_section: a.net_section, riveted_floor, ..base };
    let mc = vbi_assess::monte_carlo::McOptions {
        draws: a.draws,
        seed: a.seed,
        growth: a.growth,
        load_cov: a.load_cov,
        speed_cov: a.speed_cov,
        speed_verify: a.verify_speed_grid,
    };
    let monte_carlo = (!a.no_monte_carlo).then_some(mc);
    let sensitivity = (!a.no_sensitivity).then_some(vbi_assess::sensitivity::SensOptions { sn_sd: a.sn_sd, load_cov: a.load_cov });
    let opt =
        Options { model, category: a.category, residue: a.residue, years, step, max_steps, direct_check, rules, monte_carlo, sensitivity };
    opt.check()?;
    Ok(opt)
}

/// The bridge to assess and, when its bounds are to be run, its frame and modes again.
type Bounded = Option<(vbi_frame::FrameSpec, vbi_assess::ModeSet)>;

fn bridge_input(a: &Args) -> Result<(BridgeInput, Bounded)> {
    Ok(match a.bridge.as_str() {
        "2d" => (BridgeInput::Beam, None),
        "3d" => {
            let model = match &a.frame {
                Some(p) => vbi_frame::FrameSpec::load(p)?,
                None => vbi_frame::model::pontelagoscuro_reconstructed(),
            };
            let modes = match a.modes {
                Some(n) => vbi_assess::ModeSet::Count(n),
                None => vbi_assess::ModeSet::Below { hz: a.cutoff_hz, max: vbi_frame::stress::STRESS_MAX_MODES },
            };
            let bounded = (!a.no_bounds && !model.bounds.is_empty()).then(|| (model.clone(), modes));
            (BridgeInput::Frame { model: Box::new(model), modes }, bounded)
        }
        o => bail!("--bridge {o}: expected 3d or 2d"),
    })
}

/// `vbi assess`.
pub fn main(a: Args) -> Result<()> {
    // every input is checked before anything is written (a refused run leaves no output)
    let mix = vbi_assess::mix(&a.mix)?;
    vbi_assess::trains(&mix)?;
    let opt = options(&a)?;
    if a.pdf && vbi_report::pdf::find_browser().is_none() {
        return Err(vbi_report::pdf::PdfError::NoBrowser.into());
    }
    let vehicles = match &a.vehicles {
        Some(p) => vbi_core::vehicle::Suspensions::load(p)?,
        None => vbi_core::vehicle::Suspensions::default(),
    };
    let evidence = match (&a.evidence, &a.frame) {
        (Some(p), _) => Some(vbi_update::evidence::Evidence::from_file(p)?),
        (None, None) if a.bridge == "3d" => Some(vbi_update::evidence::pontelagoscuro()),
        _ => None,
    };
    let clock = std::time::Instant::now();
    let (input, bounded) = bridge_input(&a)?;
    // the bridge and the bridges of its bounds are built together (each eigensolver is serial)
    let (bridge, bound_bridges) = rayon::join(
        || Bridge::new(input),
        || bounded.as_ref().map(|(model, modes)| vbi_assess::bounds::bridges(model, *modes)).transpose(),
    );
    let (bridge, bound_bridges) = (bridge?, bound_bridges?.unwrap_or_default());
    let what =
        if bound_bridges.is_empty() { "bridge model, modes, stress modes" } else { "bridge models (and the bounds'), modes, stress modes" };
    let mut stages = vec![(what.to_string(), clock.elapsed().as_secs_f64())];
    // the inputs hold: from here on the run owns its outputs (an earlier run's are removed)
    let t0 = std::time::Instant::now();
    vbi_report::claim_output_dir(&a.out)?;
    let cache_dir =
        if a.no_cache { None } else { Some(a.cache.clone().or_else(PassageCache::default_dir).unwrap_or_else(|| a.out.join("cache"))) };
    let cache = cache_dir.as_deref().map(PassageCache::open).transpose()?;
    stages.push(("outputs claimed, cache opened".into(), t0.elapsed().as_secs_f64()));
    let fmu_dir = a.out.join("fmus");
    let n_bounds = bound_bridges.len();
    // the model's passages (and its speed grid's: four more a train, eight when refined) and each bound's
    let grid = opt.monte_carlo.is_some_and(|m| m.speed_cov > 0.0) as usize * 8;
    let bar = indicatif::ProgressBar::new((mix.trains.len() * (1 + grid + n_bounds)) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} passages {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let progress = Progress(bar);
    let ws = Workspace { fmu_dir: &fmu_dir, cache: cache.as_ref() };
    let r = vbi_assess::assess_all(&bridge, &bound_bridges, evidence.as_ref(), &mix, &vehicles, &opt, &ws, &progress);
    progress.0.finish_and_clear();
    let r = r?;
    // the library's stages, from its cumulative clock
    let mut prev = 0.0;
    for (w, t) in &r.timing {
        stages.push((w.clone(), t - prev));
        prev = *t;
    }
    let t0 = std::time::Instant::now();
    let md = vbi_assess::report::write(&r, &a.out)?;
    stages.push(("report and plots".into(), t0.elapsed().as_secs_f64()));
    if a.pdf {
        let t0 = std::time::Instant::now();
        vbi_report::pdf::print(&a.out.join("report.html"), &a.out.join("report.pdf"))?;
        stages.push(("PDF".into(), t0.elapsed().as_secs_f64()));
    }
    println!("{md}");
    let parts: Vec<String> = stages.iter().map(|(w, s)| format!("{w} {s:.2} s")).collect();
    println!("timing: {} (total {:.2} s)", parts.join(", "), clock.elapsed().as_secs_f64());
    Ok(())
}
