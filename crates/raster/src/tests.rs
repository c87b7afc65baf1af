//! End-to-end tests of the pipeline (NUMERICS.md "Rasterization", "Interpolation and depth"):
//! exactly-once coverage through projection and clipping, determinism across thread counts,
//! perspective-correct interpolation against f64 ray casting, depth resolution and z-fighting,
//! anti-aliasing convergence, and bad input.

use glam::{DVec3, DVec4, Vec3, Vec4};
use infographe_math::camera::{
    DepthMapping, DepthStorage, depth_resolution, perspective_gl, perspective_gl_f64,
    perspective_reversed_z, view_distance, window_depth,
};

use crate::sample::splitmix64;
use crate::*;

/// A test vertex: clip position and four attributes.
#[derive(Debug, Clone, Copy)]
struct V {
    p: Vec4,
    a: [f32; 4],
}

fn v(p: Vec4, a: [f32; 4]) -> V {
    V { p, a }
}

/// Deterministic uniform numbers in [0, 1).
struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f32 {
        self.0 = splitmix64(self.0);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A vertex shader passing the position through and declaring `kinds` from `a`.
fn pass_vs(kinds: &[Interpolation]) -> VertexFn<V, impl Fn(&V, &mut [f32]) -> Vec4 + Sync> {
    VertexFn::new(kinds, |x: &V, out: &mut [f32]| {
        out.copy_from_slice(&x.a[..out.len()]);
        x.p
    })
}

/// Renders with additive blending of (1, 0, 0, 0) per fragment: red = coverage count.
fn coverage_count(t: &mut RenderTarget, st: &PipelineState, verts: &[V], idx: &[u32]) -> Vec<f32> {
    let st = PipelineState {
        blend: Some(BlendState::additive()),
        depth: None,
        ..*st
    };
    let fs = FragmentFn::new(|_| Some(Vec4::new(1.0, 0.0, 0.0, 0.0)));
    t.clear_color(Vec4::ZERO);
    draw(t, &st, &pass_vs(&[]), &fs, verts, idx).unwrap();
    t.resolve().iter().map(|c| c.x).collect()
}

#[test]
fn fill_rule_projected_rotated_quads_exactly_once() {
    // VK-GL-CTS style: a grid of quads split in two, rotated, each vertex given a random
    // w ∈ [0.1, 4] (clip = ndc·w, so the projected position is unchanged).
    let (w, h) = (96u32, 80u32);
    let mut t = RenderTarget::new(w, h, DepthFormat::F32).unwrap();
    let mut r = Rng(3);
    for rot in [0.0f32, 0.1, 0.7, 1.3] {
        let n = 7;
        let (s, c) = rot.sin_cos();
        let mut verts = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let x = -0.8 + 1.6 * i as f32 / n as f32;
                let y = -0.8 + 1.6 * j as f32 / n as f32;
                let (x, y) = (c * x - s * y, s * x + c * y);
                let wv = 0.1 + 3.9 * r.f();
                verts.push(v(Vec4::new(x * wv, y * wv, 0.0, wv), [0.0; 4]));
            }
        }
        let mut idx = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let a = j * (n + 1) + i;
                idx.extend_from_slice(&[a, a + 1, a + n + 2, a, a + n + 2, a + n + 1]);
            }
        }
        for fill in [FillConvention::TopLeftYDown, FillConvention::GlBottomUp] {
            let st = PipelineState {
                fill,
                ..PipelineState::default()
            };
            let cnt = coverage_count(&mut t, &st, &verts, &idx);
            let mut covered = 0;
            for (k, c) in cnt.iter().enumerate() {
                assert!(
                    *c == 0.0 || *c == 1.0,
                    "rot {rot}: pixel {k} covered {c} times"
                );
                covered += usize::from(*c == 1.0);
            }
            // The rotated square covers (1.6·48)·(1.6·40) ≈ 4915 pixels; its boundary pixels
            // (≈ 4·70) may go either way.
            assert!((covered as f64 - 4915.0).abs() < 300.0, "{covered}");
        }
    }
}

#[test]
fn fill_rule_clipped_full_screen_quad_exactly_once() {
    // A quad on the plane z_eye = −1 + 0.9·x_eye (tilted in x): it covers the whole screen of
    // a 90° camera and crosses the near plane (z_eye > 0 at x_eye > 1.1), so both triangles
    // are clipped against near, and against the guard band or the frustum sides.
    let proj = perspective_gl(90.0, 1.0, 0.1, 100.0).unwrap();
    let corner = |x: f32, y: f32| v(proj * Vec4::new(x, y, -1.0 + 0.9 * x, 1.0), [0.0; 4]);
    let verts = [
        corner(-100.0, -100.0),
        corner(100.0, -100.0),
        corner(100.0, 100.0),
        corner(-100.0, 100.0),
    ];
    let idx = [0, 1, 2, 0, 2, 3];
    let mut t = RenderTarget::new(70, 50, DepthFormat::F32).unwrap();
    for guard_band in [true, false] {
        for fill in [FillConvention::TopLeftYDown, FillConvention::GlBottomUp] {
            let st = PipelineState {
                fill,
                guard_band,
                ..PipelineState::default()
            };
            let cnt = coverage_count(&mut t, &st, &verts, &idx);
            assert!(cnt.iter().all(|c| *c == 1.0), "guard {guard_band} {fill:?}");
        }
    }
    let st = PipelineState {
        depth: None,
        ..PipelineState::default()
    };
    let fs = FragmentFn::new(|_| Some(Vec4::ONE));
    let stats = draw(&mut t, &st, &pass_vs(&[]), &fs, &verts, &idx).unwrap();
    assert_eq!(stats.clipped, 2);
    assert!(stats.rasterized > 2);
}

#[test]
fn fill_rule_mesh_across_near_plane_exactly_once() {
    // A random-ish mesh of a tilted floor running behind the eye: shared edges cross the near
    // plane, and the clipper must produce identical vertices for both neighbours.
    let proj = perspective_gl(70.0, 1.0, 0.5, 50.0).unwrap();
    let mut r = Rng(9);
    let n = 10u32;
    let mut verts = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let interior = i > 0 && i < n && j > 0 && j < n;
            let jit = |r: &mut Rng| if interior { 0.6 * (r.f() - 0.5) } else { 0.0 };
            let x = -10.0 + 2.0 * i as f32 + jit(&mut r);
            let z = 5.0 - 2.0 * j as f32 + jit(&mut r);
            verts.push(v(proj * Vec4::new(x, -1.0 - 0.05 * x, z, 1.0), [0.0; 4]));
        }
    }
    let mut idx = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            idx.extend_from_slice(&[a, a + 1, a + n + 2, a, a + n + 2, a + n + 1]);
        }
    }
    let mut t = RenderTarget::new(64, 64, DepthFormat::F32).unwrap();
    let cnt = coverage_count(&mut t, &PipelineState::default(), &verts, &idx);
    assert!(cnt.iter().all(|c| *c == 0.0 || *c == 1.0));
    // The floor fills the lower part of the picture: the bottom row is fully covered.
    assert!(cnt[63 * 64..].iter().all(|c| *c == 1.0));
}

/// A busy scene: overlapping random triangles with depth, colour varyings and "over".
/// The resolved colours and the depth image of `t`, as bits (for bit-identity checks).
fn target_bits(t: &RenderTarget) -> Vec<u32> {
    let mut bits: Vec<u32> = t
        .resolve()
        .iter()
        .flat_map(|c| c.to_array().map(f32::to_bits))
        .collect();
    bits.extend(t.depth_image().iter().map(|d| d.to_bits()));
    bits
}

/// The busy scene's state: "over" blending with a LEQUAL depth test that writes.
fn busy_state() -> PipelineState {
    PipelineState {
        blend: Some(BlendState::over()),
        depth: Some(DepthState {
            func: CompareFunc::LessEqual,
            write: true,
        }),
        ..PipelineState::default()
    }
}

fn busy_scene() -> (Vec<V>, Vec<u32>) {
    let mut r = Rng(21);
    let mut verts = Vec::new();
    for _ in 0..3000 {
        let c = Vec3::new(2.4 * r.f() - 1.2, 2.4 * r.f() - 1.2, 2.0 * r.f() - 1.0);
        for _ in 0..3 {
            let w = 0.5 + r.f();
            let p = c + 0.3 * Vec3::new(r.f() - 0.5, r.f() - 0.5, r.f() - 0.5);
            verts.push(v(
                (p * w).extend(w),
                [r.f(), r.f(), r.f(), 0.3 + 0.7 * r.f()],
            ));
        }
    }
    let idx = (0..verts.len() as u32).collect();
    (verts, idx)
}

fn render_busy(threads: usize, pattern: SamplePattern) -> (Vec<u32>, DrawStats) {
    render_busy_with(threads, pattern, false)
}

