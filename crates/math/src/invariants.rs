//! What a transform preserves — the course's "PENSER: Que conserve chaque transformation?"
//! table (lines, parallel lines, distances, angles, normals, convexity), decided for any
//! homogeneous matrix.
//!
//! The decisions, for a matrix divided by its projective entry `w` when its last row is
//! `(0, …, 0, w)` (a homogeneous matrix and its multiples are the same map):
//!
//! | property | preserved when | why |
//! | --- | --- | --- |
//! | lines | the matrix is invertible | projective maps send lines to lines; a singular one collapses some to points |
//! | parallel lines | affine (last row `(0, …, 0, w)`) and invertible | a projective row makes parallels meet at a vanishing point |
//! | distances | affine with `LᵀL = I` (rigid motion) | `‖L(p − q)‖ = ‖p − q‖` for all `p, q` exactly then |
//! | angles | affine with `LᵀL = s²I` (similarity) | conformal linear part |
//! | normals (without inverse transpose) | affine with `LᵀL = s²I` | the correct normal map is `L⁻ᵀ`, parallel to `L` exactly when `L` is a similarity (the direction is right, the length is scaled by `s`) |
//! | convexity | affine (even singular) | affine images of segments are segments; a projective map splits sets that cross the plane sent to infinity |
//!
//! Comparisons use a relative tolerance ([`DEFAULT_TOLERANCE`], 1e-12), and every one of them is
//! invariant under the scale of the parts it does not concern — the size of the translation
//! never matters, nor does the overall scale of the linear part:
//! - **affine** when the projective row entries are below `tol·|w|` (the term `p·x/w` they add
//!   stays below `tol·‖x‖₁`) and `w ≠ 0`; the translation column plays no part;
//! - **invertible** when the Hadamard ratio `|det L| / ∏‖colⱼ(L)‖` of the linear part exceeds
//!   `tol`; the ratio is 1 for
//!   orthogonal columns of any lengths, so `Scale(1000, 0.001, 1)` is invertible and the flat
//!   `Scale(1, 1, 0)` is not. A projective matrix `[[L, t], [pᵀ, w]]` with a regular `L` is
//!   invertible when its Schur complement `w − pᵀL⁻¹t` is not within `tol` of the magnitudes it
//!   cancels (`det M = det L·(w − pᵀL⁻¹t)`, and composing with a translation, however large,
//!   changes nothing); with a singular `L`, when the Hadamard ratio of the whole matrix (after
//!   a power-of-two change of units balancing `t` against `p`) exceeds `tol`;
//! - **Gram tests**: an entry of `LᵀL − s²I` counts as zero when it is below `tol·s²` (with `s²`
//!   the mean of the diagonal of `LᵀL`, computed after an exact power-of-two rescaling of `L`),
//!   and rigid means additionally `|s²/w² − 1| ≤ tol`.
//!
//! 1e-12 is ~4500 ε: room for the roundings of a long product of matrices, far below any
//! deliberate scale or shear.

use std::fmt;

use glam::{DMat2, DMat3, DMat4};

use crate::float::{exponent_f64, ldexp_f64};

/// The relative tolerance of [`invariants_3d`] and [`invariants_2d`] (see the module docs).
pub const DEFAULT_TOLERANCE: f64 = 1e-12;

/// Errors of the invariant analysis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum InvariantsError {
    /// A matrix entry is NaN or infinite.
    #[error("non-finite matrix entry")]
    NonFinite,
}

/// Which of the course's properties a transform preserves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Invariants {
    /// Lines map to lines ("lignes").
    pub lines: bool,
    /// Parallel lines stay parallel ("lignes parallèles").
    pub parallel_lines: bool,
    /// Distances are unchanged ("distance").
    pub distances: bool,
    /// Angles are unchanged ("angles").
    pub angles: bool,
    /// Normals transformed by the matrix itself keep the right direction, so the inverse
    /// transpose is not needed ("normales").
    pub normals_without_inverse_transpose: bool,
    /// Convex sets stay convex ("convexité").
    pub convexity: bool,
}

