//! The loop on passage records: align them with the declared model, read the residual's
//! wavelength signature, scan it for rail dips (`crate::track_scan`), narrow the effects by what
//! was found, run the explain loop (`crate::explain::select`) on the passages as its target, and
//! report the residuals before and after. The method is documented in `crate::passage` (records,
//! alignment, simulation) and `crate::explain` (the choice of effects).
use crate::compare::spectrum_at;
use crate::effects::Effect;
use crate::error::{Result, UpdateError};
use crate::explain::Target;
use crate::model::BeamWithEffects;
use crate::passage::{align, passage_modal, Alignment, PassageTarget, Record};

/// Every record checked against the bridge and aligned with the declared model.
fn aligned(records: &[Record], declared: &BeamWithEffects) -> Result<Vec<Alignment>> {
    let span = declared.base.span;
    let mut aligned = Vec::new();
    for r in records {
        // a frame's channels were placed by `FramePassage::new`; a beam's are at an x on it
        for (k, c) in r.channels.iter().enumerate().filter(|_| !declared.frame.as_ref().is_some_and(|f| f.has_nodes())) {
            let fail = |key: &str, why: String| UpdateError::file(&r.name, c.line_of(key), &format!("channel[{}].{key}", k + 1), why);
            if crate::passage::is_frame_channel(c) {
                let why =
                    format!("channel '{}' is placed on a frame (node, member, station, fibre_yz) but the model is not a frame", c.name);
                return Err(fail("channel", why));
            }
            if !(0.0..=span).contains(&c.x) {
                return Err(fail("x", format!("channel '{}' at x = {} m is outside the bridge [0, {span}] m", c.name, c.x)));
            }
        }
        aligned.push(align(declared, r)?);
    }
    Ok(aligned)
}

/// Each channel's noise of a record: where it came from and its σ (SI).
#[derive(Debug, Clone, serde::Serialize)]
pub struct ChannelNoise {
    /// Record.
    pub record: String,
    /// Channel.
    pub channel: String,
    /// σ (SI).
    pub sigma: f64,
    /// Where it came from.
    pub source: crate::noise::NoiseSource,
    /// RMS residual of the declared model in units of σ.
    pub ratio_before: f64,
    /// RMS residual of the final model in units of σ.
    pub ratio_after: f64,
    /// The channel's range (max − min, SI), for residuals in % of it.
    pub range: f64,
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
    /// Mode pairs of the declared and the final model, when modes were fitted with the passages.
    pub mode_pairs: Option<ModePairs>,
    /// Residuals ν (the passages' samples, and the modes' residuals when given).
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
    /// Each channel's noise, its source and the residual against it.
    pub noise: Vec<ChannelNoise>,
    /// Whether the final model reaches the data.
    pub adequacy: crate::explain::Adequacy,
    /// What the reader must know: active bounds of the alignment, missing models.
    pub warnings: Vec<String>,
    /// Effects found, with fitted values.
    pub effects: Vec<(String, String, Vec<crate::explain::FittedParam>)>,
    /// Whether each is unique.
    pub unique: Vec<bool>,
    /// Per effect found, why its value is a finding to question, or `None`.
    pub questioned: Vec<Option<String>>,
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

/// Each channel's noise against the residuals before and after, and the warnings: the
/// alignments' active bounds, and strain channels a global beam cannot reach.
fn noise_and_warnings(
    target: &PassageTarget,
    rms_before: &[(String, String, f64)],
    rms_after: &[(String, String, f64)],
) -> (Vec<ChannelNoise>, Vec<String>) {
    let mut noise = Vec::new();
    let (mut k, mut warnings) = (0, Vec::new());
    for (rec, al) in &target.records {
        for w in &al.warnings {
            if !warnings.contains(w) {
                warnings.push(w.clone());
            }
        }
        for (c, ch) in rec.channels.iter().enumerate() {
            let sigma = crate::passage::sigma_of(rec, c);
            let v = &rec.values[c];
            let range = v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min);
            noise.push(ChannelNoise {
                record: rec.name.clone(),
                channel: ch.name.clone(),
                sigma,
                source: rec.noise.get(c).copied().unwrap_or(crate::noise::NoiseSource::Default),
                ratio_before: rms_before[k].2 / sigma,
                ratio_after: rms_after[k].2 / sigma,
                range,
            });
            k += 1;
        }
    }
    // a strain gauge reads its member's local bending, which a global beam does not model
    let strained: Vec<String> = noise
        .iter()
        .zip(target.records.iter().flat_map(|(r, _)| r.channels.iter()))
        .filter(|(n, ch)| ch.quantity == crate::passage::Quantity::Strain && n.ratio_after > crate::explain::ADEQUATE_RATIO)
        .map(|(n, _)| format!("{} ({:.0}× the noise)", n.channel, n.ratio_after))
        .collect();
    if !strained.is_empty() {
        warnings.push(format!(
            "strain channels {} stay above the noise: a gauge reads its own member's local bending (a stringer between floor beams, a \
             chord's panel), which a global beam lacks; a local model is missing, and a local stiffness effect fitted there is not damage",
            strained.join(", ")
        ));
    }
    (noise, warnings)
}

