//! The Cornell box exactly as the project's scene description gives it (Mitsuba 3's
//! `mitsuba.cornell_box()`, copied in `shared/data/cornell_box.md`): the room `[-1,1]³` open
//! at `z = +1`, two boxes, a one-sided rectangle light, Lambertian materials, the pinhole
//! camera at `(0, 0, 3.9)` with a 39.3077° field of view along the smaller film axis.
//!
//! Every object is one course-notation product `Tr·Rot·Scale` applied to a local square
//! (`x, y ∈ [-1,1]`, `z = 0`, normal `+z`) or cube (`[-1,1]³`), placed as an instance so the
//! transforms are exactly the document's. The boxes are analytic [`Cuboid`]s (flat faces,
//! outward normals, as the 12-triangle cube). Built here as a test and benchmark scene; the
//! scene crate owns scene files.

use glam::{DVec3, Vec3};
use infographe_lighting::light::{AreaLight, Light};
use infographe_lighting::phong::Phong;
use infographe_math::transform::Transform;

use crate::camera::{Camera, Projection};
use crate::error::RaytraceError;
use crate::integrators::{Material, World};
use crate::scene::{Geometry, InstanceTransform, Scene};
use crate::shapes::{Cuboid, Planar, Shape};

/// White reflectance.
pub const WHITE: Vec3 = Vec3::new(0.885809, 0.698859, 0.666422);
/// Green reflectance.
pub const GREEN: Vec3 = Vec3::new(0.105421, 0.37798, 0.076425);
/// Red reflectance.
pub const RED: Vec3 = Vec3::new(0.570068, 0.0430135, 0.0443706);
/// Radiance of the light.
pub const LIGHT_RADIANCE: Vec3 = Vec3::new(18.387, 13.9873, 6.75357);
/// Full field of view along the smaller film axis, degrees.
pub const FOV_DEG: f64 = 39.3077;

fn trs(t: [f64; 3], rot: Option<(f64, [f64; 3])>, s: [f64; 3]) -> Result<Transform, RaytraceError> {
    let mut f = vec![Transform::tr(t[0], t[1], t[2])];
    if let Some((deg, a)) = rot {
        f.push(
            Transform::rot(deg, a[0], a[1], a[2]).map_err(|_| RaytraceError::SingularTransform)?,
        );
    }
    f.push(Transform::scale(s[0], s[1], s[2]));
    Ok(Transform::product(f))
}

