//! Procedural textures for tests and scenes: checkerboard, grid, value noise and Perlin
//! (gradient) noise. Each is a pure function of `(s, t)` (and a seed for the noises), usable
//! analytically or baked into a [`Texture2D`] at texel centres.
//!
//! The noises use an integer hash of the lattice point and the seed (no global state, no
//! entropy), so they are deterministic and tile with period `cells` when baked with
//! [`perlin_texture`]/[`value_noise_texture`].

use crate::error::TextureError;
use crate::io::ColorSpace;
use crate::texture::Texture2D;
use glam::{Vec2, Vec4};

/// Checkerboard with `checks × checks` squares over the unit square, `a` at the square
/// containing `(0, 0)`.
pub fn checkerboard(st: Vec2, checks: u32, a: Vec4, b: Vec4) -> Vec4 {
    let p = (st * checks as f32).floor();
    if (p.x as i64 + p.y as i64).rem_euclid(2) == 0 {
        a
    } else {
        b
    }
}

/// Grid lines: `line` colour within `half_width` (in cell units) of a cell border, else `fill`.
pub fn grid(st: Vec2, cells: u32, half_width: f32, line: Vec4, fill: Vec4) -> Vec4 {
    let p = st * cells as f32;
    let d = (p - p.round()).abs();
    if d.x < half_width || d.y < half_width {
        line
    } else {
        fill
    }
}