/// The track scan of the declared model's residual, when the library has track effects.
fn track_scan_of(
    target: &PassageTarget,
    declared: &BeamWithEffects,
    library: &[&dyn Effect],
    opt: &crate::explain::Options,
    timings: &mut Vec<crate::explain::Timing>,
) -> Result<Option<crate::track_scan::TrackScan>> {
    Ok(if library.iter().any(|e| e.track()) {
        if let Some(pr) = opt.progress {
            pr("scanning the residual for rail dips");
        }
        let clock = std::time::Instant::now();
        let s = crate::track_scan::scan(target, declared)?;
        timings.push(("track scan".into(), clock.elapsed().as_secs_f64(), 0));
        Some(s)
    } else {
        None
    })
}

/// Passage records and measured modes as one [`Target`]: χ² is the sum, the modes' residuals
/// independent (τ = 1), pooled with the passages' correlation by their χ² (`crate::noise`).
struct WithModes<'a, 'd> {
    passages: PassageTarget<'a>,
    modes: Option<&'d crate::measured::ModalData>,
}

impl Target for WithModes<'_, '_> {
    fn chi2(&self, model: &BeamWithEffects, p: &[f64]) -> f64 {
        self.passages.chi2(model, p) + self.modes.map_or(0.0, |d| crate::model::chi2(model, p, d))
    }
    fn accepts(&self, e: &dyn Effect) -> bool {
        self.passages.accepts(e)
    }
    fn observables(&self, model: &BeamWithEffects, p: &[f64]) -> Vec<(String, f64, f64)> {
        self.passages.observables(model, p)
    }
    fn refine(&mut self, model: &BeamWithEffects, p: &[f64]) -> Result<bool> {
        self.passages.refine(model, p)
    }
    fn evaluations(&self) -> usize {
        self.passages.evaluations()
    }
    fn chi2_profiled(&self, model: &BeamWithEffects, p: &[f64]) -> f64 {
        self.passages.chi2_profiled(model, p) + self.modes.map_or(0.0, |d| crate::model::chi2(model, p, d))
    }
    fn noise_scale_uncertainty(&self) -> f64 {
        self.passages.noise_scale_uncertainty()
    }
    fn correlation_time(&self, model: &BeamWithEffects, p: &[f64]) -> f64 {
        let tau = self.passages.correlation_time(model, p);
        let Some(d) = self.modes else { return tau };
        let (xp, xm) = (self.passages.chi2(model, p), crate::model::chi2(model, p, d));
        if !(xp + xm > 0.0 && (xp + xm).is_finite()) {
            return tau;
        }
        (xp * tau + xm) / (xp + xm)
    }
}

/// Mode pairs (measured against the model) of the declared and the final model, when modal data
/// were given with the passages.
pub type ModePairs = (Vec<crate::compare::Pair>, Vec<crate::compare::Pair>);

/// The loop on passage records: align them with the declared model, then add effects (structural
/// and track) as for modal data ([`crate::explain::select`]).
pub fn explain_passages(
    records: &[Record],
    base: &vbi_fe::spec::BeamSpec,
    library: &[Box<dyn Effect>],
    opt: &crate::explain::Options,
) -> Result<PassageReport> {
    explain_passages_with_modes(records, None, base, library, opt)
}

/// [`explain_passages`] with measured modes fitted in the same run (their χ² added to the
/// passages'; a measured frequency fixes the stiffness-to-mass ratio the passages alone may
/// leave open).
pub fn explain_passages_with_modes(
    records: &[Record],
    modes: Option<&crate::measured::ModalData>,
    base: &vbi_fe::spec::BeamSpec,
    library: &[Box<dyn Effect>],
    opt: &crate::explain::Options,
) -> Result<PassageReport> {
    if let Some(d) = modes {
        crate::model::check(d, base)?;
    }
    let library: Vec<&dyn Effect> = library.iter().map(|e| e.as_ref()).collect();
    run(records, modes, &BeamWithEffects::declared(base), &library, opt)
}

/// The loop on passages with a frame as the declared bridge (`crate::frame_passage`): the
/// effects of `library` that apply to a frame (the rail profile, damping, suspensions) and the
/// frame's own (its `vary` lines).
pub fn explain_passages_on_frame(
    records: &[Record],
    frame: crate::frame_passage::FramePassage,
    library: &[Box<dyn Effect>],
    opt: &crate::explain::Options,
) -> Result<PassageReport> {
    let frame = std::sync::Arc::new(frame);
    let own = frame.effects();
    let declared = crate::frame_passage::declared_model(frame)?;
    let library: Vec<&dyn Effect> = library.iter().chain(&own).map(|e| e.as_ref()).filter(|e| e.on_frame()).collect();
    run(records, None, &declared, &library, opt)
}

/// The loop on passages with a modal model file as the declared bridge (`crate::modal_file`):
/// the effects of `library` that apply to a bridge given by its modes (the rail profile, damping,
/// suspensions).
pub fn explain_passages_on_modal_file(
    records: &[Record],
    file: crate::modal_file::ModalFile,
    library: &[Box<dyn Effect>],
    opt: &crate::explain::Options,
) -> Result<PassageReport> {
    let declared = file.declared()?;
    let library: Vec<&dyn Effect> = library.iter().map(|e| e.as_ref()).filter(|e| e.on_frame()).collect();
    run(records, None, &declared, &library, opt)
}

