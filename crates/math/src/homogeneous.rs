//! Homogeneous coordinates ("LES COORDONNÉES HOMOGÈNES", "LA MATRICE AUGMENTÉE", "LES
//! TRANSFORMATIONS").
//!
//! - [`w_divide`] `(x, y, z, w) ↦ (x/w, y/w, z/w)`, with `w = 0` reported as
//!   [`HomogeneousError::AtInfinity`] (a point at infinity, i.e. a direction) instead of ∞/NaN;
//!   2D ([`w_divide_2d`]) and f32 ([`w_divide_f32`]) twins.
//! - "Pas 1-à-1!": `λ·v` is the same Euclidean point for every `λ ≠ 0`;
//!   [`same_projective_point`] decides that.
//! - The augmented matrix `[[L, b], [0, 1]]`: [`augmented`], [`split_augmented`] (and `_2d`).
//! - [`describe_2d`]: what a 2D homogeneous matrix does geometrically, as data
//!   ([`Description2d`]) and as a sentence (`Display`). The matrix is first divided by its
//!   projective entry when the last row is `(0, 0, w)` — a homogeneous matrix and its multiples
//!   are the same transformation — then the 2×2 linear part is classified (identity, rotation by
//!   θ, reflection across a line through the origin at angle φ, either combined with a uniform
//!   scale; axis-aligned scale; shear; general map as rotation·scale·rotation; singular) and the
//!   translation is reported.
//!
//! The course's two examples decode as the slide intends:
//! `[[1,0,0],[0,1,0],[0,0,−1]]` sends `(x, y, 1)` to `(x, y, −1) ≡ (−x, −y, 1)`: a point
//! reflection through the origin, i.e. a rotation by 180°; `[[0,1,0],[1,0,0],[0,0,0.5]]` sends
//! `(x, y, 1)` to `(y, x, 0.5) ≡ (2y, 2x, 1)`: the reflection across `y = x` combined with a
//! uniform scale by 2.

use std::fmt;

use glam::{DMat2, DMat3, DMat4, DVec2, DVec3, DVec4, Vec3, Vec4};

use crate::float::sin_cos_deg;

/// Errors of the homogeneous divide and of the decoder.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum HomogeneousError {
    /// `w = 0`: the homogeneous vector is a point at infinity, the direction given.
    #[error("w = 0: point at infinity in direction {direction}")]
    AtInfinity {
        /// The direction `(x, y, z)` (or `(x, y, 0)` in 2D) of the point at infinity.
        direction: DVec3,
    },
    /// A coordinate is NaN or infinite, or the divide overflowed.
    #[error("non-finite homogeneous coordinate or result")]
    NonFinite,
}

/// The point `(x, y, z, 1)` of a Euclidean position.
pub fn point(p: DVec3) -> DVec4 {
    p.extend(1.0)
}

/// The direction (point at infinity) `(x, y, z, 0)` of a vector.
pub fn direction(v: DVec3) -> DVec4 {
    v.extend(0.0)
}

/// The Euclidean point `(x/w, y/w, z/w)` of a homogeneous vector.
///
/// # Errors
/// [`HomogeneousError::AtInfinity`] when `w = 0` (the input is a direction),
/// [`HomogeneousError::NonFinite`] for NaN/∞ input or a divide that overflows.
pub fn w_divide(h: DVec4) -> Result<DVec3, HomogeneousError> {
    if !h.is_finite() {
        return Err(HomogeneousError::NonFinite);
    }
    if h.w == 0.0 {
        return Err(HomogeneousError::AtInfinity {
            direction: h.truncate(),
        });
    }
    let p = h.truncate() / h.w;
    if p.is_finite() {
        Ok(p)
    } else {
        Err(HomogeneousError::NonFinite)
    }
}

/// The 2D twin of [`w_divide`]: `(x, y, w) ↦ (x/w, y/w)`.
///
/// # Errors
/// As [`w_divide`]; the direction of a point at infinity is reported as `(x, y, 0)`.
pub fn w_divide_2d(h: DVec3) -> Result<DVec2, HomogeneousError> {
    w_divide(DVec4::new(h.x, h.y, 0.0, h.z)).map(DVec3::truncate)
}

/// The f32 twin of [`w_divide`] (the fast path of the pipeline's perspective divide).
///
/// # Errors
/// As [`w_divide`].
pub fn w_divide_f32(h: Vec4) -> Result<Vec3, HomogeneousError> {
    if !h.is_finite() {
        return Err(HomogeneousError::NonFinite);
    }
    if h.w == 0.0 {
        return Err(HomogeneousError::AtInfinity {
            direction: h.truncate().as_dvec3(),
        });
    }
    let p = h.truncate() / h.w;
    if p.is_finite() {
        Ok(p)
    } else {
        Err(HomogeneousError::NonFinite)
    }
}

