//! Measured data and its readers (format documented in `docs/measured-data.md`). Every error names
//! the file, the line and the field.
//!
//! ## Modal data (`*.modes.csv`)
//! ```text
//! vbi-modes,1
//! name,<text>
//! frequency_hz,f1,…,fN
//! damping_ratio,z1,…,zN
//! frequency_sigma_hz,s1,…,sN           # optional: standard uncertainty of each frequency
//! point,<name>,x,y,direction            # a sensor: x along the track from the left support (m),
//!                                       # y across it (m, + to the left), vertical|lateral|longitudinal
//! shape,<point>,v1,…,vN                 # mode-shape components at the point (any common scale)
//! shape_sigma,<point>,s1,…,sN           # optional uncertainty of the components
//! static,x_load,load_N,x,deflection_m[,sigma_m]   # optional: a static load test (deflection at x,
//!                                       # positive downward, under a load at x_load)
//! ```
use crate::error::{Result, UpdateError};

/// Direction a sensor measures in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Vertical (positive downward in the model).
    Vertical,
    /// Lateral.
    Lateral,
    /// Along the track.
    Longitudinal,
}

/// A measuring point.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sensor {
    /// Name.
    pub name: String,
    /// Position along the track from the left support (m).
    pub x: f64,
    /// Position across the track (m).
    pub y: f64,
    /// Direction.
    pub direction: Direction,
}

/// Identified modes at named sensors.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModalData {
    /// Name.
    pub name: String,
    /// Frequencies (Hz).
    pub frequency_hz: Vec<f64>,
    /// Damping ratios.
    pub damping_ratio: Vec<f64>,
    /// Frequency uncertainties (Hz), if given.
    pub frequency_sigma_hz: Option<Vec<f64>>,
    /// Sensors.
    pub sensors: Vec<Sensor>,
    /// `shapes[sensor][mode]`.
    pub shapes: Vec<Vec<f64>>,
    /// Shape uncertainties `[sensor][mode]`, if given.
    pub shape_sigma: Option<Vec<Vec<f64>>>,
    /// Static load tests.
    pub statics: Vec<StaticTest>,
}

/// A static load test: the deflection at `x` under a load at `x_load`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StaticTest {
    /// Where the load stands (m).
    pub x_load: f64,
    /// The load (N, downward).
    pub load: f64,
    /// Where the deflection is measured (m).
    pub x: f64,
    /// Measured deflection (m, downward).
    pub deflection: f64,
    /// Its uncertainty (m), if given.
    pub sigma: Option<f64>,
}

/// A `point,<name>,x,y,direction` row.
#[deny(clippy::indexing_slicing)]
fn point_row(cols: &[&str], ln: usize, file: &str) -> Result<Sensor> {
    let err = |field: &str, reason: String| UpdateError::file(file, ln, field, reason);
    let [_, name, x, y, dir] = cols[..] else {
        return Err(err("point", format!("{} fields, expected point,<name>,x,y,direction", cols.len())));
    };
    let xy = numbers(&[x, y], ln, "point", file)?;
    let (x, y) = (xy.first().copied().unwrap_or(0.0), xy.get(1).copied().unwrap_or(0.0));
    let direction = match dir {
        "vertical" => Direction::Vertical,
        "lateral" => Direction::Lateral,
        "longitudinal" => Direction::Longitudinal,
        o => return Err(err("point.direction", format!("'{o}' is not vertical, lateral or longitudinal"))),
    };
    Ok(Sensor { name: name.into(), x, y, direction })
}

/// A `static,x_load,load_N,x,deflection_m[,sigma_m]` row's values.
#[deny(clippy::indexing_slicing)]
fn static_row(v: Vec<f64>, ln: usize, file: &str) -> Result<StaticTest> {
    let (&[x_load, load, x, deflection], sigma) = match v[..] {
        [a, b, c, e] => (&[a, b, c, e], None),
        [a, b, c, e, s] => (&[a, b, c, e], Some(s)),
        _ => {
            let why = format!("{} values, expected x_load,load_N,x,deflection_m[,sigma_m]", v.len());
            return Err(UpdateError::file(file, ln, "static", why));
        }
    };
    Ok(StaticTest { x_load, load, x, deflection, sigma })
}

impl ModalData {
    /// Number of modes.
    pub fn n_modes(&self) -> usize {
        self.frequency_hz.len()
    }

