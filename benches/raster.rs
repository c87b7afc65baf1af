//! Criterion benches of infographe-raster on the workloads, at 1920×1080, single
//! thread and two threads (this machine's core count):
//!
//! - `small_tris`: 1M triangles of ~10 px each, depth test (unorm24, LESS), flat colour
//!   (`ConstantColor`, the shader llvmpipe runs: `color = c` with a uniform `c`).
//! - `fill_depth`: screen-sized triangles (each half the screen), depth test, every fragment
//!   passing (drawn far to near), flat colour: fill rate.
//! - `fill_over`: the same with the course's "over" blending (α = 0.5), depth test without
//!   depth writes.
//! - `textured_trilinear`: a full-screen quad sampling a 1024² mipmapped checkerboard with
//!   trilinear filtering, derivatives from 2×2 quads.
//!
//! Each runs twice: into an RGBA8 unorm target (`ColorFormat::Rgba8Unorm`, what llvmpipe
//! writes: the names without suffix) and into the default linear f32 RGBA target (the
//! `_rgba32f` names). Throughput is per triangle (`small_tris`) or per pixel (the others).
//!
//! `textured_trilinear` shades fully covered 4×4 blocks through `FragmentShader::shade_block`
//! with `BoundTexture::sample_block`, on f32 texels holding llvmpipe's RGBA8 values;
//! `_rgba8_texels` stores the same texels as bytes, `_per_quad` and `_per_pixel` use
//! `sample_quad` and `sample`: all four give the same bits. `_fixed8` filters the RGBA8 texels
//! with llvmpipe's own 8-bit fixed-point weights (`FilterPrecision::Fixed8`, within 3 codes of
//! the exact filter).
//!
//! Side by side (`crates/raster/reference/side_by_side.sh`: llvmpipe 22.3.6 through OSMesa,
//! RGBA8 + 24-bit depth, then this bench; 2-core VM, quiet, 2026-12-15 02:51 UTC at `64b2cf3`;
//! criterion medians), 1 thread / 2 threads:
//!
//! | workload | llvmpipe | ours, RGBA8 | ratio | ours, f32 | ratio |
//! | --- | --- | --- | --- | --- | --- |
//! | small_tris (M tri/s) | 1.98 / 2.94 | 2.06 / 3.22 | 1.04 / 1.10 | 1.89 / 2.84 | 0.95 / 0.97 |
//! | fill_depth (Gpx/s) | 0.389 / 0.670 | 0.759 / 1.49 | 1.95 / 2.23 | 0.620 / 1.34 | 1.59 / 2.01 |
//! | fill_over (Gpx/s) | 0.992 / 1.93 | 1.03 / 2.02 | 1.04 / 1.05 | 0.902 / 1.43 | 0.91 / 0.74 |
//! | textured_trilinear (Mpx/s) | 86.3 / 184 | 59.8 / 117 | 0.69 / 0.63 | 53.1 / 93.9 | 0.62 / 0.51 |
//! | textured, fixed8 (Mpx/s) | | 63.3 / 132 | 0.73 / 0.72 | 54.6 / 88.3 | 0.63 / 0.48 |
//! | textured, RGBA8 texels (Mpx/s) | | 45.3 / 90.6 | 0.52 / 0.49 | 43.7 / 70.2 | 0.51 / 0.38 |
//! | textured, per quad (Mpx/s) | | 30.2 / 54.3 | 0.35 / 0.29 | 26.2 / 43.8 | 0.30 / 0.24 |
//! | textured, per pixel (Mpx/s) | | 16.5 / 32.4 | 0.19 / 0.18 | 15.5 / 28.9 | 0.18 / 0.16 |
//!
//! Two runs earlier that day (02:24 and 02:36, before the last over change) gave RGBA8 ratios
//! 1.03 / 1.13 and 1.09 / 1.09, 1.92 / 2.14 and 1.96 / 2.10, 0.81 / 0.80 and 0.76 / 0.67,
//! 0.70 / 0.58 and 0.60 / 0.54, 0.72 / 0.53 and 0.73 / 0.65 for the first five rows: the
//! machine's run-to-run spread is ±10–20%. Where the time goes (callgrind through
//! `crates/raster/reference/callgrind_draw.sh`, instructions per pixel inside `draw`): RGBA8
//! fill + depth 20.1, over 18.7, f32 fill 20.0, over 21.4, textured 224 of which ~140 in the
//! texture lookup; 10-px triangles 4579 instructions each.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec4;
use infographe_raster::*;
use infographe_texture::{FilterPrecision, Sampler};

const W: u32 = 1920;
const H: u32 = 1080;

#[path = "../crates/raster/workload.rs"]
mod workload;
use workload::{
    Lookup, Textured, checker_texture, depth_state, screen_triangles, small_triangles,
    textured_quad, textured_vs,
};

