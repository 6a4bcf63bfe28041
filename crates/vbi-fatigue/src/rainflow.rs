//! Rainflow counting per ASTM E1049-85 (2011), §5.4.4 (the three-point rule).
//!
//! ## Reversals
//! A history is first reduced to its reversals: the first and the last sample, and every sample
//! where the slope changes sign. On a plateau (equal consecutive samples) the reversal is the
//! plateau's last sample; a plateau is never a reversal by itself.
//!
//! ## Counting
//! The reversals are read one by one onto a stack. While the stack holds ≥ 3 points, let `X` be
//! the range of the two most recent and `Y` the range of the two before (`Y` = |s₋₂ − s₋₃|,
//! `X` = |s₋₁ − s₋₂|):
//! * `X < Y`: read the next reversal;
//! * `X ≥ Y` and `Y` contains the stack's first point: count `Y` as **half** a cycle and drop the
//!   first point;
//! * otherwise count `Y` as **one** cycle and drop its two points (the most recent stays).
//!
//! ## The residue (end points)
//! What is left on the stack when the history ends is the residue: a diverging then converging
//! sequence of ranges. Two policies ([`Residue`]):
//! * [`Residue::Half`] (default, ASTM's own): each range of the residue is half a cycle. This is
//!   what PyPI's `rainflow` package does; the counts agree exactly (tests/python).
//! * [`Residue::Repeated`]: the history is one block of a load that repeats (every train of a
//!   day's traffic is a block), i.e. a closed loop: its end joins its start. The loop is opened at
//!   its largest value (the reversals rotated to start and end there, reversals re-extracted at
//!   the joint) and counted by the same rule; every cycle then closes (what is left is the loop's
//!   largest range, two half cycles of it). For `k` repetitions of a block this gives exactly `k`
//!   times the block's count, which the half-cycle rule only reaches as `k → ∞`. The indices of a
//!   cycle that spans the joint run from the block's end back to its start.
//!
//! Each cycle carries its range, its mean, its count (0.5 or 1), and the sample indices of its
//! two reversals.
use crate::error::{FatigueError, Result};

/// What happens to the residue (see module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Residue {
    /// Half cycles (ASTM; PyPI `rainflow`).
    #[default]
    Half,
    /// The residue read twice: full cycles of the repeated block.
    Repeated,
}

impl std::str::FromStr for Residue {
    type Err = String;
    /// `half` or `repeated` (command-line spelling).
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "half" => Ok(Residue::Half),
            "repeated" => Ok(Residue::Repeated),
            o => Err(format!("residue '{o}': expected 'half' or 'repeated'")),
        }
    }
}

/// One counted cycle.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Cycle {
    /// Range (max − min).
    pub range: f64,
    /// Mean ((max + min)/2).
    pub mean: f64,
    /// 1 (a full cycle) or 0.5 (a half cycle).
    pub count: f64,
    /// Sample index of the first reversal.
    pub start: usize,
    /// Sample index of the second reversal.
    pub end: usize,
}

impl Cycle {
    /// The cycle's largest value.
    pub fn max(&self) -> f64 {
        self.mean + 0.5 * self.range
    }
    /// The cycle's smallest value.
    pub fn min(&self) -> f64 {
        self.mean - 0.5 * self.range
    }
}

/// Check a history: every sample finite.
pub fn check(name: &str, x: &[f64]) -> Result<()> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(FatigueError::NotFinite { history: name.into(), index, len: x.len(), value: x[index] }),
        None => Ok(()),
    }
}

/// The reversals `(index, value)` of a history (see module docs). A history of one sample has
/// none.
pub fn reversals(x: &[f64]) -> Vec<(usize, f64)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let mut out = vec![(0, x[0])];
    let (mut cur, mut slope) = (x[1], x[1] - x[0]);
    for (k, &v) in x.iter().enumerate().skip(2) {
        if v == cur {
            continue;
        }
        let d = v - cur;
        if slope * d < 0.0 {
            out.push((k - 1, cur));
        }
        (cur, slope) = (v, d);
    }
    out.push((n - 1, x[n - 1]));
    out
}

