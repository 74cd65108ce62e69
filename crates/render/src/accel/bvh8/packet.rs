//! Ray packets for the closest hits of coherent batches (a tile's camera
//! rays): four consecutive rays of a batch traced through the BVH together, ray `i` in SIMD lane `i`, so that the rays' constants (in
//! structure of arrays, one division per axis), the traversal (stack, ordering,
//! branches) and each triangle's load are shared by four rays.
//!
//! - **Sub-packets.** The box test reads each axis's near and far plane by the
//!   sign of the direction, and the watertight triangle test reads a triangle
//!   on the ray's axes `[kx, ky, kz]`. A group of four is split into
//!   sub-packets (lane masks) of equal direction signs, each traced on its own
//!   (coherent rays: one); at a leaf a sub-packet's lanes are grouped by their
//!   axes, and each triangle is loaded once per group. Splitting by axes
//!   at the leaves rather than falling back to single rays keeps the mixed
//!   packets (rays near 45°) on this path with one code path. A short
//!   batch end leaves lanes inactive.
//! - **Nodes.** Each used child box is tested against the active lanes by the
//!   single-ray test's code (`intersect_boxes`, with the box in every lane), so
//!   a lane gets the bits, the ROBUST widening and the NaN reasoning of the
//!   single-ray test (module notes of `bvh8`); inactive lanes get the end
//!   `−∞`, which no box meets. With one active lane, that lane's own test of
//!   the eight boxes (lanes = children) is cheaper and gives the same bits.
//!   Children met by some lane are visited nearest first by the least entry
//!   over their lanes; stacked entries keep their lanes and each lane's entry.
//! - **Closest hit.** Each lane's end shrinks to its nearest hit; a popped
//!   entry goes on with the lanes that entered it before their end (the
//!   single-ray cull, per lane), and is dropped when none did.
//! - **Leaves.** Each triangle, in every lane, against the lanes
//!   (`intersect_lanes`, the code of the single-ray test with the other
//!   layout); other primitives lane by lane with the scalar tests.
//!
//! Each lane's result is the single-ray result, to the bit (same primitive,
//! `t`, `b1`, `b2`): its box tests are the same computations, no box holding
//! its nearest hit can be culled, and the triangle test gives the same bits in
//! either layout. The one difference: where two primitives are hit at exactly
//! the same `t` (a shared edge or vertex), the visiting order decides which is
//! reported, and a packet's order can differ from the lone ray's.
//!
//! Measured on the Cornell box (docs/performance.md, "Ray packets"): camera
//! rays' closest hits cost 22 % fewer instructions in packets. Occlusion has
//! no packet path: shadow rays go to independent points of the lights and
//! diverge, and packets of them cost 1–5 % more per direct-lighting sample
//! than single rays on the Cornell box, veach-mis, many-lights and the hazard
//! scene (most shadow rays meet no leaf, where the shared triangle loads pay).

use glam::{BVec4A, Vec4};

use super::{
    ARITY, Bvh8, LEAF, Node, NodeRay, OCTANT_PLANES, PlaneOffset, ROBUST, Rows, Stack, WIDTH,
    intersect_boxes, intersect_node, rows,
};
use crate::geometry::{Hit, PreparedRay, PreparedRays4, PrimitiveHit, Ray, axes_of, axes4};
use crate::shape::{Hits4, Shape, intersect_triangle_lanes};

/// Rays in a packet, one per lane.
const LANES: usize = WIDTH;

/// The vector mask of each lane mask (bit `i`: lane `i`).
const LANE_MASKS: [BVec4A; 16] = {
    let mut masks = [BVec4A::FALSE; 16];
    let mut bits = 0;
    while bits < 16 {
        masks[bits] = BVec4A::new(bits & 1 != 0, bits & 2 != 0, bits & 4 != 0, bits & 8 != 0);
        bits += 1;
    }
    masks
};

