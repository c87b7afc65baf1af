//! Texture benches: lookups per second for each filter (single thread) on the grazing-plane
//! study's footprints, the one-block mip-chain build of a 4096² RGBA image, and the time of
//! one study frame per filter (the time column of `cargo xtask texture-study`'s
//! time-vs-error table; the errors are computed there and asserted in the crate's tests).
//! `texture_screen_lookup` is the raster bench's textured quad without the rasterizer: the
//! fast path against the general one (and the 2×2-quad lookup) in the same run, and the
//! trilinear pass in 4×4-block order through `sample_block` and `sample_quad`, for f32 and
//! RGBA8 storage.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use infographe_texture::mipmap::MipChain;
use infographe_texture::study::{self, GrazingPlane};
use std::hint::black_box;

fn lookups(c: &mut Criterion) {
    let tex = study::study_texture().expect("study texture");
    // The footprints of a 64×48 study frame: every kind of minification and anisotropy.
    let scene = GrazingPlane::new(64, 48);
    let inputs: Vec<_> = (0..48)
        .flat_map(|y| (0..64).map(move |x| (x, y)))
        .filter_map(|(x, y)| scene.st_and_derivatives(x as f64 + 0.5, y as f64 + 0.5))
        .collect();
    tex.build_mipmaps();
    let mut g = c.benchmark_group("texture_lookup");
    g.throughput(Throughput::Elements(inputs.len() as u64));
    for (name, sampler) in study::filters() {
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                let mut acc = glam::Vec4::ZERO;
                for &(st, dx, dy) in &inputs {
                    acc += tex.sample(&sampler, black_box(st), dx, dy);
                }
                acc
            })
        });
    }
    g.finish();
}

