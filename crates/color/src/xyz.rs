//! CIE XYZ tristimulus values, xy chromaticities and xyY.

use crate::ColorError;

/// CIE XYZ tristimulus values (scaled so the reference white has Y = 1 unless said).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xyz {
    /// X.
    pub x: f64,
    /// Y (luminance).
    pub y: f64,
    /// Z.
    pub z: f64,
}

/// A CIE xy chromaticity: `x = X/(X+Y+Z)`, `y = Y/(X+Y+Z)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chromaticity {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
}

/// CIE xyY: a chromaticity and a luminance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct XyY {
    /// The chromaticity.
    pub xy: Chromaticity,
    /// The luminance Y.
    pub luminance: f64,
}

impl Xyz {
    /// Builds from components.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }

    /// The components as an array.
    pub const fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// From an array `[X, Y, Z]`.
    pub const fn from_array(a: [f64; 3]) -> Self {
        Self {
            x: a[0],
            y: a[1],
            z: a[2],
        }
    }

    /// The same colour scaled by `k`.
    pub fn scale(self, k: f64) -> Self {
        Self {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
        }
    }

    /// The xy chromaticity; `Err(NoChromaticity)` when X + Y + Z ≤ 0 or is not finite
    /// (black has no chromaticity; colour-science returns the white point instead, a
    /// policy the caller can apply with `unwrap_or`).
    pub fn chromaticity(self) -> Result<Chromaticity, ColorError> {
        let s = self.x + self.y + self.z;
        if !(s > 0.0 && s.is_finite()) {
            return Err(ColorError::NoChromaticity(s));
        }
        Ok(Chromaticity {
            x: self.x / s,
            y: self.y / s,
        })
    }

    /// xyY; see [`Xyz::chromaticity`] for black.
    pub fn to_xyy(self) -> Result<XyY, ColorError> {
        Ok(XyY {
            xy: self.chromaticity()?,
            luminance: self.y,
        })
    }

    /// The largest relative component difference `|a − b| / max(|b|, floor)`, for tests and
    /// tolerance checks against a reference `b`.
    pub fn max_relative_difference(self, reference: Xyz, floor: f64) -> f64 {
        let a = self.to_array();
        let b = reference.to_array();
        (0..3)
            .map(|i| (a[i] - b[i]).abs() / b[i].abs().max(floor))
            .fold(0.0, f64::max)
    }
}

impl Chromaticity {
    /// CIE D65 as tabulated to 4 decimals (IEC 61966-2-1's sRGB white).
    pub const D65: Chromaticity = Chromaticity {
        x: 0.3127,
        y: 0.3290,
    };
    /// CIE illuminant A, CIE 1931 2° (CIE 015:2004 Table T.3, colour-science's value).
    pub const A: Chromaticity = Chromaticity {
        x: 0.44758,
        y: 0.40745,
    };
    /// The equal-energy white E.
    pub const E: Chromaticity = Chromaticity {
        x: 1.0 / 3.0,
        y: 1.0 / 3.0,
    };

    /// Builds from components.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// The XYZ with this chromaticity and luminance Y; `Err` when y = 0 (unless Y = 0
    /// too, which is black).
    pub fn to_xyz(self, luminance: f64) -> Result<Xyz, ColorError> {
        if self.y == 0.0 {
            return if luminance == 0.0 {
                Ok(Xyz::new(0.0, 0.0, 0.0))
            } else {
                Err(ColorError::ZeroChromaticityY)
            };
        }
        let k = luminance / self.y;
        Ok(Xyz {
            x: self.x * k,
            y: luminance,
            z: (1.0 - self.x - self.y) * k,
        })
    }

    /// Euclidean distance in the xy plane.
    pub fn distance(self, other: Chromaticity) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

impl XyY {
    /// Back to XYZ.
    pub fn to_xyz(self) -> Result<Xyz, ColorError> {
        self.xy.to_xyz(self.luminance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xyy_round_trip() {
        let c = Xyz::new(0.2, 0.3, 0.4);
        let back = c.to_xyy().unwrap().to_xyz().unwrap();
        // Two roundings per component: a few ulps.
        assert!(back.max_relative_difference(c, 1e-300) < 1e-15);
    }

    #[test]
    fn chromaticity_of_black_is_error() {
        assert!(matches!(
            Xyz::new(0.0, 0.0, 0.0).chromaticity(),
            Err(ColorError::NoChromaticity(_))
        ));
        assert!(Xyz::new(f64::NAN, 0.0, 0.0).chromaticity().is_err());
        assert_eq!(
            Chromaticity::new(0.3, 0.0).to_xyz(0.0),
            Ok(Xyz::new(0.0, 0.0, 0.0))
        );
        assert_eq!(
            Chromaticity::new(0.3, 0.0).to_xyz(1.0),
            Err(ColorError::ZeroChromaticityY)
        );
    }
}
