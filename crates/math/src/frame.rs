//! Coordinate systems ("LES SYSTÈMES DE COORDONNÉES"): a frame is an origin plus basis
//! vectors, and a point has coordinates `(x, y)` in it when `P = O + x·i + y·j`
//! (`+ z·k` in 3D).
//!
//! - [`Frame2`] / [`Frame3`]: `to_world` (`O + x·i + y·j`), `from_world` (solve for the
//!   coordinates), and `world_from_frame`, the homogeneous matrix whose **columns are the basis
//!   vectors and the origin** — the course's "Les colonnes sont les nouveaux vecteurs de base
//!   (et la nouvelle origine)!".
//! - [`Frame2::to_frame`] / [`Frame3::to_frame`]: the change of coordinates from one frame to
//!   another, `other_from_self = other.frame_from_world · self.world_from_frame`.
//!
//! Bases need not be orthonormal (a sheared frame is a frame), only independent: a basis whose
//! determinant cannot be told from zero is a [`FrameError::DegenerateBasis`]. The fields are
//! private (read them with `origin()`, `i()`, `j()`, `k()`), so a frame that exists has passed
//! that check and its conversions never divide by zero; the check and the conversions work on
//! basis vectors rescaled by powers of two (exact), so frames of size 1e200 or 1e-200 behave
//! like frames of size 1. All in f64: frames are set up once per object, and exactness in the
//! course's examples matters more than speed.
//!
//! # The course's example (F1, F2, F3)
//! The slide shows one point `P` with coordinates `(3, −1)` in F1, `(−1.5, 2)` in F2 and
//! `(1, 2)` in F3; the picture is not in the text, so this crate fixes three frames consistent
//! with those numbers (see [`course_frames`]):
//! - **F1** is the standard frame: origin `(0, 0)`, `i = (1, 0)`, `j = (0, 1)`, so `P = (3, −1)`
//!   in world coordinates.
//! - **F2** is rotated by 90° and scaled by 2, with origin `(7, 2)`: `i = (0, 2)`, `j = (−2, 0)`;
//!   then `O + (−1.5)·i + 2·j = (7, 2) + (0, −3) + (−4, 0) = (3, −1)`.
//! - **F3** is sheared, with origin `(0, −3)`: `i = (1, 0)`, `j = (1, 1)`; then
//!   `O + 1·i + 2·j = (0, −3) + (1, 0) + (2, 2) = (3, −1)`.
//!
//! Every number there is a small dyadic rational and both determinants (4 and 1) are powers
//! of two, so every conversion between the three frames is exact in f64, and the tests compare
//! with `==`.

use glam::{DMat3, DMat4, DVec2, DVec3, DVec4};

use crate::float::{
    difference_of_products_f64, exponent_f64, gamma_f64, ldexp_f64, sum_of_products_f64,
};
use crate::geometry::cross_f64;

/// Errors of frame construction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// The basis vectors are linearly dependent (determinant indistinguishable from zero), so
    /// coordinates in this frame are not unique.
    #[error("degenerate basis: the basis vectors are linearly dependent")]
    DegenerateBasis,
    /// A coordinate of the origin or a basis vector is NaN or infinite.
    #[error("non-finite frame coordinate")]
    NonFinite,
    /// A matrix given as a frame is not affine (its last row is not `(0, …, 0, 1)`).
    #[error("not an affine matrix: the last row must be (0, …, 0, 1)")]
    NotAffine,
}

/// `v·2ᵏ` componentwise (exact while the components stay normal).
fn scale2(v: DVec2, k: i32) -> DVec2 {
    DVec2::new(ldexp_f64(v.x, k), ldexp_f64(v.y, k))
}

/// `v·2ᵏ` componentwise.
fn scale3(v: DVec3, k: i32) -> DVec3 {
    DVec3::new(ldexp_f64(v.x, k), ldexp_f64(v.y, k), ldexp_f64(v.z, k))
}

