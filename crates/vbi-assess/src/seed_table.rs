//! The seed's Table 10.1 beside ours, with a column that explains the comparison instead of tuning
//! to it.
//!
//! **The seed's own consistency.** The seed states the peak normal stress at a point of each check
//! member under its train D (ch. 9, figs. 9.11–9.23). Whatever else its traffic does, every
//! passage of train D makes at least one cycle of that range (from the unloaded bridge to the
//! peak), so over the service life `D ≥ years · 365 · n_D / N(σ_peak)` on the full-range EN
//! 1993-1-9 curve (the seed's rules): a lower bound on the seed's EC3 D100 that follows from its
//! own figures. Where its table lies below that bound, the table does not follow from its own
//! stress plots, and no model can reproduce both. The bound is computed here, for the service
//! years of the assessment and the seed's train D count (`TrafficMix::seed_abcd`).
//!
//! **Ours against it.** The ratio of our D100 to the seed's, and whether the seed's value lies
//! inside our Monte Carlo band (P5–P95) or between our bounds.
use crate::numbers::{curve_short, sig3, years};
use crate::Assessment;
use vbi_fatigue::damage::{TrafficMix, DAYS_PER_YEAR};
use vbi_fatigue::sn::{Ec3, Factors, SnCurve};

/// The seed's Table 10.1 (EC3 D100, D65, RFL; riveted D100, D65, RFL) for a check member, when it
/// has one.
pub fn seed_row(member: &str) -> Option<[f64; 6]> {
    Some(match member {
        "upper chord" | "upper_chord" => [0.043, 0.027, 2.28e3, 0.013, 0.0081, 9.75e3],
        "lower chord" | "lower_chord" => [0.012, 0.008, 8.43e3, 0.0064, 0.0041, 1.55e4],
        "stringer" => [22.4, 14.7, 0.0, 10.6, 6.75, 0.0],
        "floor_beam" => [1.94, 1.26, 0.0, 0.603, 0.386, 102.0],
        m if m.starts_with("diagonal") || m.ends_with("bracing") => [0.009, 0.006, 1.16e4, 0.0, 0.0, f64::INFINITY],
        _ => return None,
    })
}

/// The peak normal stress (MPa, magnitude) the seed states at a point of a check member under
/// its train D (ch. 9, figs. 9.11–9.23), when it states one.
pub fn seed_peak(member: &str) -> Option<f64> {
    Some(match member {
        "upper chord" | "upper_chord" => 50.0,
        "lower chord" | "lower_chord" => 45.0,
        "stringer" => 140.0,
        "floor_beam" => 65.0,
        "diagonal_1" => 35.0,
        "diagonal_2" => 33.0,
        "upper_bracing" => 43.0,
        _ => return None,
    })
}

/// The lower bound on the seed's EC3 damage over `service` years from its own stated peak
/// (module docs): one cycle of the peak per passage of train D, category 71, full range, γ = 1.
pub fn seed_lower_bound(member: &str, service: f64) -> Option<f64> {
    let peak = seed_peak(member)?;
    let n_d = TrafficMix::seed_abcd().trains.iter().find(|(t, _)| t == "train-d").map(|t| t.1)?;
    let c = Ec3::category(71.0, Factors::default()).ok()?;
    let n = c.cycles_to_failure(peak, 0.0, peak);
    Some(if n.is_finite() { service * DAYS_PER_YEAR * n_d / n } else { 0.0 })
}

