//! A small antialiased canvas for plots of curves (the Runge picture of the xtask): it draws
//! polylines in linear light and returns sRGB-encoded pixel buffers; writing files is the
//! caller's business.
//!
//! Coverage of a line of width `w` at a pixel whose centre is at distance `d` from the
//! polyline is approximated by `clamp(w/2 + ½ − d, 0, 1)`, the exact box-filter coverage of
//! an infinitely long edge crossing the pixel straight; each polyline's coverage is the maximum
//! over its segments (so joints are not blended twice) and is composited once with `over`.

use crate::flatten::distance_to_segment;
use crate::{CurveError, Result};
use glam::DVec2;

/// An RGB canvas in linear light, row 0 at the top, pixel centres at half-integers.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    width: usize,
    height: usize,
    pixels: Vec<[f32; 3]>,
}

/// The most pixels a [`Canvas`] may have (2²⁸, 3 GiB of linear RGB): a plot is far smaller,
/// and a larger request is a bug or hostile input, refused before allocating.
pub const MAX_CANVAS_PIXELS: usize = 1 << 28;

impl Canvas {
    /// A canvas filled with `background` (linear RGB). Errors with
    /// [`CurveError::TooLarge`] when `width·height` overflows or exceeds
    /// [`MAX_CANVAS_PIXELS`].
    pub fn new(width: usize, height: usize, background: [f32; 3]) -> Result<Self> {
        let too_large = CurveError::TooLarge {
            what: "canvas pixels",
            requested: width.saturating_mul(height),
            limit: MAX_CANVAS_PIXELS,
        };
        let count = width.checked_mul(height).ok_or(too_large.clone())?;
        if count > MAX_CANVAS_PIXELS {
            return Err(too_large);
        }
        Ok(Self {
            width,
            height,
            pixels: vec![background; count],
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The linear-light pixel at column `x`, row `y`; `None` outside the canvas.
    pub fn pixel(&self, x: usize, y: usize) -> Option<[f32; 3]> {
        (x < self.width && y < self.height).then(|| self.pixels[y * self.width + x])
    }

    /// Draws the polyline `points` (pixel coordinates) with the given linear colour and width
    /// in pixels, antialiased.
    pub fn draw_polyline(&mut self, points: &[DVec2], colour: [f32; 3], width: f64) {
        if points.is_empty() || self.width == 0 || self.height == 0 {
            return;
        }
        let r = 0.5 * width.max(0.0) + 0.5;
        let single = [points[0], points[0]];
        let segments: &[DVec2] = if points.len() == 1 { &single } else { points };
        // Pixel box of a segment's capsule, clipped to the canvas: [x0, x1) × [y0, y1).
        let clip = |a: DVec2, b: DVec2| {
            let lo = (a.min(b) - DVec2::splat(r + 1.0)).max(DVec2::ZERO);
            let hi = (a.max(b) + DVec2::splat(r + 1.0))
                .min(DVec2::new(self.width as f64, self.height as f64));
            (
                lo.x.floor() as usize,
                lo.y.floor() as usize,
                (hi.x.ceil().max(0.0) as usize).min(self.width),
                (hi.y.ceil().max(0.0) as usize).min(self.height),
            )
        };
        // The coverage buffer spans only the polyline's clipped bounding box.
        let finite = segments
            .windows(2)
            .filter(|s| s[0].is_finite() && s[1].is_finite());
        let (mut bx0, mut by0, mut bx1, mut by1) = (usize::MAX, usize::MAX, 0, 0);
        for seg in finite.clone() {
            let (x0, y0, x1, y1) = clip(seg[0], seg[1]);
            if x0 < x1 && y0 < y1 {
                (bx0, by0, bx1, by1) = (bx0.min(x0), by0.min(y0), bx1.max(x1), by1.max(y1));
            }
        }
        if bx0 >= bx1 || by0 >= by1 {
            return;
        }
        let bw = bx1 - bx0;
        let mut cov = vec![0.0f32; bw * (by1 - by0)];
        for seg in finite {
            let (a, b) = (seg[0], seg[1]);
            let (x0, y0, x1, y1) = clip(a, b);
            for y in y0..y1 {
                for x in x0..x1 {
                    let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                    let k = (r - distance_to_segment(c, a, b)).clamp(0.0, 1.0) as f32;
                    let i = (y - by0) * bw + (x - bx0);
                    cov[i] = cov[i].max(k);
                }
            }
        }
        for y in by0..by1 {
            for x in bx0..bx1 {
                let k = cov[(y - by0) * bw + (x - bx0)];
                if k > 0.0 {
                    let p = &mut self.pixels[y * self.width + x];
                    for ch in 0..3 {
                        p[ch] = p[ch] * (1.0 - k) + colour[ch] * k;
                    }
                }
            }
        }
    }

    /// Fills the axis-aligned rectangle `[x0, x1) × [y0, y1)` (pixels, clipped).
    pub fn fill_rect(&mut self, x0: usize, y0: usize, x1: usize, y1: usize, colour: [f32; 3]) {
        for y in y0.min(self.height)..y1.min(self.height) {
            for x in x0.min(self.width)..x1.min(self.width) {
                self.pixels[y * self.width + x] = colour;
            }
        }
    }

    /// The pixels as 8-bit sRGB, row-major RGB triples (what an image encoder wants).
    pub fn to_srgb8(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| p.map(|c| (srgb_encode(c) * 255.0 + 0.5) as u8))
            .collect()
    }
}

/// The sRGB transfer function (IEC 61966-2-1), linear [0, 1] → encoded [0, 1].
pub fn srgb_encode(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// A linear map from a data rectangle to pixel coordinates (y up in data, down in pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Data x range.
    pub x: (f64, f64),
    /// Data y range.
    pub y: (f64, f64),
    /// Pixel rectangle `(left, top, right, bottom)`.
    pub pixels: (f64, f64, f64, f64),
}

impl View {
    /// The pixel position of a data point.
    pub fn to_pixel(&self, p: DVec2) -> DVec2 {
        let (l, t, r, b) = self.pixels;
        DVec2::new(
            l + (p.x - self.x.0) / (self.x.1 - self.x.0) * (r - l),
            b - (p.y - self.y.0) / (self.y.1 - self.y.0) * (b - t),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coverage of column x: how much of white was painted over black.
    fn column_sum(c: &Canvas, x: usize) -> f32 {
        (0..c.height()).map(|y| c.pixel(x, y).unwrap()[0]).sum()
    }

    #[test]
    fn canvas_line_coverage_integrates_to_width() {
        // For widths ≥ 1 the coverage clamp(w/2 + ½ − d, 0, 1) is the exact overlap of a pixel
        // with a horizontal band of width w, so each column sums to w, at any sub-pixel offset
        // (f32 accumulation of ≤ 5 terms: 1e-5).
        for width in [1.0, 1.5, 2.0, 3.0] {
            for offset in [0.0, 0.25, 0.5, 0.8] {
                let mut c = Canvas::new(20, 20, [0.0; 3]).unwrap();
                let y = 10.0 + offset;
                c.draw_polyline(
                    &[DVec2::new(-5.0, y), DVec2::new(8.0, y), DVec2::new(30.0, y)],
                    [1.0; 3],
                    width,
                );
                for x in 2..18 {
                    let s = column_sum(&c, x);
                    assert!(
                        (s - width as f32).abs() < 1e-5,
                        "w {width} offset {offset} x {x}: {s}"
                    );
                }
            }
        }
    }

    #[test]
    fn canvas_encodes_srgb_and_clips() {
        let mut c = Canvas::new(4, 3, [0.0; 3]).unwrap();
        c.fill_rect(1, 1, 10, 10, [1.0, 0.214_041_14, 0.0]);
        let px = c.to_srgb8();
        assert_eq!(px.len(), 4 * 3 * 3);
        assert_eq!(&px[0..3], &[0, 0, 0]);
        // Linear 0.2140 is sRGB 0.5 → 128.
        let i = (4 + 1) * 3;
        assert_eq!(&px[i..i + 3], &[255, 128, 0]);
        // Off-canvas and non-finite segments are ignored, not panicked on.
        c.draw_polyline(
            &[DVec2::new(-100.0, -100.0), DVec2::new(-50.0, -50.0)],
            [1.0; 3],
            2.0,
        );
        c.draw_polyline(&[DVec2::NAN, DVec2::ONE], [1.0; 3], 2.0);
        assert_eq!(srgb_encode(0.0), 0.0);
        // 1.055·1 − 0.055 in f32: within 1 ulp of 1.
        assert!((srgb_encode(1.0) - 1.0).abs() <= f32::EPSILON);
    }

    #[test]
    fn canvas_sizes_are_checked_and_pixel_is_fallible() {
        // w·h overflowed (a wrapped product allocates a small buffer that pixel() then indexes
        // out of bounds) or allocated without limit.
        for (w, h) in [(usize::MAX, 2), (1 << 15, 1 << 14)] {
            assert!(matches!(
                Canvas::new(w, h, [0.0; 3]),
                Err(CurveError::TooLarge {
                    limit: MAX_CANVAS_PIXELS,
                    ..
                })
            ));
        }
        let c = Canvas::new(3, 2, [0.5; 3]).unwrap();
        assert_eq!(c.pixel(2, 1), Some([0.5; 3]));
        assert_eq!(c.pixel(3, 0), None);
        assert_eq!(c.pixel(0, 2), None);
        // Zero-sized canvases are valid and empty.
        assert_eq!(Canvas::new(0, 7, [0.0; 3]).unwrap().to_srgb8().len(), 0);
    }

    #[test]
    fn view_maps_corners() {
        let v = View {
            x: (-1.0, 1.0),
            y: (0.0, 2.0),
            pixels: (10.0, 20.0, 110.0, 220.0),
        };
        assert_eq!(v.to_pixel(DVec2::new(-1.0, 0.0)), DVec2::new(10.0, 220.0));
        assert_eq!(v.to_pixel(DVec2::new(1.0, 2.0)), DVec2::new(110.0, 20.0));
    }
}
