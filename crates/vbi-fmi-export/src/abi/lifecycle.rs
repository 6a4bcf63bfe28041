//! Setup, initialization, stepping, termination, reset.
use super::instance::Instance;
use super::{with, Life, OK};
use crate::sys::*;
use crate::ExportedModel;

/// `fmi2SetupExperiment`.
pub unsafe fn setup_experiment<M: ExportedModel>(
    c: fmi2Component,
    _tol_def: fmi2Boolean,
    _tol: f64,
    t0: f64,
    _stop_def: fmi2Boolean,
    _stop: f64,
) -> fmi2Status {
    let body = |i: &mut Instance<M>| {
        if let Err(s) = i.require("fmi2SetupExperiment", &[Life::Instantiated]) {
            return s;
        }
        if !t0.is_finite() {
            return i.error(&format!("fmi2SetupExperiment: startTime {t0} is not finite"));
        }
        i.start_time = t0;
        i.time = t0;
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2SetupExperiment", body) }
}

/// `fmi2EnterInitializationMode`.
pub unsafe fn enter_initialization_mode<M: ExportedModel>(c: fmi2Component) -> fmi2Status {
    let body = |i: &mut Instance<M>| {
        if let Err(s) = i.require("fmi2EnterInitializationMode", &[Life::Instantiated]) {
            return s;
        }
        i.life = Life::Initialization;
        i.model.enter_initialization_mode(i.start_time);
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2EnterInitializationMode", body) }
}

/// `fmi2ExitInitializationMode`.
pub unsafe fn exit_initialization_mode<M: ExportedModel>(c: fmi2Component) -> fmi2Status {
    let body = |i: &mut Instance<M>| {
        if let Err(s) = i.require("fmi2ExitInitializationMode", &[Life::Initialization]) {
            return s;
        }
        if let Err(e) = i.model.exit_initialization_mode(i.start_time) {
            return i.error(&format!("fmi2ExitInitializationMode: {e}"));
        }
        if let Some(r) = i.model.first_non_finite_output() {
            let x = i.model.get_real(r);
            return i.error(&format!("fmi2ExitInitializationMode: output '{}' is {x} with these inputs", i.var_name(r)));
        }
        i.life = Life::StepComplete;
        i.outputs_verified = true;
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2ExitInitializationMode", body) }
}

/// `fmi2Terminate`.
pub unsafe fn terminate<M: ExportedModel>(c: fmi2Component) -> fmi2Status {
    let body = |i: &mut Instance<M>| {
        if let Err(s) = i.require("fmi2Terminate", &[Life::StepComplete, Life::StepFailed]) {
            return s;
        }
        i.life = Life::Terminated;
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2Terminate", body) }
}

/// `fmi2Reset`.
pub unsafe fn reset<M: ExportedModel>(c: fmi2Component) -> fmi2Status {
    let body = |i: &mut Instance<M>| {
        i.model.reset();
        i.outputs_verified = false;
        i.life = Life::Instantiated;
        i.start_time = 0.0;
        i.time = 0.0;
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2Reset", body) }
}

/// `fmi2DoStep`.
pub unsafe fn do_step<M: ExportedModel>(c: fmi2Component, t: f64, h: f64, _no_prior: fmi2Boolean) -> fmi2Status {
    let body = |i: &mut Instance<M>| {
        if let Err(s) = i.require("fmi2DoStep", &[Life::StepComplete]) {
            return s;
        }
        if !(h.is_finite() && h > 0.0) {
            return i.error(&format!("fmi2DoStep: communicationStepSize {h} must be finite and > 0"));
        }
        let tol = 1e-9 * i.time.abs().max(1.0) + 1e-6 * h;
        if !t.is_finite() || (t - i.time).abs() > tol {
            return i.error(&format!("fmi2DoStep: currentCommunicationPoint {t} is not the current time {} of this instance", i.time));
        }
        i.outputs_verified = false;
        if let Err(e) = i.model.do_step(t, h) {
            i.life = Life::StepFailed;
            return i.error(&format!("fmi2DoStep at t = {t}: {e}"));
        }
        // never pass a non-finite output on
        if let Some(r) = i.model.first_non_finite_output() {
            i.life = Life::StepFailed;
            let x = i.model.get_real(r);
            return i.error(&format!("fmi2DoStep at t = {t}: output '{}' became {x}; restore a state or reset", i.var_name(r)));
        }
        i.time = t + h;
        i.outputs_verified = true;
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2DoStep", body) }
}
