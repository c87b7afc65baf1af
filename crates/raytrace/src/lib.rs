//! # infographe-raytrace
//!
//! The ray-tracing chapters of the course (L'IDÉE DU LANCER DE RAYONS, LES INTERSECTIONS,
//! L'ÉCLAIRAGE DIRECT, LES ARBRES BSP, LES LUMIÈRES SURFACIQUES) with robust numerics:
//!
//! - [`ray`]: rays, hit records whose points carry rounding-error bounds, and secondary rays
//!   offset by those bounds (pbrt-v4), never by a fixed epsilon.
//! - [`triangle`]: the watertight ray–triangle test (Woop, Benthin & Wald 2013) with the f64
//!   fallback on zero edge functions.
//! - [`shapes`]: sphere (the course's quadratic in the stable form of Ray Tracing Gems ch. 7),
//!   plane, parallelogram, disk, box.
//! - [`mesh`]: indexed triangle meshes with barycentric interpolation of normals and UVs.
//! - [`bvh`]: obvhs-built BVH with a conservative traversal; [`bvh8`]: the 8-wide triangle BVH
//!   that meshes trace (4-triangle SoA leaves, AVX2 chosen at run time, results equal to brute
//!   force bit for bit); [`kdtree`]: the course's BSP tree for rays as an SAH kd-tree, for
//!   comparison.
//! - [`scene`]: instances with transforms (object-space rays, normals by the inverse
//!   transpose) over a top-level BVH.
//! - [`camera`]: pinhole matching the rasterizer's `look_at`·`perspective_gl` pixel for
//!   pixel, orthographic, thin lens.
//! - [`cornell`]: the project's Cornell box (Mitsuba 3's) as a test and benchmark scene.
//! - [`render`]: deterministic parallel tile rendering with a progress callback.
//! - [`integrators`]: ray casting with Phong, Whitted (shadows, mirrors, Fresnel refraction),
//!   direct lighting from area lights by sampling points on the light.
//!
//! Conventions: right-handed world, column vectors, f32 fast path; framebuffer pixel centres at
//! half-integers, row 0 at the top of the image; linear colour.

pub mod bvh;
pub mod bvh4;
pub mod bvh8;
pub mod camera;
pub mod cornell;
pub mod error;
pub mod integrators;
pub mod kdtree;
pub mod mesh;
pub mod ray;
pub mod render;
pub mod scene;
pub mod shapes;
pub mod triangle;

#[cfg(test)]
mod raster_compare;
#[cfg(test)]
mod testing;
// The shared workload file (`workload.rs`) names this crate by its public path, as the bench
// and the example do.
#[cfg(test)]
extern crate self as infographe_raytrace;

pub use error::RaytraceError;
pub use ray::{PointErr, Ray, SurfaceHit};
