//! Stage 6: the report of an assessment, into a directory: `report.md` and the self-contained
//! `report.html` (the figures inline where the Markdown names them, `vbi_report::html`),
//! `results.json` and `results.csv` (every point's damage per passage), `stresses.json` (the
//! histories of each member's worst points), and every figure as SVG (`crate::figures`: the bridge
//! drawn and coloured by damage per curve, the sensors by the calibration's residuals, damage per
//! member, the Monte Carlo's bands, the tornados, per member the rainflow spectrum and the stress
//! histories). An infinite remaining life is written `inf` in the CSV and `null` in the JSON (JSON
//! has no infinity; its `conventions` field says so).
use crate::damage::{worst_of, PointResult};
use crate::error::Result;
use crate::numbers::{curve_short, sig3, years};
use crate::Assessment;
use std::collections::BTreeMap;
use std::path::Path;
use vbi_report::html::Figure;
use vbi_report::write_atomic;

/// The verdict in one word — `exhausted` (the damage of the years served ≥ 1), `inspect` (D ≥ 1
/// within the service life), `OK` (D < 1 over the service life) — the rule under the table.
pub fn verdict_short(r: &PointResult, past_years: f64) -> &'static str {
    if past_years > 0.0 && r.life.past >= 1.0 {
        "exhausted"
    } else if r.life.service >= 1.0 {
        "inspect"
    } else {
        "OK"
    }
}

/// The verdict on a member from its damage on a curve: the service record first (a member whose
/// damage over the years already served is ≥ 1 would have cracked, and it has not), then the
/// service life.
pub fn verdict(r: &PointResult, past_years: f64) -> String {
    if past_years > 0.0 && r.life.past >= 1.0 {
        format!("contradicts the record: the model predicts cracking within the {past_years} years served, which were not observed — its stresses here are likely too high, or the detail better than the curve")
    } else if r.life.service >= 1.0 {
        "inspect: exhausted within the service life (D ≥ 1)".into()
    } else {
        "OK (D < 1 over the service life)".into()
    }
}

/// A remaining life in words: exhausted at 0 (the damage of the years served ≥ 1), ∞ where no
/// cycle passes the cut-off, else whole years.
fn fmt_life(y: f64) -> String {
    if y == 0.0 {
        "exhausted".into()
    } else {
        years(y)
    }
}

/// The vehicle model in words.
fn vehicles_in_words(k: vbi_core::vehicle::VehicleModelKind) -> &'static str {
    use vbi_core::vehicle::VehicleModelKind as K;
    match k {
        K::MovingLoad => "moving loads",
        K::SprungMass => "sprung masses",
        K::TwoDof => "2-DOF cars",
        K::ThreeDof => "3-DOF planar cars (body bounce and pitch, two bogies)",
        K::Spatial => "27-DOF 3D cars",
    }
}

/// What the report reads of an assessment: the curves, the members, each member's worst point.
struct View<'a> {
    a: &'a Assessment,
    curves: Vec<String>,
    members: Vec<String>,
}

impl<'a> View<'a> {
    fn new(a: &'a Assessment) -> Self {
        let mut curves: Vec<String> = a.results.iter().map(|r| r.curve.clone()).collect();
        curves.dedup();
        curves.truncate(2);
        let mut members: Vec<String> = Vec::new();
        for (_, mb) in &a.points {
            if !members.contains(mb) {
                members.push(mb.clone());
            }
        }
        Self { a, curves, members }
    }

    /// The point of `member` with the largest service-life damage on `curve`.
    fn worst(&self, member: &str, curve: &str) -> Option<&'a PointResult> {
        worst_of(&self.a.results, member, curve)
    }

    fn point_index(&self, point: &str) -> Option<usize> {
        self.a.points.iter().position(|(n, _)| n == point)
    }
}

