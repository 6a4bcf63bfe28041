//! # Track scan: where the rail dips are, read from the residual
//!
//! With linear vehicles whose wheels keep contact, a passage's response is linear in the rail
//! profile `r(x)`. A profile made of dips of one shape (the library's, [`DIP_WIDTH`] long) with
//! depths `d_j` starting at `x_j` therefore adds `Σ_j d_j g(x_j)` to every channel, where `g(x)`
//! is the response to a unit-depth dip starting at `x`. The scan
//!
//! 1. tabulates `g` on a grid `x_k = −w/2 + k h` ([`GRID`]) over the stretch where a wheel can be
//!    while an axle of its vehicle is on the bridge (`[−w/2, L + reach]`, `reach` the longest
//!    axle base of one vehicle in the train), one simulation per grid point and record, each
//!    projected like the residual (the channel's offset and drift removed) and weighted by 1/σ;
//! 2. forms `c_k = ⟨g_k, r⟩` with the declared model's weighted residual `r`, and the Gram matrix
//!    `G_kl = ⟨g_k, g_l⟩`;
//! 3. for a dip pattern with grid weights `u` (each dip interpolated linearly between its two grid
//!    points), the least-squares depth is `d = uᵀc / uᵀGu` and the χ² it removes is
//!    `(uᵀc)² / uᵀGu` (dips only go down: `uᵀc > 0`).
//!
//! Every single-dip position and every periodic pattern (spacing `s` in
//! [`SPACINGS`], spaced so that the last joint in the stretch moves by at most `h` from one
//! spacing to the next; first joint `f ∈ [0, s)` in steps of `h`, joints at `f + j s ≥ 0` as in
//! [`vbi_core::track::Profile::Dips`]) is then scored at the cost of a few inner products. This is
//! a global search; a DE over (spacing, depth, phase) is not, because the χ² of periodic joints
//! has a local minimum wherever some of the joints line up with some of the true ones. The loop
//! narrows the track effects' bounds to the scan's best pattern ([`crate::effects::Hints`]) and
//! fits them there with the full model.
//!
//! The interpolation between grid points is exact on the grid and second-order between
//! (`h = 0.1 m` against a 1.5 m dip: ≲ 0.5 % of the response), which is why the loop refits.
use crate::effects::DIP_WIDTH;
use crate::error::Result;
use crate::model::{Model, ModelState};
use crate::passage::{sigma_of, simulate_modal, trend, PassageTarget, N_MODES};
use rayon::prelude::*;
use vbi_core::track::Profile;
use vbi_fe::modal::{ModalDamping, ModalModel};

/// Grid step of the scan (m).
pub const GRID: f64 = 0.1;

/// Spacings of periodic joints the scan tries (m).
pub const SPACINGS: (f64, f64) = (3.0, 40.0);

/// Depth of the unit dip simulated (m); the response is linear in it.
const UNIT: f64 = 1e-3;

/// A dip pattern the scan found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Found {
    /// Spacing of the joints (m); `None` for a single dip.
    pub spacing: Option<f64>,
    /// Where the (first) dip starts (m along the track from the left support).
    pub first: f64,
    /// Least-squares depth (m).
    pub depth: f64,
    /// χ² the pattern removes from the declared model's residual.
    pub chi2_gain: f64,
}

/// What the scan found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrackScan {
    /// Grid step (m).
    pub grid: f64,
    /// Length of the scanned stretch (m).
    pub stretch: f64,
    /// χ² of the declared model.
    pub chi2: f64,
    /// The best single dip.
    pub dip: Option<Found>,
    /// The best periodic joints.
    pub joints: Option<Found>,
}

/// The longest distance between the axles of one vehicle (m).
fn reach(target: &PassageTarget) -> f64 {
    target
        .records
        .iter()
        .flat_map(|(rec, _)| {
            (0..rec.train.vehicles.len()).map(|v| {
                let offs: Vec<f64> = rec.train.axles.iter().filter(|a| a.vehicle == v).map(|a| a.offset).collect();
                offs.iter().copied().fold(f64::MIN, f64::max) - offs.iter().copied().fold(f64::MAX, f64::min)
            })
        })
        .filter(|r| r.is_finite())
        .fold(0.0, f64::max)
}

