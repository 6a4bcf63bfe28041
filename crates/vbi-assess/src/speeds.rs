//! The speed grid of the traffic Monte Carlo: each train's passage at a few speeds around its
//! catalogue speed, and how its damage at a point changes with the speed.
//!
//! A train type's speed on the line is drawn per traffic history (its mean speed; the
//! passage-to-passage scatter around it averages out over the ~10⁵ passages of a history), as a
//! factor `s = 1 + cov·z`, clipped to the grid's ends `1 ± 2 cov`. The passages are
//! co-simulated at the grid's speeds `{1 − 2cov, 1, 1 + 2cov}` (independent work items, cached
//! like every passage), and a passage's damage at point p is the nominal one (as assessed:
//! the direct run's where the direct FE check put it in place, the net section) times
//! `R_pk(s) = D_pk(s)/D_pk(1)` from the modal chain at the grid's speeds, interpolated linearly in
//! s (in ln R between positive values). A point the nominal passage does not damage takes no
//! damage from the speed. The load level and the speed act separately (the product), an
//! approximation the check below does not cover.
//!
//! **Checked against real passages.** The passages are also run midway between the nodes, and at
//! each member and curve the daily damage of the mix with every train at that speed (its worst
//! point) is compared with the interpolated one. Where the worst relative difference exceeds
//! [`TOLERANCE`] (1 %), the check speeds become nodes and the grid is checked again midway between
//! the new nodes, up to [`ROUNDS`] times; the last check is reported ([`SpeedGrid::checks`]),
//! passed or not.
use crate::damage::StressHistories;
use crate::error::Result;
use crate::passage::{Passage, PassageSpec};
use crate::{Bridge, Observer, Workspace};
use vbi_fatigue::damage::{miner, TrafficMix};
use vbi_fatigue::rainflow::{count, Residue};
use vbi_fatigue::sn::SnCurve;

/// One check of the interpolation at a speed between the nodes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SpeedCheck {
    /// The speed factor.
    pub speed: f64,
    /// Where the difference is largest.
    pub member: String,
    /// The curve.
    pub curve: String,
    /// The member's daily damage from the grid.
    pub interpolated: f64,
    /// From the passages at that speed.
    pub simulated: f64,
    /// Their relative difference.
    pub error: f64,
}

/// The grid (module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SpeedGrid {
    /// The speed factors of the nodes, ascending (1 among them).
    pub nodes: Vec<f64>,
    /// The coefficient of variation of the speeds.
    pub cov: f64,
    /// `ratio[curve][point][train][node]` = D(node)/D(1) on the modal chain (1 where D(1) = 0).
    #[serde(skip)]
    pub ratio: Vec<Vec<Vec<Vec<f64>>>>,
    /// The last round's check per member and curve (its worst check speed).
    pub checks: Vec<SpeedCheck>,
    /// Passages co-simulated (or read from the cache) for the grid and its checks.
    pub passages: usize,
}

impl SpeedGrid {
    /// `R(s)` of curve c, point p, train k (module docs).
    pub fn ratio_at(&self, c: usize, p: usize, k: usize, s: f64) -> f64 {
        let (x, r) = (&self.nodes, &self.ratio[c][p][k]);
        let s = s.clamp(x[0], x[x.len() - 1]);
        let i = x.partition_point(|v| *v <= s).clamp(1, x.len() - 1) - 1;
        let w = (s - x[i]) / (x[i + 1] - x[i]);
        if r[i] > 0.0 && r[i + 1] > 0.0 {
            (r[i].ln() * (1.0 - w) + r[i + 1].ln() * w).exp()
        } else {
            r[i] * (1.0 - w) + r[i + 1] * w
        }
    }
}

/// What the grid needs of the assessment.
pub struct GridInput<'a> {
    /// The bridge.
    pub bridge: &'a Bridge,
    /// Its FMU.
    pub bridge_fmu: &'a std::path::Path,
    /// The nominal passages' specs and records, in the mix's order.
    pub specs: &'a [PassageSpec],
    /// Their records.
    pub passages: &'a [Passage],
    /// Check points (point, member).
    pub points: &'a [(String, String)],
    /// Dead-load stresses (MPa, as assessed).
    pub dead: &'a [f64],
    /// The net-section factor on the stresses.
    pub net: f64,
    /// The curves.
    pub curves: &'a [&'a dyn SnCurve],
    /// The mix.
    pub mix: &'a TrafficMix,
    /// Residue of the rainflow count.
    pub residue: Residue,
}

