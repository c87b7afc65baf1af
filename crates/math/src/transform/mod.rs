//! The `Transform` expression: the course's notation as a value.
//!
//! A `Transform` is what the course writes on the board — `Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)` —
//! kept as an expression tree rather than collapsed into a matrix at once. Keeping the factors
//! is what lets the library invert in closed form (`Tr⁻¹ = Tr(-x,-y,-z)`, no 4×4 elimination),
//! simplify with the course's identities, decide commutation symbolically and print the result
//! back in the notation. Evaluation to a matrix happens on request, in f64 (`to_dmat4`) or in
//! the f32 fast path (`to_mat4`), and products are read as matrix products: `A·B` applies `B`
//! first (column vectors, `p' = A·B·p`).
//!
//! Submodules: `notation` (parse and print), `inverse`, `simplify` (identities and rewrites),
//! `commute` (the course's "?" cases).

mod commute;
mod inverse;
mod notation;
mod simplify;
mod trs;

pub use commute::{Commutation, Method, commutator};
pub use notation::ParseError;
pub use simplify::Rewrite;
pub(crate) use simplify::same_line;
pub use trs::Trs;

use crate::float::sin_cos_deg;
use glam::{DMat3, DMat4, DVec2, DVec3, DVec4, Mat4};
use std::ops::Mul;

/// A transform in the course's notation: one elementary factor or a product of them.
///
/// Parameters are stored exactly as written (f64), so that printing, inverting and simplifying
/// never lose what the user typed. Angles are in degrees, as in the course.
///
/// The infallible constructors (`tr`, `scale`, `rot_x`, …) and the variants themselves do not
/// check their parameters; [`Transform::validate`] does, and so does every operation whose
/// answer invalid parameters would corrupt (`inverse`, the parser). Evaluating an invalid
/// transform (`to_dmat4`) gives non-finite entries rather than a panic.
#[derive(Debug, Clone, PartialEq)]
pub enum Transform {
    /// The identity `I`.
    Identity,
    /// `Tr(x,y,z)`: translation by the vector.
    Tr(DVec3),
    /// `Scale(a,b,c)`: scaling along the axes (a zero factor is allowed, but has no inverse).
    Scale(DVec3),
    /// `Rot(deg, ax,ay,az)`: rotation by `deg` degrees, counter-clockwise (right-hand rule)
    /// about the axis through the origin, which is stored as written and normalised on use.
    Rot {
        /// Angle in degrees.
        deg: f64,
        /// Axis as written; never zero (the constructors and the parser refuse it).
        axis: DVec3,
    },
    /// `Shear(xy,xz,yx,yz,zx,zy)`: `x' = x + xy·y + xz·z`, `y' = yx·x + y + yz·z`, ...
    Shear(Shear),
    /// `Reflect(nx,ny,nz)`: mirror about the plane through the origin with this normal
    /// (stored as written, never zero). In 2D, `Reflect(nx,ny)` mirrors about the line
    /// through the origin perpendicular to `(nx,ny)`.
    Reflect(DVec3),
    /// `Matrix(m00,m01,…,m33)`: a raw 4×4 matrix, written row by row as on paper.
    Matrix(DMat4),
    /// `A·B·…`: the product, applied right to left to column vectors.
    Product(Vec<Transform>),
}

/// The six off-diagonal coefficients of a shear (`Shear(xy,xz,yx,yz,zx,zy)`).
///
/// Coefficient `ij` adds `ij` times coordinate `j` to coordinate `i`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Shear {
    /// x += xy·y
    pub xy: f64,
    /// x += xz·z
    pub xz: f64,
    /// y += yx·x
    pub yx: f64,
    /// y += yz·z
    pub yz: f64,
    /// z += zx·x
    pub zx: f64,
    /// z += zy·y
    pub zy: f64,
}

impl Shear {
    /// The coefficients in notation order `xy,xz,yx,yz,zx,zy`.
    pub fn coefficients(&self) -> [f64; 6] {
        [self.xy, self.xz, self.yx, self.yz, self.zx, self.zy]
    }

