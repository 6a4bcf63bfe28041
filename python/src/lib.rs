//! The native module `vbi._vbi` of the Python package `vbi` (PyO3, abi3 for CPython ≥ 3.9): a thin
//! binding of the library crates — nothing here computes, every function calls vbi-assess,
//! vbi-frame, vbi-fatigue or vbi-fe and converts.
//!
//! * Arrays go out as numpy arrays (copied once from the library's vectors; a passage's time
//!   series are `(n, samples)` arrays), inputs come in as numpy arrays or sequences of floats.
//! * Errors are `vbi.VbiError` with the typed error's fields as attributes: `kind` (the Rust
//!   error's variant, e.g. `File`, `Option`), and where a file is at fault `file`, `line`, `field`
//!   (found on the error's source chain, `vbi_io::fields::FileError`); None otherwise.
//! * The GIL is released while the library works (`Python::detach`), so Python threads and Ray
//!   workers run passages side by side.
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

create_exception!(
    _vbi,
    VbiError,
    PyException,
    "An error of the vbi library: `kind`, and `file`, `line`, `field` where a file is at fault."
);

/// The Python exception of a library error (module docs).
fn err<E: std::error::Error + 'static>(e: E) -> PyErr {
    let kind = format!("{e:?}").split(['(', ' ', '{']).next().unwrap_or("").to_string();
    let mut file: Option<&vbi_io::fields::FileError> = None;
    let mut cur: Option<&(dyn std::error::Error + 'static)> = Some(&e);
    while let (Some(c), None) = (cur, file) {
        file = file_error(c);
        cur = c.source();
    }
    let message = e.to_string();
    let (file, line, field) = match file {
        Some(f) => (Some(f.file.clone()), Some(f.line), Some(f.field.clone())),
        None => (None, None, None),
    };
    Python::attach(|py| {
        let e = VbiError::new_err(message);
        let v = e.value(py);
        let _ = v.setattr("kind", kind);
        let _ = v.setattr("file", file);
        let _ = v.setattr("line", line);
        let _ = v.setattr("field", field);
        e
    })
}

/// The file error an error is or wraps (the crates' `File` variants are transparent: they show
/// the file error's message and have no source of their own, so the chain alone does not reach
/// it).
fn file_error<'e>(e: &'e (dyn std::error::Error + 'static)) -> Option<&'e vbi_io::fields::FileError> {
    use vbi_assess::AssessError as A;
    if let Some(f) = e.downcast_ref::<vbi_io::fields::FileError>() {
        return Some(f);
    }
    if let Some(vbi_frame::FrameError::File(f)) = e.downcast_ref() {
        return Some(f);
    }
    if let Some(vbi_fe::FeError::File(f)) = e.downcast_ref() {
        return Some(f);
    }
    if let Some(vbi_core::CoreError::File(f)) = e.downcast_ref() {
        return Some(f);
    }
    if let Some(vbi_update::UpdateError::File(f)) = e.downcast_ref() {
        return Some(f);
    }
    match e.downcast_ref::<A>()? {
        A::Frame(x) => file_error(x),
        A::Fe(x) => file_error(x),
        A::Core(x) => file_error(x),
        A::Update(x) => file_error(x),
        _ => None,
    }
}

/// A bad argument as a `VbiError` of kind `Argument`.
fn bad(what: String) -> PyErr {
    Python::attach(|py| {
        let e = VbiError::new_err(what);
        let v = e.value(py);
        let _ = v.setattr("kind", "Argument");
        for k in ["file", "line", "field"] {
            let _ = v.setattr(k, py.None());
        }
        e
    })
}

fn array1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

fn array2<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if rows.is_empty() {
        return Ok(PyArray2::zeros(py, [0, 0], false));
    }
    PyArray2::from_vec2(py, rows).map_err(|e| bad(e.to_string()))
}

