//! Proofs of the materials (DESIGN.md §1.4, §6.2): `Material::sample` draws
//! the density `Material::pdf` claims (Pearson χ²), the pdf integrates as it
//! must, the sample weight is `f |cos θi| / pdf`, the BSDF is reciprocal,
//! black on the back of a one-sided surface and mirrored on a two-sided one,
//! the Monte Carlo estimate of the directional albedo agrees with
//! quadrature, and the energy budgets hold (white furnaces): a rough mirror
//! reflects at most all and matches Mitsuba's tabulated albedos, a smooth
//! dielectric reflects and transmits exactly all, a rough one at most all,
//! a plastic at most all.
//!
//! Everything is table-driven over [`models`] × their outgoing directions,
//! seen from the front (`wo.z > 0`) and from the back: mirrored for
//! two-sided reflectors, the inside for dielectrics (which see both sides
//! themselves and scatter over the whole sphere).
//!
//! # Sub-probability densities
//!
//! Half-vector sampling reflects `wo` about a normal and may land below the
//! horizon, where a reflector is zero: `sample` then returns `None`; and a
//! model with a delta lobe (plastic) returns that lobe's samples without a
//! density. Either way `pdf` integrates to `P < 1` over the sphere. The χ²
//! test needs a probability density, so each draw is completed to one:
//!
//! - a continuous sample is its direction `wi` with density `pdf(wo, wi)`;
//! - any other draw (a failure, a delta sample) is replaced by a direction
//!   drawn from random numbers of its own: for a reflector uniformly on the
//!   hemisphere *opposite* `wo`, where `pdf` is zero, density
//!   `(1 − P) / 2π` there; for a transmitter uniformly on the sphere,
//!   density `(1 − P) / 4π` everywhere, added to `pdf`. `P = ∫ pdf` by
//!   deterministic quadrature.
//!
//! The completed density integrates to 1 by construction, so the χ² test
//! compares the shape of the samples and the failure rate at once, and the
//! harness's normalisation check becomes a check that its adaptive
//! quadrature and ours agree on `P`. The failure rate is also tested on its
//! own: the number of non-continuous draws among `N` must be within 4
//! binomial standard errors (plus one count, for the lattice) of
//! `N (1 − P)`. Whether `P` itself is right is pinned by closed forms where
//! they exist (Blinn-Phong at normal incidence).
//!
//! # Significance and power
//!
//! All seeds are fixed. The χ² tests of this file share a family level of
//! [`FAMILY_ALPHA`] by Šidák's correction; each front-side test and each
//! dielectric's inside test draws [`FRONT_SAMPLES`] samples, enough to see a
//! relative RMS density error of 1 % with probability 0.9 on its 256 cells
//! (`sampling::gof::detectable_density_error`); the binomial and Monte Carlo
//! checks use 4 standard errors each. Sharp lobes (Blinn-Phong m ≥ 100,
//! microfacets α ≤ 0.1) are binned on a cap of 0.5 rad around the mirror
//! direction.
//!
//! # The energy of the normalised Blinn-Phong lobe
//!
//! `ks N(m) cos^m θh` is normalised exactly at normal incidence,
//! `N(m) = (m + 2)(m + 4) / (8π (m + 2^(−m/2)))` (Sloan & Hoffman's
//! integral): its directional albedo there is `ks`, and it falls off with
//! `θo` (about `ks cos²θo` for a sharp lobe), so `kd + ks ≤ 1` keeps the
//! albedo ≤ 1; [`energy_albedo_is_kd_for_diffuse_and_bounded_for_phong`]
//! checks both.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::sync::OnceLock;

use render::bsdf::microfacet::{Distribution, Roughness};
use render::bsdf::{
    Bsdf, BsdfSample, Conductor, Dielectric, Diffuse, Material, Phong, Plastic, RoughConductor,
    RoughDielectric, RoughPlastic, Scattered, Sides, ThinDielectric, fresnel, ior,
};
use render::scene::Rgb;
use render::texture::Texture;
use sampling::gof::{
    ChiSquareConfig, ChiSquareOutcome, SphereGrid, chi_square_sphere, sidak_alpha,
};
use sampling::pdf::Density;
use sampling::{SampleStream, Vec2, Vec3};

/// The texture coordinates every evaluation is at (the materials are constant).
const UV: Vec2 = Vec2::ZERO;

/// Family-wise significance of all χ² tests of this file.
const FAMILY_ALPHA: f64 = 0.01;

/// Samples of each mirrored back-side χ² test (and of those Monte Carlo
/// estimates): a two-sided reflector's back draws the front's directions
/// mirrored, bit for bit
/// ([`one_sided_is_black_from_the_back_and_two_sided_mirrors`]), so their
/// χ² tests the mirroring, not the lobes.
const SAMPLES: u32 = 400_000;

/// Samples of every other χ² test: with the 256 cells of its grid, it sees a
/// relative RMS density error of [`DETECTABLE_ERROR`] with probability 0.9.
const FRONT_SAMPLES: u32 = 1_450_000;

/// The density error every such χ² test sees.
const DETECTABLE_ERROR: f64 = 0.01;

/// A model under test: a label, the BSDF, the polar angles it is seen from,
/// whether its lobe is sharp, and whether its back is tested (mirrored for
/// a reflector; for a transmitter the inside is always tested).
struct Model {
    label: String,
    bsdf: Bsdf,
    degrees: &'static [f64],
    sharp: bool,
    back: bool,
}

/// Polar angles of the outgoing directions of the lecture's models.
const LECTURE_DEGREES: &[f64] = &[0.0, 45.0, 80.0];

/// Polar angles of the microfacet models' outgoing directions, grazing 88°
/// included.
const MICROFACET_DEGREES: &[f64] = &[0.0, 45.0, 75.0, 88.0];

fn constant(c: Vec3) -> Texture<Rgb> {
    Texture::Constant(c)
}

fn roughness(distribution: Distribution, alpha_u: f32, alpha_v: f32) -> Roughness {
    Roughness {
        distribution,
        alpha_u: Texture::Constant(alpha_u),
        alpha_v: Texture::Constant(alpha_v),
        sample_visible: true,
    }
}

fn rough_conductor(roughness: Roughness) -> Bsdf {
    let (eta, k) = ior::conductor("Au").unwrap();
    Bsdf::RoughConductor(RoughConductor {
        roughness,
        eta: constant(eta),
        k: constant(k),
        specular_reflectance: constant(Vec3::new(1.0, 0.9, 0.8)),
    })
}

fn rough_dielectric(roughness: Roughness, eta: f32) -> Bsdf {
    Bsdf::RoughDielectric(RoughDielectric {
        roughness,
        eta,
        specular_reflectance: constant(Vec3::new(1.0, 0.8, 0.9)),
        specular_transmittance: constant(Vec3::new(0.9, 1.0, 0.7)),
    })
}

