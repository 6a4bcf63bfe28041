//! A train as a co-simulation model.
//!
//! The vehicle DOFs obey `M ü + C u̇ + K u = Σ gₛ (kₛ zᵢ + cₛ vzᵢ)` (see `vbi_core::vehicle`),
//! integrated with Newmark (average acceleration, effective matrix factorised once per step size)
//! in `⌈h / max_step⌉` sub-steps with linearly interpolated rail inputs. Axle i runs at
//! `xᵢ(t) = x0 + speed·(t − t₀) − offsetᵢ` (x0: first axle at the start time t₀; negative = before
//! the bridge). Outputs at the end of the step: `contact[i].x`, `contact[i].Fz` (static + dynamic
//! force on the rail, positive downward), and for every vehicle with a body DOF `car[k].z`,
//! `car[k].a` (body bounce displacement from static equilibrium, and acceleration).
//!
//! Resources: `train.csv` (the train file format of `vbi_core::train`), `vehicle.cfg` (`name`,
//! `model` = moving-load | sprung-mass | 2dof | 3dof, `suspension_scale`, `max_step`).
use crate::config::{self, Config};
use fmi_export::{Causality, Model, ModelDescription, StateReader, StateWriter};
use vbi_core::newmark::{Newmark, NewmarkParams, State};
use vbi_core::train::Train;
use vbi_core::vehicle::{model_by_name, LinearVehicle, Suspensions};

const STATE_VERSION: u32 = 2;
/// Sub-steps allowed in one communication step.
const MAX_SUBSTEPS: f64 = 1e6;

/// The train model.
#[derive(Debug, Clone)]
pub struct TrainModel {
    desc: ModelDescription,
    veh: LinearVehicle,
    speed_default: f64,
    speed: f64,
    x0: f64,
    max_step: f64,
    t0: f64,
    time: f64,
    vr_speed: u32,
    vr_x0: u32,
    vr_contact0: u32,
    vr_cars0: u32,
    cars: Vec<usize>,
    z: Vec<f64>,
    vz: Vec<f64>,
    az: Vec<f64>,
    zp: Vec<f64>,
    vzp: Vec<f64>,
    azp: Vec<f64>,
    st: State,
    integ: Option<Newmark>,
    out: Vec<f64>,
    dirty: bool,
    /// Initialization mode has been left (outputs then come from the last step's inputs).
    initialized: bool,
    p: Vec<f64>,
    zs: Vec<f64>,
    vs: Vec<f64>,
}

impl TrainModel {
    /// From a train, a vehicle model name and a suspension scale factor.
    pub fn new(train: &Train, name: &str, model: &str, scale: f64, max_step: f64) -> Result<Self, String> {
        let m = model_by_name(model).map_err(|e| e.to_string())?;
        if !(scale.is_finite() && scale > 0.0) {
            return Err(format!("suspension_scale = {scale} must be > 0"));
        }
        let veh = m.build(train, &Suspensions::default().scaled(scale)).map_err(|e| e.to_string())?;
        let na = veh.contacts.len();
        let mut d = ModelDescription::new(
            name,
            "vbi_vehicle",
            &format!(
                "Train '{}' ({} axles, {} vehicles) as {} model, {} DOFs",
                train.name,
                na,
                train.vehicles.len(),
                m.name(),
                veh.n_dof()
            ),
        );
        let length = veh.contacts.last().map(|c| c.offset).unwrap_or(0.0);
        d.default_experiment = (0.0, ((60.0 + length) / train.speed).ceil(), 1e-3);
        let vr_speed = d.add("speed".into(), Causality::Parameter, Some(train.speed), Some("m/s"), "running speed");
        let vr_x0 = d.add(
            "x0".into(),
            Causality::Parameter,
            Some(0.0),
            Some("m"),
            "abscissa of the first axle at the start time (negative = before the bridge)",
        );
        let vr_contact0 = d.variables.len() as u32;
        for (i, c) in veh.contacts.iter().enumerate() {
            let k = i + 1;
            d.add(
                format!("contact[{k}].x"),
                Causality::Output,
                None,
                Some("m"),
                &format!("abscissa of axle {k} ({:.3} m behind the first)", c.offset),
            );
            d.add(
                format!("contact[{k}].Fz"),
                Causality::Output,
                None,
                Some("N"),
                &format!("force on the rail, positive downward (static {:.1} kN)", c.static_load / 1e3),
            );
            d.add(format!("contact[{k}].z"), Causality::Input, Some(0.0), Some("m"), "rail displacement under the axle, positive downward");
            d.add(format!("contact[{k}].vz"), Causality::Input, Some(0.0), Some("m/s"), "rail velocity under the axle");
            d.add(format!("contact[{k}].az"), Causality::Input, Some(0.0), Some("m/s2"), "rail acceleration under the axle");
        }
        let vr_cars0 = d.variables.len() as u32;
        let mut cars = Vec::new();
        for (v, b) in veh.body_dofs.iter().enumerate() {
            if let Some(dof) = b {
                cars.push(*dof);
                d.add(
                    format!("car[{}].z", v + 1),
                    Causality::Output,
                    None,
                    Some("m"),
                    "body bounce from static equilibrium, positive downward",
                );
                d.add(format!("car[{}].a", v + 1), Causality::Output, None, Some("m/s2"), "body vertical acceleration");
            }
        }
        let n = veh.n_dof();
        let nvar = d.variables.len();
        Ok(Self {
            desc: d,
            speed_default: train.speed,
            speed: train.speed,
            x0: 0.0,
            max_step,
            t0: 0.0,
            time: 0.0,
            vr_speed,
            vr_x0,
            vr_contact0,
            vr_cars0,
            cars,
            z: vec![0.0; na],
            vz: vec![0.0; na],
            az: vec![0.0; na],
            zp: vec![0.0; na],
            vzp: vec![0.0; na],
            azp: vec![0.0; na],
            st: State::zeros(n),
            integ: None,
            out: vec![0.0; nvar],
            dirty: true,
            initialized: false,
            p: vec![0.0; n],
            zs: vec![0.0; na],
            vs: vec![0.0; na],
            veh,
        })
    }

