//! The texel types a texture stores: four-channel linear RGBA (`glam::Vec4`), one channel
//! (`f32`, e.g. height maps), or four 8-bit channels ([`Unorm8`], [`Srgb8`]: GL's `RGBA8` and
//! `SRGB8_ALPHA8`). Filtering runs in the decoded type ([`StoredTexel::Value`]) and converts
//! at the end.
//!
//! 8-bit decoding, the one rule every path follows (a lookup of an 8-bit texture is
//! bit-identical to a lookup of the f32 texture holding the decoded values):
//!
//! - unorm channels (all four of [`Unorm8`], alpha of [`Srgb8`]): `b/255` correctly rounded
//!   to f32 (one f32 division of exact operands);
//! - sRGB colour channels: the IEC 61966-2-1 EOTF of `b/255` evaluated in f64
//!   ([`infographe_color::rgb::srgb_decode`]) and rounded once to f32, the 256-entry table
//!   [`SRGB8_TO_LINEAR`].
//!
//! 8-bit quantisation (the mip levels of an 8-bit texture are 8-bit too, as GL stores them in
//! the texture's format): a linear value `v` becomes the code nearest to it *in the channel's
//! encoding*: unorm `round(255·v)` (computed exactly in f64, ties to even), sRGB the `k`
//! nearest to `255·OETF(v)`, found exactly as the number of decision thresholds
//! `EOTF((j + ½)/255)` (f64, `j = 0..254`) that `v` reaches; both clamped to `[0, 255]`.

use crate::mipmap;
use glam::Vec4;
use std::ops::{Add, Mul};
use std::sync::OnceLock;

/// A storable, filterable texel.
pub trait Texel:
    Copy + Send + Sync + std::fmt::Debug + 'static + Add<Output = Self> + Mul<f32, Output = Self>
{
    /// The zero texel (start of a weighted sum).
    const ZERO: Self;
    /// As RGBA; one channel reads as `(r, 0, 0, 1)` like a GL `RED` texture.
    fn to_vec4(self) -> Vec4;
    /// From RGBA (the border colour); one channel keeps red.
    fn from_vec4(v: Vec4) -> Self;
}

impl Texel for f32 {
    const ZERO: Self = 0.0;
    #[inline]
    fn to_vec4(self) -> Vec4 {
        Vec4::new(self, 0.0, 0.0, 1.0)
    }
    #[inline]
    fn from_vec4(v: Vec4) -> Self {
        v.x
    }
}

impl Texel for Vec4 {
    const ZERO: Self = Vec4::ZERO;
    #[inline]
    fn to_vec4(self) -> Vec4 {
        self
    }
    #[inline]
    fn from_vec4(v: Vec4) -> Self {
        v
    }
}

/// What a texture can store: a texel type with its decoded (filterable) value and its mip
/// step. The f32 types decode to themselves and box-filter; the 8-bit types decode by the
/// module's rule and quantise each box-filtered level back to 8 bits.
pub trait StoredTexel: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// The filterable value a stored texel decodes to.
    type Value: Texel;
    /// The decoded value (exact, by the module's rule).
    fn decode(self) -> Self::Value;
    /// One pyramid step: `src` (`w×h`) into `dst` (`max(1, w/2) × max(1, h/2)`), the exact
    /// box filter of [`crate::mipmap`] on the decoded values, re-encoded for 8-bit types.
    fn downsample(src: &[Self], w: usize, h: usize, dst: &mut [Self]);
}

impl StoredTexel for f32 {
    type Value = f32;
    #[inline(always)]
    fn decode(self) -> f32 {
        self
    }
    fn downsample(src: &[Self], w: usize, h: usize, dst: &mut [Self]) {
        mipmap::downsample(src, w, h, dst, &mut Vec::new());
    }
}

impl StoredTexel for Vec4 {
    type Value = Vec4;
    #[inline(always)]
    fn decode(self) -> Vec4 {
        self
    }
    fn downsample(src: &[Self], w: usize, h: usize, dst: &mut [Self]) {
        mipmap::downsample(src, w, h, dst, &mut Vec::new());
    }
}

/// An RGBA8 texel of linear unorm channels (GL `RGBA8`): channel `b` reads as `b/255`.
/// Transparent, so that a texel's memory is its four bytes (the fixed-point kernel's gathers
/// read texel pairs as 64-bit words).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[repr(transparent)]
pub struct Unorm8(pub [u8; 4]);

