//! Passage records: a train crossing the bridge, sampled channels (displacement, acceleration,
//! strain) — read, checked, aligned with the declared model, and fitted by the explain loop.
//!
//! ## Files (`docs/measured-data.md`)
//! A CSV (`time,<channel>,…`, one row per sample, uniform sampling) and a TOML sidecar:
//! ```toml
//! data = "passage1.csv"            # relative to the sidecar
//! estimate_speed = false           # true: the speed is only nominal, estimate it (±5 %)
//! [train]
//! name = "ec1-9"                   # catalogue name or train CSV file
//! model = "sprung-mass"            # vehicle model
//! speed_kmh = 120.0
//! # x0 = -10.0                     # first axle at t = 0 (m); absent: the arrival is estimated
//! [[channel]]
//! name = "w_mid"                   # CSV column
//! x = 29.7                         # m from the left support
//! quantity = "displacement"        # displacement | acceleration | strain
//! unit = "m"                       # displacement: m, mm, µm (um); acceleration: m/s2 (m/s²), g;
//!                                  # strain: - (or strain), µε (ue, microstrain)
//! sigma = 2e-5                     # noise, in the channel's unit, > 0 (default: 2 % of the peak)
//! offset = true                    # an unknown constant offset (estimated)
//! # drift = true                   # an unknown linear drift (offset + slope, estimated)
//! # drift_order = 3                # a smooth drift: a polynomial of this degree (2 to 6)
//! # fibre = 1.2                    # strain: distance of the gauge below the neutral axis (m)
//! ```
//! and, at the top level, optionally `quiet = [[0.0, 2.5], [40.0, 42.0]]` (times in the CSV's
//! clock, s, when the bridge is known to be at rest: each at least a second, inside the record;
//! the channels' noise is estimated there, `crate::noise`) and `resample = true` (a record whose
//! sampling has gaps or jitter is interpolated linearly onto its median step, instead of
//! refused) and `window = [5.0, 40.0]` (the analysis window, the CSV's clock: the samples outside
//! it are dropped; the model starts at rest at its start, so it must begin before the train
//! reaches the bridge; quiet segments must lie inside it).
//!
//! **Drift.** A channel's drift is a polynomial in time fitted with the model by least squares:
//! degree 0 with `offset`, 1 with `drift`, `drift_order` for a smooth drift such as a gauge's
//! thermal ramp before the train and its decaying tail after. A polynomial of degree k over a
//! record of duration T follows features of about T/k; the train's passage lasts at least
//! `L_train / v`, so a degree above `T v / (2 L_train)` (or 6) could take the response itself
//! for drift and is refused.
//!
//! Values (and `sigma`) are converted to SI on reading (`g` = 9.806 65 m/s²); any other unit is
//! refused, as are a `sigma` that is not a positive number and a direction other than vertical
//! (the passage model is the 2D beam). Errors name the sidecar, the line and the field.
//!
//! **Direction of travel.** `[train] direction = "right-to-left"` declares a train crossing from
//! x = L towards x = 0 (default `"left-to-right"`). Its passage is simulated in the mirrored frame
//! (`x → L − x`: the same modes, their shapes and the rail profile seen from the other end), so
//! that one-sided effects (a spring at the left support, a dip at 20 m) stay where they are when
//! records of both directions are fitted together; the channels stay at their declared `x`. Its
//! `x0` and alignment are along the direction of travel: `x0 = −5` is 5 m before the support it
//! enters over (the right one).
//!
//! ## Alignment before effects
//! Real records give only a nominal speed and no arrival time, and carry offsets. With the
//! declared model: (1) the response to the train arriving at x = 0 at t = 0 is simulated once;
//! the arrival time τ is the shift (searched over the whole record as far as it holds 90 % of the
//! response, coarse to fine, refined by a parabola through the neighbours) that minimises the
//! residual seen through a moving average over two periods of the model's fundamental mode (the
//! quasi-static response, which the train's position decides, rather than dynamics an undeclared
//! effect may add), each offset channel's offset solved by least squares; an arrival at an end of
//! the search is reported as a warning; (2) with
//! `estimate_speed`, the speed by a golden-section search in ±5 % of the nominal one, τ found
//! again at each trial speed; (3) the train's first-axle position at t = 0 is then `x₀ = −v τ`.
//! Channels with `drift` get an offset and a linear drift; the alignment solves their offset
//! only (a drift would trade against the arrival time), the fits both.
//!
//! **The arrival as a nuisance parameter.** The alignment above is good to a fraction of a
//! sample (at 25 m/s and 200 Hz one sample is 12.5 cm of track), while a dip's position or a
//! joint spacing is fitted to fractions of a millimetre: an arrival held fixed biases them and
//! leaves their uncertainty too small. So after each effect the loop adds (`Target::refine`) the
//! arrival is refined on the full χ² with the model found (up to [`ALIGN_ROUNDS`] Gauss–Newton
//! steps in the first-axle position), the effects are refitted on χ² with every estimated
//! arrival minimised out (linearly about the alignment, jointly with the channels' offsets and
//! drifts; two simulations per record per evaluation, `Target::chi2_profiled`), and their
//! uncertainties come from the curvature of that profiled χ².
//!
//! ## Simulation
//! The model's beam reduced to the declared spec's modes (`[beam].modes`) up to the record's band
//! [`RECORD_BAND`]` / dt` (0.4 of the sampling rate, where acquisition systems' anti-aliasing
//! filters start to cut; the Nyquist frequency is 0.5) — a record cannot show a mode above it,
//! and the step below would have to resolve it for nothing — with the spec's damping (`kind = "constant"`: the ratio for
//! every mode; `"rayleigh"`: the ratio at the first and last FE frequency; the ratio the state's,
//! i.e. the spec's or a damping effect's), the train with the default suspension data scaled by
//! the state's suspension factors (stiffness, damping), with the model's rail profile.
//!
//! **The integration step is the model's, not the record's.** Newmark's average acceleration
//! lengthens a mode's period by `(ωh)²/12` of it, so at the record's step (5 ms at 200 Hz) a
//! 53 Hz mode is integrated with `ωh` = 1.7 — its period 23 % long and the accelerations far off
//! (the issue that found it measured 70 % RMS). The passage is stepped at `h = dt/s`, `s` the
//! least integer with `h ≤ T/`[`STEPS_PER_PERIOD`] for the highest frequency of the bridge's
//! modes and of the vehicles' own modes within the band (a period error ≤ 1.3 % on it, less on
//! every lower mode), and sampled at the record's times (every `s`-th step). As the modes kept
//! lie within the band, `s ≤ 7`. Planar vehicles go through
//! [`crate::stepper`]; the others, and any case it refuses, through the core's monolithic solver
//! (`vbi_core::solve::monolithic_passage`, equal to the co-simulation to ≤ 1e-6,
//! tests/tests/cosim.rs). Channels: `w = Σ φⱼ(x) qⱼ`, `a = Σ φⱼ(x) q̈ⱼ`, strain
//! `ε = −e Σ φⱼ″(x) qⱼ` (e below the neutral axis; sagging curvature w″ < 0 with w downward gives
//! tension at the bottom).
use crate::effects::Effect;
use crate::error::{Result, UpdateError};
use crate::explain::Target;
use crate::measured::Direction;
use crate::model::{BeamWithEffects, ModelState};
use crate::noise::NoiseSource;
use std::path::{Path, PathBuf};
use vbi_core::solve::{monolithic_passage, Crossing, ModalBridge, Passage};
use vbi_core::train::Train;
use vbi_core::vehicle::VehicleModelKind;
use vbi_fe::modal::ModalModel;

/// Most Gauss–Newton steps of the continuous alignment on the full χ² (module docs).
pub const ALIGN_ROUNDS: usize = 4;

/// Newmark steps per period of the highest frequency a passage resolves (module docs).
pub const STEPS_PER_PERIOD: f64 = 16.0;

/// Modes reported as separating measurements (their frequencies, by a modal test).
const OBSERVED_MODES: usize = 4;

/// The band a record is trusted in, as a fraction of its sampling rate: an acquisition system's
/// anti-aliasing filter passes up to about 0.4–0.45 `f_s` (the Nyquist frequency is 0.5 `f_s`).
pub const RECORD_BAND: f64 = 0.4;

/// The passage modal model of a state for records sampled every `dt`: the declared spec's modes
/// up to the record's band `RECORD_BAND / dt` (at least one), with the state's damping (module
/// docs).
pub fn passage_modal(st: &ModelState, dt: f64) -> Result<ModalModel> {
    if let Some(fr) = &st.frame {
        return Ok(fr.modal(st, dt)?.0);
    }
    let all = ModalModel::from_beam("passage", &st.beam, st.modes, &st.modal_damping()?)?;
    let band = 2.0 * std::f64::consts::PI * RECORD_BAND / dt;
    let keep = all.omega.iter().filter(|w| **w <= band).count().max(1);
    Ok(all.first_modes(keep))
}

