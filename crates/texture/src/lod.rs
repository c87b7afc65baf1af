//! Level of detail, exactly as OpenGL 4.6 §8.14 defines it.
//!
//! With `u = s·w`, `v = t·h` the texel-space coordinates and `x`, `y` the window axes:
//!
//! - scale factor `ρ = max(√(u_x² + v_x²), √(u_y² + v_y²))` (eq. 8.7, the exact form, not the
//!   allowed `max(|u_x|, |u_y|, …)` approximations);
//! - `λ_base = log2 ρ`; `λ' = λ_base + clamp(bias, −maxBias, maxBias)`; `λ = clamp(λ', minLod,
//!   maxLod)` (eq. 8.6);
//! - `λ > c` minifies, otherwise magnifies; `c = ½` when the magnification filter is LINEAR and
//!   the minification filter is `NEAREST_MIPMAP_*`, else `c = 0` (§8.15);
//! - mip selection (§8.14.3): nearest level `d = ⌈λ + ½⌉ − 1` (λ ≤ ½ gives the base level),
//!   linear levels `⌊λ⌋` and `⌊λ⌋ + 1` blended by `frac(λ)`, both clamped to the last level `q`.
//!
//! Anisotropic filtering follows `EXT_texture_filter_anisotropic` (core in 4.6, §8.14.4):
//! `P_x`, `P_y` the two lengths above, `N = min(⌈P_max/P_min⌉, maxAniso)`, `λ = log2(P_max/N)`,
//! then `N` probes along the major axis.

use glam::{Vec2, Vec4};

/// The maximum absolute LOD bias (GL's `MAX_TEXTURE_LOD_BIAS`; the spec minimum is 2, Mesa and
/// most drivers report 16+; we use the GL 4.6 minimum-maximum of 16 as in llvmpipe).
pub const MAX_LOD_BIAS: f32 = 16.0;

/// The largest anisotropy the samplers use: GL implementations report 16 as
/// `MAX_TEXTURE_MAX_ANISOTROPY`; 64 is allowed here (the ratios the LOD tests sweep). Larger
/// requests, in [`crate::Sampler::anisotropic`], [`crate::Sampler::ewa`] or written directly
/// into [`crate::Anisotropy`], are clamped to it, so an anisotropic lookup takes at most 64
/// probes and an EWA ellipse is at most 64 times longer than wide.
pub const MAX_ANISOTROPY: u32 = 64;

/// LOD parameters of a sampler: bias and clamps (GL `TEXTURE_LOD_BIAS`, `MIN_LOD`, `MAX_LOD`).
///
/// Every f32 is accepted: ±∞ clamps are no clamps (or clamp to the first/last level), a NaN
/// clamp is ignored, the bias is limited to ±[`MAX_LOD_BIAS`]; the level selection of every
/// filter then clamps λ to `[0, q]` itself (`q` the last level), so no value here can index
/// past the pyramid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LodParams {
    /// Added to `log2 ρ` (clamped to ±[`MAX_LOD_BIAS`]).
    pub bias: f32,
    /// Lower clamp of λ (GL default −1000).
    pub min_lod: f32,
    /// Upper clamp of λ (GL default 1000).
    pub max_lod: f32,
}

impl Default for LodParams {
    fn default() -> Self {
        Self {
            bias: 0.0,
            min_lod: -1000.0,
            max_lod: 1000.0,
        }
    }
}

/// The two footprint lengths `P_x = √(u_x² + v_x²)`, `P_y = √(u_y² + v_y²)` in texels of
/// level 0, from the derivatives of the normalized `(s, t)` along window x and y.
///
/// Computed in f64 from the f32 inputs so that the only rounding that matters is the inputs'
/// (the result has relative error below 2^-50; `⌈P_max/P_min⌉` is then the exact ceiling of
/// the ratio of the given f32 derivatives except within ~1e-15 of an integer).
#[inline]
pub fn footprint_lengths(dst_dx: Vec2, dst_dy: Vec2, width: usize, height: usize) -> (f64, f64) {
    let (w, h) = (width as f64, height as f64);
    let (ux, vx) = (dst_dx.x as f64 * w, dst_dx.y as f64 * h);
    let (uy, vy) = (dst_dy.x as f64 * w, dst_dy.y as f64 * h);
    // Plain √(a² + b²): f64 squares cannot overflow for f32 inputs (≤ 2^256), and `hypot`'s
    // extra care costs ~10× more.
    ((ux * ux + vx * vx).sqrt(), (uy * uy + vy * vy).sqrt())
}

