//! Numerical inverses with a condition estimate, and rotation re-orthonormalisation.
//!
//! Closed-form inverses (`Tr⁻¹ = Tr(−x,−y,−z)`, `Rot⁻¹ = Rotᵀ`, `Scale⁻¹ = Scale(1/a,…)`) are
//! exact and live with the `Transform` type; this module is for matrices that arrive as
//! numbers.
//!
//! # Inverses
//! - [`affine_inverse`] / [`affine_inverse_f64`]: for `[[L, t], [0, 1]]`, `L⁻¹` by the adjugate
//!   (its rows are the cross products of the columns of `L` over `det L`, each component a
//!   difference of products) and `t' = −L⁻¹t`.
//! - [`inverse`] / [`inverse_f64`]: a general 4×4 inverse by 2×2 minors, each a difference of
//!   products, and compensated inner products (the scheme of pbrt-v4 `util/math.h`
//!   `InvertOrExit`); affine input (last row exactly `(0, 0, 0, 1)`) is handed to the affine
//!   inverse.
//!
//! Each returns an [`Inverse`]: the matrix, the ∞-norm condition number
//! `κ∞ = ‖M‖∞·‖M⁻¹‖∞` (max absolute row sum; for the affine inverse that of `L`, which is what
//! governs the accuracy of `L⁻¹(p − t)`), and the [`InversePath`] actually used. The policy:
//! - the f32 functions compute in f32 and keep the result while `κ∞ ≤ 1e5`
//!   ([`F32_FALLBACK_CONDITION`]): the relative error of an inverse is about `κ·u`, so 1e5 keeps
//!   it near 1e5·6e-8 ≈ 6e-3 at worst. Past that, or when the f32 determinant under- or
//!   overflows, they recompute in f64 from the same (exactly widened) inputs and round the
//!   result to f32 ([`InversePath::F64Fallback`]);
//! - past `κ∞ = 1e15` ([`MAX_CONDITION_F64`], where `κ·u` in f64 reaches 0.1) the inverse is
//!   refused as [`InverseError::IllConditioned`]; an exactly zero determinant is
//!   [`InverseError::Singular`]; NaN/∞ input is [`InverseError::NonFinite`].
//!
//! # Scaling
//! Every inverse first divides the matrix by the power of two `2ᵉ` that brings its largest entry
//! into `[1, 2)` (exact: only exponents change) and multiplies the result by `2⁻ᵉ` after, using
//! `(λM)⁻¹ = λ⁻¹M⁻¹`. The determinant of a 3×3 or 4×4 matrix scales like `λ³` or `λ⁴`, so
//! without this `1e-110·I` (κ = 1) would have a determinant of 1e-330, which underflows, and be
//! refused as singular. The condition number is scale-invariant and is computed on the scaled
//! matrices, so it cannot overflow either; an inverse whose entries exceed the float range is
//! [`InverseError::Overflow`].
//!
//! # Re-orthonormalisation (policy)
//! Composing many rotations in floating point drifts away from orthogonality (~1.3e-3 after
//! 1e6 f32 compositions, NUMERICS.md; our measurement is in `tests/numerics.rs`). The policy of
//! this crate:
//! - **store orientation as a quaternion and normalise it after every composition**
//!   ([`renormalize_quat`]): cheap (one rsqrt), and the norm then stays within a couple of ulps
//!   of 1 indefinitely;
//! - when a matrix must be accumulated, re-orthonormalise it after every composition with
//!   [`orthonormalize_polar`] (the nearest orthogonal matrix, by Newton–Schulz iterations: for a
//!   drifted rotation that is the nearest rotation; it keeps the sign of the determinant and
//!   treats the three axes symmetrically). [`orthonormalize_gram_schmidt`] is the cheaper classic: it keeps
//!   the direction of the first column exactly and pushes all the error into the others, which
//!   is what a camera basis built from a view direction wants.

use glam::{DMat3, DMat4, DQuat, DVec3, DVec4, Mat3, Mat4, Quat, Vec3, Vec4};

use crate::float::{
    difference_of_products, difference_of_products_f64, exponent, exponent_f64, ldexp, ldexp_f64,
};
use crate::geometry::{cross, cross_f64};

/// Past this ∞-norm condition number the f32 inverses recompute in f64.
pub const F32_FALLBACK_CONDITION: f64 = 1e5;

/// Past this ∞-norm condition number an inverse is refused: `κ·u` in f64 reaches 0.1, so not
/// even the first digit of the result can be trusted.
pub const MAX_CONDITION_F64: f64 = 1e15;

/// Which arithmetic produced an inverse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InversePath {
    /// Computed in f32 throughout (well-conditioned input).
    F32,
    /// The f32 attempt was ill-conditioned or under/overflowed; recomputed in f64 and rounded.
    F64Fallback,
    /// Computed in f64 (the `_f64` functions).
    F64,
}

/// An inverse with its ∞-norm condition estimate and the path that produced it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inverse<M> {
    /// The inverse matrix.
    pub matrix: M,
    /// `κ∞ = ‖M‖∞·‖M⁻¹‖∞` (of the linear part `L` for the affine inverses).
    pub condition: f64,
    /// Which arithmetic produced `matrix`.
    pub path: InversePath,
}

