//! Charts through `plotters` (SVG backend, text as SVG `<text>`: no fonts, no network): histograms,
//! bar charts and multi-series line plots, each returned as one self-contained SVG string.
use plotters::prelude::*;

pub(crate) const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// The largest magnitude drawn: the axes scale ranges by small factors and compute ticks over
/// them, which for values near `f64::MAX` overflows to ∞ (plotters' tick search then never ends:
/// a mix of 1e308 trains a day hung the report). Larger values are left out of the range.
const DRAWABLE: f64 = 1e150;

/// Whether a value can be drawn (finite, below [`DRAWABLE`]).
pub(crate) fn drawable(x: f64) -> bool {
    x.is_finite() && x.abs() < DRAWABLE
}

pub(crate) fn finite_range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| drawable(*x)) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        return (lo - 0.5, hi + 0.5);
    }
    (lo, hi)
}

/// A histogram: bars of `counts` over the bins `edges` (len = counts + 1); `threshold` draws a
/// vertical marker (e.g. a cut-off limit) with its label.
pub fn histogram(title: &str, xlabel: &str, ylabel: &str, edges: &[f64], counts: &[f64], threshold: Option<(f64, &str)>) -> String {
    let mut s = String::new();
    'draw: {
        let root = SVGBackend::with_string(&mut s, (720, 400)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (x0, x1) = finite_range(edges.iter().copied().chain(threshold.map(|t| t.0)));
        let ymax = counts.iter().copied().filter(|c| drawable(*c)).fold(0.0f64, f64::max).max(1e-12) * 1.1;
        let Ok(mut ch) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1 * 1.02 + 1e-12, 0.0..ymax)
        else {
            break 'draw;
        };
        let _ = ch.configure_mesh().x_desc(xlabel).y_desc(ylabel).draw();
        let _ = ch
            .draw_series(edges.windows(2).zip(counts).map(|(e, c)| Rectangle::new([(e[0], 0.0), (e[1], *c)], COLORS[0].mix(0.7).filled())));
        if let Some((t, label)) = threshold {
            let _ = ch
                .draw_series(LineSeries::new([(t, 0.0), (t, ymax)], COLORS[3].stroke_width(2)))
                .map(|l| l.label(label).legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], COLORS[3])));
            let _ = ch.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw();
        }
        let _ = root.present();
    }
    s
}

/// A bar chart of labelled values, on a log scale when `log` and some value is > 0; a zero value
/// is shown as `0` at the baseline (it has a bar of no height, not no bar); `reference` draws a
/// horizontal line with its label (e.g. D = 1), inside the range.
pub fn bars(title: &str, ylabel: &str, labels: &[String], values: &[f64], log: bool, reference: Option<(f64, &str)>) -> String {
    let mut s = String::new();
    'draw: {
        let root = SVGBackend::with_string(&mut s, (720, 420)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let n = labels.len().max(1);
        let pos: Vec<f64> = values.iter().copied().filter(|v| *v > 0.0 && v.is_finite()).collect();
        let draw_log = log && !pos.is_empty();
        let fmt_label = |x: &f64| {
            let i = x.floor() as usize;
            if *x - x.floor() > 0.3 && *x - x.floor() < 0.7 {
                labels.get(i).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let refv = reference.map(|r| r.0).filter(|v| drawable(*v) && (!log || *v > 0.0));
        if draw_log {
            let (lo, hi) = finite_range(pos.iter().copied().chain(refv));
            let Ok(mut ch) = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(60)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..n as f64, (lo / 3.0..hi * 3.0).log_scale())
            else {
                break 'draw;
            };
            let _ = ch.configure_mesh().disable_x_mesh().x_labels(2 * n + 1).x_label_formatter(&fmt_label).y_desc(ylabel).draw();
            let _ =
                ch.draw_series(
                    values.iter().enumerate().filter(|(_, v)| **v > 0.0).map(|(i, v)| {
                        Rectangle::new([(i as f64 + 0.15, lo / 3.0), (i as f64 + 0.85, *v)], COLORS[i % COLORS.len()].filled())
                    }),
                );
            zeros(&mut ch, values, lo / 3.0 * 1.4);
            reference_line(&mut ch, reference, n, hi * 3.0);
        } else {
            let (_, hi) = finite_range(values.iter().copied().chain([0.0]).chain(refv));
            let Ok(mut ch) = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(60)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..n as f64, 0.0..hi * 1.1 + 1e-300)
            else {
                break 'draw;
            };
            let _ = ch.configure_mesh().disable_x_mesh().x_labels(2 * n + 1).x_label_formatter(&fmt_label).y_desc(ylabel).draw();
            let _ = ch.draw_series(
                values
                    .iter()
                    .enumerate()
                    .map(|(i, v)| Rectangle::new([(i as f64 + 0.15, 0.0), (i as f64 + 0.85, *v)], COLORS[i % COLORS.len()].filled())),
            );
            zeros(&mut ch, values, 0.02 * hi);
            reference_line(&mut ch, reference, n, hi * 1.1);
        }
        let _ = root.present();
    }
    s
}