/// The exponent that brings the largest component of `v` into `[1, 2)` (0 for zero).
fn exp2(v: DVec2) -> i32 {
    exponent_f64(v.abs().max_element())
}

/// The exponent that brings the largest component of `v` into `[1, 2)` (0 for zero).
fn exp3(v: DVec3) -> i32 {
    exponent_f64(v.abs().max_element())
}

/// `world − origin`, halved when the difference overflows (coordinates near `f64::MAX`), with
/// the exponent `h` (0 or 1) such that the true difference is the result times `2ʰ`.
macro_rules! offset {
    ($world:expr, $origin:expr) => {{
        let d = $world - $origin;
        if d.is_finite() {
            (d, 0)
        } else {
            ($world * 0.5 - $origin * 0.5, 1)
        }
    }};
}

/// A 2D frame: origin `O` and basis `(i, j)`, with `P = O + x·i + y·j`.
///
/// The fields are private so that every frame has passed the independence check of
/// [`Frame2::new`] (or is one of the checked constants): coordinates in a frame are then always
/// defined, and [`Frame2::from_world`] cannot divide by a zero determinant. Read them with
/// [`Frame2::origin`], [`Frame2::i`], [`Frame2::j`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame2 {
    origin: DVec2,
    i: DVec2,
    j: DVec2,
}

impl Frame2 {
    /// The standard frame: origin `(0, 0)`, `i = (1, 0)`, `j = (0, 1)`.
    pub const STANDARD: Self = Self {
        origin: DVec2::ZERO,
        i: DVec2::X,
        j: DVec2::Y,
    };

    /// A frame from its origin and basis vectors (any independent pair, not necessarily
    /// orthonormal, of any lengths).
    ///
    /// # Errors
    /// [`FrameError::DegenerateBasis`] when `i` and `j` are parallel (within the rounding bound
    /// `|det| ≤ γ₄·(|iₓj_y| + |i_yjₓ|)`, evaluated on `i` and `j` each rescaled by a power of two
    /// to unit size, which leaves the test unchanged and keeps the products in range),
    /// [`FrameError::NonFinite`] for NaN/∞.
    pub fn new(origin: DVec2, i: DVec2, j: DVec2) -> Result<Self, FrameError> {
        if !(origin.is_finite() && i.is_finite() && j.is_finite()) {
            return Err(FrameError::NonFinite);
        }
        let (i_s, j_s) = (scale2(i, -exp2(i)), scale2(j, -exp2(j)));
        let det = difference_of_products_f64(i_s.x, j_s.y, j_s.x, i_s.y);
        let bound =
            gamma_f64(4) * sum_of_products_f64(i_s.x.abs(), j_s.y.abs(), j_s.x.abs(), i_s.y.abs());
        if det.abs() <= bound {
            return Err(FrameError::DegenerateBasis);
        }
        Ok(Self { origin, i, j })
    }

    /// The origin `O`, in world coordinates.
    pub fn origin(&self) -> DVec2 {
        self.origin
    }

    /// The first basis vector `i`, in world coordinates.
    pub fn i(&self) -> DVec2 {
        self.i
    }

    /// The second basis vector `j`, in world coordinates.
    pub fn j(&self) -> DVec2 {
        self.j
    }

    /// The frame whose columns are those of an affine 3×3 matrix `[i j O]`.
    ///
    /// # Errors
    /// [`FrameError::NotAffine`] when the last row is not `(0, 0, 1)`, and those of [`Self::new`].
    pub fn from_matrix(m: DMat3) -> Result<Self, FrameError> {
        if m.row(2) != DVec3::Z {
            return Err(FrameError::NotAffine);
        }
        Self::new(
            m.z_axis.truncate(),
            m.x_axis.truncate(),
            m.y_axis.truncate(),
        )
    }

    /// The world position of the point with coordinates `local` in this frame:
    /// `O + x·i + y·j`.
    pub fn to_world(&self, local: DVec2) -> DVec2 {
        self.origin + local.x * self.i + local.y * self.j
    }

