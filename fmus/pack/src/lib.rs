//! # vbi-pack: builds the bridge and vehicle `.fmu` archives
//!
//! The model description written into `modelDescription.xml` is produced by parsing the very
//! resource texts that go into the archive, with the same code the binary runs at
//! `fmi2Instantiate` ([`vbi_models`]): variables, value references, units and GUID have one source.
//!
//! The shared libraries (`libvbi_bridge.so`, `libvbi_vehicle.so`) are the workspace's cdylibs; they
//! are looked up in `$VBI_FMU_LIB_DIR`, next to the running executable, and in its parent
//! directory (test binaries live in `target/<profile>/deps`). A library found there is used only
//! if it was built from the same sources as this program (`vbi_models::SOURCE_MARKER`): cargo
//! does not rebuild a cdylib that nothing being built depends on, so after an edit
//! `cargo test -p …` would otherwise pack the old physics.
#![deny(missing_docs)]

use serde::Deserialize;
use std::path::{Path, PathBuf};
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_fe::modal::ModalModel;
pub use vbi_fe::spec::BeamSpec;
use vbi_fmi_export::ExportedModel;
use vbi_models::bridge::BridgeModel;
pub use vbi_models::bridge::DEFAULT_CHANNELS;
pub use vbi_models::substep::DEFAULT_MAX_STEP;
use vbi_models::train::TrainModel;
use vbi_models::ModelError;

