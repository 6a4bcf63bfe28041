//! The direct FE check of the 3D stresses: the passage that damages most is re-run by direct
//! integration of the whole frame (`vbi_frame::stress::direct_response`, the same Rayleigh
//! damping) under its recorded contact forces, split to the rail nodes as in the modal model, and
//! the peak stresses compared at the points whose peak exceeds Δσ_L/2 of the category (those that
//! can damage).
use crate::damage::{PointResult, StressHistories};
use crate::error::{AssessError, Result};
use crate::passage::Passage;

/// The outcome of the direct FE check.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectCheck {
    /// The passage re-run.
    pub train: String,
    /// Time steps of the whole frame.
    pub steps: usize,
    /// Points compared (peak above Δσ_L/2).
    pub compared: usize,
    /// The largest relative difference of the modal peak from the direct one.
    pub worst_error: f64,
    /// Where.
    pub worst_point: String,
}

impl std::fmt::Display for DirectCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Direct FE check ({}, the passage that damages most; {} steps of the whole frame): over the {} points whose peak exceeds Δσ_L/2, the modal peak stresses differ from the direct ones by at most {:.2} % ({}).",
            self.train,
            self.steps,
            self.compared,
            100.0 * self.worst_error,
            self.worst_point
        )
    }
}

/// The frame, its stress model and damping (see module docs).
pub struct FrameChain<'a> {
    /// The frame.
    pub frame: &'a vbi_frame::Frame,
    /// Its stress modes.
    pub stress: &'a vbi_frame::stress::StressRecovery,
    /// Rayleigh a₀, a₁.
    pub rayleigh: (f64, f64),
}

/// Run the check (see module docs); `delta_l` is the category's cut-off (MPa).
pub fn direct_check(
    chain: &FrameChain,
    passages: &[Passage],
    histories: &[StressHistories],
    results: &[PointResult],
    delta_l: f64,
) -> Result<DirectCheck> {
    let (frame, sm) = (chain.frame, chain.stress);
    let worst = results.iter().max_by(|x, y| x.life.service.total_cmp(&y.life.service)).ok_or(AssessError::Empty("no results"))?;
    let (ti, _) = worst.per_passage.iter().enumerate().max_by(|x, y| x.1 .1.total_cmp(&y.1 .1)).ok_or(AssessError::Empty("no passages"))?;
    let (rec, name) = (&passages[ti], &histories[ti].train);
    if rec.t.len() < 2 {
        return Err(AssessError::ShortRecord { train: name.clone() });
    }
    let dt = rec.t[1] - rec.t[0];
    let n = rec.t.len() - 1;
    let rails = frame.checked_rails()?;
    let x_end = sm.stations[sm.stations.len() - 1];
    let mut direct = vec![vec![0.0; n + 1]; sm.points.len()];
    let loads = |k: usize| {
        let mut l = Vec::new();
        for (x, f) in rec.x.iter().zip(&rec.fz) {
            if x[k] >= 0.0 && x[k] <= x_end {
                vbi_frame::stress::track_loads(&rails, x[k], f[k], &mut l);
            }
        }
        l
    };
    let record = |k: usize, u: &[f64]| {
        for (p, pt) in sm.points.iter().enumerate() {
            direct[p][k] = frame.stress_at(pt, u) / 1e6;
        }
    };
    vbi_frame::stress::direct_response(frame, dt, n, chain.rayleigh.0, chain.rayleigh.1, loads, record)?;
    let modal = &histories[ti].stress;
    let (mut worst_error, mut worst_point, mut compared) = (0.0f64, String::new(), 0);
    let pk = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (p, pt) in sm.points.iter().enumerate() {
        let (d, m) = (pk(&direct[p]), pk(&modal[p]));
        if d > delta_l / 2.0 {
            compared += 1;
            let e = (m - d).abs() / d;
            if e > worst_error {
                (worst_error, worst_point) = (e, pt.name.clone());
            }
        }
    }
    Ok(DirectCheck { train: name.clone(), steps: n + 1, compared, worst_error, worst_point })
}
