//! The report's section of every input and convention: the traffic per train, the S-N curves
//! with their limits and factors, the sign and residue conventions, the tool's version and a hash
//! of the inputs (the same inputs, the same hash), the date of the run (`SOURCE_DATE_EPOCH` when
//! set, so that a report can be reproduced byte for byte), the bridge model and its calibration.
use crate::numbers::sig3;
use crate::Assessment;
use vbi_io::cache::fnv1a64;

/// A train's description.
pub(crate) fn describe(name: &str) -> String {
    match name.strip_prefix("ec1-") {
        Some(n) => format!("EN 1991-2 Annex D fatigue train type {n}"),
        None => match name {
            "etr500y" => "ETR500Y (the seed's high-speed train)".into(),
            n if n.starts_with("train-") => format!("the seed's train {} (ch. 9)", n.trim_start_matches("train-").to_uppercase()),
            n => n.into(),
        },
    }
}

/// The hash of everything the assessment is a function of: the bridge's title, the mix, the
/// options (16 hex digits, FNV-1a 64).
pub fn input_hash(a: &Assessment) -> String {
    let text = format!("{}|{:?}|{:?}", a.title, a.mix, a.options);
    format!("{:016x}", fnv1a64(&[text.as_bytes()]))
}

/// The bridge model, its calibration and what the evidence leaves open, in words.
fn bridge_model(a: &Assessment) -> String {
    let mut md = format!("Bridge model: {}.", a.title);
    if let Some(c) = &a.calibration {
        let worst = c.modes.iter().map(|m| ((m.f_model - m.f_measured) / m.f_measured).abs()).fold(0.0, f64::max);
        let mac = c.modes.iter().map(|m| m.mac).fold(1.0, f64::min);
        md += &format!(
            " Against the {} modes of {}: frequencies within {:.1} %, MAC ≥ {:.2} (the section on the calibration).",
            if c.measured { "measured" } else { "reference model's" },
            c.source,
            100.0 * worst,
            mac
        );
    }
    if let Some(s) = &a.sensitivity {
        let open = s.model.as_ref().map_or(0, |m| m.labels.len());
        md += &format!(
            " Its parameters' uncertainty: {}; {} fixed by the evidence, {open} left open and varied in the sensitivity and the Monte Carlo.",
            s.posterior,
            s.fixed.len()
        );
    }
    md + "\n\n"
}

/// The section (Markdown).
pub fn markdown(a: &Assessment) -> String {
    let o = &a.options;
    let mut md = format!(
        "\n## Inputs and conventions\n\n{}Traffic (every passage at the train's catalogue speed; the Monte Carlo draws speeds and load levels around them):\n\n| train | what | speed (km/h) | axles | total load (kN) | heaviest axle (kN) | length (m) | passages a day |\n|---|---|---|---|---|---|---|---|\n",
        bridge_model(a)
    );
    let trains = crate::trains(&a.mix).unwrap_or_default();
    for ((name, per_day), t) in a.mix.trains.iter().zip(&trains) {
        let total: f64 = t.axles.iter().map(|x| x.load).sum();
        let heaviest = t.axles.iter().map(|x| x.load).fold(0.0, f64::max);
        md += &format!(
            "| {name} | {} | {:.0} | {} | {:.0} | {:.0} | {:.1} | {per_day} |\n",
            describe(name),
            3.6 * t.speed,
            t.axles.len(),
            total / 1e3,
            heaviest / 1e3,
            t.length
        );
    }
    md += &format!("| **all** | | | | | | | **{}** |\n", a.mix.per_day());
    let f = o.rules.factors();
    md += "\nS-N curves (design values: Δσ/γ_Mf; the ranges × γ_Ff):\n\n| curve | Δσ_C (MPa) | Δσ_D (MPa) | Δσ_L (MPa) | slopes m | γ_Mf | γ_Ff | clause |\n|---|---|---|---|---|---|---|---|\n";
    if let Ok(e) = o.ec3() {
        md += &format!(
            "| EN 1993-1-9 category {} | {} | {} at 5·10⁶ | {} at 10⁸ | 3, then 5 | {:.2} | {:.2} | EN 1993-1-9 Table 8.1, Fig. 7.1 |\n",
            e.delta_c,
            sig3(e.delta_c_design()),
            sig3(e.delta_d()),
            sig3(e.delta_l()),
            f.gamma_mf,
            f.gamma_ff
        );
    }
    if let Ok(r) = o.riveted() {
        let c = r.delta_c0 / f.gamma_mf;
        md += &format!(
            "| riveted, stress-ratio corrected | {} · f(R) at R = min/max (f(0) = 1) | — | {} · {} at {:.0e} cycles | 5 | {:.2} | {:.2} | the seed's §9.4, eqs. 9.6–9.8 (Δσ_C,0 and the cut-off ours{}) |\n",
            sig3(c),
            sig3(c * (2e6 / r.n_cutoff).powf(0.2)),
            if r.threshold_floor > 0.0 { format!("max(f(R), {:.3})", r.threshold_floor) } else { "f(R)".into() },
            r.n_cutoff,
            f.gamma_mf,
            f.gamma_ff,
            if r.threshold_floor > 0.0 { "; the cut-off's floor BS 7910's threshold at high R" } else { "" }
        );
    }
    md += &format!(
        "\nStress sign: tension positive, at the fibre points of each check member's section (member.station.fibre: station 0 at the member's first node). Dead load: {}. Rainflow: ASTM E1049-85 four-point, {}. Service life {} years, {} past, the same traffic assumed unless a growth is given.\n\nTool: vbi {}; run {}; inputs hash {} (the bridge, the mix, every option).\n",
        if o.rules.dead_load { "in every cycle's stresses (σ_G)" } else { "not included" },
        match o.residue {
            vbi_fatigue::rainflow::Residue::Half => "the residue as half cycles",
            vbi_fatigue::rainflow::Residue::Repeated => "the residue repeated (full cycles)",
        },
        o.years.service,
        o.years.past,
        env!("CARGO_PKG_VERSION"),
        crate::numbers::report_date(),
        input_hash(a)
    );
    md
}
