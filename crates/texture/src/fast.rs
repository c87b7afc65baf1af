//! The fast path of the common isotropic lookups on RGBA textures (f32 texels, or 8-bit
//! RGBA8 / SRGB8_ALPHA8 texels): nearest, bilinear and trilinear (`GL_LINEAR_MIPMAP_LINEAR`)
//! with repeat on power-of-two sizes or clamp-to-edge on any size (sides up to 2^22), no
//! anisotropy. Everything else takes the general path.
//!
//! It computes exactly what the general path ([`crate::sampler`]) computes, the same IEEE
//! operations on the same values, so the results are **bit-identical** (the tests compare the
//! two on random, negative, huge, infinite and NaN coordinates and derivatives, for every
//! kind, wrap pair and LOD clamp, on power-of-two, odd, one-texel and one-row textures, for
//! each storage). What it saves:
//!
//! - the choice of path: a `Plan` (kind × wrap pair, 12 kernels, monomorphised again per
//!   stored texel type) made once per sampler by [`crate::Texture2D::bind`] (or per call by
//!   `Texture2D::sample`), so a lookup dispatches on one small integer instead of matching
//!   the sampler's enums per texel;
//! - the coordinate arithmetic in SSE lanes (glam `Vec4`): `[s, t, s, t]` of both trilinear
//!   levels for one lookup, or the four points of a quad; texel-space coordinates below 2^21
//!   (every ordinary one) take an exact "magic number" floor and integer wraps (repeat on a
//!   power of two is a mask, the Euclidean remainder without a division); larger or infinite
//!   ones fall back to an exact float-domain wrap of the ±2^30-clamped floor;
//! - nearest and bilinear without mipmaps skip λ entirely (with the same filter on both sides
//!   of the switch-over point, λ cannot change the result);
//! - the quad lookup ([`crate::BoundTexture::sample_quad`]) computes λ and the level choice
//!   once for a 2×2 pixel quad that shares its derivatives (as llvmpipe does), then does four
//!   lookups; λ itself ([`crate::lod::lambda`], shared with the general path) has no square
//!   root, division or libm call;
//! - the block lookup ([`crate::BoundTexture::sample_block`], a rasterizer's 4×4 block, SoA in
//!   and out) computes the four quads' λ together in SSE lanes (`lod::half_log2_rho4`, then
//!   the clamps and the level choice in lanes) before any texel work. When every quad reads
//!   the same levels (λ varies slowly across a block) and no pixel's footprint straddles a
//!   level's edge (1–2 blocks in a hundred on the bench pass), `block_rows` filters the block
//!   row by row, the lanes being the four pixels of a block row as the SoA input and output
//!   are laid out: one `LevelInfo` per level for all 16 pixels, the footprint's top-left
//!   texel index computed in lanes (`interior`: floor and wrap in integer lanes, the index in
//!   f32, exact below 2^24 texels) and its four texels read through one bounds-checked
//!   window, f32 texels blended per pixel (channels in the lanes) and transposed once per
//!   row, 8-bit texels decoded straight into pixel lanes and blended per channel. Otherwise
//!   each quad is filtered with its own levels and per-lane wraps (`block_k`), the same bits.
//!   Where the CPU has AVX2 the whole block lookup is compiled for it (`block_k_on`, behind
//!   `fixed::Isa`'s detection token): the same IEEE operations VEX-encoded (no FMA: AVX2
//!   alone has none and Rust never fuses), so the same bits (`fast_block_isas_agree`
//!   compares the two builds). Callgrind, the raster bench's f32 textured quad: lookup 140.3
//!   -> 117.4 instructions per pixel (draw 230.7 -> 207.4); its time did not move
//!   (`screen_pass f32_block`, best of 7, three alternations on the loaded machine:
//!   11.54–11.84 before, 11.57–11.95 after), so that pass is not bound by instruction count
//!   (the f32 pyramid is 21 MiB).
//!
//! [`FilterPrecision::Fixed8`] (RGBA8 only) replaces the f32 filter by llvmpipe's 8-bit fixed
//! point: `fixed_level` defines it per point; the block kernel (`block_rows_fixed`, module
//! `fixed`: SSE2, or AVX2 where the CPU has it) computes the same integers in 16-bit lanes,
//! two pixels' four channels per 128 bits, each lerp two `pmullw`, two adds and a shift (on
//! AVX2 four pixels per register, each lerp a subtract, a `pmulhrsw` and an add, the interior
//! footprints' texel pairs by `vpgatherdq`, the levels' lane constants made once per pyramid;
//! see the module's doc for the numbers: 75.3 -> 57.0 instructions per pixel this session);
//! the codes are handed over as they are (`run_block_codes`) or decoded exactly.
//!
//! 8-bit texels are read as bytes and decoded in registers, never level by level: unorm by
//! the division-free exact `b/255` of `unorm8x4` (`y = b·65793·2^-24` exactly, then one ulp
//! up by `y + y·1.5·2^-24`; all 256 codes are checked against the division), sRGB colour
//! through [`crate::texel::SRGB8_TO_LINEAR`]. Nothing allocates on the lookup paths.
//!
//! Measured (the bench's 1080p pass: 1024² checkerboard, `s ∈ [0, 2]`, `t ∈ [0, 1]`, trilinear,
//! λ ≈ 0.09 so both levels 0 and 1 are read, derivatives from each quad's own differences, in
//! the rasterizer's 4×4-block order; `examples/screen_pass.rs`, all variants interleaved in
//! one run, best of 7 runs of 5 passes, thread CPU time, one core of the 2-core machine,
//! load ≈ 4; instructions by `valgrind --tool=callgrind`, inclusive in the lookup entry point
//! over one pass):
//!
//! | storage | `sample_quad` ×4 per block | `sample_block` | instructions / pixel (quad, block) |
//! |---|---|---|---|
//! | RGBA f32 | 19.7 ns/pixel (51 Mpx/s) | 11.4 ns/pixel (88 Mpx/s) | 206, 139 |
//! | RGBA8 unorm | 25.0 ns/pixel (40 Mpx/s) | 16.4 ns/pixel (61 Mpx/s) | 270, 190 |
//! | SRGB8_ALPHA8 | 28.2 ns/pixel (35 Mpx/s) | 16.6 ns/pixel (60 Mpx/s) | 351, 229 |
//! | RGBA8, `Fixed8` | 43.1 ns/pixel (23 Mpx/s) | 11.5 ns/pixel (87 Mpx/s) | 478, 125 |
//!
//! (Before the row-by-row block, in the same runs: `sample_block` 16.6 ns/pixel for f32,
//! 21.1 for RGBA8, 21.9 for SRGB8; 204, 252 and 294 instructions per pixel. Two runs of each
//! build agreed within 0.4 ns. The quad lookups are unchanged; `Fixed8` per quad is the
//! per-point definition, scalar.) The lookups are bound by instruction throughput, not
//! memory: the f32 pyramid (21 MiB) streams once per frame, about 10 bytes per pixel, so the
//! 4× smaller 8-bit texels buy nothing here and their exact decoding (per texel and channel
//! a conversion and three exact operations, or a table load) costs more than f32's loads;
//! `Fixed8` filters the bytes without decoding them and lands at the f32 path's speed with
//! 10% fewer instructions. 8-bit storage can pay more where memory bandwidth or cache
//! capacity is the limit (many or large textures, both cores streaming), which this pass
//! does not measure.

use crate::lod::{self, LodParams};
use crate::mipmap::LevelInfo;
use crate::sampler::{
    Anisotropy, Filter, FilterPrecision, Levels, MipFilter, Sampler, nan_to_zero,
};
use crate::texel::{SRGB8_TO_LINEAR, Srgb8, StoredTexel, Unorm8};
use crate::texture::Image;
use crate::wrap::WrapMode;
use glam::{Vec2, Vec4};

mod fixed;
use fixed::block_rows_fixed;
pub(crate) use fixed::{LevelLanes, level_lanes};

/// A stored RGBA texel type the fast kernels read, decoding in registers: exactly
/// [`StoredTexel::decode`], a test compares the two on every code.
pub(crate) trait FastTexel: StoredTexel<Value = Vec4> {
    /// The decoded texel.
    fn texel(self) -> Vec4;
    /// Four decoded texels transposed: `[R, G, B, A]`, lane `k` from texel `k`.
    fn channels(t: [Self; 4]) -> [Vec4; 4];
    /// Whether the block lookup blends with pixels in the lanes (decoding straight into
    /// that layout) rather than channels (then transposing the four results): SoA pays for
    /// 8-bit texels, whose decoding can produce either layout, not for f32 ones, which
    /// would be transposed texel by texel.
    const SOA: bool;
    /// Whether [`FilterPrecision::Fixed8`] applies (RGBA8 linear unorm only).
    const FIXED8: bool = false;
    /// The texel's four bytes as a little-endian word, R lowest (8-bit storage; 0 for f32,
    /// which never takes the fixed-point kernels).
    #[inline(always)]
    fn word(self) -> u32 {
        0
    }
}

impl FastTexel for Vec4 {
    const SOA: bool = false;
    #[inline(always)]
    fn texel(self) -> Vec4 {
        self
    }
    #[inline(always)]
    fn channels(t: [Self; 4]) -> [Vec4; 4] {
        let m = glam::Mat4::from_cols(t[0], t[1], t[2], t[3]).transpose();
        [m.x_axis, m.y_axis, m.z_axis, m.w_axis]
    }
}

/// `b/255` correctly rounded, on four byte lanes, without a division: `y = b·65793·2^-24`
/// is exact (`b·65793 < 2^24`, then a power-of-two scaling), and `b/255 = y/(1 − 2^-24)`
/// exceeds `y` by `y·2^-24·(1 + 2^-24 + …)`, strictly more than half an ulp of `y` and less
/// than one: the correctly rounded quotient is the float after `y` (or 0 for `b = 0`).
/// `y + y·1.5·2^-24` lands there: the rounded product is in `[¾, 1½)` ulps of `y`, so the
/// rounded sum is `y` plus one ulp. (A test checks all 256 codes against the division.)
#[inline(always)]
fn unorm8x4(t: [u8; 4]) -> Vec4 {
    const SCALE: f32 = 65793.0 / 16_777_216.0;
    const NUDGE: f32 = 1.5 / 16_777_216.0;
    let y = Vec4::new(t[0] as f32, t[1] as f32, t[2] as f32, t[3] as f32) * SCALE;
    y + y * NUDGE
}

/// Byte `c` of four texels as integer-valued f32 lanes (shift and mask on the four texels
/// read as one 32-bit word each).
#[inline(always)]
fn byte_lanes(w: glam::UVec4, c: u32) -> Vec4 {
    ((w >> (8 * c)) & glam::UVec4::splat(255))
        .as_ivec4()
        .as_vec4()
}

/// [`unorm8x4`]'s exact `b/255` on integer-valued lanes `b ∈ [0, 255]`.
#[inline(always)]
fn unorm_lanes(b: Vec4) -> Vec4 {
    const SCALE: f32 = 65793.0 / 16_777_216.0;
    const NUDGE: f32 = 1.5 / 16_777_216.0;
    let y = b * SCALE;
    y + y * NUDGE
}

/// Four texels' bytes as one little-endian word each.
#[inline(always)]
fn words(t: [[u8; 4]; 4]) -> glam::UVec4 {
    glam::UVec4::new(
        u32::from_le_bytes(t[0]),
        u32::from_le_bytes(t[1]),
        u32::from_le_bytes(t[2]),
        u32::from_le_bytes(t[3]),
    )
}

impl FastTexel for Unorm8 {
    const SOA: bool = true;
    const FIXED8: bool = true;
    #[inline(always)]
    fn word(self) -> u32 {
        u32::from_le_bytes(self.0)
    }
    #[inline(always)]
    fn texel(self) -> Vec4 {
        unorm8x4(self.0)
    }
    #[inline(always)]
    fn channels(t: [Self; 4]) -> [Vec4; 4] {
        // Written out: `four` with a closure here stayed an out-of-line call per channel
        // (seen in callgrind).
        let w = words([t[0].0, t[1].0, t[2].0, t[3].0]);
        [
            unorm_lanes(byte_lanes(w, 0)),
            unorm_lanes(byte_lanes(w, 1)),
            unorm_lanes(byte_lanes(w, 2)),
            unorm_lanes(byte_lanes(w, 3)),
        ]
    }
}

impl FastTexel for Srgb8 {
    const SOA: bool = true;
    #[inline(always)]
    fn texel(self) -> Vec4 {
        let [r, g, b, a] = self.0;
        Vec4::new(
            SRGB8_TO_LINEAR[r as usize],
            SRGB8_TO_LINEAR[g as usize],
            SRGB8_TO_LINEAR[b as usize],
            unorm8x4([a, 0, 0, 0]).x,
        )
    }
    #[inline(always)]
    fn channels(t: [Self; 4]) -> [Vec4; 4] {
        let lut = |c: usize| {
            Vec4::new(
                SRGB8_TO_LINEAR[t[0].0[c] as usize],
                SRGB8_TO_LINEAR[t[1].0[c] as usize],
                SRGB8_TO_LINEAR[t[2].0[c] as usize],
                SRGB8_TO_LINEAR[t[3].0[c] as usize],
            )
        };
        let a = unorm_lanes(byte_lanes(words(t.map(|x| x.0)), 3));
        [lut(0), lut(1), lut(2), a]
    }
}

/// A wrap mode known at compile time.
trait Wrap {
    /// GL's wrap of texel index `i` on a level of `size` texels (never the border).
    fn wrap(i: i32, size: i32) -> i32;
    /// The same on four integer-valued f32 lanes `f` (`|f| ≤ 2^30`), for the indices `f` and
    /// `f + 1` of a bilinear footprint, exactly (every value involved is an integer of at most
    /// 31 bits whose exact result is representable, so each f32 operation is exact): returns
    /// `(wrap(f), wrap(f + 1))` as f32 lanes in `[0, size)`.
    fn wrap4(f: Vec4, size: Vec4, inv_size: Vec4) -> (Vec4, Vec4);
    /// Whether this is [`RepeatPow2`] (to skip a lane merge when both axes wrap alike).
    const REPEAT: bool;
}

/// `GL_REPEAT` on a power-of-two size: `i mod size` is `i & (size − 1)` in two's complement.
struct RepeatPow2;
impl Wrap for RepeatPow2 {
    const REPEAT: bool = true;
    #[inline(always)]
    fn wrap(i: i32, size: i32) -> i32 {
        i & (size - 1)
    }

    #[inline(always)]
    fn wrap4(f: Vec4, size: Vec4, inv_size: Vec4) -> (Vec4, Vec4) {
        // `f − ⌊f/size⌋·size`: `f·inv_size` is exact (a power-of-two scaling), so is the
        // floor, the product and the difference (an integer in [0, size)).
        let x0 = f - (f * inv_size).floor() * size;
        // `(f + 1) mod size` from x0 (f + 1 itself would round beyond 2^24).
        let x1 = x0 + Vec4::ONE;
        (x0, Vec4::select(x1.cmplt(size), x1, Vec4::ZERO))
    }
}

