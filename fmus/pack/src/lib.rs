//! # vbi-pack: builds the bridge and vehicle `.fmu` archives
//!
//! The model description written into `modelDescription.xml` is produced by parsing the very
//! resource texts that go into the archive, with the same code the binary runs at
//! `fmi2Instantiate` ([`vbi_models`]): variables, value references, units and GUID have one source.
//!
//! The shared libraries (`libvbi_bridge.so`, `libvbi_vehicle.so`) are the workspace's cdylibs; they
//! are looked up in `$VBI_FMU_LIB_DIR`, next to the running executable, and in its parent
//! directory (test binaries live in `target/<profile>/deps`).
#![deny(missing_docs)]

use anyhow::{anyhow, bail, Context, Result};
use fmi_export::Model;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use vbi_core::beam::{BeamModel, Support, SupportKind};
use vbi_core::modal::{ModalDamping, ModalModel};
use vbi_core::train::Train;
use vbi_models::bridge::{BridgeModel, DEFAULT_CHANNELS};
use vbi_models::train::TrainModel;

/// Find the shared library of a model identifier.
pub fn lib_path(model_identifier: &str) -> Result<PathBuf> {
    let file = format!("lib{model_identifier}.so");
    let mut dirs = Vec::new();
    if let Ok(d) = std::env::var("VBI_FMU_LIB_DIR") {
        dirs.push(PathBuf::from(d));
    }
    if let Ok(exe) = std::env::current_exe() {
        if let Some(d) = exe.parent() {
            dirs.push(d.to_path_buf());
            if let Some(p) = d.parent() {
                dirs.push(p.to_path_buf());
            }
        }
    }
    for d in &dirs {
        let p = d.join(&file);
        if p.is_file() {
            return Ok(p);
        }
    }
    bail!("{file} not found in {:?}; build the workspace first (cargo build --release) or set VBI_FMU_LIB_DIR", dirs)
}

/// A bridge description file (`*.bridge.toml`): either a beam or a modal model file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BridgeSpec {
    /// FMU model name.
    #[serde(default = "default_bridge_name")]
    pub name: String,
    /// Contact channels.
    #[serde(default = "default_channels")]
    pub channels: usize,
    /// Largest internal step (s).
    #[serde(default = "default_max_step")]
    pub max_step: f64,
    /// A 2D beam computed by the core.
    pub beam: Option<BeamSpec>,
    /// Or a modal model file (relative to the spec file).
    pub modal_file: Option<PathBuf>,
}

fn default_bridge_name() -> String {
    "bridge".into()
}
fn default_channels() -> usize {
    DEFAULT_CHANNELS
}
fn default_max_step() -> f64 {
    1e-3
}

/// A uniform beam with end supports.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSpec {
    /// Span (m).
    pub span: f64,
    /// Bending stiffness (N·m²).
    pub ei: f64,
    /// Mass per length (kg/m).
    pub mass_per_length: f64,
    /// Number of elements.
    pub elements: usize,
    /// Number of modes kept.
    pub modes: usize,
    /// Left support: hinge | roller | clamped | spring (with kv, kr).
    #[serde(default = "hinge")]
    pub left: String,
    /// Right support.
    #[serde(default = "roller")]
    pub right: String,
    /// Spring stiffnesses for `spring` supports: translational (N/m).
    #[serde(default)]
    pub kv: f64,
    /// Rotational (N·m/rad).
    #[serde(default)]
    pub kr: f64,
    /// Damping: `rayleigh` ratio at first and last FE frequency (default 0.02), or a constant ratio.
    #[serde(default)]
    pub damping: DampingSpec,
}

fn hinge() -> String {
    "hinge".into()
}
fn roller() -> String {
    "roller".into()
}

/// Damping choice.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// `rayleigh` (ratio at first and last FE frequency) or `constant`.
    pub kind: String,
    /// The ratio.
    pub ratio: f64,
}

impl Default for DampingSpec {
    fn default() -> Self {
        Self { kind: "rayleigh".into(), ratio: 0.02 }
    }
}

