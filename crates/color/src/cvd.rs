//! Colour-vision deficiency ("daltonisme": a cone type missing or shifted), simulated with
//! **Machado, Oliveira & Fernandes (2009)**, "A Physiologically-based Model for Simulation
//! of Color Vision Deficiency", IEEE TVCG 15(6):1291–1298. Their pre-computed 3×3 matrices
//! act on *linear* RGB, for severities 0.0–1.0 by 0.1 (1.0 = dichromacy: protanopia,
//! deuteranopia, tritanopia); between tabulated severities the matrices are interpolated
//! linearly between the two neighbours. The tables are embedded from
//! `data/machado2009_cvd.csv`.

use crate::mat3::{self, Mat3};
use crate::rgb::Rgb;
use crate::{ColorError, tables};

/// Which cone class is affected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Deficiency {
    /// L cones (protanomaly; severity 1 = protanopia).
    Protan,
    /// M cones (deuteranomaly; severity 1 = deuteranopia).
    Deutan,
    /// S cones (tritanomaly; severity 1 = tritanopia). Machado's tritan model is the
    /// shift paradigm pushed to 59 nm; the authors note it only approximates tritanopia.
    Tritan,
}

/// The simulation matrix for `deficiency` at `severity` in [0, 1] (linear RGB → linear
/// RGB). `Err(InvalidSeverity)` outside [0, 1] or for NaN.
pub fn machado_matrix(deficiency: Deficiency, severity: f64) -> Result<Mat3, ColorError> {
    if !(0.0..=1.0).contains(&severity) {
        return Err(ColorError::InvalidSeverity(severity));
    }
    let table = match deficiency {
        Deficiency::Protan => &tables::MACHADO_PROTAN,
        Deficiency::Deutan => &tables::MACHADO_DEUTAN,
        Deficiency::Tritan => &tables::MACHADO_TRITAN,
    };
    let x = severity * 10.0;
    let i = (x.floor() as usize).min(9);
    let t = x - i as f64;
    let (a, b) = (&table[i], &table[i + 1]);
    Ok(std::array::from_fn(|r| {
        std::array::from_fn(|c| a[r][c] + t * (b[r][c] - a[r][c]))
    }))
}

