//! The time-vs-error study of the filters: a checkerboard plane seen at grazing angles,
//! rendered through each filter and compared with a supersampled footprint reference.
//!
//! Scene: a camera at height `h` above the plane `y = 0`, pitched down by `pitch` with a
//! vertical field of view `fov`, so that the top row looks `pitch − fov/2` below the horizon
//! (2° by default: a very grazing, very anisotropic footprint) and the bottom row
//! `pitch + fov/2`. The plane's texture coordinates are `(s, t) = (x, −z)·scale`, repeated.
//!
//! Derivatives are analytic: with `d(x, y)` the (affine in pixel coordinates) ray direction,
//! `t_ray = −h/d_y`, `∂t_ray/∂x = h·∂d_y/∂x / d_y²`, `∂p/∂x = ∂t_ray/∂x·d + t_ray·∂d/∂x`.
//!
//! Reference: each pixel is the weighted average of `n × n` (16 × 16 = 256 by default)
//! sub-pixel samples on a regular grid, each a trilinear lookup with its own sub-sample
//! derivatives: the pixel's scaled by the sub-sample spacing, 1/16 px for the box and 1/8 px
//! over the Gaussian's 2-px support, so a sub-sample's λ is its pixel's minus 4 (resp. 3).
//! That is magnification over most of the image but **not** along the grazing top rows:
//! measured on the 64×48 test scene, a third of the box sub-samples are minified (λ > 0, rows
//! 0–16), a fifth have λ > 1 (rows 0–10), and λ reaches 5.4 there with footprints up to 29:1
//! anisotropic (Gaussian: half minified, λ up to 6.9, 35:1). In those rows the isotropic
//! trilinear sub-lookups blur across the footprint's minor axis, so the reference is itself
//! over-blurred there (toward the mean ½). Against a dense box reference (level-0 bilinear
//! lookups at most ½ texel apart, ≈ 2070 per pixel) its RMSE is 0.0034 at 64×48, ten times
//! below the smallest gap between two filters' RMSEs, so the ranking stands; a test asserts
//! it (`study_reference_close_to_dense_reference`).
//!
//! Two pixel filters ([`PixelFilter`]): the box (the pixel square) and the truncated Gaussian
//! that EWA approximates. The filters are compared against both: measured, the GL anisotropic
//! probes (a box-like average along the major axis) are closest to the box and EWA, whose
//! σ = ½ px Gaussian is wider than the box's σ = 0.29 px, is closest to the Gaussian; the
//! tests assert each ranking where it holds and the table reports both. The library computes
//! errors only; timing is the caller's (bench, xtask), since libraries never read the clock.

use crate::error::TextureError;
use crate::procedural::checkerboard_texture;
use crate::sampler::Sampler;
use crate::texture::Texture2D;
use glam::{DVec3, Vec2, Vec4};

/// The grazing-plane camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrazingPlane {
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// Camera height above the plane (world units).
    pub camera_height: f64,
    /// Downward pitch of the view direction, degrees.
    pub pitch_deg: f64,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f64,
    /// Texture coordinates per world unit.
    pub st_per_unit: f64,
}

