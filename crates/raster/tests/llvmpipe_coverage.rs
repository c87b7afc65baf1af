//! Pixel-for-pixel coverage against Mesa llvmpipe: the OpenGL fill convention
//! ([`FillConvention::GlBottomUp`]) must select exactly the pixels an OpenGL implementation
//! selects, ties included.
//!
//! The reference, `reference/llvmpipe_coverage.bin`, was read back from llvmpipe (Mesa 22.3.6)
//! by `reference/llvmpipe_coverage.py` (its docstring gives the command and the layout): 308
//! triangles on a 32×32 framebuffer — split quads and fans whose edges run exactly through
//! pixel centres, random triangles on ½, ¼ and 1/256-pixel grids, slivers — each with its
//! read-back mask, row 0 at the bottom. The vertices are dyadic, so the viewport transform is
//! exact in both implementations and only the fill rule and the 8-bit sub-pixel snapping
//! decide the result.

use glam::Vec4;
use infographe_raster::{
    CullMode, FillConvention, FragmentFn, PipelineState, RenderTarget, VertexFn, ViewportMatrix,
    draw,
};

const DATA: &[u8] = include_bytes!("../reference/llvmpipe_coverage.bin");

/// The reference: size, triangles (NDC x, y of three vertices) and masks.
struct Reference {
    width: u32,
    height: u32,
    triangles: Vec<[[f32; 2]; 3]>,
    masks: Vec<Vec<bool>>,
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn read_reference() -> Reference {
    assert_eq!(&DATA[..8], b"IGLPCOV1", "not a coverage file");
    let (width, height, count) = (u32_at(DATA, 8), u32_at(DATA, 12), u32_at(DATA, 16) as usize);
    let mut at = 20;
    let mut triangles = Vec::with_capacity(count);
    for _ in 0..count {
        let mut t = [[0.0f32; 2]; 3];
        for v in &mut t {
            for c in v.iter_mut() {
                *c = f32::from_bits(u32_at(DATA, at));
                at += 4;
            }
        }
        triangles.push(t);
    }
    let bytes = (width * height).div_ceil(8) as usize;
    let masks = (0..count)
        .map(|k| {
            let m = &DATA[at + k * bytes..at + (k + 1) * bytes];
            (0..(width * height) as usize)
                .map(|i| m[i / 8] >> (i % 8) & 1 == 1)
                .collect()
        })
        .collect();
    assert_eq!(at + count * bytes, DATA.len(), "trailing bytes");
    Reference {
        width,
        height,
        triangles,
        masks,
    }
}

/// Our coverage of one triangle, row-major in storage rows.
fn coverage(r: &Reference, tri: &[[f32; 2]; 3], state: &PipelineState) -> Vec<bool> {
    let mut target = RenderTarget::new(r.width, r.height, infographe_raster::DepthFormat::F32)
        .expect("a 32×32 target");
    target.clear_color(Vec4::ZERO);
    let vs = VertexFn::new(&[], |p: &[f32; 2], _: &mut [f32]| {
        Vec4::new(p[0], p[1], 0.0, 1.0)
    });
    let fs = FragmentFn::new(|_| Some(Vec4::ONE));
    draw(&mut target, state, &vs, &fs, tri, &[0, 1, 2]).expect("a valid draw");
    (0..r.height)
        .flat_map(|y| (0..r.width).map(move |x| (x, y)))
        .map(|(x, y)| target.pixel(x, y).expect("inside") == Vec4::ONE)
        .collect()
}

fn gl_state(matrix: ViewportMatrix) -> PipelineState {
    PipelineState {
        viewport_matrix: matrix,
        fill: FillConvention::GlBottomUp,
        cull: CullMode::None,
        depth: None,
        ..PipelineState::default()
    }
}

#[test]
fn gl_fill_convention_equals_llvmpipe_pixel_for_pixel() {
    let r = read_reference();
    assert_eq!(r.triangles.len(), 308);
    // Both viewport matrices are exact on these dyadic vertices, so both must agree.
    for matrix in [ViewportMatrix::Gl, ViewportMatrix::Course] {
        let state = gl_state(matrix);
        let mut wrong = Vec::new();
        for (k, (tri, mask)) in r.triangles.iter().zip(&r.masks).enumerate() {
            let ours = coverage(&r, tri, &state);
            let diff = ours.iter().zip(mask).filter(|(a, b)| a != b).count();
            if diff > 0 {
                wrong.push((k, diff));
            }
        }
        assert!(
            wrong.is_empty(),
            "{matrix:?}: (triangle, differing pixels) {wrong:?}"
        );
    }
}

/// The reference is sensitive to the fill rule: the Direct3D/Vulkan convention, with its rows
/// flipped to GL's bottom-up order, covers the same areas but resolves the ties differently,
/// so it must disagree with llvmpipe on some pixel-centre ties (and only on a few pixels).
#[test]
fn llvmpipe_reference_distinguishes_fill_conventions() {
    let r = read_reference();
    let state = PipelineState {
        fill: FillConvention::TopLeftYDown,
        ..gl_state(ViewportMatrix::Gl)
    };
    let (w, h) = (r.width as usize, r.height as usize);
    let (mut differing, mut covered) = (0usize, 0usize);
    for (tri, mask) in r.triangles.iter().zip(&r.masks) {
        let ours = coverage(&r, tri, &state);
        for y in 0..h {
            for x in 0..w {
                // Storage row y of the y-down image is GL row h − 1 − y.
                let gl = mask[(h - 1 - y) * w + x];
                differing += usize::from(ours[y * w + x] != gl);
                covered += usize::from(gl);
            }
        }
    }
    assert!(
        differing > 0,
        "no tie in the reference distinguishes the rules"
    );
    // Ties are edges through pixel centres: a small share of the covered pixels.
    assert!(
        differing * 20 < covered,
        "{differing} of {covered} pixels differ"
    );
}
