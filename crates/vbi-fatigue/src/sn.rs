//! S-N curves: EN 1993-1-9's direct-stress detail categories and the riveted stress-ratio curve of
//! the seed (§9.4, eqs. 9.6–9.8), with the partial factors γ_Ff (on the stress ranges) and γ_Mf
//! (on the strength).
//!
//! ## EN 1993-1-9, direct stress (Fig. 7.1)
//! With `Δσ_C' = Δσ_C/γ_Mf` and `Δσ' = γ_Ff Δσ`:
//! * `Δσ_D = (2/5)^{1/3} Δσ_C'` (constant-amplitude fatigue limit at 5·10⁶),
//!   `Δσ_L = (5/100)^{1/5} Δσ_D` (cut-off at 10⁸);
//! * `N = 2·10⁶ (Δσ_C'/Δσ')³` for `Δσ' ≥ Δσ_D`; `N = 5·10⁶ (Δσ_D/Δσ')⁵` for
//!   `Δσ_L ≤ Δσ' < Δσ_D`; `N = ∞` (no damage) below `Δσ_L`.
//!
//! The slope-5 branch is the standard's for variable-amplitude histories (which every train
//! passage is). Category 71: Δσ_D = 52.31 MPa, Δσ_L = 28.73 MPa.
//!
//! ## Riveted details, stress-ratio corrected (seed eqs. 9.6–9.8, after Georgiev)
//! `Δσ_C(R) = f(R) Δσ_C,0`, `f(R) = (1 − R)/(1 − 0.6R)` for `R > 0`, `(1 − R)/(1 − 0.4R)` for
//! `−1 ≤ R ≤ 0`; a single slope of 5: `N = 2·10⁶ (f(R) Δσ_C,0' / Δσ')⁵` above the cut-off
//! `Δσ_FL(R) = f(R) Δσ_C,0' (2·10⁶/N_L)^{1/5}`, `N = ∞` at or below it.
//!
//! The seed gives neither `Δσ_C,0` nor the cut-off. Our choices (both parameters of
//! [`Riveted`]):
//! * `Δσ_C,0 = 71 MPa`: the category the riveted-bridge literature proposes for riveted members
//!   and connections of old bridges when no detail-specific data exist — the JRC–ECCS
//!   recommendations for the assessment of existing steel structures (Kühn et al., EUR 23252,
//!   2008) give category 71 with a single slope m = 5 (cited from memory: no copy was at hand to
//!   check the clause), taken here as the R = 0 value of the curve;
//! * `N_L = 10⁸`: the cut-off at the same number of cycles as EN 1993-1-9's `Δσ_L`, so that the
//!   two curves ignore cycles on the same footing (for R = 0 it sits at 32.6 MPa);
//! * **the cut-off's floor at high R** ([`Riveted::threshold_floor`], on by default): f(R) → 0 as
//!   R → 1 whatever the stresses' magnitude, so with the dead load in every cycle a ripple of a
//!   few tenths of an MPa about a mean of 100 MPa (R ≈ 0.999) would count, with `N ≈ 2·10⁶
//!   (Δσ_C,0/((1 − 0.6R) σ_max))⁵` ≈ 3·10⁷ cycles however small its range. A range that small
//!   propagates no crack: the threshold of crack growth falls with R but not to zero. BS 7910
//!   (unwelded steels in air) gives `ΔK₀ = 170 − 214R` N/mm^{3/2} for `0 ≤ R < 0.5` and 63 for
//!   `R ≥ 0.5`; the IIW's figures for ferritic steels, 5.38 − 6.77R and 2.0 MPa√m, have the same
//!   ratio (both as quoted in a review of fatigue thresholds, not checked against the documents).
//!   The threshold range at high R is thus ≥ 63/170 = 0.371 of its value at R = 0, and the
//!   cut-off here is `max(f(R), 0.371) Δσ_C,0' (2·10⁶/N_L)^{1/5}` (12.0 MPa at least); the curve
//!   above the cut-off is the seed's. `threshold_floor = 0` is the seed's curve as published.
//!
//! ## R outside [−1, 1) (our convention)
//! `R = σ_min/σ_max` of each cycle, the stresses including a constant (dead-load) stress when
//! one is given. `f(R)` is only defined for `−1 ≤ R < 1`:
//! * `σ_max > 0`, `R < −1` (compression-dominated, some tension): `R = −1`, i.e. the strength of a
//!   fully reversed cycle. `f` keeps rising beyond −1 (to 2.5 as R → −∞), so this is the
//!   conservative choice;
//! * `σ_max ≤ 0` (a wholly compressive cycle, R ≥ 1 or undefined): also `R = −1`. Cracks at rivet
//!   holes also grow under compression-only cycles (residual tension around the hole); counting
//!   them at the fully-reversed strength rather than ignoring them is again conservative;
//! * `0 < R < 1`: the formula; `R → 1` is a vanishing range.
//!
//! ## The code's rules on the EN 1993-1-9 curve
//! * **§7.2.1(1), mean stress of non-welded details.** In non-welded (riveted, bolted) or
//!   stress-relieved welded details the compressive part of a stress range may be reduced to 60 %:
//!   a cycle between σ_min and σ_max (the total stresses, dead load included) counts as
//!   `Δσ_E = σ_max − 0.6 σ_min` when it crosses zero, `0.6 (σ_max − σ_min)` when wholly in
//!   compression, and its full range when wholly in tension ([`MeanStress::NonWelded60`]). The
//!   riveted curve below already carries the mean-stress effect through f(R), so the rule applies
//!   to the EN 1993-1-9 curve only: applying both would count the same effect twice.
//! * **§3, Table 3.1, partial factor γ_Mf** by assessment method and consequence of failure:
//!   damage tolerant 1.00 (low consequence) / 1.15 (high), safe life 1.15 / 1.35 ([`gamma_mf`]).
//!   γ_Ff = 1.0 is the recommended value (§3(6)); the seed uses 1.0 and 1.0.
use crate::error::{invalid, FatigueError, Result};