/// GL's scale factor `ρ` (eq. 8.7) in level-0 texels.
#[inline]
pub fn scale_factor(dst_dx: Vec2, dst_dy: Vec2, width: usize, height: usize) -> f32 {
    let (px, py) = footprint_lengths(dst_dx, dst_dy, width, height);
    px.max(py) as f32
}

/// `λ_base = log2 ρ` (−∞ for a zero footprint, which the clamps then bound).
#[inline]
pub fn lambda_base(rho: f32) -> f32 {
    rho.log2()
}

/// Applies the bias and the clamps (eq. 8.6) to `λ_base`. NaN (a NaN derivative) becomes the
/// base level rather than poisoning the level selection.
#[inline]
pub fn apply_lod_params(lambda_base: f32, p: &LodParams) -> f32 {
    let biased = lambda_base + p.bias.clamp(-MAX_LOD_BIAS, MAX_LOD_BIAS);
    // `max` then `min` in this order reproduce GL's piecewise definition, including the case
    // min_lod > max_lod (GL leaves it undefined; we let max_lod win).
    if biased.is_nan() {
        return 0.0f32.max(p.min_lod).min(p.max_lod);
    }
    biased.max(p.min_lod).min(p.max_lod)
}

/// λ for an isotropic lookup: `clamp(log2 ρ + bias)`.
///
/// Computed as `½·log2(ρ²)` in f32 with [`half_log2`] (ρ² = the larger squared footprint
/// length), without a square root, a division or a libm call, on a short dependency chain
/// (the texel addresses of a lookup wait on it). Accuracy: ρ² carries three f32 roundings
/// (relative 3·2^-24, i.e. 1.3e-7 in λ) and [`half_log2`] adds at most 1e-7 plus the
/// rounding of its result, so λ is within 2.3e-7 + 1 ulp(λ) of the exact `log2 ρ` of the given
/// derivatives: far inside GL's allowance (§8.14 lets λ be approximated; hardware keeps 8
/// fractional bits) and the 1/256. Powers of two give exact integers, so a 1:1 mapping
/// is exactly λ = 0 (magnification). Footprints beyond f32 (ρ² > 3.4e38 texels²) give λ = +∞
/// (the last level, as the old f64 value past 64 did); NaN derivatives are dropped by the
/// `max` (the other axis decides), and a NaN λ becomes the base level in [`apply_lod_params`].
#[inline]
pub fn lambda(dst_dx: Vec2, dst_dy: Vec2, width: usize, height: usize, p: &LodParams) -> f32 {
    // Sides up to 2^24 are exact in f32 (textures refuse larger ones).
    lambda_sized(dst_dx, dst_dy, width as f32, height as f32, p)
}

/// [`lambda`] with the base size already as f32 (the fast path keeps it precomputed).
#[inline(always)]
pub(crate) fn lambda_sized(dst_dx: Vec2, dst_dy: Vec2, wf: f32, hf: f32, p: &LodParams) -> f32 {
    // (u_x, v_x, u_y, v_y) in one SSE multiply, squared in another.
    let d = Vec4::new(dst_dx.x, dst_dx.y, dst_dy.x, dst_dy.y) * Vec4::new(wf, hf, wf, hf);
    let d2 = d * d;
    // `f32::max` drops a NaN operand, as the f64 `max` of the footprint lengths did.
    let rho2 = (d2.x + d2.y).max(d2.z + d2.w);
    apply_lod_params(half_log2(rho2), p)
}

