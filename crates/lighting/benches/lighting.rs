//! Lighting benches: samples per second of every warp and BSDF, and the area-light sampling
//! strategies (uniform area vs solid angle) as time *and* variance at equal sample counts.
//!
//! - `warps/*`: 4096 seeded `u` through each `sample_x`.
//! - `bsdf_sample/*`, `bsdf_eval_pdf/*`: 4096 samples (or eval + pdf pairs) of each BSDF at a
//!   fixed `wo` 40° from the normal.
//! - `area_light/*`: 4096 `sample_li` calls for a rectangle and a sphere light, both strategies.
//!   Before timing, the variance of the one-sample irradiance estimator at the shaded point
//!   (1e5 samples) is printed to stderr with the efficiency `1/(variance × time)`, which is
//!   what decides between the strategies at equal cost (pbrt, "Improving Efficiency").
//!
//! Run with `cargo bench -p infographe-lighting`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use infographe_lighting::sampling::*;
use infographe_lighting::{AreaLight, AreaSampling, Bsdf, Light, TransportMode};
use infographe_math::random::SplitMix64;
use std::hint::black_box;
use std::time::Instant;

const BATCH: usize = 4096;

/// A direction warp.
type Warp = fn(Vec2) -> Vec3;

fn inputs(seed: u64) -> Vec<(f32, Vec2)> {
    let mut rng = SplitMix64::new(seed);
    (0..BATCH)
        .map(|_| (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())))
        .collect()
}

fn warps(c: &mut Criterion) {
    let us = inputs(1);
    let mut g = c.benchmark_group("warps");
    g.throughput(Throughput::Elements(BATCH as u64));
    let cases: [(&str, Warp); 5] = [
        ("uniform_hemisphere", sample_uniform_hemisphere),
        ("cosine_hemisphere", sample_cosine_hemisphere),
        ("uniform_sphere", sample_uniform_sphere),
        ("uniform_cone_40deg", |u| sample_uniform_cone(u, 0.766)),
        ("cosine_power_lobe_n20", |u| {
            sample_cosine_power_lobe(u, 20.0)
        }),
    ];
    for (name, f) in cases {
        g.bench_function(name, |b| {
            b.iter(|| {
                us.iter()
                    .fold(Vec3::ZERO, |acc, &(_, u)| acc + f(black_box(u)))
            })
        });
    }
    g.bench_function("disk_concentric", |b| {
        b.iter(|| {
            us.iter().fold(Vec2::ZERO, |acc, &(_, u)| {
                acc + sample_uniform_disk_concentric(black_box(u))
            })
        })
    });
    g.bench_function("triangle", |b| {
        b.iter(|| {
            us.iter().fold(0.0, |acc, &(_, u)| {
                acc + sample_uniform_triangle(black_box(u))[0]
            })
        })
    });
    g.finish();
}

fn bsdfs() -> Vec<(&'static str, Bsdf)> {
    let ok = |r: Result<Bsdf, _>| {
        r.unwrap_or(Bsdf::Lambertian {
            reflectance: Vec3::ONE,
        })
    };
    vec![
        ("lambertian", ok(Bsdf::lambertian(Vec3::splat(0.8)))),
        (
            "phong_n20",
            ok(Bsdf::phong(Vec3::splat(0.3), Vec3::splat(0.5), 20.0)),
        ),
        ("mirror", ok(Bsdf::mirror(Vec3::ONE))),
        ("dielectric", ok(Bsdf::dielectric(1.5))),
        ("ggx_0.3", ok(Bsdf::conductor(0.3, 0.3, Vec3::ONE))),
    ]
}

fn bsdf_bench(c: &mut Criterion) {
    let us = inputs(2);
    let wo = Vec3::new(40f32.to_radians().sin(), 0.0, 40f32.to_radians().cos());
    let mut g = c.benchmark_group("bsdf_sample");
    g.throughput(Throughput::Elements(BATCH as u64));
    for (name, bsdf) in bsdfs() {
        g.bench_function(name, |b| {
            b.iter(|| {
                us.iter().fold(0.0f32, |acc, &(uc, u)| {
                    acc + bsdf
                        .sample(black_box(wo), uc, u, TransportMode::Radiance)
                        .map_or(0.0, |s| s.pdf)
                })
            })
        });
    }
    g.finish();
    let dirs: Vec<Vec3> = us
        .iter()
        .map(|&(_, u)| sample_cosine_hemisphere(u))
        .collect();
    let mut g = c.benchmark_group("bsdf_eval_pdf");
    g.throughput(Throughput::Elements(BATCH as u64));
    for (name, bsdf) in bsdfs() {
        g.bench_function(name, |b| {
            b.iter(|| {
                dirs.iter().fold(0.0f32, |acc, &wi| {
                    acc + bsdf.eval(black_box(wo), wi).x + bsdf.pdf(wo, wi)
                })
            })
        });
    }
    g.finish();
}

fn area_lights() -> Vec<(String, Light)> {
    let mut v = Vec::new();
    for s in [AreaSampling::Area, AreaSampling::SolidAngle] {
        if let Ok(l) = AreaLight::rectangle(
            Vec3::new(-1.0, -0.5, 0.5),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::ONE,
        ) {
            v.push((format!("rectangle_{s:?}"), l.with_sampling(s).into_light()));
        }
        if let Ok(l) = AreaLight::sphere(Vec3::new(0.5, 0.0, 1.5), 0.7, Vec3::ONE) {
            v.push((format!("sphere_{s:?}"), l.with_sampling(s).into_light()));
        }
    }
    v
}

/// Variance of the one-sample irradiance estimator at the origin (normal +z).
fn irradiance_variance(light: &Light, n: usize) -> (f64, f64) {
    let mut rng = SplitMix64::new(3);
    let (mut s1, mut s2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let v = light
            .sample_li(Vec3::ZERO, u)
            .map_or(0.0, |s| (s.weight(1.0).x * s.wi.z.max(0.0)) as f64);
        s1 += v;
        s2 += v * v;
    }
    let mean = s1 / n as f64;
    (mean, s2 / n as f64 - mean * mean)
}

fn area_light_bench(c: &mut Criterion) {
    let us = inputs(4);
    // Time vs variance, printed before the timed runs (stderr: benches may print).
    for (name, light) in area_lights() {
        let (mean, var) = irradiance_variance(&light, 100_000);
        let t0 = Instant::now();
        let mut acc = 0.0f32;
        for _ in 0..50 {
            for &(_, u) in &us {
                acc += light.sample_li(Vec3::ZERO, u).map_or(0.0, |s| s.pdf);
            }
        }
        let ns = t0.elapsed().as_secs_f64() * 1e9 / (50 * BATCH) as f64;
        black_box(acc);
        eprintln!(
            "area_light {name}: E = {mean:.5}, variance {var:.4e}, {ns:.1} ns/sample, \
             efficiency 1/(var·t) = {:.3e} per second",
            1.0 / (var * ns * 1e-9)
        );
    }
    let mut g = c.benchmark_group("area_light");
    g.throughput(Throughput::Elements(BATCH as u64));
    for (name, light) in area_lights() {
        g.bench_function(name, |b| {
            b.iter(|| {
                us.iter().fold(0.0f32, |acc, &(_, u)| {
                    acc + light
                        .sample_li(black_box(Vec3::ZERO), u)
                        .map_or(0.0, |s| s.pdf)
                })
            })
        });
    }
    g.finish();
}

criterion_group!(benches, warps, bsdf_bench, area_light_bench);
criterion_main!(benches);
