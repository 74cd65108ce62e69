//! The light BVH pick (`--light-pick bvh`) on whole scenes: its
//! probabilities form a distribution at every shading point (summing to 1,
//! or less only by the mass of nodes none of whose children can reach the
//! point, where the walk returns no light), the walk draws lights with exactly those probabilities (χ²), no
//! light that reaches a point is given probability 0 (the pick stays
//! unbiased), lights at infinity are picked beside the tree, and on spread-out
//! lights its one-sample variance is far below the power pick's. Renders
//! with it are checked against closed forms in `direct_closed_forms.rs` and
//! `path_tracer.rs`, where every pick runs.

mod common;

use std::path::Path;

use glam::{Vec2, Vec3};
use render::light::{Light, LightContext, LightSampling};
use render::load::load_scene;
use render::scene::mitsuba;
use render::world::{LightPick, World};
use sampling::SampleStream;
use sampling::gof::{chi_square_table, sidak_alpha};
use sampling::warp::sphere::sample_uniform_sphere;

fn world(relative: &str) -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative);
    let loaded = load_scene(Some(&path), &[], None).unwrap_or_else(|e| panic!("{relative}: {e}"));
    World::build(&loaded.scene).expect("the scene builds")
}

/// Every kind of light with a place (sphere, rectangle, disk, triangles,
/// point) and one at infinity, over and under a floor.
fn mixed() -> World {
    let xml = r#"<scene version="3.0.0">
        <shape type="rectangle"><bsdf type="diffuse"/>
            <transform name="to_world"><scale value="5"/><rotate x="1" angle="-90"/></transform></shape>
        <shape type="sphere"><point name="center" x="1" y="1" z="0"/><float name="radius" value="0.3"/>
            <emitter type="area"><rgb name="radiance" value="4"/></emitter></shape>
        <shape type="rectangle"><transform name="to_world"><rotate x="1" angle="90"/><translate y="2"/></transform>
            <emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>
        <shape type="disk"><transform name="to_world"><rotate y="1" angle="90"/><translate x="-2" y="0.5"/></transform>
            <emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter></shape>
        <shape type="obj"><string name="filename" value="meshes/tri.obj"/>
            <emitter type="area"><rgb name="radiance" value="6"/></emitter></shape>
        <emitter type="point"><point name="position" x="0" y="-1" z="1"/><rgb name="intensity" value="3"/></emitter>
        <emitter type="constant"><rgb name="radiance" value="0.1"/></emitter>
    </scene>"#;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/light-bvh");
    let scene = mitsuba::load_str(xml, &dir, "mixed lights", &[]).expect("the scene loads");
    World::build(&scene).expect("the scene builds")
}

/// Shading points spread over (and beyond) the scene's lights, with normals
/// uniform on the sphere; every fifth without a normal.
fn shading_points(n: usize, half_extent: Vec3, seed: u64) -> Vec<LightContext> {
    let mut rng = SampleStream::new(seed, 5, 0);
    (0..n)
        .map(|k| {
            let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            let position = (2.0 * u - Vec3::ONE) * half_extent;
            let normal = if k % 5 == 4 {
                Vec3::ZERO
            } else {
                sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()))
            };
            LightContext { position, normal }
        })
        .collect()
}

/// Whether `light` sends anything to `ctx` (unshadowed; either side of its
/// normal): any of 64 light samples brings radiance.
fn reaches(light: &Light, ctx: &LightContext) -> bool {
    (0..64).any(|k| {
        let u = Vec2::new((k % 8) as f32 / 8.0 + 0.06, (k / 8) as f32 / 8.0 + 0.06);
        light
            .sample(ctx, u, LightSampling::Area)
            .is_some_and(|s| s.radiance.max_element() > 0.0 && s.wi.dot(ctx.normal) != 0.0)
    })
}

/// The lights' probabilities at `ctx`: summing to at most 1, positive for
/// every light that reaches it; returns their sum.
fn check_distribution(world: &World, ctx: &LightContext, what: &str) -> f64 {
    let mut sum = 0.0;
    for (i, light) in world.lights().iter().enumerate() {
        let p = world.light_probability_with(LightPick::Bvh, i, ctx).value();
        assert!(p >= 0.0 && p.is_finite(), "{what}: light {i} p = {p}");
        if p == 0.0 && light.power().max_element() > 0.0 {
            assert!(
                !reaches(light, ctx),
                "{what}: light {i} ({light}) reaches {ctx:?} but has probability 0"
            );
        }
        sum += p as f64;
    }
    assert!(sum <= 1.0 + 1e-5, "{what}: probabilities sum to {sum}");
    sum
}