/// The direct-stress detail categories of EN 1993-1-9 (Δσ_C in MPa).
pub const CATEGORIES: [f64; 14] = [160.0, 140.0, 125.0, 112.0, 100.0, 90.0, 80.0, 71.0, 63.0, 56.0, 50.0, 45.0, 40.0, 36.0];

/// Partial factors.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Factors {
    /// γ_Ff on the stress ranges.
    pub gamma_ff: f64,
    /// γ_Mf on the strength.
    pub gamma_mf: f64,
}

impl Default for Factors {
    /// 1.0 and 1.0 (the seed's assessment).
    fn default() -> Self {
        Self { gamma_ff: 1.0, gamma_mf: 1.0 }
    }
}

impl Factors {
    fn check(&self) -> Result<()> {
        for (n, v) in [("gamma_ff", self.gamma_ff), ("gamma_mf", self.gamma_mf)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(n, v, "a partial factor must be > 0"));
            }
        }
        Ok(())
    }
}

/// EN 1993-1-9 Table 3.1: the assessment method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Method {
    /// Damage tolerant: inspected and maintained, load paths that redistribute.
    DamageTolerant,
    /// Safe life: no inspection relied on.
    SafeLife,
}

/// EN 1993-1-9 Table 3.1: the consequence of failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Consequence {
    /// Low consequence.
    Low,
    /// High consequence.
    High,
}

impl Method {
    /// `damage-tolerant` or `safe-life`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "damage-tolerant" => Ok(Self::DamageTolerant),
            "safe-life" => Ok(Self::SafeLife),
            _ => Err(FatigueError::Choice {
                field: "method".into(),
                value: s.into(),
                reason: "an assessment method of EN 1993-1-9 Table 3.1: damage-tolerant or safe-life".into(),
            }),
        }
    }
    /// The name [`Method::parse`] reads.
    pub fn name(self) -> &'static str {
        match self {
            Self::DamageTolerant => "damage-tolerant",
            Self::SafeLife => "safe-life",
        }
    }
}

impl Consequence {
    /// `low` or `high`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "low" => Ok(Self::Low),
            "high" => Ok(Self::High),
            _ => Err(FatigueError::Choice {
                field: "consequence".into(),
                value: s.into(),
                reason: "a consequence class of EN 1993-1-9 Table 3.1: low or high".into(),
            }),
        }
    }
    /// The name [`Consequence::parse`] reads.
    pub fn name(self) -> &'static str {
        match self {
            Self::Low => "low",
            Self::High => "high",
        }
    }
}

