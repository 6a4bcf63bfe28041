//! Byte layout helpers for FMU states: little-endian, length-prefixed, validated on read.
//!
//! A serialized state is
//! `magic "VBIFMUST" | u32 layout version | u64 hash of the GUID | u32 life-cycle state | f64 time |
//!  f64 start time | u64 payload length | payload | u64 FNV-1a checksum of everything before it`
//! (written by `abi::snapshot`).
//! The payload is written by the model with [`StateWriter`] and read back with [`StateReader`];
//! every read checks the remaining length, so a truncated or corrupt buffer is an error, never a
//! panic or an out-of-bounds read.

/// Why a state payload cannot be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StateError {
    /// Fewer bytes than the layout needs.
    #[error("state truncated: need {need} bytes at offset {offset}, have {have}")]
    Truncated {
        /// Bytes needed.
        need: usize,
        /// Where.
        offset: usize,
        /// Bytes left.
        have: usize,
    },
    /// A NaN or infinity where a finite value is required.
    #[error("non-finite value in state at offset {offset}")]
    NonFinite {
        /// Byte offset of the value.
        offset: usize,
    },
    /// A vector of the wrong length for this instance.
    #[error("state vector of length {found}, this instance needs {expected}")]
    Length {
        /// Length in the state.
        found: usize,
        /// Length this instance needs.
        expected: usize,
    },
    /// A model's payload of another layout version.
    #[error("{model} state layout version {found}, expected {expected}")]
    Version {
        /// Which model.
        model: &'static str,
        /// Version in the state.
        found: u32,
        /// Version this build writes.
        expected: u32,
    },
    /// A value outside what the model can hold.
    #[error("{model} state: {field} = {value} {reason}")]
    Invalid {
        /// Which model.
        model: &'static str,
        /// Which field.
        field: &'static str,
        /// The value, formatted.
        value: String,
        /// Why it is rejected.
        reason: &'static str,
    },
}

/// Writes a state payload.
#[derive(Debug, Default, Clone)]
pub struct StateWriter {
    /// Bytes written so far.
    pub buf: Vec<u8>,
}

impl StateWriter {
    /// Append a u32.
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Append a u64.
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Append an f64.
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Append a length-prefixed f64 slice.
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        let at = self.buf.len();
        self.buf.resize(at + 8 * v.len(), 0);
        for (c, x) in self.buf[at..].chunks_exact_mut(8).zip(v) {
            c.copy_from_slice(&x.to_le_bytes());
        }
    }
}

/// Reads a state payload.
#[derive(Debug, Clone)]
pub struct StateReader<'a> {
    data: &'a [u8],
    pos: usize,
    check_finite: bool,
}

impl<'a> StateReader<'a> {
    /// Over a byte slice from outside (every value is checked to be finite).
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0, check_finite: true }
    }

    /// Over a payload this very instance wrote into memory (fmi2GetFMUstate): lengths are still
    /// checked, the per-value finiteness scan is skipped (the values were finite when saved: the
    /// export layer never lets a non-finite value into an instance).
    pub fn trusted(data: &'a [u8]) -> Self {
        Self { data, pos: 0, check_finite: false }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], StateError> {
        if self.data.len() - self.pos < n {
            return Err(StateError::Truncated { need: n, offset: self.pos, have: self.data.len() - self.pos });
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    /// Read a u32.
    pub fn u32(&mut self) -> Result<u32, StateError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    /// Read a u64.
    pub fn u64(&mut self) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    /// Read an f64 (must be finite).
    pub fn f64(&mut self) -> Result<f64, StateError> {
        let v = f64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes"));
        if v.is_finite() {
            Ok(v)
        } else {
            Err(StateError::NonFinite { offset: self.pos - 8 })
        }
    }
    /// Read a length-prefixed f64 vector of exactly `expect` entries.
    pub fn f64s(&mut self, expect: usize) -> Result<Vec<f64>, StateError> {
        let n = self.u64()? as usize;
        if n != expect {
            return Err(StateError::Length { found: n, expected: expect });
        }
        (0..n).map(|_| self.f64()).collect()
    }
    /// Read a length-prefixed vector into an existing slice (length and finiteness checked, no
    /// allocation). On error `out` may be partly written: validate with [`Self::check_f64s`] first
    /// when the target must stay untouched.
    pub fn f64s_into(&mut self, out: &mut [f64]) -> Result<(), StateError> {
        let bytes = self.vector_bytes(out.len())?;
        for (o, c) in out.iter_mut().zip(bytes.chunks_exact(8)) {
            *o = f64::from_le_bytes(c.try_into().expect("8 bytes"));
        }
        Ok(())
    }

    /// Skip a length-prefixed vector of `expect` finite values, checking it.
    pub fn check_f64s(&mut self, expect: usize) -> Result<(), StateError> {
        self.vector_bytes(expect).map(|_| ())
    }

    fn vector_bytes(&mut self, expect: usize) -> Result<&'a [u8], StateError> {
        let n = self.u64()? as usize;
        if n != expect {
            return Err(StateError::Length { found: n, expected: expect });
        }
        let at = self.pos;
        let bytes = self.take(n.checked_mul(8).ok_or(StateError::Length { found: n, expected: expect })?)?;
        // exponent bits all ones = NaN or ±Inf
        if !self.check_finite {
            return Ok(bytes);
        }
        if let Some(k) = bytes.chunks_exact(8).position(|c| (u64::from_le_bytes(c.try_into().expect("8 bytes")) >> 52) & 0x7ff == 0x7ff) {
            return Err(StateError::NonFinite { offset: at + 8 * k });
        }
        Ok(bytes)
    }
    /// The unread bytes (consumes them).
    pub fn rest(&mut self) -> &'a [u8] {
        let s = &self.data[self.pos..];
        self.pos = self.data.len();
        s
    }
    /// True if everything was consumed.
    pub fn is_done(&self) -> bool {
        self.pos == self.data.len()
    }
}
