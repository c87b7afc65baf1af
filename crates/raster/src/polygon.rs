//! Arbitrary polygons (convex, concave, with holes): scan conversion by triangulating with
//! spade's constrained Delaunay triangulation (CDT) and rasterizing the triangles with the
//! top-left rule, and an even-odd / non-zero scanline fill as the comparison method.
//!
//! Both methods work on the same exact geometry: vertices snapped to the 1/256-pixel grid
//! (row coordinates, pixel centres at `k + ½`), and the scanline decides every crossing with
//! integer arithmetic. Its tie rules are the top-left rule's: an edge is crossed by the rows
//! in `[y_min, y_max)` (top vertices included, bottom ones not; horizontal edges never), and a
//! pixel whose centre lies exactly on a crossing takes the winding to its right (left edges
//! included, right edges not). For simple polygons the two methods then cover the same pixels;
//! a test checks it bit for bit.

use glam::DVec2;

use crate::setup::{
    EdgeWidth, FillConvention, PixelRect, SUBPIXEL_HALF, SUBPIXEL_ONE, TriangleSetup,
    for_each_block, snap,
};

/// The fill rule of the scanline method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FillRule {
    /// Inside where a ray crosses the boundary an odd number of times.
    EvenOdd,
    /// Inside where the winding number is not zero.
    NonZero,
}

/// Errors of polygon filling.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PolygonError {
    /// A vertex is NaN, infinite or beyond the fixed-point range.
    #[error("polygon vertex is not finite or out of range")]
    BadVertex,
    /// Two boundary edges cross (the CDT needs a simple boundary; use the scanline fill).
    #[error("polygon boundary intersects itself")]
    SelfIntersecting,
}

/// Snaps rings of points (pixels) to the sub-pixel grid.
///
/// # Errors
/// [`PolygonError::BadVertex`] for a non-finite or out-of-range vertex.
pub fn snap_rings(rings: &[Vec<DVec2>]) -> Result<Vec<Vec<[i64; 2]>>, PolygonError> {
    rings
        .iter()
        .map(|r| {
            r.iter()
                .map(|p| match (snap(p.x as f32), snap(p.y as f32)) {
                    (Some(x), Some(y)) if p.is_finite() => Ok([x, y]),
                    _ => Err(PolygonError::BadVertex),
                })
                .collect()
        })
        .collect()
}

/// The pixels of `rect` whose centres the scanline method finds inside (row-major).
pub fn scanline_fill(rings: &[Vec<[i64; 2]>], rule: FillRule, rect: PixelRect) -> Vec<bool> {
    let w = (rect.x1 - rect.x0 + 1).max(0) as usize;
    let h = (rect.y1 - rect.y0 + 1).max(0) as usize;
    let mut out = vec![false; w * h];
    let mut cross: Vec<(i64, i32)> = Vec::new();
    for (row, y) in (rect.y0..=rect.y1).enumerate() {
        let sy = i64::from(y) * SUBPIXEL_ONE + SUBPIXEL_HALF;
        cross.clear();
        for ring in rings {
            for i in 0..ring.len() {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                if a[1] == b[1] {
                    continue;
                }
                let (lo, hi, dir) = if a[1] < b[1] { (a, b, 1) } else { (b, a, -1) };
                if sy < lo[1] || sy >= hi[1] {
                    continue;
                }
                // The first pixel whose centre is at or right of the crossing:
                // the smallest k with 256k + 128 ≥ lo.x + (sy − lo.y)(hi.x − lo.x)/(hi.y − lo.y),
                // i.e. (256k + 128 − lo.x)(hi.y − lo.y) ≥ (sy − lo.y)(hi.x − lo.x).
                let (num, den) = (
                    (sy - lo[1]) * (hi[0] - lo[0]) + (lo[0] - SUBPIXEL_HALF) * (hi[1] - lo[1]),
                    (hi[1] - lo[1]) * SUBPIXEL_ONE,
                );
                let k = -(-num).div_euclid(den);
                cross.push((k, dir));
            }
        }
        cross.sort_unstable();
        let mut wind = 0;
        let mut ci = 0;
        for (col, x) in (rect.x0..=rect.x1).enumerate() {
            while ci < cross.len() && cross[ci].0 <= i64::from(x) {
                wind += cross[ci].1;
                ci += 1;
            }
            out[row * w + col] = match rule {
                FillRule::EvenOdd => wind % 2 != 0,
                FillRule::NonZero => wind != 0,
            };
        }
    }
    out
}

