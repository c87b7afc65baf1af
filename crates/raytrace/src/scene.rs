//! Scenes: geometries (meshes with their BVH, analytic shapes), instances placing them with
//! transforms, and a top-level BVH over the instances.
//!
//! An instance with a transform `M = [L | t]` (render from object) intersects in object
//! space: the ray becomes `(M⁻¹o, L⁻¹d)`, *not* renormalised, so `t` is shared by both spaces.
//! The object-space origin carries the error `γ₃·(|L⁻¹|·|o| + |t⁻¹|)` of that transform; as
//! pbrt-v4's `Transform::ApplyInverse(Ray, tMax)` does, the origin is advanced along the ray
//! by the part of that error along `d` (`Δt = (|d|·err)/|d|²`) and `t` is handed back
//! with `Δt` added. Back in world space the hit point is `M·p` with the bound
//! `(1+γ₃)|L|·err_obj + γ₃(|L||p| + |t|)`, **plus the error the next ray's trip back into
//! object space will add** (`|L|·γ₃(|L⁻¹||p_w| + |t⁻¹|)`), so that the spawned ray's offset
//! covers the whole round trip. Normals map by the inverse transpose `L⁻ᵀ`, which keeps them
//! perpendicular under non-uniform scale and outward under reflections.

use glam::{DMat4, Mat3, Vec3};
use infographe_math::affine::affine_inverse_f64;
use infographe_math::float::{gamma, next_down, next_up};
use infographe_math::transform::Transform;

use crate::bvh::{BuildQuality, Bvh, SlabRay, closer};
use crate::error::RaytraceError;
use crate::mesh::MeshGeometry;
use crate::ray::{PointErr, Ray, SurfaceHit};
use crate::shapes::Shape;

/// A geometry that instances refer to.
#[derive(Debug, Clone)]
pub enum Geometry {
    /// A triangle mesh with its BVH.
    Mesh(MeshGeometry),
    /// An analytic shape.
    Shape(Shape),
}

impl Geometry {
    /// Closest hit in the geometry's own space.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        match self {
            Geometry::Mesh(m) => m.intersect(ray, t_max),
            Geometry::Shape(s) => s.intersect(ray, t_max),
        }
    }

    /// Any hit in the geometry's own space.
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        match self {
            Geometry::Mesh(m) => m.occluded(ray, t_max),
            Geometry::Shape(s) => s.intersect(ray, t_max).is_some(),
        }
    }

    /// Conservative bounds (`None` for an empty mesh).
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        match self {
            Geometry::Mesh(m) => m.bounds(),
            Geometry::Shape(s) => Some(s.bounds()),
        }
    }
}

/// The affine maps of an instance, in both directions, with the normal matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstanceTransform {
    /// `L` of render-from-object.
    pub linear: Mat3,
    /// `t` of render-from-object.
    pub translation: Vec3,
    /// `L⁻¹`.
    pub inv_linear: Mat3,
    /// `−L⁻¹t`.
    pub inv_translation: Vec3,
    /// `L⁻ᵀ`, for normals.
    pub normal: Mat3,
}

impl InstanceTransform {
    /// From an affine render-from-object matrix, inverted in f64.
    ///
    /// # Errors
    /// [`RaytraceError::NonFinite`] for NaN/∞ entries, [`RaytraceError::SingularTransform`]
    /// when the matrix is not affine, singular or too ill-conditioned to invert.
    pub fn from_matrix(render_from_object: DMat4) -> Result<Self, RaytraceError> {
        if !render_from_object.is_finite() {
            return Err(RaytraceError::NonFinite("instance transform"));
        }
        let inv = affine_inverse_f64(render_from_object)
            .map_err(|_| RaytraceError::SingularTransform)?
            .matrix;
        Self::from_pair(render_from_object, inv)
    }

    /// From a transform in the course's notation, with its closed-form inverse
    /// (`Tr⁻¹ = Tr(−t)`, `Rot⁻¹ = Rotᵀ`, `Scale⁻¹ = Scale(1/s)`, `(AB)⁻¹ = B⁻¹A⁻¹`).
    ///
    /// # Errors
    /// As [`InstanceTransform::from_matrix`], and for transforms without an inverse.
    pub fn from_transform(t: &Transform) -> Result<Self, RaytraceError> {
        let inv = t.inverse().map_err(|_| RaytraceError::SingularTransform)?;
        Self::from_pair(t.to_dmat4(), inv.to_dmat4())
    }

