//! The Embree 3 backend (cargo feature `embree`, linking the system's
//! `libembree3` through the `embree` crate's raw bindings): Embree builds and
//! traverses its BVH over the leaves of a [`Bvh8`] — blocks of up to four
//! primitives — as user geometry, and calls back into `bvh8`'s leaf test for
//! them (the four triangles of a block in one SIMD test).
//!
//! Why user geometry rather than Embree's triangles: Embree's triangle test
//! is not watertight even with `RTC_SCENE_FLAG_ROBUST` (Embree issue #387),
//! and its hit distances carry other rounding errors than ours, for which our
//! origin offsets (Wächter–Binder bounds of *our* test) are not sized. Tried
//! on the geometry tests: rays fell through shared edges (5 in the edge test),
//! axis-parallel rays in face planes missed, and 30 % of the rays spawned off
//! huge triangles hit their own surface. With our tests behind Embree's
//! traversal, every hit — its `t`, its `(b1, b2)`, its primitive — is what
//! `bvh8` reports, up to ties in `t`. Embree's box test is not conservative
//! either (robust mode or not): with exact boxes 243 rays of the edge test
//! fell through and rays in the plane of an axis-aligned triangle missed it,
//! so the boxes Embree gets are widened (see `bounds`). Spheres and disks,
//! which Embree lacks, come for free the same way.
//!
//! Why leaves rather than single primitives: a callback per primitive and
//! lane cost more than Embree's traversal itself (a Cornell-box camera ray:
//! ~690 of ~1 150 instructions in the callbacks); a block of four is one
//! callback and one four-wide test per lane. The `Bvh8` is built in full
//! (its inner nodes go unused here): its SAH collapse is what groups the
//! primitives into leaves.
//!
//! Batches go to Embree in 16-ray packets (`rtcIntersect16`, `rtcOccluded16`,
//! coherent context), single rays through `rtcIntersect1`/`rtcOccluded1`
//! (incoherent context). Rays start at `tnear = 0` from the offset origins the
//! integrators spawn; our tests keep `0 < t < t_max` open at both ends.

use std::ptr;

use embree::sys::{
    RTCBounds, RTCBoundsFunctionArguments, RTCBuildQuality, RTCDevice, RTCError, RTCGeometryType,
    RTCHit, RTCHit16, RTCIntersectContext, RTCIntersectContextFlags,
    RTCIntersectFunctionNArguments, RTCOccludedFunctionNArguments, RTCRay, RTCRay16, RTCRayHit,
    RTCRayHit16, RTCScene, RTCSceneFlags, rtcAttachGeometry, rtcCommitGeometry, rtcCommitScene,
    rtcGetDeviceError, rtcIntersect1, rtcIntersect16, rtcNewDevice, rtcNewGeometry, rtcNewScene,
    rtcOccluded1, rtcOccluded16, rtcReleaseDevice, rtcReleaseGeometry, rtcReleaseScene,
    rtcSetGeometryBoundsFunction, rtcSetGeometryIntersectFunction, rtcSetGeometryOccludedFunction,
    rtcSetGeometryUserData, rtcSetGeometryUserPrimitiveCount, rtcSetSceneBuildQuality,
    rtcSetSceneFlags,
};
use glam::Vec3;

use super::AccelError;
use super::bvh8::{Bvh8, LeafRay};
use crate::geometry::{Bounds3, Hit, PrimitiveHit, Ray};
use crate::shape::Shape;

/// Relative widening of the primitives' boxes (see `bounds`).
const BOX_PAD: f32 = 1.0 / 1_048_576.0;

/// Rays per Embree packet.
const PACKET: usize = 16;

/// Embree's "no geometry" id (`RTC_INVALID_GEOMETRY_ID`).
const INVALID_ID: u32 = u32::MAX;

/// A packet's valid mask: `-1` for active lanes, `0` for the rest; aligned
/// like the packet.
#[repr(C, align(64))]
struct Valid([i32; PACKET]);

/// Embree's scene over the leaves of a [`Bvh8`] of the primitives.
pub(super) struct EmbreeScene {
    device: RTCDevice,
    scene: RTCScene,
    /// The leaves Embree's user primitives are (primitive `i` = leaf `i`).
    leaves: Bvh8,
}

// SAFETY: the scene is committed in `build` and never changed afterwards;
// Embree's query functions may be called on a committed scene from any number
// of threads at once (Embree 3 API, "Thread safety"), our callbacks only read
// (the leaves, through each query's context), and the handles are released
// only by `drop`, which has the value to itself.
unsafe impl Send for EmbreeScene {}
unsafe impl Sync for EmbreeScene {}

