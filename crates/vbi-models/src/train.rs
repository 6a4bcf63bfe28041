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
//! Variables are grouped by field (every `contact[i].x`, then every `.Fz`, `.z`, `.vz`, `.az`):
//! each field is one contiguous block of value references.
//!
//! **Spatial vehicles** (`27dof`, `vbi_core::vehicle3d`): each axle also gives `contact[i].Fy`
//! (lateral force on the rail, positive right) and `.Mx` (roll moment about +x) and takes the
//! rail's `.y/.vy/.ay` and `.rx/.vrx/.arx`; the fields are ordered x, Fz, Fy, Mx, z, y, rx, vz,
//! vy, vrx, az, ay, arx, so that every rail displacement, velocity and acceleration is one block.
//! Unconnected lateral inputs stay 0: a laterally rigid track. Cars also give `car[k].y`,
//! `car[k].ay` (body lateral displacement and acceleration).
//!
//! Resources: `train.csv` (the train file format of `vbi_core::train`), `vehicle.cfg` (`name`,
//! `model` = moving-load | sprung-mass | 2dof | 3dof | 27dof, `suspension_scale`, `max_step`).
use crate::common::{read_header, read_range, write_header};
use crate::config::{self, Config};
use crate::contact::{add_field, FORCE, FORCE_TEXT, FORCE_UNIT, MOTION, MOTION_TEXT, MOTION_UNIT, N_FIELDS, X, Z};
use crate::error::{ModelError, Result};
use crate::last::LastInputs;
use crate::substep::{substeps, Integrators, DEFAULT_MAX_STEP, MAX_SUBSTEPS, MIN_STEP};
use vbi_core::newmark::{Newmark, NewmarkParams, State};
use vbi_core::track::Profile;
use vbi_core::train::Train;
use vbi_core::vehicle::{FlatCoupling, LinearVehicle, Suspensions, VehicleModelKind};
use vbi_fe::FileError;
use vbi_fmi_export::{Causality, ExportedModel, ModelDescription, StateError, StateReader, StateWriter};

const STATE_VERSION: u32 = 4;
/// The train model.
///
/// Every variable lives in one table `v` indexed by value reference (parameters and inputs as
/// set, outputs as last computed); the contact fields x, Fz (outputs), z, vz, az (inputs) are
/// contiguous blocks `v[field0[f] .. field0[f] + n_axles]`.
#[derive(Debug, Clone)]
pub struct TrainModel {
    desc: ModelDescription,
    veh: LinearVehicle,
    flat: FlatCoupling,
    offsets: Vec<f64>,
    max_step: f64,
    t0: f64,
    time: f64,
    vr_speed: u32,
    vr_x0: u32,
    /// Rail components per axle (1, or 3 for a spatial vehicle).
    nc: usize,
    field0: [usize; N_FIELDS],
    vr_cars0: u32,
    /// Per car with a body: its bounce DOF and (spatial) its lateral DOF.
    cars: Vec<(usize, Option<usize>)>,
    /// The variable table.
    v: Vec<f64>,
    /// Rail inputs (z, vz, az) of the last completed step (the outputs refer to them).
    last: LastInputs,
    st: State,
    integ: Integrators<Newmark>,
    /// Outputs must be recomputed before they are read.
    dirty: bool,
    /// Initialization mode has been left (outputs then come from the last step's inputs).
    initialized: bool,
    p: Vec<f64>,
    zs: Vec<f64>,
    vs: Vec<f64>,
    /// Rail profile the wheels follow (`vbi_core::track`); `None`: the code path of a smooth rail.
    profile: Profile,
    /// Wheel displacement, velocity, acceleration (rail + profile) of the step being computed.
    wheel: [Vec<f64>; 3],
}

/// The model description of a train FMU: speed, x0, the contact fields x, Fz, z, vz, az, and the
/// car body outputs. Returns it with the value references where the blocks start and the body
/// DOFs of the cars that have one.
type Described = (ModelDescription, u32, u32, [usize; N_FIELDS], u32, Vec<(usize, Option<usize>)>);

