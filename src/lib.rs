//! # infographe
//!
//! The facade of the workspace: one dependency that re-exports every topic crate under the
//! course's chapter names.

pub use infographe_math as math;