fn render_busy_with(threads: usize, pattern: SamplePattern, derivs: bool) -> (Vec<u32>, DrawStats) {
    let (verts, idx) = busy_scene();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut t = RenderTarget::with_samples(150, 130, DepthFormat::Unorm24, pattern).unwrap();
        let st = busy_state();
        let vs = pass_vs(&[Interpolation::Perspective; 4]);
        let shade = |f: &FragmentInput<'_>| {
            Some(Vec4::from_slice(f.varyings) + Vec4::new(f.ddx[0], f.ddy[1], f.ddx[2], 0.0))
        };
        let stats = if derivs {
            draw(
                &mut t,
                &st,
                &vs,
                &FragmentFn::with_derivatives(shade),
                &verts,
                &idx,
            )
            .unwrap()
        } else {
            draw(&mut t, &st, &vs, &FragmentFn::new(shade), &verts, &idx).unwrap()
        };
        let bits = target_bits(&t);
        (bits, stats)
    })
}

/// A derivative-using shader that overrides [`FragmentShader::shade_quad`] (with the same
/// formula, computed per quad) and counts the quads it was handed.
struct QuadShader {
    quads: std::sync::atomic::AtomicUsize,
}

impl QuadShader {
    fn colour(f: &FragmentInput<'_>) -> Vec4 {
        Vec4::from_slice(f.varyings) + Vec4::new(f.ddx[0], f.ddy[1], f.ddx[2], 0.0)
    }
}

