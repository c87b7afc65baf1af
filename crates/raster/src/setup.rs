//! Triangle setup and coverage: fixed-point vertices with 8 sub-pixel bits, integer edge
//! functions with the top-left fill rule, and the hierarchical 16×16 → 4×4 → pixel walk.
//!
//! # Coordinates
//! The rasterizer works in *row coordinates*: x to the right, y increasing with the row index
//! of the framebuffer, in sub-pixel units (`1/256` pixel, [`SUBPIXEL_BITS`] = 8 as D3D11's
//! `SUBPIXEL_FRACTIONAL_BIT_COUNT` and llvmpipe's `FIXED_ORDER`). Pixel `(i, j)` has its
//! single-sample position at its centre `(256·i + 128, 256·j + 128)`.
//!
//! # The inside test
//! The course writes "un point est à l'intérieur ⇔ Aᵢx + Bᵢy + C > 0, i = 1…3". Here each edge
//! function is `E(p) = A·(p.x − a.x) + B·(p.y − a.y)` measured from the edge's first vertex `a`
//! (not the framebuffer origin), exact in integers. Points *on* an edge (`E = 0`) belong to
//! the triangle only when the edge is a top or left edge (the fill rule, see
//! [`FillConvention`]); this is folded into a bias of −1 on the other edges so that the test
//! is `E − bias ≥ 0` for all three edges (llvmpipe `lp_setup_tri.c` does the same). Two
//! triangles sharing an edge then cover every sample on it exactly once.
//!
//! # Integer widths
//! Coordinates are bounded by [`MAX_FIXED_COORD`] (the clipper's guard band keeps them there),
//! so edge functions fit i64 with margin: `|A|, |B|, |p − a| ≤ 2^28` and `|E| < 2^58`. When the
//! triangle's bounding box spans less than [`SMALL_SPAN`] sub-pixels (112 pixels) every value
//! met in the walk fits i32 (`|A|, |p − a| < 2^15`, `|E| < 2^31`), and the same generic walk
//! runs in i32. A test checks that both widths give identical masks.

/// Sub-pixel precision of snapped vertices, in bits.
pub const SUBPIXEL_BITS: u32 = 8;
/// One pixel in sub-pixel units.
pub const SUBPIXEL_ONE: i64 = 1 << SUBPIXEL_BITS;
/// Half a pixel in sub-pixel units: the offset of a pixel centre from its corner.
pub const SUBPIXEL_HALF: i64 = SUBPIXEL_ONE / 2;
/// The largest accepted |coordinate| of a snapped vertex, in sub-pixels (2^19 pixels).
pub const MAX_FIXED_COORD: i64 = 1 << 27;
/// Bounding boxes narrower and shorter than this (in sub-pixels) use the i32 path: the walk
/// visits samples at most 16 pixels (4096 sub-pixels) outside the box, so `|p − a|` stays
/// below `SMALL_SPAN + 4096 = 2^15` and `|A·dx + B·dy| < 2^31`.
pub const SMALL_SPAN: i64 = (1 << 15) - 4096;

/// Which edges own the samples lying exactly on them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FillConvention {
    /// Direct3D / Vulkan: the framebuffer's row 0 is the top of the image (y down) and top and
    /// left edges are included. NDC `y = +1` maps to row 0.
    #[default]
    TopLeftYDown,
    /// OpenGL: window y points up and row 0 is the *bottom* row (as `glReadPixels` returns
    /// it); NDC `y = +1` maps to the last row. The GL specification leaves ties to the
    /// implementation; this is Mesa's choice (gallium's `bottom_edge_rule`, set whenever the
    /// storage is flipped so that the result in window coordinates never depends on it): the
    /// rule is applied in row order, so the edges that own their samples are the left ones and
    /// the horizontal ones with the interior at *larger* rows — the bottom edges in y-up
    /// window coordinates. Images equal an OpenGL implementation's read-back row for row;
    /// `tests/llvmpipe_coverage.rs` checks it against Mesa llvmpipe's, ties included.
    GlBottomUp,
}

/// An inclusive rectangle of pixel indices; empty when `x0 > x1` or `y0 > y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    /// First column.
    pub x0: i32,
    /// First row.
    pub y0: i32,
    /// Last column (inclusive).
    pub x1: i32,
    /// Last row (inclusive).
    pub y1: i32,
}

impl PixelRect {
    /// Whether the rectangle holds no pixel.
    pub fn is_empty(&self) -> bool {
        self.x0 > self.x1 || self.y0 > self.y1
    }

    /// The intersection of two rectangles (possibly empty).
    #[inline]
    pub fn intersect(&self, o: &PixelRect) -> PixelRect {
        PixelRect {
            x0: self.x0.max(o.x0),
            y0: self.y0.max(o.y0),
            x1: self.x1.min(o.x1),
            y1: self.y1.min(o.y1),
        }
    }

    /// Whether the 16×16 pixels from `(x, y)` all lie inside.
    #[inline]
    fn contains_block16(&self, x: i32, y: i32) -> bool {
        x >= self.x0 && y >= self.y0 && x + 15 <= self.x1 && y + 15 <= self.y1
    }
}

/// One edge function `E(p) = a·(p.x − x) + b·(p.y − y) − bias`; a sample is inside the edge's
/// half-plane when `E ≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    /// The coefficient of x (`a.y − b.y` for the edge from `a` to `b`).
    pub a: i32,
    /// The coefficient of y (`b.x − a.x`).
    pub b: i32,
    /// 0 on top/left edges, 1 on the others (the fill rule).
    pub bias: i32,
}