type Bars<'a, Y> = ChartContext<'a, SVGBackend<'a>, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>;

/// `0` over the baseline of every zero bar.
fn zeros<Y: Ranged<ValueType = f64>>(ch: &mut Bars<'_, Y>, values: &[f64], at: f64) {
    let _ = ch.draw_series(
        values.iter().enumerate().filter(|(_, v)| **v == 0.0).map(|(i, _)| Text::new("0", (i as f64 + 0.45, at), ("sans-serif", 14))),
    );
}

/// The reference line and its label, when inside the range (below `top`).
fn reference_line<Y: Ranged<ValueType = f64>>(ch: &mut Bars<'_, Y>, reference: Option<(f64, &str)>, n: usize, top: f64) {
    let Some((v, label)) = reference.filter(|r| drawable(r.0) && r.0 < top) else { return };
    let _ = ch.draw_series(LineSeries::new([(0.0, v), (n as f64, v)], COLORS[3].stroke_width(2)));
    let _ = ch.draw_series([Text::new(label.to_string(), (n as f64 - 0.6, v), ("sans-serif", 13).into_font().color(&COLORS[3]))]);
}

/// A long series thinned to ≤ 4000 points keeping each bucket's extremes (peaks stay visible).
pub(crate) fn thin(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    let bucket = (n / 2000).max(1);
    let mut pts = Vec::with_capacity(2 * n / bucket + 2);
    for b in (0..n).step_by(bucket) {
        let e = (b + bucket).min(n);
        let (mut imin, mut imax) = (b, b);
        for i in b..e {
            if y[i] < y[imin] {
                imin = i;
            }
            if y[i] > y[imax] {
                imax = i;
            }
        }
        let (a, bb) = if imin < imax { (imin, imax) } else { (imax, imin) };
        pts.push((x[a], y[a]));
        if bb != a {
            pts.push((x[bb], y[bb]));
        }
    }
    pts
}

/// Several (x, y) series on one plot, with a legend; long series are thinned to ≤ 4000 points
/// keeping each bucket's extremes (peaks stay visible).
pub fn lines(title: &str, xlabel: &str, ylabel: &str, series: &[(&str, &[f64], &[f64])]) -> String {
    let mut s = String::new();
    'draw: {
        let root = SVGBackend::with_string(&mut s, (900, 420)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (x0, x1) = finite_range(series.iter().flat_map(|(_, x, _)| x.iter().copied()));
        let (y0, y1) = finite_range(series.iter().flat_map(|(_, _, y)| y.iter().copied()));
        let pad = 0.05 * (y1 - y0);
        let Ok(mut ch) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0 - pad..y1 + pad)
        else {
            break 'draw;
        };
        let _ = ch.configure_mesh().x_desc(xlabel).y_desc(ylabel).draw();
        for (k, (label, x, y)) in series.iter().enumerate() {
            let c = COLORS[k % COLORS.len()];
            let pts = thin(x, y);
            let _ = ch
                .draw_series(LineSeries::new(pts, c.stroke_width(1)))
                .map(|l| l.label(*label).legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c)));
        }
        let _ = ch.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw();
        let _ = root.present();
    }
    s
}

/// The label of a horizontal-bar chart's y tick: row `k` (top-down, `n` rows, row k's bar
/// centred at y = n − k − 0.5) where the tick is at a row's centre, else nothing.
fn row_label(y: &f64, n: usize, name: impl Fn(usize) -> Option<String>) -> String {
    let k = (n as f64 - y - 0.5).round();
    if (n as f64 - y - 0.5 - k).abs() < 0.2 && k >= 0.0 {
        name(k as usize).unwrap_or_default()
    } else {
        String::new()
    }
}

/// A tornado chart: one horizontal bar per row from its low to its high value (a one-sided row has
/// low = the base) on a log axis, the base value as a vertical line, the rows top-down in the
/// order given (largest first, as a tornado is read); rows with no positive value are left out.
pub fn tornado(title: &str, xlabel: &str, base: f64, rows: &[(String, f64, f64)]) -> String {
    let mut s = String::new();
    let rows: Vec<&(String, f64, f64)> = rows.iter().filter(|r| drawable(r.1.max(r.2)) && r.1.max(r.2) > 0.0).collect();
    'draw: {
        let h = 80 + 28 * rows.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut s, (900, h)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let pos = rows.iter().flat_map(|r| [r.1, r.2]).chain([base]).filter(|v| *v > 0.0 && drawable(*v));
        let (lo, hi) = finite_range(pos);
        let (lo, hi) = (lo / 1.5, hi * 1.5);
        let n = rows.len().max(1);
        let name = |y: &f64| row_label(y, n, |k| rows.get(k).map(|r| r.0.clone()));
        let Ok(mut ch) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(260)
            .build_cartesian_2d((lo..hi).log_scale(), 0.0..n as f64)
        else {
            break 'draw;
        };
        let _ = ch.configure_mesh().disable_y_mesh().y_labels(4 * n + 1).y_label_formatter(&name).x_desc(xlabel).draw();
        let _ = ch.draw_series(rows.iter().enumerate().map(|(i, r)| {
            let y = n as f64 - i as f64 - 1.0;
            let (a, b) = (r.1.max(lo), r.2.max(lo));
            Rectangle::new([(a.min(b), y + 0.2), (a.max(b), y + 0.8)], COLORS[0].mix(0.75).filled())
        }));
        if base > 0.0 && drawable(base) {
            let _ = ch.draw_series(LineSeries::new([(base, 0.0), (base, n as f64)], COLORS[3].stroke_width(2)));
        }
        let _ = root.present();
    }
    s
}

