//! Calibration of a 3D frame model against measured modes (seed ch. 6), and the loop beyond it.
//!
//! **Residuals.** The model's modes are computed (shift-invert Lanczos, `n_modes`) and read at the
//! model's sensors of the same names as the data's, in every direction the data measure (lateral
//! and vertical alike — the relative sign between them matters in a torsional mode). Modes are
//! paired one-to-one by MAC; each pair contributes its frequency residual `(f − f_m)/σ_f` and its
//! shape residuals `(αφ − φ_m)/σ_φ` with the least-squares scale α, where the data give no
//! uncertainties σ_f = 0.5 % of f_m and σ_φ = 2 % of the mode's peak component (the 2D loop's
//! defaults). χ² is their sum of squares.
//!
//! **Stage 1 (the seed's update).** The densities of two element groups (the seed: lower and
//! upper elements, bounds 12150–27850 and 7850–15850 kg/m³) fitted by Differential Evolution with
//! NP = 15 (DE/rand/1/bin, F = 0.7, CR = 0.9, the stopping rule of [`crate::optimize`]).
//!
//! **Stage 2 (the loop).** Candidate effects the densities cannot represent, each refitted together
//! with the densities and scored by BIC = χ² + k ln ν (ν residuals, k parameters): the far-end
//! support as a hinge instead of a roller (no parameter), non-structural mass per metre on the
//! track-carrying group (the seed's missing masses, §5.3: rails, sleepers, fastenings — near the
//! centreline, so they lower the lateral and vertical modes more than the torsional one), the
//! effective axial stiffness of the riveted angle bracing (a factor on its E, G: connection slip
//! and eccentricity make it uncertain; it governs the torsional and lateral modes), and
//! combinations. The best is kept if it lowers the BIC by more
//! than [`crate::explain::MIN_GAIN`]; the report gives every candidate's χ² and BIC.
use crate::compare::{pair_modes, Pair};
use crate::error::{Result, UpdateError};
use crate::measured::ModalData;
use crate::model::{DEFAULT_SIGMA_F, DEFAULT_SIGMA_PHI};
use crate::optimize::{minimize, DeOptions};
use vbi_frame::{Frame, FrameSpec};

/// A parameter of the 3D update.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum FrameParam {
    /// Density of an element group (kg/m³).
    Density {
        /// Group names (one density for all of them).
        groups: Vec<String>,
        /// Bounds.
        lo: f64,
        /// Bounds.
        hi: f64,
    },
    /// Factor on E and G of a group's members.
    Stiffness {
        /// Group names.
        groups: Vec<String>,
        /// Bounds.
        lo: f64,
        /// Bounds.
        hi: f64,
    },
    /// Non-structural mass per metre on a group's members (kg/m).
    AddedMass {
        /// Group names (the same mass per metre on each).
        groups: Vec<String>,
        /// Bounds.
        lo: f64,
        /// Bounds.
        hi: f64,
    },
}

impl FrameParam {
    fn bounds(&self) -> (f64, f64) {
        match self {
            FrameParam::Density { lo, hi, .. } | FrameParam::AddedMass { lo, hi, .. } | FrameParam::Stiffness { lo, hi, .. } => (*lo, *hi),
        }
    }
    /// A label like `density(lower)`.
    pub fn label(&self) -> String {
        match self {
            FrameParam::Density { groups, .. } => format!("density({}) kg/m3", groups.join("+")),
            FrameParam::AddedMass { groups, .. } => format!("added_mass({}) kg/m", groups.join("+")),
            FrameParam::Stiffness { groups, .. } => format!("stiffness({})", groups.join("+")),
        }
    }
}

/// A candidate model variant.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Variant {
    /// Name.
    pub name: String,
    /// Far-end support a hinge (else as in the file).
    pub far_hinge: bool,
    /// Parameters fitted.
    pub params: Vec<FrameParam>,
}

/// The result of one fit.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FrameFit {
    /// The variant.
    pub variant: Variant,
    /// Fitted values, one per parameter.
    pub values: Vec<f64>,
    /// Paired modes at the optimum.
    pub pairs: Vec<Pair>,
    /// χ².
    pub chi2: f64,
    /// BIC.
    pub bic: f64,
    /// Objective evaluations.
    pub evaluations: usize,
}

/// The whole calibration.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FrameReport {
    /// The model as given.
    pub initial: FrameFit,
    /// Stage 1: the seed's two densities.
    pub seed_update: FrameFit,
    /// Stage 2 candidates.
    pub candidates: Vec<FrameFit>,
    /// The model kept (stage 1 or the best candidate).
    pub chosen: FrameFit,
    /// Number of residuals ν.
    pub nu: usize,
}

