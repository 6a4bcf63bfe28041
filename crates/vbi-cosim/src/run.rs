//! Running a scenario: load the FMUs, connect them, initialise, step to the end, record.
//!
//! The end is `time.end` on the grid `t_k = start + k·step`, or — without `time.end` — the step at
//! which every `contact[i].x` output is beyond the bridge's `track.x_end`, plus `free_vibration`
//! seconds. Writing the results (CSV, JSON, plots) is the caller's business.
//!
//! **Budget.** A run records one row of every recorded variable per step, so its memory and time
//! are `steps × (1 + variables) × 8 B` and `steps × (cost of a step)`. Both are checked before the
//! loop grows without bound: with `time.end`, the step count is known at once; without it, the
//! steps the train needs to clear the track are predicted after the first step from the slowest
//! contact's speed (`(x_end − x) / v / h`), so a train at 0.001 km/h or a step of 1e-12 s is
//! refused at once with what it would cost ([`RunOptions::max_steps`], default
//! [`DEFAULT_MAX_STEPS`]: 1e7 steps, 2.8 h of a passage at 1 ms).
use crate::error::{CosimError, Result};
use crate::fmu::{Slave, Vars};
use crate::master::{Master, Scheme};
use crate::scenario::{steps_for, Scenario};
use fmi::fmi2::schema::Causality;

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

/// Progress of a run: steps done, steps in all (when known), time reached.
pub type Progress<'a> = &'a dyn Fn(u64, Option<u64>, f64);

/// Run options.
pub struct RunOptions<'a> {
    /// Called after every step (e.g. to drive a progress bar).
    pub progress: Option<Progress<'a>>,
    /// The most communication steps a run may take (see the module docs).
    pub max_steps: u64,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions { progress: None, max_steps: DEFAULT_MAX_STEPS }
    }
}

/// The default step budget of a run: 10⁷ steps (a passage lasts a minute: 6·10⁴ steps at 1 ms).
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

/// The budget of a run of `steps` steps recording `columns` values each.
fn check_steps(steps: f64, columns: usize, max_steps: u64, why: &str) -> Result<()> {
    let b = vbi_io::Budget::new("time steps", max_steps as f64).raised_by("--max-steps");
    b.check_times(steps, &[("recorded values", columns as f64)], 8.0)
        .map(|_| ())
        .map_err(|budget| CosimError::TooLong { why: why.into(), budget })
}

/// Without `time.end`, the run stops at most this long after the start (s).
const T_MAX: f64 = 7200.0;

/// The variables recorded by default, where an FMU has them as outputs.
const DEFAULT_RECORD: [&str; 5] = ["midspan.w", "midspan.a", "contact[1].Fz", "car[1].z", "car[1].a"];

