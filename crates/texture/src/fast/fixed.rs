//! The [`FilterPrecision::Fixed8`](crate::FilterPrecision::Fixed8) block kernel: a
//! rasterizer's 4×4 block of trilinear (or bilinear) lookups on RGBA8 texels in llvmpipe's
//! 8-bit fixed point, computing exactly the integers of the per-point definition
//! (`super::fixed_level`, `super::fixed_codes`) in SIMD lanes.
//!
//! Per block: λ and the level choice once for the four quads (as `super::block_rows`,
//! the four first levels compared in integer lanes); then, per block row and level, the
//! fixed-point coordinates `round(256·s·w) − 128` of the four pixels by one `cvtps2dq`
//! (`s·(256·w)` is `(s·w)·256` exactly: a power-of-two scaling), their integer parts,
//! weights and wrapped top-left texel indices in 32-bit lanes (repeat on a power of two: a
//! mask and a shift; clamp-to-edge: the identity away from the edges and one `pmaddwd` for
//! `x + y·w`), and a range check on the larger level (`|round(256·s·w)| < 2^30`, which also
//! rejects NaN and infinities; the smaller level's coordinates are smaller still). Rows whose
//! footprints all lie away from the level's edges read each footprint row as one 64-bit pair
//! of texels; a row where some footprint straddles an edge (wrapping around, or clamped)
//! reads its four texels through the scalar wraps instead, so that such blocks stay on this
//! kernel (before, they went to the per-quad path: 1.6% of the bench's blocks at ~490
//! instructions per pixel). The filter is the definition's three lerps, two pixels' four
//! channels per 16-bit register (`pmullw`, two adds and a shift per lerp).
//!
//! [`block_rows_fixed`] runs it in SSE2 (the baseline), or with AVX2 where the CPU has it
//! ([`Isa`], `is_x86_feature_detected!` per block, which caches its answer): both pixel
//! pairs of a row in one 256-bit register for the lerps and the level blend, the weights
//! spread by one byte shuffle, both levels' coordinates in one 256-bit pass, the rest
//! VEX-encoded, each lerp `x + pmulhrsw(y − x, w·2^7)` (three operations instead of five:
//! the same floor, see `avx2::lerp`; the level blend with `2·(d − c)` and `w·2^6`, its weight
//! reaching 256; a test runs every `(x, y, w)`), and the interior rows' texel pairs read by two `vpgatherdq` per level (the
//! top and the bottom footprint rows of the four pixels; the indices clamped once to the
//! level's last interior footprint, [`Level`], so that every read lies in the level's slice
//! whatever the lanes hold, instead of four bounds checks). Integer operations on the same
//! values, so the same codes (a test compares every instruction set the CPU has; another
//! checks that the clamp never acts on an interior row).
//!
//! Measured (callgrind, the textured Fixed8 bench quad of `infographe-raster`'s
//! `raster_profile`: 1920×1080, 1024² checkerboard, λ ≈ 0.09, levels 0 and 1; instructions
//! per pixel in the lookup `run_block_codes`, inclusive): 118.7 before this module (SSE2,
//! edge blocks per quad), 101.5 with the row-streamed SSE2 kernel and the edge rows, 79.9 with
//! the AVX2 filter, 77.1 with λ and the level choice inside the kernel, 75.3 with both
//! levels' coordinates in one AVX2 pass, 62.9 with the gathers (the whole draw 127.6 ->
//! 115.3), 59.0 with the `pmulhrsw` lerps (draw 111.3), 57.0 with the levels' lane
//! constants made once per pyramid ([`LevelLanes`], about 320 bytes per level, 3.5 KiB for
//! a 1024² pyramid: the two levels' 256-bit constants read from memory instead of built and
//! spilled per block; draw 109.3); the SSE2 build of the same code: 104.4. The gathers' time (`examples/screen_pass`
//! `u8fixed_codes`, the lookups alone, best CPU time of 7 runs of 5 passes, three
//! alternations on the loaded 2-core machine): 8.87–9.56 -> 8.38–8.55 ns per pixel; the
//! rasterizer's textured quad (`raster_profile tex`, medians of 8 alternations) 13.2 -> 13.5
//! ns, within that machine's noise. The `pmulhrsw` lerps, in the same way (three
//! alternations of the three builds): before the gathers 8.38–8.58, gathers 8.05–8.48,
//! lerps 7.65–8.00 ns per pixel; with the per-pyramid constants (three more alternations)
//! 8.18–8.62 before the gathers, 7.79–8.67 with the lerps, 7.53–7.64. Tried and
//! dropped: a second slice for the footprint's lower row (two bounds checks instead of one:
//! +1.6), an index clamp `min(i, len − w − 2)` to drop the window's bounds check (the check
//! goes, a `cmov` comes, and the limit has to be re-derived per row: +1.7 to +5).
//!
//! Where the 57.0 go now (callgrind per instruction): about 314 instructions once per block
//! (≈ 20 per pixel: λ, its clamps and the level choice ≈ 130, the levels' slice checks and
//! the constants the compiler still hoists and broadcasts for the edge and one-level paths),
//! about 131 per block row for both levels (coordinates ≈ 40, two gathers each, two filters
//! ≈ 20 each, blend, pack, store). The whole-draw effect, `raster_profile tex` one thread,
//! twelve alternations of the session's first and last builds on the loaded machine: medians
//! 13.1 -> 12.05 ns per pixel (76 -> 83 Mpx/s). Tried and dropped this time: the same kernel
//! compiled for AVX-512 (F, VL, BW, DQ: 32 registers, embedded broadcasts) instead of AVX2,
//! lookup alone 7.55–10.48 against 7.67–8.43 ns per pixel, inside the noise, and valgrind
//! cannot run AVX-512 to count it; the per-pyramid constants saved 2 of the ~6 instructions
//! per pixel estimated, because the hoisted edge-path constants stay.

use super::{FastTexel, QUAD_SHIFT, Wrap, apply_lod4};
use crate::lod;
use crate::lod::LodParams;
use crate::mipmap::LevelInfo;
use crate::texture::Image;
use glam::Vec2;
use wide::bytemuck::cast;
use wide::{f32x4, i16x8, i32x4, u8x16, u16x8, u32x4, u64x2};

/// The lane constants of one level: `256·w` and `256·h` (the fixed-point scaling), the wrap
/// masks or clamp limits, and what the index arithmetic needs.
#[derive(Clone, Copy, Debug)]
struct Lanes {
    info: LevelInfo,
    su: f32x4,
    sv: f32x4,
    /// `log2 w` (repeat along s: `w` is a power of two).
    shift: u32,
    /// `[1, w]` as 16-bit pairs (clamp along s: `x + y·w` by `pmaddwd`).
    pairs: i16x8,
}

