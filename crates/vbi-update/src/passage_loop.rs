//! The loop on passage records: align them with the declared model, read the residual's
//! wavelength signature, scan it for rail dips (`crate::track_scan`), narrow the effects by what
//! was found, run the explain loop (`crate::explain::select`) on the passages as its target, and
//! report the residuals before and after. The method is documented in `crate::passage` (records,
//! alignment, simulation) and `crate::explain` (the choice of effects).
use crate::compare::spectrum_at;
use crate::effects::Effect;
use crate::error::{Result, UpdateError};
use crate::model::BeamWithEffects;
use crate::passage::{align, passage_modal, Alignment, PassageTarget, Record};

/// Every record checked against the bridge and aligned with the declared model.
fn aligned<'a>(records: &'a [Record], base: &vbi_fe::spec::BeamSpec, declared: &BeamWithEffects) -> Result<PassageTarget<'a>> {
    let mut aligned = Vec::new();
    for r in records {
        if let Some(c) = r.channels.iter().find(|c| !(0.0..=base.span).contains(&c.x)) {
            let k = r.channels.iter().position(|d| d.name == c.name).unwrap_or(0);
            return Err(UpdateError::file(
                &r.name,
                0,
                &format!("channel[{}].x", k + 1),
                format!("channel '{}' at x = {} m is outside the bridge [0, {}] m", c.name, c.x, base.span),
            ));
        }
        aligned.push((r, align(declared, r)?));
    }
    PassageTarget::new(aligned, declared)
}

/// The residual series of every channel before and after: (record, channel, dt, before, after).
fn series(target: &PassageTarget, declared: &BeamWithEffects, fin: &BeamWithEffects, p: &[f64]) -> Result<Vec<ResidualSeries>> {
    let (before, after) = (target.residuals(declared, &[])?, target.residuals(fin, p)?);
    let mut residual_series = Vec::new();
    for ((rb, ra), (rec, _)) in before.into_iter().zip(after).zip(&target.records) {
        for ((b, a), ch) in rb.into_iter().zip(ra).zip(&rec.channels) {
            residual_series.push((rec.name.clone(), ch.name.clone(), rec.dt, b, a));
        }
    }
    Ok(residual_series)
}

/// Per record `(speed m/s, frequency Hz, wavelength m)` of the common residual peak, and whether it
/// is fixed in wavelength.
pub type Signature = (Vec<(f64, f64, f64)>, bool);

