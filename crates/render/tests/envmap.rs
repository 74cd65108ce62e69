//! The environment map (`render::light::EnvironmentMap`): Mitsuba 3's
//! direction ↔ pixel mapping, the sampler against its own density (χ², 1 %
//! power), the density's normalisation, and what light sampling buys under a
//! sky with a small bright sun.

mod common;

use std::f32::consts::PI;

use glam::{Mat3, Vec2, Vec3};
use render::image_io::Image;
use render::light::{EnvironmentMap, Light, LightContext, LightSampling};
use sampling::gof::{ChiSquareConfig, SphereGrid, chi_square_sphere, sidak_alpha};

/// The light of `image` in the identity frame.
fn environment(image: Image, scale: f32) -> Light {
    Light::Environment(
        EnvironmentMap::new(image, scale, Mat3::IDENTITY, "test").expect("a valid map"),
    )
}

/// A map with structure: a smooth sky gradient, a band, and a small bright
/// spot (a 2 × 2 "sun" of 200× the sky's radiance) near the horizon.
fn structured(width: u32, height: u32) -> Image {
    Image::from_fn(width, height, |x, y| {
        let (u, v) = (x as f32 / width as f32, y as f32 / height as f32);
        let sky = Vec3::new(0.3 + 0.2 * u, 0.4, 0.8 - 0.5 * v);
        let band = if (0.45..0.55).contains(&v) { 2.0 } else { 1.0 };
        let sun = if (x / 2, y / 2) == (width / 8, height / 6) {
            200.0
        } else {
            1.0
        };
        sky * band * sun
    })
}

/// Mitsuba 3's mapping, as read off `envmap.cpp` and checked against its
/// 3.9.1 build (notes in docs/scenes.md): on an 8 × 4 map of value
/// (x + 1, y + 1), −z sees the mean of pixels 7 and 0, +x pixel (2.5, row
/// 1.5), +y row 0 exactly, the direction at u = ½/8 pixel 0 exactly, and
/// θ = π/3 row 1 exactly.
#[test]
fn directions_map_to_pixels_as_in_mitsuba() {
    let image = Image::from_fn(8, 4, |x, y| Vec3::new(x as f32 + 1.0, y as f32 + 1.0, 0.0));
    let Light::Environment(map) = environment(image, 1.0) else {
        unreachable!()
    };
    let close = |a: Vec3, b: Vec3| (a - b).abs().max_element() < 1e-4;
    assert!(
        close(map.radiance(-Vec3::Z), Vec3::new(4.5, 2.5, 0.0)),
        "{}",
        map.radiance(-Vec3::Z)
    );
    assert!(
        close(map.radiance(Vec3::X), Vec3::new(2.5, 2.5, 0.0)),
        "{}",
        map.radiance(Vec3::X)
    );
    assert_eq!(map.radiance(Vec3::Y).y, 1.0, "+y is row 0");
    assert_eq!(map.radiance(-Vec3::Y).y, 4.0, "−y is the last row");
    // u = 1/16, v = ½: φ = π/8 in the xz-plane, θ = π/2.
    let phi = PI / 8.0;
    let d = Vec3::new(phi.sin(), 0.0, -phi.cos());
    assert!(
        close(map.radiance(d), Vec3::new(1.0, 2.5, 0.0)),
        "{}",
        map.radiance(d)
    );
    // θ = π/3, v = ⅓: row (H − 1)/3 = 1 exactly (rows sit at v = j/(H − 1)).
    let (sin_t, cos_t) = (PI / 3.0).sin_cos();
    let d = Vec3::new(phi.sin() * sin_t, cos_t, -phi.cos() * sin_t);
    let seen = map.radiance(d);
    assert!(close(seen, Vec3::new(1.0, 2.0, 0.0)), "{seen}");
    // `scale` multiplies, `to_world` rotates: a quarter turn about y.
    let turned = EnvironmentMap::new(
        Image::from_fn(8, 4, |x, y| Vec3::new(x as f32 + 1.0, y as f32 + 1.0, 0.0)),
        2.0,
        Mat3::from_rotation_y(PI / 2.0),
        "turned",
    )
    .expect("a valid map");
    let seen = turned.radiance(Mat3::from_rotation_y(PI / 2.0) * Vec3::X);
    assert!(close(seen, Vec3::new(5.0, 5.0, 0.0)), "{seen}");
}