impl FragmentShader for QuadShader {
    fn uses_derivatives(&self) -> bool {
        true
    }
    fn shade(&self, f: &FragmentInput<'_>) -> Option<FragmentOutput> {
        Some(FragmentOutput {
            color: Self::colour(f),
            depth: None,
        })
    }
    fn shade_quad(&self, f: &[FragmentInput<'_>; 4]) -> [Option<FragmentOutput>; 4] {
        self.quads
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        // The quad shares its derivatives: read them once.
        let d = Vec4::new(f[0].ddx[0], f[0].ddy[1], f[0].ddx[2], 0.0);
        f.each_ref().map(|f| {
            Some(FragmentOutput {
                color: Vec4::from_slice(f.varyings) + d,
                depth: None,
            })
        })
    }
}

#[test]
fn quad_shading_is_used_and_equals_per_fragment_shading() {
    let (verts, idx) = busy_scene();
    let vs = pass_vs(&[Interpolation::Perspective; 4]);
    let st = busy_state();
    let render = |fs: &dyn Fn(&mut RenderTarget) -> DrawStats| {
        let mut t = RenderTarget::new(150, 130, DepthFormat::Unorm24).unwrap();
        let stats = fs(&mut t);
        let bits = target_bits(&t);
        (bits, stats)
    };
    let quad = QuadShader { quads: 0.into() };
    let per_fragment = FragmentFn::with_derivatives(|f| Some(QuadShader::colour(f)));
    let (a, sa) = render(&|t| draw(t, &st, &vs, &quad, &verts, &idx).unwrap());
    let (b, sb) = render(&|t| draw(t, &st, &vs, &per_fragment, &verts, &idx).unwrap());
    assert!(a == b, "quad shading changed the image");
    assert_eq!(sa, sb);
    // 9000 small triangles over 150×130 px: many fully covered 4×4 blocks take the quad path.
    let quads = quad.quads.load(std::sync::atomic::Ordering::Relaxed);
    assert!(quads > 100, "{quads} quads shaded per quad");
}

#[test]
fn single_sample_fast_path_equals_general_path() {
    // `Grid(1)` has the same single centre sample but runs the general per-sample path; the
    // single-sample path has a scalar and a full-4×4-block variant, both exercised here.
    for derivs in [false, true] {
        let (a, sa) = render_busy_with(2, SamplePattern::Single, derivs);
        let (b, sb) = render_busy_with(2, SamplePattern::Grid(1), derivs);
        assert_eq!(sa, sb);
        assert!(a == b, "derivatives {derivs}");
    }
    // No varyings (the full-block variant without varying storage), depth test and blending:
    // big overlapping triangles with full 4×4 blocks.
    let mut r = Rng(31);
    let verts: Vec<V> = (0..60)
        .map(|_| {
            v(
                Vec4::new(3.0 * r.f() - 1.5, 3.0 * r.f() - 1.5, 2.0 * r.f() - 1.0, 1.0),
                [0.0; 4],
            )
        })
        .collect();
    let idx: Vec<u32> = (0..60).collect();
    let render = |pattern| {
        let mut t = RenderTarget::with_samples(100, 70, DepthFormat::Unorm16, pattern).unwrap();
        let st = PipelineState {
            blend: Some(BlendState::over()),
            ..PipelineState::default()
        };
        let fs = FragmentFn::new(|f| {
            Some(Vec4::new(
                f.depth,
                f.barycentric.x,
                f.position.x / 100.0,
                0.5,
            ))
        });
        draw(&mut t, &st, &pass_vs(&[]), &fs, &verts, &idx).unwrap();
        target_bits(&t)
    };
    assert!(render(SamplePattern::Single) == render(SamplePattern::Grid(1)));
}

#[test]
fn full_block_equals_general_path_each_format_and_blend() {
    // The full-block path (packed 8-bit encode/decode, over formula) against the general path (`Grid(1)`), for every colour format and a spread of
    // blend states: unblended, over (its own formula), additive, and general states with
    // subtract, min/max, constant and saturate factors. Colours leave [0, 1] and some are
    // opaque (the opaque skip), some fragments discard; big triangles give full blocks.
    let mut r = Rng(41);
    let verts: Vec<V> = (0..90)
        .map(|_| {
            v(
                Vec4::new(3.0 * r.f() - 1.5, 3.0 * r.f() - 1.5, 2.0 * r.f() - 1.0, 1.0),
                [1.4 * r.f() - 0.2, r.f(), 1.2 * r.f(), r.f()],
            )
        })
        .collect();
    let idx: Vec<u32> = (0..90).collect();
    let general = |color_equation, alpha_equation, src_color, dst_color, src_alpha, dst_alpha| {
        Some(BlendState {
            color_equation,
            alpha_equation,
            src_color,
            dst_color,
            src_alpha,
            dst_alpha,
            constant: Vec4::new(0.25, 0.5, 0.75, 0.4),
        })
    };
    use BlendEquation as E;
    use BlendFactor as F;
    let blends = [
        None,
        Some(BlendState::over()),
        Some(BlendState::additive()),
        general(
            E::ReverseSubtract,
            E::Max,
            F::DstColor,
            F::OneMinusConstantColor,
            F::One,
            F::One,
        ),
        general(
            E::Subtract,
            E::Min,
            F::SrcAlphaSaturate,
            F::OneMinusDstAlpha,
            F::SrcColor,
            F::Zero,
        ),
        general(
            E::Min,
            E::Add,
            F::One,
            F::One,
            F::ConstantAlpha,
            F::OneMinusSrcAlpha,
        ),
    ];
    for format in [
        ColorFormat::Rgba32F,
        ColorFormat::Rgba8Unorm,
        ColorFormat::Rgba8Srgb,
    ] {
        for blend in blends {
            let render = |pattern| {
                let mut t =
                    RenderTarget::with_format(100, 70, DepthFormat::Unorm24, pattern, format)
                        .unwrap();
                t.clear_color(Vec4::new(0.3, 0.6, 0.1, 0.5));
                let st = PipelineState {
                    blend,
                    depth: Some(DepthState {
                        func: CompareFunc::LessEqual,
                        write: true,
                    }),
                    ..PipelineState::default()
                };
                let fs = FragmentFn::new(|f| {
                    let a = f.varyings[3];
                    if a < 0.05 {
                        return None;
                    }
                    let a = if a > 0.7 { 1.0 } else { a };
                    Some(Vec4::new(f.varyings[0], f.varyings[1], f.varyings[2], a))
                });
                let vs = pass_vs(&[Interpolation::Flat; 4]);
                let stats = draw(&mut t, &st, &vs, &fs, &verts, &idx).unwrap();
                let mut bits = target_bits(&t);
                bits.extend(t.resolve_rgba8().iter().map(|b| u32::from_le_bytes(*b)));
                (bits, stats)
            };
            let (a, sa) = render(SamplePattern::Single);
            let (b, sb) = render(SamplePattern::Grid(1));
            assert_eq!(sa, sb);
            assert!(a == b, "{format:?} {blend:?}");
            // Measured 11 559 fragments on the 7000 pixels: the big triangles overlap, and
            // most of their 4×4 blocks are fully covered (the fast path).
            assert!(sa.fragments > 10_000);
        }
    }
}

#[test]
fn rgba8_targets_store_exact_quantisation() {
    // One unblended full-screen draw of a per-pixel colour: every stored byte equals the
    // format's quantisation of the shaded value (the references are the f64 definitions), and
    // the linear read-back decodes those bytes.
    let colour = |x: u32, y: u32| {
        Vec4::new(
            x as f32 / 37.0 - 0.1,
            y as f32 / 23.0,
            (x * y) as f32 / 400.0,
            0.5 + x as f32 / 80.0,
        )
    };
    let quad = [
        Vec4::new(-1.0, -1.0, 0.0, 1.0),
        Vec4::new(1.0, -1.0, 0.0, 1.0),
        Vec4::new(1.0, 1.0, 0.0, 1.0),
        Vec4::new(-1.0, 1.0, 0.0, 1.0),
    ];
    let unorm = |c: f32| (f64::from(c.clamp(0.0, 1.0)) * 255.0).round_ties_even() as u8;
    for format in [ColorFormat::Rgba8Unorm, ColorFormat::Rgba8Srgb] {
        let mut t =
            RenderTarget::with_format(40, 24, DepthFormat::F32, SamplePattern::Single, format)
                .unwrap();
        let vs = VertexFn::new(&[], |p: &Vec4, _: &mut [f32]| *p);
        let fs = FragmentFn::new(|f| Some(colour(f.x, f.y)));
        draw(
            &mut t,
            &PipelineState::default(),
            &vs,
            &fs,
            &quad,
            &[0, 1, 2, 0, 2, 3],
        )
        .unwrap();
        let img = t.resolve();
        for y in 0..24 {
            for x in 0..40 {
                let c = colour(x, y);
                let want = match format {
                    ColorFormat::Rgba8Srgb => [
                        color::srgb8_encode_reference(c.x),
                        color::srgb8_encode_reference(c.y),
                        color::srgb8_encode_reference(c.z),
                        unorm(c.w),
                    ],
                    _ => [unorm(c.x), unorm(c.y), unorm(c.z), unorm(c.w)],
                };
                let got = t.sample_rgba8(x, y, 0).unwrap();
                assert_eq!(got, want, "{format:?} ({x}, {y})");
                assert_eq!(img[(y * 40 + x) as usize], format.decode8(got));
            }
        }
        assert_eq!(t.resolve_rgba8()[0], t.sample_rgba8(0, 0, 0).unwrap());
    }
}

#[test]
fn determinism_one_and_two_threads_bit_identical() {
    for pattern in [SamplePattern::Single, SamplePattern::Standard(4)] {
        let (a, sa) = render_busy(1, pattern);
        let (b, sb) = render_busy(2, pattern);
        assert_eq!(sa, sb);
        assert!(
            a == b,
            "framebuffers differ between 1 and 2 threads ({pattern:?})"
        );
        assert!(sa.fragments > 10_000);
    }
}

#[test]
fn perspective_correct_matches_f64_ray_casting() {
    // A textured plane tilted 60° away from the camera. The reference casts an f64 ray
    // through each pixel centre against the triangles the rasterizer actually draws: the
    // vertices' window positions snapped to 1/256 pixel and lifted back to eye space at their
    // own depths (snapping moves the vertex in the image plane only).
    let (w, h) = (160u32, 120u32);
    let proj = perspective_gl_f64(60.0, w as f64 / h as f64, 0.5, 100.0).unwrap();
    let eye = [
        (DVec3::new(-2.0, -1.0, -3.0), [0.0, 0.0]),
        (DVec3::new(2.0, -1.0, -3.0), [1.0, 0.0]),
        (DVec3::new(2.0, 1.0, -8.0), [1.0, 1.0]),
        (DVec3::new(-2.0, 1.0, -8.0), [0.0, 1.0]),
    ];
    let to_window = |p: DVec3| {
        let c = proj * p.extend(1.0);
        let n = c.truncate() / c.w;
        (
            DVec3::new(
                (n.x + 1.0) * 0.5 * w as f64,
                (1.0 - n.y) * 0.5 * h as f64,
                n.z,
            ),
            c.w,
        )
    };
    let inv = proj.inverse();
    let snapped: Vec<(DVec3, [f64; 2])> = eye
        .iter()
        .map(|(p, uv)| {
            let (win, cw) = to_window(*p);
            let sx = (win.x * 256.0).round() / 256.0;
            let sy = (win.y * 256.0).round() / 256.0;
            let ndc = DVec4::new(
                2.0 * sx / w as f64 - 1.0,
                1.0 - 2.0 * sy / h as f64,
                win.z,
                1.0,
            );
            let e = inv * (ndc * cw);
            (e.truncate() / e.w, *uv)
        })
        .collect();
    let proj32 = proj.as_mat4();
    let verts: Vec<V> = snapped
        .iter()
        .map(|(p, uv)| {
            v(
                proj32 * p.as_vec3().extend(1.0),
                [uv[0] as f32, uv[1] as f32, 0.0, 0.0],
            )
        })
        .collect();
    let idx = [0, 1, 2, 0, 2, 3];
    let mut t = RenderTarget::new(w, h, DepthFormat::F32).unwrap();
    let vs = pass_vs(&[Interpolation::Perspective, Interpolation::Perspective]);
    let fs = FragmentFn::new(|f| Some(Vec4::new(f.varyings[0], f.varyings[1], 0.0, 1.0)));
    t.clear_color(Vec4::splat(-1.0));
    draw(&mut t, &PipelineState::default(), &vs, &fs, &verts, &idx).unwrap();
    let mut max_err = 0.0f64;
    let mut count = 0;
    for y in 0..h {
        for x in 0..w {
            let c = t.pixel(x, y).unwrap();
            if c.w != 1.0 {
                continue;
            }
            // Ray from the eye through the pixel centre.
            let ndc = DVec4::new(
                2.0 * (x as f64 + 0.5) / w as f64 - 1.0,
                1.0 - 2.0 * (y as f64 + 0.5) / h as f64,
                0.0,
                1.0,
            );
            let q = inv * ndc;
            let dir = (q.truncate() / q.w).normalize();
            // Intersect with the plane of the snapped quad's first triangle, then take uv from
            // the barycentrics in whichever triangle contains the hit.
            let best = [[0usize, 1, 2], [0, 2, 3]].iter().find_map(|tri| {
                let [a, b, cc] = tri.map(|i| snapped[i]);
                let nrm = (b.0 - a.0).cross(cc.0 - a.0);
                let tt = nrm.dot(a.0) / nrm.dot(dir);
                let hit = dir * tt;
                let bary = infographe_math::geometry::barycentric_3d(hit, a.0, b.0, cc.0).ok()?;
                (bary.min_element() >= -1e-9)
                    .then(|| [0, 1].map(|k| bary.x * a.1[k] + bary.y * b.1[k] + bary.z * cc.1[k]))
            });
            let Some(uv) = best else { continue };
            max_err = max_err
                .max((uv[0] - c.x as f64).abs())
                .max((uv[1] - c.y as f64).abs());
            count += 1;
        }
    }
    assert!(count > 4000, "{count}");
    // Target 1e-5 relative to the uv range [0, 1] (the bound); measured 1.4e-7 over
    // 4588 pixels (f32 barycentrics and one division: a few ulp of 1).
    assert!(max_err < 1e-5, "max uv error {max_err:e}");
}

#[test]
fn interpolation_barycentric_bilinear_plane_agree() {
    // The course's claim: barycentric, bilinear (scanline) and plane interpolation are the
    // same function. f64, random triangles and points; agreement to 1e-12 (each method is a
    // handful of operations on O(1) values, cancellation bounded by the triangle's condition;
    // measured 3.3e-16).
    let mut r = Rng(2);
    for _ in 0..500 {
        let p: Vec<[f64; 2]> = (0..3)
            .map(|_| [r.f() as f64 * 10.0, r.f() as f64 * 10.0])
            .collect();
        let f = [r.f() as f64, r.f() as f64, r.f() as f64];
        let area = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
            0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
        };
        let a = area(p[0], p[1], p[2]);
        if a.abs() < 5.0 {
            continue;
        }
        let (u, w) = (r.f() as f64, r.f() as f64);
        let (u, w) = if u + w > 1.0 {
            (1.0 - u, 1.0 - w)
        } else {
            (u, w)
        };
        let q = [
            p[0][0] + u * (p[1][0] - p[0][0]) + w * (p[2][0] - p[0][0]),
            p[0][1] + u * (p[1][1] - p[0][1]) + w * (p[2][1] - p[0][1]),
        ];
        // Barycentric: a₁ = A(P₂P₃P)/A, ...
        let bary =
            (area(p[1], p[2], q) * f[0] + area(p[2], p[0], q) * f[1] + area(p[0], p[1], q) * f[2])
                / a;
        // Plane: f = αx + βy + γ through the three points (Cramer).
        let det =
            (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
        let alpha =
            ((f[1] - f[0]) * (p[2][1] - p[0][1]) - (f[2] - f[0]) * (p[1][1] - p[0][1])) / det;
        let beta =
            ((p[1][0] - p[0][0]) * (f[2] - f[0]) - (p[2][0] - p[0][0]) * (f[1] - f[0])) / det;
        let plane = f[0] + alpha * (q[0] - p[0][0]) + beta * (q[1] - p[0][1]);
        // Bilinear (the course's scanline form): along the horizontal line through q, lerp on
        // the two edges it crosses, then between them.
        let mut cross = Vec::new();
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let (a, b) = (p[i], p[j]);
            if (a[1] - q[1]) * (b[1] - q[1]) <= 0.0 && a[1] != b[1] {
                let t = (q[1] - a[1]) / (b[1] - a[1]);
                cross.push((a[0] + t * (b[0] - a[0]), f[i] + t * (f[j] - f[i])));
            }
        }
        cross.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (l, rr) = (cross[0], cross[cross.len() - 1]);
        let bil = if rr.0 > l.0 {
            l.1 + (q[0] - l.0) / (rr.0 - l.0) * (rr.1 - l.1)
        } else {
            l.1
        };
        assert!(
            (bary - plane).abs() < 1e-12 && (bary - bil).abs() < 1e-12,
            "{bary} {plane} {bil}"
        );
    }
}

