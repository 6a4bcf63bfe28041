//! The modal bridge model: what the bridge FMU integrates and the monolithic modal solver uses.
//!
//! With mass-normalised modes `Φ` (ΦᵀMΦ = I) truncated to N₀ modes, the bridge obeys
//! `q̈ + 2νΩ q̇ + Ω² q = Φᵀ p` (seed eq. 4.14: `C* = 2νΩ`, `K* = Ω²`; ν is the seed's symbol for the
//! modal damping ratios, the field [`ModalModel::zeta`] in code and `damping_ratio` in the file). Only the mode shapes **at the
//! track** matter for the interaction: a force `F` at abscissa `x` contributes `φⱼ(x) F` to mode j,
//! and the rail deflection there is `w(x) = Σⱼ φⱼ(x) qⱼ`.
//!
//! A [`ModalModel`] holds stations along the track (x, φ at each station, optionally the slopes
//! dφ/dx). Between stations the shape is interpolated with cubic Hermite functions when slopes are
//! given (exact for a beam FE model whose nodes are the stations) or linearly otherwise (a 3D model's
//! track nodes). Outside `[x_first, x_last]` the track is on rigid ground: φ = 0.
//! Output points carry their own shape values (they may be off the track, e.g. a truss member).
//!
//! ## File format (`*.modal.csv`, text, `#` starts a comment)
//! ```text
//! vbi-modal,1
//! name,<text>
//! interpolation,hermite            # or linear
//! frequency_hz,f1,f2,...,fN        # N modes
//! damping_ratio,z1,...,zN
//! station,x,phi1..phiN[,dphi1..dphiN]   # one per station, x strictly increasing (m);
//!                                        # the slopes are required with hermite, absent with linear
//! point,<name>,phi1..phiN          # output points (optional, names unique): FMU outputs
//!                                  # <name>.w, <name>.v, <name>.a
//! lateral,x,psi1..psiN             # optional (a 3D bridge): the track's lateral displacement
//! roll,x,chi1..chiN                # and roll per station, one row each per station, in the
//!                                  # stations' order and at their x
//! ```
//! Mode shapes are in m/√kg (mass-normalised). Every error names the file, the line and the field.
//!
//! ## Lateral and roll (3D bridges)
//! A model reduced from a 3D FE model may also give, per station, the lateral displacement ψⱼ of
//! the track centre (m/√kg, **positive to the right** looking in +x; with x forward and z down
//! this is the right-handed frame of the vehicles) and the roll χⱼ of the track's cross-section
//! (rad/√kg, positive about +x, so that the right rail goes down: χ = (w_right − w_left)/gauge).
//! Both are interpolated linearly between stations. By virtual work a lateral force F_y and a roll
//! moment M_x at x add `ψⱼ(x) F_y + χⱼ(x) M_x` to mode j; lateral and roll rows come together or
//! not at all ([`ModalModel::lateral`]).
use crate::beam::BeamModel;
use crate::damping::Rayleigh;
use crate::eigen;
use crate::error::{damping_ratio, invalid, positive, FeError, FileError, Result};
use crate::shape;

/// Interpolation of the mode shapes between stations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Cubic Hermite (needs slopes).
    Hermite,
    /// Piecewise linear.
    Linear,
}

/// An output point.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputPoint {
    /// Name, used in the bridge FMU's variable names (`<name>.w`, `<name>.v`, `<name>.a`).
    pub name: String,
    /// φⱼ at the point.
    pub phi: Vec<f64>,
}

/// A modal bridge model (see module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalModel {
    /// Descriptive name.
    pub name: String,
    /// Ω (rad/s).
    pub omega: Vec<f64>,
    /// Modal damping ratios (the seed's ν), one per mode.
    pub zeta: Vec<f64>,
    /// Station abscissae (m), strictly increasing.
    pub stations: Vec<f64>,
    /// φ at stations: `phi[station][mode]`.
    pub phi: Vec<Vec<f64>>,
    /// dφ/dx at stations (Hermite only).
    pub slope: Option<Vec<Vec<f64>>>,
    /// Output points.
    pub points: Vec<OutputPoint>,
    /// Lateral and roll shapes at the stations (3D bridges; see module docs).
    pub lateral: Option<Lateral>,
}

/// Lateral displacement and roll of the track at the stations (see module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Lateral {
    /// ψ at stations: `y[station][mode]` (m/√kg, positive to the right).
    pub y: Vec<Vec<f64>>,
    /// χ at stations: `roll[station][mode]` (rad/√kg, positive about +x).
    pub roll: Vec<Vec<f64>>,
}

