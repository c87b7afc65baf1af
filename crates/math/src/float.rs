//! Robust floating-point toolkit: rounding-error bounds, ulp stepping, error-free products and
//! exact degree trigonometry.
//!
//! - [`gamma`] / [`gamma_f64`]: the bound `γₙ = n·u/(1 − n·u)` on the relative error of `n`
//!   successive roundings (pbrt-v4 `util/float.h`), with `u = 2⁻²⁴` (f32) or `2⁻⁵³` (f64).
//! - [`next_up`] / [`next_down`] (and `_f64` twins): the neighbouring float, with ±0, ±∞ and
//!   NaN handled explicitly (`next_up(-0.0)` is the smallest positive subnormal, `next_up(∞) = ∞`,
//!   `next_up(-∞) = -MAX`, NaN stays NaN).
//! - [`difference_of_products`] / [`sum_of_products`]: Kahan's `a·b ∓ c·d` with one fused
//!   multiply-add for the error term; relative error ≤ 2u whatever the signs (Jeannerod, Louvet
//!   & Muller 2013), where the naive form loses every digit under cancellation.
//! - [`ulps_between`] / [`ulp`]: distances measured in units in the last place.
//! - [`exponent_f64`] / [`ldexp_f64`] (and f32 twins): exact power-of-two rescaling, which the
//!   robust routines use to keep products of huge or tiny coordinates from overflowing or
//!   underflowing.
//! - [`sin_cos_deg`]: sine and cosine of an angle in degrees with *exact* argument reduction, so
//!   that multiples of 90° give exact 0/±1, 45° gives `sin == cos`, 30° gives exactly ½.
//!
//! The `f32` functions are the fast path; the `_f64` twins exist where accuracy needs them.
//! Nothing here panics, on any input.

/// Unit roundoff of `f32` (round to nearest): `u = 2⁻²⁴`, half of `f32::EPSILON`.
pub const UNIT_ROUNDOFF: f32 = f32::EPSILON * 0.5;

/// Unit roundoff of `f64` (round to nearest): `u = 2⁻⁵³`, half of `f64::EPSILON`.
pub const UNIT_ROUNDOFF_F64: f64 = f64::EPSILON * 0.5;

/// `γₙ = n·u/(1 − n·u)` with `u = 2⁻²⁴`: a bound on the relative error accumulated by `n`
/// successive f32 roundings, `∏(1 + δᵢ) ∈ [1 − γₙ, 1 + γₙ]` (Higham, *Accuracy and Stability of
/// Numerical Algorithms*, Lemma 3.1; pbrt-v4 `Gamma`).
///
/// Meaningful while `n·u < 1`; beyond that the bound is infinite, and this returns `+∞`
/// rather than a negative number.
pub fn gamma(n: u32) -> f32 {
    let nu = n as f32 * UNIT_ROUNDOFF;
    if nu >= 1.0 {
        f32::INFINITY
    } else {
        nu / (1.0 - nu)
    }
}

/// The f64 twin of [`gamma`]: `γₙ = n·u/(1 − n·u)` with `u = 2⁻⁵³`.
pub fn gamma_f64(n: u32) -> f64 {
    let nu = f64::from(n) * UNIT_ROUNDOFF_F64;
    if nu >= 1.0 {
        f64::INFINITY
    } else {
        nu / (1.0 - nu)
    }
}

/// The smallest f32 strictly greater than `x`.
///
/// `next_up(±0) = 2⁻¹⁴⁹` (the smallest positive subnormal), `next_up(+∞) = +∞`,
/// `next_up(−∞) = −f32::MAX`, `next_up(NaN) = NaN`.
pub fn next_up(x: f32) -> f32 {
    if x.is_nan() || x == f32::INFINITY {
        return x;
    }
    // Both zeros step to the smallest positive subnormal; the bit trick below would take -0.0
    // (sign bit set, magnitude 0) to a negative number.
    if x == 0.0 {
        return f32::from_bits(1);
    }
    let bits = x.to_bits();
    // Positive floats grow with their bit pattern, negative floats shrink with it.
    f32::from_bits(if x > 0.0 { bits + 1 } else { bits - 1 })
}

