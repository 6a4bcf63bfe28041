//! Passages on frames: the loop on passage records (`crate::passage_loop`) with a 3D frame model
//! (`vbi_frame`) as the declared bridge instead of the 2D beam.
//!
//! **The model.** The frame is reduced to its lowest modes (at most [`FramePassage::modes`], and
//! none above the record's band, as for beams: `crate::passage::RECORD_BAND`) and exported as a
//! modal model of the vertical track contract ([`vbi_frame::Frame::modal_model`]: the mean of the
//! two rails' vertical displacement at the rail stations). The trains run on that track exactly as
//! on a beam's (the same planar vehicles, stepper and rail profile), so the track effects, the
//! damping effects and the suspensions apply unchanged. Damping: Rayleigh at modes 1 and 10 with
//! the ratio given (the 3D chains' convention, `vbi_frame::damping`), which `bridge-damping` and
//! `bridge-rayleigh` may fit.
//!
//! **Channels** are read through output points of the modal model, one per place:
//! * displacement and acceleration at a `node` of the frame file, in a `direction`: vertical
//!   (downward, −z, as on a beam), lateral (+y of the frame file), longitudinal (+x);
//!   `φⱼ` = that translation in mode j;
//! * strain at a fibre of a `member` at a `station` (fraction of its length from its first node)
//!   and a fibre `fibre_yz = [y, z]` (m, the member section's axes): `εⱼ = σⱼ / E`, with σⱼ the
//!   normal stress of mode j at that point as the frame's stress recovery computes it (axial force
//!   and both bending moments of the element there) and E the member's material modulus (a gauge
//!   reads the steel's strain; a group's stiffness factor changes the forces, not E).
//!
//! The modal strain has no static correction for the modes above the cut: a gauge on a member of
//! the floor system (stringer, floor beam), whose response to a passing axle is local, needs modes
//! far above a record's band (`vbi_frame::stress`, the mode-acceleration correction) or a local
//! model; the loop warns about strain channels whose residual stays far above their noise.
//!
//! **Effects.** The frame file's `vary` lines (`vbi_frame::model`, the same parameters and priors
//! as the reconstruction from evidence, `crate::reconstruct`) become the frame's effects: the lines
//! sharing an `effect=` name are one effect; the other lines are grouped by what they change — a
//! section family's thickness and width factors together, each group's added mass or density, each
//! stiffness factor, each joint fixity, each bearing spring. Each parameter is in its own scale
//! (ln of a factor, kg/m, log10 N/m, a fixity 0–1) within its `vary` bounds; the declared model is
//! the file as written (the factors at 0, the others at the file's values). A fitted value more
//! than [`PLAUSIBLE_PRIOR_SIGMAS`] prior standard deviations from the file's is reported as a
//! finding to question. The beam's structural effects (EI, rotational springs, local losses) do not
//! apply to a frame and are not offered.
use crate::effects::{Effect, Param as EffectParam};
use crate::error::{Result, UpdateError};
use crate::passage::{point_key, Channel, Quantity, Record};
use crate::reconstruct::{self, Param};
use crate::state::ModalSource;
use crate::state::ModelState;
use std::sync::Arc;
use vbi_fe::modal::{ModalModel, OutputPoint};
use vbi_frame::model::VaryWhat;
use vbi_frame::{Frame, FrameSpec};

/// A frame effect's fitted value this many prior standard deviations from the file's is a finding
/// to question.
pub const PLAUSIBLE_PRIOR_SIGMAS: f64 = 3.0;

/// The modes of a frame passage model, at most (module docs).
pub const DEFAULT_FRAME_MODES: usize = 20;

/// The damping ratio of the frame at modes 1 and 10 (module docs).
pub const DEFAULT_FRAME_DAMPING: f64 = vbi_frame::damping::RAYLEIGH_RATIO;

/// A channel's place on a frame, resolved against the model file.
#[derive(Debug, Clone, PartialEq)]
enum Place {
    /// Mesh node and global direction (0 x, 1 y, 2 z) with the sign the channel reads.
    Node { node: usize, dir: usize, sign: f64 },
    /// Member, station, fibre.
    Fibre { member: usize, xi: f64, fibre: (f64, f64) },
}

/// A declared frame for passages: the model file, its `vary` parameters, and the places its
/// channels read (module docs).
#[derive(Debug, Clone)]
pub struct FramePassage {
    /// The frame as declared.
    pub spec: FrameSpec,
    /// Its `vary` lines as parameters (empty when the file has none).
    pub params: Vec<Param>,
    /// The parameters' values in the file (`crate::reconstruct::file_values`).
    pub values: Vec<f64>,
    /// The most modes kept.
    pub modes: usize,
    /// The declared damping ratio at modes 1 and 10.
    pub damping: f64,
    places: Vec<(String, Place)>,
}