/// The vehicles' natural circular frequencies (rad/s): `K φ = ω² M φ` with the diagonal M.
fn vehicle_omegas(veh: &vbi_core::vehicle::LinearVehicle) -> Vec<f64> {
    let n = veh.m.nrows();
    if n == 0 || (0..n).any(|i| veh.m[(i, i)].is_nan() || veh.m[(i, i)] <= 0.0) {
        return vec![];
    }
    let s: Vec<f64> = (0..n).map(|i| 1.0 / veh.m[(i, i)].sqrt()).collect();
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| 0.5 * (veh.k[(i, j)] + veh.k[(j, i)]) * s[i] * s[j]);
    a.symmetric_eigenvalues().iter().map(|l| l.max(0.0).sqrt()).collect()
}

/// Steps per sample of a passage on `modal` with `veh`, sampled every `dt` (module docs).
pub fn substeps(modal: &ModalModel, veh: &vbi_core::vehicle::LinearVehicle, dt: f64) -> usize {
    let band = 2.0 * std::f64::consts::PI * RECORD_BAND / dt;
    let top = modal.omega.iter().copied().chain(vehicle_omegas(veh)).filter(|w| *w <= band).fold(0.0f64, f64::max);
    if !(top > 0.0 && dt > 0.0) {
        return 1;
    }
    let h_max = 2.0 * std::f64::consts::PI / (top * STEPS_PER_PERIOD);
    ((dt / h_max) * (1.0 - 1e-12)).ceil().clamp(1.0, 8.0) as usize
}

pub use crate::noise::DEFAULT_SIGMA;

/// What a channel measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Quantity {
    /// Displacement (m, downward).
    Displacement,
    /// Acceleration (m/s², downward).
    Acceleration,
    /// Axial strain at a fibre (tension positive).
    Strain,
}

fn vertical() -> Direction {
    Direction::Vertical
}

/// One channel of a record.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// CSV column.
    pub name: String,
    /// Position along the track (m): a beam model's channels (a frame's are at a `node` or a
    /// `member`; absent: NaN).
    #[serde(default = "no_position")]
    pub x: f64,
    /// Direction (a 2D model: vertical).
    #[serde(default = "vertical")]
    pub direction: Direction,
    /// Quantity.
    pub quantity: Quantity,
    /// Unit: as written in the sidecar (see the module docs for those known); SI (m, m/s2, -)
    /// once the record is read, its values converted.
    pub unit: String,
    /// Noise standard deviation.
    pub sigma: Option<f64>,
    /// An unknown constant offset.
    #[serde(default)]
    pub offset: bool,
    /// An unknown linear drift (with an offset): `a + b t` estimated by least squares.
    #[serde(default)]
    pub drift: bool,
    /// A smooth drift: a polynomial of this degree in time (module docs, *drift*).
    #[serde(default)]
    pub drift_order: Option<usize>,
    /// Strain gauges: distance below the neutral axis (m).
    #[serde(default)]
    pub fibre: f64,
    /// Frame models: the node of a displacement or acceleration channel (`crate::frame_passage`).
    #[serde(default)]
    pub node: Option<String>,
    /// Frame models: the member of a strain gauge.
    #[serde(default)]
    pub member: Option<String>,
    /// Frame models: the gauge's station along its member, a fraction of its length from its
    /// first node (default 0.5).
    #[serde(default)]
    pub station: Option<f64>,
    /// Frame models: the gauge's fibre `[y, z]` in the member section's axes (m).
    #[serde(default)]
    pub fibre_yz: Option<[f64; 2]>,
    /// The sidecar's lines of this channel's keys (for errors found once the model is known).
    #[serde(skip)]
    pub lines: Vec<(String, usize)>,
}

fn no_position() -> f64 {
    f64::NAN
}

/// The key of a frame channel's output point in a frame's modal model (`None` for a beam
/// channel).
pub(crate) fn point_key(c: &Channel) -> Option<String> {
    if let Some(n) = &c.node {
        return Some(format!("node {n} {:?}", c.direction));
    }
    let m = c.member.as_ref()?;
    let [y, z] = c.fibre_yz.unwrap_or([f64::NAN; 2]);
    Some(format!("member {m} at {} fibre ({y}, {z})", c.station.unwrap_or(0.5)))
}

/// Whether a channel is placed on a frame (a node or a member) rather than at an `x` of a beam.
pub fn is_frame_channel(c: &Channel) -> bool {
    c.node.is_some() || c.member.is_some() || c.station.is_some() || c.fibre_yz.is_some()
}

/// The train of a record.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainSpec {
    /// Catalogue name or CSV file.
    pub name: String,
    /// Vehicle model.
    pub model: VehicleModelKind,
    /// Speed (km/h), nominal unless `estimate_speed` is false.
    pub speed_kmh: f64,
    /// First axle at t = 0 (m); absent: estimated. Along the direction of travel, from the
    /// support the train enters over (module docs, *direction of travel*).
    pub x0: Option<f64>,
    /// Which way the train crosses.
    #[serde(default)]
    pub direction: Travel,
}

impl TrainSpec {
    /// The train `name` (catalogue or file) as `model`, crossing left to right at `speed_kmh`,
    /// its arrival to be estimated.
    pub fn new(name: &str, model: VehicleModelKind, speed_kmh: f64) -> Self {
        Self { name: name.into(), model, speed_kmh, x0: None, direction: Travel::LeftToRight }
    }
}

/// Which way a train crosses the bridge.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Travel {
    /// From x = 0 towards x = L.
    #[default]
    LeftToRight,
    /// From x = L towards x = 0.
    RightToLeft,
}

/// The modal model and the rail profile in the frame the train runs in: as declared for a train
/// running left to right; mirrored (`x → L − x`) for one running right to left, so that every
/// train enters at 0 of its own frame. The modal coordinates are the same in both frames, so the
/// channels (at their declared places) read them through the declared model.
pub(crate) fn travel_frame<'m>(
    modal: &'m ModalModel,
    profile: &'m vbi_core::track::Profile,
    rec: &Record,
    span: f64,
) -> (std::borrow::Cow<'m, ModalModel>, std::borrow::Cow<'m, vbi_core::track::Profile>) {
    use std::borrow::Cow;
    match rec.train_spec.direction {
        Travel::LeftToRight => (Cow::Borrowed(modal), Cow::Borrowed(profile)),
        Travel::RightToLeft => (Cow::Owned(modal.mirrored(span)), Cow::Owned(profile.mirrored(span))),
    }
}

impl Channel {
    /// A beam channel at `x` (m): vertical, its noise read from the record, no offset or drift.
    pub fn at(name: &str, x: f64, quantity: Quantity, unit: &str) -> Self {
        Channel {
            name: name.into(),
            x,
            direction: Direction::Vertical,
            quantity,
            unit: unit.into(),
            sigma: None,
            offset: false,
            drift: false,
            drift_order: None,
            fibre: 0.0,
            node: None,
            member: None,
            station: None,
            fibre_yz: None,
            lines: vec![],
        }
    }

    /// The sidecar line of one of this channel's keys (its table's line, or 0 when not read from
    /// a sidecar).
    pub fn line_of(&self, key: &str) -> usize {
        self.lines.iter().find(|(k, _)| k == key).or_else(|| self.lines.first()).map_or(0, |l| l.1)
    }

    /// The degree of the drift polynomial fitted with the model: `None` for none, 0 for an
    /// offset, 1 for a linear drift, or `drift_order` (module docs, *drift*).
    pub fn trend_order(&self) -> Option<usize> {
        self.drift_order.or(if self.drift {
            Some(1)
        } else if self.offset {
            Some(0)
        } else {
            None
        })
    }
}

/// The highest `drift_order` a record admits, at most (module docs, *drift*).
pub const MAX_DRIFT_ORDER: usize = 6;

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Sidecar {
    data: PathBuf,
    #[serde(default)]
    estimate_speed: bool,
    #[serde(default)]
    quiet: Vec<[f64; 2]>,
    #[serde(default)]
    window: Option<[f64; 2]>,
    #[serde(default)]
    resample: bool,
    train: TrainSpec,
    channel: Vec<Channel>,
}

/// A passage record.
#[derive(Debug, Clone)]
pub struct Record {
    /// Name (the sidecar file).
    pub name: String,
    /// Sampling step (s).
    pub dt: f64,
    /// The CSV's time of the first sample (s): the model's t = 0.
    pub t0: f64,
    /// Samples per channel.
    pub values: Vec<Vec<f64>>,
    /// Channels.
    pub channels: Vec<Channel>,
    /// Train as declared.
    pub train_spec: TrainSpec,
    /// The train.
    pub train: Train,
    /// Estimate the speed.
    pub estimate_speed: bool,
    /// Declared quiet segments, as sample ranges `[a, b)` (module docs).
    pub quiet: Vec<(usize, usize)>,
    /// Where each channel's noise came from (`crate::noise`): declared until estimated.
    pub noise: Vec<crate::noise::NoiseSource>,
}

