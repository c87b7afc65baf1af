//! The texel types a texture stores: four-channel linear RGBA (`glam::Vec4`) or one channel
//! (`f32`, e.g. height maps). Filtering runs in the stored type and converts at the end.

use glam::Vec4;
use std::ops::{Add, Mul};

/// A storable, filterable texel.
pub trait Texel:
    Copy + Send + Sync + std::fmt::Debug + 'static + Add<Output = Self> + Mul<f32, Output = Self>
{
    /// The zero texel (start of a weighted sum).
    const ZERO: Self;
    /// As RGBA; one channel reads as `(r, 0, 0, 1)` like a GL `RED` texture.
    fn to_vec4(self) -> Vec4;
    /// From RGBA (the border colour); one channel keeps red.
    fn from_vec4(v: Vec4) -> Self;
}

impl Texel for f32 {
    const ZERO: Self = 0.0;
    #[inline]
    fn to_vec4(self) -> Vec4 {
        Vec4::new(self, 0.0, 0.0, 1.0)
    }
    #[inline]
    fn from_vec4(v: Vec4) -> Self {
        v.x
    }
}

impl Texel for Vec4 {
    const ZERO: Self = Vec4::ZERO;
    #[inline]
    fn to_vec4(self) -> Vec4 {
        self
    }
    #[inline]
    fn from_vec4(v: Vec4) -> Self {
        v
    }
}