/// A triangle ready to rasterize: snapped, oriented so that the interior has positive edge
/// functions, with its fill-rule biases and pixel bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleSetup {
    /// The vertices in row coordinates (sub-pixels), in the oriented order.
    pub v: [[i32; 2]; 3],
    /// `edges[i]` is the edge opposite `v[i]`, from `v[i+1]` to `v[i+2]`, so that the
    /// barycentric coordinate of `v[i]` is `E_i / area`.
    pub edges: [Edge; 3],
    /// Twice the triangle's area in sub-pixel² units (> 0).
    pub area: i64,
    /// The pixels whose centres lie in the vertices' bounding box.
    pub bbox: PixelRect,
    /// The bounding box is small enough for the i32 walk.
    pub small: bool,
    /// The input order was reversed to orient the triangle (its signed area was negative).
    pub swapped: bool,
}

/// Floor division by a positive power of two, for sub-pixel → pixel conversions.
fn floor_div(a: i64, b: i64) -> i64 {
    a.div_euclid(b)
}

impl TriangleSetup {
    /// Sets up a triangle from snapped vertices in row coordinates (sub-pixels).
    ///
    /// Returns `None` for zero-area triangles and for coordinates beyond
    /// [`MAX_FIXED_COORD`] (which the pipeline's guard band never produces). The signed area
    /// (`> 0` when the vertices turn clockwise on screen in a y-down frame) is not used for
    /// culling here; [`signed_area2`] gives it to the caller.
    pub fn new(v: [[i64; 2]; 3], fill: FillConvention) -> Option<TriangleSetup> {
        if v.iter().flatten().any(|c| c.abs() > MAX_FIXED_COORD) {
            return None;
        }
        let area = signed_area2(v);
        if area == 0 {
            return None;
        }
        let swapped = area < 0;
        let v = if swapped { [v[0], v[2], v[1]] } else { v };
        let area = area.abs();
        let mut edges = [Edge {
            a: 0,
            b: 0,
            bias: 0,
        }; 3];
        for (i, e) in edges.iter_mut().enumerate() {
            let p = v[(i + 1) % 3];
            let q = v[(i + 2) % 3];
            // Compute edge function coefficients: the gradient (a, b) points into the triangle.
            let a = p[1] - q[1];
            let b = q[0] - p[0];
            // Both conventions apply the top-left rule in row coordinates; they differ only in
            // where NDC +y lands (the first or the last row), which the caller decides.
            let owns = match fill {
                FillConvention::TopLeftYDown | FillConvention::GlBottomUp => {
                    a > 0 || (a == 0 && b > 0)
                }
            };
            *e = Edge {
                a: a as i32,
                b: b as i32,
                bias: i32::from(!owns),
            };
        }
        let xmin = v.iter().map(|p| p[0]).min().unwrap_or(0);
        let xmax = v.iter().map(|p| p[0]).max().unwrap_or(0);
        let ymin = v.iter().map(|p| p[1]).min().unwrap_or(0);
        let ymax = v.iter().map(|p| p[1]).max().unwrap_or(0);
        // Pixel i is in the box when its centre 256·i + 128 lies in [min, max].
        let bbox = PixelRect {
            x0: -floor_div(-(xmin - SUBPIXEL_HALF), SUBPIXEL_ONE) as i32,
            y0: -floor_div(-(ymin - SUBPIXEL_HALF), SUBPIXEL_ONE) as i32,
            x1: floor_div(xmax - SUBPIXEL_HALF, SUBPIXEL_ONE) as i32,
            y1: floor_div(ymax - SUBPIXEL_HALF, SUBPIXEL_ONE) as i32,
        };
        let small = xmax - xmin < SMALL_SPAN && ymax - ymin < SMALL_SPAN;
        Some(TriangleSetup {
            v: v.map(|p| [p[0] as i32, p[1] as i32]),
            edges,
            area,
            bbox,
            small,
            swapped,
        })
    }

    /// The three edge functions at a sample position (sub-pixels), exact, *without* the
    /// fill-rule bias: `λᵢ = Eᵢ / area` are the screen-space barycentric coordinates.
    #[inline]
    pub fn edge_values(&self, sx: i64, sy: i64) -> [i64; 3] {
        let mut out = [0i64; 3];
        for (i, e) in self.edges.iter().enumerate() {
            let p = self.v[(i + 1) % 3];
            out[i] =
                i64::from(e.a) * (sx - i64::from(p[0])) + i64::from(e.b) * (sy - i64::from(p[1]));
        }
        out
    }

    /// Whether the sample at `(sx, sy)` (sub-pixels) is covered, by direct i64 evaluation.
    #[inline]
    pub fn covers(&self, sx: i64, sy: i64) -> bool {
        let e = self.edge_values(sx, sy);
        (0..3).all(|i| e[i] - i64::from(self.edges[i].bias) >= 0)
    }
}

/// Twice the signed area `(v1 − v0) × (v2 − v0)` of snapped vertices, exact.
pub fn signed_area2(v: [[i64; 2]; 3]) -> i64 {
    (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[2][0] - v[0][0]) * (v[1][1] - v[0][1])
}

