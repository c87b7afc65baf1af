//! Bounding volume hierarchy: built by obvhs (PLOC, Meister & Bittner 2018, with reinsertion
//! and leaf collapsing), traversed here with a **conservative** slab test.
//!
//! Why our own traversal: obvhs's `Aabb::intersect_ray` clamps `1/d` to `±1/ε` for
//! `|d| ≤ ε` (a ray with `d.x = 10⁻⁹` is treated as `d.x = 1.2·10⁻⁷`, which moves its slab
//! interval) and does not widen the interval for rounding, so rays through shared edges at box
//! boundaries can be culled. Here `1/d` is exact (`±∞` for zero components; the `0·∞` NaN of
//! an origin on a slab plane is read as "no constraint"), and the exit distance is widened by
//! `2γ₄` (pbrt-v4 `util/vecmath.h` widens by `2γ₃`: the two roundings of `(b − o)·(1/d)` on
//! both ends plus the reciprocal; the widening's own product is a fourth rounding). A box is entered when `max(t_entry, 0) ≤ min(t_exit, t_max)`, ties included, so
//! a primitive hit at exactly `t_max` is still reached (needed for the tie rule below).
//!
//! Nodes are re-packed from obvhs's 48-byte `Bvh2Node` into 32 bytes (`min`, `count`, `max`,
//! `first`), children adjacent; traversal visits the nearer child first and stops at the first
//! accepted hit for occlusion queries.
//!
//! **Tie rule** (so that BVH results equal brute force bit for bit): among primitives hit at
//! the same `t`, the one with the smaller index wins. Leaf callbacks implement it with
//! [`closer`].

use glam::{Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::builder::build_bvh2;

/// A node: an inner node when `count == 0` (children at `first`, `first + 1`), else a leaf
/// with `count` entries of [`Bvh::primitives`] from `first`.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
pub struct Node {
    /// Box minimum.
    pub min: [f32; 3],
    /// Number of primitives (0 for inner nodes).
    pub count: u32,
    /// Box maximum.
    pub max: [f32; 3],
    /// First child or first primitive slot.
    pub first: u32,
}

/// Build quality presets (obvhs's), fastest to slowest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BuildQuality {
    /// `BvhBuildParams::fast_build`, the default: under the 8-wide collapse of
    /// [`crate::bvh8`] it traced the benchmark meshes no slower than `Medium` (callgrind,
    /// random rays: SAH cost 10.37 vs 10.41 on the bunny, 15.50 vs 15.54 at 940k triangles;
    /// instructions per closest hit 789 vs 795 and 968 vs 972; simulated 2 MiB-cache misses
    /// 8.92 vs 9.04 at 940k) and builds the 940k mesh ~20% faster (obvhs's extra reinsertion
    /// optimises its binary tree, not the collapsed one).
    #[default]
    Fast,
    /// `BvhBuildParams::medium_build` (about Embree's build time).
    Medium,
    /// `BvhBuildParams::slow_build` without pre-splits (primitives stay in one leaf each, which
    /// the exact tie rule needs).
    Slow,
}

impl BuildQuality {
    fn params(self) -> BvhBuildParams {
        let mut p = match self {
            BuildQuality::Fast => BvhBuildParams::fast_build(),
            BuildQuality::Medium => BvhBuildParams::medium_build(),
            BuildQuality::Slow => BvhBuildParams::slow_build(),
        };
        p.pre_split = false;
        p.max_prims_per_leaf = p.max_prims_per_leaf.min(2);
        p
    }
}

/// A BVH over primitives given by their boxes; the primitives themselves stay with the caller.
#[derive(Debug, Clone, Default)]
pub struct Bvh {
    /// The nodes, root first.
    pub nodes: Vec<Node>,
    /// Leaf slots to original primitive indices.
    pub primitives: Vec<u32>,
    /// Depth of the tree (root = 1), sizes the traversal stack.
    pub depth: usize,
}

/// The per-ray data of the slab test.
#[derive(Debug, Clone, Copy)]
pub struct SlabRay {
    origin: Vec3A,
    inv_dir: Vec3A,
    /// `true` when every `1/d` is finite, so no NaN can arise.
    finite: bool,
    /// Per-axis child order: the child whose box is nearer along the direction.
    _neg: [bool; 3],
}

impl SlabRay {
    /// Precomputes `1/d` for `origin + t·direction`.
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        let inv = Vec3A::ONE / Vec3A::from(direction);
        Self {
            origin: origin.into(),
            inv_dir: inv,
            finite: inv.is_finite(),
            _neg: [direction.x < 0.0, direction.y < 0.0, direction.z < 0.0],
        }
    }
}

