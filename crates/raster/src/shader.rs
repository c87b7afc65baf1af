//! Shader interfaces: a vertex shader producing a clip-space position and the varyings it
//! declares, and a fragment shader that returns a colour or discards.
//!
//! Only the declared varyings are stored, clipped and interpolated ("skip what is not
//! needed"): a shader declaring none costs nothing per fragment beyond depth.

use crate::ColorFormat;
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
    /// The colour this shader returns for every fragment, when it is one constant: it never
    /// discards and writes no depth, and [`shade`](Self::shade) returns `Some` of this
    /// colour whatever its input. The pipeline then stores fully covered blocks without
    /// calling the shader, the colour quantised and prepared once per draw (what a shader
    /// compiler does with `color = c` for a uniform `c`). `None`, the default, for every other
    /// shader.
    fn constant_color(&self) -> Option<Vec4> {
        None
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
    /// Shades the fragments of a fully covered 4×4 block at once (the pipeline calls it for
    /// such blocks of single-sample targets when the shader does not write depth), with every
    /// input as 16 lanes, so that a shader written over lanes vectorises across pixels (what a
    /// GPU's SIMD lanes, or llvmpipe's JIT-compiled shaders, do). It must write into `out`
    /// what [`shade`](Self::shade) (or [`shade_quad`](Self::shade_quad) with derivatives) would
    /// return for each pixel of `block.mask` (`out.mask` = the pixels not discarded; `out`
    /// starts with mask 0). The default does exactly that, fragment by fragment (quad by quad
    /// with derivatives).
    #[inline(always)]
    fn shade_block(&self, block: &BlockInput<'_>, out: &mut BlockOutput) {
        shade_block_per_fragment(self, block, out);
    }
}

/// The centre of pixel `(x, y)` in window (row) coordinates.
#[inline(always)]
pub(crate) fn pixel_centre(x: i32, y: i32) -> Vec2 {
    Vec2::new(x as f32 + 0.5, y as f32 + 0.5)
}

/// Barycentrics in the input vertex order from those of the oriented vertices, `l(k)` for
/// oriented vertex `k` (`order[k]` is its input position). A scatter: the equivalent gather
/// (`order` is its own inverse) measured 5–10% slower on the fill paths, where the shader
/// never reads the result, and no faster on the textured one.
#[inline(always)]
pub(crate) fn input_barycentrics(order: &[u8; 3], l: impl Fn(usize) -> f32) -> Vec3 {
    let mut b = [0.0f32; 3];
    for k in 0..3 {
        b[order[k] as usize] = l(k);
    }
    Vec3::from_array(b)
}

/// The barycentric coordinate of pixel `t` of a full block from its edge's exact values: row
/// starts plus column offsets (see `pipeline::FullSetup::rows_cols`), over the area. The one
/// expression every full-block path uses, so that they agree bit for bit.
#[inline(always)]
pub(crate) fn lane_lambda(rows: &[f64; 4], cols: &[f64; 4], inv_area: f64, t: usize) -> f32 {
    ((rows[t >> 2] + cols[t & 3]) * inv_area) as f32
}

/// A fully covered 4×4 pixel block as a block shader sees it ([`FragmentShader::shade_block`]):
/// every per-pixel value as 16 lanes, pixel `t` at `(x + t % 4, y + t / 4)` (row-major in
/// storage rows). Its 2×2 quads are the pixels {0, 1, 4, 5}, {2, 3, 6, 7}, {8, 9, 12, 13} and
/// {10, 11, 14, 15} (quad `q` starts at pixel [`BlockInput::quad_origin`]`(q)`).
#[derive(Debug)]
pub struct BlockInput<'a> {
    /// Column of the block's top-left pixel.
    pub x: u32,
    /// Row of the block's top-left pixel (storage row).
    pub y: u32,
    /// The fragments to shade (bit `t` for pixel `t`): those that passed the early depth
    /// test. The other lanes hold the same kind of values (they are the block's helper
    /// invocations) and may be shaded; their results are ignored.
    pub mask: u16,
    /// The window depth's column and row terms ([`BlockInput::depth`]).
    pub(crate) depth: ([f64; 4], [f64; 4]),
    /// The interpolated varyings, one 16-lane row per declared varying (`varyings[k][t]`).
    pub varyings: &'a [[f32; 16]],
    /// Each edge's exact values at the block as row starts and column offsets (see
    /// `pipeline::FullSetup::rows_cols`): [`BlockInput::barycentric`] forms the screen-space
    /// barycentrics from them on demand, with the expression the pipeline's interpolation
    /// uses ([`lane_lambda`]), so that shaders that never read them cost nothing.
    pub(crate) edges: &'a [([f64; 4], [f64; 4]); 3],
    /// The inverse of the triangle's doubled area in edge-function units.
    pub(crate) inv_area: f64,
    /// For each oriented vertex, its input position.
    pub(crate) order: [u8; 3],
    /// Whether the triangle is front-facing.
    pub front_facing: bool,
    /// The index of the input triangle.
    pub primitive: u32,
}

