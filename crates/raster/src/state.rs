//! Pipeline state: viewport and its matrix convention, culling, depth test, blending,
//! provoking vertex, guard band.

use infographe_math::camera::ClipDepth;

use crate::blend::BlendState;
use crate::setup::FillConvention;

/// Which viewport matrix maps NDC to the window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewportMatrix {
    /// OpenGL/Direct3D `x_w = x + (x_n + 1)·W/2`: pixel edges at integers, centres at `k + ½`
    /// (`infographe_math::camera::viewport_gl`).
    #[default]
    Gl,
    /// The course's matrix `x_w = x_n·W/2 + (W − 1)/2`: pixel centres at integers
    /// (`infographe_math::camera::viewport_course`). It describes the same physical mapping
    /// (NDC −1 is the left edge of pixel 0), so it selects the same pixels up to the rounding
    /// of the different formula; a test checks this.
    Course,
}

/// The viewport rectangle (pixels) and depth range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    /// Left edge.
    pub x: f32,
    /// Top edge (storage rows).
    pub y: f32,
    /// Width (≥ 0, ≤ 2^15).
    pub width: f32,
    /// Height (≥ 0, ≤ 2^15).
    pub height: f32,
    /// Window depth of NDC near (`glDepthRange` n).
    pub min_depth: f32,
    /// Window depth of NDC far (`glDepthRange` f).
    pub max_depth: f32,
}

impl Viewport {
    /// A viewport covering `width × height` pixels from the origin, depth [0, 1].
    pub fn full(width: u32, height: u32) -> Self {
        Viewport {
            x: 0.0,
            y: 0.0,
            width: width as f32,
            height: height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        }
    }
}

/// Which faces are culled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CullMode {
    /// Draw both.
    #[default]
    None,
    /// Cull back faces.
    Back,
    /// Cull front faces.
    Front,
}

/// Which winding (in NDC, y up) is front-facing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrontFace {
    /// Counter-clockwise (OpenGL default).
    #[default]
    Ccw,
    /// Clockwise.
    Cw,
}

/// The depth compare function: the new fragment passes when `new OP stored`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompareFunc {
    /// Never passes.
    Never,
    /// `<` (the course's z-buffer; OpenGL default).
    Less,
    /// `==`.
    Equal,
    /// `<=`.
    LessEqual,
    /// `>` (reversed-Z).
    Greater,
    /// `!=`.
    NotEqual,
    /// `>=`.
    GreaterEqual,
    /// Always passes.
    Always,
}

impl CompareFunc {
    /// Every compare function, in declaration order.
    pub const ALL: [CompareFunc; 8] = [
        CompareFunc::Never,
        CompareFunc::Less,
        CompareFunc::Equal,
        CompareFunc::LessEqual,
        CompareFunc::Greater,
        CompareFunc::NotEqual,
        CompareFunc::GreaterEqual,
        CompareFunc::Always,
    ];

    /// Whether `new` passes against `stored` (depth codes, see
    /// [`DepthFormat::encode`](crate::DepthFormat::encode)).
    #[inline]
    pub fn passes(self, new: u32, stored: u32) -> bool {
        match self {
            CompareFunc::Never => false,
            CompareFunc::Less => new < stored,
            CompareFunc::Equal => new == stored,
            CompareFunc::LessEqual => new <= stored,
            CompareFunc::Greater => new > stored,
            CompareFunc::NotEqual => new != stored,
            CompareFunc::GreaterEqual => new >= stored,
            CompareFunc::Always => true,
        }
    }
}

/// The depth test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DepthState {
    /// The compare function.
    pub func: CompareFunc,
    /// Whether passing fragments write their depth.
    pub write: bool,
}

impl DepthState {
    /// The course's z-buffer: `LESS`, writing (clear depth to 1).
    pub fn less() -> Self {
        DepthState {
            func: CompareFunc::Less,
            write: true,
        }
    }

    /// Reversed-Z: `GREATER`, writing (clear depth to 0, use
    /// `perspective_reversed_z` and [`ClipDepth::ZeroToOne`]).
    pub fn reversed() -> Self {
        DepthState {
            func: CompareFunc::Greater,
            write: true,
        }
    }
}

/// Which vertex of a triangle gives flat varyings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProvokingVertex {
    /// The first (Vulkan, D3D).
    First,
    /// The last (OpenGL default).
    #[default]
    Last,
}

/// Everything that configures a draw besides the shaders and the geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineState {
    /// The viewport; `None` covers the whole target with depth range [0, 1].
    pub viewport: Option<Viewport>,
    /// Which viewport matrix.
    pub viewport_matrix: ViewportMatrix,
    /// The fill rule and row orientation.
    pub fill: FillConvention,
    /// Face culling.
    pub cull: CullMode,
    /// Front-face winding.
    pub front_face: FrontFace,
    /// NDC depth range of the projection: [−1, 1] (OpenGL) or [0, 1] (reversed-Z, D3D).
    pub clip_depth: ClipDepth,
    /// The depth test; `None` disables it (and depth writes).
    pub depth: Option<DepthState>,
    /// Blending; `None` writes the shader's colour.
    pub blend: Option<BlendState>,
    /// Shade every covered sample (super-sampling) instead of once per pixel (MSAA).
    pub sample_shading: bool,
    /// The provoking vertex of flat varyings.
    pub provoking: ProvokingVertex,
    /// Clip x and y against a guard band (2^18 pixels around the viewport) instead of the
    /// viewport's edges; `false` clips exactly at the frustum's side planes.
    pub guard_band: bool,
}

impl Default for PipelineState {
    fn default() -> Self {
        PipelineState {
            viewport: None,
            viewport_matrix: ViewportMatrix::Gl,
            fill: FillConvention::TopLeftYDown,
            cull: CullMode::None,
            front_face: FrontFace::Ccw,
            clip_depth: ClipDepth::NegOneToOne,
            depth: Some(DepthState::less()),
            blend: None,
            sample_shading: false,
            provoking: ProvokingVertex::Last,
            guard_band: true,
        }
    }
}