/// Reconstruct a frame from an evidence set (docs/bridge-3d.md, what `vbi explain --frame
/// --evidence` runs): `frame` with its `vary` lines (default the Pontelagoscuro side span as
/// guessed), `evidence` a `*.evidence` file (default the shipped Pontelagoscuro evidence), staged
/// by BIC or every parameter at once. A dict: `report` (Markdown), `result` (the JSON of the fit,
/// and of the stages when staged), `frame` (the reconstructed `Frame`), `frame_text` (its file,
/// with the fitted values as comments), `converged` (False: where the fit stopped, not a
/// calibration).
#[pyfunction]
#[pyo3(signature = (frame=None, evidence=None, at_once=false))]
fn reconstruct<'py>(py: Python<'py>, frame: Option<&Frame>, evidence: Option<PathBuf>, at_once: bool) -> PyResult<Bound<'py, PyDict>> {
    let base = frame.map_or_else(vbi_frame::model::pontelagoscuro, |f| f.spec.clone());
    let ev = match evidence {
        Some(p) => vbi_update::evidence::Evidence::from_file(&p).map_err(err)?,
        None => vbi_update::evidence::pontelagoscuro(),
    };
    let out = py.detach(move || vbi_update::reconstruct::run(&base, &ev, at_once, "vbi.reconstruct")).map_err(err)?;
    let spec = vbi_frame::FrameSpec::parse(&out.frame_text, "reconstructed.frame").map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("report", &out.markdown)?;
    d.set_item("result", py.import("json")?.call_method1("loads", (&out.json,))?)?;
    d.set_item("frame", Bound::new(py, Frame { spec })?)?;
    d.set_item("frame_text", &out.frame_text)?;
    d.set_item("converged", matches!(out.result.convergence, vbi_update::reconstruct::Convergence::Converged { .. }))?;
    Ok(d)
}

/// A frame model (`vbi-frame,1` file or text; docs/bridge-3d.md).
#[pyclass(module = "vbi._vbi", frozen)]
struct Frame {
    spec: vbi_frame::FrameSpec,
}

#[pymethods]
impl Frame {
    /// A frame from a file (`path`) or from its text (`text`, named `name` in messages); with
    /// neither, the Pontelagoscuro span reconstructed from all the evidence (the default model).
    #[new]
    #[pyo3(signature = (path=None, text=None, name="<text>"))]
    fn new(path: Option<PathBuf>, text: Option<&str>, name: &str) -> PyResult<Self> {
        let spec = match (path, text) {
            (Some(p), None) => vbi_frame::FrameSpec::load(&p).map_err(err)?,
            (None, Some(t)) => vbi_frame::FrameSpec::parse(t, name).map_err(err)?,
            (None, None) => vbi_frame::model::pontelagoscuro_reconstructed(),
            (Some(_), Some(_)) => return Err(bad("Frame: give a path or a text, not both".into())),
        };
        Ok(Self { spec })
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.spec.name.clone()
    }

    /// The frame's text (`vbi-frame,1`; what a cluster ships to its workers).
    fn text(&self) -> String {
        self.spec.to_text()
    }

    /// The names of the frame's bounds (`bound` lines).
    fn bounds(&self) -> Vec<String> {
        self.spec.bounds.iter().map(|b| b.name.clone()).collect()
    }

    /// Total mass in service (kg).
    #[getter]
    fn mass_kg(&self) -> f64 {
        self.spec.total_mass()
    }

    /// The check points' names and members (the assessment's points).
    fn check_points(&self) -> PyResult<Vec<(String, String)>> {
        let f = vbi_frame::Frame::new(self.spec.clone()).map_err(err)?;
        Ok(f.check_points().into_iter().map(|p| (p.name, p.check)).collect())
    }

