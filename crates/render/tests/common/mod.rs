//! Helpers shared by the integration tests that render scenes through the
//! whole pipeline (scene → world → integrator → film) and compare images:
//! the built-in Cornell box, a render call, Mitsuba's reference images, and
//! per-pixel Z-tests with Šidák-corrected thresholds.
//!
//! Each test file includes this module with `mod common;` and uses only part
//! of it.
#![allow(dead_code)]

use std::path::Path;
use std::sync::atomic::AtomicBool;

use glam::{DVec3, Vec3};

use render::film::Film;
use render::image_io::{Image, read_image};
use render::integrator::Integrator;
use render::load::load_scene;
use render::renderer::{RenderSettings, render};
use render::scene::transform::look_at;
use render::scene::{
    CameraDescription, FovAxis, IntegratorDescription, IntegratorKind, SceneDescription,
};
use render::world::World;
use sampling::{Sampler, SamplerKind};

/// The built-in Cornell box (Mitsuba's `mi.cornell_box()`, 256², box filter).
pub fn cornell() -> SceneDescription {
    load_scene(None, &[], None)
        .expect("the built-in scene loads")
        .scene
}

/// Render `spp` samples per pixel, samples `first_sample ..`, of `world` with
/// `integrator` into a `width × height` film.
pub fn render_with(
    world: &World,
    integrator: &Integrator,
    size: (u32, u32),
    spp: u32,
    first_sample: u32,
    seed: u64,
) -> Film {
    let sampler = Sampler::new(SamplerKind::Independent, first_sample + spp);
    render_sampled(world, integrator, size, spp, first_sample, seed, sampler)
}

/// [`render_with`] with the numbers of `sampler`.
pub fn render_sampled(
    world: &World,
    integrator: &Integrator,
    (width, height): (u32, u32),
    spp: u32,
    first_sample: u32,
    seed: u64,
    sampler: Sampler,
) -> Film {
    let settings = RenderSettings {
        spp,
        first_sample,
        seed,
        sampler,
        time_limit: None,
    };
    let cancel = AtomicBool::new(false);
    render(world, integrator, width, height, &settings, &cancel, |_| {}).film
}

/// Render `scene` at its film size with the integrator `kind` of Mitsuba's
/// default parameters except `max_depth`.
pub fn render_film(
    scene: &SceneDescription,
    kind: IntegratorKind,
    max_depth: i32,
    spp: u32,
    seed: u64,
) -> Film {
    let world = World::build(scene).expect("the scene builds");
    let integrator = Integrator::new(&IntegratorDescription {
        kind,
        max_depth,
        ..Default::default()
    })
    .expect("a valid integrator");
    render_with(&world, &integrator, scene.film.image_size(), spp, 0, seed)
}

/// A reference image from `tests/data`.
pub fn reference(name: &str) -> Image {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    read_image(&path).expect("reference image reads")
}

/// Fraction of pixel channels where |ours − ref| ≤ z·σ + floor, σ² = our
/// variance of the mean + the reference's own (squared est. RMSE).
pub fn z_test_pass_fraction(
    film: &Film,
    reference: &Image,
    z: f64,
    reference_rmse: f64,
    floor: f64,
) -> f64 {
    let (mean, variance) = (film.mean_image(), film.variance_of_mean_image());
    let mut passed = 0usize;
    let mut total = 0usize;
    for ((m, v), r) in mean
        .pixels()
        .iter()
        .zip(variance.pixels())
        .zip(reference.pixels())
    {
        for c in 0..3 {
            let sigma = (v[c] as f64 + reference_rmse * reference_rmse).sqrt();
            let error = (m[c] as f64 - r[c] as f64).abs();
            total += 1;
            if error <= z * sigma + floor {
                passed += 1;
            }
        }
    }
    passed as f64 / total as f64
}

