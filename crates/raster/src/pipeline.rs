//! The draw call: vertex stage → primitive assembly → clipping → perspective divide and
//! viewport → culling → setup → binning into 64×64 tiles → per-tile rasterization, depth test,
//! shading and blending, tiles rendered in parallel by rayon.
//!
//! **Determinism.** The vertex stage writes its results by input index; setup and binning run
//! per chunk of triangles, and each tile reads the chunks' per-tile lists in chunk order, so
//! it processes its triangles in submission order, alone. The framebuffer is therefore bit-identical whatever
//! the number of threads; a test renders with 1 and 2 threads and compares bits.
//!
//! **Batches.** Triangles are processed in batches of [`BATCH`] so that memory stays bounded
//! for large meshes; batches run one after the other, preserving submission order.

use glam::{Vec2, Vec4};
use infographe_math::camera::ClipDepth;
use rayon::prelude::*;

use crate::clip::{ClipPlanes, ClipVertex, MAX_POLY, clip_triangle, frustum_outcode};
use crate::color::ColorFormat;
use crate::error::RasterError;
use crate::setup::{
    EdgeWidth, FillConvention, PixelRect, SUBPIXEL_HALF, SUBPIXEL_ONE, TriangleSetup,
    for_each_block, for_each_block_run, signed_area2, snap,
};
use crate::shader::{
    BlockInput, BlockOutput, FragmentInput, FragmentOutput, FragmentShader, Interpolation,
    MAX_VARYINGS, VertexShader, input_barycentrics, lane_lambda, pixel_centre,
};
use crate::state::{CullMode, FrontFace, PipelineState, ProvokingVertex, ViewportMatrix};
use crate::target::{RenderTarget, TILE, Tile};

/// Triangles per batch.
pub const BATCH: usize = 1 << 15;
/// The guard band half-width in pixels: x/y are clipped only this far outside the viewport.
pub const GUARD_BAND_PX: f32 = (1 << 18) as f32;
/// Largest accepted viewport offset or size, in pixels.
pub const MAX_VIEWPORT: f32 = (1 << 15) as f32;

/// Counters of one draw (for tests and for the render plan's explanation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DrawStats {
    /// Input triangles.
    pub triangles: u64,
    /// Triangles rejected because all their vertices are outside one frustum plane.
    pub trivially_rejected: u64,
    /// Triangles that needed clipping (the others were trivially accepted).
    pub clipped: u64,
    /// Triangles dropped for NaN/∞ positions, zero area after snapping, or nothing left
    /// after clipping.
    pub degenerate: u64,
    /// Triangles removed by face culling.
    pub culled: u64,
    /// Triangles set up for rasterization (after clipping: a clipped triangle gives several).
    pub rasterized: u64,
    /// Fragments shaded (calls of the fragment shader).
    pub fragments: u64,
}

/// One set-up triangle.
#[derive(Debug, Clone, Copy)]
struct Prim {
    setup: TriangleSetup,
    /// Window depth over the triangle.
    depth: DepthPlane,
    /// `1/w` at the oriented vertices.
    q: [f32; 3],
    /// Offset of `3·n` varyings (oriented order) in the batch arena.
    var: u32,
    /// For each oriented vertex, its position in the input order (for barycentrics).
    order: [u8; 3],
    front: bool,
    id: u32,
}

/// The set-up primitives of one chunk of a batch, binned per tile.
struct Part {
    prims: Vec<Prim>,
    /// Varyings of `prims` (their `var` offsets index this arena).
    arena: Vec<f32>,
    /// Tile `t`'s primitives are `list[start[t]..start[t + 1]]`, in submission order.
    start: Vec<u32>,
    list: Vec<u32>,
    stats: DrawStats,
}

/// Per-draw constants used by the setup and raster stages.
struct Ctx<'a> {
    kinds: &'a [Interpolation],
    n: usize,
    planes: ClipPlanes,
    depth_mode: ClipDepth,
    state: &'a PipelineState,
    vx: f32,
    vy: f32,
    vw: f32,
    vh: f32,
    dmin: f32,
    dmax: f32,
    /// Whether an opaque source skips blending (decided once per draw).
    opaque_skip: bool,
    /// Whether the blend state is the over operator (its fast formula, decided once).
    over: bool,
    /// The target's colour format.
    color: ColorFormat,
    /// The shader's constant colour, prepared once for the draw's blocks on an RGBA8
    /// target ...
    constant8: Option<Constant8>,
    /// ... and on a linear f32 target.
    constant32: Option<Constant32>,
}

/// Draws an indexed triangle list.
///
/// `vertices` are shaded once each by `vs`; `indices` holds three indices per triangle. An
/// empty index list, a 0×0 target or a 0×0 viewport draws nothing and returns `Ok`.
/// Triangles with NaN or infinite positions, zero area or nothing inside the view volume are
/// dropped and counted in [`DrawStats`].
///
/// # Errors
/// [`RasterError::IndexCount`], [`RasterError::IndexOutOfRange`],
/// [`RasterError::TooManyVaryings`], [`RasterError::InvalidViewport`] (non-finite, negative,
/// or beyond ±2^15 pixels).
pub fn draw<VS: VertexShader, FS: FragmentShader>(
    target: &mut RenderTarget,
    state: &PipelineState,
    vs: &VS,
    fs: &FS,
    vertices: &[VS::Vertex],
    indices: &[u32],
) -> Result<DrawStats, RasterError> {
    if indices.len() % 3 != 0 {
        return Err(RasterError::IndexCount(indices.len()));
    }
    if let Some(&bad) = indices.iter().find(|&&i| i as usize >= vertices.len()) {
        return Err(RasterError::IndexOutOfRange {
            index: bad,
            len: vertices.len(),
        });
    }
    let kinds = vs.varyings();
    let n = kinds.len();
    if n > MAX_VARYINGS {
        return Err(RasterError::TooManyVaryings(n));
    }
    let vp = state
        .viewport
        .unwrap_or_else(|| crate::state::Viewport::full(target.width(), target.height()));
    let vals = [vp.x, vp.y, vp.width, vp.height, vp.min_depth, vp.max_depth];
    if vals.iter().any(|v| !v.is_finite()) {
        return Err(RasterError::InvalidViewport("non-finite value"));
    }
    if vp.width < 0.0 || vp.height < 0.0 {
        return Err(RasterError::InvalidViewport("negative size"));
    }
    if vp.x.abs() > MAX_VIEWPORT
        || vp.y.abs() > MAX_VIEWPORT
        || vp.width > MAX_VIEWPORT
        || vp.height > MAX_VIEWPORT
    {
        return Err(RasterError::InvalidViewport("beyond 2^15 pixels"));
    }
    let mut stats = DrawStats {
        triangles: (indices.len() / 3) as u64,
        ..DrawStats::default()
    };
    // The scissor: pixels whose centres lie in [x, x + W) × [y, y + H), within the target.
    let scissor = PixelRect {
        x0: (vp.x - 0.5).ceil().max(0.0) as i32,
        y0: (vp.y - 0.5).ceil().max(0.0) as i32,
        x1: ((vp.x + vp.width - 0.5).ceil() as i32 - 1).min(target.width() as i32 - 1),
        y1: ((vp.y + vp.height - 0.5).ceil() as i32 - 1).min(target.height() as i32 - 1),
    };
    if indices.is_empty() || scissor.is_empty() || vp.width == 0.0 || vp.height == 0.0 {
        return Ok(stats);
    }
    let (gx, gy) = if state.guard_band {
        (
            (2.0 * GUARD_BAND_PX / vp.width).max(1.0),
            (2.0 * GUARD_BAND_PX / vp.height).max(1.0),
        )
    } else {
        (1.0, 1.0)
    };
    let ctx = Ctx {
        kinds,
        n,
        planes: ClipPlanes {
            depth: state.clip_depth,
            gx,
            gy,
        },
        depth_mode: state.clip_depth,
        state,
        vx: vp.x,
        vy: vp.y,
        vw: vp.width,
        vh: vp.height,
        dmin: vp.min_depth,
        dmax: vp.max_depth,
        opaque_skip: state.blend.is_some_and(|b| b.opaque_passes_source()),
        over: state.blend.is_some_and(|b| b.is_over()),
        color: target.color_format(),
        constant8: Constant8::new(fs, state, target.color_format()),
        constant32: Constant32::new(fs, state, target.color_format()),
    };

    // Vertex stage: each vertex once, results by index.
    let mut pos = vec![Vec4::ZERO; vertices.len()];
    let mut var = vec![0.0f32; vertices.len() * n];
    const VCHUNK: usize = 4096;
    if n > 0 {
        pos.par_chunks_mut(VCHUNK)
            .zip(var.par_chunks_mut(VCHUNK * n))
            .zip(vertices.par_chunks(VCHUNK))
            .for_each(|((p, v), src)| {
                for (i, vert) in src.iter().enumerate() {
                    p[i] = vs.shade(vert, &mut v[i * n..(i + 1) * n]);
                }
            });
    } else {
        pos.par_chunks_mut(VCHUNK)
            .zip(vertices.par_chunks(VCHUNK))
            .for_each(|(p, src)| {
                for (i, vert) in src.iter().enumerate() {
                    p[i] = vs.shade(vert, &mut []);
                }
            });
    }

    let (tiles_x, tiles_y) = target.tile_counts();
    let ntiles = (tiles_x * tiles_y) as usize;
    let offsets: Vec<[i64; 2]> = target.sample_offsets().to_vec();
    let format = target.depth_format();
    // The single-sample fast path applies to the default pattern only, so that
    // `SamplePattern::Grid(1)` (the same centre sample) runs the general path for comparison.
    let single = target.pattern() == crate::sample::SamplePattern::Single;
    for (bi, batch) in indices.chunks(3 * BATCH).enumerate() {
        let base_id = (bi * BATCH) as u32;
        // Setup and binning, in parallel chunks: each chunk sets up its triangles and bins
        // them per tile (a compressed list: `start[t]..start[t + 1]` indexes `list`). The
        // tiles then read the chunks in order, so no serial merge copies the primitives.
        const SCHUNK: usize = 2048;
        let t = TILE as i32;
        let parts: Vec<Part> = batch
            .par_chunks(3 * SCHUNK)
            .enumerate()
            .map(|(ci, tris)| {
                let mut prims = Vec::with_capacity(tris.len() / 3);
                let mut arena = Vec::new();
                let mut st = DrawStats::default();
                for (k, tri) in tris.chunks_exact(3).enumerate() {
                    let id = base_id + (ci * SCHUNK + k) as u32;
                    assemble(
                        &ctx,
                        [tri[0], tri[1], tri[2]],
                        id,
                        &pos,
                        &var,
                        &mut prims,
                        &mut arena,
                        &mut st,
                    );
                }
                let tiles_of = |p: &Prim| {
                    let r = p.setup.bbox.intersect(&scissor);
                    (!r.is_empty()).then(|| (r.x0 / t, r.y0 / t, r.x1 / t, r.y1 / t))
                };
                let mut start = vec![0u32; ntiles + 1];
                for p in &prims {
                    if let Some((x0, y0, x1, y1)) = tiles_of(p) {
                        for ty in y0..=y1 {
                            for tx in x0..=x1 {
                                start[(ty as u32 * tiles_x + tx as u32) as usize + 1] += 1;
                            }
                        }
                    }
                }
                for i in 0..ntiles {
                    start[i + 1] += start[i];
                }
                let mut fill = start.clone();
                let mut list = vec![0u32; start[ntiles] as usize];
                for (k, p) in prims.iter().enumerate() {
                    if let Some((x0, y0, x1, y1)) = tiles_of(p) {
                        for ty in y0..=y1 {
                            for tx in x0..=x1 {
                                let f = &mut fill[(ty as u32 * tiles_x + tx as u32) as usize];
                                list[*f as usize] = k as u32;
                                *f += 1;
                            }
                        }
                    }
                }
                Part {
                    prims,
                    arena,
                    start,
                    list,
                    stats: st,
                }
            })
            .collect();
        for part in &parts {
            let st = &part.stats;
            stats.trivially_rejected += st.trivially_rejected;
            stats.clipped += st.clipped;
            stats.degenerate += st.degenerate;
            stats.culled += st.culled;
            stats.rasterized += st.rasterized;
        }
        // Rasterization: each tile alone, its primitives in order.
        let frags: u64 = target
            .tiles
            .par_iter_mut()
            .enumerate()
            .map(|(ti, tile)| {
                let mut count = 0u64;
                let rect = PixelRect {
                    x0: tile.x0 as i32,
                    y0: tile.y0 as i32,
                    x1: (tile.x0 + TILE - 1) as i32,
                    y1: (tile.y0 + TILE - 1) as i32,
                }
                .intersect(&scissor);
                if rect.is_empty() {
                    return 0;
                }
                // Many small primitives touch a tile's samples at scattered places, each a
                // likely cache miss (measured: half of the small-triangle shading time stalled
                // on the depth load). Touching one word per cache line first lets the
                // hardware fetch the tile with many misses in flight.
                let in_tile: u32 = parts.iter().map(|c| c.start[ti + 1] - c.start[ti]).sum();
                if in_tile as usize >= WARM_TILE_PRIMS {
                    warm_tile(tile);
                }
                // One output buffer for the full blocks of all the tile's primitives: its
                // colours outside the written mask are never read, and its memos compare
                // the colour, so it is neither cleared between blocks nor between
                // primitives (zeroing it per primitive cost ~80 instructions, callgrind).
                let mut out = BlockOutput::default();
                for part in &parts {
                    let range = part.start[ti] as usize..part.start[ti + 1] as usize;
                    let list = &part.list[range];
                    for (li, &pi) in list.iter().enumerate() {
                        if let Some(&next) = list.get(li + PREFETCH_AHEAD) {
                            prefetch(&part.prims[next as usize]);
                        }
                        count += raster_prim(
                            &ctx,
                            fs,
                            tile,
                            rect,
                            &part.prims[pi as usize],
                            &part.arena,
                            &offsets,
                            format,
                            single,
                            &mut out,
                        );
                    }
                }
                count
            })
            .sum();
        stats.fragments += frags;
    }
    Ok(stats)
}

