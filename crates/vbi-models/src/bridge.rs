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
//! Resources: `bridge.modal.csv` (see `vbi_core::modal`), `bridge.cfg` (`name`, `channels`,
//! `max_step`).
use crate::config::{self, Config};
use fmi_export::{Causality, Model, ModelDescription, StateReader, StateWriter};
use vbi_core::modal::ModalModel;
use vbi_core::newmark::{ModalNewmark, NewmarkParams};

/// Default number of contact channels (≥ 96 axles of EC1 type 5).
pub const DEFAULT_CHANNELS: usize = 128;
/// Start value of `contact[i].x`: far before the bridge (no load).
pub const X_OFF: f64 = -1.0e4;
const STATE_VERSION: u32 = 2;
/// Sub-steps allowed in one communication step.
const MAX_SUBSTEPS: f64 = 1e6;

/// The bridge model.
#[derive(Debug, Clone)]
pub struct BridgeModel {
    desc: ModelDescription,
    modal: ModalModel,
    n_ch: usize,
    max_step_default: f64,
    max_step: f64,
    vr_max_step: u32,
    vr_contact0: u32,
    vr_modes0: u32,
    vr_points0: u32,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    x: Vec<f64>,
    f: Vec<f64>,
    x_prev: Vec<f64>,
    f_prev: Vec<f64>,
    out: Vec<f64>,
    dirty: bool,
    /// Initialization mode has been left (outputs then come from the last step's inputs).
    initialized: bool,
    integ: Option<ModalNewmark>,
    phi: Vec<f64>,
    force: Vec<f64>,
    /// φ(xᵢ) of every channel at `cache_x[i]` (n_ch × n_modes), `on_track[i]` whether xᵢ is on it.
    cache: Vec<f64>,
    cache_x: Vec<f64>,
    on_track: Vec<bool>,
    xs: Vec<f64>,
    fs: Vec<f64>,
}