/// Whether two homogeneous vectors are the same projective point ("pas 1-à-1": `b = λ·a` for
/// some `λ ≠ 0`), to within `rel_tol`: both are scaled to unit length and compared up to sign.
/// The zero vector is no point and is never equal to anything.
pub fn same_projective_point(a: DVec4, b: DVec4, rel_tol: f64) -> bool {
    let (la, lb) = (a.length(), b.length());
    if la == 0.0 || lb == 0.0 || !la.is_finite() || !lb.is_finite() {
        return false;
    }
    let (ua, ub) = (a / la, b / lb);
    (ua - ub).length() <= rel_tol || (ua + ub).length() <= rel_tol
}

/// The augmented affine matrix `[[L, b], [0, 1]]` (course: "LA MATRICE AUGMENTÉE"): the linear
/// part `L` and the translation `b` in one 4×4 matrix acting on `(x, y, z, 1)`.
pub fn augmented(linear: DMat3, b: DVec3) -> DMat4 {
    DMat4::from_cols(
        linear.x_axis.extend(0.0),
        linear.y_axis.extend(0.0),
        linear.z_axis.extend(0.0),
        b.extend(1.0),
    )
}

/// The `(L, b)` of an augmented matrix, or `None` when the last row is not exactly
/// `(0, 0, 0, 1)` (a projective, not affine, matrix).
pub fn split_augmented(m: DMat4) -> Option<(DMat3, DVec3)> {
    if m.row(3) != DVec4::W {
        return None;
    }
    Some((DMat3::from_mat4(m), m.w_axis.truncate()))
}

/// The 2D augmented matrix `[[L, b], [0, 1]]` (3×3).
pub fn augmented_2d(linear: DMat2, b: DVec2) -> DMat3 {
    DMat3::from_cols(
        linear.x_axis.extend(0.0),
        linear.y_axis.extend(0.0),
        b.extend(1.0),
    )
}

/// The `(L, b)` of a 2D augmented matrix, or `None` when the last row is not `(0, 0, 1)`.
pub fn split_augmented_2d(m: DMat3) -> Option<(DMat2, DVec2)> {
    if m.row(2) != DVec3::Z {
        return None;
    }
    Some((
        DMat2::from_cols(m.x_axis.truncate(), m.y_axis.truncate()),
        m.z_axis.truncate(),
    ))
}

/// What the 2×2 linear part of a 2D affine map does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Linear2d {
    /// Nothing: the identity.
    Identity,
    /// Rotation by `angle_deg` ∈ (−180°, 180°] (counter-clockwise), combined with a uniform
    /// scale by `scale > 0` (1 for a pure rotation). 180° is the point reflection through the
    /// origin.
    Rotation {
        /// The rotation angle in degrees.
        angle_deg: f64,
        /// The uniform scale factor (positive).
        scale: f64,
    },
    /// Reflection across the line through the origin at `line_angle_deg` ∈ (−90°, 90°] from
    /// the x axis, combined with a uniform scale by `scale > 0`.
    Reflection {
        /// The angle of the mirror line in degrees.
        line_angle_deg: f64,
        /// The uniform scale factor (positive).
        scale: f64,
    },
    /// Axis-aligned (non-uniform) scale `diag(sx, sy)`; a negative factor also mirrors that axis.
    Scale {
        /// Factor along x.
        sx: f64,
        /// Factor along y.
        sy: f64,
    },
    /// Shear `[[1, kx], [ky, 1]]` with exactly one of `kx` (x += kx·y) and `ky` (y += ky·x) non-zero.
    Shear {
        /// The x-shear factor: `x' = x + kx·y`.
        kx: f64,
        /// The y-shear factor: `y' = y + ky·x`.
        ky: f64,
    },
    /// Any other invertible map, as its singular value decomposition
    /// `Rot(after_deg)·diag(s1, s2)·Rot(before_deg)`, `s1 ≥ |s2|`, `s2 < 0` when it mirrors.
    General {
        /// The rotation applied last, degrees.
        after_deg: f64,
        /// The larger singular value.
        s1: f64,
        /// The smaller singular value, negative for an orientation-reversing map.
        s2: f64,
        /// The rotation applied first, degrees.
        before_deg: f64,
    },
    /// Not invertible: collapses the plane onto a line (`rank 1`) or a point (`rank 0`).
    Singular {
        /// The rank of the linear part (0 or 1).
        rank: u8,
    },
}

