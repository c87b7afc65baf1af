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

/// The course's kernel `f_X(x)`: `¼(x+2)³` on `[−2, −1]`, `¼(3|x|³ − 6x² + 4)` on `[−1, 1]`,
/// `¼(2−x)³` on `[1, 2]`, 0 elsewhere. Equal to `1.5 · bspline_kernel(x)`.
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
/// Parameters outside the domain clamp to its ends; NaN gives NaN in every component.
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
        // NaN would land in piece 1 with every kernel weight 0 (NaN fails each range test):
        // the zero vector, a plausible-looking point. Propagate it instead.
        if t.is_nan() {
            return V::zero().scaled(f64::NAN);
        }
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
        s[n - 1] = d[n - 1].div_by(b[n - 1]);
        for i in (0..n - 1).rev() {
            s[i] = d[i].plus_scaled(s[i + 1], -c[i]).div_by(b[i]);
        }
        Ok(Self {
            hermite: CubicHermite::checked(xs, ys, s)?,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{assert_close, load};
    use glam::DVec2;

    /// Max |S − f| over 64 samples per piece on a uniform grid of `n` pieces over [a, b], and
    /// the same restricted to the first piece.
    fn errors(
        s: &CubicSpline<f64>,
        f: impl Fn(f64) -> f64,
        a: f64,
        b: f64,
        n: usize,
    ) -> (f64, f64) {
        let h = (b - a) / n as f64;
        let (mut all, mut first) = (0.0f64, 0.0f64);
        for k in 0..=64 * n {
            let x = a + h * k as f64 / 64.0;
            let e = (s.eval(x) - f(x)).abs();
            all = all.max(e);
            if k <= 64 {
                first = first.max(e);
            }
        }
        (all, first)
    }

    fn uniform(a: f64, b: f64, n: usize) -> Vec<f64> {
        crate::poly::equispaced(n, a, b)
    }

    #[test]
    fn cubic_spline_matches_scipy() {
        let r = load();
        let (xs, ys) = (r.data("A", "x"), r.data("A", "y"));
        let cases = [
            ("natural_A", CubicSpline::natural(xs, ys).unwrap()),
            (
                "clamped0_A",
                CubicSpline::clamped(xs, ys, 0.0, 0.0).unwrap(),
            ),
            (
                "clamped_A",
                CubicSpline::clamped(xs, ys, 0.5, -1.25).unwrap(),
            ),
        ];
        for (case, s) in cases {
            for &(x, y, dy) in r.evals(case) {
                assert_close(case, x, s.eval(x), y);
                assert_close(case, x, s.deriv(x), dy);
            }
        }
    }

    #[test]
    fn cubic_spline_reproduces_nodes_and_end_conditions() {
        let xs = [0.0, 0.4, 1.0, 1.1, 2.5];
        let ys: [f64; 5] = [1.0, -1.0, 0.5, 0.7, 3.0];
        let n = CubicSpline::natural(&xs, &ys).unwrap();
        let c = CubicSpline::clamped(&xs, &ys, 2.0, -3.0).unwrap();
        for (x, y) in xs.iter().zip(ys) {
            // At a node t is exactly 0 (1 at the last) and the Hermite basis is exactly a unit
            // vector: the data come back bit for bit.
            assert_eq!(n.eval(*x), y);
            assert_eq!(c.eval(*x), y);
        }
        // S'' vanishes at the natural ends; the clamped slopes are the given ones. The second
        // derivative combines values O(1) with weights O(1/h²) = O(100): rounding ~1e-13.
        assert!(n.deriv2(0.0).abs() < 1e-12);
        assert!(n.deriv2(2.5).abs() < 1e-12);
        assert_eq!(c.deriv(0.0), 2.0);
        assert!((c.deriv(2.5) + 3.0).abs() < 1e-14);
        // C² at interior nodes: the left piece at its end (one ulp before the node) and the
        // right piece at its start agree. Second derivatives weigh values O(1) by 6/h² ≤ 600
        // (h ≥ 0.1), so rounding is ~1e-13: 1e-11.
        for &x in &xs[1..4] {
            let before = f64::from_bits(x.to_bits() - 1);
            let (left, right) = (n.deriv2(before), n.deriv2(x));
            assert!((left - right).abs() < 1e-11, "node {x}: {left} vs {right}");
        }
    }

    #[test]
    fn cubic_spline_clamped_error_is_fourth_order() {
        // f = sin on [0, 3] with exact end slopes: ‖f⁗‖∞ = 1, so the Hall–Meyer bound is
        // (5/384)h⁴, and the error divides by ≈ 16 per halving.
        let (a, b) = (0.0, 3.0);
        let mut prev: Option<f64> = None;
        for n in [8, 16, 32, 64, 128] {
            let xs = uniform(a, b, n);
            let ys: Vec<f64> = xs.iter().map(|x| x.sin()).collect();
            let s = CubicSpline::clamped(&xs, &ys, a.cos(), b.cos()).unwrap();
            let (e, _) = errors(&s, f64::sin, a, b, n);
            let h = (b - a) / n as f64;
            assert!(e <= 5.0 / 384.0 * h.powi(4), "n = {n}: {e:e}");
            if let Some(p) = prev {
                let ratio: f64 = p / e;
                // Measured ratios 16.35, 16.11, 16.02, 16.01 (n = 16 … 128); errors 3.2e-6 at
                // n = 16 down to 7.9e-10 at n = 128, against bounds 2.6e-5 … 6.2e-9.
                assert!((14.0..18.0).contains(&ratio), "n = {n}: ratio {ratio}");
            }
            prev = Some(e);
        }
    }

    #[test]
    fn cubic_spline_natural_ends_are_second_order() {
        // f = exp on [0, 1]: f''(0) = 1 ≠ 0, which the natural condition S''(0) = 0 gets
        // wrong; the error on the end piece then falls like h² (÷4 per halving).
        let (a, b) = (0.0, 1.0);
        let mut prev: Option<f64> = None;
        for n in [8, 16, 32, 64, 128] {
            let xs = uniform(a, b, n);
            let ys: Vec<f64> = xs.iter().map(|x| x.exp()).collect();
            let s = CubicSpline::natural(&xs, &ys).unwrap();
            let (_, first) = errors(&s, f64::exp, a, b, n);
            if let Some(p) = prev {
                let order = (p / first).log2();
                // Measured orders 1.997, 1.9994, 1.9999, 2.0000 (end-piece errors 1.9e-4 at
                // n = 16 to 3.0e-6 at n = 128; the whole-range error is the other end's).
                assert!((1.8..2.2).contains(&order), "n = {n}: order {order}");
            }
            prev = Some(first);
        }
    }

    #[test]
    fn cubic_spline_interpolates_points_componentwise() {
        // A 2D spline curve is two scalar splines, bit for bit.
        let ts = [0.0, 1.0, 2.0, 3.5];
        let pts = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 2.0),
            DVec2::new(3.0, 1.0),
            DVec2::new(4.0, -1.0),
        ];
        let s = CubicSpline::natural(&ts, &pts).unwrap();
        let sx = CubicSpline::natural(&ts, &pts.map(|p| p.x)).unwrap();
        let sy = CubicSpline::natural(&ts, &pts.map(|p| p.y)).unwrap();
        for t in [0.3, 1.7, 3.2] {
            assert_eq!(s.eval(t), DVec2::new(sx.eval(t), sy.eval(t)));
        }
    }

    #[test]
    fn cubic_spline_rejects_bad_input() {
        assert!(matches!(
            CubicSpline::natural(&[1.0], &[1.0]),
            Err(CurveError::TooFewPoints { needed: 2, .. })
        ));
        assert!(matches!(
            CubicSpline::natural(&[0.0, 2.0, 1.0], &[1.0, 2.0, 3.0]),
            Err(CurveError::NotSorted { index: 2, .. })
        ));
        assert!(matches!(
            CubicSpline::clamped(&[0.0, 1.0], &[1.0, 2.0], f64::NAN, 0.0),
            Err(CurveError::InvalidArgument(_))
        ));
        assert!(matches!(
            CubicSpline::natural(&[0.0, f64::INFINITY], &[1.0, 2.0]),
            Err(CurveError::NonFiniteX { index: 1 })
        ));
        // Two points: the natural spline is the line.
        let s = CubicSpline::natural(&[0.0, 2.0], &[1.0f64, 5.0]).unwrap();
        assert!((s.eval(0.5) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn kernels_match_the_course_and_partition_unity() {
        // The course's values: f_X(0) = 1, f_X(±1) = ¼, f_X(±2) = 0, and f_X = (3/2)·B₃.
        assert_eq!(course_kernel(0.0), 1.0);
        assert_eq!(course_kernel(1.0), 0.25);
        assert_eq!(course_kernel(-1.0), 0.25);
        assert_eq!(course_kernel(2.0), 0.0);
        for k in 0..=40 {
            let x = -2.0 + 0.1 * k as f64;
            // The course's printed pieces, evaluated as printed.
            let printed = if x <= -1.0 {
                0.25 * (x + 2.0).powi(3)
            } else if x <= 1.0 {
                0.25 * (3.0 * x.abs().powi(3) - 6.0 * x * x + 4.0)
            } else {
                0.25 * (2.0 - x).powi(3)
            };
            // Both are a few roundings of values ≤ 1: 1e-15.
            assert!((course_kernel(x) - printed).abs() < 1e-15, "{x}");
            // Σₖ B₃(x − k) = 1 (four terms, each ≤ 2/3): rounding ≤ 4 ulp.
            let sum: f64 = (-3..=3).map(|k| bspline_kernel(x - k as f64)).sum();
            assert!((sum - 1.0).abs() < 1e-15, "{x}: {sum}");
            // The derivative against a central difference (h = 1e-6: truncation
            // h²/6·|B₃'''| ≤ 2e-13, rounding ε/h ≈ 2e-10).
            let h = 1e-6;
            let fd = (bspline_kernel(x + h) - bspline_kernel(x - h)) / (2.0 * h);
            assert!((bspline_kernel_deriv(x) - fd).abs() < 1e-9, "{x}");
        }
    }

    #[test]
    fn uniform_bspline_propagates_nan() {
        // eval(NaN) used to be the zero vector (every kernel weight 0), not NaN.
        let pts: Vec<DVec2> = (1..=5).map(|k| DVec2::splat(k as f64)).collect();
        let c = UniformBSpline::new(&pts).unwrap();
        assert!(c.eval(f64::NAN).is_nan());
        assert!(ParamCurveDeriv::deriv(&c, f64::NAN).is_nan());
        // Infinite parameters clamp to the ends, as documented.
        assert_eq!(c.eval(f64::INFINITY), c.eval(3.0));
    }

    #[test]
    fn uniform_bspline_reproduces_lines_and_stays_in_hull() {
        // Collinear, equally spaced control points Pᵢ = (i, 2i + 1) give C(t) = (t, 2t + 1):
        // B-splines reproduce affine functions. Values ≤ 20: rounding ≤ 1e-14.
        let pts: Vec<DVec2> = (0..8)
            .map(|i| DVec2::new(i as f64, 2.0 * i as f64 + 1.0))
            .collect();
        let c = UniformBSpline::new(&pts).unwrap();
        assert_eq!(ParamCurve::domain(&c), (1.0, 6.0));
        for k in 0..=50 {
            let t = 1.0 + 0.1 * k as f64;
            let p = c.eval(t);
            assert!((p - DVec2::new(t, 2.0 * t + 1.0)).length() < 1e-14, "{t}");
            assert!((c.deriv(t) - DVec2::new(1.0, 2.0)).length() < 1e-14);
        }
        let zig: [f64; 5] = [0.0, 1.0, 0.0, 1.0, 0.0];
        let z = UniformBSpline::new(&zig).unwrap();
        for k in 0..=20 {
            let v = z.eval(1.0 + 0.1 * k as f64);
            assert!((0.0..=1.0).contains(&v));
        }
        assert!(UniformBSpline::new(&[0.0, 1.0, 2.0]).is_err());
    }
}
