//! The speed grid of the traffic Monte Carlo: each train's passage at a few speeds around its
//! catalogue speed, and how its expected damage at a point changes with the scatter of the speeds.
//!
//! **The speeds.** A train type's speed varies from passage to passage around its catalogue (line)
//! speed: a factor `s ~ N(1, cov²)` truncated to `1 ± 2 cov` (an assumption, stated in the report).
//! A traffic history holds ~10⁵ passages of each type, so by the law of large numbers its damage
//! from a type is the count times the **expected** damage of one passage, `E[D(s)]` — not the
//! damage at the mean speed, `D(E[s])`: D is far from linear in s (a passage's damage jumps by
//! 10–15 % between speeds 1 % apart where cycles cross the S-N curve's cut-off). The speed scatter
//! therefore scales each passage's damage by a constant `E_pk = E[D_pk(s)]/D_pk(1)` and widens no
//! band; the history-to-history spread of the trains' loads is the load level's
//! ([`crate::monte_carlo`]).
//!
//! **The grid.** The passages are co-simulated at the grid's speeds (independent work items,
//! cached like every passage), first `{1 − 2cov, 1, 1 + 2cov}`; `D_pk(s)` between them is
//! interpolated linearly in s (in ln D between positive values) and `E_pk` is its integral against
//! the truncated normal (composite Simpson, [`QUADRATURE`] intervals). A passage's damage at point
//! p in the Monte Carlo is the nominal one (as assessed: the direct run's where the direct FE check
//! put it in place, the net section) times `E_pk` from the modal chain. A point the nominal
//! passage does not damage takes no damage from the speed.
//!
//! **Checked against real passages.** The passages are also run midway between the nodes and the
//! expectation is formed again with them as nodes: per member and curve, the mix's expected daily
//! damage at its worst point from the grid against the refined grid. Where the worst relative
//! difference exceeds [`TOLERANCE`] (1 %), the refined grid is checked the same way against its own
//! midway passages, up to [`ROUNDS`] times. The grid used is always the finest, every passage run
//! among its nodes; the last check reported ([`SpeedGrid::checks`], passed or not) is the
//! difference the last refinement made, an estimate of the error of the grid before it (for the
//! O(h) convergence of a function with jumps the finest grid's error is about half of it).
//!
//! **Checked against direct passages** (on request, `verify_step` > 0; `--verify-speed-grid`):
//! passages at every `verify_step` of the speed over `1 ± 2 cov`, their damages taken as the
//! nodes of a dense grid, and its expectation compared with the grid's per member and curve
//! ([`SpeedGrid::verified`]): the error of the grid used, not of the one before it.
use crate::damage::StressHistories;
use crate::error::Result;
use crate::passage::{Passage, PassageSpec};
use crate::{Bridge, Observer, Workspace};
use vbi_fatigue::damage::{miner, TrafficMix};
use vbi_fatigue::rainflow::{count, Residue};
use vbi_fatigue::sn::SnCurve;

/// One check of the grid: its expectation against the refined grid's, or against a dense set of
/// passages (the module docs: checked against direct passages).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SpeedCheck {
    /// Nodes of the grid checked.
    pub nodes: usize,
    /// Speeds of the grid it is checked against (`2 nodes − 1` when refined).
    pub against: usize,
    /// Where the difference is largest.
    pub member: String,
    /// The curve.
    pub curve: String,
    /// The member's expected daily damage from the grid checked.
    pub coarse: f64,
    /// From the grid checked against (the refined one, or the dense passages).
    pub refined: f64,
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
    /// `expected[curve][point][train]` = E[D(s)]/D(1) over the speeds' distribution.
    #[serde(skip)]
    pub expected: Vec<Vec<Vec<f64>>>,
    /// The last round's check per member and curve.
    pub checks: Vec<SpeedCheck>,
    /// Passages co-simulated (or read from the cache) for the grid and its checks.
    pub passages: usize,
    /// The grid against passages at every `verify_step` of the speed (the module docs; empty when not
    /// asked), per member and curve.
    pub verified: Vec<SpeedCheck>,
    /// The spacing of those passages (0: not verified).
    pub verify_step: f64,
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

    /// `E[R(s)]` of curve c, point p, train k over `N(1, cov²)` truncated to the nodes' ends
    /// (module docs).
    pub fn expectation(&self, c: usize, p: usize, k: usize) -> f64 {
        let (a, b) = (self.nodes[0], self.nodes[self.nodes.len() - 1]);
        let h = (b - a) / QUADRATURE as f64;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..=QUADRATURE {
            let s = a + h * i as f64;
            let simpson = if i == 0 || i == QUADRATURE {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let w = simpson * (-0.5 * ((s - 1.0) / self.cov).powi(2)).exp();
            num += w * self.ratio_at(c, p, k, s);
            den += w;
        }
        num / den
    }
}