/// Up to four consecutive rays of a batch, ray `i` in lane `i` (a short batch
/// end repeats its first ray in the lanes it lacks, which stay inactive).
struct Packet<'a> {
    rays: [&'a Ray; LANES],
    /// Each lane's direction, x, y and z.
    direction: [Vec4; 3],
    /// The box test's constants (with the origins the triangle test reads);
    /// the near and far planes are those of the sub-packet traced
    /// ([`Packet::split`]).
    node_ray: NodeRay,
    /// Per axis, the lanes whose `1/d` is negative.
    negative: [u32; 3],
    /// Each lane's `t_max`.
    t_max: Vec4,
}

impl<'a> Packet<'a> {
    /// The packet of `rays` (one to four).
    #[inline(always)]
    fn new(rays: &'a [Ray]) -> Self {
        let ray = |i: usize| rays.get(i).unwrap_or(&rays[0]);
        let rays = [ray(0), ray(1), ray(2), ray(3)];
        let lanes = |f: fn(&Ray) -> f32| Vec4::new(f(rays[0]), f(rays[1]), f(rays[2]), f(rays[3]));
        let direction = [
            lanes(|r| r.direction.x),
            lanes(|r| r.direction.y),
            lanes(|r| r.direction.z),
        ];
        // Each lane's `1/d` and `(1/d)·ROBUST` as `NodeRay::new` computes
        // them (1/±0 = ±∞), by one division per axis.
        let inv = [
            Vec4::ONE / direction[0],
            Vec4::ONE / direction[1],
            Vec4::ONE / direction[2],
        ];
        Self {
            rays,
            direction,
            node_ray: NodeRay {
                origin: [
                    lanes(|r| r.origin.x),
                    lanes(|r| r.origin.y),
                    lanes(|r| r.origin.z),
                ],
                inv_near: inv,
                inv_far: [inv[0] * ROBUST, inv[1] * ROBUST, inv[2] * ROBUST],
                // Set by `split` for each sub-packet.
                near: OCTANT_PLANES[0].0,
                far: OCTANT_PLANES[0].1,
            },
            negative: [
                inv[0].cmplt(Vec4::ZERO).bitmask(),
                inv[1].cmplt(Vec4::ZERO).bitmask(),
                inv[2].cmplt(Vec4::ZERO).bitmask(),
            ],
            t_max: lanes(|r| r.t_max),
        }
    }

    /// The lanes of `lanes` whose direction signs are those of the first (a
    /// sub-packet), with the box test's planes set for them.
    #[inline(always)]
    fn split(&mut self, lanes: u32) -> u32 {
        let first = lanes.trailing_zeros();
        let mut same = lanes;
        for axis in 0..3 {
            let negative = (self.negative[axis] >> first) & 1;
            // The lanes whose sign bit equals the first lane's.
            same &= !(self.negative[axis] ^ 0u32.wrapping_sub(negative));
            self.node_ray.near[axis] = PlaneOffset::new(2 * axis + negative as usize);
            self.node_ray.far[axis] = PlaneOffset::new(2 * axis + 1 - negative as usize);
        }
        same
    }