    /// Builds a shear from coefficients in notation order `xy,xz,yx,yz,zx,zy`.
    pub fn from_coefficients(c: [f64; 6]) -> Self {
        Shear {
            xy: c[0],
            xz: c[1],
            yx: c[2],
            yz: c[3],
            zx: c[4],
            zy: c[5],
        }
    }

    /// The 3×3 linear map of the shear.
    pub fn to_dmat3(&self) -> DMat3 {
        // Rows as written; glam is column-major, so build from the transpose.
        DMat3::from_cols_array(&[
            1.0, self.yx, self.zx, //
            self.xy, 1.0, self.zy, //
            self.xz, self.yz, 1.0,
        ])
    }
}

/// Why a transform could not be built, parsed, inverted or applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransformError {
    /// A `Scale` with a zero factor flattens space: it has no inverse.
    #[error(
        "Scale has a zero factor on the {axis} axis: it flattens space onto a plane and has no inverse"
    )]
    ZeroScale {
        /// `'x'`, `'y'` or `'z'`.
        axis: char,
    },
    /// A rotation needs a direction to turn about.
    #[error("rotation axis is the zero vector")]
    ZeroAxis,
    /// A reflection needs a plane (or line) normal.
    #[error("reflection normal is the zero vector")]
    ZeroNormal,
    /// The matrix has no (trustworthy) inverse.
    #[error(
        "matrix is singular or too ill-conditioned to invert (condition estimate {condition:e})"
    )]
    Singular {
        /// ∞-norm condition estimate κ = ‖M‖·‖M⁻¹‖ (infinite when the determinant is 0).
        condition: f64,
    },
    /// A parameter is NaN or infinite.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Which parameter.
        what: &'static str,
    },
    /// The transform moves points out of the z = 0 plane, so it has no 2D 3×3 form.
    #[error(
        "transform is not planar: it mixes z with x, y or w, so it has no 2D homogeneous 3×3 form"
    )]
    NotPlanar,
    /// A result does not fit in f64 (e.g. `1/s` for a subnormal scale factor).
    #[error("{what} overflows f64")]
    Overflow {
        /// Which result.
        what: &'static str,
    },
    /// Normals cannot be mapped by one matrix through a projective transform.
    #[error(
        "the transform is projective (its last row is not (0,0,0,1)): normals have no single linear map"
    )]
    Projective,
    /// The image of the point has w = 0: a point at infinity, with no Euclidean coordinates.
    #[error("the transformed point has w = 0: it is a point at infinity")]
    PointAtInfinity,
    /// The text is not in the notation.
    #[error(transparent)]
    Parse(#[from] ParseError),
}

impl Transform {
    /// `Tr(x,y,z)`.
    pub fn tr(x: f64, y: f64, z: f64) -> Self {
        Transform::Tr(DVec3::new(x, y, z))
    }

    /// `Scale(a,b,c)`.
    pub fn scale(a: f64, b: f64, c: f64) -> Self {
        Transform::Scale(DVec3::new(a, b, c))
    }

    /// `Scale(s,s,s)`.
    pub fn uniform_scale(s: f64) -> Self {
        Transform::Scale(DVec3::splat(s))
    }

    /// `Rot(deg, ax,ay,az)`; the axis need not be normalised but must not be zero.
    pub fn rot(deg: f64, ax: f64, ay: f64, az: f64) -> Result<Self, TransformError> {
        let axis = DVec3::new(ax, ay, az);
        finite(deg, "rotation angle")?;
        finite_vec(axis, "rotation axis")?;
        if axis == DVec3::ZERO {
            return Err(TransformError::ZeroAxis);
        }
        Ok(Transform::Rot { deg, axis })
    }

    /// `Rot(deg, 1,0,0)`.
    pub fn rot_x(deg: f64) -> Self {
        Transform::Rot {
            deg,
            axis: DVec3::X,
        }
    }

    /// `Rot(deg, 0,1,0)`.
    pub fn rot_y(deg: f64) -> Self {
        Transform::Rot {
            deg,
            axis: DVec3::Y,
        }
    }

