//! The statistical proof of the path tracer (`Integrator::Path`: NEE, MIS and
//! Russian roulette; DESIGN.md §1.3, §4), through the whole pipeline (scene
//! description → `World::build` → render loop → film, whose per-pixel sums give
//! every standard error used here).
//!
//! 1. Furnaces, as pbrt-v4 tests its integrators:
//!    - *closed*: the camera inside a sphere (radius 1, `flip_normals`, so the
//!      front faces inward) of diffuse albedo ρ = 0.5 whose inner surface emits
//!      Le = 0.5. Every path sees Le at every vertex, so a pixel is
//!      Σ_{k<d} ρᵏ Le = Le (1 − ρᵈ)/(1 − ρ) for `max_depth` d and exactly
//!      Le/(1 − ρ) = 1 unbounded (roulette from segment 2, so most of the
//!      image passes through it). A constant environment outside, never
//!      reachable, is a second light: NEE picks it (uniformly, ∝ power or ∝
//!      area), its shadow ray is always blocked, and only a correct pick
//!      probability in NEE and in the MIS weight of emitter hits gives 1;
//!    - *convex*: a diffuse sphere of albedo ρ = (0.8, 0.6, 0.4) under a
//!      constant environment L = (0.5, 1, 2), filling the view: it cannot see
//!      itself, so every pixel is ρL whatever the depth beyond 2 (roulette
//!      from segment 1).
//!
//!    For NEE on and off, every bounce technique (bsdf, cosine, uniform,
//!    θ-φ), and with NEE both light-sampling techniques and all three light
//!    picks; unbounded (−1), and in the closed furnace depth by depth (1–4)
//!    and at depth 2 (direct light only: standard error ~10⁻⁴, the sharpest
//!    test of the MIS weights). Acceptance: every pixel channel within a
//!    Šidák-corrected |z| ≤ z(α = 10⁻⁴ over the 3·16² pixel channels of the
//!    case) = 5.28 of its own standard error; the image mean within 4
//!    standard errors; and the image mean's standard error ≤ 0.3 % of the
//!    value, so that no case passes by being noisy. (A flat 4σ per pixel
//!    would fail about one pixel in 16000 by chance: there are ~34000 pixel
//!    tests here. With α = 10⁻⁴ per case and 4σ for the means, all 44 cases
//!    pass by chance with probability > 99 %.)
//! 2. The Cornell box with full GI (max_depth −1, rr_depth 5) against Mitsuba
//!    3's 32768-spp reference `cornell_gi_box.exr` (est. RMSE 1.05·10⁻³): a
//!    per-pixel Z-test with our variance of the mean plus the reference's
//!    squared RMSE passes on ≥ 99.75 % of the pixel channels at α = 0.01
//!    Šidák-corrected over all of them. Rendered at 128², 128 spp (4 seeds ×
//!    32): a pixel is then exactly a 2 × 2 block of the reference's, which is
//!    block-averaged (its RMSE halves). At 256² and 32 spp, the same cost,
//!    per-pixel estimates are too skewed for a Z-test (regions lit only by
//!    rare paths, like the small box's front face, have mostly zero
//!    samples): 99.49 % pass. The mean of z over all pixel channels must also
//!    be within ±0.25: the per-pixel test alone is blind to a bias shared by
//!    every pixel.
//! 3. At max_depth 3 (one indirect bounce), NEE on (solid angle, lights ∝
//!    power; area, uniform pick) and NEE off give the same image, at 32²: the
//!    same Z-test on the difference of two independent renders, σ² the sum of
//!    both variances, and their image means within 4 standard errors. Per
//!    pixel in a Cornell box whose light is replaced by two large ones (NEE
//!    off then finds a light often enough for near-normal pixel estimates,
//!    and the light pick matters); with the original small light, image means
//!    only (per pixel, even 4096 spp of NEE off pass on only 99.54 %).
//! 4. max_depth 2 of the path tracer is the direct integrator's `mis`: the
//!    same Z-test between the two (128², independent seeds).
//! 5. The Cornell GI image mean per channel, for each of the 4 seeds and for
//!    their union, within 4 standard errors of the mean of Mitsuba's
//!    reference (0.24442, 0.14144, 0.06001; computed from the file, and
//!    checked against those digits), σ² our image mean's variance plus the
//!    reference's (1.05·10⁻³)²/256².
//!
//! Breakages these tests catch (each verified by editing `path.rs`): no MIS
//! weight on emitter hits (furnaces, GI mean z ≈ +70, depth 2 ≠ direct);
//! no division by the roulette survival probability (furnaces, z ≈ −1300;
//! GI mean z ≈ −30); NEE not dividing by the light-pick probability (closed
//! furnace, two-light Cornell box); `max_depth` off by one (closed furnace
//! by depth, depth 2 ≠ direct).
//!
//! Seeds are fixed: the outcome is deterministic. `cargo test --release -p
//! mcrender-render --test path_tracer -- --nocapture` prints every statistic.

