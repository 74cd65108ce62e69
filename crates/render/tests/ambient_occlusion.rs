//! Ambient occlusion (`Integrator::Ao`) against its closed forms, through
//! the whole pipeline, for each of its three samplers, with the power to see
//! a bias of 0.5 %.
//!
//! The receiver is the plane z = 0 (a 20 × 20 rectangle), seen from
//! (0, 0, 1/2) straight down through a 10° field of view: every pixel sees a
//! point |x|, |y| < 0.05 whose surroundings are the same, so each of the
//! 16 × 16 pixel means is an independent replicate of one number
//! (Owen-scrambled Sobol points per pixel, or independent ones). Closed
//! forms, with AO = 1/π ∫ V_r cos θ dω:
//!
//! - an open plane: AO = 1, for any distance r;
//! - under a parallel cover at height h = 1 (another 20 × 20 rectangle): a
//!   direction with cos θ = z meets the cover at distance h/z, so it is
//!   blocked within r iff z > h/r, and AO = 2 ∫₀^min(1, h/r) z dz =
//!   min(1, h/r)²: 1/4 at r = 2, 1/16 at r = 4, 1 at r = 1/2 (the cover is out
//!   of reach). The cover's edge is 10 away, beyond every r tested, so the
//!   finite rectangles change nothing.
//!
//! Acceptance, as `direct_closed_forms.rs`: `|mean − AO| ≤ t·SE + 10⁻⁶`
//! with t the Student-t quantile (255 degrees of freedom) Šidák-corrected
//! over [`TESTS`] at α = 0.01, SE the spread of the 256 pixel means / 16; each
//! render doubles its spp until `SE ≤ 0.5 % · AO / (t + 1.28)`, so that a
//! relative bias of 0.5 % fails with probability ≥ 0.9. Under cosine
//! sampling every open direction weighs 1, so the open plane is exactly 1.

mod common;

use glam::Vec3;
use render::bsdf::{Bsdf, Diffuse, Material};
use render::integrator::{AoSettings, DirectionSampler, Integrator};
use render::light::{ConstantLight, Light};
use render::scene::{
    FilmDescription, FilterDescription, Geometry, IntegratorDescription, IntegratorKind,
    MaterialDescription, Rgb, SceneDescription, ShapeDescription,
};
use render::shape::{Parallelogram, Shape};
use render::world::World;
use sampling::{Sampler, SamplerKind};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// One 16 × 16 tile: 256 replicates.
const FILM: u32 = 16;
/// The bias tests of the file, over which α = 0.01 is Šidák-corrected.
const TESTS: usize = 40;
/// The relative bias each test detects with probability 0.9.
const DETECTABLE: f64 = 0.005;
/// The most spp a render doubles to.
const MAX_SPP: u32 = 1 << 14;

/// A 20 × 20 square in the plane z = `z`, facing +z (−z if `down`).
fn square(name: &str, z: f32, down: bool) -> ShapeDescription {
    let (u, v) = (Vec3::X * 20.0, Vec3::Y * 20.0);
    let (edge_u, edge_v) = if down { (v, u) } else { (u, v) };
    ShapeDescription {
        name: name.into(),
        geometry: Geometry::Shape(Shape::Parallelogram(Parallelogram {
            corner: Vec3::new(-10.0, -10.0, z),
            edge_u,
            edge_v,
        })),
        material: 0,
        emission: None,
        flip_normals: false,
    }
}

/// The receiver plane, under a cover at height 1 if `covered`, lit by a
/// constant environment (which ambient occlusion ignores: a scene needs a light).
fn scene(covered: bool) -> SceneDescription {
    let mut shapes = vec![square("floor", 0.0, false)];
    if covered {
        shapes.push(square("cover", 1.0, true));
    }
    SceneDescription {
        source: "ambient_occlusion".into(),
        camera: common::camera(Vec3::new(0.0, 0.0, 0.5), Vec3::ZERO, Vec3::Y, 10.0),
        film: FilmDescription::new(FILM, FILM, FilterDescription::Box),
        spp: 1,
        sampler: SamplerKind::Sobol,
        integrator: IntegratorDescription {
            kind: IntegratorKind::Ao,
            ..Default::default()
        },
        materials: vec![MaterialDescription {
            name: "grey".into(),
            material: Material::one_sided(Bsdf::Diffuse(Diffuse::new(Rgb::splat(0.5)))),
        }],
        shapes,
        emitters: vec![Light::Constant(ConstantLight { radiance: Rgb::ONE })],
        warnings: Vec::new(),
    }
}

/// The mean of the pixel means (red channel: AO is grey) and its standard
/// error from their spread, at `spp`.
fn estimate(world: &World, settings: AoSettings, kind: SamplerKind, spp: u32) -> (f64, f64) {
    let film = common::render_sampled(
        world,
        &Integrator::Ao(settings),
        (FILM, FILM),
        spp,
        0,
        7,
        Sampler::new(kind, spp),
    );
    let means: Vec<f64> = film
        .mean_image()
        .pixels()
        .iter()
        .map(|p| f64::from(p.x))
        .collect();
    let n = means.len() as f64;
    let mean = means.iter().sum::<f64>() / n;
    let variance = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (variance / n).sqrt())
}

