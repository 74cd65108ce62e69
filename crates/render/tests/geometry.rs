//! Tests of the geometry module and the acceleration structure: watertight
//! triangles, analytic distances to spheres, disks and cylinders, faces, the BVH against
//! brute force, near hits, and self-intersection avoidance at large and small
//! coordinates.

use glam::Vec3;
use render::accel::{Accel, AccelKind, Coherence};
use render::geometry::{Hit, Ray, SpawnOrigins, offset_ray_origin, spawn_ray, spawn_ray_to};
use render::shape::{Cylinder, Disk, Shape, Sphere, Triangle};
use sampling::SampleStream;

/// The build's default backend (Embree with `--features embree`) over `primitives`.
/// A hit's surface point as its ray sees it.
struct SeenPoint {
    position: Vec3,
    normal: Vec3,
    /// Whether the ray arrived on the front side.
    front_face: bool,
}

/// The surface point of `hit`, a hit of `ray` on `shape`.
fn surface_point(shape: &Shape, ray: &Ray, hit: &Hit) -> SeenPoint {
    let point = shape.surface_point(hit.b1, hit.b2);
    SeenPoint {
        position: point.position,
        normal: point.normal,
        front_face: ray.direction.dot(point.normal) < 0.0,
    }
}

fn build_accel(primitives: Vec<Shape>) -> Accel {
    Accel::build(primitives, AccelKind::default()).expect("the structure builds")
}

/// Uniform random numbers for the tests (a fixed-seed counter-based stream).
struct Rng(SampleStream);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(SampleStream::new(seed, 0, 0))
    }

    fn uniform(&mut self) -> f32 {
        self.0.next_f32()
    }

    fn range(&mut self, low: f32, high: f32) -> f32 {
        low + (high - low) * self.uniform()
    }

    fn index(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f32) as usize).min(n - 1)
    }

    /// A uniform direction on the unit sphere (Archimedes: z uniform).
    fn direction(&mut self) -> Vec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f32::consts::TAU);
        let s = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(s * phi.cos(), s * phi.sin(), z)
    }

    fn point_in(&mut self, min: Vec3, max: Vec3) -> Vec3 {
        Vec3::new(
            self.range(min.x, max.x),
            self.range(min.y, max.y),
            self.range(min.z, max.z),
        )
    }
}

/// The closest hit by testing every primitive.
fn brute_force(primitives: &[Shape], ray: &Ray) -> Option<Hit> {
    let mut closest: Option<Hit> = None;
    for (i, p) in primitives.iter().enumerate() {
        let bound = closest.map_or(ray.t_max, |h| h.t);
        if let Some(hit) = p.intersect(&Ray {
            t_max: bound,
            ..*ray
        }) {
            closest = Some(Hit::new(i as u32, hit));
        }
    }
    closest
}

/// The 12 triangles of the axis-aligned box `center ± half`, counter-clockwise
/// seen from outside (normals outward).
fn cube(center: Vec3, half: f32) -> Vec<Shape> {
    let mut triangles = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::AXES[axis] * sign;
            let u = Vec3::AXES[(axis + 1) % 3] * half;
            let v = Vec3::AXES[(axis + 2) % 3] * half * sign;
            let c = center + n * half;
            let corners = [c - u - v, c + u - v, c + u + v, c - u + v];
            triangles.push(Shape::Triangle(Triangle::new(
                corners[0], corners[1], corners[2],
            )));
            triangles.push(Shape::Triangle(Triangle::new(
                corners[0], corners[2], corners[3],
            )));
        }
    }
    triangles
}

/// Triangulated grid of `n × n` quads over `[0, n]²` with heights `height(i, j)`,
/// diagonals alternating.
fn grid(n: usize, height: impl Fn(usize, usize) -> f32) -> Vec<Shape> {
    let vertex = |i: usize, j: usize| Vec3::new(i as f32, j as f32, height(i, j));
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let [a, b, c, d] = [
                vertex(i, j),
                vertex(i + 1, j),
                vertex(i + 1, j + 1),
                vertex(i, j + 1),
            ];
            if (i + j) % 2 == 0 {
                triangles.push(Shape::Triangle(Triangle::new(a, b, c)));
                triangles.push(Shape::Triangle(Triangle::new(a, c, d)));
            } else {
                triangles.push(Shape::Triangle(Triangle::new(a, b, d)));
                triangles.push(Shape::Triangle(Triangle::new(b, c, d)));
            }
        }
    }
    triangles
}

/// Count the rays that miss both the BVH and every triangle by brute force.
fn count_misses(primitives: &[Shape], accel: &Accel, rays: &[Ray]) -> (usize, usize) {
    let bvh = rays
        .iter()
        .filter(|r| accel.closest_hit(r).is_none())
        .count();
    let brute = rays
        .iter()
        .filter(|r| brute_force(primitives, r).is_none())
        .count();
    (bvh, brute)
}

#[test]
fn rays_through_shared_edges_and_vertices_never_fall_through() {
    const N: usize = 16;
    let mut rng = Rng::new(1);
    // Flat grid with integer vertices: dyadic targets lie exactly on edges, and
    // dyadic origins make `target − origin` exact, so the rays pass exactly
    // through edge points and vertices.
    let flat = grid(N, |_, _| 0.0);
    let accel = build_accel(flat.clone());
    let dyadic =
        |rng: &mut Rng, steps: u32| (rng.index(steps as usize - 1) + 1) as f32 / steps as f32;
    let mut rays = Vec::new();
    for k in 0..5000 {
        let (i, j) = ((rng.index(N - 2) + 1) as f32, (rng.index(N - 2) + 1) as f32);
        let s = dyadic(&mut rng, 1024);
        let target = match k % 5 {
            0 => Vec3::new(i + s, j, 0.0),           // along x
            1 => Vec3::new(i, j + s, 0.0),           // along y
            2 => Vec3::new(i + s, j + s, 0.0),       // diagonal of an even quad
            3 => Vec3::new(i + s, j + 1.0 - s, 0.0), // diagonal of an odd quad
            _ => Vec3::new(i, j, 0.0),               // vertex
        };
        let origin = Vec3::new(
            target.x + (rng.index(2048) as f32 - 1024.0) / 64.0,
            target.y + (rng.index(2048) as f32 - 1024.0) / 64.0,
            (rng.index(1024) + 1) as f32 / 64.0,
        );
        rays.push(Ray::new(origin, target - origin));
    }
    assert_eq!(count_misses(&flat, &accel, &rays), (0, 0));

    // Height field: rays aimed at points of edges (rounded to floats) and at
    // vertices from random directions above, steeper than any slope (at most
    // 0.25·√2 < tan 30°), so that the field is a graph along every ray.
    let heights: Vec<f32> = (0..(N + 1) * (N + 1))
        .map(|_| rng.range(0.0, 0.25))
        .collect();
    let field = grid(N, |i, j| heights[i * (N + 1) + j]);
    let accel = build_accel(field.clone());
    let mut rays = Vec::new();
    for _ in 0..5000 {
        let Shape::Triangle(Triangle {
            vertices: [p0, p1, p2],
        }) = field[rng.index(field.len())]
        else {
            unreachable!()
        };
        let (a, b) = [(p0, p1), (p1, p2), (p2, p0)][rng.index(3)];
        let target = if rng.uniform() < 0.2 {
            a
        } else {
            a.lerp(b, rng.uniform())
        };
        let inner = Vec3::new(1.0, 1.0, -1.0)..=Vec3::new(N as f32 - 1.0, N as f32 - 1.0, 2.0);
        if target.clamp(*inner.start(), *inner.end()) != target {
            continue;
        }
        let mut d = rng.direction();
        d.z = d.z.abs().max(0.5);
        let origin = target + d * rng.range(0.5, 20.0);
        rays.push(Ray::new(origin, target - origin));
    }
    assert!(rays.len() > 3000);
    assert_eq!(count_misses(&field, &accel, &rays), (0, 0));
}

