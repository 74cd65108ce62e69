//! The Fresnel equations and the mirror and refraction maps, as pure
//! functions of the local frame (z = normal), in Mitsuba 3's conventions
//! (`include/mitsuba/render/fresnel.h`): `eta` is the relative index of
//! refraction of the interface, inside over outside (the normal points
//! outside); a direction with `cos θ < 0` arrives from inside, where the
//! relative index is `1/eta`.

use glam::Vec3;

use crate::scene::Rgb;

/// The unpolarised Fresnel reflectance of a dielectric interface and the
/// refracted direction's cosine ([`dielectric`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DielectricFresnel {
    /// The reflectance F; 1 under total internal reflection.
    pub reflectance: f32,
    /// The cosine of the refracted direction, on the other side of the
    /// interface (sign opposite to `cos θi`); 0 under total internal
    /// reflection.
    pub cos_t: f32,
    /// The relative index in the direction of travel, ηt/ηi.
    pub eta_it: f32,
    /// Its reciprocal ηi/ηt, the factor of the refracted direction's x and y.
    pub eta_ti: f32,
}

/// The Fresnel reflectance of unpolarised light meeting a dielectric
/// interface of relative index `eta` at `cos_i` (either side), the mean of
/// the s and p reflectances (Born & Wolf §1.5; Mitsuba's `fresnel`):
/// `rs = (cos i − η cos t)/(cos i + η cos t)`,
/// `rp = (η cos i − cos t)/(η cos i + cos t)` with `η = ηt/ηi` and
/// `cos²t = 1 − (1 − cos²i)/η²` (Snell). Index-matched interfaces reflect
/// nothing and a grazing `cos_i = 0` everything, exactly.
#[inline]
pub fn dielectric(cos_i: f32, eta: f32) -> DielectricFresnel {
    let (eta_it, eta_ti) = if cos_i >= 0.0 {
        (eta, 1.0 / eta)
    } else {
        (1.0 / eta, eta)
    };
    let cos_t_squared = 1.0 - (1.0 - cos_i * cos_i) * (eta_ti * eta_ti);
    let cos_i_abs = cos_i.abs();
    let cos_t_abs = cos_t_squared.max(0.0).sqrt();
    let reflectance = if eta == 1.0 {
        0.0
    } else if cos_i_abs == 0.0 || cos_t_squared <= 0.0 {
        1.0
    } else {
        let a_s = (cos_i_abs - eta_it * cos_t_abs) / (cos_i_abs + eta_it * cos_t_abs);
        let a_p = (eta_it * cos_i_abs - cos_t_abs) / (eta_it * cos_i_abs + cos_t_abs);
        0.5 * (a_s * a_s + a_p * a_p)
    };
    DielectricFresnel {
        reflectance,
        cos_t: if cos_i >= 0.0 { -cos_t_abs } else { cos_t_abs },
        eta_it,
        eta_ti,
    }
}

/// The unpolarised Fresnel reflectance of a conductor of complex relative
/// index `eta + i k` (per channel) at `cos_i > 0` (Moeller, *Optics*, 1988;
/// Mitsuba's `fresnel_conductor`): with `s² = 1 − cos²i`,
/// `t = η² − k² − s²`, `A = √(t² + 4η²k²)`, `a = √((A + t)/2)`,
/// `rs = (A + cos²i − 2a cos i)/(A + cos²i + 2a cos i)`,
/// `rp = rs (A cos²i + s⁴ − 2a cos i s²)/(A cos²i + s⁴ + 2a cos i s²)`,
/// `F = (rs + rp)/2`. `η = 0, k = 1` is a perfect mirror (F = 1).
#[inline]
pub fn conductor(cos_i: f32, eta: Rgb, k: Rgb) -> Rgb {
    let c2 = cos_i * cos_i;
    let s2 = 1.0 - c2;
    let s4 = s2 * s2;
    let t = eta * eta - k * k - Rgb::splat(s2);
    let a2b2 = (t * t + 4.0 * eta * eta * k * k).max(Rgb::ZERO);
    let a2b2 = Rgb::new(a2b2.x.sqrt(), a2b2.y.sqrt(), a2b2.z.sqrt());
    let a = (0.5 * (a2b2 + t)).max(Rgb::ZERO);
    let a = Rgb::new(a.x.sqrt(), a.y.sqrt(), a.z.sqrt());
    let term1 = a2b2 + Rgb::splat(c2);
    let term2 = 2.0 * cos_i * a;
    let rs = (term1 - term2) / (term1 + term2);
    let term3 = a2b2 * c2 + Rgb::splat(s4);
    let term4 = term2 * s2;
    let rp = rs * (term3 - term4) / (term3 + term4);
    0.5 * (rs + rp)
}