impl Invariants {
    /// The six answers in table order: lines, parallel lines, distances, angles, normals,
    /// convexity.
    pub fn as_array(&self) -> [bool; 6] {
        [
            self.lines,
            self.parallel_lines,
            self.distances,
            self.angles,
            self.normals_without_inverse_transpose,
            self.convexity,
        ]
    }
}

/// The column headers of the table, in the order of [`Invariants::as_array`].
pub const COLUMNS: [&str; 6] = [
    "lines",
    "parallel lines",
    "distances",
    "angles",
    "normals",
    "convexity",
];

/// One table row: `✓`/`✗` per property, separated by `|`.
impl fmt::Display for Invariants {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let marks: Vec<&str> = self
            .as_array()
            .iter()
            .map(|&b| if b { "✓" } else { "✗" })
            .collect();
        write!(f, "{}", marks.join(" | "))
    }
}

/// A named set of rows printed as the course's table (Markdown).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InvariantsTable {
    /// `(transform name, its invariants)`, in display order.
    pub rows: Vec<(String, Invariants)>,
}

impl fmt::Display for InvariantsTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "| transform | {} |", COLUMNS.join(" | "))?;
        writeln!(f, "| --- |{}", " --- |".repeat(COLUMNS.len()))?;
        for (name, inv) in &self.rows {
            writeln!(f, "| {name} | {inv} |")?;
        }
        Ok(())
    }
}

/// The invariants decided from the pieces every dimension shares.
fn decide(
    affine: bool,
    invertible: bool,
    gram_is_identity: bool,
    gram_is_scalar: bool,
) -> Invariants {
    Invariants {
        lines: invertible,
        parallel_lines: affine && invertible,
        distances: affine && invertible && gram_is_identity,
        angles: affine && invertible && gram_is_scalar,
        normals_without_inverse_transpose: affine && invertible && gram_is_scalar,
        convexity: affine,
    }
}

/// `x / ‖x‖` for a column given as a slice, with the length taken after dividing by the largest
/// entry (so entries near 1e200 do not overflow the squares); `None` for a zero column.
fn unit_column<const N: usize>(c: [f64; N]) -> Option<[f64; N]> {
    let m = c.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if m == 0.0 {
        return None;
    }
    let scaled = c.map(|x| x / m);
    let len = scaled.iter().map(|x| x * x).sum::<f64>().sqrt();
    Some(scaled.map(|x| x / len))
}

/// The Hadamard ratio `|det A| / ∏‖aⱼ‖` of a square matrix given by its columns: 1 for
/// orthogonal columns, 0 for dependent ones, and unchanged when any column is scaled, so that
/// `Scale(1000, 0.001, 1)` and `Scale(1e-150)` are as invertible as the identity. Computed as
/// the determinant of the matrix with unit columns, which no scale can overflow.
fn hadamard_ratio2(cols: [[f64; 2]; 2]) -> f64 {
    match (unit_column(cols[0]), unit_column(cols[1])) {
        (Some(a), Some(b)) => DMat2::from_cols_array_2d(&[a, b]).determinant().abs(),
        _ => 0.0,
    }
}

/// [`hadamard_ratio2`] for 3×3.
fn hadamard_ratio3(cols: [[f64; 3]; 3]) -> f64 {
    match (
        unit_column(cols[0]),
        unit_column(cols[1]),
        unit_column(cols[2]),
    ) {
        (Some(a), Some(b), Some(c)) => DMat3::from_cols_array_2d(&[a, b, c]).determinant().abs(),
        _ => 0.0,
    }
}

/// [`hadamard_ratio2`] for 4×4.
fn hadamard_ratio4(cols: [[f64; 4]; 4]) -> f64 {
    match (
        unit_column(cols[0]),
        unit_column(cols[1]),
        unit_column(cols[2]),
        unit_column(cols[3]),
    ) {
        (Some(a), Some(b), Some(c), Some(d)) => {
            DMat4::from_cols_array_2d(&[a, b, c, d]).determinant().abs()
        }
        _ => 0.0,
    }
}

