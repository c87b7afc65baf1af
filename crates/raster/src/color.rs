//! Colour formats of the render target: linear f32 RGBA, or 8 bits per channel, unorm or
//! sRGB-encoded (what a GPU's `RGBA8_UNORM` / `RGBA8_SRGB` attachments and Mesa's llvmpipe
//! store).
//!
//! Shading runs in linear f32; an 8-bit target quantises on store. Blending into a unorm8
//! target runs in fixed point on the quantised source (OpenGL 4.6 §17.3.6.1, see
//! [`BlendState::blend_unorm8`](crate::BlendState::blend_unorm8)); into an sRGB8 target in
//! f32 on the linearised destination, the result encoded after (§17.3.6). The quantisations
//! are exact roundings of the real-number definitions:
//! - unorm8: `round(255·clamp(c, 0, 1))`, ties to even, NaN → 0 (the f64 product is exact: a
//!   24-bit mantissa times an 8-bit integer);
//! - sRGB8 colour channels: `round(255·oetf(clamp(c, 0, 1)))` with the IEC 61966-2-1 OETF
//!   evaluated in f64; alpha is unorm8. A table indexed by the top bits of the f32 decides
//!   the code with one threshold comparison; a test checks every table bucket and every
//!   threshold against the f64 formula.
//! - decoding: unorm8 `b / 255` (one correctly rounded f32 division); sRGB8 the f64 EOTF
//!   rounded to f32.

use std::sync::OnceLock;

use glam::Vec4;

/// How the colour of each sample is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorFormat {
    /// Linear f32 RGBA, unclamped (16 bytes per sample).
    #[default]
    Rgba32F,
    /// 8-bit unsigned normalised RGBA, linear (4 bytes per sample; OpenGL `GL_RGBA8`).
    Rgba8Unorm,
    /// 8-bit sRGB-encoded RGB with linear 8-bit alpha (4 bytes; OpenGL `GL_SRGB8_ALPHA8`).
    Rgba8Srgb,
}

impl ColorFormat {
    /// Bytes of colour storage per sample.
    pub fn bytes_per_sample(self) -> usize {
        match self {
            ColorFormat::Rgba32F => 16,
            ColorFormat::Rgba8Unorm | ColorFormat::Rgba8Srgb => 4,
        }
    }

    /// Whether samples are stored in 8 bits per channel.
    pub fn is_8bit(self) -> bool {
        self != ColorFormat::Rgba32F
    }

    /// The stored bytes of a linear colour in an 8-bit format (for [`ColorFormat::Rgba32F`],
    /// the unorm8 quantisation).
    #[inline]
    pub fn encode8(self, c: Vec4) -> [u8; 4] {
        let a = unorm8_encode(c.w);
        match self {
            ColorFormat::Rgba8Srgb => [srgb8_encode(c.x), srgb8_encode(c.y), srgb8_encode(c.z), a],
            _ => [
                unorm8_encode(c.x),
                unorm8_encode(c.y),
                unorm8_encode(c.z),
                a,
            ],
        }
    }

    /// The linear colour of stored bytes (the inverse of [`ColorFormat::encode8`] on codes;
    /// for [`ColorFormat::Rgba32F`], unorm8 decoding).
    #[inline]
    pub fn decode8(self, b: [u8; 4]) -> Vec4 {
        let a = unorm8_decode(b[3]);
        match self {
            ColorFormat::Rgba8Srgb => Vec4::new(
                srgb8_decode(b[0]),
                srgb8_decode(b[1]),
                srgb8_decode(b[2]),
                a,
            ),
            _ => Vec4::new(
                unorm8_decode(b[0]),
                unorm8_decode(b[1]),
                unorm8_decode(b[2]),
                a,
            ),
        }
    }
}

impl ColorFormat {
    /// [`ColorFormat::encode8`] packed little-endian in a `u32` (R in the low byte), with the
    /// unorm channels rounded four at a time ([`unorm8_encode`]'s operations lane by lane).
    #[inline(always)]
    pub fn encode_packed(self, c: Vec4) -> u32 {
        if self == ColorFormat::Rgba8Srgb {
            return encode_packed_srgb(c);
        }
        unorm8_encode4(c)
    }

    /// [`ColorFormat::decode8`] of a packed sample (the unorm quotients four at a time: one
    /// correctly rounded division per lane, the same values).
    #[inline(always)]
    pub fn decode_packed(self, p: u32) -> Vec4 {
        if self == ColorFormat::Rgba8Srgb {
            return decode_packed_srgb(p);
        }
        let b = p.to_le_bytes();
        Vec4::new(
            f32::from(b[0]),
            f32::from(b[1]),
            f32::from(b[2]),
            f32::from(b[3]),
        ) / 255.0
    }
}