/// The image mean per channel and its standard error: pixels are independent,
/// so Var(mean) = Σ_pixels Var(pixel mean) / P² (all in f64).
pub fn image_mean_and_se(film: &Film) -> (DVec3, DVec3) {
    let (mut sum, mut variance) = (DVec3::ZERO, DVec3::ZERO);
    for y in 0..film.height() {
        for x in 0..film.width() {
            let pixel = film.pixel(x, y);
            sum += pixel.mean();
            variance += pixel.variance_of_mean();
        }
    }
    let p = f64::from(film.width()) * f64::from(film.height());
    (sum / p, (variance / (p * p)).map(f64::sqrt))
}

/// The test of an image's mean against a reference's: per channel, the z
/// of the residuals `r_i = ours_i − expected_i` summed over pixels,
/// `z = Σ r_i / √(Σ r_i²)`. Pixels are independent estimates whatever the
/// sampler (each pixel's numbers are its own scrambled sequence), and under
/// no bias every `r_i` has mean 0, so `Σ r_i²` estimates the variance of
/// `Σ r_i` without the film's per-pixel variance — which stratified and
/// Sobol sampling make an overestimate — and with the reference's own noise
/// included. Also returns the relative bias of the image mean that a
/// threshold `z` would detect with probability 0.9:
/// `(z + 1.28) √(Σ r_i²) / |Σ expected_i|`.
pub fn residual_mean_test(ours: &Image, expected: &Image, z: f64) -> (DVec3, DVec3) {
    let (mut sum, mut squares, mut total) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    for (a, b) in ours.pixels().iter().zip(expected.pixels()) {
        let (a, b) = (a.as_dvec3(), b.as_dvec3());
        for c in 0..3 {
            let r = a[c] - b[c];
            sum[c] += r;
            squares[c] += r * r;
            total[c] += b[c];
        }
    }
    let zs = DVec3::from_array([0, 1, 2].map(|c| {
        if squares[c] > 0.0 {
            sum[c] / squares[c].sqrt()
        } else {
            0.0
        }
    }));
    let detectable = (squares.map(f64::sqrt) * (z + 1.28)) / total.abs();
    (zs, detectable)
}

/// The threshold |z| of a two-sided test at level α Šidák-corrected over n tests.
pub fn sidak_z(alpha: f64, n: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    let per_test = 1.0 - (1.0 - alpha).powf(1.0 / n as f64);
    Normal::standard().inverse_cdf(1.0 - per_test / 2.0)
}

/// The outcome of per-pixel-channel Z-tests `z = (a − b) / σ` at threshold
/// `threshold`: a test passes when |a − b| ≤ threshold·σ + floor.
#[derive(Clone, Copy, Debug)]
pub struct ZTest {
    /// The |z| threshold used.
    pub threshold: f64,
    /// Pixel channels tested.
    pub total: usize,
    /// Pixel channels that passed.
    pub passed: usize,
    /// Mean of z over the channels with σ > 0 (≈ 0 without bias).
    pub mean_z: f64,
    /// Root mean square of z over the channels with σ > 0 (≈ 1 when the
    /// variance estimates are right).
    pub rms_z: f64,
    /// The largest |z| (σ > 0).
    pub max_abs_z: f64,
}

impl ZTest {
    /// Compare `a` with `b` channel by channel; `variance(i, c)` is σ² of the
    /// difference at pixel i, channel c.
    pub fn new(
        a: &Image,
        b: &Image,
        variance: impl Fn(usize, usize) -> f64,
        threshold: f64,
        floor: f64,
    ) -> Self {
        assert_eq!(
            (a.width(), a.height()),
            (b.width(), b.height()),
            "images of the same size"
        );
        let (mut passed, mut total, mut nz) = (0usize, 0usize, 0usize);
        let (mut sum_z, mut sum_z2, mut max_abs_z) = (0.0, 0.0, 0.0f64);
        for (i, (pa, pb)) in a.pixels().iter().zip(b.pixels()).enumerate() {
            for c in 0..3 {
                let sigma = variance(i, c).sqrt();
                let error = f64::from(pa[c]) - f64::from(pb[c]);
                total += 1;
                if error.abs() <= threshold * sigma + floor {
                    passed += 1;
                }
                if sigma > 0.0 {
                    let z = error / sigma;
                    nz += 1;
                    sum_z += z;
                    sum_z2 += z * z;
                    max_abs_z = max_abs_z.max(z.abs());
                }
            }
        }
        let n = nz.max(1) as f64;
        Self {
            threshold,
            total,
            passed,
            mean_z: sum_z / n,
            rms_z: (sum_z2 / n).sqrt(),
            max_abs_z,
        }
    }

