//! Sampling warps: maps from the unit square `[0,1)²` to the shapes a renderer integrates
//! over, each as a pbrt-style triad `sample_x(u)`, `x_pdf(..)`, `invert_x(..)`
//! (pbrt-v4 `util/sampling.h`).
//!
//! | warp | domain | density |
//! | --- | --- | --- |
//! | [`sample_uniform_hemisphere`] | `z ≥ 0` half of the unit sphere | `1/(2π)` per steradian |
//! | [`sample_cosine_hemisphere`] | idem (Malley: concentric disk lifted) | `cos θ/π` |
//! | [`sample_uniform_sphere`] | unit sphere | `1/(4π)` |
//! | [`sample_uniform_cone`] | directions within `θ_max` of `+z` | `1/(2π(1 − cos θ_max))` |
//! | [`sample_cosine_power_lobe`] | `z ≥ 0`, density ∝ `cosⁿ θ` (the Phong lobe) | `(n+1)/(2π) cosⁿ θ` |
//! | [`sample_uniform_disk_concentric`] | unit disk (Shirley–Chiu, low distortion) | `1/π` per area |
//! | [`sample_uniform_disk_polar`] | unit disk (`r = √u₀`, `φ = 2πu₁`) | `1/π` per area |
//! | [`sample_uniform_triangle`] | barycentric coordinates of a triangle | `2` per barycentric area |
//!
//! The inverses map a point of the target domain back to the `u` that produces it, which lets
//! a renderer turn a sample into stratified coordinates (and lets the tests check that each warp
//! is a bijection). Inputs `u` must lie in `[0,1)²`; `1 − ε` is fine, values outside give
//! points outside the domain.

use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, FRAC_PI_4, PI, TAU};

/// `√max(0, x)`: rounding can make a mathematically non-negative argument slightly negative.
#[inline]
pub fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

/// The unit vector with polar angle `θ` (given by `sin θ`, `cos θ`) and azimuth `φ` about `+z`.
#[inline]
pub fn spherical_direction(sin_theta: f32, cos_theta: f32, phi: f32) -> Vec3 {
    let (sin_phi, cos_phi) = phi.sin_cos();
    let s = sin_theta.clamp(-1.0, 1.0);
    Vec3::new(s * cos_phi, s * sin_phi, cos_theta.clamp(-1.0, 1.0))
}

/// The azimuth of `w` about `+z` in `[0, 2π)`.
#[inline]
pub fn spherical_phi(w: Vec3) -> f32 {
    let p = w.y.atan2(w.x);
    if p < 0.0 { p + TAU } else { p }
}

/// Clamps a recovered sample coordinate into `[0, 1)`: the inverses may land a rounding error
/// outside the square.
#[inline]
fn clamp_unit(x: f32) -> f32 {
    x.clamp(0.0, 1.0 - f32::EPSILON / 2.0)
}

// ---------------------------------------------------------------------------------------------
// Disks

/// Shirley–Chiu concentric map of the square onto the unit disk: concentric squares go to
/// concentric circles, so strata stay compact (pbrt-v4 `SampleUniformDiskConcentric`).
pub fn sample_uniform_disk_concentric(u: Vec2) -> Vec2 {
    // Map u to [-1, 1]² and handle the degenerate origin.
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    // Apply the concentric mapping: the larger coordinate is the radius.
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, FRAC_PI_4 * (o.y / o.x))
    } else {
        (o.y, FRAC_PI_2 - FRAC_PI_4 * (o.x / o.y))
    };
    let (s, c) = theta.sin_cos();
    r * Vec2::new(c, s)
}

/// Density of [`sample_uniform_disk_concentric`] and [`sample_uniform_disk_polar`] with respect
/// to area: `1/π` inside the unit disk, 0 outside.
pub fn uniform_disk_pdf(p: Vec2) -> f32 {
    if p.length_squared() <= 1.0 {
        FRAC_1_PI
    } else {
        0.0
    }
}

