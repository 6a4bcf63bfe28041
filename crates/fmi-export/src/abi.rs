//! The generic implementations behind the exported `fmi2*` symbols.
//!
//! Each function: (1) checks its pointers, (2) runs the body inside `catch_unwind`, (3) maps the
//! outcome to an `fmi2Status`, logging every error through the importer's logger.
//!
//! ## Life cycle ([`Life`])
//! ```text
//! Instantiated ──EnterInit──▶ Initialization ──ExitInit──▶ StepComplete ◀─┐ DoStep ok
//!      ▲                                                     │ DoStep fails ─▶ StepFailed
//!      └──────────────────── Reset (from any state) ─────────┴─ Terminate ─▶ Terminated
//! ```
//! `Error` is entered after a panic (reported as fmi2Error): SetFMUstate, Reset and FreeInstance remain legal.
//! SetReal: parameters in Instantiated/Initialization; inputs in Instantiated/Initialization/
//! StepComplete. GetReal: Initialization, StepComplete, StepFailed, Terminated. DoStep: StepComplete.
//! Get/SetFMUstate: any state but Error; a snapshot carries the life-cycle state and the time.
//!
//! # Safety
//! Every `unsafe fn` here must be called with the arguments the FMI 2.0 standard prescribes for the
//! function of the same name: `c` a component returned by `instantiate` of the same model type and
//! not yet freed (NULL is detected), arrays valid for the given lengths (NULL is detected), C
//! strings NUL-terminated.
#![allow(clippy::missing_safety_doc)]
use crate::description::{fnv64, Causality};
use crate::state::{StateReader, StateWriter};
use crate::sys::*;
use crate::Model;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

const INSTANCE_MAGIC: u64 = 0x5642_4946_4d55_494e; // "VBIFMUIN"
const SNAPSHOT_MAGIC: u64 = 0x5642_4946_4d55_5354; // "VBIFMUST"
/// Version of the serialized layout (see [`crate::state`]).
pub const STATE_LAYOUT_VERSION: u32 = 1;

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
    /// After an internal error: only Reset and FreeInstance are legal.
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

struct Instance<M: Model> {
    magic: u64,
    name: CString,
    guid_hash: u64,
    callbacks: fmi2CallbackFunctions,
    logging_on: bool,
    life: Life,
    start_time: f64,
    time: f64,
    /// Causality per value reference (index = vr), for O(1) argument checks.
    kinds: Vec<Option<Causality>>,
    /// Every output was checked finite since the last call that can change outputs (a successful
    /// DoStep or ExitInitializationMode); GetReal then need not scan what it returns.
    outputs_verified: bool,
    /// For each vr: the end (exclusive) of the run of consecutive value references of its causality.
    run_end: Vec<u32>,
    /// Runs of the last GetReal and SetReal value-reference lists (a master repeats its lists).
    get_runs: RunCache,
    set_runs: RunCache,
    model: M,
}

/// A run of consecutive value references of one causality in a Get/SetReal call: position in the
/// call's arrays, first value reference, length.
#[derive(Debug, Clone, Copy)]
struct Run {
    at: usize,
    first: u32,
    len: usize,
}

/// Split `vrs` into maximal runs of consecutive value references of one causality (an unknown
/// value reference is a run of its own).
fn split_runs(vrs: &[u32], run_end: &[u32], out: &mut Vec<Run>) {
    out.clear();
    let mut at = 0;
    while at < vrs.len() {
        let first = vrs[at];
        let end = run_end.get(first as usize).copied().unwrap_or(first.saturating_add(1));
        let lim = ((end - first) as usize).min(vrs.len() - at);
        let seg = &vrs[at..at + lim];
        let next = |j: usize| first.wrapping_add(j as u32);
        let mut len = 1;
        // eight at a time (vectorises), then one by one
        while len + 8 <= lim && (0..8).fold(true, |ok, j| ok & (seg[len + j] == next(len + j))) {
            len += 8;
        }
        while len < lim && seg[len] == next(len) {
            len += 1;
        }
        out.push(Run { at, first, len });
        at += len;
    }
}