impl Drop for EmbreeScene {
    fn drop(&mut self) {
        // SAFETY: both handles were created by `build` and are released once.
        unsafe {
            if !self.scene.is_null() {
                rtcReleaseScene(self.scene);
            }
            rtcReleaseDevice(self.device);
        }
    }
}

/// The intersection context our callbacks receive: Embree's, first (Embree
/// passes a pointer to it), followed by the primitives and leaves the query
/// traces, its rays, and each ray prepared for `bvh8`'s leaf test once, not
/// once per leaf met. A callback finds a lane's ray by the ray's `id`, its
/// lane in the packet (0 for a single ray), which Embree carries to the
/// callbacks whichever way it traverses. (Preparing a shadow ray only when it first
/// meets a leaf, as `bvh8` does, measured slower here: most shadow rays meet
/// one of Embree's leaf boxes.)
#[repr(C)]
struct Context<'a> {
    rtc: RTCIntersectContext,
    primitives: &'a [Shape],
    leaves: &'a Bvh8,
    rays: &'a [Ray],
    prepared: &'a [LeafRay],
}

impl<'a> Context<'a> {
    /// The context of a query of `rays` (one, or a packet's), `prepared`
    /// lane by lane.
    fn new(
        flags: RTCIntersectContextFlags,
        primitives: &'a [Shape],
        leaves: &'a Bvh8,
        rays: &'a [Ray],
        prepared: &'a [LeafRay],
    ) -> Self {
        Self {
            // `rtcInitIntersectContext`: no filter, not inside an instance.
            rtc: RTCIntersectContext {
                flags,
                filter: None,
                instID: [INVALID_ID],
            },
            primitives,
            leaves,
            rays,
            prepared,
        }
    }

    /// The nearest hit, as (primitive, hit), of leaf `leaf` on lane `lane` of
    /// the `n`-wide ray at `words`, before the lane's `tfar`.
    ///
    /// # Safety
    /// `words` must point at an `RTCRayN` of `n` lanes of this context's query.
    #[inline(always)]
    unsafe fn intersect_lane(
        &self,
        leaf: usize,
        words: *const f32,
        n: usize,
        lane: usize,
    ) -> Option<(u32, PrimitiveHit)> {
        // SAFETY: forwarded to the caller; both words lie within the ray part.
        let (id, t_max) = unsafe {
            (
                *words.add(field::ID * n + lane).cast::<u32>(),
                *words.add(field::TFAR * n + lane),
            )
        };
        let id = id as usize;
        debug_assert!(id < self.rays.len() && id < self.prepared.len());
        // SAFETY: a lane's `id` is its lane in the query's packet (`fill16`;
        // 0 for a single ray), within both slices.
        let (ray, prepared) =
            unsafe { (self.rays.get_unchecked(id), self.prepared.get_unchecked(id)) };
        // Each hit the leaf reports is nearer than the one before.
        let mut nearest = None;
        self.leaves
            .intersect_leaf(self.primitives, leaf, ray, prepared, t_max, |slot, hit| {
                nearest = Some((slot, hit));
            });
        nearest.map(|(slot, hit)| (self.leaves.slot_primitive(slot), hit))
    }

    fn as_rtc(&mut self) -> *mut RTCIntersectContext {
        ptr::from_mut(self).cast()
    }
}

/// What the bounds callback reads during `build`'s commit (the geometry's
/// user data).
struct BuildData<'a> {
    primitives: &'a [Shape],
    leaves: &'a Bvh8,
}