impl Record {
    /// Read a sidecar and its CSV (paths in the sidecar are relative to it).
    pub fn from_file(sidecar: &Path) -> Result<Self> {
        let name = sidecar.display().to_string();
        let text = vbi_io::read_text(sidecar, vbi_io::MAX_TEXT_BYTES)?;
        let mut sc: Sidecar = vbi_io::parse_toml(&text).map_err(|(line, field, msg)| UpdateError::file(&name, line, &field, msg))?;
        let base = sidecar.parent().unwrap_or(Path::new("."));
        for (k, c) in sc.channel.iter_mut().enumerate() {
            let line = |key: &str| channel_line(&text, k, key);
            let fail = |key: &str, reason: String| UpdateError::file(&name, line(key), &format!("channel[{}].{key}", k + 1), reason);
            c.lines = ["channel", "x", "node", "member", "station", "fibre_yz", "direction", "quantity"]
                .iter()
                .map(|key| (key.to_string(), line(if *key == "channel" { "\u{0}" } else { key })))
                .collect();
            let on_frame = is_frame_channel(c);
            if c.direction != Direction::Vertical && c.node.is_none() {
                return Err(fail(
                    "direction",
                    format!(
                        "'{}': a beam's channels (at an x) are vertical; a frame's displacement or acceleration at a `node` may be lateral or longitudinal",
                        direction_name(c.direction)
                    ),
                ));
            }
            let scale = unit_scale(c.quantity, &c.unit).map_err(|why| fail("unit", why))?;
            if let Some(s) = c.sigma {
                if !(s.is_finite() && s > 0.0) {
                    return Err(fail("sigma", format!("{s}: the noise must be a positive number (in {})", c.unit)));
                }
                c.sigma = Some(s * scale);
            }
            if !c.x.is_finite() && !on_frame {
                return Err(fail("x", "no position: a beam's channel needs `x` (a frame's: `node` or `member`)".into()));
            }
        }
        let csv_path = base.join(&sc.data);
        let csv = vbi_io::read_text(&csv_path, vbi_io::MAX_TEXT_BYTES)
            .map_err(|e| UpdateError::file(&name, vbi_io::toml_key_line(&text, "data"), "data", e.to_string()))?;
        let train_file = base.join(&sc.train.name);
        let train = if train_file.is_file() {
            Train::from_file(&train_file)?
        } else {
            Train::catalogue(&sc.train.name).map_err(|e| {
                UpdateError::file(
                    &name,
                    vbi_io::toml_key_line(&text, "train.name"),
                    "train.name",
                    format!("{e} (nor a train file beside the sidecar)"),
                )
            })?
        };
        let mut rec =
            Self::parse_with(&csv, &csv_path.display().to_string(), sc.channel, sc.train, train, sc.estimate_speed, &name, sc.resample)?;
        if let Some(w) = sc.window {
            rec.crop(w).map_err(|why| UpdateError::file(&name, vbi_io::toml_key_line(&text, "window"), "window", why))?;
        }
        rec.check_drift_orders(&name, &text)?;
        rec.quiet = quiet_ranges(&sc.quiet, rec.t0, rec.dt, rec.values[0].len())
            .map_err(|why| UpdateError::file(&name, vbi_io::toml_key_line(&text, "quiet"), "quiet", why))?;
        Ok(rec)
    }

    /// A record of `n` zero samples every `dt` s on `channels` (SI, their noise as declared):
    /// one a model fills ([`simulate`]) or a caller writes into.
    pub fn blank(name: &str, dt: f64, n: usize, channels: Vec<Channel>, train_spec: TrainSpec, train: Train) -> Self {
        Self {
            name: name.into(),
            dt,
            t0: 0.0,
            values: vec![vec![0.0; n]; channels.len()],
            channels,
            train_spec,
            train,
            estimate_speed: false,
            quiet: vec![],
            noise: vec![],
        }
    }

    /// Keep the samples within the analysis window `[a, b]` (the CSV's clock, s): at least 16
    /// samples inside the record. A declared `x0` (the first axle at the record's first time)
    /// moves with the window's start, along the direction of travel.
    fn crop(&mut self, [a, b]: [f64; 2]) -> std::result::Result<(), String> {
        let n = self.values[0].len();
        let (ia, ib) = sample_range(a, b, self.t0, self.dt, n)?;
        if ib < ia + 16 {
            return Err(format!("[{a}, {b}] s holds {} samples; at least 16 are needed", ib.saturating_sub(ia)));
        }
        for v in &mut self.values {
            *v = v[ia..ib].to_vec();
        }
        let shift = ia as f64 * self.dt;
        if let Some(x0) = self.train_spec.x0.as_mut() {
            *x0 += self.train_spec.speed_kmh / 3.6 * shift;
        }
        self.t0 += shift;
        Ok(())
    }

    /// Each channel's `drift_order` against what the record supports (module docs, *drift*).
    fn check_drift_orders(&self, name: &str, text: &str) -> Result<()> {
        let duration = self.dt * (self.values[0].len() - 1) as f64;
        let speed = self.train_spec.speed_kmh / 3.6;
        let supported = ((duration * speed / (2.0 * self.train.length.max(1.0))).floor() as usize).clamp(1, MAX_DRIFT_ORDER);
        for (k, c) in self.channels.iter().enumerate() {
            if let Some(o) = c.drift_order {
                if !(2..=supported).contains(&o) {
                    let why = if o < 2 {
                        format!("{o}: a drift of degree 0 or 1 is `offset` or `drift`; drift_order is 2 to {MAX_DRIFT_ORDER}")
                    } else {
                        format!(
                            "{o}: above what the record supports ({supported}): {duration:.1} s of record and a {:.0} m train at {:.1} m/s \
                             (a degree above T·v/(2·L_train) can take the passage's response for drift)",
                            self.train.length, speed
                        )
                    };
                    return Err(UpdateError::file(
                        name,
                        channel_line(text, k, "drift_order"),
                        &format!("channel[{}].drift_order", k + 1),
                        why,
                    ));
                }
            }
        }
        Ok(())
    }

    /// From CSV text and the sidecar's content: the values are converted to SI by each channel's
    /// unit (`sigma` is taken as given, in SI: `from_file` converts it).
    pub fn parse(
        csv: &str,
        file: &str,
        channels: Vec<Channel>,
        train_spec: TrainSpec,
        train: Train,
        estimate_speed: bool,
        name: &str,
    ) -> Result<Self> {
        Self::parse_with(csv, file, channels, train_spec, train, estimate_speed, name, false)
    }

    /// [`Record::parse`], and with `resample` a record with gaps or jitter interpolated linearly
    /// onto its median step (module docs) instead of refused.
    #[allow(clippy::too_many_arguments)]
    pub fn parse_with(
        csv: &str,
        file: &str,
        channels: Vec<Channel>,
        train_spec: TrainSpec,
        train: Train,
        estimate_speed: bool,
        name: &str,
        resample: bool,
    ) -> Result<Self> {
        let err = |line: usize, field: &str, reason: String| UpdateError::file(file, line, field, reason);
        let mut lines = csv.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
        let (hl, header) = lines.next().ok_or_else(|| err(0, "header", "empty file".into()))?;
        let cols: Vec<&str> = header.split(',').map(str::trim).collect();
        if cols.first() != Some(&"time") {
            return Err(err(hl + 1, "header", "the first column must be 'time'".into()));
        }
        let idx: Vec<usize> = channels
            .iter()
            .map(|c| {
                cols.iter()
                    .position(|h| *h == c.name)
                    .ok_or_else(|| err(hl + 1, &c.name, "channel declared in the sidecar but not a column".into()))
            })
            .collect::<Result<_>>()?;
        let (mut t, mut values) = (Vec::new(), vec![Vec::new(); channels.len()]);
        // the line of each sample (errors found after reading name it)
        let mut rows: Vec<usize> = Vec::new();
        for (i, l) in lines {
            let v: Vec<&str> = l.split(',').map(str::trim).collect();
            let num = |k: usize| -> Result<f64> {
                let s = v.get(k).copied().unwrap_or("");
                let x: f64 = s.parse().map_err(|_| err(i + 1, cols[k], format!("'{s}' is not a number")))?;
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(err(i + 1, cols[k], format!("{x} is not finite")))
                }
            };
            let ti = num(0)?;
            if let Some(&last) = t.last() {
                if ti <= last {
                    return Err(err(i + 1, "time", format!("{ti} does not increase (previous {last})")));
                }
            }
            t.push(ti);
            rows.push(i + 1);
            for (c, &k) in idx.iter().enumerate() {
                values[c].push(num(k)?);
            }
        }
        if t.len() < 16 {
            return Err(err(hl + 1, "time", format!("{} samples; at least 16 are needed", t.len())));
        }
        if channels.is_empty() {
            return Err(UpdateError::file(name, 0, "channel", "no [[channel]] declared: a record needs at least one".into()));
        }
        let dt = sampling(file, &t, &rows, &mut values, resample)?;
        let t0 = t[0];
        if !(train_spec.speed_kmh.is_finite() && train_spec.speed_kmh >= 1.0 && train_spec.speed_kmh <= 1000.0) {
            return Err(UpdateError::file(
                name,
                0,
                "train.speed_kmh",
                format!("{} km/h: a train crosses at 1 to 1000 km/h", train_spec.speed_kmh),
            ));
        }
        let channels = to_si(channels, &mut values, name, file, &rows)?;
        let noise = channels.iter().map(|c| if c.sigma.is_some() { NoiseSource::Declared } else { NoiseSource::Default }).collect();
        Ok(Self { name: name.into(), dt, t0, values, channels, train_spec, train, estimate_speed, quiet: vec![], noise })
    }

    /// The record with each channel's noise that the sidecar does not declare estimated from the
    /// record (`crate::noise`), given its alignment, the span and the decay rate `ζω` (1/s) of
    /// the fundamental mode.
    pub fn with_noise(&self, al: &Alignment, span: f64, decay: f64) -> Record {
        let n = self.values[0].len();
        let sample = |t: f64| ((t / self.dt).floor().max(0.0) as usize).min(n);
        let min_len = (crate::noise::MIN_QUIET / self.dt).ceil() as usize;
        // before the first axle reaches x = 0; after the last has left and its vibration decayed
        let entry = sample(-al.x0 / al.speed - crate::noise::ENTRY_GUARD);
        // the first sample at or after the decay (the entry side rounds down, this one up)
        let exit = if decay > 0.0 {
            let t = (span + self.train.length - al.x0) / al.speed + 100f64.ln() / decay;
            ((t / self.dt).ceil().max(0.0) as usize).min(n)
        } else {
            n
        };
        let mut rec = self.clone();
        rec.noise.resize(self.channels.len(), NoiseSource::Default);
        for c in 0..self.channels.len() {
            if self.channels[c].sigma.is_some() {
                rec.noise[c] = NoiseSource::Declared;
                continue;
            }
            let seconds = |segs: &[(usize, usize)]| segs.iter().map(|(a, b)| (b - a) as f64 * self.dt).sum::<f64>();
            let found = if !self.quiet.is_empty() {
                crate::noise::segment_sigma(&self.values[c], &self.quiet)
                    .map(|s| (s.0, NoiseSource::Quiet { seconds: seconds(&self.quiet) }))
            } else if entry >= min_len {
                crate::noise::segment_sigma(&self.values[c], &[(0, entry)])
                    .map(|s| (s.0, NoiseSource::BeforeEntry { seconds: seconds(&[(0, entry)]) }))
            } else if n.saturating_sub(exit) >= min_len {
                crate::noise::segment_sigma(&self.values[c], &[(exit, n)])
                    .map(|s| (s.0, NoiseSource::AfterExit { seconds: seconds(&[(exit, n)]) }))
            } else {
                None
            };
            if let Some((s, src)) = found.filter(|f| f.0 > 0.0) {
                rec.channels[c].sigma = Some(s);
                rec.noise[c] = src;
            } else {
                rec.noise[c] = NoiseSource::Default;
            }
        }
        rec
    }
}

