//! The render target: a colour buffer (linear f32 RGBA by default, or 8-bit unorm/sRGB, see
//! [`ColorFormat`]) and a depth buffer, with one or more samples per pixel, stored in 64×64
//! tiles so that tiles can be rendered in parallel.
//!
//! The default colour stays linear and unclamped (a float target); encoding to sRGB bytes is
//! the caller's business (DESIGN.md: sRGB only at file boundaries). The 8-bit formats are the
//! GPU attachments of the same names (4 bytes per sample instead of 16); reads return linear
//! values whatever the format. Depth is stored as `u32` codes whose
//! integer order is the depth order for every [`DepthFormat`]: unorm codes directly, and the
//! bit patterns of non-negative f32 (which sort like the floats).

use glam::Vec4;

use crate::color::ColorFormat;
use crate::error::RasterError;
use crate::sample::SamplePattern;

/// Tile size in pixels (a power of two, a multiple of 16 for the hierarchical walk).
pub const TILE: u32 = 64;
/// Largest accepted width or height of a render target.
pub const MAX_DIMENSION: u32 = 1 << 15;
/// Largest accepted number of samples (width × height × samples per pixel): 2^27, i.e. 2 GiB
/// of colour; beyond that `RenderTarget::new` returns an error instead of aborting on
/// allocation.
pub const MAX_SAMPLES_TOTAL: u64 = 1 << 27;

/// How depth values are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DepthFormat {
    /// IEEE f32 in [0, 1] (use with reversed-Z for the best precision).
    #[default]
    F32,
    /// 24-bit unsigned normalised: code `round(d·(2^24 − 1))`.
    Unorm24,
    /// 16-bit unsigned normalised: code `round(d·(2^16 − 1))`.
    Unorm16,
}

impl DepthFormat {
    /// Encodes a window depth `d` (clamped to [0, 1]; NaN becomes 0) as a code whose integer
    /// order is the depth order. Unorm codes are `d·(2^N − 1)` rounded to nearest, ties to
    /// even (the f64 product is exact: a 24-bit mantissa times a 24-bit integer).
    #[inline]
    pub fn encode(self, d: f32) -> u32 {
        let d = clamp01(d);
        match self {
            DepthFormat::F32 => d.to_bits(),
            DepthFormat::Unorm24 => round_to_u32(f64::from(d) * f64::from((1u32 << 24) - 1)),
            DepthFormat::Unorm16 => round_to_u32(f64::from(d) * f64::from((1u32 << 16) - 1)),
        }
    }

    /// [`DepthFormat::encode`] of 16 values at once (the same results, in a loop per format so
    /// that it vectorises).
    #[inline]
    pub fn encode_16(self, d: &[f32; 16], out: &mut [u32; 16]) {
        match self {
            DepthFormat::F32 => {
                for t in 0..16 {
                    out[t] = clamp01(d[t]).to_bits();
                }
            }
            DepthFormat::Unorm24 => {
                for t in 0..16 {
                    out[t] = round_to_u32(f64::from(clamp01(d[t])) * f64::from((1u32 << 24) - 1));
                }
            }
            DepthFormat::Unorm16 => {
                for t in 0..16 {
                    out[t] = round_to_u32(f64::from(clamp01(d[t])) * f64::from((1u32 << 16) - 1));
                }
            }
        }
    }

    /// Decodes a stored code back to a window depth in [0, 1].
    pub fn decode(self, code: u32) -> f32 {
        match self {
            DepthFormat::F32 => f32::from_bits(code),
            DepthFormat::Unorm24 => (f64::from(code) / f64::from((1u32 << 24) - 1)) as f32,
            DepthFormat::Unorm16 => (f64::from(code) / f64::from((1u32 << 16) - 1)) as f32,
        }
    }
}

/// Clamps to [0, 1] with NaN mapped to 0 and −0 to +0 (so that the bits sort like the values).
#[inline]
#[allow(clippy::manual_clamp)]
fn clamp01(d: f32) -> f32 {
    // `max` returns the non-NaN operand (IEEE maxNum), which `clamp` would not; `+ 0.0` turns
    // −0 into +0.
    d.max(0.0).min(1.0) + 0.0
}

/// Rounds `0 ≤ x < 2^31` to the nearest integer, ties to even, without a saturating cast:
/// adding 2^52 leaves the rounded integer in the low mantissa bits.
#[inline]
fn round_to_u32(x: f64) -> u32 {
    (x + 4_503_599_627_370_496.0).to_bits() as u32
}

/// One 64×64 tile: samples of pixel `(lx, ly)` at `(ly·64 + lx)·samples + s`. Crate-private:
/// its layout is the pipeline's business, users read pixels through [`RenderTarget`].
#[derive(Debug, Clone)]
pub(crate) struct Tile {
    /// Column of the tile's first pixel.
    pub x0: u32,
    /// Row of the tile's first pixel.
    pub y0: u32,
    /// Linear RGBA per sample ([`ColorFormat::Rgba32F`]; empty otherwise).
    pub color: Vec<[f32; 4]>,
    /// Encoded RGBA bytes per sample, packed little-endian (R in the low byte: the memory
    /// layout of `[r, g, b, a]`), for the 8-bit formats; empty otherwise.
    pub color8: Vec<u32>,
    /// Depth codes per sample.
    pub depth: Vec<u32>,
}

