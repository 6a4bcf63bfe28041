//! The damping of the frame's modal models, and which track contract a modal model serves.
//!
//! **Damping.** The 3D chains (`vbi assess`, `vbi abcd`) damp the frame by Rayleigh damping
//! `C = a₀M + a₁K` with [`RAYLEIGH_RATIO`] (1 %) at the first mode and at mode
//! [`RAYLEIGH_SECOND_MODE`] (10, or the last if fewer were computed): the modal ratio of mode j is
//! then `νⱼ = a₀/(2ωⱼ) + a₁ωⱼ/2` (`vbi_fe::damping::Rayleigh`), below 1 % between the two and rising
//! above. A modal model file needs every ratio below 1: the ratios are capped at
//! [`MAX_MODAL_RATIO`] (only modes far above the band reach it). The direct FE check integrates the
//! whole frame with the same `a₀`, `a₁`.
//!
//! **Contract.** A bridge FMU driven by a modal model serves either the vertical contract (one
//! force and one displacement per axle: [`Frame::modal_model`]) or the 3D one (also lateral force
//! and roll moment: [`Frame::modal_model_3d`]); [`Contract`] names the choice so that every
//! command makes it in one place.
use crate::{Frame, FrameError, Modes, Result};
use vbi_fe::damping::Rayleigh;

/// The damping ratio at the two anchor modes.
pub const RAYLEIGH_RATIO: f64 = 0.01;
/// The second anchor mode (1-based; the last computed one if fewer).
pub const RAYLEIGH_SECOND_MODE: usize = 10;
/// The largest modal ratio written into a modal model.
pub const MAX_MODAL_RATIO: f64 = 0.99;

/// The 3D chains' damping (see module docs): the Rayleigh coefficients and each mode's ratio.
pub fn rayleigh(md: &Modes) -> Result<(Rayleigh, Vec<f64>)> {
    if md.len() < 2 {
        return Err(FrameError::Invalid {
            field: "modes".into(),
            value: md.len().to_string(),
            reason: "Rayleigh damping needs at least two modes".into(),
        });
    }
    let second = md.len().min(RAYLEIGH_SECOND_MODE) - 1;
    let r = Rayleigh::from_pairs(md.omega[0], RAYLEIGH_RATIO, md.omega[second], RAYLEIGH_RATIO)?;
    let zeta = md.omega.iter().map(|w| r.ratio(*w).min(MAX_MODAL_RATIO)).collect();
    Ok((r, zeta))
}

/// Which track contract a modal model serves (see module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contract {
    /// Vertical force and displacement per axle.
    Vertical,
    /// Also lateral force and roll moment per axle, lateral and roll track motion.
    Spatial,
}

impl Frame {
    /// The modal model of `contract` ([`Self::modal_model`] or [`Self::modal_model_3d`]).
    pub fn modal_model_for(
        &self,
        contract: Contract,
        md: &Modes,
        zeta: &[f64],
        freq_hz: Option<&[f64]>,
    ) -> Result<vbi_fe::modal::ModalModel> {
        match contract {
            Contract::Vertical => self.modal_model(md, zeta, freq_hz),
            Contract::Spatial => self.modal_model_3d(md, zeta, freq_hz),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn modes(omega: &[f64]) -> Modes {
        Modes { omega: omega.to_vec(), shapes: faer::Mat::zeros(1, omega.len()), steps: 0 }
    }

    #[test]
    fn one_percent_at_the_first_and_tenth_mode_or_the_last_and_capped_below_one() {
        let omega: Vec<f64> = (1..=14).map(|j| 10.0 * j as f64).collect();
        let (r, zeta) = rayleigh(&modes(&omega)).unwrap();
        assert!((r.ratio(omega[0]) - 0.01).abs() < 1e-15 && (r.ratio(omega[9]) - 0.01).abs() < 1e-15);
        assert!(zeta[4] < 0.01 && zeta[13] > 0.01, "below the band between, above it beyond");
        let (r, _) = rayleigh(&modes(&omega[..4])).unwrap();
        assert!((r.ratio(omega[3]) - 0.01).abs() < 1e-15, "fewer than ten: the last");
        let far: Vec<f64> = (1..=10).map(f64::from).chain([1e6]).collect();
        let (_, zeta) = rayleigh(&modes(&far)).unwrap();
        assert_eq!(zeta[10], MAX_MODAL_RATIO, "far above the band: capped");
        assert!(matches!(rayleigh(&modes(&[1.0])), Err(FrameError::Invalid { .. })));
    }
}
