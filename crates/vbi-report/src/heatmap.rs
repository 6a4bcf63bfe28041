//! A matrix as a grey-scale heat map (MAC matrices), drawn as plain SVG (no font or system
//! dependencies). Line plots, histograms and bar charts are [`crate::charts`].
use std::fmt::Write;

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
