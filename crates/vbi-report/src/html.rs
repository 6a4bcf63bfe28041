//! A self-contained HTML page from a report's Markdown (headings, paragraphs, tables) with its
//! plots inline (SVG, no network, no script).
//!
//! Only the Markdown a report here writes is understood: `#`/`##`/`###` headings, `|`-tables
//! (the row above the `|---` separator as the header, cells of numbers kept on one line),
//! `* ` lists, paragraphs, `code` and **bold**, and figures: a line `![caption](file)` whose file
//! is one of the page's [`Figure`]s becomes that SVG inline (the Markdown shows
//! the file beside it, the page stands alone); figures no line names follow at the end. Everything
//! else is escaped text. Print CSS gives A4 pages.

/// A figure of a page: the file it is also written to, its caption, the SVG.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The file name (as the Markdown names it).
    pub file: String,
    /// The caption.
    pub caption: String,
    /// The SVG.
    pub svg: String,
}

/// A figure's SVG element (any XML prologue dropped) in a `<figure>` named by its caption.
fn figure(f: &Figure) -> String {
    let svg = f.svg.trim_start_matches(|c| c != '<').split_once("<svg").map(|(_, r)| format!("<svg{r}")).unwrap_or_else(|| f.svg.clone());
    // the SVG carries its own title: the caption is the figure's name for tools, not shown twice
    format!("<figure title=\"{}\">\n{svg}\n</figure>\n", escape(&f.caption).replace('"', "&quot;"))
}

/// A Markdown image line `![caption](file)`: the file.
fn image(line: &str) -> Option<&str> {
    let rest = line.trim().strip_prefix("![")?;
    let (_, r) = rest.split_once("](")?;
    r.strip_suffix(')')
}

/// Escape text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Inline Markdown of a report: `code` and **bold**, the rest escaped.
fn inline(s: &str) -> String {
    let mut out = String::new();
    let (mut code, mut bold) = (false, false);
    let mut rest = s;
    while let Some(k) = rest.find(['`', '*']) {
        out += &escape(&rest[..k]);
        if rest[k..].starts_with('`') {
            out += if code { "</code>" } else { "<code>" };
            code = !code;
            rest = &rest[k + 1..];
        } else if rest[k..].starts_with("**") {
            out += if bold { "</strong>" } else { "<strong>" };
            bold = !bold;
            rest = &rest[k + 2..];
        } else {
            out += "*";
            rest = &rest[k + 1..];
        }
    }
    out += &escape(rest);
    // an unpaired marker (a literal) closes at the end
    if code {
        out += "</code>";
    }
    if bold {
        out += "</strong>";
    }
    out
}

