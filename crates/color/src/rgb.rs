//! RGB colour spaces from primaries and a white point, sRGB (IEC 61966-2-1) with its
//! transfer function, and gamut tests.

use std::sync::OnceLock;

use crate::mat3::{self, Mat3};
use crate::{Chromaticity, ColorError, Xyz};

/// An RGB triple. Whether it is linear or transfer-encoded is said by the function that
/// produced it; everything in this crate is linear unless its name says `encoded`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
}

impl Rgb {
    /// Builds from components.
    pub const fn new(r: f64, g: f64, b: f64) -> Self {
        Self { r, g, b }
    }

    /// The components as an array.
    pub const fn to_array(self) -> [f64; 3] {
        [self.r, self.g, self.b]
    }

    /// From an array `[r, g, b]`.
    pub const fn from_array(a: [f64; 3]) -> Self {
        Self {
            r: a[0],
            g: a[1],
            b: a[2],
        }
    }

    /// Component-wise product: the course's light × surface, `(I_r k_r, I_g k_g, I_b k_b)`.
    pub fn modulate(self, other: Rgb) -> Rgb {
        Rgb::new(self.r * other.r, self.g * other.g, self.b * other.b)
    }

    /// Whether every component is in `[-tolerance, 1 + tolerance]`.
    pub fn in_unit_cube(self, tolerance: f64) -> bool {
        self.to_array()
            .iter()
            .all(|&c| c >= -tolerance && c <= 1.0 + tolerance)
    }
}

/// An RGB colour space: three primaries and a white point, all as xy chromaticities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RgbSpace {
    /// Red primary.
    pub red: Chromaticity,
    /// Green primary.
    pub green: Chromaticity,
    /// Blue primary.
    pub blue: Chromaticity,
    /// White point (RGB = (1, 1, 1) maps to it with Y = 1).
    pub white: Chromaticity,
}

/// sRGB / Rec. 709 primaries with the D65 white of IEC 61966-2-1.
pub const SRGB: RgbSpace = RgbSpace {
    red: Chromaticity { x: 0.64, y: 0.33 },
    green: Chromaticity { x: 0.30, y: 0.60 },
    blue: Chromaticity { x: 0.15, y: 0.06 },
    white: Chromaticity::D65,
};

/// The linear-sRGB → XYZ matrix as published (4 decimals) in IEC 61966-2-1:1999.
pub const SRGB_TO_XYZ_PUBLISHED: Mat3 = [
    [0.4124, 0.3576, 0.1805],
    [0.2126, 0.7152, 0.0722],
    [0.0193, 0.1192, 0.9505],
];

/// The XYZ → linear-sRGB matrix as published (4 decimals) in IEC 61966-2-1:1999.
pub const XYZ_TO_SRGB_PUBLISHED: Mat3 = [
    [3.2406, -1.5372, -0.4986],
    [-0.9689, 1.8758, 0.0415],
    [0.0557, -0.2040, 1.0570],
];

impl RgbSpace {
    /// The normalised primary matrix (SMPTE RP 177): columns are the primaries' XYZ
    /// (Y = 1) scaled by `S = P⁻¹·W` so that RGB = (1, 1, 1) gives the white with Y = 1.
    pub fn rgb_to_xyz_matrix(&self) -> Result<Mat3, ColorError> {
        let col = |c: Chromaticity| c.to_xyz(1.0);
        let (r, g, b) = (col(self.red)?, col(self.green)?, col(self.blue)?);
        let p = [[r.x, g.x, b.x], [r.y, g.y, b.y], [r.z, g.z, b.z]];
        let w = self.white.to_xyz(1.0)?;
        let s = mat3::solve(&p, w.to_array())?;
        Ok(mat3::mul(&p, &mat3::diagonal(s)))
    }

    /// The inverse of [`RgbSpace::rgb_to_xyz_matrix`].
    pub fn xyz_to_rgb_matrix(&self) -> Result<Mat3, ColorError> {
        mat3::inverse(&self.rgb_to_xyz_matrix()?)
    }

    /// Whether `xy` lies in the primaries' triangle (edges included, up to `1e-12` to
    /// absorb rounding on the edges themselves).
    pub fn contains_chromaticity(&self, xy: Chromaticity) -> bool {
        let cross = |a: Chromaticity, b: Chromaticity| {
            (b.x - a.x) * (xy.y - a.y) - (b.y - a.y) * (xy.x - a.x)
        };
        let d = [
            cross(self.red, self.green),
            cross(self.green, self.blue),
            cross(self.blue, self.red),
        ];
        d.iter().all(|&v| v >= -1e-12) || d.iter().all(|&v| v <= 1e-12)
    }
}

