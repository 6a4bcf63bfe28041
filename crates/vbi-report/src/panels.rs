//! Charts of several panels in one SVG (plotters, as [`crate::charts`]): a count spectrum on a
//! log axis with curves and markers over it beside the share of a total per bin, and small
//! multiples (one line plot per series, on a common y range). Legends sit in a row above the
//! panels, never on the data.
use crate::charts::{drawable, finite_range, COLORS};
use plotters::coord::Shift;
use plotters::prelude::*;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Rows of legend entries (colour swatch and text) across the top of `area` from (`x0`, `y`),
/// a new row where the next entry would pass `width`; returns the rows used.
fn legend_rows(area: &Area, entries: &[(String, RGBColor)], x0: i32, y: i32, width: i32) -> i32 {
    let (mut x, mut row) = (x0, 0);
    for (label, c) in entries {
        let w = 26 + 7 * label.chars().count() as i32;
        if x > x0 && x + w > width {
            (x, row) = (x0, row + 1);
        }
        let yy = y + 20 * row;
        let _ = area.draw(&Rectangle::new([(x, yy - 5), (x + 14, yy + 5)], c.filled()));
        let _ = area.draw(&Text::new(label.clone(), (x + 18, yy - 7), ("sans-serif", 13)));
        x += w;
    }
    row + 1
}

/// A log axis' tick label: `1e9`, or the plain number between 0.01 and 10⁴.
fn log_label(v: &f64) -> String {
    if (1e-2..1e4).contains(v) {
        format!("{v}")
    } else {
        format!("{v:.0e}")
    }
}

/// What a spectrum chart shows (see [`spectrum`]).
pub struct Spectrum<'a> {
    /// Title of the whole chart.
    pub title: &'a str,
    /// The x quantity (e.g. "stress range (MPa)").
    pub xlabel: &'a str,
    /// The count quantity (e.g. "cycles in 100 years").
    pub count_label: &'a str,
    /// Bin edges (len = counts + 1).
    pub edges: &'a [f64],
    /// Counts per bin.
    pub counts: &'a [f64],
    /// Curves over the spectrum on the same axes (label, (x, count) points), e.g. S-N curves.
    pub curves: &'a [(String, Vec<(f64, f64)>)],
    /// Vertical markers (x, label), e.g. cut-off limits.
    pub markers: &'a [(f64, String)],
    /// The right panel's quantity (e.g. "share of the damage (%)").
    pub share_label: &'a str,
    /// Series of the right panel, per bin (label, values).
    pub shares: &'a [(String, Vec<f64>)],
}

/// Left: the counts per bin as bars on a log axis (empty bins drawn as nothing), the curves over
/// them, the markers as vertical lines; right: each share series per bin as bars side by side. One
/// SVG, 1100 × 440.
pub fn spectrum(s: &Spectrum) -> String {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (1100, 440)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let _ = root.draw(&Text::new(s.title.to_string(), (10, 6), ("sans-serif", 17)));
        let mut legend: Vec<(String, RGBColor)> = vec![(s.count_label.to_string(), COLORS[0])];
        legend.extend(s.curves.iter().enumerate().map(|(k, (l, _))| (l.clone(), COLORS[(k + 1) % COLORS.len()])));
        legend.extend(s.markers.iter().enumerate().map(|(k, (_, l))| (l.clone(), COLORS[(k + 5) % COLORS.len()])));
        let rows = legend_rows(&root, &legend, 14, 40, 1090);
        let body = root.margin(36 + 20 * rows as u32, 0, 0, 0);
        let (left, right) = body.split_horizontally(640);
        spectrum_left(&left, s);
        spectrum_right(&right, s);
        let _ = root.present();
    }
    out
}

fn spectrum_left(area: &Area, s: &Spectrum) {
    let pos = |v: f64| v > 0.0 && drawable(v);
    let (_, xmax) = finite_range(s.edges.iter().copied().chain(s.markers.iter().map(|m| m.0)));
    let xmax = xmax * 1.05 + 1e-12;
    let counts: Vec<f64> = s.counts.iter().copied().filter(|c| pos(*c)).collect();
    let (clo, chi) = finite_range(counts.iter().copied());
    let (lo, hi) = if counts.is_empty() { (0.1, 10.0) } else { (clo / 3.0, chi * 30.0) };
    let Ok(mut ch) =
        ChartBuilder::on(area).margin(8).x_label_area_size(40).y_label_area_size(70).build_cartesian_2d(0.0..xmax, (lo..hi).log_scale())
    else {
        return;
    };
    let _ = ch.configure_mesh().x_desc(s.xlabel).y_desc(format!("{} (log)", s.count_label)).y_label_formatter(&log_label).draw();
    let _ = ch.draw_series(
        s.edges
            .windows(2)
            .zip(s.counts)
            .filter(|(_, c)| pos(**c))
            .map(|(e, c)| Rectangle::new([(e[0], lo), (e[1], *c)], COLORS[0].mix(0.7).filled())),
    );
    for (k, (_, pts)) in s.curves.iter().enumerate() {
        let c = COLORS[(k + 1) % COLORS.len()];
        let pts: Vec<(f64, f64)> = pts.iter().filter(|p| p.0 <= xmax && pos(p.1) && p.1 >= lo && p.1 <= hi).copied().collect();
        let _ = ch.draw_series(LineSeries::new(pts, c.stroke_width(2)));
    }
    for (k, (x, _)) in s.markers.iter().enumerate() {
        let c = COLORS[(k + 5) % COLORS.len()];
        let _ = ch.draw_series(LineSeries::new([(*x, lo), (*x, hi)], c.stroke_width(2)));
    }
}