fn parameters(sc: &Scenario, slaves: &[Slave]) -> Result<Vec<Vec<(u32, f64)>>> {
    let mut params = Vec::new();
    for (f, s) in sc.fmu.iter().zip(slaves) {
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
    Ok(params)
}

/// Recorded variables: `<instance>.<variable>` names and (slave, value reference) each.
type Recorded = (Vec<String>, Vec<(usize, u32)>);

/// The recorded variables of a scenario.
fn recorded(sc: &Scenario, slaves: &[Slave]) -> Result<Recorded> {
    let names: Vec<String> = if sc.record.variables.is_empty() {
        let outputs = |s: &Slave| {
            DEFAULT_RECORD
                .iter()
                .filter(|c| s.var(c).is_some_and(|x| x.causality == Causality::Output))
                .map(|c| format!("{}.{c}", s.name))
                .collect::<Vec<_>>()
        };
        slaves.iter().flat_map(outputs).collect()
    } else {
        sc.record.variables.clone()
    };
    let mut rec = Vec::new();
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
    Ok((names, rec))
}

/// When the train has left: `track.x_end` of the bridge and every slave's `contact[i].x` outputs.
struct ClearTest {
    x_end: f64,
    contacts: Vec<(usize, Vec<u32>)>,
    buf: Vec<f64>,
}

impl ClearTest {
    /// Without `time.end`: the test (after initialization, when `track.x_end` can be read).
    fn new(m: &mut Master) -> Result<Self> {
        let track_end = m.slaves.iter().enumerate().find_map(|(i, s)| s.var("track.x_end").map(|v| (i, v.vr)));
        let Some((i, vr)) = track_end else {
            return Err(CosimError::invalid(
                "time.end",
                "(none)",
                "is needed: no FMU exposes track.x_end to detect when the train has left",
            ));
        };
        let mut v = [0.0];
        m.get(i, &[vr], &mut v)?;
        let contact_x = |s: &Slave| -> Vec<u32> {
            s.vars()
                .iter()
                .filter(|v| v.causality == Causality::Output && v.name.starts_with("contact[") && v.name.ends_with("].x"))
                .map(|v| v.vr)
                .collect()
        };
        let contacts: Vec<(usize, Vec<u32>)> =
            m.slaves.iter().enumerate().map(|(i, s)| (i, contact_x(s))).filter(|(_, v)| !v.is_empty()).collect();
        if contacts.is_empty() {
            return Err(CosimError::invalid("time.end", "(none)", "is needed: no FMU has contact[i].x outputs"));
        }
        Ok(Self { x_end: v[0], contacts, buf: Vec::new() })
    }

    /// The contacts' positions, smallest first.
    fn min_x(&mut self, m: &mut Master) -> Result<f64> {
        let mut lo = f64::INFINITY;
        for (s, vrs) in &self.contacts {
            self.buf.resize(vrs.len(), 0.0);
            m.get(*s, vrs, &mut self.buf)?;
            lo = self.buf.iter().fold(lo, |a, &b| a.min(b));
        }
        Ok(lo)
    }

    /// Every contact is beyond the end of the track.
    fn clear(&mut self, m: &mut Master) -> Result<bool> {
        for (s, vrs) in &self.contacts {
            self.buf.resize(vrs.len(), 0.0);
            m.get(*s, vrs, &mut self.buf)?;
            if self.buf.iter().any(|x| *x <= self.x_end) {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

fn sample(m: &mut Master, rec: &[(usize, u32)], rows: &mut Vec<Vec<f64>>) -> Result<()> {
    let mut row = vec![m.time];
    let mut v = [0.0];
    for &(s, vr) in rec {
        m.get(s, &[vr], &mut v)?;
        row.push(v[0]);
    }
    rows.push(row);
    Ok(())
}

/// After the first step: how long the slowest contact (at `x0` before it) needs to clear the
/// track, plus the free vibration, checked against the budget before the run goes on.
fn predicted_steps(c: &mut ClearTest, m: &mut Master, x0: f64, sc: &Scenario, columns: usize, max_steps: u64) -> Result<()> {
    let h = sc.time.step;
    let x1 = c.min_x(m)?;
    let v = (x1 - x0) / h;
    let need = (c.x_end - x1) / v / h + steps_for(sc.time.free_vibration, h) as f64;
    if (v.is_nan() || v <= 0.0) && x1 <= c.x_end {
        return Err(CosimError::invalid(
            "time.end",
            "(none)",
            format!("is needed: the slowest contact moves at {v:.3e} m/s, so the train never leaves the bridge"),
        ));
    }
    let why =
        format!("the slowest contact moves at {v:.3e} m/s and is {:.1} m before the end of the track, at time.step = {h} s", c.x_end - x1);
    check_steps(need.max(0.0), columns, max_steps, &why)
}

/// Run a scenario.
pub fn run(sc: &Scenario, opt: &RunOptions) -> Result<RunResult> {
    sc.validate()?;
    let t_wall = std::time::Instant::now();
    let slaves = sc.fmu.iter().map(|f| Slave::load(&f.name, &f.path)).collect::<Result<Vec<_>>>()?;
    let params = parameters(sc, &slaves)?;
    let links = crate::connect::links(sc, &slaves)?;
    let (names, rec) = recorded(sc, &slaves)?;
    let mut m = Master::new(slaves, links, sc.coupling.clone())?;
    m.initialize(sc.time.start, sc.time.step, &params)?;
    // step at which to stop: known from time.end, or set when the train is clear
    let mut stop_at: Option<u64> = sc.steps_to_end();
    let mut clear = if stop_at.is_none() { Some(ClearTest::new(&mut m)?) } else { None };
    let h = sc.time.step;
    // without time.end the run ends when the train is clear, at most T_MAX after the start; with
    // it, at the end (the budget was checked against it)
    let max_steps = if stop_at.is_some() { u64::MAX } else { steps_for(T_MAX, h).min(opt.max_steps.saturating_add(1)) };
    if let Some(n) = stop_at {
        let why = format!("time.end = {} s at time.step = {h} s", sc.time.end.unwrap_or(0.0));
        check_steps(n as f64, rec.len() + 1, opt.max_steps, &why)?;
    }
    let mut x_start = match clear.as_mut() {
        Some(c) => Some(c.min_x(&mut m)?),
        None => None,
    };
    let mut columns = vec!["time".to_string()];
    columns.extend(names.iter().cloned());
    let (mut rows, mut iterations, mut residuals) = (Vec::new(), Vec::new(), Vec::new());
    sample(&mut m, &rec, &mut rows)?;
    let t_loop = std::time::Instant::now();
    while stop_at.is_none_or(|n| m.steps() < n) {
        if m.steps() >= max_steps {
            if max_steps > opt.max_steps {
                check_steps(max_steps as f64, rec.len() + 1, opt.max_steps, "the train has not left the bridge")?;
            }
            return Err(CosimError::NeverClear { t_max: T_MAX });
        }
        let st = m.step()?;
        iterations.push(st.iterations);
        residuals.push(st.residual);
        sample(&mut m, &rec, &mut rows)?;
        if let (Some(c), Some(x0)) = (clear.as_mut(), x_start.take()) {
            predicted_steps(c, &mut m, x0, sc, rec.len() + 1, opt.max_steps)?;
        }
        if let Some(c) = clear.as_mut().filter(|_| stop_at.is_none()) {
            if c.clear(&mut m)? {
                stop_at = Some(m.steps() + steps_for(sc.time.free_vibration, h));
            }
        }
        if let Some(p) = opt.progress {
            p(m.steps(), stop_at, m.time);
        }
    }
    let loop_s = t_loop.elapsed().as_secs_f64();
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