/// Relative slack on `t_max` when culling boxes: a primitive hit at exactly the current best
/// `t` (a ray through a vertex shared by several triangles) lies on its box's boundary, where
/// the computed entry may round a few ulps above that `t`. Culling only beyond
/// `t_max·(1 + 2⁻¹⁸)` keeps such ties visible, so the tie rule sees the same candidates as
/// brute force. It only costs visiting boxes within 64 ulps of the best hit; hits themselves
/// are still decided by the primitive tests against the exact `t_max`.
pub const TIE_SLACK: f32 = 1.0 / (1u32 << 18) as f32;

/// Widening factor of the exit distance, `2γ₄`: each end's `t` takes three roundings (the
/// reciprocal, the subtraction, the product) and the widening's own product a fourth, and
/// `(1+8u)(1−u)⁴ ≥ (1+u)³` (`u = ε/2`) is what they need; pbrt's `2γ₃` leaves out the fourth
/// and is about one `u` short in the worst case.
const EXIT_WIDEN: f32 = 2.0 * 4.0 * (f32::EPSILON * 0.5) / (1.0 - 4.0 * (f32::EPSILON * 0.5));

/// The conservative slab test: the entry distance when `[min, max]` meets `(0, t_max]`, else
/// `∞`. `SAFE` handles infinite `1/d` (NaN lanes), the fast path assumes finite ones.
#[inline(always)]
fn slab<const SAFE: bool>(min: Vec3A, max: Vec3A, r: &SlabRay, t_max: f32) -> f32 {
    let ta = (min - r.origin) * r.inv_dir;
    let tb = (max - r.origin) * r.inv_dir;
    let (mut tn, mut tf) = (ta.min(tb), ta.max(tb));
    if SAFE {
        // 0·∞ = NaN: the origin lies on this slab's plane and the ray is parallel to it, so
        // this axis constrains nothing.
        tn = Vec3A::select(tn.is_nan_mask(), Vec3A::NEG_INFINITY, tn);
        tf = Vec3A::select(tf.is_nan_mask(), Vec3A::INFINITY, tf);
        // With an infinite 1/d, min/max above may also have mixed a NaN with a number;
        // recompute those lanes from scratch.
        let a_nan = ta.is_nan_mask() | tb.is_nan_mask();
        tn = Vec3A::select(a_nan, Vec3A::NEG_INFINITY, tn);
        tf = Vec3A::select(a_nan, Vec3A::INFINITY, tf);
    }
    // Widen only positive exits: the sign of (b − o)·(1/d) is exact, so a negative exit is
    // truly behind the origin (and the max keeps ±∞ free of ∞ − ∞).
    let tf = tf.max(tf * (1.0 + EXIT_WIDEN));
    let entry = tn.max_element().max(0.0);
    let exit = tf.min_element().min(t_max + t_max * TIE_SLACK);
    if entry <= exit { entry } else { f32::INFINITY }
}

/// The tie rule: `(t, prim)` beats the current best `(best_t, best_prim)` when it is nearer,
/// or equally near with a smaller index.
#[inline(always)]
pub fn closer(t: f32, prim: u32, best_t: f32, best_prim: u32) -> bool {
    t < best_t || (t == best_t && prim < best_prim)
}

impl Bvh {
    /// Builds over the boxes `(min, max)` (each must contain its primitive; infinite or NaN
    /// boxes must be filtered out by the caller).
    pub fn build(bounds: &[(Vec3, Vec3)], quality: BuildQuality) -> Self {
        if bounds.is_empty() {
            return Self::default();
        }
        let aabbs: Vec<Aabb> = bounds
            .iter()
            .map(|(lo, hi)| Aabb::new((*lo).into(), (*hi).into()))
            .collect();
        let mut time = std::time::Duration::default();
        let b = build_bvh2(&aabbs, quality.params(), &mut time);
        let nodes: Vec<Node> = b
            .nodes
            .iter()
            .map(|n| Node {
                min: n.aabb.min.to_array(),
                count: n.prim_count,
                max: n.aabb.max.to_array(),
                first: n.first_index,
            })
            .collect();
        let mut bvh = Self {
            nodes,
            primitives: b.primitive_indices,
            depth: 0,
        };
        bvh.depth = bvh.measure_depth();
        bvh
    }

