//! The direct-lighting integrator against closed forms, through the whole
//! pipeline (scene description → `World::build` → `Integrator::Direct` →
//! render loop → film), for every strategy (DESIGN.md §1.2, §4.3).
//!
//! Every case is a one-sided diffuse receiver point `p` (albedo ρ, normal `n`)
//! that a camera 5 cm away sees through a 0.2° field of view: the 16 × 16
//! pixels all hit `p` to within 10⁻⁴ m, so their samples are pooled into one
//! estimate of `Lr(p) = ρ/π · E(p)` whose standard error comes from the film's
//! own sums (`PixelStats::variance_of_mean`). The closed forms, in f64:
//!
//! - sphere light of radius r at distance d, cap above the horizon:
//!   `E = π L sin²θmax cos β`, `sin θmax = r/d`, β the angle between `n` and
//!   the direction to the centre (needs β + θmax ≤ π/2);
//! - polygon light (triangle, rectangle): Lambert's formula
//!   `E = (L/2) |Σ_i Θ_i (n · ĝ_i)|`, Θ_i the angle the edge i subtends at `p`,
//!   ĝ_i the unit normal of the plane through `p` and the edge; a polygon that
//!   crosses the horizon is clipped against the tangent plane first;
//! - point light of intensity I: `E = I cos θ / d²` (light strategies only;
//!   direction strategies cannot hit it and give exactly 0);
//! - several lights: the sum;
//! - furnace: a convex diffuse object of albedo ρ under a constant environment
//!   L shows `ρ L` in every pixel.
//!
//! Acceptance, per channel: `|mean − expected| ≤ 4·SE + 1e-6·expected` (the
//! last term only absorbs f32 rounding where an estimator has zero variance,
//! such as cosine sampling in the furnace), and `SE ≤ 3 % of expected`, so
//! that no strategy passes merely by being noisy. Seeds are fixed, so the
//! outcome is deterministic. `cargo test --release -p mcrender-render --test
//! direct_closed_forms -- --nocapture --test-threads 1` prints every estimate.

mod common;

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use glam::{DVec3, Vec3};
use rayon::prelude::*;
use render::bsdf::{Bsdf, Diffuse, Material, Sides};
use render::film::{Film, PixelStats};
use render::integrator::{DirectSettings, Integrator, LightAllocation, Strategy};
use render::light::LightSampling;
use render::light::{ConstantLight, Light, LightContext, PointLight};
use render::renderer::{RenderSettings, render};
use render::scene::{
    CameraDescription, FilmDescription, FilterDescription, Geometry, IntegratorDescription,
    IntegratorKind, MaterialDescription, Rgb, SceneDescription, ShapeDescription,
};
use render::shape::{Parallelogram, Shape, Sphere, TriangleMesh};
use render::world::{LightPick, World};
use sampling::mis::Heuristic;
use sampling::{SampleStream, Sampler, SamplerKind};
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// Film side in pixels: one 16 × 16 tile.
const FILM: u32 = 16;
/// A strategy passes when it is within this many of its own standard errors.
const Z: f64 = 4.0;
/// Relative floor of the tolerance, for f32 rounding of zero-variance estimators.
const FLOOR: f64 = 1e-6;
/// Every estimate must be at least this precise to mean anything.
const MAX_RELATIVE_SE: f64 = 0.03;
/// Samples per strategy and case (times the strategy's cost), whole film.
const SAMPLES: u32 = 1 << 18;

// ---------------------------------------------------------------------------
// Scenes

/// Albedo of every receiver (coloured, so that channels are told apart).
const ALBEDO: [f32; 3] = [0.8, 0.6, 0.4];

fn rgb(c: [f32; 3]) -> Rgb {
    Vec3::from_array(c)
}

/// A scene under construction: material 0 is black (for lights), 1 is the
/// receiver's diffuse albedo.
struct Builder {
    shapes: Vec<ShapeDescription>,
    emitters: Vec<Light>,
    camera: CameraDescription,
}

impl Builder {
    /// A receiver patch 0.2 m wide around `p` facing `n`, and the camera that
    /// looks at `p` from 5 cm in front of it.
    fn receiver(p: Vec3, n: Vec3) -> Self {
        let n = n.normalize();
        let (a, b) = n.any_orthonormal_pair();
        // a × b = n: the front of the rectangle faces n. `p` is off the
        // rectangle's diagonal, so camera rays never graze a triangle edge.
        let (a, b) = if a.cross(b).dot(n) > 0.0 {
            (a, b)
        } else {
            (b, a)
        };
        let size = 0.2;
        let receiver = ShapeDescription {
            name: "receiver".into(),
            geometry: Geometry::Shape(Shape::Parallelogram(Parallelogram {
                corner: p - (a * 0.3 + b * 0.6) * size,
                edge_u: a * size,
                edge_v: b * size,
            })),
            material: 1,
            emission: None,
            flip_normals: false,
        };
        let eye = p + (n + a * 0.25).normalize() * 0.05;
        Self {
            shapes: vec![receiver],
            emitters: Vec::new(),
            camera: common::camera(eye, p, Vec3::ZERO, 0.2),
        }
    }