/// The largest f32 strictly less than `x`: `next_down(x) = −next_up(−x)`.
///
/// `next_down(±0) = −2⁻¹⁴⁹`, `next_down(−∞) = −∞`, `next_down(+∞) = f32::MAX`, NaN stays NaN.
pub fn next_down(x: f32) -> f32 {
    -next_up(-x)
}

/// The f64 twin of [`next_up`].
pub fn next_up_f64(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let bits = x.to_bits();
    f64::from_bits(if x > 0.0 { bits + 1 } else { bits - 1 })
}

/// The f64 twin of [`next_down`].
pub fn next_down_f64(x: f64) -> f64 {
    -next_up_f64(-x)
}

/// The f32 bit pattern mapped to an integer that is monotonic in the float's value, with both
/// zeros mapped to 0, so that a difference of keys counts the floats in between.
fn ordered_key(x: f32) -> i64 {
    let bits = x.to_bits();
    let magnitude = i64::from(bits & 0x7fff_ffff);
    if bits >> 31 == 1 {
        -magnitude
    } else {
        magnitude
    }
}

/// The f64 twin of [`ordered_key`].
fn ordered_key_f64(x: f64) -> i128 {
    let bits = x.to_bits();
    let magnitude = i128::from(bits & 0x7fff_ffff_ffff_ffff);
    if bits >> 63 == 1 {
        -magnitude
    } else {
        magnitude
    }
}

/// How many representable f32 values separate `a` and `b` (0 when `a == b`, including
/// `+0` vs `−0`; 1 for neighbours; `+∞` counts as the float after `f32::MAX`).
///
/// Returns `u32::MAX` when either argument is NaN, since no distance is meaningful there.
pub fn ulps_between(a: f32, b: f32) -> u32 {
    if a.is_nan() || b.is_nan() {
        return u32::MAX;
    }
    // The largest key difference is 2·0x7f80_0000 < 2³², so the conversion cannot fail.
    u32::try_from((ordered_key(a) - ordered_key(b)).unsigned_abs()).unwrap_or(u32::MAX)
}

/// The f64 twin of [`ulps_between`] (`u64::MAX` for NaN).
pub fn ulps_between_f64(a: f64, b: f64) -> u64 {
    if a.is_nan() || b.is_nan() {
        return u64::MAX;
    }
    u64::try_from((ordered_key_f64(a) - ordered_key_f64(b)).unsigned_abs()).unwrap_or(u64::MAX)
}

/// The unit in the last place of `x`: the gap from `|x|` to the next larger f32
/// (`ulp(1.0) = 2⁻²³`). Infinite for ±∞ and `f32::MAX`, NaN for NaN.
pub fn ulp(x: f32) -> f32 {
    let a = x.abs();
    if a.is_infinite() {
        return f32::INFINITY;
    }
    next_up(a) - a
}

/// The f64 twin of [`ulp`] (`ulp_f64(1.0) = 2⁻⁵²`).
pub fn ulp_f64(x: f64) -> f64 {
    let a = x.abs();
    if a.is_infinite() {
        return f64::INFINITY;
    }
    next_up_f64(a) - a
}

/// `a·b − c·d` with relative error ≤ 2u for all signs (Kahan's algorithm, pbrt-v4
/// `DifferenceOfProducts`).
///
/// `c·d` is rounded once; one fused multiply-add gives `a·b − round(c·d)` with a single
/// rounding, and a second recovers the rounding error of `c·d` exactly, which is added back.
/// The naive `a*b - c*d` has unbounded relative error when the two products nearly cancel,
/// which is exactly the case that matters in cross products and edge functions.
pub fn difference_of_products(a: f32, b: f32, c: f32, d: f32) -> f32 {
    let cd = c * d;
    let dop = a.mul_add(b, -cd);
    let err = (-c).mul_add(d, cd);
    dop + err
}

/// `a·b + c·d` with relative error ≤ 2u for all signs: [`difference_of_products`] with `d`
/// negated, written out so that no extra rounding is introduced.
pub fn sum_of_products(a: f32, b: f32, c: f32, d: f32) -> f32 {
    let cd = c * d;
    let sop = a.mul_add(b, cd);
    let err = c.mul_add(d, -cd);
    sop + err
}

