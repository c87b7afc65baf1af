//! Rays per second of the BVH against Embree on the same mesh and rays, in the same run.
//!
//! `cargo run --release -p infographe-raytrace --example raybench [-- --quick]` builds the
//! bunny and its 4× midpoint subdivision (940k triangles), traces camera rays (a 1024²
//! pinhole view of the whole model) and random rays (origins uniform in the bounding box,
//! directions uniform on the sphere), closest hit and occlusion, single-threaded, writes the
//! mesh and rays to `target/raybench/`, runs `reference/embree_bench.py` on them (needs
//! `pip install embreex`), and prints both throughputs, their ratio and the share of rays on
//! which both report the same triangle. `--no-embree` skips the peer (for profiling ours),
//! `--quantised` traces the tree with quantised child boxes (`NodeFormat::Quantised`),
//! `--bunny` runs the bunny only at the full ray counts.

// A measurement tool: its output is the table.
#![allow(clippy::print_stdout)]

use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::Vec3;
use infographe_raytrace::bvh::BuildQuality;
use infographe_raytrace::bvh8::NodeFormat;
use infographe_raytrace::kdtree::KdTree;
use infographe_raytrace::mesh::{MeshGeometry, TriangleMesh};
use infographe_raytrace::ray::Ray;

#[path = "../workload.rs"]
mod workload;
use workload::{camera_rays, random_rays};

fn write_u32s(path: &Path, header: &[u32], floats: &[f32], ints: &[u32]) {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).expect("create"));
    for v in header.iter().chain(ints.iter().take(0)) {
        f.write_all(&v.to_le_bytes()).expect("write");
    }
    for v in floats {
        f.write_all(&v.to_le_bytes()).expect("write");
    }
    for v in ints {
        f.write_all(&v.to_le_bytes()).expect("write");
    }
}

/// This thread's CPU time in seconds (`/proc/thread-self/schedstat`, Linux), or `None`
/// elsewhere. The machine is shared, so wall time counts other processes' slices; both sides
/// (here and `embree_bench.py`, `time.thread_time`) time their thread's CPU instead.
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

fn best_of<T>(k: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..k {
        let (c, t) = (thread_cpu_s(), Instant::now());
        out = Some(f());
        let wall = t.elapsed().as_secs_f64();
        let cpu = match (c, thread_cpu_s()) {
            (Some(a), Some(b)) => b - a,
            _ => wall,
        };
        best = best.min(cpu);
    }
    (best, out.expect("k > 0"))
}