fn cycle(a: (usize, f64), b: (usize, f64), count: f64) -> Cycle {
    Cycle { range: (a.1 - b.1).abs(), mean: 0.5 * (a.1 + b.1), count, start: a.0, end: b.0 }
}

/// The three-point rule on a sequence of reversals; returns the cycles counted and the residue.
fn count_reversals(points: impl IntoIterator<Item = (usize, f64)>, out: &mut Vec<Cycle>) -> Vec<(usize, f64)> {
    // a stack whose bottom is `stack[first..]`: dropping the first point moves `first`
    let (mut stack, mut first): (Vec<(usize, f64)>, usize) = (Vec::new(), 0);
    for p in points {
        stack.push(p);
        while stack.len() - first >= 3 {
            let n = stack.len();
            let (x, y) = ((stack[n - 1].1 - stack[n - 2].1).abs(), (stack[n - 2].1 - stack[n - 3].1).abs());
            if x < y {
                break;
            }
            if n - first == 3 {
                out.push(cycle(stack[first], stack[first + 1], 0.5));
                first += 1;
            } else {
                out.push(cycle(stack[n - 3], stack[n - 2], 1.0));
                let last = stack[n - 1];
                stack.truncate(n - 3);
                stack.push(last);
            }
        }
    }
    stack.split_off(first)
}

/// Count the cycles of a history, in the order they close; the residue by `residue`. Rejects a
/// history with a sample that is not finite.
pub fn count(name: &str, x: &[f64], residue: Residue) -> Result<Vec<Cycle>> {
    check(name, x)?;
    let mut out = Vec::new();
    let rest = count_reversals(reversals(x), &mut out);
    match residue {
        Residue::Half => {
            out.extend(rest.windows(2).map(|w| cycle(w[0], w[1], 0.5)));
        }
        Residue::Repeated => {
            out.clear();
            // the block as a closed loop, opened at its largest value: every cycle closes
            let rev = reversals(x);
            // fewer than two reversals (an empty, one-sample or constant history): no range at all
            if rev.len() < 2 {
                return Ok(out);
            }
            let k = (0..rev.len()).fold(0, |b, i| if rev[i].1 > rev[b].1 { i } else { b });
            let looped: Vec<(usize, f64)> = rev[k..].iter().chain(&rev[..=k]).copied().collect();
            let values: Vec<f64> = looped.iter().map(|p| p.1).collect();
            let rev: Vec<(usize, f64)> = reversals(&values).into_iter().map(|(i, v)| (looped[i].0, v)).collect();
            let rest = count_reversals(rev, &mut out);
            out.extend(rest.windows(2).map(|w| cycle(w[0], w[1], 0.5)));
        }
    }
    Ok(out)
}

/// Σ count · rangeᵐ of a set of cycles (the damage sum of a single-slope curve, up to a factor).
pub fn damage_sum(cycles: &[Cycle], m: f64) -> f64 {
    cycles.iter().map(|c| c.count * c.range.powf(m)).sum()
}