/// Snaps a window coordinate (pixels, row coordinates) to the sub-pixel grid, rounding to
/// nearest. Returns `None` for NaN and for values beyond [`MAX_FIXED_COORD`].
pub fn snap(x: f32) -> Option<i64> {
    let s = f64::from(x) * SUBPIXEL_ONE as f64;
    if s.is_finite() && s.abs() <= MAX_FIXED_COORD as f64 {
        // Round half away from zero by truncating s ± ½ (exact in f64 below 2^52).
        Some((s + 0.5f64.copysign(s)) as i64)
    } else {
        None
    }
}

/// The integer operations the generic walk needs; implemented for i32 and i64.
trait EdgeInt: Copy + PartialOrd + std::ops::Add<Output = Self> + std::ops::Mul<Output = Self> {
    const ZERO: Self;
    fn from_i64(v: i64) -> Self;
    /// The per-pixel edge tests of a 4×4 block ([`pixel_mask`]).
    #[inline]
    fn pixel_mask(w: &EdgeWalk<Self>) -> u16 {
        pixel_mask(w)
    }
}

impl EdgeInt for i32 {
    const ZERO: Self = 0;
    #[inline]
    fn from_i64(v: i64) -> Self {
        v as i32
    }
    /// [`pixel_mask`] four pixels at a time: a pixel is inside when none of its three edge
    /// values is negative, i.e. when the sign bit of their OR is clear. The values are the
    /// same sums as the scalar steps (no overflow: the i32 walk's range guarantee).
    #[inline]
    fn pixel_mask(w: &EdgeWalk<i32>) -> u16 {
        use wide::i32x4;
        let row = |k: usize| {
            let (e, d) = (w.e[k], w.dx[k]);
            i32x4::new([e, e + d, e + d + d, e + d + d + d])
        };
        let mut r = [row(0), row(1), row(2)];
        let dy = [0, 1, 2].map(|k| i32x4::splat(w.dy[k]));
        let mut m = 0u32;
        for j in 0..4 {
            let outside = (r[0] | r[1] | r[2]).to_bitmask();
            m |= (!outside & 0xF) << (4 * j);
            for k in 0..3 {
                r[k] += dy[k];
            }
        }
        m as u16
    }
}

impl EdgeInt for i64 {
    const ZERO: Self = 0;
    #[inline]
    fn from_i64(v: i64) -> Self {
        v
    }
}

/// Which integer width the walk uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeWidth {
    /// i32 when the triangle is small enough ([`TriangleSetup::small`]), else i64.
    Auto,
    /// Always i64 (the reference for the i32 path).
    ForceI64,
}

/// Per-edge values at one corner sample and the per-pixel steps, in the walk's integer type.
#[derive(Clone, Copy)]
struct EdgeWalk<T> {
    /// Biased edge value at the sample of pixel (0, 0) of the current block.
    e: [T; 3],
    /// Step per pixel in x and in y (a·256, b·256).
    dx: [T; 3],
    dy: [T; 3],
}

/// Visits the 4×4 pixel blocks of `rect` (aligned to multiples of 4 in absolute pixel
/// coordinates) that contain covered samples, calling `emit(bx, by, mask)` with bit
/// `4·(y − by) + (x − bx)` set for each covered pixel of the block inside `rect`.
///
/// `offset` is the sample position inside the pixel (sub-pixels from its top-left corner;
/// `(128, 128)` is the centre). The hierarchy first tests 16×16 blocks, then 4×4 blocks: a
/// block is rejected when some edge is negative on all of its samples and accepted whole when
/// all edges are non-negative on all of its samples; both are decided exactly at the block's
/// extreme samples (a linear function's extrema over a grid are at its corners), so the
/// result equals [`coverage_brute_force`] bit for bit.
pub fn for_each_block(
    tri: &TriangleSetup,
    rect: PixelRect,
    offset: [i64; 2],
    width: EdgeWidth,
    emit: &mut dyn FnMut(i32, i32, u16),
) {
    for_each_block_run(tri, rect, offset, width, &mut |bx, by, m, n| {
        for k in 0..n as i32 {
            emit(bx + 4 * k, by, m);
        }
    });
}

/// [`for_each_block`] with horizontally adjacent fully covered blocks merged into runs:
/// `emit(bx, by, mask, n)` stands for the `n` blocks `(bx + 4k, by)`, `k < n`, each with
/// `mask` (`n > 1` only for full masks), in the same order. The rasterizer's full-block
/// path then pays its per-call set-up once per run instead of once per block.
pub fn for_each_block_run(
    tri: &TriangleSetup,
    rect: PixelRect,
    offset: [i64; 2],
    width: EdgeWidth,
    emit: &mut dyn FnMut(i32, i32, u16, u32),
) {
    let rect = rect.intersect(&tri.bbox);
    if rect.is_empty() {
        return;
    }
    let mut runs = Runs {
        emit,
        bx: 0,
        by: 0,
        n: 0,
    };
    if tri.small && width == EdgeWidth::Auto && offset_in_pixel(offset) {
        if rect.x1 - rect.x0 < 16 && rect.y1 - rect.y0 < 16 {
            walk_small(tri, rect, offset, &mut runs);
        } else {
            walk::<i32>(tri, rect, offset, &mut runs);
        }
    } else {
        walk::<i64>(tri, rect, offset, &mut runs);
    }
    runs.flush();
}

/// The pending run of full blocks of [`for_each_block_run`] (`n = 0`: none).
struct Runs<'a> {
    emit: &'a mut dyn FnMut(i32, i32, u16, u32),
    bx: i32,
    by: i32,
    n: u32,
}

