//! The compiled fast path for the most common transform, `Tr(t)·R·Scale(s)`.
//!
//! A scene's object-to-world transforms are nearly always a translation, some rotations and a
//! scale. Kept as an expression, inverting one costs an allocation and trigonometry per factor
//! (`benches/transforms.rs`: ~25× glam's general `Mat4::inverse`); collapsed to a `Mat4`, the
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
    /// [`TransformError::ZeroScale`] when a scale factor is zero.
    pub fn inverse_mat4(&self) -> Result<Mat4, TransformError> {
        for (axis, v) in ['x', 'y', 'z'].into_iter().zip(self.scale.to_array()) {
            if v == 0.0 {
                return Err(TransformError::ZeroScale { axis });
            }
        }
        let inv_s = Vec3A::ONE / self.scale;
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
    /// other shape (shears, reflections, raw matrices, a scale before a rotation, …).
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
