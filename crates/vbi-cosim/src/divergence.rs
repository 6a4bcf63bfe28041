//! Detection of a diverging co-simulation from the coupled values alone.
//!
//! An unstable coupling (weak Jacobi through the rail acceleration into the wheel inertia, a too
//! large step) shows as **geometric growth**: the coupled values grow by a constant factor γ > 1
//! per step, so their magnitude gains a decade every `ln 10 / ln γ` steps, on and on. A stable
//! response to a train does not: it is bounded by the forcing, and where it grows (a load moving
//! onto the span, resonance building up) it grows like a power of time, `(t − tₐ)^p` with small p
//! (p ≤ 3 for displacements under a load entering: the contact displacement ∝ t, modal and body
//! coordinates by double integration ∝ t³), and it gains decades ever more slowly.
//!
//! The watch groups the coupled values by source instance and field (`train.*.Fz`, `bridge.*.z`,
//! …; magnitudes within a group are comparable) and keeps each group's running record
//! `R(k) = max_{j ≤ k} maxᵢ |vᵢ(t_j)|`. Step k is **diverged** when, for some window of w steps
//! (w = 8, 16, 32, … up to k/10):
//! 1. R gained at least a decade in each of the last four windows:
//!    `R(k) ≥ 10 R(k−w) ≥ 10² R(k−2w) ≥ 10³ R(k−3w) ≥ 10⁴ R(k−4w)` — sustained geometric growth of
//!    at least ×10 per w steps. A power law `(t − tₐ)^p` passes four such windows only for
//!    `(4/3)^p ≥ 10`, i.e. p ≥ 8; a jump (a load arriving) fills one window, not four;
//! 2. and `R(k) ≥ 10⁶ R(k/2)` with `R(k/2)` above the group's noise floor (its smallest coupling
//!    tolerance `atol`): the values are orders of magnitude above the scale the run itself had
//!    reached by half its time, so a response that starts from zero is not mistaken for growth.
//!
//! Any coupled magnitude above 10¹⁰⁰ is diverged outright. The check costs a few comparisons per
//! group and step.

/// A detected divergence.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Index of the link whose value is the largest of the diverging group.
    pub link: usize,
    /// The group's record at the reference step `since_step`.
    pub from: f64,
    /// The group's record now.
    pub to: f64,
    /// Reference step (k/2).
    pub since_step: usize,
    /// The window w: the record gained at least ×10 every w steps.
    pub steps_per_decade: usize,
}

/// Magnitude beyond which a coupled value is diverged regardless of the growth pattern.
pub const HUGE: f64 = 1e100;

/// Per-group records of the coupled values' magnitude.
#[derive(Debug, Clone)]
pub struct Watch {
    group_of: Vec<usize>,
    floor: Vec<f64>,
    record: Vec<Vec<f64>>,
    cur: Vec<f64>,
    arg: Vec<usize>,
}

impl Watch {
    /// A watch over links with the given group index and tolerance (noise floor) each.
    pub fn new(group_of: Vec<usize>, atol: &[f64]) -> Self {
        let ng = group_of.iter().map(|g| g + 1).max().unwrap_or(0);
        let mut floor = vec![f64::INFINITY; ng];
        for (&g, &a) in group_of.iter().zip(atol) {
            floor[g] = floor[g].min(a);
        }
        Self { group_of, floor, record: vec![Vec::new(); ng], cur: vec![0.0; ng], arg: vec![0; ng] }
    }

    /// Group key of a variable name: the part after the last `]` (`contact[3].Fz` → `.Fz`), or
    /// the whole name for a scalar.
    pub fn field(name: &str) -> &str {
        match name.rfind(']') {
            Some(p) => &name[p + 1..],
            None => name,
        }
    }

    /// Record the values after step k (k = 0: the initial values; call once per step in order)
    /// and tell whether the run diverges.
    pub fn observe(&mut self, values: &[f64]) -> Option<Divergence> {
        self.cur.iter_mut().for_each(|c| *c = 0.0);
        for (li, (&g, &v)) in self.group_of.iter().zip(values).enumerate() {
            if v.abs() > self.cur[g] {
                self.cur[g] = v.abs();
                self.arg[g] = li;
            }
        }
        let mut found = None;
        for g in 0..self.record.len() {
            let prev = self.record[g].last().copied().unwrap_or(0.0);
            let r = prev.max(self.cur[g]);
            self.record[g].push(r);
            if found.is_none() {
                found = self.check(g);
            }
        }
        found
    }

    fn check(&self, g: usize) -> Option<Divergence> {
        let rec = &self.record[g];
        let k = rec.len() - 1;
        let r = rec[k];
        let half = k / 2;
        if r > HUGE {
            return Some(Divergence { link: self.arg[g], from: rec[half], to: r, since_step: half, steps_per_decade: 0 });
        }
        if !(rec[half] > self.floor[g] && r >= 1e6 * rec[half]) {
            return None;
        }
        let mut w = 8;
        while 10 * w <= k {
            if (1..=4).all(|j| rec[k - (j - 1) * w] >= 10.0 * rec[k - j * w]) {
                return Some(Divergence { link: self.arg[g], from: rec[half], to: r, since_step: half, steps_per_decade: w });
            }
            w *= 2;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(signal: impl Fn(usize) -> f64, n: usize) -> Option<(usize, Divergence)> {
        let mut w = Watch::new(vec![0], &[1e-12]);
        (0..n).find_map(|k| w.observe(&[signal(k)]).map(|d| (k, d)))
    }

    #[test]
    fn geometric_growth_is_caught_early() {
        // γ = 1.04 per step with alternating sign, from a physical scale of 1e-3
        let (k, d) = run(|k| 1e-3 * (-1.04f64).powi(k as i32), 20_000).expect("diverges");
        assert!(k < 1000, "caught at step {k}");
        assert!(d.to / d.from >= 1e6);
    }

    #[test]
    fn growth_starting_late_is_caught_within_a_few_hundred_steps() {
        let onset = 5000;
        let s = |k: usize| if k < onset { 1e-2 * (k as f64 * 0.01).sin() } else { 1e-2 * 1.05f64.powi((k - onset) as i32) };
        let (k, _) = run(s, 20_000).expect("diverges");
        assert!(k > onset && k < onset + 600, "caught at step {k}");
    }

    #[test]
    fn power_law_ramps_jumps_and_bounded_responses_are_not_divergence() {
        // a load arriving: zero, then a cubic ramp up to a plateau with oscillation
        let ramp =
            |k: usize| if k < 300 { 0.0 } else { (((k - 300) as f64) * 1e-3).powi(3).min(1.0) * (1.0 + 0.3 * (k as f64 * 0.2).sin()) };
        assert!(run(ramp, 30_000).is_none());
        // noise below the floor, then a jump by twelve decades, then a bounded response
        let jump = |k: usize| if k < 1000 { 1e-14 } else { 1e-2 * (1.0 + (k as f64 * 0.05).cos()) };
        assert!(run(jump, 30_000).is_none());
        // a seventh-power ramp from a physical scale
        let p7 = |k: usize| 1e-6 + (k as f64 * 1e-3).powi(7);
        assert!(run(p7, 20_000).is_none());
        // resonance building up linearly
        assert!(run(|k| 1e-3 * k as f64 * (k as f64 * 0.3).sin(), 50_000).is_none());
    }

    #[test]
    fn overflow_is_divergence() {
        assert!(run(|k| if k == 10 { 1e120 } else { 1.0 }, 20).is_some());
    }
}
