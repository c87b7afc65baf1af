//! Deterministic parallel tile rendering.
//!
//! The image is cut into square tiles rendered in parallel with rayon; each pixel's value is a
//! pure function of its coordinates (and of random numbers keyed by `(seed, pixel, sample,
//! dimension)`, see [`sample_1d`]), so the output has the same bits whatever the number of
//! threads or the order tiles finish in. Progress is reported through a callback with the
//! number of tiles done (the library never prints).

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;
use rayon::prelude::*;

use crate::error::RaytraceError;

/// A linear-RGB image, rows from the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major pixels, row 0 at the top.
    pub pixels: Vec<Vec3>,
}

impl Film {
    /// The pixel at column `i`, row `j`.
    pub fn get(&self, i: u32, j: u32) -> Vec3 {
        self.pixels[(j * self.width + i) as usize]
    }

    /// The mean over all pixels.
    pub fn mean(&self) -> Vec3 {
        let s: glam::DVec3 = self.pixels.iter().map(|p| p.as_dvec3()).sum();
        (s / self.pixels.len().max(1) as f64).as_vec3()
    }
}

/// Tile and progress settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TileSettings {
    /// Tile side in pixels.
    pub tile: u32,
}

impl Default for TileSettings {
    fn default() -> Self {
        Self { tile: 16 }
    }
}

/// Renders `width × height` pixels with `shade(i, j)` over tiles in parallel; `progress(done,
/// total)` is called after each tile (from worker threads, in completion order).
///
/// Non-finite values returned by `shade` are replaced by black and counted in the returned
/// count, so that one bad sample never poisons an image silently.
///
/// # Errors
/// [`RaytraceError::InvalidCamera`] for an empty film or a zero tile size.
pub fn render_tiles<S, P>(
    width: u32,
    height: u32,
    settings: TileSettings,
    shade: S,
    progress: P,
) -> Result<(Film, usize), RaytraceError>
where
    S: Fn(u32, u32) -> Vec3 + Sync,
    P: Fn(usize, usize) + Sync,
{
    if width == 0 || height == 0 || settings.tile == 0 {
        return Err(RaytraceError::InvalidCamera("empty film or zero tile"));
    }
    let ts = settings.tile;
    let (tx, ty) = (width.div_ceil(ts), height.div_ceil(ts));
    let total = (tx * ty) as usize;
    let done = AtomicUsize::new(0);
    let bad = AtomicUsize::new(0);
    let tiles: Vec<(u32, u32, Vec<Vec3>)> = (0..total)
        .into_par_iter()
        .map(|k| {
            let (x0, y0) = ((k as u32 % tx) * ts, (k as u32 / tx) * ts);
            let (x1, y1) = ((x0 + ts).min(width), (y0 + ts).min(height));
            let mut px = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
            for j in y0..y1 {
                for i in x0..x1 {
                    let v = shade(i, j);
                    if v.is_finite() {
                        px.push(v);
                    } else {
                        bad.fetch_add(1, Ordering::Relaxed);
                        px.push(Vec3::ZERO);
                    }
                }
            }
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            (x0, y0, px)
        })
        .collect();
    let mut pixels = vec![Vec3::ZERO; (width * height) as usize];
    for (x0, y0, px) in tiles {
        let w = (x0 + ts).min(width) - x0;
        for (k, v) in px.into_iter().enumerate() {
            let (i, j) = (x0 + k as u32 % w, y0 + k as u32 / w);
            pixels[(j * width + i) as usize] = v;
        }
    }
    Ok((
        Film {
            width,
            height,
            pixels,
        },
        bad.into_inner(),
    ))
}

/// A uniform number in `[0, 1)` keyed by `(seed, pixel, sample, dimension)`: a hash, not a
/// stream, so no state depends on which thread renders what.
pub fn sample_1d(seed: u64, pixel: (u32, u32), sample: u32, dim: u32) -> f32 {
    let key = seed
        ^ (u64::from(pixel.0) << 40 | u64::from(pixel.1) << 16).wrapping_mul(0x9e37_79b9_7f4a_7c15)
        ^ (u64::from(sample) << 32 | u64::from(dim)).wrapping_mul(0xd1b5_4a32_d192_ed03);
    let mut z = key.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
}

/// Two numbers of [`sample_1d`] for dimensions `dim`, `dim + 1`.
pub fn sample_2d(seed: u64, pixel: (u32, u32), sample: u32, dim: u32) -> glam::Vec2 {
    glam::Vec2::new(
        sample_1d(seed, pixel, sample, dim),
        sample_1d(seed, pixel, sample, dim + 1),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    fn shade(i: u32, j: u32) -> Vec3 {
        let mut v = Vec3::ZERO;
        for s in 0..4 {
            v += Vec3::new(
                sample_1d(1, (i, j), s, 0),
                sample_1d(1, (i, j), s, 1),
                (i ^ j) as f32,
            );
        }
        v
    }

    #[test]
    fn render_tiles_same_bits_for_any_thread_count() {
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let many = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        let a = one
            .install(|| render_tiles(37, 23, TileSettings { tile: 8 }, shade, |_, _| {}))
            .unwrap();
        let b = many
            .install(|| render_tiles(37, 23, TileSettings { tile: 5 }, shade, |_, _| {}))
            .unwrap();
        assert_eq!(a, b);
        assert_eq!(a.0.get(3, 7), shade(3, 7));
    }

    #[test]
    fn render_tiles_reports_progress_and_counts_nan() {
        let calls = Mutex::new(Vec::new());
        let (film, bad) = render_tiles(
            10,
            10,
            TileSettings { tile: 4 },
            |i, j| {
                if i == 2 && j == 3 {
                    Vec3::NAN
                } else {
                    Vec3::ONE
                }
            },
            |d, t| calls.lock().unwrap().push((d, t)),
        )
        .unwrap();
        let mut calls = calls.into_inner().unwrap();
        calls.sort();
        assert_eq!(calls, (1..=9).map(|d| (d, 9)).collect::<Vec<_>>());
        assert_eq!(
            (bad, film.get(2, 3), film.get(3, 2)),
            (1, Vec3::ZERO, Vec3::ONE)
        );
        assert!(render_tiles(0, 4, TileSettings::default(), |_, _| Vec3::ZERO, |_, _| {}).is_err());
    }

    #[test]
    fn sample_1d_is_uniform_enough() {
        // Mean of 1e5 keyed samples: standard error 1/√(12·1e5) ≈ 9.1e-4; bound 5σ.
        let mut s = 0.0f64;
        for k in 0..100_000u32 {
            s += f64::from(sample_1d(3, (k % 317, k / 317), k % 7, k % 5));
        }
        assert!((s / 1e5 - 0.5).abs() < 4.6e-3);
    }
}