impl Runs<'_> {
    /// Adds block `(bx, by)` with mask `m`: a full block extends the pending run when
    /// adjacent to it, or starts one; a partial block is emitted at once, after the run.
    #[inline]
    fn push(&mut self, bx: i32, by: i32, m: u16) {
        if m == u16::MAX {
            if self.n > 0 && by == self.by && bx == self.bx + 4 * self.n as i32 {
                self.n += 1;
                return;
            }
            self.flush();
            (self.bx, self.by, self.n) = (bx, by, 1);
            return;
        }
        self.flush();
        (self.emit)(bx, by, m, 1);
    }

    /// Emits the pending run, if any.
    #[inline]
    fn flush(&mut self) {
        if self.n > 0 {
            (self.emit)(self.bx, self.by, u16::MAX, self.n);
            self.n = 0;
        }
    }
}

/// Whether a sample offset stays within its pixel (the i32 bound assumes it).
fn offset_in_pixel(o: [i64; 2]) -> bool {
    (0..=SUBPIXEL_ONE).contains(&o[0]) && (0..=SUBPIXEL_ONE).contains(&o[1])
}

/// The pixel mask of a 4×4 block restricted to `rect`: the block's columns in
/// `[rect.x0, rect.x1]` (one nibble, repeated on the four rows) and its rows in
/// `[rect.y0, rect.y1]` (whole nibbles).
#[inline]
fn rect_mask(rect: &PixelRect, bx: i32, by: i32) -> u16 {
    let span = |lo: i32, hi: i32| ((lo.clamp(0, 4) as u32), ((hi + 1).clamp(0, 4) as u32));
    let (c0, c1) = span(rect.x0 - bx, rect.x1 - bx);
    let (r0, r1) = span(rect.y0 - by, rect.y1 - by);
    if c0 >= c1 || r0 >= r1 {
        return 0;
    }
    let cols = ((1u32 << c1) - 1) & !((1u32 << c0) - 1);
    let rows = ((1u32 << (4 * r1)) - 1) & !((1u32 << (4 * r0)) - 1);
    ((cols * 0x1111) & rows) as u16
}

/// The generic hierarchical walk (see [`for_each_block`]).
fn walk<T: EdgeInt>(tri: &TriangleSetup, rect: PixelRect, offset: [i64; 2], runs: &mut Runs<'_>) {
    let bx0 = rect.x0 & !15;
    let by0 = rect.y0 & !15;
    // Edge values at the sample of pixel (bx0, by0), computed exactly in i64 relative to each
    // edge's own vertex, then narrowed (the caller guaranteed the range).
    let sx = i64::from(bx0) * SUBPIXEL_ONE + offset[0];
    let sy = i64::from(by0) * SUBPIXEL_ONE + offset[1];
    let ev = tri.edge_values(sx, sy);
    let mut base = EdgeWalk {
        e: [T::ZERO; 3],
        dx: [T::ZERO; 3],
        dy: [T::ZERO; 3],
    };
    for i in 0..3 {
        base.e[i] = T::from_i64(ev[i] - i64::from(tri.edges[i].bias));
        base.dx[i] = T::from_i64(i64::from(tri.edges[i].a) * SUBPIXEL_ONE);
        base.dy[i] = T::from_i64(i64::from(tri.edges[i].b) * SUBPIXEL_ONE);
    }
    let t = |k: i32| T::from_i64(i64::from(k));
    if rect.x1 - rect.x0 < 16 && rect.y1 - rect.y0 < 16 {
        // Small regions skip the 16×16 level: their 4×4 blocks are classified directly.
        let mut by = rect.y0 & !3;
        while by <= rect.y1 {
            let mut bx = rect.x0 & !3;
            while bx <= rect.x1 {
                let rm = rect_mask(&rect, bx, by);
                let mut w = base;
                for k in 0..3 {
                    w.e[k] = base.e[k] + base.dx[k] * t(bx - bx0) + base.dy[k] * t(by - by0);
                }
                let m = match classify(&w, 3) {
                    Class::Outside => 0,
                    Class::Inside => rm,
                    Class::Partial => T::pixel_mask(&w) & rm,
                };
                if m != 0 {
                    runs.push(bx, by, m);
                }
                bx += 4;
            }
            by += 4;
        }
        return;
    }
    let mut by16 = by0;
    while by16 <= rect.y1 {
        let mut bx16 = bx0;
        while bx16 <= rect.x1 {
            let mut w = base;
            for i in 0..3 {
                w.e[i] = base.e[i] + base.dx[i] * t(bx16 - bx0) + base.dy[i] * t(by16 - by0);
            }
            match classify(&w, 15) {
                Class::Outside => {}
                Class::Inside if rect.contains_block16(bx16, by16) => {
                    // Four full rows of four blocks: one run each, without the merge tests.
                    runs.flush();
                    for j in (0..16).step_by(4) {
                        (runs.emit)(bx16, by16 + j, u16::MAX, 4);
                    }
                }
                Class::Inside => {
                    for j in (0..16).step_by(4) {
                        for i in (0..16).step_by(4) {
                            let m = rect_mask(&rect, bx16 + i, by16 + j);
                            if m != 0 {
                                runs.push(bx16 + i, by16 + j, m);
                            }
                        }
                    }
                }
                Class::Partial => walk_4x4(&w, &rect, bx16, by16, runs),
            }
            bx16 += 16;
        }
        by16 += 16;
    }
}

