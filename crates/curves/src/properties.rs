//! Property tests across the interpolants, with inputs biased toward degeneracy: abscissae a
//! few ulps apart, huge and tiny spacings side by side, flat and steep data.

use crate::ParamCurve;
use crate::bezier::Bezier;
use crate::flatten::{distance_to_segment, flatten_bezier};
use crate::hermite::CubicHermite;
use crate::interp::{Interpolant, Linear, Nearest};
use crate::poly::Barycentric;
use crate::spline::CubicSpline;
use glam::DVec2;
use proptest::prelude::*;

/// A gap between consecutive abscissae.
#[derive(Debug, Clone, Copy)]
enum Gap {
    /// That many representable steps (1–3 ulps).
    Ulps(u32),
    /// An absolute gap.
    Abs(f64),
}

/// One representable step up from `v`.
fn step_up(v: f64) -> f64 {
    if v == 0.0 {
        f64::from_bits(1)
    } else if v > 0.0 {
        f64::from_bits(v.to_bits() + 1)
    } else {
        f64::from_bits(v.to_bits() - 1)
    }
}

/// Strictly increasing abscissae built from gaps that are sometimes a few ulps, sometimes
/// 1e-9, sometimes O(1) or O(1e3).
fn abscissae(max: usize) -> impl Strategy<Value = Vec<f64>> {
    let gap = prop_oneof![
        (1u32..4).prop_map(Gap::Ulps),
        Just(Gap::Abs(1e-9)),
        (0.01f64..2.0).prop_map(Gap::Abs),
        Just(Gap::Abs(1e3)),
    ];
    // Start at 0 a quarter of the time, so that ulp gaps are subnormal (5e-324): the
    // smallest spacings f64 has, where a rise of 1 overflows every slope.
    let start = prop_oneof![
        1 => Just(0.0),
        3 => any::<i16>().prop_map(|s| f64::from(s) * 0.01),
    ];
    // Two points a third of the time: the line case has its own code path in every method.
    let gaps = prop_oneof![
        1 => prop::collection::vec(gap.clone(), 1..2),
        2 => prop::collection::vec(gap, 1..max),
    ];
    (start, gaps).prop_map(|(start, gaps)| {
        let mut xs = vec![start];
        for g in gaps {
            let last = *xs.last().unwrap();
            xs.push(match g {
                Gap::Ulps(k) => (0..k).fold(last, |v, _| step_up(v)),
                Gap::Abs(h) => last + h,
            });
        }
        xs
    })
}

fn data(max: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    abscissae(max).prop_flat_map(|xs| {
        let n = xs.len();
        (
            Just(xs),
            prop::collection::vec(prop_oneof![Just(0.0), Just(1.0), -1e3f64..1e3], n),
        )
    })
}

proptest! {
    // Fixed seed: the same cases on every run and every machine (the saved regressions in
    // proptest-regressions/ are replayed first).
    #![proptest_config(ProptestConfig {
        cases: 128,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x1f7_3355),
        ..ProptestConfig::default()
    })]

    #[test]
    fn interpolants_reproduce_nodes_exactly((xs, ys) in data(12)) {
        prop_assume!(xs.len() >= 2 && xs.windows(2).all(|w| w[0] < w[1]));
        let check = |name: &str, f: &dyn Interpolant<f64>| {
            for (x, y) in xs.iter().zip(&ys) {
                prop_assert_eq!(f.eval(*x), *y, "{} at {}", name, x);
            }
            Ok(())
        };
        check("nearest", &Nearest::new(&xs, &ys).unwrap())?;
        check("linear", &Linear::new(&xs, &ys).unwrap())?;
        // Splines and Hermite interpolants: exact at nodes because the basis is exactly a unit
        // vector there, however wild the slopes (possibly huge for ulp gaps, but finite).
        // Slopes that overflow (a rise over a subnormal gap) are refused with a typed error.
        match CubicHermite::pchip(&xs, &ys) {
            Ok(h) => check("pchip", &h)?,
            Err(e) => prop_assert_eq!(e, crate::CurveError::Overflow("slopes")),
        }
        match CubicSpline::natural(&xs, &ys) {
            Ok(s) => check("natural", &s)?,
            Err(e) => prop_assert_eq!(e, crate::CurveError::Overflow("slopes")),
        }
        // Barycentric returns the datum at a node by construction, when the policy accepts.
        if let Ok(b) = Barycentric::new(&xs, &ys) {
            check("barycentric", &b)?;
        }
    }

    #[test]
    fn pchip_is_monotone_on_monotone_data(
        xs in abscissae(10),
        steps in prop::collection::vec(prop_oneof![Just(0.0), 0.0f64..10.0], 10),
    ) {
        prop_assume!(xs.len() >= 2);
        let mut ys = vec![0.0];
        for s in steps.iter().take(xs.len() - 1) {
            let last = *ys.last().unwrap();
            ys.push(last + s);
        }
        let Ok(h) = CubicHermite::pchip(&xs, &ys) else {
            // Overflowed slopes are refused (see interpolants_reproduce_nodes_exactly).
            return Ok(());
        };
        // Sample every piece at 16 points: no value may drop by more than rounding (a few
        // ulp of the largest value, ≤ 100: 1e-12).
        for w in xs.windows(2) {
            let mut prev = h.eval(w[0]);
            for k in 1..=16 {
                let v = h.eval(w[0] + (w[1] - w[0]) * k as f64 / 16.0);
                prop_assert!(v >= prev - 1e-12, "drop {} at piece {:?}", prev - v, w);
                prev = v;
            }
        }
    }

    #[test]
    fn bezier_flattening_is_within_tolerance(
        pts in prop::collection::vec((-100.0f64..100.0, -100.0f64..100.0), 2..7),
        tol_exp in 0i32..5,
    ) {
        let pts: Vec<DVec2> = pts.into_iter().map(|(x, y)| DVec2::new(x, y)).collect();
        let b = Bezier::new(&pts).unwrap();
        let tol = 0.1f64.powi(tol_exp);
        let poly = flatten_bezier(&b, tol).unwrap();
        // Every curve sample lies within tol of the polyline (rounding of coordinates ≤ 100
        // adds ~1e-13).
        for k in 0..=400 {
            let p = b.eval(k as f64 / 400.0);
            let d = poly.windows(2).map(|w| distance_to_segment(p, w[0], w[1])).fold(f64::INFINITY, f64::min);
            prop_assert!(d <= tol + 1e-12, "{} > {}", d, tol);
        }
    }

    #[test]
    fn vector_splines_are_componentwise(
        (xs, ys) in data(8),
        zs in prop::collection::vec(-10.0f64..10.0, 8),
    ) {
        prop_assume!(xs.len() >= 2);
        let pts: Vec<DVec2> = ys.iter().zip(&zs).map(|(y, z)| DVec2::new(*y, *z)).collect();
        let zs = &zs[..xs.len()];
        let (Ok(s2), Ok(sy), Ok(sz)) = (
            CubicHermite::catmull_rom(&xs, &pts),
            CubicHermite::catmull_rom(&xs, &ys),
            CubicHermite::catmull_rom(&xs, zs),
        ) else {
            return Ok(());
        };
        for w in xs.windows(2) {
            let x = 0.5 * (w[0] + w[1]);
            let p = s2.eval(x);
            prop_assert_eq!(p, DVec2::new(sy.eval(x), sz.eval(x)));
        }
    }
}