#[test]
fn triangles_agree_with_a_double_precision_reference() {
    // Möller–Trumbore in f64: t and the barycentrics of p1, p2.
    let reference = |p: [Vec3; 3], ray: &Ray| {
        let [p0, p1, p2] = p.map(|v| v.as_dvec3());
        let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
        let (e1, e2) = (p1 - p0, p2 - p0);
        let pv = d.cross(e2);
        let det = e1.dot(pv);
        let tv = o - p0;
        let qv = tv.cross(e1);
        (e2.dot(qv) / det, tv.dot(pv) / det, d.dot(qv) / det)
    };
    let mut rng = Rng::new(10);
    let (lo, hi) = (Vec3::splat(-1.0), Vec3::splat(1.0));
    let mut hits = 0;
    for _ in 0..50_000 {
        let p = [
            rng.point_in(lo, hi),
            rng.point_in(lo, hi),
            rng.point_in(lo, hi),
        ];
        // Aimed near the triangle: at barycentrics in [−0.2, 1.2]².
        let (u, v) = (rng.range(-0.2, 1.2), rng.range(-0.2, 1.2));
        let target = p[0] + u * (p[1] - p[0]) + v * (p[2] - p[0]);
        let origin = rng.point_in(lo * 3.0, hi * 3.0);
        let ray = Ray::new(origin, (target - origin) * rng.range(0.1, 10.0));
        let ours = Shape::Triangle(Triangle::new(p[0], p[1], p[2])).intersect(&ray);
        let (t, b1, b2) = reference(p, &ray);
        // Skip rays within rounding of an edge or of the origin, and rays
        // within 0.1° of the plane, where t is ill-conditioned.
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        let normal = e1.cross(e2).normalize();
        // Condition number of the barycentrics: 1/sin of the angle at p0.
        let thinness = f64::from(e1.length() * e2.length() / e1.cross(e2).length());
        let cos = f64::from(normal.dot(ray.direction.normalize()).abs());
        if [t * ray.direction.length() as f64, b1, b2, 1.0 - b1 - b2]
            .iter()
            .any(|x| x.abs() < 1e-4)
            || cos < 2e-3
        {
            continue;
        }
        let inside = t > 0.0 && b1 > 0.0 && b2 > 0.0 && b1 + b2 < 1.0;
        assert_eq!(ours.is_some(), inside, "{p:?} {ray:?}");
        if let Some(hit) = ours {
            hits += 1;
            let tolerance = 1e-5 * thinness / cos;
            assert!((hit.t as f64 - t).abs() <= tolerance * t, "{hit:?} vs {t}");
            assert!((hit.b1 as f64 - b1).abs() < tolerance, "{hit:?} vs {b1}");
            assert!((hit.b2 as f64 - b2).abs() < tolerance, "{hit:?} vs {b2}");
        }
    }
    assert!(hits > 10_000, "{hits} hits");
}

#[test]
fn spheres_are_hit_at_the_analytic_distance() {
    let mut rng = Rng::new(2);
    for _ in 0..2000 {
        let center = rng.point_in(Vec3::splat(-100.0), Vec3::splat(100.0));
        let radius = rng.range(0.01, 10.0);
        let sphere = Shape::Sphere(Sphere { center, radius });
        // The nearest root of |o + t·d − c|² = r² in double precision.
        let exact = |ray: &Ray, sign: f64| {
            let (f, d) = ((ray.origin - center).as_dvec3(), ray.direction.as_dvec3());
            let (a, b, c) = (
                d.length_squared(),
                f.dot(d),
                f.length_squared() - (radius as f64).powi(2),
            );
            (-b + sign * (b * b - a * c).sqrt()) / a
        };
        // From outside, aimed at the centre.
        let w = rng.direction();
        let distance = radius * rng.range(1.01, 50.0);
        let ray = Ray::new(center + w * distance, -w);
        let hit = sphere.intersect(&ray).expect("aimed at the centre");
        let t = exact(&ray, -1.0);
        assert!((hit.t as f64 - t).abs() <= 1e-5 * t, "{hit:?} vs {t}");
        // Any direction scale: t in units of the direction.
        let scaled = Ray::new(ray.origin, ray.direction * 1e-3);
        let t = sphere.intersect(&scaled).unwrap().t;
        assert!((t * 1e-3 - hit.t).abs() <= 1e-5 * hit.t);
        // The reconstructed point lies on the sphere with the outward normal.
        let s = surface_point(&sphere, &ray, &Hit::new(0, hit));
        assert!(
            ((s.position - center).length() - radius).abs()
                <= 1e-5 * (radius + center.abs().max_element())
        );
        assert!(s.normal.dot(w) > 0.9999 && s.front_face);
        // From inside, any direction: the far root.
        let inside = center + rng.direction() * radius * rng.range(0.0, 0.99);
        let ray = Ray::new(inside, rng.direction() * rng.range(0.1, 10.0));
        let hit = sphere.intersect(&ray).expect("from inside");
        let t = exact(&ray, 1.0);
        assert!((hit.t as f64 - t).abs() <= 1e-5 * t, "{} vs {t}", hit.t);
        // Past the rim: a miss.
        let side = w.any_orthonormal_vector();
        let ray = Ray::new(center + w * distance + side * radius * 1.001, -w);
        assert!(sphere.intersect(&ray).is_none());
    }
}