impl FramePassage {
    /// A frame file declared for passages, with at most `modes` modes and the damping ratio
    /// `damping` at modes 1 and 10; the records' channels are resolved against it (errors name
    /// the sidecar, the channel's line and the field).
    pub fn new(spec: FrameSpec, modes: usize, damping: f64, records: &[Record]) -> Result<Self> {
        if modes < 2 {
            return Err(invalid("modes", &modes.to_string(), "a frame passage needs at least two modes".into()));
        }
        if !(damping.is_finite() && damping > 0.0 && damping < 1.0) {
            return Err(invalid("damping", &damping.to_string(), "a ratio in (0, 1)".into()));
        }
        let params = if spec.vary.is_empty() { vec![] } else { reconstruct::params_of(&spec)? };
        reconstruct::check(&spec, &params)?;
        let values = reconstruct::file_values(&spec, &params);
        Frame::new(spec.clone())?.checked_rails()?;
        let mut fp = Self { spec, params, values, modes, damping, places: vec![] };
        for r in records {
            for (k, c) in r.channels.iter().enumerate() {
                let place = fp.resolve(&r.name, k, c)?;
                let key = point_key(c).expect("resolved: a frame channel");
                if !fp.places.iter().any(|(q, _)| *q == key) {
                    fp.places.push((key, place));
                }
            }
        }
        for c in fp.probes() {
            let place = fp.resolve(&fp.spec.file, 0, &c)?;
            let key = point_key(&c).expect("a frame channel");
            if !fp.places.iter().any(|(q, _)| *q == key) {
                fp.places.push((key, place));
            }
        }
        Ok(fp)
    }

    /// The strain gauges a measurement could add: one at the middle of each check member of the
    /// file, at its section's first fibre (the loop's separating measurements).
    pub fn probes(&self) -> Vec<Channel> {
        self.spec
            .checks
            .iter()
            .filter_map(|ch| {
                let mb = &self.spec.members[ch.member];
                let f = *self.spec.sections[mb.section].fibres.first()?;
                let name = format!("{} (member {}, middle, fibre [{:.3}, {:.3}] m)", ch.name, mb.name, f.0, f.1);
                Some(Channel {
                    member: Some(mb.name.clone()),
                    station: Some(0.5),
                    fibre_yz: Some([f.0, f.1]),
                    ..Channel::at(&name, f64::NAN, Quantity::Strain, "-")
                })
            })
            .collect()
    }

    /// The place a channel reads, checked against the model (module docs).
    fn resolve(&self, sidecar: &str, k: usize, c: &Channel) -> Result<Place> {
        let fail = |key: &str, why: String| UpdateError::file(sidecar, c.line_of(key), &format!("channel[{}].{key}", k + 1), why);
        let file = &self.spec.file;
        match (c.quantity, &c.node, &c.member) {
            (Quantity::Strain, _, None) => {
                Err(fail("member", format!("strain channel '{}' names no member: a frame's gauge is on a member", c.name)))
            }
            (Quantity::Strain, _, Some(m)) => {
                let member = self.spec.member(m).ok_or_else(|| fail("member", format!("'{m}' is not a member of {file}")))?;
                let xi = c.station.unwrap_or(0.5);
                if !(0.0..=1.0).contains(&xi) {
                    return Err(fail("station", format!("{xi}: a fraction of the member's length, 0 to 1")));
                }
                let [y, z] =
                    c.fibre_yz.ok_or_else(|| fail("fibre_yz", "a strain gauge needs its fibre [y, z] (m, section axes)".into()))?;
                if !(y.is_finite() && z.is_finite()) {
                    return Err(fail("fibre_yz", format!("[{y}, {z}] is not a point")));
                }
                let sec = &self.spec.sections[self.spec.members[member].section];
                let reach = sec.fibres.iter().map(|f| f.0.abs().max(f.1.abs())).fold(0.0f64, f64::max);
                if reach > 0.0 && (y.abs() > 1.5 * reach || z.abs() > 1.5 * reach) {
                    return Err(fail(
                        "fibre_yz",
                        format!("[{y}, {z}] lies outside section '{}' of member '{m}' (its fibres reach {reach:.3} m)", sec.name),
                    ));
                }
                Ok(Place::Fibre { member, xi, fibre: (y, z) })
            }
            (_, Some(n), _) => {
                let node = self.spec.node(n).ok_or_else(|| fail("node", format!("'{n}' is not a node of {file}")))?;
                let (dir, sign) = match c.direction {
                    crate::measured::Direction::Vertical => (2, -1.0),
                    crate::measured::Direction::Lateral => (1, 1.0),
                    crate::measured::Direction::Longitudinal => (0, 1.0),
                };
                Ok(Place::Node { node, dir, sign })
            }
            (_, None, _) => Err(fail(
                "node",
                format!("channel '{}' names no node: a frame's displacement or acceleration channel is at a node", c.name),
            )),
        }
    }

