//! What a record says about its own noise, and how many independent residuals it holds.
//!
//! ## Noise from the record
//! A channel's noise is the scatter of what it reads while nothing loads the bridge. In order of
//! precedence, a channel's σ is
//! 1. the sidecar's `sigma` (declared);
//! 2. the sidecar's `quiet` segments (times when the bridge is known to be at rest);
//! 3. the record before the train enters, from its alignment (the first axle reaches the bridge
//!    at `t = −x₀/v`; the samples up to [`ENTRY_GUARD`] before that), when it lasts at least
//!    [`MIN_QUIET`];
//! 4. the record after the free vibration left by the train has decayed to 1 % (the last axle
//!    leaves at `t = (L + L_train − x₀)/v`; the fundamental mode decays as `e^{−ζωt}`, so
//!    `ln 100 / ζω` later), when that lasts at least [`MIN_QUIET`];
//! 5. else [`DEFAULT_SIGMA`] of the channel's range (max − min: an offset does
//!    not enter it, as it would a peak).
//!
//! In each quiet segment the channel less its own straight line (a slow drift is not noise) has
//! the sample variance `s² = Σ r² / (n − 2)`; segments are pooled by their degrees of freedom.
//!
//! ## Correlation: the effective number of residuals
//! The misfit of a model that lacks something is smooth: 200 samples a second of it are not 200
//! independent residuals, and a χ² summed over them counts the same evidence many times. The
//! integrated autocorrelation time of a residual series,
//! `τ = 1 + 2 Σ_{k≥1} ρ_k`, is the number of samples per independent residual (`τ = 1` for white
//! noise): `ν_eff = ν / τ`. The sum is the initial positive sequence (Geyer 1992):
//! `τ = −1 + 2 Σ_{m≥0} Γ_m` with `Γ_m = ρ_{2m} + ρ_{2m+1}` (ρ₀ = 1) summed while positive, which
//! stops before the noisy tail of the estimate without a chosen window. Channels are pooled weighted by their χ², so that a channel at the
//! noise level does not dilute a correlated misfit elsewhere: `τ = Σ_c χ²_c τ_c / Σ_c χ²_c`.
//! The loop scores with `χ²/τ` and `ν/τ` (`crate::explain`), and the uncertainties are scaled
//! by `√τ`.

/// Default channel noise when neither the sidecar nor a quiet segment gives it: this fraction of
/// the channel's range (max − min).
pub const DEFAULT_SIGMA: f64 = 0.02;

/// The least duration of a quiet segment (s): a second holds a few periods of any bridge mode
/// worth modelling and some hundred samples at the usual rates.
pub const MIN_QUIET: f64 = 1.0;

/// The time before the first axle reaches the bridge that is still counted as quiet (s): the
/// approach of a train moves the rails a little ahead of it.
pub const ENTRY_GUARD: f64 = 0.25;

/// Where a channel's noise came from.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum NoiseSource {
    /// The sidecar's `sigma`.
    Declared,
    /// The sidecar's `quiet` segments (their total duration, s).
    Quiet {
        /// Seconds of record used.
        seconds: f64,
    },
    /// The record before the train enters (s used).
    BeforeEntry {
        /// Seconds of record used.
        seconds: f64,
    },
    /// The record after the train's free vibration has decayed (s used).
    AfterExit {
        /// Seconds of record used.
        seconds: f64,
    },
    /// No quiet segment: the default fraction of the channel's range.
    Default,
}

impl NoiseSource {
    /// In words, for a report.
    pub fn describe(&self) -> String {
        match self {
            NoiseSource::Declared => "declared (sidecar sigma)".into(),
            NoiseSource::Quiet { seconds } => format!("from the declared quiet segments ({seconds:.1} s)"),
            NoiseSource::BeforeEntry { seconds } => format!("from the record before the train enters ({seconds:.1} s)"),
            NoiseSource::AfterExit { seconds } => format!("from the record after the train's vibration decayed ({seconds:.1} s)"),
            NoiseSource::Default => {
                format!("default: {} % of the channel's range (no quiet segment of {MIN_QUIET} s in the record)", 100.0 * DEFAULT_SIGMA)
            }
        }
    }
}

/// The pooled standard deviation of `v` about a straight line in each sample range `[a, b)` of
/// `segments`, and its degrees of freedom; `None` when they hold fewer than 3 samples each.
pub fn segment_sigma(v: &[f64], segments: &[(usize, usize)]) -> Option<(f64, usize)> {
    let (mut ss, mut dof) = (0.0, 0usize);
    for &(a, b) in segments {
        let b = b.min(v.len());
        if b < a + 3 {
            continue;
        }
        let r = remove_polynomial(&v[a..b], 1);
        ss += r.iter().map(|x| x * x).sum::<f64>();
        dof += b - a - 2;
    }
    (dof > 0 && ss.is_finite()).then(|| ((ss / dof as f64).sqrt(), dof))
}

