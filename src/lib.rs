//! # infographe
//!
//! The facade of the workspace: one dependency that re-exports every topic crate under the
//! course's chapter names. The README follows (its Rust examples are doctests, so it cannot
//! drift from the code).
#![doc = include_str!("../README.md")]

pub use infographe_color as color;
pub use infographe_curves as curves;
pub use infographe_lighting as lighting;
pub use infographe_math as math;
pub use infographe_raster as raster;
pub use infographe_raytrace as raytrace;
pub use infographe_texture as texture;