    /// `visit(child, lanes, t_near, key)` for each child of `node` that some
    /// of the lanes `active` meet before their end `t_end` (`ROBUST`-scaled),
    /// in slot order: the lanes that meet it, their entry distances, and the
    /// least of those.
    #[inline(always)]
    fn children(
        &self,
        node: &Node,
        active: u32,
        t_end: Vec4,
        mut visit: impl FnMut(u32, u32, Vec4, f32),
    ) {
        if active & (active - 1) == 0 {
            // One lane: its own test of the node's boxes (lanes = children),
            // cheaper than eight boxes against the packet.
            let lane = active.trailing_zeros() as usize;
            let splat = |v: &[Vec4; 3]| {
                [
                    splat_lane(&v[0], lane),
                    splat_lane(&v[1], lane),
                    splat_lane(&v[2], lane),
                ]
            };
            let r = &self.node_ray;
            let ray = NodeRay {
                origin: splat(&r.origin),
                inv_near: splat(&r.inv_near),
                inv_far: splat(&r.inv_far),
                near: r.near,
                far: r.far,
            };
            let t_end: &[f32; 4] = t_end.as_ref();
            let (mut hit, entries) = intersect_node(node, &ray, t_end[lane]);
            while hit != 0 {
                let slot = hit.trailing_zeros() as usize;
                hit &= hit - 1;
                let t = splat_lane(&entries[slot / WIDTH], slot % WIDTH);
                let key: &[f32; 4] = t.as_ref();
                visit(node.children[slot], active, t, key[0]);
            }
            return;
        }
        // Each child's box against the packet (lanes = rays); inactive lanes
        // end at −∞, before any box. The used children come first, and an
        // unused one has reference 0 (the root, never a child).
        let t_end = Vec4::select(LANE_MASKS[active as usize], t_end, Vec4::NEG_INFINITY);
        let (n, f) = (&self.node_ray.near, &self.node_ray.far);
        for (group, planes) in node.planes.iter().enumerate() {
            let near = [*n[0].of(planes), *n[1].of(planes), *n[2].of(planes)];
            let far = [*f[0].of(planes), *f[1].of(planes), *f[2].of(planes)];
            let children = &node.children[WIDTH * group..WIDTH * group + WIDTH];
            if !self.child::<0>(children, &near, &far, t_end, &mut visit)
                || !self.child::<1>(children, &near, &far, t_end, &mut visit)
                || !self.child::<2>(children, &near, &far, t_end, &mut visit)
                || !self.child::<3>(children, &near, &far, t_end, &mut visit)
            {
                return;
            }
        }
    }

    /// Child `L` of a group of `children` with the planes `near`, `far` of
    /// their boxes, against the packet; false when it is unused.
    #[inline(always)]
    fn child<const L: usize>(
        &self,
        children: &[u32],
        near: &[Vec4; 3],
        far: &[Vec4; 3],
        t_end: Vec4,
        visit: &mut impl FnMut(u32, u32, Vec4, f32),
    ) -> bool {
        let child = children[L];
        if child == 0 {
            return false;
        }
        // The child's box in every lane.
        let splat = |v: &[Vec4; 3]| {
            [
                Vec4::splat(v[0][L]),
                Vec4::splat(v[1][L]),
                Vec4::splat(v[2][L]),
            ]
        };
        let (near, far) = (splat(near), splat(far));
        let (hit, t) = intersect_boxes(
            [&near[0], &near[1], &near[2]],
            [&far[0], &far[1], &far[2]],
            &self.node_ray,
            t_end,
        );
        let lanes = hit.bitmask();
        if lanes != 0 {
            let key = Vec4::select(hit, t, Vec4::INFINITY).min_element();
            visit(child, lanes, t, key);
        }
        true
    }
}

/// A sub-packet's lanes grouped by their rays' axes, with each group's
/// constants for the triangle test. One per batch, set in place for each
/// sub-packet: built and returned by value, its 700 bytes cost a `memcpy`
/// per packet.
struct LeafRays {
    /// The sub-packet's lanes.
    lanes: u32,
    /// The groups, then `None` (if fewer than four).
    groups: [Option<LeafGroup>; LANES],
}

/// Lanes whose rays share their axes.
#[derive(Clone, Copy)]
struct LeafGroup {
    lanes: u32,
    /// The block rows the axes read.
    rows: Rows,
    /// The triangle test's constants of the lanes.
    rays: PreparedRays4,
}

impl LeafRays {
    /// No groups.
    const NONE: Self = Self {
        lanes: 0,
        groups: [None; LANES],
    };

    /// Set the sub-packet to the lanes `lanes` of `packet`, and their groups.
    #[inline(always)]
    fn set(&mut self, packet: &Packet, lanes: u32) {
        let (dominant, negative) = axes4(&packet.direction);
        self.lanes = lanes;
        let groups = &mut self.groups;
        let mut count = 0;
        for (kz, &dominant) in dominant.iter().enumerate() {
            for (negative, signs) in [(false, !negative), (true, negative)] {
                let group = lanes & dominant & signs;
                if group != 0 {
                    let axes = axes_of(kz, negative);
                    groups[count] = Some(LeafGroup {
                        lanes: group,
                        rows: rows(axes),
                        rays: PreparedRays4::lanes(
                            &packet.node_ray.origin,
                            &packet.direction,
                            axes,
                        ),
                    });
                    count += 1;
                }
            }
        }
        if count < LANES {
            groups[count] = None;
        }
    }
}