impl Lanes {
    /// The constants of level `l`, or `None` when its indices do not fit the lane arithmetic
    /// (clamp along s beyond 2^15 − 1 texels or along t beyond 2^15; more than 2^31 texels).
    #[inline(always)]
    fn new<S: Wrap>(l: LevelInfo) -> Option<Self> {
        if !S::REPEAT && !clamp_fits(l) {
            return None;
        }
        Self::any_wrap(l)
    }

    /// [`Lanes::new`] without the clamp's limits (`None` beyond 2^31 texels).
    #[inline(always)]
    fn any_wrap(l: LevelInfo) -> Option<Self> {
        if (l.w as i64) * (l.h as i64) > 1 << 31 {
            return None;
        }
        Some(Self {
            info: l,
            su: f32x4::splat(l.wf * 256.0),
            sv: f32x4::splat(l.hf * 256.0),
            shift: l.w.trailing_zeros(),
            pairs: cast(i32x4::splat(1 | (l.w << 16))),
        })
    }
}

/// Whether clamp-to-edge indices of level `l` fit the lane arithmetic (`x + y·w` by
/// `pmaddwd`: `x ≤ w − 1 < 2^15` and `y ≤ h − 1 < 2^15`).
#[inline(always)]
fn clamp_fits(l: LevelInfo) -> bool {
    l.w <= 32_767 && l.h <= 32_768
}

/// The lane constants of two levels side by side, as [`Lanes`] holds them for one, for the
/// AVX2 pass over both (`avx2::rows2`): the first level in the low four lanes, the second in
/// the high four, each array one 256-bit register, so that a block reads them instead of
/// building and spilling them.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
struct Pair {
    su: [f32; 8],
    sv: [f32; 8],
    last_w: [i32; 8],
    last_h: [i32; 8],
    shift: [i32; 8],
    /// `1 | w << 16`: the `[1, w]` 16-bit pairs of `pmaddwd`.
    pairs: [i32; 8],
}

impl Pair {
    #[inline(always)]
    fn new(a: LevelInfo, b: LevelInfo) -> Self {
        let two = |x: i32, y: i32| [x, x, x, x, y, y, y, y];
        let (sa, sb) = (a.wf * 256.0, b.wf * 256.0);
        let (ta, tb) = (a.hf * 256.0, b.hf * 256.0);
        Self {
            su: [sa, sa, sa, sa, sb, sb, sb, sb],
            sv: [ta, ta, ta, ta, tb, tb, tb, tb],
            last_w: two(a.w - 1, b.w - 1),
            last_h: two(a.h - 1, b.h - 1),
            shift: two(a.w.trailing_zeros() as i32, b.w.trailing_zeros() as i32),
            pairs: two(1 | (a.w << 16), 1 | (b.w << 16)),
        }
    }
}

/// The kernel's constants of one pyramid level `d`, made once per pyramid
/// ([`level_lanes`], by `MipChain::build`) instead of once per block: its [`Lanes`] (`None`
/// beyond 2^31 texels), whether clamp-to-edge fits them, and the [`Pair`] of `d` and `d + 1`
/// (`d` twice at the last level).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LevelLanes {
    one: Option<Lanes>,
    clamp: bool,
    pair: Pair,
}

impl LevelLanes {
    /// [`Lanes::new`] from the table.
    #[inline(always)]
    fn lanes<S: Wrap>(&self) -> Option<&Lanes> {
        if !S::REPEAT && !self.clamp {
            return None;
        }
        self.one.as_ref()
    }
}

/// The [`LevelLanes`] of every level of a pyramid.
pub(crate) fn level_lanes(info: &[LevelInfo]) -> Vec<LevelLanes> {
    (0..info.len())
        .map(|d| LevelLanes {
            one: Lanes::any_wrap(info[d]),
            clamp: clamp_fits(info[d]),
            pair: Pair::new(info[d], info[(d + 1).min(info.len() - 1)]),
        })
        .collect()
}

/// One block row (four pixels) on one level: what [`row_words`] and [`filter`] need.
#[derive(Clone, Copy)]
struct Row {
    /// The footprints' top-left texels (level-relative), meaningful where `edge` is false.
    idx: [u32; 4],
    /// The integer parts `⌊U/256⌋`, `⌊V/256⌋` before the wrap (for the edge fetch).
    iu: i32x4,
    iv: i32x4,
    /// The fixed-point coordinates `U`, `V`, whose low bytes are the 8-bit weights
    /// `U & 255`, `V & 255`.
    u: i32x4,
    v: i32x4,
    /// Whether some footprint straddles an edge of the level.
    edge: bool,
}

/// One level's texels as the fetches read them: the level's slice (from its first texel),
/// its size, and `gather`, the largest top-left index whose footprint rows both lie inside
/// the slice (`i + w + 2 ≤ len`: `w·h − w − 2` once `len ≥ w·h` has been checked), or
/// `None` when the level is too small for any interior footprint (`w < 2` or `h < 2`: every
/// row is then an edge row) or the texels are not 4-byte words.
#[derive(Clone, Copy)]
struct Level<'a, D> {
    texels: &'a [D],
    w: u32,
    h: u32,
    gather: Option<u32>,
}

impl<'a, D: FastTexel> Level<'a, D> {
    /// Level `l` of `data` (the block holding it), or `None` when the slice is shorter
    /// than the level (never for a consistent chain; the caller then takes the per-quad
    /// path).
    #[inline(always)]
    fn new(data: &'a [D], l: LevelInfo) -> Option<Self> {
        let texels = data.get(l.offset..)?;
        let (w, h) = (l.w as u32, l.h as u32);
        let n = u64::from(w) * u64::from(h);
        if (texels.len() as u64) < n {
            return None;
        }
        // `n ≤ 2^31` (`Lanes::new`), so the limit is below 2^31 and fits the gathers'
        // signed 32-bit indices.
        let words = size_of::<D>() == 4 && D::FIXED8;
        let gather = (words && w >= 2 && h >= 2).then(|| (n - u64::from(w) - 2) as u32);
        Some(Self {
            texels,
            w,
            h,
            gather,
        })
    }
}

/// Lanes whose footprint along one axis starts on the level's last texel or outside it
/// (all ones), for coordinates `x` after the wrap (repeat: the mask; clamp: none yet).
#[inline(always)]
fn on_edge<W: Wrap>(x: i32x4, n: i32) -> i32x4 {
    if W::REPEAT {
        x.simd_eq(i32x4::splat(n - 1))
    } else {
        // Unsigned `x < n − 1` (negative lanes are huge), by the signed compare of both
        // sides with the sign bit flipped; false everywhere when `n = 1`.
        let flip = i32x4::splat(i32::MIN);
        !(i32x4::splat((n - 1) ^ i32::MIN).simd_gt(x ^ flip))
    }
}

