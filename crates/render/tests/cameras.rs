//! Cameras, crop windows, reconstruction filters and shapes against Mitsuba
//! 3.9.1 pixel for pixel: the Cornell box (direct lighting, 64 × 64) seen
//! through a thin lens, an orthographic camera, a shifted principal point and
//! the default 50 mm lens, cropped with a Gaussian filter, filtered by tent,
//! Mitchell and Lanczos, and with cylinders added (a diffuse open tube, an
//! emitting one), each read from the same XML as Mitsuba's reference
//! (`bench/camera_refs.py`, 16384 spp, tests/data/cameras). Per pixel
//! channel a Z-test with our variance and the reference's RMSE,
//! Šidák-corrected α = 0.01, ≥ 99.75 % passing; the image mean by
//! `common::residual_mean_test`, which must see a 1.5 % bias (the light's edge
//! pixels and the references' own noise keep it from 0.5 % at 2048 spp; the
//! per-pixel tests are the camera's check) — 3.5 % for Lanczos, whose signed
//! weights (±A/F over its negative lobes) triple the variance.

mod common;

use std::path::Path;

use render::scene::{IntegratorKind, mitsuba};

use common::{reference, render_film, residual_mean_test, sidak_z, z_test_pass_fraction};

const LOOKAT: &str = r#"<transform name="to_world"><lookat origin="0, 0, 3.9" target="0, 0, 2.9" up="0, 1, 0"/></transform>"#;
const PINHOLE: &str =
    r#"<string name="fov_axis" value="smaller"/><float name="fov" value="39.3077"/>"#;
const CLIP: &str = r#"<float name="near_clip" value="0.001"/><float name="far_clip" value="100"/>"#;
/// `bench/camera_refs.py`'s CYLINDERS: a diffuse tube standing open on the
/// floor (its one-sided inside black) and an emitting one across the box,
/// placed by `p0`/`p1` under a turned and scaled `to_world`.
const CYLINDERS: &str = concat!(
    r#"<shape type="cylinder"><point name="p0" x="-0.45" y="-1" z="-0.3"/><point name="p1" x="-0.45" y="-0.35" z="-0.3"/>"#,
    r#"<float name="radius" value="0.25"/><bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.7, 0.3"/></bsdf></shape>"#,
    r#"<shape type="cylinder"><point name="p0" x="0" y="0" z="0"/><point name="p1" x="1.2" y="0" z="0"/>"#,
    r#"<float name="radius" value="0.12"/><transform name="to_world"><rotate z="1" angle="-20"/><scale value="0.8"/>"#,
    r#"<translate x="-0.1" y="0.3" z="0.2"/></transform>"#,
    r#"<emitter type="area"><rgb name="radiance" value="3, 4, 5"/></emitter></shape>"#
);
/// The image-mean test's |z| threshold (α = 10⁻⁴ per channel).
const MEAN_Z: f64 = 3.9;
/// Samples per pixel of our renders.
const SPP: u32 = 2048;

/// The Cornell box file with `sensor` (its type and parameters), `film`
/// parameters, `rfilter` and `shapes` added: the text `bench/camera_refs.py`
/// gives Mitsuba.
fn scene_text(ty: &str, sensor: &str, film: &str, rfilter: &str, shapes: &str) -> String {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cornell-box");
    let text = std::fs::read_to_string(dir.join("scene.xml")).unwrap();
    let (start, end) = (
        text.find("<sensor").unwrap(),
        text.find("</sensor>").unwrap() + "</sensor>".len(),
    );
    format!(
        r#"{}<sensor type="{ty}">{sensor}<sampler type="independent"><integer name="sample_count" value="$spp"/></sampler><film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="64"/><string name="component_format" value="float32"/>{film}<rfilter type="{rfilter}"/></film></sensor>{}"#,
        &text[..start],
        text[end..].replace("</scene>", &format!("{shapes}</scene>"))
    )
}

/// The reference's RMSE, from tests/data/cameras/cameras.json.
fn reference_rmse(name: &str) -> f64 {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cameras/cameras.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    json["cases"][name]["rmse"].as_f64().unwrap()
}

