//! Spectra in scene files converted to linear sRGB exactly as Mitsuba 3's RGB
//! variants convert them (`spectrum_list_to_srgb`, `Properties::get_texture`):
//! a piecewise-linear spectrum integrated against the CIE 1931 2° observer at
//! 1000 wavelengths over 360–830 nm — reflectances under the D65 illuminant,
//! emitted spectra as they are — then through the XYZ → sRGB matrix; a uniform
//! emitted spectrum becomes `v · M · (1, 1, 1)` (its colour in spectral mode),
//! a uniform reflectance stays grey. Everything is computed in f64, with the
//! tables and the matrix in f32 as Mitsuba stores them.

use glam::{DVec3, Vec3};

/// Samples of the CIE tables, 5 nm apart.
const SAMPLES: usize = 95;
/// The range the tables and the integration cover, in nm.
const LAMBDA_MIN: f64 = 360.0;
const LAMBDA_MAX: f64 = 830.0;
/// Wavelengths of the integration.
const STEPS: usize = 1000;
/// The ȳ normalisation: a unit spectrum integrates to luminance 1.
const Y_NORMALISATION: f64 = 1.0 / 106.750_259_399_414_06;
/// The D65 normalisation: D65 integrates to luminance 1.
const D65_NORMALISATION: f64 = 1.0 / 98.997_417_518_762_55;

/// CIE XYZ → linear sRGB (Rec. 709 primaries, D65 white), rows, as the f32
/// constants Mitsuba uses.
const XYZ_TO_SRGB: [[f32; 3]; 3] = [
    [3.240479, -1.53715, -0.498535],
    [-0.969256, 1.875991, 0.041556],
    [0.055648, -0.204043, 1.057311],
];

/// Planck's law in SI units (CODATA 2014, Mitsuba's constants).
const SPEED_OF_LIGHT: f64 = 2.997_924_58e8;
const PLANCK: f64 = 6.626_070_04e-34;
const BOLTZMANN: f64 = 1.380_648_52e-23;

