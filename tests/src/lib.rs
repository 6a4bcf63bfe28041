//! Helpers for the end-to-end tests: building FMUs into temporary directories, unpacking them,
//! and calling their C ABI directly (`unsafe` here is test code exercising the FFI boundary).
#![allow(clippy::missing_safety_doc)]
pub use fmi_sys::fmi2 as sys;
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

pub mod fuzz;

static LOG: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        LOG.lock().unwrap().push((r.target().to_string(), r.args().to_string()));
    }
    fn flush(&self) {}
}

/// Route FMU log messages (through fmi-sys's C logger trampoline) into a buffer.
pub fn init_log() {
    let _ = log::set_logger(&Capture);
    log::set_max_level(log::LevelFilter::Trace);
}

/// Messages logged by an instance name.
pub fn messages(instance: &str) -> Vec<String> {
    LOG.lock().unwrap().iter().filter(|(t, _)| t == instance).map(|(_, m)| m.clone()).collect()
}

/// The 59.4 m beam bridge FMU and a train FMU (catalogue name, model) built into `dir`.
pub fn build(dir: &Path, train: &str, model: &str, channels: usize) -> (PathBuf, PathBuf) {
    let b = dir.join("bridge.fmu");
    let t = dir.join(format!("{}_{}.fmu", train.replace('-', "_"), model.replace('-', "_")));
    vbi_pack::bridge_fmu(&b, &vbi_fe::reference::pontelagoscuro().modal().unwrap(), "pontelagoscuro_2d", channels, 1e-3).unwrap();
    let tr = vbi_pack::train_by_name_or_file(train).unwrap();
    vbi_pack::vehicle_fmu(&t, &tr, &format!("{}_{}", train.replace('-', "_"), model.replace('-', "_")), model.parse().unwrap(), 1.0, 1e-3)
        .unwrap();
    (b, t)
}

/// Unpack an FMU; returns the directory.
pub fn unzip(fmu: &Path, dir: &Path) -> PathBuf {
    let f = std::fs::File::open(fmu).unwrap();
    let mut z = zip::ZipArchive::new(f).unwrap();
    z.extract(dir).unwrap();
    dir.to_path_buf()
}

/// An unpacked FMU with its binding.
pub struct Raw {
    /// Loaded library.
    pub b: sys::Fmi2Binding,
    /// GUID from modelDescription.xml.
    pub guid: CString,
    /// Resource URI.
    pub res: CString,
    /// Unpacked directory.
    pub dir: PathBuf,
}

impl Raw {
    /// Unpack and load.
    pub fn open(fmu: &Path, dir: &Path) -> Raw {
        unzip(fmu, dir);
        let md = std::fs::read_to_string(dir.join("modelDescription.xml")).unwrap();
        let g = md.split("guid=\"").nth(1).unwrap().split('"').next().unwrap().to_string();
        let id = md.split("modelIdentifier=\"").nth(1).unwrap().split('"').next().unwrap().to_string();
        let so = dir.join("binaries/linux64").join(format!("{id}.so"));
        let b = unsafe { sys::Fmi2Binding::new(&so) }.unwrap();
        let res = url::Url::from_file_path(dir.join("resources")).unwrap().to_string();
        Raw { b, guid: CString::new(g).unwrap(), res: CString::new(res).unwrap(), dir: dir.to_path_buf() }
    }

    /// Callback struct with the C logger trampoline.
    pub fn callbacks() -> sys::fmi2CallbackFunctions {
        sys::fmi2CallbackFunctions {
            logger: Some(sys::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        }
    }

    /// Instantiate with a name (NULL on failure).
    pub fn instantiate(&self, name: &str, cb: &sys::fmi2CallbackFunctions) -> sys::fmi2Component {
        let n = CString::new(name).unwrap();
        unsafe { self.b.fmi2Instantiate(n.as_ptr(), sys::fmi2Type_fmi2CoSimulation, self.guid.as_ptr(), self.res.as_ptr(), cb, 0, 1) }
    }

    /// Instantiate and initialise at t = 0.
    pub fn ready(&self, name: &str, cb: &sys::fmi2CallbackFunctions) -> sys::fmi2Component {
        let c = self.instantiate(name, cb);
        assert!(!c.is_null(), "instantiate {name}");
        unsafe {
            assert_eq!(self.b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(self.b.fmi2EnterInitializationMode(c), 0);
            assert_eq!(self.b.fmi2ExitInitializationMode(c), 0);
        }
        c
    }

    /// Value reference of a variable name (from modelDescription.xml).
    pub fn vr(&self, name: &str) -> u32 {
        let md = std::fs::read_to_string(self.dir.join("modelDescription.xml")).unwrap();
        let key = format!("name=\"{name}\" valueReference=\"");
        md.split(&key).nth(1).unwrap_or_else(|| panic!("no variable {name}")).split('"').next().unwrap().parse().unwrap()
    }
}

/// The `vbi` binary of this build (next to the test executable's directory).
pub fn vbi_exe() -> PathBuf {
    static EXE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    EXE.get_or_init(|| {
        let exe = std::env::current_exe().unwrap();
        let dir = exe.parent().unwrap();
        let Some(p) = [dir, dir.parent().unwrap()].iter().map(|d| d.join("vbi")).find(|p| p.is_file()) else {
            panic!("vbi binary not found near {}; run cargo build first", exe.display());
        };
        // cargo does not rebuild the binary for these tests: refuse one built from other sources
        let out = std::process::Command::new(&p).arg("source-id").output().unwrap();
        let id = String::from_utf8_lossy(&out.stdout).trim().to_string();
        assert_eq!(
            id,
            env!("VBI_SOURCE_ID"),
            "{} was built from other sources than these tests: a stale build; run cargo build --release (or cargo build) first",
            p.display()
        );
        p
    })
    .clone()
}
