//! The triangle BVH that meshes trace: 8 children per node collapsed from the binary obvhs
//! BVH, leaves of up to four triangles stored as one [`Triangle4`] batch, and traversal code
//! compiled twice from one source: once for the baseline target (SSE2) and once with
//! `avx2,fma` enabled, chosen at run time ([`Isa::detect`]).
//!
//! Why it is exact: the slab test is conservative (the portable one is that of [`crate::bvh`]:
//! near/far planes picked by the sign of the direction, exit widened by `2γ₄`; the AVX2 one is
//! Embree's fused form with a per-ray slack, `FMA_SLACK_REL`; both cull at
//! `t_max·(1 + TIE_SLACK)`), evaluated eight lanes at a time; a merged leaf's box is the union
//! of the boxes it replaces, so every triangle whose binary leaf a ray reaches is still
//! offered to the triangle test; the batched triangle test is lane-for-lane the scalar
//! watertight test ([`intersect_triangle4`]); and ties are broken by [`closer`]. The two
//! compiled versions' slab tests may visit slightly different boxes (a few ulps apart at a
//! box's boundary), but their triangle tests execute the same IEEE operations in the same order
//! (Rust never fuses or reassociates floating-point operations), so by the order argument
//! below they return the same bits; the tests check both against brute force anyway. Only rays
//! whose `1/d` (and `o/d`) is finite take this path (callers use the binary traversal
//! otherwise).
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
//!
//! **Interleaved slices** (2026-12-15): on trees above 2 MiB the slice API
//! (`TriangleBvh8::closest_many`, `occluded_many`) advances `INTERLEAVE` = 8 rays in turn, one node
//! (or leaf) per step, each step prefetching the walk's next node. An incoherent ray on the
//! 940k-triangle mesh waits on one dependent load per level (its next node is known only once this
//! one is tested), and a node's four cache lines arrive in parallel, so what bounds it is the
//! length of that chain, not the lines; the other rays' steps fill the wait. Each walk is exactly
//! the per-ray one, so the bits are the same (tested). Measured (`rayprofile`, alternating runs,
//! medians): 940k random rays, closest 2.31 → 4.10 Mrays/s, occlusion 2.57 → 3.28; 4 rays gave 3.13
//! / 2.89, 16 gave 3.86 / 2.85 against 8's 3.74 / 3.12 in the same runs. Not on the bunny's 300 KB
//! tree (interleaving all trees cost its random rays 5–12% closest, 8–20% occluded, with 2–8 rays),
//! and not for slices whose rays share one origin (camera rays: coherent, their nodes are in the
//! cache, and interleaving cost the 940k camera rays 7% of closest-hit speed). Against Embree
//! (raybench, 2026-12-15, commit `d88ad60`, medians of three runs, slice API): 940k random rays
//! 1.42 closest, 1.07 occluded, where the previous code measured 0.83 / 0.85 in the same runs.
//!
//! **Quantised child boxes** ([`NodeFormat::Quantised`], opt-in): Ylitie et al.'s and Embree's
//! compressed nodes, each child box as six bytes on a per-node power-of-two grid (`QNode8`),
//! rounded outwards with the traversal's own decode so the decoded box contains the exact one (the
//! AVX2 decode is one `fma`, the portable one `mul` then `add`: `q·s` is exact, so both round the
//! same sum once); the slab test is then the same conservative test on a larger box, and the hits
//! the same bits (tested against the exact format). They halve the node lines (128 instead of 224
//! bytes) and cut the 940k random rays' simulated misses of a 2 MiB cache by a third (9.06 → 6.13
//! per ray), but the decode adds ~110 instructions per ray (+14% bunny, +12% 940k), and since the
//! lines of a node arrive together the misses saved were not on the critical chain: 940k random
//! rays +2–3% (within the noise), camera rays 10–13% slower before interleaving; with it, random
//! closest −2% and occlusion −9%. So exact boxes stay the default ([`NodeFormat`]).
//!
//! **A node visit is a link of a dependent chain** (2026-12-15, second round): the next node's
//! address is known only once this node's mask is, so the slab test's *latency*, not its
//! instruction count, is the ray's. Embree under the same callgrind runs about as many
//! instructions per bunny random ray as we do (~600 in its traversal, ~700 with `rtcIntersect1`
//! and embreex's loop, against our ~730) and as many simulated mispredictions (7.6 against 7.8),
//! yet ran ~20% faster. So the slab test reduces pairwise (`max(max(a, b), max(c, 0))`, depth 2
//! instead of a chain of 3) and widens the exit in the far planes' reciprocal
//! (`FAR_WIDEN`), with no multiply after the `min`: bunny random closest hit (slice API,
//! rayprofile, medians of alternations) 6.09 → 6.40 Mrays/s for the reductions, +2% more for
//! the widening. The batched triangle test has an AVX2 transcription
//! ([`crate::triangle::intersect_triangle4_avx`], same IEEE operations) whose edge-sign verdict
//! is one `movmskpd`, and the ray setup chooses the triangle test's axes without branches
//! (~0.9 simulated mispredictions per random ray fewer). Tried and not kept in this round:
//! calling the out-of-line per-ray traversal per ray from the slice API (random rays the same,
//! camera rays −7%), interleaving camera rays on the 940k mesh with 4 or 8 walks (−12%, −11%).
//!
//! **Fused, integer-reduced slab test** (2026-12-15, third round): the AVX2 slab test evaluates
//! each plane as one `fma(b, 1/d, −o/d ∓ s)` (Embree's form: 4 cycles where `(b − o)·(1/d)` took
//! 8) and reduces and compares the eight lanes' `t` on their bits as `i32` (`vpmaxsd`,
//! `vpminsd`, `vpcmpgtd`: 1 cycle each where `vmaxps`, `vminps`, `vcmpps` take 4; valid because
//! the entry includes `+0` and a negative exit misses either way), widening the exit by
//! `FMA_EXIT_ULPS` ulps with an integer add instead of a second reciprocal. A node visit's
//! link of the chain goes from ~23 to ~11 cycles of arithmetic. The per-ray slack `s = 4u·|o/d|`
//! (`FMA_SLACK_REL`, derived there; a box grown by ~4 ulps of the origin's coordinates) keeps
//! it conservative where `b/d` and `o/d` cancel: a test moved to `2¹⁷` fails without it, as do
//! the bunny's and the watertight tests at 10⁵. Measured (rayprofile, alternating, medians):
//! bunny random closest hit 7.02 → 7.25 Mrays/s (slice API), 7.26 → 7.73 (per ray), occlusion
//! 9.22 → 9.4; 940k camera closest per ray 10.75 → 11.56; 940k random per ray 1.48 → 1.57.
//! Callgrind counts more instructions (bunny random closest, slice: 705 → 732 per ray; the ray's
//! nine constants no longer fit the sixteen registers with the node's) and ~0.2 fewer simulated
//! mispredictions (7.9 → 7.7). The mask is `exit + 9 ulps > entry`, the hit lanes straight out
//! of `vmovmskps` (no inversion on the chain). The closest-hit slice API writes its results in
//! the caller's type (`ClosestOut`) and in place, 1024 rays a call: the intermediate buffer
//! and its branchy conversion cost ~0.4 mispredictions per random ray, and the 64-ray calls
//! drained the interleaved walks 16 times as often (rayprofile, medians of five: bunny random
//! 7.02 → 7.13 Mrays/s, camera 17.55 → 18.23; 940k random 3.75 → 3.95, camera 10.50 → 11.29).
//! Tried and not kept in this round (rayprofile, alternating, medians of 4–5): the zero-or-one
//! child case as a bit selection between the child and the stack's top with a `DONE` sentinel
//! at the stack's bottom (simulated mispredictions 7.68 → 7.42 per random ray, but 738 → 794
//! instructions and slower: slice 7.12 → 6.93, per ray 7.39 → 6.49, camera 18.79 → 17.53);
//! 256-byte nodes (a shift instead of the `imul` by 224 on the chain; 940k random per ray
//! 1.54 → 1.38, camera 10.96 → 10.52); splitting one ray of the per-ray API into four walks
//! over its pending subtrees on large trees (idle walks take another's nearest pending child,
//! the reach shared per round; same bits, tested): 940k random 1.66 → 1.66, camera rays
//! 11.5 → 4.6; 1024-ray chunks for the occlusion slice API (940k random 2.95 → 2.95).

use std::cell::RefCell;

use glam::{Vec3, Vec4};

use crate::bvh::{Bvh, TIE_SLACK, closer};
use crate::ray::Ray;
#[cfg(target_arch = "x86_64")]
use crate::triangle::intersect_triangle4_avx;
use crate::triangle::{Hit4, Triangle4, TriangleRay, intersect_triangle4};

/// Exit widening `2γ₄` (see [`crate::bvh`]; the quantised slab test).
const EXIT_WIDEN: f32 = 2.0 * 4.0 * (f32::EPSILON * 0.5) / (1.0 - 4.0 * (f32::EPSILON * 0.5));

/// The widening of the exact-box slab test, applied to the far planes' reciprocal direction
/// ([`Ray8::inv_far`]) and to the reach, so that no multiply follows the exit's `min`: `2γ₄`.
/// Why enough: with `u = ε/2`, a far-plane `t` is `(far − o)·round(round(1/d)·(1+w))`, four
/// roundings, so at least `t_exact·(1+w)·(1−u)⁴`, while a near-plane `t` (three roundings)
/// is at most `t_exact·(1+u)³`; `(1+8u)(1−u)⁴ ≥ (1+u)³`, so an exact interval that is not
/// empty stays not empty (and one reaching `reach` keeps `t_near ≤ round(reach·(1+w))`).
/// (pbrt's `IntersectP` widens by `2γ₃` after the `min`, also four roundings, and is about one
/// `u` short of this bound; [`crate::bvh`], the 4-wide tree, the quantised slab test and the
/// kd-tree now widen by `2γ₄` too.)
const FAR_WIDEN: f32 = 2.0 * 4.0 * (f32::EPSILON * 0.5) / (1.0 - 4.0 * (f32::EPSILON * 0.5));

