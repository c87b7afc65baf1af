//! Metamers: different spectra with the same XYZ for one observer and illuminant, built by
//! adding a *metameric black* (a spectrum the observer integrates to zero) and kept
//! physical. The course's "démo": the pair separates under another illuminant or observer.
//!
//! Construction (Wyszecki 1958; Cohen & Kappauf 1982): with the weighting matrix A (3 × N
//! rows `S(λ)·x̄(λ)`, `S·ȳ`, `S·z̄`), any v becomes a black by projection onto the null
//! space, `b = v − Aᵀ(AAᵀ)⁻¹A v`. The candidates v are smooth windowed sinusoids over
//! 400–700 nm; the black is scaled as far as the bounds allow (reflectance in [0, 1],
//! emission ≥ 0), times 0.98 to stay off the bounds.

use crate::lab::{delta_e_76, xyz_to_lab};
use crate::mat3::{self, Mat3};
use crate::spectrum::{GRID_LEN, Spectrum, grid_wavelength};
use crate::{ColorError, Observer, Xyz};

/// The viewing conditions a stimulus is seen under.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Conditions<'a> {
    /// A reflecting surface (values in [0, 1]) lit by `illuminant`.
    Reflectance {
        /// The observer.
        observer: Observer,
        /// The illuminant's spectral power distribution.
        illuminant: &'a Spectrum,
    },
    /// A light (values ≥ 0) seen directly.
    Emission {
        /// The observer.
        observer: Observer,
    },
}

impl Conditions<'_> {
    fn observer(&self) -> Observer {
        match *self {
            Conditions::Reflectance { observer, .. } | Conditions::Emission { observer } => {
                observer
            }
        }
    }

    /// The per-wavelength weights (3 rows): the CMFs, times the illuminant for surfaces.
    fn weights(&self) -> [Vec<f64>; 3] {
        let t = self.observer().table();
        std::array::from_fn(|k| {
            (0..GRID_LEN)
                .map(|i| match self {
                    Conditions::Reflectance { illuminant, .. } => illuminant.values()[i] * t[i][k],
                    Conditions::Emission { .. } => t[i][k],
                })
                .collect()
        })
    }

    /// The XYZ of `s` under these conditions (surfaces: white has Y = 1; lights:
    /// unnormalised tristimulus values).
    pub fn xyz(&self, s: &Spectrum) -> Result<Xyz, ColorError> {
        match *self {
            Conditions::Reflectance {
                observer,
                illuminant,
            } => observer.reflectance_to_xyz(s, illuminant),
            Conditions::Emission { observer } => Ok(observer.tristimulus(s)),
        }
    }

    fn check(&self, s: &Spectrum) -> Result<(), ColorError> {
        match self {
            Conditions::Reflectance { .. } => s.check_reflectance(),
            Conditions::Emission { .. } => s.check_emission(),
        }
    }

    /// ΔE*ab between `a` and `b` under these conditions. Surfaces: CIELAB relative to the
    /// illuminant's white. Lights: relative colorimetry with `a` as the adapting white.
    pub fn delta_e(&self, a: &Spectrum, b: &Spectrum) -> Result<f64, ColorError> {
        let (xa, xb) = (self.xyz(a)?, self.xyz(b)?);
        let white = match *self {
            Conditions::Reflectance {
                observer,
                illuminant,
            } => observer.white_point(illuminant)?,
            Conditions::Emission { .. } => xa,
        };
        Ok(delta_e_76(xyz_to_lab(xa, white)?, xyz_to_lab(xb, white)?))
    }
}

/// A metamer of a stimulus and how it was made.
#[derive(Clone, Debug, PartialEq)]
pub struct Metamer {
    /// The new spectrum, `stimulus + black`.
    pub spectrum: Spectrum,
    /// The metameric black that was added (integrates to zero under the conditions).
    pub black: Spectrum,
    /// Index of the candidate the black came from (see [`candidate`]).
    pub candidate: usize,
}

/// Number of candidate black directions: sine and cosine for frequencies 1 to 4.
pub const CANDIDATES: usize = 8;

/// Candidate direction `k` (< [`CANDIDATES`]): `sin` or `cos` of `(k/2 + 1)·π·(λ−400)/300`
/// under a Hann window on 400–700 nm, zero outside (where the observer barely sees).
pub fn candidate(k: usize) -> Spectrum {
    let freq = (k / 2 + 1) as f64;
    let vals = (0..GRID_LEN)
        .map(|i| {
            let x = (grid_wavelength(i) - 400.0) / 300.0;
            if !(0.0..=1.0).contains(&x) {
                return 0.0;
            }
            let window = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * x).cos();
            let phase = freq * std::f64::consts::PI * x;
            window * if k % 2 == 0 { phase.sin() } else { phase.cos() }
        })
        .collect();
    // Finite by construction.
    Spectrum::from_grid_values(vals).unwrap_or_else(|_| Spectrum::zero())
}