/// Weighted, trend-projected channels of all records, concatenated, for a rail profile.
fn response(target: &PassageTarget, modal: &ModalModel, st: &ModelState, profile: &Profile) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    for (rec, al) in &target.records {
        let n = rec.values[0].len();
        let sim = simulate_modal(modal, st, profile, rec, al.speed, al.x0, n)?;
        for (c, s) in sim.iter().enumerate() {
            let (a, b) = trend(&rec.channels[c], s);
            let sg = sigma_of(rec, c);
            out.extend(s.iter().enumerate().map(|(k, v)| (v - a - b * k as f64) / sg));
        }
    }
    Ok(out)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Scan the declared model's residual for rail dips (see module docs).
pub fn scan(target: &PassageTarget, declared: &Model) -> Result<TrackScan> {
    let st = declared.state(&[])?;
    let modal = ModalModel::from_beam("scan", &st.beam, N_MODES, &ModalDamping::Constant(st.damping))?;
    let base = response(target, &modal, &st, &st.profile)?;
    // the declared residual, weighted, in the same layout
    let mut r = Vec::with_capacity(base.len());
    for (rr, (rec, _)) in target.residuals(declared, &[])?.iter().zip(&target.records) {
        for (c, ch) in rr.iter().enumerate() {
            let sg = sigma_of(rec, c);
            r.extend(ch.iter().map(|v| v / sg));
        }
    }
    let x_lo = -0.5 * DIP_WIDTH;
    let x_hi = st.span + reach(target);
    let k_n = ((x_hi - x_lo) / GRID).floor() as usize + 1;
    let with_dip = |k: usize| -> Profile {
        let dip = Profile::Dip { at: x_lo + k as f64 * GRID, depth: UNIT, width: DIP_WIDTH };
        match &st.profile {
            Profile::None => dip,
            other => Profile::Sum(vec![other.clone(), dip]),
        }
    };
    let g: Vec<Vec<f64>> = (0..k_n)
        .into_par_iter()
        .map(|k| Ok(response(target, &modal, &st, &with_dip(k))?.iter().zip(&base).map(|(a, b)| (a - b) / UNIT).collect()))
        .collect::<Result<_>>()?;
    let c: Vec<f64> = g.iter().map(|gk| dot(gk, &r)).collect();
    let gram: Vec<Vec<f64>> = (0..k_n).into_par_iter().map(|i| (0..k_n).map(|j| dot(&g[i], &g[j])).collect()).collect();
    let score = |u: &[(usize, f64)]| -> Option<(f64, f64)> {
        let b: f64 = u.iter().map(|(k, w)| w * c[*k]).sum();
        let a: f64 = u.iter().map(|(i, wi)| u.iter().map(|(j, wj)| wi * wj * gram[*i][*j]).sum::<f64>()).sum();
        (b > 0.0 && a > 0.0).then(|| (b / a, b * b / a))
    };
    // a dip starting at x, as grid weights
    let weights = |x: f64, u: &mut Vec<(usize, f64)>| {
        let s = (x - x_lo) / GRID;
        let k = s.floor();
        if k >= 0.0 && (k as usize) < k_n {
            let (k, w) = (k as usize, s - k);
            u.push((k, 1.0 - w));
            if w > 0.0 && k + 1 < k_n {
                u.push((k + 1, w));
            }
        }
    };
    let best = |a: Option<Found>, b: Option<Found>| match (a, b) {
        (Some(a), Some(b)) => Some(if b.chi2_gain > a.chi2_gain { b } else { a }),
        (a, b) => a.or(b),
    };
    let dip = (0..k_n)
        .filter_map(|k| {
            score(&[(k, 1.0)]).map(|(d, gain)| Found { spacing: None, first: x_lo + k as f64 * GRID, depth: d, chi2_gain: gain })
        })
        .fold(None, |a, b| best(a, Some(b)));
    let stretch = x_hi - x_lo;
    let mut spacings = vec![SPACINGS.0];
    while let Some(&s) = spacings.last().filter(|&&s| s < SPACINGS.1) {
        spacings.push(s * (1.0 + GRID / stretch));
    }
    let joints = spacings
        .par_iter()
        .map(|&s| {
            let mut found = None;
            let mut u = Vec::new();
            for f in (0..).map(|i| i as f64 * GRID).take_while(|f| *f < s) {
                u.clear();
                for x in (0..).map(|j| f + j as f64 * s).take_while(|x| *x <= x_hi) {
                    weights(x, &mut u);
                }
                if let Some((d, gain)) = score(&u) {
                    found = best(found, Some(Found { spacing: Some(s), first: f, depth: d, chi2_gain: gain }));
                }
            }
            found
        })
        .reduce(|| None, best);
    Ok(TrackScan { grid: GRID, stretch, chi2: dot(&r, &r), dip, joints })
}
