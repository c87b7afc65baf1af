//! Lines, circles and planes in the course's three forms, "LES LIGNES ET LES COURBES":
//!
//! - explicit, a coordinate as a function of the others: `y = mx + b`, `y = ±√(r² − x²)`;
//! - parametric, every coordinate a function of a parameter: `x(t) = x₁ + t(x₂ − x₁)`,
//!   `(r cos θ, r sin θ)`;
//! - implicit, the zeros of a function: `Ax + By + C = 0`, `(x − Cₓ)² + (y − C_y)² − r² = 0`,
//!   `Ax + By + Cz + D = 0`, and an arbitrary `F(x, y[, z]) = 0` whose gradient is the normal,
//!   `n = ∇F`. The sign of F divides space ("Diviser l'espace"): [`Side`].

use crate::param::{ParamCurve, ParamCurveDeriv};
use crate::{CurveError, Result, Vector};
use glam::{DVec2, DVec3};

/// Where a point lies with respect to an implicit curve or surface: the sign of `F`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// `F < 0`.
    Negative,
    /// `F = 0` exactly: on the curve.
    On,
    /// `F > 0`.
    Positive,
}

impl Side {
    /// The side of a value of `F` (NaN counts as [`Side::On`]'s absence: it is reported as
    /// `None`).
    pub fn of(value: f64) -> Option<Self> {
        if value > 0.0 {
            Some(Self::Positive)
        } else if value < 0.0 {
            Some(Self::Negative)
        } else if value == 0.0 {
            Some(Self::On)
        } else {
            None
        }
    }
}

/// An implicit curve `{(x, y) : F(x, y) = 0}`.
pub trait Implicit2 {
    /// `F(p)`.
    fn value(&self, p: DVec2) -> f64;
    /// `∇F(p)`, normal to the level curve through `p`.
    fn gradient(&self, p: DVec2) -> DVec2;
    /// The side of `p`: the sign of `F(p)` (`None` when F is NaN).
    fn side(&self, p: DVec2) -> Option<Side> {
        Side::of(self.value(p))
    }
    /// The unit normal `∇F/|∇F|`, `None` where the gradient vanishes.
    fn normal(&self, p: DVec2) -> Option<DVec2> {
        self.gradient(p).try_normalize()
    }
}

/// An implicit surface `{(x, y, z) : F(x, y, z) = 0}`.
pub trait Implicit3 {
    /// `F(p)`.
    fn value(&self, p: DVec3) -> f64;
    /// `∇F(p)`, the course's `n(x, y, z)`.
    fn gradient(&self, p: DVec3) -> DVec3;
    /// The side of `p`: the sign of `F(p)` (`None` when F is NaN).
    fn side(&self, p: DVec3) -> Option<Side> {
        Side::of(self.value(p))
    }
    /// The unit normal `∇F/|∇F|`, `None` where the gradient vanishes.
    fn normal(&self, p: DVec3) -> Option<DVec3> {
        self.gradient(p).try_normalize()
    }
}

/// The explicit line `y = mx + b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExplicitLine {
    /// Slope m.
    pub m: f64,
    /// Intercept b.
    pub b: f64,
}

impl ExplicitLine {
    /// `y = (y₂ − y₁)/(x₂ − x₁)·(x − x₁) + y₁`; a vertical line has no explicit form.
    pub fn through(p1: DVec2, p2: DVec2) -> Result<Self> {
        if p1.x == p2.x {
            return Err(CurveError::Degenerate(
                "a vertical line is not a function of x",
            ));
        }
        let m = (p2.y - p1.y) / (p2.x - p1.x);
        Ok(Self {
            m,
            b: p1.y - m * p1.x,
        })
    }
    /// `y(x)`.
    pub fn y(&self, x: f64) -> f64 {
        self.m.mul_add(x, self.b)
    }
}

/// The explicit circle of radius r centred at the origin, `y = ±√(r² − x²)`: two functions,
/// defined only for |x| ≤ r, the reason the course moves to the other forms.
pub fn explicit_circle(r: f64, x: f64) -> Option<(f64, f64)> {
    // (r − x)(r + x) rather than r² − x²: no cancellation near |x| = r.
    let d = (r - x.abs()) * (r + x.abs());
    if d >= 0.0 {
        let y = d.sqrt();
        Some((y, -y))
    } else {
        None
    }
}

