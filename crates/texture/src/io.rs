//! Image decoding, the crate's only file I/O: PNG and JPEG through `image`, OpenEXR through
//! `exr`. The format is recognised by content (magic bytes), not by extension.
//!
//! - 8-bit and 16-bit PNG/JPEG colour channels are decoded from sRGB to linear **before**
//!   any filtering (a 256-entry LUT built from `infographe_color::rgb::srgb_decode_f32` for
//!   8 bits, the function itself for 16), unless [`ColorSpace::Linear`] is asked for (normal
//!   maps, height maps, masks). Alpha is always linear.
//! - With [`LoadOptions::keep_8bit`], 8-bit RGBA files keep their bytes (an 8-bit texture,
//!   decoded by the same rule at lookup time; see [`crate::texel`]).
//! - EXR is linear by definition; [`ColorSpace`] is ignored for it.
//! - Rows are flipped so that texel row 0 is the bottom of the picture (`t = 0`).
//! - Every error names the file.

use crate::error::{Origin, TextureError};
use crate::texture::Texture2D;
use glam::Vec4;
use std::path::Path;

/// The transfer function of stored 8/16-bit colour channels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorSpace {
    /// sRGB-encoded colour (photographs, albedo maps): decoded to linear on load.
    #[default]
    Srgb,
    /// Already linear data (normal, height, roughness maps): loaded as `code / max`.
    Linear,
}

/// Which storage to load into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Channels {
    /// Four channels; grey expands to `(l, l, l)`, missing alpha is 1.
    #[default]
    Rgba,
    /// One channel; the file must have exactly one colour channel (grey, grey+alpha, or an
    /// EXR with an `R` or `Y` channel).
    R,
}

/// Options of [`load`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct LoadOptions {
    /// Transfer function of 8/16-bit files.
    pub color_space: ColorSpace,
    /// Target storage.
    pub channels: Channels,
    /// Keep 8-bit RGBA files 8-bit (GL `RGBA8` for [`ColorSpace::Linear`], `SRGB8_ALPHA8`
    /// for [`ColorSpace::Srgb`]; see [`Texture2D::from_rgba8`]): a quarter of the memory of
    /// f32 texels, the same lookups on the decoded values. Applies to 8-bit PNG/JPEG with
    /// [`Channels::Rgba`]; 16-bit files, EXR and one-channel loads stay f32.
    pub keep_8bit: bool,
}

/// The 8-bit sRGB → linear table: [`crate::texel::SRGB8_TO_LINEAR`] (the colour crate's f64
/// transfer function rounded once to f32), so that a file loaded to f32 and the same file
/// kept 8-bit hold the same decoded base texels.
pub fn srgb_u8_lut() -> &'static [f32; 256] {
    &crate::texel::SRGB8_TO_LINEAR
}

enum Format {
    Png,
    Jpeg,
    Exr,
}

fn sniff(bytes: &[u8]) -> Option<Format> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some(Format::Png)
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some(Format::Jpeg)
    } else if bytes.starts_with(&[0x76, 0x2F, 0x31, 0x01]) {
        Some(Format::Exr)
    } else {
        None
    }
}

/// Loads a texture with default options (sRGB, RGBA).
pub fn load(path: impl AsRef<Path>) -> Result<Texture2D, TextureError> {
    load_with(path, LoadOptions::default())
}

/// Loads a texture from a PNG, JPEG or OpenEXR file.
pub fn load_with(path: impl AsRef<Path>, opts: LoadOptions) -> Result<Texture2D, TextureError> {
    let path = path.as_ref();
    let origin = Origin::File(path.to_path_buf());
    let bytes = std::fs::read(path).map_err(|source| TextureError::Io {
        origin: origin.clone(),
        source,
    })?;
    decode(origin, &bytes, opts)
}

/// Decodes an in-memory file; `origin` is used in errors.
pub fn decode(origin: Origin, bytes: &[u8], opts: LoadOptions) -> Result<Texture2D, TextureError> {
    match sniff(bytes) {
        Some(Format::Png) => decode_ldr(origin, bytes, image::ImageFormat::Png, opts),
        Some(Format::Jpeg) => decode_ldr(origin, bytes, image::ImageFormat::Jpeg, opts),
        Some(Format::Exr) => decode_exr(origin, bytes, opts),
        None => {
            let ext = match &origin {
                Origin::File(p) => p.extension().map(|e| e.to_string_lossy().into_owned()),
                Origin::Memory => None,
            };
            let head: Vec<String> = bytes.iter().take(4).map(|b| format!("{b:02x}")).collect();
            let detail = match ext {
                Some(e) => format!("extension .{e}, leading bytes [{}]", head.join(" ")),
                None => format!("leading bytes [{}]", head.join(" ")),
            };
            Err(TextureError::UnsupportedFormat { origin, detail })
        }
    }
}