/// Write the report into `out` (see module docs); returns the Markdown.
pub fn write(a: &Assessment, out: &Path) -> Result<String> {
    let v = View::new(a);
    let mut figures = drawings(&v)?;
    figures.extend(member_plots(&v)?);
    if let Some(sens) = &a.sensitivity {
        for (file, caption, svg) in crate::sensitivity_report::tornados(sens, a.options.years.service) {
            figures.push(Figure { file, caption, svg });
        }
    }
    for f in &figures {
        write_atomic(&out.join(&f.file), f.svg.as_bytes())?;
    }
    let md = markdown(&v, &figures);
    write_atomic(&out.join("stresses.json"), serde_json::to_string(&worst_histories(&v))?.as_bytes())?;
    let check = a.check.as_ref().map(|c| serde_json::json!({ "summary": c.to_string(), "tolerance": crate::check::TOLERANCE, "passages": c.passages, "steps": c.steps, "points": c.points }));
    let r = &a.options.rules;
    let rules = serde_json::json!({
        "compression_60": r.compression_60, "dead_load": r.dead_load, "method": r.method.name(),
        "consequence": r.consequence.name(), "gamma_ff": r.factors().gamma_ff, "gamma_mf": r.factors().gamma_mf, "net_section": r.net_section,
        "riveted_threshold_floor": if r.riveted_floor { vbi_fatigue::sn::THRESHOLD_FLOOR } else { 0.0 },
    });
    let dead: BTreeMap<&str, f64> = a.points.iter().zip(&a.dead).map(|((p, _), d)| (p.as_str(), *d)).collect();
    let bounds: Vec<serde_json::Value> =
        a.bounds.iter().map(|b| serde_json::json!({ "name": b.name, "description": b.description, "results": b.results })).collect();
    let conventions = serde_json::json!({ "remaining_years": "years; 0: exhausted (the damage of the years served ≥ 1); null: infinite (no cycle above the cut-off — JSON has no infinity)", "stress": "MPa, tension positive", "damage": "Miner sums, service and past years" });
    let json = serde_json::json!({ "version": env!("CARGO_PKG_VERSION"), "conventions": conventions, "layout": a.layout, "calibration": a.calibration, "inputs_hash": crate::inputs::input_hash(a), "mix": a.mix, "bridge": a.title, "rules": rules, "dead_load_mpa": dead, "results": a.results, "bounds": bounds, "monte_carlo": { "options": a.options.monte_carlo, "bands": a.bands }, "direct_check": check, "sensitivity": a.sensitivity, "speeds": a.speeds });
    write_atomic(&out.join("results.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    write_atomic(&out.join("results.csv"), csv(a).as_bytes())?;
    // the page stands alone: the note on the files beside it is the Markdown's only
    let files = "\nFiles beside this report: the figures above as SVG, the worst points' histories in `stresses.json`, every point's damage per passage in `results.json` and `results.csv`; all of it in the self-contained `report.html`.\n";
    write_atomic(&out.join("report.md"), format!("{md}{files}").as_bytes())?;
    write_atomic(&out.join("report.html"), vbi_report::html::page("Fatigue assessment", &md, &figures).as_bytes())?;
    Ok(md)
}

/// The Markdown line of a figure (`![caption](file)`), empty when there is no such figure.
fn fig(figures: &[Figure], file: &str) -> String {
    figures.iter().find(|f| f.file == file).map_or(String::new(), |f| format!("\n![{}]({})\n", f.caption, f.file))
}

fn markdown(v: &View, figures: &[Figure]) -> String {
    let (a, o) = (v.a, &v.a.options);
    let (s, p) = (o.years.service, o.years.past);
    let mut md = format!(
        "# Fatigue assessment\n\nBridge: {}; traffic: {} ({} trains a day); vehicles: {}; rainflow residue: {}; \
         service life {s} years, {p} years past. Per member and curve the point (member.station.fibre) that damages most; RFL: remaining fatigue life in years (exhausted: the damage of the years served ≥ 1; ∞: no cycle above the cut-off).\n\n",
        a.title,
        a.mix.name,
        a.mix.per_day(),
        vehicles_in_words(o.model),
        match o.residue {
            vbi_fatigue::rainflow::Residue::Half => "half cycles (ASTM E1049)",
            vbi_fatigue::rainflow::Residue::Repeated => "the residue repeated (full cycles)",
        },
    );
    md += &rules_section(a);
    md += &summary_table(v);
    md += &points_table(v);
    for f in ["drawing_ec3.svg", "drawing_riveted.svg", "damage_ec3.svg", "damage_riveted.svg"] {
        md += &fig(figures, f);
    }
    md += &crate::calibration::markdown(a.calibration.as_ref());
    md += &fig(figures, "drawing_sensors.svg");
    md += "\nVerdicts (the worse of the two curves at each member's worst points):\n\n| member | verdict |\n|---|---|\n";
    for m in &v.members {
        let worst = v.curves.iter().filter_map(|c| v.worst(m, c)).max_by(|x, y| x.life.service.total_cmp(&y.life.service));
        if let Some(r) = worst {
            md += &format!("| {m} | {} ({}) |\n", verdict(r, p), r.curve);
        }
    }
    md += &bounds_section(v);
    md += &bands_section(a);
    md += &fig(figures, "band_ec3.svg");
    md += &fig(figures, "band_riveted.svg");
    md += &crate::seed_table::markdown(a, &v.members);
    if let Some(sens) = &a.sensitivity {
        md += &crate::sensitivity_report::markdown(sens, s);
        md += &fig(figures, "tornado_ec3.svg");
        md += &fig(figures, "tornado_riveted.svg");
    }
    if let Some(c) = &a.check {
        md += &format!("\n{c}\n");
    }
    md += &per_passage_table(v);
    if let Some(c) = &a.check {
        md += &check_table(c);
    }
    md += "\n## Per member\n\nAt each member's worst point on the first curve: the rainflow ranges of the whole traffic over the service life on a log axis, with the S-N curves (cycles to failure of a tension cycle from 0) and the cut-offs over them, beside the share of the point's damage each range bin does; then the stress of each passage.\n";
    for m in &v.members {
        let stem = m.replace(' ', "_");
        md += &fig(figures, &format!("rainflow_{stem}.svg"));
        md += &fig(figures, &format!("stress_{stem}.svg"));
    }
    md += &crate::inputs::markdown(a);
    md
}

/// Per member: its verdict and, on each curve, its worst point's damage and remaining life.
fn summary_table(v: &View) -> String {
    let a = v.a;
    let (s, p) = (a.options.years.service, a.options.years.past);
    let c1 = v.curves.get(1).cloned().unwrap_or_default();
    let mut md = String::new();
    md += &format!(
        "Curves: **{}** = {}; **{}** = {c1}. The seed's own values are in the section on its Table 10.1.\n\n| member | verdict | {}: worst point | σ_G (MPa) | D{s} | D{p} | RFL (years) | {}: worst point | D{s} | D{p} | RFL (years) |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
        curve_short(&v.curves[0]),
        v.curves[0],
        curve_short(&c1),
        curve_short(&v.curves[0]),
        curve_short(&c1)
    );
    for m in &v.members {
        let (Some(e), r) = (v.worst(m, &v.curves[0]), v.curves.get(1).and_then(|c| v.worst(m, c))) else { continue };
        let cell = |r: Option<&PointResult>| {
            r.map_or("| — | — | — ".to_string(), |r| {
                format!("| {} | {} | {} ", sig3(r.life.service), sig3(r.life.past), fmt_life(r.life.remaining_years))
            })
        };
        let dead = v.point_index(&e.point).and_then(|p| a.dead.get(p)).copied().unwrap_or(0.0);
        let rp = r.map_or("—", |r| r.point.as_str());
        let worse = r.filter(|r| r.life.service > e.life.service).unwrap_or(e);
        md += &format!("| {m} | {} | {} | {dead:.1} {}| {rp} {}|\n", verdict_short(worse, p), e.point, cell(Some(e)), cell(r));
    }
    md += &format!("\nVerdict (the worse of the two curves): **exhausted** — the damage of the {p} years served is ≥ 1 (D{p} ≥ 1; for a member in service without reported cracks this contradicts the record: see below); **inspect** — D{s} ≥ 1, exhausted within the {s}-year service life; **OK** — D{s} < 1.\n");
    md
}

/// Damage of one passage of each train at each member's worst point (first curve).
fn per_passage_table(v: &View) -> String {
    let a = v.a;
    let mut md = "\nDamage per passage at each member's worst point (first curve):\n\n| member |".to_string();
    for (t, _) in &a.mix.trains {
        md += &format!(" {t}: D of one passage |");
    }
    md += "\n|---|";
    md += &"---|".repeat(a.mix.trains.len());
    md += "\n";
    for m in &v.members {
        if let Some(r) = v.worst(m, &v.curves[0]) {
            md += &format!("| {m} |");
            for (_, d) in &r.per_passage {
                md += &format!(" {} |", sig3(*d));
            }
            md += "\n";
        }
    }
    md
}

/// The assessment under each bound beside the model as given (`crate::bounds`).
fn bounds_section(v: &View) -> String {
    let a = v.a;
    if a.bounds.is_empty() {
        return String::new();
    }
    let s = a.options.years.service;
    let mut md = format!(
        "\n## Bounds\n\nThe deterministic assessment repeated on the model under each of its bounds (its own modes, stress modes and passages): what the evidence cannot fix, drawn at its limits. Per member D{s} / remaining life (years) at its worst point.\n\n"
    );
    for b in &a.bounds {
        md += &format!("* **{}**: {}\n", b.name, b.description);
    }
    md += &format!("\n| member | curve | as given: D{s} / RFL (years) |");
    for b in &a.bounds {
        md += &format!(" {}: D{s} / RFL (years) |", b.name);
    }
    md += "\n|---|---|---|";
    md += &"---|".repeat(a.bounds.len());
    md += "\n";
    let cell =
        |r: Option<&PointResult>| r.map_or("—".to_string(), |r| format!("{} / {}", sig3(r.life.service), years(r.life.remaining_years)));
    for m in &v.members {
        for c in &v.curves {
            let short = curve_short(c);
            md += &format!("| {m} | {short} | {} |", cell(worst_of(&a.results, m, c)));
            for b in &a.bounds {
                md += &format!(" {} |", cell(worst_of(&b.results, m, c)));
            }
            md += "\n";
        }
    }
    md
}

/// The speed grid's verification against dense passages, in words (nothing when not asked).
fn verified_words(g: &crate::speeds::SpeedGrid) -> String {
    match g.verified.iter().max_by(|x, y| x.error.total_cmp(&y.error)) {
        Some(w) => format!(
            "; verified against passages at every {} of the catalogue speed ({} speeds a train): the grid's expected daily damage within {:.2} % of theirs for every member and curve (worst {}, {})",
            g.verify_step,
            w.against,
            100.0 * w.error,
            w.member,
            curve_short(&w.curve)
        ),
        None => String::new(),
    }
}

/// The traffic Monte Carlo's bands (`crate::monte_carlo`).
fn bands_section(a: &Assessment) -> String {
    let Some(mc) = &a.options.monte_carlo else { return String::new() };
    if a.bands.is_empty() {
        return String::new();
    }
    let (s, p) = (a.options.years.service, a.options.years.past);
    let mut md = format!(
        "\n## Remaining life as a band (traffic Monte Carlo)\n\n{} traffic histories (seed {}): each train type's load level lognormal with mean 1 and cov {} (assumed), Poisson counts around the mix, past traffic growing {} % a year (today's level in the future); {}; {}; the S-N curves the code's (not drawn). A member's damage in a draw is its worst point's. `survived` is the share of histories in which the member would not have cracked in the {p} years served (D{p} < 1); the remaining life given survival is over those histories only: the record of no reported cracking is evidence. ± is the Monte Carlo standard error of the median.\n\n| member | curve | D{s} P5 / P50 / P95 | D{p} P50 | RFL (years) P5 / P50 / P95 | survived {p} years | RFL given survival (years) P5 / P50 / P95 | speed grid |\n|---|---|---|---|---|---|---|---|\n",
        mc.draws,
        mc.seed,
        mc.load_cov,
        100.0 * mc.growth,
        match a.sensitivity.as_ref().and_then(|x| x.model.as_ref()) {
            Some(m) => format!(
                "the {} model parameters the evidence leaves open drawn from their posterior (correlated), their effect linearised as in the sensitivity",
                m.labels.len()
            ),
            None => "the model as given (its parameters not drawn)".into(),
        },
        match &a.speeds {
            Some(g) => {
                let w = g.checks.iter().max_by(|x, y| x.error.total_cmp(&y.error));
                format!(
                    "each passage's speed scattered around its train type's catalogue speed (normal, cov {}, truncated at ±{:.0} %; assumed), a history's damage from a type its count times one passage's expected damage over that scatter (not the damage at the mean speed: a passage's damage jumps where cycles cross a cut-off), from passages at {} of the catalogue speed ({} more passages, the damage interpolated between them); the column `speed grid` is what the last refinement of that grid changed in the member's expected daily damage (worst {}, {}; the grid used is the refined one)",
                    g.cov,
                    200.0 * g.cov,
                    g.nodes.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", "),
                    g.passages,
                    w.map_or("—".into(), |w| format!("{:.1} %", 100.0 * w.error)),
                    w.map_or(String::new(), |w| format!("{}, {}, from {} to {} nodes", w.member, curve_short(&w.curve), w.nodes, w.against))
                ) + &verified_words(g)
            }
            None => "the passages at their catalogue speeds".into(),
        }
    );
    for b in &a.bands {
        let given = b
            .remaining_given_survival
            .map_or("— (no history survives)".to_string(), |r| format!("{} / {} / {}", years(r.p5), years(r.p50), years(r.p95)));
        let curve = curve_short(&b.curve);
        md += &format!(
            "| {} | {curve} | {} / {} ± {} / {} | {} | {} / {} / {} | {:.1} % | {given} | {} |\n",
            b.member,
            sig3(b.service.p5),
            sig3(b.service.p50),
            sig3(b.service_p50_se),
            sig3(b.service.p95),
            sig3(b.past.p50),
            years(b.remaining.p5),
            years(b.remaining.p50),
            years(b.remaining.p95),
            100.0 * b.survival,
            a.speeds
                .as_ref()
                .and_then(|g| g.checks.iter().find(|c| c.member == b.member && c.curve == b.curve))
                .map_or("—".into(), |c| format!("{:.1} %", 100.0 * c.error))
        );
    }
    let grid = a.bands.iter().map(|b| b.grid_error).fold(0.0, f64::max);
    md += &format!(
        "\nEach draw's damage of a passage comes from a grid of direct Miner sums over the load factor, checked at every cell's midpoint: the largest verified error is {:.2} % (cells off by more than {:.1} % were split, passages whose grid still failed summed directly).\n",
        100.0 * grid,
        100.0 * crate::monte_carlo::GRID_TOL
    );
    let contradicted: Vec<String> =
        a.bands.iter().filter(|b| b.past.p50 >= 1.0).map(|b| format!("{} ({})", b.member, curve_short(&b.curve))).collect();
    if !contradicted.is_empty() {
        md += &format!(
            "\nThe model predicts cracking that has not been observed at: {}. In most histories these members would have cracked within the {p} years served; they have not, so the model's stresses there are likely too high (or the details better than their curves). Their lives given survival are conditioned on histories the model finds unlikely, and should be read as such.\n",
            contradicted.join(", ")
        );
    }
    md
}

/// The code's rules of the assessment, each with its clause.
fn rules_section(a: &Assessment) -> String {
    let r = &a.options.rules;
    let f = r.factors();
    let mut md = String::from(
        "## The code's rules (EN 1993-1-9)

",
    );
    md += &format!(
        "* Partial factors (§3, Table 3.1): {} assessment, {} consequence of failure → γ_Mf = {:.2}; γ_Ff = {:.2} (§3(6)).
",
        r.method.name(),
        r.consequence.name(),
        f.gamma_mf,
        f.gamma_ff
    );
    md += if r.compression_60 {
        "* Mean stress of non-welded details (§7.2.1(1)): on the EN 1993-1-9 curve the compressive part of each stress range counts at 60 % (`Δσ_E = σ_max − 0.6 σ_min` across zero, `0.6 Δσ` wholly in compression). Not on the riveted curve, whose f(R) already carries the mean stress.
"
    } else {
        "* Mean stress: full stress ranges on the EN 1993-1-9 curve (the seed's; §7.2.1(1) not applied).
"
    };
    if r.net_section != 1.0 {
        md += &format!("* Net section (EN 1993-1-9 Table 8.1, riveted and bolted connections: stresses on the net section): every stress × A_gross/A_net = {} (the user's ratio; the hole patterns are not known).\n", r.net_section);
    } else {
        md += "* Gross section: the members' stresses on the gross section (the net section at the rivet holes, EN 1993-1-9 Table 8.1, is an option: `--net-section A_gross/A_net`).\n";
    }
    md += if r.riveted_floor {
        "* Riveted curve's cut-off at high R: not below 63/170 = 0.371 of its R = 0 value (12.0 MPa; BS 7910's crack-growth threshold for unwelded steels in air, ΔK₀ = 170 − 214R N/mm^3/2 down to 63 for R ≥ 0.5): the seed's f(R) takes the cut-off to 0 as R → 1, so ripples of tenths of an MPa about a high mean stress would count; above the cut-off the curve is the seed's.\n"
    } else {
        "* Riveted curve's cut-off: f(R) times its R = 0 value all the way to R → 1 (the seed's curve as published; ripples about a high mean stress count).\n"
    };
    md += if r.dead_load {
        "* Dead load: every cycle's stresses include the point's stress under the structure's own weight and the track (σ_G below; static, the frame's nodal self-weight): in the riveted curve's R and in the §7.2.1 rule. Ranges do not change.

"
    } else {
        "* Dead load: not included (the trains' stresses only, as the seed's).

"
    };
    md
}

/// The drawings (the bridge coloured by damage per curve, the sensors by the calibration's
/// residuals) and the damage per member per curve, the first curve first.
fn drawings(v: &View) -> Result<Vec<Figure>> {
    let a = v.a;
    let mut figures = Vec::new();
    let file = |k: usize, what: &str| format!("{what}_{}.svg", if k == 0 { "ec3" } else { "riveted" });
    for (k, c) in v.curves.iter().enumerate() {
        let svg = crate::figures::damage_drawing(a, c, &v.members);
        figures.push(Figure { file: file(k, "drawing"), caption: format!("The bridge coloured by damage ({c})"), svg });
    }
    if let Some(svg) = crate::figures::sensor_drawing(a) {
        figures.push(Figure { file: "drawing_sensors.svg".into(), caption: "The sensors and the calibration's residuals".into(), svg });
    }
    for (k, c) in v.curves.iter().enumerate() {
        let svg = crate::figures::damage_bars(a, c, &v.members);
        figures.push(Figure {
            file: file(k, "damage"),
            caption: format!("Damage in {} years per member ({c})", a.options.years.service),
            svg,
        });
        if let Some(svg) = crate::figures::band_chart(a, c) {
            figures.push(Figure { file: file(k, "band"), caption: format!("The Monte Carlo's band per member ({c})"), svg });
        }
    }
    Ok(figures)
}

/// Per member, at its worst point on the first curve: the rainflow spectrum beside the damage
/// share, and the stress histories per train.
fn member_plots(v: &View) -> Result<Vec<Figure>> {
    let a = v.a;
    let (ec3, riveted) = (a.options.ec3()?, a.options.riveted()?);
    let curves: [&dyn vbi_fatigue::sn::SnCurve; 2] = [&ec3, &riveted];
    let mut figures = Vec::new();
    for m in &v.members {
        let Some(r) = v.worst(m, &v.curves[0]) else { continue };
        let stem = m.replace(' ', "_");
        let svg = crate::figures::spectrum(a, m, &r.point, &curves, &v.curves)?;
        figures.push(Figure {
            file: format!("rainflow_{stem}.svg"),
            caption: format!("{m}: rainflow spectrum and damage at {}", r.point),
            svg,
        });
        let svg = crate::figures::histories(a, m, &r.point);
        figures.push(Figure { file: format!("stress_{stem}.svg"), caption: format!("{m}: stress histories at {}", r.point), svg });
    }
    Ok(figures)
}

/// The points the report names, decoded (`crate::layout`).
fn points_table(v: &View) -> String {
    let mut named: Vec<&str> = Vec::new();
    for m in &v.members {
        for c in &v.curves {
            if let Some(r) = v.worst(m, c) {
                if !named.contains(&r.point.as_str()) {
                    named.push(&r.point);
                }
            }
        }
    }
    let mut md = String::from("\nThe points named above (`<check>.<station>.<fibre>`: stations 0, 1, … along the member from its first node, fibres 0, 1, … of its section):\n\n| point | where |\n|---|---|\n");
    for p in named {
        let place = v.a.layout.place(p).map_or_else(|| "—".to_string(), |x| x.describe());
        md += &format!("| {p} | {place} |\n");
    }
    md
}

/// The histories of each member's worst points (every curve), per train.
fn worst_histories(v: &View) -> Vec<serde_json::Value> {
    let mut keep: Vec<usize> = Vec::new();
    for m in &v.members {
        for c in &v.curves {
            if let Some(p) = v.worst(m, c).and_then(|r| v.point_index(&r.point)) {
                if !keep.contains(&p) {
                    keep.push(p);
                }
            }
        }
    }
    v.a.histories
        .iter()
        .map(|h| {
            let stress: BTreeMap<String, Vec<f64>> = keep.iter().map(|&p| (v.a.points[p].0.clone(), h.stress[p].clone())).collect();
            serde_json::json!({ "train": h.train, "time": h.time, "stress_mpa": stress })
        })
        .collect()
}

/// One row per point and curve.
fn csv(a: &Assessment) -> String {
    let mut csv = String::from("point,member,curve,damage_service,damage_past,remaining_years");
    for (t, _) in &a.mix.trains {
        csv += &format!(",damage_per_passage_{t}");
    }
    csv.push('\n');
    for r in &a.results {
        let rfl = if r.life.remaining_years.is_infinite() { "inf".to_string() } else { format!("{:e}", r.life.remaining_years) };
        csv += &format!("{},{},\"{}\",{:e},{:e},{rfl}", r.point, r.member, r.curve, r.life.service, r.life.past);
        for (_, d) in &r.per_passage {
            csv += &format!(",{d:e}");
        }
        csv.push('\n');
    }
    csv
}

/// Every damaging point's direct FE check.
fn check_table(c: &crate::DirectCheck) -> String {
    let mut md = format!(
        "\nDirect FE check per point (every point whose damage is not zero; acceptance {:.0} %):\n\n| point | member | passage | modal peak (MPa) | direct peak (MPa) | difference (%) | stresses from |\n|---|---|---|---|---|---|---|\n",
        100.0 * crate::check::TOLERANCE
    );
    for p in &c.points {
        md += &format!(
            "| {} | {} | {} | {:.2} | {:.2} | {:.2} | {} |\n",
            p.point,
            p.member,
            p.train,
            p.modal_peak,
            p.direct_peak,
            100.0 * p.error,
            if p.direct_used { "direct run" } else { "modal chain" }
        );
    }
    md
}