    fn from_pair(m: DMat4, inv: DMat4) -> Result<Self, RaytraceError> {
        let (m, inv) = (m.as_mat4(), inv.as_mat4());
        if !(m.is_finite() && inv.is_finite()) {
            return Err(RaytraceError::SingularTransform);
        }
        let linear = Mat3::from_mat4(m);
        let inv_linear = Mat3::from_mat4(inv);
        Ok(Self {
            linear,
            translation: m.w_axis.truncate(),
            inv_linear,
            inv_translation: inv.w_axis.truncate(),
            normal: inv_linear.transpose(),
        })
    }

    /// `M·p` and its rounding bound `γ₃(|L||p| + |t|)`.
    fn point_to_render(&self, p: Vec3) -> (Vec3, Vec3) {
        let q = self.linear * p + self.translation;
        let err = gamma(3) * (abs3(&self.linear) * p.abs() + self.translation.abs());
        (q, err)
    }

    /// `M⁻¹·p` and its rounding bound.
    fn point_to_object(&self, p: Vec3) -> (Vec3, Vec3) {
        let q = self.inv_linear * p + self.inv_translation;
        let err = gamma(3) * (abs3(&self.inv_linear) * p.abs() + self.inv_translation.abs());
        (q, err)
    }

    /// Conservative render-space bounds of the object-space box `[lo, hi]`.
    fn bounds_to_render(&self, lo: Vec3, hi: Vec3) -> (Vec3, Vec3) {
        let (mut bl, mut bh) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for k in 0..8 {
            let c = Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let (q, e) = self.point_to_render(c);
            bl = bl.min(q - e);
            bh = bh.max(q + e);
        }
        (
            bl.to_array().map(next_down).into(),
            bh.to_array().map(next_up).into(),
        )
    }
}

/// `|A|` entrywise.
fn abs3(m: &Mat3) -> Mat3 {
    Mat3::from_cols(m.x_axis.abs(), m.y_axis.abs(), m.z_axis.abs())
}

/// One placement of a geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instance {
    /// Index into [`Scene::geometries`].
    pub geometry: u32,
    /// `None` for geometry already in render space.
    pub transform: Option<InstanceTransform>,
    /// A user tag (material index, light index, ...), handed back through [`Scene::instance`].
    pub material: u32,
}

/// Geometries, their instances and the top-level BVH.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// The geometries.
    pub geometries: Vec<Geometry>,
    /// The instances.
    pub instances: Vec<Instance>,
    tlas: Bvh,
    /// Instances with infinite bounds (planes), tested outside the BVH.
    unbounded: Vec<u32>,
}

impl Scene {
    /// An empty scene.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a geometry and returns its index.
    pub fn add_geometry(&mut self, g: Geometry) -> u32 {
        self.geometries.push(g);
        (self.geometries.len() - 1) as u32
    }

    /// Adds an instance and returns its index; the top-level BVH is rebuilt by
    /// [`Scene::commit`].
    ///
    /// # Errors
    /// [`RaytraceError::InvalidMesh`] for an unknown geometry index.
    pub fn add_instance(
        &mut self,
        geometry: u32,
        transform: Option<InstanceTransform>,
        material: u32,
    ) -> Result<u32, RaytraceError> {
        if geometry as usize >= self.geometries.len() {
            return Err(RaytraceError::InvalidMesh(format!(
                "no geometry {geometry}"
            )));
        }
        self.instances.push(Instance {
            geometry,
            transform,
            material,
        });
        Ok((self.instances.len() - 1) as u32)
    }

    /// Builds the top-level BVH; call after adding instances, before tracing.
    pub fn commit(&mut self) {
        let mut bounds = Vec::new();
        let mut ids = Vec::new();
        self.unbounded.clear();
        for (i, inst) in self.instances.iter().enumerate() {
            let Some((lo, hi)) = self.geometries[inst.geometry as usize].bounds() else {
                continue;
            };
            let (lo, hi) = match &inst.transform {
                Some(x) if lo.is_finite() && hi.is_finite() => x.bounds_to_render(lo, hi),
                _ => (lo, hi),
            };
            if lo.is_finite() && hi.is_finite() {
                bounds.push((lo, hi));
                ids.push(i as u32);
            } else {
                self.unbounded.push(i as u32);
            }
        }
        let mut tlas = Bvh::build(&bounds, BuildQuality::Medium);
        for p in &mut tlas.primitives {
            *p = ids[*p as usize];
        }
        self.tlas = tlas;
    }

