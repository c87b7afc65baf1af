//! Ray-tracing benches: BVH build, rays per second (closest hit and shadow rays) for camera
//! and random rays on the bunny and its 940k-triangle subdivision, single thread and all
//! cores, BVH against the SAH kd-tree, and the Cornell box integrators.
//!
//! - `raytrace/build/*`: BVH (obvhs PLOC + 8-wide collapse into 4-triangle leaves) and
//!   kd-tree build times.
//! - `raytrace/trace/<mesh>/<rays>/<query>`: 65 536 rays per iteration; criterion's
//!   throughput line is rays per second. Camera rays: a 256² pinhole view of the whole model;
//!   random rays: origins uniform in the bounding box, directions uniform on the sphere.
//!   `par` variants split the same rays over all cores with rayon.
//! - `raytrace/cornell/*`: a 64² Cornell box with each integrator.
//!
//! The Embree comparison (same mesh, same rays, same run, thread CPU time on both sides) is
//! `cargo run --release -p infographe-raytrace --example raybench`, which needs embreex;
//! `--example rayprofile` is the single-query driver for perf and callgrind. The traversal
//! picks AVX2 at run time (`bvh8::Isa::detect`), so these numbers need no `-C target-cpu`.
//! Run with `cargo bench --bench raytrace`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use infographe_raytrace::bvh::BuildQuality;
use infographe_raytrace::cornell::cornell_box;
use infographe_raytrace::integrators::Integrator;
use infographe_raytrace::kdtree::KdTree;
use infographe_raytrace::mesh::MeshGeometry;
use infographe_raytrace::ray::Ray;
use rayon::prelude::*;
use std::hint::black_box;

#[path = "../crates/raytrace/workload.rs"]
mod workload;
use workload::{bunny, camera_rays};

/// A uniform f32 in [0, 1) keyed by `k` (the project's keyed hash: the rays do not depend on
/// the order they are generated in).
fn unit(k: u64) -> f32 {
    infographe::math::random::hash_key_f32(&[k])
}

fn random_rays(lo: Vec3, hi: Vec3, n: usize) -> Vec<Ray> {
    (0..n as u64)
        .map(|k| {
            let o = lo + (hi - lo) * Vec3::new(unit(6 * k), unit(6 * k + 1), unit(6 * k + 2));
            // Uniform direction: z uniform in [-1, 1], azimuth uniform.
            let z = 2.0 * unit(6 * k + 3) - 1.0;
            let phi = std::f32::consts::TAU * unit(6 * k + 4);
            let s = (1.0 - z * z).max(0.0).sqrt();
            Ray::new(o, Vec3::new(s * phi.cos(), s * phi.sin(), z))
        })
        .collect()
}

fn bench_build(c: &mut Criterion) {
    let b = bunny();
    let mut big = b.clone();
    for _ in 0..4 {
        big = big.subdivide_midpoint();
    }
    let tris: Vec<[Vec3; 3]> = (0..b.indices.len()).map(|t| b.triangle(t)).collect();
    let mut g = c.benchmark_group("raytrace/build");
    g.sample_size(10);
    g.bench_function("bvh/bunny", |x| {
        x.iter(|| MeshGeometry::with_quality(black_box(b.clone()), BuildQuality::default()))
    });
    g.bench_function("kdtree/bunny", |x| {
        x.iter(|| KdTree::build(black_box(&tris)))
    });
    g.bench_function("bvh/bunny940k", |x| {
        x.iter(|| MeshGeometry::with_quality(black_box(big.clone()), BuildQuality::default()))
    });
    g.finish();
}

fn bench_trace(c: &mut Criterion) {
    let b = bunny();
    let mut big = b.clone();
    for _ in 0..4 {
        big = big.subdivide_midpoint();
    }
    let kd = {
        let tris: Vec<[Vec3; 3]> = (0..b.indices.len()).map(|t| b.triangle(t)).collect();
        KdTree::build(&tris)
    };
    let mut g = c.benchmark_group("raytrace/trace");
    g.sample_size(10);
    for (name, mesh) in [("bunny", b), ("bunny940k", big)] {
        let geom = MeshGeometry::new(mesh).expect("mesh");
        let (lo, hi) = geom.bounds().expect("non-empty");
        for (kind, rays) in [
            ("camera", camera_rays(lo, hi, 256)),
            ("random", random_rays(lo, hi, 65_536)),
        ] {
            g.throughput(Throughput::Elements(rays.len() as u64));
            g.bench_function(format!("{name}/{kind}/closest"), |x| {
                x.iter(|| {
                    rays.iter()
                        .filter(|r| geom.intersect_fast(r, f32::INFINITY).is_some())
                        .count()
                })
            });
            g.bench_function(format!("{name}/{kind}/occluded"), |x| {
                x.iter(|| {
                    rays.iter()
                        .filter(|r| geom.occluded(r, f32::INFINITY))
                        .count()
                })
            });
            g.bench_function(format!("{name}/{kind}/closest_par"), |x| {
                x.iter(|| {
                    rays.par_iter()
                        .filter(|r| geom.intersect_fast(r, f32::INFINITY).is_some())
                        .count()
                })
            });
            if name == "bunny" {
                g.bench_function(format!("{name}/{kind}/kdtree_closest"), |x| {
                    x.iter(|| {
                        rays.iter()
                            .filter(|r| kd.intersect(r, f32::INFINITY).is_some())
                            .count()
                    })
                });
            }
        }
    }
    g.finish();
}

fn bench_cornell(c: &mut Criterion) {
    let (world, cam) = cornell_box(64, 64).expect("cornell");
    let mut g = c.benchmark_group("raytrace/cornell");
    g.sample_size(10);
    g.throughput(Throughput::Elements(64 * 64));
    for (name, integ) in [
        ("ray_cast_phong", Integrator::RayCastPhong),
        ("whitted", Integrator::Whitted { max_depth: 5 }),
        (
            "direct_area_16",
            Integrator::DirectArea { light_samples: 16 },
        ),
    ] {
        g.bench_function(name, |x| {
            x.iter(|| world.render(&cam, integ, 1, 1, |_, _| {}))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_build, bench_trace, bench_cornell);
criterion_main!(benches);
