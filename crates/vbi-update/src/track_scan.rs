//! # Track scan: where the rail dips are, read from the residual
//!
//! With linear vehicles whose wheels keep contact, a passage's response is linear in the rail
//! profile `r(x)`. A profile made of dips of one shape (the library's, [`DIP_WIDTH`] long) with
//! depths `d_j` starting at `x_j` therefore adds `Σ_j d_j g(x_j)` to every channel, where `g(x)`
//! is the response to a unit-depth dip starting at `x`. The scan
//!
//! 1. tabulates `g` on a grid `x_k = −w/2 + k h` ([`grid_step`]: 0.1 m, finer for fast trains
//!    over stiff modes) over the stretch where a wheel can be
//!    while an axle of its vehicle is on the bridge (`[−w/2, L + reach]`, `reach` the longest
//!    axle base of one vehicle in the train), each projected like the residual (the channel's
//!    offset and drift removed) and weighted by 1/σ;
//! 2. forms `c_k = ⟨g_k, r⟩` with the declared model's weighted residual `r`, and the Gram matrix
//!    `G_kl = ⟨g_k, g_l⟩`;
//! 3. for a dip pattern with grid weights `u` (each dip interpolated linearly between its two grid
//!    points), the least-squares depth is `d = uᵀc / uᵀGu` and the χ² it removes is
//!    `(uᵀc)² / uᵀGu` (dips only go down: `uᵀc > 0`).
//!
//! Every single-dip position and every periodic pattern (spacing `s` in
//! [`SPACINGS`], spaced so that the last joint in the stretch moves by at most `h` from one
//! spacing to the next; first joint `f ∈ [0, s)` in steps of `h`, joints at `f + j s ≥ 0` as in
//! [`vbi_core::track::Profile::SmoothDips`]) is then scored at the cost of a few inner products. This is
//! a global search; a DE over (spacing, depth, phase) is not, because the χ² of periodic joints
//! has a local minimum wherever some of the joints line up with some of the true ones. The loop
//! narrows the track effects' bounds to the scan's best pattern ([`crate::effects::Hints`]) and
//! fits them there with the full model.
//!
//! The interpolation between grid points is exact on the grid and second-order between
//! (`h = 0.1 m` against a 1.5 m dip: ≲ 0.5 % of a displacement's response), which is why the loop
//! refits. An acceleration channel's response to a dip is dominated by the stiffest mode it
//! excites and repeats, one period later, for a dip one wavelength `v/f` further on (0.82 m at
//! 100 km/h for a 34 Hz mode): on a 0.1 m grid a dip 4 cm off the truth then removes 9 % less χ²,
//! and a dip one wavelength off can score higher than the grid points either side of the truth.
//! The grid is therefore at most an eighth of the shortest such wavelength ([`grid_step`]).
//!
//! ## One pass for all grid points
//! `g_k` is the response of the coupled system, from rest, to the loads of the dip at `x_k` alone
//! (linearity: the response with the dip less the one without it). The system's matrices depend on
//! the train's position only, so every `g_k` of a record comes out of **one** time-stepping pass
//! with a column per grid point ([`crate::stepper`]: one small factorisation per step for all
//! columns; a column is zero until the leading axle meets its dip, and once the train has left
//! the bridge only the bridge's modes are stepped). `c` is a matrix–vector and `G` a
//! matrix–matrix product over the records. This is the computation of the old path — two
//! simulations per grid point and record through the core's solver, differenced
//! ([`Method::PerPoint`], kept as the yardstick): the two agree to round-off. The per-point
//! difference loses about `log10(static/dip response) ≈ 2` of the 16 digits; the block pass
//! does not difference, and its elimination differs from the core's Cholesky by ≈ 1e-14 of
//! the peak (`crates/vbi-update/tests/stepper.rs` holds them to 1e-10 of each column's peak, and
//! the scan's patterns, depths and gains to 1e-9).
use crate::effects::DIP_WIDTH;
use crate::error::Result;
use crate::model::{BeamWithEffects, ModelState};
use crate::passage::{channel_coefficients, detrend, sigma_of, simulate_modal_reference, vehicle, Alignment, PassageTarget, Record};
use rayon::prelude::*;
use vbi_core::track::Profile;
use vbi_fe::modal::ModalModel;

