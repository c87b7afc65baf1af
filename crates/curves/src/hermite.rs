//! Cubic Hermite interpolation, "LA BASE CUBIQUE HERMITE": on each piece two positions and two
//! tangents, `C(t) = P₀h₀₀(t) + P₁h₀₁(t) + T₀h₁₀(t) + T₁h₁₁(t)` with the course's basis
//!
//! ```text
//! h₀₀(t) = t²(2t − 3) + 1    h₀₁(t) = −t²(2t − 3)
//! h₁₀(t) = t(t − 1)²         h₁₁(t) = t²(t − 1)
//! ```
//!
//! On a piece `[xᵢ, xᵢ₊₁]` of width `h`, `t = (x − xᵢ)/h` and the tangents (derivatives with
//! respect to x) are multiplied by `h`. Tangents are given ([`CubicHermite::new`], scipy's
//! `CubicHermiteSpline`) or chosen: Catmull–Rom, finite differences, monotone (scipy's PCHIP
//! or the original Fritsch–Carlson algorithm).

use crate::interp::{Interpolant, piece, validate};
use crate::{CurveError, Result, Vector};

/// The four Hermite basis functions `[h₀₀, h₀₁, h₁₀, h₁₁]` at `t`.
pub fn hermite_basis(t: f64) -> [f64; 4] {
    let t2 = t * t;
    let a = t2 * (2.0 * t - 3.0);
    [a + 1.0, -a, t * (t - 1.0) * (t - 1.0), t2 * (t - 1.0)]
}

/// The derivatives `d/dt` of the four basis functions at `t`.
pub fn hermite_basis_deriv(t: f64) -> [f64; 4] {
    let a = 6.0 * t * (t - 1.0);
    [a, -a, (t - 1.0) * (3.0 * t - 1.0), t * (3.0 * t - 2.0)]
}

/// The second derivatives `d²/dt²` of the four basis functions at `t`.
pub fn hermite_basis_deriv2(t: f64) -> [f64; 4] {
    let a = 12.0 * t - 6.0;
    [a, -a, 6.0 * t - 4.0, 6.0 * t - 2.0]
}

/// A piecewise cubic Hermite interpolant: C¹, through every `(xᵢ, yᵢ)` with slope `mᵢ`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicHermite<V> {
    xs: Vec<f64>,
    ys: Vec<V>,
    slopes: Vec<V>,
}

impl<V: Vector> CubicHermite<V> {
    /// The interpolant with the given slopes `dy/dx` at the nodes (scipy's
    /// `CubicHermiteSpline`). Needs at least two points.
    pub fn new(xs: &[f64], ys: &[V], slopes: &[V]) -> Result<Self> {
        validate(xs, ys, "cubic Hermite interpolation", 2)?;
        if slopes.len() != xs.len() {
            return Err(CurveError::LengthMismatch {
                xs: xs.len(),
                ys: slopes.len(),
            });
        }
        if let Some(index) = slopes.iter().position(|m| !m.is_finite_value()) {
            return Err(CurveError::NonFiniteValue { index });
        }
        Ok(Self::from_parts(xs.to_vec(), ys.to_vec(), slopes.to_vec()))
    }

    /// Builds from validated parts (used by the tangent rules and the splines).
    pub(crate) fn from_parts(xs: Vec<f64>, ys: Vec<V>, slopes: Vec<V>) -> Self {
        Self { xs, ys, slopes }
    }

    /// Builds from validated data and computed slopes, refusing slopes that overflowed.
    pub(crate) fn checked(xs: &[f64], ys: &[V], slopes: Vec<V>) -> Result<Self> {
        if slopes.iter().any(|m| !m.is_finite_value()) {
            return Err(CurveError::Overflow("slopes"));
        }
        Ok(Self::from_parts(xs.to_vec(), ys.to_vec(), slopes))
    }

