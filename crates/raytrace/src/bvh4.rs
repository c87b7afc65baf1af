//! Wide BVHs (4 or 8 children per node) collapsed from the binary obvhs BVH, traversed with
//! SIMD slab tests, four children per glam `Vec4` (one SSE register): [`Bvh4`] and [`Bvh8`],
//! generic over what the leaves hold (a callback tests leaf slots). Meshes no longer use them:
//! [`crate::bvh8`] stores the triangles in the leaves and is faster (see its docs).
//!
//! The collapse keeps the binary tree's leaves (same primitive slots), so the set of
//! primitives reachable by a ray is the same and the conservative slab test is the binary
//! one evaluated four lanes at a time: near/far planes picked by the sign of the direction
//! (no min/max), exit widened by `2γ₄` on positive exits. Only rays whose `1/d` is finite take
//! this path; axis-parallel rays (an infinite `1/d`, where `0·∞` needs care) use the binary
//! traversal. Tests check that both give the brute-force result bit for bit.

use glam::{Vec3, Vec4};

use crate::bvh::{Bvh, TIE_SLACK};

/// Traversal stack entries: each level leaves at most `4L − 1` siblings pending, so trees with
/// `depth·(4L − 1) < STACK` fit (the 940k-triangle bunny: depth 13 at 4 wide). Small, because
/// it is zeroed for every ray.
const STACK: usize = 64;

/// Exit widening `2γ₄` (see [`crate::bvh`]).
const EXIT_WIDEN: f32 = 2.0 * 4.0 * (f32::EPSILON * 0.5) / (1.0 - 4.0 * (f32::EPSILON * 0.5));

/// `4L` children's boxes in SoA layout (`L` groups of four lanes), and what each child is.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct Node4<const L: usize> {
    lo: [[Vec4; L]; 3],
    hi: [[Vec4; L]; 3],
    /// Inner child: node index; leaf child: first primitive slot.
    child: [[u32; 4]; L],
    /// 0 for inner children, the primitive count for leaves, `u32::MAX` for empty lanes.
    count: [[u32; 4]; L],
}

/// The wide BVH with `4L` children per node.
#[derive(Debug, Clone, Default)]
pub struct BvhWide<const L: usize> {
    nodes: Vec<Node4<L>>,
    /// When the root itself is a leaf: its slot range.
    root_leaf: Option<(u32, u32)>,
    depth: usize,
}

/// The 4-wide BVH.
pub type Bvh4 = BvhWide<1>;
/// The 8-wide BVH (two SSE slab tests per node).
pub type Bvh8 = BvhWide<2>;

/// Per-ray data of the 4-wide slab test.
#[derive(Debug, Clone, Copy)]
pub struct Ray4 {
    origin: [Vec4; 3],
    inv: [Vec4; 3],
    neg: [bool; 3],
}

impl Ray4 {
    /// `None` when some `1/d` is infinite (use the binary traversal then).
    pub fn new(origin: Vec3, direction: Vec3) -> Option<Self> {
        let inv = Vec3::ONE / direction;
        if !inv.is_finite() {
            return None;
        }
        Some(Self {
            origin: [
                Vec4::splat(origin.x),
                Vec4::splat(origin.y),
                Vec4::splat(origin.z),
            ],
            inv: [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)],
            neg: [direction.x < 0.0, direction.y < 0.0, direction.z < 0.0],
        })
    }
}

impl<const L: usize> BvhWide<L> {
    /// Collapses a binary BVH: each wide node takes the binary children, and repeatedly
    /// opens the inner child with the largest surface area until it has `4L`.
    pub fn from_binary(b: &Bvh) -> Self {
        let Some(root) = b.nodes.first() else {
            return Self::default();
        };
        if root.count > 0 {
            return Self {
                nodes: Vec::new(),
                root_leaf: Some((root.first, root.count)),
                depth: 1,
            };
        }
        let mut out = Self {
            nodes: Vec::new(),
            root_leaf: None,
            depth: 0,
        };
        out.build(b, 0, 1);
        out
    }