/// The runs of one value-reference list, kept while the importer passes the same list again.
#[derive(Debug, Default)]
struct RunCache {
    vrs: Vec<u32>,
    runs: Vec<Run>,
}

impl RunCache {
    fn update(&mut self, vrs: &[u32], run_end: &[u32]) {
        if self.vrs[..] != *vrs {
            split_runs(vrs, run_end, &mut self.runs);
            self.vrs.clear();
            self.vrs.extend_from_slice(vrs);
        }
    }
}

struct Snapshot {
    magic: u64,
    guid_hash: u64,
    life: Life,
    time: f64,
    start_time: f64,
    payload: Vec<u8>,
}

impl<M: Model> Instance<M> {
    fn log(&self, status: fmi2Status, category: &str, msg: &str) {
        if status == OK && !self.logging_on {
            return;
        }
        if let Some(logger) = self.callbacks.logger {
            let cat = CString::new(category).unwrap_or_default();
            let text = CString::new(msg.replace('\0', " ")).unwrap_or_default();
            let fmt = c"%s";
            // SAFETY: the logger is the importer's callback; every string is NUL-terminated and
            // the message goes through a fixed "%s" format.
            unsafe { logger(self.callbacks.componentEnvironment, self.name.as_ptr(), status, cat.as_ptr(), fmt.as_ptr(), text.as_ptr()) };
        }
    }
    fn error(&self, msg: &str) -> fmi2Status {
        self.log(ERROR, "logStatusError", msg);
        ERROR
    }
    fn require(&self, call: &str, allowed: &[Life]) -> Result<(), fmi2Status> {
        if allowed.contains(&self.life) {
            Ok(())
        } else {
            Err(self.error(&format!("{call} is not allowed in state {:?} (allowed: {:?})", self.life, allowed)))
        }
    }
}

/// Run `f` on the instance behind `c`, catching panics.
unsafe fn with<M: Model>(c: fmi2Component, call: &str, f: impl FnOnce(&mut Instance<M>) -> fmi2Status) -> fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    let inst = c as *mut Instance<M>;
    // SAFETY: caller contract; the magic guards against a foreign pointer of another type.
    let inst = unsafe { &mut *inst };
    if inst.magic != INSTANCE_MAGIC {
        return ERROR;
    }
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

unsafe fn cstr<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: caller contract (NUL-terminated).
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// `fmi2GetTypesPlatform`.
pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// Resource location (URI or path) to a directory.
pub fn resource_path(loc: &str) -> Option<std::path::PathBuf> {
    if loc.is_empty() {
        return None;
    }
    if loc.starts_with("file:") {
        if let Ok(u) = url::Url::parse(loc) {
            if let Ok(p) = u.to_file_path() {
                return Some(p);
            }
        }
        // file:/path or malformed: strip the scheme and decode
        let rest = loc.trim_start_matches("file:");
        let rest = if let Some(r) = rest.strip_prefix("//localhost") { r } else { rest.trim_start_matches("//") };
        let rest = if rest.starts_with('/') { rest.to_string() } else { format!("/{rest}") };
        let decoded = percent_encoding::percent_decode_str(&rest).decode_utf8_lossy().into_owned();
        return Some(std::path::PathBuf::from(decoded));
    }
    Some(std::path::PathBuf::from(loc))
}