    /// The instance a hit belongs to.
    pub fn instance(&self, hit: &SurfaceHit) -> &Instance {
        &self.instances[hit.instance as usize]
    }

    /// The closest hit of one instance, in render space.
    pub fn intersect_instance(&self, index: u32, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let inst = &self.instances[index as usize];
        let g = &self.geometries[inst.geometry as usize];
        let Some(x) = &inst.transform else {
            return g.intersect(ray, t_max).map(|mut h| {
                h.instance = index;
                h
            });
        };
        let (o_obj, o_err) = x.point_to_object(ray.origin);
        let d_obj = x.inv_linear * ray.direction;
        let len2 = d_obj.length_squared();
        if len2 == 0.0 || !len2.is_finite() {
            return None;
        }
        let dt = d_obj.abs().dot(o_err) / len2;
        let obj_ray = Ray::new(o_obj + dt * d_obj, d_obj);
        let mut h = g.intersect(&obj_ray, t_max - dt)?;
        h.t += dt;
        let (p, e_round) = x.point_to_render(h.point.p);
        // Error carried from object space, plus the rounding just done, plus what the next
        // trip into object space will add (see the module docs).
        let carried = (1.0 + gamma(3)) * (abs3(&x.linear) * h.point.err);
        let round_trip = abs3(&x.linear)
            * (gamma(3) * (abs3(&x.inv_linear) * p.abs() + x.inv_translation.abs()));
        h.point = PointErr {
            p,
            err: carried + e_round + (1.0 + gamma(3)) * round_trip,
        };
        h.normal = (x.normal * h.normal).normalize();
        h.shading_normal = (x.normal * h.shading_normal).normalize();
        h.instance = index;
        Some(h)
    }

    /// Whether instance `index` blocks the ray on `(0, t_max)`.
    fn occluded_instance(&self, index: u32, ray: &Ray, t_max: f32) -> bool {
        let inst = &self.instances[index as usize];
        let g = &self.geometries[inst.geometry as usize];
        let Some(x) = &inst.transform else {
            return g.occluded(ray, t_max);
        };
        let (o_obj, o_err) = x.point_to_object(ray.origin);
        let d_obj = x.inv_linear * ray.direction;
        let len2 = d_obj.length_squared();
        if len2 == 0.0 || !len2.is_finite() {
            return false;
        }
        let dt = d_obj.abs().dot(o_err) / len2;
        g.occluded(&Ray::new(o_obj + dt * d_obj, d_obj), t_max - dt)
    }

