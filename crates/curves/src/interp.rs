//! 1D interpolation of data `(xᵢ, yᵢ)`: the common [`Interpolant`] interface, input
//! validation, and the two simplest methods of the course, nearest neighbour ("l'interpolation
//! constante") and piecewise linear.
//!
//! Every method validates its input the same way ([`validate`]): equal lengths, enough points,
//! finite abscissae and values, strictly increasing abscissae. Evaluation outside
//! `[x₀, xₙ]` extrapolates the first or last piece (scipy's default), except [`Nearest`],
//! which holds the end values.

use crate::{CurveError, Result, Vector};

/// A function of one real variable built from data, with values in `V`.
pub trait Interpolant<V: Vector> {
    /// The interpolant at `x`.
    fn eval(&self, x: f64) -> V;
    /// The first derivative at `x` (a one-sided derivative at a breakpoint where the
    /// interpolant is not differentiable: the right piece's, the last piece's at `xₙ`).
    fn deriv(&self, x: f64) -> V;
    /// The data's abscissa range `[x₀, xₙ]`.
    fn domain(&self) -> (f64, f64);
}

/// Checks interpolation data: lengths match, at least `needed` points, every abscissa and
/// value finite, abscissae strictly increasing. `method` names the caller in the error.
pub fn validate<V: Vector>(
    xs: &[f64],
    ys: &[V],
    method: &'static str,
    needed: usize,
) -> Result<()> {
    if xs.len() != ys.len() {
        return Err(CurveError::LengthMismatch {
            xs: xs.len(),
            ys: ys.len(),
        });
    }
    validate_nodes(xs, method, needed)?;
    if let Some(index) = ys.iter().position(|y| !y.is_finite_value()) {
        return Err(CurveError::NonFiniteValue { index });
    }
    Ok(())
}

/// Checks abscissae alone: at least `needed`, finite, strictly increasing, and a span
/// `xₙ − x₀` that is finite (so that every piece width is, too).
pub fn validate_nodes(xs: &[f64], method: &'static str, needed: usize) -> Result<()> {
    if xs.len() < needed {
        return Err(CurveError::TooFewPoints {
            method,
            needed,
            got: xs.len(),
        });
    }
    if let Some(index) = xs.iter().position(|x| !x.is_finite()) {
        return Err(CurveError::NonFiniteX { index });
    }
    for index in 1..xs.len() {
        let (prev, next) = (xs[index - 1], xs[index]);
        if next == prev {
            return Err(CurveError::Duplicate { index, x: next });
        }
        if next < prev {
            return Err(CurveError::NotSorted { index, prev, next });
        }
    }
    if let (Some(&first), Some(&last)) = (xs.first(), xs.last())
        && !(last - first).is_finite()
    {
        return Err(CurveError::SpanOverflow { first, last });
    }
    Ok(())
}

/// The index `i` of the piece `[xᵢ, xᵢ₊₁)` holding `x`, clamped to the first and last pieces
/// so that outside points extrapolate. Requires `xs.len() ≥ 2`.
pub(crate) fn piece(xs: &[f64], x: f64) -> usize {
    // partition_point counts the nodes ≤ x; NaN compares false and lands in piece 0, where the
    // arithmetic propagates it.
    let k = xs.partition_point(|&v| v <= x);
    k.saturating_sub(1).min(xs.len() - 2)
}

/// Nearest-neighbour interpolation, "l'interpolation constante": piecewise constant,
/// discontinuous at the midpoints between nodes. A point exactly at a midpoint takes the right
/// node's value (half-open pieces, like the course's `xᵢ ≤ x < xᵢ₊₁`). A NaN abscissa
/// returns some node value (the value type has no NaN to propagate); the other methods
/// propagate NaN through their arithmetic.
#[derive(Debug, Clone, PartialEq)]
pub struct Nearest<V> {
    xs: Vec<f64>,
    ys: Vec<V>,
}

impl<V: Vector> Nearest<V> {
    /// Builds the interpolant; needs at least one point.
    pub fn new(xs: &[f64], ys: &[V]) -> Result<Self> {
        validate(xs, ys, "nearest interpolation", 1)?;
        Ok(Self {
            xs: xs.to_vec(),
            ys: ys.to_vec(),
        })
    }
}

impl<V: Vector> Interpolant<V> for Nearest<V> {
    fn eval(&self, x: f64) -> V {
        if self.xs.len() == 1 {
            return self.ys[0];
        }
        let i = piece(&self.xs, x);
        // Compare distances rather than against the midpoint: (x₀ + x₁)/2 rounds onto x₀ when
        // the gap is a single subnormal ulp.
        if x - self.xs[i] < self.xs[i + 1] - x {
            self.ys[i]
        } else {
            self.ys[i + 1]
        }
    }
    fn deriv(&self, _x: f64) -> V {
        V::zero()
    }
    fn domain(&self) -> (f64, f64) {
        (self.xs[0], self.xs[self.xs.len() - 1])
    }
}

/// Piecewise linear interpolation: on `[xᵢ, xᵢ₊₁]`, `c(t) = yᵢ·(1 − t) + yᵢ₊₁·t` with
/// `t = (x − xᵢ)/(xᵢ₊₁ − xᵢ)`, the course's linear interpolation between two vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear<V> {
    xs: Vec<f64>,
    ys: Vec<V>,
}