/// How many primitives ahead of the one rasterized a tile prefetches (4 and 8 measured
/// alike; 4 keeps the lines from being evicted again before use in a busy tile).
const PREFETCH_AHEAD: usize = 4;

/// Asks for the cache lines of a primitive that the tile will rasterize soon.
///
/// A tile reads its primitives in submission order from a batch of up to [`BATCH`] set-up
/// primitives (~5 MB), so a dense mesh's small triangles are scattered reads: callgrind
/// counts ~6 first-level misses per triangle in the tile stage, each a dependent wait of a
/// few tens of cycles on a ~1000-cycle triangle. Prefetching a few primitives ahead overlaps
/// them with the current one's work (1M ~10-pixel triangles, one thread, CPU time, medians
/// of alternated runs on the shared machine: 608 → 510 and 624 → 595 ms per frame).
#[inline(always)]
#[allow(unsafe_code)]
fn prefetch(p: &Prim) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let base = (p as *const Prim).cast::<i8>();
        for off in (0..size_of::<Prim>()).step_by(64) {
            // SAFETY: a prefetch is a hint that never faults and has no visible effect
            // (SSE, baseline on x86-64); every address lies inside `p` anyway.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(base.wrapping_add(off)) };
        }
    }
}

/// Primitives in a tile (per batch) from which the tile's buffers are pre-loaded.
const WARM_TILE_PRIMS: usize = 16;

/// Reads one word of every cache line of a tile's depth and colour buffers, so that they are
/// fetched with many misses in flight rather than one at a time by the shading loop.
fn warm_tile(tile: &Tile) {
    let mut acc = 0u32;
    for c in tile.depth.chunks(16) {
        acc ^= c[0];
    }
    for c in tile.color8.chunks(16) {
        acc ^= c[0];
    }
    for c in tile.color.chunks(4) {
        acc ^= c[0][0].to_bits();
    }
    std::hint::black_box(acc);
}

/// Primitive assembly, clipping, projection, culling and setup of one input triangle.
#[allow(clippy::too_many_arguments)]
fn assemble(
    ctx: &Ctx<'_>,
    idx: [u32; 3],
    id: u32,
    pos: &[Vec4],
    var: &[f32],
    prims: &mut Vec<Prim>,
    arena: &mut Vec<f32>,
    st: &mut DrawStats,
) {
    let n = ctx.n;
    let mut cv = [ClipVertex {
        p: Vec4::ZERO,
        v: [0.0; MAX_VARYINGS],
    }; 3];
    for k in 0..3 {
        let i = idx[k] as usize;
        cv[k].p = pos[i];
        // (Guarded: an empty copy was still a call to `memcpy`.)
        if n > 0 {
            cv[k].v[..n].copy_from_slice(&var[i * n..(i + 1) * n]);
        }
    }
    if cv.iter().any(|c| !c.p.is_finite()) {
        st.degenerate += 1;
        return;
    }
    // Flat varyings take the provoking vertex's value on all three vertices (so clipping
    // interpolates equal values and keeps them exact).
    let pv = match ctx.state.provoking {
        ProvokingVertex::First => 0,
        ProvokingVertex::Last => 2,
    };
    for (k, kind) in ctx.kinds.iter().enumerate() {
        if *kind == Interpolation::Flat {
            let v = cv[pv].v[k];
            for c in &mut cv {
                c.v[k] = v;
            }
        }
    }
    // Written out: `[0, 1, 2].map(..)` was left as a call (~145 instructions per triangle).
    let fo = |k: usize| frustum_outcode(ctx.depth_mode, cv[k].p);
    if fo(0) & fo(1) & fo(2) != 0 {
        st.trivially_rejected += 1;
        return;
    }
    let oc = |k: usize| ctx.planes.outcode(cv[k].p);
    let mask = oc(0) | oc(1) | oc(2);
    if mask == 0 {
        emit(ctx, &cv, id, prims, arena, st);
        return;
    }
    st.clipped += 1;
    let mut poly = [cv[0]; MAX_POLY];
    let len = clip_triangle(&ctx.planes, mask, cv, n, &mut poly);
    if len < 3 {
        st.degenerate += 1;
        return;
    }
    for k in 1..len - 1 {
        emit(ctx, &[poly[0], poly[k], poly[k + 1]], id, prims, arena, st);
    }
}

/// Projects, culls and sets up one (clipped) triangle.
fn emit(
    ctx: &Ctx<'_>,
    t: &[ClipVertex; 3],
    id: u32,
    prims: &mut Vec<Prim>,
    arena: &mut Vec<f32>,
    st: &mut DrawStats,
) {
    let mut fixed = [[0i64; 2]; 3];
    let mut z = [0.0f32; 3];
    let mut q = [0.0f32; 3];
    let y_down = ctx.state.fill == FillConvention::TopLeftYDown;
    for k in 0..3 {
        let p = t[k].p;
        // Perspective divide (by division, not by a reciprocal, for accuracy), the four
        // quotients x/w, y/w, z/w and 1/w in one vector division: each lane is the same
        // correctly rounded quotient as a scalar division.
        let d = Vec4::new(p.x, p.y, p.z, 1.0) / Vec4::splat(p.w);
        let (xn, yn, zn) = (d.x, d.y, d.z);
        let yn = if y_down { -yn } else { yn };
        let (xw, yw) = match ctx.state.viewport_matrix {
            ViewportMatrix::Gl => (
                ctx.vx + (xn + 1.0) * (0.5 * ctx.vw),
                ctx.vy + (yn + 1.0) * (0.5 * ctx.vh),
            ),
            // The course's matrix gives centres at integers; the rasterizer samples centres
            // at k + ½, so the result is shifted by ½.
            ViewportMatrix::Course => (
                ctx.vx + (xn * (0.5 * ctx.vw) + 0.5 * (ctx.vw - 1.0)) + 0.5,
                ctx.vy + (yn * (0.5 * ctx.vh) + 0.5 * (ctx.vh - 1.0)) + 0.5,
            ),
        };
        let z01 = match ctx.depth_mode {
            ClipDepth::NegOneToOne => 0.5 * zn + 0.5,
            ClipDepth::ZeroToOne => zn,
        };
        z[k] = ctx.dmin + (ctx.dmax - ctx.dmin) * z01;
        q[k] = d.w;
        match (snap(xw), snap(yw)) {
            (Some(x), Some(y)) if z[k].is_finite() && q[k].is_finite() => fixed[k] = [x, y],
            _ => {
                st.degenerate += 1;
                return;
            }
        }
    }
    let area = signed_area2(fixed);
    if area == 0 {
        st.degenerate += 1;
        return;
    }
    // Winding in NDC (y up): the row-coordinate area has the opposite sign when rows go down.
    let ccw = if y_down { area < 0 } else { area > 0 };
    let front = ccw == (ctx.state.front_face == FrontFace::Ccw);
    let culled = match ctx.state.cull {
        CullMode::None => false,
        CullMode::Back => !front,
        CullMode::Front => front,
    };
    if culled {
        st.culled += 1;
        return;
    }
    let Some(setup) = TriangleSetup::new(fixed, ctx.state.fill) else {
        st.degenerate += 1;
        return;
    };
    let order: [u8; 3] = if setup.swapped { [0, 2, 1] } else { [0, 1, 2] };
    let var = arena.len() as u32;
    for &k in &order {
        arena.extend_from_slice(&t[k as usize].v[..ctx.n]);
    }
    st.rasterized += 1;
    prims.push(Prim {
        setup,
        depth: DepthPlane::new(&setup, [z[0], z[order[1] as usize], z[order[2] as usize]]),
        q: [q[0], q[order[1] as usize], q[order[2] as usize]],
        var,
        order,
        front,
        id,
    });
}

