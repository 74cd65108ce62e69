//! The BVH backend: an 8-wide BVH with full-precision child boxes (two groups
//! of four, each tested by one 4-wide SIMD slab test), collapsed from a binary
//! BVH that `obvhs` builds by PLOC (Meister and Bittner 2018) and improves by
//! reinsertion. The collapse chooses nodes and leaves by the surface area
//! heuristic (dynamic programming, as Ylitie et al. 2017 do for their 8-wide
//! trees). Leaves hold up to four primitives, whose triangles are stored as
//! structure of arrays and tested together by one SIMD watertight test.
//!
//! Why not obvhs's compressed 8-wide BVH (CWBVH) and its traversal: on a CPU
//! with 4-wide SIMD, decoding the 8-bit child planes costs as much as the box
//! test itself; its traversal clamps the entry distance to 10⁻⁴ and its box
//! test is not conservative under rounding; its leaves hold at most 3
//! primitives, one lane short of a 4-wide test; and its traversal stack is
//! zero-initialised on every ray. Measured on the 36-triangle room of the
//! accel benchmark, one thread, incoherent rays: our traversal of obvhs's
//! CWBVH ran at 6.2 Mrays/s (closest hit), this BVH at 11.9.
//!
//! Single-ray traversal is latency-bound (a node test or a leaf test waits
//! for the previous one): closest-hit visits hit children nearest entry first
//! (of equal entries, the later child first) and skips stacked ones whose
//! entry lies beyond the current hit; occlusion stops at the first hit. An
//! incoherent batch traces its rays one after another with one stack, which
//! is never zeroed (a ray pops only what it pushed); so does every occlusion
//! batch. The closest hits of a coherent batch are traced in packets of four
//! consecutive rays, one per SIMD lane (`packet.rs`):
//! the box test is the same code with a child's box in every lane, the
//! triangle test the same code with a triangle in every lane, so each ray gets
//! the bits of its single-ray query (of two primitives hit at exactly the same
//! `t`, the packet may name the other). On the 36-triangle Cornell box most
//! of a single-ray query is fixed cost (the ray's constants and its hit
//! record, about 150 instructions, against about 80 per node and 100–220 per
//! leaf visited), which packets share, and that is what docs/performance.md
//! tracks.
//!
//! Robustness of the box test (Ize 2013, "Robust BVH Ray Traversal";
//! pbrt-v4 §6.8.8): the slab distances `(plane − o)·(1/d)` are each within γ₃
//! of the exact ones, so a child is entered when `t_near ≤ (1 + 2⁻²⁰)·t_far`
//! (2⁻²⁰ > 2γ₃ plus the rounding of the products), never missing a box the ray
//! meets; the ray's end is widened alike. Entry is at `t = 0`, with no epsilon.
//! A direction component that is zero gives an infinite reciprocal, and a ray
//! travelling exactly in the plane of a box face a NaN slab distance (0·∞),
//! which can only drop constraints from the min/max reductions (see
//! `intersect_node`): the test stays conservative.

mod coincident;
mod packet;

use std::mem::MaybeUninit;

use glam::{BVec4A, Vec3, Vec4};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};
use rayon::prelude::*;

use super::Coherence;
use crate::geometry::{Hit, PreparedRay, PreparedRays4, PrimitiveHit, Ray};
use crate::shape::{Shape, Triangles4, intersect_triangle_lanes};

/// Primitives of a leaf: the SIMD width.
const WIDTH: usize = 4;

/// Children of a node: two groups of `WIDTH`, tested in parallel.
const ARITY: usize = 8;

/// Groups of `WIDTH` children in a node.
const GROUPS: usize = ARITY / WIDTH;

/// Far slab distances are scaled by this before the comparison with the near
/// ones: 1 + 2⁻²⁰, more than the 1 + 2γ₃ that rounding needs.
const ROBUST: f32 = 1.0 + 1.0 / 1_048_576.0;

/// Bit of a child reference that marks a leaf; the other bits are the index of
/// its block (leaf) or of the node.
const LEAF: u32 = 1 << 31;

/// Share of the binary BVH's nodes reinserted per optimisation batch (obvhs's
/// medium-quality preset).
const REINSERTION_BATCH_RATIO: f32 = 0.05;

/// An inner node: the boxes of its eight children, in two groups of four
/// lanes, and what they are. Unused children have an empty box (`min = +∞`,
/// `max = −∞`), which no ray enters.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
struct Node {
    /// `[min x, max x, min y, max y, min z, max z]` of the children, four
    /// children per group.
    planes: [[Vec4; 6]; GROUPS],
    /// Child references: a node index, or `LEAF | block`.
    children: [u32; ARITY],
}

/// The primitives of a leaf: its triangles as structure of arrays, row
/// `3·vertex + axis` holding that coordinate of each lane's triangle (NaN in
/// lanes without a triangle).
type Block = [Vec4; 9];

