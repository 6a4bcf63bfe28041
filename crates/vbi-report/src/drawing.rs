//! Line drawings of a structure to scale: an elevation and plans of its members (3D segments
//! projected on two global axes), each member coloured by a value on a stated colour scale (grey:
//! no value), points marked, and the points with a callout labelled in bands above and below the
//! view with leader lines, so that no label covers the structure or another label.
//!
//! SVG written directly (one `<svg>`, text as `<text>`, no fonts, no script): a drawing is
//! geometry, not a chart, and the same metres-per-pixel holds in both directions of every view of
//! one drawing (to scale, with a scale bar).
use crate::html::escape;
use std::fmt::Write;

/// A member: its two ends (global m) and its value (None: not assessed, drawn grey).
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// The ends (m).
    pub a: [f64; 3],
    /// The ends (m).
    pub b: [f64; 3],
    /// Its value on the scale.
    pub value: Option<f64>,
}

/// A point: where (global m), its value (None: black), and its callout (lines of text; None: an
/// unlabelled dot).
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Where (m).
    pub at: [f64; 3],
    /// Its value on the scale.
    pub value: Option<f64>,
    /// The callout's lines.
    pub callout: Option<Vec<String>>,
}

/// One view: the global axes drawn right and up (`(0, 2)` an elevation seen from +y looking
/// towards −y… drawn with x to the right and z up; `(0, 1)` a plan, x right and y up), its lines
/// and marks.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// Its title.
    pub title: String,
    /// The global axes (right, up).
    pub axes: (usize, usize),
    /// Members.
    pub lines: Vec<Line>,
    /// Points.
    pub marks: Vec<Mark>,
}

/// The colour scale: from `lo` (green) through orange to `hi` (red), log or linear; a value above
/// `hi` is dark purple (`over`: what it means), at or below `lo` the scale's green.
#[derive(Debug, Clone, PartialEq)]
pub struct Scale {
    /// What the colour shows (with its unit).
    pub title: String,
    /// Low end.
    pub lo: f64,
    /// High end.
    pub hi: f64,
    /// Log scale (lo > 0).
    pub log: bool,
    /// The label of values above `hi`.
    pub over: String,
}

const WIDTH: f64 = 1160.0;
const MARGIN: f64 = 40.0;
const BAND: f64 = 64.0;
const LABEL_W: f64 = 150.0;
const GREY: &str = "#b0b0b0";