    /// The closest hit over all instances on `(0, t_max]` (ties: smaller instance index).
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        if !ray.is_valid() {
            return None;
        }
        let mut best: Option<SurfaceHit> = None;
        let (mut best_t, mut best_i) = (f32::INFINITY, u32::MAX);
        let mut t_limit = t_max;
        let mut consider = |i: u32, t_lim: &mut f32, best: &mut Option<SurfaceHit>| {
            if let Some(h) = self.intersect_instance(i, ray, *t_lim)
                && closer(h.t, i, best_t, best_i)
            {
                (best_t, best_i) = (h.t, i);
                *t_lim = h.t;
                *best = Some(h);
            }
        };
        for &i in &self.unbounded {
            consider(i, &mut t_limit, &mut best);
        }
        let sr = SlabRay::new(ray.origin, ray.direction);
        self.tlas
            .traverse_closest(&sr, t_limit, |i, t_lim| consider(i, t_lim, &mut best));
        best
    }

    /// `true` when anything blocks the ray on `(0, t_max)`: shadow rays, early exit.
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        if !ray.is_valid() {
            return false;
        }
        if self
            .unbounded
            .iter()
            .any(|&i| self.occluded_instance(i, ray, t_max))
        {
            return true;
        }
        let sr = SlabRay::new(ray.origin, ray.direction);
        self.tlas
            .traverse_any(&sr, t_max, |i| self.occluded_instance(i, ray, t_max))
    }

    /// The closest hit by testing every instance (the reference for the top-level BVH).
    pub fn intersect_brute_force(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let mut best: Option<SurfaceHit> = None;
        for i in 0..self.instances.len() as u32 {
            let lim = best.map_or(t_max, |b| b.t);
            if let Some(h) = self.intersect_instance(i, ray, lim) {
                let (bt, bi) = best.map_or((f32::INFINITY, u32::MAX), |b| (b.t, b.instance));
                if closer(h.t, i, bt, bi) {
                    best = Some(h);
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::TriangleMesh;
    use crate::shapes::{Cuboid, Planar, Sphere};
    use crate::testing::SplitMix;
    use crate::triangle::{TriangleRay, intersect_triangle, triangle_hit_point};
    use glam::{DVec3, Vec3A};

    /// A coordinate ±10^U(−8, 8), pbrt's `GetRandomTriangle` scale.
    fn coord(rng: &mut SplitMix) -> f32 {
        let m = 10f64.powf(-8.0 + 16.0 * rng.f64()) as f32;
        if rng.f32() < 0.5 { -m } else { m }
    }

    #[test]
    fn triangle_reintersect_zero_self_hits() {
        // pbrt TEST(Triangle, Reintersect): triangles with coordinates 10^U(−8,8), a hit point
        // from a ray aimed at a random interior point, 1000 spawned rays in uniform random
        // directions: none may hit the triangle again. 400 triangles here (400k rays).
        let mut rng = SplitMix::new(2024);
        let mut tested = 0;
        for _ in 0..400 {
            let p: [Vec3; 3] = std::array::from_fn(|_| {
                Vec3::new(coord(&mut rng), coord(&mut rng), coord(&mut rng))
            });
            if infographe_math::geometry::cross(p[1] - p[0], p[2] - p[0]) == Vec3::ZERO {
                continue;
            }
            let (a, b) = (rng.f32(), rng.f32());
            let (a, b) = if a + b > 1.0 {
                (1.0 - a, 1.0 - b)
            } else {
                (a, b)
            };
            let target = p[0] + a * (p[1] - p[0]) + b * (p[2] - p[0]);
            let o = Vec3::new(coord(&mut rng), coord(&mut rng), coord(&mut rng));
            let ray = Ray::new(o, target - o);
            let pa = p.map(Vec3A::from);
            let Some(h) =
                intersect_triangle(&TriangleRay::new(&ray), pa[0], pa[1], pa[2], f32::INFINITY)
            else {
                continue;
            };
            let pe = triangle_hit_point(&h, p[0], p[1], p[2]);
            let n = infographe_math::geometry::cross(p[1] - p[0], p[2] - p[0]).normalize();
            for _ in 0..1000 {
                let r = crate::ray::spawn_ray(pe, n, rng.unit_vector());
                let hit =
                    intersect_triangle(&TriangleRay::new(&r), pa[0], pa[1], pa[2], f32::INFINITY);
                assert!(
                    hit.is_none(),
                    "self-hit: tri {p:?}, t = {:?}",
                    hit.map(|h| h.t)
                );
                tested += 1;
            }
        }
        assert!(tested > 200_000, "{tested}");
    }

    /// A random `Tr·Rot·Scale` with per-axis scales 10^U(−4, 4).
    fn random_transform(rng: &mut SplitMix) -> Transform {
        let s = DVec3::new(
            10f64.powf(-4.0 + 8.0 * rng.f64()),
            10f64.powf(-4.0 + 8.0 * rng.f64()),
            10f64.powf(-4.0 + 8.0 * rng.f64()),
        );
        let axis = rng.unit_vector().as_dvec3();
        let t = rng.vector(1e3).as_dvec3();
        Transform::product(vec![
            Transform::tr(t.x, t.y, t.z),
            Transform::rot(360.0 * rng.f64(), axis.x, axis.y, axis.z).unwrap(),
            Transform::scale(s.x, s.y, s.z),
        ])
    }

    #[test]
    fn instance_reintersect_zero_self_hits_under_scales() {
        // Each analytic shape and a triangle, instanced with random Tr·Rot·Scale (scales
        // 10^±4 per axis): 200 hit points × 200 spawned rays per geometry kind.
        let mut rng = SplitMix::new(77);
        let geoms = [
            Geometry::Shape(Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0).unwrap())),
            Geometry::Shape(Shape::Planar(
                Planar::quad(Vec3::splat(-1.0), 2.0 * Vec3::X, 2.0 * Vec3::Y).unwrap(),
            )),
            Geometry::Shape(Shape::Planar(
                Planar::disk(Vec3::ZERO, Vec3::Z, 1.0).unwrap(),
            )),
            Geometry::Shape(Shape::Cuboid(
                Cuboid::new(Vec3::splat(-1.0), Vec3::ONE).unwrap(),
            )),
            Geometry::Mesh(
                MeshGeometry::new(TriangleMesh::new(
                    vec![
                        Vec3::new(-1.0, -1.0, 0.0),
                        Vec3::new(1.0, -1.0, 0.1),
                        Vec3::new(0.0, 1.0, -0.1),
                    ],
                    vec![[0, 1, 2]],
                ))
                .unwrap(),
            ),
        ];
        let (mut self_hits, mut spawned) = (0, 0);
        for g in geoms {
            for _ in 0..200 {
                let mut scene = Scene::new();
                let gi = scene.add_geometry(g.clone());
                let xf = InstanceTransform::from_transform(&random_transform(&mut rng)).unwrap();
                scene.add_instance(gi, Some(xf), 0).unwrap();
                scene.commit();
                // Aim from outside at a point near the object's centre, in render space.
                let (c, _) = xf.point_to_render(0.3 * rng.vector(1.0));
                let (far, _) = xf.point_to_render(3.0 * rng.unit_vector());
                let Some(h) = scene.intersect(&Ray::new(far, c - far), f32::INFINITY) else {
                    continue;
                };
                let size = (xf.linear * Vec3::ONE).abs().max_element();
                for _ in 0..200 {
                    let r = h.spawn_ray(rng.unit_vector());
                    spawned += 1;
                    if let Some(h2) = scene.intersect(&r, f32::INFINITY) {
                        // A genuine second hit (the far side of a sphere or box) is far away;
                        // a self-hit lands on the origin.
                        if (h2.point.p - h.point.p).length() < 1e-4 * size.min(1.0) {
                            self_hits += 1;
                        }
                    }
                }
            }
        }
        assert!(spawned > 150_000, "{spawned}");
        assert_eq!(self_hits, 0);
    }

    #[test]
    fn instance_normals_by_inverse_transpose() {
        // Scale(1, 4, 1) of the plane x + y = 0 (normal (1,1,0)/√2): the world normal is
        // L⁻ᵀn ∝ (1, 1/4, 0), not L·n ∝ (1, 4, 0).
        let mut scene = Scene::new();
        let g = scene.add_geometry(Geometry::Shape(Shape::Planar(
            Planar::quad(
                Vec3::new(-1.0, 1.0, -1.0),
                Vec3::new(2.0, -2.0, 0.0),
                Vec3::new(0.0, 0.0, 2.0),
            )
            .unwrap(),
        )));
        let xf = InstanceTransform::from_transform(&Transform::scale(1.0, 4.0, 1.0)).unwrap();
        scene.add_instance(g, Some(xf), 0).unwrap();
        scene.commit();
        let h = scene
            .intersect(&Ray::new(Vec3::new(5.0, 0.1, 0.2), Vec3::NEG_X), 100.0)
            .unwrap();
        let expect = Vec3::new(1.0, 0.25, 0.0).normalize();
        assert!((h.normal.abs() - expect).length() < 1e-6, "{}", h.normal);
    }

    #[test]
    fn instance_rejects_singular_and_nan_transforms() {
        assert!(InstanceTransform::from_transform(&Transform::scale(1.0, 0.0, 1.0)).is_err());
        let mut m = DMat4::IDENTITY;
        m.x_axis.x = f64::NAN;
        assert!(matches!(
            InstanceTransform::from_matrix(m),
            Err(RaytraceError::NonFinite(_))
        ));
    }

    #[test]
    fn scene_tlas_equals_brute_force() {
        let mut rng = SplitMix::new(31);
        let mut scene = Scene::new();
        let sphere = scene.add_geometry(Geometry::Shape(Shape::Sphere(
            Sphere::new(Vec3::ZERO, 1.0).unwrap(),
        )));
        let cube = scene.add_geometry(Geometry::Shape(Shape::Cuboid(
            Cuboid::new(Vec3::splat(-1.0), Vec3::ONE).unwrap(),
        )));
        for k in 0..300 {
            let t = rng.vector(20.0).as_dvec3();
            let s = 0.2 + 2.0 * rng.f64();
            let xf = Transform::product(vec![
                Transform::tr(t.x, t.y, t.z),
                Transform::rot(90.0 * rng.f64(), 0.0, 1.0, 0.0).unwrap(),
                Transform::scale(s, s * 0.5, s),
            ]);
            let xf = InstanceTransform::from_transform(&xf).unwrap();
            scene
                .add_instance(if k % 2 == 0 { sphere } else { cube }, Some(xf), k)
                .unwrap();
        }
        scene.commit();
        for _ in 0..3000 {
            let ray = Ray::new(rng.vector(30.0), rng.unit_vector());
            let a = scene.intersect(&ray, f32::INFINITY);
            let b = scene.intersect_brute_force(&ray, f32::INFINITY);
            assert_eq!(a.map(|h| (h.t, h.instance)), b.map(|h| (h.t, h.instance)));
            assert_eq!(scene.occluded(&ray, f32::INFINITY), b.is_some());
        }
    }
    #[test]
    fn spawn_offset_tightness_in_ulps() {
        // How close can a parallel surface be and still be seen by a spawned ray? A triangle
        // hit at |p| = s, then a ray spawned along +n toward a parallel triangle at gap g:
        // the smallest g found (power-of-two steps of ulp(s)) is the offset's cost in
        // accuracy. pbrt's bound γ₇·Σ|bᵢpᵢ| projected on n gives ~7·(Σ|nᵢ|)·ulp(s)/2 plus one
        // rounding step: measured 32, 4, 8, 4 ulps of |p| at scales 1, 1e2, 1e4, 1e6 (tilted
        // normal; the ratio depends on where |p| sits in its binade); bound 64.
        for s in [1.0f32, 1e2, 1e4, 1e6] {
            let n = Vec3::new(0.3, 0.9, 0.3).normalize();
            let (b1, b2) = infographe_math::geometry::orthonormal_basis(n);
            let c = Vec3::new(s, 0.7 * s, -0.4 * s);
            let tri = |off: f32| {
                [
                    c - b1 - b2 + off * n,
                    c + 2.0 * b1 - b2 + off * n,
                    c - b1 + 2.0 * b2 + off * n,
                ]
            };
            let base = tri(0.0);
            let ray = Ray::new(c + n, -n);
            let pa = base.map(Vec3A::from);
            let h = intersect_triangle(&TriangleRay::new(&ray), pa[0], pa[1], pa[2], f32::INFINITY)
                .unwrap();
            let pe = triangle_hit_point(&h, base[0], base[1], base[2]);
            let nn =
                infographe_math::geometry::cross(base[1] - base[0], base[2] - base[0]).normalize();
            let up = crate::ray::spawn_ray(pe, nn, nn);
            let u = infographe_math::float::ulp(c.length());
            let mut found = None;
            for k in 0..12 {
                let g = u * (1u32 << k) as f32;
                let t = tri(g).map(Vec3A::from);
                if intersect_triangle(&TriangleRay::new(&up), t[0], t[1], t[2], f32::INFINITY)
                    .is_some()
                {
                    found = Some(1u32 << k);
                    break;
                }
            }
            let ulps = found.expect("a parallel surface 4096 ulps away must be seen");
            assert!(ulps <= 64, "scale {s}: {ulps} ulps");
        }
    }

    #[test]
    fn invalid_rays_and_cameras_are_rejected_not_nan() {
        let mut scene = Scene::new();
        let g = scene.add_geometry(Geometry::Shape(Shape::Sphere(
            Sphere::new(Vec3::ZERO, 1.0).unwrap(),
        )));
        scene.add_instance(g, None, 0).unwrap();
        scene.commit();
        for r in [
            Ray::new(Vec3::new(f32::NAN, 0.0, 5.0), Vec3::NEG_Z),
            Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO),
            Ray::new(
                Vec3::new(0.0, 0.0, 5.0),
                Vec3::new(0.0, f32::INFINITY, -1.0),
            ),
        ] {
            assert!(scene.intersect(&r, f32::INFINITY).is_none());
            assert!(!scene.occluded(&r, f32::INFINITY));
        }
        assert!(scene.add_instance(7, None, 0).is_err());
        let cam = crate::camera::Camera::new(
            crate::camera::Projection::Perspective { fov_y_deg: 40.0 },
            Vec3::new(f32::NAN, 0.0, 0.0),
            Vec3::ZERO,
            Vec3::Y,
            (4, 4),
            (0.1, 10.0),
        );
        assert!(cam.is_err());
    }
}
