//! The block kernels of the single-sample fast path in explicit SIMD lanes (`wide`'s safe
//! vector types: SSE2 on every x86-64, NEON on AArch64, plain arrays elsewhere), for the
//! steps whose arithmetic the compiler did not vectorise well on its own (callgrind: the
//! unorm8 "over" fill took 157 instructions per pixel with per-pixel blending, 82 with
//! 16-lane arrays, see `crates/raster/examples/raster_profile.rs`).
//!
//! Every kernel computes exactly what its scalar definition computes — the tests compare
//! them lane by lane: [`depth_mask`] is [`CompareFunc::passes`], [`OverSource::apply`] is
//! [`crate::blend::over_unorm8`], [`encode_unorm8`] is [`crate::color::unorm8_encode`].

use glam::Vec4;
use wide::{f32x4, i16x8, i32x4, u8x16, u16x8, u32x4};

use crate::color::unorm8_encode;
use crate::state::CompareFunc;

/// Four `u32` as a lane vector.
#[inline(always)]
fn load4(v: &[u32]) -> u32x4 {
    u32x4::new([v[0], v[1], v[2], v[3]])
}

/// `new[t]` where bit `t` of `m` is set, `old[t]` elsewhere: the masked store of a partial
/// block as four lane selects (the per-pixel conditional moves it replaces cost ~7
/// instructions a pixel, callgrind).
#[inline(always)]
pub fn select16(m: u16, new: &[u32; 16], old: &[u32; 16]) -> [u32; 16] {
    let bit = u32x4::new([1, 2, 4, 8]);
    let mut out = [0u32; 16];
    for r in 0..4 {
        let sel = (u32x4::splat(u32::from(m) >> (4 * r)) & bit).simd_eq(bit);
        let v = (load4(&new[4 * r..]) & sel) | (load4(&old[4 * r..]) & !sel);
        out[4 * r..4 * r + 4].copy_from_slice(&v.to_array());
    }
    out
}

/// The depth test of a 4×4 block: bit `t` set when `new[t]` passes against `stored[t]`.
/// Depth codes are below 2^31 for every format (unorm codes, and the bits of floats in
/// [0, 1]), so signed lane comparisons order them correctly.
#[inline(always)]
pub fn depth_mask(func: CompareFunc, new: &[u32; 16], stored: &[u32; 16]) -> u16 {
    let mut m = 0u32;
    for r in 0..4 {
        let a: i32x4 = bytemuck::cast(load4(&new[4 * r..]));
        let b: i32x4 = bytemuck::cast(load4(&stored[4 * r..]));
        let pass = match func {
            CompareFunc::Never => i32x4::ZERO,
            CompareFunc::Less => a.simd_lt(b),
            CompareFunc::Equal => a.simd_eq(b),
            CompareFunc::LessEqual => !a.simd_gt(b),
            CompareFunc::Greater => a.simd_gt(b),
            CompareFunc::NotEqual => !a.simd_eq(b),
            CompareFunc::GreaterEqual => !a.simd_lt(b),
            CompareFunc::Always => !i32x4::ZERO,
        };
        m |= pass.to_bitmask() << (4 * r);
    }
    m as u16
}

