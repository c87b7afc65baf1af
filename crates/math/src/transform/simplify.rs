//! Simplification with the course's identities ("LES COMPOSITIONS SIMPLES / PLUS COMPLEXES").
//!
//! `simplify` applies, until nothing changes, only rewrites that are exact identities:
//! - `Tr(a)·Tr(b) = Tr(a+b)`, `Scale(a,b,c)·Scale(d,e,f) = Scale(ad,be,cf)`,
//!   `Rot(α,u)·Rot(β,u) = Rot(α+β,u)` (and `Rot(α,u)·Rot(β,-u) = Rot(α-β,u)`),
//!   `Reflect(n)·Reflect(n) = I`;
//! - identity factors disappear (`Tr(0,0,0)`, `Scale(1,1,1)`, `Rot(360k,u)`, `Shear(0,…)`);
//! - a uniform scale commutes with every linear factor (`Scale(a,a,a)·Rot = Rot·Scale(a,a,a)`),
//!   so within a run of linear factors the uniform scales are folded into one scale of that run.
//!
//! The identities that change the *shape* of an expression without shortening it are rewrites
//! the caller asks for by name ([`Rewrite`]), e.g. the course's
//! `Tr(x,y,z)·Scale(a,b,c) = Scale(a,b,c)·Tr(x/a,y/b,z/c)`.

use super::{Transform, TransformError, rotation_dmat3};
use glam::DVec3;

/// A shape-changing identity, applied on request by [`Transform::rewrite`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rewrite {
    /// `Tr(x,y,z)·Scale(a,b,c) → Scale(a,b,c)·Tr(x/a,y/b,z/c)` (the course's identity; needs
    /// non-zero factors).
    ScaleBeforeTranslation,
    /// `Scale(a,b,c)·Tr(x,y,z) → Tr(ax,by,cz)·Scale(a,b,c)` and `Rot·Tr(t) → Tr(Rot·t)·Rot`:
    /// moves translations to the left, towards the canonical affine form `Tr(t)·L`.
    TranslationFirst,
}

impl Transform {
    /// Applies the course's identities until the expression stops shrinking (see module docs).
    /// The result evaluates to the same matrix up to the rounding of the merged parameters.
    pub fn simplify(&self) -> Transform {
        let mut factors: Vec<Transform> = self.factors().into_iter().cloned().collect();
        loop {
            let before = factors.len();
            factors.retain(|f| !is_identity(f));
            merge_neighbours(&mut factors);
            fold_uniform_scales(&mut factors);
            if factors.len() == before {
                break;
            }
        }
        factors.retain(|f| !is_identity(f));
        Transform::product(factors)
    }

    /// Applies one shape-changing identity wherever it matches, left to right, until it no
    /// longer matches.
    ///
    /// # Errors
    /// [`TransformError::ZeroScale`] when `ScaleBeforeTranslation` meets a zero scale factor
    /// (`x/0` has no value: the identity does not hold there).
    pub fn rewrite(&self, rule: Rewrite) -> Result<Transform, TransformError> {
        let mut f: Vec<Transform> = self.factors().into_iter().cloned().collect();
        // Each swap moves a Scale (resp. Tr) one place left, so the loops end in ≤ n² steps.
        let mut changed = true;
        while changed {
            changed = false;
            for i in 0..f.len().saturating_sub(1) {
                let swapped = match (rule, &f[i], &f[i + 1]) {
                    (Rewrite::ScaleBeforeTranslation, Transform::Tr(t), Transform::Scale(s)) => {
                        for (axis, v) in ['x', 'y', 'z'].into_iter().zip(s.to_array()) {
                            if v == 0.0 {
                                return Err(TransformError::ZeroScale { axis });
                            }
                        }
                        let moved = *t / *s;
                        // x/a overflows when a is tiny and x huge: the identity has no
                        // representable right-hand side there.
                        if !moved.is_finite() {
                            return Err(TransformError::Overflow {
                                what: "x/a in Scale·Tr(x/a,y/b,z/c)",
                            });
                        }
                        Some((Transform::Scale(*s), Transform::Tr(moved)))
                    }
                    (Rewrite::TranslationFirst, Transform::Scale(s), Transform::Tr(t)) => {
                        let moved = *s * *t;
                        if !moved.is_finite() {
                            return Err(TransformError::Overflow {
                                what: "(ax,by,cz) in Tr(ax,by,cz)·Scale(a,b,c)",
                            });
                        }
                        Some((Transform::Tr(moved), Transform::Scale(*s)))
                    }
                    (
                        Rewrite::TranslationFirst,
                        r @ Transform::Rot { deg, axis },
                        Transform::Tr(t),
                    ) => Some((Transform::Tr(rotation_dmat3(*deg, *axis) * *t), r.clone())),
                    _ => None,
                };
                if let Some((a, b)) = swapped {
                    f[i] = a;
                    f[i + 1] = b;
                    changed = true;
                }
            }
        }
        Ok(Transform::product(f))
    }
}

