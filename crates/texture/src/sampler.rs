//! Sampler state and the filters, with GPU (OpenGL 4.6 §8.14–8.15) semantics.
//!
//! Coordinates: `(s, t)` normalized, texel-space `u = s·w`, `v = t·h`; texel `(i, j)` covers
//! `[i, i+1) × [j, j+1)` with its centre at `(i + ½, j + ½)`.
//!
//! - NEAREST: `i = wrap(⌊u⌋)`.
//! - LINEAR: `i0 = wrap(⌊u − ½⌋)`, `i1 = wrap(⌊u − ½⌋ + 1)`, weights `α = frac(u − ½)`
//!   (and the same in `v`): the bilinear reconstruction of the course's "la reconstruction".
//! - Minification (λ > c) with a mip filter: the level(s) chosen by [`crate::lod`].
//! - Anisotropic: `N` probes at `λ = log2(P_max/N)` spread over the major axis at
//!   `−½ + k/(N + 1)`, `k = 1..N` (EXT_texture_filter_anisotropic), each probe filtered with
//!   the sampler's min/mip filters.
//! - NaN coordinates read as 0 in every filter (nearest did so through `floor_index`; the
//!   others now too, instead of returning NaN colours).
//! - EWA: Heckbert's elliptical weighted average with a Gaussian, after pbrt-v4
//!   `util/mipmap.cpp` (`MIPMap::Filter`/`MIPMap::EWA`): the ellipse axes are the two
//!   derivative vectors, the minor axis is stretched so that the eccentricity is at most
//!   `max_anisotropy`, the level is `log2` of the minor axis in texels, and the two nearest
//!   levels' EWA results are blended. A unit disk is added to the ellipse (`A += 1`, `C += 1`,
//!   Heckbert's reconstruction term) so magnification degrades to a small Gaussian.

use crate::lod::{self, LodParams};
use crate::mipmap::Level;
use crate::texel::{StoredTexel, Texel};
use crate::wrap::{WrapMode, floor_index, wrap_index};
use glam::{Vec2, Vec4};
use std::sync::OnceLock;

/// Reconstruction within one level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Filter {
    /// The texel containing the point (`GL_NEAREST`).
    Nearest,
    /// Bilinear between the four nearest texel centres (`GL_LINEAR`).
    #[default]
    Linear,
}

/// How minification uses the pyramid (the `_MIPMAP_` part of a GL min filter).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MipFilter {
    /// No mipmapping: minify on the base level (`GL_NEAREST` / `GL_LINEAR` min filters).
    None,
    /// The nearest level (`*_MIPMAP_NEAREST`).
    Nearest,
    /// Blend the two nearest levels (`*_MIPMAP_LINEAR`; with Linear: trilinear).
    #[default]
    Linear,
}

/// Footprint shape beyond GL's isotropic square.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Anisotropy {
    /// Isotropic (λ from ρ).
    #[default]
    Off,
    /// GL-style: up to `max` probes along the major axis.
    Probes {
        /// `TEXTURE_MAX_ANISOTROPY` (1 disables; GPUs cap at 16). Used clamped to
        /// `1..=`[`lod::MAX_ANISOTROPY`] (64).
        max: u32,
    },
    /// Elliptical weighted average (Gaussian), eccentricity clamped to `max` (pbrt's default 8).
    Ewa {
        /// Largest major/minor axis ratio before the minor axis is stretched; used clamped to
        /// `[1, `[`lod::MAX_ANISOTROPY`]`]` (NaN reads as 1).
        max: f32,
        /// Scale of the ellipse relative to the derivative vectors: 1 is pbrt's (the Gaussian
        /// `exp(−2r²)` reaches `r = 1` at ±1 pixel, σ = ½ px). Smaller scales sharpen and,
        /// below ~0.7 on the grazing-plane study, alias.
        scale: f32,
    },
}