/// The models under test, built once per test binary: diffuse, Blinn-Phong
/// of exponents 1, 20, 200 and specular-only, rough conductors (GGX and
/// Beckmann, isotropic from sharp to rough, anisotropic, normals sampled
/// without visibility), rough dielectrics (both distributions, anisotropic,
/// an index below 1), plastic and rough plastics.
fn models() -> &'static [Model] {
    static MODELS: OnceLock<Vec<Model>> = OnceLock::new();
    MODELS.get_or_init(|| {
        let lecture = |label: &str, bsdf: Bsdf, sharp: bool| Model {
            label: label.into(),
            bsdf,
            degrees: LECTURE_DEGREES,
            sharp,
            back: true,
        };
        let phong = |kd: Vec3, ks: Vec3, m: f32| Bsdf::Phong(Phong::new(kd, ks, m));
        let microfacet = |label: String, bsdf: Bsdf, sharp: bool| Model {
            label,
            bsdf,
            degrees: MICROFACET_DEGREES,
            sharp,
            back: false,
        };
        let (ggx, beckmann) = (Distribution::Ggx, Distribution::Beckmann);
        let mut all = vec![
            lecture(
                "diffuse",
                Bsdf::Diffuse(Diffuse::new(Vec3::new(0.8, 0.5, 0.2))),
                false,
            ),
            lecture(
                "phong m=1",
                phong(Vec3::new(0.4, 0.3, 0.2), Vec3::new(0.5, 0.4, 0.6), 1.0),
                false,
            ),
            lecture(
                "phong m=20",
                phong(Vec3::new(0.3, 0.5, 0.1), Vec3::new(0.6, 0.4, 0.8), 20.0),
                false,
            ),
            lecture(
                "phong m=200",
                phong(Vec3::new(0.2, 0.1, 0.3), Vec3::new(0.7, 0.9, 0.6), 200.0),
                true,
            ),
            lecture(
                "specular m=1",
                phong(Vec3::ZERO, Vec3::new(0.9, 0.9, 0.9), 1.0),
                false,
            ),
            lecture(
                "specular m=20",
                phong(Vec3::ZERO, Vec3::new(1.0, 0.8, 0.5), 20.0),
                false,
            ),
            lecture(
                "specular m=200",
                phong(Vec3::ZERO, Vec3::new(0.6, 0.7, 0.8), 200.0),
                true,
            ),
        ];
        for (d, au, av) in [
            (ggx, 0.05, 0.05),
            (ggx, 0.3, 0.3),
            (ggx, 0.9, 0.9),
            (ggx, 0.1, 0.5),
            (beckmann, 0.05, 0.05),
            (beckmann, 0.3, 0.3),
            (beckmann, 0.9, 0.9),
            (beckmann, 0.5, 0.15),
        ] {
            all.push(microfacet(
                format!("roughconductor {} α={au}×{av}", d.name()),
                rough_conductor(roughness(d, au, av)),
                au <= 0.1,
            ));
        }
        let all_normals = Roughness {
            sample_visible: false,
            ..roughness(beckmann, 0.3, 0.3)
        };
        all.push(microfacet(
            "roughconductor beckmann α=0.3, all normals".into(),
            rough_conductor(all_normals),
            false,
        ));
        for (d, au, av, eta) in [
            (ggx, 0.3, 0.3, 1.5),
            (beckmann, 0.3, 0.3, 1.5),
            (ggx, 0.2, 0.6, 1.33),
            (beckmann, 0.6, 0.6, 1.0 / 1.5),
        ] {
            all.push(microfacet(
                format!("roughdielectric {} α={au}×{av} η={eta:.3}", d.name()),
                rough_dielectric(roughness(d, au, av), eta),
                false,
            ));
        }
        all.push(microfacet(
            "plastic η=1.5".into(),
            Bsdf::Plastic(Plastic::new(
                1.5,
                constant(Vec3::new(0.6, 0.3, 0.2)),
                None,
                false,
            )),
            false,
        ));
        for (d, alpha, nonlinear) in [(ggx, 0.2, false), (beckmann, 0.4, true)] {
            all.push(microfacet(
                format!("roughplastic {} α={alpha}", d.name()),
                Bsdf::RoughPlastic(RoughPlastic::new(
                    d,
                    alpha,
                    1.5,
                    constant(Vec3::new(0.3, 0.6, 0.5)),
                    Some(constant(Vec3::splat(0.8))),
                    nonlinear,
                )),
                false,
            ));
        }
        all
    })
}

/// The direction of polar angle `theta_deg` and azimuth `phi` around `+z`.
fn direction(theta_deg: f64, phi: f64) -> Vec3 {
    let (st, ct) = theta_deg.to_radians().sin_cos();
    Vec3::new((st * phi.cos()) as f32, (st * phi.sin()) as f32, ct as f32)
}

/// `w` reflected through the surface (z → −z).
fn flip(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

/// The mirror direction of `wo` about the normal.
fn mirror(wo: Vec3) -> Vec3 {
    Vec3::new(-wo.x, -wo.y, wo.z)
}

fn transmits(model: &Bsdf) -> bool {
    model.flags().has_transmission()
}

/// The material of `model`: one-sided (a transmitter's own sides), or
/// two-sided.
fn material(model: &Bsdf, two_sided: bool) -> Material {
    if two_sided {
        Material::new(model.clone(), Sides::Both)
    } else {
        Material::one_sided(model.clone())
    }
}

fn mean(c: Rgb) -> f64 {
    f64::from(c.x + c.y + c.z) / 3.0
}

fn rgb64(c: Rgb) -> [f64; 3] {
    [c.x, c.y, c.z].map(f64::from)
}

/// The exponent of a Phong model.
fn exponent(model: &Bsdf) -> Option<f64> {
    match model {
        Bsdf::Phong(phong) => Some(f64::from(phong.exponent())),
        _ => None,
    }
}

/// `(kd, ks)` of the lecture's models (`ks = 0` for diffuse).
fn lobes(model: &Bsdf) -> Option<(Rgb, Rgb)> {
    let constant = |t: &Texture<Rgb>| t.constant().expect("constant textures");
    match model {
        Bsdf::Diffuse(diffuse) => Some((constant(&diffuse.reflectance), Vec3::ZERO)),
        Bsdf::Phong(phong) => Some((constant(&phong.diffuse), constant(&phong.specular))),
        _ => None,
    }
}

// ---------------------------------------------------------------------------
// Quadrature

/// 5-point Gauss–Legendre nodes and weights on [−1, 1].
const GL5: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// Panels in φ (1° each).
const PHI_PANELS: usize = 360;

/// Composite 5-point Gauss–Legendre nodes and weights over `[a, b]` in
/// `panels` equal panels.
fn panel_nodes(a: f64, b: f64, panels: usize) -> Vec<(f64, f64)> {
    let h = (b - a) / panels as f64;
    (0..panels)
        .flat_map(|i| GL5.map(|(x, w)| (a + h * (i as f64 + 0.5 + 0.5 * x), 0.5 * h * w)))
        .collect()
}

/// Where a hemisphere's quadrature is refined: panels of 0.02° in φ over
/// the 10° around an azimuth, and in θ over windows `[a, b]` (radians from
/// the hemisphere's pole).
#[derive(Clone, Debug, Default)]
struct Refine {
    phi: Option<f64>,
    theta: Vec<(f64, f64)>,
}

/// `∫ g(ω) dω` over the hemisphere `z · side > 0` (`side = ±1`), by composite
/// 5-point Gauss–Legendre in `(θ, φ)` with `dω = sin θ dθ dφ`, 1° panels
/// but where `refine` asks for 0.02° ones. The hemisphere is exactly the
/// rectangle of the rule, so the jump of a BSDF at the horizon costs
/// nothing; a cos^200 lobe spans ~8 panels. Sharp lobes at grazing
/// incidence need the refinement: their half vectors' z is
/// `cos θo + cos θi`, small, so a step in φ tilts them fast (the lobe is
/// 0.2° wide in φ for GGX α = 0.05 at 88°), and refraction compresses a
/// grazing lobe into a sliver of θ (`dθt/dθi = cos θi / (η cos θt)`).
fn hemisphere_integral<const K: usize>(
    side: f32,
    refine: &Refine,
    g: impl Fn(Vec3) -> [f64; K],
) -> [f64; K] {
    let (fine, coarse) = (0.02f64.to_radians(), 1f64.to_radians());
    // Split [a, b] at the windows' ends, fine inside them.
    let nodes = |a: f64, b: f64, windows: &[(f64, f64)]| {
        let mut cuts = vec![a, b];
        for &(lo, hi) in windows {
            cuts.extend([lo.clamp(a, b), hi.clamp(a, b)]);
        }
        cuts.sort_by(f64::total_cmp);
        cuts.windows(2)
            .filter(|c| c[1] > c[0])
            .flat_map(|c| {
                let middle = 0.5 * (c[0] + c[1]);
                let in_window = windows.iter().any(|&(lo, hi)| lo <= middle && middle <= hi);
                let step = if in_window { fine } else { coarse };
                panel_nodes(c[0], c[1], ((c[1] - c[0]) / step).ceil() as usize)
            })
            .collect::<Vec<_>>()
    };
    let phi_nodes = match refine.phi {
        None => panel_nodes(0.0, TAU, PHI_PANELS),
        Some(phi) => {
            let near = 5f64.to_radians();
            nodes(phi - PI, phi + PI, &[(phi - near, phi + near)])
        }
    };
    let phis: Vec<(f64, f64, f64)> = phi_nodes
        .into_iter()
        .map(|(phi, w)| (phi.cos(), phi.sin(), w))
        .collect();
    let mut total = [0.0; K];
    for (theta, wt) in nodes(0.0, FRAC_PI_2, &refine.theta) {
        let (st, ct) = theta.sin_cos();
        let mut row = [0.0; K];
        for &(cp, sp, wp) in &phis {
            let w = Vec3::new((st * cp) as f32, (st * sp) as f32, side * ct as f32);
            for (r, v) in row.iter_mut().zip(g(w)) {
                *r += wp * v;
            }
        }
        for (t, r) in total.iter_mut().zip(row) {
            *t += wt * st * r;
        }
    }
    total
}

/// One material seen from one outgoing direction, with its quadratures.
struct Case {
    label: String,
    model: &'static Model,
    material: Material,
    wo: Vec3,
    /// Whether the draws may go anywhere on the sphere (a transmitter).
    sphere: bool,
    /// `∫ pdf(wo, ·) dω` where draws may go (`P` of the module's text).
    pdf_integral: f64,
    /// A reflector's `∫ pdf` over the other side (must be exactly 0).
    pdf_integral_other_side: f64,
    /// `∫ f(wo, ωi) |cos θi| dωi` per channel where draws may go.
    albedo: [f64; 3],
}

impl Case {
    /// Whether this case draws [`FRONT_SAMPLES`] (all but the mirrored backs).
    fn full_power(&self) -> bool {
        self.sphere || self.wo.z > 0.0
    }
}

/// All cases, model-major: each model's front directions, then its back
/// ones (mirrored two-sided reflectors; transmitters from inside);
/// computed once per test binary.
fn cases() -> &'static [Case] {
    static CASES: OnceLock<Vec<Case>> = OnceLock::new();
    CASES.get_or_init(|| {
        let mut specs = Vec::new();
        for model in models() {
            let sphere = transmits(&model.bsdf);
            for back in [false, true] {
                if back && !(sphere || model.back) {
                    continue;
                }
                for (k, &degrees) in model.degrees.iter().enumerate() {
                    let (wo, side) = if back {
                        // From below, at another azimuth.
                        let wo = flip(direction(degrees, 2.0 + 1.1 * k as f64));
                        (wo, if sphere { "inside" } else { "back, two-sided" })
                    } else {
                        (direction(degrees, 0.7 + 1.3 * k as f64), "front")
                    };
                    let label = format!("{}, θo = {degrees}°, {side}", model.label);
                    let material = material(&model.bsdf, back && !sphere);
                    specs.push((label, model, material, wo, sphere));
                }
            }
        }
        // Two threads (the machine's cores) share the quadratures.
        let half = specs.len().div_ceil(2);
        std::thread::scope(|scope| {
            let chunks: Vec<_> = specs
                .chunks(half)
                .map(|chunk| scope.spawn(move || chunk.iter().map(quadrature).collect::<Vec<_>>()))
                .collect();
            chunks
                .into_iter()
                .flat_map(|c| c.join().expect("quadrature thread"))
                .collect()
        })
    })
}

