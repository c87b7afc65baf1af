//! Vector and triangle geometry of the course ("LES MATHS", "LE TRIANGLE", "LE PLAN",
//! "LES COORDONNÉES BARYCENTRIQUES"), written for robustness.
//!
//! - [`dot`] and the robust [`cross`]: every component of the cross product is a
//!   [`difference_of_products`], so nearly parallel edges
//!   keep their digits.
//! - [`triangle_normal`] `n = (P₁−P₀)×(P₂−P₀)/‖…‖` and [`triangle_area`] `A = ½‖P₀P₁ × P₀P₂‖`;
//!   a triangle whose cross product cannot be told from zero is a
//!   [`GeometryError::DegenerateTriangle`].
//! - [`barycentric_2d`] / [`barycentric_3d`]: the course's area ratios
//!   `a₁ = A(P₂P₃P)/A, a₂ = A(P₃P₁P)/A, a₃ = A(P₁P₂P)/A`, with *signed* areas so a point outside
//!   the triangle gets a negative coordinate and `a₁ + a₂ + a₃ = 1` always.
//! - [`Plane`] `Ax + By + Cz + D = 0` with `A² + B² + C² = 1`, from three points or a point and a
//!   normal; [`Plane::signed_distance`].
//! - [`reflect_point_across_line_2d`] and its homogeneous matrix [`reflection_across_line_2d`]
//!   (the course's "Comment refléter un objet par une ligne connue (2D)?").
//! - [`angle_between`]: `2·asin(‖a−b‖/2)` (or `π − 2·asin(‖a+b‖/2)`), accurate where `acos(a·b)`
//!   loses half its digits (near 0 and π).
//! - [`orthonormal_basis`]: the branchless `copysign` construction of Duff et al. (JCGT 2017).
//!
//! **Degeneracy test.** A computed cross product `c` is declared indistinguishable from zero
//! when `‖c‖ ≤ γ₆·‖t‖`, where `tᵢ = |a_j b_k| + |a_k b_j|` are the magnitudes of the two products
//! of each component. The derivation: the edge differences carry one rounding each (relative,
//! since `fl(p − q) = (p − q)(1 + δ)`), that is two per product, and the difference of
//! products adds at most `2u` of relative error, so each computed component differs from the
//! exact one by at most `γ₆·tᵢ` (Higham's `γₙ`, [`gamma`]). When the bound
//! covers the whole vector, the exact points may well be collinear, and we refuse rather than
//! return a normal made of rounding noise.
//!
//! **Scale.** The f64 constructions work on differences rescaled by a power of two (exact) to
//! unit size, and scale results back where they are not scale-invariant, so a triangle of size
//! 1e155 or 1e-165 — whose products of coordinates would overflow or underflow — gets the same
//! normal, plane and barycentric coordinates as the same triangle of size 1. The f32 functions
//! switch to the f64 path outside ±2^±60 for the same reason.
//!
//! f32 functions are the fast path; `_f64` twins are given for everything renderers use.

use glam::{DMat3, DVec2, DVec3, Vec3};

use crate::float::{
    difference_of_products, difference_of_products_f64, exponent_f64, gamma, gamma_f64, ldexp_f64,
    sum_of_products, sum_of_products_f64,
};

/// Errors of the geometric constructions: degenerate input is reported, never turned into NaN.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum GeometryError {
    /// The three points of a triangle are collinear or coincident (to within the rounding
    /// error bound of the cross product), so it has no normal and no non-zero area.
    #[error("degenerate triangle: the three points are collinear or coincident")]
    DegenerateTriangle,
    /// The three points given for a plane are collinear or coincident, so they do not
    /// determine a plane.
    #[error("collinear or coincident points do not determine a plane")]
    CollinearPoints,
    /// A normal or direction of zero length was given where a direction is needed.
    #[error("zero-length vector where a direction is needed")]
    ZeroVector,
    /// A line was given by two coincident points.
    #[error("degenerate line: the two points coincide")]
    DegenerateLine,
    /// An input coordinate is NaN or infinite.
    #[error("non-finite input coordinate")]
    NonFinite,
}

/// The scalar product `x·a + y·b + z·c` (course: "Scalaire"): lengths, projections, angles.
pub fn dot(a: Vec3, b: Vec3) -> f32 {
    a.dot(b)
}

/// The f64 twin of [`dot`].
pub fn dot_f64(a: DVec3, b: DVec3) -> f64 {
    a.dot(b)
}

/// The cross product `u × v = (u₂v₃ − u₃v₂, u₃v₁ − u₁v₃, u₁v₂ − u₂v₁)` (course: "Vectoriel"),
/// each component a Kahan difference of products (relative error ≤ 2u per component).
pub fn cross(u: Vec3, v: Vec3) -> Vec3 {
    Vec3::new(
        difference_of_products(u.y, v.z, u.z, v.y),
        difference_of_products(u.z, v.x, u.x, v.z),
        difference_of_products(u.x, v.y, u.y, v.x),
    )
}

/// The f64 twin of [`cross`].
pub fn cross_f64(u: DVec3, v: DVec3) -> DVec3 {
    DVec3::new(
        difference_of_products_f64(u.y, v.z, u.z, v.y),
        difference_of_products_f64(u.z, v.x, u.x, v.z),
        difference_of_products_f64(u.x, v.y, u.y, v.x),
    )
}

/// The per-component magnitudes `|u_j v_k| + |u_k v_j|` that bound the rounding error of
/// [`cross`] (see the module docs).
fn cross_magnitudes(u: Vec3, v: Vec3) -> Vec3 {
    let (u, v) = (u.abs(), v.abs());
    Vec3::new(
        sum_of_products(u.y, v.z, u.z, v.y),
        sum_of_products(u.z, v.x, u.x, v.z),
        sum_of_products(u.x, v.y, u.y, v.x),
    )
}

