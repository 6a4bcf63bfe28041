//! Design sanity of a frame model: every member under dead load plus a train, against yield and
//! against flexural buckling — the check a designer would have made, used to refuse a model that
//! no engineer could have built (a floor beam of 5 mm plates, a diagonal that buckles under one
//! freight train).
//!
//! **Loads.** Dead load: the weight of every element (ρA + non-structural mass per metre, times
//! g), half at each end node, and of the point masses. Live load: the train's axles as static
//! vertical forces on the track, each split between the two rails and between the rail nodes on
//! either side of it (linear), moved along the bridge in steps of `step` from the first axle's
//! arrival until the last has left. Influence lines: one static solution per rail station (one
//! factorisation of K, a right-hand side per station); the response to a position of the train
//! is their sum weighted by the axle loads — exact for the linear static model.
//!
//! **Internal forces.** At both ends of every element (so at every node along a divided member),
//! the axial force N and the bending moments M_y, M_z from the element's end forces (see
//! [`crate::element`]); a member's extreme fibre stress is `|N|/A + |M_y| z_max/I_y + |M_z| y_max/I_z`
//! at the section's fibre points (N/A alone for a section without fibres).
//!
//! **Checks** (EN 1993-1-1), with the design values of the loads unfactored (a service check of
//! an existing bridge, not a design to the code's ultimate limit state):
//! * yield: the extreme fibre stress over f_y;
//! * compression members: flexural buckling about the weaker axis with the system length L of the
//!   member (pinned ends, k = 1), `N_cr = π²E·I_min/L²`, `λ̄ = √(A f_y/N_cr)`,
//!   `Φ = ½[1 + α(λ̄ − 0.2) + λ̄²]`, `χ = 1/(Φ + √(Φ² − λ̄²)) ≤ 1`, α = 0.49 (curve c, built-up
//!   riveted sections), and the beam-column interaction taken linearly
//!   `N/(χ A f_y) + σ_bending/f_y` (§6.3.3 with the interaction factors at 1).
//!
//! * plate slenderness (EN 1993-1-1 Table 5.2, the class 3 limits with ε = √(235/f_y)): a web
//!   c/t ≤ 124ε (internal part in bending), a box flange c/t ≤ 42ε (internal part in
//!   compression), a double-T flange outstand c/t ≤ 14ε — a plate beyond them buckles locally
//!   before it yields, which no riveted section of the period was built with. Box and double-T
//!   sections only (a generic section has no plates to check), also where a racking factor raised
//!   their second moments beyond the plates' ([`crate::model::Section::plate_shape`]).
//!
//! The utilisation of a member is the largest of these over its points and the train's positions;
//! above 1 the member fails its service check.
use crate::error::{FrameError, Result};
use crate::model::dist;
use crate::modes::Frame;
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Settings of the service check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignOptions {
    /// Yield strength (Pa).
    pub fy: f64,
    /// Imperfection factor of the buckling curve (curve c: 0.49).
    pub alpha: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Step of the train's position (m).
    pub step: f64,
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions { fy: 235e6, alpha: 0.49, g: 9.81, step: 0.45 }
    }
}

/// What governs a member's utilisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Governing {
    /// The extreme fibre stress.
    Yield,
    /// Flexural buckling with bending.
    Buckling,
    /// A plate's slenderness beyond the class 3 limit.
    Plate,
}

/// The largest plate slenderness of a section over its class 3 limit (0 for a generic section),
/// for yield strength `fy` (module docs).
pub fn plate_slenderness(shape: &crate::model::Shape, fy: f64) -> f64 {
    use crate::model::Shape;
    let eps = (235e6 / fy).sqrt();
    match *shape {
        Shape::Box { b, h, tf, tw } => ((h - 2.0 * tf) / tw / (124.0 * eps)).max((b - 2.0 * tw) / tf / (42.0 * eps)),
        Shape::IShape { b, h, tf, tw } => ((h - 2.0 * tf) / tw / (124.0 * eps)).max((b - tw) / 2.0 / tf / (14.0 * eps)),
        Shape::Generic { .. } => 0.0,
    }
}