/// Stores a fragment's colour: blended into the sample when the draw blends (skipped for an
/// opaque source when the draw allows it, which is exact), written as is otherwise, and
/// quantised by an 8-bit target. Every shading path goes through here, so they cannot
/// disagree on the blend rule.
#[inline(always)]
fn write_color(ctx: &Ctx<'_>, tile: &mut Tile, idx: usize, src: Vec4) {
    if ctx.color != ColorFormat::Rgba32F {
        write_color8(ctx, tile, idx, src);
        return;
    }
    let dst = &mut tile.color[idx];
    *dst = color_f32(ctx, src, *dst);
}

/// The stored value of an f32 sample after `src` is written onto `dst` (blended, unless the
/// draw does not blend or an opaque source may skip it).
#[inline(always)]
fn color_f32(ctx: &Ctx<'_>, src: Vec4, dst: [f32; 4]) -> [f32; 4] {
    match blend_f32(ctx, src) {
        Some(b) => blend_one(ctx, b, src, dst),
        None => src.to_array(),
    }
}

/// The blend an f32 sample receives from `src`: the draw's, unless it does not blend or an
/// opaque source may skip it (then the source is stored as is). It depends on the source
/// only, so a uniform block decides it once.
#[inline(always)]
fn blend_f32<'a>(ctx: &'a Ctx<'_>, src: Vec4) -> Option<&'a crate::blend::BlendState> {
    ctx.state
        .blend
        .as_ref()
        .filter(|_| !(ctx.opaque_skip && src.w == 1.0))
}

/// [`write_color`] into an 8-bit target. Unorm: the source quantised, then blended in fixed
/// point ([`BlendState::blend_unorm8`](crate::blend::BlendState::blend_unorm8)); sRGB: the
/// stored sample decoded (linearised), blended in f32, encoded (OpenGL 4.6 §17.3.6).
#[inline(always)]
fn write_color8(ctx: &Ctx<'_>, tile: &mut Tile, idx: usize, src: Vec4) {
    let f = ctx.color;
    let dst = &mut tile.color8[idx];
    *dst = match &ctx.state.blend {
        None => f.encode_packed(src),
        Some(b) if f == ColorFormat::Rgba8Unorm => {
            blend_packed_unorm8(ctx, b, f.encode_packed(src), *dst)
        }
        Some(b) if !(ctx.opaque_skip && src.w == 1.0) => f.encode_packed(Vec4::from_array(
            blend_one(ctx, b, src, f.decode_packed(*dst).to_array()),
        )),
        _ => f.encode_packed(src),
    };
}

/// The fixed-point blend of packed unorm8 source `s` into `d` (opaque sources skip it when
/// the state allows: with `S.α = 255` the result is `S` exactly).
#[inline(always)]
fn blend_packed_unorm8(ctx: &Ctx<'_>, b: &crate::blend::BlendState, s: u32, d: u32) -> u32 {
    if ctx.opaque_skip && s >> 24 == 255 {
        s
    } else if ctx.over {
        crate::blend::over_unorm8(s, d)
    } else {
        u32::from_le_bytes(b.blend_unorm8(s.to_le_bytes(), d.to_le_bytes()))
    }
}

/// [`blend_packed_unorm8`] of a block's 16 source codes onto its destination codes, the over
/// operator's formula for the whole block when the draw's state is over (its opaque skip
/// would give the same bytes: `S.α = 255 ⇒ S`).
#[inline(always)]
fn blend_codes8(
    ctx: &Ctx<'_>,
    b: &crate::blend::BlendState,
    src: &[u32; 16],
    dst: &[u32; 16],
) -> [u32; 16] {
    if ctx.over {
        crate::blend::over_unorm8_16(src, dst)
    } else {
        std::array::from_fn(|t| blend_packed_unorm8(ctx, b, src[t], dst[t]))
    }
}

/// Blends a source colour into a stored sample, with the over operator's formula when the
/// draw's state is over.
#[inline(always)]
fn blend_one(ctx: &Ctx<'_>, b: &crate::blend::BlendState, src: Vec4, dst: [f32; 4]) -> [f32; 4] {
    if ctx.over {
        crate::blend::blend_over(src, Vec4::from_array(dst)).to_array()
    } else {
        b.blend(src, Vec4::from_array(dst)).to_array()
    }
}

/// Barycentric coordinates (oriented order) at a sample position, from the exact edge
/// functions.
#[inline]
fn barycentrics(s: &TriangleSetup, inv_area: f64, sx: i64, sy: i64) -> [f32; 3] {
    let e = s.edge_values(sx, sy);
    [
        (e[0] as f64 * inv_area) as f32,
        (e[1] as f64 * inv_area) as f32,
        (e[2] as f64 * inv_area) as f32,
    ]
}

/// A primitive's window depth as a plane over sub-pixel positions relative to its vertex 0:
/// `z(X, Y) = (z₀ + dx·X) + dy·Y`, with `X, Y` the sample's offsets from vertex 0 in
/// sub-pixels (exact integers in f64) and the gradients those of
/// `z₀ + λ₁(z₁ − z₀) + λ₂(z₂ − z₀)` (linear in screen space), in f64.
///
/// Why this form: f64 leaves 29 bits of headroom over the f32 result, so the plane's own
/// error, ≤ 2⁻⁵²·(|z₀| + |dx·X| + |dy·Y|), stays far below the one rounding to f32 (½ ulp)
/// for any triangle whose depth change across its bounding box is below 2²⁰; computing z
/// from the f32 barycentrics instead rounded three more times. And a block evaluates it as
/// four column values plus four row values, one add per pixel, where the barycentric form
/// needed two edge sums, a product and a conversion per pixel and edge. Every path (scalar,
/// block lanes, multi-sample) goes through [`DepthPlane::col`] and [`DepthPlane::row`] in
/// this order, so they agree bit for bit.
#[derive(Debug, Clone, Copy)]
struct DepthPlane {
    z0: f64,
    dx: f64,
    dy: f64,
    /// Vertex 0 in sub-pixels.
    ox: i64,
    oy: i64,
}

impl DepthPlane {
    /// The plane of the oriented triangle `s` with window depths `z` at its vertices.
    fn new(s: &TriangleSetup, z: [f32; 3]) -> Self {
        let z0 = f64::from(z[0]);
        let (d1, d2) = (f64::from(z[1]) - z0, f64::from(z[2]) - z0);
        // λₖ = Eₖ/area, and Eₖ changes by (a, b) per sub-pixel step in (x, y).
        let area = s.area as f64;
        let (e1, e2) = (&s.edges[1], &s.edges[2]);
        DepthPlane {
            z0,
            dx: (f64::from(e1.a) * d1 + f64::from(e2.a) * d2) / area,
            dy: (f64::from(e1.b) * d1 + f64::from(e2.b) * d2) / area,
            ox: i64::from(s.v[0][0]),
            oy: i64::from(s.v[0][1]),
        }
    }

    /// The part of the depth that depends on the column: `z₀ + dx·X`.
    #[inline(always)]
    fn col(&self, sx: i64) -> f64 {
        self.z0 + self.dx * (sx - self.ox) as f64
    }

    /// The part that depends on the row: `dy·Y`.
    #[inline(always)]
    fn row(&self, sy: i64) -> f64 {
        self.dy * (sy - self.oy) as f64
    }

    /// [`DepthPlane::col`] at the pixel centres of the four columns from `bx`.
    #[inline(always)]
    fn cols4(&self, bx: i32) -> [f64; 4] {
        centres4(bx, |sx| self.col(sx))
    }

    /// [`DepthPlane::row`] at the pixel centres of the four rows from `by`.
    #[inline(always)]
    fn rows4(&self, by: i32) -> [f64; 4] {
        centres4(by, |sy| self.row(sy))
    }

    /// The window depth at the sample `(sx, sy)` (sub-pixels).
    #[inline(always)]
    fn at(&self, sx: i64, sy: i64) -> f32 {
        (self.col(sx) + self.row(sy)) as f32
    }
}

/// `f` at the pixel centres (sub-pixels) of the four columns or rows of a block from pixel
/// `p`. Written out rather than `[0, 1, 2, 3].map(..)`, which was left as a call per element.
#[inline(always)]
fn centres4(p: i32, f: impl Fn(i64) -> f64) -> [f64; 4] {
    let s = i64::from(p) * SUBPIXEL_ONE + SUBPIXEL_HALF;
    [
        f(s),
        f(s + SUBPIXEL_ONE),
        f(s + 2 * SUBPIXEL_ONE),
        f(s + 3 * SUBPIXEL_ONE),
    ]
}