/// The BVH with its leaves, over some of the primitives of a list that the
/// caller keeps and passes to each query (the one the tree was built from).
pub(super) struct Bvh8 {
    /// The root: a node, or a leaf when there are at most four primitives;
    /// `None` without primitives.
    root: Option<u32>,
    nodes: Vec<Node>,
    blocks: Vec<Block>,
    /// Per block, the lanes holding triangles (low 4 bits) and other
    /// primitives (high 4 bits).
    lanes: Vec<u8>,
    /// The primitive (index in the list) in each lane of each block,
    /// `4·block + lane`.
    slot_primitives: Vec<u32>,
    /// Entries the traversal stack can need: `ARITY − 1` per level of nodes,
    /// plus one (the inline part of the stack is sized by it).
    stack_size: usize,
}

/// The ray as the box test needs it, each value in every lane (or, for a
/// packet, ray `i` in lane `i`, all with the same direction signs).
struct NodeRay {
    origin: [Vec4; 3],
    /// `1/d` for the near planes.
    inv_near: [Vec4; 3],
    /// `(1/d)·ROBUST` for the far planes: rounded, it is still at least
    /// `(1/d)(1 + 2γ₃)` in magnitude, and scaling a far distance only matters
    /// when it is positive.
    inv_far: [Vec4; 3],
    /// Per axis, the plane of a group of [`Node::planes`] met first (the max
    /// plane when the direction is negative) and the one met last.
    near: [PlaneOffset; 3],
    far: [PlaneOffset; 3],
}

/// One of the six planes of a group of [`Node::planes`], as its byte offset
/// in the group: the box test then reads it without scaling an index (a
/// shift per plane and ray, 0.5 % of a path-traced sample).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PlaneOffset(usize);

impl PlaneOffset {
    /// Plane `index`, which must be below 6 (checked: the only way to make
    /// an offset, so every offset lies in the group).
    #[inline(always)]
    const fn new(index: usize) -> Self {
        assert!(index < 6, "a group has six planes");
        Self(index * size_of::<Vec4>())
    }

    /// This plane of `planes`.
    #[inline(always)]
    fn of(self, planes: &[Vec4; 6]) -> &Vec4 {
        // SAFETY: `PlaneOffset::new` made the offset `index·16` with
        // `index < 6`: it is inside `planes` and a multiple of `Vec4`'s size
        // (so aligned, `planes` being an aligned array of `Vec4`).
        unsafe { &*planes.as_ptr().byte_add(self.0) }
    }
}

impl Node {
    /// No children: every box empty.
    const EMPTY: Self = Self {
        planes: [[
            Vec4::INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::INFINITY,
            Vec4::NEG_INFINITY,
        ]; GROUPS],
        children: [0; ARITY],
    };

    /// Set the box of child `slot`.
    fn set_box(&mut self, slot: usize, b: &Aabb) {
        let (group, lane) = (slot / WIDTH, slot % WIDTH);
        for axis in 0..3 {
            self.planes[group][2 * axis][lane] = b.min[axis];
            self.planes[group][2 * axis + 1][lane] = b.max[axis];
        }
    }
}

/// Per octant of a direction (bit `a` set where `1/d[a] < 0`), the indices in
/// [`Node::planes`] of the planes met first and last on each axis
/// ([`NodeRay::near`], [`NodeRay::far`]).
const OCTANT_PLANES: [([PlaneOffset; 3], [PlaneOffset; 3]); 8] = {
    let mut planes = [([PlaneOffset(0); 3], [PlaneOffset(0); 3]); 8];
    let mut octant = 0;
    while octant < 8 {
        let mut axis = 0;
        while axis < 3 {
            let negative = (octant >> axis) & 1;
            planes[octant].0[axis] = PlaneOffset::new(2 * axis + negative);
            planes[octant].1[axis] = PlaneOffset::new(2 * axis + 1 - negative);
            axis += 1;
        }
        octant += 1;
    }
    planes
};

impl NodeRay {
    #[inline(always)]
    fn new(ray: &Ray) -> Self {
        let d = ray.direction;
        // 1/±0 = ±∞ (see the module notes on NaN).
        let inv = Vec4::ONE / Vec4::new(d.x, d.y, d.z, 1.0);
        let (near, far) = OCTANT_PLANES[inv.cmplt(Vec4::ZERO).bitmask() as usize & 7];
        let inv_far = (inv * ROBUST).to_array();
        let inv = inv.to_array();
        Self {
            origin: [
                Vec4::splat(ray.origin.x),
                Vec4::splat(ray.origin.y),
                Vec4::splat(ray.origin.z),
            ],
            inv_near: [
                Vec4::splat(inv[0]),
                Vec4::splat(inv[1]),
                Vec4::splat(inv[2]),
            ],
            inv_far: [
                Vec4::splat(inv_far[0]),
                Vec4::splat(inv_far[1]),
                Vec4::splat(inv_far[2]),
            ],
            near,
            far,
        }
    }
}

/// Where a ray reads a block's rows: `[vertex][role]` for its axes `kx, ky, kz`.
type Rows = [[usize; 3]; 3];

#[inline(always)]
fn rows(axes: [usize; 3]) -> Rows {
    let [kx, ky, kz] = axes;
    [
        [kx, ky, kz],
        [3 + kx, 3 + ky, 3 + kz],
        [6 + kx, 6 + ky, 6 + kz],
    ]
}

