//! Checks a [`SceneDescription`] from any loader before it is built, and
//! removes the degenerate triangles the renderer cannot use.
//!
//! Loaders check what they parse and name its line; this pass checks what no
//! single line shows (ranges, the scene as a whole, descriptions built in
//! code) and names the element. Loaders keep degenerate triangles so that this
//! one place counts them for the command line to report.

use glam::{Mat3, Mat4, Vec3};

use super::description::{
    CameraDescription, Geometry, Projection, SceneDescription, ShapeDescription,
};
use super::error::LoadError;
use crate::light::Light;
use crate::shape::TriangleMesh;

/// The largest film side, in pixels.
pub const MAX_RESOLUTION: u32 = 65536;
/// The most film pixels: 2^26 (8192 × 8192) pixels of film sums (104 bytes
/// each) take 6.5 GiB.
pub const MAX_PIXELS: u64 = 1 << 26;

/// A film of `width` × `height` pixels: each side in 1..=[`MAX_RESOLUTION`],
/// at most [`MAX_PIXELS`] in all.
pub fn check_film_size(width: u32, height: u32) -> Result<(), String> {
    for (axis, size) in [("width", width), ("height", height)] {
        if size == 0 || size > MAX_RESOLUTION {
            return Err(format!("{axis} {size} is not in 1..={MAX_RESOLUTION}"));
        }
    }
    let pixels = u64::from(width) * u64::from(height);
    if pixels > MAX_PIXELS {
        return Err(format!(
            "{width} × {height} = {pixels} pixels is more than the {MAX_PIXELS} allowed"
        ));
    }
    Ok(())
}

/// What [`validate_and_clean`] changed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ValidationReport {
    /// Triangles of zero (or not representable) area removed from meshes.
    pub degenerate_triangles_removed: usize,
}

/// Checks everything a render relies on and removes degenerate triangles.
///
/// Errors: a film failing [`check_film_size`]; 0 samples per pixel;
/// a NaN or infinite number anywhere; a camera that cannot see (singular
/// `to_world`, fov outside (0°, 180°), clip planes not 0 < near < far); a
/// reflectance outside [0, 1] or kd + ks > 1 in some channel; a negative
/// emission; a material index out of range; a mesh with an index out of range
/// or a zero normal; a flat rectangle or disk; a scene with no shape or no
/// emitter. A mesh left without a proper triangle is dropped with a warning
/// (in [`SceneDescription::warnings`]).
pub fn validate_and_clean(scene: &mut SceneDescription) -> Result<ValidationReport, LoadError> {
    let source = scene.source.clone();
    let fail = |element: &str, message: String| LoadError::element(&source, element, message);

    let film = &scene.film;
    check_film_size(film.width, film.height).map_err(|m| fail("film", m))?;
    film.filter.check().map_err(|m| fail("rfilter", m))?;
    if let Some(crop) = film.crop {
        let fits = |offset: u32, size: u32, full: u32| {
            size > 0 && offset.checked_add(size).is_some_and(|end| end <= full)
        };
        if !(fits(crop.x, crop.width, film.width) && fits(crop.y, crop.height, film.height)) {
            return Err(fail(
                "film",
                format!(
                    "the crop window {}×{} at ({}, {}) does not fit the {}×{} film",
                    crop.width, crop.height, crop.x, crop.y, film.width, film.height
                ),
            ));
        }
    }
    if scene.spp == 0 {
        return Err(fail("sampler", "sample_count must be at least 1".into()));
    }
    let integrator = &scene.integrator;
    if integrator.max_depth < -1 || integrator.rr_depth == 0 {
        return Err(fail(
            "integrator",
            "max_depth must be ≥ −1 and rr_depth ≥ 1".into(),
        ));
    }
    scene.camera.to_world = affine(scene.camera.to_world).map_err(|m| fail("camera", m))?;
    check_camera(&scene.camera).map_err(|m| fail("camera", m))?;

    for material in &scene.materials {
        material
            .material
            .check()
            .map_err(|m| fail(&format!("bsdf \"{}\"", material.name), m))?;
    }
    for emitter in &scene.emitters {
        if let Light::Area(_) = emitter {
            return Err(fail(
                "area emitter",
                "an area light must belong to a shape (ShapeDescription::emission)".into(),
            ));
        }
        emitter
            .check()
            .map_err(|m| fail(&format!("{} emitter", emitter.kind_name()), m))?;
    }

    let mut report = ValidationReport::default();
    let mut kept = Vec::with_capacity(scene.shapes.len());
    for mut shape in std::mem::take(&mut scene.shapes) {
        let element = format!("shape \"{}\"", shape.name);
        let removed = check_shape(&mut shape, scene.materials.len())
            .map_err(|m| LoadError::element(&source, &element, m))?;
        report.degenerate_triangles_removed += removed;
        if matches!(&shape.geometry, Geometry::Mesh(mesh) if mesh.indices.is_empty()) {
            // Exporters leave such shapes (a collapsed object): drop, not fail.
            scene.warnings.push(format!(
                "{source}: {element}: no triangle of non-zero area is left \
                 (of {removed}): the shape is dropped"
            ));
        } else {
            kept.push(shape);
        }
    }
    scene.shapes = kept;

    if scene.shapes.is_empty() {
        return Err(fail("scene", "has no shapes".into()));
    }
    if scene.emitters.is_empty() && scene.shapes.iter().all(|s| s.emission.is_none()) {
        return Err(fail(
            "scene",
            "has no emitter (no area, point or constant light): it would render black".into(),
        ));
    }
    Ok(report)
}