/// The fixed-point coordinates of a block row on level `k`: `U = round(256·s·w) − 128`,
/// `V` likewise (the definition's `fixed_coord`, exact while `|256·s·w| ≤ 2^30`), their
/// integer parts, weights, wraps and indices; with the lanes whose `round(256·s·w)` or
/// `round(256·t·h)` lies outside `[−2^30, 2^30)` (NaN and infinities convert to
/// `i32::MIN`) flagged by the sign bit of the second result.
#[inline(always)]
fn row<S: Wrap, T: Wrap>(k: &Lanes, s: f32x4, t: f32x4) -> (Row, i32x4) {
    let (ru, rv) = ((s * k.su).fast_round_int(), (t * k.sv).fast_round_int());
    let lim = i32x4::splat(1 << 30);
    let big = (ru + lim) | (rv + lim);
    let (u, v) = (ru - i32x4::splat(128), rv - i32x4::splat(128));
    let (iu, iv) = (u >> 8, v >> 8);
    let (w, h) = (k.info.w, k.info.h);
    let x = if S::REPEAT {
        iu & i32x4::splat(w - 1)
    } else {
        iu
    };
    let y = if T::REPEAT {
        iv & i32x4::splat(h - 1)
    } else {
        iv
    };
    let edge = (on_edge::<S>(x, w) | on_edge::<T>(y, h)).any();
    let idx = if S::REPEAT {
        (y << k.shift) | x
    } else {
        cast::<i16x8, i16x8>(cast(x | (y << 16))).dot(k.pairs)
    };
    let r = Row {
        idx: cast(idx),
        iu,
        iv,
        u,
        v,
        edge,
    };
    (r, big)
}

/// The two texels of each footprint row of the four pixels of `r` as 64-bit words (left
/// texel low): `[top, bottom]`, pixel by pixel. Away from the edges, one bounds-checked
/// window of `w + 2` texels per footprint (32-bit sizes, so that the window's end cannot
/// overflow and its four reads need no further check); on an edge row, the definition's
/// wraps per texel.
#[inline(always)]
fn row_words<S: Wrap, T: Wrap, D: FastTexel>(
    level: &[D],
    w: u32,
    h: u32,
    r: &Row,
) -> [[u64; 4]; 2] {
    let pair = |a: D, b: D| u64::from(a.word()) | u64::from(b.word()) << 32;
    if !r.edge {
        let wu = w as usize;
        let one = |i: u32| {
            let win = &level[i as usize..i as usize + wu + 2];
            (pair(win[0], win[1]), pair(win[wu], win[wu + 1]))
        };
        let (p0, p1) = (one(r.idx[0]), one(r.idx[1]));
        let (p2, p3) = (one(r.idx[2]), one(r.idx[3]));
        return [[p0.0, p1.0, p2.0, p3.0], [p0.1, p1.1, p2.1, p3.1]];
    }
    let (wi, hi, wu) = (w as i32, h as i32, w as usize);
    let (iu, iv) = (r.iu.to_array(), r.iv.to_array());
    let one = |k: usize| {
        let (i, j) = (iu[k], iv[k]);
        let (x0, x1) = (S::wrap(i, wi) as usize, S::wrap(i + 1, wi) as usize);
        let (r0, r1) = (
            T::wrap(j, hi) as usize * wu,
            T::wrap(j + 1, hi) as usize * wu,
        );
        (
            pair(level[r0 + x0], level[r0 + x1]),
            pair(level[r1 + x0], level[r1 + x1]),
        )
    };
    let (p0, p1, p2, p3) = (one(0), one(1), one(2), one(3));
    [[p0.0, p1.0, p2.0, p3.0], [p0.1, p1.1, p2.1, p3.1]]
}

/// Weights `[x₀, x₁, x₂, x₃]` (`0..=256`) as two 16-bit patterns `[x₀ ×4, x₁ ×4]`,
/// `[x₂ ×4, x₃ ×4]`: one weight per pixel of a pair, over its four channels.
#[inline(always)]
fn pair_weights(x: i32x4) -> (u16x8, u16x8) {
    let x: u32x4 = cast(x);
    let d: u32x4 = x | (x << 16);
    (cast(d.unpack_lo(d)), cast(d.unpack_hi(d)))
}

/// The definition's three lerps for a block row's four pixels (`words` from
/// [`row_words`], weights the low bytes of `u`, `v`), in 16-bit lanes: the codes of pixels (0, 1) and (2, 3),
/// four channels each. Per pair the left and the right texels of each footprint row share a
/// register, so that each lerp is two multiplies, two adds and a shift for two pixels' four
/// channels.
#[inline(always)]
fn filter([top, bottom]: [[u64; 4]; 2], u: i32x4, v: i32x4) -> [u16x8; 2] {
    let (a, b) = (u & i32x4::splat(255), v & i32x4::splat(255));
    // Pixels p and q: [left p, left q, right p, right q] (`punpckldq`).
    let merge = |p: u64, q: u64| -> u8x16 {
        let (p, q): (u32x4, u32x4) = (cast(u64x2::new([p, 0])), cast(u64x2::new([q, 0])));
        cast(p.unpack_lo(q))
    };
    let words = [
        merge(top[0], top[1]),
        merge(bottom[0], bottom[1]),
        merge(top[2], top[3]),
        merge(bottom[2], bottom[3]),
    ];
    let (a01, a23) = pair_weights(a);
    let (b01, b23) = pair_weights(b);
    let (k256, k128) = (u16x8::splat(256), u16x8::splat(128));
    let pair = |t: u8x16, b: u8x16, wa: u16x8, wb: u16x8| {
        let swa = k256 - wa;
        let lerp = |x: u8x16| {
            let (left, right) = (u16x8::from_u8x16_low(x), u16x8::from_u8x16_high(x));
            (left * swa + right * wa + k128) >> 8
        };
        let (ht, hb) = (lerp(t), lerp(b));
        (ht * (k256 - wb) + hb * wb + k128) >> 8
    };
    [
        pair(words[0], words[1], a01, b01),
        pair(words[2], words[3], a23, b23),
    ]
}