/// Errors of the packager.
#[derive(Debug, thiserror::Error)]
pub enum PackError {
    /// The model's shared library was not found.
    #[error("{file} not found in {dirs}; build the workspace first (cargo build --release) or set VBI_FMU_LIB_DIR")]
    LibraryNotFound {
        /// The library file name.
        file: String,
        /// The directories searched.
        dirs: String,
    },
    /// The library was found but cannot be read.
    #[error("{path}: cannot be read: {message}")]
    LibraryUnreadable {
        /// The library.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The library was built from other sources than this program (a stale build).
    #[error("{path} was built from other sources (id {found}) than this program (id {expected}): a stale build; rebuild the workspace (cargo build --release) or point VBI_FMU_LIB_DIR at matching libraries")]
    StaleLibrary {
        /// The library.
        path: PathBuf,
        /// Its source id (`none`: it carries none).
        found: String,
        /// This program's.
        expected: String,
    },
    /// A bridge spec file cannot be read or parsed.
    #[error("{path}: {message}")]
    Spec {
        /// The file.
        path: PathBuf,
        /// What is wrong (with line and column from the TOML parser).
        message: String,
    },
    /// The model rejected its resources.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// From the FE crate (beam, modal model file).
    #[error(transparent)]
    Fe(#[from] vbi_fe::FeError),
    /// From the core (train data).
    #[error(transparent)]
    Core(#[from] vbi_core::CoreError),
    /// Writing the archive failed.
    #[error(transparent)]
    Package(#[from] vbi_fmi_export::package::PackageError),
}

/// Result alias of the packager.
pub type Result<T, E = PackError> = std::result::Result<T, E>;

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
            check_sources(&p)?;
            return Ok(p);
        }
    }
    Err(PackError::LibraryNotFound { file, dirs: format!("{dirs:?}") })
}

/// Refuse a library built from other sources than this program (`vbi_models::SOURCE_MARKER`):
/// packing it would ship another build's physics under this one's model description.
fn check_sources(lib: &Path) -> Result<()> {
    let prefix = &vbi_models::SOURCE_MARKER[..15];
    let bytes = std::fs::read(lib).map_err(|e| PackError::LibraryUnreadable { path: lib.to_path_buf(), message: e.to_string() })?;
    let found = bytes
        .windows(vbi_models::SOURCE_MARKER_LEN)
        .find(|w| w.starts_with(prefix))
        .map(|w| String::from_utf8_lossy(&w[15..]).into_owned());
    if found.as_deref() == Some(vbi_models::FMU_SOURCE_ID) {
        return Ok(());
    }
    Err(PackError::StaleLibrary {
        path: lib.to_path_buf(),
        found: found.unwrap_or_else(|| "none".into()),
        expected: vbi_models::FMU_SOURCE_ID.into(),
    })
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
    DEFAULT_MAX_STEP
}

/// The most contact channels of a bridge FMU (one per axle; a long freight train has 200).
pub const MAX_CONTACT_CHANNELS: usize = 10_000;

impl BridgeSpec {
    /// Read a spec file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let fail = |line: usize, field: &str, reason: &str| PackError::Spec {
            path: path.into(),
            message: vbi_io::located(&name, line, field, reason),
        };
        let text =
            vbi_io::read_text(path, vbi_io::MAX_TEXT_BYTES).map_err(|e| PackError::Spec { path: path.into(), message: e.to_string() })?;
        let mut s: Self = vbi_io::parse_toml(&text).map_err(|(line, field, msg)| fail(line, &field, &msg))?;
        if let Some(m) = &s.modal_file {
            if m.is_relative() {
                s.modal_file = Some(path.parent().unwrap_or(Path::new(".")).join(m));
            }
        }
        if s.channels == 0 || s.channels > MAX_CONTACT_CHANNELS {
            return Err(fail(
                vbi_io::toml_key_line(&text, "channels"),
                "channels",
                &format!("{}: must be 1 to {MAX_CONTACT_CHANNELS}", s.channels),
            ));
        }
        if !(s.max_step.is_finite() && s.max_step > 0.0) {
            return Err(fail(vbi_io::toml_key_line(&text, "max_step"), "max_step", &format!("{}: must be > 0", s.max_step)));
        }
        match (&s.beam, &s.modal_file) {
            (Some(b), None) => {
                // the beam is checked where it is written: its modes are computed once here
                b.modal().map_err(|e| {
                    let field = match &e {
                        vbi_fe::FeError::Invalid(v) => format!("beam.{}", v.field.to_lowercase()),
                        _ => "beam".into(),
                    };
                    fail(vbi_io::toml_key_line(&text, &field), &field, &e.to_string())
                })?;
            }
            (None, Some(_)) => {}
            _ => return Err(fail(0, "beam", "a bridge spec needs exactly one of [beam] or modal_file")),
        }
        Ok(s)
    }

    /// The modal model this spec describes.
    pub fn modal(&self) -> Result<ModalModel> {
        match (&self.beam, &self.modal_file) {
            (Some(b), None) => Ok(b.modal()?),
            (None, Some(f)) => {
                let text = vbi_io::read_text(f, vbi_io::MAX_TEXT_BYTES)
                    .map_err(|e| PackError::Spec { path: f.clone(), message: e.to_string() })?;
                Ok(ModalModel::parse(&text, &f.display().to_string())?)
            }
            _ => Err(PackError::Spec {
                path: PathBuf::from("(bridge spec)"),
                message: "a bridge spec needs exactly one of [beam] or modal_file".into(),
            }),
        }
    }
}

/// Build a bridge FMU from a modal model.
pub fn bridge_fmu(out: &Path, modal: &ModalModel, name: &str, channels: usize, max_step: f64) -> Result<()> {
    let modal_text = modal.to_text();
    let cfg = format!("name,{name}\nchannels,{channels}\nmax_step,{max_step:?}\n");
    let m = BridgeModel::from_texts(&modal_text, "bridge.modal.csv", &cfg, "bridge.cfg")?;
    let lib = lib_path(BridgeModel::MODEL_IDENTIFIER)?;
    vbi_fmi_export::package::write_fmu(
        out,
        m.description(),
        &lib,
        &[("bridge.modal.csv".into(), modal_text.into_bytes()), ("bridge.cfg".into(), cfg.into_bytes())],
    )?;
    Ok(())
}