impl EmbreeScene {
    /// Build over `primitives`: a [`Bvh8`] for its leaves, then one user
    /// geometry of as many primitives (the leaves), high build quality,
    /// robust traversal.
    pub(super) fn build(primitives: &[Shape]) -> Result<Self, AccelError> {
        let all: Vec<u32> = (0..primitives.len() as u32).collect();
        let leaves = Bvh8::build(primitives, &all);
        // SAFETY: plain Embree API use: every handle is checked before use;
        // the bounds callback reads `data` only during `rtcCommitScene`,
        // while it lives here.
        unsafe {
            let device = rtcNewDevice(ptr::null());
            if device.is_null() {
                return Err(error_message(rtcGetDeviceError(ptr::null_mut())));
            }
            let built = Self {
                device,
                scene: rtcNewScene(device),
                leaves,
            };
            if built.scene.is_null() {
                return Err(error_message(rtcGetDeviceError(device)));
            }
            rtcSetSceneFlags(built.scene, RTCSceneFlags::ROBUST);
            rtcSetSceneBuildQuality(built.scene, RTCBuildQuality::HIGH);
            let data = BuildData {
                primitives,
                leaves: &built.leaves,
            };
            if built.leaves.leaf_count() > 0 {
                let geometry = rtcNewGeometry(device, RTCGeometryType::USER);
                if geometry.is_null() {
                    return Err(error_message(rtcGetDeviceError(device)));
                }
                rtcSetGeometryUserPrimitiveCount(geometry, built.leaves.leaf_count() as u32);
                // The bounds callback finds the leaves as the geometry's user
                // data (only then: queries pass them in their context).
                let user = ptr::from_ref(&data).cast_mut().cast();
                rtcSetGeometryUserData(geometry, user);
                rtcSetGeometryBoundsFunction(geometry, Some(bounds), user);
                rtcSetGeometryIntersectFunction(geometry, Some(intersect));
                rtcSetGeometryOccludedFunction(geometry, Some(occluded));
                rtcCommitGeometry(geometry);
                rtcAttachGeometry(built.scene, geometry);
                rtcReleaseGeometry(geometry);
            }
            rtcCommitScene(built.scene);
            match rtcGetDeviceError(device) {
                RTCError::NONE => Ok(built),
                error => Err(error_message(error)),
            }
        }
    }

    /// `query` (an Embree call) with the incoherent context of the single
    /// ray `ray`, prepared for our tests.
    #[inline(always)]
    fn with_single_ray(
        &self,
        primitives: &[Shape],
        ray: &Ray,
        query: impl FnOnce(*mut RTCIntersectContext),
    ) {
        let prepared = [LeafRay::new(ray)];
        let mut context = Context::new(
            RTCIntersectContextFlags::INCOHERENT,
            primitives,
            &self.leaves,
            std::slice::from_ref(ray),
            &prepared,
        );
        query(context.as_rtc());
    }

    /// `query` (an Embree call) with the coherent context of the packet
    /// `rays` (up to 16), prepared for our tests.
    #[inline(always)]
    fn with_packet(
        &self,
        primitives: &[Shape],
        rays: &[Ray],
        query: impl FnOnce(*mut RTCIntersectContext),
    ) {
        let prepared = prepare16(rays);
        let mut context = Context::new(
            RTCIntersectContextFlags::COHERENT,
            primitives,
            &self.leaves,
            rays,
            &prepared,
        );
        query(context.as_rtc());
    }

    /// The nearest hit of `ray` among `primitives` (the list of `build`).
    #[inline]
    pub(super) fn closest_hit(&self, primitives: &[Shape], ray: &Ray) -> Option<Hit> {
        let mut ray_hit = RTCRayHit {
            ray: rtc_ray(ray),
            hit: RTCHit {
                Ng_x: 0.0,
                Ng_y: 0.0,
                Ng_z: 0.0,
                u: 0.0,
                v: 0.0,
                primID: INVALID_ID,
                geomID: INVALID_ID,
                instID: [INVALID_ID],
            },
        };
        self.with_single_ray(primitives, ray, |context| {
            // SAFETY: a committed scene, our context, a valid ray.
            unsafe { rtcIntersect1(self.scene, context, &mut ray_hit) }
        });
        (ray_hit.hit.geomID != INVALID_ID).then_some(Hit {
            t: ray_hit.ray.tfar,
            primitive: ray_hit.hit.primID,
            b1: ray_hit.hit.u,
            b2: ray_hit.hit.v,
        })
    }

    /// Whether `ray` is blocked.
    #[inline]
    pub(super) fn occluded(&self, primitives: &[Shape], ray: &Ray) -> bool {
        let mut rtc = rtc_ray(ray);
        self.with_single_ray(primitives, ray, |context| {
            // SAFETY: a committed scene, our context, a valid ray.
            unsafe { rtcOccluded1(self.scene, context, &mut rtc) }
        });
        // An occluded ray has `tfar = −∞`.
        rtc.tfar < 0.0
    }