mod common;

use std::sync::OnceLock;

use glam::{DVec3, Vec3};
use rayon::prelude::*;
use render::bsdf::{Bsdf, Diffuse, Material, Sides};
use render::film::Film;
use render::image_io::Image;
use render::integrator::{DirectSettings, DirectionSampler, Integrator, PathSettings};
use render::light::LightSampling;
use render::light::{ConstantLight, Light};
use render::scene::{
    CameraDescription, FilmDescription, FilterDescription, Geometry, IntegratorDescription,
    MaterialDescription, Rgb, SceneDescription, ShapeDescription,
};
use render::shape::{Parallelogram, Shape, Sphere};
use render::world::{LightPick, World};
use sampling::{Sampler, SamplerKind};

use common::{
    ZTest, cornell, image_mean_and_se, reference, render_sampled, render_with, residual_mean_test,
    sidak_z,
};

// ---------------------------------------------------------------------------
// 1. Furnaces

/// Furnace films are one 16 × 16 tile; the cases run in parallel.
const FURNACE_FILM: u32 = 16;
/// The image mean must lie within this many of its standard errors.
const Z_MEAN: f64 = 4.0;
/// The per-pixel tests of one furnace case: α over all its pixel channels.
const FURNACE_PIXEL_ALPHA: f64 = 1e-4;
/// The relative bias of its image mean that every furnace case detects with
/// probability 0.9: its relative SE is at most this / (`Z_MEAN` + 1.28). (The
/// closed furnace's cases reach 0.8 %, the convex one's 1.1–1.7 %; the
/// estimators' 0.5 % is the closed forms' and Cornell GI's, whose samples
/// are cheaper to make precise.)
const FURNACE_DETECTABLE: f64 = 0.02;
/// Relative floor of every tolerance: f32 rounding of zero-variance estimators.
const FLOOR: f64 = 1e-5;

/// Closed furnace: albedo and inner emission.
const CLOSED_ALBEDO: f32 = 0.5;
const CLOSED_EMISSION: f32 = 0.5;
/// Convex furnace: albedo and environment.
const CONVEX_ALBEDO: [f32; 3] = [0.8, 0.6, 0.4];
const CONVEX_ENVIRONMENT: [f32; 3] = [0.5, 1.0, 2.0];

fn diffuse(name: &str, reflectance: Rgb) -> MaterialDescription {
    MaterialDescription {
        name: name.into(),
        material: Material::new(Bsdf::Diffuse(Diffuse::new(reflectance)), Sides::FrontOnly),
    }
}

fn scene(
    camera: CameraDescription,
    material: MaterialDescription,
    sphere: ShapeDescription,
    emitters: Vec<Light>,
) -> SceneDescription {
    SceneDescription {
        source: "path_tracer furnace".into(),
        camera,
        film: FilmDescription::new(FURNACE_FILM, FURNACE_FILM, FilterDescription::Box),
        spp: 1,
        sampler: sampling::SamplerKind::Independent,
        integrator: IntegratorDescription::default(),
        materials: vec![material],
        shapes: vec![sphere],
        emitters,
        warnings: Vec::new(),
    }
}

