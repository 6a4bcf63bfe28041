//! `vbi bench`: figures measured side by side in one run (release build).
//!
//! EC1 type 5 (96 axles, 3-DOF cars, 48 DOFs) on the 59.4 m beam (10 modes), bridge FMU with 128
//! channels, dt = 1 ms, over the full crossing:
//! 1. the core's monolithic solver;
//! 2. this master over the two FMUs (strong Gauss–Seidel with rollback, through the C ABI);
//! 3. a Python Gauss–Seidel loop with rollback over the same FMUs in fmpy (`bench/gs_master.py`);
//! 4. libcosim (libcosimpy) running the same FMUs from an `.ssp` with its fixed-step Jacobi
//!    algorithm (`bench/libcosim_run.py`) — flagged when its run diverges (weak coupling of this
//!    case is unstable at 1 ms; so is this master's weak Jacobi, which stops with an error);
//! 5. the FMUs' per-step cost (set inputs, fmi2DoStep, get outputs, through the C ABI) with a
//!    constant step and with a step that wobbles in its last bits, `h = Δt·(1 ± 1e-13)`, as
//!    masters that keep integer time pass it (target ≤ 1.5×).
use anyhow::{ensure, Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;
use vbi_core::solve::{monolithic, Crossing, ModalBridge};
use vbi_core::vehicle::{BuildDefault, VehicleModelKind};
use vbi_cosim::fmu::Slave;
use vbi_cosim::master::{Coupling, Scheme};
use vbi_cosim::run::{run, RunOptions};
use vbi_cosim::scenario::{Record, Scenario, Time};
use vbi_fe::reference::{pontelagoscuro, PONTELAGOSCURO_MIDSPAN, PONTELAGOSCURO_SPAN};
use vbi_pack::{DEFAULT_CHANNELS, DEFAULT_MAX_STEP};

/// Arguments of `vbi bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Simulate only the first WINDOW seconds in (3), (4) (and time (1), (2) over it too); default:
    /// the full crossing for all (the Python loop takes about a minute).
    #[arg(long)]
    window: Option<f64>,
    /// Python interpreter with fmpy and libcosimpy (default: .venv/bin/python, made by scripts/test.sh).
    #[arg(long, default_value = ".venv/bin/python")]
    python: PathBuf,
    /// Working directory for the FMUs and bench.md.
    #[arg(short, long, default_value = "vbi-bench")]
    out: PathBuf,
    /// Repetitions of the Rust timings (best of).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
}

/// `vbi bench`.
pub fn main(a: Args) -> Result<()> {
    let t = bench(&a)?;
    println!("{t}");
    Ok(())
}

struct Case {
    bridge: PathBuf,
    train: PathBuf,
    full: Crossing,
}

fn build(out: &Path) -> Result<(Case, ModalBridge, vbi_core::vehicle::LinearVehicle)> {
    std::fs::create_dir_all(out)?;
    let (b, t) = (out.join("bridge.fmu"), out.join("ec1_5_3dof.fmu"));
    let modal = pontelagoscuro().modal()?;
    vbi_pack::bridge_fmu(&b, &modal, "pontelagoscuro_2d", DEFAULT_CHANNELS, DEFAULT_MAX_STEP)?;
    let train = vbi_core::train::Train::catalogue("ec1-5")?;
    vbi_pack::vehicle_fmu(&t, &train, "ec1_5_3dof", VehicleModelKind::ThreeDof, 1.0, DEFAULT_MAX_STEP)?;
    let veh = vbi_core::vehicle::ThreeDof.build_default(&train);
    let bridge = ModalBridge::new(vbi_fe::modal::ModalModel::parse(&modal.to_text(), "mem")?);
    let last = veh.contacts.last().map(|c| c.offset).unwrap_or(0.0);
    let full = Crossing::until_clear(train.speed, 0.0, 1e-3, PONTELAGOSCURO_SPAN, last, 0.0);
    Ok((Case { bridge: b, train: t, full }, bridge, veh))
}

fn best(repeat: usize, f: &mut dyn FnMut() -> Result<f64>) -> Result<f64> {
    let mut b = f64::INFINITY;
    for _ in 0..repeat.max(1) {
        b = b.min(f()?);
    }
    Ok(b)
}

fn scenario(c: &Case, end: f64, scheme: Scheme) -> Scenario {
    Scenario {
        record: Record { variables: vec!["bridge.midspan.w".into()] },
        coupling: Coupling { scheme, ..Default::default() },
        ..Scenario::bridge_and_train(
            &c.bridge,
            &c.train,
            Default::default(),
            Time { start: 0.0, step: 1e-3, end: Some(end), free_vibration: 0.0 },
        )
    }
}