/// [`lambda_sized`] of four footprints at once (the four quads of a 4×4 block), bit for bit:
/// the squared lengths, their NaN-dropping maximum and [`half_log2`] run in the SSE lanes
/// (the same IEEE operations per lane; lanes outside `half_log2`'s table range take the
/// scalar function), the bias and clamps per lane. Four independent chains in one keep the
/// latency of the λ → level → address chain once per block instead of once per quad.
/// (The block lookup uses [`half_log2_rho4`] and applies the clamps in lanes; this is the
/// definition its tests compare with.)
#[cfg(test)]
pub(crate) fn lambda_sized4(
    dx: &[Vec2; 4],
    dy: &[Vec2; 4],
    wf: f32,
    hf: f32,
    p: &LodParams,
) -> [f32; 4] {
    let hl = half_log2_rho4(dx, dy, wf, hf);
    [
        apply_lod_params(hl[0], p),
        apply_lod_params(hl[1], p),
        apply_lod_params(hl[2], p),
        apply_lod_params(hl[3], p),
    ]
}

/// The `½·log2 ρ²` lanes of [`lambda_sized4`], before the bias and clamps.
#[inline(always)]
pub(crate) fn half_log2_rho4(dx: &[Vec2; 4], dy: &[Vec2; 4], wf: f32, hf: f32) -> [f32; 4] {
    let lanes = |f: &dyn Fn(usize) -> f32| Vec4::new(f(0), f(1), f(2), f(3));
    let ux = lanes(&|q| dx[q].x) * wf;
    let vx = lanes(&|q| dx[q].y) * hf;
    let uy = lanes(&|q| dy[q].x) * wf;
    let vy = lanes(&|q| dy[q].y) * hf;
    let (a, b) = (ux * ux + vx * vx, uy * uy + vy * vy);
    // `f32::max` drops a NaN operand; `maxps` would return its second one. (No −0 here:
    // sums of squares are +0 at least, so ties are equal values.)
    let rho2 = Vec4::select(
        a.is_nan_mask(),
        b,
        Vec4::select(b.is_nan_mask(), a, a.max(b)),
    );
    let ok = rho2.cmpge(Vec4::splat(f32::MIN_POSITIVE)) & rho2.cmplt(Vec4::splat(f32::INFINITY));
    if ok.all() {
        half_log2_normal4(rho2)
    } else {
        let r = rho2.to_array();
        [
            half_log2(r[0]),
            half_log2(r[1]),
            half_log2(r[2]),
            half_log2(r[3]),
        ]
    }
}

/// [`half_log2`] of four normal positive finite lanes: its table and cubic with the
/// arithmetic in the lanes.
#[inline(always)]
fn half_log2_normal4(x: Vec4) -> [f32; 4] {
    let bits = x.to_array().map(f32::to_bits);
    let e = Vec4::from_array(bits.map(|b| ((b >> 23) as i32 - 127) as f32));
    let m = Vec4::from_array(bits.map(|b| f32::from_bits((b & 0x007f_ffff) | 0x3f80_0000)));
    let t = bits.map(|b| {
        LOG2_TABLE[((b >> (23 - LOG2_TABLE_BITS)) & ((1 << LOG2_TABLE_BITS) - 1)) as usize]
    });
    let inv_c = Vec4::new(t[0].0, t[1].0, t[2].0, t[3].0);
    let log_c = Vec4::new(t[0].1, t[1].1, t[2].1, t[3].1);
    let r = m * inv_c - Vec4::ONE;
    const K1: f32 = std::f32::consts::LOG2_E;
    const K2: f32 = -std::f32::consts::LOG2_E / 2.0;
    const K3: f32 = std::f32::consts::LOG2_E / 3.0;
    let poly = r * (Vec4::splat(K1) + r * (Vec4::splat(K2) + r * K3));
    (Vec4::splat(0.5) * ((e + log_c) + poly)).to_array()
}

/// Entries of the [`half_log2`] table: the top 7 mantissa bits pick `c = 1 + i/128`.
const LOG2_TABLE_BITS: u32 = 7;

