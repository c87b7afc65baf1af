//! The [`FilterPrecision::Fixed8`](crate::FilterPrecision::Fixed8) block kernel: a
//! rasterizer's 4×4 block of trilinear (or bilinear) lookups on RGBA8 texels in llvmpipe's
//! 8-bit fixed point, computing exactly the integers of the per-point definition
//! (`super::fixed_level`, `super::fixed_codes`) in SIMD lanes.
//!
//! Per block: λ and the level choice once for the four quads (as `super::block_rows`);
//! then, per block row and level, the fixed-point coordinates `round(256·s·w) − 128` of the
//! four pixels by one `cvtps2dq` (`s·(256·w)` is `(s·w)·256` exactly: a power-of-two
//! scaling), their integer parts, weights and wrapped top-left texel indices in 32-bit lanes
//! (repeat on a power of two: a mask and a shift; clamp-to-edge: the identity away from the
//! edges and one `pmaddwd` for `x + y·w`), and one range check for the whole block (the
//! coordinates on the larger level below 2^30 in magnitude, which also rejects NaN and
//! infinities; the smaller level's are smaller still). Rows whose footprints all lie away
//! from the level's edges read each footprint row as one 64-bit pair of texels; a row where
//! some footprint straddles an edge (wrapping around, or clamped) reads its four texels
//! through the scalar wraps instead, so that such blocks stay on this kernel. The filter is
//! the definition's three lerps, two pixels' four channels per 16-bit register.
//!
//! [`block_rows_fixed`] runs it in SSE2 (the baseline), or with AVX2 where the CPU has it
//! ([`Isa`], detected once): the same integer operations on the same values, so the same
//! bits (a test compares both on this machine).

use super::{FastTexel, QUAD_SHIFT, Wrap, apply_lod4, linear_levels4};
use crate::lod::LodParams;
use crate::mipmap::LevelInfo;
use crate::texture::Image;
use wide::bytemuck::cast;
use wide::{f32x4, i16x8, i32x4, u8x16, u16x8, u32x4, u64x2};

/// The lane constants of one level: `256·w` and `256·h` (the fixed-point scaling), the wrap
/// masks or clamp limits, and what the index arithmetic needs.
#[derive(Clone, Copy)]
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
        if !S::REPEAT && (l.w > 32_767 || l.h > 32_768) {
            return None;
        }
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

/// One block row (four pixels) on one level: what [`row_words`] and [`filter`] need.
#[derive(Clone, Copy)]
struct Row {
    /// The footprints' top-left texels (level-relative), meaningful where `edge` is false.
    idx: [u32; 4],
    /// The integer parts `⌊U/256⌋`, `⌊V/256⌋` before the wrap (for the edge fetch).
    iu: i32x4,
    iv: i32x4,
    /// The 8-bit weights `U & 255`, `V & 255`.
    a: i32x4,
    b: i32x4,
    /// Whether some footprint straddles an edge of the level.
    edge: bool,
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
    let byte = i32x4::splat(255);
    let r = Row {
        idx: cast(idx),
        iu,
        iv,
        a: u & byte,
        b: v & byte,
        edge,
    };
    (r, big)
}

