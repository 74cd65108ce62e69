//! Coincident primitives, kept away from PLOC: many primitives whose centres
//! fall in one cell of PLOC's Morton grid (copies of one triangle, identical
//! or concentric spheres) make obvhs's PLOC quadratic. Equal Morton codes
//! leave it equal merge costs, or costs that grow along the run, so that
//! neighbours rarely agree to pair: each pass merges about one pair of the
//! run, a run of n takes n passes over all nodes, and the tree is a chain of
//! depth n (16 000 copies of one triangle: 4.8 s). Such a run goes to PLOC as
//! one box, and comes back as one leaf that the collapse splits by medians
//! ([`split_run`]): O(m log m) for a run of m.
//!
//! Scenes without such runs build exactly as before: PLOC gets the same boxes
//! in the same order.

use std::ops::Range;

use glam::DVec3;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::ploc::morton::morton_encode_u64_unorm;
use rayon::prelude::*;

use super::{ARITY, WIDTH};

/// The longest run of equal Morton codes left to PLOC. Its cost grows with
/// the square of the longest run (about `run²/2` node visits per run), so a
/// bound keeps it linear; and ordinary meshes (a quad's two triangles share
/// their centre) stay below it, so their trees do not change.
const MAX_RUN: usize = 16;

/// What PLOC builds over when there are long runs: items, each a primitive
/// or a run of coincident ones, with its box.
pub(super) struct Items {
    /// The box of each item (of all its primitives).
    pub(super) boxes: Vec<Aabb>,
    /// The primitives (indices into the build's boxes) of the items, item
    /// after item; item `i` holds `members[starts[i]..starts[i + 1]]`.
    members: Vec<u32>,
    starts: Vec<u32>,
}

impl Items {
    /// The items of `boxes` when some Morton cell holds more than
    /// [`MAX_RUN`] centres; `None` when PLOC can take the boxes themselves.
    pub(super) fn of(boxes: &[Aabb]) -> Option<Self> {
        let mut sorted = morton_codes(boxes);
        sorted.par_sort_unstable();
        let longest = sorted
            .chunk_by(|a, b| a == b)
            .map(<[u64]>::len)
            .max()
            .unwrap_or(0);
        if longest <= MAX_RUN {
            return None;
        }
        let codes = morton_codes(boxes);
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        order.par_sort_unstable_by_key(|&i| (codes[i as usize], i));
        let mut items = Self {
            boxes: Vec::new(),
            members: Vec::with_capacity(boxes.len()),
            starts: vec![0],
        };
        for run in order.chunk_by(|&a, &b| codes[a as usize] == codes[b as usize]) {
            if run.len() > MAX_RUN {
                items.push(run, boxes);
            } else {
                run.iter().for_each(|&i| items.push(&[i], boxes));
            }
        }
        Some(items)
    }

    fn push(&mut self, members: &[u32], boxes: &[Aabb]) {
        let b = members
            .iter()
            .fold(Aabb::empty(), |b, &i| b.union(&boxes[i as usize]));
        self.boxes.push(b);
        self.members.extend_from_slice(members);
        self.starts.push(self.members.len() as u32);
    }

    /// Turns `bvh2`, built over the items, into a tree over their
    /// primitives: each leaf holds the primitives of its items.
    pub(super) fn expand(&self, bvh2: &mut Bvh2) {
        let mut indices = Vec::with_capacity(self.members.len());
        let mut pending = vec![0];
        while let Some(n) = pending.pop() {
            let node = &mut bvh2.nodes[n];
            if !node.is_leaf() {
                let first = node.first_index as usize;
                pending.extend([first, first + 1]);
                continue;
            }
            let start = indices.len();
            let first = node.first_index as usize;
            for &item in &bvh2.primitive_indices[first..first + node.prim_count as usize] {
                let (a, b) = (self.starts[item as usize], self.starts[item as usize + 1]);
                indices.extend_from_slice(&self.members[a as usize..b as usize]);
            }
            node.first_index = start as u32;
            node.prim_count = (indices.len() - start) as u32;
        }
        bvh2.primitive_indices = indices;
    }
}

/// The Morton code PLOC sorts each box by (obvhs 0.4, `SortPrecision::U64`):
/// its centre on a 2²¹ grid per axis over the boxes' union.
fn morton_codes(boxes: &[Aabb]) -> Vec<u64> {
    let total = boxes.iter().fold(Aabb::empty(), |t, b| t.union(b));
    let scale = 1.0 / total.diagonal().as_dvec3();
    let offset: DVec3 = -total.min.as_dvec3() * scale;
    boxes
        .par_iter()
        .map(|b| morton_encode_u64_unorm(b.center().as_dvec3() * scale + offset))
        .collect()
}

/// Splits `run` (indices into `boxes`, more than [`WIDTH`] of them) in place
/// into up to eight parts of nearby primitives, returned as ranges: three
/// rounds of halving every part of more than `WIDTH` at the median of its
/// centres along their widest axis — or, where the centres coincide, at the
/// median box size, so that small boxes are not grouped with large ones.
/// Ties go by index. Linear in the run's length.
pub(super) fn split_run(run: &mut [u32], boxes: &[Aabb]) -> Vec<Range<usize>> {
    let mut parts = Vec::with_capacity(ARITY);
    parts.push(0..run.len());
    for _ in 0..3 {
        let mut halves = Vec::with_capacity(2 * parts.len());
        for part in parts {
            if part.len() <= WIDTH {
                halves.push(part);
                continue;
            }
            let mid = part.start + part.len() / 2;
            halve(&mut run[part.clone()], boxes);
            halves.extend([part.start..mid, mid..part.end]);
        }
        parts = halves;
    }
    parts
}

