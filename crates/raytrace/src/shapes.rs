//! Analytic shapes: sphere, plane, parallelogram ("rectangle"/quad), disk and axis-aligned
//! box, each with a hit point that carries its rounding-error bound.
//!
//! - **Sphere**: the course's quadratic `t²(v·v) + 2t(p·v) + (p·p − 1) = 0`, solved in the
//!   stable form of Ray Tracing Gems ch. 7 (Haines, Günther, Akenine-Möller) as pbrt-v4
//!   `Sphere::BasicIntersect` does: the discriminant from the distance `ℓ` of the centre to
//!   the ray *line*, `Δ = 4a·(r − ℓ)(r + ℓ)` (no `b² − 4ac` cancellation, which loses every
//!   digit once the origin is ~10⁴ radii away), `q = −½(b + sign(b)√Δ)`, `t₀ = c/q`,
//!   `t₁ = q/a`. The hit point is re-projected onto the sphere, and its error is then
//!   `γ₅·|p − centre|` plus the rounding of adding the centre back.
//! - **Plane, parallelogram, disk**: one planar routine over `p0 + u·e1 + v·e2` (the plane is
//!   *defined* by these three vectors, the normal is `e1 × e2` normalised); the hit point is
//!   rebuilt from `(u, v)`, so its error `γ₅·(|p0| + |u·e1| + |v·e2|)` does not grow with the
//!   distance travelled. Domains: unbounded, `u, v ∈ [0, 1]`, or `u² + v² ≤ 1`.
//! - **Box**: slabs; the hit coordinate on the face axis is set to the face value exactly,
//!   so the error along the normal is zero.
//!
//! Every routine rejects hits whose `t` is within its own rounding-error bound of zero (the
//! triangle's `Δt`, here derived for each shape), never a fixed epsilon.

use glam::{Vec2, Vec3};
use infographe_math::float::{gamma, next_down, next_up};
use infographe_math::geometry::{cross, orthonormal_basis};

use crate::error::RaytraceError;
use crate::ray::{PointErr, Ray, SurfaceHit};

/// An analytic shape (a closed set; `match` dispatch, pbrt `shape.h` style).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A sphere.
    Sphere(Sphere),
    /// An infinite plane, parallelogram or disk.
    Planar(Planar),
    /// An axis-aligned box.
    Cuboid(Cuboid),
}

impl Shape {
    /// The closest hit on `(0, t_max)`.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        match self {
            Shape::Sphere(s) => s.intersect(ray, t_max),
            Shape::Planar(p) => p.intersect(ray, t_max),
            Shape::Cuboid(b) => b.intersect(ray, t_max),
        }
    }

    /// A conservative bounding box `(min, max)`; infinite planes have infinite bounds.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        match self {
            Shape::Sphere(s) => s.bounds(),
            Shape::Planar(p) => p.bounds(),
            Shape::Cuboid(b) => (b.min, b.max),
        }
    }
}

/// A sphere of centre `center` and radius `radius > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (positive).
    pub radius: f32,
}

impl Sphere {
    /// A sphere; zero, negative or non-finite radii and non-finite centres are errors.
    pub fn new(center: Vec3, radius: f32) -> Result<Self, RaytraceError> {
        if !center.is_finite() || !radius.is_finite() {
            return Err(RaytraceError::NonFinite("sphere"));
        }
        if radius <= 0.0 {
            return Err(RaytraceError::Degenerate("sphere radius must be positive"));
        }
        Ok(Self { center, radius })
    }

