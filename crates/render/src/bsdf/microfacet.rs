//! Microfacet distributions (DESIGN.md §6.2): the Beckmann and GGX
//! (Trowbridge–Reitz) normal distributions with anisotropic roughness
//! `(αu, αv)`, Smith's masking function, and the sampling of their normals —
//! of the visible normals (Heitz & d'Eon 2014; Heitz 2018) or of `D cos θm`
//! — with the densities those samplings have, as pure functions of the local
//! frame (z = macrosurface normal).
//!
//! Formulas (Walter et al. 2007; Heitz 2014, "Understanding the
//! masking-shadowing function"; Mitsuba 3's `microfacet.h`), with
//! `x̃ = mx/αu`, `ỹ = my/αv`:
//!
//! - Beckmann `D(m) = exp(−(x̃² + ỹ²)/cos²θm) / (π αu αv cos⁴θm)`;
//! - GGX `D(m) = 1 / (π αu αv (x̃² + ỹ² + cos²θm)²)`;
//! - masking `G1(v, m) = 1/(1 + Λ(v))` where `v·m` and `v·n` agree in sign
//!   (else 0), with `a = 1/(α tan θv)`, `α tan θv = √((αu vx)² + (αv vy)²)/vz`:
//!   GGX `Λ = (√(1 + 1/a²) − 1)/2`; Beckmann `Λ = (erf(a) − 1)/2 +
//!   e^(−a²)/(2a√π)` — the exact Smith function, where Mitsuba uses a
//!   rational fit within 0.35 %: the visible-normal density below integrates
//!   to 1 only with the exact one;
//! - `G(wi, wo, m) = G1(wi, m) G1(wo, m)` (uncorrelated, as Mitsuba);
//! - the visible normals of `w`: `D_w(m) = G1(w, m) max(0, w·m) D(m) / cos θw`,
//!   a density of `m` in solid angle that integrates to 1.
//!
//! Sampling the visible normals: GGX by Dupuy & Benyoub's spherical caps
//! (2023), exact; Beckmann by the stretched configuration of Heitz & d'Eon
//! (2014) with the visible slope's inverse CDF solved to double precision
//! (Newton's method inside a bracket, where Mitsuba runs three Newton steps
//! from a fit).
//!
//! Roughness below 10⁻⁴ is clamped to it, as Mitsuba does (the smooth models
//! are the limit). [`Roughness`] is a distribution whose roughness is
//! textured, as the rough models hold it.

use std::f32::consts::{PI, TAU};
use std::f64::consts::PI as PI64;
use std::fmt;

use glam::{Vec2, Vec3};
use statrs::function::erf::{erf, erf_inv};

use crate::texture::Texture;

/// The shape of the microfacet normal distribution (Mitsuba's `distribution`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Distribution {
    /// Beckmann's Gaussian of slopes (Mitsuba's default).
    Beckmann,
    /// GGX (Trowbridge–Reitz), with longer tails.
    Ggx,
}

impl Distribution {
    /// Mitsuba's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Beckmann => "beckmann",
            Self::Ggx => "ggx",
        }
    }
}

/// The smallest roughness, as Mitsuba clamps it.
pub const MIN_ALPHA: f32 = 1e-4;

/// A microfacet distribution of roughness `(αu, αv)` along the frame's x and y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microfacet {
    /// The distribution.
    pub distribution: Distribution,
    /// Roughness along x.
    pub alpha_u: f32,
    /// Roughness along y.
    pub alpha_v: f32,
}

impl Microfacet {
    /// The distribution with roughness `alpha_u`, `alpha_v`, each clamped to
    /// at least [`MIN_ALPHA`].
    #[inline]
    pub fn new(distribution: Distribution, alpha_u: f32, alpha_v: f32) -> Self {
        Self {
            distribution,
            alpha_u: alpha_u.max(MIN_ALPHA),
            alpha_v: alpha_v.max(MIN_ALPHA),
        }
    }

