//! Rays, and the per-ray constants that the intersection tests share.

use glam::Vec3;

/// The ray `origin + t·direction` for `0 < t < t_max`.
///
/// `direction` need not be unit: `t` is measured in units of it, so a shadow
/// ray towards a point `q` may use `direction = q − origin` and `t_max` just
/// below 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start of the ray.
    pub origin: Vec3,
    /// Direction of travel (any non-zero length).
    pub direction: Vec3,
    /// Hits at `t ≥ t_max` are ignored.
    pub t_max: f32,
}

impl Ray {
    /// The ray from `origin` along `direction` without end (`t_max = ∞`).
    #[inline]
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        Self {
            origin,
            direction,
            t_max: f32::INFINITY,
        }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.direction
    }
}

/// A ray with the constants of the watertight triangle test computed once
/// for all the triangles it meets (Woop, Benthin, Wald 2013, §3).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedRay {
    /// Start of the ray.
    pub(crate) origin: Vec3,
    /// Direction of the ray.
    pub(crate) direction: Vec3,
    /// Axes `[kx, ky, kz]`: `kz` is the dominant axis of `direction`, and
    /// `kx, ky` are swapped when `direction[kz] < 0` to keep the winding.
    pub(crate) axes: [usize; 3],
    /// The origin's coordinates on the axes `[kx, ky, kz]`.
    pub(crate) axis_origin: Vec3,
    /// Shear `(Sx, Sy, Sz) = (d[kx]/d[kz], d[ky]/d[kz], 1/d[kz])` that maps
    /// the ray to the +z axis of a unit-length ray space.
    pub(crate) shear: Vec3,
}

impl PreparedRay {
    /// The constants of `ray`.
    #[inline]
    pub(crate) fn new(ray: &Ray) -> Self {
        // Written with arrays and selects rather than `Vec3` indexing by a
        // runtime axis (a `match`): the axes differ from ray to ray, and
        // branches on them are mispredicted.
        let d = ray.direction.to_array();
        let o = ray.origin.to_array();
        let a = ray.direction.abs();
        // The first largest |d| component (`Vec3::max_position`).
        let (mut kz, mut max) = (0, a.x);
        if a.y > max {
            (kz, max) = (1, a.y);
        }
        if a.z > max {
            kz = 2;
        }
        // The next two axes, as constants the indexing below knows are in
        // bounds.
        let (mut kx, mut ky) = match kz {
            0 => (1, 2),
            1 => (2, 0),
            _ => (0, 1),
        };
        if d[kz] < 0.0 {
            (kx, ky) = (ky, kx);
        }
        let inv_dz = 1.0 / d[kz];
        Self {
            origin: ray.origin,
            direction: ray.direction,
            axes: [kx, ky, kz],
            axis_origin: Vec3::new(o[kx], o[ky], o[kz]),
            shear: Vec3::new(d[kx] * inv_dz, d[ky] * inv_dz, inv_dz),
        }
    }
}
