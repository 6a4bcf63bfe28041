//! Status queries and the optional functions this layer does not support.
use super::instance::Instance;
use super::{out, with, OK};
use crate::sys::*;
use crate::Model;

/// Unsupported optional functions.
pub unsafe fn unsupported<M: Model>(c: fmi2Component, call: &str) -> fmi2Status {
    // SAFETY: FMI contract for `c`.
    unsafe { with::<M>(c, call, |i| i.error(&format!("{call} is not supported by this FMU"))) }
}

/// `fmi2GetStatus`: DoStepStatus → OK (steps are synchronous).
pub unsafe fn get_status<M: Model>(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status {
    // SAFETY: FMI contract: `v` is NULL (detected) or valid for one write.
    let v = unsafe { out(v) };
    let body = |i: &mut Instance<M>| match v {
        None => i.error("fmi2GetStatus: NULL value pointer"),
        Some(v) if k == fmi2StatusKind_fmi2DoStepStatus => {
            *v = OK;
            OK
        }
        Some(_) => i.error(&format!("fmi2GetStatus: status kind {k} is not available")),
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2GetStatus", body) }
}

/// `fmi2GetRealStatus`: LastSuccessfulTime.
pub unsafe fn get_real_status<M: Model>(c: fmi2Component, k: fmi2StatusKind, v: *mut f64) -> fmi2Status {
    // SAFETY: FMI contract: `v` is NULL (detected) or valid for one write.
    let v = unsafe { out(v) };
    let body = |i: &mut Instance<M>| match v {
        None => i.error("fmi2GetRealStatus: NULL value pointer"),
        Some(v) if k == fmi2StatusKind_fmi2LastSuccessfulTime => {
            *v = i.time;
            OK
        }
        Some(_) => i.error(&format!("fmi2GetRealStatus: status kind {k} is not available")),
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2GetRealStatus", body) }
}

/// `fmi2GetBooleanStatus`: Terminated → false (the model never asks to stop).
pub unsafe fn get_boolean_status<M: Model>(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status {
    // SAFETY: FMI contract: `v` is NULL (detected) or valid for one write.
    let v = unsafe { out(v) };
    let body = |i: &mut Instance<M>| match v {
        None => i.error("fmi2GetBooleanStatus: NULL value pointer"),
        Some(v) if k == fmi2StatusKind_fmi2Terminated => {
            *v = 0;
            OK
        }
        Some(_) => i.error(&format!("fmi2GetBooleanStatus: status kind {k} is not available")),
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2GetBooleanStatus", body) }
}
