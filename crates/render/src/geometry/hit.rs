//! Hit records: where along a ray a primitive was met, and at which surface
//! parameters.

/// A ray's hit on one primitive.
///
/// The surface parameters `(b1, b2)` depend on the primitive (see
/// [`crate::shape::Shape`]): the barycentric weights of `p1` and `p2`
/// for a triangle, `(φ/2π, θ/π)` for a sphere, the ellipse coordinates
/// `(x, y)` for a disk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimitiveHit {
    /// Ray parameter of the hit, in units of the ray's direction.
    pub t: f32,
    /// First surface parameter.
    pub b1: f32,
    /// Second surface parameter.
    pub b2: f32,
}

/// A ray's closest hit in a list of primitives: a [`PrimitiveHit`] and the
/// index of the primitive in the list.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit, in units of the ray's direction.
    pub t: f32,
    /// Index of the primitive hit, in the order the list was given.
    pub primitive: u32,
    /// First surface parameter (see [`PrimitiveHit`]).
    pub b1: f32,
    /// Second surface parameter (see [`PrimitiveHit`]).
    pub b2: f32,
}

impl Hit {
    /// The hit `hit` on primitive number `primitive`.
    #[inline]
    pub fn new(primitive: u32, hit: PrimitiveHit) -> Self {
        Self {
            t: hit.t,
            primitive,
            b1: hit.b1,
            b2: hit.b2,
        }
    }
}
