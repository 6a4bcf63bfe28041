//! The bridge modal subsystem as a co-simulation model.
//!
//! Integrates `q̈ + 2νΩq̇ + Ω²q = Σᵢ φ(xᵢ) Fᵢ` (Newmark, average acceleration) over each
//! communication step, in `n = ⌈h / max_step⌉` equal sub-steps; the inputs `xᵢ, Fᵢ` are the
//! end-of-step values, linearly interpolated from the previous step's inputs inside the step.
//! A channel whose `x` is off the track (outside the first…last station) carries no load.
//! Outputs at the end of the step: `contact[i].z = φ(xᵢ)·q`, `vz = φ(xᵢ)·q̇`, `az = φ(xᵢ)·q̈`
//! (rail displacement, velocity, acceleration under the contact, positive downward),
//! `mode[j].q`, and for every output point `<name>.w/.v/.a`.
//!
//! Variables are grouped by field (`contact[1..n].x`, then every `.Fz`, `.z`, `.vz`, `.az`), so
//! that each field is one contiguous block of value references: the model reads and writes
//! whole slices of its variable table.
//!
//! **3D track.** When the modal model has lateral and roll rows (`vbi_fe::modal::Lateral`), each
//! channel also takes `contact[i].Fy` (lateral force on the rail, positive right) and
//! `contact[i].Mx` (roll moment about +x) and gives `.y/.vy/.ay` (lateral motion of the track
//! centre) and `.rx/.vrx/.arx` (roll): the modal force is `Σᵢ φ(xᵢ)Fzᵢ + ψ(xᵢ)Fyᵢ + χ(xᵢ)Mxᵢ`.
//! A vehicle that leaves Fy, Mx unconnected (every planar vehicle) loads it as a 2D bridge.
//!
//! **Initial condition.** Parameters `mode[j].q0` (default 0): the modal displacement at the
//! start time, from rest (e.g. the seed's 0.6 × mode 1 start of §8).
//!
//! Resources: `bridge.modal.csv` (see `vbi_fe::modal`), `bridge.cfg` (`name`, `channels`,
//! `max_step`).
use crate::common::{dot3, read_header, read_range, write_header};
use crate::config::{self, Config};
use crate::contact::{add_field, FORCE, FORCE_TEXT, FORCE_UNIT, MOTION, MOTION_TEXT, MOTION_UNIT, N_FIELDS, X, Z};
use crate::error::{ModelError, Result};
use crate::last::LastInputs;
use crate::substep::{substeps, Integrators, DEFAULT_MAX_STEP, MAX_SUBSTEPS, MIN_STEP};
use vbi_core::newmark::{ModalNewmark, NewmarkParams};
use vbi_fe::modal::ModalModel;
use vbi_fmi_export::{Causality, ExportedModel, ModelDescription, StateError, StateReader, StateWriter};

/// Default number of contact channels (≥ 96 axles of EC1 type 5).
pub const DEFAULT_CHANNELS: usize = 128;
/// Start value of `contact[i].x`: far before the bridge (no load).
pub const X_OFF: f64 = -1.0e4;
const STATE_VERSION: u32 = 4;
/// The bridge model.
///
/// Every variable lives in one table `v` indexed by value reference (parameters and inputs as
/// set, outputs as last computed): `fmi2SetReal`/`fmi2GetReal` are a scatter and a gather, and
/// the physics works on the contiguous field blocks `v[x]`, `v[fz]`, `v[z]`, `v[vz]`, `v[az]`.
#[derive(Debug, Clone)]
pub struct BridgeModel {
    desc: ModelDescription,
    modal: ModalModel,
    n_ch: usize,
    /// Rail components: 1 (vertical) or 3 (vertical, lateral, roll).
    nc: usize,
    vr_max_step: usize,
    /// First value reference of each contact field (`contact::X` …; unused fields 0).
    field0: [usize; N_FIELDS],
    vr_modes0: usize,
    vr_points0: usize,
    vr_q0: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    /// The variable table.
    v: Vec<f64>,
    /// Inputs (x, then Fz) of the last completed step (the outputs refer to them).
    last: LastInputs,
    /// Outputs must be recomputed before they are read.
    dirty: bool,
    /// Initialization mode has been left (outputs then come from the last step's inputs).
    initialized: bool,
    integ: Integrators<ModalNewmark>,
    phi: Vec<f64>,
    force: Vec<f64>,
    /// φ(xᵢ) of every channel at `cache_x[i]` (n_ch × n_modes), `on_track[i]` whether xᵢ is on it.
    cache: Vec<f64>,
    cache_x: Vec<f64>,
    on_track: Vec<bool>,
    /// The channels on the track, ascending (from the last cache refresh).
    active: Vec<usize>,
    /// Per channel: the track element it was last found on (a guess for the next evaluation).
    element: Vec<usize>,
    /// Sub-step inputs (interpolated).
    xs: Vec<f64>,
    fs: Vec<f64>,
}