    /// The lowest `n` modes, or every mode below `below_hz` (at most `max`): a dict of
    /// `frequency_hz` (n,) and `shapes` (free DOFs, n), mass-normalised.
    #[pyo3(signature = (n=None, below_hz=None, max=400))]
    fn modes<'py>(&self, py: Python<'py>, n: Option<usize>, below_hz: Option<f64>, max: usize) -> PyResult<Bound<'py, PyDict>> {
        let spec = self.spec.clone();
        let md = py
            .detach(move || -> Result<vbi_frame::Modes, vbi_frame::FrameError> {
                let f = vbi_frame::Frame::new(spec)?;
                match (n, below_hz) {
                    (Some(n), None) => f.modes(n),
                    (None, Some(hz)) => f.modes_below(hz, max),
                    _ => f.modes(10),
                }
            })
            .map_err(err)?;
        if n.is_some() && below_hz.is_some() {
            return Err(bad("modes: give n or below_hz, not both".into()));
        }
        let d = PyDict::new(py);
        d.set_item("frequency_hz", array1(py, md.frequencies_hz()))?;
        let m = &md.shapes;
        let rows: Vec<Vec<f64>> = (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect();
        d.set_item("shapes", array2(py, &rows)?)?;
        Ok(d)
    }
}

/// The 2D beam of a spec given as a dict (`span`, `ei`, `mass_per_length`, `elements`, `modes`,
/// supports and damping as in a scenario's `[beam]`, docs/scenario.md): its modal model's
/// frequencies (Hz).
#[pyfunction]
fn beam_frequencies<'py>(py: Python<'py>, spec_json: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let spec: vbi_fe::spec::BeamSpec = serde_json::from_str(spec_json).map_err(|e| bad(format!("beam spec: {e}")))?;
    let m = spec.modal().map_err(err)?;
    Ok(array1(py, m.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect()))
}

/// A bridge ready for passages (`vbi_assess::bridge::Bridge`): its modal model (what the bridge
/// FMU is driven by) and how stresses come out of a passage.
#[pyclass(module = "vbi._vbi", frozen)]
struct Bridge {
    bridge: vbi_assess::Bridge,
    workdir: PathBuf,
}

#[pymethods]
impl Bridge {
    /// `kind` `"3d"` (a `Frame`, default the reconstructed span, under its bound `bound` if
    /// named; modes up to `cutoff_hz`) or `"2d"` (the seed's equivalent beam). Its FMUs are
    /// written under `workdir`.
    #[new]
    /// `"2d"` with `beam` (a dict: a beam spec as `vbi.beam_frequencies` takes, and `w`, its
    /// section modulus at midspan in m³, or `height`, the chord distance of the truss it stands
    /// for: W = 2 EI/(E h)): that beam instead of the seed's.
    #[pyo3(signature = (kind="3d", frame=None, cutoff_hz=None, workdir=None, bound=None, beam=None))]
    fn new(
        py: Python<'_>,
        kind: &str,
        frame: Option<&Frame>,
        cutoff_hz: Option<f64>,
        workdir: Option<PathBuf>,
        bound: Option<&str>,
        beam: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let input = match (kind, beam) {
            ("2d", Some(d)) => beam_input(d)?,
            (_, Some(_)) => return Err(bad("Bridge: a beam is for kind '2d'".into())),
            ("2d", None) => vbi_assess::BridgeInput::Beam,
            ("3d", None) => {
                let mut model = frame.map_or_else(vbi_frame::model::pontelagoscuro_reconstructed, |f| f.spec.clone());
                if let Some(name) = bound {
                    let b = model.bounds.iter().find(|b| b.name == name).ok_or_else(|| {
                        let known: Vec<&str> = model.bounds.iter().map(|b| b.name.as_str()).collect();
                        bad(format!("Bridge: the frame has no bound '{name}' (its bounds: {})", known.join(", ")))
                    })?;
                    model = model.bounded(b);
                }
                let modes = match cutoff_hz {
                    Some(hz) => vbi_assess::ModeSet::Below { hz, max: vbi_frame::stress::STRESS_MAX_MODES },
                    None => vbi_assess::ModeSet::default(),
                };
                vbi_assess::BridgeInput::Frame { model: Box::new(model), modes }
            }
            (o, None) => return Err(bad(format!("Bridge: kind '{o}': expected '3d' or '2d'"))),
        };
        let bridge = py.detach(move || vbi_assess::Bridge::new(input)).map_err(err)?;
        let workdir = workdir.unwrap_or_else(|| std::env::temp_dir().join(format!("vbi-py-{}", std::process::id())));
        Ok(Self { bridge, workdir })
    }

