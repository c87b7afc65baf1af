//! `cargo xtask runge [--out DIR]`: writes `runge.png`, the course's "PHÉNOMÈNE DE RUNGE"
//! picture. Runge's function `1/(1 + 25x²)` on [−1, 1] (black) with its equispaced
//! interpolants of degree 5 (blue) and degree 9 (red), and the Chebyshev fix: degree 9
//! (green) and degree 20 (purple) at Chebyshev points, nodes marked as dots. A legend (top
//! right) and tick labels are drawn with a built-in 5×7 bitmap font.
//!
//! Every curve is a graph `(x, p(x))` mapped to pixels and sampled into a polyline within
//! 0.05 px by `infographe_curves::flatten`, then drawn antialiased by
//! `infographe_curves::plot::Canvas`; only this file does I/O.

use std::path::Path;

use anyhow::{Context, Result};
use infographe_curves::flatten::flatten;
use infographe_curves::glam::DVec2;
use infographe_curves::param::FnCurve;
use infographe_curves::plot::{Canvas, View};
use infographe_curves::poly::{Barycentric, Conditioning, equispaced, runge};
use infographe_curves::{Interpolant, ParamCurve};

/// Image size in pixels.
const WIDTH: usize = 1200;
/// Image height in pixels.
const HEIGHT: usize = 800;
/// Polyline tolerance in pixels: far below the antialiasing filter's width.
const TOLERANCE_PX: f64 = 0.05;

/// One plotted interpolant: its nodes, linear colour.
struct Series {
    poly: Barycentric<f64>,
    colour: [f32; 3],
}

/// Writes `out_dir/runge.png`.
pub fn run(out_dir: &Path) -> Result<()> {
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let canvas = render()?;
    let path = out_dir.join("runge.png");
    let img = image::RgbImage::from_raw(WIDTH as u32, HEIGHT as u32, canvas.to_srgb8())
        .context("pixel buffer size")?;
    crate::output::save_png(img, &path)
}

fn equispaced_series(n: usize, colour: [f32; 3]) -> Result<Series> {
    let xs = equispaced(n, -1.0, 1.0);
    let ys: Vec<f64> = xs.iter().map(|&x| runge(x)).collect();
    // Degrees 5 and 9 pass the default conditioning policy; Allow documents that the
    // oscillation is the point of the picture.
    let poly = Barycentric::with_conditioning(&xs, &ys, Conditioning::Allow)?;
    Ok(Series { poly, colour })
}

fn chebyshev_series(n: usize, colour: [f32; 3]) -> Result<Series> {
    Ok(Series {
        poly: Barycentric::chebyshev(n, -1.0, 1.0, runge)?,
        colour,
    })
}

/// The data rectangle and where it lands in the picture.
const VIEW: View = View {
    x: (-1.08, 1.08),
    y: (-0.45, 1.35),
    pixels: (40.0, 30.0, WIDTH as f64 - 40.0, HEIGHT as f64 - 30.0),
};

/// The plotted interpolants, in drawing order.
fn all_series() -> Result<[Series; 4]> {
    Ok([
        equispaced_series(5, [0.05, 0.20, 0.85])?,
        equispaced_series(9, [0.85, 0.05, 0.05])?,
        chebyshev_series(9, [0.02, 0.55, 0.10])?,
        chebyshev_series(20, [0.45, 0.05, 0.60])?,
    ])
}

/// An interpolant's graph in pixel coordinates.
fn series_curve<'a>(
    view: &'a View,
    poly: &'a Barycentric<f64>,
) -> FnCurve<impl Fn(f64) -> DVec2 + 'a> {
    FnCurve::new((-1.0, 1.0), move |x: f64| {
        view.to_pixel(DVec2::new(x, poly.eval(x)))
    })
}

