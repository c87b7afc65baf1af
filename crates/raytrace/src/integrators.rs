//! Integrators: ray casting with local Phong shading, Whitted ray tracing, and direct lighting
//! from area lights by sampling points on the light.
//!
//! - [`Integrator::RayCastPhong`]: the first hit, shaded with the course's equation
//!   `Iₐkₐ + Σₚ Iₚ (k_d (n·lₚ) + k_s (rₚ·v)ⁿ)` (`infographe_lighting::light::shade_phong`) with
//!   every light visible: the rasterizer's Phong renderer computes the same thing per
//!   fragment, so the two pictures agree away from silhouettes.
//! - [`Integrator::Whitted`]: the same local term with hard shadows (one shadow ray per
//!   point, spot or directional light, spawned off the error bounds), plus perfect mirror
//!   reflection and refraction through dielectrics weighted by the exact Fresnel reflectance,
//!   with total internal reflection, up to a depth limit.
//! - [`Integrator::DirectArea`]: the course's "intégrer sur les points de la lumière":
//!   `L = ∫_A f(wo, wi) L_e cos θ cos θ' / r² V dA`, estimated with `N` points uniformly
//!   distributed on each area light, `pdf = 1/A`: the Jacobian `cos θ' / r²` turns the area
//!   measure into solid angle. Visibility is a shadow segment offset at both ends.

use glam::{Vec2, Vec3};
use infographe_lighting::light::{AreaLight, Light, shade_phong};
use infographe_lighting::optics::{Refraction, fresnel_dielectric, reflect, refract};
use infographe_lighting::phong::Phong;
use infographe_math::float::gamma;

use crate::camera::Camera;
use crate::error::RaytraceError;
use crate::ray::{PointErr, Ray, SurfaceHit, spawn_ray_between};
use crate::render::{Film, TileSettings, render_tiles, sample_2d};
use crate::scene::Scene;

/// A surface's optical properties for these integrators.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// The local reflection model (also the BRDF of direct lighting: `Phong::brdf`).
    pub phong: Phong,
    /// Perfect-mirror reflectance added on top (Whitted), zero for none.
    pub mirror: Vec3,
    /// Relative index of refraction of a smooth dielectric (Whitted glass); replaces the
    /// local term when set.
    pub eta: Option<f32>,
    /// Index into [`World::lights`] of the area light this surface *is* (its emission is seen
    /// by camera rays).
    pub emitter: Option<usize>,
}

impl Material {
    /// A purely local Phong material.
    pub fn phong(phong: Phong) -> Self {
        Self {
            phong,
            mirror: Vec3::ZERO,
            eta: None,
            emitter: None,
        }
    }
}

/// Geometry, materials (by [`crate::scene::Instance::material`]) and lights.
#[derive(Debug, Clone)]
pub struct World {
    /// The geometry; each instance's `material` indexes [`World::materials`].
    pub scene: Scene,
    /// The materials.
    pub materials: Vec<Material>,
    /// The lights.
    pub lights: Vec<Light>,
    /// Radiance of rays that escape.
    pub background: Vec3,
}

/// Which integrator to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// First hit, local Phong, no shadows.
    RayCastPhong,
    /// Whitted: shadows, mirrors, refraction, up to `max_depth` bounces.
    Whitted {
        /// Maximum number of specular bounces.
        max_depth: u32,
    },
    /// Direct lighting from area lights with `light_samples` points per light per pixel
    /// sample (plus the delta lights with shadow rays).
    DirectArea {
        /// Points sampled on each area light.
        light_samples: u32,
    },
}

/// Where the random numbers of a sample come from (see [`crate::render::sample_1d`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleKey {
    /// Render seed.
    pub seed: u64,
    /// Pixel.
    pub pixel: (u32, u32),
    /// Sample index within the pixel.
    pub sample: u32,
}

impl World {
    fn material(&self, hit: &SurfaceHit) -> Option<&Material> {
        self.materials
            .get(self.scene.instance(hit).material as usize)
    }

