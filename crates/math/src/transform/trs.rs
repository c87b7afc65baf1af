//! The compiled fast path for the most common transform, `Tr(t)·R·Scale(s)`.
//!
//! A scene's object-to-world transforms are nearly always a translation, some rotations and a
//! scale. Kept as an expression, inverting one costs an allocation and trigonometry per factor
//! (`benches/transforms.rs`: ~44× glam's general `Mat4::inverse`); collapsed to a `Mat4`, the
//! structure that makes the inverse exact is lost. [`Trs`] keeps the structure in f32 — the
//! rotation as a matrix rounded once from f64, the scale and translation as written, and the
//! inverse's translation `−Scale(1/s)·Rᵀ·t` computed once in f64 — so that the inverse
//! `Scale(1/s)·Rᵀ·Tr(−t)` is a transpose and three reciprocals. Every entry then carries at most
//! two roundings (the f32 rotation entry and the division), where a general inverse of the f32
//! matrix accumulates dozens, and the translation — a dot product that cancels when t is large
//! — is correctly rounded.

use super::{Transform, TransformError};
use glam::{DMat3, DVec3, Mat3A, Mat4, Vec3A};

/// `Tr(translation)·rotation·Scale(scale)` in f32, with an exact-in-kind inverse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trs {
    translation: Vec3A,
    rotation: Mat3A,
    scale: Vec3A,
    /// `−Scale(1/s)·Rᵀ·t`, from the f64 parameters (zero when a scale factor is zero).
    inverse_translation: Vec3A,
}

impl Trs {
    /// The translation `t`.
    pub fn translation(&self) -> Vec3A {
        self.translation
    }

    /// The rotation (orthonormal up to one rounding per entry).
    pub fn rotation(&self) -> Mat3A {
        self.rotation
    }

    /// The per-axis scale `s`.
    pub fn scale(&self) -> Vec3A {
        self.scale
    }

    /// The matrix `Tr(t)·R·Scale(s)`: columns of R scaled by s, then the translation column.
    pub fn to_mat4(&self) -> Mat4 {
        let l = Mat3A::from_cols(
            self.rotation.x_axis * self.scale.x,
            self.rotation.y_axis * self.scale.y,
            self.rotation.z_axis * self.scale.z,
        );
        Mat4::from_cols(
            l.x_axis.extend(0.0),
            l.y_axis.extend(0.0),
            l.z_axis.extend(0.0),
            self.translation.extend(1.0),
        )
    }

    /// The inverse matrix `Scale(1/s)·Rᵀ·Tr(−t)`: the rows of Rᵀ (the columns of R) divided by
    /// the scale, and the translation `−(Scale(1/s)·Rᵀ)·t`.
    ///
    /// # Errors
    /// [`TransformError::ZeroScale`] when a scale factor is zero, and
    /// [`TransformError::Overflow`] when `1/s` or the inverse translation does not fit in f32
    /// (|s| below ~3e-39).
    pub fn inverse_mat4(&self) -> Result<Mat4, TransformError> {
        for (axis, v) in ['x', 'y', 'z'].into_iter().zip(self.scale.to_array()) {
            if v == 0.0 {
                return Err(TransformError::ZeroScale { axis });
            }
        }
        let inv_s = Vec3A::ONE / self.scale;
        if !inv_s.is_finite() || !self.inverse_translation.is_finite() {
            return Err(TransformError::Overflow {
                what: "the f32 inverse of a Trs",
            });
        }
        // Row i of the inverse's linear part is column i of R divided by s_i.
        let rt = self.rotation.transpose();
        let l = Mat3A::from_cols(rt.x_axis * inv_s, rt.y_axis * inv_s, rt.z_axis * inv_s);
        Ok(Mat4::from_cols(
            l.x_axis.extend(0.0),
            l.y_axis.extend(0.0),
            l.z_axis.extend(0.0),
            self.inverse_translation.extend(1.0),
        ))
    }
}

