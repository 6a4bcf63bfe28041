//! `vbi explain`: measured modes against a declared beam bridge → the effects that explain the
//! residual, with the error before and after (vbi-update does the work).
use anyhow::{ensure, Result};
use std::path::{Path, PathBuf};
use vbi_fe::spec::BeamSpec;
use vbi_report::charts::lines;
use vbi_report::write_atomic;
use vbi_update::explain::{explain_modes, FittedParam, Options, Report};
use vbi_update::measured::ModalData;

/// Arguments of `vbi explain`.
#[derive(clap::Args)]
pub struct Args {
    /// Measured data (docs/measured-data.md): one modal data file (`*.modes.csv`), or one or more
    /// passage records (their `*.toml` sidecars), or both (fitted in one run). Default: the
    /// shipped Pontelagoscuro measurements (with --modes 2, their vertical mode).
    measured: Vec<PathBuf>,
    /// The declared model: a TOML file with a `[beam]` table (docs/scenario.md); default: the
    /// seed's 59.4 m Pontelagoscuro equivalent beam.
    #[arg(short, long)]
    model: Option<PathBuf>,
    /// Use only these measured modes (1-based, comma separated), e.g. those a 2D model can
    /// represent.
    #[arg(long, value_delimiter = ',')]
    modes: Vec<usize>,
    /// Restrict the candidate effects to these (comma separated names; default: the library).
    #[arg(long, value_delimiter = ',')]
    effects: Vec<String>,
    /// Seed of the optimiser.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Output directory.
    #[arg(short, long, default_value = "vbi-explain")]
    out: PathBuf,
    /// Calibrate a 3D frame model (a `*.frame` file, or without a value the built-in
    /// Pontelagoscuro side span) against the measured modes: the seed's two-density update, then
    /// the loop (far support, track mass, bracing stiffness). The model needs the groups `lower`,
    /// `stringer`, `upper`, `bracing` and the measured sensors' names. Writes report.md,
    /// calibration.json and calibrated.frame. With passage records instead: explain them on the
    /// frame (without a value the shipped reconstructed Pontelagoscuro frame), channels at its
    /// nodes and members (docs/measured-data.md).
    #[arg(long, num_args = 0..=1, default_missing_value = "builtin")]
    frame: Option<String>,
    /// With --frame: reconstruct the frame from an evidence set (a `*.evidence` file, or without
    /// a value the built-in Pontelagoscuro evidence: the measured modes and what the seed publishes
    /// about its own model) by the frame's `vary` lines, in stages kept by BIC; reports
    /// identifiability and the held-out validation. Writes report.md, reconstruction.json and
    /// reconstructed.frame.
    #[arg(long, num_args = 0..=1, default_missing_value = "builtin")]
    evidence: Option<String>,
    /// With --evidence: fit every `vary` parameter at once with its prior (about 25 s on 2 cores)
    /// instead of the staged loop (the base parameters first, then the effects one at a time where
    /// the Birge-scaled BIC supports them; about 55 s).
    #[arg(long)]
    at_once: bool,
    /// Screen every effect by a global search of its bounds (differential evolution), also those
    /// whose model file declares a value to start from (a frame's `vary` lines); slower, for a
    /// truth far from the file's values.
    #[arg(long)]
    global: bool,
    /// With --frame and passage records: the most modes of the frame kept (none above the
    /// records' band).
    #[arg(long, default_value_t = vbi_update::frame_passage::DEFAULT_FRAME_MODES)]
    frame_modes: usize,
    /// With --frame and passage records: the frame's damping ratio at modes 1 and 10 (Rayleigh).
    #[arg(long, default_value_t = vbi_update::frame_passage::DEFAULT_FRAME_DAMPING)]
    frame_damping: f64,
}

#[derive(serde::Deserialize)]
struct ModelFile {
    beam: Option<BeamSpec>,
    modal_file: Option<PathBuf>,
}

/// The declared bridge of `-m`: a `[beam]`, or a modal model file (`modal_file`, relative to the
/// model file; passages only, `vbi_update::modal_file`).
enum Bridge {
    Beam(BeamSpec),
    Modes(PathBuf),
}