/// One member's check.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MemberCheck {
    /// Member.
    pub member: String,
    /// Its section.
    pub section: String,
    /// Largest extreme fibre stress (Pa).
    pub stress: f64,
    /// Largest compression (N, positive).
    pub compression: f64,
    /// Buckling resistance χ A f_y (N).
    pub resistance: f64,
    /// Non-dimensional slenderness λ̄.
    pub slenderness: f64,
    /// Utilisation (≤ 1 passes).
    pub utilisation: f64,
    /// What governs it.
    pub governing: Governing,
}

/// The buckling reduction factor χ of EN 1993-1-1 §6.3.1.2 for slenderness λ̄ and imperfection α.
pub fn chi(lambda: f64, alpha: f64) -> f64 {
    if lambda <= 0.2 {
        return 1.0;
    }
    let phi = 0.5 * (1.0 + alpha * (lambda - 0.2) + lambda * lambda);
    (1.0 / (phi + (phi * phi - lambda * lambda).sqrt())).min(1.0)
}

/// Flexural buckling of a pinned strut: (λ̄, N_b,Rd = χ A f_y) for area `a`, weaker second moment
/// `i_min`, modulus `e`, system length `l`, yield `fy` and imperfection `alpha` (module docs).
pub fn buckling_resistance(a: f64, i_min: f64, e: f64, l: f64, fy: f64, alpha: f64) -> (f64, f64) {
    let ncr = std::f64::consts::PI.powi(2) * e * i_min / (l * l);
    let lambda = (a * fy / ncr).sqrt();
    (lambda, chi(lambda, alpha) * a * fy)
}

/// The utilisation of a point carrying axial force `n` (tension positive) and an extreme bending
/// stress `bend` (Pa) in a member of area `a` and buckling resistance `nb`: the larger of the
/// yield ratio `(|N|/A + σ_b)/f_y` and, in compression, the interaction `N/N_b,Rd + σ_b/f_y`.
pub fn utilisation(n: f64, bend: f64, a: f64, nb: f64, fy: f64) -> (f64, Governing) {
    let uy = (n.abs() / a + bend) / fy;
    let ub = if n < 0.0 { -n / nb + bend / fy } else { 0.0 };
    if ub > uy {
        (ub, Governing::Buckling)
    } else {
        (uy, Governing::Yield)
    }
}

/// A check point: an element end, with what its stresses need.
struct Point {
    member: usize,
    element: usize,
    /// ξ = 0 (element start) or 1 (end).
    xi: f64,
}

/// The rows that give (N, M_y, M_z) at a point from its element's twelve global displacements:
/// the local stiffness rows of the end forces (N from row 6, the moments interpolated between
/// the ends' rows 4/10 and 5/11 at ξ) times the element's rotation, formed once per point so that
/// each load case costs three dot products of twelve.
fn force_rows(p: &Point, kl: &crate::element::M12, rot: &[[f64; 3]; 3]) -> [[f64; 12]; 3] {
    let mut local = [[0.0; 12]; 3];
    for c in 0..12 {
        local[0][c] = kl[6][c];
        local[1][c] = -kl[4][c] * (1.0 - p.xi) + kl[10][c] * p.xi;
        local[2][c] = -kl[5][c] * (1.0 - p.xi) + kl[11][c] * p.xi;
    }
    // local displacements are R·d per node block: a row g acting on them is gᵀR on the global ones
    let mut rows = [[0.0; 12]; 3];
    for (row, l) in rows.iter_mut().zip(&local) {
        for blk in 0..4 {
            for k in 0..3 {
                row[3 * blk + k] = (0..3).map(|i| l[3 * blk + i] * rot[i][k]).sum();
            }
        }
    }
    rows
}