    /// The frame with the state's frame parameters (`ModelState::frame_x`) applied.
    pub fn spec_at(&self, st: &ModelState) -> FrameSpec {
        if st.frame_x.is_empty() {
            return self.spec.clone();
        }
        let mut x = self.values.clone();
        for &(i, v) in &st.frame_x {
            x[i] = v;
        }
        reconstruct::apply(&self.spec, &self.params, &x)
    }

    /// The passage modal model of a state for records sampled every `dt`: the frame's modes up
    /// to the record's band, the state's damping, an output point per channel place (module docs);
    /// and the circular frequencies of every mode computed (the damping's anchors).
    pub fn modal(&self, st: &ModelState, dt: f64) -> Result<(ModalModel, Vec<f64>)> {
        let fr = Frame::new(self.spec_at(st))?;
        let o = vbi_frame::lanczos::Options { max_runs: 1, ..vbi_frame::lanczos::Options::new(self.modes) };
        let md = fr.modes_with(&o)?;
        let zeta = st.modal_damping()?.ratios(&md.omega, md.len())?;
        let mut mm = fr.modal_model(&md, &zeta, None)?;
        let mesh = fr.mesh();
        let mut u = vec![0.0; mesh.coords.len() * 6];
        let mut rows: Vec<Vec<f64>> = vec![Vec::with_capacity(md.len()); self.places.len()];
        for j in 0..md.len() {
            for (g, slot) in u.iter_mut().enumerate() {
                *slot = mesh.free_of[g].map_or(0.0, |f| md.shapes[(f, j)]);
            }
            for ((_, place), row) in self.places.iter().zip(rows.iter_mut()) {
                row.push(match place {
                    Place::Node { node, dir, sign } => sign * u[6 * node + dir],
                    Place::Fibre { member, xi, fibre } => {
                        let e = fr.model.materials[fr.model.groups[fr.model.members[*member].group].material].e;
                        fr.member_stress(*member, *xi, *fibre, &u) / e
                    }
                });
            }
        }
        mm.points.extend(self.places.iter().zip(rows).map(|((key, _), phi)| OutputPoint { name: key.clone(), phi }));
        let band = 2.0 * std::f64::consts::PI * crate::passage::RECORD_BAND / dt;
        let keep = mm.omega.iter().filter(|w| **w <= band).count().max(1);
        Ok((mm.first_modes(keep), md.omega))
    }

    /// The track's length (m): the span a train crosses, for the track effects and the mirror of
    /// a train running the other way.
    pub fn track_length(&self) -> Result<f64> {
        let rails = Frame::new(self.spec.clone())?.checked_rails()?;
        let r = &rails[0];
        Ok(r[r.len() - 1].0 - r[0].0)
    }

    /// The frame's effects (module docs): one per `effect=` name, the other `vary` lines grouped
    /// by what they change.
    pub fn effects(self: &Arc<Self>) -> Vec<Box<dyn Effect>> {
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        for (i, p) in self.params.iter().enumerate() {
            let name = p.effect.clone().unwrap_or_else(|| match &p.what {
                VaryWhat::Thickness(k) | VaryWhat::Width(k) => format!("family-{}", self.spec.sections[*k].name),
                _ => format!("frame-{}", p.label.split(" kg").next().unwrap_or(&p.label)),
            });
            match groups.iter_mut().find(|(n, _)| *n == name) {
                Some((_, v)) => v.push(i),
                None => groups.push((name, vec![i])),
            }
        }
        groups.into_iter().map(|(name, idx)| Box::new(FrameVary { name, idx, frame: self.clone() }) as Box<dyn Effect>).collect()
    }

    /// The static deflection (m, downward) of the track at `x` (m from the first rail node) under
    /// `load` (N) there, of the frame at a state.
    pub fn static_deflection(&self, st: &ModelState, x: f64, load: f64) -> Result<f64> {
        let fr = Frame::new(self.spec_at(st))?;
        let x0 = fr.checked_rails()?[0][0].0;
        reconstruct::static_deflection(&fr, x0 + x, load, x0 + x, crate::evidence::At::Track)
    }
}

