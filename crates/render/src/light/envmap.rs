//! Mitsuba's `envmap`: radiance from every direction at infinity, read from a
//! latitude-longitude image, and sampled by the lecture's two-dimensional CDF
//! inversion.
//!
//! Directions and the image (Mitsuba 3's conventions, `src/emitters/envmap.cpp`):
//! in the map's frame (`to_world`, +y up) a unit direction `d` has
//! `u = atan2(d.x, −d.z) / 2π` and `v = acos(d.y) / π`, and back
//! `d = (sin φ sin θ, cos θ, −cos φ sin θ)` with `φ = 2πu`, `θ = πv`. The
//! radiance is the bilinear interpolation of a `W × H` image whose pixel
//! centres sit at `u = (i + ½)/W` (wrapping around in u) and `v = j/(H − 1)`
//! (row 0 on the +y pole, row H − 1 on −y), times `scale`.
//!
//! Sampling: the `W × (H − 1)` patches between pixel centres get the weight
//! `ℓ · sin θ` — ℓ the mean luminance of the patch's four corner pixels, θ at
//! the patch's middle — and a [`PiecewiseConstant2D`] draws a patch and a
//! point in it (marginal over rows, conditional in the row, each by binary
//! search in its CDF). A patch whose corners are all black has weight 0 and
//! so has zero radiance everywhere inside: the density is positive wherever
//! the radiance is. With `dω = 2π² sin θ du dv`, the density in solid angle is
//! `p(u, v) / (2π² sin θ)`.

use std::f32::consts::{PI, TAU};
use std::fmt;
use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};
use sampling::distribution::PiecewiseConstant2D;
use sampling::pdf::{Density, Pdf, SolidAngle};

use super::{Emitter, LightContext, LightPoint, LightSample, LightSampling, rgb};
use crate::image_io::Image;
use crate::scene::validate::check_emission;
use crate::scene::{Rgb, luminance};

/// An environment map: the image, its frame and its sampling distribution.
/// The image and the distribution are shared between copies.
#[derive(Clone, Debug)]
pub struct EnvironmentMap {
    /// The image, row-major from the top (+y), linear RGB.
    texels: Arc<Image>,
    scale: f32,
    /// Map frame → world (a rotation; `to_world`'s linear part, orthonormalised).
    to_world: Mat3,
    to_local: Mat3,
    /// Over the `W × (H − 1)` patches: `(s, t) ∈ [0, 1)²` is the point
    /// `u = s + ½/W`, `v = t`; `None` for a black map, which has nothing
    /// to sample (and draws no samples: a map switched off by its image).
    distribution: Option<Arc<PiecewiseConstant2D>>,
    /// `π ∫ L dω`, what `--light-pick power` weighs (as a constant light's).
    power: Rgb,
    /// Where it came from, for messages.
    source: String,
}

impl PartialEq for EnvironmentMap {
    /// The same map: the same shared image and frame.
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.texels, &other.texels)
            && self.scale == other.scale
            && self.to_world == other.to_world
    }
}