/// The walk of a region smaller than 16×16 pixels in the i32 range (most triangles of a
/// dense mesh): its 4×4 blocks are classified directly, with the three edges in the lanes of
/// one vector (lane 3 is a zero that passes every test).
///
/// The generic walk keeps each edge in its own scalar; for the few blocks of a small
/// triangle the compiler then hoists some fifteen per-edge constants and induction variables
/// out of the block loop and spills them, which cost more than the blocks themselves
/// (callgrind: ~1430 instructions per call of [`for_each_block_run`] on the bench's ~10-pixel
/// triangles). Here a block step is one vector add, its classification two adds and two sign
/// masks, and its pixel mask twelve adds from per-triangle ramps and row steps. The values are the
/// same exact sums as the generic walk's (no overflow: the i32 range guarantee), so the masks
/// are equal bit for bit, which the tests check against the i64 walk and brute force.
fn walk_small(tri: &TriangleSetup, rect: PixelRect, offset: [i64; 2], runs: &mut Runs<'_>) {
    use wide::i32x4;
    let (bx0, by0) = (rect.x0 & !3, rect.y0 & !3);
    let [e0, e1, e2] = tri.edges;
    let [v0, v1, v2] = tri.v;
    let lanes = |f: fn(&Edge) -> i32| i32x4::new([f(&e0), f(&e1), f(&e2), 0]);
    let (a, b) = (lanes(|e| e.a), lanes(|e| e.b));
    // The biased edge values at the first block's first sample, `E = a·(x − p.x) + b·(y − p.y)`
    // with `p` the edge's first vertex, in i32: the walk's samples are less than 2^15
    // sub-pixels from every vertex and |a|, |b| < 2^15, so each product and the sum stay below
    // 2^31 (the bound of `SMALL_SPAN`; `offset_in_pixel` was checked by the caller).
    let sx = i32x4::splat((i64::from(bx0) * SUBPIXEL_ONE + offset[0]) as i32);
    let sy = i32x4::splat((i64::from(by0) * SUBPIXEL_ONE + offset[1]) as i32);
    let px = i32x4::new([v1[0], v2[0], v0[0], 0]);
    let py = i32x4::new([v1[1], v2[1], v0[1], 0]);
    let e = a * (sx - px) + b * (sy - py) - lanes(|e| e.bias);
    // Steps per pixel; a block's extreme samples are three steps from its first one.
    let (a, b) = (a << SUBPIXEL_BITS as i32, b << SUBPIXEL_BITS as i32);
    let zero = i32x4::splat(0);
    let (a3, b3) = (a + a + a, b + b + b);
    let hi = a3.max(zero) + b3.max(zero);
    let lo = a3.min(zero) + b3.min(zero);
    // Per edge, the offsets of a block row's four samples from its first, and the row step.
    let (aa, bb) = (a.to_array(), b.to_array());
    let ramp = [0, 1, 2].map(|k| {
        let s = aa[k];
        i32x4::new([0, s, s + s, s + s + s])
    });
    let down = [0, 1, 2].map(|k| i32x4::splat(bb[k]));
    // The rect's columns in the first and last block of a row (whole nibbles elsewhere).
    let first_cols = (0xFu32 << (rect.x0 & 3)) & 0xF;
    let last_cols = 0xFu32 >> (3 - (rect.x1 & 3));
    let (step_x, step_y) = (a << 2, b << 2);
    let mut row = e;
    let mut by = by0;
    while by <= rect.y1 {
        // The rect's rows in this block row, as whole nibbles.
        let r0 = (rect.y0 - by).max(0) as u32;
        let r1 = (rect.y1 - by + 1).min(4) as u32;
        let rows = ((1u32 << (4 * r1)) - 1) & !((1u32 << (4 * r0)) - 1);
        let mut w = row;
        let mut bx = bx0;
        while bx <= rect.x1 {
            // Unless some edge is negative on all samples of the block.
            if (w + hi).to_bitmask() & 7 == 0 {
                let mut cols = 0xF;
                if bx == bx0 {
                    cols &= first_cols;
                }
                if bx + 3 > rect.x1 {
                    cols &= last_cols;
                }
                let rm = (cols * 0x1111) & rows;
                let m = if (w + lo).to_bitmask() & 7 == 0 {
                    rm
                } else {
                    let we = w.to_array();
                    let mut r = [0, 1, 2].map(|k| i32x4::splat(we[k]) + ramp[k]);
                    let mut m = 0u32;
                    for j in 0..4 {
                        let out = r[0] | r[1] | r[2];
                        m |= (!out.to_bitmask() & 0xF) << (4 * j);
                        for k in 0..3 {
                            r[k] += down[k];
                        }
                    }
                    m & rm
                };
                if m != 0 {
                    runs.push(bx, by, m as u16);
                }
            }
            w += step_x;
            bx += 4;
        }
        row += step_y;
        by += 4;
    }
}

/// Classification of a block against the three edges.
enum Class {
    Outside,
    Inside,
    Partial,
}

/// Classifies the `(n+1)×(n+1)` sample grid whose first sample has values `w.e`.
#[inline]
fn classify<T: EdgeInt>(w: &EdgeWalk<T>, n: i32) -> Class {
    let nn = T::from_i64(i64::from(n));
    let mut all_in = true;
    for i in 0..3 {
        let sx = w.dx[i] * nn;
        let sy = w.dy[i] * nn;
        let z = T::ZERO;
        let hi = w.e[i] + if sx > z { sx } else { z } + if sy > z { sy } else { z };
        if hi < z {
            return Class::Outside;
        }
        let lo = w.e[i] + if sx < z { sx } else { z } + if sy < z { sy } else { z };
        if lo < z {
            all_in = false;
        }
    }
    if all_in {
        Class::Inside
    } else {
        Class::Partial
    }
}