/// The f64 twin of [`cross_magnitudes`].
fn cross_magnitudes_f64(u: DVec3, v: DVec3) -> DVec3 {
    let (u, v) = (u.abs(), v.abs());
    DVec3::new(
        sum_of_products_f64(u.y, v.z, u.z, v.y),
        sum_of_products_f64(u.z, v.x, u.x, v.z),
        sum_of_products_f64(u.x, v.y, u.y, v.x),
    )
}

/// Euclidean length computed after scaling by the largest component, so that vectors with
/// components near `1e20` (whose squares overflow f32) still get a finite length.
fn scaled_length(c: Vec3) -> f32 {
    let m = c.abs().max_element();
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    m * (c / m).length()
}

/// The f64 twin of [`scaled_length`].
fn scaled_length_f64(c: DVec3) -> f64 {
    let m = c.abs().max_element();
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    m * (c / m).length()
}

/// Below 2⁻⁶⁰ or above 2⁶⁰ an f32 edge component risks underflow or overflow in the products
/// of the cross product (squares reach 2¹²⁰ ≈ 1.3e36 < f32::MAX ≈ 3.4e38, and 2⁻¹²⁰ is still a
/// normal f32), so the f32 paths switch to f64 outside that range.
const F32_SAFE_EDGE: std::ops::RangeInclusive<f32> =
    f32::from_bits((127 - 60) << 23)..=f32::from_bits((127 + 60) << 23);

/// Whether both edges have their largest component inside [`F32_SAFE_EDGE`] (or are exactly
/// zero, which the degeneracy test handles).
fn edges_in_f32_range(e1: Vec3, e2: Vec3) -> bool {
    let ok = |m: f32| m == 0.0 || F32_SAFE_EDGE.contains(&m);
    ok(e1.abs().max_element()) && ok(e2.abs().max_element())
}

/// The robust edge cross product `(P₁−P₀)×(P₂−P₀)` of a triangle, or an error when it cannot
/// be told from zero.
fn triangle_cross(p0: Vec3, p1: Vec3, p2: Vec3) -> Result<Vec3, GeometryError> {
    if !(p0.is_finite() && p1.is_finite() && p2.is_finite()) {
        return Err(GeometryError::NonFinite);
    }
    let (e1, e2) = (p1 - p0, p2 - p0);
    let c = cross(e1, e2);
    if scaled_length(c) <= gamma(6) * scaled_length(cross_magnitudes(e1, e2)) {
        return Err(GeometryError::DegenerateTriangle);
    }
    Ok(c)
}

/// The largest absolute coordinate of a set of vectors.
fn max_abs_f64(vs: &[DVec3]) -> f64 {
    vs.iter().fold(0.0f64, |a, v| a.max(v.abs().max_element()))
}

/// The differences `pᵢ − origin`, scaled by one common power of two `2⁻ᵏ` that brings the
/// largest coordinate into `[1, 2)`, and `k`. Power-of-two scaling is exact (only exponents
/// change), and every quantity computed from the result — normals, signed-area ratios,
/// barycentric coordinates, degeneracy tests — is either invariant under a uniform scale or
/// rescaled by `2ᵏ` afterwards, so products of coordinates near 1e155 or 1e-165 neither
/// overflow nor underflow. When a difference itself overflows (coordinates near `f64::MAX`),
/// the points are halved first (also exact).
fn scaled_differences<const N: usize>(origin: DVec3, pts: [DVec3; N]) -> ([DVec3; N], i32) {
    let mut d = pts.map(|p| p - origin);
    let mut k = 0;
    if !d.iter().all(|v| v.is_finite()) {
        d = pts.map(|p| p * 0.5 - origin * 0.5);
        k = 1;
    }
    let e = exponent_f64(max_abs_f64(&d));
    (d.map(|v| scale_vec3_f64(v, -e)), k + e)
}

/// `v·2ᵏ` componentwise (exact while the components stay normal).
fn scale_vec3_f64(v: DVec3, k: i32) -> DVec3 {
    DVec3::new(ldexp_f64(v.x, k), ldexp_f64(v.y, k), ldexp_f64(v.z, k))
}

/// The f64 twin of [`triangle_cross`], on edges rescaled to unit size: returns `(c′, k)` with
/// the true cross product `c = c′·2ᵏ`. Each edge is scaled by its own power of two, so a
/// triangle with one huge and one tiny edge is handled too; the degeneracy test compares two
/// quantities that scale alike, so it is unchanged by the scaling.
fn triangle_cross_f64(p0: DVec3, p1: DVec3, p2: DVec3) -> Result<(DVec3, i32), GeometryError> {
    if !(p0.is_finite() && p1.is_finite() && p2.is_finite()) {
        return Err(GeometryError::NonFinite);
    }
    let ([e1, e2], k) = scaled_differences(p0, [p1, p2]);
    // Rescale each edge on its own (the common scale above keeps their ratio).
    let (a, b) = (
        exponent_f64(e1.abs().max_element()),
        exponent_f64(e2.abs().max_element()),
    );
    let (e1, e2) = (scale_vec3_f64(e1, -a), scale_vec3_f64(e2, -b));
    let c = cross_f64(e1, e2);
    if scaled_length_f64(c) <= gamma_f64(6) * scaled_length_f64(cross_magnitudes_f64(e1, e2)) {
        return Err(GeometryError::DegenerateTriangle);
    }
    Ok((c, 2 * k + a + b))
}

/// The unit normal `n = (P₁−P₀)×(P₂−P₀)/‖(P₁−P₀)×(P₂−P₀)‖`, oriented by the right-hand rule
/// (counter-clockwise `P₀P₁P₂` seen from the tip of `n`).
///
/// # Errors
/// [`GeometryError::DegenerateTriangle`] for collinear or coincident points,
/// [`GeometryError::NonFinite`] for NaN/∞ coordinates.
pub fn triangle_normal(p0: Vec3, p1: Vec3, p2: Vec3) -> Result<Vec3, GeometryError> {
    if !edges_in_f32_range(p1 - p0, p2 - p0) {
        // Huge or tiny triangles: the f32 products would overflow or underflow, f64 does not.
        let d = |v: Vec3| v.as_dvec3();
        return triangle_normal_f64(d(p0), d(p1), d(p2)).map(DVec3::as_vec3);
    }
    let c = triangle_cross(p0, p1, p2)?;
    // Normalising after dividing by the largest component avoids overflow of ‖c‖².
    Ok((c / c.abs().max_element()).normalize())
}

