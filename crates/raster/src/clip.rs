//! Clipping in homogeneous clip space (Sutherland–Hodgman) against the near and far planes and
//! the guard band (or the frustum's side planes).
//!
//! **Determinism on shared edges.** The intersection of an edge with a plane is always
//! computed from its inside vertex towards its outside vertex (`t = d_in/(d_in − d_out)`,
//! `p = in + t·(out − in)`), whatever the direction in which the polygon walks the edge, so
//! two triangles sharing an edge produce bit-identical new vertices and the fill rule keeps
//! holding after clipping (SwiftShader `Clipper.cpp`). Vertices inside a plane are copied
//! unchanged, so an edge that no plane cuts keeps its exact bits.
//!
//! **w ≤ 0.** Any point with `w ≤ 0` violates `−w ≤ z ≤ w` (or `0 ≤ z ≤ w`) unless
//! `x = y = z = w = 0`, so clipping against near and far removes everything behind the eye;
//! no division by `w` happens before that.

use glam::Vec4;
use infographe_math::camera::ClipDepth;

use crate::shader::MAX_VARYINGS;

/// A clip-space vertex with its varyings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVertex {
    /// Clip-space position.
    pub p: Vec4,
    /// Varyings (only the first `n` declared ones are meaningful).
    pub v: [f32; MAX_VARYINGS],
}

/// The planes, in clipping order: near, far, left, right, bottom, top.
pub const PLANES: usize = 6;
/// Most vertices a clipped triangle can have (3 + one per plane).
pub const MAX_POLY: usize = 3 + PLANES;

/// The clip planes of one draw: depth convention and the x/y limit `|x| ≤ gx·w`, `|y| ≤ gy·w`
/// (1 for the frustum, larger for a guard band).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipPlanes {
    /// NDC depth range.
    pub depth: ClipDepth,
    /// x limit factor.
    pub gx: f32,
    /// y limit factor.
    pub gy: f32,
}

impl ClipPlanes {
    /// Signed distances (≥ 0 inside) of `p` to the six planes.
    #[inline]
    pub fn distances(&self, p: Vec4) -> [f32; PLANES] {
        let near = match self.depth {
            ClipDepth::NegOneToOne => p.z + p.w,
            ClipDepth::ZeroToOne => p.z,
        };
        [
            near,
            p.w - p.z,
            p.x + self.gx * p.w,
            self.gx * p.w - p.x,
            p.y + self.gy * p.w,
            self.gy * p.w - p.y,
        ]
    }

    /// Bit `k` set when `p` is outside plane `k`.
    #[inline]
    pub fn outcode(&self, p: Vec4) -> u32 {
        // `distances` in two vectors (the same operations on the same operands, so the same
        // values), tested four planes at a time: outside is "not ≥ 0", which counts NaN as
        // outside. (Plane by plane this was ~145 instructions per triangle and outcode kind.)
        let near = match self.depth {
            ClipDepth::NegOneToOne => p.z + p.w,
            ClipDepth::ZeroToOne => p.z,
        };
        let (gx, gy) = (self.gx * p.w, self.gy * p.w);
        let a = Vec4::new(near, p.w - p.z, p.x + gx, gx - p.x);
        let b = Vec4::new(p.y + gy, gy - p.y, 0.0, 0.0);
        let out = |v: Vec4| (!v.cmpge(Vec4::ZERO)).bitmask();
        out(a) | (out(b) & 3) << 4
    }
}

/// Outside bits of `p` against the *frustum* (`|x|, |y| ≤ w` and the depth planes), used for
/// trivial rejection: a triangle whose three vertices are outside one of these planes is
/// invisible.
#[inline]
pub fn frustum_outcode(depth: ClipDepth, p: Vec4) -> u32 {
    ClipPlanes {
        depth,
        gx: 1.0,
        gy: 1.0,
    }
    .outcode(p)
}