/// The derived linear-sRGB → XYZ matrix (cached).
pub fn srgb_to_xyz_matrix() -> &'static Mat3 {
    static M: OnceLock<Mat3> = OnceLock::new();
    // SRGB's primaries are not collinear, so the derivation cannot fail.
    M.get_or_init(|| SRGB.rgb_to_xyz_matrix().unwrap_or(mat3::IDENTITY))
}

/// The derived XYZ → linear-sRGB matrix (cached).
pub fn xyz_to_srgb_matrix() -> &'static Mat3 {
    static M: OnceLock<Mat3> = OnceLock::new();
    M.get_or_init(|| SRGB.xyz_to_rgb_matrix().unwrap_or(mat3::IDENTITY))
}

/// Linear sRGB → XYZ (D65 white has Y = 1).
pub fn linear_srgb_to_xyz(c: Rgb) -> Xyz {
    Xyz::from_array(mat3::mul_vec(srgb_to_xyz_matrix(), c.to_array()))
}

/// XYZ → linear sRGB (out-of-gamut colours give components outside [0, 1]).
pub fn xyz_to_linear_srgb(c: Xyz) -> Rgb {
    Rgb::from_array(mat3::mul_vec(xyz_to_srgb_matrix(), c.to_array()))
}

/// Whether `c` is inside the sRGB gamut volume (linear components within
/// `[-tolerance, 1 + tolerance]`).
pub fn xyz_in_srgb_gamut(c: Xyz, tolerance: f64) -> bool {
    xyz_to_linear_srgb(c).in_unit_cube(tolerance)
}

/// The sRGB transfer function (linear → encoded), IEC 61966-2-1: `12.92·v` below
/// 0.0031308, `1.055·v^(1/2.4) − 0.055` above. Negative inputs are mirrored (the extended
/// sRGB convention) so that out-of-gamut colours survive a round trip.
pub fn srgb_encode(v: f64) -> f64 {
    let a = v.abs();
    let e = if a <= 0.0031308 {
        12.92 * a
    } else {
        1.055 * a.powf(1.0 / 2.4) - 0.055
    };
    e.copysign(v)
}

/// The inverse sRGB transfer function (encoded → linear), threshold 0.04045; negative
/// inputs mirrored like [`srgb_encode`].
pub fn srgb_decode(e: f64) -> f64 {
    let a = e.abs();
    let v = if a <= 0.04045 {
        a / 12.92
    } else {
        ((a + 0.055) / 1.055).powf(2.4)
    };
    v.copysign(e)
}

/// [`srgb_encode`] in f32, the renderer's fast path.
pub fn srgb_encode_f32(v: f32) -> f32 {
    let a = v.abs();
    let e = if a <= 0.003_130_8 {
        12.92 * a
    } else {
        1.055 * a.powf(1.0 / 2.4) - 0.055
    };
    e.copysign(v)
}

/// [`srgb_decode`] in f32.
pub fn srgb_decode_f32(e: f32) -> f32 {
    let a = e.abs();
    let v = if a <= 0.040_45 {
        a / 12.92
    } else {
        ((a + 0.055) / 1.055).powf(2.4)
    };
    v.copysign(e)
}

/// Linear value → 8-bit sRGB code (clamped to [0, 1], rounded to nearest; NaN → 0).
pub fn srgb_encode_u8(v: f64) -> u8 {
    let e = srgb_encode(v.clamp(0.0, 1.0));
    if e.is_nan() {
        0
    } else {
        (e * 255.0 + 0.5).floor() as u8
    }
}

/// Encoded sRGB (components in [0, 1]) → XYZ.
pub fn encoded_srgb_to_xyz(c: Rgb) -> Xyz {
    linear_srgb_to_xyz(Rgb::new(
        srgb_decode(c.r),
        srgb_decode(c.g),
        srgb_decode(c.b),
    ))
}