/// The camera inside a unit sphere whose inner face is diffuse and emits,
/// with an environment outside that no ray reaches.
fn closed_furnace() -> SceneDescription {
    let sphere = ShapeDescription {
        name: "inward sphere".into(),
        geometry: Geometry::Shape(Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        })),
        material: 0,
        emission: Some(Rgb::splat(CLOSED_EMISSION)),
        flip_normals: true,
    };
    // Off centre and looking obliquely, 70°: pixels see points at many distances.
    let eye = Vec3::new(0.3, -0.2, 0.1);
    scene(
        common::camera(eye, Vec3::new(-0.4, 0.5, 1.0), Vec3::Y, 70.0),
        diffuse("grey", Rgb::splat(CLOSED_ALBEDO)),
        sphere,
        vec![Light::Constant(ConstantLight {
            radiance: Rgb::new(3.0, 2.0, 1.0),
        })],
    )
}

/// A unit diffuse sphere filling the view (seen from 4 m through 10°, every
/// pixel lies inside its 14.5° angular radius) in a constant environment.
fn convex_furnace() -> SceneDescription {
    let sphere = ShapeDescription {
        name: "ball".into(),
        geometry: Geometry::Shape(Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        })),
        material: 0,
        emission: None,
        flip_normals: false,
    };
    scene(
        common::camera(
            Vec3::new(1.0, 2.0, 3.5).normalize() * 4.0,
            Vec3::ZERO,
            Vec3::Y,
            10.0,
        ),
        diffuse("ball", Vec3::from_array(CONVEX_ALBEDO)),
        sphere,
        vec![Light::Constant(ConstantLight {
            radiance: Vec3::from_array(CONVEX_ENVIRONMENT),
        })],
    )
}

/// The closed furnace's exact radiance for `max_depth` (−1: unbounded).
fn closed_expected(max_depth: i32) -> f64 {
    let (rho, le) = (f64::from(CLOSED_ALBEDO), f64::from(CLOSED_EMISSION));
    match max_depth {
        d if d < 0 => le / (1.0 - rho),
        d => le * (1.0 - rho.powi(d)) / (1.0 - rho),
    }
}

const BOUNCES: [DirectionSampler; 4] = [
    DirectionSampler::Bsdf,
    DirectionSampler::Cosine,
    DirectionSampler::UniformHemisphere,
    DirectionSampler::ThetaPhi,
];

/// NEE off with every bounce technique; NEE on with every bounce technique
/// and, across the cases, both light-sampling techniques and all three picks.
fn furnace_settings(max_depth: i32, rr_depth: u32) -> Vec<PathSettings> {
    let base = PathSettings::new(max_depth, rr_depth);
    let mut all: Vec<PathSettings> = BOUNCES
        .iter()
        .map(|&bounce| PathSettings {
            nee: false,
            bounce,
            ..base
        })
        .collect();
    let lights = [
        (LightSampling::SolidAngle, LightPick::Power),
        (LightSampling::Area, LightPick::Uniform),
        (LightSampling::SolidAngle, LightPick::Area),
        (LightSampling::Auto, LightPick::Power),
        (LightSampling::Auto, LightPick::Bvh),
    ];
    for (i, &bounce) in BOUNCES.iter().enumerate() {
        for (j, &(light_sampling, light_pick)) in lights.iter().enumerate() {
            // bsdf bounces with every light setting, the others with one each.
            if bounce == DirectionSampler::Bsdf || i % lights.len() == j {
                all.push(PathSettings {
                    nee: true,
                    bounce,
                    light_sampling,
                    light_pick,
                    ..base
                });
            }
        }
    }
    all
}

fn describe(s: &PathSettings) -> String {
    let nee = if s.nee {
        format!(
            "NEE {:?}/{}",
            s.light_sampling,
            s.light_pick.name().to_owned() + " pick"
        )
    } else {
        "NEE off".to_owned()
    };
    format!(
        "depth {:>2} rr {} {:?} bounces, {nee}",
        s.max_depth, s.rr_depth, s.bounce
    )
}