    /// `Rot(deg, 0,0,1)`, the 2D rotation.
    pub fn rot_z(deg: f64) -> Self {
        Transform::Rot {
            deg,
            axis: DVec3::Z,
        }
    }

    /// `Reflect(nx,ny,nz)`: mirror about the plane through the origin with normal `n`.
    pub fn reflect(nx: f64, ny: f64, nz: f64) -> Result<Self, TransformError> {
        let n = DVec3::new(nx, ny, nz);
        finite_vec(n, "reflection normal")?;
        if n == DVec3::ZERO {
            return Err(TransformError::ZeroNormal);
        }
        Ok(Transform::Reflect(n))
    }

    /// The 2D reflection across the line through `point` with direction `dir`:
    /// `Tr(p)·Reflect(n)·Tr(-p)` with `n ⟂ dir` (the course's "refléter un objet par une
    /// ligne connue").
    pub fn reflect_line_2d(point: DVec2, dir: DVec2) -> Result<Self, TransformError> {
        finite_vec(point.extend(0.0), "line point")?;
        let mirror = Transform::reflect(-dir.y, dir.x, 0.0)?;
        Ok(Transform::tr(point.x, point.y, 0.0) * mirror * Transform::tr(-point.x, -point.y, 0.0))
    }

    /// `Shear(xy,xz,yx,yz,zx,zy)`.
    pub fn shear(shear: Shear) -> Self {
        Transform::Shear(shear)
    }

    /// `Matrix(…)`: a raw matrix; it must be finite.
    pub fn matrix(m: DMat4) -> Result<Self, TransformError> {
        if !m.is_finite() {
            return Err(TransformError::NonFinite {
                what: "matrix entry",
            });
        }
        Ok(Transform::Matrix(m))
    }

    /// Rotation by `deg` about the axis through `p`: `Tr(p)·Rot(deg, axis)·Tr(-p)` (the
    /// course's "LA ROTATION AUTOUR D'UN POINT": move p to the origin, turn, move back).
    pub fn rot_about(p: DVec3, deg: f64, axis: DVec3) -> Result<Self, TransformError> {
        finite_vec(p, "rotation centre")?;
        let r = Transform::rot(deg, axis.x, axis.y, axis.z)?;
        Ok(Transform::Tr(p) * r * Transform::Tr(-p))
    }

    /// Checks that every parameter is finite and every axis/normal non-zero.
    pub fn validate(&self) -> Result<(), TransformError> {
        match self {
            Transform::Identity => Ok(()),
            Transform::Tr(t) => finite_vec(*t, "translation"),
            Transform::Scale(s) => finite_vec(*s, "scale factor"),
            Transform::Rot { deg, axis } => {
                Transform::rot(*deg, axis.x, axis.y, axis.z).map(|_| ())
            }
            Transform::Shear(s) => s
                .coefficients()
                .iter()
                .try_for_each(|&c| finite(c, "shear coefficient")),
            Transform::Reflect(n) => Transform::reflect(n.x, n.y, n.z).map(|_| ()),
            Transform::Matrix(m) => Transform::matrix(*m).map(|_| ()),
            Transform::Product(fs) => fs.iter().try_for_each(Transform::validate),
        }
    }

