//! The triangle BVH that meshes trace: 8 children per node collapsed from the binary obvhs
//! BVH, leaves of up to four triangles stored as one [`Triangle4`] batch, and traversal code
//! compiled twice from one source: once for the baseline target (SSE2) and once with
//! `avx2,fma` enabled, chosen at run time ([`Isa::detect`]).
//!
//! Why it is exact: the slab test is the conservative one of [`crate::bvh`] (near/far planes
//! picked by the sign of the direction, exit widened by `2γ₃`, culling at
//! `t_max·(1 + TIE_SLACK)`), evaluated eight lanes at a time; a merged leaf's box is the union
//! of the boxes it replaces, so every triangle whose binary leaf a ray reaches is still
//! offered to the triangle test; the batched triangle test is lane-for-lane the scalar
//! watertight test ([`intersect_triangle4`]); and ties are broken by [`closer`]. Both compiled
//! versions execute the same IEEE operations in the same order (Rust never fuses or
//! reassociates floating-point operations), so they return the same bits; the tests check both
//! against brute force anyway. Only rays whose `1/d` is finite take this path (callers use the
//! binary traversal otherwise).
//!
//! The order in which children are visited never changes the answer: a box is skipped only
//! when its entry lies beyond the current reach, which never drops below the final closest
//! hit's `t`, while every box holding that triangle has its (conservative) entry at or before
//! it; each triangle test gives the same bits whatever `t_max` it is called with, up to
//! accepting or not; and [`closer`] is a total order on `(t, index)`. So the order is free
//! for speed, and the two compiled versions may even differ in it.
//!
//! Speed choices, measured with `examples/raybench.rs` against Embree and with callgrind
//! (`examples/rayprofile.rs`): the 8-wide tree is the SAH-optimal collapse of the binary one
//! (the dynamic programme of Ylitie et al. 2017, [`TriangleBvh8::build`]); children are
//! visited nearest first (closest hit) with leaves queued like inner nodes, so a near leaf
//! shrinks `t_max` before far subtrees are opened, three or more hit children placed by
//! branch-free ranks (`rank8`); occlusion tests leaves as soon as their box is
//! hit. Tried and not kept (`reference/README.md`): ranking the inner children of occlusion
//! rays, contiguous sibling layout, transparent huge pages for the large tree.

use std::cell::RefCell;

use glam::{Vec3, Vec4};

use crate::bvh::{Bvh, TIE_SLACK, closer};
use crate::ray::Ray;
use crate::triangle::{Hit4, Triangle4, TriangleRay, intersect_triangle4};

/// Exit widening `2γ₃` (see [`crate::bvh`]).
const EXIT_WIDEN: f32 = 2.0 * 3.0 * (f32::EPSILON * 0.5) / (1.0 - 3.0 * (f32::EPSILON * 0.5));

/// Leaves hold at most this many triangles (one [`Triangle4`] batch).
const LEAF_MAX: u32 = 4;

/// Traversal stack entries. Each level leaves at most 7 siblings pending, so trees with
/// `7·depth < STACK` fit ([`TriangleBvh8::fits_stack`]; the 940k-triangle bunny has depth 10).
const STACK: usize = 128;

thread_local! {
    /// The closest-hit traversal stack of this thread (see [`TriangleBvh8::closest`]).
    static CLOSEST_STACK: RefCell<[(u32, f32); STACK]> = const { RefCell::new([(0, 0.0); STACK]) };
    /// The any-hit traversal stack of this thread.
    static ANY_STACK: RefCell<[u32; STACK]> = const { RefCell::new([0; STACK]) };
}

/// Trees with more node and leaf bytes than this prefetch the children they push. Measured:
/// the bunny's 350 KB tree ran 15% more instructions with prefetching and gained nothing; the
/// 940k-triangle tree (then 85 MB) gained ~30% on random rays. 2 MiB is half this CPU's L2.
const PREFETCH_ABOVE: usize = 2 << 20;

/// SAH price of visiting an 8-wide node (one [`TriangleBvh8::slab8`] per unit of area).
const COST_NODE: f32 = 1.0;

/// SAH price of testing a leaf batch (one [`intersect_triangle4`]), relative to
/// [`COST_NODE`].
const COST_LEAF: f32 = 1.5;

/// The collapse decisions of [`TriangleBvh8::build`], per binary node `n`:
/// `cost[n][k-1]` is the least cost of covering subtree `n` by at most `k` children of an
/// 8-wide node, reached by `n` itself (`split[n][k-1] == 0`: a leaf when `leaf[n]`, else an
/// 8-wide node) or by `split[n][k-1]` children from `n`'s left subtree and the rest from its
/// right one.
struct Plan {
    count: Vec<u32>,
    cost: Vec<[f32; 8]>,
    split: Vec<[u8; 8]>,
    /// The split of `n`'s children over the eight lanes when `n` is an 8-wide node.
    split_children: Vec<u8>,
    leaf: Vec<bool>,
}