/// `--light-pick power` weighs a map by π ∫ L dω: 4π² L · scale for a
/// constant one, whatever its size (two rows: the poles only).
#[test]
fn power_of_a_constant_map_is_four_pi_squared_radiance() {
    for (w, h) in [(1, 2), (2, 2), (16, 8), (7, 3)] {
        let image = Image::from_fn(w, h, |_, _| Vec3::new(0.5, 1.0, 2.0));
        let light =
            Light::Environment(EnvironmentMap::new(image, 3.0, Mat3::IDENTITY, "c").unwrap());
        let expected = Vec3::new(0.5, 1.0, 2.0) * (3.0 * 4.0 * PI * PI);
        let power = light.power();
        assert!(
            (power - expected).abs().max_element() < 1e-4 * expected.max_element(),
            "{w} × {h}: {power}"
        );
    }
}

/// The 2D CDF sampler draws directions with the density `pdf` claims:
/// χ² on the sphere (40 × 20 cells of equal solid angle, 2.2·10⁶ samples),
/// seeing a 1 % density error with probability 0.9; the density integrates
/// to 1; and a wrong Jacobian (sin θ left out) is rejected.
#[test]
fn the_sampler_matches_its_density() {
    let light = environment(structured(64, 32), 1.0);
    let ctx = LightContext::at(Vec3::ZERO);
    let sample = |u: Vec2| {
        light
            .sample(&ctx, u, LightSampling::SolidAngle)
            .map_or(Vec3::new(f32::NAN, 0.0, 0.0), |s| s.wi)
    };
    let pdf = |w: Vec3| f64::from(light.pdf(&ctx, w, None, LightSampling::SolidAngle).value());
    let grid = SphereGrid::whole(40, 20);
    let config = ChiSquareConfig {
        samples: 2_200_000,
        seed: 20,
    };
    let alpha = sidak_alpha(0.01, 2);
    let outcome = chi_square_sphere(sample, pdf, &grid, &config);
    let detectable = outcome.detectable_error(alpha, 0.9);
    println!("envmap: {outcome}; sees {:.2} %", 100.0 * detectable);
    assert!(detectable <= 0.01, "sees only {detectable}");
    assert!(outcome.passes(alpha), "{outcome}");
    // sin θ forgotten in the density: the poles' cells would be wrong.
    let wrong = |w: Vec3| pdf(w) * f64::from((1.0 - w.y * w.y).max(0.0).sqrt()) * 1.27;
    let rejected = chi_square_sphere(sample, wrong, &grid, &config);
    assert!(rejected.p_value < 1e-6, "{rejected}");
}

/// Under a sky with a 2 × 2-pixel sun carrying most of the light, sampling
/// the map's 2D CDF (`light-solid-angle`) has at least 10× less variance per
/// sample than cosine sampling on a diffuse floor (measured: 30×), and the
/// two agree on the image mean within four standard errors.
#[test]
fn light_sampling_beats_cosine_sampling_under_a_small_sun() {
    use render::bsdf::{Bsdf, Diffuse, Material};
    use render::integrator::{DirectSettings, Integrator, Strategy};
    use render::scene::{
        FilmDescription, FilterDescription, Geometry, IntegratorDescription, IntegratorKind,
        MaterialDescription, Rgb, SceneDescription, ShapeDescription,
    };
    use render::shape::{Parallelogram, Shape};
    use render::world::World;
    let floor = ShapeDescription {
        name: "floor".into(),
        geometry: Geometry::Shape(Shape::Parallelogram(Parallelogram {
            corner: Vec3::new(-5.0, 0.0, 5.0),
            edge_u: Vec3::new(10.0, 0.0, 0.0),
            edge_v: Vec3::new(0.0, 0.0, -10.0),
        })),
        material: 0,
        emission: None,
        flip_normals: false,
    };
    let scene = SceneDescription {
        source: "sun".into(),
        camera: common::camera(
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.1, 0.0, 0.1),
            Vec3::Z,
            10.0,
        ),
        film: FilmDescription::new(16, 16, FilterDescription::Box),
        spp: 1,
        sampler: sampling::SamplerKind::Independent,
        integrator: IntegratorDescription {
            kind: IntegratorKind::Direct,
            ..Default::default()
        },
        materials: vec![MaterialDescription {
            name: "floor".into(),
            material: Material::one_sided(Bsdf::Diffuse(Diffuse::new(Rgb::splat(0.5)))),
        }],
        shapes: vec![floor],
        emitters: vec![environment(structured(64, 32), 1.0)],
        warnings: Vec::new(),
    };
    let world = World::build(&scene).expect("the scene builds");
    let variance = |strategy| {
        let integrator = Integrator::Direct(DirectSettings {
            strategy,
            ..DirectSettings::default()
        });
        let film = common::render_with(&world, &integrator, (16, 16), 256, 0, 5);
        let (mut mean, mut variance) = (0.0, 0.0);
        for y in 0..16 {
            for x in 0..16 {
                let p = film.pixel(x, y);
                mean += p.mean().y;
                variance += p.variance_of_mean().y * p.count as f64;
            }
        }
        (mean / 256.0, variance / 256.0)
    };
    // The image mean's variance: 256 pixels of 256 samples each.
    let variance_of_image_mean = |per_sample: f64| per_sample / (256.0 * 256.0);
    let (light_mean, light) = variance(Strategy::LightSolidAngle);
    let (cosine_mean, cosine) = variance(Strategy::Cosine);
    println!(
        "per-sample variance under the sun: light-solid-angle {light:.3e} (mean {light_mean:.4}), \
         cosine {cosine:.3e} (mean {cosine_mean:.4}), ratio {:.0}",
        cosine / light
    );
    assert!(light * 10.0 < cosine, "light {light}, cosine {cosine}");
    let se = (variance_of_image_mean(light) + variance_of_image_mean(cosine)).sqrt();
    assert!(
        (light_mean - cosine_mean).abs() < 4.0 * se,
        "means {light_mean} and {cosine_mean} differ by more than 4 × {se}"
    );
}

