//! Scattered 2D data interpolation over spade's Delaunay triangulation: barycentric (linear
//! on each triangle, the course's `f(P) = a₁f(P₁) + a₂f(P₂) + a₃f(P₃)`) and natural
//! neighbour (Sibson's coordinates: C¹ away from the data points). Both reproduce linear
//! functions exactly and return `None` outside the convex hull of the data.

use crate::{CurveError, Result, Vector};
use glam::DVec2;
use spade::{DelaunayTriangulation, FloatTriangulation, Point2, Triangulation};

/// The smallest non-zero coordinate magnitude a position may have: 2⁻¹⁴² (spade's
/// `MIN_ALLOWED_VALUE`, below which its exact orientation predicates could underflow).
pub const MIN_COORDINATE: f64 = spade::MIN_ALLOWED_VALUE;
/// The largest coordinate magnitude a position may have: 2²⁰¹ (spade's `MAX_ALLOWED_VALUE`,
/// above which its predicates could overflow).
pub const MAX_COORDINATE: f64 = spade::MAX_ALLOWED_VALUE;

/// Values of type `V` at scattered 2D positions, triangulated once.
pub struct Scattered<V> {
    triangulation: DelaunayTriangulation<Point2<f64>>,
    values: Vec<V>,
}

impl<V: Vector> core::fmt::Debug for Scattered<V> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Scattered")
            .field("points", &self.values.len())
            .finish()
    }
}