/// Draws the picture into a canvas (no I/O: testable and reusable by other tasks).
pub fn render() -> Result<Canvas> {
    let white = [1.0, 1.0, 1.0];
    let grey = [0.55, 0.55, 0.55];
    let light = [0.85, 0.85, 0.85];
    let mut canvas = Canvas::new(WIDTH, HEIGHT, white)?;
    let view = VIEW;
    let px = |x: f64, y: f64| view.to_pixel(DVec2::new(x, y));

    // Grid every 0.25 in x and y, axes darker.
    for k in -4..=4 {
        let x = 0.25 * f64::from(k);
        canvas.draw_polyline(&[px(x, view.y.0), px(x, view.y.1)], light, 1.0);
    }
    for k in -1..=5 {
        let y = 0.25 * f64::from(k);
        canvas.draw_polyline(&[px(view.x.0, y), px(view.x.1, y)], light, 1.0);
    }
    canvas.draw_polyline(&[px(view.x.0, 0.0), px(view.x.1, 0.0)], grey, 1.5);
    canvas.draw_polyline(&[px(0.0, view.y.0), px(0.0, view.y.1)], grey, 1.5);

    let series = all_series()?;

    // The function itself, sampled through the same flattener as the interpolants.
    let f = FnCurve::new((-1.0, 1.0), |x: f64| px(x, runge(x)));
    draw_curve(&mut canvas, &f, [0.0, 0.0, 0.0], 3.0)?;

    for s in &series {
        let poly = &s.poly;
        draw_curve(&mut canvas, &series_curve(&view, poly), s.colour, 2.0)?;
        for &x in poly.nodes() {
            // A zero-length polyline of width 7 is a disc.
            canvas.draw_polyline(&[px(x, runge(x))], s.colour, 7.0);
        }
    }

    // Tick labels under the x axis and above the grid lines at the left edge.
    let ink = [0.25, 0.25, 0.25];
    for (x, label) in [(-1.0, "-1"), (-0.5, "-0.5"), (0.5, "0.5"), (1.0, "1")] {
        let p = px(x, 0.0);
        let w = text_width(label, 2) as f64;
        draw_text(
            &mut canvas,
            label,
            (p.x - 0.5 * w) as usize,
            (p.y + 8.0) as usize,
            2,
            ink,
        );
    }
    for (y, label) in [(0.5, "0.5"), (1.0, "1")] {
        let p = px(view.x.0, y);
        draw_text(
            &mut canvas,
            label,
            (p.x + 4.0) as usize,
            (p.y - 18.0) as usize,
            2,
            ink,
        );
    }

    // Legend, top right: the function, then the series in order.
    let labels = [
        "f(x) = 1/(1+25x*x)",
        "equispaced, degree 5",
        "equispaced, degree 9",
        "Chebyshev, degree 9",
        "Chebyshev, degree 20",
    ];
    let x0 = LEGEND_LEFT;
    let colours =
        std::iter::once(([0.0, 0.0, 0.0], 3.0)).chain(series.iter().map(|s| (s.colour, 2.0)));
    for (k, ((colour, w), label)) in colours.zip(labels).enumerate() {
        let y = 50.0 + 28.0 * k as f64;
        canvas.draw_polyline(&[DVec2::new(x0, y), DVec2::new(x0 + 50.0, y)], colour, w);
        draw_text(
            &mut canvas,
            label,
            (x0 + 62.0) as usize,
            (y - 7.0) as usize,
            2,
            ink,
        );
    }
    Ok(canvas)
}

/// Left edge of the legend; it spans `[LEGEND_LEFT, WIDTH) × [0, LEGEND_BOTTOM)`.
const LEGEND_LEFT: f64 = WIDTH as f64 - 330.0;
/// Bottom of the legend: five rows 28 px apart from y = 50, glyphs 14 px tall (the test
/// excludes the legend box when it looks for the curves).
#[cfg(test)]
const LEGEND_BOTTOM: f64 = 50.0 + 28.0 * 4.0 + 14.0;

/// Samples a pixel-space curve within the tolerance and draws it; points far outside the
/// picture (the wild degree-9 ends stay inside, but any future series might not) are
/// clamped so the canvas's bounding boxes stay small.
fn draw_curve<C: ParamCurve<DVec2>>(
    canvas: &mut Canvas,
    curve: &C,
    colour: [f32; 3],
    width: f64,
) -> Result<()> {
    let limit = DVec2::new(WIDTH as f64, HEIGHT as f64);
    let points: Vec<DVec2> = flatten(curve, TOLERANCE_PX)?
        .into_iter()
        .map(|p| p.clamp(-limit, 2.0 * limit))
        .collect();
    canvas.draw_polyline(&points, colour, width);
    Ok(())
}

