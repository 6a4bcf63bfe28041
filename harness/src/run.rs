//! Running a scenario and writing its outputs.
use crate::error::{CosimError, Result};
use crate::fmu::Slave;
use crate::master::{Master, Scheme};
use crate::plot::{svg, Series};
use crate::scenario::{steps_for, Scenario};
use fmi::fmi2::schema::Causality;
use std::io::Write;
use std::path::Path;

/// The recorded result of a run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunResult {
    /// Column names (`time` first).
    pub columns: Vec<String>,
    /// Rows.
    #[serde(skip)]
    pub rows: Vec<Vec<f64>>,
    /// Iterations per step.
    #[serde(skip)]
    pub iterations: Vec<usize>,
    /// Residual per step.
    #[serde(skip)]
    pub residuals: Vec<f64>,
    /// Wall time (s).
    pub wall_s: f64,
    /// Wall time (s) of the time-stepping loop alone (after loading and initialization).
    pub loop_s: f64,
    /// Steps.
    pub steps: usize,
    /// Scheme.
    pub scheme: Scheme,
}

impl RunResult {
    /// Column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

/// Run options.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Show a progress bar.
    pub progress: bool,
}

/// Run a scenario.
pub fn run(sc: &Scenario, opt: &RunOptions) -> Result<RunResult> {
    sc.validate()?;
    let t_wall = std::time::Instant::now();
    let mut slaves = Vec::new();
    for f in &sc.fmu {
        slaves.push(Slave::load(&f.name, &f.path)?);
    }
    // parameters by name
    let mut params = Vec::new();
    for (f, s) in sc.fmu.iter().zip(&slaves) {
        let mut p = Vec::new();
        for (k, v) in &f.parameters {
            let var = s.var(k).filter(|v| v.causality == Causality::Parameter).ok_or_else(|| CosimError::UnknownVariable {
                context: format!(
                    "fmu '{}' parameters (it has: {})",
                    f.name,
                    s.vars.iter().filter(|v| v.causality == Causality::Parameter).map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ")
                ),
                instance: f.name.clone(),
                variable: k.clone(),
                wanted: "parameter",
            })?;
            p.push((var.vr, *v));
        }
        params.push(p);
    }
    let links = crate::connect::links(sc, &slaves)?;
    // recorded variables
    let names: Vec<String> = if sc.record.variables.is_empty() {
        let mut v = Vec::new();
        for s in &slaves {
            for cand in ["midspan.w", "midspan.a", "contact[1].Fz", "car[1].z", "car[1].a"] {
                if s.var(cand).map(|x| x.causality == Causality::Output).unwrap_or(false) {
                    v.push(format!("{}.{cand}", s.name));
                }
            }
        }
        v
    } else {
        sc.record.variables.clone()
    };
    let mut rec: Vec<(usize, u32)> = Vec::new();
    for n in &names {
        let context = format!("record.variables \"{n}\"");
        let (inst, var) = n.split_once('.').ok_or_else(|| CosimError::invalid("record.variables", n, "must be <instance>.<variable>"))?;
        let si = slaves.iter().position(|s| s.name == inst).ok_or_else(|| CosimError::UnknownInstance {
            context: context.clone(),
            instance: inst.into(),
            known: slaves.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", "),
        })?;
        let v = slaves[si].var(var).ok_or_else(|| CosimError::UnknownVariable {
            context,
            instance: inst.into(),
            variable: var.into(),
            wanted: "variable",
        })?;
        rec.push((si, v.vr));
    }
    // end condition
    let track_end = slaves.iter().enumerate().find_map(|(i, s)| s.var("track.x_end").map(|v| (i, v.vr)));
    let contact_x: Vec<(usize, u32)> = slaves
        .iter()
        .enumerate()
        .flat_map(|(i, s)| {
            s.vars
                .iter()
                .filter(|v| v.causality == Causality::Output && v.name.starts_with("contact[") && v.name.ends_with("].x"))
                .map(move |v| (i, v.vr))
        })
        .collect();
    let mut m = Master::new(slaves, links, sc.coupling.clone())?;
    m.initialize(sc.time.start, sc.time.step, &params)?;
    let x_end = match (sc.time.end, track_end) {
        (Some(_), _) => None,
        (None, Some((i, vr))) => {
            let mut v = [0.0];
            m.get(i, &[vr], &mut v)?;
            Some(v[0])
        }
        (None, None) => {
            return Err(CosimError::invalid(
                "time.end",
                "(none)",
                "is needed: no FMU exposes track.x_end to detect when the train has left",
            ))
        }
    };
    if x_end.is_some() && contact_x.is_empty() {
        return Err(CosimError::invalid("time.end", "(none)", "is needed: no FMU has contact[i].x outputs"));
    }
    let h = sc.time.step;
    let mut columns = vec!["time".to_string()];
    columns.extend(names.iter().cloned());
    let mut rows = Vec::new();
    let mut iterations = Vec::new();
    let mut residuals = Vec::new();
    let sample = |m: &mut Master, rows: &mut Vec<Vec<f64>>| -> Result<()> {
        let mut row = vec![m.time];
        let mut v = [0.0];
        for &(s, vr) in &rec {
            m.get(s, &[vr], &mut v)?;
            row.push(v[0]);
        }
        rows.push(row);
        Ok(())
    };
    sample(&mut m, &mut rows)?;
    const T_MAX: f64 = 7200.0;
    let max_steps = steps_for(T_MAX, h);
    // step at which to stop: known from time.end, or set when the train is clear
    let mut stop_at: Option<u64> = sc.steps_to_end();
    let est_steps = stop_at.unwrap_or(0);
    let bar = if opt.progress {
        let b = if est_steps > 0 { indicatif::ProgressBar::new(est_steps) } else { indicatif::ProgressBar::new_spinner() };
        if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps {msg}") {
            b.set_style(style);
        }
        Some(b)
    } else {
        None
    };
    let mut xs = vec![0.0; 1];
    let t_loop = std::time::Instant::now();
    let mut contact_x_by_slave: Vec<(usize, Vec<u32>)> = Vec::new();
    for &(s, vr) in &contact_x {
        match contact_x_by_slave.iter_mut().find(|(k, _)| *k == s) {
            Some((_, v)) => v.push(vr),
            None => contact_x_by_slave.push((s, vec![vr])),
        }
    }
    loop {
        if stop_at.is_some_and(|n| m.steps() >= n) {
            break;
        }
        if m.steps() >= max_steps {
            return Err(CosimError::NeverClear { t_max: T_MAX });
        }
        let st = m.step()?;
        iterations.push(st.iterations);
        residuals.push(st.residual);
        sample(&mut m, &mut rows)?;
        if let (Some(xe), None) = (x_end, stop_at) {
            let mut all_past = true;
            for (s, vrs) in &contact_x_by_slave {
                xs.resize(vrs.len(), 0.0);
                m.get(*s, vrs, &mut xs)?;
                if xs.iter().any(|x| *x <= xe) {
                    all_past = false;
                    break;
                }
            }
            if all_past {
                stop_at = Some(m.steps() + steps_for(sc.time.free_vibration, h));
            }
        }
        if let Some(b) = &bar {
            b.inc(1);
            if iterations.len() % 500 == 0 {
                b.set_message(format!("t = {:.2} s", m.time));
            }
        }
    }
    let loop_s = t_loop.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    m.terminate()?;
    Ok(RunResult {
        columns,
        rows,
        steps: iterations.len(),
        iterations,
        residuals,
        wall_s: t_wall.elapsed().as_secs_f64(),
        loop_s,
        scheme: sc.coupling.scheme,
    })
}

