//! Proofs of the materials (DESIGN.md §1.4): `Material::sample` draws the
//! density `Material::pdf` claims (Pearson χ²), the pdf integrates as it must,
//! the sample weight is `f |cos θi| / pdf`, the BSDF is reciprocal, black on
//! the back of a one-sided surface and mirrored on a two-sided one, and the
//! Monte Carlo estimate of the directional albedo agrees with quadrature.
//!
//! Everything is table-driven over [`MATERIALS`] × [`outgoing`] directions,
//! seen from the front (one-sided materials, `wo.z > 0`) and from the back
//! (two-sided materials, `wo.z < 0`).
//!
//! # Sub-probability densities
//!
//! Blinn-Phong half-vector sampling reflects `wo` about `h` and may land
//! below the horizon, where the BRDF is zero: `sample` then returns `None`,
//! and `pdf` (zero there) integrates to `P(success) < 1` over the sphere. The
//! χ² test needs a probability density, so each draw is completed to one:
//!
//! - a success is its direction `wi`, on the side of `wo`, with density
//!   `pdf(wo, wi)`;
//! - a failure is replaced by a direction drawn uniformly on the *other*
//!   hemisphere (from random numbers of its own), where `pdf` is zero, with
//!   density `(1 − P) / 2π`, `P = ∫ pdf` by deterministic quadrature.
//!
//! The completed density integrates to 1 by construction, so the χ² test
//! compares the shape of the successes and the failure rate at once (a
//! success returned on the wrong side, where only failures may land, shows up
//! there too), and the harness's normalisation check becomes a check that its
//! adaptive quadrature and ours agree on `P`. The failure rate is also tested
//! on its own: the number of `None` among `N` draws must be within 4 binomial
//! standard errors (plus one count, for the lattice) of `N (1 − P)`. Whether
//! `P` itself is right (rather than merely consistent with the sampler) is
//! pinned by closed forms at normal incidence, where `h` reflects below the
//! horizon iff `θh > 45°`: `P = p + (1 − p)(1 − 2^(−(m+1)/2))`, `p` the
//! diffuse lobe's probability.
//!
//! # Significance
//!
//! All seeds are fixed. The χ² tests of this file share a family level of
//! [`FAMILY_ALPHA`] by Šidák's correction; the binomial and Monte Carlo checks
//! use 4 standard errors each.
//!
//! # The energy of the normalised Blinn-Phong lobe
//!
//! `ks N(m) cos^m θh` is normalised exactly at normal incidence,
//! `N(m) = (m + 2)(m + 4) / (8π (m + 2^(−m/2)))` (Sloan & Hoffman's
//! integral): its directional albedo there is `ks`, and it falls off with
//! `θo` (about `ks cos²θo` for a sharp lobe), so `kd + ks ≤ 1` keeps the
//! albedo ≤ 1; [`energy_albedo_is_kd_for_diffuse_and_bounded_for_phong`]
//! checks both.

use std::f64::consts::{FRAC_PI_2, TAU};
use std::sync::OnceLock;

use render::bsdf::{Bsdf, BsdfSample, Diffuse, Material, Phong, Scattered, Sides};
use render::scene::Rgb;
use render::texture::Texture;
use sampling::gof::{
    ChiSquareConfig, ChiSquareOutcome, SphereGrid, chi_square_sphere, sidak_alpha,
};
use sampling::{SampleStream, Vec2, Vec3};

/// The texture coordinates every evaluation is at (the materials are constant).
const UV: Vec2 = Vec2::ZERO;

/// Family-wise significance of all χ² tests of this file.
const FAMILY_ALPHA: f64 = 0.01;

/// Samples per χ² test (and per Monte Carlo estimate).
const SAMPLES: u32 = 400_000;

/// Samples of each front-side χ² test: with the 256 cells of its grid, it
/// sees a relative RMS density error of [`DETECTABLE_ERROR`] with
/// probability 0.9 (`sampling::gof::detectable_density_error`). The
/// back-side tests keep [`SAMPLES`]: a two-sided material's back draws the
/// front's directions mirrored, bit for bit
/// ([`one_sided_is_black_from_the_back_and_two_sided_mirrors`]), so
/// their χ² tests the mirroring, not the lobes.
const FRONT_SAMPLES: u32 = 1_300_000;

/// The density error every front-side χ² test sees.
const DETECTABLE_ERROR: f64 = 0.01;