impl Plan {
    fn new(b: &Bvh) -> Self {
        let len = b.nodes.len();
        let mut p = Plan {
            count: vec![0; len],
            cost: vec![[f32::INFINITY; 8]; len],
            split: vec![[0; 8]; len],
            split_children: vec![0; len],
            leaf: vec![false; len],
        };
        // Children before parents: a post-order walk (children follow their parent in
        // obvhs's layout, but do not rely on it).
        let mut order = Vec::with_capacity(len);
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            order.push(i);
            if b.nodes[i].count == 0 {
                stack.push(b.nodes[i].first as usize);
                stack.push(b.nodes[i].first as usize + 1);
            }
        }
        let area = |k: usize| {
            let n = &b.nodes[k];
            let e = Vec3::from(n.max) - Vec3::from(n.min);
            e.x * e.y + e.y * e.z + e.z * e.x
        };
        for &i in order.iter().rev() {
            let n = &b.nodes[i];
            let a = area(i);
            if n.count > 0 {
                // A binary leaf (obvhs holds at most two triangles in one, see `bvh.rs`).
                p.count[i] = n.count;
                p.leaf[i] = true;
                p.cost[i] = [COST_LEAF * a; 8];
                continue;
            }
            let (l, r) = (n.first as usize, n.first as usize + 1);
            p.count[i] = p.count[l] + p.count[r];
            // Covering by at most k roots taken from both children (k ≥ 2).
            let mut spread = [f32::INFINITY; 8];
            let mut spread_at = [0u8; 8];
            for k in 2..=8 {
                for j in 1..k {
                    let c = p.cost[l][j - 1] + p.cost[r][k - j - 1];
                    if c < spread[k - 1] {
                        spread[k - 1] = c;
                        spread_at[k - 1] = j as u8;
                    }
                }
            }
            let as_node = COST_NODE * a + spread[7];
            let as_leaf = if p.count[i] <= LEAF_MAX {
                COST_LEAF * a
            } else {
                f32::INFINITY
            };
            p.leaf[i] = as_leaf <= as_node;
            let itself = as_leaf.min(as_node);
            p.split_children[i] = spread_at[7];
            for k in 1..=8 {
                if k >= 2 && spread[k - 1] < itself {
                    p.cost[i][k - 1] = spread[k - 1];
                    p.split[i][k - 1] = spread_at[k - 1];
                } else {
                    p.cost[i][k - 1] = itself;
                }
            }
        }
        p
    }

    /// Appends the children that cover subtree `i` with at most `k` roots (see [`Plan`]).
    fn roots(&self, b: &Bvh, i: usize, k: usize, out: &mut Vec<usize>) {
        let j = self.split[i][k - 1] as usize;
        if j == 0 {
            out.push(i);
        } else {
            let l = b.nodes[i].first as usize;
            self.roots(b, l, j, out);
            self.roots(b, l + 1, k - j, out);
        }
    }
}

/// Child tag: set for a leaf (the rest is its batch index), clear for an inner node.
const LEAF_BIT: u32 = 1 << 31;

/// Eight children's boxes, `b[axis][0]` the minima and `b[axis][1]` the maxima, lane `i` for
/// child `i`; empty lanes hold the inverted box `[+∞, −∞]`, which no ray enters.
///
/// 224 bytes, aligned to 32 (each `[Vec4; 2]` is one aligned AVX load): at 64 the padding
/// made it 256 bytes, and a node spans four cache lines either way. On the 940k-triangle
/// mesh the smaller nodes and [`Triangle4`] batches cut the misses of a 2 MiB cache by ~2.5%
/// (callgrind cache simulation) and random rays ran 8–20% faster in three alternating runs.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
struct Node8 {
    b: [[[Vec4; 2]; 2]; 3],
    /// Inner child: node index; leaf child: `LEAF_BIT | batch`.
    child: [u32; 8],
}

/// The kernels one compiled traversal runs: the 8-wide slab test ([`TriangleBvh8::slab8`]),
/// the child ranking ([`TriangleBvh8::rank8`]) and the prefetch hint. They are parameters so
/// that one traversal source serves both instruction sets: the AVX2 versions are closures
/// built inside `#[target_feature]` functions, whose features they inherit.
struct Kernels<S, R, P> {
    slab: S,
    rank: R,
    prefetch: P,
}

/// The baseline [`Kernels`], as function pointers to the portable kernels.
type PortableKernels =
    Kernels<fn(&Node8, &Ray8, f32) -> (u32, [Vec4; 2]), fn([f32; 8]) -> [u32; 8], fn(*const u8)>;

/// [`Kernels::slab`]: hit mask and entry distances of a node's children.
trait Slab: Fn(&Node8, &Ray8, f32) -> (u32, [Vec4; 2]) {}
impl<F: Fn(&Node8, &Ray8, f32) -> (u32, [Vec4; 2])> Slab for F {}

/// [`Kernels::rank`]: per lane, the number of nearer lanes.
trait Rank: Fn([f32; 8]) -> [u32; 8] {}
impl<F: Fn([f32; 8]) -> [u32; 8]> Rank for F {}

/// [`Kernels::prefetch`]: a cache hint for one line.
trait Prefetch: Fn(*const u8) {}
impl<F: Fn(*const u8)> Prefetch for F {}

/// The instruction sets the traversal is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// The baseline target (SSE2 on x86-64): always available.
    Portable,
    /// AVX2 and FMA. Only [`Isa::detect`] makes one, after checking the CPU, so holding one is
    /// the proof the AVX2 traversal may run (no re-check per ray).
    Avx2Fma(Avx2Proof),
}

/// The private witness inside [`Isa::Avx2Fma`]: only [`Isa::detect`] constructs it, once
/// `is_x86_feature_detected!` has confirmed AVX2 and FMA.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Avx2Proof(());

impl Isa {
    /// The best set this CPU supports.
    #[inline]
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return Isa::Avx2Fma(Avx2Proof(()));
        }
        Isa::Portable
    }
}

/// Per-ray data of the 8-wide slab test.
#[derive(Debug, Clone, Copy)]
pub struct Ray8 {
    o: [Vec4; 3],
    inv: [Vec4; 3],
    /// Per axis, whether `d < 0` (then the near plane is the maximum): `Node8::b[a][neg]` is
    /// the near plane, `b[a][!neg]` the far one. A `bool` index needs no bounds check.
    neg: [bool; 3],
}

impl Ray8 {
    /// `None` when some `1/d` is infinite (use the binary traversal then).
    #[inline]
    pub fn new(origin: Vec3, direction: Vec3) -> Option<Self> {
        let inv = Vec3::ONE / direction;
        if !inv.is_finite() {
            return None;
        }
        Some(Self {
            o: [origin.x, origin.y, origin.z].map(Vec4::splat),
            inv: [inv.x, inv.y, inv.z].map(Vec4::splat),
            neg: [direction.x < 0.0, direction.y < 0.0, direction.z < 0.0],
        })
    }
}

