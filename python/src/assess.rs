//! `vbi.assess(...)`: the whole assessment (`vbi_assess::assess_all`, as `vbi assess` runs it) and
//! its results as records a `pandas.DataFrame` takes.
use crate::{bad, err, Progress};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The outcome of `vbi.assess`.
#[pyclass(module = "vbi._vbi", frozen)]
pub struct Assessment {
    a: vbi_assess::Assessment,
}

#[pymethods]
impl Assessment {
    /// The bridge's title.
    #[getter]
    fn title(&self) -> String {
        self.a.title.clone()
    }

    /// Every point's result on each curve: records with `point`, `member`, `curve`,
    /// `damage_per_year`, `damage_service`, `damage_past`, `remaining_years` (∞: nothing
    /// damages) and `damage_per_passage` (a dict train → damage).
    fn results<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.a
            .results
            .iter()
            .map(|r| {
                let d = PyDict::new(py);
                d.set_item("point", &r.point)?;
                d.set_item("member", &r.member)?;
                d.set_item("curve", &r.curve)?;
                d.set_item("damage_per_year", r.life.per_year)?;
                d.set_item("damage_service", r.life.service)?;
                d.set_item("damage_past", r.life.past)?;
                d.set_item("remaining_years", r.life.remaining_years)?;
                let per = PyDict::new(py);
                for (t, v) in &r.per_passage {
                    per.set_item(t, v)?;
                }
                d.set_item("damage_per_passage", per)?;
                Ok(d)
            })
            .collect()
    }

    /// The Monte Carlo's band per member and curve: records with `member`, `curve` and the P5,
    /// P50, P95 of the service damage (`service_p5`, …), of the remaining life (`remaining_p5`,
    /// …) and the share of histories that survived the years served (`survival`).
    fn bands<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.a
            .bands
            .iter()
            .map(|b| {
                let d = PyDict::new(py);
                d.set_item("member", &b.member)?;
                d.set_item("curve", &b.curve)?;
                for (k, band) in [("service", &b.service), ("past", &b.past), ("remaining", &b.remaining)] {
                    d.set_item(format!("{k}_p5"), band.p5)?;
                    d.set_item(format!("{k}_p50"), band.p50)?;
                    d.set_item(format!("{k}_p95"), band.p95)?;
                }
                d.set_item("survival", b.survival)?;
                Ok(d)
            })
            .collect()
    }

    /// The check points: (point, member).
    fn points(&self) -> Vec<(String, String)> {
        self.a.points.clone()
    }

    /// Wall time of each stage: (what, cumulative seconds).
    fn timing(&self) -> Vec<(String, f64)> {
        self.a.timing.clone()
    }

    /// Write the report (report.md, report.html, results.json, results.csv, the figures) into
    /// `out`; returns the Markdown.
    fn write_report(&self, py: Python<'_>, out: PathBuf) -> PyResult<String> {
        py.detach(|| -> vbi_assess::error::Result<String> {
            vbi_report::claim_output_dir(&out)?;
            let md = vbi_assess::report::write(&self.a, &out)?;
            vbi_report::release_output_dir(&out);
            Ok(md)
        })
        .map_err(err)
    }
}

/// The options of `vbi.assess` beyond the bridge and the mix.
struct Opts {
    seed_rules: bool,
    monte_carlo: bool,
    draws: usize,
    seed: u64,
    speed_cov: f64,
    sensitivity: bool,
    bounds: bool,
    direct_check: bool,
}

/// The library's options from the Python ones, checked.
fn options(o: &Opts) -> PyResult<vbi_assess::Options> {
    let d = vbi_assess::Options::default();
    let rules = if o.seed_rules { vbi_assess::CodeRules::seed() } else { vbi_assess::CodeRules::default() };
    let mc = vbi_assess::monte_carlo::McOptions { draws: o.draws, seed: o.seed, speed_cov: o.speed_cov, ..Default::default() };
    let opt = vbi_assess::Options {
        rules,
        direct_check: o.direct_check,
        monte_carlo: o.monte_carlo.then_some(mc),
        sensitivity: if o.sensitivity { d.sensitivity } else { None },
        ..d
    };
    opt.check().map_err(err)?;
    Ok(opt)
}

