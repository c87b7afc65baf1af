//! Cameras: pinhole perspective (the exact inverse of the rasterizer's
//! `perspective_gl · look_at` and GL viewport), orthographic, and thin lens (depth of field).
//!
//! # Film coordinates
//! A film position `(x, y)` is in pixels from the **top-left corner** of the image: pixel
//! `(i, j)` (column `i`, row `j` from the top) covers `[i, i+1] × [j, j+1]` and has its centre
//! at `(i + ½, j + ½)` (half-integer centres, the framebuffer convention). NDC is
//! `x_n = 2x/W − 1`, `y_n = 1 − 2y/H`, i.e. the GL window coordinate `y_w = H − y`: the
//! rasterizer's viewport (`viewport_gl`) maps NDC to window with the same centres, so the ray
//! through a pixel centre is the line the rasterizer's projection maps to that centre.
//!
//! # Pinhole
//! With the projection's diagonal `P₀₀ = cot(fov/2)/aspect`, `P₁₁ = cot(fov/2)` (computed by
//! the same [`perspective_gl`] the rasterizer uses), the eye-space direction through NDC
//! `(x_n, y_n)` is `(x_n/P₀₀, y_n/P₁₁, −1)`: projecting any point on it gives back
//! `(x_n, y_n)`. The world direction is `Vᵀ` (the inverse of `look_at`'s rotation) times it;
//! the origin is the eye.

use glam::{DVec2, Mat3, Mat4, Vec2, Vec3};
use infographe_math::camera::{look_at, orthographic_gl, perspective_gl};

use crate::error::RaytraceError;
use crate::ray::Ray;

/// The projection model of a [`Camera`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Pinhole perspective with a vertical field of view in degrees.
    Perspective {
        /// Full vertical angle, degrees.
        fov_y_deg: f32,
    },
    /// Orthographic: the eye-space box `[left, right] × [bottom, top]` (as `glOrtho`).
    Orthographic {
        /// Left edge (eye-space x).
        left: f32,
        /// Right edge.
        right: f32,
        /// Bottom edge (eye-space y).
        bottom: f32,
        /// Top edge.
        top: f32,
    },
    /// Thin lens: the pinhole's field of view, a lens of radius `lens_radius` and the plane
    /// in focus at `focal_distance` along the view direction.
    ThinLens {
        /// Full vertical angle, degrees.
        fov_y_deg: f32,
        /// Aperture radius (0 is the pinhole).
        lens_radius: f32,
        /// Distance of the plane in focus.
        focal_distance: f32,
    },
}

/// A camera with its film size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The projection.
    pub projection: Projection,
    /// `look_at`'s view matrix (camera from world).
    pub view: Mat4,
    /// The projection matrix the rasterizer would use with this camera (near/far only
    /// matter for depth, not for rays).
    pub proj: Mat4,
    /// Film width in pixels.
    pub width: u32,
    /// Film height in pixels.
    pub height: u32,
    eye: Vec3,
    world_from_camera: Mat3,
}

impl Camera {
    /// A camera at `eye` looking at `target` with `up`, on a `(width, height)` film.
    /// `(near, far)` are only used to build [`Camera::proj`] for the rasterizer.
    ///
    /// # Errors
    /// [`RaytraceError::InvalidCamera`] for an empty film, a degenerate view, or projection
    /// parameters out of range.
    pub fn new(
        projection: Projection,
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        (width, height): (u32, u32),
        (near, far): (f32, f32),
    ) -> Result<Self, RaytraceError> {
        if width == 0 || height == 0 {
            return Err(RaytraceError::InvalidCamera("empty film"));
        }
        let view = look_at(eye, target, up).map_err(|_| RaytraceError::InvalidCamera("view"))?;
        let aspect = width as f32 / height as f32;
        let proj = match projection {
            Projection::Perspective { fov_y_deg } => perspective_gl(fov_y_deg, aspect, near, far),
            Projection::ThinLens {
                fov_y_deg,
                lens_radius,
                focal_distance,
            } => {
                if lens_radius.is_nan()
                    || lens_radius < 0.0
                    || focal_distance.is_nan()
                    || focal_distance <= 0.0
                {
                    return Err(RaytraceError::InvalidCamera(
                        "lens radius or focal distance",
                    ));
                }
                perspective_gl(fov_y_deg, aspect, near, far)
            }
            Projection::Orthographic {
                left,
                right,
                bottom,
                top,
            } => orthographic_gl(left, right, bottom, top, near, far),
        }
        .map_err(|_| RaytraceError::InvalidCamera("projection"))?;
        // The view rotation is orthonormal: its inverse is its transpose.
        let world_from_camera = Mat3::from_mat4(view).transpose();
        Ok(Self {
            projection,
            view,
            proj,
            width,
            height,
            eye,
            world_from_camera,
        })
    }

