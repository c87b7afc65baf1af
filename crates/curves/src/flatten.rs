//! Sampling a curve into a polyline within a tolerance, for the rasterizer and for plots.
//!
//! [`flatten`] works on any [`ParamCurve`]: it starts from 16 equal parameter steps and
//! splits a step in two while the curve at its parameter quarter, half and three-quarter
//! points lies farther than `tolerance` from the chord. A quadratic arc's deviation from its
//! chord peaks at the half point, so the check is exact for parabolas and, at the small steps
//! reached near convergence, nearly exact for any C² curve (the deviation is then
//! ≈ h²|C''|/8, maximal near the middle); a feature narrower than a quarter of a step can be
//! missed, the honest limit of a sampling method. [`flatten_bezier`] is exact for Bézier
//! curves: it subdivides until the control polygon, which contains the curve, is within
//! tolerance of the chord.

use crate::bezier::Bezier;
use crate::param::ParamCurve;
use crate::{CurveError, Result, Vector};
use core::cmp::Ordering;

/// Distance from `p` to the segment `[a, b]` (to `a` when the segment is a point).
pub fn distance_to_segment<V: Vector>(p: V, a: V, b: V) -> f64 {
    let ab = b.minus(a);
    let ap = p.minus(a);
    let len2 = ab.dot(ab);
    let t = if len2 > 0.0 {
        (ap.dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ap.minus(ab.scaled(t)).norm()
}

/// Distance from `p` to the polyline `points`.
pub fn distance_to_polyline<V: Vector>(p: V, points: &[V]) -> f64 {
    match points {
        [] => f64::INFINITY,
        [a] => p.minus(*a).norm(),
        _ => points
            .windows(2)
            .map(|w| distance_to_segment(p, w[0], w[1]))
            .fold(f64::INFINITY, f64::min),
    }
}

/// Initial number of equal parameter steps.
const INITIAL_STEPS: usize = 16;
/// Maximum subdivision depth below an initial step (2²⁴ pieces each): bounds the work for
/// curves that are discontinuous or wider than the tolerance can resolve.
const MAX_DEPTH: u32 = 24;

fn check_tolerance(tolerance: f64) -> Result<()> {
    if tolerance > 0.0 && tolerance.is_finite() {
        Ok(())
    } else {
        Err(CurveError::InvalidArgument(
            "tolerance must be positive and finite",
        ))
    }
}

/// The polyline `(tᵢ, C(tᵢ))` approximating `curve` within `tolerance` (see the module docs
/// for what is guaranteed). The first and last points are the curve's ends.
pub fn flatten_params<V: Vector, C: ParamCurve<V> + ?Sized>(
    curve: &C,
    tolerance: f64,
) -> Result<Vec<(f64, V)>> {
    check_tolerance(tolerance)?;
    let (t0, t1) = curve.domain();
    if !(t0.is_finite() && t1.is_finite()) {
        return Err(CurveError::InvalidArgument("curve domain must be finite"));
    }
    let mut out = vec![(t0, curve.eval(t0))];
    let mut prev = out[0];
    for k in 1..=INITIAL_STEPS {
        let t = t0 + (t1 - t0) * (k as f64 / INITIAL_STEPS as f64);
        let next = (t, curve.eval(t));
        refine(curve, prev, next, tolerance, MAX_DEPTH, &mut out);
        prev = next;
    }
    Ok(out)
}

/// The polyline points only, see [`flatten_params`].
pub fn flatten<V: Vector, C: ParamCurve<V> + ?Sized>(curve: &C, tolerance: f64) -> Result<Vec<V>> {
    Ok(flatten_params(curve, tolerance)?
        .into_iter()
        .map(|(_, p)| p)
        .collect())
}

/// Pushes the points after `a` up to and including `b`.
fn refine<V: Vector, C: ParamCurve<V> + ?Sized>(
    curve: &C,
    a: (f64, V),
    b: (f64, V),
    tolerance: f64,
    depth: u32,
    out: &mut Vec<(f64, V)>,
) {
    let q = |f: f64| {
        let t = a.0 + (b.0 - a.0) * f;
        (t, curve.eval(t))
    };
    let (q1, mid, q3) = (q(0.25), q(0.5), q(0.75));
    let far = [q1, mid, q3]
        .iter()
        // NaN distances (a curve that is not finite there) count as far, up to the depth cap.
        .any(|p| {
            let d = distance_to_segment(p.1, a.1, b.1);
            !matches!(
                d.partial_cmp(&tolerance),
                Some(Ordering::Less | Ordering::Equal)
            )
        });
    if far && depth > 0 {
        refine(curve, a, mid, tolerance, depth - 1, out);
        refine(curve, mid, b, tolerance, depth - 1, out);
    } else {
        out.push(b);
    }
}

/// The polyline approximating a Bézier curve within `tolerance`, guaranteed: pieces are
/// subdivided at t = ½ until their control polygon is within `tolerance` of their chord.
pub fn flatten_bezier<V: Vector>(curve: &Bezier<V>, tolerance: f64) -> Result<Vec<V>> {
    check_tolerance(tolerance)?;
    let mut out = vec![curve.points()[0]];
    bezier_refine(curve, tolerance, 40, &mut out);
    Ok(out)
}

fn bezier_refine<V: Vector>(c: &Bezier<V>, tolerance: f64, depth: u32, out: &mut Vec<V>) {
    if depth == 0 || c.flatness() <= tolerance {
        out.push(c.points()[c.points().len() - 1]);
    } else {
        let (l, r) = c.subdivide(0.5);
        bezier_refine(&l, tolerance, depth - 1, out);
        bezier_refine(&r, tolerance, depth - 1, out);
    }
}