/// The constants of the triangle tests of `ray` in the leaves: the prepared
/// ray in every lane and the rows its axes read. The other primitives of a
/// leaf get the [`PreparedRay`] rebuilt from them ([`LeafRay::prepared`],
/// rare), so that it is not kept in memory for every ray.
#[derive(Clone, Copy)]
pub(super) struct LeafRay {
    rays: PreparedRays4,
    rows: Rows,
}

impl LeafRay {
    #[inline(always)]
    pub(super) fn new(ray: &Ray) -> Self {
        let prepared = PreparedRay::new(ray);
        Self {
            rays: PreparedRays4::splat(&prepared),
            rows: rows(prepared.axes),
        }
    }

    /// [`LeafRay::new`] as a call, for the queries that need it only for
    /// some rays (occlusion): inlined, the compiler would compute parts of it
    /// for every ray.
    #[inline(never)]
    fn new_out_of_line(ray: &Ray) -> Self {
        Self::new(ray)
    }

    /// The [`PreparedRay`] of `ray` (the one [`LeafRay::new`] was made from),
    /// from lane 0 of the splats: the bits of `PreparedRay::new(ray)`.
    #[inline(always)]
    fn prepared(&self, ray: &Ray) -> PreparedRay {
        let lane0 = |v: &[Vec4; 3]| Vec3::new(v[0].x, v[1].x, v[2].x);
        PreparedRay {
            origin: ray.origin,
            direction: ray.direction,
            axes: self.rows[0],
            axis_origin: lane0(&self.rays.axis_origin),
            shear: lane0(&self.rays.shear),
        }
    }
}

/// A block's triangles as the test reads them.
#[inline(always)]
fn load(block: &Block, rows: &Rows) -> Triangles4 {
    let vertex = |r: &[usize; 3]| [block[r[0]], block[r[1]], block[r[2]]];
    [vertex(&rows[0]), vertex(&rows[1]), vertex(&rows[2])]
}

/// The slab test of four (box, ray) pairs, one per lane, for `t` in
/// `[0, t_end]` (`t_end`: the ray's end times `ROBUST`): `near` and `far`
/// hold the boxes' planes that the ray meets first and last on each axis
/// (`ray.near`, `ray.far` of a group of [`Node::planes`]), a box per lane or one box in
/// every lane, and `ray` is one ray in every lane or (a packet) a ray per
/// lane. The lanes where the ray meets the box, and the entry distance in
/// each lane (never NaN).
#[inline(always)]
fn intersect_boxes(
    near: [&Vec4; 3],
    far: [&Vec4; 3],
    ray: &NodeRay,
    t_end: Vec4,
) -> (BVec4A, Vec4) {
    let slab = |axis: usize| {
        let o = ray.origin[axis];
        (
            (*near[axis] - o) * ray.inv_near[axis],
            (*far[axis] - o) * ray.inv_far[axis],
        )
    };
    let (near_x, far_x) = slab(0);
    let (near_y, far_y) = slab(1);
    let (near_z, far_z) = slab(2);
    // Balanced for latency. `max`/`min` return their second operand when
    // one is NaN, and the second operands of the last step are never NaN,
    // so a NaN slab distance (0·∞: a ray travelling exactly in the plane of
    // a box face) can only drop constraints: the test stays conservative.
    let t_near = near_x.max(near_y).max(near_z.max(Vec4::ZERO));
    let t_far = far_x.min(far_y).min(far_z.min(t_end));
    (t_near.cmple(t_far), t_near)
}

/// The children of `node` whose boxes the ray meets in `[0, t_end]` (`t_end`:
/// the ray's end times `ROBUST`), as a mask, and the entry distance of each.
#[inline(always)]
fn intersect_node(node: &Node, ray: &NodeRay, t_end: f32) -> (u32, [Vec4; GROUPS]) {
    let mut mask = 0;
    let mut entry = [Vec4::ZERO; GROUPS];
    let (n, f) = (&ray.near, &ray.far);
    for (group, p) in node.planes.iter().enumerate() {
        let near = [n[0].of(p), n[1].of(p), n[2].of(p)];
        let far = [f[0].of(p), f[1].of(p), f[2].of(p)];
        let (hit, t_near) = intersect_boxes(near, far, ray, Vec4::splat(t_end));
        mask |= hit.bitmask() << (WIDTH * group);
        entry[group] = t_near;
    }
    (mask, entry)
}

impl Bvh8 {
    /// Build over the primitives `subset` of `primitives` (indices into it):
    /// boxes in parallel, a binary BVH by PLOC with reinsertion (obvhs's
    /// medium-quality settings; long runs of coincident primitives kept out of
    /// it, so that it stays O(n log n)), collapsed to eight wide. Hits name
    /// primitives by their index in `primitives`.
    pub(super) fn build(primitives: &[Shape], subset: &[u32]) -> Self {
        let boxes: Vec<Aabb> = subset
            .par_iter()
            .map(|&i| {
                let b = primitives[i as usize].bounds();
                Aabb::new(b.min.into(), b.max.into())
            })
            .collect();
        let mut scene = Self {
            root: None,
            nodes: Vec::new(),
            blocks: Vec::new(),
            lanes: Vec::new(),
            slot_primitives: Vec::new(),
            stack_size: 1,
        };
        if subset.is_empty() {
            return scene;
        }
        // Runs of coincident primitives go to PLOC as one box each, and
        // come back as multi-primitive leaves (see `coincident`).
        let items = coincident::Items::of(&boxes);
        let ploc_boxes = items.as_ref().map_or(&boxes, |items| &items.boxes);
        let mut bvh2 = PlocBuilder::with_capacity(ploc_boxes.len()).build(
            PlocSearchDistance::Medium,
            ploc_boxes,
            (0..ploc_boxes.len() as u32).collect(),
            SortPrecision::U64,
            3,
        );
        ReinsertionOptimizer::default().run(&mut bvh2, REINSERTION_BATCH_RATIO, None);
        if let Some(items) = &items {
            items.expand(&mut bvh2);
        }
        scene.collapse(&bvh2, &boxes, primitives, subset);
        scene
    }

