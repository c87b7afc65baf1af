//! Bézier curves of any degree, evaluated by de Casteljau's algorithm (repeated linear
//! interpolation, the course's `c(t) = c(0)·(1 − t) + c(1)·t` applied to the control polygon),
//! with subdivision and the derivative (hodograph).

use crate::param::{ParamCurve, ParamCurveDeriv};
use crate::{CurveError, Result, Vector};

/// A Bézier curve `C(t) = Σ Bᵢⁿ(t) Pᵢ`, `t ∈ [0, 1]`, of degree n = number of points − 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Bezier<V> {
    points: Vec<V>,
}

impl<V: Vector> Bezier<V> {
    /// Needs at least one finite control point.
    pub fn new(points: &[V]) -> Result<Self> {
        if points.is_empty() {
            return Err(CurveError::TooFewPoints {
                method: "Bézier curve",
                needed: 1,
                got: 0,
            });
        }
        if let Some(index) = points.iter().position(|p| !p.is_finite_value()) {
            return Err(CurveError::NonFiniteValue { index });
        }
        Ok(Self {
            points: points.to_vec(),
        })
    }

    /// The control points.
    pub fn points(&self) -> &[V] {
        &self.points
    }

    /// The degree n.
    pub fn degree(&self) -> usize {
        self.points.len() - 1
    }

    /// Splits at `t` into the curves on `[0, t]` and `[t, 1]` (each reparametrised to
    /// [0, 1]): the two outer edges of the de Casteljau triangle.
    pub fn subdivide(&self, t: f64) -> (Self, Self) {
        let n = self.points.len();
        let mut work = self.points.clone();
        let mut left = Vec::with_capacity(n);
        let mut right = Vec::with_capacity(n);
        left.push(work[0]);
        right.push(work[n - 1]);
        for level in 1..n {
            for i in 0..n - level {
                work[i] = work[i].lerp(work[i + 1], t);
            }
            left.push(work[0]);
            right.push(work[n - 1 - level]);
        }
        right.reverse();
        (Self { points: left }, Self { points: right })
    }

    /// The derivative curve (hodograph) of degree n − 1, control points `n(Pᵢ₊₁ − Pᵢ)`; the
    /// zero curve for degree 0.
    pub fn deriv_curve(&self) -> Self {
        let n = self.degree();
        if n == 0 {
            return Self {
                points: vec![V::zero()],
            };
        }
        Self {
            points: self
                .points
                .windows(2)
                .map(|w| w[1].minus(w[0]).scaled(n as f64))
                .collect(),
        }
    }

    /// The largest distance from an interior control point to the chord `P₀Pₙ`. By the
    /// convex-hull property it bounds the distance from the curve to the chord.
    pub fn flatness(&self) -> f64 {
        let n = self.points.len();
        let (a, b) = (self.points[0], self.points[n - 1]);
        self.points[1..n.saturating_sub(1)]
            .iter()
            .map(|p| crate::flatten::distance_to_segment(*p, a, b))
            .fold(0.0, f64::max)
    }
}

/// de Casteljau on a slice, in place on a small stack buffer when it fits.
fn de_casteljau<V: Vector>(points: &[V], t: f64) -> V {
    let n = points.len();
    if n <= 8 {
        let mut buf = [V::zero(); 8];
        buf[..n].copy_from_slice(points);
        for level in 1..n {
            for i in 0..n - level {
                buf[i] = buf[i].lerp(buf[i + 1], t);
            }
        }
        buf[0]
    } else {
        let mut work = points.to_vec();
        for level in 1..n {
            for i in 0..n - level {
                work[i] = work[i].lerp(work[i + 1], t);
            }
        }
        work[0]
    }
}

