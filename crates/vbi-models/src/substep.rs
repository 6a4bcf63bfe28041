//! Sub-stepping and the integrators for the step sizes in use, shared by both models.
//!
//! Importers pass communication steps that differ in their last bits: masters that keep time as
//! integer nanoseconds (libcosim) or take `h = t_{k+1} − t_k` pass `h = Δt·(1 ± 1e-13)`. Such a
//! change is not a new step size: Newmark's error is O((ωh)²), so a relative change δ of h changes
//! the result by O(δ) — at δ = 1e-9 far below anything physical or the coupling tolerance. Step
//! sizes within [`STEP_RTOL`] of each other are therefore **the same step**: the sub-step count
//! `n = ⌈h / max_step⌉` is taken with that tolerance (a hair above `max_step` is still one
//! sub-step), and the integrator (the train's factorised effective matrix) built for one is reused
//! for the other. [`Integrators`] keeps the integrators of the last few distinct step sizes, so a
//! master alternating between a step and a final shorter one does not refactorise either.

/// Relative tolerance under which two step sizes are the same step.
pub const STEP_RTOL: f64 = 1e-9;

/// Smallest internal step a model accepts (s).
pub const MIN_STEP: f64 = 1e-7;

/// Largest internal step by default (s): the Newmark step the models take unless told otherwise.
pub const DEFAULT_MAX_STEP: f64 = 1e-3;

/// Largest number of sub-steps per communication step.
pub const MAX_SUBSTEPS: usize = 1_000_000;

/// How many distinct step sizes keep their integrator.
const KEEP: usize = 4;

/// Sub-steps of a communication step `h` for a largest internal step `max_step`: returns
/// `(n, h / n)` with `n = ⌈h / max_step⌉`, counted with the tolerance [`STEP_RTOL`], or the count
/// when it exceeds [`MAX_SUBSTEPS`].
pub fn substeps(h: f64, max_step: f64) -> Result<(usize, f64), f64> {
    let nf = ((h / max_step) * (1.0 - STEP_RTOL)).ceil().max(1.0);
    if nf.is_nan() || nf > MAX_SUBSTEPS as f64 {
        return Err(nf);
    }
    let n = nf as usize;
    Ok((n, h / n as f64))
}

/// Integrators by step size (most recently used first), at most a few.
#[derive(Debug, Clone)]
pub struct Integrators<T> {
    entries: Vec<(f64, T)>,
}

impl<T> Default for Integrators<T> {
    fn default() -> Self {
        Self { entries: Vec::new() }
    }
}

impl<T> Integrators<T> {
    /// The integrator for step `h`: one built for a step within [`STEP_RTOL`] of `h`, or a new one
    /// from `build(h)`.
    pub fn get<E>(&mut self, h: f64, build: impl FnOnce(f64) -> Result<T, E>) -> Result<&mut T, E> {
        match self.entries.iter().position(|(g, _)| (g - h).abs() <= STEP_RTOL * h) {
            Some(0) => {}
            Some(k) => {
                let e = self.entries.remove(k);
                self.entries.insert(0, e);
            }
            None => {
                let t = build(h)?;
                self.entries.insert(0, (h, t));
                self.entries.truncate(KEEP);
            }
        }
        Ok(&mut self.entries[0].1)
    }

    /// Forget all (the model changed).
    pub fn clear(&mut self) {
        self.entries.clear();
    }

    /// Number of integrators kept.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether none is kept.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hair_above_max_step_is_one_sub_step() {
        assert_eq!(substeps(1e-3 * (1.0 + 1e-13), 1e-3).unwrap().0, 1);
        assert_eq!(substeps(1e-3 * (1.0 - 1e-13), 1e-3).unwrap().0, 1);
        assert_eq!(substeps(1e-3 * (1.0 + 1e-6), 1e-3).unwrap().0, 2);
        assert_eq!(substeps(2e-2, 1e-3).unwrap().0, 20);
        assert!(substeps(10.0, 1e-7).is_err());
    }

    #[test]
    fn wobbling_steps_reuse_one_integrator_and_distinct_ones_are_kept() {
        let mut c = Integrators::<f64>::default();
        let mut builds = 0;
        for k in 0..100 {
            let h = 1e-3 * (1.0 + if k % 2 == 0 { 1e-13 } else { -1e-13 });
            let g = *c
                .get(h, |h| -> Result<f64, ()> {
                    builds += 1;
                    Ok(h)
                })
                .unwrap();
            assert!((g - 1e-3).abs() <= 1e-15);
        }
        assert_eq!(builds, 1);
        for h in [1e-3, 5e-4, 1e-3, 5e-4] {
            c.get(h, |h| -> Result<f64, ()> {
                builds += 1;
                Ok(h)
            })
            .unwrap();
        }
        assert_eq!(builds, 2, "alternating between two step sizes builds each once");
        assert_eq!(c.len(), 2);
    }
}
