//! The co-simulation master: couples slaves by connections, knowing only the interface contract.
//!
//! ## Connections
//! By default every output of one slave is connected to the input **of the same name** of another
//! (`contact[i].Fz` of the train → `contact[i].Fz` of the bridge, `contact[i].z` of the bridge →
//! `contact[i].z` of the train, …). Inputs without a source keep their start values (a bridge
//! channel beyond the train's last axle stays off the track and unloaded).
//!
//! ## Schemes (per macro step t → t + h, inputs are end-of-step values, `docs/interface.md`)
//! * **Strong** (implicit, Gauss–Seidel with rollback): save every slave's state
//!   (`fmi2GetFMUstate`); predict the inputs `u` of the first slave (linear extrapolation of the
//!   last two converged steps); then iterate: restore states (from the 2nd iterate on), step slave 1
//!   with `u`, pass its outputs, step slave 2, read back `ũ` (the first slave's inputs). Converged
//!   when `|ũᵢ − uᵢ| ≤ atolᵢ + rtol·|ũᵢ|` for every coupled value; otherwise
//!   `u ← u + ω (ũ − u)` with Aitken's dynamic ω (scaled by the tolerances so that N and m
//!   mix), or a constant ω. Trial steps pass `noSetFMUStatePriorToCurrentPoint = false`.
//! * **Weak** Jacobi (every slave steps with the outputs at t) or Gauss–Seidel (slave 2 uses slave 1's
//!   new outputs), no iteration.
use crate::fmu::Slave;
use anyhow::{bail, Result};
use fmi::fmi2::schema::Causality;

/// Coupling scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Iterative Gauss–Seidel with rollback.
    Strong,
    /// Explicit Jacobi.
    WeakJacobi,
    /// Explicit Gauss–Seidel.
    WeakGaussSeidel,
}

/// Relaxation of the strong scheme.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Relaxation {
    /// Aitken's dynamic relaxation starting from `omega`.
    Aitken,
    /// Constant `omega`.
    Constant,
}

/// Coupling settings.
#[derive(Debug, Clone, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Coupling {
    /// Scheme.
    pub scheme: Scheme,
    /// Relaxation (strong only).
    pub relaxation: Relaxation,
    /// Initial (Aitken) or constant relaxation factor.
    pub omega: f64,
    /// Maximum iterations per step (strong only).
    pub max_iterations: usize,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerances by variable-name suffix (e.g. ".Fz" = 1e-3); the longest matching suffix wins.
    pub atol: std::collections::BTreeMap<String, f64>,
    /// Absolute tolerance for names matching no suffix.
    pub atol_default: f64,
    /// Predictor for the first iterate: "extrapolate" (linear) or "hold".
    pub predictor: String,
}

impl Default for Coupling {
    fn default() -> Self {
        let mut atol = std::collections::BTreeMap::new();
        atol.insert(".Fz".into(), 1e-4);
        atol.insert(".x".into(), 1e-9);
        atol.insert(".z".into(), 1e-13);
        atol.insert(".vz".into(), 1e-11);
        atol.insert(".az".into(), 1e-9);
        Self {
            scheme: Scheme::Strong,
            relaxation: Relaxation::Aitken,
            omega: 1.0,
            max_iterations: 50,
            rtol: 1e-10,
            atol,
            atol_default: 1e-10,
            predictor: "extrapolate".into(),
        }
    }
}

impl Coupling {
    /// Check the settings.
    pub fn validate(&self) -> Result<()> {
        if !(self.omega.is_finite() && self.omega > 0.0 && self.omega <= 2.0) {
            bail!("coupling.omega = {} must be in (0, 2]", self.omega);
        }
        if self.max_iterations == 0 {
            bail!("coupling.max_iterations must be >= 1");
        }
        if !(self.rtol.is_finite() && self.rtol >= 0.0 && self.atol_default.is_finite() && self.atol_default >= 0.0) {
            bail!("coupling.rtol and coupling.atol_default must be finite and >= 0");
        }
        for (k, v) in &self.atol {
            if !(v.is_finite() && *v >= 0.0) {
                bail!("coupling.atol.\"{k}\" = {v} must be finite and >= 0");
            }
        }
        if self.predictor != "extrapolate" && self.predictor != "hold" {
            bail!("coupling.predictor = '{}' must be 'extrapolate' or 'hold'", self.predictor);
        }
        Ok(())
    }

    fn atol_for(&self, name: &str) -> f64 {
        self.atol
            .iter()
            .filter(|(k, _)| name.ends_with(k.as_str()))
            .max_by_key(|(k, _)| k.len())
            .map(|(_, v)| *v)
            .unwrap_or(self.atol_default)
    }
}