/// The record's step: uniform sampling checked ([`uniform_sampling`]) or, with `resample`, the
/// values interpolated linearly onto the median step.
fn sampling(file: &str, t: &[f64], rows: &[usize], values: &mut [Vec<f64>], resample: bool) -> Result<f64> {
    if resample {
        let step = median_step(t);
        let n = ((t[t.len() - 1] - t[0]) / step + 1e-9).floor() as usize + 1;
        // gaps are filled linearly; a record whose median step is far below its mean one is not
        // a record with gaps but an irregular one, and resampling it would invent most samples
        if n > 4 * t.len() {
            return Err(UpdateError::file(
                file,
                rows.first().copied().unwrap_or(0),
                "time",
                format!(
                    "resampling at the median step {step} s would give {n} samples from {}: the sampling is irregular, not gapped",
                    t.len()
                ),
            ));
        }
        for v in values.iter_mut() {
            *v = (0..n).map(|k| interpolate(t, v, t[0] + k as f64 * step)).collect();
        }
        Ok(step)
    } else {
        uniform_sampling(file, t, rows)?;
        Ok((t[t.len() - 1] - t[0]) / (t.len() - 1) as f64)
    }
}

/// The median step of increasing times.
fn median_step(t: &[f64]) -> f64 {
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    steps[steps.len() / 2]
}

/// Linear interpolation of `(t, v)` (increasing t) at `x`, held at the ends.
fn interpolate(t: &[f64], v: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|s| *s <= x);
    if k == 0 {
        return v[0];
    }
    if k >= t.len() {
        return v[v.len() - 1];
    }
    let w = (x - t[k - 1]) / (t[k] - t[k - 1]);
    v[k - 1] + w * (v[k] - v[k - 1])
}

/// Declared quiet segments (times in the CSV's clock) as sample ranges, or why they are refused.
fn quiet_ranges(segs: &[[f64; 2]], t0: f64, dt: f64, n: usize) -> std::result::Result<Vec<(usize, usize)>, String> {
    segs.iter()
        .enumerate()
        .map(|(k, &[a, b])| {
            let (ia, ib) = sample_range(a, b, t0, dt, n).map_err(|why| format!("segment {}: {why}", k + 1))?;
            if b - a < crate::noise::MIN_QUIET {
                return Err(format!(
                    "segment {}: [{a}, {b}] lasts {:.3} s; a quiet segment needs at least {} s",
                    k + 1,
                    b - a,
                    crate::noise::MIN_QUIET
                ));
            }
            Ok((ia, ib))
        })
        .collect()
}

/// The samples `[ia, ib)` within the times `[a, b]` (to a millionth of a step) of a record of `n`
/// samples from `t0` every `dt`, or why the interval is refused (not one, or outside the record).
fn sample_range(a: f64, b: f64, t0: f64, dt: f64, n: usize) -> std::result::Result<(usize, usize), String> {
    let end = t0 + dt * (n - 1) as f64;
    if !(a.is_finite() && b.is_finite() && b > a) {
        return Err(format!("[{a}, {b}] is not an interval of times"));
    }
    if a < t0 - 0.5 * dt || b > end + 0.5 * dt {
        return Err(format!("[{a}, {b}] s is outside the record [{t0}, {end}] s"));
    }
    let ia = ((a - t0) / dt - 1e-6).ceil().max(0.0) as usize;
    let ib = ((((b - t0) / dt + 1e-6).floor().max(0.0)) as usize + 1).min(n);
    Ok((ia, ib))
}

/// The values in SI, each channel's unit checked (`from_file` has named a bad one's line), its
/// unit then SI's.
fn to_si(channels: Vec<Channel>, values: &mut [Vec<f64>], name: &str, file: &str, rows: &[usize]) -> Result<Vec<Channel>> {
    let mut channels = channels;
    for (k, (c, v)) in channels.iter_mut().zip(values.iter_mut()).enumerate() {
        let s = unit_scale(c.quantity, &c.unit).map_err(|why| UpdateError::file(name, 0, &format!("channel[{}].unit", k + 1), why))?;
        v.iter_mut().for_each(|x| *x *= s);
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            let line = rows.get(i).copied().unwrap_or(0);
            return Err(UpdateError::file(file, line, &c.name, format!("not finite in SI ({} {} × {s})", v[i] / s, c.unit)));
        }
        c.unit = si_unit(c.quantity).into();
    }
    Ok(channels)
}

/// The sampling step is the median step (a gap does not shift it, as it shifts the mean); every
/// step must be within 0.1 % of it, and a step that is not is reported where it is (`rows`: the
/// line of each sample).
fn uniform_sampling(file: &str, t: &[f64], rows: &[usize]) -> Result<()> {
    let step = median_step(t);
    if let Some(k) = (1..t.len()).find(|&k| ((t[k] - t[k - 1]) / step - 1.0).abs() > 1e-3) {
        return Err(UpdateError::file(
            file,
            rows[k],
            "time",
            format!(
                "sampling is not uniform: {} s from t = {} to t = {} where the record's step is {step} s ({:.1} steps: a gap or a jitter; \
                 `resample = true` in the sidecar interpolates the record onto its step)",
                t[k] - t[k - 1],
                t[k - 1],
                t[k],
                (t[k] - t[k - 1]) / step
            ),
        ));
    }
    Ok(())
}

/// The factor from a channel's unit to SI (m, m/s², strain), or why the unit is refused.
pub fn unit_scale(q: Quantity, unit: &str) -> std::result::Result<f64, String> {
    let u = unit.trim();
    let s = match (q, u) {
        (Quantity::Displacement, "m") => 1.0,
        (Quantity::Displacement, "mm") => 1e-3,
        (Quantity::Displacement, "µm" | "um" | "μm") => 1e-6,
        (Quantity::Acceleration, "m/s2" | "m/s²" | "m/s^2") => 1.0,
        (Quantity::Acceleration, "g") => 9.806_65,
        (Quantity::Strain, "-" | "" | "strain" | "m/m") => 1.0,
        (Quantity::Strain, "µε" | "με" | "ue" | "microstrain") => 1e-6,
        _ => {
            let known = match q {
                Quantity::Displacement => "m, mm, µm",
                Quantity::Acceleration => "m/s2, g",
                Quantity::Strain => "-, µε",
            };
            return Err(format!("'{u}' is not a unit of {} the format knows ({known})", si_name(q)));
        }
    };
    Ok(s)
}

