//! The direct-lighting integrator against closed forms, through the whole
//! pipeline (scene description → `World::build` → `Integrator::Direct` →
//! render loop → film), for every strategy (DESIGN.md §1.2, §4.3), with the
//! power to see a bias of 0.5 %.
//!
//! Every case is a receiver point `p` (normal `n`) that a camera 5 cm away
//! sees through a 0.2° field of view: the 16 × 16 pixels all hit `p` to
//! within 10⁻⁴ m, and each pixel's mean is an independent estimate of the
//! reflected radiance there — under the Sobol sampler an independently
//! scrambled (Owen) quasi-Monte Carlo estimate, under the others an
//! independent Monte Carlo one. The test's estimate is the mean of the 256
//! pixel means and its standard error their spread / 16 (the spread of
//! independent replicates: right for every sampler, where the film's own
//! per-pixel variance is only an upper bound under stratified and Sobol
//! sampling). The closed forms, in f64:
//!
//! - sphere light of radius r at distance d, cap above the horizon:
//!   `E = π L sin²θmax cos β`, `sin θmax = r/d`, β the angle between `n` and
//!   the direction to the centre (needs β + θmax ≤ π/2);
//! - polygon light (triangle, rectangle): Lambert's formula
//!   `E = (L/2) |Σ_i Θ_i (n · ĝ_i)|`, Θ_i the angle the edge i subtends at `p`,
//!   ĝ_i the unit normal of the plane through `p` and the edge; a polygon that
//!   crosses the horizon is clipped against the tangent plane first;
//! - disk (ellipse) light: Lambert's formula on its outline as a 4096-gon
//!   (relative error ~ 10⁻⁷);
//! - point light of intensity I: `E = I cos θ / d²` (light strategies only;
//!   direction strategies cannot hit it and give exactly 0);
//! - several lights: the sum; a two-sided receiver seen and lit from its
//!   back: the front's formula about −n; a one-sided one from the back: 0;
//! - furnace: a convex diffuse object of albedo ρ under a constant environment
//!   L shows `ρ L` in every pixel;
//! - a glossy (Blinn-Phong) receiver under a sphere or a rectangle light, or a
//!   constant environment: `∫ fr(ωo, ωi) L cos θi dωi` by Gauss–Legendre
//!   quadrature of the BSDF's formula (written out here, not `eval`) over the
//!   light's cone, its area or the hemisphere.
//!
//! Acceptance, per channel: `|mean − expected| ≤ t·SE + 10⁻⁵·expected` with
//! t the Student-t quantile (255 degrees of freedom) Šidák-corrected over
//! [`TESTS`] tests at a family-wise false-alarm rate [`FAMILY_ALPHA`] (the
//! floor absorbs f32 rounding where an estimator has almost no variance),
//! and `SE ≤ 0.5 % / (t + 1.28)` of expected: then a relative bias of 0.5 %
//! fails the test with probability ≥ 90 %. Each render doubles its samples
//! per pixel until it is that precise (at most [`MAX_SPP`]); seeds are fixed,
//! so the outcome is deterministic. `cargo test --release -p mcrender-render
//! --test direct_closed_forms -- --nocapture --test-threads 1` prints every
//! estimate with the bias it detects.

mod common;

use std::f64::consts::PI;
use std::sync::OnceLock;

use glam::{DVec3, Mat3, Vec3};
use rayon::prelude::*;
use render::bsdf::{Bsdf, Diffuse, Material, Phong, Sides};
use render::film::{Film, PixelStats};
use render::image_io::Image;
use render::integrator::{
    DirectSettings, DirectionSampler, Integrator, LightAllocation, PathSettings, RisSettings,
    RisSource, Strategy,
};
use render::light::{
    ConstantLight, DirectionalLight, EnvironmentMap, Light, LightContext, LightSampling,
    PointLight, SpotLight,
};
use render::scene::{
    CameraDescription, FilmDescription, FilterDescription, Geometry, IntegratorDescription,
    IntegratorKind, MaterialDescription, Rgb, SceneDescription, ShapeDescription,
};
use render::shape::{Disk, Parallelogram, Shape, Sphere, TriangleMesh};
use render::world::{LightPick, World};
use sampling::mis::Heuristic;
use sampling::{SampleStream, Sampler, SamplerKind};
use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};

use common::gauss_legendre;

/// Film side in pixels: one 16 × 16 tile, 256 independent replicates.
const FILM: u32 = 16;
/// The family-wise false-alarm rate of the file's bias tests.
const FAMILY_ALPHA: f64 = 0.01;
/// An upper bound on the per-channel bias tests of this file (cases ×
/// configurations × 3), over which the threshold is Šidák-corrected.
const TESTS: usize = 800;
/// The relative bias every test detects with probability ≥ [`POWER`]
/// (except the ones of plain Monte Carlo, [`closed_forms_hold_under_every_sampler`]).
const DETECTABLE_BIAS: f64 = 0.005;
/// The probability of detecting [`DETECTABLE_BIAS`].
const POWER: f64 = 0.9;
/// Relative floor of the tolerance, for f32 rounding of near-zero-variance
/// estimators (light sampling of a small sphere: its deviation is ~10⁻⁶).
const FLOOR: f64 = 1e-5;
/// The most samples per pixel a render may double to.
const MAX_SPP: u32 = 1 << 15;

// ---------------------------------------------------------------------------
// Scenes

/// Albedo of every diffuse receiver (coloured, so that channels are told apart).
const ALBEDO: [f32; 3] = [0.8, 0.6, 0.4];

fn rgb(c: [f32; 3]) -> Rgb {
    Vec3::from_array(c)
}

/// A scene under construction: material 0 is black (for lights), 1 the
/// receiver's.
struct Builder {
    shapes: Vec<ShapeDescription>,
    emitters: Vec<Light>,
    camera: CameraDescription,
    receiver: Material,
}

impl Builder {
    /// A diffuse receiver patch 0.2 m wide around `p` facing `n`, and the
    /// camera that looks at `p` from 5 cm away, 14° off the normal.
    fn receiver(p: Vec3, n: Vec3) -> Self {
        Self::seen_at(p, n, 14.0)
    }

    /// [`Builder::receiver`] with the camera `view_degrees` off the normal.
    fn seen_at(p: Vec3, n: Vec3, view_degrees: f32) -> Self {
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
        let view = view_degrees.to_radians();
        let eye = p + (n * view.cos() + a * view.sin()) * 0.05;
        Self {
            shapes: vec![receiver],
            emitters: Vec::new(),
            camera: common::camera(eye, p, Vec3::ZERO, 0.2),
            receiver: Material::one_sided(Bsdf::Diffuse(Diffuse::new(rgb(ALBEDO)))),
        }
    }

    /// The receiver's material replaced.
    fn with_material(mut self, material: Material) -> Self {
        self.receiver = material;
        self
    }