/// An RGBA8 texel of sRGB-encoded colour and linear alpha (GL `SRGB8_ALPHA8`): colour
/// channels read through [`SRGB8_TO_LINEAR`], alpha as `b/255`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Srgb8(pub [u8; 4]);

/// `b/255` correctly rounded to f32.
#[inline(always)]
pub fn unorm8_to_f32(b: u8) -> f32 {
    b as f32 / 255.0
}

/// The linear value of each 8-bit sRGB code: `srgb_decode(b/255)` in f64 rounded to f32
/// (written out by `reference/srgb8_table.py`; a test recomputes every entry).
pub static SRGB8_TO_LINEAR: [f32; 256] = {
    const BITS: [u32; 256] = [
        0x00000000, 0x399f22b4, 0x3a1f22b4, 0x3a6eb40e, 0x3a9f22b4, 0x3ac6eb61, 0x3aeeb40e,
        0x3b0b3e5d, 0x3b1f22b4, 0x3b33070a, 0x3b46eb61, 0x3b5b518e, 0x3b70f18f, 0x3b83e1c6,
        0x3b8fe616, 0x3b9c87fd, 0x3ba9c9b6, 0x3bb7ad6f, 0x3bc6354a, 0x3bd56360, 0x3be539c1,
        0x3bf5ba71, 0x3c0373b6, 0x3c0c6153, 0x3c15a705, 0x3c1f45be, 0x3c293e6b, 0x3c3391f7,
        0x3c3e4149, 0x3c494d44, 0x3c54b6c9, 0x3c607eb4, 0x3c6ca5df, 0x3c792d22, 0x3c830aa9,
        0x3c89af9f, 0x3c9085dc, 0x3c978dc6, 0x3c9ec7c2, 0x3ca63433, 0x3cadd37d, 0x3cb5a602,
        0x3cbdac21, 0x3cc5e63a, 0x3cce54ac, 0x3cd6f7d5, 0x3cdfd010, 0x3ce8ddba, 0x3cf2212d,
        0x3cfb9ac3, 0x3d02a56a, 0x3d0798dd, 0x3d0ca7e6, 0x3d11d2af, 0x3d171964, 0x3d1c7c30,
        0x3d21fb3c, 0x3d2796b2, 0x3d2d4ebb, 0x3d332381, 0x3d39152b, 0x3d3f23e4, 0x3d454fd2,
        0x3d4b991d, 0x3d51ffec, 0x3d588468, 0x3d5f26b6, 0x3d65e6fd, 0x3d6cc563, 0x3d73c20e,
        0x3d7add24, 0x3d810b65, 0x3d84b793, 0x3d88732e, 0x3d8c3e48, 0x3d9018f4, 0x3d940344,
        0x3d97fd49, 0x3d9c0715, 0x3da020ba, 0x3da44a4a, 0x3da883d6, 0x3daccd6f, 0x3db12727,
        0x3db5910f, 0x3dba0b38, 0x3dbe95b3, 0x3dc33090, 0x3dc7dbe0, 0x3dcc97b4, 0x3dd1641d,
        0x3dd6412b, 0x3ddb2eee, 0x3de02d76, 0x3de53cd4, 0x3dea5d18, 0x3def8e51, 0x3df4d090,
        0x3dfa23e5, 0x3dff885e, 0x3e027f06, 0x3e05427f, 0x3e080ea2, 0x3e0ae377, 0x3e0dc104,
        0x3e10a753, 0x3e13966a, 0x3e168e51, 0x3e198f0f, 0x3e1c98ac, 0x3e1fab30, 0x3e22c6a1,
        0x3e25eb07, 0x3e29186a, 0x3e2c4ed0, 0x3e2f8e42, 0x3e32d6c5, 0x3e362862, 0x3e39831f,
        0x3e3ce703, 0x3e405417, 0x3e43ca60, 0x3e4749e6, 0x3e4ad2af, 0x3e4e64c3, 0x3e520029,
        0x3e55a4e7, 0x3e595305, 0x3e5d0a89, 0x3e60cb7a, 0x3e6495df, 0x3e6869be, 0x3e6c471f,
        0x3e702e07, 0x3e741e7e, 0x3e78188b, 0x3e7c1c33, 0x3e8014bf, 0x3e822039, 0x3e84308b,
        0x3e8645b8, 0x3e885fc3, 0x3e8a7eb0, 0x3e8ca281, 0x3e8ecb3b, 0x3e90f8df, 0x3e932b72,
        0x3e9562f6, 0x3e979f6f, 0x3e99e0e0, 0x3e9c274c, 0x3e9e72b6, 0x3ea0c321, 0x3ea31890,
        0x3ea57307, 0x3ea7d288, 0x3eaa3716, 0x3eaca0b6, 0x3eaf0f68, 0x3eb18332, 0x3eb3fc15,
        0x3eb67a14, 0x3eb8fd34, 0x3ebb8576, 0x3ebe12de, 0x3ec0a56e, 0x3ec33d2a, 0x3ec5da14,
        0x3ec87c30, 0x3ecb2380, 0x3ecdd008, 0x3ed081ca, 0x3ed338c9, 0x3ed5f508, 0x3ed8b68a,
        0x3edb7d52, 0x3ede4963, 0x3ee11abf, 0x3ee3f169, 0x3ee6cd65, 0x3ee9aeb5, 0x3eec955b,
        0x3eef815c, 0x3ef272b8, 0x3ef56974, 0x3ef86593, 0x3efb6716, 0x3efe6e00, 0x3f00bd2b,
        0x3f02460c, 0x3f03d1a5, 0x3f055ff7, 0x3f06f104, 0x3f0884cd, 0x3f0a1b54, 0x3f0bb499,
        0x3f0d509f, 0x3f0eef65, 0x3f1090ef, 0x3f12353d, 0x3f13dc50, 0x3f15862a, 0x3f1732cc,
        0x3f18e237, 0x3f1a946e, 0x3f1c4970, 0x3f1e0140, 0x3f1fbbde, 0x3f21794d, 0x3f23398c,
        0x3f24fc9f, 0x3f26c285, 0x3f288b41, 0x3f2a56d2, 0x3f2c253c, 0x3f2df67f, 0x3f2fca9c,
        0x3f31a194, 0x3f337b6a, 0x3f35581d, 0x3f3737b0, 0x3f391a24, 0x3f3aff7a, 0x3f3ce7b2,
        0x3f3ed2cf, 0x3f40c0d2, 0x3f42b1bc, 0x3f44a58e, 0x3f469c49, 0x3f4895ef, 0x3f4a9280,
        0x3f4c91ff, 0x3f4e946c, 0x3f5099c9, 0x3f52a216, 0x3f54ad56, 0x3f56bb88, 0x3f58ccaf,
        0x3f5ae0cc, 0x3f5cf7df, 0x3f5f11ea, 0x3f612eef, 0x3f634eee, 0x3f6571e9, 0x3f6797e0,
        0x3f69c0d5, 0x3f6becca, 0x3f6e1bbf, 0x3f704db5, 0x3f7282ae, 0x3f74baab, 0x3f76f5ae,
        0x3f7933b6, 0x3f7b74c6, 0x3f7db8de, 0x3f800000,
    ];
    let mut t = [0.0f32; 256];
    let mut i = 0;
    while i < 256 {
        t[i] = f32::from_bits(BITS[i]);
        i += 1;
    }
    t
};