/// Every vector finite; the error names `what` and which.
pub(crate) fn check_finite(values: &[Vec3], what: &str) -> Result<(), String> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) if values.len() == 1 => Err(format!("{what} {} is not finite", values[i])),
        Some(i) => Err(format!("{what} {i} ({}) is not finite", values[i])),
    }
}

/// A reflectance: every channel in [0, 1] (NaN fails).
pub(crate) fn check_reflectance(c: Vec3, what: &str) -> Result<(), String> {
    if c.cmpge(Vec3::ZERO).all() && c.cmple(Vec3::ONE).all() {
        Ok(())
    } else {
        Err(format!("{what} {c} must lie in [0, 1] in every channel"))
    }
}

/// An emitted quantity: every channel finite and non-negative.
pub(crate) fn check_emission(c: Vec3, what: &str) -> Result<(), String> {
    if c.is_finite() && c.cmpge(Vec3::ZERO).all() {
        Ok(())
    } else {
        Err(format!("{what} {c} must be finite and non-negative"))
    }
}

/// The camera's field of view and clip planes (its to_world is checked by
/// [`affine`]).
fn check_camera(camera: &CameraDescription) -> Result<(), String> {
    let fov = camera.fov_degrees;
    if !(fov > 0.0 && fov < 180.0) {
        return Err(format!("fov {fov}° is not in (0°, 180°)"));
    }
    match camera.projection {
        Projection::Perspective { principal_point } if !principal_point.is_finite() => {
            return Err(format!(
                "principal point offset {principal_point} is not finite"
            ));
        }
        Projection::ThinLens {
            aperture_radius,
            focus_distance,
        } if !(aperture_radius >= 0.0 && focus_distance > 0.0 && focus_distance.is_finite()) => {
            return Err(format!(
                "aperture_radius {aperture_radius} must be ≥ 0 and focus_distance \
                 {focus_distance} positive"
            ));
        }
        _ => {}
    }
    let (near, far) = (camera.near_clip, camera.far_clip);
    if !(near > 0.0 && far > near && far.is_finite()) {
        return Err(format!(
            "clip planes near {near}, far {far} are not 0 < near < far < ∞"
        ));
    }
    Ok(())
}

/// How far each entry of an affine matrix's last row may be from 0 0 0 1:
/// the rounding of a matrix composed or inverted in f32 (`1.0000001` is one
/// ulp), far below the entries of a real projective row.
pub const AFFINE_ROW_TOLERANCE: f32 = 1e-5;

/// `m` as a finite, invertible affine transform: its last row 0 0 0 1 within
/// [`AFFINE_ROW_TOLERANCE`] (f32 rounding), returned exactly 0 0 0 1.
pub fn affine(m: Mat4) -> Result<Mat4, String> {
    if !m.is_finite() {
        return Err("to_world has a non-finite entry".into());
    }
    if (m.row(3) - glam::Vec4::W).abs().max_element() > AFFINE_ROW_TOLERANCE {
        return Err(format!(
            "to_world's last row {} is not 0 0 0 1 (a projective matrix)",
            m.row(3)
        ));
    }
    let det = Mat3::from_mat4(m).determinant();
    if det == 0.0 || !det.is_finite() {
        return Err("to_world is singular (determinant 0)".into());
    }
    let mut exact = m;
    exact.x_axis.w = 0.0;
    exact.y_axis.w = 0.0;
    exact.z_axis.w = 0.0;
    exact.w_axis.w = 1.0;
    Ok(exact)
}

/// Checks one shape and returns how many degenerate triangles it lost.
fn check_shape(shape: &mut ShapeDescription, material_count: usize) -> Result<usize, String> {
    if shape.material >= material_count {
        return Err(format!(
            "material index {} is out of range (the scene has {material_count})",
            shape.material
        ));
    }
    if let Some(emission) = shape.emission {
        check_emission(emission, "emitted radiance")?;
    }
    match &mut shape.geometry {
        Geometry::Mesh(mesh) => clean_mesh(mesh),
        Geometry::Shape(shape) => shape.check().map(|()| 0),
    }
}

/// Whether the triangle's area is zero or not representable in f32.
fn is_degenerate(p: [Vec3; 3]) -> bool {
    let twice_area_sq = (p[1] - p[0]).cross(p[2] - p[0]).length_squared();
    !(twice_area_sq > 0.0 && twice_area_sq.is_finite())
}

/// Checks a mesh's indices and numbers, removes its degenerate triangles and
/// returns how many there were (the caller drops a mesh left empty).
fn clean_mesh(mesh: &mut TriangleMesh) -> Result<usize, String> {
    check_finite(&mesh.positions, "vertex")?;
    if let Some(normals) = &mesh.normals {
        if normals.len() != mesh.positions.len() {
            return Err(format!(
                "has {} normals for {} vertices",
                normals.len(),
                mesh.positions.len()
            ));
        }
        if let Some(i) = normals
            .iter()
            .position(|n| !(n.is_finite() && n.length_squared() > 0.0))
        {
            return Err(format!("normal {i} ({}) is zero or not finite", normals[i]));
        }
    }
    let count = mesh.positions.len();
    if let Some((t, tri)) = mesh
        .indices
        .iter()
        .enumerate()
        .find(|(_, tri)| tri.iter().any(|&i| i as usize >= count))
    {
        return Err(format!(
            "triangle {t} {tri:?} refers past the {count} vertices"
        ));
    }
    let before = mesh.indices.len();
    let positions = &mesh.positions;
    mesh.indices
        .retain(|tri| !is_degenerate(tri.map(|i| positions[i as usize])));
    Ok(before - mesh.indices.len())
}