/// Wall-clock best of `k` (for the all-cores table, where this thread's CPU time would
/// leave out the worker threads).
fn best_of_wall<T>(k: usize, mut f: impl FnMut() -> T) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..k {
        let t = Instant::now();
        std::hint::black_box(f());
        best = best.min(t.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    // `--no-embree`: ours only (for profiling: `perf record` then sees no Python).
    let no_embree = std::env::args().any(|a| a == "--no-embree");
    // `--quantised`: the 8-wide tree with quantised child boxes (default exact, as
    // `MeshGeometry::new`).
    let format = if std::env::args().any(|a| a == "--quantised") {
        NodeFormat::Quantised
    } else {
        NodeFormat::Exact
    };
    // `--medium` / `--slow`: obvhs build quality (default fast, as `MeshGeometry::new`).
    let quality = if std::env::args().any(|a| a == "--slow") {
        BuildQuality::Slow
    } else if std::env::args().any(|a| a == "--medium") {
        BuildQuality::Medium
    } else {
        BuildQuality::default()
    };
    let dir = PathBuf::from("target/raybench");
    std::fs::create_dir_all(&dir).expect("mkdir");
    let bunny = workload::bunny();
    let mut big = bunny.clone();
    for _ in 0..4 {
        big = big.subdivide_midpoint();
    }
    // `--bunny`: the bunny only, at the full ray counts (the 940k mesh's build and rays
    // take most of a full run).
    let bunny_only = std::env::args().any(|a| a == "--bunny");
    let meshes: Vec<(&str, TriangleMesh)> = if quick || bunny_only {
        vec![("bunny", bunny)]
    } else {
        vec![("bunny", bunny), ("bunny940k", big)]
    };
    let n_side = if quick { 512 } else { 1024 };
    println!(
        "| mesh | rays | n | ours closest Mrays/s | Embree | ratio | ours occluded | Embree | ratio | same prim | build ms ours / Embree |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let mut per_ray = Vec::new();
    for (name, mesh) in meshes {
        let t = Instant::now();
        let g = MeshGeometry::with_format(mesh.clone(), quality, format).expect("mesh");
        let build_ms = t.elapsed().as_secs_f64() * 1e3;
        let floats: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
        let ints: Vec<u32> = mesh.indices.iter().flatten().copied().collect();
        write_u32s(
            &dir.join(format!("mesh_{name}.bin")),
            &[mesh.positions.len() as u32, mesh.indices.len() as u32],
            &floats,
            &ints,
        );
        let (lo, hi) = g.bounds().expect("non-empty");
        for (kind, rays) in [
            ("camera", camera_rays(lo, hi, n_side)),
            ("random", random_rays(lo, hi, (n_side * n_side) as usize)),
        ] {
            let set = format!("{name}__{kind}");
            let floats: Vec<f32> = rays
                .iter()
                .flat_map(|r| r.origin.to_array())
                .chain(rays.iter().flat_map(|r| r.direction.to_array()))
                .collect();
            write_u32s(
                &dir.join(format!("rays_{set}.bin")),
                &[rays.len() as u32],
                &floats,
                &[],
            );
            let n = rays.len() as f64;
            // The slice API (`intersect_many`), as embreex's `run` hands Embree the whole
            // array; the per-ray API is timed too (the second table).
            let mut hits = Vec::new();
            let (tc, prims) = best_of(5, || {
                g.intersect_many(&rays, f32::INFINITY, &mut hits);
                hits.iter()
                    .map(|h| h.map_or(-1, |h| h.triangle as i32))
                    .collect::<Vec<i32>>()
            });
            let mut occ = Vec::new();
            let (to, _) = best_of(5, || {
                g.occluded_many(&rays, f32::INFINITY, &mut occ);
                occ.iter().filter(|&&o| o).count()
            });
            let (tc1, prims1) = best_of(5, || {
                rays.iter()
                    .map(|r| {
                        g.intersect_fast(r, f32::INFINITY)
                            .map_or(-1, |h| h.triangle as i32)
                    })
                    .collect::<Vec<i32>>()
            });
            let (to1, _) = best_of(5, || {
                rays.iter().filter(|r| g.occluded(r, f32::INFINITY)).count()
            });
            assert_eq!(prims, prims1, "slice and per-ray APIs disagree");
            per_ray.push(format!(
                "| {name} | {kind} | {:.2} | {:.2} |",
                n / tc1 / 1e6,
                n / to1 / 1e6
            ));
            let out = if no_embree {
                Err(std::io::Error::other("--no-embree"))
            } else {
                std::process::Command::new("python3")
                    .arg("crates/raytrace/reference/embree_bench.py")
                    .arg(&dir)
                    .arg(&set)
                    .output()
            };
            let (ec, eo, eb, agree) = match out {
                Ok(o) if o.status.success() => {
                    let s = String::from_utf8_lossy(&o.stdout);
                    let v: Vec<f64> = s
                        .split_whitespace()
                        .skip(1)
                        .filter_map(|x| x.parse().ok())
                        .collect();
                    let theirs: Vec<i32> = std::fs::read(dir.join(format!("prim_{set}.bin")))
                        .map(|b| {
                            b.chunks_exact(4)
                                .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                                .collect()
                        })
                        .unwrap_or_default();
                    let same = prims.iter().zip(&theirs).filter(|(a, b)| a == b).count();
                    (v[0], v[1], v[2], same as f64 / n)
                }
                _ => (f64::NAN, f64::NAN, f64::NAN, f64::NAN),
            };
            let (oc, oo) = (n / tc / 1e6, n / to / 1e6);
            println!(
                "| {name} ({} tris) | {kind} | {} | {oc:.2} | {ec:.2} | {:.2} | {oo:.2} | {eo:.2} | {:.2} | {:.5} | {build_ms:.1} / {eb:.1} |",
                mesh.indices.len(),
                rays.len(),
                oc / ec,
                oo / eo,
                agree
            );
        }
    }
    println!();
    println!(
        "| per-ray API (`intersect_fast`, `occluded`) | rays | closest Mrays/s | occluded Mrays/s |"
    );
    println!("|---|---|---|---|");
    for line in &per_ray {
        println!("{line}");
    }
    // BVH vs the SAH kd-tree (the course's BSP tree for rays) on the bunny, same rays.
    let bunny = workload::bunny();
    let tris: Vec<[Vec3; 3]> = (0..bunny.indices.len())
        .map(|t| bunny.triangle(t))
        .collect();
    let t = Instant::now();
    let kd = KdTree::build(&tris);
    let kd_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let g = MeshGeometry::new(bunny).expect("mesh");
    let bvh_ms = t.elapsed().as_secs_f64() * 1e3;
    let (lo, hi) = g.bounds().expect("non-empty");
    println!();
    println!("| bunny, 1 thread | build ms | camera Mrays/s | random Mrays/s |");
    println!("|---|---|---|---|");
    let cam = camera_rays(lo, hi, n_side);
    let rnd = random_rays(lo, hi, (n_side * n_side) as usize);
    let rate = |f: &dyn Fn(&Ray) -> bool, rays: &[Ray]| {
        let (t, _) = best_of(3, || rays.iter().filter(|r| f(r)).count());
        rays.len() as f64 / t / 1e6
    };
    let bvh_hit = |r: &Ray| g.intersect_fast(r, f32::INFINITY).is_some();
    let kd_hit = |r: &Ray| kd.intersect(r, f32::INFINITY).is_some();
    println!(
        "| BVH8 (obvhs PLOC, 8-wide collapse) | {bvh_ms:.1} | {:.2} | {:.2} |",
        rate(&bvh_hit, &cam),
        rate(&bvh_hit, &rnd)
    );
    println!(
        "| SAH kd-tree ({} nodes) | {kd_ms:.1} | {:.2} | {:.2} |",
        kd.node_count(),
        rate(&kd_hit, &cam),
        rate(&kd_hit, &rnd)
    );
    // All cores (rayon) against one thread, and the Cornell box through the instance TLAS.
    println!();
    println!(
        "| scene | rays | 1 thread Mrays/s | all {} cores Mrays/s |",
        rayon::current_num_threads()
    );
    println!("|---|---|---|---|");
    let par_rate = |f: &(dyn Fn(&Ray) -> bool + Sync), rays: &[Ray]| {
        let t = best_of_wall(3, || rays.par_iter().filter(|r| f(r)).count());
        rays.len() as f64 / t / 1e6
    };
    println!(
        "| bunny BVH8 closest | camera | {:.2} | {:.2} |",
        rate(&bvh_hit, &cam),
        par_rate(&bvh_hit, &cam)
    );
    println!(
        "| bunny BVH8 closest | random | {:.2} | {:.2} |",
        rate(&bvh_hit, &rnd),
        par_rate(&bvh_hit, &rnd)
    );
    let (world, ccam) = infographe_raytrace::cornell::cornell_box(n_side, n_side).expect("cornell");
    let crays: Vec<Ray> = (0..n_side * n_side)
        .map(|k| ccam.pixel_ray(k % n_side, k / n_side))
        .collect();
    let c_hit = |r: &Ray| world.scene.intersect(r, f32::INFINITY).is_some();
    let c_occ = |r: &Ray| world.scene.occluded(r, f32::INFINITY);
    println!(
        "| Cornell box closest | camera | {:.2} | {:.2} |",
        rate(&c_hit, &crays),
        par_rate(&c_hit, &crays)
    );
    println!(
        "| Cornell box occluded | camera | {:.2} | {:.2} |",
        rate(&c_occ, &crays),
        par_rate(&c_occ, &crays)
    );
}