/// The wavelength signature of the declared model's residual. Per record, the amplitude spectrum
/// `Aᵢ` of the residual of the first channel (Hann window, evaluated on fine grids), with the
/// declared bridge's natural frequencies (±10 %) masked: a residual there is structural, fixed in
/// Hz. Across the records: `S_λ(λ) = Πᵢ Aᵢ(vᵢ/λ)` (content common in wavelength) against
/// `S_f(f) = Πᵢ Aᵢ(f)` (common in frequency), normalised by each spectrum's mean. The residual is
/// **fixed in wavelength** when there are ≥ 2 records at speeds ≥ 10 % apart and the peak of `S_λ`
/// exceeds that of `S_f` — a track irregularity's signature. Returns per record
/// `(speed, frequency of λ* there, λ*)` and the verdict.
pub fn wavelength_signature(target: &PassageTarget, declared: &BeamWithEffects) -> Result<Signature> {
    let res = target.residuals(declared, &[])?;
    let modal = passage_modal(&declared.state(&[])?, target.dt())?;
    let natural: Vec<f64> = modal.omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect();
    let masked = |f: f64| natural.iter().any(|n| (f / n - 1.0).abs() <= 0.1) || f < 0.5;
    let lambdas: Vec<f64> = (0..400).map(|k| 2.0 * (20.0f64).powf(k as f64 / 399.0)).collect(); // 2 … 40 m
    let freqs: Vec<f64> = (0..).map(|k| 0.5 + 0.02 * k as f64).take_while(|f| *f < 20.0).collect();
    let (mut s_l, mut s_f) = (vec![1.0; lambdas.len()], vec![1.0; freqs.len()]);
    for (r, (rec, al)) in res.iter().zip(&target.records) {
        let fl: Vec<f64> = lambdas.iter().map(|l| al.speed / l).collect();
        let mut al_amp = spectrum_at(&r[0], rec.dt, &fl);
        let mut f_amp = spectrum_at(&r[0], rec.dt, &freqs);
        for (a, f) in al_amp.iter_mut().zip(&fl).chain(f_amp.iter_mut().zip(&freqs)) {
            if masked(*f) || *f >= 0.25 / rec.dt {
                *a = 0.0;
            }
        }
        let mean = |v: &[f64]| (v.iter().sum::<f64>() / v.len() as f64).max(f64::MIN_POSITIVE);
        let (ml, mf) = (mean(&al_amp), mean(&f_amp));
        for (s, a) in s_l.iter_mut().zip(&al_amp) {
            *s *= a / ml;
        }
        for (s, a) in s_f.iter_mut().zip(&f_amp) {
            *s *= a / mf;
        }
    }
    let k = (0..s_l.len()).fold(0, |b, i| if s_l[i] > s_l[b] { i } else { b });
    let lambda = lambdas[k];
    let peak_f = s_f.iter().copied().fold(0.0, f64::max);
    let speeds: Vec<f64> = target.records.iter().map(|(_, a)| a.speed).collect();
    let spread = speeds.iter().copied().fold(f64::MIN, f64::max) / speeds.iter().copied().fold(f64::MAX, f64::min) - 1.0;
    let fixed = speeds.len() >= 2 && spread >= 0.1 && s_l[k] > peak_f;
    Ok((speeds.iter().map(|v| (*v, v / lambda, lambda)).collect(), fixed))
}

/// A residual time series of one channel: (record, channel, dt, declared model, final model).
pub type ResidualSeries = (String, String, f64, Vec<f64>, Vec<f64>);

/// The outcome of [`explain_passages`].
#[derive(Debug, Clone, serde::Serialize)]
pub struct PassageReport {
    /// Alignment of each record (speed, x₀, arrival) with the declared model (used for the fits).
    pub alignments: Vec<(String, Alignment)>,
    /// Alignment again with the model found after each effect added (the declared model's error
    /// biases the first one); the parameters are refitted on it.
    pub alignments_final: Vec<(String, Alignment)>,
    /// Residuals ν.
    pub n_residuals: usize,
    /// χ² of the declared model.
    pub chi2_before: f64,
    /// χ² of the final model.
    pub chi2_after: f64,
    /// RMS residual per record and channel, declared model: (record, channel, rms).
    pub rms_before: Vec<(String, String, f64)>,
    /// The same, final model.
    pub rms_after: Vec<(String, String, f64)>,
    /// Dominant residual peak per record: (speed m/s, frequency Hz, wavelength m).
    pub residual_peaks: Vec<(f64, f64, f64)>,
    /// Whether the residual is fixed in wavelength across speeds (a track effect's signature).
    pub fixed_in_wavelength: bool,
    /// The track scan of the declared model's residual (when the library has track effects).
    pub track_scan: Option<crate::track_scan::TrackScan>,
    /// Effects found, with fitted values.
    pub effects: Vec<(String, String, Vec<crate::explain::FittedParam>)>,
    /// Whether each is unique.
    pub unique: Vec<bool>,
    /// The steps.
    pub steps: Vec<crate::explain::Step>,
    /// Wall time of each stage: (what, seconds, χ² evaluations).
    pub timings: Vec<crate::explain::Timing>,
    /// Residual time series per record and channel.
    #[serde(skip)]
    pub residual_series: Vec<ResidualSeries>,
}

