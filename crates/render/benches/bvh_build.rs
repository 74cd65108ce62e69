//! BVH build time (`bvh8`) against the number of primitives, for the inputs
//! that used to make it quadratic — n copies of one triangle, n identical
//! spheres, n concentric spheres — and for n random triangles, n = 10³ … 10⁶.
//! Prints a Markdown table: the median of `RUNS` builds, and that time over
//! n log₂ n, which stays flat when the build is O(n log n).
//!
//! `cargo bench -p mcrender-render --bench bvh_build` (all cores; prefix
//! `taskset -c 0` for one).

use std::time::Instant;

use glam::Vec3;
use render::accel::{Accel, AccelKind};
use render::shape::{Shape, Sphere, Triangle};
use sampling::SampleStream;

/// Builds per point; the median is reported.
const RUNS: usize = 5;

/// A point of the unit cube, from `stream`.
fn point(stream: &mut SampleStream) -> Vec3 {
    Vec3::new(stream.next_f32(), stream.next_f32(), stream.next_f32())
}

/// n triangles of side about 1 with corners uniform in a cube of side 100.
fn random_triangles(n: usize) -> Vec<Shape> {
    (0..n as u32)
        .map(|i| {
            let mut stream = SampleStream::new(1, 0, i);
            let corner = point(&mut stream) * 100.0;
            Shape::Triangle(Triangle::new(
                corner + point(&mut stream),
                corner + point(&mut stream),
                corner + point(&mut stream),
            ))
        })
        .collect()
}

/// The triangle of the copies.
fn triangle() -> Shape {
    Shape::Triangle(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y))
}

/// The sphere of the identical ones.
const SPHERE: Shape = Shape::Sphere(Sphere {
    center: Vec3::ZERO,
    radius: 1.0,
});

/// The primitives of a test scene of `n`.
type Scene = fn(usize) -> Vec<Shape>;

fn main() {
    let scenes: [(&str, Scene); 4] = [
        ("copies of one triangle", |n| vec![triangle(); n]),
        ("identical spheres", |n| vec![SPHERE; n]),
        ("concentric spheres", |n| {
            (1..=n)
                .map(|r| {
                    Shape::Sphere(Sphere {
                        center: Vec3::ZERO,
                        radius: r as f32,
                    })
                })
                .collect()
        }),
        ("random triangles", random_triangles),
    ];
    // Start the thread pool.
    let _ = Accel::build(vec![triangle(), SPHERE], AccelKind::Bvh8);
    println!(
        "| primitives | n | build (ms, median of {RUNS}) | ns per n log₂ n |\n|---|---|---|---|"
    );
    for (name, scene) in scenes {
        for n in [1_000, 10_000, 100_000, 1_000_000] {
            let primitives = scene(n);
            let mut seconds: Vec<f64> = (0..RUNS)
                .map(|_| {
                    let input = primitives.clone();
                    let start = Instant::now();
                    let accel = Accel::build(input, AccelKind::Bvh8).expect("bvh8 is built in");
                    let elapsed = start.elapsed().as_secs_f64();
                    assert_eq!(accel.len(), n);
                    elapsed
                })
                .collect();
            seconds.sort_by(f64::total_cmp);
            let median = seconds[RUNS / 2];
            let per = median * 1e9 / (n as f64 * (n as f64).log2());
            println!("| {name} | {n} | {:.1} | {per:.2} |", median * 1e3);
        }
    }
}