#[test]
fn interpolation_noperspective_and_flat() {
    let (w, h) = (32u32, 32u32);
    let mut t = RenderTarget::new(w, h, DepthFormat::F32).unwrap();
    // Full-screen triangle pair with varied w; varying 0 = window x / W (noperspective), 1 =
    // flat index of the provoking vertex.
    let ws = [0.5f32, 2.0, 1.0, 3.0];
    let corners = [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let verts: Vec<V> = (0..4)
        .map(|k| {
            let (x, y) = corners[k];
            v(
                Vec4::new(x * ws[k], y * ws[k], 0.0, ws[k]),
                [(x + 1.0) / 2.0, k as f32, 0.0, 0.0],
            )
        })
        .collect();
    let vs = pass_vs(&[Interpolation::NoPerspective, Interpolation::Flat]);
    let fs = FragmentFn::new(|f| Some(Vec4::new(f.varyings[0], f.varyings[1], f.position.x, 1.0)));
    for (pv, want) in [
        (ProvokingVertex::Last, [2.0, 3.0]),
        (ProvokingVertex::First, [0.0, 0.0]),
    ] {
        let st = PipelineState {
            provoking: pv,
            depth: None,
            ..PipelineState::default()
        };
        draw(&mut t, &st, &vs, &fs, &verts, &[0, 1, 2, 0, 2, 3]).unwrap();
        for y in 0..h {
            for x in 0..w {
                let c = t.pixel(x, y).unwrap();
                // Screen-linear x/W at the centre: one plane evaluation, a few ulp of 1.
                assert!((c.x - c.z / w as f32).abs() < 1e-6, "{c:?}");
                // Lower-right triangle (0,1,2) vs upper-left (0,2,3): x > y in NDC ⇔ the
                // pixel's column exceeds its row mirrored.
                let lower_right = (x as f32 + 0.5) > (h - 1 - y) as f32 + 0.5;
                let f = if lower_right { want[0] } else { want[1] };
                if (x as f32 + 0.5) != (h - 1 - y) as f32 + 0.5 {
                    assert_eq!(c.y, f, "({x},{y})");
                }
            }
        }
    }
}

#[test]
fn derivatives_from_quads_match_gradient() {
    // u = window x / W (noperspective) and v = 3·window y / H: ddx = (1/W, 0), ddy = (0, 3/H)
    // up to the rounding of a difference of two O(1) values (≤ 2 ulp of 1 = 2.4e-7).
    let (w, h) = (40u32, 36u32);
    let mut t = RenderTarget::new(w, h, DepthFormat::F32).unwrap();
    let verts = [
        v(Vec4::new(-1.0, 1.0, 0.0, 1.0), [0.0, 0.0, 0.0, 0.0]),
        v(Vec4::new(3.0, 1.0, 0.0, 1.0), [2.0, 0.0, 0.0, 0.0]),
        v(Vec4::new(-1.0, -3.0, 0.0, 1.0), [0.0, 6.0, 0.0, 0.0]),
    ];
    let vs = pass_vs(&[Interpolation::NoPerspective, Interpolation::NoPerspective]);
    let fs =
        FragmentFn::with_derivatives(|f| Some(Vec4::new(f.ddx[0], f.ddx[1], f.ddy[0], f.ddy[1])));
    draw(
        &mut t,
        &PipelineState::default(),
        &vs,
        &fs,
        &verts,
        &[0, 1, 2],
    )
    .unwrap();
    for c in t.resolve() {
        let want = Vec4::new(1.0 / w as f32, 0.0, 0.0, 3.0 / h as f32);
        assert!((c - want).abs().max_element() < 5e-7, "{c:?}");
    }
}

/// Measured code-bucket width in view distance at `z` against the formula.
#[test]
fn depth_resolution_measured_matches_formula() {
    let (n, f) = (0.1f64, 1000.0f64);
    let cases = [
        (
            DepthMapping::Standard,
            DepthFormat::Unorm24,
            DepthStorage::Unorm { bits: 24 },
            Some(f),
        ),
        (
            DepthMapping::Standard,
            DepthFormat::Unorm16,
            DepthStorage::Unorm { bits: 16 },
            Some(f),
        ),
        (
            DepthMapping::Standard,
            DepthFormat::F32,
            DepthStorage::F32,
            Some(f),
        ),
        (
            DepthMapping::Reversed,
            DepthFormat::F32,
            DepthStorage::F32,
            None,
        ),
    ];
    for z in [1.0f64, 10.0, 100.0] {
        for (mapping, fmt, storage, far) in cases {
            let d = window_depth(mapping, z, n, far) as f32;
            let code = fmt.encode(d);
            // The view distances of two consecutive codes.
            let z0 = view_distance(mapping, f64::from(fmt.decode(code)), n, far);
            let z1 = view_distance(mapping, f64::from(fmt.decode(code + 1)), n, far);
            let measured = (z1 - z0).abs();
            let formula = depth_resolution(mapping, storage, z, n, far);
            // First-order formula vs a finite step: the relative difference is O(Δz/z), below
            // 1% whenever Δz < 1% of z (measured ≤ 0.11%); unorm16 at z = 100 (Δz ≈ 1.5, 1.5%
            // of z, measured difference 1.5%) is outside the first-order regime and skipped.
            if formula / z < 0.01 {
                assert!(
                    (measured / formula - 1.0).abs() < 0.01,
                    "{mapping:?} {fmt:?} z={z}: {measured} vs {formula}"
                );
            }
        }
    }
}

#[test]
fn depth_two_planes_nearer_wins_each_format() {
    // Two parallel planes tilted 45° about x, at view depth ≈ z and z + s with s = 5·Δz(z):
    // the nearer one must win on ≥ 99.9% of pixels whatever the drawing order.
    let (w, h) = (64u32, 64u32);
    let (n, f) = (0.1f32, 1000.0f32);
    let z = 50.0f64;
    struct Case {
        fmt: DepthFormat,
        storage: DepthStorage,
        reversed: bool,
    }
    let cases = [
        Case {
            fmt: DepthFormat::F32,
            storage: DepthStorage::F32,
            reversed: false,
        },
        Case {
            fmt: DepthFormat::Unorm24,
            storage: DepthStorage::Unorm { bits: 24 },
            reversed: false,
        },
        Case {
            fmt: DepthFormat::Unorm16,
            storage: DepthStorage::Unorm { bits: 16 },
            reversed: false,
        },
        Case {
            fmt: DepthFormat::F32,
            storage: DepthStorage::F32,
            reversed: true,
        },
    ];
    for c in cases {
        let (mapping, far, proj, st) = if c.reversed {
            (
                DepthMapping::Reversed,
                None,
                perspective_reversed_z(40.0, 1.0, n, None).unwrap(),
                PipelineState {
                    clip_depth: ClipDepth::ZeroToOne,
                    depth: Some(DepthState::reversed()),
                    ..PipelineState::default()
                },
            )
        } else {
            (
                DepthMapping::Standard,
                Some(f64::from(f)),
                perspective_gl(40.0, 1.0, n, f).unwrap(),
                PipelineState::default(),
            )
        };
        // Δz over the plane's depth range z·(1 ± 0.35): use the largest (at the far end).
        let dz = depth_resolution(mapping, c.storage, z * 1.4, f64::from(n), far);
        let s = (5.0 * dz) as f32;
        let plane = |off: f32, col: f32| -> Vec<V> {
            let zc = -(z as f32) - off;
            [
                (-30.0f32, -30.0f32),
                (30.0, -30.0),
                (30.0, 30.0),
                (-30.0, 30.0),
            ]
            .iter()
            .map(|(x, y)| {
                v(
                    proj * Vec4::new(*x, *y, zc + 0.5 * *y, 1.0),
                    [col, 0.0, 0.0, 0.0],
                )
            })
            .collect()
        };
        let near = plane(0.0, 1.0);
        let farp = plane(s, 2.0);
        let vs = pass_vs(&[Interpolation::Flat]);
        let fs = FragmentFn::new(|fr| Some(Vec4::new(fr.varyings[0], 0.0, 0.0, 1.0)));
        for order in [[&farp, &near], [&near, &farp]] {
            let mut t = RenderTarget::new(w, h, c.fmt).unwrap();
            t.clear_depth(if c.reversed { 0.0 } else { 1.0 });
            for m in order {
                draw(&mut t, &st, &vs, &fs, m, &[0, 1, 2, 0, 2, 3]).unwrap();
            }
            let img = t.resolve();
            let wins = img.iter().filter(|p| p.x == 1.0).count();
            let drawn = img.iter().filter(|p| p.x != 0.0).count();
            assert!(drawn == (w * h) as usize);
            assert!(
                wins as f64 >= 0.999 * drawn as f64,
                "{:?} rev {}: {wins}/{drawn}",
                c.fmt,
                c.reversed
            );
        }
    }
}

#[test]
fn depth_z_fighting_when_planes_closer_than_resolution() {
    // The other side of the previous test: planes s = Δz/8 apart in unorm16 collide on codes,
    // so the later-drawn plane wins a large share of the pixels with LEQUAL (z-fighting).
    let (n, f) = (0.1f32, 1000.0f32);
    let z = 50.0f64;
    let proj = perspective_gl(40.0, 1.0, n, f).unwrap();
    let dz = depth_resolution(
        DepthMapping::Standard,
        DepthStorage::Unorm { bits: 16 },
        z,
        0.1,
        Some(1000.0),
    );
    let s = (dz / 8.0) as f32;
    let plane = |off: f32, col: f32| -> Vec<V> {
        let zc = -(z as f32) - off;
        [
            (-30.0f32, -30.0f32),
            (30.0, -30.0),
            (30.0, 30.0),
            (-30.0, 30.0),
        ]
        .iter()
        .map(|(x, y)| {
            v(
                proj * Vec4::new(*x, *y, zc + 0.5 * *y, 1.0),
                [col, 0.0, 0.0, 0.0],
            )
        })
        .collect()
    };
    let vs = pass_vs(&[Interpolation::Flat]);
    let fs = FragmentFn::new(|fr| Some(Vec4::new(fr.varyings[0], 0.0, 0.0, 1.0)));
    let st = PipelineState {
        depth: Some(DepthState {
            func: CompareFunc::LessEqual,
            write: true,
        }),
        ..PipelineState::default()
    };
    let mut t = RenderTarget::new(64, 64, DepthFormat::Unorm16).unwrap();
    draw(&mut t, &st, &vs, &fs, &plane(0.0, 1.0), &[0, 1, 2, 0, 2, 3]).unwrap();
    draw(&mut t, &st, &vs, &fs, &plane(s, 2.0), &[0, 1, 2, 0, 2, 3]).unwrap();
    let far_wins = t.resolve().iter().filter(|p| p.x == 2.0).count();
    // With s = Δz/8 about 7 in 8 pixels see equal codes; measured 3520 of 4096.
    assert!(far_wins > 2048, "{far_wins}");
}

#[test]
fn aa_half_plane_coverage_converges_to_area() {
    // A half-plane (a huge triangle) with a random edge through a 16×16 target: the resolved
    // coverage of every pixel against the exact area fraction of the pixel square inside the
    // half-plane (computed by polygon clipping in f64). The mean error falls with the number
    // of samples. Bounds are the measured means (seed 8, 40 edges) plus ~30%: Single 0.192,
    // D3D 2× 0.124, 4× 0.073, 8× 0.046, 16× 0.033, 4×4 grid 0.022, jittered 4×4 0.034.
    let mut r = Rng(8);
    let patterns: [(SamplePattern, f64); 7] = [
        (SamplePattern::Single, 0.25),
        (SamplePattern::Standard(2), 0.16),
        (SamplePattern::Standard(4), 0.095),
        (SamplePattern::Standard(8), 0.06),
        (SamplePattern::Standard(16), 0.043),
        (SamplePattern::Grid(4), 0.029),
        (SamplePattern::Jittered { k: 4, seed: 1 }, 0.044),
    ];
    let edges: Vec<(f64, f64)> = (0..40)
        .map(|_| {
            (
                r.f() as f64 * std::f64::consts::TAU,
                4.0 * r.f() as f64 - 2.0,
            )
        })
        .collect();
    let mut prev = f64::INFINITY;
    for (k, (pattern, bound)) in patterns.iter().enumerate() {
        let mut t = RenderTarget::with_samples(16, 16, DepthFormat::F32, *pattern).unwrap();
        let (mut err, mut cnt) = (0.0f64, 0usize);
        for &(ang, d) in &edges {
            // Half-plane {p : (p − c)·n ≤ d} in window pixels, c = (8, 8).
            let nrm = (ang.cos(), ang.sin());
            let p0 = (8.0 + d * nrm.0, 8.0 + d * nrm.1);
            let tang = (-nrm.1, nrm.0);
            let far = 1000.0;
            let win = [
                (p0.0 + far * tang.0, p0.1 + far * tang.1),
                (p0.0 - far * tang.0, p0.1 - far * tang.1),
                (p0.0 - far * nrm.0, p0.1 - far * nrm.1),
            ];
            let verts: Vec<V> = win
                .iter()
                .map(|(x, y)| {
                    v(
                        Vec4::new((*x as f32) / 8.0 - 1.0, 1.0 - (*y as f32) / 8.0, 0.0, 1.0),
                        [0.0; 4],
                    )
                })
                .collect();
            t.clear_color(Vec4::ZERO);
            let fs = FragmentFn::new(|_| Some(Vec4::ONE));
            let st = PipelineState {
                depth: None,
                ..PipelineState::default()
            };
            draw(&mut t, &st, &pass_vs(&[]), &fs, &verts, &[0, 1, 2]).unwrap();
            for y in 0..16 {
                for x in 0..16 {
                    let a = pixel_area_inside(x as f64, y as f64, p0, nrm);
                    if a > 0.0 && a < 1.0 {
                        err += (f64::from(t.pixel(x, y).unwrap().x) - a).abs();
                        cnt += 1;
                    }
                }
            }
        }
        let mean = err / cnt as f64;
        assert!(mean < *bound, "{pattern:?}: mean edge-pixel error {mean}");
        if k <= 4 {
            assert!(mean < prev, "{pattern:?} not better than fewer samples");
            prev = mean;
        }
    }
}

/// Area of the pixel square `[x, x+1] × [y, y+1]` inside `{p : (p − p0)·n ≤ 0}`.
fn pixel_area_inside(x: f64, y: f64, p0: (f64, f64), n: (f64, f64)) -> f64 {
    let sq = [(x, y), (x + 1.0, y), (x + 1.0, y + 1.0), (x, y + 1.0)];
    let d = |p: (f64, f64)| (p.0 - p0.0) * n.0 + (p.1 - p0.1) * n.1;
    let mut poly = Vec::new();
    for i in 0..4 {
        let (a, b) = (sq[i], sq[(i + 1) % 4]);
        let (da, db) = (d(a), d(b));
        if da <= 0.0 {
            poly.push(a);
        }
        if (da <= 0.0) != (db <= 0.0) {
            let t = da / (da - db);
            poly.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
        }
    }
    let mut area = 0.0;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        area += a.0 * b.1 - b.0 * a.1;
    }
    area.abs() / 2.0
}