    /// Radiance along `ray` for `integrator`.
    pub fn li(&self, ray: &Ray, integrator: Integrator, key: SampleKey) -> Vec3 {
        match integrator {
            Integrator::RayCastPhong => self.ray_cast_phong(ray),
            Integrator::Whitted { max_depth } => self.whitted(ray, 0, max_depth),
            Integrator::DirectArea { light_samples } => self.direct(ray, light_samples, key),
        }
    }

    /// Ray casting: local Phong at the first hit, all lights visible.
    pub fn ray_cast_phong(&self, ray: &Ray) -> Vec3 {
        let Some(hit) = self.scene.intersect(ray, f32::INFINITY) else {
            return self.background;
        };
        let Some(m) = self.material(&hit) else {
            return Vec3::ZERO;
        };
        let (n, v) = shading_frame(&hit, ray);
        shade_phong(&m.phong, hit.point.p, n, v, &self.lights, |_, _| 1.0).total()
            + self.emitted(m, &hit, v)
    }

    /// 1 when nothing blocks the light sample from `hit`, else 0.
    fn visibility(&self, hit: &SurfaceHit, s: &infographe_lighting::light::LightSample) -> f32 {
        let blocked = match s.point {
            Some(target) => {
                let (r, t_max) = hit.spawn_ray_to(target);
                self.scene.occluded(&r, t_max)
            }
            None => self.scene.occluded(&hit.spawn_ray(s.wi), f32::INFINITY),
        };
        if blocked { 0.0 } else { 1.0 }
    }

    /// Whitted ray tracing from depth `depth`.
    pub fn whitted(&self, ray: &Ray, depth: u32, max_depth: u32) -> Vec3 {
        let Some(hit) = self.scene.intersect(ray, f32::INFINITY) else {
            return self.background;
        };
        let Some(m) = self.material(&hit) else {
            return Vec3::ZERO;
        };
        let (n, v) = shading_frame(&hit, ray);
        if let Some(eta) = m.eta {
            if depth >= max_depth {
                return Vec3::ZERO;
            }
            // v points to the viewer; the outward normal decides which side we are on.
            let outward = hit.shading_normal;
            let f = fresnel_dielectric(v.dot(outward), eta);
            let r = reflect(v, n);
            let mut l = f * self.whitted(&hit.spawn_ray(r), depth + 1, max_depth);
            if let Refraction::Transmitted { wt, .. } = refract(v, outward, eta) {
                l += (1.0 - f) * self.whitted(&hit.spawn_ray(wt), depth + 1, max_depth);
            }
            return l;
        }
        let mut l = shade_phong(&m.phong, hit.point.p, n, v, &self.lights, |_, s| {
            self.visibility(&hit, s)
        })
        .total()
            + self.emitted(m, &hit, v);
        if m.mirror != Vec3::ZERO && depth < max_depth {
            l += m.mirror * self.whitted(&hit.spawn_ray(reflect(v, n)), depth + 1, max_depth);
        }
        l
    }

    /// Emission of the surface toward `v` when it is an area light.
    fn emitted(&self, m: &Material, hit: &SurfaceHit, v: Vec3) -> Vec3 {
        match m.emitter.and_then(|i| self.lights.get(i)) {
            Some(Light::Area(a)) => a.le(hit.normal, v),
            _ => Vec3::ZERO,
        }
    }

    /// Direct lighting at the first hit: area lights by point sampling, delta lights with a
    /// shadow ray, plus emission seen directly.
    pub fn direct(&self, ray: &Ray, light_samples: u32, key: SampleKey) -> Vec3 {
        let Some(hit) = self.scene.intersect(ray, f32::INFINITY) else {
            return self.background;
        };
        let Some(m) = self.material(&hit) else {
            return Vec3::ZERO;
        };
        let (n, v) = shading_frame(&hit, ray);
        let mut l = self.emitted(m, &hit, v);
        let mut dim = 8;
        for light in &self.lights {
            match light {
                Light::Area(a) => {
                    l += self.estimate_area(&hit, n, v, &m.phong, a, light_samples, |k| {
                        sample_2d(key.seed, key.pixel, key.sample, dim + 2 * k)
                    });
                    dim += 2 * light_samples;
                }
                Light::Ambient { intensity } => l += m.phong.ambient_term(*intensity),
                _ => {
                    if let Some(s) = light.sample_li(hit.point.p, Vec2::splat(0.5)) {
                        let cos = n.dot(s.wi);
                        if cos > 0.0 {
                            l += m.phong.brdf(n, s.wi, v) * s.li * cos * self.visibility(&hit, &s);
                        }
                    }
                }
            }
        }
        l
    }

