//! # vbi-assess: the fatigue assessment as a library
//!
//! How much fatigue life a steel railway bridge has left under a traffic mix, in stages, each a
//! function with typed inputs and results:
//!
//! 1. **the bridge** ([`bridge`]): the modal model the bridge FMU is driven by, and how stresses
//!    come out of a passage (the 3D frame's stress modes with the static correction, or the 2D
//!    equivalent beam's chord stresses);
//! 2. **passages** ([`passage`]): one train crossing, co-simulated by the master with the bridge
//!    FMU and the train's vehicle FMU — independent work items, each a function of its inputs
//!    only, cached by them ([`cache`], a documented, versioned, verified format);
//! 3. **stress histories** at every check point ([`bridge::Bridge::stresses`]);
//! 4. **cycles, damage, life** ([`damage`]): rainflow, Miner's rule on each S-N curve (EN 1993-1-9
//!    category, the riveted stress-ratio curve), the mix, the years;
//! 5. **the direct FE check** of the 3D stresses at every damaging point, and the direct run
//!    where the modal chain is more than 1 % off ([`check`]);
//! 6. **the bounds** ([`bounds`]: the frame's `bound` lines, each assessed in full);
//! 7. **the sensitivity** ([`sensitivity`]): every parameter the evidence leaves open (by its
//!    posterior), the S-N scatter, the load level, the bounds — ranked, per member;
//! 8. **the Monte Carlo** ([`monte_carlo`]) over traffic, speeds (on a grid of passages,
//!    [`speeds`]) and the model's open parameters: P5/P50/P95 of damage and remaining life, and
//!    the remaining life conditioned on the service record;
//! 9. **the report** ([`report`]): Markdown, HTML with the plots inline, JSON and CSV, with the
//!    seed's Table 10.1 beside ours and explained ([`seed_table`]).
//!
//! [`assess`] runs stages 1–5 and 8 (the model as given), passages in parallel (rayon);
//! [`assess_all`] runs it beside the bounds, then the sensitivity, then the Monte Carlo with the
//! model's parameters drawn. Nothing here speaks FMI: the FMUs are
//! built by `vbi-pack` and run by `vbi-cosim`'s master, like any importer would run them.
#![deny(missing_docs)]

pub mod abcd;
pub mod bounds;
pub mod bridge;
pub mod cache;
pub mod calibration;
pub mod check;
pub mod damage;
pub mod error;
mod figures;
mod inputs;
pub mod layout;
pub mod monte_carlo;
mod numbers;
pub mod passage;
pub mod report;
pub mod seed_table;
pub mod sensitivity;
mod sensitivity_report;
pub mod speeds;

pub use bridge::{Bridge, BridgeInput, ModeSet, StressChain};
pub use cache::PassageCache;
pub use check::DirectCheck;
pub use damage::{PointResult, StressHistories, Years};
pub use error::{AssessError, Result};
pub use passage::{Passage, PassageSpec};
pub use vbi_fatigue::sn::{Consequence, Method};

use std::path::Path;
use vbi_core::train::Train;
use vbi_core::vehicle::{Suspensions, VehicleModelKind};
use vbi_fatigue::damage::TrafficMix;
use vbi_fatigue::rainflow::Residue;
use vbi_fatigue::sn::{Ec3, Factors, MeanStress, Riveted, SnCurve};

