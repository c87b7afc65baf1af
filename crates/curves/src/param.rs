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
//! holds in the tests. The attainable accuracy is floored at [`attainable_accuracy`]`(L)`
//! (≈ 1.4e-14 relative) and the work at [`INTEGRATE_MAX_EVALS`] speed evaluations, so no
//! request runs for more than milliseconds.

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
    ///
    /// The attainable accuracy is [`attainable_accuracy`]`(L)` ≈ 1.4e-14·L: a finer request
    /// is raised to it (f64 rounding of the panel sums cannot do better). A speed that is
    /// NaN somewhere is [`CurveError::NonFiniteAt`]; a speed too noisy or too rough to reach
    /// the accuracy in [`INTEGRATE_MAX_EVALS`] evaluations is [`CurveError::NotConverged`],
    /// which carries the best estimate.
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
        integrate(&speed, t0, t1, accuracy)
    }

    /// The parameter `t` at which the length from the start of the domain equals `s`, with
    /// `|arclen(t₀, t) − s| < accuracy`. `s` is clamped to `[0, arclen]`. Safeguarded Newton:
    /// the step `(S(t) − s)/|C'(t)|` is taken when it stays inside the bracket, a bisection
    /// otherwise (zero speed, cusps). As for [`ParamCurveArclen::arclen_range`], an accuracy
    /// finer than `4·attainable_accuracy(L)` (L the whole length) is raised to it.
    fn inv_arclen(&self, s: f64, accuracy: f64) -> Result<f64> {
        if !s.is_finite() {
            return Err(CurveError::InvalidArgument("arc length must be finite"));
        }
        let (t0, t1) = self.domain();
        // Each length below is within accuracy/4; stopping at |S − s| ≤ accuracy/2 keeps the
        // true error under 3/4 of the accuracy.
        let total = self.arclen_range(t0, t1, 0.25 * accuracy)?;
        // Every partial length is at most the total, so its own floor is at most the
        // total's: a quarter of this accuracy is attainable for all of them.
        let accuracy = accuracy.max(4.0 * attainable_accuracy(total));
        let acc = 0.25 * accuracy;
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

/// One 8-point panel (the test reference for the quadrature inside [`integrate`]).
#[cfg(test)]
fn gauss_legendre(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    GL_X.iter()
        .zip(GL_W)
        .map(|(x, w)| w * f(mid + half * x))
        .sum::<f64>()
        * half
}

/// The accuracy floor of [`integrate`], in units of `ε·L̂` (L̂ = the first estimate of
/// `∫|f|`): rounding makes every panel estimate wrong by a few `ε` relative (8-term sums of
/// speeds themselves a few ulps off), so the refinement differences of a panel never drop
/// below ~10·ε of its value; 64 leaves a factor ≥ 4 between that noise and the share of the
/// accuracy a panel gets (its value × accuracy/(2L̂)).
pub const ACCURACY_FLOOR_ULPS: f64 = 64.0;

/// The evaluation budget of one [`integrate`] call (2¹⁸ integrand evaluations, 16 per
/// refinement step: ~16 000 panels, a few milliseconds for a curve's speed). The tests'
/// hardest attainable case (a cusp inside a panel, accuracy 1e-10) needs measured 928.
pub const INTEGRATE_MAX_EVALS: usize = 1 << 18;

/// The accuracy [`integrate`] can attain on an integral of magnitude `magnitude`:
/// `ACCURACY_FLOOR_ULPS·ε·|magnitude|`. Requests finer than this are raised to it.
pub fn attainable_accuracy(magnitude: f64) -> f64 {
    ACCURACY_FLOOR_ULPS * f64::EPSILON * magnitude.abs()
}

/// Adaptive Gauss–Legendre integration of `f` over `[a, b]` to absolute `accuracy`.
///
/// The accuracy actually aimed at is `max(accuracy, attainable_accuracy(L̂))`, with `L̂` the
/// first estimate of `∫|f|` (four 8-point panels): a finer request cannot be met in f64 and
/// used to recurse to the depth cap everywhere (minutes). Errors: [`CurveError::NonFiniteAt`]
/// when `f` returns NaN or ±∞ at a node, [`CurveError::NotConverged`] (carrying the best
/// estimate) when [`INTEGRATE_MAX_EVALS`] evaluations do not reach the accuracy — a noisy or
/// non-smooth integrand.
pub fn integrate(f: &dyn Fn(f64) -> f64, a: f64, b: f64, accuracy: f64) -> Result<f64> {
    integrate_with_budget(f, a, b, accuracy, INTEGRATE_MAX_EVALS)
}

/// One refinement job: a panel, its one-panel estimate, its share of the accuracy, the
/// depth left, and half its parent's refinement difference (its share of the error estimate
/// if the budget runs out before it is refined).
struct Panel {
    a: f64,
    b: f64,
    whole: f64,
    tol: f64,
    depth: u32,
    parent_diff: f64,
}

/// [`integrate`] with an explicit evaluation budget.
pub fn integrate_with_budget(
    f: &dyn Fn(f64) -> f64,
    a: f64,
    b: f64,
    accuracy: f64,
    max_evals: usize,
) -> Result<f64> {
    if a == b {
        return Ok(0.0);
    }
    // Cells, so that the quadrature closure and the loop below can both read them.
    let evals = core::cell::Cell::new(0usize);
    let bad = core::cell::Cell::new(None);
    let quad = |pa: f64, pb: f64| {
        evals.set(evals.get() + GL_X.len());
        let (mid, half) = (0.5 * (pa + pb), 0.5 * (pb - pa));
        GL_X.iter()
            .zip(GL_W)
            .map(|(x, w)| {
                let t = mid + half * x;
                let v = f(t);
                if !v.is_finite() && bad.get().is_none() {
                    bad.set(Some(t));
                }
                w * v
            })
            .sum::<f64>()
            * half
    };
    // Four initial panels so that a feature in the middle of the domain is not missed by a
    // single coarse estimate agreeing with itself by accident; half the accuracy is kept in
    // reserve for the heuristic error estimate.
    const PANELS: usize = 4;
    let mut stack: Vec<Panel> = Vec::with_capacity(64);
    let mut magnitude = 0.0;
    for k in 0..PANELS {
        let pa = a + (b - a) * (k as f64 / PANELS as f64);
        let pb = a + (b - a) * ((k + 1) as f64 / PANELS as f64);
        let whole = quad(pa, pb);
        magnitude += whole.abs();
        stack.push(Panel {
            a: pa,
            b: pb,
            whole,
            tol: 0.0,
            depth: 48,
            parent_diff: whole.abs(),
        });
    }
    if let Some(t) = bad.get() {
        return Err(CurveError::NonFiniteAt { t });
    }
    let tol = 0.5 * accuracy.max(attainable_accuracy(magnitude)) / PANELS as f64;
    for p in &mut stack {
        p.tol = tol;
    }
    let (mut sum, mut compensation) = (0.0, 0.0);
    while let Some(p) = stack.pop() {
        let m = 0.5 * (p.a + p.b);
        let (left, right) = (quad(p.a, m), quad(m, p.b));
        if let Some(t) = bad.get() {
            return Err(CurveError::NonFiniteAt { t });
        }
        let refined = left + right;
        let diff = (refined - p.whole).abs();
        if diff <= p.tol || p.depth == 0 || m <= p.a.min(p.b) || m >= p.a.max(p.b) {
            // Kahan summation: thousands of accepted panels must not add their own rounding
            // on top of the floor.
            let y = refined - compensation;
            let t = sum + y;
            compensation = (t - sum) - y;
            sum = t;
            continue;
        }
        if evals.get() >= max_evals {
            // Out of budget: the unresolved panels contribute their refined estimates and
            // their refinement differences as the error estimate.
            let rest: f64 = stack.iter().map(|q| q.whole).sum();
            let error_estimate = diff + stack.iter().map(|q| q.parent_diff).sum::<f64>();
            return Err(CurveError::NotConverged {
                estimate: sum + refined + rest,
                error_estimate,
                evaluations: evals.get(),
            });
        }
        let depth = p.depth - 1;
        stack.push(Panel {
            a: p.a,
            b: m,
            whole: left,
            tol: 0.5 * p.tol,
            depth,
            parent_diff: 0.5 * diff,
        });
        stack.push(Panel {
            a: m,
            b: p.b,
            whole: right,
            tol: 0.5 * p.tol,
            depth,
            parent_diff: 0.5 * diff,
        });
    }
    Ok(sum)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bezier::Bezier;
    use crate::implicit::{Circle, Segment};
    use crate::spline::CubicSpline;
    use glam::DVec3;

    /// Parabola y = x², x ∈ [0, a]: L(a) = (a/2)√(1 + 4a²) + asinh(2a)/4.
    fn parabola_length(a: f64) -> f64 {
        0.5 * a * (1.0 + 4.0 * a * a).sqrt() + 0.25 * (2.0 * a).asinh()
    }

    /// Semicubical parabola (t², t³), t ∈ [0, τ]: L = ((4 + 9τ²)^{3/2} − 8)/27, with a cusp
    /// (zero speed, |t|-shaped) at t = 0.
    fn cusp_length(tau: f64) -> f64 {
        ((4.0 + 9.0 * tau * tau).powf(1.5) - 8.0) / 27.0
    }

    fn cusp() -> FnCurve<impl Fn(f64) -> DVec2, impl Fn(f64) -> DVec2> {
        FnCurve::with_deriv(
            (-1.0, 1.0),
            |t: f64| DVec2::new(t * t, t * t * t),
            |t: f64| DVec2::new(2.0 * t, 3.0 * t * t),
        )
    }

    fn helix() -> FnCurve<impl Fn(f64) -> DVec3, impl Fn(f64) -> DVec3> {
        // Radius 2, pitch 0.5 per radian, two turns: L = 4π·√(4 + 0.25).
        FnCurve::with_deriv(
            (0.0, 4.0 * core::f64::consts::PI),
            |t: f64| DVec3::new(2.0 * t.cos(), 2.0 * t.sin(), 0.5 * t),
            |t: f64| DVec3::new(-2.0 * t.sin(), 2.0 * t.cos(), 0.5),
        )
    }

    #[test]
    fn gauss_legendre_is_exact_to_degree_15() {
        // ∫₀¹ x¹⁵ = 1/16 and ∫₋₁¹ x¹⁴ = 2/15 with one panel: exact up to rounding. The nodes
        // are rounded to ½ ulp (≤ 1.1e-16) and x¹⁵ amplifies a node error by its derivative
        // (≤ 15): ≤ 15·1.1e-16·Σw ≈ 2e-15, plus the 8-term sum's rounding.
        assert!((gauss_legendre(&|x| x.powi(15), 0.0, 1.0) - 1.0 / 16.0).abs() < 5e-15);
        assert!((gauss_legendre(&|x| x.powi(14), -1.0, 1.0) - 2.0 / 15.0).abs() < 1e-15);
    }

    #[test]
    fn arclen_error_is_below_accuracy_for_every_accuracy() {
        let circle = Circle {
            center: DVec2::new(1.0, -2.0),
            r: 3.0,
        };
        let a = 1.5;
        let parabola =
            Bezier::new(&[DVec2::ZERO, DVec2::new(0.5 * a, 0.0), DVec2::new(a, a * a)]).unwrap();
        let segment = Segment {
            p1: DVec3::new(1.0, 2.0, 3.0),
            p2: DVec3::new(-2.0, 6.0, 15.0),
        };
        for i in 1..=10 {
            let acc = 0.1f64.powi(i);
            let cases: [(&str, f64, f64); 5] = [
                (
                    "circle",
                    circle.arclen(acc).unwrap(),
                    core::f64::consts::TAU * 3.0,
                ),
                (
                    "parabola",
                    parabola.arclen(acc).unwrap(),
                    parabola_length(a),
                ),
                ("cusp", cusp().arclen(acc).unwrap(), 2.0 * cusp_length(1.0)),
                (
                    "helix",
                    helix().arclen(acc).unwrap(),
                    4.0 * core::f64::consts::PI * 4.25f64.sqrt(),
                ),
                ("segment", segment.arclen(acc).unwrap(), 13.0),
            ];
            for (name, got, exact) in cases {
                assert!(
                    (got - exact).abs() < acc,
                    "{name}, accuracy {acc:e}: error {:e}",
                    got - exact
                );
            }
        }
    }

    #[test]
    fn inv_arclen_error_is_below_accuracy_for_every_accuracy() {
        let a = 1.5;
        let parabola =
            Bezier::new(&[DVec2::ZERO, DVec2::new(0.5 * a, 0.0), DVec2::new(a, a * a)]).unwrap();
        let c = cusp();
        let total = parabola_length(a);
        for i in 1..=10 {
            let acc = 0.1f64.powi(i);
            for frac in [0.0, 0.1, 0.37, 0.5, 0.81, 1.0] {
                // Parabola: C(t) = (a t, a² t²), so the exact length to t is L(a t).
                let s = frac * total;
                let t = parabola.inv_arclen(s, acc).unwrap();
                let err = parabola_length(a * t) - s;
                assert!(
                    err.abs() < acc,
                    "parabola s = {s}, accuracy {acc:e}: {err:e}"
                );
                // Cusp: lengths measured from t = −1, through the zero-speed point.
                let half = cusp_length(1.0);
                let s = frac * 2.0 * half;
                let t = c.inv_arclen(s, acc).unwrap();
                let exact = if t < 0.0 {
                    half - cusp_length(-t)
                } else {
                    half + cusp_length(t)
                };
                assert!(
                    (exact - s).abs() < acc,
                    "cusp s = {s}, accuracy {acc:e}: {:e}",
                    exact - s
                );
            }
        }
    }

    #[test]
    fn arclen_of_spline_curves_and_graphs() {
        // A clamped spline through points of the unit circle, as a 2D curve: its length
        // converges to 2π like the spline, O(h⁴). Measured errors 1.3e-5 (n = 32) and 8.1e-7
        // (n = 64), ratio 16: assert the ratio within [12, 20] and the n = 64 error below the
        // position bound (5/384)h⁴ = 1.2e-6. The arc length itself is computed to 1e-11.
        let length_error = |n: usize| {
            let ts: Vec<f64> = (0..=n)
                .map(|k| core::f64::consts::TAU * k as f64 / n as f64)
                .collect();
            let pts: Vec<DVec2> = ts.iter().map(|&t| DVec2::new(t.cos(), t.sin())).collect();
            let s = CubicSpline::clamped(&ts, &pts, DVec2::Y, DVec2::Y).unwrap();
            (Parametric(s).arclen(1e-11).unwrap() - core::f64::consts::TAU).abs()
        };
        let (e32, e64) = (length_error(32), length_error(64));
        let h = core::f64::consts::TAU / 64.0;
        assert!(e64 < 5.0 / 384.0 * h.powi(4), "{e64:e}");
        assert!((12.0..20.0).contains(&(e32 / e64)), "{e32:e} / {e64:e}");
        // The graph of y = x² as an explicit function (a Hermite interpolant that reproduces it
        // exactly: cubic data with exact slopes).
        let xs = [0.0, 0.5, 1.5];
        let ys = [0.0, 0.25, 2.25];
        let ms = [0.0, 1.0, 3.0];
        let g = Graph::new(crate::hermite::CubicHermite::new(&xs, &ys, &ms).unwrap());
        assert!((g.arclen(1e-12).unwrap() - parabola_length(1.5)).abs() < 1e-12);
    }

    /// Ellipse perimeter by the Gauss–Kummer series π(a+b)·Σ C(½,n)²hⁿ, h = ((a−b)/(a+b))²:
    /// for b = a/2, h = 1/9 and 40 terms leave a remainder below 9⁻⁴⁰, far under rounding.
    fn ellipse_perimeter(a: f64, b: f64) -> f64 {
        let h = ((a - b) / (a + b)).powi(2);
        let (mut c, mut hn, mut sum) = (1.0f64, 1.0, 1.0);
        for n in 1..40 {
            c *= (0.5 - (n - 1) as f64) / n as f64;
            hn *= h;
            sum += c * c * hn;
        }
        core::f64::consts::PI * (a + b) * sum
    }

    /// The ellipse `(a cos t, b sin t)`, `t ∈ [0, 2π]`, counting its derivative evaluations.
    fn ellipse(
        a: f64,
        b: f64,
        count: &core::cell::Cell<usize>,
    ) -> FnCurve<impl Fn(f64) -> DVec2, impl Fn(f64) -> DVec2 + '_> {
        FnCurve::with_deriv(
            (0.0, core::f64::consts::TAU),
            move |t: f64| DVec2::new(a * t.cos(), b * t.sin()),
            move |t: f64| {
                count.set(count.get() + 1);
                DVec2::new(-a * t.sin(), b * t.cos())
            },
        )
    }

    /// A fixture value of `reference/arclen_reference.txt` (mpmath, 20 digits).
    fn mpmath_length(name: &str) -> f64 {
        include_str!("../reference/arclen_reference.txt")
            .lines()
            .find_map(|l| l.strip_prefix(name)?.trim().parse().ok())
            .unwrap()
    }

    #[test]
    fn arclen_non_constant_speed_error_is_below_accuracy() {
        // Speeds that vary, so the adaptive split is exercised: an ellipse (a/b = 2), the
        // semicubical parabola on [−1, 1.3] (its |t|-shaped cusp at t = 0 is not a panel
        // boundary: panels start at −1 + 2.3k/4 and halve from there, never landing on 0),
        // and two cubic Béziers next to a cusp (speed minima ~0.015 and ~1.5e-4 near t = ½),
        // against mpmath's 40-digit quadrature. Every reference is exact to ≤ 1e-15 relative,
        // far below the smallest accuracy swept (1e-10).
        let count = core::cell::Cell::new(0);
        let e = ellipse(3.0, 1.5, &count);
        let cusp = FnCurve::with_deriv(
            (-1.0, 1.3),
            |t: f64| DVec2::new(t * t, t * t * t),
            |t: f64| DVec2::new(2.0 * t, 3.0 * t * t),
        );
        let bez = |p2x: f64| {
            Bezier::new(&[
                DVec2::ZERO,
                DVec2::ONE,
                DVec2::new(p2x, 1.0),
                DVec2::new(1.0, 0.0),
            ])
            .unwrap()
        };
        let (near, sharp) = (bez(0.02), bez(0.0002));
        let mut splits = 0;
        for i in 1..=10 {
            let acc = 0.1f64.powi(i);
            count.set(0);
            let cases: [(&str, f64, f64); 4] = [
                (
                    "ellipse",
                    e.arclen(acc).unwrap(),
                    ellipse_perimeter(3.0, 1.5),
                ),
                (
                    "interior cusp",
                    cusp.arclen(acc).unwrap(),
                    cusp_length(1.0) + cusp_length(1.3),
                ),
                (
                    "near-cusp Bézier",
                    near.arclen(acc).unwrap(),
                    mpmath_length("bezier_near_cusp"),
                ),
                (
                    "sharp near-cusp Bézier",
                    sharp.arclen(acc).unwrap(),
                    mpmath_length("bezier_sharp_cusp"),
                ),
            ];
            // More than the 5 initial+first-refinement panel evaluations (4·8 + 4·16 = 96)
            // means the ellipse was split adaptively.
            splits += usize::from(count.get() > 96);
            for (name, got, exact) in cases {
                assert!(
                    (got - exact).abs() < acc,
                    "{name}, accuracy {acc:e}: error {:e}",
                    got - exact
                );
            }
        }
        // Measured: 96 evaluations (no split) down to 1e-6, 224 at 1e-7 … 1e-9, 352 at 1e-10.
        assert!(splits >= 4, "the ellipse was split at {splits} accuracies");
    }

    #[test]
    fn arclen_unattainable_accuracy_is_floored_and_bounded() {
        // The review's cases: an ellipse 1e10 × 5e9 asked for 1e-6 (140 s before the floor:
        // every panel recursed to depth 48) and a circle of radius 10 asked for 1e-14 (9.3 s).
        // Now the accuracy is raised to attainable_accuracy(L) and the work is counted.
        let count = core::cell::Cell::new(0);
        let (a, b) = (1e10, 5e9);
        let e = ellipse(a, b, &count);
        let exact = ellipse_perimeter(a, b);
        let got = e.arclen(1e-6).unwrap();
        assert!(
            (got - exact).abs() < attainable_accuracy(exact),
            "{:e} vs floor {:e}",
            got - exact,
            attainable_accuracy(exact)
        );
        assert!(
            count.get() <= INTEGRATE_MAX_EVALS,
            "{} evaluations",
            count.get()
        );
        let circle = Circle {
            center: DVec2::ZERO,
            r: 10.0,
        };
        let l = circle.arclen(1e-14).unwrap();
        assert!((l - 20.0 * core::f64::consts::PI).abs() < attainable_accuracy(l));
        // Inverse arc length at an unattainable accuracy: the same floor (×4) applies, and the
        // Newton iteration stops within it instead of bisecting 200 times at full cost.
        count.set(0);
        let unit = ellipse(1.0, 0.5, &count);
        let total = ellipse_perimeter(1.0, 0.5);
        let t = unit.inv_arclen(0.3 * total, 1e-16).unwrap();
        let back = unit.arclen_range(0.0, t, 1e-12).unwrap();
        assert!((back - 0.3 * total).abs() < 4.0 * attainable_accuracy(total) + 1e-12);
        // Measured 963 evaluations (the total plus a few Newton steps); 20 000 is a 20× margin
        // and still 10⁴ times less than one depth-48 recursion.
        assert!(count.get() <= 20_000, "{} evaluations", count.get());
    }

    #[test]
    fn arclen_reports_noise_and_nan() {
        // A speed with a 1e-6 relative wobble at frequency 1e9: no panel wider than ~1e-9 can
        // resolve it, so 1e-10 cannot be reached within the budget. The error carries the best
        // estimate, which is within the wobble's size (1e-6·L) of the length of the smooth
        // part.
        let noisy = FnCurve::with_deriv(
            (0.0, 1.0),
            |t: f64| DVec2::new(t, 0.0),
            |t: f64| DVec2::new(1.0 + 1e-6 * (1e9 * t).sin(), 0.0),
        );
        match noisy.arclen(1e-10) {
            Err(CurveError::NotConverged {
                estimate,
                evaluations,
                ..
            }) => {
                assert!((estimate - 1.0).abs() < 1e-6, "{estimate}");
                assert!(evaluations <= INTEGRATE_MAX_EVALS + 16);
            }
            other => panic!("{other:?}"),
        }
        // NaN speed past t = 0.7: reported, not recursed on (NaN never passes the acceptance
        // test, so it used to refine to the depth cap).
        let nan = FnCurve::with_deriv(
            (0.0, 1.0),
            |t: f64| DVec2::new(t, 0.0),
            |t: f64| {
                if t > 0.7 { DVec2::NAN } else { DVec2::X }
            },
        );
        assert!(matches!(
            nan.arclen(1e-3),
            Err(CurveError::NonFiniteAt { t }) if t > 0.7
        ));
    }

    #[test]
    fn arclen_rejects_bad_accuracy() {
        let s = Segment { p1: 0.0, p2: 1.0 };
        for acc in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(s.arclen(acc), Err(CurveError::InvalidArgument(_))));
        }
        assert!(s.inv_arclen(f64::NAN, 1e-3).is_err());
        // Out-of-range lengths clamp to the ends.
        assert_eq!(s.inv_arclen(-1.0, 1e-3).unwrap(), 0.0);
        assert_eq!(s.inv_arclen(5.0, 1e-3).unwrap(), 1.0);
    }

    #[test]
    fn numeric_derivative_of_fn_curve_is_accurate() {
        // Central differences with h = cbrt(ε)·max(1,|t|) ≈ 6e-6: truncation h²/6·|C'''| ≤
        // 6e-12·8 and rounding ε|C|/h ≈ 4e-11·2: 1e-9 is safe.
        let c = FnCurve::new((0.0, 3.0), |t: f64| {
            DVec2::new(2.0 * t.cos(), 2.0 * t.sin())
        });
        for k in 0..=30 {
            let t = 0.1 * k as f64;
            let d = ParamCurveDeriv::deriv(&c, t);
            assert!((d - DVec2::new(-2.0 * t.sin(), 2.0 * t.cos())).length() < 1e-9);
        }
    }
}