    /// The unit direction from the receiver point `p` to the camera.
    fn view(&self, p: Vec3) -> DVec3 {
        (d(self.camera.to_world.transform_point3(Vec3::ZERO)) - d(p)).normalize()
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

    /// An elliptical disk light `center + x·u + y·v`, front face `u × v`.
    fn disk(self, [center, axis_u, axis_v]: [Vec3; 3], radiance: Rgb) -> Self {
        let geometry = Geometry::Shape(Shape::Disk(Disk {
            center,
            axis_u,
            axis_v,
        }));
        self.emitting("disk light", geometry, radiance, false)
    }

    fn point(mut self, position: Vec3, intensity: Rgb) -> Self {
        self.emitters.push(Light::Point(PointLight {
            position,
            intensity,
        }));
        self
    }

    fn light(mut self, light: Light) -> Self {
        self.emitters.push(light);
        self
    }

    fn environment(mut self, radiance: Rgb) -> Self {
        self.emitters
            .push(Light::Constant(ConstantLight { radiance }));
        self
    }

    fn build(self) -> SceneDescription {
        let named = |name: &str, material: Material| MaterialDescription {
            name: name.into(),
            material,
        };
        SceneDescription {
            source: "direct_closed_forms".into(),
            camera: self.camera,
            film: FilmDescription::new(FILM, FILM, FilterDescription::Box),
            spp: 1,
            sampler: SamplerKind::Independent,
            integrator: IntegratorDescription {
                kind: IntegratorKind::Direct,
                ..Default::default()
            },
            materials: vec![
                named(
                    "black",
                    Material::one_sided(Bsdf::Diffuse(Diffuse::new(Rgb::ZERO))),
                ),
                named("receiver", self.receiver),
            ],
            shapes: self.shapes,
            emitters: self.emitters,
            warnings: Vec::new(),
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

/// The outline of the ellipse `[center, u, v]` as a counter-clockwise
/// `n`-gon (about its front `u × v`).
fn ellipse_outline([center, u, v]: [Vec3; 3], n: usize) -> Vec<Vec3> {
    (0..n)
        .map(|i| {
            let phi = std::f64::consts::TAU * i as f64 / n as f64;
            let p = d(center) + d(u) * phi.cos() + d(v) * phi.sin();
            p.as_vec3()
        })
        .collect()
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

/// Reflected radiance `ρ/π · E · L` per channel of the diffuse receiver.
fn reflected(irradiance: f64, radiance: Rgb) -> DVec3 {
    d(rgb(ALBEDO)) / PI * irradiance * d(radiance)
}

/// The normalised Blinn-Phong BSDF, written out (DESIGN.md §1.4):
/// `kd/π + ks (m + 8)/(8π) cos^m θh`, for unit `wo`, `wi` about the unit normal `n`.
#[derive(Clone, Copy)]
struct PhongFormula {
    kd: DVec3,
    ks: DVec3,
    m: f64,
}

impl PhongFormula {
    fn fr(&self, n: DVec3, wo: DVec3, wi: DVec3) -> DVec3 {
        if n.dot(wo) <= 0.0 || n.dot(wi) <= 0.0 {
            return DVec3::ZERO;
        }
        let cos_h = n.dot((wo + wi).normalize()).max(0.0);
        self.kd / PI + self.ks * ((self.m + 8.0) / (8.0 * PI) * cos_h.powf(self.m))
    }

    fn material(&self, sides: Sides) -> Material {
        let (kd, ks) = (self.kd.as_vec3(), self.ks.as_vec3());
        Material::new(Bsdf::Phong(Phong::new(kd, ks, self.m as f32)), sides)
    }

    /// `∫ fr L cos θi dωi` over the cone to a sphere light (wholly above the
    /// horizon), by Gauss–Legendre in (cos θ, φ) about the cone's axis.
    fn reflected_from_sphere(
        &self,
        p: Vec3,
        n: Vec3,
        wo: DVec3,
        center: Vec3,
        radius: f32,
    ) -> DVec3 {
        let (p, n) = (d(p), d(n).normalize());
        let to = d(center) - p;
        let axis = to.normalize();
        let cos_max = (1.0 - (f64::from(radius) / to.length()).powi(2)).sqrt();
        let (t, b) = axis.any_orthonormal_pair();
        let mut sum = DVec3::ZERO;
        for (cos_theta, wc) in gauss_legendre(96, cos_max, 1.0) {
            let sin_theta = (1.0 - cos_theta * cos_theta).sqrt();
            for (phi, wp) in gauss_legendre(192, 0.0, 2.0 * PI) {
                let wi = axis * cos_theta + (t * phi.cos() + b * phi.sin()) * sin_theta;
                sum += self.fr(n, wo, wi) * n.dot(wi).max(0.0) * (wc * wp);
            }
        }
        sum
    }

    /// `∫ fr L cos θi dωi` over a rectangle light `[corner, u, v]` facing
    /// `p`: `dω = |cos θq| A / d² ds dt`, by Gauss–Legendre in (s, t).
    fn reflected_from_rectangle(
        &self,
        p: Vec3,
        n: Vec3,
        wo: DVec3,
        [corner, u, v]: [Vec3; 3],
    ) -> DVec3 {
        let (p, n, u, v) = (d(p), d(n).normalize(), d(u), d(v));
        let normal = u.cross(v);
        let area = normal.length();
        let nodes = gauss_legendre(128, 0.0, 1.0);
        let mut sum = DVec3::ZERO;
        for &(s, ws) in &nodes {
            for &(t, wt) in &nodes {
                let to = d(corner) + u * s + v * t - p;
                let dist2 = to.length_squared();
                let wi = to / dist2.sqrt();
                let cos_q = (normal.dot(wi) / area).abs();
                let jacobian = cos_q * area / dist2;
                sum += self.fr(n, wo, wi) * n.dot(wi).max(0.0) * (jacobian * ws * wt);
            }
        }
        sum
    }

    /// The directional albedo `∫ fr cos θi dωi` over the hemisphere of `n`.
    fn albedo(&self, n: DVec3, wo: DVec3) -> DVec3 {
        let (t, b) = n.any_orthonormal_pair();
        let mut sum = DVec3::ZERO;
        // Panels in cos θ, the lobe's peak resolved by the finer ones near 1.
        let panels = [0.0, 0.5, 0.8, 0.9, 0.95, 0.98, 0.99, 0.995, 1.0];
        for w in panels.windows(2) {
            for (cos_theta, wc) in gauss_legendre(48, w[0], w[1]) {
                let sin_theta = (1.0 - cos_theta * cos_theta).sqrt();
                for (phi, wp) in gauss_legendre(256, 0.0, 2.0 * PI) {
                    let wi = n * cos_theta + (t * phi.cos() + b * phi.sin()) * sin_theta;
                    sum += self.fr(n, wo, wi) * cos_theta * (wc * wp);
                }
            }
        }
        sum
    }
}

/// The closed forms themselves, against independent results: the
/// configuration factor from a differential area to a parallel rectangle
/// with one corner straight above it, a rectangle that the horizon cuts in
/// half, a disk straight above (`E = π r²/(r² + h²)`), and the quadratures:
/// Lambertian `fr` over a sphere and a rectangle reproduces the diffuse
/// closed forms, and a white Lambertian's albedo is 1.
#[test]
fn the_closed_forms_match_independent_results() {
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
    // A disk of radius 0.6 at height 1.5 facing down.
    let disk = [Vec3::new(0.0, 0.0, 1.5), Vec3::Y * 0.6, Vec3::X * 0.6];
    let e = polygon_irradiance(Vec3::ZERO, Vec3::Z, &ellipse_outline(disk, 4096));
    let exact = PI * 0.36 / (0.36 + 2.25);
    assert!((e / exact - 1.0).abs() < 1e-6, "{e} vs {exact}");
    // Quadratures of a Lambertian (ks = 0, kd = 1) against the closed forms.
    let lambert = PhongFormula {
        kd: DVec3::ONE,
        ks: DVec3::ZERO,
        m: 1.0,
    };
    let wo = DVec3::Z;
    let (center, radius) = (Vec3::new(0.5, 0.2, 2.5), 0.6);
    let sphere = lambert
        .reflected_from_sphere(Vec3::ZERO, Vec3::Z, wo, center, radius)
        .x;
    let exact = sphere_irradiance(Vec3::ZERO, Vec3::Z, center, radius) / PI;
    assert!((sphere / exact - 1.0).abs() < 1e-9, "{sphere} vs {exact}");
    let rect = [
        Vec3::new(0.0, 0.0, 0.9),
        Vec3::new(0.0, 1.3, 0.0),
        Vec3::new(0.7, 0.0, 0.0),
    ];
    let quadrature = lambert
        .reflected_from_rectangle(Vec3::ZERO, Vec3::Z, wo, rect)
        .x;
    assert!(
        (quadrature / factor - 1.0).abs() < 1e-8,
        "{quadrature} vs {factor}"
    );
    let albedo = lambert.albedo(DVec3::Z, wo).x;
    assert!((albedo - 1.0).abs() < 1e-9, "{albedo}");
}

// ---------------------------------------------------------------------------
// Cases and strategies

/// One scene with the value its pixels must show.
struct Case {
    name: &'static str,
    scene: SceneDescription,
    /// Whether the receiver is diffuse, where `bsdf` draws exactly the
    /// samples of `cosine`: its renders would repeat cosine's to the bit, and
    /// are left out (the stratified and independent ones keep them).
    diffuse: bool,
    /// Expected radiance for strategies that sample lights (they see all).
    expected: DVec3,
    /// Expected radiance for direction strategies (they miss point lights).
    expected_direction: DVec3,
}

/// A strategy and its settings, as a row label.
#[derive(Clone)]
struct Config {
    label: String,
    settings: DirectSettings,
    /// The path tracer with these settings instead of the direct integrator.
    path: Option<PathSettings>,
    /// Where the render's numbers come from.
    sampler: SamplerKind,
    /// Samples per pixel of the first render (doubled until precise).
    spp: u32,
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
    if strategy == Strategy::Ris {
        let ris = RisSettings::default();
        label += &format!(" ({} × {})", ris.candidates, ris.source.name());
    }
    if strategy.samples_lights() {
        label += &match allocation {
            LightAllocation::PerLight => " per-light".to_string(),
            LightAllocation::Total => format!(" total/{}", pick.name()),
        };
    }
    // Where a render usually ends up (the doubling only adds the rest).
    let spp = if strategy.samples_lights() { 64 } else { 1024 };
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
            ris: RisSettings::default(),
        },
        path: None,
        sampler: SamplerKind::Sobol,
        spp,
    }
}

impl Config {
    /// The integrator it renders with.
    fn integrator(&self) -> Integrator {
        match self.path {
            Some(path) => Integrator::Path(path),
            None => Integrator::Direct(self.settings),
        }
    }

    /// Whether it samples lights, and so sees point lights.
    fn samples_lights(&self) -> bool {
        match self.path {
            Some(path) => path.nee,
            None => self.settings.strategy.samples_lights(),
        }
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
    // Pure resampling: light and BSDF candidates, no BSDF sample beside.
    let mixture = with_ris(
        config(Strategy::Ris, Heuristic::POWER, light.0, light.1),
        5,
        RisSource::Mis,
    );
    configs.push(with_counts(mixture, 1, 0));
    configs
}

/// `ris` with `candidates` candidates from `source`.
fn with_ris(mut c: Config, candidates: u32, source: RisSource) -> Config {
    c.settings.ris = RisSettings { candidates, source };
    c.label = format!("ris ({candidates} × {})", source.name());
    c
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

/// The render of `scene` with `integrator`: samples `first .. first + spp`
/// of every pixel.
fn render_film(
    world: &World,
    integrator: &Integrator,
    sampler: SamplerKind,
    (first, spp): (u32, u32),
    seed: u64,
) -> Film {
    common::render_sampled(
        world,
        integrator,
        (FILM, FILM),
        spp,
        first,
        seed,
        Sampler::new(sampler, first + spp),
    )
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

/// The mean of the pixel means and its standard error, from their spread.
fn replicates(film: &Film) -> (DVec3, DVec3) {
    let means: Vec<DVec3> = (0..film.height())
        .flat_map(|y| (0..film.width()).map(move |x| (x, y)))
        .map(|(x, y)| film.pixel(x, y).mean())
        .collect();
    let n = means.len() as f64;
    let grand = means.iter().copied().sum::<DVec3>() / n;
    let squares = means
        .iter()
        .map(|&m| (m - grand) * (m - grand))
        .sum::<DVec3>();
    (grand, (squares / (n - 1.0) / n).map(f64::sqrt))
}

/// The acceptance threshold t of every test and the quantile of [`POWER`]
/// (module documentation): a test whose relative SE is at most
/// `bias / (t + quantile)` detects a relative bias `bias` with probability
/// [`POWER`].
fn thresholds() -> (f64, f64) {
    static THRESHOLDS: OnceLock<(f64, f64)> = OnceLock::new();
    *THRESHOLDS.get_or_init(|| {
        let per_test = 1.0 - (1.0 - FAMILY_ALPHA).powf(1.0 / TESTS as f64);
        let replicates = f64::from(FILM * FILM);
        let t = StudentsT::new(0.0, 1.0, replicates - 1.0).unwrap();
        let threshold = t.inverse_cdf(1.0 - per_test / 2.0);
        let quantile = statrs::distribution::Normal::standard().inverse_cdf(POWER);
        (threshold, quantile)
    })
}

/// The largest relative SE of a test that must detect a relative `bias`.
fn max_relative_se(bias: f64) -> f64 {
    let (threshold, quantile) = thresholds();
    bias / (threshold + quantile)
}

/// One estimate against its closed form.
struct Row {
    case: String,
    config: String,
    expected: DVec3,
    mean: DVec3,
    se: DVec3,
    spp: u32,
    /// The relative bias the test must detect.
    bias: f64,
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

    /// The smallest relative bias the test detects with probability [`POWER`].
    fn detectable(&self) -> f64 {
        let (threshold, quantile) = thresholds();
        (0..3)
            .filter(|&c| self.expected[c] != 0.0)
            .map(|c| (threshold + quantile) * self.se[c] / self.expected[c].abs())
            .fold(0.0, f64::max)
    }

    fn failures(&self) -> Vec<String> {
        let (threshold, _) = thresholds();
        let max_se = max_relative_se(self.bias);
        let mut out = Vec::new();
        for c in 0..3 {
            let (e, m, s) = (self.expected[c], self.mean[c], self.se[c]);
            if (m - e).abs() > threshold * s + FLOOR * e.abs() {
                out.push(format!(
                    "channel {c}: {m:.7} ± {s:.7}, expected {e:.7} (z = {:.1})",
                    (m - e) / s
                ));
            }
            if s > max_se * e.abs() {
                out.push(format!(
                    "channel {c}: SE {s:.3e} is over {max_se:.2e} of {e:.6} at {} spp: it \
                     cannot see a bias of {}",
                    self.spp, self.bias
                ));
            }
        }
        out
    }
}

fn print_rows(title: &str, rows: &[Row]) {
    println!("\n{title}  (green channel shown; every channel is checked)");
    println!(
        "{:<36} {:<38} {:>10} {:>10} {:>10} {:>5} {:>8} {:>7}",
        "case", "strategy", "expected", "estimate", "± SE", "|z|", "spp", "detects"
    );
    for r in rows {
        println!(
            "{:<36} {:<38} {:>10.6} {:>10.6} {:>10.7} {:>5.2} {:>8} {:>6.3}%",
            r.case,
            r.config,
            r.expected.y,
            r.mean.y,
            r.se.y,
            r.z(),
            r.spp,
            100.0 * r.detectable()
        );
    }
}

/// The estimate of `case` with `config`: a first render, then more samples
/// (merged: samples 0..n, then n..m, …) until the standard error is small
/// enough to see a relative `bias`, or [`MAX_SPP`]. Each addition aims at
/// the spp where the error would reach its bound if it fell as N^−¾ (the
/// rate of scrambled Sobol points on these integrands; plain Monte Carlo,
/// N^−½, takes a further round). The stratified sampler lays its strata
/// over a fixed spp, so it renders once.
fn estimate(case: &Case, config: &Config, bias: f64, seed: u64) -> Row {
    let expected = if config.samples_lights() {
        case.expected
    } else {
        case.expected_direction
    };
    let max_se = max_relative_se(bias);
    let world = World::build(&case.scene).expect("the scene builds");
    let integrator = config.integrator();
    let render = |range| render_film(&world, &integrator, config.sampler, range, seed);
    let mut spp = config.spp;
    let mut film = render((0, spp));
    loop {
        let (mean, se) = replicates(&film);
        let precise = (0..3).all(|c| se[c] <= max_se * expected[c].abs());
        if precise || spp >= MAX_SPP || config.sampler == SamplerKind::Stratified {
            return Row {
                case: case.name.to_string(),
                config: config.label.clone(),
                expected,
                mean,
                se,
                spp,
                bias,
            };
        }
        let ratio = (0..3)
            .map(|c| se[c] / (max_se * expected[c].abs()))
            .fold(1.0, f64::max);
        let target = (f64::from(spp) * 1.1 * ratio.powf(4.0 / 3.0)).ceil() as u32;
        let next = target.clamp(spp + spp / 2, MAX_SPP);
        film.merge(&render((spp, next - spp)))
            .expect("films of one size");
        spp = next;
    }
}

/// Render every (case, config), in parallel, and check each against its
/// closed form with the power to see a 0.5 % bias; panics listing every failure.
fn check(title: &str, cases: &[Case], configs: &[Config]) {
    check_detecting(title, cases, configs, DETECTABLE_BIAS);
}

/// Whether `config` can estimate `case` at all: `light-area` is refused
/// under a light at infinity, which has no area
/// ([`DirectSettings::applicability`]; tested in `tests/envmap.rs`).
fn applicable(case: &Case, config: &Config) -> bool {
    config.path.is_some()
        || config.settings.strategy != Strategy::LightArea
        || !case.scene.emitters.iter().any(Light::is_infinite)
}

/// [`check`], each test detecting a relative `bias`.
fn check_detecting(title: &str, cases: &[Case], configs: &[Config], bias: f64) {
    let mut jobs: Vec<(&Case, &Config)> = cases
        .iter()
        .flat_map(|case| configs.iter().map(move |c| (case, c)))
        .filter(|(case, c)| {
            !(case.diffuse
                && c.path.is_none()
                && c.settings.strategy == Strategy::Bsdf
                && c.sampler == SamplerKind::Sobol)
        })
        .filter(|(case, c)| applicable(case, c))
        .collect();
    // The longest first: each render is one tile, one thread; a long one
    // left for last would run alone.
    jobs.sort_by_key(|(_, c)| std::cmp::Reverse(c.spp));
    let rows: Vec<Row> = jobs
        .par_iter()
        .enumerate()
        .map(|(i, &(case, config))| estimate(case, config, bias, 1000 + i as u64))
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
        diffuse: true,
        expected,
        expected_direction: expected,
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
// 2. Polygon and disk lights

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
        diffuse: true,
        expected,
        expected_direction: expected,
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

/// An elliptical disk light `[center, u, v]` (front `u × v`).
fn disk_case(name: &'static str, p: Vec3, n: Vec3, disk: [Vec3; 3]) -> Case {
    let builder = Builder::receiver(p, n).disk(disk, rgb(POLYGON_L));
    polygon_case(name, p, n, builder, &ellipse_outline(disk, 4096))
}

fn polygon_cases() -> Vec<Case> {
    let (p, n) = (Vec3::ZERO, Vec3::Z);
    // A 1.2 × 0.9 rectangle up and to the side, tilted 30° about x, its
    // front (edge_u × edge_v) facing down towards the receiver.
    let tilt = 30f32.to_radians();
    let oblique = [
        Vec3::new(-1.2, 0.3, 1.1),
        Vec3::new(0.0, tilt.cos(), tilt.sin()) * 0.9,
        Vec3::new(1.2, 0.0, 0.0),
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
        Vec3::new(1.0, -1.0, -0.5),
        Vec3::new(1.2, 0.6, 1.2),
        Vec3::new(0.5, 1.0, 0.9),
    ];
    // A 0.5 × 0.3 ellipse above and aside, tilted towards the receiver; and
    // a round one, 0.4 m across, standing across a tilted receiver's horizon.
    let disk_tilted = [
        Vec3::new(0.6, 0.3, 1.4),
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::new(0.25, 0.0, -0.15),
    ];
    let disk_straddling = [
        Vec3::new(-1.0, 0.3, 0.3),
        Vec3::new(0.0, 0.0, 0.7),
        Vec3::new(0.0, -0.7, 0.0),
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
        disk_case("ellipse, tilted", p, n, disk_tilted),
        disk_case("disk across the horizon", p, n_tilted, disk_straddling),
    ]
}

#[test]
fn polygon_and_disk_lights_match_lamberts_formula_for_every_strategy() {
    let title = "polygon and disk lights: Lambert's formula (clipped at the horizon)";
    check(title, &polygon_cases(), &every_strategy());
}

/// The estimators stay unbiased under the stratified and independent
/// samplers (the other tests run Sobol): a representative subset (sphere
/// above and aside, the oblique triangle, the rectangle clipped at the
/// horizon and the tilted ellipse; cosine, BSDF, both light strategies and
/// MIS; and MIS with 2 + 3 samples, which spreads its samples over several
/// dimension blocks). The budget is smaller: 1 % under the stratified
/// sampler, 3 % under plain Monte Carlo (the independent sampler), whose
/// direction strategies would need ~10⁸ samples per estimate to see 0.5 %.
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
    let mut cases: Vec<Case> = sphere_cases().into_iter().take(2).collect();
    let polygons = polygon_cases().into_iter().enumerate();
    cases.extend(
        polygons
            .filter(|(i, _)| [0, 3, 4].contains(i))
            .map(|(_, c)| c),
    );
    for (sampler, bias, light_spp, direction_spp) in [
        (SamplerKind::Stratified, 0.01, 1 << 8, 1 << 12),
        (SamplerKind::Independent, 0.03, 1 << 8, 1 << 12),
    ] {
        let mut configs = with_sampler(subset.clone(), sampler);
        for c in &mut configs {
            c.spp = if c.settings.strategy.samples_lights() {
                light_spp
            } else {
                direction_spp
            };
        }
        let title = format!(
            "sphere, polygon and disk lights, {} sampler",
            sampler.name()
        );
        check_detecting(&title, &cases, &configs, bias);
    }
}

// ---------------------------------------------------------------------------
// 3. Glossy and two-sided receivers

/// A glossy receiver: kd + ks ≤ 1, exponent 20 (a lobe about 25° wide).
const GLOSSY: PhongFormula = PhongFormula {
    kd: DVec3::new(0.3, 0.2, 0.1),
    ks: DVec3::new(0.5, 0.6, 0.7),
    m: 20.0,
};

/// A sharper one, exponent 150.
const SHINY: PhongFormula = PhongFormula {
    kd: DVec3::new(0.05, 0.1, 0.05),
    ks: DVec3::new(0.8, 0.7, 0.9),
    m: 150.0,
};

/// The direction `degrees` from the mirror direction of `wo` about `n`
/// towards `n`, in the plane of incidence (negative: away from `n`).
fn from_mirror(n: Vec3, wo: DVec3, degrees: f32) -> Vec3 {
    let n = d(n);
    let mirror = 2.0 * n.dot(wo) * n - wo;
    let towards = (n - n.dot(mirror) * mirror).normalize();
    let r = f64::from(degrees).to_radians();
    (mirror * r.cos() + towards * r.sin()).as_vec3()
}

fn glossy_cases() -> Vec<Case> {
    let (p, n) = (Vec3::ZERO, Vec3::Z);
    let l = rgb(SPHERE_L);
    // A sphere light `offset` degrees from the mirror direction of the
    // camera's, `distance` away.
    let sphere_case = |name, phong: PhongFormula, view: f32, offset: f32, distance: f32, radius| {
        let builder = Builder::seen_at(p, n, view).with_material(phong.material(Sides::FrontOnly));
        let wo = builder.view(p);
        let center = p + from_mirror(n, wo, offset) * distance;
        let expected = phong.reflected_from_sphere(p, n, wo, center, radius) * d(l);
        Case {
            name,
            scene: builder.sphere(center, radius, l).build(),
            diffuse: false,
            expected,
            expected_direction: expected,
        }
    };
    // A 1 × 0.8 rectangle light facing the receiver, its centre `offset`
    // degrees from the mirror direction, 2 m away.
    let rect_case = |name, phong: PhongFormula, view: f32, offset: f32| {
        let builder = Builder::seen_at(p, n, view).with_material(phong.material(Sides::FrontOnly));
        let wo = builder.view(p);
        let center = p + from_mirror(n, wo, offset) * 2.0;
        let toward = -center.normalize();
        let (u, v) = toward.any_orthonormal_pair();
        let (u, v) = if u.cross(v).dot(toward) > 0.0 {
            (u, v)
        } else {
            (v, u)
        };
        let rect = [center - u * 0.5 - v * 0.4, u, v * 0.8];
        let expected = phong.reflected_from_rectangle(p, n, wo, rect) * d(rgb(POLYGON_L));
        assert!(faces(p, &corners(rect, false)));
        Case {
            name,
            scene: builder.rectangle(rect, rgb(POLYGON_L), false).build(),
            diffuse: false,
            expected,
            expected_direction: expected,
        }
    };
    // Cameras 40° and 60° off the normal; lights at the mirror direction,
    // beside it, and well off the lobe (towards the camera's side).
    vec![
        sphere_case(
            "glossy m 20, sphere at the mirror",
            GLOSSY,
            40.0,
            0.0,
            2.5,
            0.4,
        ),
        sphere_case(
            "glossy m 20, sphere beside the lobe",
            GLOSSY,
            40.0,
            30.0,
            2.0,
            0.7,
        ),
        sphere_case(
            "shiny m 150, sphere near the mirror",
            SHINY,
            40.0,
            3.0,
            3.0,
            0.3,
        ),
        rect_case("glossy m 20, rectangle near the mirror", GLOSSY, 40.0, 5.0),
        rect_case("shiny m 150, rectangle near the mirror", SHINY, 60.0, 4.0),
    ]
}

/// The strategies whose estimates depend on the BSDF beyond its value:
/// its own sampling, and the light strategies and MIS that weigh its pdf
/// (uniform, θ/φ and cosine sampling of a glossy lobe are the diffuse
/// cases' code with another `eval`, and would need 10⁷ samples each).
fn glossy_strategies() -> Vec<Config> {
    every_strategy()
        .into_iter()
        .filter(|c| c.settings.strategy.samples_lights() || c.settings.strategy == Strategy::Bsdf)
        .collect()
}

#[test]
fn glossy_receivers_match_the_quadrature_for_bsdf_light_and_mis_sampling() {
    let title = "Blinn-Phong receivers: ∫ fr L cos θ dω by quadrature";
    check(title, &glossy_cases(), &glossy_strategies());
}

/// The path tracer's variants (Mitsuba's `path` and the teaching knobs):
/// next-event estimation on (the BSDF's bounces weighted against it by
/// MIS) or off, bounces by the BSDF or ∝ cos θ, and NEE by solid angle, by
/// area or either. In the scenes of this file every bounce from the
/// receiver meets a black light or nothing, so the path tracer at any
/// depth shows the direct light of the closed forms: NEE with MIS at a
/// glossy vertex, against the quadrature.
fn path_configs() -> Vec<Config> {
    let base = PathSettings::new(-1, 5);
    let variants = [
        ("path", base),
        ("path, NEE off", PathSettings { nee: false, ..base }),
        (
            "path, cosine bounces",
            PathSettings {
                bounce: DirectionSampler::Cosine,
                ..base
            },
        ),
        (
            "path, NEE by area",
            PathSettings {
                light_sampling: LightSampling::Area,
                ..base
            },
        ),
        (
            "path, NEE by solid angle",
            PathSettings {
                light_sampling: LightSampling::SolidAngle,
                ..base
            },
        ),
        (
            "path, NEE by RIS (4 × light)",
            PathSettings {
                nee_ris: Some(RisSettings::default()),
                ..base
            },
        ),
        (
            "path, NEE by RIS (3 × mis)",
            PathSettings {
                nee_ris: Some(RisSettings {
                    candidates: 3,
                    source: RisSource::Mis,
                }),
                ..base
            },
        ),
    ];
    variants
        .into_iter()
        .map(|(label, path)| {
            let mut c = config(
                Strategy::Mis,
                Heuristic::POWER,
                LightAllocation::Total,
                LightPick::Power,
            );
            c.label = label.into();
            c.path = Some(path);
            c.spp = if path.nee { 64 } else { 1024 };
            c
        })
        .collect()
}

#[test]
fn the_path_tracer_on_glossy_and_diffuse_receivers_matches_the_closed_forms() {
    let mut cases = glossy_cases();
    cases.extend(sphere_cases().into_iter().take(2));
    cases.push(several_lights());
    check(
        "path tracer: direct light of glossy and diffuse receivers",
        &cases,
        &path_configs(),
    );
}

/// A glossy plane under a constant environment L reflects `L · a(θo)`, its
/// directional albedo `∫ fr cos θi dωi` (quadrature); diffuse, the furnace's ρL.
fn glossy_furnace_cases() -> Vec<Case> {
    let l = rgb([0.5, 1.0, 2.0]);
    let (p, n) = (Vec3::ZERO, Vec3::Z);
    let case = |name, phong: PhongFormula, view: f32| {
        let builder = Builder::seen_at(p, n, view).with_material(phong.material(Sides::FrontOnly));
        let expected = phong.albedo(DVec3::Z, builder.view(p)) * d(l);
        Case {
            name,
            scene: builder.environment(l).build(),
            diffuse: false,
            expected,
            expected_direction: expected,
        }
    };
    vec![
        case("glossy furnace m 20 at 14°", GLOSSY, 14.0),
        case("glossy furnace m 20 at 70°", GLOSSY, 70.0),
        case("shiny furnace m 150 at 45°", SHINY, 45.0),
    ]
}

#[test]
fn glossy_planes_under_an_environment_reflect_their_albedo() {
    let title = "Blinn-Phong under a constant environment: L · a(θo)";
    check(title, &glossy_furnace_cases(), &glossy_strategies());
}

/// A two-sided receiver seen and lit from its back reflects as from its
/// front about −n (diffuse, and Blinn-Phong whose lobe needs the mirrored
/// directions); a one-sided one is black from the back.
#[test]
fn two_sided_receivers_reflect_from_the_back_and_one_sided_ones_do_not() {
    let p = Vec3::ZERO;
    let back = -Vec3::Z;
    let center = Vec3::new(0.3, -0.2, -2.5);
    let radius = 0.6;
    let l = rgb(SPHERE_L);
    // The receiver faces +z; the camera and the light are below it.
    let diffuse = Material::new(Bsdf::Diffuse(Diffuse::new(rgb(ALBEDO))), Sides::Both);
    let builder = |material| {
        let mut b = Builder::seen_at(p, back, 30.0).with_material(material);
        // Turn the patch to face +z (its back towards the camera).
        if let Geometry::Shape(Shape::Parallelogram(patch)) = &mut b.shapes[0].geometry {
            std::mem::swap(&mut patch.edge_u, &mut patch.edge_v);
            patch.corner = p - (patch.edge_u * 0.3 + patch.edge_v * 0.6);
        }
        b
    };
    let b = builder(diffuse);
    let expected = reflected(sphere_irradiance(p, back, center, radius), l);
    let two_sided = Case {
        name: "two-sided diffuse, from the back",
        scene: b.sphere(center, radius, l).build(),
        diffuse: true,
        expected,
        expected_direction: expected,
    };
    let b = builder(GLOSSY.material(Sides::Both));
    let wo = b.view(p);
    // The light at the mirror direction, for the lobe.
    let center = p + from_mirror(back, wo, 0.0) * 2.5;
    let expected = GLOSSY.reflected_from_sphere(p, back, wo, center, radius) * d(l);
    let glossy = Case {
        name: "two-sided glossy, from the back",
        scene: b.sphere(center, radius, l).build(),
        diffuse: false,
        expected,
        expected_direction: expected,
    };
    check(
        "two-sided diffuse from the back",
        &[two_sided],
        &every_strategy(),
    );
    check(
        "two-sided glossy from the back",
        &[glossy],
        &glossy_strategies(),
    );
    // One-sided: exactly black, every strategy.
    let one_sided = builder(Material::one_sided(Bsdf::Diffuse(Diffuse::new(rgb(
        ALBEDO,
    )))))
    .sphere(center, radius, l)
    .build();
    let world = World::build(&one_sided).expect("the scene builds");
    for c in every_strategy() {
        let film = render_film(&world, &c.integrator(), c.sampler, (0, 16), 3);
        assert_eq!(pooled(&film).mean(), DVec3::ZERO, "{}", c.label);
    }
}

// ---------------------------------------------------------------------------
// 4. Furnace

#[test]
fn furnace_shows_albedo_times_environment_at_every_pixel() {
    let radiance = rgb([0.5, 1.0, 2.0]);
    furnace(
        "furnace, unit sphere",
        Light::Constant(ConstantLight { radiance }),
        radiance,
    );
}

/// The furnace under an environment map of constant texels, turned: its
/// samples come from the 2D CDF over the map's patches, and only a density
/// that matches them (the Jacobian 2π² sin θ included) gives ρ L.
#[test]
fn furnace_under_a_constant_environment_map_shows_albedo_times_its_radiance() {
    let radiance = rgb([1.5, 1.0, 0.5]);
    let image = Image::from_fn(16, 8, |_, _| radiance);
    let to_world = Mat3::from_rotation_y(0.7) * Mat3::from_rotation_x(0.4);
    let map = EnvironmentMap::new(image, 1.0, to_world, "constant map").expect("a valid map");
    furnace(
        "furnace, constant envmap",
        Light::Environment(map),
        radiance,
    );
}

/// A unit sphere of albedo ρ lit only by `light`, an environment of radiance
/// `radiance` in every direction: every applicable strategy gives ρ L, in
/// the image mean and at every pixel.
fn furnace(name: &'static str, light: Light, radiance: Rgb) {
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
    scene.emitters = vec![light];
    let eye = Vec3::new(1.0, 2.0, 3.5).normalize() * 4.0;
    scene.camera = common::camera(eye, Vec3::ZERO, Vec3::ZERO, 10.0);
    let expected = d(rgb(ALBEDO)) * d(radiance);
    let case = Case {
        name,
        scene,
        diffuse: true,
        expected,
        expected_direction: expected,
    };
    check(
        "furnace: ρ L",
        std::slice::from_ref(&case),
        &every_strategy(),
    );
    // And pixel by pixel (256 samples each, independent sampler): every
    // pixel channel within a Šidák-corrected bound (α = 1e-3 over the 768
    // of them, |z| ≤ 4.5) of its own standard error.
    let z = common::sidak_z(1e-3, (FILM * FILM * 3) as usize);
    let world = World::build(&case.scene).expect("the scene builds");
    let failures: Vec<String> = every_strategy()
        .par_iter()
        .filter(|config| applicable(&case, config))
        .flat_map_iter(|config| {
            let film = render_film(
                &world,
                &config.integrator(),
                SamplerKind::Independent,
                (0, 256),
                7,
            );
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

// ---------------------------------------------------------------------------
// 5. Several lights, 6. point light

/// Sphere, rectangle, triangle, disk and point light of different powers,
/// none in another's way as seen from the origin.
fn several_lights() -> Case {
    let (p, n) = (Vec3::ZERO, Vec3::Z);
    let l_sphere = rgb([6.0, 5.0, 4.0]);
    let l_rect = rgb([1.0, 1.5, 2.0]);
    let l_tri = rgb([8.0, 8.0, 8.0]);
    let l_disk = rgb(POLYGON_L);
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
    let disk = [
        Vec3::new(-1.4, 0.6, 1.2),
        Vec3::new(0.0, 0.3, 0.0),
        Vec3::new(0.2, 0.0, 0.2),
    ];
    let light = Vec3::new(-1.0, 1.0, 1.5);
    let disk_outline = ellipse_outline(disk, 4096);
    assert!(faces(p, &corners(rect, false)) && faces(p, &tri) && faces(p, &disk_outline));
    let areas = reflected(sphere_irradiance(p, n, center, radius), l_sphere)
        + reflected(polygon_irradiance(p, n, &corners(rect, false)), l_rect)
        + reflected(polygon_irradiance(p, n, &tri), l_tri)
        + reflected(polygon_irradiance(p, n, &disk_outline), l_disk);
    let point = reflected(point_irradiance(p, n, light), intensity);
    let scene = Builder::receiver(p, n)
        .sphere(center, radius, l_sphere)
        .rectangle(rect, l_rect, false)
        .triangle(tri, l_tri)
        .disk(disk, l_disk)
        .point(light, intensity)
        .build();
    Case {
        name: "sphere + rect + triangle + disk + point",
        scene,
        diffuse: true,
        expected: areas + point,
        expected_direction: areas,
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
        diffuse: true,
        expected: reflected(point_irradiance(p, n, light), intensity),
        expected_direction: DVec3::ZERO,
    };
    let title = "point light: I cos θ / d² · ρ/π (direction strategies: 0)";
    check(title, std::slice::from_ref(&case), &every_strategy());
}

#[test]
fn spot_and_directional_lights_are_seen_by_light_strategies_only() {
    // Mitsuba's spot: I f(θ) cos θ / d², f linear in the angle between the
    // beam (15°) and the cutoff (20°); the receiver at 17.5° off the axis
    // (f = ½). Mitsuba's directional: E cos θ.
    let (p, n) = (
        Vec3::new(0.2, 0.1, 0.0),
        Vec3::new(0.1, 0.0, 1.0).normalize(),
    );
    let position = Vec3::new(0.2, 0.1, 2.0);
    // The light is straight above p; its axis leans 17.5° away.
    let angle = 17.5f64.to_radians();
    let axis = DVec3::new(angle.sin(), 0.0, -angle.cos());
    let intensity = rgb([3.0, 2.0, 1.0]);
    let spot = SpotLight {
        position,
        axis: axis.as_vec3(),
        intensity,
        beam_width: 15f32.to_radians(),
        cutoff_angle: 20f32.to_radians(),
    };
    let to_p = (d(p) - d(position)).normalize();
    let theta = to_p.dot(axis).acos();
    let falloff = (20f64.to_radians() - theta) / (5f64.to_radians());
    assert!((falloff - 0.5).abs() < 1e-6, "{falloff}");
    let direction = Vec3::new(-0.3, 0.2, -1.0).normalize();
    let irradiance = rgb([0.5, 1.0, 2.0]);
    let cos = f64::from(-direction.dot(n));
    let cases = [
        Case {
            name: "spot light",
            scene: Builder::receiver(p, n).light(Light::Spot(spot)).build(),
            diffuse: true,
            expected: reflected(point_irradiance(p, n, position) * falloff, intensity),
            expected_direction: DVec3::ZERO,
        },
        Case {
            name: "directional light",
            scene: Builder::receiver(p, n)
                .light(Light::Directional(DirectionalLight {
                    direction,
                    irradiance,
                }))
                .build(),
            diffuse: true,
            expected: reflected(cos, irradiance),
            expected_direction: DVec3::ZERO,
        },
    ];
    let title = "spot I f cos θ / d², directional E cos θ, · ρ/π (direction strategies: 0)";
    check(title, &cases, &every_strategy());
    // Both at once under every allocation and pick: the light BVH holds the
    // spot by its cone and keeps the directional light beside the tree.
    let both = Case {
        name: "spot and directional lights",
        scene: Builder::receiver(p, n)
            .light(Light::Spot(spot))
            .light(Light::Directional(DirectionalLight {
                direction,
                irradiance,
            }))
            .build(),
        diffuse: true,
        expected: reflected(point_irradiance(p, n, position) * falloff, intensity)
            + reflected(cos, irradiance),
        expected_direction: DVec3::ZERO,
    };
    check(
        "spot + directional, every pick",
        &[both],
        &every_allocation(),
    );
}

// ---------------------------------------------------------------------------
// 7. A receiver whose pixels see different points, under every sampler

/// A diffuse floor under a sphere light, seen obliquely through 40°: every
/// pixel sees other points, its expected value the cap formula averaged over
/// its footprint (4 × 4 Gauss–Legendre points; the box filter's pixel). Per
/// pixel, each estimate within a Šidák-corrected bound of the film's SE
/// (an upper bound under stratified and Sobol sampling), ≥ 99.75 % of the
/// pixel channels; and the image mean by [`common::residual_mean_test`],
/// whose variance estimate is right for every sampler, detecting a bias of
/// 1 % of it (3 % under plain Monte Carlo). A sampler whose dimensions
/// correlate (a pair reused, a block misaligned) biases the mean.
#[test]
fn a_varying_receiver_matches_the_cap_formula_pixel_by_pixel_under_every_sampler() {
    let (center, radius) = (Vec3::new(0.4, 0.6, 1.2), 0.3);
    let radiance = rgb(SPHERE_L);
    let floor = ShapeDescription {
        name: "floor".into(),
        geometry: Geometry::Shape(Shape::Parallelogram(Parallelogram {
            corner: Vec3::new(-5.0, -5.0, 0.0),
            edge_u: Vec3::new(10.0, 0.0, 0.0),
            edge_v: Vec3::new(0.0, 10.0, 0.0),
        })),
        material: 1,
        emission: None,
        flip_normals: false,
    };
    let mut builder = Builder::receiver(Vec3::ZERO, Vec3::Z).sphere(center, radius, radiance);
    builder.shapes[0] = floor;
    builder.camera = common::camera(
        Vec3::new(-0.4, -1.1, 0.9),
        Vec3::new(0.2, 0.3, 0.0),
        Vec3::Z,
        40.0,
    );
    let scene = builder.build();
    let world = World::build(&scene).expect("the scene builds");
    let expected = render::image_io::Image::from_fn(FILM, FILM, |x, y| {
        let gauss = gauss_legendre(4, 0.0, 1.0);
        let mut sum = DVec3::ZERO;
        for &(sx, wx) in &gauss {
            for &(sy, wy) in &gauss {
                let film = sampling::Vec2::new(x as f32 + sx as f32, y as f32 + sy as f32);
                let ray = world.camera.generate_ray(film);
                let t = -ray.origin.z / ray.direction.z;
                let p = ray.origin + ray.direction * t;
                sum +=
                    reflected(sphere_irradiance(p, Vec3::Z, center, radius), radiance) * (wx * wy);
            }
        }
        sum.as_vec3()
    });
    let light = (LightAllocation::Total, LightPick::Power);
    let configs: Vec<Config> = [
        Strategy::Cosine,
        Strategy::Bsdf,
        Strategy::LightArea,
        Strategy::LightSolidAngle,
        Strategy::Mis,
    ]
    .into_iter()
    .map(|s| config(s, Heuristic::POWER, light.0, light.1))
    .chain(path_configs().into_iter().take(1))
    .collect();
    let samplers = [
        SamplerKind::Independent,
        SamplerKind::Stratified,
        SamplerKind::Sobol,
    ];
    let jobs: Vec<(&Config, SamplerKind)> = configs
        .iter()
        .flat_map(|c| samplers.map(|s| (c, s)))
        .collect();
    let pixel_z = common::sidak_z(0.01, (3 * FILM * FILM) as usize);
    let mean_z = common::sidak_z(0.01, 3 * jobs.len());
    let failures: Vec<String> = jobs
        .par_iter()
        .flat_map_iter(|&(c, sampler)| {
            let (spp, bias) = match (c.samples_lights(), sampler) {
                (true, SamplerKind::Independent) => (1024, 0.03),
                (true, _) => (1024, 0.01),
                (false, SamplerKind::Independent) => (4096, 0.03),
                (false, _) => (8192, 0.01),
            };
            let film = render_film(&world, &c.integrator(), sampler, (0, spp), 5);
            let pixels = common::ZTest::against_reference(&film, &expected, 0.0, pixel_z, 1e-6);
            let (z, detectable) = common::residual_mean_test(&film.mean_image(), &expected, mean_z);
            println!(
                "{} [{}], {spp} spp: {pixels}; image mean z {:+.2} {:+.2} {:+.2}, detects {:.2} %",
                c.label,
                sampler.name(),
                z.x,
                z.y,
                z.z,
                100.0 * detectable.max_element()
            );
            let mut failures = Vec::new();
            if pixels.pass_fraction() < 0.9975 {
                failures.push(format!("{} [{}]: {pixels}", c.label, sampler.name()));
            }
            if z.abs().max_element() > mean_z {
                failures.push(format!(
                    "{} [{}]: image mean z {z}",
                    c.label,
                    sampler.name()
                ));
            }
            if detectable.max_element() > bias {
                failures.push(format!(
                    "{} [{}]: the mean test sees only {detectable}",
                    c.label,
                    sampler.name()
                ));
            }
            failures
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------
// 8. The standard error is right

/// The film's standard error (`PixelStats::variance_of_mean`) against the
/// spread of independent estimates, within ±10 %: K = 2048 independent
/// estimates (the 256 pixels of 8 renders, independent sampler, 256 samples
/// each). For normal estimates of true standard error σ, (K − 1) s²/σ² ~
/// χ²(K − 1), so the spread s estimates σ to ±1.6 % (one standard
/// deviation) and s/σ lies in [0.940, 1.061] but with probability 10⁻⁴; the
/// mean of the 2048 estimated variances is far more precise than that. The test
/// accepts the ratio of the spread to the mean estimated SE in that band:
/// an estimated SE 10 % too large or too small falls outside, and so do a
/// variance of the mean that forgot to divide by n (a ratio of 1/16) or
/// divided by n twice (16), or samples correlated within a render.
#[test]
fn estimated_standard_errors_match_the_spread_of_independent_estimates() {
    const RENDERS: u64 = 8;
    const ALPHA: f64 = 1e-4;
    let k = (RENDERS as usize) * (FILM * FILM) as usize;
    let chi2 = ChiSquared::new((k - 1) as f64).unwrap();
    let low = (chi2.inverse_cdf(ALPHA / 2.0) / (k - 1) as f64).sqrt();
    let high = (chi2.inverse_cdf(1.0 - ALPHA / 2.0) / (k - 1) as f64).sqrt();
    assert!(
        low > 0.9 && high < 1.1,
        "the band [{low}, {high}] pins ±10 %"
    );
    let case = &sphere_cases()[1];
    let world = World::build(&case.scene).expect("the scene builds");
    let light = (LightAllocation::Total, LightPick::Power);
    for strategy in [Strategy::LightArea, Strategy::UniformHemisphere] {
        let c = config(strategy, Heuristic::POWER, light.0, light.1);
        let films: Vec<Film> = (0..RENDERS)
            .into_par_iter()
            .map(|seed| {
                render_film(
                    &world,
                    &c.integrator(),
                    SamplerKind::Independent,
                    (0, 256),
                    50_000 + seed,
                )
            })
            .collect();
        let pixels: Vec<&PixelStats> = films
            .iter()
            .flat_map(|f| (0..FILM * FILM).map(move |i| f.pixel(i % FILM, i / FILM)))
            .collect();
        for ch in 0..3 {
            let means: Vec<f64> = pixels.iter().map(|s| s.mean()[ch]).collect();
            let grand = means.iter().sum::<f64>() / k as f64;
            let squares: f64 = means.iter().map(|m| (m - grand).powi(2)).sum();
            let spread = (squares / (k - 1) as f64).sqrt();
            // The root of the mean estimated variance of the mean.
            let variance: f64 = pixels.iter().map(|s| s.variance_of_mean()[ch]).sum();
            let se = (variance / k as f64).sqrt();
            let ratio = spread / se;
            println!(
                "{} channel {ch}: spread of {k} means {spread:.4e}, estimated SE {se:.4e}, \
                 ratio {ratio:.4} (band [{low:.3}, {high:.3}])",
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
// 9. Ranking

/// On the small sphere light straight above, sampling its cone beats sampling
/// its area (half of whose points face away) and the hemisphere (which rarely
/// hits it), at equal sample counts. The measured per-sample variances differ
/// by factors of about 10⁴ and 10⁵; the asserted margin is 10.
#[test]
fn cone_sampling_has_the_lowest_variance_on_a_small_sphere() {
    let case = &sphere_cases()[0];
    let world = World::build(&case.scene).expect("the scene builds");
    let variance = |strategy| {
        let light = (LightAllocation::Total, LightPick::Power);
        let c = config(strategy, Heuristic::POWER, light.0, light.1);
        let film = render_film(
            &world,
            &c.integrator(),
            SamplerKind::Independent,
            (0, 256),
            99,
        );
        let s = pooled(&film);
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
/// the shadow ray from the receiver must not be stopped by the light's own
/// surface (it ends short of the sample point, and starts off the receiver
/// of the same relative size). Nothing but the light is in the scene, so no
/// visible light sample may be occluded.
#[test]
fn shadow_rays_to_a_sphere_light_are_not_blocked_by_the_light_itself() {
    let case = &sphere_cases()[0];
    let world = World::build(&case.scene).expect("the scene builds");
    let hit = world
        .intersect(Vec3::new(0.0, 0.0, 0.05), -Vec3::Z, 1.0)
        .expect("the receiver");
    let light = &world.lights()[0];
    for sampling in [LightSampling::SolidAngle, LightSampling::Area] {
        let (mut visible, mut blocked) = (0u32, 0u32);
        for i in 0..1 << 20 {
            let u = SampleStream::new(3, 0, i).next_2d();
            let ctx = LightContext::at(hit.position);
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

// ---------------------------------------------------------------------------
// Resampling: the variance falls as the candidates grow

/// On a shiny receiver (m = 150) under a rectangle light near the mirror
/// direction, light sampling spends most samples outside the lobe; `ris`
/// with M light candidates keeps the one nearest the product, so the
/// per-sample variance falls with M until the one shadow ray and the
/// candidates' own spread dominate (no BSDF sample beside: the resampling
/// alone). Printed for docs/comparisons.md.
#[test]
fn ris_variance_falls_as_the_candidates_grow() {
    let case = &glossy_cases()[4];
    let world = World::build(&case.scene).expect("the scene builds");
    let light = (LightAllocation::Total, LightPick::Power);
    let variance = |m: u32| {
        let c = with_ris(
            config(Strategy::Ris, Heuristic::POWER, light.0, light.1),
            m,
            RisSource::Light,
        );
        let c = with_counts(c, 1, 0);
        let film = render_film(
            &world,
            &c.integrator(),
            SamplerKind::Independent,
            (0, 64),
            5,
        );
        let s = pooled(&film);
        s.variance_of_mean().y * s.count as f64
    };
    let ms = [1, 2, 4, 8, 16, 32, 64];
    let variances: Vec<f64> = ms.iter().map(|&m| variance(m)).collect();
    for (m, v) in ms.iter().zip(&variances) {
        println!("ris {m:>2} light candidates: per-sample variance (green) {v:.4e}");
    }
    for k in 1..5 {
        assert!(
            variances[k] < 0.8 * variances[k - 1],
            "M = {} → {}: {:.4e} → {:.4e}",
            ms[k - 1],
            ms[k],
            variances[k - 1],
            variances[k]
        );
    }
    assert!(variances[4] * 5.0 < variances[0], "{variances:?}");
}
