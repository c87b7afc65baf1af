//! `cargo xtask gradients [--out DIR]`: writes one gradient-strip PNG per colour
//! interpolation space (linear RGB, sRGB-encoded, CIELAB, Oklab), plus a stacked
//! comparison, so the differences the course's "L'interpolation" slide talks about can be
//! seen. The pixels come from `infographe_color::interpolate`; only this file does I/O.

use std::path::Path;

use anyhow::{Context, Result};
use infographe_color::interpolate::{PixelBuffer, Space, gradient_comparison, gradient_strip};
use infographe_color::rgb::Rgb;

/// Strip width in pixels.
const WIDTH: u32 = 512;
/// Height of each colour pair's band.
const BAND: u32 = 32;

/// The colour pairs shown, top to bottom (linear sRGB): the classic hard cases.
const PAIRS: [(&str, Rgb, Rgb); 4] = [
    (
        "red-green",
        Rgb::new(1.0, 0.0, 0.0),
        Rgb::new(0.0, 1.0, 0.0),
    ),
    (
        "blue-yellow",
        Rgb::new(0.0, 0.0, 1.0),
        Rgb::new(1.0, 1.0, 0.0),
    ),
    (
        "black-white",
        Rgb::new(0.0, 0.0, 0.0),
        Rgb::new(1.0, 1.0, 1.0),
    ),
    (
        "blue-white",
        Rgb::new(0.0, 0.0, 1.0),
        Rgb::new(1.0, 1.0, 1.0),
    ),
];

fn save(buffer: PixelBuffer, path: &Path) -> Result<()> {
    let img = image::RgbImage::from_raw(buffer.width, buffer.height, buffer.data)
        .context("pixel buffer size does not match its dimensions")?;
    img.save(path)
        .with_context(|| format!("writing {}", path.display()))
}

/// Writes `gradient_<space>.png` for every space (the four colour pairs stacked, one band
/// each) and `gradient_comparison_<pair>.png` (the four spaces stacked, one pair) into
/// `out_dir`, creating it if needed.
pub fn run(out_dir: &Path) -> Result<()> {
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    for space in Space::ALL {
        let mut data = Vec::new();
        for (_, a, b) in PAIRS {
            data.extend(gradient_strip(a, b, WIDTH, BAND, space)?.data);
        }
        let height = BAND * PAIRS.len() as u32;
        save(
            PixelBuffer {
                width: WIDTH,
                height,
                data,
            },
            &out_dir.join(format!("gradient_{}.png", space.name())),
        )?;
    }
    for (name, a, b) in PAIRS {
        save(
            gradient_comparison(a, b, WIDTH, BAND)?,
            &out_dir.join(format!("gradient_comparison_{name}.png")),
        )?;
    }
    Ok(())
}