impl EnvironmentMap {
    /// The map of `image` (named `source` in messages) times `scale`, its
    /// frame the linear part of `to_world`. Errors: an image narrower than
    /// 1 or shorter than 2 pixels, a non-finite or negative texel, or a frame
    /// that is not a rotation times a scale.
    pub fn new(image: Image, scale: f32, to_world: Mat3, source: &str) -> Result<Self, String> {
        let (w, h) = (image.width() as usize, image.height() as usize);
        if w < 1 || h < 2 {
            return Err(format!(
                "{source}: an environment map needs at least 1 × 2 pixels, not {w} × {h}"
            ));
        }
        if let Some((i, c)) = image
            .pixels()
            .iter()
            .enumerate()
            .find(|(_, c)| !(c.is_finite() && c.cmpge(Vec3::ZERO).all()))
        {
            return Err(format!(
                "{source}: pixel ({}, {}) = {c} is not finite and non-negative",
                i % w,
                i / w
            ));
        }
        let frame = rotation_of(to_world)
            .ok_or_else(|| format!("{source}: to_world must rotate (and may scale uniformly)"))?;
        let texel = |i: usize, j: usize| image.pixels()[j * w + i % w];
        // Patch (i, j): between the pixel centres of columns i, i + 1 and
        // rows j, j + 1.
        let weights: Vec<f32> = (0..h - 1)
            .flat_map(|j| {
                let sin_theta = (PI * (j as f32 + 0.5) / (h - 1) as f32).sin();
                (0..w).map(move |i| {
                    let corners = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)];
                    corners
                        .iter()
                        .map(|&(x, y)| luminance(texel(x, y)))
                        .sum::<f32>()
                        / 4.0
                        * sin_theta
                })
            })
            .collect();
        let distribution = weights
            .iter()
            .any(|&w| w > 0.0)
            .then(|| PiecewiseConstant2D::new(&weights, w, h - 1))
            .transpose()
            .map_err(|e| format!("{source}: cannot sample the map ({e})"))?;
        // π ∫ L dω, with L over each patch its corners' mean and the patch's
        // solid angle (2π/W)(cos θj − cos θj+1) exact.
        let mut integral = Rgb::ZERO;
        for j in 0..h - 1 {
            let band = (PI * j as f32 / (h - 1) as f32).cos()
                - (PI * (j + 1) as f32 / (h - 1) as f32).cos();
            for i in 0..w {
                let corners = texel(i, j) + texel(i + 1, j) + texel(i, j + 1) + texel(i + 1, j + 1);
                integral += corners * (band / 4.0);
            }
        }
        let power = integral * (PI * TAU * scale / w as f32);
        Ok(Self {
            texels: Arc::new(image),
            scale,
            to_world: frame,
            to_local: frame.transpose(),
            distribution: distribution.map(Arc::new),
            power,
            source: source.to_owned(),
        })
    }

    /// The radiance along the world direction `direction` (away from the
    /// scene): the image's bilinear interpolation at its (u, v).
    pub fn radiance(&self, direction: Vec3) -> Rgb {
        let (u, v) = uv_of(self.to_local * direction);
        self.lookup(u, v)
    }

    /// The bilinear interpolation at `(u, v)`, `u` wrapping, `v` clamped.
    fn lookup(&self, u: f32, v: f32) -> Rgb {
        let (w, h) = (self.texels.width() as usize, self.texels.height() as usize);
        let column = (u - u.floor()) * w as f32 - 0.5;
        let row = v.clamp(0.0, 1.0) * (h - 1) as f32;
        let (i0, fx) = (column.floor(), column - column.floor());
        let j0 = row.floor().min((h - 2) as f32);
        let fy = row - j0;
        let i0 = (i0 as isize).rem_euclid(w as isize) as usize;
        let j0 = j0 as usize;
        let texel = |i: usize, j: usize| self.texels.pixels()[j * w + i % w];
        let top = texel(i0, j0) * (1.0 - fx) + texel(i0 + 1, j0) * fx;
        let bottom = texel(i0, j0 + 1) * (1.0 - fx) + texel(i0 + 1, j0 + 1) * fx;
        (top * (1.0 - fy) + bottom * fy) * self.scale
    }

    /// The density in solid angle of the world direction `wi`.
    fn pdf_of(&self, wi: Vec3) -> Pdf<SolidAngle> {
        let local = (self.to_local * wi).normalize();
        let (u, v) = uv_of(local);
        let sin_theta = (local.x * local.x + local.z * local.z).sqrt();
        let Some(distribution) = &self.distribution else {
            return Pdf::ZERO;
        };
        if sin_theta <= 0.0 {
            return Pdf::ZERO;
        }
        let w = self.texels.width() as f32;
        let s = u - 0.5 / w;
        let point = Vec2::new(s - s.floor(), v.min(1.0 - f32::EPSILON));
        Pdf::new(distribution.pdf(point) / (2.0 * PI * PI * sin_theta))
    }

    /// The image's size, columns × rows.
    pub fn size(&self) -> (u32, u32) {
        (self.texels.width(), self.texels.height())
    }

    /// Its sampling distribution over the patches (`(s, t)`, `u = s + ½/W`);
    /// `None` for a black map.
    pub fn distribution(&self) -> Option<&PiecewiseConstant2D> {
        self.distribution.as_deref()
    }
}

/// `(u, v)` of a unit direction in the map's frame.
fn uv_of(d: Vec3) -> (f32, f32) {
    let u = d.x.atan2(-d.z) / TAU;
    (u - u.floor(), d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// The unit direction of `(u, v)` in the map's frame, and sin θ.
fn direction_of(u: f32, v: f32) -> (Vec3, f32) {
    let (sin_phi, cos_phi) = (TAU * u).sin_cos();
    let (sin_theta, cos_theta) = (PI * v).sin_cos();
    (
        Vec3::new(sin_phi * sin_theta, cos_theta, -cos_phi * sin_theta),
        sin_theta,
    )
}

/// The rotation of a linear map `m = s·R` (s > 0), or `None` if it is not one.
fn rotation_of(m: Mat3) -> Option<Mat3> {
    let scale = m.x_axis.length();
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let r = m * (1.0 / scale);
    let orthonormal = (r.transpose() * r - Mat3::IDENTITY)
        .to_cols_array()
        .iter()
        .all(|e| e.abs() <= 1e-4);
    (orthonormal && r.determinant() > 0.0).then_some(r)
}

impl fmt::Display for EnvironmentMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (w, h) = self.size();
        write!(
            f,
            "envmap {} ({w} × {h}), scale {}, mean radiance {}",
            self.source,
            self.scale,
            rgb(self.power / (4.0 * PI * PI))
        )
    }
}

impl Emitter for EnvironmentMap {
    const NAME: &'static str = "envmap";

    /// A patch by its weight, a point in it uniformly: the 2D CDF inversion.
    #[inline]
    fn sample(&self, _: &LightContext, u: Vec2, _: LightSampling) -> Option<LightSample> {
        let drawn = self.distribution.as_ref()?.sample(u);
        let w = self.texels.width() as f32;
        let (s, v) = (drawn.point.x, drawn.point.y);
        let u = s + 0.5 / w;
        let (local, sin_theta) = direction_of(u - u.floor(), v);
        if sin_theta <= 0.0 || drawn.pdf <= 0.0 {
            return None;
        }
        let pdf = Pdf::new(drawn.pdf / (2.0 * PI * PI * sin_theta));
        Some(LightSample {
            wi: self.to_world * local,
            distance: f32::INFINITY,
            radiance: self.lookup(u, v),
            pdf: Density::Continuous(pdf),
        })
    }

    #[inline]
    fn pdf(
        &self,
        _: &LightContext,
        wi: Vec3,
        _: Option<&LightPoint>,
        _: LightSampling,
    ) -> Pdf<SolidAngle> {
        self.pdf_of(wi)
    }

    fn power(&self) -> Rgb {
        self.power
    }

    fn check(&self) -> Result<(), String> {
        check_emission(Rgb::splat(self.scale), "its scale")
    }

    #[inline]
    fn radiance_from_infinity(&self, direction: Vec3) -> Rgb {
        self.radiance(direction)
    }

    fn is_infinite(&self) -> bool {
        true
    }
}