/// The 5×7 glyphs of the characters the picture uses, rows top to bottom, `#` = ink.
const GLYPHS: &[(char, [&str; 7])] = &[
    (
        'f',
        [
            "..##.", ".#..#", ".#...", "###..", ".#...", ".#...", ".#...",
        ],
    ),
    (
        '(',
        [
            "...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#.",
        ],
    ),
    (
        ')',
        [
            ".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#...",
        ],
    ),
    (
        'x',
        [
            ".....", ".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#",
        ],
    ),
    (
        '=',
        [
            ".....", ".....", "#####", ".....", "#####", ".....", ".....",
        ],
    ),
    (
        '1',
        [
            "..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###.",
        ],
    ),
    (
        '/',
        [
            "....#", "....#", "...#.", "..#..", ".#...", "#....", "#....",
        ],
    ),
    (
        '+',
        [
            ".....", "..#..", "..#..", "#####", "..#..", "..#..", ".....",
        ],
    ),
    (
        '2',
        [
            ".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####",
        ],
    ),
    (
        '5',
        [
            "#####", "#....", "####.", "....#", "....#", "#...#", ".###.",
        ],
    ),
    (
        '9',
        [
            ".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##..",
        ],
    ),
    (
        '0',
        [
            ".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###.",
        ],
    ),
    (
        '*',
        [
            ".....", "..#..", "#.#.#", ".###.", "#.#.#", "..#..", ".....",
        ],
    ),
    (
        '-',
        [
            ".....", ".....", ".....", "#####", ".....", ".....", ".....",
        ],
    ),
    (
        '.',
        [
            ".....", ".....", ".....", ".....", ".....", ".##..", ".##..",
        ],
    ),
    (
        ',',
        [
            ".....", ".....", ".....", ".....", ".##..", "..#..", ".#...",
        ],
    ),
    (
        'e',
        [
            ".....", ".....", ".###.", "#...#", "#####", "#....", ".###.",
        ],
    ),
    (
        'q',
        [
            ".....", ".....", ".####", "#...#", ".####", "....#", "....#",
        ],
    ),
    (
        'u',
        [
            ".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#",
        ],
    ),
    (
        'i',
        [
            "..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###.",
        ],
    ),
    (
        's',
        [
            ".....", ".....", ".####", "#....", ".###.", "....#", "####.",
        ],
    ),
    (
        'p',
        [
            ".....", ".....", "####.", "#...#", "####.", "#....", "#....",
        ],
    ),
    (
        'a',
        [
            ".....", ".....", ".###.", "....#", ".####", "#...#", ".####",
        ],
    ),
    (
        'c',
        [
            ".....", ".....", ".###.", "#....", "#....", "#...#", ".###.",
        ],
    ),
    (
        'd',
        [
            "....#", "....#", ".##.#", "#..##", "#...#", "#...#", ".####",
        ],
    ),
    (
        'g',
        [
            ".....", ".....", ".####", "#...#", ".####", "....#", ".###.",
        ],
    ),
    (
        'r',
        [
            ".....", ".....", "#.##.", "##..#", "#....", "#....", "#....",
        ],
    ),
    (
        'C',
        [
            ".###.", "#...#", "#....", "#....", "#....", "#...#", ".###.",
        ],
    ),
    (
        'h',
        [
            "#....", "#....", "#.##.", "##..#", "#...#", "#...#", "#...#",
        ],
    ),
    (
        'b',
        [
            "#....", "#....", "#.##.", "##..#", "#...#", "#...#", "####.",
        ],
    ),
    (
        'y',
        [
            ".....", ".....", "#...#", "#...#", ".####", "....#", ".###.",
        ],
    ),
    (
        'v',
        [
            ".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#..",
        ],
    ),
    (
        'k',
        [
            "#....", "#....", "#..#.", "#.#..", "##...", "#.#..", "#..#.",
        ],
    ),
    (
        'l',
        [
            ".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###.",
        ],
    ),
    (
        'n',
        [
            ".....", ".....", "#.##.", "##..#", "#...#", "#...#", "#...#",
        ],
    ),
    (
        'o',
        [
            ".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###.",
        ],
    ),
    (
        't',
        [
            ".#...", ".#...", "###..", ".#...", ".#...", ".#..#", "..##.",
        ],
    ),
    (
        'w',
        [
            ".....", ".....", "#...#", "#...#", "#.#.#", "#.#.#", ".#.#.",
        ],
    ),
    (
        '_',
        [
            ".....", ".....", ".....", ".....", ".....", ".....", "#####",
        ],
    ),
];

