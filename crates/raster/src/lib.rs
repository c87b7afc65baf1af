//! infographe-raster: the course's rasterization pipeline, from vertices to pixels, exact and
//! fast.
//!
//! The stages ("PIPELINE: PLUS DE DÉTAILS"): a [`VertexShader`] produces clip-space positions
//! and declared varyings; triangles are clipped in homogeneous space ([`clip`]), divided by
//! `w` and mapped by the viewport ([`ViewportMatrix`]: OpenGL's or the course's), culled,
//! snapped to 8 sub-pixel bits and set up with integer edge functions and the top-left fill
//! rule ([`setup`]); the hierarchical walk finds covered pixels tile by tile in parallel;
//! varyings are interpolated perspective-correctly (or not, or flat); the z-buffer test
//! ([`DepthFormat`], [`CompareFunc`]), the [`FragmentShader`] and [`BlendState`] finish the
//! fragment. Anti-aliasing uses the [`SamplePattern`] of the [`RenderTarget`]: per-pixel
//! shading (MSAA) or per-sample shading (super-sampling). [`line`](mod@line) draws lines (DDA,
//! Bresenham, wide and antialiased), [`polygon`] fills arbitrary polygons.
//!
//! # Conventions
//! - Clip space is OpenGL's (`−w ≤ x, y, z ≤ w`) by default; [`ClipDepth::ZeroToOne`] with
//!   [`DepthState::reversed`] and `perspective_reversed_z` gives reversed-Z.
//! - The framebuffer's row 0 is the top row ([`FillConvention::TopLeftYDown`], D3D/Vulkan) or
//!   the bottom row ([`FillConvention::GlBottomUp`], OpenGL read-back order); pixel centres are
//!   at `k + ½`, vertices are snapped to 1/256 pixel, and the top-left rule decides ties.
//! - Colours are linear f32 RGBA, unclamped, in shaders and blending; the target stores them
//!   as f32 (the default) or quantised to 8-bit unorm/sRGB ([`ColorFormat`]).
//! - Results are bit-identical for any number of rayon threads.
//!
//! # Architecture invariants
//! - Coverage is decided by exact integer arithmetic only: no float enters the inside test.
//! - Every fast path (i32 edge functions, hierarchical blocks, the single-sample and full-block
//!   shading paths, the over-blend formula) has a test proving it bit-identical to its
//!   general path.
//! - This crate does no I/O and never prints; bad input gives a [`RasterError`] or a counted,
//!   dropped triangle, never a panic.
//!
//! ```
//! use infographe_raster::*;
//! use glam::Vec4;
//!
//! let mut target = RenderTarget::new(8, 8, DepthFormat::F32).unwrap();
//! let vs = VertexFn::new(&[], |p: &Vec4, _: &mut [f32]| *p);
//! let fs = FragmentFn::new(|_| Some(Vec4::ONE));
//! let tri = [Vec4::new(-1.0, -1.0, 0.0, 1.0), Vec4::new(1.0, -1.0, 0.0, 1.0), Vec4::new(-1.0, 1.0, 0.0, 1.0)];
//! let stats = draw(&mut target, &PipelineState::default(), &vs, &fs, &tri, &[0, 1, 2]).unwrap();
//! // The lower-left half of the 64 pixels: the 28 centres strictly below the diagonal. The 8
//! // centres on the diagonal lie on this triangle's right edge, so the top-left rule leaves
//! // them to the neighbouring triangle.
//! assert_eq!(stats.fragments, 28);
//! ```

// Edge, vertex and sample loops index several parallel arrays by the same small index
// (`edges[i]`, `e[i]`, `v[i]`), which reads like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod blend;
pub mod clip;
pub mod color;
pub mod error;
mod lanes;
pub mod line;
pub mod pipeline;
pub mod polygon;
pub mod sample;
pub mod setup;
pub mod shader;
pub mod state;
pub mod target;

#[cfg(test)]
mod tests;

pub use blend::{BlendEquation, BlendFactor, BlendState};
pub use color::ColorFormat;
pub use error::RasterError;
pub use infographe_math::camera::ClipDepth;
pub use pipeline::{DrawStats, draw};
pub use sample::SamplePattern;
pub use setup::{FillConvention, PixelRect, TriangleSetup};
pub use shader::{
    BlockInput, BlockOutput, ConstantColor, FragmentFn, FragmentInput, FragmentOutput,
    FragmentScratch, FragmentShader, Interpolation, VertexFn, VertexShader,
    shade_block_per_fragment,
};
pub use state::{
    CompareFunc, CullMode, DepthState, FrontFace, PipelineState, ProvokingVertex, Viewport,
    ViewportMatrix,
};
pub use target::{DepthFormat, RenderTarget};