/// The relative slack `s = 4u·|P|` (`u = ε/2`, `P = round(o·inv)`) of the AVX2 slab test, which
/// evaluates each plane as one `fma(b, inv, c)` with a per-ray addend (`c = −round(P + s)` for
/// the near planes, `round(s − P)` for the far ones) instead of `(b − o)·inv`: Embree's form,
/// one rounding and 4 cycles where the subtraction and product were two and 8, on the chain of
/// dependent loads a ray walks (see the module doc).
///
/// Why it stays conservative: `b·inv − o·inv = (b − o)·inv = t·(1+ε₁)` exactly (`t` the exact
/// plane distance, `inv = (1/d)(1+ε₁)`), and the addend differs from `−o·inv` by `∓s` plus the
/// roundings of `P` and of `P ± s`, at most `u|o·inv| + u(|P| + s) + 2η` (`η = 2⁻¹⁵⁰`, gradual
/// underflow); `s ≥ 2u|P|(1 + 2u) + 2η` covers both, so the fused sum is at most `t·(1+ε₁)` on a
/// near plane and at least that on a far plane, and the `fma` rounds it once, monotonically. If
/// the exact ray meets the box at some `t* ∈ (0, reach]`, every near plane's exact `t` is at
/// most `t*` and every far plane's at least `t*`, so each computed near `t` is at most
/// `T₁ = round(t*(1+u))` (a negative exact `t` stays `≤ 0`), and each far `t`, and the reach, at
/// least `T₀ = round(t*(1−u))`. `T₁ ≤ T₀·(1+u)²/(1−u)²`, at most 5 ulps above `T₀` (an ulp of
/// `x` exceeds `u·x`; below `2⁻¹²⁶`, 2 subnormal ulps), so the test "entry ≤ exit +
/// [`FMA_EXIT_ULPS`] on the bits" reports the lane. (`s = 4u|P|` is exact unless it is below
/// [`FMA_SLACK_ABS`], which then takes over and also covers the subnormal roundings.)
const FMA_SLACK_REL: f32 = 4.0 * (f32::EPSILON * 0.5);

/// The least slack of [`FMA_SLACK_REL`]: `2⁻¹⁰⁰`, far above the `2⁻¹⁴⁹` of a subnormal rounding
/// and far below any distance a box test resolves.
const FMA_SLACK_ABS: f32 = 1.0 / (1u128 << 100) as f32;

/// The exit widening of the AVX2 slab test, in ulps added to the exit's bits ([`FMA_SLACK_REL`]
/// derives 5; 8 for margin). An integer add after the reduction instead of a second reciprocal
/// `inv·(1 + 2γ₄)` for the far planes: three fewer vector registers held per ray (with them the
/// loop spilled the ray's constants to the stack).
const FMA_EXIT_ULPS: i32 = 8;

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

/// A [`Node8`] with its child boxes quantised to bytes (Ylitie, Karras & Laine 2017; Embree's
/// quantised nodes): per axis an origin `p` and a power-of-two scale `s = 2^(e−127)`, and per
/// child and axis `q_lo, q_hi ∈ 0..=255` whose decoded bounds `p + q·s` (f32 arithmetic,
/// [`decode`]) contain the exact box ([`QNode8::from_exact`] checks each one with the very
/// expression the traversal evaluates). The slab test on the decoded box is then the
/// conservative one of [`Node8`] on a larger box, so it reaches a superset of the triangles
/// and the hits are the same bits.
///
/// 128 bytes aligned to 64 instead of 224 (two cache lines instead of four). The scales are
/// stored as floats (a broadcast from memory, where exponent bytes took four instructions per
/// axis to decode) and the count as a 32-bit lane; at 96 bytes the node would still touch two
/// lines. The children occupy lanes `0..count` (the collapse fills them in order); the other
/// lanes decode to some box inside the node and are masked out by `count`, not by their bytes.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct QNode8 {
    /// `q[axis][0]` the lower bounds, `q[axis][1]` the upper ones, lane `i` for child `i`.
    q: [[[u8; 8]; 2]; 3],
    /// The origin per axis: the least lower bound of the children.
    p: [f32; 3],
    /// The scale per axis, `quant_scale(e)` for a biased exponent `e ∈ 1..=QUANT_E_MAX`.
    s: [f32; 3],
    /// The number of children (lanes `0..count`).
    count: u32,
    /// As [`Node8::child`].
    child: [u32; 8],
}

/// The largest biased scale exponent: `255·2^(E−127)` must stay finite (`E − 127 ≤ 120`), so
/// that `q·s` is exact for every byte `q` (at most 8 significant bits, a normal power of two
/// as `s`, no overflow).
const QUANT_E_MAX: u8 = 247;

/// The scale `2^(e−127)` of a biased exponent `e ∈ 1..=QUANT_E_MAX` (a normal f32).
#[inline(always)]
fn quant_scale(e: u8) -> f32 {
    f32::from_bits(u32::from(e) << 23)
}

/// A decoded bound `p + q·s`, as the portable slab test computes it. With `s` a scale of
/// [`quant_scale`], `q·s` is exact (see [`QUANT_E_MAX`]), so this rounds once, exactly like
/// the fused `fma(q, s, p)` of the AVX2 kernel: both versions decode the same bits.
#[inline(always)]
fn decode(p: f32, q: u8, s: f32) -> f32 {
    p + f32::from(q) * s
}

impl QNode8 {
    /// Quantises `n`, or `None` when some axis's extent needs a scale beyond
    /// [`QUANT_E_MAX`] (coordinates near `f32::MAX`; the tree then keeps exact nodes).
    fn from_exact(n: &Node8) -> Option<Self> {
        let lane = |a: usize, side: usize, l: usize| n.b[a][side][l / 4][l % 4];
        let count = (0..8)
            .take_while(|&l| lane(0, 0, l) <= lane(0, 1, l))
            .count();
        let mut out = QNode8 {
            q: [[[0; 8]; 2]; 3],
            p: [0.0; 3],
            s: [1.0; 3],
            count: count as u32,
            child: n.child,
        };
        for a in 0..3 {
            let p = (0..count)
                .map(|l| lane(a, 0, l))
                .fold(f32::INFINITY, f32::min);
            let top = (0..count)
                .map(|l| lane(a, 1, l))
                .fold(f32::NEG_INFINITY, f32::max);
            if !(p.is_finite() && top.is_finite()) {
                return None;
            }
            // The least exponent whose largest byte reaches `top`: `decode(p, 255, e)` grows
            // with `e` (rounding is monotone), so bisect.
            if decode(p, 255, quant_scale(QUANT_E_MAX)) < top {
                return None;
            }
            let (mut lo, mut hi) = (1u8, QUANT_E_MAX);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if decode(p, 255, quant_scale(mid)) >= top {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            let e = quant_scale(lo);
            out.p[a] = p;
            out.s[a] = e;
            for l in 0..count {
                // Lower bound: the largest byte decoding at or below the exact one (`0`
                // decodes to `p` itself, the least lower bound); upper bound: the smallest
                // byte decoding at or above it (`255` reaches `top`). `decode` grows with
                // `q` (`q·s` exact and increasing, rounding monotone), so both bisect.
                let (x_lo, x_hi) = (lane(a, 0, l), lane(a, 1, l));
                let (mut a0, mut b0) = (0u8, 255u8);
                while a0 < b0 {
                    let mid = a0 + (b0 - a0).div_ceil(2);
                    if decode(p, mid, e) <= x_lo {
                        a0 = mid;
                    } else {
                        b0 = mid - 1;
                    }
                }
                let (mut a1, mut b1) = (0u8, 255u8);
                while a1 < b1 {
                    let mid = a1 + (b1 - a1) / 2;
                    if decode(p, mid, e) >= x_hi {
                        b1 = mid;
                    } else {
                        a1 = mid + 1;
                    }
                }
                out.q[a][0][l] = a0;
                out.q[a][1][l] = a1;
                debug_assert!(decode(p, a0, e) <= x_lo && decode(p, a1, e) >= x_hi);
            }
        }
        Some(out)
    }

    /// The decoded box of lane `l` (`None` for an empty lane).
    fn lane_box(&self, l: usize) -> Option<([f32; 3], [f32; 3])> {
        (l < self.count as usize).then(|| {
            (
                [0, 1, 2].map(|a| decode(self.p[a], self.q[a][0][l], self.s[a])),
                [0, 1, 2].map(|a| decode(self.p[a], self.q[a][1][l], self.s[a])),
            )
        })
    }
}

/// What the traversal needs of a node, whichever its box format.
trait WideNode {
    /// The children, [`Node8::child`].
    fn child(&self) -> &[u32; 8];
}

impl WideNode for Node8 {
    #[inline(always)]
    fn child(&self) -> &[u32; 8] {
        &self.child
    }
}

impl WideNode for QNode8 {
    #[inline(always)]
    fn child(&self) -> &[u32; 8] {
        &self.child
    }
}

impl Node8 {
    /// The box of lane `l` (`None` for an empty lane).
    fn lane_box(&self, l: usize) -> Option<([f32; 3], [f32; 3])> {
        let lo = [0, 1, 2].map(|a| self.b[a][0][l / 4][l % 4]);
        let hi = [0, 1, 2].map(|a| self.b[a][1][l / 4][l % 4]);
        (lo[0] <= hi[0]).then_some((lo, hi))
    }
}

/// The kernels one compiled traversal runs: the 8-wide slab test ([`TriangleBvh8::slab8`]),
/// the child ranking ([`TriangleBvh8::rank8`]) and the prefetch hint. They are parameters so
/// that one traversal source serves both instruction sets: the AVX2 versions are closures
/// built inside `#[target_feature]` functions, whose features they inherit.
struct Kernels<'a, N, S, R, P, T> {
    /// The tree's nodes, in the format `slab` reads.
    nodes: &'a [N],
    slab: S,
    rank: R,
    prefetch: P,
    /// The batched triangle test ([`intersect_triangle4`] or its AVX2 transcription).
    tri: T,
}

/// [`Kernels::slab`]: hit mask and entry distances of a node's children.
trait Slab<N>: Fn(&N, &Ray8, f32) -> (u32, [Vec4; 2]) {}
impl<N, F: Fn(&N, &Ray8, f32) -> (u32, [Vec4; 2])> Slab<N> for F {}