/// The 4×4 level of the walk inside one 16×16 block.
fn walk_4x4<T: EdgeInt>(
    w16: &EdgeWalk<T>,
    rect: &PixelRect,
    bx16: i32,
    by16: i32,
    runs: &mut Runs<'_>,
) {
    let t = |k: i32| T::from_i64(i64::from(k));
    for j in (0..16).step_by(4) {
        let by = by16 + j;
        if by + 3 < rect.y0 || by > rect.y1 {
            continue;
        }
        for i in (0..16).step_by(4) {
            let bx = bx16 + i;
            if bx + 3 < rect.x0 || bx > rect.x1 {
                continue;
            }
            let rm = rect_mask(rect, bx, by);
            if rm == 0 {
                continue;
            }
            let mut w = *w16;
            for k in 0..3 {
                w.e[k] = w16.e[k] + w16.dx[k] * t(i) + w16.dy[k] * t(j);
            }
            let m = match classify(&w, 3) {
                Class::Outside => 0,
                Class::Inside => rm,
                Class::Partial => T::pixel_mask(&w) & rm,
            };
            if m != 0 {
                runs.push(bx, by, m);
            }
        }
    }
}

/// Per-pixel edge tests in a 4×4 block, stepping the edge values incrementally.
#[inline]
fn pixel_mask<T: EdgeInt>(w: &EdgeWalk<T>) -> u16 {
    let mut m = 0u16;
    let mut row = w.e;
    for j in 0..4 {
        let mut e = row;
        for i in 0..4 {
            if e[0] >= T::ZERO && e[1] >= T::ZERO && e[2] >= T::ZERO {
                m |= 1 << (4 * j + i);
            }
            for k in 0..3 {
                e[k] = e[k] + w.dx[k];
            }
        }
        for k in 0..3 {
            row[k] = row[k] + w.dy[k];
        }
    }
    m
}

/// The reference coverage: every pixel of `rect` tested directly in i64 at `offset`;
/// returns a row-major mask of `rect`'s pixels.
pub fn coverage_brute_force(tri: &TriangleSetup, rect: PixelRect, offset: [i64; 2]) -> Vec<bool> {
    if rect.is_empty() {
        return Vec::new();
    }
    let mut out = Vec::with_capacity(((rect.x1 - rect.x0 + 1) * (rect.y1 - rect.y0 + 1)) as usize);
    for y in rect.y0..=rect.y1 {
        for x in rect.x0..=rect.x1 {
            out.push(tri.covers(
                i64::from(x) * SUBPIXEL_ONE + offset[0],
                i64::from(y) * SUBPIXEL_ONE + offset[1],
            ));
        }
    }
    out
}

