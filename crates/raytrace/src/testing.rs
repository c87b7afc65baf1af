//! Test helpers: a seeded generator (splitmix64) and closed test meshes.

use glam::Vec3;
use infographe_math::random::SplitMix64;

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

/// The positions and triangles of a Wavefront OBJ text (`v x y z` and `f a b c` lines with
/// 1-based indices, `a/b/c` forms reduced to the position index): enough for the embedded
/// bunny. Test-only; OBJ loading proper belongs to the scene crate.
pub fn parse_obj(text: &str) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (mut p, mut f) = (Vec::new(), Vec::new());
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let v: Vec<f32> = it.take(3).map(|x| x.parse().unwrap()).collect();
                p.push(Vec3::new(v[0], v[1], v[2]));
            }
            Some("f") => {
                let idx: Vec<u32> = it
                    .map(|x| x.split('/').next().unwrap().parse::<u32>().unwrap() - 1)
                    .collect();
                for k in 1..idx.len() - 1 {
                    f.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    (p, f)
}

/// The Stanford bunny (3674 triangles), embedded.
pub fn bunny() -> crate::mesh::TriangleMesh {
    let (p, f) = parse_obj(include_str!("../data/bunny.obj"));
    crate::mesh::TriangleMesh::new(p, f)
}