/// The f64 twin of [`triangle_normal`].
pub fn triangle_normal_f64(p0: DVec3, p1: DVec3, p2: DVec3) -> Result<DVec3, GeometryError> {
    // The direction does not depend on the scale 2ᵏ of the cross product.
    let (c, _) = triangle_cross_f64(p0, p1, p2)?;
    Ok((c / c.abs().max_element()).normalize())
}

/// The area `A = ½‖P₀P₁ × P₀P₂‖` (0 for a degenerate triangle; NaN only for NaN input).
pub fn triangle_area(p0: Vec3, p1: Vec3, p2: Vec3) -> f32 {
    let (e1, e2) = (p1 - p0, p2 - p0);
    if !edges_in_f32_range(e1, e2) {
        // The area itself may overflow f32 (then it is +∞, honestly), but no intermediate does.
        return (0.5 * scaled_length_f64(cross_f64(e1.as_dvec3(), e2.as_dvec3()))) as f32;
    }
    0.5 * scaled_length(cross(e1, e2))
}

/// The f64 twin of [`triangle_area`].
pub fn triangle_area_f64(p0: DVec3, p1: DVec3, p2: DVec3) -> f64 {
    if !(p0.is_finite() && p1.is_finite() && p2.is_finite()) {
        return f64::NAN;
    }
    // On rescaled edges, then scaled back: the area overflows to +∞ or underflows only when
    // the true area is outside the f64 range, never because an intermediate product is.
    let ([e1, e2], k) = scaled_differences(p0, [p1, p2]);
    ldexp_f64(0.5 * scaled_length_f64(cross_f64(e1, e2)), 2 * k)
}

/// Twice the signed area of the 2D triangle `abc`: positive when `a, b, c` turn
/// counter-clockwise (the z component of `(b−a)×(c−a)`), computed with one difference of
/// products.
pub fn signed_area2_2d(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    let (e1, e2) = (b - a, c - a);
    difference_of_products_f64(e1.x, e2.y, e1.y, e2.x)
}

/// Barycentric coordinates `(a₁, a₂, a₃)` of `p` with respect to the 2D triangle `P₁P₂P₃`, by
/// the course's area ratios `a₁ = A(P₂P₃P)/A, a₂ = A(P₃P₁P)/A, a₃ = A(P₁P₂P)/A` with signed
/// areas: `p = a₁P₁ + a₂P₂ + a₃P₃`, `a₁ + a₂ + a₃ = 1`, and `p` is inside (or on the border)
/// exactly when all three are in `[0, 1]`.
///
/// # Errors
/// [`GeometryError::DegenerateTriangle`] when the triangle has no area (bound in the module
/// docs), [`GeometryError::NonFinite`] for NaN/∞ input.
pub fn barycentric_2d(p: DVec2, p1: DVec2, p2: DVec2, p3: DVec2) -> Result<DVec3, GeometryError> {
    if !(p.is_finite() && p1.is_finite() && p2.is_finite() && p3.is_finite()) {
        return Err(GeometryError::NonFinite);
    }
    // Area ratios are invariant under translation and uniform scale: work relative to P₁ with
    // coordinates rescaled to unit size (exact), so no product overflows or underflows.
    let lift = |v: DVec2| v.extend(0.0);
    let ([e1, e2, q], _) = scaled_differences(lift(p1), [lift(p2), lift(p3), lift(p)]);
    let (p1, p2, p3, p) = (DVec2::ZERO, e1.truncate(), e2.truncate(), q.truncate());
    let (e1, e2) = (p2, p3);
    let area2 = signed_area2_2d(p1, p2, p3);
    let bound = gamma_f64(6) * sum_of_products_f64(e1.x.abs(), e2.y.abs(), e1.y.abs(), e2.x.abs());
    if area2.abs() <= bound {
        return Err(GeometryError::DegenerateTriangle);
    }
    let a1 = signed_area2_2d(p2, p3, p) / area2;
    let a2 = signed_area2_2d(p3, p1, p) / area2;
    // The third coordinate from the identity a₁ + a₂ + a₃ = 1 would be cheaper, but computing
    // it from its own area keeps the three coordinates symmetric under relabelling.
    let a3 = signed_area2_2d(p1, p2, p) / area2;
    Ok(DVec3::new(a1, a2, a3))
}

/// Barycentric coordinates of `p` with respect to the 3D triangle `P₁P₂P₃`, by the same signed
/// area ratios measured along the triangle's normal `n = (P₂−P₁)×(P₃−P₁)`:
/// `a₁ = n·((P₃−P₂)×(P−P₂))/‖n‖²`, and cyclically.
///
/// A point off the triangle's plane gets the coordinates of its orthogonal projection onto
/// the plane (the component along `n` drops out of each signed area).
///
/// # Errors
/// As [`barycentric_2d`].
pub fn barycentric_3d(p: DVec3, p1: DVec3, p2: DVec3, p3: DVec3) -> Result<DVec3, GeometryError> {
    if !(p.is_finite() && p1.is_finite() && p2.is_finite() && p3.is_finite()) {
        return Err(GeometryError::NonFinite);
    }
    // Relative to P₁ and rescaled to unit size (exact; the ratios are scale-invariant).
    let ([e1, e2, q], _) = scaled_differences(p1, [p2, p3, p]);
    let (p1, p2, p3, p) = (DVec3::ZERO, e1, e2, q);
    let (c, k) = triangle_cross_f64(p1, p2, p3)?;
    let n = scale_vec3_f64(c, k);
    let nn = n.length_squared();
    let a1 = n.dot(cross_f64(p3 - p2, p - p2)) / nn;
    let a2 = n.dot(cross_f64(p1 - p3, p - p3)) / nn;
    let a3 = n.dot(cross_f64(p2 - p1, p - p1)) / nn;
    Ok(DVec3::new(a1, a2, a3))
}

