//! The course's BSP tree for rays ("LES ARBRES BSP: UNE CONSTRUCTION") as an axis-aligned
//! kd-tree built with the surface area heuristic, for comparison with the BVH.
//!
//! Construction (pbrt-v3 `KdTreeAccel`): at each node, the candidate planes are the bounding
//! box faces of its triangles on each axis; a sweep over the sorted events evaluates
//! `C = C_trav + C_isect·(1 − bonus)·(A_below/A·N_below + A_above/A·N_above)` (with `bonus = ½`
//! when one side is empty) and the best plane wins if it beats the leaf cost `C_isect·N`.
//! Triangles straddling the plane go to both sides (unlike the BVH, space is split, not
//! objects). Depth is limited to `8 + 1.3·log₂ N`.
//!
//! Traversal is front to back with a parametric interval per node. To stay conservative, the
//! split distance `(s − o)/d` is widened by `2γ₄` on both sides (so a child whose interval
//! only touches the plane within rounding is still visited), and the search stops only when
//! the next node starts beyond the best hit by more than the BVH's tie slack. Rays parallel to
//! the split plane go to the side of their origin (both when they lie in it).

use glam::{Vec3, Vec3A};

use crate::bvh::{TIE_SLACK, closer};
use crate::ray::Ray;
use crate::triangle::{TriangleHit, TriangleRay, intersect_triangle_arrays};

const TRAVERSAL_COST: f32 = 1.0;
const ISECT_COST: f32 = 80.0;
const EMPTY_BONUS: f32 = 0.5;
/// The split-distance widening, `2γ₄` (see `crate::bvh`'s exit widening).
const WIDEN: f32 = 2.0 * 4.0 * (f32::EPSILON * 0.5) / (1.0 - 4.0 * (f32::EPSILON * 0.5));

#[derive(Debug, Clone, Copy)]
enum KdNode {
    /// Split at `pos` on `axis`; the below child follows this node, the above child is at
    /// `above`.
    Interior { axis: u8, pos: f32, above: u32 },
    /// Triangles `prims[first..first + count]`.
    Leaf { first: u32, count: u32 },
}

/// An SAH kd-tree over triangles.
#[derive(Debug, Clone)]
pub struct KdTree {
    nodes: Vec<KdNode>,
    prims: Vec<u32>,
    tris: Vec<[[f32; 3]; 3]>,
    lo: Vec3,
    hi: Vec3,
}

#[derive(Clone, Copy)]
struct Event {
    t: f32,
    /// `false` = start (box min), `true` = end (box max); starts sort first at equal t
    /// (pbrt's order).
    end: bool,
}

