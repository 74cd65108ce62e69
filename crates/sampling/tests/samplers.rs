//! The samplers' defining properties (see `sampling::sampler`):
//!
//! - Sobol: every aligned 2D pair is a (0, m, 2)-net at every power-of-two
//!   count `2^m` — each elementary interval `[a/2^j, (a+1)/2^j) ×
//!   [b/2^(m−j), (b+1)/2^(m−j))` of area `2^−m` holds exactly one point — for
//!   the first `2^m` samples and for a later aligned block (what an
//!   `--spp-range` render holds), and each 1D dimension is a (0, m, 1)-net;
//! - stratified: every 1D stratum and every 2D cell holds exactly one of the
//!   render's `N` samples;
//! - every kind: the value of one (sample, dimension) across independent
//!   pixels is uniform on [0, 1) — χ² on 16 bins, Šidák-corrected over all
//!   tests at α = 10⁻³, each seeing a 1 % density error — which is what
//!   makes every estimator unbiased.
//!
//! All exact checks are deterministic; the χ² test uses fixed seeds.

use sampling::gof::{chi_square_table, sidak_alpha};
use sampling::{PixelSample, Sampler, SamplerKind};

/// How many of `points` lie in each of the `2^j × 2^(m−j)` elementary
/// intervals, for every `j`: all must be exactly one.
fn is_02_net(points: &[(f32, f32)], m: u32) -> Result<(), String> {
    assert_eq!(points.len(), 1 << m);
    for j in 0..=m {
        let (nx, ny) = (1u32 << j, 1u32 << (m - j));
        let mut counts = vec![0u32; 1 << m];
        for &(x, y) in points {
            let (cx, cy) = ((x * nx as f32) as u32, (y * ny as f32) as u32);
            counts[(cy * nx + cx) as usize] += 1;
        }
        if let Some(cell) = counts.iter().position(|&c| c != 1) {
            return Err(format!(
                "{nx}×{ny} intervals: cell {cell} holds {} points",
                counts[cell]
            ));
        }
    }
    Ok(())
}

fn sample(sampler: &Sampler, seed: u64, pixel: u32, index: u32, dimension: u32) -> PixelSample {
    let mut s = sampler.pixel_sample(seed, pixel, index);
    s.set_dimension(dimension);
    s
}

#[test]
fn sobol_pairs_are_02_nets_at_powers_of_two() {
    let sampler = Sampler::new(SamplerKind::Sobol, 1 << 12);
    for (seed, pixel) in [(0, 0), (7, 12345), (u64::MAX, 99)] {
        // Pairs of the camera, of the first vertices, and far out.
        for pair in [0, 1, 2, 5, 17, 200, 1000] {
            for m in 0..=10u32 {
                for block in [0, 3] {
                    let first = block << m;
                    let points: Vec<(f32, f32)> = (first..first + (1 << m))
                        .map(|i| {
                            let u = sample(&sampler, seed, pixel, i, 2 * pair).next_2d();
                            (u.x, u.y)
                        })
                        .collect();
                    if let Err(e) = is_02_net(&points, m) {
                        panic!(
                            "seed {seed} pixel {pixel} dims {}-{} samples {first}..+2^{m}: {e}",
                            2 * pair,
                            2 * pair + 1
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn sobol_dimensions_are_stratified_in_1d() {
    let sampler = Sampler::new(SamplerKind::Sobol, 1 << 10);
    for d in [2, 3, 6, 9, 31] {
        let m = 10;
        let mut counts = vec![0u32; 1 << m];
        for i in 0..1 << m {
            let x = sample(&sampler, 3, 77, i, d).next_1d();
            counts[(x * (1 << m) as f32) as usize] += 1;
        }
        assert!(counts.iter().all(|&c| c == 1), "dimension {d}");
    }
}

#[test]
fn stratified_strata_hold_one_sample_each() {
    for n in [1u32, 2, 7, 12, 16, 64, 100, 256] {
        let sampler = Sampler::new(SamplerKind::Stratified, n);
        let (columns, rows) = sampler.grid();
        for (pixel, d) in [(0, 2), (5, 3), (1000, 10), (1000, 11)] {
            let mut strata = vec![0u32; n as usize];
            let mut cells = vec![0u32; (columns * rows) as usize];
            for i in 0..n {
                let x = sample(&sampler, 1, pixel, i, d).next_1d();
                assert!((0.0..1.0).contains(&x));
                strata[(x * n as f32) as usize] += 1;
                let u = sample(&sampler, 1, pixel, i, d).next_2d();
                assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
                let (cx, cy) = ((u.x * columns as f32) as u32, (u.y * rows as f32) as u32);
                cells[(cy * columns + cx) as usize] += 1;
            }
            assert!(
                strata.iter().all(|&c| c == 1),
                "N {n} dim {d}: 1D strata {strata:?}"
            );
            if columns * rows == n {
                assert!(
                    cells.iter().all(|&c| c == 1),
                    "N {n} dim {d}: cells {cells:?}"
                );
            } else {
                // ⌊√N⌋² cells hold one each; the other samples fall anywhere.
                let leftover = n - columns * rows;
                assert!(
                    cells.iter().all(|&c| c >= 1) && cells.iter().sum::<u32>() == n,
                    "N {n} dim {d}: cells {cells:?} ({leftover} independent)"
                );
            }
        }
    }
}

/// Every sampler's values of one (sample index, dimension) across 6·10⁵
/// pixels are uniform: χ² in 16 bins, α = 10⁻³ Šidák-corrected over the
/// tests, each seeing a relative RMS density error of 1 % with probability
/// 0.9 (`sampling::gof::detectable_density_error`).
#[test]
fn every_value_is_uniform_across_pixels() {
    const BINS: usize = 16;
    const PIXELS: u32 = 600_000;
    let dimensions = 0..8u32;
    let indices = [0u32, 13, 63];
    let tests = SamplerKind::ALL.len() * dimensions.len() * indices.len() * 2;
    let alpha = sidak_alpha(1e-3, tests);
    let detectable = sampling::gof::detectable_density_error(BINS - 1, PIXELS.into(), alpha, 0.9);
    assert!(detectable <= 0.01, "sees only {detectable}");
    let expected = vec![PIXELS as f64 / BINS as f64; BINS];
    for kind in SamplerKind::ALL {
        let sampler = Sampler::new(kind, 64);
        for d in dimensions.clone() {
            for &i in &indices {
                for two_d in [false, true] {
                    let mut observed = vec![0u64; BINS];
                    for pixel in 0..PIXELS {
                        let mut s = sample(&sampler, 11, pixel, i, d);
                        let x = if two_d { s.next_2d().y } else { s.next_1d() };
                        observed[(x * BINS as f32) as usize] += 1;
                    }
                    let outcome = chi_square_table(&observed, &expected);
                    assert!(
                        outcome.passes(alpha),
                        "{} dim {d} sample {i} ({}): {outcome}",
                        kind.name(),
                        if two_d { "2D, y" } else { "1D" }
                    );
                }
            }
        }
    }
}