impl Scale {
    /// The position of `v` on the scale, 0..1 (clamped), or None above `hi`.
    fn t(&self, v: f64) -> Option<f64> {
        if !v.is_finite() || v > self.hi {
            return if v.is_nan() { Some(0.0) } else { None };
        }
        let t = if self.log && self.lo > 0.0 {
            if v <= self.lo {
                0.0
            } else {
                (v / self.lo).ln() / (self.hi / self.lo).ln()
            }
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        Some(t.clamp(0.0, 1.0))
    }

    /// The colour of `v` (`#rrggbb`).
    pub fn colour(&self, v: f64) -> String {
        match self.t(v) {
            None => "#5b1a5f".into(),
            Some(t) => ramp(t),
        }
    }
}

/// Green (0) → orange (0.5) → red (1).
fn ramp(t: f64) -> String {
    let stops = [(0.0, [26.0, 150.0, 65.0]), (0.5, [240.0, 150.0, 0.0]), (1.0, [200.0, 20.0, 20.0])];
    let k = if t <= 0.5 { 0 } else { 1 };
    let (t0, c0) = stops[k];
    let (t1, c1) = stops[k + 1];
    let u = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let c: Vec<u8> = (0..3).map(|i| (c0[i] + u * (c1[i] - c0[i])).round() as u8).collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The extent of a view on its axes: (min right, max right, min up, max up).
type Extent = (f64, f64, f64, f64);

fn extent(v: &View) -> Option<Extent> {
    let pts = v.lines.iter().flat_map(|l| [l.a, l.b]).chain(v.marks.iter().map(|m| m.at));
    let mut e: Option<Extent> = None;
    for p in pts {
        let (r, u) = (p[v.axes.0], p[v.axes.1]);
        if !(r.is_finite() && u.is_finite()) {
            continue;
        }
        e = Some(match e {
            None => (r, r, u, u),
            Some((a, b, c, d)) => (a.min(r), b.max(r), c.min(u), d.max(u)),
        });
    }
    e
}

/// The drawing: a title, each view to one common scale (the widest view fills the width), the
/// colour scale's legend and a scale bar. Views with nothing finite in them are left out.
pub fn drawing(title: &str, views: &[View], scale: &Scale) -> String {
    let views: Vec<(&View, Extent)> = views.iter().filter_map(|v| extent(v).map(|e| (v, e))).collect();
    let span = views.iter().map(|(_, e)| e.1 - e.0).fold(0.0f64, f64::max).max(1e-9);
    let s = (WIDTH - 2.0 * MARGIN) / span;
    let mut body = String::new();
    let mut y = 34.0;
    for (v, e) in &views {
        y = view(&mut body, v, *e, s, y, scale);
    }
    y = legend(&mut body, scale, s, span, y);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{h:.0}\" viewBox=\"0 0 {WIDTH} {h:.0}\" font-family=\"sans-serif\" font-size=\"11\">\
<rect width=\"100%\" height=\"100%\" fill=\"white\"/><text x=\"{MARGIN}\" y=\"20\" font-size=\"16\">{}</text>",
        escape(title),
        h = y + 10.0
    );
    out += &body;
    out += "</svg>";
    out
}

/// One view from `top`; returns its bottom.
fn view(out: &mut String, v: &View, e: Extent, s: f64, top: f64, scale: &Scale) -> f64 {
    let callouts: Vec<&Mark> = v.marks.iter().filter(|m| m.callout.is_some()).collect();
    let mid = 0.5 * (e.2 + e.3);
    let (above, below): (Vec<&Mark>, Vec<&Mark>) = callouts.iter().partition(|m| m.at[v.axes.1] >= mid);
    let rows = |n: usize| ((n as f64 * LABEL_W) / (WIDTH - 2.0 * MARGIN)).ceil().max(if n > 0 { 1.0 } else { 0.0 });
    let (ra, rb) = (rows(above.len()), rows(below.len()));
    let _ = write!(out, "<text x=\"{MARGIN}\" y=\"{:.1}\" font-size=\"13\" font-weight=\"bold\">{}</text>", top + 14.0, escape(&v.title));
    let y0 = top + 24.0 + ra * BAND;
    let h = (e.3 - e.2) * s;
    let px = |p: &[f64; 3]| (MARGIN + (p[v.axes.0] - e.0) * s, y0 + h - (p[v.axes.1] - e.2) * s);
    // grey (unassessed) members first, then the coloured ones over them
    for pass in [false, true] {
        for l in v.lines.iter().filter(|l| l.value.is_some() == pass) {
            let ((x1, y1), (x2, y2)) = (px(&l.a), px(&l.b));
            if !(x1.is_finite() && y1.is_finite() && x2.is_finite() && y2.is_finite()) {
                continue;
            }
            let (c, w) = match l.value {
                Some(val) => (scale.colour(val), 4.0),
                None => (GREY.into(), 1.2),
            };
            let _ = write!(out, "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"{c}\" stroke-width=\"{w}\" stroke-linecap=\"round\"/>");
        }
    }
    for m in &v.marks {
        let (x, yy) = px(&m.at);
        if !(x.is_finite() && yy.is_finite()) {
            continue;
        }
        let c = m.value.map_or("#000000".to_string(), |val| scale.colour(val));
        let r = if m.callout.is_some() { 5.0 } else { 2.5 };
        let _ = write!(out, "<circle cx=\"{x:.1}\" cy=\"{yy:.1}\" r=\"{r}\" fill=\"{c}\" stroke=\"black\" stroke-width=\"0.8\"/>");
    }
    band(out, &above, &px, top + 24.0, ra, true);
    band(out, &below, &px, y0 + h + 8.0, rb, false);
    y0 + h + 8.0 + rb * BAND + 6.0
}

/// The callouts of one band (above or below the view), in the order of their x, spread evenly.
fn band(out: &mut String, marks: &[&Mark], px: &dyn Fn(&[f64; 3]) -> (f64, f64), top: f64, rows: f64, above: bool) {
    if marks.is_empty() {
        return;
    }
    let mut ms: Vec<(f64, f64, &Mark)> = marks.iter().map(|m| (px(&m.at).0, px(&m.at).1, *m)).collect();
    ms.sort_by(|a, b| a.0.total_cmp(&b.0));
    let per_row = (ms.len() as f64 / rows).ceil() as usize;
    for (k, (x, y, m)) in ms.iter().enumerate() {
        let (row, col) = (k / per_row.max(1), k % per_row.max(1));
        let n_row = per_row.min(ms.len() - row * per_row);
        let slot = (WIDTH - 2.0 * MARGIN) / n_row as f64;
        let lx = MARGIN + slot * (col as f64 + 0.5);
        let ly = if above { top + row as f64 * BAND + 12.0 } else { top + row as f64 * BAND + 14.0 };
        let lines = m.callout.as_deref().unwrap_or(&[]);
        let (ax, ay) = if above { (lx, ly + 12.0 * lines.len() as f64 - 6.0) } else { (lx, ly - 12.0) };
        let _ = write!(out, "<line x1=\"{ax:.1}\" y1=\"{ay:.1}\" x2=\"{x:.1}\" y2=\"{y:.1}\" stroke=\"#444\" stroke-width=\"0.6\"/>");
        let _ = write!(out, "<text x=\"{lx:.1}\" y=\"{ly:.1}\" text-anchor=\"middle\">");
        for (i, t) in lines.iter().enumerate() {
            let _ = write!(out, "<tspan x=\"{lx:.1}\" dy=\"{}\">{}</tspan>", if i == 0 { 0 } else { 12 }, escape(t));
        }
        out.push_str("</text>");
    }
}

/// The colour legend and a scale bar, from `top`; returns the bottom.
fn legend(out: &mut String, scale: &Scale, s: f64, span: f64, top: f64) -> f64 {
    let (x0, w, y) = (MARGIN, 360.0, top + 18.0);
    let _ = write!(out, "<text x=\"{x0}\" y=\"{:.1}\">{}</text>", y - 4.0, escape(&scale.title));
    let n = 40;
    for k in 0..n {
        let t = k as f64 / (n - 1) as f64;
        let _ = write!(
            out,
            "<rect x=\"{:.1}\" y=\"{y:.1}\" width=\"{:.1}\" height=\"12\" fill=\"{}\"/>",
            x0 + w * k as f64 / n as f64,
            w / n as f64 + 0.5,
            ramp(t)
        );
    }
    let _ = write!(
        out,
        "<rect x=\"{:.1}\" y=\"{y:.1}\" width=\"24\" height=\"12\" fill=\"#5b1a5f\"/><text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
        x0 + w + 6.0,
        x0 + w + 34.0,
        y + 10.0,
        escape(&scale.over)
    );
    for (v, label) in ticks(scale) {
        let Some(t) = scale.t(v) else { continue };
        let x = x0 + w * t;
        let _ = write!(out, "<line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"black\"/><text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{label}</text>", y + 12.0, y + 16.0, y + 28.0);
    }
    let gx = x0 + w + 44.0 + 6.5 * scale.over.chars().count() as f64;
    let _ = write!(out, "<line x1=\"{gx:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{GREY}\" stroke-width=\"1.2\"/><text x=\"{:.1}\" y=\"{:.1}\">not assessed</text>", y + 6.0, gx + 30.0, y + 6.0, gx + 36.0, y + 10.0);
    // a scale bar of a round length near a fifth of the span
    let bar = nice(span / 5.0);
    let bx = WIDTH - MARGIN - bar * s;
    let _ = write!(
        out,
        "<line x1=\"{bx:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"black\" stroke-width=\"2\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{bar} m</text>",
        WIDTH - MARGIN,
        bx + 0.5 * bar * s,
        y + 16.0
    );
    y + 36.0
}

/// A round number (1, 2 or 5 × 10ᵏ) at or below `x`.
fn nice(x: f64) -> f64 {
    let p = 10f64.powf(x.max(1e-12).log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|m| m * p).find(|v| *v <= x).unwrap_or(p)
}

/// The legend's ticks: decades on a log scale, quarters on a linear one.
fn ticks(scale: &Scale) -> Vec<(f64, String)> {
    if scale.log && scale.lo > 0.0 {
        let (a, b) = (scale.lo.log10().ceil() as i32, scale.hi.log10().floor() as i32);
        (a..=b).map(|k| (10f64.powi(k), if (0..=3).contains(&k) { format!("{}", 10f64.powi(k)) } else { format!("1e{k}") })).collect()
    } else {
        (0..=4).map(|k| scale.lo + (scale.hi - scale.lo) * k as f64 / 4.0).map(|v| (v, format!("{v:.3}"))).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scale() -> Scale {
        Scale { title: "damage".into(), lo: 1e-4, hi: 1.0, log: true, over: "≥ 1".into() }
    }

    #[test]
    fn the_scale_runs_green_to_red_and_marks_values_above_it() {
        let s = scale();
        assert_eq!(s.colour(1e-6), ramp(0.0));
        assert_eq!(s.colour(1e-4), ramp(0.0));
        assert_eq!(s.colour(1e-2), ramp(0.5));
        assert_eq!(s.colour(1.0), ramp(1.0));
        assert_eq!(s.colour(3.0), "#5b1a5f");
        assert_eq!(s.colour(f64::INFINITY), "#5b1a5f");
        assert_eq!(ramp(0.0), "#1a9641");
        assert_eq!(ramp(1.0), "#c81414");
    }

    #[test]
    fn a_drawing_is_to_scale_and_every_callout_is_drawn() {
        let l = |a: [f64; 3], b: [f64; 3], v| Line { a, b, value: v };
        let v = View {
            title: "elevation".into(),
            axes: (0, 2),
            lines: vec![l([0.0, 0.0, 0.0], [50.0, 0.0, 0.0], Some(0.5)), l([0.0, 0.0, 10.0], [50.0, 0.0, 10.0], None)],
            marks: vec![
                Mark { at: [25.0, 0.0, 0.0], value: Some(0.5), callout: Some(vec!["a & b".into(), "D = 0.5".into()]) },
                Mark { at: [25.0, 0.0, 10.0], value: None, callout: Some(vec!["top".into()]) },
            ],
        };
        let svg = drawing("t", &[v], &scale());
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert!(svg.contains("a &amp; b") && svg.contains("D = 0.5") && svg.contains(">top<"));
        // 50 m over the width between the margins: 10 m of height is a fifth of it
        let s = (WIDTH - 2.0 * MARGIN) / 50.0;
        let ys: Vec<f64> = svg
            .match_indices("<line x1=\"40.0\" y1=\"")
            .map(|(i, m)| svg[i + m.len()..].split('"').next().unwrap().parse().unwrap())
            .take(2)
            .collect();
        assert_eq!(ys.len(), 2);
        assert!(((ys[0] - ys[1]).abs() - 10.0 * s).abs() < 0.2, "{ys:?}");
        assert_eq!(nice(11.88), 10.0);
        assert_eq!(nice(0.3), 0.2);
        // nothing finite to draw: no view, still a valid SVG
        let empty = View { title: "e".into(), axes: (0, 1), lines: vec![], marks: vec![] };
        assert!(drawing("t", &[empty], &scale()).ends_with("</svg>"));
    }
}
