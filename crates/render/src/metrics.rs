//! Error metrics of an image against a reference: RMSE, relMSE and MAE, per
//! channel and overall, and the per-pixel relMSE map the estimator lab draws
//! as a heat map.
//!
//! With `x` the image, `r` the reference and the means taken over pixels (per
//! channel) or over pixels and channels (overall), all sums in f64:
//!
//! - `MSE = mean (x − r)²`, `RMSE = √MSE`;
//! - `relMSE = mean (x − r)² / (r² + ε)` with `ε = 10⁻²` ([`REL_MSE_EPSILON`]),
//!   the relative MSE of Mitsuba's tables (the ε keeps black pixels of the
//!   reference from dominating);
//! - `MAE = mean |x − r|`.
//!
//! Overall RMSE is the root of the mean over pixels and channels, not the mean
//! of the channels' RMSEs. The functions are pure: they read two images and
//! return numbers, or an error when the sizes differ or a pixel is not finite.

use std::fmt;

use crate::image_io::Image;

/// The ε of relMSE's denominator `r² + ε`.
pub const REL_MSE_EPSILON: f64 = 1e-2;

/// One metric per channel (R, G, B) and over all channels.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PerChannel {
    /// Red, green, blue.
    pub channels: [f64; 3],
    /// Over all pixels and channels.
    pub overall: f64,
}

/// The error of an image against a reference.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorMetrics {
    /// Root mean squared error.
    pub rmse: PerChannel,
    /// Relative mean squared error `(x − r)² / (r² + ε)`.
    pub rel_mse: PerChannel,
    /// Mean absolute error.
    pub mae: PerChannel,
}

/// Why two images cannot be compared.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// The images' sizes differ.
    #[error("image sizes differ: {}×{} and reference {}×{}", .image.0, .image.1, .reference.0, .reference.1)]
    SizeMismatch {
        /// The image's width and height.
        image: (u32, u32),
        /// The reference's width and height.
        reference: (u32, u32),
    },
    /// The images have no pixels.
    #[error("the images have no pixels")]
    Empty,
    /// A pixel holds a NaN or infinite value.
    #[error("{which} pixel ({x}, {y}) is not finite: {value}")]
    NotFinite {
        /// "image" or "reference".
        which: &'static str,
        /// Column.
        x: u32,
        /// Row.
        y: u32,
        /// The pixel's value, as text.
        value: String,
    },
}

/// Fails unless `image` and `reference` have the same, non-zero size and
/// finite pixels.
fn check(image: &Image, reference: &Image) -> Result<(), MetricsError> {
    let (a, b) = (
        (image.width(), image.height()),
        (reference.width(), reference.height()),
    );
    if a != b {
        return Err(MetricsError::SizeMismatch {
            image: a,
            reference: b,
        });
    }
    if image.pixels().is_empty() {
        return Err(MetricsError::Empty);
    }
    for (which, picture) in [("image", image), ("reference", reference)] {
        if let Some(i) = picture.pixels().iter().position(|p| !p.is_finite()) {
            let width = picture.width() as usize;
            let p = picture.pixels()[i];
            return Err(MetricsError::NotFinite {
                which,
                x: (i % width) as u32,
                y: (i / width) as u32,
                value: format!("({}, {}, {})", p.x, p.y, p.z),
            });
        }
    }
    Ok(())
}

/// The squared error of one value relative to its reference value.
fn relative_squared_error(x: f64, r: f64) -> f64 {
    (x - r) * (x - r) / (r * r + REL_MSE_EPSILON)
}

/// RMSE, relMSE and MAE of `image` against `reference`.
pub fn compare(image: &Image, reference: &Image) -> Result<ErrorMetrics, MetricsError> {
    compare_where(image, reference, |_| true)
}

/// [`compare`] over the pixels whose row-major index `keep` accepts (a
/// region of the image); `MetricsError::Empty` when it keeps none.
pub fn compare_where(
    image: &Image,
    reference: &Image,
    keep: impl Fn(usize) -> bool,
) -> Result<ErrorMetrics, MetricsError> {
    check(image, reference)?;
    let mut squared = [0.0f64; 3];
    let mut relative = [0.0f64; 3];
    let mut absolute = [0.0f64; 3];
    let mut n = 0usize;
    for (i, (x, r)) in image.pixels().iter().zip(reference.pixels()).enumerate() {
        if !keep(i) {
            continue;
        }
        n += 1;
        let (x, r) = (x.as_dvec3().to_array(), r.as_dvec3().to_array());
        for c in 0..3 {
            let d = x[c] - r[c];
            squared[c] += d * d;
            relative[c] += relative_squared_error(x[c], r[c]);
            absolute[c] += d.abs();
        }
    }
    if n == 0 {
        return Err(MetricsError::Empty);
    }
    let n = n as f64;
    let per_channel = |sums: [f64; 3], finish: fn(f64) -> f64| PerChannel {
        channels: sums.map(|s| finish(s / n)),
        overall: finish(sums.iter().sum::<f64>() / (3.0 * n)),
    };
    Ok(ErrorMetrics {
        rmse: per_channel(squared, f64::sqrt),
        rel_mse: per_channel(relative, |v| v),
        mae: per_channel(absolute, |v| v),
    })
}