/// The filter arithmetic of one instruction set: [`filter`] per block row and level, the
/// level blend and the packing of the codes, on its own register layout. SSE2 holds a row's
/// codes in two registers (pixel pairs (0, 1) and (2, 3)), AVX2 in the two halves of one.
trait Filter8: Copy {
    /// A block row's codes, four channels of four pixels in 16-bit lanes.
    type Codes: Copy;
    /// The level weights of a block row pair: `(256 − w, w)` per pixel pair.
    type Weights: Copy;
    /// Whether [`Filter8::rows`] computes both levels' lanes at once.
    const BOTH_LEVELS: bool;
    /// [`row`] of a block row on the first level `ka` and, if the instruction set does both
    /// at once, the second (`kb`: its lanes and the [`Pair`] of both; else `None`: the
    /// kernel computes it after the first level's filter); whether some coordinate is out of
    /// range (on `ka`, which decides for both).
    #[inline(always)]
    fn rows<S: Wrap, T: Wrap>(
        self,
        ka: &Lanes,
        kb: Option<(&Lanes, &Pair)>,
        s: f32x4,
        t: f32x4,
    ) -> (Row, Option<Row>, bool) {
        let _ = kb;
        let (ra, big) = row::<S, T>(ka, s, t);
        (ra, None, big.to_bitmask() != 0)
    }
    /// A block row's footprint texels on one level, as [`Filter8::filter`] takes them.
    type Words: Copy;
    /// The texels of the footprints of `r` on `level` ([`row_words`]'s values).
    fn fetch<S: Wrap, T: Wrap, D: FastTexel>(self, level: &Level<'_, D>, r: &Row) -> Self::Words;
    /// [`filter`] (weights the low bytes of `u`, `v`).
    fn filter(self, words: Self::Words, u: i32x4, v: i32x4) -> Self::Codes;
    /// The weights of quads `q`, `q + 1` (pixel pairs (0, 1) and (2, 3) of their rows).
    fn weights(self, wq: i32, wq1: i32) -> Self::Weights;
    /// The definition's level blend `(c·(256 − w) + d·w + 128) >> 8`.
    fn blend(self, c: Self::Codes, d: Self::Codes, w: Self::Weights) -> Self::Codes;
    /// The four pixels' codes as one little-endian word each (the saturating pack is exact:
    /// codes are at most 255).
    fn words(self, c: Self::Codes) -> u32x4;
}

/// The baseline kernels.
#[derive(Clone, Copy)]
struct Sse2;

impl Filter8 for Sse2 {
    type Codes = [u16x8; 2];
    type Weights = [(u16x8, u16x8); 2];
    type Words = [[u64; 4]; 2];
    const BOTH_LEVELS: bool = false;
    #[inline(always)]
    fn fetch<S: Wrap, T: Wrap, D: FastTexel>(self, level: &Level<'_, D>, r: &Row) -> Self::Words {
        row_words::<S, T, D>(level.texels, level.w, level.h, r)
    }
    #[inline(always)]
    fn filter(self, words: [[u64; 4]; 2], u: i32x4, v: i32x4) -> Self::Codes {
        filter(words, u, v)
    }
    #[inline(always)]
    fn weights(self, wq: i32, wq1: i32) -> Self::Weights {
        let k256 = u16x8::splat(256);
        let (w0, w1) = (u16x8::splat(wq as u16), u16x8::splat(wq1 as u16));
        [(k256 - w0, w0), (k256 - w1, w1)]
    }
    #[inline(always)]
    fn blend(self, c: Self::Codes, d: Self::Codes, w: Self::Weights) -> Self::Codes {
        let k128 = u16x8::splat(128);
        [
            (c[0] * w[0].0 + d[0] * w[0].1 + k128) >> 8,
            (c[1] * w[1].0 + d[1] * w[1].1 + k128) >> 8,
        ]
    }
    #[inline(always)]
    fn words(self, c: Self::Codes) -> u32x4 {
        cast(u8x16::narrow_i16x8(cast(c[0]), cast(c[1])))
    }
}

/// The lane kernel of the baseline: [`kernel`] with [`Sse2`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kernel_sse2<S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    derivatives: Option<(&[Vec2; 4], &[Vec2; 4])>,
    s: &[f32; 16],
    t: &[f32; 16],
    mask: u16,
    out: &mut [u32; 16],
) -> bool {
    kernel::<S, T, D, Sse2>(Sse2, img, lod, derivatives, s, t, mask, out)
}

/// The instruction sets the lane kernel is compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Isa {
    /// The baseline (SSE2 on x86-64).
    Sse2,
    /// AVX2. Only [`Isa::detect`] makes one, after checking the CPU, so that holding one is
    /// the proof the AVX2 kernel may run.
    #[cfg(target_arch = "x86_64")]
    Avx2(avx2::Proof),
}

impl Isa {
    /// The best instruction set of this CPU (`is_x86_feature_detected!` caches its answer,
    /// so a call costs a load and a test).
    #[inline(always)]
    pub(super) fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Isa::Avx2(avx2::Proof::new());
        }
        Isa::Sse2
    }

    /// Every instruction set this CPU runs (for the tests comparing them).
    #[cfg(test)]
    pub(super) fn available() -> Vec<Self> {
        let mut v = vec![Isa::Sse2];
        if Isa::detect() != Isa::Sse2 {
            v.push(Isa::detect());
        }
        v
    }
}

/// [`kernel`] on the best instruction set of this CPU (see [`block_rows_fixed_on`]).
#[inline(always)]
pub(super) fn block_rows_fixed<S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    derivatives: Option<(&[Vec2; 4], &[Vec2; 4])>,
    s: &[f32; 16],
    t: &[f32; 16],
    mask: u16,
    out: &mut [u32; 16],
) -> bool {
    block_rows_fixed_on::<S, T, D>(Isa::detect(), img, lod, derivatives, s, t, mask, out)
}

/// The trilinear (`half_log2_rho` `Some`) or bilinear (`None`: the base level only) block in
/// fixed point on `isa` when every quad reads the same levels and every coordinate is in
/// range (see the module doc): the codes as one word per pixel (0 for the pixels of quads
/// with no active pixel), the same integers as [`super::fixed_codes`] per pixel on every
/// instruction set. Returns `false` when the block does not qualify (having perhaps written
/// some rows, which the caller rewrites).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn block_rows_fixed_on<S: Wrap, T: Wrap, D: FastTexel>(
    isa: Isa,
    img: &Image<D>,
    lod: &LodParams,
    derivatives: Option<(&[Vec2; 4], &[Vec2; 4])>,
    s: &[f32; 16],
    t: &[f32; 16],
    mask: u16,
    out: &mut [u32; 16],
) -> bool {
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2(proof) => proof.kernel::<S, T, D>(img, lod, derivatives, s, t, mask, out),
        Isa::Sse2 => kernel_sse2::<S, T, D>(img, lod, derivatives, s, t, mask, out),
    }
}

/// `linear_levels4` when the four quads read the same first level (`None` otherwise): that
/// level `d` and the weights of level `d + 1` (0 where only `d` is read). The same operations
/// per lane, with the level chosen and compared in integer lanes.
#[inline(always)]
pub(super) fn one_level4(lambda: glam::Vec4, q: u32) -> Option<(usize, f32x4)> {
    let l = f32x4::new(lambda.max(glam::Vec4::ZERO).to_array());
    let last = l.simd_ge(f32x4::splat(q as f32));
    // `0 ≤ l < q ≤ 24` in the lanes that keep it: truncation is the floor.
    let d = l.fast_trunc_int();
    let f = last.bitselect(f32x4::ZERO, l - f32x4::from_i32x4(d));
    let d = cast::<f32x4, i32x4>(last).bitselect(i32x4::splat(q as i32), d);
    let d0 = d.to_array()[0];
    d.simd_eq(i32x4::splat(d0))
        .all()
        .then_some((d0 as usize, f))
}