/// The power of two `λ = 2ᵏ` that balances the translation column `t` against the projective
/// row `p` of a homogeneous matrix under the change of units `S⁻¹MS`, `S = diag(λ, …, λ, 1)`:
/// `t ↦ t/λ` and `p ↦ λp`, so `k ≈ (log₂‖t‖ − log₂‖p‖)/2`. The similarity leaves the map (in
/// other units) and its determinant unchanged, but stops a huge translation from making the
/// matrix *look* singular to the Hadamard ratio. 0 when either part is zero.
fn balancing_exponent(t_max: f64, p_max: f64) -> i32 {
    if t_max == 0.0 || p_max == 0.0 {
        return 0;
    }
    (exponent_f64(t_max) - exponent_f64(p_max)) / 2
}

/// Invertibility of a projective matrix `M = [[L, t], [pᵀ, w]]` whose linear part `L` is
/// regular, from the Schur complement: composing with the translation `T(−L⁻¹t)` (always an
/// invertible map, whatever its size) gives `[[L, 0], [pᵀ, w′]]` with `w′ = w − pᵀL⁻¹t`, so
/// `det M = det L·w′` and the map is invertible exactly when `w′ ≠ 0`. `w′` is declared zero when
/// it is within `tol` of the magnitudes it cancels, `|w| + |p|·|L⁻¹t|`: a test invariant under
/// the size of the translation and under changes of units. `schur` returns `(w′, magnitude)`.
/// `None` when `L` is not regular or the values are not finite: the caller then falls back to
/// the Hadamard ratio of the whole matrix.
fn schur_invertible(
    linear_regular: bool,
    schur: impl FnOnce() -> (f64, f64),
    tol: f64,
) -> Option<bool> {
    if !linear_regular {
        return None;
    }
    let (w_prime, magnitude) = schur();
    (w_prime.is_finite() && magnitude.is_finite()).then(|| w_prime.abs() > tol * magnitude)
}

/// Whether `LᵀL = s²I` (within `tol·s²` entrywise) and whether additionally `s/|w| = 1` within
/// `tol`, for the linear part `L` given by its columns and the projective entry `w` it is to
/// be divided by. `L` is first scaled by the power of two that brings its largest entry into
/// `[1, 2)` (exact), so the Gram matrix neither overflows nor underflows and the comparisons
/// are relative to `L`'s own scale, whatever the translation.
fn gram_checks<const N: usize>(cols: [[f64; N]; N], w: f64, tol: f64) -> (bool, bool) {
    let max = cols.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    if max == 0.0 {
        return (false, false);
    }
    let e = exponent_f64(max);
    let c = cols.map(|col| col.map(|x| ldexp_f64(x, -e)));
    let g = |i: usize, j: usize| (0..N).map(|r| c[i][r] * c[j][r]).sum::<f64>();
    let s2 = (0..N).map(|i| g(i, i)).sum::<f64>() / N as f64;
    let scalar = (0..N).all(|i| {
        (0..N).all(|j| {
            let target = if i == j { s2 } else { 0.0 };
            (g(i, j) - target).abs() <= tol * s2
        })
    });
    // s = √s2·2ᵉ/|w|, the similarity ratio of the map; it overflows only for maps that are
    // nowhere near rigid, and then the comparison is simply false.
    let s = ldexp_f64(s2.sqrt(), e) / w.abs();
    (scalar && (s * s - 1.0).abs() <= tol, scalar)
}

/// The invariants of a 3D homogeneous matrix, with [`DEFAULT_TOLERANCE`].
///
/// # Errors
/// [`InvariantsError::NonFinite`] for NaN/∞ entries.
pub fn invariants_3d(m: DMat4) -> Result<Invariants, InvariantsError> {
    invariants_3d_with_tolerance(m, DEFAULT_TOLERANCE)
}