/// Intervals on a log axis, one row each top-down in the order given: a bar from `lo` to `hi`
/// with a tick at `mid` (e.g. P5, P50, P95 of a damage); values ≤ 0 drawn at the axis' left end
/// (a zero damage); `reference` a vertical line with its label (e.g. D = 1) inside the range.
pub fn intervals(title: &str, xlabel: &str, rows: &[(String, f64, f64, f64)], reference: Option<(f64, &str)>) -> String {
    let mut s = String::new();
    'draw: {
        let h = 90 + 30 * rows.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut s, (900, h)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let pos = rows.iter().flat_map(|r| [r.1, r.2, r.3]).chain(reference.map(|r| r.0)).filter(|v| *v > 0.0 && drawable(*v));
        let (lo, hi) = finite_range(pos);
        let (lo, hi) = (lo / 3.0, hi * 3.0);
        let n = rows.len().max(1);
        let name = |y: &f64| row_label(y, n, |k| rows.get(k).map(|r| r.0.clone()));
        let Ok(mut ch) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(200)
            .build_cartesian_2d((lo..hi).log_scale(), 0.0..n as f64)
        else {
            break 'draw;
        };
        let _ = ch.configure_mesh().disable_y_mesh().y_labels(4 * n + 1).y_label_formatter(&name).x_desc(xlabel).draw();
        let at = |v: f64| if v > 0.0 && drawable(v) { v.clamp(lo, hi) } else { lo };
        let _ = ch.draw_series(rows.iter().enumerate().map(|(i, r)| {
            let y = n as f64 - i as f64 - 1.0;
            Rectangle::new([(at(r.1), y + 0.3), (at(r.3).max(at(r.1) * 1.02), y + 0.7)], COLORS[0].mix(0.6).filled())
        }));
        let _ = ch.draw_series(rows.iter().enumerate().map(|(i, r)| {
            let y = n as f64 - i as f64 - 1.0;
            PathElement::new([(at(r.2), y + 0.15), (at(r.2), y + 0.85)], BLACK.stroke_width(3))
        }));
        if let Some((v, label)) = reference.filter(|r| r.0 > lo && r.0 < hi) {
            let _ = ch.draw_series(LineSeries::new([(v, 0.0), (v, n as f64)], COLORS[3].stroke_width(2)));
            let _ =
                ch.draw_series([Text::new(label.to_string(), (v * 1.1, n as f64 - 0.2), ("sans-serif", 13).into_font().color(&COLORS[3]))]);
        }
        let _ = root.present();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f` finishes within a few seconds (a hung axis computation fails the test, not CI).
    fn finishes(f: impl FnOnce() -> String + Send + 'static) -> String {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(f());
        });
        rx.recv_timeout(std::time::Duration::from_secs(20)).expect("the chart was drawn in time")
    }

    #[test]
    fn huge_and_non_finite_values_do_not_hang_the_axes() {
        let huge = [1e308, f64::MAX, 3.0, f64::NAN, f64::INFINITY];
        let s = finishes(move || bars("b", "D", &["a", "b", "c", "d", "e"].map(String::from), &huge, true, Some((1.0, "D = 1"))));
        assert!(s.contains("<svg"));
        let s = finishes(move || bars("b", "D", &["a", "b", "c", "d", "e"].map(String::from), &huge, false, None));
        assert!(s.contains("<svg"));
        let s =
            finishes(|| intervals("i", "D", &[("a".into(), 0.0, 1e308, f64::NAN), ("b".into(), 1e-3, 1e-2, 0.1)], Some((1.0, "D = 1"))));
        assert!(s.contains("<svg") && s.contains("D = 1"));
        let s = finishes(|| histogram("h", "x", "n", &[0.0, 1e308, f64::MAX], &[1e308, 2.0], Some((1e308, "cut"))));
        assert!(s.contains("<svg"));
        let s = finishes(|| {
            let (x, y) = (vec![0.0, 1.0, 2.0], vec![1e308, f64::NAN, -f64::MAX]);
            lines("l", "t", "y", &[("s", &x, &y)])
        });
        assert!(s.contains("<svg"));
    }
}