/// The lane kernel on the instruction set of `isa` (see [`block_rows_fixed_on`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kernel<S: Wrap, T: Wrap, D: FastTexel, F: Filter8>(
    isa: F,
    img: &Image<D>,
    lod: &LodParams,
    derivatives: Option<(&[Vec2; 4], &[Vec2; 4])>,
    s: &[f32; 16],
    t: &[f32; 16],
    mask: u16,
    out: &mut [u32; 16],
) -> bool {
    let (base, l0) = img.base();
    // The levels' data, lanes (from the pyramid's table, or made here for the base image)
    // and the weights `f` of the second level per quad.
    let (data, ka, kb, f): (&[D], Lanes, Option<(&Lanes, &Pair)>, f32x4);
    // λ of the four quads (computed here, so that it is compiled for `isa` too).
    let lambda = derivatives.map(|(dx, dy)| {
        let h = lod::half_log2_rho4(dx, dy, l0.wf, l0.hf);
        apply_lod4(glam::Vec4::from_array(h), lod)
    });
    match lambda {
        Some(lambda) if !lambda.cmple(glam::Vec4::ZERO).all() => {
            let chain = img.chain();
            let (block, table) = (chain.parts().0, chain.lanes());
            let Some((d, fl)) = one_level4(lambda, (table.len() - 1) as u32) else {
                return false;
            };
            let Some(a) = table[d].lanes::<S>() else {
                return false;
            };
            (data, ka, f) = (block, *a, fl);
            kb = if fl.simd_ne(f32x4::ZERO).any() {
                // `f ≠ 0` only below the last level, so `d + 1` is a level.
                match table[d + 1].lanes::<S>() {
                    None => return false,
                    Some(b) => Some((b, &table[d].pair)),
                }
            } else {
                None
            };
        }
        _ => {
            let Some(a) = Lanes::new::<S>(l0) else {
                return false;
            };
            (data, ka, kb, f) = (base, a, None, f32x4::ZERO);
        }
    }
    let Some(da) = Level::new(data, ka.info) else {
        return false;
    };
    let second = match kb {
        None => None,
        Some((b, _)) => match Level::new(data, b.info) {
            None => return false,
            Some(db) => Some((b, db)),
        },
    };
    // The level weights per quad, `round(256·f)` by `cvtps2dq` (= `fixed_mip_weight`).
    let wf = (f * f32x4::splat(256.0)).fast_round_int().to_array();
    let lw = [isa.weights(wf[0], wf[1]), isa.weights(wf[2], wf[3])];
    let live = |q: usize| {
        if mask & (0x33 << QUAD_SHIFT[q]) != 0 {
            u32::MAX
        } else {
            0
        }
    };
    let keep = |r: usize| {
        let q = r / 2 * 2;
        u32x4::new([live(q), live(q), live(q + 1), live(q + 1)])
    };
    let lanes =
        |v: &[f32; 16], r: usize| f32x4::new([v[4 * r], v[4 * r + 1], v[4 * r + 2], v[4 * r + 3]]);
    for r in 0..4 {
        let (sr, tr) = (lanes(s, r), lanes(t, r));
        let (ra, rb, big) = isa.rows::<S, T>(&ka, kb, sr, tr);
        // The larger level's range decides for both: the smaller one's coordinates are at
        // most as large (the same `s` times a smaller size, rounded monotonically). Rows
        // already written are rewritten by the caller's per-quad path.
        if big {
            return false;
        }
        let mut codes = isa.filter(isa.fetch::<S, T, D>(&da, &ra), ra.u, ra.v);
        if F::BOTH_LEVELS {
            if let (Some(rb), Some((_, db))) = (rb, &second) {
                let cb = isa.filter(isa.fetch::<S, T, D>(db, &rb), rb.u, rb.v);
                codes = isa.blend(codes, cb, lw[r / 2]);
            }
        } else if let Some((kb, db)) = &second {
            // The baseline's second level here, after the first one's filter (computed with
            // it, the sixteen SSE registers spilled: 108 instead of 104 instructions per
            // pixel).
            let rb = row::<S, T>(kb, sr, tr).0;
            let cb = isa.filter(isa.fetch::<S, T, D>(db, &rb), rb.u, rb.v);
            codes = isa.blend(codes, cb, lw[r / 2]);
        }
        let words = isa.words(codes);
        let words = if mask == u16::MAX {
            words
        } else {
            words & keep(r)
        };
        out[4 * r..4 * r + 4].copy_from_slice(&words.to_array());
    }
    true
}