/// Where the variables of a bridge description start (value references).
struct Layout {
    vr_max_step: usize,
    field0: [usize; N_FIELDS],
    vr_modes0: usize,
    vr_points0: usize,
    vr_q0: usize,
}

/// The model description of a bridge with `n_ch` contact channels (variables in value-reference
/// order: max_step, track extent, the contact fields x, Fz, z, vz, az, the modal coordinates, the
/// output points).
fn describe(modal: &ModalModel, name: &str, n_ch: usize, max_step: f64) -> (ModelDescription, Layout) {
    let nm = modal.n_modes();
    let mut d = ModelDescription::new(
        name,
        "vbi_bridge",
        &format!("Modal bridge subsystem '{}': {} modes, {} contact channels", modal.name, nm, n_ch),
    );
    let span = modal.track_range();
    d.default_experiment = (0.0, 10.0, max_step);
    let vr_max_step = d.add(
        "max_step".into(),
        Causality::Parameter,
        Some(max_step),
        Some("s"),
        "largest internal Newmark step; a communication step is split into equal sub-steps no larger than this",
    ) as usize;
    let first = "first station of the track model: contacts before it carry no load";
    d.add("track.x_begin".into(), Causality::CalculatedParameter, None, Some("m"), first);
    let last = "last station of the track model: contacts beyond it carry no load";
    d.add("track.x_end".into(), Causality::CalculatedParameter, None, Some("m"), last);
    let mut field0 = [0; N_FIELDS];
    field0[X] = add_field(&mut d, n_ch, X, Causality::Input, Some(X_OFF), "m", |i| {
        format!("abscissa of contact {i} from the left support (track {:.3}..{:.3} m); off the track = no load", span.0, span.1)
    });
    let nc = modal.components();
    for c in 0..nc {
        field0[FORCE[c]] = add_field(&mut d, n_ch, FORCE[c], Causality::Input, Some(0.0), FORCE_UNIT[c], |_| FORCE_TEXT[c].into());
    }
    for c in 0..nc {
        for (k, what) in ["displacement", "velocity", "acceleration"].iter().enumerate() {
            let f = MOTION[c][k];
            field0[f] = add_field(&mut d, n_ch, f, Causality::Output, None, MOTION_UNIT[c][k], |_| {
                format!("{}: {what} under the contact", MOTION_TEXT[c])
            });
        }
    }
    let vr_modes0 = d.variables.len();
    for j in 1..=nm {
        let f = modal.omega[j - 1] / (2.0 * std::f64::consts::PI);
        let text = format!("modal coordinate {j} ({f:.4} Hz, ν = {:.4})", modal.zeta[j - 1]);
        d.add(format!("mode[{j}].q"), Causality::Output, None, Some("m.kg0.5"), &text);
    }
    let vr_points0 = d.variables.len();
    for p in &modal.points {
        d.add(format!("{}.w", p.name), Causality::Output, None, Some("m"), "displacement, positive downward");
        d.add(format!("{}.v", p.name), Causality::Output, None, Some("m/s"), "velocity");
        d.add(format!("{}.a", p.name), Causality::Output, None, Some("m/s2"), "acceleration");
    }
    let vr_q0 = d.variables.len();
    for j in 1..=nm {
        d.add(
            format!("mode[{j}].q0"),
            Causality::Parameter,
            Some(0.0),
            Some("m.kg0.5"),
            "modal displacement at the start time (from rest)",
        );
    }
    (d, Layout { vr_max_step, field0, vr_modes0, vr_points0, vr_q0 })
}

