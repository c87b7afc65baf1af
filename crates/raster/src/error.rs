//! The crate's error type.

/// Errors of the rasterization pipeline: invalid inputs that the pipeline refuses instead of
/// guessing. Degenerate *geometry* (NaN positions, zero-area or off-screen triangles) is not an
/// error: such triangles are dropped and counted in [`DrawStats`](crate::DrawStats).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RasterError {
    /// A render target dimension or its total sample count is beyond the supported limits.
    #[error("render target {width}x{height} is too large")]
    TargetTooLarge {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// A sample pattern that cannot be built.
    #[error("invalid sample pattern: {0}")]
    InvalidSamplePattern(&'static str),
    /// An index refers past the end of the vertex array.
    #[error("index {index} out of range for {len} vertices")]
    IndexOutOfRange {
        /// The offending index.
        index: u32,
        /// The number of vertices.
        len: usize,
    },
    /// The index count is not a multiple of 3.
    #[error("index count {0} is not a multiple of 3")]
    IndexCount(usize),
    /// The vertex shader declares more varyings than supported.
    #[error("{0} varyings declared, at most {max} supported", max = crate::shader::MAX_VARYINGS)]
    TooManyVaryings(usize),
    /// The viewport is not finite or has a negative size.
    #[error("invalid viewport: {0}")]
    InvalidViewport(&'static str),
}