/// The declared model of a frame for passages: the frame, and a placeholder beam of the track's
/// length carrying the declared damping (Rayleigh at modes 1 and 10, module docs) and the number
/// of modes.
pub fn declared_model(frame: Arc<FramePassage>) -> Result<crate::model::BeamWithEffects<'static>> {
    let base = vbi_fe::spec::BeamSpec {
        span: frame.track_length()?,
        modes: frame.modes,
        damping: vbi_fe::spec::DampingSpec {
            kind: vbi_fe::spec::DampingKind::Rayleigh,
            ratio: frame.damping,
            modes: Some([1, frame.modes.min(vbi_frame::damping::RAYLEIGH_SECOND_MODE)]),
            frequencies_hz: None,
            ratios: None,
        },
        ..vbi_fe::reference::pontelagoscuro()
    };
    Ok(crate::model::BeamWithEffects { base, effects: vec![], frame: Some(frame as Arc<dyn ModalSource>) })
}

impl ModalSource for FramePassage {
    fn modal(&self, st: &ModelState, dt: f64) -> Result<(ModalModel, Vec<f64>)> {
        FramePassage::modal(self, st, dt)
    }
    fn static_deflection(&self, st: &ModelState, x: f64, load: f64) -> Result<f64> {
        FramePassage::static_deflection(self, st, x, load)
    }
    fn has_nodes(&self) -> bool {
        true
    }
    fn probes(&self) -> Vec<(String, String, f64, [f64; 2])> {
        FramePassage::probes(self).into_iter().filter_map(|c| Some((c.name, c.member?, c.station.unwrap_or(0.5), c.fibre_yz?))).collect()
    }
}

fn invalid(field: &str, value: &str, reason: String) -> UpdateError {
    UpdateError::Invalid(vbi_fe::InvalidValue { field: field.into(), value: value.into(), reason })
}

/// One effect of a frame: some of its `vary` parameters (module docs).
pub struct FrameVary {
    name: String,
    idx: Vec<usize>,
    frame: Arc<FramePassage>,
}

/// The unit of a `vary` parameter in its own scale.
fn unit_of(w: &VaryWhat) -> &'static str {
    match w {
        VaryWhat::Thickness(_) | VaryWhat::Width(_) | VaryWhat::Bending(_) | VaryWhat::Stiffness(_) => "ln(factor)",
        VaryWhat::AddedMass(_) => "kg/m",
        VaryWhat::Density(_) => "kg/m3",
        VaryWhat::Fixity(..) => "fixity (0 pinned, 1 rigid)",
        VaryWhat::Spring { .. } => "log10(k/(N/m))",
    }
}

impl Effect for FrameVary {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn parameters(&self) -> Vec<EffectParam> {
        self.idx
            .iter()
            .map(|&i| {
                let p = &self.frame.params[i];
                EffectParam { name: p.label.clone().into(), unit: unit_of(&p.what), lo: p.lo, hi: p.hi }
            })
            .collect()
    }
    fn apply(&self, p: &[f64], m: &mut ModelState) {
        m.frame_x.extend(self.idx.iter().copied().zip(p.iter().copied()));
    }
    fn describe(&self, p: &[f64]) -> String {
        let parts: Vec<String> = self
            .idx
            .iter()
            .zip(p)
            .map(|(&i, &v)| {
                let q = &self.frame.params[i];
                let f = self.frame.values[i];
                let in_file = match &q.what {
                    VaryWhat::Spring { nodes, dof } => {
                        nodes.first().is_some_and(|&n| self.frame.spec.springs.iter().any(|s| s.node == n && s.dof == *dof))
                    }
                    _ => true,
                };
                if q.is_factor() {
                    format!("{} × {:.3} of the file's", q.label, v.exp())
                } else if in_file {
                    format!("{} = {v:.3} (file {f:.3})", q.label)
                } else {
                    format!("{} = {v:.3} (none in the file)", q.label)
                }
            })
            .collect();
        format!("frame {}: {}", self.name, parts.join(", "))
    }
    fn structural(&self) -> bool {
        true
    }
    fn on_beam(&self) -> bool {
        false
    }
    fn start(&self) -> Option<Vec<f64>> {
        Some(self.idx.iter().map(|&i| self.frame.values[i].clamp(self.frame.params[i].lo, self.frame.params[i].hi)).collect())
    }
    fn on_frame(&self) -> bool {
        true
    }
    fn implausible(&self, p: &[f64]) -> Option<String> {
        let far: Vec<String> = self
            .idx
            .iter()
            .zip(p)
            .filter_map(|(&i, &v)| {
                let q = &self.frame.params[i];
                let z = (v - self.frame.values[i]) / q.sigma;
                (z.abs() > PLAUSIBLE_PRIOR_SIGMAS).then(|| format!("{} is {z:+.1} prior σ from the file's", q.label))
            })
            .collect();
        (!far.is_empty()).then(|| format!("{} (beyond ±{PLAUSIBLE_PRIOR_SIGMAS} σ of the file's prior)", far.join("; ")))
    }
}
