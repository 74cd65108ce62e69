//! `mcrender warp`: the picture of one warp from the unit square. Left, the
//! first `N` points of [`SampleStream`] through the warp (directions seen
//! from above, `(x, y)`, and from the side, `(x, z)`; planar warps in their
//! plane). Right, a histogram of many more samples over the warp's parameter
//! grid — `(φ, cos θ)` for directions, `(x, y)` in the plane — above the
//! probability the warp's pdf gives each cell, on the same colour scale: a pdf
//! that does not match its warp shows as a different picture.

use std::f32::consts::FRAC_PI_2;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;
use glam::{Mat3, Vec2, Vec3};
use render::image_io::read_image;
use render::light::{EnvironmentMap, Light, LightContext, LightSampling};
use sampling::SampleStream;
use sampling::warp;

use super::colormap::viridis;
use super::picture::{Label, Picture};

/// Every warp `mcrender warp` knows, with its one-line description.
pub const WARPS: &[(&str, &str)] = &[
    ("uniform-sphere", "uniform directions on the whole sphere"),
    (
        "uniform-hemisphere",
        "uniform directions on the upper hemisphere",
    ),
    (
        "theta-phi",
        "θ and φ uniform (not uniform in solid angle: crowds the pole)",
    ),
    (
        "cosine",
        "cosine-weighted hemisphere, Malley's method on the polar disk",
    ),
    (
        "cosine-concentric",
        "cosine-weighted hemisphere, Malley's method on the concentric disk",
    ),
    ("cosine-power", "cosⁿ θ lobe around the normal (--exponent)"),
    (
        "blinn-phong",
        "Blinn–Phong reflection of ωo at 40° through a cosⁿ half-vector (--exponent)",
    ),
    ("cone", "uniform directions in the cone cos θ ≥ 0.7"),
    (
        "concentric-disk",
        "Shirley–Chiu concentric map to the unit disk",
    ),
    ("triangle-sqrt", "uniform triangle by the square-root map"),
    (
        "triangle-heitz",
        "uniform triangle by Heitz's low-distortion map",
    ),
    (
        "parallelogram",
        "uniform parallelogram (an affine map of the square)",
    ),
    (
        "spherical-triangle",
        "uniform in solid angle over a spherical triangle",
    ),
    (
        "spherical-rectangle",
        "uniform in solid angle over a rectangle's spherical projection",
    ),
    (
        "envmap",
        "an environment map's 2D CDF (--image): luminance × sin θ, rows then columns",
    ),
];

/// Options of `mcrender warp`.
#[derive(Args, Debug)]
pub struct WarpArgs {
    /// The warp to draw (see `--list`).
    #[arg(value_name = "NAME", required_unless_present = "list")]
    pub name: Option<String>,
    /// Print every warp's name with a one-line description, and stop.
    #[arg(long)]
    pub list: bool,
    /// How many sample points to draw, 1 to 16777216 (2²⁴, 256 per pixel
    /// of a point panel).
    #[arg(long, default_value_t = 4096, value_parser = clap::value_parser!(u32).range(1..=MAX_POINTS))]
    pub n: u32,
    /// How many samples the histogram counts.
    #[arg(long, default_value_t = 1 << 20, value_parser = clap::value_parser!(u32).range(1..))]
    pub histogram_samples: u32,
    /// The PNG to write (default `warp-NAME.png`).
    #[arg(long, value_name = "FILE.png")]
    pub out: Option<PathBuf>,
    /// The lobe exponent of `cosine-power` and `blinn-phong`.
    #[arg(long, default_value_t = 20.0)]
    pub exponent: f32,
    /// Seed of the sample stream.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The latitude-longitude image (EXR, HDR, PFM, PNG) of `envmap`, drawn
    /// about its +y axis (the picture's pole; seen from outside, so the
    /// image appears mirrored).
    #[arg(long, value_name = "FILE")]
    pub image: Option<PathBuf>,
}

/// The most points `--n` draws: more only redraw the same pixels of the
/// panels (drawn one point at a time, nothing is kept per point).
const MAX_POINTS: i64 = 1 << 24;