/// A link: output `src_vr` of slave `src` feeds input `dst_vr` of slave `dst`.
#[derive(Debug, Clone)]
pub struct Link {
    /// Source slave index.
    pub src: usize,
    /// Source value reference.
    pub src_vr: u32,
    /// Destination slave index.
    pub dst: usize,
    /// Destination value reference.
    pub dst_vr: u32,
    /// Variable name (same on both sides).
    pub name: String,
}

/// Connect outputs to inputs of the same name.
pub fn connect_by_name(slaves: &[Slave]) -> Vec<Link> {
    let mut links = Vec::new();
    for (d, ds) in slaves.iter().enumerate() {
        for v in ds.vars.iter().filter(|v| v.causality == Causality::Input) {
            for (s, ss) in slaves.iter().enumerate() {
                if s == d {
                    continue;
                }
                if let Some(o) = ss.var(&v.name).filter(|o| o.causality == Causality::Output) {
                    links.push(Link { src: s, src_vr: o.vr, dst: d, dst_vr: v.vr, name: v.name.clone() });
                }
            }
        }
    }
    links
}

/// Per-step statistics.
#[derive(Debug, Clone, Copy, Default)]
pub struct StepStats {
    /// Iterations used.
    pub iterations: usize,
    /// Final normalised residual (max over values of |ũ−u| / (atol + rtol|ũ|)); ≤ 1 when converged.
    pub residual: f64,
}

/// The coupled system.
pub struct Master {
    /// Slaves, in Gauss–Seidel order.
    pub slaves: Vec<Slave>,
    links: Vec<Link>,
    /// Settings.
    pub coupling: Coupling,
    // per destination slave: (vrs, link indices)
    into: Vec<(Vec<u32>, Vec<usize>)>,
    // per source slave: (vrs read, link indices)
    from: Vec<(Vec<u32>, Vec<usize>)>,
    values: Vec<f64>, // current value of every link (as last read from its source)
    history: Vec<Vec<f64>>,
    atol: Vec<f64>,
    buf: Vec<f64>,
    /// Current time.
    pub time: f64,
}

impl Master {
    /// Build from slaves and links.
    pub fn new(slaves: Vec<Slave>, links: Vec<Link>, coupling: Coupling) -> Result<Self> {
        coupling.validate()?;
        if slaves.len() != 2 && coupling.scheme == Scheme::Strong {
            bail!("the strong scheme couples exactly two FMUs (got {})", slaves.len());
        }
        let n = slaves.len();
        let mut into = vec![(Vec::new(), Vec::new()); n];
        let mut from = vec![(Vec::new(), Vec::new()); n];
        for (k, l) in links.iter().enumerate() {
            into[l.dst].0.push(l.dst_vr);
            into[l.dst].1.push(k);
            from[l.src].0.push(l.src_vr);
            from[l.src].1.push(k);
        }
        let atol = links.iter().map(|l| coupling.atol_for(&l.name)).collect();
        let nl = links.len();
        Ok(Self { slaves, links, coupling, into, from, values: vec![0.0; nl], history: vec![], atol, buf: vec![], time: 0.0 })
    }

