//! # infographe-texture
//!
//! The course's texture chapter (TEXTURE MAPPING, TILED TEXTURE MAP, LA RECONSTRUCTION,
//! MIPMAPPING, BUMP/NORMAL MAPPING, DISPLACEMENT MAPPING, CUBE MAPPING) as a sampler with GPU
//! semantics that measures its own error:
//!
//! - [`Texture2D`]: linear f32 RGBA or one-channel texels, or 8-bit RGBA texels (GL `RGBA8`
//!   and `SRGB8_ALPHA8`, [`Texture2D::from_rgba8`], 8-bit mip levels, decoded exactly on
//!   lookup: [`texel`]); PNG/JPEG (sRGB decoded to linear before any filtering, or kept
//!   8-bit) and OpenEXR loading ([`io`]); procedural checkerboard, grid, value and Perlin
//!   noise ([`procedural`]).
//! - [`WrapMode`]s and [`Sampler`]s: nearest, bilinear, mipmapped (nearest/linear level),
//!   trilinear, GL-style anisotropic probes and EWA, with λ exactly per OpenGL 4.6 §8.14
//!   ([`lod`]) and the pyramid in one contiguous block built lazily ([`mipmap`]); the common
//!   nearest/bilinear/trilinear cases run a bit-identical fast path ([`fast`]), best reached
//!   through [`Texture2D::bind`] → [`BoundTexture::sample_quad`] for 2×2 pixel quads or
//!   [`BoundTexture::sample_block`] for a rasterizer's 4×4 blocks (SoA).
//! - [`CubeMap`]: GL face selection, seamless filtering, equirect conversion ([`cube`]).
//! - Bump and normal mapping ([`bump`]); displacement mapping on the shared
//!   [`TriangleMesh`] ([`mesh`]: validation, subdivision to an edge length, MikkTSpace-
//!   convention tangents), reused by the raster and ray-tracing crates.
//! - The filters' time-vs-error study on a grazing checkerboard plane ([`study`]).
//!
//! Conventions: colours are linear sRGB `glam::Vec4` (RGBA); `(s, t)` is normalized with
//! `t = 0` at the bottom row of the picture; texel centres at half-integers.
//!
//! **Architecture invariant**: this is the only crate below `scene` that touches files, and
//! only to decode images ([`io`]); nothing here prints or panics on user data.

pub mod bump;
pub mod cube;
pub mod error;
pub mod fast;
pub mod io;
pub mod lod;
pub mod mesh;
pub mod mipmap;
pub mod procedural;
pub mod sampler;
pub mod study;
pub mod texel;
pub mod texture;
pub mod wrap;

pub use cube::{CubeFace, CubeMap};
pub use error::{Origin, TextureError};
pub use io::ColorSpace;
pub use mesh::{MeshError, TriangleMesh};
pub use sampler::{Anisotropy, Filter, FilterPrecision, MipFilter, Sampler};
pub use texture::{BoundTexture, TexelFormat, Texture2D};
pub use wrap::WrapMode;