impl BridgeModel {
    /// From a parsed modal model, channel count and maximum internal step.
    pub fn new(modal: ModalModel, name: &str, n_ch: usize, max_step: f64) -> Result<Self, String> {
        if n_ch == 0 {
            return Err("channels must be at least 1".into());
        }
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
        );
        d.add(
            "track.x_begin".into(),
            Causality::CalculatedParameter,
            None,
            Some("m"),
            "first station of the track model: contacts before it carry no load",
        );
        d.add(
            "track.x_end".into(),
            Causality::CalculatedParameter,
            None,
            Some("m"),
            "last station of the track model: contacts beyond it carry no load",
        );
        let vr_contact0 = d.variables.len() as u32;
        for i in 1..=n_ch {
            d.add(
                format!("contact[{i}].x"),
                Causality::Input,
                Some(X_OFF),
                Some("m"),
                &format!("abscissa of contact {i} from the left support (track {:.3}..{:.3} m); off the track = no load", span.0, span.1),
            );
            d.add(format!("contact[{i}].Fz"), Causality::Input, Some(0.0), Some("N"), "contact force on the rail, positive downward");
            d.add(format!("contact[{i}].z"), Causality::Output, None, Some("m"), "rail displacement under the contact, positive downward");
            d.add(format!("contact[{i}].vz"), Causality::Output, None, Some("m/s"), "rail velocity under the contact");
            d.add(format!("contact[{i}].az"), Causality::Output, None, Some("m/s2"), "rail acceleration under the contact");
        }
        let vr_modes0 = d.variables.len() as u32;
        for j in 1..=nm {
            d.add(
                format!("mode[{j}].q"),
                Causality::Output,
                None,
                Some("m.kg0.5"),
                &format!(
                    "modal coordinate {j} ({:.4} Hz, ν = {:.4})",
                    modal.omega[j - 1] / (2.0 * std::f64::consts::PI),
                    modal.zeta[j - 1]
                ),
            );
        }
        let vr_points0 = d.variables.len() as u32;
        for p in &modal.points {
            d.add(format!("{}.w", p.name), Causality::Output, None, Some("m"), "displacement, positive downward");
            d.add(format!("{}.v", p.name), Causality::Output, None, Some("m/s"), "velocity");
            d.add(format!("{}.a", p.name), Causality::Output, None, Some("m/s2"), "acceleration");
        }
        let nvar = d.variables.len();
        Ok(Self {
            desc: d,
            n_ch,
            max_step_default: max_step,
            max_step,
            vr_max_step,
            vr_contact0,
            vr_modes0,
            vr_points0,
            q: vec![0.0; nm],
            qd: vec![0.0; nm],
            qdd: vec![0.0; nm],
            x: vec![X_OFF; n_ch],
            f: vec![0.0; n_ch],
            x_prev: vec![X_OFF; n_ch],
            f_prev: vec![0.0; n_ch],
            out: vec![0.0; nvar],
            dirty: false,
            initialized: false,
            integ: None,
            phi: vec![0.0; nm],
            force: vec![0.0; nm],
            cache: vec![0.0; nm * n_ch],
            cache_x: vec![f64::NAN; n_ch],
            on_track: vec![false; n_ch],
            xs: vec![0.0; n_ch],
            fs: vec![0.0; n_ch],
            modal,
        }
        .with_outputs())
    }

    fn with_outputs(mut self) -> Self {
        self.update_outputs();
        self
    }

    /// From resource texts (the same parsing the binary does at instantiation).
    pub fn from_texts(modal_text: &str, modal_file: &str, cfg_text: &str, cfg_file: &str) -> Result<Self, String> {
        let modal = ModalModel::parse(modal_text, modal_file).map_err(|e| e.to_string())?;
        let cfg = Config::parse(cfg_text, cfg_file)?;
        cfg.only(&["name", "channels", "max_step"])?;
        let n = cfg.num(
            "channels",
            DEFAULT_CHANNELS as f64,
            |x| x >= 1.0 && x.fract() == 0.0 && x <= 10000.0,
            "must be an integer in 1..=10000",
        )? as usize;
        let h = cfg.num("max_step", 1e-3, |x| x >= 1e-7, "must be >= 1e-7 s")?;
        Self::new(modal, cfg.str("name").unwrap_or("bridge"), n, h)
    }

    /// Number of contact channels.
    pub fn channels(&self) -> usize {
        self.n_ch
    }

    /// Value reference of `contact[i].<field>` (i from 1; field index 0..5 = x, Fz, z, vz, az).
    pub fn contact_vr(&self, i: usize, field: usize) -> u32 {
        self.vr_contact0 + 5 * (i as u32 - 1) + field as u32
    }

    /// Refresh the cached shapes of every channel (only where x changed) at the current inputs x, or
    /// at the inputs of the last completed step (`prev`).
    fn refresh_cache(&mut self, prev: bool) {
        let nm = self.q.len();
        for i in 0..self.n_ch {
            let x = if prev { self.x_prev[i] } else { self.x[i] };
            if self.cache_x[i].to_bits() != x.to_bits() {
                self.on_track[i] = self.modal.shape_at(x, &mut self.cache[i * nm..(i + 1) * nm]);
                self.cache_x[i] = x;
            }
        }
    }

    /// Modal force Σ φ(xᵢ) Fᵢ: from the cache for the end-of-step inputs, else evaluated at (xs, fs).
    fn modal_force(&mut self, end_of_step: bool) {
        let nm = self.q.len();
        self.force.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..self.n_ch {
            if end_of_step {
                if self.f[i] != 0.0 && self.on_track[i] {
                    let phi = &self.cache[i * nm..(i + 1) * nm];
                    for j in 0..nm {
                        self.force[j] += phi[j] * self.f[i];
                    }
                }
            } else if self.fs[i] != 0.0 && self.modal.shape_at(self.xs[i], &mut self.phi) {
                for j in 0..nm {
                    self.force[j] += self.phi[j] * self.fs[i];
                }
            }
        }
    }

    /// Outputs at the end of the last completed step: from its inputs (`x_prev`), not from inputs
    /// already set for the next step. Before initialization ends, from the current inputs.
    fn update_outputs(&mut self) {
        self.dirty = false;
        self.refresh_cache(self.initialized);
        let nm = self.q.len();
        if !self.initialized {
            // at the start time, from rest: q = q̇ = 0, q̈ = Φᵀ F of the current inputs
            self.modal_force(true);
            self.qdd.copy_from_slice(&self.force);
        }
        for i in 0..self.n_ch {
            let base = (self.vr_contact0 + 5 * i as u32) as usize;
            if self.on_track[i] {
                let phi = &self.cache[i * nm..(i + 1) * nm];
                let (mut z, mut v, mut a) = (0.0, 0.0, 0.0);
                for j in 0..nm {
                    z += phi[j] * self.q[j];
                    v += phi[j] * self.qd[j];
                    a += phi[j] * self.qdd[j];
                }
                self.out[base + 2] = z;
                self.out[base + 3] = v;
                self.out[base + 4] = a;
            } else {
                self.out[base + 2] = 0.0;
                self.out[base + 3] = 0.0;
                self.out[base + 4] = 0.0;
            }
        }
        for j in 0..nm {
            self.out[self.vr_modes0 as usize + j] = self.q[j];
        }
        // mirror parameters and inputs, so that every value reference reads from `out`
        let (x0, x1) = self.modal.track_range();
        self.out[self.vr_max_step as usize] = self.max_step;
        self.out[self.vr_max_step as usize + 1] = x0;
        self.out[self.vr_max_step as usize + 2] = x1;
        for i in 0..self.n_ch {
            let base = (self.vr_contact0 + 5 * i as u32) as usize;
            self.out[base] = self.x[i];
            self.out[base + 1] = self.f[i];
        }
        for (k, p) in self.modal.points.iter().enumerate() {
            let base = self.vr_points0 as usize + 3 * k;
            let dot = |v: &[f64]| p.phi.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
            self.out[base] = dot(&self.q);
            self.out[base + 1] = dot(&self.qd);
            self.out[base + 2] = dot(&self.qdd);
        }
    }
}