/// The most response values the scan holds for one record (grid points × samples × channels):
/// 5·10⁸, 4 GB — a 60 m bridge (700 grid points) with four channels at 200 Hz for two minutes
/// needs 7·10⁷.
pub const MAX_SCAN_VALUES: usize = 500_000_000;

/// The coarsest grid step of the scan (m); finer where the response varies faster along the track
/// ([`grid_step`]).
pub const GRID: f64 = 0.1;

/// Grid points per wavelength `v/f` of the fastest response the model holds (module docs).
pub const GRID_PER_WAVELENGTH: f64 = 8.0;

/// The finest grid step of the scan (m): its cost grows as the inverse square of the step.
pub const MIN_GRID: f64 = 0.02;

/// The scan's grid step for a model and records: [`GRID`], or finer where the fastest mode kept
/// (frequency `f`) and the slowest train (`v`) make the response of a dip change over `v/f`
/// along the track — a dip one wavelength further on excites that mode one period later, and
/// between grid points an acceleration channel's response is not interpolated to the stated
/// accuracy unless the step is a small part of it: `min(GRID, v/(8 f))`, at least [`MIN_GRID`].
pub fn grid_step(target: &PassageTarget, modal: &ModalModel) -> f64 {
    let v = target.records.iter().map(|(_, al)| al.speed).fold(f64::INFINITY, f64::min);
    let f = modal.omega.iter().copied().fold(0.0f64, f64::max) / (2.0 * std::f64::consts::PI);
    if !(v.is_finite() && v > 0.0 && f > 0.0) {
        return GRID;
    }
    (v / (GRID_PER_WAVELENGTH * f)).clamp(MIN_GRID, GRID)
}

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

/// A unit dip starting at `x`.
fn unit_dip(x: f64) -> Profile {
    Profile::SmoothDip { at: x, depth: UNIT, width: DIP_WIDTH }
}

/// Each channel of a record's simulated series (laid out channel after channel) projected like
/// the residual (offset and drift removed) and weighted by 1/σ, in place.
fn project(rec: &Record, g: &mut [f64]) {
    let n = rec.values[0].len();
    for (c, s) in g.chunks_mut(n).enumerate() {
        let sg = sigma_of(rec, c);
        let d = detrend(&rec.channels[c], s);
        s.iter_mut().zip(d).for_each(|(v, d)| *v = d / sg);
    }
}

/// The responses `g(x)` of a record to unit-depth dips starting at `xs` (ascending), divided by
/// the depth: column-major, one column of `channels × samples` per dip, projected and weighted.
/// One time-stepping pass with a column per dip ([`crate::stepper`]), the columns split in chunks
/// over the threads; vehicles the stepper does not take are simulated once per dip.
pub fn dip_responses(rec: &Record, al: &Alignment, modal: &ModalModel, st: &ModelState, xs: &[f64]) -> Result<Vec<f64>> {
    let n = rec.values[0].len();
    let rows = n * rec.channels.len();
    let veh = vehicle(st, rec)?;
    let coeff = channel_coefficients(modal, st.span, rec)?;
    let sub = crate::passage::substeps(modal, &veh, rec.dt);
    // the train's frame (mirrored for a train running right to left): a contact at x of it is at
    // the bridge's `x` or `L − x`, and meets a dip's slope with the sign of its direction
    let (run_modal, _) = crate::passage::travel_frame(modal, &Profile::None, rec, st.span);
    let mirrored = rec.train_spec.direction == crate::passage::Travel::RightToLeft;
    let (span, sign) = (st.span, if mirrored { -1.0 } else { 1.0 });
    let Some(planar) = crate::stepper::Planar::new(&run_modal, &veh, rec.dt / sub as f64)? else {
        return dip_responses_per_point(rec, al, modal, st, xs);
    };
    let (v, x0) = (al.speed, al.x0);
    let chunk = xs.len().div_ceil(4 * rayon::current_num_threads()).max(1);
    let parts: Vec<Vec<f64>> = xs
        .par_chunks(chunk)
        .map(|part| {
            let mut g = vec![0.0; rows * part.len()];
            planar.run(
                part.len(),
                (n - 1) * sub + 1,
                v,
                x0,
                false,
                |_t, pos, loads| {
                    for (i, &xt) in pos.iter().enumerate() {
                        let x = if mirrored { span - xt } else { xt };
                        let lo = part.partition_point(|&s| s < x - DIP_WIDTH - GRID);
                        let hi = part.partition_point(|&s| s <= x + GRID);
                        for (j, &s) in part.iter().enumerate().take(hi).skip(lo) {
                            let (r, d, dd) = unit_dip(s).eval(x);
                            loads.push(crate::stepper::ProfileLoad { col: j, contact: i, r: (r, sign * v * d, v * v * dd) });
                        }
                    }
                },
                |step, col, q, qa| {
                    if step % sub != 0 {
                        return;
                    }
                    for (c, (cf, acc)) in coeff.iter().enumerate() {
                        let src = if *acc { qa } else { q };
                        g[col * rows + c * n + step / sub] = src.iter().zip(cf).map(|(a, b)| a * b).sum();
                    }
                },
            )?;
            for col in g.chunks_mut(rows) {
                project(rec, col);
                col.iter_mut().for_each(|x| *x /= UNIT);
            }
            Ok(g)
        })
        .collect::<Result<_>>()?;
    if parts.iter().flatten().any(|x| !x.is_finite()) {
        return dip_responses_per_point(rec, al, modal, st, xs);
    }
    Ok(parts.concat())
}

