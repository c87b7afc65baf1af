//! Sampled spectral distributions on the common 360–830 nm, 1 nm grid (the CIE 015 range),
//! their arithmetic, Planck's blackbody, and the named bands of the electromagnetic spectrum.

use std::ops::{Add, Mul, Sub};

use crate::ColorError;

/// First wavelength of the common grid, in nm.
pub const GRID_START_NM: f64 = 360.0;
/// Last wavelength of the common grid, in nm.
pub const GRID_END_NM: f64 = 830.0;
/// Grid spacing, in nm.
pub const GRID_STEP_NM: f64 = 1.0;
/// Number of samples on the grid (360, 361, …, 830).
pub const GRID_LEN: usize = 471;

/// The hottest temperature [`Spectrum::blackbody`] accepts, in K. In the Rayleigh–Jeans
/// limit (c₂/λT → 0) the per-nm radiance at 360 nm is `c₁·T/(π·c₂·λ⁴)·1e-9` ≈ 493·T
/// W·sr⁻¹·m⁻²·nm⁻¹, which exceeds f64::MAX (1.8e308) at T ≈ 3.65e305 K; 3e305 keeps a margin
/// for rounding. (The naive `c₁/(π λ⁵ expm1(·))` order overflowed from T ≈ 1e299, so
/// 1e300 K used to be refused as non-finite.)
pub const MAX_BLACKBODY_K: f64 = 3e305;

/// Planck's first radiation constant c₁ = 2πhc² in W·m², the value CIE 015:2004 and
/// colour-science use.
pub const PLANCK_C1: f64 = 3.741771e-16;
/// Planck's second radiation constant c₂ = hc/k in m·K, the ITS-90 value CIE 015:2004
/// recommends for colorimetry.
pub const PLANCK_C2: f64 = 1.4388e-2;

/// The wavelength (nm) of grid sample `i`.
pub fn grid_wavelength(i: usize) -> f64 {
    GRID_START_NM + i as f64 * GRID_STEP_NM
}

/// How a spectrum given on an arbitrary wavelength list is continued outside that list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extrapolation {
    /// Repeat the first / last sample (CIE 015:2004 §7.2.2; colour-science's default).
    Constant,
    /// Zero outside the samples (narrow-band lights, filters known to be opaque there).
    Zero,
}

/// How a spectrum given on an arbitrary wavelength list is interpolated between its samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interpolation {
    /// Piecewise linear (colour-science's choice for its CIE illuminant tables; exact for the
    /// 5 nm tables the CIE itself defines by linear interpolation).
    #[default]
    Linear,
    /// Sprague (1880) quintic interpolation, the method CIE 015:2004 §7.2.1 recommends for
    /// uniformly spaced coarse (5 or 10 nm) data and colour-science's default for uniform
    /// spectral data (`SpragueInterpolator`): the interpolant passes through every sample
    /// and is built from six neighbours, with two extra points at each end extrapolated by
    /// the CIE's boundary coefficients. Needs at least 6 uniformly spaced samples; may
    /// overshoot slightly (a reflectance can come out a little outside [0, 1]).
    Sprague,
}

/// Sprague's boundary coefficients (CIE 167:2005, colour-science's
/// `SPRAGUE_C_COEFFICIENTS`), divided by 209: two extra points before the first sample from
/// the first six, two after the last from the last six.
const SPRAGUE_BOUNDARY: [[f64; 6]; 4] = [
    [884.0, -1960.0, 3033.0, -2648.0, 1080.0, -180.0],
    [508.0, -540.0, 488.0, -367.0, 144.0, -24.0],
    [-24.0, 144.0, -367.0, 488.0, -540.0, 508.0],
    [-180.0, 1080.0, -2648.0, 3033.0, -1960.0, 884.0],
];

/// Sprague's quintic on a piece, coefficients a₁…a₅ ×24 of the six samples r₋₂ … r₃.
const SPRAGUE_WEIGHTS: [[f64; 6]; 5] = [
    [2.0, -16.0, 0.0, 16.0, -2.0, 0.0],
    [-1.0, 16.0, -30.0, 16.0, -1.0, 0.0],
    [-9.0, 39.0, -70.0, 66.0, -33.0, 7.0],
    [13.0, -64.0, 126.0, -124.0, 61.0, -12.0],
    [-5.0, 25.0, -50.0, 50.0, -25.0, 5.0],
];