/// γ_Mf of EN 1993-1-9 Table 3.1 (module docs).
pub fn gamma_mf(method: Method, consequence: Consequence) -> f64 {
    match (method, consequence) {
        (Method::DamageTolerant, Consequence::Low) => 1.00,
        (Method::DamageTolerant, Consequence::High) => 1.15,
        (Method::SafeLife, Consequence::Low) => 1.15,
        (Method::SafeLife, Consequence::High) => 1.35,
    }
}

/// How the EN 1993-1-9 curve treats a cycle's mean stress (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum MeanStress {
    /// The full range counts, whatever the mean (welded details).
    FullRange,
    /// §7.2.1(1): the compressive part of the range counts at 60 % (non-welded details).
    NonWelded60,
}

impl MeanStress {
    /// The range that enters the curve for a cycle between `min` and `max` (total stresses).
    pub fn effective_range(self, min: f64, max: f64) -> f64 {
        match self {
            Self::FullRange => max - min,
            Self::NonWelded60 if min >= 0.0 => max - min,
            Self::NonWelded60 if max <= 0.0 => 0.6 * (max - min),
            Self::NonWelded60 => max - 0.6 * min,
        }
    }
}

/// An S-N curve: cycles to failure of a cycle.
pub trait SnCurve: Send + Sync {
    /// Cycles to failure of a cycle of `range` (MPa) between `min` and `max` (MPa); `∞` below the
    /// cut-off.
    fn cycles_to_failure(&self, range: f64, min: f64, max: f64) -> f64;
    /// A label for reports.
    fn label(&self) -> String;
}

/// The scatter of fatigue test data about a design S-N curve, as a standard deviation of log10 N.
///
/// Design curves of welded and riveted steel details (EN 1993-1-9, BS 7608, DNV-RP-C203) are
/// characteristic curves that lie about two standard deviations of log N below the mean of the
/// test data (97.7 % survival for a normal log N; EN 1993-1-9 states 95 % survival at 75 %
/// confidence, which over the large data sets behind its categories comes to about the same).
/// DNV-RP-C203 gives 0.20 as the standard deviation of log10 N of its curves in air; it is the
/// default here and an assumption a user may change (`--sn-sd`), not a measured property of the
/// bridge's rivets.
pub const LOG10_N_SD: f64 = 0.20;

/// How many standard deviations of log N the characteristic curve lies below the mean.
pub const CHARACTERISTIC_SDS: f64 = 2.0;

/// A curve whose fatigue strength is `factor` times another's at every life: `N(Δσ) =
/// N_base(Δσ/factor)`, the whole cycle (range, min, max) scaled, so stress ratios and the sign
/// split of §7.2.1 are unchanged. A shift of the test data by `k` standard deviations `s` of log10
/// N at the curve's slope m = 3 is `factor = 10^(k s/3)` ([`Scaled::log_n_shift`]).
pub struct Scaled<'a> {
    /// The curve.
    pub base: &'a dyn SnCurve,
    /// Its strength factor (> 0).
    pub factor: f64,
}

impl Scaled<'_> {
    /// The strength factor of a shift of `sds` standard deviations `sd` of log10 N (slope 3).
    pub fn log_n_shift(sds: f64, sd: f64) -> f64 {
        10f64.powf(sds * sd / 3.0)
    }
}

impl SnCurve for Scaled<'_> {
    fn cycles_to_failure(&self, range: f64, min: f64, max: f64) -> f64 {
        let f = self.factor;
        self.base.cycles_to_failure(range / f, min / f, max / f)
    }
    fn label(&self) -> String {
        format!("{} × {:.3} in strength", self.base.label(), self.factor)
    }
}

/// EN 1993-1-9 direct stress curve of a detail category.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Ec3 {
    /// Δσ_C (MPa).
    pub delta_c: f64,
    /// Partial factors.
    pub factors: Factors,
    /// The mean-stress rule (full range unless set, [`Ec3::with_mean_stress`]).
    pub mean_stress: MeanStress,
}