    fn measure_depth(&self) -> usize {
        let mut max = 0;
        let mut stack = vec![(0usize, 1usize)];
        while let Some((i, d)) = stack.pop() {
            max = max.max(d);
            let n = &self.nodes[i];
            if n.count == 0 {
                stack.push((n.first as usize, d + 1));
                stack.push((n.first as usize + 1, d + 1));
            }
        }
        max
    }

    /// Closest-hit traversal. `leaf(primitive, &mut t_max)` tests one primitive and lowers
    /// `t_max` when it records a nearer hit (with the [`closer`] tie rule); boxes beyond
    /// `t_max` are culled.
    #[inline]
    pub fn traverse_closest<F: FnMut(u32, &mut f32)>(&self, ray: &SlabRay, t_max: f32, leaf: F) {
        if ray.finite {
            self.closest_impl::<false, F>(ray, t_max, leaf);
        } else {
            self.closest_impl::<true, F>(ray, t_max, leaf);
        }
    }

    #[inline(always)]
    fn closest_impl<const SAFE: bool, F: FnMut(u32, &mut f32)>(
        &self,
        ray: &SlabRay,
        mut t_max: f32,
        mut leaf: F,
    ) {
        let Some(root) = self.nodes.first() else {
            return;
        };
        if slab::<SAFE>(root.min.into(), root.max.into(), ray, t_max) == f32::INFINITY {
            return;
        }
        let mut stack = Stack::new(self.depth);
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if n.count > 0 {
                for slot in n.first..n.first + n.count {
                    leaf(self.primitives[slot as usize], &mut t_max);
                }
            } else {
                let (l, r) = (n.first as usize, n.first as usize + 1);
                let (ln, rn) = (&self.nodes[l], &self.nodes[r]);
                let tl = slab::<SAFE>(ln.min.into(), ln.max.into(), ray, t_max);
                let tr = slab::<SAFE>(rn.min.into(), rn.max.into(), ray, t_max);
                match (tl < f32::INFINITY, tr < f32::INFINITY) {
                    (true, true) => {
                        let (near, far, tfar) = if tl <= tr { (l, r, tr) } else { (r, l, tl) };
                        stack.push(far, tfar);
                        node = near;
                        continue;
                    }
                    (true, false) => {
                        node = l;
                        continue;
                    }
                    (false, true) => {
                        node = r;
                        continue;
                    }
                    (false, false) => {}
                }
            }
            // Pop the next subtree whose entry is still within reach.
            loop {
                match stack.pop() {
                    None => return,
                    Some((i, t)) if t <= t_max + t_max * TIE_SLACK => {
                        node = i;
                        break;
                    }
                    Some(_) => {}
                }
            }
        }
    }

    /// Any-hit traversal (shadow rays): `leaf(primitive)` returns `true` when the primitive
    /// blocks the ray, which ends the traversal at once. Returns whether something blocked.
    #[inline]
    pub fn traverse_any<F: FnMut(u32) -> bool>(&self, ray: &SlabRay, t_max: f32, leaf: F) -> bool {
        if ray.finite {
            self.any_impl::<false, F>(ray, t_max, leaf)
        } else {
            self.any_impl::<true, F>(ray, t_max, leaf)
        }
    }

    #[inline(always)]
    fn any_impl<const SAFE: bool, F: FnMut(u32) -> bool>(
        &self,
        ray: &SlabRay,
        t_max: f32,
        mut leaf: F,
    ) -> bool {
        let Some(root) = self.nodes.first() else {
            return false;
        };
        if slab::<SAFE>(root.min.into(), root.max.into(), ray, t_max) == f32::INFINITY {
            return false;
        }
        let mut stack = Stack::new(self.depth);
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if n.count > 0 {
                for slot in n.first..n.first + n.count {
                    if leaf(self.primitives[slot as usize]) {
                        return true;
                    }
                }
            } else {
                let (l, r) = (n.first as usize, n.first as usize + 1);
                let (ln, rn) = (&self.nodes[l], &self.nodes[r]);
                let hl = slab::<SAFE>(ln.min.into(), ln.max.into(), ray, t_max) < f32::INFINITY;
                let hr = slab::<SAFE>(rn.min.into(), rn.max.into(), ray, t_max) < f32::INFINITY;
                match (hl, hr) {
                    (true, true) => {
                        stack.push(r, 0.0);
                        node = l;
                        continue;
                    }
                    (true, false) => {
                        node = l;
                        continue;
                    }
                    (false, true) => {
                        node = r;
                        continue;
                    }
                    (false, false) => {}
                }
            }
            match stack.pop() {
                None => return false,
                Some((i, _)) => node = i,
            }
        }
    }

    /// The number of primitive tests a brute-force loop would do, for statistics.
    pub fn primitive_count(&self) -> usize {
        self.primitives.len()
    }
}