/// A colour + depth render target with `samples` samples per pixel, reusable across draws
/// (clear it, draw many meshes, resolve).
#[derive(Debug, Clone)]
pub struct RenderTarget {
    width: u32,
    height: u32,
    pattern: SamplePattern,
    offsets: Vec<[i64; 2]>,
    depth_format: DepthFormat,
    color_format: ColorFormat,
    tiles_x: u32,
    tiles_y: u32,
    pub(crate) tiles: Vec<Tile>,
}

impl RenderTarget {
    /// A target of `width × height` pixels, one sample per pixel at the pixel centre, cleared
    /// to transparent black and depth 1.
    ///
    /// # Errors
    /// As [`RenderTarget::with_samples`].
    pub fn new(width: u32, height: u32, depth_format: DepthFormat) -> Result<Self, RasterError> {
        Self::with_samples(width, height, depth_format, SamplePattern::Single)
    }

    /// A target with the sample positions of `pattern` in every pixel. A 0×0 target is valid
    /// (every draw into it is a no-op).
    ///
    /// # Errors
    /// [`RasterError::TargetTooLarge`] when a dimension exceeds [`MAX_DIMENSION`] or the
    /// sample count exceeds [`MAX_SAMPLES_TOTAL`]; [`RasterError::InvalidSamplePattern`] for a
    /// pattern without samples or with more than 16.
    pub fn with_samples(
        width: u32,
        height: u32,
        depth_format: DepthFormat,
        pattern: SamplePattern,
    ) -> Result<Self, RasterError> {
        Self::with_format(width, height, depth_format, pattern, ColorFormat::Rgba32F)
    }