/// `GL_CLAMP_TO_EDGE`.
struct ClampEdge;
impl Wrap for ClampEdge {
    const REPEAT: bool = false;
    #[inline(always)]
    fn wrap(i: i32, size: i32) -> i32 {
        // `max` then `min` rather than `clamp`, whose `min ≤ max` assertion kept the callers
        // out of line (sizes are at least 1, so the result is the same).
        i.max(0).min(size - 1)
    }

    #[inline(always)]
    fn wrap4(f: Vec4, size: Vec4, _inv_size: Vec4) -> (Vec4, Vec4) {
        // `f + 1` rounds only for |f| > 2^24, where both clamps already saturate (sizes are
        // at most 2^22 on this path).
        let last = size - Vec4::ONE;
        (
            f.clamp(Vec4::ZERO, last),
            (f + Vec4::ONE).clamp(Vec4::ZERO, last),
        )
    }
}

/// Largest side the fast path takes: its wrapped indices go through the f32 "magic number"
/// conversion, exact for integers in `[0, 2^22)`.
const FAST_MAX_SIDE: usize = 1 << 22;

/// `[f(0), f(1), f(2), f(3)]`, written out: `std::array::from_fn` and `map` were left as
/// out-of-line calls per element in the hot loops (seen in callgrind).
#[inline(always)]
fn four<T>(mut f: impl FnMut(usize) -> T) -> [T; 4] {
    [f(0), f(1), f(2), f(3)]
}

/// Below this magnitude a texel-space coordinate takes the short path of [`floor_small`].
const SMALL: f32 = (1u32 << 21) as f32;

/// Whether every lane of `a` and `b` is below [`SMALL`] in magnitude (false for NaN).
#[inline(always)]
fn all_small(a: Vec4, b: Vec4) -> bool {
    a.abs().max(b.abs()).cmplt(Vec4::splat(SMALL)).all()
}

/// `⌊x⌋` of lanes with `|x| < 2^21`, as f32 and as i32: `x + 1.5·2^23` rounds x to the nearest
/// integer in the low mantissa bits (the sum lies in `[2^23, 2^24)`, where the ulp is 1), the
/// subtraction of `1.5·2^23` is exact, and one is taken off where rounding went up. The
/// integer is read from the bits of `⌊x⌋ + 1.5·2^23` (exact again). Equal to `floor_index`
/// (whose ±2^30 clamp does not act at these magnitudes).
#[inline(always)]
fn floor_small(x: Vec4) -> (Vec4, [i32; 4]) {
    const MAGIC: f32 = 12_582_912.0;
    let m = Vec4::splat(MAGIC);
    let t = (x + m) - m;
    let fl = t - Vec4::select(t.cmpgt(x), Vec4::ONE, Vec4::ZERO);
    let b = (fl + m).to_array();
    let i = four(|k| b[k].to_bits().wrapping_sub(MAGIC.to_bits()) as i32);
    (fl, i)
}

/// The integer in each lane of `v` (integer-valued, in `[0, 2^22)`): adding `1.5·2^23` puts
/// it in the low mantissa bits exactly, without the saturating conversion `as` compiles to.
#[inline(always)]
fn lane_indices(v: Vec4) -> [usize; 4] {
    const MAGIC: f32 = 12_582_912.0;
    let b = (v + Vec4::splat(MAGIC)).to_array();
    four(|k| (b[k].to_bits() - MAGIC.to_bits()) as usize)
}

/// Which fast lookup a sampler asks for.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Nearest,
    Bilinear,
    Trilinear,
}

/// The fast kind of `s` on a `w×h` image, or `None` when the general path must run.
#[inline]
fn kind(s: &Sampler) -> Option<Kind> {
    if s.anisotropy != Anisotropy::Off {
        return None;
    }
    match (s.mag, s.min, s.mip) {
        (Filter::Nearest, Filter::Nearest, MipFilter::None) => Some(Kind::Nearest),
        (Filter::Linear, Filter::Linear, MipFilter::None) => Some(Kind::Bilinear),
        (Filter::Linear, Filter::Linear, MipFilter::Linear) => Some(Kind::Trilinear),
        _ => None,
    }
}

/// Whether `mode` on a side of `n` texels has a fast wrap: `Some(true)` for repeat on a power of
/// two (every level is then a power of two too), `Some(false)` for clamp-to-edge.
#[inline]
fn fast_wrap(mode: WrapMode, n: usize) -> Option<bool> {
    match mode {
        WrapMode::Repeat if n.is_power_of_two() => Some(true),
        WrapMode::ClampToEdge => Some(false),
        _ => None,
    }
}

/// The general path's bilinear `filter_level` at four points at once: the coordinate
/// arithmetic (scaling, `⌊·⌋`, weights) runs in the four SSE lanes of a `Vec4`, lane `k`
/// doing exactly the scalar operations of point `k` (IEEE operations are the same in a lane
/// as in a scalar register), then the texel fetches and the blend are the scalar ones.
///
/// Coordinates below 2^21 take [`floor_small`] and integer wraps. Otherwise
/// `⌊clamp(x, ±2^30)⌋` by glam's exact SIMD floor equals `floor_index` (truncation with
/// correction) for every non-NaN `x`; `x` is never NaN here because the coordinates had
/// their NaNs replaced and sizes are finite and positive (`±∞·size − ½` stays `±∞`,
/// clamped).
#[inline(always)]
fn bilinear4<S: Wrap, T: Wrap, D: FastTexel>(
    data: &[D],
    l: LevelInfo,
    sx: Vec4,
    sy: Vec4,
) -> [Vec4; 4] {
    const LIM: f32 = (1u32 << 30) as f32;
    let (lo, hi) = (Vec4::splat(-LIM), Vec4::splat(LIM));
    let uu = sx * l.wf - Vec4::splat(0.5);
    let vv = sy * l.hf - Vec4::splat(0.5);
    if all_small(uu, vv) {
        // The common case: integer wraps on exact floors, and `uu − ⌊uu⌋ ∈ [0, 1)` needs no
        // clamp (the general path's clamp is the identity there).
        let (fu, iu) = floor_small(uu);
        let (fv, iv) = floor_small(vv);
        let a = (uu - fu).to_array();
        let b = (vv - fv).to_array();
        return [
            small_pixel::<S, T, _>(data, l, iu[0], iv[0], a[0], b[0]),
            small_pixel::<S, T, _>(data, l, iu[1], iv[1], a[1], b[1]),
            small_pixel::<S, T, _>(data, l, iu[2], iv[2], a[2], b[2]),
            small_pixel::<S, T, _>(data, l, iu[3], iv[3], a[3], b[3]),
        ];
    }
    let fu = uu.clamp(lo, hi).floor();
    let fv = vv.clamp(lo, hi).floor();
    let a = (uu - fu).clamp(Vec4::ZERO, Vec4::ONE).to_array();
    let b = (vv - fv).clamp(Vec4::ZERO, Vec4::ONE).to_array();
    let (x0, x1) = S::wrap4(fu, Vec4::splat(l.wf), Vec4::splat(l.inv_wf));
    let (y0, y1) = T::wrap4(fv, Vec4::splat(l.hf), Vec4::splat(l.inv_hf));
    let (x0, x1, y0, y1) = (
        lane_indices(x0),
        lane_indices(x1),
        lane_indices(y0),
        lane_indices(y1),
    );
    four(|k| blend(data, l, (x0[k], x1[k]), (y0[k], y1[k]), a[k], b[k]))
}

/// One pixel of [`bilinear4`]'s short path: wraps of the integer floors `i`, `j`, then the
/// blend (a named function: as a closure it stayed an out-of-line call per pixel).
#[inline(always)]
fn small_pixel<S: Wrap, T: Wrap, D: FastTexel>(
    data: &[D],
    l: LevelInfo,
    i: i32,
    j: i32,
    a: f32,
    b: f32,
) -> Vec4 {
    let x = (S::wrap(i, l.w) as usize, S::wrap(i + 1, l.w) as usize);
    let y = (T::wrap(j, l.h) as usize, T::wrap(j + 1, l.h) as usize);
    blend(data, l, x, y, a, b)
}

/// `(wrap(f), wrap(f + 1))` on lanes laid out `[s, t, s, t]`: `S` on lanes 0 and 2, `T` on
/// lanes 1 and 3.
#[inline(always)]
fn wrap_st<S: Wrap, T: Wrap>(f: Vec4, size: Vec4, inv: Vec4) -> (Vec4, Vec4) {
    let (s0, s1) = S::wrap4(f, size, inv);
    if S::REPEAT == T::REPEAT {
        return (s0, s1);
    }
    let (t0, t1) = T::wrap4(f, size, inv);
    let even = glam::BVec4A::new(true, false, true, false);
    (Vec4::select(even, s0, t0), Vec4::select(even, s1, t1))
}

/// The bilinear blend of the four texels at columns `x0, x1` and rows `y0, y1` of level `l`
/// with weights `a` (along s) and `b` (along t), as the general path writes it.
#[inline(always)]
fn blend<D: FastTexel>(
    data: &[D],
    l: LevelInfo,
    x: (usize, usize),
    y: (usize, usize),
    a: f32,
    b: f32,
) -> Vec4 {
    let w = l.w as usize;
    let (r0, r1) = (l.offset + y.0 * w, l.offset + y.1 * w);
    let (t00, t10, t01, t11) = (
        data[r0 + x.0].texel(),
        data[r0 + x.1].texel(),
        data[r1 + x.0].texel(),
        data[r1 + x.1].texel(),
    );
    (t00 * (1.0 - a) + t10 * a) * (1.0 - b) + (t01 * (1.0 - a) + t11 * a) * b
}

/// One trilinear lookup (levels `l1`, `l2`, weight `f` of `l2`; `f = 0` reads `l1` only) with
/// the coordinate arithmetic of both levels in the lanes `[s₁, t₁, s₂, t₂]` of one `Vec4`:
/// the same operations as the general path's `filter_level` per lane (see [`bilinear4`] for
/// the floors and the index conversion).
#[inline(always)]
fn trilinear1<S: Wrap, T: Wrap, D: FastTexel>(
    data: &[D],
    l1: LevelInfo,
    l2: LevelInfo,
    f: f32,
    st: Vec2,
) -> Vec4 {
    const LIM: f32 = (1u32 << 30) as f32;
    let size = Vec4::new(l1.wf, l1.hf, l2.wf, l2.hf);
    let inv = Vec4::new(l1.inv_wf, l1.inv_hf, l2.inv_wf, l2.inv_hf);
    let p = Vec4::new(st.x, st.y, st.x, st.y) * size - Vec4::splat(0.5);
    if all_small(p, p) {
        // As in `bilinear4`: integer wraps on exact floors.
        let (fl, i) = floor_small(p);
        let wt = (p - fl).to_array();
        let x1 = (
            S::wrap(i[0], l1.w) as usize,
            S::wrap(i[0] + 1, l1.w) as usize,
        );
        let y1 = (
            T::wrap(i[1], l1.h) as usize,
            T::wrap(i[1] + 1, l1.h) as usize,
        );
        let a = blend(data, l1, x1, y1, wt[0], wt[1]);
        if f == 0.0 {
            return a;
        }
        let x2 = (
            S::wrap(i[2], l2.w) as usize,
            S::wrap(i[2] + 1, l2.w) as usize,
        );
        let y2 = (
            T::wrap(i[3], l2.h) as usize,
            T::wrap(i[3] + 1, l2.h) as usize,
        );
        let b = blend(data, l2, x2, y2, wt[2], wt[3]);
        return a * (1.0 - f) + b * f;
    }
    let fl = p.clamp(Vec4::splat(-LIM), Vec4::splat(LIM)).floor();
    let wt = (p - fl).clamp(Vec4::ZERO, Vec4::ONE).to_array();
    let (w0, w1) = wrap_st::<S, T>(fl, size, inv);
    let (i0, i1) = (lane_indices(w0), lane_indices(w1));
    let a = blend(data, l1, (i0[0], i1[0]), (i0[1], i1[1]), wt[0], wt[1]);
    if f == 0.0 {
        a
    } else {
        let b = blend(data, l2, (i0[2], i1[2]), (i0[3], i1[3]), wt[2], wt[3]);
        a * (1.0 - f) + b * f
    }
}

/// The general path's nearest `filter_level`, both coordinates in SSE lanes (as in
/// [`trilinear1`], without the −½).
#[inline(always)]
fn nearest1<S: Wrap, T: Wrap, D: FastTexel>(data: &[D], l: LevelInfo, st: Vec2) -> Vec4 {
    const LIM: f32 = (1u32 << 30) as f32;
    let size = Vec4::new(l.wf, l.hf, l.wf, l.hf);
    let inv = Vec4::new(l.inv_wf, l.inv_hf, l.inv_wf, l.inv_hf);
    let p = Vec4::new(st.x, st.y, st.x, st.y) * size;
    let fl = p.clamp(Vec4::splat(-LIM), Vec4::splat(LIM)).floor();
    let i = lane_indices(wrap_st::<S, T>(fl, size, inv).0);
    data[l.offset + i[1] * l.w as usize + i[0]].texel()
}

/// What a trilinear lookup at λ reads (the general `filter_lambda` with mag = min = Linear,
/// mip = Linear): the block, the two levels and the weight of the second (0: the first only).
/// λ ≤ 0 (the switch-over point c is 0 for a linear magnification filter) is the base level,
/// which never builds the pyramid.
#[inline(always)]
fn trilinear_levels<D: FastTexel>(
    img: &Image<D>,
    lambda: f32,
) -> (&[D], LevelInfo, LevelInfo, f32) {
    if lambda <= 0.0 {
        let (data, l) = img.base();
        return (data, l, l, 0.0);
    }
    let (data, info) = img.chain().parts();
    let (d1, d2, f) = lod::linear_levels(lambda, (info.len() - 1) as u32);
    let (l1, l2) = (info[d1 as usize], info[d2 as usize]);
    (data, l1, l2, if d2 == d1 { 0.0 } else { f })
}

/// The s and t of four points as two lane vectors.
#[inline(always)]
fn lanes(st: [Vec2; 4]) -> (Vec4, Vec4) {
    (
        Vec4::new(st[0].x, st[1].x, st[2].x, st[3].x),
        Vec4::new(st[0].y, st[1].y, st[2].y, st[3].y),
    )
}

/// The pixels of the 2×2 quads of a row-major 4×4 block, quad by quad.
pub(crate) const BLOCK_QUADS: [[usize; 4]; 4] =
    [[0, 1, 4, 5], [2, 3, 6, 7], [8, 9, 12, 13], [10, 11, 14, 15]];