/// Errors of the numerical inverses and of re-orthonormalisation.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum InverseError {
    /// A matrix entry is NaN or infinite.
    #[error("non-finite matrix entry")]
    NonFinite,
    /// [`affine_inverse`] was given a matrix whose last row is not `(0, 0, 0, 1)`.
    #[error("not an affine matrix: the last row must be (0, 0, 0, 1); use the general inverse")]
    NotAffine,
    /// The determinant is exactly zero.
    #[error("singular matrix: the determinant is zero")]
    Singular,
    /// The condition number exceeds [`MAX_CONDITION_F64`].
    #[error("ill-conditioned matrix: condition number {condition:e} exceeds 1e15")]
    IllConditioned {
        /// The estimated ∞-norm condition number.
        condition: f64,
    },
    /// The inverse exists but does not fit the output type (an entry would overflow f32, or
    /// f64 for the `_f64` functions).
    #[error("the inverse overflows the output float type")]
    Overflow,
}

/// `‖M‖∞` of a 3×3 matrix: the largest absolute row sum.
fn norm_inf3(m: DMat3) -> f64 {
    let a = m.transpose().abs();
    // Columns of the transpose are the rows of m.
    let sums = [a.x_axis, a.y_axis, a.z_axis].map(|r| r.x + r.y + r.z);
    sums.into_iter().fold(0.0, f64::max)
}

/// `‖M‖∞` of a 4×4 matrix.
fn norm_inf4(m: DMat4) -> f64 {
    let a = m.transpose().abs();
    let sums = [a.x_axis, a.y_axis, a.z_axis, a.w_axis].map(|r| r.x + r.y + r.z + r.w);
    sums.into_iter().fold(0.0, f64::max)
}

/// The exponent `e` of the largest entry of a matrix (given as its entries), so that
/// dividing by `2ᵉ` brings that entry into `[1, 2)`; 0 for the zero matrix.
fn scale_exponent_f64(entries: &[f64]) -> i32 {
    exponent_f64(entries.iter().fold(0.0f64, |a, x| a.max(x.abs())))
}

/// The f32 twin of [`scale_exponent_f64`].
fn scale_exponent(entries: &[f32]) -> i32 {
    exponent(entries.iter().fold(0.0f32, |a, x| a.max(x.abs())))
}

/// `M·2ᵏ` entrywise: exact while the entries stay normal (module docs, "Scaling").
macro_rules! scale_matrix {
    ($name:ident, $m:ty, $ldexp:path) => {
        fn $name(m: $m, k: i32) -> $m {
            <$m>::from_cols_array(&m.to_cols_array().map(|x| $ldexp(x, k)))
        }
    };
}
scale_matrix!(scale_mat3, Mat3, ldexp);
scale_matrix!(scale_mat3_f64, DMat3, ldexp_f64);
scale_matrix!(scale_mat4, Mat4, ldexp);
scale_matrix!(scale_mat4_f64, DMat4, ldexp_f64);

/// `L⁻¹` by the adjugate: with columns `c₀, c₁, c₂`, the rows of the inverse are
/// `(c₁×c₂, c₂×c₀, c₀×c₁)/det`, `det = c₀·(c₁×c₂)`. `None` when the determinant is zero or
/// the result is not finite. The caller passes `L` rescaled so its largest entry is in `[1, 2)`.
fn adjugate_inverse3(l: Mat3) -> Option<Mat3> {
    let (r0, r1, r2) = (
        cross(l.y_axis, l.z_axis),
        cross(l.z_axis, l.x_axis),
        cross(l.x_axis, l.y_axis),
    );
    let det = l.x_axis.dot(r0);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = Mat3::from_cols(r0, r1, r2).transpose() * (1.0 / det);
    inv.is_finite().then_some(inv)
}

/// The f64 twin of [`adjugate_inverse3`].
fn adjugate_inverse3_f64(l: DMat3) -> Option<DMat3> {
    let (r0, r1, r2) = (
        cross_f64(l.y_axis, l.z_axis),
        cross_f64(l.z_axis, l.x_axis),
        cross_f64(l.x_axis, l.y_axis),
    );
    let det = l.x_axis.dot(r0);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = DMat3::from_cols(r0, r1, r2).transpose() * (1.0 / det);
    inv.is_finite().then_some(inv)
}