/// The f32 fast path of [`barycentric_3d`] (switching to f64 for edges outside
/// ±2^±60, where the f32 products could overflow).
pub fn barycentric_3d_f32(p: Vec3, p1: Vec3, p2: Vec3, p3: Vec3) -> Result<Vec3, GeometryError> {
    if !p.is_finite() {
        return Err(GeometryError::NonFinite);
    }
    if !(edges_in_f32_range(p2 - p1, p3 - p1) && edges_in_f32_range(p - p1, p - p2)) {
        let d = |v: Vec3| v.as_dvec3();
        return barycentric_3d(d(p), d(p1), d(p2), d(p3)).map(DVec3::as_vec3);
    }
    let n = triangle_cross(p1, p2, p3)?;
    let nn = n.length_squared();
    let a1 = n.dot(cross(p3 - p2, p - p2)) / nn;
    let a2 = n.dot(cross(p1 - p3, p - p3)) / nn;
    let a3 = n.dot(cross(p2 - p1, p - p1)) / nn;
    Ok(Vec3::new(a1, a2, a3))
}

/// A plane `Ax + By + Cz + D = 0` stored normalised: `n = (A, B, C)` is a unit normal
/// (`A² + B² + C² = 1`, the course's "Normaliser (une option)") and `d = D`, so that
/// `n·p + d` is the signed distance of `p` to the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// The unit normal `(A, B, C)`.
    pub n: DVec3,
    /// The constant `D`, so that `n·p + d = 0` for every point `p` of the plane; it is also
    /// the signed distance of the origin to the plane.
    pub d: f64,
}

impl Plane {
    /// The plane through three points, answering the course's "Comment trouver l'équation si
    /// on a trois points?": `n = (P₁−P₀)×(P₂−P₀)` normalised (right-hand rule orientation),
    /// `D = −n·P₀`.
    ///
    /// # Errors
    /// [`GeometryError::CollinearPoints`] when the points are collinear or coincident (the
    /// bound of the module docs), [`GeometryError::NonFinite`] for NaN/∞ input.
    pub fn from_points(p0: DVec3, p1: DVec3, p2: DVec3) -> Result<Self, GeometryError> {
        let n = triangle_normal_f64(p0, p1, p2).map_err(|e| match e {
            GeometryError::DegenerateTriangle => GeometryError::CollinearPoints,
            other => other,
        })?;
        // D from the centroid rather than P₀ alone: the three points then sit symmetrically
        // around the plane and the largest residual is smaller. Each point is divided first so
        // that the sum cannot overflow.
        let centroid = p0 / 3.0 + p1 / 3.0 + p2 / 3.0;
        Ok(Self {
            n,
            d: -n.dot(centroid),
        })
    }

    /// The plane through `p` with normal direction `normal` (any non-zero length).
    ///
    /// # Errors
    /// [`GeometryError::ZeroVector`] for a zero normal, [`GeometryError::NonFinite`] for
    /// NaN/∞ input.
    pub fn from_point_normal(p: DVec3, normal: DVec3) -> Result<Self, GeometryError> {
        if !(p.is_finite() && normal.is_finite()) {
            return Err(GeometryError::NonFinite);
        }
        let m = normal.abs().max_element();
        if m == 0.0 {
            return Err(GeometryError::ZeroVector);
        }
        let n = (normal / m).normalize();
        Ok(Self { n, d: -n.dot(p) })
    }

    /// The coefficients `[A, B, C, D]` of `Ax + By + Cz + D = 0`.
    pub fn coefficients(&self) -> [f64; 4] {
        [self.n.x, self.n.y, self.n.z, self.d]
    }

    /// The signed distance `n·p + D`: positive on the side the normal points to.
    pub fn signed_distance(&self, p: DVec3) -> f64 {
        self.n.dot(p) + self.d
    }

    /// The orthogonal projection of `p` onto the plane.
    pub fn project(&self, p: DVec3) -> DVec3 {
        p - self.signed_distance(p) * self.n
    }
}

/// The unit direction of the line through `a` and `b`, or an error.
fn line_direction_2d(a: DVec2, b: DVec2) -> Result<DVec2, GeometryError> {
    if !(a.is_finite() && b.is_finite()) {
        return Err(GeometryError::NonFinite);
    }
    let d = b - a;
    let m = d.abs().max_element();
    if m == 0.0 {
        return Err(GeometryError::DegenerateLine);
    }
    Ok((d / m).normalize())
}

/// The mirror image of `p` across the line through `a` and `b` (2D): `p' = a + (2uuᵀ − I)(p − a)`
/// with `u` the unit direction of the line, i.e. the foot of the perpendicular is the midpoint
/// of `p p'`.
///
/// # Errors
/// [`GeometryError::DegenerateLine`] when `a == b`, [`GeometryError::NonFinite`] for NaN/∞.
pub fn reflect_point_across_line_2d(p: DVec2, a: DVec2, b: DVec2) -> Result<DVec2, GeometryError> {
    let u = line_direction_2d(a, b)?;
    let v = p - a;
    // 2(u·v)u − v: the component along the line is kept, the perpendicular one flipped.
    Ok(a + 2.0 * u.dot(v) * u - v)
}

/// The 3×3 homogeneous matrix of the reflection across the line through `a` and `b`:
/// `T(a)·Refl(φ)·T(−a)`, where `Refl(φ) = [[cos 2φ, sin 2φ], [sin 2φ, −cos 2φ]] = 2uuᵀ − I` is
/// the reflection across the parallel line through the origin at angle `φ`
/// (`u = (cos φ, sin φ)`). This is the course's "Quelle transformation fait ça?": translate
/// the line to the origin, reflect, translate back.
///
/// # Errors
/// As [`reflect_point_across_line_2d`].
pub fn reflection_across_line_2d(a: DVec2, b: DVec2) -> Result<DMat3, GeometryError> {
    let u = line_direction_2d(a, b)?;
    let (c2, s2) = (u.x * u.x - u.y * u.y, 2.0 * u.x * u.y);
    let linear = glam::DMat2::from_cols(DVec2::new(c2, s2), DVec2::new(s2, -c2));
    // Translation part t = a − L·a, so that a is a fixed point.
    let t = a - linear * a;
    Ok(DMat3::from_cols(
        DVec3::new(c2, s2, 0.0),
        DVec3::new(s2, -c2, 0.0),
        DVec3::new(t.x, t.y, 1.0),
    ))
}

