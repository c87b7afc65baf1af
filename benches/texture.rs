//! Texture benches: lookups per second for each filter (single thread) on the grazing-plane
//! study's footprints, the one-block mip-chain build of a 4096² RGBA image, and the time of
//! one study frame per filter (the time column of `cargo xtask texture-study`'s
//! time-vs-error table; the errors are computed there and asserted in the crate's tests).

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

criterion_group!(benches, lookups, mip_build, study_frames);
criterion_main!(benches);
