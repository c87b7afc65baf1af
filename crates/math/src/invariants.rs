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
//! Comparisons use a relative tolerance ([`DEFAULT_TOLERANCE`], 1e-12): an entry of `LᵀL −
//! s²I` counts as zero when it is below `tol·s²` (with `s²` the mean of the diagonal of `LᵀL`),
//! a projective row entry when it is below `tol·max|mᵢⱼ|`, and the determinant when
//! `|det L| ≤ tol·‖L‖^n`. 1e-12 is ~4500 ε: room for the roundings of a long product of
//! matrices, far below any deliberate scale or shear.

use std::fmt;

use glam::{DMat2, DMat3, DMat4};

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

/// Whether the Gram matrix `G = LᵀL` (given as its entries and dimension) is `s²I` and
/// whether `s² = 1`, within `tol`.
fn gram_checks(g: &[f64], n: usize, tol: f64) -> (bool, bool) {
    let s2 = (0..n).map(|i| g[i * n + i]).sum::<f64>() / n as f64;
    let scalar = (0..n).all(|i| {
        (0..n).all(|j| {
            let target = if i == j { s2 } else { 0.0 };
            (g[i * n + j] - target).abs() <= tol * s2
        })
    });
    (scalar && (s2 - 1.0).abs() <= tol, scalar)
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
    let scale = m.abs().to_cols_array().into_iter().fold(0.0, f64::max);
    let row = m.row(3);
    let affine = row.x.abs() <= tol * scale
        && row.y.abs() <= tol * scale
        && row.z.abs() <= tol * scale
        && row.w.abs() > tol * scale;
    let invertible = scale > 0.0 && m.determinant().abs() > tol * scale.powi(4);
    if !affine {
        return Ok(decide(false, invertible, false, false));
    }
    let l = DMat3::from_mat4(m) * (1.0 / row.w);
    let l_scale = l.abs().to_cols_array().into_iter().fold(0.0, f64::max);
    let l_invertible = l_scale > 0.0 && l.determinant().abs() > tol * l_scale.powi(3);
    let g = (l.transpose() * l).to_cols_array();
    let (identity, scalar) = gram_checks(&g, 3, tol);
    Ok(decide(true, invertible && l_invertible, identity, scalar))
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
    let scale = m.abs().to_cols_array().into_iter().fold(0.0, f64::max);
    let row = m.row(2);
    let affine =
        row.x.abs() <= tol * scale && row.y.abs() <= tol * scale && row.z.abs() > tol * scale;
    let invertible = scale > 0.0 && m.determinant().abs() > tol * scale.powi(3);
    if !affine {
        return Ok(decide(false, invertible, false, false));
    }
    let l = DMat2::from_cols(m.x_axis.truncate(), m.y_axis.truncate()) * (1.0 / row.z);
    let l_scale = l.abs().to_cols_array().into_iter().fold(0.0, f64::max);
    let l_invertible = l_scale > 0.0 && l.determinant().abs() > tol * l_scale.powi(2);
    let g = (l.transpose() * l).to_cols_array();
    let (identity, scalar) = gram_checks(&g, 2, tol);
    Ok(decide(true, invertible && l_invertible, identity, scalar))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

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
        // asserted but observed. The tolerances: entries ≤ ~10, a handful of roundings.
        let tol = 1e-12;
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
            assert_eq!(
                (d0 - d1).abs() < tol * 10.0,
                inv.distances,
                "{name}: distances"
            );
            // Angles at pts[0] of the triangle (pts[0], pts[1], pts[2]).
            let ang = |a: DVec3, b: DVec3, c: DVec3| (b - a).normalize().dot((c - a).normalize());
            let a0 = ang(pts[0], pts[1], pts[2]);
            let a1 = ang(f(pts[0]), f(pts[1]), f(pts[2]));
            assert_eq!((a0 - a1).abs() < tol * 10.0, inv.angles, "{name}: angles");
            // Parallel lines: two parallel segments stay parallel.
            let dir = pts[1] - pts[0];
            let e0 = f(pts[1]) - f(pts[0]);
            let e1 = f(pts[2] + dir) - f(pts[2]);
            let parallel = e0.normalize().cross(e1.normalize()).length() < tol * 10.0;
            assert_eq!(parallel, inv.parallel_lines, "{name}: parallel lines");
            // Normals: n ⊥ the plane's tangents; after transforming n by L itself, is it still
            // ⊥ the transformed tangents?
            let n = (pts[1] - pts[0]).cross(pts[2] - pts[0]);
            let ln = DMat3::from_mat4(m) * n;
            let t0 = f(pts[1]) - f(pts[0]);
            let t1 = f(pts[2]) - f(pts[0]);
            let perpendicular = ln.normalize().dot(t0.normalize()).abs() < tol * 10.0
                && ln.normalize().dot(t1.normalize()).abs() < tol * 10.0;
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
                < tol * 10.0;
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
}
