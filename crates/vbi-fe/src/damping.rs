//! Damping models.
//!
//! ## Rayleigh damping `C = a₀ M + a₁ K`
//! A mode of circular frequency ω gets the ratio `ν(ω) = a₀/(2ω) + a₁ω/2`. Prescribing `νᵢ` at `ωᵢ`
//! and `νⱼ` at `ωⱼ` gives the 2×2 system
//! `a₀/(2ωᵢ) + a₁ωᵢ/2 = νᵢ`, `a₀/(2ωⱼ) + a₁ωⱼ/2 = νⱼ`, whose solution is
//! `a₀ = 2ωᵢωⱼ(νᵢωⱼ − νⱼωᵢ)/(ωⱼ² − ωᵢ²)`, `a₁ = 2(νⱼωⱼ − νᵢωᵢ)/(ωⱼ² − ωᵢ²)`;
//! for equal ratios ν: `a₀ = 2νωᵢωⱼ/(ωᵢ + ωⱼ)`, `a₁ = 2ν/(ωᵢ + ωⱼ)`. (The seed's eqs. 1.24/1.25
//! print a₀ twice; a₁ is the second.) The seed's choice is 2 % at the first and the last frequency
//! of the discrete model.
use crate::error::{damping_ratio, invalid, positive, Result};
use faer::Mat;

/// Rayleigh coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rayleigh {
    /// Mass-proportional coefficient a₀ (1/s).
    pub a0: f64,
    /// Stiffness-proportional coefficient a₁ (s).
    pub a1: f64,
}

impl Rayleigh {
    /// From two (circular frequency in rad/s, ratio) pairs.
    pub fn from_pairs(wi: f64, nui: f64, wj: f64, nuj: f64) -> Result<Self> {
        positive("rayleigh.omega_i", wi)?;
        positive("rayleigh.omega_j", wj)?;
        damping_ratio("rayleigh.ratio_i", nui)?;
        damping_ratio("rayleigh.ratio_j", nuj)?;
        if (wj - wi).abs() <= 1e-9 * wj.max(wi) {
            return Err(invalid("rayleigh.omega_j", wj, "the two frequencies must differ"));
        }
        let d = wj * wj - wi * wi;
        let a0 = 2.0 * wi * wj * (nui * wj - nuj * wi) / d;
        let a1 = 2.0 * (nuj * wj - nui * wi) / d;
        Ok(Self { a0, a1 })
    }

    /// Damping ratio this gives at ω.
    pub fn ratio(&self, omega: f64) -> f64 {
        self.a0 / (2.0 * omega) + self.a1 * omega / 2.0
    }

    /// `a₀ M + a₁ K`.
    pub fn matrix(&self, m: &Mat<f64>, k: &Mat<f64>) -> Mat<f64> {
        Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * self.a0 + k[(i, j)] * self.a1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn reproduces_the_two_ratios() {
        let r = Rayleigh::from_pairs(10.0, 0.02, 300.0, 0.05).unwrap();
        assert!((r.ratio(10.0) - 0.02).abs() < 1e-14);
        assert!((r.ratio(300.0) - 0.05).abs() < 1e-14);
        let r = Rayleigh::from_pairs(10.0, 0.02, 300.0, 0.02).unwrap();
        assert!((r.a0 - 2.0 * 0.02 * 3000.0 / 310.0).abs() < 1e-12);
        assert!((r.a1 - 0.04 / 310.0).abs() < 1e-15);
        assert!(Rayleigh::from_pairs(10.0, 1.2, 30.0, 0.02).is_err());
        assert!(Rayleigh::from_pairs(10.0, 0.02, 10.0, 0.02).is_err());
        assert!(Rayleigh::from_pairs(-1.0, 0.02, 10.0, 0.02).is_err());
    }
}
