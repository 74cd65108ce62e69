//! The light BVH: picking one of many lights in proportion to an estimate of
//! what each brings to a shading point (Conty Estevez & Kulla 2018,
//! "Importance Sampling of Many Lights with Adaptive Tree Splitting"; the
//! form of pbrt-v4's `BVHLightSampler`).
//!
//! Every light with a place in the scene is summarised by [`LightBounds`]:
//! a box, its power, and two cones — the directions of its normals (axis,
//! θo) and how far beyond them it emits (θe, π/2 for a Lambertian face). A
//! binary tree groups them; each node holds the bounds of its lights. To pick,
//! a walk from the root chooses a child with probability ∝ its
//! [`LightBounds::importance`] at the shading point — power / d², times
//! upper bounds of the emitter's and the receiver's cosines over the box —
//! until a leaf, one light. The probability of a light is the product of the
//! choices on its path, recomputed for MIS from the path's bits. Lights at
//! infinity (and any light without bounds) have no place in the tree: they
//! are picked uniformly beside it, the tree counting as one of them.
//!
//! Importance is a bound, never a guess that can be zero where a light
//! contributes: a child is skipped only where no point of its box can emit
//! towards the shading point or be seen above its plane, so the estimator
//! stays unbiased.

use std::f32::consts::{FRAC_PI_2, PI};

use glam::Vec3;
use sampling::ONE_MINUS_EPSILON;

use super::LightContext;
use crate::geometry::Bounds3;

/// A bound on the emission of a light or a group of lights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightBounds {
    /// The box holding the emitting points.
    pub bounds: Bounds3,
    /// Emitted power (mean over channels).
    pub power: f32,
    /// The unit axis of the cone of emitting normals.
    pub axis: Vec3,
    /// cos θo: the normals lie within θo of `axis` (−1: any direction).
    pub cos_normals: f32,
    /// cos θe: each point emits within θe of its normal (0: a hemisphere).
    pub cos_emission: f32,
}

impl LightBounds {
    /// The bounds of both `self` and `other`.
    fn union(&self, other: &Self) -> Self {
        let (axis, cos_normals) = cone_union(
            (self.axis, self.cos_normals),
            (other.axis, other.cos_normals),
        );
        Self {
            bounds: self.bounds.union(other.bounds),
            power: self.power + other.power,
            axis,
            cos_normals,
            cos_emission: self.cos_emission.min(other.cos_emission),
        }
    }

    /// The surface-area-orientation cost of a node with these bounds split
    /// along `axis` of `parent` (pbrt-v4's `EvaluateCost`): power times the
    /// solid-angle measure of the cones, M_Ω, times the box's area, with the
    /// box's aspect as a factor favouring splits of its long side.
    fn cost(&self, parent: &Bounds3, axis: usize) -> f32 {
        let theta_o = self.cos_normals.clamp(-1.0, 1.0).acos();
        let theta_e = self.cos_emission.clamp(-1.0, 1.0).acos();
        let theta_w = (theta_o + theta_e).min(PI);
        let sin_o = sin_from_cos(self.cos_normals);
        let m_omega = 2.0 * PI * (1.0 - self.cos_normals)
            + FRAC_PI_2
                * (2.0 * theta_w * sin_o - (theta_o - 2.0 * theta_w).cos() - 2.0 * theta_o * sin_o
                    + self.cos_normals);
        let diagonal = parent.diagonal();
        let aspect = diagonal.max_element() / diagonal[axis].max(f32::MIN_POSITIVE);
        self.power * m_omega * aspect * surface_area(&self.bounds)
    }
}

/// [`LightBounds`] as the walk reads them: the box as its bounding sphere,
/// the normals' cone with its sine.
#[derive(Clone, Copy, Debug)]
struct Cone {
    center: Vec3,
    /// The squared radius of the box's bounding sphere (half its diagonal).
    radius2: f32,
    power: f32,
    axis: Vec3,
    cos_normals: f32,
    sin_normals: f32,
    cos_emission: f32,
}

impl From<&LightBounds> for Cone {
    fn from(b: &LightBounds) -> Self {
        Self {
            center: b.bounds.center(),
            radius2: 0.25 * b.bounds.diagonal().length_squared(),
            power: b.power,
            axis: b.axis,
            cos_normals: b.cos_normals,
            sin_normals: sin_from_cos(b.cos_normals),
            cos_emission: b.cos_emission,
        }
    }
}