    /// The world direction of the vector with components `local` (no origin: vectors do not
    /// move with the frame's origin).
    pub fn vector_to_world(&self, local: DVec2) -> DVec2 {
        local.x * self.i + local.y * self.j
    }

    /// The basis vectors rescaled to unit size, their exponents `(a, b)` (`i = i′·2ᵃ`,
    /// `j = j′·2ᵇ`) and the determinant of the rescaled pair (non-zero: checked at
    /// construction).
    fn scaled_basis(&self) -> (DVec2, DVec2, i32, i32, f64) {
        let (a, b) = (exp2(self.i), exp2(self.j));
        let (i, j) = (scale2(self.i, -a), scale2(self.j, -b));
        (i, j, a, b, difference_of_products_f64(i.x, j.y, j.x, i.y))
    }

    /// The coordinates in this frame of the world point `world`: the solution of
    /// `x·i + y·j = P − O` by Cramer's rule, each determinant a difference of products, on
    /// vectors rescaled by powers of two (exact) so that no product overflows or underflows.
    /// The coordinates are finite unless they genuinely exceed the f64 range (a tiny basis and a
    /// far point).
    pub fn from_world(&self, world: DVec2) -> DVec2 {
        let (i, j, a, b, det) = self.scaled_basis();
        let (d, h) = offset!(world, self.origin);
        let c = exp2(d);
        let d = scale2(d, -c);
        // x = det(d, j)/det(i, j) = (det(d′, j′)·2^(c+b))/(det(i′, j′)·2^(a+b)), and so for y.
        DVec2::new(
            ldexp_f64(
                difference_of_products_f64(d.x, j.y, j.x, d.y) / det,
                c + h - a,
            ),
            ldexp_f64(
                difference_of_products_f64(i.x, d.y, d.x, i.y) / det,
                c + h - b,
            ),
        )
    }

    /// The homogeneous matrix `world_from_frame = [i j O]` (columns are the basis vectors and
    /// the origin): multiplying `(x, y, 1)` gives the world point.
    pub fn world_from_frame(&self) -> DMat3 {
        DMat3::from_cols(
            self.i.extend(0.0),
            self.j.extend(0.0),
            self.origin.extend(1.0),
        )
    }

    /// The inverse matrix `frame_from_world`: world points to coordinates in this frame.
    pub fn frame_from_world(&self) -> DMat3 {
        // The inverse of [L t; 0 1] is [L⁻¹ −L⁻¹t; 0 1]. With L = L′·diag(2ᵃ, 2ᵇ),
        // L⁻¹ = diag(2⁻ᵃ, 2⁻ᵇ)·L′⁻¹, and L′⁻¹ by the adjugate.
        let (i, j, a, b, det) = self.scaled_basis();
        let rows = |x: f64, y: f64| DVec2::new(ldexp_f64(x / det, -a), ldexp_f64(y / det, -b));
        let inv_i = rows(j.y, -i.y);
        let inv_j = rows(-j.x, i.x);
        let t = -(self.origin.x * inv_i + self.origin.y * inv_j);
        DMat3::from_cols(inv_i.extend(0.0), inv_j.extend(0.0), t.extend(1.0))
    }

    /// The change of coordinates `other_from_self`: maps coordinates in `self` to coordinates
    /// in `other` (`other.frame_from_world · self.world_from_frame`).
    pub fn to_frame(&self, other: &Frame2) -> DMat3 {
        other.frame_from_world() * self.world_from_frame()
    }

    /// The coordinates in `other` of the point whose coordinates in `self` are `local`.
    pub fn convert_point(&self, local: DVec2, other: &Frame2) -> DVec2 {
        other.from_world(self.to_world(local))
    }
}