/// The Sprague interpolant of `n` uniformly spaced samples (`extended` = two boundary
/// points, the samples, two more) starting at `w0` with spacing `h`, at
/// `wl ∈ [w0, w0 + (n−1)h]` (colour-science's `SpragueInterpolator` arithmetic).
fn sprague_at(n: usize, extended: &[f64], w0: f64, h: f64, wl: f64) -> f64 {
    let x = (wl - w0) / h;
    // Piece k = [w_k, w_{k+1}); a node is the end of the piece before it (colour-science's
    // searchsorted − 1), except the first.
    let k = if x <= 0.0 {
        0
    } else {
        ((x.ceil() as usize).max(1) - 1).min(n - 2)
    };
    let t = x - k as f64;
    // extended[j + 2] is sample j.
    let r: [f64; 6] = std::array::from_fn(|m| extended[k + m]);
    // Horner on a₁t + … + a₅t⁵.
    let y = SPRAGUE_WEIGHTS.iter().rev().fold(0.0, |acc, w| {
        let a = w.iter().zip(&r).map(|(wi, ri)| wi * ri).sum::<f64>() / 24.0;
        (acc + a) * t
    });
    r[2] + y
}

/// A spectral distribution sampled on the common grid ([`GRID_LEN`] values, 360–830 nm,
/// 1 nm apart). Values are in whatever unit the caller uses (radiance per nm, relative
/// power, reflectance); they are finite but may be negative (differences, metameric blacks).
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    values: Vec<f64>,
}

impl Spectrum {
    /// The zero spectrum.
    pub fn zero() -> Self {
        Self {
            values: vec![0.0; GRID_LEN],
        }
    }

    /// A flat spectrum (illuminant E when `v = 1`, a perfect white reflector, ...).
    pub fn constant(v: f64) -> Result<Self, ColorError> {
        if !v.is_finite() {
            return Err(ColorError::NonFinite { index: 0 });
        }
        Ok(Self {
            values: vec![v; GRID_LEN],
        })
    }

    /// Evaluates `f(wavelength_nm)` at every grid wavelength.
    pub fn from_fn(f: impl Fn(f64) -> f64) -> Result<Self, ColorError> {
        Self::from_grid_values((0..GRID_LEN).map(|i| f(grid_wavelength(i))).collect())
    }

    /// Takes [`GRID_LEN`] values already on the grid.
    pub fn from_grid_values(values: Vec<f64>) -> Result<Self, ColorError> {
        if values.len() != GRID_LEN {
            return Err(ColorError::GridLength {
                expected: GRID_LEN,
                got: values.len(),
            });
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(ColorError::NonFinite { index });
        }
        Ok(Self { values })
    }

    /// Resamples `(wavelengths, values)` onto the grid by linear interpolation, extending
    /// with the end values outside the given range (CIE 015:2004 §7.2.2). This is what
    /// colour-science does with its CIE illuminants (linear interpolator, constant
    /// extrapolator), so embedded 5 nm tables land on the same 1 nm values.
    ///
    /// Wavelengths are in nm, strictly increasing and finite; values finite. One sample
    /// gives a flat spectrum.
    pub fn from_samples(wavelengths: &[f64], values: &[f64]) -> Result<Self, ColorError> {
        Self::from_samples_with(wavelengths, values, Extrapolation::Constant)
    }

    /// [`Spectrum::from_samples`] with a chosen extrapolation.
    pub fn from_samples_with(
        wavelengths: &[f64],
        values: &[f64],
        extrapolation: Extrapolation,
    ) -> Result<Self, ColorError> {
        Self::from_samples_interpolated(wavelengths, values, Interpolation::Linear, extrapolation)
    }