    /// The elementary factors, left to right, with nested products flattened and identities
    /// dropped.
    pub fn factors(&self) -> Vec<&Transform> {
        fn walk<'a>(t: &'a Transform, out: &mut Vec<&'a Transform>) {
            match t {
                Transform::Product(fs) => fs.iter().for_each(|f| walk(f, out)),
                Transform::Identity => {}
                other => out.push(other),
            }
        }
        let mut out = Vec::new();
        walk(self, &mut out);
        out
    }

    /// Builds the product of the factors (`Identity` for none, the factor itself for one).
    pub fn product(factors: Vec<Transform>) -> Self {
        let mut flat = Vec::with_capacity(factors.len());
        for f in factors {
            match f {
                Transform::Identity => {}
                Transform::Product(inner) => flat.extend(inner),
                other => flat.push(other),
            }
        }
        match flat.len() {
            0 => Transform::Identity,
            1 => flat.pop().unwrap_or(Transform::Identity),
            _ => Transform::Product(flat),
        }
    }

    /// Evaluates to a 4×4 matrix in f64. Products are multiplied left to right.
    pub fn to_dmat4(&self) -> DMat4 {
        match self {
            Transform::Identity => DMat4::IDENTITY,
            Transform::Tr(t) => DMat4::from_translation(*t),
            Transform::Scale(s) => DMat4::from_scale(*s),
            Transform::Rot { deg, axis } => DMat4::from_mat3(rotation_dmat3(*deg, *axis)),
            Transform::Shear(s) => DMat4::from_mat3(s.to_dmat3()),
            Transform::Reflect(n) => DMat4::from_mat3(reflection_dmat3(*n)),
            Transform::Matrix(m) => *m,
            Transform::Product(fs) => fs.iter().fold(DMat4::IDENTITY, |m, f| m * f.to_dmat4()),
        }
    }

    /// Evaluates to a 4×4 matrix on the f32 fast path: each factor is built (trigonometry in
    /// f64, then rounded once) and the product is accumulated in f32, as a GPU would.
    pub fn to_mat4(&self) -> Mat4 {
        match self {
            Transform::Product(fs) => fs.iter().fold(Mat4::IDENTITY, |m, f| m * f.to_mat4()),
            other => other.to_dmat4().as_mat4(),
        }
    }

    /// The 2D homogeneous 3×3 matrix (rows/columns x, y, w) of a planar transform.
    ///
    /// Fails when the transform mixes z with x, y or w (e.g. `Rot(30,1,0,0)` or `Tr(0,0,1)`);
    /// the z row itself is ignored, so `Scale(2,2,2)` is the 2D `Scale(2,2)`.
    pub fn to_dmat3_2d(&self) -> Result<DMat3, TransformError> {
        let m = self.to_dmat4();
        // Entries coupling z with the others (column-major: m.col(j)[i] is row i, column j).
        let couples_z = [
            m.col(2).x,
            m.col(2).y,
            m.col(2).w,
            m.col(0).z,
            m.col(1).z,
            m.col(3).z,
        ];
        if couples_z.iter().any(|&c| c != 0.0) {
            return Err(TransformError::NotPlanar);
        }
        let keep = |c: DVec4| DVec3::new(c.x, c.y, c.w);
        Ok(DMat3::from_cols(
            keep(m.col(0)),
            keep(m.col(1)),
            keep(m.col(3)),
        ))
    }

    /// Applies the transform to a point (w = 1) and divides by w.
    ///
    /// # Errors
    /// [`TransformError::PointAtInfinity`] when w = 0, and [`TransformError::NonFinite`] when
    /// the result overflows (w tiny, or invalid parameters).
    pub fn transform_point(&self, p: DVec3) -> Result<DVec3, TransformError> {
        let h = self.to_dmat4() * p.extend(1.0);
        if h.w == 0.0 {
            return Err(TransformError::PointAtInfinity);
        }
        let q = h.truncate() / h.w;
        if !q.is_finite() {
            return Err(TransformError::NonFinite {
                what: "transformed point",
            });
        }
        Ok(q)
    }

    /// Applies the linear part to a vector (w = 0): translations do not move directions.
    pub fn transform_vector(&self, v: DVec3) -> DVec3 {
        (self.to_dmat4() * v.extend(0.0)).truncate()
    }

    /// Transforms a normal by the inverse transpose of the linear part, computed from the
    /// closed-form inverse (so `Scale(2,1,1)` maps normals by `Scale(1/2,1,1)` exactly).
    /// The result is not normalised.
    ///
    /// # Errors
    /// The inverse's errors, and [`TransformError::Projective`] for a transform whose last row
    /// is not `(0,0,0,1)`: there the image of a plane's normal depends on the point, so no
    /// single matrix maps normals.
    pub fn transform_normal(&self, n: DVec3) -> Result<DVec3, TransformError> {
        if self.to_dmat4().row(3) != DVec4::W {
            return Err(TransformError::Projective);
        }
        let inv = self.inverse()?.to_dmat4();
        Ok(DMat3::from_mat4(inv).transpose() * n)
    }

    /// The matrix together with the magnitude that bounds its rounding, entry by entry.
    ///
    /// The magnitude is the product of the factors' magnitudes: `|F|` for every factor except
    /// rotations, whose entries come out of sin/cos and Rodrigues' sums with an *absolute*
    /// error of a few ε however small the entry, so their magnitude is 1 on every entry that is
    /// not an exact structural zero. The evaluated matrix then satisfies, per entry,
    /// `|fl(M) − M| ≤ γ(k)·magnitude` with `k` = 4 per product plus [`ROUNDINGS_PER_FACTOR`]
    /// per factor.
    pub fn to_dmat4_with_magnitude(&self) -> (DMat4, DMat4) {
        self.factors()
            .iter()
            .fold((DMat4::IDENTITY, DMat4::IDENTITY), |(m, a), f| {
                let fm = f.to_dmat4();
                (m * fm, a * factor_magnitude(f, fm))
            })
    }
}