/// [`dip_responses`] the old way: two simulations per dip through the core's solver, with and
/// without the dip on the state's rail profile, differenced (the yardstick of the block pass).
#[doc(hidden)]
pub fn dip_responses_per_point(rec: &Record, al: &Alignment, modal: &ModalModel, st: &ModelState, xs: &[f64]) -> Result<Vec<f64>> {
    let n = rec.values[0].len();
    let response = |profile: &Profile| -> Result<Vec<f64>> {
        let mut g = simulate_modal_reference(modal, st, profile, rec, al.speed, al.x0, n)?.concat();
        project(rec, &mut g);
        Ok(g)
    };
    let base = response(&st.profile)?;
    let cols: Vec<Vec<f64>> = xs
        .par_iter()
        .map(|&x| {
            let with = match &st.profile {
                Profile::None => unit_dip(x),
                other => Profile::Sum(vec![other.clone(), unit_dip(x)]),
            };
            Ok(response(&with)?.iter().zip(&base).map(|(a, b)| (a - b) / UNIT).collect())
        })
        .collect::<Result<_>>()?;
    Ok(cols.concat())
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// How the scan tabulates the dip responses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// One time-stepping pass per record with a column per grid point.
    Block,
    /// Two simulations per grid point and record through the core's solver (the old way).
    PerPoint,
}

/// `c_k = ⟨g_k, r⟩` and `G = gᵀg` (column-major, k × k) of the unit-dip responses `g_k` at the
/// grid points `xs` against the declared model's residual `r` (both in units of σ), summed over
/// the records; and `χ² = rᵀr`.
fn normal_equations(
    target: &PassageTarget,
    declared: &BeamWithEffects,
    method: Method,
    modal: &ModalModel,
    st: &crate::model::ModelState,
    xs: &[f64],
) -> Result<(Vec<f64>, Vec<f64>, f64)> {
    let k_n = xs.len();
    let mut c = vec![0.0; k_n];
    let mut gram = vec![0.0; k_n * k_n];
    let mut chi2 = 0.0;
    for (rr, (rec, al)) in target.residuals(declared, &[])?.iter().zip(&target.records) {
        let mut r = Vec::new();
        for (ci, ch) in rr.iter().enumerate() {
            let sg = sigma_of(rec, ci);
            r.extend(ch.iter().map(|v| v / sg));
        }
        chi2 += dot(&r, &r);
        // the responses of every grid point are held at once: grid points × samples × channels
        let values = k_n as f64 * rec.values.first().map_or(0, Vec::len) as f64 * rec.channels.len() as f64;
        vbi_io::Budget::new("response values of the track scan (grid points × samples × channels)", MAX_SCAN_VALUES as f64)
            .check(values, 8.0)?;
        let g = match method {
            Method::Block => dip_responses(rec, al, modal, st, xs)?,
            Method::PerPoint => dip_responses_per_point(rec, al, modal, st, xs)?,
        };
        let rows = r.len();
        c.par_iter_mut().zip(g.par_chunks(rows)).for_each(|(ck, gk)| *ck += dot(gk, &r));
        let gm = faer::MatRef::from_column_major_slice(&g, rows, k_n);
        let block = k_n.div_ceil(4 * rayon::current_num_threads()).max(1);
        gram.par_chunks_mut(k_n * block).enumerate().for_each(|(b, out)| {
            let cols = out.len() / k_n;
            let dst = faer::MatMut::from_column_major_slice_mut(out, k_n, cols);
            faer::linalg::matmul::matmul(dst, faer::Accum::Add, gm.transpose(), gm.subcols(b * block, cols), 1.0, faer::Par::Seq);
        });
    }
    Ok((c, gram, chi2))
}