fn flip_rows<T: Copy>(v: &mut [T], w: usize) {
    let h = v.len() / w;
    for j in 0..h / 2 {
        let (a, b) = v.split_at_mut((h - 1 - j) * w);
        a[j * w..(j + 1) * w].swap_with_slice(&mut b[..w]);
    }
}

fn decode_ldr(
    origin: Origin,
    bytes: &[u8],
    format: image::ImageFormat,
    opts: LoadOptions,
) -> Result<Texture2D, TextureError> {
    let img =
        image::load_from_memory_with_format(bytes, format).map_err(|e| TextureError::Decode {
            origin: origin.clone(),
            detail: e.to_string(),
        })?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    if w == 0 || h == 0 {
        return Err(TextureError::ZeroSize {
            origin,
            width: w,
            height: h,
        });
    }
    let colour = img.color();
    let colour_channels = colour.channel_count() as usize - usize::from(colour.has_alpha());
    let sixteen = colour.bytes_per_pixel() / colour.channel_count() >= 2;
    let srgb = opts.color_space == ColorSpace::Srgb;
    let lut = srgb_u8_lut();
    let decode8 = |c: u8| {
        if srgb {
            lut[c as usize]
        } else {
            c as f32 / 255.0
        }
    };
    let decode16 = |c: u16| {
        let v = c as f32 / 65535.0;
        if srgb {
            infographe_color::rgb::srgb_decode_f32(v)
        } else {
            v
        }
    };
    match opts.channels {
        Channels::Rgba => {
            if opts.keep_8bit && !sixteen {
                let mut texels: Vec<[u8; 4]> = img.into_rgba8().pixels().map(|p| p.0).collect();
                flip_rows(&mut texels, w);
                return Texture2D::from_rgba8_with_origin(origin, w, h, texels, opts.color_space);
            }
            let mut texels: Vec<Vec4> = if sixteen {
                img.into_rgba16()
                    .pixels()
                    .map(|p| {
                        Vec4::new(
                            decode16(p[0]),
                            decode16(p[1]),
                            decode16(p[2]),
                            p[3] as f32 / 65535.0,
                        )
                    })
                    .collect()
            } else {
                img.into_rgba8()
                    .pixels()
                    .map(|p| {
                        Vec4::new(
                            decode8(p[0]),
                            decode8(p[1]),
                            decode8(p[2]),
                            p[3] as f32 / 255.0,
                        )
                    })
                    .collect()
            };
            flip_rows(&mut texels, w);
            Texture2D::from_rgba_with_origin(origin, w, h, texels)
        }
        Channels::R => {
            if colour_channels != 1 {
                return Err(TextureError::ChannelCount {
                    origin,
                    expected: 1,
                    found: colour_channels,
                });
            }
            let mut texels: Vec<f32> = if sixteen {
                img.into_luma16().pixels().map(|p| decode16(p[0])).collect()
            } else {
                img.into_luma8().pixels().map(|p| decode8(p[0])).collect()
            };
            flip_rows(&mut texels, w);
            Texture2D::from_r_with_origin(origin, w, h, texels)
        }
    }
}

