//! The course's identities as data: every "=", "≠" and "?" of LES COMPOSITIONS SIMPLES,
//! LES COMPOSITIONS PLUS COMPLEXES, the scale before/after rotation slides, LES
//! TRANSFORMATIONS INVERSES and LA ROTATION AUTOUR D'UN POINT.
//!
//! Each [`Identity`] states what the course claims ([`Claim::Holds`] or [`Claim::Fails`]), the
//! kinds of its parameters, and how to build its two sides from concrete parameter values.
//! [`Identity::evaluate`] then checks the claim twice:
//! - **numerically**: both sides evaluated in f64 and compared entry by entry against the
//!   rounding bound `γ(k)·(|L₁|⋯|Lₙ| + |R₁|⋯|Rₘ|)` (products of the factors' magnitudes, the
//!   standard bound for a matrix product), with `k` counting the roundings. A factor's
//!   magnitude is `|F|`, except for rotations: their entries come out of sin/cos and
//!   Rodrigues' sums with an *absolute* error of a few ε, however small the entry (an entry
//!   `t·x·y + s·z` may cancel to 1e-38), so their magnitude is 1 on every entry that is not
//!   an exact structural zero;
//! - **symbolically**: the library's own algebra (`simplify`, `inverse`, `rewrite`,
//!   `commutes_with`) must produce the course's right-hand side, or the course's verdict.
//!
//! The property tests (`tests/identities.rs`) and `cargo xtask identities` both run this
//! catalogue, with the degeneracy-biased generators of `arbitrary` (feature `proptest`).

use crate::float::gamma_f64;
use crate::transform::{Rewrite, Transform};
use glam::{DMat4, DVec3};

/// What the course says of an identity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Claim {
    /// The two sides are equal for every parameter value.
    Holds,
    /// The two sides differ for generic parameter values (the course's "≠").
    Fails,
}

/// The kind of a parameter, which decides how the generators draw it.
///
/// The `Generic*` kinds stay away from the values where a "≠" turns into "=" (a factor of 1,
/// equal factors, angles that are multiples of 180°, a zero translation), by at least 0.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// Any real, biased toward 0, tiny and huge magnitudes.
    Length,
    /// Any non-zero real (scale factor), biased toward tiny, huge, 1 and near-1.
    Factor,
    /// Degrees in [-720, 720], biased toward 0, ±90, ±180 and values a few ulps from them.
    Angle,
    /// A unit axis (three slots), biased toward coordinate axes and axes a hair (1e-7) off them.
    Axis,
    /// A real with |x| ∈ [0.1, 10].
    GenericLength,
    /// A factor in ±[0.2, 5] with |f − 1| ≥ 0.1; successive generic factors differ by ≥ 0.1.
    GenericFactor,
    /// An angle in (5°, 175°) modulo sign: far from multiples of 180°.
    GenericAngle,
}

impl Param {
    /// How many f64 slots the parameter takes.
    pub fn slots(self) -> usize {
        if self == Param::Axis { 3 } else { 1 }
    }
}

/// One factor of a side: its matrix and the magnitude that bounds its entries' rounding.
#[derive(Debug, Clone, Copy)]
pub struct Term {
    /// The evaluated matrix.
    pub matrix: DMat4,
    /// Per-entry scale of the rounding error already in `matrix` and of the products it enters.
    pub magnitude: DMat4,
}

impl Term {
    /// A factor evaluated from a transform, with the magnitude rule of the module docs.
    pub fn of(t: &Transform) -> Term {
        let (matrix, magnitude) = t.to_dmat4_with_magnitude();
        Term { matrix, magnitude }
    }

    /// A factor whose magnitude is given (for matrices derived from rotations).
    pub fn with_magnitude(matrix: DMat4, magnitude: DMat4) -> Term {
        Term { matrix, magnitude }
    }
}