    fn emitting(mut self, name: &str, geometry: Geometry, radiance: Rgb, flip: bool) -> Self {
        self.shapes.push(ShapeDescription {
            name: name.into(),
            geometry,
            material: 0,
            emission: Some(radiance),
            flip_normals: flip,
        });
        self
    }

    fn sphere(self, center: Vec3, radius: f32, radiance: Rgb) -> Self {
        let geometry = Geometry::Shape(Shape::Sphere(Sphere { center, radius }));
        self.emitting("sphere light", geometry, radiance, false)
    }

    /// A triangle light, front face counter-clockwise (`(b − a) × (c − a)`).
    fn triangle(self, [a, b, c]: [Vec3; 3], radiance: Rgb) -> Self {
        let mesh = TriangleMesh {
            positions: vec![a, b, c],
            normals: None,
            indices: vec![[0, 1, 2]],
        };
        self.emitting("triangle light", Geometry::Mesh(mesh), radiance, false)
    }

    /// A rectangle light, front face `edge_u × edge_v` (the other way if `flip`).
    fn rectangle(self, [corner, edge_u, edge_v]: [Vec3; 3], radiance: Rgb, flip: bool) -> Self {
        let geometry = Geometry::Shape(Shape::Parallelogram(Parallelogram {
            corner,
            edge_u,
            edge_v,
        }));
        self.emitting("rectangle light", geometry, radiance, flip)
    }

    fn point(mut self, position: Vec3, intensity: Rgb) -> Self {
        self.emitters.push(Light::Point(PointLight {
            position,
            intensity,
        }));
        self
    }

    fn build(self) -> SceneDescription {
        let diffuse = |name: &str, reflectance: Rgb| MaterialDescription {
            name: name.into(),
            material: Material::new(Bsdf::Diffuse(Diffuse::new(reflectance)), Sides::FrontOnly),
        };
        SceneDescription {
            source: "direct_closed_forms".into(),
            camera: self.camera,
            film: FilmDescription {
                width: FILM,
                height: FILM,
                filter: FilterDescription::Box,
            },
            spp: 1,
            sampler: sampling::SamplerKind::Independent,
            integrator: IntegratorDescription {
                kind: IntegratorKind::Direct,
                ..Default::default()
            },
            materials: vec![
                diffuse("black", Rgb::ZERO),
                diffuse("receiver", rgb(ALBEDO)),
            ],
            shapes: self.shapes,
            emitters: self.emitters,
        }
    }
}

/// The four corners of the rectangle `[corner, edge_u, edge_v]`, in the
/// counter-clockwise order of its front face (reversed when flipped).
fn corners([corner, eu, ev]: [Vec3; 3], flip: bool) -> Vec<Vec3> {
    let mut polygon = vec![corner, corner + eu, corner + eu + ev, corner + ev];
    if flip {
        polygon.reverse();
    }
    polygon
}

// ---------------------------------------------------------------------------
// Closed forms (f64), irradiance per unit emitted radiance or intensity

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// `π sin²θmax cos β` of a sphere whose cap lies wholly above the horizon.
fn sphere_irradiance(p: Vec3, n: Vec3, center: Vec3, radius: f32) -> f64 {
    let (p, n, c, r) = (d(p), d(n).normalize(), d(center), f64::from(radius));
    let to = c - p;
    let dist = to.length();
    let sin_max = r / dist;
    let cos_beta = n.dot(to) / dist;
    assert!(
        cos_beta.acos() + sin_max.asin() <= PI / 2.0,
        "the cap must lie above the horizon"
    );
    PI * sin_max * sin_max * cos_beta
}

/// Lambert's formula `½ |Σ Θ_i n · ĝ_i|` for the polygon clipped to the upper
/// half-space of (p, n).
fn polygon_irradiance(p: Vec3, n: Vec3, polygon: &[Vec3]) -> f64 {
    let (p, n) = (d(p), d(n).normalize());
    let polygon: Vec<DVec3> = polygon.iter().map(|&v| d(v)).collect();
    let clipped = clip_above(p, n, &polygon);
    let sum: f64 = (0..clipped.len())
        .map(|i| {
            let a = (clipped[i] - p).normalize();
            let b = (clipped[(i + 1) % clipped.len()] - p).normalize();
            let theta = a.dot(b).clamp(-1.0, 1.0).acos();
            theta * n.dot(a.cross(b).normalize())
        })
        .sum();
    0.5 * sum.abs()
}

/// Sutherland–Hodgman against the one plane `(x − p) · n ≥ 0`.
fn clip_above(p: DVec3, n: DVec3, polygon: &[DVec3]) -> Vec<DVec3> {
    let height = |v: DVec3| (v - p).dot(n);
    let mut out = Vec::new();
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let (ha, hb) = (height(a), height(b));
        if ha >= 0.0 {
            out.push(a);
        }
        if (ha >= 0.0) != (hb >= 0.0) {
            out.push(a + (b - a) * (ha / (ha - hb)));
        }
    }
    out
}