/// Render a furnace case and check it against `expected` per pixel and for the
/// image mean; `Err` says what failed. Either way the message has the numbers.
fn check_furnace(
    scene: &SceneDescription,
    world: &World,
    settings: PathSettings,
    expected: DVec3,
    (spp, sampler): (u32, SamplerKind),
    seed: u64,
) -> Result<String, String> {
    let film = render_sampled(
        world,
        &Integrator::Path(settings),
        (scene.film.width, scene.film.height),
        spp,
        0,
        seed,
        Sampler::new(sampler, spp),
    );
    let mut failures = Vec::new();
    if film.rejected_samples() != 0 {
        failures.push(format!("{} non-finite samples", film.rejected_samples()));
    }
    // Per pixel.
    let expected_image = Image::from_fn(film.width(), film.height(), |_, _| expected.as_vec3());
    let variance = film.variance_of_mean_image();
    let z_pixel = sidak_z(FURNACE_PIXEL_ALPHA, expected_image.pixels().len() * 3);
    let pixels = ZTest::new(
        &film.mean_image(),
        &expected_image,
        |i, c| f64::from(variance.pixels()[i][c]),
        z_pixel,
        FLOOR * expected.max_element(),
    );
    if pixels.passed != pixels.total {
        failures.push(format!(
            "{} pixel channels off",
            pixels.total - pixels.passed
        ));
    }
    // The image mean.
    let (mean, se) = image_mean_and_se(&film);
    // z of the image mean; 0 where the error is within f32 rounding (the
    // zero-variance cases).
    let z_mean = DVec3::from_array(std::array::from_fn(|c| {
        let error = mean[c] - expected[c];
        if error.abs() <= FLOOR * expected[c] {
            0.0
        } else {
            error / se[c]
        }
    }));
    for c in 0..3 {
        if (mean[c] - expected[c]).abs() > Z_MEAN * se[c] + FLOOR * expected[c] {
            failures.push(format!("channel {c}: mean z = {:+.2}", z_mean[c]));
        }
        if se[c] * (Z_MEAN + 1.28) > FURNACE_DETECTABLE * expected[c] {
            failures.push(format!(
                "channel {c}: standard error {:.2e} cannot see a bias of {FURNACE_DETECTABLE}",
                se[c]
            ));
        }
    }
    let line = format!(
        "{:<55} {} mean {:.5} {:.5} {:.5} (expected {:.5} {:.5} {:.5}), SE {:.1e}, z {:+.2} {:+.2} {:+.2}; pixels: {pixels}",
        describe(&settings),
        sampler.name(),
        mean.x,
        mean.y,
        mean.z,
        expected.x,
        expected.y,
        expected.z,
        se.max_element(),
        z_mean.x,
        z_mean.y,
        z_mean.z,
    );
    if failures.is_empty() {
        Ok(line)
    } else {
        Err(format!("{line}\n    FAILED: {}", failures.join("; ")))
    }
}