/// The f64 twin of [`difference_of_products`].
pub fn difference_of_products_f64(a: f64, b: f64, c: f64, d: f64) -> f64 {
    let cd = c * d;
    let dop = a.mul_add(b, -cd);
    let err = (-c).mul_add(d, cd);
    dop + err
}

/// The f64 twin of [`sum_of_products`].
pub fn sum_of_products_f64(a: f64, b: f64, c: f64, d: f64) -> f64 {
    let cd = c * d;
    let sop = a.mul_add(b, cd);
    let err = c.mul_add(d, -cd);
    sop + err
}

/// `⌊log₂|x|⌋` of a finite non-zero f64, subnormals included (`exponent_f64(1.0) = 0`,
/// `exponent_f64(0.75) = −1`, `exponent_f64(f64::MIN_POSITIVE / 4.0) = −1024`); 0 for ±0, ±∞ and
/// NaN, which have no exponent to scale by.
///
/// With [`ldexp_f64`] it gives the exact power-of-two rescaling `x·2^(−exponent(x)) ∈ [1, 2)`
/// that the robust routines use to keep products away from overflow and underflow: scaling by a
/// power of two only changes the exponent field, so it rounds nothing while the result stays
/// normal.
pub fn exponent_f64(x: f64) -> i32 {
    if x == 0.0 || !x.is_finite() {
        return 0;
    }
    let bits = x.abs().to_bits();
    let biased = (bits >> 52) as i32;
    if biased == 0 {
        // Subnormal: the value is mantissa·2⁻¹⁰⁷⁴, led by the mantissa's highest set bit.
        let mantissa = bits & ((1u64 << 52) - 1);
        63 - mantissa.leading_zeros() as i32 - 1074
    } else {
        biased - 1023
    }
}

/// The f32 twin of [`exponent_f64`] (`exponent(f32::MIN_POSITIVE) = −126`, subnormals down to
/// `−149`).
pub fn exponent(x: f32) -> i32 {
    if x == 0.0 || !x.is_finite() {
        return 0;
    }
    let bits = x.abs().to_bits();
    let biased = (bits >> 23) as i32;
    if biased == 0 {
        let mantissa = bits & ((1u32 << 23) - 1);
        31 - mantissa.leading_zeros() as i32 - 149
    } else {
        biased - 127
    }
}

/// `x·2ᵏ`, exact whenever the result is a normal float or zero (only the exponent changes).
/// `k` may lie anywhere in `i32`: the scale is applied in steps of at most 2¹⁰⁰⁰, each of them
/// a representable power of two, so that for example `ldexp_f64(f64::MIN_POSITIVE / 4.0, 1100)`
/// is computed without the intermediate 2¹¹⁰⁰ overflowing. Overflow gives ±∞ and underflow ±0
/// (or a rounded subnormal), as for any product.
pub fn ldexp_f64(x: f64, k: i32) -> f64 {
    /// 2ᵏ for `k ∈ [−1022, 1023]`, built from its bits.
    fn pow2(k: i32) -> f64 {
        f64::from_bits(((k + 1023) as u64) << 52)
    }
    let (mut x, mut k) = (x, k.clamp(-2200, 2200));
    while k > 1000 {
        x *= pow2(1000);
        k -= 1000;
    }
    while k < -1000 {
        x *= pow2(-1000);
        k += 1000;
    }
    x * pow2(k)
}

/// The f32 twin of [`ldexp_f64`] (steps of at most 2¹⁰⁰).
pub fn ldexp(x: f32, k: i32) -> f32 {
    /// 2ᵏ for `k ∈ [−126, 127]`, built from its bits.
    fn pow2(k: i32) -> f32 {
        f32::from_bits(((k + 127) as u32) << 23)
    }
    let (mut x, mut k) = (x, k.clamp(-300, 300));
    while k > 100 {
        x *= pow2(100);
        k -= 100;
    }
    while k < -100 {
        x *= pow2(-100);
        k += 100;
    }
    x * pow2(k)
}