    fn build(&mut self, b: &Bvh, binary: usize, depth: usize) -> u32 {
        self.depth = self.depth.max(depth);
        let area = |i: usize| {
            let n = &b.nodes[i];
            let e = Vec3::from(n.max) - Vec3::from(n.min);
            e.x * e.y + e.y * e.z + e.z * e.x
        };
        let n = &b.nodes[binary];
        let mut kids = vec![n.first as usize, n.first as usize + 1];
        while kids.len() < 4 * L {
            let open = kids
                .iter()
                .enumerate()
                .filter(|(_, k)| b.nodes[**k].count == 0)
                .max_by(|a, c| area(*a.1).total_cmp(&area(*c.1)))
                .map(|(i, _)| i);
            let Some(i) = open else { break };
            let k = kids.swap_remove(i);
            kids.push(b.nodes[k].first as usize);
            kids.push(b.nodes[k].first as usize + 1);
        }
        let index = self.nodes.len();
        self.nodes.push(Node4 {
            lo: [[Vec4::INFINITY; L]; 3],
            hi: [[Vec4::NEG_INFINITY; L]; 3],
            child: [[0; 4]; L],
            count: [[u32::MAX; 4]; L],
        });
        let mut node = self.nodes[index];
        for (k_lane, &k) in kids.iter().enumerate() {
            let (g, lane) = (k_lane / 4, k_lane % 4);
            let c = b.nodes[k];
            for a in 0..3 {
                node.lo[a][g][lane] = c.min[a];
                node.hi[a][g][lane] = c.max[a];
            }
            if c.count > 0 {
                node.child[g][lane] = c.first;
                node.count[g][lane] = c.count;
            } else {
                node.count[g][lane] = 0;
                node.child[g][lane] = self.build(b, k, depth + 1);
            }
        }
        self.nodes[index] = node;
        index as u32
    }

    /// The lanes whose boxes meet `(0, t_max]` (bit `4g + lane`), and their entry distances.
    #[inline(always)]
    fn slab4(node: &Node4<L>, r: &Ray4, t_max: f32) -> (u32, [Vec4; L]) {
        let mut mask = 0u32;
        let mut entries = [Vec4::ZERO; L];
        for (g, entry) in entries.iter_mut().enumerate() {
            let mut tn = Vec4::ZERO;
            // (t_max is widened along with the exits below; harmless: it is only a cull bound.)
            let mut tf = Vec4::splat(t_max + t_max * TIE_SLACK);
            for a in 0..3 {
                let (near, far) = if r.neg[a] {
                    (node.hi[a][g], node.lo[a][g])
                } else {
                    (node.lo[a][g], node.hi[a][g])
                };
                let t0 = (near - r.origin[a]) * r.inv[a];
                let t1 = (far - r.origin[a]) * r.inv[a];
                tn = tn.max(t0);
                tf = tf.min(t1);
            }
            // Widening the smallest exit is widening each (x ↦ max(x, x·(1+w)) is monotone).
            let tf = tf.max(tf * (1.0 + EXIT_WIDEN));
            // Empty lanes have the inverted box [+∞, −∞]: entry +∞, exit −∞ for either sign
            // of a finite non-zero 1/d, so they never pass.
            mask |= tn.cmple(tf).bitmask() << (4 * g);
            *entry = tn;
        }
        (mask, entries)
    }

