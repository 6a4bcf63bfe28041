//! Comparing a model with measurements: MAC, NMD, one-to-one mode pairing, frequency errors, the
//! seed's objective (eq. 6.18), residual spectra.
//!
//! * `MAC(a, b) = (aᵀb)² / ((aᵀa)(bᵀb))` (eq. 6.17), in [0, 1], blind to scale and sign;
//! * `NMD = √((1 − MAC)/MAC)` (eq. 6.19), ~ the relative shape difference;
//! * pairing: each measured mode with one model mode, maximising the summed MAC over all
//!   one-to-one assignments (Hungarian algorithm on `1 − MAC`); ties (equal MAC within 1e-12) go to
//!   the closer frequency;
//! * objective (eq. 6.18): `H = Σᵢ [w₁ ((fᵢ,num − fᵢ,exp)/fᵢ,exp)² + w₂ NMDᵢ²]` over the paired modes.

/// MAC of two shape vectors (0 if either is zero).
pub use vbi_fe::eigen::mac;

/// NMD from a MAC value (∞ for MAC = 0).
pub fn nmd(mac: f64) -> f64 {
    if mac <= 0.0 {
        f64::INFINITY
    } else {
        ((1.0 - mac).max(0.0) / mac).sqrt()
    }
}

/// MAC matrix `M[i][j] = MAC(measured i, model j)`.
pub fn mac_matrix(measured: &[Vec<f64>], model: &[Vec<f64>]) -> Vec<Vec<f64>> {
    measured.iter().map(|a| model.iter().map(|b| mac(a, b)).collect()).collect()
}

/// Minimum-cost assignment of rows to distinct columns (Hungarian algorithm); `cost` is `n × m`
/// (a short row counts its missing entries as unassignable). Returns the column of each row;
/// with more rows than columns (more measured modes than model modes), `m` rows get one and the
/// others `None`.
pub fn assign(cost: &[Vec<f64>]) -> Vec<Option<usize>> {
    let n = cost.len();
    let m = cost.iter().map(Vec::len).max().unwrap_or(0);
    if n == 0 || m == 0 {
        return vec![None; n];
    }
    // non-finite costs (a degenerate shape) as a very large finite cost: the search must end
    let big = 1e30;
    let at = |i: usize, j: usize| cost[i].get(j).copied().filter(|c| c.is_finite()).map_or(big, |c| c.min(big));
    if n <= m {
        let c: Vec<Vec<f64>> = (0..n).map(|i| (0..m).map(|j| at(i, j)).collect()).collect();
        return hungarian(&c).into_iter().map(Some).collect();
    }
    // more rows than columns: assign the columns to rows, then read it back
    let t: Vec<Vec<f64>> = (0..m).map(|j| (0..n).map(|i| at(i, j)).collect()).collect();
    let mut out = vec![None; n];
    for (j, i) in hungarian(&t).into_iter().enumerate() {
        out[i] = Some(j);
    }
    out
}