    /// The area-light estimator at one surface point: the mean over `n_samples` points `p`
    /// drawn uniformly on the light (`u(k)` gives the k-th pair of uniform numbers) of
    /// `f · L_e(p → q) · cos θ · cos θ' / r² · V / pdf_area`.
    #[allow(clippy::too_many_arguments)]
    pub fn estimate_area(
        &self,
        hit: &SurfaceHit,
        n: Vec3,
        v: Vec3,
        phong: &Phong,
        light: &AreaLight,
        n_samples: u32,
        mut u: impl FnMut(u32) -> Vec2,
    ) -> Vec3 {
        let q = hit.point.p;
        let mut sum = Vec3::ZERO;
        for k in 0..n_samples {
            let s = light.sample_area(u(k));
            let w = s.p - q;
            let r2 = w.length_squared();
            if r2 == 0.0 || !r2.is_finite() {
                continue;
            }
            let wi = w / r2.sqrt();
            let cos_q = n.dot(wi);
            let cos_l = s.n.dot(-wi).abs();
            let le = light.le(s.n, -wi);
            if cos_q <= 0.0 || le == Vec3::ZERO {
                continue;
            }
            // The sampled point was built from a few products and sums of the light's
            // coordinates: γ₆·|p| bounds its rounding.
            let light_point = PointErr {
                p: s.p,
                err: gamma(6) * s.p.abs(),
            };
            let (r, t_max) = spawn_ray_between(hit.point, hit.normal, light_point, s.n);
            if self.scene.occluded(&r, t_max) {
                continue;
            }
            sum += phong.brdf(n, wi, v) * le * (cos_q * cos_l / (r2 * s.pdf_area));
        }
        sum / n_samples.max(1) as f32
    }

    /// The exact hard-shadow reference for shadow mapping: for each pixel centre's first hit,
    /// 1 when `lights[light]` reaches it (a shadow ray toward a point or spot light, along
    /// the direction of a directional light), 0 when it is blocked or the light sends nothing
    /// (behind a one-sided emitter, outside a spot's cone), and −1 for pixels that see no
    /// surface.
    ///
    /// # Errors
    /// [`RaytraceError::InvalidCamera`] when `light` is not an index of [`World::lights`].
    pub fn shadow_mask(&self, camera: &Camera, light: usize) -> Result<Film, RaytraceError> {
        let Some(l) = self.lights.get(light) else {
            return Err(RaytraceError::InvalidCamera("no such light"));
        };
        let (film, _) = render_tiles(
            camera.width,
            camera.height,
            TileSettings::default(),
            |i, j| {
                let ray = camera.pixel_ray(i, j);
                let Some(hit) = self.scene.intersect(&ray, f32::INFINITY) else {
                    return Vec3::splat(-1.0);
                };
                let v = match l.far_field(hit.point.p) {
                    Some(s) => self.visibility(&hit, &s),
                    None => 0.0,
                };
                Vec3::splat(v)
            },
            |_, _| {},
        )?;
        Ok(film)
    }

    /// Renders the camera's film with `spp` samples per pixel (jittered in the pixel; one
    /// centred sample when `spp = 1`). Returns the film and the count of non-finite samples
    /// replaced by black.
    ///
    /// # Errors
    /// [`RaytraceError::InvalidCamera`] when `spp = 0`.
    pub fn render(
        &self,
        camera: &Camera,
        integrator: Integrator,
        spp: u32,
        seed: u64,
        progress: impl Fn(usize, usize) + Sync,
    ) -> Result<(Film, usize), RaytraceError> {
        if spp == 0 {
            return Err(RaytraceError::InvalidCamera("zero samples per pixel"));
        }
        render_tiles(
            camera.width,
            camera.height,
            TileSettings::default(),
            |i, j| {
                let mut sum = Vec3::ZERO;
                for s in 0..spp {
                    let key = SampleKey {
                        seed,
                        pixel: (i, j),
                        sample: s,
                    };
                    let jitter = if spp == 1 {
                        Vec2::splat(0.5)
                    } else {
                        sample_2d(seed, (i, j), s, 0)
                    };
                    let lens = sample_2d(seed, (i, j), s, 2);
                    let ray = camera.generate_ray(Vec2::new(i as f32, j as f32) + jitter, lens);
                    sum += self.li(&ray, integrator, key);
                }
                sum / spp as f32
            },
            progress,
        )
    }
}