/// Simulates how a viewer with `deficiency` at `severity` sees the linear RGB colour `c`.
/// The result can leave [0, 1] slightly (clamp before display).
pub fn simulate(c: Rgb, deficiency: Deficiency, severity: f64) -> Result<Rgb, ColorError> {
    Ok(Rgb::from_array(mat3::mul_vec(
        &machado_matrix(deficiency, severity)?,
        c.to_array(),
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lab::{delta_e_76, xyz_to_lab};
    use crate::rgb::linear_srgb_to_xyz;
    use crate::{Chromaticity, fixture};

    fn kind(name: &str) -> Deficiency {
        match name {
            "protanomaly" => Deficiency::Protan,
            "deuteranomaly" => Deficiency::Deutan,
            _ => Deficiency::Tritan,
        }
    }

    #[test]
    fn matrices_match_colour_science_where_it_interpolates() {
        // At tabulated severities (0, 0.5, 1) both return the table: exact. In between,
        // colour-science 0.4.7 pairs the severity with the *upper* tabulated neighbour and
        // the next one (searchsorted), i.e. it extrapolates the segment above: at 0.35 it
        // uses [0.4, 0.5]. Here the bracketing segment [0.3, 0.4] is used. Check both: the
        // fixture equals that extrapolation of our table (to the 1e-15 of two products), and
        // our value is the proper interpolation.
        for r in fixture::records("machado") {
            let d = kind(r[0]);
            let s = fixture::num(r[1]);
            let expected = fixture::mat(&r[2..]);
            let ours = machado_matrix(d, s).unwrap();
            let tabulated = (s * 10.0 - (s * 10.0).round()).abs() < 1e-12;
            let diff = |a: &Mat3, b: &Mat3| {
                (0..9)
                    .map(|k| (a[k / 3][k % 3] - b[k / 3][k % 3]).abs())
                    .fold(0.0, f64::max)
            };
            if tabulated {
                assert!(diff(&ours, &expected) < 1e-15, "{r:?}");
            } else {
                let upper = (s * 10.0).ceil() / 10.0;
                let next = (upper + 0.1).min(1.0);
                let (ma, mb) = (
                    machado_matrix(d, upper).unwrap(),
                    machado_matrix(d, next).unwrap(),
                );
                let colour: Mat3 = std::array::from_fn(|i| {
                    std::array::from_fn(|j| {
                        ma[i][j] + (s - upper) * (mb[i][j] - ma[i][j]) / (next - upper)
                    })
                });
                assert!(diff(&colour, &expected) < 1e-12, "{r:?}");
                let lo = machado_matrix(d, (s * 10.0).floor() / 10.0).unwrap();
                let t = s * 10.0 - (s * 10.0).floor();
                let interp: Mat3 = std::array::from_fn(|i| {
                    std::array::from_fn(|j| lo[i][j] + t * (ma[i][j] - lo[i][j]))
                });
                assert!(diff(&ours, &interp) < 1e-12, "{r:?}");
            }
        }
    }

    #[test]
    fn white_stays_white() {
        // Each row of Machado's matrices sums to 1 up to the table's 6-decimal rounding
        // (3 entries × 5e-7 = 1.5e-6; measured max 1e-6).
        for d in [Deficiency::Protan, Deficiency::Deutan, Deficiency::Tritan] {
            for i in 0..=20 {
                let w = simulate(Rgb::new(1.0, 1.0, 1.0), d, i as f64 / 20.0).unwrap();
                for c in w.to_array() {
                    assert!((c - 1.0).abs() <= 1.5e-6, "{d:?} {i}: {w:?}");
                }
            }
        }
        assert_eq!(
            machado_matrix(Deficiency::Protan, 0.0).unwrap(),
            mat3::IDENTITY
        );
    }

    #[test]
    fn dichromats_confuse_red_and_green() {
        // Red and green of equal luminance-ish are ~85 ΔE*ab apart for a trichromat; a
        // protanope or deuteranope sees them far closer, a tritanope does not. Measured with
        // Machado's published matrices (deterministic): normal 84.8, protan 26.4 (0.31×),
        // deutan 3.3 (0.039×), tritan 91.2 (1.07×). Asserted with margins ≥ 1.4×: protan
        // < 0.45×, deutan < 0.1×, tritan > 0.9× the normal difference.
        let white = Chromaticity::D65.to_xyz(1.0).unwrap();
        let lab = |c: Rgb| xyz_to_lab(linear_srgb_to_xyz(c), white).unwrap();
        let (red, green) = (Rgb::new(0.6, 0.1, 0.05), Rgb::new(0.1, 0.35, 0.05));
        let normal = delta_e_76(lab(red), lab(green));
        let seen = |d| {
            delta_e_76(
                lab(simulate(red, d, 1.0).unwrap()),
                lab(simulate(green, d, 1.0).unwrap()),
            )
        };
        assert!(
            seen(Deficiency::Protan) < 0.45 * normal,
            "{normal} {}",
            seen(Deficiency::Protan)
        );
        assert!(
            seen(Deficiency::Deutan) < 0.1 * normal,
            "{normal} {}",
            seen(Deficiency::Deutan)
        );
        assert!(
            seen(Deficiency::Tritan) > 0.9 * normal,
            "{normal} {}",
            seen(Deficiency::Tritan)
        );
    }

    #[test]
    fn severity_out_of_range_is_error() {
        for s in [-0.1, 1.1, f64::NAN] {
            assert!(matches!(
                machado_matrix(Deficiency::Deutan, s),
                Err(ColorError::InvalidSeverity(_))
            ));
        }
    }
}