/// Number of track components of a model with lateral rows: vertical, lateral, roll.
pub const COMPONENTS_3D: usize = 3;

/// How the modal damping ratios of a beam-derived model are set.
#[derive(Debug, Clone, PartialEq)]
pub enum ModalDamping {
    /// The same ratio for every mode.
    Constant(f64),
    /// One ratio per retained mode.
    PerMode(Vec<f64>),
    /// Rayleigh damping with `ratio` at the first and at the last frequency of the full FE model
    /// (the seed's choice), expressed per mode as `ν(ω) = a₀/2ω + a₁ω/2`.
    RayleighFirstLast(f64),
    /// Rayleigh damping with the two ratios at two anchors (modes or frequencies an engineer
    /// chose, e.g. 1.5 % at modes 1 and 3).
    Rayleigh {
        /// Where the ratios are prescribed.
        anchors: RayleighAnchors,
        /// The ratios at the first and the second anchor.
        ratios: (f64, f64),
    },
}

/// Where a Rayleigh damping's two ratios are prescribed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RayleighAnchors {
    /// The first and the last frequency of the full FE model.
    FirstLast,
    /// Two modes of the FE model (1-based, in order of frequency).
    Modes(usize, usize),
    /// Two frequencies (Hz).
    Hz(f64, f64),
}

impl ModalDamping {
    /// The ratios of the first `n` modes of a model whose FE circular frequencies (all of them,
    /// ascending) are `all_omega`.
    pub fn ratios(&self, all_omega: &[f64], n: usize) -> Result<Vec<f64>> {
        let n = n.min(all_omega.len());
        Ok(match self {
            ModalDamping::Constant(z) => {
                damping_ratio("damping", *z)?;
                vec![*z; n]
            }
            ModalDamping::PerMode(v) => {
                if v.len() < n {
                    return Err(invalid("damping", format!("{} ratios", v.len()), format!("need one per mode kept ({n})")));
                }
                for z in v {
                    damping_ratio("damping", *z)?;
                }
                v[..n].to_vec()
            }
            ModalDamping::RayleighFirstLast(z) => {
                ModalDamping::Rayleigh { anchors: RayleighAnchors::FirstLast, ratios: (*z, *z) }.ratios(all_omega, n)?
            }
            ModalDamping::Rayleigh { anchors, ratios } => {
                let two_pi = 2.0 * std::f64::consts::PI;
                let (wi, wj) = match *anchors {
                    RayleighAnchors::FirstLast => (all_omega[0], *all_omega.last().expect("non-empty")),
                    RayleighAnchors::Modes(i, j) => {
                        let at = |k: usize| -> Result<f64> {
                            all_omega
                                .get(k.wrapping_sub(1))
                                .copied()
                                .ok_or_else(|| invalid("damping.modes", k, format!("the model has modes 1 to {}", all_omega.len())))
                        };
                        (at(i)?, at(j)?)
                    }
                    RayleighAnchors::Hz(fi, fj) => (two_pi * fi, two_pi * fj),
                };
                let r = Rayleigh::from_pairs(wi, ratios.0, wj, ratios.1)?;
                let z: Vec<f64> = all_omega[..n].iter().map(|w| r.ratio(*w)).collect();
                if let Some((k, v)) = z.iter().enumerate().find(|(_, v)| damping_ratio("damping", **v).is_err()) {
                    return Err(invalid(
                        "damping",
                        format!("{:.4} at mode {}", v, k + 1),
                        "the Rayleigh curve through the two ratios leaves [0, 1) at a mode kept",
                    ));
                }
                z
            }
        })
    }
}

impl ModalModel {
    /// Number of modes.
    pub fn n_modes(&self) -> usize {
        self.omega.len()
    }

    /// The model with its first `n` modes only (every mode when `n` ≥ their number; at least
    /// one): frequencies, damping ratios, shapes, slopes, output points and lateral rows cut alike.
    pub fn first_modes(&self, n: usize) -> ModalModel {
        let n = n.clamp(1, self.n_modes().max(1)).min(self.n_modes());
        let cut = |rows: &[Vec<f64>]| rows.iter().map(|r| r[..n.min(r.len())].to_vec()).collect::<Vec<_>>();
        ModalModel {
            name: self.name.clone(),
            omega: self.omega[..n].to_vec(),
            zeta: self.zeta[..n].to_vec(),
            stations: self.stations.clone(),
            phi: cut(&self.phi),
            slope: self.slope.as_deref().map(cut),
            points: self.points.iter().map(|p| OutputPoint { name: p.name.clone(), phi: p.phi[..n.min(p.phi.len())].to_vec() }).collect(),
            lateral: self.lateral.as_ref().map(|l| Lateral { y: cut(&l.y), roll: cut(&l.roll) }),
        }
    }