/// The dead load as nodal loads `(mesh node, DOF, N)`: each element's weight (structural and
/// non-structural mass per metre) in halves at its two nodes, and the point masses' weights,
/// downwards (−z). Lumping leaves out the span moments of the self-weight within an element
/// (w l²/12 at its ends, against which a member's end moments from the frame action are large
/// for the divided members and small for a one-element chord panel).
pub fn dead_load(fr: &Frame, g: f64) -> Vec<(usize, usize, f64)> {
    let mesh = fr.mesh();
    let mut loads: Vec<(usize, usize, f64)> = Vec::with_capacity(2 * mesh.elements.len());
    for el in &mesh.elements {
        let w = el.props.mu * g * el.l / 2.0;
        loads.extend(el.nodes.iter().map(|&node| (node, 2, -w)));
    }
    loads.extend(fr.model.masses.iter().map(|pm| (pm.node, 2, -pm.m * g)));
    loads
}

/// The check points (element ends) and their internal forces (N, M_y, M_z) per unit load at each
/// rail station and under the dead load (`infl[point][station or ns]`), and the stations' x.
#[allow(clippy::type_complexity)]
fn influence(fr: &Frame, opt: &DesignOptions, only: Option<&[bool]>) -> Result<(Vec<Point>, Vec<Vec<[f64; 3]>>, Vec<f64>)> {
    let model = &fr.model;
    let mesh = fr.mesh();
    let rails = fr.checked_rails()?;
    let ns = rails[0].len();
    let n = mesh.n_free();
    // right-hand sides: a unit downward load at each station, then the dead load
    let mut rhs = Mat::<f64>::zeros(n, ns + 1);
    for s in 0..ns {
        for r in &rails {
            if let Some(f) = mesh.dof(r[s].1, 2) {
                rhs[(f, s)] -= 0.5;
            }
        }
    }
    for (node, d, v) in dead_load(fr, opt.g) {
        if let Some(f) = mesh.dof(node, d) {
            rhs[(f, ns)] += v;
        }
    }
    let llt = fr
        .system
        .k
        .sp_cholesky(faer::Side::Lower)
        .map_err(|e| FrameError::Singular { file: model.file.clone(), reason: format!("K not positive definite ({e:?})") })?;
    llt.solve_in_place(rhs.as_mut());
    let mut points = Vec::new();
    for (mi, els) in mesh.member_elements.iter().enumerate() {
        if only.is_some_and(|o| !o.get(mi).copied().unwrap_or(true)) {
            continue;
        }
        for &e in els {
            points.push(Point { member: mi, element: e, xi: 0.0 });
        }
        if let Some(&last) = els.last() {
            points.push(Point { member: mi, element: last, xi: 1.0 });
        }
    }
    // influence of each station and the dead load, per point: [point][case] → (N, My, Mz)
    let cases: Vec<Vec<f64>> = (0..=ns).map(|c| mesh.expand(&(0..n).map(|i| rhs[(i, c)]).collect::<Vec<_>>())).collect();
    let infl: Vec<Vec<[f64; 3]>> = points
        .iter()
        .map(|p| {
            let el = &mesh.elements[p.element];
            let rows = force_rows(p, el.local_stiffness(), &el.rot);
            let (a, b) = (6 * el.nodes[0], 6 * el.nodes[1]);
            cases
                .iter()
                .map(|u| {
                    let d = |c: usize| if c < 6 { u[a + c] } else { u[b + c - 6] };
                    rows.map(|row| (0..12).map(|c| row[c] * d(c)).sum())
                })
                .collect()
        })
        .collect();
    let xs: Vec<f64> = rails[0].iter().map(|(x, _)| *x).collect();
    Ok((points, infl, xs))
}