fn pools() -> Vec<(usize, rayon::ThreadPool)> {
    [1usize, 2]
        .iter()
        .map(|&n| {
            (
                n,
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .unwrap(),
            )
        })
        .collect()
}

/// The colour formats measured: RGBA8 (llvmpipe's, the name without suffix) and linear f32.
const FORMATS: [(ColorFormat, &str); 2] = [
    (ColorFormat::Rgba8Unorm, ""),
    (ColorFormat::Rgba32F, "_rgba32f"),
];

fn bench(c: &mut Criterion) {
    for (format, suffix) in FORMATS {
        bench_format(c, format, suffix);
    }
}

fn bench_format(c: &mut Criterion, format: ColorFormat, suffix: &str) {
    let vs = VertexFn::new(&[], |p: &Vec4, _: &mut [f32]| *p);
    // The flat shader: `ConstantColor` shades whole blocks with one colour, as a shader
    // compiler does with llvmpipe's `color = c` for a uniform `c`.
    let fs = ConstantColor(Vec4::new(0.2, 0.5, 0.8, 1.0));
    let mut target =
        RenderTarget::with_format(W, H, DepthFormat::Unorm24, SamplePattern::Single, format)
            .unwrap();

    let small = small_triangles(W, H);
    let small_idx: Vec<u32> = (0..small.len() as u32).collect();
    let mut g = c.benchmark_group(format!("small_tris{suffix}"));
    g.sample_size(10);
    g.throughput(Throughput::Elements(1_000_000));
    for (n, pool) in pools() {
        g.bench_function(format!("{n}_threads"), |b| {
            b.iter(|| {
                pool.install(|| {
                    target.clear_depth(1.0);
                    draw(
                        &mut target,
                        &PipelineState::default(),
                        &vs,
                        &fs,
                        &small,
                        &small_idx,
                    )
                    .unwrap()
                })
            })
        });
    }
    g.finish();

    // 100 screen-sized triangles per iteration (the per-pixel work of 1000, in a tenth of the
    // time); every fragment passes the depth test.
    let tris = screen_triangles(100);
    let idx: Vec<u32> = (0..tris.len() as u32).collect();
    let pixels = 100 * u64::from(W * H) / 2;
    for (name, blend) in [
        ("fill_depth", None),
        ("fill_over", Some(BlendState::over())),
    ] {
        let fs_a = ConstantColor(Vec4::new(0.2, 0.5, 0.8, 0.5));
        let st = depth_state(blend);
        let mut g = c.benchmark_group(format!("{name}{suffix}"));
        g.sample_size(10);
        g.throughput(Throughput::Elements(pixels));
        for (n, pool) in pools() {
            g.bench_function(format!("{n}_threads"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        target.clear_depth(1.0);
                        draw(&mut target, &st, &vs, &fs_a, &tris, &idx).unwrap()
                    })
                })
            });
        }
        g.finish();
    }

    // Textured full-screen quad, trilinear, the texture minified ~1.9× horizontally:
    // llvmpipe's RGBA8 texels held as f32 (the faster storage here: the lookup is bound by
    // instructions, not memory, and decoding bytes adds some) through the block lookup, then
    // the same texels in RGBA8 storage, and the per-quad and per-pixel lookups: all of these
    // give the same bits. `_fixed8` is the one approximation, see below.
    let (quad, quad_idx) = textured_quad();
    let tvs = textured_vs();
    // `_fixed8`: RGBA8 texels filtered with 8-bit fixed-point weights in 16-bit lanes
    // (`FilterPrecision::Fixed8`, llvmpipe's own arithmetic for unorm8 textures; within 3
    // codes of the exact filter, derived and tested in infographe-texture).
    let exact = Sampler::trilinear();
    let fixed8 = exact.with_precision(FilterPrecision::Fixed8);
    let (tex8, tex32) = (checker_texture(true), checker_texture(false));
    let cases = [
        ("", &tex32, Lookup::Block, &exact),
        ("_fixed8", &tex8, Lookup::Block, &fixed8),
        ("_rgba8_texels", &tex8, Lookup::Block, &exact),
        ("_per_quad", &tex32, Lookup::Quad, &exact),
        ("_per_pixel", &tex32, Lookup::Pixel, &exact),
    ];
    for (name, tex, lookup, sampler) in cases {
        let tfs = Textured {
            tex: tex.bind(sampler),
            lookup,
        };
        let mut g = c.benchmark_group(format!("textured_trilinear{name}{suffix}"));
        g.sample_size(10);
        g.throughput(Throughput::Elements(u64::from(W * H)));
        for (n, pool) in pools() {
            g.bench_function(format!("{n}_threads"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        let st = PipelineState {
                            depth: None,
                            ..PipelineState::default()
                        };
                        draw(&mut target, &st, &tvs, &tfs, &quad, &quad_idx).unwrap()
                    })
                })
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