/// Interpolates the varyings at barycentrics `l` (screen space), relative to vertex 0.
/// Always inlined: without varyings it is empty, and the barycentrics formed for it vanish
/// with it (as an out-of-line call it cost the 10-px triangles ~100 instructions each).
#[inline(always)]
fn interpolate(kinds: &[Interpolation], p: &Prim, arena: &[f32], l: [f32; 3], out: &mut [f32]) {
    let n = kinds.len();
    if n == 0 {
        return;
    }
    let base = p.var as usize;
    let v0 = &arena[base..base + n];
    let v1 = &arena[base + n..base + 2 * n];
    let v2 = &arena[base + 2 * n..base + 3 * n];
    // Perspective weights b_i = λ_i/w_i, normalised: s = Σ b_i s_i / Σ b_i.
    let b = [l[0] * p.q[0], l[1] * p.q[1], l[2] * p.q[2]];
    let inv = 1.0 / (b[0] + b[1] + b[2]);
    let (p1, p2) = (b[1] * inv, b[2] * inv);
    for k in 0..n {
        out[k] = match kinds[k] {
            Interpolation::Perspective => v0[k] + p1 * (v1[k] - v0[k]) + p2 * (v2[k] - v0[k]),
            Interpolation::NoPerspective => v0[k] + l[1] * (v1[k] - v0[k]) + l[2] * (v2[k] - v0[k]),
            Interpolation::Flat => v0[k],
        };
    }
}

/// [`interpolate`] for the 16 pixels of a 4×4 block (`lam` per pixel, SoA), into one
/// 16-lane row per varying: the same operations per pixel in the same order, hence the same
/// bits, but each varying's loop runs over the pixels with its kind decided once, so that it
/// vectorises. Pixels that failed the depth test are interpolated too: sixteen lanes cost
/// less than a branch per pixel.
#[inline]
fn interpolate_16(
    kinds: &[Interpolation],
    p: &Prim,
    arena: &[f32],
    lam: &[[f32; 16]; 3],
    out: &mut [[f32; 16]],
) {
    let n = kinds.len().min(out.len());
    let base = p.var as usize;
    let v0 = &arena[base..base + n];
    let v1 = &arena[base + n..base + 2 * n];
    let v2 = &arena[base + 2 * n..base + 3 * n];
    let (mut p1, mut p2) = ([0.0f32; 16], [0.0f32; 16]);
    for t in 0..16 {
        let b = [lam[0][t] * p.q[0], lam[1][t] * p.q[1], lam[2][t] * p.q[2]];
        let inv = 1.0 / (b[0] + b[1] + b[2]);
        p1[t] = b[1] * inv;
        p2[t] = b[2] * inv;
    }
    for k in 0..n {
        let (a, d1, d2) = (v0[k], v1[k] - v0[k], v2[k] - v0[k]);
        let row = &mut out[k];
        match kinds[k] {
            Interpolation::Perspective => {
                for t in 0..16 {
                    row[t] = a + p1[t] * d1 + p2[t] * d2;
                }
            }
            Interpolation::NoPerspective => {
                for t in 0..16 {
                    row[t] = a + lam[1][t] * d1 + lam[2][t] * d2;
                }
            }
            Interpolation::Flat => *row = [a; 16],
        }
    }
}

/// What the fragment shader sees at pixel `(x, y)` of `p`: the shading `position`, `depth`,
/// the oriented barycentrics `l` (handed over in input order), the interpolated `varyings`
/// and their derivatives `(ddx, ddy)`. Every shading path builds its input here. Always
/// inlined: the fill paths' shaders read none of it, and inlined it costs them nothing.
#[inline(always)]
fn fragment_input<'a>(
    p: &Prim,
    (x, y): (i32, i32),
    position: Vec2,
    depth: f32,
    l: [f32; 3],
    varyings: &'a [f32],
    (ddx, ddy): (&'a [f32], &'a [f32]),
) -> FragmentInput<'a> {
    FragmentInput {
        x: x as u32,
        y: y as u32,
        position,
        depth,
        varyings,
        ddx,
        ddy,
        barycentric: input_barycentrics(&p.order, |k| l[k]),
        front_facing: p.front,
        primitive: p.id,
    }
}

/// Rasterizes one primitive into one tile; returns the number of fragments shaded.
#[allow(clippy::too_many_arguments)]
fn raster_prim<FS: FragmentShader>(
    ctx: &Ctx<'_>,
    fs: &FS,
    tile: &mut Tile,
    rect: PixelRect,
    p: &Prim,
    arena: &[f32],
    offsets: &[[i64; 2]],
    format: crate::target::DepthFormat,
    single: bool,
    out: &mut BlockOutput,
) -> u64 {
    let mut count = 0u64;
    if single && !fs.writes_depth() {
        // Formed at the first full block: most small triangles have none.
        let mut fset: Option<Option<FullSetup>> = None;
        for_each_block_run(
            &p.setup,
            rect,
            offsets[0],
            EdgeWidth::Auto,
            &mut |bx, by, m, run| {
                let at = |k: i32| (bx + 4 * k, by);
                // A constant colour needs neither the full-block setup nor per-pixel work:
                // partial blocks take the same vector depth test, masked. (One run loop per
                // target kind, so that each is compiled for its store.)
                if let Some(kc) = &ctx.constant8 {
                    count += constant_run(ctx, tile, p, format, (bx, by, m, run), kc);
                    return;
                }
                if let Some(kc) = &ctx.constant32 {
                    count += constant_run(ctx, tile, p, format, (bx, by, m, run), kc);
                    return;
                }
                let full = if m == u16::MAX {
                    fset.get_or_insert_with(|| FullSetup::new(p, &rect))
                        .as_ref()
                } else {
                    None
                };
                let o = &mut *out;
                // The loops over a run's blocks are inside each branch so that the
                // compiler hoists the per-draw loads out of them; the depth rows are shared.
                count += match full {
                    Some(f) => {
                        let dr = &p.depth.rows4(by);
                        let range = run_depth_range(ctx, p, format, bx, run, dr);
                        let mut c = 0;
                        for k in 0..run as i32 {
                            c += if ctx.n == 0 {
                                shade_full_block::<FS, 0>(
                                    ctx,
                                    fs,
                                    tile,
                                    p,
                                    arena,
                                    format,
                                    f,
                                    o,
                                    at(k),
                                    dr,
                                    range,
                                )
                            } else if ctx.n <= 4 {
                                shade_full_block::<FS, 4>(
                                    ctx,
                                    fs,
                                    tile,
                                    p,
                                    arena,
                                    format,
                                    f,
                                    o,
                                    at(k),
                                    dr,
                                    range,
                                )
                            } else {
                                shade_full_block::<FS, MAX_VARYINGS>(
                                    ctx,
                                    fs,
                                    tile,
                                    p,
                                    arena,
                                    format,
                                    f,
                                    o,
                                    at(k),
                                    dr,
                                    range,
                                )
                            };
                        }
                        c
                    }
                    // Runs are of full blocks only; a full block may still land here when
                    // its edge values are too large for the f64 stepping.
                    None => (0..run as i32)
                        .map(|k| {
                            shade_block_single(ctx, fs, tile, p, arena, format, bx + 4 * k, by, m)
                        })
                        .sum::<u64>(),
                };
            },
        );
        return count;
    }
    let mut shade = |bx: i32, by: i32, masks: &[u16; 16]| {
        count += shade_block(ctx, fs, tile, p, arena, offsets, format, bx, by, masks);
    };
    if single {
        for_each_block(
            &p.setup,
            rect,
            offsets[0],
            EdgeWidth::Auto,
            &mut |bx, by, m| {
                let mut masks = [0u16; 16];
                for (k, mk) in masks.iter_mut().enumerate() {
                    *mk = (m >> k) & 1;
                }
                shade(bx, by, &masks);
            },
        );
    } else {
        msaa_blocks(&p.setup, rect, offsets, &mut shade);
    }
    count
}