/// `scenes/sky` (two diffuse balls on a floor under a 128 × 64 sky whose
/// rotated 2 × 2-texel sun carries most of the light) at 32², our `direct`
/// (MIS) and `path` against Mitsuba 3.9.1's (65 536 spp, `tests/data/sky`):
/// the image means by [`common::residual_mean_test`] (Šidák over the six
/// channel tests at α = 1 %), each seeing a 0.5 % bias with probability 0.9.
/// This pins the loader (`filename`, `scale`, `to_world`), the mapping, the
/// bilinear lookup and both integrators' use of the map's density.
#[test]
fn the_sky_scene_matches_mitsuba() {
    use render::integrator::Integrator;
    use render::load::load_scene;
    use render::scene::{IntegratorDescription, IntegratorKind};
    use render::world::World;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/sky/scene.xml");
    let defines = [("res".to_owned(), "32".to_owned())];
    let scene = load_scene(Some(&path), &defines, None)
        .expect("scenes/sky loads")
        .scene;
    let world = World::build(&scene).expect("the scene builds");
    let z = common::sidak_z(0.01, 6);
    let mut failures = Vec::new();
    for (kind, reference) in [
        (IntegratorKind::Direct, "sky/direct_32.exr"),
        (IntegratorKind::Path, "sky/path_32.exr"),
    ] {
        let integrator = Integrator::new(&IntegratorDescription {
            kind,
            ..scene.integrator.clone()
        })
        .expect("a valid integrator");
        let film = common::render_with(&world, &integrator, (32, 32), 1024, 0, 32);
        let expected = common::reference(reference);
        let (zs, detectable) = common::residual_mean_test(&film.mean_image(), &expected, z);
        println!(
            "sky, {kind:?}: image mean z {:+.2} {:+.2} {:+.2}, detects {:.2} %",
            zs.x,
            zs.y,
            zs.z,
            100.0 * detectable.max_element()
        );
        if zs.abs().max_element() > z || detectable.max_element() > 0.005 {
            failures.push(format!("{kind:?}: z {zs}, detects {detectable}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A scene of one floor under the `<emitter>` `emitter`, written with `files`
/// into its own scratch folder; what loading and building it gives.
fn build_with(
    name: &str,
    emitter: &str,
    files: &[(&str, &[u8])],
) -> Result<render::world::World, String> {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("envmap")
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    for (file, bytes) in files {
        std::fs::write(dir.join(file), bytes).unwrap();
    }
    let scene = format!(
        r#"<scene version="3.0.0">
    {emitter}
    <shape type="rectangle"/>
</scene>"#
    );
    let path = dir.join("scene.xml");
    std::fs::write(&path, scene).unwrap();
    let scene = render::load::load_scene(Some(&path), &[], None)
        .map_err(|e| e.to_string())?
        .scene;
    render::world::World::build(&scene).map_err(|e| e.to_string())
}

/// A little-endian colour PFM of `width × height` texels (bottom row first).
fn pfm(width: u32, height: u32, texels: &[f32]) -> Vec<u8> {
    let mut bytes = format!("PF\n{width} {height}\n-1.0\n").into_bytes();
    bytes.extend(texels.iter().flat_map(|t| t.to_le_bytes()));
    bytes
}

/// Bad maps get one message naming the file, the element and the fault; a
/// black map is a light that gives (and samples) nothing.
#[test]
fn bad_maps_are_refused_with_a_message_and_a_black_one_is_dark() {
    let envmap = |file: &str, extra: &str| {
        format!(
            r#"<emitter type="envmap"><string name="filename" value="{file}"/>{extra}</emitter>"#
        )
    };
    let grey = pfm(2, 2, &[0.5; 12]);
    let mut with_nan = [0.5; 12];
    with_nan[1] = f32::NAN;
    let nan = pfm(2, 2, &with_nan);
    // (name, the emitter, its files, what the message must name)
    type Case<'a> = (&'a str, String, Vec<(&'a str, &'a [u8])>, &'a [&'a str]);
    let cases: [Case; 5] = [
        (
            "missing",
            envmap("sky.exr", ""),
            vec![],
            &["scene.xml:2", "envmap", "sky.exr"],
        ),
        (
            "no-file",
            r#"<emitter type="envmap"/>"#.to_owned(),
            vec![],
            &["scene.xml:2", "filename"],
        ),
        (
            "two-at-infinity",
            format!(r#"<emitter type="constant"/>{}"#, envmap("grey.pfm", "")),
            vec![("grey.pfm", &grey)],
            &["at most one light at infinity", "constant"],
        ),
        (
            "sheared",
            envmap(
                "grey.pfm",
                r#"<transform name="to_world"><scale y="2"/></transform>"#,
            ),
            vec![("grey.pfm", &grey)],
            &["scene.xml:2", "grey.pfm", "to_world must rotate"],
        ),
        (
            "nan",
            envmap("nan.pfm", ""),
            vec![("nan.pfm", &nan)],
            &["scene.xml:2", "nan.pfm", "not finite"],
        ),
    ];
    for (name, emitter, files, expected) in cases {
        let message = build_with(name, &emitter, &files)
            .err()
            .unwrap_or_else(|| panic!("{name}: accepted"));
        for part in expected {
            assert!(
                message.contains(part),
                "{name}: {message:?} does not name {part:?}"
            );
        }
    }
    let black = pfm(2, 2, &[0.0; 12]);
    let world = build_with("black", &envmap("black.pfm", ""), &[("black.pfm", &black)])
        .expect("a black map loads");
    let light = &world.lights()[0];
    let ctx = LightContext::at(Vec3::ZERO);
    assert!(
        light
            .sample(&ctx, Vec2::splat(0.5), LightSampling::SolidAngle)
            .is_none()
    );
    assert_eq!(
        light
            .pdf(&ctx, Vec3::Y, None, LightSampling::SolidAngle)
            .value(),
        0.0
    );
    assert_eq!(light.radiance_from_infinity(Vec3::Y), Vec3::ZERO);
}

/// `light-area` cannot sample a light at infinity (it has no area; its
/// measure is the solid angle): refused, naming why; the strategies that
/// can are accepted.
#[test]
fn light_area_is_refused_under_an_environment() {
    use render::integrator::{DirectSettings, Strategy};
    let grey = pfm(2, 2, &[0.5; 12]);
    let world = build_with(
        "applicability",
        r#"<emitter type="envmap"><string name="filename" value="grey.pfm"/></emitter>"#,
        &[("grey.pfm", &grey)],
    )
    .expect("the scene builds");
    let applicability = |strategy| {
        DirectSettings {
            strategy,
            ..DirectSettings::default()
        }
        .applicability(&world)
    };
    let refusal = applicability(Strategy::LightArea).expect_err("light-area refused");
    assert!(
        refusal.contains("envmap") && refusal.contains("at infinity"),
        "{refusal}"
    );
    for strategy in Strategy::ALL
        .into_iter()
        .filter(|&s| s != Strategy::LightArea)
    {
        assert_eq!(applicability(strategy), Ok(None), "{}", strategy.name());
    }
}