/// The whole assessment of a bridge (`"3d"`: `frame`, default the reconstructed span, with the
/// shipped evidence for its posterior unless `evidence` names a file; `"2d"`: the seed's beam, or
/// `beam`, a dict as `vbi.Bridge` takes)
/// under a traffic `mix` (`standard`, `heavy`, `abcd` or a mix file): the code's rules (the
/// seed's with `seed_rules`), the traffic Monte Carlo (`draws`, `seed`, speeds drawn with
/// `speed_cov`), the sensitivity, the frame's bounds and the direct FE check each on unless turned
/// off; passages cached in `cache` (a directory; None: not cached), FMUs written under
/// `workdir`, `progress(done, total)` called after each passage.
#[pyfunction]
#[pyo3(signature = (bridge="3d", frame=None, mix="standard", evidence=None, *, beam=None, seed_rules=false, monte_carlo=true, draws=2000, seed=1, speed_cov=0.05, sensitivity=true, bounds=true, direct_check=true, cache=None, workdir=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn assess(
    py: Python<'_>,
    bridge: &str,
    frame: Option<&crate::Frame>,
    mix: &str,
    evidence: Option<PathBuf>,
    beam: Option<&Bound<'_, PyDict>>,
    seed_rules: bool,
    monte_carlo: bool,
    draws: usize,
    seed: u64,
    speed_cov: f64,
    sensitivity: bool,
    bounds: bool,
    direct_check: bool,
    cache: Option<PathBuf>,
    workdir: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Assessment> {
    let o = Opts { seed_rules, monte_carlo, draws, seed, speed_cov, sensitivity, bounds, direct_check };
    let opt = self::options(&o)?;
    let mix = vbi_assess::mix(mix).map_err(err)?;
    vbi_assess::trains(&mix).map_err(err)?;
    let ev = match (&evidence, bridge, frame) {
        (Some(p), _, _) => Some(vbi_update::evidence::Evidence::from_file(p).map_err(err)?),
        (None, "3d", None) => Some(vbi_update::evidence::pontelagoscuro()),
        _ => None,
    };
    let (input, bounded) = match (bridge, beam) {
        ("2d", Some(d)) => (crate::beam_input(d)?, None),
        (_, Some(_)) => return Err(bad("assess: a beam is for bridge '2d'".into())),
        ("2d", None) => (vbi_assess::BridgeInput::Beam, None),
        ("3d", None) => {
            let model = frame.map_or_else(vbi_frame::model::pontelagoscuro_reconstructed, |f| f.spec.clone());
            let modes = vbi_assess::ModeSet::default();
            let bounded = (o.bounds && !model.bounds.is_empty()).then(|| model.clone());
            (vbi_assess::BridgeInput::Frame { model: Box::new(model), modes }, bounded)
        }
        (other, None) => return Err(bad(format!("assess: bridge '{other}': expected '3d' or '2d'"))),
    };
    let workdir = workdir.unwrap_or_else(|| std::env::temp_dir().join(format!("vbi-py-{}", std::process::id())));
    let n_passages =
        mix.trains.len() * (1 + bounded.as_ref().map_or(0, |m| m.bounds.len()) + 8 * usize::from(o.monte_carlo && o.speed_cov > 0.0));
    let observer = Progress { callback: progress, done: Default::default(), total: n_passages };
    let a = py
        .detach(move || -> vbi_assess::error::Result<vbi_assess::Assessment> {
            let b = vbi_assess::Bridge::new(input)?;
            let bb = match &bounded {
                Some(m) => vbi_assess::bounds::bridges(m, vbi_assess::ModeSet::default())?,
                None => vec![],
            };
            let cache = cache.as_deref().map(vbi_assess::cache::PassageCache::open).transpose()?;
            let fmu_dir = workdir.join("fmus");
            let ws = vbi_assess::Workspace { fmu_dir: &fmu_dir, cache: cache.as_ref() };
            let vehicles = vbi_core::vehicle::Suspensions::default();
            vbi_assess::assess_all(&b, &bb, ev.as_ref(), &mix, &vehicles, &opt, &ws, &observer)
        })
        .map_err(err)?;
    Ok(Assessment { a })
}