    /// The links.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    fn read(&mut self, s: usize) -> Result<()> {
        let (vrs, idx) = (&self.from[s].0, &self.from[s].1);
        self.buf.resize(vrs.len(), 0.0);
        self.slaves[s].get(vrs, &mut self.buf, self.time)?;
        for (k, &li) in idx.iter().enumerate() {
            self.values[li] = self.buf[k];
        }
        Ok(())
    }

    fn write(&mut self, d: usize) -> Result<()> {
        let (vrs, idx) = (&self.into[d].0, &self.into[d].1);
        self.buf.clear();
        self.buf.extend(idx.iter().map(|&li| self.values[li]));
        let b = std::mem::take(&mut self.buf);
        let r = self.slaves[d].set(vrs, &b);
        self.buf = b;
        r
    }

    /// Initialise: parameters, initialization mode, initial exchange, exit.
    pub fn initialize(&mut self, t0: f64, params: &[Vec<(u32, f64)>]) -> Result<()> {
        self.time = t0;
        for (s, p) in self.slaves.iter_mut().zip(params) {
            s.setup(t0, p)?;
        }
        // initial exchange in initialization mode (outputs of the last slave first, as in the loop)
        for _ in 0..2 {
            for s in (0..self.slaves.len()).rev() {
                self.read(s)?;
            }
            for d in 0..self.slaves.len() {
                self.write(d)?;
            }
        }
        for s in self.slaves.iter_mut() {
            s.exit_init()?;
        }
        for s in 0..self.slaves.len() {
            self.read(s)?;
        }
        self.history.push(self.values.clone());
        Ok(())
    }

    /// Values of the links into slave 0 (the iterated interface variables).
    fn u0(&self) -> Vec<f64> {
        self.into[0].1.iter().map(|&li| self.values[li]).collect()
    }

    /// One macro step.
    pub fn step(&mut self, h: f64) -> Result<StepStats> {
        let t = self.time;
        let st = match self.coupling.scheme {
            Scheme::WeakJacobi => {
                for d in 0..self.slaves.len() {
                    self.write(d)?;
                }
                for s in 0..self.slaves.len() {
                    self.slaves[s].step(t, h, true)?;
                }
                for s in 0..self.slaves.len() {
                    self.read(s)?;
                }
                StepStats { iterations: 1, residual: 0.0 }
            }
            Scheme::WeakGaussSeidel => {
                for s in 0..self.slaves.len() {
                    self.write(s)?;
                    self.slaves[s].step(t, h, true)?;
                    self.read(s)?;
                }
                StepStats { iterations: 1, residual: 0.0 }
            }
            Scheme::Strong => self.strong_step(t, h)?,
        };
        self.time = t + h;
        self.history.push(self.values.clone());
        if self.history.len() > 2 {
            self.history.remove(0);
        }
        Ok(st)
    }

    fn strong_step(&mut self, t: f64, h: f64) -> Result<StepStats> {
        for s in self.slaves.iter_mut() {
            s.save()?;
        }
        let idx0: Vec<usize> = self.into[0].1.clone();
        // predictor
        let mut u: Vec<f64> = if self.coupling.predictor == "extrapolate" && self.history.len() == 2 {
            idx0.iter().map(|&li| 2.0 * self.history[1][li] - self.history[0][li]).collect()
        } else {
            self.u0()
        };
        let mut prev_r: Option<Vec<f64>> = None;
        let mut omega = self.coupling.omega;
        for it in 1..=self.coupling.max_iterations {
            if it > 1 {
                for s in self.slaves.iter_mut() {
                    s.restore()?;
                }
            }
            for (k, &li) in idx0.iter().enumerate() {
                self.values[li] = u[k];
            }
            self.write(0)?;
            self.slaves[0].step(t, h, false)?;
            self.read(0)?;
            self.write(1)?;
            self.slaves[1].step(t, h, false)?;
            self.read(1)?;
            let ut = self.u0();
            // normalised residual
            let mut r = vec![0.0; u.len()];
            let mut res = 0.0f64;
            let mut worst = 0;
            for k in 0..u.len() {
                let scale = self.atol[idx0[k]] + self.coupling.rtol * ut[k].abs();
                let d = ut[k] - u[k];
                r[k] = if scale > 0.0 {
                    d / scale
                } else if d == 0.0 {
                    0.0
                } else {
                    f64::INFINITY
                };
                if !r[k].is_finite() {
                    bail!("interface residual is not finite at t = {} s, iteration {it} ('{}')", t + h, self.links[idx0[k]].name);
                }
                if r[k].abs() > res {
                    res = r[k].abs();
                    worst = k;
                }
            }
            if res <= 1.0 {
                // accept: the slaves hold the step computed with inputs u; report the outputs ũ
                return Ok(StepStats { iterations: it, residual: res });
            }
            if it == self.coupling.max_iterations {
                bail!(
                    "strong coupling did not converge at t = {:.6} s: after iteration {it} the residual is {res:.3e} × tolerance on '{}' ({} vs {})",
                    t + h,
                    self.links[idx0[worst]].name,
                    ut[worst],
                    u[worst]
                );
            }
            if self.coupling.relaxation == Relaxation::Aitken {
                if let Some(pr) = &prev_r {
                    let mut num = 0.0;
                    let mut den = 0.0;
                    for k in 0..r.len() {
                        let dr = r[k] - pr[k];
                        num += pr[k] * dr;
                        den += dr * dr;
                    }
                    if den > 0.0 {
                        omega = -omega * num / den;
                    }
                    if !omega.is_finite() || omega == 0.0 {
                        omega = self.coupling.omega;
                    }
                }
            }
            for k in 0..u.len() {
                u[k] += omega * (ut[k] - u[k]);
            }
            prev_r = Some(r);
        }
        unreachable!("loop returns or bails")
    }

    /// Read outputs of a slave by value reference.
    pub fn get(&mut self, s: usize, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        let t = self.time;
        self.slaves[s].get(vrs, out, t)
    }

    /// Terminate all.
    pub fn terminate(&mut self) -> Result<()> {
        for s in self.slaves.iter_mut() {
            s.terminate()?;
        }
        Ok(())
    }
}
