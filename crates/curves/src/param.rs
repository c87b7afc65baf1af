//! Parametric curves `C(t)` in any [`Vector`] space (2D and 3D points, colours), their
//! derivatives, arc length and inverse arc length.
//!
//! In kurbo's style every approximate operation takes an explicit `accuracy`: the absolute
//! error the caller accepts, in the curve's units. Arc length integrates the speed `|C'(t)|`
//! by adaptive Gauss–Legendre quadrature (8 points per panel; a panel is accepted when
//! refining it into two halves changes the estimate by less than its share of the accuracy;
//! the refined estimate is returned, whose error is far smaller than that difference for
//! smooth speeds). The error estimate is heuristic, not a proof: for speeds with square-root
//! cusps (a cubic with a cusp) convergence is slower but the refinement criterion still
//! holds in the tests.

use crate::interp::Interpolant;
use crate::{CurveError, Result, Vector};
use glam::DVec2;

/// A parametric curve: a point for every parameter in [`ParamCurve::domain`].
pub trait ParamCurve<V: Vector> {
    /// The point at parameter `t`.
    fn eval(&self, t: f64) -> V;
    /// The parameter interval `[t₀, t₁]`.
    fn domain(&self) -> (f64, f64);
}

/// A parametric curve with a derivative `C'(t)`.
pub trait ParamCurveDeriv<V: Vector>: ParamCurve<V> {
    /// The derivative `dC/dt` at `t`.
    fn deriv(&self, t: f64) -> V;
}

/// Arc length and its inverse, for every differentiable curve.
pub trait ParamCurveArclen<V: Vector>: ParamCurveDeriv<V> {
    /// The length of the whole curve, within `accuracy`.
    fn arclen(&self, accuracy: f64) -> Result<f64> {
        let (t0, t1) = self.domain();
        self.arclen_range(t0, t1, accuracy)
    }

    /// The length of the piece between parameters `t0` and `t1` (negative when `t1 < t0`),
    /// within `accuracy`. `accuracy` must be positive and finite.
    fn arclen_range(&self, t0: f64, t1: f64, accuracy: f64) -> Result<f64> {
        if !(accuracy > 0.0 && accuracy.is_finite()) {
            return Err(CurveError::InvalidArgument(
                "accuracy must be positive and finite",
            ));
        }
        if !(t0.is_finite() && t1.is_finite()) {
            return Err(CurveError::InvalidArgument("parameters must be finite"));
        }
        let speed = |t: f64| self.deriv(t).norm();
        Ok(integrate(&speed, t0, t1, accuracy))
    }

    /// The parameter `t` at which the length from the start of the domain equals `s`, with
    /// `|arclen(t₀, t) − s| < accuracy`. `s` is clamped to `[0, arclen]`. Safeguarded Newton:
    /// the step `(S(t) − s)/|C'(t)|` is taken when it stays inside the bracket, a bisection
    /// otherwise (zero speed, cusps).
    fn inv_arclen(&self, s: f64, accuracy: f64) -> Result<f64> {
        if !s.is_finite() {
            return Err(CurveError::InvalidArgument("arc length must be finite"));
        }
        let (t0, t1) = self.domain();
        // Each length below is within accuracy/4; stopping at |S − s| ≤ accuracy/2 keeps the
        // true error under 3/4 of the accuracy.
        let acc = 0.25 * accuracy;
        let total = self.arclen_range(t0, t1, acc)?;
        if s <= 0.0 {
            return Ok(t0);
        }
        if s >= total {
            return Ok(t1);
        }
        let (mut lo, mut hi) = (t0, t1);
        let mut t = t0 + (t1 - t0) * (s / total);
        for _ in 0..200 {
            let err = self.arclen_range(t0, t, acc)? - s;
            if err.abs() <= 0.5 * accuracy {
                return Ok(t);
            }
            if err < 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let v = self.deriv(t).norm();
            let newton = t - err / v;
            t = if v > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
                return Ok(t);
            }
        }
        Ok(t)
    }
}

impl<V: Vector, C: ParamCurveDeriv<V> + ?Sized> ParamCurveArclen<V> for C {}

/// Gauss–Legendre 8-point nodes on [−1, 1] (numpy `leggauss(8)`, exact for degree ≤ 15).
const GL_X: [f64; 8] = [
    -0.960_289_856_497_536_2,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_78,
    0.183_434_642_495_649_78,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_2,
];
/// The matching weights.
const GL_W: [f64; 8] = [
    0.101_228_536_290_377_06,
    0.222_381_034_453_374_43,
    0.313_706_645_877_886_9,
    0.362_683_783_378_361_66,
    0.362_683_783_378_361_66,
    0.313_706_645_877_886_9,
    0.222_381_034_453_374_43,
    0.101_228_536_290_377_06,
];

fn gauss_legendre(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    GL_X.iter()
        .zip(GL_W)
        .map(|(x, w)| w * f(mid + half * x))
        .sum::<f64>()
        * half
}

