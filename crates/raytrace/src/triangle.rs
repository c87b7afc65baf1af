//! The watertight ray–triangle test of Woop, Benthin & Wald (JCGT 2(1), 2013), as pbrt-v4
//! `shapes.cpp` `IntersectTriangle` writes it, and the error bound of its hit point.
//!
//! Steps: translate the vertices to the ray origin; permute the axes so that `z` is the
//! largest `|d|` component; shear so that the ray becomes the `+z` axis; evaluate the three
//! 2D edge functions with an **exact sign**: pbrt uses Kahan's difference of products and
//! recomputes in f64 when one is exactly zero; here they are always evaluated in f64, where
//! the products of f32 values are exact and the difference rounds once (same signs as pbrt's,
//! faster without hardware FMA); accept when all three have the same sign. The shared edge of two triangles gets edge functions of
//! opposite signs evaluated from the *same* numbers, so a ray through the edge hits at least
//! one of them: no cracks. Then `t` is compared as `t·det` without dividing, and hits with
//! `t ≤ Δt`, the rounding-error bound on `t`, are rejected (that bound, not an epsilon, is
//! what keeps a ray from re-hitting its own triangle at `t ≈ 0`).
//!
//! The per-ray part (permutation, shear) is computed once in [`TriangleRay`] and reused over
//! every triangle the ray meets; the arithmetic per triangle is the same as pbrt's.

use glam::{Vec3, Vec3A, Vec4};
use infographe_math::float::gamma;

use crate::ray::{PointErr, Ray};

/// The per-ray constants of the watertight test: axis permutation and shear.
#[derive(Debug, Clone, Copy)]
pub struct TriangleRay {
    /// The ray origin (the vertices are translated by it before anything else), in the
    /// permuted order `[o[kx], o[ky], o[kz]]`.
    pub(crate) op: [f32; 3],
    pub(crate) kx: usize,
    pub(crate) ky: usize,
    pub(crate) kz: usize,
    pub(crate) sx: f32,
    pub(crate) sy: f32,
    pub(crate) sz: f32,
}

impl TriangleRay {
    /// Precomputes the permutation and shear of `ray`. The direction must be non-zero and
    /// finite (see [`Ray::is_valid`]). Always inlined: out of line, the traversals paid a call
    /// and a round trip of the result through memory.
    #[inline(always)]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.direction;
        let ad = d.abs();
        // z is the axis where |d| is largest, so that the shear divides by the largest value;
        // ties go as in pbrt's nested comparisons (`x > y ? (x > z ? x : z) : (y > z ? y : z)`),
        // here chosen by selects, not branches: on random rays the nested `if`s mispredicted
        // ~0.9 times per ray (callgrind branch simulation).
        // (`<=` is `!(>)` here: the direction is finite, no NaN.) Integer arithmetic on the
        // comparison bits, not `if`s: LLVM turned the selects back into branches.
        let y_wins = usize::from(ad.x <= ad.y);
        let z_wins = usize::from(ad.x.max(ad.y) <= ad.z);
        let kz = (y_wins & (z_wins ^ 1)) | (z_wins << 1);
        // kx = (kz + 1) mod 3 and ky = (kz + 2) mod 3, as 2-bit fields of a constant.
        let kx = (0b00_10_01 >> (2 * kz)) & 3;
        let ky = (0b01_00_10 >> (2 * kz)) & 3;
        // Four-lane copies indexed by `k & 3`: no bounds check, no branch.
        let (o, d) = (ray.origin, ray.direction);
        let (oa, da) = ([o.x, o.y, o.z, o.z], [d.x, d.y, d.z, d.z]);
        let (dx, dy, dz) = (da[kx & 3], da[ky & 3], da[kz & 3]);
        // `-dx/dz`, `-dy/dz` and `1/dz` as one four-lane division (each lane rounds as the
        // scalar division would): three divisions per ray were one too many for the divider.
        let s = Vec4::new(-dx, -dy, 1.0, 1.0) / Vec4::splat(dz);
        Self {
            op: [oa[kx & 3], oa[ky & 3], oa[kz & 3]],
            kx,
            ky,
            kz,
            sx: s.x,
            sy: s.y,
            sz: s.z,
        }
    }
}