/// The two texels of each footprint row of the four pixels of `r`, left texel in the low
/// half: `[top, bottom]` rows of pixels (0, 1) then (2, 3), each `[left of p, left of p + 1,
/// right of p, right of p + 1]` (16 bytes), the layout [`filter`] reads. Away from the
/// edges, one bounds-checked window of `w + 2` texels per footprint (32-bit sizes, so that
/// the window's end cannot overflow and its four reads need no further check); on an edge
/// row, the definition's wraps per texel.
#[inline(always)]
fn row_words<S: Wrap, T: Wrap, D: FastTexel>(level: &[D], w: u32, h: u32, r: &Row) -> [u8x16; 4] {
    let pair = |a: D, b: D| u64::from(a.word()) | u64::from(b.word()) << 32;
    // Pixels p and q: [left p, left q, right p, right q] (`punpckldq`).
    let merge = |p: u64, q: u64| -> u8x16 {
        let (p, q): (u32x4, u32x4) = (cast(u64x2::new([p, 0])), cast(u64x2::new([q, 0])));
        cast(p.unpack_lo(q))
    };
    if !r.edge {
        let wu = w as usize;
        let one = |i: u32| {
            let win = &level[i as usize..i as usize + wu + 2];
            (pair(win[0], win[1]), pair(win[wu], win[wu + 1]))
        };
        let (p0, p1) = (one(r.idx[0]), one(r.idx[1]));
        let (p2, p3) = (one(r.idx[2]), one(r.idx[3]));
        return [
            merge(p0.0, p1.0),
            merge(p0.1, p1.1),
            merge(p2.0, p3.0),
            merge(p2.1, p3.1),
        ];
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
    [
        merge(p0.0, p1.0),
        merge(p0.1, p1.1),
        merge(p2.0, p3.0),
        merge(p2.1, p3.1),
    ]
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
/// [`row_words`], weights `a`, `b`), in 16-bit lanes: the codes of pixels (0, 1) and (2, 3),
/// four channels each. Per pair the left and the right texels of each footprint row share a
/// register, so that each lerp is two multiplies, two adds and a shift for two pixels' four
/// channels.
#[inline(always)]
fn filter(words: [u8x16; 4], a: i32x4, b: i32x4) -> [u16x8; 2] {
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

/// The trilinear (`half_log2_rho` `Some`) or bilinear (`None`: the base level only) block in
/// fixed point when every quad reads the same levels and every coordinate is in range (see
/// the module doc): the codes as one word per pixel (0 for the pixels of quads with no
/// active pixel), the same integers as [`super::fixed_codes`] per pixel. Returns `false` when the
/// block does not qualify (having perhaps written some rows, which the caller rewrites).
#[inline(always)]
pub(super) fn block_rows_fixed<S: Wrap, T: Wrap, D: FastTexel>(
    img: &Image<D>,
    lod: &LodParams,
    half_log2_rho: Option<[f32; 4]>,
    s: &[f32; 16],
    t: &[f32; 16],
    mask: u16,
    out: &mut [u32; 16],
) -> bool {
    let (base, l0) = img.base();
    let (data, la, lb, f): (&[D], LevelInfo, Option<LevelInfo>, f32x4);
    let lambda = half_log2_rho.map(|h| apply_lod4(glam::Vec4::from_array(h), lod));
    match lambda {
        Some(lambda) if !lambda.cmple(glam::Vec4::ZERO).all() => {
            let (block, info) = img.chain().parts();
            let (d, fl) = linear_levels4(lambda, (info.len() - 1) as u32);
            if d.iter().any(|&x| x != d[0]) {
                return false;
            }
            (data, la, f) = (block, info[d[0] as usize], f32x4::new(fl.to_array()));
            lb = if fl.cmpne(glam::Vec4::ZERO).any() {
                Some(info[d[0] as usize + 1])
            } else {
                None
            };
        }
        _ => (data, la, lb, f) = (base, l0, None, f32x4::ZERO),
    }
    let Some(ka) = Lanes::new::<S>(la) else {
        return false;
    };
    let kb = match lb {
        None => None,
        Some(lb) => match Lanes::new::<S>(lb) {
            None => return false,
            some => some,
        },
    };
    let (da, wa, ha) = (&data[la.offset..], la.w as u32, la.h as u32);
    let second = match kb {
        None => None,
        Some(kb) => {
            let l = kb.info;
            Some((kb, &data[l.offset..], l.w as u32, l.h as u32))
        }
    };
    // The level weights per quad, `round(256·f)` by `cvtps2dq` (= `fixed_mip_weight`), as
    // `(256 − w, w)` splatted per pixel pair of each block row pair.
    let wf = (f * f32x4::splat(256.0)).fast_round_int().to_array();
    let (k256, k128) = (u16x8::splat(256), u16x8::splat(128));
    let level_w = |q: usize| {
        let w = u16x8::splat(wf[q] as u16);
        (k256 - w, w)
    };
    let lw = [level_w(0), level_w(1), level_w(2), level_w(3)];
    let live = |q: usize| {
        if mask & (0x33 << QUAD_SHIFT[q]) != 0 {
            u32::MAX
        } else {
            0
        }
    };
    let keep = [
        u32x4::new([live(0), live(0), live(1), live(1)]),
        u32x4::new([live(2), live(2), live(3), live(3)]),
    ];
    let lanes =
        |v: &[f32; 16], r: usize| f32x4::new([v[4 * r], v[4 * r + 1], v[4 * r + 2], v[4 * r + 3]]);
    for r in 0..4 {
        let (sr, tr) = (lanes(s, r), lanes(t, r));
        let (ra, big) = row::<S, T>(&ka, sr, tr);
        // The larger level's range decides for both: the smaller one's coordinates are at
        // most as large (the same `s` times a smaller size, rounded monotonically). Rows
        // already written are rewritten by the caller's per-quad path.
        if big.to_bitmask() != 0 {
            return false;
        }
        let mut codes = filter(row_words::<S, T, D>(da, wa, ha, &ra), ra.a, ra.b);
        if let Some((kb, db, wb, hb)) = &second {
            let rb = row::<S, T>(kb, sr, tr).0;
            let cb = filter(row_words::<S, T, D>(db, *wb, *hb, &rb), rb.a, rb.b);
            for (pair, c) in codes.iter_mut().enumerate() {
                let (omw, w) = lw[r / 2 * 2 + pair];
                *c = (*c * omw + cb[pair] * w + k128) >> 8;
            }
        }
        // Codes ≤ 255: the saturating pack to bytes is exact; the four words are the row's
        // four pixels.
        let bytes = u8x16::narrow_i16x8(cast::<u16x8, i16x8>(codes[0]), cast(codes[1]));
        let words = cast::<u8x16, u32x4>(bytes);
        let words = if mask == u16::MAX {
            words
        } else {
            words & keep[r / 2]
        };
        out[4 * r..4 * r + 4].copy_from_slice(&words.to_array());
    }
    true
}