/// Inverse of [`sample_uniform_disk_concentric`] (pbrt-v4 `InvertUniformDiskConcentricSample`).
pub fn invert_uniform_disk_concentric(p: Vec2) -> Vec2 {
    let theta = p.y.atan2(p.x);
    let r = p.length();
    let (ux, uy);
    if theta.abs() < FRAC_PI_4 || theta.abs() > 3.0 * FRAC_PI_4 {
        // The x coordinate was the (signed) radius; undo θ = π/4 · y/x.
        let rs = r.copysign(p.x);
        ux = rs;
        uy = if p.x < 0.0 {
            if p.y < 0.0 {
                (PI + theta) * rs / FRAC_PI_4
            } else {
                (theta - PI) * rs / FRAC_PI_4
            }
        } else {
            theta * rs / FRAC_PI_4
        };
    } else {
        // The y coordinate was the (signed) radius; undo θ = π/2 − π/4 · x/y.
        let rs = r.copysign(p.y);
        uy = rs;
        ux = if p.y < 0.0 {
            -(FRAC_PI_2 + theta) * rs / FRAC_PI_4
        } else {
            (FRAC_PI_2 - theta) * rs / FRAC_PI_4
        };
    }
    Vec2::new(clamp_unit((ux + 1.0) / 2.0), clamp_unit((uy + 1.0) / 2.0))
}

/// The polar map of the square onto the unit disk, `r = √u₀`, `φ = 2πu₁` (pbrt-v4
/// `SampleUniformDiskPolar`): more distortion than the concentric map, but the radius depends on
/// `u₀` alone, which visible-normal sampling exploits.
pub fn sample_uniform_disk_polar(u: Vec2) -> Vec2 {
    let r = u.x.sqrt();
    let (s, c) = (TAU * u.y).sin_cos();
    r * Vec2::new(c, s)
}

/// Inverse of [`sample_uniform_disk_polar`].
pub fn invert_uniform_disk_polar(p: Vec2) -> Vec2 {
    let phi = spherical_phi(Vec3::new(p.x, p.y, 0.0));
    Vec2::new(clamp_unit(p.length_squared()), clamp_unit(phi / TAU))
}

// ---------------------------------------------------------------------------------------------
// Hemispheres and spheres

/// Uniform direction on the `z ≥ 0` hemisphere: `z = u₀`, `φ = 2πu₁`.
pub fn sample_uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    spherical_direction(safe_sqrt(1.0 - z * z), z, TAU * u.y)
}

/// Density of [`sample_uniform_hemisphere`] per steradian: `1/(2π)` for `w.z ≥ 0`, else 0.
pub fn uniform_hemisphere_pdf(w: Vec3) -> f32 {
    if w.z >= 0.0 { 0.5 * FRAC_1_PI } else { 0.0 }
}

/// Inverse of [`sample_uniform_hemisphere`].
pub fn invert_uniform_hemisphere(w: Vec3) -> Vec2 {
    Vec2::new(clamp_unit(w.z), clamp_unit(spherical_phi(w) / TAU))
}

/// Cosine-weighted direction on the `z ≥ 0` hemisphere (Malley's method: a uniform point of the
/// concentric disk lifted to the hemisphere).
pub fn sample_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = sample_uniform_disk_concentric(u);
    let z = safe_sqrt(1.0 - d.length_squared());
    Vec3::new(d.x, d.y, z)
}

/// Density of [`sample_cosine_hemisphere`] per steradian: `cos θ/π` for `cos θ ≥ 0`, else 0.
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    if cos_theta >= 0.0 {
        cos_theta * FRAC_1_PI
    } else {
        0.0
    }
}

/// Inverse of [`sample_cosine_hemisphere`]: project onto the disk, invert the concentric map.
pub fn invert_cosine_hemisphere(w: Vec3) -> Vec2 {
    invert_uniform_disk_concentric(Vec2::new(w.x, w.y))
}

/// Uniform direction on the unit sphere: `z = 1 − 2u₀`, `φ = 2πu₁`.
pub fn sample_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    spherical_direction(safe_sqrt(1.0 - z * z), z, TAU * u.y)
}

/// Density of [`sample_uniform_sphere`] per steradian: `1/(4π)`.
pub fn uniform_sphere_pdf() -> f32 {
    0.25 * FRAC_1_PI
}

/// Inverse of [`sample_uniform_sphere`].
pub fn invert_uniform_sphere(w: Vec3) -> Vec2 {
    Vec2::new(
        clamp_unit((1.0 - w.z) / 2.0),
        clamp_unit(spherical_phi(w) / TAU),
    )
}

/// Uniform direction in the cone of half-angle `θ_max` around `+z` (given as `cos θ_max`):
/// `cos θ = (1 − u₀) + u₀ cos θ_max`, `φ = 2πu₁`.
pub fn sample_uniform_cone(u: Vec2, cos_theta_max: f32) -> Vec3 {
    let cos_theta = (1.0 - u.x) + u.x * cos_theta_max;
    spherical_direction(safe_sqrt(1.0 - cos_theta * cos_theta), cos_theta, TAU * u.y)
}