/// The AVX2 kernels: [`super::filter`]'s arithmetic on both pixel pairs of a block row at
/// once (one pair per 128-bit half), the rest of [`super::kernel`] compiled with AVX2 (the
/// same 128-bit operations, VEX-encoded). Integer operations only, so the same integers.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Filter8, Image, LodParams, Vec2, Wrap, cast, i32x4, u32x4};
    use super::{Lanes, Level, Pair, Row, f32x4, row};
    use crate::fast::FastTexel;
    use std::arch::x86_64::{
        __m256, __m256i, _mm_add_epi32, _mm_min_epu32, _mm_packus_epi16, _mm_set_epi64x,
        _mm_set1_epi32, _mm256_add_epi16, _mm256_add_epi32, _mm256_and_si256,
        _mm256_broadcastsi128_si256, _mm256_castsi128_si256, _mm256_castsi256_ps,
        _mm256_castsi256_si128, _mm256_cmpeq_epi32, _mm256_cmpgt_epi32, _mm256_cvtps_epi32,
        _mm256_extracti128_si256, _mm256_i32gather_epi64, _mm256_inserti128_si256,
        _mm256_madd_epi16, _mm256_movemask_ps, _mm256_mul_ps, _mm256_mulhrs_epi16, _mm256_or_si256,
        _mm256_set_m128, _mm256_set_m128i, _mm256_set1_epi32, _mm256_setr_epi8,
        _mm256_setzero_si256, _mm256_shuffle_epi8, _mm256_shuffle_epi32, _mm256_slli_epi16,
        _mm256_slli_epi32, _mm256_sllv_epi32, _mm256_srai_epi32, _mm256_srli_epi16,
        _mm256_sub_epi16, _mm256_sub_epi32, _mm256_unpackhi_epi8, _mm256_unpacklo_epi8,
        _mm256_xor_si256,
    };

    /// Proof that the CPU has AVX2: only [`Proof::new`], called by `Isa::detect` after
    /// `is_x86_feature_detected!("avx2")`, makes one.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub(in crate::fast) struct Proof(());

    impl Proof {
        /// Only for `Isa::detect`, once the CPU is known to have AVX2.
        #[inline(always)]
        pub(super) fn new() -> Self {
            Proof(())
        }

        /// [`super::kernel`] compiled with AVX2.
        #[inline(always)]
        #[allow(clippy::too_many_arguments)]
        pub(super) fn kernel<S: Wrap, T: Wrap, D: FastTexel>(
            self,
            img: &Image<D>,
            lod: &LodParams,
            derivatives: Option<(&[Vec2; 4], &[Vec2; 4])>,
            s: &[f32; 16],
            t: &[f32; 16],
            mask: u16,
            out: &mut [u32; 16],
        ) -> bool {
            #[allow(unsafe_code)]
            // SAFETY: `kernel_avx2` only needs AVX2, which holding a `Proof` guarantees
            // (`Isa::detect` makes one only after `is_x86_feature_detected!("avx2")`).
            unsafe {
                kernel_avx2::<S, T, D>(self, img, lod, derivatives, s, t, mask, out)
            }
        }
    }

    impl Proof {
        /// The exact block lookup (`crate::fast::block_k`) compiled with AVX2: the same IEEE
        /// operations on the same values, VEX-encoded (Rust never fuses a multiply and an
        /// add, and AVX2 alone has no FMA), so the same bits (tested against the baseline).
        #[inline(always)]
        #[allow(clippy::too_many_arguments)]
        pub(in crate::fast) fn block_k<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
            self,
            img: &Image<D>,
            lod: &LodParams,
            s: &[f32; 16],
            t: &[f32; 16],
            dx: &[Vec2; 4],
            dy: &[Vec2; 4],
            mask: u16,
            out: &mut [[f32; 16]; 4],
        ) {
            #[allow(unsafe_code)]
            // SAFETY: `block_k_avx2` only needs AVX2, which holding a `Proof` guarantees
            // (`Isa::detect` makes one only after `is_x86_feature_detected!("avx2")`).
            unsafe {
                block_k_avx2::<K, S, T, D>(img, lod, s, t, dx, dy, mask, out)
            }
        }
    }

    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    fn block_k_avx2<const K: u8, S: Wrap, T: Wrap, D: FastTexel>(
        img: &Image<D>,
        lod: &LodParams,
        s: &[f32; 16],
        t: &[f32; 16],
        dx: &[Vec2; 4],
        dy: &[Vec2; 4],
        mask: u16,
        out: &mut [[f32; 16]; 4],
    ) {
        crate::fast::block_k::<K, S, T, D>(img, lod, s, t, dx, dy, mask, out)
    }

    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    fn kernel_avx2<S: Wrap, T: Wrap, D: FastTexel>(
        proof: Proof,
        img: &Image<D>,
        lod: &LodParams,
        derivatives: Option<(&[Vec2; 4], &[Vec2; 4])>,
        s: &[f32; 16],
        t: &[f32; 16],
        mask: u16,
        out: &mut [u32; 16],
    ) -> bool {
        super::kernel::<S, T, D, Proof>(proof, img, lod, derivatives, s, t, mask, out)
    }

    impl Filter8 for Proof {
        type Codes = __m256i;
        type Weights = __m256i;
        type Words = [__m256i; 2];
        const BOTH_LEVELS: bool = true;
        #[inline(always)]
        fn fetch<S: Wrap, T: Wrap, D: FastTexel>(
            self,
            level: &Level<'_, D>,
            r: &Row,
        ) -> [__m256i; 2] {
            // Away from the edges two gathers (`Level::gather`: the level has interior
            // footprints and 4-byte texels); edge rows through the definition's wraps.
            match level.gather {
                #[allow(unsafe_code)]
                // SAFETY: as in `Proof::kernel`; `gather` keeps its reads inside the level's
                // slice for any indices (see there).
                Some(lim) if !r.edge => unsafe { gather(level, lim, r.idx) },
                #[allow(unsafe_code)]
                // SAFETY: as in `Proof::kernel`.
                _ => unsafe {
                    registers(super::row_words::<S, T, D>(
                        level.texels,
                        level.w,
                        level.h,
                        r,
                    ))
                },
            }
        }
        #[inline(always)]
        fn rows<S: Wrap, T: Wrap>(
            self,
            ka: &Lanes,
            kb: Option<(&Lanes, &Pair)>,
            s: f32x4,
            t: f32x4,
        ) -> (Row, Option<Row>, bool) {
            match kb {
                None => {
                    let (ra, big) = row::<S, T>(ka, s, t);
                    (ra, None, big.to_bitmask() != 0)
                }
                Some((_, pair)) => {
                    #[allow(unsafe_code)]
                    // SAFETY: as in `Proof::kernel`.
                    let (ra, rb, big) = unsafe { rows2::<S, T>(pair, s, t) };
                    (ra, Some(rb), big)
                }
            }
        }
        #[inline(always)]
        fn filter(self, words: [__m256i; 2], u: i32x4, v: i32x4) -> __m256i {
            #[allow(unsafe_code)]
            // SAFETY: as in `Proof::kernel` (a `Proof` exists only on an AVX2 CPU).
            unsafe {
                filter(words, u, v)
            }
        }
        #[inline(always)]
        fn weights(self, wq: i32, wq1: i32) -> Self::Weights {
            #[allow(unsafe_code)]
            // SAFETY: as in `Proof::kernel`.
            unsafe {
                weights(wq, wq1)
            }
        }
        #[inline(always)]
        fn blend(self, c: __m256i, d: __m256i, w: Self::Weights) -> __m256i {
            #[allow(unsafe_code)]
            // SAFETY: as in `Proof::kernel`.
            unsafe {
                blend(c, d, w)
            }
        }
        #[inline(always)]
        fn words(self, c: __m256i) -> u32x4 {
            #[allow(unsafe_code)]
            // SAFETY: as in `Proof::kernel`.
            unsafe {
                words(c)
            }
        }
    }

    /// `[w₀ ×4, w₁ ×4 | w₂ ×4, w₃ ×4]·2^7` in 16-bit lanes, `w_k` the low byte of lane `k`
    /// of `x` (`U & 255`): each pixel's weight over its four channels, pixel pairs in the
    /// halves, scaled for [`lerp`], by one byte shuffle of `x` in both halves (the byte into
    /// the high half of its 16-bit lane: `w·2^8`) and a shift.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn spread(x: i32x4) -> __m256i {
        let x = _mm256_broadcastsi128_si256(cast(x));
        const Z: i8 = -128;
        #[rustfmt::skip]
        let pick = _mm256_setr_epi8(
            Z, 0, Z, 0, Z, 0, Z, 0, Z, 4, Z, 4, Z, 4, Z, 4,
            Z, 8, Z, 8, Z, 8, Z, 8, Z, 12, Z, 12, Z, 12, Z, 12,
        );
        _mm256_srli_epi16::<1>(_mm256_shuffle_epi8(x, pick))
    }

    /// The definition's lerp `(x·(256 − w) + y·w + 128) >> 8` of 16-bit lanes `x`, `y` in
    /// `[0, 255]` with `w7 = w·2^7`, `w ∈ [0, 255]`: `x + pmulhrsw(y − x, w7)`. Exactly: the
    /// numerator is `256·x + (y − x)·w + 128`, and `256·x` leaves the floor division by 256
    /// as `x + ⌊((y − x)·w + 128)/256⌋`; `pmulhrsw` computes `⌊(a·b + 2^14)/2^15⌋`, which for
    /// `a = y − x`, `b = w·2^7` is that floor (`|y − x| ≤ 255` and `w·2^7 ≤ 32640` are 16-bit
    /// values, the product fits 32 bits, and the result lies in `[0, 255]`).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn lerp(x: __m256i, y: __m256i, w7: __m256i) -> __m256i {
        _mm256_add_epi16(x, _mm256_mulhrs_epi16(_mm256_sub_epi16(y, x), w7))
    }

    /// Two gathers of four 64-bit texel pairs: at `i` and at `i + w` for each lane's index
    /// `i` of `idx`, first clamped (unsigned) to `lim`, on the texels of `level`: pixel `k`'s
    /// pair in 64-bit lane `k` of each (top and bottom footprint rows).
    ///
    /// With `lim = level.gather` (`w·h − w − 2`, `Level::new` having checked `w·h ≤ len`
    /// for texels of 4 bytes), each read of 8 bytes at `4·i` or `4·(i + w)` bytes ends at
    /// most at texel `i + w + 2 ≤ w·h`: inside the slice, whatever the lanes hold. (Away
    /// from the edges the clamp does nothing: the top-left texel is at most
    /// `(h − 2)·w + w − 2`.)
    #[target_feature(enable = "avx2")]
    #[inline]
    fn gather<D: FastTexel>(level: &Level<'_, D>, lim: u32, idx: [u32; 4]) -> [__m256i; 2] {
        let i = _mm_min_epu32(cast(idx), _mm_set1_epi32(lim as i32));
        let j = _mm_add_epi32(i, _mm_set1_epi32(level.w as i32));
        let base = level.texels.as_ptr().cast::<i64>();
        #[allow(unsafe_code)]
        // SAFETY: every lane reads 8 bytes at `4·i` or `4·(i + w)` bytes from `base` with
        // `i ≤ lim = w·h − w − 2` (the clamp above) and `w·h ≤ len` texels of 4 bytes
        // (`Level::new`), so inside the slice (see the function doc); the texels are plain
        // bytes (no padding), the gathers need no alignment, and AVX2 is there
        // (`#[target_feature]`, called only with a `Proof`).
        unsafe {
            [
                _mm256_i32gather_epi64::<4>(base, i),
                _mm256_i32gather_epi64::<4>(base, j),
            ]
        }
    }

    /// `row_words`' pairs in the registers of [`gather`].
    #[target_feature(enable = "avx2")]
    #[inline]
    fn registers([t, b]: [[u64; 4]; 2]) -> [__m256i; 2] {
        let reg = |w: [u64; 4]| {
            let lo = _mm_set_epi64x(w[1] as i64, w[0] as i64);
            let hi = _mm_set_epi64x(w[3] as i64, w[2] as i64);
            _mm256_set_m128i(hi, lo)
        };
        [reg(t), reg(b)]
    }

    /// [`super::filter`] with both pixel pairs in one register: the same lerps, lane for lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn filter([top, bottom]: [__m256i; 2], u: i32x4, v: i32x4) -> __m256i {
        // Per half: [left p, left q, right p, right q] (dwords 0, 2, 1, 3 of the two pairs).
        let rows = |w: __m256i| _mm256_shuffle_epi32::<0b11_01_10_00>(w);
        let (t, bt) = (rows(top), rows(bottom));
        let (wa, wb) = (spread(u), spread(v));
        let zero = _mm256_setzero_si256();
        let h = |x: __m256i| {
            lerp(
                _mm256_unpacklo_epi8(x, zero),
                _mm256_unpackhi_epi8(x, zero),
                wa,
            )
        };
        lerp(h(t), h(bt), wb)
    }

    /// [`super::row`] on both levels of `pair` at once, the first in the low half of each
    /// register, the second in the high half: the same integer operations lane for lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn rows2<S: Wrap, T: Wrap>(pair: &Pair, s: f32x4, t: f32x4) -> (Row, Row, bool) {
        let twice = |a: f32x4| _mm256_set_m128(cast(a), cast(a));
        let (su, sv): (__m256, __m256) = (cast(pair.su), cast(pair.sv));
        let ru = _mm256_cvtps_epi32(_mm256_mul_ps(twice(s), su));
        let rv = _mm256_cvtps_epi32(_mm256_mul_ps(twice(t), sv));
        let lim = _mm256_set1_epi32(1 << 30);
        let big = _mm256_or_si256(_mm256_add_epi32(ru, lim), _mm256_add_epi32(rv, lim));
        let big = _mm256_movemask_ps(_mm256_castsi256_ps(big)) != 0;
        let k128 = _mm256_set1_epi32(128);
        let (u, v) = (_mm256_sub_epi32(ru, k128), _mm256_sub_epi32(rv, k128));
        let (iu, iv) = (_mm256_srai_epi32::<8>(u), _mm256_srai_epi32::<8>(v));
        let (last_w, last_h): (__m256i, __m256i) = (cast(pair.last_w), cast(pair.last_h));
        let x = if S::REPEAT {
            _mm256_and_si256(iu, last_w)
        } else {
            iu
        };
        let y = if T::REPEAT {
            _mm256_and_si256(iv, last_h)
        } else {
            iv
        };
        // As `on_edge`: repeat, the last texel; clamp, not unsigned `x < n − 1`.
        let edge = |x: __m256i, last: __m256i, repeat: bool| {
            if repeat {
                _mm256_cmpeq_epi32(x, last)
            } else {
                let flip = _mm256_set1_epi32(i32::MIN);
                let inside =
                    _mm256_cmpgt_epi32(_mm256_xor_si256(last, flip), _mm256_xor_si256(x, flip));
                _mm256_xor_si256(inside, _mm256_set1_epi32(-1))
            }
        };
        let e = _mm256_or_si256(edge(x, last_w, S::REPEAT), edge(y, last_h, T::REPEAT));
        let e = _mm256_movemask_ps(_mm256_castsi256_ps(e));
        let idx = if S::REPEAT {
            _mm256_or_si256(_mm256_sllv_epi32(y, cast(pair.shift)), x)
        } else {
            _mm256_madd_epi16(
                _mm256_or_si256(x, _mm256_slli_epi32::<16>(y)),
                cast(pair.pairs),
            )
        };
        let lo = |v: __m256i| -> i32x4 { cast(_mm256_castsi256_si128(v)) };
        let hi = |v: __m256i| -> i32x4 { cast(_mm256_extracti128_si256::<1>(v)) };
        let ra = Row {
            idx: cast(lo(idx)),
            iu: lo(iu),
            iv: lo(iv),
            u: lo(u),
            v: lo(v),
            edge: e & 0xf != 0,
        };
        let rb = Row {
            idx: cast(hi(idx)),
            iu: hi(iu),
            iv: hi(iv),
            u: hi(u),
            v: hi(v),
            edge: e >> 4 != 0,
        };
        (ra, rb, big)
    }

    /// [`Filter8::weights`]: quad `q`'s weight over the first half, `q + 1`'s over the second,
    /// times `2^6` (for [`blend`]: the level weight reaches 256).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn weights(wq: i32, wq1: i32) -> __m256i {
        _mm256_inserti128_si256::<1>(
            _mm256_castsi128_si256(cast(wide::u16x8::splat((wq << 6) as u16))),
            cast(wide::u16x8::splat((wq1 << 6) as u16)),
        )
    }

    /// [`Filter8::blend`]: [`lerp`] for a weight `w ∈ [0, 256]` (so that `w·2^7` would not
    /// be a 16-bit value): `pmulhrsw(2·(d − c), w·2^6)` is the same
    /// `⌊((d − c)·w + 128)/256⌋` (`|2·(d − c)| ≤ 510`, `w·2^6 ≤ 16384`).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn blend(c: __m256i, d: __m256i, w6: __m256i) -> __m256i {
        _mm256_add_epi16(
            c,
            _mm256_mulhrs_epi16(_mm256_slli_epi16::<1>(_mm256_sub_epi16(d, c)), w6),
        )
    }

    /// [`Filter8::words`].
    #[target_feature(enable = "avx2")]
    #[inline]
    fn words(c: __m256i) -> u32x4 {
        cast(_mm_packus_epi16(
            _mm256_castsi256_si128(c),
            _mm256_extracti128_si256::<1>(c),
        ))
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        /// Every `(x, y, w)` of [`lerp`] (`w < 256`) and [`blend`] (`w ≤ 256`) against the
        /// definition's `(x·(256 − w) + y·w + 128) >> 8`: the first mismatch, if any.
        #[target_feature(enable = "avx2")]
        fn lerps_mismatch() -> Option<(i32, i32, i32)> {
            let lanes = |v: __m256i| -> [u16; 16] { cast(v) };
            for w in 0..=256 {
                let w7 = _mm256_set1_epi32(((w << 7) | (w << 23)) & 0x7fff_7fff);
                let w6 = _mm256_set1_epi32((w << 6) | (w << 22));
                for x in 0..=255 {
                    let xv = _mm256_set1_epi32(x | (x << 16));
                    for y0 in (0..256).step_by(16) {
                        let ys: [u16; 16] = std::array::from_fn(|k| (y0 + k) as u16);
                        let yv: __m256i = cast(ys);
                        let (l, b) = (lanes(lerp(xv, yv, w7)), lanes(blend(xv, yv, w6)));
                        for (k, &y) in ys.iter().enumerate() {
                            let want = super::super::super::lerp8(x, i32::from(y), w);
                            let lerp_ok = w == 256 || i32::from(l[k]) == want;
                            if !lerp_ok || i32::from(b[k]) != want {
                                return Some((x, i32::from(y), w));
                            }
                        }
                    }
                }
            }
            None
        }

        #[test]
        fn fixed_avx2_lerps_equal_definition() {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            #[allow(unsafe_code)]
            // SAFETY: the CPU has AVX2 (checked just above).
            let bad = unsafe { lerps_mismatch() };
            assert_eq!(bad, None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fast::{ClampEdge, RepeatPow2};
    use crate::texel::Unorm8;
    use infographe_math::random::SplitMix64;

    /// `row` on random coordinates of level `l` (most near or past its edges, some huge or
    /// NaN): every row it calls interior has its footprints' top-left texels at most
    /// `Level::gather` (so that the gathers' clamp never acts on the texels the definition
    /// reads); returns how many interior rows it saw.
    fn interior_rows_within_limit<S: Wrap, T: Wrap>(l: LevelInfo, rng: &mut SplitMix64) -> usize {
        let texels = vec![Unorm8([0; 4]); l.w as usize * l.h as usize];
        let level = Level::new(&texels, l).expect("a consistent level");
        let Some(k) = Lanes::new::<S>(l) else {
            return 0;
        };
        let mut interior = 0;
        for _ in 0..2000 {
            // A block row: four pixels a small step apart, from anywhere, within a texel of
            // an edge, or with one lane NaN or huge.
            let mut lanes = |size: f32| {
                let x = rng.uniform_f32(-1.5, 2.5);
                let o = if rng.next_u64() % 2 == 0 {
                    x
                } else {
                    (rng.next_u64() % 2) as f32 + (x - 0.5) / size
                };
                let d = rng.uniform_f32(0.0, 1.5) / size;
                let mut v = [o, o + d, o + 2.0 * d, o + 3.0 * d];
                match rng.next_u64() % 8 {
                    0 => v[(rng.next_u64() % 4) as usize] = f32::NAN,
                    1 => v[(rng.next_u64() % 4) as usize] = 3e9,
                    _ => {}
                }
                f32x4::new(v)
            };
            let (s, t) = (lanes(l.wf), lanes(l.hf));
            let (r, big) = row::<S, T>(&k, s, t);
            if r.edge || big.to_bitmask() != 0 {
                continue;
            }
            interior += 1;
            let lim = level
                .gather
                .expect("an interior row on a level without interior");
            for (i, iu, iv) in
                [0, 1, 2, 3].map(|p| (r.idx[p], r.iu.to_array()[p], r.iv.to_array()[p]))
            {
                assert!(i <= lim, "{l:?}: index {i} past {lim} ({iu}, {iv})");
                // And it is the definition's texel: the wrapped integer parts, row-major.
                let (x, y) = (S::wrap(iu, l.w), T::wrap(iv, l.h));
                assert_eq!(i, (y * l.w + x) as u32);
            }
        }
        interior
    }

    #[test]
    fn fixed_gather_limit_covers_interior_rows() {
        let mut rng = SplitMix64::new(7);
        let mut interior = 0;
        for (w, h) in [
            (2, 2),
            (4, 2),
            (2, 8),
            (1024, 512),
            (1, 16),
            (16, 1),
            (37, 20),
            (3, 3),
        ] {
            let l = LevelInfo::new(w, h, 0);
            let pow2 = w.is_power_of_two() && h.is_power_of_two();
            interior += interior_rows_within_limit::<ClampEdge, ClampEdge>(l, &mut rng);
            if pow2 {
                interior += interior_rows_within_limit::<RepeatPow2, RepeatPow2>(l, &mut rng);
                interior += interior_rows_within_limit::<RepeatPow2, ClampEdge>(l, &mut rng);
                interior += interior_rows_within_limit::<ClampEdge, RepeatPow2>(l, &mut rng);
            }
            // Levels without interior footprints have no gather limit; the others have
            // exactly `w·h − w − 2`.
            let texels = vec![Unorm8([0; 4]); w * h];
            let level = Level::new(&texels, l).expect("a consistent level");
            let want = (w >= 2 && h >= 2).then(|| (w * h - w - 2) as u32);
            assert_eq!(level.gather, want, "{w}×{h}");
            // A slice shorter than the level is refused.
            assert!(Level::new(&texels[1..], l).is_none());
        }
        // Measured: 1165 interior rows (most rows are aimed at the edges, and the tiny
        // levels have few interior texels), so that the limit is checked on many.
        assert!(interior > 800, "{interior}");
    }
}
