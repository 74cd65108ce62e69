//! Reconstruction filters by importance sampling (pbrt-v4's filter
//! sampling): a pixel's samples are drawn around its centre with density
//! ∝ |f| and each lands in that pixel alone, weighted by f / pdf normalised,
//! so that the film keeps its exact per-pixel sums, variances, determinism,
//! checkpoints and merges, and the pixel's mean is the filter-weighted mean
//! of the radiance around it — what Mitsuba's splatting film converges to.
//!
//! Filters are separable, f(x, y) = f(x) f(y), and each axis is sampled on
//! its own from a table of |f| (piecewise linear over [`SEGMENTS`] segments;
//! the rendered filter is that interpolant with the sign of f at each
//! segment's midpoint: its integrals are within 10⁻⁴ of f's). As in Mitsuba without
//! `sample_border`, samples are taken only inside the rendered window, so a
//! pixel near its edge has its filter cut there: each axis samples |f| on the
//! part of the support inside the window. A sample's weight is then
//! `σ A / F` per axis, with σ the sign of its segment, A = ∫|f| and F = ∫f over
//! that part: exactly 1 for filters without negative lobes (tent, Gaussian),
//! ±A/F for Mitchell, Catmull-Rom and Lanczos — an unbiased estimate of the
//! normalised filter's value, E[w L] = ∫ f L / ∫ f (no ratio estimator).
//!
//! The box filter keeps the plain jitter: the sample is the pixel corner plus
//! the jitter, bit for bit as before filters were sampled.

use glam::Vec2;

use crate::scene::{CropWindow, FilmDescription, FilterDescription};

/// Segments of each axis's table over [−radius, radius] (even: the centre
/// is a node, so a tent is exact).
pub const SEGMENTS: usize = 1024;

impl FilterDescription {
    /// The filter's radius in pixels: its support is [−radius, radius].
    pub fn radius(&self) -> f32 {
        match *self {
            Self::Box => 0.5,
            Self::Tent { radius } => radius,
            Self::Gaussian { stddev } => 4.0 * stddev,
            Self::Mitchell { .. } => 2.0,
            Self::Lanczos { lobes } => lobes as f32,
        }
    }

    /// The filter's value at `x` pixels from the centre (Mitsuba's formulas;
    /// the Gaussian with `exp`, where Mitsuba fits a polynomial to it).
    pub fn eval(&self, x: f64) -> f64 {
        let x = x.abs();
        if x > f64::from(self.radius()) {
            return 0.0;
        }
        match *self {
            Self::Box => 1.0,
            Self::Tent { radius } => (1.0 - x / f64::from(radius)).max(0.0),
            Self::Gaussian { stddev } => {
                let alpha = -1.0 / (2.0 * f64::from(stddev).powi(2));
                let r = 4.0 * f64::from(stddev);
                ((alpha * x * x).exp() - (alpha * r * r).exp()).max(0.0)
            }
            Self::Mitchell { b, c } => {
                let (b, c) = (f64::from(b), f64::from(c));
                let (x2, x3) = (x * x, x * x * x);
                if x < 1.0 {
                    ((12.0 - 9.0 * b - 6.0 * c) * x3
                        + (-18.0 + 12.0 * b + 6.0 * c) * x2
                        + (6.0 - 2.0 * b))
                        / 6.0
                } else {
                    ((-b - 6.0 * c) * x3
                        + (6.0 * b + 30.0 * c) * x2
                        + (-12.0 * b - 48.0 * c) * x
                        + (8.0 * b + 24.0 * c))
                        / 6.0
                }
            }
            Self::Lanczos { lobes } => {
                let r = f64::from(lobes);
                if x < 1e-5 {
                    return 1.0;
                }
                let (a, b) = (std::f64::consts::PI * x, std::f64::consts::PI * x / r);
                a.sin() * b.sin() / (a * b)
            }
        }
    }

    /// Whether the filter is negative somewhere (its samples then carry
    /// signed weights).
    pub fn has_negative_lobes(&self) -> bool {
        matches!(self, Self::Mitchell { .. } | Self::Lanczos { .. })
    }