    /// `film` against a reference image whose own error has RMS `reference_rmse`.
    pub fn against_reference(
        film: &Film,
        reference: &Image,
        reference_rmse: f64,
        threshold: f64,
        floor: f64,
    ) -> Self {
        let variance = film.variance_of_mean_image();
        Self::new(
            &film.mean_image(),
            reference,
            |i, c| f64::from(variance.pixels()[i][c]) + reference_rmse * reference_rmse,
            threshold,
            floor,
        )
    }

    /// Two independent renders of the same image: σ² = the sum of both
    /// variances of the mean.
    pub fn between(a: &Film, b: &Film, threshold: f64, floor: f64) -> Self {
        let (va, vb) = (a.variance_of_mean_image(), b.variance_of_mean_image());
        Self::new(
            &a.mean_image(),
            &b.mean_image(),
            |i, c| f64::from(va.pixels()[i][c]) + f64::from(vb.pixels()[i][c]),
            threshold,
            floor,
        )
    }

    /// The fraction of pixel channels that passed.
    pub fn pass_fraction(&self) -> f64 {
        self.passed as f64 / self.total as f64
    }
}

impl std::fmt::Display for ZTest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}/{} pixel channels ({:.3} %) within |z| ≤ {:.2}; z mean {:+.3}, rms {:.3}, max |z| {:.2}",
            self.passed,
            self.total,
            100.0 * self.pass_fraction(),
            self.threshold,
            self.mean_z,
            self.rms_z,
            self.max_abs_z
        )
    }
}

/// The `n`-point Gauss–Legendre rule on [a, b]: nodes and weights, exact for
/// polynomials of degree 2n − 1 (Newton's method on the Legendre polynomial,
/// from Chebyshev starting points; Numerical Recipes §4.6).
pub fn gauss_legendre(n: usize, a: f64, b: f64) -> Vec<(f64, f64)> {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut derivative = 0.0;
            for _ in 0..100 {
                // P_n(x) and P_{n−1}(x) by the three-term recurrence.
                let (mut p, mut previous) = (1.0, 0.0);
                for k in 1..=n {
                    let k = k as f64;
                    (p, previous) = (((2.0 * k - 1.0) * x * p - (k - 1.0) * previous) / k, p);
                }
                derivative = n as f64 * (x * p - previous) / (x * x - 1.0);
                let step = p / derivative;
                x -= step;
                if step.abs() < 1e-15 {
                    break;
                }
            }
            let weight = 2.0 / ((1.0 - x * x) * derivative * derivative);
            (mid + half * x, half * weight)
        })
        .collect()
}

/// A camera at `eye` looking at `target` with `up` (`Vec3::ZERO`: any
/// perpendicular), a horizontal field of view of `fov_degrees` and clip
/// planes far outside the test scenes.
pub fn camera(eye: Vec3, target: Vec3, up: Vec3, fov_degrees: f32) -> CameraDescription {
    CameraDescription {
        to_world: look_at(eye, target, up).expect("a valid look-at"),
        fov_degrees,
        fov_axis: FovAxis::X,
        near_clip: 1e-4,
        far_clip: 1e4,
        projection: render::scene::Projection::PINHOLE,
    }
}