/// The depth test decided for a whole block whose new codes all lie in `[lo, hi]`:
/// `Some(true)` when every pixel passes whatever its code in the range, `Some(false)` when
/// none can, `None` when it depends on the pixel (and for `Equal` and `NotEqual`, never
/// decided here). The ordering tests are monotone in the new code, so a block passes for
/// every code in the range exactly when it passes for the range's worst end, and fails
/// exactly when it fails for its best end: two tests of a uniform code, ~12 instructions
/// each (the stored range's min and max cost ~55 without SSE4.1's `pminud`).
#[inline(always)]
pub fn block_verdict(func: CompareFunc, (lo, hi): (u32, u32), stored: &[u32; 16]) -> Option<bool> {
    let (worst, best) = match func {
        CompareFunc::Never => return Some(false),
        CompareFunc::Always => return Some(true),
        CompareFunc::Less | CompareFunc::LessEqual => (hi, lo),
        CompareFunc::Greater | CompareFunc::GreaterEqual => (lo, hi),
        CompareFunc::Equal | CompareFunc::NotEqual => return None,
    };
    let row = |r: usize| -> i32x4 { bytemuck::cast(load4(&stored[4 * r..])) };
    let rows = [row(0), row(1), row(2), row(3)];
    let (w, b) = (i32x4::splat(worst as i32), i32x4::splat(best as i32));
    // Each ordering test of a uniform new code `n` against the rows, reduced over the 16
    // lanes by AND (all pass) and OR (any passes): one mask extraction each.
    let reduce = |pass: &dyn Fn(i32x4, i32x4) -> i32x4| {
        let all = pass(w, rows[0]) & pass(w, rows[1]) & pass(w, rows[2]) & pass(w, rows[3]);
        let any = pass(b, rows[0]) | pass(b, rows[1]) | pass(b, rows[2]) | pass(b, rows[3]);
        (all.to_bitmask() == 0xF, any.to_bitmask() != 0)
    };
    let (all, any) = match func {
        CompareFunc::Less => reduce(&|n, s| n.simd_lt(s)),
        CompareFunc::LessEqual => reduce(&|n, s| !n.simd_gt(s)),
        CompareFunc::Greater => reduce(&|n, s| n.simd_gt(s)),
        _ => reduce(&|n, s| !n.simd_lt(s)),
    };
    if all {
        Some(true)
    } else if !any {
        Some(false)
    } else {
        None
    }
}

/// The colour of every pixel of a block if all 16 hold the same bits (a flat shader's block),
/// else `None`: the store then quantises or blends one colour for the whole block.
#[inline(always)]
pub fn uniform(color: &[Vec4; 16]) -> Option<Vec4> {
    let bits = |c: Vec4| -> u32x4 { bytemuck::cast(f32x4::new(c.to_array())) };
    let b0 = bits(color[0]);
    let mut diff = u32x4::ZERO;
    for c in &color[1..] {
        diff |= bits(*c) ^ b0;
    }
    (diff == u32x4::ZERO).then_some(color[0])
}

/// The fixed-point over operator of one packed unorm8 source colour onto packed destination
/// pixels, in 16-bit lanes: per byte `round((D·f + k) / 255)` with `f = 255 − S.α`,
/// `k = S_c·S.α` for the colour bytes and `f = 0`, `k = 255·S.α` for alpha (every
/// intermediate below 2^16: `255² + 128 + 254`). The source's factor and addend lanes are
/// formed once per colour (the pipeline keeps them across a primitive's blocks) and applied
/// four destination pixels at a time.
#[derive(Debug, Clone, Copy)]
pub struct OverSource {
    s: u32,
    f: u16x8,
    k: u16x8,
}

impl OverSource {
    /// The lanes of source `s`.
    #[inline(always)]
    pub fn new(s: u32) -> Self {
        let a = (s >> 24) as u16;
        let c = |ch: u32| ((s >> (8 * ch)) & 255) as u16 * a + 128;
        let f = u16x8::new([255 - a, 255 - a, 255 - a, 0, 255 - a, 255 - a, 255 - a, 0]);
        let k = [c(0), c(1), c(2), 255 * a + 128];
        let k = u16x8::new([k[0], k[1], k[2], k[3], k[0], k[1], k[2], k[3]]);
        OverSource { s, f, k }
    }

    /// The source it was made from.
    #[inline(always)]
    pub fn source(&self) -> u32 {
        self.s
    }