/// What a 2D homogeneous matrix does, as decoded by [`describe_2d`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Description2d {
    /// An affine map `p ↦ L·p + t` (after dividing the matrix by `normalized_by`).
    Affine {
        /// The entry `w` of the last row `(0, 0, w)` the matrix was divided by (1 if none).
        normalized_by: f64,
        /// The linear part.
        linear: Linear2d,
        /// The translation, applied after the linear part (zero when none).
        translation: DVec2,
    },
    /// A genuinely projective map: the last row `row` is not of the form `(0, 0, w)`.
    Projective {
        /// The last row of the matrix.
        row: DVec3,
    },
    /// The last row is zero: every point is sent to infinity.
    ToInfinity,
}

/// The default relative tolerance of [`describe_2d`]: projective entries below `1e-12·|w|`,
/// linear-part entries below `1e-12 · max|Lᵢⱼ|` and a translation component below
/// `1e-12·max|tᵢ|` are zero, and ratios within 1e-12 of each other equal. It is ~4500 ε, room for the roundings of a
/// long product of matrices while still resolving any deliberate shear or scale difference.
pub const DESCRIBE_TOLERANCE: f64 = 1e-12;

/// Decode what the 2D homogeneous matrix `m` does, with the default tolerance
/// [`DESCRIBE_TOLERANCE`]. See the module docs.
///
/// # Errors
/// [`HomogeneousError::NonFinite`] for NaN/∞ entries.
pub fn describe_2d(m: DMat3) -> Result<Description2d, HomogeneousError> {
    describe_2d_with_tolerance(m, DESCRIBE_TOLERANCE)
}

/// [`describe_2d`] with an explicit relative tolerance.
///
/// # Errors
/// [`HomogeneousError::NonFinite`] for NaN/∞ entries.
pub fn describe_2d_with_tolerance(
    m: DMat3,
    rel_tol: f64,
) -> Result<Description2d, HomogeneousError> {
    if !m.is_finite() {
        return Err(HomogeneousError::NonFinite);
    }
    let row = m.row(2);
    // The projective entries multiply coordinates where w multiplies 1, so they are judged
    // against w alone: p·x/w stays below rel_tol·‖x‖₁. The translation column and the linear
    // part have other units (a length, a ratio) and play no part.
    let (p_max, w) = (row.x.abs().max(row.y.abs()), row.z);
    if w == 0.0 {
        return Ok(if p_max == 0.0 {
            Description2d::ToInfinity
        } else {
            Description2d::Projective { row }
        });
    }
    if p_max > rel_tol * w.abs() {
        return Ok(Description2d::Projective { row });
    }
    // A homogeneous matrix and its non-zero multiples are the same map: divide by w so the
    // last row is (0, 0, 1).
    // (Divided entry by entry: 1/w alone may overflow for a subnormal w.)
    let n = DMat3::from_cols(m.x_axis / w, m.y_axis / w, m.z_axis / w);
    if !n.is_finite() {
        return Err(HomogeneousError::NonFinite);
    }
    let l = DMat2::from_cols(n.x_axis.truncate(), n.y_axis.truncate());
    let t = n.z_axis.truncate();
    // Rounding noise in one translation component is judged against the other component,
    // never against the linear part (a length cannot be compared with a ratio).
    let t_scale = t.abs().max_element();
    let zero_noise = |x: f64| if x.abs() <= rel_tol * t_scale { 0.0 } else { x };
    let translation = DVec2::new(zero_noise(t.x), zero_noise(t.y));
    Ok(Description2d::Affine {
        normalized_by: w,
        linear: classify_linear_2d(l, rel_tol),
        translation,
    })
}

/// An angle in degrees from `atan2`, mapped to `(−180, 180]` (exact at the quadrant values,
/// where `atan2` is exact).
fn atan2_deg(y: f64, x: f64) -> f64 {
    let a = y.atan2(x).to_degrees();
    if a <= -180.0 { a + 360.0 } else { a }
}