fn si_unit(q: Quantity) -> &'static str {
    match q {
        Quantity::Displacement => "m",
        Quantity::Acceleration => "m/s2",
        Quantity::Strain => "-",
    }
}

fn si_name(q: Quantity) -> &'static str {
    match q {
        Quantity::Displacement => "displacement",
        Quantity::Acceleration => "acceleration",
        Quantity::Strain => "strain",
    }
}

fn direction_name(d: Direction) -> &'static str {
    match d {
        Direction::Vertical => "vertical",
        Direction::Lateral => "lateral",
        Direction::Longitudinal => "longitudinal",
    }
}

/// The line of `key` in the `k`-th `[[channel]]` table of a sidecar (that table's header line
/// when the key is not written there; 1 when there is no such table).
fn channel_line(text: &str, k: usize, key: &str) -> usize {
    let mut seen = 0usize;
    let mut header = 0usize;
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if t.starts_with('[') {
            if header > 0 {
                break;
            }
            if t.replace(' ', "") == "[[channel]]" {
                seen += 1;
                if seen == k + 1 {
                    header = i + 1;
                }
            }
        } else if header > 0 && t.split('=').next().map(str::trim) == Some(key) {
            return i + 1;
        }
    }
    header.max(1)
}

/// Channel series of a model state for a train at `speed` with the first axle at `x0` (t = 0),
/// `n` samples at `dt`.
pub fn simulate(st: &ModelState, rec: &Record, speed: f64, x0: f64, n: usize) -> Result<Vec<Vec<f64>>> {
    let modal = passage_modal(st, rec.dt)?;
    simulate_modal(&modal, st, &st.profile, rec, speed, x0, n)
}

/// The train of a record as a linear vehicle, the suspensions scaled by the state's factors.
pub(crate) fn vehicle(st: &ModelState, rec: &Record) -> Result<vbi_core::vehicle::LinearVehicle> {
    let susp = vbi_core::vehicle::Suspensions::default();
    let (fk, fc) = st.suspension;
    let scale = |d: &vbi_core::vehicle::SuspensionData| vbi_core::vehicle::SuspensionData {
        kp: fk * d.kp,
        ks: fk * d.ks,
        cp: fc * d.cp,
        cs: fc * d.cs,
        ..*d
    };
    let susp = vbi_core::vehicle::Suspensions { locomotive: scale(&susp.locomotive), car: scale(&susp.car), wagon: scale(&susp.wagon) };
    Ok(rec.train_spec.model.model().build(&rec.train, &susp)?)
}

/// Per channel of a record, its modal coefficients and whether it reads accelerations (else
/// displacements): `w = Σ φⱼ qⱼ`, `a = Σ φⱼ q̈ⱼ`, `ε = −e Σ φⱼ″ qⱼ` (see module docs).
pub(crate) fn channel_coefficients(modal: &ModalModel, span: f64, rec: &Record) -> Result<Vec<(Vec<f64>, bool)>> {
    let nm = modal.n_modes();
    let (mut phi, mut pp, mut pm) = (vec![0.0; nm], vec![0.0; nm], vec![0.0; nm]);
    rec.channels
        .iter()
        .map(|c| {
            if let Some(key) = point_key(c) {
                // a frame's channel: the modal model's output point at its place
                let p = modal.points.iter().find(|p| p.name == key).ok_or_else(|| {
                    UpdateError::file(
                        &rec.name,
                        c.line_of("channel"),
                        &c.name,
                        "a frame's channel on a model that does not place it (a beam?)".into(),
                    )
                })?;
                return Ok((p.phi.clone(), c.quantity == Quantity::Acceleration));
            }
            if !(0.0..=span).contains(&c.x) {
                return Err(UpdateError::SensorOutside { sensor: c.name.clone(), x: c.x, span });
            }
            let h = span / 400.0;
            let coeff: Vec<f64> = match c.quantity {
                Quantity::Displacement | Quantity::Acceleration => {
                    modal.shape_at(c.x, &mut phi);
                    phi.clone()
                }
                Quantity::Strain => {
                    modal.shape_at(c.x, &mut phi);
                    modal.shape_at((c.x + h).min(span), &mut pp);
                    modal.shape_at((c.x - h).max(0.0), &mut pm);
                    (0..nm).map(|j| -c.fibre * (pp[j] - 2.0 * phi[j] + pm[j]) / (h * h)).collect()
                }
            };
            Ok((coeff, c.quantity == Quantity::Acceleration))
        })
        .collect()
}

/// [`simulate`] on a modal model already reduced from the state's beam (the track scan varies
/// only the rail profile). Planar vehicles with DOFs go through [`crate::stepper`] (the same
/// equations and scheme as the core's monolithic solver, by block elimination); the others, and
/// any case the stepper refuses, through the core's solver ([`simulate_modal_reference`]).
pub(crate) fn simulate_modal(
    modal: &ModalModel,
    st: &ModelState,
    profile: &vbi_core::track::Profile,
    rec: &Record,
    speed: f64,
    x0: f64,
    n: usize,
) -> Result<Vec<Vec<f64>>> {
    let (declared_modal, declared_profile) = (modal, profile);
    let coeff = channel_coefficients(modal, st.span, rec)?;
    let veh = vehicle(st, rec)?;
    let valid = speed.is_finite() && speed > 0.0 && rec.dt.is_finite() && rec.dt > 0.0 && x0.is_finite() && n >= 2;
    let (run_modal, run_profile) = travel_frame(modal, profile, rec, st.span);
    let (modal, profile) = (run_modal.as_ref(), run_profile.as_ref());
    if valid {
        let sub = substeps(modal, &veh, rec.dt);
        if let Ok(Some(planar)) = crate::stepper::Planar::new(modal, &veh, rec.dt / sub as f64) {
            let mut out = vec![vec![0.0; n]; coeff.len()];
            let rough = !profile.is_none();
            let ran = planar.run(
                1,
                (n - 1) * sub + 1,
                speed,
                x0,
                true,
                |_t, xs, loads| {
                    if rough {
                        for (i, &x) in xs.iter().enumerate() {
                            let (r, d, dd) = profile.eval(x);
                            loads.push(crate::stepper::ProfileLoad { col: 0, contact: i, r: (r, speed * d, speed * speed * dd) });
                        }
                    }
                },
                |step, _, q, qa| {
                    if step % sub != 0 {
                        return;
                    }
                    for (o, (c, acc)) in out.iter_mut().zip(&coeff) {
                        let src = if *acc { qa } else { q };
                        o[step / sub] = src.iter().zip(c).map(|(a, b)| a * b).sum();
                    }
                },
            );
            if ran.is_ok() && out.iter().flatten().all(|v| v.is_finite()) {
                return Ok(out);
            }
        }
    }
    simulate_modal_reference(declared_modal, st, declared_profile, rec, speed, x0, n)
}

/// [`simulate_modal`] through the core's monolithic solver (`vbi_core::solve::monolithic_passage`),
/// one Cholesky factorisation of the whole coupled matrix per step: the yardstick of the stepper.
#[doc(hidden)]
pub fn simulate_modal_reference(
    modal: &ModalModel,
    st: &ModelState,
    profile: &vbi_core::track::Profile,
    rec: &Record,
    speed: f64,
    x0: f64,
    n: usize,
) -> Result<Vec<Vec<f64>>> {
    let coeff = channel_coefficients(modal, st.span, rec)?;
    let veh = vehicle(st, rec)?;
    let sub = substeps(modal, &veh, rec.dt);
    let h = rec.dt / sub as f64;
    let cr = Crossing { speed, x0, dt: h, t_end: ((n - 1) * sub) as f64 * h, newmark: Default::default() };
    let (run_modal, run_profile) = travel_frame(modal, profile, rec, st.span);
    let passage = Passage { irregularity: run_profile.into_owned(), record_bridge: true, ..Passage::default() };
    let bridge = ModalBridge::new(run_modal.into_owned());
    let r = monolithic_passage(&bridge, &veh, &cr, 0.5 * st.span, &passage)?;
    Ok(coeff
        .iter()
        .map(|(c, acc)| {
            let src = if *acc { &r.bridge_a } else { &r.bridge_x };
            src.iter().step_by(sub).take(n).map(|q| q.iter().zip(c).map(|(a, b)| a * b).sum()).collect()
        })
        .collect())
}

/// [`simulate`] through the core's solver ([`simulate_modal_reference`]).
#[doc(hidden)]
pub fn simulate_reference(st: &ModelState, rec: &Record, speed: f64, x0: f64, n: usize) -> Result<Vec<Vec<f64>>> {
    let modal = passage_modal(st, rec.dt)?;
    simulate_modal_reference(&modal, st, &st.profile, rec, speed, x0, n)
}

/// The alignment of a record with the declared model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Alignment {
    /// Speed (m/s).
    pub speed: f64,
    /// First axle at t = 0 (m).
    pub x0: f64,
    /// Arrival at x = 0 (s), when estimated.
    pub arrival: Option<f64>,
    /// Bounds of the estimate that are active (the arrival at an end of the record, the speed at
    /// an end of its ±5 %): in words.
    pub warnings: Vec<String>,
}

