//! The watertight ray–triangle test of Woop, Benthin & Wald (JCGT 2(1), 2013), as pbrt-v4
//! `shapes.cpp` `IntersectTriangle` writes it, and the error bound of its hit point.
//!
//! Steps: translate the vertices to the ray origin; permute the axes so that `z` is the
//! largest `|d|` component; shear so that the ray becomes the `+z` axis; evaluate the three
//! 2D edge functions with an **exact sign**: pbrt uses Kahan's difference of products and
//! recomputes in f64 when one is exactly zero; here they are always evaluated in f64, where
//! the products of f32 values are exact and the difference rounds once (same signs as pbrt's,
//! faster without hardware FMA); accept when all three have the same sign. The shared edge of two triangles gets edge functions of
//! opposite signs evaluated from the *same* numbers, so a ray through the edge hits at least
//! one of them: no cracks. Then `t` is compared as `t·det` without dividing, and hits with
//! `t ≤ Δt`, the rounding-error bound on `t`, are rejected (that bound, not an epsilon, is
//! what keeps a ray from re-hitting its own triangle at `t ≈ 0`).
//!
//! The per-ray part (permutation, shear) is computed once in [`TriangleRay`] and reused over
//! every triangle the ray meets; the arithmetic per triangle is the same as pbrt's.

use glam::{Vec3, Vec3A};
use infographe_math::float::gamma;

use crate::ray::{PointErr, Ray};

/// The per-ray constants of the watertight test: axis permutation and shear.
#[derive(Debug, Clone, Copy)]
pub struct TriangleRay {
    /// The ray origin (the vertices are translated by it before anything else).
    o: [f32; 3],
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

impl TriangleRay {
    /// Precomputes the permutation and shear of `ray`. The direction must be non-zero and
    /// finite (see [`Ray::is_valid`]).
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.direction;
        let ad = d.abs();
        // z is the axis where |d| is largest, so that the shear divides by the largest value.
        let kz = if ad.x > ad.y {
            if ad.x > ad.z { 0 } else { 2 }
        } else if ad.y > ad.z {
            1
        } else {
            2
        };
        let kx = if kz == 2 { 0 } else { kz + 1 };
        let ky = if kx == 2 { 0 } else { kx + 1 };
        let (dx, dy, dz) = (d[kx], d[ky], d[kz]);
        Self {
            o: ray.origin.to_array(),
            kx,
            ky,
            kz,
            sx: -dx / dz,
            sy: -dy / dz,
            sz: 1.0 / dz,
        }
    }
}

/// A triangle hit before the hit point is built: parameter and barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter.
    pub t: f32,
    /// Barycentric weight of `p0`.
    pub b0: f32,
    /// Barycentric weight of `p1`.
    pub b1: f32,
    /// Barycentric weight of `p2`.
    pub b2: f32,
}

/// Intersects the ray of `tr` with the triangle `(p0, p1, p2)` on `(0, t_max]` (closed at
/// `t_max`, so that ties can be broken by index; shadow rays end short of their target anyway).
///
/// Degenerate triangles (zero-area, including repeated vertices) and rays parallel to the
/// plane give `None`: `det = 0` there.
#[inline]
pub fn intersect_triangle(
    tr: &TriangleRay,
    p0: Vec3A,
    p1: Vec3A,
    p2: Vec3A,
    t_max: f32,
) -> Option<TriangleHit> {
    intersect_triangle_arrays(tr, &[p0.to_array(), p1.to_array(), p2.to_array()], t_max)
}