/// [`Kernels::rank`]: per lane, the number of nearer lanes.
trait Rank: Fn([f32; 8]) -> [u32; 8] {}
impl<F: Fn([f32; 8]) -> [u32; 8]> Rank for F {}

/// [`Kernels::tri`]: the watertight test of one leaf batch. A trait with an
/// `#[inline(always)]` method rather than a closure like the other kernels: a closure holding
/// the (large) AVX2 test was not inlined, and the call per leaf visit, with the caller's vector
/// registers spilled around it, cost more than the test saved.
trait Tri {
    /// The test of `b` against `tr` on `(0, t_max]`.
    fn test(&self, tr: &TriangleRay, b: &Triangle4, t_max: f32) -> Hit4;
}

/// [`intersect_triangle4`].
struct TriPortable;

impl Tri for TriPortable {
    #[inline(always)]
    fn test(&self, tr: &TriangleRay, b: &Triangle4, t_max: f32) -> Hit4 {
        intersect_triangle4(tr, b, t_max)
    }
}

/// [`intersect_triangle4_avx`]; only the AVX2 entry points (`with_avx2`, inside
/// `#[target_feature(enable = "avx2,fma")]` functions) make one.
#[cfg(target_arch = "x86_64")]
struct TriAvx2(());

#[cfg(target_arch = "x86_64")]
impl Tri for TriAvx2 {
    #[inline(always)]
    fn test(&self, tr: &TriangleRay, b: &Triangle4, t_max: f32) -> Hit4 {
        #[allow(unsafe_code)]
        // SAFETY: a `TriAvx2` exists only inside the AVX2 entry points, which run only under
        // an `Isa::Avx2Fma` (see `closest_isa`), and this method is inlined into them.
        unsafe {
            intersect_triangle4_avx(tr, b, t_max)
        }
    }
}

/// [`Kernels::prefetch`]: a cache hint for one line.
trait Prefetch: Fn(*const u8) {}
impl<F: Fn(*const u8)> Prefetch for F {}

/// The eight entry distances of [`Kernels::slab`] as one array: a lane picked by index is
/// then one load (indexing the two halves cost ~10 instructions per two-child visit).
#[inline(always)]
fn flat8(t: [Vec4; 2]) -> [f32; 8] {
    let (a, b) = (t[0].to_array(), t[1].to_array());
    [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
}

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
    /// `inv·(1 + FAR_WIDEN)`, for the far planes of the exact slab test.
    inv_far: [Vec4; 3],
    /// `−(o·inv) − s`, the near planes' addend of the fused slab test ([`FMA_SLACK_REL`]).
    c_near: [Vec4; 3],
    /// `s − o·inv`, the far planes' addend of the fused slab test ([`FMA_SLACK_REL`]).
    c_far: [Vec4; 3],
    /// Per axis, whether `d < 0` (then the near plane is the maximum): `Node8::b[a][neg]` is
    /// the near plane, `b[a][!neg]` the far one. A `bool` index needs no bounds check.
    neg: [bool; 3],
}

impl Ray8 {
    /// A placeholder for walks that hold no ray yet (never traced).
    const IDLE: Self = Self {
        o: [Vec4::ZERO; 3],
        inv: [Vec4::ONE; 3],
        inv_far: [Vec4::ONE; 3],
        c_near: [Vec4::ZERO; 3],
        c_far: [Vec4::ZERO; 3],
        neg: [false; 3],
    };