/// The single-sample fast path of [`shade_block`] (early depth): the exact edge functions
/// are stepped in i64 across the block instead of recomputed, giving the same barycentrics bit
/// for bit (a test compares it with the general path). Pixels are visited in 2×2 quads; with
/// derivatives the quad's four varyings are computed once and reused for shading.
#[allow(clippy::too_many_arguments)]
#[inline]
fn shade_block_single<FS: FragmentShader>(
    ctx: &Ctx<'_>,
    fs: &FS,
    tile: &mut Tile,
    p: &Prim,
    arena: &[f32],
    format: crate::target::DepthFormat,
    bx: i32,
    by: i32,
    m: u16,
) -> u64 {
    let n = ctx.n;
    let s = &p.setup;
    let inv_area = 1.0 / s.area as f64;
    let e0 = s.edge_values(
        i64::from(bx) * SUBPIXEL_ONE + SUBPIXEL_HALF,
        i64::from(by) * SUBPIXEL_ONE + SUBPIXEL_HALF,
    );
    let step = |k: usize| {
        let e = &s.edges[k];
        (i64::from(e.a) * SUBPIXEL_ONE, i64::from(e.b) * SUBPIXEL_ONE)
    };
    let (s0, s1, s2) = (step(0), step(1), step(2));
    let (stepx, stepy) = ([s0.0, s1.0, s2.0], [s0.1, s1.1, s2.1]);
    let depth = ctx.state.depth;
    // The depth plane's column and row terms of the block, [`DepthPlane::at`] term for term
    // (8 evaluations instead of one per covered pixel).
    let (zcols, zrows) = (p.depth.cols4(bx), p.depth.rows4(by));
    let derivs = fs.uses_derivatives();
    let zero = [0.0f32; MAX_VARYINGS];
    let mut quad = [[0.0f32; MAX_VARYINGS]; 4];
    let mut ddx = [0.0f32; MAX_VARYINGS];
    let mut ddy = [0.0f32; MAX_VARYINGS];
    let mut count = 0u64;
    let lx0 = (bx as u32 - tile.x0) as usize;
    let ly0 = (by as u32 - tile.y0) as usize;
    if !derivs {
        // Pixel by pixel over the set bits; λ₁ and λ₂ (for z) first, the rest after the
        // depth test. The same expressions as below, so the same bits.
        let mut bits = m;
        while bits != 0 {
            let t = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let (i, j) = (t & 3, t >> 2);
            let (x, y) = (bx + i as i32, by + j as i32);
            let z = (zcols[i] + zrows[j]) as f32;
            let code = format.encode(z);
            let idx = (ly0 + j) * TILE as usize + lx0 + i;
            if let Some(ds) = depth {
                if !ds.func.passes(code, tile.depth[idx]) {
                    continue;
                }
            }
            let e = |k: usize| (e0[k] + stepx[k] * i as i64 + stepy[k] * j as i64) as f64;
            let l = [
                (e(0) * inv_area) as f32,
                (e(1) * inv_area) as f32,
                (e(2) * inv_area) as f32,
            ];
            interpolate(ctx.kinds, p, arena, l, &mut quad[0][..n]);
            let frag = fragment_input(
                p,
                (x, y),
                pixel_centre(x, y),
                z,
                l,
                &quad[0][..n],
                (&zero[..n], &zero[..n]),
            );
            count += 1;
            if let Some(out) = fs.shade(&frag) {
                if let Some(ds) = depth {
                    if ds.write {
                        tile.depth[idx] = code;
                    }
                }
                write_color(ctx, tile, idx, out.color);
            }
        }
        return count;
    }
    for qj in 0..2usize {
        for qi in 0..2usize {
            let qm = (m >> (8 * qj + 2 * qi)) & 0x33;
            if qm == 0 {
                continue;
            }
            // λ and z at the quad's four pixel centres, from exact stepped edge functions.
            let mut lam = [[0.0f32; 3]; 4];
            let mut zq = [0.0f32; 4];
            for (d, l) in lam.iter_mut().enumerate() {
                let (i, j) = ((2 * qi + (d & 1)) as i64, (2 * qj + (d >> 1)) as i64);
                let e = |k: usize| (e0[k] + stepx[k] * i + stepy[k] * j) as f64;
                *l = [
                    (e(0) * inv_area) as f32,
                    (e(1) * inv_area) as f32,
                    (e(2) * inv_area) as f32,
                ];
                zq[d] = (zcols[i as usize] + zrows[j as usize]) as f32;
            }
            if derivs {
                for d in 0..4 {
                    interpolate(ctx.kinds, p, arena, lam[d], &mut quad[d][..n]);
                }
                for k in 0..n {
                    ddx[k] = quad[1][k] - quad[0][k];
                    ddy[k] = quad[2][k] - quad[0][k];
                }
            }
            for d in 0..4 {
                if qm & (1 << ((d & 1) + 4 * (d >> 1))) == 0 {
                    continue;
                }
                let (l, z) = (lam[d], zq[d]);
                let code = format.encode(z);
                let (i, j) = (2 * qi + (d & 1), 2 * qj + (d >> 1));
                let idx = (ly0 + j) * TILE as usize + lx0 + i;
                if let Some(ds) = depth {
                    if !ds.func.passes(code, tile.depth[idx]) {
                        continue;
                    }
                }
                if !derivs {
                    interpolate(ctx.kinds, p, arena, l, &mut quad[d][..n]);
                }
                let (x, y) = (bx + i as i32, by + j as i32);
                let grads = if derivs {
                    (&ddx[..n], &ddy[..n])
                } else {
                    (&zero[..n], &zero[..n])
                };
                let frag =
                    fragment_input(p, (x, y), pixel_centre(x, y), z, l, &quad[d][..n], grads);
                count += 1;
                if let Some(out) = fs.shade(&frag) {
                    if let Some(ds) = depth {
                        if ds.write {
                            tile.depth[idx] = code;
                        }
                    }
                    write_color(ctx, tile, idx, out.color);
                }
            }
        }
    }
    count
}

/// Per (primitive, tile) constants of the full-block path: the exact edge functions at the
/// pixel centre `(x0, y0)` and their steps per pixel, as f64. Every edge value the tile's
/// blocks need is then an integer below 2^52 (checked here once), so the f64 sums that step
/// them are exact, equal to the i64 values of the scalar path.
struct FullSetup {
    e: [f64; 3],
    sx: [f64; 3],
    sy: [f64; 3],
    x0: i32,
    y0: i32,
    inv_area: f64,
}

impl FullSetup {
    /// The constants for the blocks of `rect` (within one tile), or `None` when some edge
    /// value could reach 2^52 (the blocks then take the scalar path).
    fn new(p: &Prim, rect: &PixelRect) -> Option<Self> {
        let s = &p.setup;
        let e = s.edge_values(
            i64::from(rect.x0) * SUBPIXEL_ONE + SUBPIXEL_HALF,
            i64::from(rect.y0) * SUBPIXEL_ONE + SUBPIXEL_HALF,
        );
        // Blocks start up to 3 pixels before `rect` (4-aligned) and end within the tile.
        let span = i64::from(TILE) + 8;
        let mut f = FullSetup {
            e: [0.0; 3],
            sx: [0.0; 3],
            sy: [0.0; 3],
            x0: rect.x0,
            y0: rect.y0,
            inv_area: 1.0 / s.area as f64,
        };
        for k in 0..3 {
            let (sx, sy) = (
                i64::from(s.edges[k].a) * SUBPIXEL_ONE,
                i64::from(s.edges[k].b) * SUBPIXEL_ONE,
            );
            if e[k].abs() + span * (sx.abs() + sy.abs()) >= 1 << 52 {
                return None;
            }
            f.e[k] = e[k] as f64;
            f.sx[k] = sx as f64;
            f.sy[k] = sy as f64;
        }
        Some(f)
    }

    /// Edge `k`'s values at the block `(bx, by)`: the starts of its four rows and the offsets
    /// of its four columns (exact integers in f64; each pixel's value is one sum of the two,
    /// [`lane_lambda`]).
    #[inline(always)]
    fn rows_cols(&self, k: usize, bx: i32, by: i32) -> ([f64; 4], [f64; 4]) {
        let (sx, sy) = (self.sx[k], self.sy[k]);
        let e = self.e[k] + sx * f64::from(bx - self.x0) + sy * f64::from(by - self.y0);
        (
            [e, e + sy, e + 2.0 * sy, e + 3.0 * sy],
            [0.0, sx, 2.0 * sx, 3.0 * sx],
        )
    }
}

/// The range of the depth codes of a block's 16 pixels, whose depths are
/// `(cols[i] + rows[j]) as f32` ([`DepthPlane::at`]), from its corners alone: f64 addition,
/// the rounding to f32 and every format's encoding are monotone (non-decreasing), and `cols`
/// and `rows` are each monotone along the block (the plane's terms `z₀ + dx·X` and `dy·Y`
/// are rounded products and sums of monotone steps), so the smallest pixel value is
/// `min(cols) + min(rows)` of the two end values, the largest likewise.
///
/// The same holds over a run of blocks along a row (`cols` then holds the first block's
/// first column term and the last block's last one): a superset of each block's range, which
/// keeps the verdict exact (a verdict for every code of the wider range holds for the
/// narrower one) and is formed once per run.
#[inline(always)]
fn block_depth_range(
    format: crate::target::DepthFormat,
    cols: (f64, f64),
    rows: &[f64; 4],
) -> (u32, u32) {
    // Plain comparisons: the terms are never NaN (finite vertex depths, finite gradients),
    // and `f64::min` pays for NaN handling.
    let ends = |a: f64, b: f64| if a <= b { (a, b) } else { (b, a) };
    let ((c0, c1), (r0, r1)) = (ends(cols.0, cols.1), ends(rows[0], rows[3]));
    (
        format.encode((c0 + r0) as f32),
        format.encode((c1 + r1) as f32),
    )
}

/// The depth-code range of a run of `run` blocks from `bx` in the row whose plane terms are
/// `drows`, for the per-block verdict of [`full_block_depth`]; only used, so only formed,
/// when depth is tested but not written.
#[inline(always)]
fn run_depth_range(
    ctx: &Ctx<'_>,
    p: &Prim,
    format: crate::target::DepthFormat,
    bx: i32,
    run: u32,
    drows: &[f64; 4],
) -> (u32, u32) {
    match ctx.state.depth {
        Some(ds) if !ds.write => {
            let last = bx + 4 * (run as i32 - 1);
            let cols = (p.depth.cols4(bx)[0], p.depth.cols4(last)[3]);
            block_depth_range(format, cols, drows)
        }
        _ => (0, 0),
    }
}

/// The early depth test of a fully covered block at `(bx, by)` (`drows`: the depth plane's
/// row terms, `range`: the run's depth-code range, see [`block_depth_range`]): the pixels that
/// pass and the index of the block's top-left pixel in the tile; the pixels' depth codes go
/// to `code` when formed (only when a pixel's own code is needed: always when depth is
/// written).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn full_block_depth(
    ctx: &Ctx<'_>,
    tile: &Tile,
    p: &Prim,
    format: crate::target::DepthFormat,
    (bx, by): (i32, i32),
    drows: &[f64; 4],
    range: (u32, u32),
    code: &mut [u32; 16],
) -> (u16, usize) {
    // Four column parts plus the row's four parts, term for term [`DepthPlane::at`].
    let cols = p.depth.cols4(bx);
    let lx0 = (bx as u32 - tile.x0) as usize;
    let ly0 = (by as u32 - tile.y0) as usize;
    let base = ly0 * TILE as usize + lx0;
    let mask = match ctx.state.depth {
        // Without depth writes the codes are only needed for the test, which a block whose
        // code range lies wholly on one side of the stored range decides at once (see
        // `block_depth_range`).
        Some(ds)
            if !ds.write
                && let Some(all) =
                    crate::lanes::block_verdict(ds.func, range, &load_rows(&tile.depth, base)) =>
        {
            if all {
                u16::MAX
            } else {
                0
            }
        }
        Some(ds) => {
            let mut z = [0.0f32; 16];
            for t in 0..16 {
                z[t] = (cols[t & 3] + drows[t >> 2]) as f32;
            }
            format.encode_16(&z, code);
            crate::lanes::depth_mask(ds.func, code, &load_rows(&tile.depth, base))
        }
        None => u16::MAX,
    };
    (mask, base)
}

/// The shader's constant colour (see [`FragmentShader::constant_color`]) for a target of
/// format `color`, when the shader declares one, does not write depth, and `color` is the
/// format `want` that the caller's prepared store serves ([`Constant8`], [`Constant32`]).
fn constant_color<FS: FragmentShader>(
    fs: &FS,
    color: ColorFormat,
    want: ColorFormat,
) -> Option<Vec4> {
    fs.constant_color()
        .filter(|_| !fs.writes_depth() && color == want)
}