/// A triangle hit before the hit point is built: parameter and barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter.
    pub t: f32,
    /// Barycentric weight of `p0`.
    pub b0: f32,
    /// Barycentric weight of `p1`.
    pub b1: f32,
    /// Barycentric weight of `p2`.
    pub b2: f32,
}

/// Intersects the ray of `tr` with the triangle `(p0, p1, p2)` on `(0, t_max]` (closed at
/// `t_max`, so that ties can be broken by index; shadow rays end short of their target anyway).
///
/// Degenerate triangles (zero-area, including repeated vertices) and rays parallel to the
/// plane give `None`: `det = 0` there.
#[inline]
pub fn intersect_triangle(
    tr: &TriangleRay,
    p0: Vec3A,
    p1: Vec3A,
    p2: Vec3A,
    t_max: f32,
) -> Option<TriangleHit> {
    intersect_triangle_arrays(tr, &[p0.to_array(), p1.to_array(), p2.to_array()], t_max)
}

/// [`intersect_triangle`] on vertices stored as plain arrays (the packed mesh layout): the
/// permuted components are then ordinary indexed loads.
#[inline(always)]
pub fn intersect_triangle_arrays(
    tr: &TriangleRay,
    p: &[[f32; 3]; 3],
    t_max: f32,
) -> Option<TriangleHit> {
    // Translate vertices to the ray origin, then permute and shear.
    let (kx, ky, kz) = (tr.kx, tr.ky, tr.kz);
    let [ox, oy, oz] = tr.op;
    let (mut p0x, mut p0y, mut p0z) = (p[0][kx] - ox, p[0][ky] - oy, p[0][kz] - oz);
    let (mut p1x, mut p1y, mut p1z) = (p[1][kx] - ox, p[1][ky] - oy, p[1][kz] - oz);
    let (mut p2x, mut p2y, mut p2z) = (p[2][kx] - ox, p[2][ky] - oy, p[2][kz] - oz);
    p0x += tr.sx * p0z;
    p0y += tr.sy * p0z;
    p1x += tr.sx * p1z;
    p1y += tr.sy * p1z;
    p2x += tr.sx * p2z;
    p2y += tr.sy * p2z;

    // Edge functions in f64: the products of f32 values are exact there and the difference
    // rounds once, so each sign is exact (0 only when the exact value is 0). That is what
    // pbrt's Kahan difference of products plus its f64 fallback on 0 achieves; without
    // hardware FMA in the baseline x86-64 target, `mul_add` is a libm call and the f64 form
    // measured 2x faster on the bunny. Signs and det are decided in f64, the rest in f32.
    let edge = |ax: f32, ay: f32, bx: f32, by: f32| {
        f64::from(ax) * f64::from(by) - f64::from(ay) * f64::from(bx)
    };
    let (e0d, e1d, e2d) = (
        edge(p1x, p1y, p2x, p2y),
        edge(p2x, p2y, p0x, p0y),
        edge(p0x, p0y, p1x, p1y),
    );
    if (e0d < 0.0 || e1d < 0.0 || e2d < 0.0) && (e0d > 0.0 || e1d > 0.0 || e2d > 0.0) {
        return None;
    }
    let (e0, e1, e2) = (e0d as f32, e1d as f32, e2d as f32);
    let det = e0 + e1 + e2;
    // det rounds to 0 only for a ray on the triangle's plane or a triangle below the f32
    // range seen from this origin (coordinates under ~1e-19): no hit either way.
    if det == 0.0 {
        return None;
    }

    // Scaled distance, compared against t_max·det so that most misses need no division. The
    // comparison is widened by γ₃ (the roundings of 1/det, t_scaled·(1/det) and t_max·det),
    // so it only rejects what the exact test on the divided t would reject too: acceptance
    // is then "computed t ≤ t_max", independent of the t_max passed, which the BVH tie rule
    // needs to equal brute force.
    p0z *= tr.sz;
    p1z *= tr.sz;
    p2z *= tr.sz;
    let t_scaled = e0 * p0z + e1 * p1z + e2 * p2z;
    let reach = t_max * det.abs() * (1.0 + gamma(3));
    if det < 0.0 && (t_scaled >= 0.0 || -t_scaled > reach) {
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > reach) {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if t > t_max {
        return None;
    }

    // Reject t within its own rounding-error bound of zero (pbrt's deltaT).
    let max_zt = maxps(maxps(p0z.abs(), p1z.abs()), p2z.abs());
    let delta_z = gamma(3) * max_zt;
    let max_xt = maxps(maxps(p0x.abs(), p1x.abs()), p2x.abs());
    let max_yt = maxps(maxps(p0y.abs(), p1y.abs()), p2y.abs());
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = maxps(maxps(e0.abs(), e1.abs()), e2.abs());
    let delta_t =
        3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    if t <= delta_t {
        return None;
    }
    Some(TriangleHit {
        t,
        b0: e0 * inv_det,
        b1: e1 * inv_det,
        b2: e2 * inv_det,
    })
}

/// Four triangles in SoA layout, `p[vertex][axis]` one lane per triangle, for
/// [`intersect_triangle4`]: the permuted components of the watertight test are then whole
/// vector loads. Leaves with fewer than four triangles repeat their last one (a repeated
/// triangle gives the same hit with the same index, which the tie rule never prefers to
/// itself). 160 bytes aligned to 32: three cache lines wherever it starts (see the
/// `Node8` layout note in `bvh8.rs`).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
pub struct Triangle4 {
    /// Vertex coordinates, `p[vertex][axis]`, lane `i` for triangle `i`.
    pub p: [[Vec4; 3]; 3],
    /// The triangle index of each lane.
    pub prim: [u32; 4],
}

impl Triangle4 {
    /// Packs up to four triangles `(index, [p0, p1, p2])`; fewer than four repeat the last.
    /// `None` for an empty slice.
    pub fn pack(tris: &[(u32, [[f32; 3]; 3])]) -> Option<Self> {
        let last = *tris.last()?;
        let mut out = Self::default();
        for lane in 0..4 {
            let (prim, p) = tris.get(lane).copied().unwrap_or(last);
            out.prim[lane] = prim;
            for (v, pv) in p.iter().enumerate() {
                for (a, &c) in pv.iter().enumerate() {
                    out.p[v][a][lane] = c;
                }
            }
        }
        Some(out)
    }
}

/// The result of [`intersect_triangle4`]: bit `i` of `mask` is set when lane `i` hits, and then
/// lane `i` of `t`, `b0`, `b1`, `b2` is what [`intersect_triangle_arrays`] returns for it.
#[derive(Debug, Clone, Copy)]
pub struct Hit4 {
    /// The lanes that hit.
    pub mask: u32,
    /// Ray parameters.
    pub t: Vec4,
    /// Barycentric weights of `p0`.
    pub b0: Vec4,
    /// Barycentric weights of `p1`.
    pub b1: Vec4,
    /// Barycentric weights of `p2`.
    pub b2: Vec4,
}

/// The edge functions of four lanes in f64 (exact products, one rounding), as the scalar test.
#[inline(always)]
fn edge4(ax: Vec4, ay: Vec4, bx: Vec4, by: Vec4) -> [f64; 4] {
    let (ax, ay, bx, by) = (ax.to_array(), ay.to_array(), bx.to_array(), by.to_array());
    let mut e = [0.0f64; 4];
    for i in 0..4 {
        e[i] = f64::from(ax[i]) * f64::from(by[i]) - f64::from(ay[i]) * f64::from(bx[i]);
    }
    e
}

/// [`intersect_triangle_arrays`] on four triangles at once, **the same IEEE operations in the
/// same order on each lane** (Rust never contracts `a + b·c` into an FMA; `max` is the SSE
/// `maxps` in both, see `maxps`), so every lane's accept decision, `t` and barycentrics are
/// bit-identical to the scalar test's: the batch inherits its watertightness. The scalar
/// branches become lane masks; the early exit after the edge signs (where most triangles are
/// rejected) is kept for the whole batch. The f32 part is glam `Vec4` (SSE); the f64 edge
/// functions are plain four-lane loops that the compiler vectorizes for the caller's target
/// features (two SSE2 or one AVX register). Tests compare it with the scalar test lane by lane.
#[inline(always)]
pub fn intersect_triangle4(tr: &TriangleRay, b: &Triangle4, t_max: f32) -> Hit4 {
    let (kx, ky, kz) = (tr.kx, tr.ky, tr.kz);
    let [ox, oy, oz] = tr.op.map(Vec4::splat);
    let (sx, sy) = (Vec4::splat(tr.sx), Vec4::splat(tr.sy));
    let mut x = [Vec4::ZERO; 3];
    let mut y = [Vec4::ZERO; 3];
    let mut z = [Vec4::ZERO; 3];
    for v in 0..3 {
        let zi = b.p[v][kz] - oz;
        x[v] = (b.p[v][kx] - ox) + sx * zi;
        y[v] = (b.p[v][ky] - oy) + sy * zi;
        z[v] = zi;
    }
    let e0d = edge4(x[1], y[1], x[2], y[2]);
    let e1d = edge4(x[2], y[2], x[0], y[0]);
    let e2d = edge4(x[0], y[0], x[1], y[1]);
    // Non-short-circuit `|`/`&`: one vector compare per edge instead of a branch per lane.
    let mut sign_ok = [false; 4];
    for i in 0..4 {
        let neg = (e0d[i] < 0.0) | (e1d[i] < 0.0) | (e2d[i] < 0.0);
        let pos = (e0d[i] > 0.0) | (e1d[i] > 0.0) | (e2d[i] > 0.0);
        sign_ok[i] = !(neg & pos);
    }
    let mut out = Hit4 {
        mask: 0,
        t: Vec4::ZERO,
        b0: Vec4::ZERO,
        b1: Vec4::ZERO,
        b2: Vec4::ZERO,
    };
    if sign_ok == [false; 4] {
        return out;
    }
    let f32s = |e: [f64; 4]| Vec4::new(e[0] as f32, e[1] as f32, e[2] as f32, e[3] as f32);
    let (e0, e1, e2) = (f32s(e0d), f32s(e1d), f32s(e2d));
    let det = e0 + e1 + e2;
    let sz = Vec4::splat(tr.sz);
    let (p0z, p1z, p2z) = (z[0] * sz, z[1] * sz, z[2] * sz);
    let t_scaled = e0 * p0z + e1 * p1z + e2 * p2z;
    let zero = Vec4::ZERO;
    let tm = Vec4::splat(t_max);
    let reach = tm * det.abs() * Vec4::splat(1.0 + gamma(3));
    let det_neg = det.cmplt(zero);
    let det_pos = det.cmpgt(zero);
    let reject_scaled = (det_neg & (t_scaled.cmpge(zero) | (-t_scaled).cmpgt(reach)))
        | (det_pos & (t_scaled.cmple(zero) | t_scaled.cmpgt(reach)));
    let inv_det = Vec4::ONE / det;
    let t = t_scaled * inv_det;
    let max_zt = p0z.abs().max(p1z.abs()).max(p2z.abs());
    let delta_z = Vec4::splat(gamma(3)) * max_zt;
    let max_xt = x[0].abs().max(x[1].abs()).max(x[2].abs());
    let max_yt = y[0].abs().max(y[1].abs()).max(y[2].abs());
    let delta_x = Vec4::splat(gamma(5)) * (max_xt + max_zt);
    let delta_y = Vec4::splat(gamma(5)) * (max_yt + max_zt);
    let delta_e = Vec4::splat(2.0)
        * (Vec4::splat(gamma(2)) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = e0.abs().max(e1.abs()).max(e2.abs());
    let delta_t = Vec4::splat(3.0)
        * (Vec4::splat(gamma(3)) * max_e * max_zt + delta_e * max_zt + delta_z * max_e)
        * inv_det.abs();
    let hit = glam::BVec4A::from_array(sign_ok)
        & det.cmpne(zero)
        & !reject_scaled
        & !t.cmpgt(tm)
        & !t.cmple(delta_t);
    out.mask = hit.bitmask();
    out.t = t;
    out.b0 = e0 * inv_det;
    out.b1 = e1 * inv_det;
    out.b2 = e2 * inv_det;
    out
}

/// [`intersect_triangle4`] written with AVX2 intrinsics: **the same IEEE operations in the
/// same order and operand order on each lane** (`a + b` is `addps(a, b)` as in glam, the f64
/// edge functions one `ymm` register per edge, no fused operation anywhere), so the mask, `t`
/// and barycentrics are the same bits as the portable version's (tested lane by lane against
/// the scalar test). What it saves is the code around the arithmetic: the edge-sign verdict is
/// one `movmskpd` of the combined comparisons, where the portable `[bool; 4]` was rebuilt
/// from the vector lane by lane (callgrind: ~17 instructions per batch).
///
/// Not a `#[target_feature]` function: those cannot be `#[inline(always)]`, and this one is
/// too large for the inliner to take on a hint, while a call per leaf visit (the caller's
/// vector registers spilled around it) cost ~26 instructions per bunny random ray. Inlined
/// into an AVX2 function, its intrinsics are inlined there too.
///
/// # Safety
/// The CPU must support AVX2 and FMA (the caller holds an `Isa::Avx2Fma`); call it from
/// `#[target_feature(enable = "avx2,fma")]` code (elsewhere each intrinsic is a call).
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
#[inline(always)]
pub unsafe fn intersect_triangle4_avx(tr: &TriangleRay, b: &Triangle4, t_max: f32) -> Hit4 {
    // SAFETY: the caller guarantees AVX2 and FMA (this function's contract).
    unsafe {
        use std::arch::x86_64::{
            __m128, _CMP_GT_OQ, _CMP_LT_OQ, _mm_add_ps, _mm_and_ps, _mm_castsi128_ps, _mm_cmpeq_ps,
            _mm_cmpge_ps, _mm_cmpgt_ps, _mm_cmple_ps, _mm_cmplt_ps, _mm_div_ps, _mm_max_ps,
            _mm_movemask_ps, _mm_mul_ps, _mm_or_ps, _mm_set1_epi32, _mm_set1_ps, _mm_setzero_ps,
            _mm_sub_ps, _mm_xor_ps, _mm256_and_pd, _mm256_cmp_pd, _mm256_cvtpd_ps, _mm256_cvtps_pd,
            _mm256_movemask_pd, _mm256_mul_pd, _mm256_or_pd, _mm256_setzero_pd, _mm256_sub_pd,
        };
        let v = |x: Vec4| -> __m128 { x.into() };
        let (kx, ky, kz) = (tr.kx, tr.ky, tr.kz);
        let [ox, oy, oz] = tr.op.map(|c| _mm_set1_ps(c));
        let (sx, sy) = (_mm_set1_ps(tr.sx), _mm_set1_ps(tr.sy));
        let vert = |i: usize| {
            let zi = _mm_sub_ps(v(b.p[i][kz]), oz);
            let x = _mm_add_ps(_mm_sub_ps(v(b.p[i][kx]), ox), _mm_mul_ps(sx, zi));
            let y = _mm_add_ps(_mm_sub_ps(v(b.p[i][ky]), oy), _mm_mul_ps(sy, zi));
            (x, y, zi)
        };
        let (x0, y0, z0) = vert(0);
        let (x1, y1, z1) = vert(1);
        let (x2, y2, z2) = vert(2);
        let edge = |ax: __m128, ay: __m128, bx: __m128, by: __m128| {
            _mm256_sub_pd(
                _mm256_mul_pd(_mm256_cvtps_pd(ax), _mm256_cvtps_pd(by)),
                _mm256_mul_pd(_mm256_cvtps_pd(ay), _mm256_cvtps_pd(bx)),
            )
        };
        let e0d = edge(x1, y1, x2, y2);
        let e1d = edge(x2, y2, x0, y0);
        let e2d = edge(x0, y0, x1, y1);
        let zd = _mm256_setzero_pd();
        let neg = _mm256_or_pd(
            _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(e0d, zd),
                _mm256_cmp_pd::<_CMP_LT_OQ>(e1d, zd),
            ),
            _mm256_cmp_pd::<_CMP_LT_OQ>(e2d, zd),
        );
        let pos = _mm256_or_pd(
            _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_GT_OQ>(e0d, zd),
                _mm256_cmp_pd::<_CMP_GT_OQ>(e1d, zd),
            ),
            _mm256_cmp_pd::<_CMP_GT_OQ>(e2d, zd),
        );
        let mixed = _mm256_movemask_pd(_mm256_and_pd(neg, pos)) as u32;
        let mut out = Hit4 {
            mask: 0,
            t: Vec4::ZERO,
            b0: Vec4::ZERO,
            b1: Vec4::ZERO,
            b2: Vec4::ZERO,
        };
        if mixed == 0xF {
            return out;
        }
        let (e0, e1, e2) = (
            _mm256_cvtpd_ps(e0d),
            _mm256_cvtpd_ps(e1d),
            _mm256_cvtpd_ps(e2d),
        );
        let det = _mm_add_ps(_mm_add_ps(e0, e1), e2);
        let sz = _mm_set1_ps(tr.sz);
        let (p0z, p1z, p2z) = (_mm_mul_ps(z0, sz), _mm_mul_ps(z1, sz), _mm_mul_ps(z2, sz));
        let t_scaled = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(e0, p0z), _mm_mul_ps(e1, p1z)),
            _mm_mul_ps(e2, p2z),
        );
        let zero = _mm_setzero_ps();
        let tm = _mm_set1_ps(t_max);
        let abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fff_ffff));
        let abs = |x: __m128| _mm_and_ps(x, abs_mask);
        let reach = _mm_mul_ps(_mm_mul_ps(tm, abs(det)), _mm_set1_ps(1.0 + gamma(3)));
        let det_neg = _mm_cmplt_ps(det, zero);
        let det_pos = _mm_cmpgt_ps(det, zero);
        let minus_t = _mm_xor_ps(t_scaled, _mm_set1_ps(-0.0));
        let reject_scaled = _mm_or_ps(
            _mm_and_ps(
                det_neg,
                _mm_or_ps(_mm_cmpge_ps(t_scaled, zero), _mm_cmpgt_ps(minus_t, reach)),
            ),
            _mm_and_ps(
                det_pos,
                _mm_or_ps(_mm_cmple_ps(t_scaled, zero), _mm_cmpgt_ps(t_scaled, reach)),
            ),
        );
        let inv_det = _mm_div_ps(_mm_set1_ps(1.0), det);
        let t = _mm_mul_ps(t_scaled, inv_det);
        let max3 = |a: __m128, b: __m128, c: __m128| _mm_max_ps(_mm_max_ps(abs(a), abs(b)), abs(c));
        let max_zt = max3(p0z, p1z, p2z);
        let delta_z = _mm_mul_ps(_mm_set1_ps(gamma(3)), max_zt);
        let max_xt = max3(x0, x1, x2);
        let max_yt = max3(y0, y1, y2);
        let delta_x = _mm_mul_ps(_mm_set1_ps(gamma(5)), _mm_add_ps(max_xt, max_zt));
        let delta_y = _mm_mul_ps(_mm_set1_ps(gamma(5)), _mm_add_ps(max_yt, max_zt));
        let delta_e = _mm_mul_ps(
            _mm_set1_ps(2.0),
            _mm_add_ps(
                _mm_add_ps(
                    _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(gamma(2)), max_xt), max_yt),
                    _mm_mul_ps(delta_y, max_xt),
                ),
                _mm_mul_ps(delta_x, max_yt),
            ),
        );
        let max_e = max3(e0, e1, e2);
        let delta_t = _mm_mul_ps(
            _mm_mul_ps(
                _mm_set1_ps(3.0),
                _mm_add_ps(
                    _mm_add_ps(
                        _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(gamma(3)), max_e), max_zt),
                        _mm_mul_ps(delta_e, max_zt),
                    ),
                    _mm_mul_ps(delta_z, max_e),
                ),
            ),
            abs(inv_det),
        );
        // Lanes rejected: mixed edge signs, det = 0, the scaled-distance test, t > t_max,
        // t ≤ Δt (the portable `!cmpgt`/`!cmple`: NaN comparisons are false there too).
        let reject = _mm_or_ps(
            _mm_or_ps(_mm_cmpeq_ps(det, zero), reject_scaled),
            _mm_or_ps(_mm_cmpgt_ps(t, tm), _mm_cmple_ps(t, delta_t)),
        );
        out.mask = !(_mm_movemask_ps(reject) as u32 | mixed) & 0xF;
        out.t = t.into();
        out.b0 = _mm_mul_ps(e0, inv_det).into();
        out.b1 = _mm_mul_ps(e1, inv_det).into();
        out.b2 = _mm_mul_ps(e2, inv_det).into();
        out
    }
}

