//! Splines, "LES SPLINES": low-degree pieces joined smoothly.
//!
//! - [`course_kernel`]: the course's cubic kernel `f_X` exactly as printed (its pieces are
//!   ¼(…)); it equals `(3/2)·`[`bspline_kernel`], the normalised uniform cubic B-spline
//!   (pieces ⅙(…), a partition of unity). The course's normalisation sums to 3/2 over integer
//!   shifts, so curves use the normalised one.
//! - [`UniformBSpline`]: the approximating curve `C(t) = Σ Pᵢ B₃(t − i)`.
//! - [`CubicSpline`]: the C² interpolating cubic spline with natural (`S'' = 0`) or clamped
//!   (`S'` given) ends, solved for the node slopes by a tridiagonal (Thomas) solve and
//!   evaluated in Hermite form. Matches scipy's `CubicSpline(bc_type='natural' | 'clamped' |
//!   ((1, a), (1, b)))`.

use crate::hermite::{CubicHermite, secants};
use crate::interp::{Interpolant, validate};
use crate::param::{ParamCurve, ParamCurveDeriv};
use crate::{CurveError, Result, Vector};

/// The course's kernel `f_X(x)`: `¼(x+2)³` on [−2,−1], `¼(3|x|³ − 6x² + 4)` on [−1,1],
/// `¼(2−x)³` on [1,2], 0 elsewhere. Equal to `1.5 · bspline_kernel(x)`.
pub fn course_kernel(x: f64) -> f64 {
    1.5 * bspline_kernel(x)
}

/// The uniform cubic B-spline `B₃(x)`: `⅙(2−|x|)³` for 1 ≤ |x| ≤ 2, `⅙(3|x|³ − 6x² + 4)` for
/// |x| ≤ 1, 0 elsewhere. C², support [−2, 2], `Σₖ B₃(x − k) = 1`.
pub fn bspline_kernel(x: f64) -> f64 {
    let a = x.abs();
    if a <= 1.0 {
        (3.0 * a * a * a - 6.0 * a * a + 4.0) / 6.0
    } else if a <= 2.0 {
        let b = 2.0 - a;
        b * b * b / 6.0
    } else {
        0.0
    }
}

/// The derivative of [`bspline_kernel`].
pub fn bspline_kernel_deriv(x: f64) -> f64 {
    let a = x.abs();
    let d = if a <= 1.0 {
        (9.0 * a * a - 12.0 * a) / 6.0
    } else if a <= 2.0 {
        -(2.0 - a) * (2.0 - a) / 2.0
    } else {
        0.0
    };
    d * x.signum()
}

/// A uniform cubic B-spline curve `C(t) = Σᵢ Pᵢ B₃(t − i)` over control points `P₀ … Pₘ₋₁`,
/// defined on `t ∈ [1, m − 2]` where four kernels overlap and sum to one. It approximates
/// (does not pass through) the control points; it is C² and lies in their convex hull.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformBSpline<V> {
    points: Vec<V>,
}

impl<V: Vector> UniformBSpline<V> {
    /// Needs at least four finite control points.
    pub fn new(points: &[V]) -> Result<Self> {
        if points.len() < 4 {
            return Err(CurveError::TooFewPoints {
                method: "uniform cubic B-spline",
                needed: 4,
                got: points.len(),
            });
        }
        if let Some(index) = points.iter().position(|p| !p.is_finite_value()) {
            return Err(CurveError::NonFiniteValue { index });
        }
        Ok(Self {
            points: points.to_vec(),
        })
    }

    fn local(&self, t: f64, kernel: fn(f64) -> f64) -> V {
        let m = self.points.len();
        let (t0, t1) = (1.0, (m - 2) as f64);
        let t = t.clamp(t0, t1);
        // The piece [i, i+1) is influenced by P_{i−1} … P_{i+2}; the last piece is closed.
        let i = (t.floor() as usize).clamp(1, m - 3);
        (i - 1..=i + 2).fold(V::zero(), |acc, k| {
            acc.plus_scaled(self.points[k], kernel(t - k as f64))
        })
    }
}

impl<V: Vector> ParamCurve<V> for UniformBSpline<V> {
    fn eval(&self, t: f64) -> V {
        self.local(t, bspline_kernel)
    }
    fn domain(&self) -> (f64, f64) {
        (1.0, (self.points.len() - 2) as f64)
    }
}

impl<V: Vector> ParamCurveDeriv<V> for UniformBSpline<V> {
    fn deriv(&self, t: f64) -> V {
        self.local(t, bspline_kernel_deriv)
    }
}

