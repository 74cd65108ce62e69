//! χ² goodness of fit of every warp of `sampling::warp` against its own pdf.
//!
//! Each case draws [`SAMPLES`] points through one warp and tests the
//! histogram against the warp's pdf with `sampling::gof`. The family of all
//! cases in this file is held at level [`ALPHA`] by Šidák's correction, so a
//! correct set of warps fails this file with probability 1 %, and with fixed
//! seeds it either always passes or never does. Every case must be able to
//! see a density error of [`DETECTABLE_ERROR`] (relative RMS over its
//! cells) with probability 0.9 ([`sampling::gof::detectable_density_error`]):
//! 2.2·10⁶ samples in about 800 cells.
//!
//! Directions are binned on the sphere, on a grid zoomed onto the warp's
//! support where that is narrow (cones, sharp lobes, spherical polygons), with
//! the rest of the sphere as one more cell; points on the plane are binned in
//! the warp's own parameter rectangle.

use std::f64::consts::{FRAC_PI_2, PI};

use glam::{DVec2, DVec3};
use sampling::gof::{
    ChiSquareConfig, ChiSquareOutcome, RectGrid, SphereGrid, chi_square_rect, chi_square_sphere,
    sidak_alpha,
};
use sampling::warp::*;
use sampling::{Vec2, Vec3};

/// The level of the whole file, split over its cases by Šidák.
const ALPHA: f64 = 0.01;

/// Samples per case; case `k` of the file (in [`GROUPS`] order) has seed
/// `SEED + k`, so that no two cases share their random numbers.
const SAMPLES: u32 = 2_200_000;
const SEED: u64 = 2024;

/// 40 × 20 cells: 800. More cells see finer errors but need more samples
/// for the same power (the threshold grows as √cells); pbrt-v4's and
/// Mitsuba's 5000 cells with 10⁶ samples see 2.2 %.
const N_PHI: usize = 40;
const N_COS: usize = 20;

/// The relative RMS density error every case sees with probability 0.9.
const DETECTABLE_ERROR: f64 = 0.01;

/// One χ² test: what it tests, and how.
struct Case {
    label: String,
    run: Box<dyn Fn(&ChiSquareConfig) -> ChiSquareOutcome>,
}

/// A warp to directions tested on `grid`.
fn sphere_case(
    label: impl Into<String>,
    grid: SphereGrid,
    sample: impl Fn(Vec2) -> Vec3 + 'static,
    pdf: impl Fn(Vec3) -> f64 + 'static,
) -> Case {
    Case {
        label: label.into(),
        run: Box::new(move |config| chi_square_sphere(&sample, &pdf, &grid, config)),
    }
}

/// A warp to the plane tested on `grid`.
fn rect_case(
    label: impl Into<String>,
    grid: RectGrid,
    sample: impl Fn(Vec2) -> Vec2 + 'static,
    pdf: impl Fn(Vec2) -> f64 + 'static,
) -> Case {
    Case {
        label: label.into(),
        run: Box::new(move |config| chi_square_rect(&sample, &pdf, &grid, config)),
    }
}

/// The cap `1 − cos θ ≤ extent` around `axis`, or the whole sphere when the
/// cap would be all of it.
fn cap(axis: Vec3, extent: f64) -> SphereGrid {
    if extent >= 2.0 {
        SphereGrid::whole(N_PHI, N_COS)
    } else {
        SphereGrid::cap(axis, 1.0 - extent, N_PHI, N_COS)
    }
}

/// The upper hemisphere, the lower one being a single cell.
fn upper_hemisphere() -> SphereGrid {
    cap(Vec3::Z, 1.0)
}

/// `1 − cos θ` within which a cos^m lobe holds all but `e⁻⁸ ≈ 3·10⁻⁴` of its
/// mass: `cos^(m+1) θ = e⁻⁸` at `1 − cos θ ≈ 8 / (m + 1)`.
fn lobe_extent(m: f32) -> f64 {
    8.0 / (f64::from(m) + 1.0)
}

