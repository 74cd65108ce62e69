//! Shapes through a `to_world` matrix, as Mitsuba 3 places them: `lookat`,
//! `rotate`, Mitsuba's rectangle, disk, cube, sphere and cylinder, and meshes.
//!
//! Points go through M, normals through the inverse transpose of M's linear
//! part. Mitsuba leaves a mesh's index order alone under a mirroring transform
//! (det M < 0), so its geometric normal, taken from the winding, turns to the
//! other side while its shading normals (inverse transpose) keep theirs. Here
//! the winding is reversed instead: the side that was the front in object
//! space stays the front in world space, and the winding agrees with the
//! normals — Mitsuba's shading side, which its BSDFs and area emitters use.
//! Rectangles and disks swap their two edges for the same reason, and a
//! cylinder keeps its outside as its front.

use glam::{Mat3, Mat4, Vec3};

use super::description::Geometry;
use sampling::Frame;

use crate::shape::{Cylinder, Disk, Parallelogram, Shape, Sphere, TriangleMesh};

/// Mitsuba's `lookat`: camera-to-world with columns (left, up, forward,
/// origin). A zero `up` is replaced by a vector perpendicular to the view
/// direction, as Mitsuba does. `None` if `target` equals `origin` or `up` is
/// parallel to the view direction.
pub fn look_at(origin: Vec3, target: Vec3, up: Vec3) -> Option<Mat4> {
    let forward = (target - origin).try_normalize()?;
    let up = if up == Vec3::ZERO {
        coordinate_system(forward).0
    } else {
        up
    };
    let left = up.cross(forward).try_normalize()?;
    let new_up = forward.cross(left);
    Some(Mat4::from_cols(
        left.extend(0.0),
        new_up.extend(0.0),
        forward.extend(0.0),
        origin.extend(1.0),
    ))
}