/// `fmi2Instantiate`.
pub unsafe fn instantiate<M: Model>(
    name: fmi2String,
    kind: fmi2Type,
    guid: fmi2String,
    res: fmi2String,
    f: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        if f.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null pointer to the importer's callback struct (copied, so it need not outlive us).
        let callbacks = unsafe { *f };
        // SAFETY: caller contract.
        let name_s = unsafe { cstr(name) }.unwrap_or("").to_string();
        let cname = CString::new(name_s.clone()).unwrap_or_default();
        let log = |msg: &str| {
            if let Some(logger) = callbacks.logger {
                let text = CString::new(msg.replace('\0', " ")).unwrap_or_default();
                // SAFETY: importer's callback, fixed "%s" format, NUL-terminated strings.
                unsafe {
                    logger(callbacks.componentEnvironment, cname.as_ptr(), ERROR, c"logStatusError".as_ptr(), c"%s".as_ptr(), text.as_ptr())
                };
            }
        };
        if name.is_null() || name_s.is_empty() {
            log("fmi2Instantiate: instanceName is NULL or empty");
            return std::ptr::null_mut();
        }
        if kind != fmi2Type_fmi2CoSimulation {
            log(&format!("fmi2Instantiate: only Co-Simulation is supported (fmuType = {kind})"));
            return std::ptr::null_mut();
        }
        // SAFETY: caller contract.
        let res_s = unsafe { cstr(res) }.unwrap_or("");
        let path = resource_path(res_s);
        let model = match M::instantiate(path.as_deref()) {
            Ok(m) => m,
            Err(e) => {
                log(&format!("fmi2Instantiate: cannot load the model from resources '{res_s}': {e}"));
                return std::ptr::null_mut();
            }
        };
        let expected = model.description().guid();
        // SAFETY: caller contract.
        let given = unsafe { cstr(guid) }.unwrap_or("");
        if given != expected {
            log(&format!(
                "fmi2Instantiate: GUID mismatch: the importer passed '{given}', this binary with these resources has '{expected}'"
            ));
            return std::ptr::null_mut();
        }
        let nv = model.description().variables.iter().map(|v| v.vr as usize + 1).max().unwrap_or(0);
        let mut kinds = vec![None; nv];
        for v in &model.description().variables {
            kinds[v.vr as usize] = Some(v.causality);
        }
        let mut run_end = vec![0u32; nv];
        for r in (0..nv).rev() {
            run_end[r] = if r + 1 < nv && kinds[r].is_some() && kinds[r + 1] == kinds[r] { run_end[r + 1] } else { r as u32 + 1 };
        }
        let inst = Box::new(Instance {
            kinds,
            outputs_verified: false,
            run_end,
            get_runs: RunCache::default(),
            set_runs: RunCache::default(),
            magic: INSTANCE_MAGIC,
            name: cname.clone(),
            guid_hash: fnv64(expected.as_bytes(), 0xcbf2_9ce4_8422_2325),
            callbacks,
            logging_on: logging_on != 0,
            life: Life::Instantiated,
            start_time: 0.0,
            time: 0.0,
            model,
        });
        inst.log(OK, "logInfo", "instantiated");
        Box::into_raw(inst) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let p = c as *mut Instance<M>;
        // SAFETY: caller contract; magic checked before taking ownership back.
        if unsafe { (*p).magic } == INSTANCE_MAGIC {
            unsafe { (*p).magic = 0 };
            drop(unsafe { Box::from_raw(p) });
        }
    }));
}

/// `fmi2SetDebugLogging`.
pub unsafe fn set_debug_logging<M: Model>(c: fmi2Component, on: fmi2Boolean, n: usize, cat: *const fmi2String) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetDebugLogging", |i| {
            if n > 0 && cat.is_null() {
                return i.error("fmi2SetDebugLogging: categories pointer is NULL");
            }
            for k in 0..n {
                let s = cstr(*cat.add(k)).unwrap_or("");
                if !crate::description::LOG_CATEGORIES.iter().any(|(c, _)| *c == s) {
                    return i.error(&format!("fmi2SetDebugLogging: unknown log category '{s}'"));
                }
            }
            i.logging_on = on != 0;
            OK
        })
    }
}