/// The code's rules of an assessment (EN 1993-1-9), each named in the report with its clause.
/// [`Default`]: the rules on (the bridge is riveted), γ_Mf of a damage-tolerant assessment with
/// low consequence (1.00) and γ_Ff = 1.0; [`CodeRules::seed`] reproduces the seed's chapter 9.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CodeRules {
    /// §7.2.1(1): the compressive part of a range counts at 60 % on the EN 1993-1-9 curve
    /// (non-welded details; `vbi_fatigue::sn::MeanStress`).
    pub compression_60: bool,
    /// Each cycle's stresses include the point's dead-load stress ([`Bridge::dead_stresses`]): in
    /// the riveted curve's R and in the §7.2.1 rule (the ranges do not change).
    pub dead_load: bool,
    /// Table 3.1: the assessment method.
    pub method: Method,
    /// Table 3.1: the consequence of failure.
    pub consequence: Consequence,
    /// γ_Ff on the stress ranges (§3(6): 1.0 recommended).
    pub gamma_ff: f64,
    /// Net section at the rivet holes: every stress (the trains' and the dead load's) × A_gross /
    /// A_net (≥ 1; 1: the gross section, as the seed). An option: the hole pattern of each member
    /// is not known, so the ratio is the user's.
    pub net_section: f64,
    /// The riveted curve's cut-off not below [`vbi_fatigue::sn::THRESHOLD_FLOOR`] of its R = 0
    /// value (the crack-growth threshold at high R, BS 7910; off: the seed's f(R) all the way).
    pub riveted_floor: bool,
}

impl Default for CodeRules {
    fn default() -> Self {
        Self {
            compression_60: true,
            dead_load: true,
            method: Method::DamageTolerant,
            consequence: Consequence::Low,
            gamma_ff: 1.0,
            net_section: 1.0,
            riveted_floor: true,
        }
    }
}

impl CodeRules {
    /// The seed's chapter 9: full ranges, trains' stresses only, γ = 1.0, its riveted curve as
    /// published.
    pub fn seed() -> Self {
        Self { compression_60: false, dead_load: false, riveted_floor: false, ..Self::default() }
    }

    /// The partial factors.
    pub fn factors(&self) -> Factors {
        Factors { gamma_ff: self.gamma_ff, gamma_mf: vbi_fatigue::sn::gamma_mf(self.method, self.consequence) }
    }
}

/// The options of an assessment (the command line's defaults in [`Default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Vehicle model of every train.
    pub model: VehicleModelKind,
    /// EN 1993-1-9 detail category (MPa).
    pub category: f64,
    /// Residue of the rainflow count.
    pub residue: Residue,
    /// Service life and years so far.
    pub years: Years,
    /// Communication step (s).
    pub step: f64,
    /// The most communication steps of one passage.
    pub max_steps: u64,
    /// Run the direct FE check of the 3D stresses.
    pub direct_check: bool,
    /// The code's rules.
    pub rules: CodeRules,
    /// The traffic Monte Carlo; none: the deterministic assessment only.
    pub monte_carlo: Option<monte_carlo::McOptions>,
    /// The sensitivity (3D, [`assess_all`]); none: not run.
    pub sensitivity: Option<sensitivity::SensOptions>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            model: VehicleModelKind::ThreeDof,
            category: 71.0,
            residue: Residue::Half,
            years: Years { service: 100.0, past: 65.0 },
            step: 1e-3,
            max_steps: vbi_cosim::run::DEFAULT_MAX_STEPS,
            direct_check: true,
            rules: CodeRules::default(),
            monte_carlo: Some(monte_carlo::McOptions::default()),
            sensitivity: Some(sensitivity::SensOptions::default()),
        }
    }
}