impl BlockInput<'_> {
    /// Pixel `t`'s window depth (formed on demand: a block whose depth test was decided
    /// for the whole block never computed it otherwise).
    #[inline(always)]
    pub fn depth(&self, t: usize) -> f32 {
        (self.depth.0[t & 3] + self.depth.1[t >> 2]) as f32
    }

    /// The first (top-left) pixel of quad `q` (0..4): 0, 2, 8, 10.
    #[inline(always)]
    pub fn quad_origin(q: usize) -> usize {
        8 * (q >> 1) + 2 * (q & 1)
    }

    /// The quad of pixel `t`.
    #[inline(always)]
    pub fn quad_of(t: usize) -> usize {
        ((t >> 3) << 1) | ((t & 3) >> 1)
    }

    /// Coarse x derivative of varying `k` on quad `q` (right − left of the quad's top row),
    /// the value [`FragmentInput::ddx`] holds for the quad's fragments.
    #[inline(always)]
    pub fn ddx(&self, k: usize, q: usize) -> f32 {
        let t = Self::quad_origin(q);
        self.varyings[k][t + 1] - self.varyings[k][t]
    }

    /// Coarse y derivative of varying `k` on quad `q` (bottom − top of its left column).
    #[inline(always)]
    pub fn ddy(&self, k: usize, q: usize) -> f32 {
        let t = Self::quad_origin(q);
        self.varyings[k][t + 4] - self.varyings[k][t]
    }

    /// The screen-space barycentrics of pixel `t` in the input vertex order
    /// ([`FragmentInput::barycentric`]).
    #[inline(always)]
    pub fn barycentric(&self, t: usize) -> Vec3 {
        let lane = |k: usize| lane_lambda(&self.edges[k].0, &self.edges[k].1, self.inv_area, t);
        let l = [lane(0), lane(1), lane(2)];
        input_barycentrics(&self.order, |k| l[k])
    }

    /// The [`FragmentInput`] of pixel `t` of a block without varyings (its varying and
    /// derivative slices are empty).
    #[inline(always)]
    pub fn fragment_flat(&self, t: usize) -> FragmentInput<'_> {
        self.input(t, &[], (&[], &[]))
    }

    /// The [`FragmentInput`] of pixel `t`, its varyings and (with `derivatives`) its quad's
    /// derivatives copied into `scratch`: what the per-fragment path hands the shader for the
    /// same pixel, bit for bit.
    #[inline(always)]
    pub fn fragment<'s>(
        &'s self,
        t: usize,
        derivatives: bool,
        scratch: &'s mut FragmentScratch,
    ) -> FragmentInput<'s> {
        let n = self.varyings.len();
        let q = Self::quad_of(t);
        for k in 0..n {
            scratch.v[k] = self.varyings[k][t];
        }
        if derivatives {
            for k in 0..n {
                scratch.ddx[k] = self.ddx(k, q);
                scratch.ddy[k] = self.ddy(k, q);
            }
        }
        self.input(t, &scratch.v[..n], (&scratch.ddx[..n], &scratch.ddy[..n]))
    }

    /// Pixel `t`'s [`FragmentInput`] around the given varyings and derivatives.
    #[inline(always)]
    fn input<'s>(
        &'s self,
        t: usize,
        varyings: &'s [f32],
        (ddx, ddy): (&'s [f32], &'s [f32]),
    ) -> FragmentInput<'s> {
        let (x, y) = (self.x + (t & 3) as u32, self.y + (t >> 2) as u32);
        FragmentInput {
            x,
            y,
            position: pixel_centre(x as i32, y as i32),
            depth: self.depth(t),
            varyings,
            ddx,
            ddy,
            barycentric: self.barycentric(t),
            front_facing: self.front_facing,
            primitive: self.primitive,
        }
    }
}

/// Storage for one fragment's varyings and derivatives, for [`BlockInput::fragment`].
#[derive(Debug, Clone, Copy)]
pub struct FragmentScratch {
    v: [f32; MAX_VARYINGS],
    ddx: [f32; MAX_VARYINGS],
    ddy: [f32; MAX_VARYINGS],
}

impl Default for FragmentScratch {
    fn default() -> Self {
        FragmentScratch {
            v: [0.0; MAX_VARYINGS],
            ddx: [0.0; MAX_VARYINGS],
            ddy: [0.0; MAX_VARYINGS],
        }
    }
}