    /// Build the nodes and leaves from the binary BVH, choosing which binary
    /// nodes become 8-wide nodes, leaves, or are skipped, by minimising the
    /// surface area heuristic over all such choices (dynamic programming, as
    /// in Ylitie et al. 2017, §4, for 8-wide trees).
    /// `boxes` and the binary BVH's primitive indices are those of `subset`.
    fn collapse(&mut self, bvh2: &Bvh2, boxes: &[Aabb], primitives: &[Shape], subset: &[u32]) {
        let plan = CollapsePlan::new(bvh2);
        // Work: a binary node (or, for oversized binary leaves, a run of
        // primitives) to turn into child `slot` of node `parent` (or the root).
        enum Subtree {
            Binary(usize),
            Primitives(Vec<u32>),
        }
        let mut work = vec![(Subtree::Binary(0), None, 0)];
        let mut deepest = 0;
        while let Some((subtree, parent, level)) = work.pop() {
            let children: Vec<(Subtree, Aabb)> = match subtree {
                Subtree::Binary(n) if plan.leaf[n] => {
                    let leaf = plan.primitives(bvh2, n);
                    self.leaf(&leaf, primitives, subset, parent, &mut deepest, level);
                    continue;
                }
                Subtree::Primitives(list) if list.len() <= WIDTH => {
                    self.leaf(&list, primitives, subset, parent, &mut deepest, level);
                    continue;
                }
                Subtree::Binary(n) if !bvh2.nodes[n].is_leaf() => plan
                    .children(bvh2, n)
                    .into_iter()
                    .map(|c| (Subtree::Binary(c), *bvh2.nodes[c].aabb()))
                    .collect(),
                // More primitives than a leaf holds in one binary leaf (a run
                // of coincident primitives: obvhs's PLOC makes leaves of one),
                // or in a part of one: split it into up to eight by medians.
                subtree => {
                    let mut list = match subtree {
                        Subtree::Binary(n) => plan.primitives(bvh2, n),
                        Subtree::Primitives(list) => list,
                    };
                    coincident::split_run(&mut list, boxes)
                        .into_iter()
                        .map(|part| {
                            let run = &list[part];
                            let b = run
                                .iter()
                                .fold(Aabb::empty(), |b, &i| b.union(&boxes[i as usize]));
                            (Subtree::Primitives(run.to_vec()), b)
                        })
                        .collect()
                }
            };
            let index = self.nodes.len();
            let mut node = Node::EMPTY;
            for (slot, (subtree, b)) in children.into_iter().enumerate() {
                node.set_box(slot, &b);
                work.push((subtree, Some((index, slot)), level + 1));
            }
            self.nodes.push(node);
            self.link(parent, index as u32);
            deepest = deepest.max(level + 1);
        }
        self.stack_size = (ARITY - 1) * deepest + 1;
        // A root leaf would send every ray into the triangle test; behind a
        // node, a ray that misses the whole tree's box costs one box test (the
        // emitter-only BVH of a scene with one small light is such a tree).
        if let Some(leaf) = self.root.filter(|&root| root & LEAF != 0) {
            let mut node = Node::EMPTY;
            node.set_box(0, &boxes.iter().fold(Aabb::empty(), |b, x| b.union(x)));
            node.children[0] = leaf;
            self.nodes.push(node);
            self.root = Some(0);
            self.stack_size = ARITY;
        }
    }

    /// Make a leaf of `leaf` (at most four indices into `subset`) as child
    /// `parent`.
    fn leaf(
        &mut self,
        leaf: &[u32],
        primitives: &[Shape],
        subset: &[u32],
        parent: Option<(usize, usize)>,
        deepest: &mut usize,
        level: usize,
    ) {
        let block = self.blocks.len();
        assert!(block < LEAF as usize, "too many leaves");
        let mut rows = [Vec4::NAN; 9];
        let (mut triangles, mut others) = (0u8, 0u8);
        let mut slots = [u32::MAX; WIDTH];
        for (lane, &local) in leaf.iter().enumerate() {
            let index = subset[local as usize];
            slots[lane] = index;
            match primitives[index as usize] {
                Shape::Triangle(triangle) => {
                    for (vertex, p) in triangle.vertices.into_iter().enumerate() {
                        for axis in 0..3 {
                            rows[3 * vertex + axis][lane] = p[axis];
                        }
                    }
                    triangles |= 1 << lane;
                }
                _ => others |= 1 << lane,
            }
        }
        self.blocks.push(rows);
        self.lanes.push(triangles | (others << 4));
        self.slot_primitives.extend(slots);
        self.link(parent, LEAF | block as u32);
        *deepest = (*deepest).max(level);
    }

