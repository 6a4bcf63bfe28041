//! The co-simulation master: couples any number of slaves by links, knowing only the interface
//! contract.
//!
//! ## Links
//! A [`Link`] feeds an output of one slave into an input of another. [`crate::run`] makes them from
//! the scenario: by default every output is connected to the input **of the same name** of another
//! FMU (`contact[i].Fz` of the train → `contact[i].Fz` of the bridge, `contact[i].z` of the bridge
//! → `contact[i].z` of the train, …), plus explicit `[[connection]]` entries (single variables or
//! channel ranges) for FMUs whose names or channels differ. Inputs without a source keep their
//! start values (a bridge channel beyond the train's last axle stays off the track and unloaded).
//!
//! ## Schemes (per macro step t_k → t_{k+1}, inputs are end-of-step values, `docs/interface.md`)
//! * **Strong** (implicit, block Gauss–Seidel with rollback): the slaves step in the scenario's
//!   order; a link whose source comes at or after its destination in that order is a **back link**
//!   (the train's forces into the bridge): its value is not known when the destination steps, so it
//!   is the unknown `u` of a fixed-point problem `u = H(u)`. Per step: save every slave's state
//!   (`fmi2GetFMUstate`); predict `u` (quadratic extrapolation through the last three converged
//!   steps, by default); then iterate: restore all states (from the 2nd iterate on), step the
//!   slaves in order, each with the newest values of its inputs (forward links from this pass,
//!   back links from `u`), and read back `ũ = H(u)`. Converged when
//!   `|ũᵢ − uᵢ| ≤ atolᵢ + rtol·|ũᵢ|` for every back-link value; otherwise `u ← u + ω (ũ − u)` with
//!   Aitken's dynamic ω (on tolerance-scaled residuals, so forces and metres mix), a constant ω,
//!   or IQN-ILS. Trial steps pass `noSetFMUStatePriorToCurrentPoint = false`. With two slaves
//!   (bridge, train) this is the classic interface iteration on the contact forces.
//! * **Weak** Jacobi (every slave steps with the outputs at t_k) or Gauss–Seidel (each slave uses
//!   the newest outputs of the slaves before it), no iteration.
//!
//! ## Time grid
//! Communication points are `t_k = t₀ + k·Δt` (never a running sum), and step k passes
//! `h = t_{k+1} − t_k` to fmi2DoStep, so that the FMU's own clock lands on the grid.
//!
//! ## Divergence
//! After every step the coupled values are watched by [`crate::divergence::Watch`]; geometric
//! growth by orders of magnitude against the run's own scale stops the run with
//! [`CosimError::Diverged`] (an unstable weak coupling, typically).
use crate::divergence::Watch;
use crate::error::{CosimError, Result};
use crate::fmu::Slave;

/// Coupling scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Iterative block Gauss–Seidel with rollback.
    Strong,
    /// Explicit Jacobi.
    WeakJacobi,
    /// Explicit Gauss–Seidel.
    WeakGaussSeidel,
}

/// Acceleration of the strong scheme's fixed-point iteration `u ← H(u)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Relaxation {
    /// Interface quasi-Newton with inverse Jacobian from a least-squares model (IQN-ILS,
    /// Degroote et al. 2009), reusing the secant information of the last `reuse` steps.
    IqnIls,
    /// Aitken's dynamic relaxation starting from `omega`.
    Aitken,
    /// Constant `omega`.
    Constant,
}

/// Predictor of the strong scheme's first iterate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Predictor {
    /// Quadratic extrapolation through the last three converged steps.
    Quadratic,
    /// Linear extrapolation through the last two.
    Extrapolate,
    /// The last converged value.
    Hold,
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
    /// IQN-ILS: number of past steps whose secant pairs are reused.
    pub reuse: usize,
    /// Predictor for the first iterate.
    pub predictor: Predictor,
}