/// The raster bench's textured full-screen quad, without the rasterizer: a 1024² mipmapped
/// checkerboard (16 MiB level 0), `s ∈ [0, 2]` across 1920 pixels and `t ∈ [0, 1]` down 1080,
/// so λ ≈ 0.09 (levels 0 and 1), scanned row by row over a 1920×64 band (coherent, like the
/// rasterizer's tiles). Each filter runs through [`Texture2D::sample`] (the fast path), through
/// [`Texture2D::sample_general`] (the general path, the baseline), through a
/// [`infographe_texture::BoundTexture`] (the path chosen once) and through
/// [`infographe_texture::BoundTexture::sample_quad`] on 2×2 quads, all in the same run.
fn screen_lookups(c: &mut Criterion) {
    use glam::{Vec2, Vec4};
    use infographe_texture::{Sampler, Texture2D};
    let tex = infographe_texture::procedural::checkerboard_texture(
        1024,
        32,
        Vec4::new(0.9, 0.9, 0.9, 1.0),
        Vec4::new(0.1, 0.2, 0.3, 1.0),
    )
    .expect("checkerboard");
    tex.build_mipmaps();
    let (w, h, rows) = (1920u32, 1080u32, 64u32);
    let dx = Vec2::new(2.0 / w as f32, 0.0);
    let dy = Vec2::new(0.0, 1.0 / h as f32);
    let st = |x: u32, y: u32| {
        Vec2::new(
            (x as f32 + 0.5) / w as f32 * 2.0,
            (y as f32 + 0.5) / h as f32,
        )
    };
    let points: Vec<Vec2> = (0..rows)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| st(x, y))
        .collect();
    let quads: Vec<[Vec2; 4]> = (0..rows / 2)
        .flat_map(|qy| (0..w / 2).map(move |qx| (2 * qx, 2 * qy)))
        .map(|(x, y)| [st(x, y), st(x + 1, y), st(x, y + 1), st(x + 1, y + 1)])
        .collect();
    let mut g = c.benchmark_group("texture_screen_lookup");
    g.throughput(Throughput::Elements(points.len() as u64));
    let filters = [
        ("nearest", Sampler::nearest()),
        ("bilinear", Sampler::bilinear()),
        ("trilinear", Sampler::trilinear()),
    ];
    type Lookup = fn(&Texture2D, &Sampler, Vec2, Vec2, Vec2) -> Vec4;
    let paths: [(&str, Lookup); 2] = [
        ("fast", |t, s, p, dx, dy| t.sample(s, p, dx, dy)),
        ("general", |t, s, p, dx, dy| t.sample_general(s, p, dx, dy)),
    ];
    for (name, sampler) in filters {
        for (path, f) in paths {
            g.bench_function(BenchmarkId::new(name, path), |b| {
                b.iter(|| {
                    let mut acc = Vec4::ZERO;
                    for &p in &points {
                        acc += f(&tex, &sampler, black_box(p), black_box(dx), black_box(dy));
                    }
                    acc
                })
            });
        }
    }
    // The same checkerboard stored as RGBA8 (the bench colours' nearest codes, as GL stores
    // them), and the pass in the rasterizer's 4×4-block order for the block lookup.
    let code = |v: Vec4| v.to_array().map(infographe_texture::texel::quantise_unorm8);
    let tex8 = infographe_texture::procedural::checkerboard_texture_rgba8(
        1024,
        32,
        code(Vec4::new(0.9, 0.9, 0.9, 1.0)),
        code(Vec4::new(0.1, 0.2, 0.3, 1.0)),
        infographe_texture::ColorSpace::Linear,
    )
    .expect("checkerboard");
    tex8.build_mipmaps();
    type Block = ([f32; 16], [f32; 16], [Vec2; 4], [Vec2; 4]);
    let blocks: Vec<Block> = (0..rows / 4)
        .flat_map(|by| (0..w / 4).map(move |bx| (4 * bx, 4 * by)))
        .map(|(x, y)| {
            let p: [Vec2; 16] = std::array::from_fn(|k| st(x + k as u32 % 4, y + k as u32 / 4));
            let d = |q: usize, o: usize| {
                let first = [0, 2, 8, 10][q];
                p[first + o] - p[first]
            };
            (
                p.map(|v| v.x),
                p.map(|v| v.y),
                std::array::from_fn(|q| d(q, 1)),
                std::array::from_fn(|q| d(q, 4)),
            )
        })
        .collect();
    let sampler = Sampler::trilinear();
    for (storage, t) in [("f32", &tex), ("rgba8", &tex8)] {
        let bound = t.bind(&sampler);
        g.bench_function(
            BenchmarkId::new(format!("trilinear_{storage}"), "block"),
            |b| {
                b.iter(|| {
                    let mut acc = 0.0f32;
                    for (s, t, dx, dy) in &blocks {
                        let c = bound.sample_block(black_box(s), t, dx, dy, u16::MAX);
                        acc += c[0][5] + c[3][10];
                    }
                    acc
                })
            },
        );
        g.bench_function(
            BenchmarkId::new(format!("trilinear_{storage}"), "quads_of_blocks"),
            |b| {
                b.iter(|| {
                    let mut acc = 0.0f32;
                    for (s, t, dx, dy) in &blocks {
                        for (q, first) in [0usize, 2, 8, 10].into_iter().enumerate() {
                            let p = [first, first + 1, first + 4, first + 5]
                                .map(|k| Vec2::new(s[k], t[k]));
                            acc += bound.sample_quad(black_box(p), dx[q], dy[q])[1].x;
                        }
                    }
                    acc
                })
            },
        );
    }
    for (name, sampler) in filters {
        let bound = tex.bind(&sampler);
        g.bench_function(BenchmarkId::new(name, "bound"), |b| {
            b.iter(|| {
                let mut acc = Vec4::ZERO;
                for &p in &points {
                    acc += bound.sample(black_box(p), black_box(dx), black_box(dy));
                }
                acc
            })
        });
        g.bench_function(BenchmarkId::new(name, "bound_quad"), |b| {
            b.iter(|| {
                let mut acc = Vec4::ZERO;
                for &q in &quads {
                    for v in bound.sample_quad(black_box(q), black_box(dx), black_box(dy)) {
                        acc += v;
                    }
                }
                acc
            })
        });
    }
    g.finish();
}

fn mip_build(c: &mut Criterion) {
    let n = 4096;
    let base: Vec<glam::Vec4> = (0..n * n)
        .map(|k| glam::Vec4::splat((k % 251) as f32 / 250.0))
        .collect();
    let mut g = c.benchmark_group("texture_mip_build");
    g.sample_size(10);
    g.throughput(Throughput::Elements((n * n) as u64));
    g.bench_function("rgba_4096", |b| {
        b.iter(|| MipChain::build(black_box(&base), n, n))
    });
    g.finish();
}

fn study_frames(c: &mut Criterion) {
    let tex = study::study_texture().expect("study texture");
    tex.build_mipmaps();
    let fp = study::footprints(&GrazingPlane::new(160, 120));
    let mut g = c.benchmark_group("texture_study_frame");
    g.sample_size(10);
    for (name, sampler) in study::filters() {
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| study::render_footprints(&fp, &tex, &sampler))
        });
    }
    g.finish();
}

criterion_group!(benches, lookups, screen_lookups, mip_build, study_frames);
criterion_main!(benches);