/// The intersection of edge `(inside, outside)` with plane `k`, computed from the inside
/// vertex. The coordinate that defines the plane is then set exactly on it (`x = −gx·w`, …):
/// with huge inputs (|x| ~ 1e30) the interpolated coordinate can be off by ulp(1e30), far more
/// than the guard band, and later planes would clip along a skewed edge.
#[inline]
fn intersect(
    planes: &ClipPlanes,
    k: usize,
    a: &ClipVertex,
    da: f32,
    b: &ClipVertex,
    db: f32,
    n: usize,
) -> ClipVertex {
    let t = da / (da - db);
    let mut p = a.p + t * (b.p - a.p);
    match k {
        0 => {
            p.z = match planes.depth {
                ClipDepth::NegOneToOne => -p.w,
                ClipDepth::ZeroToOne => 0.0,
            }
        }
        1 => p.z = p.w,
        2 => p.x = -planes.gx * p.w,
        3 => p.x = planes.gx * p.w,
        4 => p.y = -planes.gy * p.w,
        _ => p.y = planes.gy * p.w,
    }
    let mut out = ClipVertex {
        p,
        v: [0.0; MAX_VARYINGS],
    };
    for k in 0..n {
        out.v[k] = a.v[k] + t * (b.v[k] - a.v[k]);
    }
    out
}

