//! Reconstruction filters by importance sampling (`render::film::filter`):
//! the film points of a pixel's samples against the closed form |f(x) f(y)|
//! of each filter (χ², inside the film and cut at its edge), and their
//! weights against the normalised filter (E[w g] = ∫ f g / ∫ f).

use glam::Vec2;
use render::film::filter::PixelFilter;
use render::scene::{FilmDescription, FilterDescription};
use sampling::gof::{self, ChiSquareConfig, RectGrid};
use sampling::rng::SampleStream;

/// Mitsuba's filters with their default parameters, and a wider tent.
const FILTERS: [FilterDescription; 6] = [
    FilterDescription::Tent { radius: 1.0 },
    FilterDescription::Tent { radius: 2.5 },
    FilterDescription::Gaussian { stddev: 0.5 },
    FilterDescription::Mitchell {
        b: 1.0 / 3.0,
        c: 1.0 / 3.0,
    },
    FilterDescription::Mitchell { b: 0.0, c: 0.5 },
    FilterDescription::Lanczos { lobes: 3 },
];

/// Tests in this file (for the Šidák correction): 6 filters inside the film,
/// 2 at its corner.
const TESTS: usize = 8;
const SAMPLES: u32 = 1 << 21;
/// 16 × 16 cells over the support.
const CELLS: usize = 16;

/// ∫ |f| over [lo, hi] by the midpoint rule (10⁵ points).
fn abs_integral(filter: &FilterDescription, lo: f64, hi: f64) -> f64 {
    let n = 100_000;
    let h = (hi - lo) / n as f64;
    (0..n)
        .map(|i| filter.eval(lo + (i as f64 + 0.5) * h).abs() * h)
        .sum()
}

/// The χ² test of the offsets of pixel `(x, y)`'s samples from its centre on
/// a `size` × `size` film against |f(x) f(y)| on the part of the support
/// inside the film.
fn chi_square(filter: FilterDescription, size: u32, x: u32, y: u32) -> gof::ChiSquareOutcome {
    let film = FilmDescription::new(size, size, filter);
    let pixels = PixelFilter::new(&film);
    let r = f64::from(filter.radius());
    let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
    let range = |c: f32| {
        (
            (-f64::from(c)).max(-r),
            (f64::from(size) - f64::from(c)).min(r),
        )
    };
    let ((x0, x1), (y0, y1)) = (range(centre.x), range(centre.y));
    let norm = abs_integral(&filter, x0, x1) * abs_integral(&filter, y0, y1);
    let grid = RectGrid {
        x0,
        x1,
        y0,
        y1,
        n_x: CELLS,
        n_y: CELLS,
    };
    gof::chi_square_rect(
        |u| pixels.film_point(x, y, u).0 - centre,
        |p| {
            let inside = (x0..=x1).contains(&f64::from(p.x)) && (y0..=y1).contains(&f64::from(p.y));
            if inside {
                (filter.eval(p.x.into()) * filter.eval(p.y.into())).abs() / norm
            } else {
                0.0
            }
        },
        &grid,
        &ChiSquareConfig {
            samples: SAMPLES,
            seed: 7,
        },
    )
}

#[test]
fn sampled_offsets_follow_the_filter() {
    let alpha = gof::sidak_alpha(0.01, TESTS);
    let mut cases: Vec<(FilterDescription, u32, u32)> =
        FILTERS.iter().map(|&f| (f, 8, 8)).collect();
    // Cut at the film's corner: pixel (0, 0) and (1, 0).
    cases.extend([(FILTERS[3], 0, 0), (FILTERS[5], 1, 0)]);
    assert_eq!(cases.len(), TESTS);
    for (filter, x, y) in cases {
        let outcome = chi_square(filter, 16, x, y);
        let detectable = outcome.detectable_error(alpha, 0.9);
        assert!(detectable <= 0.01, "{filter:?}: sees only {detectable}");
        assert!(outcome.passes(alpha), "{filter:?} at ({x}, {y}): {outcome}");
    }
}

#[test]
fn weights_estimate_the_normalised_filter() {
    // E[w g(offset)] = ∫∫ f g / ∫∫ f for g = 1 + (x² + y) / r², inside the
    // film and at its corner (where the normalisation is over the part kept).
    let mut stream_index = 0u32;
    for filter in FILTERS {
        let r = f64::from(filter.radius());
        for (x, y) in [(8u32, 8u32), (0, 0)] {
            let film = FilmDescription::new(16, 16, filter);
            let pixels = PixelFilter::new(&film);
            let centre = (f64::from(x) + 0.5, f64::from(y) + 0.5);
            let range = |c: f64| ((-c).max(-r), (16.0 - c).min(r));
            let ((x0, x1), (y0, y1)) = (range(centre.0), range(centre.1));
            // The expected values by quadrature of the exact filter.
            let n = 2000;
            let (mut f_sum, mut g_sum) = (0.0, 0.0);
            for i in 0..n {
                for j in 0..n {
                    let px = x0 + (i as f64 + 0.5) * (x1 - x0) / n as f64;
                    let py = y0 + (j as f64 + 0.5) * (y1 - y0) / n as f64;
                    let f = filter.eval(px) * filter.eval(py);
                    f_sum += f;
                    g_sum += f * (1.0 + (px * px + py) / (r * r));
                }
            }
            let expected = g_sum / f_sum;
            // Signed weights vary more: more samples for the same precision.
            let samples = if filter.has_negative_lobes() {
                1 << 22
            } else {
                1 << 20
            };
            let (mut sum, mut sum_sq, mut weights) = (0.0, 0.0, 0.0);
            for _ in 0..samples {
                let mut stream = SampleStream::new(3, 0, stream_index);
                stream_index += 1;
                let u = Vec2::new(stream.next_f32(), stream.next_f32());
                let (point, w) = pixels.film_point(x, y, u);
                let (ox, oy) = (f64::from(point.x) - centre.0, f64::from(point.y) - centre.1);
                let value = f64::from(w) * (1.0 + (ox * ox + oy) / (r * r));
                sum += value;
                sum_sq += value * value;
                weights += f64::from(w);
            }
            let mean = sum / f64::from(samples);
            let se = ((sum_sq / f64::from(samples) - mean * mean) / f64::from(samples)).sqrt();
            let z = (mean - expected) / se;
            // The threshold's power: a 0.5 % bias.
            assert!(
                se <= 0.005 * expected.abs() / (4.0 + 1.28),
                "{filter:?}: se {se}"
            );
            assert!(
                z.abs() <= 4.0,
                "{filter:?} at ({x}, {y}): {mean} vs {expected} (z = {z})"
            );
            let mean_weight = weights / f64::from(samples);
            if filter.has_negative_lobes() {
                assert!(
                    (mean_weight - 1.0).abs() < 0.02,
                    "{filter:?}: mean weight {mean_weight}"
                );
            } else {
                assert_eq!(mean_weight, 1.0, "{filter:?}");
            }
        }
    }
}
