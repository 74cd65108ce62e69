//! Triangles: the watertight ray/triangle test of Woop, Benthin and Wald 2013
//! ("Watertight Ray/Triangle Intersection", JCGT 2(1)), with pbrt-v4's
//! conservative bound that keeps hits at or behind the origin out, and the
//! surface point from barycentrics.
//!
//! Watertight: a vertex shared by two triangles is transformed to ray space by
//! the same operations in both, so the edge function of a shared edge comes
//! out as exactly opposite numbers, and a zero is decided in double precision.
//! A ray through a shared edge or vertex therefore never misses both.
//!
//! The test runs on four (triangle, ray) pairs at once, one per lane of a
//! [`Vec4`] ([`intersect_lanes`]): four triangles against one ray (the ray
//! in every lane; the BVH's leaves store their triangles as structure of
//! arrays), four rays against one triangle (the
//! BVH's ray packets, the triangle in every lane), or one pair (the triangle
//! and the ray in every lane). Each lane does exactly the operations of a
//! scalar test in the same order, without fused multiply-adds, so a pair gives
//! the same bits whichever lane and layout it is in.

use glam::{Vec2, Vec3, Vec4};
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp::{self, SphericalTriangle};

use super::{Prepared, ShapeKind, SolidAngleDraw, SolidAngleSample, SurfacePoint, check_spans};
use crate::geometry::rounding::gamma;
use crate::geometry::{Bounds3, PreparedRay, PreparedRays4, PrimitiveHit};
use crate::scene::validate::check_finite;

/// The triangle `p0 p1 p2`; its front face is the counter-clockwise one, with
/// normal along `(p1 − p0) × (p2 − p0)`. Surface parameters `(b1, b2)`: the
/// barycentric weights of `p1` and `p2`, which are also its uv (Mitsuba's
/// parameterisation of a mesh without texture coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// The vertices.
    pub vertices: [Vec3; 3],
}

impl Triangle {
    /// The triangle `p0 p1 p2`.
    #[inline]
    pub fn new(p0: Vec3, p1: Vec3, p2: Vec3) -> Self {
        Self {
            vertices: [p0, p1, p2],
        }
    }

    /// Position `b0·p0 + b1·p1 + b2·p2` (b0 = 1 − b1 − b2).
    #[inline]
    pub fn position(&self, b1: f32, b2: f32) -> Vec3 {
        let p = &self.vertices;
        let b0 = 1.0 - b1 - b2;
        b0 * p[0] + b1 * p[1] + b2 * p[2]
    }

    /// Unit normal along `(p1 − p0) × (p2 − p0)` (zero for a degenerate triangle).
    #[inline]
    pub fn normal(&self) -> Vec3 {
        let [e1, e2] = self.edges();
        e1.cross(e2).normalize_or_zero()
    }

    /// The edges `p1 − p0` and `p2 − p0`.
    #[inline]
    fn edges(&self) -> [Vec3; 2] {
        let p = &self.vertices;
        [p[1] - p[0], p[2] - p[0]]
    }

    /// The surface point at barycentrics `(b1, b2)`, given the unit normal as
    /// [`Triangle::normal`] computes it (precomputed by the caller).
    #[inline]
    pub fn surface_point_with_normal(&self, b1: f32, b2: f32, normal: Vec3) -> SurfacePoint {
        SurfacePoint {
            position: self.position(b1, b2),
            normal,
            uv: Vec2::new(b1, b2),
            dpdu: self.edges()[0],
        }
    }

    /// The spherical triangle the triangle subtends from `p` (Arvo 1995), or
    /// `None` where it is degenerate (then area sampling applies).
    #[inline(always)]
    fn spherical_from(&self, p: Vec3) -> Option<SphericalTriangle> {
        SphericalTriangle::new(p, self.vertices)
    }

    /// Where the ray `p + t·w` (t > 0) meets the triangle's plane; `None`
    /// when it runs parallel to it or away from it.
    #[inline(always)]
    fn plane_hit(&self, p: Vec3, w: Vec3) -> Option<Vec3> {
        let [e1, e2] = self.edges();
        let n = e1.cross(e2);
        let t = (self.vertices[0] - p).dot(n) / w.dot(n);
        if t.is_nan() || t <= 0.0 || t.is_infinite() {
            return None;
        }
        Some(p + w * t)
    }
}

impl ShapeKind for Triangle {
    const NAME: &'static str = "triangle";

    /// The box of the three vertices (exact).
    #[inline]
    fn bounds(&self) -> Bounds3 {
        let p = &self.vertices;
        Bounds3 {
            min: p[0].min(p[1]).min(p[2]),
            max: p[0].max(p[1]).max(p[2]),
        }
    }