impl Cone {
    /// An upper bound, up to a common factor, of the light these bounds send
    /// to `ctx`: power / d² (d at least the bounding sphere's radius) times
    /// the cosine bound at the emitter — the angle between the axis and the
    /// direction to the point, less θo and the angle θb the sphere subtends
    /// — and, where the context has a normal, the receiver's |cos θ| bound
    /// (its angle less θb); zero where no point of the box can emit towards
    /// the point.
    #[inline]
    fn importance(&self, ctx: &LightContext) -> f32 {
        let offset = ctx.position - self.center;
        let distance2 = offset.length_squared();
        // Inside the sphere every direction may lead to it: θb = π.
        let (cos_box, sin_box, d2) = if distance2 <= self.radius2 {
            (-1.0, 0.0, self.radius2.max(f32::MIN_POSITIVE))
        } else {
            let sin2 = self.radius2 / distance2;
            ((1.0 - sin2).sqrt(), sin2.sqrt(), distance2)
        };
        // Unit outside the sphere, the only place where its direction counts.
        let towards = offset * d2.sqrt().recip();
        let cos_w = self.axis.dot(towards);
        let (cos_x, sin_x) = angle_less(
            (cos_w, sin_from_cos(cos_w)),
            (self.cos_normals, self.sin_normals),
        );
        let (cos_emitter, _) = angle_less((cos_x, sin_x), (cos_box, sin_box));
        if cos_emitter <= self.cos_emission {
            return 0.0;
        }
        let mut importance = self.power * cos_emitter / d2;
        if ctx.normal != Vec3::ZERO {
            let cos_i = towards.dot(ctx.normal).abs();
            let (cos_receiver, _) = angle_less((cos_i, sin_from_cos(cos_i)), (cos_box, sin_box));
            importance *= cos_receiver;
        }
        // Small enough that two of them add up finite (never NaN: power and
        // cosines are finite, d² > 0).
        importance.clamp(0.0, f32::MAX / 4.0)
    }
}

/// (cos, sin) of max(0, a − b) for angles a, b in [0, π] given by their
/// cosines and sines.
#[inline]
fn angle_less((cos_a, sin_a): (f32, f32), (cos_b, sin_b): (f32, f32)) -> (f32, f32) {
    if cos_a > cos_b {
        (1.0, 0.0)
    } else {
        (cos_a * cos_b + sin_a * sin_b, sin_a * cos_b - cos_a * sin_b)
    }
}

#[inline]
fn sin_from_cos(cos: f32) -> f32 {
    (1.0 - cos * cos).max(0.0).sqrt()
}

/// A box's surface area (0 for a point or an empty box).
fn surface_area(b: &Bounds3) -> f32 {
    if b.is_empty() {
        return 0.0;
    }
    let d = b.diagonal();
    2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
}

/// The smallest cone (axis, cos of its half-angle) holding the cones `a` and
/// `b` (pbrt-v4's `Union` of direction cones).
fn cone_union(a: (Vec3, f32), b: (Vec3, f32)) -> (Vec3, f32) {
    let theta_a = a.1.clamp(-1.0, 1.0).acos();
    let theta_b = b.1.clamp(-1.0, 1.0).acos();
    let theta_d = a.0.angle_between(b.0);
    if (theta_d + theta_b).min(PI) <= theta_a {
        return a;
    }
    if (theta_d + theta_a).min(PI) <= theta_b {
        return b;
    }
    let theta_o = 0.5 * (theta_a + theta_d + theta_b);
    if theta_o >= PI {
        return (a.0, -1.0);
    }
    // Rotate a's axis towards b's by θo − θa.
    let rotation_axis = a.0.cross(b.0);
    if rotation_axis.length_squared() == 0.0 {
        return (a.0, -1.0);
    }
    let rotation = glam::Quat::from_axis_angle(rotation_axis.normalize(), theta_o - theta_a);
    ((rotation * a.0).normalize(), theta_o.cos())
}

/// A node: its bounds, and either its second child (the first follows it)
/// or the light it is.
#[derive(Clone, Debug)]
struct Node {
    cone: Cone,
    content: Content,
}

#[derive(Clone, Copy, Debug)]
enum Content {
    Interior { second: u32 },
    Leaf { light: u32 },
}