impl GrazingPlane {
    /// The study's scene at a given resolution: pitch 20°, fov 36° (top row 2° below the
    /// horizon), camera height 1, one texture tile per 8 world units.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            camera_height: 1.0,
            pitch_deg: 20.0,
            fov_y_deg: 36.0,
            st_per_unit: 0.125,
        }
    }

    /// Ray direction through window point `(x, y)` (y down from the top) and its derivatives.
    fn ray(&self, x: f64, y: f64) -> (DVec3, DVec3, DVec3) {
        let (sp, cp) = self.pitch_deg.to_radians().sin_cos();
        let tan = (self.fov_y_deg.to_radians() * 0.5).tan();
        let aspect = self.width as f64 / self.height as f64;
        let fwd = DVec3::new(0.0, -sp, -cp);
        let right = DVec3::X;
        let up = DVec3::new(0.0, cp, -sp);
        let kx = 2.0 * tan * aspect / self.width as f64;
        let ky = 2.0 * tan / self.height as f64;
        let nx = (x * 2.0 / self.width as f64 - 1.0) * tan * aspect;
        let ny = (1.0 - y * 2.0 / self.height as f64) * tan;
        (fwd + right * nx + up * ny, right * kx, -up * ky)
    }

    /// `(s, t)` and its window derivatives at window point `(x, y)`, or `None` above the
    /// horizon.
    pub fn st_and_derivatives(&self, x: f64, y: f64) -> Option<(Vec2, Vec2, Vec2)> {
        let (d, ddx, ddy) = self.ray(x, y);
        if d.y >= 0.0 {
            return None;
        }
        let h = self.camera_height;
        let t = -h / d.y;
        let p = DVec3::new(0.0, h, 0.0) + d * t;
        let dp = |dd: DVec3| {
            let dt = h * dd.y / (d.y * d.y);
            d * dt + dd * t
        };
        let (px, py) = (dp(ddx), dp(ddy));
        let k = self.st_per_unit;
        let st = |v: DVec3| Vec2::new((v.x * k) as f32, (-v.z * k) as f32);
        Some((st(p), st(px), st(py)))
    }
}

/// The study's texture: 512² texels, 32×32 black/white checks (16 texels each), mean ½.
pub fn study_texture() -> Result<Texture2D, TextureError> {
    checkerboard_texture(512, 32, Vec4::ONE, Vec4::new(0.0, 0.0, 0.0, 1.0))
}

/// The filters compared, cheapest first: name and sampler (anisotropy capped at 16 for both
/// the GL probes and EWA).
pub fn filters() -> Vec<(&'static str, Sampler)> {
    vec![
        ("nearest", Sampler::nearest()),
        ("bilinear", Sampler::bilinear()),
        ("trilinear", Sampler::trilinear()),
        ("anisotropic x16", Sampler::anisotropic(16)),
        ("EWA x16", Sampler::ewa(16.0)),
    ]
}

/// A pixel's footprint: `(s, t)` and its window derivatives, `None` above the horizon.
pub type Footprint = Option<(Vec2, Vec2, Vec2)>;

/// The footprints of every pixel centre, row-major from the top row (computed once so that
/// timing a filter measures lookups, not the camera's trigonometry).
pub fn footprints(scene: &GrazingPlane) -> Vec<Footprint> {
    let mut out = Vec::with_capacity(scene.width * scene.height);
    for y in 0..scene.height {
        for x in 0..scene.width {
            out.push(scene.st_and_derivatives(x as f64 + 0.5, y as f64 + 0.5));
        }
    }
    out
}

/// One lookup per footprint through `sampler`; pixels above the horizon are transparent black.
pub fn render_footprints(fp: &[Footprint], tex: &Texture2D, sampler: &Sampler) -> Vec<Vec4> {
    fp.iter()
        .map(|f| match f {
            Some((st, dx, dy)) => tex.sample(sampler, *st, *dx, *dy),
            None => Vec4::ZERO,
        })
        .collect()
}

/// Renders the plane through `sampler`: one lookup per pixel at its centre, row-major from the
/// top row. Pixels above the horizon are transparent black.
pub fn render(scene: &GrazingPlane, tex: &Texture2D, sampler: &Sampler) -> Vec<Vec4> {
    render_footprints(&footprints(scene), tex, sampler)
}

/// The pixel reconstruction filter of a reference image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelFilter {
    /// The unit pixel square, uniform weight.
    Box,
    /// The footprint EWA approximates (pbrt-v4's `MIPFilterLUT`): `exp(−2r²) − exp(−2)` for
    /// `r < 1`, `r` in pixels from the pixel centre (the ellipse `r = 1` is spanned by the
    /// derivative vectors), i.e. a truncated Gaussian of σ = ½ px.
    Gaussian,
}

