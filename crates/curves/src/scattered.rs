//! Scattered 2D data interpolation over spade's Delaunay triangulation: barycentric (linear
//! on each triangle, the course's `f(P) = a₁f(P₁) + a₂f(P₂) + a₃f(P₃)`) and natural
//! neighbour (Sibson's coordinates: C¹ away from the data points). Both reproduce linear
//! functions exactly and return `None` outside the convex hull of the data.

use crate::{CurveError, Result, Vector};
use glam::DVec2;
use spade::{DelaunayTriangulation, FloatTriangulation, Point2, Triangulation};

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
    /// positions (spade's range limits: |coordinate| < 2²⁰¹, not subnormal).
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
            let handle = triangulation
                .insert(Point2::new(p.x, p.y))
                .map_err(|_| CurveError::NonFiniteX { index })?;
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