/// The sRGB8 arm of [`ColorFormat::encode_packed`] (out of line: table look-ups).
#[inline(never)]
fn encode_packed_srgb(c: Vec4) -> u32 {
    u32::from_le_bytes([srgb8_encode(c.x), srgb8_encode(c.y), srgb8_encode(c.z), 0])
        | (unorm8_encode4(c) & 0xFF00_0000)
}

/// The sRGB8 arm of [`ColorFormat::decode_packed`].
#[inline(never)]
fn decode_packed_srgb(p: u32) -> Vec4 {
    let b = p.to_le_bytes();
    Vec4::new(
        srgb8_decode(b[0]),
        srgb8_decode(b[1]),
        srgb8_decode(b[2]),
        unorm8_decode(b[3]),
    )
}

/// [`unorm8_encode`] of the four channels, packed little-endian (the same operations on a
/// 4-lane vector; glam's `max`/`min` return their second operand on NaN, as `clamp01`).
/// (Measured: the f64 form of the exact rounding, fewer operations but two-lane vectors,
/// makes the 8-bit "over" fill 25% slower.)
#[inline(always)]
pub(crate) fn unorm8_encode4(c: Vec4) -> u32 {
    let x = c.max(Vec4::ZERO).min(Vec4::ONE);
    let m = Vec4::splat(ROUND_MAGIC);
    let t = x * 255.0;
    let rp = t + m;
    let r = rp - m;
    let s = (x * 256.0 - t) - x;
    let half = Vec4::select(s.cmpgt(Vec4::ZERO), t + 0.5, t - 0.5);
    let fix = (r - t).abs().cmpeq(Vec4::splat(0.5)) & s.cmpne(Vec4::ZERO);
    let code = (Vec4::select(fix, half, r) + 8_388_608.0).to_array();
    let b = code.map(|v| v.to_bits() & 0xFF);
    b[0] | b[1] << 8 | b[2] << 16 | b[3] << 24
}

/// Clamps to [0, 1] with NaN and −0 mapped to +0, as two comparisons (`x > 0 ? x : 0`, then
/// `x < 1 ? x : 1`), which are one SIMD max and one min.
#[inline(always)]
fn clamp01(x: f32) -> f32 {
    let x = if x > 0.0 { x } else { 0.0 };
    if x < 1.0 { x } else { 1.0 }
}

/// 1.5·2^23: adding it to `0 ≤ t < 2^22` rounds `t` to an integer (ties to even) held in the
/// low mantissa bits of the sum.
const ROUND_MAGIC: f32 = 12_582_912.0;

/// `round(255·clamp(x, 0, 1))`, ties to even, NaN → 0, exactly, in f32 arithmetic (so
/// that 16 of them vectorise 4 or 8 to a register).
///
/// `t = fl(255·x)` rounds correctly unless `t` lands exactly on a half `k + ½`: a half
/// strictly between 255·x and `t` would be an f32 nearer to 255·x than `t`. On a half, the
/// sign of the exact `255·x − t` decides: `256·x − t` is exact (Sterbenz:
/// `256·x / t ∈ [½, 2]`), and subtracting `x` rounds `255·x − t` to an f32 of the same sign,
/// zero only for the one true tie `x = ½` (255·x = (2k+1)/2 needs 255 | 2k+1), which keeps
/// ties-to-even.
#[inline(always)]
pub fn unorm8_encode(x: f32) -> u8 {
    // Branch-free (selects), so that the 16-wide loop vectorises whatever the data: blending
    // two 8-bit colours half and half lands near halves often.
    let x = clamp01(x);
    let t = x * 255.0;
    let rp = t + ROUND_MAGIC;
    let r = rp - ROUND_MAGIC;
    let s = (x * 256.0 - t) - x;
    let half = if s > 0.0 { t + 0.5 } else { t - 0.5 };
    let code = if (r - t).abs() == 0.5 && s != 0.0 {
        half
    } else {
        r
    };
    // `code` is an integer in [0, 255]: adding 2^23 leaves it in the low mantissa bits (bit
    // operations vectorise where a saturating float → integer cast does not).
    ((code + 8_388_608.0).to_bits() & 0xFF) as u8
}