/// The constant colour on an RGBA8 target: its code stored as it is, or blended over the
/// destination with its over operands prepared.
#[derive(Clone, Copy, Debug)]
enum Constant8 {
    Store(u32),
    Over(crate::lanes::OverSource),
}

/// The constant colour on a linear f32 target: stored as it is, or blended over the
/// destination by [`crate::blend::blend_over`], the general path's formula.
#[derive(Clone, Copy, Debug)]
enum Constant32 {
    Store([f32; 4]),
    Over(Vec4),
}

impl Constant8 {
    /// The preparation of `fs`'s constant colour for a draw of `state` into an RGBA8
    /// `color` target.
    fn new<FS: FragmentShader>(fs: &FS, state: &PipelineState, color: ColorFormat) -> Option<Self> {
        let code =
            crate::color::unorm8_encode4(constant_color(fs, color, ColorFormat::Rgba8Unorm)?);
        match state.blend {
            None => Some(Constant8::Store(code)),
            // An opaque source is its own over result (`round(255·S/255) = S`).
            Some(b) if b.is_over() && code >> 24 == 255 => Some(Constant8::Store(code)),
            Some(b) if b.is_over() => Some(Constant8::Over(crate::lanes::OverSource::new(code))),
            Some(_) => None,
        }
    }
}

impl Constant32 {
    /// The preparation of `fs`'s constant colour for a draw of `state` into a linear f32
    /// `color` target.
    fn new<FS: FragmentShader>(fs: &FS, state: &PipelineState, color: ColorFormat) -> Option<Self> {
        let c = constant_color(fs, color, ColorFormat::Rgba32F)?;
        match state.blend {
            None => Some(Constant32::Store(c.to_array())),
            // The general path's opaque skip (`blend_f32`): in f32 an opaque source is not
            // its own over result when the destination is not finite (`d·0`).
            Some(b) if b.is_over() && b.opaque_passes_source() && c.w == 1.0 => {
                Some(Constant32::Store(c.to_array()))
            }
            Some(b) if b.is_over() => Some(Constant32::Over(c)),
            Some(_) => None,
        }
    }
}

/// A block of a shader with a constant colour (`k`, a [`Constant8`] or [`Constant32`]) whose pixels `cover`
/// are covered: the depth test of [`shade_full_block`] on all 16 pixels, masked by the
/// coverage, then the colour stored or blended over the covered pixels that pass, with no
/// shader call and no [`BlockOutput`]. The same bytes as shading each fragment and storing
/// its colour (the depth codes of [`DepthPlane::at`], the store of [`store_block`] with that
/// colour as a uniform block).
///
/// Partial blocks take this path too: for the ~10-pixel triangles of a dense mesh the
/// masked vector test costs less than the test of each covered pixel with its per-pixel
/// dispatch on the compare function (callgrind, see `callgrind_draw.sh`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn constant_block(
    ctx: &Ctx<'_>,
    tile: &mut Tile,
    p: &Prim,
    format: crate::target::DepthFormat,
    (bx, by): (i32, i32),
    drows: &[f64; 4],
    range: (u32, u32),
    cover: u16,
    k: &impl ConstantStore,
) -> u64 {
    let mut code = [0u32; 16];
    let (mask, base) = full_block_depth(ctx, tile, p, format, (bx, by), drows, range, &mut code);
    let mask = mask & cover;
    if mask == 0 {
        return 0;
    }
    if ctx.state.depth.is_some_and(|d| d.write) {
        store_rows(&mut tile.depth, base, mask, &code);
    }
    k.store(tile, base, mask);
    block_count(mask)
}

/// [`constant_block`] over a run of `run` blocks from `(bx, by)` with mask `m` (full when
/// `run > 1`); returns the fragments stored. Two call sites, so that a run's loop is
/// compiled for full masks.
#[inline(always)]
fn constant_run(
    ctx: &Ctx<'_>,
    tile: &mut Tile,
    p: &Prim,
    format: crate::target::DepthFormat,
    (bx, by, m, run): (i32, i32, u16, u32),
    k: &impl ConstantStore,
) -> u64 {
    let dr = &p.depth.rows4(by);
    let range = run_depth_range(ctx, p, format, bx, run, dr);
    if m == u16::MAX {
        let mut c = 0;
        for i in 0..run as i32 {
            c += constant_block(ctx, tile, p, format, (bx + 4 * i, by), dr, range, m, k);
        }
        c
    } else {
        constant_block(ctx, tile, p, format, (bx, by), dr, range, m, k)
    }
}

/// A constant colour prepared for one target kind: how it lands on a block's pixels.
trait ConstantStore {
    /// Stores (or blends) the colour into the pixels `m` of the block at `base`.
    fn store(&self, tile: &mut Tile, base: usize, m: u16);
}

impl ConstantStore for Constant8 {
    #[inline(always)]
    fn store(&self, tile: &mut Tile, base: usize, m: u16) {
        store_constant8(tile, base, m, self);
    }
}

impl ConstantStore for Constant32 {
    #[inline(always)]
    fn store(&self, tile: &mut Tile, base: usize, m: u16) {
        store_constant32(tile, base, m, self);
    }
}

/// [`store_constant8`] on a linear f32 target: full blocks row by row, others pixel by
/// pixel, each case its own loop (the blend's operands are then hoisted out of it).
#[inline(always)]
fn store_constant32(tile: &mut Tile, base: usize, m: u16, k: &Constant32) {
    let span = &mut tile.color[base..base + 3 * TILE as usize + 4];
    let rows = span.chunks_mut(TILE as usize).take(4);
    match (k, m == u16::MAX) {
        (Constant32::Store(c), true) => {
            for row in rows {
                row[..4].fill(*c);
            }
        }
        (Constant32::Over(s), true) => {
            for row in rows {
                for d in &mut row[..4] {
                    *d = crate::blend::blend_over(*s, Vec4::from_array(*d)).to_array();
                }
            }
        }
        (Constant32::Store(c), false) => {
            for (j, row) in rows.enumerate() {
                for (i, d) in row[..4].iter_mut().enumerate() {
                    if m >> (4 * j + i) & 1 != 0 {
                        *d = *c;
                    }
                }
            }
        }
        (Constant32::Over(s), false) => {
            for (j, row) in rows.enumerate() {
                for (i, d) in row[..4].iter_mut().enumerate() {
                    if m >> (4 * j + i) & 1 != 0 {
                        *d = crate::blend::blend_over(*s, Vec4::from_array(*d)).to_array();
                    }
                }
            }
        }
    }
}

/// Stores the prepared constant `k` into the pixels `m` of the RGBA8 block at `base` (its
/// top-left pixel in the tile), or blends it over them: each case its own loop, unrolled over
/// the four rows, full blocks in place (a `match` inside one loop cost ~1.3 instructions per
/// pixel more, measured).
#[inline(always)]
fn store_constant8(tile: &mut Tile, base: usize, m: u16, k: &Constant8) {
    let span = &mut tile.color8[base..base + 3 * TILE as usize + 4];
    let row = |j: usize| j * TILE as usize..j * TILE as usize + 4;
    match (k, m == u16::MAX) {
        (Constant8::Store(c), true) => {
            for j in 0..4 {
                span[row(j)].fill(*c);
            }
        }
        (Constant8::Over(src), true) => {
            for j in 0..4 {
                let r = &mut span[row(j)];
                let d = [r[0], r[1], r[2], r[3]];
                r.copy_from_slice(&src.apply(d));
            }
        }
        (_, false) => {
            let mut new = [0u32; 16];
            for j in 0..4 {
                let r = &span[row(j)];
                new[4 * j..4 * j + 4].copy_from_slice(&match k {
                    Constant8::Store(c) => [*c; 4],
                    Constant8::Over(src) => src.apply([r[0], r[1], r[2], r[3]]),
                });
            }
            store_rows(&mut tile.color8, base, m, &new);
        }
    }
}

/// The number of pixels of a block mask (baseline x86-64 has no popcnt: counting a full
/// block's bits cost ~18 instructions).
#[inline(always)]
fn block_count(mask: u16) -> u64 {
    if mask == u16::MAX {
        16
    } else {
        u64::from(mask.count_ones())
    }
}

/// A fully covered 4×4 block, single sample, early depth: the same values as
/// [`shade_block_single`] bit for bit, computed in arrays the compiler vectorises, with the
/// exact edge functions stepped in f64 ([`FullSetup`]). λ₀ is only formed when varyings need
/// it (the shader's barycentrics compute it on demand, the same expression).
#[allow(clippy::too_many_arguments)]
#[inline]
fn shade_full_block<FS: FragmentShader, const NV: usize>(
    ctx: &Ctx<'_>,
    fs: &FS,
    tile: &mut Tile,
    p: &Prim,
    arena: &[f32],
    format: crate::target::DepthFormat,
    fset: &FullSetup,
    out: &mut BlockOutput,
    (bx, by): (i32, i32),
    drows: &[f64; 4],
    range: (u32, u32),
) -> u64 {
    let n = ctx.n;
    let inv_area = fset.inv_area;
    // Written out: `[0, 1, 2].map(..)` was left as a call per element (callgrind).
    let edges = [
        fset.rows_cols(0, bx, by),
        fset.rows_cols(1, bx, by),
        fset.rows_cols(2, bx, by),
    ];
    // Depth: four column parts plus the row's four parts (`drows`, [`DepthPlane::rows4`],
    // the same for a run's blocks).
    let mut code = [0u32; 16];
    let (mask, base) = full_block_depth(ctx, tile, p, format, (bx, by), drows, range, &mut code);
    if mask == 0 {
        return 0;
    }
    let cols = p.depth.cols4(bx);
    // NV = 0 when nothing is interpolated, so that no varying storage is even zeroed.
    let mut vary = [[0.0f32; 16]; NV];
    if n > 0 {
        let mut lam = [[0.0f32; 16]; 3];
        for (k, (rows, cols)) in edges.iter().enumerate() {
            for t in 0..16 {
                lam[k][t] = lane_lambda(rows, cols, inv_area, t);
            }
        }
        interpolate_16(ctx.kinds, p, arena, &lam, &mut vary[..n]);
    }
    let input = BlockInput {
        x: bx as u32,
        y: by as u32,
        mask,
        depth: (cols, *drows),
        varyings: &vary[..n],
        edges: &edges,
        inv_area,
        order: p.order,
        front_facing: p.front,
        primitive: p.id,
    };
    out.clear();
    fs.shade_block(&input, out);
    store_block(ctx, tile, base, &code, out.mask() & mask, out);
    block_count(mask)
}