    /// A target with the sample positions of `pattern` and colours stored in `color_format`.
    ///
    /// # Errors
    /// As [`RenderTarget::with_samples`].
    pub fn with_format(
        width: u32,
        height: u32,
        depth_format: DepthFormat,
        pattern: SamplePattern,
        color_format: ColorFormat,
    ) -> Result<Self, RasterError> {
        let offsets = pattern.offsets()?;
        if width > MAX_DIMENSION
            || height > MAX_DIMENSION
            || u64::from(width) * u64::from(height) * offsets.len() as u64 > MAX_SAMPLES_TOTAL
        {
            return Err(RasterError::TargetTooLarge { width, height });
        }
        let tiles_x = width.div_ceil(TILE);
        let tiles_y = height.div_ceil(TILE);
        let per_tile = (TILE * TILE) as usize * offsets.len();
        let mut tiles = Vec::with_capacity((tiles_x * tiles_y) as usize);
        for ty in 0..tiles_y {
            for tx in 0..tiles_x {
                tiles.push(Tile {
                    x0: tx * TILE,
                    y0: ty * TILE,
                    color: if color_format.is_8bit() {
                        Vec::new()
                    } else {
                        vec![[0.0; 4]; per_tile]
                    },
                    color8: if color_format.is_8bit() {
                        vec![0; per_tile]
                    } else {
                        Vec::new()
                    },
                    depth: vec![depth_format.encode(1.0); per_tile],
                });
            }
        }
        Ok(RenderTarget {
            width,
            height,
            pattern,
            offsets,
            depth_format,
            color_format,
            tiles_x,
            tiles_y,
            tiles,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Samples per pixel.
    pub fn samples(&self) -> usize {
        self.offsets.len()
    }

    /// The sample pattern.
    pub fn pattern(&self) -> SamplePattern {
        self.pattern
    }

    /// Sample positions inside a pixel, in sub-pixels from its top-left corner (row
    /// coordinates).
    pub fn sample_offsets(&self) -> &[[i64; 2]] {
        &self.offsets
    }

    /// The depth format.
    pub fn depth_format(&self) -> DepthFormat {
        self.depth_format
    }

    /// The colour format.
    pub fn color_format(&self) -> ColorFormat {
        self.color_format
    }

    /// Number of tiles across and down.
    pub fn tile_counts(&self) -> (u32, u32) {
        (self.tiles_x, self.tiles_y)
    }

    /// Sets every sample's colour (quantised by the 8-bit formats).
    pub fn clear_color(&mut self, c: Vec4) {
        let b = self.color_format.encode8(c);
        for t in &mut self.tiles {
            t.color.fill(c.to_array());
            t.color8.fill(u32::from_le_bytes(b));
        }
    }

    /// Sets every sample's depth (window depth, clamped to [0, 1]; use 0 with reversed-Z).
    pub fn clear_depth(&mut self, d: f32) {
        let code = self.depth_format.encode(d);
        for t in &mut self.tiles {
            t.depth.fill(code);
        }
    }

    /// The storage index of sample `s` of pixel `(x, y)`: (tile, index in tile).
    fn locate(&self, x: u32, y: u32, s: usize) -> (usize, usize) {
        let tile = (y / TILE * self.tiles_x + x / TILE) as usize;
        let local = ((y % TILE) * TILE + x % TILE) as usize;
        (tile, local * self.offsets.len() + s)
    }

    /// The colour of one sample; `None` outside the target.
    pub fn sample_color(&self, x: u32, y: u32, s: usize) -> Option<Vec4> {
        if x >= self.width || y >= self.height || s >= self.offsets.len() {
            return None;
        }
        let (t, i) = self.locate(x, y, s);
        Some(self.stored(t, i))
    }

    /// The stored bytes of one sample of an 8-bit target; `None` outside the target or for
    /// [`ColorFormat::Rgba32F`].
    pub fn sample_rgba8(&self, x: u32, y: u32, s: usize) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height || s >= self.offsets.len() {
            return None;
        }
        let (t, i) = self.locate(x, y, s);
        self.tiles[t].color8.get(i).map(|c| c.to_le_bytes())
    }

    /// The linear colour stored at index `i` of tile `t`.
    #[inline]
    fn stored(&self, t: usize, i: usize) -> Vec4 {
        let tile = &self.tiles[t];
        if self.color_format.is_8bit() {
            self.color_format.decode8(tile.color8[i].to_le_bytes())
        } else {
            Vec4::from_array(tile.color[i])
        }
    }

    /// The window depth of one sample; `None` outside the target.
    pub fn sample_depth(&self, x: u32, y: u32, s: usize) -> Option<f32> {
        if x >= self.width || y >= self.height || s >= self.offsets.len() {
            return None;
        }
        let (t, i) = self.locate(x, y, s);
        Some(self.depth_format.decode(self.tiles[t].depth[i]))
    }

    /// The resolved colour of a pixel: the course's average `(1/n)·Σ I(x_k, y_k)` over its
    /// samples (the box filter of supersampling and MSAA resolve); `None` outside the target.
    pub fn pixel(&self, x: u32, y: u32) -> Option<Vec4> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let n = self.offsets.len();
        let (t, i) = self.locate(x, y, 0);
        let mut sum = Vec4::ZERO;
        for k in i..i + n {
            sum += self.stored(t, k);
        }
        Some(sum / n as f32)
    }

    /// The resolved image, row-major from row 0 (the top row with
    /// [`FillConvention::TopLeftYDown`](crate::FillConvention), the bottom row with
    /// `GlBottomUp`), linear RGBA.
    pub fn resolve(&self) -> Vec<Vec4> {
        let mut out = Vec::with_capacity((self.width * self.height) as usize);
        for y in 0..self.height {
            for x in 0..self.width {
                out.push(self.pixel(x, y).unwrap_or(Vec4::ZERO));
            }
        }
        out
    }

    /// The resolved image encoded in the target's 8-bit format (unorm8 for
    /// [`ColorFormat::Rgba32F`]), row-major as [`RenderTarget::resolve`]. With one sample per
    /// pixel an 8-bit target returns its stored bytes unchanged (decoding then encoding a code
    /// gives it back).
    pub fn resolve_rgba8(&self) -> Vec<[u8; 4]> {
        let f = self.color_format;
        self.resolve().into_iter().map(|c| f.encode8(c)).collect()
    }

    /// The depth of sample 0 of every pixel, row-major.
    pub fn depth_image(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity((self.width * self.height) as usize);
        for y in 0..self.height {
            for x in 0..self.width {
                out.push(self.sample_depth(x, y, 0).unwrap_or(1.0));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_encode_rounds_to_nearest_and_orders() {
        // Against exact f64 rounding (ties to even) on a sweep including the tie d = ½.
        for fmt in [DepthFormat::Unorm24, DepthFormat::Unorm16] {
            let max = match fmt {
                DepthFormat::Unorm24 => f64::from((1u32 << 24) - 1),
                _ => f64::from((1u32 << 16) - 1),
            };
            for k in 0..=10_000u32 {
                let d = k as f32 / 10_000.0;
                let x = f64::from(d) * max;
                assert_eq!(f64::from(fmt.encode(d)), x.round_ties_even(), "{fmt:?} {d}");
            }
            assert_eq!(fmt.encode(0.5), (0.5 * max).round_ties_even() as u32);
            assert_eq!(fmt.encode(f32::NAN), 0);
            assert_eq!(fmt.encode(-3.0), 0);
            assert_eq!(fmt.encode(7.0), max as u32);
        }
        assert_eq!(DepthFormat::F32.encode(-0.0), 0);
        assert_eq!(DepthFormat::F32.encode(f32::NAN), 0);
        // The integer order of codes is the depth order, for every format.
        for fmt in [DepthFormat::F32, DepthFormat::Unorm24, DepthFormat::Unorm16] {
            let mut prev = 0;
            for k in 0..=1000 {
                let c = fmt.encode(k as f32 / 1000.0);
                assert!(c >= prev);
                prev = c;
            }
            let mut a = [0.0f32; 16];
            for (t, x) in a.iter_mut().enumerate() {
                *x = t as f32 / 15.0 - 0.1;
            }
            let mut out = [0u32; 16];
            fmt.encode_16(&a, &mut out);
            assert_eq!(out, a.map(|x| fmt.encode(x)));
        }
    }
}
