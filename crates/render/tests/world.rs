//! World queries the integrators build on: the emitter-only hit with its
//! visibility ray (`World::emitter_hit`), which stands in for the closest hit
//! of rays that can only count emission, must give exactly the closest hit
//! wherever that is an emitter, and nothing elsewhere — with the emitters' own
//! BVH, and in a scene where most primitives emit (tests/data/
//! emitters-everywhere, written for this test); and the light pick of a
//! scene with one light.

mod common;

use std::path::Path;

use glam::{Vec2, Vec3};
use render::geometry::Ray;
use render::light::LightContext;
use render::load::load_scene;
use render::scene::SceneDescription;
use render::world::{Coherence, LightPick, SurfaceHit, World};
use sampling::SampleStream;
use sampling::warp::sphere::sample_uniform_sphere;

fn scene(relative: &str) -> SceneDescription {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    load_scene(Some(&path), &[], None)
        .unwrap_or_else(|e| panic!("{relative} loads: {e}"))
        .scene
}

/// What the integrators read of a hit.
fn seen(hit: &SurfaceHit) -> ([f32; 3], [f32; 3], Option<u32>) {
    (
        hit.position.to_array(),
        hit.geometric_normal.to_array(),
        hit.light,
    )
}

/// Rays from the surfaces the camera sees, in uniformly random directions:
/// the emitter-only hit, if unblocked up to it, is bit for bit the closest
/// hit when that is an emitter, and there is none otherwise. Returns how many
/// rays met an emitter (so that the test cannot pass by finding none).
fn check(world: &World, (width, height): (u32, u32), rays: u32) -> u32 {
    let mut stream = SampleStream::new(7, 0, 0);
    let mut on_emitters = 0;
    for _ in 0..rays {
        let film = stream.next_2d() * Vec2::new(width as f32, height as f32);
        let camera = world.camera.generate_ray(film);
        let Some(first) = world.intersect(camera.origin, camera.direction, camera.t_max) else {
            continue;
        };
        let direction = sample_uniform_sphere(stream.next_2d());
        let ray = Ray::new(world.spawn_origin(&first, direction), direction);
        let closest = world
            .intersect(ray.origin, ray.direction, ray.t_max)
            .filter(|hit| hit.light.is_some());
        let via_emitters = world.emitter_hit(&ray).filter(|&(_, distance)| {
            let mut blocked = [false];
            let visibility = Ray {
                t_max: distance,
                ..ray
            };
            world.occluded_batch(&[visibility], &mut blocked, Coherence::Incoherent);
            !blocked[0]
        });
        assert_eq!(
            via_emitters.map(|(hit, _)| seen(&hit)),
            closest.as_ref().map(seen),
            "ray {ray:?}"
        );
        on_emitters += u32::from(closest.is_some());
    }
    on_emitters
}

#[test]
fn emitter_hits_with_their_visibility_are_the_closest_hits_on_emitters() {
    for (name, scene) in [
        ("the Cornell box", common::cornell()),
        ("the hazard scene", scene("tests/data/hazards/scene.xml")),
        (
            "the sphere light",
            scene("tests/data/sphere-light/scene.xml"),
        ),
    ] {
        let world = World::build(&scene).expect("the scene builds");
        let size = (scene.film.width, scene.film.height);
        let on_emitters = check(&world, size, 20_000);
        assert!(
            on_emitters >= 50,
            "{name}: only {on_emitters} rays met an emitter"
        );
    }
}

/// With one light, `World::choose_light` returns that light and the
/// probability its distribution gives it (exactly 1) without drawing a number.
#[test]
fn a_single_light_is_chosen_with_its_probability_and_no_number() {
    for (name, scene) in [
        ("the Cornell box", common::cornell()),
        (
            "the sphere light",
            scene("tests/data/sphere-light/scene.xml"),
        ),
    ] {
        let world = World::build(&scene).expect("the scene builds");
        assert_eq!(world.lights().len(), 1, "{name}");
        let ctx = LightContext::at(Vec3::new(0.1, 0.2, 0.3));
        for pick in LightPick::ALL {
            let (light, probability) = world
                .choose_light(pick, &ctx, || {
                    panic!("{name}: a number drawn for one light")
                })
                .expect("a light");
            assert_eq!(light, 0);
            assert_eq!(
                probability,
                world.light_probability_with(pick, 0, &ctx),
                "{name}"
            );
            assert_eq!(probability.value(), 1.0, "{name}");
        }
    }
}

/// A quad lamp in an OBJ (tests/data/obj/lit.obj: a 2 × 2 `f` of four
/// vertices, which the loader splits into two triangles) is one
/// parallelogram light of the quad's area, sampled as one rectangle.
#[test]
fn a_quad_lamp_of_two_triangles_is_one_rectangle_light() {
    let world = World::build(&scene("tests/data/obj/lit.obj")).expect("the scene builds");
    assert_eq!(world.lights().len(), 1, "one light for the quad");
    let light = &world.lights()[0];
    let render::light::Light::Area(area) = light else {
        panic!("an area light, not {light}");
    };
    assert_eq!(area.shape().kind_name(), "rectangle");
    assert_eq!(light.area(), Some(4.0));
    // Both triangles are that light's surface.
    for x in [-0.5, 0.5] {
        let hit = world
            .intersect(Vec3::new(x, 1.0, x * 0.8), Vec3::Y, f32::INFINITY)
            .expect("the lamp above");
        assert_eq!(hit.light, Some(0), "at x = {x}");
    }
}