impl<V: Vector> ParamCurve<V> for Bezier<V> {
    fn eval(&self, t: f64) -> V {
        de_casteljau(&self.points, t)
    }
    fn domain(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
}

impl<V: Vector> ParamCurveDeriv<V> for Bezier<V> {
    fn deriv(&self, t: f64) -> V {
        let n = self.degree();
        if n == 0 {
            return V::zero();
        }
        // de Casteljau down to two points gives the last edge; its difference is C'(t)/n.
        let m = self.points.len();
        let mut work = self.points.clone();
        for level in 1..m - 1 {
            for i in 0..m - level {
                work[i] = work[i].lerp(work[i + 1], t);
            }
        }
        work[1].minus(work[0]).scaled(n as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec2, DVec3};

    fn bernstein(points: &[DVec3], t: f64) -> DVec3 {
        let n = points.len() - 1;
        let mut binom = 1.0;
        let mut acc = DVec3::ZERO;
        for (i, p) in points.iter().enumerate() {
            acc += *p * (binom * t.powi(i as i32) * (1.0 - t).powi((n - i) as i32));
            binom = binom * (n - i) as f64 / (i + 1) as f64;
        }
        acc
    }

    fn sample() -> Vec<DVec3> {
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 2.0, -1.0),
            DVec3::new(3.0, 3.0, 0.5),
            DVec3::new(4.0, -1.0, 2.0),
            DVec3::new(6.0, 0.0, 1.0),
        ]
    }

    #[test]
    fn bezier_de_casteljau_matches_bernstein_form() {
        // Two evaluations of the same quartic with coordinates ≤ 6: each a dozen roundings,
        // 1e-14 leaves a 10× margin.
        let pts = sample();
        let c = Bezier::new(&pts).unwrap();
        assert_eq!(c.eval(0.0), pts[0]);
        assert_eq!(c.eval(1.0), pts[4]);
        for k in 0..=20 {
            let t = k as f64 / 20.0;
            assert!((c.eval(t) - bernstein(&pts, t)).length() < 1e-14, "{t}");
        }
        // More than 8 points takes the heap path: same answers.
        let many: Vec<DVec3> = (0..12)
            .map(|i| DVec3::new(i as f64, (i * i) as f64 * 0.1, 1.0))
            .collect();
        let m = Bezier::new(&many).unwrap();
        assert!((m.eval(0.3) - bernstein(&many, 0.3)).length() < 1e-13);
    }

    #[test]
    fn bezier_subdivision_reproduces_both_halves() {
        let c = Bezier::new(&sample()).unwrap();
        let s = 0.3;
        let (l, r) = c.subdivide(s);
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            assert!((l.eval(u) - c.eval(s * u)).length() < 1e-14);
            assert!((r.eval(u) - c.eval(s + (1.0 - s) * u)).length() < 1e-14);
        }
        assert_eq!(l.points()[4], r.points()[0]);
    }

    #[test]
    fn bezier_derivative_matches_hodograph_and_differences() {
        let c = Bezier::new(&sample()).unwrap();
        let d = c.deriv_curve();
        assert_eq!(d.degree(), 3);
        // Endpoint tangents are n(P₁ − P₀) and n(Pₙ − Pₙ₋₁).
        assert_eq!(c.deriv(0.0), (sample()[1] - sample()[0]) * 4.0);
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            assert!((c.deriv(t) - d.eval(t)).length() < 1e-13);
            // Central difference, h = 1e-5: truncation h²/6·|C'''| ≤ 1e-10·50, rounding
            // ε·6/h ≈ 1e-10.
            if (0.1..=0.9).contains(&t) {
                let h = 1e-5;
                let fd = (c.eval(t + h) - c.eval(t - h)) / (2.0 * h);
                assert!((c.deriv(t) - fd).length() < 1e-8);
            }
        }
        assert_eq!(Bezier::new(&[DVec2::ONE]).unwrap().deriv(0.5), DVec2::ZERO);
    }

    #[test]
    fn bezier_flatness_bounds_the_curve() {
        let c = Bezier::new(&sample()).unwrap();
        let (a, b) = (sample()[0], sample()[4]);
        let bound = c.flatness();
        for k in 0..=200 {
            let p = c.eval(k as f64 / 200.0);
            assert!(crate::flatten::distance_to_segment(p, a, b) <= bound);
        }
        assert!(Bezier::<DVec2>::new(&[]).is_err());
        assert!(Bezier::new(&[DVec2::ZERO, DVec2::NAN]).is_err());
    }
}