/// The inverse of an affine matrix `[[L, t], [0, 1]]` computed in f64: `[[L⁻¹, −L⁻¹t], [0, 1]]`.
///
/// # Errors
/// [`InverseError::NonFinite`], [`InverseError::NotAffine`] (last row not exactly
/// `(0, 0, 0, 1)`), [`InverseError::Singular`] (`det L = 0`), [`InverseError::IllConditioned`]
/// (`κ∞(L) > 1e15`), [`InverseError::Overflow`] (an entry of the inverse exceeds f64).
pub fn affine_inverse_f64(m: DMat4) -> Result<Inverse<DMat4>, InverseError> {
    if !m.is_finite() {
        return Err(InverseError::NonFinite);
    }
    if m.row(3) != DVec4::W {
        return Err(InverseError::NotAffine);
    }
    let l = DMat3::from_mat4(m);
    // L = 2ᵉ·L' with L' of unit size: L⁻¹ = 2⁻ᵉ·L'⁻¹, and κ(L) = κ(L').
    let e = scale_exponent_f64(&l.to_cols_array());
    let ls = scale_mat3_f64(l, -e);
    let inv_s = adjugate_inverse3_f64(ls).ok_or(InverseError::Singular)?;
    let condition = norm_inf3(ls) * norm_inf3(inv_s);
    if condition > MAX_CONDITION_F64 || condition.is_nan() {
        return Err(InverseError::IllConditioned { condition });
    }
    let inv = scale_mat3_f64(inv_s, -e);
    let t = -(inv * m.w_axis.truncate());
    let matrix = DMat4::from_cols(
        inv.x_axis.extend(0.0),
        inv.y_axis.extend(0.0),
        inv.z_axis.extend(0.0),
        t.extend(1.0),
    );
    if !matrix.is_finite() {
        return Err(InverseError::Overflow);
    }
    Ok(Inverse {
        matrix,
        condition,
        path: InversePath::F64,
    })
}

/// The inverse of an affine f32 matrix, in f32 when `κ∞(L) ≤ 1e5`, else recomputed in f64
/// (see the module docs for the policy; [`Inverse::path`] says which was used).
///
/// # Errors
/// As [`affine_inverse_f64`], plus [`InverseError::Overflow`] when the f64 inverse does not
/// fit in f32.
pub fn affine_inverse(m: Mat4) -> Result<Inverse<Mat4>, InverseError> {
    if !m.is_finite() {
        return Err(InverseError::NonFinite);
    }
    if m.row(3) != Vec4::W {
        return Err(InverseError::NotAffine);
    }
    let l = Mat3::from_mat4(m);
    let e = scale_exponent(&l.to_cols_array());
    let ls = scale_mat3(l, -e);
    if let Some(inv_s) = adjugate_inverse3(ls) {
        let condition = norm_inf3(ls.as_dmat3()) * norm_inf3(inv_s.as_dmat3());
        let inv = scale_mat3(inv_s, -e);
        let t: Vec3 = -(inv * m.w_axis.truncate());
        let matrix = Mat4::from_cols(
            inv.x_axis.extend(0.0),
            inv.y_axis.extend(0.0),
            inv.z_axis.extend(0.0),
            t.extend(1.0),
        );
        if condition <= F32_FALLBACK_CONDITION && matrix.is_finite() {
            return Ok(Inverse {
                matrix,
                condition,
                path: InversePath::F32,
            });
        }
    }
    fallback_to_f64(affine_inverse_f64(m.as_dmat4())?)
}

/// Round an f64 inverse to f32, marking it as the fallback path.
fn fallback_to_f64(inv: Inverse<DMat4>) -> Result<Inverse<Mat4>, InverseError> {
    let matrix = inv.matrix.as_mat4();
    if !matrix.is_finite() {
        return Err(InverseError::Overflow);
    }
    Ok(Inverse {
        matrix,
        condition: inv.condition,
        path: InversePath::F64Fallback,
    })
}

/// A compensated inner product `Σ aᵢbᵢ` (Ogita, Rump & Oishi's Dot2): each product's rounding
/// error is recovered with a fused multiply-add and each sum's with TwoSum, as if computed in
/// twice the working precision.
fn inner_product_f64(terms: &[(f64, f64)]) -> f64 {
    let (mut sum, mut err) = (0.0f64, 0.0f64);
    for &(a, b) in terms {
        let p = a * b;
        let ep = a.mul_add(b, -p);
        let s = sum + p;
        let bv = s - sum;
        let es = (sum - (s - bv)) + (p - bv);
        sum = s;
        err += ep + es;
    }
    sum + err
}

/// The f32 twin of [`inner_product_f64`].
fn inner_product(terms: &[(f32, f32)]) -> f32 {
    let (mut sum, mut err) = (0.0f32, 0.0f32);
    for &(a, b) in terms {
        let p = a * b;
        let ep = a.mul_add(b, -p);
        let s = sum + p;
        let bv = s - sum;
        let es = (sum - (s - bv)) + (p - bv);
        sum = s;
        err += ep + es;
    }
    sum + err
}