/// The closest hit found by [`TriangleBvh8::closest`]: triangle index, `t` and barycentrics,
/// exactly as the scalar watertight test reports them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// Triangle index (as given to [`TriangleBvh8::build`]).
    pub prim: u32,
    /// Ray parameter.
    pub t: f32,
    /// Barycentrics `(b0, b1, b2)`.
    pub b: [f32; 3],
}

/// An 8-wide BVH over triangles with their vertices in leaf batches.
#[derive(Debug, Clone, Default)]
pub struct TriangleBvh8 {
    nodes: Vec<Node8>,
    batches: Vec<Triangle4>,
    /// When the whole tree is a single leaf: its batch.
    root_leaf: Option<u32>,
    /// Whether traversal prefetches pushed children: only for trees larger than
    /// [`PREFETCH_ABOVE`], where it pays (cache-resident trees only pay its instructions).
    prefetch: bool,
    depth: usize,
}

/// A prefetch hint for the line at `p` (`prefetcht0`: a hint, it never faults or reads).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn prefetch_line(p: *const u8) {
    use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
    _mm_prefetch::<_MM_HINT_T0>(p.cast());
}

impl TriangleBvh8 {
    /// Collapses `b` (whose leaf slots index `tris`, `tris[slot] = (triangle index, vertices)`)
    /// into the 8-wide tree of least SAH cost that keeps `b`'s subtrees: the dynamic programme
    /// of Ylitie, Karras & Laine (HPG 2017, "Efficient incoherent ray traversal on GPUs through
    /// compressed wide BVHs") with our two kinds of children, an 8-wide node and a leaf batch of
    /// at most four triangles, priced `COST_NODE` (1) and `COST_LEAF` (1.5) per unit of area.
    pub fn build(b: &Bvh, tris: &[(u32, [[f32; 3]; 3])]) -> Self {
        let mut out = Self::default();
        if b.nodes.is_empty() {
            return out;
        }
        let plan = Plan::new(b);
        if plan.count[0] <= LEAF_MAX {
            out.root_leaf = Some(out.leaf(b, 0, tris));
            out.depth = 1;
            return out;
        }
        out.inner(b, &plan, 0, tris, 1);
        let bytes =
            out.nodes.len() * size_of::<Node8>() + out.batches.len() * size_of::<Triangle4>();
        out.prefetch = bytes > PREFETCH_ABOVE;
        out
    }

    /// Gathers the triangles of binary subtree `i` into one batch.
    fn leaf(&mut self, b: &Bvh, i: usize, tris: &[(u32, [[f32; 3]; 3])]) -> u32 {
        let mut list = Vec::with_capacity(LEAF_MAX as usize);
        let mut stack = vec![i];
        while let Some(k) = stack.pop() {
            let n = &b.nodes[k];
            if n.count > 0 {
                for s in n.first..n.first + n.count {
                    list.push(tris[b.primitives[s as usize] as usize]);
                }
            } else {
                stack.push(n.first as usize + 1);
                stack.push(n.first as usize);
            }
        }
        let batch = Triangle4::pack(&list).unwrap_or_default();
        self.batches.push(batch);
        (self.batches.len() - 1) as u32
    }

    fn inner(
        &mut self,
        b: &Bvh,
        plan: &Plan,
        i: usize,
        tris: &[(u32, [[f32; 3]; 3])],
        depth: usize,
    ) -> u32 {
        self.depth = self.depth.max(depth);
        let n = &b.nodes[i];
        let (l, r) = (n.first as usize, n.first as usize + 1);
        let split = plan.split_children[i] as usize;
        let mut kids = Vec::with_capacity(8);
        plan.roots(b, l, split, &mut kids);
        plan.roots(b, r, 8 - split, &mut kids);
        let index = self.nodes.len();
        self.nodes.push(Node8 {
            b: [[[Vec4::INFINITY; 2], [Vec4::NEG_INFINITY; 2]]; 3],
            child: [0; 8],
        });
        let mut node = self.nodes[index];
        for (lane, &k) in kids.iter().enumerate() {
            let c = b.nodes[k];
            for a in 0..3 {
                node.b[a][0][lane / 4][lane % 4] = c.min[a];
                node.b[a][1][lane / 4][lane % 4] = c.max[a];
            }
            node.child[lane] = if plan.leaf[k] {
                LEAF_BIT | self.leaf(b, k, tris)
            } else {
                self.inner(b, plan, k, tris, depth + 1)
            };
        }
        self.nodes[index] = node;
        index as u32
    }

    /// The SAH cost of the tree relative to its root box: `Σ A(node)·COST_NODE +
    /// Σ A(leaf)·COST_LEAF` over `A(root)`, `A` the surface area (statistics).
    pub fn sah_cost(&self) -> f64 {
        let area = |lo: [f32; 3], hi: [f32; 3]| {
            let e = [0, 1, 2].map(|a| f64::from(hi[a] - lo[a]).max(0.0));
            e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
        };
        let lane_box = |n: &Node8, lane: usize| {
            let lo = [0, 1, 2].map(|a| n.b[a][0][lane / 4][lane % 4]);
            let hi = [0, 1, 2].map(|a| n.b[a][1][lane / 4][lane % 4]);
            (lo[0] <= hi[0]).then_some((lo, hi))
        };
        let mut total = 0.0;
        for n in &self.nodes {
            for lane in 0..8 {
                if let Some((lo, hi)) = lane_box(n, lane) {
                    let cost = if n.child[lane] & LEAF_BIT != 0 {
                        COST_LEAF
                    } else {
                        COST_NODE
                    };
                    total += f64::from(cost) * area(lo, hi);
                }
            }
        }
        let Some(root) = self.nodes.first() else {
            return 0.0;
        };
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for (l, h) in (0..8).filter_map(|lane| lane_box(root, lane)) {
            for a in 0..3 {
                lo[a] = lo[a].min(l[a]);
                hi[a] = hi[a].max(h[a]);
            }
        }
        let a_root = area(lo, hi);
        if a_root > 0.0 {
            f64::from(COST_NODE) + total / a_root
        } else {
            0.0
        }
    }