impl BridgeModel {
    /// From a parsed modal model, channel count and maximum internal step.
    pub fn new(modal: ModalModel, name: &str, n_ch: usize, max_step: f64) -> Result<Self> {
        if n_ch == 0 {
            return Err(ModelError::Parameter { name: "channels", value: n_ch as f64, rule: "must be at least 1" });
        }
        let nm = modal.n_modes();
        let nc = modal.components();
        let (d, layout) = describe(&modal, name, n_ch, max_step);
        let Layout { vr_max_step, field0, vr_modes0, vr_points0, vr_q0 } = layout;
        Ok(Self {
            v: d.start_values(),
            desc: d,
            n_ch,
            nc,
            vr_max_step,
            field0,
            vr_modes0,
            vr_points0,
            vr_q0,
            q: vec![0.0; nm],
            qd: vec![0.0; nm],
            qdd: vec![0.0; nm],
            last: LastInputs::new(field0[X]..field0[X] + (1 + nc) * n_ch),
            dirty: true,
            initialized: false,
            integ: Integrators::default(),
            phi: vec![0.0; nc * nm],
            force: vec![0.0; nm],
            cache: vec![0.0; nc * nm * n_ch],
            cache_x: vec![f64::NAN; n_ch],
            on_track: vec![false; n_ch],
            active: Vec::with_capacity(n_ch),
            element: vec![0; n_ch],
            xs: vec![X_OFF; n_ch],
            fs: vec![0.0; nc * n_ch],
            modal,
        }
        .with_outputs())
    }

    fn with_outputs(mut self) -> Self {
        self.update_outputs();
        self
    }

    /// From resource texts (the same parsing the binary does at instantiation).
    pub fn from_texts(modal_text: &str, modal_file: &str, cfg_text: &str, cfg_file: &str) -> Result<Self> {
        let modal = ModalModel::parse(modal_text, modal_file)?;
        let cfg = Config::parse(cfg_text, cfg_file)?;
        cfg.only(&["name", "channels", "max_step"])?;
        let n = cfg.num(
            "channels",
            DEFAULT_CHANNELS as f64,
            |x| x >= 1.0 && x.fract() == 0.0 && x <= 10000.0,
            "must be an integer in 1..=10000",
        )? as usize;
        let h = cfg.num("max_step", DEFAULT_MAX_STEP, |x| x >= MIN_STEP, "must be >= 1e-7 s")?;
        Self::new(modal, cfg.str("name").unwrap_or("bridge"), n, h)
    }

    /// Number of contact channels.
    pub fn channels(&self) -> usize {
        self.n_ch
    }

    /// Rail components of the contacts: 1 (vertical) or 3 (vertical, lateral, roll).
    pub fn components(&self) -> usize {
        self.nc
    }

    /// Value reference of `contact[i].<field>` (i from 1; field 0..5 = x, Fz, z, vz, az).
    pub fn contact_vr(&self, i: usize, field: usize) -> u32 {
        (self.field0[field] + i - 1) as u32
    }

    fn field(&self, f: usize) -> std::ops::Range<usize> {
        self.field0[f]..self.field0[f] + self.n_ch
    }

    /// Shapes at `x`, re-evaluated only where x changed since the last call; `active` = the
    /// channels on the track.
    fn refresh_cache(&mut self, prev: bool) {
        let nm = self.q.len() * self.nc;
        let (x0, x1) = self.modal.track_range();
        let xr = self.field(X);
        let x = if prev { &self.last.get(&self.v)[..self.n_ch] } else { &self.v[xr] };
        self.active.clear();
        for (i, &xi) in x.iter().enumerate() {
            // off the track: no load, zero outputs, nothing to evaluate
            self.on_track[i] = xi >= x0 && xi <= x1;
            if !self.on_track[i] {
                continue;
            }
            if self.cache_x[i].to_bits() != xi.to_bits() {
                self.modal.shapes_at_near(xi, &mut self.element[i], &mut self.cache[i * nm..(i + 1) * nm]);
                self.cache_x[i] = xi;
            }
            self.active.push(i);
        }
    }

    /// Modal force Σ φ(xᵢ) fᵢ over the channels on the track, φ from the cache (refreshed at the
    /// x the forces act at).
    fn modal_force_cached(&mut self, prev: bool) {
        let (nm, nc) = (self.q.len(), self.nc);
        self.force.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..nc {
            let f0 = self.field0[FORCE[c]];
            for &i in &self.active {
                let fi = if prev { self.last.get(&self.v)[(1 + c) * self.n_ch + i] } else { self.v[f0 + i] };
                if fi != 0.0 {
                    let phi = &self.cache[(i * nc + c) * nm..(i * nc + c + 1) * nm];
                    for j in 0..nm {
                        self.force[j] += phi[j] * fi;
                    }
                }
            }
        }
    }