/// Whether the front face (counter-clockwise) of the planar polygon faces `p`.
fn faces(p: Vec3, polygon: &[Vec3]) -> bool {
    let front = (polygon[1] - polygon[0]).cross(polygon[2] - polygon[0]);
    (p - polygon[0]).dot(front) > 0.0
}

/// `cos θ / d²` of a point light (zero below the horizon).
fn point_irradiance(p: Vec3, n: Vec3, position: Vec3) -> f64 {
    let to = d(position) - d(p);
    (d(n).normalize().dot(to) / to.length()).max(0.0) / to.length_squared()
}

/// Reflected radiance `ρ/π · E · L` per channel.
fn reflected(irradiance: f64, radiance: Rgb) -> DVec3 {
    d(rgb(ALBEDO)) / PI * irradiance * d(radiance)
}

/// The closed forms themselves, against independent results: the
/// configuration factor from a differential area to a parallel rectangle
/// with one corner straight above it, and a rectangle that the horizon cuts
/// in half.
#[test]
fn lamberts_formula_matches_the_rectangle_configuration_factor() {
    let (a, b, c) = (0.7f64, 1.3f64, 0.9f64);
    let (x, y) = (a / c, b / c);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    let factor = (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * PI);
    let square = [
        Vec3::new(0.0, 0.0, 0.9),
        Vec3::new(0.7, 0.0, 0.9),
        Vec3::new(0.7, 1.3, 0.9),
        Vec3::new(0.0, 1.3, 0.9),
    ];
    let e = polygon_irradiance(Vec3::ZERO, Vec3::Z, &square);
    assert!((e - PI * factor).abs() < 1e-6, "{e} vs {}", PI * factor);
    // A vertical rectangle straddling the horizon counts its upper half only.
    let straddling = [
        Vec3::new(1.0, -0.5, -0.4),
        Vec3::new(1.0, 0.5, -0.4),
        Vec3::new(1.0, 0.5, 0.4),
        Vec3::new(1.0, -0.5, 0.4),
    ];
    let upper = [
        Vec3::new(1.0, -0.5, 0.0),
        Vec3::new(1.0, 0.5, 0.0),
        Vec3::new(1.0, 0.5, 0.4),
        Vec3::new(1.0, -0.5, 0.4),
    ];
    let (full, half) = (
        polygon_irradiance(Vec3::ZERO, Vec3::Z, &straddling),
        polygon_irradiance(Vec3::ZERO, Vec3::Z, &upper),
    );
    assert!(
        half > 0.0 && (full - half).abs() < 1e-12,
        "{full} vs {half}"
    );
}

// ---------------------------------------------------------------------------
// Cases and strategies

/// One scene with the value its pixels must show.
struct Case {
    name: &'static str,
    scene: SceneDescription,
    /// Expected radiance for strategies that sample lights (they see all).
    expected: DVec3,
    /// Expected radiance for direction strategies (they miss point lights).
    expected_direction: DVec3,
    /// Samples per strategy (times its cost), over the whole film.
    samples: u32,
}

/// A strategy and its settings, as a row label.
#[derive(Clone)]
struct Config {
    label: String,
    settings: DirectSettings,
    /// Where the render's numbers come from.
    sampler: SamplerKind,
    /// Multiplier of the case's sample count (the naive strategies need more).
    cost: u32,
}

fn config(
    strategy: Strategy,
    heuristic: Heuristic,
    allocation: LightAllocation,
    pick: LightPick,
) -> Config {
    let mut label = strategy.name().to_string();
    if strategy == Strategy::Mis {
        label += if heuristic == Heuristic::BALANCE {
            " (balance)"
        } else {
            " (power)"
        };
    }
    if strategy.samples_lights() {
        label += &match allocation {
            LightAllocation::PerLight => " per-light".to_string(),
            LightAllocation::Total => format!(" total/{}", pick.name()),
        };
    }
    let cost = match strategy {
        Strategy::UniformHemisphere | Strategy::ThetaPhi => 2,
        _ => 1,
    };
    Config {
        label,
        settings: DirectSettings {
            strategy,
            light_samples: 1,
            bsdf_samples: 1,
            allocation,
            pick,
            heuristic,
            hide_emitters: false,
        },
        sampler: SamplerKind::Independent,
        cost,
    }
}

/// `configs` rendered with `sampler`.
fn with_sampler(configs: Vec<Config>, sampler: SamplerKind) -> Vec<Config> {
    configs
        .into_iter()
        .map(|mut c| {
            c.label += &format!(" [{}]", sampler.name());
            c.sampler = sampler;
            c
        })
        .collect()
}