/// `b / 255` in f32 (computed as an f64 product rounded once to f32, which vectorises; a test
/// checks it equals the correctly rounded f32 quotient for all 256 codes).
#[inline(always)]
pub fn unorm8_decode(b: u8) -> f32 {
    (f64::from(b) * (1.0 / 255.0)) as f32
}

/// The sRGB OETF (linear → encoded) in f64.
fn oetf(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The sRGB EOTF (encoded → linear) in f64.
fn eotf(v: f64) -> f64 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The definition of the sRGB8 code of `x`: `round(255·oetf(clamp(x)))` in f64, half away
/// from zero (no value of the f64 OETF of an f32 lands exactly on a half; the tests would see
/// a disagreement with the table otherwise).
pub fn srgb8_encode_reference(x: f32) -> u8 {
    (255.0 * oetf(f64::from(clamp01(x)))).round() as u8
}

/// Bucket shift: buckets are the f32 values sharing their bits above bit 15.
const BUCKET_SHIFT: u32 = 15;
/// Number of buckets covering [0, 1] (1.0 is `0x3F80_0000`).
const BUCKETS: usize = (0x3F80_0000 >> BUCKET_SHIFT) + 1;

/// The sRGB8 tables: the code of each bucket's smallest value, the smallest f32 of each code,
/// and the decoded value of each code.
struct SrgbTables {
    bucket: Vec<u8>,
    /// `threshold[k]` = the smallest non-negative f32 whose code is ≥ k (k = 1..=255);
    /// `threshold[0] = 0` and `threshold[256] = ∞`.
    threshold: [f32; 257],
    decode: [f32; 256],
}

fn tables() -> &'static SrgbTables {
    static T: OnceLock<SrgbTables> = OnceLock::new();
    T.get_or_init(|| {
        let mut threshold = [0.0f32; 257];
        threshold[256] = f32::INFINITY;
        for (k, t) in threshold.iter_mut().enumerate().take(256).skip(1) {
            // Binary search over the bits of [0, 1] (the bits of non-negative floats sort like
            // their values) for the first value whose code reaches k.
            let (mut lo, mut hi) = (0u32, 0x3F80_0000u32);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if usize::from(srgb8_encode_reference(f32::from_bits(mid))) >= k {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            *t = f32::from_bits(lo);
        }
        let bucket = (0..BUCKETS)
            .map(|b| srgb8_encode_reference(f32::from_bits((b as u32) << BUCKET_SHIFT)))
            .collect();
        let mut decode = [0.0f32; 256];
        for (k, d) in decode.iter_mut().enumerate() {
            *d = eotf(k as f64 / 255.0) as f32;
        }
        SrgbTables {
            bucket,
            threshold,
            decode,
        }
    })
}

/// The sRGB8 code of a linear value: [`srgb8_encode_reference`] through the tables.
#[inline]
pub fn srgb8_encode(x: f32) -> u8 {
    let t = tables();
    let x = clamp01(x);
    let base = t.bucket[(x.to_bits() >> BUCKET_SHIFT) as usize];
    base + u8::from(x >= t.threshold[usize::from(base) + 1])
}

/// The linear value of an sRGB8 code.
#[inline]
pub fn srgb8_decode(b: u8) -> f32 {
    tables().decode[usize::from(b)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact real-number unorm8 code, from f64 rounding (ties to even).
    fn unorm8_reference(x: f32) -> u8 {
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        (f64::from(x) * 255.0).round_ties_even() as u8
    }

    #[test]
    fn unorm8_encode_is_exact_rounding() {
        // Every code's neighbourhood: the f32 values nearest to k ± ½ over 255 (where rounding
        // flips), a sweep, and the special values.
        let mut xs = vec![f32::NAN, -1.0, -0.0, 0.0, 1.0, 2.0, f32::INFINITY, 1e-40];
        let mut halves = 0;
        for k in 0..=254u32 {
            let mid = (f64::from(k) + 0.5) / 255.0;
            let m = mid as f32;
            // 255·x rounds onto k + ½ only within an ulp or two of the midpoint: ±64 ulp
            // covers those values (the tie correction) and their neighbours.
            for d in -64i32..=64 {
                let x = f32::from_bits((m.to_bits() as i32 + d) as u32);
                if x * 255.0 == k as f32 + 0.5 {
                    halves += 1;
                    // The 4-lane encoder with the half in one lane.
                    let mut c = [0.25, 0.5, 0.75, 1.0];
                    c[(k % 4) as usize] = x;
                    let want = c.map(unorm8_reference);
                    let f = ColorFormat::Rgba8Unorm;
                    assert_eq!(
                        f.encode_packed(Vec4::from_array(c)),
                        u32::from_le_bytes(want)
                    );
                }
                xs.push(x);
            }
        }
        // The tie correction is exercised: measured 256 values whose product rounds onto a
        // half. (An exhaustive run over all 2^30 f32 in [0, 1] against the f64 reference,
        // 20 s so not kept as a test, found no disagreement.)
        assert!(halves > 200, "{halves}");
        for k in 0..=255u32 {
            let m = ((f64::from(k) + 0.5) / 255.0) as f32;
            for d in -3i32..=3 {
                xs.push(f32::from_bits((m.to_bits() as i32 + d) as u32));
            }
        }
        xs.extend((0..=100_000).map(|k| k as f32 / 100_000.0));
        for x in xs {
            assert_eq!(unorm8_encode(x), unorm8_reference(x), "{x:e}");
        }
        // The packed 4-lane forms against the scalar functions (NaN, −0 and out-of-range
        // lanes included).
        for c in [
            [f32::NAN, -0.0, 2.0, 0.5],
            [-1.0, 1e-40, 0.999, f32::INFINITY],
            [0.2, 0.4, 0.6, 0.8],
        ] {
            let f = ColorFormat::Rgba8Unorm;
            assert_eq!(
                f.encode_packed(Vec4::from_array(c)),
                u32::from_le_bytes(c.map(unorm8_encode))
            );
        }
        // Decoding is the correctly rounded quotient, and then encoding returns every code.
        for b in 0..=255u8 {
            assert_eq!(unorm8_decode(b), f32::from(b) / 255.0);
            assert_eq!(unorm8_encode(unorm8_decode(b)), b);
        }
    }

    #[test]
    fn srgb8_table_equals_f64_definition() {
        // The table decides with one comparison only if no bucket spans two code boundaries:
        // check every bucket's first and last value against the definition (32k buckets).
        let t = tables();
        for b in 0..BUCKETS as u32 {
            let first = f32::from_bits(b << BUCKET_SHIFT);
            let last = f32::from_bits(((b + 1) << BUCKET_SHIFT) - 1).min(1.0);
            let (cf, cl) = (srgb8_encode_reference(first), srgb8_encode_reference(last));
            assert!(cl - cf <= 1, "bucket {b}");
            assert_eq!(srgb8_encode(first), cf);
            assert_eq!(srgb8_encode(last), cl);
        }
        // Each threshold and its neighbours (the only places where the code changes).
        for k in 1..=255 {
            let th = t.threshold[k];
            for d in -2i32..=2 {
                let x = f32::from_bits((th.to_bits() as i32 + d).max(0) as u32);
                assert_eq!(srgb8_encode(x), srgb8_encode_reference(x), "{x:e}");
            }
            assert_eq!(usize::from(srgb8_encode_reference(th)), k);
        }
        for x in [f32::NAN, -1.0, -0.0, 2.0, f32::INFINITY] {
            assert_eq!(srgb8_encode(x), srgb8_encode_reference(x));
        }
        // Codes survive decode → encode, and the known points of the curve.
        for b in 0..=255u8 {
            assert_eq!(srgb8_encode(srgb8_decode(b)), b);
        }
        assert_eq!(srgb8_encode(1.0), 255);
        // oetf(0.5) = 0.7354, 255·0.7354 = 187.5 → 188 (value 187.54).
        assert_eq!(srgb8_encode(0.5), 188);
    }

    #[test]
    fn color_format_round_trips_codes() {
        for f in [ColorFormat::Rgba8Unorm, ColorFormat::Rgba8Srgb] {
            for b in [[0, 1, 2, 3], [128, 200, 255, 17], [255, 255, 255, 255]] {
                assert_eq!(f.encode8(f.decode8(b)), b, "{f:?}");
                let p = u32::from_le_bytes(b);
                assert_eq!(f.decode_packed(p), f.decode8(b));
                assert_eq!(f.encode_packed(f.decode8(b)), p);
            }
            // Every code of every channel through the packed decode.
            for k in 0..=255u8 {
                let b = [k, k.wrapping_add(85), k.wrapping_add(170), k];
                let p = u32::from_le_bytes(b);
                assert_eq!(f.decode_packed(p), f.decode8(b));
                let c = Vec4::new(k as f32 / 200.0 - 0.1, 0.3, 1.2, k as f32 / 255.0);
                assert_eq!(f.encode_packed(c), u32::from_le_bytes(f.encode8(c)));
            }
        }
    }
}