/// [`explain_passages_with_modes`] on a declared beam, frame or modal model file.
fn run(
    records: &[Record],
    modes: Option<&crate::measured::ModalData>,
    declared: &BeamWithEffects,
    library: &[&dyn Effect],
    opt: &crate::explain::Options,
) -> Result<PassageReport> {
    let base = &declared.base;
    let mut timings: Vec<crate::explain::Timing> = Vec::new();
    let clock = std::time::Instant::now();
    let first = aligned(records, declared)?;
    // each channel's noise from the record where the sidecar does not declare it (crate::noise)
    let m1 = passage_modal(&declared.state(&[])?, records.iter().map(|r| r.dt).fold(f64::INFINITY, f64::min))?;
    let decay = m1.zeta[0] * m1.omega[0];
    let noisy: Vec<Record> = records.iter().zip(&first).map(|(r, a)| r.with_noise(a, base.span, decay)).collect();
    let target = PassageTarget::new(noisy.iter().zip(first).collect(), declared)?;
    timings.push(("alignment with the declared model, noise".into(), clock.elapsed().as_secs_f64(), 0));
    let clock = std::time::Instant::now();
    let first_alignments: Vec<(String, Alignment)> = target.records.iter().map(|(r, a)| (r.name.clone(), a.clone())).collect();
    let (residual_peaks, fixed_in_wavelength) = wavelength_signature(&target, declared)?;
    let rms_before = rms(&target, declared, &[])?;
    // diagnosis → the candidates: a residual fixed in wavelength points at periodic joints with
    // that spacing (or a multiple: λ is the fundamental of the pattern)
    let lambda = residual_peaks.first().map(|p| p.2).unwrap_or(f64::NAN);
    // where rail dips would explain the residual: a global scan, linear in the profile
    timings.push(("wavelength signature, residual RMS".into(), clock.elapsed().as_secs_f64(), 0));
    let track_scan = track_scan_of(&target, declared, library, opt, &mut timings)?;
    let ts = track_scan.as_ref();
    let hints = crate::effects::Hints {
        wavelength: fixed_in_wavelength.then_some(lambda),
        joints: ts.and_then(|t| t.joints.as_ref()).and_then(|j| Some((j.spacing?, j.first))),
        dip: ts.and_then(|t| t.dip.as_ref()).map(|d| d.first),
        resolution: ts.map(|t| (t.grid, t.stretch)),
        span: Some(base.span),
    };
    let hinted: Vec<Option<Box<dyn Effect>>> = library.iter().map(|e| e.with_hints(&hints)).collect();
    let lib: Vec<&dyn Effect> = library.iter().zip(&hinted).map(|(e, h)| h.as_deref().unwrap_or(*e)).collect();
    let library = &lib[..];
    // the loop re-aligns the records after each effect it adds (PassageTarget::refine) and refits
    let modal_nu = modes.map(|d| declared.predict(&[], d).map(|p| crate::model::residuals(&p, d).0.len())).transpose()?.unwrap_or(0);
    let mut both = WithModes { passages: target, modes };
    let nu = both.passages.n_residuals() + modal_nu;
    let mut sel = crate::explain::select(&mut both, nu, declared, library, opt)?;
    let target = both.passages;
    timings.append(&mut sel.timings);
    let clock = std::time::Instant::now();
    let fin = declared.with_effects(sel.chosen.iter().map(|&i| library[i]).collect());
    let alignments_final: Vec<(String, Alignment)> = target.records.iter().map(|(r, a)| (r.name.clone(), a.clone())).collect();
    let rms_after = rms(&target, &fin, &sel.params)?;
    let residual_series = series(&target, declared, &fin, &sel.params)?;
    let (noise, warnings) = noise_and_warnings(&target, &rms_before, &rms_after);
    let pairs = |m: &BeamWithEffects, p: &[f64], d: &crate::measured::ModalData| m.predict(p, d).map(|q| crate::model::residuals(&q, d).1);
    let mode_pairs = modes.map(|d| Ok::<_, crate::UpdateError>((pairs(declared, &[], d)?, pairs(&fin, &sel.params, d)?))).transpose()?;
    timings.push(("final residuals".into(), clock.elapsed().as_secs_f64(), 0));
    Ok(PassageReport {
        alignments: first_alignments,
        alignments_final,
        mode_pairs,
        n_residuals: nu,
        chi2_before: sel.chi2_before,
        chi2_after: sel.chi2_after,
        rms_before,
        rms_after,
        residual_peaks,
        fixed_in_wavelength,
        track_scan,
        noise,
        adequacy: sel.adequacy.clone(),
        warnings,
        effects: crate::explain::fitted(&sel, library),
        unique: sel.unique.clone(),
        questioned: sel.questioned.clone(),
        steps: sel.steps,
        timings,
        residual_series,
    })
}
