//! The whole pipeline — scene → world → integrator → film — against Mitsuba 3's
//! reference renders of the Cornell box (tests/data, copied from
//! shared/refs/cornell-box/reference), and its determinism.

mod common;

use render::film::Film;
use render::integrator::Integrator;
use render::scene::{IntegratorDescription, IntegratorKind};
use render::world::World;
use sampling::{Sampler, SamplerKind};

use common::{
    cornell, reference, render_film, render_sampled, residual_mean_test, sidak_z,
    z_test_pass_fraction,
};

/// The image-mean tests of this file: |z| threshold (α = 10⁻⁴ per channel).
const MEAN_Z: f64 = 3.9;

/// The image mean of `film` against `reference`'s by
/// [`residual_mean_test`], which must detect a relative bias `bias`.
fn assert_image_mean(what: &str, film: &Film, reference: &render::image_io::Image, bias: f64) {
    let (z, detectable) = residual_mean_test(&film.mean_image(), reference, MEAN_Z);
    println!(
        "{what}: image mean z {:+.2} {:+.2} {:+.2}, detects {:.3} % of it",
        z.x,
        z.y,
        z.z,
        100.0 * detectable.max_element()
    );
    assert!(
        z.abs().max_element() <= MEAN_Z,
        "{what}: image mean off, z = {z}"
    );
    assert!(
        detectable.max_element() <= bias,
        "{what}: the mean test sees only {detectable}"
    );
}

#[test]
fn emitters_seen_by_the_camera_line_up_with_mitsuba_pixel_for_pixel() {
    // max_depth 1: only the light, so every pixel is (coverage of the light) × L:
    // a one-pixel shift of the camera or the film would fail a whole edge row.
    let scene = cornell();
    let film = render_film(&scene, IntegratorKind::Path, 1, 64, 1);
    let reference = reference("cornell_emitter_only_box.exr");
    let n = 3 * reference.pixels().len();
    let fraction = z_test_pass_fraction(&film, &reference, sidak_z(0.01, n), 6e-4, 1e-5);
    assert!(
        fraction >= 0.9975,
        "only {:.4} % of pixel channels agree",
        fraction * 100.0
    );
    // A uniform bias (the light's radiance scaled) passes per-pixel tests
    // on noise alone: the image mean sees 0.5 % of it.
    assert_image_mean("emitters (max_depth 1)", &film, &reference, 0.005);
}

#[test]
fn direct_lighting_matches_mitsuba_per_pixel() {
    // max_depth 2 (emitters + direct lighting, NEE and BSDF sampling by MIS)
    // against Mitsuba's 131072-spp reference, per-pixel Z-test with our own
    // variance estimate, Šidák-corrected α = 0.01 over all pixel channels.
    let scene = cornell();
    let film = render_film(&scene, IntegratorKind::Path, 2, 64, 2);
    let reference = reference("cornell_direct_box.exr");
    let n = 3 * reference.pixels().len();
    let fraction = z_test_pass_fraction(&film, &reference, sidak_z(0.01, n), 4.8e-4, 0.0);
    assert!(
        fraction >= 0.9975,
        "only {:.4} % of pixel channels agree",
        fraction * 100.0
    );
    assert_image_mean("direct lighting (max_depth 2)", &film, &reference, 0.005);
}

#[test]
fn renders_are_bit_identical_for_any_thread_count() {
    let mut scene = cornell();
    scene.film.width = 40;
    scene.film.height = 24;
    let films: Vec<Film> = [1, 2, 3]
        .iter()
        .map(|&threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| render_film(&scene, IntegratorKind::Path, -1, 8, 7))
        })
        .collect();
    assert!(films[0].total_samples() == 40 * 24 * 8);
    assert!(films.windows(2).all(|w| w[0].state() == w[1].state()));
    // And a different seed gives a different image.
    let other = render_film(&scene, IntegratorKind::Path, -1, 8, 8);
    assert!(other.state() != films[0].state());
}

/// With every sampler, the render of samples 0..15 merged with the render of
/// sample 15 (one pass) is the 16-sample render bit for bit: a sample-index
/// range draws the numbers of the whole render (the stratified sampler's strata
/// stay those of the render's 16 spp; a sampler built for the range's 15 spp
/// fails this).
#[test]
fn sample_ranges_merge_into_the_whole_render_under_every_sampler() {
    let mut scene = cornell();
    scene.film.width = 24;
    scene.film.height = 16;
    let world = World::build(&scene).unwrap();
    let integrator = Integrator::new(&IntegratorDescription {
        kind: IntegratorKind::Path,
        max_depth: -1,
        ..Default::default()
    })
    .unwrap();
    let size = (24, 16);
    for kind in SamplerKind::ALL {
        let sampler = Sampler::new(kind, 16);
        let whole = render_sampled(&world, &integrator, size, 16, 0, 5, sampler);
        let mut merged = render_sampled(&world, &integrator, size, 15, 0, 5, sampler);
        let last = render_sampled(&world, &integrator, size, 1, 15, 5, sampler);
        merged.merge(&last).unwrap();
        assert!(merged.state() == whole.state(), "{}", kind.name());
    }
}
