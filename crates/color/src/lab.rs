//! CIELAB (CIE 1976 L*a*b*), the ΔE*ab colour difference, and Oklab (Ottosson 2020).

use crate::mat3::{self, Mat3};
use crate::{ColorError, Xyz};

/// A CIELAB colour (L* in 0–100 for surface colours).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lab {
    /// Lightness L*.
    pub l: f64,
    /// Green–red a*.
    pub a: f64,
    /// Blue–yellow b*.
    pub b: f64,
}

/// An Oklab colour (L in 0–1 for Y in 0–1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oklab {
    /// Perceptual lightness.
    pub l: f64,
    /// Green–red.
    pub a: f64,
    /// Blue–yellow.
    pub b: f64,
}

/// CIE ε = (6/29)³ as the exact rational 216/24389 (CIE 015:2004 intent).
const EPSILON: f64 = 216.0 / 24389.0;
/// CIE κ = (29/3)³ = 24389/27.
const KAPPA: f64 = 24389.0 / 27.0;

fn f_lab(t: f64) -> f64 {
    if t > EPSILON {
        t.cbrt()
    } else {
        (KAPPA * t + 16.0) / 116.0
    }
}

fn f_lab_inverse(f: f64) -> f64 {
    let t = f * f * f;
    if t > EPSILON {
        t
    } else {
        (116.0 * f - 16.0) / KAPPA
    }
}

/// XYZ → CIELAB relative to `white` (both in the same scale, e.g. Y_white = 1).
/// `Err(ZeroLuminance)` if a white component is zero or not finite.
pub fn xyz_to_lab(c: Xyz, white: Xyz) -> Result<Lab, ColorError> {
    if white.to_array().iter().any(|&w| w == 0.0 || !w.is_finite()) {
        return Err(ColorError::ZeroLuminance);
    }
    let fx = f_lab(c.x / white.x);
    let fy = f_lab(c.y / white.y);
    let fz = f_lab(c.z / white.z);
    Ok(Lab {
        l: 116.0 * fy - 16.0,
        a: 500.0 * (fx - fy),
        b: 200.0 * (fy - fz),
    })
}

/// CIELAB → XYZ relative to `white`.
pub fn lab_to_xyz(c: Lab, white: Xyz) -> Xyz {
    let fy = (c.l + 16.0) / 116.0;
    let fx = fy + c.a / 500.0;
    let fz = fy - c.b / 200.0;
    Xyz::new(
        white.x * f_lab_inverse(fx),
        white.y * f_lab_inverse(fy),
        white.z * f_lab_inverse(fz),
    )
}

/// ΔE*ab (CIE 1976): the Euclidean distance in CIELAB. ~1 is a just-noticeable difference.
pub fn delta_e_76(a: Lab, b: Lab) -> f64 {
    ((a.l - b.l).powi(2) + (a.a - b.a).powi(2) + (a.b - b.b).powi(2)).sqrt()
}

/// Ottosson's M₁ (XYZ, D65 white, → cone-like LMS), as published in "A perceptual colour
/// space for image processing" (2020) and used by colour-science.
pub const OKLAB_M1: Mat3 = [
    [0.8189330101, 0.3618667424, -0.1288597137],
    [0.0329845436, 0.9293118715, 0.0361456387],
    [0.0482003018, 0.2643662691, 0.6338517070],
];

/// Ottosson's M₂ (cube-rooted LMS → Lab).
pub const OKLAB_M2: Mat3 = [
    [0.2104542553, 0.7936177850, -0.0040720468],
    [1.9779984951, -2.4285922050, 0.4505937099],
    [0.0259040371, 0.7827717662, -0.8086757660],
];

/// XYZ (D65, Y = 1) → Oklab. The cube root is the signed one (colour-science's `spow`),
/// so out-of-gamut negatives stay invertible.
pub fn xyz_to_oklab(c: Xyz) -> Oklab {
    let lms = mat3::mul_vec(&OKLAB_M1, c.to_array()).map(f64::cbrt);
    let [l, a, b] = mat3::mul_vec(&OKLAB_M2, lms);
    Oklab { l, a, b }
}