/// The materials under test: diffuse, Phong of exponents 1, 20, 200, and
/// specular-only Phong (one with `ks = 1` in a channel).
fn materials() -> [(&'static str, Bsdf); 7] {
    [
        (
            "diffuse",
            Bsdf::Diffuse(Diffuse {
                reflectance: Texture::Constant(Vec3::new(0.8, 0.5, 0.2)),
            }),
        ),
        (
            "phong m=1",
            Bsdf::Phong(Phong::new(
                Vec3::new(0.4, 0.3, 0.2),
                Vec3::new(0.5, 0.4, 0.6),
                1.0,
            )),
        ),
        (
            "phong m=20",
            Bsdf::Phong(Phong::new(
                Vec3::new(0.3, 0.5, 0.1),
                Vec3::new(0.6, 0.4, 0.8),
                20.0,
            )),
        ),
        (
            "phong m=200",
            Bsdf::Phong(Phong::new(
                Vec3::new(0.2, 0.1, 0.3),
                Vec3::new(0.7, 0.9, 0.6),
                200.0,
            )),
        ),
        (
            "specular m=1",
            Bsdf::Phong(Phong::new(Vec3::ZERO, Vec3::new(0.9, 0.9, 0.9), 1.0)),
        ),
        (
            "specular m=20",
            Bsdf::Phong(Phong::new(Vec3::ZERO, Vec3::new(1.0, 0.8, 0.5), 20.0)),
        ),
        (
            "specular m=200",
            Bsdf::Phong(Phong::new(Vec3::ZERO, Vec3::new(0.6, 0.7, 0.8), 200.0)),
        ),
    ]
}

/// Polar angles of the outgoing directions: normal, 45° and grazing 80°.
const OUTGOING_DEGREES: [f64; 3] = [0.0, 45.0, 80.0];

/// Number of χ² tests in this file: every material and outgoing direction,
/// from the front and from the back.
const CHI_SQUARE_TESTS: usize = 2 * 7 * OUTGOING_DEGREES.len();

/// The direction of polar angle `theta_deg` and azimuth `phi` around `+z`.
fn direction(theta_deg: f64, phi: f64) -> Vec3 {
    let (st, ct) = theta_deg.to_radians().sin_cos();
    Vec3::new((st * phi.cos()) as f32, (st * phi.sin()) as f32, ct as f32)
}

/// The outgoing directions on the front, at generic azimuths.
fn outgoing() -> [Vec3; 3] {
    [0, 1, 2].map(|k| direction(OUTGOING_DEGREES[k], 0.7 + 1.3 * k as f64))
}

/// `w` reflected through the surface (z → −z).
fn flip(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

/// The mirror direction of `wo` about the normal.
fn mirror(wo: Vec3) -> Vec3 {
    Vec3::new(-wo.x, -wo.y, wo.z)
}

fn material(model: &Bsdf, two_sided: bool) -> Material {
    let sides = if two_sided {
        Sides::Both
    } else {
        Sides::FrontOnly
    };
    Material::new(model.clone(), sides)
}

fn mean(c: Rgb) -> f64 {
    f64::from(c.x + c.y + c.z) / 3.0
}

fn rgb64(c: Rgb) -> [f64; 3] {
    [c.x, c.y, c.z].map(f64::from)
}

/// The exponent of a model, `None` for diffuse.
fn exponent(model: &Bsdf) -> Option<f64> {
    match model {
        Bsdf::Diffuse(_) => None,
        Bsdf::Phong(phong) => Some(f64::from(phong.exponent())),
    }
}

/// `(kd, ks)` of a model (`ks = 0` for diffuse).
fn lobes(model: &Bsdf) -> (Rgb, Rgb) {
    let constant = |t: &Texture<Rgb>| t.constant().expect("constant textures");
    match model {
        Bsdf::Diffuse(diffuse) => (constant(&diffuse.reflectance), Vec3::ZERO),
        Bsdf::Phong(phong) => (constant(&phong.diffuse), constant(&phong.specular)),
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

/// Panels in θ over a hemisphere (1° each) and in φ (1° each).
const THETA_PANELS: usize = 90;
const PHI_PANELS: usize = 360;

/// `∫ g(ω) dω` over the hemisphere `z · side > 0` (`side = ±1`), by composite
/// 5-point Gauss–Legendre in `(θ, φ)` with `dω = sin θ dθ dφ`, 1° panels.
/// The hemisphere is exactly the rectangle of the rule, so the jump of a
/// BSDF at the horizon costs nothing; a cos^200 lobe spans ~8 panels.
fn hemisphere_integral<const K: usize>(side: f32, g: impl Fn(Vec3) -> [f64; K]) -> [f64; K] {
    let nodes = |panels: usize, extent: f64| -> Vec<(f64, f64)> {
        let h = extent / panels as f64;
        (0..panels)
            .flat_map(|i| GL5.map(|(x, w)| (h * (i as f64 + 0.5 + 0.5 * x), 0.5 * h * w)))
            .collect()
    };
    let phis: Vec<(f64, f64, f64)> = nodes(PHI_PANELS, TAU)
        .into_iter()
        .map(|(phi, w)| (phi.cos(), phi.sin(), w))
        .collect();
    let mut total = [0.0; K];
    for (theta, wt) in nodes(THETA_PANELS, FRAC_PI_2) {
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
    model: Bsdf,
    material: Material,
    wo: Vec3,
    /// `∫ pdf(wo, ·) dω` over the side of `wo` (`P(success)` of `sample`).
    pdf_integral: f64,
    /// `∫ pdf` over the other side (must be exactly 0).
    pdf_integral_other_side: f64,
    /// `∫ f(wo, ωi) |cos θi| dωi` per channel, over the side of `wo`.
    albedo: [f64; 3],
}

impl Case {
    fn side(&self) -> f32 {
        self.wo.z.signum()
    }
}

/// All cases: front (one-sided) first, then back (two-sided), each in
/// material-major order; computed once per test binary.
fn cases() -> &'static [Case] {
    static CASES: OnceLock<Vec<Case>> = OnceLock::new();
    CASES.get_or_init(|| {
        let mut specs = Vec::new();
        for two_sided in [false, true] {
            for (name, model) in &materials() {
                for (k, wo) in outgoing().into_iter().enumerate() {
                    // From the back: another azimuth, below the surface.
                    let wo = if two_sided {
                        flip(direction(OUTGOING_DEGREES[k], 2.0 + 1.1 * k as f64))
                    } else {
                        wo
                    };
                    let side = if two_sided {
                        "back, two-sided"
                    } else {
                        "front"
                    };
                    let label = format!("{name}, θo = {}°, {side}", OUTGOING_DEGREES[k]);
                    specs.push((label, model.clone(), material(model, two_sided), wo));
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

fn quadrature((label, model, material, wo): &(String, Bsdf, Material, Vec3)) -> Case {
    let (material, wo) = (material.clone(), *wo);
    let side = wo.z.signum();
    let [pdf_integral, r, g, b] = hemisphere_integral(side, |wi| {
        let f = rgb64(material.eval(wo, wi, UV));
        let cos = f64::from(wi.z.abs());
        [
            f64::from(material.pdf(wo, wi, UV).value()),
            f[0] * cos,
            f[1] * cos,
            f[2] * cos,
        ]
    });
    let [pdf_integral_other_side] =
        hemisphere_integral(-side, |wi| [f64::from(material.pdf(wo, wi, UV).value())]);
    Case {
        label: label.clone(),
        model: model.clone(),
        material,
        wo,
        pdf_integral,
        pdf_integral_other_side,
        albedo: [r, g, b],
    }
}

// ---------------------------------------------------------------------------
// Sampling

/// What one pass of `SAMPLES` draws of `sample` saw, besides the directions.
#[derive(Default)]
struct Tally {
    draws: u64,
    failures: u64,
    /// Σ weight and Σ weight² per channel, failures counting 0.
    sum: [f64; 3],
    sum_squares: [f64; 3],
    /// The largest relative deviation of `weight` from `f |cos| / pdf`, and
    /// of the sample's `pdf` from `Material::pdf`.
    weight_error: f64,
    pdf_error: f64,
    /// Successes that are not unit vectors, or not on the side of `wo`.
    bad_directions: u64,
}

impl Tally {
    fn record(&mut self, case: &Case, sample: Option<BsdfSample>) {
        self.draws += 1;
        let Some(s) = sample else {
            self.failures += 1;
            return;
        };
        let (material, wo) = (&case.material, case.wo);
        if (s.wi.length() - 1.0).abs() > 1e-5 || s.wi.z * wo.z <= 0.0 {
            self.bad_directions += 1;
        }
        let pdf = f64::from(material.pdf(wo, s.wi, UV).value());
        let claimed_pdf = f64::from(s.pdf.continuous().map_or(f32::NAN, |p| p.value()));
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
/// numbers of the lobe choice and of the completed failures; `+ 2000` for
/// the independent samples of the weight and Monte Carlo checks.
fn seed(k: usize) -> u64 {
    0x6d61_7465_7269_616c ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// Draw `SAMPLES` samples of `case` through the χ² harness (on `grid`),
/// completing failures as the module explains; returns the outcome and the
/// tally.
fn chi_square_case(k: usize, case: &Case) -> (ChiSquareOutcome, Tally, SphereGrid) {
    let side = case.side();
    let failure_probability = (1.0 - case.pdf_integral).max(0.0);
    let grid = match exponent(&case.model) {
        // A sharp lobe would sit in a few rows of a grid of the whole
        // sphere: zoom on the cap of 0.5 rad around the mirror direction.
        Some(m) if m >= 100.0 => SphereGrid::cap(mirror(case.wo), 0.5f64.cos(), 16, 16),
        // The whole sphere with its pole at the normal; the horizon is a
        // row boundary (8 rows a side).
        _ => SphereGrid::whole(16, 16),
    };
    let mut tally = Tally::default();
    let mut index = 0u32;
    let sample = |u: Vec2| {
        let mut extra = SampleStream::new(seed(k) + 1000, 0, index);
        index += 1;
        let drawn = case.material.sample(case.wo, extra.next_f32(), u, UV);
        tally.record(case, drawn);
        match drawn {
            Some(s) => s.wi,
            None => {
                // Uniform on the hemisphere opposite wo: z ∈ (0, 1].
                let v = extra.next_2d();
                let z = 1.0 - v.x;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = std::f32::consts::TAU * v.y;
                Vec3::new(r * phi.cos(), r * phi.sin(), -side * z)
            }
        }
    };
    let completed = |w: Vec3| {
        if w.z * side > 0.0 {
            f64::from(case.material.pdf(case.wo, w, UV).value())
        } else if w.z * side < 0.0 {
            failure_probability / TAU
        } else {
            0.0
        }
    };
    let config = ChiSquareConfig {
        samples: if side > 0.0 { FRONT_SAMPLES } else { SAMPLES },
        seed: seed(k),
    };
    let outcome = chi_square_sphere(sample, completed, &grid, &config);
    (outcome, tally, grid)
}

/// The χ² and binomial tests of the cases `range` of [`cases`].
fn chi_square_cases(range: std::ops::Range<usize>) {
    let alpha = sidak_alpha(FAMILY_ALPHA, CHI_SQUARE_TESTS);
    let mut failed = Vec::new();
    for k in range {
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
        println!(
            "{:40} [{grid_name}] p = {:.4}  χ² = {:.1}/{} dof  ∫pdf = {:.6}  None: {} vs {:.1} ± {:.1}  sees {:.2} %",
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
        if case.side() > 0.0 && detectable > DETECTABLE_ERROR {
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
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// χ² of `sample` against `pdf`, one-sided materials from the front, and the
/// fraction of `None` against `1 − ∫ pdf`.
#[test]
fn chi_square_sample_matches_pdf_front_one_sided() {
    chi_square_cases(0..CHI_SQUARE_TESTS / 2);
}

/// The same for two-sided materials seen from the back (`wo.z < 0`).
#[test]
fn chi_square_sample_matches_pdf_back_two_sided() {
    chi_square_cases(CHI_SQUARE_TESTS / 2..CHI_SQUARE_TESTS);
}

/// Every sample's weight is `f |cos θi| / pdf` and its pdf is
/// `Material::pdf`, and the mean weight (failures counting 0) estimates the
/// albedo `∫ f |cos θi| dωi` within 4 standard errors (plus 2·10⁻⁵ for the
/// quadrature and f32 rounding) in each channel.
#[test]
fn sample_weights_are_exact_and_estimate_the_albedo() {
    let mut failed = Vec::new();
    for (k, case) in cases().iter().enumerate() {
        let mut tally = Tally::default();
        for i in 0..FRONT_SAMPLES {
            let mut stream = SampleStream::new(seed(k) + 2000, 0, i);
            let u_lobe = stream.next_f32();
            let drawn = case.material.sample(case.wo, u_lobe, stream.next_2d(), UV);
            tally.record(case, drawn);
        }
        if tally.weight_error > 1e-6 || tally.pdf_error > 1e-6 || tally.bad_directions > 0 {
            failed.push(format!(
                "{}: weight off by {:.2e}, pdf by {:.2e} (relative); {} bad directions",
                case.label, tally.weight_error, tally.pdf_error, tally.bad_directions
            ));
        }
        let mut line = format!("{:40}", case.label);
        for c in 0..3 {
            let (estimate, error) = tally.estimate(c);
            let exact = case.albedo[c];
            let deviation = (estimate - exact).abs();
            line += &format!("  {estimate:.5} vs {exact:.5} (Δ {deviation:.1e}, σ {error:.1e})");
            if deviation > 4.0 * error + 2e-5 {
                failed.push(format!(
                    "{}, channel {c}: mean weight {estimate:.6} ± {error:.2e}, albedo {exact:.6}",
                    case.label
                ));
            }
        }
        println!("{line}");
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// `∫ pdf ≤ 1` on the side of `wo` and `= 0` on the other; exactly 1 for
/// diffuse; and at normal incidence the closed form
/// `p + (1 − p)(1 − 2^(−(m+1)/2))`, which also proves the quadrature.
#[test]
fn pdf_integrates_to_at_most_one_and_to_one_for_diffuse() {
    let mut failed = Vec::new();
    for case in cases() {
        let total = case.pdf_integral;
        println!("{:40} ∫pdf = {total:.7}", case.label);
        if case.pdf_integral_other_side != 0.0 || total > 1.0 + 1e-6 {
            failed.push(format!(
                "{}: ∫pdf = {total} on the side of wo, {} on the other",
                case.label, case.pdf_integral_other_side
            ));
        }
        let (kd, ks) = lobes(&case.model);
        let closed = match exponent(&case.model) {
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
        let (kd, ks) = lobes(&case.model);
        let (kd, ks) = (rgb64(kd), rgb64(ks));
        let normal = case.wo.z.abs() == 1.0;
        println!("{:40} albedo = {:.6?}", case.label, case.albedo);
        for c in 0..3 {
            let albedo = case.albedo[c];
            let bound = kd[c] + ks[c];
            let exact = normal || exponent(&case.model).is_none();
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

/// Helmholtz reciprocity: `f(wo, wi) = f(wi, wo)` for both directions on the
/// front, and on the back of two-sided materials (relative 10⁻⁶).
#[test]
fn eval_is_reciprocal() {
    let mut rng = Rng::new(11);
    for (name, model) in &materials() {
        for (two_sided, side) in [(false, 1.0), (true, 1.0), (true, -1.0)] {
            let m = material(model, two_sided);
            for _ in 0..PAIRS {
                let (wo, wi) = (rng.hemisphere(side), rng.hemisphere(side));
                let (a, b) = (m.eval(wo, wi, UV), m.eval(wi, wo, UV));
                assert!(
                    (a - b).abs().max_element() <= 1e-6 * a.abs().max_element(),
                    "{name}, two-sided {two_sided}: f({wo}, {wi}) = {a}, f({wi}, {wo}) = {b}"
                );
                assert!(a.min_element() >= 0.0 && a.is_finite(), "{name}: f = {a}");
            }
        }
    }
}

/// A one-sided material is black from the back: `eval = 0`, `pdf = 0` and
/// `sample` is `None` for `wo.z < 0`; directions on opposite sides never
/// scatter (both kinds); a two-sided material seen from the back is the
/// front mirrored: `f`, `pdf` and samples of `(flip wo, flip wi)` are those
/// of `(wo, wi)`, and its front is the one-sided material's.
#[test]
fn one_sided_is_black_from_the_back_and_two_sided_mirrors() {
    let mut rng = Rng::new(12);
    for (name, model) in &materials() {
        let (one, two) = (material(model, false), material(model, true));
        assert!(!one.is_two_sided() && two.is_two_sided(), "{name}");
        for _ in 0..PAIRS {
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

/// The fused calls the path tracer makes are the separate ones, bit for bit:
/// `sample_eval`'s density and value are `pdf` and `eval` at its
/// direction, and `eval_pdf` is `eval` and `pdf`, for every material, both
/// kinds, `wo` on either side and `wi` on either side of it (the image
/// check's equality rests on this).
#[test]
fn fused_calls_equal_the_separate_ones_bit_for_bit() {
    let bits = |v: Vec3| v.to_array().map(f32::to_bits);
    let mut rng = Rng::new(13);
    for (name, model) in &materials() {
        for m in [material(model, false), material(model, true)] {
            for _ in 0..PAIRS {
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
    for (name, model) in &materials() {
        let (kd, ks) = lobes(model);
        assert_eq!(material(model, false).albedo(UV), kd + ks, "{name}");
    }
}