    /// `D(m)`, the density of microfacet normals per unit projected area
    /// (`∫ D(m) cos θm dωm = 1`); 0 below the macrosurface.
    #[inline]
    pub fn d(&self, m: Vec3) -> f32 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let (x, y) = (m.x / self.alpha_u, m.y / self.alpha_v);
        let cos2 = m.z * m.z;
        let norm = PI * self.alpha_u * self.alpha_v;
        let value = match self.distribution {
            Distribution::Beckmann => (-(x * x + y * y) / cos2).exp() / (norm * cos2 * cos2),
            Distribution::Ggx => {
                let s = x * x + y * y + cos2;
                1.0 / (norm * s * s)
            }
        };
        // Mitsuba's cut-off, which keeps denormals out.
        if value * m.z > 1e-20 { value } else { 0.0 }
    }

    /// Smith's masking `G1(v, m)`: the fraction of microfacets of normal `m`
    /// that `v` sees; 0 where `v` sees the microfacet's back.
    #[inline]
    pub fn g1(&self, v: Vec3, m: Vec3) -> f32 {
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let xy = (self.alpha_u * v.x).powi(2) + (self.alpha_v * v.y).powi(2);
        if xy == 0.0 {
            return 1.0;
        }
        let tan2 = xy / (v.z * v.z);
        match self.distribution {
            Distribution::Ggx => 2.0 / (1.0 + (1.0 + tan2).sqrt()),
            Distribution::Beckmann => {
                let a = 1.0 / f64::from(tan2).sqrt();
                if a > 6.0 {
                    // Λ < 10⁻¹⁷.
                    return 1.0;
                }
                let lambda = 0.5 * (erf(a) - 1.0) + (-a * a).exp() / (2.0 * a * PI64.sqrt());
                (1.0 / (1.0 + lambda)) as f32
            }
        }
    }

    /// `G(wi, wo, m) = G1(wi, m) G1(wo, m)`.
    #[inline]
    pub fn g(&self, wi: Vec3, wo: Vec3, m: Vec3) -> f32 {
        self.g1(wi, m) * self.g1(wo, m)
    }

    /// The density of [`Microfacet::sample_visible`]'s normal `m` for `w`:
    /// `D(m) G1(w, m) |w·m| / cos θw` (0 where `w` does not see `m`).
    #[inline]
    pub fn visible_pdf(&self, w: Vec3, m: Vec3) -> f32 {
        if w.z <= 0.0 {
            return 0.0;
        }
        self.d(m) * self.g1(w, m) * w.dot(m).abs() / w.z
    }

    /// A normal `m` of the normals visible from `w` (`w.z > 0`), from the
    /// uniform numbers `u`, with density [`Microfacet::visible_pdf`].
    pub fn sample_visible(&self, w: Vec3, u: Vec2) -> Vec3 {
        // The stretched configuration: roughness 1.
        let stretched = Vec3::new(self.alpha_u * w.x, self.alpha_v * w.y, w.z).normalize();
        match self.distribution {
            Distribution::Ggx => {
                // Dupuy & Benyoub 2023: the visible normals of roughness 1
                // are h = c + w with c uniform on the spherical cap
                // z ≥ −w.z.
                let phi = TAU * u.x;
                let z = (1.0 - u.y) * (1.0 + stretched.z) - stretched.z;
                let sin_theta = (1.0 - z * z).clamp(0.0, 1.0).sqrt();
                let c = Vec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), z);
                let h = c + stretched;
                Vec3::new(self.alpha_u * h.x, self.alpha_v * h.y, h.z).normalize()
            }
            Distribution::Beckmann => {
                let (x, y) = beckmann_visible_slope(f64::from(stretched.z), u);
                // Rotate the slope to the azimuth of w, then unstretch.
                let r = stretched.x.hypot(stretched.y);
                let (cos_phi, sin_phi) = if r > 0.0 {
                    (stretched.x / r, stretched.y / r)
                } else {
                    (1.0, 0.0)
                };
                let (sx, sy) = (
                    (f64::from(cos_phi) * x - f64::from(sin_phi) * y) as f32 * self.alpha_u,
                    (f64::from(sin_phi) * x + f64::from(cos_phi) * y) as f32 * self.alpha_v,
                );
                Vec3::new(-sx, -sy, 1.0).normalize()
            }
        }
    }

    /// The density of [`Microfacet::sample_normal`]'s `m`: `D(m) cos θm`.
    #[inline]
    pub fn normal_pdf(&self, m: Vec3) -> f32 {
        self.d(m) * m.z.max(0.0)
    }

    /// A normal `m` with density `D(m) cos θm` (all normals, visible or not:
    /// Mitsuba's `sample_visible = false`), by the inverse CDF of the
    /// distribution of slopes (Walter et al. 2007, eqs. 28, 29, 35, 36,
    /// anisotropic as in Mitsuba).
    pub fn sample_normal(&self, u: Vec2) -> Vec3 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        let (sin_phi, cos_phi, alpha2) = if au == av {
            let (s, c) = (TAU * u.y).sin_cos();
            (s, c, au * au)
        } else {
            // φ with tan φ = (αv/αu) tan(2π u), in the quadrant of 2π u.
            let phi = (av * (TAU * u.y).sin()).atan2(au * (TAU * u.y).cos());
            let (s, c) = phi.sin_cos();
            (s, c, 1.0 / ((c / au).powi(2) + (s / av).powi(2)))
        };
        // tan²θ of the slope distribution's radial inverse CDF.
        let tan2 = match self.distribution {
            Distribution::Beckmann => -alpha2 * (1.0 - u.x).ln(),
            Distribution::Ggx => alpha2 * u.x / (1.0 - u.x),
        };
        let cos_theta = 1.0 / (1.0 + tan2).sqrt();
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        Vec3::new(cos_phi * sin_theta, sin_phi * sin_theta, cos_theta)
    }
}