    /// Resamples onto the grid with a chosen interpolation and extrapolation. With
    /// [`Interpolation::Sprague`] (what CIE 015 recommends for coarse uniform data and what
    /// colour-science does by default) the wavelengths must be uniformly spaced (every gap
    /// within 1e-9 relative of the first: [`ColorError::NonUniformSpacing`]) and at least 6
    /// (`ColorError::TooFewSamples`).
    pub fn from_samples_interpolated(
        wavelengths: &[f64],
        values: &[f64],
        interpolation: Interpolation,
        extrapolation: Extrapolation,
    ) -> Result<Self, ColorError> {
        if wavelengths.is_empty() {
            return Err(ColorError::Empty);
        }
        if wavelengths.len() != values.len() {
            return Err(ColorError::LengthMismatch {
                wavelengths: wavelengths.len(),
                values: values.len(),
            });
        }
        if let Some(index) = wavelengths.iter().position(|w| !w.is_finite()) {
            return Err(ColorError::NonFinite { index });
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(ColorError::NonFinite { index });
        }
        if let Some(i) = wavelengths.windows(2).position(|w| w[1] <= w[0]) {
            return Err(ColorError::NonMonotonic { index: i + 1 });
        }
        let n = wavelengths.len();
        let sprague = match interpolation {
            Interpolation::Linear => None,
            Interpolation::Sprague => {
                if n < 6 {
                    return Err(ColorError::TooFewSamples { needed: 6, got: n });
                }
                let h = wavelengths[1] - wavelengths[0];
                if let Some(i) = wavelengths
                    .windows(2)
                    .position(|w| ((w[1] - w[0]) - h).abs() > 1e-9 * h)
                {
                    return Err(ColorError::NonUniformSpacing { index: i + 1 });
                }
                let extra: [f64; 4] = std::array::from_fn(|row| {
                    let src = if row < 2 {
                        &values[..6]
                    } else {
                        &values[n - 6..]
                    };
                    let c = &SPRAGUE_BOUNDARY[row];
                    c.iter().zip(src).map(|(a, b)| a * b).sum::<f64>() / 209.0
                });
                let mut extended = Vec::with_capacity(n + 4);
                extended.extend_from_slice(&extra[..2]);
                extended.extend_from_slice(values);
                extended.extend_from_slice(&extra[2..]);
                if let Some(index) = extended.iter().position(|v| !v.is_finite()) {
                    return Err(ColorError::NonFinite { index });
                }
                Some((extended, h))
            }
        };
        let mut out = Vec::with_capacity(GRID_LEN);
        // Walk the grid and the samples together: both are sorted.
        let mut k = 0;
        for i in 0..GRID_LEN {
            let wl = grid_wavelength(i);
            let v = if wl <= wavelengths[0] {
                if wl == wavelengths[0] || extrapolation == Extrapolation::Constant {
                    values[0]
                } else {
                    0.0
                }
            } else if wl >= wavelengths[n - 1] {
                if wl == wavelengths[n - 1] || extrapolation == Extrapolation::Constant {
                    values[n - 1]
                } else {
                    0.0
                }
            } else if let Some((extended, h)) = &sprague {
                sprague_at(n, extended, wavelengths[0], *h, wl)
            } else {
                while wavelengths[k + 1] < wl {
                    k += 1;
                }
                let (w0, w1) = (wavelengths[k], wavelengths[k + 1]);
                let t = (wl - w0) / (w1 - w0);
                lerp(values[k], values[k + 1], t)
            };
            out.push(v);
        }
        checked(out.into_iter())
    }

    /// A monochromatic stimulus of total power `power` at `wavelength_nm`, spread over the
    /// two neighbouring grid bins in proportion (so that integrating it against a table
    /// gives the table's linear interpolation at `wavelength_nm`, times `power`).
    pub fn monochromatic(wavelength_nm: f64, power: f64) -> Result<Self, ColorError> {
        if !power.is_finite() {
            return Err(ColorError::NonFinite { index: 0 });
        }
        if !(GRID_START_NM..=GRID_END_NM).contains(&wavelength_nm) {
            return Err(ColorError::WavelengthOutOfRange(wavelength_nm));
        }
        let mut s = Self::zero();
        let x = (wavelength_nm - GRID_START_NM) / GRID_STEP_NM;
        let i = (x.floor() as usize).min(GRID_LEN - 2);
        let t = x - i as f64;
        // Bins carry power per nm, and the grid integrates with Δλ = 1 nm.
        s.values[i] = power * (1.0 - t) / GRID_STEP_NM;
        s.values[i + 1] += power * t / GRID_STEP_NM;
        Ok(s)
    }