impl Ec3 {
    /// Detail category `delta_c` (one of [`CATEGORIES`]).
    pub fn category(delta_c: f64, factors: Factors) -> Result<Self> {
        if !CATEGORIES.contains(&delta_c) {
            return Err(FatigueError::UnknownCategory { value: delta_c, known: CATEGORIES.map(|c| c.to_string()).join(", ") });
        }
        factors.check()?;
        Ok(Self { delta_c, factors, mean_stress: MeanStress::FullRange })
    }
    /// The same curve with a mean-stress rule.
    pub fn with_mean_stress(self, mean_stress: MeanStress) -> Self {
        Self { mean_stress, ..self }
    }
    /// Δσ_C/γ_Mf.
    pub fn delta_c_design(&self) -> f64 {
        self.delta_c / self.factors.gamma_mf
    }
    /// Δσ_D (MPa), design value.
    pub fn delta_d(&self) -> f64 {
        (0.4f64).cbrt() * self.delta_c_design()
    }
    /// Δσ_L (MPa), design value.
    pub fn delta_l(&self) -> f64 {
        (0.05f64).powf(0.2) * self.delta_d()
    }
}

impl SnCurve for Ec3 {
    fn cycles_to_failure(&self, range: f64, min: f64, max: f64) -> f64 {
        let range = match self.mean_stress {
            MeanStress::FullRange => range,
            rule => rule.effective_range(min, max),
        };
        let s = self.factors.gamma_ff * range;
        let (d, l) = (self.delta_d(), self.delta_l());
        if s >= d {
            2e6 * (self.delta_c_design() / s).powi(3)
        } else if s >= l {
            5e6 * (d / s).powi(5)
        } else {
            f64::INFINITY
        }
    }
    fn label(&self) -> String {
        match self.mean_stress {
            MeanStress::FullRange => format!("EN 1993-1-9 category {}", self.delta_c),
            MeanStress::NonWelded60 => format!("EN 1993-1-9 category {} (§7.2.1: 60 % of compression)", self.delta_c),
        }
    }
}

/// The riveted-detail curve with the stress-ratio correction (see module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Riveted {
    /// Δσ_C,0 (MPa) at R = 0.
    pub delta_c0: f64,
    /// Cycles at the cut-off.
    pub n_cutoff: f64,
    /// The cut-off never below this share of its value at R = 0 (module docs; 0: f(R) all the
    /// way, the seed's curve).
    pub threshold_floor: f64,
    /// Partial factors.
    pub factors: Factors,
}

/// The crack-growth threshold's floor at high R as a share of its value at R = 0: BS 7910's
/// 63/170 N/mm^{3/2} (module docs).
pub const THRESHOLD_FLOOR: f64 = 63.0 / 170.0;

impl Default for Riveted {
    fn default() -> Self {
        Self { delta_c0: 71.0, n_cutoff: 1e8, threshold_floor: THRESHOLD_FLOOR, factors: Factors::default() }
    }
}

impl Riveted {
    /// A curve with checked parameters and the cut-off's floor at [`THRESHOLD_FLOOR`].
    pub fn new(delta_c0: f64, n_cutoff: f64, factors: Factors) -> Result<Self> {
        if !(delta_c0.is_finite() && delta_c0 > 0.0) {
            return Err(invalid("delta_c0", delta_c0, "must be > 0 MPa"));
        }
        if !(n_cutoff.is_finite() && n_cutoff >= 2e6) {
            return Err(invalid("n_cutoff", n_cutoff, "must be ≥ 2·10⁶ cycles"));
        }
        factors.check()?;
        Ok(Self { delta_c0, n_cutoff, threshold_floor: THRESHOLD_FLOOR, factors })
    }

    /// The same curve with the cut-off's floor at `floor` (0: none, the seed's curve; at most 1).
    pub fn with_threshold_floor(self, floor: f64) -> Result<Self> {
        if !(floor.is_finite() && (0.0..=1.0).contains(&floor)) {
            return Err(invalid("threshold_floor", floor, "must be a share of the R = 0 cut-off in [0, 1]"));
        }
        Ok(Self { threshold_floor: floor, ..self })
    }

    /// The stress ratio of a cycle with our convention outside [−1, 1) (module docs).
    pub fn ratio(min: f64, max: f64) -> f64 {
        if max <= 0.0 {
            return -1.0;
        }
        (min / max).max(-1.0)
    }

    /// The correction f(R) (eq. 9.7) for −1 ≤ R < 1.
    pub fn f(r: f64) -> f64 {
        if r > 0.0 {
            (1.0 - r) / (1.0 - 0.6 * r)
        } else {
            (1.0 - r) / (1.0 - 0.4 * r)
        }
    }
}

