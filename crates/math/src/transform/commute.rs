//! "A·B ? B·A": deciding the course's commutation questions.
//!
//! For pairs of elementary factors the answer is derived symbolically, with the exact
//! condition under which the pair commutes (e.g. `Tr(t)` and `Scale(s)` commute iff
//! `tᵢ·(sᵢ − 1) = 0` for every axis, since `Tr·Scale = Scale·Tr(x/a,…)`). Anything else is
//! decided numerically: `‖AB − BA‖` against the rounding bound of the two products.

use super::simplify::same_line;
use super::{ROUNDINGS_PER_FACTOR, Transform};
use crate::float::gamma_f64;
use glam::{DMat4, DVec3};

/// How a commutation question was decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// From the algebra of the two factors: exact for the parameters as given.
    Symbolic,
    /// From the two evaluated products, to within their rounding error.
    Numeric,
}

/// The answer to "does `A·B = B·A`?", with the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct Commutation {
    /// Whether the products are equal.
    pub commutes: bool,
    /// How it was decided.
    pub method: Method,
    /// Why, in a sentence.
    pub reason: String,
}

impl Commutation {
    fn symbolic(commutes: bool, reason: impl Into<String>) -> Self {
        Commutation {
            commutes,
            method: Method::Symbolic,
            reason: reason.into(),
        }
    }
}

impl Transform {
    /// Decides whether `self·other = other·self` (see the module docs).
    pub fn commutes_with(&self, other: &Transform) -> Commutation {
        let (a, b) = (self.simplify(), other.simplify());
        symbolic(&a, &b).unwrap_or_else(|| numeric(&a, &b))
    }
}

fn is_full_turn(deg: f64) -> bool {
    deg % 360.0 == 0.0
}

fn is_half_turn(deg: f64) -> bool {
    (deg % 360.0).abs() == 180.0
}

/// The index of the coordinate axis `u` lies on, if any.
fn coordinate_axis(u: DVec3) -> Option<usize> {
    let zeros = u.to_array().iter().filter(|&&c| c == 0.0).count();
    (zeros == 2).then(|| u.to_array().iter().position(|&c| c != 0.0).unwrap_or(0))
}

fn symbolic(a: &Transform, b: &Transform) -> Option<Commutation> {
    use Transform::*;
    let c = Commutation::symbolic;
    Some(match (a, b) {
        (Identity, _) | (_, Identity) => c(true, "the identity commutes with everything"),
        (Tr(_), Tr(_)) => c(
            true,
            "translations add: Tr(a)·Tr(b) = Tr(a+b) = Tr(b)·Tr(a)",
        ),
        (Scale(_), Scale(_)) => c(
            true,
            "scales multiply per axis: Scale(a,b,c)·Scale(d,e,f) = Scale(ad,be,cf) both ways",
        ),
        (Tr(t), Scale(s)) | (Scale(s), Tr(t)) => {
            // Exact: a product t·(s−1) could underflow to 0 for t ≠ 0, s ≠ 1.
            let fixed = (0..3).all(|i| t[i] == 0.0 || s[i] == 1.0);
            if fixed {
                c(
                    true,
                    "Tr·Scale = Scale·Tr(x/a,y/b,z/c), and here every translated axis has factor 1",
                )
            } else {
                c(
                    false,
                    "Tr(x,y,z)·Scale(a,b,c) = Scale(a,b,c)·Tr(x/a,y/b,z/c) ≠ Scale(a,b,c)·Tr(x,y,z) unless x(a−1) = y(b−1) = z(c−1) = 0",
                )
            }
        }
        (Tr(t), Rot { deg, axis }) | (Rot { deg, axis }, Tr(t)) => {
            if is_full_turn(*deg) {
                c(true, "a rotation by a multiple of 360° is the identity")
            } else if *t == DVec3::ZERO || same_line(*t, *axis).is_some() {
                c(
                    true,
                    "the translation is along the rotation axis, which the rotation leaves fixed",
                )
            } else {
                c(
                    false,
                    "Rot·Tr(t) = Tr(Rot·t)·Rot, and Rot·t ≠ t unless t lies on the axis",
                )
            }
        }
        (Rot { deg: a, axis: u }, Rot { deg: b, axis: v }) => {
            if same_line(*u, *v).is_some() {
                c(
                    true,
                    "rotations about the same axis add their angles: Rot(α)·Rot(β) = Rot(α+β) = Rot(β)·Rot(α)",
                )
            } else if is_full_turn(*a) || is_full_turn(*b) {
                c(true, "a rotation by a multiple of 360° is the identity")
            } else if is_half_turn(*a) && is_half_turn(*b) && exact_dot_is_zero(*u, *v) {
                c(
                    true,
                    "half turns about perpendicular axes commute (both products are the half turn about the third axis)",
                )
            } else {
                c(
                    false,
                    "rotations about different axes do not commute (unless one is a full turn, or both are half turns about perpendicular axes)",
                )
            }
        }
        (Scale(s), Rot { deg, axis }) | (Rot { deg, axis }, Scale(s)) => {
            if s.x == s.y && s.y == s.z {
                c(
                    true,
                    "a uniform scale commutes with every linear map: Scale(a,a,a)·Rot = Rot·Scale(a,a,a)",
                )
            } else if is_full_turn(*deg) {
                c(true, "a rotation by a multiple of 360° is the identity")
            } else if let Some(k) = coordinate_axis(*axis) {
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                if s[i] == s[j] {
                    c(
                        true,
                        "the two factors in the plane of rotation are equal, so the scale is uniform there",
                    )
                } else if is_half_turn(*deg) {
                    c(
                        true,
                        "a half turn about a coordinate axis is diagonal (±1), and diagonal matrices commute",
                    )
                } else {
                    c(
                        false,
                        "Scale(a,b,c)·Rot ≠ Rot·Scale(a,b,c): the factors in the plane of rotation differ, so the rotated basis is scaled unevenly",
                    )
                }
            } else {
                return None;
            }
        }
        _ => return None,
    })
}