/// `asin` with its argument clamped to `[−1, 1]`, for arguments that exceed 1 by rounding.
fn safe_asin(x: f32) -> f32 {
    x.clamp(-1.0, 1.0).asin()
}

/// The f64 twin of [`safe_asin`].
fn safe_asin_f64(x: f64) -> f64 {
    x.clamp(-1.0, 1.0).asin()
}

/// The angle in radians between two **unit** vectors, accurate over the whole range
/// `[0, π]`: `2·asin(‖a − b‖/2)` when `a·b ≥ 0`, else `π − 2·asin(‖a + b‖/2)`.
///
/// `acos(a·b)` is ill-conditioned near 0 and π (its derivative is infinite at ±1): for two
/// vectors 1e-4 rad apart in f32, `a·b` rounds to 1 and acos returns 0, while this returns the
/// angle to about 1e-8 (pbrt-v4 `AngleBetween`).
pub fn angle_between(a: Vec3, b: Vec3) -> f32 {
    if a.dot(b) < 0.0 {
        std::f32::consts::PI - 2.0 * safe_asin((a + b).length() / 2.0)
    } else {
        2.0 * safe_asin((b - a).length() / 2.0)
    }
}

/// The f64 twin of [`angle_between`].
pub fn angle_between_f64(a: DVec3, b: DVec3) -> f64 {
    if a.dot(b) < 0.0 {
        std::f64::consts::PI - 2.0 * safe_asin_f64((a + b).length() / 2.0)
    } else {
        2.0 * safe_asin_f64((b - a).length() / 2.0)
    }
}