/// Deepest a path may be: a light's path is kept as bits of a `u64`.
const MAX_DEPTH: usize = 63;
/// From this depth on, lights are split in halves (so that the depth stays
/// within [`MAX_DEPTH`] for any 2²³ lights, whatever the costs).
const HALVING_DEPTH: usize = 40;
/// Buckets per axis of the split search.
const BUCKETS: usize = 12;

/// The light BVH of a scene, with the lights it leaves beside it.
#[derive(Clone, Debug)]
pub struct LightBvh {
    nodes: Vec<Node>,
    /// Where each light is (by its index in the scene).
    places: Vec<Place>,
    /// The lights without bounds (at infinity), picked uniformly.
    beside: Vec<u32>,
}

/// Where the tree keeps a light.
#[derive(Clone, Copy, Debug)]
enum Place {
    /// In the tree, at the end of this path from the root: bit k = 1 where
    /// step k goes to the second child.
    Tree(u64),
    /// Beside the tree (no bounds).
    Beside,
    /// Nowhere: it has no power.
    Nowhere,
}

impl LightBvh {
    /// The tree over `lights` (each its bounds, or `None` for a light without
    /// a place: picked beside the tree). Lights with zero power are left out
    /// of the tree: they bring nothing. Fails when there are too many lights
    /// for the paths' bits.
    pub fn build(lights: &[Option<LightBounds>]) -> Result<Self, String> {
        if lights.len() > 1 << (MAX_DEPTH - HALVING_DEPTH) {
            return Err(format!(
                "{} lights: the light BVH takes at most 2^{}",
                lights.len(),
                MAX_DEPTH - HALVING_DEPTH
            ));
        }
        let mut beside = Vec::new();
        let mut places = vec![Place::Nowhere; lights.len()];
        let mut bounded = Vec::new();
        for (i, light) in lights.iter().enumerate() {
            match light {
                None => {
                    beside.push(i as u32);
                    places[i] = Place::Beside;
                }
                Some(b) if b.power > 0.0 => bounded.push((i as u32, *b)),
                Some(_) => {}
            }
        }
        let mut tree = Self {
            nodes: Vec::with_capacity(2 * bounded.len()),
            places,
            beside,
        };
        if !bounded.is_empty() {
            tree.build_node(&mut bounded, 0, 0);
        }
        Ok(tree)
    }

    /// Build the node of `lights`, at `depth`, reached by `path`; returns its index.
    fn build_node(&mut self, lights: &mut [(u32, LightBounds)], depth: usize, path: u64) -> usize {
        let index = self.nodes.len();
        if let [(light, bounds)] = lights {
            self.nodes.push(Node {
                cone: Cone::from(&*bounds),
                content: Content::Leaf { light: *light },
            });
            self.places[*light as usize] = Place::Tree(path);
            return index;
        }
        let bounds = lights[1..].iter().fold(lights[0].1, |b, (_, l)| b.union(l));
        let middle = split(lights, &bounds.bounds, depth);
        self.nodes.push(Node {
            cone: Cone::from(&bounds),
            content: Content::Interior { second: 0 },
        });
        let (first, second) = lights.split_at_mut(middle);
        self.build_node(first, depth + 1, path);
        let second = self.build_node(second, depth + 1, path | (1 << depth));
        self.nodes[index].content = Content::Interior {
            second: second as u32,
        };
        index
    }

    /// The probability of choosing the tree over a light beside it.
    #[inline]
    fn tree_probability(&self) -> f32 {
        let tree = !self.nodes.is_empty() as usize;
        tree as f32 / (tree + self.beside.len()).max(1) as f32
    }

