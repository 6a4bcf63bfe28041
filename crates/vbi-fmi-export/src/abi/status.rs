//! Status queries and the optional functions this layer does not support.
use super::instance::Instance;
use super::{out, with, OK};
use crate::sys::*;
use crate::ExportedModel;

/// Unsupported optional functions.
pub unsafe fn unsupported<M: ExportedModel>(c: fmi2Component, call: &str) -> fmi2Status {
    // SAFETY: FMI contract for `c`.
    unsafe { with::<M>(c, call, |i| i.error(&format!("{call} is not supported by this FMU"))) }
}

/// One status query: writes `value(instance)` to `v` when `k` is the one kind `call` answers.
unsafe fn status_query<M: ExportedModel, T>(
    c: fmi2Component,
    call: &str,
    k: fmi2StatusKind,
    answered: fmi2StatusKind,
    v: *mut T,
    value: impl FnOnce(&Instance<M>) -> T,
) -> fmi2Status {
    // SAFETY: FMI contract: `v` is NULL (detected) or valid for one write.
    let v = unsafe { out(v) };
    let body = |i: &mut Instance<M>| match v {
        None => i.error(&format!("{call}: NULL value pointer")),
        Some(v) if k == answered => {
            *v = value(i);
            OK
        }
        Some(_) => i.error(&format!("{call}: status kind {k} is not available")),
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, call, body) }
}

/// `fmi2GetStatus`: DoStepStatus → OK (steps are synchronous).
pub unsafe fn get_status<M: ExportedModel>(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status {
    // SAFETY: FMI contract for `c` and `v`.
    unsafe { status_query::<M, _>(c, "fmi2GetStatus", k, fmi2StatusKind_fmi2DoStepStatus, v, |_| OK) }
}

/// `fmi2GetRealStatus`: LastSuccessfulTime.
pub unsafe fn get_real_status<M: ExportedModel>(c: fmi2Component, k: fmi2StatusKind, v: *mut f64) -> fmi2Status {
    // SAFETY: FMI contract for `c` and `v`.
    unsafe { status_query::<M, _>(c, "fmi2GetRealStatus", k, fmi2StatusKind_fmi2LastSuccessfulTime, v, |i| i.time) }
}

/// `fmi2GetBooleanStatus`: Terminated → false (the model never asks to stop).
pub unsafe fn get_boolean_status<M: ExportedModel>(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status {
    // SAFETY: FMI contract for `c` and `v`.
    unsafe { status_query::<M, _>(c, "fmi2GetBooleanStatus", k, fmi2StatusKind_fmi2Terminated, v, |_| 0) }
}