/// Composite Simpson intervals of the expectation over the speeds (even).
pub const QUADRATURE: usize = 400;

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

/// Build the grid with speed cov `cov` (module docs), verified against passages at every
/// `verify_step` of the speed when that is > 0 (the module docs: checked against direct passages).
pub fn build(inp: &GridInput, cov: f64, verify_step: f64, ws: &Workspace, observer: &dyn Observer) -> Result<SpeedGrid> {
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
        let coarse = grid_of(inp, &nodes, &known, cov, passages);
        nodes.extend(between);
        nodes.sort_by(f64::total_cmp);
        let fine = grid_of(inp, &nodes, &known, cov, passages);
        let checks = check(inp, &known[0].1, &coarse, &fine);
        let worst = checks.iter().map(|c| c.error).fold(0.0, f64::max);
        if worst <= TOLERANCE || round == ROUNDS {
            let grid = SpeedGrid { checks, ..fine };
            return if verify_step > 0.0 { verify(inp, grid, verify_step, &mut known, &run) } else { Ok(grid) };
        }
        round += 1;
    }
}

/// Speeds in `[a, b]` every `step` (both ends included).
fn every(a: f64, b: f64, step: f64) -> Vec<f64> {
    let n = ((b - a) / step).round().max(1.0) as usize;
    (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
}

/// The grid's expectation against the one over passages at every `step` of the speed across the
/// grid's span (each a direct co-simulation, the grid's own nodes reused where they coincide):
/// per member and curve, the expected daily damage at the worst point ([`SpeedGrid::verified`]).
/// What it costs is `span/step + 1` passages a train, so it is a verification asked for
/// (`--verify-speed-grid`), not part of every run.
fn verify<F>(inp: &GridInput, grid: SpeedGrid, step: f64, known: &mut Vec<(f64, Vec<Vec<Vec<f64>>>)>, run: &F) -> Result<SpeedGrid>
where
    F: Fn(&[f64], &mut Vec<(f64, Vec<Vec<Vec<f64>>>)>) -> Result<usize>,
{
    let (a, b) = (grid.nodes[0], grid.nodes[grid.nodes.len() - 1]);
    let mut dense = every(a, b, step);
    // a node of the grid within a thousandth of the step is that speed
    for s in dense.iter_mut() {
        if let Some(k) = known.iter().find(|k| (k.0 - *s).abs() < 1e-3 * step) {
            *s = k.0;
        }
    }
    let todo: Vec<f64> = dense.iter().copied().filter(|s| !known.iter().any(|k| k.0 == *s)).collect();
    let extra = run(&todo, known)?;
    let reference = grid_of(inp, &dense, known, grid.cov, grid.passages + extra);
    let verified = check(inp, &known[0].1, &grid, &reference);
    Ok(SpeedGrid { verified, verify_step: step, passages: grid.passages + extra, ..grid })
}

/// The grid over `nodes` from the damages known at them (`known[i] = (speed, d[train][point][curve])`,
/// the nominal first).
fn grid_of(inp: &GridInput, nodes: &[f64], known: &[(f64, Vec<Vec<Vec<f64>>>)], cov: f64, passages: usize) -> SpeedGrid {
    let at = |f: f64| &known.iter().find(|k| (k.0 - f).abs() < 1e-12).map(|k| &k.1).unwrap_or(&known[0].1)[..];
    let (np, nc, nt) = (inp.points.len(), inp.curves.len(), inp.specs.len());
    let ratio: Vec<Vec<Vec<Vec<f64>>>> = (0..nc)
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
    let mut g =
        SpeedGrid { nodes: nodes.to_vec(), cov, ratio, expected: vec![], checks: vec![], passages, verified: vec![], verify_step: 0.0 };
    g.expected = (0..nc).map(|c| (0..np).map(|p| (0..nt).map(|k| g.expectation(c, p, k)).collect()).collect()).collect();
    g
}

/// Per member and curve, the mix's expected daily damage at its worst point (the nominal
/// passages' modal-chain damage `nominal[train][point][curve]` times each grid's `E_pk`), `coarse`
/// against `fine`.
fn check(inp: &GridInput, nominal: &[Vec<Vec<f64>>], coarse: &SpeedGrid, fine: &SpeedGrid) -> Vec<SpeedCheck> {
    let mut out = Vec::new();
    for m in crate::damage::members(inp.points) {
        for (c, curve) in inp.curves.iter().enumerate() {
            let (mut dc, mut df) = (0.0f64, 0.0f64);
            for p in (0..inp.points.len()).filter(|&p| inp.points[p].1 == *m) {
                let day = |g: &SpeedGrid| {
                    inp.mix.trains.iter().enumerate().map(|(k, (_, n))| n * nominal[k][p][c] * g.expected[c][p][k]).sum::<f64>()
                };
                dc = dc.max(day(coarse));
                df = df.max(day(fine));
            }
            let error = if df > 0.0 { (dc - df).abs() / df } else { 0.0 };
            let (nodes, against) = (coarse.nodes.len(), fine.nodes.len());
            out.push(SpeedCheck { nodes, against, member: m.clone(), curve: curve.label(), coarse: dc, refined: df, error });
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
            expected: vec![],
            checks: vec![],
            passages: 0,
            verified: vec![],
            verify_step: 0.0,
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

    #[test]
    fn the_expectation_over_the_truncated_normal_matches_closed_forms() {
        let g = SpeedGrid {
            nodes: vec![0.9, 1.0, 1.1],
            cov: 0.05,
            // R = e^{5(s−1)} (exact in logs between the nodes), and R = |s − 1| (through a zero:
            // linear pieces)
            ratio: vec![vec![vec![vec![(-0.5f64).exp(), 1.0, 0.5f64.exp()], vec![0.1, 0.0, 0.1]]]],
            expected: vec![],
            checks: vec![],
            passages: 0,
            verified: vec![],
            verify_step: 0.0,
        };
        // E[e^{aX}] for X ~ N(0, σ²) truncated at ±2σ: e^{a²σ²/2} (Φ(2 − aσ) − Φ(−2 − aσ))/(2Φ(2) − 1),
        // here aσ = 0.25 (Φ(1.75) = 0.959 940 843, Φ(−2.25) = 0.012 224 473)
        let e = (0.25f64 * 0.25 / 2.0).exp() * (0.959_940_843_136_183 - 0.012_224_472_655_044_7) / (2.0 * 0.977_249_868_051_820_8 - 1.0);
        assert!((g.expectation(0, 0, 0) - e).abs() < 1e-9, "{} {e}", g.expectation(0, 0, 0));
        // E|X| of N(0, σ²) truncated at ±2σ: 2σ(φ(0) − φ(2))/(2Φ(2) − 1)
        let phi = |x: f64| (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let big_phi_2 = 0.977_249_868_051_820_8;
        let closed = 2.0 * 0.05 * (phi(0.0) - phi(2.0)) / (2.0 * big_phi_2 - 1.0);
        assert!((g.expectation(0, 0, 1) - closed).abs() < 1e-9, "{} {closed}", g.expectation(0, 0, 1));
    }
}