/// A channel's noise: declared or estimated ([`Record::with_noise`]), else [`DEFAULT_SIGMA`] of
/// its range (max − min, which an offset does not change).
pub(crate) fn sigma_of(rec: &Record, c: usize) -> f64 {
    rec.channels[c]
        .sigma
        .unwrap_or_else(|| {
            let v = &rec.values[c];
            DEFAULT_SIGMA * (v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min))
        })
        .max(f64::MIN_POSITIVE)
}

/// `v` less the channel's drift polynomial fitted to it (module docs, *drift*).
pub(crate) fn detrend(ch: &Channel, v: &[f64]) -> Vec<f64> {
    match ch.trend_order() {
        Some(o) if o >= 2 => crate::noise::remove_polynomial(v, o),
        _ => {
            let (a, b) = trend(ch, v);
            v.iter().enumerate().map(|(k, x)| x - a - b * k as f64).collect()
        }
    }
}

/// The channel's estimated offset and drift per sample, `(a, b)`, for the differences `d` =
/// measured − model (least squares; zero where the channel declares neither; a smooth drift's
/// is [`detrend`]'s, this its offset and slope only).
pub(crate) fn trend(ch: &Channel, d: &[f64]) -> (f64, f64) {
    let n = d.len() as f64;
    if ch.trend_order().is_some_and(|o| o >= 1) {
        let (mk, md) = ((n - 1.0) / 2.0, d.iter().sum::<f64>() / n);
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (k, v) in d.iter().enumerate() {
            sxy += (k as f64 - mk) * (v - md);
            sxx += (k as f64 - mk).powi(2);
        }
        let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        (md - b * mk, b)
    } else if ch.trend_order() == Some(0) {
        (d.iter().sum::<f64>() / n, 0.0)
    } else {
        (0.0, 0.0)
    }
}

/// The records' and the simulation's channels seen through the alignment's moving average.
struct Smoothed {
    meas: Vec<Vec<f64>>,
    sim: Vec<Vec<f64>>,
    /// Per channel, the cumulative energy of the smoothed simulation (`cum[k] = Σ_{j<k} s_j²`).
    cum: Vec<Vec<f64>>,
}

/// A shift is searched only where the record holds at least this fraction of the simulated
/// response's energy: the train absent, or mostly past the record's end, is not an arrival.
pub const IN_RECORD: f64 = 0.9;

impl Smoothed {
    fn new(rec: &Record, sim: &[Vec<f64>], window: usize) -> Self {
        let sim: Vec<Vec<f64>> = sim.iter().map(|s| low_pass(s, window)).collect();
        let cum = sim
            .iter()
            .map(|s| {
                let mut c = vec![0.0; s.len() + 1];
                for (k, v) in s.iter().enumerate() {
                    c[k + 1] = c[k] + v * v;
                }
                c
            })
            .collect();
        Self { meas: rec.values.iter().map(|m| low_pass(m, window)).collect(), sim, cum }
    }

    /// Whether the record holds [`IN_RECORD`] of the response delayed by `shift` samples (the
    /// channels' energies pooled, each weighted by its 1/σ²: a long ringing tail on one channel
    /// does not hold the arrival back).
    fn inside(&self, rec: &Record, shift: usize) -> bool {
        let (mut total, mut kept) = (0.0, 0.0);
        for (c, (cum, m)) in self.cum.iter().zip(&self.meas).enumerate() {
            let w = 1.0 / sigma_of(rec, c).powi(2);
            total += w * cum[cum.len() - 1];
            kept += w * cum[m.len().saturating_sub(shift).min(cum.len() - 1)];
        }
        total.is_nan() || total <= 0.0 || kept >= IN_RECORD * total
    }

    /// χ² of the smoothed simulation delayed by `shift` samples (zero before) against the smoothed
    /// record, each offset channel's offset solved by least squares (the alignment solves
    /// offsets only: a drift would trade against the arrival time).
    fn chi2(&self, rec: &Record, shift: usize) -> f64 {
        let mut total = 0.0;
        for (c, m) in self.meas.iter().enumerate() {
            let n = m.len();
            let s = |k: usize| if k >= shift { self.sim[c].get(k - shift).copied().unwrap_or(0.0) } else { 0.0 };
            let d: Vec<f64> = (0..n).map(|k| m[k] - s(k)).collect();
            let mean = if rec.channels[c].trend_order().is_some() { d.iter().sum::<f64>() / n as f64 } else { 0.0 };
            total += d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / sigma_of(rec, c).powi(2);
        }
        total
    }
}

/// The alignment compares the residual through a moving average over this many periods of the
/// model's fundamental mode: the quasi-static response of the passage, which the train's position
/// decides, and not the dynamics an undeclared effect may add (impacts at dips, resonance).
pub const ALIGN_PERIODS: f64 = 2.0;

/// Centred moving average over `w` samples (shorter at the ends).
fn low_pass(x: &[f64], w: usize) -> Vec<f64> {
    let n = x.len();
    let mut c = vec![0.0; n + 1];
    for k in 0..n {
        c[k + 1] = c[k] + x[k];
    }
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(w / 2), (k + w / 2 + 1).min(n));
            (c[b] - c[a]) / (b - a) as f64
        })
        .collect()
}

/// Best arrival shift (s) for a simulation of the train arriving at t = 0, its χ², and whether
/// it lies at an end of the search (the whole record, up to the latest arrival whose response the
/// record holds, [`IN_RECORD`]). The search is coarse-to-fine: every quarter of the low-pass
/// window (the residual seen through it changes on that scale at the least), then every sample
/// about the best, then a parabola through the neighbours.
fn best_shift(rec: &Record, sim: &[Vec<f64>], window: usize) -> (f64, f64, bool) {
    let n = rec.values[0].len();
    let stride = (window / 4).max(1);
    let sm = Smoothed::new(rec, sim, window);
    // the shifts with the response in the record (all of them if none: a cut record)
    let last = (0..n).rev().find(|&k| sm.inside(rec, k)).map_or(n - 1, |k| k);
    let at = |k: usize| sm.chi2(rec, k);
    let argmin =
        |ks: &mut dyn Iterator<Item = usize>| ks.map(|k| (k, at(k))).fold((0, f64::INFINITY), |b, (k, c)| if c < b.1 { (k, c) } else { b });
    let (kc, _) = argmin(&mut (0..=last).step_by(stride));
    let (k, ck) = argmin(&mut (kc.saturating_sub(stride)..=(kc + stride).min(last)));
    let frac = if k > 0 && k + 1 < n {
        let (a, c) = (at(k - 1), at(k + 1));
        let d = a - 2.0 * ck + c;
        if d > 0.0 {
            0.5 * (a - c) / d
        } else {
            0.0
        }
    } else {
        0.0
    };
    ((k as f64 + frac) * rec.dt, ck, k == 0 || k >= last)
}

/// Align a record with the declared model (see module docs).
pub fn align(base: &BeamWithEffects, rec: &Record) -> Result<Alignment> {
    align_params(base, &[], rec)
}

/// Align a record with a model at parameters `p`.
pub fn align_params(base: &BeamWithEffects, p: &[f64], rec: &Record) -> Result<Alignment> {
    let st = base.state(p)?;
    let f1 = base.modal(p, 1)?.omega[0] / (2.0 * std::f64::consts::PI);
    let window = (ALIGN_PERIODS / f1 / rec.dt).round().max(1.0) as usize;
    let nominal = rec.train_spec.speed_kmh / 3.6;
    let n = rec.values[0].len();
    if let (Some(x0), false) = (rec.train_spec.x0, rec.estimate_speed) {
        return Ok(Alignment { speed: nominal, x0, arrival: None, warnings: vec![] });
    }
    let trial = |v: f64| -> Result<(f64, f64, bool)> {
        match rec.train_spec.x0 {
            Some(x0) => {
                let sim = simulate(&st, rec, v, x0, n)?;
                Ok((-x0 / v, Smoothed::new(rec, &sim, window).chi2(rec, 0), false))
            }
            None => Ok(best_shift(rec, &simulate(&st, rec, v, 0.0, n)?, window)),
        }
    };
    let speed = if rec.estimate_speed {
        // golden section on [0.95, 1.05] × nominal
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (0.95 * nominal, 1.05 * nominal);
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let (mut fc, mut fd) = (trial(c)?.1, trial(d)?.1);
        for _ in 0..12 {
            if fc < fd {
                (b, d, fd) = (d, c, fc);
                c = b - g * (b - a);
                fc = trial(c)?.1;
            } else {
                (a, c, fc) = (c, d, fd);
                d = a + g * (b - a);
                fd = trial(d)?.1;
            }
        }
        0.5 * (a + b)
    } else {
        nominal
    };
    let (tau, _, at_end) = trial(speed)?;
    let mut warnings = Vec::new();
    if rec.estimate_speed && (speed / nominal - 1.0).abs() > 0.049 {
        warnings.push(format!(
            "{}: the speed estimate {:.2} km/h is at the end of its bounds (±5 % of the nominal {:.1} km/h): the true speed may lie outside",
            rec.name,
            3.6 * speed,
            3.6 * nominal
        ));
    }
    if at_end {
        warnings.push(format!(
            "{}: the arrival estimate (t = {tau:.3} s) is at an end of the record: the train may not be in it, or arrive before it starts",
            rec.name
        ));
    }
    let x0 = rec.train_spec.x0.unwrap_or(-speed * tau);
    Ok(Alignment { speed, x0, arrival: rec.train_spec.x0.is_none().then_some(tau), warnings })
}

