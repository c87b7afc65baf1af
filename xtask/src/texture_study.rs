//! `cargo xtask texture-study [--out DIR]`: the texture filters' time-vs-error study.
//!
//! Renders the grazing checkerboard plane of `infographe_texture::study` through each filter
//! (nearest, bilinear, trilinear, anisotropic ×16, EWA ×16), measures the time per lookup
//! (single thread, median of several frames) and the RMSE against the 256-sample box and
//! Gaussian footprint references, prints the table, and writes the renders, the references
//! and a log–log time-vs-error plot (`texture_study_plot.png`) to DIR.

use anyhow::{Context, Result};
use infographe_texture::study::{self, GrazingPlane, PixelFilter};
use std::path::Path;
use std::time::Instant;

/// Image size of the study (pixels).
const WIDTH: usize = 320;
const HEIGHT: usize = 240;
/// Frames timed per filter (the median is reported).
const FRAMES: usize = 5;

/// One row of the table.
struct Row {
    name: &'static str,
    ns_per_lookup: f64,
    rmse_box: f64,
    rmse_gauss: f64,
}

/// Runs the study, prints the table and writes the PNGs into `out_dir`.
pub fn run(out_dir: &Path) -> Result<()> {
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let scene = GrazingPlane::new(WIDTH, HEIGHT);
    let tex = study::study_texture()?;
    eprintln!("references: 256 samples per pixel, {WIDTH}×{HEIGHT} …");
    let ref_box = study::reference(&scene, &tex, 16, PixelFilter::Box);
    let ref_gauss = study::reference(&scene, &tex, 16, PixelFilter::Gaussian);
    save(
        out_dir,
        "texture_study_reference_box.png",
        &study::encode_srgb8(&ref_box),
    )?;
    save(
        out_dir,
        "texture_study_reference_gaussian.png",
        &study::encode_srgb8(&ref_gauss),
    )?;

    let fp = study::footprints(&scene);
    let mut rows = Vec::new();
    for (name, sampler) in study::filters() {
        // Warm-up frame: builds the lazy mip pyramid outside the timed frames.
        let img = study::render_footprints(&fp, &tex, &sampler);
        let mut times = Vec::with_capacity(FRAMES);
        for _ in 0..FRAMES {
            let t0 = Instant::now();
            let frame = study::render_footprints(&fp, &tex, &sampler);
            times.push(t0.elapsed().as_secs_f64());
            std::hint::black_box(frame);
        }
        times.sort_by(f64::total_cmp);
        let median = times[FRAMES / 2];
        rows.push(Row {
            name,
            ns_per_lookup: median * 1e9 / (WIDTH * HEIGHT) as f64,
            rmse_box: study::rmse(&img, &ref_box),
            rmse_gauss: study::rmse(&img, &ref_gauss),
        });
        let file = format!(
            "texture_study_{}.png",
            name.replace(' ', "_").to_lowercase()
        );
        save(out_dir, &file, &study::encode_srgb8(&img))?;
    }

    println!(
        "Texture filters on a grazing checkerboard plane ({WIDTH}×{HEIGHT}, 512² texture, 16-texel checks)"
    );
    println!("reference: 16×16 = 256 trilinear sub-samples per pixel; RMSE over linear RGB\n");
    println!(
        "| filter | ns / lookup | RMSE vs box footprint | RMSE vs Gaussian footprint | plot colour |"
    );
    println!("|---|---:|---:|---:|---|");
    for (k, r) in rows.iter().enumerate() {
        println!(
            "| {} | {:.1} | {:.4} | {:.4} | {} |",
            r.name,
            r.ns_per_lookup,
            r.rmse_box,
            r.rmse_gauss,
            COLOUR_NAMES[k % COLOUR_NAMES.len()]
        );
    }
    let plot = plot(&rows);
    save_rgb(out_dir, "texture_study_plot.png", &plot, PLOT_W, PLOT_H)?;
    println!(
        "\nplot: {} (log10 time per lookup → x, log10 RMSE → y; filled squares: box footprint, hollow: Gaussian)",
        out_dir.join("texture_study_plot.png").display()
    );
    Ok(())
}

fn save(dir: &Path, name: &str, rgb: &[u8]) -> Result<()> {
    save_rgb(dir, name, rgb, WIDTH, HEIGHT)
}