    /// Mode k's components at the sensors measuring in `dir` (and their indices).
    pub fn shape(&self, k: usize, dir: Direction) -> (Vec<usize>, Vec<f64>) {
        let idx: Vec<usize> = (0..self.sensors.len()).filter(|&s| self.sensors[s].direction == dir).collect();
        let v = idx.iter().map(|&s| self.shapes[s][k]).collect();
        (idx, v)
    }

    /// The data of some modes only (1-based numbers, in the order given).
    pub fn select_modes(&self, modes: &[usize]) -> Result<Self> {
        let n = self.n_modes();
        if let Some(&m) = modes.iter().find(|&&m| m == 0 || m > n) {
            return Err(UpdateError::Mode { mode: m, reason: format!("the data have modes 1..={n}") });
        }
        let pick = |v: &[f64]| modes.iter().map(|&m| v[m - 1]).collect::<Vec<_>>();
        Ok(Self {
            name: self.name.clone(),
            frequency_hz: pick(&self.frequency_hz),
            damping_ratio: pick(&self.damping_ratio),
            frequency_sigma_hz: self.frequency_sigma_hz.as_ref().map(|s| pick(s)),
            sensors: self.sensors.clone(),
            shapes: self.shapes.iter().map(|r| pick(r)).collect(),
            shape_sigma: self.shape_sigma.as_ref().map(|ss| ss.iter().map(|r| pick(r)).collect()),
            statics: self.statics.clone(),
        })
    }