/// The quadrature's refinement on the side of `wo` and on the other: around
/// the mirror azimuth for sharp lobes and grazing microfacets, near the
/// horizon on both sides at grazing incidence, and around a dielectric's
/// smooth refraction direction.
fn refinement(model: &Model, wo: Vec3) -> (Refine, Refine) {
    let grazing = model.degrees == MICROFACET_DEGREES && wo.z.abs() < 0.1;
    let mirror = mirror(wo);
    let phi = (model.sharp || grazing).then(|| f64::from(mirror.y).atan2(f64::from(mirror.x)));
    let horizon = if grazing {
        vec![(80f64.to_radians(), FRAC_PI_2)]
    } else {
        vec![]
    };
    let mut other = Refine {
        phi,
        theta: horizon.clone(),
    };
    if let Bsdf::RoughDielectric(d) = &model.bsdf {
        let f = fresnel::dielectric(wo.z, d.eta);
        if f.cos_t != 0.0 {
            let theta_t = f64::from(f.cos_t.abs()).acos();
            let window = 3f64.to_radians();
            other.theta.push((theta_t - window, theta_t + window));
            other.phi = other
                .phi
                .or(Some(f64::from(mirror.y).atan2(f64::from(mirror.x))));
        }
    }
    (
        Refine {
            phi,
            theta: horizon,
        },
        other,
    )
}