fn describe(train: &Train, veh: &LinearVehicle, name: &str, model: &str) -> Described {
    let na = veh.contacts.len();
    let text = format!("Train '{}' ({} axles, {} vehicles) as {} model, {} DOFs", train.name, na, train.vehicles.len(), model, veh.n_dof());
    let mut d = ModelDescription::new(name, "vbi_vehicle", &text);
    let length = veh.contacts.last().map(|c| c.offset).unwrap_or(0.0);
    d.default_experiment = (0.0, ((60.0 + length) / train.speed).ceil(), 1e-3);
    let vr_speed = d.add("speed".into(), Causality::Parameter, Some(train.speed), Some("m/s"), "running speed");
    let x0 = "abscissa of the first axle at the start time (negative = before the bridge)";
    let vr_x0 = d.add("x0".into(), Causality::Parameter, Some(0.0), Some("m"), x0);
    let c = &veh.contacts;
    let nc = veh.components;
    let mut field0 = [0; N_FIELDS];
    field0[X] = add_field(&mut d, na, X, Causality::Output, None, "m", |i| {
        format!("abscissa of axle {i} ({:.3} m behind the first)", c[i - 1].offset)
    });
    for k in 0..nc {
        field0[FORCE[k]] = add_field(&mut d, na, FORCE[k], Causality::Output, None, FORCE_UNIT[k], |i| {
            if k == 0 {
                format!("force on the rail, positive downward (static {:.1} kN)", c[i - 1].static_load / 1e3)
            } else {
                FORCE_TEXT[k].into()
            }
        });
    }
    // displacements of every component, then velocities, then accelerations
    for (m, what) in ["displacement", "velocity", "acceleration"].iter().enumerate() {
        for k in 0..nc {
            let f = MOTION[k][m];
            field0[f] = add_field(&mut d, na, f, Causality::Input, Some(0.0), MOTION_UNIT[k][m], |_| {
                format!("{}: {what} under the axle", MOTION_TEXT[k])
            });
        }
    }
    let vr_cars0 = d.variables.len() as u32;
    let mut cars = Vec::new();
    for (v, b) in veh.body_dofs.iter().enumerate() {
        if let Some(dof) = b {
            let lateral = veh.body_lateral.get(v).copied().flatten();
            cars.push((*dof, lateral));
            let bounce = "body bounce from static equilibrium, positive downward";
            d.add(format!("car[{}].z", v + 1), Causality::Output, None, Some("m"), bounce);
            d.add(format!("car[{}].a", v + 1), Causality::Output, None, Some("m/s2"), "body vertical acceleration");
            if lateral.is_some() {
                d.add(format!("car[{}].y", v + 1), Causality::Output, None, Some("m"), "body lateral displacement, positive right");
                d.add(format!("car[{}].ay", v + 1), Causality::Output, None, Some("m/s2"), "body lateral acceleration");
            }
        }
    }
    (d, vr_speed, vr_x0, field0, vr_cars0, cars)
}

impl TrainModel {
    /// From a train, a vehicle model name and a suspension scale factor (built-in vehicle data).
    pub fn new(train: &Train, name: &str, model: VehicleModelKind, scale: f64, max_step: f64) -> Result<Self> {
        Self::with_data(train, name, model, &Suspensions::default(), scale, max_step)
    }