fn python(opt: &Args, args: &[&std::ffi::OsStr]) -> Result<serde_json::Value> {
    let out = std::process::Command::new(&opt.python).args(args).output().with_context(|| format!("running {}", opt.python.display()))?;
    ensure!(out.status.success(), "{} failed: {}", opt.python.display(), String::from_utf8_lossy(&out.stderr));
    Ok(serde_json::from_slice(&out.stdout)?)
}

/// The inputs of a step: value references and values at a time.
type Inputs<'a> = &'a dyn Fn(&Slave, f64) -> (Vec<u32>, Vec<f64>);

/// Per-step cost (µs) of one FMU through the C ABI: `steps` steps of set inputs / fmi2DoStep /
/// get outputs, with `h = Δt` or `h = Δt·(1 ± 1e-13)`.
fn step_cost(path: &Path, inputs: Inputs, outputs: &[&str], steps: usize, wobble: bool) -> Result<f64> {
    let mut s = Slave::load("bench", path)?;
    s.setup(0.0, &[])?;
    s.exit_init()?;
    let out_vr: Vec<u32> = outputs.iter().filter_map(|n| s.var(n).map(|v| v.vr)).collect();
    let mut buf = vec![0.0; out_vr.len()];
    const WOBBLE: [f64; 4] = [1e-13, -1e-13, 3e-13, 0.0];
    let mut t = 0.0;
    let t0 = Instant::now();
    for k in 0..steps {
        let h = if wobble { 1e-3 * (1.0 + WOBBLE[k % 4]) } else { 1e-3 };
        let (vr, v) = inputs(&s, t + h);
        s.set(&vr, &v)?;
        s.step(t, h, false)?;
        s.get(&out_vr, &mut buf, t + h)?;
        t += h;
    }
    Ok(t0.elapsed().as_secs_f64() / steps as f64 * 1e6)
}

fn names(field: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("contact[{i}].{field}")).collect()
}

fn wobble_rows(c: &Case, repeat: usize) -> Result<String> {
    let na = 96;
    let train_in = |s: &Slave, t: f64| {
        let mut vr = Vec::new();
        let mut v = Vec::new();
        for (f, amp) in [("z", 2e-3), ("vz", 2e-3 * 25.0), ("az", -2e-3 * 625.0)] {
            for (i, n) in names(f, na).iter().enumerate() {
                vr.push(s.var(n).map(|x| x.vr).unwrap_or(0));
                v.push(amp * (25.0 * t + 0.3 * i as f64).sin());
            }
        }
        (vr, v)
    };
    let bridge_in = |s: &Slave, t: f64| {
        let mut vr = Vec::new();
        let mut v = Vec::new();
        for (i, n) in names("x", na).iter().enumerate() {
            vr.push(s.var(n).map(|x| x.vr).unwrap_or(0));
            v.push(22.2 * t - 2.7 * i as f64);
        }
        for n in names("Fz", na) {
            vr.push(s.var(&n).map(|x| x.vr).unwrap_or(0));
            v.push(2.25e5);
        }
        (vr, v)
    };
    let tout: Vec<String> = names("Fz", na);
    let bout: Vec<String> = [names("z", na), names("vz", na), names("az", na)].concat();
    let tref: Vec<&str> = tout.iter().map(String::as_str).collect();
    let bref: Vec<&str> = bout.iter().map(String::as_str).collect();
    let steps = 3000;
    let mut rows = String::new();
    for (label, path, ins, outs) in
        [("train FMU (EC1-5, 3-DOF)", &c.train, &train_in as Inputs, &tref), ("bridge FMU (128 ch)", &c.bridge, &bridge_in, &bref)]
    {
        let a = best(repeat, &mut || step_cost(path, ins, outs, steps, false))?;
        let b = best(repeat, &mut || step_cost(path, ins, outs, steps, true))?;
        rows +=
            &format!("| (5) {label}: constant h / wobbling h | {steps} | – | {a:.2} / {b:.2} | – | wobbling/constant = {:.2} |\n", b / a);
    }
    Ok(rows)
}

/// (4): libcosim, weak fixed step, from an `.ssp` of the same scenario; `ours_us` is our
/// master's cost per step for the ratio.
fn libcosim_row(opt: &Args, c: &Case, window: f64, span: &str, ours_us: f64) -> Result<String> {
    let ssp = opt.out.join("bench.ssp");
    let _ = std::fs::remove_file(&ssp);
    vbi_cosim::ssp::write_ssp(&scenario(c, window, Scheme::WeakJacobi), &ssp)?;
    eprintln!("running libcosim over {window:.3} s ...");
    let w = window.to_string();
    let lj = python(opt, &["bench/libcosim_run.py".as_ref(), ssp.as_os_str(), "0.001".as_ref(), w.as_ref()])?;
    let l_wall = lj["wall_s"].as_f64().context("wall_s")?;
    let l_steps = lj["steps"].as_f64().unwrap_or(1.0).max(1.0);
    let l_div = lj["diverged"].as_bool().unwrap_or(true);
    let per = l_wall / l_steps * 1e6;
    Ok(format!(
        "| (4) libcosim fixed-step Jacobi (weak), {span} | {l_steps} | {l_wall:.3} | {per:.1} | 1 | (4)/(2) per step = {:.2}{} |\n",
        per / ours_us,
        if l_div { " — **diverged** (weak coupling is unstable here)" } else { "" }
    ))
}