type DirectionPdf = Box<dyn Fn(Vec3) -> f64>;
type PlanePdf = Box<dyn Fn(Vec2) -> f64>;

/// A warp, with the domain its histogram is counted over.
enum Warp {
    /// To directions; the grid is `φ ∈ [0, 2π)` × `cos θ ∈ [z_lo, z_hi]`,
    /// where solid angle is `dφ d(cos θ)`.
    Direction {
        sample: Box<dyn Fn(Vec2) -> Vec3>,
        pdf: DirectionPdf,
        z_lo: f64,
        z_hi: f64,
    },
    /// To points of a plane; the grid is the box `[lo, hi]`.
    Plane {
        sample: Box<dyn Fn(Vec2) -> Vec2>,
        pdf: PlanePdf,
        lo: Vec2,
        hi: Vec2,
    },
}

/// The warp called `name`; `None` when there is none.
fn build(name: &str, exponent: f32, image: Option<&Path>) -> Result<Option<Warp>> {
    if image.is_some() != (name == "envmap") {
        bail!("warp envmap needs --image FILE, and only it takes one");
    }
    let direction = |sample: Box<dyn Fn(Vec2) -> Vec3>, pdf: DirectionPdf, z_lo: f64| {
        Some(Warp::Direction {
            sample,
            pdf,
            z_lo,
            z_hi: 1.0,
        })
    };
    let triangle = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.5, 0.9),
    ];
    let in_triangle = move |p: Vec2| {
        let [a, b, c] = triangle;
        let cross = |o: Vec2, d: Vec2, q: Vec2| (d - o).perp_dot(q - o);
        cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0
    };
    let triangle_density =
        1.0 / (0.5 * (triangle[1] - triangle[0]).perp_dot(triangle[2] - triangle[0])) as f64;
    let to_point = move |b: [f32; 3]| triangle[0] * b[0] + triangle[1] * b[1] + triangle[2] * b[2];
    let warp = match name {
        "uniform-sphere" => direction(
            Box::new(warp::sample_uniform_sphere),
            Box::new(|_| warp::uniform_sphere_pdf().value() as f64),
            -1.0,
        ),
        "uniform-hemisphere" => direction(
            Box::new(warp::sample_uniform_hemisphere),
            Box::new(|w| warp::uniform_hemisphere_pdf(w).value() as f64),
            0.0,
        ),
        "theta-phi" => direction(
            Box::new(warp::sample_theta_phi),
            Box::new(|w| warp::theta_phi_pdf(w).value() as f64),
            0.0,
        ),
        "cosine" => direction(
            Box::new(warp::sample_cosine_hemisphere),
            Box::new(|w| warp::cosine_hemisphere_pdf(w).value() as f64),
            0.0,
        ),
        "cosine-concentric" => direction(
            Box::new(warp::sample_cosine_hemisphere_concentric),
            Box::new(|w| warp::cosine_hemisphere_pdf(w).value() as f64),
            0.0,
        ),
        "cosine-power" => direction(
            Box::new(move |u| warp::sample_cosine_power(u, exponent)),
            Box::new(move |w| warp::cosine_power_pdf(w, exponent).value() as f64),
            0.0,
        ),
        "blinn-phong" => {
            let theta = 40f32.to_radians();
            let wo = Vec3::new(theta.sin(), 0.0, theta.cos());
            direction(
                Box::new(move |u| warp::sample_blinn_phong_reflection(u, wo, exponent)),
                Box::new(move |w| warp::blinn_phong_reflection_pdf(wo, w, exponent).value() as f64),
                -1.0,
            )
        }
        "cone" => {
            const COS_MAX: f32 = 0.7;
            direction(
                Box::new(|u| warp::sample_uniform_cone(u, COS_MAX)),
                Box::new(|w| warp::uniform_cone_pdf(w, COS_MAX).value() as f64),
                0.0,
            )
        }
        "concentric-disk" => Some(Warp::Plane {
            sample: Box::new(warp::sample_concentric_disk),
            pdf: Box::new(|p| warp::concentric_disk_pdf(p).value() as f64),
            lo: Vec2::splat(-1.0),
            hi: Vec2::splat(1.0),
        }),
        "triangle-sqrt" | "triangle-heitz" => {
            let barycentrics = if name == "triangle-sqrt" {
                warp::sample_uniform_triangle
            } else {
                warp::sample_uniform_triangle_heitz
            };
            Some(Warp::Plane {
                sample: Box::new(move |u| to_point(barycentrics(u))),
                pdf: Box::new(move |p| {
                    if in_triangle(p) {
                        triangle_density
                    } else {
                        0.0
                    }
                }),
                lo: Vec2::ZERO,
                hi: Vec2::ONE,
            })
        }
        "parallelogram" => {
            let (e1, e2) = (Vec3::new(0.6, 0.1, 0.0), Vec3::new(0.3, 0.8, 0.0));
            let origin = Vec3::new(0.05, 0.05, 0.0);
            let density = warp::parallelogram_pdf(e1, e2).value() as f64;
            let inside = move |p: Vec2| {
                let u = warp::invert_parallelogram(p.extend(0.0), origin, e1, e2);
                (0.0..=1.0).contains(&u.x) && (0.0..=1.0).contains(&u.y)
            };
            Some(Warp::Plane {
                sample: Box::new(move |u| warp::sample_parallelogram(u, origin, e1, e2).truncate()),
                pdf: Box::new(move |p| if inside(p) { density } else { 0.0 }),
                lo: Vec2::ZERO,
                hi: Vec2::ONE,
            })
        }
        "spherical-triangle" => {
            let [a, b, c] = [
                Vec3::new(0.9, 0.1, 0.5),
                Vec3::new(-0.3, 0.8, 0.6),
                Vec3::new(-0.4, -0.6, 0.4),
            ]
            .map(Vec3::normalize);
            let Some(tri) = warp::SphericalTriangle::from_directions(a, b, c) else {
                bail!("the spherical triangle is degenerate");
            };
            let density = tri.pdf().value() as f64;
            let orientation = a.dot(b.cross(c)).signum();
            let inside = move |w: Vec3| {
                [a.cross(b), b.cross(c), c.cross(a)]
                    .iter()
                    .all(|n| w.dot(*n) * orientation >= 0.0)
            };
            direction(
                Box::new(move |u| tri.sample(u)),
                Box::new(move |w| if inside(w) { density } else { 0.0 }),
                // Every vertex is above the horizon.
                0.0,
            )
        }
        "spherical-rectangle" => {
            let corner = Vec3::new(-0.8, -0.5, 0.6);
            let (ex, ey) = (Vec3::new(1.4, 0.0, 0.0), Vec3::new(0.0, 0.9, 0.0));
            let Some(rect) = warp::SphericalRectangle::new(Vec3::ZERO, corner, ex, ey) else {
                bail!("the spherical rectangle is degenerate");
            };
            let density = rect.pdf().value() as f64;
            let n = ex.cross(ey);
            let inside = move |w: Vec3| {
                let denominator = w.dot(n);
                if denominator.abs() < 1e-12 {
                    return false;
                }
                let t = corner.dot(n) / denominator;
                let q = t * w - corner;
                let (s, r) = (
                    q.dot(ex) / ex.length_squared(),
                    q.dot(ey) / ey.length_squared(),
                );
                t > 0.0 && (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&r)
            };
            direction(
                // The rectangle's sample is a point of it, seen from the origin.
                Box::new(move |u| rect.sample(u).normalize()),
                Box::new(move |w| if inside(w) { density } else { 0.0 }),
                // Every vertex is above the horizon.
                0.0,
            )
        }
        "envmap" => {
            let sampled = EnvmapWarp::read(image.unwrap_or_else(|| Path::new("")))?;
            let density = sampled.clone();
            direction(
                Box::new(move |u| sampled.sample(u)),
                Box::new(move |w| density.pdf(w)),
                -1.0,
            )
        }
        _ => None,
    };
    Ok(warp)
}