/// Adaptive Gauss–Legendre integration of `f` over `[a, b]` to absolute `accuracy`.
pub fn integrate(f: &dyn Fn(f64) -> f64, a: f64, b: f64, accuracy: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    // Four initial panels so that a feature in the middle of the domain is not missed by a
    // single coarse estimate agreeing with itself by accident; half the accuracy is kept in
    // reserve for the heuristic error estimate.
    const PANELS: usize = 4;
    let tol = 0.5 * accuracy / PANELS as f64;
    (0..PANELS)
        .map(|k| {
            let pa = a + (b - a) * (k as f64 / PANELS as f64);
            let pb = a + (b - a) * ((k + 1) as f64 / PANELS as f64);
            let whole = gauss_legendre(f, pa, pb);
            adapt(f, pa, pb, whole, tol, 48)
        })
        .sum()
}

fn adapt(f: &dyn Fn(f64) -> f64, a: f64, b: f64, whole: f64, tol: f64, depth: u32) -> f64 {
    let m = 0.5 * (a + b);
    let (left, right) = (gauss_legendre(f, a, m), gauss_legendre(f, m, b));
    let refined = left + right;
    if (refined - whole).abs() <= tol || depth == 0 || m <= a.min(b) || m >= a.max(b) {
        return refined;
    }
    adapt(f, a, m, left, 0.5 * tol, depth - 1) + adapt(f, m, b, right, 0.5 * tol, depth - 1)
}

/// The graph of an explicit function `y = f(x)` as the plane curve `(x, f(x))`, the course's
/// explicit form turned parametric (used to plot interpolants).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Graph<F> {
    /// The function.
    pub f: F,
    /// The x interval plotted.
    pub domain: (f64, f64),
}

impl<F: Interpolant<f64>> Graph<F> {
    /// The graph of `f` over its own domain.
    pub fn new(f: F) -> Self {
        let domain = f.domain();
        Self { f, domain }
    }
}

impl<F: Interpolant<f64>> ParamCurve<DVec2> for Graph<F> {
    fn eval(&self, t: f64) -> DVec2 {
        DVec2::new(t, self.f.eval(t))
    }
    fn domain(&self) -> (f64, f64) {
        self.domain
    }
}

impl<F: Interpolant<f64>> ParamCurveDeriv<DVec2> for Graph<F> {
    fn deriv(&self, t: f64) -> DVec2 {
        DVec2::new(1.0, self.f.deriv(t))
    }
}

/// A curve given by closures: `eval` and an optional derivative.
pub struct FnCurve<F, D = fn(f64) -> DVec2> {
    eval: F,
    deriv: Option<D>,
    domain: (f64, f64),
}

impl<F> FnCurve<F> {
    /// A curve from its point function alone (enough for sampling, not for arc length).
    pub fn new(domain: (f64, f64), eval: F) -> Self {
        Self {
            eval,
            deriv: None,
            domain,
        }
    }
}

impl<F, D> FnCurve<F, D> {
    /// A curve from its point function and its derivative.
    pub fn with_deriv(domain: (f64, f64), eval: F, deriv: D) -> Self {
        Self {
            eval,
            deriv: Some(deriv),
            domain,
        }
    }
}

impl<V: Vector, F: Fn(f64) -> V, D> ParamCurve<V> for FnCurve<F, D> {
    fn eval(&self, t: f64) -> V {
        (self.eval)(t)
    }
    fn domain(&self) -> (f64, f64) {
        self.domain
    }
}

impl<V: Vector, F: Fn(f64) -> V, D: Fn(f64) -> V> ParamCurveDeriv<V> for FnCurve<F, D> {
    /// The given derivative, or a central difference with step `cbrt(ε)·max(1, |t|)` when none
    /// was given (truncation O(h²), rounding O(ε/h): both ~1e-11 relative).
    fn deriv(&self, t: f64) -> V {
        match &self.deriv {
            Some(d) => d(t),
            None => {
                let h = f64::EPSILON.cbrt() * t.abs().max(1.0);
                (self.eval)(t + h).minus((self.eval)(t - h)).scaled(0.5 / h)
            }
        }
    }
}

/// An interpolant of a parameter seen as a parametric curve: `Parametric(spline)` with a
/// `CubicSpline<DVec2>` through points `Pᵢ` at parameters `tᵢ` is the 2D spline curve. (A
/// wrapper rather than blanket impls, so that `eval` is never ambiguous between
/// [`Interpolant`] and [`ParamCurve`].)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parametric<I>(pub I);

impl<V: Vector, I: Interpolant<V>> ParamCurve<V> for Parametric<I> {
    fn eval(&self, t: f64) -> V {
        self.0.eval(t)
    }
    fn domain(&self) -> (f64, f64) {
        self.0.domain()
    }
}

impl<V: Vector, I: Interpolant<V>> ParamCurveDeriv<V> for Parametric<I> {
    fn deriv(&self, t: f64) -> V {
        self.0.deriv(t)
    }
}