/// A 32-bit integer hash (Wellons' `lowbias32`), of a lattice point and a seed.
#[inline]
fn hash(i: i32, j: i32, seed: u32) -> u32 {
    let mut x = (i as u32).wrapping_mul(0x8da6_b343)
        ^ (j as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

#[inline]
fn fade(t: f32) -> f32 {
    // Perlin's quintic 6t⁵ − 15t⁴ + 10t³ (C² continuous).
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

#[inline]
fn wrap_cell(i: i32, period: Option<i32>) -> i32 {
    match period {
        Some(p) => i.rem_euclid(p),
        None => i,
    }
}

/// Value noise in [0, 1] at `p` (lattice units), smoothly interpolated random lattice values.
pub fn value_noise(p: Vec2, seed: u32, period: Option<u32>) -> f32 {
    let per = period.map(|v| v.max(1) as i32);
    let c = p.floor();
    let f = p - c;
    let (i, j) = (c.x as i32, c.y as i32);
    let v = |di: i32, dj: i32| {
        (hash(wrap_cell(i + di, per), wrap_cell(j + dj, per), seed) >> 8) as f32
            / (1u32 << 24) as f32
    };
    let (u, w) = (fade(f.x), fade(f.y));
    let a = v(0, 0) + (v(1, 0) - v(0, 0)) * u;
    let b = v(0, 1) + (v(1, 1) - v(0, 1)) * u;
    a + (b - a) * w
}

/// Perlin gradient noise at `p` (lattice units), in about [−0.7, 0.7], zero at lattice points.
pub fn perlin(p: Vec2, seed: u32, period: Option<u32>) -> f32 {
    let per = period.map(|v| v.max(1) as i32);
    let c = p.floor();
    let f = p - c;
    let (i, j) = (c.x as i32, c.y as i32);
    let g = |di: i32, dj: i32| {
        // One of 8 unit gradient directions (Perlin 2002 uses 12 in 3D; 8 in 2D).
        let h = hash(wrap_cell(i + di, per), wrap_cell(j + dj, per), seed) >> 29;
        let a = h as f32 * std::f32::consts::FRAC_PI_4;
        let d = Vec2::new(f.x - di as f32, f.y - dj as f32);
        a.cos() * d.x + a.sin() * d.y
    };
    let (u, w) = (fade(f.x), fade(f.y));
    let a = g(0, 0) + (g(1, 0) - g(0, 0)) * u;
    let b = g(0, 1) + (g(1, 1) - g(0, 1)) * u;
    a + (b - a) * w
}

/// A baked checkerboard texture (`size × size`, `checks` squares per side).
pub fn checkerboard_texture(
    size: usize,
    checks: u32,
    a: Vec4,
    b: Vec4,
) -> Result<Texture2D, TextureError> {
    Texture2D::from_fn(size, size, |st| checkerboard(st, checks, a, b))
}

/// A baked 8-bit checkerboard texture (`size × size`, `checks` squares per side, texel
/// values `a` and `b` stored as bytes in `encoding`; see [`Texture2D::from_rgba8`]): the same
/// squares as [`checkerboard_texture`].
pub fn checkerboard_texture_rgba8(
    size: usize,
    checks: u32,
    a: [u8; 4],
    b: [u8; 4],
    encoding: ColorSpace,
) -> Result<Texture2D, TextureError> {
    Texture2D::from_fn_rgba8(size, size, encoding, |st| {
        // The f32 checkerboard picks the square; 1 and 0 only select `a` or `b`.
        if checkerboard(st, checks, Vec4::ONE, Vec4::ZERO).x == 1.0 {
            a
        } else {
            b
        }
    })
}

/// A baked grid texture.
pub fn grid_texture(
    size: usize,
    cells: u32,
    half_width: f32,
    line: Vec4,
    fill: Vec4,
) -> Result<Texture2D, TextureError> {
    Texture2D::from_fn(size, size, |st| grid(st, cells, half_width, line, fill))
}

/// A baked, tileable one-channel value-noise texture with `cells` lattice cells per side.
pub fn value_noise_texture(size: usize, cells: u32, seed: u32) -> Result<Texture2D, TextureError> {
    Texture2D::from_fn_r(size, size, |st| {
        value_noise(st * cells as f32, seed, Some(cells))
    })
}

/// A baked, tileable one-channel Perlin-noise texture remapped to [0, 1] (`0.5 + n`).
pub fn perlin_texture(size: usize, cells: u32, seed: u32) -> Result<Texture2D, TextureError> {
    Texture2D::from_fn_r(size, size, |st| {
        0.5 + perlin(st * cells as f32, seed, Some(cells))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkerboard_alternates_and_has_half_mean() {
        let (a, b) = (Vec4::ONE, Vec4::ZERO);
        assert_eq!(checkerboard(Vec2::new(0.01, 0.01), 4, a, b), a);
        assert_eq!(checkerboard(Vec2::new(0.26, 0.01), 4, a, b), b);
        assert_eq!(checkerboard(Vec2::new(0.26, 0.26), 4, a, b), a);
        assert_eq!(checkerboard(Vec2::new(-0.01, 0.01), 4, a, b), b);
        let t = checkerboard_texture(64, 8, a, b).unwrap();
        assert_eq!(t.mean(), Vec4::splat(0.5));
    }

    #[test]
    fn checkerboard_rgba8_has_the_f32_squares() {
        let (a, b) = ([230u8, 230, 230, 255], [26u8, 51, 77, 255]);
        let t8 = checkerboard_texture_rgba8(64, 8, a, b, ColorSpace::Linear).unwrap();
        let f = checkerboard_texture(64, 8, Vec4::ONE, Vec4::ZERO).unwrap();
        for j in 0..64 {
            for i in 0..64 {
                let want = if f.fetch(0, i, j).unwrap().x == 1.0 {
                    a
                } else {
                    b
                };
                let got = t8.fetch(0, i, j).unwrap();
                assert_eq!(got, Vec4::from_array(want.map(crate::texel::unorm8_to_f32)));
            }
        }
    }

    #[test]
    fn grid_lines_at_cell_borders() {
        let (l, f) = (Vec4::ONE, Vec4::ZERO);
        assert_eq!(grid(Vec2::new(0.25, 0.1), 4, 0.05, l, f), l);
        assert_eq!(grid(Vec2::new(0.125, 0.125), 4, 0.05, l, f), f);
    }

    #[test]
    fn noise_deterministic_bounded_and_tileable() {
        let mut lo = f32::MAX;
        let mut hi = f32::MIN;
        for k in 0..2000 {
            let p = Vec2::new(k as f32 * 0.137, k as f32 * 0.071);
            let v = value_noise(p, 7, None);
            assert_eq!(v, value_noise(p, 7, None));
            assert!((0.0..=1.0).contains(&v));
            let n = perlin(p, 7, None);
            // 2D Perlin noise with unit gradients is bounded by √2/2 ≈ 0.7071.
            assert!(n.abs() <= 0.7072, "{n}");
            lo = lo.min(n);
            hi = hi.max(n);
            // Periodic variants tile with their period.
            let q = p + Vec2::new(5.0, 10.0);
            assert!((perlin(p, 3, Some(5)) - perlin(q, 3, Some(5))).abs() < 1e-4);
            assert!((value_noise(p, 3, Some(5)) - value_noise(q, 3, Some(5))).abs() < 1e-4);
        }
        // Not a constant: the noise spans a good part of its range.
        assert!(hi - lo > 0.5, "{lo} {hi}");
        assert_eq!(perlin(Vec2::new(3.0, 4.0), 1, None), 0.0);
        assert_ne!(
            value_noise(Vec2::new(0.5, 0.5), 1, None),
            value_noise(Vec2::new(0.5, 0.5), 2, None)
        );
    }
}