/// Two unit vectors `(b₁, b₂)` completing the **unit** vector `n` to a right-handed
/// orthonormal basis (`b₁ × b₂ = n`), without branches or normalisation: Duff, Burgess,
/// Christensen, Hery, Kensler, Liani, Villemin, "Building an Orthonormal Basis, Revisited",
/// JCGT 6(1), 2017. The `copysign` choice of sign keeps `1/(s + n_z)` away from the
/// singularity at `n_z = −1` that Frisvad's original construction has.
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// The f64 twin of [`orthonormal_basis`].
pub fn orthonormal_basis_f64(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        DVec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::float::ulps_between;

    use crate::random::SplitMix64;

    #[test]
    fn cross_matches_course_formula() {
        let u = Vec3::new(1.0, 2.0, 3.0);
        let v = Vec3::new(-4.0, 5.0, 0.5);
        let expected = Vec3::new(
            u.y * v.z - u.z * v.y,
            u.z * v.x - u.x * v.z,
            u.x * v.y - u.y * v.x,
        );
        // Small integers and halves: every product and difference is exact, so the robust and
        // the textbook formula must agree exactly, and with glam.
        assert_eq!(cross(u, v), expected);
        assert_eq!(cross(u, v), u.cross(v));
        assert_eq!(cross_f64(u.as_dvec3(), v.as_dvec3()), expected.as_dvec3());
        assert_eq!(dot(u, v), 1.0 * -4.0 + 2.0 * 5.0 + 3.0 * 0.5);
        assert_eq!(dot_f64(u.as_dvec3(), v.as_dvec3()), 7.5);
    }

    #[test]
    fn cross_robust_for_nearly_parallel_edges() {
        // Nearly parallel f32 vectors: the exact cross (f64 from f32 inputs: every product is
        // exact in f64, 24+24 bits ≤ 53) against the robust and the naive f32 versions. The
        // robust one is within 2 ulp per component (relative error ≤ 2u); record that the naive
        // one is not, so the test cannot pass vacuously.
        let u = Vec3::new(1.000_000_1, 1.0, 0.999_999_9);
        let v = Vec3::new(1.0, 0.999_999_94, 1.000_000_1);
        let exact = cross_f64(u.as_dvec3(), v.as_dvec3());
        let robust = cross(u, v);
        for i in 0..3 {
            assert!(
                ulps_between(robust[i], exact[i] as f32) <= 2,
                "component {i}"
            );
        }
        let naive = Vec3::new(
            u.y * v.z - u.z * v.y,
            u.z * v.x - u.x * v.z,
            u.x * v.y - u.y * v.x,
        );
        let worst = (0..3)
            .map(|i| ulps_between(naive[i], exact[i] as f32))
            .max()
            .unwrap_or(0);
        assert!(worst > 2, "the naive form should lose digits here: {worst}");
    }

    #[test]
    fn triangle_normal_and_area_of_right_triangle() {
        let (p0, p1, p2) = (
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        );
        assert_eq!(triangle_normal(p0, p1, p2), Ok(Vec3::Z));
        assert_eq!(triangle_normal(p0, p2, p1), Ok(-Vec3::Z));
        assert_eq!(triangle_area(p0, p1, p2), 3.0);
        let d = |v: Vec3| v.as_dvec3();
        assert_eq!(triangle_normal_f64(d(p0), d(p1), d(p2)), Ok(DVec3::Z));
        assert_eq!(triangle_area_f64(d(p0), d(p1), d(p2)), 3.0);
    }

    #[test]
    fn triangle_normal_degenerate_is_error() {
        let p = Vec3::new(0.1, 0.2, 0.3);
        // Coincident points.
        assert_eq!(
            triangle_normal(p, p, p),
            Err(GeometryError::DegenerateTriangle)
        );
        // Collinear points whose differences round: p, 2p, 3p.
        assert_eq!(
            triangle_normal(p, 2.0 * p, 3.0 * p),
            Err(GeometryError::DegenerateTriangle)
        );
        let q = p.as_dvec3();
        assert_eq!(
            triangle_normal_f64(q, 2.0 * q, 3.0 * q),
            Err(GeometryError::DegenerateTriangle)
        );
        assert_eq!(
            triangle_normal(p, Vec3::NAN, p),
            Err(GeometryError::NonFinite)
        );
        assert_eq!(triangle_area(p, 2.0 * p, 2.0 * p), 0.0);
        // A thin but genuine sliver (height 1e-3 over length 1) is not degenerate, and its
        // normal is the exact one.
        let sliver = triangle_normal(Vec3::ZERO, Vec3::X, Vec3::new(0.5, 1e-3, 0.0));
        assert_eq!(sliver, Ok(Vec3::Z));
    }

    #[test]
    fn triangle_normal_survives_extreme_coordinates() {
        assert!(
            F32_SAFE_EDGE.contains(&1.0) && (*F32_SAFE_EDGE.end() - 1.152_921_5e18).abs() < 1e12
        );
        // ‖c‖² would be 1e80 and overflow f32: the scaled normalisation still works.
        let s = 1e20f32;
        let n = triangle_normal(Vec3::ZERO, Vec3::new(s, 0.0, 0.0), Vec3::new(0.0, s, 0.0));
        assert_eq!(n, Ok(Vec3::Z));
        // The area 5e39 exceeds f32::MAX: +∞ is the honest answer, not NaN or 0.
        assert_eq!(
            triangle_area(Vec3::ZERO, Vec3::new(s, 0.0, 0.0), Vec3::new(0.0, s, 0.0)),
            f32::INFINITY
        );
        // Tiny triangle: the f32 products (1e-40) would be subnormal and lose most digits.
        let t = 1e-20f32;
        let tiny = [Vec3::ZERO, Vec3::new(t, 0.0, 0.0), Vec3::new(0.0, t, 0.0)];
        assert_eq!(triangle_normal(tiny[0], tiny[1], tiny[2]), Ok(Vec3::Z));
        // The area 5e-41 is itself subnormal in f32: ~35000 subnormal steps, so one rounding
        // gives a relative error ≤ 2⁻¹⁵; 2⁻¹⁴ allows the f64 rounding of t² too.
        let area = f64::from(triangle_area(tiny[0], tiny[1], tiny[2]));
        let exact = 0.5 * f64::from(t) * f64::from(t);
        assert!(
            (area - exact).abs() / exact < 2f64.powi(-14),
            "{area} {exact}"
        );
    }

    #[test]
    fn barycentric_2d_area_ratios() {
        let (p1, p2, p3) = (DVec2::ZERO, DVec2::new(4.0, 0.0), DVec2::new(0.0, 2.0));
        // Vertices and centroid.
        assert_eq!(barycentric_2d(p1, p1, p2, p3), Ok(DVec3::X));
        assert_eq!(barycentric_2d(p2, p1, p2, p3), Ok(DVec3::Y));
        assert_eq!(barycentric_2d(p3, p1, p2, p3), Ok(DVec3::Z));
        let g = (p1 + p2 + p3) / 3.0;
        let a = barycentric_2d(g, p1, p2, p3).unwrap_or(DVec3::NAN);
        // Centroid: each ratio is (area/3)/area, one rounding of the division and a few in the
        // areas: a handful of ulps of 1/3.
        assert!((a - DVec3::splat(1.0 / 3.0)).abs().max_element() < 4.0 * f64::EPSILON);
        // An outside point gets a negative coordinate, and the sum is still 1.
        let out = barycentric_2d(DVec2::new(4.0, 2.0), p1, p2, p3).unwrap_or(DVec3::NAN);
        assert_eq!(out, DVec3::new(-1.0, 1.0, 1.0));
        // P = a₁P₁ + a₂P₂ + a₃P₃ for random points: small exact coordinates, tolerance a few
        // ulps of the coordinates (≤ 8).
        let mut rng = SplitMix64::new(7);
        for _ in 0..1000 {
            let p = DVec2::new(rng.signed() * 8.0, rng.signed() * 8.0);
            let a = barycentric_2d(p, p1, p2, p3).unwrap_or(DVec3::NAN);
            let back = a.x * p1 + a.y * p2 + a.z * p3;
            assert!((back - p).abs().max_element() < 16.0 * 8.0 * f64::EPSILON);
            assert!(
                (a.x + a.y + a.z - 1.0).abs() < 8.0 * f64::EPSILON * (1.0 + a.abs().max_element())
            );
        }
        assert_eq!(
            barycentric_2d(g, p1, p1, p3),
            Err(GeometryError::DegenerateTriangle)
        );
    }

    #[test]
    fn barycentric_3d_agrees_with_2d_and_projects() {
        let (q1, q2, q3) = (
            DVec2::new(1.0, 1.0),
            DVec2::new(5.0, 2.0),
            DVec2::new(2.0, 6.0),
        );
        let lift = |v: DVec2, z: f64| DVec3::new(v.x, v.y, z);
        let mut rng = SplitMix64::new(11);
        for _ in 0..200 {
            let p = DVec2::new(rng.signed() * 6.0, rng.signed() * 6.0);
            let a2 = barycentric_2d(p, q1, q2, q3).unwrap_or(DVec3::NAN);
            // The 3D triangle in the plane z = 0; the point lifted off the plane by h: the
            // coordinates are those of the projection, i.e. the 2D ones.
            let h = rng.signed() * 10.0;
            let a3 = barycentric_3d(lift(p, h), lift(q1, 0.0), lift(q2, 0.0), lift(q3, 0.0))
                .unwrap_or(DVec3::NAN);
            // Both are ratios of areas ≤ 36·12 computed with ≤ 4 roundings each: 1e-13 is
            // ~ 500 ulps of the largest coordinate, generous but derived from that size.
            assert!((a2 - a3).abs().max_element() < 1e-13, "{a2} {a3}");
            let a3f = barycentric_3d_f32(
                lift(p, h).as_vec3(),
                lift(q1, 0.0).as_vec3(),
                lift(q2, 0.0).as_vec3(),
                lift(q3, 0.0).as_vec3(),
            )
            .unwrap_or(Vec3::NAN);
            // The same in f32, where the inputs themselves round (relative 2⁻²⁴ of ≤ 10).
            assert!((a3f.as_dvec3() - a3).abs().max_element() < 1e-5);
        }
    }

    #[test]
    fn plane_from_points_normalised() {
        let pl = Plane::from_points(
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        )
        .unwrap_or(Plane {
            n: DVec3::NAN,
            d: f64::NAN,
        });
        // x + y + z − 1 = 0 normalised: n = (1,1,1)/√3, D = −1/√3.
        let k = 1.0 / 3f64.sqrt();
        let [a, b, c, d] = pl.coefficients();
        assert!((a * a + b * b + c * c - 1.0).abs() <= 2.0 * f64::EPSILON);
        for (got, want) in [(a, k), (b, k), (c, k), (d, -k)] {
            assert!((got - want).abs() <= 2.0 * f64::EPSILON, "{got} {want}");
        }
        assert!(pl.signed_distance(DVec3::ZERO) < 0.0);
        assert!((pl.signed_distance(DVec3::ONE) - 2.0 * k).abs() < 4.0 * f64::EPSILON);
        let proj = pl.project(DVec3::new(3.0, -1.0, 2.0));
        assert!(pl.signed_distance(proj).abs() < 8.0 * f64::EPSILON);
    }

    #[test]
    fn plane_from_collinear_points_is_error() {
        let p = DVec3::new(0.1, 0.7, -0.3);
        assert_eq!(
            Plane::from_points(p, 2.0 * p, -5.0 * p),
            Err(GeometryError::CollinearPoints)
        );
        assert_eq!(
            Plane::from_points(p, p, DVec3::ONE),
            Err(GeometryError::CollinearPoints)
        );
        assert_eq!(
            Plane::from_point_normal(p, DVec3::ZERO),
            Err(GeometryError::ZeroVector)
        );
        assert_eq!(
            Plane::from_points(p, DVec3::INFINITY, DVec3::ONE),
            Err(GeometryError::NonFinite)
        );
        let pn = Plane::from_point_normal(DVec3::new(0.0, 0.0, 2.0), DVec3::new(0.0, 0.0, 5.0));
        assert_eq!(
            pn,
            Ok(Plane {
                n: DVec3::Z,
                d: -2.0
            })
        );
    }

    #[test]
    fn reflection_across_line_2d_point_and_matrix() {
        // Across y = x: (x, y) ↦ (y, x).
        let r = reflect_point_across_line_2d(DVec2::new(3.0, 1.0), DVec2::ZERO, DVec2::ONE);
        let r = r.unwrap_or(DVec2::NAN);
        // u = (1,1)/√2 carries ~2 roundings per component, u·v and the products ~4 more, all
        // relative to |v| = √10: below 10·ε·|v|.
        assert!((r - DVec2::new(1.0, 3.0)).length() < 10.0 * f64::EPSILON * 10f64.sqrt());
        // Across the horizontal line y = 2: (x, y) ↦ (x, 4 − y), exactly.
        let a = DVec2::new(-1.0, 2.0);
        let b = DVec2::new(5.0, 2.0);
        assert_eq!(
            reflect_point_across_line_2d(DVec2::new(3.0, 7.0), a, b),
            Ok(DVec2::new(3.0, -3.0))
        );
        // The matrix does the same as the point function, is an involution and fixes the line.
        let mut rng = SplitMix64::new(3);
        for _ in 0..100 {
            let a = DVec2::new(rng.signed() * 5.0, rng.signed() * 5.0);
            let b = DVec2::new(rng.signed() * 5.0, rng.signed() * 5.0);
            let m = reflection_across_line_2d(a, b).unwrap_or(DMat3::NAN);
            let p = DVec2::new(rng.signed() * 5.0, rng.signed() * 5.0);
            let via_m = m.transform_point2(p);
            let via_fn = reflect_point_across_line_2d(p, a, b).unwrap_or(DVec2::NAN);
            // Coordinates ≤ ~15 with a few roundings each: 1e-13 ≈ 60 ulps of 15.
            assert!((via_m - via_fn).length() < 1e-13);
            assert!((m.transform_point2(via_m) - p).length() < 1e-13);
            assert!((m.transform_point2(a) - a).length() < 1e-13);
            assert!((m.determinant() + 1.0).abs() < 1e-14);
        }
        assert_eq!(
            reflection_across_line_2d(DVec2::ONE, DVec2::ONE),
            Err(GeometryError::DegenerateLine)
        );
    }

    #[test]
    fn angle_between_accurate_near_zero_and_pi() {
        // Two f32 unit vectors 1e-4 rad apart: acos of the f32 dot product is off by far more
        // than the robust formula, which is within ~1e-7 relative (a few f32 roundings).
        let theta = 1e-4f64;
        let a = Vec3::X;
        let b = Vec3::new(theta.cos() as f32, theta.sin() as f32, 0.0);
        let exact = angle_between_f64(a.as_dvec3(), b.as_dvec3());
        let robust = f64::from(angle_between(a, b));
        assert!((robust - exact).abs() < 1e-6 * exact, "{robust} {exact}");
        let naive = f64::from(a.dot(b).clamp(-1.0, 1.0).acos());
        assert!(
            (naive - exact).abs() > 1e-2 * exact,
            "naive {naive} vs {exact}"
        );
        // Near π through the other branch. The f32 result is π − (small angle) rounded: the
        // f32 constant π is 8.7e-8 from the real π and the subtraction rounds by at most half
        // an ulp of π (1.2e-7), while the small angle itself is good to ~1e-11: at most 2.1e-7.
        // Measured: 1.90e-7. Asserted 4e-7, under 2 ulp(π) = 4.8e-7.
        let c = -b;
        let robust_pi = f64::from(angle_between(a, c));
        assert!((robust_pi - (std::f64::consts::PI - exact)).abs() < 4e-7);
        // f64: right angle and opposite vectors.
        assert!(
            (angle_between_f64(DVec3::X, DVec3::Y) - std::f64::consts::FRAC_PI_2).abs()
                < 4.0 * f64::EPSILON
        );
        assert_eq!(angle_between_f64(DVec3::X, -DVec3::X), std::f64::consts::PI);
        assert_eq!(angle_between_f64(DVec3::Z, DVec3::Z), 0.0);
    }

    #[test]
    fn orthonormal_basis_is_orthonormal_right_handed() {
        let mut rng = SplitMix64::new(42);
        let mut dirs: Vec<DVec3> = (0..2000).map(|_| rng.unit_vector()).collect();
        // The poles and a near-south-pole direction, the singular spot of Frisvad's method.
        dirs.extend([
            DVec3::Z,
            -DVec3::Z,
            DVec3::new(1e-6, 0.0, -1.0).normalize(),
            DVec3::new(0.0, 0.0, -0.0),
        ]);
        for n in dirs {
            if n.length_squared() == 0.0 {
                continue;
            }
            let (b1, b2) = orthonormal_basis_f64(n);
            // Duff et al. report errors of a few ulps; 1e-15 is ~5 ulps of 1.
            for (x, y) in [(b1, b2), (b1, n), (b2, n)] {
                assert!(x.dot(y).abs() < 1e-15, "{n}");
            }
            assert!((b1.length() - 1.0).abs() < 1e-15 && (b2.length() - 1.0).abs() < 1e-15);
            assert!((b1.cross(b2) - n).length() < 1e-15, "{n}");
            let nf = n.as_vec3().normalize();
            let (f1, f2) = orthonormal_basis(nf);
            // The same in f32: ~5 ulps of 1 in f32 is 6e-7.
            assert!(f1.dot(f2).abs() < 6e-7 && f1.dot(nf).abs() < 6e-7 && f2.dot(nf).abs() < 6e-7);
            assert!((f1.cross(f2) - nf).length() < 6e-7);
        }
    }

    #[test]
    fn f64_constructions_survive_extreme_sizes() {
        // Review D13: a right triangle of size 1e155 (products 1e310 overflow) or 1e-165
        // (products 1e-330 underflow) was reported degenerate, and barycentric_2d failed at
        // 1e160. With the exact power-of-two rescaling, the answers do not depend on the size.
        for s in [1e-300, 1e-165, 1e-100, 1.0, 1e100, 1e155, 1e160, 1e300] {
            let (p0, p1, p2) = (
                DVec3::ZERO,
                DVec3::new(s, 0.0, 0.0),
                DVec3::new(0.0, s, 0.0),
            );
            assert_eq!(triangle_normal_f64(p0, p1, p2), Ok(DVec3::Z), "{s}");
            let pl = Plane::from_points(p0, p1, p2);
            assert_eq!(pl.map(|p| p.n), Ok(DVec3::Z), "{s}");
            assert_eq!(pl.map(|p| p.d), Ok(0.0), "{s}");
            // The same triangle off the origin.
            let o = DVec3::splat(s);
            assert_eq!(
                triangle_normal_f64(o + p0, o + p1, o + p2),
                Ok(DVec3::Z),
                "{s}"
            );
            // The area is ½s², which is representable for 1e-160 ≤ s ≤ 1e154.
            let area = triangle_area_f64(p0, p1, p2);
            let exact = 0.5 * s * s;
            if exact.is_normal() {
                assert!(
                    (area - exact).abs() <= f64::EPSILON * exact,
                    "{s}: {area} {exact}"
                );
            }
            // Barycentric coordinates of the vertices and of an interior point (¼, ¼).
            let (q1, q2, q3) = (DVec2::ZERO, DVec2::new(s, 0.0), DVec2::new(0.0, s));
            assert_eq!(barycentric_2d(q2, q1, q2, q3), Ok(DVec3::Y), "{s}");
            // The power-of-two rescaling is exact, so the coordinates at size s are bit for bit
            // those of the same triangle rescaled into [1, 2), and within the few roundings of
            // the area ratios of the exact (½, ¼, ¼): measured ≤ 0.5 ε (one rounding of a
            // coordinate near ½), asserted 2 ε.
            let unit = ldexp_f64(s, -exponent_f64(s));
            let at = |s: f64| {
                let (q1, q2, q3) = (DVec2::ZERO, DVec2::new(s, 0.0), DVec2::new(0.0, s));
                let inner = DVec2::splat(0.25 * s);
                let lift = |v: DVec2| v.extend(0.0);
                (
                    barycentric_2d(inner, q1, q2, q3),
                    barycentric_3d(lift(inner), lift(q1), lift(q2), lift(q3)),
                )
            };
            let (b2, b3) = at(s);
            assert_eq!((b2, b3), at(unit), "{s}");
            for b in [b2, b3] {
                let b = b.unwrap_or(DVec3::NAN);
                let err = (b - DVec3::new(0.5, 0.25, 0.25)).abs().max_element();
                assert!(err <= 2.0 * f64::EPSILON, "{s}: {b}");
            }
        }
        // Coordinates near f64::MAX, whose differences overflow, still give a plane.
        let m = f64::MAX / 2.0;
        let tri = (
            DVec3::new(-m, -m, 0.0),
            DVec3::new(m, -m, 0.0),
            DVec3::new(-m, m, 0.0),
        );
        assert_eq!(triangle_normal_f64(tri.0, tri.1, tri.2), Ok(DVec3::Z));
        // Degenerate triangles stay degenerate at every scale.
        for s in [1e-200, 1e200] {
            let p = DVec3::new(0.1, 0.2, 0.3) * s;
            assert_eq!(
                triangle_normal_f64(p, 2.0 * p, 3.0 * p),
                Err(GeometryError::DegenerateTriangle),
                "{s}"
            );
        }
    }
}