impl Model for BridgeModel {
    const MODEL_IDENTIFIER: &'static str = "vbi_bridge";

    fn instantiate(resources: Option<&std::path::Path>) -> Result<Self, String> {
        let (m, mf) = config::read(resources, "bridge.modal.csv")?;
        let (c, cf) = config::read(resources, "bridge.cfg")?;
        Self::from_texts(&m, &mf, &c, &cf)
    }

    fn description(&self) -> &ModelDescription {
        &self.desc
    }

    fn check_real(&self, vr: u32, value: f64) -> Result<(), String> {
        if vr == self.vr_max_step && value < 1e-7 {
            return Err(format!("max_step = {value} s must be >= 1e-7 s"));
        }
        Ok(())
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        // before the first step the outputs follow the inputs
        self.dirty |= !self.initialized;
        self.out[vr as usize] = value;
        if vr == self.vr_max_step {
            self.max_step = value;
            self.integ = None;
            return Ok(());
        }
        let k = vr - self.vr_contact0;
        let (i, field) = ((k / 5) as usize, k % 5);
        match field {
            0 => self.x[i] = value,
            1 => self.f[i] = value,
            _ => unreachable!("outputs are rejected by the export layer"),
        }
        Ok(())
    }

    fn get_real(&mut self, vr: u32) -> f64 {
        if self.dirty {
            self.update_outputs();
        }
        // parameters and inputs are mirrored into `out` (set_real, update_outputs)
        self.out[vr as usize]
    }