    /// Bounds rounded outward.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let r = Vec3::splat(self.radius);
        let (lo, hi) = (self.center - r, self.center + r);
        (
            lo.to_array().map(next_down).into(),
            hi.to_array().map(next_up).into(),
        )
    }

    /// The two roots `t₀ ≤ t₁` of the stable form, with an error bound on each
    /// (`None` when the ray line misses the sphere).
    pub fn roots(&self, ray: &Ray) -> Option<(f32, f32, f32)> {
        let oi = ray.origin - self.center;
        let d = ray.direction;
        let r = self.radius;
        let a = d.length_squared();
        let b = 2.0 * d.dot(oi);
        let c = oi.length_squared() - r * r;
        // The centre's distance to the ray line, from the foot of the perpendicular.
        let v = oi - (b / (2.0 * a)) * d;
        let len = v.length();
        let disc = 4.0 * a * (r + len) * (r - len);
        if disc.is_nan() || disc < 0.0 {
            return None;
        }
        let root = disc.sqrt();
        let q = if b < 0.0 {
            -0.5 * (b - root)
        } else {
            -0.5 * (b + root)
        };
        let (mut t0, mut t1) = (q / a, c / q);
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        // Error bound on t: the origin offset |oi| and radius enter c and v with a few
        // roundings each; along the ray this moves a root by at most ~γ₆·(|oi| + r)/|d|.
        let t_err = gamma(6) * (oi.length() + r) / a.sqrt();
        Some((t0, t1, t_err))
    }

    /// The closest hit on `(0, t_max)`, with the point re-projected onto the sphere.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let (t0, t1, t_err) = self.roots(ray)?;
        let t = if t0 > t_err {
            t0
        } else if t1 > t_err {
            t1
        } else {
            return None;
        };
        if t.is_nan() || t >= t_max {
            return None;
        }
        // Re-project onto the surface: the direction of the local point is accurate, its
        // length is set back to r.
        let local = ray.origin - self.center + t * ray.direction;
        let len = local.length();
        if len == 0.0 {
            return None;
        }
        let local = local * (self.radius / len);
        let p = self.center + local;
        let err = gamma(5) * local.abs() + gamma(1) * p.abs();
        let n = local / self.radius;
        let n = n.normalize();
        let phi = n.z.atan2(n.x);
        let uv = Vec2::new(
            (phi / std::f32::consts::TAU).rem_euclid(1.0),
            n.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI,
        );
        Some(SurfaceHit {
            t,
            point: PointErr { p, err },
            normal: n,
            shading_normal: n,
            uv,
            barycentric: Vec3::ZERO,
            primitive: 0,
            instance: 0,
        })
    }
}

/// Which part of the plane `p0 + u·e1 + v·e2` is the shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanarDomain {
    /// All `(u, v)`: an infinite plane.
    Plane,
    /// `u, v ∈ [0, 1]`: a parallelogram (a rectangle when `e1 ⊥ e2`).
    Parallelogram,
    /// `u² + v² ≤ 1` with `p0` the centre: a disk (an ellipse when `|e1| ≠ |e2|`).
    Disk,
}

/// A planar shape `p0 + u·e1 + v·e2` over a [`PlanarDomain`]; normal `normalize(e1 × e2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planar {
    /// Origin of the parametrisation (a corner of the parallelogram, the centre of the disk).
    pub p0: Vec3,
    /// First edge / axis.
    pub e1: Vec3,
    /// Second edge / axis.
    pub e2: Vec3,
    /// Which part of the plane.
    pub domain: PlanarDomain,
    /// `normalize(e1 × e2)`.
    pub normal: Vec3,
    /// `e1 × e2` (unnormalised), for solving `(u, v)`.
    n_raw: Vec3,
    /// `1/|e1 × e2|²`.
    inv_n2: f32,
}

impl Planar {
    /// The general constructor; `e1 ∥ e2` (zero area) is an error.
    pub fn new(p0: Vec3, e1: Vec3, e2: Vec3, domain: PlanarDomain) -> Result<Self, RaytraceError> {
        if !(p0.is_finite() && e1.is_finite() && e2.is_finite()) {
            return Err(RaytraceError::NonFinite("planar shape"));
        }
        let n_raw = cross(e1, e2);
        let n2 = n_raw.length_squared();
        if n2.is_nan() || n2 <= 0.0 || !n2.is_finite() {
            return Err(RaytraceError::Degenerate(
                "planar shape with parallel or zero edges",
            ));
        }
        Ok(Self {
            p0,
            e1,
            e2,
            domain,
            normal: n_raw.normalize(),
            n_raw,
            inv_n2: 1.0 / n2,
        })
    }

