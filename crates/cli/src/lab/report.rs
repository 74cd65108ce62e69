//! `index.html`: one self-contained page — settings, notes and warnings,
//! the tables (one per region), the convergence plots, the side-by-side grid
//! and every variant's render against the reference — with every image
//! embedded as a base64 data URI: readable offline, no external resource.
//!
//! It fits a laptop window: the figures sit in a responsive grid, images
//! shrink to their column, and the wide parts (tables, the grid picture)
//! scroll inside their own box, never the page. A small script gives each
//! render a slider (the render left of it, the reference right) and a flip
//! button against the reference, and a click on any image shows it magnified
//! (pixels kept sharp) until the next click or Escape.

use std::fmt::Write;

use super::files::base64;

/// One variant's pictures.
pub struct Figure {
    /// The caption (the variant's name).
    pub caption: String,
    /// Lines of numbers under the caption.
    pub lines: Vec<String>,
    /// Its render as PNG bytes.
    pub render_png: Vec<u8>,
    /// Its error heat map as PNG bytes.
    pub error_png: Option<Vec<u8>>,
    /// Its per-pixel variance (log scale) as PNG bytes.
    pub variance_png: Option<Vec<u8>>,
}

/// What the page shows.
pub struct Report {
    /// The page's heading.
    pub title: String,
    /// Settings as (name, value) lines.
    pub facts: Vec<(String, String)>,
    /// Sentences shown as notes (the reference's origin, definitions).
    pub notes: Vec<String>,
    /// Sentences shown as warnings (a noisy reference).
    pub warnings: Vec<String>,
    /// The heavy-tail signs, listed under one foldable line.
    pub tails: Vec<String>,
    /// Each region's heading and table ([`super::table::html`]).
    pub tables: Vec<(String, String)>,
    /// `grid.png`.
    pub grid_png: Option<Vec<u8>>,
    /// `convergence.svg`.
    pub convergence_svg: Option<String>,
    /// The reference as PNG bytes.
    pub reference_png: Option<Vec<u8>>,
    /// One per variant.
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

/// An `<img>` of `bytes` that magnifies on click.
fn img(mime: &str, bytes: &[u8], alt: &str, class: &str) -> String {
    format!(
        "<img class=\"{class}\" src=\"{}\" alt=\"{}\">",
        data_uri(mime, bytes),
        escape(alt)
    )
}

const STYLE: &str = "\
*{box-sizing:border-box}\
body{font-family:sans-serif;margin:0;color:#222;line-height:1.35}\
main{max-width:1400px;margin:0 auto;padding:1em 1.5em}\
h1{font-size:1.5em}h2{margin-top:1.6em}\
img{max-width:100%;height:auto;image-rendering:pixelated;cursor:zoom-in}\
.scroll{overflow-x:auto;max-width:100%}\
table{border-collapse:collapse;margin:.5em 0}\
th,td{border:1px solid #bbb;padding:.25em .5em;text-align:right;white-space:nowrap}\
th:first-child,td:first-child{text-align:left}\
tr.best{background:#e6f4e6}tr.tail{background:#fff3dc}\
.note{color:#555}.warning{color:#8a4b00;background:#fff3dc;padding:.4em .6em;border-radius:4px}\
dl{display:grid;grid-template-columns:max-content 1fr;gap:.2em 1em}dt{font-weight:bold}dd{margin:0}\
.cards{display:grid;grid-template-columns:repeat(auto-fill,minmax(260px,1fr));gap:1.2em}\
figure{margin:0}figcaption{font-weight:bold;margin:.3em 0}\
.lines{font-size:.85em;color:#444;margin:0 0 .4em}\
.compare{position:relative;line-height:0}\
.compare img{display:block;width:100%}\
.compare .render{position:absolute;top:0;left:0;clip-path:inset(0 50% 0 0)}\
.compare.flipped .render{visibility:hidden}\
.controls{display:flex;gap:.6em;align-items:center;margin:.3em 0}\
.controls input{flex:1;min-width:0}\
.maps{display:grid;grid-template-columns:1fr 1fr;gap:.4em}\
#zoom{position:fixed;inset:0;background:rgba(0,0,0,.85);display:flex;align-items:center;\
justify-content:center;z-index:10;cursor:zoom-out}\
#zoom[hidden]{display:none}#zoom img{max-width:96vw;max-height:96vh;cursor:zoom-out}";

/// The slider, the flip buttons and the magnifier (no external resource).
const SCRIPT: &str = "\
document.querySelectorAll('.card').forEach(function(card){\
var box=card.querySelector('.compare'),top=card.querySelector('.compare .render'),\
slider=card.querySelector('input'),flip=card.querySelector('button');\
slider.addEventListener('input',function(){top.style.clipPath='inset(0 '+(100-slider.value)+'% 0 0)';});\
flip.addEventListener('click',function(){var on=box.classList.toggle('flipped');\
flip.textContent=on?'showing the reference':'showing the render';});});\
var zoom=document.getElementById('zoom'),big=zoom.querySelector('img');\
document.querySelectorAll('main img').forEach(function(image){image.addEventListener('click',function(){\
big.src=image.src;big.alt=image.alt;\
big.style.width=Math.min(image.naturalWidth*4,window.innerWidth*0.96)+'px';zoom.hidden=false;});});\
zoom.addEventListener('click',function(){zoom.hidden=true;});\
document.addEventListener('keydown',function(e){if(e.key==='Escape'){zoom.hidden=true;}});";

/// The page.
pub fn html(report: &Report) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<main>\n<h1>{}</h1>\n<dl>\n",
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
    for warning in &report.warnings {
        let _ = writeln!(out, "<p class=\"warning\">⚠ {}</p>", escape(warning));
    }
    if !report.tails.is_empty() {
        let _ = write!(
            out,
            "<details class=\"warning\"><summary>⚠ {} heavy-tail sign{} (the rows marked ⚠)</summary><ul>",
            report.tails.len(),
            if report.tails.len() == 1 { "" } else { "s" }
        );
        for tail in &report.tails {
            let _ = write!(out, "<li>{}</li>", escape(tail));
        }
        out.push_str("</ul></details>\n");
    }
    out.push_str("<h2>Table</h2>\n");
    for (heading, table) in &report.tables {
        let _ = writeln!(
            out,
            "<h3>{}</h3>\n<div class=\"scroll\">\n{table}</div>",
            escape(heading)
        );
    }
    if let Some(svg) = &report.convergence_svg {
        let _ = writeln!(
            out,
            "<h2>Convergence</h2>\n<p class=\"note\">One progressive render per variant (and \
             seed), measured at 1, 2, 4, … spp; against samples (left, middle) and against \
             render time (right): an unbiased estimator follows the dashed guides.</p>\n{}",
            img("image/svg+xml", svg.as_bytes(), "convergence plots", "plot")
        );
    }
    out.push_str(
        "<h2>Renders against the reference</h2>\n<p class=\"note\">Left of the slider \
        the render, right of it the reference; the button flips between them; click any \
        image to magnify it. Under each: its relMSE per pixel (one shared logarithmic scale) \
        and its variance of the mean per pixel (logarithmic).</p>\n<div class=\"cards\">\n",
    );
    if let Some(reference) = &report.reference_png {
        for figure in &report.figures {
            card(&mut out, figure, reference);
        }
    }
    out.push_str("</div>\n");
    if let Some(png) = &report.grid_png {
        let _ = writeln!(
            out,
            "<h2>Side by side</h2>\n<p class=\"note\">Top: the renders; below: each pixel's relMSE \
             against the reference on one shared logarithmic scale (the colour bar).</p>\n\
             <div class=\"scroll\">{}</div>",
            img("image/png", png, "all variants side by side", "grid")
        );
    }
    let _ = write!(
        out,
        "</main>\n<div id=\"zoom\" hidden><img alt=\"magnified\"></div>\n<script>{SCRIPT}</script>\n</body>\n</html>\n"
    );
    out
}