/// The shading normal facing the viewer and the unit direction to the viewer.
fn shading_frame(hit: &SurfaceHit, ray: &Ray) -> (Vec3, Vec3) {
    let v = (-ray.direction).normalize();
    let n = if hit.shading_normal.dot(v) < 0.0 {
        -hit.shading_normal
    } else {
        hit.shading_normal
    };
    (n, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Geometry;
    use crate::shapes::{Planar, Shape, Sphere};
    use crate::testing::SplitMix;

    fn lambert(kd: Vec3) -> Material {
        Material::phong(Phong::new(Vec3::ZERO, kd, Vec3::ZERO, 1.0).unwrap())
    }

    /// Lambert's formula for the irradiance at `q` (normal `n`) from a polygon of uniform
    /// radiance `le`: `E = (L/2)·|Σᵢ βᵢ n·(uᵢ × uᵢ₊₁)/|uᵢ × uᵢ₊₁||`, `uᵢ` the unit vectors to
    /// the vertices and `βᵢ` the angle between consecutive ones (in f64).
    fn lambert_polygon(q: Vec3, n: Vec3, poly: &[Vec3], le: f64) -> f64 {
        let (q, n) = (q.as_dvec3(), n.as_dvec3());
        let u: Vec<_> = poly
            .iter()
            .map(|p| (p.as_dvec3() - q).normalize())
            .collect();
        let mut s = 0.0;
        for i in 0..u.len() {
            let (a, b) = (u[i], u[(i + 1) % u.len()]);
            let c = a.cross(b);
            let beta = 2.0 * ((a - b).length() / 2.0).asin();
            s += beta * n.dot(c / c.length());
        }
        0.5 * le * s.abs()
    }

    /// A floor (Lambertian, kd = 0.5) under a one-sided rectangle light facing down.
    fn floor_world() -> (World, [Vec3; 4]) {
        let mut scene = Scene::new();
        let floor = scene.add_geometry(Geometry::Shape(Shape::Planar(
            Planar::quad(
                Vec3::new(-5.0, 0.0, 5.0),
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(0.0, 0.0, -10.0),
            )
            .unwrap(),
        )));
        scene.add_instance(floor, None, 0).unwrap();
        scene.commit();
        let corner = Vec3::new(-0.5, 1.0, -0.3);
        let (eu, ev) = (Vec3::new(1.2, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.8));
        let light = AreaLight::rectangle(corner, eu, ev, Vec3::splat(2.0)).unwrap();
        assert!(eu.cross(ev).y < 0.0, "light must face down");
        let world = World {
            scene,
            materials: vec![lambert(Vec3::splat(0.5))],
            lights: vec![Light::Area(light)],
            background: Vec3::ZERO,
        };
        (world, [corner, corner + eu, corner + eu + ev, corner + ev])
    }

    #[test]
    fn direct_area_converges_to_lambert_formula_at_inverse_sqrt_n() {
        let (world, poly) = floor_world();
        let Light::Area(light) = &world.lights[0] else {
            unreachable!()
        };
        let q = Vec3::new(0.7, 0.0, 0.4);
        let ray = Ray::new(q + Vec3::new(0.0, 3.0, 1.0), Vec3::new(0.0, -3.0, -1.0));
        let hit = world.scene.intersect(&ray, f32::INFINITY).unwrap();
        let (n, v) = shading_frame(&hit, &ray);
        // L = (kd/π)·E with E from Lambert's polygon formula.
        let exact = 0.5 / std::f64::consts::PI * lambert_polygon(hit.point.p, n, &poly, 2.0);
        let mut rng = SplitMix::new(99);
        let mut rmse = Vec::new();
        let ns = [4u32, 16, 64, 256];
        for &ns_k in &ns {
            // 400 independent estimates at each N.
            let mut se = 0.0;
            for _ in 0..400 {
                let est =
                    world.estimate_area(&hit, n, v, &world.materials[0].phong, light, ns_k, |_| {
                        Vec2::new(rng.f32(), rng.f32())
                    });
                se += (f64::from(est.x) - exact).powi(2);
            }
            rmse.push((se / 400.0).sqrt());
        }
        // The log-log slope of RMSE vs N is −½ (NUMERICS.md window [−0.55, −0.45]; measured
        // −0.508 with RMSE 0.038 → 0.0045 from N = 4 to 256).
        let xs: Vec<f64> = ns.iter().map(|&n| f64::from(n).ln()).collect();
        let ys: Vec<f64> = rmse.iter().map(|r| r.ln()).collect();
        let (mx, my) = (xs.iter().sum::<f64>() / 4.0, ys.iter().sum::<f64>() / 4.0);
        let slope = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum::<f64>()
            / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
        assert!(
            (-0.55..=-0.45).contains(&slope),
            "slope {slope}, rmse {rmse:?}"
        );
        // And the mean of many samples matches the closed form: 1e5 points, relative
        // standard error ~1e-3 (RMSE at N = 256 over √(1e5/256)); measured 7e-4; bound 1%.
        let mean = world
            .estimate_area(
                &hit,
                n,
                v,
                &world.materials[0].phong,
                light,
                100_000,
                |_| Vec2::new(rng.f32(), rng.f32()),
            )
            .x;
        assert!(
            (f64::from(mean) / exact - 1.0).abs() < 1e-2,
            "{mean} vs {exact}"
        );
    }

    #[test]
    fn whitted_hard_shadow_and_mirror() {
        // A sphere above a floor lit by a point light straight above: the floor point below
        // the sphere is in shadow, a point far to the side is lit with kd·I·cos/d².
        let mut scene = Scene::new();
        let floor = scene.add_geometry(Geometry::Shape(Shape::Planar(
            Planar::plane(Vec3::ZERO, Vec3::Y).unwrap(),
        )));
        let ball = scene.add_geometry(Geometry::Shape(Shape::Sphere(
            Sphere::new(Vec3::new(0.0, 1.0, 0.0), 0.5).unwrap(),
        )));
        scene.add_instance(floor, None, 0).unwrap();
        scene.add_instance(ball, None, 1).unwrap();
        scene.commit();
        let mut mirror = lambert(Vec3::ZERO);
        mirror.mirror = Vec3::splat(0.9);
        let world = World {
            scene,
            materials: vec![lambert(Vec3::splat(0.5)), mirror],
            lights: vec![Light::point(Vec3::new(0.0, 4.0, 0.0), Vec3::splat(16.0)).unwrap()],
            background: Vec3::new(0.1, 0.2, 0.3),
        };
        let w = Integrator::Whitted { max_depth: 4 };
        let key = SampleKey {
            seed: 0,
            pixel: (0, 0),
            sample: 0,
        };
        let down = |x: f32| Ray::new(Vec3::new(x, 3.0, 0.3), Vec3::new(0.0, -1.0, -0.1));
        let shadowed = world.li(
            &Ray::new(Vec3::new(0.0, 0.4, 2.0), Vec3::new(0.0, -0.4, -2.0)),
            w,
            key,
        );
        assert_eq!(shadowed, Vec3::ZERO);
        let lit = world.li(&down(3.0), w, key);
        let p = Vec3::new(3.0, 0.0, 0.0);
        let d = Vec3::new(0.0, 4.0, 0.0) - p;
        let expect = 0.5 * 16.0 * (d.normalize().y) / d.length_squared();
        assert!((lit.x - expect).abs() < 1e-5 * expect, "{lit} vs {expect}");
        // Ray casting ignores the shadow.
        let cast = world.li(
            &Ray::new(Vec3::new(0.0, 0.4, 2.0), Vec3::new(0.0, -0.4, -2.0)),
            Integrator::RayCastPhong,
            key,
        );
        assert!(cast.x > 0.0);
        // The mirror ball's top reflects the background straight up: 0.9 × background.
        let top = world.li(&Ray::new(Vec3::new(0.0, 3.0, 0.0), Vec3::NEG_Y), w, key);
        assert!((top - 0.9 * world.background).length() < 1e-6, "{top}");
    }

    #[test]
    fn whitted_glass_fresnel_and_total_internal_reflection() {
        // A glass sphere (η = 1.5) in a white background: energy is split by Fresnel, never
        // created or lost; at depth 0 there is no light at all (the limit).
        let mut scene = Scene::new();
        let ball = scene.add_geometry(Geometry::Shape(Shape::Sphere(
            Sphere::new(Vec3::ZERO, 1.0).unwrap(),
        )));
        scene.add_instance(ball, None, 0).unwrap();
        scene.commit();
        let mut glass = lambert(Vec3::ZERO);
        glass.eta = Some(1.5);
        let world = World {
            scene,
            materials: vec![glass],
            lights: vec![],
            background: Vec3::ONE,
        };
        let key = SampleKey {
            seed: 0,
            pixel: (0, 0),
            sample: 0,
        };
        let mut rng = SplitMix::new(1);
        for _ in 0..200 {
            let o = Vec3::new(0.0, 0.0, 5.0);
            let d = Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, -5.0);
            let l = world.li(&Ray::new(o, d), Integrator::Whitted { max_depth: 12 }, key);
            // Fresnel splits the weight and every branch ends in the white background, except
            // what is still inside at the depth limit: ≤ R_inside^11 ≈ 0.04^11 (no total
            // internal reflection for rays that entered a sphere). So L = 1 up to f32
            // rounding over ≤ 12 levels (~1.4e-6); measured exactly 1.0 on all 200 rays;
            // bound 1e-5.
            assert!((l.x - 1.0).abs() <= 1e-5, "{l}");
            assert_eq!(
                world.li(&Ray::new(o, d), Integrator::Whitted { max_depth: 0 }, key),
                Vec3::ZERO
            );
        }
        // Total internal reflection inside: past the critical angle asin(1/1.5) ≈ 41.8°,
        // refract reports TIR and Fresnel is 1.
        let inside_grazing = Vec3::new(0.8, 0.0, 0.6);
        assert_eq!(fresnel_dielectric(-inside_grazing.z, 1.5), 1.0);
        assert_eq!(
            refract(inside_grazing, Vec3::NEG_Z, 1.5),
            Refraction::TotalInternalReflection
        );
    }

    #[test]
    fn render_is_deterministic_and_finite() {
        let (world, _) = floor_world();
        let cam = Camera::new(
            crate::camera::Projection::Perspective { fov_y_deg: 60.0 },
            Vec3::new(0.0, 2.0, 3.0),
            Vec3::ZERO,
            Vec3::Y,
            (24, 16),
            (0.01, 100.0),
        )
        .unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let a = one
            .install(|| {
                world.render(
                    &cam,
                    Integrator::DirectArea { light_samples: 4 },
                    2,
                    7,
                    |_, _| {},
                )
            })
            .unwrap();
        let b = world
            .render(
                &cam,
                Integrator::DirectArea { light_samples: 4 },
                2,
                7,
                |_, _| {},
            )
            .unwrap();
        assert_eq!(a, b);
        assert_eq!(a.1, 0);
        assert!(a.0.mean().x > 0.0);
        assert!(
            world
                .render(&cam, Integrator::RayCastPhong, 0, 7, |_, _| {})
                .is_err()
        );
    }
    /// The floor y = 0 (instance 0) and a ball of radius 0.5 centred at height 1 (instance 1).
    fn ball_over_floor() -> Scene {
        let mut scene = Scene::new();
        let floor = scene.add_geometry(Geometry::Shape(Shape::Planar(
            Planar::plane(Vec3::ZERO, Vec3::Y).unwrap(),
        )));
        let ball = scene.add_geometry(Geometry::Shape(Shape::Sphere(
            Sphere::new(Vec3::new(0.0, 1.0, 0.0), 0.5).unwrap(),
        )));
        scene.add_instance(floor, None, 0).unwrap();
        scene.add_instance(ball, None, 0).unwrap();
        scene.commit();
        scene
    }

    #[test]
    fn shadow_mask_matches_the_analytic_shadow_of_a_sphere() {
        // A sphere of radius 0.5 at height 1 over a floor, a point light straight above at
        // height 4: a floor point is shadowed iff its segment to the light passes within 0.5
        // of the centre, decided exactly in f64 per pixel. Pixels whose segment passes within
        // 1e-3 of the sphere's silhouette are skipped (f32 geometry cannot decide those).
        let scene = ball_over_floor();
        let light = Vec3::new(0.0, 4.0, 0.0);
        let world = World {
            scene,
            materials: vec![lambert(Vec3::splat(0.5))],
            lights: vec![Light::point(light, Vec3::ONE).unwrap()],
            background: Vec3::ZERO,
        };
        let cam = Camera::new(
            crate::camera::Projection::Perspective { fov_y_deg: 50.0 },
            Vec3::new(0.0, 5.0, 3.0),
            Vec3::ZERO,
            Vec3::Y,
            (64, 48),
            (0.1, 100.0),
        )
        .unwrap();
        let mask = world.shadow_mask(&cam, 0).unwrap();
        let (mut shadowed, mut checked) = (0, 0);
        for j in 0..48 {
            for i in 0..64 {
                let ray = cam.pixel_ray(i, j);
                let h = world.scene.intersect(&ray, f32::INFINITY).unwrap();
                if h.instance != 0 {
                    continue;
                }
                // Exact: distance from the sphere centre to the segment floor point → light.
                let (p, l, c) = (
                    h.point.p.as_dvec3(),
                    light.as_dvec3(),
                    glam::DVec3::new(0.0, 1.0, 0.0),
                );
                let d = l - p;
                let t = ((c - p).dot(d) / d.dot(d)).clamp(0.0, 1.0);
                let dist = (p + t * d - c).length();
                if (dist - 0.5).abs() < 1e-3 {
                    continue;
                }
                checked += 1;
                let expect = if dist < 0.5 { 0.0 } else { 1.0 };
                shadowed += usize::from(expect == 0.0);
                assert_eq!(mask.get(i, j).x, expect, "pixel {i},{j}");
            }
        }
        assert!(checked > 1000 && shadowed > 50, "{checked} {shadowed}");
        assert!(world.shadow_mask(&cam, 3).is_err());
    }
    #[test]
    fn whitted_directional_and_spot_shadows() {
        // A ball over a floor; a directional light straight down and a spot light above
        // aimed down: the floor point under the ball is dark for both, a point aside is lit
        // by both (the spot's cone covers it), a point outside the cone only by the sun.
        let scene = ball_over_floor();
        let sun = Light::directional(Vec3::NEG_Y, Vec3::splat(1.0)).unwrap();
        let spot = Light::spot(
            Vec3::new(0.0, 4.0, 0.0),
            Vec3::NEG_Y,
            30.0,
            35.0,
            Vec3::splat(16.0),
        )
        .unwrap();
        let key = SampleKey {
            seed: 0,
            pixel: (0, 0),
            sample: 0,
        };
        let at = |x: f32| Ray::new(Vec3::new(x, 3.0, 2.0), Vec3::new(0.0, -3.0, -2.0));
        for (lights, lit_aside, lit_far) in
            [(vec![sun.clone()], true, true), (vec![spot], true, false)]
        {
            let world = World {
                scene: scene.clone(),
                materials: vec![lambert(Vec3::splat(0.5))],
                lights,
                background: Vec3::ZERO,
            };
            let w = Integrator::Whitted { max_depth: 2 };
            assert_eq!(world.li(&at(0.0), w, key), Vec3::ZERO);
            assert_eq!(world.li(&at(1.2), w, key).x > 0.0, lit_aside);
            assert_eq!(world.li(&at(3.5), w, key).x > 0.0, lit_far);
        }
    }
}