/// A stacked child: its reference, the lanes that entered it and where.
#[derive(Clone, Copy)]
pub(super) struct Entry {
    t: Vec4,
    child: u32,
    lanes: u32,
}

/// The nearest hits so far: `t` is each lane's end (its `t_max` until a hit).
struct Nearest {
    t: Vec4,
    b1: Vec4,
    b2: Vec4,
    /// The slot of each lane's hit, `u32::MAX` for none.
    slot: [u32; LANES],
}

impl Nearest {
    #[inline(always)]
    fn t_max(&self) -> Vec4 {
        self.t
    }

    #[inline(always)]
    fn hits(&mut self, slot: usize, hits: &Hits4) {
        let mask = LANE_MASKS[hits.mask as usize];
        self.t = Vec4::select(mask, hits.t, self.t);
        self.b1 = Vec4::select(mask, hits.b1, self.b1);
        self.b2 = Vec4::select(mask, hits.b2, self.b2);
        let mut lanes = hits.mask;
        while lanes != 0 {
            self.slot[lanes.trailing_zeros() as usize] = slot as u32;
            lanes &= lanes - 1;
        }
    }

    #[inline(always)]
    fn hit(&mut self, slot: usize, lane: usize, hit: PrimitiveHit) {
        let set = |v: &mut Vec4, x: f32| AsMut::<[f32; 4]>::as_mut(v)[lane] = x;
        set(&mut self.t, hit.t);
        set(&mut self.b1, hit.b1);
        set(&mut self.b2, hit.b2);
        self.slot[lane] = slot as u32;
    }
}

impl Bvh8 {
    /// [`Bvh8::closest_hits`] in packets of four consecutive rays.
    // Out of line: one call per batch, which profiles then show.
    #[inline(never)]
    pub(super) fn closest_hits_packets<const N: usize>(
        &self,
        primitives: &[Shape],
        rays: &[Ray],
        hits: &mut [Option<Hit>],
        stack: &mut Stack<Entry, N>,
    ) {
        let Some(root) = self.root else {
            hits.fill(None);
            return;
        };
        let mut leaf_rays = LeafRays::NONE;
        for (rays, hits) in rays.chunks(LANES).zip(hits.chunks_mut(LANES)) {
            let mut packet = Packet::new(rays);
            let mut nearest = Nearest {
                t: packet.t_max,
                b1: Vec4::ZERO,
                b2: Vec4::ZERO,
                slot: [u32::MAX; LANES],
            };
            let mut rest = (1 << rays.len()) - 1;
            while rest != 0 {
                let lanes = packet.split(rest);
                rest &= !lanes;
                leaf_rays.set(&packet, lanes);
                self.closest_packet(primitives, &packet, &leaf_rays, root, &mut nearest, stack);
            }
            for (lane, hit) in hits.iter_mut().enumerate() {
                let slot = nearest.slot[lane];
                *hit = (slot != u32::MAX).then(|| {
                    let lane = |v: &Vec4| AsRef::<[f32; 4]>::as_ref(v)[lane];
                    let hit = PrimitiveHit {
                        t: lane(&nearest.t),
                        b1: lane(&nearest.b1),
                        b2: lane(&nearest.b2),
                    };
                    Hit::new(self.slot_primitives[slot as usize], hit)
                });
            }
        }
    }