    /// A light for `ctx` from the uniform number `u`, with its probability;
    /// `None` where no light can reach the point.
    #[inline]
    pub fn sample(&self, ctx: &LightContext, u: f32) -> Option<(usize, f32)> {
        let p_tree = self.tree_probability();
        let mut u = u;
        if u >= p_tree {
            // Uniform beside the tree.
            let n = self.beside.len();
            if n == 0 {
                return None;
            }
            let u = (u - p_tree) / (1.0 - p_tree);
            let k = ((u * n as f32) as usize).min(n - 1);
            return Some((self.beside[k] as usize, (1.0 - p_tree) / n as f32));
        }
        u /= p_tree;
        let mut probability = p_tree;
        let mut node = 0;
        loop {
            match self.nodes[node].content {
                Content::Leaf { light } => {
                    // A root leaf: the one light, unless it cannot reach.
                    if node == 0 && self.nodes[0].cone.importance(ctx) == 0.0 {
                        return None;
                    }
                    return Some((light as usize, probability));
                }
                Content::Interior { second } => {
                    let first = self.nodes[node + 1].cone.importance(ctx);
                    let other = self.nodes[second as usize].cone.importance(ctx);
                    let total = first + other;
                    if total == 0.0 {
                        return None;
                    }
                    let p_first = first / total;
                    if u < p_first {
                        u = (u / p_first).min(ONE_MINUS_EPSILON);
                        probability *= p_first;
                        node += 1;
                    } else {
                        u = ((u - p_first) / (1.0 - p_first)).min(ONE_MINUS_EPSILON);
                        probability *= 1.0 - p_first;
                        node = second as usize;
                    }
                }
            }
        }
    }

    /// The probability that [`LightBvh::sample`] for `ctx` picks `light`.
    #[inline]
    pub fn probability(&self, ctx: &LightContext, light: usize) -> f32 {
        let p_tree = self.tree_probability();
        let mut path = match self.places[light] {
            Place::Tree(path) => path,
            Place::Beside => return (1.0 - p_tree) / self.beside.len() as f32,
            Place::Nowhere => return 0.0,
        };
        let mut probability = p_tree;
        let mut node = 0;
        while let Content::Interior { second } = self.nodes[node].content {
            let first = self.nodes[node + 1].cone.importance(ctx);
            let other = self.nodes[second as usize].cone.importance(ctx);
            let total = first + other;
            if total == 0.0 {
                return 0.0;
            }
            if path & 1 == 0 {
                probability *= first / total;
                node += 1;
            } else {
                probability *= other / total;
                node = second as usize;
            }
            path >>= 1;
        }
        if node == 0 && self.nodes[0].cone.importance(ctx) == 0.0 {
            return 0.0;
        }
        probability
    }

    /// Number of nodes in the tree.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }
}

/// Reorder `lights` (at least two) and return where the second child's
/// begin: the bucket split of least [`LightBounds::cost`] over the three
/// axes of the centroids' box, or halves along its longest axis where no
/// split separates them or the tree is already [`HALVING_DEPTH`] deep.
fn split(lights: &mut [(u32, LightBounds)], bounds: &Bounds3, depth: usize) -> usize {
    let centroid = |l: &(u32, LightBounds)| l.1.bounds.center();
    let centroids = lights.iter().fold(Bounds3::EMPTY, |b, l| {
        b.union(Bounds3 {
            min: centroid(l),
            max: centroid(l),
        })
    });
    let extent = centroids.diagonal();
    let halves = |lights: &mut [(u32, LightBounds)]| {
        let axis = extent.max_position();
        let middle = lights.len() / 2;
        lights.select_nth_unstable_by(middle, |a, b| {
            centroid(a)[axis].total_cmp(&centroid(b)[axis])
        });
        middle
    };
    if depth >= HALVING_DEPTH || extent.max_element() <= 0.0 {
        return halves(lights);
    }
    let bucket_of = |l: &(u32, LightBounds), axis: usize| {
        let t = (centroid(l)[axis] - centroids.min[axis]) / extent[axis];
        ((t * BUCKETS as f32) as usize).min(BUCKETS - 1)
    };
    let mut best: Option<(f32, usize, usize)> = None;
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let mut buckets: [Option<LightBounds>; BUCKETS] = [None; BUCKETS];
        for l in lights.iter() {
            let b = &mut buckets[bucket_of(l, axis)];
            *b = Some(b.map_or(l.1, |b| b.union(&l.1)));
        }
        let merge = |a: Option<LightBounds>, b: &Option<LightBounds>| match (a, b) {
            (Some(a), Some(b)) => Some(a.union(b)),
            (a, b) => a.or(*b),
        };
        // The unions of the buckets above each cut, by one sweep from the top;
        // those below it accumulate in the sweep over the cuts.
        let mut above = [None; BUCKETS];
        for cut in (1..BUCKETS).rev() {
            let next = if cut + 1 < BUCKETS {
                above[cut + 1]
            } else {
                None
            };
            above[cut] = merge(next, &buckets[cut]);
        }
        let mut below = None;
        for cut in 1..BUCKETS {
            below = merge(below, &buckets[cut - 1]);
            let (Some(below), Some(above)) = (below, above[cut]) else {
                continue;
            };
            let cost = below.cost(bounds, axis) + above.cost(bounds, axis);
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, cut));
            }
        }
    }
    match best {
        Some((_, axis, cut)) => {
            let middle = partition(lights, |l| bucket_of(l, axis) < cut);
            if middle == 0 || middle == lights.len() {
                halves(lights)
            } else {
                middle
            }
        }
        None => halves(lights),
    }
}