    /// Point child `parent` (or the root) at `child`.
    fn link(&mut self, parent: Option<(usize, usize)>, child: u32) {
        match parent {
            Some((node, slot)) => self.nodes[node].children[slot] = child,
            None => self.root = Some(child),
        }
    }

    /// Number of leaves (blocks of up to four primitives).
    #[cfg(feature = "embree")]
    pub(super) fn leaf_count(&self) -> usize {
        self.blocks.len()
    }

    /// The primitives (indices in the list) of leaf `block`.
    #[cfg(feature = "embree")]
    pub(super) fn leaf_primitives(&self, block: usize) -> impl Iterator<Item = u32> + '_ {
        let lanes = self.lanes[block];
        (0..WIDTH)
            .filter(move |lane| (lanes | lanes >> 4) & (1 << lane) != 0)
            .map(move |lane| self.slot_primitives[WIDTH * block + lane])
    }

    /// The primitive (index in the list) in `slot` of a leaf (the slots of
    /// [`Bvh8::intersect_leaf`]'s hits).
    #[cfg(feature = "embree")]
    #[inline]
    pub(super) fn slot_primitive(&self, slot: usize) -> u32 {
        self.slot_primitives[slot]
    }

    /// The hits of `ray` in leaf `block` before `t_max`, through `found(slot,
    /// hit)`: the triangles' nearest (if any), then each other primitive's.
    /// Returns the new end of the ray.
    #[inline(always)]
    pub(super) fn intersect_leaf(
        &self,
        primitives: &[Shape],
        block: usize,
        ray: &Ray,
        leaf_ray: &LeafRay,
        mut t_max: f32,
        mut found: impl FnMut(usize, PrimitiveHit),
    ) -> f32 {
        let lanes = u32::from(self.lanes[block]);
        let triangles = lanes & 0xf;
        if triangles != 0 {
            let four = load(&self.blocks[block], &leaf_ray.rows);
            let hits =
                intersect_triangle_lanes(&four, &leaf_ray.rays, Vec4::splat(t_max), triangles);
            if hits.mask != 0 {
                let lane = hits.nearest();
                let hit = hits.lane(lane);
                t_max = hit.t;
                found(WIDTH * block + lane, hit);
            }
        }
        let mut others = lanes >> 4;
        if others != 0 {
            let prepared = leaf_ray.prepared(ray);
            while others != 0 {
                let slot = WIDTH * block + others.trailing_zeros() as usize;
                others &= others - 1;
                let primitive = &primitives[self.slot_primitives[slot] as usize];
                if let Some(hit) = primitive.intersect_prepared(&prepared, t_max) {
                    t_max = hit.t;
                    found(slot, hit);
                }
            }
        }
        t_max
    }
    /// The nearest hit of `ray` in `0 < t < ray.t_max`; `primitives` is the
    /// list the tree was built from. Always inlined (into the emitter-only
    /// rays' [`crate::world::World::emission_along`], as a profile-guided
    /// build does: 15 instructions per MIS sample less than the call).
    #[inline(always)]
    pub(super) fn closest_hit(&self, primitives: &[Shape], ray: &Ray) -> Option<Hit> {
        // A stack that holds what the tree can need in small trees, and spills
        // to the heap only in the rare deep traversals of large ones.
        if self.stack_size <= 16 {
            self.closest_hit_with::<16, true>(primitives, ray, &mut Stack::new())
        } else {
            self.closest_hit_with::<32, true>(primitives, ray, &mut Stack::new())
        }
    }

    /// [`Bvh8::closest_hit`] of each ray of `rays` into the same place of
    /// `hits` (as long): a coherent batch in packets of four consecutive rays
    /// (see `packet.rs`), an incoherent one ray by ray; one stack and one
    /// entry into the traversal code for the batch.
    pub(super) fn closest_hits(
        &self,
        primitives: &[Shape],
        rays: &[Ray],
        hits: &mut [Option<Hit>],
        coherence: Coherence,
    ) {
        match (coherence, self.stack_size <= 16) {
            (Coherence::Coherent, true) => {
                self.closest_hits_packets(primitives, rays, hits, &mut Stack::<_, 16>::new());
            }
            (Coherence::Coherent, false) => {
                self.closest_hits_packets(primitives, rays, hits, &mut Stack::<_, 32>::new());
            }
            (Coherence::Incoherent, true) => self.closest_hits_with::<16>(primitives, rays, hits),
            (Coherence::Incoherent, false) => self.closest_hits_with::<32>(primitives, rays, hits),
        }
    }

    // Out of line: one call per batch, which profiles then show. The stack
    // is this function's own, not the caller's: the compiler can then keep
    // its length in a register rather than in memory.
    #[inline(never)]
    fn closest_hits_with<const N: usize>(
        &self,
        primitives: &[Shape],
        rays: &[Ray],
        hits: &mut [Option<Hit>],
    ) {
        let stack = &mut Stack::<_, N>::new();
        for (ray, hit) in rays.iter().zip(hits) {
            *hit = self.closest_hit_with::<N, false>(primitives, ray, stack);
        }
    }

    #[inline(always)]
    /// `LAZY`: prepare the leaf tests' constants only when the ray first
    /// reaches a leaf — for single rays, mostly emitter-only rays, which most
    /// often miss the small emitter tree (MIS −48 instructions per sample);
    /// a batch's rays nearly all reach leaves, and the check cost them.
    fn closest_hit_with<const N: usize, const LAZY: bool>(
        &self,
        primitives: &[Shape],
        ray: &Ray,
        stack: &mut Stack<(u32, f32), N>,
    ) -> Option<Hit> {
        let root = self.root?;
        let mut leaf_ray = (!LAZY).then(|| LeafRay::new(ray));
        let node_ray = NodeRay::new(ray);
        let mut t_max = ray.t_max;
        let mut closest: Option<(usize, PrimitiveHit)> = None;
        let mut next = root;
        'traversal: loop {
            if next & LEAF != 0 {
                let block = (next & !LEAF) as usize;
                let leaf_ray = leaf_ray.get_or_insert_with(|| LeafRay::new_out_of_line(ray));
                t_max =
                    self.intersect_leaf(primitives, block, ray, leaf_ray, t_max, |slot, hit| {
                        closest = Some((slot, hit));
                    });
            } else {
                let node = &self.nodes[next as usize];
                let (mask, t_near) = intersect_node(node, &node_ray, t_max * ROBUST);
                if mask != 0 {
                    let rest = mask & (mask - 1);
                    if rest == 0 {
                        next = node.children[mask.trailing_zeros() as usize];
                        continue;
                    }
                    // Several children: visit the nearest entry first, and
                    // stack the others farthest first; of equal entries, the
                    // later child first.
                    let t: [f32; ARITY] = concat_groups(t_near);
                    if rest & (rest - 1) == 0 {
                        // Two, the common case: no sort.
                        let (a, b) = (
                            mask.trailing_zeros() as usize,
                            rest.trailing_zeros() as usize,
                        );
                        let (near, far) = if t[a] < t[b] { (a, b) } else { (b, a) };
                        stack.push((node.children[far], t[far]));
                        next = node.children[near];
                        continue;
                    }
                    let (mut refs, mut ts) = ([0u32; ARITY], [0f32; ARITY]);
                    let mut count = 0;
                    let mut m = mask;
                    while m != 0 {
                        let lane = m.trailing_zeros() as usize;
                        m &= m - 1;
                        let mut j = count;
                        while j > 0 && ts[j - 1] < t[lane] {
                            refs[j] = refs[j - 1];
                            ts[j] = ts[j - 1];
                            j -= 1;
                        }
                        refs[j] = node.children[lane];
                        ts[j] = t[lane];
                        count += 1;
                    }
                    for j in 0..count - 1 {
                        stack.push((refs[j], ts[j]));
                    }
                    next = refs[count - 1];
                    continue;
                }
            }
            // Pop the nearest stacked child that may still hold a hit.
            while let Some((child, t)) = stack.pop() {
                if t <= t_max * ROBUST {
                    next = child;
                    continue 'traversal;
                }
            }
            break;
        }
        closest.map(|(slot, hit)| Hit::new(self.slot_primitives[slot], hit))
    }

    /// Whether `ray` hits anything in `0 < t < ray.t_max`; `primitives` is
    /// the list the tree was built from.
    #[inline]
    pub(super) fn occluded(&self, primitives: &[Shape], ray: &Ray) -> bool {
        if self.stack_size <= 16 {
            self.occluded_with(primitives, ray, &mut Stack::<_, 16>::new())
        } else {
            self.occluded_with(primitives, ray, &mut Stack::<_, 32>::new())
        }
    }

    /// [`Bvh8::occluded`] of each ray of `rays` into the same place of
    /// `occluded` (as long), ray by ray with one stack, coherent or not
    /// (packets of shadow rays measured slower: `packet.rs`).
    pub(super) fn occluded_batch(&self, primitives: &[Shape], rays: &[Ray], occluded: &mut [bool]) {
        if self.stack_size <= 16 {
            self.occluded_batch_with::<16>(primitives, rays, occluded);
        } else {
            self.occluded_batch_with::<32>(primitives, rays, occluded);
        }
    }

    // Out of line, with its own stack: as `closest_hits_with`.
    #[inline(never)]
    fn occluded_batch_with<const N: usize>(
        &self,
        primitives: &[Shape],
        rays: &[Ray],
        occluded: &mut [bool],
    ) {
        let stack = &mut Stack::<_, N>::new();
        for (ray, flag) in rays.iter().zip(occluded) {
            *flag = self.occluded_with(primitives, ray, stack);
        }
    }

    #[inline(always)]
    fn occluded_with<const N: usize>(
        &self,
        primitives: &[Shape],
        ray: &Ray,
        stack: &mut Stack<(u32, f32), N>,
    ) -> bool {
        let Some(root) = self.root else {
            return false;
        };
        // A batch's previous ray may have stopped at a hit with entries left.
        stack.clear();
        let node_ray = NodeRay::new(ray);
        // The triangle test's constants, once a leaf is reached: most shadow
        // rays leave the tree without meeting one.
        let mut leaf_ray: Option<LeafRay> = None;
        let t_max = ray.t_max;
        let mut next = root;
        loop {
            if next & LEAF != 0 {
                let block = (next & !LEAF) as usize;
                let leaf_ray = leaf_ray.get_or_insert_with(|| LeafRay::new_out_of_line(ray));
                let mut hit = false;
                self.intersect_leaf(primitives, block, ray, leaf_ray, t_max, |_, _| hit = true);
                if hit {
                    return true;
                }
            } else {
                let node = &self.nodes[next as usize];
                let (mut mask, _) = intersect_node(node, &node_ray, t_max * ROBUST);
                if mask != 0 {
                    next = node.children[mask.trailing_zeros() as usize];
                    mask &= mask - 1;
                    while mask != 0 {
                        stack.push((node.children[mask.trailing_zeros() as usize], 0.0));
                        mask &= mask - 1;
                    }
                    continue;
                }
            }
            match stack.pop() {
                Some((child, _)) => next = child,
                None => return false,
            }
        }
    }
}

