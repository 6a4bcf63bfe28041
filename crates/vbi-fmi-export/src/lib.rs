//! # vbi-fmi-export: a Rust co-simulation model behind the complete FMI 2.0 C ABI
//!
//! This crate knows nothing about beams or trains. A model implements [`ExportedModel`] (parameters,
//! inputs, outputs as real variables described by a [`ModelDescription`]; `do_step`; state save
//! and restore); [`export_fmi2!`] then emits all 44 `fmi2*` symbols of a cdylib, each forwarding
//! to a generic function in [`abi`]. All `unsafe` code of the project lives in this crate.
//!
//! What the layer guarantees, so that models need not:
//! * **No panic crosses the FFI boundary**: every entry point runs inside `catch_unwind`; a panic
//!   becomes `fmi2Error` with a log message; the instance enters `Life::Error`, from which only
//!   fmi2SetFMUstate, fmi2Reset and fmi2FreeInstance are accepted.
//! * **Life cycle** as a state machine ([`abi::Life`]): calls illegal in the current state are
//!   rejected with `fmi2Error` and a message naming the call and the state.
//! * **Arguments are checked**: NULL pointers, unknown value references, setting an output or
//!   setting a parameter after initialization, NaN/Inf inputs, a step size ≤ 0 or a communication
//!   point that is not the current time (compared with a tolerance, step sizes drift).
//! * **Outputs are checked** after every step: a non-finite output fails the step (`fmi2Error`),
//!   it is never passed on.
//! * **GUID** checked at instantiation against the one generated from the same description that
//!   produced `modelDescription.xml` ([`description`]).
//! * **Resource location** parsed as a `file:` URI (`file:///…`, `file:/…`, percent-encoded), a
//!   plain path accepted; NULL or empty gives the model `None`.
//! * **FMU states** (`fmi2Get/Set/FreeFMUstate`, `(De)SerializeFMUstate`) are complete snapshots
//!   with a versioned, checksummed byte layout ([`state`]).
//! * **Logging** goes through the importer's callback with a fixed `"%s"` format.
//! * No mutable statics: every instance owns its data; instances of one FMU may run on different
//!   threads.
#![deny(missing_docs)]
// index loops mirror the equations in the docs
#![allow(clippy::needless_range_loop)]

pub mod abi;
pub mod description;
pub mod package;
pub mod state;

pub use description::{Causality, ModelDescription, RealVariable};
pub use state::{StateError, StateReader, StateWriter};

/// Re-export of the FMI 2 C types (bindgen from the official headers).
pub use fmi_sys::fmi2 as sys;

/// A co-simulation model.
///
/// The export layer calls these only in legal states and with validated arguments: `vr` exists
/// and has the causality the call allows, values are finite, `h > 0`, `t` is the current time.
pub trait ExportedModel: Sized + Clone + 'static {
    /// The model identifier: name of the shared library in `binaries/linux64/`.
    const MODEL_IDENTIFIER: &'static str;

    /// The model's error type: what `instantiate`, the setters, the steps and `restore_state` report
    /// (the layer logs it through the importer's logger and returns `fmi2Error`).
    type Error: std::error::Error + From<StateError> + 'static;

    /// Build the model from its resources directory (`None` if the importer gave none).
    fn instantiate(resources: Option<&std::path::Path>) -> Result<Self, Self::Error>;

    /// The description of this instance (built from its resources, so it can depend on them).
    fn description(&self) -> &ModelDescription;

    /// Model-specific check of a **parameter** value before any value of the same `fmi2SetReal`
    /// call is applied (so that a rejected call changes nothing). The layer has already checked
    /// causality and finiteness; inputs need only be finite.
    fn check_real(&self, _vr: u32, _value: f64) -> Result<(), Self::Error> {
        Ok(())
    }

    /// Set the (validated, already `check_real`ed) parameters or inputs with the consecutive value
    /// references `first, first + 1, …`, all of one causality. The export layer splits every
    /// `fmi2SetReal` into such runs, so a model that stores its variables in an array by value
    /// reference copies a slice. If one value is rejected, earlier runs of the same call may already
    /// be applied: model-level rejections belong in `check_real`.
    fn set_real_range(&mut self, first: u32, values: &[f64]) -> Result<(), Self::Error>;

    /// Get the values of the consecutive (known) value references `first, first + 1, …`.
    fn get_real_range(&mut self, first: u32, out: &mut [f64]);

    /// Set one parameter or input: a run of one.
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), Self::Error> {
        self.set_real_range(vr, &[value])
    }

    /// Get any variable: a run of one.
    fn get_real(&mut self, vr: u32) -> f64 {
        let mut v = [0.0];
        self.get_real_range(vr, &mut v);
        v[0]
    }

    /// Called when initialization mode is entered (outputs read in initialization mode are the
    /// values at `start_time`).
    fn enter_initialization_mode(&mut self, _start_time: f64) {}

    /// Called once when initialization mode is left, at `start_time`.
    fn exit_initialization_mode(&mut self, start_time: f64) -> Result<(), Self::Error>;

    /// Advance from `t` to `t + h`. Inputs set before the call are the values at `t + h`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), Self::Error>;

    /// The value reference of an output that is not finite, if any (checked after every step).
    /// The default reads every output with `get_real`; models with an output array override it.
    fn first_non_finite_output(&mut self) -> Option<u32> {
        let outs: Vec<u32> = self.description().variables.iter().filter(|v| v.causality == Causality::Output).map(|v| v.vr).collect();
        outs.into_iter().find(|&vr| !self.get_real(vr).is_finite())
    }

    /// Write the complete state (everything `do_step` depends on).
    fn save_state(&self, w: &mut StateWriter);

    /// Restore a state written by `save_state` of an instance with the same description.
    /// Must validate the whole payload before changing anything: on `Err` the instance is unchanged.
    fn restore_state(&mut self, r: &mut StateReader) -> Result<(), Self::Error>;

    /// Return to the just-instantiated state (parameters and inputs back to their start values).
    fn reset(&mut self);
}