    /// The NDC of a film position (see the module docs).
    pub fn film_to_ndc(&self, film: Vec2) -> Vec2 {
        // In f64 so that pixel centres map to the NDC the viewport produces, then rounded once.
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let f = DVec2::new(f64::from(film.x), f64::from(film.y));
        Vec2::new((2.0 * f.x / w - 1.0) as f32, (1.0 - 2.0 * f.y / h) as f32)
    }

    /// The camera ray through film position `film` (pixels from the top-left corner), with
    /// `lens` ∈ [0,1)² choosing the point on the aperture (ignored unless thin lens).
    pub fn generate_ray(&self, film: Vec2, lens: Vec2) -> Ray {
        let ndc = self.film_to_ndc(film);
        let (p00, p11) = (self.proj.x_axis.x, self.proj.y_axis.y);
        match self.projection {
            Projection::Perspective { .. } => {
                let d = Vec3::new(ndc.x / p00, ndc.y / p11, -1.0);
                Ray::new(self.eye, self.world_from_camera * d)
            }
            Projection::Orthographic { .. } => {
                // Invert x_n = P₀₀·x + P₀₃ (and y): the eye-space point on the near side.
                let (t0, t1) = (self.proj.w_axis.x, self.proj.w_axis.y);
                let pe = Vec3::new((ndc.x - t0) / p00, (ndc.y - t1) / p11, 0.0);
                Ray::new(
                    self.eye + self.world_from_camera * pe,
                    self.world_from_camera * Vec3::NEG_Z,
                )
            }
            Projection::ThinLens {
                lens_radius,
                focal_distance,
                ..
            } => {
                let d = Vec3::new(ndc.x / p00, ndc.y / p11, -1.0);
                // The pinhole ray meets the focal plane z = −focal at focal·d (d.z = −1); every
                // lens point aims there, so that plane is sharp.
                let focus = focal_distance * d;
                let l = lens_radius * sample_concentric_disk(lens);
                let o = Vec3::new(l.x, l.y, 0.0);
                Ray::new(
                    self.eye + self.world_from_camera * o,
                    self.world_from_camera * (focus - o),
                )
            }
        }
    }

    /// The ray through the centre of pixel `(i, j)` (row `j` from the top).
    pub fn pixel_ray(&self, i: u32, j: u32) -> Ray {
        self.generate_ray(Vec2::new(i as f32 + 0.5, j as f32 + 0.5), Vec2::splat(0.5))
    }
}