    /// Finite, positive parameters; the error says which is not.
    pub fn check(&self) -> Result<(), String> {
        let ok = match *self {
            Self::Box | Self::Mitchell { .. } => true,
            Self::Tent { radius } => radius.is_finite() && radius > 0.0 && radius <= 64.0,
            Self::Gaussian { stddev } => stddev.is_finite() && stddev > 0.0 && stddev <= 16.0,
            Self::Lanczos { lobes } => (1..=64).contains(&lobes),
        };
        let finite = match *self {
            Self::Mitchell { b, c } => b.is_finite() && c.is_finite(),
            _ => true,
        };
        if ok && finite {
            Ok(())
        } else {
            Err(format!(
                "{self:?}: parameters must be finite, with a radius in (0, 64] pixels"
            ))
        }
    }
}

/// One axis of a filter: the piecewise-linear table of |f| and its running
/// integrals, unsigned and signed.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisSampler {
    radius: f64,
    /// Segment width.
    step: f64,
    /// |f| at the nodes −radius + k·step, k = 0..=SEGMENTS.
    values: Vec<f64>,
    /// σ_k: the sign of f at segment k's midpoint.
    signs: Vec<f64>,
    /// ∫|f| from −radius to node k.
    cdf: Vec<f64>,
    /// ∫ σ |f| from −radius to node k.
    signed_cdf: Vec<f64>,
}

/// What sampling an axis in a range gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisSample {
    /// Offset from the pixel centre.
    pub offset: f64,
    /// The sign of the filter there, ±1.
    pub sign: f64,
}

impl AxisSampler {
    /// The table of `filter` along one axis.
    pub fn new(filter: &FilterDescription) -> Self {
        let radius = f64::from(filter.radius());
        let step = 2.0 * radius / SEGMENTS as f64;
        let node = |k: usize| -radius + k as f64 * step;
        let values: Vec<f64> = (0..=SEGMENTS).map(|k| filter.eval(node(k)).abs()).collect();
        let signs: Vec<f64> = (0..SEGMENTS)
            .map(|k| {
                if filter.eval(node(k) + 0.5 * step) < 0.0 {
                    -1.0
                } else {
                    1.0
                }
            })
            .collect();
        let mut cdf = vec![0.0; SEGMENTS + 1];
        let mut signed_cdf = vec![0.0; SEGMENTS + 1];
        for k in 0..SEGMENTS {
            let area = 0.5 * step * (values[k] + values[k + 1]);
            cdf[k + 1] = cdf[k] + area;
            signed_cdf[k + 1] = signed_cdf[k] + signs[k] * area;
        }
        Self {
            radius,
            step,
            values,
            signs,
            cdf,
            signed_cdf,
        }
    }

    /// The segment of `x` (clamped to the support) and the fraction of it
    /// before `x`.
    fn locate(&self, x: f64) -> (usize, f64) {
        let t = ((x + self.radius) / self.step).clamp(0.0, SEGMENTS as f64);
        let k = (t as usize).min(SEGMENTS - 1);
        (k, t - k as f64)
    }

    /// ∫|f| and ∫f (as rendered) from −radius to `x`.
    fn integrals(&self, x: f64) -> (f64, f64) {
        let (k, t) = self.locate(x);
        let (a, b) = (self.values[k], self.values[k + 1]);
        let partial = self.step * t * (a + 0.5 * (b - a) * t);
        (
            self.cdf[k] + partial,
            self.signed_cdf[k] + self.signs[k] * partial,
        )
    }

    /// The rendered filter's |f| at `x` as a density on [lo, hi]: |f(x)| / A.
    pub fn pdf(&self, x: f64, lo: f64, hi: f64) -> f64 {
        if x < lo || x > hi || x.abs() > self.radius {
            return 0.0;
        }
        let (k, t) = self.locate(x);
        let value = self.values[k] + (self.values[k + 1] - self.values[k]) * t;
        value / (self.integrals(hi).0 - self.integrals(lo).0)
    }

    /// ∫|f| and ∫f over [lo, hi] (clamped to the support).
    pub fn mass(&self, lo: f64, hi: f64) -> (f64, f64) {
        let (lo_abs, lo_signed) = self.integrals(lo);
        let (hi_abs, hi_signed) = self.integrals(hi);
        (hi_abs - lo_abs, hi_signed - lo_signed)
    }