    /// A title for reports.
    #[getter]
    fn title(&self) -> String {
        self.bridge.title.clone()
    }

    /// Modes of the modal model.
    #[getter]
    fn n_modes(&self) -> usize {
        self.bridge.modal.n_modes()
    }

    /// The modal model's frequencies (Hz).
    fn frequencies_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.bridge.modal.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect())
    }

    /// The check points: (point, member).
    fn points(&self) -> Vec<(String, String)> {
        self.bridge.points()
    }

    /// Every point's stress (MPa) under the dead load.
    fn dead_stresses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(array1(py, self.bridge.dead_stresses().map_err(err)?))
    }

    /// The identity of the modal model (a passage's key holds it).
    fn modal_hash(&self) -> String {
        self.bridge.modal_hash()
    }

    /// One train's passage, co-simulated through the master (the bridge FMU and the train's
    /// vehicle FMU, `model` one of moving-load, sprung-mass, 2dof, 3dof, 27dof; `speed_factor`
    /// times the catalogue speed; time step `step` s): a `Passage`.
    #[pyo3(signature = (train, model="3dof", speed_factor=1.0, step=1e-3))]
    fn passage(&self, py: Python<'_>, train: &str, model: &str, speed_factor: f64, step: f64) -> PyResult<Passage> {
        let spec = passage_spec(train, model, speed_factor, step)?;
        let (bridge, workdir) = (&self.bridge, self.workdir.clone());
        let p = py.detach(move || run_one(bridge, &workdir, &spec)).map_err(err)?;
        Ok(Passage { p })
    }

    /// Run the passages `items` (train, speed factor) that `cache` (a directory, the assessment's
    /// passage cache) lacks, in parallel, and store them there; returns how many there are.
    /// A distributed assessment's work item (vbi.cluster).
    #[pyo3(signature = (items, cache, model="3dof", step=1e-3))]
    fn run_passages(&self, py: Python<'_>, items: Vec<(String, f64)>, cache: PathBuf, model: &str, step: f64) -> PyResult<usize> {
        let specs: Vec<vbi_assess::PassageSpec> = items.iter().map(|(t, f)| passage_spec(t, model, *f, step)).collect::<PyResult<_>>()?;
        let (bridge, workdir) = (&self.bridge, self.workdir.clone());
        py.detach(move || -> vbi_assess::error::Result<usize> {
            let cache = vbi_assess::PassageCache::open(&cache)?;
            let dir = workdir.join(&bridge.modal_hash()[..16]);
            let fmu = bridge_fmu(bridge, &dir)?;
            let ws = vbi_assess::Workspace { fmu_dir: &dir, cache: Some(&cache) };
            Ok(vbi_assess::run_passages(bridge, &fmu, &specs, &ws, &())?.len())
        })
        .map_err(err)
    }

    /// Stress histories (MPa) of every point over a passage: an array (points, samples).
    fn stresses<'py>(&self, py: Python<'py>, passage: &Passage) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = py.detach(|| self.bridge.stresses(&passage.p)).map_err(err)?;
        array2(py, &s)
    }
}