/// The CIE 1931 2° colour-matching functions x̄, ȳ, z̄ at 5 nm from 360 to
/// 830 nm (CIE 015:2018), in single precision as Mitsuba 3 stores them.
const CIE_1931: [[f32; SAMPLES]; 3] = [
    [
        0.0001299,
        0.0002321,
        0.0004149,
        0.0007416,
        0.001368,
        0.002236,
        0.004243,
        0.00765,
        0.01431,
        0.02319,
        0.04351,
        0.07763,
        0.13438,
        0.21477,
        0.2839,
        0.3285,
        0.34828,
        0.34806,
        0.3362,
        0.3187,
        0.2908,
        0.2511,
        0.19536,
        0.1421,
        0.09564,
        0.05795001,
        0.03201,
        0.0147,
        0.0049,
        0.0024,
        0.0093,
        0.0291,
        0.06327,
        0.1096,
        0.1655,
        0.2257499,
        0.2904,
        0.3597,
        0.4334499,
        0.5120501,
        0.5945,
        0.6784,
        0.7621,
        0.8425,
        0.9163,
        0.9786,
        1.0263,
        1.0567,
        1.0622,
        1.0456,
        1.0026,
        0.9384,
        0.8544499,
        0.7514,
        0.6424,
        0.5419,
        0.4479,
        0.3608,
        0.2835,
        0.2187,
        0.1649,
        0.1212,
        0.0874,
        0.0636,
        0.04677,
        0.0329,
        0.0227,
        0.01584,
        0.01135916,
        0.008110916,
        0.005790346,
        0.004109457,
        0.002899327,
        0.00204919,
        0.001439971,
        0.0009999493,
        0.0006900786,
        0.0004760213,
        0.0003323011,
        0.0002348261,
        0.0001661505,
        0.000117413,
        0.00008307527,
        0.00005870652,
        0.00004150994,
        0.00002935326,
        0.00002067383,
        0.00001455977,
        0.00001025398,
        0.000007221456,
        0.000005085868,
        0.000003581652,
        0.000002522525,
        0.000001776509,
        0.000001251141,
    ],
    [
        0.000003917,
        0.000006965,
        0.00001239,
        0.00002202,
        0.000039,
        0.000064,
        0.00012,
        0.000217,
        0.000396,
        0.00064,
        0.00121,
        0.00218,
        0.004,
        0.0073,
        0.0116,
        0.01684,
        0.023,
        0.0298,
        0.038,
        0.048,
        0.06,
        0.0739,
        0.09098,
        0.1126,
        0.13902,
        0.1693,
        0.20802,
        0.2586,
        0.323,
        0.4073,
        0.503,
        0.6082,
        0.71,
        0.7932,
        0.862,
        0.9148501,
        0.954,
        0.9803,
        0.9949501,
        1.0,
        0.995,
        0.9786,
        0.952,
        0.9154,
        0.87,
        0.8163,
        0.757,
        0.6949,
        0.631,
        0.5668,
        0.503,
        0.4412,
        0.381,
        0.321,
        0.265,
        0.217,
        0.175,
        0.1382,
        0.107,
        0.0816,
        0.061,
        0.04458,
        0.032,
        0.0232,
        0.017,
        0.01192,
        0.00821,
        0.005723,
        0.004102,
        0.002929,
        0.002091,
        0.001484,
        0.001047,
        0.00074,
        0.00052,
        0.0003611,
        0.0002492,
        0.0001719,
        0.00012,
        0.0000848,
        0.00006,
        0.0000424,
        0.00003,
        0.0000212,
        0.00001499,
        0.0000106,
        0.0000074657,
        0.0000052578,
        0.0000037029,
        0.0000026078,
        0.0000018366,
        0.0000012934,
        0.00000091093,
        0.00000064153,
        0.00000045181,
    ],
    [
        0.0006061,
        0.001086,
        0.001946,
        0.003486,
        0.006450001,
        0.01054999,
        0.02005001,
        0.03621,
        0.06785001,
        0.1102,
        0.2074,
        0.3713,
        0.6456,
        1.0390501,
        1.3856,
        1.62296,
        1.74706,
        1.7826,
        1.77211,
        1.7441,
        1.6692,
        1.5281,
        1.28764,
        1.0419,
        0.8129501,
        0.6162,
        0.46518,
        0.3533,
        0.272,
        0.2123,
        0.1582,
        0.1117,
        0.07824999,
        0.05725001,
        0.04216,
        0.02984,
        0.0203,
        0.0134,
        0.008749999,
        0.005749999,
        0.0039,
        0.002749999,
        0.0021,
        0.0018,
        0.001650001,
        0.0014,
        0.0011,
        0.001,
        0.0008,
        0.0006,
        0.00034,
        0.00024,
        0.00019,
        0.0001,
        0.00004999999,
        0.00003,
        0.00002,
        0.00001,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
];

/// The CIE standard illuminant D65 at 5 nm from 360 to 830 nm, relative
/// spectral power (100 at 560 nm).
const D65: [f32; SAMPLES] = [
    46.6383, 49.3637, 52.0891, 51.0323, 49.9755, 52.3118, 54.6482, 68.7015, 82.7549, 87.1204,
    91.486, 92.4589, 93.4318, 90.057, 86.6823, 95.7736, 104.865, 110.936, 117.008, 117.41, 117.812,
    116.336, 114.861, 115.392, 115.923, 112.367, 108.811, 109.082, 109.354, 108.578, 107.802,
    106.296, 104.79, 106.239, 107.689, 106.047, 104.405, 104.225, 104.046, 102.023, 100.0, 98.1671,
    96.3342, 96.0611, 95.788, 92.2368, 88.6856, 89.3459, 90.0062, 89.8026, 89.5991, 88.6489,
    87.6987, 85.4936, 83.2886, 83.4939, 83.6992, 81.863, 80.0268, 80.1207, 80.2146, 81.2462,
    82.2778, 80.281, 78.2842, 74.0027, 69.7213, 70.6652, 71.6091, 72.979, 74.349, 67.9765, 61.604,
    65.7448, 69.8856, 72.4863, 75.087, 69.3398, 63.5927, 55.0054, 46.4182, 56.6118, 66.8054,
    65.0941, 63.3828, 63.8434, 64.304, 61.8779, 59.4519, 55.7054, 51.959, 54.6998, 57.4406,
    58.8765, 60.3125,
];

/// A spectrum as a scene file gives it.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Spectrum {
    /// The same value at every wavelength (`<spectrum value="v">`).
    Uniform(f64),
    /// Values at strictly increasing wavelengths in nm, linear in between and
    /// zero outside (`value="λ:v, …"` or a `.spd` file).
    Sampled(Vec<(f64, f64)>),
    /// A black body of `temperature` kelvin, times `scale`, in W·m⁻²·sr⁻¹·nm⁻¹.
    Blackbody {
        /// Kelvin.
        temperature: f64,
        /// Factor on Planck's law.
        scale: f64,
    },
}

/// What a colour is used as, which decides how a spectrum becomes RGB.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Intent {
    /// A reflectance: under D65, clamped to [0, 1]; a uniform value stays grey.
    Reflectance,
    /// Emitted radiance or intensity: as it is, clamped at 0.
    Emission,
}