/// `(sin, cos)` of an angle in **degrees**, with exact argument reduction.
///
/// The reduction never rounds: `|deg| mod 360` is exact (fmod always is), and the distance to
/// the nearest multiple of 90° is exact by Sterbenz's lemma (the two operands are within a
/// factor of two of each other). Only the remaining angle `t ∈ [0°, 45°]` is converted to
/// radians. Consequences, all tested:
/// - multiples of 90° give exactly 0 and ±1 (`sin_cos_deg(90.0) == (1.0, 0.0)`), where
///   `(90f64).to_radians().cos()` is `6.1e-17`;
/// - 45° (and 135°, …) gives `sin == cos == 1/√2` exactly (the correctly rounded constant);
/// - 30° and 60° give exactly ½ where the sine or cosine is ½;
/// - `sin` is odd and `cos` even bit for bit, and huge angles (`1e300`) stay exact.
///
/// Zeros are returned as `+0.0` (never `−0.0`) so that printed matrices show no `-0`.
/// A non-finite angle gives `(NaN, NaN)`.
pub fn sin_cos_deg(deg: f64) -> (f64, f64) {
    if !deg.is_finite() {
        return (f64::NAN, f64::NAN);
    }
    // sin(-x) = -sin(x), cos(-x) = cos(x): reduce |deg| and restore the sign at the end, so the
    // symmetry holds exactly.
    let negative = deg < 0.0;
    let a = deg.abs() % 360.0;
    // Nearest multiple of 90°: a - 90·q ∈ [-45, 45], exact because a and 90·q are within a
    // factor of two of each other whenever q ≠ 0.
    let quadrant: u8 = if a < 45.0 {
        0
    } else if a < 135.0 {
        1
    } else if a < 225.0 {
        2
    } else if a < 315.0 {
        3
    } else {
        4
    };
    let t = a - 90.0 * f64::from(quadrant);
    // Fold t ∈ [-45, 45] to [0, 45] with the same exact symmetry.
    let t_negative = t < 0.0;
    let (s0, c0) = sin_cos_small_deg(t.abs());
    let s0 = if t_negative { -s0 } else { s0 };
    // Rotate by the quadrant: sin(t + 90q), cos(t + 90q).
    let (s, c) = match quadrant {
        1 => (c0, -s0),
        2 => (-s0, -c0),
        3 => (-c0, s0),
        _ => (s0, c0),
    };
    let s = if negative { -s } else { s };
    // Adding +0.0 turns -0.0 into +0.0 and leaves every other value unchanged.
    (s + 0.0, c + 0.0)
}

/// `(sin, cos)` of `t ∈ [0°, 45°]`, with the angles whose values are exact in the course
/// (0°, 30°, 45°) returned as correctly rounded constants.
fn sin_cos_small_deg(t: f64) -> (f64, f64) {
    // √3/2 correctly rounded to f64.
    const HALF_SQRT_3: f64 = 0.866_025_403_784_438_6;
    if t == 0.0 {
        (0.0, 1.0)
    } else if t == 30.0 {
        (0.5, HALF_SQRT_3)
    } else if t == 45.0 {
        (
            std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        )
    } else {
        t.to_radians().sin_cos()
    }
}