    /// Catmull–Rom tangents: `mᵢ = (yᵢ₊₁ − yᵢ₋₁)/(xᵢ₊₁ − xᵢ₋₁)` inside (the classic
    /// `(Pᵢ₊₁ − Pᵢ₋₁)/2` for unit spacing), and at each end the slope of the parabola through
    /// the three end points. Both are second-order accurate on uniform grids, so the interpolant
    /// is O(h³); one-sided end slopes `δ₀` would make the end pieces O(h²). Two points: a line.
    pub fn catmull_rom(xs: &[f64], ys: &[V]) -> Result<Self> {
        validate(xs, ys, "Catmull-Rom interpolation", 2)?;
        let n = xs.len();
        let delta = secants(xs, ys);
        let mut m = vec![V::zero(); n];
        if n == 2 {
            m = vec![delta[0]; 2];
        } else {
            for i in 1..n - 1 {
                m[i] = ys[i + 1].minus(ys[i - 1]).div_by(xs[i + 1] - xs[i - 1]);
            }
            // Newton form of the end parabolas: p'(x₀) = δ₀ − c·h₀, p'(xₙ) = δₙ₋₁ + c·hₙ₋₁ with
            // c the second divided difference.
            let (h0, h1) = (xs[1] - xs[0], xs[2] - xs[1]);
            let c0 = delta[1].minus(delta[0]).div_by(h0 + h1);
            m[0] = delta[0].plus_scaled(c0, -h0);
            let (ha, hb) = (xs[n - 2] - xs[n - 3], xs[n - 1] - xs[n - 2]);
            let c1 = delta[n - 2].minus(delta[n - 3]).div_by(ha + hb);
            m[n - 1] = delta[n - 2].plus_scaled(c1, hb);
        }
        Self::checked(xs, ys, m)
    }

    /// Finite-difference tangents: the mean of the two adjacent secant slopes inside,
    /// `mᵢ = (δᵢ₋₁ + δᵢ)/2`, and the one-sided secant at the ends.
    pub fn finite_difference(xs: &[f64], ys: &[V]) -> Result<Self> {
        validate(xs, ys, "finite-difference Hermite interpolation", 2)?;
        let n = xs.len();
        let delta = secants(xs, ys);
        let mut m = vec![V::zero(); n];
        m[0] = delta[0];
        m[n - 1] = delta[n - 2];
        for i in 1..n - 1 {
            m[i] = delta[i - 1].lerp(delta[i], 0.5);
        }
        Self::checked(xs, ys, m)
    }

    /// The nodes.
    pub fn nodes(&self) -> &[f64] {
        &self.xs
    }

    /// The slopes `dy/dx` at the nodes.
    pub fn slopes(&self) -> &[V] {
        &self.slopes
    }

    /// The second derivative at `x` (discontinuous at the nodes in general; the right piece's).
    pub fn deriv2(&self, x: f64) -> V {
        let i = piece(&self.xs, x);
        let h = self.xs[i + 1] - self.xs[i];
        let b = hermite_basis_deriv2((x - self.xs[i]) / h);
        self.combine(i, b, h).div_by(h).div_by(h)
    }

    fn combine(&self, i: usize, b: [f64; 4], h: f64) -> V {
        self.ys[i]
            .scaled(b[0])
            .plus_scaled(self.ys[i + 1], b[1])
            .plus_scaled(self.slopes[i], b[2] * h)
            .plus_scaled(self.slopes[i + 1], b[3] * h)
    }
}

