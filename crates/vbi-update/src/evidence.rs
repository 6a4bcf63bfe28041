//! An evidence set: everything known about a bridge that a model must agree with, each item with
//! its source, its standard uncertainty and what it is — a **measurement** of the bridge, or a
//! result of **another model** of it (the seed's FE model, built from the lost drawings) under
//! stated assumptions, which the loop compares with the same assumptions applied to ours.
//!
//! ## Format (`*.evidence`, text, `#` starts a comment)
//! ```text
//! vbi-evidence,1
//! name,<text>
//! modes,<file>,kind=measurement,source=<text>[,frequency_sigma=<fraction>][,shape_sigma=<fraction>]
//! frequency,<kind>:<n>,<Hz>,sigma=<Hz>,kind=model,assumptions=steel-only+hinged,source=<text>
//! static,x_load=<m>,load=<N>,x=<m>,deflection=<m>,at=track|chords,sigma=<m>,kind=model,assumptions=hinged,source=<text>
//! mass,<value>,unit=kg|t|kN,sigma=<same unit>,kind=model,source=<text>
//! peak_stress,<check>,<MPa>,unit=MPa,train=<catalogue name>,kind=model,source=<text>
//! ```
//! * `peak_stress` rows are **held out**: never fitted, they validate the result — the largest
//!   stress (signed: compression negative) of a check member's history while the train crosses at
//!   its catalogue speed, compared with the model's moving-load answer after the fit.
//! * Every item needs `kind` (`measurement` or `model`), `source` and, except `modes`, `sigma` — a
//!   standard uncertainty, positive. The modes file carries its own uncertainties, or the `modes`
//!   row states them as fractions (of each frequency; of each mode's largest component), or the
//!   loop's defaults apply (0.5 %, 2 %).
//! * `frequency`: the n-th mode of a kind (`lateral`, `vertical`, `torsional`) of the model in
//!   the stated assumptions, by the frame's mode classification.
//! * `static`: a static load at `x_load` on the track (half on each rail), the downward deflection
//!   at `x` of the track (mean of the rails) or of the chords (mean of the two lower chords' nodes
//!   at x); both positions on the structure.
//! * `mass`: the total mass; `kN` is a weight (the seed's self-weight reactions), divided by
//!   g = 9.81 m/s² as the seed does (eq. 7.1). A mass without a unit is refused.
//! * `assumptions`: `steel-only` (no non-structural mass, every group at its material's density,
//!   no point masses), `hinged` (both ends hinged: longitudinal freedom removed at every support);
//!   none = the model as it is in service.
//! * Two items that claim the same quantity (the same mode, the same load case, a second mass)
//!   are refused as contradictory duplicates, naming both lines.
use crate::error::{Result, UpdateError};
use crate::measured::ModalData;
use std::path::{Path, PathBuf};
use vbi_io::fields::Fields;

/// What an evidence item is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Kind {
    /// Measured on the bridge.
    Measurement,
    /// A result of another model of the bridge (not a measurement).
    Model,
}

impl Kind {
    /// The word for reports.
    pub fn label(self) -> &'static str {
        match self {
            Kind::Measurement => "measurement",
            Kind::Model => "another model (not a measurement)",
        }
    }
}

/// The assumptions under which an item holds (applied to our model before it is compared).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct Assumptions {
    /// No non-structural mass; every group at its material's density.
    pub steel_only: bool,
    /// Both ends hinged.
    pub hinged: bool,
    /// Hinged at the first end, an ideal roller at the far end: free along the span, fixed across
    /// and vertically, no bearing springs.
    pub roller: bool,
}

impl Assumptions {
    /// Words for reports.
    pub fn label(&self) -> String {
        let mut w: Vec<&str> = Vec::new();
        if self.steel_only {
            w.push("steel only");
        }
        if self.hinged {
            w.push("hinged at both ends");
        }
        if self.roller {
            w.push("hinge at the first end, roller at the far end");
        }
        if w.is_empty() {
            "as in service".into()
        } else {
            w.join(", ")
        }
    }
}

/// Where a static deflection is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum At {
    /// The track: the mean of the two rails.
    Track,
    /// The lower chords: the mean of the two girders' lowest nodes at x.
    Chords,
}

/// A mode kind of the frame's classification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ModeKind {
    /// Lateral.
    Lateral,
    /// Vertical.
    Vertical,
    /// Torsional.
    Torsional,
}