/// A 2D bridge from a beam dict (`Bridge`'s `beam`).
pub(crate) fn beam_input(d: &Bound<'_, PyDict>) -> PyResult<vbi_assess::BridgeInput> {
    let d = d.copy()?;
    let w: Option<f64> = d.get_item("w")?.map(|v| v.extract()).transpose()?;
    let h: Option<f64> = d.get_item("height")?.map(|v| v.extract()).transpose()?;
    for k in ["w", "height"] {
        if d.contains(k)? {
            d.del_item(k)?;
        }
    }
    let text: String = PyModule::import(d.py(), "json")?.call_method1("dumps", (&d,))?.extract()?;
    let spec: vbi_fe::spec::BeamSpec = serde_json::from_str(&text).map_err(|e| bad(format!("beam: {e}")))?;
    let w = match (w, h) {
        (Some(w), None) => w,
        (None, Some(h)) if h.is_finite() && h > 0.0 => 2.0 * spec.ei / (vbi_assess::bridge::E_STEEL * h),
        (None, Some(h)) => return Err(bad(format!("beam: height {h}: must be > 0 m"))),
        _ => return Err(bad("beam: give its section modulus `w` (m³) or the chord distance `height` (m), one of them".into())),
    };
    Ok(vbi_assess::BridgeInput::BeamSpec { spec: Box::new(spec), w })
}

/// The passage specification of a train by name.
fn passage_spec(train: &str, model: &str, speed_factor: f64, step: f64) -> PyResult<vbi_assess::passage::PassageSpec> {
    use vbi_core::vehicle::VehicleModelKind as K;
    let model = match model {
        "moving-load" => K::MovingLoad,
        "sprung-mass" => K::SprungMass,
        "2dof" => K::TwoDof,
        "3dof" => K::ThreeDof,
        "27dof" => K::Spatial,
        o => return Err(bad(format!("model '{o}': moving-load, sprung-mass, 2dof, 3dof or 27dof"))),
    };
    if !(speed_factor.is_finite() && speed_factor > 0.0) {
        return Err(bad(format!("speed_factor {speed_factor}: must be finite and > 0")));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(bad(format!("step {step}: must be finite and > 0 s")));
    }
    let t = vbi_core::train::Train::catalogue(train).map_err(err)?;
    Ok(vbi_assess::passage::PassageSpec {
        name: train.to_string(),
        train: t,
        model,
        vehicles: vbi_core::vehicle::Suspensions::default(),
        step,
        max_steps: vbi_cosim::run::DEFAULT_MAX_STEPS,
        speed_factor: 1.0,
    }
    .at_speed(speed_factor))
}

/// The bridge FMU in `dir` (written once: to a temporary name of this process and call, then
/// renamed, so that processes and threads sharing the directory never see half an archive).
fn bridge_fmu(bridge: &vbi_assess::Bridge, dir: &Path) -> vbi_assess::error::Result<PathBuf> {
    std::fs::create_dir_all(dir).map_err(|cause| vbi_assess::AssessError::Directory { path: dir.to_path_buf(), cause })?;
    let fmu = dir.join("bridge.fmu");
    if !fmu.is_file() {
        static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let tmp = dir.join(format!(".bridge.{}.{n}.fmu", std::process::id()));
        vbi_pack::bridge_fmu(&tmp, &bridge.modal, "pontelagoscuro", vbi_pack::DEFAULT_CHANNELS, vbi_pack::DEFAULT_MAX_STEP)?;
        std::fs::rename(&tmp, &fmu).map_err(|cause| vbi_assess::AssessError::Directory { path: fmu.clone(), cause })?;
    }
    Ok(fmu)
}

/// One passage through the bridge's FMU.
fn run_one(
    bridge: &vbi_assess::Bridge,
    workdir: &Path,
    spec: &vbi_assess::passage::PassageSpec,
) -> vbi_assess::error::Result<vbi_assess::passage::Passage> {
    let dir = workdir.join(&bridge.modal_hash()[..16]);
    let fmu = bridge_fmu(bridge, &dir)?;
    vbi_assess::passage::simulate(&fmu, bridge.modal.n_modes(), spec, &dir)
}

/// A passage's time series: `t` (samples,), modal coordinates `q` (modes, samples), axle
/// positions `x` and contact forces `fz` (axles, samples).
#[pyclass(module = "vbi._vbi", frozen)]
struct Passage {
    p: vbi_assess::passage::Passage,
}