    /// The infinite plane through `point` with normal `normal` (any length); its in-plane
    /// axes come from the branchless orthonormal basis, so its normal is `normal` to ~1 ulp.
    pub fn plane(point: Vec3, normal: Vec3) -> Result<Self, RaytraceError> {
        let n = normal
            .try_normalize()
            .ok_or(RaytraceError::Degenerate("plane normal"))?;
        let (b1, b2) = orthonormal_basis(n);
        Self::new(point, b1, b2, PlanarDomain::Plane)
    }

    /// The parallelogram with corner `corner` and edges `e1`, `e2` (the course's
    /// "rectangle" when they are perpendicular).
    pub fn quad(corner: Vec3, e1: Vec3, e2: Vec3) -> Result<Self, RaytraceError> {
        Self::new(corner, e1, e2, PlanarDomain::Parallelogram)
    }

    /// The disk of centre `center`, normal `normal` and radius `radius`.
    pub fn disk(center: Vec3, normal: Vec3, radius: f32) -> Result<Self, RaytraceError> {
        if radius.is_nan() || radius <= 0.0 || !radius.is_finite() {
            return Err(RaytraceError::Degenerate("disk radius must be positive"));
        }
        let n = normal
            .try_normalize()
            .ok_or(RaytraceError::Degenerate("disk normal"))?;
        let (b1, b2) = orthonormal_basis(n);
        Self::new(center, radius * b1, radius * b2, PlanarDomain::Disk)
    }

    /// Conservative bounds (infinite for the plane).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let corners: [Vec3; 4] = match self.domain {
            PlanarDomain::Plane => return (Vec3::NEG_INFINITY, Vec3::INFINITY),
            PlanarDomain::Parallelogram => [
                self.p0,
                self.p0 + self.e1,
                self.p0 + self.e2,
                self.p0 + self.e1 + self.e2,
            ],
            PlanarDomain::Disk => [
                self.p0 - self.e1 - self.e2,
                self.p0 + self.e1 - self.e2,
                self.p0 - self.e1 + self.e2,
                self.p0 + self.e1 + self.e2,
            ],
        };
        let (mut lo, mut hi) = (corners[0], corners[0]);
        for c in &corners[1..] {
            lo = lo.min(*c);
            hi = hi.max(*c);
        }
        // Two roundings per corner coordinate: widen by their bound, then by one float.
        let pad = gamma(2) * (self.p0.abs() + self.e1.abs() + self.e2.abs());
        (
            (lo - pad).to_array().map(next_down).into(),
            (hi + pad).to_array().map(next_up).into(),
        )
    }

    /// The closest hit on `(0, t_max)`.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let n = self.normal;
        let denom = ray.direction.dot(n);
        if denom == 0.0 || !denom.is_finite() {
            return None;
        }
        let to_plane = self.p0 - ray.origin;
        let num = to_plane.dot(n);
        let t = num / denom;
        // The numerator's rounding error (subtraction, three products, two sums) bounds how
        // far from zero a t of uncertain sign can be.
        let t_err = gamma(5) * to_plane.abs().dot(n.abs()) / denom.abs();
        if !(t > t_err && t < t_max) {
            return None;
        }
        // Solve (u, v) for the point o + t·d − p0 = u·e1 + v·e2 with cross products.
        let q = ray.origin + t * ray.direction - self.p0;
        let u = cross(q, self.e2).dot(self.n_raw) * self.inv_n2;
        let v = cross(self.e1, q).dot(self.n_raw) * self.inv_n2;
        let inside = match self.domain {
            PlanarDomain::Plane => true,
            PlanarDomain::Parallelogram => (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v),
            PlanarDomain::Disk => u * u + v * v <= 1.0,
        };
        if !inside {
            return None;
        }
        // Rebuilt from (u, v): the point lies on the plane up to a few roundings of
        // p0 + u·e1 + v·e2, whatever t was.
        let (ue, ve) = (u * self.e1, v * self.e2);
        let p = self.p0 + ue + ve;
        let err = gamma(5) * (self.p0.abs() + ue.abs() + ve.abs());
        Some(SurfaceHit {
            t,
            point: PointErr { p, err },
            normal: n,
            shading_normal: n,
            uv: Vec2::new(u, v),
            barycentric: Vec3::ZERO,
            primitive: 0,
            instance: 0,
        })
    }
}