/// The course's three frames `(F1, F2, F3)` in which the same point has coordinates
/// `(3, −1)`, `(−1.5, 2)` and `(1, 2)`; the choice is documented in the module docs. (Their
/// bases pass [`Frame2::new`]'s check: a test says so.)
pub fn course_frames() -> [Frame2; 3] {
    [
        Frame2::STANDARD,
        Frame2 {
            origin: DVec2::new(7.0, 2.0),
            i: DVec2::new(0.0, 2.0),
            j: DVec2::new(-2.0, 0.0),
        },
        Frame2 {
            origin: DVec2::new(0.0, -3.0),
            i: DVec2::new(1.0, 0.0),
            j: DVec2::new(1.0, 1.0),
        },
    ]
}

/// A 3D frame: origin `O` and basis `(i, j, k)`, with `P = O + x·i + y·j + z·k`.
///
/// As for [`Frame2`], the fields are private so that every frame has passed the independence
/// check of [`Frame3::new`]; read them with [`Frame3::origin`], [`Frame3::i`], [`Frame3::j`],
/// [`Frame3::k`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame3 {
    origin: DVec3,
    i: DVec3,
    j: DVec3,
    k: DVec3,
}

impl Frame3 {
    /// The standard frame: origin `(0, 0, 0)` and the unit axes.
    pub const STANDARD: Self = Self {
        origin: DVec3::ZERO,
        i: DVec3::X,
        j: DVec3::Y,
        k: DVec3::Z,
    };

    /// A frame from its origin and three independent basis vectors (of any lengths).
    ///
    /// # Errors
    /// [`FrameError::DegenerateBasis`] when `det[i j k] = i·(j×k)` is indistinguishable from zero
    /// (`|det| ≤ γ₈·|i|·(|j|×|k|)` componentwise magnitudes, on `i, j, k` each rescaled by a
    /// power of two to unit size), [`FrameError::NonFinite`] for NaN/∞.
    pub fn new(origin: DVec3, i: DVec3, j: DVec3, k: DVec3) -> Result<Self, FrameError> {
        if !(origin.is_finite() && i.is_finite() && j.is_finite() && k.is_finite()) {
            return Err(FrameError::NonFinite);
        }
        let (i_s, j_s, k_s) = (
            scale3(i, -exp3(i)),
            scale3(j, -exp3(j)),
            scale3(k, -exp3(k)),
        );
        let det = i_s.dot(cross_f64(j_s, k_s));
        // Each term of the triple product carries at most ~6 roundings (two products, the
        // difference of products, the dot product's multiply and sum of three), bounded by γ₈
        // times the same expression in absolute values.
        let (ai, aj, ak) = (i_s.abs(), j_s.abs(), k_s.abs());
        let magnitude = ai.dot(DVec3::new(
            aj.y * ak.z + aj.z * ak.y,
            aj.z * ak.x + aj.x * ak.z,
            aj.x * ak.y + aj.y * ak.x,
        ));
        if det.abs() <= gamma_f64(8) * magnitude {
            return Err(FrameError::DegenerateBasis);
        }
        Ok(Self { origin, i, j, k })
    }

    /// The origin `O`, in world coordinates.
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    /// The first basis vector `i`, in world coordinates.
    pub fn i(&self) -> DVec3 {
        self.i
    }

    /// The second basis vector `j`, in world coordinates.
    pub fn j(&self) -> DVec3 {
        self.j
    }

    /// The third basis vector `k`, in world coordinates.
    pub fn k(&self) -> DVec3 {
        self.k
    }

    /// The frame whose columns are those of an affine 4×4 matrix `[i j k O]`.
    ///
    /// # Errors
    /// [`FrameError::NotAffine`] when the last row is not `(0, 0, 0, 1)`, and those of
    /// [`Self::new`].
    pub fn from_matrix(m: DMat4) -> Result<Self, FrameError> {
        if m.row(3) != DVec4::W {
            return Err(FrameError::NotAffine);
        }
        Self::new(
            m.w_axis.truncate(),
            m.x_axis.truncate(),
            m.y_axis.truncate(),
            m.z_axis.truncate(),
        )
    }