fn declared_bridge(path: Option<&Path>) -> Result<Bridge> {
    let Some(p) = path else { return Ok(Bridge::Beam(BeamSpec { modes: 10, ..vbi_fe::reference::pontelagoscuro() })) };
    let text = vbi_io::read_text(p, vbi_io::MAX_TEXT_BYTES)?;
    let m: ModelFile =
        vbi_io::parse_toml(&text).map_err(|(line, field, msg)| anyhow::anyhow!("{}:{line}: field '{field}': {msg}", p.display()))?;
    match (m.beam, m.modal_file) {
        (Some(b), None) => Ok(Bridge::Beam(b)),
        (None, Some(f)) => Ok(Bridge::Modes(if f.is_relative() { p.parent().unwrap_or(Path::new(".")).join(f) } else { f })),
        _ => anyhow::bail!("{}: field 'beam': the model needs exactly one of a [beam] table or modal_file", p.display()),
    }
}

fn declared(path: Option<&Path>) -> Result<BeamSpec> {
    match declared_bridge(path)? {
        Bridge::Beam(b) => Ok(b),
        Bridge::Modes(f) => anyhow::bail!(
            "{}: field 'modal_file': measured modes are explained on a [beam] (the effects change its FE model); a modal model file ({}) declares a bridge for passage records only",
            path.map(|p| p.display().to_string()).unwrap_or_default(),
            f.display()
        ),
    }
}

fn library(names: &[String]) -> Result<Vec<Box<dyn vbi_update::effects::Effect>>> {
    if names.is_empty() {
        return Ok(vbi_update::effects::library());
    }
    Ok(names.iter().map(|n| vbi_update::effects::by_name(n)).collect::<Result<_, _>>()?)
}

/// The passage records among the measured files, and the modal data file given with them.
fn passage_inputs(a: &Args) -> Result<(Vec<vbi_update::passage::Record>, Option<ModalData>)> {
    let is_sidecar = |p: &&PathBuf| p.extension().is_some_and(|e| e == "toml");
    let records = a.measured.iter().filter(is_sidecar).map(|p| vbi_update::passage::Record::from_file(p)).collect::<Result<Vec<_>, _>>()?;
    // measured modes given with the passages are fitted in the same run
    let others: Vec<&PathBuf> = a.measured.iter().filter(|p| !is_sidecar(p)).collect();
    ensure!(others.len() <= 1, "give at most one modal data file with the passage sidecars");
    let mut modes = others.first().map(|p| ModalData::from_file(p)).transpose()?;
    if let (Some(d), false) = (&modes, a.modes.is_empty()) {
        modes = Some(d.select_modes(&a.modes)?);
    }
    Ok((records, modes))
}

/// The declared bridge of passage records: `-m`'s beam or modal model file, or `--frame`'s frame.
enum PassageBridge {
    Beam(BeamSpec),
    Frame(Box<vbi_update::frame_passage::FramePassage>),
    Modes(Box<vbi_update::modal_file::ModalFile>),
}

impl PassageBridge {
    fn of(a: &Args, records: &[vbi_update::passage::Record], with_modes: bool) -> Result<Self> {
        if let Some(f) = passage_frame(a, records, with_modes)? {
            return Ok(Self::Frame(Box::new(f)));
        }
        Ok(match declared_bridge(a.model.as_deref())? {
            Bridge::Beam(b) => Self::Beam(b),
            Bridge::Modes(f) => {
                ensure!(!with_modes, "a modal model file declares a bridge for passages only: give the modal data with a [beam] model");
                Self::Modes(Box::new(vbi_update::modal_file::ModalFile::load(&f)?))
            }
        })
    }

    /// The report's line on what was declared.
    fn describe(&self) -> String {
        match self {
            Self::Beam(b) => format!(
                "Declared bridge: the 2D beam, span {} m, EI {:.4e} N·m², {:.1} kg/m, {} modes.\n\n",
                b.span, b.ei, b.mass_per_length, b.modes
            ),
            Self::Frame(f) => format!(
                "Declared bridge: the frame `{}`, at most {} modes (none above the records' band), Rayleigh damping {:.2} % at modes 1 and 10.\n\n",
                f.spec.file,
                f.modes,
                100.0 * f.damping
            ),
            Self::Modes(m) => format!("Declared bridge: the modal model file `{}` ({} modes).\n\n", m.file, m.modal.n_modes()),
        }
    }

    fn json(&self) -> Result<serde_json::Value> {
        Ok(match self {
            Self::Beam(b) => serde_json::to_value(b)?,
            Self::Frame(f) => serde_json::json!({ "frame": f.spec.file, "modes": f.modes, "damping": f.damping }),
            Self::Modes(m) => serde_json::json!({ "modal_file": m.file, "modes": m.modal.n_modes() }),
        })
    }