/// `v` less its least-squares polynomial of degree `order` in the sample index (an orthonormal
/// basis by modified Gram–Schmidt on the samples: the monomials of a long record are far from
/// orthogonal, the orthonormalised ones exactly so).
pub fn remove_polynomial(v: &[f64], order: usize) -> Vec<f64> {
    let n = v.len();
    if n == 0 {
        return vec![];
    }
    let mut r = v.to_vec();
    let u = |k: usize| if n > 1 { 2.0 * k as f64 / (n - 1) as f64 - 1.0 } else { 0.0 };
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(order + 1);
    for j in 0..=order.min(n.saturating_sub(1)) {
        let mut q: Vec<f64> = (0..n).map(|k| u(k).powi(j as i32)).collect();
        for b in &basis {
            let d: f64 = q.iter().zip(b).map(|(x, y)| x * y).sum();
            q.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
        }
        let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm.is_nan() || norm <= 1e-12 * (n as f64).sqrt() {
            continue;
        }
        q.iter_mut().for_each(|x| *x /= norm);
        let d: f64 = r.iter().zip(&q).map(|(x, y)| x * y).sum();
        r.iter_mut().zip(&q).for_each(|(x, y)| *x -= d * y);
        basis.push(q);
    }
    r
}

/// The integrated autocorrelation time of a series, in samples (module docs): 1 for white noise,
/// about `(1 + ρ)/(1 − ρ)` for a first-order autoregression with coefficient ρ, at most `n`.
pub fn autocorrelation_time(r: &[f64]) -> f64 {
    let n = r.len();
    if n < 4 {
        return 1.0;
    }
    let mean = r.iter().sum::<f64>() / n as f64;
    let c0: f64 = r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
    if !(c0 > 0.0 && c0.is_finite()) {
        return 1.0;
    }
    let rho = |k: usize| -> f64 {
        if k == 0 {
            return 1.0;
        }
        (0..n - k).map(|i| (r[i] - mean) * (r[i + k] - mean)).sum::<f64>() / (n as f64 * c0)
    };
    // τ = −1 + 2 Σ_{m≥0} Γ_m, Γ_m = ρ_{2m} + ρ_{2m+1} (ρ₀ = 1), while Γ_m > 0
    let mut tau = -1.0;
    let mut m = 0;
    while 2 * m + 1 < n {
        let pair = rho(2 * m) + rho(2 * m + 1);
        if pair <= 0.0 {
            break;
        }
        tau += 2.0 * pair;
        m += 1;
    }
    tau.clamp(1.0, n as f64)
}

/// The pooled autocorrelation time of several residual series with their χ² (module docs).
pub fn pooled_autocorrelation_time(series: &[(&[f64], f64)]) -> f64 {
    let total: f64 = series.iter().map(|s| s.1).sum();
    if !(total > 0.0 && total.is_finite()) {
        return 1.0;
    }
    series.iter().map(|(r, x2)| x2 * autocorrelation_time(r)).sum::<f64>() / total
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic uniform sequence on (−0.5, 0.5) (an LCG; no dependency for a test).
    fn uniform(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    #[test]
    fn white_noise_has_one_sample_per_residual_and_an_autoregression_its_closed_form() {
        // white: τ = 1 within the estimate's scatter (≈ √(2τ·M/n) with M ~ a few lags)
        let w = uniform(20_000, 3);
        let t = autocorrelation_time(&w);
        assert!((t - 1.0).abs() < 0.1, "white τ = {t}");
        // AR(1) with ρ = 0.9: τ = (1 + ρ)/(1 − ρ) = 19; the estimate's relative scatter for
        // n = 20 000 is about √(2·2τ/n) ≈ 6 %
        let mut x = 0.0;
        let ar: Vec<f64> = w
            .iter()
            .map(|e| {
                x = 0.9 * x + e;
                x
            })
            .collect();
        let t = autocorrelation_time(&ar);
        assert!((t / 19.0 - 1.0).abs() < 0.2, "AR(1) τ = {t}");
    }

    #[test]
    fn a_quiet_segment_gives_the_noise_about_its_drift() {
        // noise of standard deviation 1/√12 · 2e-3 on a ramp: the ramp is not noise
        let e = uniform(4000, 9);
        let v: Vec<f64> = e.iter().enumerate().map(|(k, x)| 1e-3 * k as f64 + 2e-3 * x).collect();
        let (s, dof) = segment_sigma(&v, &[(0, 2000), (2500, 4000)]).unwrap();
        let truth = 2e-3 / 12f64.sqrt();
        assert_eq!(dof, 2000 - 2 + 1500 - 2);
        // the sample standard deviation's relative scatter is 1/√(2 dof) ≈ 1.2 %
        assert!((s / truth - 1.0).abs() < 0.05, "σ {s} vs {truth}");
        assert!(segment_sigma(&v, &[(0, 2)]).is_none());
    }

    #[test]
    fn a_polynomial_drift_is_removed_exactly() {
        let v: Vec<f64> = (0..500).map(|k| 3.0 - 0.01 * k as f64 + 2e-5 * (k as f64).powi(2) - 3e-8 * (k as f64).powi(3)).collect();
        let r = remove_polynomial(&v, 3);
        assert!(r.iter().all(|x| x.abs() < 1e-9), "{}", r.iter().fold(0.0f64, |m, x| m.max(x.abs())));
        // a lower order leaves the cubic's part
        assert!(remove_polynomial(&v, 2).iter().any(|x| x.abs() > 1e-4));
    }
}
