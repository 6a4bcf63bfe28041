//! What the bridge and the train model share besides sub-stepping ([`crate::substep`]): the
//! header of their state payloads and reading a run of the variable table.
use vbi_fmi_export::{StateError, StateReader, StateWriter};

/// Write the payload header: layout version and the initialized flag.
pub(crate) fn write_header(w: &mut StateWriter, version: u32, initialized: bool) {
    w.u32(version);
    w.u32(initialized as u32);
}

/// Read the payload header written by [`write_header`]: checks the version, returns the
/// initialized flag.
pub(crate) fn read_header(r: &mut StateReader, model: &'static str, version: u32) -> Result<bool, StateError> {
    let found = r.u32()?;
    if found != version {
        return Err(StateError::Version { model, found, expected: version });
    }
    match r.u32()? {
        0 => Ok(false),
        1 => Ok(true),
        v => Err(StateError::Invalid { model, field: "initialized flag", value: v.to_string(), reason: "must be 0 or 1" }),
    }
}

/// Copy the run `first, first + 1, …` of the variable table into `out`.
pub(crate) fn read_range(v: &[f64], first: u32, out: &mut [f64]) {
    let f = first as usize;
    out.copy_from_slice(&v[f..f + out.len()]);
}