/// Shirley–Chiu concentric map of `[0,1)²` onto the unit disk (area preserving, low
/// distortion), pbrt `SampleUniformDiskConcentric`.
pub fn sample_concentric_disk(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o == Vec2::ZERO {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, std::f32::consts::FRAC_PI_4 * (o.y / o.x))
    } else {
        (
            o.y,
            std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (o.x / o.y),
        )
    };
    r * Vec2::new(theta.cos(), theta.sin())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    fn pinhole(w: u32, h: u32) -> Camera {
        Camera::new(
            Projection::Perspective { fov_y_deg: 39.3077 },
            Vec3::new(0.3, 0.4, 3.9),
            Vec3::new(0.0, -0.1, 0.0),
            Vec3::Y,
            (w, h),
            (0.01, 100.0),
        )
        .unwrap()
    }

    #[test]
    fn pinhole_rays_project_to_their_pixel_centres() {
        // Points along each pixel-centre ray, pushed through the rasterizer's P·V and the GL
        // viewport (with y flipped to rows from the top), land on that centre. f32 rounding of
        // the matrices and the projection: measured max 4.2e-5 px at 3 distances; bound 1e-3.
        let cam = pinhole(64, 48);
        let pv = cam.proj * cam.view;
        let mut worst = 0.0f32;
        for j in 0..cam.height {
            for i in 0..cam.width {
                let r = cam.pixel_ray(i, j);
                for t in [0.5f32, 3.0, 20.0] {
                    let p = r.at(t / r.direction.length());
                    let c = pv * Vec4::new(p.x, p.y, p.z, 1.0);
                    let ndc = c.truncate() / c.w;
                    let x = (ndc.x + 1.0) * 0.5 * cam.width as f32;
                    let y = cam.height as f32 - (ndc.y + 1.0) * 0.5 * cam.height as f32;
                    worst = worst
                        .max((x - (i as f32 + 0.5)).abs())
                        .max((y - (j as f32 + 0.5)).abs());
                }
            }
        }
        assert!(worst < 1e-3, "{worst} px");
    }

    #[test]
    fn pinhole_centre_pixel_looks_at_target_and_top_row_is_up() {
        // Odd film: the centre pixel's ray is the view direction.
        let cam = pinhole(65, 49);
        let r = cam.pixel_ray(32, 24);
        let f = (Vec3::new(0.0, -0.1, 0.0) - Vec3::new(0.3, 0.4, 3.9)).normalize();
        assert!((r.direction.normalize() - f).length() < 1e-6);
        // Row 0 is the top of the image: its rays point more upward than the last row's.
        assert!(
            cam.pixel_ray(32, 0).direction.normalize().y
                > cam.pixel_ray(32, 48).direction.normalize().y
        );
    }

    #[test]
    fn orthographic_rays_parallel_and_project_back() {
        let cam = Camera::new(
            Projection::Orthographic {
                left: -2.0,
                right: 2.0,
                bottom: -1.5,
                top: 1.5,
            },
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ZERO,
            Vec3::Y,
            (40, 30),
            (0.1, 10.0),
        )
        .unwrap();
        let a = cam.pixel_ray(0, 0);
        let b = cam.pixel_ray(39, 29);
        assert_eq!(a.direction, b.direction);
        // Pixel (0,0) centre: x = −2 + 0.05·2, y = 1.5 − 0.05·1.5 in eye space.
        assert!((a.origin - Vec3::new(-1.95, 1.45, 5.0)).length() < 1e-6);
    }

    #[test]
    fn thin_lens_rays_converge_on_the_focal_plane() {
        let cam = Camera::new(
            Projection::ThinLens {
                fov_y_deg: 40.0,
                lens_radius: 0.2,
                focal_distance: 4.0,
            },
            Vec3::ZERO,
            Vec3::NEG_Z,
            Vec3::Y,
            (32, 32),
            (0.1, 100.0),
        )
        .unwrap();
        let film = Vec2::new(7.5, 20.5);
        let pin = cam.generate_ray(film, Vec2::splat(0.5));
        let focus = pin.at(4.0 / -pin.direction.z);
        for k in 0..16 {
            let u = Vec2::new((k % 4) as f32 / 4.0 + 0.1, (k / 4) as f32 / 4.0 + 0.1);
            let r = cam.generate_ray(film, u);
            let p = r.at((4.0 - -r.origin.z) / -r.direction.z);
            assert!((p - focus).length() < 1e-5, "{p} vs {focus}");
        }
        assert!(
            Camera::new(
                Projection::ThinLens {
                    fov_y_deg: 40.0,
                    lens_radius: -1.0,
                    focal_distance: 4.0
                },
                Vec3::ZERO,
                Vec3::NEG_Z,
                Vec3::Y,
                (8, 8),
                (0.1, 1.0)
            )
            .is_err()
        );
    }

    #[test]
    fn concentric_disk_stays_in_disk() {
        for i in 0..33 {
            for j in 0..33 {
                let p = sample_concentric_disk(Vec2::new(i as f32 / 32.0, j as f32 / 32.0));
                assert!(p.length() <= 1.0 + 1e-6);
            }
        }
    }
}