/// What an item says.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Quantity {
    /// The n-th (1-based) mode of a kind has this frequency (Hz).
    Frequency {
        /// Kind.
        mode: ModeKind,
        /// Its rank among the modes of the kind.
        n: usize,
        /// Hz.
        hz: f64,
    },
    /// A static load test.
    Static {
        /// Load position (m).
        x_load: f64,
        /// Load (N, downward).
        load: f64,
        /// Where the deflection is read (m).
        x: f64,
        /// Deflection (m, downward).
        deflection: f64,
        /// Track or chords.
        at: At,
    },
    /// The total mass (kg).
    Mass {
        /// kg.
        kg: f64,
    },
}

/// One item: what it says, how sure, what it is, where it comes from.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Item {
    /// The quantity.
    pub quantity: Quantity,
    /// Standard uncertainty, in the quantity's SI unit.
    pub sigma: f64,
    /// Measurement or model.
    pub kind: Kind,
    /// Under which assumptions.
    pub assumptions: Assumptions,
    /// Where it comes from.
    pub source: String,
    /// Line of the evidence file.
    pub line: usize,
}

impl Item {
    /// A short label, e.g. `vertical mode 1 (Hz)`.
    pub fn label(&self) -> String {
        match &self.quantity {
            Quantity::Frequency { mode, n, .. } => format!("{} mode {n} (Hz)", format!("{mode:?}").to_lowercase()),
            Quantity::Static { x_load, load, x, at, .. } => {
                format!(
                    "deflection at x = {x} m ({}) under {} kN at {x_load} m (mm)",
                    if *at == At::Track { "track" } else { "chords" },
                    load / 1e3
                )
            }
            Quantity::Mass { .. } => "total mass (t)".into(),
        }
    }

    /// The value in the report's unit (Hz, mm, t) and the factor from SI to it.
    pub fn value_and_unit_factor(&self) -> (f64, f64) {
        match self.quantity {
            Quantity::Frequency { hz, .. } => (hz, 1.0),
            Quantity::Static { deflection, .. } => (1e3 * deflection, 1e3),
            Quantity::Mass { kg } => (1e-3 * kg, 1e-3),
        }
    }

    /// The value in SI.
    pub fn value(&self) -> f64 {
        match self.quantity {
            Quantity::Frequency { hz, .. } => hz,
            Quantity::Static { deflection, .. } => deflection,
            Quantity::Mass { kg } => kg,
        }
    }
}

/// A peak stress held out of the fit: what the reconstruction is validated against.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Validation {
    /// The check member (a `check` of the frame file).
    pub check: String,
    /// The largest stress of the member's history, signed (Pa; compression negative).
    pub stress: f64,
    /// The train (catalogue name) at its catalogue speed.
    pub train: String,
    /// Measurement or model.
    pub kind: Kind,
    /// Where it comes from.
    pub source: String,
    /// Line of the evidence file.
    pub line: usize,
}

/// Measured modes and where they come from.
#[derive(Debug, Clone)]
pub struct ModesItem {
    /// The data.
    pub data: ModalData,
    /// The file.
    pub file: PathBuf,
    /// Measurement or model.
    pub kind: Kind,
    /// Where they come from.
    pub source: String,
}

/// An evidence set.
#[derive(Debug, Clone)]
pub struct Evidence {
    /// Name.
    pub name: String,
    /// The file it was read from.
    pub file: String,
    /// Measured (or modelled) modes, if any.
    pub modes: Option<ModesItem>,
    /// The scalar items.
    pub items: Vec<Item>,
    /// Peak stresses held out of the fit (validation).
    pub validation: Vec<Validation>,
}

/// g of the seed's eq. 7.1 (m/s²), for masses given as weights.
pub const G_SEED: f64 = 9.81;

/// `key=value` fields of a line, each used once.
/// The row's `kind=` (measurement or model).
fn kind(f: &mut Fields) -> Result<Kind> {
    match f.req("kind")? {
        "measurement" => Ok(Kind::Measurement),
        "model" => Ok(Kind::Model),
        other => Err(f.err("kind", format!("'{other}': measurement or model")).into()),
    }
}

/// The row's `source=`, never empty.
fn source(f: &mut Fields) -> Result<String> {
    let s = f.req("source")?;
    if s.is_empty() {
        return Err(f.err("source", "empty: say where the item comes from").into());
    }
    Ok(s.to_string())
}