/// Uniform sphere, sphere surface, and the hemisphere warps.
fn directions() -> Vec<Case> {
    let center = Vec3::new(1.0, -2.0, 0.5);
    let radius = 3.0;
    vec![
        sphere_case(
            "uniform sphere",
            SphereGrid::whole(N_PHI, N_COS),
            sample_uniform_sphere,
            |_| uniform_sphere_pdf().value().into(),
        ),
        // A point q of the sphere of radius r is the direction (q − c) / r,
        // and dA = r² dω.
        sphere_case(
            "sphere surface, r = 3",
            SphereGrid::whole(N_PHI, N_COS),
            move |u| (sample_sphere_surface(u, center, radius) - center) / radius,
            move |_| f64::from(sphere_surface_pdf(radius).value()) * f64::from(radius * radius),
        ),
        sphere_case(
            "uniform hemisphere",
            upper_hemisphere(),
            sample_uniform_hemisphere,
            |w| uniform_hemisphere_pdf(w).value().into(),
        ),
        sphere_case(
            "regular θ, φ",
            upper_hemisphere(),
            sample_theta_phi,
            |w| theta_phi_pdf(w).value().into(),
        ),
        sphere_case(
            "cosine, (φ, √u₂)",
            upper_hemisphere(),
            sample_cosine_hemisphere,
            |w| cosine_hemisphere_pdf(w).value().into(),
        ),
        sphere_case(
            "cosine, concentric",
            upper_hemisphere(),
            sample_cosine_hemisphere_concentric,
            |w| cosine_hemisphere_pdf(w).value().into(),
        ),
    ]
}

/// The cos^m lobe around `z`, from the uniform hemisphere (m = 0) to m = 2000.
fn lobes() -> Vec<Case> {
    [0.0f32, 1.0, 5.0, 30.0, 200.0, 2000.0]
        .map(|m| {
            sphere_case(
                format!("cos^{m} lobe"),
                cap(Vec3::Z, lobe_extent(m)),
                move |u| sample_cosine_power(u, m),
                move |w| cosine_power_pdf(w, m).value().into(),
            )
        })
        .into()
}

/// The cos^m lobe around a tilted axis (Phong's lobe around a mirror direction).
fn lobes_around_an_axis() -> Vec<Case> {
    let axis = Vec3::new(0.3, -0.5, 0.8).normalize();
    [3.0f32, 300.0]
        .map(|m| {
            sphere_case(
                format!("cos^{m} lobe around {axis}"),
                cap(axis, lobe_extent(m)),
                move |u| sample_cosine_power_around(u, axis, m),
                move |w| cosine_power_around_pdf(w, axis, m).value().into(),
            )
        })
        .into()
}

/// The grid for the reflected directions of the Blinn-Phong warp at `wo`.
///
/// `h` stays within `θh` of the normal (all but e⁻⁸ of its mass), and `ωi`,
/// the reflection of `ωo` about `h`, within `2θh` of the mirror direction: a
/// cap there. When the `h` lobe reaches the great circle `ωo·h = 0`, however,
/// its mass there maps onto the integrable singularity of the Jacobian
/// `1 / (4 |ωo·h|)` at `ωi = −ωo`, which the quadrature only integrates at a
/// pole of the grid: then the cap is centred on `−ωo` and reaches past the
/// mirror direction, `π − 2θo` away, by `2θh`.
fn blinn_phong_grid(wo: Vec3, m: f32) -> SphereGrid {
    let mirror = Vec3::new(-wo.x, -wo.y, wo.z);
    let theta_h = (1.0 - lobe_extent(m)).max(-1.0).acos();
    let theta_o = f64::from(wo.z).acos();
    let extent = |angle: f64| if angle >= PI { 2.0 } else { 1.0 - angle.cos() };
    if theta_h < FRAC_PI_2 - theta_o {
        cap(mirror, extent(2.0 * theta_h))
    } else {
        let reach = PI - 2.0 * theta_o + 2.0 * theta_h;
        if reach >= PI {
            SphereGrid::cap(-wo, -1.0, N_PHI, N_COS)
        } else {
            cap(-wo, extent(reach))
        }
    }
}

