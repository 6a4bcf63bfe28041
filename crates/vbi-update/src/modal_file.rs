//! A declared bridge given as a modal model file (the bridge FMU's `*.modal.csv`, `vbi_fe::modal`)
//! for the loop on passages: `vbi explain p1.toml -m bridge.toml` with `modal_file = "…"` in
//! `bridge.toml` instead of a `[beam]`.
//!
//! The file's modes are used as they are: frequencies, the track shapes at its stations, and its
//! damping ratios (declared per mode; `bridge-damping` scales them all alike, `bridge-rayleigh`
//! replaces them by a Rayleigh curve). There is no FE model behind them, so no structural effect
//! applies (a changed stiffness or mass would need the structure the modes came from); the
//! track, damping and suspension effects do. Channels are at an `x` along the track (m from the
//! file's first station): displacement and acceleration read the track shape there, strain its
//! curvature (as on a beam). A load test cannot be predicted from modes alone (their static
//! deflection lacks the modes that were cut off), so none is offered as a separating measurement.
use crate::error::{Result, UpdateError};
use crate::state::{ModalSource, ModelState};
use std::sync::Arc;
use vbi_fe::modal::ModalModel;

/// A modal model file as the declared bridge.
#[derive(Debug, Clone)]
pub struct ModalFile {
    /// The modes as read.
    pub modal: ModalModel,
    /// The file.
    pub file: String,
}

impl ModalFile {
    /// Read and check a modal model file.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let file = path.display().to_string();
        let text = vbi_io::read_text(path, vbi_io::MAX_TEXT_BYTES)?;
        Ok(Self { modal: ModalModel::parse(&text, &file)?, file })
    }

    /// The declared model of passages: a placeholder beam of the track's length carrying the
    /// file's per-mode damping and number of modes (module docs).
    pub fn declared(self) -> Result<crate::model::BeamWithEffects<'static>> {
        let (a, b) = self.modal.track_range();
        let zeta = self.modal.zeta.clone();
        let first = *zeta.first().ok_or_else(|| UpdateError::file(&self.file, 0, "modes", "the file has no mode".into()))?;
        let base = vbi_fe::spec::BeamSpec {
            span: b - a,
            modes: self.modal.n_modes(),
            damping: vbi_fe::spec::DampingSpec {
                kind: vbi_fe::spec::DampingKind::PerMode,
                ratio: first,
                modes: None,
                frequencies_hz: None,
                ratios: Some(zeta),
            },
            ..vbi_fe::reference::pontelagoscuro()
        };
        Ok(crate::model::BeamWithEffects { base, effects: vec![], frame: Some(Arc::new(self) as Arc<dyn ModalSource>) })
    }
}

impl ModalSource for ModalFile {
    fn modal(&self, st: &ModelState, dt: f64) -> Result<(ModalModel, Vec<f64>)> {
        let mut m = self.modal.clone();
        // stations from 0 (the channels' x and the mirror of a train running the other way)
        let a = m.stations[0];
        m.stations.iter_mut().for_each(|s| *s -= a);
        m.zeta = st.modal_damping()?.ratios(&m.omega, m.n_modes())?;
        let band = 2.0 * std::f64::consts::PI * crate::passage::RECORD_BAND / dt;
        let keep = m.omega.iter().filter(|w| **w <= band).count().max(1);
        let omega = m.omega.clone();
        Ok((m.first_modes(keep), omega))
    }
    fn static_deflection(&self, _st: &ModelState, _x: f64, _load: f64) -> Result<f64> {
        Err(UpdateError::file(
            &self.file,
            0,
            "static",
            "a modal model file cannot predict a static deflection (its cut-off modes are missing)".into(),
        ))
    }
    fn probes(&self) -> Vec<(String, String, f64, [f64; 2])> {
        vec![]
    }
}
