//! `cargo xtask gradients [--out DIR]`: writes one gradient-strip PNG per colour
//! interpolation space (linear RGB, sRGB-encoded, CIELAB, Oklab), plus a stacked
//! comparison, so the differences the course's "L'interpolation" slide talks about can be
//! seen. The pixels come from `infographe_color::interpolate`; each band carries a small
//! label (the colour pair or the space) in the 5×7 bitmap font of the Runge picture, on a
//! white plate at its left end. Only this file does I/O.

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

/// Label scale: 5×7 glyphs drawn 2× (14 px tall, inside a 32 px band).
const LABEL_SCALE: usize = 2;

/// Draws `text` on a white plate at the top-left of the band starting at row `band_top` of
/// an 8-bit sRGB buffer (ink black). Characters missing from the font leave a blank cell.
fn label(buffer: &mut PixelBuffer, band_top: u32, text: &str) {
    let width = buffer.width as usize;
    let (x0, y0) = (4usize, band_top as usize + 4);
    let (w, h) = (
        crate::runge::text_width(text, LABEL_SCALE) + 6,
        7 * LABEL_SCALE + 6,
    );
    let mut put = |x: usize, y: usize, v: u8| {
        if x < width && y < buffer.height as usize {
            let i = 3 * (y * width + x);
            buffer.data[i..i + 3].fill(v);
        }
    };
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            put(x, y, 255);
        }
    }
    for (k, ch) in text.chars().enumerate() {
        let Some(rows) = crate::runge::glyph(ch) else {
            continue;
        };
        let cx = x0 + 3 + 6 * LABEL_SCALE * k;
        for (r, row) in rows.iter().enumerate() {
            for (c, bit) in row.bytes().enumerate() {
                if bit == b'#' {
                    for dy in 0..LABEL_SCALE {
                        for dx in 0..LABEL_SCALE {
                            put(cx + c * LABEL_SCALE + dx, y0 + 3 + r * LABEL_SCALE + dy, 0);
                        }
                    }
                }
            }
        }
    }
}

/// The labelled strip of one space: the colour pairs stacked, one band each.
fn space_strip(space: Space) -> Result<PixelBuffer> {
    let mut data = Vec::new();
    for (_, a, b) in PAIRS {
        data.extend(gradient_strip(a, b, WIDTH, BAND, space)?.data);
    }
    let mut buffer = PixelBuffer {
        width: WIDTH,
        height: BAND * PAIRS.len() as u32,
        data,
    };
    for (k, (name, _, _)) in PAIRS.iter().enumerate() {
        label(&mut buffer, BAND * k as u32, name);
    }
    Ok(buffer)
}

/// The labelled comparison of one pair: the four spaces stacked.
fn comparison(a: Rgb, b: Rgb) -> Result<PixelBuffer> {
    let mut buffer = gradient_comparison(a, b, WIDTH, BAND)?;
    for (k, space) in Space::ALL.iter().enumerate() {
        label(&mut buffer, BAND * k as u32, space.name());
    }
    Ok(buffer)
}

fn save(buffer: PixelBuffer, path: &Path) -> Result<()> {
    let img = image::RgbImage::from_raw(buffer.width, buffer.height, buffer.data)
        .context("pixel buffer size does not match its dimensions")?;
    crate::output::save_png(img, path)
}

/// Writes `gradient_<space>.png` for every space (the four colour pairs stacked, one band
/// each) and `gradient_comparison_<pair>.png` (the four spaces stacked, one pair) into
/// `out_dir`, creating it if needed.
pub fn run(out_dir: &Path) -> Result<()> {
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    for space in Space::ALL {
        save(
            space_strip(space)?,
            &out_dir.join(format!("gradient_{}.png", space.name())),
        )?;
    }
    for (name, a, b) in PAIRS {
        save(
            comparison(a, b)?,
            &out_dir.join(format!("gradient_comparison_{name}.png")),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pixel at (x, y) of an 8-bit RGB buffer.
    fn px(b: &PixelBuffer, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * b.width as usize + x);
        [b.data[i], b.data[i + 1], b.data[i + 2]]
    }

    #[test]
    fn every_band_is_labelled_and_the_gradient_is_kept() {
        // Every label character has a glyph.
        for text in PAIRS
            .iter()
            .map(|p| p.0)
            .chain(Space::ALL.iter().map(|s| s.name()))
        {
            assert!(
                text.chars().all(|c| crate::runge::glyph(c).is_some()),
                "{text}"
            );
        }
        let strip = space_strip(Space::Oklab).unwrap();
        let plain = gradient_strip(PAIRS[0].1, PAIRS[0].2, WIDTH, BAND, Space::Oklab).unwrap();
        for (k, (name, _, _)) in PAIRS.iter().enumerate() {
            let top = BAND as usize * k;
            let w = crate::runge::text_width(name, LABEL_SCALE) + 6;
            // Inside the plate: white background and black ink, both present.
            let plate: Vec<[u8; 3]> = (top + 4..top + 24)
                .flat_map(|y| (4..4 + w).map(move |x| (x, y)))
                .map(|(x, y)| px(&strip, x, y))
                .collect();
            assert!(
                plate.contains(&[255; 3]) && plate.contains(&[0; 3]),
                "band {k}"
            );
        }
        // Right of the plates the gradient is untouched (compare band 0 with the bare strip).
        for x in [300, 400, 511] {
            assert_eq!(px(&strip, x, 10), px(&plain, x, 10));
        }
        let cmp = comparison(PAIRS[0].1, PAIRS[0].2).unwrap();
        assert_eq!((cmp.width, cmp.height), (WIDTH, 4 * BAND));
        assert_eq!(px(&cmp, 5, 5), [255; 3]);
    }
}