/// `fmi2SetupExperiment`.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tol_def: fmi2Boolean,
    _tol: f64,
    t0: f64,
    _stop_def: fmi2Boolean,
    _stop: f64,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetupExperiment", |i| {
            if let Err(s) = i.require("fmi2SetupExperiment", &[Life::Instantiated]) {
                return s;
            }
            if !t0.is_finite() {
                return i.error(&format!("fmi2SetupExperiment: startTime {t0} is not finite"));
            }
            i.start_time = t0;
            i.time = t0;
            OK
        })
    }
}

/// `fmi2EnterInitializationMode`.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2EnterInitializationMode", |i| {
            if let Err(s) = i.require("fmi2EnterInitializationMode", &[Life::Instantiated]) {
                return s;
            }
            i.life = Life::Initialization;
            i.model.enter_initialization_mode(i.start_time);
            OK
        })
    }
}

/// `fmi2ExitInitializationMode`.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2ExitInitializationMode", |i| {
            if let Err(s) = i.require("fmi2ExitInitializationMode", &[Life::Initialization]) {
                return s;
            }
            match i.model.exit_initialization_mode(i.start_time) {
                Ok(()) => {
                    if let Some(r) = i.model.first_non_finite_output() {
                        let name = i.model.description().variable(r).map(|v| v.name.clone()).unwrap_or_else(|| format!("vr {r}"));
                        let x = i.model.get_real(r);
                        return i.error(&format!("fmi2ExitInitializationMode: output '{name}' is {x} with these inputs"));
                    }
                    i.life = Life::StepComplete;
                    i.outputs_verified = true;
                    OK
                }
                Err(e) => i.error(&format!("fmi2ExitInitializationMode: {e}")),
            }
        })
    }
}

/// `fmi2Terminate`.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2Terminate", |i| {
            if let Err(s) = i.require("fmi2Terminate", &[Life::StepComplete, Life::StepFailed]) {
                return s;
            }
            i.life = Life::Terminated;
            OK
        })
    }
}

/// `fmi2Reset`.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2Reset", |i| {
            i.model.reset();
            i.outputs_verified = false;
            i.life = Life::Instantiated;
            i.start_time = 0.0;
            i.time = 0.0;
            OK
        })
    }
}

/// `fmi2GetReal`.
pub unsafe fn get_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut f64) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetReal", |i| {
            if let Err(s) = i.require("fmi2GetReal", &[Life::Initialization, Life::StepComplete, Life::StepFailed, Life::Terminated]) {
                return s;
            }
            if n == 0 {
                return OK;
            }
            if vr.is_null() || v.is_null() {
                return i.error("fmi2GetReal: NULL value-reference or value array");
            }
            let vrs = std::slice::from_raw_parts(vr, n);
            let out = std::slice::from_raw_parts_mut(v, n);
            let nvars = i.kinds.len();
            let mut cache = std::mem::take(&mut i.get_runs);
            cache.update(vrs, &i.run_end);
            let runs = &cache.runs;
            let known = |r: u32| i.kinds.get(r as usize).is_some_and(|k| k.is_some());
            if let Some(bad) = runs.iter().find(|run| !known(run.first)) {
                let r = bad.first;
                i.get_runs = cache;
                return i.error(&format!("fmi2GetReal: unknown value reference {r} (this FMU has 0..{})", nvars.saturating_sub(1)));
            }
            for run in runs {
                i.model.get_real_range(run.first, &mut out[run.at..run.at + run.len]);
            }
            i.get_runs = cache;
            // outputs checked after the step need no second scan; otherwise a branch-free scan
            // first, the position only on failure
            if !i.outputs_verified && !all_finite(out) {
                let k = out.iter().position(|x| !x.is_finite()).unwrap_or_default();
                let name = i.model.description().variable(vrs[k]).map(|v| v.name.clone()).unwrap_or_default();
                return i.error(&format!("fmi2GetReal: '{name}' is {} (the last step failed; restore a state or reset)", out[k]));
            }
            OK
        })
    }
}