    fn explain(
        self,
        records: &[vbi_update::passage::Record],
        modes: Option<&ModalData>,
        lib: &[Box<dyn vbi_update::effects::Effect>],
        opt: &Options,
    ) -> vbi_update::Result<vbi_update::passage_loop::PassageReport> {
        use vbi_update::passage_loop as pl;
        match self {
            Self::Beam(b) => pl::explain_passages_with_modes(records, modes, &b, lib, opt),
            Self::Frame(f) => pl::explain_passages_on_frame(records, *f, lib, opt),
            Self::Modes(m) => pl::explain_passages_on_modal_file(records, *m, lib, opt),
        }
    }
}

/// The frame of `--frame` for passage records (`builtin`: the reconstructed Pontelagoscuro
/// frame), their channels placed on it; `None` without `--frame`.
fn passage_frame(
    a: &Args,
    records: &[vbi_update::passage::Record],
    with_modes: bool,
) -> Result<Option<vbi_update::frame_passage::FramePassage>> {
    let Some(f) = a.frame.as_deref() else { return Ok(None) };
    ensure!(!with_modes, "--frame with passages takes no modal data file (fit the modes with --frame --evidence)");
    ensure!(a.model.is_none(), "--frame and --model both declare the bridge: give one");
    let spec = if f == "builtin" { vbi_frame::model::pontelagoscuro_reconstructed() } else { vbi_frame::FrameSpec::load(Path::new(f))? };
    Ok(Some(vbi_update::frame_passage::FramePassage::new(spec, a.frame_modes, a.frame_damping, records)?))
}

/// What the loop is doing: a spinner on a terminal; without one (a log, CI), where the spinner
/// shows nothing, each stage as a line with the seconds since the start.
struct Progress {
    bar: indicatif::ProgressBar,
    tty: bool,
    started: std::time::Instant,
}

impl Progress {
    fn new() -> Self {
        let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
        Self { bar: indicatif::ProgressBar::new_spinner(), tty, started: std::time::Instant::now() }
    }
    fn say(&self, m: &str) {
        if self.tty {
            self.bar.set_message(m.to_string())
        } else {
            eprintln!("[{:.0} s] {m}", self.started.elapsed().as_secs_f64())
        }
    }
    fn finish_and_clear(&self) {
        self.bar.finish_and_clear()
    }
}

/// Passage records: align, fit, report.
fn passages(a: &Args) -> Result<()> {
    let (records, modes) = passage_inputs(a)?;
    let bridge = PassageBridge::of(a, &records, modes.is_some())?;
    let lib = library(&a.effects)?;
    let bar = Progress::new();
    let progress = |m: &str| bar.say(m);
    let opt = Options { progress: Some(&progress), seed: a.seed, global: a.global, ..Default::default() };
    let (line, declared_json) = (bridge.describe(), bridge.json()?);
    let r = bridge.explain(&records, modes.as_ref(), &lib, &opt);
    bar.finish_and_clear();
    let r = r?;
    let mut md = String::from("# vbi explain: passages\n\n");
    md += &line;
    for ((name, al), (_, fin)) in r.alignments.iter().zip(&r.alignments_final) {
        md += &format!("* {name}: speed {:.3} m/s, first axle at t = 0: {:.3} m (with the final model {:.3} m)\n", al.speed, al.x0, fin.x0);
    }
    md += &format!(
        "\nχ² {:.1} → {:.1} for ν = {} residuals. Residual fixed in wavelength across speeds: {}.\n\n",
        r.chi2_before, r.chi2_after, r.n_residuals, r.fixed_in_wavelength
    );
    if let Some(ts) = &r.track_scan {
        let line = |what: &str, f: &Option<vbi_update::track_scan::Found>| match f {
            Some(f) => format!(
                "* {what}: {}first at {:.2} m, {:.2} mm deep, explains {:.1} % of the declared χ²\n",
                f.spacing.map(|s| format!("every {s:.3} m, ")).unwrap_or_default(),
                f.first,
                1e3 * f.depth,
                100.0 * f.chi2_gain / ts.chi2
            ),
            None => format!("* {what}: none\n"),
        };
        md += &format!("Track scan of the declared residual ({} m grid over {:.1} m):\n\n", ts.grid, ts.stretch);
        md += &line("best single dip", &ts.dip);
        md += &line("best periodic joints", &ts.joints);
        md += "\n";
    }
    if !r.warnings.is_empty() {
        md += "## Warnings\n\n";
        for w in &r.warnings {
            md += &format!("* ⚠ {w}\n");
        }
        md += "\n";
    }
    md += &residual_table(&r);
    md += &mode_table(&r);
    md += &format!("\n## Adequacy\n\n{}.\n", r.adequacy.verdict);
    md += "\n## Effects found\n\n";
    if r.effects.is_empty() {
        md += "None.\n";
    }
    md += &effects_list(&r.effects, &r.unique, &r.questioned, &r.adequacy, " (not unique)");
    md += "\n## Steps\n\n";
    md += &steps_list(&r.steps);
    vbi_report::claim_output_dir(&a.out)?;
    residual_plots(&a.out, &r)?;
    write_atomic(
        &a.out.join("report.json"),
        serde_json::to_string_pretty(&serde_json::json!({ "declared_model": declared_json, "report": r }))?.as_bytes(),
    )?;
    write_atomic(&a.out.join("report.md"), md.as_bytes())?;
    println!("{md}");
    Ok(())
}