#[test]
fn early_z_skips_hidden_fragments_and_discard_keeps_depth() {
    let mut t = RenderTarget::new(32, 32, DepthFormat::F32).unwrap();
    let quad = |z: f32, c: f32| -> Vec<V> {
        [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|(x, y)| v(Vec4::new(*x, *y, z, 1.0), [c, 0.0, 0.0, 0.0]))
            .collect()
    };
    let vs = pass_vs(&[Interpolation::Flat]);
    let fs = FragmentFn::new(|f| Some(Vec4::new(f.varyings[0], 0.0, 0.0, 1.0)));
    let idx = [0, 1, 2, 0, 2, 3];
    let st = PipelineState::default();
    let s1 = draw(&mut t, &st, &vs, &fs, &quad(0.0, 1.0), &idx).unwrap();
    assert_eq!(s1.fragments, 1024);
    // Behind: every fragment fails the early test, none is shaded.
    let s2 = draw(&mut t, &st, &vs, &fs, &quad(0.5, 2.0), &idx).unwrap();
    assert_eq!(s2.fragments, 0);
    // In front but discarding the left half: the discarded half keeps the old depth and colour.
    let fs_d = FragmentFn::new(|f| (f.x >= 16).then(|| Vec4::new(3.0, 0.0, 0.0, 1.0)));
    draw(&mut t, &st, &vs, &fs_d, &quad(-0.5, 3.0), &idx).unwrap();
    assert_eq!(t.pixel(3, 5).unwrap().x, 1.0);
    assert_eq!(t.sample_depth(3, 5, 0), Some(0.5));
    assert_eq!(t.pixel(20, 5).unwrap().x, 3.0);
    assert_eq!(t.sample_depth(20, 5, 0), Some(0.25));
}

#[test]
fn gl_bottom_up_mirrors_y_down_and_course_viewport_matches_gl() {
    let (verts, idx) = busy_scene();
    let vs = pass_vs(&[Interpolation::Perspective; 4]);
    let fs = FragmentFn::new(|f| Some(Vec4::from_slice(f.varyings)));
    let render = |st: PipelineState| {
        let mut t = RenderTarget::new(64, 48, DepthFormat::F32).unwrap();
        draw(&mut t, &st, &vs, &fs, &verts[..600], &idx[..600]).unwrap();
        t.resolve()
    };
    let down = render(PipelineState::default());
    let up = render(PipelineState {
        fill: FillConvention::GlBottomUp,
        ..PipelineState::default()
    });
    let course = render(PipelineState {
        viewport_matrix: ViewportMatrix::Course,
        ..PipelineState::default()
    });
    // Row r of the y-down image is row H−1−r of the bottom-up one, and the course's matrix
    // selects the same pixels as OpenGL's. Coverage must agree exactly (the window
    // coordinates here round alike, and no sample centre lies exactly on a horizontal edge,
    // where the mirrored conventions would resolve the tie oppositely); colours may differ by a few ulp because mirroring flips
    // the winding, which reorders the vertices the interpolation is relative to.
    for y in 0..48 {
        for x in 0..64 {
            let (d, u, c) = (down[y * 64 + x], up[(47 - y) * 64 + x], course[y * 64 + x]);
            assert_eq!(d == Vec4::ZERO, u == Vec4::ZERO, "({x},{y})");
            assert_eq!(d == Vec4::ZERO, c == Vec4::ZERO, "({x},{y})");
            // Colours in [0, 1] interpolated by two different orderings: a few ulp of 1.
            assert!((d - u).abs().max_element() < 1e-6 && (d - c).abs().max_element() < 1e-6);
        }
    }
}