/// A microfacet distribution with textured roughness, as rough models hold
/// it: evaluated at a shading point's uv into a [`Microfacet`].
#[derive(Clone, Debug, PartialEq)]
pub struct Roughness {
    /// Beckmann or GGX.
    pub distribution: Distribution,
    /// Roughness along the shading frame's x (Mitsuba's `alpha_u`, or `alpha`).
    pub alpha_u: Texture<f32>,
    /// Roughness along y (Mitsuba's `alpha_v`, or `alpha`).
    pub alpha_v: Texture<f32>,
    /// Whether normals are drawn from those visible from `wo` (Mitsuba's
    /// default) or from `D cos θm`.
    pub sample_visible: bool,
}

impl Roughness {
    /// Isotropic roughness `alpha`, visible normals sampled.
    pub fn isotropic(distribution: Distribution, alpha: impl Into<Texture<f32>>) -> Self {
        let alpha = alpha.into();
        Self {
            distribution,
            alpha_u: alpha.clone(),
            alpha_v: alpha,
            sample_visible: true,
        }
    }

    /// The distribution at `uv`.
    #[inline]
    pub fn at(&self, uv: Vec2) -> Microfacet {
        Microfacet::new(
            self.distribution,
            self.alpha_u.eval(uv),
            self.alpha_v.eval(uv),
        )
    }

    /// A microfacet normal for `wo` (`wo.z > 0`) from `u`.
    #[inline]
    pub fn sample(&self, mf: &Microfacet, wo: Vec3, u: Vec2) -> Vec3 {
        if self.sample_visible {
            mf.sample_visible(wo, u)
        } else {
            mf.sample_normal(u)
        }
    }

    /// The density of [`Roughness::sample`]'s normal `m` for `wo`.
    #[inline]
    pub fn pdf(&self, mf: &Microfacet, wo: Vec3, m: Vec3) -> f32 {
        if self.sample_visible {
            mf.visible_pdf(wo, m)
        } else {
            mf.normal_pdf(m)
        }
    }

    /// Roughness values are finite and ≥ 0 (below 10⁻⁴ they are clamped).
    pub fn check(&self) -> Result<(), String> {
        for (alpha, name) in [(&self.alpha_u, "alpha_u"), (&self.alpha_v, "alpha_v")] {
            alpha.check(|a| {
                if a.is_finite() && a >= 0.0 {
                    Ok(())
                } else {
                    Err(format!("{name} {a} is not a non-negative roughness"))
                }
            })?;
        }
        Ok(())
    }
}

impl fmt::Display for Roughness {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}, alpha ", self.distribution.name())?;
        if self.alpha_u == self.alpha_v {
            write!(f, "{}", self.alpha_u)
        } else {
            write!(f, "{} × {}", self.alpha_u, self.alpha_v)
        }
    }
}

