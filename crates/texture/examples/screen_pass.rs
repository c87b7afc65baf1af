//! The raster bench's textured full-screen pass, texture lookups only: a 1024² mipmapped
//! checkerboard (32 squares, the bench's two colours), `s ∈ [0, 2]` across 1920 pixels and
//! `t ∈ [0, 1]` down 1080, trilinear, visited as the rasterizer does: 4×4 blocks row-major,
//! inside each block the 2×2 quads {0,1,4,5}, {2,3,6,7}, {8,9,12,13}, {10,11,14,15}, one
//! derivative pair per quad from the quad's own differences (coarse derivatives).
//!
//! `screen_pass` runs every variant (f32 / RGBA8 storage × per-quad
//! [`BoundTexture::sample_quad`] / per-block [`BoundTexture::sample_block`]) interleaved,
//! 5 passes per run, 7 runs each, and prints the best CPU and wall time per pixel of each (the thread's
//! scheduler run time, `/proc/thread-self/schedstat`, so waiting for the other core's
//! load does not count); it also checks that the block and quad results are the same bits.
//! `screen_pass <variant> <passes>` runs one variant only (for `valgrind --tool=callgrind`):
//! `f32_quad`, `u8_quad`, `srgb8_quad`, `u8fixed_quad`, `f32_block`, `u8_block`, `srgb8_block`,
//! `u8fixed_block`, `u8fixed_codes` ([`BoundTexture::sample_block_rgba8`]), `none` (`u8fixed`:
//! RGBA8 with [`FilterPrecision::Fixed8`]). `SCREEN_PASS_ONLY=a,b` times only variants `a`
//! and `b` (interleaved, as the full table), for A/B runs of two builds.
#![allow(clippy::print_stdout)]

use glam::{Vec2, Vec4};
use infographe_texture::{BoundTexture, ColorSpace, FilterPrecision, Sampler, Texture2D};
use std::hint::black_box;

const W: u32 = 1920;
const H: u32 = 1080;

/// Texture coordinate of pixel centre `(x, y)`.
fn st(x: u32, y: u32) -> Vec2 {
    Vec2::new(
        (x as f32 + 0.5) / W as f32 * 2.0,
        (y as f32 + 0.5) / H as f32,
    )
}

/// The block at `(bx, by)` as SoA coordinates and per-quad derivatives.
fn block(bx: u32, by: u32) -> ([f32; 16], [f32; 16], [Vec2; 4], [Vec2; 4]) {
    let mut s = [0.0; 16];
    let mut t = [0.0; 16];
    for k in 0..16 {
        let p = st(bx + (k % 4) as u32, by + (k / 4) as u32);
        s[k] = p.x;
        t[k] = p.y;
    }
    let mut dx = [Vec2::ZERO; 4];
    let mut dy = [Vec2::ZERO; 4];
    for (q, first) in [0usize, 2, 8, 10].into_iter().enumerate() {
        let p0 = Vec2::new(s[first], t[first]);
        dx[q] = Vec2::new(s[first + 1], t[first + 1]) - p0;
        dy[q] = Vec2::new(s[first + 4], t[first + 4]) - p0;
    }
    (s, t, dx, dy)
}

/// One pass through the per-quad API; returns a checksum of every colour.
fn pass_quad(b: &BoundTexture<'_>) -> Vec4 {
    let mut acc = Vec4::ZERO;
    for by in (0..H).step_by(4) {
        for bx in (0..W).step_by(4) {
            let (s, t, dx, dy) = block(bx, by);
            for (q, first) in [0usize, 2, 8, 10].into_iter().enumerate() {
                let p = [first, first + 1, first + 4, first + 5].map(|k| Vec2::new(s[k], t[k]));
                for v in b.sample_quad(black_box(p), dx[q], dy[q]) {
                    acc += v;
                }
            }
        }
    }
    acc
}

/// One pass through the per-block API.
fn pass_block(b: &BoundTexture<'_>) -> Vec4 {
    let mut acc = Vec4::ZERO;
    for by in (0..H).step_by(4) {
        for bx in (0..W).step_by(4) {
            let (s, t, dx, dy) = block(bx, by);
            let c = b.sample_block(black_box(&s), &t, &dx, &dy, u16::MAX);
            // Summed in the quad pass's order, so that equal colours give equal sums.
            for first in [0usize, 2, 8, 10] {
                for k in [first, first + 1, first + 4, first + 5] {
                    acc += Vec4::new(c[0][k], c[1][k], c[2][k], c[3][k]);
                }
            }
        }
    }
    acc
}

/// One pass through [`BoundTexture::sample_block_rgba8`] (the codes a rasterizer's RGBA8
/// target stores; `Fixed8` only), summed as codes.
fn pass_codes(b: &BoundTexture<'_>) -> Vec4 {
    let mut acc = 0u64;
    for by in (0..H).step_by(4) {
        for bx in (0..W).step_by(4) {
            let (s, t, dx, dy) = block(bx, by);
            let c = b.sample_block_rgba8(black_box(&s), &t, &dx, &dy, u16::MAX);
            acc += c.map_or(0, |c| c.iter().map(|&w| u64::from(w)).sum());
        }
    }
    Vec4::splat(acc as f32)
}