/// The `envmap` warp: an environment map's importance sampling (its 2D
/// CDF), the map's +y turned onto the pole `+z`, seen from the origin.
#[derive(Clone)]
pub struct EnvmapWarp(Light);

impl EnvmapWarp {
    /// The warp of the latitude-longitude image at `path`.
    pub fn read(path: &Path) -> Result<Self> {
        let texels = read_image(path).with_context(|| path.display().to_string())?;
        let to_world = Mat3::from_rotation_x(FRAC_PI_2);
        let map = EnvironmentMap::new(texels, 1.0, to_world, &path.display().to_string())
            .map_err(anyhow::Error::msg)?;
        Ok(Self(Light::Environment(map)))
    }

    /// The direction the map's sampling draws for `u` (NaN if none).
    pub fn sample(&self, u: Vec2) -> Vec3 {
        self.0
            .sample(&Self::CENTRE, u, LightSampling::SolidAngle)
            .map_or(Vec3::splat(f32::NAN), |s| s.wi)
    }

    /// Its solid-angle density at `w`.
    pub fn pdf(&self, w: Vec3) -> f64 {
        self.0
            .pdf(&Self::CENTRE, w, None, LightSampling::SolidAngle)
            .value() as f64
    }

    /// Where the map is seen from.
    const CENTRE: LightContext = LightContext {
        position: Vec3::ZERO,
        normal: Vec3::ZERO,
    };
}