/// The Blinn-Phong warp at the incidence `theta_o` (degrees from the normal)
/// for exponents from a broad lobe to a near mirror.
fn blinn_phong(theta_o: f32) -> Vec<Case> {
    let (sin_o, cos_o) = theta_o.to_radians().sin_cos();
    let wo = Vec3::new(sin_o, 0.0, cos_o);
    [1.0f32, 10.0, 100.0, 1000.0]
        .map(|m| {
            sphere_case(
                format!("Blinn-Phong m = {m}, θo = {theta_o}°"),
                blinn_phong_grid(wo, m),
                move |u| sample_blinn_phong_reflection(u, wo, m),
                move |wi| blinn_phong_reflection_pdf(wo, wi, m).value().into(),
            )
        })
        .into()
}

/// Blinn-Phong at normal incidence.
fn blinn_phong_normal() -> Vec<Case> {
    blinn_phong(0.0)
}

/// Blinn-Phong at 45°.
fn blinn_phong_oblique() -> Vec<Case> {
    blinn_phong(45.0)
}

/// Blinn-Phong at grazing incidence, where part of the lobe reflects below
/// the horizon.
fn blinn_phong_grazing() -> Vec<Case> {
    blinn_phong(85.0)
}

/// Uniform cones around `z`.
fn cones() -> Vec<Case> {
    // Half-angles from wider than a hemisphere down to a thousandth of a
    // radian (a sphere light of radius 1 seen from 600 away).
    [120.0f64, 90.0, 30.0, 2.0, 0.5729, 0.1]
        .map(|degrees| {
            let cos_max = degrees.to_radians().cos() as f32;
            // A margin around the rim, so that a sample outside is seen.
            let extent = 1.25 * f64::from(1.0 - cos_max);
            sphere_case(
                format!("uniform cone, θmax = {degrees}°"),
                cap(Vec3::Z, extent),
                move |u| sample_uniform_cone(u, cos_max),
                move |w| uniform_cone_pdf(w, cos_max).value().into(),
            )
        })
        .into()
}

/// A cap around the mean of the unit directions `vertices` holding them all,
/// with a margin: it holds the spherical polygon they span, which is convex.
fn polygon_cap(vertices: &[DVec3]) -> SphereGrid {
    let axis = vertices
        .iter()
        .map(|v| v.normalize())
        .sum::<DVec3>()
        .normalize();
    let reach = vertices
        .iter()
        .map(|v| 1.0 - axis.dot(v.normalize()))
        .fold(0.0, f64::max);
    cap(axis.as_vec3(), 1.2 * reach)
}

/// Solid-angle sampling of triangles: pdf `1/Ω` inside, 0 outside.
fn spherical_triangles() -> Vec<Case> {
    // Triangles seen from the origin: an octant (Ω = π/2), a small far one
    // (Ω = 4.3e-4 sr) and a large one seen from just above its plane
    // (Ω = 6.09 sr, close to 2π).
    [
        ("octant", [Vec3::X, Vec3::Y, Vec3::Z]),
        (
            "small, far",
            [
                Vec3::new(0.1, 0.0, 5.0),
                Vec3::new(-0.05, 0.08, 5.2),
                Vec3::new(0.02, -0.1, 4.8),
            ],
        ),
        (
            "large, near",
            [
                Vec3::new(-5.0, -5.0, -0.1),
                Vec3::new(5.0, -4.0, -0.1),
                Vec3::new(0.0, 5.0, -0.1),
            ],
        ),
    ]
    .map(|(name, [a, b, c])| {
        let (da, db, dc) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
        // w is inside iff the ray from the origin along w meets the planar
        // triangle abc: w = αa + βb + γc with α, β, γ ≥ 0, whose signs are
        // those of det(w, b, c), det(a, w, c), det(a, b, w) over det(a, b, c)
        // (Cramer's rule).
        let orientation = da.dot(db.cross(dc)).signum();
        let inside = move |w: DVec3| {
            [
                w.dot(db.cross(dc)),
                da.dot(w.cross(dc)),
                da.dot(db.cross(w)),
            ]
            .iter()
            .all(|d| d * orientation >= 0.0)
        };
        sphere_case(
            format!("spherical triangle, {name}"),
            polygon_cap(&[da, db, dc]),
            move |u| sample_spherical_triangle(u, a, b, c).unwrap_or(Vec3::NAN),
            move |w| {
                if inside(w.as_dvec3()) {
                    spherical_triangle_pdf(a, b, c).value().into()
                } else {
                    0.0
                }
            },
        )
    })
    .into()
}