    /// Closest hits of a coherent batch, 16 rays per packet.
    pub(super) fn closest_hits(
        &self,
        primitives: &[Shape],
        rays: &[Ray],
        hits: &mut [Option<Hit>],
    ) {
        for (rays, hits) in rays.chunks(PACKET).zip(hits.chunks_mut(PACKET)) {
            // Built in place (returned from a function, the packet was
            // copied into the ray-hit).
            let mut ray_hit = RTCRayHit16 {
                ray: EMPTY_PACKET,
                hit: RTCHit16 {
                    Ng_x: [0.0; PACKET],
                    Ng_y: [0.0; PACKET],
                    Ng_z: [0.0; PACKET],
                    u: [0.0; PACKET],
                    v: [0.0; PACKET],
                    primID: [INVALID_ID; PACKET],
                    geomID: [INVALID_ID; PACKET],
                    instID: [[INVALID_ID; PACKET]],
                },
            };
            let valid = fill16(&mut ray_hit.ray, rays);
            self.with_packet(primitives, rays, |context| {
                // SAFETY: a committed scene, our context, a 64-byte aligned
                // mask and packet (their types' alignment).
                unsafe { rtcIntersect16(valid.0.as_ptr(), self.scene, context, &mut ray_hit) }
            });
            for (lane, hit) in hits.iter_mut().enumerate() {
                *hit = (ray_hit.hit.geomID[lane] != INVALID_ID).then_some(Hit {
                    t: ray_hit.ray.tfar[lane],
                    primitive: ray_hit.hit.primID[lane],
                    b1: ray_hit.hit.u[lane],
                    b2: ray_hit.hit.v[lane],
                });
            }
        }
    }

    /// Occlusion of a coherent batch, 16 rays per packet.
    pub(super) fn occluded_batch(&self, primitives: &[Shape], rays: &[Ray], occluded: &mut [bool]) {
        for (rays, flags) in rays.chunks(PACKET).zip(occluded.chunks_mut(PACKET)) {
            let mut packet = EMPTY_PACKET;
            let valid = fill16(&mut packet, rays);
            self.with_packet(primitives, rays, |context| {
                // SAFETY: as in `closest_hits`.
                unsafe { rtcOccluded16(valid.0.as_ptr(), self.scene, context, &mut packet) }
            });
            for (lane, flag) in flags.iter_mut().enumerate() {
                *flag = packet.tfar[lane] < 0.0;
            }
        }
    }
}

/// Offsets, in 4-byte words per lane, of the fields of Embree's N-wide
/// structure-of-arrays rays (`RTCRayN`, `RTCRayHitN`): field `f` of lane `l`
/// is word `f·N + l`.
mod field {
    pub(super) const TFAR: usize = 8;
    pub(super) const ID: usize = 10;
    pub(super) const U: usize = 15;
    pub(super) const V: usize = 16;
    pub(super) const PRIM_ID: usize = 17;
    pub(super) const GEOM_ID: usize = 18;
}

/// Embree's bounds callback: the box of leaf `primID`.
///
/// # Safety
/// Called by Embree during `build`'s commit, with the geometry's user data
/// pointing at its [`BuildData`].
unsafe extern "C" fn bounds(args: *const RTCBoundsFunctionArguments) {
    // SAFETY: Embree passes valid arguments; the user pointer is `build`'s data.
    unsafe {
        let args = &*args;
        let data = &*args.geometryUserPtr.cast::<BuildData>();
        let b = data
            .leaves
            .leaf_primitives(args.primID as usize)
            .fold(Bounds3::EMPTY, |b, p| {
                b.union(data.primitives[p as usize].bounds())
            });
        // Widened by 2⁻²⁰ of the largest coordinate: Embree's box test, robust
        // mode or not, drops rays in the plane of a flat box (an axis-aligned
        // triangle) and some that graze its edges; no box is flat after this.
        let pad =
            Vec3::splat(b.min.abs().max(b.max.abs()).max_element() * BOX_PAD + f32::MIN_POSITIVE);
        let b = Bounds3 {
            min: b.min - pad,
            max: b.max + pad,
        };
        *args.bounds_o = RTCBounds {
            lower_x: b.min.x,
            lower_y: b.min.y,
            lower_z: b.min.z,
            align0: 0.0,
            upper_x: b.max.x,
            upper_y: b.max.y,
            upper_z: b.max.z,
            align1: 0.0,
        };
    }
}

