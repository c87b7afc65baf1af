//! A minimal driver for profilers (`perf record`, `valgrind --tool=callgrind`): traces one ray
//! set through one mesh, closest hit or occlusion, and prints the hit count.
//!
//! `cargo run --release -p infographe-raytrace --example rayprofile -- MESH RAYS QUERY N Q`
//! with MESH `bunny` or `bunny940k`, RAYS `camera` or `random` (the rays of `raybench`),
//! QUERY `closest`, `occluded`, `both`, `closest_many`, `occluded_many` (the slice API),
//! `closest_vec` (the per-ray API writing the slice API's output) or
//! `none` (setup only, to subtract), N rays (default
//! 65 536) and the build quality Q, `fast` (default, as `MeshGeometry::new`), `medium` or `slow`. Instruction counts
//! under callgrind are deterministic, so they compare traversal variants on a loaded machine
//! where timings are not: (count − count with `none`) / N is instructions per ray. A sixth
//! argument R repeats the query R times and prints the best rate (thread CPU time); a seventh,
//! `exact` (default) or `quantised`, picks the 8-wide tree's node format.

// A measurement tool: its output is the count.
#![allow(clippy::print_stdout)]

use infographe_raytrace::bvh::BuildQuality;
use infographe_raytrace::bvh8::NodeFormat;
use infographe_raytrace::mesh::{MeshGeometry, MeshHit};

#[path = "../workload.rs"]
mod workload;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or_else(|| d.to_string());
    let mut mesh = workload::bunny();
    if arg(0, "bunny") == "bunny940k" {
        for _ in 0..4 {
            mesh = mesh.subdivide_midpoint();
        }
    }
    let n: usize = arg(3, "65536").parse().expect("N");
    let quality = match arg(4, "fast").as_str() {
        "medium" => BuildQuality::Medium,
        "slow" => BuildQuality::Slow,
        _ => BuildQuality::Fast,
    };
    // Optional seventh argument: the node format, `exact` (default) or `quantised`.
    let format = match arg(6, "exact").as_str() {
        "quantised" => NodeFormat::Quantised,
        _ => NodeFormat::Exact,
    };
    let g = MeshGeometry::with_format(mesh, quality, format).expect("mesh");
    let (lo, hi) = g.bounds().expect("non-empty");
    let side = (n as f64).sqrt().ceil() as u32;
    let rays = if arg(1, "camera") == "random" {
        workload::random_rays(lo, hi, n)
    } else {
        workload::camera_rays(lo, hi, side)
    };
    let query = arg(2, "both");
    // Optional sixth argument: repetitions, timed by this thread's CPU time (best of), so
    // that A/B runs of two builds need no full raybench.
    let reps: usize = arg(5, "1").parse().expect("repetitions");
    let mut hits = 0usize;
    let mut best = f64::INFINITY;
    // The slice API's outputs, kept across repetitions as raybench keeps them (a fresh
    // buffer per repetition timed its page faults).
    let mut outs = (Vec::new(), Vec::new());
    for _ in 0..reps {
        let start = thread_cpu_s();
        hits = trace(&g, &rays, &query, &mut outs);
        if let (Some(a), Some(b)) = (start, thread_cpu_s()) {
            best = best.min(b - a);
        }
    }
    if reps > 1 {
        println!("{query}: {:.3} Mrays/s", rays.len() as f64 / best / 1e6);
    }
    println!(
        "{} rays, {hits} hits, depths {:?}, 8-wide nodes and batches {:?}, SAH cost {:.2}, for {} triangles",
        rays.len(),
        g.depths(),
        g.wide_sizes(),
        g.wide_sah_cost(),
        g.triangle_count()
    );
}

/// The hit count of `query` over `rays` (see the file's doc).
fn trace(
    g: &MeshGeometry,
    rays: &[infographe_raytrace::ray::Ray],
    query: &str,
    (hit_out, occ_out): &mut (Vec<Option<MeshHit>>, Vec<bool>),
) -> usize {
    let mut hits = 0usize;
    if query == "closest_many" {
        g.intersect_many(rays, f32::INFINITY, hit_out);
        hits += hit_out.iter().filter(|h| h.is_some()).count();
    } else if query == "closest_vec" {
        // The per-ray API writing the slice API's output (to separate the traversal from
        // the cost of writing and re-reading 24 bytes per ray).
        hit_out.clear();
        hit_out.extend(rays.iter().map(|r| g.intersect_fast(r, f32::INFINITY)));
        hits += hit_out.iter().filter(|h| h.is_some()).count();
    } else if query == "occluded_many" {
        g.occluded_many(rays, f32::INFINITY, occ_out);
        hits += occ_out.iter().filter(|&&o| o).count();
    } else if query != "occluded" && query != "none" {
        hits += rays
            .iter()
            .filter(|r| g.intersect_fast(r, f32::INFINITY).is_some())
            .count();
    }
    if query != "closest" && query != "none" && !query.ends_with("_many") && query != "closest_vec"
    {
        hits += rays.iter().filter(|r| g.occluded(r, f32::INFINITY)).count();
    }
    hits
}

/// This thread's CPU time in seconds (`/proc/thread-self/schedstat`, Linux), as raybench.
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}
