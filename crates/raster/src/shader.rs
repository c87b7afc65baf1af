//! Shader interfaces: a vertex shader producing a clip-space position and the varyings it
//! declares, and a fragment shader that returns a colour or discards.
//!
//! Only the declared varyings are stored, clipped and interpolated ("skip what is not
//! needed"): a shader declaring none costs nothing per fragment beyond depth.

use glam::{Vec2, Vec3, Vec4};

/// Most varyings (f32 components) a vertex shader may declare.
pub const MAX_VARYINGS: usize = 16;

/// How a varying is interpolated across a triangle (GLSL qualifiers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Perspective-correct: `s = Σ αᵢ sᵢ/wᵢ / Σ αᵢ/wᵢ` (the course's formula; GLSL `smooth`).
    Perspective,
    /// Linear in screen space (GLSL `noperspective`).
    NoPerspective,
    /// Constant, the provoking vertex's value (GLSL `flat`).
    Flat,
}

/// A vertex shader: maps one input vertex to a clip-space position and writes its declared
/// varyings (`varyings.len() == self.varyings().len()`).
pub trait VertexShader: Sync {
    /// The input vertex type.
    type Vertex: Sync;
    /// The declared varyings, one entry per f32 component.
    fn varyings(&self) -> &[Interpolation];
    /// Shades one vertex: returns the clip-space position.
    fn shade(&self, vertex: &Self::Vertex, varyings: &mut [f32]) -> Vec4;
}

/// A vertex shader made of a closure and a varying declaration.
pub struct VertexFn<V, F> {
    varyings: Vec<Interpolation>,
    f: F,
    _vertex: std::marker::PhantomData<fn(&V)>,
}

impl<V, F> VertexFn<V, F>
where
    F: Fn(&V, &mut [f32]) -> Vec4 + Sync,
{
    /// Wraps `f` declaring `varyings`.
    pub fn new(varyings: &[Interpolation], f: F) -> Self {
        VertexFn {
            varyings: varyings.to_vec(),
            f,
            _vertex: std::marker::PhantomData,
        }
    }
}

impl<V: Sync, F> VertexShader for VertexFn<V, F>
where
    F: Fn(&V, &mut [f32]) -> Vec4 + Sync,
{
    type Vertex = V;
    fn varyings(&self) -> &[Interpolation] {
        &self.varyings
    }
    fn shade(&self, vertex: &V, varyings: &mut [f32]) -> Vec4 {
        (self.f)(vertex, varyings)
    }
}

/// What a fragment shader sees.
#[derive(Debug)]
pub struct FragmentInput<'a> {
    /// Pixel column.
    pub x: u32,
    /// Pixel row (storage row: see [`FillConvention`](crate::FillConvention)).
    pub y: u32,
    /// The shading position in window (row) coordinates, pixels: the pixel centre, or the
    /// sample position with per-sample shading.
    pub position: Vec2,
    /// Window depth at the shading position, in [0, 1].
    pub depth: f32,
    /// The interpolated varyings.
    pub varyings: &'a [f32],
    /// Screen-space x derivative of each varying from the 2×2 pixel quad (coarse:
    /// right − left of the quad's top row); zeros unless the shader asks for derivatives.
    pub ddx: &'a [f32],
    /// Screen-space y derivative (bottom − top of the quad's left column, per storage row).
    pub ddy: &'a [f32],
    /// Screen-space barycentric coordinates (linear, not perspective-corrected) of the
    /// triangle's vertices in their input order.
    pub barycentric: Vec3,
    /// Whether the triangle is front-facing.
    pub front_facing: bool,
    /// The index of the input triangle (`indices[3·primitive ..]`).
    pub primitive: u32,
}

/// A fragment shader's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FragmentOutput {
    /// Linear RGBA.
    pub color: Vec4,
    /// A depth written by the shader (only read when [`FragmentShader::writes_depth`]).
    pub depth: Option<f32>,
}

/// A fragment shader: returns `None` to discard the fragment.
pub trait FragmentShader: Sync {
    /// Whether the shader reads `ddx`/`ddy` (then fragments are shaded in 2×2 quads).
    fn uses_derivatives(&self) -> bool {
        false
    }
    /// Whether the shader writes depth (then the depth test runs after shading, not before).
    fn writes_depth(&self) -> bool {
        false
    }
    /// Shades one fragment.
    fn shade(&self, frag: &FragmentInput<'_>) -> Option<FragmentOutput>;
    /// Shades the four fragments of a 2×2 quad — top-left, top-right, bottom-left,
    /// bottom-right in storage rows — which share their derivatives. The pipeline calls it
    /// for the quads of fully covered blocks when the shader [uses
    /// derivatives](Self::uses_derivatives), and keeps the results of the fragments that
    /// passed the depth test (the others are helper invocations, as on a GPU). The default
    /// shades them one by one; a shader with per-quad work to share (one texture λ per quad:
    /// `infographe_texture::BoundTexture::sample_quad`) overrides it, and must return what
    /// four [`shade`](Self::shade) calls would, so that the image does not depend on which
    /// path a block took.
    fn shade_quad(&self, frags: &[FragmentInput<'_>; 4]) -> [Option<FragmentOutput>; 4] {
        [
            self.shade(&frags[0]),
            self.shade(&frags[1]),
            self.shade(&frags[2]),
            self.shade(&frags[3]),
        ]
    }
}

/// A fragment shader made of a closure returning a colour (or `None` to discard).
pub struct FragmentFn<F> {
    f: F,
    derivatives: bool,
}

impl<F> FragmentFn<F>
where
    F: Fn(&FragmentInput<'_>) -> Option<Vec4> + Sync,
{
    /// Wraps `f` (no derivatives).
    pub fn new(f: F) -> Self {
        FragmentFn {
            f,
            derivatives: false,
        }
    }

    /// Wraps `f`, which reads `ddx`/`ddy`.
    pub fn with_derivatives(f: F) -> Self {
        FragmentFn {
            f,
            derivatives: true,
        }
    }
}

impl<F> FragmentShader for FragmentFn<F>
where
    F: Fn(&FragmentInput<'_>) -> Option<Vec4> + Sync,
{
    fn uses_derivatives(&self) -> bool {
        self.derivatives
    }
    fn shade(&self, frag: &FragmentInput<'_>) -> Option<FragmentOutput> {
        (self.f)(frag).map(|color| FragmentOutput { color, depth: None })
    }
}