/// Embree's intersection callback: our test of leaf `primID` on each valid
/// lane, recording the nearest hit before the lane's `tfar`.
///
/// # Safety
/// Called by Embree during a query with our [`Context`].
unsafe extern "C" fn intersect(args: *const RTCIntersectFunctionNArguments) {
    // SAFETY: Embree passes valid arguments, `N` lanes of a ray-hit and mask,
    // and the context the query was given (a `Context`).
    unsafe {
        let args = &*args;
        let context = &*args.context.cast::<Context>();
        let leaf = args.primID as usize;
        let n = args.N as usize;
        let words = args.rayhit.cast::<f32>();
        for lane in 0..n {
            if *args.valid.add(lane) == 0 {
                continue;
            }
            if let Some((primitive, hit)) = context.intersect_lane(leaf, words, n, lane) {
                let set = |f: usize, value: f32| *words.add(f * n + lane) = value;
                let set_id = |f: usize, value: u32| *words.add(f * n + lane).cast::<u32>() = value;
                set(field::TFAR, hit.t);
                set(field::U, hit.b1);
                set(field::V, hit.b2);
                set_id(field::PRIM_ID, primitive);
                // `instID` stays the `RTC_INVALID_GEOMETRY_ID` the query
                // set: no query is inside an instance.
                set_id(field::GEOM_ID, args.geomID);
            }
        }
    }
}

/// Embree's occlusion callback: marks each valid lane that leaf `primID`
/// blocks by `tfar = −∞`.
///
/// # Safety
/// As [`intersect`].
unsafe extern "C" fn occluded(args: *const RTCOccludedFunctionNArguments) {
    // SAFETY: as in `intersect`, with a ray instead of a ray-hit.
    unsafe {
        let args = &*args;
        let context = &*args.context.cast::<Context>();
        let leaf = args.primID as usize;
        let n = args.N as usize;
        let words = args.ray.cast::<f32>();
        for lane in 0..n {
            if *args.valid.add(lane) != 0 && context.intersect_lane(leaf, words, n, lane).is_some()
            {
                *words.add(field::TFAR * n + lane) = f32::NEG_INFINITY;
            }
        }
    }
}

/// `ray` for Embree.
#[inline]
fn rtc_ray(ray: &Ray) -> RTCRay {
    RTCRay {
        org_x: ray.origin.x,
        org_y: ray.origin.y,
        org_z: ray.origin.z,
        tnear: 0.0,
        dir_x: ray.direction.x,
        dir_y: ray.direction.y,
        dir_z: ray.direction.z,
        time: 0.0,
        tfar: ray.t_max,
        mask: u32::MAX,
        id: 0,
        flags: 0,
    }
}

/// A packet of unused lanes ([`fill16`] fills the used ones).
const EMPTY_PACKET: RTCRay16 = RTCRay16 {
    org_x: [0.0; PACKET],
    org_y: [0.0; PACKET],
    org_z: [0.0; PACKET],
    tnear: [0.0; PACKET],
    dir_x: [0.0; PACKET],
    dir_y: [0.0; PACKET],
    dir_z: [1.0; PACKET],
    time: [0.0; PACKET],
    tfar: [0.0; PACKET],
    mask: [u32::MAX; PACKET],
    id: [0; PACKET],
    flags: [0; PACKET],
};

/// Up to 16 rays into the lanes of `packet` (an [`EMPTY_PACKET`]), with the
/// mask of its used lanes.
#[inline]
fn fill16(packet: &mut RTCRay16, rays: &[Ray]) -> Valid {
    let mut valid = Valid([0; PACKET]);
    for (lane, ray) in rays.iter().enumerate() {
        packet.org_x[lane] = ray.origin.x;
        packet.org_y[lane] = ray.origin.y;
        packet.org_z[lane] = ray.origin.z;
        packet.dir_x[lane] = ray.direction.x;
        packet.dir_y[lane] = ray.direction.y;
        packet.dir_z[lane] = ray.direction.z;
        packet.tfar[lane] = ray.t_max;
        packet.id[lane] = lane as u32;
        valid.0[lane] = -1;
    }
    valid
}

/// Up to 16 rays prepared for our tests (unused lanes: the first ray again).
/// Inlined, so that the array is built where the caller keeps it, not
/// copied there.
#[inline(always)]
fn prepare16(rays: &[Ray]) -> [LeafRay; PACKET] {
    let first = LeafRay::new(&rays[0]);
    std::array::from_fn(|lane| rays.get(lane).map_or(first, LeafRay::new))
}

/// The error for an Embree error code.
fn error_message(error: RTCError) -> AccelError {
    AccelError::Embree(format!("{error:?}"))
}