/// The parametric segment `P(t) = P₁ + t(P₂ − P₁)`, `t ∈ [0, 1]`, in any vector space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment<V> {
    /// Start point `P₁`.
    pub p1: V,
    /// End point `P₂`.
    pub p2: V,
}

impl<V: Vector> ParamCurve<V> for Segment<V> {
    fn eval(&self, t: f64) -> V {
        self.p1.lerp(self.p2, t)
    }
    fn domain(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
}

impl<V: Vector> ParamCurveDeriv<V> for Segment<V> {
    fn deriv(&self, _t: f64) -> V {
        self.p2.minus(self.p1)
    }
}

/// The parametric circle `C + (r cos θ, r sin θ)`, `θ ∈ [0, 2π]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre.
    pub center: DVec2,
    /// Radius.
    pub r: f64,
}

impl ParamCurve<DVec2> for Circle {
    fn eval(&self, t: f64) -> DVec2 {
        let (s, c) = t.sin_cos();
        self.center + self.r * DVec2::new(c, s)
    }
    fn domain(&self) -> (f64, f64) {
        (0.0, core::f64::consts::TAU)
    }
}

impl ParamCurveDeriv<DVec2> for Circle {
    fn deriv(&self, t: f64) -> DVec2 {
        let (s, c) = t.sin_cos();
        self.r * DVec2::new(-s, c)
    }
}

impl Implicit2 for Circle {
    /// `(x − Cₓ)² + (y − C_y)² − r²`, negative inside.
    fn value(&self, p: DVec2) -> f64 {
        let d = p - self.center;
        d.dot(d) - self.r * self.r
    }
    fn gradient(&self, p: DVec2) -> DVec2 {
        2.0 * (p - self.center)
    }
}

/// The implicit line `Ax + By + C = 0`; `(A, B)` is its normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitLine {
    /// A.
    pub a: f64,
    /// B.
    pub b: f64,
    /// C.
    pub c: f64,
}

impl ImplicitLine {
    /// The line through two distinct points, with `(A, B) = (y₁ − y₂, x₂ − x₁)`: positive to
    /// the left of `p1 → p2` (the edge-function convention of the course's rasterizer, where a
    /// pixel is inside a counter-clockwise triangle when all three are positive).
    pub fn through(p1: DVec2, p2: DVec2) -> Result<Self> {
        if p1 == p2 {
            return Err(CurveError::Degenerate(
                "two equal points do not define a line",
            ));
        }
        let (a, b) = (p1.y - p2.y, p2.x - p1.x);
        Ok(Self {
            a,
            b,
            c: -(a * p1.x + b * p1.y),
        })
    }
}

impl Implicit2 for ImplicitLine {
    fn value(&self, p: DVec2) -> f64 {
        self.a * p.x + self.b * p.y + self.c
    }
    fn gradient(&self, _p: DVec2) -> DVec2 {
        DVec2::new(self.a, self.b)
    }
}

/// The implicit plane `Ax + By + Cz + D = 0`, normalised so that `A² + B² + C² = 1` (then F is
/// the signed distance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// The unit normal `(A, B, C)`.
    pub normal: DVec3,
    /// D.
    pub d: f64,
}

impl Plane {
    /// The plane through three points, normal `(P₁ − P₀) × (P₂ − P₀)` normalised (the
    /// course's "trouver l'équation si on a trois points"), counter-clockwise points seen from
    /// the positive side. Collinear points are degenerate.
    pub fn through(p0: DVec3, p1: DVec3, p2: DVec3) -> Result<Self> {
        let n = (p1 - p0)
            .cross(p2 - p0)
            .try_normalize()
            .ok_or(CurveError::Degenerate(
                "collinear points do not define a plane",
            ))?;
        Ok(Self {
            normal: n,
            d: -n.dot(p0),
        })
    }
    /// The plane `Ax + By + Cz + D = 0`, normalised; `(A, B, C) ≠ 0`.
    pub fn new(a: f64, b: f64, c: f64, d: f64) -> Result<Self> {
        let n = DVec3::new(a, b, c);
        let len = n.length();
        if !(len > 0.0 && len.is_finite() && d.is_finite()) {
            return Err(CurveError::Degenerate(
                "plane normal must be non-zero and finite",
            ));
        }
        Ok(Self {
            normal: n / len,
            d: d / len,
        })
    }
}

