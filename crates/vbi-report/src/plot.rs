//! Minimal SVG line plots (no font or system dependencies).
use std::fmt::Write;

/// One series.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// x values.
    pub x: &'a [f64],
    /// y values.
    pub y: &'a [f64],
}

const COLORS: [&str; 6] = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"];

fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let span = (hi - lo).max(1e-300);
    let raw = span / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut v = Vec::new();
    while t <= hi + 1e-9 * step {
        v.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    v
}

/// The plot frame: size, margins and the data ranges mapped onto it.
struct Frame {
    w: f64,
    h: f64,
    ml: f64,
    mr: f64,
    mt: f64,
    mb: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    fn new(series: &[Series]) -> Self {
        let finite = |v: &&f64| v.is_finite();
        let range = |vals: &mut dyn Iterator<Item = &f64>| {
            vals.filter(finite).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)))
        };
        let (mut x0, mut x1) = range(&mut series.iter().flat_map(|s| s.x.iter()));
        let (mut y0, mut y1) = range(&mut series.iter().flat_map(|s| s.y.iter()));
        if !x0.is_finite() {
            (x0, x1) = (0.0, 1.0);
        }
        if !y0.is_finite() {
            (y0, y1) = (0.0, 1.0);
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        if y1 <= y0 {
            let d = y0.abs().max(1e-12);
            y0 -= d;
            y1 += d;
        }
        let pad = 0.05 * (y1 - y0);
        Self { w: 900.0, h: 420.0, ml: 80.0, mr: 20.0, mt: 40.0, mb: 50.0, x: (x0, x1), y: (y0 - pad, y1 + pad) }
    }
    fn px(&self, x: f64) -> f64 {
        self.ml + (x - self.x.0) / (self.x.1 - self.x.0) * (self.w - self.ml - self.mr)
    }
    fn py(&self, y: f64) -> f64 {
        self.h - self.mb - (y - self.y.0) / (self.y.1 - self.y.0) * (self.h - self.mt - self.mb)
    }

    /// Grid lines with tick labels, the frame, the title and the axis labels.
    fn axes(&self, s: &mut String, title: &str, xlabel: &str, ylabel: &str) {
        let Frame { w, h, ml, mr, mt, mb, .. } = *self;
        let _ = writeln!(s, r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#, w / 2.0, esc(title));
        for t in nice_ticks(self.x.0, self.x.1, 8) {
            let _ = writeln!(
                s,
                r##"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#ddd"/><text x="{0}" y="{3}" text-anchor="middle">{4}</text>"##,
                self.px(t),
                mt,
                h - mb,
                h - mb + 16.0,
                fmt_tick(t)
            );
        }
        for t in nice_ticks(self.y.0, self.y.1, 6) {
            let _ = writeln!(
                s,
                r##"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}" stroke="#ddd"/><text x="{3}" y="{4}" text-anchor="end">{5}</text>"##,
                self.py(t),
                ml,
                w - mr,
                ml - 6.0,
                self.py(t) + 4.0,
                fmt_tick(t)
            );
        }
        let _ = writeln!(s, r##"<rect x="{ml}" y="{mt}" width="{}" height="{}" fill="none" stroke="#333"/>"##, w - ml - mr, h - mt - mb);
        let _ = writeln!(s, r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#, (ml + w - mr) / 2.0, h - 12.0, esc(xlabel));
        let ym = (mt + h - mb) / 2.0;
        let _ = writeln!(s, r#"<text x="18" y="{ym}" text-anchor="middle" transform="rotate(-90 18 {ym})">{}</text>"#, esc(ylabel));
    }

    /// One series as a path (decimated to at most ~4000 points) with its legend entry.
    fn series(&self, s: &mut String, k: usize, se: &Series) {
        let c = COLORS[k % COLORS.len()];
        let mut d = String::new();
        let n = se.x.len().min(se.y.len());
        let stride = (n / 4000).max(1);
        let mut first = true;
        for i in (0..n).step_by(stride) {
            if se.x[i].is_finite() && se.y[i].is_finite() {
                let _ = write!(d, "{}{:.2},{:.2} ", if first { "M" } else { "L" }, self.px(se.x[i]), self.py(se.y[i]));
                first = false;
            }
        }
        let _ = writeln!(s, r#"<path d="{d}" fill="none" stroke="{c}" stroke-width="1.3"/>"#);
        let (ly, right) = (self.mt + 16.0 + 16.0 * k as f64, self.w - self.mr);
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{ly}" x2="{}" y2="{ly}" stroke="{c}" stroke-width="2"/><text x="{}" y="{}">{}</text>"#,
            right - 200.0,
            right - 175.0,
            right - 170.0,
            ly + 4.0,
            esc(se.label)
        );
    }
}

/// Render series to an SVG string.
pub fn svg(title: &str, xlabel: &str, ylabel: &str, series: &[Series]) -> String {
    let f = Frame::new(series);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#,
        w = f.w,
        h = f.h
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    f.axes(&mut s, title, xlabel, ylabel);
    for (k, se) in series.iter().enumerate() {
        f.series(&mut s, k, se);
    }
    s.push_str("</svg>\n");
    s
}

fn fmt_tick(t: f64) -> String {
    if t == 0.0 {
        "0".into()
    } else if t.abs() >= 1e4 || t.abs() < 1e-3 {
        format!("{t:.1e}")
    } else {
        let s = format!("{t:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// A matrix as a grey-scale heat map (0 white … 1 black), values written in the cells: for MAC
/// matrices (`m[row][column]`, rows listed top-down).
pub fn heatmap(title: &str, xlabel: &str, ylabel: &str, m: &[Vec<f64>]) -> String {
    let (rows, cols) = (m.len(), m.first().map_or(0, Vec::len));
    let cell = 48.0;
    let (ml, mt) = (90.0, 50.0);
    let (w, h) = (ml + cell * cols as f64 + 20.0, mt + cell * rows as f64 + 50.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(s, r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#, w / 2.0, esc(title));
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            let g = (255.0 * (1.0 - v.clamp(0.0, 1.0))).round() as u8;
            let (x, y) = (ml + cell * j as f64, mt + cell * i as f64);
            let ink = if g < 128 { "white" } else { "black" };
            let _ = writeln!(
                s,
                r##"<rect x="{x}" y="{y}" width="{cell}" height="{cell}" fill="rgb({g},{g},{g})" stroke="#999"/><text x="{}" y="{}" text-anchor="middle" fill="{ink}">{:.2}</text>"##,
                x + cell / 2.0,
                y + cell / 2.0 + 4.0,
                v
            );
        }
        let _ = writeln!(s, r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#, ml - 6.0, mt + cell * (i as f64 + 0.5) + 4.0, i + 1);
    }
    for j in 0..cols {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            ml + cell * (j as f64 + 0.5),
            mt + cell * rows as f64 + 16.0,
            j + 1
        );
    }
    let _ = writeln!(s, r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#, ml + cell * cols as f64 / 2.0, h - 10.0, esc(xlabel));
    let ym = mt + cell * rows as f64 / 2.0;
    let _ = writeln!(s, r#"<text x="18" y="{ym}" text-anchor="middle" transform="rotate(-90 18 {ym})">{}</text>"#, esc(ylabel));
    s.push_str("</svg>\n");
    s
}