    /// An offset in [lo, hi] with density ∝ |f| from the uniform `u`, and
    /// the sign of f there.
    pub fn sample(&self, u: f64, lo: f64, hi: f64) -> AxisSample {
        let lo_mass = self.integrals(lo).0;
        let hi_mass = self.integrals(hi).0;
        let target = lo_mass + u * (hi_mass - lo_mass);
        // The segment whose running integral first exceeds the target.
        let k = (self.cdf.partition_point(|&c| c <= target).max(1) - 1).min(SEGMENTS - 1);
        let (a, b) = (self.values[k], self.values[k + 1]);
        // Solve step·(a t + (b − a) t²/2) = m for t in [0, 1] (the stable root).
        let m = (target - self.cdf[k]) / self.step;
        let root = (a * a + 2.0 * (b - a) * m).max(0.0).sqrt();
        let t = if m > 0.0 && a + root > 0.0 {
            (2.0 * m / (a + root)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let offset = (-self.radius + (k as f64 + t) * self.step).clamp(lo, hi);
        AxisSample {
            offset,
            sign: self.signs[k],
        }
    }
}

/// Where each pixel's samples go: the film point of a sample and its weight,
/// for the rendered window of a film.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelFilter {
    filter: FilterDescription,
    window: CropWindow,
    axis: Option<AxisSampler>,
    /// Per window column and row: the sampled range [lo, hi] of offsets
    /// and the weight's magnitude A / F.
    columns: Vec<AxisRange>,
    rows: Vec<AxisRange>,
}

/// The offsets a pixel's samples take along one axis, and their weight.
#[derive(Clone, Copy, Debug, PartialEq)]
struct AxisRange {
    lo: f64,
    hi: f64,
    /// A / F over [lo, hi].
    weight: f64,
}

impl PixelFilter {
    /// The sampling of `film`'s filter over its rendered window.
    pub fn new(film: &FilmDescription) -> Self {
        let window = film.window();
        let filter = film.filter;
        let axis = (filter != FilterDescription::Box).then(|| AxisSampler::new(&filter));
        let ranges = |first: u32, count: u32| -> Vec<AxisRange> {
            let Some(axis) = &axis else {
                return Vec::new();
            };
            (0..count)
                .map(|i| {
                    let centre = f64::from(first + i) + 0.5;
                    let (lo, hi) = if film.sample_border {
                        (-axis.radius, axis.radius)
                    } else {
                        (
                            (f64::from(first) - centre).max(-axis.radius),
                            (f64::from(first + count) - centre).min(axis.radius),
                        )
                    };
                    let (a, f) = axis.mass(lo, hi);
                    AxisRange {
                        lo,
                        hi,
                        weight: a / f,
                    }
                })
                .collect()
        };
        let columns = ranges(window.x, window.width);
        let rows = ranges(window.y, window.height);
        Self {
            filter,
            window,
            axis,
            columns,
            rows,
        }
    }

    /// Whether samples carry weights other than 1 (a filter with negative lobes).
    #[inline]
    pub fn weighted(&self) -> bool {
        self.filter.has_negative_lobes()
    }

