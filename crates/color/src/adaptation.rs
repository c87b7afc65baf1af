//! Chromatic adaptation between white points: von Kries scaling in a cone-like space,
//! with the Bradford (Lam 1985) or Hunt–Pointer–Estévez (von Kries) matrices.

use crate::mat3::{self, Mat3};
use crate::{ColorError, Xyz};

/// The Bradford "sharpened cone" matrix (Lam 1985; as in colour-science and ICC v4).
pub const BRADFORD: Mat3 = [
    [0.8951, 0.2664, -0.1614],
    [-0.7502, 1.7135, 0.0367],
    [0.0389, -0.0685, 1.0296],
];

/// The Hunt–Pointer–Estévez XYZ → LMS matrix normalised to D65 (colour-science's
/// `CAT_VON_KRIES`), a classical physiological LMS.
pub const HUNT_POINTER_ESTEVEZ: Mat3 = [
    [0.40024, 0.7076, -0.08081],
    [-0.2263, 1.16532, 0.0457],
    [0.0, 0.0, 0.91822],
];

/// The von Kries adaptation matrix in cone space `cone`: `M⁻¹·diag(ρ_dst/ρ_src)·M`, mapping
/// XYZ seen under `src_white` to the corresponding XYZ under `dst_white`.
pub fn von_kries_matrix(cone: &Mat3, src_white: Xyz, dst_white: Xyz) -> Result<Mat3, ColorError> {
    let s = mat3::mul_vec(cone, src_white.to_array());
    let d = mat3::mul_vec(cone, dst_white.to_array());
    if s.iter().any(|&v| v == 0.0 || !v.is_finite()) || d.iter().any(|v| !v.is_finite()) {
        return Err(ColorError::ZeroLuminance);
    }
    let scale = mat3::diagonal([d[0] / s[0], d[1] / s[1], d[2] / s[2]]);
    Ok(mat3::mul(&mat3::inverse(cone)?, &mat3::mul(&scale, cone)))
}

/// The Bradford adaptation matrix from `src_white` to `dst_white`.
pub fn bradford_matrix(src_white: Xyz, dst_white: Xyz) -> Result<Mat3, ColorError> {
    von_kries_matrix(&BRADFORD, src_white, dst_white)
}

/// Adapts `c` from `src_white` to `dst_white` with Bradford.
pub fn adapt_bradford(c: Xyz, src_white: Xyz, dst_white: Xyz) -> Result<Xyz, ColorError> {
    Ok(Xyz::from_array(mat3::mul_vec(
        &bradford_matrix(src_white, dst_white)?,
        c.to_array(),
    )))
}

/// XYZ → LMS (Hunt–Pointer–Estévez, D65-normalised).
pub fn xyz_to_lms(c: Xyz) -> [f64; 3] {
    mat3::mul_vec(&HUNT_POINTER_ESTEVEZ, c.to_array())
}

/// LMS (Hunt–Pointer–Estévez, D65-normalised) → XYZ.
pub fn lms_to_xyz(lms: [f64; 3]) -> Result<Xyz, ColorError> {
    Ok(Xyz::from_array(mat3::solve(&HUNT_POINTER_ESTEVEZ, lms)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Chromaticity, fixture};

    #[test]
    fn bradford_matches_colour_science() {
        // Same matrices, same products: ulp-level (entries ≤ 1.3), asserted 1e-14 absolute
        // for the matrix, 1e-12 relative (floor 1e-12) for the 100 adapted colours.
        let d65 = Chromaticity::D65.to_xyz(1.0).unwrap();
        let a = Chromaticity::A.to_xyz(1.0).unwrap();
        let m = bradford_matrix(d65, a).unwrap();
        let r = fixture::records("matrix")
            .into_iter()
            .find(|r| r[0] == "bradford_d65_to_a")
            .unwrap();
        let expected = fixture::mat(&r[1..]);
        for i in 0..3 {
            for j in 0..3 {
                assert!((m[i][j] - expected[i][j]).abs() < 1e-14, "{m:?}");
            }
        }
        for r in fixture::records("srgb") {
            let xyz = fixture::xyz(&r[6..9]);
            let got = adapt_bradford(xyz, d65, a).unwrap();
            assert!(got.max_relative_difference(fixture::xyz(&r[15..18]), 1e-12) < 1e-12);
        }
    }

    #[test]
    fn hpe_lms_is_d65_normalised_and_inverts() {
        // The matrix is printed to 5 decimals: 3 entries × 5e-6 × |XYZ| ≤ 1.09 bounds each
        // row's error by 1.6e-5 (measured max 5.4e-6): assert 1.6e-5.
        let d65 = Chromaticity::D65.to_xyz(1.0).unwrap();
        let lms = xyz_to_lms(d65);
        assert!(lms.iter().all(|v| (v - 1.0).abs() < 1.6e-5), "{lms:?}");
        let back = lms_to_xyz(lms).unwrap();
        assert!(back.max_relative_difference(d65, 0.0) < 1e-14);
    }

    #[test]
    fn bradford_maps_white_to_white_and_inverts() {
        let d65 = Chromaticity::D65.to_xyz(1.0).unwrap();
        let a = Chromaticity::A.to_xyz(1.0).unwrap();
        let w = adapt_bradford(d65, d65, a).unwrap();
        assert!(w.max_relative_difference(a, 0.0) < 1e-15);
        let c = Xyz::new(0.3, 0.2, 0.5);
        let back = adapt_bradford(adapt_bradford(c, d65, a).unwrap(), a, d65).unwrap();
        assert!(back.max_relative_difference(c, 0.0) < 1e-14);
        assert!(bradford_matrix(Xyz::new(0.0, 0.0, 0.0), a).is_err());
    }
}