/// Density of [`sample_uniform_cone`] per steradian inside the cone, `1/(2π(1 − cos θ_max))`
/// (0 outside). A cone of zero width is a delta distribution and has no density: the result is
/// then infinite, and callers treat such cones as point lights.
pub fn uniform_cone_pdf(w: Vec3, cos_theta_max: f32) -> f32 {
    if w.z >= cos_theta_max {
        1.0 / (TAU * (1.0 - cos_theta_max))
    } else {
        0.0
    }
}

/// Inverse of [`sample_uniform_cone`]. A cone of zero width (`cos θ_max = 1`) sends every
/// `u₀` to the axis; its inverse then returns `u₀ = 0`, one of the preimages (the division
/// `(1 − cos θ)/(1 − cos θ_max)` would be 0/0).
pub fn invert_uniform_cone(w: Vec3, cos_theta_max: f32) -> Vec2 {
    let width = 1.0 - cos_theta_max;
    let u0 = if width > 0.0 {
        (1.0 - w.z) / width
    } else {
        0.0
    };
    Vec2::new(clamp_unit(u0), clamp_unit(spherical_phi(w) / TAU))
}

/// Direction on the `z ≥ 0` hemisphere with density ∝ `cosⁿ θ` (the lobe of the normalised
/// Phong BRDF around its axis): `cos θ = u₀^{1/(n+1)}`, `φ = 2πu₁`. `n ≥ 0`; `n = 0` is the
/// uniform hemisphere, `n = 1` the cosine-weighted one.
pub fn sample_cosine_power_lobe(u: Vec2, exponent: f32) -> Vec3 {
    let cos_theta = u.x.powf(1.0 / (exponent + 1.0));
    spherical_direction(safe_sqrt(1.0 - cos_theta * cos_theta), cos_theta, TAU * u.y)
}

/// Density of [`sample_cosine_power_lobe`] per steradian: `(n+1)/(2π) cosⁿ θ` for `cos θ ≥ 0`.
pub fn cosine_power_lobe_pdf(cos_theta: f32, exponent: f32) -> f32 {
    if cos_theta >= 0.0 {
        (exponent + 1.0) * 0.5 * FRAC_1_PI * cos_theta.powf(exponent)
    } else {
        0.0
    }
}

/// Inverse of [`sample_cosine_power_lobe`].
pub fn invert_cosine_power_lobe(w: Vec3, exponent: f32) -> Vec2 {
    Vec2::new(
        clamp_unit(w.z.max(0.0).powf(exponent + 1.0)),
        clamp_unit(spherical_phi(w) / TAU),
    )
}

// ---------------------------------------------------------------------------------------------
// Triangles

/// Uniform barycentric coordinates `(b₀, b₁, b₂)` on a triangle, by the low-distortion warp of
/// Heitz (2019) used in pbrt-v4 `SampleUniformTriangle` (no square root, and strata of the
/// square stay compact on the triangle). The point is `b₀p₀ + b₁p₁ + b₂p₂`.
pub fn sample_uniform_triangle(u: Vec2) -> [f32; 3] {
    let (b0, b1) = if u.x < u.y {
        let b0 = u.x / 2.0;
        (b0, u.y - b0)
    } else {
        let b1 = u.y / 2.0;
        (u.x - b1, b1)
    };
    [b0, b1, 1.0 - b0 - b1]
}

/// Density of [`sample_uniform_triangle`] with respect to area on a triangle of area `area`:
/// `1/area`. (With respect to the barycentric `(b₀, b₁)` plane it is 2.)
pub fn uniform_triangle_pdf(area: f32) -> f32 {
    1.0 / area
}

/// Inverse of [`sample_uniform_triangle`] (pbrt-v4 `InvertUniformTriangle`).
pub fn invert_uniform_triangle(b: [f32; 3]) -> Vec2 {
    let u = if b[0] > b[1] {
        // b₀ = u₀ − u₁/2, b₁ = u₁/2.
        Vec2::new(b[0] + b[1], 2.0 * b[1])
    } else {
        // b₁ = u₁ − u₀/2, b₀ = u₀/2.
        Vec2::new(2.0 * b[0], b[1] + b[0])
    };
    Vec2::new(clamp_unit(u.x), clamp_unit(u.y))
}