    /// The film point (pixels from the full film's top-left corner) of the
    /// sample with the uniform `jitter` for pixel `(x, y)` of the rendered
    /// window, and its weight.
    #[inline]
    pub fn film_point(&self, x: u32, y: u32, jitter: Vec2) -> (Vec2, f32) {
        let Some(axis) = &self.axis else {
            let corner = Vec2::new((self.window.x + x) as f32, (self.window.y + y) as f32);
            return (corner + jitter, 1.0);
        };
        let (column, row) = (self.columns[x as usize], self.rows[y as usize]);
        let sx = axis.sample(f64::from(jitter.x), column.lo, column.hi);
        let sy = axis.sample(f64::from(jitter.y), row.lo, row.hi);
        let centre_x = f64::from(self.window.x + x) + 0.5;
        let centre_y = f64::from(self.window.y + y) + 0.5;
        let point = Vec2::new((centre_x + sx.offset) as f32, (centre_y + sy.offset) as f32);
        let weight = if self.weighted() {
            (sx.sign * column.weight * sy.sign * row.weight) as f32
        } else {
            1.0
        };
        (point, weight)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILTERS: [FilterDescription; 6] = [
        FilterDescription::Tent { radius: 1.0 },
        FilterDescription::Tent { radius: 1.7 },
        FilterDescription::Gaussian { stddev: 0.5 },
        FilterDescription::Mitchell {
            b: 1.0 / 3.0,
            c: 1.0 / 3.0,
        },
        FilterDescription::Mitchell { b: 0.0, c: 0.5 },
        FilterDescription::Lanczos { lobes: 3 },
    ];

    #[test]
    fn mitsuba_values() {
        // Mitsuba 3.9.1's filters at a few points (exact evaluation; its
        // Gaussian is a polynomial fit, within 10⁻³ of exp).
        let gaussian = FilterDescription::Gaussian { stddev: 0.5 };
        for (x, value) in [
            (0.0, 0.9992471),
            (0.5, 0.606423),
            (1.0, 0.1349605),
            (1.5, 0.0107582),
        ] {
            assert!((gaussian.eval(x) - value).abs() < 1e-3, "gaussian({x})");
        }
        let mitchell = FILTERS[3];
        assert!((mitchell.eval(0.0) - 8.0 / 9.0).abs() < 1e-7);
        assert!(mitchell.eval(1.5) < 0.0 && mitchell.eval(2.0).abs() < 1e-12);
        let catmull_rom = FILTERS[4];
        assert!((catmull_rom.eval(0.0) - 1.0).abs() < 1e-12 && catmull_rom.eval(1.0).abs() < 1e-12);
        let lanczos = FILTERS[5];
        assert_eq!(lanczos.eval(0.0), 1.0);
        assert!(lanczos.eval(1.0).abs() < 1e-12 && lanczos.eval(1.5) < 0.0);
        assert_eq!(FILTERS[0].eval(0.25), 0.75);
    }

    #[test]
    fn the_table_is_the_filter() {
        // The interpolant of |f| and its integral against quadrature of f.
        for filter in FILTERS {
            let axis = AxisSampler::new(&filter);
            let r = f64::from(filter.radius());
            let n = 200_000;
            let (mut abs, mut signed) = (0.0, 0.0);
            for i in 0..n {
                let x = -r + (i as f64 + 0.5) * 2.0 * r / n as f64;
                abs += filter.eval(x).abs() * 2.0 * r / n as f64;
                signed += filter.eval(x) * 2.0 * r / n as f64;
            }
            let (a, f) = axis.mass(-r, r);
            assert!(
                (a - abs).abs() < 1e-5 * abs,
                "{filter:?}: ∫|f| {a} vs {abs}"
            );
            assert!(
                (f - signed).abs() < 1e-4 * abs,
                "{filter:?}: ∫f {f} vs {signed}"
            );
        }
    }

    #[test]
    fn sampling_inverts_the_running_integral() {
        for filter in FILTERS {
            let axis = AxisSampler::new(&filter);
            let r = f64::from(filter.radius());
            for (lo, hi) in [(-r, r), (-0.5, r), (-r, 0.7), (-0.5, 0.5)] {
                let (total, _) = axis.mass(lo, hi);
                for i in 0..=1000 {
                    let u = f64::from(i) / 1000.0;
                    let s = axis.sample(u, lo, hi);
                    assert!((lo..=hi).contains(&s.offset), "{filter:?}: {s:?} outside");
                    let below = axis.mass(lo, s.offset).0 / total;
                    assert!(
                        (below - u).abs() < 1e-9,
                        "{filter:?} [{lo}, {hi}]: u {u} → {below}"
                    );
                }
            }
        }
    }

    #[test]
    fn box_keeps_the_jitter_and_positive_filters_weigh_one() {
        let film = FilmDescription::new(8, 4, FilterDescription::Box);
        let jitter = Vec2::new(0.25, 0.75);
        assert_eq!(
            PixelFilter::new(&film).film_point(3, 2, jitter),
            (Vec2::new(3.25, 2.75), 1.0)
        );
        let tent = PixelFilter::new(&FilmDescription::new(8, 4, FILTERS[0]));
        let (point, weight) = tent.film_point(3, 2, Vec2::splat(0.5));
        assert_eq!((point, weight), (Vec2::new(3.5, 2.5), 1.0));
        // At the film's edge a sample never leaves the film.
        let (point, _) = tent.film_point(0, 0, Vec2::ZERO);
        assert_eq!(point, Vec2::ZERO);
    }
}