    /// The basis as a 3×3 matrix `[i j k]`.
    fn basis(&self) -> DMat3 {
        DMat3::from_cols(self.i, self.j, self.k)
    }

    /// The basis vectors rescaled to unit size, their exponents, and the determinant of the
    /// rescaled basis (non-zero: checked at construction).
    fn scaled_basis(&self) -> ([DVec3; 3], [i32; 3], f64) {
        let e = [exp3(self.i), exp3(self.j), exp3(self.k)];
        let b = [
            scale3(self.i, -e[0]),
            scale3(self.j, -e[1]),
            scale3(self.k, -e[2]),
        ];
        let det = b[0].dot(cross_f64(b[1], b[2]));
        (b, e, det)
    }

    /// The world position of the point with coordinates `local`: `O + x·i + y·j + z·k`.
    pub fn to_world(&self, local: DVec3) -> DVec3 {
        self.origin + local.x * self.i + local.y * self.j + local.z * self.k
    }

    /// The world direction of the vector with components `local` (the origin does not apply).
    pub fn vector_to_world(&self, local: DVec3) -> DVec3 {
        self.basis() * local
    }

    /// The coordinates in this frame of the world point `world`, by Cramer's rule with robust
    /// cross products: `x = (d·(j×k))/det`, `y = (i·(d×k))/det`, `z = (i·(j×d))/det`, on
    /// vectors rescaled by powers of two (exact) so that no product overflows or underflows.
    pub fn from_world(&self, world: DVec3) -> DVec3 {
        let ([i, j, k], [a, b, c], det) = self.scaled_basis();
        let (d, h) = offset!(world, self.origin);
        let e = exp3(d);
        let d = scale3(d, -e);
        DVec3::new(
            ldexp_f64(d.dot(cross_f64(j, k)) / det, e + h - a),
            ldexp_f64(i.dot(cross_f64(d, k)) / det, e + h - b),
            ldexp_f64(i.dot(cross_f64(j, d)) / det, e + h - c),
        )
    }

    /// The homogeneous matrix `world_from_frame = [i j k O]`: columns are the basis vectors
    /// and the origin.
    pub fn world_from_frame(&self) -> DMat4 {
        DMat4::from_cols(
            self.i.extend(0.0),
            self.j.extend(0.0),
            self.k.extend(0.0),
            self.origin.extend(1.0),
        )
    }

    /// The inverse matrix `frame_from_world = [L⁻¹ −L⁻¹O; 0 1]` with `L = [i j k]`.
    pub fn frame_from_world(&self) -> DMat4 {
        // L = L′·diag(2ᵃ, 2ᵇ, 2ᶜ) ⇒ L⁻¹ = diag(2⁻ᵃ, 2⁻ᵇ, 2⁻ᶜ)·L′⁻¹, and the rows of L′⁻¹ are
        // (j′×k′, k′×i′, i′×j′)/det′ (the adjugate; det′ ≠ 0 was checked at construction).
        let ([i, j, k], e, det) = self.scaled_basis();
        let rows = [cross_f64(j, k), cross_f64(k, i), cross_f64(i, j)];
        let rows = [0, 1, 2].map(|r| scale3(rows[r] / det, -e[r]));
        let inv = DMat3::from_cols(rows[0], rows[1], rows[2]).transpose();
        let t = -(inv * self.origin);
        DMat4::from_cols(
            inv.x_axis.extend(0.0),
            inv.y_axis.extend(0.0),
            inv.z_axis.extend(0.0),
            t.extend(1.0),
        )
    }

    /// The change of coordinates `other_from_self`.
    pub fn to_frame(&self, other: &Frame3) -> DMat4 {
        other.frame_from_world() * self.world_from_frame()
    }