#[pymethods]
impl Passage {
    /// Time (s).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.p.t.clone())
    }
    /// Modal coordinates (modes, samples).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.p.q)
    }
    /// Axle positions (m; axles, samples).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.p.x)
    }
    /// Contact forces (N, compression positive; axles, samples).
    #[getter]
    fn fz<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.p.fz)
    }
}

fn residue(r: &str) -> PyResult<vbi_fatigue::rainflow::Residue> {
    match r {
        "half" => Ok(vbi_fatigue::rainflow::Residue::Half),
        "repeated" => Ok(vbi_fatigue::rainflow::Residue::Repeated),
        o => Err(bad(format!("residue '{o}': half or repeated"))),
    }
}

/// Rainflow cycles of a history (ASTM E1049-85; `residue` "half" or "repeated"): a dict of
/// arrays `range`, `mean`, `count`, `start`, `end`.
#[pyfunction]
#[pyo3(signature = (history, residue="half"))]
fn rainflow<'py>(py: Python<'py>, history: PyReadonlyArray1<'py, f64>, residue: &str) -> PyResult<Bound<'py, PyDict>> {
    let r = self::residue(residue)?;
    let x = history.as_slice().map_err(|e| bad(e.to_string()))?.to_vec();
    let c = py.detach(move || vbi_fatigue::rainflow::count("history", &x, r)).map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("range", array1(py, c.iter().map(|c| c.range).collect()))?;
    d.set_item("mean", array1(py, c.iter().map(|c| c.mean).collect()))?;
    d.set_item("count", array1(py, c.iter().map(|c| c.count).collect()))?;
    d.set_item("start", c.iter().map(|c| c.start).collect::<Vec<_>>())?;
    d.set_item("end", c.iter().map(|c| c.end).collect::<Vec<_>>())?;
    Ok(d)
}

/// An S-N curve: EN 1993-1-9 (`SnCurve.ec3(category, compression_60, gamma_mf, gamma_ff)`) or
/// the riveted stress-ratio curve (`SnCurve.riveted(...)`).
#[pyclass(module = "vbi._vbi", frozen)]
struct SnCurve {
    curve: Box<dyn vbi_fatigue::sn::SnCurve>,
}

#[pymethods]
impl SnCurve {
    /// EN 1993-1-9 detail category `category` (MPa), §7.2.1's 60 % of compression when
    /// `compression_60`, partial factors γ_Mf, γ_Ff.
    #[staticmethod]
    #[pyo3(signature = (category=71.0, compression_60=false, gamma_mf=1.0, gamma_ff=1.0))]
    fn ec3(category: f64, compression_60: bool, gamma_mf: f64, gamma_ff: f64) -> PyResult<Self> {
        use vbi_fatigue::sn::{Ec3, Factors, MeanStress};
        let rule = if compression_60 { MeanStress::NonWelded60 } else { MeanStress::FullRange };
        let c = Ec3::category(category, Factors { gamma_ff, gamma_mf }).map_err(err)?.with_mean_stress(rule);
        Ok(Self { curve: Box::new(c) })
    }

    /// The riveted stress-ratio corrected curve (Δσ_C,0 = `delta_c0` MPa at R = 0, cut-off at
    /// `n_cutoff` cycles, never below `threshold_floor` of its R = 0 value; 0: the seed's curve).
    #[staticmethod]
    #[pyo3(signature = (delta_c0=71.0, n_cutoff=1e8, gamma_mf=1.0, gamma_ff=1.0, threshold_floor=vbi_fatigue::sn::THRESHOLD_FLOOR))]
    fn riveted(delta_c0: f64, n_cutoff: f64, gamma_mf: f64, gamma_ff: f64, threshold_floor: f64) -> PyResult<Self> {
        let c = vbi_fatigue::sn::Riveted::new(delta_c0, n_cutoff, vbi_fatigue::sn::Factors { gamma_ff, gamma_mf })
            .and_then(|c| c.with_threshold_floor(threshold_floor))
            .map_err(err)?;
        Ok(Self { curve: Box::new(c) })
    }