/// The same configuration with `lights` light and `bsdfs` direction samples
/// per shading point.
fn with_counts(mut c: Config, lights: u32, bsdfs: u32) -> Config {
    c.settings.light_samples = lights;
    c.settings.bsdf_samples = bsdfs;
    c.label += &format!(" {lights}+{bsdfs}");
    c
}

/// Every strategy, MIS with both heuristics; lights picked ∝ power.
fn every_strategy() -> Vec<Config> {
    let light = (LightAllocation::Total, LightPick::Power);
    let mut configs: Vec<Config> = Strategy::ALL
        .iter()
        .filter(|&&s| s != Strategy::Mis)
        .map(|&s| config(s, Heuristic::POWER, light.0, light.1))
        .collect();
    for heuristic in [Heuristic::POWER, Heuristic::BALANCE] {
        configs.push(config(Strategy::Mis, heuristic, light.0, light.1));
    }
    configs
}

/// The light-sampling strategies under every allocation and pick, and MIS
/// with unequal sample counts (which its weights must take into account).
fn every_allocation() -> Vec<Config> {
    let mut configs = Vec::new();
    let strategies = [
        (Strategy::LightArea, Heuristic::POWER),
        (Strategy::LightSolidAngle, Heuristic::POWER),
        (Strategy::Mis, Heuristic::POWER),
        (Strategy::Mis, Heuristic::BALANCE),
    ];
    for (strategy, heuristic) in strategies {
        let per_light = LightAllocation::PerLight;
        configs.push(config(strategy, heuristic, per_light, LightPick::Power));
        for pick in LightPick::ALL {
            configs.push(config(strategy, heuristic, LightAllocation::Total, pick));
        }
    }
    for allocation in [LightAllocation::PerLight, LightAllocation::Total] {
        for heuristic in [Heuristic::POWER, Heuristic::BALANCE] {
            let c = config(Strategy::Mis, heuristic, allocation, LightPick::Uniform);
            configs.push(with_counts(c, 2, 3));
        }
    }
    configs
}

/// The render of `scene` with `settings`: `samples` over the whole film.
fn render_film(
    scene: &SceneDescription,
    settings: DirectSettings,
    sampler: SamplerKind,
    samples: u32,
    seed: u64,
) -> Film {
    let world = World::build(scene).expect("the scene builds");
    let pixels = scene.film.width * scene.film.height;
    let spp = samples.div_ceil(pixels);
    let render_settings = RenderSettings {
        spp,
        first_sample: 0,
        seed,
        sampler: Sampler::new(sampler, spp),
        time_limit: None,
    };
    let cancel = AtomicBool::new(false);
    render(
        &world,
        &Integrator::Direct(settings),
        scene.film.width,
        scene.film.height,
        &render_settings,
        &cancel,
        |_| {},
    )
    .film
}

/// The film's pixels pooled into one: sums and counts add.
fn pooled(film: &Film) -> PixelStats {
    let mut all = PixelStats::default();
    for y in 0..film.height() {
        for x in 0..film.width() {
            all.merge(film.pixel(x, y));
        }
    }
    all
}

/// One estimate against its closed form.
struct Row {
    case: String,
    config: String,
    expected: DVec3,
    mean: DVec3,
    se: DVec3,
    samples: u64,
}

impl Row {
    /// The largest |z| over the channels (0 where the error is within the floor).
    fn z(&self) -> f64 {
        (0..3)
            .map(|c| {
                let err = (self.mean[c] - self.expected[c]).abs();
                if err <= FLOOR * self.expected[c].abs() {
                    0.0
                } else {
                    err / self.se[c]
                }
            })
            .fold(0.0, f64::max)
    }

    fn failures(&self) -> Vec<String> {
        let mut out = Vec::new();
        for c in 0..3 {
            let (e, m, s) = (self.expected[c], self.mean[c], self.se[c]);
            if (m - e).abs() > Z * s + FLOOR * e.abs() {
                out.push(format!(
                    "channel {c}: {m:.7} ± {s:.7}, expected {e:.7} (z = {:.1})",
                    (m - e) / s
                ));
            }
            if s > MAX_RELATIVE_SE * e.abs() {
                out.push(format!(
                    "channel {c}: SE {s:.3e} is over {MAX_RELATIVE_SE} of {e:.6}: not a meaningful test"
                ));
            }
        }
        out
    }
}

fn print_rows(title: &str, rows: &[Row]) {
    println!("\n{title}  (green channel shown; every channel is checked)");
    println!(
        "{:<36} {:<38} {:>10} {:>10} {:>10} {:>5} {:>8}",
        "case", "strategy", "expected", "estimate", "± SE", "|z|", "samples"
    );
    for r in rows {
        println!(
            "{:<36} {:<38} {:>10.6} {:>10.6} {:>10.6} {:>5.2} {:>8}",
            r.case,
            r.config,
            r.expected.y,
            r.mean.y,
            r.se.y,
            r.z(),
            r.samples
        );
    }
}