#[test]
fn disks_are_hit_at_the_analytic_distance() {
    let mut rng = Rng::new(3);
    for _ in 0..2000 {
        let center = rng.point_in(Vec3::splat(-100.0), Vec3::splat(100.0));
        let axis_u = rng.direction() * rng.range(0.5, 5.0);
        let axis_v =
            (axis_u.any_orthonormal_vector() + rng.direction() * 0.5) * rng.range(0.5, 5.0);
        let disk = Shape::Disk(Disk {
            center,
            axis_u,
            axis_v,
        });
        let angle = rng.range(0.0, std::f32::consts::TAU);
        // From either side, at least 25° off the plane.
        let n = axis_u.cross(axis_v).normalize();
        let side = if rng.uniform() < 0.5 { n } else { -n };
        let origin = center + (side + rng.direction() * 0.5) * 20.0;
        for (radius, inside) in [(0.98f32, true), (1.02, false)] {
            let (x, y) = (radius * angle.cos(), radius * angle.sin());
            let target = center + x * axis_u + y * axis_v;
            let ray = Ray::new(origin, target - origin);
            let hit = disk.intersect(&ray);
            assert_eq!(hit.is_some(), inside, "radius {radius}");
            if let Some(hit) = hit {
                assert!((hit.t - 1.0).abs() < 1e-4, "{hit:?}");
                assert!(
                    (hit.b1 - x).abs() < 1e-4 && (hit.b2 - y).abs() < 1e-4,
                    "{hit:?}: {x}, {y}"
                );
                let s = surface_point(&disk, &ray, &Hit::new(0, hit));
                assert!((s.position - target).length() < 1e-4 * (1.0 + center.length()));
                assert!((s.normal - n).length() < 1e-5);
                assert_eq!(s.front_face, ray.direction.dot(n) < 0.0);
            }
        }
    }
}

#[test]
fn cylinders_are_hit_at_the_analytic_distance_and_left_cleanly() {
    let mut rng = Rng::new(11);
    let mut hits = 0;
    for k in 0..2000 {
        // Far from the origin and near it, as the two-scale scene.
        let (centre, scale) = if k % 2 == 0 {
            (Vec3::new(1.0e4, -7.0e3, 3.0e3), 5.0)
        } else {
            (Vec3::new(2e-3, -1e-3, 5e-4), 1e-3)
        };
        let axis_direction = rng.direction();
        let cylinder = Cylinder {
            base: centre + rng.direction() * scale,
            axis: axis_direction * scale * rng.range(0.5, 4.0),
            radial: axis_direction.any_orthonormal_vector() * scale * rng.range(0.2, 1.0),
        };
        let shape = Shape::Cylinder(cylinder);
        let (b1, b2) = (rng.uniform(), rng.range(0.02, 0.98));
        let p = shape.surface_point(b1, b2);
        // From outside, on the normal's side: the point is the first hit.
        let mut w = rng.direction();
        if w.dot(p.normal) < 0.2 {
            w = (w + p.normal * 1.2).normalize();
        }
        let origin = p.position + w * scale * rng.range(2.0, 6.0);
        let ray = Ray::new(origin, p.position - origin);
        let Some(hit) = shape.intersect(&ray) else {
            panic!("{cylinder:?} missed at {b1}, {b2}")
        };
        hits += 1;
        assert!((hit.t - 1.0).abs() < 1e-3, "{hit:?}");
        let s = surface_point(&shape, &ray, &Hit::new(0, hit));
        // The target itself is rounded to the ulps of its coordinates.
        let tolerance = 1e-4 * scale + 8.0 * f32::EPSILON * centre.length();
        assert!(
            (s.position - p.position).length() < tolerance,
            "{hit:?}: {b1}, {b2}"
        );
        assert!(s.front_face);
        // Away from the outside, along the normal or grazing: never the tube
        // again (it is convex from outside).
        let tangent = s.normal.cross(axis_direction).normalize();
        let cos = [1.0, rng.range(0.0, 1.0), rng.range(1e-3, 2e-2)][k % 3];
        let out = (s.normal * cos + tangent * (1.0 - cos * cos).sqrt()).normalize();
        let again = shape.intersect(&spawn_ray(s.position, s.normal, out));
        assert!(
            again.is_none(),
            "{cylinder:?} hit again leaving {b1}, {b2}: {again:?}"
        );
        // From inside, out through the wall at a grazing angle: it passes.
        let grazing = rng.range(1e-3, 5e-2);
        let through = (s.normal * grazing + tangent * (1.0 - grazing * grazing).sqrt()).normalize();
        let inner = spawn_ray(s.position, -s.normal, -through);
        let inner_hit = shape.intersect(&inner).map(|h| {
            let q = shape.surface_point(h.b1, h.b2);
            (q.position - s.position).length()
        });
        // A hit, if any, is the opposite wall, not the point left.
        assert!(
            inner_hit.is_none_or(|d| d > 1e-3 * scale),
            "{cylinder:?}: {inner_hit:?}"
        );
    }
    assert_eq!(hits, 2000);
}

#[test]
fn front_and_back_faces() {
    let triangle = Shape::Triangle(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y));
    let sphere = Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
    });
    let disk = Shape::Disk(Disk {
        center: Vec3::ZERO,
        axis_u: Vec3::X,
        axis_v: Vec3::Y * 0.5,
    });
    let cases = [
        (triangle, Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, true, Vec3::Z),
        (triangle, Vec3::new(0.2, 0.2, -1.0), Vec3::Z, false, Vec3::Z),
        (sphere, Vec3::new(0.0, 0.0, 3.0), -Vec3::Z, true, Vec3::Z),
        (sphere, Vec3::ZERO, Vec3::Z, false, Vec3::Z),
        (disk, Vec3::new(0.1, 0.1, 2.0), -Vec3::Z, true, Vec3::Z),
        (disk, Vec3::new(0.1, 0.1, -2.0), Vec3::Z, false, Vec3::Z),
    ];
    for (primitive, origin, direction, front, normal) in cases {
        let ray = Ray::new(origin, direction);
        let hit = primitive.intersect(&ray).expect("aimed at it");
        let s = surface_point(&primitive, &ray, &Hit::new(0, hit));
        assert_eq!(s.front_face, front, "{primitive:?} from {origin}");
        assert!(
            (s.normal - normal).length() < 1e-6,
            "{primitive:?}: {}",
            s.normal
        );
    }
}

