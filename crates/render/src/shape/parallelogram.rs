//! Parallelograms (Mitsuba's `rectangle` through any affine `to_world`):
//! `corner + u·edge_u + v·edge_v` for `(u, v) ∈ [0, 1]²`, traced as their two
//! triangles and sampled by area or, when the edges are perpendicular, by
//! the solid angle they subtend (the spherical rectangle of Ureña et al. 2013).
//!
//! Surface parameters `(b1, b2) = (u, v)`, which are also its uv (Mitsuba's
//! rectangle maps its local `[−1, 1]²` to uv `[0, 1]²` the same way); the
//! front face is along `edge_u × edge_v`.

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp::{self, Rectangle};

use super::{
    Prepared, ShapeKind, SolidAngleDraw, SolidAngleSample, SurfacePoint, Triangle, check_spans,
};
use crate::geometry::{Bounds3, PreparedRay, PrimitiveHit};
use crate::scene::validate::check_finite;

/// The parallelogram `corner + [0,1]·edge_u + [0,1]·edge_v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parallelogram {
    /// One corner.
    pub corner: Vec3,
    /// First edge.
    pub edge_u: Vec3,
    /// Second edge.
    pub edge_v: Vec3,
}

impl Parallelogram {
    /// Its two triangles, `corner, corner + u, far` and `corner, far, corner +
    /// v` (far = corner + u + v), counter-clockwise like the parallelogram:
    /// how the acceleration structure holds it, so that its hits are those of
    /// any mesh that shares its edges.
    pub fn triangles(&self) -> [Triangle; 2] {
        let far = self.corner + self.edge_u + self.edge_v;
        [
            Triangle::new(self.corner, self.corner + self.edge_u, far),
            Triangle::new(self.corner, far, self.corner + self.edge_v),
        ]
    }

    /// Unit normal along `edge_u × edge_v`.
    #[inline]
    pub fn normal(&self) -> Vec3 {
        self.edge_u.cross(self.edge_v).normalize_or_zero()
    }
}

impl ShapeKind for Parallelogram {
    const NAME: &'static str = "rectangle";

    /// The box of its four corners.
    fn bounds(&self) -> Bounds3 {
        let [a, b] = self.triangles();
        a.bounds().union(b.bounds())
    }

    /// The nearer hit on its two triangles, with the surface parameters `(u, v)`.
    fn intersect(&self, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit> {
        let [first, second] = self.triangles();
        // Barycentrics (b1, b2) of p1, p2: the first half is corner + b1·u +
        // b2·(u + v), the second corner + b1·(u + v) + b2·v.
        let hit = first.intersect(ray, t_max).map(|h| PrimitiveHit {
            b1: h.b1 + h.b2,
            ..h
        });
        let t_max = hit.map_or(t_max, |h| h.t);
        match second.intersect(ray, t_max) {
            Some(h) => Some(PrimitiveHit {
                b2: h.b1 + h.b2,
                ..h
            }),
            None => hit,
        }
    }

    /// The surface point at `(u, v) = (b1, b2)`.
    #[inline]
    fn surface_point(&self, b1: f32, b2: f32) -> SurfacePoint {
        SurfacePoint {
            position: self.corner + b1 * self.edge_u + b2 * self.edge_v,
            normal: self.normal(),
            uv: Vec2::new(b1, b2),
            dpdu: self.edge_u,
        }
    }

    /// `|edge_u × edge_v|`.
    #[inline]
    fn area(&self) -> f32 {
        self.edge_u.cross(self.edge_v).length()
    }

    #[inline]
    fn flat_normal(&self) -> Option<Vec3> {
        Some(self.normal())
    }

    fn check(&self) -> Result<(), String> {
        check_finite(&[self.corner, self.edge_u, self.edge_v], "point")?;
        check_spans(self.edge_u, self.edge_v, "rectangle")
    }

    #[inline(always)]
    fn sample_area(&self, u: Vec2, prepared: &Prepared) -> (Vec3, Vec3) {
        let point = warp::sample_parallelogram(u, self.corner, self.edge_u, self.edge_v);
        (point, prepared.normal)
    }

    /// The solid-angle set-up shared by every shading point, when the edges
    /// are perpendicular (a rectangle).
    fn prepare(&self) -> Prepared {
        Prepared {
            normal: self.normal(),
            rectangle: Rectangle::new(self.corner, self.edge_u, self.edge_v),
        }
    }

    #[inline(always)]
    fn sample_solid_angle(&self, p: Vec3, u: Vec2, prepared: &Prepared) -> SolidAngleDraw {
        match prepared.rectangle.as_ref().and_then(|r| r.seen_from(p)) {
            Some(rectangle) => SolidAngleDraw::Sampled(SolidAngleSample {
                position: rectangle.sample(u),
                normal: prepared.normal,
                pdf: rectangle.pdf(),
            }),
            None => SolidAngleDraw::ByArea,
        }
    }

    #[inline]
    fn solid_angle_pdf(&self, p: Vec3, prepared: &Prepared) -> Option<Pdf<SolidAngle>> {
        prepared
            .rectangle
            .as_ref()
            .map(|r| r.pdf_from(p))
            .filter(|pdf| pdf.is_positive())
    }

    /// The centre and `area · n̂` (`edge_u × edge_v`).
    fn centroid_and_area_normal(&self) -> Option<(Vec3, Vec3)> {
        Some((
            self.corner + (self.edge_u + self.edge_v) * 0.5,
            self.edge_u.cross(self.edge_v),
        ))
    }
}