/// An axis-aligned box `[min, max]` (rotate it with an instance transform).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cuboid {
    /// Minimum corner.
    pub min: Vec3,
    /// Maximum corner.
    pub max: Vec3,
}

impl Cuboid {
    /// A box; `min` must be strictly below `max` on every axis.
    pub fn new(min: Vec3, max: Vec3) -> Result<Self, RaytraceError> {
        if !(min.is_finite() && max.is_finite()) {
            return Err(RaytraceError::NonFinite("box"));
        }
        if !min.cmplt(max).all() {
            return Err(RaytraceError::Degenerate(
                "box needs min < max on every axis",
            ));
        }
        Ok(Self { min, max })
    }

    /// The closest hit on `(0, t_max)`: the entry face from outside, the exit face from
    /// inside.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let (o, d) = (ray.origin, ray.direction);
        let (mut t_near, mut t_far) = (f32::NEG_INFINITY, f32::INFINITY);
        let (mut near_axis, mut far_axis) = (0usize, 0usize);
        for i in 0..3 {
            if d[i] == 0.0 {
                // Parallel to the slab: inside it for all t or never. The boundary counts as
                // inside (closed box).
                if o[i] < self.min[i] || o[i] > self.max[i] {
                    return None;
                }
                continue;
            }
            // The signs of (face − o) are exact, so t has the right sign on every face.
            let (mut ta, mut tb) = ((self.min[i] - o[i]) / d[i], (self.max[i] - o[i]) / d[i]);
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            if ta > t_near {
                t_near = ta;
                near_axis = i;
            }
            if tb < t_far {
                t_far = tb;
                far_axis = i;
            }
        }
        if t_near > t_far {
            return None;
        }
        let (t, axis) = if t_near > 0.0 {
            (t_near, near_axis)
        } else if t_far > 0.0 {
            (t_far, far_axis)
        } else {
            return None;
        };
        if t.is_nan() || t >= t_max {
            return None;
        }
        let mut p = ray.at(t);
        // Which face: the one of `axis` the point lies on (entry faces oppose d, exit faces
        // follow it).
        let entering = t == t_near && t_near > 0.0;
        let positive_face = (d[axis] < 0.0) == entering;
        p[axis] = if positive_face {
            self.max[axis]
        } else {
            self.min[axis]
        };
        let mut err = gamma(3) * (o.abs() + (t * d).abs());
        err[axis] = 0.0;
        let mut n = Vec3::ZERO;
        n[axis] = if positive_face { 1.0 } else { -1.0 };
        let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
        let ext = self.max - self.min;
        let uv = Vec2::new(
            (p[a1] - self.min[a1]) / ext[a1],
            (p[a2] - self.min[a2]) / ext[a2],
        );
        Some(SurfaceHit {
            t,
            point: PointErr { p, err },
            normal: n,
            shading_normal: n,
            uv,
            barycentric: Vec3::ZERO,
            primitive: axis as u32 * 2 + u32::from(positive_face),
            instance: 0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::SplitMix;
    use glam::DVec3;
    use infographe_math::float::ulp;

    #[test]
    fn sphere_rejects_bad_radius() {
        assert!(Sphere::new(Vec3::ZERO, 0.0).is_err());
        assert!(Sphere::new(Vec3::ZERO, -1.0).is_err());
        assert!(Sphere::new(Vec3::ZERO, f32::NAN).is_err());
        assert!(Sphere::new(Vec3::new(f32::INFINITY, 0.0, 0.0), 1.0).is_err());
    }

    #[test]
    fn sphere_hits_front_then_back_from_inside() {
        let s = Sphere::new(Vec3::new(0.0, 0.0, -5.0), 1.0).unwrap();
        let h = s
            .intersect(&Ray::new(Vec3::ZERO, Vec3::NEG_Z), f32::INFINITY)
            .unwrap();
        assert_eq!(h.t, 4.0);
        assert_eq!(h.normal, Vec3::Z);
        let inside = s.intersect(&Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::X), f32::INFINITY);
        assert_eq!(inside.unwrap().t, 1.0);
    }

    /// The exact (f64) distance from the sphere centre to the ray line, and the textbook
    /// `b² − 4ac` root for comparison.
    fn line_distance_f64(o: Vec3, d: Vec3, c: Vec3) -> f64 {
        let (o, d, c) = (o.as_dvec3(), d.as_dvec3(), c.as_dvec3());
        let oc = o - c;
        (oc - d * (oc.dot(d) / d.dot(d))).length()
    }

    #[test]
    fn sphere_far_origins_hit_error_within_ulps_of_origin() {
        // Origins 1.0001·r … 1e5·r from a unit-radius sphere at a non-trivial centre,
        // directions of length 1e-3 … 1e3 aimed at random points inside the disk of radius
        // 0.9 r seen from the origin (a clear hit). The unprojected point o + t·d then lies
        // within a few ulp(|o − c|) of the sphere: the stable form only pays for the rounding
        // of o + t·d, which is ~ulp(|o|). Measured max: 2.8 ulps over this sweep; bound 8.
        let mut rng = SplitMix::new(7);
        let c = Vec3::new(0.3, -0.2, 0.1);
        let r = 1.0f32;
        let s = Sphere::new(c, r).unwrap();
        let mut worst = 0.0f64;
        let mut textbook_worst = 0.0f64;
        for &dist in &[1.0001f32, 1.01, 2.0, 10.0, 1e2, 1e3, 1e4, 1e5] {
            for &dlen in &[1e-3f32, 1.0, 1e3] {
                for _ in 0..200 {
                    let dir_o = rng.unit_vector();
                    let o = c + dist * r * dir_o;
                    // A target inside the central disk.
                    let (b1, b2) = orthonormal_basis(-dir_o);
                    let (a, rad) = (
                        rng.f32() * std::f32::consts::TAU,
                        0.9 * r * rng.f32().sqrt(),
                    );
                    let target = c + rad * (a.cos() * b1 + a.sin() * b2);
                    let d = (target - o).normalize() * dlen;
                    let ray = Ray::new(o, d);
                    let (t0, _, _) = s.roots(&ray).expect("clear hit must hit");
                    let p = (o.as_dvec3() + f64::from(t0) * d.as_dvec3()) - c.as_dvec3();
                    let scale = f64::from(ulp((o - c).length()));
                    worst = worst.max((p.length() - f64::from(r)).abs() / scale);
                    // The textbook root, b² − 4ac in f32.
                    let oc = o - c;
                    let (qa, qb, qc) = (d.dot(d), 2.0 * d.dot(oc), oc.dot(oc) - r * r);
                    let disc = qb * qb - 4.0 * qa * qc;
                    let tt = (-qb - disc.max(0.0).sqrt()) / (2.0 * qa);
                    let pt = o.as_dvec3() + f64::from(tt) * d.as_dvec3() - c.as_dvec3();
                    textbook_worst = textbook_worst.max((pt.length() - f64::from(r)).abs() / scale);
                }
            }
        }
        assert!(worst < 8.0, "stable form radial error {worst} ulps");
        // The textbook form is far worse at 1e5 radii (measured 6.8e3 ulps): the comparison
        // the stable form exists for.
        assert!(
            textbook_worst > 100.0 * worst,
            "textbook {textbook_worst} vs stable {worst}"
        );
    }

    #[test]
    fn sphere_far_origins_no_false_grazing_hits() {
        // Rays whose exact line distance to the centre exceeds r by more than the error of the
        // computed distance (a few ulp(|o − c|), the rounding of oi − (b/2a)·d) must miss;
        // those inside r by as much must hit.
        let mut rng = SplitMix::new(11);
        let c = Vec3::new(-0.4, 0.7, 0.2);
        let s = Sphere::new(c, 1.0).unwrap();
        let (mut false_hits, mut false_misses, mut checked) = (0, 0, 0);
        for &dist in &[2.0f32, 1e2, 1e4, 1e5] {
            for _ in 0..2000 {
                let dir_o = rng.unit_vector();
                let o = c + dist * dir_o;
                let (b1, _) = orthonormal_basis(-dir_o);
                let target = c + (0.5 + rng.f32()) * b1;
                let d = target - o;
                let ld = line_distance_f64(o, d, c);
                let margin = 8.0 * f64::from(ulp((o - c).length()));
                let hit = s.intersect(&Ray::new(o, d), f32::INFINITY).is_some();
                if ld > 1.0 + margin {
                    checked += 1;
                    false_hits += usize::from(hit);
                } else if ld < 1.0 - margin {
                    checked += 1;
                    false_misses += usize::from(!hit);
                }
            }
        }
        assert!(checked > 4000);
        assert_eq!((false_hits, false_misses), (0, 0));
    }

    #[test]
    fn sphere_reprojected_point_within_error_bound() {
        let mut rng = SplitMix::new(3);
        for _ in 0..2000 {
            let c = rng.vector(1e3);
            let r = rng.log_uniform(1e-2, 1e2);
            let s = Sphere::new(c, r).unwrap();
            let o = c + r * rng.log_uniform(1.5, 1e3) * rng.unit_vector();
            let d = (c + 0.5 * r * rng.unit_vector() - o) * rng.log_uniform(1e-2, 1e2);
            let Some(h) = s.intersect(&Ray::new(o, d), f32::INFINITY) else {
                panic!("clear hit missed")
            };
            // Distance from the exact sphere, in f64, against the bound projected on n.
            let dist = ((h.point.p.as_dvec3() - c.as_dvec3()).length() - f64::from(r)).abs();
            let bound = f64::from(h.normal.abs().dot(h.point.err)) + f64::from(ulp(r));
            assert!(dist <= bound, "dist {dist} > bound {bound}");
        }
    }

    #[test]
    fn planar_quad_disk_plane_hits_and_domains() {
        let q = Planar::quad(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
        let h = q
            .intersect(&Ray::new(Vec3::new(0.25, 0.75, 2.0), Vec3::NEG_Z), 10.0)
            .unwrap();
        assert_eq!((h.t, h.uv), (2.0, Vec2::new(0.25, 0.75)));
        assert_eq!(h.normal, Vec3::Z);
        assert!(
            q.intersect(&Ray::new(Vec3::new(1.25, 0.5, 2.0), Vec3::NEG_Z), 10.0)
                .is_none()
        );
        let d = Planar::disk(Vec3::ZERO, Vec3::Z, 1.0).unwrap();
        assert!(
            d.intersect(&Ray::new(Vec3::new(0.7, 0.7, 1.0), Vec3::NEG_Z), 10.0)
                .is_some()
        );
        assert!(
            d.intersect(&Ray::new(Vec3::new(0.72, 0.72, 1.0), Vec3::NEG_Z), 10.0)
                .is_none()
        );
        let p = Planar::plane(Vec3::new(0.0, -1.0, 0.0), Vec3::Y).unwrap();
        let h = p
            .intersect(&Ray::new(Vec3::new(1e3, 0.0, -7e2), Vec3::NEG_Y), 10.0)
            .unwrap();
        assert_eq!(h.t, 1.0);
        assert!(Planar::quad(Vec3::ZERO, Vec3::X, 2.0 * Vec3::X).is_err());
        assert!(Planar::disk(Vec3::ZERO, Vec3::Z, 0.0).is_err());
        assert!(Planar::plane(Vec3::ZERO, Vec3::ZERO).is_err());
    }

    #[test]
    fn cuboid_entry_and_exit_faces() {
        let b = Cuboid::new(Vec3::splat(-1.0), Vec3::splat(1.0)).unwrap();
        let h = b
            .intersect(&Ray::new(Vec3::new(0.2, 0.3, 5.0), Vec3::NEG_Z), 100.0)
            .unwrap();
        assert_eq!(
            (h.t, h.normal, h.point.p.z, h.point.err.z),
            (4.0, Vec3::Z, 1.0, 0.0)
        );
        let h = b.intersect(&Ray::new(Vec3::ZERO, Vec3::X), 100.0).unwrap();
        assert_eq!((h.t, h.normal), (1.0, Vec3::X));
        assert!(
            b.intersect(&Ray::new(Vec3::new(2.0, 0.0, 0.0), Vec3::X), 100.0)
                .is_none()
        );
        assert!(Cuboid::new(Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0)).is_err());
    }

    #[test]
    fn shapes_spawned_rays_do_not_rehit() {
        // Every analytic shape, random scales 10^±4: 200 hit points, 50 spawned rays each on
        // both sides of the surface; 0 self-hits at the origin (t within the box's size of 0).
        let mut rng = SplitMix::new(5);
        let mut self_hits = 0;
        let mut spawned = 0;
        for _ in 0..200 {
            let scale = rng.log_uniform(1e-4, 1e4);
            let c = rng.vector(1e4 * scale.min(1.0) + scale);
            let shapes = [
                Shape::Sphere(Sphere::new(c, scale).unwrap()),
                Shape::Planar(
                    Planar::quad(c, scale * rng.unit_vector(), scale * rng.unit_vector()).unwrap(),
                ),
                Shape::Planar(Planar::disk(c, rng.unit_vector(), scale).unwrap()),
                Shape::Planar(Planar::plane(c, rng.unit_vector()).unwrap()),
                Shape::Cuboid(Cuboid::new(c - Vec3::splat(scale), c + Vec3::splat(scale)).unwrap()),
            ];
            for shape in shapes {
                let (lo, hi) = shape.bounds();
                let centre = if lo.is_finite() && hi.is_finite() {
                    0.5 * (lo + hi)
                } else {
                    c
                };
                let o = centre + 3.0 * scale * rng.unit_vector();
                let aim = centre + 0.3 * scale * rng.unit_vector();
                let Some(h) = shape.intersect(&Ray::new(o, aim - o), f32::INFINITY) else {
                    continue;
                };
                for _ in 0..50 {
                    let w = rng.unit_vector();
                    let r = h.spawn_ray(w);
                    spawned += 1;
                    // A re-hit of the same surface point: within a tiny fraction of the
                    // shape's size of the origin.
                    if let Some(h2) = shape.intersect(&r, f32::INFINITY) {
                        let dist = f64::from((h2.point.p - h.point.p).length());
                        if dist < 1e-3 * f64::from(scale) {
                            self_hits += 1;
                        }
                    }
                }
            }
        }
        assert!(spawned > 30_000, "{spawned}");
        assert_eq!(self_hits, 0);
        let _ = DVec3::ZERO;
    }
}