impl Options {
    /// Refuse what cannot be assessed, before anything runs.
    pub fn check(&self) -> Result<()> {
        for (option, v) in [("--service-years", self.years.service), ("--past-years", self.years.past)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(AssessError::Option { option, value: v.to_string(), reason: "must be a finite number of years >= 0" });
            }
        }
        if !(self.step.is_finite() && self.step > 0.0 && self.step <= 0.1) {
            return Err(AssessError::Option {
                option: "--step",
                value: self.step.to_string(),
                reason: "must be a time step in (0, 0.1] s",
            });
        }
        if !(self.rules.gamma_ff.is_finite() && self.rules.gamma_ff >= 1.0 && self.rules.gamma_ff <= 2.0) {
            return Err(AssessError::Option {
                option: "--gamma-ff",
                value: self.rules.gamma_ff.to_string(),
                reason: "must be a partial factor in [1, 2]",
            });
        }
        if !(self.rules.net_section.is_finite() && (1.0..=2.0).contains(&self.rules.net_section)) {
            return Err(AssessError::Option {
                option: "--net-section",
                value: self.rules.net_section.to_string(),
                reason: "must be a ratio A_gross/A_net in [1, 2]",
            });
        }
        if let Some(mc) = &self.monte_carlo {
            mc.check()?;
        }
        if let Some(so) = &self.sensitivity {
            so.check()?;
        }
        self.ec3()?;
        Ok(())
    }

    /// The EN 1993-1-9 curve of the category, with the rules' factors and mean-stress rule.
    pub fn ec3(&self) -> Result<Ec3> {
        let rule = if self.rules.compression_60 { MeanStress::NonWelded60 } else { MeanStress::FullRange };
        Ok(Ec3::category(self.category, self.rules.factors())?.with_mean_stress(rule))
    }

    /// The riveted stress-ratio curve with the rules' factors.
    pub fn riveted(&self) -> Result<Riveted> {
        let d = Riveted::default();
        let floor = if self.rules.riveted_floor { vbi_fatigue::sn::THRESHOLD_FLOOR } else { 0.0 };
        Ok(Riveted::new(d.delta_c0, d.n_cutoff, self.rules.factors())?.with_threshold_floor(floor)?)
    }
}

/// Told what the assessment is doing (a progress display, warnings).
pub trait Observer: Sync {
    /// A passage is done (computed or read from the cache).
    fn passage_done(&self) {}
    /// Something the user should know that does not stop the run (a cache record recomputed).
    fn warning(&self, _message: &str) {}
}

/// An observer that ignores everything.
impl Observer for () {}

/// Where an assessment writes what it builds, and what it reuses.
pub struct Workspace<'a> {
    /// The FMUs (the bridge's and each train's).
    pub fmu_dir: &'a Path,
    /// The passage cache, if any.
    pub cache: Option<&'a PassageCache>,
}

/// The outcome of [`assess`].
pub struct Assessment {
    /// The bridge's title.
    pub title: String,
    /// The mix.
    pub mix: TrafficMix,
    /// The options.
    pub options: Options,
    /// The check points: (point, member).
    pub points: Vec<(String, String)>,
    /// Every passage's stress histories, in the mix's order (the direct run's at the points where
    /// the direct FE check put it in place of the modal chain's).
    pub histories: Vec<StressHistories>,
    /// Every point's dead-load stress (MPa; zeros when the rules leave it out).
    pub dead: Vec<f64>,
    /// Every point's result on each curve (EN 1993-1-9, then riveted).
    pub results: Vec<PointResult>,
    /// The assessment under each bound of the frame ([`bounds::run`]; empty unless run).
    pub bounds: Vec<bounds::BoundResult>,
    /// The traffic Monte Carlo's band per member and curve (empty when not asked for).
    pub bands: Vec<monte_carlo::MemberBand>,
    /// The direct FE check (3D, when asked for).
    pub check: Option<DirectCheck>,
    /// The sensitivity (3D, [`assess_all`], when asked for).
    pub sensitivity: Option<sensitivity::Sensitivity>,
    /// The Monte Carlo's speed grid (when it draws speeds).
    pub speeds: Option<speeds::SpeedGrid>,
    /// Where the members, points and sensors are.
    pub layout: layout::Layout,
    /// The frame's fit to the evidence's modes ([`assess_all`] with evidence holding modes).
    pub calibration: Option<calibration::Calibration>,
    /// Wall time of each stage (what, seconds).
    pub timing: Vec<(String, f64)>,
}

/// A traffic mix by name — `standard` (EN 1991-2 Table D.1), `heavy` (Table D.2), `abcd` (the
/// seed's trains A–D) — or from a mix file (`vbi-mix,1`), every train of it checked against the
/// catalogue and an unknown one named on its line.
pub fn mix(name_or_file: &str) -> Result<TrafficMix> {
    Ok(match name_or_file {
        "standard" => TrafficMix::standard(),
        "heavy" => TrafficMix::heavy(),
        "abcd" => TrafficMix::seed_abcd(),
        path => {
            let p = Path::new(path);
            if !p.exists() {
                return Err(AssessError::Option { option: "--mix", value: path.into(), reason: "not standard, heavy, abcd or a mix file" });
            }
            let text = vbi_io::read_text(p, vbi_io::MAX_TEXT_BYTES)?;
            TrafficMix::parse_with(&text, path, |t| Train::catalogue(t).map(|_| ()).map_err(|e| e.to_string()))?
        }
    })
}