#[test]
fn opaque_over_equals_no_blending_and_trivial_accept_skips_clipping() {
    let (verts, idx) = busy_scene();
    let opaque: Vec<V> = verts
        .iter()
        .map(|x| V {
            a: [x.a[0], x.a[1], x.a[2], 1.0],
            ..*x
        })
        .collect();
    let vs = pass_vs(&[Interpolation::Perspective; 4]);
    let fs = FragmentFn::new(|f| Some(Vec4::from_slice(f.varyings)));
    let mut a = RenderTarget::new(64, 64, DepthFormat::F32).unwrap();
    let mut b = a.clone();
    let st = PipelineState::default();
    draw(&mut a, &st, &vs, &fs, &opaque, &idx).unwrap();
    draw(
        &mut b,
        &PipelineState {
            blend: Some(BlendState::over()),
            ..st
        },
        &vs,
        &fs,
        &opaque,
        &idx,
    )
    .unwrap();
    assert!(a.resolve() == b.resolve());
    // Small triangles well inside the frustum: nothing is clipped.
    let inside: Vec<V> = (0..30)
        .map(|k| {
            v(
                Vec4::new(
                    0.01 * k as f32,
                    0.02 * (k % 7) as f32,
                    0.1,
                    1.0 + (k % 3) as f32,
                ),
                [0.0; 4],
            )
        })
        .collect();
    let s = draw(&mut a, &st, &vs, &fs, &inside, &(0..30).collect::<Vec<_>>()).unwrap();
    assert_eq!(s.clipped, 0);
}

#[test]
fn culling_back_and_front_faces() {
    let mut t = RenderTarget::new(16, 16, DepthFormat::F32).unwrap();
    let ccw = [
        v(Vec4::new(-1.0, -1.0, 0.0, 1.0), [0.0; 4]),
        v(Vec4::new(1.0, -1.0, 0.0, 1.0), [0.0; 4]),
        v(Vec4::new(0.0, 1.0, 0.0, 1.0), [0.0; 4]),
    ];
    let vs = pass_vs(&[]);
    let fs = FragmentFn::new(|f| {
        Some(if f.front_facing {
            Vec4::ONE
        } else {
            Vec4::ZERO
        })
    });
    for fill in [FillConvention::TopLeftYDown, FillConvention::GlBottomUp] {
        for (cull, idx, drawn) in [
            (CullMode::Back, [0u32, 1, 2], true),
            (CullMode::Back, [0, 2, 1], false),
            (CullMode::Front, [0, 1, 2], false),
            (CullMode::Front, [0, 2, 1], true),
        ] {
            let st = PipelineState {
                cull,
                fill,
                ..PipelineState::default()
            };
            let s = draw(&mut t, &st, &vs, &fs, &ccw, &idx).unwrap();
            assert_eq!(s.culled, u64::from(!drawn), "{cull:?} {idx:?} {fill:?}");
        }
    }
}

#[test]
fn bad_input_is_handled() {
    let vs = pass_vs(&[]);
    let fs = FragmentFn::new(|_| Some(Vec4::ONE));
    let st = PipelineState::default();
    let mut t = RenderTarget::new(32, 32, DepthFormat::F32).unwrap();
    let tri = |a: Vec4, b: Vec4, c: Vec4| [v(a, [0.0; 4]), v(b, [0.0; 4]), v(c, [0.0; 4])];
    let ok = Vec4::new(0.5, 0.5, 0.0, 1.0);
    // NaN and infinite positions: dropped, counted as degenerate.
    for bad in [
        Vec4::new(f32::NAN, 0.0, 0.0, 1.0),
        Vec4::new(0.0, f32::INFINITY, 0.0, 1.0),
        Vec4::new(0.0, 0.0, 0.0, f32::NAN),
    ] {
        let s = draw(
            &mut t,
            &st,
            &vs,
            &fs,
            &tri(bad, ok, Vec4::new(-0.5, 0.5, 0.0, 1.0)),
            &[0, 1, 2],
        )
        .unwrap();
        assert_eq!((s.degenerate, s.fragments), (1, 0));
    }
    // Zero area.
    let s = draw(
        &mut t,
        &st,
        &vs,
        &fs,
        &tri(ok, ok, Vec4::new(-0.5, 0.5, 0.0, 1.0)),
        &[0, 1, 2],
    )
    .unwrap();
    assert_eq!((s.degenerate, s.fragments), (1, 0));
    // Huge triangle (clip coordinates 1e30): clipped, fills the screen once.
    let huge = tri(
        Vec4::new(-1e30, -1e30, 0.0, 1.0),
        Vec4::new(1e30, -1e30, 0.0, 1.0),
        Vec4::new(0.0, 1e30, 0.0, 1.0),
    );
    let s = draw(
        &mut t,
        &PipelineState { depth: None, ..st },
        &vs,
        &fs,
        &huge,
        &[0, 1, 2],
    )
    .unwrap();
    assert_eq!(s.fragments, 1024);
    // Empty mesh, index errors.
    assert_eq!(draw(&mut t, &st, &vs, &fs, &[], &[]).unwrap().fragments, 0);
    assert_eq!(
        draw(&mut t, &st, &vs, &fs, &huge, &[0, 1]),
        Err(RasterError::IndexCount(2))
    );
    assert_eq!(
        draw(&mut t, &st, &vs, &fs, &huge, &[0, 1, 3]),
        Err(RasterError::IndexOutOfRange { index: 3, len: 3 })
    );
    // Viewports: 0×0 draws nothing; absurd or non-finite ones are errors.
    let vp = |w: f32, h: f32| PipelineState {
        viewport: Some(Viewport {
            width: w,
            height: h,
            ..Viewport::full(0, 0)
        }),
        ..st
    };
    assert_eq!(
        draw(&mut t, &vp(0.0, 0.0), &vs, &fs, &huge, &[0, 1, 2])
            .unwrap()
            .fragments,
        0
    );
    assert!(matches!(
        draw(&mut t, &vp(1e6, 10.0), &vs, &fs, &huge, &[0, 1, 2]),
        Err(RasterError::InvalidViewport(_))
    ));
    assert!(matches!(
        draw(&mut t, &vp(f32::NAN, 10.0), &vs, &fs, &huge, &[0, 1, 2]),
        Err(RasterError::InvalidViewport(_))
    ));
    assert!(matches!(
        draw(&mut t, &vp(-4.0, 10.0), &vs, &fs, &huge, &[0, 1, 2]),
        Err(RasterError::InvalidViewport(_))
    ));
    // Targets: 0×0 is valid and empty, beyond 2^15 is an error.
    let mut empty = RenderTarget::new(0, 0, DepthFormat::F32).unwrap();
    assert_eq!(
        draw(&mut empty, &st, &vs, &fs, &huge, &[0, 1, 2])
            .unwrap()
            .fragments,
        0
    );
    assert!(matches!(
        RenderTarget::new(40_000, 4, DepthFormat::F32),
        Err(RasterError::TargetTooLarge { .. })
    ));
    assert!(matches!(
        RenderTarget::new(20_000, 20_000, DepthFormat::F32),
        Err(RasterError::TargetTooLarge { .. })
    ));
    assert!(
        RenderTarget::with_samples(4, 4, DepthFormat::F32, SamplePattern::Standard(3)).is_err()
    );
    // Behind the eye entirely (w < 0 everywhere): nothing drawn, no panic.
    let behind = tri(
        Vec4::new(0.0, 0.0, 0.5, -1.0),
        Vec4::new(1.0, 0.0, 0.5, -1.0),
        Vec4::new(0.0, 1.0, 0.5, -2.0),
    );
    assert_eq!(
        draw(&mut t, &st, &vs, &fs, &behind, &[0, 1, 2])
            .unwrap()
            .fragments,
        0
    );
}

