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
//! [[connection]]                # optional: explicit links (see docs/scenario.md)
//! from = "train.contact[1..48]"  # a channel block: every field, each way by causality
//! to = "bridge.contact[49..96]"
//!
//! [record]
//! variables = ["bridge.midspan.w", "bridge.midspan.a", "train.contact[1].Fz", "train.car[1].a"]
//! ```
use crate::error::{CosimError, Result};
use crate::master::Coupling;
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
    /// Connect this FMU's inputs and outputs to those of the same name of the others (default);
    /// `false`: only the explicit `[[connection]]` entries.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub connect_by_name: bool,
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// An explicit connection. Each side is `<instance>.<variable>`; a variable may carry one channel
/// range `name[a..b]rest` (inclusive, both sides of equal length). With a field after the range
/// (`train.contact[1..48].Fz`), or without a range, `from` is an output and `to` an input. A bare
/// channel block (`train.contact[1..48]` ↔ `bridge.contact[49..96]`) connects every field the two
/// sides share, each in the direction of its causality (output → input).
#[derive(Debug, Clone, Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct Connection {
    /// Source side.
    pub from: String,
    /// Destination side.
    pub to: String,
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
    /// Explicit connections (besides those made by name).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub connection: Vec<Connection>,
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
                FmuEntry { name: "bridge".into(), path: bridge.into(), parameters: Default::default(), connect_by_name: true },
                FmuEntry { name: "train".into(), path: train.into(), parameters: train_parameters, connect_by_name: true },
            ],
            time,
            coupling: Default::default(),
            connection: Vec::new(),
            record: Default::default(),
        }
    }

    /// Read and validate; FMU paths become relative to the file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let fail = |line: usize, field: &str, reason: &str| CosimError::ScenarioFile {
            path: path.into(),
            message: vbi_io::located(&name, line, field, reason),
        };
        let text = vbi_io::read_text(path, vbi_io::MAX_TEXT_BYTES)
            .map_err(|e| CosimError::ScenarioFile { path: path.into(), message: e.to_string() })?;
        let mut s: Scenario = vbi_io::parse_toml(&text).map_err(|(line, field, msg)| fail(line, &field, &msg))?;
        let base = path.parent().unwrap_or(Path::new("."));
        for f in &mut s.fmu {
            if f.path.is_relative() {
                f.path = base.join(&f.path);
            }
        }
        s.validate().map_err(|e| match e {
            CosimError::Invalid { field, value, reason } => {
                fail(vbi_io::toml_key_line(&text, &field), &field, &format!("{value}: {reason}"))
            }
            e => fail(0, "scenario", &e.to_string()),
        })?;
        Ok(s)
    }

    /// Check values.
    pub fn validate(&self) -> Result<()> {
        if self.fmu.len() < 2 {
            return Err(CosimError::invalid("[[fmu]]", self.fmu.len(), "at least two FMUs are needed"));
        }
        for (i, f) in self.fmu.iter().enumerate() {
            if f.name.is_empty() || f.name.contains('.') {
                return Err(CosimError::invalid(format!("fmu[{i}].name"), &f.name, "must be non-empty and contain no '.'"));
            }
            if self.fmu.iter().filter(|g| g.name == f.name).count() > 1 {
                return Err(CosimError::invalid(format!("fmu[{i}].name"), &f.name, "is not unique (instance names must differ)"));
            }
            for (k, v) in &f.parameters {
                if !v.is_finite() {
                    return Err(CosimError::invalid(format!("fmu[{i}].parameters.{k}"), v, "is not finite"));
                }
            }
        }
        if !(self.time.step.is_finite() && self.time.step > 0.0) {
            return Err(CosimError::invalid("time.step", self.time.step, "must be > 0"));
        }
        if !self.time.start.is_finite() {
            return Err(CosimError::invalid("time.start", self.time.start, "must be finite"));
        }
        if let Some(e) = self.time.end {
            if !(e.is_finite() && e > self.time.start) {
                return Err(CosimError::invalid("time.end", e, format!("must be after time.start = {}", self.time.start)));
            }
        }
        if !(self.time.free_vibration.is_finite() && self.time.free_vibration >= 0.0) {
            return Err(CosimError::invalid("time.free_vibration", self.time.free_vibration, "must be >= 0"));
        }
        self.coupling.validate()
    }

    /// Number of steps to `time.end` on the grid `t_k = start + k·step` (the end counts as reached
    /// within a relative 1e-9 of the step count, so `end = 14.657, step = 0.001` makes 14 657 steps).
    pub fn steps_to_end(&self) -> Option<u64> {
        self.time.end.map(|e| steps_for(e - self.time.start, self.time.step))
    }
}

/// Steps of size `h` to cover `span`: a span within a relative 1e-9 of a whole number of steps
/// (`|span/h − n| ≤ 1e-9·max(n, 1)`) is that number; otherwise the next whole number up.
pub fn steps_for(span: f64, h: f64) -> u64 {
    let x = span / h;
    let r = x.round();
    if (x - r).abs() <= 1e-9 * r.max(1.0) {
        r.max(0.0) as u64
    } else {
        x.ceil().max(0.0) as u64
    }
}