/// Two unit vectors completing the unit `n` to an orthonormal basis
/// (Duff et al. 2017, "Building an orthonormal basis, revisited", listing 3),
/// the construction Mitsuba's `coordinate_system` uses.
fn coordinate_system(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// Right-handed rotation by `angle_degrees` about `axis` (Mitsuba's `rotate`).
/// `None` for a zero axis.
pub fn rotation(axis: Vec3, angle_degrees: f32) -> Option<Mat4> {
    Some(Mat4::from_axis_angle(
        axis.try_normalize()?,
        angle_degrees.to_radians(),
    ))
}

/// Whether `to_world`'s linear part scales (Mitsuba's `has_scale`: an entry
/// of M Mᵀ − I beyond 10⁻³); a mirror does not.
pub fn scales(to_world: &Mat4) -> bool {
    let linear = Mat3::from_mat4(*to_world);
    let gram = linear * linear.transpose() - Mat3::IDENTITY;
    gram.to_cols_array().iter().any(|e| e.abs() > 1e-3)
}

/// Whether `to_world` mirrors (det < 0), which reverses windings.
fn mirrors(to_world: &Mat4) -> bool {
    Mat3::from_mat4(*to_world).determinant() < 0.0
}

/// Mitsuba's `rectangle`, [−1, 1]² at z = 0 facing +z, through `to_world`.
pub fn rectangle(to_world: &Mat4) -> Geometry {
    let corner = to_world.transform_point3(Vec3::new(-1.0, -1.0, 0.0));
    let u = to_world.transform_vector3(Vec3::new(2.0, 0.0, 0.0));
    let v = to_world.transform_vector3(Vec3::new(0.0, 2.0, 0.0));
    let (edge_u, edge_v) = if mirrors(to_world) { (v, u) } else { (u, v) };
    Geometry::Shape(Shape::Parallelogram(Parallelogram {
        corner,
        edge_u,
        edge_v,
    }))
}

/// Mitsuba's `disk`, the unit disk at z = 0 facing +z, through `to_world`.
pub fn disk(to_world: &Mat4) -> Geometry {
    let center = to_world.transform_point3(Vec3::ZERO);
    let u = to_world.transform_vector3(Vec3::X);
    let v = to_world.transform_vector3(Vec3::Y);
    let (axis_u, axis_v) = if mirrors(to_world) { (v, u) } else { (u, v) };
    Geometry::Shape(Shape::Disk(Disk {
        center,
        axis_u,
        axis_v,
    }))
}

/// Mitsuba's `sphere` of `center` and `radius` through `to_world`
/// (M · translate(center) · scale(radius)); the error says why M cannot carry
/// a sphere (a non-uniform scale or shear would make an ellipsoid).
pub fn sphere(center: Vec3, radius: f32, to_world: &Mat4) -> Result<Geometry, String> {
    let linear = Mat3::from_mat4(*to_world);
    // M's linear part is s · (rotation) iff Mᵀ M = s² I.
    let gram = linear.transpose() * linear;
    let scale_sq = gram.x_axis.x;
    let tolerance = 1e-4 * scale_sq;
    let uniform = (gram - Mat3::from_diagonal(Vec3::splat(scale_sq)))
        .to_cols_array()
        .iter()
        .all(|e| e.abs() <= tolerance);
    if !uniform {
        return Err("a sphere's to_world may only rotate, translate and scale uniformly".into());
    }
    Ok(Geometry::Shape(Shape::Sphere(Sphere {
        center: to_world.transform_point3(center),
        radius: radius * scale_sq.sqrt(),
    })))
}

/// Mitsuba's `cylinder` from `p0` to `p1` of `radius` through `to_world`
/// (M · translate(p0) · to_frame(p1 − p0) · scale(r, r, |p1 − p0|), its
/// frame the Duff et al. basis Mitsuba uses); the error says why that cannot
/// carry a circular cylinder (a shear, or a scale that differs across the
/// axis, which Mitsuba renders only with a warning). Under a mirror the
/// outside stays the front, and `φ` turns the other way.
pub fn cylinder(p0: Vec3, p1: Vec3, radius: f32, to_world: &Mat4) -> Result<Geometry, String> {
    let Some(direction) = (p1 - p0).try_normalize() else {
        return Err("p0 and p1 are the same point: the cylinder has no length".into());
    };
    if !(radius.is_finite() && radius > 0.0) {
        return Err(format!("radius {radius} is not a positive number"));
    }
    let frame = Frame::from_z(direction);
    let linear = Mat3::from_mat4(*to_world);
    let (x, y) = (linear * frame.s * radius, linear * frame.t * radius);
    let axis = linear * (p1 - p0);
    let radius = x.length();
    let scale = radius.max(axis.length());
    let tolerance = 1e-4 * scale * scale;
    let circular = x.dot(y).abs() <= tolerance
        && x.dot(axis).abs() <= tolerance
        && y.dot(axis).abs() <= tolerance
        && (x.length_squared() - y.length_squared()).abs() <= tolerance;
    let flat = radius.is_nan() || radius <= 0.0 || axis.length_squared() <= 0.0;
    if !circular || flat {
        return Err(
            "a cylinder's to_world may only rotate, translate and scale (equally across its axis)"
                .into(),
        );
    }
    Ok(Geometry::Shape(Shape::Cylinder(Cylinder {
        base: to_world.transform_point3(p0),
        axis,
        radial: x,
    })))
}

/// Mitsuba's `cube`, [−1, 1]³ with outward counter-clockwise faces, through
/// `to_world`: 24 vertices (4 per face, each with the face normal) and 12
/// triangles, in Mitsuba's vertex and face order.
pub fn cube(to_world: &Mat4) -> TriangleMesh {
    // Per face: its outward normal and its corners, counter-clockwise seen
    // from outside (Mitsuba's src/shapes/cube.cpp order).
    const FACES: [([f32; 3], [[f32; 3]; 4]); 6] = [
        (
            [0., -1., 0.],
            [
                [1., -1., -1.],
                [1., -1., 1.],
                [-1., -1., 1.],
                [-1., -1., -1.],
            ],
        ),
        (
            [0., 1., 0.],
            [[1., 1., -1.], [-1., 1., -1.], [-1., 1., 1.], [1., 1., 1.]],
        ),
        (
            [1., 0., 0.],
            [[1., -1., -1.], [1., 1., -1.], [1., 1., 1.], [1., -1., 1.]],
        ),
        (
            [0., 0., 1.],
            [[1., -1., 1.], [1., 1., 1.], [-1., 1., 1.], [-1., -1., 1.]],
        ),
        (
            [-1., 0., 0.],
            [
                [-1., -1., 1.],
                [-1., 1., 1.],
                [-1., 1., -1.],
                [-1., -1., -1.],
            ],
        ),
        (
            [0., 0., -1.],
            [
                [1., 1., -1.],
                [1., -1., -1.],
                [-1., -1., -1.],
                [-1., 1., -1.],
            ],
        ),
    ];
    let mut mesh = TriangleMesh::default();
    let mut normals = Vec::with_capacity(24);
    for (face, (normal, corners)) in (0u32..).zip(FACES) {
        mesh.positions.extend(corners.map(Vec3::from));
        normals.extend([Vec3::from(normal); 4]);
        let b = 4 * face;
        mesh.indices.extend([[b, b + 1, b + 2], [b + 3, b, b + 2]]);
    }
    mesh.normals = Some(normals);
    transform_mesh(&mut mesh, to_world);
    mesh
}

/// Carries `mesh` through `to_world`: positions by M, normals by the inverse
/// transpose (renormalised), winding reversed if M mirrors.
pub fn transform_mesh(mesh: &mut TriangleMesh, to_world: &Mat4) {
    for p in &mut mesh.positions {
        *p = to_world.transform_point3(*p);
    }
    if let Some(normals) = &mut mesh.normals {
        let normal_matrix = Mat3::from_mat4(*to_world).inverse().transpose();
        for n in normals {
            *n = (normal_matrix * *n).normalize_or_zero();
        }
    }
    if mirrors(to_world) {
        for triangle in &mut mesh.indices {
            triangle.swap(1, 2);
        }
    }
}

/// Gives a mesh without normals smooth per-vertex normals, as Mitsuba does for
/// OBJ and PLY files that have none: each vertex gets the sum of the unit
/// normals of the triangles around it weighted by the angle at the vertex
/// (Thürmer and Wüthrich 1998), normalised. A vertex of no proper triangle
/// gets Mitsuba's placeholder (1, 0, 0). The indices must be in range, as
/// every mesh loader's are.
pub fn smooth_vertex_normals(mesh: &mut TriangleMesh) {
    let mut sums = vec![Vec3::ZERO; mesh.positions.len()];
    for triangle in &mesh.indices {
        let p = triangle.map(|i| mesh.positions[i as usize]);
        let Some(n) = (p[1] - p[0]).cross(p[2] - p[0]).try_normalize() else {
            continue;
        };
        for k in 0..3 {
            let to_next = (p[(k + 1) % 3] - p[k]).normalize_or_zero();
            let to_prev = (p[(k + 2) % 3] - p[k]).normalize_or_zero();
            sums[triangle[k] as usize] += n * to_next.angle_between(to_prev);
        }
    }
    mesh.normals = Some(
        sums.into_iter()
            .map(|s| s.try_normalize().unwrap_or(Vec3::X))
            .collect(),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_has_columns_left_up_forward_origin() {
        let m = look_at(Vec3::new(0.0, 0.0, 3.9), Vec3::new(0.0, 0.0, 2.9), Vec3::Y).unwrap();
        assert_eq!(m.x_axis.truncate(), Vec3::new(-1.0, 0.0, 0.0));
        assert_eq!(m.y_axis.truncate(), Vec3::Y);
        assert_eq!(m.z_axis.truncate(), Vec3::NEG_Z);
        assert_eq!(m.w_axis.truncate(), Vec3::new(0.0, 0.0, 3.9));
        assert!(look_at(Vec3::ZERO, Vec3::Y, Vec3::Y).is_none());
        // A zero up still gives an orthonormal frame.
        let m = look_at(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO).unwrap();
        assert!((Mat3::from_mat4(m).determinant() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn a_mirror_keeps_the_front_side() {
        let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        let Geometry::Shape(Shape::Parallelogram(Parallelogram { edge_u, edge_v, .. })) =
            rectangle(&mirror)
        else {
            panic!()
        };
        assert!(edge_u.cross(edge_v).z > 0.0);
        let mesh = cube(&mirror);
        let normals = mesh.normals.as_ref().unwrap();
        for t in &mesh.indices {
            let p = t.map(|i| mesh.positions[i as usize]);
            let winding_normal = (p[1] - p[0]).cross(p[2] - p[0]);
            assert!(winding_normal.dot(normals[t[0] as usize]) > 0.0);
        }
    }

    #[test]
    fn sphere_rejects_non_uniform_scale() {
        let m = Mat4::from_translation(Vec3::X) * Mat4::from_scale(Vec3::splat(2.0));
        assert_eq!(
            sphere(Vec3::Y, 0.5, &m),
            Ok(Geometry::Shape(Shape::Sphere(Sphere {
                center: Vec3::new(1.0, 2.0, 0.0),
                radius: 1.0
            })))
        );
        assert!(sphere(Vec3::ZERO, 1.0, &Mat4::from_scale(Vec3::new(1.0, 2.0, 1.0))).is_err());
    }

    #[test]
    fn cylinder_as_mitsuba_places_it() {
        // Mitsuba's defaults under a turn and a translation: p0 = 0, p1 = z.
        let m = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0))
            * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2)
            * Mat4::from_scale(Vec3::new(0.5, 0.5, 2.0));
        let Ok(Geometry::Shape(Shape::Cylinder(c))) = cylinder(Vec3::ZERO, Vec3::Z, 1.0, &m) else {
            panic!()
        };
        assert!((c.base - Vec3::new(1.0, 2.0, 3.0)).length() < 1e-6);
        assert!((c.axis - Vec3::new(0.0, -2.0, 0.0)).length() < 1e-5);
        assert!((c.radius() - 0.5).abs() < 1e-6);
        assert!(c.radial.dot(c.axis).abs() < 1e-6);
        // p0, p1 and radius in object space; a mirror keeps a right-handed frame.
        let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        let Ok(Geometry::Shape(Shape::Cylinder(c))) =
            cylinder(Vec3::X, Vec3::new(1.0, 3.0, 0.0), 0.25, &mirror)
        else {
            panic!()
        };
        assert!((c.base + Vec3::X).length() < 1e-6 && (c.axis - 3.0 * Vec3::Y).length() < 1e-6);
        assert!((c.radius() - 0.25).abs() < 1e-6);
        assert!(c.radial.dot(c.axis).abs() < 1e-6);
        // A scale that differs across the axis, a shear, a zero length: errors.
        let squash = Mat4::from_scale(Vec3::new(1.0, 2.0, 1.0));
        assert!(cylinder(Vec3::ZERO, Vec3::Z, 1.0, &squash).is_err());
        let shear = Mat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        assert!(cylinder(Vec3::ZERO, Vec3::Z, 1.0, &shear).is_err());
        assert!(cylinder(Vec3::Z, Vec3::Z, 1.0, &Mat4::IDENTITY).is_err());
        assert!(cylinder(Vec3::ZERO, Vec3::Z, 0.0, &Mat4::IDENTITY).is_err());
    }

    #[test]
    fn smooth_normals_of_a_flat_quad_are_its_normal() {
        let mut mesh = TriangleMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            normals: None,
            indices: vec![[0, 1, 2], [0, 2, 3]],
        };
        smooth_vertex_normals(&mut mesh);
        assert_eq!(mesh.normals, Some(vec![Vec3::Z; 4]));
    }
}