/// Ray `k` of a random set: `direction` scaled by 1, 10⁻³ or 10³ in turn
/// (mixed lengths), and every other ray with a random finite extent.
fn mixed_ray(rng: &mut Rng, k: usize, origin: Vec3, direction: Vec3) -> Ray {
    let direction = direction * [1.0, 1e-3, 1e3][k % 3];
    let t_max = if k.is_multiple_of(2) {
        f32::INFINITY
    } else {
        rng.range(0.0, 20.0) / direction.length()
    };
    Ray {
        origin,
        direction,
        t_max,
    }
}

/// Random triangles, spheres and disks in `[-10, 10]³`.
fn random_scene(rng: &mut Rng, triangles: usize, spheres: usize, disks: usize) -> Vec<Shape> {
    let mut primitives = Vec::new();
    let (lo, hi) = (Vec3::splat(-10.0), Vec3::splat(10.0));
    for _ in 0..triangles {
        let p0 = rng.point_in(lo, hi);
        let size = rng.range(0.2, 4.0);
        primitives.push(Shape::Triangle(Triangle::new(
            p0,
            p0 + rng.direction() * size,
            p0 + rng.direction() * size,
        )));
    }
    for _ in 0..spheres {
        primitives.push(Shape::Sphere(Sphere {
            center: rng.point_in(lo, hi),
            radius: rng.range(0.1, 2.0),
        }));
    }
    for _ in 0..disks {
        let axis_u = rng.direction() * rng.range(0.2, 2.0);
        primitives.push(Shape::Disk(Disk {
            center: rng.point_in(lo, hi),
            axis_u,
            axis_v: (rng.direction() * 0.5 + axis_u.any_orthonormal_vector()) * rng.range(0.2, 2.0),
        }));
    }
    primitives
}

#[test]
fn bvh_agrees_with_brute_force() {
    let mut rng = Rng::new(4);
    let primitives = random_scene(&mut rng, 600, 80, 80);
    let accel = build_accel(primitives.clone());
    assert_eq!(accel.len(), primitives.len());
    for (i, p) in primitives.iter().enumerate() {
        assert_eq!(accel.primitive(i as u32), p);
    }
    let bounds = accel.bounds();
    let mut rays = Vec::new();
    for k in 0..20_000 {
        let origin = rng.point_in(bounds.min, bounds.max);
        let direction = rng.direction();
        rays.push(mixed_ray(&mut rng, k, origin, direction));
    }
    let mut hits = vec![None; rays.len()];
    let mut occluded = vec![false; rays.len()];
    accel.closest_hits(&rays, &mut hits, Coherence::Coherent);
    accel.occluded_batch(&rays, &mut occluded, Coherence::Coherent);
    let mut hit_count = 0;
    for ((ray, hit), occluded) in rays.iter().zip(&hits).zip(&occluded) {
        let expected = brute_force(&primitives, ray);
        assert_eq!(*hit, accel.closest_hit(ray));
        assert_eq!(*occluded, accel.occluded(ray));
        match (hit, expected) {
            (None, None) => {}
            (Some(hit), Some(expected)) => {
                hit_count += 1;
                assert_eq!(hit.t, expected.t, "{ray:?}");
                // Ties in t may name either primitive; otherwise the same one.
                if hit.primitive != expected.primitive {
                    let again = primitives[hit.primitive as usize].intersect(ray).unwrap();
                    assert_eq!(again.t, expected.t);
                } else {
                    assert_eq!((hit.b1, hit.b2), (expected.b1, expected.b2));
                }
            }
            _ => panic!("BVH {hit:?} but brute force {expected:?} for {ray:?}"),
        }
        assert_eq!(*occluded, hit.is_some(), "{ray:?}");
    }
    assert!(
        hit_count > 5000,
        "{hit_count} hits: the rays should meet the scene"
    );
}

/// Cubes whose faces lie in distinct planes, and rays along an axis, with the
/// other direction components ±0, that travel exactly in those planes (and in
/// planes through the cubes' middles): 1/d = ±∞ and 0·∞ in the box tests, and
/// faces met on their edges. Consecutive rays differ in the signs of their
/// zero components, so a batch of them mixes sub-packets.
fn cubes_and_rays_in_face_planes() -> (Vec<Shape>, Vec<Ray>) {
    let centers = [
        Vec3::new(0.5, 0.5, 0.5),
        Vec3::new(2.75, 1.25, 0.375),
        Vec3::new(1.625, 3.5, 2.25),
        Vec3::new(4.125, 2.625, 3.75),
        Vec3::new(0.875, 4.375, 4.5),
    ];
    let halves = [0.5f32, 0.625, 0.375, 0.75, 0.25];
    let mut primitives = Vec::new();
    let mut planes = [Vec::new(), Vec::new(), Vec::new()];
    for (&center, &half) in centers.iter().zip(&halves) {
        primitives.extend(cube(center, half));
        for axis in 0..3 {
            planes[axis].extend([center[axis] - half, center[axis] + half]);
            planes[axis].push(center[axis] + half * 0.5);
        }
    }
    let mut rays = Vec::new();
    for axis in 0..3 {
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        for sign in [1.0f32, -1.0] {
            for &u in &planes[a] {
                for &v in &planes[b] {
                    for zeros in [[0.0f32, 0.0], [-0.0, 0.0], [0.0, -0.0], [-0.0, -0.0]] {
                        let mut origin = Vec3::ZERO;
                        origin[axis] = if sign > 0.0 { -1.0 } else { 9.0 };
                        origin[a] = u;
                        origin[b] = v;
                        let mut direction = Vec3::ZERO;
                        direction[axis] = sign;
                        direction[a] = zeros[0];
                        direction[b] = zeros[1];
                        rays.push(Ray::new(origin, direction));
                    }
                }
            }
        }
    }
    (primitives, rays)
}

#[test]
fn axis_parallel_rays_in_face_planes_agree_with_brute_force() {
    let (primitives, rays) = cubes_and_rays_in_face_planes();
    let accel = build_accel(primitives.clone());
    let mut hits = 0;
    for ray in &rays {
        let expected = brute_force(&primitives, ray);
        let hit = accel.closest_hit(ray);
        assert_eq!(hit.map(|h| h.t), expected.map(|h| h.t), "{ray:?}");
        assert_eq!(accel.occluded(ray), expected.is_some(), "{ray:?}");
        hits += usize::from(expected.is_some());
    }
    assert!(hits > rays.len() / 10, "{hits} of {} rays hit", rays.len());
}