/// Generates the general 4×4 inverse by 2×2 minors for one float type. `m[i][j]` is row `i`,
/// column `j`.
macro_rules! general_inverse {
    ($name:ident, $t:ty, $m4:ty, $dop:path, $inner:path) => {
        /// The general 4×4 inverse and its determinant, or `None` when the determinant is zero
        /// or not finite.
        fn $name(mat: $m4) -> Option<$m4> {
            let m = mat.transpose().to_cols_array_2d(); // m[i] is row i.
            let s0 = $dop(m[0][0], m[1][1], m[1][0], m[0][1]);
            let s1 = $dop(m[0][0], m[1][2], m[1][0], m[0][2]);
            let s2 = $dop(m[0][0], m[1][3], m[1][0], m[0][3]);
            let s3 = $dop(m[0][1], m[1][2], m[1][1], m[0][2]);
            let s4 = $dop(m[0][1], m[1][3], m[1][1], m[0][3]);
            let s5 = $dop(m[0][2], m[1][3], m[1][2], m[0][3]);
            let c0 = $dop(m[2][0], m[3][1], m[3][0], m[2][1]);
            let c1 = $dop(m[2][0], m[3][2], m[3][0], m[2][2]);
            let c2 = $dop(m[2][0], m[3][3], m[3][0], m[2][3]);
            let c3 = $dop(m[2][1], m[3][2], m[3][1], m[2][2]);
            let c4 = $dop(m[2][1], m[3][3], m[3][1], m[2][3]);
            let c5 = $dop(m[2][2], m[3][3], m[3][2], m[2][3]);
            let det = $inner(&[(s0, c5), (-s1, c4), (s2, c3), (s3, c2), (s5, c0), (-s4, c1)]);
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            let s: $t = 1.0 / det;
            let r = [
                [
                    $inner(&[(m[1][1], c5), (m[1][3], c3), (-m[1][2], c4)]),
                    $inner(&[(-m[0][1], c5), (m[0][2], c4), (-m[0][3], c3)]),
                    $inner(&[(m[3][1], s5), (m[3][3], s3), (-m[3][2], s4)]),
                    $inner(&[(-m[2][1], s5), (m[2][2], s4), (-m[2][3], s3)]),
                ],
                [
                    $inner(&[(-m[1][0], c5), (m[1][2], c2), (-m[1][3], c1)]),
                    $inner(&[(m[0][0], c5), (m[0][3], c1), (-m[0][2], c2)]),
                    $inner(&[(-m[3][0], s5), (m[3][2], s2), (-m[3][3], s1)]),
                    $inner(&[(m[2][0], s5), (m[2][3], s1), (-m[2][2], s2)]),
                ],
                [
                    $inner(&[(m[1][0], c4), (m[1][3], c0), (-m[1][1], c2)]),
                    $inner(&[(-m[0][0], c4), (m[0][1], c2), (-m[0][3], c0)]),
                    $inner(&[(m[3][0], s4), (m[3][3], s0), (-m[3][1], s2)]),
                    $inner(&[(-m[2][0], s4), (m[2][1], s2), (-m[2][3], s0)]),
                ],
                [
                    $inner(&[(-m[1][0], c3), (m[1][1], c1), (-m[1][2], c0)]),
                    $inner(&[(m[0][0], c3), (m[0][2], c0), (-m[0][1], c1)]),
                    $inner(&[(-m[3][0], s3), (m[3][1], s1), (-m[3][2], s0)]),
                    $inner(&[(m[2][0], s3), (m[2][2], s0), (-m[2][1], s1)]),
                ],
            ];
            // r[i] is row i of the adjugate; scale and transpose back to columns.
            let inv = <$m4>::from_cols_array_2d(&r).transpose() * s;
            inv.is_finite().then_some(inv)
        }
    };
}

general_inverse!(
    general_inverse4,
    f32,
    Mat4,
    difference_of_products,
    inner_product
);
general_inverse!(
    general_inverse4_f64,
    f64,
    DMat4,
    difference_of_products_f64,
    inner_product_f64
);

/// The general 4×4 inverse in f64 (projective matrices included). A matrix whose last row is
/// exactly `(0, 0, 0, 1)` is handed to [`affine_inverse_f64`], which is more accurate for it
/// (the last row of the inverse is then exact too) and reports the condition number of the
/// linear part `L`: that of the map, independent of the size of the translation. (As a 4×4
/// matrix `diag(1e-110, 1e-110, 1e-110, 1)` has κ∞ = 1e110, but it is a uniform scale, κ = 1.)
///
/// # Errors
/// [`InverseError::NonFinite`], [`InverseError::Singular`] (zero determinant),
/// [`InverseError::IllConditioned`] (`κ∞ > 1e15`), [`InverseError::Overflow`] (an entry of
/// the inverse exceeds f64).
pub fn inverse_f64(m: DMat4) -> Result<Inverse<DMat4>, InverseError> {
    if !m.is_finite() {
        return Err(InverseError::NonFinite);
    }
    if m.row(3) == DVec4::W {
        return affine_inverse_f64(m);
    }
    // M = 2ᵉ·M' with M' of unit size, M⁻¹ = 2⁻ᵉ·M'⁻¹: the determinant of M' cannot under- or
    // overflow for any matrix worth inverting.
    let e = scale_exponent_f64(&m.to_cols_array());
    let ms = scale_mat4_f64(m, -e);
    let inv_s = general_inverse4_f64(ms).ok_or(InverseError::Singular)?;
    let condition = norm_inf4(ms) * norm_inf4(inv_s);
    if condition > MAX_CONDITION_F64 || condition.is_nan() {
        return Err(InverseError::IllConditioned { condition });
    }
    let matrix = scale_mat4_f64(inv_s, -e);
    if !matrix.is_finite() {
        return Err(InverseError::Overflow);
    }
    Ok(Inverse {
        matrix,
        condition,
        path: InversePath::F64,
    })
}