/// Each pixel's relMSE against `reference` (the mean over its three
/// channels), row-major from the top row: the values of the error heat map.
pub fn rel_mse_map(image: &Image, reference: &Image) -> Result<Vec<f64>, MetricsError> {
    check(image, reference)?;
    Ok(image
        .pixels()
        .iter()
        .zip(reference.pixels())
        .map(|(x, r)| {
            let (x, r) = (x.as_dvec3().to_array(), r.as_dvec3().to_array());
            (0..3)
                .map(|c| relative_squared_error(x[c], r[c]))
                .sum::<f64>()
                / 3.0
        })
        .collect())
}

impl fmt::Display for ErrorMetrics {
    /// A small table: one row per metric, columns R, G, B and overall.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:<8} {:>12} {:>12} {:>12} {:>12}",
            "metric", "R", "G", "B", "overall"
        )?;
        for (name, m) in [
            ("RMSE", &self.rmse),
            ("relMSE", &self.rel_mse),
            ("MAE", &self.mae),
        ] {
            writeln!(
                f,
                "{:<8} {:>12.6e} {:>12.6e} {:>12.6e} {:>12.6e}",
                name, m.channels[0], m.channels[1], m.channels[2], m.overall
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    fn constant(width: u32, height: u32, rgb: Vec3) -> Image {
        Image::from_fn(width, height, |_, _| rgb)
    }

    #[test]
    fn an_image_against_itself_is_exact() {
        let image = Image::from_fn(4, 3, |x, y| Vec3::new(x as f32, y as f32, 0.5));
        let m = compare(&image, &image).unwrap();
        assert_eq!(m, ErrorMetrics::default());
        assert!(
            rel_mse_map(&image, &image)
                .unwrap()
                .iter()
                .all(|&v| v == 0.0)
        );
    }

    #[test]
    fn closed_forms() {
        // x − r = (1, 2, 0) everywhere, r = (1, 0, 3).
        let reference = constant(2, 2, Vec3::new(1.0, 0.0, 3.0));
        let image = constant(2, 2, Vec3::new(2.0, 2.0, 3.0));
        let m = compare(&image, &reference).unwrap();
        assert_eq!(m.rmse.channels, [1.0, 2.0, 0.0]);
        assert!((m.rmse.overall - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(m.mae.channels, [1.0, 2.0, 0.0]);
        assert_eq!(m.mae.overall, 1.0);
        let rel = [1.0 / (1.0 + REL_MSE_EPSILON), 4.0 / REL_MSE_EPSILON, 0.0];
        for (got, want) in m.rel_mse.channels.iter().zip(rel) {
            assert!((got - want).abs() < 1e-9);
        }
        assert!((m.rel_mse.overall - rel.iter().sum::<f64>() / 3.0).abs() < 1e-9);
        let map = rel_mse_map(&image, &reference).unwrap();
        assert!(map.iter().all(|v| (v - m.rel_mse.overall).abs() < 1e-9));
    }

    #[test]
    fn a_region_counts_its_pixels_alone() {
        let reference = constant(2, 2, Vec3::ONE);
        let mut image = reference.clone();
        image.set(1, 1, Vec3::splat(3.0));
        let all = compare(&image, &reference).unwrap();
        let corner = compare_where(&image, &reference, |i| i == 3).unwrap();
        let rest = compare_where(&image, &reference, |i| i != 3).unwrap();
        assert_eq!(corner.mae.overall, 2.0);
        assert_eq!(rest, ErrorMetrics::default());
        assert_eq!(all.mae.overall, 0.5);
        assert_eq!(
            compare_where(&image, &reference, |_| false),
            Err(MetricsError::Empty)
        );
    }

    #[test]
    fn sizes_must_match() {
        let error = compare(&Image::new(2, 2), &Image::new(3, 2)).unwrap_err();
        assert_eq!(
            error,
            MetricsError::SizeMismatch {
                image: (2, 2),
                reference: (3, 2)
            }
        );
        assert!(error.to_string().contains("2×2"));
        assert!(rel_mse_map(&Image::new(1, 1), &Image::new(1, 2)).is_err());
        assert_eq!(
            compare(&Image::new(0, 0), &Image::new(0, 0)),
            Err(MetricsError::Empty)
        );
    }

    #[test]
    fn non_finite_pixels_are_named() {
        let mut image = Image::new(3, 2);
        image.set(2, 1, Vec3::new(f32::NAN, 0.0, 0.0));
        let error = compare(&image, &Image::new(3, 2)).unwrap_err();
        assert!(matches!(
            error,
            MetricsError::NotFinite {
                which: "image",
                x: 2,
                y: 1,
                ..
            }
        ));
    }
}
