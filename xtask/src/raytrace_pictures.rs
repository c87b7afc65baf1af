//! `cargo xtask raytrace-pictures`: the ray tracer's pictures, one PNG per integrator and
//! camera, written to `out_dir`:
//!
//! - `cornell_direct.png`: the Cornell box, direct lighting from its area light (64 light
//!   samples, 4 samples per pixel), the course's integral over the light's points.
//! - `cornell_raycast.png`: the same box by ray casting with local Phong (far-field light).
//! - `whitted.png`: a mirror sphere and a glass sphere (η = 1.5) over a checker of quads,
//!   hard shadows from a point light, depth 8.
//! - `thin_lens.png`: the Whitted scene through a thin lens focused on the glass sphere.
//!
//! Radiance is clamped to [0, 1] and sRGB-encoded at the file boundary only.

use std::path::Path;

use anyhow::{Context, Result};
use glam::Vec3;
use infographe_lighting::light::Light;
use infographe_lighting::phong::Phong;
use infographe_raytrace::camera::{Camera, Projection};
use infographe_raytrace::cornell::cornell_box;
use infographe_raytrace::integrators::{Integrator, Material, World};
use infographe_raytrace::render::Film;
use infographe_raytrace::scene::{Geometry, Scene};
use infographe_raytrace::shapes::{Planar, Shape, Sphere};

/// sRGB encoding of a linear value in [0, 1].
fn encode(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

fn save(film: &Film, path: &Path) -> Result<()> {
    let mut img = image::RgbImage::new(film.width, film.height);
    for (k, p) in film.pixels.iter().enumerate() {
        let (x, y) = (k as u32 % film.width, k as u32 / film.width);
        img.put_pixel(x, y, image::Rgb([encode(p.x), encode(p.y), encode(p.z)]));
    }
    crate::output::save_png(img, path)
}

fn whitted_world() -> Result<World> {
    let mut scene = Scene::new();
    let mut materials = Vec::new();
    let phong = |kd: Vec3, ks: f32| Phong::new(0.1 * kd, kd, Vec3::splat(ks), 40.0);
    // A checker floor of unit quads, two materials.
    let (light_sq, dark_sq) = (materials.len() as u32, materials.len() as u32 + 1);
    materials.push(Material::phong(phong(Vec3::splat(0.8), 0.0)?));
    materials.push(Material::phong(phong(Vec3::new(0.15, 0.2, 0.35), 0.0)?));
    for i in -6..6 {
        for k in -8..4 {
            let g = scene.add_geometry(Geometry::Shape(Shape::Planar(Planar::quad(
                Vec3::new(i as f32, 0.0, k as f32 + 1.0),
                Vec3::X,
                Vec3::NEG_Z,
            )?)));
            scene.add_instance(g, None, if (i + k) % 2 == 0 { light_sq } else { dark_sq })?;
        }
    }
    let mut mirror = Material::phong(phong(Vec3::splat(0.05), 0.2)?);
    mirror.mirror = Vec3::splat(0.85);
    let mut glass = Material::phong(phong(Vec3::ZERO, 0.0)?);
    glass.eta = Some(1.5);
    let (m_mirror, m_glass, m_red) = (
        materials.len() as u32,
        materials.len() as u32 + 1,
        materials.len() as u32 + 2,
    );
    materials.push(mirror);
    materials.push(glass);
    materials.push(Material::phong(phong(Vec3::new(0.7, 0.1, 0.1), 0.5)?));
    for (c, r, m) in [
        (Vec3::new(-1.1, 0.8, -2.0), 0.8, m_mirror),
        (Vec3::new(0.9, 0.7, -1.2), 0.7, m_glass),
        (Vec3::new(0.3, 0.35, -3.6), 0.35, m_red),
    ] {
        let g = scene.add_geometry(Geometry::Shape(Shape::Sphere(Sphere::new(c, r)?)));
        scene.add_instance(g, None, m)?;
    }
    scene.commit();
    Ok(World {
        scene,
        materials,
        lights: vec![
            Light::point(Vec3::new(2.5, 5.0, 1.5), Vec3::splat(25.0))?,
            Light::ambient(Vec3::splat(0.2))?,
        ],
        background: Vec3::new(0.55, 0.7, 0.9),
    })
}

/// Writes the pictures into `out_dir` (created if missing).
pub fn run(out_dir: &Path) -> Result<()> {
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let quiet = |_: usize, _: usize| {};

    let (cornell, cam) = cornell_box(256, 256)?;
    let (film, _) = cornell.render(
        &cam,
        Integrator::DirectArea { light_samples: 64 },
        4,
        1,
        quiet,
    )?;
    save(&film, &out_dir.join("cornell_direct.png"))?;
    let (film, _) = cornell.render(&cam, Integrator::RayCastPhong, 1, 1, quiet)?;
    save(&film, &out_dir.join("cornell_raycast.png"))?;

    let world = whitted_world()?;
    let eye = Vec3::new(0.0, 1.6, 2.8);
    let target = Vec3::new(0.0, 0.6, -1.8);
    let pinhole = Camera::new(
        Projection::Perspective { fov_y_deg: 45.0 },
        eye,
        target,
        Vec3::Y,
        (480, 320),
        (0.01, 100.0),
    )?;
    let (film, _) = world.render(&pinhole, Integrator::Whitted { max_depth: 8 }, 4, 2, quiet)?;
    save(&film, &out_dir.join("whitted.png"))?;
    // The thin lens focuses the plane at this depth along the view axis.
    let focus = (Vec3::new(0.9, 0.7, -1.2) - eye).dot((target - eye).normalize());
    let lens = Camera::new(
        Projection::ThinLens {
            fov_y_deg: 45.0,
            lens_radius: 0.08,
            focal_distance: focus,
        },
        eye,
        target,
        Vec3::Y,
        (480, 320),
        (0.01, 100.0),
    )?;
    let (film, _) = world.render(&lens, Integrator::Whitted { max_depth: 8 }, 32, 3, quiet)?;
    save(&film, &out_dir.join("thin_lens.png"))?;
    Ok(())
}
