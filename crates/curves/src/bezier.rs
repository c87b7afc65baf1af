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