/// [`invariants_3d`] with an explicit relative tolerance.
///
/// # Errors
/// [`InvariantsError::NonFinite`] for NaN/∞ entries.
pub fn invariants_3d_with_tolerance(m: DMat4, tol: f64) -> Result<Invariants, InvariantsError> {
    if !m.is_finite() {
        return Err(InvariantsError::NonFinite);
    }
    let row = m.row(3);
    let (p_max, w) = (row.truncate().abs().max_element(), row.w);
    let cols = m.to_cols_array_2d();
    let linear = [0, 1, 2].map(|j| [cols[j][0], cols[j][1], cols[j][2]]);
    if !(w != 0.0 && p_max <= tol * w.abs()) {
        let l = DMat3::from_cols_array_2d(&linear);
        let (t, p) = (m.w_axis.truncate(), row.truncate());
        let invertible = match schur_invertible(
            hadamard_ratio3(linear) > tol,
            || {
                let e = exponent_f64(linear.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs())));
                // L⁻¹t = (2⁻ᵉL)⁻¹(2⁻ᵉt): the scaled inverse cannot overflow for a Hadamard-regular L.
                let y = (l * ldexp_f64(1.0, -e)).inverse() * (t * ldexp_f64(1.0, -e));
                (w - p.dot(y), w.abs() + p.abs().dot(y.abs()))
            },
            tol,
        ) {
            Some(b) => b,
            None => {
                let k = balancing_exponent(t.abs().max_element(), p_max);
                let mut b = cols;
                for (j, col) in b.iter_mut().enumerate() {
                    for (i, x) in col.iter_mut().enumerate() {
                        // (S⁻¹MS)ᵢⱼ = Mᵢⱼ·λ^([j<3] − [i<3]).
                        *x = ldexp_f64(*x, k * (i32::from(j < 3) - i32::from(i < 3)));
                    }
                }
                hadamard_ratio4(b) > tol
            }
        };
        return Ok(decide(false, invertible, false, false));
    }
    let (identity, scalar) = gram_checks(linear, w, tol);
    Ok(decide(
        true,
        hadamard_ratio3(linear) > tol,
        identity,
        scalar,
    ))
}

/// The invariants of a 2D homogeneous matrix, with [`DEFAULT_TOLERANCE`].
///
/// # Errors
/// [`InvariantsError::NonFinite`] for NaN/∞ entries.
pub fn invariants_2d(m: DMat3) -> Result<Invariants, InvariantsError> {
    invariants_2d_with_tolerance(m, DEFAULT_TOLERANCE)
}