/// A histogram of cycle counts over `bins` equal range bins in `[0, max range]`: `(upper edges,
/// counts)`.
pub fn histogram(cycles: &[Cycle], bins: usize) -> (Vec<f64>, Vec<f64>) {
    let top = cycles.iter().map(|c| c.range).fold(0.0, f64::max);
    let bins = bins.max(1);
    let w = if top > 0.0 { top / bins as f64 } else { 1.0 };
    let mut counts = vec![0.0; bins];
    for c in cycles {
        let k = ((c.range / w).ceil() as usize).clamp(1, bins) - 1;
        counts[k] += c.count;
    }
    ((1..=bins).map(|k| k as f64 * w).collect(), counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn by_range(c: &[Cycle]) -> Vec<(f64, f64)> {
        let mut m: Vec<(f64, f64)> = Vec::new();
        for c in c {
            match m.iter_mut().find(|e| e.0 == c.range) {
                Some(e) => e.1 += c.count,
                None => m.push((c.range, c.count)),
            }
        }
        m.sort_by(|a, b| a.0.total_cmp(&b.0));
        m
    }

    #[test]
    fn the_astm_example_exactly() {
        let x = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
        let c = count("astm", &x, Residue::Half).unwrap();
        assert_eq!(by_range(&c), vec![(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]);
        assert_eq!(damage_sum(&c, 3.0), 1094.0);
        // the repeated residue, by hand: the loop opened at 5 reads 5, −1, 3, −4, 4, −2, 1, −3, 5
        // → (−1, 3) = 4, (−2, 1) = 3, (4, −3) = 7, then 5, −4, 5: 9 as two halves
        let r = count("astm", &x, Residue::Repeated).unwrap();
        assert_eq!(by_range(&r), vec![(3.0, 1.0), (4.0, 1.0), (7.0, 1.0), (9.0, 1.0)]);
        assert_eq!(damage_sum(&r, 3.0), 1163.0); // +6.3 % on the half-cycle residue (REFERENCE §6)
    }

    #[test]
    fn constants_do_not_matter_and_repeated_blocks_scale_linearly() {
        let mut rng = 0x2545f4914f6cdd1du64;
        let mut u = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let block: Vec<f64> = (0..500).map(|_| 100.0 * u()).collect();
        let base = count("b", &block, Residue::Half).unwrap();
        let shifted: Vec<f64> = block.iter().map(|v| v + 37.5).collect();
        let s = count("b", &shifted, Residue::Half).unwrap();
        // the same cycles; ranges to the rounding of the shifted samples
        assert_eq!(base.len(), s.len());
        for (a, b) in base.iter().zip(&s) {
            assert!(a.count == b.count && (a.start, a.end) == (b.start, b.end) && (a.range - b.range).abs() < 1e-12 * 100.0);
            assert!((a.mean + 37.5 - b.mean).abs() < 1e-12 * 100.0);
        }
        let sums: Vec<(f64, f64)> = (1..=4)
            .map(|k| {
                let x: Vec<f64> = (0..k).flat_map(|_| block.iter().copied()).collect();
                (damage_sum(&count("k", &x, Residue::Half).unwrap(), 3.0), damage_sum(&count("k", &x, Residue::Repeated).unwrap(), 3.0))
            })
            .collect();
        let one = sums[0].1;
        for (k, (half, rep)) in sums.iter().enumerate() {
            // repeated residue: exactly k blocks; half cycles: affine in k with the same slope
            assert!((rep / one - (k + 1) as f64).abs() < 1e-9, "block {k}: {rep} vs {one}");
            if k > 0 {
                assert!(((half - sums[k - 1].0) / one - 1.0).abs() < 1e-9, "half-cycle increments equal a block's loop count");
            }
        }
    }

    #[test]
    fn reversals_skip_plateaus_and_keep_the_ends() {
        assert_eq!(reversals(&[0.0, 1.0, 1.0, 1.0, 0.0]), vec![(0, 0.0), (3, 1.0), (4, 0.0)]);
        assert_eq!(reversals(&[0.0, 0.0, 1.0]), vec![(0, 0.0), (2, 1.0)]);
        assert_eq!(reversals(&[1.0, 2.0]), vec![(0, 1.0), (1, 2.0)]);
        assert!(reversals(&[1.0]).is_empty());
    }

    #[test]
    fn degenerate_histories_have_no_cycles_under_either_residue() {
        // (a constant history keeps its two ends as reversals: one half cycle of zero range)
        for x in [&[][..], &[1.0], &[2.0, 2.0], &[3.0, 3.0, 3.0]] {
            for r in [Residue::Half, Residue::Repeated] {
                assert!(count("h", x, r).unwrap().iter().all(|c| c.range == 0.0), "{x:?} {r:?}");
            }
        }
        let two = count("h", &[0.0, 5.0], Residue::Repeated).unwrap();
        // one closed loop of range 5: a full cycle (as two halves or one whole)
        assert!(two.iter().all(|c| c.range == 5.0), "{two:?}");
        assert_eq!(two.iter().map(|c| c.count).sum::<f64>(), 1.0);
    }

    #[test]
    fn nan_is_refused_by_name_and_index() {
        let e = count("chord", &[0.0, 1.0, f64::NAN], Residue::Half).unwrap_err();
        assert_eq!(e.to_string(), "stress history 'chord': sample 3 of 3 is NaN (not finite)");
    }
}