    /// Planck's law: spectral radiance of a blackbody at `temperature_k`, in
    /// W·sr⁻¹·m⁻²·nm⁻¹, `L(λ) = c₁ / (π λ⁵ (exp(c₂/(λT)) − 1))` with [`PLANCK_C1`] and
    /// [`PLANCK_C2`] (refractive index 1). Every positive temperature up to
    /// [`MAX_BLACKBODY_K`] works: at very low temperatures the visible radiance underflows to
    /// 0 (still a valid spectrum); above the limit the radiance at 360 nm itself exceeds
    /// f64::MAX and the temperature is refused with [`ColorError::InvalidTemperature`].
    pub fn blackbody(temperature_k: f64) -> Result<Self, ColorError> {
        if !(temperature_k.is_finite() && temperature_k > 0.0 && temperature_k <= MAX_BLACKBODY_K) {
            return Err(ColorError::InvalidTemperature(temperature_k));
        }
        Self::from_fn(|wl| planck_per_unit(wl * 1e-9, temperature_k, 1e-9))
    }

    /// The grid values, 360 nm first.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The value at a grid wavelength, or linearly interpolated between grid samples;
    /// `None` outside 360–830 nm or for NaN.
    pub fn at(&self, wavelength_nm: f64) -> Option<f64> {
        if !(GRID_START_NM..=GRID_END_NM).contains(&wavelength_nm) {
            return None;
        }
        let x = (wavelength_nm - GRID_START_NM) / GRID_STEP_NM;
        let i = (x.floor() as usize).min(GRID_LEN - 2);
        let t = x - i as f64;
        Some(lerp(self.values[i], self.values[i + 1], t))
    }

    /// Applies `f` to every sample (the result must stay finite).
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Result<Self, ColorError> {
        Self::from_grid_values(self.values.iter().map(|&v| f(v)).collect())
    }