/// `log2 c` for `c ∈ [1, 2]` at compile time: `(2/ln 2)·atanh z`, `z = (c − 1)/(c + 1) ≤ 1/3`,
/// summed until the terms vanish in f64 (≤ 40 terms), i.e. to f64 rounding.
const fn const_log2(c: f64) -> f64 {
    let z = (c - 1.0) / (c + 1.0);
    let z2 = z * z;
    let mut term = z;
    let mut sum = 0.0;
    let mut k = 1.0;
    while term > 1e-30 * k || term < -1e-30 * k {
        sum += term / k;
        term *= z2;
        k += 2.0;
    }
    2.0 * std::f64::consts::LOG2_E * sum
}

/// `(1/c_i, log2 c_i)` for `c_i = 1 + i/128`, computed in f64 at compile time and rounded to
/// f32 once (a `static` lookup on the hot path, not a lazily initialised one).
static LOG2_TABLE: [(f32, f32); 1 << LOG2_TABLE_BITS] = {
    let mut t = [(0.0f32, 0.0f32); 1 << LOG2_TABLE_BITS];
    let mut i = 0;
    while i < t.len() {
        let c = 1.0 + i as f64 / (1u32 << LOG2_TABLE_BITS) as f64;
        t[i] = ((1.0 / c) as f32, const_log2(c) as f32);
        i += 1;
    }
    t
};

/// `½·log2 x` in f32 by table and a cubic: within 1e-7 plus one f32 rounding of the result's
/// magnitude (≤ 1 ulp) of the exact value for every normal positive finite `x`, and exact for
/// powers of four; 0 gives −∞, +∞ gives +∞, NaN, negative and subnormal `x` take the libm
/// path (`0.5·x.log2()`).
///
/// `x = m·2^e`, `m ∈ [1, 2)`; the top 7 bits of m give `c = 1 + i/128 ≤ m`; `r = m·(1/c) − 1 ∈
/// [0, 2^-7)` (the subtraction is exact, Sterbenz); `log2 m = log2 c + log2(1 + r)` with
/// `log2(1 + r) ≈ (r − r²/2 + r³/3)/ln 2`, whose truncation error is below
/// `r⁴/(4 ln 2) < 1.4e-9`. The f32 roundings of `1/c` and of `m·(1/c)` (2^-24 relative each)
/// move r by at most 1.2e-7, i.e. `log2 m` by 1.7e-7; `log2 c` is rounded to 2^-25; halving
/// gives the 1e-7. For `m = 1` (powers of two) `1/c = 1`, `log2 c = 0`, `r = 0`: exactly `e/2`.
#[inline]
pub fn half_log2(x: f32) -> f32 {
    if !(f32::MIN_POSITIVE..f32::INFINITY).contains(&x) {
        return 0.5 * x.log2();
    }
    let bits = x.to_bits();
    let e = ((bits >> 23) as i32 - 127) as f32;
    let i = ((bits >> (23 - LOG2_TABLE_BITS)) & ((1 << LOG2_TABLE_BITS) - 1)) as usize;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let (inv_c, log_c) = LOG2_TABLE[i];
    let r = m * inv_c - 1.0;
    const K1: f32 = std::f32::consts::LOG2_E;
    const K2: f32 = -std::f32::consts::LOG2_E / 2.0;
    const K3: f32 = std::f32::consts::LOG2_E / 3.0;
    0.5 * ((e + log_c) + r * (K1 + r * (K2 + r * K3)))
}