/// Solid-angle sampling of rectangles: pdf `1/Ω` inside, 0 outside.
fn spherical_rectangles() -> Vec<Case> {
    // Rectangles corner + [0, 1] ex + [0, 1] ey seen from p: head-on and
    // near, tilted and off to the side, small and far.
    [
        (
            "head-on",
            Vec3::ZERO,
            Vec3::new(-1.0, -1.0, 1.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ),
        (
            "tilted",
            Vec3::new(0.2, -0.3, 0.1),
            Vec3::new(1.0, 0.5, -0.3),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-0.5, 0.5, 1.0),
        ),
        (
            "small, far",
            Vec3::ZERO,
            Vec3::new(10.0, -0.1, -0.1),
            Vec3::new(0.0, 0.2, 0.0),
            Vec3::new(0.0, 0.0, 0.3),
        ),
    ]
    .map(|(name, p, corner, ex, ey)| {
        let rectangle = SphericalRectangle::new(p, corner, ex, ey).expect("a proper rectangle");
        let (dp, dc, dx, dy) = (
            p.as_dvec3(),
            corner.as_dvec3(),
            ex.as_dvec3(),
            ey.as_dvec3(),
        );
        // The ray p + t w meets the plane at t = (c − p)·n / (w·n), n = ex × ey,
        // inside the rectangle iff its offset q from the corner has
        // q·ex / |ex|² and q·ey / |ey|² in [0, 1].
        let n = dx.cross(dy);
        let inside = move |w: DVec3| {
            let t = (dc - dp).dot(n) / w.dot(n);
            let q = dp + t * w - dc;
            let unit = |f: f64| (0.0..=1.0).contains(&f);
            t > 0.0
                && unit(q.dot(dx) / dx.length_squared())
                && unit(q.dot(dy) / dy.length_squared())
        };
        let corners = [dc, dc + dx, dc + dy, dc + dx + dy].map(|q| q - dp);
        sphere_case(
            format!("spherical rectangle, {name}"),
            polygon_cap(&corners),
            move |u| (rectangle.sample(u) - p).normalize(),
            move |w| {
                if inside(w.as_dvec3()) {
                    rectangle.pdf().value().into()
                } else {
                    0.0
                }
            },
        )
    })
    .into()
}

/// A warp from the square to a triangle's barycentrics.
type BarycentricMap = fn(Vec2) -> [f32; 3];