impl SnCurve for Riveted {
    fn cycles_to_failure(&self, range: f64, min: f64, max: f64) -> f64 {
        let s = self.factors.gamma_ff * range;
        let f = Self::f(Self::ratio(min, max));
        let c = f * self.delta_c0 / self.factors.gamma_mf;
        let cutoff = f.max(self.threshold_floor) * self.delta_c0 / self.factors.gamma_mf * (2e6 / self.n_cutoff).powf(0.2);
        if s <= cutoff || s <= 0.0 {
            f64::INFINITY
        } else {
            2e6 * (c / s).powi(5)
        }
    }
    fn label(&self) -> String {
        format!("riveted, Δσ_C,0 = {} MPa, f(R), m = 5", self.delta_c0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn category_71_limits_continuity_and_the_cut_off() {
        let c = Ec3::category(71.0, Factors::default()).unwrap();
        assert!((c.delta_d() - 52.31).abs() < 0.005, "{}", c.delta_d());
        assert!((c.delta_l() - 28.73).abs() < 0.005, "{}", c.delta_l());
        assert!((c.cycles_to_failure(71.0, 0.0, 71.0) / 2e6 - 1.0).abs() < 1e-12);
        // continuity at Δσ_D (both branches give 5·10⁶) and at Δσ_L (10⁸)
        let d = c.delta_d();
        assert!((c.cycles_to_failure(d * (1.0 + 1e-12), 0.0, 0.0) / 5e6 - 1.0).abs() < 1e-9);
        assert!((c.cycles_to_failure(d * (1.0 - 1e-12), 0.0, 0.0) / 5e6 - 1.0).abs() < 1e-9);
        assert!((c.cycles_to_failure(c.delta_l(), 0.0, 0.0) / 1e8 - 1.0).abs() < 1e-9);
        assert_eq!(c.cycles_to_failure(c.delta_l() * 0.999, 0.0, 0.0), f64::INFINITY);
        assert!(matches!(Ec3::category(70.0, Factors::default()), Err(FatigueError::UnknownCategory { .. })));
        // γ_Ff = γ_Mf = 1.35 ⇔ ranges × 1.35² against the unfactored curve
        let g = Ec3::category(71.0, Factors { gamma_ff: 1.35, gamma_mf: 1.35 }).unwrap();
        assert!((g.cycles_to_failure(40.0, 0.0, 0.0) / c.cycles_to_failure(40.0 * 1.35 * 1.35, 0.0, 0.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_scaled_curve_is_the_test_data_shifted_in_log_n() {
        // the mean curve: two standard deviations of log10 N above the characteristic one; on the
        // slope-3 branch its life at any range is 10^(2·0.2) = 2.51 times the characteristic's
        let c = Ec3::category(71.0, Factors::default()).unwrap().with_mean_stress(MeanStress::NonWelded60);
        let f = Scaled::log_n_shift(CHARACTERISTIC_SDS, LOG10_N_SD);
        let mean = Scaled { base: &c, factor: f };
        let n = |k: &dyn SnCurve| k.cycles_to_failure(100.0, -20.0, 80.0);
        assert!((n(&mean) / n(&c) - 10f64.powf(0.4)).abs() < 1e-12, "{}", n(&mean) / n(&c));
        // the cut-off moves with the strength: a range just above Δσ_L on the base curve lies
        // below the mean curve's
        let l = c.delta_l() * 1.01;
        assert!(c.cycles_to_failure(l, 0.0, l).is_finite() && mean.cycles_to_failure(l, 0.0, l).is_infinite());
        // ratios are kept: the riveted curve's R of a scaled cycle is the cycle's
        let r = Riveted::default();
        let rs = Scaled { base: &r, factor: 1.3 };
        assert!((rs.cycles_to_failure(130.0, -26.0, 104.0) / r.cycles_to_failure(100.0, -20.0, 80.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn riveted_curve_follows_the_stress_ratio() {
        let r = Riveted::default();
        assert_eq!(Riveted::f(0.0), 1.0);
        assert!((Riveted::f(-1.0) - 2.0 / 1.4).abs() < 1e-15);
        assert!((Riveted::f(0.5) - 0.5 / 0.7).abs() < 1e-15);
        // R = 0: 71 MPa at 2·10⁶
        assert!((r.cycles_to_failure(71.0, 0.0, 71.0) / 2e6 - 1.0).abs() < 1e-12);
        // the conventions outside [−1, 1)
        assert_eq!(Riveted::ratio(-30.0, 10.0), -1.0);
        assert_eq!(Riveted::ratio(-30.0, -10.0), -1.0);
        assert_eq!(Riveted::ratio(5.0, 10.0), 0.5);
        // cut-off at 10⁸ cycles
        let cut = 71.0 * (2e6f64 / 1e8).powf(0.2);
        assert_eq!(r.cycles_to_failure(cut, 0.0, cut), f64::INFINITY);
        assert!((r.cycles_to_failure(cut * 1.000001, 0.0, cut * 1.000001) / 1e8 - 1.0).abs() < 1e-4);
        assert!(Riveted::new(-1.0, 1e8, Factors::default()).is_err());
    }

    #[test]
    fn the_riveted_cut_off_has_a_floor_at_high_stress_ratios() {
        let floored = Riveted::default();
        let seed = floored.with_threshold_floor(0.0).unwrap();
        let cut0 = 71.0 * (2e6f64 / 1e8).powf(0.2);
        // a ripple of 0.3 MPa about 100 MPa: the seed's curve counts it (N from σ_max alone,
        // 2·10⁶ (71/((1 − 0.6R) σ_max))⁵), the floored one does not
        let (lo, hi): (f64, f64) = (99.85, 100.15);
        let r = lo / hi;
        let by_hand = 2e6 * (71.0 / ((1.0 - 0.6 * r) * hi)).powi(5);
        assert!((seed.cycles_to_failure(0.3, lo, hi) / by_hand - 1.0).abs() < 1e-9);
        assert_eq!(floored.cycles_to_failure(0.3, lo, hi), f64::INFINITY);
        // the floor is 63/170 of the R = 0 cut-off: just above it at R = 0.9 the cycle counts,
        // with the seed's N above the cut-off
        let floor = THRESHOLD_FLOOR * cut0;
        assert!((floor - 12.03).abs() < 0.01, "{floor}");
        let (s, hi) = (floor * 1.001, floor * 1.001 / 0.1);
        let n = floored.cycles_to_failure(s, hi - s, hi);
        assert!((n / seed.cycles_to_failure(s, hi - s, hi) - 1.0).abs() < 1e-12 && n.is_finite());
        assert_eq!(floored.cycles_to_failure(floor * 0.999, hi - floor * 0.999, hi), f64::INFINITY);
        // at R = 0 the floor is not active: the same curve
        assert_eq!(floored.cycles_to_failure(40.0, 0.0, 40.0), seed.cycles_to_failure(40.0, 0.0, 40.0));
        assert!(floored.with_threshold_floor(1.5).is_err() && floored.with_threshold_floor(f64::NAN).is_err());
    }

    #[test]
    fn the_compression_rule_and_table_3_1_against_hand_calculations() {
        let r = MeanStress::NonWelded60;
        // tension only: the range; compression only: 60 % of it; crossing zero: σ_max − 0.6 σ_min
        assert_eq!(r.effective_range(10.0, 90.0), 80.0);
        assert!((r.effective_range(-90.0, -10.0) - 48.0).abs() < 1e-12);
        assert!((r.effective_range(-50.0, 30.0) - 60.0).abs() < 1e-12);
        assert_eq!(MeanStress::FullRange.effective_range(-50.0, 30.0), 80.0);
        // a 100 MPa cycle wholly in compression counts as 60 MPa on category 71: N = 2e6 (71/60)³
        let c = Ec3::category(71.0, Factors::default()).unwrap().with_mean_stress(r);
        assert!((c.cycles_to_failure(100.0, -120.0, -20.0) / (2e6 * (71.0f64 / 60.0).powi(3)) - 1.0).abs() < 1e-12);
        // the same cycle moved into tension by a dead load counts in full
        assert!((c.cycles_to_failure(100.0, 20.0, 120.0) / (2e6 * (0.71f64).powi(3)) - 1.0).abs() < 1e-12);
        assert_eq!(gamma_mf(Method::DamageTolerant, Consequence::Low), 1.0);
        assert_eq!(gamma_mf(Method::SafeLife, Consequence::High), 1.35);
        assert_eq!(gamma_mf(Method::parse("safe-life").unwrap(), Consequence::parse("low").unwrap()), 1.15);
        assert!(Consequence::parse("medium").unwrap_err().to_string().contains("medium"));
        assert!(Method::parse("fail-safe").is_err());
    }
}