    /// Read a file.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = vbi_io::read_text(path, vbi_io::MAX_TEXT_BYTES)?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parse the text format.
    #[deny(clippy::indexing_slicing)]
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let err = |line: usize, field: &str, reason: String| UpdateError::file(file, line, field, reason);
        let mut d = ModalData {
            name: "measured modes".into(),
            frequency_hz: vec![],
            damping_ratio: vec![],
            frequency_sigma_hz: None,
            sensors: vec![],
            shapes: vec![],
            shape_sigma: None,
            statics: vec![],
        };
        let mut header = false;
        // the rows that may appear once, and where they did
        const ONCE: [&str; 4] = ["name", "frequency_hz", "damping_ratio", "frequency_sigma_hz"];
        let mut once: Vec<(&str, usize)> = vec![];
        let mut sigma_rows: Vec<(usize, String, Vec<f64>)> = vec![];
        let mut shape_rows: Vec<(usize, String, Vec<f64>)> = vec![];
        for (ln, line, cols) in vbi_io::fields::rows(text) {
            if !header {
                if cols[..] != ["vbi-modes", "1"] {
                    return Err(err(ln, "format", format!("expected 'vbi-modes,1' as the first line, found '{line}'")));
                }
                header = true;
                continue;
            }
            let nums = |from: usize, field: &str| -> Result<Vec<f64>> { numbers(cols.get(from..).unwrap_or_default(), ln, field, file) };
            let kind = cols.first().copied().unwrap_or("");
            if ONCE.contains(&kind) {
                if let Some((_, first)) = once.iter().find(|(k, _)| *k == kind) {
                    return Err(err(ln, kind, format!("given twice (first on line {first})")));
                }
                once.push((kind, ln));
            }
            match kind {
                "name" => d.name = cols.get(1..).unwrap_or_default().join(", "),
                "frequency_hz" => d.frequency_hz = positive_all(nums(1, "frequency_hz")?, ln, "frequency_hz", file)?,
                "damping_ratio" => d.damping_ratio = nums(1, "damping_ratio")?,
                "frequency_sigma_hz" => {
                    d.frequency_sigma_hz = Some(positive_all(nums(1, "frequency_sigma_hz")?, ln, "frequency_sigma_hz", file)?)
                }
                "point" => {
                    let sensor = point_row(&cols, ln, file)?;
                    if d.sensors.iter().any(|s| s.name == sensor.name) {
                        return Err(err(ln, "point.name", format!("duplicate point '{}'", sensor.name)));
                    }
                    d.sensors.push(sensor);
                }
                "static" => d.statics.push(static_row(nums(1, "static")?, ln, file)?),
                "shape" | "shape_sigma" => {
                    let Some(name) = cols.get(1).filter(|n| !n.is_empty()) else {
                        return Err(err(ln, kind, format!("expected {kind},<point>,<one value per mode>, found no point name")));
                    };
                    let v = nums(2, kind)?;
                    let rows = if kind == "shape" { &mut shape_rows } else { &mut sigma_rows };
                    if let Some((first, _, _)) = rows.iter().find(|(_, n, _)| n == name) {
                        return Err(err(ln, kind, format!("a second {kind} row for point '{name}' (the first is on line {first})")));
                    }
                    rows.push((ln, name.to_string(), v));
                }
                o => return Err(err(ln, "row", format!("unknown row kind '{o}'"))),
            }
        }
        d.finish(shape_rows, sigma_rows, file)
    }

    fn finish(mut self, shapes: Vec<(usize, String, Vec<f64>)>, sigmas: Vec<(usize, String, Vec<f64>)>, file: &str) -> Result<Self> {
        let n = self.frequency_hz.len();
        let err = |line: usize, field: &str, reason: String| UpdateError::file(file, line, field, reason);
        if n == 0 {
            return Err(err(0, "frequency_hz", "missing".into()));
        }
        if self.damping_ratio.len() != n {
            return Err(err(0, "damping_ratio", format!("{} values for {n} modes", self.damping_ratio.len())));
        }
        if self.frequency_sigma_hz.as_ref().is_some_and(|s| s.len() != n) {
            return Err(err(0, "frequency_sigma_hz", format!("needs {n} values")));
        }
        let table = |rows: Vec<(usize, String, Vec<f64>)>, field: &str| -> Result<Vec<Vec<f64>>> {
            let mut out = vec![vec![]; self.sensors.len()];
            for (ln, name, v) in rows {
                let s = self
                    .sensors
                    .iter()
                    .position(|s| s.name == name)
                    .ok_or_else(|| err(ln, field, format!("no point '{name}' declared")))?;
                if v.len() != n {
                    return Err(err(ln, field, format!("{} values for {n} modes", v.len())));
                }
                out[s] = v;
            }
            if let Some(s) = out.iter().position(|v| v.is_empty()) {
                return Err(err(0, field, format!("no values for point '{}'", self.sensors[s].name)));
            }
            Ok(out)
        };
        self.shapes = table(shapes, "shape")?;
        if !sigmas.is_empty() {
            self.shape_sigma = Some(table(sigmas, "shape_sigma")?);
        }
        Ok(self)
    }

    /// Write the text format (round-trips exactly).
    pub fn to_text(&self) -> String {
        let j = |v: &[f64]| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",");
        let mut s =
            format!("vbi-modes,1\nname,{}\nfrequency_hz,{}\ndamping_ratio,{}\n", self.name, j(&self.frequency_hz), j(&self.damping_ratio));
        if let Some(fs) = &self.frequency_sigma_hz {
            s += &format!("frequency_sigma_hz,{}\n", j(fs));
        }
        for (k, p) in self.sensors.iter().enumerate() {
            let dir = match p.direction {
                Direction::Vertical => "vertical",
                Direction::Lateral => "lateral",
                Direction::Longitudinal => "longitudinal",
            };
            s += &format!("point,{},{:?},{:?},{dir}\nshape,{},{}\n", p.name, p.x, p.y, p.name, j(&self.shapes[k]));
            if let Some(ss) = &self.shape_sigma {
                s += &format!("shape_sigma,{},{}\n", p.name, j(&ss[k]));
            }
        }
        for t in &self.statics {
            let sig = t.sigma.map(|x| format!(",{x:?}")).unwrap_or_default();
            s += &format!("static,{:?},{:?},{:?},{:?}{sig}\n", t.x_load, t.load, t.x, t.deflection);
        }
        s
    }
}

fn numbers(cols: &[&str], line: usize, field: &str, file: &str) -> Result<Vec<f64>> {
    cols.iter()
        .enumerate()
        .map(|(j, c)| {
            let f = format!("{field}[{}]", j + 1);
            let v: f64 = c.parse().map_err(|_| UpdateError::file(file, line, &f, format!("'{c}' is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(UpdateError::file(file, line, &f, format!("{v} is not finite")))
            }
        })
        .collect()
}

fn positive_all(v: Vec<f64>, line: usize, field: &str, file: &str) -> Result<Vec<f64>> {
    if let Some(j) = v.iter().position(|x| *x <= 0.0) {
        return Err(UpdateError::file(file, line, &format!("{field}[{}]", j + 1), format!("{} must be > 0", v[j])));
    }
    Ok(v)
}

/// The Pontelagoscuro side span's identified modes (seed Tables 5.1 and 5.2), as shipped with the
/// project (`crates/vbi-update/data/pontelagoscuro.modes.csv`).
pub fn pontelagoscuro() -> ModalData {
    ModalData::parse(include_str!("../data/pontelagoscuro.modes.csv"), "vbi-update/data/pontelagoscuro.modes.csv")
        .expect("the shipped file is valid (tested)")
}
