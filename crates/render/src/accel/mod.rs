//! The acceleration structure: the one module the renderer traces rays
//! through. Built once over a list of [`Shape`]s, it answers closest-hit
//! and occlusion queries, one ray at a time or over batches of rays (the
//! interface is batch-first, DESIGN §3.1, so that packet backends slot in
//! behind it). It owns the primitives and what hits need of them (triangle
//! normals, surface points); the backends only trace. The backends are a
//! closed set ([`AccelKind`]), chosen when the structure is built:
//!
//! - `bvh8` (`bvh8.rs`, always built): an 8-wide BVH collapsed from a PLOC
//!   binary BVH built by `obvhs`, with a conservative box test and
//!   four-triangle SIMD leaves. The closest hits of coherent batches go in
//!   packets of four rays (one per SIMD lane), everything else ray by ray,
//!   with one traversal stack per batch; a packet gives each ray its
//!   single-ray hit.
//! - `embree` (`embree.rs`, cargo feature `embree`): Embree 3 traverses
//!   `bvh8`'s leaves (blocks of up to four primitives) as user geometry and
//!   calls `bvh8`'s leaf test back; coherent batches go in 16-ray packets,
//!   incoherent batches and single rays one at a time ([`Coherence`]).

mod bvh8;
#[cfg(feature = "embree")]
mod embree;

use std::fmt;

use glam::Vec3;
use rayon::prelude::*;

use crate::geometry::{Bounds3, Hit, Ray};
use crate::shape::{Shape, SurfacePoint};

/// How alike the rays of a batch are, which decides how a packet backend
/// traces it: packets pay for coherent rays (a tile's camera rays, their
/// shadow rays to a light) and cost for incoherent ones (bounce rays).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coherence {
    /// Nearby origins, similar directions.
    Coherent,
    /// Anything else.
    Incoherent,
}

/// The acceleration backends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccelKind {
    /// Our 8-wide BVH (pure Rust).
    Bvh8,
    /// Embree 3 for triangles (needs the cargo feature `embree`).
    Embree,
}

impl AccelKind {
    /// Every backend.
    pub const ALL: [Self; 2] = [Self::Bvh8, Self::Embree];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bvh8 => "bvh8",
            Self::Embree => "embree",
        }
    }

    /// Whether this build has the backend.
    pub fn is_available(self) -> bool {
        match self {
            Self::Bvh8 => true,
            Self::Embree => cfg!(feature = "embree"),
        }
    }
}

impl Default for AccelKind {
    /// The fastest backend this build has: Embree when the feature is on.
    fn default() -> Self {
        if Self::Embree.is_available() {
            Self::Embree
        } else {
            Self::Bvh8
        }
    }
}

/// Why a structure could not be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AccelError {
    /// The backend is not compiled into this build.
    Unavailable(AccelKind),
    /// Embree reported an error.
    Embree(String),
}

impl fmt::Display for AccelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unavailable(kind) => write!(
                f,
                "the {} backend is not in this build (build with `--features {}`)",
                kind.name(),
                kind.name()
            ),
            Self::Embree(message) => write!(f, "embree: {message}"),
        }
    }
}

impl std::error::Error for AccelError {}

/// The backend in use.
enum Backend {
    Bvh8(bvh8::Bvh8),
    #[cfg(feature = "embree")]
    Embree(embree::EmbreeScene),
}

/// An acceleration structure over a fixed list of primitives.
pub struct Accel {
    backend: Backend,
    /// The primitives, in input order.
    primitives: Vec<Shape>,
    /// The unit normal of each triangle (zero for other primitives), in input
    /// order: computed once rather than at every hit.
    normals: Vec<Vec3>,
    bounds: Bounds3,
}

impl Accel {
    /// Build the `kind` backend over `primitives` (in parallel). Hits name
    /// primitives by their index in this list. An empty list gives a
    /// structure every ray misses.
    pub fn build(primitives: Vec<Shape>, kind: AccelKind) -> Result<Self, AccelError> {
        let backend = match kind {
            AccelKind::Bvh8 => {
                let all: Vec<u32> = (0..primitives.len() as u32).collect();
                Backend::Bvh8(bvh8::Bvh8::build(&primitives, &all))
            }
            #[cfg(feature = "embree")]
            AccelKind::Embree => Backend::Embree(embree::EmbreeScene::build(&primitives)?),
            #[cfg(not(feature = "embree"))]
            AccelKind::Embree => return Err(AccelError::Unavailable(kind)),
        };
        let bounds = primitives
            .iter()
            .fold(Bounds3::EMPTY, |b, p| b.union(p.bounds()));
        let normals = primitives
            .par_iter()
            .map(|p| match p {
                Shape::Triangle(triangle) => triangle.normal(),
                _ => Vec3::ZERO,
            })
            .collect();
        Ok(Self {
            backend,
            primitives,
            normals,
            bounds,
        })
    }

