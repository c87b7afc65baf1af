//! Typed errors of the texture crate. Every error about image data names where the data came
//! from (a file path, or `<memory>` for images built in code) so that a scene with fifty
//! textures says which one is wrong.

use std::path::PathBuf;

/// Where texels came from: a file, or an in-memory buffer built by code.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Decoded from this file.
    File(PathBuf),
    /// Built in memory (procedural, converted, or passed by the caller).
    Memory,
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::File(p) => write!(f, "{}", p.display()),
            Origin::Memory => write!(f, "<memory>"),
        }
    }
}

/// Errors of image loading, texture construction and cube-map building.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    /// The file could not be opened or read.
    #[error("{origin}: cannot read: {source}")]
    Io {
        /// The file.
        origin: Origin,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The file is not PNG, JPEG or OpenEXR (by content, then by extension).
    #[error("{origin}: unsupported image format ({detail}); expected PNG, JPEG or OpenEXR")]
    UnsupportedFormat {
        /// The file.
        origin: Origin,
        /// What was found instead.
        detail: String,
    },
    /// The decoder rejected the file (corrupt or truncated data).
    #[error("{origin}: cannot decode: {detail}")]
    Decode {
        /// The file.
        origin: Origin,
        /// The decoder's message.
        detail: String,
    },
    /// Width or height is zero.
    #[error("{origin}: zero-size image ({width}×{height})")]
    ZeroSize {
        /// The data's origin.
        origin: Origin,
        /// Width in texels.
        width: usize,
        /// Height in texels.
        height: usize,
    },
    /// The image is larger than the sampler's 32-bit texel arithmetic supports
    /// ([`crate::texture::MAX_SIDE`] per side, [`crate::texture::MAX_TEXELS`] in all), or the
    /// system refused the allocation.
    #[error(
        "{origin}: image too large ({width}×{height}); at most 2^24 texels per side and 2^31 \
         texels in all (or the allocation was refused)"
    )]
    TooLarge {
        /// The data's origin.
        origin: Origin,
        /// Width in texels.
        width: usize,
        /// Height in texels.
        height: usize,
    },
    /// A texel is NaN or infinite (filtering would spread it over whole mip levels).
    #[error("{origin}: non-finite texel {value} at ({x}, {y}) channel {channel}")]
    NonFiniteTexel {
        /// The data's origin.
        origin: Origin,
        /// Column.
        x: usize,
        /// Row (0 = first row of the file, the top).
        y: usize,
        /// Channel index.
        channel: usize,
        /// The offending value.
        value: f32,
    },
    /// The data has the wrong number of channels or the wrong length for its size.
    #[error("{origin}: wrong channel count: expected {expected}, found {found}")]
    ChannelCount {
        /// The data's origin.
        origin: Origin,
        /// What was asked for (channels, or values for a raw buffer).
        expected: usize,
        /// What the data has.
        found: usize,
    },
    /// Cube-map faces must be square and all of the same size.
    #[error("cube map face {face}: {width}×{height}, expected {expected}×{expected}")]
    CubeFaceSize {
        /// The face index (0..6 in the GL order +X, −X, +Y, −Y, +Z, −Z).
        face: usize,
        /// Its width.
        width: usize,
        /// Its height.
        height: usize,
        /// The common size.
        expected: usize,
    },
    /// A parameter is out of its documented range.
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
}