    /// First and last station (m).
    pub fn track_range(&self) -> (f64, f64) {
        (self.stations[0], *self.stations.last().expect("validated: >= 2 stations"))
    }

    /// Interpolation in use.
    pub fn interpolation(&self) -> Interpolation {
        if self.slope.is_some() {
            Interpolation::Hermite
        } else {
            Interpolation::Linear
        }
    }

    /// φⱼ(x) for all modes into `out`; returns false (and zeros) when x is off the track.
    pub fn shape_at(&self, x: f64, out: &mut [f64]) -> bool {
        self.fill(shape::locate(&self.stations, x), out)
    }

    /// The model seen from the other end: stations `x → about − x` (in increasing order again),
    /// slopes negated, the shapes the same functions of the place. A train running from `about`
    /// towards 0 runs from 0 upwards on the mirrored model; the modal coordinates are the same.
    /// Output points and lateral rows are dropped (they belong to the declared frame).
    pub fn mirrored(&self, about: f64) -> ModalModel {
        let stations = self.stations.iter().rev().map(|x| about - x).collect();
        let phi = self.phi.iter().rev().cloned().collect();
        let slope = self.slope.as_ref().map(|s| s.iter().rev().map(|r| r.iter().map(|v| -v).collect()).collect());
        ModalModel {
            name: format!("{} (mirrored)", self.name),
            omega: self.omega.clone(),
            zeta: self.zeta.clone(),
            stations,
            phi,
            slope,
            points: vec![],
            lateral: None,
        }
    }

    /// Curvature φⱼ″(x) of every mode into `out` (Hermite models only: the cubic in the element
    /// that holds x, the mean of both sides at an interior station); `false` (and zeros) when x is
    /// off the track or the model has no slopes.
    pub fn curvature_at(&self, x: f64, out: &mut [f64]) -> bool {
        let n = self.n_modes();
        out[..n].iter_mut().for_each(|v| *v = 0.0);
        let Some(s) = &self.slope else { return false };
        let Some((e, xi, l)) = shape::locate(&self.stations, x) else { return false };
        let mut add = |e: usize, xi: f64, w: f64| {
            let l = self.stations[e + 1] - self.stations[e];
            let h = shape::hermite_dxx(xi, l);
            for j in 0..n {
                out[j] += w * (h[0] * self.phi[e][j] + h[1] * s[e][j] + h[2] * self.phi[e + 1][j] + h[3] * s[e + 1][j]);
            }
        };
        let tol = 1e-9 * l;
        if xi * l < tol && e > 0 {
            add(e - 1, 1.0, 0.5);
            add(e, 0.0, 0.5);
        } else if (1.0 - xi) * l < tol && e + 2 < self.stations.len() {
            add(e, 1.0, 0.5);
            add(e + 1, 0.0, 0.5);
        } else {
            add(e, xi, 1.0);
        }
        true
    }

    /// [`Self::shape_at`] with a guess of the track element (updated): O(1) for a point that
    /// moved little since the last call. The same result as `shape_at` whatever the guess.
    pub fn shape_at_near(&self, x: f64, hint: &mut usize, out: &mut [f64]) -> bool {
        self.fill(shape::locate_near(&self.stations, x, hint), out)
    }

    /// Number of track components: 1 (vertical) or 3 (vertical, lateral, roll).
    pub fn components(&self) -> usize {
        if self.lateral.is_some() {
            COMPONENTS_3D
        } else {
            1
        }
    }

    /// The shapes of every component at x: `out[c·N + j]` for component c (0 vertical, 1 lateral,
    /// 2 roll; only 0 without lateral rows) and mode j; false (and zeros) off the track.
    pub fn shapes_at_near(&self, x: f64, hint: &mut usize, out: &mut [f64]) -> bool {
        let n = self.n_modes();
        let at = shape::locate_near(&self.stations, x, hint);
        let on = self.fill(at, &mut out[..n]);
        if let Some(lat) = &self.lateral {
            for (c, rows) in [&lat.y, &lat.roll].into_iter().enumerate() {
                lerp_rows(rows, at, &mut out[(c + 1) * n..(c + 2) * n]);
            }
        }
        on
    }