/// Projects `v` onto the null space of the conditions' weighting: the result integrates to
/// (numerically) zero X, Y and Z.
pub fn metameric_black(conditions: &Conditions<'_>, v: &Spectrum) -> Result<Spectrum, ColorError> {
    let w = conditions.weights();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let gram: Mat3 = std::array::from_fn(|i| std::array::from_fn(|j| dot(&w[i], &w[j])));
    let av = [
        dot(&w[0], v.values()),
        dot(&w[1], v.values()),
        dot(&w[2], v.values()),
    ];
    let c = mat3::solve(&gram, av)?;
    let vals = (0..GRID_LEN)
        .map(|i| v.values()[i] - (c[0] * w[0][i] + c[1] * w[1][i] + c[2] * w[2][i]))
        .collect();
    Spectrum::from_grid_values(vals)
}

/// The largest |t| (with its sign) keeping `s + t·b` within the bounds, times 0.98.
fn max_step(conditions: &Conditions<'_>, s: &Spectrum, b: &Spectrum) -> f64 {
    let upper = matches!(conditions, Conditions::Reflectance { .. });
    let (mut t_pos, mut t_neg) = (f64::INFINITY, f64::INFINITY);
    for (&si, &bi) in s.values().iter().zip(b.values()) {
        // Below 1e-12 the black is rounding noise and must not limit the step.
        if bi.abs() < 1e-12 {
            continue;
        }
        let room_down = si;
        let room_up = if upper { 1.0 - si } else { f64::INFINITY };
        if bi > 0.0 {
            t_pos = t_pos.min(room_up / bi);
            t_neg = t_neg.min(room_down / bi);
        } else {
            t_pos = t_pos.min(room_down / -bi);
            t_neg = t_neg.min(room_up / -bi);
        }
    }
    let t = if t_pos >= t_neg { t_pos } else { -t_neg };
    if t.is_finite() { 0.98 * t } else { 0.0 }
}

/// A metamer of `stimulus` under `conditions` from candidate direction `k`.
/// Errors: the stimulus is not physical for the conditions, or no room (`NoMetamer`, e.g. a
/// reflectance of exactly 0 or 1 everywhere the black lives).
pub fn metamer(
    stimulus: &Spectrum,
    conditions: &Conditions<'_>,
    k: usize,
) -> Result<Metamer, ColorError> {
    conditions.check(stimulus)?;
    let black = metameric_black(conditions, &candidate(k % CANDIDATES))?;
    let t = max_step(conditions, stimulus, &black);
    if t == 0.0 {
        return Err(ColorError::NoMetamer);
    }
    let black = (&black * t)?;
    let spectrum = (stimulus + &black)?;
    Ok(Metamer {
        spectrum,
        black,
        candidate: k % CANDIDATES,
    })
}