fn spectrum_right(area: &Area, s: &Spectrum) {
    let n = s.shares.len().max(1) as f64;
    let (x0, x1) = finite_range(s.edges.iter().copied());
    let top = s.shares.iter().flat_map(|(_, v)| v.iter().copied()).filter(|v| drawable(*v)).fold(0.0, f64::max);
    let Ok(mut ch) = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1 * 1.02 + 1e-12, 0.0..(top * 1.1).max(1e-12))
    else {
        return;
    };
    let _ = ch.configure_mesh().x_desc(s.xlabel).y_desc(s.share_label).draw();
    for (k, (_, v)) in s.shares.iter().enumerate() {
        let c = COLORS[(k + 1) % COLORS.len()];
        let _ = ch.draw_series(s.edges.windows(2).zip(v).filter(|(_, v)| **v > 0.0 && drawable(**v)).map(|(e, v)| {
            let w = (e[1] - e[0]) / n;
            Rectangle::new([(e[0] + k as f64 * w, 0.0), (e[0] + (k as f64 + 1.0) * w, *v)], c.filled())
        }));
    }
}

/// Small multiples: one line plot per `(title, x, y)` panel in a grid of `cols` columns, every
/// panel on the same y range (so that panels compare), long series thinned as
/// [`crate::charts::lines`] does.
pub fn small_multiples(title: &str, xlabel: &str, ylabel: &str, panels: &[(String, &[f64], &[f64])], cols: usize) -> String {
    let cols = cols.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    let (w, h) = (1100u32, 40 + 230 * rows as u32);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let _ = root.draw(&Text::new(title.to_string(), (10, 8), ("sans-serif", 17)));
        let (y0, y1) = finite_range(panels.iter().flat_map(|(_, _, y)| y.iter().copied()));
        let pad = 0.05 * (y1 - y0);
        let (pw, ph) = (w / cols as u32, 230u32);
        for (k, (name, x, y)) in panels.iter().enumerate() {
            let (r, c) = ((k / cols) as u32, (k % cols) as u32);
            let area = root.clone().shrink(((c * pw) as i32, (36 + r * ph) as i32), (pw, ph));
            let (x0, x1) = finite_range(x.iter().copied());
            let Ok(mut ch) = ChartBuilder::on(&area)
                .caption(name, ("sans-serif", 13))
                .margin(6)
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(x0..x1, y0 - pad..y1 + pad)
            else {
                continue;
            };
            let _ = ch.configure_mesh().x_labels(5).y_labels(5).x_desc(xlabel).y_desc(ylabel).label_style(("sans-serif", 11)).draw();
            let pts = crate::charts::thin(x, y);
            let _ = ch.draw_series(LineSeries::new(pts, COLORS[0].stroke_width(1)));
        }
        let _ = root.present();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spectrum_draws_its_bars_curves_markers_and_legend() {
        let edges = [0.0, 10.0, 20.0, 30.0];
        let counts = [1e6, 0.0, 3.0];
        let curves = vec![("S-N".to_string(), vec![(10.0, 1e8), (30.0, 1e6)])];
        let markers = vec![(25.0, "Δσ_D = 25 MPa".to_string())];
        let shares = vec![("EC3".to_string(), vec![0.0, 0.0, 100.0])];
        let svg = spectrum(&Spectrum {
            title: "t",
            xlabel: "range",
            count_label: "cycles",
            edges: &edges,
            counts: &counts,
            curves: &curves,
            markers: &markers,
            share_label: "share (%)",
            shares: &shares,
        });
        assert!(svg.contains("Δσ_D = 25 MPa") && svg.contains("S-N") && svg.contains("cycles (log)"));
        // an empty bin draws no bar on the log axis (it would have no bottom)
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        let x = [0.0, 1.0, 2.0];
        let (a, b) = ([0.0, 5.0, 0.0], [0.0, -5.0, 1.0]);
        let svg = small_multiples("m", "t (s)", "σ (MPa)", &[("one".into(), &x, &a), ("two".into(), &x, &b)], 2);
        assert!(svg.contains(">\none\n<") && svg.contains(">\ntwo\n<"));
        assert_eq!(log_label(&1e9), "1e9");
        assert_eq!(log_label(&100.0), "100");
    }
}
