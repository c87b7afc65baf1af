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
#[inline]
pub fn lambda(dst_dx: Vec2, dst_dy: Vec2, width: usize, height: usize, p: &LodParams) -> f32 {
    apply_lod_params(lambda_base(scale_factor(dst_dx, dst_dy, width, height)), p)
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
    let d1 = l.floor();
    (d1 as u32, d1 as u32 + 1, l - d1)
}

/// The nearest level for `*_MIPMAP_NEAREST`: base level for λ ≤ ½, `⌈λ + ½⌉ − 1` up to
/// `q + ½`, then `q`.
#[inline]
pub fn nearest_level(lambda: f32, q: u32) -> u32 {
    if lambda <= 0.5 {
        0
    } else if lambda <= q as f32 + 0.5 {
        ((lambda + 0.5).ceil() - 1.0) as u32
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