/// The arithmetic of the linear filters: exact f32 (the reference, bit-identical across
/// entry points and storages), or llvmpipe's 8-bit fixed point, an explicit approximation.
///
/// [`FilterPrecision::Fixed8`] is what Mesa llvmpipe does for unorm8 textures on its AoS
/// path (`gallivm/lp_bld_sample_aos.c`: the texel-space coordinate is scaled by 256 and
/// rounded, "subtract 0.5 (add -128)", the weight is the low 8 bits and the texel index the
/// rest, "linear interpolation with 8.8 fixed point"; `lp_build_sample_mipmap`: the level
/// weight is `lod_fpart · 256` converted to an integer; `lp_bld_arit.c` `lp_build_lerp`:
/// `v0 + round((v1 − v0)·w / 256)` in 16-bit lanes, each lerp rounding to an 8-bit code).
/// 8 bits of sub-texel and of mipmap weight are twice Vulkan's minimum
/// (`subTexelPrecisionBits` and `mipmapPrecisionBits` must be at least 4, Vulkan 1.3
/// "Required Limits"), so it is a conformant filter.
///
/// Here it applies to RGBA8 (linear unorm) textures with the fast path's filters and wraps
/// (`GL_LINEAR` and `GL_LINEAR_MIPMAP_LINEAR`, repeat on power-of-two sides or
/// clamp-to-edge, no anisotropy), on the derivative lookups alike
/// ([`crate::Texture2D::sample`], [`crate::Texture2D::sample_quad`] and the
/// [`crate::BoundTexture`] single, quad and block lookups give the same bits); every other
/// texture and sampler, and the explicit-LOD and per-level lookups (`sample_lod`,
/// `sample_level`) and `sample_general`, filter exactly whatever this field says. SRGB8_ALPHA8 is excluded on purpose: its
/// colour channels must be decoded to linear before filtering (GL §8.24), and linear values
/// of sRGB codes need about 12 bits near black, so 8-bit lanes would filter the wrong
/// quantity or lose it. The f32 storage has nothing to gain.
///
/// Per level (`u = s·w`, `v = t·h` in texels, codes `c ∈ [0, 255]`):
/// `U = round(256·u) − 128`, `i = U >> 8`, `α = U & 255` (the same along t with `j`, `β`),
/// `lerp(x, y, w) = (x·(256 − w) + y·w + 128) >> 8`, the level value
/// `lerp(lerp(c₀₀, c₁₀, α), lerp(c₀₁, c₁₁, α), β)`; trilinear blends the two levels' codes
/// with `lerp(·, ·, round(256·frac λ))`; the result is the code's exact `c/255`. The error
/// against [`FilterPrecision::Exact`] is at most 3 codes per channel (derived and measured in
/// the tests of `crate::fast`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FilterPrecision {
    /// f32 arithmetic, the same operations as the general path (the default).
    #[default]
    Exact,
    /// 8-bit fixed-point weights in 16-bit integer lanes (llvmpipe's unorm8 filtering), for
    /// RGBA8 textures; see the type's documentation.
    Fixed8,
}

/// Sampler state: wrap modes, border, filters, anisotropy and LOD parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampler {
    /// Wrap along `s` (texel columns).
    pub wrap_s: WrapMode,
    /// Wrap along `t` (texel rows).
    pub wrap_t: WrapMode,
    /// Colour of [`WrapMode::ClampToBorder`] texels (linear RGBA).
    pub border: Vec4,
    /// Magnification filter.
    pub mag: Filter,
    /// Minification filter within a level.
    pub min: Filter,
    /// Use of the pyramid when minifying.
    pub mip: MipFilter,
    /// Anisotropic footprint handling.
    pub anisotropy: Anisotropy,
    /// λ bias and clamps.
    pub lod: LodParams,
    /// Arithmetic of the linear filters on RGBA8 textures (default exact).
    pub precision: FilterPrecision,
}

impl Default for Sampler {
    fn default() -> Self {
        Self::trilinear()
    }
}