    /// From a train, a vehicle model, vehicle data per kind and a suspension scale factor.
    pub fn with_data(train: &Train, name: &str, model: VehicleModelKind, data: &Suspensions, scale: f64, max_step: f64) -> Result<Self> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ModelError::Parameter { name: "suspension_scale", value: scale, rule: "must be > 0" });
        }
        let m = model.model();
        let veh = m.build(train, &data.scaled(scale))?;
        let na = veh.contacts.len();
        let nc = veh.components;
        let (d, vr_speed, vr_x0, field0, vr_cars0, cars) = describe(train, &veh, name, m.name());
        let n = veh.n_dof();
        Ok(Self {
            v: d.start_values(),
            desc: d,
            flat: FlatCoupling::new(&veh),
            offsets: veh.contacts.iter().map(|c| c.offset).collect(),
            max_step,
            t0: 0.0,
            time: 0.0,
            vr_speed,
            vr_x0,
            nc,
            field0,
            vr_cars0,
            cars,
            last: LastInputs::new(field0[Z]..field0[Z] + 3 * nc * na),
            st: State::zeros(n),
            integ: Integrators::default(),
            dirty: true,
            initialized: false,
            p: vec![0.0; n],
            zs: vec![0.0; nc * na],
            vs: vec![0.0; nc * na],
            profile: Profile::None,
            wheel: [vec![0.0; nc * na], vec![0.0; nc * na], vec![0.0; nc * na]],
            veh,
        })
    }

    /// From resource texts (the same parsing the binary does at instantiation), with the built-in
    /// vehicle data.
    pub fn from_texts(train_text: &str, train_file: &str, cfg_text: &str, cfg_file: &str) -> Result<Self> {
        Self::from_texts_with(train_text, train_file, cfg_text, cfg_file, None)
    }

    /// [`TrainModel::from_texts`] with a vehicle data file's text and name (`vbi_core::vehicle::Suspensions`).
    pub fn from_texts_with(
        train_text: &str,
        train_file: &str,
        cfg_text: &str,
        cfg_file: &str,
        vehicles: Option<(&str, &str)>,
    ) -> Result<Self> {
        let mut trains = Train::parse_csv(train_text, train_file)?;
        if trains.is_empty() {
            return Err(FileError { file: train_file.into(), line: 0, field: "-".into(), reason: "no axles".into() }.into());
        }
        let train = trains.remove(0).1;
        let cfg = Config::parse(cfg_text, cfg_file)?;
        cfg.only(&["name", "model", "suspension_scale", "max_step", "irregularity", "vehicles"])?;
        let scale = cfg.num("suspension_scale", 1.0, |x| x > 0.0, "must be > 0")?;
        let h = cfg.num("max_step", DEFAULT_MAX_STEP, |x| x >= MIN_STEP, "must be >= 1e-7 s")?;
        let model: VehicleModelKind = cfg.parse_field("model", VehicleModelKind::ThreeDof)?;
        let data = match vehicles {
            Some((text, file)) => Suspensions::parse(text, file)?,
            None => Suspensions::default(),
        };
        let mut m = Self::with_data(&train, cfg.str("name").unwrap_or("train"), model, &data, scale, h)?;
        if vehicles.is_some() {
            // FMUs with other vehicle data get other GUIDs
            let digest = vbi_fmi_export::description::fnv64(format!("{data:?}").as_bytes(), vbi_fmi_export::description::FNV_OFFSET);
            m.desc.description += &format!("; vehicle data {digest:016x}");
        }
        Ok(m)
    }

    /// The same model on a rail with a profile (see `docs/interface.md`): the wheels follow
    /// `rail + r(x)`, `ż + v r′`, `z̈ + v² r″`. With `Profile::None` nothing changes.
    pub fn with_profile(mut self, profile: Profile) -> Self {
        if !profile.is_none() {
            // a digest of the profile in the description, so that FMUs on different rails have
            // different GUIDs (the profile itself may hold thousands of samples)
            let digest = vbi_fmi_export::description::fnv64(format!("{profile:?}").as_bytes(), vbi_fmi_export::description::FNV_OFFSET);
            self.desc.description += &format!("; rail profile {digest:016x}");
        }
        self.profile = profile;
        self.dirty = true;
        self
    }

    /// The wheels' displacement, velocity and acceleration at time t from the rail's (into
    /// `self.wheel`; the profile is vertical, the other components are the rail's).
    fn wheel_at(&mut self, t: f64, z: &[f64], vz: &[f64], az: Option<&[f64]>) {
        let v = self.v[self.vr_speed as usize];
        let x1 = self.v[self.vr_x0 as usize] + v * (t - self.t0);
        let [zw, vw, aw] = &mut self.wheel;
        zw.copy_from_slice(z);
        vw.copy_from_slice(vz);
        if let Some(az) = az {
            aw.copy_from_slice(az);
        }
        for i in 0..self.offsets.len() {
            let (r, d, dd) = self.profile.eval(x1 - self.offsets[i]);
            zw[i] = z[i] + r;
            vw[i] = vz[i] + v * d;
            if let Some(az) = az {
                aw[i] = az[i] + v * v * dd;
            }
        }
    }

    /// The rail displacement and velocity at sub-step `s` of `ns` (into `self.zs`, `self.vs`),
    /// interpolated linearly from the last step's inputs to the current ones; at `s == ns`
    /// exactly the current inputs.
    fn rail_at_substep(&mut self, s: usize, ns: usize) {
        let na = self.nc * self.na();
        let (z0, v0) = (self.field0[Z], self.field0[Z] + na);
        let r = s as f64 / ns as f64;
        let last = self.last.get(&self.v);
        let (zp, vzp) = (&last[..na], &last[na..2 * na]);
        for i in 0..na {
            let (z, vz) = (self.v[z0 + i], self.v[v0 + i]);
            self.zs[i] = if s == ns { z } else { zp[i] + r * (z - zp[i]) };
            self.vs[i] = if s == ns { vz } else { vzp[i] + r * (vz - vzp[i]) };
        }
    }

    /// The linear vehicle system.
    pub fn vehicle(&self) -> &LinearVehicle {
        &self.veh
    }

    fn na(&self) -> usize {
        self.offsets.len()
    }

    fn field(&self, f: usize) -> std::ops::Range<usize> {
        self.field0[f]..self.field0[f] + self.na()
    }

    /// Outputs at the end of the last completed step, from its inputs (`last`), not
    /// from inputs already set for the next step. Before initialization ends, from the current inputs.
    fn update_outputs(&mut self) {
        self.dirty = false;
        let na = self.nc * self.na();
        let x1 = self.v[self.vr_x0 as usize] + self.v[self.vr_speed as usize] * (self.time - self.t0);
        let (xr, fr) = (self.field(X), self.field0[FORCE[0]]..self.field0[FORCE[0]] + na);
        // the outputs x, Fz lie before the inputs z, vz, az in the table
        let (outs, ins) = self.v.split_at_mut(self.field0[Z]);
        let current = &ins[..3 * na];
        // before initialization ends, from the current inputs
        let zin = if self.initialized { self.last.get_from(current) } else { current };
        let (z, rest) = zin.split_at(na);
        let (vz, az) = rest.split_at(na);
        if self.profile.is_none() {
            self.flat.contact_forces(self.st.u.as_slice(), self.st.v.as_slice(), z, vz, az, &mut outs[fr]);
            for (x, o) in outs[xr].iter_mut().zip(&self.offsets) {
                *x = x1 - o;
            }
        } else {
            // the wheels ride on rail + profile (the table's borrow ends with the copies)
            let (z, vz, az) = (z.to_vec(), vz.to_vec(), az.to_vec());
            self.wheel_at(self.time, &z, &vz, Some(&az));
            let mut f = vec![0.0; na];
            let [zw, vw, aw] = &self.wheel;
            self.flat.contact_forces(self.st.u.as_slice(), self.st.v.as_slice(), zw, vw, aw, &mut f);
            self.v[fr].copy_from_slice(&f);
            for (x, o) in self.v[xr].iter_mut().zip(&self.offsets) {
                *x = x1 - o;
            }
        }
        let mut o = self.vr_cars0 as usize;
        for &(dof, lateral) in &self.cars {
            self.v[o] = self.st.u[dof];
            self.v[o + 1] = self.st.a[dof];
            o += 2;
            if let Some(l) = lateral {
                self.v[o] = self.st.u[l];
                self.v[o + 1] = self.st.a[l];
                o += 2;
            }
        }
    }
}