/// Renders case `name` and checks it; the image-mean test must see a
/// relative bias of `budget`.
fn check(name: &str, ty: &str, sensor: &str, film: &str, rfilter: &str, budget: f64) {
    check_with_shapes(name, ty, sensor, film, rfilter, "", budget);
}

/// [`check`] with `shapes` added to the box.
fn check_with_shapes(
    name: &str,
    ty: &str,
    sensor: &str,
    film: &str,
    rfilter: &str,
    shapes: &str,
    budget: f64,
) {
    let text = scene_text(ty, sensor, film, rfilter, shapes);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cornell-box");
    let scene = mitsuba::load_str(&text, &dir, name, &[]).unwrap_or_else(|e| panic!("{name}: {e}"));
    let film = render_film(&scene, IntegratorKind::Path, 2, SPP, 3);
    let expected = reference(&format!("cameras/{name}.pfm"));
    assert_eq!(
        (film.width(), film.height()),
        (expected.width(), expected.height()),
        "{name}: size"
    );
    let n = 3 * expected.pixels().len();
    let rmse = reference_rmse(name);
    let fraction = z_test_pass_fraction(&film, &expected, sidak_z(0.01, n), rmse, 1e-6);
    let (z, detectable) = residual_mean_test(&film.mean_image(), &expected, MEAN_Z);
    println!(
        "{name}: {:.2} % of pixel channels pass; image mean z {z}, detects {:.2} %",
        100.0 * fraction,
        100.0 * detectable.max_element()
    );
    assert!(
        fraction >= 0.9975,
        "{name}: only {:.3} % of pixel channels agree",
        100.0 * fraction
    );
    assert!(
        z.abs().max_element() <= MEAN_Z,
        "{name}: image mean off, z = {z}"
    );
    assert!(
        detectable.max_element() <= budget,
        "{name}: the mean test sees only {detectable}"
    );
}

#[test]
fn thin_lens() {
    let lens =
        r#"<float name="aperture_radius" value="0.1"/><float name="focus_distance" value="2.5"/>"#;
    check(
        "thinlens",
        "thinlens",
        &format!("{PINHOLE}{CLIP}{LOOKAT}{lens}"),
        "",
        "box",
        0.015,
    );
}

#[test]
fn orthographic() {
    let to_world = LOOKAT.replace(
        r#"<transform name="to_world">"#,
        r#"<transform name="to_world"><scale x="1.1" y="1.1"/>"#,
    );
    check(
        "orthographic",
        "orthographic",
        &format!("{CLIP}{to_world}"),
        "",
        "box",
        0.015,
    );
}

#[test]
fn principal_point_offset() {
    let offset = r#"<float name="principal_point_offset_x" value="0.15"/><float name="principal_point_offset_y" value="-0.1"/>"#;
    check(
        "principal_point",
        "perspective",
        &format!("{PINHOLE}{CLIP}{LOOKAT}{offset}"),
        "",
        "box",
        0.015,
    );
}

#[test]
fn default_field_of_view() {
    check(
        "default_fov",
        "perspective",
        &format!("{CLIP}{LOOKAT}"),
        "",
        "box",
        0.015,
    );
}

#[test]
fn crop_window_with_a_gaussian_filter() {
    let crop = r#"<integer name="crop_offset_x" value="8"/><integer name="crop_offset_y" value="20"/><integer name="crop_width" value="40"/><integer name="crop_height" value="24"/>"#;
    check(
        "crop_gaussian",
        "perspective",
        &format!("{PINHOLE}{CLIP}{LOOKAT}"),
        crop,
        "gaussian",
        0.015,
    );
}

#[test]
fn filters_tent_mitchell_lanczos() {
    for filter in ["tent", "mitchell", "lanczos"] {
        let budget = if filter == "lanczos" { 0.035 } else { 0.015 };
        check(
            filter,
            "perspective",
            &format!("{PINHOLE}{CLIP}{LOOKAT}"),
            "",
            filter,
            budget,
        );
    }
}

#[test]
fn cylinders_lit_and_lighting() {
    check_with_shapes(
        "cylinders",
        "perspective",
        &format!("{PINHOLE}{CLIP}{LOOKAT}"),
        "",
        "box",
        CYLINDERS,
        0.015,
    );
}