/// Surface area heuristic costs, per unit of box area, of testing a node's
/// eight boxes (two 4-wide tests) and a leaf's primitives (one four-lane test).
const NODE_COST: f32 = 1.0;
const LEAF_COST: f32 = 1.2;

/// The SAH cost, per unit of area, of a leaf of `count` primitives (one
/// block, so at most four).
fn leaf_cost(count: usize) -> f32 {
    if count <= WIDTH {
        LEAF_COST
    } else {
        f32::INFINITY
    }
}

/// The optimal collapse of a binary BVH into an 8-wide one: for each binary
/// node, whether it becomes a leaf, and how its subtree is spread over at
/// most `j` child slots of an 8-wide node at the least cost.
struct CollapsePlan {
    /// Whether a binary node is a leaf (at most four primitives, and cheaper so).
    leaf: Vec<bool>,
    /// Per binary node and `j = 1..=8` (index `j − 1`): the number of slots
    /// the best spread over at most `j` slots uses, and for two or more how
    /// many of them go to the left child.
    spread: Vec<[(u8, u8); ARITY]>,
    /// Per inner binary node, how many of an 8-wide node's slots its left
    /// child gets when the node becomes an 8-wide node.
    node_split: Vec<u8>,
}

impl CollapsePlan {
    fn new(bvh2: &Bvh2) -> Self {
        let n = bvh2.nodes.len();
        let mut leaf = vec![false; n];
        let mut spread = vec![[(1u8, 0u8); ARITY]; n];
        let mut node_split = vec![0u8; n];
        // Post-order without recursion: a node is costed once its children
        // are. A subtree's primitive count and costs (cost[j − 1]: the least
        // cost of the subtree spread over at most j slots) are needed only
        // by its parent, so they live on a stack as deep as the tree — the
        // right subtree is finished first, then the left, so the left's
        // values are on top — not in 36 bytes per binary node.
        let mut values: Vec<(u32, [f32; ARITY])> = Vec::new();
        let mut pending = vec![(0usize, false)];
        while let Some((x, children_done)) = pending.pop() {
            let node = &bvh2.nodes[x];
            let area = node.aabb().half_area();
            if node.is_leaf() {
                leaf[x] = node.prim_count as usize <= WIDTH;
                let blocks = (node.prim_count as usize).div_ceil(WIDTH) as f32;
                let own = if leaf[x] {
                    area * leaf_cost(node.prim_count as usize)
                } else {
                    area * (NODE_COST + LEAF_COST * blocks)
                };
                values.push((node.prim_count, [own; ARITY]));
                continue;
            }
            let (l, r) = (node.first_index as usize, node.first_index as usize + 1);
            if !children_done {
                pending.extend([(x, true), (l, false), (r, false)]);
                continue;
            }
            let (count_l, cost_l) = values.pop().expect("the left subtree's values");
            let (count_r, cost_r) = values.pop().expect("the right subtree's values");
            let count = count_l + count_r;
            // The best split of j slots between the children.
            let split = |j: usize| {
                (1..j)
                    .map(|i| (cost_l[i - 1] + cost_r[j - i - 1], i as u8))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .unwrap_or((f32::INFINITY, 0))
            };
            let (children_cost, left) = split(ARITY);
            node_split[x] = left;
            let as_node = area * NODE_COST + children_cost;
            let as_leaf = area * leaf_cost(count as usize);
            leaf[x] = as_leaf <= as_node;
            let mut cost = [f32::INFINITY; ARITY];
            cost[0] = as_leaf.min(as_node);
            for j in 2..=ARITY {
                let (c, i) = split(j);
                if c < cost[j - 2] {
                    cost[j - 1] = c;
                    spread[x][j - 1] = (j as u8, i);
                } else {
                    cost[j - 1] = cost[j - 2];
                    spread[x][j - 1] = spread[x][j - 2];
                }
            }
            values.push((count, cost));
        }
        Self {
            leaf,
            spread,
            node_split,
        }
    }

