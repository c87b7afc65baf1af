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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::implicit::Circle;
    use crate::param::Graph;
    use crate::poly::{Barycentric, Conditioning, equispaced, runge};
    use glam::DVec2;

    /// Max distance from 2 001 curve samples to the polyline.
    fn deviation<C: ParamCurve<DVec2>>(c: &C, poly: &[DVec2]) -> f64 {
        let (t0, t1) = c.domain();
        (0..=2_000)
            .map(|k| distance_to_polyline(c.eval(t0 + (t1 - t0) * k as f64 / 2_000.0), poly))
            .fold(0.0, f64::max)
    }

    /// Max distance from curve samples to the chord of *their own* piece (stricter than the
    /// distance to the whole polyline): 16 samples per piece.
    fn piece_deviation<C: ParamCurve<DVec2>>(c: &C, poly: &[(f64, DVec2)]) -> f64 {
        poly.windows(2)
            .flat_map(|w| {
                (1..16).map(move |k| {
                    let t = w[0].0 + (w[1].0 - w[0].0) * k as f64 / 16.0;
                    distance_to_segment(c.eval(t), w[0].1, w[1].1)
                })
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn flatten_stays_within_tolerance() {
        let circle = Circle {
            center: DVec2::ZERO,
            r: 100.0,
        };
        let xs = equispaced(9, -1.0, 1.0);
        let ys: Vec<f64> = xs.iter().map(|&x| runge(x)).collect();
        let p9 = Graph::new(Barycentric::with_conditioning(&xs, &ys, Conditioning::Allow).unwrap());
        let mut counts = Vec::new();
        for i in 1..=5 {
            let tol = 0.1f64.powi(i);
            let pc = flatten_params(&circle, tol).unwrap();
            // The probe test is exact for the circle's chords up to rounding of values ~100
            // (1e-13): allow that on top of the tolerance.
            assert!(piece_deviation(&circle, &pc) <= tol + 1e-12, "circle {tol}");
            let pp = flatten_params(&p9, tol * 0.01).unwrap();
            assert!(piece_deviation(&p9, &pp) <= tol * 0.01 + 1e-12, "p9 {tol}");
            counts.push(pc.len());
        }
        // Chord error r(1 − cos(θ/2)) ≈ rθ²/8 ≤ tol gives ~π√(r/(2 tol)) segments:
        // each 10× tighter tolerance multiplies the count by ≈ √10, never by more than 2√10
        // (the binary splitting can overshoot by one level).
        for w in counts.windows(2) {
            let growth = w[1] as f64 / w[0] as f64;
            assert!((1.5..=2.0 * 10f64.sqrt()).contains(&growth), "{counts:?}");
        }
    }

    #[test]
    fn flatten_bezier_is_guaranteed() {
        let b = Bezier::new(&[
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 40.0),
            DVec2::new(30.0, -40.0),
            DVec2::new(40.0, 0.0),
        ])
        .unwrap();
        for i in 0..=4 {
            let tol = 0.1f64.powi(i);
            let poly = flatten_bezier(&b, tol).unwrap();
            assert!(deviation(&b, &poly) <= tol, "{tol}");
            assert_eq!(poly[0], b.points()[0]);
            assert_eq!(*poly.last().unwrap(), b.points()[3]);
        }
    }

    #[test]
    fn flatten_rejects_bad_tolerance() {
        let c = Circle {
            center: DVec2::ZERO,
            r: 1.0,
        };
        for tol in [0.0, -1.0, f64::NAN] {
            assert!(flatten(&c, tol).is_err());
        }
        // The ends are exact.
        let p = flatten_params(&c, 1e-3).unwrap();
        assert_eq!(p[0].0, 0.0);
        assert_eq!(p.last().unwrap().0, core::f64::consts::TAU);
    }

    #[test]
    fn distance_to_segment_handles_degenerate_segments() {
        let a = DVec2::new(1.0, 1.0);
        assert_eq!(distance_to_segment(DVec2::new(4.0, 5.0), a, a), 5.0);
        assert_eq!(
            distance_to_segment(DVec2::new(0.5, 3.0), DVec2::ZERO, DVec2::X),
            3.0
        );
        assert_eq!(distance_to_polyline(DVec2::ZERO, &[]), f64::INFINITY);
    }
}