/// The traversal stack: on the machine stack for ordinary depths, on the heap for the
/// pathological trees of degenerate inputs.
// The inline variant is large on purpose: it lives on the machine stack for one traversal.
#[allow(clippy::large_enum_variant)]
enum Stack {
    Inline { items: [(u32, f32); 64], len: usize },
    Heap(Vec<(u32, f32)>),
}

impl Stack {
    #[inline(always)]
    fn new(depth: usize) -> Self {
        if depth < 64 {
            Stack::Inline {
                items: [(0, 0.0); 64],
                len: 0,
            }
        } else {
            Stack::Heap(Vec::with_capacity(depth))
        }
    }

    #[inline(always)]
    fn push(&mut self, node: usize, t: f32) {
        match self {
            Stack::Inline { items, len } => {
                // depth < 64 bounds the pending far children by 63.
                items[*len] = (node as u32, t);
                *len += 1;
            }
            Stack::Heap(v) => v.push((node as u32, t)),
        }
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<(usize, f32)> {
        match self {
            Stack::Inline { items, len } => {
                if *len == 0 {
                    None
                } else {
                    *len -= 1;
                    let (n, t) = items[*len];
                    Some((n as usize, t))
                }
            }
            Stack::Heap(v) => v.pop().map(|(n, t)| (n as usize, t)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use infographe_math::float::gamma;

    #[test]
    fn exit_widen_constant_matches_gamma() {
        assert_eq!(EXIT_WIDEN, 2.0 * gamma(4));
    }

    #[test]
    fn slab_axis_parallel_ray_on_face_plane_is_inside() {
        // Ray parallel to x = 1 lying in that plane: 0·∞ lanes must not cull the box.
        let r = SlabRay::new(Vec3::new(1.0, -5.0, 0.5), Vec3::Y);
        assert!(!r.finite);
        let t = slab::<true>(Vec3A::ZERO, Vec3A::ONE, &r, f32::INFINITY);
        assert_eq!(t, 5.0);
        // And just outside the plane it misses.
        let r = SlabRay::new(Vec3::new(1.0001, -5.0, 0.5), Vec3::Y);
        assert_eq!(
            slab::<true>(Vec3A::ZERO, Vec3A::ONE, &r, f32::INFINITY),
            f32::INFINITY
        );
    }

    #[test]
    fn slab_tiny_direction_component_is_not_clamped() {
        // d.x = 1e-9: obvhs's safe_inverse would use 1/ε; the exact slab says the ray needs
        // t ∈ [1e9, 2e9] to cross x ∈ [1, 2] from x = 0 while it crosses y ∈ [0, 1] at once.
        let r = SlabRay::new(Vec3::new(0.0, -0.5, 0.5), Vec3::new(1e-9, 1.0, 0.0));
        let t = slab::<false>(
            Vec3A::new(1.0, 0.0, 0.0),
            Vec3A::new(2.0, 1.0, 1.0),
            &r,
            f32::INFINITY,
        );
        assert_eq!(t, f32::INFINITY);
    }

    #[test]
    fn bvh_visits_every_box_a_ray_crosses() {
        // 1000 unit boxes on a grid; rays from random points: the set of leaves whose box the
        // ray meets (brute force, exact f64 slab) must all be offered to the leaf callback.
        let mut boxes = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                for k in 0..10 {
                    let lo = Vec3::new(i as f32, j as f32, k as f32) * 1.5;
                    boxes.push((lo, lo + Vec3::ONE));
                }
            }
        }
        let bvh = Bvh::build(&boxes, BuildQuality::Medium);
        let mut rng = crate::testing::SplitMix::new(1);
        for _ in 0..500 {
            let o = rng.vector(20.0) + Vec3::splat(7.0);
            let d = rng.unit_vector();
            let r = SlabRay::new(o, d);
            let mut seen = vec![false; boxes.len()];
            bvh.traverse_closest(&r, f32::INFINITY, |p, _| seen[p as usize] = true);
            for (idx, (lo, hi)) in boxes.iter().enumerate() {
                let (o, d) = (o.as_dvec3(), d.as_dvec3());
                let ta = (lo.as_dvec3() - o) / d;
                let tb = (hi.as_dvec3() - o) / d;
                let entry = ta.min(tb).max_element().max(0.0);
                let exit = ta.max(tb).min_element();
                if entry < exit {
                    assert!(seen[idx], "box {idx} culled");
                }
            }
        }
    }
}