#[test]
fn rgba8_over_is_fixed_point_blend_of_quantised_source() {
    // A triangle (full and partial 4×4 blocks) drawn with "over" onto a cleared unorm8 target,
    // once with a uniform colour and once with a per-pixel one: every covered pixel is the
    // fixed-point blend of the quantised source onto the quantised clear colour, every other
    // pixel keeps the clear colour.
    let (w, h) = (48u32, 40u32);
    let clear = Vec4::new(0.3, 0.6, 0.1, 0.5);
    let tri = [
        Vec4::new(-0.9, -0.8, 0.0, 1.0),
        Vec4::new(0.95, -0.3, 0.0, 1.0),
        Vec4::new(-0.2, 0.9, 0.0, 1.0),
    ];
    let varying = |x: u32, y: u32| {
        Vec4::new(
            x as f32 / 47.0,
            y as f32 / 39.0,
            0.25,
            (x + y) as f32 / 87.0,
        )
    };
    let f = ColorFormat::Rgba8Unorm;
    for uniform in [true, false] {
        let colour = |x: u32, y: u32| {
            if uniform {
                Vec4::new(0.9, 0.2, 0.4, 0.35)
            } else {
                varying(x, y)
            }
        };
        let mut t =
            RenderTarget::with_format(w, h, DepthFormat::F32, SamplePattern::Single, f).unwrap();
        t.clear_color(clear);
        let mut covered = RenderTarget::new(w, h, DepthFormat::F32).unwrap();
        let st = PipelineState {
            blend: Some(BlendState::over()),
            depth: None,
            ..PipelineState::default()
        };
        let vs = VertexFn::new(&[], |p: &Vec4, _: &mut [f32]| *p);
        let fs = FragmentFn::new(|fr| Some(colour(fr.x, fr.y)));
        let stats = draw(&mut t, &st, &vs, &fs, &tri, &[0, 1, 2]).unwrap();
        let one = FragmentFn::new(|_| Some(Vec4::ONE));
        draw(
            &mut covered,
            &PipelineState {
                depth: None,
                ..PipelineState::default()
            },
            &vs,
            &one,
            &tri,
            &[0, 1, 2],
        )
        .unwrap();
        let d8 = f.encode8(clear);
        let mut n = 0;
        for y in 0..h {
            for x in 0..w {
                let want = if covered.pixel(x, y).unwrap().x == 1.0 {
                    n += 1;
                    BlendState::over().blend_unorm8(f.encode8(colour(x, y)), d8)
                } else {
                    d8
                };
                assert_eq!(
                    t.sample_rgba8(x, y, 0).unwrap(),
                    want,
                    "({x}, {y}) uniform {uniform}"
                );
            }
        }
        assert_eq!(n as u64, stats.fragments);
        // About half the 48×40 target: full blocks inside and partial ones along the edges.
        assert!(n > 600, "{n}");
    }
}

/// A block shader: computes its colour across the block's lanes from the SoA varyings
/// (`shade_block`, calls counted), and per fragment the same expression (`shade`).
#[derive(Default)]
struct LaneShader {
    blocks: std::sync::atomic::AtomicUsize,
}

impl FragmentShader for LaneShader {
    fn shade(&self, f: &FragmentInput<'_>) -> Option<FragmentOutput> {
        let (u, v) = (f.varyings[0], f.varyings[1]);
        (u > 0.1).then(|| FragmentOutput {
            color: Vec4::new(u * v, u + v, f.depth, 0.6),
            depth: None,
        })
    }
    fn shade_block(&self, b: &BlockInput<'_>, out: &mut BlockOutput) {
        self.blocks
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut planes = [[0.0f32; 16]; 4];
        let mut keep = 0u16;
        for t in 0..16 {
            let (u, v) = (b.varyings[0][t], b.varyings[1][t]);
            planes[0][t] = u * v;
            planes[1][t] = u + v;
            planes[2][t] = b.depth(t);
            planes[3][t] = 0.6;
            keep |= u16::from(u > 0.1) << t;
        }
        out.set_planes(&planes, keep & b.mask);
    }
}

#[test]
fn block_shader_equals_per_fragment_shading() {
    // The same draw with the block entry point and with a wrapper that only has `shade`
    // (the default `shade_block`): identical bytes, for each colour format and for over.
    struct PerFragment;
    impl FragmentShader for PerFragment {
        fn shade(&self, f: &FragmentInput<'_>) -> Option<FragmentOutput> {
            LaneShader::default().shade(f)
        }
    }
    let quad = [
        (Vec4::new(-1.0, -1.0, 0.2, 1.0), [0.0f32, 0.0]),
        (Vec4::new(2.0, -1.0, 0.4, 2.0), [1.0, 0.0]),
        (Vec4::new(2.0, 2.0, 0.6, 2.0), [1.0, 1.0]),
        (Vec4::new(-1.0, 1.0, 0.8, 1.0), [0.0, 1.0]),
    ];
    let vs = VertexFn::new(
        &[Interpolation::Perspective; 2],
        |v: &(Vec4, [f32; 2]), out: &mut [f32]| {
            out.copy_from_slice(&v.1);
            v.0
        },
    );
    for format in [
        ColorFormat::Rgba32F,
        ColorFormat::Rgba8Unorm,
        ColorFormat::Rgba8Srgb,
    ] {
        for blend in [None, Some(BlendState::over())] {
            let render = |fs: &dyn Fn(&mut RenderTarget, &PipelineState) -> DrawStats| {
                let mut t = RenderTarget::with_format(
                    37,
                    29,
                    DepthFormat::Unorm24,
                    SamplePattern::Single,
                    format,
                )
                .unwrap();
                t.clear_color(Vec4::new(0.1, 0.2, 0.3, 0.4));
                let st = PipelineState {
                    blend,
                    ..PipelineState::default()
                };
                let stats = fs(&mut t, &st);
                let mut bits = target_bits(&t);
                bits.extend(t.resolve_rgba8().iter().map(|b| u32::from_le_bytes(*b)));
                (bits, stats)
            };
            let idx = [0, 1, 2, 0, 2, 3];
            let lanes = LaneShader::default();
            let (a, sa) = render(&|t, st| draw(t, st, &vs, &lanes, &quad, &idx).unwrap());
            // The 63 whole blocks of the 37×29 target but those the diagonal splits (measured 42).
            let blocks = lanes.blocks.load(std::sync::atomic::Ordering::Relaxed);
            assert!(blocks > 30, "{blocks}");
            let (b, sb) = render(&|t, st| draw(t, st, &vs, &PerFragment, &quad, &idx).unwrap());
            assert_eq!(sa, sb);
            assert!(a == b, "{format:?} {blend:?}");
            assert!(sa.fragments > 500, "{}", sa.fragments);
        }
    }
}

/// Two triangles for the block-path equality tests: one covering the whole target (full
/// blocks) and one across it (partial blocks, overlapping the first).
fn block_path_triangles() -> [Vec4; 6] {
    [
        Vec4::new(-1.0, -1.0, 0.5, 1.0),
        Vec4::new(3.0, -1.0, 0.5, 1.0),
        Vec4::new(-1.0, 3.0, 0.5, 1.0),
        Vec4::new(-0.7, -0.9, 0.1, 1.0),
        Vec4::new(0.9, -0.2, 0.3, 1.0),
        Vec4::new(-0.1, 0.8, 0.2, 1.0),
    ]
}

/// A non-over blend state: `D − S·S.α` for colour.
fn reverse_subtract() -> BlendState {
    BlendState {
        color_equation: BlendEquation::ReverseSubtract,
        src_color: BlendFactor::SrcAlpha,
        dst_color: BlendFactor::One,
        ..BlendState::over()
    }
}

/// The bits (colour, depth and RGBA8 resolve) of a 53×41 target of `format` and `pattern`,
/// cleared to a translucent colour, after `draws`.
fn block_path_bits(
    format: ColorFormat,
    pattern: SamplePattern,
    draws: impl FnOnce(&mut RenderTarget),
) -> Vec<u32> {
    let mut t = RenderTarget::with_format(53, 41, DepthFormat::Unorm24, pattern, format).unwrap();
    t.clear_color(Vec4::new(0.1, 0.2, 0.3, 0.4));
    draws(&mut t);
    let mut bits = target_bits(&t);
    bits.extend(t.resolve_rgba8().iter().map(|b| u32::from_le_bytes(*b)));
    bits
}

