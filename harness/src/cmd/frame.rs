//! `vbi frame`: the 3D frame model of a bridge (default: the Pontelagoscuro side span) — its lowest
//! modes by shift-invert Lanczos, their classification, the comparison with the measured modes at
//! the model's sensors (frequency error, MAC, paired by MAC), and exports: the modal bridge model
//! for the bridge FMU and K, M in Matrix Market format.
use anyhow::{Context, Result};
use std::path::PathBuf;
use vbi_frame::{model, Frame, FrameSpec};

/// Arguments of `vbi frame`.
#[derive(clap::Args)]
pub struct Args {
    /// Frame description file (default: the built-in Pontelagoscuro side span).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Modes to compute.
    #[arg(long, default_value_t = 10)]
    pub modes: usize,
    /// Support condition at the far end: `roller` (the real bridge) or `hinge` (the seed's FE model).
    #[arg(long, default_value = "roller")]
    pub far_support: String,
    /// Timoshenko elements (shear deformation).
    #[arg(long)]
    pub timoshenko: bool,
    /// Lumped (HRZ) mass instead of consistent.
    #[arg(long)]
    pub lumped: bool,
    /// Subdivide every member this many times more (mesh refinement).
    #[arg(long, default_value_t = 1)]
    pub refine: usize,
    /// Density of group=value (kg/m³), repeatable, e.g. `--density lower=14378`.
    #[arg(long)]
    pub density: Vec<String>,
    /// Also solve densely and report the agreement (small models only).
    #[arg(long)]
    pub dense_check: bool,
    /// Write the modal bridge model (2D contract: vertical at the track centre) to this file.
    #[arg(long)]
    pub export: Option<PathBuf>,
    /// Export the 3D track: lateral and roll rows too (the bridge FMU then takes `contact[i].Fy`,
    /// `.Mx` and gives `.y`, `.rx`; points `midspan_y`, `midspan_roll`).
    #[arg(long, requires = "export")]
    pub lateral: bool,
    /// Modal damping ratio of the exported modes.
    #[arg(long, default_value_t = 0.01)]
    pub damping: f64,
    /// In the exported model, give the modes paired with the measured ones (by MAC) the measured
    /// frequencies and damping ratios (seed eqs. 8.3–8.4: K* = Ω², C* = 2νΩ from Table 5.1).
    #[arg(long)]
    pub measured: bool,
    /// Write K and M (free DOFs) as Matrix Market files `K.mtx`, `M.mtx` into this directory.
    #[arg(long)]
    pub matrix_market: Option<PathBuf>,
    /// Only solve, and print one JSON line (seconds of the eigen-solution, peak RSS, frequencies):
    /// what `vbi bench-eigen` reads.
    #[arg(long)]
    pub solve_only: bool,
}

/// Load the model and apply the options that change it.
pub fn load(a: &Args) -> Result<FrameSpec> {
    let mut m = match &a.model {
        Some(p) => FrameSpec::load(p)?,
        None => model::pontelagoscuro(),
    };
    if a.timoshenko {
        m.theory = model::Theory::Timoshenko;
    }
    if a.lumped {
        m.mass_kind = model::MassKind::Lumped;
    }
    m.refine(a.refine)?;
    let xmax = m.x_range().1;
    match a.far_support.as_str() {
        "roller" => {}
        "hinge" => m.set_supports_at(xmax, [true, true, true, false, false, false]),
        o => anyhow::bail!("--far-support: '{o}' is not roller or hinge"),
    }
    for d in &a.density {
        let (g, v) = d.split_once('=').with_context(|| format!("--density '{d}': expected group=value"))?;
        let gi = m.group(g).with_context(|| format!("--density: no group '{g}' in the model"))?;
        let v: f64 =
            v.parse().ok().filter(|v: &f64| v.is_finite() && *v > 0.0).with_context(|| format!("--density '{d}': value must be > 0"))?;
        m.set_density(gi, v);
    }
    Ok(m)
}

