//! Rays, and the per-ray constants that the intersection tests share.

use glam::{Vec3, Vec4};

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
        // Written with arrays rather than `Vec3` indexing by a runtime axis
        // (a `match`): the axes differ from ray to ray, and branches on them
        // are mispredicted.
        let d = ray.direction.to_array();
        let o = ray.origin.to_array();
        let [kx, ky, kz] = axes(ray.direction);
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

/// The axes `[kx, ky, kz]` of a ray along `direction` ([`PreparedRay::axes`]).
#[inline(always)]
fn axes(direction: Vec3) -> [usize; 3] {
    let a = direction.abs();
    // The first largest |d| component (`Vec3::max_position`), by selects.
    let (mut kz, mut max) = (0, a.x);
    if a.y > max {
        (kz, max) = (1, a.y);
    }
    if a.z > max {
        kz = 2;
    }
    axes_of(kz, direction.to_array()[kz] < 0.0)
}

/// The axes of four rays, one per lane (x, y and z of each lane's
/// direction): [`axes`] of each lane, by the same comparisons. Per `kz`, the
/// lanes whose axes end with it, and the lanes whose `d[kz] < 0`; the axes of
/// each are [`axes_of`].
#[inline(always)]
pub(crate) fn axes4(direction: &[Vec4; 3]) -> ([u32; 3], u32) {
    let a = [direction[0].abs(), direction[1].abs(), direction[2].abs()];
    let y = a[1].cmpgt(a[0]);
    let z = a[2].cmpgt(Vec4::select(y, a[1], a[0]));
    let kz2 = z.bitmask();
    let kz1 = y.bitmask() & !kz2;
    let kz0 = 0xf & !(kz1 | kz2);
    let negative = |axis: usize| direction[axis].cmplt(Vec4::ZERO).bitmask();
    let negative = (kz0 & negative(0)) | (kz1 & negative(1)) | (kz2 & negative(2));
    ([kz0, kz1, kz2], negative)
}

/// The axes `[kx, ky, kz]` for the dominant axis `kz` (0 to 2) of a
/// direction, `negative` where its `kz` component is negative: `kx, ky` are
/// the next two axes, swapped to keep the winding.
#[inline(always)]
pub(crate) fn axes_of(kz: usize, negative: bool) -> [usize; 3] {
    // Constants the indexing by them knows are in bounds.
    let (mut kx, mut ky) = match kz {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    if negative {
        (kx, ky) = (ky, kx);
    }
    [kx, ky, kz]
}

/// The watertight test's constants of up to four rays, one per lane: lane `i`
/// holds [`PreparedRay::axis_origin`] and [`PreparedRay::shear`] of its ray
/// (on that ray's own axes).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedRays4 {
    /// The origin's coordinates on the axes `[kx, ky, kz]`.
    pub(crate) axis_origin: [Vec4; 3],
    /// The shear `(Sx, Sy, Sz)`.
    pub(crate) shear: [Vec4; 3],
}

impl PreparedRays4 {
    /// `ray` in every lane.
    #[inline(always)]
    pub(crate) fn splat(ray: &PreparedRay) -> Self {
        let (o, s) = (ray.axis_origin, ray.shear);
        Self {
            axis_origin: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            shear: [Vec4::splat(s.x), Vec4::splat(s.y), Vec4::splat(s.z)],
        }
    }

    /// The rays with origins `origin` and directions `direction` (x, y and
    /// z of each lane's ray), all with the axes `axes`: the lanes of
    /// [`PreparedRay::new`], by one division.
    #[inline(always)]
    pub(crate) fn lanes(origin: &[Vec4; 3], direction: &[Vec4; 3], axes: [usize; 3]) -> Self {
        let [kx, ky, kz] = axes;
        let inv_dz = Vec4::ONE / direction[kz];
        Self {
            axis_origin: [origin[kx], origin[ky], origin[kz]],
            shear: [direction[kx] * inv_dz, direction[ky] * inv_dz, inv_dz],
        }
    }
}