/// The mean over the visible normals `m` of `w` (`w.z > 0`) of what light
/// along `w` keeps when it meets an interface of relative index `eta`
/// there and leaves unmasked: refracted, `E[(1 − F(w·m)) G1(t, m)]` with
/// `t` the refraction (`transmitted`), or reflected, `E[F(w·m) G1(r, m)]`
/// with `r` the reflection above the surface — the directional albedo of
/// a rough dielectric interface's transmission or reflection, by
/// `n × n`-point Gauss–Legendre quadrature over the unit square of the
/// visible-normal sampling (Mitsuba's `eval_transmittance` and
/// `eval_reflectance`, which use `n` = 32 for `eta > 1` and 128 below).
pub fn rough_interface_albedo(
    mf: &Microfacet,
    w: Vec3,
    eta: f32,
    n: usize,
    transmitted: bool,
) -> f64 {
    let nodes = gauss_legendre(n);
    let mut total = 0.0;
    for &(x, wx) in &nodes {
        for &(y, wy) in &nodes {
            let u = Vec2::new((0.5 * x + 0.5) as f32, (0.5 * y + 0.5) as f32);
            let m = mf.sample_visible(w, u);
            let f = super::fresnel::dielectric(w.dot(m), eta);
            let kept = if transmitted {
                let t = super::fresnel::refract(w, m, f.cos_t, f.eta_ti);
                if t.z * w.z >= 0.0 {
                    0.0
                } else {
                    mf.g1(t, m) * (1.0 - f.reflectance)
                }
            } else {
                let r = super::fresnel::reflect_about(w, m);
                if r.z <= 0.0 {
                    0.0
                } else {
                    mf.g1(r, m) * f.reflectance
                }
            };
            total += f64::from(kept) * wx * wy * 0.25;
        }
    }
    total
}

/// The nodes and weights of the `n`-point Gauss–Legendre rule on [−1, 1]:
/// the roots of the Legendre polynomial `Pn` by Newton's method from
/// Chebyshev's estimates, weights `2 / ((1 − x²) Pn'(x)²)`.
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI64 * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut derivative = 1.0;
            for _ in 0..100 {
                // P_n(x) and P_n'(x) by the three-term recurrence.
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let pn = if n == 0 { 1.0 } else { p1 };
                let pn_1 = if n == 0 { 0.0 } else { p0 };
                derivative = n as f64 * (x * pn - pn_1) / (x * x - 1.0);
                let step = pn / derivative;
                x -= step;
                if step.abs() < 1e-15 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * derivative * derivative))
        })
        .collect()
}

