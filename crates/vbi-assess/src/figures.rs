//! The report's figures (`vbi_report`'s drawing and charts): the bridge drawn to scale and
//! coloured by damage, one drawing per curve; the sensors coloured by the calibration's residual;
//! per member, the rainflow spectrum at its worst point over the service life on a log axis with
//! the S-N curves and both cut-offs over it, beside the share of the damage each range bin does,
//! and the stress histories as small multiples (one panel a train, its name and speed); the damage
//! per member with the D = 1 line and zero bars shown.
//!
//! **Views.** The elevation shows the members in the vertical plane of the outermost girder
//! (largest y), seen from +y; the plans the members of the lower and of the upper half of the
//! height (deck and upper bracing). A check point is drawn, and its member's worst point called
//! out, in the first view that shows its member (a check on no view's member falls back to the
//! elevation, projected).
use crate::damage::{cycles_at, worst_of, PointResult};
use crate::error::Result;
use crate::layout::Layout;
use crate::numbers::{curve_short, sig3, years};
use crate::Assessment;
use vbi_fatigue::damage::DAYS_PER_YEAR;
use vbi_fatigue::sn::SnCurve;
use vbi_report::drawing::{drawing, Line, Mark, Scale, View};

/// Bins of the rainflow spectrum.
const BINS: usize = 30;

/// Which members a view shows: (title, axes, the test on a member's ends).
type ViewSpec = (String, (usize, usize), Box<dyn Fn(&[[f64; 3]; 2]) -> bool>);

/// The views of a layout (module docs).
fn views_of(l: &Layout) -> Vec<ViewSpec> {
    let ends = l.members.iter().flat_map(|m| m.ends);
    let (mut ymin, mut ymax, mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for e in ends {
        (ymin, ymax, zmin, zmax) = (ymin.min(e[1]), ymax.max(e[1]), zmin.min(e[2]), zmax.max(e[2]));
    }
    let tol = 1e-3 * (1.0 + (ymax - ymin).abs() + (zmax - zmin).abs());
    let zmid = 0.5 * (zmin + zmax);
    let mut v: Vec<ViewSpec> = vec![(
        format!("Elevation: the girder at y = {ymax:+.2} m seen from +y (x along the span to the right, z up)"),
        (0, 2),
        Box::new(move |e: &[[f64; 3]; 2]| e.iter().all(|p| p[1] >= ymax - tol)),
    )];
    if ymax - ymin > tol {
        v.push((
            format!("Plan of the lower level, z ≤ {zmid:.2} m (x to the right, y up)"),
            (0, 1),
            Box::new(move |e: &[[f64; 3]; 2]| e.iter().all(|p| p[2] <= zmid)),
        ));
        v.push((
            format!("Plan of the upper level, z > {zmid:.2} m (x to the right, y up)"),
            (0, 1),
            Box::new(move |e: &[[f64; 3]; 2]| e.iter().all(|p| p[2] > zmid)),
        ));
    }
    v
}

/// The index of the first view showing a member's ends (0, the elevation, when none).
fn view_of(specs: &[ViewSpec], ends: &[[f64; 3]; 2]) -> usize {
    specs.iter().position(|s| (s.2)(ends)).unwrap_or(0)
}

/// A station of a check in a drawing: its largest damage over its fibres, its view, its callout.
struct Station<'a> {
    member: &'a str,
    at: [f64; 3],
    value: f64,
    view: usize,
    callout: Option<Vec<String>>,
}

/// The bridge coloured by the damage over the service life on `curve` (module docs).
pub fn damage_drawing(a: &Assessment, curve: &str, members: &[String]) -> String {
    let l = &a.layout;
    let s = a.options.years.service;
    let specs = views_of(l);
    let worst: Vec<Option<&PointResult>> = members.iter().map(|m| worst_of(&a.results, m, curve)).collect();
    let member_value = |check: &str| members.iter().position(|m| m == check).and_then(|k| worst[k]).map(|r| r.life.service);
    let mut views: Vec<View> =
        specs.iter().map(|(t, axes, _)| View { title: t.clone(), axes: *axes, lines: vec![], marks: vec![] }).collect();
    for m in &l.members {
        let value = m.check.as_deref().and_then(member_value);
        for (k, spec) in specs.iter().enumerate() {
            if (spec.2)(&m.ends) {
                views[k].lines.push(Line { a: m.ends[0], b: m.ends[1], value });
            }
        }
    }
    // one mark a station (its fibres' largest damage), the member's worst point called out
    let mut stations: Vec<Station> = Vec::new();
    for r in a.results.iter().filter(|r| r.curve == curve) {
        let Some(p) = l.place(&r.point) else { continue };
        let seg = l.members.iter().find(|m| m.name == p.member);
        let view = seg.map_or(0, |s| view_of(&specs, &s.ends));
        let callout = members.iter().position(|m| *m == r.member).and_then(|i| worst[i]).filter(|w| w.point == r.point).map(|w| {
            vec![format!("{} ({})", r.member, p.member), w.point.clone(), format!("D{s} {}, RFL {}", sig3(w.life.service), life_words(w))]
        });
        // one station of one check (two checks meet at a node: each keeps its own mark)
        match stations.iter_mut().find(|st| st.member == r.member && (0..3).all(|i| (st.at[i] - p.at[i]).abs() < 1e-6)) {
            Some(st) => {
                st.value = st.value.max(r.life.service);
                st.callout = callout.or(st.callout.take());
            }
            None => stations.push(Station { member: &r.member, at: p.at, value: r.life.service, view, callout }),
        }
    }
    for st in stations {
        views[st.view].marks.push(Mark { at: st.at, value: Some(st.value), callout: st.callout });
    }
    let scale = Scale {
        title: format!("Miner damage D{s} over the {s}-year service life at the member's worst point (log scale; grey: not checked)"),
        lo: 1e-4,
        hi: 1.0,
        log: true,
        over: format!("D{s} > 1: exhausted within the service life"),
    };
    drawing(&format!("The bridge coloured by damage, {curve}"), &views, &scale)
}