/// The coverage of `rect` through the hierarchical walk, in the layout of
/// [`coverage_brute_force`].
pub fn coverage_hierarchical(
    tri: &TriangleSetup,
    rect: PixelRect,
    offset: [i64; 2],
    width: EdgeWidth,
) -> Vec<bool> {
    if rect.is_empty() {
        return Vec::new();
    }
    let w = (rect.x1 - rect.x0 + 1) as usize;
    let h = (rect.y1 - rect.y0 + 1) as usize;
    let mut out = vec![false; w * h];
    for_each_block(tri, rect, offset, width, &mut |bx, by, m| {
        for k in 0..16 {
            if m & (1 << k) != 0 {
                let x = (bx + (k & 3)) - rect.x0;
                let y = (by + (k >> 2)) - rect.y0;
                out[y as usize * w + x as usize] = true;
            }
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::splitmix64;

    /// A deterministic generator of uniform integers and floats.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = splitmix64(self.0);
            self.0
        }
        fn int(&mut self, lo: i64, hi: i64) -> i64 {
            lo + (self.next() % (hi - lo + 1) as u64) as i64
        }
    }

    fn rect_of(t: &TriangleSetup) -> PixelRect {
        // The box grown by 3 pixels, to also check that nothing is emitted outside it.
        PixelRect {
            x0: t.bbox.x0 - 3,
            y0: t.bbox.y0 - 3,
            x1: t.bbox.x1 + 3,
            y1: t.bbox.y1 + 3,
        }
    }

    #[test]
    fn hierarchical_equals_brute_force_and_i32_equals_i64() {
        let mut r = Rng(7);
        let mut small_seen = 0;
        for it in 0..1080 {
            // 20 triangles for each of the 54 (size, offset, grid) combinations. Sizes from sub-pixel slivers to ~1000 px, at offsets 0, 3000 and 2^14 pixels,
            // with vertices on 1/2, 1/4 and 1/256 pixel grids.
            let size = [4i64, 64, 600, 6000, 30000, 250_000][it % 6];
            let off = [0i64, 3000 * 256, (1 << 14) * 256][(it / 6) % 3];
            let grid = [128i64, 64, 1][(it / 18) % 3];
            let v = [0, 1, 2].map(|_| {
                [
                    off + r.int(-size, size) / grid * grid,
                    off + r.int(-size, size) / grid * grid,
                ]
            });
            for fill in [FillConvention::TopLeftYDown, FillConvention::GlBottomUp] {
                let Some(t) = TriangleSetup::new(v, fill) else {
                    continue;
                };
                let rect = rect_of(&t);
                if (rect.x1 - rect.x0) * (rect.y1 - rect.y0) > 1 << 18 {
                    continue;
                }
                let brute = coverage_brute_force(&t, rect, [SUBPIXEL_HALF; 2]);
                let auto = coverage_hierarchical(&t, rect, [SUBPIXEL_HALF; 2], EdgeWidth::Auto);
                let wide = coverage_hierarchical(&t, rect, [SUBPIXEL_HALF; 2], EdgeWidth::ForceI64);
                assert_eq!(
                    brute, auto,
                    "hierarchical (auto width) vs brute force, {v:?}"
                );
                assert_eq!(auto, wide, "i32 vs i64 path, {v:?}");
                small_seen += usize::from(t.small);
                // A random window of the box, as a tile boundary cuts a triangle: the walk
                // must clip its blocks to the window's columns and rows exactly.
                let (w, h) = (rect.x1 - rect.x0, rect.y1 - rect.y0);
                let x0 = rect.x0 + r.int(0, i64::from(w)) as i32;
                let y0 = rect.y0 + r.int(0, i64::from(h)) as i32;
                let cut = PixelRect {
                    x0,
                    y0,
                    x1: x0 + r.int(0, i64::from(rect.x1 - x0)) as i32,
                    y1: y0 + r.int(0, i64::from(rect.y1 - y0)) as i32,
                };
                let brute = coverage_brute_force(&t, cut, [SUBPIXEL_HALF; 2]);
                for width in [EdgeWidth::Auto, EdgeWidth::ForceI64] {
                    let walked = coverage_hierarchical(&t, cut, [SUBPIXEL_HALF; 2], width);
                    assert_eq!(brute, walked, "{width:?} walk of {cut:?}, {v:?}");
                }
            }
        }
        // The i32 path must actually have been exercised.
        assert!(small_seen > 400, "{small_seen}");
    }

    #[test]
    fn runs_are_of_adjacent_full_blocks_in_visit_order() {
        // A large triangle: its runs expand to exactly the blocks `for_each_block` visits
        // (it is built on them, so this checks the run contract itself: only full masks
        // are merged, and merging happened).
        let v = [[100, 200], [900 * 256, 300], [5000, 700 * 256]];
        let t = TriangleSetup::new(v, FillConvention::TopLeftYDown).unwrap();
        let rect = rect_of(&t);
        let (mut runs, mut merged) = (Vec::new(), 0);
        for_each_block_run(
            &t,
            rect,
            [SUBPIXEL_HALF; 2],
            EdgeWidth::Auto,
            &mut |bx, by, m, n| {
                assert!(n == 1 || m == u16::MAX, "a run of partial blocks");
                merged += usize::from(n > 1);
                runs.extend((0..n as i32).map(|k| (bx + 4 * k, by, m)));
            },
        );
        let mut single = Vec::new();
        for_each_block(
            &t,
            rect,
            [SUBPIXEL_HALF; 2],
            EdgeWidth::Auto,
            &mut |bx, by, m| {
                single.push((bx, by, m));
            },
        );
        assert_eq!(runs, single);
        assert!(merged > 100, "{merged}");
    }

    /// Counts, per pixel of `rect`, how many of `tris` cover its centre.
    fn count(tris: &[[[i64; 2]; 3]], rect: PixelRect, fill: FillConvention) -> Vec<u32> {
        let w = (rect.x1 - rect.x0 + 1) as usize;
        let mut c = vec![0u32; w * (rect.y1 - rect.y0 + 1) as usize];
        for v in tris {
            let Some(t) = TriangleSetup::new(*v, fill) else {
                continue;
            };
            for_each_block(
                &t,
                rect,
                [SUBPIXEL_HALF; 2],
                EdgeWidth::Auto,
                &mut |bx, by, m| {
                    for k in 0..16 {
                        if m & (1 << k) != 0 {
                            let x = (bx + (k & 3) - rect.x0) as usize;
                            let y = (by + (k >> 2) - rect.y0) as usize;
                            c[y * w + x] += 1;
                        }
                    }
                },
            );
        }
        c
    }

    #[test]
    fn fill_rule_fans_cover_exactly_once() {
        let mut r = Rng(11);
        for fill in [FillConvention::TopLeftYDown, FillConvention::GlBottomUp] {
            for &grid in &[128i64, 64, 1] {
                for &off in &[0i64, 3000, 1 << 14] {
                    // A fan around a centre on the grid, rim vertices on a circle of radius
                    // 20 px snapped to the grid; the fan covers a convex polygon.
                    let c = [
                        off * 256 + r.int(0, 255) / grid * grid,
                        off * 256 + r.int(0, 255) / grid * grid,
                    ];
                    let k = 7 + (r.next() % 9) as usize;
                    let rim: Vec<[i64; 2]> = (0..k)
                        .map(|i| {
                            let a = (i as f64 + 0.3 * (r.next() % 100) as f64 / 100.0)
                                * std::f64::consts::TAU
                                / k as f64;
                            let s = |x: f64| ((x * 256.0 * 20.0) as i64) / grid * grid;
                            [c[0] + s(a.cos()), c[1] + s(a.sin())]
                        })
                        .collect();
                    let tris: Vec<_> = (0..k).map(|i| [c, rim[i], rim[(i + 1) % k]]).collect();
                    let p0 = (off - 24) as i32;
                    let rect = PixelRect {
                        x0: p0,
                        y0: p0,
                        x1: p0 + 50,
                        y1: p0 + 50,
                    };
                    let cnt = count(&tris, rect, fill);
                    for (i, n) in cnt.iter().enumerate() {
                        let x = rect.x0 + (i % 51) as i32;
                        let y = rect.y0 + (i / 51) as i32;
                        let (sx, sy) = (i64::from(x) * 256 + 128, i64::from(y) * 256 + 128);
                        // Strictly inside the rim polygon ⇔ strictly left of every rim edge
                        // (the rim turns counter-clockwise in these coordinates).
                        let inside = (0..k).all(|i| {
                            let (a, b) = (rim[i], rim[(i + 1) % k]);
                            (b[0] - a[0]) * (sy - a[1]) - (b[1] - a[1]) * (sx - a[0]) > 0
                        });
                        assert!(*n <= 1, "pixel ({x},{y}) covered {n} times");
                        if inside {
                            assert_eq!(*n, 1, "pixel ({x},{y}) inside the fan not covered");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn fill_rule_meshes_cover_exactly_once() {
        // A 12×12 grid of jittered quads, each split in two along a random diagonal, covering
        // the grid's rectangle: interior pixel centres are covered exactly once. Interior
        // vertices move by at most 300 sub-pixels in x and y, less than half the distance
        // (1280/√2 ≈ 905) from a corner to its cell's far diagonal, so every quad stays convex
        // and the triangles tile the rectangle without folding.
        let mut r = Rng(5);
        for &grid in &[128i64, 64, 1] {
            for &off in &[0i64, 3000, 1 << 14] {
                let n = 12usize;
                let cell = 5 * 256;
                let mut pts = vec![[0i64; 2]; (n + 1) * (n + 1)];
                for j in 0..=n {
                    for i in 0..=n {
                        let interior = i > 0 && i < n && j > 0 && j < n;
                        let jit = |r: &mut Rng| {
                            if interior {
                                r.int(-300, 300) / grid * grid
                            } else {
                                0
                            }
                        };
                        pts[j * (n + 1) + i] = [
                            off * 256 + (i as i64) * cell + jit(&mut r),
                            off * 256 + (j as i64) * cell + jit(&mut r),
                        ];
                    }
                }
                let mut tris = Vec::new();
                for j in 0..n {
                    for i in 0..n {
                        let a = pts[j * (n + 1) + i];
                        let b = pts[j * (n + 1) + i + 1];
                        let c = pts[(j + 1) * (n + 1) + i + 1];
                        let d = pts[(j + 1) * (n + 1) + i];
                        if r.next() % 2 == 0 {
                            tris.push([a, b, c]);
                            tris.push([a, c, d]);
                        } else {
                            tris.push([a, b, d]);
                            tris.push([b, c, d]);
                        }
                    }
                }
                let p0 = off as i32 - 2;
                let rect = PixelRect {
                    x0: p0,
                    y0: p0,
                    x1: p0 + 64,
                    y1: p0 + 64,
                };
                let cnt = count(&tris, rect, FillConvention::TopLeftYDown);
                let w = 65;
                for (k, c) in cnt.iter().enumerate() {
                    let (x, y) = (rect.x0 + (k % w) as i32, rect.y0 + (k / w) as i32);
                    let (sx, sy) = (
                        i64::from(x) * 256 + 128 - off * 256,
                        i64::from(y) * 256 + 128 - off * 256,
                    );
                    let inside = sx > 0 && sy > 0 && sx < n as i64 * cell && sy < n as i64 * cell;
                    assert!(*c <= 1, "({x},{y}) covered {c} times");
                    if inside {
                        assert_eq!(*c, 1, "({x},{y}) not covered");
                    }
                }
            }
        }
    }

    #[test]
    fn top_left_rule_on_axis_aligned_square() {
        // A 2×2-pixel square with edges through pixel centres: the top-left rule keeps the
        // top row and left column of centres on its boundary, drops the bottom and right.
        let (a, b) = (128i64, 128 + 512);
        let tris = [[[a, a], [b, a], [b, b]], [[a, a], [b, b], [a, b]]];
        let rect = PixelRect {
            x0: 0,
            y0: 0,
            x1: 3,
            y1: 3,
        };
        let cnt = count(&tris, rect, FillConvention::TopLeftYDown);
        let want: Vec<u32> = (0..16).map(|k| u32::from(k % 4 < 2 && k / 4 < 2)).collect();
        assert_eq!(cnt, want);
        // GL bottom-up (Mesa's rule): the same rows, since the rule is applied in row order;
        // in y-up window coordinates these are the bottom and left edges.
        let cnt = count(&tris, rect, FillConvention::GlBottomUp);
        assert_eq!(cnt, want);
    }

    #[test]
    fn setup_rejects_degenerate_and_out_of_range() {
        assert!(
            TriangleSetup::new(
                [[0, 0], [256, 256], [512, 512]],
                FillConvention::TopLeftYDown
            )
            .is_none()
        );
        assert!(
            TriangleSetup::new([[0, 0], [0, 0], [0, 0]], FillConvention::TopLeftYDown).is_none()
        );
        let big = MAX_FIXED_COORD + 1;
        assert!(
            TriangleSetup::new([[0, 0], [big, 0], [0, 256]], FillConvention::TopLeftYDown)
                .is_none()
        );
        assert_eq!(snap(f32::NAN), None);
        assert_eq!(snap(f32::INFINITY), None);
        assert_eq!(snap(1.5), Some(384));
    }
}