/// Whether a table cell holds numbers only (it must not wrap).
fn numeric(c: &str) -> bool {
    !c.is_empty()
        && c.chars().all(|x| x.is_ascii_digit() || " .,-+e/±%∞—>".contains(x))
        && c.chars().any(|x| x.is_ascii_digit() || x == '∞')
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1200px;margin:auto;padding:0 8px}\
.t{overflow-x:auto}table{border-collapse:collapse;margin:6px 0}\
td,th{border:1px solid #999;padding:2px 6px;text-align:left;vertical-align:top}\
th{background:#eee}td.n{text-align:right;white-space:nowrap}\
svg{max-width:100%;height:auto}code{font-size:90%}\
figure{margin:12px 0}\
@page{size:A4;margin:12mm}\
@media print{body{max-width:none}table{font-size:8pt}h2{break-after:avoid}figure{break-inside:avoid}.t{overflow:visible}}";

/// The page: `md` converted (headings, paragraphs, lists, tables with their header row as
/// `<th>`, figures where a line names them), then the figures no line names; print CSS for A4.
pub fn page(title: &str, md: &str, figures: &[Figure]) -> String {
    let mut placed = vec![false; figures.len()];
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>\n",
        escape(title)
    );
    let (mut in_table, mut in_list) = (false, false);
    let lines: Vec<&str> = md.lines().collect();
    for (k, line) in lines.iter().enumerate() {
        if !line.starts_with('|') && in_table {
            h += "</tbody></table></div>\n";
            in_table = false;
        }
        if !line.starts_with("* ") && in_list {
            h += "</ul>\n";
            in_list = false;
        }
        if let Some(k) = image(line).and_then(|file| figures.iter().position(|f| f.file == file)) {
            h += &figure(&figures[k]);
            placed[k] = true;
        } else if let Some(t) = line.strip_prefix("### ") {
            h += &format!("<h3>{}</h3>\n", inline(t));
        } else if let Some(t) = line.strip_prefix("## ") {
            h += &format!("<h2>{}</h2>\n", inline(t));
        } else if let Some(t) = line.strip_prefix("# ") {
            h += &format!("<h1>{}</h1>\n", inline(t));
        } else if line.starts_with('|') {
            if line.starts_with("|---") {
                continue;
            }
            let header = lines.get(k + 1).is_some_and(|n| n.starts_with("|---"));
            if !in_table {
                h += "<div class=\"t\"><table>";
                in_table = true;
            }
            h += if header { "<thead><tr>" } else { "<tr>" };
            for c in line.trim_matches('|').split('|') {
                let c = c.trim();
                h += &if header {
                    format!("<th>{}</th>", inline(c))
                } else if numeric(c) {
                    format!("<td class=\"n\">{}</td>", inline(c))
                } else {
                    format!("<td>{}</td>", inline(c))
                };
            }
            h += if header { "</tr></thead><tbody>\n" } else { "</tr>\n" };
        } else if let Some(t) = line.strip_prefix("* ") {
            if !in_list {
                h += "<ul>\n";
                in_list = true;
            }
            h += &format!("<li>{}</li>\n", inline(t));
        } else if !line.trim().is_empty() {
            h += &format!("<p>{}</p>\n", inline(line));
        }
    }
    if in_table {
        h += "</tbody></table></div>\n";
    }
    if in_list {
        h += "</ul>\n";
    }
    for (f, _) in figures.iter().zip(&placed).filter(|(_, p)| !**p) {
        h += &figure(f);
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
        let fig = |file: &str, caption: &str| super::Figure { file: file.into(), caption: caption.into(), svg: svg.clone() };
        let md = format!("{md}\n![the first](a.svg)\n");
        let h = super::page("T<", &md, &[fig("b.svg", "plot"), fig("a.svg", "first")]);
        assert!(h.contains("<title>T&lt;</title>") && h.contains("<h1>A &amp; B</h1>"));
        // the row above the separator is the header; numbers do not wrap
        assert!(h.contains("<table><thead><tr><th>a</th><th>&lt;b&gt;</th></tr></thead><tbody>\n<tr><td class=\"n\">1</td><td class=\"n\">2</td></tr>\n</tbody></table>"), "{h}");
        assert!(h.contains("<p>text &lt;x&gt;</p>") && !h.contains("<?xml"));
        // a figure where its line names it, the others at the end
        let (a, b) = (h.find("<figure title=\"first\">\n<svg width=\"1\"></svg>").unwrap(), h.find("<figure title=\"plot\">").unwrap());
        assert!(h.find("<p>text").unwrap() < a && a < b && !h.contains("![") && h.matches("<figure ").count() == 2, "{h}");
    }

    #[test]
    fn markdown_leftovers_become_markup() {
        let md = "## Part\n\n* a `file.svg` and **bold** and 2 * 3\n* b\n\nafter `x";
        let h = super::page("t", md, &[]);
        assert!(h.contains("<h2>Part</h2>"), "{h}");
        assert!(h.contains("<ul>\n<li>a <code>file.svg</code> and <strong>bold</strong> and 2 * 3</li>\n<li>b</li>\n</ul>"), "{h}");
        assert!(h.contains("<p>after <code>x</code></p>") && !h.contains('`'), "{h}");
    }
}
