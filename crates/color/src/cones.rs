//! Cone fundamentals: the Stockman & Sharpe (2000) 2° L, M, S sensitivities, and the LMS
//! cone excitations of a spectrum (the course's "trichromie").

use std::sync::OnceLock;

use crate::spectrum::{GRID_LEN, GRID_STEP_NM, Spectrum, grid_wavelength};
use crate::tables;

/// The cone fundamentals on the grid, `[l̄, m̄, s̄]` per wavelength, each normalised to a peak
/// of 1. The table starts at 390 nm; below it the fundamentals are taken as 0 (CVRL
/// tabulates nothing there; s̄(390) ≈ 0.01, so S excitation of deep-violet light is
/// slightly underestimated).
pub fn fundamentals() -> &'static [[f64; 3]; GRID_LEN] {
    static T: OnceLock<[[f64; 3]; GRID_LEN]> = OnceLock::new();
    T.get_or_init(|| {
        let mut t = [[0.0; 3]; GRID_LEN];
        for (wl, row) in tables::STOCKMAN_SHARPE_2DEG_WL
            .iter()
            .zip(tables::STOCKMAN_SHARPE_2DEG.iter())
        {
            // The table is on whole nanometres inside the grid (checked in tests).
            let i = (wl - grid_wavelength(0)).round() as usize;
            if i < GRID_LEN {
                t[i] = *row;
            }
        }
        t
    })
}

/// LMS cone excitations `Σ S(λ)·[l̄, m̄, s̄](λ)·Δλ` of a stimulus.
pub fn spectrum_to_lms(s: &Spectrum) -> [f64; 3] {
    let mut acc = [0.0; 3];
    for (v, row) in s.values().iter().zip(fundamentals().iter()) {
        for k in 0..3 {
            acc[k] += v * row[k];
        }
    }
    acc.map(|a| a * GRID_STEP_NM)
}

/// The wavelengths (nm, on the grid) where l̄, m̄ and s̄ peak.
pub fn peak_wavelengths() -> [f64; 3] {
    let t = fundamentals();
    std::array::from_fn(|k| {
        let i = (0..GRID_LEN)
            .max_by(|&a, &b| t[a][k].total_cmp(&t[b][k]))
            .unwrap_or(0);
        grid_wavelength(i)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_on_whole_nanometres() {
        for &wl in &tables::STOCKMAN_SHARPE_2DEG_WL {
            assert_eq!(wl, wl.round());
        }
        assert_eq!(tables::STOCKMAN_SHARPE_2DEG_WL[0], 390.0);
        assert_eq!(fundamentals()[29], [0.0; 3]);
    }

    #[test]
    fn peaks_are_the_published_ones() {
        // Stockman & Sharpe (2000) give λmax ≈ 570, 543, 442 nm for the 2° L, M, S
        // fundamentals; the 1 nm table can only resolve a peak to ±1 nm.
        let [l, m, s] = peak_wavelengths();
        assert!(
            (l - 570.0).abs() <= 1.0 && (m - 543.0).abs() <= 1.0 && (s - 442.0).abs() <= 1.0,
            "{l} {m} {s}"
        );
    }

    #[test]
    fn course_wavelengths_excite_the_named_cone_most_relative_to_the_others() {
        // The course's L ↔ 610 nm (red), S ↔ 430 nm (blue): at those wavelengths that cone
        // has the largest normalised response. Its "M ↔ 560 nm" is not a peak claim (L
        // responds more there, l̄(560) ≈ 0.97 > m̄(560) ≈ 0.92): M is the largest only in
        // the ~470–520 nm band where it out-weighs L and S; check 500 nm instead.
        let t = fundamentals();
        let at = |wl: f64| t[(wl - 360.0) as usize];
        let argmax = |r: [f64; 3]| (0..3).max_by(|&a, &b| r[a].total_cmp(&r[b])).unwrap_or(0);
        assert_eq!(argmax(at(610.0)), 0);
        assert_eq!(argmax(at(430.0)), 2);
        let r560 = at(560.0);
        assert!(r560[0] > r560[1] && r560[1] > 0.9, "{r560:?}");
        assert_eq!(argmax(at(500.0)), 1);
    }

    #[test]
    fn monochromatic_lms_is_the_fundamentals() {
        let lms = spectrum_to_lms(&Spectrum::monochromatic(555.0, 1.0).unwrap());
        assert_eq!(lms, fundamentals()[195]);
    }
}