/// Cells of the histogram grid, across and up.
const DIRECTION_GRID: (u32, u32) = (64, 32);
const PLANE_GRID: (u32, u32) = (32, 32);
/// Sub-cells per cell side of the pdf's midpoint quadrature; finer for a
/// map, whose pdf jumps at texel edges that the cells do not follow.
const QUADRATURE: u32 = 8;
const MAP_QUADRATURE: u32 = 32;
/// Side of a point panel; the histogram panels are as wide.
const PANEL: u32 = 256;
const MARGIN: u32 = 8;
const GAP: u32 = 16;
const TITLE: u32 = 24;
const WHITE: [u8; 3] = [255, 255, 255];
const GREY: [u8; 3] = [190, 190, 190];
const POINT: [u8; 3] = [20, 40, 160];

/// Width and height of every picture `mcrender warp` writes.
pub const PICTURE_SIZE: (u32, u32) = (
    MARGIN + PANEL + GAP + PANEL + MARGIN,
    TITLE + TITLE + PANEL + TITLE + PANEL + MARGIN,
);

/// Runs `mcrender warp`.
pub fn run(args: &WarpArgs) -> Result<ExitCode> {
    if args.list {
        let width = WARPS.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
        for (name, description) in WARPS {
            println!("{name:width$}  {description}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let name = args.name.as_deref().unwrap_or_default();
    if !(args.exponent.is_finite() && args.exponent >= 0.0) {
        bail!(
            "--exponent must be a finite number ≥ 0, got {}",
            args.exponent
        );
    }
    let Some(warp) = build(name, args.exponent, args.image.as_deref())? else {
        let names: Vec<&str> = WARPS.iter().map(|(n, _)| *n).collect();
        bail!(
            "unknown warp `{name}`; the warps are: {}{}",
            names.join(", "),
            sampling::names::did_you_mean(name, &names)
        );
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("warp-{name}.png")));
    let u = |i: u32| SampleStream::new(args.seed, 0, i).next_2d();
    let (grid, counts, outside, expected) = match &warp {
        Warp::Direction {
            sample,
            pdf,
            z_lo,
            z_hi,
        } => {
            let (nx, ny) = DIRECTION_GRID;
            let (z_lo, z_hi) = (*z_lo, *z_hi);
            let cell = |w: Vec3| {
                let w = w.as_dvec3();
                let phi = w.y.atan2(w.x).rem_euclid(TAU);
                let z = w.z.clamp(-1.0, 1.0);
                grid_cell(phi / TAU, (z - z_lo) / (z_hi - z_lo), nx, ny)
            };
            let (counts, outside) =
                histogram(args.histogram_samples, nx, ny, |i| cell(sample(u(i))));
            let sub = if name == "envmap" {
                MAP_QUADRATURE
            } else {
                QUADRATURE
            };
            let expected = integrate(nx, ny, sub, |s, t| {
                let phi = s * TAU;
                let z = z_lo + t * (z_hi - z_lo);
                let r = (1.0 - z * z).max(0.0).sqrt();
                let w = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
                pdf(w) * TAU * (z_hi - z_lo)
            });
            ((nx, ny), counts, outside, expected)
        }
        Warp::Plane {
            sample,
            pdf,
            lo,
            hi,
        } => {
            let (nx, ny) = PLANE_GRID;
            let (lo, size) = (lo.as_dvec2(), (*hi - *lo).as_dvec2());
            let cell = |p: Vec2| {
                let q = (p.as_dvec2() - lo) / size;
                grid_cell(q.x, q.y, nx, ny)
            };
            let (counts, outside) =
                histogram(args.histogram_samples, nx, ny, |i| cell(sample(u(i))));
            let expected = integrate(nx, ny, QUADRATURE, |s, t| {
                let p = lo + glam::DVec2::new(s, t) * size;
                pdf(p.as_vec2()) * size.x * size.y
            });
            ((nx, ny), counts, outside, expected)
        }
    };
    let total = args.histogram_samples as f64;
    let observed: Vec<f64> = counts.iter().map(|&c| c as f64 / total).collect();
    let mass: f64 = expected.iter().sum();
    let distance = 0.5
        * (observed
            .iter()
            .zip(&expected)
            .map(|(o, e)| (o - e).abs())
            .sum::<f64>()
            + outside as f64 / total
            + (1.0 - mass).abs());
    let picture = draw(args, name, &warp, grid, &observed, &expected)?;
    picture.write_png(&out)?;
    println!(
        "{name}: {} histogram samples ({outside} outside the grid); the pdf integrates to {mass:.4} over the grid; total variation distance {distance:.4}",
        args.histogram_samples
    );
    println!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// The cell of `(s, t)` ∈ [0, 1]² (1 itself in the last cell), or `None` outside.
fn grid_cell(s: f64, t: f64, nx: u32, ny: u32) -> Option<usize> {
    if !(0.0..=1.0).contains(&s) || !(0.0..=1.0).contains(&t) {
        return None;
    }
    let i = ((s * nx as f64) as u32).min(nx - 1);
    let j = ((t * ny as f64) as u32).min(ny - 1);
    Some((j * nx + i) as usize)
}

/// Counts of `samples` draws over the `nx` × `ny` cells (row `j` is `t`'s),
/// and how many fell outside.
fn histogram(
    samples: u32,
    nx: u32,
    ny: u32,
    cell: impl Fn(u32) -> Option<usize>,
) -> (Vec<u64>, u64) {
    let mut counts = vec![0u64; (nx * ny) as usize];
    let mut outside = 0;
    for i in 0..samples {
        match cell(i) {
            Some(c) => counts[c] += 1,
            None => outside += 1,
        }
    }
    (counts, outside)
}

/// The integral of `density(s, t)` over each cell of [0, 1]², by the midpoint
/// rule on `sub`² sub-cells.
fn integrate(nx: u32, ny: u32, sub: u32, density: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    let (n, sub) = (sub, sub as f64);
    let area = 1.0 / (nx as f64 * ny as f64 * sub * sub);
    let mut cells = Vec::with_capacity((nx * ny) as usize);
    for j in 0..ny {
        for i in 0..nx {
            let mut sum = 0.0;
            for b in 0..n {
                for a in 0..n {
                    let s = (i as f64 + (a as f64 + 0.5) / sub) / nx as f64;
                    let t = (j as f64 + (b as f64 + 0.5) / sub) / ny as f64;
                    let d = density(s, t);
                    if d.is_finite() {
                        sum += d;
                    }
                }
            }
            cells.push(sum * area);
        }
    }
    cells
}

/// The whole picture: point panels at the left, histogram over pdf at the right.
fn draw(
    args: &WarpArgs,
    name: &str,
    warp: &Warp,
    (nx, ny): (u32, u32),
    observed: &[f64],
    expected: &[f64],
) -> Result<Picture> {
    let (width, height) = PICTURE_SIZE;
    let mut canvas = Picture::filled(width, height, WHITE);
    let left = MARGIN;
    let right = MARGIN + PANEL + GAP;
    let top = TITLE + TITLE;
    let bottom = top + PANEL + TITLE;
    let mut labels = vec![Label::new(
        format!(
            "{name}: {} points, histogram of {} samples",
            args.n, args.histogram_samples
        ),
        MARGIN as i32,
        4,
        15.0,
    )];
    let u = |i: u32| SampleStream::new(args.seed, 0, i).next_2d();
    match warp {
        Warp::Direction { sample, .. } => {
            let points = || (0..args.n).map(|i| sample(u(i)));
            let lo = Vec2::splat(-1.0);
            let hi = Vec2::splat(1.0);
            let above = points_panel(points().map(|w| Vec2::new(w.x, w.y)), lo, hi, true);
            let side = points_panel(points().map(|w| Vec2::new(w.x, w.z)), lo, hi, true);
            canvas.blit(&above, left, top);
            canvas.blit(&side, left, bottom);
            labels.push(caption("from above (x, y)", left, top));
            labels.push(caption("from the side (x, z)", left, bottom));
            labels.push(caption("histogram over (φ, cos θ)", right, top));
            labels.push(caption("pdf over the same cells", right, bottom));
        }
        Warp::Plane { sample, lo, hi, .. } => {
            let panel = points_panel((0..args.n).map(|i| sample(u(i))), *lo, *hi, false);
            canvas.blit(&panel, left, top);
            labels.push(caption("points in the plane (x, y)", left, top));
            labels.push(caption("histogram over (x, y)", right, top));
            labels.push(caption("pdf over the same cells", right, bottom));
        }
    }
    let hi = observed
        .iter()
        .chain(expected)
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let scale = if hi > 0.0 { 1.0 / hi } else { 0.0 };
    let magnify = PANEL / nx;
    let cells = |values: &[f64]| {
        Picture::from_fn(nx, ny, magnify, |x, y| {
            let v = values[((ny - 1 - y) * nx + x) as usize];
            viridis(v * scale)
        })
    };
    canvas.blit(&cells(observed), right, top);
    canvas.blit(&cells(expected), right, bottom);
    canvas.draw_labels(&labels)?;
    Ok(canvas)
}

/// A `PANEL`-square picture of `points` in the box `[lo, hi]` (`y` up), with
/// a frame, and the unit circle when `circle`.
fn points_panel(points: impl Iterator<Item = Vec2>, lo: Vec2, hi: Vec2, circle: bool) -> Picture {
    let mut panel = Picture::filled(PANEL, PANEL, WHITE);
    let last = (PANEL - 1) as f32;
    for k in 0..PANEL {
        for (x, y) in [(k, 0), (k, PANEL - 1), (0, k), (PANEL - 1, k)] {
            panel.set(x, y, GREY);
        }
    }
    let pixel = |p: Vec2| {
        let q = (p - lo) / (hi - lo);
        ((q.x * last).round(), ((1.0 - q.y) * last).round())
    };
    if circle {
        for k in 0..1024 {
            let a = k as f32 / 1024.0 * std::f32::consts::TAU;
            let (x, y) = pixel(Vec2::new(a.cos(), a.sin()));
            panel.set(x as u32, y as u32, GREY);
        }
    }
    for p in points {
        if !p.is_finite() {
            continue;
        }
        let (x, y) = pixel(p);
        if x < 0.0 || y < 0.0 {
            continue;
        }
        let (x, y) = (x as u32, y as u32);
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            panel.set(x + dx, y + dy, POINT);
        }
    }
    panel
}

/// A panel's caption, just above the panel whose top-left corner is (x, y).
fn caption(text: &str, x: u32, y: u32) -> Label {
    Label::new(text, x as i32, (y - TITLE + 4) as i32, 13.0)
}