/// True if no value is NaN or ±Inf. `x − x` is 0 for a finite x and NaN otherwise, and NaN
/// survives any sum: eight independent sums over the slice vectorise, with no early exit.
#[allow(clippy::eq_op)] // x − x on purpose
pub fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 8];
    let mut chunks = v.chunks_exact(8);
    for c in &mut chunks {
        for k in 0..8 {
            acc[k] += c[k] - c[k];
        }
    }
    let mut s = chunks.remainder().iter().fold(0.0, |s, x| s + (x - x));
    for a in acc {
        s += a;
    }
    s == 0.0
}

/// `fmi2SetReal`.
pub unsafe fn set_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const f64) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetReal", |i| {
            if let Err(s) = i.require("fmi2SetReal", &[Life::Instantiated, Life::Initialization, Life::StepComplete]) {
                return s;
            }
            if n == 0 {
                return OK;
            }
            if vr.is_null() || v.is_null() {
                return i.error("fmi2SetReal: NULL value-reference or value array");
            }
            let vrs = std::slice::from_raw_parts(vr, n);
            let vals = std::slice::from_raw_parts(v, n);
            // validate everything first: a rejected call changes nothing
            let after_init = i.life == Life::StepComplete;
            // fast path: runs of finite inputs (what a master sends in every iteration)
            let mut cache = std::mem::take(&mut i.set_runs);
            cache.update(vrs, &i.run_end);
            let runs = &cache.runs;
            let all_inputs = runs
                .iter()
                .all(|run| i.kinds.get(run.first as usize) == Some(&Some(Causality::Input)) && all_finite(&vals[run.at..run.at + run.len]));
            if !all_inputs {
                let ok =
                    |k: Option<Causality>| matches!(k, Some(Causality::Input)) || (matches!(k, Some(Causality::Parameter)) && !after_init);
                for (&r, &x) in vrs.iter().zip(vals) {
                    let kind = i.kinds.get(r as usize).copied().flatten();
                    if x.is_finite() && ok(kind) {
                        continue;
                    }
                    let name = i.model.description().variable(r).map(|v| v.name.clone()).unwrap_or_default();
                    let msg = match kind {
                        None => format!("fmi2SetReal: unknown value reference {r} (this FMU has 0..{})", i.kinds.len().saturating_sub(1)),
                        Some(Causality::Output) => format!("fmi2SetReal: '{name}' (vr {r}) is an output and cannot be set"),
                        Some(Causality::CalculatedParameter) => {
                            format!("fmi2SetReal: '{name}' (vr {r}) is a calculated parameter and cannot be set")
                        }
                        Some(Causality::Parameter) if after_init => {
                            format!("fmi2SetReal: parameter '{name}' is fixed after initialization")
                        }
                        _ => format!("fmi2SetReal: value {x} for '{name}' (vr {r}) is not finite"),
                    };
                    i.set_runs = cache;
                    return i.error(&msg);
                }
                // model-specific checks of parameters, before anything is applied
                for (&r, &x) in vrs.iter().zip(vals) {
                    if matches!(i.kinds[r as usize], Some(Causality::Parameter)) {
                        if let Err(e) = i.model.check_real(r, x) {
                            i.set_runs = cache;
                            return i.error(&format!("fmi2SetReal: {e}"));
                        }
                    }
                }
            }
            i.outputs_verified = false;
            for run in runs {
                if let Err(e) = i.model.set_real_range(run.first, &vals[run.at..run.at + run.len]) {
                    i.set_runs = cache;
                    return i.error(&format!("fmi2SetReal: {e}"));
                }
            }
            i.set_runs = cache;
            OK
        })
    }
}

/// Get/Set Integer/Boolean/String: this layer exposes only real variables.
pub unsafe fn no_variables_of_type<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    n: usize,
    call: &str,
    ty: &str,
) -> fmi2Status {
    unsafe { with::<M>(c, call, |i| if n == 0 { OK } else { i.error(&format!("{call}: this FMU has no {ty} variables")) }) }
}