/// Triangles (both maps) and the parallelogram in their parameters, the
/// concentric disk in `[−1, 1]²`.
fn planar() -> Vec<Case> {
    let (a, b, c) = (
        Vec3::ZERO,
        Vec3::new(2.0, 0.5, 1.0),
        Vec3::new(-0.5, 1.5, 0.3),
    );
    // Barycentrics (b1, b2) are uniform on the half b1 + b2 ≤ 1 of the unit
    // square, where dA = 2 area db1 db2 and 2 area = |(b − a) × (c − a)|.
    let to_parameters = (b - a).as_dvec3().cross((c - a).as_dvec3()).length();
    let triangle_pdf = move |q: Vec2| {
        if q.x + q.y <= 1.0 {
            f64::from(uniform_triangle_pdf(a, b, c).value()) * to_parameters
        } else {
            0.0
        }
    };
    let triangle_maps: [(&str, BarycentricMap); 2] = [
        ("square-root", sample_uniform_triangle),
        ("Heitz", sample_uniform_triangle_heitz),
    ];
    let triangles = triangle_maps.map(|(name, map)| {
        rect_case(
            format!("triangle, {name} map"),
            RectGrid::unit(N_PHI, N_COS),
            move |u| {
                let [_, b1, b2] = map(u);
                Vec2::new(b1, b2)
            },
            triangle_pdf,
        )
    });
    // The parameters (u1, u2) of q = o + u1 e1 + u2 e2, by the dual basis:
    // u1 = (d × e2)·n / |n|², u2 = (e1 × d)·n / |n|², n = e1 × e2; there
    // dA = |n| du1 du2.
    let (o, e1, e2) = (
        Vec3::new(1.0, -1.0, 2.0),
        Vec3::new(1.5, 0.2, -0.4),
        Vec3::new(0.3, 0.8, 0.9),
    );
    let (de1, de2) = (e1.as_dvec3(), e2.as_dvec3());
    let n = de1.cross(de2);
    let parameters = move |q: Vec3| {
        let d = (q - o).as_dvec3();
        (DVec2::new(d.cross(de2).dot(n), de1.cross(d).dot(n)) / n.length_squared()).as_vec2()
    };
    let parallelogram = rect_case(
        "parallelogram",
        RectGrid::unit(N_PHI, N_COS),
        move |u| parameters(sample_parallelogram(u, o, e1, e2)),
        move |_| f64::from(parallelogram_pdf(e1, e2).value()) * n.length(),
    );
    let disk = rect_case(
        "concentric disk",
        RectGrid {
            x0: -1.0,
            x1: 1.0,
            y0: -1.0,
            y1: 1.0,
            // A square of 32² cells around the disk (804 of them inside).
            n_x: 32,
            n_y: 32,
        },
        sample_concentric_disk,
        |p| concentric_disk_pdf(p).value().into(),
    );
    triangles.into_iter().chain([parallelogram, disk]).collect()
}

/// Every group of cases, one `#[test]` each (by index, below); the Šidák
/// correction counts them all.
const GROUPS: [fn() -> Vec<Case>; 10] = [
    directions,
    lobes,
    lobes_around_an_axis,
    blinn_phong_normal,
    blinn_phong_oblique,
    blinn_phong_grazing,
    cones,
    spherical_triangles,
    spherical_rectangles,
    planar,
];

/// Runs group `index` of [`GROUPS`] at the per-case level of the whole file.
fn run(index: usize) {
    let sizes: Vec<usize> = GROUPS.iter().map(|g| g().len()).collect();
    let tests = sizes.iter().sum();
    let alpha = sidak_alpha(ALPHA, tests);
    let first_seed = SEED + sizes[..index].iter().sum::<usize>() as u64;
    let failures: Vec<String> = GROUPS[index]()
        .iter()
        .zip(first_seed..)
        .filter_map(|(case, seed)| {
            let outcome = (case.run)(&ChiSquareConfig {
                samples: SAMPLES,
                seed,
            });
            let detectable = outcome.detectable_error(alpha, 0.9);
            eprintln!(
                "{}: {outcome}; sees {:.2} %",
                case.label,
                100.0 * detectable
            );
            if detectable > DETECTABLE_ERROR {
                return Some(format!(
                    "{}: sees only a {:.2} % density error: {outcome}",
                    case.label,
                    100.0 * detectable
                ));
            }
            (!outcome.passes(alpha)).then(|| format!("{} (seed {seed}): {outcome}", case.label))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "rejected at α = {alpha:.2e} ({tests} tests):\n{}",
        failures.join("\n")
    );
}

#[test]
fn sphere_and_hemisphere_warps() {
    run(0);
}

#[test]
fn cosine_power_lobes() {
    run(1);
}

#[test]
fn cosine_power_lobes_around_an_axis() {
    run(2);
}

#[test]
fn blinn_phong_at_normal_incidence() {
    run(3);
}

#[test]
fn blinn_phong_at_45_degrees() {
    run(4);
}

#[test]
fn blinn_phong_at_grazing_incidence() {
    run(5);
}

#[test]
fn uniform_cones() {
    run(6);
}

#[test]
fn spherical_triangle_warps() {
    run(7);
}

#[test]
fn spherical_rectangle_warps() {
    run(8);
}

#[test]
fn planar_warps() {
    run(9);
}