    /// From resource texts (the same parsing the binary does at instantiation).
    pub fn from_texts(train_text: &str, train_file: &str, cfg_text: &str, cfg_file: &str) -> Result<Self, String> {
        let mut trains = Train::parse_csv(train_text, train_file).map_err(|e| e.to_string())?;
        if trains.is_empty() {
            return Err(format!("{train_file}: no axles"));
        }
        let train = trains.remove(0).1;
        let cfg = Config::parse(cfg_text, cfg_file)?;
        cfg.only(&["name", "model", "suspension_scale", "max_step"])?;
        let scale = cfg.num("suspension_scale", 1.0, |x| x > 0.0, "must be > 0")?;
        let h = cfg.num("max_step", 1e-3, |x| x >= 1e-7, "must be >= 1e-7 s")?;
        let model = cfg.str("model").unwrap_or("3dof");
        Self::new(&train, cfg.str("name").unwrap_or("train"), model, scale, h).map_err(|e| format!("{cfg_file}: {e}"))
    }

    /// The linear vehicle system.
    pub fn vehicle(&self) -> &LinearVehicle {
        &self.veh
    }

    /// Outputs at the end of the last completed step, from its inputs (`zp`, `vzp`, `azp`), not
    /// from inputs already set for the next step. Before initialization ends, from the current inputs.
    fn update_outputs(&mut self) {
        self.dirty = false;
        let (u, ud) = (self.st.u.as_slice(), self.st.v.as_slice());
        let (z, vz, az) = if self.initialized { (&self.zp, &self.vzp, &self.azp) } else { (&self.z, &self.vz, &self.az) };
        for i in 0..self.veh.contacts.len() {
            let base = self.vr_contact0 as usize + 5 * i;
            self.out[base] = self.x0 + self.speed * (self.time - self.t0) - self.veh.contacts[i].offset;
            self.out[base + 1] = self.veh.contact_force(i, u, ud, z[i], vz[i], az[i]);
        }
        // mirror parameters and inputs, so that every value reference reads from `out`
        self.out[self.vr_speed as usize] = self.speed;
        self.out[self.vr_x0 as usize] = self.x0;
        for i in 0..self.veh.contacts.len() {
            let base = self.vr_contact0 as usize + 5 * i;
            self.out[base + 2] = self.z[i];
            self.out[base + 3] = self.vz[i];
            self.out[base + 4] = self.az[i];
        }
        for (k, &dof) in self.cars.iter().enumerate() {
            self.out[self.vr_cars0 as usize + 2 * k] = self.st.u[dof];
            self.out[self.vr_cars0 as usize + 2 * k + 1] = self.st.a[dof];
        }
    }
}

impl Model for TrainModel {
    const MODEL_IDENTIFIER: &'static str = "vbi_vehicle";

    fn instantiate(resources: Option<&std::path::Path>) -> Result<Self, String> {
        let (t, tf) = config::read(resources, "train.csv")?;
        let (c, cf) = config::read(resources, "vehicle.cfg")?;
        Self::from_texts(&t, &tf, &c, &cf)
    }

    fn description(&self) -> &ModelDescription {
        &self.desc
    }

    fn check_real(&self, vr: u32, value: f64) -> Result<(), String> {
        if vr == self.vr_speed && value <= 0.0 {
            return Err(format!("speed = {value} m/s must be > 0"));
        }
        Ok(())
    }

    fn enter_initialization_mode(&mut self, start_time: f64) {
        self.t0 = start_time;
        self.time = start_time;
        self.dirty = true;
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        // before the first step the outputs follow the inputs and parameters
        self.dirty |= !self.initialized;
        self.out[vr as usize] = value;
        if vr == self.vr_speed {
            self.speed = value;
            return Ok(());
        }
        if vr == self.vr_x0 {
            self.x0 = value;
            return Ok(());
        }
        let k = vr - self.vr_contact0;
        let (i, field) = ((k / 5) as usize, k % 5);
        match field {
            2 => self.z[i] = value,
            3 => self.vz[i] = value,
            4 => self.az[i] = value,
            _ => unreachable!("outputs are rejected by the export layer"),
        }
        Ok(())
    }