/// The two sides of an identity, as built from parameters.
#[derive(Debug, Clone)]
pub struct Sides {
    /// The left-hand side's factors (multiplied left to right).
    pub lhs: Vec<Term>,
    /// The right-hand side's factors.
    pub rhs: Vec<Term>,
    /// Extra roundings beyond the products (parameter arithmetic such as α+β or x/a, and the
    /// trigonometry of rotations).
    pub extra_roundings: u32,
    /// The library's symbolic verdict on the identity for these parameters: `true` when its
    /// algebra reproduces the course's right-hand side (for `Holds`) or answers "do not
    /// commute / not equal" (for `Fails`).
    pub symbolic: bool,
    /// The expressions, for display.
    pub text: String,
}

/// One identity of the course.
#[derive(Debug, Clone, Copy)]
pub struct Identity {
    /// Short stable name (used by tests and the xtask table).
    pub name: &'static str,
    /// The identity as the course writes it.
    pub course: &'static str,
    /// What the course claims.
    pub claim: Claim,
    /// Parameter kinds, in order.
    pub params: &'static [Param],
    build: fn(&[f64]) -> Sides,
}

/// The result of checking one identity at one parameter point.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Largest |lhs − rhs| entry.
    pub abs_error: f64,
    /// Largest |lhs − rhs| entry in units of ε·(magnitude of that entry), i.e. in ulps of the
    /// bound's scale.
    pub ulps: f64,
    /// The rounding bound `γ(k)` in the same units as `ulps` (≈ k).
    pub bound_ulps: f64,
    /// Whether every entry is within the rounding bound `γ(k)·magnitude`.
    pub numerically_equal: bool,
    /// The symbolic verdict (see [`Sides::symbolic`]).
    pub symbolic: bool,
    /// The expressions that were compared.
    pub text: String,
}

impl Evaluation {
    /// Whether this evaluation agrees with what the course says: for `Holds`, equal within the
    /// bound and reproduced symbolically; for `Fails`, clearly different (the difference is
    /// beyond 1000 times the bound, so no rounding could explain it) and refused symbolically.
    pub fn agrees_with(&self, claim: Claim) -> bool {
        match claim {
            Claim::Holds => self.numerically_equal && self.symbolic,
            Claim::Fails => self.ulps > 1e3 * self.bound_ulps && self.symbolic,
        }
    }
}

impl Identity {
    /// Builds both sides and checks them (see the module docs).
    ///
    /// # Panics
    /// If `params` has fewer slots than [`Identity::slots`] (a programming error of the caller).
    pub fn evaluate(&self, params: &[f64]) -> Evaluation {
        assert!(
            params.len() >= self.slots(),
            "{}: {} parameters given, {} needed",
            self.name,
            params.len(),
            self.slots()
        );
        let sides = (self.build)(params);
        let (l, l_abs) = product_with_magnitude(&sides.lhs);
        let (r, r_abs) = product_with_magnitude(&sides.rhs);
        let k = 4 * (sides.lhs.len() + sides.rhs.len()) as u32 + sides.extra_roundings;
        let bound = gamma_f64(k);
        let (mut abs_error, mut ulps, mut equal) = (0.0f64, 0.0f64, true);
        let mut saw_nan = false;
        for ((a, b), m) in l
            .to_cols_array()
            .iter()
            .zip(r.to_cols_array())
            .zip((l_abs + r_abs).to_cols_array())
        {
            let d = (a - b).abs();
            abs_error = abs_error.max(d);
            if m > 0.0 {
                ulps = ulps.max(d / (f64::EPSILON * m));
            } else if d > 0.0 {
                ulps = f64::INFINITY;
            }
            saw_nan |= d.is_nan();
            equal &= d <= bound * m;
        }
        // A NaN on either side must fail and show, not vanish in f64::max.
        if saw_nan {
            ulps = f64::NAN;
            equal = false;
        }
        Evaluation {
            abs_error,
            ulps,
            bound_ulps: bound / f64::EPSILON,
            numerically_equal: equal,
            symbolic: sides.symbolic,
            text: sides.text,
        }
    }