/// Triangulates the region bounded by `rings` (outer boundaries and holes, any orientation):
/// the CDT of all vertices with every ring edge as a constraint, keeping the triangles whose
/// centroid is inside by the even-odd rule.
///
/// # Errors
/// [`PolygonError::SelfIntersecting`] when boundary edges cross; [`PolygonError::BadVertex`]
/// when spade refuses a vertex.
pub fn triangulate(rings: &[Vec<[i64; 2]>]) -> Result<Vec<[[i64; 2]; 3]>, PolygonError> {
    use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    for ring in rings {
        // Fixed-point coordinates are integers below 2^28: exact in f64.
        let handles: Vec<_> = ring
            .iter()
            .map(|p| {
                cdt.insert(Point2::new(p[0] as f64, p[1] as f64))
                    .map_err(|_| PolygonError::BadVertex)
            })
            .collect::<Result<_, _>>()?;
        for i in 0..handles.len() {
            let (a, b) = (handles[i], handles[(i + 1) % handles.len()]);
            if a == b {
                continue;
            }
            if !cdt.can_add_constraint(a, b) {
                return Err(PolygonError::SelfIntersecting);
            }
            cdt.add_constraint(a, b);
        }
    }
    let mut out = Vec::new();
    for f in cdt.inner_faces() {
        let v = f.vertices().map(|h| {
            let p = h.position();
            [p.x as i64, p.y as i64]
        });
        let c = [
            (v[0][0] + v[1][0] + v[2][0]) as f64 / 3.0,
            (v[0][1] + v[1][1] + v[2][1]) as f64 / 3.0,
        ];
        if even_odd_inside(rings, c) {
            out.push(v);
        }
    }
    Ok(out)
}