// ---------------------------------------------------------------------------------------------
// Multiple importance sampling

/// Veach's power heuristic with β = 2: the MIS weight of a sample drawn from strategy `f`
/// (`nf` samples, density `f_pdf`) when strategy `g` could also have produced it.
pub fn power_heuristic(nf: f32, f_pdf: f32, ng: f32, g_pdf: f32) -> f32 {
    let f = nf * f_pdf;
    let g = ng * g_pdf;
    if f.is_infinite() {
        return 1.0;
    }
    if f == 0.0 && g == 0.0 {
        return 0.0;
    }
    (f * f) / (f * f + g * g)
}

/// Veach's balance heuristic: `nf·f_pdf / (nf·f_pdf + ng·g_pdf)`.
pub fn balance_heuristic(nf: f32, f_pdf: f32, ng: f32, g_pdf: f32) -> f32 {
    let f = nf * f_pdf;
    let g = ng * g_pdf;
    if f.is_infinite() {
        return 1.0;
    }
    if f == 0.0 && g == 0.0 {
        return 0.0;
    }
    f / (f + g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{Chi2Test, Rng, chi2_detectable_rms, integrate_sphere};

    /// Number of χ² checks in this file (5 direction warps, 2 disks, the triangle), for the
    /// Šidák correction of α = 0.01.
    const TESTS: u32 = 8;

    /// Samples per χ² test. With the 101 × 50 spherical histogram (≤ 5050 cells, fewer where
    /// the density vanishes) this is 2000 expected hits per steradian-sized region, and the
    /// test rejects, with probability ≥ 0.99, a density whose relative error has an RMS of at
    /// least `chi2_detectable_rms(N, dof, α)` ≈ 2.0 % (computed in `chi2_power_is_stated`).
    const N: usize = 1_000_000;

    fn run_sphere_chi2(
        name: &str,
        seed: u64,
        sample: impl Fn(Vec2) -> Option<Vec3>,
        pdf: impl Fn(Vec3) -> f32,
    ) {
        let mut rng = Rng::new(seed);
        let t = Chi2Test::spherical(N, |_| {
            let u = rng.next_vec2();
            sample(u)
        });
        t.check_sphere(name, pdf, 0.01, TESTS);
    }

    #[test]
    fn uniform_hemisphere_chi2() {
        run_sphere_chi2(
            "uniform_hemisphere",
            1,
            |u| Some(sample_uniform_hemisphere(u)),
            uniform_hemisphere_pdf,
        );
    }

    #[test]
    fn cosine_hemisphere_chi2() {
        run_sphere_chi2(
            "cosine_hemisphere",
            2,
            |u| Some(sample_cosine_hemisphere(u)),
            |w| cosine_hemisphere_pdf(w.z),
        );
    }

    #[test]
    fn uniform_sphere_chi2() {
        run_sphere_chi2(
            "uniform_sphere",
            3,
            |u| Some(sample_uniform_sphere(u)),
            |_| uniform_sphere_pdf(),
        );
    }

    #[test]
    fn uniform_cone_chi2() {
        // A 40° cone: wide enough for ~300 cells of the histogram to be inside it.
        let cos_max = 40f32.to_radians().cos();
        run_sphere_chi2(
            "uniform_cone",
            4,
            |u| Some(sample_uniform_cone(u, cos_max)),
            |w| uniform_cone_pdf(w, cos_max),
        );
    }

    #[test]
    fn cosine_power_lobe_chi2() {
        // n = 20 is a moderately glossy Phong lobe (half of the mass within ~14° of the axis).
        run_sphere_chi2(
            "cosine_power_lobe",
            5,
            |u| Some(sample_cosine_power_lobe(u, 20.0)),
            |w| cosine_power_lobe_pdf(w.z, 20.0),
        );
    }

    /// The disks and the triangle are tested as 2D densities in a parameterisation where their
    /// boundary is the rectangle's boundary (the trapezoid rule of the expected counts is then
    /// exact at the edges, instead of smearing a circle or a diagonal across cells):
    /// disk points as `(φ, r²) ∈ [−π, π] × [0, 1]`, whose area element is `dA = ½ dφ d(r²)`, and
    /// triangle points `b₁e₁ + b₂e₂` as `(s, t) = (b₁ + b₂, b₂/(b₁ + b₂))`, with `dA = s ds dt`.
    /// Same N as above, 51 × 51 cells (dof ≈ 2600): detectable RMS error ≈ 2.0 %.
    #[test]
    fn disks_and_triangle_chi2() {
        let to_polar = |p: Vec2| Some(Vec2::new(p.y.atan2(p.x), p.length_squared()));
        let polar_pdf = |q: Vec2| {
            let r = q.y.max(0.0).sqrt();
            // Shrunk by 1e-6 so that the rim r² = 1 does not round outside the disk.
            0.5 * uniform_disk_pdf(Vec2::new(r * q.x.cos(), r * q.x.sin()) * (1.0 - 1e-6))
        };
        let pi = std::f64::consts::PI;
        let mut rng = Rng::new(6);
        let t = Chi2Test::planar(N, [-pi, 0.0], [pi, 1.0], 51, |_| {
            to_polar(sample_uniform_disk_concentric(rng.next_vec2()))
        });
        t.check_planar("disk_concentric", polar_pdf, 0.01, TESTS);
        let t = Chi2Test::planar(N, [-pi, 0.0], [pi, 1.0], 51, |_| {
            to_polar(sample_uniform_disk_polar(rng.next_vec2()))
        });
        t.check_planar("disk_polar", polar_pdf, 0.01, TESTS);
        // The triangle (0,0), (1,0), (0,1) of area 1/2: the point is b₁·(1,0) + b₂·(0,1).
        let t = Chi2Test::planar(N, [0.0, 0.0], [1.0, 1.0], 51, |_| {
            let b = sample_uniform_triangle(rng.next_vec2());
            let s = b[1] + b[2];
            Some(Vec2::new(s, if s > 0.0 { b[2] / s } else { 0.0 }))
        });
        t.check_planar("triangle", |q| q.x * uniform_triangle_pdf(0.5), 0.01, TESTS);
    }

    #[test]
    fn warps_pdfs_integrate_to_one() {
        // The integration rule (`integrate_sphere`: midpoint in φ, midpoint in cos θ on a
        // 2000 × 2000 grid) is exact for densities that are polynomial of degree ≤ 1 in cos θ
        // (measured error 4e-8, the f32 evaluation), and measured 1.9e-4 for the cone (its
        // step edge cuts a row of cells) and 1.8e-5 for the n = 20 lobe: under the 1e-3 asked.
        let cos_max = 40f32.to_radians().cos();
        let cases: [(&str, &dyn Fn(Vec3) -> f32); 5] = [
            ("uniform_hemisphere", &uniform_hemisphere_pdf),
            ("cosine_hemisphere", &|w: Vec3| cosine_hemisphere_pdf(w.z)),
            ("uniform_sphere", &|_| uniform_sphere_pdf()),
            ("uniform_cone", &|w| uniform_cone_pdf(w, cos_max)),
            ("cosine_power_lobe", &|w: Vec3| {
                cosine_power_lobe_pdf(w.z, 20.0)
            }),
        ];
        for (name, pdf) in cases {
            let integral = integrate_sphere(2000, pdf);
            assert!((integral - 1.0).abs() < 1e-3, "{name}: ∫pdf = {integral}");
        }
    }

    #[test]
    fn warps_invert_round_trip() {
        // Each inverse must give back u within 1e-5 (the bound). Measured worst cases
        // over 1e5 random u: ~2e-6 (cone and lobe, from the powf and the 1 − z cancellation),
        // ~5e-7 for the others.
        let mut rng = Rng::new(7);
        let cos_max = 40f32.to_radians().cos();
        let mut worst = [0f32; 8];
        for _ in 0..100_000 {
            let u = rng.next_vec2();
            let errs = [
                (invert_uniform_hemisphere(sample_uniform_hemisphere(u)) - u).abs(),
                (invert_cosine_hemisphere(sample_cosine_hemisphere(u)) - u).abs(),
                (invert_uniform_sphere(sample_uniform_sphere(u)) - u).abs(),
                (invert_uniform_cone(sample_uniform_cone(u, cos_max), cos_max) - u).abs(),
                (invert_cosine_power_lobe(sample_cosine_power_lobe(u, 20.0), 20.0) - u).abs(),
                (invert_uniform_disk_concentric(sample_uniform_disk_concentric(u)) - u).abs(),
                (invert_uniform_disk_polar(sample_uniform_disk_polar(u)) - u).abs(),
                (invert_uniform_triangle(sample_uniform_triangle(u)) - u).abs(),
            ];
            for (w, e) in worst.iter_mut().zip(errs) {
                // φ wraps around: u₁ near 0 and near 1 are the same direction.
                let ey = e.y.min(1.0 - e.y);
                *w = w.max(e.x.max(ey));
            }
        }
        for (i, w) in worst.iter().enumerate() {
            assert!(*w < 1e-5, "warp {i}: worst round-trip error {w}");
        }
        // The zero-width cone (cos θ_max = 1) samples the axis for every u; its inverse is a
        // valid preimage (u₀ = 0, φ kept) instead of NaN.
        for u in [Vec2::ZERO, Vec2::new(0.7, 0.25)] {
            let w = sample_uniform_cone(u, 1.0);
            assert_eq!(w.z, 1.0);
            let back = invert_uniform_cone(w, 1.0);
            assert!(back.is_finite() && back.x == 0.0, "{back}");
            assert_eq!(sample_uniform_cone(back, 1.0), w);
        }
    }

    #[test]
    fn warps_stay_in_domain_at_corners() {
        // The corners and edges of the square, where the maps have their singular points.
        let e = 1.0 - f32::EPSILON / 2.0;
        for &u in &[
            Vec2::ZERO,
            Vec2::new(e, e),
            Vec2::new(0.0, e),
            Vec2::new(e, 0.0),
            Vec2::splat(0.5),
        ] {
            for w in [
                sample_uniform_hemisphere(u),
                sample_cosine_hemisphere(u),
                sample_uniform_sphere(u),
                sample_uniform_cone(u, 0.5),
                sample_cosine_power_lobe(u, 100.0),
            ] {
                assert!(w.is_finite(), "{u:?} → {w:?}");
                // Unit length to a few ulps (measured ≤ 2.4e-7 off).
                assert!((w.length() - 1.0).abs() < 1e-6, "{u:?} → |{w:?}| ≠ 1");
            }
            let b = sample_uniform_triangle(u);
            assert!(b.iter().all(|x| (0.0..=1.0).contains(x)), "{b:?}");
            assert!(sample_uniform_disk_concentric(u).length() <= 1.0 + 1e-6);
        }
    }

    #[test]
    fn heuristics_weights_sum_to_one() {
        // Two strategies' weights for the same sample must add to 1 (up to rounding, 1e-6).
        for &(a, b) in &[(0.3f32, 2.0f32), (1e-3, 1e3), (5.0, 5.0)] {
            let s = power_heuristic(1.0, a, 1.0, b) + power_heuristic(1.0, b, 1.0, a);
            assert!((s - 1.0).abs() < 1e-6);
            let s = balance_heuristic(1.0, a, 1.0, b) + balance_heuristic(1.0, b, 1.0, a);
            assert!((s - 1.0).abs() < 1e-6);
        }
        assert_eq!(power_heuristic(1.0, f32::INFINITY, 1.0, 1.0), 1.0);
        assert_eq!(power_heuristic(1.0, 0.0, 1.0, 0.0), 0.0);
    }

    #[test]
    fn chi2_power_is_stated() {
        // The harness must reject a wrong density it is given (otherwise these tests could not
        // fail): cosine samples against a pdf tilted by ±3 % (1 + 0.03·(2 cos θ − 4/3) keeps the
        // integral at 1). The RMS relative error of that tilt is 0.03·√(2/9) ≈ 1.4 %, under the
        // 2.0 % stated above, so this is a check of the power beyond its guaranteed range.
        let mut rng = Rng::new(8);
        let t = Chi2Test::spherical(N, |_| Some(sample_cosine_hemisphere(rng.next_vec2())));
        let tilted = |w: Vec3| cosine_hemisphere_pdf(w.z) * (1.0 + 0.03 * (2.0 * w.z - 4.0 / 3.0));
        let r = t.evaluate_sphere(tilted);
        assert!(
            r.p_value < 1e-4,
            "a 3 % tilt went undetected: p = {} (χ² = {}, dof = {})",
            r.p_value,
            r.statistic,
            r.dof
        );
        // And the stated detectable RMS error for this test size.
        // And the stated detectable RMS error for this test size (computed 0.0202 for the
        // ≈ 3000 dof of a hemispherical density; 0.021 is that value rounded up).
        let rms = chi2_detectable_rms(N, r.dof, 0.01 / TESTS as f64);
        assert!(rms < 0.021, "detectable RMS error {rms}");
    }
}
