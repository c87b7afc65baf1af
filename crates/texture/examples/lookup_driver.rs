//! A driver for instruction counts and CPU time that the machine's load does not disturb:
//! `lookup_driver <variant> <rows>` runs the raster bench's screen-space lookups (a 1024²
//! mipmapped checkerboard, `s ∈ [0, 2]` across 1920 pixels) over `rows` rows, so that the
//! difference between two row counts is the cost of the lookups alone, e.g.
//! `valgrind --tool=callgrind` (instructions) or `perf stat -e task-clock` (CPU time).
//! Variants: `{nearest,bilinear,trilinear}` (`Texture2D::sample`), `…_general`
//! (`sample_general`), `…_quad` (`Texture2D::sample_quad`), `…_bound` / `…_boundquad`
//! (`BoundTexture`), `…lam1…` (λ = 1: one level), `none` (the loop alone).

use glam::{Vec2, Vec4};
use infographe_texture::Sampler;
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let variant = args.get(1).map(String::as_str).unwrap_or("trilinear_quad");
    let rows: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2);
    let tex = infographe_texture::procedural::checkerboard_texture(
        1024,
        32,
        Vec4::new(0.9, 0.9, 0.9, 1.0),
        Vec4::new(0.1, 0.2, 0.3, 1.0),
    )
    .expect("checkerboard");
    tex.build_mipmaps();
    let (w, h) = (1920u32, 1080u32);
    // `…lam1…` variants: a footprint of exactly two level-0 texels along x (λ = 1, one level).
    let (dx, dy) = if variant.contains("lam1") {
        (Vec2::new(2.0 / 1024.0, 0.0), Vec2::ZERO)
    } else {
        (
            Vec2::new(2.0 / w as f32, 0.0),
            Vec2::new(0.0, 1.0 / h as f32),
        )
    };
    let st = |x: u32, y: u32| {
        Vec2::new(
            (x as f32 + 0.5) / w as f32 * 2.0,
            (y as f32 + 0.5) / h as f32,
        )
    };
    let s = match variant.split('_').next() {
        Some("nearest") => Sampler::nearest(),
        Some("bilinear") => Sampler::bilinear(),
        _ => Sampler::trilinear(),
    };
    let mut acc = Vec4::ZERO;
    match variant {
        v if v.ends_with("_quad") => {
            for y in (0..rows).step_by(2) {
                for x in (0..w).step_by(2) {
                    let q = [st(x, y), st(x + 1, y), st(x, y + 1), st(x + 1, y + 1)];
                    for v in tex.sample_quad(&s, black_box(q), black_box(dx), black_box(dy)) {
                        acc += v;
                    }
                }
            }
        }
        v if v.ends_with("boundquad") => {
            let b = tex.bind(&s);
            for y in (0..rows).step_by(2) {
                for x in (0..w).step_by(2) {
                    let q = [st(x, y), st(x + 1, y), st(x, y + 1), st(x + 1, y + 1)];
                    for v in b.sample_quad(black_box(q), black_box(dx), black_box(dy)) {
                        acc += v;
                    }
                }
            }
        }
        v if v.ends_with("bound") => {
            let b = tex.bind(&s);
            for y in 0..rows {
                for x in 0..w {
                    acc += b.sample(black_box(st(x, y)), black_box(dx), black_box(dy));
                }
            }
        }
        v if v.ends_with("general") => {
            for y in 0..rows {
                for x in 0..w {
                    acc +=
                        tex.sample_general(&s, black_box(st(x, y)), black_box(dx), black_box(dy));
                }
            }
        }
        "none" => {
            for y in 0..rows {
                for x in 0..w {
                    acc += black_box(st(x, y)).extend(0.0).extend(0.0);
                }
            }
        }
        _ => {
            for y in 0..rows {
                for x in 0..w {
                    acc += tex.sample(&s, black_box(st(x, y)), black_box(dx), black_box(dy));
                }
            }
        }
    }
    black_box(acc);
}
