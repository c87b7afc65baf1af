//! Rays, hit records that carry a rounding-error bound on their point, and the spawning of
//! secondary rays that cannot re-hit the surface they leave (pbrt-v4 `ray.h`
//! `OffsetRayOrigin`, `SpawnRayTo`).
//!
//! A ray is `r(t) = origin + t·direction` with `t ∈ (0, t_max)`; the direction is *not*
//! normalised (instances map rays to object space without renormalising, so `t` is the same
//! parameter in every space).
//!
//! # Why no epsilon
//! A computed hit point `p` lies within `p_err` (componentwise, absolute) of the exact point on
//! the surface. Moving the origin by `d = |n|·p_err` along `±n` puts it outside that box, on
//! the side the new ray leaves towards, and rounding every moved component away from the
//! surface (`next_up`/`next_down`) keeps the last addition's rounding from undoing the move.
//! The surface is therefore strictly behind the new origin, whatever the scale of the scene:
//! the offset grows with `|p|` exactly as the error does, which a fixed epsilon cannot.

use glam::{Vec2, Vec3, Vec4};
use infographe_math::float::{next_down, next_up};

/// The fraction of a shadow segment left out at the light's end, as pbrt's `ShadowEpsilon`:
/// the segment to a point light or an area-light sample ends at `t_max = 1 − SHADOW_EPSILON`
/// so that the light's own surface is not reported as an occluder. (The origin end is
/// handled by the error bound, not by this constant.)
pub const SHADOW_EPSILON: f32 = 1e-4;

/// A ray `origin + t·direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Where the ray starts (`t = 0`).
    pub origin: Vec3,
    /// The direction; any non-zero length.
    pub direction: Vec3,
}

impl Ray {
    /// The ray from `origin` along `direction`.
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        Self { origin, direction }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.direction
    }

    /// `true` when origin and direction are finite and the direction is not zero: the only
    /// rays the intersection routines accept (others are reported as misses).
    ///
    /// Evaluated as two four-lane masks (the last lane repeats `z`): the scalar form took ~40
    /// instructions per ray of the 8-wide traversal's slice API, this one about a quarter.
    #[inline]
    pub fn is_valid(&self) -> bool {
        let (o, d) = (self.origin, self.direction);
        let ov = Vec4::new(o.x, o.y, o.z, o.z);
        let dv = Vec4::new(d.x, d.y, d.z, d.z);
        (ov.is_finite_mask() & dv.is_finite_mask()).all() && dv.cmpne(Vec4::ZERO).any()
    }
}

/// A point with a componentwise absolute error bound: the exact point lies in
/// `[p − err, p + err]` (pbrt's `Point3fi`, stored as centre and radius).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointErr {
    /// The computed point.
    pub p: Vec3,
    /// The componentwise bound on `|p − p_exact|`.
    pub err: Vec3,
}

/// What a ray hit: the parameter, the point with its error bound, normals and surface
/// parameters, and which primitive of which instance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceHit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Hit point with its rounding-error bound (world space once returned by a scene).
    pub point: PointErr,
    /// Unit geometric normal, oriented by the shape (outward for closed shapes, by the
    /// winding `(p1 − p0) × (p2 − p0)` for triangles); not flipped toward the ray.
    pub normal: Vec3,
    /// Unit shading normal (interpolated vertex normals for meshes that have them, else
    /// the geometric normal), on the same side as `normal`.
    pub shading_normal: Vec3,
    /// Surface parameters: interpolated vertex UVs for meshes (barycentric otherwise),
    /// the shape's own `(u, v)` for analytic shapes.
    pub uv: Vec2,
    /// Barycentric coordinates `(b0, b1, b2)` for triangles; zero for analytic shapes.
    pub barycentric: Vec3,
    /// Index of the primitive within its geometry (triangle index for meshes, 0 otherwise).
    pub primitive: u32,
    /// Index of the instance in its scene (0 for a bare geometry).
    pub instance: u32,
}

impl SurfaceHit {
    /// The normal flipped, if needed, to face against `direction` (the side the ray came
    /// from): `n` with `n·direction ≤ 0`.
    pub fn facing_normal(&self, direction: Vec3) -> Vec3 {
        if self.normal.dot(direction) > 0.0 {
            -self.normal
        } else {
            self.normal
        }
    }

    /// A ray leaving the hit point along `direction` that cannot re-hit this surface at the
    /// origin (see the module docs).
    pub fn spawn_ray(&self, direction: Vec3) -> Ray {
        spawn_ray(self.point, self.normal, direction)
    }