impl CubicHermite<f64> {
    /// Monotone piecewise cubic interpolation exactly as scipy's `PchipInterpolator`
    /// (Fritsch & Butland 1984, the SLATEC PCHIM family): interior slopes are the weighted
    /// harmonic mean of the adjacent secants, `0` where they differ in sign or vanish; end
    /// slopes from a one-sided three-point formula, limited to preserve shape (Moler,
    /// *Numerical Computing with MATLAB* §3.6). Monotone data give a monotone interpolant.
    pub fn pchip(xs: &[f64], ys: &[f64]) -> Result<Self> {
        validate(xs, ys, "PCHIP interpolation", 2)?;
        let n = xs.len();
        let h: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
        let delta = secants(xs, ys);
        if n == 2 {
            // A line: its slope can overflow too (a rise of 1 over a subnormal gap).
            return Self::checked(xs, ys, vec![delta[0]; 2]);
        }
        let mut m = vec![0.0; n];
        for k in 1..n - 1 {
            let (d0, d1) = (delta[k - 1], delta[k]);
            if sign(d0) != sign(d1) || d0 == 0.0 || d1 == 0.0 {
                m[k] = 0.0;
            } else {
                let w1 = 2.0 * h[k] + h[k - 1];
                let w2 = h[k] + 2.0 * h[k - 1];
                m[k] = 1.0 / ((w1 / d0 + w2 / d1) / (w1 + w2));
            }
        }
        m[0] = pchip_end(h[0], h[1], delta[0], delta[1]);
        m[n - 1] = pchip_end(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
        Self::checked(xs, ys, m)
    }

    /// Monotone interpolation by the original Fritsch & Carlson (1980) algorithm: start from
    /// finite-difference tangents, zero them at local extrema and flat pieces, then scale each
    /// piece's pair `(α, β) = (mᵢ, mᵢ₊₁)/δᵢ` back onto the circle α² + β² ≤ 9, a sufficient
    /// condition for monotonicity.
    pub fn fritsch_carlson(xs: &[f64], ys: &[f64]) -> Result<Self> {
        validate(xs, ys, "Fritsch-Carlson interpolation", 2)?;
        let n = xs.len();
        let delta = secants(xs, ys);
        let mut m = vec![0.0; n];
        m[0] = delta[0];
        m[n - 1] = delta[n - 2];
        for i in 1..n - 1 {
            m[i] = if delta[i - 1] * delta[i] <= 0.0 {
                0.0
            } else {
                0.5 * (delta[i - 1] + delta[i])
            };
        }
        for i in 0..n - 1 {
            if delta[i] == 0.0 {
                m[i] = 0.0;
                m[i + 1] = 0.0;
                continue;
            }
            let (a, b) = (m[i] / delta[i], m[i + 1] / delta[i]);
            // A tangent against the secant's direction cannot stay monotone: flatten it.
            if a < 0.0 {
                m[i] = 0.0;
            }
            if b < 0.0 {
                m[i + 1] = 0.0;
            }
            let (a, b) = (a.max(0.0), b.max(0.0));
            let r2 = a * a + b * b;
            if r2 > 9.0 {
                let tau = 3.0 / r2.sqrt();
                m[i] = tau * a * delta[i];
                m[i + 1] = tau * b * delta[i];
            }
        }
        Self::checked(xs, ys, m)
    }
}

/// scipy's `PchipInterpolator._edge_case`: the one-sided three-point slope, zeroed when it
/// points against the first secant, limited to 3δ when the secants change sign.
fn pchip_end(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if sign(d) != sign(m0) {
        0.0
    } else if sign(m0) != sign(m1) && d.abs() > 3.0 * m0.abs() {
        3.0 * m0
    } else {
        d
    }
}

/// numpy's `sign`: −1, 0 or 1 (`f64::signum` maps ±0 to ±1, which would break the PCHIP
/// tests that compare signs).
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The secant slopes `δᵢ = (yᵢ₊₁ − yᵢ)/(xᵢ₊₁ − xᵢ)`.
pub(crate) fn secants<V: Vector>(xs: &[f64], ys: &[V]) -> Vec<V> {
    (0..xs.len() - 1)
        .map(|i| ys[i + 1].minus(ys[i]).div_by(xs[i + 1] - xs[i]))
        .collect()
}

impl<V: Vector> Interpolant<V> for CubicHermite<V> {
    fn eval(&self, x: f64) -> V {
        let i = piece(&self.xs, x);
        let h = self.xs[i + 1] - self.xs[i];
        let t = (x - self.xs[i]) / h;
        // At a node t is exactly 0 (or 1 at the last node) and the basis is exactly (1,0,0,0)
        // (or (0,1,0,0)), so the data are reproduced bit for bit.
        self.combine(i, hermite_basis(t), h)
    }

