//! RGB colour-matching functions and their relation to XYZ (the course's "lobes négatifs"
//! and "RGB vs XYZ" slides): the Wright & Guild 1931 experiment's r̄, ḡ, b̄ (primaries
//! 700, 546.1, 435.8 nm) go negative because most spectral colours lie outside the
//! primaries' triangle; the CIE chose imaginary primaries X, Y, Z so that x̄, ȳ, z̄ ≥ 0.

use crate::mat3::{self, Mat3};
use crate::{Observer, rgb, tables};

/// The CIE 1931 chromaticity transformation from Wright & Guild rgb to xyz: numerator rows
/// (CIE 1931; Wyszecki & Stiles 2000, as colour-science applies it).
pub const CIE1931_RGB_TO_XYZ: Mat3 = [
    [0.49000, 0.31000, 0.20000],
    [0.17697, 0.81240, 0.01063],
    [0.00000, 0.01000, 0.99000],
];

/// The common denominator row of the CIE 1931 transformation.
pub const CIE1931_RGB_DENOMINATOR: [f64; 3] = [0.66697, 1.13240, 1.20063];

/// The Wright & Guild r̄, ḡ, b̄ at `wavelength_nm` (tabulated every 5 nm, 380–780 nm;
/// linear in between); `None` outside the table.
pub fn wright_guild_rgb(wavelength_nm: f64) -> Option<[f64; 3]> {
    let wl = &tables::WRIGHT_GUILD_1931_WL;
    let v = &tables::WRIGHT_GUILD_1931;
    let n = wl.len();
    if !(wl[0]..=wl[n - 1]).contains(&wavelength_nm) {
        return None;
    }
    let i = wl
        .partition_point(|&w| w <= wavelength_nm)
        .saturating_sub(1)
        .min(n - 2);
    let t = (wavelength_nm - wl[i]) / (wl[i + 1] - wl[i]);
    Some(std::array::from_fn(|k| {
        v[i][k] + t * (v[i + 1][k] - v[i][k])
    }))
}

/// The tabulated wavelengths of the Wright & Guild functions.
pub fn wright_guild_wavelengths() -> &'static [f64] {
    &tables::WRIGHT_GUILD_1931_WL
}

/// The CIE 1931 x̄, ȳ, z̄ rebuilt from Wright & Guild at `wavelength_nm`, the way the CIE
/// did: rgb chromaticity → xyz chromaticity through [`CIE1931_RGB_TO_XYZ`], then scaled so
/// that ȳ equals the photopic V(λ) (the CIE 1931 ȳ table). `None` outside 380–780 nm or
/// where the rgb chromaticity is undefined.
pub fn wright_guild_to_xyz_cmf(wavelength_nm: f64) -> Option<[f64; 3]> {
    let rgb_bar = wright_guild_rgb(wavelength_nm)?;
    let sum: f64 = rgb_bar.iter().sum();
    if sum == 0.0 {
        return None;
    }
    let rgb = rgb_bar.map(|c| c / sum);
    let num = mat3::mul_vec(&CIE1931_RGB_TO_XYZ, rgb);
    let den: f64 = (0..3).map(|k| CIE1931_RGB_DENOMINATOR[k] * rgb[k]).sum();
    let [x, y, z] = num.map(|v| v / den);
    let v = Observer::Cie1931.color_matching(wavelength_nm)?[1];
    if y == 0.0 {
        return None;
    }
    Some([x / y * v, v, z / y * v])
}

