//! The inputs of the last completed step, kept lazily.
//!
//! Outputs refer to the inputs of the last completed step (`docs/interface.md`), and a
//! sub-stepping model interpolates from them to the new ones. Right after a step the last inputs
//! *are* the current ones, and a master reads the outputs before it sets the next inputs: so the
//! block is copied away only when an input is about to change, and a state snapshot taken right
//! after a step stores it once.
use std::ops::Range;
use vbi_fmi_export::{StateError, StateReader, StateWriter};

/// The last step's values of one contiguous block of inputs in a model's variable table.
#[derive(Debug, Clone)]
pub(crate) struct LastInputs {
    range: Range<usize>,
    saved: Vec<f64>,
    /// The last step's inputs equal the current ones (`saved` is stale).
    same: bool,
}

impl LastInputs {
    /// For the inputs `range` of the variable table (equal to the current inputs at the start).
    pub(crate) fn new(range: Range<usize>) -> Self {
        Self { saved: vec![0.0; range.len()], range, same: true }
    }

    /// Write `values` into the table `v` from entry `first`, keeping the last inputs first if
    /// they are about to be overwritten.
    #[inline]
    pub(crate) fn write(&mut self, v: &mut [f64], first: usize, values: &[f64]) {
        let w = first..first + values.len();
        if self.same && w.start < self.range.end && self.range.start < w.end {
            self.saved.copy_from_slice(&v[self.range.clone()]);
            self.same = false;
        }
        v[w].copy_from_slice(values);
    }

    /// A step has completed with the current inputs: they become the last inputs.
    pub(crate) fn step_done(&mut self) {
        self.same = true;
    }

    /// The last step's inputs (the whole block).
    #[inline]
    pub(crate) fn get<'a>(&'a self, v: &'a [f64]) -> &'a [f64] {
        self.get_from(&v[self.range.clone()])
    }

    /// The same, given the current block itself (a slice of the table borrowed elsewhere).
    #[inline]
    pub(crate) fn get_from<'a>(&'a self, current: &'a [f64]) -> &'a [f64] {
        if self.same {
            current
        } else {
            &self.saved
        }
    }

    /// Write to a state (after the current inputs, which the caller writes).
    pub(crate) fn save(&self, w: &mut StateWriter) {
        w.u32(self.same as u32);
        if !self.same {
            w.f64s(&self.saved);
        }
    }

    /// Validate what [`Self::save`] wrote, without changing anything.
    pub(crate) fn check(&self, r: &mut StateReader) -> Result<(), StateError> {
        match r.u32()? {
            1 => Ok(()),
            0 => r.check_f64s(self.saved.len()),
            f => Err(StateError::Invalid { model: "model", field: "last-inputs flag", value: f.to_string(), reason: "must be 0 or 1" }),
        }
    }

    /// Read what [`Self::save`] wrote (validated with [`Self::check`] first).
    pub(crate) fn restore(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        self.same = r.u32()? == 1;
        if !self.same {
            r.f64s_into(&mut self.saved)?;
        }
        Ok(())
    }
}