    /// Shape of component `c` (0 vertical, 1 lateral, 2 roll) at x; false (and zeros) off the
    /// track or for a component the model does not have.
    pub fn component_at(&self, x: f64, c: usize, out: &mut [f64]) -> bool {
        let n = self.n_modes();
        if c == 0 {
            return self.shape_at(x, out);
        }
        let Some(lat) = self.lateral.as_ref().filter(|_| c < COMPONENTS_3D) else {
            out[..n].iter_mut().for_each(|v| *v = 0.0);
            return false;
        };
        let at = shape::locate(&self.stations, x);
        lerp_rows(if c == 1 { &lat.y } else { &lat.roll }, at, &mut out[..n]);
        at.is_some()
    }

    fn fill(&self, at: Option<(usize, f64, f64)>, out: &mut [f64]) -> bool {
        let n = self.n_modes();
        match at {
            None => {
                out[..n].iter_mut().for_each(|v| *v = 0.0);
                false
            }
            Some((e, xi, l)) => {
                let (a, b) = (&self.phi[e][..n], &self.phi[e + 1][..n]);
                let out = &mut out[..n];
                match &self.slope {
                    Some(s) => {
                        let h = shape::hermite(xi, l);
                        let (sa, sb) = (&s[e][..n], &s[e + 1][..n]);
                        for j in 0..n {
                            out[j] = h[0] * a[j] + h[1] * sa[j] + h[2] * b[j] + h[3] * sb[j];
                        }
                    }
                    None => {
                        for j in 0..n {
                            out[j] = (1.0 - xi) * a[j] + xi * b[j];
                        }
                    }
                }
                true
            }
        }
    }

