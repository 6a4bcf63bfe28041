//! The generic implementations behind the exported `fmi2*` symbols.
//!
//! Each entry point: (1) turns its raw arguments into references with the small `unsafe fn`
//! helpers below (each with its own `# Safety` contract; NULL is detected, never dereferenced),
//! (2) runs a safe body inside `catch_unwind` (`with`), (3) maps the outcome to an `fmi2Status`,
//! logging every error through the importer's logger. The bodies are safe code.
//!
//! Files by concern: [`instance`] (the instance, instantiate/free, logging), [`lifecycle`]
//! (setup, initialization, step, terminate, reset), [`values`] (Get/SetReal and friends),
//! [`snapshot`] (FMU states and their serialization), [`status`] (status queries, unsupported
//! calls).
//!
//! ## Life cycle ([`Life`])
//! ```text
//! Instantiated ──EnterInit──▶ Initialization ──ExitInit──▶ StepComplete ◀─┐ DoStep ok
//!      ▲                                                     │ DoStep fails ─▶ StepFailed
//!      └──────────────────── Reset (from any state) ─────────┴─ Terminate ─▶ Terminated
//! ```
//! `Error` is entered after a panic (reported as fmi2Error): SetFMUstate, Reset and FreeInstance
//! remain legal (a restored state brings back the life-cycle state it was taken in).
//! SetReal: parameters in Instantiated/Initialization; inputs in Instantiated/Initialization/
//! StepComplete. GetReal: Initialization, StepComplete, StepFailed, Terminated. DoStep: StepComplete.
//! GetFMUstate: any state but Error; a snapshot carries the life-cycle state and the time.
//!
//! # Safety (of the public `unsafe fn` entry points)
//! Every entry point must be called with the arguments the FMI 2.0 standard prescribes for the
//! function of the same name: `c` a component returned by `instantiate` of the same model type and
//! not yet freed (NULL is detected), arrays valid for the given lengths (NULL is detected), C
//! strings NUL-terminated, FMU states returned by this FMU's `fmi2GetFMUstate` or
//! `fmi2DeSerializeFMUstate` and not yet freed (NULL and foreign states are detected by a magic
//! number).
#![allow(clippy::missing_safety_doc)] // the module-level section above states the contract

pub mod instance;
pub mod lifecycle;
pub mod runs;
pub mod snapshot;
pub mod status;
pub mod values;

pub use instance::{free_instance, instantiate, resource_path, set_debug_logging, types_platform, version};
pub use lifecycle::{do_step, enter_initialization_mode, exit_initialization_mode, reset, setup_experiment, terminate};
pub use snapshot::{deserialize, free_fmu_state, get_fmu_state, serialize, serialized_size, set_fmu_state, STATE_LAYOUT_VERSION};
pub use status::{get_boolean_status, get_real_status, get_status, unsupported};
pub use values::{all_finite, get_real, no_variables_of_type, set_real};

use crate::sys::*;
use crate::ExportedModel;
use instance::{Instance, INSTANCE_MAGIC};
use std::ffi::CStr;
use std::panic::{catch_unwind, AssertUnwindSafe};

pub(crate) const OK: fmi2Status = fmi2Status_fmi2OK;
pub(crate) const ERROR: fmi2Status = fmi2Status_fmi2Error;

/// Life-cycle state of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Life {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1,
    /// Between Enter and ExitInitializationMode.
    Initialization = 2,
    /// Ready for a step.
    StepComplete = 3,
    /// The last step failed; the state may be restored.
    StepFailed = 4,
    /// After fmi2Terminate.
    Terminated = 5,
    /// After an internal error (a panic): only SetFMUstate, Reset and FreeInstance are legal.
    Error = 6,
}

impl Life {
    fn from_u32(v: u32) -> Option<Self> {
        Some(match v {
            1 => Life::Instantiated,
            2 => Life::Initialization,
            3 => Life::StepComplete,
            4 => Life::StepFailed,
            5 => Life::Terminated,
            6 => Life::Error,
            _ => return None,
        })
    }
}

/// The instance behind a component pointer, if it is one of ours.
///
/// # Safety
/// `c` is NULL or a pointer returned by [`instantiate`] for the model type `M` that has not been
/// freed, and no other reference to that instance is alive (FMI forbids concurrent calls on one
/// instance).
unsafe fn instance_mut<'a, M: ExportedModel>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    if c.is_null() {
        return None;
    }
    // SAFETY: by the contract the pointer is a live `Instance<M>`; the magic check guards against
    // a foreign pointer that happens to be non-NULL.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

/// Run the safe body `f` on the instance behind `c`, catching panics (a panic is logged, the
/// instance enters [`Life::Error`] and the call returns fmi2Error).
///
/// # Safety
/// As [`instance_mut`].
unsafe fn with<M: ExportedModel>(c: fmi2Component, call: &str, f: impl FnOnce(&mut Instance<M>) -> fmi2Status) -> fmi2Status {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance_mut::<M>(c) }) else {
        return ERROR;
    };
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(s) => s,
        Err(p) => {
            let what = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_default();
            inst.life = Life::Error;
            inst.outputs_verified = false;
            inst.log(
                ERROR,
                "logStatusError",
                &format!("{call}: internal error (panic: {what}); restore a state, reset or free the instance"),
            );
            ERROR
        }
    }
}

/// A C string as UTF-8 (`None` for NULL or invalid UTF-8).
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string that outlives `'a`.
unsafe fn cstr<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: by the contract, NUL-terminated and alive.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// A slice from an importer's pointer and length (`None` for NULL; empty for `n == 0`).
///
/// # Safety
/// `p` is NULL or valid for reads of `n` elements for `'a`.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    // SAFETY: non-NULL and valid for n reads by the contract.
    (!p.is_null()).then(|| unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice from an importer's pointer and length (`None` for NULL; empty for `n == 0`).
///
/// # Safety
/// `p` is NULL or valid for reads and writes of `n` elements for `'a`, and not aliased.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    // SAFETY: non-NULL, valid and unaliased by the contract.
    (!p.is_null()).then(|| unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// An importer's out-pointer as a reference (`None` for NULL).
///
/// # Safety
/// `p` is NULL or valid for writes of one `T` for `'a`, and not aliased.
unsafe fn out<'a, T>(p: *mut T) -> Option<&'a mut T> {
    // SAFETY: by the contract.
    unsafe { p.as_mut() }
}
