//! The ray-tracing workloads shared by the crate's tests, `benches/raytrace.rs` and the
//! `raybench` and `rayprofile` examples (each includes this file with `#[path]`), so that
//! they measure and check the same mesh, camera rays and random rays.
//!
//! Not part of the library: OBJ loading proper belongs to the scene crate, and the embedded
//! bunny (110 KB) should not be linked into every user's binary.

// Each includer uses a subset (the tests need no camera rays).
#![allow(dead_code)]

use glam::Vec3;
use infographe_math::random::SplitMix64;
use infographe_raytrace::camera::{Camera, Projection};
use infographe_raytrace::mesh::TriangleMesh;
use infographe_raytrace::ray::Ray;

/// The positions and triangles of a Wavefront OBJ text (`v x y z` and `f a b c …` lines with
/// 1-based indices, `a/b/c` forms reduced to the position index, polygons fanned): enough for
/// the embedded bunny. Malformed lines are skipped rather than trusted.
pub fn parse_obj(text: &str) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (mut p, mut f) = (Vec::new(), Vec::new());
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let v: Vec<f32> = it.take(3).filter_map(|x| x.parse().ok()).collect();
                if let [x, y, z] = v[..] {
                    p.push(Vec3::new(x, y, z));
                }
            }
            Some("f") => {
                let idx: Vec<u32> = it
                    .filter_map(|x| x.split('/').next()?.parse::<u32>().ok()?.checked_sub(1))
                    .collect();
                for k in 1..idx.len().saturating_sub(1) {
                    f.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    (p, f)
}

/// The Stanford bunny (3674 triangles, `data/bunny.obj`), embedded.
pub fn bunny() -> TriangleMesh {
    let (p, f) = parse_obj(include_str!("data/bunny.obj"));
    TriangleMesh::new(p, f)
}

/// An `n × n` pinhole view of the box `[lo, hi]` (45° field of view, from 2.6 half-diagonals
/// away): one ray per pixel centre.
pub fn camera_rays(lo: Vec3, hi: Vec3, n: u32) -> Vec<Ray> {
    let c = 0.5 * (lo + hi);
    let r = 0.5 * (hi - lo).length();
    let eye = c + Vec3::new(0.3, 0.2, 1.0).normalize() * (2.6 * r);
    let cam = Camera::new(
        Projection::Perspective { fov_y_deg: 45.0 },
        eye,
        c,
        Vec3::Y,
        (n, n),
        (0.01, 100.0),
    )
    .expect("a valid camera for a non-empty box");
    (0..n * n).map(|k| cam.pixel_ray(k % n, k / n)).collect()
}

/// `n` random rays: origins uniform in the box `[lo, hi]`, directions uniform on the sphere
/// (rejection from the cube), from the project's generator with seed 12345 — the stream of
/// the tables in `reference/README.md`.
pub fn random_rays(lo: Vec3, hi: Vec3, n: usize) -> Vec<Ray> {
    let mut rng = SplitMix64::new(12345);
    (0..n)
        .map(|_| {
            let o = lo + (hi - lo) * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            let d = loop {
                let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
                if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
                    break v.normalize();
                }
            };
            Ray::new(o, d)
        })
        .collect()
}