/// The row's `assumptions=` (steel-only, hinged or roller, joined by +).
fn assumptions(f: &mut Fields) -> Result<Assumptions> {
    let mut a = Assumptions::default();
    if let Some(list) = f.get("assumptions") {
        for w in list.split('+').map(str::trim) {
            match w {
                "steel-only" => a.steel_only = true,
                "hinged" => a.hinged = true,
                "roller" => a.roller = true,
                other => return Err(f.err("assumptions", format!("'{other}': steel-only, hinged, roller (joined by +)")).into()),
            }
        }
    }
    if a.hinged && a.roller {
        return Err(f.err("assumptions", "hinged and roller contradict each other: the far end is one or the other").into());
    }
    Ok(a)
}

fn number(file: &str, line: usize, field: &str, v: &str) -> Result<f64> {
    Ok(vbi_io::fields::number(file, line, field, v)?)
}

fn mode_of(file: &str, line: usize, s: &str) -> Result<(ModeKind, usize)> {
    let bad = || UpdateError::file(file, line, "mode", format!("'{s}': <lateral|vertical|torsional>:<n ≥ 1>"));
    let (k, n) = s.split_once(':').ok_or_else(bad)?;
    let kind = match k.trim() {
        "lateral" => ModeKind::Lateral,
        "vertical" => ModeKind::Vertical,
        "torsional" => ModeKind::Torsional,
        _ => return Err(bad()),
    };
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n == 0 {
        return Err(bad());
    }
    Ok((kind, n))
}