/// Apply a variant with parameter values to a copy of the base model.
pub fn apply(base: &FrameSpec, v: &Variant, x: &[f64]) -> Result<FrameSpec> {
    let mut m = base.clone();
    for (p, &val) in v.params.iter().zip(x) {
        let (FrameParam::Density { groups, .. } | FrameParam::AddedMass { groups, .. } | FrameParam::Stiffness { groups, .. }) = p;
        for group in groups {
            let g = m.group(group).ok_or_else(|| {
                UpdateError::Invalid(vbi_fe::InvalidValue {
                    field: "group".into(),
                    value: group.clone(),
                    reason: format!("no group '{group}' in {}", base.file),
                })
            })?;
            match p {
                FrameParam::Density { .. } => m.groups[g].density = val,
                FrameParam::AddedMass { .. } => m.groups[g].added_mass = val,
                FrameParam::Stiffness { .. } => m.groups[g].stiffness = val,
            }
        }
    }
    if v.far_hinge {
        m.set_supports_at(m.x_range().1, [true, true, true, false, false, false]);
    }
    Ok(m)
}

/// The shapes of computed modes at the data's sensors (`[mode][sensor]`, in the data's order),
/// matched by sensor name; a data sensor the model lacks is an error naming it.
pub fn shapes_at_data(fr: &Frame, md: &vbi_frame::Modes, data: &ModalData) -> Result<Vec<Vec<f64>>> {
    if md.len() < data.n_modes() {
        return Err(UpdateError::Mode {
            mode: md.len() + 1,
            reason: format!(
                "the model has {} modes and the data {}: each measured mode needs a model mode to pair with (compute at least {})",
                md.len(),
                data.n_modes(),
                data.n_modes()
            ),
        });
    }
    let rows = fr.sensor_shapes(md);
    let idx: Vec<usize> = data
        .sensors
        .iter()
        .map(|s| {
            fr.model.sensors.iter().position(|x| x.name == s.name).ok_or_else(|| {
                UpdateError::Invalid(vbi_fe::InvalidValue {
                    field: "sensor".into(),
                    value: s.name.clone(),
                    reason: format!("the model {} has no sensor of this name", fr.model.file),
                })
            })
        })
        .collect::<Result<_>>()?;
    Ok((0..md.len()).map(|j| idx.iter().map(|&k| rows[k][j]).collect()).collect())
}

/// Computed modes paired with the measured ones by MAC at the data's sensors (see module docs).
pub fn pair_with_data(fr: &Frame, md: &vbi_frame::Modes, data: &ModalData) -> Result<Vec<Pair>> {
    let shapes = shapes_at_data(fr, md, data)?;
    Ok(residuals(&md.frequencies_hz(), &shapes, data).1)
}

/// Model modes at the data's sensors: (frequencies Hz, `shapes[mode][sensor]` in data order).
pub fn predict(model: &FrameSpec, data: &ModalData, n_modes: usize) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let fr = Frame::new(model.clone())?;
    // one Lanczos run: the measured modes are global and well separated (a repeated eigenvalue
    // among them would need the checking runs of `Frame::modes`)
    let md = fr.modes_with(&vbi_frame::lanczos::Options { max_runs: 1, ..vbi_frame::lanczos::Options::new(n_modes) })?;
    let shapes = shapes_at_data(&fr, &md, data)?;
    Ok((md.frequencies_hz(), shapes))
}

/// Residuals and pairs (see module docs).
pub fn residuals(f: &[f64], shapes: &[Vec<f64>], data: &ModalData) -> (Vec<f64>, Vec<Pair>) {
    let n = data.n_modes();
    let meas: Vec<Vec<f64>> = (0..n).map(|k| data.shapes.iter().map(|row| row[k]).collect()).collect();
    let pairs = pair_modes(&data.frequency_hz, &meas, f, shapes);
    let mut r = Vec::new();
    for p in &pairs {
        let sf = data.frequency_sigma_hz.as_ref().map(|s| s[p.measured]).unwrap_or(DEFAULT_SIGMA_F * p.f_measured);
        r.push((p.f_model - p.f_measured) / sf);
        let (a, b) = (&shapes[p.model], &meas[p.measured]);
        let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
        let num: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        let den: f64 = a.iter().map(|x| x * x).sum::<f64>().max(f64::MIN_POSITIVE);
        let alpha = num / den;
        for (s, (x, y)) in a.iter().zip(b).enumerate() {
            let sig = data.shape_sigma.as_ref().map(|ss| ss[s][p.measured]).unwrap_or(DEFAULT_SIGMA_PHI * peak);
            r.push((alpha * x - y) / sig);
        }
    }
    (r, pairs)
}

/// Number of residuals for the data.
pub fn n_residuals(data: &ModalData) -> usize {
    data.n_modes() * (1 + data.sensors.len())
}

fn evaluate(base: &FrameSpec, v: &Variant, x: &[f64], data: &ModalData, n_modes: usize) -> Result<(f64, Vec<Pair>)> {
    let m = apply(base, v, x)?;
    let (f, s) = predict(&m, data, n_modes)?;
    let (r, pairs) = residuals(&f, &s, data);
    Ok((r.iter().map(|r| r * r).sum(), pairs))
}