/// The trains of a mix, every one checked against the catalogue.
pub fn trains(mix: &TrafficMix) -> Result<Vec<Train>> {
    mix.trains
        .iter()
        .map(|(t, _)| Train::catalogue(t).map_err(|source| AssessError::UnknownTrain { mix: mix.name.clone(), cause: Box::new(source) }))
        .collect()
}

/// Run every stage (see crate docs) on a bridge already built ([`Bridge::new`]).
pub fn assess(
    bridge: &Bridge,
    mix: &TrafficMix,
    vehicles: &Suspensions,
    opt: &Options,
    ws: &Workspace,
    observer: &dyn Observer,
) -> Result<Assessment> {
    assess_stages(bridge, mix, vehicles, opt, ws, observer, true)
}

/// [`assess`], the Monte Carlo run only when `run_mc` (its speed grid built whenever the options
/// ask for one).
fn assess_stages(
    bridge: &Bridge,
    mix: &TrafficMix,
    vehicles: &Suspensions,
    opt: &Options,
    ws: &Workspace,
    observer: &dyn Observer,
    run_mc: bool,
) -> Result<Assessment> {
    opt.check()?;
    let trains = trains(mix)?;
    let (ec3, riveted) = (opt.ec3()?, opt.riveted()?);
    let curves: [&dyn SnCurve; 2] = [&ec3, &riveted];
    let mut timing = Vec::new();
    let clock = std::time::Instant::now();
    let mut lap = |what: &str| timing.push((what.to_string(), clock.elapsed().as_secs_f64()));
    let bridge_fmu = write_bridge_fmu(bridge, ws)?;
    lap("bridge FMU");
    let specs = passage_specs(mix, trains, vehicles, opt);
    let passages = run_passages(bridge, &bridge_fmu, &specs, ws, observer)?;
    lap("passages (co-simulation or cache)");
    let mut histories = stress_histories(bridge, &specs, &passages)?;
    lap("stress recovery");
    let (points, dead) = (bridge.points(), if opt.rules.dead_load { bridge.dead_stresses()? } else { vec![] });
    let dead = if dead.is_empty() { vec![0.0; points.len()] } else { dead };
    let mut results = damage::damage(&points, &dead, &histories, &curves, mix, opt.residue, opt.years)?;
    lap("rainflow and damage");
    let check = match &bridge.chain {
        StressChain::Frame { frame, stress, a0, a1, .. } if opt.direct_check => {
            let chain = check::FrameChain { frame, stress, rayleigh: (*a0, *a1) };
            let c = check::direct_check(&chain, &passages, &mut histories, &results, curves.len())?;
            if c.substituted().next().is_some() {
                results = damage::damage(&points, &dead, &histories, &curves, mix, opt.residue, opt.years)?;
            }
            Some(c)
        }
        _ => None,
    };
    lap("direct FE check (every passage)");
    let net = opt.rules.net_section;
    // the stresses on the net section at the rivet holes (after the check, which compares the
    // chains' own stresses)
    let dead: Vec<f64> = dead.iter().map(|d| d * net).collect();
    if net != 1.0 {
        histories.iter_mut().flat_map(|h| h.stress.iter_mut()).flatten().for_each(|s| *s *= net);
        results = damage::damage(&points, &dead, &histories, &curves, mix, opt.residue, opt.years)?;
    }
    let speeds = match &opt.monte_carlo {
        Some(mc) if mc.speed_cov > 0.0 => {
            let residue = opt.residue;
            let (bridge_fmu, specs, passages, points, dead, curves) = (&bridge_fmu, &specs, &passages, &points, &dead, &curves);
            let g = speeds::GridInput { bridge, bridge_fmu, specs, passages, points, dead, net, curves, mix, residue };
            let grid = speeds::build(&g, mc.speed_cov, mc.speed_verify, ws, observer)?;
            lap("speed grid (passages and their check)");
            Some(grid)
        }
        _ => None,
    };
    let bands = if run_mc { traffic_bands(opt, &points, &dead, &histories, &curves, mix, speeds.as_ref())? } else { vec![] };
    (run_mc && opt.monte_carlo.is_some()).then(|| lap("traffic Monte Carlo"));
    let (title, mix, options, bounds) = (bridge.title.clone(), mix.clone(), opt.clone(), vec![]);
    let (layout, sensitivity, calibration) = (layout::Layout::of(&bridge.chain), None, None);
    Ok(Assessment {
        title,
        mix,
        options,
        points,
        histories,
        dead,
        results,
        bounds,
        bands,
        check,
        sensitivity,
        speeds,
        layout,
        calibration,
        timing,
    })
}