/// [`bilinear4`] with the colours in SoA form: `[R, G, B, A]`, lane `k` the colour of point
/// `k`. The coordinate arithmetic is [`bilinear4`]'s; the blend is its per-pixel blend with
/// the lanes being pixels instead of channels (the same IEEE operations on the same values
/// for every pixel and channel, so the same bits).
#[inline(always)]
fn bilinear4_soa<S: Wrap, T: Wrap, D: FastTexel>(
    data: &[D],
    l: LevelInfo,
    sx: Vec4,
    sy: Vec4,
) -> [Vec4; 4] {
    const LIM: f32 = (1u32 << 30) as f32;
    let uu = sx * l.wf - Vec4::splat(0.5);
    let vv = sy * l.hf - Vec4::splat(0.5);
    let w = l.w as usize;
    let (x0, x1, y0, y1, a, b);
    if all_small(uu, vv) {
        let (fu, iu) = floor_small(uu);
        let (fv, iv) = floor_small(vv);
        a = uu - fu;
        b = vv - fv;
        x0 = four(|k| S::wrap(iu[k], l.w) as usize);
        x1 = four(|k| S::wrap(iu[k] + 1, l.w) as usize);
        y0 = four(|k| l.offset + T::wrap(iv[k], l.h) as usize * w);
        y1 = four(|k| l.offset + T::wrap(iv[k] + 1, l.h) as usize * w);
    } else {
        let (lo, hi) = (Vec4::splat(-LIM), Vec4::splat(LIM));
        let fu = uu.clamp(lo, hi).floor();
        let fv = vv.clamp(lo, hi).floor();
        a = (uu - fu).clamp(Vec4::ZERO, Vec4::ONE);
        b = (vv - fv).clamp(Vec4::ZERO, Vec4::ONE);
        let (wx0, wx1) = S::wrap4(fu, Vec4::splat(l.wf), Vec4::splat(l.inv_wf));
        let (wy0, wy1) = T::wrap4(fv, Vec4::splat(l.hf), Vec4::splat(l.inv_hf));
        x0 = lane_indices(wx0);
        x1 = lane_indices(wx1);
        let (r0, r1) = (lane_indices(wy0), lane_indices(wy1));
        y0 = four(|k| l.offset + r0[k] * w);
        y1 = four(|k| l.offset + r1[k] * w);
    }
    let t00 = D::channels(four(|k| data[y0[k] + x0[k]]));
    let t10 = D::channels(four(|k| data[y0[k] + x1[k]]));
    let t01 = D::channels(four(|k| data[y1[k] + x0[k]]));
    let t11 = D::channels(four(|k| data[y1[k] + x1[k]]));
    let (oma, omb) = (Vec4::ONE - a, Vec4::ONE - b);
    four(|c| (t00[c] * oma + t10[c] * a) * omb + (t01[c] * oma + t11[c] * a) * b)
}

/// `⌊x⌋` of four lanes with `|x| < 2^21`, as f32 and as i32 lanes: truncation by the SSE2
/// conversion `cvttps2dq` (exact below 2^31), back by `cvtdq2ps` (exact below 2^24), and
/// one taken off where truncation went up (negative non-integers).
#[inline(always)]
fn floor_lanes(x: Vec4) -> (Vec4, wide::i32x4) {
    use wide::f32x4;
    let x = f32x4::new(x.to_array());
    let i = x.fast_trunc_int();
    let t = f32x4::from_i32x4(i);
    let up = t.simd_gt(x);
    let fl = t - (up & f32x4::ONE);
    // `up` is all ones (−1 as an integer) where truncation went up.
    let i = i + wide::bytemuck::cast::<f32x4, wide::i32x4>(up);
    (Vec4::from_array(fl.to_array()), i)
}

/// The bilinear footprints of four points on level `l` when none straddles the level's edge:
/// `x₀ = wrap(⌊u − ½⌋)` in `[0, w − 2]` and the same along t, for every lane. Then
/// `wrap(⌊u − ½⌋ + 1) = x₀ + 1` for both wraps (repeat on a power of two, clamp-to-edge),
/// and point `k`'s four texels are `i_k`, `i_k + 1`, `i_k + w`, `i_k + w + 1` of the level
/// (row-major from its first texel), `i_k` its top-left one. Returns the `i_k` and the weights `(a, b)`, exactly the general
/// path's (`|u − ½| < 2^21`: the floor is exact and `u − ½ − ⌊u − ½⌋ ∈ [0, 1)` needs no
/// clamp), or `None` when some lane is on an edge column or row (1 to 2 lanes in a thousand
/// on the bench's 1024² texture), large, infinite or NaN, or the level has more than 2^24
/// texels (the row-major index is computed in f32, exact below that), for the per-lane
/// kernels.
#[inline(always)]
fn interior<S: Wrap, T: Wrap>(l: LevelInfo, sx: Vec4, sy: Vec4) -> Option<([u32; 4], Vec4, Vec4)> {
    use wide::i32x4;
    let uu = sx * l.wf - Vec4::splat(0.5);
    let vv = sy * l.hf - Vec4::splat(0.5);
    // `w·h` rounded: at most 2^24 exactly when the true product is at most 2^24 + 1, whose
    // indices (< w·h) are all exact in f32.
    if !all_small(uu, vv) || l.wf * l.hf > 16_777_216.0 {
        return None;
    }
    let (fu, iu) = floor_lanes(uu);
    let (fv, iv) = floor_lanes(vv);
    // Repeat on a power of two is a mask; clamp-to-edge is the identity on interior lanes.
    let x0 = if S::REPEAT {
        iu & i32x4::splat(l.w - 1)
    } else {
        iu
    };
    let y0 = if T::REPEAT {
        iv & i32x4::splat(l.h - 1)
    } else {
        iv
    };
    let inside = x0.simd_gt(i32x4::splat(-1))
        & i32x4::splat(l.w - 1).simd_gt(x0)
        & y0.simd_gt(i32x4::splat(-1))
        & i32x4::splat(l.h - 1).simd_gt(y0);
    if !inside.all() {
        return None;
    }
    let (xf, yf) = (wide::f32x4::from_i32x4(x0), wide::f32x4::from_i32x4(y0));
    let i = (yf * wide::f32x4::splat(l.wf) + xf)
        .fast_trunc_int()
        .to_array();
    Some((i.map(|i| i as u32), uu - fu, vv - fv))
}

/// The 2×2 footprint at `i`, `i + 1`, `i + w`, `i + w + 1` of a level (`level` starts at its
/// first texel), as `(t00, t10, t01, t11)`: one bounds check for the four reads (the indices
/// are 32-bit, so `i + w + 2` cannot wrap and the window's length `w + 2` covers them).
#[inline(always)]
fn footprint<D: Copy>(level: &[D], w: u32, i: u32) -> (D, D, D, D) {
    let (i, w) = (i as usize, w as usize);
    let win = &level[i..i + w + 2];
    (win[0], win[1], win[w], win[w + 1])
}

/// [`bilinear4`] (colours per point, channels in the lanes) on an [`interior`] footprint of
/// a level starting at `level` (`w` texels wide).
#[inline(always)]
fn bilinear4_interior<D: FastTexel>(
    level: &[D],
    w: u32,
    i: [u32; 4],
    a: Vec4,
    b: Vec4,
) -> [Vec4; 4] {
    let (oma, omb) = (Vec4::ONE - a, Vec4::ONE - b);
    [
        interior_pixel(level, w, i[0], a.x, b.x, oma.x, omb.x),
        interior_pixel(level, w, i[1], a.y, b.y, oma.y, omb.y),
        interior_pixel(level, w, i[2], a.z, b.z, oma.z, omb.z),
        interior_pixel(level, w, i[3], a.w, b.w, oma.w, omb.w),
    ]
}

/// One point of [`bilinear4_interior`]: the general path's blend of its [`footprint`] (a
/// named function: as a closure it stayed an out-of-line call per point, seen in callgrind).
#[inline(always)]
fn interior_pixel<D: FastTexel>(
    level: &[D],
    w: u32,
    i: u32,
    a: f32,
    b: f32,
    oma: f32,
    omb: f32,
) -> Vec4 {
    let (t00, t10, t01, t11) = footprint(level, w, i);
    (t00.texel() * oma + t10.texel() * a) * omb + (t01.texel() * oma + t11.texel() * a) * b
}

/// [`bilinear4_soa`] (colours per channel, points in the lanes) on an [`interior`] footprint.
#[inline(always)]
fn bilinear4_soa_interior<D: FastTexel>(
    level: &[D],
    w: u32,
    i: [u32; 4],
    a: Vec4,
    b: Vec4,
) -> [Vec4; 4] {
    let p = [
        footprint(level, w, i[0]),
        footprint(level, w, i[1]),
        footprint(level, w, i[2]),
        footprint(level, w, i[3]),
    ];
    let t00 = D::channels([p[0].0, p[1].0, p[2].0, p[3].0]);
    let t10 = D::channels([p[0].1, p[1].1, p[2].1, p[3].1]);
    let t01 = D::channels([p[0].2, p[1].2, p[2].2, p[3].2]);
    let t11 = D::channels([p[0].3, p[1].3, p[2].3, p[3].3]);
    let (oma, omb) = (Vec4::ONE - a, Vec4::ONE - b);
    [
        (t00[0] * oma + t10[0] * a) * omb + (t01[0] * oma + t11[0] * a) * b,
        (t00[1] * oma + t10[1] * a) * omb + (t01[1] * oma + t11[1] * a) * b,
        (t00[2] * oma + t10[2] * a) * omb + (t01[2] * oma + t11[2] * a) * b,
        (t00[3] * oma + t10[3] * a) * omb + (t01[3] * oma + t11[3] * a) * b,
    ]
}

/// [`bilinear4`] with the [`interior`] shortcut.
#[inline(always)]
fn bilinear4_fast<S: Wrap, T: Wrap, D: FastTexel>(
    data: &[D],
    l: LevelInfo,
    sx: Vec4,
    sy: Vec4,
) -> [Vec4; 4] {
    match interior::<S, T>(l, sx, sy) {
        Some((i, a, b)) => bilinear4_interior(&data[l.offset..], l.w as u32, i, a, b),
        None => bilinear4::<S, T, D>(data, l, sx, sy),
    }
}

/// [`bilinear4_soa`] with the [`interior`] shortcut.
#[inline(always)]
fn bilinear4_soa_fast<S: Wrap, T: Wrap, D: FastTexel>(
    data: &[D],
    l: LevelInfo,
    sx: Vec4,
    sy: Vec4,
) -> [Vec4; 4] {
    match interior::<S, T>(l, sx, sy) {
        Some((i, a, b)) => bilinear4_soa_interior(&data[l.offset..], l.w as u32, i, a, b),
        None => bilinear4_soa::<S, T, D>(data, l, sx, sy),
    }
}

/// The trilinear block when every quad reads the same levels (the usual case: λ varies
/// slowly across a 4×4 block) and no pixel's footprint straddles a level's edge: the block
/// is then filtered row by row (lanes = the four pixels of a block row, as `s`, `t` and
/// `out` are laid out) with one [`LevelInfo`] per level for all 16 pixels, the
/// [`interior`] texel addressing and the trilinear weight of each pixel's quad in its lane.
/// The same IEEE operations on the same values per pixel as [`quad_colours`] (so the same
/// bits); returns `false`, having written nothing, when the block does not qualify.
#[inline(always)]
fn block_rows<S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    half_log2_rho: [f32; 4],
    s: &[f32; 16],
    t: &[f32; 16],
    mask: u16,
    out: &mut [[f32; 16]; 4],
) -> bool {
    let (base, l0) = img.base();
    let lambda = apply_lod4(Vec4::from_array(half_log2_rho), lod);
    // The levels: `la` for every quad, `lb` (the next one) where a quad's weight `f` is
    // not 0. λ ≤ 0 reads level 0 only, which is the base (see `block_k`).
    let (data, la, lb, f): (&[D], LevelInfo, Option<LevelInfo>, [f32; 4]);
    if lambda.cmple(Vec4::ZERO).all() {
        (data, la, lb, f) = (base, l0, None, [0.0; 4]);
    } else {
        let (block, info) = img.chain().parts();
        let (d, fl) = linear_levels4(lambda, (info.len() - 1) as u32);
        if d.iter().any(|&x| x != d[0]) {
            return false;
        }
        f = fl.to_array();
        data = block;
        la = info[d[0] as usize];
        // `f ≠ 0` only when `d < q` (`linear_levels` then reads `d + 1`).
        lb = if fl.cmpne(Vec4::ZERO).any() {
            Some(info[d[0] as usize + 1])
        } else {
            None
        };
    }
    let zero_nan = |v: Vec4| Vec4::select(v.is_nan_mask(), Vec4::ZERO, v);
    let (rs, rt) = (rows(s), rows(t));
    let (rs, rt) = (four(|r| zero_nan(rs[r])), four(|r| zero_nan(rt[r])));
    let fa = [
        interior::<S, T>(la, rs[0], rt[0]),
        interior::<S, T>(la, rs[1], rt[1]),
        interior::<S, T>(la, rs[2], rt[2]),
        interior::<S, T>(la, rs[3], rt[3]),
    ];
    let [Some(fa0), Some(fa1), Some(fa2), Some(fa3)] = fa else {
        return false;
    };
    let fb = match lb {
        None => None,
        Some(lb) => {
            let fb = [
                interior::<S, T>(lb, rs[0], rt[0]),
                interior::<S, T>(lb, rs[1], rt[1]),
                interior::<S, T>(lb, rs[2], rt[2]),
                interior::<S, T>(lb, rs[3], rt[3]),
            ];
            let [Some(b0), Some(b1), Some(b2), Some(b3)] = fb else {
                return false;
            };
            Some((&data[lb.offset..], lb.w as u32, [b0, b1, b2, b3]))
        }
    };
    let fa = [fa0, fa1, fa2, fa3];
    let (da, wa) = (&data[la.offset..], la.w as u32);
    // The quads' weights per row: row r's lanes are quads (r/2)·2 and (r/2)·2 + 1, two each.
    let f_rows = [
        Vec4::new(f[0], f[0], f[1], f[1]),
        Vec4::new(f[2], f[2], f[3], f[3]),
    ];
    let f_splat = four(|q| (f[q] == 0.0, Vec4::splat(1.0 - f[q]), Vec4::splat(f[q])));
    // Quads without an active pixel come out 0, as in `block_k`.
    let live = |q: usize| mask & (0x33 << QUAD_SHIFT[q]) != 0;
    let keep = [
        glam::BVec4A::new(live(0), live(0), live(1), live(1)),
        glam::BVec4A::new(live(2), live(2), live(3), live(3)),
    ];
    macro_rules! row {
        ($r:expr) => {{
            let (i, a, b) = fa[$r];
            let fr = f_rows[$r / 2];
            let c = if D::SOA {
                let ca = bilinear4_soa_interior(da, wa, i, a, b);
                match fb {
                    None => ca,
                    Some((db, wb, fb)) => {
                        let (i, a, b) = fb[$r];
                        let cb = bilinear4_soa_interior(db, wb, i, a, b);
                        let (omf, zero) = (Vec4::ONE - fr, fr.cmpeq(Vec4::ZERO));
                        four(|ch| Vec4::select(zero, ca[ch], ca[ch] * omf + cb[ch] * fr))
                    }
                }
            } else {
                let ca = bilinear4_interior(da, wa, i, a, b);
                let c = match fb {
                    None => ca,
                    Some((db, wb, fb)) => {
                        let (i, a, b) = fb[$r];
                        let cb = bilinear4_interior(db, wb, i, a, b);
                        // Two quads per row, their weights splatted once each.
                        let (q0, q1) = (f_splat[$r / 2 * 2], f_splat[$r / 2 * 2 + 1]);
                        [
                            lerp_level(ca[0], cb[0], q0),
                            lerp_level(ca[1], cb[1], q0),
                            lerp_level(ca[2], cb[2], q1),
                            lerp_level(ca[3], cb[3], q1),
                        ]
                    }
                };
                <Vec4 as FastTexel>::channels(c)
            };
            let k = keep[$r / 2];
            for (ch, o) in out.iter_mut().enumerate() {
                let v = if mask == u16::MAX {
                    c[ch]
                } else {
                    Vec4::select(k, c[ch], Vec4::ZERO)
                };
                v.write_to_slice(&mut o[4 * $r..4 * $r + 4]);
            }
        }};
    }
    row!(0);
    row!(1);
    row!(2);
    row!(3);
    true
}