/// Classify a 2×2 linear map. `[[a, b], [c, d]]` below is row-major: `a = L₀₀`, `b = L₀₁`.
fn classify_linear_2d(l: DMat2, rel_tol: f64) -> Linear2d {
    let (a, b, c, d) = (l.x_axis.x, l.y_axis.x, l.x_axis.y, l.y_axis.y);
    let scale = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
    if scale == 0.0 {
        return Linear2d::Singular { rank: 0 };
    }
    let tol = rel_tol * scale;
    let zero = |x: f64| x.abs() <= tol;
    let det = crate::float::difference_of_products_f64(a, d, b, c);
    if det.abs() <= rel_tol * scale * scale {
        return Linear2d::Singular { rank: 1 };
    }
    if zero(a - 1.0) && zero(b) && zero(c) && zero(d - 1.0) {
        return Linear2d::Identity;
    }
    // A similarity s·Q (Q orthogonal) has columns of equal length that are orthogonal:
    // rotations are [[a, −c], [c, a]], reflections [[a, c], [c, −a]].
    if det > 0.0 && zero(a - d) && zero(b + c) {
        return Linear2d::Rotation {
            angle_deg: atan2_deg(c, a),
            scale: a.hypot(c),
        };
    }
    if det < 0.0 && zero(a + d) && zero(b - c) {
        // Q = [[cos 2φ, sin 2φ], [sin 2φ, −cos 2φ]]: 2φ = atan2(c, a), φ ∈ (−90, 90].
        return Linear2d::Reflection {
            line_angle_deg: atan2_deg(c, a) / 2.0,
            scale: a.hypot(c),
        };
    }
    if zero(b) && zero(c) {
        return Linear2d::Scale { sx: a, sy: d };
    }
    if zero(a - 1.0) && zero(d - 1.0) && (zero(b) || zero(c)) {
        return Linear2d::Shear {
            kx: if zero(b) { 0.0 } else { b },
            ky: if zero(c) { 0.0 } else { c },
        };
    }
    // General case: the closed-form 2×2 SVD (Blinn, "Consider the lowly 2×2 matrix", 1996).
    // With E = (a+d)/2, F = (a−d)/2, G = (c+b)/2, H = (c−b)/2, the map is
    // Rot((α+β)/2)·diag(Q+R, Q−R)·Rot((β−α)/2) where Q = hypot(E, H), R = hypot(F, G),
    // α = atan2(G, F), β = atan2(H, E).
    let (e, f, g, h) = ((a + d) / 2.0, (a - d) / 2.0, (c + b) / 2.0, (c - b) / 2.0);
    let (q, r) = (e.hypot(h), f.hypot(g));
    let (alpha, beta) = (g.atan2(f), h.atan2(e));
    Linear2d::General {
        after_deg: ((alpha + beta) / 2.0).to_degrees(),
        s1: q + r,
        s2: q - r,
        before_deg: ((beta - alpha) / 2.0).to_degrees(),
    }
}

/// The 2×2 rotation by `deg` degrees.
fn rot2(deg: f64) -> DMat2 {
    let (s, c) = sin_cos_deg(deg);
    DMat2::from_cols(DVec2::new(c, s), DVec2::new(-s, c))
}

impl Linear2d {
    /// The 2×2 matrix this description stands for (rebuilt from the decoded parameters, so a
    /// test can check the decoding against the original matrix). `None` for singular maps,
    /// whose description does not determine the matrix.
    pub fn to_matrix(&self) -> Option<DMat2> {
        Some(match *self {
            Linear2d::Identity => DMat2::IDENTITY,
            Linear2d::Rotation { angle_deg, scale } => rot2(angle_deg) * scale,
            Linear2d::Reflection {
                line_angle_deg,
                scale,
            } => {
                let (s, c) = sin_cos_deg(2.0 * line_angle_deg);
                DMat2::from_cols(DVec2::new(c, s), DVec2::new(s, -c)) * scale
            }
            Linear2d::Scale { sx, sy } => DMat2::from_diagonal(DVec2::new(sx, sy)),
            Linear2d::Shear { kx, ky } => {
                DMat2::from_cols(DVec2::new(1.0, ky), DVec2::new(kx, 1.0))
            }
            Linear2d::General {
                after_deg,
                s1,
                s2,
                before_deg,
            } => rot2(after_deg) * DMat2::from_diagonal(DVec2::new(s1, s2)) * rot2(before_deg),
            Linear2d::Singular { .. } => return None,
        })
    }
}

impl Description2d {
    /// The normalised 3×3 matrix (last row `(0, 0, 1)`) this description stands for, or `None`
    /// when it is not an invertible affine map.
    pub fn to_matrix(&self) -> Option<DMat3> {
        match self {
            Description2d::Affine {
                linear,
                translation,
                ..
            } => linear.to_matrix().map(|l| augmented_2d(l, *translation)),
            _ => None,
        }
    }

    /// The image of the point `p` under the described map, or `None` when the map is not an
    /// invertible affine one.
    pub fn apply(&self, p: DVec2) -> Option<DVec2> {
        self.to_matrix().map(|m| m.transform_point2(p))
    }
}

/// A number for a sentence: rounded to 12 significant digits (so that the rounding noise of a
/// computed angle or scale does not show, while 1e-7 and 2e12 keep their value), then printed
/// in the shortest form that reads back as that rounded value — positional between 1e-4 and
/// 1e6, scientific (`1e-7`, `2.5e12`) outside; `-0` is printed `0`.
fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    let r: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    if (1e-4..1e6).contains(&r.abs()) {
        format!("{r}")
    } else {
        format!("{r:e}")
    }
}

