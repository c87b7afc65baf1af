//! # infographe-math
//!
//! The first chapter of the course as a library: transforms written in the course's notation
//! (`Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)`), their algebra (closed-form inverses, the
//! composition identities, commutation), frames and changes of coordinates, homogeneous
//! coordinates, camera and viewport matrices, the invariants of each transform, and the
//! robust-float toolkit the renderers rely on.
//!
//! Conventions (written once, here and in the README): right-handed world and eye space,
//! column vectors (`p' = M·p`), column-major storage (glam), degrees in the course notation and
//! radians nowhere unless a name says so, OpenGL clip space by default (z ∈ [-w, w]).
//!
//! glam is re-exported so that users name the same vector types as the library.

pub use glam;

pub mod affine;
pub mod camera;
pub mod float;
pub mod frame;
pub mod geometry;
pub mod homogeneous;
pub mod identities;
pub mod invariants;
pub mod random;
pub mod stack;
pub mod transform;

#[cfg(feature = "proptest")]
pub mod arbitrary;

pub use transform::{Transform, TransformError};
