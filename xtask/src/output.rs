//! Writing result files without ever leaving a half-written one.
//!
//! Every picture the xtask writes goes through [`save_png`]: the image is encoded into a
//! temporary file beside the target and renamed over it only once complete, so an interrupted
//! or failed run leaves either the previous file or none — never a truncated PNG that another
//! tool would choke on. (A rename within one directory is atomic on POSIX file systems.)

use anyhow::{Context, Result};
use std::path::Path;

/// Encodes `img` as PNG at `path`, atomically (see the module docs).
pub fn save_png(img: impl Into<image::DynamicImage>, path: &Path) -> Result<()> {
    let img: image::DynamicImage = img.into();
    let file_name = path
        .file_name()
        .with_context(|| format!("{} has no file name", path.display()))?;
    let tmp = path.with_file_name(format!(".{}.partial", file_name.to_string_lossy()));
    let written = img
        .save_with_format(&tmp, image::ImageFormat::Png)
        .with_context(|| format!("writing {}", path.display()))
        .and_then(|()| {
            std::fs::rename(&tmp, path)
                .with_context(|| format!("moving the finished {} into place", path.display()))
        });
    if written.is_err() {
        // Best effort: the partial file is ours and useless.
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn save_png_leaves_no_partial_file() {
        let dir = std::env::temp_dir().join(format!("infographe-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.png");
        save_png(
            image::RgbImage::from_pixel(3, 2, image::Rgb([1, 2, 3])),
            &path,
        )
        .unwrap();
        let back = image::open(&path).unwrap().to_rgb8();
        assert_eq!(
            (back.width(), back.height(), back.get_pixel(2, 1).0),
            (3, 2, [1, 2, 3])
        );
        assert!(!dir.join(".a.png.partial").exists());
        // A target inside a missing folder fails cleanly and leaves nothing behind.
        let bad = dir.join("missing").join("b.png");
        assert!(save_png(image::RgbImage::new(1, 1), &bad).is_err());
        assert!(!dir.join("missing").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
