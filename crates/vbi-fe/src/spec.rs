//! A beam bridge described by data: span, bending stiffness, mass, elements, end supports, modal
//! damping, modes kept — the `[beam]` table of a bridge spec file (`docs/scenario.md`):
//!
//! ```toml
//! [beam]
//! span = 59.4               # m
//! ei = 2.729e11             # N·m²
//! mass_per_length = 3790.81 # kg/m
//! elements = 25
//! modes = 10
//! left = "hinge"            # hinge | roller | clamped | spring
//! right = "roller"
//! kv = 0.0                  # spring supports: translational (N/m)
//! kr = 0.0                  #                  rotational (N·m/rad)
//! damping = { kind = "rayleigh", ratio = 0.02 }   # rayleigh (at the first and last FE frequency) | constant
//! ```
use crate::beam::{BeamModel, Support, SupportKind};
use crate::error::Result;
use crate::modal::{ModalDamping, ModalModel};
use serde::{Deserialize, Serialize};

/// An end support of a [`BeamSpec`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupportSpec {
    /// Deflection fixed, rotation free.
    Hinge,
    /// Deflection fixed, rotation free (a roller, in 2D the same as a hinge for bending).
    Roller,
    /// Deflection and rotation fixed.
    Clamped,
    /// Translational and rotational springs `kv`, `kr` of the spec.
    Spring,
}

/// How the modal damping ratios are set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingKind {
    /// Rayleigh damping with `ratio` at the first and the last frequency of the FE model.
    Rayleigh,
    /// The same `ratio` for every mode.
    Constant,
}

/// Damping choice.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Kind.
    pub kind: DampingKind,
    /// The ratio.
    pub ratio: f64,
}

impl Default for DampingSpec {
    fn default() -> Self {
        Self { kind: DampingKind::Rayleigh, ratio: 0.02 }
    }
}

/// A uniform beam with end supports.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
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
    /// Left support.
    #[serde(default = "hinge")]
    pub left: SupportSpec,
    /// Right support.
    #[serde(default = "roller")]
    pub right: SupportSpec,
    /// Spring stiffnesses for `spring` supports: translational (N/m).
    #[serde(default)]
    pub kv: f64,
    /// Rotational (N·m/rad).
    #[serde(default)]
    pub kr: f64,
    /// Damping.
    #[serde(default)]
    pub damping: DampingSpec,
}

fn hinge() -> SupportSpec {
    SupportSpec::Hinge
}
fn roller() -> SupportSpec {
    SupportSpec::Roller
}

impl BeamSpec {
    /// The FE beam this spec describes.
    pub fn beam(&self) -> Result<BeamModel> {
        let mut b = BeamModel::uniform(self.span, self.elements, self.ei, self.mass_per_length)?;
        let kind = |s: SupportSpec| match s {
            SupportSpec::Hinge => SupportKind::Hinge,
            SupportSpec::Roller => SupportKind::Roller,
            SupportSpec::Clamped => SupportKind::Clamped,
            SupportSpec::Spring => SupportKind::Spring { kv: self.kv, kr: self.kr },
        };
        b.supports = vec![Support { node: 0, kind: kind(self.left) }, Support { node: self.elements, kind: kind(self.right) }];
        Ok(b)
    }

    /// The modal model.
    pub fn modal(&self) -> Result<ModalModel> {
        let d = match self.damping.kind {
            DampingKind::Rayleigh => ModalDamping::RayleighFirstLast(self.damping.ratio),
            DampingKind::Constant => ModalDamping::Constant(self.damping.ratio),
        };
        ModalModel::from_beam(&format!("beam L={} m, {} elements", self.span, self.elements), &self.beam()?, self.modes, &d)
    }
}
