//! End-to-end tests of `mcrender warp`: the list, every warp's picture and
//! its histogram against its pdf, and the one-line error of an unknown name.

// Not every helper of the shared module is used here.
#[allow(dead_code)]
mod common;

use common::{assert_success, read, run, scratch, stderr};

const NAMES: &[&str] = &[
    "uniform-sphere",
    "uniform-hemisphere",
    "theta-phi",
    "cosine",
    "cosine-concentric",
    "cosine-power",
    "blinn-phong",
    "cone",
    "concentric-disk",
    "triangle-sqrt",
    "triangle-heitz",
    "parallelogram",
    "spherical-triangle",
    "spherical-rectangle",
    "envmap",
];

/// The image `envmap` is drawn from: the sky of `scenes/sky`, whose sun
/// carries most of the light.
fn sky_image() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/sky/sky.pfm").to_owned()
}

/// The size of every picture (`lab::warp::PICTURE_SIZE`).
const SIZE: (u32, u32) = (544, 592);

#[test]
fn list_names_every_warp() {
    let dir = scratch("list");
    let printed = assert_success(&run(&dir, &["warp", "--list"]), "warp --list");
    let listed: Vec<&str> = printed
        .stdout
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .collect();
    for name in NAMES {
        assert!(
            listed.contains(name),
            "{name} missing from:\n{}",
            printed.stdout
        );
    }
    for line in printed.stdout.lines() {
        assert!(
            line.split_whitespace().count() > 1,
            "no description: {line}"
        );
    }
}

/// The warps drawn in the plane (the others give directions).
const PLANE: &[&str] = &[
    "concentric-disk",
    "triangle-sqrt",
    "triangle-heitz",
    "parallelogram",
];

/// Histogram samples of [`every_warp_matches_its_pdf`], N = 2²⁰.
const SAMPLES: u32 = 1 << 20;

/// The numbers of `warp`'s summary line: samples outside the grid, the pdf's
/// integral over the grid, and the total variation distance between the
/// histogram and the pdf's cell probabilities.
fn summary(stdout: &str, name: &str) -> (u64, f64, f64) {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(&format!("{name}: ")))
        .unwrap_or_else(|| panic!("{name}: no summary line in:\n{stdout}"));
    let after = |marker: &str| {
        line.split_once(marker)
            .and_then(|(_, rest)| rest.split([' ', ';', ')']).next())
            .and_then(|n| n.parse::<f64>().ok())
            .unwrap_or_else(|| panic!("no number after {marker:?} in {line}"))
    };
    let outside = after("samples (") as u64;
    (
        outside,
        after("integrates to "),
        after("total variation distance "),
    )
}

/// Every warp: the picture, and the summary's numbers. No sample falls
/// outside the grid; the pdf integrates to 1 over it (8² midpoint sub-cells
/// a cell: within 0.003, and 0.02 for `theta-phi`, whose 1/sin θ pole the
/// midpoint rule misses); and the histogram is as close to the pdf as
/// sampling noise allows. For K cells and N samples a correct warp's
/// expected total variation distance is ½ Σ √(2 eₖ / (π N)) ≤ ½ √(2K / (πN))
/// (0.0176 for the 2048 cells of a direction warp, 0.0125 for the 1024 of a
/// plane warp, at N = 2²⁰), with a standard deviation near 3·10⁻⁴; the test
/// allows 1.2 times that bound plus the pdf's missing mass. A pdf that does
/// not match its warp adds its own distance (cos²⁰ drawn against cos²²: 0.033).
#[test]
fn every_warp_matches_its_pdf() {
    let dir = scratch("render");
    let (samples, image) = (SAMPLES.to_string(), sky_image());
    for name in NAMES {
        let out = format!("{name}.png");
        let mut args = vec![
            "warp",
            name,
            "--n",
            "512",
            "--histogram-samples",
            &samples,
            "--seed",
            "3",
            "--out",
            &out,
        ];
        if *name == "envmap" {
            args.extend(["--image", &image]);
        } else {
            args.extend(["--exponent", "10"]);
        }
        let printed = assert_success(&run(&dir, &args), name);
        assert!(printed.stdout.contains(&out), "{name}: {}", printed.stdout);
        let image = read(&dir.join(&out));
        assert_eq!((image.width(), image.height()), SIZE, "{name}");
        let (outside, mass, distance) = summary(&printed.stdout, name);
        assert_eq!(outside, 0, "{name}: samples outside the grid");
        // θφ's and the map's densities grow as 1/sin θ at the pole, where
        // the midpoint quadrature misses some of their mass.
        let mass_tolerance = if ["theta-phi", "envmap"].contains(name) {
            0.02
        } else {
            0.003
        };
        assert!(
            (mass - 1.0).abs() <= mass_tolerance,
            "{name}: the pdf integrates to {mass}"
        );
        let cells = if PLANE.contains(name) { 1024.0 } else { 2048.0 };
        let noise = 0.5 * (2.0 * cells / (std::f64::consts::PI * f64::from(SAMPLES))).sqrt();
        let limit = 1.2 * noise + (1.0 - mass).abs();
        assert!(
            distance <= limit,
            "{name}: total variation distance {distance} above {limit:.4} (noise alone ≤ {noise:.4})"
        );
    }
}

#[test]
fn default_output_is_named_after_the_warp() {
    let dir = scratch("default-out");
    assert_success(
        &run(&dir, &["warp", "cone", "--histogram-samples", "4096"]),
        "warp cone",
    );
    let image = read(&dir.join("warp-cone.png"));
    assert_eq!((image.width(), image.height()), SIZE);
}

#[test]
fn unknown_name_fails_with_one_line_listing_the_names() {
    let dir = scratch("unknown");
    let output = run(&dir, &["warp", "no-such-warp"]);
    assert!(!output.status.success());
    let err = stderr(&output);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.starts_with("mcrender: error: "), "{err}");
    assert!(err.contains("no-such-warp"), "{err}");
    for name in NAMES {
        assert!(err.contains(name), "{name} missing from {err}");
    }
    assert!(!dir.join("warp-no-such-warp.png").exists());
}

#[test]
fn negative_exponent_fails_with_one_line() {
    let dir = scratch("exponent");
    let output = run(&dir, &["warp", "cosine-power", "--exponent=-1"]);
    assert!(!output.status.success());
    let err = stderr(&output);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("--exponent"), "{err}");
}

#[test]
fn image_is_required_by_envmap_and_refused_elsewhere() {
    let dir = scratch("image");
    for args in [
        &["warp", "envmap"][..],
        &["warp", "cone", "--image", "sky.pfm"],
    ] {
        let output = run(&dir, args);
        let err = stderr(&output);
        assert!(!output.status.success(), "{args:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("--image"), "{err}");
    }
    let output = run(&dir, &["warp", "envmap", "--image", "no-such.exr"]);
    let err = stderr(&output);
    assert!(
        !output.status.success() && err.contains("no-such.exr"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}

/// `mcrender warp … | head`: a reader that closes the pipe early ends the
/// program with SIGPIPE's status (141), silently — not an "internal error".
#[test]
fn a_closed_stdout_ends_quietly() {
    let dir = scratch("warp-closed-stdout");
    let mut child = common::command(&dir, &["warp", "cosine", "--n", "4096"])
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run mcrender");
    drop(child.stdout.take());
    let output = child.wait_with_output().expect("wait for mcrender");
    assert_eq!(output.status.code(), Some(141), "{}", stderr(&output));
    assert!(stderr(&output).is_empty(), "{}", stderr(&output));
}