/// Oklab → XYZ (D65, Y = 1).
pub fn oklab_to_xyz(c: Oklab) -> Xyz {
    use std::sync::OnceLock;
    static INV: OnceLock<(Mat3, Mat3)> = OnceLock::new();
    // Both published matrices are well conditioned (checked in tests).
    let (m1i, m2i) = INV.get_or_init(|| {
        (
            mat3::inverse(&OKLAB_M1).unwrap_or(mat3::IDENTITY),
            mat3::inverse(&OKLAB_M2).unwrap_or(mat3::IDENTITY),
        )
    });
    let lms = mat3::mul_vec(m2i, [c.l, c.a, c.b]).map(|v| v * v * v);
    Xyz::from_array(mat3::mul_vec(m1i, lms))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Chromaticity, fixture};

    #[test]
    fn lab_and_oklab_match_colour_science() {
        // Same formulas and constants; cbrt vs numpy's power(x, 1/3) differ by ≤ 1 ulp (the
        // exponent 1/3 itself is rounded), amplified by ≤ 500 in a*: measured
        // 5.7e-14 absolute on L*, a*, b* up to 100, asserted 1e-12. Oklab: the same
        // ulp-level agreement on values ≤ 1 (measured 4.7e-16), asserted 1e-14.
        let white = Chromaticity::D65.to_xyz(1.0).unwrap();
        for r in fixture::records("srgb") {
            let xyz = fixture::xyz(&r[6..9]);
            let lab = xyz_to_lab(xyz, white).unwrap();
            let (l, a, b) = (fixture::num(r[9]), fixture::num(r[10]), fixture::num(r[11]));
            assert!(
                (lab.l - l).abs() < 1e-12 && (lab.a - a).abs() < 1e-12 && (lab.b - b).abs() < 1e-12,
                "{lab:?} vs {r:?}"
            );
            let ok = xyz_to_oklab(xyz);
            let (l, a, b) = (
                fixture::num(r[12]),
                fixture::num(r[13]),
                fixture::num(r[14]),
            );
            assert!(
                (ok.l - l).abs() < 1e-14 && (ok.a - a).abs() < 1e-14 && (ok.b - b).abs() < 1e-14,
                "{ok:?} vs {r:?}"
            );
            // Round trips: a handful of roundings each way.
            assert!(lab_to_xyz(lab, white).max_relative_difference(xyz, 1e-9) < 1e-12);
            assert!(oklab_to_xyz(ok).max_relative_difference(xyz, 1e-9) < 1e-12);
        }
    }

    #[test]
    fn lab_white_and_black() {
        let white = Chromaticity::D65.to_xyz(1.0).unwrap();
        let w = xyz_to_lab(white, white).unwrap();
        assert!((w.l - 100.0).abs() < 1e-12 && w.a.abs() < 1e-12 && w.b.abs() < 1e-12);
        let k = xyz_to_lab(Xyz::new(0.0, 0.0, 0.0), white).unwrap();
        assert_eq!((k.l, k.a, k.b), (0.0, 0.0, 0.0));
        assert!(xyz_to_lab(white, Xyz::new(0.0, 1.0, 1.0)).is_err());
        // Ottosson's matrices map his D65 white to L = 1, a = b = 0, but they were fitted
        // numerically, not derived from the 4-decimal white: measured L − 1 = −1.2e-6,
        // a = −2.2e-5, b = −1.23e-4 for (0.3127, 0.3290). Assert 2e-4 on a, b, 1e-5 on L.
        let o = xyz_to_oklab(white);
        assert!(
            (o.l - 1.0).abs() < 1e-5 && o.a.abs() < 2e-4 && o.b.abs() < 2e-4,
            "{o:?}"
        );
    }
}