/// Even-odd point-in-polygon test of a point that lies on no edge (a face centroid).
fn even_odd_inside(rings: &[Vec<[i64; 2]>], p: [f64; 2]) -> bool {
    let mut inside = false;
    for ring in rings {
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            let (ay, by) = (a[1] as f64, b[1] as f64);
            if (ay > p[1]) != (by > p[1]) {
                let x = a[0] as f64 + (p[1] - ay) / (by - ay) * (b[0] - a[0]) as f64;
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
    }
    inside
}

/// The pixels of `rect` covered by the CDT triangles under the top-left rule (row-major);
/// also returns the largest number of times a pixel was covered (1 for a correct tiling).
pub fn fill_triangulated(tris: &[[[i64; 2]; 3]], rect: PixelRect) -> (Vec<bool>, u32) {
    let w = (rect.x1 - rect.x0 + 1).max(0) as usize;
    let h = (rect.y1 - rect.y0 + 1).max(0) as usize;
    let mut count = vec![0u32; w * h];
    for t in tris {
        let Some(s) = TriangleSetup::new(*t, FillConvention::TopLeftYDown) else {
            continue;
        };
        for_each_block(
            &s,
            rect,
            [SUBPIXEL_HALF; 2],
            EdgeWidth::Auto,
            &mut |bx, by, m| {
                for k in 0..16 {
                    if m & (1 << k) != 0 {
                        let x = (bx + (k & 3) - rect.x0) as usize;
                        let y = (by + (k >> 2) - rect.y0) as usize;
                        count[y * w + x] += 1;
                    }
                }
            },
        );
    }
    let max = count.iter().copied().max().unwrap_or(0);
    (count.iter().map(|c| *c > 0).collect(), max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::splitmix64;

    /// A star-shaped (concave) ring around `c` with `k` spikes, counter-clockwise when `ccw`.
    fn star(
        c: DVec2,
        r0: f64,
        r1: f64,
        k: usize,
        phase: f64,
        ccw: bool,
        seed: &mut u64,
    ) -> Vec<DVec2> {
        let mut v: Vec<DVec2> = (0..2 * k)
            .map(|i| {
                *seed = splitmix64(*seed);
                let jit = 0.8 + 0.4 * ((*seed >> 40) as f64 / (1u64 << 24) as f64);
                let r = if i % 2 == 0 { r1 } else { r0 } * jit;
                let a = phase + i as f64 * std::f64::consts::PI / k as f64;
                c + r * DVec2::new(a.cos(), a.sin())
            })
            .collect();
        if !ccw {
            v.reverse();
        }
        v
    }

    #[test]
    fn polygon_cdt_equals_scanline_even_odd_and_non_zero() {
        let mut seed = 4u64;
        let rect = PixelRect {
            x0: 0,
            y0: 0,
            x1: 79,
            y1: 79,
        };
        for it in 0..40 {
            let c = DVec2::new(40.0 + (it % 3) as f64 * 0.37, 40.0 + (it % 5) as f64 * 0.21);
            let mut rings = vec![star(
                c,
                15.0,
                36.0,
                5 + it % 6,
                0.1 * it as f64,
                true,
                &mut seed,
            )];
            match it % 3 {
                // Concave with a hole of the opposite orientation (so non-zero sees it too).
                1 => rings.push(star(c, 4.0, 9.0, 4, 0.3, false, &mut seed)),
                // Convex (a regular polygon): spikes of equal radius.
                2 => rings = vec![star(c, 30.0, 30.0, 8, 0.2, true, &mut seed)],
                _ => {}
            }
            let snapped = snap_rings(&rings).unwrap();
            let tris = triangulate(&snapped).unwrap();
            let (cdt, max) = fill_triangulated(&tris, rect);
            let eo = scanline_fill(&snapped, FillRule::EvenOdd, rect);
            let nz = scanline_fill(&snapped, FillRule::NonZero, rect);
            assert_eq!(max, 1, "overlapping triangles");
            assert!(cdt == eo, "CDT vs even-odd, case {it}");
            assert!(cdt == nz, "CDT vs non-zero, case {it}");
            assert!(cdt.iter().filter(|b| **b).count() > 200);
        }
    }

    #[test]
    fn polygon_rules_differ_on_same_orientation_hole() {
        // A hole with the *same* orientation as the outer ring: even-odd leaves it empty,
        // non-zero (winding 2) fills it.
        let outer = vec![
            DVec2::new(2.0, 2.0),
            DVec2::new(30.0, 2.0),
            DVec2::new(30.0, 30.0),
            DVec2::new(2.0, 30.0),
        ];
        let inner = vec![
            DVec2::new(10.0, 10.0),
            DVec2::new(20.0, 10.0),
            DVec2::new(20.0, 20.0),
            DVec2::new(10.0, 20.0),
        ];
        let r = snap_rings(&[outer, inner]).unwrap();
        let rect = PixelRect {
            x0: 0,
            y0: 0,
            x1: 31,
            y1: 31,
        };
        let eo = scanline_fill(&r, FillRule::EvenOdd, rect);
        let nz = scanline_fill(&r, FillRule::NonZero, rect);
        let at = |v: &Vec<bool>, x: usize, y: usize| v[y * 32 + x];
        assert!(!at(&eo, 15, 15) && at(&nz, 15, 15));
        assert!(at(&eo, 5, 5) && at(&nz, 5, 5));
        // 28×28 outer minus 10×10 hole, edges on integer pixel boundaries (no ties).
        assert_eq!(eo.iter().filter(|b| **b).count(), 28 * 28 - 100);
    }

    #[test]
    fn polygon_bad_input_is_an_error() {
        assert_eq!(
            snap_rings(&[vec![DVec2::new(f64::NAN, 0.0)]]),
            Err(PolygonError::BadVertex)
        );
        // A bow-tie: crossing boundary edges.
        let bow = vec![[0, 0], [2560, 2560], [2560, 0], [0, 2560]];
        assert_eq!(triangulate(&[bow]), Err(PolygonError::SelfIntersecting));
        assert!(triangulate(&[]).unwrap().is_empty());
    }
}
