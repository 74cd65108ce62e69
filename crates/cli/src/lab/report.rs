//! `index.html`: one self-contained page — settings, the reference, the table,
//! the grid, the convergence plot and every image, embedded as base64 data
//! URIs — readable offline, with no script and no external resource.

use std::fmt::Write;

use super::files::base64;

/// One strategy's pictures.
pub struct Figure {
    /// The caption (the strategy's name).
    pub caption: String,
    /// Its render as PNG bytes.
    pub render_png: Vec<u8>,
    /// Its error heat map as PNG bytes.
    pub error_png: Option<Vec<u8>>,
}

/// What the page shows.
pub struct Report {
    /// The page's heading.
    pub title: String,
    /// Settings as (name, value) lines.
    pub facts: Vec<(String, String)>,
    /// Sentences shown as notes (the reference's origin, definitions).
    pub notes: Vec<String>,
    /// The table as HTML ([`super::table::html`]).
    pub table_html: String,
    /// `grid.png`.
    pub grid_png: Option<Vec<u8>>,
    /// `convergence.svg`.
    pub convergence_svg: Option<String>,
    /// The reference as PNG bytes.
    pub reference_png: Option<Vec<u8>>,
    /// One per strategy.
    pub figures: Vec<Figure>,
}

/// `text` with `&`, `<`, `>`, `"` and `'` escaped for HTML.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!("data:{mime};base64,{}", base64(bytes))
}

fn img(mime: &str, bytes: &[u8], alt: &str) -> String {
    format!(
        "<img src=\"{}\" alt=\"{}\">",
        data_uri(mime, bytes),
        escape(alt)
    )
}

const STYLE: &str = "body{font-family:sans-serif;margin:2em;color:#222;max-width:1400px}\
table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #bbb;padding:.3em .6em;text-align:right;white-space:nowrap}\
th:first-child,td:first-child{text-align:left}tr.best{background:#e6f4e6}\
img{image-rendering:pixelated;max-width:100%}figure{display:inline-block;margin:0 1em 1em 0;vertical-align:top}\
figcaption{font-weight:bold}.scroll{overflow-x:auto}.scroll img{max-width:none}.note{color:#555}dt{font-weight:bold;float:left;clear:left;width:11em}dd{margin-left:12em}";

/// The page.
pub fn html(report: &Report) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n<dl>\n",
        escape(&report.title),
        escape(&report.title)
    );
    for (name, value) in &report.facts {
        let _ = writeln!(out, "<dt>{}</dt><dd>{}</dd>", escape(name), escape(value));
    }
    out.push_str("</dl>\n");
    for note in &report.notes {
        let _ = writeln!(out, "<p class=\"note\">{}</p>", escape(note));
    }
    let _ = writeln!(
        out,
        "<h2>Table</h2>\n<div class=\"scroll\">\n{}</div>",
        report.table_html
    );
    if let Some(png) = &report.grid_png {
        let _ = writeln!(
            out,
            "<h2>Side by side</h2>\n<p class=\"note\">Top: the renders; below: each pixel's relMSE \
             against the reference on one shared logarithmic scale (the colour bar).</p>\n\
             <div class=\"scroll\">{}</div>",
            img("image/png", png, "all strategies side by side")
        );
    }
    if let Some(svg) = &report.convergence_svg {
        let _ = writeln!(
            out,
            "<h2>Convergence</h2>\n<p class=\"note\">One progressive render per strategy, measured at \
             1, 2, 4, … spp; an unbiased estimator follows the dashed guide's slope.</p>\n{}",
            img("image/svg+xml", svg.as_bytes(), "convergence plot")
        );
    }
    out.push_str("<h2>Images</h2>\n");
    if let Some(png) = &report.reference_png {
        let _ = writeln!(
            out,
            "<figure>{}<figcaption>reference</figcaption></figure>",
            img("image/png", png, "reference")
        );
    }
    for figure in &report.figures {
        let _ = write!(
            out,
            "<figure>{}",
            img("image/png", &figure.render_png, &figure.caption)
        );
        if let Some(error) = &figure.error_png {
            let _ = write!(
                out,
                "<br>{}",
                img(
                    "image/png",
                    error,
                    &format!("{} relMSE heat map", figure.caption)
                )
            );
        }
        let _ = writeln!(
            out,
            "<figcaption>{}</figcaption></figure>",
            escape(&figure.caption)
        );
    }
    out.push_str("</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn page_is_self_contained_and_escaped() {
        let report = Report {
            title: "a <b> & c".into(),
            facts: vec![("scene".into(), "x\"y".into())],
            notes: vec!["note".into()],
            table_html: "<table></table>".into(),
            grid_png: Some(vec![1, 2, 3]),
            convergence_svg: Some("<svg/>".into()),
            reference_png: None,
            figures: vec![Figure {
                caption: "mis".into(),
                render_png: vec![0],
                error_png: Some(vec![0]),
            }],
        };
        let page = html(&report);
        assert!(page.contains("a &lt;b&gt; &amp; c"));
        assert!(page.contains("x&quot;y"));
        assert!(page.contains("data:image/png;base64,AQID"));
        assert!(page.contains("data:image/svg+xml;base64,"));
        assert!(!page.contains("src=\"http"));
    }
}