/// The mean Fresnel reflectance over a cosine-weighted hemisphere of an
/// interface of relative index `eta`, `2 ∫ F(μ) μ dμ`, by Mitsuba's fits
/// (`fresnel_diffuse_reflectance`): Egan & Hilgeman (1973) for `η < 1`,
/// `0.0636/η + η(0.7099 − 1.4399η) + 0.6681`, and d'Eon & Irving (2011)
/// otherwise, a quintic in `1/η`; both within 0.1–0.6 % for usual indices.
pub fn diffuse_reflectance(eta: f32) -> f32 {
    let inv = 1.0 / eta;
    if eta < 1.0 {
        0.0636 * inv + eta * (eta * -1.4399 + 0.7099) + 0.6681
    } else {
        let c = [0.919_317, -3.4793, 6.753_35, -7.809_89, 4.985_54, -1.368_81];
        c.iter().rev().fold(0.0, |acc, &ci| acc * inv + ci)
    }
}

/// The mirror direction of `w` about the normal.
#[inline]
pub fn reflect(w: Vec3) -> Vec3 {
    Vec3::new(-w.x, -w.y, w.z)
}

/// The mirror direction of `w` about the unit vector `m`: `2 (w·m) m − w`.
#[inline]
pub fn reflect_about(w: Vec3, m: Vec3) -> Vec3 {
    m * (2.0 * w.dot(m)) - w
}

/// The refraction of `w` through the microsurface `m` with the refracted
/// cosine `cos_t` and `eta_ti` of [`dielectric`] at `w · m`:
/// `m (w·m ηti + cos t) − w ηti` (Walter et al. 2007, eq. 40).
#[inline]
pub fn refract(w: Vec3, m: Vec3, cos_t: f32, eta_ti: f32) -> Vec3 {
    m * (w.dot(m) * eta_ti + cos_t) - w * eta_ti
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Normal incidence is ((η − 1)/(η + 1))² from either side; grazing
    /// reflects everything; index-matched nothing; beyond the critical angle
    /// everything (with cos t = 0).
    #[test]
    fn dielectric_special_cases() {
        let eta = 1.5f32;
        let normal = ((eta - 1.0) / (eta + 1.0)).powi(2);
        for cos in [1.0, -1.0] {
            let f = dielectric(cos, eta);
            assert!((f.reflectance - normal).abs() < 1e-7, "{f:?}");
            assert_eq!(f.cos_t, -cos);
        }
        assert_eq!(dielectric(0.0, eta).reflectance, 1.0);
        assert_eq!(dielectric(0.3, 1.0).reflectance, 0.0);
        // From inside, sin θ = 0.8 > 1/1.5: total internal reflection.
        let tir = dielectric(-0.6, eta);
        assert_eq!((tir.reflectance, tir.cos_t), (1.0, 0.0));
        // Snell: η sin t = sin i.
        let f = dielectric(0.6, eta);
        let sin_t = (1.0 - f.cos_t * f.cos_t).sqrt();
        assert!((eta * sin_t - 0.8).abs() < 1e-6);
    }

    /// Refraction obeys Snell's law and reverses itself; the conductor of
    /// zero extinction is the dielectric; η = 0, k = 1 is a mirror.
    #[test]
    fn refraction_and_conductor_agree_with_the_dielectric() {
        let eta = 1.33f32;
        let w = Vec3::new(0.6, 0.0, 0.8);
        let f = dielectric(w.z, eta);
        let t = refract(w, Vec3::Z, f.cos_t, f.eta_ti);
        assert!((t.length() - 1.0).abs() < 1e-6 && t.z < 0.0);
        assert!((t.x * eta + w.x).abs() < 1e-6, "{t}");
        let back = dielectric(t.z, eta);
        let w2 = refract(t, Vec3::Z, back.cos_t, back.eta_ti);
        assert!((w2 - w).length() < 1e-6);
        for cos in [0.1f32, 0.5, 0.9, 1.0] {
            let c = conductor(cos, Rgb::splat(eta), Rgb::ZERO);
            let d = dielectric(cos, eta).reflectance;
            assert!(
                (c - Rgb::splat(d)).abs().max_element() < 1e-6,
                "{cos}: {c} {d}"
            );
            assert_eq!(conductor(cos, Rgb::ZERO, Rgb::ONE), Rgb::ONE);
        }
        assert_eq!(reflect_about(w, Vec3::Z), reflect(w));
    }

    /// The fits against `2 ∫ F(μ) μ dμ` by quadrature: within 0.6 % for
    /// η in [1.2, 2] and 1/η.
    #[test]
    fn diffuse_reflectance_fits_the_integral() {
        for eta in [1.2f32, 1.5, 2.0, 1.0 / 1.2, 1.0 / 1.5] {
            let n = 20_000;
            let integral: f64 = (0..n)
                .map(|i| {
                    let mu = (i as f64 + 0.5) / n as f64;
                    2.0 * f64::from(dielectric(mu as f32, eta).reflectance) * mu / n as f64
                })
                .sum();
            let fit = f64::from(diffuse_reflectance(eta));
            assert!(
                (fit - integral).abs() <= 6e-3 * integral,
                "η {eta}: fit {fit}, integral {integral}"
            );
        }
    }
}