impl ExportedModel for TrainModel {
    const MODEL_IDENTIFIER: &'static str = "vbi_vehicle";
    type Error = ModelError;

    fn instantiate(resources: Option<&std::path::Path>) -> Result<Self> {
        let (t, tf) = config::read(resources, "train.csv")?;
        let (c, cf) = config::read(resources, "vehicle.cfg")?;
        // optional: `vehicles,<resource file>` — vehicle data per kind (vbi_core::vehicle::Suspensions)
        let veh = match Config::parse(&c, &cf)?.str("vehicles") {
            Some(name) => Some(config::read(resources, name)?),
            None => None,
        };
        let m = Self::from_texts_with(&t, &tf, &c, &cf, veh.as_ref().map(|(a, b)| (a.as_str(), b.as_str())))?;
        // optional: `irregularity,<resource file>` — the rail profile (vbi_core::track format)
        match Config::parse(&c, &cf)?.str("irregularity") {
            Some(name) => {
                let (p, pf) = config::read(resources, name)?;
                Ok(m.with_profile(Profile::parse(&p, &pf)?))
            }
            None => Ok(m),
        }
    }

    fn description(&self) -> &ModelDescription {
        &self.desc
    }

    fn check_real(&self, vr: u32, value: f64) -> Result<()> {
        if vr == self.vr_speed && value <= 0.0 {
            return Err(ModelError::Parameter { name: "speed", value, rule: "m/s must be > 0" });
        }
        Ok(())
    }

