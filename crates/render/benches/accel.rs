//! Benchmarks of the acceleration structure: BVH build time, and closest-hit
//! and occlusion throughput (rays per second) for incoherent rays — origins
//! uniform in the scene's box, directions uniform on the sphere, no end — on
//! 1 and 2 threads (rayon over chunks of the batch calls), for each backend
//! of the build (`--features render/embree` adds Embree). Scenes: a
//! Cornell-box-like room of 36 triangles, and a bumpy tessellated sphere of
//! 10⁶ triangles.

use std::f32::consts::{PI, TAU};
use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::{Quat, Vec3};
use rayon::prelude::*;
use render::accel::{Accel, AccelKind, Coherence};
use render::geometry::Ray;
use render::shape::{Shape, Triangle};
use sampling::SampleStream;

/// Rays per traced batch.
const RAYS: usize = 1 << 18;
/// Rays per rayon task.
const CHUNK: usize = 1024;

/// The two triangles of the parallelogram `corner, corner + u, corner + u + v, corner + v`.
fn quad(corner: Vec3, u: Vec3, v: Vec3) -> [Shape; 2] {
    let far = corner + u + v;
    [
        Shape::Triangle(Triangle::new(corner, corner + u, far)),
        Shape::Triangle(Triangle::new(corner, far, corner + v)),
    ]
}

/// The 12 triangles of a box of half extents `half` turned by `angle` about y.
fn block(center: Vec3, half: Vec3, angle: f32) -> Vec<Shape> {
    let turn = Quat::from_rotation_y(angle);
    let axes = [
        turn * Vec3::X * half.x,
        turn * Vec3::Y * half.y,
        turn * Vec3::Z * half.z,
    ];
    let mut triangles = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let (n, u, v) = (
                axes[axis] * sign,
                axes[(axis + 1) % 3],
                axes[(axis + 2) % 3] * sign,
            );
            triangles.extend(quad(center + n - u - v, 2.0 * u, 2.0 * v));
        }
    }
    triangles
}

/// A room of 5 walls, a ceiling light and two turned blocks: 36 triangles.
fn cornell_box() -> Vec<Shape> {
    let (x, y, z) = (Vec3::X * 2.0, Vec3::Y * 2.0, Vec3::Z * 2.0);
    let low = Vec3::splat(-1.0);
    let mut scene = Vec::new();
    scene.extend(quad(low, z, x)); // floor
    scene.extend(quad(low + y, x, z)); // ceiling
    scene.extend(quad(low, x, y)); // back wall
    scene.extend(quad(low, y, z)); // left wall
    scene.extend(quad(low + x, z, y)); // right wall
    scene.extend(quad(
        Vec3::new(-0.25, 0.99, -0.25),
        Vec3::X * 0.5,
        Vec3::Z * 0.5,
    )); // light
    scene.extend(block(Vec3::new(0.35, -0.7, 0.3), Vec3::splat(0.3), -0.3));
    scene.extend(block(
        Vec3::new(-0.35, -0.4, -0.3),
        Vec3::new(0.3, 0.6, 0.3),
        0.3,
    ));
    assert_eq!(scene.len(), 36);
    scene
}

/// A unit sphere with radial bumps, `rings × segments` quads of two triangles.
fn bumpy_sphere(rings: usize, segments: usize) -> Vec<Shape> {
    let vertex = |i: usize, j: usize| {
        let (theta, phi) = (
            PI * i as f32 / rings as f32,
            TAU * j as f32 / segments as f32,
        );
        let r = 1.0 + 0.05 * (7.0 * theta).sin() * (11.0 * phi).sin();
        r * Vec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        )
    };
    (0..rings)
        .into_par_iter()
        .flat_map_iter(|i| {
            (0..segments).flat_map(move |j| {
                let (a, b) = (vertex(i, j), vertex(i + 1, j));
                let (c, d) = (vertex(i + 1, j + 1), vertex(i, j + 1));
                [
                    Shape::Triangle(Triangle::new(a, b, c)),
                    Shape::Triangle(Triangle::new(a, c, d)),
                ]
            })
        })
        .collect()
}

/// `RAYS` rays from uniform points of `accel`'s box in uniform directions.
fn incoherent_rays(accel: &Accel) -> Vec<Ray> {
    let bounds = accel.bounds();
    (0..RAYS as u32)
        .map(|i| {
            let mut u = SampleStream::new(1, 0, i);
            let origin = bounds.min
                + bounds.diagonal() * Vec3::new(u.next_f32(), u.next_f32(), u.next_f32());
            let z = 2.0 * u.next_f32() - 1.0;
            let (sin_phi, cos_phi) = (TAU * u.next_f32()).sin_cos();
            let s = (1.0 - z * z).sqrt();
            Ray::new(origin, Vec3::new(s * cos_phi, s * sin_phi, z))
        })
        .collect()
}

fn bench_accel(c: &mut Criterion) {
    let scenes = [
        ("cornell-36", cornell_box()),
        ("bumpy-sphere-1M", bumpy_sphere(500, 1000)),
    ];
    let backends = AccelKind::ALL.into_iter().filter(|k| k.is_available());
    for (kind, (name, primitives)) in backends.flat_map(|k| scenes.iter().map(move |s| (k, s))) {
        let mut group = c.benchmark_group(format!("accel/{}/{name}", kind.name()));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(500));
        group.measurement_time(Duration::from_secs(if primitives.len() > 1000 {
            8
        } else {
            2
        }));

        group.bench_function("build", |b| {
            b.iter_batched(
                || primitives.clone(),
                |p| Accel::build(p, kind).unwrap(),
                BatchSize::LargeInput,
            )
        });

        let accel = Accel::build(primitives.clone(), kind).unwrap();
        let rays = incoherent_rays(&accel);
        let mut hits = vec![None; rays.len()];
        let mut occluded = vec![false; rays.len()];
        accel.closest_hits(&rays, &mut hits, Coherence::Incoherent);
        let hit_fraction = hits.iter().filter(|h| h.is_some()).count() as f64 / rays.len() as f64;
        eprintln!(
            "{name}: {} primitives, {:.1} % of the rays hit",
            accel.len(),
            100.0 * hit_fraction
        );

        group.throughput(Throughput::Elements(rays.len() as u64));
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            group.bench_function(
                BenchmarkId::new("closest_hit", format!("{threads}-thread")),
                |b| {
                    b.iter(|| {
                        pool.install(|| {
                            rays.par_chunks(CHUNK)
                                .zip(hits.par_chunks_mut(CHUNK))
                                .for_each(|(r, h)| accel.closest_hits(r, h, Coherence::Incoherent))
                        });
                        black_box(&hits);
                    })
                },
            );
            group.bench_function(
                BenchmarkId::new("occluded", format!("{threads}-thread")),
                |b| {
                    b.iter(|| {
                        pool.install(|| {
                            rays.par_chunks(CHUNK)
                                .zip(occluded.par_chunks_mut(CHUNK))
                                .for_each(|(r, o)| {
                                    accel.occluded_batch(r, o, Coherence::Incoherent)
                                })
                        });
                        black_box(&occluded);
                    })
                },
            );
        }
        group.finish();
    }
}

criterion_group!(benches, bench_accel);
criterion_main!(benches);
