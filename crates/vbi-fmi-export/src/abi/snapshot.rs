//! FMU states: snapshots in memory (fmi2Get/Set/FreeFMUstate) and their serialized form
//! (layout in [`crate::state`]).
use super::instance::Instance;
use super::{out, slice, with, Life, OK};
use crate::description::{fnv64, FNV_OFFSET};
use crate::state::{StateError, StateReader, StateWriter};
use crate::sys::*;
use crate::ExportedModel;

const SNAPSHOT_MAGIC: u64 = 0x5642_4946_4d55_5354; // "VBIFMUST"

/// Version of the serialized layout (see [`crate::state`]).
pub const STATE_LAYOUT_VERSION: u32 = 1;

/// What an `fmi2FMUstate` points to.
pub(crate) struct Snapshot {
    magic: u64,
    guid_hash: u64,
    life: Life,
    time: f64,
    start_time: f64,
    payload: Vec<u8>,
}

/// The snapshot behind an FMU state handle, if it is one of ours.
///
/// # Safety
/// `s` is NULL or a handle returned by this FMU's `fmi2GetFMUstate`/`fmi2DeSerializeFMUstate`
/// that has not been freed, and no other reference to it is alive.
unsafe fn snapshot_mut<'a>(s: fmi2FMUstate) -> Option<&'a mut Snapshot> {
    // SAFETY: by the contract; the magic check guards against foreign non-NULL handles.
    let p = unsafe { (s as *mut Snapshot).as_mut() }?;
    (p.magic == SNAPSHOT_MAGIC).then_some(p)
}

fn take_snapshot<M: ExportedModel>(i: &Instance<M>, into: Option<Vec<u8>>) -> Snapshot {
    let mut w = StateWriter { buf: into.unwrap_or_default() };
    w.buf.clear();
    i.model.save_state(&mut w);
    Snapshot { magic: SNAPSHOT_MAGIC, guid_hash: i.guid_hash, life: i.life, time: i.time, start_time: i.start_time, payload: w.buf }
}

/// `fmi2GetFMUstate`: a new snapshot, or overwrite `*s` in place when it is one of ours.
pub unsafe fn get_fmu_state<M: ExportedModel>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: FMI contract: `s` NULL (detected) or valid for one read/write; `*s` NULL or a state
    // of ours (foreign detected).
    let handle = unsafe { out(s) };
    let existing = handle.as_ref().and_then(|h| if h.is_null() { None } else { Some(**h) });
    // SAFETY: FMI contract for `*s` (a state of ours; a foreign handle is detected by the magic).
    let existing = existing.map(|e| unsafe { snapshot_mut(e) });
    let body = |i: &mut Instance<M>| {
        if i.life == Life::Error {
            return i.error("fmi2GetFMUstate is not allowed in state Error");
        }
        let Some(handle) = handle else {
            return i.error("fmi2GetFMUstate: FMUstate pointer is NULL");
        };
        match existing {
            None => *handle = Box::into_raw(Box::new(take_snapshot(i, None))) as fmi2FMUstate,
            Some(None) => return i.error("fmi2GetFMUstate: *FMUstate is neither NULL nor a state of this FMU"),
            // overwrite in place, reusing the payload buffer
            Some(Some(ex)) => *ex = take_snapshot(i, Some(std::mem::take(&mut ex.payload))),
        }
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2GetFMUstate", body) }
}

/// `fmi2SetFMUstate`.
pub unsafe fn set_fmu_state<M: ExportedModel>(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    // SAFETY: FMI contract for the state handle (NULL and foreign detected).
    let snap = unsafe { snapshot_mut(s) };
    let body = |i: &mut Instance<M>| {
        let Some(snap) = snap else {
            return i.error("fmi2SetFMUstate: FMUstate is NULL or not a state of this FMU");
        };
        if snap.guid_hash != i.guid_hash {
            return i.error("fmi2SetFMUstate: the state belongs to an FMU with another GUID");
        }
        // ExportedModel::restore_state validates before it changes anything
        let mut r = StateReader::trusted(&snap.payload);
        i.outputs_verified = false;
        match i.model.restore_state(&mut r) {
            Ok(()) if r.is_done() => {
                i.life = snap.life;
                i.time = snap.time;
                i.start_time = snap.start_time;
                OK
            }
            Ok(()) => i.error("fmi2SetFMUstate: state has trailing bytes (written by another model?)"),
            Err(e) => i.error(&format!("fmi2SetFMUstate: {e}")),
        }
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2SetFMUstate", body) }
}

/// `fmi2FreeFMUstate`.
pub unsafe fn free_fmu_state<M: ExportedModel>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: FMI contract: `s` NULL (detected) or valid for one read/write.
    let handle = unsafe { out(s) };
    let body = |i: &mut Instance<M>| {
        let Some(handle) = handle else {
            return i.error("fmi2FreeFMUstate: FMUstate pointer is NULL");
        };
        if handle.is_null() {
            return OK;
        }
        // SAFETY: FMI contract for `*s` (foreign detected by the magic).
        let Some(snap) = (unsafe { snapshot_mut(*handle) }) else {
            return i.error("fmi2FreeFMUstate: not a state of this FMU");
        };
        snap.magic = 0;
        // SAFETY: the handle came from Box::into_raw in get_fmu_state/deserialize and is freed once
        // (the magic is cleared and the handle set to NULL).
        drop(unsafe { Box::from_raw(*handle as *mut Snapshot) });
        *handle = std::ptr::null_mut();
        OK
    };
    // SAFETY: FMI contract for `c`.
    unsafe { with::<M>(c, "fmi2FreeFMUstate", body) }
}