#[test]
fn constant_color_equals_per_fragment_closure() {
    // The constant-colour path (`ConstantColor`: on RGBA8 one quantisation and one blend
    // operand per draw, no shader call per block; elsewhere one per block, memoised across
    // blocks) and the same colour from a closure (per-pixel colours, uniformity detected by
    // the pipeline), both against the general per-sample path: identical bytes in every
    // colour format, without depth and with a depth test that writes or not over a tilted
    // depth buffer, for no blending, over and a non-over equation, opaque and translucent,
    // on a draw with full and partial blocks and overlapping triangles of different colours
    // (so the memo must change colour between primitives).
    let tris = block_path_triangles();
    let vs = VertexFn::new(&[], |p: &Vec4, _: &mut [f32]| *p);
    // Depth from -0.2 at the left to 0.8 at the right (the triangles above lie at 0.1–0.5).
    let bumps = [
        Vec4::new(-1.0, -1.0, -0.2, 1.0),
        Vec4::new(1.0, -1.0, 0.8, 1.0),
        Vec4::new(1.0, 1.0, 0.8, 1.0),
        Vec4::new(-1.0, -1.0, -0.2, 1.0),
        Vec4::new(1.0, 1.0, 0.8, 1.0),
        Vec4::new(-1.0, 1.0, -0.2, 1.0),
    ];
    let depths = [
        None,
        Some(DepthState {
            func: CompareFunc::Less,
            write: true,
        }),
        Some(DepthState {
            func: CompareFunc::Less,
            write: false,
        }),
    ];
    let add = reverse_subtract();
    for format in [
        ColorFormat::Rgba32F,
        ColorFormat::Rgba8Unorm,
        ColorFormat::Rgba8Srgb,
    ] {
        for (blend, depth) in [None, Some(BlendState::over()), Some(add)]
            .into_iter()
            .flat_map(|b| depths.map(|d| (b, d)))
        {
            for alpha in [1.0, 0.37] {
                let colours = [
                    Vec4::new(0.2, 0.5, 0.8, alpha),
                    Vec4::new(0.9, 0.1, 0.3, alpha),
                ];
                let render = |closure: bool, pattern: SamplePattern| {
                    block_path_bits(format, pattern, |t| {
                        // A tilted plane's depth across the target, so that the depth-tested
                        // draws below meet blocks that pass, fail and split.
                        let grey = FragmentFn::new(|_| Some(Vec4::splat(0.5)));
                        let write = PipelineState {
                            depth: Some(DepthState {
                                func: CompareFunc::Always,
                                write: true,
                            }),
                            ..PipelineState::default()
                        };
                        draw(t, &write, &vs, &grey, &bumps, &[0, 1, 2, 3, 4, 5]).unwrap();
                        let st = PipelineState {
                            blend,
                            depth,
                            ..PipelineState::default()
                        };
                        for (k, c) in colours.into_iter().enumerate() {
                            let tri = &tris[3 * k..3 * k + 3];
                            let idx = [0, 1, 2];
                            if closure {
                                let fs = FragmentFn::new(move |_| Some(c));
                                draw(t, &st, &vs, &fs, tri, &idx).unwrap();
                            } else {
                                draw(t, &st, &vs, &ConstantColor(c), tri, &idx).unwrap();
                            }
                        }
                    })
                };
                // `Grid(1)`: the same single sample through the general per-sample path,
                // which stores pixel by pixel.
                let general = render(true, SamplePattern::Grid(1));
                let what = format!("{format:?} {blend:?} {depth:?} α {alpha}");
                assert!(
                    render(true, SamplePattern::Single) == general,
                    "closure {what}"
                );
                assert!(
                    render(false, SamplePattern::Single) == general,
                    "constant {what}"
                );
            }
        }
    }
}

/// A shader whose colours are RGBA8 codes, a hash of the pixel (every byte value, alpha 0
/// and 255 among them), discarding one pixel in seven: through `set_rgba8` per block
/// (`mixed`: then one pixel rewritten through `set` with its own colour, which must decode
/// the block first), and per fragment the decoded colour.
struct Coded {
    mixed: bool,
}

impl Coded {
    fn code(x: u32, y: u32) -> Option<u32> {
        let h = splitmix64(u64::from(x) << 32 | u64::from(y));
        (h % 7 != 0).then_some((h >> 8) as u32)
    }
}

impl FragmentShader for Coded {
    fn shade(&self, f: &FragmentInput<'_>) -> Option<FragmentOutput> {
        Coded::code(f.x, f.y).map(|c| FragmentOutput {
            color: ColorFormat::Rgba8Unorm.decode_packed(c),
            depth: None,
        })
    }
    fn shade_block(&self, b: &BlockInput<'_>, out: &mut BlockOutput) {
        let mut codes = [0u32; 16];
        let mut mask = 0u16;
        for (t, c) in codes.iter_mut().enumerate() {
            if let Some(v) = Coded::code(b.x + t as u32 % 4, b.y + t as u32 / 4) {
                *c = v;
                mask |= 1 << t;
            }
        }
        out.set_rgba8(&codes, mask & b.mask);
        let first = (mask & b.mask).trailing_zeros() as usize;
        if self.mixed && first < 16 {
            out.set(first, ColorFormat::Rgba8Unorm.decode_packed(codes[first]));
        }
    }
}

#[test]
fn rgba8_codes_equal_decoded_colours() {
    // `set_rgba8` against the decoded colours through the general per-sample path
    // (`Grid(1)`): identical bytes in every colour format, for no blending, over and a
    // non-over equation, on full and partial blocks, alone and followed by a `set`.
    let tris = block_path_triangles();
    let vs = VertexFn::new(&[], |p: &Vec4, _: &mut [f32]| *p);
    let sub = reverse_subtract();
    for format in [
        ColorFormat::Rgba32F,
        ColorFormat::Rgba8Unorm,
        ColorFormat::Rgba8Srgb,
    ] {
        for blend in [None, Some(BlendState::over()), Some(sub)] {
            let render = |fs: &dyn Fn(&mut RenderTarget, &PipelineState), pattern| {
                let st = PipelineState {
                    blend,
                    ..PipelineState::default()
                };
                block_path_bits(format, pattern, |t| fs(t, &st))
            };
            let vs = &vs;
            let with = |mixed: bool| {
                move |t: &mut RenderTarget, st: &PipelineState| {
                    for k in 0..2 {
                        let tri = &tris[3 * k..3 * k + 3];
                        draw(t, st, vs, &Coded { mixed }, tri, &[0, 1, 2]).unwrap();
                    }
                }
            };
            let general = render(&with(false), SamplePattern::Grid(1));
            let what = format!("{format:?} {blend:?}");
            assert!(
                render(&with(false), SamplePattern::Single) == general,
                "{what}"
            );
            assert!(
                render(&with(true), SamplePattern::Single) == general,
                "mixed {what}"
            );
        }
    }
}

#[test]
fn block_output_uniform_then_per_pixel_writes() {
    // `set_uniform` alone shades the block uniformly; a later `set` keeps the uniform colour
    // in the other written pixels; a second `set_uniform` writes only its own mask.
    let (a, b) = (Vec4::new(0.1, 0.2, 0.3, 0.4), Vec4::new(0.9, 0.8, 0.7, 0.6));
    let mut out = BlockOutput::default();
    out.set_uniform(a, 0x0ff0);
    assert_eq!(out.mask(), 0x0ff0);
    assert!((4..12).all(|t| out.color(t) == a));
    out.set(5, b);
    assert_eq!((out.color(5), out.color(6), out.color(11)), (b, a, a));
    out.set_uniform(b, 0x0003);
    assert_eq!(out.mask(), 0x0ff3);
    assert_eq!((out.color(0), out.color(1), out.color(4)), (b, b, a));
}

#[test]
fn block_depth_verdict_equals_per_pixel_test() {
    // Depth writes off, every compare function and depth format: the full-block path decides
    // whole blocks from the block's code range against the stored range where it can (all
    // pass: no per-pixel depth at all; all fail: nothing shaded), per pixel elsewhere. The
    // general per-sample path (`Grid(1)`) tests every pixel. A first pass writes a bumpy
    // depth buffer (random overlapping triangles), so that the second pass's big triangles
    // meet blocks of all three kinds; its shader reads the depth, so the lazily formed depth
    // is checked too. Identical bytes and statistics required.
    let mut r = Rng(57);
    let mut tris = |n: usize, scale: f32| -> Vec<V> {
        (0..3 * n)
            .map(|_| {
                let z = 2.0 * r.f() - 1.0;
                v(
                    Vec4::new(
                        scale * (2.0 * r.f() - 1.0),
                        scale * (2.0 * r.f() - 1.0),
                        z,
                        1.0,
                    ),
                    [0.0; 4],
                )
            })
            .collect()
    };
    let (under, over) = (tris(40, 1.3), tris(12, 3.0));
    for format in [DepthFormat::Unorm24, DepthFormat::Unorm16, DepthFormat::F32] {
        for func in CompareFunc::ALL {
            let render = |pattern| {
                let mut t =
                    RenderTarget::with_format(96, 80, format, pattern, ColorFormat::Rgba8Unorm)
                        .unwrap();
                let first = PipelineState::default();
                let idx: Vec<u32> = (0..under.len() as u32).collect();
                draw(
                    &mut t,
                    &first,
                    &pass_vs(&[]),
                    &ConstantColor(Vec4::ONE),
                    &under,
                    &idx,
                )
                .unwrap();
                let st = PipelineState {
                    blend: Some(BlendState::over()),
                    depth: Some(DepthState { func, write: false }),
                    ..PipelineState::default()
                };
                let idx: Vec<u32> = (0..over.len() as u32).collect();
                let flat = ConstantColor(Vec4::new(0.2, 0.5, 0.8, 0.5));
                let s1 = draw(&mut t, &st, &pass_vs(&[]), &flat, &over, &idx).unwrap();
                let fs = FragmentFn::new(|f| Some(Vec4::new(f.depth, 0.3, 0.6, 0.4)));
                let s2 = draw(&mut t, &st, &pass_vs(&[]), &fs, &over, &idx).unwrap();
                (target_bits(&t), s1, s2)
            };
            let (a, b) = (
                render(SamplePattern::Single),
                render(SamplePattern::Grid(1)),
            );
            assert!(a == b, "{format:?} {func:?}");
        }
    }
}