    /// The backend in use.
    pub fn kind(&self) -> AccelKind {
        match self.backend {
            Backend::Bvh8(_) => AccelKind::Bvh8,
            #[cfg(feature = "embree")]
            Backend::Embree(_) => AccelKind::Embree,
        }
    }

    /// The nearest hit of `ray` in `0 < t < ray.t_max`.
    #[inline]
    pub fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        match &self.backend {
            Backend::Bvh8(bvh) => bvh.closest_hit(&self.primitives, ray),
            #[cfg(feature = "embree")]
            Backend::Embree(scene) => scene.closest_hit(&self.primitives, ray),
        }
    }

    /// Whether `ray` hits anything in `0 < t < ray.t_max` (stops at the first
    /// hit found).
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        match &self.backend {
            Backend::Bvh8(bvh) => bvh.occluded(&self.primitives, ray),
            #[cfg(feature = "embree")]
            Backend::Embree(scene) => scene.occluded(&self.primitives, ray),
        }
    }

    /// [`Accel::closest_hit`] of each ray of `rays` into the same place of
    /// `hits`. Both backends trace a coherent batch in packets (`bvh8`: four
    /// consecutive rays; Embree: sixteen) and an incoherent one ray by ray
    /// (packets measured slower for incoherent rays). Each ray's hit is its
    /// [`Accel::closest_hit`], except that of two primitives hit at exactly
    /// the same `t` (a shared edge) either may be named.
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn closest_hits(&self, rays: &[Ray], hits: &mut [Option<Hit>], coherence: Coherence) {
        assert_eq!(rays.len(), hits.len(), "one hit per ray");
        match &self.backend {
            Backend::Bvh8(bvh) => bvh.closest_hits(&self.primitives, rays, hits, coherence),
            #[cfg(feature = "embree")]
            Backend::Embree(scene) => match coherence {
                Coherence::Coherent => scene.closest_hits(&self.primitives, rays, hits),
                Coherence::Incoherent => {
                    for (ray, hit) in rays.iter().zip(hits) {
                        *hit = scene.closest_hit(&self.primitives, ray);
                    }
                }
            },
        }
    }

    /// [`Accel::occluded`] of each ray of `rays` into the same place of
    /// `occluded`. Embree traces coherent batches in packets; bvh8 traces
    /// every batch ray by ray (its packets of shadow rays measured slower).
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn occluded_batch(
        &self,
        rays: &[Ray],
        occluded: &mut [bool],
        #[cfg_attr(not(feature = "embree"), allow(unused_variables))] coherence: Coherence,
    ) {
        assert_eq!(rays.len(), occluded.len(), "one flag per ray");
        match &self.backend {
            Backend::Bvh8(bvh) => bvh.occluded_batch(&self.primitives, rays, occluded),
            #[cfg(feature = "embree")]
            Backend::Embree(scene) => match coherence {
                Coherence::Coherent => scene.occluded_batch(&self.primitives, rays, occluded),
                Coherence::Incoherent => {
                    for (ray, flag) in rays.iter().zip(occluded) {
                        *flag = scene.occluded(&self.primitives, ray);
                    }
                }
            },
        }
    }

    /// The surface point of `hit`, a hit found by this structure: the same
    /// as [`Shape::surface_point`] of its primitive, with what can be
    /// precomputed (triangle normals) precomputed.
    ///
    /// # Panics
    /// If `hit.primitive ≥ len()`.
    ///
    /// Always inlined (into [`crate::world::World`]'s surface hits, which
    /// are inlined into their batch loop; left to the compiler it stays a call).
    #[inline(always)]
    pub fn surface_point(&self, hit: &Hit) -> SurfacePoint {
        let i = hit.primitive as usize;
        match &self.primitives[i] {
            Shape::Triangle(triangle) => {
                triangle.surface_point_with_normal(hit.b1, hit.b2, self.normals[i])
            }
            shape => shape.surface_point(hit.b1, hit.b2),
        }
    }

    /// Primitive number `index` of the list the structure was built from.
    ///
    /// # Panics
    /// If `index ≥ len()`.
    #[inline]
    pub fn primitive(&self, index: u32) -> &Shape {
        &self.primitives[index as usize]
    }

    /// A box holding every primitive ([`Bounds3::EMPTY`] when there is none).
    #[inline]
    pub fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    /// Number of primitives.
    #[inline]
    pub fn len(&self) -> usize {
        self.primitives.len()
    }

    /// Whether there are no primitives.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