/// Unsupported optional functions.
pub unsafe fn unsupported<M: Model>(c: fmi2Component, call: &str) -> fmi2Status {
    unsafe { with::<M>(c, call, |i| i.error(&format!("{call} is not supported by this FMU"))) }
}

/// `fmi2DoStep`.
pub unsafe fn do_step<M: Model>(c: fmi2Component, t: f64, h: f64, _no_prior: fmi2Boolean) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2DoStep", |i| {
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
            match i.model.do_step(t, h) {
                Ok(()) => {}
                Err(e) => {
                    i.life = Life::StepFailed;
                    return i.error(&format!("fmi2DoStep at t = {t}: {e}"));
                }
            }
            // never pass a non-finite output on
            if let Some(r) = i.model.first_non_finite_output() {
                i.life = Life::StepFailed;
                let x = i.model.get_real(r);
                let name = i.model.description().variable(r).map(|v| v.name.clone()).unwrap_or_else(|| format!("vr {r}"));
                return i.error(&format!("fmi2DoStep at t = {t}: output '{name}' became {x}; restore a state or reset"));
            }
            i.time = t + h;
            i.outputs_verified = true;
            OK
        })
    }
}

fn snapshot<M: Model>(i: &Instance<M>) -> Snapshot {
    let mut w = StateWriter::default();
    i.model.save_state(&mut w);
    Snapshot { magic: SNAPSHOT_MAGIC, guid_hash: i.guid_hash, life: i.life, time: i.time, start_time: i.start_time, payload: w.buf }
}

/// `fmi2GetFMUstate`: a new snapshot, or overwrite `*s` in place when it is one of ours.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetFMUstate", |i| {
            if i.life == Life::Error {
                return i.error("fmi2GetFMUstate is not allowed in state Error");
            }
            if s.is_null() {
                return i.error("fmi2GetFMUstate: FMUstate pointer is NULL");
            }
            let existing = *s as *mut Snapshot;
            if !existing.is_null() {
                if (*existing).magic != SNAPSHOT_MAGIC {
                    return i.error("fmi2GetFMUstate: *FMUstate is neither NULL nor a state of this FMU");
                }
                // overwrite in place, reusing the payload buffer
                let ex = &mut *existing;
                let mut w = StateWriter { buf: std::mem::take(&mut ex.payload) };
                w.buf.clear();
                i.model.save_state(&mut w);
                ex.payload = w.buf;
                ex.guid_hash = i.guid_hash;
                ex.life = i.life;
                ex.time = i.time;
                ex.start_time = i.start_time;
            } else {
                *s = Box::into_raw(Box::new(snapshot(i))) as fmi2FMUstate;
            }
            OK
        })
    }
}

fn restore<M: Model>(i: &mut Instance<M>, snap: &Snapshot) -> fmi2Status {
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
}

/// `fmi2SetFMUstate`.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetFMUstate", |i| {
            let p = s as *const Snapshot;
            if p.is_null() || (*p).magic != SNAPSHOT_MAGIC {
                return i.error("fmi2SetFMUstate: FMUstate is NULL or not a state of this FMU");
            }
            if (*p).guid_hash != i.guid_hash {
                return i.error("fmi2SetFMUstate: the state belongs to an FMU with another GUID");
            }
            // Model::restore_state validates before it changes anything
            restore(i, &*p)
        })
    }
}

/// `fmi2FreeFMUstate`.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2FreeFMUstate", |i| {
            if s.is_null() {
                return i.error("fmi2FreeFMUstate: FMUstate pointer is NULL");
            }
            let p = *s as *mut Snapshot;
            if p.is_null() {
                return OK;
            }
            if (*p).magic != SNAPSHOT_MAGIC {
                return i.error("fmi2FreeFMUstate: not a state of this FMU");
            }
            (*p).magic = 0;
            drop(Box::from_raw(p));
            *s = std::ptr::null_mut();
            OK
        })
    }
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
    let sum = fnv64(&w.buf, 0xcbf2_9ce4_8422_2325);
    w.u64(sum);
    w.buf
}