/// True for factors that are exactly the identity.
fn is_identity(t: &Transform) -> bool {
    match t {
        Transform::Identity => true,
        Transform::Tr(v) => *v == DVec3::ZERO,
        Transform::Scale(s) => *s == DVec3::ONE,
        Transform::Rot { deg, .. } => deg % 360.0 == 0.0,
        Transform::Shear(s) => s.coefficients().iter().all(|&c| c == 0.0),
        Transform::Matrix(m) => *m == glam::DMat4::IDENTITY,
        Transform::Reflect(_) | Transform::Product(_) => false,
    }
}

/// Whether two axes lie exactly on the same line through the origin, and if so whether they
/// point the same way. The cross product is evaluated with Kahan's difference of products,
/// which is zero exactly when the true cross product is (relative error ≤ 2u otherwise), so the
/// answer is exact for the values as given: `(0,0,2)` and `(0,0,-1)` share a line, a hair-off
/// axis `(1e-9,0,1)` does not.
pub(crate) fn same_line(u: DVec3, v: DVec3) -> Option<bool> {
    // Rescaling by powers of two is exact and keeps the products away from overflow and
    // underflow, where a cross product of huge or tiny axes would round to ±∞ or 0.
    let (u, v) = (
        super::power_of_two_rescale(u),
        super::power_of_two_rescale(v),
    );
    (crate::geometry::cross_f64(u, v) == DVec3::ZERO).then(|| u.dot(v) > 0.0)
}

/// `α + β` for the merge `Rot(α)·Rot(β) = Rot(α+β)`. Angles up to a full turn are added as
/// written (so the course's `Rot(30)·Rot(15)` prints `Rot(45)`); larger ones are first reduced
/// modulo 360°, which is exact (fmod never rounds), so that `Rot(1e17)·Rot(30)` does not lose
/// the 30° to rounding.
fn add_angles(a: f64, b: f64) -> f64 {
    if a.abs() <= 360.0 && b.abs() <= 360.0 {
        a + b
    } else {
        a % 360.0 + b % 360.0
    }
}

/// Merges adjacent factors of the same kind; returns after one left-to-right pass.
fn merge_neighbours(f: &mut Vec<Transform>) {
    let mut out: Vec<Transform> = Vec::with_capacity(f.len());
    for t in f.drain(..) {
        let merged = match (out.last(), &t) {
            (Some(Transform::Tr(a)), Transform::Tr(b)) => Some(Transform::Tr(*a + *b)),
            (Some(Transform::Scale(a)), Transform::Scale(b)) => {
                let p = *a * *b;
                // A product that underflows to 0 would make an invertible pair singular.
                let underflow = (0..3).any(|i| p[i] == 0.0 && a[i] != 0.0 && b[i] != 0.0);
                (!underflow).then_some(Transform::Scale(p))
            }
            (Some(Transform::Rot { deg: a, axis: u }), Transform::Rot { deg: b, axis: v }) => {
                same_line(*u, *v).map(|same| Transform::Rot {
                    deg: if same {
                        add_angles(*a, *b)
                    } else {
                        add_angles(*a, -*b)
                    },
                    axis: *u,
                })
            }
            (Some(Transform::Reflect(n)), Transform::Reflect(m)) if same_line(*n, *m).is_some() => {
                Some(Transform::Identity)
            }
            _ => None,
        };
        // A merge whose parameter overflows (Tr(1e308)·Tr(1e308)) would turn a finite product
        // into an infinite one: keep such pairs as written.
        match merged.filter(|m| m.validate().is_ok()) {
            Some(m) => {
                out.pop();
                out.push(m);
            }
            None => out.push(t),
        }
    }
    *f = out;
}