    /// The baseline kernels (without the prefetch hint, which only the large trees of the
    /// compiled version were measured to gain from).
    const PORTABLE: PortableKernels = Kernels {
        slab: Self::slab8,
        rank: Self::rank8,
        prefetch: |_| {},
    };

    /// Depth of the tree (root = 1).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Whether the tree is shallow enough for the fixed traversal stack.
    pub fn fits_stack(&self) -> bool {
        7 * self.depth < STACK
    }

    /// Node and leaf-batch counts (statistics).
    pub fn sizes(&self) -> (usize, usize) {
        (self.nodes.len(), self.batches.len())
    }

    /// The lanes whose boxes meet `(0, reach]` (bit `i` for child `i`; callers pass
    /// `reach = t_max + t_max·TIE_SLACK`, computed once per change of `t_max`) and
    /// their entry distances, four lanes per SSE register, NaN on the missed lanes (the child
    /// ordering of the traversal relies on it). With a finite `1/d` and finite or
    /// inverted-infinite boxes the arithmetic makes no NaN (`(±∞ − o)·(1/d)` is `±∞`, never
    /// `0·∞`).
    #[inline(always)]
    fn slab8(n: &Node8, r: &Ray8, reach: f32) -> (u32, [Vec4; 2]) {
        let mut mask = 0u32;
        let mut entries = [Vec4::ZERO; 2];
        let far_init = Vec4::splat(reach);
        for (g, entry) in entries.iter_mut().enumerate() {
            let mut tn = Vec4::ZERO;
            let mut tf = far_init;
            for a in 0..3 {
                let neg = r.neg[a];
                let (near, far) = (n.b[a][usize::from(neg)][g], n.b[a][usize::from(!neg)][g]);
                tn = tn.max((near - r.o[a]) * r.inv[a]);
                tf = tf.min((far - r.o[a]) * r.inv[a]);
            }
            // Widening the smallest exit widens each (x ↦ max(x, x·(1+w)) is monotone).
            let exit = tf.max(tf * (1.0 + EXIT_WIDEN));
            let hit = tn.cmple(exit);
            mask |= hit.bitmask() << (4 * g);
            *entry = Vec4::select(hit, tn, Vec4::NAN);
        }
        (mask, entries)
    }