/// Write a file atomically: to `<path>.part`, then rename.
pub fn write_atomic(path: &Path, data: &[u8]) -> Result<()> {
    let tmp = path.with_extension("part");
    let io = |e| CosimError::io(&tmp, e);
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(data).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(|e| CosimError::io(path, e))
}

/// Write timeseries.csv, summary.json and plots into `dir`.
pub fn write_outputs(dir: &Path, sc: &Scenario, r: &RunResult) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| CosimError::io(dir, e))?;
    let mut csv = String::new();
    csv.push_str(&r.columns.join(","));
    csv.push_str(",master.iterations,master.residual\n");
    for (k, row) in r.rows.iter().enumerate() {
        let (it, res) = if k == 0 { (0, 0.0) } else { (r.iterations[k - 1], r.residuals[k - 1]) };
        let line: Vec<String> = row.iter().map(|v| format!("{v:.10e}")).collect();
        csv.push_str(&line.join(","));
        csv.push_str(&format!(",{it},{res:.3e}\n"));
    }
    write_atomic(&dir.join("timeseries.csv"), csv.as_bytes())?;
    let mut extremes = serde_json::Map::new();
    for (k, name) in r.columns.iter().enumerate().skip(1) {
        let col: Vec<f64> = r.rows.iter().map(|row| row[k]).collect();
        let (imax, max) = col.iter().enumerate().fold((0, f64::NEG_INFINITY), |a, (i, v)| if *v > a.1 { (i, *v) } else { a });
        let (imin, min) = col.iter().enumerate().fold((0, f64::INFINITY), |a, (i, v)| if *v < a.1 { (i, *v) } else { a });
        extremes.insert(name.clone(), serde_json::json!({"max": max, "t_max": r.rows[imax][0], "min": min, "t_min": r.rows[imin][0]}));
    }
    let n = r.iterations.len().max(1);
    let summary = serde_json::json!({
        "scenario": sc,
        "steps": r.steps,
        "wall_time_s": r.wall_s,
        "loop_time_s": r.loop_s,
        "scheme": r.scheme,
        "iterations": {"mean": r.iterations.iter().sum::<usize>() as f64 / n as f64, "max": r.iterations.iter().copied().max().unwrap_or(0), "total": r.iterations.iter().sum::<usize>()},
        "residual": {"max": r.residuals.iter().copied().fold(0.0, f64::max), "note": "max over steps of max_i |ũ_i − u_i| / (atol_i + rtol·|ũ_i|); ≤ 1 means converged"},
        "extremes": extremes,
    });
    let text = serde_json::to_string_pretty(&summary).map_err(|e| CosimError::io(dir.join("summary.json"), e.into()))?;
    write_atomic(&dir.join("summary.json"), text.as_bytes())?;
    let t: Vec<f64> = r.rows.iter().map(|row| row[0]).collect();
    for (k, name) in r.columns.iter().enumerate().skip(1) {
        let y: Vec<f64> = r.rows.iter().map(|row| row[k]).collect();
        let (scale, unit) = unit_of(name);
        let ys: Vec<f64> = y.iter().map(|v| v * scale).collect();
        let file = format!("{}.svg", name.replace(['[', ']'], "_").replace('.', "_"));
        write_atomic(&dir.join(file), svg(name, "time (s)", unit, &[Series { label: name, x: &t, y: &ys }]).as_bytes())?;
    }
    let it: Vec<f64> = r.iterations.iter().map(|v| *v as f64).collect();
    write_atomic(
        &dir.join("iterations.svg"),
        svg("iterations per step", "time (s)", "iterations", &[Series { label: "iterations", x: &t[1..], y: &it }]).as_bytes(),
    )?;
    Ok(())
}

fn unit_of(name: &str) -> (f64, &'static str) {
    if name.ends_with(".w") || name.ends_with("].z") {
        (1e3, "mm (downward)")
    } else if name.ends_with(".a") || name.ends_with(".az") {
        (1.0, "m/s²")
    } else if name.ends_with(".Fz") {
        (1e-3, "kN (downward)")
    } else {
        (1.0, "")
    }
}