impl Sampler {
    /// `GL_NEAREST` both ways, no mipmaps, repeat.
    pub fn nearest() -> Self {
        Self {
            wrap_s: WrapMode::Repeat,
            wrap_t: WrapMode::Repeat,
            border: Vec4::ZERO,
            mag: Filter::Nearest,
            min: Filter::Nearest,
            mip: MipFilter::None,
            anisotropy: Anisotropy::Off,
            lod: LodParams::default(),
            precision: FilterPrecision::Exact,
        }
    }
    /// `GL_LINEAR` both ways, no mipmaps.
    pub fn bilinear() -> Self {
        Self {
            mag: Filter::Linear,
            min: Filter::Linear,
            ..Self::nearest()
        }
    }
    /// `GL_LINEAR_MIPMAP_LINEAR` minification, `GL_LINEAR` magnification.
    pub fn trilinear() -> Self {
        Self {
            mip: MipFilter::Linear,
            ..Self::bilinear()
        }
    }
    /// Trilinear probes, at most `max` of them (clamped to `1..=`[`lod::MAX_ANISOTROPY`]).
    pub fn anisotropic(max: u32) -> Self {
        Self {
            anisotropy: Anisotropy::Probes {
                max: max.clamp(1, lod::MAX_ANISOTROPY),
            },
            ..Self::trilinear()
        }
    }
    /// pbrt-v4's EWA with eccentricity clamp `max` (clamped to `[1, `[`lod::MAX_ANISOTROPY`]`]`).
    pub fn ewa(max: f32) -> Self {
        Self {
            anisotropy: Anisotropy::Ewa {
                max: clamp_ewa_anisotropy(max),
                scale: 1.0,
            },
            ..Self::trilinear()
        }
    }

    /// The same sampler with the linear filters' arithmetic set (see [`FilterPrecision`]).
    pub fn with_precision(self, precision: FilterPrecision) -> Self {
        Self { precision, ..self }
    }

    /// The same sampler with both wrap modes set.
    pub fn with_wrap(self, wrap: WrapMode) -> Self {
        Self {
            wrap_s: wrap,
            wrap_t: wrap,
            ..self
        }
    }
    /// GL's minification/magnification switch-over point `c` (§8.15).
    #[inline]
    pub fn switch_over(&self) -> f32 {
        if self.mag == Filter::Linear && self.min == Filter::Nearest && self.mip != MipFilter::None
        {
            0.5
        } else {
            0.0
        }
    }
}

/// The EWA eccentricity bound actually used: `max` in `[1, MAX_ANISOTROPY]`, NaN as 1.
#[inline]
fn clamp_ewa_anisotropy(max: f32) -> f32 {
    if max >= 1.0 {
        max.min(lod::MAX_ANISOTROPY as f32)
    } else {
        1.0
    }
}

/// NaN texture coordinates read as 0, in every filter: `floor_index` already sends a NaN to
/// texel 0 for nearest lookups, and doing the same to the coordinate itself before any
/// arithmetic keeps the bilinear weights, the anisotropic probes and the EWA centre finite
/// (otherwise NaN colours). ±∞ are left alone: `floor_index` saturates them and the weights
/// are clamped.
#[inline]
pub(crate) fn nan_to_zero(st: Vec2) -> Vec2 {
    Vec2::select(st.is_nan_mask(), Vec2::ZERO, st)
}

/// Access to the levels of one image; level 0 never forces the pyramid to be built.
pub(crate) trait Levels<T: StoredTexel> {
    /// Base width and height.
    fn base_size(&self) -> (usize, usize);
    /// Level `d` (clamped to the last); builds the pyramid on first use when `d > 0`.
    fn level(&self, d: u32) -> Level<'_, T>;
    /// Index of the last level.
    fn last(&self) -> u32;
}

#[inline]
fn fetch<T: StoredTexel>(l: &Level<'_, T>, s: &Sampler, i: i32, j: i32) -> T::Value {
    match (
        wrap_index(s.wrap_s, i, l.width as i32),
        wrap_index(s.wrap_t, j, l.height as i32),
    ) {
        (Some(i), Some(j)) => l.get(i as usize, j as usize),
        _ => T::Value::from_vec4(s.border),
    }
}

/// Nearest or bilinear reconstruction of one level at `st`.
#[inline]
pub(crate) fn filter_level<T: StoredTexel>(
    l: &Level<'_, T>,
    s: &Sampler,
    st: Vec2,
    f: Filter,
) -> T::Value {
    let st = nan_to_zero(st);
    let u = st.x * l.width as f32;
    let v = st.y * l.height as f32;
    match f {
        Filter::Nearest => fetch(l, s, floor_index(u), floor_index(v)),
        Filter::Linear => {
            let (uu, vv) = (u - 0.5, v - 0.5);
            let (i0, j0) = (floor_index(uu), floor_index(vv));
            // The clamp keeps the weights convex for coordinates beyond the ±2^30 saturation.
            let a = (uu - i0 as f32).clamp(0.0, 1.0);
            let b = (vv - j0 as f32).clamp(0.0, 1.0);
            let t00 = fetch(l, s, i0, j0);
            let t10 = fetch(l, s, i0 + 1, j0);
            let t01 = fetch(l, s, i0, j0 + 1);
            let t11 = fetch(l, s, i0 + 1, j0 + 1);
            (t00 * (1.0 - a) + t10 * a) * (1.0 - b) + (t01 * (1.0 - a) + t11 * a) * b
        }
    }
}