/// Roundings inside one factor's evaluation (sin/cos, Rodrigues' products and sums, the
/// normalisation of an axis); 8 covers the worst, a rotation about a general axis.
pub const ROUNDINGS_PER_FACTOR: u32 = 8;

/// The rounding magnitude of one elementary factor (see [`Transform::to_dmat4_with_magnitude`]).
fn factor_magnitude(f: &Transform, m: DMat4) -> DMat4 {
    match f {
        Transform::Rot { axis: v, .. } | Transform::Reflect(v) => {
            // Only a coordinate axis gives structural zeros (exact whatever the angle); for any
            // other axis an entry that rounds to 0 may hide an error of a few ε.
            let coordinate = v.to_array().iter().filter(|&&c| c == 0.0).count() == 2;
            let mut mag = DMat4::IDENTITY;
            for c in 0..3 {
                for r in 0..3 {
                    mag.col_mut(c)[r] = if coordinate && m.col(c)[r] == 0.0 {
                        0.0
                    } else {
                        1.0
                    };
                }
            }
            mag
        }
        _ => m.abs(),
    }
}

/// `A * B` is the course's `A·B`: apply `B`, then `A`.
impl Mul for Transform {
    type Output = Transform;
    fn mul(self, rhs: Transform) -> Transform {
        Transform::product(vec![self, rhs])
    }
}

impl std::str::FromStr for Transform {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<Self, ParseError> {
        notation::parse(s)
    }
}

/// The rotation matrix of `Rot(deg, axis)` by Rodrigues' formula, with the sine and cosine of
/// the angle computed in degrees so that multiples of 90° are exact.
pub fn rotation_dmat3(deg: f64, axis: DVec3) -> DMat3 {
    let u = unit_direction(axis);
    let (s, c) = sin_cos_deg(deg);
    // For coordinate axes use the textbook matrices: they are exact where Rodrigues would
    // round `1 - c` (and keep exact zeros off the rotation plane).
    if axis.y == 0.0 && axis.z == 0.0 {
        let s = s * axis.x.signum();
        return DMat3::from_cols(DVec3::X, DVec3::new(0.0, c, s), DVec3::new(0.0, -s, c));
    }
    if axis.x == 0.0 && axis.z == 0.0 {
        let s = s * axis.y.signum();
        return DMat3::from_cols(DVec3::new(c, 0.0, -s), DVec3::Y, DVec3::new(s, 0.0, c));
    }
    if axis.x == 0.0 && axis.y == 0.0 {
        let s = s * axis.z.signum();
        return DMat3::from_cols(DVec3::new(c, s, 0.0), DVec3::new(-s, c, 0.0), DVec3::Z);
    }
    let t = 1.0 - c;
    let (x, y, z) = (u.x, u.y, u.z);
    DMat3::from_cols(
        DVec3::new(t * x * x + c, t * x * y + s * z, t * x * z - s * y),
        DVec3::new(t * x * y - s * z, t * y * y + c, t * y * z + s * x),
        DVec3::new(t * x * z + s * y, t * y * z - s * x, t * z * z + c),
    )
}

