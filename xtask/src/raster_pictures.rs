//! `cargo xtask raster-pictures [--out DIR]`: pictures of the rasterizer's exactness and its
//! knobs, written as sRGB PNGs (the only I/O; the pixels come from `infographe_raster`):
//!
//! - `zfight_<format>.png`: 30 bands, band k at view distance 1.25^k m (1 m … 650 m,
//!   n = 0.1, f = 1000): a plane drawn red, then one 1 cm nearer drawn green with LESS
//!   (GREATER for reversed-Z), for f32, unorm24, unorm16 and reversed-Z f32: green where the
//!   depth buffer separates them, red where it cannot (z-fighting). Δz ≈ z²/(n·2^N) = 1 cm
//!   predicts unorm16 fails beyond ~8 m and unorm24 and standard f32 beyond ~130 m (seen:
//!   from band 22, 135 m), reversed f32 (Δz ≈ z·2^-23 ≤ 8e-5 m) never (seen: all green).
//! - `fill_rule.png`: a fan and a projected mesh drawn with additive blending; grey = covered
//!   once, any other value would be a fill-rule error (there are none).
//! - `aa_<pattern>.png`: a thin rotated triangle with 1, 4 (D3D), 16 (D3D) samples and the
//!   4×4 super-sampling grid.
//! - `lines_polygons.png`: Bresenham, antialiased wide lines, and a concave polygon with a
//!   hole filled through the CDT.

use std::path::Path;

use anyhow::{Context, Result};
use glam::{DVec2, Vec2, Vec4};
use infographe_math::camera::{perspective_gl, perspective_reversed_z};
use infographe_raster::polygon::{fill_triangulated, snap_rings, triangulate};
use infographe_raster::*;

