//! Scenario files (TOML) — see `docs/scenario.md`.
//!
//! ```toml
//! [[fmu]]                         # slaves, in Gauss–Seidel order
//! name = "bridge"
//! path = "bridge.fmu"             # relative to this file
//! [[fmu]]
//! name = "train"
//! path = "ec1_1_3dof.fmu"
//! parameters = { speed = 55.56, x0 = 0.0 }
//!
//! [time]
//! step = 0.001                    # communication step (s)
//! # end = 10.0                    # default: until every contact[i].x is beyond the bridge's
//! free_vibration = 3.0            # track.x_end, plus this many seconds
//!
//! [coupling]                      # see master::Coupling
//! scheme = "strong"               # strong | weak-jacobi | weak-gauss-seidel
//!
//! [record]
//! variables = ["bridge.midspan.w", "bridge.midspan.a", "train.contact[1].Fz", "train.car[1].a"]
//! ```
use crate::master::Coupling;
use anyhow::{anyhow, bail, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One FMU entry.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct FmuEntry {
    /// Instance name.
    pub name: String,
    /// Path to the .fmu.
    pub path: PathBuf,
    /// Parameter values by variable name.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
}

/// Time settings.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// Start time (s).
    #[serde(default)]
    pub start: f64,
    /// Communication step (s).
    pub step: f64,
    /// End time (s); default: train clear of the bridge + `free_vibration`.
    pub end: Option<f64>,
    /// Free vibration after the last axle has left (s).
    #[serde(default = "three")]
    pub free_vibration: f64,
}

fn three() -> f64 {
    3.0
}

/// What to record.
#[derive(Debug, Clone, Deserialize, serde::Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Record {
    /// `<instance>.<variable>` names; empty = the defaults of the interface contract.
    #[serde(default)]
    pub variables: Vec<String>,
}

/// A scenario.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Slaves.
    pub fmu: Vec<FmuEntry>,
    /// Time.
    pub time: Time,
    /// Coupling.
    #[serde(default)]
    pub coupling: Coupling,
    /// Recording.
    #[serde(default)]
    pub record: Record,
}

impl Scenario {
    /// The usual pair: instance `bridge` first, then instance `train` with the given parameters;
    /// default coupling and recording.
    pub fn bridge_and_train(bridge: &Path, train: &Path, train_parameters: BTreeMap<String, f64>, time: Time) -> Self {
        Scenario {
            fmu: vec![
                FmuEntry { name: "bridge".into(), path: bridge.into(), parameters: Default::default() },
                FmuEntry { name: "train".into(), path: train.into(), parameters: train_parameters },
            ],
            time,
            coupling: Default::default(),
            record: Default::default(),
        }
    }

    /// Read and validate; FMU paths become relative to the file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        let mut s: Scenario = toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        let base = path.parent().unwrap_or(Path::new("."));
        for f in &mut s.fmu {
            if f.path.is_relative() {
                f.path = base.join(&f.path);
            }
        }
        s.validate().map_err(|e| anyhow!("{}: {e}", path.display()))?;
        Ok(s)
    }

    /// Check values.
    pub fn validate(&self) -> Result<()> {
        if self.fmu.len() < 2 {
            bail!("[[fmu]]: at least two FMUs are needed (got {})", self.fmu.len());
        }
        for (i, f) in self.fmu.iter().enumerate() {
            if f.name.is_empty() || f.name.contains('.') {
                bail!("fmu[{i}].name = '{}' must be non-empty and contain no '.'", f.name);
            }
            if self.fmu.iter().filter(|g| g.name == f.name).count() > 1 {
                bail!("fmu[{i}].name = '{}' is not unique", f.name);
            }
            for (k, v) in &f.parameters {
                if !v.is_finite() {
                    bail!("fmu[{i}].parameters.{k} = {v} is not finite");
                }
            }
        }
        if !(self.time.step.is_finite() && self.time.step > 0.0) {
            bail!("time.step = {} must be > 0", self.time.step);
        }
        if let Some(e) = self.time.end {
            if !(e.is_finite() && e > self.time.start) {
                bail!("time.end = {e} must be after time.start = {}", self.time.start);
            }
        }
        if !(self.time.free_vibration.is_finite() && self.time.free_vibration >= 0.0) {
            bail!("time.free_vibration = {} must be >= 0", self.time.free_vibration);
        }
        self.coupling.validate()
    }
}