/// Run the benchmark; prints and writes `bench.md` into `opt.out`.
fn bench(opt: &Args) -> Result<String> {
    ensure!(
        opt.python.is_file(),
        "{} not found: `vbi bench` runs Python loops in the test venv; run scripts/test.sh first (it creates .venv), or pass --python",
        opt.python.display()
    );
    let (c, bridge, veh) = build(&opt.out)?;
    let full = c.full;
    let mono = |t_end: f64| -> Result<f64> {
        let cr = Crossing { t_end, ..full };
        let t0 = Instant::now();
        let r = monolithic(&bridge, &veh, &cr, PONTELAGOSCURO_MIDSPAN)?;
        std::hint::black_box(&r);
        Ok(t0.elapsed().as_secs_f64())
    };
    let iters = std::cell::Cell::new(0.0);
    let master = |end: f64| -> Result<f64> {
        // the stepping loop alone, as the Python loop times it (loading and initialization excluded)
        let r = run(&scenario(&c, end, Scheme::Strong), &RunOptions::default())?;
        iters.set(r.iterations.iter().sum::<usize>() as f64 / r.iterations.len().max(1) as f64);
        Ok(r.loop_s)
    };
    let n_full = full.n_steps();
    let window = opt.window.unwrap_or(full.t_end).min(full.t_end);
    let n_win = vbi_cosim::scenario::steps_for(window, 1e-3) as usize;
    let partial = n_win < n_full;
    let m_full = best(opt.repeat, &mut || mono(full.t_end))?;
    let f_full = best(opt.repeat, &mut || master(full.t_end))?;
    let it_full = iters.get();
    let (m_win, f_win, it_win) = if partial {
        let m = best(opt.repeat, &mut || mono(window))?;
        let f = best(opt.repeat, &mut || master(window))?;
        (m, f, iters.get())
    } else {
        (m_full, f_full, it_full)
    };
    let w = window.to_string();
    let span = if partial { format!("first {window} s") } else { "full crossing".into() };
    let us = |s: f64, n: f64| s / n * 1e6;
    let mut t = String::from("| | steps | wall (s) | per step (µs) | it/step | ratio |\n|---|---|---|---|---|---|\n");
    let mut rows = vec![("full crossing".to_string(), n_full, m_full, f_full, it_full)];
    if partial {
        rows.push((span.clone(), n_win, m_win, f_win, it_win));
    }
    for (what, n, m, f, it) in rows {
        t += &format!("| (1) core monolithic, {what} | {n} | {m:.3} | {:.1} | – | 1 |\n", us(m, n as f64));
        t += &format!("| (2) master over FMUs, {what} | {n} | {f:.3} | {:.1} | {it:.2} | (2)/(1) = {:.2} |\n", us(f, n as f64), f / m);
    }
    eprintln!("running the Python loop over {window:.3} s ...");
    let pj = python(opt, &["bench/gs_master.py".as_ref(), c.bridge.as_os_str(), c.train.as_os_str(), w.as_ref(), "0.001".as_ref()])?;
    let (p_win, p_steps) = (pj["wall_s"].as_f64().context("wall_s")?, pj["steps"].as_f64().unwrap_or(1.0));
    let p_it = pj["iterations"].as_f64().unwrap_or(0.0) / p_steps;
    t += &format!(
        "| (3) Python GS + rollback in fmpy, {span} | {p_steps} | {p_win:.3} | {:.1} | {p_it:.2} | (3)/(2) = {:.1} |\n",
        us(p_win, p_steps),
        p_win / f_win
    );
    t += &libcosim_row(opt, &c, window, &span, us(f_win, n_win as f64))?;
    t += &wobble_rows(&c, opt.repeat)?;
    t += "\n(2)–(4) time the stepping loop only (after loading and initialization); (1) includes its assembly.\n";
    let ours_weak = match run(&scenario(&c, window, Scheme::WeakJacobi), &RunOptions::default()) {
        Ok(r) => format!("completed, {:.1} µs/step", r.loop_s / r.steps.max(1) as f64 * 1e6),
        Err(e) => format!("stopped: {e}"),
    };
    t += &format!("Our master under weak Jacobi on the same case: {ours_weak}\n");
    std::fs::write(opt.out.join("bench.md"), &t)?;
    Ok(t)
}