impl StoredTexel for Unorm8 {
    type Value = Vec4;
    #[inline(always)]
    fn decode(self) -> Vec4 {
        let [r, g, b, a] = self.0;
        Vec4::new(
            unorm8_to_f32(r),
            unorm8_to_f32(g),
            unorm8_to_f32(b),
            unorm8_to_f32(a),
        )
    }
    fn downsample(src: &[Self], w: usize, h: usize, dst: &mut [Self]) {
        downsample8(src, w, h, dst, |v| {
            Unorm8([
                quantise_unorm8(v.x),
                quantise_unorm8(v.y),
                quantise_unorm8(v.z),
                quantise_unorm8(v.w),
            ])
        });
    }
}

impl StoredTexel for Srgb8 {
    type Value = Vec4;
    #[inline(always)]
    fn decode(self) -> Vec4 {
        let [r, g, b, a] = self.0;
        Vec4::new(
            SRGB8_TO_LINEAR[r as usize],
            SRGB8_TO_LINEAR[g as usize],
            SRGB8_TO_LINEAR[b as usize],
            unorm8_to_f32(a),
        )
    }
    fn downsample(src: &[Self], w: usize, h: usize, dst: &mut [Self]) {
        downsample8(src, w, h, dst, |v| {
            Srgb8([
                quantise_srgb8(v.x),
                quantise_srgb8(v.y),
                quantise_srgb8(v.z),
                quantise_unorm8(v.w),
            ])
        });
    }
}

