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

/// The most points a flattening returns (2²⁰, 16 MiB of `DVec2`): past it the result is
/// [`CurveError::TooLarge`] instead of an allocation of hundreds of millions of points (a
/// circle of radius 100 at tolerance 1e-13 wanted 1.3·10⁸).
pub const MAX_FLATTEN_POINTS: usize = 1 << 20;

/// The tolerance floor, in units of `ε·scale` (scale = the largest norm among the curve's
/// first samples or control points). Distances to a chord are computed from coordinates of
/// that size, so they carry rounding errors of a few `ε·scale`: a finer tolerance cannot be
/// verified and is raised to `TOLERANCE_FLOOR_ULPS·ε·scale`.
pub const TOLERANCE_FLOOR_ULPS: f64 = 64.0;

/// The tolerance actually used for a curve of the given coordinate scale.
pub fn attainable_tolerance(tolerance: f64, scale: f64) -> f64 {
    tolerance.max(TOLERANCE_FLOOR_ULPS * f64::EPSILON * scale)
}

fn check_tolerance(tolerance: f64) -> Result<()> {
    if tolerance > 0.0 && tolerance.is_finite() {
        Ok(())
    } else {
        Err(CurveError::InvalidArgument(
            "tolerance must be positive and finite",
        ))
    }
}

fn too_many(points: usize) -> CurveError {
    CurveError::TooLarge {
        what: "polyline points",
        requested: points,
        limit: MAX_FLATTEN_POINTS,
    }
}