    /// `None` when some `1/d` (or its widened `inv_far`) is infinite (use the binary
    /// traversal then).
    #[inline]
    pub fn new(origin: Vec3, direction: Vec3) -> Option<Self> {
        // One four-lane division (the last lane repeats z), not a scalar one and a pair.
        let inv = Vec4::ONE / Vec4::new(direction.x, direction.y, direction.z, direction.z);
        // The widened reciprocal must be finite too (it overflows only for direction
        // components within a factor 1 + 2γ₄ of 1/f32::MAX).
        let inv_far = inv * (1.0 + FAR_WIDEN);
        // The fused slab test's addends ([`FMA_SLACK_REL`]): `o·inv` and its slack, per axis.
        let o4 = Vec4::new(origin.x, origin.y, origin.z, origin.z);
        let p = o4 * inv;
        let slack = (p.abs() * FMA_SLACK_REL).max(Vec4::splat(FMA_SLACK_ABS));
        let c_near = -(p + slack);
        let c_far = slack - p;
        if !(inv_far.is_finite() && c_near.is_finite() && c_far.is_finite()) {
            return None;
        }
        Some(Self {
            o: [origin.x, origin.y, origin.z].map(Vec4::splat),
            inv: [inv.x, inv.y, inv.z].map(Vec4::splat),
            inv_far: [inv_far.x, inv_far.y, inv_far.z].map(Vec4::splat),
            c_near: [c_near.x, c_near.y, c_near.z].map(Vec4::splat),
            c_far: [c_far.x, c_far.y, c_far.z].map(Vec4::splat),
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

/// Rays the slice API traces at once on large trees ([`TriangleBvh8::closest_many`]).
const INTERLEAVE: usize = 8;

/// What the closest-hit slice API ([`TriangleBvh8::closest_many`]) writes per ray.
pub(crate) trait ClosestOut: Copy {
    /// The answer for a ray this tree traced: a hit, or a miss as [`NO_HIT`].
    fn traced(c: Closest) -> Self;
    /// A ray this tree does not trace (some `1/d` infinite): the caller traces it otherwise.
    const UNTRACED: Self;
}

impl ClosestOut for Option<Closest> {
    #[inline(always)]
    fn traced(c: Closest) -> Self {
        Some(c)
    }
    const UNTRACED: Self = None;
}

/// One ray's closest-hit traversal in progress, so that the slice API can advance several
/// rays in turn ([`TriangleBvh8::closest_step`]).
#[derive(Clone, Copy)]
struct ClosestWalk {
    tr: TriangleRay,
    r: Ray8,
    t_max: f32,
    reach: f32,
    best: Closest,
    cur: u32,
    sp: usize,
    stack: [(u32, f32); STACK],
}

/// [`ClosestWalk`] for occlusion rays ([`TriangleBvh8::occluded_step`]).
#[derive(Clone, Copy)]
struct AnyWalk {
    tr: TriangleRay,
    r: Ray8,
    t_max: f32,
    reach: f32,
    cur: u32,
    sp: usize,
    stack: [u32; STACK],
}

/// The closest hit of a finished walk, none when `best` was never set.
const NO_HIT: Closest = Closest {
    prim: u32::MAX,
    t: f32::INFINITY,
    b: [0.0; 3],
};

/// An 8-wide BVH over triangles with their vertices in leaf batches.
#[derive(Debug, Clone, Default)]
pub struct TriangleBvh8 {
    /// The nodes with exact boxes, empty when the tree is quantised.
    nodes: Vec<Node8>,
    /// The same nodes quantised ([`QNode8`], same indices), empty when the tree is exact.
    qnodes: Vec<QNode8>,
    batches: Vec<Triangle4>,
    /// When the whole tree is a single leaf: its batch.
    root_leaf: Option<u32>,
    /// Whether traversal prefetches pushed children: only for trees larger than
    /// [`PREFETCH_ABOVE`], where it pays (cache-resident trees only pay its instructions).
    prefetch: bool,
    /// Whether the slice API interleaves rays ([`Self::closest_many_interleaved`]): on the
    /// same trees as `prefetch`.
    interleave: bool,
    depth: usize,
}

/// How [`TriangleBvh8`] stores its child boxes. The hits are the same bits in both formats.
///
/// Exact is the default: quantised nodes halve the node cache lines and cut the simulated
/// misses of the 940k-triangle mesh's random rays by a third, but add ~110 instructions per
/// ray for the decode, and on this machine (4 MiB L2, 480 MiB L3) the 940k mesh's random
/// rays ran as fast (+2–3%, within the noise) and its camera rays 10–13% slower
/// (`reference/README.md`). A machine with a smaller last-level cache, or a larger scene,
/// may decide otherwise: `MeshGeometry::with_format` and `raybench --quantised` measure it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NodeFormat {
    /// f32 child boxes (224-byte nodes).
    #[default]
    Exact,
    /// Byte child boxes on a per-node power-of-two grid, rounded outwards (128-byte nodes);
    /// exact nodes when some node cannot be quantised (coordinates near `f32::MAX`).
    Quantised,
}

/// A prefetch hint for the line at `p` (`prefetcht0`: a hint, it never faults or reads).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn prefetch_line(p: *const u8) {
    use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
    _mm_prefetch::<_MM_HINT_T0>(p.cast());
}

/// Evaluates `$body` with `$k` the baseline [`Kernels`] over the tree's exact or quantised
/// nodes, as `$quantised` says (a constant in the compiled entry points, so that each holds
/// one format's code: both in one function cost the exact format ~8 instructions per ray) (without the prefetch hint, which only the large
/// trees of the compiled version were measured to gain from).
macro_rules! with_portable {
    ($quantised:expr, $self:ident, |$k:ident| $body:expr) => {
        if !$quantised {
            let $k = &Kernels {
                nodes: &$self.nodes[..],
                slab: TriangleBvh8::slab8,
                rank: TriangleBvh8::rank8,
                prefetch: |_: *const u8| {},
                tri: TriPortable,
            };
            $body
        } else {
            let $k = &Kernels {
                nodes: &$self.qnodes[..],
                slab: TriangleBvh8::slab8q,
                rank: TriangleBvh8::rank8,
                prefetch: |_: *const u8| {},
                tri: TriPortable,
            };
            $body
        }
    };
}

/// [`with_portable`] with the AVX2 kernels: only inside `#[target_feature(enable =
/// "avx2,fma")]` functions, whose features the closures inherit.
#[cfg(target_arch = "x86_64")]
macro_rules! with_avx2 {
    ($quantised:expr, $self:ident, |$k:ident| $body:expr) => {
        if !$quantised {
            let $k = &Kernels {
                nodes: &$self.nodes[..],
                slab: |n: &Node8, r: &Ray8, t: f32| TriangleBvh8::slab8_avx(n, r, t),
                rank: |t: [f32; 8]| TriangleBvh8::rank8_avx(t),
                prefetch: |p: *const u8| prefetch_line(p),
                tri: TriAvx2(()),
            };
            $body
        } else {
            let $k = &Kernels {
                nodes: &$self.qnodes[..],
                slab: |n: &QNode8, r: &Ray8, t: f32| TriangleBvh8::slab8q_avx(n, r, t),
                rank: |t: [f32; 8]| TriangleBvh8::rank8_avx(t),
                prefetch: |p: *const u8| prefetch_line(p),
                tri: TriAvx2(()),
            };
            $body
        }
    };
}

impl TriangleBvh8 {
    /// Collapses `b` (whose leaf slots index `tris`, `tris[slot] = (triangle index, vertices)`)
    /// into the 8-wide tree of least SAH cost that keeps `b`'s subtrees: the dynamic programme
    /// of Ylitie, Karras & Laine (HPG 2017, "Efficient incoherent ray traversal on GPUs through
    /// compressed wide BVHs") with our two kinds of children, an 8-wide node and a leaf batch of
    /// at most four triangles, priced `COST_NODE` (1) and `COST_LEAF` (1.5) per unit of area.
    pub fn build(b: &Bvh, tris: &[(u32, [[f32; 3]; 3])]) -> Self {
        Self::build_with_format(b, tris, NodeFormat::Exact)
    }

    /// [`Self::build`] with the child boxes stored as `format` says.
    pub fn build_with_format(b: &Bvh, tris: &[(u32, [[f32; 3]; 3])], format: NodeFormat) -> Self {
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
        let quantise = format == NodeFormat::Quantised;
        if quantise
            && let Some(q) = out
                .nodes
                .iter()
                .map(QNode8::from_exact)
                .collect::<Option<Vec<_>>>()
        {
            out.qnodes = q;
            out.nodes = Vec::new();
        }
        let bytes = out.nodes.len() * size_of::<Node8>()
            + out.qnodes.len() * size_of::<QNode8>()
            + out.batches.len() * size_of::<Triangle4>();
        out.prefetch = bytes > PREFETCH_ABOVE;
        out.interleave = out.prefetch;
        out
    }

    /// How the child boxes are stored: [`NodeFormat::Exact`] or [`NodeFormat::Quantised`].
    pub fn format(&self) -> NodeFormat {
        if self.qnodes.is_empty() {
            NodeFormat::Exact
        } else {
            NodeFormat::Quantised
        }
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
        let count = self.nodes.len().max(self.qnodes.len());
        let lane_box = |i: usize, lane: usize| match self.qnodes.get(i) {
            Some(q) => q.lane_box(lane),
            None => self.nodes[i].lane_box(lane),
        };
        let child = |i: usize| match self.qnodes.get(i) {
            Some(q) => q.child,
            None => self.nodes[i].child,
        };
        let mut total = 0.0;
        for n in 0..count {
            for lane in 0..8 {
                if let Some((lo, hi)) = lane_box(n, lane) {
                    let cost = if child(n)[lane] & LEAF_BIT != 0 {
                        COST_LEAF
                    } else {
                        COST_NODE
                    };
                    total += f64::from(cost) * area(lo, hi);
                }
            }
        }
        if count == 0 {
            return 0.0;
        }
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for (l, h) in (0..8).filter_map(|lane| lane_box(0, lane)) {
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
        (self.nodes.len().max(self.qnodes.len()), self.batches.len())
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
        let far_init = Vec4::splat(reach * (1.0 + FAR_WIDEN));
        for (g, entry) in entries.iter_mut().enumerate() {
            let plane = |a: usize, near: bool| {
                let side = usize::from(r.neg[a] == near);
                let inv = if near { r.inv[a] } else { r.inv_far[a] };
                (n.b[a][side][g] - r.o[a]) * inv
            };
            // Pairwise reductions (depth 2, not a chain of 3), and the widening in the far
            // planes' reciprocal ([`FAR_WIDEN`]), not a multiply after the `min`: a node visit
            // is one link of the ray's chain of dependent loads, so its latency is the ray's.
            let tn = plane(0, true)
                .max(plane(1, true))
                .max(plane(2, true).max(Vec4::ZERO));
            let exit = plane(0, false)
                .min(plane(1, false))
                .min(plane(2, false).min(far_init));
            let hit = tn.cmple(exit);
            mask |= hit.bitmask() << (4 * g);
            *entry = Vec4::select(hit, tn, Vec4::NAN);
        }
        (mask, entries)
    }

    /// [`Self::slab8`] with one AVX register per eight lanes, in Embree's form: each plane one
    /// `fma(b, inv, c)` with the per-ray addends of [`Ray8`] (conservative by the argument of
    /// [`FMA_SLACK_REL`]), the reductions and the comparison on the floats' bits. Not the same
    /// bits as [`Self::slab8`] (its entries may differ by a few ulps and it may report a lane
    /// the portable test misses, or the reverse, near a box's boundary): both are conservative,
    /// which is all the hits depend on (the module doc), and the tests check both against the
    /// exact interval and the traversals against brute force. The loads go through glam's
    /// `Vec4` halves, which the compiler fuses into one 256-bit load (no pointer, no `unsafe`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn slab8_avx(n: &Node8, r: &Ray8, reach: f32) -> (u32, [Vec4; 2]) {
        use std::arch::x86_64::{
            __m256i, _mm256_add_epi32, _mm256_blendv_ps, _mm256_castps_si256,
            _mm256_castps256_ps128, _mm256_castsi256_ps, _mm256_cmpgt_epi32, _mm256_extractf128_ps,
            _mm256_fmadd_ps, _mm256_max_epi32, _mm256_min_epi32, _mm256_movemask_ps,
            _mm256_set_m128, _mm256_set1_epi32, _mm256_set1_ps, _mm256_setzero_si256,
        };
        let wide = |v: [Vec4; 2]| _mm256_set_m128(v[1].into(), v[0].into());
        let splat = |v: Vec4| _mm256_set_m128(v.into(), v.into());
        // One fused operation per plane ([`FMA_SLACK_REL`]), its result as integer bits.
        let plane = |a: usize, near: bool| -> __m256i {
            let side = usize::from(r.neg[a] == near);
            let c = if near { r.c_near[a] } else { r.c_far[a] };
            _mm256_castps_si256(_mm256_fmadd_ps(
                wide(n.b[a][side]),
                splat(r.inv[a]),
                splat(c),
            ))
        };
        // The reductions and the comparison on the floats' bits as `i32` (Embree's AVX2
        // form: `vpmaxsd`/`vpminsd`/`vpcmpgtd` take 1 cycle, `vmaxps`/`vminps`/`vcmpps` 4).
        // The near side includes `+0`, so its maximum is a non-negative float, ordered as its
        // bits; the far side's minimum is the float minimum when every far `t` is `≥ +0`, and
        // negative (as bits and as a float) otherwise, which misses either way. No NaN arises:
        // `inv` and `c` are finite, the boxes finite or inverted-infinite.
        let tn = _mm256_max_epi32(
            _mm256_max_epi32(plane(0, true), plane(1, true)),
            _mm256_max_epi32(plane(2, true), _mm256_setzero_si256()),
        );
        // `entry ≤ exit + FMA_EXIT_ULPS` as `exit + FMA_EXIT_ULPS + 1 > entry`: the mask comes
        // out of `vmovmskps` as the hit lanes, with no inversion on the chain. (The add cannot
        // wrap: a far `t` is finite, `±∞` or a negative float, never a negative NaN.)
        let exit = _mm256_add_epi32(
            _mm256_min_epi32(
                _mm256_min_epi32(plane(0, false), plane(1, false)),
                _mm256_min_epi32(plane(2, false), _mm256_set1_epi32(reach.to_bits() as i32)),
            ),
            _mm256_set1_epi32(FMA_EXIT_ULPS + 1),
        );
        let hit = _mm256_castsi256_ps(_mm256_cmpgt_epi32(exit, tn));
        let mask = _mm256_movemask_ps(hit) as u32;
        let tn = _mm256_blendv_ps(_mm256_set1_ps(f32::NAN), _mm256_castsi256_ps(tn), hit);
        let lo = Vec4::from(_mm256_castps256_ps128(tn));
        let hi = Vec4::from(_mm256_extractf128_ps::<1>(tn));
        (mask, [lo, hi])
    }

    /// [`Self::slab8`] on a quantised node: each bound decoded as `p + q·s` ([`decode`]), then
    /// the same conservative slab arithmetic; lanes at or beyond `count` are missed (NaN entry).
    #[inline(always)]
    fn slab8q(n: &QNode8, r: &Ray8, reach: f32) -> (u32, [Vec4; 2]) {
        let mut mask = 0u32;
        let mut entries = [Vec4::ZERO; 2];
        let far_init = Vec4::splat(reach);
        let count = Vec4::splat(n.count as f32);
        for (g, entry) in entries.iter_mut().enumerate() {
            let mut tn = Vec4::ZERO;
            let mut tf = far_init;
            for a in 0..3 {
                let neg = r.neg[a];
                let (p, s) = (Vec4::splat(n.p[a]), Vec4::splat(n.s[a]));
                let bytes = |side: bool| {
                    let q = &n.q[a][usize::from(side)];
                    let q = [q[4 * g], q[4 * g + 1], q[4 * g + 2], q[4 * g + 3]];
                    Vec4::from_array(q.map(f32::from))
                };
                let (near, far) = (p + bytes(neg) * s, p + bytes(!neg) * s);
                tn = tn.max((near - r.o[a]) * r.inv[a]);
                tf = tf.min((far - r.o[a]) * r.inv[a]);
            }
            let exit = tf.max(tf * (1.0 + EXIT_WIDEN));
            let lane = Vec4::new(0.0, 1.0, 2.0, 3.0) + Vec4::splat(4.0 * g as f32);
            let hit = tn.cmple(exit) & lane.cmplt(count);
            mask |= hit.bitmask() << (4 * g);
            *entry = Vec4::select(hit, tn, Vec4::NAN);
        }
        (mask, entries)
    }

    /// [`Self::slab8q`] with one AVX register per eight lanes. The decode is one
    /// `fma(q, s, p)`: `q·s` is exact ([`QUANT_E_MAX`]), so the fused operation rounds the
    /// same sum once, as the portable `p + q·s` does; the rest is [`Self::slab8_avx`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn slab8q_avx(n: &QNode8, r: &Ray8, reach: f32) -> (u32, [Vec4; 2]) {
        use std::arch::x86_64::{
            _CMP_LE_OQ, _mm_set_epi64x, _mm256_and_ps, _mm256_blendv_ps, _mm256_castps256_ps128,
            _mm256_castsi256_ps, _mm256_cmp_ps, _mm256_cmpgt_epi32, _mm256_cvtepi32_ps,
            _mm256_cvtepu8_epi32, _mm256_extractf128_ps, _mm256_fmadd_ps, _mm256_max_ps,
            _mm256_min_ps, _mm256_movemask_ps, _mm256_mul_ps, _mm256_set_m128, _mm256_set1_epi32,
            _mm256_set1_ps, _mm256_setr_epi32, _mm256_sub_ps,
        };
        let splat = |v: Vec4| _mm256_set_m128(v.into(), v.into());
        let bytes = |q: [u8; 8]| {
            _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_set_epi64x(
                0,
                i64::from_le_bytes(q),
            )))
        };
        let mut tn = _mm256_set1_ps(0.0);
        let mut tf = _mm256_set1_ps(reach);
        for a in 0..3 {
            let neg = r.neg[a];
            let (p, s) = (_mm256_set1_ps(n.p[a]), _mm256_set1_ps(n.s[a]));
            let near = _mm256_fmadd_ps(bytes(n.q[a][usize::from(neg)]), s, p);
            let far = _mm256_fmadd_ps(bytes(n.q[a][usize::from(!neg)]), s, p);
            let (o, inv) = (splat(r.o[a]), splat(r.inv[a]));
            tn = _mm256_max_ps(tn, _mm256_mul_ps(_mm256_sub_ps(near, o), inv));
            tf = _mm256_min_ps(tf, _mm256_mul_ps(_mm256_sub_ps(far, o), inv));
        }
        let exit = _mm256_max_ps(tf, _mm256_mul_ps(tf, _mm256_set1_ps(1.0 + EXIT_WIDEN)));
        let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let valid =
            _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(n.count as i32), lane));
        let hit = _mm256_and_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(tn, exit), valid);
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
        self.closest_raw(isa, ray, t_max)
            .map(|c| (c.prim != u32::MAX).then_some(c))
    }

    /// [`Self::closest`] with a miss as [`NO_HIT`] (`prim == u32::MAX`) rather than `None`:
    /// the form the traversals return, so that the slice API needs no branch per ray to
    /// pass a result on (the hit-or-miss branch of the conversion mispredicted ~0.5 times
    /// per random ray).
    #[inline]
    pub(crate) fn closest_raw(&self, isa: Isa, ray: &Ray, t_max: f32) -> Option<Closest> {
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
    ) -> Option<Closest> {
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
    //
    // The format is chosen inside these out-of-line functions, each format's traversal out
    // of line again: choosing it at the call site doubled the calls inlined into
    // `LocalKey::with`, which then was not inlined (callgrind: +38 instructions per
    // occlusion ray).
    #[inline(never)]
    fn closest_portable(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
    ) -> Option<Closest> {
        if self.qnodes.is_empty() {
            self.closest_portable_fmt::<false>(ray, t_max, stack)
        } else {
            self.closest_portable_fmt::<true>(ray, t_max, stack)
        }
    }

    #[inline(never)]
    fn occluded_portable(&self, ray: &Ray, t_max: f32, stack: &mut [u32; STACK]) -> Option<bool> {
        if self.qnodes.is_empty() {
            self.occluded_portable_fmt::<false>(ray, t_max, stack)
        } else {
            self.occluded_portable_fmt::<true>(ray, t_max, stack)
        }
    }

    #[inline(never)]
    fn closest_portable_fmt<const Q: bool>(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
    ) -> Option<Closest> {
        with_portable!(Q, self, |k| self.closest_one(ray, t_max, stack, k))
    }

    #[inline(never)]
    fn occluded_portable_fmt<const Q: bool>(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [u32; STACK],
    ) -> Option<bool> {
        with_portable!(Q, self, |k| self.occluded_one(ray, t_max, stack, k))
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn closest_avx2(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
    ) -> Option<Closest> {
        if self.qnodes.is_empty() {
            self.closest_avx2_fmt::<false>(ray, t_max, stack)
        } else {
            self.closest_avx2_fmt::<true>(ray, t_max, stack)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn occluded_avx2(&self, ray: &Ray, t_max: f32, stack: &mut [u32; STACK]) -> Option<bool> {
        if self.qnodes.is_empty() {
            self.occluded_avx2_fmt::<false>(ray, t_max, stack)
        } else {
            self.occluded_avx2_fmt::<true>(ray, t_max, stack)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline(never)]
    fn closest_avx2_fmt<const Q: bool>(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
    ) -> Option<Closest> {
        // (A closure inherits its function's target features, so it may call `slab8_avx`.)
        with_avx2!(Q, self, |k| self.closest_one(ray, t_max, stack, k))
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline(never)]
    fn occluded_avx2_fmt<const Q: bool>(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [u32; STACK],
    ) -> Option<bool> {
        with_avx2!(Q, self, |k| self.occluded_one(ray, t_max, stack, k))
    }

    #[inline(always)]
    fn closest_one<N: WideNode>(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) -> Option<Closest> {
        let r8 = Ray8::new(ray.origin, ray.direction)?;
        let tr = TriangleRay::new(ray);
        Some(self.closest_impl(&tr, &r8, t_max, stack, k))
    }

    #[inline(always)]
    fn occluded_one<N: WideNode>(
        &self,
        ray: &Ray,
        t_max: f32,
        stack: &mut [u32; STACK],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) -> Option<bool> {
        let r8 = Ray8::new(ray.origin, ray.direction)?;
        let tr = TriangleRay::new(ray);
        Some(self.occluded_impl(&tr, &r8, t_max, stack, k))
    }

    /// [`Self::closest`] over many rays in one call: `out[i]` is [`ClosestOut::UNTRACED`] when
    /// ray `i` is not this tree's to trace (some `1/d` infinite: the caller uses the binary
    /// traversal; the count of such rays is returned), `traced(NO_HIT)` for an invalid ray or a
    /// miss (see [`Self::closest_raw`]), else `traced(hit)`, bit-identical to
    /// [`Self::closest`]. The output type is the caller's, so that the mesh writes its own
    /// results in place (through an intermediate buffer of `Option<Closest>` and a conversion
    /// loop, the slice API ran ~6% behind the per-ray one on the bunny's random rays). One
    /// dispatch, one stack and one setup for the whole slice: on the bunny's camera rays that is ~100 of ~600 instructions per
    /// ray (callgrind). (Calling the out-of-line per-ray traversal per ray instead measured
    /// the same on random rays and 7% slower on camera rays.)
    pub(crate) fn closest_many<O: ClosestOut>(
        &self,
        isa: Isa,
        rays: &[Ray],
        t_max: f32,
        out: &mut [O],
    ) -> usize {
        let mut stack = [(0u32, 0.0f32); STACK];
        let interleave = self.interleave_for(rays);
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma(_) => {
                #[allow(unsafe_code)]
                // SAFETY: `closest_many_avx2` only needs AVX2 and FMA; holding an
                // `Isa::Avx2Fma` proves `Isa::detect` checked both (see `closest_isa`).
                unsafe {
                    match (self.qnodes.is_empty(), interleave) {
                        (true, false) => {
                            self.closest_many_avx2::<false, false, _>(rays, t_max, out, &mut stack)
                        }
                        (true, true) => {
                            self.closest_many_avx2::<false, true, _>(rays, t_max, out, &mut stack)
                        }
                        (false, false) => {
                            self.closest_many_avx2::<true, false, _>(rays, t_max, out, &mut stack)
                        }
                        (false, true) => {
                            self.closest_many_avx2::<true, true, _>(rays, t_max, out, &mut stack)
                        }
                    }
                }
            }
            _ if interleave => with_portable!(!self.qnodes.is_empty(), self, |k| self
                .closest_many_interleaved(rays, t_max, out, k)),
            _ => with_portable!(!self.qnodes.is_empty(), self, |k| self
                .closest_many_impl(rays, t_max, out, &mut stack, k)),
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
        let interleave = self.interleave_for(rays);
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma(_) => {
                #[allow(unsafe_code)]
                // SAFETY: `occluded_many_avx2` only needs AVX2 and FMA; holding an
                // `Isa::Avx2Fma` proves `Isa::detect` checked both (see `closest_isa`).
                unsafe {
                    match (self.qnodes.is_empty(), interleave) {
                        (true, false) => {
                            self.occluded_many_avx2::<false, false>(rays, t_max, out, &mut stack)
                        }
                        (true, true) => {
                            self.occluded_many_avx2::<false, true>(rays, t_max, out, &mut stack)
                        }
                        (false, false) => {
                            self.occluded_many_avx2::<true, false>(rays, t_max, out, &mut stack)
                        }
                        (false, true) => {
                            self.occluded_many_avx2::<true, true>(rays, t_max, out, &mut stack)
                        }
                    }
                }
            }
            _ if interleave => with_portable!(!self.qnodes.is_empty(), self, |k| self
                .occluded_many_interleaved(rays, t_max, out, k)),
            _ => with_portable!(!self.qnodes.is_empty(), self, |k| self
                .occluded_many_impl(rays, t_max, out, &mut stack, k)),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn closest_many_avx2<const Q: bool, const I: bool, O: ClosestOut>(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [O],
        stack: &mut [(u32, f32); STACK],
    ) -> usize {
        with_avx2!(Q, self, |k| if I {
            self.closest_many_interleaved(rays, t_max, out, k)
        } else {
            self.closest_many_impl(rays, t_max, out, stack, k)
        })
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn occluded_many_avx2<const Q: bool, const I: bool>(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<bool>],
        stack: &mut [u32; STACK],
    ) {
        with_avx2!(Q, self, |k| if I {
            self.occluded_many_interleaved(rays, t_max, out, k)
        } else {
            self.occluded_many_impl(rays, t_max, out, stack, k)
        })
    }

    /// Whether the slice API interleaves `rays`: on large trees, unless the rays share one
    /// origin (camera rays, rays from a point light; judged from the first, middle and last
    /// ray, a heuristic only: both paths give the same bits). Such a bundle is coherent, so
    /// consecutive rays find their nodes in the cache and interleaving only adds its
    /// bookkeeping: on the 940k-triangle mesh's camera rays it cost 7% (closest hit; ±0 for
    /// occlusion), where it gains 80% (closest) and 35% (occlusion) on random rays.
    #[inline(always)]
    fn interleave_for(&self, rays: &[Ray]) -> bool {
        self.interleave
            && self.root_leaf.is_none()
            && !(self.nodes.is_empty() && self.qnodes.is_empty())
            && match (rays.first(), rays.get(rays.len() / 2), rays.last()) {
                // Sampled, not scanned: the scan cost the camera rays ~5 instructions each.
                (Some(a), Some(b), Some(c)) => a.origin != b.origin || a.origin != c.origin,
                _ => false,
            }
    }

    /// [`Self::closest_many_impl`] advancing [`INTERLEAVE`] rays in turn, one node or leaf
    /// per step, each step ending with a prefetch of the walk's next node: on a tree far
    /// larger than the caches a ray waits on one dependent load per level, and the other
    /// rays' steps fill that wait. Each ray's walk is exactly the one `closest_loop` makes, so
    /// the results are the same bits.
    #[inline(always)]
    fn closest_many_interleaved<N: WideNode, O: ClosestOut>(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [O],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) -> usize {
        let idle = ClosestWalk {
            tr: TriangleRay::new(&Ray::new(Vec3::ZERO, Vec3::X)),
            r: Ray8::IDLE,
            t_max,
            reach: t_max,
            best: NO_HIT,
            cur: 0,
            sp: 0,
            stack: [(0, 0.0); STACK],
        };
        let mut walks = [idle; INTERLEAVE];
        let mut lane_ray = [usize::MAX; INTERLEAVE];
        let (mut next, mut untraced) = (0usize, 0usize);
        loop {
            let mut active = false;
            for (w, lane) in walks.iter_mut().zip(lane_ray.iter_mut()) {
                while *lane == usize::MAX && next < rays.len() {
                    let (i, ray) = (next, &rays[next]);
                    next += 1;
                    if !ray.is_valid() {
                        out[i] = O::traced(NO_HIT);
                    } else if let Some(r8) = Ray8::new(ray.origin, ray.direction) {
                        w.tr = TriangleRay::new(ray);
                        w.r = r8;
                        w.t_max = t_max;
                        w.reach = t_max + t_max * TIE_SLACK;
                        w.best = NO_HIT;
                        w.cur = 0;
                        w.sp = 0;
                        *lane = i;
                    } else {
                        out[i] = O::UNTRACED;
                        untraced += 1;
                    }
                }
                if *lane == usize::MAX {
                    continue;
                }
                active = true;
                if !self.closest_step(w, k) {
                    out[*lane] = O::traced(w.best);
                    *lane = usize::MAX;
                }
            }
            if !active {
                return untraced;
            }
        }
    }

    /// One step of `closest_loop` on `w`: visits `w.cur` and moves it to the next child to
    /// visit (prefetched), or returns false when the stack is exhausted.
    #[inline(always)]
    fn closest_step<N: WideNode>(
        &self,
        w: &mut ClosestWalk,
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) -> bool {
        if w.cur & LEAF_BIT != 0 {
            self.leaf_closest(w.cur & !LEAF_BIT, &w.tr, &mut w.t_max, &mut w.best, &k.tri);
            w.reach = w.t_max + w.t_max * TIE_SLACK;
        } else {
            let n = &k.nodes[w.cur as usize];
            let child = n.child();
            let (mask, tn) = (k.slab)(n, &w.r, w.reach);
            let t8 = flat8(tn);
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                if mask & (mask - 1) == 0 {
                    w.cur = child[first];
                    self.prefetch_child(k.nodes, w.cur, &k.prefetch);
                    return true;
                }
                let rest = mask & (mask - 1);
                if rest & (rest - 1) == 0 {
                    let second = rest.trailing_zeros() as usize;
                    let (ta, tb) = (t8[first & 7], t8[second & 7]);
                    let (near, far, t_far) = if tb < ta {
                        (second, first, ta)
                    } else {
                        (first, second, tb)
                    };
                    w.stack[w.sp] = (child[far], t_far);
                    w.sp += 1;
                    self.prefetch_child(k.nodes, child[far], &k.prefetch);
                    w.cur = child[near];
                    self.prefetch_child(k.nodes, w.cur, &k.prefetch);
                    return true;
                }
                // As in `closest_loop`.
                let nearer = (k.rank)(t8);
                let top = w.sp + mask.count_ones() as usize - 1;
                let mut m = mask;
                while m != 0 {
                    let i = m.trailing_zeros() as usize & 7;
                    m &= m - 1;
                    let c = child[i];
                    w.stack[top - nearer[i] as usize] = (c, t8[i]);
                    self.prefetch_child(k.nodes, c, &k.prefetch);
                }
                w.sp = top + 1;
            }
        }
        loop {
            if w.sp == 0 {
                return false;
            }
            w.sp -= 1;
            let (c, t) = w.stack[w.sp];
            if t <= w.reach {
                w.cur = c;
                return true;
            }
        }
    }

    /// [`Self::closest_many_interleaved`] for occlusion rays.
    #[inline(always)]
    fn occluded_many_interleaved<N: WideNode>(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<bool>],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) {
        let idle = AnyWalk {
            tr: TriangleRay::new(&Ray::new(Vec3::ZERO, Vec3::X)),
            r: Ray8::IDLE,
            t_max,
            reach: t_max,
            cur: 0,
            sp: 0,
            stack: [0; STACK],
        };
        let mut walks = [idle; INTERLEAVE];
        let mut lane_ray = [usize::MAX; INTERLEAVE];
        let mut next = 0usize;
        loop {
            let mut active = false;
            for (w, lane) in walks.iter_mut().zip(lane_ray.iter_mut()) {
                while *lane == usize::MAX && next < rays.len() {
                    let (i, ray) = (next, &rays[next]);
                    next += 1;
                    if !ray.is_valid() {
                        out[i] = Some(false);
                    } else if let Some(r8) = Ray8::new(ray.origin, ray.direction) {
                        w.tr = TriangleRay::new(ray);
                        w.r = r8;
                        w.t_max = t_max;
                        w.reach = t_max + t_max * TIE_SLACK;
                        w.cur = 0;
                        w.sp = 0;
                        *lane = i;
                    } else {
                        out[i] = None;
                    }
                }
                if *lane == usize::MAX {
                    continue;
                }
                active = true;
                if let Some(hit) = self.occluded_step(w, k) {
                    out[*lane] = Some(hit);
                    *lane = usize::MAX;
                }
            }
            if !active {
                return;
            }
        }
    }

    /// One step of `occluded_loop` on `w` (one node and its leaves): `Some` with the answer
    /// when the walk ends, else `w.cur` is the next node (prefetched).
    #[inline(always)]
    fn occluded_step<N: WideNode>(
        &self,
        w: &mut AnyWalk,
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) -> Option<bool> {
        let n = &k.nodes[w.cur as usize];
        let child = n.child();
        let (mut m, _) = (k.slab)(n, &w.r, w.reach);
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let c = child[i];
            if c & LEAF_BIT != 0 {
                if k.tri
                    .test(&w.tr, &self.batches[(c & !LEAF_BIT) as usize], w.t_max)
                    .mask
                    != 0
                {
                    return Some(true);
                }
            } else {
                w.stack[w.sp] = c;
                w.sp += 1;
                self.prefetch_child(k.nodes, c, &k.prefetch);
            }
        }
        if w.sp == 0 {
            return Some(false);
        }
        w.sp -= 1;
        w.cur = w.stack[w.sp];
        None
    }

    #[inline(always)]
    fn closest_many_impl<N: WideNode, O: ClosestOut>(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [O],
        stack: &mut [(u32, f32); STACK],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) -> usize {
        let mut untraced = 0;
        for (ray, o) in rays.iter().zip(out.iter_mut()) {
            *o = if !ray.is_valid() {
                O::traced(NO_HIT)
            } else if let Some(c) = self.closest_one(ray, t_max, stack, k) {
                O::traced(c)
            } else {
                untraced += 1;
                O::UNTRACED
            };
        }
        untraced
    }

    #[inline(always)]
    fn occluded_many_impl<N: WideNode>(
        &self,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<bool>],
        stack: &mut [u32; STACK],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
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
    fn closest_fresh_stack(&self, ray: &Ray, t_max: f32) -> Option<Closest> {
        with_portable!(!self.qnodes.is_empty(), self, |k| self.closest_one(
            ray,
            t_max,
            &mut [(0, 0.0); STACK],
            k
        ))
    }

    #[cold]
    #[inline(never)]
    fn occluded_fresh_stack(&self, ray: &Ray, t_max: f32) -> Option<bool> {
        with_portable!(!self.qnodes.is_empty(), self, |k| self.occluded_one(
            ray,
            t_max,
            &mut [0; STACK],
            k
        ))
    }

    /// Asks for the cache lines of child `c` (a node or a leaf batch) ahead of its visit:
    /// children pushed on the stack are visited later, and on the 940k-triangle mesh a ray is
    /// bound by memory latency. Only addresses are formed (`wrapping_add`), nothing is read.
    #[inline(always)]
    fn prefetch_child<N>(&self, nodes: &[N], c: u32, prefetch: &impl Prefetch) {
        if !self.prefetch {
            return;
        }
        let (p, bytes) = if c & LEAF_BIT != 0 {
            let p = self.batches.as_ptr().wrapping_add((c & !LEAF_BIT) as usize);
            (p.cast::<u8>(), size_of::<Triangle4>())
        } else {
            let p = nodes.as_ptr().wrapping_add(c as usize);
            (p.cast::<u8>(), size_of::<N>())
        };
        for line in (0..bytes).step_by(64) {
            prefetch(p.wrapping_add(line));
        }
    }

    /// Tests one batch against the best hit so far.
    #[inline(always)]
    fn leaf_closest(
        &self,
        batch: u32,
        tr: &TriangleRay,
        t_max: &mut f32,
        best: &mut Closest,
        tri: &impl Tri,
    ) {
        let bt = &self.batches[batch as usize];
        let h: Hit4 = tri.test(tr, bt, *t_max);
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
    fn closest_impl<N: WideNode>(
        &self,
        tr: &TriangleRay,
        r: &Ray8,
        t_max: f32,
        stack: &mut [(u32, f32); STACK],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) -> Closest {
        let mut best = Closest {
            prim: u32::MAX,
            t: f32::INFINITY,
            b: [0.0; 3],
        };
        let mut t_max = t_max;
        if let Some(batch) = self.root_leaf {
            self.leaf_closest(batch, tr, &mut t_max, &mut best, &k.tri);
        } else if !k.nodes.is_empty() {
            self.closest_loop(tr, r, t_max, &mut best, stack, k);
        }
        best
    }

    #[inline(always)]
    fn closest_loop<N: WideNode>(
        &self,
        tr: &TriangleRay,
        r: &Ray8,
        mut t_max: f32,
        best: &mut Closest,
        stack: &mut [(u32, f32); STACK],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) {
        let mut sp = 0usize;
        let mut cur = 0u32;
        let mut reach = t_max + t_max * TIE_SLACK;
        loop {
            if cur & LEAF_BIT != 0 {
                self.leaf_closest(cur & !LEAF_BIT, tr, &mut t_max, best, &k.tri);
                reach = t_max + t_max * TIE_SLACK;
            } else {
                let n = &k.nodes[cur as usize];
                let child = n.child();
                let (mask, tn) = (k.slab)(n, r, reach);
                let t8 = flat8(tn);
                if mask != 0 {
                    let first = mask.trailing_zeros() as usize;
                    if mask & (mask - 1) == 0 {
                        // One child: no stack traffic.
                        cur = child[first];
                        continue;
                    }
                    let rest = mask & (mask - 1);
                    if rest & (rest - 1) == 0 {
                        // Two children (the common case): push the farther, visit the
                        // nearer at once.
                        let second = rest.trailing_zeros() as usize;
                        let (ta, tb) = (t8[first & 7], t8[second & 7]);
                        let (near, far, t_far) = if tb < ta {
                            (second, first, ta)
                        } else {
                            (first, second, tb)
                        };
                        stack[sp] = (child[far], t_far);
                        sp += 1;
                        self.prefetch_child(k.nodes, child[far], &k.prefetch);
                        cur = child[near];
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
                    let nearer = (k.rank)(t8);
                    let top = sp + mask.count_ones() as usize - 1;
                    let mut m = mask;
                    while m != 0 {
                        let i = m.trailing_zeros() as usize & 7;
                        m &= m - 1;
                        let c = child[i];
                        stack[top - nearer[i] as usize] = (c, t8[i]);
                        self.prefetch_child(k.nodes, c, &k.prefetch);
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
    fn occluded_impl<N: WideNode>(
        &self,
        tr: &TriangleRay,
        r: &Ray8,
        t_max: f32,
        stack: &mut [u32; STACK],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) -> bool {
        if let Some(batch) = self.root_leaf {
            return k.tri.test(tr, &self.batches[batch as usize], t_max).mask != 0;
        }
        !k.nodes.is_empty() && self.occluded_loop(tr, r, t_max, stack, k)
    }

    #[inline(always)]
    fn occluded_loop<N: WideNode>(
        &self,
        tr: &TriangleRay,
        r: &Ray8,
        t_max: f32,
        stack: &mut [u32; STACK],
        k: &Kernels<'_, N, impl Slab<N>, impl Rank, impl Prefetch, impl Tri>,
    ) -> bool {
        let hit = |batch: u32| k.tri.test(tr, &self.batches[batch as usize], t_max).mask != 0;
        let reach = t_max + t_max * TIE_SLACK;
        let mut sp = 0usize;
        let mut cur = 0u32;
        loop {
            let n = &k.nodes[cur as usize];
            let child = n.child();
            let (mut m, _) = (k.slab)(n, r, reach);
            // Leaves first (an early exit saves the subtrees), inner children pushed.
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                let c = child[i];
                if c & LEAF_BIT != 0 {
                    if hit(c & !LEAF_BIT) {
                        return true;
                    }
                } else {
                    stack[sp] = c;
                    sp += 1;
                    self.prefetch_child(k.nodes, c, &k.prefetch);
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

    /// [`TriangleBvh8::slab8`] compiled for `isa` (for the tests).
    fn slab8_isa(isa: Isa, n: &Node8, r: &Ray8, reach: f32) -> (u32, [Vec4; 2]) {
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2Fma(_) => {
                #[allow(unsafe_code)]
                // SAFETY: `slab8_avx` only needs AVX2; holding an `Isa::Avx2Fma` proves
                // `Isa::detect` checked it (see `closest_isa`).
                unsafe {
                    TriangleBvh8::slab8_avx(n, r, reach)
                }
            }
            _ => TriangleBvh8::slab8(n, r, reach),
        }
    }

    #[test]
    fn bvh8_slab_is_conservative_and_tight_in_both_versions() {
        // Boxes and rays on a dyadic grid (multiples of 1/8 in [-16, 16], and the same grid
        // moved to 2^17, where `o·inv` is ~10^4 times the `t` of the planes and the fused
        // test's cancellation is at its worst), so that `d = p − o` is exact and the exact ray
        // passes through the aim point `p` at t = 1. With `p` in a box's closed interior
        // (corners, edges, faces, flat boxes included), the exact interval holds t = 1, so a
        // conservative test must report the lane for reach 1, with an entry at most
        // `1 + 4u` (the portable test's `(1+u)³`, the fused one's `round(1 + u)`).
        // Tightness: a lane whose box, grown by `2⁻¹⁸·(|o| + |lo| + |hi|)` per axis, misses
        // the segment `[0, 1 + 2⁻¹⁸]` (f64, exact for these dyadic values up to the division's
        // rounding) must not be reported: the errors of both tests are a few `u` of these
        // magnitudes (the fused test's slack is `4u·|o·inv|`, i.e. `4u·|o|` in coordinates).
        let mut rng = crate::testing::SplitMix::new(99);
        let (mut checked, mut culled) = (0, 0);
        for round in 0..6000 {
            let shift = if round % 2 == 0 { 0.0 } else { 131072.0 };
            let grid = |rng: &mut crate::testing::SplitMix| {
                shift + ((rng.next_u64() % 257) as f32 - 128.0) / 8.0
            };
            let mut n = Node8 {
                b: [[[Vec4::INFINITY; 2], [Vec4::NEG_INFINITY; 2]]; 3],
                child: [0; 8],
            };
            let lanes = 1 + (rng.next_u64() % 8) as usize;
            let mut boxes = Vec::new();
            for lane in 0..lanes {
                let (mut lo, mut hi) = ([0.0f32; 3], [0.0f32; 3]);
                for a in 0..3 {
                    let (u, v) = (grid(&mut rng), grid(&mut rng));
                    // One box in three is flat on this axis.
                    let v = if rng.next_u64() % 3 == 0 { u } else { v };
                    (lo[a], hi[a]) = (u.min(v), u.max(v));
                    n.b[a][0][lane / 4][lane % 4] = lo[a];
                    n.b[a][1][lane / 4][lane % 4] = hi[a];
                }
                boxes.push((lo, hi));
            }
            let (lo, hi) = boxes[(rng.next_u64() % lanes as u64) as usize];
            // Aim at a corner, an edge or face point, or an inner grid point of that box.
            let p: [f32; 3] = std::array::from_fn(|a| match rng.next_u64() % 3 {
                0 => lo[a],
                1 => hi[a],
                _ => (lo[a] + hi[a]) * 0.5,
            });
            let o: [f32; 3] = std::array::from_fn(|_| grid(&mut rng));
            let d = Vec3::from(p) - Vec3::from(o);
            let Some(r) = Ray8::new(Vec3::from(o), d) else {
                continue;
            };
            for isa in [Isa::Portable, Isa::detect()] {
                let (mask, t) = slab8_isa(isa, &n, &r, 1.0);
                let t = flat8(t);
                for (lane, &(l, h)) in boxes.iter().enumerate() {
                    if (0..3).all(|a| l[a] <= p[a] && p[a] <= h[a]) {
                        assert!(mask >> lane & 1 == 1, "{isa:?} {l:?} {h:?} {o:?} {p:?}");
                        assert!(t[lane] <= 1.0 + 2.0 * f32::EPSILON, "{isa:?} {}", t[lane]);
                        checked += 1;
                    }
                    let (mut t0, mut t1) = (0.0f64, 1.0 + 1.0 / f64::from(1u32 << 18));
                    for a in 0..3 {
                        let g =
                            (f64::from(o[a].abs()) + f64::from(l[a].abs()) + f64::from(h[a].abs()))
                                / f64::from(1u32 << 18);
                        let (b0, b1) = (f64::from(l[a]) - g, f64::from(h[a]) + g);
                        let (oa, da) = (f64::from(o[a]), f64::from(d[a]));
                        let (ta, tb) = ((b0 - oa) / da, (b1 - oa) / da);
                        t0 = t0.max(ta.min(tb));
                        t1 = t1.min(ta.max(tb));
                    }
                    if t0 > t1 {
                        assert!(mask >> lane & 1 == 0, "{isa:?} {l:?} {h:?} {o:?} {p:?}");
                        culled += 1;
                    }
                }
                // Empty lanes are never entered, and missed lanes hold NaN.
                assert_eq!(mask >> lanes, 0);
                for (lane, &x) in t.iter().enumerate() {
                    assert_eq!(x.is_nan(), mask >> lane & 1 == 0, "{isa:?} {t:?}");
                }
            }
        }
        assert!(checked > 6000 && culled > 6000, "{checked} {culled}");
    }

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

    /// The exact and the quantised tree of one triangle list (same binary tree and collapse,
    /// so the same node indices), as `MeshGeometry` builds them.
    fn both_formats(tris: &[[[f32; 3]; 3]]) -> (TriangleBvh8, TriangleBvh8) {
        let bounds: Vec<(Vec3, Vec3)> = tris
            .iter()
            .map(|p| {
                let [a, b, c] = p.map(Vec3::from);
                (a.min(b).min(c), a.max(b).max(c))
            })
            .collect();
        let mut bin = Bvh::build(&bounds, BuildQuality::Fast);
        let slots: Vec<(u32, [[f32; 3]; 3])> = bin
            .primitives
            .iter()
            .map(|&k| (k, tris[k as usize]))
            .collect();
        bin.primitives = (0..slots.len() as u32).collect();
        let exact = TriangleBvh8::build_with_format(&bin, &slots, NodeFormat::Exact);
        let quant = TriangleBvh8::build_with_format(&bin, &slots, NodeFormat::Quantised);
        assert_eq!(
            (exact.format(), quant.format()),
            (NodeFormat::Exact, NodeFormat::Quantised)
        );
        (exact, quant)
    }

    /// The test scenes: the bunny, the bunny moved to 1e5, and soups of triangles spread over
    /// boxes from 1 to 1e3 around centres from 0 to 1e5, from ordinary ones down to a few
    /// ulps of their coordinates (0.005 at 1e5, whose ulp is 0.0078; 1e-6 at 1). The last
    /// two soups, of triangles of one or two ulps, mostly degenerate, are for the box test
    /// only: no ray can aim at them.
    fn quantise_scenes() -> Vec<Vec<[[f32; 3]; 3]>> {
        let bunny = crate::testing::bunny();
        let tri = |m: &crate::mesh::TriangleMesh, t: usize, off: Vec3| {
            m.triangle(t).map(|p| (p + off).to_array())
        };
        let n = bunny.indices.len();
        let mut scenes = vec![
            (0..n).map(|t| tri(&bunny, t, Vec3::ZERO)).collect(),
            (0..n).map(|t| tri(&bunny, t, Vec3::splat(1e5))).collect(),
        ];
        let mut rng = crate::testing::SplitMix::new(21);
        for (centre, spread, size) in [
            (0.0, 1.0, 1e-4),
            (1e5, 1.0, 0.5),
            (1e5, 1e3, 10.0),
            (-3e4, 10.0, 1.0),
            (0.0, 1.0, 1e-6),
            (1e5, 1.0, 1e-2),
        ] {
            let c0 = Vec3::new(centre, -0.5 * centre, 0.25 * centre);
            scenes.push(
                (0..1500)
                    .map(|_| {
                        let c = c0 + rng.vector(spread);
                        let s = rng.log_uniform(size * 1e-2, size);
                        [0, 1, 2].map(|_| (c + rng.vector(s)).to_array())
                    })
                    .collect(),
            );
        }
        scenes
    }

    #[test]
    fn bvh8_quantised_boxes_contain_exact_ones() {
        // Every decoded child box contains its exact box (the conservativeness the traversal
        // relies on), the children and their count are unchanged, and the bytes are the
        // tightest the grid allows (one step less on either side would cut the exact box), so
        // the test also fails on a quantiser that merely gives up precision.
        for tris in quantise_scenes() {
            let (exact, quant) = both_formats(&tris);
            assert_eq!(exact.nodes.len(), quant.qnodes.len());
            for (n, q) in exact.nodes.iter().zip(&quant.qnodes) {
                assert_eq!(n.child, q.child);
                for l in 0..8 {
                    let Some((lo, hi)) = n.lane_box(l) else {
                        assert!(l >= q.count as usize);
                        continue;
                    };
                    let (qlo, qhi) = q.lane_box(l).expect("a child lane");
                    for a in 0..3 {
                        assert!(qlo[a] <= lo[a] && qhi[a] >= hi[a], "{a} {l}");
                        let (b0, b1) = (q.q[a][0][l], q.q[a][1][l]);
                        assert!(b0 == 255 || decode(q.p[a], b0 + 1, q.s[a]) > lo[a]);
                        assert!(b1 == 0 || decode(q.p[a], b1 - 1, q.s[a]) < hi[a]);
                    }
                }
            }
        }
    }

    #[test]
    fn bvh8_quantised_traversal_equals_exact_bit_for_bit() {
        // Same closest hit (triangle, t and barycentrics, compared as bits) and the same
        // occlusion answer from both formats, both instruction sets and both APIs, on random
        // rays from around each scene and on a pinhole fan of camera rays at it.
        let bits = |h: Option<Option<Closest>>| {
            h.map(|h| h.map(|c| (c.prim, c.t.to_bits(), c.b.map(f32::to_bits))))
        };
        let mut rng = crate::testing::SplitMix::new(22);
        let scenes = quantise_scenes();
        for tris in &scenes[..scenes.len() - 2] {
            let (exact, quant) = both_formats(tris);
            let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
            for p in tris.iter().flatten() {
                lo = lo.min(Vec3::from(*p));
                hi = hi.max(Vec3::from(*p));
            }
            let (c, r) = (0.5 * (lo + hi), 0.5 * (hi - lo).length());
            let eye = c + Vec3::new(0.3, 0.2, 1.0).normalize() * (2.6 * r);
            let mut rays: Vec<Ray> = (0..1500)
                .map(|_| Ray::new(c + (hi - lo) * rng.vector(0.6), rng.unit_vector()))
                .collect();
            rays.extend((0..1600).map(|k| {
                let (u, v) = ((k % 40) as f32 / 39.0 - 0.5, (k / 40) as f32 / 39.0 - 0.5);
                Ray::new(eye, c + (hi - lo) * Vec3::new(u, v, 0.0) - eye)
            }));
            // And rays from the eye at triangle centroids, which hit even in the soups of
            // tiny triangles that the fan mostly misses.
            rays.extend(tris.iter().step_by(tris.len() / 800).map(|[a, b, d]| {
                let centroid = (Vec3::from(*a) + Vec3::from(*b) + Vec3::from(*d)) / 3.0;
                Ray::new(eye, centroid - eye)
            }));
            let mut hits = 0;
            for isa in [Isa::Portable, Isa::detect()] {
                let (mut me, mut mq) = (vec![None; rays.len()], vec![None; rays.len()]);
                exact.closest_many(isa, &rays, f32::INFINITY, &mut me);
                quant.closest_many(isa, &rays, f32::INFINITY, &mut mq);
                let (mut oe, mut oq) = (vec![None; rays.len()], vec![None; rays.len()]);
                exact.occluded_many(isa, &rays, f32::INFINITY, &mut oe);
                quant.occluded_many(isa, &rays, f32::INFINITY, &mut oq);
                for (i, ray) in rays.iter().enumerate() {
                    let e = bits(exact.closest(isa, ray, f32::INFINITY));
                    assert_eq!(e, bits(quant.closest(isa, ray, f32::INFINITY)), "{i}");
                    let raw = |h: Option<Closest>| h.map(|c| (c.prim != u32::MAX).then_some(c));
                    assert_eq!((e, e), (bits(raw(me[i])), bits(raw(mq[i]))), "{i}");
                    let o = exact.occluded(isa, ray, f32::INFINITY);
                    assert_eq!(o, quant.occluded(isa, ray, f32::INFINITY), "{i}");
                    assert_eq!((o, o), (oe[i], oq[i]), "{i}");
                    hits += usize::from(matches!(e, Some(Some(_))));
                }
            }
            // Not vacuous: measured 1898 to 6060 hit answers per scene (two instruction sets,
            // 3900–4600 rays, of which 800 at centroids); at least 1000 required.
            assert!(hits > 1000, "{hits}");
        }
    }

    #[test]
    fn bvh8_interleaved_slice_api_equals_per_ray() {
        // The slice API's interleaved walks (on by default only for trees above 2 MiB) give
        // each ray the bits of the per-ray traversal, in both formats and instruction sets,
        // including the rays they skip: invalid ones and those with an infinite 1/d (handed
        // back as `None`), placed at the start, in the middle and at the end of the slice.
        let mut rng = crate::testing::SplitMix::new(23);
        let scenes = quantise_scenes();
        let bits = |h: Option<Option<Closest>>| {
            h.map(|h| h.map(|c| (c.prim, c.t.to_bits(), c.b.map(f32::to_bits))))
        };
        for tris in [&scenes[0], &scenes[3]] {
            let (exact, quant) = both_formats(tris);
            let c = Vec3::from(tris[0][0]);
            let mut rays: Vec<Ray> = (0..3000)
                .map(|_| Ray::new(c + rng.vector(0.1), rng.unit_vector()))
                .collect();
            for at in [0, 1, 1500, 2999] {
                rays.insert(at, Ray::new(c, Vec3::ZERO));
                rays.insert(at, Ray::new(c - Vec3::X, Vec3::X));
            }
            rays.push(Ray::new(c, Vec3::new(0.0, f32::NAN, 1.0)));
            for mut tree in [exact, quant] {
                tree.interleave = true;
                let mut hits = 0;
                for isa in [Isa::Portable, Isa::detect()] {
                    let mut many = vec![None; rays.len()];
                    let untraced = tree.closest_many(isa, &rays, f32::INFINITY, &mut many);
                    assert_eq!(untraced, many.iter().filter(|m| m.is_none()).count());
                    assert!(untraced >= 4, "{untraced}");
                    let mut occ = vec![None; rays.len()];
                    tree.occluded_many(isa, &rays, f32::INFINITY, &mut occ);
                    for (i, ray) in rays.iter().enumerate() {
                        let one = if ray.is_valid() {
                            tree.closest(isa, ray, f32::INFINITY)
                        } else {
                            Some(None)
                        };
                        let raw = many[i].map(|c: Closest| (c.prim != u32::MAX).then_some(c));
                        assert_eq!(bits(raw), bits(one), "{i}");
                        let one = if ray.is_valid() {
                            tree.occluded(isa, ray, f32::INFINITY)
                        } else {
                            Some(false)
                        };
                        assert_eq!(occ[i], one, "{i}");
                        hits += usize::from(matches!(one, Some(true)));
                    }
                }
                // Rays from near a vertex of the scene: measured 1988 and 4142 hits of ~6000
                // occlusion answers (two instruction sets).
                assert!(hits > 1000, "{hits}");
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
        // Exact boxes: the priced tree (quantised boxes are larger, see the next test).
        let wide = TriangleBvh8::build_with_format(&bin, &slots, NodeFormat::Exact);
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