fn numeric(a: &Transform, b: &Transform) -> Commutation {
    let ((ma, sa), (mb, sb)) = (a.to_dmat4_with_magnitude(), b.to_dmat4_with_magnitude());
    let (ab, ba) = (ma * mb, mb * ma);
    // Per entry, |fl(AB) − AB| ≤ γ(k)·(|A|·|B|), where |A| is A's rounding magnitude (its
    // factors' magnitudes multiplied, rotations counting O(1) per entry: see
    // `to_dmat4_with_magnitude`), and k counts 4 roundings per product and
    // ROUNDINGS_PER_FACTOR per factor evaluated. Both products together: the sum of the two.
    let factors = (a.factors().len() + b.factors().len()) as u32;
    let k = 4 * (factors + 2) + ROUNDINGS_PER_FACTOR * factors;
    let magnitude = sa * sb + sb * sa;
    let bound = gamma_f64(k);
    let mut worst = 0.0f64;
    let mut within = true;
    for (d, m) in (ab - ba)
        .to_cols_array()
        .iter()
        .zip(magnitude.to_cols_array())
    {
        worst = worst.max(d.abs());
        within &= d.abs() <= bound * m;
    }
    let reason = format!(
        "numerically: max |AB − BA| = {worst:e}, {} the rounding bound γ({k})·(|A||B| + |B||A|)",
        if within { "within" } else { "beyond" }
    );
    Commutation {
        commutes: within,
        method: Method::Numeric,
        reason,
    }
}

/// Whether `a·b` is exactly zero, decided without rounding: each product is split into its
/// rounded value and its exact error (`fma`), and the six terms are summed into a
/// non-overlapping expansion (Shewchuk's grow-expansion), which is zero iff the exact sum is.
fn exact_dot_is_zero(a: DVec3, b: DVec3) -> bool {
    let mut expansion: Vec<f64> = Vec::with_capacity(12);
    for i in 0..3 {
        let p = a[i] * b[i];
        let e = a[i].mul_add(b[i], -p);
        for term in [p, e] {
            // Grow the expansion by one term, keeping every component exact (TwoSum).
            let mut q = term;
            for c in expansion.iter_mut() {
                let sum = q + *c;
                let bv = sum - q;
                let err = (q - (sum - bv)) + (*c - bv);
                *c = err;
                q = sum;
            }
            expansion.push(q);
        }
    }
    expansion.iter().all(|&c| c == 0.0)
}

