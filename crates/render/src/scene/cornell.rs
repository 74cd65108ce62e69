//! The built-in default scene: Mitsuba 3's `cornell_box()`, exactly as
//! `refs/cornell-box/scene.xml` with its defaults (256², 64 spp, box filter,
//! `path` with max_depth 2).
//!
//! Built in code rather than by parsing an embedded copy of the XML: the
//! default scene then needs no parser at run time and cannot fail, and the
//! test that it equals the loaded reference file checks two independent
//! routes (these numbers, and the XML loader's matrix parsing and plugin
//! handling) against each other. The matrices are the file's, row-major.

use glam::{Mat4, Vec3};

use super::description::{
    CameraDescription, FilmDescription, FilterDescription, FovAxis, Geometry,
    IntegratorDescription, MaterialDescription, Projection, SceneDescription, ShapeDescription,
};
use super::transform;
use crate::bsdf::{Bsdf, Diffuse, Material};

/// What [`cornell_box`]'s `source` says.
pub const SOURCE: &str = "built-in Cornell box";

fn row_major(m: [f32; 16]) -> Mat4 {
    Mat4::from_cols_array(&m).transpose()
}

/// The Cornell box of Mitsuba 3's `mi.cornell_box()`.
pub fn cornell_box() -> SceneDescription {
    let materials = [
        ("white", Vec3::new(0.885809, 0.698859, 0.666422)),
        ("green", Vec3::new(0.105421, 0.37798, 0.076425)),
        ("red", Vec3::new(0.570068, 0.0430135, 0.0443706)),
    ]
    .map(|(name, reflectance)| MaterialDescription {
        name: name.into(),
        material: Material::one_sided(Bsdf::Diffuse(Diffuse::new(reflectance))),
    });
    let (white, green, red) = (0, 1, 2);

    #[rustfmt::skip]
    let shapes = [
        ("light", false, white, [0.22999999, 0.0, 0.0, 0.0, 0.0, -8.305164e-09, -0.19, 0.99, 0.0, 0.19, -8.305164e-09, 0.01, 0.0, 0.0, 0.0, 1.0]),
        ("floor", false, white, [0.99999994, 0.0, 0.0, 0.0, 0.0, -4.371139e-08, 1.0, -1.0, 0.0, -1.0, -4.371139e-08, 0.0, 0.0, 0.0, 0.0, 1.0]),
        ("ceiling", false, white, [0.99999994, 0.0, 0.0, 0.0, 0.0, -4.371139e-08, -1.0, 1.0, 0.0, 1.0, -4.371139e-08, 0.0, 0.0, 0.0, 0.0, 1.0]),
        ("back", false, white, [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 1.0]),
        ("green-wall", false, green, [-4.371139e-08, 0.0, -1.0, 1.0, 0.0, 0.99999994, 0.0, 0.0, 1.0, 0.0, -4.371139e-08, 0.0, 0.0, 0.0, 0.0, 1.0]),
        ("red-wall", false, red, [-4.371139e-08, 0.0, 1.0, -1.0, 0.0, 0.99999994, 0.0, 0.0, -1.0, 0.0, -4.371139e-08, 0.0, 0.0, 0.0, 0.0, 1.0]),
        ("small-box", true, white, [0.28689146, 0.0, -0.08771151, 0.335, 0.0, 0.3, 0.0, -0.7, 0.08771151, 0.0, 0.28689146, 0.38, 0.0, 0.0, 0.0, 1.0]),
        ("large-box", true, white, [0.28490975, 0.0, 0.09394914, -0.33, 0.0, 0.61, 0.0, -0.4, -0.09394914, 0.0, 0.28490975, -0.28, 0.0, 0.0, 0.0, 1.0]),
    ];
    let shapes = shapes
        .map(|(name, is_cube, material, matrix)| {
            let to_world = row_major(matrix);
            ShapeDescription {
                name: name.into(),
                geometry: if is_cube {
                    Geometry::Mesh(transform::cube(&to_world))
                } else {
                    transform::rectangle(&to_world)
                },
                material,
                emission: (name == "light").then_some(Vec3::new(18.387, 13.9873, 6.75357)),
                flip_normals: false,
            }
        })
        .into();

    SceneDescription {
        source: SOURCE.into(),
        camera: CameraDescription {
            // = lookat origin (0, 0, 3.9), target (0, 0, 2.9), up (0, 1, 0).
            #[rustfmt::skip]
            to_world: row_major([-1.0, 0.0, 0.0, 0.0, 0.0, 0.99999994, 0.0, 0.0, 0.0, 0.0, -0.99999994, 3.9, 0.0, 0.0, 0.0, 1.0]),
            fov_degrees: 39.3077,
            fov_axis: FovAxis::Smaller,
            near_clip: 0.001,
            far_clip: 100.0,
            projection: Projection::PINHOLE,
        },
        film: FilmDescription::new(256, 256, FilterDescription::Box),
        spp: 64,
        sampler: sampling::SamplerKind::Independent,
        integrator: IntegratorDescription {
            max_depth: 2,
            ..IntegratorDescription::default()
        },
        materials: materials.into(),
        shapes,
        emitters: Vec::new(),
        warnings: Vec::new(),
    }
}
