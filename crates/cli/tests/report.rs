//! The HTML report of `compare` in a real browser: headless Chromium opens
//! `index.html` in a 1280 × 900 window, takes a screenshot, and runs a probe
//! appended to a copy of the page after it loads: every image decoded (none
//! broken), no horizontal scroll (`scrollWidth ≤ innerWidth`), the slider
//! moves the clip of the render, the flip button hides it, a click on an
//! image opens the magnifier. Chromium's console (`--enable-logging`) must
//! show nothing but the probe's own line — which proves that console output
//! is seen, so that a page error could not pass unnoticed.
//!
//! Without a Chromium (`chromium`, `chromium-browser` or `google-chrome` on
//! the PATH, or `MCRENDER_CHROMIUM`) the browser part is skipped with a
//! message, unless `MCRENDER_REQUIRE_BROWSER=1` (set by `.ci/run`, which
//! installs Debian's `chromium`), where it fails. The page's structure is
//! checked either way.

// Not every helper of the shared module is used here.
#[allow(dead_code)]
mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{assert_success, cornell_xml, read, read_text, run, scratch};
use serde_json::Value;

/// The marker the probe prints to the console.
const MARKER: &str = "mcrender-report-probe";

/// What the probe measures, as JSON in `data-probe` on `<body>`.
const PROBE: &str = r#"<script>
window.addEventListener('load', function () {
  var images = [].slice.call(document.querySelectorAll('main img'));
  var broken = images.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
  var card = document.querySelector('.card');
  var slider = card.querySelector('input'), render = card.querySelector('.compare .render');
  slider.value = 20;
  slider.dispatchEvent(new Event('input'));
  var clip = render.style.clipPath;
  card.querySelector('button').click();
  var flipped = getComputedStyle(render).visibility === 'hidden';
  images[0].click();
  var zoomed = !document.getElementById('zoom').hidden;
  document.body.setAttribute('data-probe', JSON.stringify({
    images: images.length, broken: broken.length,
    scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth,
    clip: clip, flipped: flipped, zoomed: zoomed, cards: document.querySelectorAll('.card').length
  }));
  console.log('mcrender-report-probe');
});
</script>"#;

/// A Chromium to run, if there is one.
fn chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("MCRENDER_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser", "google-chrome"].map(|n| dir.join(n)))
        .find(|candidate| candidate.is_file())
}

/// Headless Chromium on `page` in a 1280 × 900 window with `extra` flags;
/// returns stdout and stderr.
fn headless(browser: &Path, page: &Path, extra: &[&str]) -> (String, String) {
    let output = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--hide-scrollbars",
            "--window-size=1280,900",
            "--virtual-time-budget=10000",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .args(extra)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("run chromium");
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn the_report_loads_fits_a_laptop_and_its_controls_work() {
    let dir = scratch("report");
    let cornell = cornell_xml();
    let args = [
        "compare",
        &cornell,
        "-D",
        "res=24",
        "--spp",
        "8",
        "--strategies",
        "uniform-hemisphere,cosine,bsdf,light-area,light-solid-angle",
        "--variant",
        "nl4=--strategy mis --light-samples 4",
        "--seeds",
        "2",
        "--region",
        "ceiling=4,0,20,6",
        "--out",
        "out",
    ];
    assert_success(&run(&dir, &args), "compare");
    let page = dir.join("out/index.html");
    let html = read_text(&page);
    // Structure: a viewport, six cards with a slider each, every image embedded.
    assert!(html.contains("name=\"viewport\""));
    assert_eq!(html.matches("class=\"card\"").count(), 6);
    assert_eq!(html.matches("type=\"range\"").count(), 6);
    assert!(!html.contains("src=\"http") && !html.contains("src=\"/"));
    assert!(html.contains("ceiling") && html.contains("95 % confidence interval"));

    let Some(browser) = chromium() else {
        assert!(
            std::env::var("MCRENDER_REQUIRE_BROWSER").as_deref() != Ok("1"),
            "MCRENDER_REQUIRE_BROWSER=1 but no chromium on the PATH"
        );
        eprintln!("report.rs: no chromium on the PATH: the browser checks were skipped");
        return;
    };
    let probe = dir.join("out/probe.html");
    std::fs::write(&probe, html.replace("</body>", &format!("{PROBE}</body>")))
        .expect("write the probe page");
    let (dom, log) = headless(&browser, &probe, &["--dump-dom"]);
    let consoled: Vec<&str> = log.lines().filter(|l| l.contains("CONSOLE")).collect();
    assert!(
        consoled.iter().any(|l| l.contains(MARKER)),
        "the console is not seen (no probe line):\n{log}"
    );
    let foreign: Vec<&&str> = consoled.iter().filter(|l| !l.contains(MARKER)).collect();
    assert!(foreign.is_empty(), "console messages: {foreign:#?}");
    let start = dom.find("data-probe=\"").expect("the probe ran") + "data-probe=\"".len();
    let end = start + dom[start..].find('"').expect("the attribute ends");
    let json = dom[start..end].replace("&quot;", "\"");
    let probe: Value = serde_json::from_str(&json).expect("the probe's JSON");
    eprintln!("report.rs: {probe}");
    assert_eq!(probe["broken"], 0, "broken images: {probe}");
    assert!(probe["images"].as_u64().unwrap() >= 6 * 4, "{probe}");
    assert!(
        probe["scrollWidth"].as_u64() <= probe["innerWidth"].as_u64(),
        "horizontal scroll at 1280 px: {probe}"
    );
    assert_eq!(
        probe["clip"], "inset(0px 80% 0px 0px)",
        "the slider: {probe}"
    );
    assert_eq!(probe["flipped"], true, "the flip button: {probe}");
    assert_eq!(probe["zoomed"], true, "the magnifier: {probe}");

    let shot = dir.join("out/screenshot.png");
    let flag = format!("--screenshot={}", shot.display());
    headless(&browser, &page, &[&flag]);
    let picture = read(&shot);
    assert_eq!((picture.width(), picture.height()), (1280, 900));
    let first = picture.pixels()[0];
    assert!(
        picture
            .pixels()
            .iter()
            .any(|p| (*p - first).abs().max_element() > 0.1),
        "the screenshot is blank"
    );
}