/// Build a vehicle FMU for a train and a vehicle model.
pub fn vehicle_fmu(out: &Path, train: &Train, name: &str, model: VehicleModelKind, suspension_scale: f64, max_step: f64) -> Result<()> {
    vehicle_fmu_with(out, train, name, &VehicleOptions { model, suspension_scale, max_step, ..VehicleOptions::default() })
}

/// What a vehicle FMU is built with besides its train and name.
#[derive(Debug, Clone, Copy)]
pub struct VehicleOptions<'a> {
    /// The vehicle model of every vehicle.
    pub model: VehicleModelKind,
    /// Vehicle data per kind (`None`: the built-in data), packed as `resources/vehicles.toml`.
    pub data: Option<&'a vbi_core::vehicle::Suspensions>,
    /// Factor on every suspension stiffness and damping.
    pub suspension_scale: f64,
    /// Largest internal step (s).
    pub max_step: f64,
    /// A rail profile: the text of a `vbi-track,1` file (`vbi_core::track::Profile::parse`) and
    /// the name of the file it came from (errors name it), packed as `resources/track.profile`.
    pub profile: Option<(&'a str, &'a str)>,
}

impl Default for VehicleOptions<'_> {
    fn default() -> Self {
        VehicleOptions { model: VehicleModelKind::ThreeDof, data: None, suspension_scale: 1.0, max_step: DEFAULT_MAX_STEP, profile: None }
    }
}

/// [`vehicle_fmu`] with all the options.
pub fn vehicle_fmu_with(out: &Path, train: &Train, name: &str, o: &VehicleOptions) -> Result<()> {
    let VehicleOptions { model, data, suspension_scale, max_step, profile } = *o;
    let csv = train.to_csv(name);
    let mut cfg = format!("name,{name}\nmodel,{model}\nsuspension_scale,{suspension_scale:?}\nmax_step,{max_step:?}\n");
    let vtext = data.map(|d| d.to_text());
    if vtext.is_some() {
        cfg += "vehicles,vehicles.toml\n";
    }
    let mut m = TrainModel::from_texts_with(&csv, "train.csv", &cfg, "vehicle.cfg", vtext.as_deref().map(|t| (t, "vehicles.toml")))?;
    let mut resources = vec![("train.csv".to_string(), csv.into_bytes())];
    if let Some(t) = vtext {
        resources.push(("vehicles.toml".into(), t.into_bytes()));
    }
    if let Some((text, file)) = profile {
        m = m.with_profile(vbi_core::track::Profile::parse(text, file)?);
        cfg += "irregularity,track.profile\n";
        resources.push(("track.profile".into(), text.as_bytes().to_vec()));
    }
    resources.push(("vehicle.cfg".into(), cfg.into_bytes()));
    let lib = lib_path(TrainModel::MODEL_IDENTIFIER)?;
    vbi_fmi_export::package::write_fmu(out, m.description(), &lib, &resources)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_library_of_other_sources_or_of_none_is_refused_as_stale() {
        let dir = std::env::temp_dir().join(format!("vbi-pack-stale-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let lib = dir.join("libx.so");
        let with = |marker: &[u8]| {
            let mut b = b"\x7fELF some code ".to_vec();
            b.extend_from_slice(marker);
            b.extend_from_slice(b" more code");
            std::fs::write(&lib, b).unwrap();
            check_sources(&lib)
        };
        assert!(with(&vbi_models::SOURCE_MARKER).is_ok(), "this build's marker");
        let mut other = vbi_models::SOURCE_MARKER;
        other[20] = if other[20] == b'0' { b'1' } else { b'0' };
        let e = with(&other).unwrap_err();
        assert!(matches!(&e, PackError::StaleLibrary { found, .. } if found.as_bytes() == &other[15..]), "{e}");
        assert!(e.to_string().contains("stale build"), "{e}");
        assert!(matches!(with(b"no marker at all").unwrap_err(), PackError::StaleLibrary { found, .. } if found == "none"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