/// `d[point][curve]`: one passage's damage at every point on the modal chain.
fn damages(inp: &GridInput, spec: &PassageSpec, p: &Passage) -> Result<Vec<Vec<f64>>> {
    let h = StressHistories { train: spec.name.clone(), time: vec![], stress: inp.bridge.stresses(p)? };
    (0..inp.points.len())
        .map(|i| {
            let s: Vec<f64> = h.stress[i].iter().map(|x| x * inp.net).collect();
            let cy = count(&format!("{} at {:.3} speed at {}", spec.name, spec.speed_factor, inp.points[i].0), &s, inp.residue)?;
            Ok(inp.curves.iter().map(|c| miner(&cy, *c, inp.dead[i])).collect())
        })
        .collect()
}

/// The most rounds of refinement: a grid whose check fails has its check speeds made nodes and
/// is checked again between them, at most this many times.
pub const ROUNDS: usize = 1;

/// The relative error of the interpolated daily damage above which the grid is refined.
pub const TOLERANCE: f64 = 0.01;

/// The grid's first nodes beside the nominal speed: `1 ± 2 cov`.
fn first_nodes(cov: f64) -> Vec<f64> {
    vec![1.0 - 2.0 * cov, 1.0, 1.0 + 2.0 * cov]
}

/// Speeds midway between nodes.
fn midway(nodes: &[f64]) -> Vec<f64> {
    nodes.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
}

/// Every speed factor besides 1 that [`build`] may run passages at, were every round refined:
/// the work items a distributed run computes ahead (into the shared cache), in the very floats
/// the grid computes them with (so their cache keys are the grid's).
pub fn planned_speeds(cov: f64) -> Vec<f64> {
    let mut nodes = first_nodes(cov);
    let mut out = vec![nodes[0], nodes[2]];
    for _ in 0..=ROUNDS {
        let between = midway(&nodes);
        out.extend(&between);
        nodes.extend(between);
        nodes.sort_by(f64::total_cmp);
    }
    out
}

/// Build the grid with speed cov `cov` (module docs).
pub fn build(inp: &GridInput, cov: f64, ws: &Workspace, observer: &dyn Observer) -> Result<SpeedGrid> {
    use rayon::prelude::*;
    let nt = inp.specs.len();
    // damages d[train][point][curve] per speed factor, the nominal's from its passages
    let mut known: Vec<(f64, Vec<Vec<Vec<f64>>>)> =
        vec![(1.0, inp.specs.par_iter().zip(inp.passages).map(|(s, p)| damages(inp, s, p)).collect::<Result<_>>()?)];
    let run = |speeds: &[f64], known: &mut Vec<(f64, Vec<Vec<Vec<f64>>>)>| -> Result<usize> {
        let specs: Vec<PassageSpec> = speeds.iter().flat_map(|&f| inp.specs.iter().map(move |s| s.at_speed(f))).collect();
        let runs = crate::run_passages(inp.bridge, inp.bridge_fmu, &specs, ws, observer)?;
        let d: Vec<Vec<Vec<f64>>> = specs.par_iter().zip(&runs).map(|(s, p)| damages(inp, s, p)).collect::<Result<_>>()?;
        for (i, &f) in speeds.iter().enumerate() {
            known.push((f, d[i * nt..(i + 1) * nt].to_vec()));
        }
        Ok(specs.len())
    };
    let mut nodes = first_nodes(cov);
    let mut passages = run(&[nodes[0], nodes[2]], &mut known)?;
    let mut round = 0;
    loop {
        let between = midway(&nodes);
        passages += run(&between, &mut known)?;
        let grid = grid_of(inp, &nodes, &known, cov, passages);
        let at = |f: f64| &known.iter().find(|k| (k.0 - f).abs() < 1e-12).map(|k| &k.1).unwrap_or(&known[0].1)[..];
        // per member and curve, the worst over the check speeds
        let mut checks: Vec<SpeedCheck> = Vec::new();
        for &s in &between {
            for c in check(inp, &grid, s, |k, p, c| at(s)[k][p][c], |k, p, c| at(1.0)[k][p][c]) {
                match checks.iter_mut().find(|x| x.member == c.member && x.curve == c.curve) {
                    Some(x) if x.error >= c.error => {}
                    Some(x) => *x = c,
                    None => checks.push(c),
                }
            }
        }
        let worst = checks.iter().map(|c| c.error).fold(0.0, f64::max);
        if worst <= TOLERANCE || round == ROUNDS {
            return Ok(SpeedGrid { checks, ..grid });
        }
        round += 1;
        nodes.extend(between);
        nodes.sort_by(f64::total_cmp);
    }
}

