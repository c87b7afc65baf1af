//! The value types curves interpolate: scalars, points, colours.
//!
//! [`Vector`] is the small inner-product-space interface every method needs: add, subtract,
//! scale by an `f64`, dot product (for distances and arc length). Parameters and nodes stay
//! `f64` whatever the value type, so the accuracy paths are f64 even for `f32` colours.

use glam::{DVec2, DVec3, DVec4, Vec2, Vec3, Vec3A, Vec4};

/// A value that can be interpolated: an element of a real inner-product space.
///
/// Implemented for `f32`, `f64`, glam's `Vec2/3/3A/4` and `DVec2/3/4`, and `[f32; N]`,
/// `[f64; N]` (colours). `f32` types compute in `f32` and convert the `f64` weights once.
pub trait Vector: Copy + core::fmt::Debug + PartialEq {
    /// The additive identity.
    fn zero() -> Self;
    /// `self + rhs`.
    fn plus(self, rhs: Self) -> Self;
    /// `self − rhs`.
    fn minus(self, rhs: Self) -> Self;
    /// `s · self`.
    fn scaled(self, s: f64) -> Self;
    /// `self / d`, a true division per component (one rounding, and no overflow of `1/d`
    /// when `d` is subnormal).
    fn div_by(self, d: f64) -> Self;
    /// The Euclidean inner product, in f64.
    fn dot(self, rhs: Self) -> f64;
    /// True when every component is finite.
    fn is_finite_value(self) -> bool;
    /// The Euclidean norm, in f64.
    fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// `self + s · rhs` (an axpy), the inner step of most evaluations.
    fn plus_scaled(self, rhs: Self, s: f64) -> Self {
        self.plus(rhs.scaled(s))
    }
    /// Linear interpolation `(1 − t)·self + t·rhs`, the course's `c(t)`.
    fn lerp(self, rhs: Self, t: f64) -> Self {
        self.scaled(1.0 - t).plus(rhs.scaled(t))
    }
}

impl Vector for f64 {
    fn zero() -> Self {
        0.0
    }
    fn plus(self, rhs: Self) -> Self {
        self + rhs
    }
    fn minus(self, rhs: Self) -> Self {
        self - rhs
    }
    fn scaled(self, s: f64) -> Self {
        self * s
    }
    fn div_by(self, d: f64) -> Self {
        self / d
    }
    fn dot(self, rhs: Self) -> f64 {
        self * rhs
    }
    fn is_finite_value(self) -> bool {
        self.is_finite()
    }
    fn norm(self) -> f64 {
        self.abs()
    }
}

impl Vector for f32 {
    fn zero() -> Self {
        0.0
    }
    fn plus(self, rhs: Self) -> Self {
        self + rhs
    }
    fn minus(self, rhs: Self) -> Self {
        self - rhs
    }
    fn scaled(self, s: f64) -> Self {
        self * s as f32
    }
    fn div_by(self, d: f64) -> Self {
        (f64::from(self) / d) as f32
    }
    fn dot(self, rhs: Self) -> f64 {
        f64::from(self) * f64::from(rhs)
    }
    fn is_finite_value(self) -> bool {
        self.is_finite()
    }
    fn norm(self) -> f64 {
        f64::from(self.abs())
    }
}

macro_rules! glam_vector {
    ($t:ty, $s:ty) => {
        impl Vector for $t {
            fn zero() -> Self {
                <$t>::ZERO
            }
            fn plus(self, rhs: Self) -> Self {
                self + rhs
            }
            fn minus(self, rhs: Self) -> Self {
                self - rhs
            }
            fn scaled(self, s: f64) -> Self {
                self * (s as $s)
            }
            fn div_by(self, d: f64) -> Self {
                self / (d as $s)
            }
            fn dot(self, rhs: Self) -> f64 {
                f64::from(<$t>::dot(self, rhs))
            }
            fn is_finite_value(self) -> bool {
                self.is_finite()
            }
        }
    };
}

glam_vector!(Vec2, f32);
glam_vector!(Vec3, f32);
glam_vector!(Vec3A, f32);
glam_vector!(Vec4, f32);
glam_vector!(DVec2, f64);
glam_vector!(DVec3, f64);
glam_vector!(DVec4, f64);

macro_rules! array_vector {
    ($s:ty) => {
        impl<const N: usize> Vector for [$s; N] {
            fn zero() -> Self {
                [0.0; N]
            }
            fn plus(self, rhs: Self) -> Self {
                core::array::from_fn(|i| self[i] + rhs[i])
            }
            fn minus(self, rhs: Self) -> Self {
                core::array::from_fn(|i| self[i] - rhs[i])
            }
            fn scaled(self, s: f64) -> Self {
                core::array::from_fn(|i| self[i] * (s as $s))
            }
            fn div_by(self, d: f64) -> Self {
                core::array::from_fn(|i| self[i] / (d as $s))
            }
            fn dot(self, rhs: Self) -> f64 {
                self.iter()
                    .zip(rhs.iter())
                    .map(|(a, b)| f64::from(*a) * f64::from(*b))
                    .sum()
            }
            fn is_finite_value(self) -> bool {
                self.iter().all(|c| c.is_finite())
            }
        }
    };
}

array_vector!(f32);
array_vector!(f64);

#[cfg(test)]
mod tests {
    use super::*;

    fn check_axioms<V: Vector>(a: V, b: V) {
        assert_eq!(a.plus(V::zero()), a);
        assert_eq!(a.minus(a), V::zero());
        assert_eq!(a.lerp(b, 0.0), a);
        assert_eq!(a.lerp(b, 1.0), b);
        assert_eq!(a.plus(b), b.plus(a));
    }

    #[test]
    fn vector_axioms_hold_for_every_impl() {
        check_axioms(1.5f64, -2.0);
        check_axioms(1.5f32, -2.0);
        check_axioms(DVec2::new(1.0, 2.0), DVec2::new(-3.0, 0.5));
        check_axioms(DVec3::new(1.0, 2.0, 3.0), DVec3::new(-3.0, 0.5, 4.0));
        check_axioms(Vec3::new(1.0, 2.0, 3.0), Vec3::new(-3.0, 0.5, 4.0));
        check_axioms([0.25f32, 0.5, 1.0], [1.0f32, 0.0, 0.5]);
        check_axioms([0.25f64, 0.5], [1.0f64, 0.0]);
    }

    #[test]
    fn vector_norm_is_euclidean() {
        assert_eq!(DVec2::new(3.0, 4.0).norm(), 5.0);
        assert_eq!([3.0f64, 4.0].norm(), 5.0);
        assert_eq!((-2.0f64).norm(), 2.0);
        assert!(!DVec2::new(f64::NAN, 0.0).is_finite_value());
        assert!(![0.0f32, f32::INFINITY].is_finite_value());
    }
}