/// The isotropic lookup at a given (already biased and clamped) λ.
pub(crate) fn filter_lambda<T: StoredTexel, L: Levels<T>>(
    img: &L,
    s: &Sampler,
    st: Vec2,
    lambda: f32,
) -> T::Value {
    if lambda <= s.switch_over() {
        return filter_level(&img.level(0), s, st, s.mag);
    }
    let q = img.last();
    match s.mip {
        MipFilter::None => filter_level(&img.level(0), s, st, s.min),
        MipFilter::Nearest => filter_level(&img.level(lod::nearest_level(lambda, q)), s, st, s.min),
        MipFilter::Linear => {
            let (d1, d2, f) = lod::linear_levels(lambda, q);
            let a = filter_level(&img.level(d1), s, st, s.min);
            if d2 == d1 || f == 0.0 {
                a
            } else {
                a * (1.0 - f) + filter_level(&img.level(d2), s, st, s.min) * f
            }
        }
    }
}

/// The full lookup with derivatives (GLSL `textureGrad`).
pub(crate) fn sample_grad<T: StoredTexel, L: Levels<T>>(
    img: &L,
    s: &Sampler,
    st: Vec2,
    dst_dx: Vec2,
    dst_dy: Vec2,
) -> T::Value {
    let st = nan_to_zero(st);
    let (w, h) = img.base_size();
    match s.anisotropy {
        Anisotropy::Off => filter_lambda(img, s, st, lod::lambda(dst_dx, dst_dy, w, h, &s.lod)),
        Anisotropy::Probes { max } => {
            // `n ≤ MAX_ANISOTROPY`: the probe loop is bounded whatever `max` says.
            let (n, lb) = lod::anisotropic_probes(dst_dx, dst_dy, w, h, max);
            let lambda = lod::apply_lod_params(lb, &s.lod);
            if n <= 1 {
                return filter_lambda(img, s, st, lambda);
            }
            let (px, py) = lod::footprint_lengths(dst_dx, dst_dy, w, h);
            let major = if px >= py { dst_dx } else { dst_dy };
            let inv = 1.0 / (n + 1) as f32;
            let mut acc = T::Value::ZERO;
            for k in 1..=n {
                let off = k as f32 * inv - 0.5;
                acc = acc + filter_lambda(img, s, st + major * off, lambda);
            }
            acc * (1.0 / n as f32)
        }
        Anisotropy::Ewa { max, scale } => ewa(img, s, st, dst_dx * scale, dst_dy * scale, max),
    }
}

/// pbrt's Gaussian weight table: `exp(−α r²) − exp(−α)`, α = 2, indexed by `r²·128`.
const EWA_LUT_SIZE: usize = 128;
fn ewa_lut() -> &'static [f32; EWA_LUT_SIZE] {
    static LUT: OnceLock<[f32; EWA_LUT_SIZE]> = OnceLock::new();
    LUT.get_or_init(|| {
        let alpha = 2.0f32;
        std::array::from_fn(|i| {
            let r2 = i as f32 / (EWA_LUT_SIZE - 1) as f32;
            (-alpha * r2).exp() - (-alpha).exp()
        })
    })
}

