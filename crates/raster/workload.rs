//! The rasterizer's benchmark workloads, shared by `benches/raster.rs` and the
//! `raster_profile` example (each includes this file with `#[path]`), so that the profile
//! measures exactly what the bench does. `reference/llvmpipe_bench.py` builds the same
//! geometry for llvmpipe (same counts and sizes, its own random numbers).
//!
//! Not part of the library.

use glam::{Vec2, Vec4};
use infographe_math::random::SplitMix64;
use infographe_raster::{
    BlendState, BlockInput, BlockOutput, CompareFunc, DepthState, FragmentInput, FragmentOutput,
    FragmentShader, Interpolation, PipelineState, VertexFn, VertexShader, shade_block_per_fragment,
};
use infographe_texture::{BoundTexture, ColorSpace, Texture2D};

/// 1M right triangles with legs of 4.5 px (area ≈ 10 px) on a `w × h` screen, random
/// position, depth and rotation, as clip-space positions (w = 1).
pub fn small_triangles(w: u32, h: u32) -> Vec<Vec4> {
    let mut r = SplitMix64::new(1);
    let mut v = Vec::with_capacity(3_000_000);
    for _ in 0..1_000_000 {
        let (cx, cy) = (r.next_f32() * w as f32, r.next_f32() * h as f32);
        let z = 2.0 * r.next_f32() - 1.0;
        let a = r.next_f32() * std::f32::consts::TAU;
        let (s, c) = a.sin_cos();
        for (dx, dy) in [(0.0, 0.0), (4.5, 0.0), (0.0, 4.5)] {
            let (x, y) = (cx + c * dx - s * dy, cy + s * dx + c * dy);
            v.push(Vec4::new(
                2.0 * x / w as f32 - 1.0,
                1.0 - 2.0 * y / h as f32,
                z,
                1.0,
            ));
        }
    }
    v
}

/// `n` screen-sized triangles: quads covering the screen, from far (z = 0.9) to near.
pub fn screen_triangles(n: usize) -> Vec<Vec4> {
    let mut v = Vec::new();
    for k in 0..n / 2 {
        let z = 0.9 - 1.8 * k as f32 / (n / 2) as f32;
        let q = [
            (-1.0, -1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (-1.0, -1.0),
            (1.0, 1.0),
            (-1.0, 1.0),
        ];
        v.extend(q.iter().map(|(x, y)| Vec4::new(*x, *y, z, 1.0)));
    }
    v
}

/// The state of the depth-tested workloads: LESS, with depth writes unless the draw blends
/// (`blend`: `None` for the fills, the over operator for the blended fill).
pub fn depth_state(blend: Option<BlendState>) -> PipelineState {
    PipelineState {
        blend,
        depth: Some(DepthState {
            func: CompareFunc::Less,
            write: blend.is_none(),
        }),
        ..PipelineState::default()
    }
}

/// The textured workload's vertex shader: clip position, and (s, t) as two perspective
/// varyings.
pub fn textured_vs() -> impl VertexShader<Vertex = (Vec4, Vec2)> {
    VertexFn::new(
        &[Interpolation::Perspective; 2],
        |v: &(Vec4, Vec2), out: &mut [f32]| {
            out[0] = v.1.x;
            out[1] = v.1.y;
            v.0
        },
    )
}

/// The textured workload's texture: a 1024² mipmapped RGBA8 checkerboard of 32 squares per
/// side (llvmpipe's GL_RGBA8 texture: bytes (230, 230, 230, 255) and (25, 51, 76, 255)), or
/// the same texels decoded to f32 storage (`rgba8 = false`; same sampled values).
pub fn checker_texture(rgba8: bool) -> Texture2D {
    let (a, b) = ([230, 230, 230, 255], [25, 51, 76, 255]);
    let tex = if rgba8 {
        infographe_texture::procedural::checkerboard_texture_rgba8(
            1024,
            32,
            a,
            b,
            ColorSpace::Linear,
        )
    } else {
        let f = |c: [u8; 4]| Vec4::from_array(c.map(|v| f32::from(v) / 255.0));
        infographe_texture::procedural::checkerboard_texture(1024, 32, f(a), f(b))
    }
    .expect("a valid texture");
    tex.build_mipmaps();
    tex
}

/// The full-screen quad of the textured workload, clip position and (s, t) ∈ [0, 2] × [0, 1]
/// (the texture minified about 1.9× horizontally at 1920×1080), as two triangles.
pub fn textured_quad() -> (Vec<(Vec4, Vec2)>, [u32; 6]) {
    let v = [
        (-1.0, -1.0, 0.0, 0.0),
        (1.0, -1.0, 2.0, 0.0),
        (1.0, 1.0, 2.0, 1.0),
        (-1.0, 1.0, 0.0, 1.0),
    ]
    .iter()
    .map(|(x, y, s, t)| (Vec4::new(*x, *y, 0.0, 1.0), Vec2::new(*s, *t)))
    .collect();
    (v, [0, 1, 2, 0, 2, 3])
}

/// How the textured shader calls the texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lookup {
    /// `BoundTexture::sample` per fragment (the baseline).
    Pixel,
    /// `BoundTexture::sample_quad` per 2×2 quad (one λ per quad).
    Quad,
    /// `BoundTexture::sample_block` per fully covered 4×4 block (the others per quad).
    Block,
}