    fn enter_initialization_mode(&mut self, start_time: f64) {
        self.t0 = start_time;
        self.time = start_time;
        self.dirty = true;
    }

    fn set_real_range(&mut self, first: u32, values: &[f64]) -> Result<()> {
        self.last.write(&mut self.v, first as usize, values);
        // before the first step the outputs follow the inputs and parameters
        self.dirty |= !self.initialized;
        Ok(())
    }

    fn get_real_range(&mut self, first: u32, out: &mut [f64]) {
        if self.dirty {
            self.update_outputs();
        }
        read_range(&self.v, first, out);
    }

    fn exit_initialization_mode(&mut self, t0: f64) -> Result<()> {
        self.t0 = t0;
        self.time = t0;
        let n = self.veh.n_dof();
        self.st = State::zeros(n);
        self.last.step_done();
        if n > 0 {
            // ü₀ = M⁻¹ p₀ (u = u̇ = 0: static equilibrium)
            let w = self.nc * self.na();
            let (z, vz) = (self.field0[Z]..self.field0[Z] + w, self.field0[Z] + w..self.field0[Z] + 2 * w);
            if self.profile.is_none() {
                self.flat.rhs(&self.v[z], &self.v[vz], &mut self.p);
            } else {
                let (zz, vv) = (self.v[z].to_vec(), self.v[vz].to_vec());
                self.wheel_at(t0, &zz, &vv, None);
                self.flat.rhs(&self.wheel[0], &self.wheel[1], &mut self.p);
            }
            for d in 0..n {
                self.st.a[d] = self.p[d] / self.veh.m[(d, d)];
            }
        }
        self.initialized = true;
        self.update_outputs();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        let n = self.veh.n_dof();
        let (ns, hs) = substeps(h, self.max_step).map_err(|count| ModelError::TooManySubsteps { count, max: MAX_SUBSTEPS as f64 })?;
        if n > 0 {
            let veh = &self.veh;
            let mut cache = std::mem::take(&mut self.integ);
            let built = cache.get(hs, |hs| Newmark::new(veh.m.clone(), veh.c.clone(), veh.k.clone(), hs, NewmarkParams::default()));
            let integ = match built {
                Ok(g) => g,
                Err(e) => {
                    self.integ = cache;
                    return Err(e.into());
                }
            };
            let rough = !self.profile.is_none();
            for s in 1..=ns {
                self.rail_at_substep(s, ns);
                if rough {
                    // plus the profile under each wheel
                    let (zz, vv) = (std::mem::take(&mut self.zs), std::mem::take(&mut self.vs));
                    self.wheel_at(t + s as f64 * hs, &zz, &vv, None);
                    (self.zs, self.vs) = (zz, vv);
                    self.flat.rhs(&self.wheel[0], &self.wheel[1], &mut self.p);
                } else {
                    self.flat.rhs(&self.zs, &self.vs, &mut self.p);
                }
                integ.step(&mut self.st, &self.p);
            }
            self.integ = cache;
        }
        self.last.step_done();
        self.time = t + h;
        self.update_outputs();
        Ok(())
    }