/// sRGB encoding of a linear value in [0, 1] to a byte.
fn srgb8(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

/// Writes linear RGBA pixels (row 0 at the top) as an sRGB PNG.
fn save(path: &Path, w: u32, h: u32, px: &[Vec4]) -> Result<()> {
    let mut img = image::RgbImage::new(w, h);
    for (i, p) in px.iter().enumerate() {
        img.put_pixel(
            i as u32 % w,
            i as u32 / w,
            image::Rgb([srgb8(p.x), srgb8(p.y), srgb8(p.z)]),
        );
    }
    crate::output::save_png(img, path)
}

type V = (Vec4, [f32; 4]);

fn vs() -> VertexFn<V, impl Fn(&V, &mut [f32]) -> Vec4 + Sync> {
    VertexFn::new(
        &[Interpolation::Perspective; 4],
        |v: &V, out: &mut [f32]| {
            out.copy_from_slice(&v.1);
            v.0
        },
    )
}

fn zfight(out: &Path) -> Result<()> {
    let (w, h) = (320u32, 240u32);
    let n = 0.1f32;
    for (name, format, reversed) in [
        ("f32", DepthFormat::F32, false),
        ("unorm24", DepthFormat::Unorm24, false),
        ("unorm16", DepthFormat::Unorm16, false),
        ("f32_reversed", DepthFormat::F32, true),
    ] {
        let (proj, st) = if reversed {
            let st = PipelineState {
                clip_depth: ClipDepth::ZeroToOne,
                depth: Some(DepthState::reversed()),
                ..PipelineState::default()
            };
            (
                perspective_reversed_z(50.0, w as f32 / h as f32, n, None)?,
                st,
            )
        } else {
            (
                perspective_gl(50.0, w as f32 / h as f32, n, 1000.0)?,
                PipelineState::default(),
            )
        };
        // 30 horizontal bands, band k (top to bottom) at view distance 1.25^k m (1 m … 650 m):
        // a fronto-parallel quad at that distance drawn red, then one 1 cm nearer drawn green.
        let bands = 30;
        let quad = |k: usize, dist: f32, c: Vec4| -> Vec<V> {
            let p = proj * Vec4::new(0.0, 0.0, -dist, 1.0);
            let (y0, y1) = (
                1.0 - 2.0 * k as f32 / bands as f32,
                1.0 - 2.0 * (k + 1) as f32 / bands as f32,
            );
            [(-1.0f32, y0), (1.0, y0), (1.0, y1), (-1.0, y1)]
                .iter()
                .map(|(x, y)| (Vec4::new(x * p.w, y * p.w, p.z, p.w), c.to_array()))
                .collect()
        };
        let mut t = RenderTarget::new(w, h, format)?;
        t.clear_depth(if reversed { 0.0 } else { 1.0 });
        let fs = FragmentFn::new(|f| Some(Vec4::from_slice(f.varyings)));
        let idx = [0, 1, 2, 0, 2, 3];
        for k in 0..bands {
            let d = 1.25f32.powi(k as i32);
            draw(
                &mut t,
                &st,
                &vs(),
                &fs,
                &quad(k, d, Vec4::new(0.8, 0.1, 0.1, 1.0)),
                &idx,
            )?;
            draw(
                &mut t,
                &st,
                &vs(),
                &fs,
                &quad(k, d - 0.01, Vec4::new(0.1, 0.7, 0.1, 1.0)),
                &idx,
            )?;
        }
        save(&out.join(format!("zfight_{name}.png")), w, h, &t.resolve())?;
    }
    Ok(())
}

fn fill_rule(out: &Path) -> Result<()> {
    let (w, h) = (256u32, 256u32);
    let mut t = RenderTarget::new(w, h, DepthFormat::F32)?;
    let st = PipelineState {
        depth: None,
        blend: Some(BlendState::additive()),
        ..PipelineState::default()
    };
    let fs = FragmentFn::new(|_| Some(Vec4::splat(0.5)));
    // A fan of 24 triangles and a projected 8×8 quad mesh with varied w.
    let mut verts: Vec<V> = vec![(Vec4::new(-0.5, 0.0, 0.0, 1.0), [0.0; 4])];
    for k in 0..24 {
        let a = k as f32 * std::f32::consts::TAU / 24.0;
        verts.push((
            Vec4::new(-0.5 + 0.4 * a.cos(), 0.4 * a.sin(), 0.0, 1.0),
            [0.0; 4],
        ));
    }
    let mut idx: Vec<u32> = (0..24).flat_map(|k| [0, 1 + k, 1 + (k + 1) % 24]).collect();
    let base = verts.len() as u32;
    for j in 0..=8 {
        for i in 0..=8 {
            let wv = 0.3 + ((i * 7 + j * 3) % 5) as f32 * 0.6;
            let (x, y) = (
                0.1 + 0.1 * i as f32,
                -0.4 + 0.1 * j as f32 + 0.02 * i as f32,
            );
            verts.push((Vec4::new(x * wv, y * wv, 0.0, wv), [0.0; 4]));
        }
    }
    for j in 0..8 {
        for i in 0..8 {
            let a = base + j * 9 + i;
            idx.extend_from_slice(&[a, a + 1, a + 10, a, a + 10, a + 9]);
        }
    }
    draw(&mut t, &st, &vs(), &fs, &verts, &idx)?;
    save(&out.join("fill_rule.png"), w, h, &t.resolve())
}

fn aa(out: &Path) -> Result<()> {
    let (w, h) = (96u32, 64u32);
    for (name, pattern, per_sample) in [
        ("1x", SamplePattern::Single, false),
        ("msaa4", SamplePattern::Standard(4), false),
        ("msaa16", SamplePattern::Standard(16), false),
        ("ssaa_grid4x4", SamplePattern::Grid(4), true),
    ] {
        let mut t = RenderTarget::with_samples(w, h, DepthFormat::F32, pattern)?;
        t.clear_color(Vec4::ONE);
        let st = PipelineState {
            sample_shading: per_sample,
            ..PipelineState::default()
        };
        let fs = FragmentFn::new(|_| Some(Vec4::new(0.0, 0.0, 0.0, 1.0)));
        let verts: Vec<V> = [(-0.9f32, -0.8f32), (0.9, -0.3), (-0.7, 0.9)]
            .iter()
            .map(|(x, y)| (Vec4::new(*x, *y, 0.0, 1.0), [0.0; 4]))
            .collect();
        draw(&mut t, &st, &vs(), &fs, &verts, &[0, 1, 2])?;
        save(&out.join(format!("aa_{name}.png")), w, h, &t.resolve())?;
    }
    Ok(())
}

fn lines_polygons(out: &Path) -> Result<()> {
    let (w, h) = (256usize, 128usize);
    let mut px = vec![Vec4::ONE; w * h];
    let mut put = |x: i32, y: i32, c: Vec4, a: f32| {
        if (0..w as i32).contains(&x) && (0..h as i32).contains(&y) {
            let p = &mut px[y as usize * w + x as usize];
            *p = c * a + *p * (1.0 - a);
        }
    };
    for k in 0..12 {
        let a = k as f32 * std::f32::consts::PI / 12.0;
        let (x1, y1) = (40 + (35.0 * a.cos()) as i32, 64 - (35.0 * a.sin()) as i32);
        line::bresenham(40, 64, x1, y1, &mut |x, y| {
            put(x, y, Vec4::new(0.1, 0.1, 0.6, 1.0), 1.0)
        });
    }
    for (k, width) in [0.7f32, 1.5, 3.0, 6.0].iter().enumerate() {
        let y = 20.0 + 28.0 * k as f32;
        line::wide_line(
            Vec2::new(90.0, y),
            Vec2::new(150.0, y + 15.0),
            *width,
            true,
            &mut |x, y, c| put(x, y, Vec4::new(0.6, 0.1, 0.1, 1.0), c),
        );
    }
    let star: Vec<DVec2> = (0..14)
        .map(|i| {
            let r = if i % 2 == 0 { 55.0 } else { 25.0 };
            let a = i as f64 * std::f64::consts::PI / 7.0;
            DVec2::new(200.0 + r * a.cos(), 64.0 + r * a.sin())
        })
        .collect();
    let hole: Vec<DVec2> = (0..6)
        .map(|i| {
            let a = -(i as f64) * std::f64::consts::PI / 3.0;
            DVec2::new(200.0 + 12.0 * a.cos(), 64.0 + 12.0 * a.sin())
        })
        .collect();
    let rings = snap_rings(&[star, hole])?;
    let tris = triangulate(&rings)?;
    let rect = PixelRect {
        x0: 0,
        y0: 0,
        x1: w as i32 - 1,
        y1: h as i32 - 1,
    };
    let (mask, _) = fill_triangulated(&tris, rect);
    for (i, m) in mask.iter().enumerate() {
        if *m {
            put(
                (i % w) as i32,
                (i / w) as i32,
                Vec4::new(0.1, 0.5, 0.2, 1.0),
                1.0,
            );
        }
    }
    save(&out.join("lines_polygons.png"), w as u32, h as u32, &px)
}

/// Writes every picture into `out_dir` (created if missing).
pub fn run(out_dir: &Path) -> Result<()> {
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    zfight(out_dir)?;
    fill_rule(out_dir)?;
    aa(out_dir)?;
    lines_polygons(out_dir)
}