/// The textured workload's fragment shader, GLSL `textureGrad(t, uv, dFdx(uv), dFdy(uv))`
/// with the quad's coarse derivatives. Every [`Lookup`] gives the same bits.
#[derive(Clone, Copy)]
pub struct Textured<'a> {
    /// The texture with its trilinear sampler.
    pub tex: BoundTexture<'a>,
    /// The entry point used.
    pub lookup: Lookup,
}

impl Textured<'_> {
    fn grads(f: &FragmentInput<'_>) -> (Vec2, Vec2) {
        (Vec2::new(f.ddx[0], f.ddx[1]), Vec2::new(f.ddy[0], f.ddy[1]))
    }
}

impl FragmentShader for Textured<'_> {
    fn uses_derivatives(&self) -> bool {
        true
    }
    fn shade(&self, f: &FragmentInput<'_>) -> Option<FragmentOutput> {
        let (dx, dy) = Self::grads(f);
        let st = Vec2::new(f.varyings[0], f.varyings[1]);
        Some(FragmentOutput {
            color: self.tex.sample(st, dx, dy),
            depth: None,
        })
    }
    fn shade_quad(&self, f: &[FragmentInput<'_>; 4]) -> [Option<FragmentOutput>; 4] {
        if self.lookup == Lookup::Pixel {
            return [
                self.shade(&f[0]),
                self.shade(&f[1]),
                self.shade(&f[2]),
                self.shade(&f[3]),
            ];
        }
        // Coarse derivatives: the four fragments share them. (Arrays built element by
        // element: `array::map` is not inlined here.)
        let (dx, dy) = Self::grads(&f[0]);
        let st = |k: usize| Vec2::new(f[k].varyings[0], f[k].varyings[1]);
        let c = self.tex.sample_quad([st(0), st(1), st(2), st(3)], dx, dy);
        let out = |color| Some(FragmentOutput { color, depth: None });
        [out(c[0]), out(c[1]), out(c[2]), out(c[3])]
    }
    fn shade_block(&self, b: &BlockInput<'_>, out: &mut BlockOutput) {
        if self.lookup != Lookup::Block {
            shade_block_per_fragment(self, b, out);
            return;
        }
        let dx: [Vec2; 4] = std::array::from_fn(|q| Vec2::new(b.ddx(0, q), b.ddx(1, q)));
        let dy: [Vec2; 4] = std::array::from_fn(|q| Vec2::new(b.ddy(0, q), b.ddy(1, q)));
        let (s, t) = (&b.varyings[0], &b.varyings[1]);
        // The 8-bit filter's results are RGBA8 codes: handed over as such, an RGBA8 target
        // stores them without decoding and encoding (the same bytes).
        if let Some(codes) = self.tex.sample_block_rgba8(s, t, &dx, &dy, b.mask) {
            out.set_rgba8(&codes, b.mask);
            return;
        }
        let c = self.tex.sample_block(s, t, &dx, &dy, b.mask);
        out.set_planes(&c, b.mask);
    }
}