    /// The smallest sample.
    pub fn min(&self) -> f64 {
        self.values.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The largest sample.
    pub fn max(&self) -> f64 {
        self.values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The largest |self − other| over the grid.
    pub fn max_abs_difference(&self, other: &Spectrum) -> f64 {
        self.values
            .iter()
            .zip(&other.values)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }

    /// `Ok` if every sample is ≥ 0 (an emission spectrum, an illuminant).
    pub fn check_emission(&self) -> Result<(), ColorError> {
        match self.values.iter().position(|&v| v < 0.0) {
            Some(index) => Err(ColorError::Negative {
                index,
                value: self.values[index],
            }),
            None => Ok(()),
        }
    }

    /// `Ok` if every sample is in [0, 1] (a reflectance or transmittance).
    pub fn check_reflectance(&self) -> Result<(), ColorError> {
        match self.values.iter().position(|&v| !(0.0..=1.0).contains(&v)) {
            Some(index) => Err(ColorError::OutsideUnitInterval {
                index,
                value: self.values[index],
            }),
            None => Ok(()),
        }
    }
}

/// `v0·(1 − t) + v1·t` for t ∈ [0, 1], clamped to the interval between `v0` and `v1` (where
/// the exact value lies): no intermediate overflows (`v1 − v0` did for ±1e308, giving NaN),
/// and rounding cannot push the result past f64::MAX.
fn lerp(v0: f64, v1: f64, t: f64) -> f64 {
    (v0 * (1.0 - t) + v1 * t).clamp(v0.min(v1), v0.max(v1))
}

/// Planck's law in SI units: spectral radiance in W·sr⁻¹·m⁻³ at `wavelength_m`.
pub fn planck_radiance(wavelength_m: f64, temperature_k: f64) -> f64 {
    planck_per_unit(wavelength_m, temperature_k, 1.0)
}

/// Planck's law times `unit` (1e-9 for per-nm radiance), ordered so that the large factor
/// `1/expm1(c₂/λT)` (≈ λT/c₂ at high temperatures) multiplies an already small prefactor:
/// the per-nm radiance stays finite up to T ≈ 5e305 K where the value itself exceeds f64.
/// expm1 keeps the Rayleigh–Jeans end (c₂/λT small) accurate.
fn planck_per_unit(wavelength_m: f64, temperature_k: f64, unit: f64) -> f64 {
    let prefactor = PLANCK_C1 * unit / (std::f64::consts::PI * wavelength_m.powi(5));
    prefactor / (PLANCK_C2 / (wavelength_m * temperature_k)).exp_m1()
}

/// Element-wise combination keeping the finite invariant: the first non-finite result (an
/// overflow, or a NaN/∞ factor) is [`ColorError::NonFinite`] at that grid index.
fn checked(values: impl Iterator<Item = f64>) -> Result<Spectrum, ColorError> {
    let values: Vec<f64> = values.collect();
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(ColorError::NonFinite { index });
    }
    Ok(Spectrum { values })
}

// Arithmetic returns `Result`: a sum, difference, product or scaling can overflow (1e200²)
// or be handed NaN (`s * f64::NAN`), and a Spectrum is finite by construction. Write
// `(&a * &b)?`.
macro_rules! binary_op {
    ($trait:ident, $method:ident, $op:tt, $doc:literal) => {
        impl $trait<&Spectrum> for &Spectrum {
            type Output = Result<Spectrum, ColorError>;
            #[doc = $doc]
            fn $method(self, rhs: &Spectrum) -> Result<Spectrum, ColorError> {
                checked(self.values.iter().zip(&rhs.values).map(|(a, b)| a $op b))
            }
        }
        impl $trait for Spectrum {
            type Output = Result<Spectrum, ColorError>;
            #[doc = $doc]
            fn $method(self, rhs: Spectrum) -> Result<Spectrum, ColorError> {
                &self $op &rhs
            }
        }
    };
}
binary_op!(Add, add, +, "Sample-wise sum; `NonFinite` on overflow.");
binary_op!(Sub, sub, -, "Sample-wise difference; `NonFinite` on overflow.");
// The product of two spectra is the component-wise one: light × reflectance.
binary_op!(Mul, mul, *, "Sample-wise product (light × reflectance); `NonFinite` on overflow.");

impl Mul<f64> for &Spectrum {
    type Output = Result<Spectrum, ColorError>;
    /// Scaling; `NonFinite` when `k` is NaN/∞ or the product overflows.
    fn mul(self, k: f64) -> Result<Spectrum, ColorError> {
        checked(self.values.iter().map(|v| v * k))
    }
}

impl Mul<f64> for Spectrum {
    type Output = Result<Spectrum, ColorError>;
    /// Scaling; `NonFinite` when `k` is NaN/∞ or the product overflows.
    fn mul(self, k: f64) -> Result<Spectrum, ColorError> {
        &self * k
    }
}

/// The visible range, 380–780 nm (CIE 015's conventional limits; the grid's 360–830 nm is
/// the CIE tables' full extent, where the eye's sensitivity is below 1e-4 of its peak).
pub const VISIBLE_NM: (f64, f64) = (380.0, 780.0);

/// The bands of the electromagnetic spectrum shown in the course's "The electromagnetic
/// spectrum" slide, shortest wavelengths first. The boundaries are conventions (ISO 20473
/// for UV/IR splits, ITU for radio), not physics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EmBand {
    /// Gamma rays, below 10 pm.
    Gamma,
    /// X-rays, 10 pm – 10 nm.
    XRay,
    /// Ultraviolet, 10 nm – 380 nm.
    Ultraviolet,
    /// Visible light, 380 nm – 780 nm.
    Visible,
    /// Infrared, 780 nm – 1 mm.
    Infrared,
    /// Microwaves, 1 mm – 1 m.
    Microwave,
    /// Radio waves, above 1 m.
    Radio,
}

impl EmBand {
    /// All bands, shortest wavelengths first.
    pub const ALL: [EmBand; 7] = [
        EmBand::Gamma,
        EmBand::XRay,
        EmBand::Ultraviolet,
        EmBand::Visible,
        EmBand::Infrared,
        EmBand::Microwave,
        EmBand::Radio,
    ];

    /// The band's wavelength interval `[low, high)` in metres.
    pub fn range_m(self) -> (f64, f64) {
        match self {
            EmBand::Gamma => (0.0, 1e-11),
            EmBand::XRay => (1e-11, 1e-8),
            EmBand::Ultraviolet => (1e-8, VISIBLE_NM.0 * 1e-9),
            EmBand::Visible => (VISIBLE_NM.0 * 1e-9, VISIBLE_NM.1 * 1e-9),
            EmBand::Infrared => (VISIBLE_NM.1 * 1e-9, 1e-3),
            EmBand::Microwave => (1e-3, 1.0),
            EmBand::Radio => (1.0, f64::INFINITY),
        }
    }

