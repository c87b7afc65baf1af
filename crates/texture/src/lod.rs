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

use glam::Vec2;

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
/// Computed as `½·log2(ρ²)` in f64 with [`half_log2`] (ρ² = the larger squared footprint
/// length, exact up to f64 rounding), so neither a square root nor a libm `log2f` call is
/// needed: the result is the f32 rounding of a value within 1.1e-9 of the exact `log2 ρ` of
/// the given derivatives (powers of two give exact integers), i.e. λ is f32-exact up to a
/// 1.1e-9 shift of the rounding boundaries, far inside GL's allowance (§8.14: λ may be
/// approximated) and the 1/256 of the issue.
#[inline]
pub fn lambda(dst_dx: Vec2, dst_dy: Vec2, width: usize, height: usize, p: &LodParams) -> f32 {
    // Sides up to 2^24 are exact in f32 (textures refuse larger ones).
    lambda_sized(dst_dx, dst_dy, width as f32, height as f32, p)
}

/// [`lambda`] with the base size already as f32 (the fast path keeps it precomputed).
#[inline(always)]
pub(crate) fn lambda_sized(dst_dx: Vec2, dst_dy: Vec2, wf: f32, hf: f32, p: &LodParams) -> f32 {
    let (w, h) = (wf as f64, hf as f64);
    let (ux, vx) = (dst_dx.x as f64 * w, dst_dx.y as f64 * h);
    let (uy, vy) = (dst_dy.x as f64 * w, dst_dy.y as f64 * h);
    // `f64::max` drops a NaN operand as `footprint_lengths(..).max(..)` did.
    let rho2 = (ux * ux + vx * vx).max(uy * uy + vy * vy);
    apply_lod_params(half_log2(rho2) as f32, p)
}

/// `½·log2 x` for f64 `x`, within 1.1e-9 absolute of the exact value for every positive
/// finite `x` (exact for powers of four); `x = 0` gives −∞, `+∞` gives `+∞`, NaN and negative
/// `x` give NaN (those take the libm path).
///
/// `x = m·2^e` with `m ∈ [√½, √2)`; `log2 m = (2/ln 2)·atanh z`, `z = (m − 1)/(m + 1)`,
/// `|z| ≤ 3 − 2√2 < 0.1716`, summed as `z + z³/3 + … + z⁹/9`. The dropped tail is at most
/// `(2/ln 2)·|z|¹¹/(11·(1 − z²)) < 1.05e-9`, halved below 5.3e-10; the f64 evaluation adds
/// ~1e-15. Branch-free apart from the special-value test, no division other than `z`'s.
#[inline]
pub fn half_log2(x: f64) -> f64 {
    // Normal positive finite values only (f32 squares never reach f64 subnormals).
    if !(f64::MIN_POSITIVE..f64::INFINITY).contains(&x) {
        return 0.5 * x.log2();
    }
    let bits = x.to_bits();
    // Shift the split point of the mantissa to √2: mantissas at or above √2 count as m/2 in
    // the next binade, so `m ∈ [√½, √2)` and |z| stays small.
    const SQRT2_MANT: u64 = 0x0006_a09e_667f_3bcd;
    let mant = bits & ((1u64 << 52) - 1);
    let up = (mant >= SQRT2_MANT) as u64;
    let e = ((bits >> 52) as i64 - 1023 + up as i64) as f64;
    let m = f64::from_bits(mant | ((1023 - up) << 52));
    let z = (m - 1.0) / (m + 1.0);
    let z2 = z * z;
    // (2/ln 2)/k for k = 1, 3, 5, 7, 9, pre-halved.
    const C1: f64 = std::f64::consts::LOG2_E;
    const C3: f64 = std::f64::consts::LOG2_E / 3.0;
    const C5: f64 = std::f64::consts::LOG2_E / 5.0;
    const C7: f64 = std::f64::consts::LOG2_E / 7.0;
    const C9: f64 = std::f64::consts::LOG2_E / 9.0;
    0.5 * e + z * (C1 + z2 * (C3 + z2 * (C5 + z2 * (C7 + z2 * C9))))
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
        // Bound from the doc: series tail < 5.3e-10, plus the f64 evaluation (a few ulps of
        // |½·log2 x| ≤ 512, ≲ 1e-12); libm's f64 `log2` (< 1 ulp) is the reference.
        use infographe_math::random::SplitMix64;
        let mut rng = SplitMix64::new(11);
        let mut worst = 0.0f64;
        for _ in 0..100_000 {
            let x = 2f64.powf(rng.uniform(-600.0, 600.0));
            worst = worst.max((half_log2(x) - 0.5 * x.log2()).abs());
        }
        // Mantissas right at the √2 split and powers of four (exact) too.
        for e in -300..300 {
            let p = 2f64.powi(e);
            assert_eq!(half_log2(p * p), e as f64);
            let r2 = std::f64::consts::SQRT_2;
            for m in [r2, r2.next_up(), r2.next_down()] {
                worst = worst.max((half_log2(p * m) - 0.5 * (p * m).log2()).abs());
            }
        }
        assert!(worst < 5.3e-10 + 1e-12, "worst {worst:e}");
        assert_eq!(half_log2(0.0), f64::NEG_INFINITY);
        assert_eq!(half_log2(f64::INFINITY), f64::INFINITY);
        assert!(half_log2(f64::NAN).is_nan() && half_log2(-1.0).is_nan());
        assert_eq!(half_log2(f64::MIN_POSITIVE / 4.0), -512.0);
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