/// Fit one variant by DE (NP = 15); a variant without parameters is evaluated once.
pub fn fit(base: &FrameSpec, v: &Variant, data: &ModalData, n_modes: usize, seed: u64, max_generations: usize) -> Result<FrameFit> {
    let nu = n_residuals(data) as f64;
    let (x, evaluations) = if v.params.is_empty() {
        (vec![], 1)
    } else {
        let (lo, hi): (Vec<f64>, Vec<f64>) = v.params.iter().map(FrameParam::bounds).unzip();
        let opt = DeOptions { np: 15, seed, max_generations, ..DeOptions::default() };
        let r = minimize(|p: &[f64]| evaluate(base, v, p, data, n_modes).map(|e| e.0).unwrap_or(f64::INFINITY), &lo, &hi, &opt)?;
        (r.x, r.evaluations)
    };
    let (chi2, pairs) = evaluate(base, v, &x, data, n_modes)?;
    let bic = chi2 + v.params.len() as f64 * nu.ln();
    Ok(FrameFit { variant: v.clone(), values: x, pairs, chi2, bic, evaluations })
}

/// Groups and bounds of a [`calibrate`] run.
#[derive(Debug, Clone)]
pub struct Setup {
    /// Groups of the "lower elements" density and its bounds (kg/m³).
    pub lower: (Vec<String>, f64, f64),
    /// Groups of the "upper elements" density and its bounds (kg/m³).
    pub upper: (Vec<String>, f64, f64),
    /// Groups that may carry added (track) mass, and its upper bound (kg/m per member line).
    pub track: (Vec<String>, f64),
    /// Groups whose effective stiffness may differ from the material's, and the factor's bounds.
    pub stiffness: (Vec<String>, f64, f64),
    /// Lowest density in stage 2 (the material's, kg/m³).
    pub material_density: f64,
    /// Modes computed per evaluation.
    pub n_modes: usize,
    /// DE generation budget per fit.
    pub max_generations: usize,
}

impl Setup {
    /// The seed's update on the Pontelagoscuro frame: lower = lower chords, floor beams, lower
    /// stringers (12150–27850 kg/m³), upper = upper chords and struts (7850–15850 kg/m³); track
    /// mass on the stringers up to 3000 kg/m each; the bracing's effective stiffness 0.25–4 × steel.
    pub fn pontelagoscuro() -> Self {
        Setup {
            lower: (vec!["lower".into(), "stringer".into()], 12150.0, 27850.0),
            upper: (vec!["upper".into()], 7850.0, 15850.0),
            track: (vec!["stringer".into()], 3000.0),
            stiffness: (vec!["bracing".into()], 0.25, 4.0),
            material_density: 7850.0,
            n_modes: 6,
            max_generations: 60,
        }
    }
}

/// The seed's two-density update, then the loop over the stage-2 candidates (see module docs).
/// Stage 2 relaxes the densities' lower bounds to the material's: the seed's raised densities stand
/// in for missing non-structural mass, which stage 2 may model as such.
pub fn calibrate(base: &FrameSpec, data: &ModalData, s: &Setup) -> Result<FrameReport> {
    let nu = n_residuals(data);
    let (n_modes, gens) = (s.n_modes, s.max_generations);
    let initial = fit(base, &Variant { name: "as built (file)".into(), far_hinge: false, params: vec![] }, data, n_modes, 1, gens)?;
    let dens = |relaxed: bool| {
        let lo = |b: f64| if relaxed { s.material_density.min(b) } else { b };
        vec![
            FrameParam::Density { groups: s.lower.0.clone(), lo: lo(s.lower.1), hi: s.lower.2 },
            FrameParam::Density { groups: s.upper.0.clone(), lo: lo(s.upper.1), hi: s.upper.2 },
        ]
    };
    let seed_update =
        fit(base, &Variant { name: "two densities (seed)".into(), far_hinge: false, params: dens(false) }, data, n_modes, 1, gens)?;
    let mass = FrameParam::AddedMass { groups: s.track.0.clone(), lo: 0.0, hi: s.track.1 };
    let stiff = FrameParam::Stiffness { groups: s.stiffness.0.clone(), lo: s.stiffness.1, hi: s.stiffness.2 };
    let with = |extra: &[&FrameParam]| {
        let mut v = dens(true);
        v.extend(extra.iter().map(|p| (*p).clone()));
        v
    };
    let variants = [
        Variant { name: "far support a hinge".into(), far_hinge: true, params: dens(false) },
        Variant { name: "track mass".into(), far_hinge: false, params: with(&[&mass]) },
        Variant { name: "bracing stiffness".into(), far_hinge: false, params: with(&[&stiff]) },
        Variant { name: "track mass + bracing stiffness".into(), far_hinge: false, params: with(&[&mass, &stiff]) },
        Variant { name: "far hinge + track mass + bracing stiffness".into(), far_hinge: true, params: with(&[&mass, &stiff]) },
    ];
    let mut candidates = Vec::new();
    for v in &variants {
        candidates.push(fit(base, v, data, n_modes, 2, gens)?);
    }
    let best = candidates.iter().min_by(|a, b| a.bic.total_cmp(&b.bic)).cloned();
    let chosen = match best {
        Some(b) if b.bic < seed_update.bic - crate::explain::MIN_GAIN => b,
        _ => seed_update.clone(),
    };
    Ok(FrameReport { initial, seed_update, candidates, chosen, nu })
}
