//! Interpolating colours (the course's "L'interpolation" of colours) in four spaces, and
//! gradient strips showing how they differ, returned as pixel buffers (this crate writes
//! no files; `cargo xtask gradients` does).
//!
//! Inputs and outputs are linear sRGB; each space maps both ends into its coordinates,
//! mixes linearly there, and maps back:
//! - linear RGB: physically right for mixing light (a 50 % blend of black and white is
//!   half the luminance), but the midpoint looks light (L* ≈ 76);
//! - sRGB-encoded: what naive 8-bit code does; the black–white midpoint looks mid-grey
//!   (L* ≈ 53) but colour blends darken (red–green goes through a muddy brown);
//! - CIELAB (D65): perceptually more even lightness, hue can drift (blue → purple);
//! - Oklab: perceptually even, and hue-preserving for blues.

use crate::lab::{lab_to_xyz, oklab_to_xyz, xyz_to_lab, xyz_to_oklab};
use crate::rgb::{
    Rgb, linear_srgb_to_xyz, srgb_decode, srgb_encode, srgb_encode_u8, xyz_to_linear_srgb,
};
use crate::{Chromaticity, ColorError};

/// The space colours are interpolated in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Space {
    /// Linear (scene-referred) sRGB.
    LinearRgb,
    /// Transfer-encoded sRGB (what 8-bit image code blends).
    SrgbEncoded,
    /// CIELAB relative to D65.
    Lab,
    /// Oklab.
    Oklab,
}

impl Space {
    /// All spaces, in the order the gradient strips show them.
    pub const ALL: [Space; 4] = [
        Space::LinearRgb,
        Space::SrgbEncoded,
        Space::Lab,
        Space::Oklab,
    ];

    /// A short lowercase name (file names, labels).
    pub fn name(self) -> &'static str {
        match self {
            Space::LinearRgb => "linear_rgb",
            Space::SrgbEncoded => "srgb_encoded",
            Space::Lab => "lab",
            Space::Oklab => "oklab",
        }
    }

    fn rgb_to_coords(self, c: Rgb) -> [f64; 3] {
        let white = d65();
        match self {
            Space::LinearRgb => c.to_array(),
            Space::SrgbEncoded => c.to_array().map(srgb_encode),
            Space::Lab => {
                // The D65 white is non-zero, so CIELAB cannot fail here.
                let l = xyz_to_lab(linear_srgb_to_xyz(c), white).unwrap_or(crate::lab::Lab {
                    l: 0.0,
                    a: 0.0,
                    b: 0.0,
                });
                [l.l, l.a, l.b]
            }
            Space::Oklab => {
                let o = xyz_to_oklab(linear_srgb_to_xyz(c));
                [o.l, o.a, o.b]
            }
        }
    }

    fn coords_to_rgb(self, v: [f64; 3]) -> Rgb {
        match self {
            Space::LinearRgb => Rgb::from_array(v),
            Space::SrgbEncoded => Rgb::from_array(v.map(srgb_decode)),
            Space::Lab => xyz_to_linear_srgb(lab_to_xyz(
                crate::lab::Lab {
                    l: v[0],
                    a: v[1],
                    b: v[2],
                },
                d65(),
            )),
            Space::Oklab => xyz_to_linear_srgb(oklab_to_xyz(crate::lab::Oklab {
                l: v[0],
                a: v[1],
                b: v[2],
            })),
        }
    }
}

fn d65() -> crate::Xyz {
    crate::Xyz::new(
        Chromaticity::D65.x / Chromaticity::D65.y,
        1.0,
        (1.0 - Chromaticity::D65.x - Chromaticity::D65.y) / Chromaticity::D65.y,
    )
}

/// `a` at `t = 0`, `b` at `t = 1`, mixed linearly in `space` (linear sRGB in and out; `t`
/// outside [0, 1] extrapolates).
pub fn mix(a: Rgb, b: Rgb, t: f64, space: Space) -> Rgb {
    let (ca, cb) = (space.rgb_to_coords(a), space.rgb_to_coords(b));
    space.coords_to_rgb(std::array::from_fn(|k| ca[k] + t * (cb[k] - ca[k])))
}

/// An 8-bit RGB image, rows top to bottom, 3 bytes per pixel, sRGB-encoded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PixelBuffer {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width · height · 3` bytes, R, G, B.
    pub data: Vec<u8>,
}

/// Largest accepted gradient side, to refuse absurd allocations.
pub const MAX_SIDE: u32 = 16384;

/// A horizontal gradient strip from `a` (left) to `b` (right) mixed in `space`: column `i`
/// is `t = i / (width − 1)` so both end columns are exact. Colours leaving the sRGB gamut
/// (possible in Lab / Oklab) are clamped per channel when encoded.
pub fn gradient_strip(
    a: Rgb,
    b: Rgb,
    width: u32,
    height: u32,
    space: Space,
) -> Result<PixelBuffer, ColorError> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(ColorError::InvalidImageSize { width, height });
    }
    let row: Vec<u8> = (0..width)
        .flat_map(|i| {
            let t = if width == 1 {
                0.0
            } else {
                f64::from(i) / f64::from(width - 1)
            };
            mix(a, b, t, space).to_array().map(srgb_encode_u8)
        })
        .collect();
    let data = (0..height).flat_map(|_| row.iter().copied()).collect();
    Ok(PixelBuffer {
        width,
        height,
        data,
    })
}