impl<V: Vector> Linear<V> {
    /// Builds the interpolant; needs at least two points.
    pub fn new(xs: &[f64], ys: &[V]) -> Result<Self> {
        validate(xs, ys, "linear interpolation", 2)?;
        Ok(Self {
            xs: xs.to_vec(),
            ys: ys.to_vec(),
        })
    }
}

impl<V: Vector> Interpolant<V> for Linear<V> {
    fn eval(&self, x: f64) -> V {
        let i = piece(&self.xs, x);
        let t = (x - self.xs[i]) / (self.xs[i + 1] - self.xs[i]);
        // The lerp form returns the node values exactly at t = 0 and t = 1.
        self.ys[i].lerp(self.ys[i + 1], t)
    }
    fn deriv(&self, x: f64) -> V {
        let i = piece(&self.xs, x);
        self.ys[i + 1]
            .minus(self.ys[i])
            .div_by(self.xs[i + 1] - self.xs[i])
    }
    fn domain(&self) -> (f64, f64) {
        (self.xs[0], self.xs[self.xs.len() - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn validate_reports_each_bad_input() {
        let ok = [0.0, 1.0, 2.0];
        assert_eq!(
            validate(&ok, &[1.0, 2.0], "m", 2),
            Err(CurveError::LengthMismatch { xs: 3, ys: 2 })
        );
        assert_eq!(
            validate(&[0.0], &[1.0], "m", 2),
            Err(CurveError::TooFewPoints {
                method: "m",
                needed: 2,
                got: 1
            })
        );
        assert_eq!(
            validate(&[0.0, f64::NAN], &[1.0, 2.0], "m", 2),
            Err(CurveError::NonFiniteX { index: 1 })
        );
        assert_eq!(
            validate(&[0.0, 1.0], &[1.0, f64::INFINITY], "m", 2),
            Err(CurveError::NonFiniteValue { index: 1 })
        );
        assert_eq!(
            validate(&[0.0, 2.0, 1.0], &[1.0, 2.0, 3.0], "m", 2),
            Err(CurveError::NotSorted {
                index: 2,
                prev: 2.0,
                next: 1.0
            })
        );
        assert_eq!(
            validate(&[0.0, 1.0, 1.0], &[1.0, 2.0, 3.0], "m", 2),
            Err(CurveError::Duplicate { index: 2, x: 1.0 })
        );
        assert_eq!(validate(&ok, &[1.0, 2.0, 3.0], "m", 2), Ok(()));
    }

    #[test]
    fn validate_refuses_an_overflowing_span() {
        // h = 1e308 − (−1e308) overflowed to ∞ and Linear gave eval(0) = 0·∞… = 0 (NaN-free
        // but wrong: the line through (−1e308, 0), (1e308, 1) is ½ there). The splines build
        // on the same validation.
        let xs = [-1e308, 1e308];
        let err = CurveError::SpanOverflow {
            first: -1e308,
            last: 1e308,
        };
        assert_eq!(Linear::new(&xs, &[0.0, 1.0]), Err(err.clone()));
        assert_eq!(
            crate::spline::CubicSpline::natural(&xs, &[0.0, 1.0]),
            Err(err.clone())
        );
        assert_eq!(
            crate::hermite::CubicHermite::pchip(&[-1e308, 0.0, 1e308], &[0.0, 0.5, 1.0]),
            Err(CurveError::SpanOverflow {
                first: -1e308,
                last: 1e308
            })
        );
        // Half the range is fine, and exact at the midpoint.
        let l = Linear::new(&[-5e307, 5e307], &[0.0, 1.0]).unwrap();
        assert_eq!(l.eval(0.0), 0.5);
    }

    #[test]
    fn nearest_reproduces_nodes_and_steps_at_midpoints() {
        let xs = [0.0, 1.0, 3.0];
        let ys = [10.0, 20.0, 30.0];
        let f = Nearest::new(&xs, &ys).unwrap();
        for (x, y) in xs.iter().zip(ys) {
            assert_eq!(f.eval(*x), y);
        }
        assert_eq!(f.eval(0.49), 10.0);
        assert_eq!(f.eval(0.5), 20.0);
        assert_eq!(f.eval(1.99), 20.0);
        assert_eq!(f.eval(2.0), 30.0);
        assert_eq!(f.eval(-5.0), 10.0);
        assert_eq!(f.eval(9.0), 30.0);
        let single = Nearest::new(&[2.0], &[7.0]).unwrap();
        assert_eq!(single.eval(-1.0), 7.0);
    }

    #[test]
    fn linear_reproduces_nodes_and_lines() {
        // Colours (vector values) interpolate componentwise.
        let xs = [0.0, 0.3, 1.0];
        let ys = [
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        ];
        let f = Linear::new(&xs, &ys).unwrap();
        for (x, y) in xs.iter().zip(ys) {
            assert_eq!(f.eval(*x), y);
        }
        // A straight line is reproduced everywhere, extrapolation included: the error is a few
        // roundings of values ≤ 10, so 1e-14 (≈ 45 ulp at 10) is generous.
        let g = Linear::new(&[-1.0, 0.5, 2.0], &[-2.0, 1.0, 4.0]).unwrap();
        for x in [-3.0, -1.0, 0.0, 0.7, 2.0, 5.0] {
            assert!((g.eval(x) - 2.0 * x).abs() < 1e-14, "{x}");
            assert!((g.deriv(x) - 2.0).abs() < 1e-14);
        }
        assert_eq!(f.domain(), (0.0, 1.0));
    }
}