#[test]
fn empty_and_single_primitive_structures() {
    let empty = build_accel(Vec::new());
    let ray = Ray::new(Vec3::ZERO, Vec3::X);
    assert!(empty.is_empty() && empty.bounds().is_empty());
    assert_eq!(empty.len(), 0);
    assert_eq!(empty.closest_hit(&ray), None);
    assert!(!empty.occluded(&ray));
    let mut hits = [Some(Hit {
        t: 1.0,
        primitive: 0,
        b1: 0.0,
        b2: 0.0,
    })];
    empty.closest_hits(&[ray], &mut hits, Coherence::Coherent);
    assert_eq!(hits, [None]);

    for primitive in [
        Shape::Triangle(Triangle::new(
            Vec3::new(2.0, -1.0, -1.0),
            Vec3::new(2.0, 1.0, -1.0),
            Vec3::new(2.0, 0.0, 1.0),
        )),
        Shape::Sphere(Sphere {
            center: Vec3::new(3.0, 0.0, 0.0),
            radius: 1.0,
        }),
        Shape::Disk(Disk {
            center: Vec3::new(2.0, 0.0, 0.0),
            axis_u: Vec3::Y,
            axis_v: Vec3::Z,
        }),
    ] {
        let single = build_accel(vec![primitive]);
        let hit = single.closest_hit(&ray).expect("in front of the ray");
        assert_eq!(hit.t, primitive.intersect(&ray).unwrap().t);
        assert!(hit.t == 2.0 && hit.primitive == 0);
        assert!(single.occluded(&ray) && !single.occluded(&Ray { t_max: 1.5, ..ray }));
    }
}

#[test]
fn hits_closer_than_obvhs_epsilon_are_found() {
    // A wall x = 1 among other geometry, so that the BVH has inner nodes.
    let mut rng = Rng::new(5);
    let mut primitives = random_scene(&mut rng, 200, 0, 0);
    primitives.retain(|p| p.bounds().max.x < 0.0);
    let wall = primitives.len() as u32;
    let (a, b, c, d) = (
        Vec3::new(1.0, -5.0, -5.0),
        Vec3::new(1.0, 5.0, -5.0),
        Vec3::new(1.0, 5.0, 5.0),
        Vec3::new(1.0, -5.0, 5.0),
    );
    primitives.push(Shape::Triangle(Triangle::new(a, b, c)));
    primitives.push(Shape::Triangle(Triangle::new(a, c, d)));
    let floor = primitives.len() as u32;
    primitives.push(Shape::Triangle(Triangle::new(
        Vec3::new(-5.0, -1.0, -5.0),
        Vec3::new(1.0, -1.0, 5.0),
        Vec3::new(1.0, -1.0, -5.0),
    )));
    let accel = build_accel(primitives);
    for (gap, scale) in [
        (1e-5f32, 1.0f32),
        (1e-6, 1e3),
        (1e-6, 1e-3),
        (1e-4, 1.0),
        (1e-3, 1e-2),
    ] {
        let origin = Vec3::new(1.0 - gap, 0.3, 0.2);
        let ray = Ray::new(origin, Vec3::new(1.0, 0.01, -0.02) * scale);
        let hit = accel.closest_hit(&ray).expect("the wall is just ahead");
        assert!(hit.primitive == wall || hit.primitive == wall + 1);
        let gap = 1.0 - origin.x; // as rounded
        assert!(
            (hit.t * scale - gap).abs() < gap * 1e-4,
            "gap {gap}: t = {}",
            hit.t
        );
        assert!(accel.occluded(&ray));
    }
    // A point on the floor 10⁻⁵ from the wall, its shadow ray aimed at the wall.
    let p = Vec3::new(1.0 - 1e-5, -1.0, 0.0);
    let ray = spawn_ray(p, Vec3::Y, Vec3::new(1.0, 0.5, 0.0));
    let hit = accel.closest_hit(&ray).expect("the wall");
    assert!(
        hit.primitive == wall || hit.primitive == wall + 1,
        "{hit:?}"
    );
    assert_ne!(hit.primitive, floor);
    let to_wall = spawn_ray_to(
        p,
        Vec3::Y,
        Vec3::new(1.0, 0.0, 0.0) + 4.0 * Vec3::new(0.0, 1.0, 0.0),
        Vec3::NEG_X,
    );
    assert!(
        !accel.occluded(&to_wall),
        "nothing between the floor point and the wall point"
    );
}

/// A scene far from the origin (10⁴ units) and a tiny one near it (10⁻³),
/// with the object each primitive belongs to and whether objects are closed.
fn two_scale_scene() -> (Vec<Shape>, Vec<usize>, Vec<bool>) {
    let mut primitives = Vec::new();
    let mut object = Vec::new();
    let mut closed = Vec::new();
    let mut add = |shape: Vec<Shape>, is_closed: bool| {
        object.extend(std::iter::repeat_n(closed.len(), shape.len()));
        primitives.extend(shape);
        closed.push(is_closed);
    };
    let far = Vec3::new(1.0e4, -7.0e3, 3.0e3);
    add(cube(far, 5.0), true);
    add(
        vec![Shape::Sphere(Sphere {
            center: far + Vec3::new(30.0, 0.0, 0.0),
            radius: 5.0,
        })],
        true,
    );
    add(
        vec![Shape::Disk(Disk {
            center: far + Vec3::new(0.0, 30.0, 0.0),
            axis_u: Vec3::new(4.0, 1.0, 0.0),
            axis_v: Vec3::new(0.0, 2.0, 3.0),
        })],
        false,
    );
    add(
        vec![Shape::Triangle(Triangle::new(
            far + Vec3::new(-20.0, -20.0, -20.0),
            far + Vec3::new(20.0, -25.0, -18.0),
            far + Vec3::new(0.0, -20.0, 20.0),
        ))],
        false,
    );
    let near = Vec3::new(2e-3, -1e-3, 5e-4);
    add(cube(near, 5e-4), true);
    add(
        vec![Shape::Sphere(Sphere {
            center: near + Vec3::new(-4e-3, 0.0, 0.0),
            radius: 1e-3,
        })],
        true,
    );
    add(
        vec![Shape::Disk(Disk {
            center: near + Vec3::new(0.0, 4e-3, 0.0),
            axis_u: Vec3::new(1e-3, 0.0, 2e-4),
            axis_v: Vec3::new(0.0, 5e-4, 0.0),
        })],
        false,
    );
    add(cube(Vec3::new(0.0, 3.0, 0.5), 0.7), true);
    (primitives, object, closed)
}