/// The supersampled reference: `n × n` sub-samples per pixel on a regular grid over the
/// filter's support (the pixel square for [`PixelFilter::Box`], the 2×2-pixel square around
/// the centre for [`PixelFilter::Gaussian`]), each a trilinear lookup with its own sub-sample
/// derivatives, weighted by the pixel filter.
pub fn reference(
    scene: &GrazingPlane,
    tex: &Texture2D,
    n: usize,
    filter: PixelFilter,
) -> Vec<Vec4> {
    let s = Sampler::trilinear();
    let support = match filter {
        PixelFilter::Box => 1.0,
        PixelFilter::Gaussian => 2.0,
    };
    let step = support / n as f64;
    let floor = (-2.0f64).exp();
    let mut out = Vec::with_capacity(scene.width * scene.height);
    for y in 0..scene.height {
        for x in 0..scene.width {
            let mut acc = Vec4::ZERO;
            let mut wsum = 0.0f64;
            for b in 0..n {
                for a in 0..n {
                    let ox = (a as f64 + 0.5) * step - 0.5 * support;
                    let oy = (b as f64 + 0.5) * step - 0.5 * support;
                    let w = match filter {
                        PixelFilter::Box => 1.0,
                        PixelFilter::Gaussian => {
                            let r2 = ox * ox + oy * oy;
                            if r2 < 1.0 {
                                (-2.0 * r2).exp() - floor
                            } else {
                                0.0
                            }
                        }
                    };
                    if w == 0.0 {
                        continue;
                    }
                    if let Some((st, dx, dy)) =
                        scene.st_and_derivatives(x as f64 + 0.5 + ox, y as f64 + 0.5 + oy)
                    {
                        acc += tex.sample(&s, st, dx * step as f32, dy * step as f32) * w as f32;
                    }
                    wsum += w;
                }
            }
            out.push(acc / wsum as f32);
        }
    }
    out
}

/// Root-mean-square error over the RGB channels of two images of equal size.
pub fn rmse(a: &[Vec4], b: &[Vec4]) -> f64 {
    let n = a.len().min(b.len()).max(1);
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(p, q)| {
            let d = (*p - *q).truncate().as_dvec3();
            d.length_squared()
        })
        .sum();
    (sum / (3 * n) as f64).sqrt()
}