/// Emit the 44 `fmi2*` C symbols for an [`ExportedModel`] type. Use once in a cdylib crate:
/// `vbi_fmi_export::export_fmi2!(my_crate::MyModel);`
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        mod __fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use ::std::os::raw::c_char;
            use $crate::abi;
            use $crate::sys::*;
            type M = $model;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                abi::types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                abi::version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cat: *const fmi2String,
            ) -> fmi2Status {
                unsafe { abi::set_debug_logging::<M>(c, on, n, cat) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                kind: fmi2Type,
                guid: fmi2String,
                res: fmi2String,
                f: *const fmi2CallbackFunctions,
                vis: fmi2Boolean,
                log: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { abi::instantiate::<M>(name, kind, guid, res, f, vis, log) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { abi::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tol_def: fmi2Boolean,
                tol: fmi2Real,
                t0: fmi2Real,
                stop_def: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::setup_experiment::<M>(c, tol_def, tol, t0, stop_def, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::enter_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::exit_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { abi::terminate::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { abi::reset::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                _v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::no_variables_of_type::<M>(c, vr, n, "fmi2GetInteger", "Integer") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                _v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::no_variables_of_type::<M>(c, vr, n, "fmi2GetBoolean", "Boolean") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                _v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { abi::no_variables_of_type::<M>(c, vr, n, "fmi2GetString", "String") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::set_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                _v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::no_variables_of_type::<M>(c, vr, n, "fmi2SetInteger", "Integer") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                _v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::no_variables_of_type::<M>(c, vr, n, "fmi2SetBoolean", "Boolean") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                _v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { abi::no_variables_of_type::<M>(c, vr, n, "fmi2SetString", "String") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { abi::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                unsafe { abi::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { abi::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status {
                unsafe { abi::serialized_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(c: fmi2Component, s: fmi2FMUstate, b: *mut fmi2Byte, size: usize) -> fmi2Status {
                unsafe { abi::serialize::<M>(c, s, b, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { abi::deserialize::<M>(c, b, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _u: *const fmi2ValueReference,
                _nu: usize,
                _z: *const fmi2ValueReference,
                _nz: usize,
                _dv: *const fmi2Real,
                _dz: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2GetDirectionalDerivative") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2EnterEventMode (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, _e: *mut fmi2EventInfo) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2NewDiscreteStates (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2EnterContinuousTimeMode (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                _n: fmi2Boolean,
                _e: *mut fmi2Boolean,
                _t: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2CompletedIntegratorStep (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, _t: fmi2Real) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2SetTime (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, _x: *const fmi2Real, _n: usize) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2SetContinuousStates (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, _x: *mut fmi2Real, _n: usize) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2GetDerivatives (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetEventIndicators(c: fmi2Component, _x: *mut fmi2Real, _n: usize) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2GetEventIndicators (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, _x: *mut fmi2Real, _n: usize) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2GetContinuousStates (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(c: fmi2Component, _x: *mut fmi2Real, _n: usize) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2GetNominalsOfContinuousStates (Model Exchange)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _o: *const fmi2Integer,
                _v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2SetRealInputDerivatives (canInterpolateInputs=false)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _o: *const fmi2Integer,
                _v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder=0)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean) -> fmi2Status {
                unsafe { abi::do_step::<M>(c, t, h, no_prior) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2CancelStep (steps are synchronous)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status {
                unsafe { abi::get_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status {
                unsafe { abi::get_real_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, _k: fmi2StatusKind, _v: *mut fmi2Integer) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2GetIntegerStatus (no integer status is defined)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status {
                unsafe { abi::get_boolean_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, _k: fmi2StatusKind, _v: *mut fmi2String) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, "fmi2GetStringStatus (steps are synchronous)") }
            }
        }
    };
}