    /// Modal force at the sub-step inputs (xs, fs), shapes evaluated there.
    fn modal_force_substep(&mut self) {
        let (nm, nc, n_ch) = (self.q.len(), self.nc, self.n_ch);
        self.force.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n_ch {
            if (0..nc).all(|c| self.fs[c * n_ch + i] == 0.0) {
                continue;
            }
            if self.modal.shapes_at_near(self.xs[i], &mut self.element[i], &mut self.phi) {
                for c in 0..nc {
                    let f = self.fs[c * n_ch + i];
                    let phi = &self.phi[c * nm..(c + 1) * nm];
                    for j in 0..nm {
                        self.force[j] += phi[j] * f;
                    }
                }
            }
        }
    }

    /// Outputs from q, q̇, q̈ and the cached shapes (which must be those at the inputs the outputs
    /// refer to): zero off the track.
    fn compute_outputs(&mut self) {
        self.dirty = false;
        let (nm, nc) = (self.q.len(), self.nc);
        // the motion fields are one block from contact[1].z on
        let z0 = self.field0[Z];
        self.v[z0..z0 + 3 * nc * self.n_ch].iter_mut().for_each(|x| *x = 0.0);
        for c in 0..nc {
            let [f0, f1, f2] = MOTION[c].map(|f| self.field0[f]);
            for &i in &self.active {
                let phi = &self.cache[(i * nc + c) * nm..(i * nc + c + 1) * nm];
                let (z, v, a) = dot3(phi, &self.q, &self.qd, &self.qdd);
                self.v[f0 + i] = z;
                self.v[f1 + i] = v;
                self.v[f2 + i] = a;
            }
        }
        let m0 = self.vr_modes0;
        self.v[m0..m0 + nm].copy_from_slice(&self.q);
        let (x0, x1) = self.modal.track_range();
        self.v[self.vr_max_step + 1] = x0;
        self.v[self.vr_max_step + 2] = x1;
        for (k, p) in self.modal.points.iter().enumerate() {
            let base = self.vr_points0 + 3 * k;
            let (w, v, a) = dot3(&p.phi, &self.q, &self.qd, &self.qdd);
            self.v[base] = w;
            self.v[base + 1] = v;
            self.v[base + 2] = a;
        }
    }

    /// Outputs at the end of the last completed step: from its inputs (`last`), not from inputs
    /// already set for the next step. Before initialization ends, from the current inputs (at the
    /// start time, from rest: q = q̇ = 0, q̈ = Φᵀ F).
    fn update_outputs(&mut self) {
        self.refresh_cache(self.initialized);
        if !self.initialized {
            // at the start time, from rest at q₀: q̈ = Φᵀ F − Ω² q₀
            self.modal_force_cached(false);
            let q0 = self.vr_q0;
            for j in 0..self.q.len() {
                self.q[j] = self.v[q0 + j];
                self.qd[j] = 0.0;
                self.qdd[j] = self.force[j] - self.modal.omega[j] * self.modal.omega[j] * self.q[j];
            }
        }
        self.compute_outputs();
    }
}

impl ExportedModel for BridgeModel {
    const MODEL_IDENTIFIER: &'static str = "vbi_bridge";
    type Error = ModelError;

    fn instantiate(resources: Option<&std::path::Path>) -> Result<Self> {
        let (m, mf) = config::read(resources, "bridge.modal.csv")?;
        let (c, cf) = config::read(resources, "bridge.cfg")?;
        Self::from_texts(&m, &mf, &c, &cf)
    }

    fn description(&self) -> &ModelDescription {
        &self.desc
    }

    fn check_real(&self, vr: u32, value: f64) -> Result<()> {
        if vr as usize == self.vr_max_step && value < MIN_STEP {
            return Err(ModelError::Parameter { name: "max_step", value, rule: "s must be >= 1e-7 s" });
        }
        Ok(())
    }

    fn set_real_range(&mut self, first: u32, values: &[f64]) -> Result<()> {
        self.last.write(&mut self.v, first as usize, values);
        // before the first step the outputs follow the inputs
        self.dirty |= !self.initialized;
        Ok(())
    }

    fn get_real_range(&mut self, first: u32, out: &mut [f64]) {
        if self.dirty {
            self.update_outputs();
        }
        read_range(&self.v, first, out);
    }