fn decode_exr(origin: Origin, bytes: &[u8], opts: LoadOptions) -> Result<Texture2D, TextureError> {
    use exr::prelude::*;
    let decode_err = |e: Error| TextureError::Decode {
        origin: origin.clone(),
        detail: e.to_string(),
    };
    type Px<T> = (usize, usize, Vec<T>);
    match opts.channels {
        Channels::Rgba => {
            let img = read()
                .no_deep_data()
                .largest_resolution_level()
                .rgba_channels(
                    |res, _| -> Px<Vec4> {
                        (
                            res.width(),
                            res.height(),
                            vec![Vec4::ZERO; res.width() * res.height()],
                        )
                    },
                    |p: &mut Px<Vec4>, pos, (r, g, b, a): (f32, f32, f32, f32)| {
                        p.2[pos.y() * p.0 + pos.x()] = Vec4::new(r, g, b, a)
                    },
                )
                .first_valid_layer()
                .all_attributes()
                .from_buffered(std::io::Cursor::new(bytes))
                .map_err(decode_err)?;
            let (w, h, mut texels) = img.layer_data.channel_data.pixels;
            if w == 0 || h == 0 {
                return Err(TextureError::ZeroSize {
                    origin,
                    width: w,
                    height: h,
                });
            }
            flip_rows(&mut texels, w);
            Texture2D::from_rgba_with_origin(origin, w, h, texels)
        }
        Channels::R => {
            let mut last_err = None;
            for name in ["R", "Y"] {
                let res = read()
                    .no_deep_data()
                    .largest_resolution_level()
                    .specific_channels()
                    .required(name)
                    .collect_pixels(
                        |res, _| -> Px<f32> {
                            (
                                res.width(),
                                res.height(),
                                vec![0.0; res.width() * res.height()],
                            )
                        },
                        |p: &mut Px<f32>, pos, (r,): (f32,)| p.2[pos.y() * p.0 + pos.x()] = r,
                    )
                    .first_valid_layer()
                    .all_attributes()
                    .from_buffered(std::io::Cursor::new(bytes));
                match res {
                    Ok(img) => {
                        let (w, h, mut texels) = img.layer_data.channel_data.pixels;
                        if w == 0 || h == 0 {
                            return Err(TextureError::ZeroSize {
                                origin,
                                width: w,
                                height: h,
                            });
                        }
                        flip_rows(&mut texels, w);
                        return Texture2D::from_r_with_origin(origin, w, h, texels);
                    }
                    Err(e) => last_err = Some(e),
                }
            }
            Err(TextureError::Decode {
                origin: origin.clone(),
                detail: format!(
                    "one channel asked for, but no R or Y channel: {}",
                    last_err.map_or_else(String::new, |e| e.to_string())
                ),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::TexelFormat;
    use std::path::PathBuf;

    /// A fresh temporary directory for one test (unique per test name and process).
    fn temp_dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("infographe-texture-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn io_srgb_lut_matches_colour_crate() {
        let lut = srgb_u8_lut();
        assert_eq!(lut[0], 0.0);
        assert_eq!(lut[255], 1.0);
        // Code 128 decodes to 0.2158605 (IEC 61966-2-1); f32 pow is within a few ulp.
        assert!((lut[128] - 0.215_860_5).abs() < 1e-6);
    }

    #[test]
    fn io_png_decodes_srgb_to_linear_and_flips() {
        let dir = temp_dir("png");
        let path = dir.join("two_rows.png");
        // Top row code 128 grey, bottom row code 255 with alpha 64.
        let buf: Vec<u8> = vec![
            128, 128, 128, 255, 128, 128, 128, 255, 255, 0, 0, 64, 255, 0, 0, 64,
        ];
        image::save_buffer(&path, &buf, 2, 2, image::ColorType::Rgba8).unwrap();
        let t = load(&path).unwrap();
        assert_eq!((t.width(), t.height(), t.channels()), (2, 2, 4));
        // Row 0 (t = 0) is the file's bottom row.
        assert_eq!(
            t.fetch(0, 0, 0).unwrap(),
            Vec4::new(1.0, 0.0, 0.0, 64.0 / 255.0)
        );
        let top = t.fetch(0, 1, 1).unwrap();
        assert!((top.x - 0.215_860_5).abs() < 1e-6 && top.w == 1.0);
        let lin = load_with(
            &path,
            LoadOptions {
                color_space: ColorSpace::Linear,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(lin.fetch(0, 1, 1).unwrap().x, 128.0 / 255.0);
        // Kept 8-bit: the same bytes, flipped alike, decoded by the 8-bit rule on lookup.
        for (color_space, format) in [
            (ColorSpace::Srgb, TexelFormat::Rgba8Srgb),
            (ColorSpace::Linear, TexelFormat::Rgba8Unorm),
        ] {
            let opts = LoadOptions {
                color_space,
                keep_8bit: true,
                ..Default::default()
            };
            let t8 = load_with(&path, opts).unwrap();
            assert_eq!(t8.format(), format);
            // Base texels as the f32 load decodes them (the one 8-bit decoding rule).
            if color_space == ColorSpace::Srgb {
                assert_eq!(t8.fetch(0, 1, 1), t.fetch(0, 1, 1));
            }
            let texels = vec![[255, 0, 0, 64], [255, 0, 0, 64], [128; 4], [128; 4]];
            let want = Texture2D::from_rgba8(2, 2, texels, color_space).unwrap();
            for (i, j) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let mut expect = want.fetch(0, i, j).unwrap();
                expect.w = if j == 0 { 64.0 / 255.0 } else { 1.0 };
                assert_eq!(
                    t8.fetch(0, i, j).unwrap(),
                    expect,
                    "{color_space:?} ({i}, {j})"
                );
            }
        }
    }

    #[test]
    fn io_grey_png_single_channel_and_wrong_count() {
        let dir = temp_dir("grey");
        let grey = dir.join("h.png");
        image::save_buffer(&grey, &[0u8, 255, 51, 102], 2, 2, image::ColorType::L8).unwrap();
        let opts = LoadOptions {
            color_space: ColorSpace::Linear,
            channels: Channels::R,
            keep_8bit: false,
        };
        let t = load_with(&grey, opts).unwrap();
        assert_eq!(t.channels(), 1);
        assert_eq!(t.fetch(0, 0, 0).unwrap().x, 51.0 / 255.0);
        let rgb = dir.join("c.png");
        image::save_buffer(&rgb, &[0u8; 12], 2, 2, image::ColorType::Rgb8).unwrap();
        let e = load_with(&rgb, opts).unwrap_err();
        assert!(
            matches!(
                e,
                TextureError::ChannelCount {
                    expected: 1,
                    found: 3,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("c.png"), "{e}");
    }

    #[test]
    fn io_jpeg_loads() {
        let dir = temp_dir("jpeg");
        let path = dir.join("flat.jpg");
        image::save_buffer(&path, &[200u8; 8 * 8 * 3], 8, 8, image::ColorType::Rgb8).unwrap();
        let t = load(&path).unwrap();
        // JPEG of a flat colour round-trips to within a code or two (lossy): ±2 codes.
        let expect = srgb_u8_lut()[200];
        let v = t.fetch(0, 3, 3).unwrap().x;
        assert!(
            (v - expect).abs() < srgb_u8_lut()[202] - expect,
            "{v} vs {expect}"
        );
    }

    #[test]
    fn io_exr_rgba_and_single_channel() {
        let dir = temp_dir("exr");
        let path = dir.join("hdr.exr");
        exr::prelude::write_rgb_file(&path, 3, 2, |x, y| (x as f32 * 10.0, y as f32, 0.5f32))
            .unwrap();
        let t = load(&path).unwrap();
        assert_eq!((t.width(), t.height()), (3, 2));
        // HDR values survive untouched (no transfer function); file row 0 is t = 1.
        assert_eq!(t.fetch(0, 2, 1).unwrap(), Vec4::new(20.0, 0.0, 0.5, 1.0));
        let r = load_with(
            &path,
            LoadOptions {
                channels: Channels::R,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(r.fetch(0, 1, 0).unwrap().x, 10.0);
    }

    #[test]
    fn io_bad_input_errors_name_the_file() {
        let dir = temp_dir("bad");
        let missing = dir.join("missing.png");
        let e = load(&missing).unwrap_err();
        assert!(
            matches!(e, TextureError::Io { .. }) && e.to_string().contains("missing.png"),
            "{e}"
        );

        let bmp = dir.join("image.bmp");
        std::fs::write(&bmp, b"BM\x00\x00\x00\x00").unwrap();
        let e = load(&bmp).unwrap_err();
        assert!(matches!(e, TextureError::UnsupportedFormat { .. }), "{e}");
        assert!(
            e.to_string().contains("image.bmp") && e.to_string().contains(".bmp"),
            "{e}"
        );

        // A PNG signature and an IHDR declaring 0×0: rejected by the decoder or by us.
        let zero = dir.join("zero.png");
        let mut png = b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR".to_vec();
        png.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 0, 8, 6, 0, 0, 0]);
        png.extend_from_slice(&[0, 0, 0, 0]);
        std::fs::write(&zero, &png).unwrap();
        let e = load(&zero).unwrap_err();
        assert!(
            matches!(
                e,
                TextureError::Decode { .. } | TextureError::ZeroSize { .. }
            ) && e.to_string().contains("zero.png"),
            "{e}"
        );

        let truncated = dir.join("truncated.png");
        std::fs::write(&truncated, &png[..12]).unwrap();
        let e = load(&truncated).unwrap_err();
        assert!(
            matches!(e, TextureError::Decode { .. }) && e.to_string().contains("truncated.png"),
            "{e}"
        );

        let nan = dir.join("nan.exr");
        exr::prelude::write_rgb_file(&nan, 2, 2, |x, y| {
            (
                if (x, y) == (1, 0) { f32::NAN } else { 0.0 },
                0.0f32,
                0.0f32,
            )
        })
        .unwrap();
        let e = load(&nan).unwrap_err();
        // The NaN is reported at its file position (x = 1, y = 0 = top row).
        assert!(
            matches!(
                e,
                TextureError::NonFiniteTexel {
                    x: 1,
                    y: 0,
                    channel: 0,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("nan.exr"), "{e}");
    }
}