/// The metamer of `stimulus` (under `conditions`) that differs most, in ΔE*ab, under
/// `test` (another illuminant or observer), among the [`CANDIDATES`] directions. Returns
/// the metamer and that ΔE*ab.
pub fn separating_metamer(
    stimulus: &Spectrum,
    conditions: &Conditions<'_>,
    test: &Conditions<'_>,
) -> Result<(Metamer, f64), ColorError> {
    let mut best: Option<(Metamer, f64)> = None;
    for k in 0..CANDIDATES {
        let m = match metamer(stimulus, conditions, k) {
            Ok(m) => m,
            Err(ColorError::NoMetamer) => continue,
            Err(e) => return Err(e),
        };
        let de = test.delta_e(stimulus, &m.spectrum)?;
        if best.as_ref().is_none_or(|b| de > b.1) {
            best = Some((m, de));
        }
    }
    best.ok_or(ColorError::NoMetamer)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Illuminant;

    /// A smooth, mid-range "olive" reflectance, safely inside (0, 1).
    fn surface() -> Spectrum {
        Spectrum::from_fn(|wl| 0.3 + 0.25 * (-((wl - 560.0) / 60.0).powi(2)).exp()).unwrap()
    }

    #[test]
    fn metamer_under_d65_separates_under_a() {
        let d65 = Conditions::Reflectance {
            observer: Observer::Cie1931,
            illuminant: Illuminant::D65.spectrum(),
        };
        let a = Conditions::Reflectance {
            observer: Observer::Cie1931,
            illuminant: Illuminant::A.spectrum(),
        };
        let s = surface();
        let (m, de_a) = separating_metamer(&s, &d65, &a).unwrap();
        // Same XYZ: the projection leaves A·b at rounding level, ~1e-16·‖A‖‖b‖ relative to
        // X, Y, Z ~0.4: measured 2.6e-15; the issue asks 1e-9.
        let (x0, x1) = (d65.xyz(&s).unwrap(), d65.xyz(&m.spectrum).unwrap());
        assert!(x1.max_relative_difference(x0, 0.0) < 1e-9, "{x0:?} {x1:?}");
        // Physical, and really different.
        assert_eq!(m.spectrum.check_reflectance(), Ok(()));
        assert!(m.spectrum.max_abs_difference(&s) > 0.1);
        // Separates under illuminant A by more than one JND (measured ΔE*ab = 22.7 for the
        // chosen candidate, spectra 0.59 apart at most).
        assert!(de_a > 1.0, "{de_a}");
        assert!((a.delta_e(&s, &m.spectrum).unwrap() - de_a).abs() < 1e-12);
        // And under the 10° observer, same illuminant (measured ΔE*ab = 12.2).
        let d65_10 = Conditions::Reflectance {
            observer: Observer::Cie1964,
            illuminant: Illuminant::D65.spectrum(),
        };
        assert!(d65_10.delta_e(&s, &m.spectrum).unwrap() > 1.0);
    }

    #[test]
    fn metamer_of_a_light_separates_under_the_10_degree_observer() {
        let c1931 = Conditions::Emission {
            observer: Observer::Cie1931,
        };
        let c1964 = Conditions::Emission {
            observer: Observer::Cie1964,
        };
        let s = Illuminant::D65.spectrum();
        let (m, de) = separating_metamer(s, &c1931, &c1964).unwrap();
        let (x0, x1) = (c1931.xyz(s).unwrap(), c1931.xyz(&m.spectrum).unwrap());
        assert!(x1.max_relative_difference(x0, 0.0) < 1e-9, "{x0:?} {x1:?}");
        assert_eq!(m.spectrum.check_emission(), Ok(()));
        assert!(m.spectrum.max_abs_difference(s) > 0.1);
        // XYZ agreement measured 1.5e-14 relative; ΔE*ab between the two observers' views
        // measured 23 (relative colorimetry, the original light as white).
        assert!(de > 1.0, "{de}");
    }

    #[test]
    fn every_candidate_black_is_black() {
        let d65 = Conditions::Reflectance {
            observer: Observer::Cie1931,
            illuminant: Illuminant::D65.spectrum(),
        };
        for k in 0..CANDIDATES {
            let b = metameric_black(&d65, &candidate(k)).unwrap();
            let xyz = Observer::Cie1931.tristimulus(&(&b * Illuminant::D65.spectrum()).unwrap());
            // Relative to the candidate's own (un-projected) response, the residue is
            // rounding: measured < 1e-15.
            let raw = Observer::Cie1931
                .tristimulus(&(&candidate(k) * Illuminant::D65.spectrum()).unwrap());
            let scale = raw.to_array().iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(
                xyz.to_array().iter().all(|v| v.abs() < 1e-12 * scale),
                "{k}: {xyz:?}"
            );
        }
    }

    #[test]
    fn no_room_and_unphysical_input_are_errors() {
        let d65 = Conditions::Reflectance {
            observer: Observer::Cie1931,
            illuminant: Illuminant::D65.spectrum(),
        };
        let white = Spectrum::constant(1.0).unwrap();
        assert_eq!(metamer(&white, &d65, 0), Err(ColorError::NoMetamer));
        assert_eq!(
            separating_metamer(&white, &d65, &d65).map(|m| m.1),
            Err(ColorError::NoMetamer)
        );
        let bad = Spectrum::constant(1.5).unwrap();
        assert!(matches!(
            metamer(&bad, &d65, 0),
            Err(ColorError::OutsideUnitInterval { .. })
        ));
        let light = Conditions::Emission {
            observer: Observer::Cie1931,
        };
        let neg = Spectrum::constant(-1.0).unwrap();
        assert!(matches!(
            metamer(&neg, &light, 0),
            Err(ColorError::Negative { .. })
        ));
        assert_eq!(
            metamer(&Spectrum::zero(), &light, 0),
            Err(ColorError::NoMetamer)
        );
    }
}