/// One variant's card: the render over the reference with a slider and a
/// flip button, its numbers, its error and variance maps.
fn card(out: &mut String, figure: &Figure, reference: &[u8]) {
    let name = escape(&figure.caption);
    let _ = write!(
        out,
        "<figure class=\"card\">\n<div class=\"compare\">{}{}</div>\n\
         <div class=\"controls\"><input type=\"range\" min=\"0\" max=\"100\" value=\"50\" \
         aria-label=\"{name}: render left of the slider, reference right\">\
         <button type=\"button\">showing the render</button></div>\n\
         <figcaption>{name}</figcaption>\n<p class=\"lines\">",
        img("image/png", reference, "reference", "reference"),
        img("image/png", &figure.render_png, &figure.caption, "render"),
    );
    let lines: Vec<String> = figure.lines.iter().map(|l| escape(l)).collect();
    out.push_str(&lines.join("<br>"));
    out.push_str("</p>\n<div class=\"maps\">");
    if let Some(error) = &figure.error_png {
        out.push_str(&img(
            "image/png",
            error,
            &format!("{} relMSE per pixel", figure.caption),
            "map",
        ));
    }
    if let Some(variance) = &figure.variance_png {
        out.push_str(&img(
            "image/png",
            variance,
            &format!("{} variance per pixel", figure.caption),
            "map",
        ));
    }
    out.push_str("</div>\n</figure>\n");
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
            warnings: vec!["careful".into()],
            tails: vec!["a tail".into()],
            tables: vec![("image".into(), "<table></table>".into())],
            grid_png: Some(vec![1, 2, 3]),
            convergence_svg: Some("<svg/>".into()),
            reference_png: Some(vec![0]),
            figures: vec![Figure {
                caption: "mis".into(),
                lines: vec!["4 spp".into()],
                render_png: vec![0],
                error_png: Some(vec![0]),
                variance_png: Some(vec![0]),
            }],
        };
        let page = html(&report);
        assert!(page.contains("a &lt;b&gt; &amp; c"));
        assert!(page.contains("x&quot;y"));
        assert!(page.contains("data:image/png;base64,AQID"));
        assert!(page.contains("data:image/svg+xml;base64,"));
        assert!(page.contains("type=\"range\"") && page.contains("careful"));
        assert!(page.contains("1 heavy-tail sign ") && page.contains("<li>a tail</li>"));
        assert!(!page.contains("src=\"http"));
    }
}
