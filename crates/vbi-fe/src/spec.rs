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
//!
//! Damping as engineers declare it: `{ kind = "rayleigh", ratio = 0.015, modes = [1, 3] }`
//! (Rayleigh through 1.5 % at modes 1 and 3), `frequencies_hz = [3.0, 15.0]` instead of `modes`,
//! `ratios = [0.01, 0.02]` for two different ratios at the anchors, or `{ kind = "per-mode",
//! ratios = [0.012, 0.015, 0.02, …] }` (one per mode kept). Rayleigh's curve
//! `ζ(ω) = a₀/2ω + a₁ω/2` through the two anchors (`crate::damping`) sets every mode's ratio.
use crate::beam::{BeamModel, Support, SupportKind};
use crate::error::{invalid, Result};
use crate::modal::{ModalDamping, ModalModel, RayleighAnchors};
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
    /// One ratio per mode (`ratios`).
    PerMode,
}

/// Damping choice.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Kind.
    pub kind: DampingKind,
    /// The ratio (Rayleigh: at both anchors unless `ratios` gives two; constant: every mode's).
    #[serde(default = "two_percent")]
    pub ratio: f64,
    /// Rayleigh: the two modes (1-based) the ratios are prescribed at (default: the first and the
    /// last of the FE model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modes: Option<[usize; 2]>,
    /// Rayleigh: two frequencies (Hz) instead of `modes`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequencies_hz: Option<[f64; 2]>,
    /// Rayleigh: the ratios at the two anchors; per-mode: one per mode kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratios: Option<Vec<f64>>,
}

fn two_percent() -> f64 {
    0.02
}

impl Default for DampingSpec {
    fn default() -> Self {
        Self { kind: DampingKind::Rayleigh, ratio: 0.02, modes: None, frequencies_hz: None, ratios: None }
    }
}

impl DampingSpec {
    /// The ratios the spec sets, scaled by `scale` (a fitted damping's ratio over the declared
    /// one), or the Rayleigh anchors' ratios replaced by `pair`.
    pub fn modal_damping_scaled(&self, scale: f64, pair: Option<(RayleighAnchors, f64, f64)>) -> Result<ModalDamping> {
        let anchors = match (self.modes, self.frequencies_hz) {
            (Some(_), Some(_)) => return Err(invalid("damping", "modes and frequencies_hz", "give the Rayleigh anchors one way")),
            (Some([i, j]), None) => {
                if i == 0 || j == 0 || i == j {
                    return Err(invalid("damping.modes", format!("[{i}, {j}]"), "two different modes, counted from 1"));
                }
                RayleighAnchors::Modes(i, j)
            }
            (None, Some([a, b])) => RayleighAnchors::Hz(a, b),
            (None, None) => RayleighAnchors::FirstLast,
        };
        if let Some((anchors, z1, z2)) = pair {
            return Ok(ModalDamping::Rayleigh { anchors, ratios: (z1, z2) });
        }
        Ok(match self.kind {
            DampingKind::Constant => ModalDamping::Constant(self.ratio * scale),
            DampingKind::PerMode => match &self.ratios {
                Some(v) => ModalDamping::PerMode(v.iter().map(|z| z * scale).collect()),
                None => return Err(invalid("damping.ratios", "absent", "kind = \"per-mode\" needs one ratio per mode")),
            },
            DampingKind::Rayleigh => {
                let (a, b) = match self.ratios.as_deref() {
                    None => (self.ratio, self.ratio),
                    Some(&[a, b]) => (a, b),
                    Some(v) => {
                        return Err(invalid("damping.ratios", format!("{} values", v.len()), "Rayleigh needs two, at its two anchors"))
                    }
                };
                ModalDamping::Rayleigh { anchors, ratios: (a * scale, b * scale) }
            }
        })
    }

    /// The ratios the spec sets.
    pub fn modal_damping(&self) -> Result<ModalDamping> {
        self.modal_damping_scaled(1.0, None)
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
        let d = self.damping.modal_damping()?;
        ModalModel::from_beam(&format!("beam L={} m, {} elements", self.span, self.elements), &self.beam()?, self.modes, &d)
    }
}