/// [`lod::apply_lod_params`] on four lanes: the same value per lane (up to the sign of a
/// zero, which no level choice distinguishes). `maxps(c, x)` / `minps(c, x)` return `x` when
/// either is NaN, as `f32::max` / `min` drop a NaN clamp; a NaN λ takes the clamped 0.
#[inline(always)]
fn apply_lod4(half_log2_rho: Vec4, p: &LodParams) -> Vec4 {
    let biased = half_log2_rho + Vec4::splat(p.bias.clamp(-lod::MAX_LOD_BIAS, lod::MAX_LOD_BIAS));
    let clamped = Vec4::splat(p.max_lod).min(Vec4::splat(p.min_lod).max(biased));
    let nan = Vec4::splat(0.0f32.max(p.min_lod).min(p.max_lod));
    Vec4::select(biased.is_nan_mask(), nan, clamped)
}

/// [`lod::linear_levels`] of four non-NaN λ lanes, as the first level and the weight of the
/// next (0 where only the first is read, including λ ≤ 0 and λ ≥ q).
#[inline(always)]
fn linear_levels4(lambda: Vec4, q: u32) -> ([i32; 4], Vec4) {
    let l = lambda.max(Vec4::ZERO);
    let last = l.cmpge(Vec4::splat(q as f32));
    // `0 ≤ l < q ≤ 24` in the lanes that keep it: truncation is the floor.
    let d = wide::f32x4::new(l.to_array()).fast_trunc_int();
    let df = Vec4::from_array(wide::f32x4::from_i32x4(d).to_array());
    let d = d.to_array();
    let q = q as i32;
    let last_a = [last.test(0), last.test(1), last.test(2), last.test(3)];
    (
        [
            if last_a[0] { q } else { d[0] },
            if last_a[1] { q } else { d[1] },
            if last_a[2] { q } else { d[2] },
            if last_a[3] { q } else { d[3] },
        ],
        Vec4::select(last, Vec4::ZERO, l - df),
    )
}

/// The general path's level blend `a·(1 − f) + b·f`, or `a` alone for `f = 0`, with
/// `(f = 0, 1 − f, f)` splatted.
#[inline(always)]
fn lerp_level(a: Vec4, b: Vec4, (zero, omf, f): (bool, Vec4, Vec4)) -> Vec4 {
    if zero { a } else { a * omf + b * f }
}

/// [`quad_k`] for the four quads of a 4×4 block (row-major SoA coordinates, one derivative
/// pair per quad, quads without an active pixel in `mask` skipped and left 0), colours in
/// SoA form: per quad λ and the levels once, then [`bilinear4_soa`] on each level and the
/// trilinear blend on the channel lanes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block_k<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    s: &[f32; 16],
    t: &[f32; 16],
    dx: &[Vec2; 4],
    dy: &[Vec2; 4],
    mask: u16,
    out: &mut [[f32; 16]; 4],
) {
    let (base, l) = img.base();
    // Trilinear: the four quads' λ and levels first, as four independent chains the core can
    // overlap (per quad, this latency chain is what a lookup waits on before any address is
    // known). The block of the pyramid is used for every quad once any quad minifies: its
    // level 0 is a copy of the base, with the same `LevelInfo`, so the texels are the same.
    let mut levels = [(l, l, 0.0f32); 4];
    let mut data = base;
    if K == 2 {
        let hl = lod::half_log2_rho4(dx, dy, l.wf, l.hf);
        if block_rows::<S, T, D>(img, lod, hl, s, t, mask, out) {
            return;
        }
        let lambda = hl.map(|h| lod::apply_lod_params(h, lod));
        if lambda.iter().any(|&x| x > 0.0) {
            let (block, info) = img.chain().parts();
            let q_last = (info.len() - 1) as u32;
            data = block;
            levels = four(|q| {
                if lambda[q] <= 0.0 {
                    return (l, l, 0.0);
                }
                let (d1, d2, f) = lod::linear_levels(lambda[q], q_last);
                let (l1, l2) = (info[d1 as usize], info[d2 as usize]);
                (l1, l2, if d2 == d1 { 0.0 } else { f })
            });
        }
    }
    // Quad q's lanes [p0, p1, p4, p5] (offset by the quad's corner) from two rows of the
    // block: two loads and a shuffle, the pixel indices constant once `four` is unrolled.
    let (rs, rt) = (rows(s), rows(t));
    let zero_nan = |v: Vec4| Vec4::select(v.is_nan_mask(), Vec4::ZERO, v);
    // Written out per quad: as a closure called four times, the quad's work stayed an
    // out-of-line call (arguments and colours through memory), seen in the disassembly.
    macro_rules! quad {
        ($q:expr) => {
            if mask & (0x33 << QUAD_SHIFT[$q]) == 0 {
                [Vec4::ZERO; 4]
            } else {
                let sx = zero_nan(quad_lanes(&rs, $q));
                let sy = zero_nan(quad_lanes(&rt, $q));
                quad_colours::<K, S, T, D>(base, data, l, levels[$q], sx, sy)
            }
        };
    }
    let colours: [[Vec4; 4]; 4] = [quad!(0), quad!(1), quad!(2), quad!(3)];
    // Back to rows: row 2r + i is lanes (2i, 2i + 1) of quads 2r and 2r + 1.
    for (ch, o) in out.iter_mut().enumerate() {
        for r in 0..2 {
            let (a, b) = (colours[2 * r][ch], colours[2 * r + 1][ch]);
            o[8 * r..8 * r + 4].copy_from_slice(&[a.x, a.y, b.x, b.y]);
            o[8 * r + 4..8 * r + 8].copy_from_slice(&[a.z, a.w, b.z, b.w]);
        }
    }
}

/// [`block_k`] on instruction set `isa`: compiled with AVX2 where `isa` says the CPU has it
/// (the same IEEE operations, VEX-encoded: the same bits, `fast_block_isas_agree`), else the
/// baseline.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block_k_on<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    isa: fixed::Isa,
    img: &Image<D>,
    lod: &LodParams,
    s: &[f32; 16],
    t: &[f32; 16],
    dx: &[Vec2; 4],
    dy: &[Vec2; 4],
    mask: u16,
    out: &mut [[f32; 16]; 4],
) {
    match isa {
        #[cfg(target_arch = "x86_64")]
        fixed::Isa::Avx2(proof) => proof.block_k::<K, S, T, D>(img, lod, s, t, dx, dy, mask, out),
        fixed::Isa::Sse2 => block_k::<K, S, T, D>(img, lod, s, t, dx, dy, mask, out),
    }
}

/// [`block_k_on`] the best instruction set of this CPU.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block_k_best<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    s: &[f32; 16],
    t: &[f32; 16],
    dx: &[Vec2; 4],
    dy: &[Vec2; 4],
    mask: u16,
    out: &mut [[f32; 16]; 4],
) {
    block_k_on::<K, S, T, D>(fixed::Isa::detect(), img, lod, s, t, dx, dy, mask, out)
}

/// One quad of [`block_k`]: SoA colours of the points `sx`, `sy` (NaNs already zeroed), on
/// the base level (`K` 0, 1) or the quad's trilinear `levels` in `data`.
#[inline(always)]
fn quad_colours<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    base: &[D],
    data: &[D],
    l: LevelInfo,
    levels: (LevelInfo, LevelInfo, f32),
    sx: Vec4,
    sy: Vec4,
) -> [Vec4; 4] {
    match K {
        0 => {
            let v = four(|k| nearest1::<S, T, _>(base, l, Vec2::new(sx[k], sy[k])));
            <Vec4 as FastTexel>::channels(v)
        }
        1 if D::SOA => bilinear4_soa::<S, T, _>(base, l, sx, sy),
        1 => <Vec4 as FastTexel>::channels(bilinear4::<S, T, _>(base, l, sx, sy)),
        _ if !D::SOA => {
            let (l1, l2, f) = levels;
            let a = bilinear4_fast::<S, T, _>(data, l1, sx, sy);
            <Vec4 as FastTexel>::channels(if f == 0.0 {
                a
            } else {
                let b = bilinear4_fast::<S, T, _>(data, l2, sx, sy);
                four(|k| a[k] * (1.0 - f) + b[k] * f)
            })
        }
        _ => {
            let (l1, l2, f) = levels;
            let a = bilinear4_soa_fast::<S, T, _>(data, l1, sx, sy);
            if f == 0.0 {
                a
            } else {
                let b = bilinear4_soa_fast::<S, T, _>(data, l2, sx, sy);
                let (omf, f) = (Vec4::splat(1.0 - f), Vec4::splat(f));
                four(|ch| a[ch] * omf + b[ch] * f)
            }
        }
    }
}

/// Bit offset of quad `q`'s first pixel in a block mask (its pixels are that bit, the next,
/// and the same two one row (4 bits) below: the mask `0x33 << shift`).
const QUAD_SHIFT: [u32; 4] = [0, 2, 8, 10];

/// The four rows of a row-major 4×4 block.
#[inline(always)]
fn rows(v: &[f32; 16]) -> [Vec4; 4] {
    four(|r| Vec4::from_slice(&v[4 * r..4 * r + 4]))
}

/// Quad `q`'s lanes `[p0, p1, p4, p5]` (relative to its corner pixel) from the block's rows.
#[inline(always)]
fn quad_lanes(rows: &[Vec4; 4], q: usize) -> Vec4 {
    let (r, c) = (q / 2 * 2, q % 2 * 2);
    let (a, b) = (rows[r].to_array(), rows[r + 1].to_array());
    Vec4::new(a[c], a[c + 1], b[c], b[c + 1])
}

// The `FilterPrecision::Fixed8` kernels (RGBA8 storage): llvmpipe's 8-bit fixed point, see
// the type's documentation for the definition. `fixed_level` is the definition per point;
// the block kernel computes it in 16-bit lanes, the same integers, so every entry point
// gives the same bits (tested).

/// The clamp of `256·u` in [`fixed_coord`] (far from i32 overflow).
const FIXED_LIM: f32 = 1_073_741_824.0;

/// `U = round(256·u) − 128` for a texel-space coordinate `u = s·w` (not shifted by ½), the
/// rounding to nearest even (as `cvtps2dq` does), `256·u` clamped to ±2^30.
#[inline(always)]
fn fixed_coord(u: f32) -> i32 {
    round_even(u * 256.0) - 128
}

/// `x` (clamped to ±2^30) rounded to the nearest integer, ties to even: below 2^22 by the
/// exact "magic number" addition (`x + 1.5·2^23` lies where the ulp is 1, the sum rounds
/// `x` to even, the subtraction is exact), otherwise by `round_ties_even` (a libm call on
/// baseline x86-64, so kept off the common path).
#[inline(always)]
fn round_even(x: f32) -> i32 {
    const MAGIC: f32 = 12_582_912.0;
    if x.abs() < 4_194_304.0 {
        ((x + MAGIC) - MAGIC) as i32
    } else {
        x.clamp(-FIXED_LIM, FIXED_LIM).round_ties_even() as i32
    }
}

/// llvmpipe's lerp of 8-bit codes with an 8-bit weight `w ∈ [0, 256]`:
/// `(x·(256 − w) + y·w + 128) >> 8`, in `[0, 255]` (at most 65408 before the shift, so the
/// 16-bit lanes of the block kernel hold it).
#[inline(always)]
fn lerp8(x: i32, y: i32, w: i32) -> i32 {
    (x * (256 - w) + y * w + 128) >> 8
}

/// The level weight `round(256·f)` (`f ∈ [0, 1)`, ties to even).
#[inline(always)]
fn fixed_mip_weight(f: f32) -> i32 {
    round_even(f * 256.0)
}

/// One level's fixed-point bilinear lookup at `st` (NaNs already zeroed): the four channel
/// codes.
#[inline(always)]
fn fixed_level<S: Wrap, T: Wrap, D: FastTexel>(data: &[D], l: LevelInfo, st: Vec2) -> [i32; 4] {
    let (u, v) = (fixed_coord(st.x * l.wf), fixed_coord(st.y * l.hf));
    let (i, a, j, b) = (u >> 8, u & 255, v >> 8, v & 255);
    let w = l.w as usize;
    let (x0, x1) = (S::wrap(i, l.w) as usize, S::wrap(i + 1, l.w) as usize);
    let r0 = l.offset + T::wrap(j, l.h) as usize * w;
    let r1 = l.offset + T::wrap(j + 1, l.h) as usize * w;
    let t = [
        data[r0 + x0].word(),
        data[r0 + x1].word(),
        data[r1 + x0].word(),
        data[r1 + x1].word(),
    ];
    let c = |t: u32, k: usize| ((t >> (8 * k)) & 255) as i32;
    let ch = |k: usize| {
        let top = lerp8(c(t[0], k), c(t[1], k), a);
        lerp8(top, lerp8(c(t[2], k), c(t[3], k), a), b)
    };
    [ch(0), ch(1), ch(2), ch(3)]
}

/// The fixed-point lookup on levels `l1`, `l2` with weight `f` of `l2` (0: `l1` only), as
/// its four channel codes in one little-endian word (R in the low byte).
#[inline(always)]
fn fixed_codes<S: Wrap, T: Wrap, D: FastTexel>(
    data: &[D],
    (l1, l2, f): (LevelInfo, LevelInfo, f32),
    st: Vec2,
) -> u32 {
    let a = fixed_level::<S, T, D>(data, l1, st);
    let c = if f == 0.0 {
        a
    } else {
        let b = fixed_level::<S, T, D>(data, l2, st);
        let w = fixed_mip_weight(f);
        [
            lerp8(a[0], b[0], w),
            lerp8(a[1], b[1], w),
            lerp8(a[2], b[2], w),
            lerp8(a[3], b[3], w),
        ]
    };
    u32::from_le_bytes(c.map(|c| c as u8))
}