/// The anisotropic probe count and λ: `N = min(⌈P_max/P_min⌉, max_aniso)` (at least 1) and
/// `λ_base = log2(P_max / N)` (before bias and clamps), `max_aniso` first clamped to
/// `1..=`[`MAX_ANISOTROPY`]. `P_min = 0` (a degenerate footprint, e.g. one derivative zero)
/// is the extension's formula in the limit: `⌈P_max/0⌉ = ∞`, so `N = max_aniso` probes over
/// the segment, at `λ = log2(P_max/N)`; a zero footprint (`P_max = 0` too) gives `N = 1`.
#[inline]
pub fn anisotropic_probes(
    dst_dx: Vec2,
    dst_dy: Vec2,
    width: usize,
    height: usize,
    max_aniso: u32,
) -> (u32, f32) {
    let (px, py) = footprint_lengths(dst_dx, dst_dy, width, height);
    let (pmax, pmin) = if px >= py { (px, py) } else { (py, px) };
    let max_aniso = max_aniso.clamp(1, MAX_ANISOTROPY);
    let ratio = pmax / pmin;
    // NaN (0/0) and ∞ both fall in the `else` branch, giving 1 and max_aniso respectively.
    let n = if ratio <= max_aniso as f64 {
        (ratio.ceil() as u32).max(1)
    } else if ratio.is_nan() {
        1
    } else {
        max_aniso
    };
    (n, (pmax / n as f64).log2() as f32)
}

/// Which levels a mipmapped minification reads: `(d1, d2, frac)`; `d2 == d1` when only one
/// level contributes. `q` is the index of the last level.
#[inline]
pub fn linear_levels(lambda: f32, q: u32) -> (u32, u32, f32) {
    let l = lambda.max(0.0);
    if l >= q as f32 {
        return (q, q, 0.0);
    }
    // `0 ≤ l < q ≤ 24`: truncation is the floor, without the libm `floorf` call that
    // baseline x86-64 (no SSE4.1) makes of `f32::floor`.
    let d1 = l as u32;
    (d1, d1 + 1, l - d1 as f32)
}