#[allow(clippy::type_complexity)]
fn quadrature(
    (label, model, material, wo, sphere): &(String, &'static Model, Material, Vec3, bool),
) -> Case {
    let (material, wo) = (material.clone(), *wo);
    let side = wo.z.signum();
    let integrand = |wi: Vec3| {
        let f = rgb64(material.eval(wo, wi, UV));
        let cos = f64::from(wi.z.abs());
        [
            f64::from(material.pdf(wo, wi, UV).value()),
            f[0] * cos,
            f[1] * cos,
            f[2] * cos,
        ]
    };
    let (same, other) = refinement(model, wo);
    let mut totals = hemisphere_integral(side, &same, integrand);
    let other = hemisphere_integral(-side, &other, integrand);
    let pdf_integral_other_side = if *sphere {
        for (t, o) in totals.iter_mut().zip(other) {
            *t += o;
        }
        0.0
    } else {
        other[0]
    };
    let [pdf_integral, r, g, b] = totals;
    Case {
        label: label.clone(),
        model,
        material,
        wo,
        sphere: *sphere,
        pdf_integral,
        pdf_integral_other_side,
        albedo: [r, g, b],
    }
}

// ---------------------------------------------------------------------------
// Sampling

/// What one pass of draws of `sample` saw, besides the directions.
#[derive(Default)]
struct Tally {
    draws: u64,
    /// Draws that returned no continuous sample (`None` or a delta lobe's).
    failures: u64,
    /// Σ weight and Σ weight² of the continuous samples per channel,
    /// the others counting 0.
    sum: [f64; 3],
    sum_squares: [f64; 3],
    /// The largest relative deviation of `weight` from `f |cos| / pdf`, and
    /// of the sample's `pdf` from `Material::pdf`.
    weight_error: f64,
    pdf_error: f64,
    /// Samples that are not unit vectors, or not on the side of `wo` where
    /// the material only reflects.
    bad_directions: u64,
}

impl Tally {
    fn record(&mut self, case: &Case, sample: Option<BsdfSample>) {
        self.draws += 1;
        let Some(s) = sample else {
            self.failures += 1;
            return;
        };
        let Density::Continuous(claimed_pdf) = s.pdf else {
            self.failures += 1;
            return;
        };
        let (material, wo) = (&case.material, case.wo);
        if (s.wi.length() - 1.0).abs() > 1e-5 || (!case.sphere && s.wi.z * wo.z <= 0.0) {
            self.bad_directions += 1;
        }
        let pdf = f64::from(material.pdf(wo, s.wi, UV).value());
        let claimed_pdf = f64::from(claimed_pdf.value());
        self.pdf_error = self
            .pdf_error
            .max((claimed_pdf - pdf).abs() / pdf.max(f64::MIN_POSITIVE));
        let expected =
            rgb64(material.eval(wo, s.wi, UV)).map(|f| f * f64::from(s.wi.z.abs()) / pdf);
        let weight = rgb64(s.weight);
        for c in 0..3 {
            let error = (weight[c] - expected[c]).abs() / expected[c].abs().max(1e-30);
            // NaN must fail too.
            self.weight_error = if error.is_nan() {
                f64::INFINITY
            } else {
                self.weight_error.max(error)
            };
            self.sum[c] += weight[c];
            self.sum_squares[c] += weight[c] * weight[c];
        }
    }

    /// The Monte Carlo estimate of the albedo and its standard error.
    fn estimate(&self, c: usize) -> (f64, f64) {
        let n = self.draws as f64;
        let mean = self.sum[c] / n;
        let variance = (self.sum_squares[c] / n - mean * mean).max(0.0) * n / (n - 1.0);
        (mean, (variance / n).sqrt())
    }
}

/// Seed of the case with index `k`: its χ² samples; `+ 1000` for the extra
/// numbers of the lobe choice and of the completed failures.
fn seed(k: usize) -> u64 {
    0x6d61_7465_7269_616c ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// The grid of a case: the whole sphere with its pole at the normal (the
/// horizon a row boundary, 8 rows a side), or for a sharp lobe the cap of
/// 0.5 rad around the mirror direction (which a grid of the whole sphere
/// would put in a few rows).
fn grid(case: &Case) -> SphereGrid {
    if case.model.sharp {
        SphereGrid::cap(mirror(case.wo), 0.5f64.cos(), 16, 16)
    } else {
        SphereGrid::whole(16, 16)
    }
}

/// A direction uniform on the hemisphere opposite `wo` (a reflector) or on
/// the sphere (a transmitter), from `v`.
fn completion(case: &Case, v: Vec2) -> Vec3 {
    let z = if case.sphere {
        1.0 - 2.0 * v.x
    } else {
        1.0 - v.x
    };
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * v.y;
    let z = if case.sphere {
        z
    } else {
        -case.wo.z.signum() * z
    };
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Draw the samples of `case` through the χ² harness (on [`grid`]),
/// completing failures as the module explains; returns the outcome and the
/// tally.
fn chi_square_case(k: usize, case: &Case) -> (ChiSquareOutcome, Tally, SphereGrid) {
    let side = case.wo.z.signum();
    let failure_probability = (1.0 - case.pdf_integral).max(0.0);
    let grid = grid(case);
    let mut tally = Tally::default();
    let mut index = 0u32;
    let sample = |u: Vec2| {
        let mut extra = SampleStream::new(seed(k) + 1000, 0, index);
        index += 1;
        let drawn = case.material.sample(case.wo, extra.next_f32(), u, UV);
        tally.record(case, drawn);
        match drawn {
            Some(BsdfSample {
                wi,
                pdf: Density::Continuous(_),
                ..
            }) => wi,
            _ => completion(case, extra.next_2d()),
        }
    };
    let completed = |w: Vec3| {
        let pdf = f64::from(case.material.pdf(case.wo, w, UV).value());
        if case.sphere {
            pdf + failure_probability / (2.0 * TAU)
        } else if w.z * side > 0.0 {
            pdf
        } else if w.z * side < 0.0 {
            failure_probability / TAU
        } else {
            0.0
        }
    };
    let config = ChiSquareConfig {
        samples: if case.full_power() {
            FRONT_SAMPLES
        } else {
            SAMPLES
        },
        seed: seed(k),
    };
    let outcome = chi_square_sphere(sample, completed, &grid, &config);
    (outcome, tally, grid)
}

/// The χ² and binomial tests of the cases `filter` accepts, and the checks
/// of their draws' weights and mean weight.
fn chi_square_cases(filter: impl Fn(&Case) -> bool) {
    let alpha = sidak_alpha(FAMILY_ALPHA, cases().len());
    let chosen: Vec<usize> = (0..cases().len())
        .filter(|&k| filter(&cases()[k]))
        .collect();
    // Two threads: the cases are independent.
    let half = chosen.len().div_ceil(2);
    let lines: Vec<(String, Vec<String>)> = std::thread::scope(|scope| {
        let threads: Vec<_> = chosen
            .chunks(half.max(1))
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|&k| chi_square_report(k, alpha))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        threads
            .into_iter()
            .flat_map(|t| t.join().expect("χ² thread"))
            .collect()
    });
    let mut failed = Vec::new();
    for (line, failures) in lines {
        println!("{line}");
        failed.extend(failures);
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// The report line and the failures of case `k`'s χ² and binomial tests.
fn chi_square_report(k: usize, alpha: f64) -> (String, Vec<String>) {
    let case = &cases()[k];
    let (outcome, tally, grid) = chi_square_case(k, case);
    let n = tally.draws as f64;
    let q = (1.0 - case.pdf_integral).max(0.0);
    let expected_failures = n * q;
    let bound = 4.0 * (n * q * (1.0 - q)).sqrt() + 1.0;
    let grid_name = if grid.cos_min > -1.0 {
        "mirror cap"
    } else {
        "sphere"
    };
    let detectable = outcome.detectable_error(alpha, 0.9);
    let line = format!(
        "{:56} [{grid_name}] p = {:.4}  χ² = {:.1}/{} dof  ∫pdf = {:.6}  None: {} vs {:.1} ± {:.1}  sees {:.2} %",
        case.label,
        outcome.p_value,
        outcome.statistic,
        outcome.degrees_of_freedom,
        case.pdf_integral,
        tally.failures,
        expected_failures,
        bound,
        100.0 * detectable,
    );
    let mut failed = Vec::new();
    if case.full_power() && detectable > DETECTABLE_ERROR {
        failed.push(format!(
            "{}: sees only a {:.2} % density error",
            case.label,
            100.0 * detectable
        ));
    }
    if !outcome.passes(alpha) {
        failed.push(format!(
            "{}: χ² rejects at α = {alpha:.2e}: {outcome}",
            case.label
        ));
    }
    if (tally.failures as f64 - expected_failures).abs() > bound {
        failed.push(format!(
            "{}: {} None among {} draws, expected N(1 − ∫pdf) = {expected_failures:.1} ± {bound:.1}",
            case.label, tally.failures, tally.draws
        ));
    }
    // The same draws' weights: each exactly `f |cos θi| / pdf` with `pdf`
    // the material's, their mean (the others counting 0) the albedo within
    // 4 standard errors (plus 2·10⁻⁵ for the quadrature and f32 rounding).
    if tally.weight_error > 1e-5 || tally.pdf_error > 1e-5 || tally.bad_directions > 0 {
        failed.push(format!(
            "{}: weight off by {:.2e}, pdf by {:.2e} (relative); {} bad directions",
            case.label, tally.weight_error, tally.pdf_error, tally.bad_directions
        ));
    }
    let mut line = line;
    for c in 0..3 {
        let (estimate, error) = tally.estimate(c);
        let exact = case.albedo[c];
        let deviation = (estimate - exact).abs();
        line +=
            &format!("\n    albedo {estimate:.5} vs {exact:.5} (Δ {deviation:.1e}, σ {error:.1e})");
        if deviation > 4.0 * error + 2e-5 {
            failed.push(format!(
                "{}, channel {c}: mean weight {estimate:.6} ± {error:.2e}, albedo {exact:.6}",
                case.label
            ));
        }
    }
    (line, failed)
}

/// χ² of `sample` against `pdf` for the lecture's models from the front
/// and mirrored from the back, the fraction of failures against
/// `1 − ∫ pdf`, every sample's weight against `f |cos θi| / pdf` and the
/// mean weight against the albedo by quadrature.
#[test]
fn chi_square_sample_matches_pdf_lecture_models() {
    chi_square_cases(|case| lobes(&case.model.bsdf).is_some());
}

/// The same for the rough conductors.
#[test]
fn chi_square_sample_matches_pdf_rough_conductors() {
    chi_square_cases(|case| matches!(case.model.bsdf, Bsdf::RoughConductor(_)));
}

/// The same for the rough dielectrics, from outside and inside, over the
/// whole sphere (reflection and transmission).
#[test]
fn chi_square_sample_matches_pdf_rough_dielectrics() {
    chi_square_cases(|case| matches!(case.model.bsdf, Bsdf::RoughDielectric(_)));
}

/// The same for the plastics (the smooth one's delta lobe counted with the
/// failures: its probability is `1 − ∫ pdf`).
#[test]
fn chi_square_sample_matches_pdf_plastics() {
    chi_square_cases(|case| matches!(case.model.bsdf, Bsdf::Plastic(_) | Bsdf::RoughPlastic(_)));
}

/// `∫ pdf ≤ 1` where draws may go, and for a reflector `= 0` on the other
/// side; exactly 1 for diffuse; and for Phong at normal incidence the
/// closed form `p + (1 − p)(1 − 2^(−(m+1)/2))`, which also proves the
/// quadrature.
#[test]
fn pdf_integrates_to_at_most_one_and_to_one_for_diffuse() {
    let mut failed = Vec::new();
    for case in cases() {
        let total = case.pdf_integral;
        println!("{:56} ∫pdf = {total:.7}", case.label);
        if case.pdf_integral_other_side != 0.0 || total > 1.0 + 1e-5 {
            failed.push(format!(
                "{}: ∫pdf = {total} on the side of wo, {} on the other",
                case.label, case.pdf_integral_other_side
            ));
        }
        let Some((kd, ks)) = lobes(&case.model.bsdf) else {
            continue;
        };
        let closed = match exponent(&case.model.bsdf) {
            None => Some(1.0),
            Some(m) if case.wo.z.abs() == 1.0 => {
                let p = mean(kd) / (mean(kd) + mean(ks));
                Some(p + (1.0 - p) * (1.0 - (-(m + 1.0) / 2.0).exp2()))
            }
            Some(_) => None,
        };
        if let Some(closed) = closed
            && (total - closed).abs() > 1e-6
        {
            failed.push(format!(
                "{}: ∫pdf = {total}, closed form {closed}",
                case.label
            ));
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// The directional albedo `∫ f |cos θi| dωi` is `kd` for diffuse (at every
/// wo); for Phong it is `kd + ks` at normal incidence (the exact
/// normalisation), never above that at other `wo`, so at most 1 when
/// `kd + ks ≤ 1`.
#[test]
fn energy_albedo_is_kd_for_diffuse_and_bounded_for_phong() {
    let mut failed = Vec::new();
    for case in cases() {
        let Some((kd, ks)) = lobes(&case.model.bsdf) else {
            continue;
        };
        let (kd, ks) = (rgb64(kd), rgb64(ks));
        let normal = case.wo.z.abs() == 1.0;
        println!("{:56} albedo = {:.6?}", case.label, case.albedo);
        for c in 0..3 {
            let albedo = case.albedo[c];
            let bound = kd[c] + ks[c];
            let exact = normal || exponent(&case.model.bsdf).is_none();
            let ok = if exact {
                (albedo - bound).abs() <= 1e-6
            } else {
                albedo <= bound + 1e-6
            };
            if !ok {
                failed.push(format!(
                    "{}, channel {c}: albedo {albedo:.7}, kd + ks = {bound:.7}",
                    case.label
                ));
            }
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// Uniform random numbers for the deterministic checks.
struct Rng(SampleStream);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(SampleStream::new(seed, 0, 0))
    }

    fn next_2d(&mut self) -> Vec2 {
        self.0.next_2d()
    }

    fn next_f32(&mut self) -> f32 {
        self.0.next_f32()
    }

    /// A uniform direction on the hemisphere `z · side > 0`.
    fn hemisphere(&mut self, side: f32) -> Vec3 {
        let u = self.next_2d();
        let z = 1.0 - u.x;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * u.y;
        Vec3::new(r * phi.cos(), r * phi.sin(), side * z)
    }
}

const PAIRS: usize = 20_000;

/// The index of refraction on the side of `w` of a transmitter of relative
/// index `eta` (outside 1).
fn index_on_side(model: &Bsdf, w: Vec3) -> f32 {
    match model {
        Bsdf::RoughDielectric(d) if w.z < 0.0 => d.eta,
        _ => 1.0,
    }
}

/// Helmholtz reciprocity: `f(wo, wi) = f(wi, wo)` for both directions on the
/// front, on the back of two-sided reflectors; and for rough dielectrics,
/// on any sides, the generalised `f(wo, wi)/ηo² = f(wi, wo)/ηi²` (radiance
/// is scaled by η² across the interface; Veach 1997, §5.2) (relative 10⁻⁵;
/// microfacet models 10⁻⁴, across an interface 10⁻³).
#[test]
fn eval_is_reciprocal() {
    let mut rng = Rng::new(11);
    for model in models() {
        let bsdf = &model.bsdf;
        let configurations: &[(bool, f32, f32)] = if transmits(bsdf) {
            &[(false, 1.0, 1.0), (false, 1.0, -1.0), (false, -1.0, -1.0)]
        } else {
            &[(false, 1.0, 1.0), (true, 1.0, 1.0), (true, -1.0, -1.0)]
        };
        for &(two_sided, side_o, side_i) in configurations {
            let m = material(bsdf, two_sided);
            for _ in 0..PAIRS {
                let (wo, wi) = (rng.hemisphere(side_o), rng.hemisphere(side_i));
                let (eta_o, eta_i) = (index_on_side(bsdf, wo), index_on_side(bsdf, wi));
                let a = m.eval(wo, wi, UV) / (eta_o * eta_o);
                let b = m.eval(wi, wo, UV) / (eta_i * eta_i);
                // A microfacet model's half vector and Fresnel factor are
                // computed from either end (in f32 at grazing angles 10⁻⁴
                // apart, 10⁻³ across an interface, where `wo·m + η wi·m`
                // cancels).
                let tolerance = match (lobes(bsdf).is_some(), side_o == side_i) {
                    (true, _) => 1e-5,
                    (false, true) => 1e-4,
                    (false, false) => 1e-3,
                };
                assert!(
                    (a - b).abs().max_element() <= tolerance * a.abs().max_element(),
                    "{}, two-sided {two_sided}: f({wo}, {wi}) = {a}, f({wi}, {wo}) = {b}",
                    model.label
                );
                assert!(
                    a.min_element() >= 0.0 && a.is_finite(),
                    "{}: f = {a}",
                    model.label
                );
            }
        }
    }
}

/// A one-sided reflector is black from the back: `eval = 0`, `pdf = 0` and
/// `sample` is `None` for `wo.z < 0`; directions on opposite sides never
/// scatter (both kinds); a two-sided material seen from the back is the
/// front mirrored: `f`, `pdf` and samples of `(flip wo, flip wi)` are those
/// of `(wo, wi)`, and its front is the one-sided material's.
#[test]
fn one_sided_is_black_from_the_back_and_two_sided_mirrors() {
    let mut rng = Rng::new(12);
    for model in models().iter().filter(|m| !transmits(&m.bsdf)) {
        let name = &model.label;
        let (one, two) = (material(&model.bsdf, false), material(&model.bsdf, true));
        assert!(!one.is_two_sided() && two.is_two_sided(), "{name}");
        for _ in 0..PAIRS / 4 {
            let (front_o, front_i) = (rng.hemisphere(1.0), rng.hemisphere(1.0));
            let (back_o, back_i) = (flip(front_o), flip(front_i));
            let (u_lobe, u) = (rng.next_f32(), rng.next_2d());
            // The back of a one-sided material.
            assert_eq!(one.eval(back_o, back_i, UV), Vec3::ZERO, "{name}");
            assert_eq!(one.pdf(back_o, back_i, UV).value(), 0.0, "{name}");
            assert_eq!(one.sample(back_o, u_lobe, u, UV), None, "{name}");
            // Opposite sides, either way round, either kind.
            for m in [&one, &two] {
                for (wo, wi) in [(front_o, back_i), (back_o, front_i)] {
                    assert_eq!(m.eval(wo, wi, UV), Vec3::ZERO, "{name}: {wo} → {wi}");
                    assert_eq!(m.pdf(wo, wi, UV).value(), 0.0, "{name}: {wo} → {wi}");
                }
            }
            // The front of both kinds agree; the back of a two-sided one mirrors it.
            assert_eq!(
                one.eval(front_o, front_i, UV),
                two.eval(front_o, front_i, UV)
            );
            assert_eq!(one.pdf(front_o, front_i, UV), two.pdf(front_o, front_i, UV));
            assert_eq!(
                two.eval(back_o, back_i, UV),
                two.eval(front_o, front_i, UV),
                "{name}"
            );
            assert_eq!(
                two.pdf(back_o, back_i, UV),
                two.pdf(front_o, front_i, UV),
                "{name}"
            );
            let front = two.sample(front_o, u_lobe, u, UV);
            assert_eq!(front, one.sample(front_o, u_lobe, u, UV), "{name}");
            let back = two.sample(back_o, u_lobe, u, UV);
            assert_eq!(
                back.map(|s| (flip(s.wi), s.pdf, s.weight)),
                front.map(|s| (s.wi, s.pdf, s.weight)),
                "{name}: wo {front_o}"
            );
        }
        // Grazing wo exactly on the horizon scatters nothing.
        let horizon = Vec3::new(1.0, 0.0, 0.0);
        assert_eq!(
            two.sample(horizon, 0.3, Vec2::splat(0.4), UV),
            None,
            "{name}"
        );
        assert_eq!(two.eval(horizon, Vec3::Z, UV), Vec3::ZERO, "{name}");
    }
}

/// `sample_eval`'s density and value are `pdf` and `eval` at its
/// direction, and `eval_pdf` is `eval` and `pdf`, for every material, both
/// kinds, `wo` on either side and `wi` on either side of it (the image
/// check's equality rests on this).
#[test]
fn fused_calls_equal_the_separate_ones_bit_for_bit() {
    let bits = |v: Vec3| v.to_array().map(f32::to_bits);
    let mut rng = Rng::new(13);
    for model in models() {
        let name = &model.label;
        let kinds = if transmits(&model.bsdf) {
            vec![material(&model.bsdf, false)]
        } else {
            vec![material(&model.bsdf, false), material(&model.bsdf, true)]
        };
        for m in kinds {
            for _ in 0..PAIRS / 4 {
                let (side_o, side_i) = (rng.next_f32() < 0.5, rng.next_f32() < 0.3);
                let wo = rng.hemisphere(if side_o { 1.0 } else { -1.0 });
                let wi = rng.hemisphere(if side_o == side_i { -1.0 } else { 1.0 });
                let (u_lobe, u) = (rng.next_f32(), rng.next_2d());
                if let Some(Scattered::Continuous { wi, pdf, f }) =
                    m.sample_eval(wo, || u_lobe, u, UV)
                {
                    assert_eq!(
                        (pdf.value().to_bits(), bits(f)),
                        (
                            m.pdf(wo, wi, UV).value().to_bits(),
                            bits(m.eval(wo, wi, UV))
                        ),
                        "{name}, two-sided {}: wo {wo}",
                        m.is_two_sided()
                    );
                }
                let (f, pdf) = m.eval_pdf(wo, wi, UV);
                assert_eq!(
                    (bits(f), pdf.value().to_bits()),
                    (
                        bits(m.eval(wo, wi, UV)),
                        m.pdf(wo, wi, UV).value().to_bits()
                    ),
                    "{name}, two-sided {}: {wo} → {wi}",
                    m.is_two_sided()
                );
            }
        }
    }
}

/// `albedo()` is what the albedo integrator shows: `kd` for diffuse (the
/// true directional albedo) and `kd + ks` for Phong.
#[test]
fn albedo_is_the_sum_of_the_reflectances() {
    for model in models() {
        if let Some((kd, ks)) = lobes(&model.bsdf) {
            assert_eq!(
                material(&model.bsdf, false).albedo(UV),
                kd + ks,
                "{}",
                model.label
            );
        }
    }
}

// ---------------------------------------------------------------------------
// White furnaces and delta lobes

/// Mitsuba 3.9.1's `roughconductor` with F = 1 (`material` "none"):
/// directional albedos `(distribution, α, cos θo, albedo)` by quadrature of
/// its `eval` (`tests/data/bsdfs/albedos.py`). For GGX at α = 1 they are
/// closed-form: D = 1/π, so the albedo at normal incidence is `1 − ln 2`.
const MITSUBA_ALBEDOS: [(&str, f32, f32, f64); 32] = [
    ("ggx", 0.1, 1.0, 0.988304),
    ("ggx", 0.1, 0.7, 0.981405),
    ("ggx", 0.1, 0.3, 0.935528),
    ("ggx", 0.1, 0.1, 0.872756),
    ("ggx", 0.3, 1.0, 0.877358),
    ("ggx", 0.3, 0.7, 0.843518),
    ("ggx", 0.3, 0.3, 0.806253),
    ("ggx", 0.3, 0.1, 0.842329),
    ("ggx", 0.6, 1.0, 0.591523),
    ("ggx", 0.6, 0.7, 0.602674),
    ("ggx", 0.6, 0.3, 0.664875),
    ("ggx", 0.6, 0.1, 0.730220),
    ("ggx", 1.0, 1.0, 0.306853),
    ("ggx", 1.0, 0.7, 0.361003),
    ("ggx", 1.0, 0.3, 0.472081),
    ("ggx", 1.0, 0.1, 0.557914),
    ("beckmann", 0.1, 1.0, 1.000000),
    ("beckmann", 0.1, 0.7, 1.000000),
    ("beckmann", 0.1, 0.3, 0.986530),
    ("beckmann", 0.1, 0.1, 0.913828),
    ("beckmann", 0.3, 1.0, 0.999752),
    ("beckmann", 0.3, 0.7, 0.966001),
    ("beckmann", 0.3, 0.3, 0.902039),
    ("beckmann", 0.3, 0.1, 0.931246),
    ("beckmann", 0.6, 1.0, 0.856119),
    ("beckmann", 0.6, 0.7, 0.834836),
    ("beckmann", 0.6, 0.3, 0.886129),
    ("beckmann", 0.6, 0.1, 0.937095),
    ("beckmann", 1.0, 1.0, 0.461566),
    ("beckmann", 1.0, 0.7, 0.653462),
    ("beckmann", 1.0, 0.3, 0.837277),
    ("beckmann", 1.0, 0.1, 0.904765),
];

/// White furnace of a rough mirror (F = 1): the albedo by quadrature never
/// exceeds 1 and matches Mitsuba's within 2·10⁻⁴ for GGX (both use the
/// exact Smith function) and 5·10⁻³ for Beckmann (Mitsuba's rational fit of
/// Smith's Λ is off by up to 0.35 %, ours is exact); and GGX at α = 1, normal
/// incidence, is `1 − ln 2`.
#[test]
fn white_furnace_rough_mirror_reflects_at_most_all_and_matches_mitsuba() {
    let mut failed = Vec::new();
    for &(name, alpha, mu, expected) in &MITSUBA_ALBEDOS {
        let distribution = if name == "ggx" {
            Distribution::Ggx
        } else {
            Distribution::Beckmann
        };
        let mirror = Material::one_sided(Bsdf::RoughConductor(RoughConductor {
            roughness: roughness(distribution, alpha, alpha),
            eta: constant(Vec3::ZERO),
            k: constant(Vec3::ONE),
            specular_reflectance: constant(Vec3::ONE),
        }));
        let wo = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
        let [albedo] = hemisphere_integral(1.0, &Refine::default(), |wi| {
            [f64::from(mirror.eval(wo, wi, UV).x * wi.z)]
        });
        let tolerance = if name == "ggx" { 2e-4 } else { 5e-3 };
        println!("{name} α={alpha} μ={mu}: {albedo:.6} (Mitsuba {expected:.6})");
        if albedo > 1.0 + 1e-5 || (albedo - expected).abs() > tolerance {
            failed.push(format!(
                "{name} α = {alpha}, cos θo = {mu}: albedo {albedo:.6}, Mitsuba {expected:.6}"
            ));
        }
        if name == "ggx" && alpha == 1.0 && mu == 1.0 {
            assert!((albedo - (1.0 - 2f64.ln())).abs() < 1e-4, "{albedo}");
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// The unpolarised Fresnel reflectance of a dielectric interface in f64,
/// written out independently of the crate's: `cos_i` on the side of index
/// `n1`, the other side `n2`.
fn fresnel_reference(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let sin_t = n1 / n2 * (1.0 - cos_i * cos_i).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    0.5 * (rs * rs + rp * rp)
}

/// Smooth glass reflects and transmits exactly all: from either side, the
/// fraction of reflections among `N` lobe numbers is the Fresnel
/// reflectance (within 4 binomial standard errors), reflections are the
/// mirror direction with weight `specular_reflectance`, refractions obey
/// Snell's law with weight `specular_transmittance (ηi/ηt)²`, so that the
/// flux `F + (1 − F)` is 1; total internal reflection reflects all; with
/// matched indices the interface is invisible (every sample `−wo` to
/// rounding, weight 1).
#[test]
fn white_furnace_smooth_dielectric_reflects_and_transmits_all() {
    let glass = |eta: f32| {
        Material::one_sided(Bsdf::Dielectric(Dielectric {
            eta,
            specular_reflectance: constant(Vec3::ONE),
            specular_transmittance: constant(Vec3::ONE),
        }))
    };
    let n = 100_000u32;
    for eta in [1.5f32, 1.0 / 1.33] {
        let m = glass(eta);
        for degrees in [0.0, 30.0, 60.0, 85.0, 120.0, 150.0, 175.0] {
            let wo = direction(degrees, 0.4);
            let (n1, n2) = if wo.z > 0.0 {
                (1.0, f64::from(eta))
            } else {
                (f64::from(eta), 1.0)
            };
            let f = fresnel_reference(f64::from(wo.z.abs()), n1, n2);
            let mut reflections = 0u32;
            let mut flux = 0.0;
            for i in 0..n {
                let u_lobe = (i as f32 + 0.5) / n as f32;
                let s = m
                    .sample(wo, u_lobe, Vec2::splat(0.5), UV)
                    .expect("a sample");
                assert_eq!(s.pdf, Density::Delta);
                if s.wi.z * wo.z > 0.0 {
                    reflections += 1;
                    assert_eq!(s.wi, mirror(wo));
                    assert_eq!(s.weight, Vec3::ONE);
                    flux += 1.0;
                } else {
                    // Snell: n1 sin θo = n2 sin θi, in the plane of wo.
                    let (sin_o, sin_i) = (wo.truncate().length(), s.wi.truncate().length());
                    assert!((n1 * f64::from(sin_o) - n2 * f64::from(sin_i)).abs() < 1e-6);
                    assert!(s.wi.truncate().dot(wo.truncate()) <= 0.0);
                    assert!((s.wi.length() - 1.0).abs() < 1e-6);
                    let scale = (n1 / n2).powi(2);
                    assert!((f64::from(s.weight.x) - scale).abs() < 1e-6 * scale);
                    flux += f64::from(s.weight.x) / scale;
                }
            }
            let observed = f64::from(reflections) / f64::from(n);
            // Stratified lobe numbers: the count is F N up to one.
            assert!(
                (observed - f).abs() <= 1.0 / f64::from(n) + 1e-6,
                "η {eta}, θo {degrees}°: reflected {observed}, Fresnel {f}"
            );
            assert!((flux / f64::from(n) - 1.0).abs() < 1e-6, "flux {flux}");
        }
    }
    let matched = glass(1.0);
    for degrees in [0.0, 45.0, 89.0, 135.0] {
        let wo = direction(degrees, 1.1);
        for u_lobe in [0.0, 0.5, 0.999_999] {
            let s = matched.sample(wo, u_lobe, Vec2::ZERO, UV).unwrap();
            // Snell's refracted cosine √(1 − sin²) rounds to within 10⁻⁶.
            assert!((s.wi + wo).length() < 1e-6, "θo {degrees}°: {}", s.wi);
            assert_eq!(s.weight, Vec3::ONE, "θo {degrees}°");
        }
    }
}

/// A thin sheet reflects `R = 2F/(1 + F)` of the light, the same from both
/// sides, and lets the rest through unbent (a null lobe, `wi = −wo`).
#[test]
fn thin_dielectric_reflects_its_sum_of_internal_reflections() {
    let sheet = ThinDielectric {
        eta: 1.5,
        specular_reflectance: constant(Vec3::splat(0.9)),
        specular_transmittance: constant(Vec3::splat(0.8)),
    };
    let m = Material::one_sided(Bsdf::ThinDielectric(sheet.clone()));
    for degrees in [0.0, 50.0, 85.0, 130.0] {
        let wo = direction(degrees, 0.3);
        let f = fresnel_reference(f64::from(wo.z.abs()), 1.0, 1.5);
        let r = 2.0 * f / (1.0 + f);
        assert!((f64::from(sheet.reflectance(wo.z)) - r).abs() < 1e-6);
        let reflected = m.sample_eval(wo, || (r as f32) * 0.999, Vec2::ZERO, UV);
        let through = m.sample_eval(wo, || (r as f32) * 1.001 + 1e-6, Vec2::ZERO, UV);
        match (reflected, through) {
            (Some(Scattered::Delta(a)), Some(Scattered::Delta(b))) => {
                assert_eq!(
                    (a.wi, a.weight, a.null),
                    (mirror(wo), Vec3::splat(0.9), false)
                );
                assert_eq!((b.wi, b.weight, b.null), (-wo, Vec3::splat(0.8), true));
            }
            other => panic!("θo {degrees}°: {other:?}"),
        }
    }
}

/// A smooth conductor reflects the mirror direction with the conductor
/// Fresnel reflectance (its formula at zero extinction is the dielectric's,
/// written out independently here), times `specular_reflectance`.
#[test]
fn conductor_reflects_the_mirror_direction_with_its_fresnel_weight() {
    let m = Material::one_sided(Bsdf::Conductor(Conductor {
        eta: constant(Vec3::new(1.5, 2.0, 1.2)),
        k: constant(Vec3::ZERO),
        specular_reflectance: constant(Vec3::new(1.0, 0.5, 0.25)),
    }));
    for degrees in [0.0, 40.0, 80.0, 89.0] {
        let wo = direction(degrees, 2.2);
        let s = m.sample(wo, 0.5, Vec2::splat(0.3), UV).unwrap();
        assert_eq!((s.wi, s.pdf), (mirror(wo), Density::Delta));
        let cos = f64::from(wo.z);
        let expected = [
            fresnel_reference(cos, 1.0, 1.5),
            0.5 * fresnel_reference(cos, 1.0, 2.0),
            0.25 * fresnel_reference(cos, 1.0, 1.2),
        ];
        for (c, e) in rgb64(s.weight).into_iter().zip(expected) {
            assert!(
                (c - e).abs() < 2e-6,
                "θo {degrees}°: {} vs {expected:?}",
                s.weight
            );
        }
        assert_eq!(m.eval(wo, s.wi, UV), Vec3::ZERO);
        assert_eq!(m.pdf(wo, s.wi, UV).value(), 0.0);
    }
    // A preset's reflectance at normal incidence: gold is yellow.
    let (eta, k) = ior::conductor("Au").unwrap();
    let f = fresnel::conductor(1.0, eta, k);
    assert!(f.x > f.y && f.y > f.z && f.x > 0.9, "{f}");
}

/// `∫ g(ω) dω` over the sphere (both hemispheres of [`hemisphere_integral`]).
fn sphere_integral(g: impl Fn(Vec3) -> f64 + Copy) -> f64 {
    let [up] = hemisphere_integral(1.0, &Refine::default(), |w| [g(w)]);
    let [down] = hemisphere_integral(-1.0, &Refine::default(), |w| [g(w)]);
    up + down
}

/// A rough dielectric scatters at most all of the flux it receives: light
/// arriving along `wl` leaves in all directions `w` with the flux
/// `∫ f(w, wl) |cos θ| dω ≤ 1` (the radiance BSDF's first argument is where
/// light leaves to), from outside and inside, and at low roughness close
/// to all (GGX: ≥ 0.97 at α = 0.1 away from grazing); the same for the
/// radiance albedo of `eval_is_reciprocal`'s mirror image.
#[test]
fn white_furnace_rough_dielectric_scatters_at_most_all() {
    let mut failed = Vec::new();
    for (distribution, alpha) in [
        (Distribution::Ggx, 0.1),
        (Distribution::Ggx, 0.5),
        (Distribution::Beckmann, 0.1),
        (Distribution::Beckmann, 0.5),
    ] {
        let interface = Material::one_sided(Bsdf::RoughDielectric(RoughDielectric {
            roughness: roughness(distribution, alpha, alpha),
            eta: 1.5,
            specular_reflectance: constant(Vec3::ONE),
            specular_transmittance: constant(Vec3::ONE),
        }));
        for degrees in [0.0, 45.0, 70.0, 135.0, 180.0] {
            let wl = direction(degrees, 0.9);
            let flux = sphere_integral(|w| f64::from(interface.eval(w, wl, UV).x * w.z.abs()));
            println!(
                "{} α={alpha} θ={degrees}°: flux {flux:.5}",
                distribution.name()
            );
            let low = alpha <= 0.1 && distribution == Distribution::Ggx && degrees <= 45.0;
            if flux > 1.0 + 1e-3 || (low && flux < 0.97) {
                failed.push(format!(
                    "{} α {alpha}, θ {degrees}°: flux {flux:.5}",
                    distribution.name()
                ));
            }
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// A plastic reflects at most all: the delta lobe's `F(cos θo)` plus the
/// diffuse albedo by quadrature is ≤ 1 + 0.5 % (Mitsuba's fits of the
/// coating's internal reflectance are that close) for white bases in both
/// modes, smooth and rough coatings, at every angle; and a smooth coating
/// over a white base reflects all but the fits' error (≥ 1 − 0.5 %): what
/// the coating lets in comes back out.
#[test]
fn white_furnace_plastic_reflects_at_most_all() {
    let mut failed = Vec::new();
    for nonlinear in [false, true] {
        for eta in [1.3f32, 1.5, 1.9] {
            let smooth = Plastic::new(eta, constant(Vec3::ONE), None, nonlinear);
            let rough = RoughPlastic::new(
                Distribution::Ggx,
                0.3,
                eta,
                constant(Vec3::ONE),
                None,
                nonlinear,
            );
            for degrees in [0.0, 45.0, 75.0, 88.0] {
                let wo = direction(degrees, 0.2);
                let coating = fresnel_reference(f64::from(wo.z), 1.0, f64::from(eta));
                for (name, bsdf, delta) in [
                    ("plastic", Bsdf::Plastic(smooth.clone()), coating),
                    ("roughplastic", Bsdf::RoughPlastic(rough.clone()), 0.0),
                ] {
                    let m = Material::one_sided(bsdf);
                    let [continuous] = hemisphere_integral(1.0, &Refine::default(), |wi| {
                        [f64::from(m.eval(wo, wi, UV).x * wi.z)]
                    });
                    let total = delta + continuous;
                    println!("{name} η={eta} nonlinear={nonlinear} θ={degrees}°: {total:.5}");
                    let smooth = name == "plastic";
                    if total > 1.005 || (smooth && total < 0.995) {
                        failed.push(format!(
                            "{name} η {eta}, nonlinear {nonlinear}, θo {degrees}°: albedo {total:.5}"
                        ));
                    }
                }
            }
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// The χ² harness rejects a plausible wrong density for GGX's visible
/// normals: the density of all normals, `D(h) cos θh / (4 |wo·h|)` (the
/// visible-normal Jacobian `G1(wo, h) |wo·h| / (cos θo cos θh)` forgotten),
/// and the right one with the reflection's `1/(4 |wo·h|)` dropped; the
/// sampler against its own density passes.
#[test]
fn chi_square_rejects_ggx_without_the_visible_normal_jacobian() {
    let model = rough_conductor(roughness(Distribution::Ggx, 0.5, 0.5));
    let m = Material::one_sided(model);
    let mf = render::bsdf::microfacet::Microfacet::new(Distribution::Ggx, 0.5, 0.5);
    let wo = direction(60.0, 0.3);
    let grid = SphereGrid::whole(16, 16);
    let config = ChiSquareConfig {
        samples: 400_000,
        seed: 77,
    };
    let failure = {
        let [p] = hemisphere_integral(1.0, &Refine::default(), |wi| {
            [f64::from(m.pdf(wo, wi, UV).value())]
        });
        1.0 - p
    };
    let run = |pdf: &dyn Fn(Vec3) -> f64| {
        let mut index = 0;
        chi_square_sphere(
            |u| {
                index += 1;
                match m.sample(wo, 0.5, u, UV) {
                    Some(s) => s.wi,
                    None => {
                        let v = SampleStream::new(78, 0, index).next_2d();
                        let z = -(1.0 - v.x);
                        let r = (1.0 - z * z).sqrt();
                        let phi = std::f32::consts::TAU * v.y;
                        Vec3::new(r * phi.cos(), r * phi.sin(), z)
                    }
                }
            },
            |w| {
                if w.z > 0.0 { pdf(w) } else { failure / TAU }
            },
            &grid,
            &config,
        )
    };
    let half = |wi: Vec3| (wo + wi).normalize();
    let right = run(&|wi| f64::from(m.pdf(wo, wi, UV).value()));
    assert!(right.passes(0.01), "{right}");
    let all_normals = run(&|wi| {
        let h = half(wi);
        f64::from(mf.d(h) * h.z / (4.0 * wo.dot(h).abs()))
    });
    let no_reflection_jacobian = run(&|wi| f64::from(mf.visible_pdf(wo, half(wi))));
    for wrong in [all_normals, no_reflection_jacobian] {
        println!("wrong: {wrong}");
        assert!(wrong.p_value < 1e-6 && !wrong.passes(0.01), "{wrong}");
    }
    // The visible density itself has the Jacobian's shape: its ratio to the
    // density of all normals is G1 |wo·h| / (cos θo cos θh).
    let h = Vec3::new(0.3, -0.2, 0.9).normalize();
    let ratio = mf.visible_pdf(wo, h) / mf.normal_pdf(h);
    let jacobian = mf.g1(wo, h) * wo.dot(h) / (wo.z * h.z);
    assert!(
        (ratio - jacobian).abs() < 1e-5 * jacobian,
        "{ratio} {jacobian}"
    );
}
