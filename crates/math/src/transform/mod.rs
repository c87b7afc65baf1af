//! (work in progress) The `Transform` expression type.

/// Placeholder until the expression type lands.
#[derive(Debug, Clone, PartialEq)]
pub enum Transform {
    /// The identity.
    Identity,
}

/// Errors of transform construction, parsing and inversion.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransformError {
    /// Placeholder.
    #[error("singular")]
    Singular,
}
