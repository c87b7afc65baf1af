//! The crate's error type: every fallible operation names what was wrong with its input.

use thiserror::Error;

/// What went wrong in a colour computation. Functions never panic on user data: bad input
/// comes back as one of these.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ColorError {
    /// A wavelength list (or a sample list) was empty.
    #[error("empty sample list")]
    Empty,
    /// Wavelengths and values have different lengths.
    #[error("{wavelengths} wavelengths but {values} values")]
    LengthMismatch {
        /// Number of wavelengths given.
        wavelengths: usize,
        /// Number of values given.
        values: usize,
    },
    /// Wavelengths are not strictly increasing at `index`.
    #[error("wavelengths not strictly increasing at index {index}")]
    NonMonotonic {
        /// First index whose wavelength is not greater than the previous one.
        index: usize,
    },
    /// A NaN or infinite number at `index` (of the samples, or of the wavelengths).
    #[error("non-finite value at index {index}")]
    NonFinite {
        /// Index of the offending value.
        index: usize,
    },
    /// A negative sample where only non-negative ones are allowed (emission spectra).
    #[error("negative sample {value} at index {index}")]
    Negative {
        /// Index of the offending value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A reflectance or transmittance sample outside [0, 1].
    #[error("reflectance {value} at index {index} is outside [0, 1]")]
    OutsideUnitInterval {
        /// Index of the offending value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A grid-valued spectrum with the wrong number of samples.
    #[error("expected {expected} grid samples, got {got}")]
    GridLength {
        /// [`crate::GRID_LEN`].
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// An integration step that does not divide the 360–830 nm grid (or is zero).
    #[error("integration step {0} nm does not divide the 470 nm grid span")]
    InvalidStep(usize),
    /// A wavelength outside the range a table covers.
    #[error("wavelength {0} nm is outside the tabulated range")]
    WavelengthOutOfRange(f64),
    /// A blackbody temperature outside (0, `MAX_BLACKBODY_K`] (3e305 K).
    #[error("temperature {0} K is outside (0, 3e305] K")]
    InvalidTemperature(f64),
    /// The normalising luminance (Y of the reference white) is zero.
    #[error("reference luminance is zero: cannot normalise")]
    ZeroLuminance,
    /// The method needs more samples than were given.
    #[error("{needed} samples needed, got {got}")]
    TooFewSamples {
        /// Minimum number of samples.
        needed: usize,
        /// Number given.
        got: usize,
    },
    /// The method needs uniformly spaced wavelengths (Sprague interpolation).
    #[error("wavelength spacing not uniform at index {index}")]
    NonUniformSpacing {
        /// Index of the first wavelength whose gap differs from the first gap.
        index: usize,
    },
    /// An intermediate result overflowed f64 (samples near f64::MAX).
    #[error("{0} overflowed f64")]
    Overflow(&'static str),
    /// X + Y + Z is zero (or negative): black has no chromaticity.
    #[error("X + Y + Z = {0}: no chromaticity")]
    NoChromaticity(f64),
    /// A chromaticity with y = 0 cannot carry a luminance.
    #[error("chromaticity y = 0 cannot be scaled to a luminance")]
    ZeroChromaticityY,
    /// A 3×3 matrix that should be invertible is singular (collinear primaries, ...).
    #[error("singular matrix (determinant {0})")]
    Singular(f64),
    /// The colour coincides with the white point: no hue direction.
    #[error("colour coincides with the white point: no dominant wavelength")]
    Achromatic,
    /// The white point lies outside the spectral locus.
    #[error("white point outside the spectral locus")]
    WhiteOutsideLocus,
    /// A severity outside [0, 1] for colour-vision deficiency simulation.
    #[error("severity {0} is outside [0, 1]")]
    InvalidSeverity(f64),
    /// No metamer exists within the physical bounds (e.g. a reflectance at 0 or 1 everywhere).
    #[error("no room for a metameric black within the physical bounds")]
    NoMetamer,
    /// Image dimensions that are zero or too large to allocate.
    #[error("invalid image size {width}×{height}")]
    InvalidImageSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
}