/// The Šidák-corrected two-sided Student-t threshold of one test.
fn threshold() -> f64 {
    let per_test = 1.0 - (1.0f64 - 0.01).powf(1.0 / TESTS as f64);
    let t = StudentsT::new(0.0, 1.0, f64::from(FILM * FILM) - 1.0).expect("valid t");
    t.inverse_cdf(1.0 - per_test / 2.0)
}

const SAMPLERS: [DirectionSampler; 3] = [
    DirectionSampler::UniformHemisphere,
    DirectionSampler::ThetaPhi,
    DirectionSampler::Cosine,
];

#[test]
fn ambient_occlusion_matches_the_closed_forms() {
    let t = threshold();
    let (open, covered) = (
        World::build(&scene(false)).expect("the open plane builds"),
        World::build(&scene(true)).expect("the covered plane builds"),
    );
    // (world, distance, closed form)
    let cases = [
        (&open, f32::INFINITY, 1.0),
        (&open, 0.5, 1.0),
        (&covered, 0.5, 1.0),
        (&covered, 2.0, 0.25),
        (&covered, 4.0, 1.0 / 16.0),
    ];
    let mut failures = Vec::new();
    let mut tests = 0;
    for (world, distance, expected) in cases {
        for sampler in SAMPLERS {
            for (kind, samples) in [
                (SamplerKind::Sobol, 1),
                (SamplerKind::Independent, 1),
                (SamplerKind::Sobol, 3),
            ] {
                if kind == SamplerKind::Independent
                    && (distance != 2.0 || sampler != DirectionSampler::UniformHemisphere)
                {
                    continue; // one case suffices: the estimator is the same
                }
                tests += 1;
                let settings = AoSettings {
                    sampler,
                    distance,
                    samples,
                };
                let target = DETECTABLE * expected / (t + 1.28);
                let mut spp = 64;
                let (mean, se) = loop {
                    let (mean, se) = estimate(world, settings, kind, spp);
                    if se <= target || spp >= MAX_SPP {
                        break (mean, se);
                    }
                    spp *= 2;
                };
                let line = format!(
                    "{sampler:?} ×{samples} {kind:?}, r = {distance}: {mean:.6} ± {se:.2e} at {spp} spp, expected {expected:.6}"
                );
                eprintln!("{line}");
                if se > target {
                    failures.push(format!("{line}: not precise enough (SE > {target:.2e})"));
                }
                if (mean - expected).abs() > t * se + 1e-6 {
                    failures.push(format!(
                        "{line}: |z| = {:.1} > {t:.2}",
                        (mean - expected).abs() / se
                    ));
                }
            }
        }
    }
    assert!(
        tests <= TESTS,
        "{tests} tests, the threshold assumes {TESTS}"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Cosine sampling of an open plane: every sample weighs 1 (f32 rounding aside).
#[test]
fn cosine_sampling_of_an_open_plane_is_exactly_one() {
    let world = World::build(&scene(false)).expect("builds");
    let settings = AoSettings {
        sampler: DirectionSampler::Cosine,
        distance: f32::INFINITY,
        samples: 2,
    };
    let film = common::render_with(&world, &Integrator::Ao(settings), (FILM, FILM), 8, 0, 1);
    for p in film.mean_image().pixels() {
        assert!((p - Vec3::ONE).abs().max_element() < 1e-6, "{p}");
    }
}

/// The Mitsuba XML parameters (Mitsuba 0.6's `ao` names) and their checks.
#[test]
fn the_scene_file_sets_samples_distance_and_sampling() {
    let xml = |params: &str| {
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("ambient_occlusion");
        std::fs::create_dir_all(&dir).expect("create the directory");
        let path = dir.join("ao.xml");
        std::fs::write(
            &path,
            format!(
                r#"<scene version="3.0.0"><integrator type="ao">{params}</integrator>
<emitter type="constant"/><shape type="rectangle"/></scene>"#
            ),
        )
        .expect("write the scene");
        render::load::load_scene(Some(&path), &[], None).map(|l| l.scene.integrator)
    };
    let description = xml(
        r#"<integer name="shading_samples" value="4"/><float name="ray_length" value="2.5"/><string name="strategy" value="theta-phi"/>"#,
    )
    .expect("a valid ao integrator");
    assert_eq!(
        Integrator::new(&description),
        Ok(Integrator::Ao(AoSettings {
            sampler: DirectionSampler::ThetaPhi,
            distance: 2.5,
            samples: 4,
        }))
    );
    let defaults = Integrator::new(&xml("").expect("defaults"));
    assert_eq!(
        defaults,
        Ok(Integrator::Ao(AoSettings {
            sampler: DirectionSampler::Cosine,
            distance: f32::INFINITY,
            samples: 1,
        }))
    );
    for bad in [
        r#"<float name="ray_length" value="0"/>"#,
        r#"<integer name="shading_samples" value="0"/>"#,
        r#"<string name="strategy" value="bsdf"/>"#,
    ] {
        let description = xml(bad).expect("parses");
        assert!(Integrator::new(&description).is_err(), "{bad}");
    }
}
