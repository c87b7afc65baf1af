//! Tests of the lights: hand values for the delta lights, closed-form irradiance for the area
//! lights (Lambert's polygon formula, the disk and sphere formulas), χ² of the sampled points
//! against `pdf_li`, and the bad-input refusals.

use super::*;
use crate::testing::{Chi2Test, Rng};
use glam::DVec3;

/// χ² tests in this file, for the Šidák correction of α = 0.01.
const TESTS: u32 = 6;

/// Samples per χ² test. The histograms have 51 × 51 cells (dof ≈ 2600), so a point density
/// off by an RMS relative error ≥ 2.0 % is rejected with probability ≥ 0.99 (the
/// `chi2_detectable_rms` bound of `testing.rs`, computed for this N and dof).
const N: usize = 1_000_000;

fn ok<T>(r: Result<T, LightingError>) -> T {
    r.unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn point_light_inverse_square() {
    // I = (4, 2, 1) at distance 2: Iₚ = I/4 exactly (powers of two), from the light.
    let l = ok(Light::point(
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(4.0, 2.0, 1.0),
    ));
    let s = l
        .sample_li(Vec3::ZERO, Vec2::ZERO)
        .unwrap_or_else(|| panic!("no sample"));
    assert_eq!(s.li, Vec3::new(1.0, 0.5, 0.25));
    assert_eq!(s.wi, Vec3::Z);
    assert_eq!(s.distance, 2.0);
    assert!(s.delta && l.pdf_li(Vec3::ZERO, Vec3::Z) == 0.0);
    // The course's I_p as given: no attenuation.
    let l = l.with_attenuation(Attenuation::NONE);
    let s = l
        .sample_li(Vec3::ZERO, Vec2::ZERO)
        .unwrap_or_else(|| panic!("no sample"));
    assert_eq!(s.li, Vec3::new(4.0, 2.0, 1.0));
}

#[test]
fn directional_light_parallel_rays() {
    // Same direction and irradiance at every point ("les rayons frappent la surface au même
    // angle").
    let l = ok(Light::directional(Vec3::new(0.0, 0.0, -3.0), Vec3::ONE));
    for p in [Vec3::ZERO, Vec3::new(100.0, -5.0, 7.0)] {
        let s = l
            .sample_li(p, Vec2::ZERO)
            .unwrap_or_else(|| panic!("no sample"));
        assert_eq!(s.wi, Vec3::Z);
        assert_eq!(s.li, Vec3::ONE);
        assert!(s.distance.is_infinite() && s.point.is_none());
    }
}

#[test]
fn spot_light_smooth_falloff() {
    // Axis −z from height 1; inner 20°, outer 30°.
    let l = ok(Light::spot(Vec3::Z, -Vec3::Z, 20.0, 30.0, Vec3::ONE))
        .with_attenuation(Attenuation::NONE);
    let at = |deg: f32| {
        let p = Vec3::new(deg.to_radians().tan(), 0.0, 0.0);
        l.sample_li(p, Vec2::ZERO).map_or(0.0, |s| s.li.x)
    };
    // Full inside the inner cone (cos rounding cannot leave [inner, 1] at 10°): exactly 1.
    assert_eq!(at(0.0), 1.0);
    assert_eq!(at(10.0), 1.0);
    assert_eq!(at(35.0), 0.0);
    // Monotone non-increasing across the falloff, strictly inside it.
    let mut prev = 1.0;
    for k in 0..=100 {
        let v = at(20.0 + 10.0 * k as f32 / 100.0);
        assert!(v <= prev + 1e-6, "not monotone at step {k}");
        prev = v;
    }
    let mid = at(25.0);
    assert!(mid > 0.2 && mid < 0.8, "{mid}");
    // C¹ at the ends: smoothstep's slope vanishes, so a step of 0.01° changes it by < 1e-4
    // (the second derivative bound 6/(cos20° − cos30°)² × (Δcos)² ≈ 1.5e-6 for Δθ = 0.01°).
    assert!(1.0 - at(20.01) < 1e-4);
    assert!(at(29.99) < 1e-4);
}

/// Irradiance at the origin (normal +z) from a polygon of radiance L, by Lambert's formula
/// `E = L/2 Σ Θᵢ (n·Γ̂ᵢ)`, Θᵢ the angle between the unit vectors to consecutive vertices and Γ̂ᵢ
/// the unit normal of their plane; in f64. Valid for a polygon entirely above the horizon.
fn lambert_polygon_irradiance(vertices: &[DVec3], radiance: f64) -> f64 {
    let mut sum = 0.0;
    for i in 0..vertices.len() {
        let a = vertices[i].normalize();
        let b = vertices[(i + 1) % vertices.len()].normalize();
        let theta = a.dot(b).clamp(-1.0, 1.0).acos();
        sum += theta * a.cross(b).normalize().z;
    }
    (0.5 * radiance * sum).abs()
}

/// Monte Carlo irradiance at the origin (normal +z) with `n` samples: (mean, σ of the mean).
fn estimate_irradiance(light: &Light, n: usize, seed: u64) -> (f64, f64) {
    let mut rng = Rng::new(seed);
    let (mut s1, mut s2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let v = light
            .sample_li(Vec3::ZERO, rng.next_vec2())
            .map_or(0.0, |s| (s.weight(1.0).x * s.wi.z.max(0.0)) as f64);
        s1 += v;
        s2 += v * v;
    }
    let mean = s1 / n as f64;
    let var = (s2 / n as f64 - mean * mean).max(0.0);
    (mean, (var / n as f64).sqrt())
}

#[test]
fn rectangle_irradiance_matches_lambert_formula() {
    // A 2 × 1 rectangle, tilted and off-axis, above the point, facing down toward it.
    // The estimate must lie within 3σ of the closed form (σ estimated from the same samples;
    // 1e5 samples; at a fixed seed this either always passes or always fails, and a correct
    // sampler fails with probability 0.27 %). The f32 geometry adds a bias of ~1e-6 relative,
    // negligible next to σ ≈ 1e-3 relative.
    let corner = Vec3::new(-0.5, -0.3, 1.0);
    let eu = Vec3::new(2.0, 0.0, 0.4);
    let ev = Vec3::new(0.0, 1.0, 0.0);
    // Emission must face the origin: normal eu × ev must point down.
    let (eu, ev) = if eu.cross(ev).z > 0.0 {
        (ev, eu)
    } else {
        (eu, ev)
    };
    let radiance = 3.0;
    let verts = [corner, corner + eu, corner + eu + ev, corner + ev].map(|v| v.as_dvec3());
    let exact = lambert_polygon_irradiance(&verts, radiance as f64);
    for sampling in [AreaSampling::Area, AreaSampling::SolidAngle] {
        let light = ok(AreaLight::rectangle(corner, eu, ev, Vec3::splat(radiance)))
            .with_sampling(sampling)
            .into_light();
        let (est, sigma) = estimate_irradiance(&light, 100_000, 31);
        assert!(
            (est - exact).abs() < 3.0 * sigma,
            "{sampling:?}: {est} ± {sigma} vs Lambert {exact}"
        );
        // The estimate is not trivially wide: σ is under 1 % of E for both strategies
        // (measured 0.2–0.4 %).
        assert!(sigma < 0.01 * exact, "{sampling:?}: σ = {sigma}");
    }
    // The same rectangle as a two-triangle mesh, area-sampled: same irradiance.
    let c = [corner, corner + eu, corner + eu + ev, corner + ev];
    let mesh = ok(AreaLight::mesh(
        &[[c[0], c[1], c[2]], [c[0], c[2], c[3]]],
        Vec3::splat(radiance),
    ))
    .into_light();
    let (est, sigma) = estimate_irradiance(&mesh, 100_000, 32);
    assert!(
        (est - exact).abs() < 3.0 * sigma,
        "mesh: {est} ± {sigma} vs {exact}"
    );
}

#[test]
fn disk_and_sphere_irradiance_closed_forms() {
    // Disk of radius R at height h, parallel, centred above: E = πL R²/(h² + R²).
    let (r, h, l) = (0.7f64, 1.3f64, 2.0f64);
    let disk = ok(AreaLight::disk(
        Vec3::new(0.0, 0.0, h as f32),
        -Vec3::Z,
        r as f32,
        Vec3::splat(l as f32),
    ))
    .into_light();
    let exact = std::f64::consts::PI * l * r * r / (h * h + r * r);
    let (est, sigma) = estimate_irradiance(&disk, 100_000, 33);
    assert!(
        (est - exact).abs() < 3.0 * sigma,
        "disk: {est} ± {sigma} vs {exact}"
    );
    // Sphere of radius R at distance d on the normal (wholly above the horizon):
    // E = πL (R/d)², for both strategies (from outside: cone or area sampling).
    let (r, d) = (0.5f64, 2.0f64);
    let exact = std::f64::consts::PI * l * (r / d).powi(2);
    for sampling in [AreaSampling::Area, AreaSampling::SolidAngle] {
        let s = ok(AreaLight::sphere(
            Vec3::new(0.0, 0.0, d as f32),
            r as f32,
            Vec3::splat(l as f32),
        ))
        .with_sampling(sampling)
        .into_light();
        let (est, sigma) = estimate_irradiance(&s, 100_000, 34);
        assert!(
            (est - exact).abs() < 3.0 * sigma,
            "sphere {sampling:?}: {est} ± {sigma} vs {exact}"
        );
    }
}

#[test]
fn sphere_light_irradiance_close_to_the_surface() {
    // The shaded point at the origin (normal +z) just outside a unit sphere of radiance 1
    // centred at (0, 0, d): the sphere subtends a cone wholly above the horizon, so
    // E = π sin²θ_max = π/d². Close to the surface the f32 cone trigonometry used to cancel
    // (√(1 − cos²α) with cos α ≈ 1 amplified by R/ε): bias +29 % at d = 1.0001, +0.14 % at
    // 1.001; below 1.0001 area sampling took over, whose heavy tail read 0.004 instead of 3.14.
    // The estimator is 2π(1 − cos θ_max)·cos θ with cos θ uniform on [cos θ_max, 1]: relative
    // σ ≈ 0.58/√n per sample at the hemisphere limit, so 1e5 samples give σ ≈ 0.2 % and the
    // estimate must lie within 4σ (a correct sampler fails with probability 6e-5). The point
    // returned must also be on the sphere and along wi at the returned distance (f32 rounding
    // of coordinates ≈ 1: a few 1e-7; asserted 1e-5).
    for (k, d) in [1.000_01f32, 1.0001, 1.001, 1.01].into_iter().enumerate() {
        let center = Vec3::new(0.0, 0.0, d);
        let light = ok(AreaLight::sphere(center, 1.0, Vec3::ONE)).into_light();
        let (est, sigma) = estimate_irradiance(&light, 100_000, 60 + k as u64);
        let exact = std::f64::consts::PI / (d as f64 * d as f64);
        assert!(
            (est - exact).abs() < 4.0 * sigma && sigma < 0.01 * exact,
            "d = {d}: {est} ± {sigma} vs π/d² = {exact}"
        );
        let mut rng = Rng::new(70 + k as u64);
        for _ in 0..1000 {
            let s = light
                .sample_li(Vec3::ZERO, rng.next_vec2())
                .unwrap_or_else(|| panic!("d = {d}: no sample"));
            let y = s.point.unwrap_or_else(|| panic!("no point"));
            assert!(
                ((y - center).length() - 1.0).abs() < 1e-5,
                "d = {d}: {y} off the sphere"
            );
            assert!(
                (y - s.distance * s.wi).length() < 1e-5,
                "d = {d}: {y} not along wi"
            );
        }
    }
}

/// Solid angle of the triangle `a, b, c` seen from the origin (Van Oosterom and Strackee
/// 1983), in f64: `tan(Ω/2) = |a·(b×c)| / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|)`.
fn triangle_solid_angle(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let num = a.dot(b.cross(c)).abs();
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * num.atan2(den)
}

#[test]
fn area_lights_sample_pdf_matches_pdf_li() {
    // Every sample's density is checked twice, with no sample skipped:
    //
    // 1. Against `pdf_li` of the returned direction (what MIS evaluates for the same
    //    direction found by BSDF sampling). The sphere derives point, normal and density from
    //    the returned f32 direction in both functions, so they agree exactly, even at the
    //    silhouette (where re-intersecting an f32 ray used to disagree ×100 with the density
    //    of the point it was aimed at). The planar emitters re-intersect the ray in f32: the
    //    point moves by a few ulps of |y| ≈ 2 (≈ 1e-6), which moves cos θ' by ≈ 1e-6/R, so
    //    the relative error is bounded by 1e-4 + 4e-6/cos θ' (the 1e-4 covers the acos-based
    //    solid angle of the spherical rectangle, measured ≤ 3e-5).
    // 2. Against an independent f64 evaluation in this test from the returned point and
    //    normal: `|y|²/(|n·wi| A)` for area sampling, `1/(2π(1 − √(1 − R²/d²)))` for the
    //    sphere's cone, `1/Ω` by Van Oosterom–Strackee for the spherical rectangle. The
    //    returned f32 point (|y| ≤ 3) and normal are rounded by ≤ 2e-7 absolute per
    //    coordinate, which moves |y|² by ≤ 4e-7 relative and n·wi by ≤ 4e-7 absolute, so the
    //    relative error is ≤ 1e-5 + 1e-6/cos θ' (the 1e-5 also covers the f32 density
    //    arithmetic of the planar lights, ≈ 1e-6, and the spherical rectangle's acos, 3e-5,
    //    is given 1e-4 as above). Measured (seed 35): planar lights ≤ 5.5e-7 against
    //    `pdf_li` and ≤ 2.3e-7 against the independent density; the area-sampled sphere
    //    reaches cos θ' = 3.3e-5 with an independent error of 1.3e-4, i.e. 2.7e-7/cos θ'.
    let sphere_c = Vec3::new(0.0, 0.5, 2.0);
    let rect = |s| {
        ok(AreaLight::rectangle(
            Vec3::new(-1.0, -1.0, 1.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(1.5, 0.0, 0.0),
            Vec3::ONE,
        ))
        .with_sampling(s)
    };
    let lights = [
        rect(AreaSampling::SolidAngle),
        rect(AreaSampling::Area),
        ok(AreaLight::disk(
            Vec3::new(0.2, 0.0, 1.0),
            Vec3::new(0.0, 0.3, -1.0),
            0.8,
            Vec3::ONE,
        )),
        ok(AreaLight::sphere(sphere_c, 0.6, Vec3::ONE)),
        ok(AreaLight::sphere(sphere_c, 0.6, Vec3::ONE)).with_sampling(AreaSampling::Area),
        ok(AreaLight::mesh(
            &[[
                Vec3::new(-1.0, 0.0, 1.0),
                Vec3::new(0.0, 1.0, 1.5),
                Vec3::new(1.0, 0.0, 1.0),
            ]],
            Vec3::ONE,
        )),
    ];
    let mut rng = Rng::new(35);
    for (i, light) in lights.iter().enumerate() {
        let independent = |s: &LightSample| -> f64 {
            let y = s.point.unwrap_or_else(|| panic!("no point")).as_dvec3();
            let n = s.normal.unwrap_or_else(|| panic!("no normal")).as_dvec3();
            let w = s.wi.as_dvec3();
            match (&light.emitter, light.sampling) {
                (Emitter::Sphere { center, radius }, AreaSampling::SolidAngle) => {
                    let sin2 = (*radius as f64).powi(2) / center.as_dvec3().length_squared();
                    1.0 / (std::f64::consts::TAU * (1.0 - (1.0 - sin2).sqrt()))
                }
                (
                    Emitter::Rectangle {
                        corner,
                        edge_u,
                        edge_v,
                    },
                    AreaSampling::SolidAngle,
                ) => {
                    let c = [
                        *corner,
                        *corner + *edge_u,
                        *corner + *edge_u + *edge_v,
                        *corner + *edge_v,
                    ]
                    .map(|v| v.as_dvec3());
                    1.0 / (triangle_solid_angle(c[0], c[1], c[2])
                        + triangle_solid_angle(c[0], c[2], c[3]))
                }
                _ => y.length_squared() / (n.dot(w).abs() * light.area() as f64),
            }
        };
        let light_ = Light::Area(light.clone());
        let mut count = 0;
        for _ in 0..10_000 {
            let Some(s) = light_.sample_li(Vec3::ZERO, rng.next_vec2()) else {
                continue;
            };
            count += 1;
            let cos_light = s.normal.map_or(1.0, |n| n.dot(s.wi).abs()) as f64;
            let pdf_li = light_.pdf_li(Vec3::ZERO, s.wi);
            let err_li = (pdf_li as f64 / s.pdf as f64 - 1.0).abs();
            let err_ind = (independent(&s) / s.pdf as f64 - 1.0).abs();
            let sphere = matches!(light.emitter, Emitter::Sphere { .. });
            let tol_li = if sphere { 0.0 } else { 1e-4 + 4e-6 / cos_light };
            let tol_ind = if i == 0 {
                1e-4
            } else {
                1e-5 + 1e-6 / cos_light
            };
            assert!(
                err_li <= tol_li && err_ind <= tol_ind,
                "light {i}: pdf {} vs pdf_li {pdf_li} (tolerance {tol_li:.1e}), independent {} \
                 (tolerance {tol_ind:.1e}), cos θ' = {cos_light}",
                s.pdf,
                independent(&s),
            );
        }
        // Every light faces the origin, so no sample may be lost, except for the area-sampled
        // sphere, whose points on the far side are refused: the visible cap is the fraction
        // (1 − R/d)/2 of the area; the count must be within 4σ of the binomial mean.
        if i == 4 {
            let f = 0.5 * (1.0 - 0.6 / sphere_c.length());
            let sigma = (10_000.0 * f * (1.0 - f)).sqrt();
            assert!(
                (count as f32 - 10_000.0 * f).abs() < 4.0 * sigma,
                "sphere: {count} valid"
            );
        } else {
            assert_eq!(count, 10_000, "light {i}: only {count} valid samples");
        }
    }
}

#[test]
fn one_sided_lights_pdf_li_zero_from_behind() {
    // From behind a one-sided rectangle, disk or mesh, `sample_li` returns nothing, and
    // `pdf_li` must agree (it used to return the density of the back face, which MIS would
    // then weigh against a sample that can never occur). Two-sided, both sides emit.
    let rect = ok(AreaLight::rectangle(
        Vec3::new(-1.0, -1.0, 1.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
        Vec3::ONE,
    ));
    let lights = [
        rect.clone(),
        rect.clone().with_sampling(AreaSampling::Area),
        ok(AreaLight::disk(Vec3::Z, Vec3::Z, 0.8, Vec3::ONE)),
        ok(AreaLight::mesh(
            &[[
                Vec3::new(-1.0, -1.0, 1.0),
                Vec3::new(1.0, -1.0, 1.0),
                Vec3::new(0.0, 1.0, 1.0),
            ]],
            Vec3::ONE,
        )),
    ];
    let mut rng = Rng::new(36);
    for (i, light) in lights.iter().enumerate() {
        // All these emit toward +z (their normal), so the origin, below, is behind them.
        for two_sided in [false, true] {
            let light = Light::Area(light.clone().two_sided(two_sided));
            for _ in 0..200 {
                let u = rng.next_vec2();
                let aim = (Vec3::new(0.3 * (u.x - 0.5), 0.3 * (u.y - 0.5), 1.0)).normalize();
                let pdf = light.pdf_li(Vec3::ZERO, aim);
                let s = light.sample_li(Vec3::ZERO, u);
                assert_eq!(
                    (pdf > 0.0, s.is_some()),
                    (two_sided, two_sided),
                    "light {i}, two-sided {two_sided}: pdf_li {pdf}, sample {s:?}"
                );
            }
        }
    }
}

/// χ² of the *points* a light samples from the origin, in the emitter's own parameters
/// (where the silhouette is the boundary of the histogram, so the trapezoid rule of the
/// expected counts is exact there), against `pdf_li` converted by the Jacobian
/// `dω = cos θ'/r² dA` and the parameterisation's `dA/d(a, b)`.
fn chi2_light_points(
    name: &str,
    light: &Light,
    bounds: ([f64; 2], [f64; 2]),
    to_param: impl Fn(Vec3) -> Vec2,
    from_param: impl Fn(Vec2) -> (Vec3, Vec3),
    area_per_param: f32,
    seed: u64,
) {
    let mut rng = Rng::new(seed);
    let t = Chi2Test::planar(N, bounds.0, bounds.1, 51, |_| {
        light
            .sample_li(Vec3::ZERO, rng.next_vec2())
            .and_then(|s| s.point)
            .map(&to_param)
    });
    t.check_planar(
        name,
        |q| {
            let (y, n) = from_param(q);
            let d = y.length();
            let wi = y / d;
            light.pdf_li(Vec3::ZERO, wi) * n.dot(wi).abs() / (d * d) * area_per_param
        },
        0.01,
        TESTS,
    );
}

#[test]
fn rectangle_light_chi2() {
    let corner = Vec3::new(-1.0, -0.7, 0.8);
    let (eu, ev) = (Vec3::new(0.0, 1.4, 0.0), Vec3::new(2.0, 0.0, 0.0));
    for (k, sampling) in [AreaSampling::SolidAngle, AreaSampling::Area]
        .into_iter()
        .enumerate()
    {
        let light = ok(AreaLight::rectangle(corner, eu, ev, Vec3::ONE))
            .with_sampling(sampling)
            .into_light();
        let n = eu.cross(ev).normalize();
        chi2_light_points(
            &format!("rectangle_{sampling:?}"),
            &light,
            ([0.0, 0.0], [1.0, 1.0]),
            |y| {
                let q = y - corner;
                Vec2::new(
                    q.dot(eu) / eu.length_squared(),
                    q.dot(ev) / ev.length_squared(),
                )
            },
            |q| (corner + q.x * eu + q.y * ev, n),
            eu.cross(ev).length(),
            40 + k as u64,
        );
    }
}

#[test]
fn disk_and_mesh_light_chi2() {
    // Disk: (φ, ρ = r²/R²) in the disk's frame, dA = R²/2 dφ dρ.
    let (center, normal, radius) = (
        Vec3::new(0.3, 0.0, 1.0),
        Vec3::new(0.0, 0.4, -1.0).normalize(),
        0.9,
    );
    let (b1, b2) = orthonormal_basis(normal);
    let light = ok(AreaLight::disk(center, normal, radius, Vec3::ONE)).into_light();
    let pi = std::f64::consts::PI;
    chi2_light_points(
        "disk",
        &light,
        ([-pi, 0.0], [pi, 1.0]),
        |y| {
            let q = y - center;
            let (a, b) = (q.dot(b1), q.dot(b2));
            Vec2::new(b.atan2(a), (a * a + b * b) / (radius * radius))
        },
        |q| {
            let r = radius * q.y.max(0.0).sqrt() * (1.0 - 1e-6);
            (center + r * (q.x.cos() * b1 + q.x.sin() * b2), normal)
        },
        radius * radius / 2.0,
        42,
    );
    // Mesh: a unit square split into two triangles of different shapes, in (s, t) of the
    // square (dA = 1 ds dt), area-sampled by the cumulative table.
    let c = [
        Vec3::new(-0.5, -0.5, 1.0),
        Vec3::new(0.5, -0.5, 1.0),
        Vec3::new(0.5, 0.5, 1.0),
        Vec3::new(-0.5, 0.5, 1.0),
    ];
    // Counter-clockwise seen from above: normals +z, so reverse to face the origin below.
    let light = ok(AreaLight::mesh(
        &[[c[0], c[2], c[1]], [c[0], c[3], c[2]]],
        Vec3::ONE,
    ))
    .into_light();
    chi2_light_points(
        "mesh",
        &light,
        ([0.0, 0.0], [1.0, 1.0]),
        |y| Vec2::new(y.x + 0.5, y.y + 0.5),
        |q| (Vec3::new(q.x - 0.5, q.y - 0.5, 1.0), -Vec3::Z),
        1.0,
        43,
    );
}

#[test]
fn sphere_light_chi2() {
    // Points on the sphere as (φ, cos θ) of the normal about the axis from the sphere toward
    // the origin; the visible cap is cos θ ∈ [R/d, 1], the histogram's bounds.
    let (center, radius) = (Vec3::new(0.0, 0.0, 2.0), 0.8f32);
    let axis = -center.normalize();
    let (b1, b2) = orthonormal_basis(axis);
    let d = center.length();
    let pi = std::f64::consts::PI;
    for (k, sampling) in [AreaSampling::SolidAngle, AreaSampling::Area]
        .into_iter()
        .enumerate()
    {
        let light = ok(AreaLight::sphere(center, radius, Vec3::ONE))
            .with_sampling(sampling)
            .into_light();
        // Area sampling also picks points on the far side, which the origin cannot see and
        // `sample_li` refuses (`None`, counted in N but in no cell), so the histogram holds the
        // visible cap only, where both strategies' densities are compared.
        chi2_light_points(
            &format!("sphere_{sampling:?}"),
            &light,
            ([-pi, (radius / d) as f64], [pi, 1.0]),
            |y| {
                let n = (y - center) / radius;
                Vec2::new(n.dot(b2).atan2(n.dot(b1)), n.dot(axis))
            },
            |q| {
                let s = (1.0 - q.y * q.y).max(0.0).sqrt();
                let n = s * q.x.cos() * b1 + s * q.x.sin() * b2 + q.y * axis;
                (center + radius * n, n)
            },
            radius * radius,
            44 + k as u64,
        );
    }
}

#[test]
fn phong_shading_uses_visibility_input() {
    // Two lights, the second "in shadow" according to the caller's visibility: only the first
    // contributes; the ambient light enters as Iₐ. Hand values: light 1 straight above at
    // distance 1 with I = 1: diffuse k_d; ambient 0.5·k_a.
    let phong = ok(Phong::new(
        Vec3::splat(0.2),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::ZERO,
        1.0,
    ));
    let lights = [
        ok(Light::point(Vec3::Z, Vec3::ONE)),
        ok(Light::point(Vec3::new(0.0, 1.0, 1.0), Vec3::splat(7.0))),
        ok(Light::ambient(Vec3::splat(0.5))),
    ];
    let t = shade_phong(&phong, Vec3::ZERO, Vec3::Z, Vec3::Z, &lights, |i, _| {
        if i == 1 { 0.0 } else { 1.0 }
    });
    assert_eq!(t.diffuse, Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(t.ambient, Vec3::splat(0.1));
    // Half visible (a soft shadow-map test): half the diffuse light.
    let t = shade_phong(
        &phong,
        Vec3::ZERO,
        Vec3::Z,
        Vec3::Z,
        &lights[..1],
        |_, _| 0.5,
    );
    assert_eq!(t.diffuse, Vec3::new(0.5, 0.0, 0.0));
}

#[test]
fn far_field_matches_irradiance_when_small() {
    // A small distant rectangle: the far-field point light gives nearly the exact irradiance
    // (relative error O((size/d)²); here size 0.1 at d = 5 → 4e-4, asserted 2e-3).
    let corner = Vec3::new(-0.05, -0.05, 5.0);
    let (eu, ev) = (Vec3::new(0.0, 0.1, 0.0), Vec3::new(0.1, 0.0, 0.0));
    let light = ok(AreaLight::rectangle(corner, eu, ev, Vec3::ONE)).into_light();
    let s = light
        .far_field(Vec3::ZERO)
        .unwrap_or_else(|| panic!("no far field"));
    let verts = [corner, corner + eu, corner + eu + ev, corner + ev].map(|v| v.as_dvec3());
    let exact = lambert_polygon_irradiance(&verts, 1.0);
    let approx = (s.li.x * s.wi.z) as f64;
    assert!((approx / exact - 1.0).abs() < 2e-3, "{approx} vs {exact}");
}

#[test]
fn spot_power_is_exact_integral_of_falloff() {
    // Light::power of a spot is I·∫ falloff dω, by the closed form 2π(1 − (cos_in + cos_out)/2).
    // Reference: the midpoint rule over x = cos θ with 2e5 cells, in f64, of the library's own
    // f32 falloff; its error is O(Δx²·max|f''|/24) ≈ 1e-10·6/(Δcos)² ≤ 1e-7 for the narrowest
    // ramp here, and the f32 smoothstep adds ~1e-7 relative, so 1e-5 relative holds with a wide
    // margin (measured ≤ 3.1e-7, the f32 rounding of the power itself).
    for (inner, outer) in [(20.0f32, 30.0f32), (0.0, 90.0), (10.0, 170.0), (44.0, 45.0)] {
        let l = ok(Light::spot(
            Vec3::ZERO,
            Vec3::Z,
            inner,
            outer,
            Vec3::splat(2.0),
        ));
        let Light::Spot {
            cos_inner,
            cos_outer,
            ..
        } = l
        else {
            panic!("not a spot");
        };
        let n = 200_000;
        let integral: f64 = (0..n)
            .map(|k| {
                let x = -1.0 + (k as f64 + 0.5) * 2.0 / n as f64;
                Light::spot_falloff(cos_inner, cos_outer, x as f32) as f64
            })
            .sum::<f64>()
            * std::f64::consts::TAU
            * 2.0
            / n as f64;
        let power = l.power().unwrap_or_else(|| panic!("no power")).x as f64;
        assert!(
            (power / (2.0 * integral) - 1.0).abs() < 1e-5,
            "{inner}°/{outer}°: {power} vs 2·{integral}"
        );
    }
}

#[test]
fn attenuation_unvalidated_zero_gives_no_light() {
    // All-zero coefficients written directly (Attenuation::new refuses them) used to give
    // 1/0 = ∞ intensity; the factor is now 0 wherever the denominator is not positive.
    let raw = Attenuation {
        constant: 0.0,
        linear: 0.0,
        quadratic: 0.0,
    };
    assert_eq!(raw.factor(2.0), 0.0);
    let negative = Attenuation {
        constant: -1.0,
        ..raw
    };
    assert_eq!(negative.factor(0.5), 0.0);
    let l = ok(Light::point(Vec3::Z, Vec3::ONE)).with_attenuation(raw);
    let s = l
        .sample_li(Vec3::ZERO, Vec2::ZERO)
        .unwrap_or_else(|| panic!("no sample"));
    assert_eq!(s.li, Vec3::ZERO);
    // Valid coefficients are unchanged: 1/(1 + 2 + 4·0.5) = 1/5 at d = 2.
    let a = ok(Attenuation::new(1.0, 1.0, 0.5));
    assert_eq!(a.factor(2.0), 1.0 / 5.0);
}

#[test]
fn lights_reject_bad_input() {
    assert!(matches!(
        Light::directional(Vec3::ZERO, Vec3::ONE),
        Err(LightingError::ZeroDirection { .. })
    ));
    assert!(matches!(
        Light::point(Vec3::ZERO, Vec3::new(f32::NAN, 1.0, 1.0)),
        Err(LightingError::InvalidColor { .. })
    ));
    assert!(Light::point(Vec3::new(f32::INFINITY, 0.0, 0.0), Vec3::ONE).is_err());
    assert!(Light::spot(Vec3::ZERO, Vec3::Z, 40.0, 30.0, Vec3::ONE).is_err());
    assert!(Light::spot(Vec3::ZERO, Vec3::ZERO, 10.0, 30.0, Vec3::ONE).is_err());
    assert!(Light::ambient(-Vec3::ONE).is_err());
    assert!(AreaLight::sphere(Vec3::ZERO, -1.0, Vec3::ONE).is_err());
    assert!(AreaLight::disk(Vec3::ZERO, Vec3::ZERO, 1.0, Vec3::ONE).is_err());
    assert!(
        AreaLight::rectangle(Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::ONE).is_err()
    );
    assert!(AreaLight::rectangle(Vec3::ZERO, Vec3::X, Vec3::ZERO, Vec3::ONE).is_err());
    assert!(matches!(
        AreaLight::mesh(&[[Vec3::ZERO, Vec3::X, Vec3::X * 2.0]], Vec3::ONE),
        Err(LightingError::DegenerateEmitter { .. })
    ));
    assert!(AreaLight::mesh(&[], Vec3::ONE).is_err());
    assert!(Attenuation::new(0.0, 0.0, 0.0).is_err());
    assert!(Attenuation::new(-1.0, 0.0, 1.0).is_err());
}
