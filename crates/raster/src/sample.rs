//! Sample positions inside a pixel: the single centre sample, the regular grid of the course's
//! super-sampling, a jittered grid, the rotated grid, and the Direct3D standard MSAA patterns.
//!
//! Positions are sub-pixel offsets `(0…256)` from the pixel's top-left corner in row
//! coordinates, so every sample lies on the rasterizer's fixed-point grid and coverage stays
//! exact. Patterns whose ideal positions are not multiples of 1/256 pixel (a 3×3 grid) are
//! rounded to the nearest sub-pixel; the doc of each variant says so.

use crate::error::RasterError;
use crate::setup::{SUBPIXEL_HALF, SUBPIXEL_ONE};

/// Most samples per pixel.
pub const MAX_SAMPLES: usize = 16;

/// Where the samples of a pixel are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SamplePattern {
    /// One sample at the pixel centre.
    #[default]
    Single,
    /// `k × k` samples at the centres of a regular grid ("super-sampling: grille régulière"),
    /// `1 ≤ k ≤ 4`; positions `(i + ½)/k` rounded to 1/256 pixel (exact for k = 1, 2, 4).
    Grid(u32),
    /// `k × k` stratified samples: one per grid cell at a pseudo-random position keyed by
    /// `(seed, sample index, dimension)` only (the same pattern in every pixel), quantised to
    /// 1/256 pixel; `1 ≤ k ≤ 4`.
    Jittered {
        /// Cells per side.
        k: u32,
        /// Seed of the jitter.
        seed: u64,
    },
    /// The 4-sample rotated grid (RGSS): a 2×2 grid rotated by atan(1/2), every x and y
    /// distinct, the same positions as Direct3D's 4× pattern.
    RotatedGrid4,
    /// The Direct3D 11 standard multisample pattern with N = 2, 4, 8 or 16 samples (positions
    /// on a 1/16-pixel grid), as used by MSAA.
    Standard(u32),
}

/// Direct3D 11 standard sample positions in 1/16 pixel from the centre (y down).
const D3D2: [[i64; 2]; 2] = [[4, 4], [-4, -4]];
const D3D4: [[i64; 2]; 4] = [[-2, -6], [6, -2], [-6, 2], [2, 6]];
const D3D8: [[i64; 2]; 8] = [
    [1, -3],
    [-1, 3],
    [5, 1],
    [-3, -5],
    [-5, 5],
    [-7, -1],
    [3, 7],
    [7, -7],
];
const D3D16: [[i64; 2]; 16] = [
    [1, 1],
    [-1, -3],
    [-3, 2],
    [4, -1],
    [-5, -2],
    [2, 5],
    [5, 3],
    [3, -5],
    [-2, 6],
    [0, -7],
    [-4, -6],
    [-6, 4],
    [-8, 0],
    [7, -4],
    [6, 7],
    [-7, -8],
];

/// SplitMix64: a stateless hash turning a key into well-mixed bits.
pub(crate) fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl SamplePattern {
    /// The sample offsets in sub-pixels from the pixel's top-left corner.
    ///
    /// # Errors
    /// [`RasterError::InvalidSamplePattern`] for a grid side outside 1…4 or an MSAA count
    /// other than 2, 4, 8, 16.
    pub fn offsets(&self) -> Result<Vec<[i64; 2]>, RasterError> {
        let from16 = |t: &[[i64; 2]]| {
            t.iter()
                .map(|p| [SUBPIXEL_HALF + 16 * p[0], SUBPIXEL_HALF + 16 * p[1]])
                .collect::<Vec<_>>()
        };
        match *self {
            SamplePattern::Single => Ok(vec![[SUBPIXEL_HALF, SUBPIXEL_HALF]]),
            SamplePattern::Grid(k) | SamplePattern::Jittered { k, .. } if !(1..=4).contains(&k) => {
                Err(RasterError::InvalidSamplePattern(
                    "grid side must be 1 to 4",
                ))
            }
            SamplePattern::Grid(k) => {
                let k = i64::from(k);
                let mut v = Vec::new();
                for j in 0..k {
                    for i in 0..k {
                        // (i + ½)/k pixel, rounded to the nearest sub-pixel.
                        let c = |i: i64| ((2 * i + 1) * SUBPIXEL_ONE + k) / (2 * k);
                        v.push([c(i), c(j)]);
                    }
                }
                Ok(v)
            }
            SamplePattern::Jittered { k, seed } => {
                let k = i64::from(k);
                let mut v = Vec::new();
                for j in 0..k {
                    for i in 0..k {
                        let s = (j * k + i) as u64;
                        let u = |dim: u64| {
                            let h = splitmix64(seed ^ splitmix64(s.wrapping_mul(2) + dim));
                            // A sub-pixel position inside the cell [c·256/k, (c+1)·256/k).
                            (h >> 11) as f64 / (1u64 << 53) as f64
                        };
                        let pos = |c: i64, r: f64| {
                            let x = ((c as f64 + r) * SUBPIXEL_ONE as f64 / k as f64).floor();
                            (x as i64).clamp(0, SUBPIXEL_ONE - 1)
                        };
                        v.push([pos(i, u(0)), pos(j, u(1))]);
                    }
                }
                Ok(v)
            }
            SamplePattern::RotatedGrid4 => Ok(from16(&D3D4)),
            SamplePattern::Standard(2) => Ok(from16(&D3D2)),
            SamplePattern::Standard(4) => Ok(from16(&D3D4)),
            SamplePattern::Standard(8) => Ok(from16(&D3D8)),
            SamplePattern::Standard(16) => Ok(from16(&D3D16)),
            SamplePattern::Standard(_) => Err(RasterError::InvalidSamplePattern(
                "MSAA sample count must be 2, 4, 8 or 16",
            )),
        }
    }
}