/// The 5×7 glyph of `ch` (rows top to bottom, `#` = ink), if the font has it.
pub fn glyph(ch: char) -> Option<&'static [&'static str; 7]> {
    GLYPHS.iter().find(|(c, _)| *c == ch).map(|(_, rows)| rows)
}

/// Width in pixels of `text` at integer `scale` (6 columns per character, the last blank).
pub fn text_width(text: &str, scale: usize) -> usize {
    (6 * text.chars().count()).saturating_sub(1) * scale
}

/// Draws `text` with its top-left corner at `(x, y)`; unknown characters (and spaces) leave
/// a blank cell.
fn draw_text(canvas: &mut Canvas, text: &str, x: usize, y: usize, scale: usize, colour: [f32; 3]) {
    for (k, ch) in text.chars().enumerate() {
        let Some(rows) = glyph(ch) else {
            continue;
        };
        let cx = x + 6 * scale * k;
        for (r, row) in rows.iter().enumerate() {
            for (c, bit) in row.bytes().enumerate() {
                if bit == b'#' {
                    let (px, py) = (cx + c * scale, y + r * scale);
                    canvas.fill_rect(px, py, px + scale, py + scale, colour);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runge_picture_shows_every_curve() {
        let c = render().unwrap();
        assert_eq!((c.width(), c.height()), (WIDTH, HEIGHT));
        // Each series is drawn along its own polyline, not only in the legend: sample the
        // curve's polyline vertices inside the plot and outside the legend box and count the
        // pixels there whose colour is within 0.25 per channel of the series colour. A pixel
        // whose centre is ≤ √2/2 px from a 2 px line has coverage ≥ 0.79, so its colour is
        // within 0.21·|white − colour| ≤ 0.21 of the series colour; misses come from later
        // curves and node discs drawn over it. Measured fractions 0.946, 0.956, 0.890, 1.000
        // (149–273 vertices each); assert ≥ 0.7 each. A series drawn only in the legend scores
        // ~0 (checked by removing its draw_curve call: 0.013, its node discs).
        let view = VIEW;
        for s in all_series().unwrap() {
            let points = flatten(&series_curve(&view, &s.poly), TOLERANCE_PX).unwrap();
            let inside: Vec<DVec2> = points
                .into_iter()
                .filter(|p| {
                    p.x >= 1.0
                        && p.y >= 1.0
                        && p.x < (WIDTH - 1) as f64
                        && p.y < (HEIGHT - 1) as f64
                        && !(p.x >= LEGEND_LEFT - 4.0 && p.y < LEGEND_BOTTOM + 4.0)
                })
                .collect();
            assert!(inside.len() > 100, "{} points inside", inside.len());
            let hits = inside
                .iter()
                .filter(|p| {
                    let px = c.pixel(p.x as usize, p.y as usize).unwrap();
                    (0..3).all(|i| (px[i] - s.colour[i]).abs() < 0.25)
                })
                .count();
            let fraction = hits as f64 / inside.len() as f64;
            assert!(fraction >= 0.7, "{:?}: {fraction}", s.colour);
        }
        // Every character of the legend has a glyph.
        for label in [
            "f(x) = 1/(1+25x*x)",
            "equispaced, degree 5",
            "Chebyshev, degree 20",
            "-0.5",
        ] {
            assert!(
                label
                    .chars()
                    .all(|ch| ch == ' ' || GLYPHS.iter().any(|(g, _)| *g == ch)),
                "{label}"
            );
        }
    }
}
