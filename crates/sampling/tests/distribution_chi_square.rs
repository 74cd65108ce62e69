//! χ² goodness of fit of `sampling::distribution` against its own tables.
//!
//! Discrete distributions are tested on their frequencies (and on the
//! remainder they hand back), the 2D piecewise-constant density on a grid
//! three times finer than its own cells, so that the uniformity inside each
//! cell is tested too. The χ² statistics, pooling and p-values are those of
//! `sampling::gof`; the cases of this file share the family level [`ALPHA`]
//! by Šidák's correction, and fixed seeds make every outcome deterministic.
//! Entries of weight zero must never be drawn: their counts are asserted to
//! be exactly zero, not merely improbable.

use sampling::Vec2;
use sampling::distribution::{DiscreteDistribution, PiecewiseConstant2D};
use sampling::gof::{
    ChiSquareConfig, ChiSquareOutcome, RectGrid, chi_square_rect, chi_square_table, sidak_alpha,
};
use sampling::rng::SampleStream;

/// The level of the whole file, split over its [`CASES`] χ² tests.
const ALPHA: f64 = 0.01;
const CASES: usize = 4;

fn alpha() -> f64 {
    sidak_alpha(ALPHA, CASES)
}

/// Every test sees a relative RMS density error of 1 % with probability 0.9.
fn assert_powerful(what: &str, outcome: &ChiSquareOutcome) {
    let detectable = outcome.detectable_error(alpha(), 0.9);
    assert!(
        detectable <= 0.01,
        "{what}: sees only a {:.2} % error: {outcome}",
        100.0 * detectable
    );
}

/// Counts of `samples` draws of `d` with uniforms from seed `seed`.
fn frequencies(d: &DiscreteDistribution, samples: u32, seed: u64) -> Vec<u64> {
    let mut counts = vec![0u64; d.len()];
    for i in 0..samples {
        counts[d.sample(SampleStream::new(seed, 0, i).next_f32()).index] += 1;
    }
    counts
}

/// Frequencies of `weights` against `p_i · N`, zero weights exactly never.
fn assert_frequencies_match(weights: &[f32], samples: u32, seed: u64) {
    let d = DiscreteDistribution::new(weights).expect("valid weights");
    let counts = frequencies(&d, samples, seed);
    for (i, (&w, &c)) in weights.iter().zip(&counts).enumerate() {
        assert!(
            w > 0.0 || c == 0,
            "entry {i} has weight 0 but was drawn {c} times"
        );
    }
    let expected: Vec<f64> = (0..d.len())
        .map(|i| f64::from(d.probability(i).value()) * f64::from(samples))
        .collect();
    let outcome = chi_square_table(&counts, &expected);
    assert_powerful(&format!("{} weights", weights.len()), &outcome);
    assert!(
        outcome.passes(alpha()),
        "{} weights: {outcome}",
        weights.len()
    );
}

#[test]
fn ten_entries_with_zeros_are_drawn_in_proportion() {
    let weights = [0.0, 3.0, 1.0, 0.0, 0.0, 5.0, 2.0, 0.5, 7.0, 0.0];
    assert_frequencies_match(&weights, 300_000, 1);
}

#[test]
fn a_thousand_entries_with_zeros_and_tiny_weights_are_drawn_in_proportion() {
    // Every 7th entry zero, every 101st tiny (pooled by the test), the rest
    // spread over two decades.
    let weights: Vec<f32> = (0..1000)
        .map(|i| match (i % 7, i % 101) {
            (3, _) => 0.0,
            (_, 0) => 1e-3,
            _ => (1.0 + (0.1 * i as f32).sin()).powi(2) * (1 + i % 13) as f32 + 0.1,
        })
        .collect();
    assert_frequencies_match(&weights, 2_500_000, 2);
}

#[test]
fn the_remainder_is_a_fresh_uniform() {
    // Joint table of (index, remainder in 8 bins): expected p_i N / 8 each.
    let weights = [2.0, 0.0, 1.0, 4.0, 0.5, 3.0];
    const BINS: usize = 8;
    let samples = 800_000u32;
    let d = DiscreteDistribution::new(&weights).expect("valid weights");
    let mut counts = vec![0u64; weights.len() * BINS];
    for i in 0..samples {
        let s = d.sample(SampleStream::new(3, 0, i).next_f32());
        assert!(
            (0.0..1.0).contains(&s.remainder),
            "remainder {}",
            s.remainder
        );
        counts[s.index * BINS + (s.remainder * BINS as f32) as usize] += 1;
    }
    let expected: Vec<f64> = (0..counts.len())
        .map(|cell| {
            f64::from(d.probability(cell / BINS).value()) * f64::from(samples) / BINS as f64
        })
        .collect();
    let outcome = chi_square_table(&counts, &expected);
    assert_powerful("remainder", &outcome);
    assert!(outcome.passes(alpha()), "{outcome}");
}

/// A 12 × 6 grid with a row of zeros (row 2), scattered zero cells and
/// values over a decade.
const WIDTH: usize = 12;
const HEIGHT: usize = 6;
fn grid_values() -> Vec<f32> {
    (0..WIDTH * HEIGHT)
        .map(|i| {
            let (x, y) = (i % WIDTH, i / WIDTH);
            if y == 2 || (x + 2 * y) % 9 == 0 {
                0.0
            } else {
                (1 + x) as f32 * (1 + (5 * y) % 4) as f32
            }
        })
        .collect()
}

fn grid_distribution() -> PiecewiseConstant2D {
    PiecewiseConstant2D::new(&grid_values(), WIDTH, HEIGHT).expect("valid grid")
}

#[test]
fn two_dimensional_samples_follow_the_pdf() {
    let d = grid_distribution();
    let (mut mismatched, mut impossible) = (0u32, 0u32);
    let outcome = chi_square_rect(
        |u| {
            let s = d.sample(u);
            mismatched += u32::from(s.pdf != d.pdf(s.point));
            // (A NaN pdf would already count as mismatched.)
            impossible += u32::from(s.pdf <= 0.0);
            s.point
        },
        |p| f64::from(d.pdf(p)),
        // Three test cells across each cell of the distribution.
        &RectGrid::unit(3 * WIDTH, 3 * HEIGHT),
        &ChiSquareConfig {
            samples: 2_000_000,
            seed: 4,
        },
    );
    assert_eq!(mismatched, 0, "sample and pdf disagree");
    assert_eq!(impossible, 0, "samples in cells of value zero");
    assert_powerful("2D", &outcome);
    assert!(outcome.passes(alpha()), "{outcome}");
}

#[test]
fn two_dimensional_pdf_integrates_to_one_and_matches_the_values() {
    // The pdf is constant on each cell: the midpoint rule on a refinement of
    // the cells is exact up to f32 rounding.
    let d = grid_distribution();
    let values = grid_values();
    let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / values.len() as f64;
    let (nx, ny) = (5 * WIDTH, 5 * HEIGHT);
    let mut integral = 0.0;
    for j in 0..ny {
        for i in 0..nx {
            let p = Vec2::new((i as f32 + 0.5) / nx as f32, (j as f32 + 0.5) / ny as f32);
            let pdf = f64::from(d.pdf(p));
            // pdf = value / mean value on every cell.
            let value = f64::from(values[(j / 5) * WIDTH + i / 5]);
            assert!(
                (pdf - value / mean).abs() <= 1e-6 * (value / mean),
                "cell ({i}, {j})"
            );
            integral += pdf / (nx * ny) as f64;
        }
    }
    assert!((integral - 1.0).abs() < 1e-6, "∫ pdf = {integral}");
}