    /// Its label.
    #[getter]
    fn label(&self) -> String {
        self.curve.label()
    }

    /// Cycles to failure of cycles `range` between `min` and `max` (MPa; arrays of one length;
    /// ∞ below the cut-off).
    fn cycles_to_failure<'py>(
        &self,
        py: Python<'py>,
        range: PyReadonlyArray1<'py, f64>,
        min: PyReadonlyArray1<'py, f64>,
        max: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (r, lo, hi) = (range.as_slice()?, min.as_slice()?, max.as_slice()?);
        if r.len() != lo.len() || r.len() != hi.len() {
            return Err(bad(format!("cycles_to_failure: {} ranges, {} minima, {} maxima", r.len(), lo.len(), hi.len())));
        }
        Ok(array1(py, (0..r.len()).map(|i| self.curve.cycles_to_failure(r[i], lo[i], hi[i])).collect()))
    }

    /// Miner's damage of a history's rainflow cycles on this curve, every cycle shifted by the
    /// constant `dead` stress (MPa).
    #[pyo3(signature = (history, dead=0.0, residue="half"))]
    fn damage(&self, history: PyReadonlyArray1<'_, f64>, dead: f64, residue: &str) -> PyResult<f64> {
        let c = vbi_fatigue::rainflow::count("history", history.as_slice()?, self::residue(residue)?).map_err(err)?;
        Ok(vbi_fatigue::damage::miner(&c, self.curve.as_ref(), dead))
    }
}

/// Reports progress to a Python callable `progress(done, total)` (None: silent).
struct Progress {
    callback: Option<Py<PyAny>>,
    done: std::sync::atomic::AtomicUsize,
    total: usize,
}

impl vbi_assess::Observer for Progress {
    fn passage_done(&self) {
        let n = self.done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if let Some(cb) = &self.callback {
            Python::attach(|py| {
                let _ = cb.call1(py, (n, self.total));
            });
        }
    }
    fn warning(&self, message: &str) {
        Python::attach(|py| {
            let _ = PyModule::import(py, "warnings").and_then(|w| w.call_method1("warn", (message.to_string(),)));
        });
    }
}

mod assess;

#[pymodule]
fn _vbi(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("VbiError", m.py().get_type::<VbiError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Frame>()?;
    m.add_class::<Bridge>()?;
    m.add_class::<Passage>()?;
    m.add_class::<SnCurve>()?;
    m.add_class::<assess::Assessment>()?;
    m.add_function(wrap_pyfunction!(beam_frequencies, m)?)?;
    m.add_function(wrap_pyfunction!(rainflow, m)?)?;
    m.add_function(wrap_pyfunction!(reconstruct, m)?)?;
    m.add_function(wrap_pyfunction!(assess::assess, m)?)?;
    m.add_function(wrap_pyfunction!(trains, m)?)?;
    m.add_function(wrap_pyfunction!(mix, m)?)?;
    m.add_function(wrap_pyfunction!(planned_speeds, m)?)?;
    Ok(())
}

/// The catalogue's train names.
#[pyfunction]
fn trains() -> Vec<String> {
    vbi_core::train::Train::catalogue_names()
}

/// A traffic mix (`standard`, `heavy`, `abcd` or a mix file): (train, passages a day), every
/// train checked against the catalogue.
#[pyfunction]
fn mix(name: &str) -> PyResult<Vec<(String, f64)>> {
    let m = vbi_assess::mix(name).map_err(err)?;
    vbi_assess::trains(&m).map_err(err)?;
    Ok(m.trains)
}

/// The speed factors besides 1 the assessment's speed grid may run passages at (speed cov
/// `cov`): a distributed run's work items, in the grid's own floats.
#[pyfunction]
fn planned_speeds(cov: f64) -> Vec<f64> {
    vbi_assess::speeds::planned_speeds(cov)
}