    /// Number of f64 slots the parameters take.
    pub fn slots(&self) -> usize {
        self.params.iter().map(|p| p.slots()).sum()
    }
}

/// The product of the factors and the product of their absolute values (the magnitude that
/// bounds the rounding error of each entry).
fn product_with_magnitude(factors: &[Term]) -> (DMat4, DMat4) {
    factors
        .iter()
        .fold((DMat4::IDENTITY, DMat4::IDENTITY), |(m, a), f| {
            (m * f.matrix, a * f.magnitude)
        })
}

fn m(t: &Transform) -> DMat4 {
    t.to_dmat4()
}

fn ms(ts: &[&Transform]) -> Vec<Term> {
    ts.iter().map(|t| Term::of(t)).collect()
}

/// `d1 ≡ d2 (mod 360°)` up to the rounding of angle sums of magnitude ≤ 1440°.
fn angles_congruent(d1: f64, d2: f64) -> bool {
    let r = ((d1 - d2) % 360.0).abs();
    let tol = 4.0 * crate::float::ulp_f64(1440.0);
    r <= tol || 360.0 - r <= tol
}

/// Whether `t` is the rotation `Rot(deg, u)` up to full turns (or the identity for a full turn).
fn is_rotation(t: &Transform, deg: f64, u: DVec3) -> bool {
    match t {
        Transform::Identity => angles_congruent(deg, 0.0),
        Transform::Rot { deg: d, axis } => match crate::transform::same_line(*axis, u) {
            Some(true) => angles_congruent(*d, deg),
            Some(false) => angles_congruent(-*d, deg),
            None => false,
        },
        _ => false,
    }
}

fn axis(p: &[f64]) -> DVec3 {
    DVec3::new(p[0], p[1], p[2])
}

fn rot(deg: f64, u: DVec3) -> Transform {
    Transform::Rot { deg, axis: u }
}

/// Roundings of one rotation's entries (sin/cos, Rodrigues' products and sums).
const ROT: u32 = 8;
/// Roundings of an angle sum α+β with |α|,|β| ≤ 720: |α+β|·ε degrees ≈ 1440·ε·π/180 ≈ 25ε in
/// the unit-magnitude entries of the rotation.
const ANGLE_SUM: u32 = 26;

fn equal_sides(lhs: &[&Transform], rhs: &[&Transform], extra: u32, symbolic: bool) -> Sides {
    let text = format!(
        "{} vs {}",
        Transform::product(lhs.iter().map(|t| (*t).clone()).collect()),
        Transform::product(rhs.iter().map(|t| (*t).clone()).collect())
    );
    Sides {
        lhs: ms(lhs),
        rhs: ms(rhs),
        extra_roundings: extra,
        symbolic,
        text,
    }
}

/// `A·B` against `B·A`, with the symbolic verdict of `commutes_with`.
fn commutation(a: &Transform, b: &Transform, extra: u32, claim: Claim) -> Sides {
    let c = a.commutes_with(b);
    let symbolic = match claim {
        Claim::Holds => c.commutes,
        Claim::Fails => !c.commutes,
    };
    equal_sides(&[a, b], &[b, a], extra, symbolic)
}