impl Evidence {
    /// Read an evidence file (a `modes` file relative to it).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = vbi_io::read_text(path, vbi_io::MAX_TEXT_BYTES)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, &path.display().to_string(), |f| {
            let p = dir.join(f);
            Ok((ModalData::from_file(&p)?, p))
        })
    }

    /// Parse the text; `modes` loads a modes file named on a `modes` line.
    pub fn parse(text: &str, file: &str, mut modes: impl FnMut(&str) -> Result<(ModalData, PathBuf)>) -> Result<Self> {
        let mut ev = Evidence { name: "evidence".into(), file: file.into(), modes: None, items: vec![], validation: vec![] };
        let mut header = false;
        let mut modes_line = 0;
        for (ln, line, parts) in vbi_io::fields::rows(text) {
            if !header {
                if parts != ["vbi-evidence", "1"] {
                    return Err(UpdateError::file(file, ln, "header", format!("expected 'vbi-evidence,1', found '{line}'")));
                }
                header = true;
                continue;
            }
            match parts[0] {
                "name" => ev.name = parts[1..].join(","),
                "modes" => {
                    if modes_line > 0 {
                        return Err(UpdateError::file(file, ln, "modes", format!("a second modes file (the first on line {modes_line})")));
                    }
                    ev.modes = Some(Self::modes_row(file, ln, &parts, &mut modes)?);
                    modes_line = ln;
                }
                "frequency" | "static" | "mass" => {
                    let item = Self::item(file, ln, &parts)?;
                    if let Some(prev) = ev.items.iter().find(|p| same_quantity(&p.quantity, &item.quantity)) {
                        return Err(UpdateError::file(
                            file,
                            ln,
                            parts[0],
                            format!("contradictory duplicate: line {} already gives {}", prev.line, prev.label()),
                        ));
                    }
                    ev.items.push(item);
                }
                "peak_stress" => {
                    let v = Self::peak_stress_row(file, ln, &parts)?;
                    if let Some(prev) = ev.validation.iter().find(|p| p.check == v.check && p.train == v.train) {
                        return Err(UpdateError::file(
                            file,
                            ln,
                            "peak_stress",
                            format!("contradictory duplicate: line {} already gives {} under {}", prev.line, v.check, v.train),
                        ));
                    }
                    ev.validation.push(v);
                }
                other => {
                    return Err(UpdateError::file(
                        file,
                        ln,
                        "kind",
                        format!("unknown row '{other}' (name, modes, frequency, static, mass, peak_stress)"),
                    ))
                }
            }
        }
        if !header {
            return Err(UpdateError::file(file, 0, "header", "empty file (expected 'vbi-evidence,1')".into()));
        }
        if ev.modes.is_none() && ev.items.is_empty() {
            return Err(UpdateError::file(file, 0, "items", "no evidence in the file".into()));
        }
        Ok(ev)
    }

    /// A `modes` row: the file read by `modes`, with the row's uncertainties (module docs).
    fn modes_row(file: &str, ln: usize, parts: &[&str], modes: &mut impl FnMut(&str) -> Result<(ModalData, PathBuf)>) -> Result<ModesItem> {
        let name = parts.get(1).copied().filter(|s| !s.is_empty() && !s.contains('='));
        let name = name.ok_or_else(|| UpdateError::file(file, ln, "file", "missing: modes,<file>,kind=...,source=...".into()))?;
        let mut f = Fields::new(file, ln, &parts[2..])?;
        let (kind, source) = (kind(&mut f)?, source(&mut f)?);
        let fraction = |f: &mut Fields, key: &str| -> Result<Option<f64>> {
            match f.get(key) {
                None => Ok(None),
                Some(v) => {
                    let x = number(file, ln, key, v)?;
                    if x > 0.0 && x < 1.0 {
                        Ok(Some(x))
                    } else {
                        Err(UpdateError::file(file, ln, key, format!("{x} must be a fraction in (0, 1)")))
                    }
                }
            }
        };
        let (fs, ss) = (fraction(&mut f, "frequency_sigma")?, fraction(&mut f, "shape_sigma")?);
        f.finish()?;
        let (mut data, path) = modes(name)?;
        if let Some(x) = fs {
            if data.frequency_sigma_hz.is_some() {
                return Err(UpdateError::file(
                    file,
                    ln,
                    "frequency_sigma",
                    format!("{} gives its own frequency uncertainties", path.display()),
                ));
            }
            data.frequency_sigma_hz = Some(data.frequency_hz.iter().map(|f| x * f).collect());
        }
        if let Some(x) = ss {
            if data.shape_sigma.is_some() {
                return Err(UpdateError::file(file, ln, "shape_sigma", format!("{} gives its own shape uncertainties", path.display())));
            }
            let peaks: Vec<f64> = (0..data.n_modes()).map(|k| data.shapes.iter().fold(0.0f64, |m, r| m.max(r[k].abs()))).collect();
            data.shape_sigma = Some(data.shapes.iter().map(|_| peaks.iter().map(|p| x * p).collect()).collect());
        }
        Ok(ModesItem { data, file: path, kind, source })
    }

    /// A `peak_stress` row (held out of the fit).
    fn peak_stress_row(file: &str, ln: usize, parts: &[&str]) -> Result<Validation> {
        let check = parts.get(1).copied().filter(|s| !s.is_empty() && !s.contains('='));
        let check = check.ok_or_else(|| UpdateError::file(file, ln, "check", "missing: peak_stress,<check>,<MPa>,...".into()))?;
        let v = parts.get(2).ok_or_else(|| UpdateError::file(file, ln, "stress", "missing".into()))?;
        let mpa = number(file, ln, "stress", v)?;
        let mut f = Fields::new(file, ln, parts.get(3..).unwrap_or(&[]))?;
        if f.req("unit")? != "MPa" {
            return Err(UpdateError::file(file, ln, "unit", "peak stresses are given in MPa (unit=MPa)".into()));
        }
        let train = f.req("train")?.to_string();
        let (kind, source) = (kind(&mut f)?, source(&mut f)?);
        f.finish()?;
        Ok(Validation { check: check.into(), stress: mpa * 1e6, train, kind, source, line: ln })
    }

    fn item(file: &str, ln: usize, parts: &[&str]) -> Result<Item> {
        let (quantity, rest, sigma_scale) = match parts[0] {
            "frequency" => {
                let m = parts.get(1).ok_or_else(|| UpdateError::file(file, ln, "mode", "missing".into()))?;
                let (mode, n) = mode_of(file, ln, m)?;
                let v = parts.get(2).ok_or_else(|| UpdateError::file(file, ln, "frequency", "missing".into()))?;
                let hz = number(file, ln, "frequency", v)?;
                if hz <= 0.0 {
                    return Err(UpdateError::file(file, ln, "frequency", format!("{hz} must be > 0")));
                }
                (Quantity::Frequency { mode, n, hz }, &parts[3..], 1.0)
            }
            "mass" => {
                let v = parts.get(1).ok_or_else(|| UpdateError::file(file, ln, "mass", "missing".into()))?;
                let x = number(file, ln, "mass", v)?;
                let mut f = Fields::new(file, ln, &parts[2..])?;
                let unit =
                    f.get("unit").ok_or_else(|| UpdateError::file(file, ln, "unit", "missing: a mass needs unit=kg, t or kN".into()))?;
                let scale = match unit {
                    "kg" => 1.0,
                    "t" => 1e3,
                    "kN" => 1e3 / G_SEED,
                    other => return Err(UpdateError::file(file, ln, "unit", format!("'{other}': kg, t or kN"))),
                };
                if x <= 0.0 {
                    return Err(UpdateError::file(file, ln, "mass", format!("{x} must be > 0")));
                }
                let sigma = f.positive("sigma")? * scale;
                let (kind, assumptions, source) = (kind(&mut f)?, assumptions(&mut f)?, source(&mut f)?);
                f.finish()?;
                return Ok(Item { quantity: Quantity::Mass { kg: x * scale }, sigma, kind, assumptions, source, line: ln });
            }
            _ => {
                let mut f = Fields::new(file, ln, &parts[1..])?;
                let (x_load, load, x, deflection) = (f.req_num("x_load")?, f.req_num("load")?, f.req_num("x")?, f.req_num("deflection")?);
                let at = match f.get("at") {
                    None | Some("track") => At::Track,
                    Some("chords") => At::Chords,
                    Some(other) => return Err(UpdateError::file(file, ln, "at", format!("'{other}': track or chords"))),
                };
                if load == 0.0 {
                    return Err(UpdateError::file(file, ln, "load", "a static test needs a load".into()));
                }
                let sigma = f.positive("sigma")?;
                let (kind, assumptions, source) = (kind(&mut f)?, assumptions(&mut f)?, source(&mut f)?);
                f.finish()?;
                return Ok(Item {
                    quantity: Quantity::Static { x_load, load, x, deflection, at },
                    sigma,
                    kind,
                    assumptions,
                    source,
                    line: ln,
                });
            }
        };
        let mut f = Fields::new(file, ln, rest)?;
        let sigma = f.positive("sigma")? * sigma_scale;
        let (kind, assumptions, source) = (kind(&mut f)?, assumptions(&mut f)?, source(&mut f)?);
        f.finish()?;
        Ok(Item { quantity, sigma, kind, assumptions, source, line: ln })
    }

    /// Check every item against a structure spanning `[x0, x1]` along the track: a static test off
    /// it is an error naming the line and field.
    pub fn check_span(&self, x0: f64, x1: f64) -> Result<()> {
        for it in &self.items {
            if let Quantity::Static { x_load, x, .. } = it.quantity {
                for (field, v) in [("x_load", x_load), ("x", x)] {
                    if !(x0 - 1e-9..=x1 + 1e-9).contains(&v) {
                        return Err(UpdateError::file(&self.file, it.line, field, format!("{v} m is off the structure [{x0}, {x1}] m")));
                    }
                }
            }
        }
        Ok(())
    }
}