    /// The coordinates in `other` of the point whose coordinates in `self` are `local`.
    pub fn convert_point(&self, local: DVec3, other: &Frame3) -> DVec3 {
        other.from_world(self.to_world(local))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The course's coordinates of the same point in F1, F2, F3.
    const COURSE_COORDS: [DVec2; 3] = [
        DVec2::new(3.0, -1.0),
        DVec2::new(-1.5, 2.0),
        DVec2::new(1.0, 2.0),
    ];

    #[test]
    fn course_frames_give_the_course_coordinates() {
        let frames = course_frames();
        // Each frame is valid by the checked constructor too.
        for f in &frames {
            assert_eq!(Frame2::new(f.origin(), f.i(), f.j()), Ok(*f));
        }
        for (f, c) in frames.iter().zip(COURSE_COORDS) {
            // All numbers are dyadic and determinants are powers of two: exact.
            assert_eq!(f.to_world(c), COURSE_COORDS[0]);
            assert_eq!(f.from_world(COURSE_COORDS[0]), c);
            assert_eq!(f.world_from_frame().transform_point2(c), COURSE_COORDS[0]);
            assert_eq!(f.frame_from_world().transform_point2(COURSE_COORDS[0]), c);
        }
    }

    #[test]
    fn course_frames_all_conversions_agree() {
        let frames = course_frames();
        for (a, fa) in frames.iter().enumerate() {
            for (b, fb) in frames.iter().enumerate() {
                let m = fa.to_frame(fb);
                assert_eq!(
                    m.transform_point2(COURSE_COORDS[a]),
                    COURSE_COORDS[b],
                    "F{a}→F{b}"
                );
                assert_eq!(fa.convert_point(COURSE_COORDS[a], fb), COURSE_COORDS[b]);
                // Going there and back is the identity, and composition through the third frame
                // agrees with the direct conversion.
                assert_eq!(fb.to_frame(fa) * m, DMat3::IDENTITY);
                for fc in &frames {
                    assert_eq!(fc.to_frame(fb) * fa.to_frame(fc), m);
                }
            }
        }
    }

    #[test]
    fn frame_matrix_columns_are_basis_and_origin() {
        let [_, f2, _] = course_frames();
        let m = f2.world_from_frame();
        assert_eq!(m.x_axis, DVec3::new(0.0, 2.0, 0.0));
        assert_eq!(m.y_axis, DVec3::new(-2.0, 0.0, 0.0));
        assert_eq!(m.z_axis, DVec3::new(7.0, 2.0, 1.0));
        assert_eq!(Frame2::from_matrix(m), Ok(f2));
        // Vectors ignore the origin: the unit vector (1, 0) of F2 is i in world.
        assert_eq!(f2.vector_to_world(DVec2::X), f2.i());
        assert_eq!(
            Frame2::from_matrix(DMat3::from_cols_array(&[
                1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
            ])),
            Err(FrameError::NotAffine)
        );
    }

    #[test]
    fn frame_degenerate_basis_is_error() {
        let o = DVec2::ZERO;
        assert_eq!(
            Frame2::new(o, DVec2::new(1.0, 2.0), DVec2::new(2.0, 4.0)),
            Err(FrameError::DegenerateBasis)
        );
        // Parallel after rounding: (0.1, 0.3) and (0.3, 0.9) as f64 are not exactly parallel,
        // but within the rounding bound.
        assert_eq!(
            Frame2::new(o, DVec2::new(0.1, 0.3), DVec2::new(0.3, 0.9)),
            Err(FrameError::DegenerateBasis)
        );
        assert_eq!(
            Frame2::new(DVec2::NAN, DVec2::X, DVec2::Y),
            Err(FrameError::NonFinite)
        );
        assert_eq!(
            Frame3::new(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)),
            Err(FrameError::DegenerateBasis)
        );
        assert_eq!(
            Frame3::new(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::INFINITY),
            Err(FrameError::NonFinite)
        );
    }