/// The bridge FMU of the assessment, in the workspace's FMU directory.
fn write_bridge_fmu(bridge: &Bridge, ws: &Workspace) -> Result<std::path::PathBuf> {
    std::fs::create_dir_all(ws.fmu_dir).map_err(|cause| AssessError::Directory { path: ws.fmu_dir.to_path_buf(), cause })?;
    let bridge_fmu = ws.fmu_dir.join("bridge.fmu");
    vbi_pack::bridge_fmu(&bridge_fmu, &bridge.modal, "pontelagoscuro", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
    vbi_report::record_output(&bridge_fmu);
    Ok(bridge_fmu)
}

/// The whole assessment of a bridge and its bounds ([`bounds::bridges`]): [`assess`] and
/// [`bounds::run`] side by side, then the sensitivity ([`sensitivity`], for a frame, when the
/// options ask for it) with the posterior of the frame's parameters from `evidence` (none: their
/// priors).
#[allow(clippy::too_many_arguments)]
pub fn assess_all(
    bridge: &Bridge,
    bound_bridges: &[bounds::BoundBridge],
    evidence: Option<&vbi_update::evidence::Evidence>,
    mix: &TrafficMix,
    vehicles: &Suspensions,
    opt: &Options,
    ws: &Workspace,
    observer: &dyn Observer,
) -> Result<Assessment> {
    let clock = std::time::Instant::now();
    // with a sensitivity, the Monte Carlo waits for it (it draws the model's open parameters)
    let sensitive = opt.sensitivity.is_some() && matches!(bridge.chain, StressChain::Frame { .. });

    let (a, b) = rayon::join(
        || assess_stages(bridge, mix, vehicles, opt, ws, observer, !sensitive),
        || bounds::run(bound_bridges, mix, vehicles, opt, ws, observer),
    );
    let (mut a, b) = (a?, b?);
    a.bounds = b;
    if !bound_bridges.is_empty() {
        a.timing.push(("the bounds, beyond the stages above (run beside them)".into(), clock.elapsed().as_secs_f64()));
    }
    if let (Some(so), StressChain::Frame { frame, stress, .. }) = (&opt.sensitivity, &bridge.chain) {
        let t0 = std::time::Instant::now();
        let (ec3, riveted) = (opt.ec3()?, opt.riveted()?);
        let curves: [&dyn SnCurve; 2] = [&ec3, &riveted];
        let trains = trains(mix)?;
        let input = sensitivity::SensInput {
            trains: &trains,
            spec: &frame.model,
            stress,
            evidence,
            histories: &a.histories,
            points: &a.points,
            dead: &a.dead,
            dead_load: opt.rules.dead_load,
            net_section: opt.rules.net_section,
            curves: &curves,
            mix,
            residue: opt.residue,
            years: opt.years,
            bounds: &a.bounds,
        };
        let sens = sensitivity::run(&input, so)?;
        let last = a.timing.last().map_or(0.0, |t| t.1);
        a.timing.push(("sensitivity".into(), last + t0.elapsed().as_secs_f64()));
        if let Some(mc) = &opt.monte_carlo {
            let t0 = std::time::Instant::now();
            let input = monte_carlo::McInput {
                points: &a.points,
                dead: &a.dead,
                histories: &a.histories,
                curves: &curves,
                mix,
                residue: opt.residue,
                years: opt.years,
                model: sens.model.as_ref(),
                speeds: a.speeds.as_ref(),
            };
            a.bands = monte_carlo::run(&input, mc)?;
            let last = a.timing.last().map_or(0.0, |t| t.1);
            a.timing.push(("traffic and model Monte Carlo".into(), last + t0.elapsed().as_secs_f64()));
        }
        a.sensitivity = Some(sens);
    }
    if let (Some(ev), StressChain::Frame { frame, modes, .. }) = (evidence, &bridge.chain) {
        a.calibration = calibration::of(frame, modes, ev)?;
    }
    a.options = opt.clone();
    Ok(a)
}

/// The passages of a mix at the catalogue speeds.
fn passage_specs(mix: &TrafficMix, trains: Vec<Train>, vehicles: &Suspensions, opt: &Options) -> Vec<PassageSpec> {
    mix.trains
        .iter()
        .zip(trains)
        .map(|((name, _), train)| PassageSpec {
            name: name.clone(),
            train,
            model: opt.model,
            vehicles: *vehicles,
            step: opt.step,
            max_steps: opt.max_steps,
            speed_factor: 1.0,
        })
        .collect()
}

/// Stage 3 for every passage, in parallel.
fn stress_histories(bridge: &Bridge, specs: &[PassageSpec], passages: &[Passage]) -> Result<Vec<StressHistories>> {
    use rayon::prelude::*;
    specs
        .par_iter()
        .zip(passages)
        .map(|(s, p)| Ok(StressHistories { train: s.name.clone(), time: p.t.clone(), stress: bridge.stresses(p)? }))
        .collect()
}

/// The traffic Monte Carlo of [`assess`] (the model as given), when the options ask for it.
fn traffic_bands(
    opt: &Options,
    points: &[(String, String)],
    dead: &[f64],
    histories: &[StressHistories],
    curves: &[&dyn SnCurve],
    mix: &TrafficMix,
    speeds: Option<&speeds::SpeedGrid>,
) -> Result<Vec<monte_carlo::MemberBand>> {
    let Some(mc) = &opt.monte_carlo else { return Ok(vec![]) };
    let input = monte_carlo::McInput { points, dead, histories, curves, mix, residue: opt.residue, years: opt.years, model: None, speeds };
    monte_carlo::run(&input, mc)
}

/// Every passage of `specs`, in parallel, from the cache where a record verifies (and into it
/// where one is computed).
pub fn run_passages(
    bridge: &Bridge,
    bridge_fmu: &Path,
    specs: &[PassageSpec],
    ws: &Workspace,
    observer: &dyn Observer,
) -> Result<Vec<Passage>> {
    use rayon::prelude::*;
    let (hash, n_modes) = (bridge.modal_hash(), bridge.modal.n_modes());
    specs
        .par_iter()
        .map(|s| {
            let key = ws.cache.map(|c| s.key(&hash, n_modes, c.build));
            if let (Some(c), Some(key)) = (ws.cache, &key) {
                match c.load(&s.name, key, n_modes, s.train.axles.len()) {
                    Ok(Some(p)) => {
                        observer.passage_done();
                        return Ok(p);
                    }
                    Ok(None) => {}
                    Err(why) => observer.warning(&format!("cached passage {}: {why}; recomputing it", c.file(&s.name, key).display())),
                }
            }
            let p = passage::simulate(bridge_fmu, n_modes, s, ws.fmu_dir)?;
            if let (Some(c), Some(key)) = (ws.cache, &key) {
                c.save(&s.name, key, &p)?;
            }
            observer.passage_done();
            Ok(p)
        })
        .collect()
}