impl Implicit3 for Plane {
    fn value(&self, p: DVec3) -> f64 {
        self.normal.dot(p) + self.d
    }
    fn gradient(&self, _p: DVec3) -> DVec3 {
        self.normal
    }
}

macro_rules! implicit_fn {
    ($name:ident, $trait:ident, $v:ty, $dim:literal, [$($axis:ident: $unit:ident),*]) => {
        #[doc = concat!("An arbitrary implicit function of ", $dim, " variables from a closure, with its")]
        /// gradient given or estimated by central differences (step `cbrt(ε)·max(1, |xᵢ|)`:
        /// truncation `h²/6·|∂³F|` and rounding `ε|F|/h` balance near 1e-11 relative).
        pub struct $name<F, G = fn($v) -> $v> {
            f: F,
            gradient: Option<G>,
        }

        impl<F> $name<F> {
            /// The function alone; gradients by central differences.
            pub fn new(f: F) -> Self {
                Self { f, gradient: None }
            }
        }

        impl<F, G> $name<F, G> {
            /// The function and its analytic gradient.
            pub fn with_gradient(f: F, gradient: G) -> Self {
                Self {
                    f,
                    gradient: Some(gradient),
                }
            }
        }

        impl<F: Fn($v) -> f64, G: Fn($v) -> $v> $trait for $name<F, G> {
            fn value(&self, p: $v) -> f64 {
                (self.f)(p)
            }
            fn gradient(&self, p: $v) -> $v {
                if let Some(g) = &self.gradient {
                    return g(p);
                }
                let d = |axis: $v, x: f64| {
                    let h = f64::EPSILON.cbrt() * x.abs().max(1.0);
                    ((self.f)(p + axis * h) - (self.f)(p - axis * h)) / (2.0 * h)
                };
                <$v>::new($(d(<$v>::$unit, p.$axis)),*)
            }
        }
    };
}