/// The Gram matrix `MᵀM` of the linear part against its diagonal: equal iff the columns (the
/// new basis vectors) are orthogonal.
fn orthogonal_basis(t: &Transform, claim: Claim) -> Sides {
    let l = DMat4::from_mat3(glam::DMat3::from_mat4(m(t)));
    let gram = l.transpose() * l;
    let diag = DMat4::from_diagonal(glam::DVec4::new(
        gram.col(0).x,
        gram.col(1).y,
        gram.col(2).z,
        1.0,
    ));
    let orthogonal = [(0, 1), (0, 2), (1, 2)]
        .iter()
        .all(|&(i, j)| gram.col(i)[j] == 0.0);
    let symbolic = match claim {
        Claim::Holds => true,
        Claim::Fails => !orthogonal,
    };
    // Compare the product Mᵀ·M with its diagonal. Rotation entries are O(1)-accurate (module
    // docs), so both Gram factors take the magnitude of the factors' magnitudes' product.
    let mag = t
        .factors()
        .iter()
        .fold(DMat4::IDENTITY, |a, f| a * Term::of(f).magnitude);
    let mag = DMat4::from_mat3(glam::DMat3::from_mat4(mag));
    Sides {
        lhs: vec![
            Term::with_magnitude(l.transpose(), mag.transpose()),
            Term::with_magnitude(l, mag),
        ],
        rhs: vec![Term::of(&Transform::Matrix(diag))],
        extra_roundings: ROT,
        symbolic,
        text: format!("columns of {t}"),
    }
}