    /// The binary nodes that become the child slots of the 8-wide node
    /// made from the inner binary node `x`.
    fn children(&self, bvh2: &Bvh2, x: usize) -> Vec<usize> {
        let first = bvh2.nodes[x].first_index as usize;
        let left = self.node_split[x] as usize;
        let mut slots = Vec::with_capacity(ARITY);
        self.slots(bvh2, first, left, &mut slots);
        self.slots(bvh2, first + 1, ARITY - left, &mut slots);
        slots
    }

    /// The slots of `x`'s subtree spread over at most `j` slots.
    fn slots(&self, bvh2: &Bvh2, x: usize, j: usize, out: &mut Vec<usize>) {
        let (used, left) = self.spread[x][j - 1];
        if used <= 1 {
            out.push(x);
        } else {
            let first = bvh2.nodes[x].first_index as usize;
            self.slots(bvh2, first, left as usize, out);
            self.slots(bvh2, first + 1, used as usize - left as usize, out);
        }
    }

    /// The primitives under binary node `x`.
    fn primitives(&self, bvh2: &Bvh2, x: usize) -> Vec<u32> {
        let mut list = Vec::new();
        let mut pending = vec![x];
        while let Some(n) = pending.pop() {
            let b = &bvh2.nodes[n];
            if b.is_leaf() {
                let first = b.first_index as usize;
                list.extend_from_slice(
                    &bvh2.primitive_indices[first..first + b.prim_count as usize],
                );
            } else {
                pending.extend([b.first_index as usize + 1, b.first_index as usize]);
            }
        }
        list
    }
}