/// Render every (case, config), in parallel, and check each against its
/// closed form; panics listing every failure.
fn check(title: &str, cases: &[Case], configs: &[Config]) {
    let jobs: Vec<(&Case, &Config)> = cases
        .iter()
        .flat_map(|case| configs.iter().map(move |c| (case, c)))
        .collect();
    let rows: Vec<Row> = jobs
        .par_iter()
        .enumerate()
        .map(|(i, &(case, config))| {
            let samples = case.samples * config.cost;
            let film = render_film(
                &case.scene,
                config.settings,
                config.sampler,
                samples,
                1000 + i as u64,
            );
            let stats = pooled(&film);
            let expected = if config.settings.strategy.samples_lights() {
                case.expected
            } else {
                case.expected_direction
            };
            Row {
                case: case.name.to_string(),
                config: config.label.clone(),
                expected,
                mean: stats.mean(),
                se: stats.variance_of_mean().map(f64::sqrt),
                samples: stats.count,
            }
        })
        .collect();
    print_rows(title, &rows);
    let failures: Vec<String> = rows
        .iter()
        .flat_map(|r| {
            r.failures()
                .into_iter()
                .map(move |f| format!("{} / {}: {f}", r.case, r.config))
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------
// 1. Sphere lights

const SPHERE_L: [f32; 3] = [4.0, 6.0, 8.0];

fn sphere_case(name: &'static str, p: Vec3, n: Vec3, center: Vec3, radius: f32) -> Case {
    let radiance = rgb(SPHERE_L);
    let expected = reflected(sphere_irradiance(p, n, center, radius), radiance);
    Case {
        name,
        scene: Builder::receiver(p, n)
            .sphere(center, radius, radiance)
            .build(),
        expected,
        expected_direction: expected,
        samples: SAMPLES,
    }
}

fn sphere_cases() -> Vec<Case> {
    // Straight above: sin θmax = 0.25.
    let above = Vec3::new(0.0, 0.0, 3.0);
    // Off to the side: β = 50°, sin θmax = 0.24 (θmax ≈ 13.9°).
    let beta = 50f32.to_radians();
    let aside = Vec3::new(beta.sin(), 0.0, beta.cos()) * 2.5;
    // A tilted receiver, the light at β = 70° from its normal with θmax ≈
    // 14.5°: the cap's rim comes within 5.5° of the horizon.
    let n = Vec3::new(0.3, -0.5, 1.0).normalize();
    let (t, _) = n.any_orthonormal_pair();
    let beta = 70f32.to_radians();
    let p = Vec3::new(0.4, -0.2, 0.1);
    let tilted = p + (n * beta.cos() + t * beta.sin()) * 2.0;
    vec![
        sphere_case(
            "sphere above (sin θmax 0.25)",
            Vec3::ZERO,
            Vec3::Z,
            above,
            0.75,
        ),
        sphere_case("sphere aside (β 50°)", Vec3::ZERO, Vec3::Z, aside, 0.6),
        sphere_case("sphere, tilted receiver (β 70°)", p, n, tilted, 0.5),
    ]
}

#[test]
fn sphere_lights_match_the_cap_formula_for_every_strategy() {
    let title = "sphere lights: ρ L sin²θmax cos β";
    check(title, &sphere_cases(), &every_strategy());
}

// ---------------------------------------------------------------------------
// 2. Polygon lights

const POLYGON_L: [f32; 3] = [3.0, 2.0, 1.5];

/// A case with one polygon light; `polygon` is its outline, front face
/// counter-clockwise, which must face `p`.
fn polygon_case(name: &'static str, p: Vec3, n: Vec3, builder: Builder, polygon: &[Vec3]) -> Case {
    assert!(
        faces(p, polygon),
        "{name}: the light must face the receiver"
    );
    let expected = reflected(polygon_irradiance(p, n, polygon), rgb(POLYGON_L));
    Case {
        name,
        scene: builder.build(),
        expected,
        expected_direction: expected,
        samples: SAMPLES,
    }
}

fn triangle_case(name: &'static str, p: Vec3, n: Vec3, tri: [Vec3; 3]) -> Case {
    let builder = Builder::receiver(p, n).triangle(tri, rgb(POLYGON_L));
    polygon_case(name, p, n, builder, &tri)
}

/// A rectangle light `[corner, edge_u, edge_v]`; with `flip` its front is
/// `edge_v × edge_u` (Mitsuba's `flip_normals`).
fn rectangle_case(name: &'static str, p: Vec3, n: Vec3, rect: [Vec3; 3], flip: bool) -> Case {
    let builder = Builder::receiver(p, n).rectangle(rect, rgb(POLYGON_L), flip);
    polygon_case(name, p, n, builder, &corners(rect, flip))
}

fn polygon_cases() -> Vec<Case> {
    let (p, n) = (Vec3::ZERO, Vec3::Z);
    // A 0.8 × 0.6 rectangle up and to the side, tilted 30° about x, its
    // front (edge_u × edge_v) facing down towards the receiver.
    let tilt = 30f32.to_radians();
    let oblique = [
        Vec3::new(-1.2, 0.3, 1.1),
        Vec3::new(0.0, tilt.cos(), tilt.sin()) * 0.6,
        Vec3::new(0.8, 0.0, 0.0),
    ];
    // A 1.2 × 1 rectangle that a tilted receiver's horizon cuts; its front is
    // flipped, so that edge_u × edge_v faces away from the receiver.
    let n_tilted = Vec3::new(0.2, 0.1, 1.0).normalize();
    let straddling = [
        Vec3::new(-0.9, -0.5, -0.4),
        Vec3::new(-0.1, 0.0, 1.2),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let triangle_oblique = [
        Vec3::new(1.0, 0.5, 1.5),
        Vec3::new(0.2, 1.2, 1.3),
        Vec3::new(1.4, 1.1, 0.6),
    ];
    let triangle_straddling = [
        Vec3::new(1.0, -0.6, -0.5),
        Vec3::new(1.2, 0.4, 1.0),
        Vec3::new(0.6, 0.7, 0.8),
    ];
    vec![
        triangle_case("triangle, oblique", p, n, triangle_oblique),
        rectangle_case("rectangle, oblique", p, n, oblique, false),
        triangle_case("triangle across the horizon", p, n, triangle_straddling),
        rectangle_case(
            "rectangle across horizon, flipped",
            p,
            n_tilted,
            straddling,
            true,
        ),
    ]
}

#[test]
fn polygon_lights_match_lamberts_formula_for_every_strategy() {
    let title = "polygon lights: Lambert's formula (clipped at the horizon)";
    check(title, &polygon_cases(), &every_strategy());
}

/// The estimators stay unbiased under the stratified and Sobol samplers: a
/// representative subset (sphere above and aside, the oblique triangle and the
/// rectangle clipped at the horizon; cosine, BSDF, both light strategies and
/// MIS; and MIS with 2 + 3 samples, which spreads its samples over several
/// dimension blocks). The film's standard error assumes independent samples;
/// within a stratified or Sobol pixel they are negatively correlated, so it
/// overestimates the true error and the test is conservative for them.
#[test]
fn closed_forms_hold_under_every_sampler() {
    let light = (LightAllocation::Total, LightPick::Power);
    let mut subset: Vec<Config> = [
        Strategy::Cosine,
        Strategy::Bsdf,
        Strategy::LightArea,
        Strategy::LightSolidAngle,
        Strategy::Mis,
    ]
    .into_iter()
    .map(|s| config(s, Heuristic::POWER, light.0, light.1))
    .collect();
    let c = config(Strategy::Mis, Heuristic::POWER, light.0, LightPick::Uniform);
    subset.push(with_counts(c, 2, 3));
    // Two sphere lights, the oblique triangle and the clipped rectangle.
    let mut cases: Vec<Case> = sphere_cases().into_iter().take(2).collect();
    let polygons = polygon_cases().into_iter().enumerate();
    cases.extend(polygons.filter(|(i, _)| *i == 0 || *i == 3).map(|(_, c)| c));
    for sampler in [SamplerKind::Stratified, SamplerKind::Sobol] {
        let title = format!("sphere and polygon lights, {} sampler", sampler.name());
        check(&title, &cases, &with_sampler(subset.clone(), sampler));
    }
}

// ---------------------------------------------------------------------------
// 3. Furnace

#[test]
fn furnace_shows_albedo_times_environment_at_every_pixel() {
    let radiance = rgb([0.5, 1.0, 2.0]);
    let mut scene = Builder::receiver(Vec3::ZERO, Vec3::Z).build();
    // A unit sphere seen from 4 m through 10°: every pixel (corners at
    // 7.1° off axis) lies inside its 14.5° angular radius.
    scene.shapes = vec![ShapeDescription {
        name: "ball".into(),
        geometry: Geometry::Shape(Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        })),
        material: 1,
        emission: None,
        flip_normals: false,
    }];
    scene.emitters = vec![Light::Constant(ConstantLight { radiance })];
    let eye = Vec3::new(1.0, 2.0, 3.5).normalize() * 4.0;
    scene.camera = common::camera(eye, Vec3::ZERO, Vec3::ZERO, 10.0);
    let expected = d(rgb(ALBEDO)) * d(radiance);
    let case = Case {
        name: "furnace, unit sphere",
        scene,
        expected,
        expected_direction: expected,
        samples: 1 << 16,
    };
    check(
        "furnace: ρ L",
        std::slice::from_ref(&case),
        &every_strategy(),
    );
    // And pixel by pixel (256 samples each): every pixel channel within a
    // Šidák-corrected bound (α = 1e-3 over the 768 of them, |z| ≤ 4.5) of
    // its own standard error.
    let z = sidak_z(1e-3, (FILM * FILM * 3) as usize);
    let configs = every_strategy();
    let failures: Vec<String> = configs
        .par_iter()
        .flat_map_iter(|config| {
            let film = render_film(&case.scene, config.settings, config.sampler, 1 << 16, 7);
            let mut failures = Vec::new();
            for (x, y) in (0..FILM).flat_map(|y| (0..FILM).map(move |x| (x, y))) {
                let p = film.pixel(x, y);
                let (m, v) = (p.mean(), p.variance_of_mean());
                for c in 0..3 {
                    let tol = z * v[c].sqrt() + FLOOR * expected[c];
                    if (m[c] - expected[c]).abs() > tol {
                        failures.push(format!(
                            "{}: pixel ({x}, {y}) channel {c}: {} ± {}, expected {}",
                            config.label,
                            m[c],
                            v[c].sqrt(),
                            expected[c]
                        ));
                    }
                }
            }
            failures
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The |z| of a two-sided test at level α, Šidák-corrected over `tests`.
fn sidak_z(alpha: f64, tests: usize) -> f64 {
    let per_test = 1.0 - (1.0 - alpha).powf(1.0 / tests as f64);
    Normal::standard().inverse_cdf(1.0 - per_test / 2.0)
}

// ---------------------------------------------------------------------------
// 4. Several lights, 5. point light

/// Sphere, rectangle, triangle and point light of different powers, none in
/// another's way as seen from the origin.
fn several_lights() -> Case {
    let (p, n) = (Vec3::ZERO, Vec3::Z);
    let l_sphere = rgb([6.0, 5.0, 4.0]);
    let l_rect = rgb([1.0, 1.5, 2.0]);
    let l_tri = rgb([8.0, 8.0, 8.0]);
    let intensity = rgb([2.0, 1.0, 0.5]);
    let (center, radius) = (Vec3::new(0.0, 0.0, 3.0), 0.5);
    let rect = [
        Vec3::new(1.5, -0.5, 1.2),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.5, 0.0, -0.5),
    ];
    let tri = [
        Vec3::new(-0.3, -1.5, 0.9),
        Vec3::new(0.1, -1.3, 1.6),
        Vec3::new(0.5, -1.4, 1.0),
    ];
    let light = Vec3::new(-1.0, 1.0, 1.5);
    assert!(faces(p, &corners(rect, false)) && faces(p, &tri));
    let areas = reflected(sphere_irradiance(p, n, center, radius), l_sphere)
        + reflected(polygon_irradiance(p, n, &corners(rect, false)), l_rect)
        + reflected(polygon_irradiance(p, n, &tri), l_tri);
    let point = reflected(point_irradiance(p, n, light), intensity);
    let scene = Builder::receiver(p, n)
        .sphere(center, radius, l_sphere)
        .rectangle(rect, l_rect, false)
        .triangle(tri, l_tri)
        .point(light, intensity)
        .build();
    Case {
        name: "sphere + rect + triangle + point",
        scene,
        expected: areas + point,
        expected_direction: areas,
        samples: SAMPLES / 2,
    }
}

#[test]
fn several_lights_sum_under_every_allocation_and_pick() {
    let case = several_lights();
    let mut configs = every_allocation();
    // The direction strategies see the area lights only.
    let directions = every_strategy().into_iter();
    configs.extend(directions.filter(|c| !c.settings.strategy.samples_lights()));
    let title = "several lights: the sum of the closed forms (point light: light strategies only)";
    check(title, std::slice::from_ref(&case), &configs);
}

#[test]
fn point_light_is_seen_by_light_strategies_only() {
    let (p, n) = (Vec3::new(0.2, 0.1, 0.0), Vec3::Z);
    let light = Vec3::new(1.0, -0.5, 2.0);
    let intensity = rgb([3.0, 2.0, 1.0]);
    let case = Case {
        name: "point light",
        scene: Builder::receiver(p, n).point(light, intensity).build(),
        expected: reflected(point_irradiance(p, n, light), intensity),
        expected_direction: DVec3::ZERO,
        samples: 1 << 12,
    };
    let title = "point light: I cos θ / d² · ρ/π (direction strategies: 0)";
    check(title, std::slice::from_ref(&case), &every_strategy());
}

// ---------------------------------------------------------------------------
// 6. The standard error is right

/// K = 32 independent renders (seeds): the spread of their means must match
/// the mean of their estimated standard errors. For normal means of true
/// standard error σ, (K − 1) s²/σ² ~ χ²(K − 1), so s/σ lies in
/// [√(q(α/2)/(K−1)), √(q(1−α/2)/(K−1))] but with probability α; with α = 1e-4
/// that band is [0.545, 1.518]. The estimated SEs, each from 16384 samples,
/// are precise to about 1 %, negligible next to the band. A variance of the
/// mean that forgot to divide by n (a ratio of 1/128) or divided by n twice
/// (128), or samples correlated within a render, fall far outside.
#[test]
fn estimated_standard_errors_match_the_spread_of_independent_renders() {
    const K: usize = 32;
    const ALPHA: f64 = 1e-4;
    let chi2 = ChiSquared::new((K - 1) as f64).unwrap();
    let low = (chi2.inverse_cdf(ALPHA / 2.0) / (K - 1) as f64).sqrt();
    let high = (chi2.inverse_cdf(1.0 - ALPHA / 2.0) / (K - 1) as f64).sqrt();
    let case = &sphere_cases()[1];
    let light = (LightAllocation::Total, LightPick::Power);
    for strategy in [Strategy::LightArea, Strategy::UniformHemisphere] {
        let c = config(strategy, Heuristic::POWER, light.0, light.1);
        let stats: Vec<PixelStats> = (0..K as u64)
            .into_par_iter()
            .map(|seed| {
                pooled(&render_film(
                    &case.scene,
                    c.settings,
                    c.sampler,
                    1 << 14,
                    50_000 + seed,
                ))
            })
            .collect();
        for ch in 0..3 {
            let means: Vec<f64> = stats.iter().map(|s| s.mean()[ch]).collect();
            let grand = means.iter().sum::<f64>() / K as f64;
            let squares: f64 = means.iter().map(|m| (m - grand).powi(2)).sum();
            let spread = (squares / (K - 1) as f64).sqrt();
            let se: f64 = stats
                .iter()
                .map(|s| s.variance_of_mean()[ch].sqrt())
                .sum::<f64>()
                / K as f64;
            let ratio = spread / se;
            println!(
                "{} channel {ch}: spread of {K} means {spread:.4e}, mean estimated SE {se:.4e}, \
                 ratio {ratio:.3} (band [{low:.3}, {high:.3}])",
                c.label
            );
            assert!(
                (low..=high).contains(&ratio),
                "{}: ratio {ratio} outside [{low}, {high}]",
                c.label
            );
        }
    }
}

// ---------------------------------------------------------------------------
// 7. Ranking

/// On the small sphere light straight above, sampling its cone beats sampling
/// its area (half of whose points face away) and the hemisphere (which rarely
/// hits it), at equal sample counts. The measured per-sample variances differ
/// by factors of about 10⁴ and 10⁵; the asserted margin is 10.
#[test]
fn cone_sampling_has_the_lowest_variance_on_a_small_sphere() {
    let case = &sphere_cases()[0];
    let variance = |strategy| {
        let light = (LightAllocation::Total, LightPick::Power);
        let c = config(strategy, Heuristic::POWER, light.0, light.1);
        let s = pooled(&render_film(
            &case.scene,
            c.settings,
            c.sampler,
            1 << 16,
            99,
        ));
        s.variance_of_mean().y * s.count as f64
    };
    let [cone, area, hemisphere] = [
        Strategy::LightSolidAngle,
        Strategy::LightArea,
        Strategy::UniformHemisphere,
    ]
    .map(variance);
    println!(
        "per-sample variance, green: light-solid-angle {cone:.4e}, light-area {area:.4e}, \
         uniform-hemisphere {hemisphere:.4e}"
    );
    assert!(cone * 10.0 < area, "cone {cone} vs area {area}");
    assert!(
        cone * 10.0 < hemisphere,
        "cone {cone} vs hemisphere {hemisphere}"
    );
}

// ---------------------------------------------------------------------------
// Shadow rays towards a light never hit the light itself

/// Light samples near a sphere light's silhouette arrive at grazing angles:
/// a shadow ray that leaves the offset origin along the direction from the
/// unoffset point passes beside the sampled point and, at grazing incidence,
/// meets the sphere well before it (about 1.8·10⁻⁴ of the cone here, a bias
/// of the same relative size). Nothing but the light is in the scene, so no
/// visible light sample may be occluded.
#[test]
fn shadow_rays_to_a_sphere_light_are_not_blocked_by_the_light_itself() {
    let case = &sphere_cases()[0];
    let world = World::build(&case.scene).expect("the scene builds");
    let hit = world
        .intersect(Vec3::new(0.0, 0.0, 0.05), -Vec3::Z, 1.0)
        .expect("the receiver");
    let light = world.lights()[0];
    for sampling in [LightSampling::SolidAngle, LightSampling::Area] {
        let (mut visible, mut blocked) = (0u32, 0u32);
        for i in 0..1 << 20 {
            let u = SampleStream::new(3, 0, i).next_2d();
            let ctx = LightContext {
                position: hit.position,
            };
            let Some(s) = light.sample(&ctx, u, sampling) else {
                continue;
            };
            if s.radiance == Rgb::ZERO {
                continue;
            }
            visible += 1;
            if !world.unoccluded(&hit, s.wi, s.distance) {
                blocked += 1;
            }
        }
        // A point exactly on the silhouette can still be lost to its own
        // rounding (1 in 393001 here); the bug lost 1 in 6600.
        println!("{sampling:?}: {blocked} of {visible} visible light samples blocked");
        assert!(visible > 1 << 18);
        assert!(
            blocked * 100_000 <= visible,
            "{sampling:?}: {blocked} of {visible} visible light samples blocked"
        );
    }
}