/// A point drawn on `primitive` and its outward (front) unit normal.
fn point_on(rng: &mut Rng, primitive: &Shape) -> (Vec3, Vec3) {
    match *primitive {
        Shape::Triangle(Triangle {
            vertices: [p0, p1, p2],
        }) => {
            let (mut b1, mut b2) = (rng.uniform(), rng.uniform());
            if b1 + b2 > 1.0 {
                (b1, b2) = (1.0 - b1, 1.0 - b2);
            }
            (
                p0 + b1 * (p1 - p0) + b2 * (p2 - p0),
                (p1 - p0).cross(p2 - p0).normalize(),
            )
        }
        Shape::Sphere(Sphere { center, radius }) => {
            let n = rng.direction();
            (center + radius * n, n)
        }
        Shape::Disk(Disk {
            center,
            axis_u,
            axis_v,
        }) => {
            let (r, phi) = (
                rng.uniform().sqrt() * 0.99,
                rng.range(0.0, std::f32::consts::TAU),
            );
            (
                center + r * phi.cos() * axis_u + r * phi.sin() * axis_v,
                axis_u.cross(axis_v).normalize(),
            )
        }
        Shape::Parallelogram(p) => (
            p.corner + rng.uniform() * p.edge_u + rng.uniform() * p.edge_v,
            p.normal(),
        ),
        Shape::Cylinder(c) => {
            let p = Shape::Cylinder(c).surface_point(rng.uniform(), rng.range(0.01, 0.99));
            (p.position, p.normal)
        }
    }
}

#[test]
fn spawned_rays_neither_self_intersect_nor_escape() {
    let (primitives, object, closed) = two_scale_scene();
    let accel = build_accel(primitives.clone());
    let mut rng = Rng::new(6);
    let (mut samples, mut self_hits, mut escapes) = (0, 0, 0);
    while samples < 10_000 {
        // Hit a random point of a random primitive from its front or back
        // (back only for open surfaces), as a camera or bounce ray would.
        let k = rng.index(primitives.len());
        let (target, n) = point_on(&mut rng, &primitives[k]);
        let side = if closed[object[k]] || rng.uniform() < 0.5 {
            n
        } else {
            -n
        };
        let size = primitives[k].bounds().diagonal().length();
        let mut w = rng.direction();
        if w.dot(side) < 0.1 {
            w = (w + side * 1.1).normalize();
        }
        let origin = target + w * size * rng.range(0.5, 3.0);
        let ray = Ray::new(origin, target - origin);
        let Some(hit) = accel.closest_hit(&ray) else {
            continue;
        };
        samples += 1;
        let s = surface_point(accel.primitive(hit.primitive), &ray, &hit);
        let hit_object = object[hit.primitive as usize];
        if closed[hit_object] && !s.front_face {
            continue; // the ray started inside another closed object
        }
        let toward = if s.front_face { s.normal } else { -s.normal };
        let tangent = toward.any_orthonormal_vector();

        // Away from the surface, along the normal or in a random (possibly
        // grazing) direction of its side: the object is convex or planar, so
        // it is never hit again.
        let cos = [1.0, rng.range(0.0, 1.0), rng.range(1e-3, 2e-2)][samples % 3];
        let out = (toward * cos + tangent * (1.0 - cos * cos).sqrt()).normalize();
        let again = accel.closest_hit(&spawn_ray(s.position, s.normal, out));
        if again.is_some_and(|h| object[h.primitive as usize] == hit_object) {
            self_hits += 1;
        }

        // Into the surface at a grazing angle: a closed object is hit again
        // from inside; an open surface is passed through.
        let grazing = rng.range(1e-3, 5e-2);
        let into = (-toward * grazing + tangent * (1.0 - grazing * grazing).sqrt()).normalize();
        let ray = spawn_ray(s.position, s.normal, into);
        let inner = accel
            .closest_hit(&ray)
            .filter(|h| object[h.primitive as usize] == hit_object);
        let escaped = match inner {
            Some(h) => {
                !closed[hit_object]
                    || surface_point(accel.primitive(h.primitive), &ray, &h).front_face
            }
            None => closed[hit_object],
        };
        escapes += usize::from(escaped);
    }
    assert_eq!((self_hits, escapes), (0, 0), "of {samples} surface points");
}

#[test]
fn spawned_rays_off_huge_primitives_near_the_origin() {
    // Primitives of 10⁴ units that pass within a unit of the origin: a point
    // there is small, but its rounding error is that of the primitive's large
    // coordinates, which the intersection tests' own error bounds absorb.
    let mut rng = Rng::new(9);
    let huge = [
        Shape::Triangle(Triangle::new(
            Vec3::new(-1e4, -5e3, -1e4),
            Vec3::new(1e4, 1e3, -1e4),
            Vec3::new(0.0, 2e3, 1e4),
        )),
        Shape::Sphere(Sphere {
            center: Vec3::new(3e3, 4e3, 0.0),
            radius: 5e3,
        }),
        Shape::Disk(Disk {
            center: Vec3::new(3e3, -2e3, 5e3),
            axis_u: Vec3::new(-4.5e3, 3e3, -7.5e3),
            axis_v: Vec3::new(6e3, 9e3, 0.0),
        }),
    ];
    for primitive in huge {
        let accel = build_accel(vec![primitive]);
        let (mut points, mut self_hits, mut escapes) = (0, 0, 0);
        while points < 10_000 {
            let target = rng.point_in(Vec3::splat(-1.0), Vec3::splat(1.0));
            let up = match primitive {
                Shape::Sphere(Sphere { center, .. }) => (target - center).normalize(),
                _ => Vec3::new(0.3, 1.0, 0.2),
            };
            let ray = Ray::new(target + up * 50.0, -up * 50.0);
            let Some(hit) = accel.closest_hit(&ray) else {
                continue;
            };
            points += 1;
            let s = surface_point(&primitive, &ray, &hit);
            let toward = if s.front_face { s.normal } else { -s.normal };
            let tangent = toward.any_orthonormal_vector();
            let cos = rng.range(1e-3, 1.0);
            let out = toward * cos + tangent * (1.0 - cos * cos).sqrt();
            self_hits += usize::from(accel.occluded(&spawn_ray(s.position, s.normal, out)));
            // Into it: through the plane, or across the sphere to its far side.
            let into = -toward * cos + tangent * (1.0 - cos * cos).sqrt();
            let again = accel.occluded(&spawn_ray(s.position, s.normal, into));
            escapes += usize::from(again != matches!(primitive, Shape::Sphere(Sphere { .. })));
        }
        assert_eq!((self_hits, escapes), (0, 0), "{primitive:?}");
    }
}