    /// Closest-hit traversal, `leaf(slot, &mut t_max)` as [`Bvh::traverse_closest`].
    #[inline]
    pub fn traverse_closest<F: FnMut(u32, &mut f32)>(
        &self,
        ray: &Ray4,
        mut t_max: f32,
        mut leaf: F,
    ) {
        if let Some((first, count)) = self.root_leaf {
            for s in first..first + count {
                leaf(s, &mut t_max);
            }
            return;
        }
        if self.nodes.is_empty() {
            return;
        }
        // Each level leaves at most 4L − 1 siblings pending.
        let mut stack = [(0u32, 0.0f32); STACK];
        let mut sp = 0usize;
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            let (mask, tn) = Self::slab4(n, ray, t_max);
            // Visit leaves at once, collect inner children ordered near to far.
            let mut inner = [(0u32, 0.0f32); 8];
            let mut ni = 0;
            let mut m = mask;
            while m != 0 {
                let k = m.trailing_zeros() as usize;
                m &= m - 1;
                let (g, lane) = (k >> 2, k & 3);
                if n.count[g][lane] > 0 {
                    let first = n.child[g][lane];
                    for s in first..first + n.count[g][lane] {
                        leaf(s, &mut t_max);
                    }
                } else if ni < inner.len() {
                    inner[ni] = (n.child[g][lane], tn[g][lane]);
                    ni += 1;
                }
            }
            // Far children first onto the stack so the nearest is popped next.
            // Insertion sort, farthest first (at most 4L entries).
            for a in 1..ni {
                let mut b = a;
                while b > 0 && inner[b - 1].1 < inner[b].1 {
                    inner.swap(b - 1, b);
                    b -= 1;
                }
            }
            for &(c, t) in &inner[..ni] {
                if t <= t_max + t_max * TIE_SLACK && sp < stack.len() {
                    stack[sp] = (c, t);
                    sp += 1;
                }
            }
            loop {
                if sp == 0 {
                    return;
                }
                sp -= 1;
                let (c, t) = stack[sp];
                if t <= t_max + t_max * TIE_SLACK {
                    node = c;
                    break;
                }
            }
        }
    }

    /// Any-hit traversal, `leaf(slot)` as [`Bvh::traverse_any`].
    #[inline]
    pub fn traverse_any<F: FnMut(u32) -> bool>(&self, ray: &Ray4, t_max: f32, mut leaf: F) -> bool {
        if let Some((first, count)) = self.root_leaf {
            return (first..first + count).any(leaf);
        }
        if self.nodes.is_empty() {
            return false;
        }
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            let (mut m, _) = Self::slab4(n, ray, t_max);
            while m != 0 {
                let k = m.trailing_zeros() as usize;
                m &= m - 1;
                let (g, lane) = (k >> 2, k & 3);
                if n.count[g][lane] > 0 {
                    let first = n.child[g][lane];
                    if (first..first + n.count[g][lane]).any(&mut leaf) {
                        return true;
                    }
                } else if sp < stack.len() {
                    stack[sp] = n.child[g][lane];
                    sp += 1;
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            node = stack[sp];
        }
    }

    /// Depth of the wide tree (root = 1).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Whether the tree is shallow enough for the fixed traversal stack.
    pub fn fits_stack(&self) -> bool {
        self.depth * (4 * L - 1) < STACK
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::BuildQuality;

    /// Every leaf whose box the ray crosses (exact f64 slab) is offered to the callback, by
    /// both widths, for closest-hit (never lowering t_max) and any-hit (never stopping).
    fn check_width<const L: usize>() {
        let mut boxes = Vec::new();
        for i in 0..12 {
            for j in 0..12 {
                for k in 0..6 {
                    let lo = Vec3::new(i as f32, j as f32, k as f32) * 1.5;
                    boxes.push((lo, lo + Vec3::ONE));
                }
            }
        }
        let bin = Bvh::build(&boxes, BuildQuality::Medium);
        let wide = BvhWide::<L>::from_binary(&bin);
        assert!(wide.fits_stack());
        let mut rng = crate::testing::SplitMix::new(L as u64);
        for _ in 0..400 {
            let o = rng.vector(20.0) + Vec3::splat(8.0);
            let d = rng.unit_vector();
            let r = Ray4::new(o, d).unwrap();
            let (mut seen, mut seen_any) = (vec![false; boxes.len()], vec![false; boxes.len()]);
            wide.traverse_closest(&r, f32::INFINITY, |s, _| {
                seen[bin.primitives[s as usize] as usize] = true
            });
            wide.traverse_any(&r, f32::INFINITY, |s| {
                seen_any[bin.primitives[s as usize] as usize] = true;
                false
            });
            for (idx, (lo, hi)) in boxes.iter().enumerate() {
                let (o, d) = (o.as_dvec3(), d.as_dvec3());
                let ta = (lo.as_dvec3() - o) / d;
                let tb = (hi.as_dvec3() - o) / d;
                if ta.min(tb).max_element().max(0.0) < ta.max(tb).min_element() {
                    assert!(
                        seen[idx] && seen_any[idx],
                        "width {}: box {idx} culled",
                        4 * L
                    );
                }
            }
        }
    }

    #[test]
    fn wide_bvh_visits_every_crossed_box() {
        check_width::<1>();
        check_width::<2>();
    }
}
