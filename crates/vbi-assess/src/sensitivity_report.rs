//! The sensitivity in the report: the factors ranked, the top three per member, a tornado chart
//! per curve for the member that governs it.
use crate::numbers::{curve_short, sig3, years};
use crate::sensitivity::{Factor, Sensitivity, Swing};

/// One swing in words: `D low–high`.
fn cell(s: &Swing) -> String {
    match &s.low {
        Some(l) => format!("{}–{}", sig3(l.service), sig3(s.high.service)),
        None => sig3(s.high.service),
    }
}

/// The factors ranked by their largest effect (over members and curves) on the damage.
fn ranked(sens: &Sensitivity) -> Vec<(&Factor, &Swing)> {
    let mut v: Vec<(&Factor, &Swing)> =
        sens.factors.iter().filter_map(|f| f.swings.iter().max_by(|a, b| a.size().total_cmp(&b.size())).map(|s| (f, s))).collect();
    v.sort_by(|a, b| b.1.size().total_cmp(&a.1.size()));
    v
}

/// The sensitivity section of the report (Markdown).
pub fn markdown(sens: &Sensitivity, service: f64) -> String {
    let mut md = format!(
        "\n## Sensitivity\n\nWhat the evidence leaves open, one factor at a time, and how far it moves D{service} per member (worst point). Model parameters: ∓1 posterior standard deviation ({}), their effect linearised through the static influence lines (stress cycles scaled by the ratio of each point's influence-line range, dead load recomputed).\n\n",
        sens.posterior
    );
    if !sens.fixed.is_empty() {
        let f: Vec<String> = sens.fixed.iter().map(|(l, r)| format!("{l} ({r:.2})")).collect();
        md += &format!("Fixed by the evidence (posterior/prior sd < 0.5; not varied): {}.\n\n", f.join(", "));
    }
    for c in &sens.checks {
        md += &format!(
            "Linearisation checked on the bound {}: against its full rerun (modal chain, no direct FE check) the linearised damage (from the stresses above, the direct run's where it replaced the modal chain's) is off by at most a factor {:.2} ({}, {}: {} full, {} linearised); the linearised effects of the model parameters are indicative to about that factor, the bounds' are their full reruns.\n\n",
            c.bound,
            c.worst_log_error.exp(),
            c.member,
            curve_short(&c.curve),
            sig3(c.full),
            sig3(c.linearised)
        );
    }
    md += &format!("| rank | factor | what | low (the factor's value) | high (the factor's value) | largest effect: member (curve), D{service} as given → low–high (one-sided: → the value) |\n|---|---|---|---|---|---|\n");
    for (i, (f, s)) in ranked(sens).iter().enumerate() {
        md += &format!(
            "| {} | {} | {} | {} | {} | {} ({}): {} → {} |\n",
            i + 1,
            f.name,
            f.kind,
            f.low.as_deref().unwrap_or("as given"),
            f.high,
            s.member,
            curve_short(&s.curve),
            sig3(s.base.service),
            cell(s)
        );
    }
    md += &format!("\nThe three largest effects per member and curve (D{service} as given, then each factor's low–high):\n\n| member | curve | D{service} | RFL (years) | 1st | 2nd | 3rd |\n|---|---|---|---|---|---|---|\n");
    for (member, curve, top) in top_three(sens) {
        let Some(first) = top.first() else { continue };
        let mut row =
            format!("| {member} | {} | {} | {} |", curve_short(&curve), sig3(first.1.base.service), years(first.1.base.remaining));
        for k in 0..3 {
            row += &top.get(k).map_or(" — |".to_string(), |(f, s)| format!(" {}: {} |", f.name, cell(s)));
        }
        md += &row;
        md += "\n";
    }
    md
}

/// Per member and curve, the factors by effect, largest first.
#[allow(clippy::type_complexity)]
fn top_three(sens: &Sensitivity) -> Vec<(String, String, Vec<(&Factor, &Swing)>)> {
    let Some(first) = sens.factors.first() else { return vec![] };
    first
        .swings
        .iter()
        .map(|key| {
            let mut v: Vec<(&Factor, &Swing)> = sens
                .factors
                .iter()
                .filter_map(|f| f.swings.iter().find(|s| s.member == key.member && s.curve == key.curve).map(|s| (f, s)))
                .filter(|(_, s)| s.size() > 0.0)
                .collect();
            v.sort_by(|a, b| b.1.size().total_cmp(&a.1.size()));
            v.truncate(3);
            (key.member.clone(), key.curve.clone(), v)
        })
        .collect()
}

/// A tornado chart per curve for the member with the largest damage on it: (file, title, SVG).
pub fn tornados(sens: &Sensitivity, service: f64) -> Vec<(String, String, String)> {
    let Some(first) = sens.factors.first() else { return vec![] };
    let mut curves: Vec<&str> = Vec::new();
    for s in &first.swings {
        if !curves.contains(&s.curve.as_str()) {
            curves.push(&s.curve);
        }
    }
    let mut out = Vec::new();
    for c in curves {
        let Some(gov) = first.swings.iter().filter(|s| s.curve == c).max_by(|a, b| a.base.service.total_cmp(&b.base.service)) else {
            continue;
        };
        if gov.base.service <= 0.0 {
            continue;
        }
        let mut rows: Vec<(String, f64, f64, f64)> = sens
            .factors
            .iter()
            .filter_map(|f| f.swings.iter().find(|s| s.member == gov.member && s.curve == c).map(|s| (f, s)))
            .map(|(f, s)| (f.name.clone(), s.low.map_or(s.base.service, |l| l.service), s.high.service, s.size()))
            .collect();
        rows.sort_by(|a, b| b.3.total_cmp(&a.3));
        rows.truncate(12);
        let rows: Vec<(String, f64, f64)> = rows.into_iter().map(|r| (r.0, r.1, r.2)).collect();
        let title = format!("sensitivity of D{service} at {} ({})", gov.member, curve_short(c));
        let svg = vbi_report::charts::tornado(&title, &format!("D{service} (log; red line: as given)"), gov.base.service, &rows);
        let file = if curve_short(c) == "riveted" { "tornado_riveted.svg" } else { "tornado_ec3.svg" };
        out.push((file.to_string(), title, svg));
    }
    out
}