/// The explanation of one member's comparison (module docs).
fn explain(a: &Assessment, member: &str, ours: f64, seed: f64) -> String {
    let s = a.options.years.service;
    let mut parts = Vec::new();
    match seed_lower_bound(member, s) {
        Some(lb) if seed < lb => parts.push(format!(
            "the seed's D{s} is below the {} that one cycle per train-D passage at its own stated peak ({} MPa) gives: its table does not follow from its stress plots",
            sig3(lb),
            seed_peak(member).unwrap_or(0.0)
        )),
        Some(lb) => parts.push(format!("consistent with the seed's stated peak ({} MPa ⇒ D{s} ≥ {})", seed_peak(member).unwrap_or(0.0), sig3(lb))),
        None => parts.push("the seed states no peak for this member".into()),
    }
    if seed > 0.0 && ours > 0.0 {
        parts.push(format!("ours is {}× the seed's", sig3(ours / seed)));
    }
    let ec3 = a.results.first().map(|r| r.curve.clone()).unwrap_or_default();
    if let Some(b) = a.bands.iter().find(|b| b.member == member && b.curve == ec3) {
        let inside = (b.service.p5..=b.service.p95).contains(&seed);
        parts.push(format!(
            "the seed's value is {} our P5–P95 band ({}–{})",
            if inside { "inside" } else { "outside" },
            sig3(b.service.p5),
            sig3(b.service.p95)
        ));
    }
    let bounds: Vec<f64> =
        a.bounds.iter().filter_map(|b| crate::damage::worst_of(&b.results, member, &ec3).map(|r| r.life.service)).chain([ours]).collect();
    if bounds.len() > 1 {
        let (lo, hi) = bounds.iter().fold((f64::INFINITY, 0.0f64), |(l, h), x| (l.min(*x), h.max(*x)));
        let inside = (lo..=hi).contains(&seed);
        parts.push(format!("{} the range of our bounds ({}–{})", if inside { "inside" } else { "outside" }, sig3(lo), sig3(hi)));
    }
    parts.join("; ")
}

/// The section (Markdown).
pub fn markdown(a: &Assessment, members: &[String]) -> String {
    let s = a.options.years.service;
    let ec3 = a.results.first().map(|r| r.curve.clone()).unwrap_or_default();
    let mut md = format!(
        "\n## The seed's Table 10.1 beside ours\n\nThe seed's D{s} and remaining life on EN 1993-1-9 category 71 (its rules: full ranges, no dead load) beside ours ({}, worst point, under this assessment's rules). The explanation column checks the seed's row against the peak stress it states under its train D (one cycle per passage of train D at that peak is a lower bound on its D{s}) and places the seed's value against our Monte Carlo band and our bounds; nothing is tuned to the seed.\n\n| member | seed D{s} | seed D65 | seed RFL (years) | ours D{s} | ours RFL (years) | seed riveted D{s} / D65 / RFL (years) | explanation |\n|---|---|---|---|---|---|---|---|\n",
        curve_short(&ec3)
    );
    for m in members {
        let (Some(row), Some(r)) = (seed_row(m), crate::damage::worst_of(&a.results, m, &ec3)) else {
            continue;
        };
        md += &format!(
            "| {m} | {} | {} | {} | {} | {} | {} / {} / {} | {} |\n",
            sig3(row[0]),
            sig3(row[1]),
            years(row[2]),
            sig3(r.life.service),
            years(r.life.remaining_years),
            sig3(row[3]),
            sig3(row[4]),
            years(row[5]),
            explain(a, m, r.life.service, row[0])
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seeds_lower_bound_is_one_cycle_per_train_d_passage() {
        // 50 MPa is below Δσ_D = 52.31 MPa: N = 5e6 (Δσ_D/50)^5; train D passes 14 times a day
        let n = 5e6 * ((0.4f64).cbrt() * 71.0 / 50.0).powi(5);
        let expect = 100.0 * 365.0 * 14.0 / n;
        let lb = seed_lower_bound("upper_chord", 100.0).unwrap();
        assert!((lb / expect - 1.0).abs() < 1e-12, "{lb} vs {expect}");
        // the seed's own upper-chord D100 (0.043) lies below it; its stringer's (22.4) above
        assert!(seed_row("upper_chord").unwrap()[0] < lb);
        assert!(seed_row("stringer").unwrap()[0] > seed_lower_bound("stringer", 100.0).unwrap());
        assert_eq!(seed_lower_bound("lower_bracing", 100.0), None);
    }
}