impl KdTree {
    /// Builds over the triangles (degenerate ones are kept; the triangle test rejects them).
    pub fn build(triangles: &[[Vec3; 3]]) -> Self {
        let tris: Vec<[[f32; 3]; 3]> = triangles.iter().map(|t| t.map(|p| p.to_array())).collect();
        let boxes: Vec<(Vec3, Vec3)> = triangles
            .iter()
            .map(|t| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2])))
            .collect();
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for (a, b) in &boxes {
            lo = lo.min(*a);
            hi = hi.max(*b);
        }
        let mut tree = Self {
            nodes: Vec::new(),
            prims: Vec::new(),
            tris,
            lo,
            hi,
        };
        if triangles.is_empty() {
            return tree;
        }
        let max_depth = (8.0 + 1.3 * (triangles.len() as f32).log2()).round() as u32;
        let all: Vec<u32> = (0..triangles.len() as u32).collect();
        tree.build_node(&boxes, all, lo, hi, max_depth, 0);
        tree
    }

    fn build_node(
        &mut self,
        boxes: &[(Vec3, Vec3)],
        prims: Vec<u32>,
        lo: Vec3,
        hi: Vec3,
        depth_left: u32,
        bad_refines: u32,
    ) {
        let n = prims.len();
        let make_leaf = |tree: &mut Self, prims: &[u32]| {
            let first = tree.prims.len() as u32;
            tree.prims.extend_from_slice(prims);
            tree.nodes.push(KdNode::Leaf {
                first,
                count: prims.len() as u32,
            });
        };
        if n <= 1 || depth_left == 0 {
            make_leaf(self, &prims);
            return;
        }
        let d = hi - lo;
        let total_area = 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x);
        let inv_area = 1.0 / total_area;
        let leaf_cost = ISECT_COST * n as f32;
        let mut best: Option<(f32, usize, f32)> = None;
        // Try axes from the longest; the first axis with a useful split wins ties.
        let mut axes = [0usize, 1, 2];
        axes.sort_by(|a, b| d[*b].total_cmp(&d[*a]));
        for &axis in &axes {
            let mut events: Vec<Event> = Vec::with_capacity(2 * n);
            for &p in &prims {
                let (a, b) = boxes[p as usize];
                events.push(Event {
                    t: a[axis],
                    end: false,
                });
                events.push(Event {
                    t: b[axis],
                    end: true,
                });
            }
            events.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.end.cmp(&b.end)));
            let (o1, o2) = ((axis + 1) % 3, (axis + 2) % 3);
            let (mut below, mut above) = (0usize, n);
            for e in &events {
                if e.end {
                    above -= 1;
                }
                if e.t > lo[axis] && e.t < hi[axis] {
                    let below_area = 2.0 * (d[o1] * d[o2] + (e.t - lo[axis]) * (d[o1] + d[o2]));
                    let above_area = 2.0 * (d[o1] * d[o2] + (hi[axis] - e.t) * (d[o1] + d[o2]));
                    let bonus = if below == 0 || above == 0 {
                        EMPTY_BONUS
                    } else {
                        0.0
                    };
                    let cost = TRAVERSAL_COST
                        + ISECT_COST
                            * (1.0 - bonus)
                            * (below_area * inv_area * below as f32
                                + above_area * inv_area * above as f32);
                    if best.is_none_or(|(c, _, _)| cost < c) {
                        best = Some((cost, axis, e.t));
                    }
                }
                if !e.end {
                    below += 1;
                }
            }
        }
        let Some((cost, axis, pos)) = best else {
            make_leaf(self, &prims);
            return;
        };
        let bad = bad_refines + u32::from(cost > leaf_cost);
        if (cost > 4.0 * leaf_cost && n < 16) || bad >= 3 {
            make_leaf(self, &prims);
            return;
        }
        // Straddling triangles go to both sides; a triangle lying in the plane goes below.
        let below: Vec<u32> = prims
            .iter()
            .copied()
            .filter(|&p| boxes[p as usize].0[axis] < pos)
            .collect();
        let above: Vec<u32> = prims
            .iter()
            .copied()
            .filter(|&p| boxes[p as usize].1[axis] > pos)
            .collect();
        let below = {
            // Triangles flat in the plane (min = max = pos) belong to neither filter: keep them.
            let mut b = below;
            b.extend(prims.iter().copied().filter(|&p| {
                let (a, c) = boxes[p as usize];
                a[axis] == pos && c[axis] == pos
            }));
            b
        };
        let index = self.nodes.len();
        self.nodes.push(KdNode::Leaf { first: 0, count: 0 });
        let (mut hi_below, mut lo_above) = (hi, lo);
        hi_below[axis] = pos;
        lo_above[axis] = pos;
        self.build_node(boxes, below, lo, hi_below, depth_left - 1, bad);
        let above_index = self.nodes.len() as u32;
        self.build_node(boxes, above, lo_above, hi, depth_left - 1, bad);
        self.nodes[index] = KdNode::Interior {
            axis: axis as u8,
            pos,
            above: above_index,
        };
    }

    /// The number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The root interval of the ray against the tree's box (conservative slab), if any.
    fn root_interval(&self, ray: &Ray, t_max: f32) -> Option<(f32, f32)> {
        let (mut t0, mut t1) = (0.0f32, t_max + t_max * TIE_SLACK);
        for a in 0..3 {
            let (o, d) = (ray.origin[a], ray.direction[a]);
            if d == 0.0 {
                if o < self.lo[a] || o > self.hi[a] {
                    return None;
                }
                continue;
            }
            let (mut n, mut f) = ((self.lo[a] - o) / d, (self.hi[a] - o) / d);
            if n > f {
                std::mem::swap(&mut n, &mut f);
            }
            f = f.max(f * (1.0 + WIDEN));
            t0 = t0.max(n);
            t1 = t1.min(f);
        }
        (t0 <= t1).then_some((t0, t1))
    }

    /// Visits leaves front to back; `leaf(prims, &mut t_best)` returns `true` to stop.
    #[inline]
    fn traverse<F: FnMut(&[u32], &mut f32) -> bool>(&self, ray: &Ray, t_max: f32, mut leaf: F) {
        let Some((t0, t1)) = self.root_interval(ray, t_max) else {
            return;
        };
        let inv = Vec3A::ONE / Vec3A::from(ray.direction);
        let mut best = t_max;
        let mut stack: Vec<(u32, f32, f32)> = Vec::with_capacity(64);
        let (mut node, mut tmin, mut tmax) = (0u32, t0, t1);
        loop {
            if tmin > best + best * TIE_SLACK {
                // Every remaining node starts further than the best hit.
                match stack.pop() {
                    Some((n, a, b)) => {
                        (node, tmin, tmax) = (n, a, b);
                        continue;
                    }
                    None => return,
                }
            }
            match self.nodes[node as usize] {
                KdNode::Interior { axis, pos, above } => {
                    let a = axis as usize;
                    let (o, d) = (ray.origin[a], ray.direction[a]);
                    let below_child = node + 1;
                    // Which child the origin is in first.
                    let below_first = o < pos || (o == pos && d <= 0.0);
                    let (first, second) = if below_first {
                        (below_child, above)
                    } else {
                        (above, below_child)
                    };
                    if d == 0.0 {
                        if o == pos {
                            stack.push((second, tmin, tmax));
                        }
                        node = first;
                        continue;
                    }
                    let t_split = (pos - o) * inv[a];
                    let (lo_s, hi_s) = if t_split >= 0.0 {
                        (t_split * (1.0 - WIDEN), t_split * (1.0 + WIDEN))
                    } else {
                        (t_split * (1.0 + WIDEN), t_split * (1.0 - WIDEN))
                    };
                    if lo_s > tmax || hi_s <= 0.0 {
                        node = first;
                    } else if hi_s < tmin {
                        node = second;
                    } else {
                        stack.push((second, lo_s.max(tmin), tmax));
                        node = first;
                        tmax = hi_s.min(tmax);
                    }
                }
                KdNode::Leaf { first, count } => {
                    let prims = &self.prims[first as usize..(first + count) as usize];
                    if leaf(prims, &mut best) {
                        return;
                    }
                    match stack.pop() {
                        Some((n, a, b)) => (node, tmin, tmax) = (n, a, b),
                        None => return,
                    }
                }
            }
        }
    }

    /// Closest hit on `(0, t_max]` with the same tie rule as the BVH (smaller index wins).
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(TriangleHit, u32)> {
        if !ray.is_valid() {
            return None;
        }
        let tr = TriangleRay::new(ray);
        let mut hit: Option<(TriangleHit, u32)> = None;
        let (mut bt, mut bi) = (f32::INFINITY, u32::MAX);
        self.traverse(ray, t_max, |prims, best| {
            for &p in prims {
                if let Some(h) = intersect_triangle_arrays(&tr, &self.tris[p as usize], *best)
                    && closer(h.t, p, bt, bi)
                {
                    (bt, bi) = (h.t, p);
                    *best = h.t;
                    hit = Some((h, p));
                }
            }
            false
        });
        hit
    }

    /// `true` when a triangle blocks the ray on `(0, t_max]`.
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        if !ray.is_valid() {
            return false;
        }
        let tr = TriangleRay::new(ray);
        let mut blocked = false;
        self.traverse(ray, t_max, |prims, _| {
            blocked = prims
                .iter()
                .any(|&p| intersect_triangle_arrays(&tr, &self.tris[p as usize], t_max).is_some());
            blocked
        });
        blocked
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::MeshGeometry;
    use crate::testing::{SplitMix, bunny, uv_sphere};

    #[test]
    fn kdtree_equals_brute_force_on_bunny() {
        let mesh = bunny();
        let tris: Vec<[Vec3; 3]> = (0..mesh.indices.len()).map(|t| mesh.triangle(t)).collect();
        let kd = KdTree::build(&tris);
        let g = MeshGeometry::new(mesh).unwrap();
        assert!(kd.node_count() > 100);
        let (lo, hi) = g.bounds().unwrap();
        let mut rng = SplitMix::new(6);
        for k in 0..4000 {
            let o = 0.5 * (lo + hi) + (hi - lo) * rng.vector(1.0);
            let d = match k % 3 {
                0 => {
                    g.mesh.positions[(rng.next_u64() % g.mesh.positions.len() as u64) as usize] - o
                }
                1 => rng.unit_vector(),
                _ => Vec3::new(0.0, rng.f32() - 0.5, 0.0),
            };
            let ray = Ray::new(o, d);
            let t_max = if k % 5 == 0 {
                rng.f32() * 5.0
            } else {
                f32::INFINITY
            };
            let a = kd.intersect(&ray, t_max).map(|(h, p)| (h.t, p));
            let b = g
                .intersect_brute_force(&ray, t_max)
                .map(|h| (h.hit.t, h.triangle));
            assert_eq!(a, b, "ray {k}");
            assert_eq!(kd.occluded(&ray, t_max), b.is_some());
        }
    }

    #[test]
    fn kdtree_watertight_from_inside() {
        let (p, t) = uv_sphere(Vec3::new(1e5, 0.0, 0.0), 1.0, 16, 24);
        let tris: Vec<[Vec3; 3]> = t.iter().map(|i| i.map(|k| p[k as usize])).collect();
        let kd = KdTree::build(&tris);
        let mut rng = SplitMix::new(3);
        for i in 0..5000 {
            let o = Vec3::new(1e5, 0.0, 0.0) + 0.4 * rng.vector(1.0);
            let d = if i % 2 == 0 {
                rng.unit_vector()
            } else {
                p[(rng.next_u64() % p.len() as u64) as usize] - o
            };
            assert!(
                kd.intersect(&Ray::new(o, d), f32::INFINITY).is_some(),
                "miss {i}"
            );
        }
    }
}