fn save_rgb(dir: &Path, name: &str, rgb: &[u8], w: usize, h: usize) -> Result<()> {
    let path = dir.join(name);
    let img = image::RgbImage::from_raw(w as u32, h as u32, rgb.to_vec()).with_context(|| {
        format!(
            "{}: pixel buffer size does not match {w}×{h}",
            path.display()
        )
    })?;
    crate::output::save_png(img, &path)
}

const PLOT_W: usize = 640;
const PLOT_H: usize = 480;
const MARGIN: usize = 48;
const COLOURS: [[u8; 3]; 5] = [
    [220, 50, 47],
    [38, 139, 210],
    [133, 153, 0],
    [211, 54, 130],
    [181, 137, 0],
];
const COLOUR_NAMES: [&str; 5] = ["red", "blue", "green", "magenta", "ochre"];

/// A log–log scatter plot: decade grid lines, one colour per filter, squares per reference.
fn plot(rows: &[Row]) -> Vec<u8> {
    let mut px = vec![255u8; PLOT_W * PLOT_H * 3];
    let put = |x: i64, y: i64, c: [u8; 3], px: &mut Vec<u8>| {
        if (0..PLOT_W as i64).contains(&x) && (0..PLOT_H as i64).contains(&y) {
            let k = (y as usize * PLOT_W + x as usize) * 3;
            px[k..k + 3].copy_from_slice(&c);
        }
    };
    let lx: Vec<f64> = rows
        .iter()
        .map(|r| r.ns_per_lookup.max(1e-3).log10())
        .collect();
    let ly: Vec<f64> = rows
        .iter()
        .flat_map(|r| [r.rmse_box, r.rmse_gauss])
        .map(|e| e.max(1e-6).log10())
        .collect();
    let (x0, x1) = (
        lx.iter().copied().fold(f64::MAX, f64::min).floor(),
        lx.iter().copied().fold(f64::MIN, f64::max).ceil(),
    );
    let (y0, y1) = (
        ly.iter().copied().fold(f64::MAX, f64::min).floor(),
        ly.iter().copied().fold(f64::MIN, f64::max).ceil(),
    );
    let (x1, y1) = (x1.max(x0 + 1.0), y1.max(y0 + 1.0));
    let to_px = |lx: f64, ly: f64| {
        let fx = (lx - x0) / (x1 - x0);
        let fy = (ly - y0) / (y1 - y0);
        (
            (MARGIN as f64 + fx * (PLOT_W - 2 * MARGIN) as f64).round() as i64,
            ((PLOT_H - MARGIN) as f64 - fy * (PLOT_H - 2 * MARGIN) as f64).round() as i64,
        )
    };
    // Decade grid (grey) and the axes (black).
    let grey = [210, 210, 210];
    let mut d = x0;
    while d <= x1 + 1e-9 {
        let (x, _) = to_px(d, y0);
        for y in MARGIN as i64..=(PLOT_H - MARGIN) as i64 {
            put(x, y, grey, &mut px);
        }
        d += 1.0;
    }
    let mut d = y0;
    while d <= y1 + 1e-9 {
        let (_, y) = to_px(x0, d);
        for x in MARGIN as i64..=(PLOT_W - MARGIN) as i64 {
            put(x, y, grey, &mut px);
        }
        d += 1.0;
    }
    let (ax, ay) = to_px(x0, y0);
    for x in ax..=(PLOT_W - MARGIN) as i64 {
        put(x, ay, [0, 0, 0], &mut px);
    }
    for y in MARGIN as i64..=ay {
        put(ax, y, [0, 0, 0], &mut px);
    }
    for (k, r) in rows.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        let lt = r.ns_per_lookup.max(1e-3).log10();
        for (err, filled) in [(r.rmse_box, true), (r.rmse_gauss, false)] {
            let (cx, cy) = to_px(lt, err.max(1e-6).log10());
            for dy in -5i64..=5 {
                for dx in -5i64..=5 {
                    if filled || dx.abs() == 5 || dy.abs() == 5 || dx.abs() == 4 || dy.abs() == 4 {
                        put(cx + dx, cy + dy, c, &mut px);
                    }
                }
            }
        }
    }
    px
}