/// [`fixed_codes`] decoded: the exact `c/255` of each code.
#[inline(always)]
fn fixed_levels<S: Wrap, T: Wrap, D: FastTexel>(
    data: &[D],
    levels: (LevelInfo, LevelInfo, f32),
    st: Vec2,
) -> Vec4 {
    unorm8x4(fixed_codes::<S, T, D>(data, levels, st).to_le_bytes())
}

/// [`sample_k`] in fixed point (`K` 1 bilinear, 2 trilinear): the same λ and levels.
#[inline(always)]
fn fixed_sample_k<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    st: Vec2,
    dx: Vec2,
    dy: Vec2,
) -> Vec4 {
    let st = nan_to_zero(st);
    let (data, l) = img.base();
    if K == 1 {
        return fixed_levels::<S, T, D>(data, (l, l, 0.0), st);
    }
    let lambda = lod::lambda_sized(dx, dy, l.wf, l.hf, lod);
    let (data, l1, l2, f) = trilinear_levels(img, lambda);
    fixed_levels::<S, T, D>(data, (l1, l2, f), st)
}

/// [`quad_k`] in fixed point: λ and the levels once; the four points' codes
/// ([`fixed_codes`]).
#[inline(always)]
fn fixed_quad_codes_k<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    st: [Vec2; 4],
    dx: Vec2,
    dy: Vec2,
) -> [u32; 4] {
    let (data, l) = img.base();
    let (data, levels) = if K == 1 {
        (data, (l, l, 0.0))
    } else {
        let lambda = lod::lambda_sized(dx, dy, l.wf, l.hf, lod);
        let (data, l1, l2, f) = trilinear_levels(img, lambda);
        (data, (l1, l2, f))
    };
    let one = |p: Vec2| fixed_codes::<S, T, D>(data, levels, nan_to_zero(p));
    [one(st[0]), one(st[1]), one(st[2]), one(st[3])]
}

/// [`fixed_quad_codes_k`] decoded.
#[inline(always)]
fn fixed_quad_k<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    st: [Vec2; 4],
    dx: Vec2,
    dy: Vec2,
) -> [Vec4; 4] {
    fixed_quad_codes_k::<K, S, T, D>(img, lod, st, dx, dy).map(|w| unorm8x4(w.to_le_bytes()))
}

/// [`block_k`] in fixed point, as codes (one little-endian word per pixel, row-major; 0 for
/// the pixels of quads with no active pixel): the 16-bit lane kernel ([`block_rows_fixed`])
/// when the block qualifies, else [`fixed_quad_codes_k`] per active quad.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn fixed_block_codes_k<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    s: &[f32; 16],
    t: &[f32; 16],
    dx: &[Vec2; 4],
    dy: &[Vec2; 4],
    mask: u16,
    out: &mut [u32; 16],
) {
    if block_rows_fixed::<S, T, D>(img, lod, (K == 2).then_some((dx, dy)), s, t, mask, out) {
        return;
    }
    for (q, px) in BLOCK_QUADS.iter().enumerate() {
        let c = if mask & (0x33 << QUAD_SHIFT[q]) == 0 {
            [0; 4]
        } else {
            let st = [px[0], px[1], px[2], px[3]].map(|k| Vec2::new(s[k], t[k]));
            fixed_quad_codes_k::<K, S, T, D>(img, lod, st, dx[q], dy[q])
        };
        for (i, &k) in px.iter().enumerate() {
            out[k] = c[i];
        }
    }
}

/// [`fixed_block_codes_k`] decoded into four channel planes (the exact `c/255`; the zero
/// code of a skipped quad decodes to 0).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn fixed_block_k<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    s: &[f32; 16],
    t: &[f32; 16],
    dx: &[Vec2; 4],
    dy: &[Vec2; 4],
    mask: u16,
    out: &mut [[f32; 16]; 4],
) {
    let mut codes = [0u32; 16];
    fixed_block_codes_k::<K, S, T, D>(img, lod, s, t, dx, dy, mask, &mut codes);
    for r in 0..4 {
        let words = glam::UVec4::from_slice(&codes[4 * r..4 * r + 4]);
        for (ch, o) in out.iter_mut().enumerate() {
            unorm_lanes(byte_lanes(words, ch as u32)).write_to_slice(&mut o[4 * r..4 * r + 4]);
        }
    }
}

/// A resolved fast path: lookup kind and wrap pair, decided once per sampler and image
/// (by [`plan`]) so that a lookup only dispatches on one small integer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Plan(u8);

/// The fast path of `s` on `img` (see the module doc), or `None` when the general one runs.
#[inline]
pub(crate) fn plan<D: FastTexel>(img: &Image<D>, s: &Sampler) -> Option<Plan> {
    let k = kind(s)?;
    let (w, h) = img.base_size();
    if w > FAST_MAX_SIDE || h > FAST_MAX_SIDE {
        return None;
    }
    let (rs, rt) = (fast_wrap(s.wrap_s, w)?, fast_wrap(s.wrap_t, h)?);
    let k = match k {
        Kind::Nearest => 0,
        Kind::Bilinear => 1,
        Kind::Trilinear => 2,
    };
    // The fixed-point kernels: RGBA8 storage, linear filters (nearest has no weights).
    let fixed = D::FIXED8 && s.precision == FilterPrecision::Fixed8 && k != 0;
    Some(Plan(
        k * 4 + 2 * (rs as u8) + rt as u8 + if fixed { FIXED } else { 0 },
    ))
}

/// The [`Plan`] bit of the [`FilterPrecision::Fixed8`] kernels.
const FIXED: u8 = 16;

impl Plan {
    /// The kind and wrap pair without the precision bit.
    #[inline(always)]
    fn exact(self) -> Self {
        Plan(self.0 & (FIXED - 1))
    }
    /// Whether the lookups take the fixed-point kernels.
    #[inline(always)]
    fn fixed(self) -> bool {
        self.0 & FIXED != 0
    }
}

/// The lookup kind `K` (0 nearest, 1 bilinear, 2 trilinear), monomorphised on the wraps.
#[inline(always)]
fn sample_k<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    st: Vec2,
    dx: Vec2,
    dy: Vec2,
) -> Vec4 {
    let st = nan_to_zero(st);
    let (data, l) = img.base();
    match K {
        0 => nearest1::<S, T, _>(data, l, st),
        1 => trilinear1::<S, T, _>(data, l, l, 0.0, st),
        _ => {
            let lambda = lod::lambda_sized(dx, dy, l.wf, l.hf, lod);
            let (data, l1, l2, f) = trilinear_levels(img, lambda);
            trilinear1::<S, T, _>(data, l1, l2, f, st)
        }
    }
}

/// [`sample_k`] for the four points of a quad sharing derivatives: λ and the levels once, the
/// coordinates of the four points in the SSE lanes.
#[inline(always)]
fn quad_k<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    st: [Vec2; 4],
    dx: Vec2,
    dy: Vec2,
) -> [Vec4; 4] {
    let st = four(|k| nan_to_zero(st[k]));
    let (data, l) = img.base();
    match K {
        0 => four(|k| nearest1::<S, T, _>(data, l, st[k])),
        1 => {
            let (sx, sy) = lanes(st);
            bilinear4::<S, T, _>(data, l, sx, sy)
        }
        _ => {
            let lambda = lod::lambda_sized(dx, dy, l.wf, l.hf, lod);
            let (data, l1, l2, f) = trilinear_levels(img, lambda);
            let (sx, sy) = lanes(st);
            let a = bilinear4::<S, T, _>(data, l1, sx, sy);
            if f == 0.0 {
                a
            } else {
                let c = bilinear4::<S, T, _>(data, l2, sx, sy);
                four(|k| a[k] * (1.0 - f) + c[k] * f)
            }
        }
    }
}

/// Expands to the twelve monomorphised calls of a [`Plan`] (kind × wrap pair).
macro_rules! dispatch {
    ($plan:expr, $f:ident, $($arg:expr),*) => {
        match $plan.exact().0 {
            0 => $f::<0, ClampEdge, ClampEdge, _>($($arg),*),
            1 => $f::<0, ClampEdge, RepeatPow2, _>($($arg),*),
            2 => $f::<0, RepeatPow2, ClampEdge, _>($($arg),*),
            3 => $f::<0, RepeatPow2, RepeatPow2, _>($($arg),*),
            4 => $f::<1, ClampEdge, ClampEdge, _>($($arg),*),
            5 => $f::<1, ClampEdge, RepeatPow2, _>($($arg),*),
            6 => $f::<1, RepeatPow2, ClampEdge, _>($($arg),*),
            7 => $f::<1, RepeatPow2, RepeatPow2, _>($($arg),*),
            8 => $f::<2, ClampEdge, ClampEdge, _>($($arg),*),
            9 => $f::<2, ClampEdge, RepeatPow2, _>($($arg),*),
            10 => $f::<2, RepeatPow2, ClampEdge, _>($($arg),*),
            // `plan` builds codes 0..=11 only.
            _ => $f::<2, RepeatPow2, RepeatPow2, _>($($arg),*),
        }
    };
}

/// Expands to the eight monomorphised fixed-point calls of a [`Plan`] (bilinear or
/// trilinear × wrap pair; `plan` sets the fixed bit for those kinds only).
macro_rules! dispatch_fixed {
    ($plan:expr, $f:ident, $($arg:expr),*) => {
        match $plan.exact().0 {
            4 => $f::<1, ClampEdge, ClampEdge, _>($($arg),*),
            5 => $f::<1, ClampEdge, RepeatPow2, _>($($arg),*),
            6 => $f::<1, RepeatPow2, ClampEdge, _>($($arg),*),
            7 => $f::<1, RepeatPow2, RepeatPow2, _>($($arg),*),
            8 => $f::<2, ClampEdge, ClampEdge, _>($($arg),*),
            9 => $f::<2, ClampEdge, RepeatPow2, _>($($arg),*),
            10 => $f::<2, RepeatPow2, ClampEdge, _>($($arg),*),
            _ => $f::<2, RepeatPow2, RepeatPow2, _>($($arg),*),
        }
    };
}

/// One lookup along a plan made by [`plan`] for this image and sampler.
#[inline]
pub(crate) fn run<D: FastTexel>(
    p: Plan,
    img: &Image<D>,
    s: &Sampler,
    st: Vec2,
    dx: Vec2,
    dy: Vec2,
) -> Vec4 {
    if p.fixed() {
        return dispatch_fixed!(p, fixed_sample_k, img, &s.lod, st, dx, dy);
    }
    dispatch!(p, sample_k, img, &s.lod, st, dx, dy)
}

/// Four lookups of a quad sharing `dx`, `dy` along a plan made by [`plan`].
#[inline]
pub(crate) fn run_quad<D: FastTexel>(
    p: Plan,
    img: &Image<D>,
    s: &Sampler,
    st: [Vec2; 4],
    dx: Vec2,
    dy: Vec2,
) -> [Vec4; 4] {
    if p.fixed() {
        return dispatch_fixed!(p, fixed_quad_k, img, &s.lod, st, dx, dy);
    }
    dispatch!(p, quad_k, img, &s.lod, st, dx, dy)
}

/// An image the fast path reads, whatever its stored texel type (bound once by
/// [`crate::Texture2D::bind`]).
#[derive(Clone, Copy, Debug)]
pub(crate) enum FastImage<'a> {
    F32(&'a Image<Vec4>),
    Unorm8(&'a Image<Unorm8>),
    Srgb8(&'a Image<Srgb8>),
}

/// `$body` with `$img` bound to the [`FastImage`]'s typed image.
macro_rules! each_fast {
    ($fast:expr, $img:ident => $body:expr) => {
        match $fast {
            FastImage::F32($img) => $body,
            FastImage::Unorm8($img) => $body,
            FastImage::Srgb8($img) => $body,
        }
    };
}

impl FastImage<'_> {
    /// [`run`] on the typed image.
    #[inline]
    pub(crate) fn run(self, p: Plan, s: &Sampler, st: Vec2, dx: Vec2, dy: Vec2) -> Vec4 {
        each_fast!(self, img => run(p, img, s, st, dx, dy))
    }

    /// [`run_block`] on the typed image.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run_block(
        self,
        p: Plan,
        s: &Sampler,
        st: (&[f32; 16], &[f32; 16]),
        dx: &[Vec2; 4],
        dy: &[Vec2; 4],
        mask: u16,
        out: &mut [[f32; 16]; 4],
    ) {
        each_fast!(self, img => run_block(p, img, s, st, dx, dy, mask, out))
    }

    /// [`run_block_codes`] on the typed image.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run_block_codes(
        self,
        p: Plan,
        s: &Sampler,
        st: (&[f32; 16], &[f32; 16]),
        dx: &[Vec2; 4],
        dy: &[Vec2; 4],
        mask: u16,
    ) -> Option<[u32; 16]> {
        each_fast!(self, img => run_block_codes(p, img, s, st, dx, dy, mask))
    }

    /// [`run_quad`] on the typed image.
    #[inline]
    pub(crate) fn run_quad(
        self,
        p: Plan,
        s: &Sampler,
        st: [Vec2; 4],
        dx: Vec2,
        dy: Vec2,
    ) -> [Vec4; 4] {
        each_fast!(self, img => run_quad(p, img, s, st, dx, dy))
    }
}

/// A 4×4 block of lookups (four quads, see [`block_k`]) along a plan made by [`plan`].
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_block<D: FastTexel>(
    p: Plan,
    img: &Image<D>,
    s: &Sampler,
    st: (&[f32; 16], &[f32; 16]),
    dx: &[Vec2; 4],
    dy: &[Vec2; 4],
    mask: u16,
    out: &mut [[f32; 16]; 4],
) {
    if p.fixed() {
        return dispatch_fixed!(p, fixed_block_k, img, &s.lod, st.0, st.1, dx, dy, mask, out);
    }
    dispatch!(p, block_k_best, img, &s.lod, st.0, st.1, dx, dy, mask, out)
}

/// [`run_block`]'s codes on a fixed-point plan (the 8-bit filter of an RGBA8 image: every
/// result is a code), else `None`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_block_codes<D: FastTexel>(
    p: Plan,
    img: &Image<D>,
    s: &Sampler,
    st: (&[f32; 16], &[f32; 16]),
    dx: &[Vec2; 4],
    dy: &[Vec2; 4],
    mask: u16,
) -> Option<[u32; 16]> {
    if !p.fixed() {
        return None;
    }
    let mut out = [0u32; 16];
    dispatch_fixed!(
        p,
        fixed_block_codes_k,
        img,
        &s.lod,
        st.0,
        st.1,
        dx,
        dy,
        mask,
        &mut out
    );
    Some(out)
}