    /// The shadow ray from this hit toward `target` (a point light position), returned with
    /// its `t_max`; see [`spawn_ray_to`].
    pub fn spawn_ray_to(&self, target: Vec3) -> (Ray, f32) {
        spawn_ray_to(self.point, self.normal, target)
    }
}

/// The origin moved out of the error box of `pi` along `±n`, on the side of `w`, and rounded
/// away from the surface (pbrt `OffsetRayOrigin`).
pub fn offset_ray_origin(pi: PointErr, n: Vec3, w: Vec3) -> Vec3 {
    // The distance along n that reaches the corner of the error box furthest along |n|.
    let d = n.abs().dot(pi.err);
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let mut po = pi.p + offset;
    // The addition above rounds to nearest and could land back inside the box: step every
    // moved component one more float away from the surface.
    for i in 0..3 {
        if offset[i] > 0.0 {
            po[i] = next_up(po[i]);
        } else if offset[i] < 0.0 {
            po[i] = next_down(po[i]);
        }
    }
    po
}

/// A ray from the surface point `pi` (normal `n`) along `direction`, offset so that it cannot
/// re-hit the surface it starts on.
pub fn spawn_ray(pi: PointErr, n: Vec3, direction: Vec3) -> Ray {
    Ray::new(offset_ray_origin(pi, n, direction), direction)
}

/// The segment from the surface point `pi` (normal `n`) to the point `target`, as a ray whose
/// direction is `target − origin` and the `t_max = 1 − SHADOW_EPSILON` that stops just short
/// of the target (pbrt `SpawnRayTo`).
pub fn spawn_ray_to(pi: PointErr, n: Vec3, target: Vec3) -> (Ray, f32) {
    let origin = offset_ray_origin(pi, n, target - pi.p);
    (Ray::new(origin, target - origin), 1.0 - SHADOW_EPSILON)
}

/// The segment between two surface points, both ends offset off their surfaces: the shadow
/// ray of area-light sampling, where the sampled light point has its own error bound.
pub fn spawn_ray_between(from: PointErr, n_from: Vec3, to: PointErr, n_to: Vec3) -> (Ray, f32) {
    let origin = offset_ray_origin(from, n_from, to.p - from.p);
    let target = offset_ray_origin(to, n_to, origin - to.p);
    (Ray::new(origin, target - origin), 1.0 - SHADOW_EPSILON)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_is_valid_equals_componentwise_definition() {
        // Every placement of a non-finite or zero value in origin and direction, against the
        // definition written out per component.
        let pool = [
            0.0,
            -0.0,
            1.0,
            -3.5,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            1e-40,
        ];
        let n = pool.len();
        for k in 0..n.pow(3) * 4 {
            let d = Vec3::new(pool[k % n], pool[k / n % n], pool[k / (n * n) % n]);
            let o = match k / n.pow(3) {
                0 => Vec3::ZERO,
                1 => Vec3::new(f32::NAN, 0.0, 0.0),
                2 => Vec3::new(0.0, 0.0, f32::INFINITY),
                _ => Vec3::new(1.0, -2.0, 1e30),
            };
            let want = [o.x, o.y, o.z, d.x, d.y, d.z].iter().all(|c| c.is_finite())
                && (d.x != 0.0 || d.y != 0.0 || d.z != 0.0);
            assert_eq!(Ray::new(o, d).is_valid(), want, "{o:?} {d:?}");
        }
    }

    #[test]
    fn offset_ray_origin_leaves_error_box_on_the_side_of_w() {
        let pi = PointErr {
            p: Vec3::new(1.0, 2.0, 3.0),
            err: Vec3::splat(1e-3),
        };
        let n = Vec3::new(0.0, 0.0, 1.0);
        let up = offset_ray_origin(pi, n, Vec3::new(0.3, 0.0, 1.0));
        let down = offset_ray_origin(pi, n, Vec3::new(0.3, 0.0, -1.0));
        // The offset is |n|·err = 1e-3 along z, then one more float outward.
        assert!(up.z > pi.p.z + pi.err.z);
        assert!(down.z < pi.p.z - pi.err.z);
        // Components along which the normal has no extent are untouched.
        assert_eq!((up.x, up.y), (pi.p.x, pi.p.y));
    }

    #[test]
    fn spawn_ray_to_ends_short_of_the_target() {
        let pi = PointErr {
            p: Vec3::ZERO,
            err: Vec3::splat(1e-6),
        };
        let (ray, t_max) = spawn_ray_to(pi, Vec3::Y, Vec3::new(0.0, 5.0, 0.0));
        let end = ray.at(t_max);
        assert!(end.y < 5.0 && end.y > 4.99);
    }
}