/// Linear RGBA pixels → 8-bit sRGB RGB bytes (for writing PNGs; no I/O here).
pub fn encode_srgb8(pixels: &[Vec4]) -> Vec<u8> {
    pixels
        .iter()
        .flat_map(|p| [p.x, p.y, p.z].map(|c| infographe_color::rgb::srgb_encode_u8(c as f64)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn study_derivatives_match_finite_differences() {
        // Central differences with step h = 1e-3 px: the f32 rounding of st (ulp ≈ 2.4e-7 at
        // |st| ≈ 4, the far rows) over 2h gives ≤ 2.4e-4 absolute, under 1% of the smallest
        // derivative in this scene (≈ 0.03 st/px across the top rows); truncation h²·|st'''|
        // is smaller still.
        let sc = GrazingPlane::new(64, 48);
        for &(x, y) in &[(0.5, 0.5), (31.5, 10.5), (63.5, 47.5)] {
            let (_, dx, dy) = sc.st_and_derivatives(x, y).unwrap();
            let h = 1e-3;
            let f = |x, y| sc.st_and_derivatives(x, y).unwrap().0.as_dvec2();
            let fdx = (f(x + h, y) - f(x - h, y)) / (2.0 * h);
            let fdy = (f(x, y + h) - f(x, y - h)) / (2.0 * h);
            assert!(
                (fdx - dx.as_dvec2()).length() <= 1e-2 * dx.as_dvec2().length().max(1e-6),
                "{fdx} {dx}"
            );
            assert!(
                (fdy - dy.as_dvec2()).length() <= 1e-2 * dy.as_dvec2().length(),
                "{fdy} {dy}"
            );
        }
    }

    fn errors(sc: &GrazingPlane, tex: &Texture2D, pf: PixelFilter) -> Vec<(&'static str, f64)> {
        let r = reference(sc, tex, 16, pf);
        filters()
            .iter()
            .map(|(n, s)| (*n, rmse(&render(sc, tex, s), &r)))
            .collect()
    }

    #[test]
    fn study_filters_rank_by_rmse() {
        // Measured at 64×48 (see the module doc and the xtask table): box footprint
        // nearest 0.313, bilinear 0.289, trilinear 0.082, anisotropic 0.036, EWA 0.051;
        // Gaussian footprint 0.322, 0.298, 0.061, 0.066, 0.014.
        let sc = GrazingPlane::new(64, 48);
        let tex = study_texture().unwrap();
        // Against the box footprint (the pixel's preimage), each GL filter beats the one
        // before it, and EWA beats every isotropic filter.
        let b = errors(&sc, &tex, PixelFilter::Box);
        for k in 1..4 {
            assert!(b[k].1 < b[k - 1].1, "box footprint: {b:?}");
        }
        assert!(
            b[4].1 < b[2].1,
            "EWA should beat trilinear on the box footprint: {b:?}"
        );
        // At this small size the full chain does not hold against either footprint: EWA's
        // σ = ½ px Gaussian is wider than the box (σ = 0.29 px), so the GL probes win on the
        // box footprint, and at 64×48 trilinear's extra blur still beats the probes on the
        // Gaussian one. Asserted here: EWA is the best filter on the footprint it integrates.
        let g = errors(&sc, &tex, PixelFilter::Gaussian);
        for k in 0..4 {
            assert!(g[4].1 < g[k].1, "Gaussian footprint: {g:?}");
        }
    }

    #[test]
    fn study_full_ranking_holds_against_the_gaussian_footprint() {
        // The chain nearest > bilinear > trilinear > anisotropic > EWA, at the xtask's
        // 320×240. Measured (the README table): Gaussian footprint 0.2105, 0.1719, 0.0541,
        // 0.0445, 0.0109 — the tightest step is trilinear → anisotropic (18%). Measured sizes:
        // the chain holds from 128×96 on (6% at 160×120) and fails at 64×48 and 96×72 (see the
        // test above). Against the box footprint it fails at every size at the last step
        // (anisotropic 0.0188 < EWA 0.0305): which of the two is "best" depends on the pixel
        // filter of the reference, and the Gaussian is the smooth one (pbrt's default).
        let sc = GrazingPlane::new(320, 240);
        let tex = study_texture().unwrap();
        let g = errors(&sc, &tex, PixelFilter::Gaussian);
        for k in 1..5 {
            assert!(g[k].1 < g[k - 1].1, "Gaussian footprint at 320×240: {g:?}");
        }
    }

    #[test]
    fn study_reference_close_to_dense_reference() {
        // The 256-sample reference's sub-samples are minified on the top rows (module notes),
        // so it is checked against a dense box reference: per pixel, a grid of level-0
        // bilinear lookups at most ½ texel apart along each footprint axis (16…2048 per side,
        // ≈ 2070 per pixel on average), which converges to the box integral of the bilinear
        // texture. Measured RMSE between the two 0.0034, 10× below the smallest gap between
        // two filters' RMSEs (0.015, anisotropic vs EWA), so the ranking cannot come from the
        // reference's own error; asserted 0.0075 (half that gap).
        let sc = GrazingPlane::new(64, 48);
        let tex = study_texture().unwrap();
        let bil = Sampler::bilinear();
        let mut dense = Vec::with_capacity(sc.width * sc.height);
        for y in 0..sc.height {
            for x in 0..sc.width {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let (_, dx, dy) = sc.st_and_derivatives(cx, cy).unwrap();
                let (px, py) = crate::lod::footprint_lengths(dx, dy, 512, 512);
                let nx = ((px * 2.0).ceil() as usize).clamp(16, 2048);
                let ny = ((py * 2.0).ceil() as usize).clamp(16, 2048);
                let mut acc = Vec4::ZERO;
                for b in 0..ny {
                    for a in 0..nx {
                        let ox = (a as f64 + 0.5) / nx as f64 - 0.5;
                        let oy = (b as f64 + 0.5) / ny as f64 - 0.5;
                        let (st, _, _) = sc.st_and_derivatives(cx + ox, cy + oy).unwrap();
                        acc += tex.sample_level(&bil, st, 0, crate::sampler::Filter::Linear);
                    }
                }
                dense.push(acc / (nx * ny) as f32);
            }
        }
        let e = rmse(&reference(&sc, &tex, 16, PixelFilter::Box), &dense);
        assert!(e < 0.0075, "256-sample vs dense box reference: RMSE {e}");
    }
}
