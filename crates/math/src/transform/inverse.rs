//! Closed-form inverses: "LES TRANSFORMATIONS INVERSES".
//!
//! Each elementary factor has an exact inverse of the same kind — `Tr(x,y,z)⁻¹ = Tr(-x,-y,-z)`,
//! `Rot(α,u)⁻¹ = Rot(-α,u) = Rotᵀ`, `Scale(a,b,c)⁻¹ = Scale(1/a,1/b,1/c)`, a reflection is its own
//! inverse, a shear along one row or one column negates its coefficients — and a product
//! inverts as `(A·B)⁻¹ = B⁻¹·A⁻¹`. Only a raw `Matrix` (or a general shear) needs numerical
//! inversion, which refuses singular and ill-conditioned input instead of returning NaNs.

use super::{Shear, Transform, TransformError};
use glam::{DMat4, DVec3};

impl Transform {
    /// The closed-form inverse, as an expression in the notation.
    ///
    /// `Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)` inverts to
    /// `Scale(0.5,0.5,0.5)·Rot(-45,0,0,1)·Tr(-1,-2,-3)`.
    ///
    /// # Errors
    /// [`TransformError::ZeroScale`] for a scale with a zero factor, and
    /// [`TransformError::Singular`] for a singular or too ill-conditioned raw matrix.
    pub fn inverse(&self) -> Result<Transform, TransformError> {
        self.validate()?;
        self.inverse_of_valid()
    }

    fn inverse_of_valid(&self) -> Result<Transform, TransformError> {
        Ok(match self {
            Transform::Identity => Transform::Identity,
            Transform::Tr(t) => Transform::Tr(-*t),
            Transform::Scale(s) => {
                for (axis, v) in ['x', 'y', 'z'].into_iter().zip(s.to_array()) {
                    if v == 0.0 {
                        return Err(TransformError::ZeroScale { axis });
                    }
                }
                let inv = DVec3::ONE / *s;
                // 1/s overflows for subnormal factors (|s| < 2^-1024 ≈ 5.6e-309).
                if !inv.is_finite() {
                    return Err(TransformError::Overflow {
                        what: "1/s of a scale factor",
                    });
                }
                Transform::Scale(inv)
            }
            Transform::Rot { deg, axis } => Transform::Rot {
                deg: -deg,
                axis: *axis,
            },
            Transform::Reflect(n) => Transform::Reflect(*n),
            Transform::Shear(s) => match elementary_shear_inverse(s) {
                Some(inv) => Transform::Shear(inv),
                None => Transform::Matrix(checked_inverse(DMat4::from_mat3(s.to_dmat3()))?),
            },
            Transform::Matrix(m) => Transform::Matrix(checked_inverse(*m)?),
            Transform::Product(fs) => Transform::product(
                fs.iter()
                    .rev()
                    .map(Transform::inverse_of_valid)
                    .collect::<Result<_, _>>()?,
            ),
        })
    }
}

/// A shear whose non-zero coefficients all add to the same coordinate (one row), or all read
/// the same coordinate (one column), is undone by negating them; other shears are not.
fn elementary_shear_inverse(s: &Shear) -> Option<Shear> {
    // (row, column) of each coefficient in notation order xy,xz,yx,yz,zx,zy.
    const PLACES: [(usize, usize); 6] = [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)];
    let c = s.coefficients();
    let used: Vec<(usize, usize)> = PLACES
        .iter()
        .zip(c)
        .filter(|(_, v)| *v != 0.0)
        .map(|(p, _)| *p)
        .collect();
    let one_row = used.windows(2).all(|w| w[0].0 == w[1].0);
    let one_col = used.windows(2).all(|w| w[0].1 == w[1].1);
    (one_row || one_col).then(|| Shear::from_coefficients(c.map(|v| -v)))
}