#[test]
fn shadow_rays_between_surface_points_stop_short_of_the_target() {
    let mut rng = Rng::new(7);
    for (center, half) in [
        (Vec3::new(1.0e4, 2.0e4, -5.0e3), 10.0f32),
        (Vec3::new(1e-3, 0.0, 0.0), 1e-3),
        (Vec3::ZERO, 1.0),
    ] {
        // The inside of a closed box: two points on its walls always see each other.
        let walls = cube(center, half);
        let accel = build_accel(walls.clone());
        for _ in 0..2000 {
            let (i, j) = (rng.index(walls.len()), rng.index(walls.len()));
            let (p, np) = point_on(&mut rng, &walls[i]);
            let (q, nq) = point_on(&mut rng, &walls[j]);
            if (i / 2 == j / 2) || (p - q).length() < half * 1e-2 {
                continue; // same face: the segment runs along the wall
            }
            let ray = spawn_ray_to(p, np, q, nq);
            assert!(!accel.occluded(&ray), "{p} → {q} at scale {half}");
            // A point light inside sees every wall point.
            let light = center + rng.direction() * half * 0.5;
            assert!(!accel.occluded(&spawn_ray_to(p, np, light, Vec3::ZERO)));
        }
    }
}

#[test]
fn offsets_scale_with_the_coordinates_and_go_to_the_direction_side() {
    let mut rng = Rng::new(8);
    for _ in 0..1000 {
        let scale = 10f32.powf(rng.range(-4.0, 5.0));
        let p = rng.direction() * scale;
        let n = rng.direction();
        let w = rng.direction();
        let o = offset_ray_origin(p, n, w);
        let moved = (o - p).dot(n);
        assert!(
            moved != 0.0 && (moved > 0.0) == (w.dot(n) > 0.0),
            "{p} {n} {w}"
        );
        // 256 ulps per unit of normal, or 2⁻¹⁶ for coordinates below 1/32.
        let bound =
            256.0 * f32::EPSILON * p.abs().max_element().max(1.0 / 32.0) * 2.0 + 1.0 / 65536.0;
        assert!(
            (o - p).length() <= bound,
            "{p}: moved by {}",
            (o - p).length()
        );
    }
}

#[test]
fn spawn_origins_reuse_the_offset_of_their_side_bit_for_bit() {
    let mut rng = Rng::new(9);
    let mut reused = 0;
    for _ in 0..200 {
        let p = rng.direction() * 10f32.powf(rng.range(-4.0, 5.0));
        let n = rng.direction();
        let mut origins = SpawnOrigins::new(p, n);
        let mut last = None;
        for _ in 0..4 {
            // Directions on either side, and in the tangent plane.
            let w = match rng.range(0.0, 3.0) as u32 {
                0 => n.cross(rng.direction()),
                _ => rng.direction(),
            };
            let side = n.dot(w) < 0.0;
            reused += u32::from(last == Some(side));
            last = Some(side);
            assert_eq!(
                origins.towards(w).to_array().map(f32::to_bits),
                offset_ray_origin(p, n, w).to_array().map(f32::to_bits),
                "{p} {n} {w}"
            );
        }
    }
    assert!(reused > 200, "reuse exercised: {reused}");
}

/// Embree and `bvh8` name the same primitive at the same `t`, `(b1, b2)` for
/// every ray, single and batched, on a bumpy mesh (shared edges everywhere)
/// with spheres and disks: Embree traverses, our tests intersect, so any
/// disagreement is a box Embree dropped or a lane the callbacks mishandled.
#[cfg(feature = "embree")]
#[test]
fn embree_and_bvh8_report_the_same_hits() {
    let mut rng = Rng::new(11);
    let mut primitives = grid(40, |i, j| ((i * 7 + j * 3) % 5) as f32 * 0.05);
    primitives.extend(random_scene(&mut rng, 0, 20, 20));
    let bvh8 = Accel::build(primitives.clone(), AccelKind::Bvh8).unwrap();
    let embree = Accel::build(primitives.clone(), AccelKind::Embree).unwrap();
    assert_eq!(
        (bvh8.kind(), embree.kind()),
        (AccelKind::Bvh8, AccelKind::Embree)
    );
    // Origins in a box around the grid (a thin slab) and the analytic shapes.
    let (bounds, z) = (bvh8.bounds(), Vec3::new(0.0, 0.0, 3.0));
    let rays: Vec<Ray> = (0..20_000)
        .map(|k| {
            let origin = rng.point_in(bounds.min - z, bounds.max + z);
            let direction = rng.direction();
            let t_max = if k % 2 == 0 {
                f32::INFINITY
            } else {
                rng.range(0.0, 5.0)
            };
            Ray {
                origin,
                direction,
                t_max,
            }
        })
        .collect();
    let mut batch = vec![None; rays.len()];
    let mut blocked = vec![false; rays.len()];
    embree.closest_hits(&rays, &mut batch, Coherence::Coherent);
    embree.occluded_batch(&rays, &mut blocked, Coherence::Coherent);
    let mut hits = 0;
    for ((ray, batched), blocked) in rays.iter().zip(&batch).zip(&blocked) {
        let expected = bvh8.closest_hit(ray);
        let single = embree.closest_hit(ray);
        assert_eq!(*batched, single, "{ray:?}");
        assert_eq!(*blocked, embree.occluded(ray), "{ray:?}");
        assert_eq!(*blocked, expected.is_some(), "{ray:?}");
        match (single, expected) {
            (None, None) => {}
            (Some(hit), Some(expected)) => {
                hits += 1;
                assert_eq!(hit.t, expected.t, "{ray:?}");
                // Ties in t may name either primitive.
                if hit.primitive == expected.primitive {
                    assert_eq!((hit.b1, hit.b2), (expected.b1, expected.b2), "{ray:?}");
                }
            }
            _ => panic!("Embree {single:?} but bvh8 {expected:?} for {ray:?}"),
        }
    }
    // 2702 of the 20 000 rays hit (fixed seed); most leave the scene.
    assert!(hits > 2500, "only {hits} hits");
}