/// Aligned records as a [`Target`] of the explain loop.
pub struct PassageTarget<'a> {
    /// Records with their alignments.
    pub records: Vec<(&'a Record, Alignment)>,
    /// The declared model's beam, its FE frequencies and its modal reduction: an effect that
    /// leaves the beam alone (track, damping, suspensions) needs no eigenmodes per evaluation.
    declared: Option<(vbi_fe::beam::BeamModel, Vec<f64>, ModalModel)>,
    /// The finest sampling step of the records.
    dt: f64,
    /// The declared frame, when the bridge is one.
    frame: Option<std::sync::Arc<dyn crate::state::ModalSource>>,
    evaluations: std::sync::atomic::AtomicUsize,
}

impl<'a> PassageTarget<'a> {
    /// Records with their alignments, the declared model's modes computed once.
    pub fn new(records: Vec<(&'a Record, Alignment)>, declared: &BeamWithEffects) -> Result<Self> {
        let st = declared.state(&[])?;
        let dt = records.iter().map(|(r, _)| r.dt).fold(f64::INFINITY, f64::min);
        let (modal, omega) = match &st.frame {
            Some(fr) => fr.modal(&st, dt)?,
            None => (passage_modal(&st, dt)?, ModalModel::all_omega(&st.beam)?),
        };
        Ok(Self { records, dt, declared: Some((st.beam, omega, modal)), frame: st.frame, evaluations: Default::default() })
    }

    /// The finest sampling step of the records (the modes kept lie within its band).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The state's modal model: the declared one's shapes and frequencies when the beam is the
    /// declared beam (the damping ratios the state's, from the declared FE frequencies), else a
    /// new reduction.
    pub(crate) fn modal(&self, st: &ModelState) -> Result<ModalModel> {
        match &self.declared {
            Some((beam, omega, modal)) if *beam == st.beam && st.frame_x.is_empty() => {
                let mut m = modal.clone();
                m.zeta = st.modal_damping()?.ratios(omega, m.n_modes())?;
                Ok(m)
            }
            _ => passage_modal(st, self.dt),
        }
    }

    /// Residual channels (measured − model − offset) of a model.
    pub fn residuals(&self, model: &BeamWithEffects, p: &[f64]) -> Result<Vec<Vec<Vec<f64>>>> {
        let st = model.state(p)?;
        let modal = self.modal(&st)?;
        // records are independent: one thread each (the order of the result is theirs)
        use rayon::prelude::*;
        self.records.par_iter().map(|(rec, al)| Self::record_residuals(&modal, &st, rec, al.speed, al.x0)).collect()
    }

    /// One record's residual channels (measured − model − offset and drift) with its first axle
    /// at `x0` at t = 0.
    fn record_residuals(modal: &ModalModel, st: &ModelState, rec: &Record, speed: f64, x0: f64) -> Result<Vec<Vec<f64>>> {
        let n = rec.values[0].len();
        let sim = simulate_modal(modal, st, &st.profile, rec, speed, x0, n)?;
        Ok(rec
            .values
            .iter()
            .enumerate()
            .map(|(c, meas)| {
                let d: Vec<f64> = meas.iter().zip(&sim[c]).take(n).map(|(a, b)| a - b).collect();
                detrend(&rec.channels[c], &d)
            })
            .collect())
    }

    /// χ² of one record with its first axle at `x0` at t = 0.
    fn record_chi2(modal: &ModalModel, st: &ModelState, rec: &Record, speed: f64, x0: f64) -> Result<f64> {
        let res = Self::record_residuals(modal, st, rec, speed, x0)?;
        Ok(res
            .iter()
            .enumerate()
            .map(|(c, r)| {
                let sg = sigma_of(rec, c);
                r.iter().map(|v| (v / sg).powi(2)).sum::<f64>()
            })
            .sum())
    }

    /// A record's χ² with its first-axle position profiled out about `x0`, and the position's
    /// optimal shift (module docs, *the arrival as a nuisance parameter*): the model's channels at
    /// `x0` and at `x0 + δ` (δ a quarter of the distance the train runs in a sample) give the
    /// derivative `g` of the prediction in x0; with the residual r and g both cleared of the
    /// channel's offset and drift (the same least squares, so that the shift is fitted jointly with
    /// them), `χ²_min = Σ r²/σ² − (Σ r g/σ²)² / Σ g²/σ²` at the shift `Δ = Σ r g/σ² / Σ g²/σ²`:
    /// exact for a prediction linear in x0 over Δ, which the alignment's few millimetres are.
    fn record_chi2_profiled(modal: &ModalModel, st: &ModelState, rec: &Record, al: &Alignment) -> Result<(f64, f64)> {
        let n = rec.values[0].len();
        let d = 0.25 * al.speed * rec.dt;
        let s0 = simulate_modal(modal, st, &st.profile, rec, al.speed, al.x0, n)?;
        let s1 = simulate_modal(modal, st, &st.profile, rec, al.speed, al.x0 + d, n)?;
        let (mut rr, mut rg, mut gg) = (0.0, 0.0, 0.0);
        for (c, meas) in rec.values.iter().enumerate() {
            let ch = &rec.channels[c];
            let sg2 = sigma_of(rec, c).powi(2);
            let res: Vec<f64> = meas.iter().zip(&s0[c]).take(n).map(|(a, b)| a - b).collect();
            let der: Vec<f64> = s1[c].iter().zip(&s0[c]).take(n).map(|(a, b)| (a - b) / d).collect();
            let (r, g) = (detrend(ch, &res), detrend(ch, &der));
            for (x, y) in r.iter().zip(&g) {
                rr += x * x / sg2;
                rg += x * y / sg2;
                gg += y * y / sg2;
            }
        }
        if gg.is_nan() || gg <= 0.0 {
            return Ok((rr, 0.0));
        }
        Ok(((rr - rg * rg / gg).max(0.0), rg / gg))
    }

    /// The first-axle position that minimises a record's full χ² given the model: Gauss–Newton
    /// steps of [`PassageTarget::record_chi2_profiled`] from `al.x0`, each at most a sample's run
    /// of the train.
    fn best_x0(modal: &ModalModel, st: &ModelState, rec: &Record, al: &Alignment, rounds: usize) -> Result<f64> {
        let mut al = al.clone();
        let reach = al.speed * rec.dt;
        for _ in 0..rounds {
            let (_, shift) = Self::record_chi2_profiled(modal, st, rec, &al)?;
            al.x0 += shift.clamp(-reach, reach);
            if shift.abs() < 1e-6 * reach {
                break;
            }
        }
        Ok(al.x0)
    }

    /// Residuals in all.
    pub fn n_residuals(&self) -> usize {
        self.records.iter().map(|(r, _)| r.values.len() * r.values[0].len()).sum()
    }
}

impl Target for PassageTarget<'_> {
    fn chi2(&self, model: &BeamWithEffects, p: &[f64]) -> f64 {
        self.evaluations.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        match self.residuals(model, p) {
            Ok(res) => res
                .iter()
                .zip(&self.records)
                .map(|(rr, (rec, _))| {
                    rr.iter().enumerate().map(|(c, r)| r.iter().map(|v| (v / sigma_of(rec, c)).powi(2)).sum::<f64>()).sum::<f64>()
                })
                .sum(),
            Err(_) => f64::INFINITY,
        }
    }
    fn accepts(&self, e: &dyn Effect) -> bool {
        if self.frame.is_some() {
            e.on_frame()
        } else {
            e.on_beam()
        }
    }
    fn evaluations(&self) -> usize {
        self.evaluations.load(std::sync::atomic::Ordering::Relaxed)
    }
    /// The residual's integrated autocorrelation time, pooled over the records' channels by
    /// their χ² (`crate::noise`).
    fn correlation_time(&self, model: &BeamWithEffects, p: &[f64]) -> f64 {
        let Ok(res) = self.residuals(model, p) else { return 1.0 };
        let mut series: Vec<(&[f64], f64)> = Vec::new();
        for (rr, (rec, _)) in res.iter().zip(&self.records) {
            for (c, r) in rr.iter().enumerate() {
                let sg = sigma_of(rec, c);
                series.push((r, r.iter().map(|v| (v / sg).powi(2)).sum()));
            }
        }
        crate::noise::pooled_autocorrelation_time(&series)
    }
    /// Per channel, the uncertainty of its σ² (`√(2/n)` from n samples of record, 0 declared, 1 a
    /// default), pooled by the channels' numbers of samples.
    fn noise_scale_uncertainty(&self) -> f64 {
        let (mut sum, mut count) = (0.0, 0.0);
        for (rec, _) in &self.records {
            let n = rec.values.first().map_or(0, Vec::len) as f64;
            for c in 0..rec.channels.len() {
                let u = match rec.noise.get(c) {
                    Some(crate::noise::NoiseSource::Declared) => 0.0,
                    Some(
                        crate::noise::NoiseSource::Quiet { seconds }
                        | crate::noise::NoiseSource::BeforeEntry { seconds }
                        | crate::noise::NoiseSource::AfterExit { seconds },
                    ) => (2.0 * rec.dt / seconds.max(rec.dt)).sqrt(),
                    _ if rec.channels[c].sigma.is_some() => 0.0,
                    _ => 1.0,
                };
                sum += u * n;
                count += n;
            }
        }
        if count > 0.0 {
            sum / count
        } else {
            0.0
        }
    }
    /// Align the records again with the model found: the declared model's error biased the
    /// first alignment.
    fn refine(&mut self, model: &BeamWithEffects, p: &[f64]) -> Result<bool> {
        let st = model.state(p)?;
        let modal = self.modal(&st)?;
        let mut changed = false;
        for (rec, al) in &mut self.records {
            let mut new = align_params(model, p, rec)?;
            if rec.train_spec.x0.is_none() {
                // the coarse alignment (whole samples, low-passed) refined on the full χ²
                let x0 = Self::best_x0(&modal, &st, rec, &new, ALIGN_ROUNDS)?;
                new.x0 = x0;
                new.arrival = Some(-x0 / new.speed);
            }
            changed |= new != *al;
            *al = new;
        }
        Ok(changed)
    }
    /// χ² with each estimated arrival profiled out (linearly, about the current alignment: the
    /// module docs, *the arrival as a nuisance parameter*): fitted on this, the effects and the
    /// arrivals are fitted jointly, and its curvature gives the effects' uncertainty with the
    /// arrivals' in it.
    fn chi2_profiled(&self, model: &BeamWithEffects, p: &[f64]) -> f64 {
        let run = || -> Result<f64> {
            let st = model.state(p)?;
            let modal = self.modal(&st)?;
            use rayon::prelude::*;
            let per: Vec<f64> = self
                .records
                .par_iter()
                .map(|(rec, al)| {
                    if rec.train_spec.x0.is_some() {
                        Self::record_chi2(&modal, &st, rec, al.speed, al.x0)
                    } else {
                        Ok(Self::record_chi2_profiled(&modal, &st, rec, al)?.0)
                    }
                })
                .collect::<Result<_>>()?;
            Ok(per.iter().sum())
        };
        self.evaluations.fetch_add(2, std::sync::atomic::Ordering::Relaxed);
        run().unwrap_or(f64::INFINITY)
    }
    /// What passages do not contain but a modal or a load test would: the model's lowest
    /// frequencies and its static midspan deflection under 100 kN at midspan.
    fn observables(&self, model: &BeamWithEffects, p: &[f64]) -> Vec<(String, f64, f64)> {
        if self.frame.is_some() {
            return self.frame_observables(model, p).unwrap_or_default();
        }
        let mut out = Vec::new();
        if let Ok(mm) = model.modal(p, OBSERVED_MODES.min(model.base.modes)) {
            for (j, w) in mm.omega.iter().enumerate() {
                let f = w / (2.0 * std::f64::consts::PI);
                out.push((format!("the frequency of vertical mode {} (a modal test)", j + 1), f, crate::model::DEFAULT_SIGMA_F * f));
            }
        }
        let span = model.base.span;
        for (at, name) in [(0.5, "midspan"), (0.25, "the quarter point")] {
            let x = at * span;
            if let Ok(w) = model.state(p).and_then(|st| crate::model::static_deflection(&st, x, 1e5, x)) {
                out.push((
                    format!("the static deflection at {name} ({x:.2} m) under 100 kN there (a load test)"),
                    w,
                    crate::model::DEFAULT_SIGMA_STATIC * w.abs(),
                ));
            }
        }
        out.extend(self.probe_channels(model, p).unwrap_or_default());
        out
    }
}