/// The general 4×4 inverse (`affine::inverse_f64`: refuses zero determinants, non-finite input
/// and condition numbers past `affine::MAX_CONDITION_F64`), as a transform error.
fn checked_inverse(m: DMat4) -> Result<DMat4, TransformError> {
    crate::affine::inverse_f64(m)
        .map(|inv| inv.matrix)
        .map_err(|e| match e {
            crate::affine::InverseError::IllConditioned { condition } => {
                TransformError::Singular { condition }
            }
            _ => TransformError::Singular {
                condition: f64::INFINITY,
            },
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_identity(m: DMat4, tol: f64) -> bool {
        m.abs_diff_eq(DMat4::IDENTITY, tol)
    }

    #[test]
    fn inverse_of_the_course_example_prints_as_the_course() {
        let m: Transform = "Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)".parse().unwrap();
        let inv = m.inverse().unwrap();
        assert_eq!(
            inv.to_string(),
            "Scale(0.5,0.5,0.5)·Rot(-45,0,0,1)·Tr(-1,-2,-3)"
        );
        // Entries ≤ ~4 in magnitude, three factors: a few ulps of 4.
        assert!(is_identity(
            m.to_dmat4() * inv.to_dmat4(),
            16.0 * f64::EPSILON
        ));
    }

    #[test]
    fn inverse_of_elementary_factors_is_exact_in_kind() {
        assert_eq!(
            Transform::tr(1.0, -2.0, 3.0).inverse().unwrap(),
            Transform::tr(-1.0, 2.0, -3.0)
        );
        assert_eq!(
            Transform::rot_z(30.0).inverse().unwrap(),
            Transform::rot_z(-30.0)
        );
        assert_eq!(
            Transform::scale(2.0, 4.0, 0.5).inverse().unwrap(),
            Transform::scale(0.5, 0.25, 2.0)
        );
        let r = Transform::reflect(1.0, 1.0, 0.0).unwrap();
        assert_eq!(r.inverse().unwrap(), r);
    }

    #[test]
    fn inverse_of_rotation_is_its_transpose() {
        let r = Transform::rot(33.0, 1.0, 2.0, 3.0).unwrap();
        let diff = r.inverse().unwrap().to_dmat4() - r.to_dmat4().transpose();
        // Rot(-α) and Rot(α)ᵀ use the same Rodrigues terms with s negated: bit-identical.
        assert_eq!(diff, DMat4::ZERO);
    }

    #[test]
    fn inverse_refuses_zero_scale_and_singular_matrices() {
        assert_eq!(
            Transform::scale(1.0, 0.0, 2.0).inverse(),
            Err(TransformError::ZeroScale { axis: 'y' })
        );
        let product = Transform::tr(1.0, 0.0, 0.0) * Transform::scale(1.0, 1.0, 0.0);
        assert_eq!(
            product.inverse(),
            Err(TransformError::ZeroScale { axis: 'z' })
        );
        let flat = Transform::matrix(DMat4::from_cols_array(&[
            1.0, 2.0, 0.0, 0.0, 2.0, 4.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]))
        .unwrap();
        assert!(matches!(
            flat.inverse(),
            Err(TransformError::Singular { .. })
        ));
        // Nearly singular: κ ≈ 4e15 > 1e15.
        let near = Transform::matrix(DMat4::from_cols_array(&[
            1.0,
            1.0,
            0.0,
            0.0,
            1.0,
            1.0 + 1e-15,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
        ]))
        .unwrap();
        assert!(
            matches!(near.inverse(), Err(TransformError::Singular { condition }) if condition > 1e15)
        );
    }

    #[test]
    fn inverse_refuses_overflow_and_invalid_parameters() {
        assert!(matches!(
            Transform::scale(1e-310, 1.0, 1.0).inverse(),
            Err(TransformError::Overflow { .. })
        ));
        assert!(matches!(
            Transform::scale(f64::NAN, 1.0, 1.0).inverse(),
            Err(TransformError::NonFinite { .. })
        ));
        assert!(matches!(
            Transform::tr(f64::INFINITY, 0.0, 0.0).inverse(),
            Err(TransformError::NonFinite { .. })
        ));
        let zero_axis = Transform::Rot {
            deg: 30.0,
            axis: DVec3::ZERO,
        };
        assert_eq!(zero_axis.inverse(), Err(TransformError::ZeroAxis));
        // Tiny but normal factors invert in kind (powers of two exactly).
        let tiny = 2f64.powi(-1000);
        assert_eq!(
            Transform::scale(tiny, 1.0, 1.0).inverse().unwrap(),
            Transform::scale(1.0 / tiny, 1.0, 1.0)
        );
        assert_eq!(1.0 / tiny, 2f64.powi(1000));
    }

    #[test]
    fn inverse_of_shears() {
        let one_row = Transform::shear(Shear {
            xy: 2.0,
            xz: -1.0,
            ..Shear::default()
        });
        let inv = one_row.inverse().unwrap();
        assert!(matches!(inv, Transform::Shear(_)));
        assert!(is_identity(one_row.to_dmat4() * inv.to_dmat4(), 0.0));
        // x += y and y += x together: det = 0, singular.
        let singular = Transform::shear(Shear {
            xy: 1.0,
            yx: 1.0,
            ..Shear::default()
        });
        assert!(matches!(
            singular.inverse(),
            Err(TransformError::Singular { .. })
        ));
        let general = Transform::shear(Shear {
            xy: 0.5,
            yx: 0.25,
            ..Shear::default()
        });
        let inv = general.inverse().unwrap();
        assert!(matches!(inv, Transform::Matrix(_)));
        assert!(is_identity(
            general.to_dmat4() * inv.to_dmat4(),
            // Entries ≤ 1.14 (κ ≈ 2.3): the cofactor inverse and the product each round a few
            // times per entry; measured residual 2.2e-16, bound 4ε = 8.9e-16.
            4.0 * f64::EPSILON
        ));
    }
}