/// The Cornell box world and its camera on a `width × height` film.
///
/// # Errors
/// [`RaytraceError::InvalidCamera`] for an empty film (the scene data itself is valid).
pub fn cornell_box(width: u32, height: u32) -> Result<(World, Camera), RaytraceError> {
    let lambert = |c: Vec3| {
        Phong::new(Vec3::ZERO, c, Vec3::ZERO, 1.0)
            .map_err(|_| RaytraceError::Degenerate("material"))
    };
    let mut scene = Scene::new();
    let square = scene.add_geometry(Geometry::Shape(Shape::Planar(Planar::quad(
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
    )?)));
    let cube = scene.add_geometry(Geometry::Shape(Shape::Cuboid(Cuboid::new(
        Vec3::splat(-1.0),
        Vec3::ONE,
    )?)));
    let (white, green, red, light_mat) = (0u32, 1u32, 2u32, 3u32);
    let one = [1.0; 3];
    let objects: [(u32, Transform, u32); 8] = [
        (
            square,
            trs([0.0, -1.0, 0.0], Some((-90.0, [1.0, 0.0, 0.0])), one)?,
            white,
        ),
        (
            square,
            trs([0.0, 1.0, 0.0], Some((90.0, [1.0, 0.0, 0.0])), one)?,
            white,
        ),
        (square, trs([0.0, 0.0, -1.0], None, one)?, white),
        (
            square,
            trs([1.0, 0.0, 0.0], Some((-90.0, [0.0, 1.0, 0.0])), one)?,
            green,
        ),
        (
            square,
            trs([-1.0, 0.0, 0.0], Some((90.0, [0.0, 1.0, 0.0])), one)?,
            red,
        ),
        (
            cube,
            trs(
                [0.335, -0.7, 0.38],
                Some((-17.0, [0.0, 1.0, 0.0])),
                [0.3; 3],
            )?,
            white,
        ),
        (
            cube,
            trs(
                [-0.33, -0.4, -0.28],
                Some((18.25, [0.0, 1.0, 0.0])),
                [0.3, 0.61, 0.3],
            )?,
            white,
        ),
        (
            square,
            trs(
                [0.0, 0.99, 0.01],
                Some((90.0, [1.0, 0.0, 0.0])),
                [0.23, 0.19, 0.19],
            )?,
            light_mat,
        ),
    ];
    let mut light_xf = None;
    for (g, xf, m) in &objects {
        scene.add_instance(*g, Some(InstanceTransform::from_transform(xf)?), *m)?;
        if *m == light_mat {
            light_xf = Some(xf.to_dmat4());
        }
    }
    scene.commit();
    // The emitter: the light square's world corner and edges.
    let m = light_xf.ok_or(RaytraceError::Degenerate("no light"))?;
    let corner = m.transform_point3(DVec3::new(-1.0, -1.0, 0.0)).as_vec3();
    let eu = m.transform_vector3(DVec3::new(2.0, 0.0, 0.0)).as_vec3();
    let ev = m.transform_vector3(DVec3::new(0.0, 2.0, 0.0)).as_vec3();
    let light = AreaLight::rectangle(corner, eu, ev, LIGHT_RADIANCE)
        .map_err(|_| RaytraceError::Degenerate("light"))?;
    let mut emitter = Material::phong(lambert(WHITE)?);
    emitter.emitter = Some(0);
    let world = World {
        scene,
        materials: vec![
            Material::phong(lambert(WHITE)?),
            Material::phong(lambert(GREEN)?),
            Material::phong(lambert(RED)?),
            emitter,
        ],
        lights: vec![Light::Area(light)],
        background: Vec3::ZERO,
    };
    if width == 0 || height == 0 {
        return Err(RaytraceError::InvalidCamera("empty film"));
    }
    // The field of view is along the smaller axis; the camera takes the vertical one.
    let (w, h) = (f64::from(width), f64::from(height));
    let half = (FOV_DEG / 2.0).to_radians().tan();
    let fov_y = if w >= h {
        FOV_DEG
    } else {
        2.0 * (half * h / w).atan().to_degrees()
    };
    let camera = Camera::new(
        Projection::Perspective {
            fov_y_deg: fov_y as f32,
        },
        Vec3::new(0.0, 0.0, 3.9),
        Vec3::ZERO,
        Vec3::Y,
        (width, height),
        (0.001, 100.0),
    )?;
    Ok((world, camera))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrators::Integrator;
    use crate::ray::Ray;

    #[test]
    fn cornell_light_geometry_matches_the_description() {
        let (world, _) = cornell_box(8, 8).unwrap();
        let Light::Area(a) = &world.lights[0] else {
            unreachable!()
        };
        // Area 0.46 × 0.38 = 0.1748, facing down.
        assert!((a.area() - 0.1748).abs() < 1e-6);
        let s = a.sample_area(glam::Vec2::ZERO);
        assert!((s.p - Vec3::new(-0.23, 0.99, -0.18)).length() < 1e-6 && s.n.y < -0.999_999);
        // The large box pokes below the floor: a ray up from y = -1.005 inside it hits its
        // bottom at y = -1.01 going down.
        let h = world
            .scene
            .intersect(&Ray::new(Vec3::new(-0.33, -1.005, -0.28), Vec3::NEG_Y), 1.0)
            .unwrap();
        assert!((h.point.p.y + 1.01).abs() < 1e-6, "{}", h.point.p);
    }

    #[test]
    fn cornell_direct_render_light_pixels_and_open_border() {
        let (world, cam) = cornell_box(48, 48).unwrap();
        let (film, bad) = world
            .render(
                &cam,
                Integrator::DirectArea { light_samples: 2 },
                1,
                3,
                |_, _| {},
            )
            .unwrap();
        assert_eq!(bad, 0);
        // The top-left pixel looks past the open front: nothing there.
        assert_eq!(film.get(0, 0), Vec3::ZERO);
        // The light seen straight on: its emission exactly (nothing lights the emitter's
        // front, which faces the floor and is lit by no other light).
        let mut light_pixels = 0;
        for j in 0..cam.height {
            for i in 0..cam.width {
                let h = world.scene.intersect(&cam.pixel_ray(i, j), f32::INFINITY);
                if h.is_some_and(|h| world.scene.instance(&h).material == 3) {
                    light_pixels += 1;
                    assert_eq!(film.get(i, j), LIGHT_RADIANCE);
                }
            }
        }
        assert!(light_pixels > 4, "{light_pixels}");
        // Red wall left, green wall right (mid-height, a few pixels in from the sides).
        let (l, r) = (film.get(5, 24), film.get(42, 24));
        assert!(l.x > l.y && r.y > r.x, "{l} {r}");
    }
}