/// The grid over `nodes` from the damages known at them.
fn grid_of(inp: &GridInput, nodes: &[f64], known: &[(f64, Vec<Vec<Vec<f64>>>)], cov: f64, passages: usize) -> SpeedGrid {
    let at = |f: f64| &known.iter().find(|k| (k.0 - f).abs() < 1e-12).map(|k| &k.1).unwrap_or(&known[0].1)[..];
    let (np, nc, nt) = (inp.points.len(), inp.curves.len(), inp.specs.len());
    let ratio = (0..nc)
        .map(|c| {
            (0..np)
                .map(|p| {
                    (0..nt)
                        .map(|k| {
                            let d1 = at(1.0)[k][p][c];
                            nodes.iter().map(|&f| if d1 > 0.0 { at(f)[k][p][c] / d1 } else { 1.0 }).collect()
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    SpeedGrid { nodes: nodes.to_vec(), cov, ratio, checks: vec![], passages }
}

/// The check at speed `s`: per member and curve the mix's daily damage at its worst point from
/// the grid against the passages at `s`.
fn check(
    inp: &GridInput,
    grid: &SpeedGrid,
    s: f64,
    sim: impl Fn(usize, usize, usize) -> f64,
    nominal: impl Fn(usize, usize, usize) -> f64,
) -> Vec<SpeedCheck> {
    let mut out = Vec::new();
    for m in crate::damage::members(inp.points) {
        for (c, curve) in inp.curves.iter().enumerate() {
            let (mut di, mut ds) = (0.0f64, 0.0f64);
            for p in (0..inp.points.len()).filter(|&p| inp.points[p].1 == *m) {
                let day = |d: &dyn Fn(usize) -> f64| inp.mix.trains.iter().enumerate().map(|(k, (_, n))| n * d(k)).sum::<f64>();
                di = di.max(day(&|k| nominal(k, p, c) * grid.ratio_at(c, p, k, s)));
                ds = ds.max(day(&|k| sim(k, p, c)));
            }
            let error = if ds > 0.0 { (di - ds).abs() / ds } else { 0.0 };
            out.push(SpeedCheck { speed: s, member: m.clone(), curve: curve.label(), interpolated: di, simulated: ds, error });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ratio_is_interpolated_in_logs_between_positive_nodes_and_clamped() {
        let g = SpeedGrid {
            nodes: vec![0.9, 1.0, 1.1],
            cov: 0.05,
            ratio: vec![vec![vec![vec![0.25, 1.0, 4.0], vec![0.0, 1.0, 3.0]]]],
            checks: vec![],
            passages: 0,
        };
        // a power law D ∝ s^k is exact in logs at the nodes and between them: 0.25 → 1 over a
        // tenth of the speed is ln 4 per 0.1
        assert!((g.ratio_at(0, 0, 0, 0.95) - 0.5).abs() < 1e-12);
        assert!((g.ratio_at(0, 0, 0, 1.05) - 2.0).abs() < 1e-12);
        // next to a zero: linear
        assert!((g.ratio_at(0, 0, 1, 0.95) - 0.5).abs() < 1e-12);
        // beyond the grid: its ends
        assert_eq!(g.ratio_at(0, 0, 0, 2.0), 4.0);
        assert_eq!(g.ratio_at(0, 0, 1, 0.5), 0.0);
    }
}