/// pbrt-v4 `MIPMap::Filter` for EWA; the lod bias and clamps apply to the chosen level.
fn ewa<T: StoredTexel, L: Levels<T>>(
    img: &L,
    s: &Sampler,
    st: Vec2,
    dst0: Vec2,
    dst1: Vec2,
    max_aniso: f32,
) -> T::Value {
    let (w, h) = img.base_size();
    let scale = Vec2::new(w as f32, h as f32);
    // Major axis first, lengths measured in level-0 texels.
    let (mut a0, mut a1) = (dst0, dst1);
    if (a0 * scale).length_squared() < (a1 * scale).length_squared() {
        std::mem::swap(&mut a0, &mut a1);
    }
    let longer = (a0 * scale).length();
    let mut shorter = (a1 * scale).length();
    let max_aniso = clamp_ewa_anisotropy(max_aniso);
    if shorter * max_aniso < longer && shorter > 0.0 {
        let k = longer / (shorter * max_aniso);
        a1 *= k;
        shorter *= k;
    }
    if shorter.is_nan() || shorter <= 0.0 || !longer.is_finite() {
        // A degenerate (or NaN) footprint: pbrt falls back to bilinear on the base level.
        return filter_level(&img.level(0), s, st, Filter::Linear);
    }
    let lambda = lod::apply_lod_params(shorter.log2(), &s.lod).max(0.0);
    let q = img.last();
    // pbrt: at or beyond the last level (the 1×1 one) the result is its single texel. This
    // also catches λ = ∞ (min_lod = max_lod = ∞), so the level indices below are < q and
    // cannot overflow (λ is never NaN: `apply_lod_params` and `max` both drop NaNs).
    if lambda >= q as f32 || lambda.is_nan() {
        return fetch(&img.level(q), s, 0, 0);
    }
    let il = lambda.floor();
    let f = lambda - il;
    let il = il as u32;
    let e0 = ewa_level(img, s, il, st, a0, a1);
    if f == 0.0 {
        return e0;
    }
    let e1 = ewa_level(img, s, il + 1, st, a0, a1);
    e0 * (1.0 - f) + e1 * f
}

/// pbrt-v4 `MIPMap::EWA` on one level.
fn ewa_level<T: StoredTexel, L: Levels<T>>(
    img: &L,
    s: &Sampler,
    level: u32,
    st: Vec2,
    d0: Vec2,
    d1: Vec2,
) -> T::Value {
    let l = img.level(level);
    let res = Vec2::new(l.width as f32, l.height as f32);
    let c = st * res - Vec2::splat(0.5);
    let (d0, d1) = (d0 * res, d1 * res);
    // Ellipse coefficients, normalized so that the ellipse is r² = 1.
    let mut a = d0.y * d0.y + d1.y * d1.y + 1.0;
    let mut b = -2.0 * (d0.x * d0.y + d1.x * d1.y);
    let mut cc = d0.x * d0.x + d1.x * d1.x + 1.0;
    let inv_f = 1.0 / (a * cc - b * b * 0.25);
    a *= inv_f;
    b *= inv_f;
    cc *= inv_f;
    // Bounding box of the ellipse in texel space.
    let det = -b * b + 4.0 * a * cc;
    let inv_det = 1.0 / det;
    let u_sqrt = (det * cc).max(0.0).sqrt();
    let v_sqrt = (a * det).max(0.0).sqrt();
    let s0 = floor_index((c.x - 2.0 * inv_det * u_sqrt).ceil());
    let s1 = floor_index(c.x + 2.0 * inv_det * u_sqrt);
    let t0 = floor_index((c.y - 2.0 * inv_det * v_sqrt).ceil());
    let t1 = floor_index(c.y + 2.0 * inv_det * v_sqrt);
    // The box holds ≈ 4·max_aniso texels at the level pbrt's rule picks; only a max_lod clamp
    // (or a NaN) can make it huge. Past 2^16 texels, fall back to trilinear at this level
    // rather than loop for seconds.
    let span = |a: i32, b: i32| (b as i64 - a as i64 + 1).max(0);
    if span(s0, s1) * span(t0, t1) > 1 << 16 {
        return filter_lambda(img, s, st, level as f32);
    }
    let lut = ewa_lut();
    let mut sum = T::Value::ZERO;
    let mut sum_w = 0.0f32;
    for it in t0..=t1 {
        let tt = it as f32 - c.y;
        for is in s0..=s1 {
            let ss = is as f32 - c.x;
            let r2 = a * ss * ss + b * ss * tt + cc * tt * tt;
            if r2 < 1.0 {
                let idx = ((r2 * EWA_LUT_SIZE as f32) as usize).min(EWA_LUT_SIZE - 1);
                let wgt = lut[idx];
                sum = sum + fetch(&l, s, is, it) * wgt;
                sum_w += wgt;
            }
        }
    }
    if sum_w > 0.0 {
        sum * (1.0 / sum_w)
    } else {
        // Unreachable for finite input (the +1 terms keep a unit disk inside the ellipse);
        // kept so that NaN footprints return a defined texel instead of 0/0.
        filter_level(&l, s, st, Filter::Linear)
    }
}