    #[inline]
    fn intersect(&self, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit> {
        let [kx, ky, kz] = ray.axes;
        let splat = |v: Vec3| [Vec4::splat(v[kx]), Vec4::splat(v[ky]), Vec4::splat(v[kz])];
        let p = self.vertices.map(splat);
        let hits = intersect_lanes(&p, &PreparedRays4::splat(ray), Vec4::splat(t_max), 1);
        (hits.mask != 0).then(|| hits.lane(0))
    }

    #[inline]
    fn surface_point(&self, b1: f32, b2: f32) -> SurfacePoint {
        self.surface_point_with_normal(b1, b2, self.normal())
    }

    /// `|e1 × e2| / 2`.
    #[inline]
    fn area(&self) -> f32 {
        let [e1, e2] = self.edges();
        0.5 * e1.cross(e2).length()
    }

    #[inline]
    fn flat_normal(&self) -> Option<Vec3> {
        Some(self.normal())
    }

    fn check(&self) -> Result<(), String> {
        check_finite(&self.vertices, "vertex")?;
        let [e1, e2] = self.edges();
        check_spans(e1, e2, "triangle")
    }

    #[inline(always)]
    fn sample_area(&self, u: Vec2, prepared: &Prepared) -> (Vec3, Vec3) {
        let [e1, e2] = self.edges();
        let [_, b1, b2] = warp::sample_uniform_triangle(u);
        (self.vertices[0] + e1 * b1 + e2 * b2, prepared.normal)
    }

    #[inline(always)]
    fn sample_solid_angle(&self, p: Vec3, u: Vec2, prepared: &Prepared) -> SolidAngleDraw {
        let Some(spherical) = self.spherical_from(p) else {
            return SolidAngleDraw::ByArea;
        };
        let w = spherical.sample(u);
        match self.plane_hit(p, w) {
            Some(position) => SolidAngleDraw::Sampled(SolidAngleSample {
                position,
                normal: prepared.normal,
                pdf: spherical.pdf(),
            }),
            None => SolidAngleDraw::Lost,
        }
    }

    #[inline]
    fn solid_angle_pdf(&self, p: Vec3, _prepared: &Prepared) -> Option<Pdf<SolidAngle>> {
        self.spherical_from(p).map(|s| s.pdf())
    }

    /// The centroid and `area · n̂`.
    fn centroid_and_area_normal(&self) -> Option<(Vec3, Vec3)> {
        let [e1, e2] = self.edges();
        Some((self.vertices[0] + (e1 + e2) / 3.0, 0.5 * e1.cross(e2)))
    }
}

/// Four triangles as the test reads them: `p[vertex][role]`, the coordinate
/// of the vertex on the ray's axis `kx`, `ky` or `kz` (see
/// [`PreparedRay::axes`]), one triangle per lane.
pub(crate) type Triangles4 = [[Vec4; 3]; 3];

/// The hits of a ray on four triangles: lane `i` is a hit when bit `i` of
/// `mask` is set, at distance `t[i]` with barycentrics `b1[i]`, `b2[i]`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hits4 {
    pub(crate) mask: u32,
    pub(crate) t: Vec4,
    pub(crate) b1: Vec4,
    pub(crate) b2: Vec4,
}

impl Hits4 {
    /// No hit.
    const MISS: Self = Self {
        mask: 0,
        t: Vec4::ZERO,
        b1: Vec4::ZERO,
        b2: Vec4::ZERO,
    };

    /// The lane of the nearest hit (the first on ties); `mask` must not be 0.
    #[inline(always)]
    pub(crate) fn nearest(&self) -> usize {
        let t = self.t.to_array();
        let mut lanes = self.mask;
        let mut nearest = lanes.trailing_zeros() as usize;
        lanes &= lanes - 1;
        while lanes != 0 {
            let lane = lanes.trailing_zeros() as usize;
            lanes &= lanes - 1;
            if t[lane] < t[nearest] {
                nearest = lane;
            }
        }
        nearest
    }

    /// The hit in lane `lane` (through arrays: `Vec4`'s own indexing
    /// branches on the lane).
    #[inline(always)]
    pub(crate) fn lane(&self, lane: usize) -> PrimitiveHit {
        let lanes = |v: &Vec4| -> f32 { AsRef::<[f32; 4]>::as_ref(v)[lane] };
        PrimitiveHit {
            t: lanes(&self.t),
            b1: lanes(&self.b1),
            b2: lanes(&self.b2),
        }
    }
}