    fn deriv(&self, x: f64) -> V {
        let i = piece(&self.xs, x);
        let h = self.xs[i + 1] - self.xs[i];
        let b = hermite_basis_deriv((x - self.xs[i]) / h);
        self.combine(i, b, h).div_by(h)
    }

    fn domain(&self) -> (f64, f64) {
        (self.xs[0], self.xs[self.xs.len() - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{assert_close, load};
    use glam::DVec3;

    #[test]
    fn hermite_basis_meets_its_constraints() {
        // The course's requirements C(0) = P₀, C(1) = P₁, C'(0) = T₀, C'(1) = T₁ are the
        // identity matrix of basis values and derivatives at the ends, exactly.
        assert_eq!(hermite_basis(0.0), [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(hermite_basis(1.0), [0.0, 1.0, 0.0, 0.0]);
        assert_eq!(hermite_basis_deriv(0.0), [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(hermite_basis_deriv(1.0), [0.0, 0.0, 0.0, 1.0]);
        for k in 0..=10 {
            let t = 0.1 * k as f64;
            let b = hermite_basis(t);
            // h₀₀ + h₀₁ = 1 (positions form an affine combination): rounding ≤ 2 ulp.
            assert!((b[0] + b[1] - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn hermite_reproduces_cubics_exactly() {
        // With exact slopes the Hermite interpolant of a cubic is the cubic. Values ≤ ~40 on
        // [-2, 3]: a dozen roundings, ≤ 1e-13.
        let f = |x: f64| 0.5 * x * x * x - 2.0 * x * x + x - 3.0;
        let df = |x: f64| 1.5 * x * x - 4.0 * x + 1.0;
        let xs = [-2.0, -0.5, 0.1, 1.7, 3.0];
        let ys: Vec<f64> = xs.iter().map(|&x| f(x)).collect();
        let ms: Vec<f64> = xs.iter().map(|&x| df(x)).collect();
        let h = CubicHermite::new(&xs, &ys, &ms).unwrap();
        for k in 0..=100 {
            let x = -2.0 + 0.05 * k as f64;
            assert!((h.eval(x) - f(x)).abs() < 1e-13, "{x}");
            assert!((h.deriv(x) - df(x)).abs() < 1e-13, "{x}");
        }
    }

    #[test]
    fn hermite_and_pchip_match_scipy() {
        let r = load();
        let (xs, ys, ds) = (r.data("A", "x"), r.data("A", "y"), r.data("A", "dydx"));
        let cases = [
            ("hermite_A", CubicHermite::new(xs, ys, ds).unwrap()),
            ("pchip_A", CubicHermite::pchip(xs, ys).unwrap()),
            (
                "pchip_B",
                CubicHermite::pchip(r.data("B", "x"), r.data("B", "y")).unwrap(),
            ),
        ];
        for (case, h) in cases {
            for &(x, y, dy) in r.evals(case) {
                assert_close(case, x, h.eval(x), y);
                assert_close(case, x, h.deriv(x), dy);
            }
        }
    }

    /// The largest drop `max(prev − next)` between consecutive samples (≤ 0 when the sampled
    /// interpolant never decreases).
    fn largest_drop(h: &CubicHermite<f64>) -> f64 {
        let (a, b) = h.domain();
        let mut prev = h.eval(a);
        (1..=4000)
            .map(|k| {
                let v = h.eval(a + (b - a) * k as f64 / 4000.0);
                let drop = prev - v;
                prev = v;
                drop
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn monotone_tangents_keep_monotone_data_monotone() {
        let r = load();
        let (xs, ys) = (r.data("B", "x"), r.data("B", "y"));
        // On the flat run the cubic is y = 0.1 evaluated through four basis terms: rounding can
        // wobble it by a few ulp of 8 (the largest value), ≤ 1e-14.
        assert!(largest_drop(&CubicHermite::pchip(xs, ys).unwrap()) < 1e-14);
        assert!(largest_drop(&CubicHermite::fritsch_carlson(xs, ys).unwrap()) < 1e-14);
        // The reason they exist: Catmull–Rom overshoots on the same data, by far more than
        // rounding (measured drop: 8.6e-4, ten orders of magnitude above it).
        let cr = largest_drop(&CubicHermite::catmull_rom(xs, ys).unwrap());
        assert!(cr > 1e-4, "{cr}");
    }

    #[test]
    fn catmull_rom_is_third_order() {
        // sin on [0, 3], uniform grid: max error ÷ ≈ 8 per halving.
        let mut prev: Option<f64> = None;
        for n in [16, 32, 64, 128, 256] {
            let xs = crate::poly::equispaced(n, 0.0, 3.0);
            let ys: Vec<f64> = xs.iter().map(|x| x.sin()).collect();
            let h = CubicHermite::catmull_rom(&xs, &ys).unwrap();
            let e = (0..=32 * n)
                .map(|k| {
                    let x = 3.0 * k as f64 / (32 * n) as f64;
                    (h.eval(x) - x.sin()).abs()
                })
                .fold(0.0, f64::max);
            if let Some(p) = prev {
                let order = (p / e).log2();
                // Measured orders 2.984, 2.996, 2.999, 3.000 (e = 5.3e-5 at n = 32 down to
                // 1.0e-7 at n = 256).
                assert!((2.8..3.2).contains(&order), "n = {n}: order {order}");
            }
            prev = Some(e);
        }
    }

    #[test]
    fn tangent_rules_reproduce_nodes_for_vectors() {
        // Colours as [f64; 3] and points as DVec3 go through the same code.
        let xs = [0.0, 0.25, 0.6, 1.0];
        let cols = [
            [1.0, 0.0, 0.0],
            [0.5, 0.5, 0.0],
            [0.0, 1.0, 0.2],
            [0.0, 0.0, 1.0],
        ];
        let pts = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::ONE];
        for h in [
            CubicHermite::catmull_rom(&xs, &cols).unwrap(),
            CubicHermite::finite_difference(&xs, &cols).unwrap(),
        ] {
            for (x, c) in xs.iter().zip(cols) {
                assert_eq!(h.eval(*x), c);
            }
        }
        let h = CubicHermite::catmull_rom(&xs, &pts).unwrap();
        for (x, p) in xs.iter().zip(pts) {
            assert_eq!(h.eval(*x), p);
        }
        // Uniform spacing: Catmull–Rom's interior tangent is the classic (Pᵢ₊₁ − Pᵢ₋₁)/2.
        let u = [0.0, 1.0, 2.0, 3.0];
        let h = CubicHermite::catmull_rom(&u, &pts).unwrap();
        assert_eq!(h.slopes()[1], (pts[2] - pts[0]) * 0.5);
    }

    #[test]
    fn hermite_rejects_bad_input() {
        assert!(matches!(
            CubicHermite::new(&[0.0, 1.0], &[0.0, 1.0], &[0.0]),
            Err(CurveError::LengthMismatch { .. })
        ));
        assert!(matches!(
            CubicHermite::new(&[0.0, 1.0], &[0.0, 1.0], &[0.0, f64::NAN]),
            Err(CurveError::NonFiniteValue { index: 1 })
        ));
        assert!(matches!(
            CubicHermite::pchip(&[0.0], &[0.0]),
            Err(CurveError::TooFewPoints { .. })
        ));
        assert!(matches!(
            CubicHermite::catmull_rom(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]),
            Err(CurveError::Duplicate { index: 2, .. })
        ));
        // Two points a subnormal gap apart: the line's slope 1/5e-324 overflows and is
        // refused like the general case (it used to give slopes [inf, inf], eval(0) = NaN).
        assert_eq!(
            CubicHermite::pchip(&[0.0, 5e-324], &[0.0, 1.0]),
            Err(CurveError::Overflow("slopes"))
        );
        // Two points: every rule gives the line.
        let p = CubicHermite::pchip(&[0.0, 2.0], &[1.0, 5.0]).unwrap();
        assert!((p.eval(1.0) - 3.0).abs() < 1e-15);
    }
}