implicit_fn!(ImplicitFn2, Implicit2, DVec2, "2", [x: X, y: Y]);
implicit_fn!(ImplicitFn3, Implicit3, DVec3, "3", [x: X, y: Y, z: Z]);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::param::ParamCurveArclen;

    #[test]
    fn line_forms_agree() {
        let (p1, p2) = (DVec2::new(1.0, 2.0), DVec2::new(4.0, 8.0));
        let e = ExplicitLine::through(p1, p2).unwrap();
        let i = ImplicitLine::through(p1, p2).unwrap();
        let s = Segment { p1, p2 };
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let p = s.eval(t);
            // Explicit and implicit forms vanish on the parametric points; values ≤ 10 with a
            // few roundings: 1e-14.
            assert!((e.y(p.x) - p.y).abs() < 1e-14);
            assert!(i.value(p).abs() < 1e-14);
        }
        // Integer data: the sign test is exact. Left of p1 → p2 is positive.
        assert_eq!(i.side(DVec2::new(0.0, 10.0)), Some(Side::Positive));
        assert_eq!(i.side(DVec2::new(10.0, 0.0)), Some(Side::Negative));
        assert_eq!(i.side(DVec2::new(2.0, 4.0)), Some(Side::On));
        assert_eq!(i.side(DVec2::new(f64::NAN, 0.0)), None);
        // The gradient (A, B) is normal to the direction.
        assert_eq!(i.gradient(p1).dot(p2 - p1), 0.0);
        assert!(ExplicitLine::through(p1, DVec2::new(1.0, 5.0)).is_err());
        assert!(ImplicitLine::through(p1, p1).is_err());
    }

    #[test]
    fn circle_forms_agree() {
        let c = Circle {
            center: DVec2::new(1.0, -1.0),
            r: 2.0,
        };
        for k in 0..16 {
            let t = k as f64 * core::f64::consts::TAU / 16.0;
            let p = c.eval(t);
            // On the circle: F = |p − C|² − r² ≈ 0 to rounding of values ~4: 1e-14.
            assert!(c.value(p).abs() < 1e-14);
            // The outward normal is the radial direction.
            let n = c.normal(p).unwrap();
            assert!((n - (p - c.center) / 2.0).length() < 1e-15);
        }
        assert_eq!(c.side(c.center), Some(Side::Negative));
        assert_eq!(c.side(DVec2::new(10.0, 0.0)), Some(Side::Positive));
        assert_eq!(c.side(DVec2::new(3.0, -1.0)), Some(Side::On));
        // Explicit circle: both branches, none outside, and y = 0 exactly at x = ±r.
        let (up, down) = explicit_circle(5.0, 3.0).unwrap();
        assert_eq!((up, down), (4.0, -4.0));
        assert_eq!(explicit_circle(5.0, 5.0), Some((0.0, -0.0)));
        assert_eq!(explicit_circle(5.0, 5.1), None);
        assert!((c.arclen(1e-12).unwrap() - 4.0 * core::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn plane_through_three_points() {
        let (a, b, c) = (
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        );
        let p = Plane::through(a, b, c).unwrap();
        // A² + B² + C² = 1 to rounding, the points are on it, F is the signed distance.
        assert!((p.normal.length() - 1.0).abs() < 1e-15);
        for q in [a, b, c] {
            assert!(p.value(q).abs() < 1e-15);
        }
        let s = 1.0 / 3f64.sqrt();
        assert!((p.normal - DVec3::splat(s)).length() < 1e-15);
        assert!((p.value(DVec3::ZERO) + s).abs() < 1e-15);
        assert_eq!(p.side(DVec3::ONE), Some(Side::Positive));
        let q = Plane::new(0.0, 0.0, 2.0, -4.0).unwrap();
        assert_eq!((q.normal, q.d), (DVec3::Z, -2.0));
        assert!(Plane::through(a, 2.0 * a, 3.0 * a).is_err());
        assert!(Plane::new(0.0, 0.0, 0.0, 1.0).is_err());
    }

    #[test]
    fn implicit_fn_gradient_is_the_normal() {
        // Torus F = (√(x² + y²) − R)² + z² − r²; its analytic gradient against the central
        // differences: truncation h²/6·|∂³F| with h ≈ 6e-6 and |∂³F| ≲ 10 is ~6e-11, rounding
        // ε|F|/h ≈ 4e-11·|F|: 1e-8 over |F| ≤ 20.
        let (big, small) = (2.0, 0.5);
        let f = move |p: DVec3| {
            let q = (p.x * p.x + p.y * p.y).sqrt() - big;
            q * q + p.z * p.z - small * small
        };
        let g = move |p: DVec3| {
            let rho = (p.x * p.x + p.y * p.y).sqrt();
            let q = rho - big;
            DVec3::new(2.0 * q * p.x / rho, 2.0 * q * p.y / rho, 2.0 * p.z)
        };
        let numeric = ImplicitFn3::new(f);
        let analytic = ImplicitFn3::with_gradient(f, g);
        for k in 0..20 {
            let t = k as f64 * 0.31;
            let p = DVec3::new(2.3 * t.cos() + 0.1, 1.7 * t.sin(), 0.4 * (2.0 * t).sin());
            assert!(
                (numeric.gradient(p) - analytic.gradient(p)).length() < 1e-8,
                "{p}"
            );
        }
        // Point on the torus's outer equator: normal +x.
        let n = numeric.normal(DVec3::new(2.5, 0.0, 0.0)).unwrap();
        assert!((n - DVec3::X).length() < 1e-9);
        assert_eq!(
            numeric.side(DVec3::new(2.0, 0.0, 0.0)),
            Some(Side::Negative)
        );
        // 2D: the unit circle's gradient 2p.
        let c = ImplicitFn2::new(|p: DVec2| p.length_squared() - 1.0);
        let p = DVec2::new(0.6, -0.8);
        assert!((c.gradient(p) - 2.0 * p).length() < 1e-9);
    }
}
