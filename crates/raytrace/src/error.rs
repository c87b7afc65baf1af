//! The crate's error type: bad user data is reported, never turned into a crash or a NaN pixel.

/// Errors from building shapes, meshes, instances, cameras and renders out of user data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RaytraceError {
    /// A coordinate, radius or matrix entry is NaN or infinite; the payload names the input.
    #[error("non-finite input: {0}")]
    NonFinite(&'static str),
    /// A shape without extent (zero radius, parallel edges, zero normal, empty box).
    #[error("degenerate input: {0}")]
    Degenerate(&'static str),
    /// A mesh index points past the vertex array, or an attribute array has the wrong length.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A transform that cannot be inverted (singular or non-finite).
    #[error("singular or non-finite transform")]
    SingularTransform,
    /// A camera or film parameter out of range.
    #[error("invalid camera: {0}")]
    InvalidCamera(&'static str),
}