#[test]
fn the_pick_probabilities_sum_to_one_and_miss_no_light_that_reaches() {
    for (name, world, points) in [
        ("mixed lights", mixed(), 400),
        ("many-lights", world("scenes/many-lights/scene.xml"), 200),
        ("lanterns", world("scenes/lanterns/scene.xml"), 20),
    ] {
        let extent = if name == "mixed lights" { 3.0 } else { 12.0 };
        let contexts = shading_points(points, Vec3::new(extent, 2.5, extent), 17);
        let sums: Vec<f64> = contexts
            .iter()
            .map(|ctx| check_distribution(&world, ctx, name))
            .collect();
        // Mass is lost only where the walk enters a node whose bounds reach
        // the point but none of whose children's do (the walk then returns
        // no light, a sample worth 0 whatever light it took): at most a
        // tenth, and on most points of the small scenes none.
        let lowest = sums.iter().copied().fold(1.0, f64::min);
        assert!(lowest >= 0.9, "{name}: probabilities sum to {lowest}");
        let whole = sums.iter().filter(|&&s| (s - 1.0).abs() < 1e-4).count();
        if name != "lanterns" {
            assert!(
                whole * 4 >= sums.len() * 3,
                "{name}: only {whole} of {} points sum to 1 ({sums:?})",
                sums.len()
            );
        }
    }
}

#[test]
fn the_walk_draws_each_light_with_its_probability() {
    let draws = 200_000u32;
    let cases = [
        ("mixed lights", mixed()),
        ("many-lights", world("scenes/many-lights/scene.xml")),
    ];
    let points = 6;
    let alpha = sidak_alpha(0.01, cases.len() * points);
    for (name, world) in &cases {
        for ctx in shading_points(points, Vec3::new(3.0, 2.0, 3.0), 3) {
            let n = world.lights().len();
            let mut counts = vec![0u64; n + 1];
            for k in 0..draws {
                let u = (k as f32 + 0.5) / draws as f32;
                match world.pick_light_with(LightPick::Bvh, &ctx, u) {
                    Some((light, p)) => {
                        let expected = world.light_probability_with(LightPick::Bvh, light, &ctx);
                        let relative = (p.value() - expected.value()).abs() / expected.value();
                        assert!(relative < 1e-4, "{name}: pick says {p:?}, pdf {expected:?}");
                        counts[light] += 1;
                    }
                    None => counts[n] += 1,
                }
            }
            let mut expected: Vec<f64> = (0..n)
                .map(|i| {
                    world
                        .light_probability_with(LightPick::Bvh, i, &ctx)
                        .value() as f64
                        * draws as f64
                })
                .collect();
            expected.push(draws as f64 - expected.iter().sum::<f64>());
            let outcome = chi_square_table(&counts, &expected);
            assert!(
                outcome.p_value > alpha,
                "{name} at {ctx:?}: χ² p = {:.3e} ({outcome:?})",
                outcome.p_value
            );
        }
    }
}

#[test]
fn lights_at_infinity_are_picked_beside_the_tree() {
    let world = mixed();
    let environment = world.environment().expect("the constant emitter");
    for ctx in shading_points(50, Vec3::splat(3.0), 9) {
        let p = world.light_probability_with(LightPick::Bvh, environment, &ctx);
        // The tree and the one light beside it, equally likely.
        assert_eq!(p.value(), 0.5, "{ctx:?}");
    }
}

/// The relative variance Σ cᵢ² / pᵢ / (Σ cᵢ)² − 1 of the one-light estimate
/// of Σ cᵢ, with cᵢ a triangle's unshadowed point-source contribution
/// Φ cos θl cos θp / d².
fn relative_variance(world: &World, ctx: &LightContext, pick: LightPick) -> f64 {
    let (mut sum, mut second) = (0.0, 0.0);
    for (i, light) in world.lights().iter().enumerate() {
        let Light::Area(area) = light else {
            continue;
        };
        let (centroid, area_normal) = area.shape().centroid_and_area_normal().unwrap();
        let to = centroid - ctx.position;
        let d2 = to.length_squared();
        let w = to / d2.sqrt();
        let facing = if area.flipped() { 1.0 } else { -1.0 };
        let cos_light = (facing * area_normal.normalize().dot(w)).max(0.0);
        let c = (light.power().element_sum() * cos_light * w.dot(ctx.normal).max(0.0) / d2) as f64;
        if c > 0.0 {
            let p = world.light_probability_with(pick, i, ctx).value() as f64;
            assert!(p > 0.0, "{pick:?}: light {i} contributes, p = 0");
            sum += c;
            second += c * c / p;
        }
    }
    second / (sum * sum) - 1.0
}

#[test]
fn on_spread_out_lights_the_tree_has_a_fifth_of_the_power_picks_variance() {
    let world = world("scenes/lanterns/scene.xml");
    let floor = shading_points(12, Vec3::new(15.0, 0.0, 15.0), 23);
    let (mut bvh, mut power) = (0.0, 0.0);
    for p in &floor {
        let ctx = LightContext {
            position: Vec3::new(p.position.x, 0.0, p.position.z),
            normal: Vec3::Y,
        };
        bvh += relative_variance(&world, &ctx, LightPick::Bvh);
        power += relative_variance(&world, &ctx, LightPick::Power);
    }
    assert!(
        bvh * 5.0 <= power,
        "relative variance of the pick on the lanterns' floor: bvh {:.3}, power {:.3}",
        bvh / 12.0,
        power / 12.0
    );
}