    /// Over onto four packed destination pixels.
    #[inline(always)]
    pub fn apply(&self, d: [u32; 4]) -> [u32; 4] {
        // The byte lanes below are the packed words' memory bytes, R first on a
        // little-endian machine only; elsewhere the scalar definition.
        if cfg!(target_endian = "big") {
            return d.map(|d| crate::blend::over_unorm8(self.s, d));
        }
        // `div255_round` as one high multiply: `(y + ⌊y/256⌋) / 256 = ⌊257·y / 2^16⌋` for
        // every `y < 2^16` (see `div255_identity_holds_for_every_u16` in the tests).
        let k257 = u16x8::splat(257);
        let div = |d: u16x8| (d * self.f + self.k).mul_keep_high(k257);
        let bytes: u8x16 = bytemuck::cast(d);
        let lo = div(u16x8::from_u8x16_low(bytes));
        let hi = div(u16x8::from_u8x16_high(bytes));
        bytemuck::cast(u8x16::narrow_i16x8(bytemuck::cast(lo), bytemuck::cast(hi)))
    }
}

/// The packed unorm8 codes of a block's colours, R in the low byte: [`unorm8_encode`] of
/// every channel. In lanes (a pixel's four channels), `fl(255·x)` rounded to nearest even by
/// the conversion is the exact code unless `fl(255·x)` is exactly a half (see
/// [`unorm8_encode`]); a pixel holding such a half is re-encoded by the scalar function.
#[inline(always)]
pub fn encode_unorm8(color: &[Vec4; 16]) -> [u32; 16] {
    // The narrowing packs codes in memory order, which is the packed word's R-in-the-low-byte
    // layout on a little-endian machine only; elsewhere the scalar definition.
    if cfg!(target_endian = "big") {
        return color.map(|c| u32::from_le_bytes(c.to_array().map(unorm8_encode)));
    }
    let zero = f32x4::ZERO;
    let one = f32x4::ONE;
    let mut out = [0u32; 16];
    for r in 0..4 {
        let mut codes = [i32x4::ZERO; 4];
        for (i, code) in codes.iter_mut().enumerate() {
            let c = color[4 * r + i];
            let x = f32x4::new(c.to_array());
            // `x > 0 ? x : 0` then `x < 1 ? x : 1`: NaN and −0 become +0, as `clamp01`.
            let x = x.simd_gt(zero).select(x, zero);
            let x = x.simd_lt(one).select(x, one);
            let t = x * f32x4::splat(255.0);
            let k = t.fast_round_int();
            let half = (t - k.round_float()).abs().simd_eq(f32x4::splat(0.5));
            *code = if half.any() {
                i32x4::new(c.to_array().map(|v| i32::from(unorm8_encode(v))))
            } else {
                k
            };
        }
        // Codes in [0, 255]: two saturating narrowings pack the four pixels' sixteen codes into
        // sixteen bytes, in memory order.
        let lo = i16x8::from_i32x8_saturate(bytemuck::cast([codes[0], codes[1]]));
        let hi = i16x8::from_i32x8_saturate(bytemuck::cast([codes[2], codes[3]]));
        let words: [u32; 4] = bytemuck::cast(u8x16::narrow_i16x8(lo, hi));
        out[4 * r..4 * r + 4].copy_from_slice(&words);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::over_unorm8;
    use infographe_math::random::SplitMix64;

    #[test]
    fn block_verdict_agrees_with_every_code_in_range() {
        // Stored blocks and new-code ranges over codes 0..6 (so that ties, equal ends and
        // empty overlaps are common): a verdict must hold for every pixel and every code in
        // the range; the ordering tests must also be exact (`None` only when some pixel's
        // outcome depends on the code or differs between pixels).
        let mut r = SplitMix64::new(3);
        for _ in 0..3000 {
            let base = (r.next_u64() % 6) as u32;
            let spread = (r.next_u64() % 4) as u32;
            let stored: [u32; 16] =
                std::array::from_fn(|_| base + (r.next_u64() % u64::from(spread + 1)) as u32);
            let lo = (r.next_u64() % 8) as u32;
            let hi = lo + (r.next_u64() % 3) as u32;
            for f in CompareFunc::ALL {
                let all = |want: bool| {
                    stored
                        .iter()
                        .all(|&s| (lo..=hi).all(|c| f.passes(c, s) == want))
                };
                let exact = if all(true) {
                    Some(true)
                } else if all(false) {
                    Some(false)
                } else {
                    None
                };
                let got = block_verdict(f, (lo, hi), &stored);
                match f {
                    CompareFunc::Equal | CompareFunc::NotEqual => assert_eq!(got, None),
                    _ => assert_eq!(got, exact, "{f:?} [{lo}, {hi}] {stored:?}"),
                }
            }
        }
    }

    #[test]
    fn depth_mask_equals_compare_func() {
        let mut r = SplitMix64::new(7);
        for round in 0..2000 {
            // Codes of every format's range (24-bit, 16-bit, f32 bits of [0, 1]), with many
            // equal pairs.
            let limit = [1u64 << 24, 1 << 16, 0x3F80_0001][round % 3];
            let a: [u32; 16] = std::array::from_fn(|_| (r.next_u64() % limit) as u32);
            let b: [u32; 16] = std::array::from_fn(|t| {
                if r.next_u64() % 4 == 0 {
                    a[t]
                } else {
                    (r.next_u64() % limit) as u32
                }
            });
            for f in CompareFunc::ALL {
                let want = (0..16).fold(0u16, |m, t| m | (u16::from(f.passes(a[t], b[t])) << t));
                assert_eq!(depth_mask(f, &a, &b), want, "{f:?}");
            }
        }
    }

    #[test]
    fn over_source_equals_scalar_over() {
        let mut r = SplitMix64::new(8);
        for _ in 0..5000 {
            let s = r.next_u64() as u32;
            // Alpha 0 and 255 and the extremes of the colour bytes are in the sample often.
            let s = match r.next_u64() % 4 {
                0 => s | 0xFF00_0000,
                1 => s & 0x00FF_FFFF,
                _ => s,
            };
            let d: [u32; 16] = std::array::from_fn(|_| r.next_u64() as u32);
            let src = OverSource::new(s);
            for row in d.chunks_exact(4) {
                let got = src.apply([row[0], row[1], row[2], row[3]]);
                for t in 0..4 {
                    assert_eq!(got[t], over_unorm8(s, row[t]), "{s:08x} {:08x}", row[t]);
                }
            }
        }
    }

    #[test]
    fn encode_unorm8_equals_scalar_encoding() {
        let mut r = SplitMix64::new(9);
        // Values whose product with 255 is exactly a half (the correction), special values,
        // and random ones, mixed in the same groups of four.
        let mut specials = vec![
            f32::NAN,
            -1.0,
            -0.0,
            0.0,
            1.0,
            2.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1e-40,
            0.5,
        ];
        for k in 0..=254u32 {
            let m = ((f64::from(k) + 0.5) / 255.0) as f32;
            for d in -64i32..=64 {
                let x = f32::from_bits((m.to_bits() as i32 + d) as u32);
                if x * 255.0 == k as f32 + 0.5 {
                    specials.push(x);
                }
            }
        }
        assert!(specials.len() > 200, "{}", specials.len());
        for _ in 0..3000 {
            let color: [Vec4; 16] = std::array::from_fn(|_| {
                Vec4::from_array(std::array::from_fn(|_| match r.next_u64() % 3 {
                    0 => specials[(r.next_u64() % specials.len() as u64) as usize],
                    _ => r.next_f32() * 1.2 - 0.1,
                }))
            });
            let got = encode_unorm8(&color);
            for t in 0..16 {
                let want = u32::from_le_bytes(color[t].to_array().map(unorm8_encode));
                assert_eq!(got[t], want, "{:?}", color[t]);
            }
        }
    }
}