impl PassageTarget<'_> {
    /// What a frame's passages do not contain but a modal test, a load test or another gauge
    /// would: the frame's lowest frequencies, the track's static deflection under 100 kN at
    /// midspan and at the quarter point, and the peak strain at each check member's middle
    /// (`crate::state::ModalSource::probes`) during the first record's passage.
    fn frame_observables(&self, model: &BeamWithEffects, p: &[f64]) -> Result<Vec<(String, f64, f64)>> {
        let st = model.state(p)?;
        let Some(fr) = st.frame.clone() else { return Ok(vec![]) };
        let modal = self.modal(&st)?;
        let mut out = Vec::new();
        for (j, w) in modal.omega.iter().take(OBSERVED_MODES).enumerate() {
            let f = w / (2.0 * std::f64::consts::PI);
            out.push((format!("the frequency of mode {} of the frame (a modal test)", j + 1), f, crate::model::DEFAULT_SIGMA_F * f));
        }
        for (at, name) in [(0.5, "midspan"), (0.25, "the quarter point")] {
            let x = at * st.span;
            let Ok(w) = fr.static_deflection(&st, x, 1e5) else { continue };
            out.push((
                format!("the static deflection of the track at {name} ({x:.2} m) under 100 kN there (a load test)"),
                w,
                crate::model::DEFAULT_SIGMA_STATIC * w.abs(),
            ));
        }
        let Some((rec, al)) = self.records.first() else { return Ok(out) };
        let strain_sigma = rec.channels.iter().position(|c| c.quantity == Quantity::Strain).map(|c| sigma_of(rec, c));
        let mut probe = (*rec).clone();
        probe.channels = fr
            .probes()
            .into_iter()
            .map(|(name, member, station, fibre)| Channel {
                member: Some(member),
                station: Some(station),
                fibre_yz: Some(fibre),
                ..Channel::at(&name, f64::NAN, Quantity::Strain, "-")
            })
            .collect();
        let n = rec.values[0].len();
        probe.values = vec![vec![0.0; n]; probe.channels.len()];
        let sim = simulate_modal(&modal, &st, &st.profile, &probe, al.speed, al.x0, n)?;
        for (c, v) in probe.channels.iter().zip(&sim) {
            let peak = v.iter().copied().fold(0.0f64, |m, y| if y.abs() > m.abs() { y } else { m });
            let sigma = strain_sigma.unwrap_or(0.02 * peak.abs()).max(f64::MIN_POSITIVE);
            out.push((format!("the peak strain at {} (a gauge) during {}", c.name, rec.name), peak, sigma));
        }
        Ok(out)
    }
}

/// Where [`PassageTarget`] probes for channels a record lacks: these fractions of the span.
const PROBE_AT: [f64; 7] = [0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875];

impl PassageTarget<'_> {
    /// Channels the records lack, as a model predicts them in the first record's passage: the
    /// peak displacement at [`PROBE_AT`] (σ: the record's first displacement channel's noise,
    /// else 2 % of the peak), and where the record has a strain gauge the peak strain at the same
    /// fibre there (its noise).
    fn probe_channels(&self, model: &BeamWithEffects, p: &[f64]) -> Result<Vec<(String, f64, f64)>> {
        let Some((rec, al)) = self.records.first() else { return Ok(vec![]) };
        let st = model.state(p)?;
        let modal = self.modal(&st)?;
        let first = |q: Quantity| rec.channels.iter().position(|c| c.quantity == q);
        let disp_sigma = first(Quantity::Displacement).map(|c| sigma_of(rec, c));
        let strain = first(Quantity::Strain).map(|c| (rec.channels[c].fibre, sigma_of(rec, c)));
        let mut probe = (*rec).clone();
        probe.channels = Vec::new();
        for a in PROBE_AT {
            let x = a * st.span;
            let proto = Channel { sigma: None, offset: false, drift: false, drift_order: None, ..rec.channels[0].clone() };
            probe.channels.push(Channel { name: format!("w({x:.2})"), x, quantity: Quantity::Displacement, fibre: 0.0, ..proto.clone() });
            if let Some((fibre, _)) = strain {
                probe.channels.push(Channel { name: format!("e({x:.2})"), x, quantity: Quantity::Strain, fibre, ..proto });
            }
        }
        let n = rec.values[0].len();
        probe.values = vec![vec![0.0; n]; probe.channels.len()];
        let sim = simulate_modal(&modal, &st, &st.profile, &probe, al.speed, al.x0, n)?;
        Ok(probe
            .channels
            .iter()
            .zip(&sim)
            .map(|(c, v)| {
                let peak = v.iter().copied().fold(0.0f64, |m, y| if y.abs() > m.abs() { y } else { m });
                let (what, sigma) = match c.quantity {
                    Quantity::Strain => ("strain (a gauge at the record's fibre)", strain.map_or(0.02 * peak.abs(), |s| s.1)),
                    _ => ("displacement (a displacement channel)", disp_sigma.unwrap_or(0.02 * peak.abs())),
                };
                (format!("the peak {what} at x = {:.2} m during {}", c.x, rec.name), peak, sigma.max(f64::MIN_POSITIVE))
            })
            .collect())
    }
}