/// The name of the mirror line through the origin at `phi` degrees.
fn line_name(phi: f64) -> String {
    let close = |x: f64| (phi - x).abs() < 1e-9;
    if close(0.0) {
        "the x axis (y = 0)".to_string()
    } else if close(90.0) {
        "the y axis (x = 0)".to_string()
    } else if close(45.0) {
        "the line y = x".to_string()
    } else if close(-45.0) {
        "the line y = −x".to_string()
    } else {
        format!("the line through the origin at {}°", num(phi))
    }
}

impl fmt::Display for Linear2d {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let with_scale = |s: f64| {
            if (s - 1.0).abs() < 1e-9 {
                String::new()
            } else {
                format!(" combined with a uniform scale by {}", num(s))
            }
        };
        match *self {
            Linear2d::Identity => write!(f, "the identity"),
            Linear2d::Rotation { angle_deg, scale } if (angle_deg - 180.0).abs() < 1e-9 => write!(
                f,
                "a point reflection through the origin (rotation by 180°){}",
                with_scale(scale)
            ),
            Linear2d::Rotation { angle_deg, scale } if (angle_deg).abs() < 1e-9 => {
                write!(f, "a uniform scale by {}", num(scale))
            }
            Linear2d::Rotation { angle_deg, scale } => write!(
                f,
                "a rotation by {}° about the origin{}",
                num(angle_deg),
                with_scale(scale)
            ),
            Linear2d::Reflection {
                line_angle_deg,
                scale,
            } => write!(
                f,
                "a reflection across {}{}",
                line_name(line_angle_deg),
                with_scale(scale)
            ),
            Linear2d::Scale { sx, sy } => {
                write!(f, "a non-uniform scale by ({}, {})", num(sx), num(sy))
            }
            Linear2d::Shear { kx, ky } => {
                if ky == 0.0 {
                    write!(f, "a shear along x (x' = x + {}·y)", num(kx))
                } else {
                    write!(f, "a shear along y (y' = y + {}·x)", num(ky))
                }
            }
            Linear2d::General {
                after_deg,
                s1,
                s2,
                before_deg,
            } => write!(
                f,
                "a general linear map: rotation by {}°, then scale by ({}, {}), then rotation by {}°",
                num(before_deg),
                num(s1),
                num(s2),
                num(after_deg)
            ),
            Linear2d::Singular { rank: 1 } => {
                write!(f, "a singular map collapsing the plane onto a line")
            }
            Linear2d::Singular { .. } => {
                write!(f, "a singular map collapsing the plane to a point")
            }
        }
    }
}

