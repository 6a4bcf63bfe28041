//! The instance behind an `fmi2Component`: creation, destruction, logging.
use super::runs::RunCache;
use super::{cstr, slice, with, Life, ERROR, OK};
use crate::description::{fnv64, Causality, FNV_OFFSET};
use crate::sys::*;
use crate::ExportedModel;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub(crate) const INSTANCE_MAGIC: u64 = 0x5642_4946_4d55_494e; // "VBIFMUIN"

/// One instance: the model and what the layer keeps about it.
pub(crate) struct Instance<M: ExportedModel> {
    pub(crate) magic: u64,
    name: CString,
    pub(crate) guid_hash: u64,
    callbacks: fmi2CallbackFunctions,
    pub(crate) logging_on: bool,
    pub(crate) life: Life,
    pub(crate) start_time: f64,
    pub(crate) time: f64,
    /// Causality per value reference (index = vr), for O(1) argument checks.
    pub(crate) kinds: Vec<Option<Causality>>,
    /// Every output was checked finite since the last call that can change outputs (a successful
    /// DoStep or ExitInitializationMode); GetReal then need not scan what it returns.
    pub(crate) outputs_verified: bool,
    /// For each vr: the end (exclusive) of the run of consecutive value references of its causality.
    pub(crate) run_end: Vec<u32>,
    /// Runs of the last GetReal and SetReal value-reference lists (a master repeats its lists).
    pub(crate) get_runs: RunCache,
    pub(crate) set_runs: RunCache,
    pub(crate) model: M,
}

/// Send a message through the importer's logger with a fixed `"%s"` format.
fn log_to(callbacks: &fmi2CallbackFunctions, name: &CString, status: fmi2Status, category: &str, msg: &str) {
    if let Some(logger) = callbacks.logger {
        let cat = CString::new(category).unwrap_or_default();
        let text = CString::new(msg.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the logger is the importer's callback; every string is NUL-terminated and the
        // message goes through a fixed "%s" format.
        unsafe { logger(callbacks.componentEnvironment, name.as_ptr(), status, cat.as_ptr(), c"%s".as_ptr(), text.as_ptr()) };
    }
}

impl<M: ExportedModel> Instance<M> {
    pub(crate) fn log(&self, status: fmi2Status, category: &str, msg: &str) {
        if status == OK && !self.logging_on {
            return;
        }
        log_to(&self.callbacks, &self.name, status, category, msg);
    }
    pub(crate) fn error(&self, msg: &str) -> fmi2Status {
        self.log(ERROR, "logStatusError", msg);
        ERROR
    }
    pub(crate) fn require(&self, call: &str, allowed: &[Life]) -> Result<(), fmi2Status> {
        if allowed.contains(&self.life) {
            Ok(())
        } else {
            Err(self.error(&format!("{call} is not allowed in state {:?} (allowed: {:?})", self.life, allowed)))
        }
    }
    /// The name of a variable for messages.
    pub(crate) fn var_name(&self, vr: u32) -> String {
        self.model.description().variable(vr).map(|v| v.name.clone()).unwrap_or_else(|| format!("vr {vr}"))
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

/// What `fmi2Instantiate` was given, as safe values.
struct InstantiateArgs<'a> {
    name: Option<&'a str>,
    kind: fmi2Type,
    guid: &'a str,
    resources: &'a str,
    callbacks: fmi2CallbackFunctions,
    logging_on: bool,
}

/// `fmi2Instantiate`.
pub unsafe fn instantiate<M: ExportedModel>(
    name: fmi2String,
    kind: fmi2Type,
    guid: fmi2String,
    res: fmi2String,
    f: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if f.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: FMI contract — a valid callback struct (copied, so it need not outlive us) and
    // NUL-terminated strings (NULL detected).
    let args = unsafe {
        InstantiateArgs {
            name: cstr(name).filter(|s| !s.is_empty()),
            kind,
            guid: cstr(guid).unwrap_or(""),
            resources: cstr(res).unwrap_or(""),
            callbacks: *f,
            logging_on: logging_on != 0,
        }
    };
    catch_unwind(AssertUnwindSafe(|| new_instance::<M>(&args))).unwrap_or(std::ptr::null_mut())
}

fn new_instance<M: ExportedModel>(a: &InstantiateArgs) -> fmi2Component {
    let cname = CString::new(a.name.unwrap_or("")).unwrap_or_default();
    let log = |msg: &str| log_to(&a.callbacks, &cname, ERROR, "logStatusError", msg);
    let Some(_) = a.name else {
        log("fmi2Instantiate: instanceName is NULL or empty");
        return std::ptr::null_mut();
    };
    if a.kind != fmi2Type_fmi2CoSimulation {
        log(&format!("fmi2Instantiate: only Co-Simulation is supported (fmuType = {})", a.kind));
        return std::ptr::null_mut();
    }
    let path = resource_path(a.resources);
    let model = match M::instantiate(path.as_deref()) {
        Ok(m) => m,
        Err(e) => {
            log(&format!("fmi2Instantiate: cannot load the model from resources '{}': {e}", a.resources));
            return std::ptr::null_mut();
        }
    };
    let expected = model.description().guid();
    if a.guid != expected {
        log(&format!(
            "fmi2Instantiate: GUID mismatch: the importer passed '{}', this binary with these resources has '{expected}'",
            a.guid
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
        guid_hash: fnv64(expected.as_bytes(), FNV_OFFSET),
        callbacks: a.callbacks,
        logging_on: a.logging_on,
        life: Life::Instantiated,
        start_time: 0.0,
        time: 0.0,
        model,
    });
    inst.log(OK, "logInfo", "instantiated");
    Box::into_raw(inst) as fmi2Component
}

/// `fmi2FreeInstance`.
pub unsafe fn free_instance<M: ExportedModel>(c: fmi2Component) {
    // SAFETY: FMI contract (a live instance of ours, or NULL/foreign: detected).
    let Some(inst) = (unsafe { super::instance_mut::<M>(c) }) else {
        return;
    };
    inst.magic = 0;
    // SAFETY: the pointer came from Box::into_raw in `new_instance` and is freed once (the magic
    // is cleared first, so a second free is detected).
    let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut Instance<M>) })));
}

/// `fmi2SetDebugLogging`.
pub unsafe fn set_debug_logging<M: ExportedModel>(c: fmi2Component, on: fmi2Boolean, n: usize, cat: *const fmi2String) -> fmi2Status {
    // SAFETY: FMI contract: `cat` holds n pointers to NUL-terminated strings (NULL detected).
    let cats: Option<Vec<String>> = unsafe { slice(cat, n) }.map(|ptrs| {
        // SAFETY: as above, each pointer is NULL or a NUL-terminated string.
        ptrs.iter().map(|&p| unsafe { cstr(p) }.unwrap_or("").to_string()).collect()
    });
    let body = |i: &mut Instance<M>| {
        let Some(cats) = cats else {
            return i.error("fmi2SetDebugLogging: categories pointer is NULL");
        };
        if let Some(s) = cats.iter().find(|s| !crate::description::LOG_CATEGORIES.iter().any(|(c, _)| c == s)) {
            return i.error(&format!("fmi2SetDebugLogging: unknown log category '{s}'"));
        }
        i.logging_on = on != 0;
        OK
    };
    // SAFETY: FMI contract for `c` (the body is safe code).
    unsafe { with::<M>(c, "fmi2SetDebugLogging", body) }
}

#[cfg(test)]
mod tests {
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