/// What a block shader returns: a linear RGBA colour per pixel and the pixels it wrote (a
/// subset of the input mask; the others are discarded). Written through [`BlockOutput::set`],
/// [`BlockOutput::set_planes`] or, for one colour over the whole block,
/// [`BlockOutput::set_uniform`], which lets the pipeline quantise and blend that colour once
/// instead of finding out lane by lane that all sixteen are equal; a shader whose colours
/// are RGBA8 codes already (an 8-bit texture filter's) hands them over with
/// [`BlockOutput::set_rgba8`], which an RGBA8 target stores without decoding and encoding.
#[derive(Debug, Clone, Copy)]
pub struct BlockOutput {
    color: [Vec4; 16],
    mask: u16,
    /// `Some(c)` when every written pixel has colour `c` (then `color` is not read).
    uniform: Option<Vec4>,
    /// When `rgba8`, the colours are the unorm8 codes `codes` (then `color` is not read).
    codes: [u32; 16],
    rgba8: bool,
    /// The last uniform colour's unorm8 encoding, kept across blocks and primitives (keyed
    /// by the colour: quantising exactly costs ~45 instructions; comparing, 3).
    pub(crate) memo8: Option<([u32; 4], u32)>,
    /// The last uniform source of the unorm8 over operator, prepared (likewise kept).
    pub(crate) over8: Option<crate::lanes::OverSource>,
}

impl Default for BlockOutput {
    fn default() -> Self {
        BlockOutput {
            color: [Vec4::ZERO; 16],
            mask: 0,
            uniform: None,
            codes: [0; 16],
            rgba8: false,
            memo8: None,
            over8: None,
        }
    }
}

impl BlockOutput {
    /// Sets pixel `t`'s colour and marks it written.
    #[inline(always)]
    pub fn set(&mut self, t: usize, c: Vec4) {
        self.flatten();
        self.color[t] = c;
        self.mask |= 1 << t;
    }

    /// Sets the colours from four 16-lane planes (R, G, B, A; `planes[c][t]`), the form a
    /// shader computing across lanes produces, and marks the pixels `mask` written.
    #[inline(always)]
    pub fn set_planes(&mut self, planes: &[[f32; 16]; 4], mask: u16) {
        self.flatten();
        for (t, c) in self.color.iter_mut().enumerate() {
            *c = Vec4::new(planes[0][t], planes[1][t], planes[2][t], planes[3][t]);
        }
        self.mask |= mask;
    }

    /// Sets the pixels `mask` to colour `c`: with no other write to the block, it is shaded
    /// uniformly (a later [`set`](Self::set) or [`set_planes`](Self::set_planes) keeps `c` in
    /// the pixels it does not overwrite).
    #[inline(always)]
    pub fn set_uniform(&mut self, c: Vec4, mask: u16) {
        if self.mask == 0 {
            self.uniform = Some(c);
        } else {
            self.flatten();
            for t in 0..16 {
                if mask & (1 << t) != 0 {
                    self.color[t] = c;
                }
            }
        }
        self.mask |= mask;
    }

    /// Sets the pixels `mask` to the colours whose RGBA8 encodings are `codes` (one
    /// little-endian word per pixel, R in the low byte): pixel `t` gets exactly the colour
    /// `ColorFormat::Rgba8Unorm.decode_packed(codes[t])`, each channel `c/255`. The same
    /// image as [`set`](Self::set) with those colours, in every target format and blend
    /// state; an RGBA8 target stores or blends the codes as they are.
    #[inline(always)]
    pub fn set_rgba8(&mut self, codes: &[u32; 16], mask: u16) {
        if self.mask == 0 {
            self.codes = *codes;
            self.rgba8 = true;
        } else {
            self.flatten();
            for t in 0..16 {
                if mask & (1 << t) != 0 {
                    self.color[t] = ColorFormat::Rgba8Unorm.decode_packed(codes[t]);
                }
            }
        }
        self.mask |= mask;
    }

    /// The pixels written.
    #[inline(always)]
    pub fn mask(&self) -> u16 {
        self.mask
    }

    /// Pixel `t`'s colour (meaningful when `t` is in [`mask`](Self::mask)).
    #[inline(always)]
    pub fn color(&self, t: usize) -> Vec4 {
        if self.rgba8 {
            return ColorFormat::Rgba8Unorm.decode_packed(self.codes[t]);
        }
        self.uniform.unwrap_or(self.color[t])
    }

    /// The colour of every written pixel, when the block was shaded uniformly.
    #[inline(always)]
    pub(crate) fn uniform(&self) -> Option<Vec4> {
        self.uniform
    }

    /// The colours as 16 lanes (only meaningful when neither [`uniform`](Self::uniform) nor
    /// [`rgba8`](Self::rgba8): [`flatten_codes`](Self::flatten_codes) first).
    #[inline(always)]
    pub(crate) fn colors(&self) -> &[Vec4; 16] {
        &self.color
    }