impl Default for Coupling {
    fn default() -> Self {
        // by suffix; the 3D contract's lateral force, roll moment, lateral motion and roll
        // take their vertical counterparts' values
        let atol = [
            (".Fz", 1e-3),
            (".x", 1e-9),
            (".z", 1e-13),
            (".vz", 1e-11),
            (".az", 1e-9),
            (".Fy", 1e-3),
            (".Mx", 1e-3),
            (".y", 1e-13),
            (".vy", 1e-11),
            (".ay", 1e-9),
            (".rx", 1e-13),
            (".vrx", 1e-11),
            (".arx", 1e-9),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        Self {
            scheme: Scheme::Strong,
            relaxation: Relaxation::Aitken,
            omega: 1.0,
            max_iterations: 50,
            rtol: 1e-8,
            atol,
            atol_default: 1e-10,
            reuse: 8,
            predictor: Predictor::Quadratic,
        }
    }
}

impl Coupling {
    /// Check the settings.
    pub fn validate(&self) -> Result<()> {
        if !(self.omega.is_finite() && self.omega > 0.0 && self.omega <= 2.0) {
            return Err(CosimError::invalid("coupling.omega", self.omega, "must be in (0, 2]"));
        }
        if self.max_iterations == 0 {
            return Err(CosimError::invalid("coupling.max_iterations", 0, "must be >= 1"));
        }
        if !(self.rtol.is_finite() && self.rtol >= 0.0) {
            return Err(CosimError::invalid("coupling.rtol", self.rtol, "must be finite and >= 0"));
        }
        if !(self.atol_default.is_finite() && self.atol_default >= 0.0) {
            return Err(CosimError::invalid("coupling.atol_default", self.atol_default, "must be finite and >= 0"));
        }
        for (k, v) in &self.atol {
            if !(v.is_finite() && *v >= 0.0) {
                return Err(CosimError::invalid(format!("coupling.atol.\"{k}\""), v, "must be finite and >= 0"));
            }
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
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Link {
    /// Source slave index.
    pub src: usize,
    /// Source value reference.
    pub src_vr: u32,
    /// Destination slave index.
    pub dst: usize,
    /// Destination value reference.
    pub dst_vr: u32,
    /// `<instance>.<variable>` of the source output (tolerances are chosen by its suffix).
    pub name: String,
    /// `<instance>.<variable>` of the destination input.
    pub dst_name: String,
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
    /// Per destination slave: (input vrs, link indices), in link order.
    into: Vec<(Vec<u32>, Vec<usize>)>,
    /// Per source slave: (output vrs read, link indices), in link order.
    from: Vec<(Vec<u32>, Vec<usize>)>,
    /// Current value of every link (as last read from its source, converged).
    values: Vec<f64>,
    /// Value of every link in the current iterate of the strong scheme.
    cur: Vec<f64>,
    /// The back links (source at or after destination in the order): the strong scheme's unknowns
    /// `u`, ordered by destination slave, then link order.
    back: Vec<usize>,
    /// The positions of `back` in the link vector (gathered and scattered as one slice when
    /// contiguous, as they are for two FMUs connected in order).
    back_at: Positions,
    /// Per slave: the positions of its inputs and of its outputs in the link vector.
    into_at: Vec<Positions>,
    from_at: Vec<Positions>,
    /// The last (up to three) converged values of `u`, oldest first (the predictor's data).
    history: Vec<Vec<f64>>,
    // iteration work vectors (over `back`)
    w_u: Vec<f64>,
    w_ut: Vec<f64>,
    w_r: Vec<f64>,
    w_pr: Vec<f64>,
    iqn: Iqn,
    step_count: usize,
    last_omega: Option<f64>,
    /// Absolute tolerances of the links, in the order of `links`.
    atol: Vec<f64>,
    /// Tolerances of the back links, in the order of `back`.
    atol_u: Vec<f64>,
    buf: Vec<f64>,
    watch: Watch,
    t0: f64,
    h: f64,
    k: u64,
    initialized: bool,
    /// Current time, `t₀ + k·Δt`.
    pub time: f64,
}

impl Master {
    /// Build from slaves (in stepping order) and links.
    pub fn new(slaves: Vec<Slave>, links: Vec<Link>, coupling: Coupling) -> Result<Self> {
        coupling.validate()?;
        let n = slaves.len();
        let mut into = vec![(Vec::new(), Vec::new()); n];
        let mut from = vec![(Vec::new(), Vec::new()); n];
        for (k, l) in links.iter().enumerate() {
            if l.src == l.dst {
                return Err(CosimError::SelfLink {
                    context: "connections".into(),
                    instance: slaves[l.src].name.clone(),
                    variable: format!("{} → {}", l.name, l.dst_name),
                });
            }
            into[l.dst].0.push(l.dst_vr);
            into[l.dst].1.push(k);
            from[l.src].0.push(l.src_vr);
            from[l.src].1.push(k);
        }
        let atol: Vec<f64> = links.iter().map(|l| coupling.atol_for(&l.name)).collect();
        let nl = links.len();
        let back: Vec<usize> = into.iter().flat_map(|(_, idx)| idx.iter().copied().filter(|&li| links[li].src >= links[li].dst)).collect();
        let back_at = Positions::new(back.clone());
        let into_at = into.iter().map(|(_, idx)| Positions::new(idx.clone())).collect();
        let from_at = from.iter().map(|(_, idx)| Positions::new(idx.clone())).collect();
        let atol_u: Vec<f64> = back.iter().map(|&li| atol[li]).collect();
        let nu = back.len();
        // divergence groups: (source instance, field)
        let mut keys: Vec<(usize, String)> = Vec::new();
        let group_of = links
            .iter()
            .map(|l| {
                let var = l.name.split_once('.').map(|x| x.1).unwrap_or(&l.name);
                let key = (l.src, Watch::field(var).to_string());
                match keys.iter().position(|k| *k == key) {
                    Some(g) => g,
                    None => {
                        keys.push(key);
                        keys.len() - 1
                    }
                }
            })
            .collect();
        Ok(Self {
            slaves,
            links,
            coupling,
            into,
            from,
            values: vec![0.0; nl],
            cur: vec![0.0; nl],
            back,
            back_at,
            into_at,
            from_at,
            history: vec![],
            w_u: vec![0.0; nu],
            w_ut: vec![0.0; nu],
            w_r: vec![0.0; nu],
            w_pr: vec![0.0; nu],
            iqn: Iqn::default(),
            step_count: 0,
            last_omega: None,
            atol_u,
            buf: vec![],
            watch: Watch::new(group_of, &atol),
            atol,
            t0: 0.0,
            h: 0.0,
            k: 0,
            initialized: false,
            time: 0.0,
        })
    }

    /// The links, in the order given.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Steps made since the start.
    pub fn steps(&self) -> u64 {
        self.k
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

    /// Initialise: parameters, initialization mode, initial exchange, exit. Communication points
    /// are then `t₀ + k·h`.
    pub fn initialize(&mut self, t0: f64, h: f64, params: &[Vec<(u32, f64)>]) -> Result<()> {
        if !(h.is_finite() && h > 0.0) {
            return Err(CosimError::invalid("time.step", h, "must be > 0"));
        }
        (self.t0, self.h, self.k, self.time) = (t0, h, 0, t0);
        for (s, p) in self.slaves.iter_mut().zip(params) {
            s.setup(t0, p)?;
        }
        // Initial exchange in initialization mode, iterated to a fixed point: the start-time outputs
        // can depend on the other side's (e.g. the rail acceleration under a train standing on the
        // bridge depends on the wheel forces, which depend on it through the wheel inertia).
        let mut prev = vec![f64::NAN; self.values.len()];
        let passes = self.coupling.max_iterations.max(2);
        let mut converged = false;
        for _ in 0..passes {
            for s in (0..self.slaves.len()).rev() {
                self.read(s)?;
            }
            for d in 0..self.slaves.len() {
                self.write(d)?;
            }
            let done = self.values.iter().zip(&prev).zip(&self.atol).all(|((v, p), a)| (v - p).abs() <= a + self.coupling.rtol * v.abs());
            prev.copy_from_slice(&self.values);
            if done {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(CosimError::InitNotConverged { passes });
        }
        for s in self.slaves.iter_mut() {
            s.exit_init()?;
        }
        for s in 0..self.slaves.len() {
            self.read(s)?;
        }
        self.push_history();
        self.watch.observe(&self.values);
        self.initialized = true;
        Ok(())
    }

    /// One macro step, t_k → t_{k+1} = t₀ + (k+1)·h.
    pub fn step(&mut self) -> Result<StepStats> {
        if !self.initialized {
            return Err(CosimError::NotInitialized);
        }
        let t = self.time;
        let t1 = self.t0 + (self.k + 1) as f64 * self.h;
        let h = t1 - t;
        let st = match self.coupling.scheme {
            Scheme::WeakJacobi => {
                for d in 0..self.slaves.len() {
                    self.write(d)?;
                }
                for s in 0..self.slaves.len() {
                    self.slaves[s].step(t, h, true)?;
                }
                self.time = t1;
                for s in 0..self.slaves.len() {
                    self.read(s)?;
                }
                StepStats { iterations: 1, residual: 0.0 }
            }
            Scheme::WeakGaussSeidel => {
                self.time = t1;
                for s in 0..self.slaves.len() {
                    self.write(s)?;
                    self.slaves[s].step(t, h, true)?;
                    self.read(s)?;
                }
                StepStats { iterations: 1, residual: 0.0 }
            }
            Scheme::Strong => {
                let st = self.strong_step(t, h)?;
                self.push_history();
                st
            }
        };
        self.time = t1;
        self.k += 1;
        if let Some(d) = self.watch.observe(&self.values) {
            let l = &self.links[d.link];
            let advice = match self.coupling.scheme {
                Scheme::Strong => "a slave or the coupled system is unstable at this step size: try a smaller time.step".to_string(),
                _ => format!(
                    "{} coupling is unstable here: use coupling.scheme = \"strong\" or a smaller time.step (now {} s)",
                    if self.coupling.scheme == Scheme::WeakJacobi { "weak Jacobi" } else { "weak Gauss–Seidel" },
                    self.h
                ),
            };
            return Err(CosimError::Diverged {
                t: t1,
                variable: l.name.clone(),
                from: d.from,
                to: d.to,
                since: self.t0 + d.since_step as f64 * self.h,
                steps_per_decade: d.steps_per_decade as f64,
                advice,
            });
        }
        Ok(st)
    }

    /// Append the current `u` (the back links' values) to the predictor's history.
    fn push_history(&mut self) {
        let mut h = if self.history.len() < 3 { vec![0.0; self.back.len()] } else { self.history.remove(0) };
        for (x, &li) in h.iter_mut().zip(&self.back) {
            *x = self.values[li];
        }
        self.history.push(h);
    }

    fn predict(&self, u: &mut [f64]) {
        let (hs, n) = (&self.history, self.history.len());
        let order = match self.coupling.predictor {
            Predictor::Quadratic => n.min(3),
            Predictor::Extrapolate => n.min(2),
            Predictor::Hold => 1,
        };
        match order {
            3 => {
                for (((x, &a), &b), &c) in u.iter_mut().zip(&hs[n - 1]).zip(&hs[n - 2]).zip(&hs[n - 3]) {
                    *x = 3.0 * a - 3.0 * b + c;
                }
            }
            2 => {
                for ((x, &a), &b) in u.iter_mut().zip(&hs[n - 1]).zip(&hs[n - 2]) {
                    *x = 2.0 * a - b;
                }
            }
            _ => u.copy_from_slice(&hs[n - 1]),
        }
    }

    fn strong_step(&mut self, t: f64, h: f64) -> Result<StepStats> {
        for s in self.slaves.iter_mut() {
            s.save()?;
        }
        let n0 = self.back.len();
        let (mut u, mut ut, mut r, mut pr) =
            (std::mem::take(&mut self.w_u), std::mem::take(&mut self.w_ut), std::mem::take(&mut self.w_r), std::mem::take(&mut self.w_pr));
        self.predict(&mut u);
        // Aitken: start from the factor the previous step ended with (the interface operator changes
        // slowly from step to step); the first step starts from `omega`
        let mut omega = if self.coupling.relaxation == Relaxation::Aitken {
            self.last_omega.unwrap_or(self.coupling.omega)
        } else {
            self.coupling.omega
        };
        let mut out = None;
        self.step_count += 1;
        let step_id = self.step_count;
        // fixed scaling of this step for the least squares: the tolerance at the predicted values
        let scale: Vec<f64> = if self.coupling.relaxation == Relaxation::IqnIls {
            (0..n0).map(|k| self.atol_u[k] + self.coupling.rtol * u[k].abs()).collect()
        } else {
            Vec::new()
        };
        let mut prev: Option<(Vec<f64>, Vec<f64>)> = None; // (r, ũ) of the previous iterate
        for it in 1..=self.coupling.max_iterations {
            let res = match self.iterate(it, t, h, &u, &mut ut, &mut r) {
                Ok(x) => x,
                Err(e) => {
                    out = Some(Err(e));
                    break;
                }
            };
            if res <= 1.0 {
                // accept: the slaves hold the step computed with inputs u; the outputs read are ũ
                self.values.copy_from_slice(&self.cur);
                if it > 2 {
                    self.last_omega = Some(omega.clamp(0.05, 1.5));
                }
                out = Some(Ok(StepStats { iterations: it, residual: res }));
                break;
            }
            if it == self.coupling.max_iterations {
                let worst = r.iter().position(|x| x.abs() == res).unwrap_or(0);
                let li = self.back[worst];
                out = Some(Err(CosimError::NotConverged {
                    t: t + h,
                    iteration: it,
                    residual: res,
                    variable: self.links[li].name.clone(),
                    value: ut[worst],
                    previous: u[worst],
                }));
                break;
            }
            if self.coupling.relaxation == Relaxation::IqnIls {
                self.iqn_update(&mut u, &ut, &scale, &mut prev, step_id, omega);
                continue;
            }
            if self.coupling.relaxation == Relaxation::Aitken && it > 1 {
                omega = self.aitken(omega, &r, &pr);
            }
            for (x, &y) in u.iter_mut().zip(ut.iter()) {
                *x += omega * (y - *x);
            }
            std::mem::swap(&mut r, &mut pr);
        }
        (self.w_u, self.w_ut, self.w_r, self.w_pr) = (u, ut, r, pr);
        out.unwrap_or(Err(CosimError::NotInitialized))
    }

    /// IQN-ILS: the next iterate from the secant pairs (relaxation with ω while there are none).
    fn iqn_update(
        &mut self,
        u: &mut [f64],
        ut: &[f64],
        scale: &[f64],
        prev: &mut Option<(Vec<f64>, Vec<f64>)>,
        step_id: usize,
        omega: f64,
    ) {
        let n0 = u.len();
        let rr: Vec<f64> = (0..n0).map(|k| ut[k] - u[k]).collect();
        if let Some((pr_, pu)) = prev.take() {
            let dr: Vec<f64> = (0..n0).map(|k| (rr[k] - pr_[k]) / scale[k]).collect();
            let dx: Vec<f64> = (0..n0).map(|k| ut[k] - pu[k]).collect();
            self.iqn.push(dr, dx, step_id, self.coupling.reuse);
        }
        let rs: Vec<f64> = (0..n0).map(|k| rr[k] / scale[k]).collect();
        match self.iqn.update(&rs) {
            Some(dx) => {
                for k in 0..n0 {
                    u[k] = ut[k] + dx[k];
                }
            }
            None => {
                for k in 0..n0 {
                    u[k] += omega * (ut[k] - u[k]);
                }
            }
        }
        *prev = Some((rr, ut.to_vec()));
    }

    /// Aitken's update of the relaxation factor from the current and previous scaled residuals.
    fn aitken(&self, omega: f64, r: &[f64], pr: &[f64]) -> f64 {
        let (num, den) = aitken_sums(r, pr);
        let mut w = omega;
        if den > 0.0 {
            w = -omega * num / den;
        }
        if !w.is_finite() || w == 0.0 {
            w = self.coupling.omega;
        }
        w
    }

    /// One block Gauss–Seidel pass with the back links at `u`: steps every slave in order with the
    /// newest values of its inputs, fills ũ (the back links' new values) and the normalised
    /// residual, returns max |residual|. `values` is updated when the step is accepted.
    fn iterate(&mut self, it: usize, t: f64, h: f64, u: &[f64], ut: &mut [f64], r: &mut [f64]) -> Result<f64> {
        if it > 1 {
            for s in self.slaves.iter_mut() {
                s.restore()?;
            }
        }
        // the iterate u in the link vector first: a back link's destination steps before its
        // source, so every slave reads u there and the newest outputs of the slaves before it
        // elsewhere; inputs and outputs move as slices where their links are contiguous
        self.back_at.scatter(u, &mut self.cur);
        let mut buf = std::mem::take(&mut self.buf);
        for s in 0..self.slaves.len() {
            match self.into_at[s].slice(&self.cur) {
                Some(v) => self.slaves[s].set(&self.into[s].0, v)?,
                None => {
                    buf.resize(self.into[s].0.len(), 0.0);
                    self.into_at[s].gather(&self.cur, &mut buf);
                    self.slaves[s].set(&self.into[s].0, &buf)?;
                }
            }
            self.slaves[s].step(t, h, false)?;
            match self.from_at[s].slice_mut(&mut self.cur) {
                Some(v) => self.slaves[s].get(&self.from[s].0, v, t + h)?,
                None => {
                    buf.resize(self.from[s].0.len(), 0.0);
                    self.slaves[s].get(&self.from[s].0, &mut buf, t + h)?;
                    self.from_at[s].scatter(&buf, &mut self.cur);
                }
            }
        }
        self.buf = buf;
        self.back_at.gather(&self.cur, ut);
        // branch-free (vectorises); a zero tolerance with a zero difference gives 0/0, sorted out below
        let rtol = self.coupling.rtol;
        for (((rk, &a), &b), &tol) in r.iter_mut().zip(ut.iter()).zip(u).zip(&self.atol_u) {
            *rk = (a - b) / (tol + rtol * a.abs());
        }
        let (mut res, finite) = max_abs_and_finite(r);
        if !finite {
            for k in 0..u.len() {
                if r[k].is_finite() {
                    continue;
                }
                let name = self.links[self.back[k]].name.clone();
                if ut[k] == u[k] {
                    r[k] = 0.0;
                } else if self.atol_u[k] + rtol * ut[k].abs() == 0.0 {
                    return Err(CosimError::ZeroTolerance { variable: name });
                } else {
                    return Err(CosimError::NonFiniteResidual { t: t + h, iteration: it, variable: name });
                }
            }
            res = r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        }
        Ok(res)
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

/// Positions in a vector of link values: contiguous (`start..start + n`, moved as one slice) or
/// scattered.
#[derive(Debug, Clone)]
struct Positions {
    idx: Vec<usize>,
    start: Option<usize>,
}

impl Positions {
    fn new(idx: Vec<usize>) -> Self {
        let contiguous = idx.windows(2).all(|w| w[1] == w[0] + 1);
        let start = if contiguous { Some(idx.first().copied().unwrap_or(0)) } else { None };
        Positions { idx, start }
    }

    /// The values at the positions, as a slice of `v` when they are contiguous.
    fn slice<'a>(&self, v: &'a [f64]) -> Option<&'a [f64]> {
        self.start.map(|s| &v[s..s + self.idx.len()])
    }

    fn slice_mut<'a>(&self, v: &'a mut [f64]) -> Option<&'a mut [f64]> {
        self.start.map(|s| &mut v[s..s + self.idx.len()])
    }

    /// `dst[k] = src[idx[k]]`.
    fn gather(&self, src: &[f64], dst: &mut [f64]) {
        match self.slice(src) {
            Some(s) => dst.copy_from_slice(s),
            None => {
                for (d, &i) in dst.iter_mut().zip(&self.idx) {
                    *d = src[i];
                }
            }
        }
    }

    /// `dst[idx[k]] = src[k]`.
    fn scatter(&self, src: &[f64], dst: &mut [f64]) {
        match self.slice_mut(dst) {
            Some(d) => d.copy_from_slice(src),
            None => {
                for (&v, &i) in src.iter().zip(&self.idx) {
                    dst[i] = v;
                }
            }
        }
    }
}

/// max |rₖ| and whether every rₖ is finite, in one pass over four lanes (vectorises).
#[allow(clippy::eq_op)] // x − x on purpose: NaN unless x is finite
fn max_abs_and_finite(r: &[f64]) -> (f64, bool) {
    let (mut m, mut nf) = ([0.0f64; 4], [0.0f64; 4]);
    let mut chunks = r.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            m[k] = m[k].max(c[k].abs());
            nf[k] += c[k] - c[k];
        }
    }
    for (k, x) in chunks.remainder().iter().enumerate() {
        m[k] = m[k].max(x.abs());
        nf[k] += x - x;
    }
    (m.iter().fold(0.0f64, |a, &b| a.max(b)), nf.iter().sum::<f64>() == 0.0)
}

/// Aitken's sums Σ pᵢ(rᵢ − pᵢ) and Σ (rᵢ − pᵢ)² of the current (r) and previous (p) residuals,
/// over four lanes.
fn aitken_sums(r: &[f64], p: &[f64]) -> (f64, f64) {
    let (mut num, mut den) = ([0.0f64; 4], [0.0f64; 4]);
    let (mut rc, mut pc) = (r.chunks_exact(4), p.chunks_exact(4));
    for (a, b) in (&mut rc).zip(&mut pc) {
        for k in 0..4 {
            let d = a[k] - b[k];
            num[k] += b[k] * d;
            den[k] += d * d;
        }
    }
    for (k, (a, b)) in rc.remainder().iter().zip(pc.remainder()).enumerate() {
        let d = a - b;
        num[k] += b * d;
        den[k] += d * d;
    }
    (num.iter().sum(), den.iter().sum())
}

/// `α = argmin ‖V α + r‖` for the columns `v` of V (newest first) by a QR factorisation of V:
/// modified Gram–Schmidt, each column orthogonalised twice against the earlier ones (orthogonal
/// to rounding for the ≤ 60 columns here), then `R α = −Qᵀr` by back substitution. `Err(j)` when
/// column j is (nearly) a combination of the newer ones, `|R_jj| ≤ 1e-10 ‖V‖_F`: the caller drops
/// it (QR filtering) and solves again.
fn least_squares(v: &[&[f64]], r: &[f64]) -> Result<Vec<f64>, usize> {
    let m = v.len();
    let norm = v.iter().flat_map(|c| c.iter()).map(|x| x * x).sum::<f64>().sqrt();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(m);
    let mut rm = vec![vec![0.0; m]; m];
    for (j, col) in v.iter().enumerate() {
        let mut w = col.to_vec();
        for _ in 0..2 {
            for (i, qi) in q.iter().enumerate() {
                let c = dot(qi, &w);
                rm[i][j] += c;
                w.iter_mut().zip(qi).for_each(|(a, b)| *a -= c * b);
            }
        }
        let d = dot(&w, &w).sqrt();
        if d.is_nan() || d <= 1e-10 * norm {
            return Err(j);
        }
        rm[j][j] = d;
        w.iter_mut().for_each(|x| *x /= d);
        q.push(w);
    }
    let mut alpha: Vec<f64> = q.iter().map(|qi| -dot(qi, r)).collect();
    for j in (0..m).rev() {
        let s: f64 = (j + 1..m).map(|k| rm[j][k] * alpha[k]).sum();
        alpha[j] = (alpha[j] - s) / rm[j][j];
    }
    Ok(alpha)
}

/// Secant pairs of IQN-ILS: columns of ΔR (scaled residual differences) and ΔX̃ (output
/// differences), newest first, tagged with the step that produced them.
#[derive(Debug, Default)]
struct Iqn {
    cols: std::collections::VecDeque<(Vec<f64>, Vec<f64>, usize)>,
}

impl Iqn {
    const MAX_COLS: usize = 60;