/// The slope `(x, y)` of a Beckmann microfacet of roughness 1 visible from a
/// direction of `cos θ` in the xz half-plane (x ≥ 0), from `u`: `y` is
/// Gaussian, `erf⁻¹(2u₂ − 1)`; `x` has the density ∝ `(cos θ − x sin θ)
/// e^(−x²)` for `x < cot θ`, whose CDF is
/// `C(x) ∝ cos θ (√π/2)(1 + erf x) + sin θ e^(−x²)/2`, inverted here
/// (Heitz & d'Eon 2014, §4).
fn beckmann_visible_slope(cos_theta: f64, u: Vec2) -> (f64, f64) {
    // Keep the Gaussians' inverse finite (a mass of 10⁻⁸ cut from the tails).
    let clamp = |v: f32| f64::from(v).clamp(1e-9, 1.0 - 1e-9);
    let (u1, u2) = (clamp(u.x), clamp(u.y));
    let y = erf_inv(2.0 * u2 - 1.0);
    let cos = cos_theta.clamp(0.0, 1.0);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let half_sqrt_pi = 0.5 * PI64.sqrt();
    let cdf = |x: f64| cos * half_sqrt_pi * (1.0 + erf(x)) + sin * 0.5 * (-x * x).exp();
    // The support ends at cot θ (the slope w grazes); far below, the mass
    // is below 10⁻¹⁸.
    let (mut lo, mut hi) = (-6.5, if sin > 0.0 { (cos / sin).min(6.5) } else { 6.5 });
    let target = u1 * cdf(hi) + (1.0 - u1) * cdf(lo);
    let mut x = 0.5 * (lo + hi);
    for _ in 0..100 {
        let value = cdf(x) - target;
        if value > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let derivative = (cos - x * sin) * (-x * x).exp();
        let newton = x - value / derivative;
        let next = if derivative > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 1e-13 * (1.0 + x.abs()) {
            x = next;
            break;
        }
        x = next;
    }
    (x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distributions() -> Vec<Microfacet> {
        let mut all = Vec::new();
        for d in [Distribution::Beckmann, Distribution::Ggx] {
            for (au, av) in [(0.05, 0.05), (0.3, 0.3), (0.8, 0.8), (0.1, 0.5)] {
                all.push(Microfacet::new(d, au, av));
            }
        }
        all
    }

    /// `∫ f(ω) dω` over the upper hemisphere by the midpoint rule in
    /// (cos θ, φ) with `n × 4n` cells, refined near the pole where sharp
    /// lobes live (cos θ substituted as 1 − t², dcos = 2t dt).
    fn hemisphere(n: usize, f: impl Fn(Vec3) -> f64) -> f64 {
        let mut total = 0.0;
        for i in 0..n {
            let t = (i as f64 + 0.5) / n as f64;
            let cos = 1.0 - t * t;
            let sin = (1.0 - cos * cos).max(0.0).sqrt();
            for j in 0..4 * n {
                let phi = (j as f64 + 0.5) / (4 * n) as f64 * std::f64::consts::TAU;
                let w = Vec3::new(
                    (sin * phi.cos()) as f32,
                    (sin * phi.sin()) as f32,
                    cos as f32,
                );
                total += f(w) * 2.0 * t;
            }
        }
        total / n as f64 * std::f64::consts::TAU / (4 * n) as f64
    }

    /// The projected-area normalisation `∫ D cos θm = 1` and the visible
    /// normals' `∫ D_w = 1` for several directions (the second holds only
    /// with the exact Smith function of each distribution).
    #[test]
    fn distributions_and_visible_normals_integrate_to_one() {
        for mf in distributions() {
            let projected = hemisphere(800, |m| f64::from(mf.d(m) * m.z));
            assert!(
                (projected - 1.0).abs() < 2e-3,
                "{mf:?}: ∫D cos = {projected}"
            );
            for theta in [0.0f32, 0.7, 1.3, 1.55] {
                let w = Vec3::new(theta.sin() * 0.6, theta.sin() * 0.8, theta.cos());
                let visible = hemisphere(800, |m| f64::from(mf.visible_pdf(w, m)));
                assert!(
                    (visible - 1.0).abs() < 3e-3,
                    "{mf:?}, θ {theta}: ∫D_w = {visible}"
                );
            }
        }
    }

    /// The rule integrates polynomials of degree 2n − 1 exactly.
    #[test]
    fn gauss_legendre_is_exact_for_polynomials() {
        for n in [1, 5, 32] {
            let rule = gauss_legendre(n);
            let weights: f64 = rule.iter().map(|(_, w)| w).sum();
            assert!((weights - 2.0).abs() < 1e-13, "{n}: {weights}");
            let degree = 2 * n - 1;
            let integral: f64 = rule
                .iter()
                .map(|(x, w)| w * x.powi(degree as i32 - 1))
                .sum();
            let exact = if (degree - 1) % 2 == 0 {
                2.0 / degree as f64
            } else {
                0.0
            };
            assert!(
                (integral - exact).abs() < 1e-13,
                "{n}: {integral} vs {exact}"
            );
        }
    }

    /// Sampled normals are unit, above the surface and seen from `w`.
    #[test]
    fn sampled_normals_are_visible() {
        for mf in distributions() {
            for theta in [0.0f32, 0.9, 1.5] {
                let w = Vec3::new(theta.sin(), 0.0, theta.cos());
                for i in 0..64 {
                    for j in 0..64 {
                        let u = Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 64.0);
                        let m = mf.sample_visible(w, u);
                        assert!((m.length() - 1.0).abs() < 1e-5 && m.z > 0.0, "{mf:?}: {m}");
                        assert!(w.dot(m) > -1e-6, "{mf:?}, θ {theta}: {m} hidden from {w}");
                        let n = mf.sample_normal(u);
                        assert!((n.length() - 1.0).abs() < 1e-5 && n.z > 0.0, "{n}");
                    }
                }
            }
        }
    }
}