/// The measured modes fitted with the passages, declared and updated model.
fn mode_table(r: &vbi_update::passage_loop::PassageReport) -> String {
    match &r.mode_pairs {
        Some((before, after)) => format!("\nMeasured modes fitted with the passages:\n\n{}", pairs_table(before, after)),
        None => String::new(),
    }
}

/// Per measured mode: its frequency, the declared and the updated model's, their errors and MACs.
fn pairs_table(before: &[vbi_update::compare::Pair], after: &[vbi_update::compare::Pair]) -> String {
    let mut s = String::from(
        "| mode | measured (Hz) | declared (Hz) | error | MAC | updated (Hz) | error | MAC |\n|---|---|---|---|---|---|---|---|\n",
    );
    for (p0, p1) in before.iter().zip(after) {
        s += &format!(
            "| {} | {:.3} | {:.3} | {:+.2} % | {:.3} | {:.3} | {:+.2} % | {:.3} |\n",
            p0.measured + 1,
            p0.f_measured,
            p0.f_model,
            100.0 * p0.f_error,
            p0.mac,
            p1.f_model,
            100.0 * p1.f_error,
            p1.mac
        );
    }
    s
}

/// Per record and channel: the noise, where it came from, the RMS residuals before and after (in
/// % of the channel's range and in units of its noise).
fn residual_table(r: &vbi_update::passage_loop::PassageReport) -> String {
    let mut md = String::new();
    md += "| record | channel | noise σ (SI) | noise from | RMS residual, declared | updated | in units of σ: declared → updated |\n\
           |---|---|---|---|---|---|---|\n";
    for ((b, f), n) in r.rms_before.iter().zip(&r.rms_after).zip(&r.noise) {
        let pct = |v: f64| if n.range > 0.0 { format!(" ({:.2} % of range)", 100.0 * v / n.range) } else { String::new() };
        md += &format!(
            "| {} | {} | {:.3e} | {} | {:.3e}{} | {:.3e}{} | {:.1} → {:.1} |\n",
            b.0,
            b.1,
            n.sigma,
            n.source.describe(),
            b.2,
            pct(b.2),
            f.2,
            pct(f.2),
            n.ratio_before,
            n.ratio_after
        );
    }
    md
}