/// `fmi2SerializedFMUstateSize`.
pub unsafe fn serialized_size<M: Model>(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializedFMUstateSize", |i| {
            let p = s as *const Snapshot;
            if p.is_null() || (*p).magic != SNAPSHOT_MAGIC || size.is_null() {
                return i.error("fmi2SerializedFMUstateSize: NULL or foreign FMUstate, or NULL size pointer");
            }
            *size = serialized(i.guid_hash, &*p).len();
            OK
        })
    }
}

/// `fmi2SerializeFMUstate`.
pub unsafe fn serialize<M: Model>(c: fmi2Component, s: fmi2FMUstate, b: *mut fmi2Byte, size: usize) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializeFMUstate", |i| {
            let p = s as *const Snapshot;
            if p.is_null() || (*p).magic != SNAPSHOT_MAGIC || b.is_null() {
                return i.error("fmi2SerializeFMUstate: NULL or foreign FMUstate, or NULL buffer");
            }
            let bytes = serialized(i.guid_hash, &*p);
            if size < bytes.len() {
                return i.error(&format!("fmi2SerializeFMUstate: buffer of {size} bytes, {} needed", bytes.len()));
            }
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), b as *mut u8, bytes.len());
            OK
        })
    }
}

/// `fmi2DeSerializeFMUstate`: validates magic, version, GUID, length and checksum, and that the
/// model accepts the payload, before handing out a state.
pub unsafe fn deserialize<M: Model>(c: fmi2Component, b: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2DeSerializeFMUstate", |i| {
            if b.is_null() || s.is_null() {
                return i.error("fmi2DeSerializeFMUstate: NULL buffer or FMUstate pointer");
            }
            let data = std::slice::from_raw_parts(b as *const u8, size);
            let parsed = (|| -> Result<Snapshot, String> {
                if data.len() < 8 + 4 + 8 + 4 + 8 + 8 + 8 + 8 {
                    return Err(format!("{} bytes is too short for a state", data.len()));
                }
                let (body, sum) = data.split_at(data.len() - 8);
                let sum = u64::from_le_bytes(sum.try_into().expect("8 bytes"));
                if fnv64(body, 0xcbf2_9ce4_8422_2325) != sum {
                    return Err("checksum mismatch (corrupt or truncated state)".into());
                }
                let mut r = StateReader::new(body);
                if r.u64()? != SNAPSHOT_MAGIC {
                    return Err("not a serialized state of this FMU (bad magic)".into());
                }
                let ver = r.u32()?;
                if ver != STATE_LAYOUT_VERSION {
                    return Err(format!("state layout version {ver}, this binary reads {STATE_LAYOUT_VERSION}"));
                }
                if r.u64()? != i.guid_hash {
                    return Err("state was serialized by an FMU with another GUID".into());
                }
                let life = Life::from_u32(r.u32()?).ok_or("invalid life-cycle state")?;
                let time = r.f64()?;
                let start_time = r.f64()?;
                let n = r.u64()? as usize;
                let rest = r.rest();
                if rest.len() != n {
                    return Err(format!("payload length {n} but {} bytes follow", rest.len()));
                }
                Ok(Snapshot { magic: SNAPSHOT_MAGIC, guid_hash: i.guid_hash, life, time, start_time, payload: rest.to_vec() })
            })();
            let snap = match parsed {
                Ok(sn) => sn,
                Err(e) => return i.error(&format!("fmi2DeSerializeFMUstate: {e}")),
            };
            // check that the model accepts the payload, on a copy: this instance is not touched
            let mut probe = i.model.clone();
            let mut r = StateReader::new(&snap.payload);
            let check = probe.restore_state(&mut r).and_then(|_| if r.is_done() { Ok(()) } else { Err("trailing bytes".into()) });
            if let Err(e) = check {
                return i.error(&format!("fmi2DeSerializeFMUstate: payload rejected: {e}"));
            }
            *s = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            OK
        })
    }
}