    /// The nearest hits of the sub-packet `leaf_rays.lanes` of `packet` into
    /// `nearest`.
    #[inline(always)]
    fn closest_packet<const N: usize>(
        &self,
        primitives: &[Shape],
        packet: &Packet,
        leaf_rays: &LeafRays,
        root: u32,
        nearest: &mut Nearest,
        stack: &mut Stack<Entry, N>,
    ) {
        let (mut next, mut active) = (root, leaf_rays.lanes);
        'traversal: loop {
            if next & LEAF != 0 {
                let block = (next & !LEAF) as usize;
                self.packet_leaf(primitives, block, packet, leaf_rays, active, nearest);
            } else {
                let node = &self.nodes[next as usize];
                // The children met, farthest first by their least entry over
                // the lanes that meet them (of equal ones, the later child
                // last, to be visited first).
                let mut met = [Entry {
                    t: Vec4::ZERO,
                    child: 0,
                    lanes: 0,
                }; ARITY];
                let mut keys = [0f32; ARITY];
                let mut count = 0;
                packet.children(node, active, nearest.t * ROBUST, |child, lanes, t, key| {
                    let mut j = count;
                    while j > 0 && keys[j - 1] < key {
                        met[j] = met[j - 1];
                        keys[j] = keys[j - 1];
                        j -= 1;
                    }
                    met[j] = Entry { t, child, lanes };
                    keys[j] = key;
                    count += 1;
                });
                if count != 0 {
                    for entry in &met[..count - 1] {
                        stack.push(*entry);
                    }
                    (next, active) = (met[count - 1].child, met[count - 1].lanes);
                    continue;
                }
            }
            // Pop the nearest stacked child that a lane entered before its end.
            while let Some(entry) = stack.pop() {
                let lanes = entry.lanes & entry.t.cmple(nearest.t * ROBUST).bitmask();
                if lanes != 0 {
                    (next, active) = (entry.child, lanes);
                    continue 'traversal;
                }
            }
            break;
        }
    }

    /// The hits in leaf `block` of the lanes `active` of a sub-packet, before
    /// each lane's end, into `query`: each triangle's (in lane order), then
    /// each other primitive's.
    #[inline(always)]
    fn packet_leaf(
        &self,
        primitives: &[Shape],
        block: usize,
        packet: &Packet,
        rays: &LeafRays,
        active: u32,
        query: &mut Nearest,
    ) {
        let lanes = u32::from(self.lanes[block]);
        let triangles = lanes & 0xf;
        // A lane is in one group: its triangles are tested in lane order.
        for group in rays.groups.iter().map_while(Option::as_ref) {
            if triangles == 0 || group.lanes & active == 0 {
                continue;
            }
            let b = &self.blocks[block];
            let r = &group.rows;
            let rows = [
                [&b[r[0][0]], &b[r[0][1]], &b[r[0][2]]],
                [&b[r[1][0]], &b[r[1][1]], &b[r[1][2]]],
                [&b[r[2][0]], &b[r[2][1]], &b[r[2][2]]],
            ];
            for lane in 0..WIDTH {
                let test = group.lanes & active;
                if (triangles >> lane) & 1 == 0 {
                    continue;
                }
                let splat = |v: usize, axis: usize| splat_lane(rows[v][axis], lane);
                let p = [
                    [splat(0, 0), splat(0, 1), splat(0, 2)],
                    [splat(1, 0), splat(1, 1), splat(1, 2)],
                    [splat(2, 0), splat(2, 1), splat(2, 2)],
                ];
                let hits = intersect_triangle_lanes(&p, &group.rays, query.t_max(), test);
                if hits.mask != 0 {
                    query.hits(WIDTH * block + lane, &hits);
                }
            }
        }
        let mut others = lanes >> 4;
        while others != 0 {
            let slot = WIDTH * block + others.trailing_zeros() as usize;
            others &= others - 1;
            let primitive = &primitives[self.slot_primitives[slot] as usize];
            let mut test = active;
            while test != 0 {
                let lane = test.trailing_zeros() as usize;
                test &= test - 1;
                let t_max = AsRef::<[f32; 4]>::as_ref(&query.t_max())[lane];
                let ray = PreparedRay::new(packet.rays[lane]);
                if let Some(hit) = primitive.intersect_prepared(&ray, t_max) {
                    query.hit(slot, lane, hit);
                }
            }
        }
    }
}

/// Lane `lane` of `v` in every lane (through an array: `Vec4`'s own indexing
/// branches on the lane).
#[inline(always)]
fn splat_lane(v: &Vec4, lane: usize) -> Vec4 {
    let lanes: &[f32; 4] = v.as_ref();
    Vec4::splat(lanes[lane])
}