fn rms(target: &PassageTarget, model: &BeamWithEffects, p: &[f64]) -> Result<Vec<(String, String, f64)>> {
    let res = target.residuals(model, p)?;
    Ok(res
        .iter()
        .zip(&target.records)
        .flat_map(|(rr, (rec, _))| {
            rr.iter()
                .zip(&rec.channels)
                .map(|(r, c)| (rec.name.clone(), c.name.clone(), (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt()))
        })
        .collect())
}

/// The loop on passage records: align them with the declared model, then add effects (structural
/// and track) as for modal data ([`crate::explain::select`]).
pub fn explain_passages(
    records: &[Record],
    base: &vbi_fe::spec::BeamSpec,
    library: &[Box<dyn Effect>],
    opt: &crate::explain::Options,
) -> Result<PassageReport> {
    let declared = BeamWithEffects { base: base.clone(), effects: vec![] };
    let mut timings: Vec<crate::explain::Timing> = Vec::new();
    let clock = std::time::Instant::now();
    let target = aligned(records, base, &declared)?;
    timings.push(("alignment with the declared model".into(), clock.elapsed().as_secs_f64(), 0));
    let clock = std::time::Instant::now();
    let first_alignments: Vec<(String, Alignment)> = target.records.iter().map(|(r, a)| (r.name.clone(), a.clone())).collect();
    let (residual_peaks, fixed_in_wavelength) = wavelength_signature(&target, &declared)?;
    let rms_before = rms(&target, &declared, &[])?;
    // diagnosis → the candidates: a residual fixed in wavelength points at periodic joints with
    // that spacing (or a multiple: λ is the fundamental of the pattern)
    let lambda = residual_peaks.first().map(|p| p.2).unwrap_or(f64::NAN);
    // where rail dips would explain the residual: a global scan, linear in the profile
    timings.push(("wavelength signature, residual RMS".into(), clock.elapsed().as_secs_f64(), 0));
    let track_scan = if library.iter().any(|e| e.track()) {
        if let Some(pr) = opt.progress {
            pr("scanning the residual for rail dips");
        }
        let clock = std::time::Instant::now();
        let s = crate::track_scan::scan(&target, &declared)?;
        timings.push(("track scan".into(), clock.elapsed().as_secs_f64(), 0));
        Some(s)
    } else {
        None
    };
    let ts = track_scan.as_ref();
    let hints = crate::effects::Hints {
        wavelength: fixed_in_wavelength.then_some(lambda),
        joints: ts.and_then(|t| t.joints.as_ref()).and_then(|j| Some((j.spacing?, j.first))),
        dip: ts.and_then(|t| t.dip.as_ref()).map(|d| d.first),
        resolution: ts.map(|t| (t.grid, t.stretch)),
        span: Some(base.span),
    };
    let hinted: Vec<Option<Box<dyn Effect>>> = library.iter().map(|e| e.with_hints(&hints)).collect();
    let lib: Vec<&dyn Effect> = library.iter().zip(&hinted).map(|(e, h)| h.as_deref().unwrap_or(e.as_ref())).collect();
    let library = &lib[..];
    // the loop re-aligns the records after each effect it adds (PassageTarget::refine) and refits
    let mut target = target;
    let nu = target.n_residuals();
    let mut sel = crate::explain::select(&mut target, nu, base, library, opt)?;
    timings.append(&mut sel.timings);
    let clock = std::time::Instant::now();
    let fin = BeamWithEffects { base: base.clone(), effects: sel.chosen.iter().map(|&i| library[i]).collect() };
    let alignments_final: Vec<(String, Alignment)> = target.records.iter().map(|(r, a)| (r.name.clone(), a.clone())).collect();
    let rms_after = rms(&target, &fin, &sel.params)?;
    let residual_series = series(&target, &declared, &fin, &sel.params)?;
    timings.push(("final residuals".into(), clock.elapsed().as_secs_f64(), 0));
    Ok(PassageReport {
        alignments: first_alignments,
        alignments_final,
        n_residuals: target.n_residuals(),
        chi2_before: sel.chi2_before,
        chi2_after: sel.chi2_after,
        rms_before,
        rms_after,
        residual_peaks,
        fixed_in_wavelength,
        track_scan,
        effects: crate::explain::fitted(&sel, library),
        unique: sel.unique.clone(),
        steps: sel.steps,
        timings,
        residual_series,
    })
}