/// Reorder `items` so that those where `below` holds come first; their count.
fn partition<T>(items: &mut [T], below: impl Fn(&T) -> bool) -> usize {
    let mut first_above = 0;
    for i in 0..items.len() {
        if below(&items[i]) {
            items.swap(i, first_above);
            first_above += 1;
        }
    }
    first_above
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point_bounds(p: Vec3, power: f32) -> LightBounds {
        LightBounds {
            bounds: Bounds3 { min: p, max: p },
            power,
            axis: Vec3::Z,
            cos_normals: -1.0,
            cos_emission: 0.0,
        }
    }

    #[test]
    fn cone_union_holds_both_cones() {
        let a = (Vec3::Z, (0.2f32).cos());
        let b = (Vec3::X, (0.3f32).cos());
        let (axis, cos) = cone_union(a, b);
        let theta = cos.acos();
        assert!((theta - 0.5 * (0.2 + 0.3 + FRAC_PI_2)).abs() < 1e-5);
        assert!(axis.angle_between(Vec3::Z) + 0.2 <= theta + 1e-5);
        assert!(axis.angle_between(Vec3::X) + 0.3 <= theta + 1e-5);
        // A cone inside another is the other.
        assert_eq!(cone_union((Vec3::Z, 0.0), (Vec3::Z, 0.5)), (Vec3::Z, 0.0));
        // Opposite axes: the whole sphere.
        assert_eq!(cone_union((Vec3::Z, 0.9), (-Vec3::Z, 0.9)).1, -1.0);
    }

    #[test]
    fn a_face_turned_away_has_no_importance_and_one_facing_has_some() {
        let face = LightBounds {
            bounds: Bounds3 {
                min: Vec3::new(-1.0, -1.0, 0.0),
                max: Vec3::new(1.0, 1.0, 0.0),
            },
            power: 1.0,
            axis: Vec3::Z,
            cos_normals: 1.0,
            cos_emission: 0.0,
        };
        let at = |z: f32| LightContext {
            position: Vec3::new(0.0, 0.0, z),
            normal: Vec3::ZERO,
        };
        let face = Cone::from(&face);
        assert!(face.importance(&at(2.0)) > 0.0);
        assert_eq!(face.importance(&at(-2.0)), 0.0);
    }

    #[test]
    fn probabilities_of_all_lights_sum_to_one_and_match_sampling() {
        let lights: Vec<Option<LightBounds>> = (0..37)
            .map(|i| {
                let x = i as f32;
                Some(point_bounds(
                    Vec3::new(x.sin() * 3.0, x * 0.1, x.cos()),
                    1.0 + x,
                ))
            })
            .chain([None, None])
            .collect();
        let tree = LightBvh::build(&lights).unwrap();
        let ctx = LightContext {
            position: Vec3::new(0.3, 1.0, 0.2),
            normal: Vec3::Y,
        };
        let total: f64 = (0..lights.len())
            .map(|i| tree.probability(&ctx, i) as f64)
            .sum();
        assert!((total - 1.0).abs() < 1e-5, "sum {total}");
        let n = 100_000;
        let mut counts = vec![0u32; lights.len()];
        for k in 0..n {
            let (light, p) = tree.sample(&ctx, (k as f32 + 0.5) / n as f32).unwrap();
            assert!((p - tree.probability(&ctx, light)).abs() <= 1e-5 * p.max(1e-3));
            counts[light] += 1;
        }
        for (i, &c) in counts.iter().enumerate() {
            let expected = tree.probability(&ctx, i) as f64 * n as f64;
            assert!(
                (c as f64 - expected).abs() <= 2.0 + 1e-3 * expected,
                "light {i}: {c} vs {expected}"
            );
        }
    }
}