/// The hits in `0 < t < t_max[i]` of lane `i` of `rays` on lane `i` of `p`,
/// for the lanes whose bit is set in `active` (bits 0–3); `p` must be read on
/// the axes of each lane's ray ([`PreparedRay::axes`]). The other lanes may
/// hold anything, NaN included.
#[inline(always)]
pub(crate) fn intersect_lanes(
    p: &Triangles4,
    rays: &PreparedRays4,
    t_max: Vec4,
    active: u32,
) -> Hits4 {
    let [ox, oy, oz] = rays.axis_origin;
    let [sx, sy, sz] = rays.shear;
    // Vertices relative to the ray origin (Woop et al. 2013, §3).
    let relative = |v: &[Vec4; 3]| (v[0] - ox, v[1] - oy, v[2] - oz);
    let (a_x, a_y, a_z) = relative(&p[0]);
    let (b_x, b_y, b_z) = relative(&p[1]);
    let (c_x, c_y, c_z) = relative(&p[2]);
    // Shear to ray space, where the ray is the +z axis: x' = x − Sx·z, y' = y − Sy·z.
    let (ax, ay) = (a_x - sx * a_z, a_y - sy * a_z);
    let (bx, by) = (b_x - sx * b_z, b_y - sy * b_z);
    let (cx, cy) = (c_x - sx * c_z, c_y - sy * c_z);
    // Scaled barycentrics: the 2D edge functions of the origin.
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    let zero = Vec4::ZERO;
    // On an edge in single precision: decide it in double, where the products
    // of floats are exact (the fallback of §3).
    let on_edge = (u.cmpeq(zero) | v.cmpeq(zero) | w.cmpeq(zero)).bitmask() & active;
    if on_edge != 0 {
        (u, v, w) = edges_in_double(on_edge, [ax, ay, bx, by, cx, cy], [u, v, w]);
    }
    // Inside all three edges or outside all three (both faces are hit).
    let negative = u.cmplt(zero) | v.cmplt(zero) | w.cmplt(zero);
    let positive = u.cmpgt(zero) | v.cmpgt(zero) | w.cmpgt(zero);
    let det = u + v + w;
    let inside = !(negative & positive) & det.cmpne(zero);
    let candidates = inside.bitmask() & active;
    if candidates == 0 {
        return Hits4::MISS;
    }
    // Scaled distance: the interpolated ray-space z, z' = Sz·z.
    let (az, bz, cz) = (sz * a_z, sz * b_z, sz * c_z);
    let t_scaled = u * az + v * bz + w * cz;
    let inv_det = Vec4::ONE / det;
    let t = t_scaled * inv_det;
    // The computed t must exceed its own rounding error δt, or the true hit
    // may lie at or behind the origin (pbrt-v4, §6.8.7, "Avoiding
    // intersections behind ray origins"): δt = 3(γ₃ E z + δE z + δz E)/|det|.
    // Since δt ≥ 0, t > δt also means t > 0.
    let max_zt = az.abs().max(bz.abs()).max(cz.abs());
    let max_xt = ax.abs().max(bx.abs()).max(cx.abs());
    let max_yt = ay.abs().max(by.abs()).max(cy.abs());
    let delta_z = gamma(3) * max_zt;
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = u.abs().max(v.abs()).max(w.abs());
    let delta_t =
        3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    let in_range = t.cmpgt(delta_t) & t.cmplt(t_max);
    Hits4 {
        mask: in_range.bitmask() & candidates,
        t,
        b1: v * inv_det,
        b2: w * inv_det,
    }
}

/// The edge functions `(u, v, w)` of the lanes in `lanes` recomputed in double
/// precision from the sheared vertices `[ax, ay, bx, by, cx, cy]`.
#[cold]
#[inline(never)]
fn edges_in_double(lanes: u32, sheared: [Vec4; 6], uvw: [Vec4; 3]) -> (Vec4, Vec4, Vec4) {
    let [ax, ay, bx, by, cx, cy] = sheared.map(|x| x.to_array().map(f64::from));
    let [mut u, mut v, mut w] = uvw.map(|x| x.to_array());
    for i in 0..4 {
        if lanes & (1 << i) != 0 {
            u[i] = (cx[i] * by[i] - cy[i] * bx[i]) as f32;
            v[i] = (ax[i] * cy[i] - ay[i] * cx[i]) as f32;
            w[i] = (bx[i] * ay[i] - by[i] * ax[i]) as f32;
        }
    }
    (Vec4::from(u), Vec4::from(v), Vec4::from(w))
}