/// `--export`: the modal bridge model of the frame (measured frequencies and damping with
/// `--measured`), for the bridge FMU.
fn export(a: &Args, fr: &Frame, md: &vbi_frame::Modes, p: &std::path::Path) -> Result<()> {
    let data = vbi_update::measured::pontelagoscuro();
    let mut zeta = vec![a.damping; md.len()];
    let mut freq = md.frequencies_hz();
    if a.measured {
        for pr in pairs(fr, md)? {
            freq[pr.model] = pr.f_measured;
            zeta[pr.model] = data.damping_ratio[pr.measured];
            println!(
                "# mode {} takes the measured {:.3} Hz and {:.2} % of measured mode {}",
                pr.model + 1,
                pr.f_measured,
                100.0 * zeta[pr.model],
                pr.measured + 1
            );
        }
    }
    let contract = if a.lateral { vbi_frame::damping::Contract::Spatial } else { vbi_frame::damping::Contract::Vertical };
    let mm = fr.modal_model_for(contract, md, &zeta, Some(&freq))?;
    vbi_report::write_atomic(p, mm.to_text().as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    println!("# wrote the modal bridge model {} ({} stations, {} modes)", p.display(), mm.stations.len(), mm.n_modes());
    Ok(())
}

/// `vbi frame`.
pub fn main(a: Args) -> Result<()> {
    let m = load(&a)?;
    let t0 = std::time::Instant::now();
    let fr = Frame::new(m)?;
    let t_asm = t0.elapsed().as_secs_f64();
    let n = fr.mesh().n_free();
    println!(
        "# {}: {} nodes, {} elements, {} free DOFs, mass {:.1} t",
        fr.model.name,
        fr.mesh().coords.len(),
        fr.mesh().elements.len(),
        n,
        fr.model.total_mass() / 1000.0
    );
    if let Some(dir) = &a.matrix_market {
        std::fs::create_dir_all(dir)?;
        vbi_frame::assemble::write_matrix_market(&dir.join("K.mtx"), &fr.system.k)?;
        vbi_frame::assemble::write_matrix_market(&dir.join("M.mtx"), &fr.system.m)?;
        println!("# wrote {}/K.mtx, M.mtx", dir.display());
    }
    let t1 = std::time::Instant::now();
    let md = fr.modes(a.modes)?;
    let t_eig = t1.elapsed().as_secs_f64();
    if a.solve_only {
        let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
        let hwm: f64 = status
            .lines()
            .find(|l| l.starts_with("VmHWM:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0.0);
        println!(
            "{}",
            serde_json::json!({ "seconds": t_eig, "peak_rss_kib": hwm, "n": n, "frequencies_hz": md.frequencies_hz(), "steps": md.steps })
        );
        return Ok(());
    }
    println!("# assembly {t_asm:.3} s, Lanczos {t_eig:.3} s ({} steps)", md.steps);
    let cls = fr.classify(&md);
    println!("mode,frequency_hz,kind,lateral,vertical,torsional,global");
    for (j, (f, c)) in md.frequencies_hz().iter().zip(&cls).enumerate() {
        println!("{},{f:.4},{},{:.2},{:.2},{:.2},{:.2}", j + 1, c.kind, c.shares[0], c.shares[1], c.shares[2], c.global);
    }
    if a.dense_check {
        let de = fr.dense_modes(a.modes)?;
        let mut worst_f = 0.0f64;
        let mut worst_mac = 1.0f64;
        for j in 0..md.len() {
            worst_f = worst_f.max((md.omega[j] - de.omega[j]).abs() / de.omega[j]);
            let x: Vec<f64> = (0..n).map(|i| md.shapes[(i, j)]).collect();
            let y: Vec<f64> = (0..n).map(|i| de.shapes[(i, j)]).collect();
            worst_mac = worst_mac.min(vbi_frame::modes::mac(&x, &y));
        }
        println!("# dense check: largest relative frequency difference {worst_f:.2e}, smallest MAC {worst_mac:.10}");
    }
    let data = vbi_update::measured::pontelagoscuro();
    if data.sensors.iter().all(|s| fr.model.sensors.iter().any(|x| x.name == s.name)) {
        compare_measured(&fr, &md)?;
    }
    if let Some(p) = &a.export {
        export(&a, &fr, &md, p)?;
    }
    Ok(())
}

/// The model's modes paired (by MAC) with the shipped measured ones at the sensors of the same names.
pub fn pairs(fr: &Frame, md: &vbi_frame::Modes) -> Result<Vec<vbi_update::compare::Pair>> {
    Ok(vbi_update::frame::pair_with_data(fr, md, &vbi_update::measured::pontelagoscuro())?)
}

/// Pair the model's modes with the measured ones at the sensors of the same names and print them.
pub fn compare_measured(fr: &Frame, md: &vbi_frame::Modes) -> Result<()> {
    let pairs = pairs(fr, md)?;
    let cls = fr.classify(md);
    println!("measured_mode,f_measured_hz,model_mode,f_model_hz,kind,error_percent,mac");
    for p in &pairs {
        println!(
            "{},{:.3},{},{:.3},{},{:+.2},{:.3}",
            p.measured + 1,
            p.f_measured,
            p.model + 1,
            p.f_model,
            cls[p.model].kind,
            100.0 * p.f_error,
            p.mac
        );
    }
    Ok(())
}