/// XYZ → encoded sRGB (no clamping).
pub fn xyz_to_encoded_srgb(c: Xyz) -> Rgb {
    let l = xyz_to_linear_srgb(c);
    Rgb::new(srgb_encode(l.r), srgb_encode(l.g), srgb_encode(l.b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Illuminant, Observer, fixture};

    fn max_abs(a: &Mat3, b: &Mat3) -> f64 {
        (0..9)
            .map(|k| (a[k / 3][k % 3] - b[k / 3][k % 3]).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn derived_matrices_match_colour_science() {
        // colour-science derives the same normalised primary matrix; the computation order
        // differs (numpy solve vs adjugate), so agreement is a few ulps of entries ≤ 3.3:
        // measured 4e-16, asserted 1e-14 absolute (well inside the 1e-6 relative).
        let fwd = fixture::records("matrix")
            .into_iter()
            .find(|r| r[0] == "srgb_to_xyz")
            .unwrap();
        let inv = fixture::records("matrix")
            .into_iter()
            .find(|r| r[0] == "xyz_to_srgb")
            .unwrap();
        assert!(max_abs(srgb_to_xyz_matrix(), &fixture::mat(&fwd[1..])) < 1e-14);
        assert!(max_abs(xyz_to_srgb_matrix(), &fixture::mat(&inv[1..])) < 1e-14);
    }

    #[test]
    fn derived_matrix_matches_published_to_its_rounding() {
        // The standard prints 4 decimals: each entry is within half a unit of the 4th
        // decimal (5e-5) of the exact derivation (measured max 3.9e-5).
        assert!(max_abs(srgb_to_xyz_matrix(), &SRGB_TO_XYZ_PUBLISHED) <= 5e-5);
        // The published inverse is the 4-decimal rounding of the inverse of the *rounded*
        // forward matrix (measured 4.4e-5 ≤ 5e-5), not of the exact one: against the exact
        // inverse it is off by 3.7e-4, i.e. the forward rounding (5e-5) amplified by the
        // inverse's norm (~5).
        let inv_published_forward = mat3::inverse(&SRGB_TO_XYZ_PUBLISHED).unwrap();
        assert!(max_abs(&inv_published_forward, &XYZ_TO_SRGB_PUBLISHED) <= 5e-5);
        let d = max_abs(xyz_to_srgb_matrix(), &XYZ_TO_SRGB_PUBLISHED);
        assert!(d > 5e-5 && d < 4e-4, "{d}");
    }

    #[test]
    fn white_maps_to_ones() {
        // By construction M·(1,1,1) = W; rounding only.
        let w = linear_srgb_to_xyz(Rgb::new(1.0, 1.0, 1.0));
        let d65 = Chromaticity::D65.to_xyz(1.0).unwrap();
        assert!(w.max_relative_difference(d65, 0.0) < 1e-15);
    }

    #[test]
    fn spectral_d65_maps_to_rgb_ones() {
        // The integrated D65 has xy = (0.312727, 0.329023), while the sRGB white is that
        // rounded to 4 decimals, (0.3127, 0.3290). The 1e-4 holds for the tabulated
        // white (see `white_maps_to_ones`: 1e-15) but not for the spectral one: measured
        // max |RGB − 1| = 2.42e-4 (blue). The bound that rounding permits is the worst RGB
        // of a white moved by ±5e-5 in x and y, computed here (~5e-4): assert within it.
        let rgb_of =
            |x: f64, y: f64| xyz_to_linear_srgb(Chromaticity::new(x, y).to_xyz(1.0).unwrap());
        let mut bound = 0.0f64;
        for (dx, dy) in [(5e-5, 5e-5), (5e-5, -5e-5), (-5e-5, 5e-5), (-5e-5, -5e-5)] {
            let c = rgb_of(0.3127 + dx, 0.3290 + dy);
            bound = c
                .to_array()
                .iter()
                .fold(bound, |m, &v| m.max((v - 1.0).abs()));
        }
        let w = Illuminant::D65.white_point(Observer::Cie1931);
        let rgb = xyz_to_linear_srgb(w);
        let dev = rgb
            .to_array()
            .iter()
            .fold(0.0f64, |m, &v| m.max((v - 1.0).abs()));
        assert!(
            dev > 1e-4 && dev <= bound && bound < 1e-3,
            "{rgb:?} {bound}"
        );
        // Normalised the other way (the spectral white as the white point), D65 → (1, 1, 1)
        // exactly up to rounding.
        let own = RgbSpace {
            white: w.chromaticity().unwrap(),
            ..SRGB
        };
        let m = own.xyz_to_rgb_matrix().unwrap();
        for c in mat3::mul_vec(&m, w.to_array()) {
            assert!((c - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn srgb_to_xyz_matches_colour_science() {
        // Same transfer function (pow in libm vs numpy: ≤ 1 ulp) and the same derived
        // matrix: measured ≤ 4e-16 relative; asserted 1e-12 relative with a 1e-12 floor
        // for near-black components.
        for r in fixture::records("srgb") {
            let enc = Rgb::new(fixture::num(r[0]), fixture::num(r[1]), fixture::num(r[2]));
            let lin = Rgb::new(fixture::num(r[3]), fixture::num(r[4]), fixture::num(r[5]));
            let xyz = fixture::xyz(&r[6..9]);
            for (a, b) in [srgb_decode(enc.r), srgb_decode(enc.g), srgb_decode(enc.b)]
                .iter()
                .zip(lin.to_array())
            {
                assert!((a - b).abs() <= 1e-14 * b.abs().max(1e-3));
            }
            let got = encoded_srgb_to_xyz(enc);
            assert!(
                got.max_relative_difference(xyz, 1e-12) < 1e-12,
                "{r:?}: {got:?}"
            );
            // Round trip through XYZ: the matrix pair is inverse to ~1e-16 and the transfer
            // functions to a few ulps; the issue asks 1e-6.
            let back = xyz_to_encoded_srgb(got);
            for (a, b) in back.to_array().iter().zip(enc.to_array()) {
                assert!((a - b).abs() < 1e-12, "{back:?} vs {enc:?}");
            }
        }
    }

    #[test]
    fn transfer_functions_are_inverse_and_continuous() {
        for i in 0..=1000 {
            let v = i as f64 / 1000.0;
            assert!((srgb_decode(srgb_encode(v)) - v).abs() < 1e-15);
            let vf = v as f32;
            // f32: one rounding in powf and a few in the affine parts, ~4 ulp of 1.
            assert!((srgb_decode_f32(srgb_encode_f32(vf)) - vf).abs() < 5e-7);
        }
        // The two pieces meet at the threshold to within the standard's rounding of its
        // constants (the jump is ~3e-8 at 0.0031308 in encoded units).
        let t = 0.0031308;
        let lo = 12.92 * t;
        let hi = 1.055 * f64::powf(t, 1.0 / 2.4) - 0.055;
        assert!((lo - hi).abs() < 1e-7, "{lo} {hi}");
        assert_eq!(srgb_encode(-0.5), -srgb_encode(0.5));
        assert_eq!(srgb_encode_u8(1.0), 255);
        assert_eq!(srgb_encode_u8(0.0), 0);
        assert_eq!(srgb_encode_u8(f64::NAN), 0);
        assert_eq!(srgb_encode_u8(2.0), 255);
    }

    #[test]
    fn gamut_triangle_and_volume() {
        assert!(SRGB.contains_chromaticity(Chromaticity::D65));
        assert!(SRGB.contains_chromaticity(SRGB.red));
        assert!(!SRGB.contains_chromaticity(Chromaticity::new(0.1, 0.8)));
        // Every spectral colour lies outside the sRGB triangle (the locus encloses it),
        // and accordingly its linear sRGB has a negative component.
        for &(wl, xy) in Observer::Cie1931.spectral_locus() {
            if (380.0..=700.0).contains(&wl) {
                assert!(!SRGB.contains_chromaticity(xy), "{wl}");
                let rgb = xyz_to_linear_srgb(xy.to_xyz(1.0).unwrap());
                assert!(rgb.to_array().iter().any(|&c| c < 0.0), "{wl}");
            }
        }
        assert!(xyz_in_srgb_gamut(
            Chromaticity::D65.to_xyz(0.5).unwrap(),
            1e-12
        ));
        assert!(!xyz_in_srgb_gamut(Xyz::new(0.1, 0.8, 0.1), 1e-12));
        assert!(!xyz_in_srgb_gamut(
            Chromaticity::D65.to_xyz(1.5).unwrap(),
            1e-12
        ));
    }

    #[test]
    fn collinear_primaries_are_error() {
        let bad = RgbSpace {
            red: Chromaticity::new(0.1, 0.1),
            green: Chromaticity::new(0.2, 0.2),
            blue: Chromaticity::new(0.3, 0.3),
            white: Chromaticity::D65,
        };
        assert!(matches!(
            bad.rgb_to_xyz_matrix(),
            Err(ColorError::Singular(_))
        ));
        let zero_y = RgbSpace {
            red: Chromaticity::new(0.1, 0.0),
            ..SRGB
        };
        assert!(zero_y.rgb_to_xyz_matrix().is_err());
    }
}