/// The general 4×4 inverse of an f32 matrix, in f32 when `κ∞ ≤ 1e5`, else recomputed in f64.
/// Affine matrices (last row exactly `(0, 0, 0, 1)`) go to [`affine_inverse`], as in
/// [`inverse_f64`].
///
/// # Errors
/// As [`inverse_f64`], plus [`InverseError::Overflow`].
pub fn inverse(m: Mat4) -> Result<Inverse<Mat4>, InverseError> {
    if !m.is_finite() {
        return Err(InverseError::NonFinite);
    }
    if m.row(3) == Vec4::W {
        return affine_inverse(m);
    }
    let e = scale_exponent(&m.to_cols_array());
    let ms = scale_mat4(m, -e);
    if let Some(inv_s) = general_inverse4(ms) {
        let condition = norm_inf4(ms.as_dmat4()) * norm_inf4(inv_s.as_dmat4());
        let matrix = scale_mat4(inv_s, -e);
        if condition <= F32_FALLBACK_CONDITION && matrix.is_finite() {
            return Ok(Inverse {
                matrix,
                condition,
                path: InversePath::F32,
            });
        }
    }
    fallback_to_f64(inverse_f64(m.as_dmat4())?)
}

/// The largest entry of `|MᵀM − I|`, computed in f64: 0 for an exactly orthogonal matrix, and
/// the measure of drift used by the tests.
pub fn orthogonality_error(m: Mat3) -> f64 {
    orthogonality_error_f64(m.as_dmat3())
}

/// The f64 twin of [`orthogonality_error`].
pub fn orthogonality_error_f64(m: DMat3) -> f64 {
    (m.transpose() * m - DMat3::IDENTITY)
        .abs()
        .to_cols_array()
        .into_iter()
        .fold(0.0, f64::max)
}

/// Generates the Gram–Schmidt and polar re-orthonormalisations for one float type.
macro_rules! orthonormalize {
    ($gs:ident, $polar:ident, $t:ty, $v3:ty, $m3:ty, $cross:path, $err:path, $suffix:literal) => {
        #[doc = concat!("Gram–Schmidt re-orthonormalisation", $suffix, ": `x = normalize(c₀)`,")]
        /// `y = normalize(c₁ − (x·c₁)x)`, `z = x × y`. The first column's direction is kept
        /// exactly; the result is a rotation (`det = +1`) whatever the sign of the input's
        /// determinant.
        ///
        /// # Errors
        /// [`InverseError::Singular`] when the first two columns are (nearly) parallel or zero,
        /// [`InverseError::NonFinite`] for NaN/∞.
        pub fn $gs(m: $m3) -> Result<$m3, InverseError> {
            if !m.is_finite() {
                return Err(InverseError::NonFinite);
            }
            let x = m.x_axis.try_normalize().ok_or(InverseError::Singular)?;
            let y = (m.y_axis - x.dot(m.y_axis) * x)
                .try_normalize()
                .ok_or(InverseError::Singular)?;
            // A y that survived only as rounding noise is no direction.
            if (m.y_axis - x.dot(m.y_axis) * x).length() <= 8.0 * <$t>::EPSILON * m.y_axis.length() {
                return Err(InverseError::Singular);
            }
            Ok(<$m3>::from_cols(x, y, $cross(x, y)))
        }

        #[doc = concat!("The nearest orthogonal matrix", $suffix, " (the orthogonal polar factor) of a matrix close to")]
        /// one, by Newton–Schulz iterations `Q ← Q·(3I − QᵀQ)/2`, which converge quadratically
        /// when `‖QᵀQ − I‖ < 1`: one iteration takes a drift of 1e-3 to ~1e-6, a second to
        /// rounding level. Iterates until the orthogonality error stops decreasing (at most 8
        /// times). All three axes are treated alike.
        ///
        /// The iteration never changes the sign of the determinant, so the result is the
        /// nearest *rotation* only for input with `det > 0` (a drifted rotation, the use it is
        /// made for); input near a reflection (`det < 0`) gives the nearest reflection
        /// (`det = −1`). Use the Gram–Schmidt twin when a rotation is required whatever the
        /// input.
        ///
        /// # Errors
        /// [`InverseError::IllConditioned`] when the input is too far from orthogonal for the
        /// iteration (`max|QᵀQ − I| ≥ 0.5`; the `condition` field then holds that error),
        /// [`InverseError::NonFinite`] for NaN/∞.
        pub fn $polar(m: $m3) -> Result<$m3, InverseError> {
            if !m.is_finite() {
                return Err(InverseError::NonFinite);
            }
            let mut q = m;
            let mut e = $err(q);
            if e >= 0.5 || e.is_nan() {
                return Err(InverseError::IllConditioned { condition: e });
            }
            for _ in 0..8 {
                let next = (q * (<$m3>::from_diagonal(<$v3>::splat(3.0)) - q.transpose() * q)) * 0.5;
                let ne = $err(next);
                if ne >= e {
                    break;
                }
                q = next;
                e = ne;
            }
            Ok(q)
        }
    };
}

orthonormalize!(
    orthonormalize_gram_schmidt,
    orthonormalize_polar,
    f32,
    Vec3,
    Mat3,
    cross,
    orthogonality_error,
    " (f32)"
);
orthonormalize!(
    orthonormalize_gram_schmidt_f64,
    orthonormalize_polar_f64,
    f64,
    DVec3,
    DMat3,
    cross_f64,
    orthogonality_error_f64,
    " (f64)"
);