/// The f32 twin of [`sin_cos_deg`]: the f32 angle is widened exactly to f64, reduced and
/// evaluated there, and the results rounded once to f32, so the exact cases (multiples of 90°,
/// 45°, 30°) hold in f32 as well.
pub fn sin_cos_deg_f32(deg: f32) -> (f32, f32) {
    let (s, c) = sin_cos_deg(f64::from(deg));
    (s as f32, c as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_and_ldexp_exact_over_the_whole_range() {
        // Every power of two, normal and subnormal, has its own exponent, and ldexp walks
        // between any two of them exactly (results are powers of two: representable).
        for k in -1074..=1023 {
            let x = ldexp_f64(1.0, k);
            assert_eq!(exponent_f64(x), k, "2^{k}");
            assert_eq!(exponent_f64(-1.5 * x.max(f64::MIN_POSITIVE)), k.max(-1022));
            assert_eq!(ldexp_f64(x, -k), 1.0, "2^{k}");
        }
        for k in -149..=127 {
            let x = ldexp(1.0, k);
            assert_eq!(exponent(x), k, "2^{k}");
            assert_eq!(ldexp(x, -k), 1.0, "2^{k}");
        }
        // The scaled value lies in [1, 2) and the round trip is bit-exact for normal results.
        for x in [3.0e-310, 1e-200, 0.3, 7.0, 1e150, f64::MAX] {
            let e = exponent_f64(x);
            let m = ldexp_f64(x, -e);
            assert!((1.0..2.0).contains(&m), "{x}: {m}");
            assert_eq!(ldexp_f64(m, e), x);
        }
        assert_eq!(exponent(f32::MAX), 127);
        assert_eq!(
            (
                exponent_f64(0.0),
                exponent_f64(f64::NAN),
                exponent(f32::INFINITY)
            ),
            (0, 0, 0)
        );
        // Overflow and underflow behave as for a product; huge k does not wrap.
        assert_eq!(ldexp_f64(1.0, 1024), f64::INFINITY);
        assert_eq!(ldexp_f64(1.0, i32::MIN), 0.0);
        assert_eq!(ldexp(-1.0, i32::MAX), f32::NEG_INFINITY);
    }

    #[test]
    fn gamma_matches_definition() {
        // γ₁ = u/(1-u) is a hair above u; γₙ grows slightly faster than n·u.
        assert!(gamma(1) > UNIT_ROUNDOFF && gamma(1) < UNIT_ROUNDOFF * 1.000_001);
        assert_eq!(gamma(0), 0.0);
        assert!(gamma(3) > 3.0 * UNIT_ROUNDOFF);
        assert!(gamma_f64(3) > 3.0 * UNIT_ROUNDOFF_F64);
        // Past n·u ≥ 1 the bound is infinite, not negative.
        assert_eq!(gamma(1 << 24), f32::INFINITY);
        assert_eq!(gamma(u32::MAX), f32::INFINITY);
        assert!(gamma_f64(u32::MAX).is_finite());
    }

    #[test]
    fn gamma_bounds_products_of_roundings() {
        // The bound must cover an actual chain: the product of n f32 roundings of 1/3 against
        // the f64 product. 10 multiplications incur 10 roundings of the running product plus the
        // one of 1/3 itself per factor, so the relative error is bounded by γ_(2n).
        let third = 1.0f32 / 3.0;
        let mut p = 1.0f32;
        let n = 10;
        for _ in 0..n {
            p *= third;
        }
        let exact = (1.0f64 / 3.0).powi(n);
        let rel = ((f64::from(p) - exact) / exact).abs();
        assert!(rel <= f64::from(gamma(2 * n as u32)), "rel {rel}");
    }

    #[test]
    fn next_up_handles_special_values() {
        assert_eq!(next_up(0.0).to_bits(), 1);
        assert_eq!(next_up(-0.0).to_bits(), 1);
        assert_eq!(next_down(0.0), -f32::from_bits(1));
        assert_eq!(next_down(-0.0), -f32::from_bits(1));
        assert_eq!(next_up(f32::INFINITY), f32::INFINITY);
        assert_eq!(next_up(f32::NEG_INFINITY), -f32::MAX);
        assert_eq!(next_down(f32::NEG_INFINITY), f32::NEG_INFINITY);
        assert_eq!(next_down(f32::INFINITY), f32::MAX);
        assert_eq!(next_up(f32::MAX), f32::INFINITY);
        assert!(next_up(f32::NAN).is_nan());
        assert!(next_down(f32::NAN).is_nan());
        assert_eq!(next_up(1.0), 1.0 + f32::EPSILON);
        assert_eq!(next_down(1.0), 1.0 - f32::EPSILON / 2.0);
        assert_eq!(next_up(-1.0), -1.0 + f32::EPSILON / 2.0);
        // The smallest negative subnormal steps up to -0.0, which compares equal to 0.
        assert_eq!(next_up(-f32::from_bits(1)), 0.0);

        assert_eq!(next_up_f64(0.0).to_bits(), 1);
        assert_eq!(next_up_f64(-0.0).to_bits(), 1);
        assert_eq!(next_down_f64(0.0), -f64::from_bits(1));
        assert_eq!(next_up_f64(f64::INFINITY), f64::INFINITY);
        assert_eq!(next_up_f64(f64::NEG_INFINITY), -f64::MAX);
        assert_eq!(next_down_f64(f64::INFINITY), f64::MAX);
        assert!(next_up_f64(f64::NAN).is_nan());
        assert_eq!(next_up_f64(1.0), 1.0 + f64::EPSILON);
        assert_eq!(next_down_f64(1.0), 1.0 - f64::EPSILON / 2.0);
    }

    #[test]
    fn next_up_is_strictly_increasing_and_adjacent() {
        // Walk a spread of values: next_up is strictly greater, one ulp away, and next_down
        // inverts it (except at the zeros, where -0 and +0 are the same value).
        let values = [
            -1e30f32, -3.5, -1.0, -1e-40, 1e-40, 1e-20, 0.1, 1.0, 7.0, 1e30,
        ];
        for &x in &values {
            let up = next_up(x);
            assert!(up > x, "{x}");
            assert_eq!(ulps_between(x, up), 1, "{x}");
            assert_eq!(next_down(up), x, "{x}");
            let xd = f64::from(x);
            assert!(next_up_f64(xd) > xd);
            assert_eq!(ulps_between_f64(xd, next_up_f64(xd)), 1);
            assert_eq!(next_down_f64(next_up_f64(xd)), xd);
        }
    }

    #[test]
    fn ulps_between_counts_across_zero() {
        assert_eq!(ulps_between(0.0, -0.0), 0);
        assert_eq!(ulps_between(1.0, 1.0), 0);
        // From the smallest negative subnormal to the smallest positive one: two steps, via 0.
        assert_eq!(ulps_between(-f32::from_bits(1), f32::from_bits(1)), 2);
        assert_eq!(ulps_between(f32::MAX, f32::INFINITY), 1);
        assert_eq!(ulps_between(1.0, f32::NAN), u32::MAX);
        // [1, 2) holds 2²³ floats.
        assert_eq!(ulps_between(1.0, 2.0), 1 << 23);
        assert_eq!(ulps_between(-2.0, -1.0), 1 << 23);
        assert_eq!(ulps_between_f64(1.0, 2.0), 1 << 52);
        assert_eq!(ulps_between_f64(-0.0, 0.0), 0);
        assert_eq!(ulps_between_f64(f64::NAN, 0.0), u64::MAX);
        // The full range does not overflow.
        assert_eq!(
            ulps_between(f32::NEG_INFINITY, f32::INFINITY),
            2 * 0x7f80_0000
        );
    }

    #[test]
    fn ulp_matches_epsilon() {
        assert_eq!(ulp(1.0), f32::EPSILON);
        assert_eq!(ulp(-1.0), f32::EPSILON);
        assert_eq!(ulp(0.0), f32::from_bits(1));
        assert_eq!(ulp_f64(1.0), f64::EPSILON);
        assert_eq!(ulp(f32::INFINITY), f32::INFINITY);
        assert_eq!(ulp(f32::MAX), f32::INFINITY);
        assert_eq!(ulp_f64(f64::NEG_INFINITY), f64::INFINITY);
        assert!(ulp(f32::NAN).is_nan());
    }

    #[test]
    fn difference_of_products_survives_cancellation() {
        // a·b and c·d agree to every printed digit: the naive f32 form returns 0 (or noise),
        // Kahan's form returns the exact f64 answer rounded to f32.
        let (a, b, c, d) = (33_554_432.0f32, 1.000_000_1, 33_554_430.0, 1.000_000_2);
        let exact = f64::from(a) * f64::from(b) - f64::from(c) * f64::from(d);
        let kahan = difference_of_products(a, b, c, d);
        assert!(ulps_between(kahan, exact as f32) <= 1, "{kahan} vs {exact}");
        let naive = a * b - c * d;
        assert!(
            ulps_between(naive, exact as f32) > 1000,
            "the example must actually cancel: naive {naive} vs {exact}"
        );
        // Mixed signs: the sum form with one negative product.
        let s = sum_of_products(a, b, -c, d);
        assert!(ulps_between(s, exact as f32) <= 1);
        // f64 twins agree with an exactly representable case.
        assert_eq!(difference_of_products_f64(3.0, 5.0, 2.0, 7.0), 1.0);
        assert_eq!(sum_of_products_f64(3.0, 5.0, 2.0, -7.0), 1.0);
        assert_eq!(difference_of_products(3.0, 5.0, 2.0, 7.0), 1.0);
        assert_eq!(sum_of_products(3.0, 5.0, 2.0, 7.0), 29.0);
    }

    #[test]
    fn sin_cos_deg_exact_at_quadrants() {
        for k in -12i32..=12 {
            let deg = 90.0 * f64::from(k);
            let (s, c) = sin_cos_deg(deg);
            let (es, ec) = match k.rem_euclid(4) {
                0 => (0.0, 1.0),
                1 => (1.0, 0.0),
                2 => (0.0, -1.0),
                _ => (-1.0, 0.0),
            };
            assert_eq!((s, c), (es, ec), "{deg}°");
            // No negative zeros leak out.
            assert!(s != 0.0 || s.is_sign_positive());
            assert!(c != 0.0 || c.is_sign_positive());
            let (sf, cf) = sin_cos_deg_f32(deg as f32);
            assert_eq!((sf, cf), (es as f32, ec as f32));
        }
        // Huge multiples of 360 reduce exactly too (1e300 mod 360 is exact; 360·2⁹⁰⁰ ≡ 0).
        let huge = 360.0 * 2f64.powi(900);
        assert_eq!(sin_cos_deg(huge), (0.0, 1.0));
    }

    #[test]
    fn sin_cos_deg_exact_at_45_and_30() {
        for k in 0..8 {
            let deg = 45.0 + 90.0 * f64::from(k);
            let (s, c) = sin_cos_deg(deg);
            assert_eq!(s.abs(), c.abs(), "{deg}°");
            assert_eq!(s.abs(), std::f64::consts::FRAC_1_SQRT_2);
        }
        assert_eq!(sin_cos_deg(30.0).0, 0.5);
        assert_eq!(sin_cos_deg(60.0).1, 0.5);
        assert_eq!(sin_cos_deg(150.0).0, 0.5);
        assert_eq!(sin_cos_deg(-30.0).0, -0.5);
        assert_eq!(sin_cos_deg(120.0).1, -0.5);
        let (s, c) = sin_cos_deg_f32(45.0);
        assert_eq!(s, c);
    }

    #[test]
    fn sin_cos_deg_symmetric_and_accurate() {
        // sin is odd and cos is even bit for bit. Against the naive radian route the values
        // differ by that route's own error: converting deg to radians rounds twice (π/180 and
        // the product), an absolute error ≤ 2u·|rad| ≤ ε·|rad| that |sin'| ≤ 1 passes through,
        // plus at most one ulp of the result (≤ ε) for each of the two libm evaluations.
        let mut deg = -720.0f64;
        while deg <= 720.0 {
            let (s, c) = sin_cos_deg(deg);
            let (sn, cn) = sin_cos_deg(-deg);
            assert_eq!(s, -sn + 0.0, "{deg}");
            assert_eq!(c, cn, "{deg}");
            let rad = deg.to_radians();
            let (rs, rc) = rad.sin_cos();
            let tol = f64::EPSILON * (rad.abs() + 2.0);
            assert!((s - rs).abs() <= tol && (c - rc).abs() <= tol, "{deg}");
            // With s and c each within one ulp (≤ ε relative) the exact s² + c² is within
            // 2ε(s² + c²) = 2ε of 1, and the two squares and the sum add three roundings of
            // values ≤ 1 (≤ 1.5 ε; the final − 1 is exact by Sterbenz): < 4 ε. Measured over
            // this sweep: at most 1 ε.
            assert!((s * s + c * c - 1.0).abs() < 4.0 * f64::EPSILON, "{deg}");
            deg += 7.3;
        }
        assert!(sin_cos_deg(f64::NAN).0.is_nan());
        assert!(sin_cos_deg(f64::INFINITY).1.is_nan());
    }
}