/// The mirror `I - 2·n·nᵀ/|n|²` about the plane through the origin with normal `n`.
pub fn reflection_dmat3(n: DVec3) -> DMat3 {
    let u = unit_direction(n);
    DMat3::IDENTITY - 2.0 * DMat3::from_cols(u * u.x, u * u.y, u * u.z)
}

/// `v` scaled by an exact power of two so that its largest component lies in [1, 2).
///
/// Multiplying by a power of two never rounds (short of the subnormal range), so directions
/// written as `(1e200, 1e200, 0)` or `(1e-200, 1e-200, 0)` become `(1, 1, 0)` exactly before any
/// squaring could overflow or underflow.
pub(crate) fn power_of_two_rescale(v: DVec3) -> DVec3 {
    let m = v.abs().max_element();
    if m == 0.0 || !m.is_finite() {
        return v;
    }
    // The exponent of m, so that m·2^-e ∈ [1, 2). Two steps keep each factor representable
    // (2^-e alone overflows for subnormal m).
    let e = m.log2().floor() as i32;
    let half = e / 2;
    v * 2f64.powi(-half) * 2f64.powi(half - e)
}

/// The unit vector along `v`, normalised without overflow or underflow.
fn unit_direction(v: DVec3) -> DVec3 {
    power_of_two_rescale(v).normalize()
}

fn finite(x: f64, what: &'static str) -> Result<(), TransformError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(TransformError::NonFinite { what })
    }
}

