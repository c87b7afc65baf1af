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
//! RGBA8 + 24-bit depth, then this bench; 2-core VM, quiet, 2026-12-15 08:12 UTC at
//! `32123f5`; criterion medians), 1 thread / 2 threads; the last column is the RGBA8 ratio of
//! the run after (08:20), in which the VM ran slow for both sides:
//!
//! | workload | llvmpipe | ours, RGBA8 | ratio | ours, f32 | ratio | RGBA8 ratio, 08:20 |
//! | --- | --- | --- | --- | --- | --- | --- |
//! | small_tris (M tri/s) | 1.84 / 2.67 | 2.57 / 3.81 | 1.40 / 1.43 | 1.97 / 3.79 | 1.07 / 1.42 | 1.17 / 1.39 |
//! | fill_depth (Gpx/s) | 0.382 / 0.674 | 0.815 / 1.38 | 2.13 / 2.05 | 0.769 / 1.41 | 2.01 / 2.09 | 2.46 / 2.26 |
//! | fill_over (Gpx/s) | 0.973 / 1.92 | 1.29 / 2.18 | 1.32 / 1.14 | 1.15 / 1.70 | 1.18 / 0.89 | 1.27 / 1.16 |
//! | textured, fixed8 (Mpx/s) | 84.3 / 165 | 87.0 / 172 | 1.03 / 1.04 | 54.1 / 83.5 | 0.64 / 0.51 | 1.17 / 0.93 |
//! | textured_trilinear (Mpx/s) | | 54.9 / 114 | 0.65 / 0.69 | 44.4 / 71.7 | 0.53 / 0.43 | 0.59 / 0.58 |
//! | textured, RGBA8 texels (Mpx/s) | | 46.0 / 91.2 | 0.55 / 0.55 | 31.9 / 65.4 | 0.38 / 0.40 | 0.60 / 0.48 |
//! | textured, per quad (Mpx/s) | | 29.8 / 57.7 | 0.35 / 0.35 | 25.1 / 38.2 | 0.30 / 0.23 | 0.27 / 0.34 |
//! | textured, per pixel (Mpx/s) | | 16.6 / 32.3 | 0.20 / 0.20 | 13.5 / 26.9 | 0.16 / 0.16 | 0.21 / 0.19 |
//!
//! (llvmpipe at 08:20: 1.62 / 2.26 M tri/s, 0.312 / 0.620 and 0.969 / 1.83 Gpx/s, 73.9 / 140
//! Mpx/s; the machine's run-to-run spread is ±10–20%.) Where the time goes (callgrind through
//! `crates/raster/reference/callgrind_draw.sh`, instructions per pixel inside `draw`): RGBA8
//! fill + depth 15.76, over 12.84, f32 fill 18.16, over 14.35; the fixed8 textured quad 109 of
//! which 57 in the texture lookup; 10-px triangles 2784 instructions each. `ConstantColor`
//! declares its colour (`FragmentShader::constant_color`), so the flat workloads store it
//! without a shader call, as llvmpipe's JIT folds its uniform.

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
