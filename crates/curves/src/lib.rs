//! # infographe-curves
//!
//! The course's "LES LIGNES ET LES COURBES", "L'INTERPOLATION", Runge, splines and Hermite
//! sections as a numerically careful library:
//!
//! - [`implicit`]: explicit, parametric and implicit lines, circles and planes, arbitrary
//!   implicit functions `F(x,y[,z])` with `n = ∇F`, and the sign test that divides space.
//! - [`interp`]: 1D interpolation of `(xᵢ, yᵢ)` data (nearest, piecewise linear), generic over
//!   the value type ([`Vector`]: scalars, points, colours).
//! - [`poly`]: polynomial interpolation through n+1 points, the course's Vandermonde solve
//!   (kept as the naive reference) and the stable second barycentric formula (Berrut &
//!   Trefethen 2004), Chebyshev nodes, Lebesgue constants, Runge's function, and the
//!   conditioning policy: high-degree interpolation on badly placed nodes is *refused* with a
//!   typed error unless the caller opts in.
//! - [`spline`]: the course's cubic B-spline kernel `f_X`, uniform B-spline curves, natural
//!   and clamped cubic interpolating splines.
//! - [`hermite`]: the cubic Hermite basis h00, h01, h10, h11 with given, Catmull–Rom,
//!   finite-difference or monotone tangents.
//! - [`bezier`]: Bézier curves by de Casteljau, subdivision, derivatives.
//! - [`param`]: parametric curves `C(t)` in 2D/3D, arc length with an explicit `accuracy` and
//!   its inverse (kurbo's style).
//! - [`flatten`]: sampling a curve into a polyline within a tolerance.
//! - [`scattered`]: scattered 2D data interpolation over spade's Delaunay triangulation.
//! - [`plot`]: an antialiased polyline canvas returning pixel buffers (the xtask writes them).
//!
//! Accuracy paths are f64: nodes and parameters are always `f64`, values are any [`Vector`].
//! The crate does no file I/O and never prints.

/// glam, re-exported so that users name the same vector types as the library.
pub use glam;

pub mod bezier;
pub mod error;
pub mod flatten;
pub mod hermite;
pub mod implicit;
pub mod interp;
pub mod param;
pub mod plot;
pub mod poly;
#[cfg(test)]
mod properties;
#[cfg(test)]
mod reference;
pub mod scattered;
pub mod spline;
pub mod vector;

pub use error::CurveError;
pub use interp::Interpolant;
pub use param::{ParamCurve, ParamCurveArclen, ParamCurveDeriv};
pub use vector::Vector;

/// The result type of every fallible operation of this crate.
pub type Result<T> = core::result::Result<T, CurveError>;