impl Transform {
    /// Compiles an expression of the form `Tr·Rot·…·Rot·Scale` (each part optional, the
    /// rotations multiplied in f64 and rounded once) into the [`Trs`] fast path; `None` for any
    /// other shape (shears, reflections, raw matrices, a scale before a rotation, …) and for
    /// parameters that do not fit in f32 (|x| > 3.4e38) or are not finite.
    pub fn to_trs(&self) -> Option<Trs> {
        let factors = self.factors();
        let mut i = 0;
        let mut translation = DVec3::ZERO;
        if let Some(Transform::Tr(t)) = factors.first() {
            translation = *t;
            i = 1;
        }
        let mut rotation = DMat3::IDENTITY;
        while let Some(Transform::Rot { deg, axis }) = factors.get(i) {
            rotation *= super::rotation_dmat3(*deg, *axis);
            i += 1;
        }
        let mut scale = DVec3::ONE;
        if let Some(Transform::Scale(s)) = factors.get(i) {
            scale = *s;
            i += 1;
        }
        let inverse_translation = if scale.cmpne(DVec3::ZERO).all() {
            -((rotation.transpose() * translation) / scale)
        } else {
            DVec3::ZERO
        };
        let fits = |v: DVec3| v.as_vec3().is_finite();
        if !(fits(translation) && fits(scale) && rotation.is_finite()) {
            return None;
        }
        (i == factors.len()).then(|| Trs {
            translation: translation.as_vec3().into(),
            rotation: rotation.as_mat3().into(),
            scale: scale.as_vec3().into(),
            inverse_translation: inverse_translation.as_vec3().into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trs_matches_the_expression() {
        let t: Transform = "Tr(1,2,3)·Rot(45,0,0,1)·Rot(30,1,0,0)·Scale(2,3,0.5)"
            .parse()
            .unwrap();
        let trs = t.to_trs().unwrap();
        // One rounding of each f64 entry (≤ 3 in magnitude) plus one product: a few f32 ulps.
        let tol = 4.0 * 3.0 * f32::EPSILON;
        assert!(trs.to_mat4().abs_diff_eq(t.to_dmat4().as_mat4(), tol));
        let inv = t.inverse().unwrap().to_dmat4().as_mat4();
        assert!(trs.inverse_mat4().unwrap().abs_diff_eq(inv, tol));
    }

    #[test]
    fn trs_equals_the_expression_on_random_transforms() {
        // Fast path == general path, as a property: 2000 random Tr·Rot·Scale with scales
        // log-uniform in 1e±3 and translations up to 1e3.
        let mut rng = crate::random::SplitMix64::new(77);
        for _ in 0..2000 {
            let axis = rng.unit_vector();
            let t = Transform::tr(
                rng.uniform(-1e3, 1e3),
                rng.uniform(-1e3, 1e3),
                rng.uniform(-1e3, 1e3),
            ) * Transform::Rot {
                deg: rng.uniform(-360.0, 360.0),
                axis,
            } * Transform::scale(
                rng.log_uniform(-3.0, 3.0),
                rng.log_uniform(-3.0, 3.0),
                -rng.log_uniform(-3.0, 3.0),
            );
            let trs = t.to_trs().unwrap();
            for (fast, exact) in [
                (trs.to_mat4(), t.to_dmat4()),
                (trs.inverse_mat4().unwrap(), t.inverse().unwrap().to_dmat4()),
            ] {
                // Each entry of the fast path carries ≤ 3 f32 roundings (rotation entry, scale or
                // division, and the f32 storage of t): 3 ulps of the entry, plus the rotation's
                // f32 rounding scaled by the largest scale for the translation column.
                let e = exact.as_mat4();
                for (f, x) in fast.to_cols_array().iter().zip(e.to_cols_array()) {
                    assert!(
                        (f - x).abs() <= 4.0 * f32::EPSILON * x.abs().max(f32::MIN_POSITIVE),
                        "{t}: {f} vs {x}"
                    );
                }
            }
        }
    }

    #[test]
    fn trs_refuses_values_beyond_f32() {
        assert!(Transform::tr(1e39, 0.0, 0.0).to_trs().is_none());
        let tiny = Transform::scale(1e-40, 1.0, 1.0).to_trs().unwrap();
        assert!(matches!(
            tiny.inverse_mat4(),
            Err(TransformError::Overflow { .. })
        ));
    }

    #[test]
    fn trs_refuses_other_shapes() {
        for s in [
            "Scale(2,1,1)·Rot(30)",
            "Rot(30)·Tr(1,0,0)",
            "Shear(1,0,0,0,0,0)",
            "Tr(1,0,0)·Tr(0,1,0)",
        ] {
            assert!(s.parse::<Transform>().unwrap().to_trs().is_none(), "{s}");
        }
        assert_eq!(
            Transform::Identity.to_trs().unwrap().to_mat4(),
            Mat4::IDENTITY
        );
    }

    #[test]
    fn trs_inverse_refuses_zero_scale() {
        let trs = Transform::scale(1.0, 0.0, 1.0).to_trs().unwrap();
        assert_eq!(
            trs.inverse_mat4(),
            Err(TransformError::ZeroScale { axis: 'y' })
        );
    }
}