/// The polyline `(tᵢ, C(tᵢ))` approximating `curve` within `tolerance` (see the module docs
/// for what is guaranteed). The first and last points are the curve's ends.
///
/// The tolerance is raised to [`attainable_tolerance`]`(tolerance, scale)`, scale = the
/// largest norm of the 17 initial samples. Errors: [`CurveError::NonFiniteAt`] when the curve
/// is NaN or infinite at a sampled parameter, [`CurveError::TooLarge`] past
/// [`MAX_FLATTEN_POINTS`] points.
pub fn flatten_params<V: Vector, C: ParamCurve<V> + ?Sized>(
    curve: &C,
    tolerance: f64,
) -> Result<Vec<(f64, V)>> {
    check_tolerance(tolerance)?;
    let (t0, t1) = curve.domain();
    if !(t0.is_finite() && t1.is_finite()) {
        return Err(CurveError::InvalidArgument("curve domain must be finite"));
    }
    let sample = |t: f64| {
        let p = curve.eval(t);
        if p.is_finite_value() {
            Ok((t, p))
        } else {
            Err(CurveError::NonFiniteAt { t })
        }
    };
    let initial = (0..=INITIAL_STEPS)
        .map(|k| sample(t0 + (t1 - t0) * (k as f64 / INITIAL_STEPS as f64)))
        .collect::<Result<Vec<_>>>()?;
    let scale = initial.iter().map(|p| p.1.norm()).fold(0.0, f64::max);
    let tolerance = attainable_tolerance(tolerance, scale);
    let mut out = vec![initial[0]];
    for w in initial.windows(2) {
        refine(&sample, w[0], w[1], tolerance, MAX_DEPTH, &mut out)?;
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
fn refine<V: Vector>(
    sample: &dyn Fn(f64) -> Result<(f64, V)>,
    a: (f64, V),
    b: (f64, V),
    tolerance: f64,
    depth: u32,
    out: &mut Vec<(f64, V)>,
) -> Result<()> {
    let q = |f: f64| sample(a.0 + (b.0 - a.0) * f);
    let (q1, mid, q3) = (q(0.25)?, q(0.5)?, q(0.75)?);
    // Every sample is finite here, so the distances are numbers.
    let far = [q1, mid, q3]
        .iter()
        .any(|p| distance_to_segment(p.1, a.1, b.1) > tolerance);
    if far && depth > 0 {
        refine(sample, a, mid, tolerance, depth - 1, out)?;
        refine(sample, mid, b, tolerance, depth - 1, out)
    } else if out.len() >= MAX_FLATTEN_POINTS {
        Err(too_many(out.len() + 1))
    } else {
        out.push(b);
        Ok(())
    }
}

/// The polyline approximating a Bézier curve within `tolerance`, guaranteed: pieces are
/// subdivided at t = ½ until their control polygon is within `tolerance` of their chord.
///
/// The tolerance is raised to [`attainable_tolerance`]`(tolerance, scale)`, scale = the
/// largest norm of a control point; more than [`MAX_FLATTEN_POINTS`] points is
/// [`CurveError::TooLarge`] (a cubic with coordinates up to 40 at 1e-16 asked for 2⁴⁰ points
/// and aborted the process on allocation failure).
pub fn flatten_bezier<V: Vector>(curve: &Bezier<V>, tolerance: f64) -> Result<Vec<V>> {
    check_tolerance(tolerance)?;
    let scale = curve.points().iter().map(|p| p.norm()).fold(0.0, f64::max);
    let tolerance = attainable_tolerance(tolerance, scale);
    let mut out = vec![curve.points()[0]];
    bezier_refine(curve, tolerance, 40, &mut out)?;
    Ok(out)
}

fn bezier_refine<V: Vector>(
    c: &Bezier<V>,
    tolerance: f64,
    depth: u32,
    out: &mut Vec<V>,
) -> Result<()> {
    if depth == 0 || c.flatness() <= tolerance {
        if out.len() >= MAX_FLATTEN_POINTS {
            return Err(too_many(out.len() + 1));
        }
        out.push(c.points()[c.points().len() - 1]);
        Ok(())
    } else {
        let (l, r) = c.subdivide(0.5);
        bezier_refine(&l, tolerance, depth - 1, out)?;
        bezier_refine(&r, tolerance, depth - 1, out)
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
        // The circle has constant curvature, so every one of the 16 initial pieces splits to
        // the same level: the count is 16·2ᵏ + 1 with 2ᵏ the smallest power of two for which
        // the chord's deviation at the half point, r(1 − cos(θ/2)) with θ = 2π/(16·2ᵏ), is
        // within the tolerance (the quarter-point deviations are smaller).
        for (i, &count) in counts.iter().enumerate() {
            let tol = 0.1f64.powi(i as i32 + 1);
            let pieces = (0..MAX_DEPTH)
                .map(|k| 16usize << k)
                .find(|&n| {
                    let half_angle = core::f64::consts::PI / n as f64;
                    100.0 * (1.0 - half_angle.cos()) <= tol
                })
                .unwrap();
            assert_eq!(count, pieces + 1, "tolerance {tol:e}: {counts:?}");
        }
    }

    #[test]
    fn flatten_floors_tolerance_caps_size_and_refuses_nan() {
        // The review's cases. Circle r = 100 at 1e-13: 1.3·10⁸ points and 38 s before; the
        // floor raises the tolerance to 64·ε·100 = 1.4e-12, which still needs ~1.9·10⁷ points,
        // so the cap answers in the time of 2²⁰ points.
        let circle = Circle {
            center: DVec2::ZERO,
            r: 100.0,
        };
        assert!(matches!(
            flatten(&circle, 1e-13),
            Err(CurveError::TooLarge {
                limit: MAX_FLATTEN_POINTS,
                ..
            })
        ));
        // The floor itself: a straight line at scale 1e6 deviates from its chords only by
        // rounding (~ε·1e6 = 2e-10), so a tolerance of 1e-300 split every piece to the depth
        // cap (16·2²⁴ pieces). Floored to 64·ε·scale ≥ 1.4e-8 the 16 initial pieces suffice.
        let line =
            crate::param::FnCurve::new((0.0, 1.0), |t: f64| DVec2::new(1e6 * t, 1e6 / 3.0 * t));
        assert_eq!(flatten(&line, 1e-300).unwrap().len(), 17);
        // NaN for t > 0.5 is an error naming the parameter (134M points before: NaN distances
        // counted as far down to the depth cap).
        let half = crate::param::FnCurve::new((0.0, 1.0), |t: f64| {
            if t > 0.5 {
                DVec2::NAN
            } else {
                DVec2::new(t, t)
            }
        });
        assert!(matches!(
            flatten(&half, 0.1),
            Err(CurveError::NonFiniteAt { t }) if t > 0.5
        ));
        // A Bézier with coordinates up to 40 at 1e-16 aborted the process (2⁴⁰ points); the
        // floor (64·ε·40√2 = 8e-13) leaves it over the cap, a typed error; a reachable
        // tolerance (1e-6, ~8 000 points) is met.
        let b = Bezier::new(&[
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 40.0),
            DVec2::new(30.0, -40.0),
            DVec2::new(40.0, 0.0),
        ])
        .unwrap();
        assert!(matches!(
            flatten_bezier(&b, 1e-16),
            Err(CurveError::TooLarge { .. })
        ));
        let poly = flatten_bezier(&b, 1e-6).unwrap();
        assert!(deviation(&b, &poly) <= 1e-6);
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