fn is_linear(t: &Transform) -> bool {
    match t {
        Transform::Scale(_)
        | Transform::Rot { .. }
        | Transform::Shear(_)
        | Transform::Reflect(_) => true,
        Transform::Matrix(m) => {
            let c = m.col(3);
            c.x == 0.0 && c.y == 0.0 && c.z == 0.0 && m.row(3) == glam::DVec4::W
        }
        _ => false,
    }
}

fn uniform(t: &Transform) -> Option<f64> {
    match t {
        Transform::Scale(s) if s.x == s.y && s.y == s.z => Some(s.x),
        _ => None,
    }
}

/// Within each maximal run of linear factors holding two or more scales, at least one of them
/// uniform, multiplies every uniform scale into one scale of the run (the non-uniform one if
/// there is exactly one, the last one otherwise) — legal because `s·I` commutes with any
/// linear map.
fn fold_uniform_scales(f: &mut Vec<Transform>) {
    let mut start = 0;
    while start < f.len() {
        if !is_linear(&f[start]) {
            start += 1;
            continue;
        }
        let end = (start..f.len())
            .find(|&i| !is_linear(&f[i]))
            .unwrap_or(f.len());
        let scales: Vec<usize> = (start..end)
            .filter(|&i| matches!(f[i], Transform::Scale(_)))
            .collect();
        let uniforms: Vec<usize> = scales
            .iter()
            .copied()
            .filter(|&i| uniform(&f[i]).is_some())
            .collect();
        let non_uniform: Vec<usize> = scales
            .iter()
            .copied()
            .filter(|&i| uniform(&f[i]).is_none())
            .collect();
        if scales.len() >= 2 && !uniforms.is_empty() && non_uniform.len() <= 1 {
            let target = non_uniform
                .first()
                .copied()
                .unwrap_or(*uniforms.last().unwrap_or(&start));
            let factor: f64 = uniforms
                .iter()
                .filter(|&&i| i != target)
                .map(|&i| uniform(&f[i]).unwrap_or(1.0))
                .product();
            let original = match &f[target] {
                Transform::Scale(s) => *s,
                _ => DVec3::ONE,
            };
            let folded = original * factor;
            // As for merges: a fold that overflows or underflows to zero is not done.
            let underflow = (0..3).any(|i| folded[i] == 0.0 && original[i] != 0.0);
            if folded.is_finite() && factor.is_finite() && factor != 0.0 && !underflow {
                f[target] = Transform::Scale(folded);
                for &i in uniforms.iter().filter(|&&i| i != target) {
                    f[i] = Transform::Identity;
                }
            }
        }
        start = end;
    }
    f.retain(|t| *t != Transform::Identity);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(input: &str, simplified: &str) {
        let t: Transform = input.parse().unwrap();
        let s = t.simplify();
        assert_eq!(s.to_string(), simplified, "simplify {input}");
        // Each merged parameter is rounded once (one ulp of entries ≤ 10 here), the products
        // of the original expression round 4 times per entry per factor (≤ 3 factors): the
        // two evaluations differ by ≤ 12 + a few ulps of the largest entry; 64 leaves slack
        // for the Rodrigues entries of rotations.
        let tol = 64.0
            * f64::EPSILON
            * (1.0
                + t.to_dmat4()
                    .abs()
                    .to_cols_array()
                    .iter()
                    .fold(0.0f64, |a, &b| a.max(b)));
        assert!(
            t.to_dmat4().abs_diff_eq(s.to_dmat4(), tol),
            "{input} vs {simplified}"
        );
    }

    #[test]
    fn simplify_applies_the_simple_compositions() {
        check("Tr(1,2,3)·Tr(4,5,6)", "Tr(5,7,9)");
        check("Scale(1,2,3)·Scale(4,5,6)", "Scale(4,10,18)");
        check("Rot(30,0,0,1)·Rot(15,0,0,1)", "Rot(45,0,0,1)");
        check("Rot(30,0,0,2)·Rot(15,0,0,-1)", "Rot(15,0,0,2)");
        check("Rot(10,0,1,0)·Rot(20,0,0,1)", "Rot(10,0,1,0)·Rot(20,0,0,1)");
        check("Reflect(1,1,0)·Reflect(2,2,0)", "I");
        check("Rot(180,0,0,1)·Rot(180,0,0,1)", "I");
        check("Tr(1,0,0)·Tr(-1,0,0)·Scale(2,2,2)", "Scale(2,2,2)");
    }

    #[test]
    fn simplify_folds_uniform_scales_across_rotations() {
        check(
            "Scale(2,2,2)·Rot(30,0,0,1)·Scale(3,3,3)",
            "Rot(30,0,0,1)·Scale(6,6,6)",
        );
        check(
            "Scale(2,2,2)·Rot(30,0,0,1)·Scale(1,4,1)",
            "Rot(30,0,0,1)·Scale(2,8,2)",
        );
        // Two non-uniform scales around a rotation do not commute: nothing to fold.
        check(
            "Scale(1,2,1)·Rot(30,0,0,1)·Scale(1,4,1)",
            "Scale(1,2,1)·Rot(30,0,0,1)·Scale(1,4,1)",
        );
        // A translation ends the run: the scales do not cross it.
        check(
            "Scale(2,2,2)·Tr(1,0,0)·Scale(3,3,3)",
            "Scale(2,2,2)·Tr(1,0,0)·Scale(3,3,3)",
        );
    }

    #[test]
    fn simplify_reduces_huge_angles_before_adding() {
        // 1e17 ≡ 1e17 mod 360 exactly (fmod); adding 30 to 1e17 directly would round it away.
        let t = Transform::rot_z(1e17) * Transform::rot_z(30.0);
        let s = t.simplify();
        assert!(
            s.to_dmat4().abs_diff_eq(t.to_dmat4(), 8.0 * f64::EPSILON),
            "{s}"
        );
        let rewritten = (Transform::tr(1e300, 0.0, 0.0) * Transform::scale(1e-10, 1.0, 1.0))
            .rewrite(Rewrite::ScaleBeforeTranslation);
        assert!(matches!(rewritten, Err(TransformError::Overflow { .. })));
    }

    #[test]
    fn simplify_never_merges_into_overflow_or_underflow() {
        let big = Transform::tr(1.7e308, 0.0, 0.0) * Transform::tr(1e308, 0.0, 0.0);
        assert_eq!(big.simplify(), big);
        let tiny = Transform::uniform_scale(1e-200) * Transform::uniform_scale(1e-200);
        assert_eq!(tiny.simplify(), tiny);
        assert!(tiny.simplify().inverse().is_ok());
    }

    #[test]
    fn simplify_merges_huge_and_tiny_axes_exactly() {
        let big = Transform::rot(10.0, 1e200, 1e200, 0.0).unwrap();
        let small = Transform::rot(20.0, 1e-200, 1e-200, 0.0).unwrap();
        let s = (big.clone() * small).simplify();
        assert_eq!(
            s,
            Transform::Rot {
                deg: 30.0,
                axis: DVec3::new(1e200, 1e200, 0.0)
            }
        );
        // And the matrix is a rotation, not an overflowed normalisation.
        let m = glam::DMat3::from_mat4(big.to_dmat4());
        assert!((m.determinant() - 1.0).abs() < 4.0 * f64::EPSILON);
    }

    #[test]
    fn simplify_keeps_the_course_example_as_written() {
        check(
            "Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)",
            "Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)",
        );
    }

    #[test]
    fn rewrite_scale_before_translation_is_the_course_identity() {
        let t: Transform = "Tr(1,2,3)·Scale(2,4,8)".parse().unwrap();
        let r = t.rewrite(Rewrite::ScaleBeforeTranslation).unwrap();
        assert_eq!(r.to_string(), "Scale(2,4,8)·Tr(0.5,0.5,0.375)");
        assert_eq!(r.to_dmat4(), t.to_dmat4());
        let zero: Transform = "Tr(1,2,3)·Scale(2,0,8)".parse().unwrap();
        assert_eq!(
            zero.rewrite(Rewrite::ScaleBeforeTranslation),
            Err(TransformError::ZeroScale { axis: 'y' })
        );
    }

    #[test]
    fn rewrite_translation_first_gives_the_affine_form() {
        let t: Transform = "Rot(90,0,0,1)·Scale(2,2,2)·Tr(1,0,0)".parse().unwrap();
        let r = t.rewrite(Rewrite::TranslationFirst).unwrap();
        assert_eq!(r.to_string(), "Tr(0,2,0)·Rot(90,0,0,1)·Scale(2,2,2)");
        assert_eq!(r.to_dmat4(), t.to_dmat4());
    }
}
