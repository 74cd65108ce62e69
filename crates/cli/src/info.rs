//! `mcrender info`: what a scene holds — geometry, lights with their power,
//! materials, bounding box, camera, film and integrator settings.

use std::process::ExitCode;

use anyhow::Result;
use glam::Vec3;
use render::geometry::Bounds3;
use render::scene::{Geometry, SceneDescription};
use render::shape::Shape;
use render::world::World;

use crate::scene_args::SceneArgs;

/// Run `mcrender info`.
pub fn run(args: &SceneArgs) -> Result<ExitCode> {
    let loaded = args.load()?;
    let scene = &loaded.scene;
    let world = World::build(scene)?;
    print!("{}", describe(scene, &world));
    Ok(ExitCode::SUCCESS)
}

fn describe(scene: &SceneDescription, world: &World) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let (mut triangles, mut spheres, mut disks, mut rectangles, mut cylinders) = (0, 0, 0, 0, 0);
    let mut bounds = Bounds3::EMPTY;
    for shape in &scene.shapes {
        match &shape.geometry {
            Geometry::Mesh(mesh) => {
                triangles += mesh.indices.len();
                for &p in &mesh.positions {
                    bounds = bounds.union(Bounds3 { min: p, max: p });
                }
            }
            Geometry::Shape(shape) => {
                *match shape {
                    Shape::Triangle(_) => &mut triangles,
                    Shape::Parallelogram(_) => &mut rectangles,
                    Shape::Sphere(_) => &mut spheres,
                    Shape::Disk(_) => &mut disks,
                    Shape::Cylinder(_) => &mut cylinders,
                } += 1;
                bounds = bounds.union(shape.bounds());
            }
        }
    }
    let (lo, hi) = (bounds.min, bounds.max);
    let _ = writeln!(out, "scene       {}", scene.source);
    let _ = writeln!(
        out,
        "geometry    {} shapes: {triangles} triangles, {rectangles} rectangles, {spheres} spheres, {disks} disks, {cylinders} cylinders ({} primitives in the BVH)",
        scene.shapes.len(),
        world.primitive_count()
    );
    let _ = writeln!(out, "bounds      {lo:.4} .. {hi:.4}");
    let _ = writeln!(out, "lights      {}", world.lights().len());
    for (i, light) in world.lights().iter().enumerate() {
        let p = light.power();
        let _ = writeln!(
            out,
            "  [{i}] {light}; power ({:.4}, {:.4}, {:.4}) W",
            p.x, p.y, p.z
        );
    }
    let _ = writeln!(out, "materials   {}", scene.materials.len());
    for m in &scene.materials {
        let _ = writeln!(out, "  {:<12} {}", m.name, m.material);
    }
    let c = &scene.camera;
    let origin = c.to_world.transform_point3(Vec3::ZERO);
    let forward = c.to_world.transform_vector3(Vec3::Z).normalize();
    let _ = writeln!(
        out,
        "camera      at {origin:.4} looking {forward:.4}, fov {}° ({:?}), clip {} .. {}",
        c.fov_degrees, c.fov_axis, c.near_clip, c.far_clip
    );
    let _ = writeln!(
        out,
        "film        {}×{}, {:?} filter, {} spp, {} sampler",
        scene.film.width,
        scene.film.height,
        scene.film.filter,
        scene.spp,
        scene.sampler.name()
    );
    let i = &scene.integrator;
    let _ = writeln!(
        out,
        "integrator  {:?}: max_depth {}, rr_depth {}, emitter_samples {}, bsdf_samples {}{}",
        i.kind,
        i.max_depth,
        i.rr_depth,
        i.emitter_samples,
        i.bsdf_samples,
        i.strategy
            .as_deref()
            .map_or(String::new(), |s| format!(", strategy {s}"))
    );
    out
}