/// Depth write and colour store (blended as the draw says) of the pixels `m` of a block whose
/// shaded colours are `out` and depth codes `code`; `base` indexes the
/// block's top-left pixel in the tile. The unorm8 target runs the block at once: one
/// quantisation for a uniform block (a flat shader's), and the fixed-point over operator in
/// 16-bit lanes; the others go pixel by pixel through [`write_color`].
#[inline(always)]
fn store_block(
    ctx: &Ctx<'_>,
    tile: &mut Tile,
    base: usize,
    code: &[u32; 16],
    m: u16,
    out: &mut BlockOutput,
) {
    if m == 0 {
        return;
    }
    let at = |t: usize| base + (t >> 2) * TILE as usize + (t & 3);
    if ctx.state.depth.is_some_and(|d| d.write) {
        store_rows(&mut tile.depth, base, m, code);
    }
    if ctx.color == ColorFormat::Rgba8Unorm
        && let Some(src) = out.rgba8()
    {
        // The shader's codes are what encoding their colours would give (`set_rgba8`): stored
        // or blended as they are, as the per-pixel branch below does with encoded colours.
        let res = match &ctx.state.blend {
            None => *src,
            Some(b) => blend_codes8(ctx, b, src, &load_rows(&tile.color8, base)),
        };
        store_rows(&mut tile.color8, base, m, &res);
        return;
    }
    out.flatten_codes();
    let uniform = out
        .uniform()
        .or_else(|| crate::lanes::uniform(out.colors()));
    if ctx.color == ColorFormat::Rgba32F {
        // Over one bounds-checked span of the tile.
        let span = &mut tile.color[base..base + 3 * TILE as usize + 4];
        if let Some(c) = uniform.filter(|_| m == u16::MAX) {
            // A full uniform block: row by row, without a per-pixel mask test, and with
            // `color_f32`'s choice made once for the block.
            let rows = span.chunks_mut(TILE as usize).take(4);
            match blend_f32(ctx, c) {
                Some(b) => {
                    for row in rows {
                        for d in &mut row[..4] {
                            *d = blend_one(ctx, b, c, *d);
                        }
                    }
                }
                None => {
                    for row in rows {
                        row[..4].fill(c.to_array());
                    }
                }
            }
            return;
        }
        for t in 0..16 {
            if m & (1 << t) != 0 {
                let dst = &mut span[(t >> 2) * TILE as usize + (t & 3)];
                *dst = color_f32(ctx, uniform.unwrap_or(out.colors()[t]), *dst);
            }
        }
        return;
    }
    if ctx.color != ColorFormat::Rgba8Unorm {
        let mut bits = m;
        while bits != 0 {
            let t = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            write_color(ctx, tile, at(t), uniform.unwrap_or(out.colors()[t]));
        }
        return;
    }
    let uniform = uniform.map(|c| {
        let key = [c.x.to_bits(), c.y.to_bits(), c.z.to_bits(), c.w.to_bits()];
        match out.memo8 {
            Some((k, code)) if k == key => code,
            _ => {
                let code = crate::color::unorm8_encode4(c);
                out.memo8 = Some((key, code));
                code
            }
        }
    });
    let res = match (&ctx.state.blend, uniform) {
        (None, Some(c)) => {
            // Straight from the register into the rows (not through a 16-word array).
            store_constant8(tile, base, m, &Constant8::Store(c));
            return;
        }
        (None, None) => crate::lanes::encode_unorm8(out.colors()),
        (Some(b), _) => {
            // Loaded where used: the in-place over below reads the rows itself.
            let dst = |tile: &Tile| load_rows(&tile.color8, base);
            match uniform {
                Some(c) if ctx.over && !(ctx.opaque_skip && c >> 24 == 255) => {
                    let src = match out.over8 {
                        Some(o) if o.source() == c => o,
                        _ => *out.over8.insert(crate::lanes::OverSource::new(c)),
                    };
                    // In place, row by row: no copy of the block through the stack.
                    store_constant8(tile, base, m, &Constant8::Over(src));
                    return;
                }
                Some(c) => {
                    let dst = dst(tile);
                    std::array::from_fn(|t| blend_packed_unorm8(ctx, b, c, dst[t]))
                }
                None => blend_codes8(
                    ctx,
                    b,
                    &crate::lanes::encode_unorm8(out.colors()),
                    &dst(tile),
                ),
            }
        }
    };
    store_rows(&mut tile.color8, base, m, &res);
}

/// Writes the pixels `m` of a block's 16 values `v` into a tile buffer (`base` = the block's
/// top-left pixel): row copies for a full block, lane selects otherwise (no branch per pixel).
#[inline(always)]
fn store_rows(buf: &mut [u32], base: usize, m: u16, v: &[u32; 16]) {
    // One bounds check for the block's span; the rows are then sub-slices of it.
    let merged;
    let v = if m == u16::MAX {
        v
    } else {
        merged = crate::lanes::select16(m, v, &load_rows(buf, base));
        &merged
    };
    let span = &mut buf[base..base + 3 * TILE as usize + 4];
    for j in 0..4 {
        span[j * TILE as usize..j * TILE as usize + 4].copy_from_slice(&v[4 * j..4 * j + 4]);
    }
}

/// The 16 values of a block in a tile buffer (`base` = its top-left pixel), row-major.
#[inline(always)]
fn load_rows(buf: &[u32], base: usize) -> [u32; 16] {
    let span = &buf[base..base + 3 * TILE as usize + 4];
    let mut out = [0u32; 16];
    for j in 0..4 {
        out[4 * j..4 * j + 4].copy_from_slice(&span[j * TILE as usize..j * TILE as usize + 4]);
    }
    out
}

/// The multi-sample coverage walk: 4×4 blocks of `rect` with per-pixel sample masks.
/// Blocks are rejected or accepted whole using the bounding box of the sample positions
/// (conservative for rejection and acceptance, hence exact); the others are tested sample by
/// sample in i64.
fn msaa_blocks(
    s: &TriangleSetup,
    rect: PixelRect,
    offsets: &[[i64; 2]],
    emit: &mut dyn FnMut(i32, i32, &[u16; 16]),
) {
    // Samples may sit anywhere in the pixel: include pixels whose square touches the box.
    let bb = PixelRect {
        x0: s.bbox.x0 - 1,
        y0: s.bbox.y0 - 1,
        x1: s.bbox.x1 + 1,
        y1: s.bbox.y1 + 1,
    };
    let rect = rect.intersect(&bb);
    if rect.is_empty() {
        return;
    }
    let ox0 = offsets.iter().map(|o| o[0]).min().unwrap_or(0);
    let ox1 = offsets.iter().map(|o| o[0]).max().unwrap_or(0);
    let oy0 = offsets.iter().map(|o| o[1]).min().unwrap_or(0);
    let oy1 = offsets.iter().map(|o| o[1]).max().unwrap_or(0);
    let full: u16 = if offsets.len() == 16 {
        u16::MAX
    } else {
        (1u16 << offsets.len()) - 1
    };
    let mut by = rect.y0 & !3;
    while by <= rect.y1 {
        let mut bx = rect.x0 & !3;
        while bx <= rect.x1 {
            let sx = i64::from(bx) * SUBPIXEL_ONE + ox0;
            let sy = i64::from(by) * SUBPIXEL_ONE + oy0;
            let spanx = 3 * SUBPIXEL_ONE + ox1 - ox0;
            let spany = 3 * SUBPIXEL_ONE + oy1 - oy0;
            let e = s.edge_values(sx, sy);
            let mut reject = false;
            let mut accept = true;
            for i in 0..3 {
                let a = i64::from(s.edges[i].a) * spanx;
                let b = i64::from(s.edges[i].b) * spany;
                let e0 = e[i] - i64::from(s.edges[i].bias);
                if e0 + a.max(0) + b.max(0) < 0 {
                    reject = true;
                }
                if e0 + a.min(0) + b.min(0) < 0 {
                    accept = false;
                }
            }
            if !reject {
                let mut masks = [0u16; 16];
                let mut any = false;
                for j in 0..4 {
                    for i in 0..4 {
                        let (x, y) = (bx + i, by + j);
                        if x < rect.x0 || x > rect.x1 || y < rect.y0 || y > rect.y1 {
                            continue;
                        }
                        let m = if accept {
                            full
                        } else {
                            let mut m = 0u16;
                            for (k, o) in offsets.iter().enumerate() {
                                let px = i64::from(x) * SUBPIXEL_ONE + o[0];
                                let py = i64::from(y) * SUBPIXEL_ONE + o[1];
                                if s.covers(px, py) {
                                    m |= 1 << k;
                                }
                            }
                            m
                        };
                        masks[(4 * j + i) as usize] = m;
                        any |= m != 0;
                    }
                }
                if any {
                    emit(bx, by, &masks);
                }
            }
            bx += 4;
        }
        by += 4;
    }
}

