//! The rasterizer's benchmark workloads, shared by `benches/raster.rs` and the
//! `raster_profile` example (each includes this file with `#[path]`), so that the profile
//! measures exactly what the bench does. `reference/llvmpipe_bench.py` builds the same
//! geometry for llvmpipe (same counts and sizes, its own random numbers).
//!
//! Not part of the library.

use glam::Vec4;
use infographe_math::random::SplitMix64;

/// 1M right triangles with legs of 4.5 px (area ≈ 10 px) on a `w × h` screen, random
/// position, depth and rotation, as clip-space positions (w = 1).
pub fn small_triangles(w: u32, h: u32) -> Vec<Vec4> {
    let mut r = SplitMix64::new(1);
    let mut v = Vec::with_capacity(3_000_000);
    for _ in 0..1_000_000 {
        let (cx, cy) = (r.next_f32() * w as f32, r.next_f32() * h as f32);
        let z = 2.0 * r.next_f32() - 1.0;
        let a = r.next_f32() * std::f32::consts::TAU;
        let (s, c) = a.sin_cos();
        for (dx, dy) in [(0.0, 0.0), (4.5, 0.0), (0.0, 4.5)] {
            let (x, y) = (cx + c * dx - s * dy, cy + s * dx + c * dy);
            v.push(Vec4::new(
                2.0 * x / w as f32 - 1.0,
                1.0 - 2.0 * y / h as f32,
                z,
                1.0,
            ));
        }
    }
    v
}

/// `n` screen-sized triangles: quads covering the screen, from far (z = 0.9) to near.
pub fn screen_triangles(n: usize) -> Vec<Vec4> {
    let mut v = Vec::new();
    for k in 0..n / 2 {
        let z = 0.9 - 1.8 * k as f32 / (n / 2) as f32;
        let q = [
            (-1.0, -1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (-1.0, -1.0),
            (1.0, 1.0),
            (-1.0, 1.0),
        ];
        v.extend(q.iter().map(|(x, y)| Vec4::new(*x, *y, z, 1.0)));
    }
    v
}