fn serialized(guid_hash: u64, snap: &Snapshot) -> Vec<u8> {
    let mut w = StateWriter::default();
    w.u64(SNAPSHOT_MAGIC);
    w.u32(STATE_LAYOUT_VERSION);
    w.u64(guid_hash);
    w.u32(snap.life as u32);
    w.f64(snap.time);
    w.f64(snap.start_time);
    w.u64(snap.payload.len() as u64);
    w.buf.extend_from_slice(&snap.payload);
    let sum = fnv64(&w.buf, FNV_OFFSET);
    w.u64(sum);
    w.buf
}

/// `fmi2SerializedFMUstateSize`.
pub unsafe fn serialized_size<M: ExportedModel>(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    // SAFETY: FMI contract for the handle and the out-pointer (NULL and foreign detected).
    let (snap, size) = unsafe { (snapshot_mut(s), out(size)) };
    let body = |i: &mut Instance<M>| match (snap, size) {
        (Some(snap), Some(size)) => {
            *size = serialized(i.guid_hash, snap).len();
            OK
        }
        _ => i.error("fmi2SerializedFMUstateSize: NULL or foreign FMUstate, or NULL size pointer"),
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2SerializedFMUstateSize", body) }
}

/// `fmi2SerializeFMUstate`.
pub unsafe fn serialize<M: ExportedModel>(c: fmi2Component, s: fmi2FMUstate, b: *mut fmi2Byte, size: usize) -> fmi2Status {
    // SAFETY: FMI contract: the handle is ours (detected otherwise), `b` NULL (detected) or valid
    // for `size` bytes.
    let (snap, buf) = unsafe { (snapshot_mut(s), super::slice_mut(b as *mut u8, size)) };
    let body = |i: &mut Instance<M>| {
        let (Some(snap), Some(buf)) = (snap, buf.filter(|_| !b.is_null())) else {
            return i.error("fmi2SerializeFMUstate: NULL or foreign FMUstate, or NULL buffer");
        };
        let bytes = serialized(i.guid_hash, snap);
        if size < bytes.len() {
            return i.error(&format!("fmi2SerializeFMUstate: buffer of {size} bytes, {} needed", bytes.len()));
        }
        buf[..bytes.len()].copy_from_slice(&bytes);
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2SerializeFMUstate", body) }
}

/// Why a serialized state is rejected.
#[derive(Debug, thiserror::Error)]
enum DeserializeError {
    #[error("{0} bytes is too short for a state")]
    TooShort(usize),
    #[error("checksum mismatch (corrupt or truncated state)")]
    Checksum,
    #[error("not a serialized state of this FMU (bad magic)")]
    Magic,
    #[error("state layout version {0}, this binary reads {STATE_LAYOUT_VERSION}")]
    Version(u32),
    #[error("state was serialized by an FMU with another GUID")]
    Guid,
    #[error("invalid life-cycle state {0}")]
    Life(u32),
    #[error("payload length {0} but {1} bytes follow")]
    Length(usize, usize),
    #[error(transparent)]
    State(#[from] StateError),
}

fn parse_serialized(data: &[u8], guid_hash: u64) -> Result<Snapshot, DeserializeError> {
    if data.len() < 8 + 4 + 8 + 4 + 8 + 8 + 8 + 8 {
        return Err(DeserializeError::TooShort(data.len()));
    }
    let (body, sum) = data.split_at(data.len() - 8);
    let sum = u64::from_le_bytes(sum.try_into().expect("8 bytes"));
    if fnv64(body, FNV_OFFSET) != sum {
        return Err(DeserializeError::Checksum);
    }
    let mut r = StateReader::new(body);
    if r.u64()? != SNAPSHOT_MAGIC {
        return Err(DeserializeError::Magic);
    }
    let ver = r.u32()?;
    if ver != STATE_LAYOUT_VERSION {
        return Err(DeserializeError::Version(ver));
    }
    if r.u64()? != guid_hash {
        return Err(DeserializeError::Guid);
    }
    let life_raw = r.u32()?;
    let life = Life::from_u32(life_raw).ok_or(DeserializeError::Life(life_raw))?;
    let time = r.f64()?;
    let start_time = r.f64()?;
    let n = r.u64()? as usize;
    let rest = r.rest();
    if rest.len() != n {
        return Err(DeserializeError::Length(n, rest.len()));
    }
    Ok(Snapshot { magic: SNAPSHOT_MAGIC, guid_hash, life, time, start_time, payload: rest.to_vec() })
}

/// `fmi2DeSerializeFMUstate`: validates magic, version, GUID, length and checksum, and that the
/// model accepts the payload, before handing out a state.
pub unsafe fn deserialize<M: ExportedModel>(c: fmi2Component, b: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: FMI contract: `b` NULL (detected) or valid for `size` bytes; `s` NULL (detected) or
    // valid for one write.
    let (data, handle) = unsafe { (slice(b as *const u8, size).filter(|_| !b.is_null()), out(s)) };
    let body = |i: &mut Instance<M>| {
        let (Some(data), Some(handle)) = (data, handle) else {
            return i.error("fmi2DeSerializeFMUstate: NULL buffer or FMUstate pointer");
        };
        let snap = match parse_serialized(data, i.guid_hash) {
            Ok(sn) => sn,
            Err(e) => return i.error(&format!("fmi2DeSerializeFMUstate: {e}")),
        };
        // check that the model accepts the payload, on a copy: this instance is not touched
        let mut probe = i.model.clone();
        let mut r = StateReader::new(&snap.payload);
        match probe.restore_state(&mut r) {
            Err(e) => return i.error(&format!("fmi2DeSerializeFMUstate: payload rejected: {e}")),
            Ok(()) if !r.is_done() => return i.error("fmi2DeSerializeFMUstate: payload rejected: trailing bytes"),
            Ok(()) => {}
        }
        *handle = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2DeSerializeFMUstate", body) }
}