/// A unit quaternion from a nearly unit one: `q/‖q‖`. Doing this after every composition is
/// the crate's policy for accumulated orientation (module docs).
///
/// # Errors
/// [`InverseError::Singular`] for the zero quaternion, [`InverseError::NonFinite`] for NaN/∞.
pub fn renormalize_quat(q: Quat) -> Result<Quat, InverseError> {
    if !q.is_finite() {
        return Err(InverseError::NonFinite);
    }
    let l = q.length();
    if l == 0.0 {
        return Err(InverseError::Singular);
    }
    Ok(q * (1.0 / l))
}

/// The f64 twin of [`renormalize_quat`].
pub fn renormalize_quat_f64(q: DQuat) -> Result<DQuat, InverseError> {
    if !q.is_finite() {
        return Err(InverseError::NonFinite);
    }
    let l = q.length();
    if l == 0.0 {
        return Err(InverseError::Singular);
    }
    Ok(q * (1.0 / l))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn max_abs4(m: DMat4) -> f64 {
        m.abs().to_cols_array().into_iter().fold(0.0, f64::max)
    }

    /// A scaled, rotated, translated affine matrix with a known exact inverse.
    fn sample_affine() -> DMat4 {
        DMat4::from_scale_rotation_translation(
            DVec3::new(2.0, 0.5, 4.0),
            DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 2.0).normalize(), 0.7),
            DVec3::new(1.0, -2.0, 3.0),
        )
    }

    #[test]
    fn affine_inverse_f64_residual_and_condition() {
        let m = sample_affine();
        let inv = affine_inverse_f64(m).unwrap_or(Inverse {
            matrix: DMat4::NAN,
            condition: f64::NAN,
            path: InversePath::F64,
        });
        assert_eq!(inv.path, InversePath::F64);
        // Residual ≤ κ·(a few) ε; κ here is ~ 8 (scales 0.5..4): 1e-14 is generous but derived.
        assert!(max_abs4(m * inv.matrix - DMat4::IDENTITY) < 1e-14);
        assert!(max_abs4(inv.matrix - m.inverse()) < 1e-14);
        // κ∞ of a rotation-scale product lies between the 2-norm condition 4/0.5 = 8 divided
        // and multiplied by the norm-equivalence factor 3 (‖·‖∞ ≤ √3‖·‖₂ on each side).
        assert!(
            inv.condition >= 8.0 / 3.0 && inv.condition <= 8.0 * 3.0,
            "{}",
            inv.condition
        );
    }

    #[test]
    fn affine_inverse_f32_path_and_fallback() {
        let m = sample_affine().as_mat4();
        let r = affine_inverse(m);
        assert!(
            matches!(
                r,
                Ok(Inverse {
                    path: InversePath::F32,
                    ..
                })
            ),
            "{r:?}"
        );
        if let Ok(inv) = r {
            // f32: κ ≈ 8 times a few u: 1e-5.
            let res = (m * inv.matrix - Mat4::IDENTITY)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f32::max);
            assert!(res < 1e-5, "{res}");
        }
        // κ = 1e7 (scale 1e4 and 1e-3): past 1e5 the f64 path is taken, and it is exact enough.
        let ill = Mat4::from_scale(Vec3::new(1e4, 1.0, 1e-3)) * Mat4::from_rotation_z(0.3);
        let r = affine_inverse(ill);
        assert!(
            matches!(
                r,
                Ok(Inverse {
                    path: InversePath::F64Fallback,
                    ..
                })
            ),
            "{r:?}"
        );
        if let Ok(inv) = r {
            assert!(inv.condition > 1e6 && inv.condition < 1e8);
            let res = (ill.as_dmat4() * inv.matrix.as_dmat4() - DMat4::IDENTITY)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f64::max);
            // Rounding the f64 inverse to f32 perturbs it by u relative: residual ≤ κ·u ≈ 0.6;
            // measured far smaller because the rounding is entrywise on a diagonal-ish matrix.
            assert!(res < 1e-3, "{res}");
        }
    }

    #[test]
    fn affine_inverse_errors() {
        assert_eq!(
            affine_inverse(Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0))).map(|i| i.path),
            Err(InverseError::Singular)
        );
        assert_eq!(
            affine_inverse_f64(DMat4::NAN).map(|i| i.path),
            Err(InverseError::NonFinite)
        );
        let mut p = DMat4::IDENTITY;
        p.z_axis.w = -1.0;
        assert_eq!(
            affine_inverse_f64(p).map(|i| i.path),
            Err(InverseError::NotAffine)
        );
        // κ = 1e16: refused rather than returned with no correct digit.
        let ill = DMat4::from_scale(DVec3::new(1e8, 1.0, 1e-8));
        assert!(matches!(
            affine_inverse_f64(ill),
            Err(InverseError::IllConditioned { .. })
        ));
        // A tiny but perfectly conditioned scale: f32's det (1e-45) would underflow, but the
        // power-of-two rescaling keeps the f32 path (module docs, "Scaling").
        let tiny = Mat4::from_scale(Vec3::splat(1e-15));
        let r = affine_inverse(tiny);
        assert!(
            matches!(
                r,
                Ok(Inverse {
                    path: InversePath::F32,
                    ..
                })
            ),
            "{r:?}"
        );
        // 1e-39 is subnormal; its inverse 1e39 overflows f32.
        assert_eq!(
            affine_inverse(Mat4::from_scale(Vec3::splat(1e-39))).map(|i| i.path),
            Err(InverseError::Overflow)
        );
    }

    #[test]
    fn general_inverse_matches_glam_and_handles_projective() {
        let mut rng = crate::random::SplitMix64::new(99);
        let mut next = || rng.signed();
        for _ in 0..200 {
            let m = DMat4::from_cols_array(&std::array::from_fn(|_| next()));
            match inverse_f64(m) {
                Ok(inv) => {
                    // Residual ≤ c·κ·ε with κ reported: bound it with c = 16.
                    let res = max_abs4(m * inv.matrix - DMat4::IDENTITY);
                    assert!(
                        res <= 16.0 * inv.condition * f64::EPSILON,
                        "{res} κ={}",
                        inv.condition
                    );
                    let g = m.inverse();
                    assert!(
                        max_abs4(inv.matrix - g)
                            <= 16.0 * inv.condition * f64::EPSILON * max_abs4(g)
                    );
                }
                Err(e) => panic!("random matrix refused: {e}"),
            }
        }
        // A perspective matrix (not affine) inverts through the general path.
        let persp = crate::camera::perspective_gl_f64(60.0, 1.5, 0.1, 100.0).unwrap_or(DMat4::NAN);
        assert!(matches!(
            affine_inverse_f64(persp),
            Err(InverseError::NotAffine)
        ));
        let inv = inverse_f64(persp).map(|i| i.matrix).unwrap_or(DMat4::NAN);
        assert!(max_abs4(persp * inv - DMat4::IDENTITY) < 1e-12);
        let f = inverse(persp.as_mat4());
        assert!(f.is_ok());
        assert_eq!(
            inverse_f64(DMat4::ZERO).map(|i| i.path),
            Err(InverseError::Singular)
        );
    }

    #[test]
    fn orthonormalize_restores_rotation() {
        let r = DMat3::from_axis_angle(DVec3::new(0.3, -0.5, 0.8).normalize(), 1.1);
        // Perturb by ~1e-3, the drift NUMERICS.md reports after 1e6 f32 compositions.
        let noisy =
            r + DMat3::from_cols_array(&[1e-3, -2e-3, 5e-4, 0.0, 1e-3, -1e-3, 2e-3, 0.0, -1e-3]);
        assert!(orthogonality_error_f64(noisy) > 1e-3);
        let polar = orthonormalize_polar_f64(noisy).unwrap_or(DMat3::NAN);
        // Quadratic convergence down to rounding: a few ε.
        assert!(
            orthogonality_error_f64(polar) < 8.0 * f64::EPSILON,
            "{}",
            orthogonality_error_f64(polar)
        );
        // det² = det(QᵀQ) = det(I + E) = 1 + tr E + O(E²) with |Eᵢⱼ| < 8ε (just asserted), so
        // |det − 1| ≤ |tr E|/2 ≤ 12ε, plus the cofactor expansion's few roundings of terms of
        // size ≤ 1: 16ε. Measured: exactly 0.
        assert!((polar.determinant() - 1.0).abs() <= 16.0 * f64::EPSILON);
        // The polar factor is the nearest rotation: closer to r than the perturbation.
        let d = (polar - r)
            .abs()
            .to_cols_array()
            .into_iter()
            .fold(0.0, f64::max);
        assert!(d < 3e-3);
        let gs = orthonormalize_gram_schmidt_f64(noisy).unwrap_or(DMat3::NAN);
        assert!(orthogonality_error_f64(gs) < 8.0 * f64::EPSILON);
        // Gram–Schmidt keeps the first column's direction exactly: it is the same normalisation,
        // bit for bit.
        assert_eq!(gs.x_axis, noisy.x_axis.normalize());
        // f32 versions reach f32 rounding level (a few 1.2e-7).
        let nf = noisy.as_mat3();
        assert!(orthogonality_error(orthonormalize_polar(nf).unwrap_or(Mat3::NAN)) < 1e-6);
        assert!(orthogonality_error(orthonormalize_gram_schmidt(nf).unwrap_or(Mat3::NAN)) < 1e-6);
        // Near a reflection the polar factor is the nearest reflection (det −1, as documented),
        // while Gram–Schmidt returns a rotation.
        let mirror = DMat3::from_diagonal(DVec3::new(1.0, 1.0, -1.0));
        let noisy_mirror = mirror * noisy;
        let pm = orthonormalize_polar_f64(noisy_mirror).unwrap_or(DMat3::NAN);
        assert!(orthogonality_error_f64(pm) < 8.0 * f64::EPSILON);
        assert!((pm.determinant() + 1.0).abs() <= 16.0 * f64::EPSILON);
        let gm = orthonormalize_gram_schmidt_f64(noisy_mirror).unwrap_or(DMat3::NAN);
        assert!((gm.determinant() - 1.0).abs() <= 16.0 * f64::EPSILON);
        // Errors.
        assert_eq!(
            orthonormalize_polar(Mat3::from_diagonal(Vec3::splat(2.0))),
            Err(InverseError::IllConditioned { condition: 3.0 })
        );
        assert_eq!(
            orthonormalize_gram_schmidt(Mat3::from_cols(Vec3::X, Vec3::X * 2.0, Vec3::Z)),
            Err(InverseError::Singular)
        );
        assert_eq!(
            orthonormalize_gram_schmidt_f64(DMat3::NAN),
            Err(InverseError::NonFinite)
        );
    }

    #[test]
    fn renormalize_quat_unit() {
        let q = Quat::from_xyzw(0.1, 0.2, 0.3, 0.9) * 1.001;
        let n = renormalize_quat(q).unwrap_or(Quat::NAN);
        assert!((n.length() - 1.0).abs() <= 2.0 * f32::EPSILON);
        assert_eq!(
            renormalize_quat(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)),
            Err(InverseError::Singular)
        );
        let d = renormalize_quat_f64(DQuat::from_xyzw(1.0, 1.0, 1.0, 1.0)).unwrap_or(DQuat::NAN);
        assert_eq!(d, DQuat::from_xyzw(0.5, 0.5, 0.5, 0.5));
        assert_eq!(
            renormalize_quat_f64(DQuat::NAN),
            Err(InverseError::NonFinite)
        );
    }

    #[test]
    fn inverses_of_well_conditioned_extreme_scales() {
        // Review D8: κ = 1 matrices refused as singular because det(1e-110·I₃) = 1e-330
        // underflows (and det(1e110·I₃) overflows). After the power-of-two rescaling κ∞ = 1
        // up to the roundings of the inverse, and every entry is within 3ε relative: the
        // adjugate entry k'² (1 rounding), det k'³ (2), its reciprocal (1), the product (1),
        // and for the translation column the product with the exact integer tᵢ (1): ≤ 6
        // roundings, γ₆ ≈ 6u = 3ε.
        let close = |a: DMat4, b: DMat4| {
            let (a, b) = (a.to_cols_array(), b.to_cols_array());
            a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 3.0 * f64::EPSILON * y.abs())
        };
        for k in [1e-110, 1e-80, 1e-20, 1e20, 1e80, 1e110] {
            let t = DVec3::new(1.0, -2.0, 3.0);
            let m = DMat4::from_scale_rotation_translation(DVec3::splat(k), DQuat::IDENTITY, t);
            let expected = DMat4::from_scale(DVec3::splat(1.0 / k)) * DMat4::from_translation(-t);
            let inv = affine_inverse_f64(m);
            assert!(
                matches!(inv, Ok(Inverse { condition, path: InversePath::F64, .. })
                    if (condition - 1.0).abs() <= 4.0 * f64::EPSILON),
                "{k}: {inv:?}"
            );
            assert!(inv.is_ok_and(|i| close(i.matrix, expected)), "{k}");
            let g = inverse_f64(DMat4::from_diagonal(DVec4::splat(k)));
            assert!(
                matches!(g, Ok(Inverse { condition, .. }) if (condition - 1.0).abs() <= 4.0 * f64::EPSILON),
                "general {k}: {g:?}"
            );
            let diag = DMat4::from_diagonal(DVec4::splat(1.0 / k));
            assert!(g.is_ok_and(|i| close(i.matrix, diag)), "general {k}");
        }
        // f32: 1e-15·I and 1e-20·I are inverted in f32 (det 1e-45 and 1e-60 would underflow
        // there without the rescaling).
        for k in [1e-15f32, 1e-20, 1e15] {
            let r = affine_inverse(Mat4::from_scale(Vec3::splat(k)));
            assert!(
                matches!(
                    r,
                    Ok(Inverse {
                        path: InversePath::F32,
                        ..
                    })
                ),
                "{k}: {r:?}"
            );
            let g = inverse(Mat4::from_diagonal(Vec4::splat(k)));
            assert!(
                matches!(
                    g,
                    Ok(Inverse {
                        path: InversePath::F32,
                        ..
                    })
                ),
                "{k}: {g:?}"
            );
        }
        // An inverse that cannot be represented is an overflow, not a singular matrix.
        let sub = DMat4::from_scale(DVec3::splat(1e-310));
        assert_eq!(
            affine_inverse_f64(sub).map(|i| i.path),
            Err(InverseError::Overflow)
        );
        let sub4 = DMat4::from_diagonal(DVec4::splat(1e-310));
        assert_eq!(
            inverse_f64(sub4).map(|i| i.path),
            Err(InverseError::Overflow)
        );
        // The general inverse of an affine matrix is the affine one: diag(1e-310, …, 1) has
        // κ∞ = 1e310 as a 4×4 matrix but is a uniform scale, whose inverse overflows.
        assert_eq!(
            inverse_f64(sub).map(|i| i.path),
            Err(InverseError::Overflow)
        );
        let m = DMat4::from_scale_rotation_translation(
            DVec3::splat(1e-110),
            DQuat::IDENTITY,
            DVec3::ZERO,
        );
        assert!(
            matches!(inverse_f64(m), Ok(Inverse { condition, .. }) if condition < 1.0 + 4.0 * f64::EPSILON)
        );
    }
}