/// The whole catalogue, in the course's order.
pub fn catalogue() -> &'static [Identity] {
    use Claim::*;
    use Param::*;
    const L: Param = Length;
    const F: Param = Factor;
    &[
        Identity {
            name: "tr_tr_sum",
            course: "Tr(x₁,y₁,z₁)·Tr(x₂,y₂,z₂) = Tr(x₁+x₂, y₁+y₂, z₁+z₂)",
            claim: Holds,
            params: &[L, L, L, L, L, L],
            build: |p| {
                let (a, b) = (
                    Transform::tr(p[0], p[1], p[2]),
                    Transform::tr(p[3], p[4], p[5]),
                );
                let sum = Transform::tr(p[0] + p[3], p[1] + p[4], p[2] + p[5]);
                // Compared after simplifying both sides: Tr(0,0,0) and I are the same transform.
                let symbolic = (a.clone() * b.clone()).simplify() == sum.simplify();
                equal_sides(&[&a, &b], &[&sum], 1, symbolic)
            },
        },
        Identity {
            name: "tr_tr_commute",
            course: "Tr(x₂,y₂,z₂)·Tr(x₁,y₁,z₁) = Tr(x₁,y₁,z₁)·Tr(x₂,y₂,z₂)",
            claim: Holds,
            params: &[L, L, L, L, L, L],
            build: |p| {
                commutation(
                    &Transform::tr(p[0], p[1], p[2]),
                    &Transform::tr(p[3], p[4], p[5]),
                    0,
                    Holds,
                )
            },
        },
        Identity {
            name: "scale_scale_product",
            course: "Scale(a,b,c)·Scale(d,e,f) = Scale(ad,be,cf)",
            claim: Holds,
            params: &[F, F, F, F, F, F],
            build: |p| {
                let (a, b) = (
                    Transform::scale(p[0], p[1], p[2]),
                    Transform::scale(p[3], p[4], p[5]),
                );
                let prod = Transform::scale(p[0] * p[3], p[1] * p[4], p[2] * p[5]);
                let symbolic = (a.clone() * b.clone()).simplify() == prod.simplify();
                equal_sides(&[&a, &b], &[&prod], 1, symbolic)
            },
        },
        Identity {
            name: "scale_scale_commute",
            course: "Scale(a,b,c)·Scale(d,e,f) = Scale(d,e,f)·Scale(a,b,c)",
            claim: Holds,
            params: &[F, F, F, F, F, F],
            build: |p| {
                commutation(
                    &Transform::scale(p[0], p[1], p[2]),
                    &Transform::scale(p[3], p[4], p[5]),
                    0,
                    Holds,
                )
            },
        },
        Identity {
            name: "rot_rot_same_axis_sum",
            course: "Rot(α,0,0,1)·Rot(β,0,0,1) = Rot(α+β,0,0,1)   (here about any axis u)",
            claim: Holds,
            params: &[Angle, Angle, Axis],
            build: |p| {
                let u = axis(&p[2..5]);
                let (a, b, sum) = (rot(p[0], u), rot(p[1], u), rot(p[0] + p[1], u));
                let symbolic = is_rotation(&(a.clone() * b.clone()).simplify(), p[0] + p[1], u);
                equal_sides(&[&a, &b], &[&sum], 3 * ROT + ANGLE_SUM, symbolic)
            },
        },
        Identity {
            name: "rot_rot_same_axis_commute",
            course: "Rot(α,0,0,1)·Rot(β,0,0,1) = Rot(β,0,0,1)·Rot(α,0,0,1)   (here about any axis u)",
            claim: Holds,
            params: &[Angle, Angle, Axis],
            build: |p| {
                let u = axis(&p[2..5]);
                commutation(&rot(p[0], u), &rot(p[1], u), 2 * ROT, Holds)
            },
        },
        Identity {
            name: "tr_scale_not_commute",
            course: "Tr(x,y,z)·Scale(a,b,c) ≠ Scale(a,b,c)·Tr(x,y,z)",
            claim: Fails,
            params: &[
                GenericLength,
                GenericLength,
                GenericLength,
                GenericFactor,
                GenericFactor,
                GenericFactor,
            ],
            build: |p| {
                commutation(
                    &Transform::tr(p[0], p[1], p[2]),
                    &Transform::scale(p[3], p[4], p[5]),
                    0,
                    Fails,
                )
            },
        },
        Identity {
            name: "tr_scale_rewrite",
            course: "Tr(x,y,z)·Scale(a,b,c) = Scale(a,b,c)·Tr(x/a, y/b, z/c)",
            claim: Holds,
            params: &[L, L, L, F, F, F],
            build: |p| {
                let (t, s) = (
                    Transform::tr(p[0], p[1], p[2]),
                    Transform::scale(p[3], p[4], p[5]),
                );
                let moved = Transform::tr(p[0] / p[3], p[1] / p[4], p[2] / p[5]);
                let symbolic = (t.clone() * s.clone())
                    .rewrite(Rewrite::ScaleBeforeTranslation)
                    .ok()
                    == Some(s.clone() * moved.clone());
                equal_sides(&[&t, &s], &[&s, &moved], 1, symbolic)
            },
        },
        Identity {
            name: "tr_rot_not_commute",
            course: "Tr(x,y,z)·Rot(α,0,0,1) ≠ Rot(α,0,0,1)·Tr(x,y,z)",
            claim: Fails,
            params: &[GenericLength, GenericLength, GenericLength, GenericAngle],
            build: |p| {
                commutation(
                    &Transform::tr(p[0], p[1], p[2]),
                    &Transform::rot_z(p[3]),
                    ROT,
                    Fails,
                )
            },
        },
        Identity {
            name: "rot_z_rot_y_not_commute",
            course: "Rot(α,0,0,1)·Rot(β,0,1,0) ≠ Rot(β,0,1,0)·Rot(α,0,0,1)",
            claim: Fails,
            params: &[GenericAngle, GenericAngle],
            build: |p| {
                commutation(
                    &Transform::rot_z(p[0]),
                    &Transform::rot_y(p[1]),
                    2 * ROT,
                    Fails,
                )
            },
        },
        Identity {
            name: "uniform_scale_rot_commute",
            course: "Scale(a,a,a)·Rot(β,0,0,1) = Rot(β,0,0,1)·Scale(a,a,a)   (here about any axis u)",
            claim: Holds,
            params: &[F, Angle, Axis],
            build: |p| {
                commutation(
                    &Transform::uniform_scale(p[0]),
                    &rot(p[1], axis(&p[2..5])),
                    ROT,
                    Holds,
                )
            },
        },
        Identity {
            name: "scale_rot_not_commute",
            course: "Scale(a,b,c)·Rot(β,0,0,1) ≠ Rot(β,0,0,1)·Scale(a,b,c)",
            claim: Fails,
            params: &[GenericFactor, GenericFactor, GenericFactor, GenericAngle],
            build: |p| {
                commutation(
                    &Transform::scale(p[0], p[1], p[2]),
                    &Transform::rot_z(p[3]),
                    ROT,
                    Fails,
                )
            },
        },
        Identity {
            name: "rot_then_scale_matrix",
            course: "Rot(β,0,0,1)·Scale(a,b,c) = [[a·cos β, −b·sin β, 0, 0], [a·sin β, b·cos β, 0, 0], [0,0,1,0], [0,0,0,1]]   (slide: c = 1)",
            claim: Holds,
            params: &[F, F, Angle],
            build: |p| {
                let (a, b) = (p[0], p[1]);
                let (s, c) = crate::float::sin_cos_deg(p[2]);
                let written = Transform::Matrix(DMat4::from_cols_array(&[
                    a * c,
                    a * s,
                    0.0,
                    0.0,
                    -b * s,
                    b * c,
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
                ]));
                equal_sides(
                    &[&Transform::rot_z(p[2]), &Transform::scale(a, b, 1.0)],
                    &[&written],
                    ROT + 1,
                    true,
                )
            },
        },
        Identity {
            name: "rot_then_scale_orthogonal_basis",
            course: "Rot(β,0,0,1)·Scale(a,b,c): les nouveaux vecteurs de la base sont orthogonaux",
            claim: Holds,
            params: &[F, F, F, Angle],
            build: |p| {
                orthogonal_basis(
                    &(Transform::rot_z(p[3]) * Transform::scale(p[0], p[1], p[2])),
                    Holds,
                )
            },
        },
        Identity {
            name: "scale_then_rot_matrix",
            course: "Scale(a,b,c)·Rot(β,0,0,1) = [[a·cos β, −a·sin β, 0, 0], [b·sin β, b·cos β, 0, 0], [0,0,1,0], [0,0,0,1]]   (slide: c = 1)",
            claim: Holds,
            params: &[F, F, Angle],
            build: |p| {
                let (a, b) = (p[0], p[1]);
                let (s, c) = crate::float::sin_cos_deg(p[2]);
                let written = Transform::Matrix(DMat4::from_cols_array(&[
                    a * c,
                    b * s,
                    0.0,
                    0.0,
                    -a * s,
                    b * c,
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
                ]));
                equal_sides(
                    &[&Transform::scale(a, b, 1.0), &Transform::rot_z(p[2])],
                    &[&written],
                    ROT + 1,
                    true,
                )
            },
        },
        Identity {
            name: "scale_then_rot_basis_not_orthogonal",
            course: "Scale(a,b,c)·Rot(β,0,0,1): les vecteurs de la base ne sont pas orthogonaux!",
            claim: Fails,
            params: &[GenericFactor, GenericFactor, GenericFactor, GenericAngle],
            build: |p| {
                orthogonal_basis(
                    &(Transform::scale(p[0], p[1], p[2]) * Transform::rot_z(p[3])),
                    Fails,
                )
            },
        },
        Identity {
            name: "tr_inverse",
            course: "Tr(x,y,z)⁻¹ = Tr(−x,−y,−z)",
            claim: Holds,
            params: &[L, L, L],
            build: |p| {
                let t = Transform::tr(p[0], p[1], p[2]);
                let inv = Transform::tr(-p[0], -p[1], -p[2]);
                let symbolic = t.inverse().ok() == Some(inv.clone());
                equal_sides(&[&t, &inv], &[&Transform::Identity], 0, symbolic)
            },
        },
        Identity {
            name: "rot_inverse",
            course: "Rot(α,0,0,1)⁻¹ = Rot(−α,0,0,1)   (here about any axis u)",
            claim: Holds,
            params: &[Angle, Axis],
            build: |p| {
                let u = axis(&p[1..4]);
                let (r, inv) = (rot(p[0], u), rot(-p[0], u));
                let symbolic = r.inverse().ok() == Some(inv.clone());
                equal_sides(&[&r, &inv], &[&Transform::Identity], 2 * ROT, symbolic)
            },
        },
        Identity {
            name: "rot_inverse_is_transpose",
            course: "Rot(−α,0,0,1) = Rot(α,0,0,1)ᵀ (orthogonal!)   (here about any axis u)",
            claim: Holds,
            params: &[Angle, Axis],
            build: |p| {
                let u = axis(&p[1..4]);
                let r = Term::of(&rot(p[0], u));
                let transposed =
                    Term::with_magnitude(r.matrix.transpose(), r.magnitude.transpose());
                let mut sides = equal_sides(&[&rot(-p[0], u)], &[], 2 * ROT, true);
                sides.rhs = vec![transposed];
                sides
            },
        },
        Identity {
            name: "scale_inverse",
            course: "Scale(a,b,c)⁻¹ = Scale(1/a, 1/b, 1/c)",
            claim: Holds,
            params: &[F, F, F],
            build: |p| {
                let s = Transform::scale(p[0], p[1], p[2]);
                let inv = Transform::scale(1.0 / p[0], 1.0 / p[1], 1.0 / p[2]);
                let symbolic = s.inverse().ok() == Some(inv.clone());
                equal_sides(&[&s, &inv], &[&Transform::Identity], 1, symbolic)
            },
        },
        Identity {
            name: "product_inverse",
            course: "M = Tr(x,y,z)·Rot(α,u)·Scale(a,b,c): M⁻¹ = Scale(a,b,c)⁻¹·Rot(α,u)⁻¹·Tr(x,y,z)⁻¹",
            claim: Holds,
            params: &[L, L, L, Angle, Axis, F, F, F],
            build: |p| {
                let t = Transform::tr(p[0], p[1], p[2]);
                let r = rot(p[3], axis(&p[4..7]));
                let s = Transform::scale(p[7], p[8], p[9]);
                let course = Transform::product(vec![
                    s.inverse().unwrap_or(Transform::Identity),
                    r.inverse().unwrap_or(Transform::Identity),
                    t.inverse().unwrap_or(Transform::Identity),
                ]);
                let mm = Transform::product(vec![t, r, s]);
                let symbolic = mm.inverse().ok() == Some(course.clone());
                let mut lhs: Vec<&Transform> = mm.factors();
                lhs.extend(course.factors());
                equal_sides(&lhs, &[&Transform::Identity], 2 * ROT + 2, symbolic)
            },
        },
        Identity {
            name: "product_inverse_wrong_order",
            course: "(A·B)⁻¹ ≠ A⁻¹·B⁻¹   (A = Tr(x,y,z), B = Rot(α,0,0,1))",
            claim: Fails,
            params: &[GenericLength, GenericLength, GenericLength, GenericAngle],
            build: |p| {
                let (a, b) = (Transform::tr(p[0], p[1], p[2]), Transform::rot_z(p[3]));
                let right = (a.clone() * b.clone())
                    .inverse()
                    .unwrap_or(Transform::Identity);
                let wrong = Transform::product(vec![
                    a.inverse().unwrap_or(Transform::Identity),
                    b.inverse().unwrap_or(Transform::Identity),
                ]);
                let symbolic = right.simplify() != wrong.simplify();
                equal_sides(&right.factors(), &wrong.factors(), 2 * ROT, symbolic)
            },
        },
        Identity {
            name: "rotation_about_point_matrix",
            course: "T(x,y,0)·R(z,θ)·T(−x,−y,0) = [[cos θ, −sin θ, pₓ(1−cos θ) + p_y sin θ], [sin θ, cos θ, p_y(1−cos θ) − pₓ sin θ], [0,0,1]]",
            claim: Holds,
            params: &[L, L, Angle],
            build: |p| rotation_about_point(p, -1.0, Holds),
        },
        Identity {
            name: "rotation_about_point_slide_typo",
            course: "the slide's second row p_y(1−cos θ) + pₓ sin θ (sign slip) ≠ T(p)·R(z,θ)·T(−p)",
            claim: Fails,
            params: &[GenericLength, GenericLength, GenericAngle],
            build: |p| rotation_about_point(p, 1.0, Fails),
        },
    ]
}