/// Per position of the train (first axle from the first station on, in steps of `step`, until the
/// last axle has left): the (station, share of the axle loads) of the axles on the bridge.
fn train_positions(xs: &[f64], axles: &[(f64, f64)], step: f64) -> Vec<Vec<(usize, f64)>> {
    let ns = xs.len();
    let (x_first, x_last) = (xs[0], xs[ns - 1]);
    let last = axles.iter().map(|a| a.0).fold(0.0, f64::max);
    let mut positions: Vec<Vec<(usize, f64)>> = Vec::new();
    let mut x0 = x_first;
    while x0 <= x_last + last + 1e-9 {
        let mut w = Vec::new();
        for &(off, load) in axles {
            let x = x0 - off;
            if !(x_first..=x_last).contains(&x) {
                continue;
            }
            let k = xs.partition_point(|&s| s < x).min(ns - 1);
            if k == 0 || (xs[k] - x).abs() < 1e-12 {
                w.push((k, load));
            } else {
                let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
                w.push((k - 1, load * (1.0 - t)));
                w.push((k, load * t));
            }
        }
        positions.push(w);
        x0 += step;
    }
    positions
}

/// A check point's section constants.
struct Pc {
    zm: f64,
    ym: f64,
    a: f64,
    iy: f64,
    iz: f64,
    nb: f64,
}

/// Train positions superposed per block: the block's internal forces are one matrix product.
const POSITION_BLOCK: usize = 64;

/// Per point, over the train's positions: the largest stress, compression and utilisation. The
/// utilisation is the larger of the largest yield ratio (the largest stress over f_y) and the
/// largest buckling interaction, which names the governing check: the same as the largest over
/// the positions of [`utilisation`] at each. The internal forces of a block of positions are `Q = W S`: W (positions × cases) the axle loads' shares of each station and 1 for
/// the dead load, S (cases × 3·points) the influences — one dense product instead of a sum per
/// axle (W is about half full: a train covers the span).
#[allow(clippy::type_complexity)]
fn position_maxima(
    pc: &[Pc],
    infl: &[Vec<[f64; 3]>],
    ns: usize,
    positions: &[Vec<(usize, f64)>],
    fy: f64,
) -> (Vec<f64>, Vec<f64>, Vec<(f64, Governing)>) {
    let np = pc.len();
    let s = Mat::<f64>::from_fn(ns + 1, 3 * np, |c, col| infl[col % np][c][col / np]);
    // per point over the positions: the largest stress (its yield utilisation is stress/f_y) and
    // the largest buckling interaction N/N_b,Rd + σ_b/f_y (in compression)
    let (mut stress, mut comp, mut buckling) = (vec![0.0f64; np], vec![0.0f64; np], vec![f64::NEG_INFINITY; np]);
    let mut q = Mat::<f64>::zeros(POSITION_BLOCK, 3 * np);
    let inv_fy = 1.0 / fy;
    for block in positions.chunks(POSITION_BLOCK) {
        let nb = block.len();
        let mut w = Mat::<f64>::zeros(nb, ns + 1);
        for (r, pos) in block.iter().enumerate() {
            w[(r, ns)] = 1.0;
            for &(st, l) in pos {
                w[(r, st)] += l;
            }
        }
        faer::linalg::matmul::matmul(q.as_mut().subrows_mut(0, nb), faer::Accum::Replace, w.as_ref(), s.as_ref(), 1.0, faer::Par::Seq);
        // point by point (faer's columns are contiguous), branch-free over the block's positions
        for (pi, c) in pc.iter().enumerate() {
            let (nn, my, mz) = (&q.col_as_slice(pi)[..nb], &q.col_as_slice(np + pi)[..nb], &q.col_as_slice(2 * np + pi)[..nb]);
            let (zm_iy, ym_iz, inv_a, inv_nb) = (c.zm / c.iy, c.ym / c.iz, 1.0 / c.a, 1.0 / c.nb);
            let (mut st, mut cm, mut bk) = (stress[pi], comp[pi], buckling[pi]);
            for r in 0..nb {
                let (n, m1, m2) = (nn[r], my[r], mz[r]);
                let bend = m1.abs() * zm_iy + m2.abs() * ym_iz;
                st = st.max(n.abs() * inv_a + bend);
                cm = cm.max(-n);
                bk = bk.max(if n < 0.0 { -n * inv_nb + bend * inv_fy } else { 0.0 });
            }
            (stress[pi], comp[pi], buckling[pi]) = (st, cm, bk);
        }
    }
    let best = stress
        .iter()
        .zip(&buckling)
        .map(|(&st, &bk)| if bk > st * inv_fy { (bk, Governing::Buckling) } else { (st * inv_fy, Governing::Yield) })
        .collect();
    (stress, comp, best)
}