/// `AB − BA` (the commutator), evaluated in f64.
pub fn commutator(a: &Transform, b: &Transform) -> DMat4 {
    let (ma, mb) = (a.to_dmat4(), b.to_dmat4());
    ma * mb - mb * ma
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(a: &str, b: &str, commutes: bool, method: Method) {
        let (ta, tb): (Transform, Transform) = (a.parse().unwrap(), b.parse().unwrap());
        let c = ta.commutes_with(&tb);
        assert_eq!(
            (c.commutes, c.method),
            (commutes, method),
            "{a} vs {b}: {}",
            c.reason
        );
        // The decision agrees with the evaluated products whatever the method.
        let diff = commutator(&ta, &tb)
            .abs()
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, &x| m.max(x));
        // The cases below have entries ≤ 7: commuting pairs give commutators that are exact or
        // a few ulps of 7 (≤ 1e-14); non-commuting ones give ≥ 1e-2. 1e-12 separates the two
        // by two orders of magnitude on each side.
        assert_eq!(diff <= 1e-12, commutes, "{a} vs {b}: |AB−BA| = {diff}");
    }

    #[test]
    fn commutes_with_answers_the_course_questions() {
        use Method::*;
        check("Tr(1,2,3)", "Tr(4,5,6)", true, Symbolic);
        check("Scale(1,2,3)", "Scale(4,5,6)", true, Symbolic);
        check("Rot(30,0,0,1)", "Rot(70,0,0,1)", true, Symbolic);
        check("Tr(1,2,3)", "Scale(2,3,4)", false, Symbolic);
        check("Tr(1,2,3)", "Rot(30,0,0,1)", false, Symbolic);
        check("Rot(30,0,0,1)", "Rot(40,0,1,0)", false, Symbolic);
        check("Scale(2,2,2)", "Rot(40,0,0,1)", true, Symbolic);
        check("Scale(2,3,4)", "Rot(40,0,0,1)", false, Symbolic);
    }

    #[test]
    fn commutes_with_finds_the_degenerate_cases() {
        use Method::*;
        check("Tr(0,2,0)", "Scale(5,1,7)", true, Symbolic);
        check("Tr(0,0,3)", "Rot(30,0,0,1)", true, Symbolic);
        check("Rot(180,0,0,1)", "Rot(180,1,0,0)", true, Symbolic);
        check("Rot(360,0,0,1)", "Rot(40,1,0,0)", true, Symbolic);
        check("Scale(2,2,5)", "Rot(40,0,0,1)", true, Symbolic);
        check("Scale(2,3,5)", "Rot(180,0,0,1)", true, Symbolic);
        check("Scale(2,3,5)", "Rot(40,1,1,0)", false, Numeric);
        check("Scale(2,2,2)·Tr(1,0,0)", "Rot(90,0,0,1)", false, Numeric);
        check("Reflect(0,0,1)", "Scale(2,3,4)", true, Numeric);
    }

    #[test]
    fn commutes_with_counts_the_rounding_inside_each_factor() {
        // The same rotation written twice, once about a centre on its axis: T·R·T cancels
        // translations of 100 inside the evaluation, which the bound must allow for.
        let r: Transform = "Rot(30,1,1,1)".parse().unwrap();
        for p in [1.0, 100.0, 1e4, 1e8] {
            let about = Transform::rot_about(DVec3::splat(p), 30.0, DVec3::ONE).unwrap();
            let c = r.commutes_with(&about);
            assert!(c.commutes, "p = {p}: {}", c.reason);
        }
    }

    #[test]
    fn commutes_with_is_exact_for_tiny_and_rounded_parameters() {
        // t·(s−1) underflows to 0, yet Tr(5e-324,0,0) moves x and Scale(1.25,…) scales it.
        let c = Transform::tr(5e-324, 0.0, 0.0).commutes_with(&Transform::scale(1.25, 1.0, 1.0));
        assert!(!c.commutes, "{}", c.reason);
        // The rounded dot product of these axes is 0, the exact one is −5.6e-17: not
        // perpendicular, so the half turns do not commute.
        let a = Transform::rot(180.0, 3.0, 1.0, 0.0).unwrap();
        let b = Transform::rot(180.0, 0.3333333333333333, -1.0, 0.0).unwrap();
        assert!(!a.commutes_with(&b).commutes);
        assert!(exact_dot_is_zero(
            DVec3::new(3.0, 1.0, 0.0),
            DVec3::new(1.0, -3.0, 0.0)
        ));
    }
}