impl fmt::Display for Description2d {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Description2d::Affine {
                normalized_by,
                linear,
                translation,
            } => {
                let linear_is_identity = matches!(linear, Linear2d::Identity);
                match (linear_is_identity, *translation == DVec2::ZERO) {
                    (true, true) => write!(f, "the identity")?,
                    (true, false) => write!(
                        f,
                        "a translation by ({}, {})",
                        num(translation.x),
                        num(translation.y)
                    )?,
                    (false, true) => write!(f, "{linear}")?,
                    (false, false) => write!(
                        f,
                        "{linear}, then a translation by ({}, {})",
                        num(translation.x),
                        num(translation.y)
                    )?,
                }
                if *normalized_by != 1.0 {
                    write!(
                        f,
                        " (after dividing the matrix by its projective entry w = {})",
                        num(*normalized_by)
                    )?;
                }
                Ok(())
            }
            Description2d::Projective { row } => write!(
                f,
                "a projective (perspective) map with last row ({}, {}, {}): lines stay lines, parallels may meet",
                num(row.x),
                num(row.y),
                num(row.z)
            ),
            Description2d::ToInfinity => {
                write!(
                    f,
                    "a degenerate map sending every point to infinity (last row zero)"
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The course's two matrices, written row by row as on the slide.
    fn course_matrices() -> [DMat3; 2] {
        [
            DMat3::from_cols_array_2d(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
                .transpose(),
            DMat3::from_cols_array_2d(&[[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.5]])
                .transpose(),
        ]
    }

    /// The Euclidean image of `p` under a homogeneous 3×3 matrix, by the w-divide.
    fn act(m: DMat3, p: DVec2) -> DVec2 {
        w_divide_2d(m * p.extend(1.0)).unwrap_or(DVec2::NAN)
    }

    #[test]
    fn describe_2d_course_point_reflection() {
        let [m, _] = course_matrices();
        let d = describe_2d(m).unwrap_or(Description2d::ToInfinity);
        assert_eq!(
            d,
            Description2d::Affine {
                normalized_by: -1.0,
                linear: Linear2d::Rotation {
                    angle_deg: 180.0,
                    scale: 1.0
                },
                translation: DVec2::ZERO,
            }
        );
        assert_eq!(
            d.to_string(),
            "a point reflection through the origin (rotation by 180°) \
             (after dividing the matrix by its projective entry w = -1)"
        );
        // (x, y, 1) ↦ (x, y, −1) ≡ (−x, −y): the action on points.
        for p in [DVec2::new(3.0, -2.0), DVec2::new(0.5, 7.0), DVec2::ZERO] {
            assert_eq!(act(m, p), -p);
            assert_eq!(d.apply(p), Some(-p));
        }
    }

    #[test]
    fn describe_2d_course_reflection_and_scale() {
        let [_, m] = course_matrices();
        let d = describe_2d(m).unwrap_or(Description2d::ToInfinity);
        match d {
            Description2d::Affine {
                normalized_by,
                linear:
                    Linear2d::Reflection {
                        line_angle_deg,
                        scale,
                    },
                translation,
            } => {
                assert_eq!(normalized_by, 0.5);
                // atan2(2, 0) is π/2 rounded, which to_degrees turns into exactly 90 (the rounding
                // errors cancel), so the halved angle is exactly 45: asserted exactly.
                assert_eq!(line_angle_deg, 45.0);
                assert_eq!(scale, 2.0);
                assert_eq!(translation, DVec2::ZERO);
            }
            other => panic!("wrong decoding: {other:?}"),
        }
        assert_eq!(
            d.to_string(),
            "a reflection across the line y = x combined with a uniform scale by 2 \
             (after dividing the matrix by its projective entry w = 0.5)"
        );
        // (x, y, 1) ↦ (y, x, 0.5) ≡ (2y, 2x).
        for p in [DVec2::new(3.0, -2.0), DVec2::new(0.5, 7.0)] {
            assert_eq!(act(m, p), DVec2::new(2.0 * p.y, 2.0 * p.x));
            let via_description = d.apply(p).unwrap_or(DVec2::NAN);
            // Exact: the decoded angle is exactly 45° (below), sin_cos_deg(90°) is exact, and
            // the scale 2 and the coordinates are dyadic.
            assert_eq!(via_description, act(m, p));
        }
    }

    #[test]
    fn describe_2d_each_kind() {
        let tr = DVec2::new(2.0, -3.0);
        let cases: [(DMat2, &str); 8] = [
            (rot2(30.0), "a rotation by 30° about the origin"),
            (
                rot2(-90.0) * 3.0,
                "a rotation by -90° about the origin combined with a uniform scale by 3",
            ),
            (
                DMat2::from_diagonal(DVec2::new(2.0, 2.0)),
                "a uniform scale by 2",
            ),
            (
                DMat2::from_diagonal(DVec2::new(2.0, 0.5)),
                "a non-uniform scale by (2, 0.5)",
            ),
            (
                DMat2::from_diagonal(DVec2::new(1.0, -1.0)),
                "a reflection across the x axis (y = 0)",
            ),
            (
                DMat2::from_cols(DVec2::new(1.0, 0.0), DVec2::new(0.5, 1.0)),
                "a shear along x (x' = x + 0.5·y)",
            ),
            (
                DMat2::from_cols(DVec2::new(1.0, 2.0), DVec2::new(2.0, 4.0)),
                "a singular map collapsing the plane onto a line",
            ),
            (DMat2::IDENTITY, "the identity"),
        ];
        for (l, sentence) in cases {
            let d = describe_2d(augmented_2d(l, DVec2::ZERO)).unwrap_or(Description2d::ToInfinity);
            assert_eq!(d.to_string(), sentence);
            let dt = describe_2d(augmented_2d(l, tr)).unwrap_or(Description2d::ToInfinity);
            if sentence == "the identity" {
                assert_eq!(dt.to_string(), "a translation by (2, -3)");
            } else {
                assert_eq!(
                    dt.to_string(),
                    format!("{sentence}, then a translation by (2, -3)")
                );
            }
        }
        let p = DMat3::from_cols(DVec3::X, DVec3::Y, DVec3::new(0.0, 0.0, 1.0))
            + DMat3::from_cols(DVec3::new(0.0, 0.0, 0.25), DVec3::ZERO, DVec3::ZERO);
        assert!(matches!(
            describe_2d(p),
            Ok(Description2d::Projective { .. })
        ));
        assert_eq!(describe_2d(DMat3::ZERO), Ok(Description2d::ToInfinity));
        assert_eq!(describe_2d(DMat3::NAN), Err(HomogeneousError::NonFinite));
    }

    #[test]
    fn describe_2d_rebuilds_random_matrices() {
        // Random affine matrices (any kind, mostly "general"): the description's matrix equals
        // the normalised original. The SVD angles and values carry ~10 roundings on entries ≤ 4,
        // well under 1e-13.
        let mut rng = crate::random::SplitMix64::new(0x1234_5678_9abc_def0);
        let mut next = || rng.uniform(-2.0, 2.0);
        for _ in 0..500 {
            let m = DMat3::from_cols(
                DVec3::new(next(), next(), 0.0),
                DVec3::new(next(), next(), 0.0),
                DVec3::new(next(), next(), 1.0),
            );
            let w = next();
            let d = describe_2d(m * w).unwrap_or(Description2d::ToInfinity);
            let rebuilt = d.to_matrix().unwrap_or(DMat3::NAN);
            assert!(
                (rebuilt - m)
                    .abs()
                    .to_cols_array()
                    .iter()
                    .all(|e| *e < 1e-13),
                "{m} {d}"
            );
        }
    }

    #[test]
    fn describe_2d_decodes_library_constructions() {
        // The reflection across y = x + 1 (geometry module): (x, y) ↦ (y − 1, x + 1), i.e. the
        // reflection across y = x followed by the translation (−1, 1).
        let m =
            crate::geometry::reflection_across_line_2d(DVec2::new(0.0, 1.0), DVec2::new(2.0, 3.0))
                .unwrap_or(DMat3::NAN);
        let d = describe_2d(m).unwrap_or(Description2d::ToInfinity);
        assert_eq!(
            d.to_string(),
            "a reflection across the line y = x, then a translation by (-1, 1)"
        );
        // The rotation about a point (stack module) is a rotation about the origin followed by
        // a translation, T(p)·R·T(−p) = T(p − R·p)·R.
        let r = crate::stack::rotation_about_point_2d(DVec2::new(2.0, 0.0), 90.0);
        let d = describe_2d(r).unwrap_or(Description2d::ToInfinity);
        assert_eq!(
            d.to_string(),
            "a rotation by 90° about the origin, then a translation by (2, -2)"
        );
    }

    #[test]
    fn w_divide_points_and_infinity() {
        assert_eq!(
            w_divide(DVec4::new(2.0, 4.0, 6.0, 2.0)),
            Ok(DVec3::new(1.0, 2.0, 3.0))
        );
        assert_eq!(
            w_divide(direction(DVec3::X)),
            Err(HomogeneousError::AtInfinity {
                direction: DVec3::X
            })
        );
        assert_eq!(w_divide(point(DVec3::ONE)), Ok(DVec3::ONE));
        assert_eq!(w_divide(DVec4::NAN), Err(HomogeneousError::NonFinite));
        // A tiny w whose divide overflows is reported, not returned as ∞.
        assert_eq!(
            w_divide(DVec4::new(1e300, 0.0, 0.0, 1e-300)),
            Err(HomogeneousError::NonFinite)
        );
        assert_eq!(
            w_divide_2d(DVec3::new(3.0, 6.0, 3.0)),
            Ok(DVec2::new(1.0, 2.0))
        );
        assert_eq!(
            w_divide_2d(DVec3::new(3.0, 6.0, 0.0)),
            Err(HomogeneousError::AtInfinity {
                direction: DVec3::new(3.0, 6.0, 0.0)
            })
        );
        assert_eq!(
            w_divide_f32(Vec4::new(2.0, 4.0, 6.0, 2.0)),
            Ok(Vec3::new(1.0, 2.0, 3.0))
        );
        assert!(matches!(
            w_divide_f32(Vec4::new(1.0, 0.0, 0.0, 0.0)),
            Err(HomogeneousError::AtInfinity { .. })
        ));
    }

    #[test]
    fn homogeneous_not_one_to_one() {
        // "Pas 1-à-1": λ·v is the same point for every λ ≠ 0, including negative λ.
        let v = DVec4::new(1.5, -2.0, 0.25, 0.5);
        let p = w_divide(v).unwrap_or(DVec3::NAN);
        for lambda in [-3.0, -1.0, 1e-7, 0.5, 2.0, 1e9] {
            let q = w_divide(v * lambda).unwrap_or(DVec3::NAN);
            // Two roundings (the product and the quotient): ≤ 2 ulps of each coordinate ≤ 4.
            assert!(
                (q - p).abs().max_element() <= 4.0 * 2.0 * f64::EPSILON,
                "{lambda}"
            );
            assert!(same_projective_point(v, v * lambda, 4.0 * f64::EPSILON));
        }
        assert!(!same_projective_point(v, v + DVec4::X, 1e-6));
        assert!(!same_projective_point(v, DVec4::ZERO, 1.0));
    }

    #[test]
    fn augmented_round_trips() {
        let l = DMat3::from_cols_array(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0]);
        let b = DVec3::new(-1.0, 0.5, 2.0);
        let m = augmented(l, b);
        assert_eq!(split_augmented(m), Some((l, b)));
        // Acting on (p, 1) is L·p + b; on a direction (v, 0) the translation drops out.
        let p = DVec3::new(0.5, -1.0, 2.0);
        assert_eq!(m.transform_point3(p), l * p + b);
        assert_eq!((m * direction(p)).truncate(), l * p);
        let mut proj = m;
        proj.x_axis.w = 1.0;
        assert_eq!(split_augmented(proj), None);
        let l2 = DMat2::from_cols_array(&[1.0, 2.0, 3.0, 4.0]);
        let b2 = DVec2::new(5.0, 6.0);
        assert_eq!(split_augmented_2d(augmented_2d(l2, b2)), Some((l2, b2)));
    }

    /// The sentence describing a 2D homogeneous matrix (or the error's text).
    fn sentence(m: DMat3) -> String {
        describe_2d(m).map_or_else(|e| e.to_string(), |d| d.to_string())
    }

    #[test]
    fn describe_2d_independent_of_translation_and_scale_size() {
        // Review D2: a large translation or a large scale made the w entry look negligible
        // ("a degenerate map sending every point to infinity"), and translations were zeroed
        // relative to the linear part, although a length and a ratio cannot be compared.
        let tr = |x: f64, y: f64| DMat3::from_translation(DVec2::new(x, y));
        let sc = |k: f64| DMat3::from_scale(DVec2::splat(k));
        assert_eq!(sentence(tr(2e12, 0.0)), "a translation by (2e12, 0)");
        assert_eq!(
            sentence(tr(1e300, 5e299)),
            "a translation by (1e300, 5e299)"
        );
        // A component is zeroed only against the other component (both are lengths): −3 is
        // 3e-12 of 1e12 and kept, but 3e-300 of 1e300, below the 1e-12 tolerance, and zeroed.
        assert_eq!(sentence(tr(1e12, -3.0)), "a translation by (1e12, -3)");
        assert_eq!(sentence(tr(1e300, -3.0)), "a translation by (1e300, 0)");
        assert_eq!(
            sentence(sc(1e13) * tr(5.0, 0.0)),
            "a uniform scale by 1e13, then a translation by (5e13, 0)"
        );
        // A unit translation after a huge scale is still a translation.
        assert_eq!(
            sentence(tr(1.0, 0.0) * sc(1e13)),
            "a uniform scale by 1e13, then a translation by (1, 0)"
        );
        // A subnormal w is a legitimate (huge) scale; its reciprocal overflows but the divided
        // entries do not.
        let tiny_w = DMat3::from_cols(DVec3::X * 1e-300, DVec3::Y * 1e-300, DVec3::Z * 1e-310);
        assert_eq!(
            sentence(tiny_w),
            "a uniform scale by 1e10 (after dividing the matrix by its projective entry w = 1e-310)"
        );
        // Rounding noise in one translation component is zeroed relative to the other.
        assert_eq!(sentence(tr(2.0, 1e-17)), "a translation by (2, 0)");
        assert_eq!(sentence(tr(1e-17, 0.0)), "a translation by (1e-17, 0)");
        // Projective rows are judged against w alone: a tiny projective entry with a huge
        // translation is still projective when it is not negligible against w.
        let mut p = tr(1e12, 0.0);
        p.x_axis.z = 1e-6;
        assert!(matches!(
            describe_2d(p),
            Ok(Description2d::Projective { .. })
        ));
    }

    #[test]
    fn describe_2d_prints_significant_digits() {
        // Review D2: fixed six decimals printed Scale(1e-7) as "a uniform scale by 0".
        let sc = |k: f64| DMat3::from_scale(DVec2::splat(k));
        assert_eq!(sentence(sc(1e-7)), "a uniform scale by 1e-7");
        assert_eq!(sentence(sc(1.25e-9)), "a uniform scale by 1.25e-9");
        assert_eq!(sentence(sc(123456.5)), "a uniform scale by 123456.5");
        assert_eq!(
            sentence(DMat3::from_scale(DVec2::new(3.0e-8, 2.0))),
            "a non-uniform scale by (3e-8, 2)"
        );
        // Twelve significant digits: rounding noise of a computed angle does not show.
        assert_eq!(num(29.999_999_999_999_996), "30");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(0.1 + 0.2), "0.3");
        assert_eq!(num(1.0 / 3.0), "0.333333333333");
    }
}