/// Check every member under dead load plus `axles` (offset behind the first axle m, load N),
/// see module docs. Members come back in the model's order.
pub fn service_check(fr: &Frame, axles: &[(f64, f64)], opt: &DesignOptions) -> Result<Vec<MemberCheck>> {
    service_check_members(fr, axles, opt, None)
}

/// [`service_check`] of the members `only` marks (all when `None`); the others come back with
/// utilisation 0 (for a derivative where they lie far below their limit, which a small change of
/// the model cannot bring them to).
pub fn service_check_members(fr: &Frame, axles: &[(f64, f64)], opt: &DesignOptions, only: Option<&[bool]>) -> Result<Vec<MemberCheck>> {
    let model = &fr.model;
    let bad = |field: &str, v: f64| FrameError::Invalid {
        field: field.into(),
        value: v.to_string(),
        reason: "must be positive and finite".into(),
    };
    for (f, v) in [("fy", opt.fy), ("g", opt.g), ("step", opt.step)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(f, v));
        }
    }
    let (points, infl, xs) = influence(fr, opt, only)?;
    let (ns, mesh) = (xs.len(), fr.mesh());
    let mut positions = train_positions(&xs, axles, opt.step);
    if positions.is_empty() {
        positions.push(vec![]);
    }
    let mut out: Vec<MemberCheck> = model
        .members
        .iter()
        .enumerate()
        .map(|(mi, mb)| {
            let checked = only.is_none_or(|o| o.get(mi).copied().unwrap_or(true));
            let plate = if checked { plate_slenderness(model.sections[mb.section].plate_shape(), opt.fy) } else { 0.0 };
            MemberCheck {
                member: mb.name.clone(),
                section: model.sections[mb.section].name.clone(),
                stress: 0.0,
                compression: 0.0,
                resistance: f64::INFINITY,
                slenderness: 0.0,
                utilisation: plate,
                governing: Governing::Plate,
            }
        })
        .collect();
    // per point: its section's constants
    let mut pc = Vec::with_capacity(points.len());
    for p in &points {
        let mb = &model.members[p.member];
        let sec = &model.sections[mb.section];
        let props = &mesh.elements[p.element].props;
        let (zm, ym) = sec.fibres.iter().fold((0.0f64, 0.0f64), |(z, y), f| (z.max(f.1.abs()), y.max(f.0.abs())));
        let lm = dist(model.nodes[mb.nodes[0]].x, model.nodes[mb.nodes[1]].x);
        let (lambda, nb) = buckling_resistance(props.a, props.iy.min(props.iz), props.e, lm, opt.fy, opt.alpha);
        let c = &mut out[p.member];
        c.resistance = nb;
        c.slenderness = lambda;
        pc.push(Pc { zm, ym, a: props.a, iy: props.iy, iz: props.iz, nb });
    }
    let (stress, comp, best) = position_maxima(&pc, &infl, ns, &positions, opt.fy);
    // each member's maxima over its points, in the points' order (the first to reach a maximum
    // names the governing check, as position by position would)
    for (pi, p) in points.iter().enumerate() {
        let c = &mut out[p.member];
        c.stress = c.stress.max(stress[pi]);
        c.compression = c.compression.max(comp[pi]);
        if best[pi].0 > c.utilisation {
            (c.utilisation, c.governing) = best[pi];
        }
    }
    Ok(out)
}
