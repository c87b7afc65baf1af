//! Lines: the course's explicit form `y = m·x + b`, the parametric DDA
//! `P(t) = P₀ + t·(P₁ − P₀)`, Bresenham's integer algorithm, wide lines and antialiased lines,
//! and polylines (for curves flattened by infographe-curves).
//!
//! Endpoints of the thin-line algorithms are pixel indices (the pixel centres, as in the
//! course's viewport with centres at integers); every algorithm plots one pixel per step of
//! the major axis, `max(|Δx|, |Δy|) + 1` pixels, endpoints included. They differ only where the
//! ideal line passes exactly half-way between two pixels (ties), which Bresenham breaks towards
//! the larger minor coordinate, like the rounding `⌊v + ½⌋` of the other two.

use glam::Vec2;

/// The explicit form: for each x of the major axis, `y = round(m·x + b)` (the roles of x and y
/// are swapped when |m| > 1 so that the line has no gaps), evaluated as
/// `y₀ + (Δy·(x − x₀))/Δx` in f64: one rounding of a ratio of integers, which keeps the exact
/// ties (`… + ½`) exact, whereas `m·x + b` with a rounded `m` can land either side of them.
pub fn explicit_line(x0: i32, y0: i32, x1: i32, y1: i32, plot: &mut dyn FnMut(i32, i32)) {
    let (dx, dy) = (i64::from(x1) - i64::from(x0), i64::from(y1) - i64::from(y0));
    if dx == 0 && dy == 0 {
        plot(x0, y0);
        return;
    }
    if dx.abs() >= dy.abs() {
        let step = if dx > 0 { 1 } else { -1 };
        let mut x = x0;
        loop {
            let y = f64::from(y0) + (dy * (i64::from(x) - i64::from(x0))) as f64 / dx as f64;
            plot(x, (y + 0.5).floor() as i32);
            if x == x1 {
                break;
            }
            x += step;
        }
    } else {
        let step = if dy > 0 { 1 } else { -1 };
        let mut y = y0;
        loop {
            let x = f64::from(x0) + (dx * (i64::from(y) - i64::from(y0))) as f64 / dy as f64;
            plot((x + 0.5).floor() as i32, y);
            if y == y1 {
                break;
            }
            y += step;
        }
    }
}

/// The DDA (digital differential analyser) on the parametric form: `n = max(|Δx|, |Δy|)`
/// steps of `(Δx, Δy)/n`, each position rounded. Endpoints may be fractional (any `Vec2`).
pub fn dda(p0: Vec2, p1: Vec2, plot: &mut dyn FnMut(i32, i32)) {
    let d = p1 - p0;
    if !d.is_finite() || !p0.is_finite() {
        return;
    }
    let n = (d.x.abs().max(d.y.abs()) + 0.5).floor() as i64;
    if n == 0 {
        plot((p0.x + 0.5).floor() as i32, (p0.y + 0.5).floor() as i32);
        return;
    }
    // Stepping by repeated addition accumulates rounding; evaluating P(t) = P₀ + (k·d)/n at
    // each step keeps it to one rounding of the offset, and exact ties stay exact.
    for k in 0..=n {
        let p = p0 + (k as f32 * d) / n as f32;
        plot((p.x + 0.5).floor() as i32, (p.y + 0.5).floor() as i32);
    }
}

/// Bresenham's line between pixel indices, all octants, integers only: the decision variable
/// `2·Δy·x − 2·Δx·y` tracks the distance to the ideal line exactly.
pub fn bresenham(x0: i32, y0: i32, x1: i32, y1: i32, plot: &mut dyn FnMut(i32, i32)) {
    let dx = (i64::from(x1) - i64::from(x0)).abs();
    let dy = (i64::from(y1) - i64::from(y0)).abs();
    let sx = if x1 >= x0 { 1 } else { -1 };
    let sy = if y1 >= y0 { 1 } else { -1 };
    let (mut x, mut y) = (x0, y0);
    if dx >= dy {
        // x is the major axis; err = 2·dy·(steps) − dx·(2·minor steps + 1), compared to 0.
        let mut err = 2 * dy - dx;
        for _ in 0..=dx {
            plot(x, y);
            // A tie (err == 0) steps the minor axis when it moves towards larger values, like
            // ⌊v + ½⌋; towards smaller values it waits one step.
            if err > 0 || (err == 0 && sy > 0) {
                y += sy;
                err -= 2 * dx;
            }
            err += 2 * dy;
            x += sx;
        }
    } else {
        let mut err = 2 * dx - dy;
        for _ in 0..=dy {
            plot(x, y);
            if err > 0 || (err == 0 && sx > 0) {
                x += sx;
                err -= 2 * dy;
            }
            err += 2 * dx;
            y += sy;
        }
    }
}

/// A polyline through the rounded points, with Bresenham between consecutive points; joint
/// pixels are plotted once.
pub fn polyline(points: &[Vec2], plot: &mut dyn FnMut(i32, i32)) {
    let r = |p: Vec2| ((p.x + 0.5).floor() as i32, (p.y + 0.5).floor() as i32);
    let mut first = true;
    for w in points.windows(2) {
        let (a, b) = (r(w[0]), r(w[1]));
        let mut skip = !first;
        bresenham(a.0, a.1, b.0, b.1, &mut |x, y| {
            if skip {
                skip = false;
            } else {
                plot(x, y);
            }
        });
        first = false;
    }
    if points.len() == 1 {
        let p = r(points[0]);
        plot(p.0, p.1);
    }
}