/// The fast lookup when `s` and the image allow one, else `None`.
#[inline]
pub(crate) fn sample<D: FastTexel>(
    img: &Image<D>,
    s: &Sampler,
    st: Vec2,
    dx: Vec2,
    dy: Vec2,
) -> Option<Vec4> {
    Some(run(plan(img, s)?, img, s, st, dx, dy))
}

/// [`sample`] for a 2×2 quad sharing `dx`, `dy`, else `None`.
#[inline]
pub(crate) fn sample_quad<D: FastTexel>(
    img: &Image<D>,
    s: &Sampler,
    st: [Vec2; 4],
    dx: Vec2,
    dy: Vec2,
) -> Option<[Vec4; 4]> {
    Some(run_quad(plan(img, s)?, img, s, st, dx, dy))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Texture2D;
    use crate::io::ColorSpace;
    use crate::lod::LodParams;
    use infographe_math::random::SplitMix64;

    fn random_texture(w: usize, h: usize, seed: u64) -> Texture2D {
        let mut rng = SplitMix64::new(seed);
        let texels = (0..w * h)
            .map(|_| {
                Vec4::new(
                    rng.next_f32(),
                    rng.next_f32(),
                    rng.next_f32(),
                    rng.next_f32(),
                )
            })
            .collect();
        Texture2D::from_rgba(w, h, texels).unwrap()
    }

    /// A coordinate from a mix of ordinary, edge, huge and non-finite values.
    fn coord(rng: &mut SplitMix64) -> f32 {
        match rng.next_u64() % 10 {
            0..=4 => rng.uniform_f32(-3.0, 3.0),
            5 => rng.uniform_f32(-1.0, 1.0) * 1e7,
            6 => [0.0, -0.0, 1.0, 0.5, 1.0 - f32::EPSILON][(rng.next_u64() % 5) as usize],
            7 => [1e30, -1e30, f32::MAX, f32::MIN_POSITIVE][(rng.next_u64() % 4) as usize],
            8 => [f32::INFINITY, f32::NEG_INFINITY, f32::NAN][(rng.next_u64() % 3) as usize],
            _ => (rng.next_u64() % 64) as f32 / 64.0,
        }
    }

    /// A derivative: magnitudes 2^-30 … 2^10 (every λ from deep magnification to past the last
    /// level), exact powers of two (integer λ), zeros and non-finite values.
    fn derivative(rng: &mut SplitMix64) -> Vec2 {
        let mut d = || match rng.next_u64() % 8 {
            0..=4 => (rng.signed() * 2f64.powf(rng.uniform(-30.0, 10.0))) as f32,
            5 => 2f32.powi((rng.next_u64() % 20) as i32 - 14),
            6 => 0.0,
            _ => [f32::INFINITY, f32::NAN, 1e30][(rng.next_u64() % 3) as usize],
        };
        Vec2::new(d(), d())
    }

    fn bits(v: Vec4) -> [u32; 4] {
        v.to_array().map(f32::to_bits)
    }

    fn samplers() -> Vec<Sampler> {
        let lods = [
            LodParams::default(),
            LodParams {
                bias: 1.5,
                min_lod: 0.25,
                max_lod: 3.5,
            },
            LodParams {
                bias: -2.0,
                min_lod: f32::NEG_INFINITY,
                max_lod: f32::NAN,
            },
        ];
        let wraps = [WrapMode::Repeat, WrapMode::ClampToEdge];
        let mut out = Vec::new();
        for base in [
            Sampler::nearest(),
            Sampler::bilinear(),
            Sampler::trilinear(),
        ] {
            for &ws in &wraps {
                for &wt in &wraps {
                    for &lod in &lods {
                        out.push(Sampler {
                            wrap_s: ws,
                            wrap_t: wt,
                            lod,
                            ..base
                        });
                    }
                }
            }
        }
        out
    }

    #[test]
    fn fast_path_bit_identical_to_general() {
        // Power-of-two (repeat and clamp take the fast path), non-power-of-two (only clamp
        // does), 1×1 and a one-row texture.
        for (w, h, seed) in [(64, 16, 1), (37, 20, 2), (1, 1, 3), (128, 1, 4)] {
            let tex = random_texture(w, h, seed);
            let img = tex.rgba_image().unwrap();
            let mut rng = SplitMix64::new(seed);
            let mut fast_hits = 0;
            for s in samplers() {
                for _ in 0..400 {
                    let st = Vec2::new(coord(&mut rng), coord(&mut rng));
                    let (dx, dy) = (derivative(&mut rng), derivative(&mut rng));
                    let general = tex.sample_general(&s, st, dx, dy);
                    match sample(img, &s, st, dx, dy) {
                        Some(v) => {
                            fast_hits += 1;
                            assert_eq!(bits(v), bits(general), "{w}×{h} {s:?} {st} {dx} {dy}");
                        }
                        None => {
                            // Only repeat on a non-power-of-two side may decline.
                            let np2 = (s.wrap_s == WrapMode::Repeat && !w.is_power_of_two())
                                || (s.wrap_t == WrapMode::Repeat && !h.is_power_of_two());
                            assert!(np2, "{w}×{h} {s:?} declined");
                        }
                    }
                    assert_eq!(bits(tex.sample(&s, st, dx, dy)), bits(general));
                    assert_eq!(bits(tex.bind(&s).sample(st, dx, dy)), bits(general));
                }
            }
            assert!(fast_hits > 0);
        }
    }

    #[test]
    fn fast_quad_equals_four_lookups() {
        let mut rng = SplitMix64::new(8);
        let mut samplers = samplers();
        // The general path behind the quad API too (mirrored repeat and anisotropy).
        samplers.push(Sampler::trilinear().with_wrap(WrapMode::MirroredRepeat));
        samplers.push(Sampler::anisotropic(4));
        // Power-of-two, non-power-of-two (clamp only on the fast path), one texel, one row.
        let textures = [(64, 32), (37, 20), (1, 1), (1, 16)].map(|(w, h)| random_texture(w, h, 7));
        for (tex, s) in textures
            .iter()
            .flat_map(|t| samplers.iter().map(move |s| (t, *s)))
        {
            for _ in 0..200 {
                let st = [(); 4].map(|_| Vec2::new(coord(&mut rng), coord(&mut rng)));
                let (dx, dy) = (derivative(&mut rng), derivative(&mut rng));
                let quad = tex.sample_quad(&s, st, dx, dy);
                let bound = tex.bind(&s).sample_quad(st, dx, dy);
                for k in 0..4 {
                    let one = tex.sample_general(&s, st[k], dx, dy);
                    assert_eq!(bits(quad[k]), bits(one), "{s:?} {st:?} {dx} {dy}");
                    assert_eq!(bits(bound[k]), bits(one), "{s:?} {st:?} {dx} {dy}");
                }
            }
        }
    }

    #[test]
    fn fast_block_equals_quads() {
        // Every kind, wrap pair and LOD clamp (plus general-path samplers), f32 and both 8-bit
        // storages, on power-of-two, odd, one-texel and one-row sizes: each quad of the block
        // equals `sample_quad` on its four pixels bit for bit, and quads without an active
        // pixel are 0. Coordinates and derivatives mix ordinary, huge and non-finite values,
        // and a quarter of the blocks are screen-like (neighbouring pixels, small steps), so
        // that the short path of the kernels runs as well as the long one.
        let mut rng = SplitMix64::new(31);
        let mut samplers = samplers();
        samplers.push(Sampler::trilinear().with_wrap(WrapMode::MirroredRepeat));
        samplers.push(Sampler::anisotropic(4));
        let mut textures = Vec::new();
        for (w, h) in [(64, 32), (37, 20), (1, 1), (1, 16)] {
            textures.push(random_texture(w, h, rng.next_u64()));
            for encoding in [ColorSpace::Linear, ColorSpace::Srgb] {
                textures.push(random_texture8(w, h, rng.next_u64(), encoding));
            }
        }
        let mut fast_blocks = 0;
        for tex in &textures {
            for s in &samplers {
                let b = tex.bind(s);
                for n in 0..40 {
                    let (st, dx, dy): ([Vec2; 16], [Vec2; 4], [Vec2; 4]) = if n % 4 == 0 {
                        let o = Vec2::new(rng.uniform_f32(-2.0, 2.0), rng.uniform_f32(-2.0, 2.0));
                        let step = Vec2::new(rng.uniform_f32(0.0, 0.2), rng.uniform_f32(0.0, 0.2));
                        let st = std::array::from_fn(|k| {
                            o + Vec2::new((k % 4) as f32 * step.x, (k / 4) as f32 * step.y)
                        });
                        let d = [Vec2::new(step.x, 0.0); 4];
                        (st, d, [Vec2::new(0.0, step.y); 4])
                    } else {
                        (
                            std::array::from_fn(|_| Vec2::new(coord(&mut rng), coord(&mut rng))),
                            std::array::from_fn(|_| derivative(&mut rng)),
                            std::array::from_fn(|_| derivative(&mut rng)),
                        )
                    };
                    let mask = match n % 3 {
                        0 => u16::MAX,
                        _ => rng.next_u64() as u16,
                    };
                    let (ss, ts) = (st.map(|p| p.x), st.map(|p| p.y));
                    let out = b.sample_block(&ss, &ts, &dx, &dy, mask);
                    fast_blocks += usize::from(b.is_fast());
                    for (q, px) in BLOCK_QUADS.iter().enumerate() {
                        let active = px.iter().any(|&k| mask & (1 << k) != 0);
                        let want = if active {
                            b.sample_quad(px.map(|k| st[k]), dx[q], dy[q])
                        } else {
                            [Vec4::ZERO; 4]
                        };
                        for (i, &k) in px.iter().enumerate() {
                            let got = Vec4::new(out[0][k], out[1][k], out[2][k], out[3][k]);
                            assert_eq!(
                                bits(got),
                                bits(want[i]),
                                "{:?} {s:?} quad {q} pixel {k} {st:?} {dx:?} {dy:?}",
                                tex.format()
                            );
                        }
                    }
                }
            }
        }
        assert!(fast_blocks > 0);
    }

    #[test]
    fn fast_lod_lanes_equal_scalar() {
        // `apply_lod4` and `linear_levels4` against `apply_lod_params` and `linear_levels`
        // lane by lane, for every LOD clamp of `samplers()` (including NaN and infinite
        // clamps) and λ_base from ordinary, integer, huge, infinite and NaN values: the same
        // first level, the same weight (0 where one level is read), the same λ ≤ 0 decision.
        let mut rng = SplitMix64::new(51);
        let lods: Vec<LodParams> = samplers().iter().map(|s| s.lod).collect();
        for p in &lods {
            for _ in 0..500 {
                let hl: [f32; 4] = std::array::from_fn(|_| match rng.next_u64() % 6 {
                    0..=2 => rng.uniform_f32(-20.0, 20.0),
                    3 => (rng.next_u64() % 30) as f32 - 10.0,
                    4 => {
                        [f32::INFINITY, f32::NEG_INFINITY, f32::NAN][(rng.next_u64() % 3) as usize]
                    }
                    _ => rng.uniform_f32(-1.0, 1.0) * 1e30,
                });
                let lanes = apply_lod4(Vec4::from_array(hl), p).to_array();
                for q in [0, 1, 5, 10] {
                    let (d, f) = linear_levels4(Vec4::from_array(lanes), q);
                    for k in 0..4 {
                        let lambda = lod::apply_lod_params(hl[k], p);
                        assert_eq!(lanes[k], lambda, "{p:?} {hl:?}");
                        assert_eq!(lanes[k] <= 0.0, lambda <= 0.0);
                        let (d1, d2, f1) = lod::linear_levels(lambda, q);
                        let want = if d2 == d1 { 0.0 } else { f1 };
                        assert_eq!((d[k] as u32, f[k]), (d1, want), "{p:?} {hl:?} q = {q}");
                    }
                    // The lane kernel's version: the same level and weights when the four
                    // first levels agree, else none.
                    let one = fixed::one_level4(Vec4::from_array(lanes), q);
                    if d.iter().all(|&x| x == d[0]) {
                        let (d0, f0) = one.unwrap();
                        assert_eq!(d0 as i32, d[0]);
                        assert_eq!(f0.to_array().map(f32::to_bits), bits(f));
                    } else {
                        assert!(one.is_none(), "{lanes:?} q = {q}");
                    }
                }
            }
        }
    }

    #[test]
    fn fast_block_rows_equals_quads() {
        // Screen-like blocks (neighbouring pixels, small steps: λ from about −3 to 2.5 on the
        // 256-texel side, so magnified, one-level and two-level blocks) on a power-of-two
        // texture in each storage, for every trilinear wrap pair and LOD clamp, full and
        // partial masks: the row-by-row block (`block_rows`, taken when every quad reads the
        // same levels away from the edges) equals `sample_quad` per quad bit for bit. Its
        // direct use on the f32 image is counted, so that the test cannot pass without it.
        let mut rng = SplitMix64::new(41);
        let mut textures = vec![random_texture(256, 128, rng.next_u64())];
        for encoding in [ColorSpace::Linear, ColorSpace::Srgb] {
            textures.push(random_texture8(256, 128, rng.next_u64(), encoding));
        }
        let trilinear: Vec<Sampler> = samplers()
            .into_iter()
            .filter(|s| s.mip == MipFilter::Linear)
            .collect();
        let mut rows_taken = 0;
        let mut blocks = 0;
        for tex in &textures {
            for s in &trilinear {
                let b = tex.bind(s);
                for n in 0..60 {
                    // Inside the texture along clamped axes (outside, every footprint is
                    // on the edge and takes the per-lane kernels, tested elsewhere).
                    let mut origin = |w: WrapMode| match w {
                        WrapMode::Repeat => rng.uniform_f32(-3.0, 3.0),
                        _ => rng.uniform_f32(0.02, 0.9),
                    };
                    let o = Vec2::new(origin(s.wrap_s), origin(s.wrap_t));
                    let step = Vec2::new(
                        2f32.powf(rng.uniform_f32(-11.0, -5.5)),
                        2f32.powf(rng.uniform_f32(-11.0, -5.5)),
                    );
                    let st: [Vec2; 16] = std::array::from_fn(|k| {
                        o + Vec2::new((k % 4) as f32 * step.x, (k / 4) as f32 * step.y)
                    });
                    // Each quad's own differences, as a rasterizer's coarse derivatives.
                    let dx: [Vec2; 4] =
                        std::array::from_fn(|q| st[BLOCK_QUADS[q][1]] - st[BLOCK_QUADS[q][0]]);
                    let dy: [Vec2; 4] =
                        std::array::from_fn(|q| st[BLOCK_QUADS[q][2]] - st[BLOCK_QUADS[q][0]]);
                    let mask = if n % 4 == 0 {
                        rng.next_u64() as u16
                    } else {
                        u16::MAX
                    };
                    let (ss, ts) = (st.map(|p| p.x), st.map(|p| p.y));
                    let out = b.sample_block(&ss, &ts, &dx, &dy, mask);
                    let mut direct = None;
                    if let Some(img) = tex.rgba_image() {
                        let (_, l) = img.base();
                        let hl = lod::half_log2_rho4(&dx, &dy, l.wf, l.hf);
                        let mut o = [[0.0f32; 16]; 4];
                        let taken = match (s.wrap_s, s.wrap_t) {
                            (WrapMode::Repeat, WrapMode::Repeat) => {
                                block_rows::<RepeatPow2, RepeatPow2, _>(
                                    img, &s.lod, hl, &ss, &ts, mask, &mut o,
                                )
                            }
                            (WrapMode::Repeat, _) => block_rows::<RepeatPow2, ClampEdge, _>(
                                img, &s.lod, hl, &ss, &ts, mask, &mut o,
                            ),
                            (_, WrapMode::Repeat) => block_rows::<ClampEdge, RepeatPow2, _>(
                                img, &s.lod, hl, &ss, &ts, mask, &mut o,
                            ),
                            _ => block_rows::<ClampEdge, ClampEdge, _>(
                                img, &s.lod, hl, &ss, &ts, mask, &mut o,
                            ),
                        };
                        blocks += 1;
                        if taken {
                            rows_taken += 1;
                            direct = Some(o);
                        }
                    }
                    for (q, px) in BLOCK_QUADS.iter().enumerate() {
                        let active = px.iter().any(|&k| mask & (1 << k) != 0);
                        let want = if active {
                            b.sample_quad(px.map(|k| st[k]), dx[q], dy[q])
                        } else {
                            [Vec4::ZERO; 4]
                        };
                        for (i, &k) in px.iter().enumerate() {
                            let got = Vec4::new(out[0][k], out[1][k], out[2][k], out[3][k]);
                            let what =
                                format!("{:?} {s:?} quad {q} pixel {k} {st:?}", tex.format());
                            assert_eq!(bits(got), bits(want[i]), "{what}");
                            if let Some(o) = direct {
                                let d = Vec4::new(o[0][k], o[1][k], o[2][k], o[3][k]);
                                assert_eq!(bits(d), bits(want[i]), "rows {what}");
                            }
                        }
                    }
                }
            }
        }
        // Most of these blocks qualify (the others straddle an edge or a level change).
        assert!(rows_taken * 4 > blocks * 3, "{rows_taken} of {blocks}");
    }

    /// [`block_k_on`] on every instruction set this CPU runs, for one image: the first
    /// result, after checking that the others have the same bits.
    #[allow(clippy::too_many_arguments)]
    fn block_on_every_isa<D: FastTexel>(
        img: &Image<D>,
        s: &Sampler,
        st: &[Vec2; 16],
        dx: &[Vec2; 4],
        dy: &[Vec2; 4],
        mask: u16,
    ) -> Option<[[f32; 16]; 4]> {
        let p = plan(img, s)?;
        let (ss, ts) = (st.map(|p| p.x), st.map(|p| p.y));
        let mut first: Option<[[f32; 16]; 4]> = None;
        for isa in fixed::Isa::available() {
            let mut o = [[0.0f32; 16]; 4];
            dispatch!(
                p, block_k_on, isa, img, &s.lod, &ss, &ts, dx, dy, mask, &mut o
            );
            match first {
                None => first = Some(o),
                Some(f) => {
                    let b = |o: [[f32; 16]; 4]| o.map(|c| c.map(f32::to_bits));
                    assert_eq!(b(o), b(f), "{isa:?} {s:?} {st:?} {dx:?} {dy:?} {mask:#x}");
                }
            }
        }
        first
    }

    #[test]
    fn fast_block_isas_agree() {
        // The exact block lookup compiled for each instruction set (SSE2 and, where the CPU
        // has it, AVX2) gives the same bits: every fast kind, wrap pair and LOD clamp, f32 and
        // RGBA8 storage, power-of-two, odd, one-texel and one-column sizes, screen-like blocks
        // (one-level, two-level and level-straddling, on and off the edges) and random ones
        // (huge, infinite, NaN coordinates and derivatives), full and partial masks.
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            assert_eq!(fixed::Isa::available().len(), 2);
        }
        let mut rng = SplitMix64::new(57);
        let mut compared = 0;
        for (w, h) in [(256, 128), (37, 20), (1, 1), (1, 16)] {
            let f = random_texture(w, h, rng.next_u64());
            let u8 = random_texture8(w, h, rng.next_u64(), ColorSpace::Linear);
            for s in &samplers() {
                for n in 0..24 {
                    let (st, dx, dy): ([Vec2; 16], [Vec2; 4], [Vec2; 4]) = if n % 3 == 2 {
                        (
                            std::array::from_fn(|_| Vec2::new(coord(&mut rng), coord(&mut rng))),
                            std::array::from_fn(|_| derivative(&mut rng)),
                            std::array::from_fn(|_| derivative(&mut rng)),
                        )
                    } else {
                        let o = Vec2::new(rng.uniform_f32(-1.5, 2.5), rng.uniform_f32(-1.5, 2.5));
                        let step = |rng: &mut SplitMix64| 2f32.powf(rng.uniform_f32(-11.0, -3.0));
                        screen_block(o, Vec2::new(step(&mut rng), step(&mut rng)))
                    };
                    let mask = if n % 4 == 0 {
                        rng.next_u64() as u16
                    } else {
                        u16::MAX
                    };
                    let a = block_on_every_isa(f.rgba_image().unwrap(), s, &st, &dx, &dy, mask);
                    let b = block_on_every_isa(u8.unorm8_image().unwrap(), s, &st, &dx, &dy, mask);
                    compared += usize::from(a.is_some()) + usize::from(b.is_some());
                }
            }
        }
        // Measured: 5616 blocks compared (two storages; the general-path samplers have no
        // plan).
        assert!(compared > 4000, "{compared}");
    }

    /// The fixed-point samplers: bilinear and trilinear, every fast wrap pair and LOD clamp.
    fn fixed_samplers() -> Vec<Sampler> {
        samplers()
            .into_iter()
            .filter(|s| s.min == Filter::Linear)
            .map(|s| s.with_precision(FilterPrecision::Fixed8))
            .collect()
    }

    /// A screen-like block: origin `o`, steps `step`, each quad's own differences as its
    /// derivatives.
    fn screen_block(o: Vec2, step: Vec2) -> ([Vec2; 16], [Vec2; 4], [Vec2; 4]) {
        let st: [Vec2; 16] = std::array::from_fn(|k| {
            o + Vec2::new((k % 4) as f32 * step.x, (k / 4) as f32 * step.y)
        });
        let dx = std::array::from_fn(|q| st[BLOCK_QUADS[q][1]] - st[BLOCK_QUADS[q][0]]);
        let dy = std::array::from_fn(|q| st[BLOCK_QUADS[q][2]] - st[BLOCK_QUADS[q][0]]);
        (st, dx, dy)
    }

    #[test]
    fn fast_fixed8_entry_points_agree() {
        // Fixed8 on RGBA8: `sample`, `sample_quad`, `sample_block` (through the 16-bit lane
        // kernel where the block qualifies, counted by calling it directly) give the same
        // bits, on power-of-two, odd, one-texel and one-row sizes, with random and
        // screen-like blocks; on SRGB8 and f32 storage Fixed8 changes nothing.
        let mut rng = SplitMix64::new(61);
        let mut lane_kernel = 0;
        for (w, h) in [(256, 128), (64, 16), (37, 20), (1, 1), (128, 1)] {
            let tex = random_texture8(w, h, rng.next_u64(), ColorSpace::Linear);
            for s in &fixed_samplers() {
                let b = tex.bind(s);
                for n in 0..40 {
                    let (st, dx, dy) = if n % 2 == 0 {
                        let mut origin = |w: WrapMode| match w {
                            WrapMode::Repeat => rng.uniform_f32(-3.0, 3.0),
                            _ => rng.uniform_f32(0.02, 0.9),
                        };
                        let o = Vec2::new(origin(s.wrap_s), origin(s.wrap_t));
                        let step = Vec2::new(
                            2f32.powf(rng.uniform_f32(-11.0, -4.0)),
                            2f32.powf(rng.uniform_f32(-11.0, -4.0)),
                        );
                        screen_block(o, step)
                    } else {
                        (
                            std::array::from_fn(|_| Vec2::new(coord(&mut rng), coord(&mut rng))),
                            std::array::from_fn(|_| derivative(&mut rng)),
                            std::array::from_fn(|_| derivative(&mut rng)),
                        )
                    };
                    let mask = if n % 5 == 0 {
                        rng.next_u64() as u16
                    } else {
                        u16::MAX
                    };
                    let (ss, ts) = (st.map(|p| p.x), st.map(|p| p.y));
                    let out = b.sample_block(&ss, &ts, &dx, &dy, mask);
                    let codes = b.sample_block_rgba8(&ss, &ts, &dx, &dy, mask);
                    // Every fast fixed-point lookup has codes (the general path, taken by
                    // Repeat on a non-power-of-two side, has none).
                    assert_eq!(codes.is_some(), b.is_fast(), "{w}×{h} {s:?}");
                    let img = tex.unorm8_image().unwrap();
                    let hl = (s.mip == MipFilter::Linear).then_some((&dx, &dy));
                    let mut o = [0u32; 16];
                    // (Repeat on a non-power-of-two side is the general path, exact.)
                    let direct = b.is_fast()
                        && match (s.wrap_s, s.wrap_t) {
                            (WrapMode::Repeat, WrapMode::Repeat) => {
                                block_rows_fixed::<RepeatPow2, RepeatPow2, _>(
                                    img, &s.lod, hl, &ss, &ts, mask, &mut o,
                                )
                            }
                            (WrapMode::Repeat, _) => block_rows_fixed::<RepeatPow2, ClampEdge, _>(
                                img, &s.lod, hl, &ss, &ts, mask, &mut o,
                            ),
                            (_, WrapMode::Repeat) => block_rows_fixed::<ClampEdge, RepeatPow2, _>(
                                img, &s.lod, hl, &ss, &ts, mask, &mut o,
                            ),
                            _ => block_rows_fixed::<ClampEdge, ClampEdge, _>(
                                img, &s.lod, hl, &ss, &ts, mask, &mut o,
                            ),
                        };
                    lane_kernel += usize::from(direct);
                    for (q, px) in BLOCK_QUADS.iter().enumerate() {
                        let active = px.iter().any(|&k| mask & (1 << k) != 0);
                        let quad = b.sample_quad(px.map(|k| st[k]), dx[q], dy[q]);
                        for (i, &k) in px.iter().enumerate() {
                            let what =
                                format!("{w}×{h} {s:?} quad {q} pixel {k} {st:?} {dx:?} {dy:?}");
                            let one = b.sample(st[k], dx[q], dy[q]);
                            assert_eq!(bits(quad[i]), bits(one), "{what}");
                            assert_eq!(bits(tex.sample(s, st[k], dx[q], dy[q])), bits(one));
                            let want = if active { one } else { Vec4::ZERO };
                            let got = Vec4::new(out[0][k], out[1][k], out[2][k], out[3][k]);
                            assert_eq!(bits(got), bits(want), "block {what}");
                            let decode = |w: u32| unorm8x4(w.to_le_bytes());
                            if let Some(c) = codes {
                                assert_eq!(bits(decode(c[k])), bits(want), "codes {what}");
                            }
                            if direct {
                                assert_eq!(bits(decode(o[k])), bits(want), "lanes {what}");
                            }
                        }
                    }
                }
            }
        }
        // 2041 of the 4800 blocks (the screen-like ones on the fast sizes, edges included)
        // take it.
        assert!(lane_kernel > 1500, "{lane_kernel}");
        // The exact filter has no codes.
        let linear8 = random_texture8(64, 16, 5, ColorSpace::Linear);
        let (zero, d) = ([0.0; 16], [Vec2::ZERO; 4]);
        for s in &samplers() {
            assert_eq!(
                linear8.bind(s).sample_block_rgba8(&zero, &zero, &d, &d, 1),
                None
            );
        }
        // Other storages ignore the knob.
        let f = random_texture(64, 16, 3);
        let srgb = random_texture8(64, 16, 4, ColorSpace::Srgb);
        for tex in [&f, &srgb] {
            for s in &fixed_samplers() {
                let exact = Sampler {
                    precision: FilterPrecision::Exact,
                    ..*s
                };
                assert_eq!(
                    tex.bind(s).sample_block_rgba8(&zero, &zero, &d, &d, 1),
                    None
                );
                for _ in 0..50 {
                    let st = Vec2::new(coord(&mut rng), coord(&mut rng));
                    let (dx, dy) = (derivative(&mut rng), derivative(&mut rng));
                    assert_eq!(
                        bits(tex.bind(s).sample(st, dx, dy)),
                        bits(tex.bind(&exact).sample(st, dx, dy))
                    );
                }
            }
        }
    }

    /// The lane kernel on one wrap pair's monomorphisation, and the per-point definition
    /// (`fixed_quad_codes_k` per quad, `fixed_codes` per pixel; 0 for quads with no active
    /// pixel).
    #[allow(clippy::too_many_arguments)]
    fn lane_kernel_and_definition<S: Wrap, T: Wrap>(
        img: &Image<Unorm8>,
        s: &Sampler,
        st: &[Vec2; 16],
        dx: &[Vec2; 4],
        dy: &[Vec2; 4],
        mask: u16,
    ) -> (Option<[u32; 16]>, [u32; 16]) {
        let (ss, ts) = (st.map(|p| p.x), st.map(|p| p.y));
        let trilinear = s.mip == MipFilter::Linear;
        let hl = trilinear.then_some((dx, dy));
        let mut o = [0u32; 16];
        let taken = block_rows_fixed::<S, T, _>(img, &s.lod, hl, &ss, &ts, mask, &mut o);
        // Every instruction set this CPU runs: the same decision and the same codes.
        for isa in fixed::Isa::available() {
            let mut oi = [0u32; 16];
            let t = fixed::block_rows_fixed_on::<S, T, _>(
                isa, img, &s.lod, hl, &ss, &ts, mask, &mut oi,
            );
            assert_eq!(t, taken, "{isa:?}");
            if t {
                assert_eq!(oi, o, "{isa:?} {st:?}");
            }
        }
        let mut want = [0u32; 16];
        for (q, px) in BLOCK_QUADS.iter().enumerate() {
            if mask & (0x33 << QUAD_SHIFT[q]) == 0 {
                continue;
            }
            let p = px.map(|k| st[k]);
            let c = if trilinear {
                fixed_quad_codes_k::<2, S, T, _>(img, &s.lod, p, dx[q], dy[q])
            } else {
                fixed_quad_codes_k::<1, S, T, _>(img, &s.lod, p, dx[q], dy[q])
            };
            for (i, &k) in px.iter().enumerate() {
                want[k] = c[i];
            }
        }
        (taken.then_some(o), want)
    }

    #[test]
    fn fast_fixed8_lane_kernel_equals_definition() {
        // `block_rows_fixed` (the 16-bit lane kernel) against the per-point definition,
        // code for code, on blocks aimed at its branches: screen-like blocks on the repeat
        // seam and the clamped edges (footprints wrapping or clamped, read through the
        // per-texel wraps), screen-like blocks anywhere (λ from magnification to a few
        // levels down, so one-level, two-level and level-straddling blocks), random
        // coordinates and derivatives (huge, infinite, NaN: the kernel must decline or
        // agree), screen-like blocks with one NaN or infinite pixel, full and partial masks;
        // on power-of-two, odd, tiny, one-texel and one-column sizes, every fast wrap pair
        // and LOD clamp, on every instruction set the CPU has (SSE2 and, where the CPU has
        // it, AVX2: the same decisions and codes). Counted: blocks the kernel took, and those among them with a
        // footprint on an edge of the level it read first, so that the test cannot pass
        // without both fetches.
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            assert_eq!(fixed::Isa::available().len(), 2);
        }
        let mut rng = SplitMix64::new(81);
        let (mut taken, mut edge_taken) = (0usize, 0usize);
        for (w, h) in [
            (256, 128),
            (64, 16),
            (16, 4),
            (2, 2),
            (1, 1),
            (1, 16),
            (37, 20),
        ] {
            let tex = random_texture8(w, h, rng.next_u64(), ColorSpace::Linear);
            let img = tex.unorm8_image().unwrap();
            for s in &fixed_samplers() {
                if !tex.bind(s).is_fast() {
                    continue;
                }
                for n in 0..48 {
                    let step = |rng: &mut SplitMix64| 2f32.powf(rng.uniform_f32(-11.0, -3.0));
                    let (mut st, dx, dy) = match n % 4 {
                        0 => {
                            // Within a few texels of s or t = 0 or 1.
                            let mut near = |size: usize| {
                                let e = (rng.next_u64() % 2) as f32;
                                e + rng.uniform_f32(-3.0, 3.0) / size as f32
                            };
                            let o = Vec2::new(near(w), near(h));
                            screen_block(o, Vec2::new(step(&mut rng), step(&mut rng)))
                        }
                        1 | 3 => {
                            let o =
                                Vec2::new(rng.uniform_f32(-2.0, 2.0), rng.uniform_f32(-2.0, 2.0));
                            screen_block(o, Vec2::new(step(&mut rng), step(&mut rng)))
                        }
                        _ => (
                            std::array::from_fn(|_| Vec2::new(coord(&mut rng), coord(&mut rng))),
                            std::array::from_fn(|_| derivative(&mut rng)),
                            std::array::from_fn(|_| derivative(&mut rng)),
                        ),
                    };
                    if n % 4 == 3 {
                        let k = (rng.next_u64() % 16) as usize;
                        let bad = [f32::NAN, f32::INFINITY, -1e30][(rng.next_u64() % 3) as usize];
                        st[k] = if n % 8 == 3 {
                            Vec2::new(bad, st[k].y)
                        } else {
                            Vec2::new(st[k].x, bad)
                        };
                    }
                    let mask = if n % 3 == 0 {
                        rng.next_u64() as u16
                    } else {
                        u16::MAX
                    };
                    let (got, want) = match (s.wrap_s, s.wrap_t) {
                        (WrapMode::Repeat, WrapMode::Repeat) => {
                            lane_kernel_and_definition::<RepeatPow2, RepeatPow2>(
                                img, s, &st, &dx, &dy, mask,
                            )
                        }
                        (WrapMode::Repeat, _) => {
                            lane_kernel_and_definition::<RepeatPow2, ClampEdge>(
                                img, s, &st, &dx, &dy, mask,
                            )
                        }
                        (_, WrapMode::Repeat) => {
                            lane_kernel_and_definition::<ClampEdge, RepeatPow2>(
                                img, s, &st, &dx, &dy, mask,
                            )
                        }
                        _ => lane_kernel_and_definition::<ClampEdge, ClampEdge>(
                            img, s, &st, &dx, &dy, mask,
                        ),
                    };
                    let Some(got) = got else { continue };
                    taken += 1;
                    assert_eq!(
                        got, want,
                        "{w}×{h} {s:?} {st:?} {dx:?} {dy:?} mask {mask:#x}"
                    );
                    // The level read first (as the kernel chooses it) and whether some
                    // footprint on it starts on its last column or row or outside it.
                    let (_, l) = img.base();
                    let la = if s.mip == MipFilter::Linear {
                        let hl = lod::half_log2_rho4(&dx, &dy, l.wf, l.hf);
                        let lambda = apply_lod4(Vec4::from_array(hl), &s.lod);
                        if lambda.cmple(Vec4::ZERO).all() {
                            l
                        } else {
                            let info = img.chain().parts().1;
                            info[linear_levels4(lambda, (info.len() - 1) as u32).0[0] as usize]
                        }
                    } else {
                        l
                    };
                    let on_edge = |x: f32, size: i32, repeat: bool| {
                        let i = fixed_coord(x * size as f32) >> 8;
                        if repeat {
                            i & (size - 1) == size - 1
                        } else {
                            i < 0 || i > size - 2
                        }
                    };
                    let edge = st.iter().any(|p| {
                        on_edge(p.x, la.w, s.wrap_s == WrapMode::Repeat)
                            || on_edge(p.y, la.h, s.wrap_t == WrapMode::Repeat)
                    });
                    edge_taken += usize::from(edge);
                }
            }
        }
        // Measured: 3600 blocks taken, 3070 of them with an edge footprint (the tiny
        // textures have few interior texels).
        assert!(
            taken > 3000 && edge_taken > 2500 && taken - edge_taken > 400,
            "{taken} taken, {edge_taken} on an edge"
        );
    }

    #[test]
    fn fast_fixed8_error_within_derived_bound() {
        // Fixed8 against Exact on random RGBA8 texels (every gradient up to 255 codes between
        // neighbours), random coordinates and derivatives (λ from magnification to past the
        // last level), bilinear and trilinear, every wrap pair; error in codes, |Δ|·255.
        //
        // Bound, per channel. One level: each of the three lerps rounds to a code (±½),
        // the first two errors pass through the third lerp's convex weights, so ±1 against
        // the exact bilinear value at the quantised position `U/256 = round(256·(u − ½))/256`
        // (u − ½ itself exact in f32 below 2^22); that position is within 1/512 texel of the
        // exact one along each axis, and the bilinear value moves at most 255 codes per texel
        // along an axis (it is continuous across the wraps), so ±255/512 per axis: 1 +
        // 2·255/512 = 1.996 codes. Two levels: those errors through the level lerp's convex
        // weights, its weight `round(256·f)/256` within 1/512 of f (±255/512 codes), its own
        // rounding (±½): 1.996 + 0.498 + 0.5 = 2.994 codes. The exact path's own f32
        // rounding is below 1e-3 codes, so 3 codes bound the difference.
        //
        // Measured (this test, 16200 lookups × 4 channels): max 1.36 codes, mean 0.18 codes.
        let mut rng = SplitMix64::new(71);
        let (mut max, mut sum, mut n) = (0.0f32, 0.0f64, 0usize);
        for (w, h) in [(256, 128), (64, 64), (37, 20)] {
            let tex = random_texture8(w, h, rng.next_u64(), ColorSpace::Linear);
            for s in &fixed_samplers() {
                let exact = Sampler {
                    precision: FilterPrecision::Exact,
                    ..*s
                };
                let (bf, be) = (tex.bind(s), tex.bind(&exact));
                for _ in 0..300 {
                    let st = Vec2::new(rng.uniform_f32(-3.0, 3.0), rng.uniform_f32(-3.0, 3.0));
                    let d = |rng: &mut SplitMix64| {
                        let m = 2f32.powf(rng.uniform_f32(-12.0, 2.0));
                        Vec2::new(rng.uniform_f32(-m, m), rng.uniform_f32(-m, m))
                    };
                    let (dx, dy) = (d(&mut rng), d(&mut rng));
                    let e = (bf.sample(st, dx, dy) - be.sample(st, dx, dy)).abs() * 255.0;
                    max = max.max(e.max_element());
                    sum += e.to_array().iter().map(|&x| f64::from(x)).sum::<f64>();
                    n += 4;
                }
            }
        }
        let mean = sum / n as f64;
        assert!(max <= 3.0, "max {max} codes");
        // The measurement quoted above (so that a change of the kernel shows here).
        assert!(
            (1.2..=1.5).contains(&max) && (0.15..0.21).contains(&mean),
            "max {max}, mean {mean}"
        );
    }

    #[test]
    fn fast_bound_one_channel_uses_general_path() {
        let mut rng = SplitMix64::new(12);
        let tex = Texture2D::from_r(16, 8, (0..128).map(|_| rng.next_f32()).collect()).unwrap();
        let s = Sampler::trilinear();
        for _ in 0..100 {
            let st = Vec2::new(coord(&mut rng), coord(&mut rng));
            let (dx, dy) = (derivative(&mut rng), derivative(&mut rng));
            let b = tex.bind(&s);
            assert_eq!(
                bits(b.sample(st, dx, dy)),
                bits(tex.sample_general(&s, st, dx, dy))
            );
            assert_eq!(
                bits(b.sample_quad([st; 4], dx, dy)[3]),
                bits(tex.sample(&s, st, dx, dy))
            );
        }
    }

    fn random_texture8(w: usize, h: usize, seed: u64, encoding: ColorSpace) -> Texture2D {
        let mut rng = SplitMix64::new(seed);
        let texels = (0..w * h)
            .map(|_| rng.next_u64().to_le_bytes()[..4].try_into().unwrap())
            .collect();
        Texture2D::from_rgba8(w, h, texels, encoding).unwrap()
    }

    #[test]
    fn fast_decode8_equals_decode() {
        // Every code in every lane: the register decoders are the module rule exactly.
        for b in 0..=255u8 {
            for lane in 0..4 {
                let mut t = [0u8; 4];
                t[lane] = b;
                assert_eq!(
                    bits(Unorm8(t).texel()),
                    bits(Unorm8(t).decode()),
                    "unorm {t:?}"
                );
                assert_eq!(
                    bits(Srgb8(t).texel()),
                    bits(Srgb8(t).decode()),
                    "srgb {t:?}"
                );
            }
        }
    }

    #[test]
    fn fast_rgba8_bit_identical_to_decoded_f32() {
        // The defining property of 8-bit storage: every lookup (fast and general paths, single
        // and quad, textureLod and per-level) of an 8-bit texture returns the bits of the same
        // lookup on the f32 texture whose levels hold the decoded 8-bit levels.
        let mut rng = SplitMix64::new(21);
        let mut samplers = samplers();
        samplers.push(Sampler::trilinear().with_wrap(WrapMode::MirroredRepeat));
        samplers.push(Sampler {
            border: Vec4::new(0.25, 0.5, 0.75, 1.0),
            ..Sampler::trilinear().with_wrap(WrapMode::ClampToBorder)
        });
        samplers.push(Sampler {
            mip: MipFilter::Nearest,
            ..Sampler::trilinear()
        });
        // GL_NEAREST_MIPMAP_LINEAR and GL_NEAREST_MIPMAP_NEAREST (switch-over point ½).
        samplers.push(Sampler {
            min: Filter::Nearest,
            ..Sampler::trilinear()
        });
        samplers.push(Sampler {
            min: Filter::Nearest,
            mip: MipFilter::Nearest,
            ..Sampler::trilinear()
        });
        samplers.push(Sampler::anisotropic(4));
        samplers.push(Sampler::ewa(8.0));
        let mut fast_hits = 0;
        for encoding in [ColorSpace::Linear, ColorSpace::Srgb] {
            for (w, h) in [(64, 16), (37, 20), (1, 1), (128, 1)] {
                let t8 = random_texture8(w, h, rng.next_u64(), encoding);
                let reference = t8.decoded_reference().unwrap();
                for s in &samplers {
                    let b8 = t8.bind(s);
                    let bf = reference.bind(s);
                    // Same path choice for both storages; counted to make sure the 8-bit
                    // kernels ran.
                    assert_eq!(b8.is_fast(), bf.is_fast());
                    fast_hits += usize::from(b8.is_fast());
                    for _ in 0..60 {
                        let st = [(); 4].map(|_| Vec2::new(coord(&mut rng), coord(&mut rng)));
                        let (dx, dy) = (derivative(&mut rng), derivative(&mut rng));
                        let what = format!("{encoding:?} {w}×{h} {s:?} {st:?} {dx} {dy}");
                        let want = st.map(|p| bits(reference.sample_general(s, p, dx, dy)));
                        assert_eq!(bits(t8.sample(s, st[0], dx, dy)), want[0], "{what}");
                        assert_eq!(bits(t8.sample_general(s, st[0], dx, dy)), want[0]);
                        assert_eq!(bits(b8.sample(st[0], dx, dy)), want[0], "{what}");
                        assert_eq!(bits(bf.sample(st[0], dx, dy)), want[0], "{what}");
                        assert_eq!(t8.sample_quad(s, st, dx, dy).map(bits), want, "{what}");
                        assert_eq!(b8.sample_quad(st, dx, dy).map(bits), want, "{what}");
                        let lod = dx.x.clamp(-4.0, 12.0);
                        assert_eq!(
                            bits(t8.sample_lod(s, st[1], lod)),
                            bits(reference.sample_lod(s, st[1], lod)),
                            "{what}"
                        );
                        let d = (rng.next_u64() % 8) as u32;
                        assert_eq!(
                            bits(t8.sample_level(s, st[2], d, Filter::Linear)),
                            bits(reference.sample_level(s, st[2], d, Filter::Linear)),
                        );
                    }
                }
                for d in 0..t8.level_count() as u32 {
                    let (lw, lh) = t8.level_size(d);
                    for (i, j) in [(0, 0), (lw - 1, lh - 1), (lw / 2, lh / 3)] {
                        assert_eq!(t8.fetch(d, i, j), reference.fetch(d, i, j));
                    }
                }
            }
        }
        // All 36 of `samplers()` are fast on the three power-of-two sizes, the 9 clamp-both
        // ones on 37×20; per encoding.
        assert_eq!(fast_hits, 2 * (3 * 36 + 9));
    }

    #[test]
    fn fast_declines_what_it_does_not_cover() {
        let tex = random_texture(64, 64, 9);
        let img = tex.rgba_image().unwrap();
        let z = Vec2::ZERO;
        for s in [
            Sampler::anisotropic(8),
            Sampler::ewa(8.0),
            Sampler::trilinear().with_wrap(WrapMode::MirroredRepeat),
            Sampler::trilinear().with_wrap(WrapMode::ClampToBorder),
            Sampler {
                mip: MipFilter::Nearest,
                ..Sampler::trilinear()
            },
            Sampler {
                min: Filter::Nearest,
                ..Sampler::trilinear()
            },
        ] {
            assert!(sample(img, &s, z, z, z).is_none(), "{s:?}");
        }
    }
}