    fn push(&mut self, dr: Vec<f64>, dx: Vec<f64>, step: usize, reuse: usize) {
        if dr.iter().all(|v| *v == 0.0) {
            return;
        }
        self.cols.push_front((dr, dx, step));
        self.cols.retain(|c| step - c.2 <= reuse);
        self.cols.truncate(Self::MAX_COLS);
    }

    /// The quasi-Newton correction Δu = W α with α = argmin ‖V α + r‖, or None without columns.
    /// Columns that are (nearly) linearly dependent on newer ones are dropped (QR filtering).
    fn update(&mut self, r: &[f64]) -> Option<Vec<f64>> {
        loop {
            let m = self.cols.len();
            if m == 0 {
                return None;
            }
            let n = r.len();
            let v: Vec<&[f64]> = self.cols.iter().map(|c| c.0.as_slice()).collect();
            let alpha = match least_squares(&v, r) {
                Ok(a) => a,
                Err(bad) => {
                    self.cols.remove(bad);
                    continue;
                }
            };
            let mut dx = vec![0.0; n];
            for j in 0..m {
                for (i, d) in dx.iter_mut().enumerate() {
                    *d += self.cols[j].1[i] * alpha[j];
                }
            }
            return Some(dx);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::least_squares;

    #[test]
    fn least_squares_meets_the_normal_equations_and_drops_a_dependent_column() {
        // V (5 × 3) and r: the residual V α + r must be orthogonal to every column of V
        let v: [Vec<f64>; 3] = [vec![1.0, 2.0, 0.5, -1.0, 3.0], vec![0.0, 1.0, -2.0, 4.0, 1.0], vec![2.0, -1.0, 1.0, 0.0, 0.5]];
        let r = [0.3, -1.2, 2.0, 0.7, -0.4];
        let cols: Vec<&[f64]> = v.iter().map(Vec::as_slice).collect();
        let a = least_squares(&cols, &r).unwrap();
        let res: Vec<f64> = (0..5).map(|i| r[i] + (0..3).map(|j| v[j][i] * a[j]).sum::<f64>()).collect();
        for c in &v {
            let d: f64 = c.iter().zip(&res).map(|(x, y)| x * y).sum();
            assert!(d.abs() < 1e-12, "Vᵀ(Vα + r) = {d}");
        }
        // a column that is a combination of the newer ones is reported by its index
        let dep: Vec<f64> = (0..5).map(|i| 2.0 * v[0][i] - v[1][i]).collect();
        let cols: Vec<&[f64]> = vec![&v[0], &v[1], &dep];
        assert_eq!(least_squares(&cols, &r), Err(2));
    }
}
