//! A co-simulation slave seen only through the FMI 2.0 C ABI (via the `fmi` crate).
use crate::error::{CosimError, Result};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::Causality;
use fmi::traits::FmiImport;
use std::collections::HashMap;
use std::path::Path;

/// A variable of a slave.
#[derive(Debug, Clone)]
pub struct Var {
    /// Name.
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// Causality.
    pub causality: Causality,
}

/// What the connection logic needs to know of an FMU: its instance name and real variables.
pub trait Vars {
    /// Instance name.
    fn name(&self) -> &str;
    /// All real variables.
    fn vars(&self) -> &[Var];
    /// Variable by name.
    fn var(&self, name: &str) -> Option<&Var>;
}

/// An FMU's interface read from its model description, without instantiating it.
#[derive(Debug, Clone)]
pub struct Interface {
    /// Instance name.
    pub name: String,
    /// All real variables.
    pub vars: Vec<Var>,
    by_name: HashMap<String, usize>,
    /// The model description's GUID.
    pub guid: String,
}

impl Interface {
    /// Read the model description of the FMU at `path` for an instance `name`.
    pub fn read(name: &str, path: &Path) -> Result<Self> {
        let import: Fmi2Import =
            fmi::import::from_path(path).map_err(|e| CosimError::Import { path: path.into(), reason: e.to_string() })?;
        let (vars, guid) = real_vars(&import, path)?;
        let by_name = vars.iter().enumerate().map(|(i, v)| (v.name.clone(), i)).collect();
        Ok(Self { name: name.into(), vars, by_name, guid })
    }
}

impl Vars for Interface {
    fn name(&self) -> &str {
        &self.name
    }
    fn vars(&self) -> &[Var] {
        &self.vars
    }
    fn var(&self, name: &str) -> Option<&Var> {
        self.by_name.get(name).map(|&i| &self.vars[i])
    }
}

impl Vars for Slave {
    fn name(&self) -> &str {
        &self.name
    }
    fn vars(&self) -> &[Var] {
        &self.vars
    }
    fn var(&self, name: &str) -> Option<&Var> {
        Slave::var(self, name)
    }
}

/// The real variables and the GUID of an imported co-simulation FMU.
fn real_vars(import: &Fmi2Import, path: &Path) -> Result<(Vec<Var>, String)> {
    let md = import.model_description();
    if md.co_simulation.is_none() {
        return Err(CosimError::NotCoSimulation { path: path.into() });
    }
    let vars = md
        .get_model_variables()
        .filter(|v| matches!(v.elem, fmi::fmi2::schema::ScalarVariableElement::Real { .. }))
        .map(|v| Var { name: v.name.clone(), vr: v.value_reference, causality: v.causality.clone() })
        .collect();
    Ok((vars, md.guid.clone()))
}

/// One loaded and instantiated FMU.
pub struct Slave {
    /// Instance name (scenario key).
    pub name: String,
    /// All real variables.
    pub vars: Vec<Var>,
    by_name: HashMap<String, usize>,
    inst: InstanceCS,
    /// Saved state for rollback.
    state: Option<fmi::fmi2::instance::FmuState>,
    /// The importer (keeps the unpacked archive alive; must outlive the instance).
    _import: Fmi2Import,
}

fn messages() -> Vec<String> {
    crate::logsink::take()
}

impl Slave {
    /// Load and instantiate an FMU.
    pub fn load(name: &str, path: &Path) -> Result<Self> {
        let import: Fmi2Import =
            fmi::import::from_path(path).map_err(|e| CosimError::Import { path: path.into(), reason: e.to_string() })?;
        let (vars, _) = real_vars(&import, path)?;
        let by_name = vars.iter().enumerate().map(|(i, v)| (v.name.clone(), i)).collect();
        let inst = import.instantiate_cs(name, false, true).map_err(|e| CosimError::Fmi {
            instance: name.into(),
            call: format!("fmi2Instantiate ({})", path.display()),
            status: e.to_string(),
            messages: messages(),
        })?;
        Ok(Self { name: name.into(), vars, by_name, inst, state: None, _import: import })
    }

    /// Variable by name.
    pub fn var(&self, name: &str) -> Option<&Var> {
        self.by_name.get(name).map(|&i| &self.vars[i])
    }