    fn get_real(&mut self, vr: u32) -> f64 {
        if self.dirty {
            self.update_outputs();
        }
        // inputs and parameters are mirrored into `out` (set_real, update_outputs)
        self.out[vr as usize]
    }

    fn exit_initialization_mode(&mut self, t0: f64) -> Result<(), String> {
        self.t0 = t0;
        self.time = t0;
        let n = self.veh.n_dof();
        self.st = State::zeros(n);
        if n > 0 {
            // ü₀ = M⁻¹ p₀ (u = u̇ = 0: static equilibrium)
            self.veh.rhs(&self.z, &self.vz, &mut self.p);
            for d in 0..n {
                self.st.a[d] = self.p[d] / self.veh.m[(d, d)];
            }
        }
        self.zp.copy_from_slice(&self.z);
        self.vzp.copy_from_slice(&self.vz);
        self.azp.copy_from_slice(&self.az);
        self.initialized = true;
        self.update_outputs();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let n = self.veh.n_dof();
        let nf = ((h / self.max_step) * (1.0 - 1e-12)).ceil().max(1.0);
        if nf > MAX_SUBSTEPS {
            return Err(format!("h / max_step = {nf:.3e} sub-steps exceeds {MAX_SUBSTEPS:e}"));
        }
        let ns = nf as usize;
        let hs = h / ns as f64;
        if n > 0 {
            if self.integ.as_ref().map(|g| (g.h - hs).abs() > 1e-15 * hs).unwrap_or(true) {
                self.integ = Some(
                    Newmark::new(self.veh.m.clone(), self.veh.c.clone(), self.veh.k.clone(), hs, NewmarkParams::default())
                        .map_err(|e| e.to_string())?,
                );
            }
            let na = self.z.len();
            for s in 1..=ns {
                if s == ns {
                    self.zs.copy_from_slice(&self.z);
                    self.vs.copy_from_slice(&self.vz);
                } else {
                    let r = s as f64 / ns as f64;
                    for i in 0..na {
                        self.zs[i] = self.zp[i] + r * (self.z[i] - self.zp[i]);
                        self.vs[i] = self.vzp[i] + r * (self.vz[i] - self.vzp[i]);
                    }
                }
                self.veh.rhs(&self.zs, &self.vs, &mut self.p);
                self.integ.as_mut().expect("set above").step(&mut self.st, &self.p);
            }
        }
        self.zp.copy_from_slice(&self.z);
        self.vzp.copy_from_slice(&self.vz);
        self.azp.copy_from_slice(&self.az);
        self.time = t + h;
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
        for x in [self.speed, self.x0, self.max_step, self.t0, self.time] {
            w.f64(x);
        }
        for v in
            [self.st.u.as_slice(), self.st.v.as_slice(), self.st.a.as_slice(), &self.z, &self.vz, &self.az, &self.zp, &self.vzp, &self.azp]
        {
            w.f64s(v);
        }
    }

    fn restore_state(&mut self, r: &mut StateReader) -> Result<(), String> {
        let ver = r.u32()?;
        if ver != STATE_VERSION {
            return Err(format!("train state version {ver}, expected {STATE_VERSION}"));
        }
        let initialized = match r.u32()? {
            0 => false,
            1 => true,
            v => return Err(format!("train state: invalid initialized flag {v}")),
        };
        let (speed, x0, ms, t0, time) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?);
        if speed <= 0.0 || ms < 1e-7 {
            return Err("speed > 0 and max_step >= 1e-7 s are required in a state".into());
        }
        // validate the whole payload before touching the instance
        let (n, na) = (self.veh.n_dof(), self.z.len());
        let start = r.clone();
        for k in [n, n, n, na, na, na, na, na, na] {
            r.check_f64s(k)?;
        }
        let mut r2 = start;
        for v in [
            self.st.u.as_mut_slice(),
            self.st.v.as_mut_slice(),
            self.st.a.as_mut_slice(),
            &mut self.z,
            &mut self.vz,
            &mut self.az,
            &mut self.zp,
            &mut self.vzp,
            &mut self.azp,
        ] {
            r2.f64s_into(v)?;
        }
        if ms != self.max_step {
            self.integ = None;
        }
        (self.speed, self.x0, self.max_step, self.t0, self.time) = (speed, x0, ms, t0, time);
        self.initialized = initialized;
        self.dirty = true; // outputs recomputed on the next read
        Ok(())
    }

    fn reset(&mut self) {
        self.initialized = false;
        self.dirty = true;
        self.speed = self.speed_default;
        self.x0 = 0.0;
        self.t0 = 0.0;
        self.time = 0.0;
        self.st = State::zeros(self.veh.n_dof());
        for v in [&mut self.z, &mut self.vz, &mut self.az, &mut self.zp, &mut self.vzp, &mut self.azp] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
        self.out.iter_mut().for_each(|x| *x = 0.0);
    }
}