/// A wide line (a capsule of the given `width` around the segment, in window pixels with
/// centres at `k + ½`): calls `plot(x, y, coverage)` for every pixel touched. Without
/// antialiasing the coverage is 1 for pixel centres within `width/2` of the segment; with it,
/// the coverage is the area of a 1-pixel box filter approximated by
/// `clamp(width/2 + ½ − distance, 0, 1)`, exact for a wide line's straight sides when the
/// pixel is crossed parallel to a side.
pub fn wide_line(
    p0: Vec2,
    p1: Vec2,
    width: f32,
    antialias: bool,
    plot: &mut dyn FnMut(i32, i32, f32),
) {
    if !(p0.is_finite() && p1.is_finite() && width.is_finite()) || width <= 0.0 {
        return;
    }
    let r = 0.5 * width + if antialias { 0.5 } else { 0.0 };
    let lo = p0.min(p1) - Vec2::splat(r + 1.0);
    let hi = p0.max(p1) + Vec2::splat(r + 1.0);
    let d = p1 - p0;
    let len2 = d.length_squared();
    for y in lo.y.floor() as i32..=hi.y.ceil() as i32 {
        for x in lo.x.floor() as i32..=hi.x.ceil() as i32 {
            let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let t = if len2 > 0.0 {
                ((c - p0).dot(d) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let dist = (c - (p0 + t * d)).length();
            let cov = if antialias {
                (0.5 * width + 0.5 - dist).clamp(0.0, 1.0)
            } else if dist <= 0.5 * width {
                1.0
            } else {
                0.0
            };
            if cov > 0.0 {
                plot(x, y, cov);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn collect(f: impl Fn(&mut dyn FnMut(i32, i32))) -> Vec<(i32, i32)> {
        let mut v = Vec::new();
        f(&mut |x, y| v.push((x, y)));
        v
    }

    #[test]
    fn lines_three_algorithms_agree() {
        // All octants, lengths 0…40: the three algorithms plot the same pixels in the same
        // order (ties broken alike), max(|Δx|,|Δy|)+1 of them, 8-connected, each within ½
        // pixel of the ideal line along the minor axis.
        for x1 in -20..=20 {
            for y1 in -20..=20 {
                let (x0, y0) = (3, -2);
                let (x1, y1) = (x0 + x1, y0 + y1);
                let b = collect(|p| bresenham(x0, y0, x1, y1, p));
                let e = collect(|p| explicit_line(x0, y0, x1, y1, p));
                let d = collect(|p| {
                    dda(
                        Vec2::new(x0 as f32, y0 as f32),
                        Vec2::new(x1 as f32, y1 as f32),
                        p,
                    )
                });
                assert_eq!(b, e, "bresenham vs explicit to ({x1},{y1})");
                assert_eq!(b, d, "bresenham vs DDA to ({x1},{y1})");
                let n = (x1 - x0).abs().max((y1 - y0).abs()) as usize + 1;
                assert_eq!(b.len(), n);
                assert_eq!((b[0], b[n - 1]), ((x0, y0), (x1, y1)));
                for w in b.windows(2) {
                    assert!((w[0].0 - w[1].0).abs() <= 1 && (w[0].1 - w[1].1).abs() <= 1);
                }
            }
        }
    }

    #[test]
    fn wide_line_area_matches_length_times_width() {
        // A long antialiased line: total coverage ≈ length·width + the caps' area π·w²/4
        // (capsule). The box-filter approximation is exact on the straight sides for
        // axis-aligned lines; measured within 0.43% for all six cases (worst: the diagonal
        // 1-px line), so 3% leaves room for other lengths.
        for (p0, p1) in [
            (Vec2::new(10.3, 10.7), Vec2::new(90.2, 40.1)),
            (Vec2::new(5.5, 50.5), Vec2::new(95.5, 50.5)),
        ] {
            for width in [1.0f32, 3.0, 6.5] {
                let mut sum = 0.0f64;
                wide_line(p0, p1, width, true, &mut |_, _, c| sum += f64::from(c));
                let want = f64::from((p1 - p0).length() * width)
                    + std::f64::consts::PI * f64::from(width * width) / 4.0;
                assert!((sum / want - 1.0).abs() < 0.03, "{sum} vs {want}");
            }
        }
        let mut n = 0;
        wide_line(
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            f32::NAN,
            true,
            &mut |_, _, _| n += 1,
        );
        assert_eq!(n, 0);
    }

    #[test]
    fn polyline_plots_joints_once() {
        let pts = [
            Vec2::new(0.0, 0.0),
            Vec2::new(5.0, 0.0),
            Vec2::new(5.0, 5.0),
        ];
        let v = collect(|p| polyline(&pts, p));
        assert_eq!(v.len(), 11);
        let mut u = v.clone();
        u.sort();
        u.dedup();
        assert_eq!(u.len(), 11);
    }
}
