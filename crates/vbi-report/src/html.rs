//! A self-contained HTML page from a report's Markdown (headings, paragraphs, tables) with its
//! plots inline (SVG, no network, no script).
//!
//! Only the Markdown a report here writes is understood: `# ` headings, `|`-tables (the
//! `|---` separator row skipped), paragraphs; everything else is escaped text.

/// Escape text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The page: `md` converted, then each `(heading, svg)` as a section.
pub fn page(title: &str, md: &str, svgs: &[(String, String)]) -> String {
    let mut h = format!("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{}</title><style>body{{font-family:sans-serif;max-width:1200px;margin:auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:2px 6px;text-align:right}}</style></head><body>\n", escape(title));
    let mut in_table = false;
    for line in md.lines() {
        if let Some(t) = line.strip_prefix("# ") {
            h += &format!("<h1>{}</h1>\n", escape(t));
        } else if line.starts_with('|') {
            if line.starts_with("|---") {
                continue;
            }
            if !in_table {
                h += "<table>\n";
                in_table = true;
            }
            h += "<tr>";
            for c in line.trim_matches('|').split('|') {
                h += &format!("<td>{}</td>", escape(c.trim()));
            }
            h += "</tr>\n";
        } else {
            if in_table {
                h += "</table>\n";
                in_table = false;
            }
            if !line.trim().is_empty() {
                h += &format!("<p>{}</p>\n", escape(line));
            }
        }
    }
    if in_table {
        h += "</table>\n";
    }
    for (m, s) in svgs {
        h += &format!("<h2>{}</h2>\n", escape(m));
        h += s.trim_start_matches(|c| c != '<').split_once("<svg").map(|(_, r)| format!("<svg{r}")).as_deref().unwrap_or(s);
        h += "\n";
    }
    h += "</body></html>\n";
    h
}

#[cfg(test)]
mod tests {
    #[test]
    fn headings_tables_paragraphs_and_plots_become_one_escaped_page() {
        let md = "# A & B\n\n| a | <b> |\n|---|---|\n| 1 | 2 |\n\ntext <x>\n";
        let svg = "<?xml version=\"1.0\"?>\n<svg width=\"1\"></svg>".to_string();
        let h = super::page("T<", md, &[("plot".into(), svg)]);
        assert!(h.contains("<title>T&lt;</title>") && h.contains("<h1>A &amp; B</h1>"));
        assert!(h.contains("<table>\n<tr><td>a</td><td>&lt;b&gt;</td></tr>\n<tr><td>1</td><td>2</td></tr>\n</table>"));
        assert!(h.contains("<p>text &lt;x&gt;</p>") && h.contains("<h2>plot</h2>\n<svg width=\"1\"></svg>") && !h.contains("<?xml"));
    }
}