    /// Validate sizes and values.
    pub fn validate(&self, file: &str) -> Result<()> {
        let err = |field: &str, reason: String| FeError::from(FileError { file: file.into(), line: 0, field: field.into(), reason });
        let n = self.n_modes();
        if n == 0 {
            return Err(err("frequency_hz", "at least one mode is required".into()));
        }
        if self.zeta.len() != n {
            return Err(err("damping_ratio", format!("{} values for {} modes", self.zeta.len(), n)));
        }
        for (j, w) in self.omega.iter().enumerate() {
            positive(&format!("frequency_hz[{}]", j + 1), *w).map_err(|e| err("frequency_hz", e.to_string()))?;
        }
        for (j, z) in self.zeta.iter().enumerate() {
            damping_ratio(&format!("damping_ratio[{}]", j + 1), *z).map_err(|e| err("damping_ratio", e.to_string()))?;
        }
        if self.stations.len() < 2 {
            return Err(err("station", "at least two stations are required".into()));
        }
        if self.phi.len() != self.stations.len() || self.phi.iter().any(|r| r.len() != n) {
            return Err(err("station", "each station needs one value per mode".into()));
        }
        for w in self.stations.windows(2) {
            if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(err("station", format!("x must increase strictly ({} then {})", w[0], w[1])));
            }
        }
        if let Some(lat) = &self.lateral {
            for (key, rows) in [("lateral", &lat.y), ("roll", &lat.roll)] {
                if rows.len() != self.stations.len() || rows.iter().any(|r| r.len() != n) {
                    return Err(err(
                        key,
                        format!("{} rows for {} stations; each needs one value per mode", rows.len(), self.stations.len()),
                    ));
                }
                if rows.iter().flatten().any(|v| !v.is_finite()) {
                    return Err(err(key, "values must be finite".into()));
                }
            }
        }
        Ok(())
    }

    /// Every circular frequency (rad/s, ascending) of a beam model's FE discretisation: what a
    /// [`ModalDamping`]'s ratios are computed from.
    pub fn all_omega(beam: &BeamModel) -> Result<Vec<f64>> {
        let asm = beam.assemble()?;
        let w_dofs: Vec<usize> = (0..beam.n_nodes()).filter_map(|i| asm.w_dof(i)).collect();
        Ok(eigen::modes(&asm.k, &asm.m, &w_dofs)?.omega)
    }

    /// Build from a beam model: all modes computed, the first `n_modes` kept; stations = nodes,
    /// with slopes (Hermite); a `midspan` output point (the deflection at L/2).
    pub fn from_beam(name: &str, beam: &BeamModel, n_modes: usize, damping: &ModalDamping) -> Result<Self> {
        let asm = beam.assemble()?;
        let w_dofs: Vec<usize> = (0..beam.n_nodes()).filter_map(|i| asm.w_dof(i)).collect();
        let all = eigen::modes(&asm.k, &asm.m, &w_dofs)?;
        if n_modes == 0 || n_modes > all.len() {
            return Err(invalid("modes", n_modes, format!("must be in 1..={}", all.len())));
        }
        let zeta = damping.ratios(&all.omega, n_modes)?;
        let modes = all.truncate(n_modes);
        let nodes = asm.node_x.clone();
        let mut phi = Vec::with_capacity(nodes.len());
        let mut slope = Vec::with_capacity(nodes.len());
        for i in 0..nodes.len() {
            let wv = asm.w_dof(i).map(|r| (0..n_modes).map(|j| modes.shapes[(r, j)]).collect()).unwrap_or_else(|| vec![0.0; n_modes]);
            let tv = asm.theta_dof(i).map(|r| (0..n_modes).map(|j| modes.shapes[(r, j)]).collect()).unwrap_or_else(|| vec![0.0; n_modes]);
            phi.push(wv);
            slope.push(tv);
        }
        let mut m = ModalModel {
            name: name.into(),
            omega: modes.omega.clone(),
            zeta,
            stations: nodes,
            phi,
            slope: Some(slope),
            points: vec![],
            lateral: None,
        };
        let mut mid = vec![0.0; n_modes];
        let (a, b) = m.track_range();
        m.shape_at(0.5 * (a + b), &mut mid);
        m.points.push(OutputPoint { name: "midspan".into(), phi: mid });
        Ok(m)
    }

    /// Serialise to the text format.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let join = |v: &[f64]| v.iter().map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(",");
        let _ = writeln!(s, "vbi-modal,1");
        let _ = writeln!(s, "name,{}", self.name.replace(',', ";"));
        let _ = writeln!(s, "interpolation,{}", if self.slope.is_some() { "hermite" } else { "linear" });
        let f: Vec<f64> = self.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect();
        let _ = writeln!(s, "frequency_hz,{}", join(&f));
        let _ = writeln!(s, "damping_ratio,{}", join(&self.zeta));
        for (i, x) in self.stations.iter().enumerate() {
            let mut row = vec![*x];
            row.extend(&self.phi[i]);
            if let Some(sl) = &self.slope {
                row.extend(&sl[i]);
            }
            let _ = writeln!(s, "station,{}", join(&row));
        }
        for p in &self.points {
            let _ = writeln!(s, "point,{},{}", p.name, join(&p.phi));
        }
        if let Some(lat) = &self.lateral {
            for (key, rows) in [("lateral", &lat.y), ("roll", &lat.roll)] {
                for (x, r) in self.stations.iter().zip(rows) {
                    let mut row = vec![*x];
                    row.extend(r);
                    let _ = writeln!(s, "{key},{}", join(&row));
                }
            }
        }
        s
    }

    /// Parse the text format; `file` names the source in error messages.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let mut p = Parser { file, ..Parser::default() };
        let mut header = false;
        for (i, raw) in text.lines().enumerate() {
            let ln = i + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let cols: Vec<&str> = line.split(',').map(|c| c.trim()).collect();
            if !header {
                if cols.first() != Some(&"vbi-modal") || cols.get(1) != Some(&"1") {
                    return Err(p.err(ln, "format", format!("expected 'vbi-modal,1' as the first line, found '{line}'")));
                }
                header = true;
                continue;
            }
            p.row(ln, &cols)?;
        }
        if !header {
            return Err(p.err(0, "format", "empty file".into()));
        }
        p.finish()
    }
}

/// Rows `rows[station][mode]` interpolated linearly in the element `at` (zeros off the track).
fn lerp_rows(rows: &[Vec<f64>], at: Option<(usize, f64, f64)>, out: &mut [f64]) {
    match at {
        None => out.iter_mut().for_each(|v| *v = 0.0),
        Some((e, xi, _)) => {
            for (j, o) in out.iter_mut().enumerate() {
                *o = (1.0 - xi) * rows[e][j] + xi * rows[e + 1][j];
            }
        }
    }
}

/// The state of [`ModalModel::parse`]: what the rows read so far gave.
#[derive(Default)]
struct Parser<'a> {
    file: &'a str,
    name: Option<String>,
    interp: Option<Interpolation>,
    freq: Option<Vec<f64>>,
    zeta: Option<Vec<f64>>,
    stations: Vec<f64>,
    phi: Vec<Vec<f64>>,
    slope: Vec<Vec<f64>>,
    points: Vec<OutputPoint>,
    /// Lateral and roll rows: (line, x, values).
    lateral: Vec<(usize, f64, Vec<f64>)>,
    roll: Vec<(usize, f64, Vec<f64>)>,
}