impl BeamSpec {
    /// The seed's Pontelagoscuro equivalent beam (§7.2): 59.4 m, m = 3790.81 kg/m,
    /// EI = 2e11 · 1.3645 N·m², 25 elements, Rayleigh 2 %, 10 modes.
    pub fn pontelagoscuro() -> Self {
        Self {
            span: 59.4,
            ei: 2e11 * 1.3645,
            mass_per_length: 3790.81,
            elements: 25,
            modes: 10,
            left: hinge(),
            right: roller(),
            kv: 0.0,
            kr: 0.0,
            damping: DampingSpec::default(),
        }
    }

    /// The modal model.
    pub fn modal(&self) -> Result<ModalModel> {
        let mut b = BeamModel::uniform(self.span, self.elements, self.ei, self.mass_per_length)?;
        let kind = |s: &str| -> Result<SupportKind> {
            Ok(match s {
                "hinge" => SupportKind::Hinge,
                "roller" => SupportKind::Roller,
                "clamped" => SupportKind::Clamped,
                "spring" => SupportKind::Spring { kv: self.kv, kr: self.kr },
                o => bail!("unknown support '{o}' (hinge, roller, clamped, spring)"),
            })
        };
        b.supports = vec![Support { node: 0, kind: kind(&self.left)? }, Support { node: self.elements, kind: kind(&self.right)? }];
        let d = match self.damping.kind.as_str() {
            "rayleigh" => ModalDamping::RayleighFirstLast(self.damping.ratio),
            "constant" => ModalDamping::Constant(self.damping.ratio),
            o => bail!("unknown damping kind '{o}' (rayleigh, constant)"),
        };
        Ok(ModalModel::from_beam(&format!("beam L={} m, {} elements", self.span, self.elements), &b, self.modes, &d)?)
    }
}

impl BridgeSpec {
    /// Read a spec file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let mut s: Self = toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        if let Some(m) = &s.modal_file {
            if m.is_relative() {
                s.modal_file = Some(path.parent().unwrap_or(Path::new(".")).join(m));
            }
        }
        Ok(s)
    }

    /// The modal model this spec describes.
    pub fn modal(&self) -> Result<ModalModel> {
        match (&self.beam, &self.modal_file) {
            (Some(b), None) => b.modal(),
            (None, Some(f)) => {
                let text = std::fs::read_to_string(f).with_context(|| format!("reading {}", f.display()))?;
                Ok(ModalModel::parse(&text, &f.display().to_string())?)
            }
            _ => bail!("a bridge spec needs exactly one of [beam] or modal_file"),
        }
    }
}

/// Build a bridge FMU from a modal model.
pub fn bridge_fmu(out: &Path, modal: &ModalModel, name: &str, channels: usize, max_step: f64) -> Result<()> {
    let modal_text = modal.to_text();
    let cfg = format!("name,{name}\nchannels,{channels}\nmax_step,{max_step:?}\n");
    let m = BridgeModel::from_texts(&modal_text, "bridge.modal.csv", &cfg, "bridge.cfg").map_err(|e| anyhow!(e))?;
    let lib = lib_path(BridgeModel::MODEL_IDENTIFIER)?;
    fmi_export::package::write_fmu(
        out,
        m.description(),
        &lib,
        &[("bridge.modal.csv".into(), modal_text.into_bytes()), ("bridge.cfg".into(), cfg.into_bytes())],
    )?;
    Ok(())
}

/// Build a vehicle FMU for a train and a vehicle model.
pub fn vehicle_fmu(out: &Path, train: &Train, name: &str, model: &str, suspension_scale: f64, max_step: f64) -> Result<()> {
    let csv = train.to_csv(name);
    let cfg = format!("name,{name}\nmodel,{model}\nsuspension_scale,{suspension_scale:?}\nmax_step,{max_step:?}\n");
    let m = TrainModel::from_texts(&csv, "train.csv", &cfg, "vehicle.cfg").map_err(|e| anyhow!(e))?;
    let lib = lib_path(TrainModel::MODEL_IDENTIFIER)?;
    fmi_export::package::write_fmu(
        out,
        m.description(),
        &lib,
        &[("train.csv".into(), csv.into_bytes()), ("vehicle.cfg".into(), cfg.into_bytes())],
    )?;
    Ok(())
}

/// A train by catalogue name or file path.
pub fn train_by_name_or_file(s: &str) -> Result<Train> {
    let p = Path::new(s);
    if p.is_file() {
        Ok(Train::from_file(p)?)
    } else {
        Ok(Train::catalogue(s)?)
    }
}