    fn first_non_finite_output(&mut self) -> Option<u32> {
        if self.dirty {
            self.update_outputs();
        }
        // the computed outputs: contact x and Fz (one block), car z and a (the last block)
        let (a, b, c) = (self.field0[X], self.field0[Z], self.vr_cars0 as usize);
        if vbi_fmi_export::abi::all_finite(&self.v[a..b]) && vbi_fmi_export::abi::all_finite(&self.v[c..]) {
            return None;
        }
        (a..b).chain(c..self.v.len()).find(|&k| !self.v[k].is_finite()).map(|k| k as u32)
    }

    fn save_state(&self, w: &mut StateWriter) {
        write_header(w, STATE_VERSION, self.initialized);
        for x in [self.v[self.vr_speed as usize], self.v[self.vr_x0 as usize], self.max_step, self.t0, self.time] {
            w.f64(x);
        }
        for v in [self.st.u.as_slice(), self.st.v.as_slice(), self.st.a.as_slice()] {
            w.f64s(v);
        }
        let nw = self.nc * self.na();
        for k in 0..3 {
            let at = self.field0[Z] + k * nw;
            w.f64s(&self.v[at..at + nw]);
        }
        self.last.save(w);
    }

    fn restore_state(&mut self, r: &mut StateReader) -> Result<()> {
        let initialized = read_header(r, "train", STATE_VERSION)?;
        let (speed, x0, ms, t0, time) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?);
        if speed <= 0.0 {
            return Err(StateError::Invalid { model: "train", field: "speed", value: speed.to_string(), reason: "must be > 0" }.into());
        }
        if ms < MIN_STEP {
            return Err(
                StateError::Invalid { model: "train", field: "max_step", value: ms.to_string(), reason: "must be >= 1e-7 s" }.into()
            );
        }
        // validate the whole payload before touching the instance
        let (n, na) = (self.veh.n_dof(), self.nc * self.na());
        let start = r.clone();
        for k in [n, n, n, na, na, na] {
            r.check_f64s(k)?;
        }
        self.last.check(r)?;
        let mut r2 = start;
        for v in [self.st.u.as_mut_slice(), self.st.v.as_mut_slice(), self.st.a.as_mut_slice()] {
            r2.f64s_into(v)?;
        }
        for k in 0..3 {
            let at = self.field0[Z] + k * na;
            r2.f64s_into(&mut self.v[at..at + na])?;
        }
        self.last.restore(&mut r2)?;
        if ms != self.max_step {
            self.integ.clear();
        }
        self.v[self.vr_speed as usize] = speed;
        self.v[self.vr_x0 as usize] = x0;
        (self.max_step, self.t0, self.time) = (ms, t0, time);
        self.initialized = initialized;
        self.dirty = true; // outputs recomputed on the next read
        Ok(())
    }

    fn reset(&mut self) {
        self.initialized = false;
        self.dirty = true;
        self.t0 = 0.0;
        self.time = 0.0;
        self.st = State::zeros(self.veh.n_dof());
        self.v = self.desc.start_values();
        self.last.step_done(); // the start values
    }
}