fn same_quantity(a: &Quantity, b: &Quantity) -> bool {
    match (a, b) {
        (Quantity::Frequency { mode: m1, n: n1, .. }, Quantity::Frequency { mode: m2, n: n2, .. }) => m1 == m2 && n1 == n2,
        (Quantity::Mass { .. }, Quantity::Mass { .. }) => true,
        (Quantity::Static { x_load: a1, load: l1, x: x1, at: t1, .. }, Quantity::Static { x_load: a2, load: l2, x: x2, at: t2, .. }) => {
            a1 == a2 && l1 == l2 && x1 == x2 && t1 == t2
        }
        _ => false,
    }
}

/// The shipped evidence on the Pontelagoscuro side span (`data/pontelagoscuro.evidence`): the
/// measured modes and what the seed publishes about its own model.
pub fn pontelagoscuro() -> Evidence {
    Evidence::parse(include_str!("../data/pontelagoscuro.evidence"), "vbi-update/data/pontelagoscuro.evidence", |f| {
        if f == "pontelagoscuro.modes.csv" {
            Ok((crate::measured::pontelagoscuro(), PathBuf::from("vbi-update/data/pontelagoscuro.modes.csv")))
        } else {
            Err(UpdateError::file("vbi-update/data/pontelagoscuro.evidence", 0, "modes", format!("unknown built-in file {f}")))
        }
    })
    .expect("the built-in evidence is valid")
}