    /// [`Self::slab8`] with one AVX register per eight lanes: the same IEEE operations in the
    /// same order and operand order (`vmaxps`/`vminps` are `maxps`/`minps` on eight lanes), so
    /// the same mask and entries bit for bit. The loads go through glam's `Vec4` halves, which
    /// the compiler fuses into one 256-bit load (no pointer, no `unsafe`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn slab8_avx(n: &Node8, r: &Ray8, reach: f32) -> (u32, [Vec4; 2]) {
        use std::arch::x86_64::{
            _CMP_LE_OQ, _mm256_blendv_ps, _mm256_castps256_ps128, _mm256_cmp_ps,
            _mm256_extractf128_ps, _mm256_max_ps, _mm256_min_ps, _mm256_movemask_ps, _mm256_mul_ps,
            _mm256_set_m128, _mm256_set1_ps, _mm256_sub_ps,
        };
        let wide = |v: [Vec4; 2]| _mm256_set_m128(v[1].into(), v[0].into());
        let splat = |v: Vec4| _mm256_set_m128(v.into(), v.into());
        let mut tn = _mm256_set1_ps(0.0);
        let mut tf = _mm256_set1_ps(reach);
        for a in 0..3 {
            let neg = r.neg[a];
            let (near, far) = (
                wide(n.b[a][usize::from(neg)]),
                wide(n.b[a][usize::from(!neg)]),
            );
            let (o, inv) = (splat(r.o[a]), splat(r.inv[a]));
            tn = _mm256_max_ps(tn, _mm256_mul_ps(_mm256_sub_ps(near, o), inv));
            tf = _mm256_min_ps(tf, _mm256_mul_ps(_mm256_sub_ps(far, o), inv));
        }
        let exit = _mm256_max_ps(tf, _mm256_mul_ps(tf, _mm256_set1_ps(1.0 + EXIT_WIDEN)));
        let hit = _mm256_cmp_ps::<_CMP_LE_OQ>(tn, exit);
        let mask = _mm256_movemask_ps(hit) as u32;
        let tn = _mm256_blendv_ps(_mm256_set1_ps(f32::NAN), tn, hit);
        let lo = Vec4::from(_mm256_castps256_ps128(tn));
        let hi = Vec4::from(_mm256_extractf128_ps::<1>(tn));
        (mask, [lo, hi])
    }

    /// For each lane, how many lanes have a smaller ordering key than it: the key is the
    /// entry distance's bits as an `i32` with the lane in the three low bits (distinct keys;
    /// see the closest-hit traversal for why NaN lanes and `-0.0` are harmless).
    #[inline(always)]
    fn rank8(t: [f32; 8]) -> [u32; 8] {
        let key: [i32; 8] = std::array::from_fn(|i| ((t[i].to_bits() & !7) | i as u32) as i32);
        let mut nearer = [0u32; 8];
        for (i, r) in nearer.iter_mut().enumerate() {
            for &kj in &key {
                *r += u32::from(kj < key[i]);
            }
        }
        nearer
    }

    /// [`Self::rank8`] in one AVX2 register: eight broadcast-compare-subtract steps (the
    /// compiler's own vectorisation of the portable loops took twice as many instructions).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn rank8_avx(t: [f32; 8]) -> [u32; 8] {
        use std::arch::x86_64::{
            _mm_castsi128_ps, _mm256_and_si256, _mm256_castps_si256, _mm256_castsi256_si128,
            _mm256_cmpgt_epi32, _mm256_extracti128_si256, _mm256_or_si256,
            _mm256_permutevar8x32_epi32, _mm256_set1_epi32, _mm256_setr_epi32, _mm256_setr_ps,
            _mm256_setzero_si256, _mm256_sub_epi32,
        };
        let t = _mm256_castps_si256(_mm256_setr_ps(
            t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7],
        ));
        let key = _mm256_or_si256(
            _mm256_and_si256(t, _mm256_set1_epi32(!7)),
            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
        );
        let mut count = _mm256_setzero_si256();
        for j in 0..8 {
            let kj = _mm256_permutevar8x32_epi32(key, _mm256_set1_epi32(j));
            // `key > kj` is all ones (−1) in the lanes lane `j` is nearer than.
            count = _mm256_sub_epi32(count, _mm256_cmpgt_epi32(key, kj));
        }
        let half = |v| Vec4::from(_mm_castsi128_ps(v)).to_array().map(f32::to_bits);
        let (lo, hi) = (
            half(_mm256_castsi256_si128(count)),
            half(_mm256_extracti128_si256::<1>(count)),
        );
        [lo[0], lo[1], lo[2], lo[3], hi[0], hi[1], hi[2], hi[3]]
    }

    /// [`Self::rank8`] compiled for `isa` (for the tests: the traversal calls the kernels
    /// directly).
    #[cfg(test)]
    fn rank8_isa(isa: Isa, t: [f32; 8]) -> [u32; 8] {
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma(_) => {
                #[allow(unsafe_code)]
                // SAFETY: `rank8_avx` only needs AVX2; holding an `Isa::Avx2Fma` proves
                // `Isa::detect` checked it (see `closest_isa`).
                unsafe {
                    Self::rank8_avx(t)
                }
            }
            _ => Self::rank8(t),
        }
    }

    /// Closest hit of `ray` on `(0, t_max]` with the [`closer`] tie rule, compiled for
    /// `isa`: `None` when the ray is not this tree's to trace (some `1/d` infinite: the caller
    /// uses the binary traversal), else the hit or `Some(None)` for a miss. `ray` must be
    /// valid ([`Ray::is_valid`]).
    ///
    /// The per-ray setup ([`Ray8`], [`TriangleRay`]) and the stack borrow happen inside the
    /// compiled function: built outside, the ray data went through memory and the AVX2 code
    /// re-splatted it (callgrind: ~60 instructions of a ~570-instruction camera ray). The
    /// stack lives in a thread-local: zeroing a fresh 1 KB array per ray cost ~7% of the ray.
    /// Nothing called inside can re-enter, so the borrow always succeeds; a fresh array is
    /// the fallback rather than a panic.
    #[inline]
    pub fn closest(&self, isa: Isa, ray: &Ray, t_max: f32) -> Option<Option<Closest>> {
        // The borrow is taken here, outside the compiled code: `LocalKey::with` is not inlined
        // into a `#[target_feature]` function, and a closure run by it lost the AVX2 inlining
        // (callgrind: +100 instructions per ray).
        CLOSEST_STACK.with(|cell| match cell.try_borrow_mut() {
            Ok(mut stack) => self.closest_isa(isa, ray, t_max, &mut stack),
            Err(_) => self.closest_fresh_stack(ray, t_max),
        })
    }

    #[inline(always)]
    fn closest_isa(
        &self,
        isa: Isa,
        ray: &Ray,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
    ) -> Option<Option<Closest>> {
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma(_) => {
                #[allow(unsafe_code)]
                // SAFETY: `closest_avx2` only needs AVX2 and FMA. An `Isa::Avx2Fma` carries an
                // `Avx2Proof`, whose field is private to this module and which only
                // `Isa::detect` constructs, right after `is_x86_feature_detected!` confirmed
                // that this CPU has both.
                unsafe {
                    self.closest_avx2(ray, t_max, stack)
                }
            }
            _ => self.closest_portable(ray, t_max, stack),
        }
    }

    /// Any hit of `ray` on `(0, t_max]`, compiled for `isa`; `None` as in [`Self::closest`].
    #[inline]
    pub fn occluded(&self, isa: Isa, ray: &Ray, t_max: f32) -> Option<bool> {
        ANY_STACK.with(|cell| match cell.try_borrow_mut() {
            Ok(mut stack) => self.occluded_isa(isa, ray, t_max, &mut stack),
            Err(_) => self.occluded_fresh_stack(ray, t_max),
        })
    }

    #[inline(always)]
    fn occluded_isa(
        &self,
        isa: Isa,
        ray: &Ray,
        t_max: f32,
        stack: &mut [u32; STACK],
    ) -> Option<bool> {
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma(_) => {
                #[allow(unsafe_code)]
                // SAFETY: `occluded_avx2` only needs AVX2 and FMA; holding an `Isa::Avx2Fma`
                // proves `Isa::detect` checked both (see `closest_isa`).
                unsafe {
                    self.occluded_avx2(ray, t_max, stack)
                }
            }
            _ => self.occluded_portable(ray, t_max, stack),
        }
    }

    // The portable traversals are out of line like the AVX2 ones: inlined, they made
    // `LocalKey::with` too large to inline, and its thread-local lookup became a call
    // through a function pointer on every ray (callgrind, bunny occlusion rays: 465 → 422
    // instructions per camera ray, 641 → 598 per random ray; closest hit, whose `with` stays
    // out of line, 549 → 544).
    #[inline(never)]
    fn closest_portable(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
    ) -> Option<Option<Closest>> {
        self.closest_one(ray, t_max, stack, &Self::PORTABLE)
    }

    #[inline(never)]
    fn occluded_portable(&self, ray: &Ray, t_max: f32, stack: &mut [u32; STACK]) -> Option<bool> {
        self.occluded_one(ray, t_max, stack, &Self::PORTABLE)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn closest_avx2(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
    ) -> Option<Option<Closest>> {
        // (A closure inherits its function's target features, so it may call `slab8_avx`.)
        self.closest_one(
            ray,
            t_max,
            stack,
            &Kernels {
                slab: |n: &Node8, r: &Ray8, t: f32| Self::slab8_avx(n, r, t),
                rank: |t: [f32; 8]| Self::rank8_avx(t),
                prefetch: |p: *const u8| prefetch_line(p),
            },
        )
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn occluded_avx2(&self, ray: &Ray, t_max: f32, stack: &mut [u32; STACK]) -> Option<bool> {
        self.occluded_one(
            ray,
            t_max,
            stack,
            &Kernels {
                slab: |n: &Node8, r: &Ray8, t: f32| Self::slab8_avx(n, r, t),
                rank: |t: [f32; 8]| Self::rank8_avx(t),
                prefetch: |p: *const u8| prefetch_line(p),
            },
        )
    }

    #[inline(always)]
    fn closest_one(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
        k: &Kernels<impl Slab, impl Rank, impl Prefetch>,
    ) -> Option<Option<Closest>> {
        let r8 = Ray8::new(ray.origin, ray.direction)?;
        let tr = TriangleRay::new(ray);
        Some(self.closest_impl(&tr, &r8, t_max, stack, k))
    }

    #[inline(always)]
    fn occluded_one(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [u32; STACK],
        k: &Kernels<impl Slab, impl Rank, impl Prefetch>,
    ) -> Option<bool> {
        let r8 = Ray8::new(ray.origin, ray.direction)?;
        let tr = TriangleRay::new(ray);
        Some(self.occluded_impl(&tr, &r8, t_max, stack, k))
    }

    /// [`Self::closest`] over many rays in one call: `out[i]` is `None` when ray `i` is not
    /// this tree's to trace (some `1/d` infinite: the caller uses the binary traversal),
    /// `Some(None)` for an invalid ray or a miss, else `Some(Some(hit))`, bit-identical to
    /// [`Self::closest`]. One dispatch, one stack and one setup for the whole slice: on the
    /// bunny's camera rays that is ~100 of ~600 instructions per ray (callgrind).
    pub(crate) fn closest_many(
        &self,
        isa: Isa,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<Option<Closest>>],
    ) {
        let mut stack = [(0u32, 0.0f32); STACK];
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma(_) => {
                #[allow(unsafe_code)]
                // SAFETY: `closest_many_avx2` only needs AVX2 and FMA; holding an
                // `Isa::Avx2Fma` proves `Isa::detect` checked both (see `closest_isa`).
                unsafe {
                    self.closest_many_avx2(rays, t_max, out, &mut stack)
                }
            }
            _ => self.closest_many_impl(rays, t_max, out, &mut stack, &Self::PORTABLE),
        }
    }

    /// [`Self::occluded`] over many rays, `out[i]` as in [`Self::closest_many`].
    pub(crate) fn occluded_many(
        &self,
        isa: Isa,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<bool>],
    ) {
        let mut stack = [0u32; STACK];
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma(_) => {
                #[allow(unsafe_code)]
                // SAFETY: `occluded_many_avx2` only needs AVX2 and FMA; holding an
                // `Isa::Avx2Fma` proves `Isa::detect` checked both (see `closest_isa`).
                unsafe {
                    self.occluded_many_avx2(rays, t_max, out, &mut stack)
                }
            }
            _ => self.occluded_many_impl(rays, t_max, out, &mut stack, &Self::PORTABLE),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn closest_many_avx2(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<Option<Closest>>],
        stack: &mut [(u32, f32); STACK],
    ) {
        self.closest_many_impl(
            rays,
            t_max,
            out,
            stack,
            &Kernels {
                slab: |n: &Node8, r: &Ray8, t: f32| Self::slab8_avx(n, r, t),
                rank: |t: [f32; 8]| Self::rank8_avx(t),
                prefetch: |p: *const u8| prefetch_line(p),
            },
        )
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn occluded_many_avx2(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<bool>],
        stack: &mut [u32; STACK],
    ) {
        self.occluded_many_impl(
            rays,
            t_max,
            out,
            stack,
            &Kernels {
                slab: |n: &Node8, r: &Ray8, t: f32| Self::slab8_avx(n, r, t),
                rank: |t: [f32; 8]| Self::rank8_avx(t),
                prefetch: |p: *const u8| prefetch_line(p),
            },
        )
    }

    #[inline(always)]
    fn closest_many_impl(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<Option<Closest>>],
        stack: &mut [(u32, f32); STACK],
        k: &Kernels<impl Slab, impl Rank, impl Prefetch>,
    ) {
        for (ray, o) in rays.iter().zip(out.iter_mut()) {
            *o = if !ray.is_valid() {
                Some(None)
            } else {
                self.closest_one(ray, t_max, stack, k)
            };
        }
    }

    #[inline(always)]
    fn occluded_many_impl(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<bool>],
        stack: &mut [u32; STACK],
        k: &Kernels<impl Slab, impl Rank, impl Prefetch>,
    ) {
        for (ray, o) in rays.iter().zip(out.iter_mut()) {
            *o = if !ray.is_valid() {
                Some(false)
            } else {
                self.occluded_one(ray, t_max, stack, k)
            };
        }
    }

    // The unreachable fallbacks live out of line (inline, the compiler zeroed their array on
    // every call, before the borrow was even tried) and run the portable code, which returns
    // the same bits.
    #[cold]
    #[inline(never)]
    fn closest_fresh_stack(&self, ray: &Ray, t_max: f32) -> Option<Option<Closest>> {
        self.closest_one(ray, t_max, &mut [(0, 0.0); STACK], &Self::PORTABLE)
    }

    #[cold]
    #[inline(never)]
    fn occluded_fresh_stack(&self, ray: &Ray, t_max: f32) -> Option<bool> {
        self.occluded_one(ray, t_max, &mut [0; STACK], &Self::PORTABLE)
    }

    /// Asks for the cache lines of child `c` (a node or a leaf batch) ahead of its visit:
    /// children pushed on the stack are visited later, and on the 940k-triangle mesh a ray is
    /// bound by memory latency. Only addresses are formed (`wrapping_add`), nothing is read.
    #[inline(always)]
    fn prefetch_child(&self, c: u32, prefetch: &impl Prefetch) {
        if !self.prefetch {
            return;
        }
        let (p, bytes) = if c & LEAF_BIT != 0 {
            let p = self.batches.as_ptr().wrapping_add((c & !LEAF_BIT) as usize);
            (p.cast::<u8>(), size_of::<Triangle4>())
        } else {
            let p = self.nodes.as_ptr().wrapping_add(c as usize);
            (p.cast::<u8>(), size_of::<Node8>())
        };
        for line in (0..bytes).step_by(64) {
            prefetch(p.wrapping_add(line));
        }
    }

    /// Tests one batch against the best hit so far.
    #[inline(always)]
    fn leaf_closest(&self, batch: u32, tr: &TriangleRay, t_max: &mut f32, best: &mut Closest) {
        let bt = &self.batches[batch as usize];
        let h: Hit4 = intersect_triangle4(tr, bt, *t_max);
        if h.mask == 0 {
            return;
        }
        // Arrays, not `Vec4[i]`: a lane picked by a run-time index compiled to a jump table.
        let (t, b0, b1, b2) = (
            h.t.to_array(),
            h.b0.to_array(),
            h.b1.to_array(),
            h.b2.to_array(),
        );
        let mut m = h.mask;
        while m != 0 {
            let i = m.trailing_zeros() as usize & 3;
            m &= m - 1;
            if closer(t[i], bt.prim[i], best.t, best.prim) {
                *best = Closest {
                    prim: bt.prim[i],
                    t: t[i],
                    b: [b0[i], b1[i], b2[i]],
                };
                *t_max = t[i];
            }
        }
    }

    #[inline(always)]
    fn closest_impl(
        &self,
        tr: &TriangleRay,
        r: &Ray8,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
        k: &Kernels<impl Slab, impl Rank, impl Prefetch>,
    ) -> Option<Closest> {
        let mut best = Closest {
            prim: u32::MAX,
            t: f32::INFINITY,
            b: [0.0; 3],
        };
        let mut t_max = t_max;
        if let Some(batch) = self.root_leaf {
            self.leaf_closest(batch, tr, &mut t_max, &mut best);
        } else if !self.nodes.is_empty() {
            self.closest_loop(tr, r, t_max, &mut best, stack, k);
        }
        (best.prim != u32::MAX).then_some(best)
    }

    #[inline(always)]
    fn closest_loop(
        &self,
        tr: &TriangleRay,
        r: &Ray8,
        mut t_max: f32,
        best: &mut Closest,
        stack: &mut [(u32, f32); STACK],
        k: &Kernels<impl Slab, impl Rank, impl Prefetch>,
    ) {
        let mut sp = 0usize;
        let mut cur = 0u32;
        let mut reach = t_max + t_max * TIE_SLACK;
        loop {
            if cur & LEAF_BIT != 0 {
                self.leaf_closest(cur & !LEAF_BIT, tr, &mut t_max, best);
                reach = t_max + t_max * TIE_SLACK;
            } else {
                let n = &self.nodes[cur as usize];
                let (mask, tn) = (k.slab)(n, r, reach);
                let tn = [tn[0].to_array(), tn[1].to_array()];
                if mask != 0 {
                    let first = mask.trailing_zeros() as usize;
                    if mask & (mask - 1) == 0 {
                        // One child: no stack traffic.
                        cur = n.child[first];
                        continue;
                    }
                    let rest = mask & (mask - 1);
                    if rest & (rest - 1) == 0 {
                        // Two children (the common case): push the farther, visit the
                        // nearer at once.
                        let second = rest.trailing_zeros() as usize;
                        let (ta, tb) = (tn[first >> 2][first & 3], tn[second >> 2][second & 3]);
                        let (near, far, t_far) = if tb < ta {
                            (second, first, ta)
                        } else {
                            (first, second, tb)
                        };
                        stack[sp] = (n.child[far], t_far);
                        sp += 1;
                        self.prefetch_child(n.child[far], &k.prefetch);
                        cur = n.child[near];
                        continue;
                    }
                    // Three or more children: each goes below the top by the number of
                    // hit children nearer than it, so that the nearest ends on top. The
                    // counts come from all-pairs comparisons (vectorised, no branch per
                    // pair: the insertion sort they replace mispredicted). Keys are the
                    // entry distances' bits (non-negative floats order as their bits; a
                    // `-0.0` entry, negative as an `i32`, counts as nearest) with the lane
                    // in the three low bits, so they are distinct; missed lanes hold NaN
                    // (see `slab8`), whose key exceeds every finite or infinite entry's, so
                    // they are nearer than no hit lane and the hit lanes fill the `k` slots
                    // exactly. The order is only a heuristic (every pushed child within
                    // reach is visited), so the coarsened key changes no result.
                    let t8 = [
                        tn[0][0], tn[0][1], tn[0][2], tn[0][3], tn[1][0], tn[1][1], tn[1][2],
                        tn[1][3],
                    ];
                    let nearer = (k.rank)(t8);
                    let top = sp + mask.count_ones() as usize - 1;
                    let mut m = mask;
                    while m != 0 {
                        let i = m.trailing_zeros() as usize & 7;
                        m &= m - 1;
                        let c = n.child[i];
                        stack[top - nearer[i] as usize] = (c, t8[i]);
                        self.prefetch_child(c, &k.prefetch);
                    }
                    sp = top + 1;
                }
            }
            // Pop the nearest pending child still within reach.
            loop {
                if sp == 0 {
                    return;
                }
                sp -= 1;
                let (c, t) = stack[sp];
                if t <= reach {
                    cur = c;
                    break;
                }
            }
        }
    }

    #[inline(always)]
    fn occluded_impl(
        &self,
        tr: &TriangleRay,
        r: &Ray8,
        t_max: f32,
        stack: &mut [u32; STACK],
        k: &Kernels<impl Slab, impl Rank, impl Prefetch>,
    ) -> bool {
        if let Some(batch) = self.root_leaf {
            return intersect_triangle4(tr, &self.batches[batch as usize], t_max).mask != 0;
        }
        !self.nodes.is_empty() && self.occluded_loop(tr, r, t_max, stack, k)
    }

    #[inline(always)]
    fn occluded_loop(
        &self,
        tr: &TriangleRay,
        r: &Ray8,
        t_max: f32,
        stack: &mut [u32; STACK],
        k: &Kernels<impl Slab, impl Rank, impl Prefetch>,
    ) -> bool {
        let hit =
            |batch: u32| intersect_triangle4(tr, &self.batches[batch as usize], t_max).mask != 0;
        let reach = t_max + t_max * TIE_SLACK;
        let mut sp = 0usize;
        let mut cur = 0u32;
        loop {
            let n = &self.nodes[cur as usize];
            let (mut m, _) = (k.slab)(n, r, reach);
            // Leaves first (an early exit saves the subtrees), inner children pushed.
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                let c = n.child[i];
                if c & LEAF_BIT != 0 {
                    if hit(c & !LEAF_BIT) {
                        return true;
                    }
                } else {
                    stack[sp] = c;
                    sp += 1;
                    self.prefetch_child(c, &k.prefetch);
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            cur = stack[sp];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::BuildQuality;

    #[test]
    fn bvh8_rank_orders_hit_lanes_in_both_versions() {
        // Entry distances as the slab test leaves them: non-negative (including -0.0, which
        // `max(0, x)` can return), possibly equal or infinite, NaN on missed lanes. The hit
        // lanes' counts must be a permutation of 0..k (each gets its own stack slot), nearer
        // entries lower, and both compiled versions must agree.
        let mut rng = crate::testing::SplitMix::new(11);
        let pool = [0.0, -0.0, 1.0, 1.0, 2.5, f32::INFINITY, 1e-40, 3.0e38];
        for _ in 0..2000 {
            let t: [f32; 8] = std::array::from_fn(|_| {
                let r = rng.f32();
                if r < 0.3 {
                    f32::NAN
                } else if r < 0.6 {
                    pool[(rng.next_u64() % pool.len() as u64) as usize]
                } else {
                    rng.f32() * 10.0
                }
            });
            let rank = TriangleBvh8::rank8(t);
            for isa in [Isa::Portable, Isa::detect()] {
                assert_eq!(TriangleBvh8::rank8_isa(isa, t), rank, "{t:?}");
            }
            let hit: Vec<usize> = (0..8).filter(|&i| !t[i].is_nan()).collect();
            let mut seen: Vec<u32> = hit.iter().map(|&i| rank[i]).collect();
            seen.sort_unstable();
            assert_eq!(seen, (0..hit.len() as u32).collect::<Vec<_>>(), "{t:?}");
            for &i in &hit {
                for &j in &hit {
                    // Strictly nearer (beyond the three key bits the lane number takes):
                    // ranked lower. -0.0 counts as the nearest.
                    let key = |x: f32| if x == 0.0 { -1.0 } else { x };
                    if key(t[i]) < key(t[j]) && t[i].to_bits() >> 3 != t[j].to_bits() >> 3 {
                        assert!(rank[i] < rank[j], "{t:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn bvh8_leaves_hold_every_triangle_once() {
        // A random soup: every triangle must sit in exactly one leaf (padding lanes repeat a
        // triangle of the same leaf, so count distinct indices per batch).
        let mut rng = crate::testing::SplitMix::new(3);
        let tris: Vec<(u32, [[f32; 3]; 3])> = (0..1000u32)
            .map(|k| {
                let c = rng.vector(10.0);
                (k, [0, 1, 2].map(|_| (c + rng.vector(1.0)).to_array()))
            })
            .collect();
        let bounds: Vec<(Vec3, Vec3)> = tris
            .iter()
            .map(|(_, p)| {
                let [a, b, c] = p.map(Vec3::from);
                (a.min(b).min(c), a.max(b).max(c))
            })
            .collect();
        let bin = Bvh::build(&bounds, BuildQuality::Medium);
        let slots: Vec<(u32, [[f32; 3]; 3])> =
            bin.primitives.iter().map(|&k| tris[k as usize]).collect();
        let mut bin = bin;
        bin.primitives = (0..slots.len() as u32).collect();
        let wide = TriangleBvh8::build(&bin, &slots);
        assert!(wide.fits_stack());
        let mut seen = vec![0u32; tris.len()];
        for b in &wide.batches {
            let mut lanes = b.prim.to_vec();
            lanes.dedup();
            for p in lanes {
                seen[p as usize] += 1;
            }
        }
        assert!(seen.iter().all(|&n| n == 1), "{:?}", seen.iter().max());
        // Leaves of at most four: at least a quarter as many batches as triangles.
        assert!(wide.batches.len() * 4 >= tris.len());
        // The tree built is the one the collapse priced: its SAH cost, recomputed from the
        // nodes in f64, equals the programme's f32 optimum. The programme adds ~2·10³ positive
        // terms along a tree of depth ≤ 30 (binary tree here) and 8 per level, each sum
        // rounding once: relative error ≤ ~40·2⁻²⁴ ≈ 2.4·10⁻⁶; 10⁻⁵ leaves room.
        let plan = Plan::new(&bin);
        let r = &bin.nodes[0];
        let e = Vec3::from(r.max) - Vec3::from(r.min);
        let optimum = f64::from(plan.cost[0][0]) / f64::from(e.x * e.y + e.y * e.z + e.z * e.x);
        let cost = wide.sah_cost();
        assert!(
            (cost - optimum).abs() <= 1e-5 * optimum,
            "{cost} vs {optimum}"
        );
    }
}