/// The loop and coordinate generation alone.
fn pass_none() -> Vec4 {
    let mut acc = Vec4::ZERO;
    for by in (0..H).step_by(4) {
        for bx in (0..W).step_by(4) {
            let (s, t, dx, _) = black_box(block(bx, by));
            acc += Vec4::new(s[3], t[7], dx[1].x, 0.0);
        }
    }
    acc
}

/// This thread's CPU time in nanoseconds (first field of `schedstat`; the kernel brings it up
/// to date at scheduler ticks, so it is read around runs of several passes).
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Passes per timed run (≈ 0.2 s each: the tick granularity of [`cpu_ns`] is ≤ 4 ms).
const PASSES: u32 = 5;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let light = Vec4::new(0.9, 0.9, 0.9, 1.0);
    let dark = Vec4::new(0.1, 0.2, 0.3, 1.0);
    let f32_tex = infographe_texture::procedural::checkerboard_texture(1024, 32, light, dark)
        .expect("checkerboard");
    // The same colours as RGBA8 codes (GL would store round(255·v)).
    let code = |v: Vec4| v.to_array().map(infographe_texture::texel::quantise_unorm8);
    let u8_tex = infographe_texture::procedural::checkerboard_texture_rgba8(
        1024,
        32,
        code(light),
        code(dark),
        ColorSpace::Linear,
    )
    .expect("checkerboard");
    let srgb_tex = infographe_texture::procedural::checkerboard_texture_rgba8(
        1024,
        32,
        code(light),
        code(dark),
        ColorSpace::Srgb,
    )
    .expect("checkerboard");
    let s = Sampler::trilinear();
    let fixed = s.with_precision(FilterPrecision::Fixed8);
    let textures: [(&str, &Texture2D); 4] = [
        ("f32", &f32_tex),
        ("u8", &u8_tex),
        ("srgb8", &srgb_tex),
        ("u8fixed", &u8_tex),
    ];
    for (_, t) in textures {
        t.build_mipmaps();
    }
    let run = |name: &str| -> Vec4 {
        if name == "none" {
            return pass_none();
        }
        let (storage, api) = name.split_once('_').unwrap_or((name, "quad"));
        let tex = textures
            .iter()
            .find(|(n, _)| *n == storage)
            .map(|(_, t)| *t)
            .unwrap_or(&f32_tex);
        // `u8fixed`: the RGBA8 texture with `FilterPrecision::Fixed8`.
        let sampler = if storage == "u8fixed" { fixed } else { s };
        let b = tex.bind(&sampler);
        if api == "block" {
            pass_block(&b)
        } else if api == "codes" {
            pass_codes(&b)
        } else {
            pass_quad(&b)
        }
    };
    if let Some(variant) = args.get(1) {
        let passes: u32 = args.get(2).and_then(|p| p.parse().ok()).unwrap_or(1);
        for _ in 0..passes {
            black_box(run(variant));
        }
        return;
    }
    let variants = [
        "none",
        "f32_quad",
        "f32_block",
        "u8_quad",
        "u8_block",
        "srgb8_quad",
        "srgb8_block",
        "u8fixed_quad",
        "u8fixed_block",
        "u8fixed_codes",
    ];
    for (storage, _) in textures {
        let q = run(&format!("{storage}_quad"));
        let b = run(&format!("{storage}_block"));
        assert_eq!(q.to_array(), b.to_array(), "{storage}: block ≠ quad");
    }
    let only = std::env::var("SCREEN_PASS_ONLY").ok();
    let timed = |v: &str| only.as_ref().is_none_or(|o| o.split(',').any(|x| x == v));
    let mut best = [(u64::MAX, u64::MAX); 10];
    for _ in 0..7 {
        for (k, v) in variants.iter().enumerate() {
            if !timed(v) {
                continue;
            }
            let (c0, t0) = (cpu_ns(), std::time::Instant::now());
            for _ in 0..PASSES {
                black_box(run(v));
            }
            let wall = t0.elapsed().as_nanos() as u64;
            best[k] = (best[k].0.min(cpu_ns() - c0), best[k].1.min(wall));
        }
    }
    let px = (W * H * PASSES) as f64;
    println!("| variant | ns/pixel, CPU time | ns/pixel, wall | Mpx/s (CPU) |");
    println!("|---|---|---|---|");
    for (k, v) in variants.iter().enumerate() {
        if !timed(v) {
            continue;
        }
        let (cpu, wall) = (best[k].0 as f64 / px, best[k].1 as f64 / px);
        println!("| {v} | {cpu:.2} | {wall:.2} | {:.1} |", 1e3 / cpu);
    }
    println!("(the lookups alone: subtract `none`, the loop and coordinates)");
}