    /// The band containing `wavelength_m` (metres); `None` for non-positive or NaN input.
    pub fn of_wavelength(wavelength_m: f64) -> Option<EmBand> {
        if wavelength_m.is_nan() || wavelength_m <= 0.0 {
            return None;
        }
        EmBand::ALL.into_iter().find(|b| {
            let (lo, hi) = b.range_m();
            wavelength_m >= lo && wavelength_m < hi
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_samples_interpolates_linearly_and_extends_constant() {
        let s = Spectrum::from_samples(&[400.0, 500.0], &[1.0, 3.0]).unwrap();
        assert_eq!(s.at(360.0), Some(1.0));
        assert_eq!(s.at(450.0), Some(2.0));
        assert_eq!(s.at(830.0), Some(3.0));
        let z =
            Spectrum::from_samples_with(&[400.0, 500.0], &[1.0, 3.0], Extrapolation::Zero).unwrap();
        assert_eq!(z.at(399.0), Some(0.0));
        assert_eq!(z.at(400.0), Some(1.0));
        assert_eq!(z.at(500.0), Some(3.0));
        assert_eq!(z.at(501.0), Some(0.0));
    }

    #[test]
    fn from_samples_bad_input_is_error() {
        assert_eq!(Spectrum::from_samples(&[], &[]), Err(ColorError::Empty));
        assert_eq!(
            Spectrum::from_samples(&[400.0, 500.0], &[1.0]),
            Err(ColorError::LengthMismatch {
                wavelengths: 2,
                values: 1
            })
        );
        assert_eq!(
            Spectrum::from_samples(&[400.0, 500.0, 500.0], &[1.0, 2.0, 3.0]),
            Err(ColorError::NonMonotonic { index: 2 })
        );
        assert_eq!(
            Spectrum::from_samples(&[500.0, 400.0], &[1.0, 2.0]),
            Err(ColorError::NonMonotonic { index: 1 })
        );
        assert_eq!(
            Spectrum::from_samples(&[400.0, 500.0], &[1.0, f64::NAN]),
            Err(ColorError::NonFinite { index: 1 })
        );
        assert_eq!(
            Spectrum::from_samples(&[f64::NAN, 500.0], &[1.0, 1.0]),
            Err(ColorError::NonFinite { index: 0 })
        );
        assert!(Spectrum::from_grid_values(vec![0.0; 3]).is_err());
        assert!(Spectrum::blackbody(0.0).is_err());
        assert!(Spectrum::blackbody(f64::NAN).is_err());
        assert!(Spectrum::blackbody(-5.0).is_err());
    }

    #[test]
    fn from_samples_single_sample_is_flat() {
        let s = Spectrum::from_samples(&[550.0], &[0.25]).unwrap();
        assert_eq!(s.min(), 0.25);
        assert_eq!(s.max(), 0.25);
    }

    #[test]
    fn check_emission_and_reflectance_flag_bad_samples() {
        let s = Spectrum::from_samples(&[400.0, 500.0], &[-0.5, 1.5]).unwrap();
        assert!(matches!(
            s.check_emission(),
            Err(ColorError::Negative { index: 0, .. })
        ));
        assert!(matches!(
            s.check_reflectance(),
            Err(ColorError::OutsideUnitInterval { index: 0, .. })
        ));
        let ok = Spectrum::constant(0.5).unwrap();
        assert_eq!(ok.check_reflectance(), Ok(()));
        assert_eq!(ok.check_emission(), Ok(()));
    }

    #[test]
    fn arithmetic_is_componentwise() {
        let a = Spectrum::from_fn(|w| w).unwrap();
        let b = Spectrum::constant(2.0).unwrap();
        assert_eq!((&a * &b).unwrap().at(500.0), Some(1000.0));
        assert_eq!((&a + &b).unwrap().at(500.0), Some(502.0));
        assert_eq!((&a - &b).unwrap().at(500.0), Some(498.0));
        assert_eq!((&a * 0.5).unwrap().at(500.0), Some(250.0));
    }

    #[test]
    fn sprague_resampling_matches_colour_science() {
        // reference/horseshoe.csv: a 10 nm reflectance (400–700 nm, 31 samples) resampled to
        // 1 nm by colour-science's LinearInterpolator and SpragueInterpolator (constant
        // extrapolation). Same arithmetic up to the order of the sums (Horner here, powers
        // there): ~10 roundings of values ≤ 1, so 1e-14 (measured 1.1e-16 linear, 5.6e-16
        // Sprague).
        let coarse = crate::fixture::records("coarse");
        let wl: Vec<f64> = coarse.iter().map(|r| crate::fixture::num(r[0])).collect();
        let v: Vec<f64> = coarse.iter().map(|r| crate::fixture::num(r[1])).collect();
        let lin = Spectrum::from_samples(&wl, &v).unwrap();
        let spr = Spectrum::from_samples_interpolated(
            &wl,
            &v,
            Interpolation::Sprague,
            Extrapolation::Constant,
        )
        .unwrap();
        let (mut e_lin, mut e_spr, mut gap) = (0.0f64, 0.0f64, 0.0f64);
        for (i, r) in crate::fixture::records("sprague").iter().enumerate() {
            let (l, s) = (crate::fixture::num(r[1]), crate::fixture::num(r[2]));
            e_lin = e_lin.max((lin.values()[i] - l).abs());
            e_spr = e_spr.max((spr.values()[i] - s).abs());
            gap = gap.max((l - s).abs());
        }
        assert!(
            e_lin < 1e-14 && e_spr < 1e-14,
            "linear {e_lin:e}, Sprague {e_spr:e}"
        );
        // The two methods really differ on this curve (measured 3.8e-3), so the test tells
        // them apart.
        assert!(gap > 1e-3, "{gap:e}");
        // Every sample is reproduced.
        for (w, x) in wl.iter().zip(&v) {
            assert!((spr.at(*w).unwrap() - x).abs() < 1e-15);
        }
    }

    #[test]
    fn sprague_refuses_what_it_cannot_do() {
        let wl = [400.0, 410.0, 420.0, 430.0, 440.0, 450.0];
        let v = [0.1; 6];
        let sprague = |w: &[f64], v: &[f64]| {
            Spectrum::from_samples_interpolated(w, v, Interpolation::Sprague, Extrapolation::Zero)
        };
        assert_eq!(
            sprague(&wl[..5], &v[..5]),
            Err(ColorError::TooFewSamples { needed: 6, got: 5 })
        );
        let uneven = [400.0, 410.0, 420.0, 435.0, 440.0, 450.0];
        assert_eq!(
            sprague(&uneven, &v),
            Err(ColorError::NonUniformSpacing { index: 3 })
        );
        // A constant stays constant (the boundary coefficients sum to 209), zero outside.
        let s = sprague(&wl, &v).unwrap();
        assert!((s.at(423.0).unwrap() - 0.1).abs() < 1e-15);
        assert_eq!(s.at(460.0), Some(0.0));
    }

    #[test]
    fn arithmetic_keeps_the_finite_invariant() {
        // The review's cases: each used to build a Spectrum holding NaN or ∞.
        let one = Spectrum::constant(1.0).unwrap();
        assert_eq!(&one * f64::NAN, Err(ColorError::NonFinite { index: 0 }));
        assert_eq!(
            &one * f64::INFINITY,
            Err(ColorError::NonFinite { index: 0 })
        );
        let big = Spectrum::constant(1e200).unwrap();
        assert_eq!(&big * &big, Err(ColorError::NonFinite { index: 0 }));
        let max = Spectrum::constant(f64::MAX).unwrap();
        assert_eq!(&max + &max, Err(ColorError::NonFinite { index: 0 }));
        assert_eq!(
            &max - &(&max * -1.0).unwrap(),
            Err(ColorError::NonFinite { index: 0 })
        );
        // Interpolating between ±1e308 overflowed v1 − v0 and gave NaN at 450 nm; the
        // weighted form gives the exact 0 there, and every sample stays in [−1e308, 1e308].
        let r = Spectrum::from_samples(&[400.0, 500.0], &[-1e308, 1e308]).unwrap();
        assert_eq!(r.at(450.0), Some(0.0));
        assert!(r.values().iter().all(|v| v.is_finite() && v.abs() <= 1e308));
        let m = Spectrum::from_samples(&[400.0, 401.0], &[f64::MAX, f64::MAX]).unwrap();
        assert_eq!(m.at(400.3), Some(f64::MAX));
    }

    #[test]
    fn blackbody_is_finite_up_to_its_documented_maximum() {
        // 1e300 K used to be refused as NonFinite although the doc promised any temperature.
        // Rayleigh–Jeans: L(λ) → c₁T/(π c₂ λ⁴) once c₂/λT ≪ 1 (relative correction
        // c₂/(2λT) ≈ 2e-296 here, invisible); both forms round ~6 operations, so they agree
        // within ~1e-15 relative: allow 1e-14.
        for t in [1e300, MAX_BLACKBODY_K] {
            let s = Spectrum::blackbody(t).unwrap();
            for (i, &v) in s.values().iter().enumerate().step_by(47) {
                let wl = grid_wavelength(i) * 1e-9;
                let rj = PLANCK_C1 * 1e-9 / (std::f64::consts::PI * PLANCK_C2 * wl.powi(4)) * t;
                assert!(
                    (v / rj - 1.0).abs() < 1e-14,
                    "{t:e} K, {wl:e}: {v:e} vs {rj:e}"
                );
            }
        }
        assert_eq!(
            Spectrum::blackbody(1e306),
            Err(ColorError::InvalidTemperature(1e306))
        );
    }

    #[test]
    fn blackbody_matches_wien_displacement() {
        // Wien: λ_max = b/T with b = c₂/4.965114231744276 (root of x = 5(1 − e^{−x})); at
        // 5000 K that is 579.5 nm, and the 1 nm grid can only locate it to ±0.5 nm.
        let t = 5000.0;
        let s = Spectrum::blackbody(t).unwrap();
        let imax = (0..GRID_LEN)
            .max_by(|&i, &j| s.values()[i].total_cmp(&s.values()[j]))
            .unwrap();
        let expected = PLANCK_C2 / 4.965114231744276 / t * 1e9;
        assert!(
            (grid_wavelength(imax) - expected).abs() <= 0.5,
            "{imax} vs {expected}"
        );
    }

    #[test]
    fn blackbody_extreme_temperatures_stay_finite() {
        // 1 K underflows to zero in the visible; 1e9 K is deep in Rayleigh–Jeans.
        let cold = Spectrum::blackbody(1.0).unwrap();
        assert_eq!(cold.max(), 0.0);
        let hot = Spectrum::blackbody(1e9).unwrap();
        // Rayleigh–Jeans L ≈ c₁T/(π c₂ λ⁴) is within c₂/(2λT) ≈ 2e-5 relative at 360 nm.
        let rj = PLANCK_C1 * 1e9 / (std::f64::consts::PI * PLANCK_C2 * (360e-9f64).powi(4)) * 1e-9;
        assert!((hot.values()[0] / rj - 1.0).abs() < 3e-5);
    }

    #[test]
    fn monochromatic_splits_between_bins() {
        let s = Spectrum::monochromatic(500.25, 2.0).unwrap();
        assert_eq!(s.at(500.0), Some(1.5));
        assert_eq!(s.at(501.0), Some(0.5));
        assert!(Spectrum::monochromatic(300.0, 1.0).is_err());
        let end = Spectrum::monochromatic(830.0, 1.0).unwrap();
        assert_eq!(end.at(830.0), Some(1.0));
    }

    #[test]
    fn em_band_classifies_wavelengths() {
        assert_eq!(EmBand::of_wavelength(550e-9), Some(EmBand::Visible));
        assert_eq!(EmBand::of_wavelength(300e-9), Some(EmBand::Ultraviolet));
        assert_eq!(EmBand::of_wavelength(1e-6), Some(EmBand::Infrared));
        assert_eq!(EmBand::of_wavelength(1e-12), Some(EmBand::Gamma));
        assert_eq!(EmBand::of_wavelength(1e-9), Some(EmBand::XRay));
        assert_eq!(EmBand::of_wavelength(0.1), Some(EmBand::Microwave));
        assert_eq!(EmBand::of_wavelength(100.0), Some(EmBand::Radio));
        assert_eq!(EmBand::of_wavelength(-1.0), None);
        assert_eq!(EmBand::of_wavelength(f64::NAN), None);
        // The bands tile (0, ∞) without gaps.
        for w in EmBand::ALL.windows(2) {
            assert_eq!(w[0].range_m().1, w[1].range_m().0);
        }
    }
}