/// Colour-matching functions for the sRGB primaries, `M_XYZ→RGB · [x̄, ȳ, z̄](λ)`: the
/// amounts of the three display primaries matching a unit of monochromatic light, with
/// the negative lobes no display can produce.
pub fn srgb_matching_functions(observer: Observer, wavelength_nm: f64) -> Option<[f64; 3]> {
    Some(mat3::mul_vec(
        rgb::xyz_to_srgb_matrix(),
        observer.color_matching(wavelength_nm)?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixture;

    #[test]
    fn wright_guild_to_xyz_matches_colour_science() {
        // The same formula on the same tables: ulp-level, asserted 1e-12 relative (floor
        // 1e-12 for the zero z̄ at the red end).
        for r in fixture::records("wright_guild_xyz") {
            let wl = fixture::num(r[0]);
            let got = wright_guild_to_xyz_cmf(wl).unwrap();
            for k in 0..3 {
                let e = fixture::num(r[1 + k]);
                assert!(
                    (got[k] - e).abs() <= 1e-12 * e.abs().max(1e-12),
                    "{wl}: {got:?} vs {r:?}"
                );
            }
        }
    }

    #[test]
    fn wright_guild_rebuilds_cie1931_to_table_precision() {
        // The CIE 1931 tables were smoothed and rounded after the transformation, so the
        // rebuild only agrees to a few % of the peak x̄ ≈ 1.06 / z̄ ≈ 1.78: measured max
        // absolute deviation 6.7e-3 (x̄, z̄; ȳ is exact by construction). Assert 0.01.
        let mut worst = 0.0f64;
        for &wl in wright_guild_wavelengths() {
            let got = wright_guild_to_xyz_cmf(wl).unwrap();
            let cie = Observer::Cie1931.color_matching(wl).unwrap();
            for k in 0..3 {
                worst = worst.max((got[k] - cie[k]).abs());
            }
        }
        assert!(worst < 0.01, "{worst}");
    }

    #[test]
    fn red_matching_function_goes_negative_and_xyz_does_not() {
        // r̄ < 0 over the blue-green (~440–545 nm): those spectral colours lie outside the
        // 700/546.1/435.8 nm triangle, matched only by adding red to the test light.
        let neg: Vec<f64> = wright_guild_wavelengths()
            .iter()
            .copied()
            .filter(|&w| wright_guild_rgb(w).unwrap()[0] < -1e-6)
            .collect();
        assert!(
            neg.first().is_some_and(|&w| w <= 445.0) && neg.last().is_some_and(|&w| w >= 540.0),
            "{neg:?}"
        );
        // x̄, ȳ, z̄ ≥ 0: the 1 nm tables carry interpolation residue of −1.9e-21 at most
        // (z̄ at 650 nm), i.e. zero to 21 digits.
        for o in [Observer::Cie1931, Observer::Cie1964] {
            assert!(o.table().iter().all(|r| r.iter().all(|&v| v >= -1e-20)));
        }
        // Same story for sRGB primaries: r̄ is negative at 500 nm, b̄ at 600 nm, ...
        let f500 = srgb_matching_functions(Observer::Cie1931, 500.0).unwrap();
        assert!(f500[0] < 0.0 && f500[1] > 0.0);
        let f600 = srgb_matching_functions(Observer::Cie1931, 600.0).unwrap();
        assert!(f600[2] < 0.0 && f600[0] > 0.0);
    }

    #[test]
    fn negative_lobe_iff_outside_primary_triangle() {
        // Sign of the barycentric coordinates of a spectral chromaticity in the Wright &
        // Guild primaries' triangle = sign of its r̄, ḡ, b̄ (up to the primaries
        // themselves, where a coordinate is ~0).
        let prim = [700.0, 546.1, 435.8].map(|w| Observer::Cie1931.locus_chromaticity(w).unwrap());
        for &wl in wright_guild_wavelengths() {
            let rgb = wright_guild_rgb(wl).unwrap();
            if wl > 700.0
                || rgb
                    .iter()
                    .any(|c| c.abs() < 1e-3 * rgb.iter().map(|v| v.abs()).fold(0.0, f64::max))
            {
                continue;
            }
            let xy = Observer::Cie1931.locus_chromaticity(wl).unwrap();
            let area = |a: crate::Chromaticity, b: crate::Chromaticity, c: crate::Chromaticity| {
                (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
            };
            let total = area(prim[0], prim[1], prim[2]);
            let bary = [
                area(xy, prim[1], prim[2]),
                area(prim[0], xy, prim[2]),
                area(prim[0], prim[1], xy),
            ];
            let outside = bary.iter().any(|&b| b / total < 0.0);
            let negative = rgb.iter().any(|&c| c < 0.0);
            assert_eq!(outside, negative, "{wl}: {bary:?} {rgb:?}");
        }
    }
}