/// `vbi explain`.
pub fn main(a: Args) -> Result<()> {
    let has_passages = a.measured.iter().any(|p| p.extension().is_some_and(|e| e == "toml"));
    if let Some(f) = &a.frame {
        if let Some(e) = &a.evidence {
            ensure!(!has_passages, "--evidence reconstructs a frame from an evidence set; passage records are explained without it");
            return reconstruct(&a, f, e);
        }
        if has_passages {
            return passages(&a);
        }
        return frame(&a, f);
    }
    anyhow::ensure!(a.evidence.is_none(), "--evidence needs --frame (the reconstruction is of a 3D frame model)");
    if a.measured.iter().any(|p| p.extension().is_some_and(|e| e == "toml")) {
        return passages(&a);
    }
    ensure!(a.measured.len() <= 1, "give one modal data file, or passage sidecars (*.toml)");
    let (mut data, default_modes) = match a.measured.first() {
        Some(p) => (ModalData::from_file(p)?, vec![]),
        None => (vbi_update::measured::pontelagoscuro(), vec![2]),
    };
    let modes = if a.modes.is_empty() { default_modes } else { a.modes.clone() };
    if !modes.is_empty() {
        data = data.select_modes(&modes)?;
    }
    let base = declared(a.model.as_deref())?;
    let library = library(&a.effects)?;
    let bar = Progress::new();
    let progress = |m: &str| bar.say(m);
    let r =
        explain_modes(&data, &base, &library, &Options { progress: Some(&progress), seed: a.seed, global: a.global, ..Default::default() });
    bar.finish_and_clear();
    let r = r?;
    let md = markdown(&data, &r);
    vbi_report::claim_output_dir(&a.out)?;
    ensure!(a.out.is_dir(), "{} is not a directory", a.out.display());
    let json = serde_json::json!({ "measured": data, "declared_model": base, "report": r });
    write_atomic(&a.out.join("report.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    write_atomic(&a.out.join("report.md"), md.as_bytes())?;
    write_atomic(&a.out.join("frequencies.svg"), frequency_plot(&r).as_bytes())?;
    for (file, title, m) in
        [("mac_before.svg", "MAC, declared model", &r.mac_before), ("mac_after.svg", "MAC, updated model", &r.mac_after)]
    {
        write_atomic(&a.out.join(file), vbi_report::heatmap::heatmap(title, "model mode", "measured mode", m).as_bytes())?;
    }
    println!("{md}");
    eprintln!("report in {}", a.out.display());
    Ok(())
}

/// Residual time histories and their spectra, declared against updated model, per record and channel.
fn residual_plots(dir: &Path, r: &vbi_update::passage_loop::PassageReport) -> Result<()> {
    for (rec, ch, dt, before, after) in &r.residual_series {
        let t: Vec<f64> = (0..before.len()).map(|k| k as f64 * dt).collect();
        let stem = vbi_report::file_stem(&format!("{rec}_{ch}")).replace([' ', '/'], "_");
        let series: [(&str, &[f64], &[f64]); 2] = [("declared model", &t, before), ("updated model", &t, after)];
        write_atomic(
            &dir.join(format!("residual_{stem}.svg")),
            lines(&format!("Residual, {rec}, {ch}"), "time (s)", "measured − model", &series).as_bytes(),
        )?;
        let sb = vbi_update::compare::spectrum(before, *dt);
        let sa = vbi_update::compare::spectrum(after, *dt);
        let f: Vec<f64> = sb.iter().map(|p| p.0).collect();
        let (ab, aa): (Vec<f64>, Vec<f64>) = (sb.iter().map(|p| p.1).collect(), sa.iter().map(|p| p.1).collect());
        let series: [(&str, &[f64], &[f64]); 2] = [("declared model", &f, &ab), ("updated model", &f, &aa)];
        write_atomic(
            &dir.join(format!("spectrum_{stem}.svg")),
            lines(&format!("Residual spectrum, {rec}, {ch}"), "frequency (Hz)", "amplitude", &series).as_bytes(),
        )?;
    }
    Ok(())
}

/// The effects found, one markdown bullet each: name, description and fitted parameters ± σ;
/// `not_unique` is appended to the name of an effect that another explains equally well.
fn effects_list(
    effects: &[(String, String, Vec<FittedParam>)],
    unique: &[bool],
    questioned: &[Option<String>],
    adequacy: &vbi_update::explain::Adequacy,
    not_unique: &str,
) -> String {
    let mut s = String::new();
    if !effects.is_empty() && !adequacy.adequate {
        s += "**Conditional**: the residual stays above the noise after these effects (see *Adequacy*); they are what the \
              library's best fit needs, not a clean explanation.\n\n";
    }
    for (k, ((name, desc, ps), unique)) in effects.iter().zip(unique).enumerate() {
        let vals = ps
            .iter()
            .map(|p| format!("{} = {:.4} ± {:.4} ({})", p.param.name, p.value, p.sigma, p.param.unit))
            .collect::<Vec<_>>()
            .join("; ");
        s += &format!("* **{name}**{}: {desc} — {vals}\n", if *unique { "" } else { not_unique });
        if let Some(Some(q)) = questioned.get(k) {
            s += &format!("  * ⚠ a finding to question, not a fit: {q}\n");
        }
    }
    s
}

/// The loop's steps: why each went on or stopped, its effective ν, and its best candidates.
fn steps_list(steps: &[vbi_update::explain::Step]) -> String {
    let mut s = String::new();
    for (k, st) in steps.iter().enumerate() {
        s += &format!("{}. {}", k + 1, st.reason);
        if st.equally_good.len() > 1 {
            s += &format!(" — equally good: {}", st.equally_good.join(", "));
        }
        if let Some(d) = &st.discriminating_measurement {
            s += &format!(" — to tell them apart, {d}");
        }
        if st.correlation_time > 1.05 {
            s += &format!(" (residual correlated over {:.1} samples: scored with ν_eff = {:.0})", st.correlation_time, st.nu_effective);
        }
        s += "\n";
        for c in st.candidates.iter().take(6) {
            let held = if c.joint { "" } else { " (screened: the chosen effects held; an upper bound)" };
            s += &format!("   * {}: χ² {:.1}, BIC {:.1}{held} — {}\n", c.effect, c.chi2, c.bic, c.description);
        }
    }
    s
}

fn markdown(data: &ModalData, r: &Report) -> String {
    let mut s = format!("# vbi explain: {}\n\n", data.name);
    let (b, a) = r.frequency_rms_percent();
    s += &format!(
        "χ² {:.1} → {:.1} for ν = {} residuals (the noise level is χ² ≈ ν); RMS frequency error {b:.2} % → {a:.2} %.\n\n",
        r.chi2_before, r.chi2_after, r.n_residuals
    );
    s += &pairs_table(&r.pairs_before, &r.pairs_after);
    let mac = |m: &Vec<Vec<f64>>| {
        let mut t = String::from("| measured \\ model |");
        t += &(1..=m.first().map_or(0, Vec::len)).map(|j| format!(" {j} |")).collect::<String>();
        t += &format!("\n|---|{}\n", "---|".repeat(m.first().map_or(0, Vec::len)));
        for (i, row) in m.iter().enumerate() {
            t += &format!("| {} |{}\n", i + 1, row.iter().map(|v| format!(" {v:.3} |")).collect::<String>());
        }
        t
    };
    s += &format!("\nMAC, declared model:\n\n{}\nMAC, updated model:\n\n{}", mac(&r.mac_before), mac(&r.mac_after));
    s += "\n## Effects found\n\n";
    if r.effects.is_empty() {
        s += "None: the declared model explains the data within the noise.\n";
    }
    s += &effects_list(&r.effects, &r.unique, &r.questioned, &r.adequacy, " (not unique, see below)");
    s += &format!("\n## Adequacy\n\n{}.\n", r.adequacy.verdict);
    s += "\n## Steps\n\n";
    s += &steps_list(&r.steps);
    s
}

fn frequency_plot(r: &Report) -> String {
    let x: Vec<f64> = r.pairs_before.iter().map(|p| (p.measured + 1) as f64).collect();
    let meas: Vec<f64> = r.pairs_before.iter().map(|p| p.f_measured).collect();
    let before: Vec<f64> = r.pairs_before.iter().map(|p| p.f_model).collect();
    let after: Vec<f64> = r.pairs_after.iter().map(|p| p.f_model).collect();
    lines(
        "Frequencies: measured, declared model, updated model",
        "measured mode",
        "Hz",
        &[("measured", &x, &meas), ("declared", &x, &before), ("updated", &x, &after)],
    )
}

/// `vbi explain --frame --evidence`: the reconstruction (see `vbi_update::reconstruct`).
fn reconstruct(a: &Args, file: &str, evidence: &str) -> Result<()> {
    use vbi_update::reconstruct as rc;
    let base = if file == "builtin" { vbi_frame::model::pontelagoscuro() } else { vbi_frame::FrameSpec::load(Path::new(file))? };
    let ev = if evidence == "builtin" {
        vbi_update::evidence::pontelagoscuro()
    } else {
        vbi_update::evidence::Evidence::from_file(Path::new(evidence))?
    };
    vbi_report::claim_output_dir(&a.out)?;
    let out = rc::run(&base, &ev, a.at_once, "`vbi explain --frame --evidence`")?;
    write_atomic(&a.out.join("report.md"), out.markdown.as_bytes())?;
    write_atomic(&a.out.join("reconstruction.json"), out.json.as_bytes())?;
    write_atomic(&a.out.join("reconstructed.frame"), out.frame_text.as_bytes())?;
    print!("{}", out.markdown);
    println!("wrote {}/report.md, reconstruction.json, reconstructed.frame", a.out.display());
    if !matches!(out.result.convergence, rc::Convergence::Converged { .. }) {
        eprintln!(
            "warning: the reconstruction did not converge ({:?}): {}/reconstructed.frame is where the fit stopped, not a calibration",
            out.result.convergence,
            a.out.display()
        );
    }
    Ok(())
}

/// `vbi explain --frame`: the 3D calibration (see `vbi_update::frame`).
fn frame(a: &Args, file: &str) -> Result<()> {
    use std::fmt::Write;
    let base = if file == "builtin" { vbi_frame::model::pontelagoscuro() } else { vbi_frame::FrameSpec::load(Path::new(file))? };
    let data = match a.measured.first() {
        Some(p) => ModalData::from_file(p)?,
        None => vbi_update::measured::pontelagoscuro(),
    };
    let t0 = std::time::Instant::now();
    let rep = vbi_update::frame::calibrate(&base, &data, &vbi_update::frame::Setup::pontelagoscuro())?;
    let secs = t0.elapsed().as_secs_f64();
    vbi_report::claim_output_dir(&a.out)?;
    let mut md = String::new();
    let _ = writeln!(md, "# 3D calibration of {} against {}\n", base.name, data.name);
    let _ = writeln!(md, "ν = {} residuals (σ_f = 0.5 %, σ_φ = 2 % of each mode's peak), {secs:.1} s.\n", rep.nu);
    let _ = writeln!(md, "| model | parameters | χ² | BIC | evaluations | f errors (%) | MAC |\n|---|---|---|---|---|---|---|");
    let row = |f: &vbi_update::frame::FrameFit| {
        let p: Vec<String> = f
            .variant
            .params
            .iter()
            .zip(&f.values)
            .map(|(p, v)| format!("{} = {}", p.label(), if v.abs() >= 100.0 { format!("{v:.0}") } else { format!("{v:.3}") }))
            .collect();
        let e: Vec<String> = f.pairs.iter().map(|p| format!("{:+.2}", 100.0 * p.f_error)).collect();
        let m: Vec<String> = f.pairs.iter().map(|p| format!("{:.3}", p.mac)).collect();
        format!(
            "| {} | {} | {:.1} | {:.1} | {} | {} | {} |",
            f.variant.name,
            if p.is_empty() { "—".into() } else { p.join(", ") },
            f.chi2,
            f.bic,
            f.evaluations,
            e.join(" / "),
            m.join(" / ")
        )
    };
    let _ = writeln!(md, "{}", row(&rep.initial));
    let _ = writeln!(md, "{}", row(&rep.seed_update));
    for c in &rep.candidates {
        let _ = writeln!(md, "{}", row(c));
    }
    let _ = writeln!(md, "| seed (Tables 6.1–6.2) | density(lower) = 14378, density(upper) = 11224 | | | | +1.07 / −5.68 / +2.37 / +1.04 | 0.959 / 0.959 / 0.736 / 0.881 |\n");
    let _ = writeln!(
        md,
        "Kept: **{}** (a candidate must lower the BIC by more than {} below the two-density update).\n",
        rep.chosen.variant.name,
        vbi_update::explain::MIN_GAIN
    );
    let _ = writeln!(md, "Paired modes of the kept model:\n\n| measured | f measured (Hz) | model mode | f model (Hz) | error (%) | MAC |\n|---|---|---|---|---|---|");
    for p in &rep.chosen.pairs {
        let _ = writeln!(
            md,
            "| {} | {:.3} | {} | {:.3} | {:+.2} | {:.3} |",
            p.measured + 1,
            p.f_measured,
            p.model + 1,
            p.f_model,
            100.0 * p.f_error,
            p.mac
        );
    }
    write_atomic(&a.out.join("report.md"), md.as_bytes())?;
    write_atomic(&a.out.join("calibration.json"), serde_json::to_string_pretty(&rep)?.as_bytes())?;
    let cal = vbi_update::frame::apply(&base, &rep.chosen.variant, &rep.chosen.values)?;
    let text = format!("# calibrated by `vbi explain --frame` ({})\n{}", rep.chosen.variant.name, cal.to_text());
    write_atomic(&a.out.join("calibrated.frame"), text.as_bytes())?;
    print!("{md}");
    println!("wrote {}/report.md, calibration.json, calibrated.frame", a.out.display());
    Ok(())
}