impl Spectrum {
    /// The spectrum's linear sRGB colour for `intent`, and whether it had to
    /// be clamped into gamut (Mitsuba warns then). `None` for a black body
    /// asked for as a reflectance.
    pub(super) fn to_rgb(&self, intent: Intent) -> Option<(Vec3, bool)> {
        let (rgb, bounded) = match (self, intent) {
            (&Self::Uniform(v), Intent::Reflectance) => {
                return Some((Vec3::splat(v as f32), false));
            }
            (&Self::Uniform(v), Intent::Emission) => (xyz_to_srgb(DVec3::ONE) * v, false),
            (Self::Sampled(points), _) => {
                let d65 = intent == Intent::Reflectance;
                (integrate(|w| interpolate(points, w), d65), d65)
            }
            (&Self::Blackbody { temperature, scale }, Intent::Emission) => (
                integrate(|w| Some(scale * planck(w, temperature)), false),
                false,
            ),
            (Self::Blackbody { .. }, Intent::Reflectance) => return None,
        };
        let clamped = if bounded {
            rgb.clamp(DVec3::ZERO, DVec3::ONE)
        } else {
            rgb.max(DVec3::ZERO)
        };
        Some((clamped.as_vec3(), clamped != rgb))
    }
}

/// Σ over Mitsuba's 1000 wavelengths of `spectrum(w)` · x̄ȳz̄(w) (· D65(w)),
/// normalised, in sRGB; wavelengths where `spectrum` is `None` add nothing.
fn integrate(spectrum: impl Fn(f64) -> Option<f64>, d65: bool) -> DVec3 {
    let mut xyz = DVec3::ZERO;
    for i in 0..STEPS {
        let w = LAMBDA_MIN + (i as f64 / (STEPS - 1) as f64) * (LAMBDA_MAX - LAMBDA_MIN);
        let Some(v) = spectrum(w) else { continue };
        let illuminant = if d65 {
            table(&D65, w) * D65_NORMALISATION
        } else {
            1.0
        };
        let observer = DVec3::new(
            table(&CIE_1931[0], w),
            table(&CIE_1931[1], w),
            table(&CIE_1931[2], w),
        );
        xyz += observer * v * illuminant;
    }
    xyz *= (LAMBDA_MAX - LAMBDA_MIN) * Y_NORMALISATION / STEPS as f64;
    xyz_to_srgb(xyz)
}

/// The linear interpolant of `points` at `w`; `None` outside their range.
fn interpolate(points: &[(f64, f64)], w: f64) -> Option<f64> {
    let (first, last) = (points.first()?, points.last()?);
    if w < first.0 || w > last.0 || points.len() < 2 {
        return None;
    }
    // The last interval starting at or before w (Mitsuba's find_interval).
    let k = points[1..points.len() - 1].partition_point(|p| p.0 <= w);
    let ((w0, v0), (w1, v1)) = (points[k], points[k + 1]);
    Some(((w - w1) * v0 + (w0 - w) * v1) / (w0 - w1))
}

/// A CIE table at `w` nm, linear between its samples, as Mitsuba evaluates it.
fn table(values: &[f32; SAMPLES], w: f64) -> f64 {
    if !(LAMBDA_MIN..=LAMBDA_MAX).contains(&w) {
        return 0.0;
    }
    let t = (w - LAMBDA_MIN) * ((SAMPLES - 1) as f64 / (LAMBDA_MAX - LAMBDA_MIN));
    let i0 = (t as usize).min(SAMPLES - 2);
    let w1 = t - i0 as f64;
    (1.0 - w1).mul_add(f64::from(values[i0]), w1 * f64::from(values[i0 + 1]))
}

/// `XYZ_TO_SRGB · xyz`.
fn xyz_to_srgb(xyz: DVec3) -> DVec3 {
    let row = |r: [f32; 3]| DVec3::new(r[0].into(), r[1].into(), r[2].into()).dot(xyz);
    DVec3::new(
        row(XYZ_TO_SRGB[0]),
        row(XYZ_TO_SRGB[1]),
        row(XYZ_TO_SRGB[2]),
    )
}

/// Planck's spectral radiance at `w` nm and `temperature` K, per nm:
/// 2hc² / (λ⁵ (exp(hc / λkT) − 1)) · 10⁻⁹.
fn planck(w: f64, temperature: f64) -> f64 {
    let lambda = w * 1e-9;
    let c = SPEED_OF_LIGHT;
    2.0 * PLANCK * c * c
        / (lambda.powi(5) * ((PLANCK * c / (lambda * BOLTZMANN * temperature)).exp() - 1.0))
        * 1e-9
}