/// `T(p)·R(z,θ)·T(−p)` against the written-out matrix whose second-row translation has
/// `sign · pₓ sin θ` (−1 is the derivation, +1 the slide).
fn rotation_about_point(p: &[f64], sign: f64, claim: Claim) -> Sides {
    let (px, py) = (p[0], p[1]);
    let (s, c) = crate::float::sin_cos_deg(p[2]);
    let composed = Transform::rot_about(DVec3::new(px, py, 0.0), p[2], DVec3::Z)
        .unwrap_or(Transform::Identity);
    let written = DMat4::from_cols_array(&[
        c,
        s,
        0.0,
        0.0,
        -s,
        c,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
        0.0,
        px * (1.0 - c) + py * s,
        py * (1.0 - c) + sign * px * s,
        0.0,
        1.0,
    ]);
    let written = Transform::Matrix(written);
    let symbolic = match claim {
        Claim::Holds => true,
        // The slide's entry is off by 2·pₓ·sin θ ≥ 2·0.1·sin 5° = 0.017 for the generic
        // parameters (|pₓ| ≥ 0.1, θ ∈ ±(5°, 175°)); rounding is ≤ 1e-14·(1+|p|). 1e-9 splits them.
        Claim::Fails => !composed
            .to_dmat4()
            .abs_diff_eq(written.to_dmat4(), 1e-9 * (1.0 + px.abs() + py.abs())),
    };
    let mut sides = equal_sides(&composed.factors(), &[&written], ROT + 4, symbolic);
    sides.text = format!("{composed} vs {written}");
    sides
}