fn finite_vec(v: DVec3, what: &'static str) -> Result<(), TransformError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(TransformError::NonFinite { what })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DMat4, b: DMat4, tol: f64) -> bool {
        a.abs_diff_eq(b, tol)
    }

    #[test]
    fn rot_z_matches_the_course_matrix() {
        // The course's Rot(β,0,0,1): [[cos, -sin], [sin, cos]].
        let m = Transform::rot_z(30.0).to_dmat4();
        let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
        assert!((m.col(0).x - c).abs() < 1e-15 && (m.col(1).x + s).abs() < 1e-15);
        assert!((m.col(0).y - s).abs() < 1e-15 && (m.col(1).y - c).abs() < 1e-15);
    }

    #[test]
    fn rot_multiples_of_90_are_exact() {
        let m = Transform::rot_z(90.0).to_dmat4();
        assert_eq!(m.transform_point3(DVec3::X), DVec3::Y);
        let m = Transform::rot(180.0, 0.0, 2.0, 0.0).unwrap().to_dmat4();
        assert_eq!(
            m.transform_point3(DVec3::new(1.0, 2.0, 3.0)),
            DVec3::new(-1.0, 2.0, -3.0)
        );
    }

    #[test]
    fn rot_arbitrary_axis_agrees_with_glam() {
        let axis = DVec3::new(1.0, -2.0, 0.5);
        let ours = Transform::rot(37.0, axis.x, axis.y, axis.z)
            .unwrap()
            .to_dmat4();
        let glam = DMat4::from_axis_angle(axis.normalize(), 37f64.to_radians());
        // Both evaluate Rodrigues in f64 with slightly different sin/cos paths: a few ulps.
        assert!(close(ours, glam, 4.0 * f64::EPSILON));
    }

    #[test]
    fn rotation_about_coordinate_axes_is_right_handed() {
        // Right-hand rule: X→Y about z, Y→Z about x, Z→X about y.
        let rz = Transform::rot_z(90.0).to_dmat4();
        let rx = Transform::rot_x(90.0).to_dmat4();
        let ry = Transform::rot_y(90.0).to_dmat4();
        assert_eq!(rz.transform_vector3(DVec3::X), DVec3::Y);
        assert_eq!(rx.transform_vector3(DVec3::Y), DVec3::Z);
        assert_eq!(ry.transform_vector3(DVec3::Z), DVec3::X);
        let neg = Transform::rot(90.0, 0.0, 0.0, -1.0).unwrap().to_dmat4();
        assert_eq!(neg.transform_vector3(DVec3::X), -DVec3::Y);
    }

    #[test]
    fn product_applies_right_factor_first() {
        // Tr(2,3,0)·Rot(z,-90) applied to (1,0,0): rotate to (0,-1,0), then move to (2,2,0).
        let m = Transform::tr(2.0, 3.0, 0.0) * Transform::rot_z(-90.0);
        assert_eq!(
            m.transform_point(DVec3::X).unwrap(),
            DVec3::new(2.0, 2.0, 0.0)
        );
    }

    #[test]
    fn normals_use_the_inverse_transpose() {
        // The plane x = y has normal (1,-1,0); Scale(2,1,1) maps it to the plane x = 2y,
        // whose normal is (1,-2,0) — not Scale·n = (2,-1,0).
        let s = Transform::scale(2.0, 1.0, 1.0);
        let n = s.transform_normal(DVec3::new(1.0, -1.0, 0.0)).unwrap();
        assert_eq!(n, DVec3::new(0.5, -1.0, 0.0));
        assert!(
            Transform::scale(0.0, 1.0, 1.0)
                .transform_normal(DVec3::X)
                .is_err()
        );
    }

    #[test]
    fn constructors_refuse_bad_parameters() {
        assert_eq!(
            Transform::rot(10.0, 0.0, 0.0, 0.0),
            Err(TransformError::ZeroAxis)
        );
        assert_eq!(
            Transform::reflect(0.0, 0.0, 0.0),
            Err(TransformError::ZeroNormal)
        );
        assert!(matches!(
            Transform::rot(f64::NAN, 0.0, 0.0, 1.0),
            Err(TransformError::NonFinite { .. })
        ));
        assert!(Transform::matrix(DMat4::from_diagonal(DVec4::splat(f64::INFINITY))).is_err());
        assert!(Transform::tr(f64::NAN, 0.0, 0.0).validate().is_err());
    }

    #[test]
    fn planar_transforms_have_a_3x3_form() {
        let t = Transform::tr(1.0, 2.0, 0.0) * Transform::rot_z(90.0);
        let m = t.to_dmat3_2d().unwrap();
        assert_eq!(m * DVec3::new(1.0, 0.0, 1.0), DVec3::new(1.0, 3.0, 1.0));
        assert_eq!(
            Transform::rot_x(30.0).to_dmat3_2d(),
            Err(TransformError::NotPlanar)
        );
        assert_eq!(
            Transform::tr(0.0, 0.0, 1.0).to_dmat3_2d(),
            Err(TransformError::NotPlanar)
        );
    }

    #[test]
    fn reflect_line_2d_mirrors_across_the_line() {
        // The line y = x + 1 (through (0,1), direction (1,1)) maps (1,0) to (-1,2).
        let t = Transform::reflect_line_2d(DVec2::new(0.0, 1.0), DVec2::new(1.0, 1.0)).unwrap();
        let p = t.transform_point(DVec3::new(1.0, 0.0, 0.0)).unwrap();
        assert!((p - DVec3::new(-1.0, 2.0, 0.0)).length() < 1e-15);
        assert!(Transform::reflect_line_2d(DVec2::ZERO, DVec2::ZERO).is_err());
    }

    #[test]
    fn f32_path_agrees_with_f64() {
        let t =
            Transform::tr(1.0, 2.0, 3.0) * Transform::rot_z(45.0) * Transform::uniform_scale(2.0);
        let d = t.to_dmat4();
        let f = t.to_mat4().as_dmat4();
        // Three factors, entries ≤ 3 in magnitude: a few f32 ulps of 3.
        assert!(close(d, f, 8.0 * 3.0 * f32::EPSILON as f64));
    }
}