/// A remaining life in words (as the report's tables).
fn life_words(r: &PointResult) -> String {
    if r.life.remaining_years == 0.0 {
        "exhausted".into()
    } else if r.life.remaining_years.is_infinite() {
        "∞ (no cycle above the cut-off)".into()
    } else {
        format!("{} y", years(r.life.remaining_years))
    }
}

/// The sensors coloured by their largest mode-shape residual (None without a calibration).
pub fn sensor_drawing(a: &Assessment) -> Option<String> {
    let cal = a.calibration.as_ref()?;
    let l = &a.layout;
    let specs = views_of(l);
    let mut views: Vec<View> =
        specs.iter().map(|(t, axes, _)| View { title: t.clone(), axes: *axes, lines: vec![], marks: vec![] }).collect();
    for m in &l.members {
        for (k, spec) in specs.iter().enumerate() {
            if (spec.2)(&m.ends) {
                views[k].lines.push(Line { a: m.ends[0], b: m.ends[1], value: None });
            }
        }
    }
    let zmid = {
        let z = l.members.iter().flat_map(|m| m.ends.map(|e| e[2]));
        let (lo, hi) = z.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| (a.min(z), b.max(z)));
        0.5 * (lo + hi)
    };
    for s in &cal.sensors {
        let Some(place) = l.sensors.iter().find(|p| p.name == s.name) else { continue };
        // the plans show both girders apart: a sensor goes on the plan of its level
        let k = if views.len() == 3 { 1 + usize::from(place.at[2] > zmid) } else { 0 };
        let dir = ["x (along)", "y (across)", "z (vertical)"][place.dir.min(2)];
        let callout = vec![format!("{} at {}, {dir}", s.name, place.node), format!("{:.1} % (mode {})", 100.0 * s.worst, s.mode)];
        views[k].marks.push(Mark { at: place.at, value: Some(s.worst), callout: Some(callout) });
    }
    views.retain(|v| !v.marks.is_empty());
    let scale = Scale {
        title: "largest mode-shape residual at the sensor over the paired modes, share of the mode's peak".into(),
        lo: 0.0,
        hi: 0.25,
        log: false,
        over: "> 25 %".into(),
    };
    let what = if cal.measured { "measured" } else { "reference model's" };
    Some(drawing(&format!("The sensors and how far the model's modes are from the {what} ones ({})", cal.source), &views, &scale))
}

