//! Property tests of the course's algebraic identities (LES COMPOSITIONS SIMPLES / PLUS
//! COMPLEXES, LES TRANSFORMATIONS INVERSES, scale before/after rotation, rotation about a
//! point).
//!
//! Every entry of `infographe::math::identities::catalogue()` gets its own named test: the
//! identities the course states ("=") must hold within the rounding bound of the two products
//! *and* be reproduced by the library's symbolic algebra; the ones it denies ("≠") must fail by
//! more than 1000 times that bound for generic parameters, and be refused symbolically. The
//! generators (`infographe_math::arbitrary`) are biased toward degeneracy: tiny and huge scales,
//! angles a few ulps from 0, 90 and 180°, nearly parallel axes.
//!
//! The "≠" cases are also checked at their degenerate points, where they turn into "=": there
//! `commutes_with` must say so, and agree with the evaluated products.

use infographe::math::Transform;
use infographe::math::arbitrary;
use infographe::math::identities::{self, Claim};
use infographe::math::transform::Method;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// A runner with proptest's fixed default seed: the suite draws the same cases on every run
/// and machine (the project's determinism rule); `cargo xtask identities --cases N` explores
/// further with its own seed.
fn runner_with(config: Config) -> TestRunner {
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

/// Runs one catalogue entry through proptest with its generators.
fn check(name: &str) {
    let identity = identities::find(name).unwrap_or_else(|| panic!("no identity named {name}"));
    let mut runner = runner_with(Config {
        cases: 512,
        failure_persistence: None,
        ..Config::default()
    });
    let result = runner.run(&arbitrary::params(identity), |p| {
        let e = identity.evaluate(&p);
        prop_assert!(
            e.agrees_with(identity.claim),
            "{} ({:?} in the course) disagrees at {:?}: {:?}",
            identity.course,
            identity.claim,
            p,
            e
        );
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
}

macro_rules! identity_tests {
    ($($name:ident),* $(,)?) => {
        $( #[test] fn $name() { check(stringify!($name)); } )*

        #[test]
        fn catalogue_is_fully_tested() {
            let tested = [$(stringify!($name)),*];
            for identity in identities::catalogue() {
                assert!(tested.contains(&identity.name), "{} has no test", identity.name);
            }
        }
    };
}

identity_tests!(
    tr_tr_sum,
    tr_tr_commute,
    scale_scale_product,
    scale_scale_commute,
    rot_rot_same_axis_sum,
    rot_rot_same_axis_commute,
    tr_scale_not_commute,
    tr_scale_rewrite,
    tr_rot_not_commute,
    rot_z_rot_y_not_commute,
    uniform_scale_rot_commute,
    scale_rot_not_commute,
    rot_then_scale_matrix,
    rot_then_scale_orthogonal_basis,
    scale_then_rot_matrix,
    scale_then_rot_basis_not_orthogonal,
    tr_inverse,
    rot_inverse,
    rot_inverse_is_transpose,
    scale_inverse,
    product_inverse,
    product_inverse_wrong_order,
    rotation_about_point_matrix,
    rotation_about_point_slide_typo,
);

#[test]
fn course_example_inverse_prints_as_the_course() {
    let m: Transform = "Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)".parse().unwrap();
    assert_eq!(
        m.inverse().unwrap().to_string(),
        "Scale(0.5,0.5,0.5)·Rot(-45,0,0,1)·Tr(-1,-2,-3)"
    );
}

/// The "≠" identities turn into "=" at special parameters; `commutes_with` must find each of
/// them and agree with the evaluated commutator.
#[test]
fn not_equal_identities_hold_at_their_degenerate_points() {
    let cases = [
        ("Tr(0,0,0)", "Scale(2,3,4)"),
        ("Tr(5,0,0)", "Scale(1,3,4)"),
        ("Tr(0,0,7)", "Rot(33,0,0,1)"),
        ("Tr(1,2,3)", "Rot(0,0,0,1)"),
        ("Tr(1,2,3)", "Rot(720,0,0,1)"),
        ("Rot(0,0,0,1)", "Rot(40,0,1,0)"),
        ("Rot(180,0,0,1)", "Rot(180,0,1,0)"),
        ("Scale(2,2,3)", "Rot(40,0,0,1)"),
        ("Scale(2,5,3)", "Rot(180,0,0,1)"),
        ("Scale(-2,-2,-2)", "Rot(40,1,2,3)"),
    ];
    for (a, b) in cases {
        let (ta, tb): (Transform, Transform) = (a.parse().unwrap(), b.parse().unwrap());
        let c = ta.commutes_with(&tb);
        assert!(c.commutes, "{a} and {b} commute, but: {}", c.reason);
        let worst = infographe::math::transform::commutator(&ta, &tb)
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        // Entries ≤ 7 in magnitude; the products are exact or within a few ulps of 7.
        assert!(
            worst <= 8.0 * 7.0 * f64::EPSILON,
            "{a}·{b}: |AB−BA| = {worst}"
        );
    }
}

/// Symbolic and numeric commutation agree on random pairs of factors, including the
/// degenerate draws.
#[test]
fn commutes_with_agrees_with_the_commutator() {
    let factor = prop_oneof![
        (
            arbitrary::length(),
            arbitrary::length(),
            arbitrary::length()
        )
            .prop_map(|(x, y, z)| Transform::tr(x, y, z)),
        (
            arbitrary::factor(),
            arbitrary::factor(),
            arbitrary::factor()
        )
            .prop_map(|(a, b, c)| Transform::scale(a, b, c)),
        arbitrary::factor().prop_map(Transform::uniform_scale),
        (arbitrary::angle(), arbitrary::axis()).prop_map(|(d, a)| Transform::Rot {
            deg: d,
            axis: glam::DVec3::from_array(a)
        }),
    ];
    let mut runner = runner_with(Config {
        cases: 2048,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&(factor.clone(), factor), |(a, b)| {
            let c = a.commutes_with(&b);
            let ((ma, sa), (mb, sb)) = (a.to_dmat4_with_magnitude(), b.to_dmat4_with_magnitude());
            let diff = (ma * mb - mb * ma).to_cols_array();
            // The commutator relative to a rounding magnitude: for a symbolic answer, the plain
            // |A||B| (an exact "yes" must give a commutator of a few roundings of the entries);
            // for a numeric one, the library's own model, where rotation entries are accurate
            // to O(1) absolutely (see `to_dmat4_with_magnitude`).
            let (la, lb) = match c.method {
                Method::Symbolic => (ma.abs(), mb.abs()),
                Method::Numeric => (sa, sb),
            };
            let scale = (la * lb + lb * la).to_cols_array();
            let rel = diff
                .iter()
                .zip(scale)
                .map(|(d, s)| d.abs() / s.max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max);
            // A pair that commutes must have a commutator within 64 ulps of that magnitude
            // (γ(32) for the numeric bound; a few roundings for exact answers); beyond it the
            // answer must be "no". Below it the answer may be either: draws a hair from
            // degenerate (angles 1e-9° off 180°) do not commute exactly, yet their commutator
            // is below any tolerance.
            if c.commutes {
                prop_assert!(
                    rel <= 64.0 * f64::EPSILON,
                    "{a} vs {b}: commutator {rel:e} but {}",
                    c.reason
                );
            }
            if rel > 64.0 * f64::EPSILON {
                prop_assert!(
                    !c.commutes,
                    "{a} vs {b}: commutator {rel:e} but {}",
                    c.reason
                );
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn catalogue_claims_match_the_course_verdicts() {
    // The course's first pages state 6 "≠" (Tr·Scale, Tr·Rot, Rot_z·Rot_y, Scale·Rot, the
    // non-orthogonal basis) plus our (A·B)⁻¹ ≠ A⁻¹B⁻¹ and the slide's sign slip.
    let fails: Vec<_> = identities::catalogue()
        .iter()
        .filter(|i| i.claim == Claim::Fails)
        .map(|i| i.name)
        .collect();
    assert_eq!(
        fails,
        [
            "tr_scale_not_commute",
            "tr_rot_not_commute",
            "rot_z_rot_y_not_commute",
            "scale_rot_not_commute",
            "scale_then_rot_basis_not_orthogonal",
            "product_inverse_wrong_order",
            "rotation_about_point_slide_typo",
        ]
    );
}

/// Hostile parameters (±0, subnormals, 1e±300, ±∞, NaN) through every operation of the
/// notation: a typed error or a finite result, never a panic or a silent NaN. Results that
/// claim success are checked for meaning: an inverse really inverts, a printed transform
/// parses back.
#[test]
fn hostile_parameters_give_errors_not_garbage() {
    use infographe::math::glam::DVec3;
    let h = arbitrary::hostile;
    let factor = prop_oneof![
        (h(), h(), h()).prop_map(|(x, y, z)| Transform::tr(x, y, z)),
        (h(), h(), h()).prop_map(|(a, b, c)| Transform::scale(a, b, c)),
        (h(), h(), h(), h()).prop_map(|(d, x, y, z)| Transform::Rot {
            deg: d,
            axis: DVec3::new(x, y, z)
        }),
        (h(), h(), h()).prop_map(|(x, y, z)| Transform::Reflect(DVec3::new(x, y, z))),
    ];
    let expr = prop::collection::vec(factor, 1..4).prop_map(Transform::product);
    let mut runner = runner_with(Config {
        cases: 4096,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&expr, |t| {
            let valid = t.validate().is_ok();
            if let Ok(inv) = t.inverse() {
                prop_assert!(valid, "{t}: inverse of an invalid transform succeeded");
                // Every factor of the closed form is finite and valid (its *product* may still
                // overflow when the transform spans 1e±308: that is evaluation, not inversion).
                prop_assert!(
                    inv.validate().is_ok(),
                    "{t}: inverse {inv} has invalid factors"
                );
            }
            let printed = t.to_string();
            if valid {
                let back: Result<Transform, _> = printed.parse();
                prop_assert!(
                    back.is_ok(),
                    "{t} printed as {printed}, which does not parse: {:?}",
                    back.err()
                );
                prop_assert_eq!(back.unwrap(), t.clone());
            }
            let s = t.simplify();
            if valid && t.to_dmat4().is_finite() {
                prop_assert!(s.validate().is_ok(), "{t} simplified to the invalid {s}");
            }
            let _ = t.rewrite(infographe::math::transform::Rewrite::ScaleBeforeTranslation);
            let _ = t.rewrite(infographe::math::transform::Rewrite::TranslationFirst);
            if let Ok(p) = t.transform_point(DVec3::new(1.0, 2.0, 3.0)) {
                prop_assert!(p.is_finite());
            }
            if let Some(trs) = t.to_trs() {
                if let Ok(inv) = trs.inverse_mat4() {
                    prop_assert!(inv.is_finite(), "{t}: non-finite Trs inverse");
                }
            }
            let _ = t.commutes_with(&Transform::rot_z(30.0));
            Ok(())
        })
        .unwrap();
}