/// `max` as SSE's `maxps` computes it (`a > b ? a : b`), used by the scalar test so that the
/// batched test, which uses `maxps` through glam, agrees with it bit for bit even on NaN.
#[inline(always)]
fn maxps(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// The hit point `b0·p0 + b1·p1 + b2·p2` and its bound `γ₇·Σ|bᵢpᵢ|` (pbrt): computing the
/// point from the barycentrics rather than `o + t·d` keeps its error independent of how far
/// the ray travelled.
pub fn triangle_hit_point(h: &TriangleHit, p0: Vec3, p1: Vec3, p2: Vec3) -> PointErr {
    let (a, b, c) = (h.b0 * p0, h.b1 * p1, h.b2 * p2);
    PointErr {
        p: a + b + c,
        err: gamma(7) * (a.abs() + b.abs() + c.abs()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(p: [Vec3; 3], ray: Ray) -> Option<TriangleHit> {
        intersect_triangle(
            &TriangleRay::new(&ray),
            p[0].into(),
            p[1].into(),
            p[2].into(),
            f32::INFINITY,
        )
    }

    const T: [Vec3; 3] = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];

    #[test]
    fn intersect_triangle_hits_inside_with_exact_barycentrics() {
        let h = tri(
            T,
            Ray::new(Vec3::new(0.25, 0.5, 1.0), Vec3::new(0.0, 0.0, -1.0)),
        )
        .unwrap();
        // Dyadic inputs: every operation is exact, so the results are too.
        assert_eq!(h.t, 1.0);
        assert_eq!((h.b0, h.b1, h.b2), (0.25, 0.25, 0.5));
    }

    #[test]
    fn intersect_triangle_misses_outside_and_behind() {
        assert!(tri(T, Ray::new(Vec3::new(0.75, 0.5, 1.0), Vec3::NEG_Z)).is_none());
        assert!(tri(T, Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::Z)).is_none());
    }

    #[test]
    fn intersect_triangle_rejects_degenerate_and_parallel() {
        let degenerate = [Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)];
        assert!(tri(degenerate, Ray::new(Vec3::new(0.5, 0.0, 1.0), Vec3::NEG_Z)).is_none());
        let repeated = [Vec3::ZERO, Vec3::ZERO, Vec3::Y];
        assert!(tri(repeated, Ray::new(Vec3::new(0.0, 0.5, 1.0), Vec3::NEG_Z)).is_none());
        assert!(tri(T, Ray::new(Vec3::new(-1.0, 0.25, 0.0), Vec3::X)).is_none());
    }

    #[test]
    fn intersect_triangle4_equals_scalar_lane_by_lane() {
        // Batches of a fan around a shared vertex (shared edges), random triangles, and
        // partial batches (padded by repetition), at offsets 0, 1e3 and 1e5; rays at the shared
        // vertex, at points on shared edges and at random, with finite and infinite t_max.
        // Every lane must give the scalar result bit for bit (to_bits: NaN-proof equality).
        let mut rng = crate::testing::SplitMix::new(77);
        let mut hits = 0;
        for k in 0..3000 {
            let off = [Vec3::ZERO, Vec3::splat(1e3), Vec3::new(1e5, -1e5, 1e5)][k % 3];
            let c = off + rng.vector(1.0);
            let fan: Vec<[Vec3; 3]> = (0..4)
                .map(|i| {
                    let a = i as f32 * std::f32::consts::FRAC_PI_2;
                    let (s0, c0) = a.sin_cos();
                    let (s1, c1) = (a + std::f32::consts::FRAC_PI_2).sin_cos();
                    if k % 4 == 3 {
                        [
                            off + rng.vector(1.0),
                            off + rng.vector(1.0),
                            off + rng.vector(1.0),
                        ]
                    } else {
                        [c, c + Vec3::new(c0, s0, 0.3), c + Vec3::new(c1, s1, -0.2)]
                    }
                })
                .collect();
            let n = 1 + k % 4;
            let tris: Vec<(u32, [[f32; 3]; 3])> = fan[..n]
                .iter()
                .enumerate()
                .map(|(i, t)| (i as u32, t.map(|p| p.to_array())))
                .collect();
            let batch = Triangle4::pack(&tris).unwrap();
            let o = c + rng.vector(3.0);
            let target = match k % 3 {
                0 => c,
                1 => c + rng.f32() * (fan[0][2] - c),
                _ => c + rng.vector(1.0),
            };
            let ray = Ray::new(o, target - o);
            let t_max = if k % 5 == 0 {
                rng.f32() * 2.0
            } else {
                f32::INFINITY
            };
            let tr = TriangleRay::new(&ray);
            let h4 = intersect_triangle4(&tr, &batch, t_max);
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                #[allow(unsafe_code)]
                // SAFETY: AVX2 and FMA were just detected.
                let a = unsafe { intersect_triangle4_avx(&tr, &batch, t_max) };
                assert_eq!(a.mask, h4.mask, "k {k}");
                for lane in (0..4).filter(|l| h4.mask >> l & 1 == 1) {
                    let got = [a.t, a.b0, a.b1, a.b2].map(|v| v[lane].to_bits());
                    let want = [h4.t, h4.b0, h4.b1, h4.b2].map(|v| v[lane].to_bits());
                    assert_eq!(got, want, "k {k} lane {lane}");
                }
            }
            for lane in 0..4 {
                let (_, p) = tris[lane.min(n - 1)];
                let scalar = intersect_triangle_arrays(&tr, &p, t_max);
                assert_eq!(
                    h4.mask >> lane & 1 == 1,
                    scalar.is_some(),
                    "k {k} lane {lane}"
                );
                if let Some(h) = scalar {
                    let got = [h4.t, h4.b0, h4.b1, h4.b2].map(|v| v[lane].to_bits());
                    assert_eq!(got, [h.t, h.b0, h.b1, h.b2].map(f32::to_bits), "k {k}");
                    hits += 1;
                }
            }
        }
        // The test is only as good as its hits: most rays aim into the fan.
        assert!(hits > 3000, "{hits}");
    }

    #[test]
    fn triangle_ray_axes_equal_nested_choice() {
        // The branch-free axis choice against pbrt's nested comparisons, on directions whose
        // components come from a small set (ties between |x|, |y| and |z| are frequent) and
        // at random, with the permuted origin and the shear.
        let pool = [0.0, -0.0, 1.0, -1.0, 2.0, -2.0, 0.5, 1e-30];
        let mut rng = crate::testing::SplitMix::new(5);
        for k in 0..4000 {
            let c = |rng: &mut crate::testing::SplitMix| {
                pool[(rng.next_u64() % pool.len() as u64) as usize]
            };
            let d = if k % 2 == 0 {
                Vec3::new(c(&mut rng), c(&mut rng), c(&mut rng))
            } else {
                rng.vector(1.0)
            };
            if d == Vec3::ZERO {
                continue;
            }
            let o = rng.vector(10.0);
            let tr = TriangleRay::new(&Ray::new(o, d));
            let ad = d.abs();
            let kz = if ad.x > ad.y {
                if ad.x > ad.z { 0 } else { 2 }
            } else if ad.y > ad.z {
                1
            } else {
                2
            };
            let kx = if kz == 2 { 0 } else { kz + 1 };
            let ky = if kx == 2 { 0 } else { kx + 1 };
            assert_eq!((tr.kx, tr.ky, tr.kz), (kx, ky, kz), "{d:?}");
            assert_eq!(tr.op, [o[kx], o[ky], o[kz]]);
            let want = [-d[kx] / d[kz], -d[ky] / d[kz], 1.0 / d[kz]].map(f32::to_bits);
            assert_eq!([tr.sx, tr.sy, tr.sz].map(f32::to_bits), want, "{d:?}");
        }
    }

    #[test]
    fn intersect_triangle_shared_edge_hit_by_at_least_one() {
        // Two triangles sharing the diagonal of the unit square; rays exactly through the
        // diagonal (x = y) from an oblique origin: the f64 fallback decides e = 0 cases.
        let other = [
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        for i in 1..200 {
            let s = i as f32 / 200.0;
            let target = Vec3::new(s, 1.0 - s, 0.0);
            let origin = Vec3::new(0.3, -0.7, 2.1);
            let ray = Ray::new(origin, target - origin);
            assert!(
                tri(T, ray).is_some() || tri(other, ray).is_some(),
                "crack at s = {s}"
            );
        }
    }
}