impl<V: Vector> Scattered<V> {
    /// Triangulates the positions. Needs at least three non-collinear, distinct, finite
    /// positions, each coordinate 0 or of magnitude in [[`MIN_COORDINATE`],
    /// [`MAX_COORDINATE`]] = [2⁻¹⁴², 2²⁰¹] (spade's range for its exact predicates; outside it
    /// is [`CurveError::CoordinateOutOfRange`]). Rescale data outside that range first.
    pub fn new(positions: &[DVec2], values: &[V]) -> Result<Self> {
        if positions.len() != values.len() {
            return Err(CurveError::LengthMismatch {
                xs: positions.len(),
                ys: values.len(),
            });
        }
        if positions.len() < 3 {
            return Err(CurveError::TooFewPoints {
                method: "scattered interpolation",
                needed: 3,
                got: positions.len(),
            });
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite_value()) {
            return Err(CurveError::NonFiniteValue { index });
        }
        let mut triangulation = DelaunayTriangulation::<Point2<f64>>::new();
        for (index, p) in positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(CurveError::NonFiniteX { index });
            }
            for value in [p.x, p.y] {
                if value != 0.0 && !(MIN_COORDINATE..=MAX_COORDINATE).contains(&value.abs()) {
                    return Err(CurveError::CoordinateOutOfRange {
                        index,
                        value,
                        min: MIN_COORDINATE,
                        max: MAX_COORDINATE,
                    });
                }
            }
            // The range was checked above, so spade's own refusals (NaN, too small, too
            // large) cannot happen; map them to the same error all the same.
            let handle = triangulation.insert(Point2::new(p.x, p.y)).map_err(|_| {
                CurveError::CoordinateOutOfRange {
                    index,
                    value: p.x,
                    min: MIN_COORDINATE,
                    max: MAX_COORDINATE,
                }
            })?;
            // spade merges a repeated position into the existing vertex: a duplicate.
            if handle.index() != index {
                return Err(CurveError::Duplicate { index, x: p.x });
            }
        }
        if triangulation.num_inner_faces() == 0 {
            return Err(CurveError::Degenerate("all positions are collinear"));
        }
        Ok(Self {
            triangulation,
            values: values.to_vec(),
        })
    }

    fn combine(&self, weights: &[(spade::handles::FixedVertexHandle, f64)]) -> Option<V> {
        if weights.is_empty() {
            return None;
        }
        Some(weights.iter().fold(V::zero(), |acc, (h, w)| {
            acc.plus_scaled(self.values[h.index()], *w)
        }))
    }

    /// Linear interpolation on the Delaunay triangle containing `p`; `None` outside the hull.
    pub fn barycentric(&self, p: DVec2) -> Option<V> {
        if !p.is_finite() {
            return None;
        }
        let mut weights = Vec::with_capacity(3);
        self.triangulation
            .barycentric()
            .get_weights(Point2::new(p.x, p.y), &mut weights);
        self.combine(&weights)
    }

    /// Natural-neighbour (Sibson) interpolation at `p`; `None` outside the hull.
    pub fn natural_neighbor(&self, p: DVec2) -> Option<V> {
        if !p.is_finite() {
            return None;
        }
        let mut weights = Vec::with_capacity(8);
        self.triangulation
            .natural_neighbor()
            .get_weights(Point2::new(p.x, p.y), &mut weights);
        self.combine(&weights)
    }

    /// Number of data points.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always false: construction needs three points.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_points() -> Vec<DVec2> {
        // A jittered 6×6 grid (deterministic), so the Delaunay triangulation is generic.
        let mut pts = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                let jitter = ((i * 7 + j * 13) % 5) as f64 * 0.03;
                pts.push(DVec2::new(i as f64 + jitter, j as f64 - jitter));
            }
        }
        pts
    }

    #[test]
    fn scattered_reproduces_nodes_and_linear_functions() {
        let pts = grid_points();
        let lin = |p: DVec2| 2.0 * p.x - 3.0 * p.y + 0.5;
        let vals: Vec<f64> = pts.iter().map(|&p| lin(p)).collect();
        let s = Scattered::new(&pts, &vals).unwrap();
        for (p, v) in pts.iter().zip(&vals) {
            assert_eq!(s.barycentric(*p), Some(*v));
            assert_eq!(s.natural_neighbor(*p), Some(*v));
        }
        // Linear precision: barycentric and Sibson coordinates reproduce affine functions.
        // Weights sum to 1 within a few ulp; values ≤ 20: 1e-12.
        for k in 0..50 {
            let p = DVec2::new(0.5 + 0.08 * k as f64, 0.4 + 0.07 * k as f64);
            let b = s.barycentric(p).unwrap();
            let n = s.natural_neighbor(p).unwrap();
            assert!((b - lin(p)).abs() < 1e-12, "{p}: {b}");
            assert!((n - lin(p)).abs() < 1e-12, "{p}: {n}");
        }
        assert_eq!(s.barycentric(DVec2::new(-5.0, 0.0)), None);
        assert_eq!(s.natural_neighbor(DVec2::new(0.0, 50.0)), None);
        assert_eq!(s.len(), 36);
    }

    #[test]
    fn scattered_interpolates_colours() {
        let pts = [DVec2::ZERO, DVec2::X, DVec2::Y];
        let cols = [[1.0f32, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let s = Scattered::new(&pts, &cols).unwrap();
        let c = s.barycentric(DVec2::new(0.25, 0.25)).unwrap();
        // The course's barycentric weights (½, ¼, ¼), in f32: ≤ 1 ulp of ½.
        for (got, want) in c.iter().zip([0.5f32, 0.25, 0.25]) {
            assert!((got - want).abs() < 1e-7);
        }
    }

    #[test]
    fn scattered_rejects_bad_input() {
        let tri = [DVec2::ZERO, DVec2::X, DVec2::Y];
        assert!(matches!(
            Scattered::new(&tri[..2], &[1.0, 2.0]),
            Err(CurveError::TooFewPoints { .. })
        ));
        assert!(matches!(
            Scattered::new(&tri, &[1.0, 2.0]),
            Err(CurveError::LengthMismatch { .. })
        ));
        assert!(matches!(
            Scattered::new(&[DVec2::ZERO, DVec2::X, DVec2::X], &[1.0, 2.0, 3.0]),
            Err(CurveError::Duplicate { index: 2, .. })
        ));
        assert!(matches!(
            Scattered::new(
                &[DVec2::ZERO, DVec2::X, DVec2::new(f64::NAN, 0.0)],
                &[1.0, 2.0, 3.0]
            ),
            Err(CurveError::NonFiniteX { index: 2 })
        ));
        assert!(matches!(
            Scattered::new(&[DVec2::ZERO, DVec2::X, 2.0 * DVec2::X], &[1.0, 2.0, 3.0]),
            Err(CurveError::Degenerate(_))
        ));
        assert!(matches!(
            Scattered::new(&tri, &[1.0, f64::NAN, 3.0]),
            Err(CurveError::NonFiniteValue { index: 1 })
        ));
    }

    #[test]
    fn scattered_range_errors_name_the_range() {
        // Finite positions outside spade's range were reported as NonFiniteX.
        for (p, value) in [
            (DVec2::new(1e-50, 0.0), 1e-50),
            (DVec2::new(0.0, -1e70), -1e70),
        ] {
            let err = Scattered::new(&[p, DVec2::X, DVec2::Y], &[1.0, 2.0, 3.0]).unwrap_err();
            assert_eq!(
                err,
                CurveError::CoordinateOutOfRange {
                    index: 0,
                    value,
                    min: MIN_COORDINATE,
                    max: MAX_COORDINATE,
                }
            );
            assert!(err.to_string().contains("outside the accepted range"));
        }
        // The limits themselves are accepted (and so is an exact 0).
        let s = Scattered::new(
            &[
                DVec2::new(MIN_COORDINATE, 0.0),
                DVec2::new(MAX_COORDINATE, 0.0),
                DVec2::new(0.0, MAX_COORDINATE),
            ],
            &[1.0, 2.0, 3.0],
        );
        assert!(s.is_ok(), "{s:?}");
    }
}