/// Clips a triangle against the planes whose bits are in `mask`; writes the polygon into
/// `out` and returns its vertex count (0 when nothing remains; otherwise ≥ 3).
/// `n` is the number of meaningful varyings.
pub fn clip_triangle(
    planes: &ClipPlanes,
    mask: u32,
    tri: [ClipVertex; 3],
    n: usize,
    out: &mut [ClipVertex; MAX_POLY],
) -> usize {
    let zero = ClipVertex {
        p: Vec4::ZERO,
        v: [0.0; MAX_VARYINGS],
    };
    let mut a = [zero; MAX_POLY];
    a[..3].copy_from_slice(&tri);
    let mut len = 3;
    let mut b = [zero; MAX_POLY];
    for k in 0..PLANES {
        if mask & (1 << k) == 0 {
            continue;
        }
        let mut d = [0.0f32; MAX_POLY];
        for i in 0..len {
            d[i] = planes.distances(a[i].p)[k];
        }
        let mut m = 0;
        for i in 0..len {
            let j = (i + 1) % len;
            let (in_i, in_j) = (d[i] >= 0.0, d[j] >= 0.0);
            if in_i {
                b[m] = a[i];
                m += 1;
            }
            if in_i != in_j && m < MAX_POLY {
                // Always from the inside vertex towards the outside one.
                b[m] = if in_i {
                    intersect(planes, k, &a[i], d[i], &a[j], d[j], n)
                } else {
                    intersect(planes, k, &a[j], d[j], &a[i], d[i], n)
                };
                m += 1;
            }
        }
        len = m;
        a = b;
        if len < 3 {
            return 0;
        }
    }
    out.copy_from_slice(&a);
    len
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcode_equals_per_plane_distances() {
        // The four-lane outcode against its definition, bit k set when distance k is NaN or
        // negative, over values mixing signs, zeros of both signs, infinities and NaN, for
        // both depth conventions and a guard band.
        let vals = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            -2.5,
            3.0,
            1e30,
            -1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        let mut seed = 5u64;
        for depth in [ClipDepth::NegOneToOne, ClipDepth::ZeroToOne] {
            for (gx, gy) in [(1.0, 1.0), (2.5, 7.0)] {
                let planes = ClipPlanes { depth, gx, gy };
                for _ in 0..20000 {
                    let mut pick = || {
                        seed = crate::sample::splitmix64(seed);
                        vals[(seed % vals.len() as u64) as usize]
                    };
                    let p = Vec4::new(pick(), pick(), pick(), pick());
                    let want = planes
                        .distances(p)
                        .iter()
                        .enumerate()
                        .map(|(k, d)| u32::from(d.is_nan() || *d < 0.0) << k)
                        .sum::<u32>();
                    assert_eq!(planes.outcode(p), want, "{p:?} {planes:?}");
                }
            }
        }
    }

    fn cv(x: f32, y: f32, z: f32, w: f32, s: f32) -> ClipVertex {
        let mut v = [0.0; MAX_VARYINGS];
        v[0] = s;
        ClipVertex {
            p: Vec4::new(x, y, z, w),
            v,
        }
    }

    const GL: ClipPlanes = ClipPlanes {
        depth: ClipDepth::NegOneToOne,
        gx: 1.0,
        gy: 1.0,
    };

    #[test]
    fn clip_shared_edge_is_bit_identical() {
        // Two triangles sharing the edge (a, b) that crosses the near plane, walked in opposite
        // directions; the new vertex on the shared edge must be the same bits in both.
        let mut state = 0x1234_5678_u64;
        let mut rnd = || {
            state = crate::sample::splitmix64(state);
            (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let a = cv(
                rnd() * 0.5,
                rnd() * 0.5,
                0.5 * rnd(),
                1.0 + 0.5 * rnd(),
                rnd(),
            );
            // b behind the near plane (z < −w), possibly with w ≤ 0.
            let b = cv(rnd(), rnd(), -3.0 + rnd(), 0.2 * rnd(), rnd());
            let c1 = cv(0.3, 0.2 * rnd(), 0.0, 1.0, rnd());
            let c2 = cv(-0.3, 0.2 * rnd(), 0.1, 1.5, rnd());
            let mut o1 = [a; MAX_POLY];
            let mut o2 = [a; MAX_POLY];
            let n1 = clip_triangle(&GL, 1, [a, b, c1], 1, &mut o1);
            let n2 = clip_triangle(&GL, 1, [b, a, c2], 1, &mut o2);
            let on_plane = |o: &[ClipVertex]| -> Vec<ClipVertex> {
                o.iter()
                    .filter(|v| v.p != a.p && v.p != c1.p && v.p != c2.p)
                    .copied()
                    .collect()
            };
            let p1 = on_plane(&o1[..n1]);
            let p2 = on_plane(&o2[..n2]);
            // The new vertex of edge (a, b) appears in both outputs with identical bits.
            let shared: Vec<_> = p1.iter().filter(|v| p2.iter().any(|u| u == *v)).collect();
            assert!(!shared.is_empty(), "{p1:?} {p2:?}");
            // New vertices are put exactly on the near plane (z = −w).
            for v in &o1[..n1] {
                assert!(v.p.z + v.p.w >= 0.0, "{v:?}");
            }
        }
    }

    #[test]
    fn clip_behind_eye_is_removed() {
        // All vertices with w ≤ 0 (behind the eye): nothing remains.
        let t = [
            cv(0.0, 0.0, 0.5, -1.0, 0.0),
            cv(1.0, 0.0, 0.5, -0.5, 0.0),
            cv(0.0, 1.0, 0.0, 0.0, 0.0),
        ];
        let mut o = [t[0]; MAX_POLY];
        assert_eq!(clip_triangle(&GL, 0b11_1111, t, 0, &mut o), 0);
    }

    #[test]
    fn clip_inside_vertices_keep_bits() {
        let t = [
            cv(0.1, 0.1, 0.1, 1.0, 0.25),
            cv(0.2, 0.7, 0.3, 1.0, 0.5),
            cv(5.0, 0.0, 0.2, 1.0, 1.0),
        ];
        let mut o = [t[0]; MAX_POLY];
        let n = clip_triangle(&GL, 0b11_1111, t, 1, &mut o);
        assert_eq!(n, 4);
        assert!(o[..n].contains(&t[0]) && o[..n].contains(&t[1]));
        for v in &o[..n] {
            assert!(v.p.x <= v.p.w, "{v:?}");
        }
    }
}