/// [`invariants_2d`] with an explicit relative tolerance.
///
/// # Errors
/// [`InvariantsError::NonFinite`] for NaN/∞ entries.
pub fn invariants_2d_with_tolerance(m: DMat3, tol: f64) -> Result<Invariants, InvariantsError> {
    if !m.is_finite() {
        return Err(InvariantsError::NonFinite);
    }
    let row = m.row(2);
    let (p_max, w) = (row.x.abs().max(row.y.abs()), row.z);
    let cols = m.to_cols_array_2d();
    let linear = [0, 1].map(|j| [cols[j][0], cols[j][1]]);
    if !(w != 0.0 && p_max <= tol * w.abs()) {
        let l = DMat2::from_cols_array_2d(&linear);
        let (t, p) = (m.z_axis.truncate(), row.truncate());
        let invertible = match schur_invertible(
            hadamard_ratio2(linear) > tol,
            || {
                let e = exponent_f64(linear.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs())));
                let y = (l * ldexp_f64(1.0, -e)).inverse() * (t * ldexp_f64(1.0, -e));
                (w - p.dot(y), w.abs() + p.abs().dot(y.abs()))
            },
            tol,
        ) {
            Some(b) => b,
            None => {
                let k = balancing_exponent(t.abs().max_element(), p_max);
                let mut b = cols;
                for (j, col) in b.iter_mut().enumerate() {
                    for (i, x) in col.iter_mut().enumerate() {
                        *x = ldexp_f64(*x, k * (i32::from(j < 2) - i32::from(i < 2)));
                    }
                }
                hadamard_ratio3(b) > tol
            }
        };
        return Ok(decide(false, invertible, false, false));
    }
    let (identity, scalar) = gram_checks(linear, w, tol);
    Ok(decide(
        true,
        hadamard_ratio2(linear) > tol,
        identity,
        scalar,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec3, DVec4};

    const Y: bool = true;
    const N: bool = false;

    fn shear_xy(k: f64) -> DMat4 {
        // x' = x + k·y.
        let mut m = DMat4::IDENTITY;
        m.y_axis.x = k;
        m
    }

    /// The course's table rows plus uniform scale and a perspective matrix, each with the
    /// answers of the derivation in the module docs.
    fn course_rows() -> Vec<(&'static str, DMat4, [bool; 6])> {
        vec![
            (
                "scale (non-uniform)",
                DMat4::from_scale(DVec3::new(2.0, 0.5, 3.0)),
                [Y, Y, N, N, N, Y],
            ),
            (
                "rotation",
                DMat4::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.8),
                [Y, Y, Y, Y, Y, Y],
            ),
            (
                "translation",
                DMat4::from_translation(DVec3::new(1.0, -2.0, 5.0)),
                [Y, Y, Y, Y, Y, Y],
            ),
            ("shear", shear_xy(0.7), [Y, Y, N, N, N, Y]),
            (
                "uniform scale",
                DMat4::from_scale(DVec3::splat(2.5)),
                [Y, Y, N, Y, Y, Y],
            ),
            (
                "perspective",
                crate::camera::perspective_gl_f64(60.0, 1.0, 0.1, 100.0).unwrap_or(DMat4::NAN),
                [Y, N, N, N, N, N],
            ),
        ]
    }

    #[test]
    fn invariants_course_penser_table() {
        let mut table = InvariantsTable { rows: Vec::new() };
        for (name, m, expected) in course_rows() {
            let inv = invariants_3d(m).unwrap_or(Invariants {
                lines: false,
                parallel_lines: false,
                distances: false,
                angles: false,
                normals_without_inverse_transpose: false,
                convexity: false,
            });
            assert_eq!(inv.as_array(), expected, "{name}");
            table.rows.push((name.to_string(), inv));
        }
        let text = table.to_string();
        assert!(text.starts_with(
            "| transform | lines | parallel lines | distances | angles | normals | convexity |\n"
        ));
        assert!(text.contains("| rotation | ✓ | ✓ | ✓ | ✓ | ✓ | ✓ |"));
        assert!(text.contains("| shear | ✓ | ✓ | ✗ | ✗ | ✗ | ✓ |"));
        assert!(text.contains("| perspective | ✓ | ✗ | ✗ | ✗ | ✗ | ✗ |"));
    }

    #[test]
    fn invariants_decisions_agree_with_measurements() {
        // Check each decision against the map's action on points, so the table is not only
        // asserted but observed. `sep` separates rounding noise from a real change: measured
        // (these six matrices and points), every preserved quantity is ≤ 3.0e-16 (1.4 ε: entries
        // ≤ ~10 through a handful of roundings, then normalised) and every violated one ≥ 2.8e-2
        // (the non-uniform scale's second normal dot product). 1e-11 sits more than four orders
        // of magnitude from both.
        let sep = 1e-11;
        let pts = [
            DVec3::new(0.3, -1.2, -2.0),
            DVec3::new(1.5, 0.7, -3.1),
            DVec3::new(-0.8, 0.4, -1.7),
            DVec3::new(0.2, 0.9, -4.0),
        ];
        for (name, m, _) in course_rows() {
            let inv = invariants_3d(m).unwrap_or(Invariants {
                lines: false,
                parallel_lines: false,
                distances: false,
                angles: false,
                normals_without_inverse_transpose: false,
                convexity: false,
            });
            let f = |p: DVec3| m.project_point3(p);
            // Distances.
            let d0 = (pts[0] - pts[1]).length();
            let d1 = (f(pts[0]) - f(pts[1])).length();
            assert_eq!((d0 - d1).abs() < sep, inv.distances, "{name}: distances");
            // Angles at pts[0] of the triangle (pts[0], pts[1], pts[2]).
            let ang = |a: DVec3, b: DVec3, c: DVec3| (b - a).normalize().dot((c - a).normalize());
            let a0 = ang(pts[0], pts[1], pts[2]);
            let a1 = ang(f(pts[0]), f(pts[1]), f(pts[2]));
            assert_eq!((a0 - a1).abs() < sep, inv.angles, "{name}: angles");
            // Parallel lines: two parallel segments stay parallel.
            let dir = pts[1] - pts[0];
            let e0 = f(pts[1]) - f(pts[0]);
            let e1 = f(pts[2] + dir) - f(pts[2]);
            let parallel = e0.normalize().cross(e1.normalize()).length() < sep;
            assert_eq!(parallel, inv.parallel_lines, "{name}: parallel lines");
            // Normals: n ⊥ the plane's tangents; after transforming n by L itself, is it still
            // ⊥ the transformed tangents?
            let n = (pts[1] - pts[0]).cross(pts[2] - pts[0]);
            let ln = DMat3::from_mat4(m) * n;
            let t0 = f(pts[1]) - f(pts[0]);
            let t1 = f(pts[2]) - f(pts[0]);
            let perpendicular = ln.normalize().dot(t0.normalize()).abs() < sep
                && ln.normalize().dot(t1.normalize()).abs() < sep;
            assert_eq!(
                perpendicular, inv.normals_without_inverse_transpose,
                "{name}: normals"
            );
            // Lines: the midpoint stays on the image line (collinearity).
            let mid = f((pts[0] + pts[3]) / 2.0);
            let on_line = (mid - f(pts[0]))
                .normalize()
                .cross((f(pts[3]) - f(pts[0])).normalize())
                .length()
                < sep;
            assert!(
                on_line,
                "{name}: lines always preserved by invertible projective maps"
            );
        }
    }

    #[test]
    fn invariants_convexity_fails_across_vanishing_plane() {
        // A segment from in front of the camera to behind it: its perspective image is not
        // the segment between the images (it passes through infinity), so convexity is lost.
        let m = crate::camera::perspective_gl_f64(60.0, 1.0, 0.1, 100.0).unwrap_or(DMat4::NAN);
        let (a, b) = (DVec3::new(0.5, 0.0, -1.0), DVec3::new(0.5, 0.0, 1.0));
        let mid = m.project_point3(a.lerp(b, 0.75));
        let (fa, fb) = (m.project_point3(a), m.project_point3(b));
        // The image of a point between a and b lies outside the segment [fa, fb] in x.
        let (lo, hi) = (fa.x.min(fb.x), fa.x.max(fb.x));
        assert!(mid.x < lo || mid.x > hi, "{fa} {fb} {mid}");
        assert!(!invariants_3d(m).map(|i| i.convexity).unwrap_or(true));
    }

    #[test]
    fn invariants_2d_course_examples_and_homogeneous_scale() {
        // The course's 2D matrices: (x, y) ↦ (−x, −y) is a rotation (rigid); the second is a
        // reflection with uniform scale 2 (a similarity, not rigid).
        let pr = DMat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]);
        let rs = DMat3::from_cols_array(&[0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.5]);
        assert_eq!(
            invariants_2d(pr).map(|i| i.as_array()),
            Ok([Y, Y, Y, Y, Y, Y])
        );
        assert_eq!(
            invariants_2d(rs).map(|i| i.as_array()),
            Ok([Y, Y, N, Y, Y, Y])
        );
        // A multiple of a rigid 3D motion is the same rigid motion.
        let rigid = DMat4::from_translation(DVec3::X) * DMat4::from_rotation_y(0.4);
        assert_eq!(invariants_3d(rigid * -3.0).map(|i| i.distances), Ok(true));
        // Singular affine: keeps convexity only.
        let flat = DMat4::from_scale(DVec3::new(1.0, 1.0, 0.0));
        assert_eq!(
            invariants_3d(flat).map(|i| i.as_array()),
            Ok([N, N, N, N, N, Y])
        );
        assert_eq!(invariants_3d(DMat4::NAN), Err(InvariantsError::NonFinite));
        let mut p2 = DMat3::IDENTITY;
        p2.x_axis.z = 0.5;
        assert_eq!(invariants_2d(p2).map(|i| i.parallel_lines), Ok(false));
    }

    /// All six properties, for maps that preserve everything.
    const ALL: [bool; 6] = [Y, Y, Y, Y, Y, Y];

    #[test]
    fn invariants_independent_of_translation_size() {
        // A translation preserves everything however far it moves (review D1: Tr(1000,0,0) was
        // reported as preserving no metric property and Tr(2e12,0,0) as losing convexity,
        // because the tolerance was scaled by the translation entries). Rotations composed with
        // huge translations likewise, and in 2D.
        for x in [1.0, 1e3, 2e12, 1e100, 1e300] {
            let tr = DMat4::from_translation(DVec3::new(x, -x, 0.5 * x));
            assert_eq!(invariants_3d(tr).map(|i| i.as_array()), Ok(ALL), "Tr({x})");
            let rt = tr * DMat4::from_rotation_z(0.3);
            assert_eq!(
                invariants_3d(rt).map(|i| i.as_array()),
                Ok(ALL),
                "Tr·Rot({x})"
            );
            let tr2 = DMat3::from_translation(glam::DVec2::new(x, 3.0));
            assert_eq!(
                invariants_2d(tr2).map(|i| i.as_array()),
                Ok(ALL),
                "2D Tr({x})"
            );
        }
    }

    #[test]
    fn invariants_invertibility_is_scale_invariant() {
        // Scale(1000, 0.001, 1) has κ = 1e6 but is perfectly invertible (review D1: reported
        // singular because det = 1 was compared with tol·1000³). So are uniform scales of any
        // size, and a perspective matrix composed with a huge translation.
        let s = DMat4::from_scale(DVec3::new(1000.0, 0.001, 1.0));
        assert_eq!(
            invariants_3d(s).map(|i| i.as_array()),
            Ok([Y, Y, N, N, N, Y])
        );
        for k in [1e-150, 1e-20, 1e20, 1e150] {
            let u = DMat4::from_scale(DVec3::splat(k));
            assert_eq!(
                invariants_3d(u).map(|i| i.as_array()),
                Ok([Y, Y, N, Y, Y, Y]),
                "Scale({k})"
            );
        }
        let persp = crate::camera::perspective_gl_f64(60.0, 1.0, 0.1, 100.0).unwrap_or(DMat4::NAN);
        for x in [1e3, 1e12] {
            let m = persp * DMat4::from_translation(DVec3::new(x, 0.0, 0.0));
            assert_eq!(
                invariants_3d(m).map(|i| i.as_array()),
                Ok([Y, N, N, N, N, N]),
                "persp·Tr({x})"
            );
        }
        // A truly singular map stays singular at any scale, and a rank-2 projective one too.
        for k in [1e-100, 1.0, 1e100] {
            let flat = DMat4::from_scale(DVec3::new(k, k, 0.0));
            assert_eq!(invariants_3d(flat).map(|i| i.lines), Ok(false), "flat {k}");
        }
        let mut proj_flat = persp;
        proj_flat.x_axis = DVec4::ZERO;
        assert_eq!(invariants_3d(proj_flat).map(|i| i.lines), Ok(false));
        // 2D: (x, y, 1) ↦ (1, y, x) has a singular linear part but is an invertible projective
        // map (a permutation: the Hadamard fallback); (x, y, 1) ↦ (x + 1, y, x + 1) has a regular
        // linear part and a zero Schur complement 1 − 1·1 (det = 0).
        let swap = DMat3::from_cols(DVec3::Z, DVec3::Y, DVec3::X);
        assert_eq!(invariants_2d(swap).map(|i| i.lines), Ok(true));
        let singular = DMat3::from_cols(
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::Y,
            DVec3::new(1.0, 0.0, 1.0),
        );
        assert_eq!(invariants_2d(singular).map(|i| i.lines), Ok(false));
        assert_eq!(invariants_2d(singular * 1e200).map(|i| i.lines), Ok(false));
    }
}
