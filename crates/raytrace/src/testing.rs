//! Test helpers: a seeded generator (splitmix64) and closed test meshes.

use glam::Vec3;
use infographe_math::random::SplitMix64;

#[path = "../workload.rs"]
mod workload;
pub use workload::bunny;

/// The project's seeded generator (`infographe_math::random::SplitMix64`) with the draws these
/// tests use (same stream: f32/f64 are its `next_f32`/`next_f64`).
pub struct SplitMix(SplitMix64);

impl SplitMix {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        SplitMix(SplitMix64::new(seed))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in [0, 1).
    pub fn f32(&mut self) -> f32 {
        self.0.next_f32()
    }

    /// Uniform in [0, 1) in f64.
    pub fn f64(&mut self) -> f64 {
        self.0.next_f64()
    }

    /// Uniform on the unit sphere (normalised Gaussian-free: rejection in the cube).
    pub fn unit_vector(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(self.f32(), self.f32(), self.f32()) * 2.0 - Vec3::ONE;
            let l2 = v.length_squared();
            if l2 > 1e-4 && l2 <= 1.0 {
                return v / l2.sqrt();
            }
        }
    }

    /// Uniform in the cube [-s, s]³.
    pub fn vector(&mut self, s: f32) -> Vec3 {
        (Vec3::new(self.f32(), self.f32(), self.f32()) * 2.0 - Vec3::ONE) * s
    }

    /// Log-uniform in [a, b] (a, b > 0).
    pub fn log_uniform(&mut self, a: f32, b: f32) -> f32 {
        let (la, lb) = (f64::from(a).ln(), f64::from(b).ln());
        (la + (lb - la) * self.f64()).exp() as f32
    }
}

/// A closed UV sphere of radius `r` around `c`: `stacks` rings, `slices` segments, the seam
/// and pole vertices *duplicated at identical coordinates* (the case that cracks
/// non-watertight tests), indices wound outward.
pub fn uv_sphere(c: Vec3, r: f32, stacks: u32, slices: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut positions = Vec::new();
    for i in 0..=stacks {
        let theta = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            // j = slices repeats j = 0 (the seam); i = 0 and i = stacks repeat the poles.
            let phi = std::f32::consts::TAU * (j % slices) as f32 / slices as f32;
            let (st, ct) = if i == 0 {
                (0.0, 1.0)
            } else if i == stacks {
                (0.0, -1.0)
            } else {
                theta.sin_cos()
            };
            positions.push(c + r * Vec3::new(st * phi.cos(), ct, -st * phi.sin()));
        }
    }
    let row = slices + 1;
    let mut tris = Vec::new();
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b) = (i * row + j, i * row + j + 1);
            let (cc, d) = ((i + 1) * row + j, (i + 1) * row + j + 1);
            if i != 0 {
                tris.push([a, cc, b]);
            }
            if i != stacks - 1 {
                tris.push([b, cc, d]);
            }
        }
    }
    (positions, tris)
}
