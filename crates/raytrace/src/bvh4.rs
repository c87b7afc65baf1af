//! A 4-wide BVH collapsed from the binary obvhs BVH, traversed with one SIMD slab test for
//! four children (glam's `Vec4` is one SSE register).
//!
//! The collapse keeps the binary tree's leaves (same primitive slots), so the set of
//! primitives reachable by a ray is the same and the conservative slab test is the binary
//! one evaluated four lanes at a time: near/far planes picked by the sign of the direction
//! (no min/max), exit widened by `2γ₃` on positive exits. Only rays whose `1/d` is finite take
//! this path; axis-parallel rays (an infinite `1/d`, where `0·∞` needs care) use the binary
//! traversal. Tests check that both give the brute-force result bit for bit.

use glam::{Vec3, Vec4};

use crate::bvh::{Bvh, TIE_SLACK};

/// Traversal stack entries: each level leaves at most 3 siblings pending, so depth < STACK/3
/// fits (the 940k-triangle bunny has depth 13). Small, because it is zeroed for every ray.
const STACK: usize = 48;

/// Exit widening `2γ₃` (see [`crate::bvh`]).
const EXIT_WIDEN: f32 = 2.0 * 3.0 * (f32::EPSILON * 0.5) / (1.0 - 3.0 * (f32::EPSILON * 0.5));

/// Four children's boxes in SoA layout, and what each child is.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct Node4 {
    lo: [Vec4; 3],
    hi: [Vec4; 3],
    /// Inner child: node index; leaf child: first primitive slot.
    child: [u32; 4],
    /// 0 for inner children, the primitive count for leaves, `u32::MAX` for empty lanes.
    count: [u32; 4],
}

/// The wide BVH.
#[derive(Debug, Clone, Default)]
pub struct Bvh4 {
    nodes: Vec<Node4>,
    /// When the root itself is a leaf: its slot range.
    root_leaf: Option<(u32, u32)>,
    depth: usize,
}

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

impl Bvh4 {
    /// Collapses a binary BVH: each wide node takes the binary children, and repeatedly
    /// opens the inner child with the largest surface area until it has four.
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
        while kids.len() < 4 {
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
            lo: [Vec4::INFINITY; 3],
            hi: [Vec4::NEG_INFINITY; 3],
            child: [0; 4],
            count: [u32::MAX; 4],
        });
        let mut node = self.nodes[index];
        for (lane, &k) in kids.iter().enumerate() {
            let c = b.nodes[k];
            for a in 0..3 {
                node.lo[a][lane] = c.min[a];
                node.hi[a][lane] = c.max[a];
            }
            if c.count > 0 {
                node.child[lane] = c.first;
                node.count[lane] = c.count;
            } else {
                node.count[lane] = 0;
                node.child[lane] = self.build(b, k, depth + 1);
            }
        }
        self.nodes[index] = node;
        index as u32
    }

    /// The lanes whose boxes meet `(0, t_max]`, and their entry distances.
    #[inline(always)]
    fn slab4(node: &Node4, r: &Ray4, t_max: f32) -> (u32, Vec4) {
        let mut tn = Vec4::ZERO;
        let mut tf = Vec4::splat(t_max + t_max * TIE_SLACK);
        // (t_max is widened along with the exits below; harmless: it is only a cull bound.)
        for a in 0..3 {
            let (near, far) = if r.neg[a] {
                (node.hi[a], node.lo[a])
            } else {
                (node.lo[a], node.hi[a])
            };
            let t0 = (near - r.origin[a]) * r.inv[a];
            let t1 = (far - r.origin[a]) * r.inv[a];
            tn = tn.max(t0);
            tf = tf.min(t1);
        }
        // Widening the smallest exit is widening each (x ↦ max(x, x·(1+w)) is monotone).
        let tf = tf.max(tf * (1.0 + EXIT_WIDEN));
        // Empty lanes have the inverted box [+∞, −∞]: entry +∞, exit −∞ for either sign of
        // a finite non-zero 1/d, so they never pass.
        (tn.cmple(tf).bitmask(), tn)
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
        // Each level pushes at most 3 siblings.
        let mut stack = [(0u32, 0.0f32); STACK];
        let mut sp = 0usize;
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            let (mask, tn) = Self::slab4(n, ray, t_max);
            // Visit leaves at once, collect inner children ordered near to far.
            let mut inner = [(0u32, 0.0f32); 4];
            let mut ni = 0;
            let mut m = mask;
            while m != 0 {
                let lane = m.trailing_zeros() as usize;
                m &= m - 1;
                if n.count[lane] > 0 {
                    let first = n.child[lane];
                    for s in first..first + n.count[lane] {
                        leaf(s, &mut t_max);
                    }
                } else {
                    inner[ni] = (n.child[lane], tn[lane]);
                    ni += 1;
                }
            }
            // Far children first onto the stack so the nearest is popped next.
            // Insertion sort, farthest first (at most four entries).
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
                let lane = m.trailing_zeros() as usize;
                m &= m - 1;
                if n.count[lane] > 0 {
                    let first = n.child[lane];
                    if (first..first + n.count[lane]).any(&mut leaf) {
                        return true;
                    }
                } else if sp < stack.len() {
                    stack[sp] = n.child[lane];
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
        self.depth * 3 < STACK
    }
}