/// [`intersect_triangle`] on vertices stored as plain arrays (the packed mesh layout): the
/// permuted components are then ordinary indexed loads.
#[inline(always)]
pub fn intersect_triangle_arrays(
    tr: &TriangleRay,
    p: &[[f32; 3]; 3],
    t_max: f32,
) -> Option<TriangleHit> {
    // Translate vertices to the ray origin, then permute and shear.
    let (kx, ky, kz) = (tr.kx, tr.ky, tr.kz);
    let (ox, oy, oz) = (tr.o[kx], tr.o[ky], tr.o[kz]);
    let (mut p0x, mut p0y, mut p0z) = (p[0][kx] - ox, p[0][ky] - oy, p[0][kz] - oz);
    let (mut p1x, mut p1y, mut p1z) = (p[1][kx] - ox, p[1][ky] - oy, p[1][kz] - oz);
    let (mut p2x, mut p2y, mut p2z) = (p[2][kx] - ox, p[2][ky] - oy, p[2][kz] - oz);
    p0x += tr.sx * p0z;
    p0y += tr.sy * p0z;
    p1x += tr.sx * p1z;
    p1y += tr.sy * p1z;
    p2x += tr.sx * p2z;
    p2y += tr.sy * p2z;

    // Edge functions in f64: the products of f32 values are exact there and the difference
    // rounds once, so each sign is exact (0 only when the exact value is 0). That is what
    // pbrt's Kahan difference of products plus its f64 fallback on 0 achieves; without
    // hardware FMA in the baseline x86-64 target, `mul_add` is a libm call and the f64 form
    // measured 2x faster on the bunny. Signs and det are decided in f64, the rest in f32.
    let edge = |ax: f32, ay: f32, bx: f32, by: f32| {
        f64::from(ax) * f64::from(by) - f64::from(ay) * f64::from(bx)
    };
    let (e0d, e1d, e2d) = (
        edge(p1x, p1y, p2x, p2y),
        edge(p2x, p2y, p0x, p0y),
        edge(p0x, p0y, p1x, p1y),
    );
    if (e0d < 0.0 || e1d < 0.0 || e2d < 0.0) && (e0d > 0.0 || e1d > 0.0 || e2d > 0.0) {
        return None;
    }
    let (e0, e1, e2) = (e0d as f32, e1d as f32, e2d as f32);
    let det = e0 + e1 + e2;
    // det rounds to 0 only for a ray on the triangle's plane or a triangle below the f32
    // range seen from this origin (coordinates under ~1e-19): no hit either way.
    if det == 0.0 {
        return None;
    }

    // Scaled distance, compared against t_max·det so that most misses need no division. The
    // comparison is widened by γ₃ (the roundings of 1/det, t_scaled·(1/det) and t_max·det),
    // so it only rejects what the exact test on the divided t would reject too: acceptance
    // is then "computed t ≤ t_max", independent of the t_max passed, which the BVH tie rule
    // needs to equal brute force.
    p0z *= tr.sz;
    p1z *= tr.sz;
    p2z *= tr.sz;
    let t_scaled = e0 * p0z + e1 * p1z + e2 * p2z;
    let reach = t_max * det.abs() * (1.0 + gamma(3));
    if det < 0.0 && (t_scaled >= 0.0 || -t_scaled > reach) {
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > reach) {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if t > t_max {
        return None;
    }

    // Reject t within its own rounding-error bound of zero (pbrt's deltaT).
    let max_zt = p0z.abs().max(p1z.abs()).max(p2z.abs());
    let delta_z = gamma(3) * max_zt;
    let max_xt = p0x.abs().max(p1x.abs()).max(p2x.abs());
    let max_yt = p0y.abs().max(p1y.abs()).max(p2y.abs());
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = e0.abs().max(e1.abs()).max(e2.abs());
    let delta_t =
        3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    if t <= delta_t {
        return None;
    }
    Some(TriangleHit {
        t,
        b0: e0 * inv_det,
        b1: e1 * inv_det,
        b2: e2 * inv_det,
    })
}

/// The hit point `b0·p0 + b1·p1 + b2·p2` and its bound `γ₇·Σ|bᵢpᵢ|` (pbrt): computing the
/// point from the barycentrics rather than `o + t·d` keeps its error independent of how far
/// the ray travelled.
pub fn triangle_hit_point(h: &TriangleHit, p0: Vec3, p1: Vec3, p2: Vec3) -> PointErr {
    let (a, b, c) = (h.b0 * p0, h.b1 * p1, h.b2 * p2);
    PointErr {
        p: a + b + c,
        err: gamma(7) * (a.abs() + b.abs() + c.abs()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(p: [Vec3; 3], ray: Ray) -> Option<TriangleHit> {
        intersect_triangle(
            &TriangleRay::new(&ray),
            p[0].into(),
            p[1].into(),
            p[2].into(),
            f32::INFINITY,
        )
    }

    const T: [Vec3; 3] = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];

    #[test]
    fn intersect_triangle_hits_inside_with_exact_barycentrics() {
        let h = tri(
            T,
            Ray::new(Vec3::new(0.25, 0.5, 1.0), Vec3::new(0.0, 0.0, -1.0)),
        )
        .unwrap();
        // Dyadic inputs: every operation is exact, so the results are too.
        assert_eq!(h.t, 1.0);
        assert_eq!((h.b0, h.b1, h.b2), (0.25, 0.25, 0.5));
    }

    #[test]
    fn intersect_triangle_misses_outside_and_behind() {
        assert!(tri(T, Ray::new(Vec3::new(0.75, 0.5, 1.0), Vec3::NEG_Z)).is_none());
        assert!(tri(T, Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::Z)).is_none());
    }

    #[test]
    fn intersect_triangle_rejects_degenerate_and_parallel() {
        let degenerate = [Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)];
        assert!(tri(degenerate, Ray::new(Vec3::new(0.5, 0.0, 1.0), Vec3::NEG_Z)).is_none());
        let repeated = [Vec3::ZERO, Vec3::ZERO, Vec3::Y];
        assert!(tri(repeated, Ray::new(Vec3::new(0.0, 0.5, 1.0), Vec3::NEG_Z)).is_none());
        assert!(tri(T, Ray::new(Vec3::new(-1.0, 0.25, 0.0), Vec3::X)).is_none());
    }

    #[test]
    fn intersect_triangle_shared_edge_hit_by_at_least_one() {
        // Two triangles sharing the diagonal of the unit square; rays exactly through the
        // diagonal (x = y) from an oblique origin: the f64 fallback decides e = 0 cases.
        let other = [
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        for i in 1..200 {
            let s = i as f32 / 200.0;
            let target = Vec3::new(s, 1.0 - s, 0.0);
            let origin = Vec3::new(0.3, -0.7, 2.1);
            let ray = Ray::new(origin, target - origin);
            assert!(
                tri(T, ray).is_some() || tri(other, ray).is_some(),
                "crack at s = {s}"
            );
        }
    }
}