#[deny(clippy::indexing_slicing)]
impl Parser<'_> {
    fn err(&self, line: usize, field: &str, reason: String) -> FeError {
        FeError::from(FileError { file: self.file.into(), line, field: field.into(), reason })
    }

    fn num(&self, line: usize, field: &str, s: &str) -> Result<f64> {
        let v: f64 = s.trim().parse().map_err(|_| self.err(line, field, format!("'{}' is not a number", s.trim())))?;
        if !v.is_finite() {
            return Err(self.err(line, field, format!("{v} is not finite")));
        }
        Ok(v)
    }

    /// Numbers `cols`, named `<field>[1]`, `<field>[2]`, … in errors.
    fn nums(&self, line: usize, field: &str, cols: &[&str]) -> Result<Vec<f64>> {
        cols.iter().enumerate().map(|(j, c)| self.num(line, &format!("{field}[{}]", j + 1), c)).collect()
    }

    fn row(&mut self, ln: usize, cols: &[&str]) -> Result<()> {
        let (kind, rest) = cols.split_first().map_or(("", &[][..]), |(k, r)| (*k, r));
        match kind {
            "name" => self.name = Some(rest.join(",")),
            "interpolation" => {
                self.interp = Some(match rest.first().copied() {
                    Some("hermite") => Interpolation::Hermite,
                    Some("linear") => Interpolation::Linear,
                    other => return Err(self.err(ln, "interpolation", format!("'{}' is not 'hermite' or 'linear'", other.unwrap_or("")))),
                })
            }
            "frequency_hz" => {
                let v = self.nums(ln, "frequency_hz", rest)?;
                if let Some((j, f)) = v.iter().enumerate().find(|(_, f)| **f <= 0.0) {
                    return Err(self.err(ln, &format!("frequency_hz[{}]", j + 1), format!("{f} must be > 0")));
                }
                if v.is_empty() {
                    return Err(self.err(ln, "frequency_hz", "no values".into()));
                }
                self.freq = Some(v);
            }
            "damping_ratio" => {
                let v = self.nums(ln, "damping_ratio", rest)?;
                if let Some((j, z)) = v.iter().enumerate().find(|(_, z)| !(0.0..1.0).contains(*z)) {
                    return Err(self.err(ln, &format!("damping_ratio[{}]", j + 1), format!("{z} must be in [0, 1)")));
                }
                self.zeta = Some(v);
            }
            "station" => self.station(ln, rest)?,
            "point" => self.point(ln, rest)?,
            "lateral" | "roll" => {
                let n = self.n_modes(ln, kind)?;
                let Some((x, shapes)) = rest.split_first().filter(|_| rest.len() == 1 + n) else {
                    return Err(self.err(ln, kind, format!("{} values, expected {} (x, {n} shapes)", rest.len(), n + 1)));
                };
                let x = self.num(ln, &format!("{kind}.x"), x)?;
                let v = self.nums(ln, kind, shapes)?;
                if kind == "lateral" {
                    self.lateral.push((ln, x, v));
                } else {
                    self.roll.push((ln, x, v));
                }
            }
            other => return Err(self.err(ln, "row", format!("unknown row kind '{other}'"))),
        }
        Ok(())
    }

    fn n_modes(&self, ln: usize, key: &str) -> Result<usize> {
        self.freq.as_ref().map(|f| f.len()).ok_or_else(|| self.err(ln, key, "frequency_hz must come before stations and points".into()))
    }

    /// A station row's values (after the row kind): x, the shapes, with Hermite the slopes.
    fn station(&mut self, ln: usize, rest: &[&str]) -> Result<()> {
        let n = self.n_modes(ln, "station")?;
        let it = self.interp.ok_or_else(|| self.err(ln, "interpolation", "interpolation must be given before stations".into()))?;
        let hermite = it == Interpolation::Hermite;
        let need = 1 + if hermite { 2 * n } else { n };
        let parts = rest.split_first().filter(|_| rest.len() == need).and_then(|(x, v)| Some((x, v.split_at_checked(n)?)));
        let Some((x, (shapes, slopes))) = parts else {
            let slopes = if hermite { format!(", {n} slopes") } else { String::new() };
            return Err(self.err(ln, "station", format!("{} values, expected {need} (x, {n} shapes{slopes})", rest.len())));
        };
        let x = self.num(ln, "station.x", x)?;
        if let Some(last) = self.stations.last() {
            if x <= *last {
                return Err(self.err(ln, "station.x", format!("{x} does not increase (previous station at {last})")));
            }
        }
        self.stations.push(x);
        let phi = self.nums(ln, "phi", shapes)?;
        self.phi.push(phi);
        if hermite {
            let slope = self.nums(ln, "dphi", slopes)?;
            self.slope.push(slope);
        }
        Ok(())
    }

    /// A point row's values (after the row kind): its name and one shape value per mode.
    fn point(&mut self, ln: usize, rest: &[&str]) -> Result<()> {
        let n = self.n_modes(ln, "point")?;
        let Some((pname, shapes)) = rest.split_first().filter(|_| rest.len() == 1 + n) else {
            return Err(self.err(ln, "point", format!("{} columns, expected name and {n} shape values", rest.len())));
        };
        let pname = pname.to_string();
        if pname.is_empty() || !pname.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(self.err(ln, "point.name", format!("'{pname}' must be non-empty ASCII letters, digits or '_'")));
        }
        if self.points.iter().any(|p| p.name == pname) {
            return Err(self.err(ln, "point.name", format!("duplicate point '{pname}'")));
        }
        let phi = self.nums(ln, "point.phi", shapes)?;
        self.points.push(OutputPoint { name: pname, phi });
        Ok(())
    }

    /// The lateral and roll rows as [`Lateral`]: one per station, at its x, in order.
    fn lateral(&self) -> Result<Option<Lateral>> {
        if self.lateral.is_empty() && self.roll.is_empty() {
            return Ok(None);
        }
        let mut out = Vec::new();
        for (key, rows) in [("lateral", &self.lateral), ("roll", &self.roll)] {
            for (k, (ln, x, _)) in rows.iter().enumerate() {
                let Some(xs) = self.stations.get(k) else {
                    return Err(self.err(*ln, key, format!("more {key} rows than the {} stations", self.stations.len())));
                };
                if (x - xs).abs() > 1e-9 * xs.abs().max(1.0) {
                    return Err(self.err(*ln, &format!("{key}.x"), format!("{x} is not the x of station {} ({xs})", k + 1)));
                }
            }
            if rows.len() != self.stations.len() {
                let ln = rows.last().map_or(0, |r| r.0);
                return Err(self.err(
                    ln,
                    key,
                    format!(
                        "{} {key} rows for {} stations (lateral and roll come together, one per station)",
                        rows.len(),
                        self.stations.len()
                    ),
                ));
            }
            out.push(rows.iter().map(|r| r.2.clone()).collect::<Vec<_>>());
        }
        let roll = out.pop().expect("two");
        let y = out.pop().expect("two");
        Ok(Some(Lateral { y, roll }))
    }

    fn finish(self) -> Result<ModalModel> {
        let freq = self.freq.clone().ok_or_else(|| self.err(0, "frequency_hz", "missing".into()))?;
        let zeta = self.zeta.clone().ok_or_else(|| self.err(0, "damping_ratio", "missing".into()))?;
        let lateral = self.lateral()?;
        let m = ModalModel {
            name: self.name.unwrap_or_else(|| String::from("modal model")),
            omega: freq.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect(),
            zeta,
            stations: self.stations,
            phi: self.phi,
            slope: if self.interp == Some(Interpolation::Hermite) { Some(self.slope) } else { None },
            points: self.points,
            lateral,
        };
        m.validate(self.file)?;
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_round_trip_is_exact() {
        let b = BeamModel::simply_supported(30.0, 10, 2e10, 5000.0).unwrap();
        let m = ModalModel::from_beam("t", &b, 4, &ModalDamping::RayleighFirstLast(0.02)).unwrap();
        let back = ModalModel::parse(&m.to_text(), "mem").unwrap();
        assert_eq!(m, back);
    }

    #[test]
    fn errors_name_line_and_field() {
        let bad = "vbi-modal,1\ninterpolation,linear\nfrequency_hz,3.0\ndamping_ratio,0.02\nstation,0,0\nstation,-1,0.1\n";
        let e = ModalModel::parse(bad, "b.modal.csv").unwrap_err().to_string();
        assert!(e.contains("b.modal.csv:6") && e.contains("station.x"), "{e}");
        let bad = "vbi-modal,1\ninterpolation,linear\nfrequency_hz,3.0\ndamping_ratio,1.5\n";
        let e = ModalModel::parse(bad, "b").unwrap_err().to_string();
        assert!(e.contains("b:4") && e.contains("damping_ratio[1]"), "{e}");
        let bad = "vbi-modal,1\ninterpolation,linear\nfrequency_hz,abc\n";
        assert!(ModalModel::parse(bad, "b").unwrap_err().to_string().contains("b:3"));
        assert!(ModalModel::parse("", "b").is_err());
    }

    fn with_lateral() -> ModalModel {
        let text = "vbi-modal,1\ninterpolation,linear\nfrequency_hz,2.0,3.0\ndamping_ratio,0.01,0.02\n\
                    station,0,0,0\nstation,10,1e-3,2e-3\nstation,20,0,0\n\
                    lateral,0,0,0\nlateral,10,4e-3,-1e-3\nlateral,20,0,0\nroll,0,0,0\nroll,10,1e-4,5e-4\nroll,20,0,0\n";
        ModalModel::parse(text, "l.modal.csv").unwrap()
    }

    #[test]
    fn lateral_rows_round_trip_and_interpolate_linearly() {
        let m = with_lateral();
        assert_eq!(m.components(), 3);
        assert_eq!(ModalModel::parse(&m.to_text(), "mem").unwrap(), m);
        let mut out = [0.0; 6];
        assert!(m.shapes_at_near(5.0, &mut 0, &mut out));
        let want = [0.5e-3, 1e-3, 2e-3, -0.5e-3, 0.5e-4, 2.5e-4];
        for (a, b) in out.iter().zip(want) {
            assert!((a - b).abs() < 1e-18, "{out:?}");
        }
        let mut one = [0.0; 2];
        assert!(m.component_at(15.0, 2, &mut one));
        assert!((one[0] - 0.5e-4).abs() < 1e-18 && (one[1] - 2.5e-4).abs() < 1e-18);
        assert!(!m.shapes_at_near(25.0, &mut 0, &mut out) && out.iter().all(|v| *v == 0.0));
    }

    #[test]
    fn lateral_rows_must_match_the_stations() {
        let base = "vbi-modal,1\ninterpolation,linear\nfrequency_hz,2.0\ndamping_ratio,0.01\nstation,0,0\nstation,10,1e-3\n";
        let e = ModalModel::parse(&format!("{base}lateral,0,0\nlateral,9,1\nroll,0,0\nroll,10,0\n"), "f").unwrap_err().to_string();
        assert!(e.contains("f:8") && e.contains("lateral.x"), "{e}");
        let e = ModalModel::parse(&format!("{base}lateral,0,0\nlateral,10,1\n"), "f").unwrap_err().to_string();
        assert!(e.contains("roll") && e.contains("0 roll rows for 2 stations"), "{e}");
        let e = ModalModel::parse(&format!("{base}lateral,0,0,1\n"), "f").unwrap_err().to_string();
        assert!(e.contains("f:7") && e.contains("lateral"), "{e}");
    }

    #[test]
    fn hermite_interpolation_reproduces_beam_mode() {
        // first mode of a simply supported beam ≈ sin(πx/L) scaled; interpolated shape is smooth
        let b = BeamModel::simply_supported(20.0, 8, 1e10, 3000.0).unwrap();
        let m = ModalModel::from_beam("t", &b, 1, &ModalDamping::Constant(0.01)).unwrap();
        let mut v = [0.0];
        m.shape_at(10.0, &mut v);
        let amp = v[0];
        for x in [1.3, 4.4, 7.9, 13.1] {
            m.shape_at(x, &mut v);
            let s = (std::f64::consts::PI * x / 20.0).sin() * amp;
            assert!((v[0] - s).abs() < 2e-3 * amp, "x={x}: {} vs {s}", v[0]);
        }
        assert!(!m.shape_at(-0.5, &mut v) && v[0] == 0.0);
    }

    #[test]
    fn curvature_of_the_first_mode_is_minus_k_squared_times_the_shape() {
        // φ = A sin(πx/L) → φ″ = −(π/L)² φ; the cubic elements' curvature error is O(h²), at
        // the nodes (π h/L)²/12 = 2.06e-3 for 20 elements (measured: 2.05e-3; 5e-4 inside)
        let l = 20.0;
        let b = BeamModel::simply_supported(l, 20, 1e10, 3000.0).unwrap();
        let m = ModalModel::from_beam("t", &b, 1, &ModalDamping::Constant(0.01)).unwrap();
        let (mut v, mut c) = ([0.0], [0.0]);
        let k2 = (std::f64::consts::PI / l).powi(2);
        for x in [10.0, 5.0, 7.3] {
            m.shape_at(x, &mut v);
            assert!(m.curvature_at(x, &mut c));
            assert!((c[0] + k2 * v[0]).abs() < 1.5 * 2.06e-3 * k2 * v[0].abs(), "x={x}: {} vs {}", c[0], -k2 * v[0]);
        }
        assert!(!m.curvature_at(25.0, &mut c) && c[0] == 0.0);
    }
}