    /// The codes of a block written by [`set_rgba8`](Self::set_rgba8) alone.
    #[inline(always)]
    pub(crate) fn rgba8(&self) -> Option<&[u32; 16]> {
        self.rgba8.then_some(&self.codes)
    }

    /// Decodes a block's codes into its colours (for a target that is not RGBA8).
    #[inline(always)]
    pub(crate) fn flatten_codes(&mut self) {
        if self.rgba8 {
            self.flatten();
        }
    }

    /// Starts a block: nothing written.
    #[inline(always)]
    pub(crate) fn clear(&mut self) {
        self.mask = 0;
        self.uniform = None;
        self.rgba8 = false;
    }

    /// Turns a uniform or coded block into per-pixel colours before a per-pixel write.
    #[inline(always)]
    fn flatten(&mut self) {
        if let Some(c) = self.uniform.take() {
            self.color = [c; 16];
        }
        if self.rgba8 {
            self.rgba8 = false;
            for t in 0..16 {
                self.color[t] = ColorFormat::Rgba8Unorm.decode_packed(self.codes[t]);
            }
        }
    }
}

/// A fragment shader writing one colour everywhere: the course's flat fill, and what a
/// shader compiler makes of `color = c` with a uniform `c`. It declares the colour
/// ([`FragmentShader::constant_color`]), so that an RGBA8 target without blending or with
/// "over" stores it, quantised once per draw, without calling the shader; elsewhere its block
/// entry point shades a block with one [`BlockOutput::set_uniform`].
#[derive(Debug, Clone, Copy)]
pub struct ConstantColor(pub Vec4);

impl FragmentShader for ConstantColor {
    fn constant_color(&self) -> Option<Vec4> {
        Some(self.0)
    }

    fn shade(&self, _: &FragmentInput<'_>) -> Option<FragmentOutput> {
        Some(FragmentOutput {
            color: self.0,
            depth: None,
        })
    }

    #[inline(always)]
    fn shade_block(&self, block: &BlockInput<'_>, out: &mut BlockOutput) {
        out.set_uniform(self.0, block.mask);
    }
}

/// [`FragmentShader::shade_block`]'s default: the block's fragments through
/// [`shade`](FragmentShader::shade) one by one (through [`shade_quad`](FragmentShader::shade_quad)
/// quad by quad with derivatives). A shader overriding `shade_block` for some draws calls it
/// for the others.
#[inline(always)]
pub fn shade_block_per_fragment<FS: FragmentShader + ?Sized>(
    fs: &FS,
    block: &BlockInput<'_>,
    out: &mut BlockOutput,
) {
    if !fs.uses_derivatives() {
        let mut scratch = FragmentScratch::default();
        // A full mask as a straight loop over the 16 lanes (which the compiler unrolls, and
        // for a shader that ignores its input reduces to the stores of one colour), others
        // bit by bit. Plain loops over an always-inlined body: the same code through a
        // closure was left as a call per lane, computing the inputs nobody read.
        if block.mask == u16::MAX {
            for t in 0..16 {
                shade_lane(fs, block, t, &mut scratch, out);
            }
        } else {
            let mut bits = block.mask;
            while bits != 0 {
                let t = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                shade_lane(fs, block, t, &mut scratch, out);
            }
        }
        return;
    }
    let mut sc = [FragmentScratch::default(); 4];
    for q in 0..4 {
        let t0 = BlockInput::quad_origin(q);
        let ts = [t0, t0 + 1, t0 + 4, t0 + 5];
        if ts.iter().all(|&t| block.mask & (1 << t) == 0) {
            continue;
        }
        let [s0, s1, s2, s3] = &mut sc;
        let frags = [
            block.fragment(ts[0], true, s0),
            block.fragment(ts[1], true, s1),
            block.fragment(ts[2], true, s2),
            block.fragment(ts[3], true, s3),
        ];
        let shaded = fs.shade_quad(&frags);
        for (k, &t) in ts.iter().enumerate() {
            if block.mask & (1 << t) != 0 {
                if let Some(o) = shaded[k] {
                    out.set(t, o.color);
                }
            }
        }
    }
}

/// Shades pixel `t` of a block one fragment at a time (no derivatives).
#[inline(always)]
fn shade_lane<FS: FragmentShader + ?Sized>(
    fs: &FS,
    block: &BlockInput<'_>,
    t: usize,
    scratch: &mut FragmentScratch,
    out: &mut BlockOutput,
) {
    // No varyings: no scratch to fill.
    let shaded = if block.varyings.is_empty() {
        fs.shade(&block.fragment_flat(t))
    } else {
        fs.shade(&block.fragment(t, false, scratch))
    };
    if let Some(o) = shaded {
        out.set(t, o.color);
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