    fn check(&self, what: &str, r: Result<fmi::fmi2::Fmi2Res, fmi::fmi2::Fmi2Error>) -> Result<()> {
        r.map(|_| ()).map_err(|e| CosimError::Fmi {
            instance: self.name.clone(),
            call: what.into(),
            status: format!("{e:?}"),
            messages: messages(),
        })
    }

    /// SetupExperiment + EnterInitializationMode.
    pub fn setup(&mut self, t0: f64, params: &[(u32, f64)]) -> Result<()> {
        let r = self.inst.setup_experiment(None, t0, None);
        self.check("fmi2SetupExperiment", r)?;
        if !params.is_empty() {
            let (vr, v): (Vec<u32>, Vec<f64>) = params.iter().copied().unzip();
            let r = self.inst.set_real(&vr, &v);
            self.check("fmi2SetReal (parameters)", r)?;
        }
        let r = self.inst.enter_initialization_mode();
        self.check("fmi2EnterInitializationMode", r)
    }

    /// ExitInitializationMode.
    pub fn exit_init(&mut self) -> Result<()> {
        let r = self.inst.exit_initialization_mode();
        self.check("fmi2ExitInitializationMode", r)
    }

    /// Set reals.
    pub fn set(&mut self, vr: &[u32], v: &[f64]) -> Result<()> {
        let r = self.inst.set_real(vr, v);
        self.check("fmi2SetReal", r)
    }

    /// Get reals (checked finite).
    #[allow(clippy::eq_op)] // x − x on purpose: NaN unless x is finite
    pub fn get(&mut self, vr: &[u32], v: &mut [f64], t: f64) -> Result<()> {
        let r = self.inst.get_real(vr, v);
        self.check("fmi2GetReal", r)?;
        // branch-free scan first (x − x is NaN unless x is finite; the sums vectorise), the
        // position only on failure
        let mut acc = [0.0f64; 4];
        let mut chunks = v.chunks_exact(4);
        for c in &mut chunks {
            for k in 0..4 {
                acc[k] += c[k] - c[k];
            }
        }
        let tail: f64 = chunks.remainder().iter().map(|x| x - x).sum();
        if acc.iter().sum::<f64>() + tail != 0.0 {
            let k = v.iter().position(|x| !x.is_finite()).unwrap_or_default();
            let name = self.vars.iter().find(|x| x.vr == vr[k]).map(|x| x.name.clone()).unwrap_or_default();
            return Err(CosimError::NonFiniteOutput { instance: self.name.clone(), variable: name, value: v[k], t });
        }
        Ok(())
    }

    /// DoStep.
    pub fn step(&mut self, t: f64, h: f64, final_step: bool) -> Result<()> {
        // the call's description is formatted only when it failed (a float format per step and
        // iteration was 5 % of the master's instructions)
        match self.inst.do_step(t, h, final_step) {
            Ok(_) => Ok(()),
            r => self.check(&format!("fmi2DoStep(t = {t}, h = {h})"), r),
        }
    }

    /// Save the state (fmi2GetFMUstate, overwriting the previous snapshot in place).
    pub fn save(&mut self) -> Result<()> {
        match &self.state {
            None => {
                let s = self.inst.get_fmu_state().map_err(|e| CosimError::Fmi {
                    instance: self.name.clone(),
                    call: "fmi2GetFMUstate".into(),
                    status: format!("{e:?}"),
                    messages: messages(),
                })?;
                self.state = Some(s);
            }
            Some(s) => {
                let st = self.inst.update_fmu_state(s);
                let r: Result<fmi::fmi2::Fmi2Res, fmi::fmi2::Fmi2Error> = fmi::traits::FmiStatus::ok(st);
                self.check("fmi2GetFMUstate", r)?;
            }
        }
        Ok(())
    }

    /// Restore the saved state (fmi2SetFMUstate).
    pub fn restore(&mut self) -> Result<()> {
        let s = self.state.as_ref().ok_or(CosimError::NotInitialized)?;
        let st = self.inst.set_fmu_state(s);
        let r: Result<fmi::fmi2::Fmi2Res, fmi::fmi2::Fmi2Error> = fmi::traits::FmiStatus::ok(st);
        self.check("fmi2SetFMUstate", r)
    }

    /// Terminate.
    pub fn terminate(&mut self) -> Result<()> {
        let r = self.inst.terminate();
        self.check("fmi2Terminate", r)
    }
}