/// Depth test, shading, depth write and blending of the covered samples of one 4×4 block.
#[allow(clippy::too_many_arguments)]
fn shade_block<FS: FragmentShader>(
    ctx: &Ctx<'_>,
    fs: &FS,
    tile: &mut Tile,
    p: &Prim,
    arena: &[f32],
    offsets: &[[i64; 2]],
    format: crate::target::DepthFormat,
    bx: i32,
    by: i32,
    masks: &[u16; 16],
) -> u64 {
    let n = ctx.n;
    let ns = offsets.len();
    let s = &p.setup;
    let inv_area = 1.0 / s.area as f64;
    let derivs = fs.uses_derivatives();
    let depth = ctx.state.depth;
    let late_z = fs.writes_depth();
    let mut count = 0u64;
    // Varyings of the four pixels of a quad, and their derivatives.
    let mut quad = [[0.0f32; MAX_VARYINGS]; 4];
    let mut ddx = [0.0f32; MAX_VARYINGS];
    let mut ddy = [0.0f32; MAX_VARYINGS];
    let mut vary = [0.0f32; MAX_VARYINGS];
    let zero = [0.0f32; MAX_VARYINGS];
    for qj in 0..2 {
        for qi in 0..2 {
            let qmask = [0, 1, 4, 5].map(|d| masks[(8 * qj + 2 * qi + d) as usize]);
            if qmask.iter().all(|m| *m == 0) {
                continue;
            }
            if derivs {
                // Coarse derivatives from the quad's pixel centres (helpers included).
                for (d, qv) in quad.iter_mut().enumerate() {
                    let x = bx + 2 * qi + (d as i32 & 1);
                    let y = by + 2 * qj + (d as i32 >> 1);
                    let l = barycentrics(
                        s,
                        inv_area,
                        i64::from(x) * SUBPIXEL_ONE + SUBPIXEL_HALF,
                        i64::from(y) * SUBPIXEL_ONE + SUBPIXEL_HALF,
                    );
                    interpolate(ctx.kinds, p, arena, l, &mut qv[..n]);
                }
                for k in 0..n {
                    ddx[k] = quad[1][k] - quad[0][k];
                    ddy[k] = quad[2][k] - quad[0][k];
                }
            }
            for d in 0..4 {
                let m = qmask[d];
                if m == 0 {
                    continue;
                }
                let x = bx + 2 * qi + (d as i32 & 1);
                let y = by + 2 * qj + (d as i32 >> 1);
                let local = ((y as u32 - tile.y0) * TILE + (x as u32 - tile.x0)) as usize * ns;
                // Early depth test per covered sample.
                let mut pass = 0u16;
                let mut codes = [0u32; 16];
                let mut zs = [0.0f32; 16];
                let mut lams = [[0.0f32; 3]; 16];
                for (k, o) in offsets.iter().enumerate() {
                    if m & (1 << k) == 0 {
                        continue;
                    }
                    let (sx, sy) = (
                        i64::from(x) * SUBPIXEL_ONE + o[0],
                        i64::from(y) * SUBPIXEL_ONE + o[1],
                    );
                    let l = barycentrics(s, inv_area, sx, sy);
                    let z = p.depth.at(sx, sy);
                    lams[k] = l;
                    zs[k] = z;
                    let code = format.encode(z);
                    codes[k] = code;
                    let ok = match depth {
                        Some(ds) if !late_z => ds.func.passes(code, tile.depth[local + k]),
                        _ => true,
                    };
                    if ok {
                        pass |= 1 << k;
                    }
                }
                if pass == 0 {
                    continue;
                }
                let per_sample = ctx.state.sample_shading && ns > 1;
                let mut shaded_once: Option<Option<FragmentOutput>> = None;
                for k in 0..ns {
                    if pass & (1 << k) == 0 {
                        continue;
                    }
                    let out = if per_sample || shaded_once.is_none() {
                        // Shade at the pixel centre (MSAA) or at the sample (super-sampling).
                        let ((l, zc), sxy) = if per_sample {
                            ((lams[k], zs[k]), offsets[k])
                        } else if ns == 1 {
                            ((lams[0], zs[0]), offsets[0])
                        } else {
                            let c = [SUBPIXEL_HALF, SUBPIXEL_HALF];
                            let (sx, sy) = (
                                i64::from(x) * SUBPIXEL_ONE + c[0],
                                i64::from(y) * SUBPIXEL_ONE + c[1],
                            );
                            ((barycentrics(s, inv_area, sx, sy), p.depth.at(sx, sy)), c)
                        };
                        interpolate(ctx.kinds, p, arena, l, &mut vary[..n]);
                        let position = Vec2::new(
                            (i64::from(x) * SUBPIXEL_ONE + sxy[0]) as f32 / SUBPIXEL_ONE as f32,
                            (i64::from(y) * SUBPIXEL_ONE + sxy[1]) as f32 / SUBPIXEL_ONE as f32,
                        );
                        let grads = if derivs {
                            (&ddx[..n], &ddy[..n])
                        } else {
                            (&zero[..n], &zero[..n])
                        };
                        let frag = fragment_input(p, (x, y), position, zc, l, &vary[..n], grads);
                        count += 1;
                        let o = fs.shade(&frag);
                        shaded_once = Some(o);
                        o
                    } else {
                        shaded_once.flatten()
                    };
                    let Some(out) = out else { continue };
                    let mut code = codes[k];
                    if let Some(ds) = depth {
                        if late_z {
                            let zk = out.depth.unwrap_or(zs[k]);
                            code = format.encode(zk);
                            if !ds.func.passes(code, tile.depth[local + k]) {
                                continue;
                            }
                        }
                        if ds.write {
                            tile.depth[local + k] = code;
                        }
                    }
                    write_color(ctx, tile, local + k, out.color);
                }
            }
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::splitmix64;
    use crate::state::Viewport;
    use crate::target::DepthFormat;

    #[test]
    fn block_depth_range_holds_every_pixel() {
        // The corner argument of `block_depth_range`: over random planes (gradients from
        // flat to ~2⁻¹⁰ per sub-pixel, i.e. a full depth range over 4 px), vertex offsets
        // up to 2^14 px and every format, each pixel's code lies in the range, and the range
        // is attained (its ends are the codes of two corner pixels).
        let mut seed = 5u64;
        let mut rnd = || {
            seed = splitmix64(seed);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for it in 0..3000 {
            let g = 2f64.powi(-10 - it % 30);
            let d = DepthPlane {
                z0: rnd(),
                dx: g * (2.0 * rnd() - 1.0),
                dy: g * (2.0 * rnd() - 1.0),
                ox: (rnd() * f64::from(1 << 22)) as i64,
                oy: (rnd() * f64::from(1 << 22)) as i64,
            };
            let (bx, by) = ((rnd() * 4096.0) as i32 * 4, (rnd() * 4096.0) as i32 * 4);
            let (cols, rows) = (d.cols4(bx), d.rows4(by));
            for format in [DepthFormat::Unorm24, DepthFormat::Unorm16, DepthFormat::F32] {
                let (lo, hi) = block_depth_range(format, (cols[0], cols[3]), &rows);
                let codes: Vec<u32> = (0..16)
                    .map(|t| format.encode((cols[t & 3] + rows[t >> 2]) as f32))
                    .collect();
                assert!(
                    codes.iter().all(|c| (lo..=hi).contains(c)),
                    "{d:?} {format:?}"
                );
                assert!(codes.contains(&lo) && codes.contains(&hi));
            }
        }
    }

    #[test]
    fn interpolation_reproduces_vertex_values() {
        // At a vertex the exact edge functions are 0 or the area, so λ is exactly 0 or 1 and
        // the plane relative to vertex 0 returns s₀ + 1·(sᵢ − s₀) (or s₀ for vertex 0): one
        // subtraction and one addition of same-sign values of similar size, ≤ 1 ulp each, so
        // within 2 ulp of sᵢ, for perspective-correct and noperspective varyings alike
        // (measured: at most 1 ulp over 500 triangles).
        let state = PipelineState::default();
        let kinds = [
            Interpolation::Perspective,
            Interpolation::Perspective,
            Interpolation::NoPerspective,
            Interpolation::NoPerspective,
        ];
        let vp = Viewport::full(64, 64);
        let ctx = Ctx {
            kinds: &kinds,
            n: 4,
            planes: ClipPlanes {
                depth: ClipDepth::NegOneToOne,
                gx: 1.0,
                gy: 1.0,
            },
            depth_mode: ClipDepth::NegOneToOne,
            state: &state,
            vx: vp.x,
            vy: vp.y,
            vw: vp.width,
            vh: vp.height,
            dmin: 0.0,
            dmax: 1.0,
            opaque_skip: false,
            over: false,
            color: ColorFormat::Rgba32F,
            constant8: None,
            constant32: None,
        };
        let mut seed = 99u64;
        let mut rnd = || {
            seed = splitmix64(seed);
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        let (mut worst, mut worst_z) = (0u32, 0u32);
        for _ in 0..500 {
            let mut tri = [ClipVertex {
                p: Vec4::ZERO,
                v: [0.0; MAX_VARYINGS],
            }; 3];
            for c in &mut tri {
                // A pixel centre, at a random w.
                let (x, y) = ((rnd() * 64.0).floor() + 0.5, (rnd() * 64.0).floor() + 0.5);
                let w = 0.25 + 3.0 * rnd();
                let z = 2.0 * rnd() - 1.0;
                c.p = Vec4::new((x / 32.0 - 1.0) * w, (1.0 - y / 32.0) * w, z * w, w);
                for k in 0..4 {
                    c.v[k] = (1 + k) as f32 + rnd();
                }
            }
            let (mut prims, mut arena, mut st) = (Vec::new(), Vec::new(), DrawStats::default());
            emit(&ctx, &tri, 0, &mut prims, &mut arena, &mut st);
            let Some(p) = prims.first() else { continue };
            // Window depths as `emit` forms them (depth range [0, 1]).
            let zs = tri.map(|c| 0.5 * (c.p.z / c.p.w) + 0.5);
            let inv_area = 1.0 / p.setup.area as f64;
            for k in 0..3 {
                let [sx, sy] = p.setup.v[k];
                let l = barycentrics(&p.setup, inv_area, i64::from(sx), i64::from(sy));
                // At a vertex the f64 plane is off by a few 2⁻⁵² of its terms (here ≤ ~10:
                // depth changes ≤ 1 over triangles of ≤ 64 px), below half an ulp of any
                // window depth above ~2⁻²⁰, so its one rounding to f32 gives the vertex's
                // depth exactly in all but rare draws, and 1 ulp off in those.
                let z = p.depth.at(i64::from(sx), i64::from(sy));
                worst_z = worst_z.max(infographe_math::float::ulps_between(
                    z,
                    zs[p.order[k] as usize],
                ));
                let mut out = [0.0f32; 4];
                interpolate(&kinds, p, &arena, l, &mut out);
                let want = tri[p.order[k] as usize].v;
                for c in 0..4 {
                    worst = worst.max(infographe_math::float::ulps_between(out[c], want[c]));
                }
            }
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert!(worst_z <= 1, "depth at a vertex: {worst_z} ulp");
    }
}