/// Reorders `part` so that its first half holds the primitives below the
/// median of [`split_run`]'s key.
fn halve(part: &mut [u32], boxes: &[Aabb]) {
    let centres = part.iter().fold(Aabb::empty(), |c, &i| {
        c.union(&Aabb::from_point(boxes[i as usize].center()))
    });
    let axis = centres.largest_axis();
    let key = |i: u32| {
        let b = &boxes[i as usize];
        if centres.diagonal()[axis] > 0.0 {
            b.center_axis(axis)
        } else {
            b.half_area()
        }
    };
    part.select_nth_unstable_by(part.len() / 2, |&a, &b| {
        key(a).total_cmp(&key(b)).then(a.cmp(&b))
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh8::Bvh8;
    use crate::geometry::Ray;
    use crate::shape::{Shape, Sphere, Triangle};
    use glam::{Vec3, Vec3A};

    fn cube(center: Vec3A, half: f32) -> Aabb {
        Aabb::new(center - half, center + half)
    }

    #[test]
    fn scattered_boxes_go_to_ploc_as_they_are() {
        let boxes: Vec<Aabb> = (0..1000)
            .map(|i| cube(Vec3A::new(i as f32, (i % 7) as f32, 0.0), 0.4))
            .collect();
        assert!(Items::of(&boxes).is_none());
        // Up to MAX_RUN coincident ones too.
        let copies = vec![cube(Vec3A::splat(0.5), 1.0); MAX_RUN];
        assert!(Items::of(&[&boxes[..], &copies].concat()).is_none());
    }

    #[test]
    fn a_long_run_becomes_one_item_holding_all_of_it() {
        let mut boxes = vec![cube(Vec3A::ZERO, 1.0); 100];
        boxes.extend((0..10).map(|i| cube(Vec3A::splat(10.0 + i as f32), 0.1)));
        let items = Items::of(&boxes).unwrap();
        assert_eq!(items.boxes.len(), 11);
        let mut members = items.members.clone();
        members.sort_unstable();
        assert_eq!(members, (0..110).collect::<Vec<u32>>());
        let run = items.starts.windows(2).map(|w| w[1] - w[0]).max();
        assert_eq!(run, Some(100));
    }

    #[test]
    fn runs_split_by_position_or_by_size_where_centres_coincide() {
        // Concentric boxes, in shuffled order: halves by size.
        let boxes: Vec<Aabb> = (0..64)
            .map(|i| cube(Vec3A::ZERO, 1.0 + ((i * 37) % 64) as f32))
            .collect();
        let mut run: Vec<u32> = (0..64).collect();
        let parts = split_run(&mut run, &boxes);
        assert_eq!(parts.len(), 8);
        for (k, part) in parts.iter().enumerate() {
            let mut sizes: Vec<u32> = run[part.clone()].iter().map(|&i| (i * 37) % 64).collect();
            sizes.sort_unstable();
            assert_eq!(sizes, (8 * k as u32..8 * k as u32 + 8).collect::<Vec<_>>());
        }
        // Boxes along x: halves by position.
        let boxes: Vec<Aabb> = (0..20)
            .map(|i| cube(Vec3A::new(((i * 7) % 20) as f32, 0.0, 0.0), 0.1))
            .collect();
        let mut run: Vec<u32> = (0..20).collect();
        let parts = split_run(&mut run, &boxes);
        let lengths: Vec<usize> = parts.iter().map(Range::len).collect();
        assert_eq!(lengths, [2, 3, 2, 3, 2, 3, 2, 3]);
        let xs = |part: &Range<usize>| run[part.clone()].iter().map(|&i| boxes[i as usize].min.x);
        for pair in parts.windows(2) {
            let below = xs(&pair[0]).fold(f32::MIN, f32::max);
            assert!(xs(&pair[1]).all(|x| x > below));
        }
    }

    #[test]
    fn coincident_primitives_build_a_shallow_tree_that_holds_each_once() {
        let n = 20_000;
        let triangle = Shape::Triangle(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y));
        let sphere = |radius| {
            Shape::Sphere(Sphere {
                center: Vec3::ZERO,
                radius,
            })
        };
        // With the primitive a ray from above meets first, where only one does.
        let scenes = [
            (vec![triangle; n], None),
            (vec![sphere(1.0); n], None),
            // Concentric, the largest first.
            ((0..n).map(|i| sphere((n - i) as f32)).collect(), Some(0)),
        ];
        for (primitives, first) in scenes {
            let all: Vec<u32> = (0..n as u32).collect();
            let bvh = Bvh8::build(&primitives, &all);
            // Eight-wide levels over n / 4 leaves: 5 here; PLOC's chain gave
            // one level per primitive.
            assert!(bvh.stack_size <= 7 * 8 + 1, "stack {}", bvh.stack_size);
            let mut held: Vec<u32> = bvh
                .slot_primitives
                .iter()
                .copied()
                .filter(|&p| p != u32::MAX)
                .collect();
            held.sort_unstable();
            assert_eq!(held, all);
            let ray = Ray::new(Vec3::new(0.25, 0.25, 3.0 * n as f32), -Vec3::Z);
            let hit = bvh.closest_hit(&primitives, &ray).expect("a hit");
            if let Some(first) = first {
                assert_eq!(hit.primitive, first);
            }
        }
    }
}