/// Looks an identity up by name.
pub fn find(name: &str) -> Option<&'static Identity> {
    catalogue().iter().find(|i| i.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogue_names_are_unique() {
        let mut names: Vec<_> = catalogue().iter().map(|i| i.name).collect();
        names.sort_unstable();
        let n = names.len();
        names.dedup();
        assert_eq!(names.len(), n);
    }

    #[test]
    fn catalogue_holds_where_the_sides_cancel_to_the_identity() {
        // Tr(1,2,3)·Tr(-1,-2,-3) simplifies to I, which is the course's Tr(0,0,0).
        let e = find("tr_tr_sum")
            .unwrap()
            .evaluate(&[1.0, 2.0, 3.0, -1.0, -2.0, -3.0]);
        assert!(e.agrees_with(Claim::Holds), "{e:?}");
        let e = find("scale_scale_product")
            .unwrap()
            .evaluate(&[2.0, 2.0, 2.0, 0.5, 0.5, 0.5]);
        assert!(e.agrees_with(Claim::Holds), "{e:?}");
    }

    #[test]
    fn catalogue_reports_nan_instead_of_hiding_it() {
        let e = find("tr_tr_sum")
            .unwrap()
            .evaluate(&[f64::NAN, 0.0, 0.0, 1.0, 0.0, 0.0]);
        assert!(e.ulps.is_nan() && !e.numerically_equal);
        assert!(!e.agrees_with(Claim::Holds) && !e.agrees_with(Claim::Fails));
    }

    #[test]
    fn catalogue_agrees_with_the_course_at_simple_values() {
        // Hand-picked generic values (every slot filled; axes normalised).
        let values = [1.5, -2.0, 0.75, 2.5, 0.6, 3.0, 0.8, 1.7, 1.3, 2.2, 0.4];
        for id in catalogue() {
            let mut p: Vec<f64> = Vec::new();
            for (k, param) in id.params.iter().enumerate() {
                match param {
                    Param::Axis => p.extend([0.0, 0.6, 0.8]),
                    Param::Angle | Param::GenericAngle => p.push(37.0 + 11.0 * k as f64),
                    _ => p.push(values[k % values.len()]),
                }
            }
            let e = id.evaluate(&p);
            assert!(e.agrees_with(id.claim), "{}: {:?}", id.name, e);
        }
    }
}