/// The 8-bit mip step: decode `src`, box-filter it exactly as an f32 level would be, encode.
fn downsample8<S: StoredTexel<Value = Vec4>>(
    src: &[S],
    w: usize,
    h: usize,
    dst: &mut [S],
    encode: impl Fn(Vec4) -> S,
) {
    let decoded: Vec<Vec4> = src.iter().map(|t| t.decode()).collect();
    let mut out = vec![Vec4::ZERO; dst.len()];
    mipmap::downsample(&decoded, w, h, &mut out, &mut Vec::new());
    for (d, v) in dst.iter_mut().zip(out) {
        *d = encode(v);
    }
}

/// The unorm code nearest to `v`: `round(255·v)` (exact in f64, ties to even), clamped to
/// `[0, 255]`, NaN to 0.
pub fn quantise_unorm8(v: f32) -> u8 {
    let x = (255.0 * v as f64).round_ties_even();
    if x >= 0.0 { x.min(255.0) as u8 } else { 0 }
}

/// The sRGB code nearest to linear `v` in the encoded domain: the number of decision
/// thresholds `EOTF((j + ½)/255)` (f64) at or below `v`, so exactly `round(255·OETF(v))` up
/// to the f64 evaluation of the thresholds; clamped to `[0, 255]`, NaN to 0.
pub fn quantise_srgb8(v: f32) -> u8 {
    static THRESHOLDS: OnceLock<[f64; 255]> = OnceLock::new();
    let t = THRESHOLDS.get_or_init(|| {
        std::array::from_fn(|j| infographe_color::rgb::srgb_decode((j as f64 + 0.5) / 255.0))
    });
    let v = v as f64;
    // NaN compares false with every threshold: code 0.
    t.partition_point(|&x| x <= v) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texel_srgb8_table_is_f64_eotf_rounded() {
        for b in 0..=255u8 {
            let e = infographe_color::rgb::srgb_decode(b as f64 / 255.0) as f32;
            assert_eq!(
                SRGB8_TO_LINEAR[b as usize].to_bits(),
                e.to_bits(),
                "code {b}"
            );
        }
    }

    #[test]
    fn texel_unorm8_is_correctly_rounded_quotient() {
        // f32 division of exact operands is correctly rounded; compare with the f64 quotient
        // rounded once (exact in f64 to 2^-53, far from an f32 tie for these 256 values).
        for b in 0..=255u8 {
            assert_eq!(unorm8_to_f32(b), (b as f64 / 255.0) as f32, "code {b}");
        }
    }

    #[test]
    fn texel_quantise_inverts_decode_and_picks_nearest() {
        for b in 0..=255u8 {
            assert_eq!(quantise_unorm8(unorm8_to_f32(b)), b);
            assert_eq!(quantise_srgb8(SRGB8_TO_LINEAR[b as usize]), b);
        }
        // Nearest in the encoding: against the brute-force argmin over all codes, on values
        // between codes (the f64 OETF of the colour crate as the encoding).
        let mut v = 0.0f32;
        while v <= 1.0 {
            let enc = infographe_color::rgb::srgb_encode(v as f64) * 255.0;
            let best_srgb = (0..=255u8)
                .min_by(|&a, &b| {
                    (a as f64 - enc)
                        .abs()
                        .partial_cmp(&(b as f64 - enc).abs())
                        .unwrap()
                })
                .unwrap();
            assert_eq!(quantise_srgb8(v), best_srgb, "{v}");
            let best_unorm = (255.0 * v as f64).round() as u8;
            assert_eq!(quantise_unorm8(v), best_unorm, "{v}");
            v += 0.000_613;
        }
        assert_eq!(quantise_unorm8(-1.0), 0);
        assert_eq!(quantise_unorm8(2.0), 255);
        assert_eq!(quantise_unorm8(f32::NAN), 0);
        assert_eq!(quantise_srgb8(-1.0), 0);
        assert_eq!(quantise_srgb8(2.0), 255);
        assert_eq!(quantise_srgb8(f32::NAN), 0);
    }
}