    fn exit_initialization_mode(&mut self, _t0: f64) -> Result<(), String> {
        self.refresh_cache(false);
        self.modal_force(true);
        self.q.iter_mut().for_each(|v| *v = 0.0);
        self.qd.iter_mut().for_each(|v| *v = 0.0);
        self.qdd.copy_from_slice(&self.force);
        self.x_prev.copy_from_slice(&self.x);
        self.f_prev.copy_from_slice(&self.f);
        self.initialized = true;
        self.update_outputs();
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let nf = ((h / self.max_step) * (1.0 - 1e-12)).ceil().max(1.0);
        if nf > MAX_SUBSTEPS {
            return Err(format!(
                "h / max_step = {nf:.3e} sub-steps exceeds {MAX_SUBSTEPS:e}; increase max_step or reduce the communication step"
            ));
        }
        let n = nf as usize;
        let hs = h / n as f64;
        if self.integ.as_ref().map(|g| (g.h - hs).abs() > 1e-15 * hs).unwrap_or(true) {
            self.integ = Some(
                ModalNewmark::new(self.modal.omega.clone(), self.modal.zeta.clone(), hs, NewmarkParams::default())
                    .map_err(|e| e.to_string())?,
            );
        }
        self.refresh_cache(false);
        for s in 1..=n {
            let last = s == n;
            if !last {
                let r = s as f64 / n as f64;
                for i in 0..self.n_ch {
                    self.xs[i] = self.x_prev[i] + r * (self.x[i] - self.x_prev[i]);
                    self.fs[i] = self.f_prev[i] + r * (self.f[i] - self.f_prev[i]);
                }
            }
            self.modal_force(last);
            let g = self.integ.as_ref().expect("set above");
            g.step(&mut self.q, &mut self.qd, &mut self.qdd, &self.force);
        }
        self.x_prev.copy_from_slice(&self.x);
        self.f_prev.copy_from_slice(&self.f);
        self.update_outputs();
        Ok(())
    }

    fn first_non_finite_output(&mut self) -> Option<u32> {
        if self.dirty {
            self.update_outputs();
        }
        // inputs and parameters are stored elsewhere and are finite (checked by the export layer)
        self.out.iter().position(|v| !v.is_finite()).map(|k| k as u32)
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.u32(STATE_VERSION);
        w.u32(self.initialized as u32);
        w.f64(self.max_step);
        for v in [&self.q, &self.qd, &self.qdd, &self.x, &self.f, &self.x_prev, &self.f_prev] {
            w.f64s(v);
        }
    }

    fn restore_state(&mut self, r: &mut StateReader) -> Result<(), String> {
        let ver = r.u32()?;
        if ver != STATE_VERSION {
            return Err(format!("bridge state version {ver}, expected {STATE_VERSION}"));
        }
        let initialized = match r.u32()? {
            0 => false,
            1 => true,
            v => return Err(format!("bridge state: invalid initialized flag {v}")),
        };
        let ms = r.f64()?;
        if ms < 1e-7 {
            return Err(format!("max_step {ms} in state must be >= 1e-7 s"));
        }
        // validate the whole payload before touching the instance
        let start = r.clone();
        let (nm, nc) = (self.q.len(), self.n_ch);
        for n in [nm, nm, nm, nc, nc, nc, nc] {
            r.check_f64s(n)?;
        }
        let mut r2 = start;
        for v in [&mut self.q, &mut self.qd, &mut self.qdd, &mut self.x, &mut self.f, &mut self.x_prev, &mut self.f_prev] {
            r2.f64s_into(v)?;
        }
        if ms != self.max_step {
            self.integ = None;
        }
        self.max_step = ms;
        self.initialized = initialized;
        self.dirty = true; // outputs recomputed on the next read
        Ok(())
    }

    fn reset(&mut self) {
        self.initialized = false;
        self.dirty = true;
        self.max_step = self.max_step_default;
        self.integ = None;
        for v in [&mut self.q, &mut self.qd, &mut self.qdd, &mut self.f, &mut self.f_prev] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
        self.x.iter_mut().for_each(|x| *x = X_OFF);
        self.x_prev.iter_mut().for_each(|x| *x = X_OFF);
        self.out.iter_mut().for_each(|x| *x = 0.0);
    }
}
