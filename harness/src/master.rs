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
//!   (`fmi2GetFMUstate`); predict the inputs `u` of the first slave (quadratic extrapolation
//!   through the last three converged steps, by default); then iterate: restore states (from the 2nd iterate on), step slave 1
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

/// Acceleration of the strong scheme's fixed-point iteration `u ← H(u)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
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
    /// Predictor for the first iterate: "quadratic" (through the last three converged steps),
    /// "extrapolate" (linear, last two) or "hold" (last value).
    pub predictor: String,
}

impl Default for Coupling {
    fn default() -> Self {
        let mut atol = std::collections::BTreeMap::new();
        atol.insert(".Fz".into(), 1e-3);
        atol.insert(".x".into(), 1e-9);
        atol.insert(".z".into(), 1e-13);
        atol.insert(".vz".into(), 1e-11);
        atol.insert(".az".into(), 1e-9);
        Self {
            scheme: Scheme::Strong,
            relaxation: Relaxation::Aitken,
            omega: 1.0,
            max_iterations: 50,
            rtol: 1e-8,
            atol,
            atol_default: 1e-10,
            reuse: 8,
            predictor: "quadratic".into(),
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
        if !["quadratic", "extrapolate", "hold"].contains(&self.predictor.as_str()) {
            bail!("coupling.predictor = '{}' must be 'quadratic', 'extrapolate' or 'hold'", self.predictor);
        }
        Ok(())
    }

    fn predictor_kind(&self) -> Predictor {
        match self.predictor.as_str() {
            "quadratic" => Predictor::Quadratic,
            "extrapolate" => Predictor::Extrapolate,
            _ => Predictor::Hold,
        }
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

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Predictor {
    Quadratic,
    Extrapolate,
    Hold,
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
    /// The last (up to three) converged values of slave 0's inputs, oldest first, in the order of
    /// `into[0]` (the predictor's data).
    history: Vec<Vec<f64>>,
    // iteration work vectors (interface values into slave 0)
    w_u: Vec<f64>,
    w_ut: Vec<f64>,
    w_r: Vec<f64>,
    w_pr: Vec<f64>,
    iqn: Iqn,
    step_count: usize,
    last_omega: Option<f64>,
    atol: Vec<f64>,
    /// Tolerances of slave 0's inputs, in the order of `into[0]`.
    atol0: Vec<f64>,
    predictor: Predictor,
    buf: Vec<f64>,
    /// Slave 0's outputs for slave 1 in the current iterate (order of `from[0]` = `into[1]`).
    w_01: Vec<f64>,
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
        let atol: Vec<f64> = links.iter().map(|l| coupling.atol_for(&l.name)).collect();
        let nl = links.len();
        let n0 = into.first().map(|x| x.1.len()).unwrap_or(0);
        if coupling.scheme == Scheme::Strong {
            // with two slaves every link out of one is a link into the other, in the same order:
            // a slave's outputs pass to the other without reordering
            if !(into[0].1 == from[1].1 && into[1].1 == from[0].1) {
                bail!("the strong scheme needs every link to go from one FMU to the other (a link from an FMU to itself?)");
            }
        }
        let predictor = coupling.predictor_kind();
        let atol0 = into.first().map(|x| x.1.iter().map(|&li| atol[li]).collect()).unwrap_or_default();
        let n01 = from.first().map(|x| x.1.len()).unwrap_or(0);
        Ok(Self {
            slaves,
            links,
            coupling,
            into,
            from,
            values: vec![0.0; nl],
            history: vec![],
            w_u: vec![0.0; n0],
            w_ut: vec![0.0; n0],
            w_r: vec![0.0; n0],
            w_pr: vec![0.0; n0],
            iqn: Iqn::default(),
            step_count: 0,
            last_omega: None,
            atol,
            atol0,
            predictor,
            buf: vec![],
            w_01: vec![0.0; n01],
            time: 0.0,
        })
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
        // Initial exchange in initialization mode, iterated to a fixed point: the start-time outputs
        // can depend on the other side's (e.g. the rail acceleration under a train standing on the
        // bridge depends on the wheel forces, which depend on it through the wheel inertia).
        let mut prev = vec![f64::NAN; self.values.len()];
        let mut converged = false;
        for _ in 0..self.coupling.max_iterations.max(2) {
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
            bail!("the initial exchange in initialization mode did not converge in {} passes", self.coupling.max_iterations.max(2));
        }
        for s in self.slaves.iter_mut() {
            s.exit_init()?;
        }
        for s in 0..self.slaves.len() {
            self.read(s)?;
        }
        self.push_history();
        Ok(())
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
        if self.coupling.scheme == Scheme::Strong {
            self.push_history();
        }
        Ok(st)
    }

    /// Append slave 0's current inputs (from `values`) to the predictor's history.
    fn push_history(&mut self) {
        let mut h = if self.history.len() < 3 { vec![0.0; self.into[0].1.len()] } else { self.history.remove(0) };
        for (x, &li) in h.iter_mut().zip(&self.into[0].1) {
            *x = self.values[li];
        }
        self.history.push(h);
    }

    fn strong_step(&mut self, t: f64, h: f64) -> Result<StepStats> {
        if self.history.is_empty() {
            bail!("Master::step before Master::initialize");
        }
        for s in self.slaves.iter_mut() {
            s.save()?;
        }
        let n0 = self.into[0].1.len();
        let (mut u, mut ut, mut r, mut pr) =
            (std::mem::take(&mut self.w_u), std::mem::take(&mut self.w_ut), std::mem::take(&mut self.w_r), std::mem::take(&mut self.w_pr));
        // predictor
        let (hs, n) = (&self.history, self.history.len());
        let order = match self.predictor {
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
            (0..n0).map(|k| self.atol0[k] + self.coupling.rtol * u[k].abs()).collect()
        } else {
            Vec::new()
        };
        let mut prev: Option<(Vec<f64>, Vec<f64>)> = None; // (r, ũ) of the previous iterate
        for it in 1..=self.coupling.max_iterations {
            let res = self.iterate(it, t, h, &u, &mut ut, &mut r);
            let res = match res {
                Ok(x) => x,
                Err(e) => {
                    out = Some(Err(e));
                    break;
                }
            };
            if res <= 1.0 {
                // accept: the slaves hold the step computed with inputs u; the outputs read are ũ
                for (k, &li) in self.from[0].1.iter().enumerate() {
                    self.values[li] = self.w_01[k];
                }
                for (k, &li) in self.into[0].1.iter().enumerate() {
                    self.values[li] = ut[k];
                }
                if it > 2 {
                    self.last_omega = Some(omega.clamp(0.05, 1.5));
                }
                out = Some(Ok(StepStats { iterations: it, residual: res }));
                break;
            }
            if it == self.coupling.max_iterations {
                let worst = r.iter().position(|x| x.abs() == res).unwrap_or(0);
                let li = self.into[0].1[worst];
                out = Some(Err(anyhow::anyhow!(
                    "strong coupling did not converge at t = {:.6} s: after iteration {it} the residual is {res:.3e} × tolerance on '{}' ({} vs {})",
                    t + h,
                    self.links[li].name,
                    ut[worst],
                    u[worst]
                )));
                break;
            }
            if self.coupling.relaxation == Relaxation::IqnIls {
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
                prev = Some((rr, ut.clone()));
                continue;
            }
            if self.coupling.relaxation == Relaxation::Aitken && it > 1 {
                let (num, den) = aitken_sums(&r, &pr);
                if den > 0.0 {
                    omega = -omega * num / den;
                }
                if !omega.is_finite() || omega == 0.0 {
                    omega = self.coupling.omega;
                }
            }
            for (x, &y) in u.iter_mut().zip(ut.iter()) {
                *x += omega * (y - *x);
            }
            std::mem::swap(&mut r, &mut pr);
        }
        (self.w_u, self.w_ut, self.w_r, self.w_pr) = (u, ut, r, pr);
        out.expect("the loop always sets a result")
    }

    /// One Gauss–Seidel pass with inputs `u` into slave 0: fills ũ and the normalised residual,
    /// returns max |residual|. The values pass between the slaves
    /// directly (`w_01`, `ut`); `values` is updated when the step is accepted.
    fn iterate(&mut self, it: usize, t: f64, h: f64, u: &[f64], ut: &mut [f64], r: &mut [f64]) -> Result<f64> {
        if it > 1 {
            for s in self.slaves.iter_mut() {
                s.restore()?;
            }
        }
        self.slaves[0].set(&self.into[0].0, u)?;
        self.slaves[0].step(t, h, false)?;
        self.slaves[0].get(&self.from[0].0, &mut self.w_01, t + h)?;
        self.slaves[1].set(&self.into[1].0, &self.w_01)?;
        self.slaves[1].step(t, h, false)?;
        self.slaves[1].get(&self.from[1].0, ut, t + h)?;
        // branch-free (vectorises); a zero tolerance with a zero difference gives 0/0, sorted out below
        let rtol = self.coupling.rtol;
        for (((rk, &a), &b), &tol) in r.iter_mut().zip(ut.iter()).zip(u).zip(&self.atol0) {
            *rk = (a - b) / (tol + rtol * a.abs());
        }
        let (mut res, finite) = max_abs_and_finite(r);
        if !finite {
            for k in 0..u.len() {
                if r[k].is_finite() {
                    continue;
                }
                let li = self.into[0].1[k];
                if ut[k] == u[k] {
                    r[k] = 0.0;
                } else if self.atol0[k] + rtol * ut[k].abs() == 0.0 {
                    bail!(
                        "coupling tolerance is zero for '{}' (atol = 0 and rtol·|value| = 0): give coupling.atol or rtol",
                        self.links[li].name
                    );
                } else {
                    bail!("interface residual is not finite at t = {} s, iteration {it} ('{}')", t + h, self.links[li].name);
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
            let v = nalgebra::DMatrix::from_fn(n, m, |i, j| self.cols[j].0[i]);
            let qr = v.clone().qr();
            let rmat = qr.r();
            let norm = v.norm();
            if let Some(bad) = (0..m).find(|&j| rmat[(j, j)].abs() <= 1e-10 * norm) {
                self.cols.remove(bad);
                continue;
            }
            let qtr = qr.q().transpose() * nalgebra::DVector::from_column_slice(r);
            let alpha = rmat.solve_upper_triangular(&(-qtr))?;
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
