//! proptest strategies biased toward degeneracy (feature `proptest`).
//!
//! Uniform random floats almost never hit the values where geometry code breaks: zero, tiny
//! and huge magnitudes, exactly 1, angles a few ulps from 0 or 180°, nearly parallel axes.
//! These strategies draw those on purpose (as polycool's `arbitrary.rs` does), mixed with
//! ordinary values. They are shared by `tests/identities.rs` and `cargo xtask identities`, so
//! both exercise the same distribution.

use crate::identities::{Identity, Param};
use proptest::prelude::*;

/// `x` moved by a few ulps (up to ±4), to land right next to a special value.
fn nudge(x: f64, ulps: i64) -> f64 {
    if ulps == 0 || x == 0.0 {
        return x;
    }
    let bits = x.to_bits() as i64 + ulps;
    f64::from_bits(bits as u64)
}

fn log_uniform(min_exp: f64, max_exp: f64) -> impl Strategy<Value = f64> {
    (min_exp..max_exp, any::<bool>()).prop_map(|(e, neg)| {
        let m = 10f64.powf(e);
        if neg { -m } else { m }
    })
}

/// Any real: 0, tiny (1e-12…1e-6), huge (1e4…1e8), or moderate (±10).
pub fn length() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        2 => log_uniform(-12.0, -6.0),
        2 => log_uniform(4.0, 8.0),
        5 => -10.0..10.0f64,
    ]
}

/// A non-zero scale factor: 1 and its neighbours, tiny (1e-6…1e-2), huge (1e2…1e6), moderate.
pub fn factor() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => (-4i64..=4).prop_map(|u| nudge(1.0, u)),
        2 => log_uniform(-6.0, -2.0),
        2 => log_uniform(2.0, 6.0),
        5 => log_uniform(-1.0, 1.0),
    ]
}

/// An angle in degrees: multiples of 90° and values a few ulps (or 1e-9°) away from them,
/// plus uniform values in [-720, 720].
pub fn angle() -> impl Strategy<Value = f64> {
    let special = prop::sample::select(vec![0.0, 90.0, -90.0, 180.0, -180.0, 270.0, 360.0]);
    prop_oneof![
        2 => special.clone(),
        2 => (special.clone(), -4i64..=4).prop_map(|(a, u)| nudge(a, u)),
        1 => (special, -1.0..1.0f64).prop_map(|(a, d)| a + d * 1e-9),
        5 => -720.0..720.0f64,
    ]
}

/// A unit axis: a coordinate axis (either sign), one a hair away from a coordinate axis, or a
/// uniform direction.
pub fn axis() -> impl Strategy<Value = [f64; 3]> {
    let coordinate = (0usize..3, any::<bool>()).prop_map(|(k, neg)| {
        let mut a = [0.0; 3];
        a[k] = if neg { -1.0 } else { 1.0 };
        a
    });
    let nearly = (0usize..3, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(k, e1, e2)| {
        let mut a = [e1 * 1e-7, e2 * 1e-7, 0.0];
        a.rotate_right(k);
        a[k] = 1.0;
        normalise(a)
    });
    let uniform = (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("needs a direction", |(x, y, z)| {
            x * x + y * y + z * z > 1e-4
        })
        .prop_map(|(x, y, z)| normalise([x, y, z]));
    prop_oneof![3 => coordinate, 2 => nearly, 5 => uniform]
}

fn normalise(a: [f64; 3]) -> [f64; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// |x| ∈ [0.1, 10], either sign.
pub fn generic_length() -> impl Strategy<Value = f64> {
    (0.1..10.0f64, any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m })
}

/// Generic factors are drawn from disjoint bands so that two of them always differ by ≥ 0.1
/// and each stays ≥ 0.1 away from 1 (where a scale stops being "non-uniform").
fn generic_factor_band(band: usize) -> impl Strategy<Value = f64> {
    let (lo, hi): (f64, f64) = [(0.2, 0.9), (1.1, 2.0), (2.1, 5.0)][band % 3];
    (lo..hi, any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m })
}

/// An angle in ±(5°, 175°): far from the multiples of 180° where rotations degenerate.
pub fn generic_angle() -> impl Strategy<Value = f64> {
    (5.0..175.0f64, any::<bool>()).prop_map(|(a, neg): (f64, bool)| if neg { -a } else { a })
}

/// Hostile values for robustness tests: ±0, subnormals, the extremes of the normal range, ±∞,
/// NaN, and ordinary numbers. Operations fed these must return a typed error or a finite,
/// meaningful result — never panic, never a silent NaN.
pub fn hostile() -> impl Strategy<Value = f64> {
    let special = prop::sample::select(vec![
        0.0,
        -0.0,
        5e-324,
        -5e-324,
        2.2250738585072014e-308,
        1e-300,
        1e300,
        -1e300,
        f64::MAX,
        f64::MIN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        1.0,
        -1.0,
    ]);
    prop_oneof![3 => special, 1 => log_uniform(-320.0, 308.0), 1 => -10.0..10.0f64]
}

/// All parameters of an identity, flattened into its f64 slots.
pub fn params(identity: &Identity) -> BoxedStrategy<Vec<f64>> {
    let mut strategy: BoxedStrategy<Vec<f64>> = Just(Vec::new()).boxed();
    let mut generic_factors = 0;
    for &p in identity.params {
        let one: BoxedStrategy<Vec<f64>> = match p {
            Param::Length => length().prop_map(|x| vec![x]).boxed(),
            Param::Factor => factor().prop_map(|x| vec![x]).boxed(),
            Param::Angle => angle().prop_map(|x| vec![x]).boxed(),
            Param::Axis => axis().prop_map(|a| a.to_vec()).boxed(),
            Param::GenericLength => generic_length().prop_map(|x| vec![x]).boxed(),
            Param::GenericFactor => {
                generic_factors += 1;
                generic_factor_band(generic_factors - 1)
                    .prop_map(|x| vec![x])
                    .boxed()
            }
            Param::GenericAngle => generic_angle().prop_map(|x| vec![x]).boxed(),
        };
        strategy = (strategy, one)
            .prop_map(|(mut v, w)| {
                v.extend(w);
                v
            })
            .boxed();
    }
    strategy
}
