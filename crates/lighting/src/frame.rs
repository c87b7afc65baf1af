//! The local shading frame: an orthonormal basis `(s, t, n)` with the shading normal `n` as
//! `+z`, in which every BSDF of [`crate::bsdf`] is written. `cos θ = w.z`, `sin²θ = 1 − z²`,
//! `φ` the azimuth about `n`.
//!
//! The tangents come from [`infographe_math::geometry::orthonormal_basis`] (Duff et al. 2017:
//! branchless, continuous except across `n_z = 0`), or are given by the caller when a texture's
//! tangent space must be honoured (anisotropic roughness, normal maps).

use glam::Vec3;
use infographe_math::geometry::orthonormal_basis;

use crate::{LightingError, check_direction, debug_assert_unit};

/// An orthonormal, right-handed frame `s × t = n`; `to_local` and `from_local` are each other's
/// inverse (the matrix is orthogonal, its inverse its transpose).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingFrame {
    /// First tangent (local `+x`).
    pub s: Vec3,
    /// Second tangent (local `+y`).
    pub t: Vec3,
    /// Shading normal (local `+z`).
    pub n: Vec3,
}

impl ShadingFrame {
    /// The frame around a normal, which is normalised here; a zero-length or non-finite normal
    /// is an error.
    pub fn new(normal: Vec3) -> Result<Self, LightingError> {
        let n = check_direction("shading normal", normal)?;
        Ok(Self::from_unit_normal(n))
    }

    /// The frame around an already **unit** normal (checked by `debug_assert!` only): the hot
    /// path of renderers that normalise once per hit.
    pub fn from_unit_normal(n: Vec3) -> Self {
        debug_assert_unit("shading normal", n);
        let (s, t) = orthonormal_basis(n);
        ShadingFrame { s, t, n }
    }

    /// The frame with normal `normal` and first tangent as close as possible to `tangent`
    /// (Gram–Schmidt). Errors if either is zero-length or they are parallel.
    pub fn with_tangent(normal: Vec3, tangent: Vec3) -> Result<Self, LightingError> {
        let n = check_direction("shading normal", normal)?;
        let s = check_direction("tangent", tangent - n * n.dot(tangent))?;
        Ok(ShadingFrame {
            s,
            t: n.cross(s),
            n,
        })
    }

    /// World → local coordinates of a vector.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }

    /// Local → world coordinates of a vector.
    #[inline]
    pub fn from_local(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

/// `cos θ` of a local direction.
#[inline]
pub fn cos_theta(w: Vec3) -> f32 {
    w.z
}

/// `|cos θ|` of a local direction.
#[inline]
pub fn abs_cos_theta(w: Vec3) -> f32 {
    w.z.abs()
}

/// `cos² θ` of a local direction.
#[inline]
pub fn cos2_theta(w: Vec3) -> f32 {
    w.z * w.z
}

/// `sin² θ = max(0, 1 − cos² θ)` of a local direction.
#[inline]
pub fn sin2_theta(w: Vec3) -> f32 {
    (1.0 - cos2_theta(w)).max(0.0)
}

/// `tan² θ` of a local direction (infinite at the horizon).
#[inline]
pub fn tan2_theta(w: Vec3) -> f32 {
    sin2_theta(w) / cos2_theta(w)
}

/// `(cos φ, sin φ)` of a local direction, `(1, 0)` along the normal where φ is undefined.
#[inline]
pub fn cos_sin_phi(w: Vec3) -> (f32, f32) {
    let sin_theta = sin2_theta(w).sqrt();
    if sin_theta == 0.0 {
        (1.0, 0.0)
    } else {
        (
            (w.x / sin_theta).clamp(-1.0, 1.0),
            (w.y / sin_theta).clamp(-1.0, 1.0),
        )
    }
}

/// Whether two local directions are on the same side of the surface.
#[inline]
pub fn same_hemisphere(a: Vec3, b: Vec3) -> bool {
    a.z * b.z > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::Rng;

    #[test]
    fn shading_frame_round_trips() {
        // An orthonormal frame in f32: each of the 3 dot products carries ≈ 3 roundings plus the
        // basis's own error (Duff et al. report ≲ 1e-7·few); measured worst 3.6e-7 over 1e4
        // normals, asserted at 2e-6.
        let mut rng = Rng::new(11);
        for _ in 0..10_000 {
            let n = rng.unit_vector();
            let f = ShadingFrame::from_unit_normal(n);
            assert!((f.to_local(n) - Vec3::Z).abs().max_element() < 2e-6);
            let v = rng.unit_vector() * 3.0;
            assert!((f.from_local(f.to_local(v)) - v).abs().max_element() < 6e-6);
            // Right-handed: s × t = n.
            assert!((f.s.cross(f.t) - n).abs().max_element() < 2e-6);
        }
    }

    #[test]
    fn shading_frame_rejects_bad_normals() {
        assert!(matches!(
            ShadingFrame::new(Vec3::ZERO),
            Err(LightingError::ZeroDirection { .. })
        ));
        assert!(ShadingFrame::new(Vec3::new(f32::NAN, 0.0, 1.0)).is_err());
        assert!(ShadingFrame::with_tangent(Vec3::Z, Vec3::Z * 2.0).is_err());
        let f = ShadingFrame::with_tangent(Vec3::new(0.0, 0.0, 2.0), Vec3::new(1.0, 0.0, 0.5))
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(f.s, Vec3::X);
        assert_eq!(f.t, Vec3::Y);
    }
}