/// Scan the declared model's residual for rail dips (see module docs).
pub fn scan(target: &PassageTarget, declared: &BeamWithEffects) -> Result<TrackScan> {
    scan_with(target, declared, Method::Block)
}

/// [`scan`] with the responses tabulated by `method`.
pub fn scan_with(target: &PassageTarget, declared: &BeamWithEffects, method: Method) -> Result<TrackScan> {
    let st = declared.state(&[])?;
    let modal = crate::passage::passage_modal(&st, target.dt())?;
    // a wheel is behind the support its train leaves over while its vehicle is on the bridge:
    // beyond L for trains running left to right, before 0 for those running right to left
    let dirs = |d: crate::passage::Travel| target.records.iter().any(|(r, _)| r.train_spec.direction == d);
    let x_lo = -0.5 * DIP_WIDTH - if dirs(crate::passage::Travel::RightToLeft) { reach(target) } else { 0.0 };
    let x_hi = st.span + if dirs(crate::passage::Travel::LeftToRight) { reach(target) } else { 0.5 * DIP_WIDTH };
    // the grid and its Gram matrix (k² values) within the budget before anything is allocated
    let h = grid_step(target, &modal);
    let k_f = ((x_hi - x_lo) / h).floor() + 1.0;
    let budget = vbi_io::Budget::new("values of the track scan's Gram matrix (grid points²)", MAX_SCAN_VALUES as f64);
    budget.check(k_f * k_f, 8.0)?;
    let k_n = k_f as usize;
    let xs: Vec<f64> = (0..k_n).map(|k| x_lo + k as f64 * h).collect();
    let (c, gram, chi2) = normal_equations(target, declared, method, &modal, &st, &xs)?;
    let gram = |i: usize, j: usize| gram[j * k_n + i];
    let score = |u: &[(usize, f64)]| -> Option<(f64, f64)> {
        let b: f64 = u.iter().map(|(k, w)| w * c[*k]).sum();
        let a: f64 = u.iter().map(|(i, wi)| u.iter().map(|(j, wj)| wi * wj * gram(*i, *j)).sum::<f64>()).sum();
        (b > 0.0 && a > 0.0).then(|| (b / a, b * b / a))
    };
    // a dip starting at x, as grid weights
    let weights = |x: f64, u: &mut Vec<(usize, f64)>| {
        let s = (x - x_lo) / h;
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
        .filter_map(|k| score(&[(k, 1.0)]).map(|(d, gain)| Found { spacing: None, first: x_lo + k as f64 * h, depth: d, chi2_gain: gain }))
        .fold(None, |a, b| best(a, Some(b)));
    let stretch = x_hi - x_lo;
    let mut spacings = vec![SPACINGS.0];
    while let Some(&s) = spacings.last().filter(|&&s| s < SPACINGS.1) {
        spacings.push(s * (1.0 + h / stretch));
    }
    let joints = spacings
        .par_iter()
        .map(|&s| {
            let mut found = None;
            let mut u = Vec::new();
            for f in (0..).map(|i| i as f64 * h).take_while(|f| *f < s) {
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
    Ok(TrackScan { grid: h, stretch, chi2, dip, joints })
}