/// `fmi2GetStatus`: DoStepStatus → OK (steps are synchronous).
pub unsafe fn get_status<M: Model>(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetStatus", |i| {
            if v.is_null() {
                return i.error("fmi2GetStatus: NULL value pointer");
            }
            if k == fmi2StatusKind_fmi2DoStepStatus {
                *v = OK;
                OK
            } else {
                i.error(&format!("fmi2GetStatus: status kind {k} is not available"))
            }
        })
    }
}

/// `fmi2GetRealStatus`: LastSuccessfulTime.
pub unsafe fn get_real_status<M: Model>(c: fmi2Component, k: fmi2StatusKind, v: *mut f64) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetRealStatus", |i| {
            if v.is_null() {
                return i.error("fmi2GetRealStatus: NULL value pointer");
            }
            if k == fmi2StatusKind_fmi2LastSuccessfulTime {
                *v = i.time;
                OK
            } else {
                i.error(&format!("fmi2GetRealStatus: status kind {k} is not available"))
            }
        })
    }
}

/// `fmi2GetBooleanStatus`: Terminated → false (the model never asks to stop).
pub unsafe fn get_boolean_status<M: Model>(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetBooleanStatus", |i| {
            if v.is_null() {
                return i.error("fmi2GetBooleanStatus: NULL value pointer");
            }
            if k == fmi2StatusKind_fmi2Terminated {
                *v = 0;
                OK
            } else {
                i.error(&format!("fmi2GetBooleanStatus: status kind {k} is not available"))
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_finds_any_nan_or_inf() {
        for n in [0, 1, 7, 8, 9, 33] {
            let v: Vec<f64> = (0..n).map(|i| (i as f64 - 3.0) * 1e300).collect();
            assert!(all_finite(&v));
            for k in 0..n {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut w = v.clone();
                    w[k] = bad;
                    assert!(!all_finite(&w), "n = {n}, k = {k}, {bad}");
                }
            }
        }
    }

    #[test]
    fn runs_split_at_gaps_and_causality_changes() {
        // causality runs: [0, 3) [3, 10) [10, 20)
        let kinds: Vec<Option<Causality>> = (0..20)
            .map(|r| {
                Some(if r < 3 {
                    Causality::Parameter
                } else if r < 10 {
                    Causality::Input
                } else {
                    Causality::Output
                })
            })
            .collect();
        let mut run_end = vec![0u32; 20];
        for r in (0..20).rev() {
            run_end[r] = if r + 1 < 20 && kinds[r + 1] == kinds[r] { run_end[r + 1] } else { r as u32 + 1 };
        }
        let vrs: Vec<u32> = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 5, 6, 25, 26].to_vec();
        let mut runs = Vec::new();
        split_runs(&vrs, &run_end, &mut runs);
        let got: Vec<(usize, u32, usize)> = runs.iter().map(|r| (r.at, r.first, r.len)).collect();
        assert_eq!(got, vec![(0, 1, 2), (2, 3, 7), (9, 10, 10), (19, 5, 2), (21, 25, 1), (22, 26, 1)]);
    }

    use super::resource_path;
    use std::path::PathBuf;

    #[test]
    fn resource_uris() {
        assert_eq!(resource_path("file:///tmp/a%20b/resources"), Some(PathBuf::from("/tmp/a b/resources")));
        assert_eq!(resource_path("file:/tmp/x/resources"), Some(PathBuf::from("/tmp/x/resources")));
        assert_eq!(resource_path("file://localhost/tmp/x"), Some(PathBuf::from("/tmp/x")));
        assert_eq!(resource_path("/plain/path"), Some(PathBuf::from("/plain/path")));
        assert_eq!(resource_path(""), None);
    }
}