/// End conditions of an interpolating cubic spline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndCondition<V> {
    /// `S''(x₀) = S''(xₙ) = 0`. Error O(h²) near the ends when f'' ≠ 0 there.
    Natural,
    /// `S'(x₀) = start`, `S'(xₙ) = end` (scipy's `'clamped'` is the zero case). Error
    /// ≤ (5/384)·h⁴·‖f⁗‖∞ with exact end slopes (Hall & Meyer 1976).
    Clamped {
        /// Slope at the first node.
        start: V,
        /// Slope at the last node.
        end: V,
    },
}

/// The C² cubic interpolating spline.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline<V> {
    hermite: CubicHermite<V>,
}

impl<V: Vector> CubicSpline<V> {
    /// The natural spline through the points (at least two).
    pub fn natural(xs: &[f64], ys: &[V]) -> Result<Self> {
        Self::new(xs, ys, EndCondition::Natural)
    }

    /// The clamped spline through the points with end slopes `start`, `end`.
    pub fn clamped(xs: &[f64], ys: &[V], start: V, end: V) -> Result<Self> {
        Self::new(xs, ys, EndCondition::Clamped { start, end })
    }

    /// The spline with the given end condition. Continuity of S'' at the interior nodes gives,
    /// for the slopes sᵢ, `hᵢsᵢ₋₁ + 2(hᵢ₋₁ + hᵢ)sᵢ + hᵢ₋₁sᵢ₊₁ = 3(hᵢδᵢ₋₁ + hᵢ₋₁δᵢ)`, a strictly
    /// diagonally dominant tridiagonal system: the Thomas algorithm needs no pivoting.
    pub fn new(xs: &[f64], ys: &[V], end: EndCondition<V>) -> Result<Self> {
        validate(xs, ys, "cubic spline", 2)?;
        if let EndCondition::Clamped { start, end } = end
            && !(start.is_finite_value() && end.is_finite_value())
        {
            return Err(CurveError::InvalidArgument(
                "clamped end slopes must be finite",
            ));
        }
        let n = xs.len();
        let h: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
        let delta = secants(xs, ys);
        // Rows: sub-diagonal a, diagonal b, super-diagonal c, right-hand side d.
        let mut a = vec![0.0; n];
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![V::zero(); n];
        match end {
            EndCondition::Natural => {
                b[0] = 2.0;
                c[0] = 1.0;
                d[0] = delta[0].scaled(3.0);
                a[n - 1] = 1.0;
                b[n - 1] = 2.0;
                d[n - 1] = delta[n - 2].scaled(3.0);
            }
            EndCondition::Clamped { start, end } => {
                b[0] = 1.0;
                d[0] = start;
                b[n - 1] = 1.0;
                d[n - 1] = end;
            }
        }
        for i in 1..n - 1 {
            a[i] = h[i];
            b[i] = 2.0 * (h[i - 1] + h[i]);
            c[i] = h[i - 1];
            d[i] = delta[i - 1]
                .scaled(3.0 * h[i])
                .plus_scaled(delta[i], 3.0 * h[i - 1]);
        }
        // Thomas algorithm: forward elimination, back substitution.
        for i in 1..n {
            let w = a[i] / b[i - 1];
            b[i] -= w * c[i - 1];
            d[i] = d[i].plus_scaled(d[i - 1], -w);
        }
        let mut s = vec![V::zero(); n];
        s[n - 1] = d[n - 1].scaled(1.0 / b[n - 1]);
        for i in (0..n - 1).rev() {
            s[i] = d[i].plus_scaled(s[i + 1], -c[i]).scaled(1.0 / b[i]);
        }
        Ok(Self {
            hermite: CubicHermite::from_parts(xs.to_vec(), ys.to_vec(), s),
        })
    }

    /// The spline as a Hermite interpolant (its node slopes).
    pub fn as_hermite(&self) -> &CubicHermite<V> {
        &self.hermite
    }

    /// The second derivative at `x` (continuous: the spline is C²).
    pub fn deriv2(&self, x: f64) -> V {
        self.hermite.deriv2(x)
    }
}

impl<V: Vector> Interpolant<V> for CubicSpline<V> {
    fn eval(&self, x: f64) -> V {
        self.hermite.eval(x)
    }
    fn deriv(&self, x: f64) -> V {
        self.hermite.deriv(x)
    }
    fn domain(&self) -> (f64, f64) {
        self.hermite.domain()
    }
}