/// Trace `rays` through `bvh8` in coherent batches (its ray packets) of every
/// length from 1 to 9 in turn, so that packets start at every offset and
/// batches end short, and check each ray against its single-ray query: the
/// same primitive at the same `t`, `b1`, `b2` bits (of two primitives hit at
/// exactly the same `t`, either may be named), and the same occlusion from
/// a coherent occlusion batch (which bvh8 traces ray by ray).
/// Returns how many rays hit.
fn assert_packets_agree_with_single_rays(bvh8: &Accel, rays: &[Ray]) -> usize {
    assert_eq!(bvh8.kind(), AccelKind::Bvh8);
    let mut hits = vec![None; rays.len()];
    let mut blocked = vec![false; rays.len()];
    let (mut start, mut len) = (0, 1);
    while start < rays.len() {
        let end = (start + len).min(rays.len());
        bvh8.closest_hits(
            &rays[start..end],
            &mut hits[start..end],
            Coherence::Coherent,
        );
        bvh8.occluded_batch(
            &rays[start..end],
            &mut blocked[start..end],
            Coherence::Coherent,
        );
        (start, len) = (end, len % 9 + 1);
    }
    let bits = |h: &Hit| (h.t.to_bits(), h.b1.to_bits(), h.b2.to_bits());
    let mut hit_count = 0;
    for ((ray, packet), blocked) in rays.iter().zip(&hits).zip(&blocked) {
        let single = bvh8.closest_hit(ray);
        match (packet, single) {
            (None, None) => {}
            (Some(packet), Some(single)) => {
                hit_count += 1;
                if packet.primitive == single.primitive {
                    assert_eq!(bits(packet), bits(&single), "{ray:?}");
                } else {
                    // A tie: the packet's primitive is hit at the same t.
                    let again = bvh8.primitive(packet.primitive).intersect(ray).unwrap();
                    assert_eq!(packet.t.to_bits(), single.t.to_bits(), "{ray:?}");
                    assert_eq!(again.t.to_bits(), single.t.to_bits(), "{ray:?}");
                }
            }
            _ => panic!("packet {packet:?} but single ray {single:?} for {ray:?}"),
        }
        assert_eq!(*blocked, bvh8.occluded(ray), "{ray:?}");
    }
    hit_count
}

/// Bundles of four rays from one origin: directions within `spread` of a
/// common one (coherent packets), or of one near a diagonal of the axes
/// (`mixed`: the rays' dominant axes and signs differ within a packet); half
/// of the bundles with a finite `t_max` per ray.
fn ray_bundles(rng: &mut Rng, count: usize, min: Vec3, max: Vec3, mixed: bool) -> Vec<Ray> {
    let mut rays = Vec::new();
    for k in 0..count {
        let origin = rng.point_in(min, max);
        let base = if mixed {
            // A diagonal (all components ±1) with random signs.
            Vec3::new(
                rng.range(-1.0, 1.0).signum(),
                rng.range(-1.0, 1.0).signum(),
                rng.range(-1.0, 1.0).signum(),
            )
            .normalize()
        } else {
            rng.direction()
        };
        let spread = if mixed { 0.05 } else { 0.01 };
        for _ in 0..4 {
            let direction = base + rng.direction() * spread;
            rays.push(mixed_ray(rng, k, origin, direction));
        }
    }
    rays
}

#[test]
fn packets_agree_with_single_rays_on_random_scenes() {
    let mut rng = Rng::new(21);
    let primitives = random_scene(&mut rng, 600, 80, 80);
    let bvh8 = Accel::build(primitives, AccelKind::Bvh8).unwrap();
    let bounds = bvh8.bounds();
    for mixed in [false, true] {
        let rays = ray_bundles(&mut rng, 2500, bounds.min, bounds.max, mixed);
        let hits = assert_packets_agree_with_single_rays(&bvh8, &rays);
        // 3 951 (coherent) and 3 839 (mixed) of the 10 000 rays hit (fixed seed).
        assert!(hits > 3500, "only {hits} hits (mixed: {mixed})");
    }
}

#[test]
fn packets_agree_with_single_rays_through_shared_edges() {
    // A bumpy mesh (shared edges and vertices everywhere) seen from above,
    // with packets aimed at a vertex and next to it: ties between triangles.
    let mut rng = Rng::new(22);
    let height = |i: usize, j: usize| ((i * 7 + j * 3) % 5) as f32 * 0.05;
    let mut primitives = grid(24, height);
    primitives.extend(random_scene(&mut rng, 0, 10, 10));
    let bvh8 = Accel::build(primitives, AccelKind::Bvh8).unwrap();
    let mut rays = Vec::new();
    for _ in 0..2000 {
        let origin = Vec3::new(rng.range(0.0, 24.0), rng.range(0.0, 24.0), 5.0);
        let (i, j) = (rng.index(24), rng.index(24));
        let vertex = Vec3::new(i as f32, j as f32, height(i, j));
        for target in [
            vertex,
            vertex + Vec3::new(0.5, 0.0, 0.0),
            vertex + Vec3::new(0.0, 0.5, 0.0),
            vertex + Vec3::new(0.5, 0.5, 0.0),
        ] {
            rays.push(Ray::new(origin, target - origin));
        }
    }
    let hits = assert_packets_agree_with_single_rays(&bvh8, &rays);
    // 7 883 of the 8 000 (fixed seed): the rest cross the surface beyond the
    // mesh's side.
    assert!(
        hits > 7500,
        "only {hits} of {} rays hit the mesh",
        rays.len()
    );
}

#[test]
fn packets_agree_with_single_rays_along_the_axes_in_face_planes() {
    let (primitives, rays) = cubes_and_rays_in_face_planes();
    let bvh8 = Accel::build(primitives, AccelKind::Bvh8).unwrap();
    let hits = assert_packets_agree_with_single_rays(&bvh8, &rays);
    assert!(hits > rays.len() / 10, "{hits} of {} rays hit", rays.len());
}

#[test]
fn packets_in_empty_and_single_primitive_trees() {
    let mut rng = Rng::new(23);
    let rays = ray_bundles(&mut rng, 100, Vec3::splat(-4.0), Vec3::splat(4.0), false);
    let empty = Accel::build(Vec::new(), AccelKind::Bvh8).unwrap();
    assert_eq!(assert_packets_agree_with_single_rays(&empty, &rays), 0);
    for primitive in [
        Shape::Triangle(Triangle::new(
            Vec3::new(2.0, -3.0, -3.0),
            Vec3::new(2.0, 3.0, -3.0),
            Vec3::new(2.0, 0.0, 3.0),
        )),
        Shape::Sphere(Sphere {
            center: Vec3::new(1.0, 0.0, 0.0),
            radius: 2.0,
        }),
        Shape::Disk(Disk {
            center: Vec3::new(2.0, 0.0, 0.0),
            axis_u: Vec3::Y * 3.0,
            axis_v: Vec3::Z * 3.0,
        }),
    ] {
        let single = Accel::build(vec![primitive], AccelKind::Bvh8).unwrap();
        let hits = assert_packets_agree_with_single_rays(&single, &rays);
        // 19, 50 and 47 of the 400 rays (fixed seed).
        assert!(hits > 10, "{hits} hits on {primitive:?}");
    }
}