/// sRGB-encoded components (0–1) decoded to linear with the exact sRGB curve.
pub(super) fn srgb_to_linear(encoded: Vec3) -> Vec3 {
    let decode = |v: f32| {
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    Vec3::new(decode(encoded.x), decode(encoded.y), decode(encoded.z))
}

/// The points of a `.spd` file: a wavelength and a value per line
/// (further columns ignored), `#` comments and blank lines skipped; the
/// error names the line.
pub(super) fn parse_spd(text: &str) -> Result<Vec<(f64, f64)>, (u32, String)> {
    let mut points = Vec::new();
    for (number, line) in (1u32..).zip(text.lines()) {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut words = line.split_whitespace().map(str::parse::<f64>);
        match (words.next(), words.next()) {
            (Some(Ok(w)), Some(Ok(v))) if w.is_finite() && v.is_finite() => points.push((w, v)),
            _ => {
                return Err((
                    number,
                    format!("expected \"wavelength value\", found \"{line}\""),
                ));
            }
        }
    }
    Ok(points)
}

/// Checks that `points` has at least two strictly increasing wavelengths.
pub(super) fn check_points(points: &[(f64, f64)]) -> Result<(), String> {
    if points.len() < 2 {
        return Err("a sampled spectrum needs at least two wavelengths".into());
    }
    match points.windows(2).find(|p| p[1].0 <= p[0].0) {
        Some(p) => Err(format!(
            "wavelengths must increase: {} after {}",
            p[1].0, p[0].0
        )),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: [f32; 3], tolerance: f32) -> bool {
        (a - Vec3::from(b)).abs().max_element() <= tolerance
    }

    /// The test vectors Mitsuba 3.9.1's RGB variants give (read off the
    /// official build, /work/notes/mitsuba-conventions.md §1.6).
    #[test]
    fn matches_mitsuba() {
        let flat = Spectrum::Sampled(vec![(400.0, 0.5), (700.0, 0.5)]);
        let (rgb, clamped) = flat.to_rgb(Intent::Reflectance).unwrap();
        assert!(close(rgb, [0.497671, 0.499878, 0.497455], 2e-6), "{rgb}");
        assert!(!clamped);
        let white = Spectrum::Sampled(vec![(360.0, 1.0), (830.0, 1.0)]);
        let (rgb, _) = white.to_rgb(Intent::Emission).unwrap();
        assert!(close(rgb, [1.20488, 0.948228, 0.909267], 5e-6), "{rgb}");
        let (rgb, _) = Spectrum::Uniform(1.0).to_rgb(Intent::Emission).unwrap();
        assert!(close(rgb, [1.20479, 0.948291, 0.908916], 5e-6), "{rgb}");
        let (rgb, _) = Spectrum::Uniform(0.3).to_rgb(Intent::Reflectance).unwrap();
        assert_eq!(rgb, Vec3::splat(0.3));
    }

    #[test]
    fn out_of_gamut_reflectances_are_clamped() {
        // A narrow band at 450 nm: negative red and green in sRGB.
        let band = Spectrum::Sampled(vec![(445.0, 0.0), (450.0, 1.0), (455.0, 0.0)]);
        let (rgb, clamped) = band.to_rgb(Intent::Reflectance).unwrap();
        assert!(
            clamped && rgb.min_element() >= 0.0 && rgb.max_element() <= 1.0,
            "{rgb}"
        );
    }

    #[test]
    fn blackbody_is_the_planck_spectrum() {
        let hot = Spectrum::Blackbody {
            temperature: 6500.0,
            scale: 1.0,
        };
        let (rgb, _) = hot.to_rgb(Intent::Emission).unwrap();
        // Tabulated densely, the same spectrum gives the same colour.
        let points = (0..=4700).map(|i| {
            let w = 360.0 + f64::from(i) * 0.1;
            (w, planck(w, 6500.0))
        });
        let (sampled, _) = Spectrum::Sampled(points.collect())
            .to_rgb(Intent::Emission)
            .unwrap();
        assert!(
            (rgb - sampled).abs().max_element() <= 1e-4 * rgb.max_element(),
            "{rgb} {sampled}"
        );
        // 6500 K is nearly white in sRGB (D65 is 6504 K).
        assert!(rgb.min_element() / rgb.max_element() > 0.9, "{rgb}");
        assert!(hot.to_rgb(Intent::Reflectance).is_none());
    }

    #[test]
    fn spd_files() {
        assert_eq!(
            parse_spd("# eta\n400 1.5 x\n\n700 1.4\n"),
            Ok(vec![(400.0, 1.5), (700.0, 1.4)])
        );
        assert_eq!(parse_spd("400 a").unwrap_err().0, 1);
        assert!(check_points(&[(400.0, 1.0), (400.0, 2.0)]).is_err());
        assert!(check_points(&[(400.0, 1.0)]).is_err());
    }
}
