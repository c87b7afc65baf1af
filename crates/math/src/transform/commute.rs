//! "A·B ? B·A": deciding the course's commutation questions.
//!
//! For pairs of elementary factors the answer is derived symbolically, with the exact
//! condition under which the pair commutes (e.g. `Tr(t)` and `Scale(s)` commute iff
//! `tᵢ·(sᵢ − 1) = 0` for every axis, since `Tr·Scale = Scale·Tr(x/a,…)`). Anything else is
//! decided numerically: `‖AB − BA‖` against the rounding bound of the two products.

use super::Transform;
use super::simplify::same_line;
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
            let fixed = (0..3).all(|i| t[i] * (s[i] - 1.0) == 0.0);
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
            } else if is_half_turn(*a) && is_half_turn(*b) && u.dot(*v) == 0.0 {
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
    let (ma, mb) = (a.to_dmat4(), b.to_dmat4());
    let ab = ma * mb;
    let ba = mb * ma;
    // Each entry of a 4×4 product has at most 4 roundings (γ(4) bound) relative to |A|·|B|;
    // the two products and the evaluation of the factors (≤ a few roundings each) add up to
    // γ(16) per entry of |A|·|B| + |B|·|A|.
    let (aa, ab_abs) = (ma.abs(), mb.abs());
    let magnitude = aa * ab_abs + ab_abs * aa;
    let bound = gamma_f64(16);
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
        "numerically: max |AB − BA| = {worst:e}, {} the rounding bound γ(16)·(|A||B| + |B||A|)",
        if within { "within" } else { "beyond" }
    );
    Commutation {
        commutes: within,
        method: Method::Numeric,
        reason,
    }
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
}