/// The Hungarian algorithm (O(n²m)) on a finite rectangular `n × m` cost with `n ≤ m`.
fn hungarian(cost: &[Vec<f64>]) -> Vec<usize> {
    let (n, m) = (cost.len(), cost[0].len());
    // potentials u (rows), v (columns); p[j] = row matched to column j (1-based, 0 = none)
    let inf = f64::INFINITY;
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; m + 1]);
    let (mut p, mut way) = (vec![0usize; m + 1], vec![0usize; m + 1]);
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![inf; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let (i0, mut delta, mut j1) = (p[j0], inf, 0);
            for j in 1..=m {
                if !used[j] {
                    let cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta || j1 == 0 {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![0; n];
    for j in 1..=m {
        if p[j] > 0 {
            out[p[j] - 1] = j - 1;
        }
    }
    out
}

/// One measured mode paired with a model mode.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Pair {
    /// Measured mode (0-based).
    pub measured: usize,
    /// Model mode (0-based).
    pub model: usize,
    /// Measured frequency (Hz).
    pub f_measured: f64,
    /// Model frequency (Hz).
    pub f_model: f64,
    /// Relative frequency error `(f_model − f_measured)/f_measured`.
    pub f_error: f64,
    /// MAC.
    pub mac: f64,
    /// NMD.
    pub nmd: f64,
}

/// Pair measured modes (frequencies, shapes at the sensors) with model modes one-to-one by MAC
/// (see module docs). Needs at least as many model modes as measured ones.
pub fn pair_modes(f_meas: &[f64], phi_meas: &[Vec<f64>], f_model: &[f64], phi_model: &[Vec<f64>]) -> Vec<Pair> {
    let mm = mac_matrix(phi_meas, phi_model);
    // 1 − MAC, with a frequency tie-breaker far below any MAC difference that matters
    let cost: Vec<Vec<f64>> = mm
        .iter()
        .enumerate()
        .map(|(i, row)| row.iter().enumerate().map(|(j, m)| 1.0 - m + 1e-12 * ((f_model[j] - f_meas[i]) / f_meas[i]).abs()).collect())
        .collect();
    assign(&cost)
        .into_iter()
        .enumerate()
        .filter_map(|(i, j)| Some((i, j?)))
        .map(|(i, j)| Pair {
            measured: i,
            model: j,
            f_measured: f_meas[i],
            f_model: f_model[j],
            f_error: (f_model[j] - f_meas[i]) / f_meas[i],
            mac: mm[i][j],
            nmd: nmd(mm[i][j]),
        })
        .collect()
}

/// The seed's objective (eq. 6.18) over paired modes.
pub fn objective(pairs: &[Pair], w1: f64, w2: f64) -> f64 {
    pairs.iter().map(|p| w1 * p.f_error * p.f_error + w2 * p.nmd * p.nmd).sum()
}

/// One-sided amplitude spectrum of a uniformly sampled signal (plain DFT of the mean-removed,
/// Hann-windowed signal): `(frequency Hz, amplitude)` for the bins 1 … n/2.
pub fn spectrum(x: &[f64], dt: f64) -> Vec<(f64, f64)> {
    let n = x.len();
    if n < 4 {
        return vec![];
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n).map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos()).collect();
    let y: Vec<f64> = x.iter().zip(&w).map(|(v, w)| (v - mean) * w).collect();
    let norm = 2.0 / w.iter().sum::<f64>();
    (1..n / 2)
        .map(|b| {
            let (mut re, mut im) = (0.0, 0.0);
            let step = 2.0 * std::f64::consts::PI * b as f64 / n as f64;
            for (k, v) in y.iter().enumerate() {
                let (s, c) = (step * k as f64).sin_cos();
                re += v * c;
                im -= v * s;
            }
            (b as f64 / (n as f64 * dt), norm * (re * re + im * im).sqrt())
        })
        .collect()
}

/// Amplitude of the mean-removed, Hann-windowed signal at the given frequencies (a DFT evaluated
/// off the bin grid: finer than 1/T where a peak must be located).
pub fn spectrum_at(x: &[f64], dt: f64, freqs: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 4 {
        return vec![0.0; freqs.len()];
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n).map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos()).collect();
    let y: Vec<f64> = x.iter().zip(&w).map(|(v, w)| (v - mean) * w).collect();
    let norm = 2.0 / w.iter().sum::<f64>();
    freqs
        .iter()
        .map(|f| {
            let step = 2.0 * std::f64::consts::PI * f * dt;
            let (mut re, mut im) = (0.0, 0.0);
            for (k, v) in y.iter().enumerate() {
                let (s, c) = (step * k as f64).sin_cos();
                re += v * c;
                im -= v * s;
            }
            norm * (re * re + im * im).sqrt()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mac_and_nmd_against_hand_values() {
        // a = (1, 2, 3), b = (1, 2, 2): aᵀb = 11, aᵀa = 14, bᵀb = 9 → 121/126
        let m = mac(&[1.0, 2.0, 3.0], &[1.0, 2.0, 2.0]);
        assert!((m - 121.0 / 126.0).abs() < 1e-15);
        assert!((nmd(m) - (5.0f64 / 121.0).sqrt()).abs() < 1e-15);
        assert_eq!(mac(&[1.0, 0.0], &[0.0, 1.0]), 0.0);
        assert!((mac(&[1.0, -2.0], &[-3.0, 6.0]) - 1.0).abs() < 1e-15, "scale and sign do not matter");
        assert_eq!(nmd(1.0), 0.0);
    }

    #[test]
    fn hungarian_finds_the_best_assignment() {
        let cost = vec![vec![4.0, 1.0, 3.0], vec![2.0, 0.0, 5.0], vec![3.0, 2.0, 2.0]];
        // optimum: 0→1 (1), 1→0 (2), 2→2 (2) = 5
        assert_eq!(assign(&cost), vec![Some(1), Some(0), Some(2)]);
        // rectangular: two rows, three columns
        assert_eq!(assign(&[vec![9.0, 1.0, 8.0], vec![1.0, 0.5, 9.0]]), vec![Some(1), Some(0)]);
        // more rows than columns (more measured modes than model modes), ragged and empty input
        assert_eq!(assign(&[vec![9.0, 1.0], vec![1.0, 0.5], vec![0.0, 0.1]]), vec![None, Some(1), Some(0)]);
        assert_eq!(assign(&[vec![1.0], vec![]]), vec![Some(0), None]);
        assert_eq!(assign(&[vec![], vec![]]), vec![None, None]);
        assert_eq!(assign(&[vec![f64::NAN, 1.0]]), vec![Some(1)]);
    }

    #[test]
    fn modes_pair_by_shape_not_by_order() {
        let meas = vec![vec![1.0, 0.0, -1.0], vec![1.0, 1.0, 1.0]];
        let model = vec![vec![0.9, 1.0, 1.1], vec![1.0, 0.1, -1.0], vec![0.0, 1.0, 0.0]];
        let p = pair_modes(&[2.0, 4.0], &meas, &[3.9, 2.1, 8.0], &model);
        assert_eq!((p[0].model, p[1].model), (1, 0));
        assert!((p[0].f_error - 0.05).abs() < 1e-12);
    }

    #[test]
    fn spectrum_finds_a_sine() {
        let dt = 0.01;
        let x: Vec<f64> = (0..2000).map(|k| 0.3 * (2.0 * std::f64::consts::PI * 3.5 * k as f64 * dt).sin()).collect();
        let s = spectrum(&x, dt);
        let peak = s.iter().cloned().fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        assert!((peak.0 - 3.5).abs() < 0.06 && (peak.1 - 0.3).abs() < 0.03, "{peak:?}");
    }
}