/// The four strips of [`Space::ALL`] stacked top to bottom (each `band_height` tall), for a
/// side-by-side comparison.
pub fn gradient_comparison(
    a: Rgb,
    b: Rgb,
    width: u32,
    band_height: u32,
) -> Result<PixelBuffer, ColorError> {
    let mut data = Vec::new();
    for s in Space::ALL {
        data.extend(gradient_strip(a, b, width, band_height, s)?.data);
    }
    Ok(PixelBuffer {
        width,
        height: band_height * 4,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lab::delta_e_76;

    const RED: Rgb = Rgb::new(1.0, 0.0, 0.0);
    const GREEN: Rgb = Rgb::new(0.0, 1.0, 0.0);
    const BLACK: Rgb = Rgb::new(0.0, 0.0, 0.0);
    const WHITE: Rgb = Rgb::new(1.0, 1.0, 1.0);

    #[test]
    fn ends_are_exact_in_every_space() {
        // Each space's forward + inverse map: ~1e-15 per step, a few steps (Lab/Oklab go
        // through XYZ and a cube root): asserted 1e-12.
        for s in Space::ALL {
            for (a, b) in [
                (RED, GREEN),
                (BLACK, WHITE),
                (Rgb::new(0.2, 0.4, 0.9), Rgb::new(0.9, 0.7, 0.1)),
            ] {
                let (m0, m1) = (mix(a, b, 0.0, s), mix(a, b, 1.0, s));
                for k in 0..3 {
                    assert!((m0.to_array()[k] - a.to_array()[k]).abs() < 1e-12, "{s:?}");
                    assert!((m1.to_array()[k] - b.to_array()[k]).abs() < 1e-12, "{s:?}");
                }
            }
        }
    }

    #[test]
    fn black_white_midpoints_follow_each_space() {
        // Linear: 0.5 linear. Encoded: encoded 0.5, i.e. linear ((0.5+0.055)/1.055)^2.4.
        // Lab: L* = 50, i.e. Y = ((50+16)/116)^3. Each from the space's own definition.
        let lin = mix(BLACK, WHITE, 0.5, Space::LinearRgb);
        assert!((lin.g - 0.5).abs() < 1e-15);
        let enc = mix(BLACK, WHITE, 0.5, Space::SrgbEncoded);
        assert!((enc.g - ((0.5f64 + 0.055) / 1.055).powf(2.4)).abs() < 1e-15);
        let lab = mix(BLACK, WHITE, 0.5, Space::Lab);
        let y = linear_srgb_to_xyz(lab).y;
        assert!((y - (66.0f64 / 116.0).powi(3)).abs() < 1e-12, "{y}");
        // Oklab: L = 0.5 means LMS = 0.125 of the white's, Y ≈ 0.125 (the white's Oklab L
        // is 1 − 1.2e-6, see lab.rs, so Y is 0.125 to ~4e-6).
        let ok = mix(BLACK, WHITE, 0.5, Space::Oklab);
        assert!((linear_srgb_to_xyz(ok).y - 0.125).abs() < 1e-5);
    }

    #[test]
    fn spaces_give_visibly_different_red_green_midpoints() {
        // The point of the strips: the four midpoints differ by more than a just-noticeable
        // difference pairwise (ΔE*ab ≈ 2.3, Mahy, Van Eycken & Oosterlinck 1994; Sharma,
        // Digital Color Imaging Handbook §1.7). Measured: the closest pair is Lab vs Oklab,
        // 5.23; every other pair is ≥ 14.4.
        let white = d65();
        let mids: Vec<_> = Space::ALL
            .iter()
            .map(|&s| xyz_to_lab(linear_srgb_to_xyz(mix(RED, GREEN, 0.5, s)), white).unwrap())
            .collect();
        for i in 0..4 {
            for j in i + 1..4 {
                assert!(delta_e_76(mids[i], mids[j]) > 2.3, "{i} {j}: {mids:?}");
            }
        }
        // Encoded blending is darker than linear blending (the "muddy" midpoint).
        assert!(mids[1].l < mids[0].l);
    }

    #[test]
    fn gradient_strip_layout_and_errors() {
        let g = gradient_strip(BLACK, WHITE, 5, 2, Space::LinearRgb).unwrap();
        assert_eq!(g.data.len(), 5 * 2 * 3);
        assert_eq!(&g.data[0..3], &[0, 0, 0]);
        assert_eq!(&g.data[12..15], &[255, 255, 255]);
        // Second row repeats the first.
        assert_eq!(&g.data[0..15], &g.data[15..30]);
        // Middle column, linear 0.5, encodes to 0.7354 → code 188.
        assert_eq!(g.data[6], srgb_encode_u8(0.5));
        assert!(gradient_strip(BLACK, WHITE, 0, 2, Space::Lab).is_err());
        assert!(gradient_strip(BLACK, WHITE, 2, MAX_SIDE + 1, Space::Lab).is_err());
        let one = gradient_strip(RED, GREEN, 1, 1, Space::Oklab).unwrap();
        assert_eq!(one.data, vec![255, 0, 0]);
        let all = gradient_comparison(RED, GREEN, 8, 3).unwrap();
        assert_eq!((all.width, all.height, all.data.len()), (8, 12, 8 * 12 * 3));
    }
}