/// The nearest level for `*_MIPMAP_NEAREST`: base level for λ ≤ ½, `⌈λ + ½⌉ − 1` up to
/// `q + ½`, then `q`.
#[inline]
pub fn nearest_level(lambda: f32, q: u32) -> u32 {
    if lambda <= 0.5 {
        0
    } else if lambda <= q as f32 + 0.5 {
        // `⌈x⌉ − 1` for `x = λ + ½ ∈ (1, q + 1]`, by truncation (no libm `ceilf`): `⌊x⌋`
        // when x is not an integer, `x − 1` when it is.
        let x = lambda + 0.5;
        let t = x as u32;
        if t as f32 == x { t - 1 } else { t }
    } else {
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Analytic Jacobian: texel-space footprint axes of lengths `scale` and `scale·aniso`,
    /// rotated by `theta`. Returns normalized derivatives for a `w×h` texture and the exact ρ.
    fn jacobian(scale: f64, aniso: f64, theta: f64, w: usize, h: usize) -> (Vec2, Vec2, f64) {
        let (s, c) = theta.sin_cos();
        let (a, b) = (scale * aniso, scale);
        // Columns of R(θ)·diag(a, b) are the x and y footprint vectors in texels.
        let dx = Vec2::new((c * a / w as f64) as f32, (s * a / h as f64) as f32);
        let dy = Vec2::new((-s * b / w as f64) as f32, (c * b / h as f64) as f32);
        (dx, dy, a.max(b))
    }

    #[test]
    fn lambda_sized4_equals_four_scalar() {
        // Random, power-of-two, zero, subnormal, huge and non-finite derivatives, under
        // default, biased and NaN/∞ clamps: the lanes are the scalar λ bit for bit.
        use infographe_math::random::SplitMix64;
        let mut rng = SplitMix64::new(41);
        let mut d = || match rng.next_u64() % 8 {
            0..=3 => (rng.signed() * 2f64.powf(rng.uniform(-40.0, 40.0))) as f32,
            4 => 2f32.powi((rng.next_u64() % 40) as i32 - 20),
            5 => 0.0,
            6 => 1e-40,
            _ => [f32::INFINITY, f32::NAN, -f32::MAX][(rng.next_u64() % 3) as usize],
        };
        let params = [
            LodParams::default(),
            LodParams {
                bias: 1.25,
                min_lod: 0.5,
                max_lod: 3.0,
            },
            LodParams {
                bias: -20.0,
                min_lod: f32::NAN,
                max_lod: f32::INFINITY,
            },
        ];
        for p in params {
            for _ in 0..2000 {
                let dx: [Vec2; 4] = std::array::from_fn(|_| Vec2::new(d(), d()));
                let dy: [Vec2; 4] = std::array::from_fn(|_| Vec2::new(d(), d()));
                let (wf, hf) = (1024.0, 37.0);
                let four = lambda_sized4(&dx, &dy, wf, hf, &p);
                for q in 0..4 {
                    let one = lambda_sized(dx[q], dy[q], wf, hf, &p);
                    assert_eq!(four[q].to_bits(), one.to_bits(), "{dx:?} {dy:?} {p:?}");
                }
            }
        }
    }

    #[test]
    fn lambda_matches_log2_rho_within_1_256() {
        // The tolerance is the 8 fractional LOD bits of GPU hardware; our λ is computed
        // in f64 then rounded, so the measured error is the f32 rounding of the inputs (~1e-7).
        let mut worst = 0.0f64;
        for e in -4..=8 {
            for aniso in [1.0f64, 1.5, 2.0, 3.3, 8.0, 17.0, 64.0] {
                for k in 0..12 {
                    let theta = k as f64 * std::f64::consts::PI / 12.0 + 0.01;
                    let scale = 2f64.powi(e) / aniso.sqrt();
                    for (w, h) in [(256, 256), (512, 128), (37, 1000)] {
                        let (dx, dy, rho) = jacobian(scale, aniso, theta, w, h);
                        let l = lambda(dx, dy, w, h, &LodParams::default()) as f64;
                        worst = worst.max((l - rho.log2()).abs());
                    }
                }
            }
        }
        assert!(worst < 1.0 / 256.0, "worst λ error {worst}");
        assert!(worst < 1e-5, "λ should be f32-exact, worst {worst}");
    }

    #[test]
    fn half_log2_within_derived_bound() {
        // The doc's bound: 1e-7 plus one rounding at the result's magnitude (two f32
        // additions at |log2 x|, halved: 1 ulp of the result); libm's f64 `log2` (< 1 ulp of
        // f64) is the reference.
        use infographe_math::random::SplitMix64;
        let mut rng = SplitMix64::new(11);
        let check = |x: f32| {
            let got = half_log2(x) as f64;
            let exact = 0.5 * (x as f64).log2();
            let ulp = (exact.abs() as f32).next_up() as f64 - exact.abs() as f32 as f64;
            let err = (got - exact).abs();
            assert!(err <= 1e-7 + ulp, "x {x:e}: {got} vs {exact} (err {err:e})");
        };
        for _ in 0..200_000 {
            check(2f64.powf(rng.uniform(-126.0, 128.0)) as f32);
        }
        // Every table cell's edges, at several binades.
        for e in [-100i32, -7, -1, 0, 1, 5, 60] {
            for i in 0..=128u32 {
                let c = (1.0 + i as f32 / 128.0) * 2f32.powi(e);
                for x in [c, c.next_up(), c.next_down()] {
                    if x.is_finite() && x >= f32::MIN_POSITIVE {
                        check(x);
                    }
                }
            }
        }
        // The compile-time table against libm: each entry is f64-accurate, then rounded once
        // to f32 (half an ulp of a value below 1, 2^-25; 1/c likewise to 2^-24 relative).
        for (i, &(inv, log)) in LOG2_TABLE.iter().enumerate() {
            let c = 1.0 + i as f64 / 128.0;
            assert!(
                (log as f64 - c.log2()).abs() <= 2f64.powi(-25) + 1e-15,
                "{i}"
            );
            assert!((inv as f64 * c - 1.0).abs() <= 2f64.powi(-24), "{i}");
        }
        // Powers of four are exact: λ = k for ρ = 2^k (a 1:1 mapping is exactly λ = 0).
        for k in -63..=63 {
            assert_eq!(half_log2(4f32.powi(k)), k as f32);
        }
        assert_eq!(half_log2(0.0), f32::NEG_INFINITY);
        assert_eq!(half_log2(f32::INFINITY), f32::INFINITY);
        assert!(half_log2(f32::NAN).is_nan() && half_log2(-1.0).is_nan());
        // Subnormals go through libm: 2^-140 → −70.
        assert_eq!(half_log2(2f32.powi(-140)), -70.0);
    }

    #[test]
    fn anisotropic_probe_count_is_gl_formula() {
        for max_aniso in [1u32, 2, 4, 8, 16] {
            // Ratios away from integers (by > 1e-3) so the f32 rounding of the rotated
            // Jacobian (relative ~1e-7) cannot move the ceiling.
            for aniso in [1.0f64, 1.25, 1.5, 2.7, 3.5, 7.9, 12.2, 63.5] {
                for k in 0..8 {
                    let theta = k as f64 * 0.4 + 0.05;
                    let (dx, dy, _) = jacobian(0.3, aniso, theta, 256, 64);
                    let (n, l) = anisotropic_probes(dx, dy, 256, 64, max_aniso);
                    let expect = (aniso.ceil() as u32).min(max_aniso);
                    assert_eq!(n, expect, "aniso {aniso} max {max_aniso}");
                    let expect_l = (0.3 * aniso / expect as f64).log2();
                    assert!((l as f64 - expect_l).abs() < 1e-5);
                }
            }
            // Integer ratios with exactly representable (axis-aligned or swapped) Jacobians.
            for aniso in [1u32, 2, 3, 4, 8, 16, 64] {
                for swap in [false, true] {
                    let (a, b) = (aniso as f32 / 128.0, 1.0 / 128.0);
                    let (dx, dy) = if swap {
                        (Vec2::new(0.0, b), Vec2::new(a, 0.0))
                    } else {
                        (Vec2::new(a, 0.0), Vec2::new(0.0, b))
                    };
                    let (n, _) = anisotropic_probes(dx, dy, 128, 128, max_aniso);
                    assert_eq!(n, aniso.min(max_aniso));
                }
            }
        }
    }

    #[test]
    fn anisotropic_degenerate_footprints() {
        let (n, _) = anisotropic_probes(Vec2::new(0.1, 0.0), Vec2::ZERO, 64, 64, 8);
        assert_eq!(n, 8);
        let (n, l) = anisotropic_probes(Vec2::ZERO, Vec2::ZERO, 64, 64, 8);
        assert_eq!(n, 1);
        assert_eq!(l, f32::NEG_INFINITY);
        let (n, _) = anisotropic_probes(Vec2::NAN, Vec2::ZERO, 64, 64, 8);
        assert_eq!(n, 1);
    }

    #[test]
    fn lod_params_bias_and_clamps() {
        let p = LodParams {
            bias: 1.0,
            min_lod: 0.5,
            max_lod: 3.0,
        };
        assert_eq!(apply_lod_params(0.0, &p), 1.0);
        assert_eq!(apply_lod_params(-5.0, &p), 0.5);
        assert_eq!(apply_lod_params(10.0, &p), 3.0);
        let huge = LodParams {
            bias: 100.0,
            ..LodParams::default()
        };
        assert_eq!(apply_lod_params(0.0, &huge), MAX_LOD_BIAS);
        assert_eq!(
            apply_lod_params(f32::NEG_INFINITY, &LodParams::default()),
            -1000.0
        );
        assert_eq!(apply_lod_params(f32::NAN, &LodParams::default()), 0.0);
    }

    #[test]
    fn level_selection_follows_gl() {
        assert_eq!(nearest_level(0.5, 5), 0);
        assert_eq!(nearest_level(0.51, 5), 1);
        assert_eq!(nearest_level(1.5, 5), 1);
        assert_eq!(nearest_level(1.51, 5), 2);
        assert_eq!(nearest_level(5.4, 5), 5);
        assert_eq!(nearest_level(99.0, 5), 5);
        assert_eq!(linear_levels(-1.0, 5), (0, 1, 0.0));
        assert_eq!(linear_levels(2.25, 5), (2, 3, 0.25));
        assert_eq!(linear_levels(4.5, 5), (4, 5, 0.5));
        assert_eq!(linear_levels(5.0, 5), (5, 5, 0.0));
        assert_eq!(linear_levels(7.0, 0), (0, 0, 0.0));
    }
}
