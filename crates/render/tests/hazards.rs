//! Numerical hygiene: the hazard scene of tests/data/hazards (zero-area and
//! needle triangles, grazing rays, lights lying in and touching surfaces,
//! sizes from 10⁻⁴ to 10⁵) renders with every integrator and strategy without
//! a single NaN or infinite sample; the film counts any it rejects.

mod common;

use std::path::Path;

use render::film::Film;
use render::integrator::{DirectSettings, DirectionSampler, Integrator, PathSettings, Strategy};
use render::light::LightSampling;
use render::load::load_scene;
use render::world::{LightPick, World};

use common::render_with;

/// Film side and samples per pixel: small, the point is every code path.
const RES: u32 = 48;
const SPP: u32 = 8;

fn hazard_world() -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hazards/scene.xml");
    let loaded = load_scene(Some(&path), &[], None).expect("the hazard scene loads");
    // The repeated-vertex and the collinear triangle of needles.obj.
    assert_eq!(loaded.degenerate_triangles, 2);
    World::build(&loaded.scene).expect("the hazard scene builds")
}

/// The integrators under test, by name: Mitsuba's path tracer and its
/// variants, and the direct integrator with every strategy.
fn integrators() -> Vec<(String, Integrator)> {
    let path = PathSettings::new(-1, 5);
    let mut all = vec![
        ("path".to_owned(), Integrator::Path(path)),
        (
            "path, NEE off".to_owned(),
            Integrator::Path(PathSettings { nee: false, ..path }),
        ),
    ];
    for bounce in [
        DirectionSampler::UniformHemisphere,
        DirectionSampler::Cosine,
    ] {
        let settings = PathSettings { bounce, ..path };
        all.push((
            format!("path, {bounce:?} bounces"),
            Integrator::Path(settings),
        ));
    }
    for light_sampling in [LightSampling::Area, LightSampling::SolidAngle] {
        let settings = PathSettings {
            light_sampling,
            light_pick: LightPick::Area,
            ..path
        };
        all.push((
            format!("path, {light_sampling:?} NEE"),
            Integrator::Path(settings),
        ));
    }
    for strategy in Strategy::ALL {
        let settings = DirectSettings {
            strategy,
            ..DirectSettings::default()
        };
        all.push((format!("direct {strategy:?}"), Integrator::Direct(settings)));
    }
    all.push(("albedo".to_owned(), Integrator::Albedo));
    all.push(("normals".to_owned(), Integrator::Normals));
    all
}

/// Pixels whose mean or variance is not finite.
fn non_finite_pixels(film: &Film) -> usize {
    let (mean, variance) = (film.mean_image(), film.variance_of_mean_image());
    mean.pixels()
        .iter()
        .zip(variance.pixels())
        .filter(|(m, v)| !(m.is_finite() && v.is_finite()))
        .count()
}

#[test]
fn hazards_render_without_nan_or_infinite_samples() {
    let world = hazard_world();
    let mut failures = Vec::new();
    for (name, integrator) in integrators() {
        let film = render_with(&world, &integrator, (RES, RES), SPP, 0, 7);
        let rejected = film.rejected_samples();
        let bad_pixels = non_finite_pixels(&film);
        // Every sample either reached the sums or was counted as rejected.
        let accounted = film.total_samples() + rejected;
        if rejected != 0 || bad_pixels != 0 || accounted != u64::from(RES * RES * SPP) {
            failures.push(format!(
                "{name}: {rejected} rejected, {bad_pixels} non-finite pixels, \
                 {accounted} samples accounted for"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