    fn exit_initialization_mode(&mut self, _t0: f64) -> Result<()> {
        self.initialized = false;
        self.update_outputs(); // q̈ at the start time from the current inputs
        self.last.step_done();
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<()> {
        let max_step = self.v[self.vr_max_step];
        let (n, hs) = substeps(h, max_step).map_err(|count| ModelError::TooManySubsteps { count, max: MAX_SUBSTEPS as f64 })?;
        // taken out for the step (the sub-step loop borrows the model mutably), put back below
        let mut cache = std::mem::take(&mut self.integ);
        let (omega, zeta) = (&self.modal.omega, &self.modal.zeta);
        let integ = match cache.get(hs, |hs| ModalNewmark::new(omega.clone(), zeta.clone(), hs, NewmarkParams::default())) {
            Ok(g) => g,
            Err(e) => {
                self.integ = cache;
                return Err(e.into());
            }
        };
        let (xr, n_ch) = (self.field(X), self.n_ch);
        for s in 1..n {
            let r = s as f64 / n as f64;
            let last = self.last.get(&self.v);
            let (x_prev, f_prev) = last.split_at(n_ch);
            for i in 0..n_ch {
                let x = self.v[xr.start + i];
                self.xs[i] = x_prev[i] + r * (x - x_prev[i]);
            }
            for c in 0..self.nc {
                let f0 = self.field0[FORCE[c]];
                for i in 0..n_ch {
                    let (f, fp) = (self.v[f0 + i], f_prev[c * n_ch + i]);
                    self.fs[c * n_ch + i] = fp + r * (f - fp);
                }
            }
            self.modal_force_substep();
            integ.step(&mut self.q, &mut self.qd, &mut self.qdd, &self.force);
        }
        // the last sub-step ends at the inputs: shapes from the cache
        self.refresh_cache(false);
        self.modal_force_cached(false);
        integ.step(&mut self.q, &mut self.qd, &mut self.qdd, &self.force);
        self.integ = cache;
        self.last.step_done();
        self.compute_outputs();
        Ok(())
    }

    fn first_non_finite_output(&mut self) -> Option<u32> {
        if self.dirty {
            self.update_outputs();
        }
        // the computed outputs are one block: contact z, vz, az, modes, points
        let outs = &self.v[self.field0[Z]..];
        if vbi_fmi_export::abi::all_finite(outs) {
            return None;
        }
        outs.iter().position(|v| !v.is_finite()).map(|k| (self.field0[Z] + k) as u32)
    }

    fn save_state(&self, w: &mut StateWriter) {
        write_header(w, STATE_VERSION, self.initialized);
        w.f64(self.v[self.vr_max_step]);
        for v in [&self.q, &self.qd, &self.qdd, &self.v[self.field(X)]] {
            w.f64s(v);
        }
        for c in 0..self.nc {
            w.f64s(&self.v[self.field(FORCE[c])]);
        }
        self.last.save(w);
    }

    fn restore_state(&mut self, r: &mut StateReader) -> Result<()> {
        let initialized = read_header(r, "bridge", STATE_VERSION)?;
        let ms = r.f64()?;
        if ms < MIN_STEP {
            return Err(
                StateError::Invalid { model: "bridge", field: "max_step", value: ms.to_string(), reason: "must be >= 1e-7 s" }.into()
            );
        }
        // validate the whole payload before touching the instance
        let start = r.clone();
        let (nm, nc) = (self.q.len(), self.n_ch);
        for n in [nm, nm, nm, nc] {
            r.check_f64s(n)?;
        }
        for _ in 0..self.nc {
            r.check_f64s(nc)?;
        }
        self.last.check(r)?;
        let mut r2 = start;
        let x = self.field(X);
        r2.f64s_into(&mut self.q)?;
        r2.f64s_into(&mut self.qd)?;
        r2.f64s_into(&mut self.qdd)?;
        r2.f64s_into(&mut self.v[x])?;
        for c in 0..self.nc {
            let f = self.field(FORCE[c]);
            r2.f64s_into(&mut self.v[f])?;
        }
        self.last.restore(&mut r2)?;
        self.v[self.vr_max_step] = ms;
        self.initialized = initialized;
        self.dirty = true; // outputs recomputed on the next read
        Ok(())
    }

    fn reset(&mut self) {
        self.initialized = false;
        self.dirty = true;
        self.integ.clear();
        for v in [&mut self.q, &mut self.qd, &mut self.qdd] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
        self.last.step_done(); // the start values
        self.v = self.desc.start_values();
    }
}