    #[test]
    fn frame3_round_trips_and_matches_matrices() {
        // A sheared, scaled, translated 3D frame with dyadic entries (det = 2).
        let f = Frame3::new(
            DVec3::new(1.0, -2.0, 0.5),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 0.5, 1.0),
        )
        .unwrap_or(Frame3::STANDARD);
        assert_ne!(f, Frame3::STANDARD);
        let local = DVec3::new(0.25, -3.0, 4.0);
        let world = f.to_world(local);
        assert_eq!(world, f.world_from_frame().transform_point3(local));
        assert_eq!(f.from_world(world), local);
        // The general inverse need not be exact; ~4 roundings on values ≤ 8: 1e-14.
        let back = f.frame_from_world().transform_point3(world);
        assert!((back - local).abs().max_element() < 1e-14);
        assert_eq!(Frame3::from_matrix(f.world_from_frame()), Ok(f));
        assert_eq!(f.vector_to_world(DVec3::Z), f.k());
        let c = f.to_frame(&Frame3::STANDARD);
        assert_eq!(c, f.world_from_frame());
        let p = Frame3::STANDARD.convert_point(world, &f);
        assert_eq!(p, local);
    }

    #[test]
    fn frames_survive_extreme_scales() {
        // Review D13: Frame2::new(O, 1e200·X, 1e200·Y) and Frame3::new(1e110·I) were refused
        // as degenerate because the determinant (1e400, 1e330) overflowed. The checks and the
        // conversions now work on basis vectors rescaled by powers of two (exact), so every
        // answer is that of the unit-size frame: coordinates within the few roundings of
        // Cramer's rule (asserted 4ε; the dyadic ones below are exact).
        let close2 = |a: DVec2, b: DVec2| {
            (a - b).abs().max_element() <= 4.0 * f64::EPSILON * b.abs().max_element()
        };
        let close3 = |a: DVec3, b: DVec3| {
            (a - b).abs().max_element() <= 4.0 * f64::EPSILON * b.abs().max_element()
        };
        for s in [1e-300, 1e-200, 1e-100, 1e100, 1e200, 1e300] {
            let o = DVec2::new(2.0, -1.0) * s;
            let f = Frame2::new(o, DVec2::X * s, DVec2::new(1.0, 1.0) * s);
            assert!(f.is_ok(), "{s}: {f:?}");
            let f = f.unwrap_or(Frame2::STANDARD);
            let local = DVec2::new(3.0, -0.5);
            assert!(close2(f.from_world(f.to_world(local)), local), "{s}");
            let via_matrix = f.frame_from_world().transform_point2(f.to_world(local));
            assert!(close2(via_matrix, local), "{s}: {via_matrix}");
            let g = Frame3::new(DVec3::splat(s), DVec3::X * s, DVec3::Y * s, DVec3::Z * s);
            assert!(g.is_ok(), "{s}: {g:?}");
            let g = g.unwrap_or(Frame3::STANDARD);
            let local = DVec3::new(0.5, -2.0, 4.0);
            assert!(close3(g.from_world(g.to_world(local)), local), "{s}");
            let via_matrix = g.frame_from_world().transform_point3(g.to_world(local));
            assert!(close3(via_matrix, local), "{s}: {via_matrix}");
        }
        // Bases of very different lengths (κ = 1e200 but independent directions) are frames.
        assert!(Frame2::new(DVec2::ZERO, DVec2::X * 1e-100, DVec2::Y * 1e100).is_ok());
        assert!(Frame3::new(DVec3::ZERO, DVec3::X * 1e-150, DVec3::Y, DVec3::Z * 1e150).is_ok());
        // Dependent bases stay degenerate at every scale.
        for s in [1e-200, 1e200] {
            assert_eq!(
                Frame2::new(
                    DVec2::ZERO,
                    DVec2::new(0.1, 0.3) * s,
                    DVec2::new(0.3, 0.9) * s
                ),
                Err(FrameError::DegenerateBasis)
            );
            assert_eq!(
                Frame3::new(
                    DVec3::ZERO,
                    DVec3::X * s,
                    DVec3::Y * s,
                    DVec3::new(1.0, 1.0, 0.0) * s
                ),
                Err(FrameError::DegenerateBasis)
            );
        }
    }
}