/// The spectrum chart of one point (module docs): cycles over the service life per range bin.
pub fn spectrum(a: &Assessment, member: &str, point: &str, curves: &[&dyn SnCurve], names: &[String]) -> Result<String> {
    let Some(p) = a.points.iter().position(|(n, _)| n == point) else { return Ok(String::new()) };
    let per_day: Vec<f64> = a.histories.iter().map(|h| a.mix.trains.iter().find(|t| t.0 == h.train).map_or(0.0, |t| t.1)).collect();
    let s = a.options.years.service;
    let life_factor = DAYS_PER_YEAR * s;
    let dead = a.dead.get(p).copied().unwrap_or(0.0);
    let cycles = cycles_at(&a.histories, p, point, a.options.residue)?;
    let top = cycles.iter().flatten().map(|c| c.range).fold(0.0, f64::max);
    let w = if top > 0.0 { top / BINS as f64 } else { 1.0 };
    let mut counts = vec![0.0; BINS];
    let mut shares = vec![vec![0.0; BINS]; curves.len()];
    for (cs, n_day) in cycles.iter().zip(&per_day) {
        for c in cs {
            let k = ((c.range / w).ceil() as usize).clamp(1, BINS) - 1;
            counts[k] += c.count * n_day * life_factor;
            for (j, curve) in curves.iter().enumerate() {
                let n = curve.cycles_to_failure(c.range, dead + c.min(), dead + c.max());
                if n.is_finite() {
                    shares[j][k] += c.count * n_day / n;
                }
            }
        }
    }
    let edges: Vec<f64> = (0..=BINS).map(|k| k as f64 * w).collect();
    let ec3 = a.options.ec3()?;
    let (dd, dl) = (ec3.delta_d(), ec3.delta_l());
    let xmax = (top.max(dd) * 1.05).max(1.0);
    let sn: Vec<(String, Vec<(f64, f64)>)> = curves
        .iter()
        .zip(names)
        .map(|(c, name)| {
            let pts = (1..=200)
                .map(|i| i as f64 / 200.0 * xmax)
                .map(|x| (x, c.cycles_to_failure(x, 0.0, x)))
                .filter(|p| p.1.is_finite())
                .collect();
            (format!("S-N {} (cycle 0 → Δσ)", curve_short(name)), pts)
        })
        .collect();
    let total: Vec<f64> = shares.iter().map(|v| v.iter().sum::<f64>()).collect();
    let shares: Vec<(String, Vec<f64>)> = shares
        .into_iter()
        .zip(&total)
        .zip(names)
        .map(|((v, t), n)| (curve_short(n).to_string(), v.iter().map(|x| if *t > 0.0 { 100.0 * x / t } else { 0.0 }).collect()))
        .collect();
    let markers = vec![(dd, format!("Δσ_D = {} MPa", sig3(dd))), (dl, format!("Δσ_L = {} MPa (cut-off)", sig3(dl)))];
    Ok(vbi_report::panels::spectrum(&vbi_report::panels::Spectrum {
        title: &format!("{member} at {point}: rainflow ranges over {s} years (left) and where the damage is done (right)"),
        xlabel: "stress range Δσ (MPa)",
        count_label: &format!("cycles in {s} years"),
        edges: &edges,
        counts: &counts,
        curves: &sn,
        markers: &markers,
        share_label: "share of the point's damage (%)",
        shares: &shares,
    }))
}

/// The stress histories at a point, one panel a train (its name and speed).
pub fn histories(a: &Assessment, member: &str, point: &str) -> String {
    let Some(p) = a.points.iter().position(|(n, _)| n == point) else { return String::new() };
    let trains = crate::trains(&a.mix).unwrap_or_default();
    let panels: Vec<(String, &[f64], &[f64])> = a
        .histories
        .iter()
        .map(|h| {
            let speed = trains.iter().find(|t| t.name == h.train).map_or(String::new(), |t| format!(", {:.0} km/h", 3.6 * t.speed));
            let what = match h.train.strip_prefix("ec1-") {
                Some(n) => format!("EC1 type {n}"),
                None => crate::inputs::describe(&h.train),
            };
            (format!("{} ({what}){speed}", h.train), h.time.as_slice(), h.stress[p].as_slice())
        })
        .collect();
    let cols = if panels.len() > 4 { 4 } else { panels.len().max(1) };
    vbi_report::panels::small_multiples(
        &format!("{member} at {point}: stress per passage (MPa, the trains' stresses; the dead load is not in the plot)"),
        "time (s)",
        "σ (MPa)",
        &panels,
        cols,
    )
}

/// Damage per member on a curve, every member (zero bars shown), D = 1 drawn; log scale when the
/// values span more than two decades.
pub fn damage_bars(a: &Assessment, curve: &str, members: &[String]) -> String {
    let s = a.options.years.service;
    let labels: Vec<String> = members.iter().filter(|m| worst_of(&a.results, m, curve).is_some()).cloned().collect();
    let values: Vec<f64> = labels.iter().map(|m| worst_of(&a.results, m, curve).map_or(0.0, |r| r.life.service)).collect();
    let pos: Vec<f64> = values.iter().copied().filter(|v| *v > 0.0 && v.is_finite()).collect();
    let (lo, hi) = pos.iter().fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    let log = !pos.is_empty() && hi.max(1.0) / lo > 100.0;
    let ylabel = if log { format!("Miner damage D{s} (log)") } else { format!("Miner damage D{s}") };
    vbi_report::charts::bars(&format!("damage in {s} years per member, {curve}"), &ylabel, &labels, &values, log, Some((1.0, "D = 1")))
}

/// The Monte Carlo's band of the damage over the service life per member on a curve: P5–P95 as a
/// bar, P50 as a tick, D = 1 drawn (None without bands).
pub fn band_chart(a: &Assessment, curve: &str) -> Option<String> {
    let s = a.options.years.service;
    let rows: Vec<(String, f64, f64, f64)> =
        a.bands.iter().filter(|b| b.curve == curve).map(|b| (b.member.clone(), b.service.p5, b.service.p50, b.service.p95)).collect();
    if rows.is_empty() {
        return None;
    }
    let title = format!("D{s} per member, {}: Monte Carlo P5–P95 (bar) and P50 (tick)", curve_short(curve));
    Some(vbi_report::charts::intervals(&title, &format!("Miner damage D{s} (log; 0 at the left end)"), &rows, Some((1.0, "D = 1"))))
}