/// The lanes of the groups of entry distances, in child order.
#[inline(always)]
fn concat_groups(groups: [Vec4; GROUPS]) -> [f32; ARITY] {
    let mut t = [0.0; ARITY];
    for (group, g) in groups.iter().enumerate() {
        t[WIDTH * group..WIDTH * group + WIDTH].copy_from_slice(&g.to_array());
    }
    t
}

/// The traversal stack: child references with what culls them (a ray's
/// entry distance; a packet's lanes and theirs), `N` on the stack, more
/// (rarely) on the heap. The inline entries start uninitialised: a ray pops
/// only what it pushed, so zeroing them (a `memset` per ray, 5 % of a
/// closest-hit query on small trees) buys nothing.
struct Stack<T: Copy, const N: usize> {
    /// Entries `0..min(len, N)` are initialised.
    inline: [MaybeUninit<T>; N],
    len: usize,
    /// Entries `N..len`.
    spill: Vec<T>,
}

impl<T: Copy, const N: usize> Stack<T, N> {
    #[inline(always)]
    fn new() -> Self {
        Self {
            inline: [const { MaybeUninit::uninit() }; N],
            len: 0,
            spill: Vec::new(),
        }
    }

    #[inline(always)]
    fn push(&mut self, entry: T) {
        if self.len < N {
            self.inline[self.len].write(entry);
        } else {
            self.spill.push(entry);
        }
        self.len += 1;
    }

    #[inline(always)]
    fn clear(&mut self) {
        self.len = 0;
        self.spill.clear();
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        if self.len < N {
            // SAFETY: entry `len < N` was written by the push that raised
            // `len` past it, and nothing has popped it since.
            Some(unsafe { self.inline[self.len].assume_init() })
        } else {
            self.spill.pop()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Node, OCTANT_PLANES, PlaneOffset, Stack};
    use glam::Vec4;

    #[test]
    fn plane_offsets_read_the_planes_they_name() {
        let mut planes = [Vec4::ZERO; 6];
        for (i, p) in planes.iter_mut().enumerate() {
            *p = Vec4::splat(i as f32);
        }
        for i in 0..6 {
            assert_eq!(*PlaneOffset::new(i).of(&planes), planes[i]);
        }
        // Octant bit `a`: the direction is negative on axis `a`, so the max
        // plane `2a + 1` is met first.
        for (octant, (near, far)) in OCTANT_PLANES.iter().enumerate() {
            for axis in 0..3 {
                let negative = (octant >> axis) & 1;
                assert_eq!(near[axis], PlaneOffset::new(2 * axis + negative));
                assert_eq!(far[axis], PlaneOffset::new(2 * axis + 1 - negative));
            }
        }
        let node = Node::EMPTY;
        assert_eq!(*OCTANT_PLANES[0].0[0].of(&node.planes[1]), Vec4::INFINITY);
    }

    #[test]
    #[should_panic(expected = "six planes")]
    fn a_plane_offset_past_the_group_is_refused() {
        let _ = PlaneOffset::new(6);
    }

    #[test]
    fn the_stack_spills_to_the_heap_and_pops_in_order() {
        let mut stack = Stack::<(u32, f32), 4>::new();
        for i in 0..100 {
            stack.push((i, i as f32));
        }
        for i in (0..100).rev() {
            assert_eq!(stack.pop(), Some((i, i as f32)));
        }
        assert_eq!(stack.pop(), None);
    }

    #[test]
    fn a_cleared_stack_is_empty_and_reusable() {
        let mut stack = Stack::<(u32, f32), 4>::new();
        for i in 0..10 {
            stack.push((i, 0.0));
        }
        stack.clear();
        for _ in 0..10 {
            assert_eq!(stack.pop(), None);
        }
        for i in 0..6 {
            stack.push((100 + i, 1.0));
        }
        for i in (0..6).rev() {
            assert_eq!(stack.pop(), Some((100 + i, 1.0)));
        }
        assert_eq!(stack.pop(), None);
    }
}