/// Run the furnace cases in parallel with `sampler`, print every line, fail
/// on any failure.
fn run_furnace(
    title: &str,
    scene: &SceneDescription,
    sampler: SamplerKind,
    cases: Vec<(PathSettings, DVec3, u32)>,
) {
    let world = World::build(scene).expect("the furnace builds");
    let results: Vec<Result<String, String>> = cases
        .par_iter()
        .enumerate()
        .map(|(i, &(settings, expected, spp))| {
            let seed = 1000 + i as u64;
            check_furnace(scene, &world, settings, expected, (spp, sampler), seed)
        })
        .collect();
    println!("{title}:");
    for result in &results {
        match result {
            Ok(line) | Err(line) => println!("  {line}"),
        }
    }
    let failed: Vec<&String> = results.iter().filter_map(|r| r.as_ref().err()).collect();
    assert!(
        failed.is_empty(),
        "{} of {} {title} cases failed:\n{}",
        failed.len(),
        results.len(),
        failed
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn closed_furnace_is_exactly_one_with_all_bounces() {
    let scene = closed_furnace();
    let mut cases: Vec<(PathSettings, DVec3, u32)> = furnace_settings(-1, 2)
        .into_iter()
        .map(|s| (s, DVec3::splat(closed_expected(-1)), 512))
        .collect();
    // And depth by depth: Le · (1 + ρ + … + ρ^(d−1)), no roulette before the end.
    for max_depth in 1..=4 {
        for nee in [false, true] {
            let settings = PathSettings {
                nee,
                ..PathSettings::new(max_depth, 5)
            };
            cases.push((settings, DVec3::splat(closed_expected(max_depth)), 128));
        }
    }
    // Depth 2 (direct lighting of the inner wall) has a standard error of
    // ~10⁻⁴: the sharpest test of the MIS weights of every technique pair.
    for settings in furnace_settings(2, 5).into_iter().filter(|s| s.nee) {
        cases.push((settings, DVec3::splat(closed_expected(2)), 512));
    }
    let title = "closed furnace (expected 1)";
    run_furnace(title, &scene, SamplerKind::Independent, cases);
}

#[test]
fn convex_furnace_shows_albedo_times_environment() {
    let scene = convex_furnace();
    let expected = Vec3::from_array(CONVEX_ALBEDO).as_dvec3()
        * Vec3::from_array(CONVEX_ENVIRONMENT).as_dvec3();
    let cases = furnace_settings(-1, 1)
        .into_iter()
        .chain(furnace_settings(3, 5))
        .map(|s| (s, expected, 512))
        .collect();
    let title = "convex furnace (expected ρL)";
    run_furnace(title, &scene, SamplerKind::Independent, cases);
}

/// Unbiasedness under the stratified and Sobol samplers, on a representative
/// subset: the closed furnace unbounded (roulette from 2 segments, so every
/// vertex's block is used) and at depth 2, the convex furnace at depth 3, BSDF
/// bounces with and without NEE. The per-pixel standard errors assume
/// independent samples: under these samplers they overestimate the error, so
/// the test is conservative for them.
#[test]
fn furnaces_hold_under_every_sampler() {
    let bsdf = |s: &PathSettings| s.bounce == DirectionSampler::Bsdf;
    let closed = closed_furnace();
    let convex = convex_furnace();
    let convex_expected = Vec3::from_array(CONVEX_ALBEDO).as_dvec3()
        * Vec3::from_array(CONVEX_ENVIRONMENT).as_dvec3();
    for sampler in [SamplerKind::Stratified, SamplerKind::Sobol] {
        let cases = furnace_settings(-1, 2)
            .into_iter()
            .filter(bsdf)
            .map(|s| (s, DVec3::splat(closed_expected(-1)), 256))
            .chain(
                furnace_settings(2, 5)
                    .into_iter()
                    .filter(|s| bsdf(s) && s.nee)
                    .map(|s| (s, DVec3::splat(closed_expected(2)), 256)),
            )
            .collect();
        let title = format!("closed furnace (expected 1), {} sampler", sampler.name());
        run_furnace(&title, &closed, sampler, cases);
        let cases = furnace_settings(3, 5)
            .into_iter()
            .filter(bsdf)
            .map(|s| (s, convex_expected, 128))
            .collect();
        let title = format!("convex furnace (expected ρL), {} sampler", sampler.name());
        run_furnace(&title, &convex, sampler, cases);
    }
}

// ---------------------------------------------------------------------------
// 2.–5. The Cornell box

/// Mitsuba's reference: `path`, max_depth −1, rr_depth 5, 32768 spp.
const GI_REFERENCE: &str = "cornell_gi_box.exr";
/// Its estimated RMSE (shared/refs/README.md).
const GI_REFERENCE_RMSE: f64 = 1.05e-3;
/// Its mean RGB as published (5 digits).
const GI_REFERENCE_MEAN: [f64; 3] = [0.24442, 0.14144, 0.06001];
/// The GI renders are 128² (the camera adapts to the film: a pixel is exactly
/// a 2 × 2 block of the reference's), so the reference is block-averaged and
/// its RMSE halves. At 256² and 32 spp the per-pixel estimates are too skewed
/// for a Z-test (regions lit by rare paths, such as the small box's front
/// face, have mostly zero samples): 99.49 % pass. At 128² and 128 spp, the
/// same cost, 99.96 % do.
const GI_SIZE: u32 = 128;
/// Seeds of the GI renders, and samples per pixel of each.
const GI_SEEDS: [u64; 4] = [101, 102, 103, 104];
const GI_SPP: u32 = 32;
/// The per-pixel tests: α over all pixel channels (Šidák), and the fraction
/// of pixel channels that must pass.
const IMAGE_ALPHA: f64 = 0.01;
const MIN_PASS_FRACTION: f64 = 0.9975;
/// The mean of z over all pixel channels must lie within ±0.25. A Šidák-
/// corrected per-pixel test is blind to a small bias shared by all pixels
/// (without the MIS weight on emitter hits, direct light counts twice and
/// still 99.99 % of the GI pixel channels pass, but the mean z is +0.92);
/// unbiased renders here give −0.13 (the skew of 128-spp GI pixel estimates)
/// to +0.06.
const MAX_MEAN_Z: f64 = 0.25;

/// `image` reduced by `k × k` block means (in f64).
fn block_mean(image: &Image, k: u32) -> Image {
    Image::from_fn(image.width() / k, image.height() / k, |x, y| {
        let mut sum = DVec3::ZERO;
        for j in 0..k {
            for i in 0..k {
                sum += image.get(x * k + i, y * k + j).as_dvec3();
            }
        }
        (sum / f64::from(k * k)).as_vec3()
    })
}

/// The path tracer with Mitsuba's defaults (NEE by solid angle, lights ∝
/// power, BSDF bounces) and the given depths.
fn mitsuba_path(max_depth: i32, rr_depth: u32) -> Integrator {
    Integrator::Path(PathSettings::new(max_depth, rr_depth))
}

/// One full-resolution GI film per seed, rendered once for the tests that use them.
fn gi_films() -> &'static [Film] {
    static FILMS: OnceLock<Vec<Film>> = OnceLock::new();
    FILMS.get_or_init(|| {
        let (scene, world) = small_cornell(GI_SIZE);
        let size = (scene.film.width, scene.film.height);
        GI_SEEDS
            .iter()
            .map(|&seed| render_with(&world, &mitsuba_path(-1, 5), size, GI_SPP, 0, seed))
            .collect()
    })
}

fn image_z_threshold(width: u32, height: u32) -> f64 {
    sidak_z(IMAGE_ALPHA, (3 * width * height) as usize)
}

fn assert_pass_fraction(what: &str, test: &ZTest) {
    println!("{what}: {test}");
    assert!(
        test.pass_fraction() >= MIN_PASS_FRACTION,
        "{what}: only {test}"
    );
    assert!(test.mean_z.abs() <= MAX_MEAN_Z, "{what}: biased, {test}");
}

#[test]
fn cornell_gi_matches_mitsuba_per_pixel() {
    let films = gi_films();
    let mut film = films[0].clone();
    for other in &films[1..] {
        film.merge(other).expect("films of the same size");
    }
    assert_eq!(film.rejected_samples(), 0, "no non-finite samples");
    let k = 256 / GI_SIZE;
    let reference = block_mean(&reference(GI_REFERENCE), k);
    let z = image_z_threshold(film.width(), film.height());
    let rmse = GI_REFERENCE_RMSE / f64::from(k);
    let test = ZTest::against_reference(&film, &reference, rmse, z, 0.0);
    assert_pass_fraction(
        &format!(
            "Cornell GI {GI_SIZE}², {} spp vs Mitsuba 32768 spp ({k}×{k} block means)",
            GI_SPP as usize * GI_SEEDS.len()
        ),
        &test,
    );
}

#[test]
fn cornell_gi_image_mean_matches_mitsuba_for_every_seed() {
    let films = gi_films();
    let reference = reference(GI_REFERENCE);
    let pixels = reference.pixels().len() as f64;
    let reference_mean = reference.mean();
    // The reference file is the one whose mean was published.
    for c in 0..3 {
        assert!(
            (reference_mean[c] - GI_REFERENCE_MEAN[c]).abs() <= 5e-6,
            "reference mean {reference_mean:?} is not the published {GI_REFERENCE_MEAN:?}"
        );
    }
    let reference_se = GI_REFERENCE_RMSE / pixels.sqrt();
    let mut union = films[0].clone();
    for other in &films[1..] {
        union.merge(other).expect("films of the same size");
    }
    let mut failures = Vec::new();
    let cases = films
        .iter()
        .zip(GI_SEEDS.map(|s| format!("seed {s}")))
        .chain(std::iter::once((&union, "union".to_owned())));
    for (film, name) in cases {
        let (mean, se) = image_mean_and_se(film);
        let sigma = (se * se + DVec3::splat(reference_se * reference_se)).map(f64::sqrt);
        let z = (mean - reference_mean) / sigma;
        println!(
            "Cornell GI mean, {name}: {:.5} {:.5} {:.5} (Mitsuba {:.5} {:.5} {:.5}), SE {:.1e} {:.1e} {:.1e}, z {:+.2} {:+.2} {:+.2}",
            mean.x,
            mean.y,
            mean.z,
            reference_mean.x,
            reference_mean.y,
            reference_mean.z,
            se.x,
            se.y,
            se.z,
            z.x,
            z.y,
            z.z
        );
        if z.abs().max_element() > Z_MEAN {
            failures.push(format!("{name}: z = {z:?}"));
        }
    }
    assert!(failures.is_empty(), "image means off: {failures:?}");
}

/// Cornell GI under the stratified and Sobol samplers against Mitsuba's
/// reference (independent of our samplers): the per-pixel test (the film's
/// SE is an upper bound under these samplers) and the image mean by
/// [`residual_mean_test`], whose variance is right for them, detecting a
/// 0.5 % bias of it. Roulette and every vertex's dimension block are used, so
/// a sampler whose dimensions correlate along a path (a block reused, a pair
/// misaligned) shows here where the furnaces, whose estimates depend only on
/// roulette numbers, cannot.
#[test]
fn cornell_gi_matches_mitsuba_under_the_stratified_and_sobol_samplers() {
    let (scene, world) = small_cornell(GI_SIZE);
    let size = (scene.film.width, scene.film.height);
    let k = 256 / GI_SIZE;
    let reference = block_mean(&reference(GI_REFERENCE), k);
    let z = image_z_threshold(size.0, size.1);
    let rmse = GI_REFERENCE_RMSE / f64::from(k);
    let failures: Vec<String> = [SamplerKind::Stratified, SamplerKind::Sobol]
        .par_iter()
        .flat_map_iter(|&sampler| {
            let spp = 64;
            let film = render_sampled(
                &world,
                &mitsuba_path(-1, 5),
                size,
                spp,
                0,
                201,
                Sampler::new(sampler, spp),
            );
            let what = format!(
                "Cornell GI {GI_SIZE}², {spp} spp, {} sampler",
                sampler.name()
            );
            let pixels = ZTest::against_reference(&film, &reference, rmse, z, 0.0);
            let (mean_z, detectable) = residual_mean_test(&film.mean_image(), &reference, Z_MEAN);
            println!(
                "{what}: {pixels}; image mean z {:+.2} {:+.2} {:+.2}, detects {:.2} %",
                mean_z.x,
                mean_z.y,
                mean_z.z,
                100.0 * detectable.max_element()
            );
            let mut failures = Vec::new();
            if pixels.pass_fraction() < MIN_PASS_FRACTION {
                failures.push(format!("{what}: {pixels}"));
            }
            if mean_z.abs().max_element() > Z_MEAN || detectable.max_element() > 0.005 {
                failures.push(format!(
                    "{what}: image mean z {mean_z}, detects {detectable}"
                ));
            }
            failures
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The Cornell box at `size`², for the tests that compare two renders of ours.
fn small_cornell(size: u32) -> (SceneDescription, World) {
    let mut scene = cornell();
    scene.film.width = size;
    scene.film.height = size;
    let world = World::build(&scene).expect("the scene builds");
    (scene, world)
}

/// The image means of two independent renders within 4 standard errors.
fn assert_same_mean(what: &str, a: &Film, b: &Film) {
    let ((ma, sa), (mb, sb)) = (image_mean_and_se(a), image_mean_and_se(b));
    let z = (ma - mb) / (sa * sa + sb * sb).map(f64::sqrt);
    println!(
        "{what}: image means {:.5} {:.5} {:.5} vs {:.5} {:.5} {:.5}, z {:+.2} {:+.2} {:+.2}",
        ma.x, ma.y, ma.z, mb.x, mb.y, mb.z, z.x, z.y, z.z
    );
    assert!(
        z.abs().max_element() <= Z_MEAN,
        "{what}: image means differ, z = {z:?}"
    );
}

/// The per-pixel Z-test between two independent renders (σ² the sum of both
/// variances), and the test of their image means.
fn assert_same_image(what: &str, a: &Film, b: &Film) {
    assert_eq!(a.rejected_samples() + b.rejected_samples(), 0);
    let z = image_z_threshold(a.width(), a.height());
    assert_pass_fraction(what, &ZTest::between(a, b, z, 0.0));
    assert_same_mean(what, a, b);
}

/// The Cornell box with its light replaced by two larger ones side by side
/// (0.8 × 1.2 m each under the ceiling, radiances 1 : 3, the total power 8.2
/// times the original): NEE off then hits a light often enough for per-pixel
/// estimates near normal, and NEE's light pick matters.
fn two_light_cornell(size: u32) -> (SceneDescription, World) {
    let mut scene = cornell();
    scene.film.width = size;
    scene.film.height = size;
    let light = scene
        .shapes
        .iter()
        .position(|s| s.emission.is_some())
        .expect("the Cornell box has a light");
    let template = scene.shapes.remove(light);
    let base = template.emission.expect("it emits") / 8.0;
    for (name, x0, scale) in [("light-left", -0.8, 1.0), ("light-right", 0.0, 3.0)] {
        scene.shapes.push(ShapeDescription {
            name: name.into(),
            // Front face edge_u × edge_v = −y: facing down, as the original.
            geometry: Geometry::Shape(Shape::Parallelogram(Parallelogram {
                corner: Vec3::new(x0, 0.99, -0.6),
                edge_u: Vec3::new(0.8, 0.0, 0.0),
                edge_v: Vec3::new(0.0, 0.0, 1.2),
            })),
            emission: Some(base * scale),
            ..template.clone()
        });
    }
    let world = World::build(&scene).expect("the scene builds");
    (scene, world)
}

/// max_depth 3 without NEE and with NEE (solid angle, ∝ power; area, uniform
/// pick) on `world`, `spp_off` and `spp_on` samples per pixel.
fn nee_on_off(
    what: &str,
    world: &World,
    size: u32,
    (spp_off, spp_on): (u32, u32),
    per_pixel: bool,
) {
    let without = Integrator::Path(PathSettings {
        nee: false,
        ..PathSettings::new(3, 5)
    });
    let off = render_with(world, &without, (size, size), spp_off, 0, 31);
    for (i, (light_sampling, light_pick)) in [
        (LightSampling::SolidAngle, LightPick::Power),
        (LightSampling::Area, LightPick::Uniform),
        (LightSampling::Auto, LightPick::Power),
        (LightSampling::Auto, LightPick::Bvh),
    ]
    .into_iter()
    .enumerate()
    {
        let with = Integrator::Path(PathSettings {
            light_sampling,
            light_pick,
            ..PathSettings::new(3, 5)
        });
        let on = render_with(world, &with, (size, size), spp_on, 0, 32 + i as u64);
        let what = format!(
            "{what}, max_depth 3, NEE {light_sampling:?}/{} pick vs NEE off",
            light_pick.name()
        );
        if per_pixel {
            assert_same_image(&what, &on, &off);
        } else {
            assert_same_mean(&what, &on, &off);
        }
    }
}

#[test]
fn one_bounce_is_the_same_with_and_without_nee() {
    // Per pixel, with two large lights: 32², 1024 spp without NEE.
    let (_, world) = two_light_cornell(32);
    nee_on_off("two-light Cornell box 32²", &world, 32, (1024, 256), true);
    // With the original small light, NEE off finds it by rare chance: even at
    // 4096 spp on 32² only 99.54 % of the pixel channels pass (rms z 1.18;
    // the failures are pixels whose few light hits underestimate both mean
    // and variance). The image means, sums over 10⁶ samples, must still agree.
    let (_, world) = small_cornell(32);
    nee_on_off("Cornell box 32²", &world, 32, (2048, 256), false);
}

#[test]
fn depth_two_is_the_direct_integrators_mis() {
    let (scene, world) = small_cornell(128);
    let size = (scene.film.width, scene.film.height);
    let path = render_with(&world, &mitsuba_path(2, 5), size, 32, 0, 41);
    let direct = render_with(
        &world,
        &Integrator::Direct(DirectSettings::default()),
        size,
        32,
        0,
        42,
    );
    assert_same_image("max_depth 2 vs direct mis", &path, &direct);
}
