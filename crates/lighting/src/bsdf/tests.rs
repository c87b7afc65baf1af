//! BSDF tests: χ² of every non-delta `sample` against its `pdf`, pdf consistency and
//! normalisation, white furnace, reciprocity, the delta lobes' discrete laws, bad input.

use super::*;
use crate::testing::{Chi2Test, Rng, integrate_hemisphere};

/// χ² tests in this file, for the Šidák correction of α = 0.01.
const TESTS: u32 = 6;

/// Samples per χ² test: with the 101 × 50 spherical histogram a reflection lobe covers up to
/// ≈ 2500 cells, so the test detects a density error of RMS ≥ 2.0 % with probability ≥ 0.99
/// (`chi2_detectable_rms` of `testing.rs`; narrower lobes have fewer dof and detect ≈ 1.5 %).
const N: usize = 1_000_000;

fn ok<T>(r: Result<T, LightingError>) -> T {
    r.unwrap_or_else(|e| panic!("{e}"))
}

fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
}

/// The BSDFs with densities, with a `wo` each, as tested by χ².
fn glossy_cases() -> Vec<(&'static str, Bsdf, Vec3)> {
    vec![
        (
            "lambertian",
            ok(Bsdf::lambertian(Vec3::splat(0.8))),
            dir(40.0, 10.0),
        ),
        (
            "phong_n20_30deg",
            ok(Bsdf::phong(Vec3::splat(0.3), Vec3::splat(0.5), 20.0)),
            dir(30.0, 0.0),
        ),
        (
            "phong_n5_70deg_below",
            ok(Bsdf::phong(Vec3::splat(0.2), Vec3::splat(0.6), 5.0)),
            flip_z(dir(70.0, 120.0)),
        ),
        (
            "ggx_a0.3_30deg",
            ok(Bsdf::conductor(0.3, 0.3, Vec3::ONE)),
            dir(30.0, 0.0),
        ),
        (
            "ggx_a0.6_75deg",
            ok(Bsdf::conductor(0.6, 0.6, Vec3::ONE)),
            dir(75.0, 200.0),
        ),
        (
            "ggx_aniso_0.15_0.5_50deg",
            ok(Bsdf::conductor(0.15, 0.5, Vec3::splat(0.9))),
            dir(50.0, 60.0),
        ),
    ]
}

#[test]
fn bsdf_sample_chi2() {
    for (k, (name, bsdf, wo)) in glossy_cases().into_iter().enumerate() {
        let mut rng = Rng::new(100 + k as u64);
        let t = Chi2Test::spherical(N, |_| {
            let uc = rng.next_f32();
            let u = rng.next_vec2();
            bsdf.sample(wo, uc, u, TransportMode::Radiance)
                .map(|s| s.wi)
        });
        t.check_sphere(name, |wi| bsdf.pdf(wo, wi), 0.01, TESTS);
    }
}

/// The density of each glossy case's `sample`, written here from the closed forms in f64,
/// independently of `Bsdf::pdf` (which `sample` itself calls):
/// - Lambert: `|cos θᵢ|/π`;
/// - normalised Phong: `(1 − p_s)|cos θᵢ|/π + p_s (n+1)/(2π) max(0, r·w)ⁿ`, `p_s` the mean
///   `k_s` over the mean `k_d + k_s`, `r` the mirror of `wo` about `+z` taken on the upper
///   side and `w` = `wi` mirrored to the upper side too (both lobes are sampled above and
///   flipped together when `wo` is below);
/// - GGX visible normals (Heitz 2018, eq. 17 and the reflection Jacobian `1/(4|wo·wm|)`):
///   `G₁(wo) D(wm) / (4 cos θₒ)`, with `D`, `Λ` from their definitions.
fn independent_pdf(bsdf: &Bsdf, wo: Vec3, wi: Vec3) -> f64 {
    use std::f64::consts::PI;
    let (wo, wi) = (wo.as_dvec3(), wi.as_dvec3());
    if wo.z * wi.z <= 0.0 {
        return 0.0;
    }
    let up = |w: glam::DVec3| glam::DVec3::new(w.x, w.y, w.z.abs());
    let (wo, wi) = (up(wo), up(wi));
    match *bsdf {
        Bsdf::Lambertian { .. } => wi.z / PI,
        Bsdf::Phong {
            diffuse,
            specular,
            exponent,
        } => {
            let (d, s) = (diffuse.element_sum() as f64, specular.element_sum() as f64);
            let ps = s / (d + s);
            let r = glam::DVec3::new(-wo.x, -wo.y, wo.z);
            let n = exponent as f64;
            let lobe = (n + 1.0) / (2.0 * PI) * r.dot(wi).max(0.0).powf(n);
            (1.0 - ps) * wi.z / PI + ps * lobe
        }
        Bsdf::Conductor { distribution, .. } => {
            let (ax, ay) = (distribution.alpha_x as f64, distribution.alpha_y as f64);
            let wm = (wo + wi).normalize();
            let d = {
                let e = (wm.x / ax).powi(2) + (wm.y / ay).powi(2) + wm.z * wm.z;
                1.0 / (PI * ax * ay * e * e)
            };
            let lambda = {
                let a2t2 = ((wo.x * ax).powi(2) + (wo.y * ay).powi(2)) / (wo.z * wo.z);
                ((1.0 + a2t2).sqrt() - 1.0) / 2.0
            };
            d / (1.0 + lambda) / (4.0 * wo.z)
        }
        _ => unreachable!("delta BSDFs have no density"),
    }
}

#[test]
fn bsdf_sample_pdf_is_pdf_and_weight_consistent() {
    // The pdf returned with a sample equals the closed-form density of that direction written
    // independently in `independent_pdf` (in f64), and `pdf(wo, wi)`, `eval(wo, wi)` exactly
    // (MIS evaluates the same direction through them). Tolerance: the f32 evaluation of the
    // library has relative error ~1e-6 (a few roundings, ×n = 20 through Phong's powf, and
    // the (1 + e)² of D near its peak); measured worst 2.5e-6 (anisotropic GGX; Phong
    // 1.3e-6, Lambert 1e-7; seed 120), asserted 5e-5 relative.
    let mut rng = Rng::new(120);
    for (name, bsdf, wo) in glossy_cases() {
        for _ in 0..10_000 {
            if let Some(s) =
                bsdf.sample(wo, rng.next_f32(), rng.next_vec2(), TransportMode::Radiance)
            {
                let reference = independent_pdf(&bsdf, wo, s.wi);
                let err = (s.pdf as f64 / reference - 1.0).abs();
                assert!(
                    err < 5e-5,
                    "{name}: pdf {} vs closed form {reference}",
                    s.pdf
                );
                assert_eq!(s.pdf, bsdf.pdf(wo, s.wi), "{name}");
                assert_eq!(s.f, bsdf.eval(wo, s.wi), "{name}");
                assert!(s.weight().is_finite(), "{name}");
            }
        }
    }
}

#[test]
fn bsdf_pdfs_integrate_to_valid_fraction() {
    // ∫ pdf dω over the sphere must equal the fraction of samples that are not lost (1 for
    // Lambert; the reflected directions below the horizon are lost for Phong and GGX).
    // Quadrature: 1000 × 2000 midpoint cells in (cos θ, φ) on wo's side; halving the grid changes these
    // integrals by ≤ 4e-6 (measured). The valid fraction comes from 1e6 samples (binomial
    // σ ≤ 5e-4), so the tolerance is 1e-3 + 3σ; measured differences ≤ 3.3e-4. For Lambert
    // the integral alone is checked against 1 at 1e-3 (measured 4e-8).
    let mut rng = Rng::new(121);
    for (name, bsdf, wo) in glossy_cases() {
        let integral = integrate_hemisphere(1000, wo.z > 0.0, |wi| bsdf.pdf(wo, wi));
        let n = 1_000_000;
        let valid = (0..n)
            .filter(|_| {
                bsdf.sample(wo, rng.next_f32(), rng.next_vec2(), TransportMode::Radiance)
                    .is_some()
            })
            .count() as f64
            / n as f64;
        if name == "lambertian" {
            assert!((integral - 1.0).abs() < 1e-3, "{name}: ∫pdf = {integral}");
            assert_eq!(valid, 1.0);
        } else {
            let sigma = (valid * (1.0 - valid) / n as f64).sqrt();
            assert!(
                (integral - valid).abs() < 1e-3 + 3.0 * sigma,
                "{name}: ∫pdf = {integral}, valid {valid}"
            );
        }
    }
}

#[test]
fn ggx_distribution_normalised() {
    // ∫ D(ωm) cos θm dωm = 1 (the projected microfacet area is the macro-surface) and
    // ∫ D_ωo(ωm) dωm = 1 (visible normals form a density), for isotropic and anisotropic α.
    // Quadrature as above (the points of a 2000² sphere grid): error measured ≤ 1.05e-4 (α = (0.15, 0.5)).
    for (ax, ay) in [(0.3, 0.3), (0.15, 0.5), (0.8, 0.8)] {
        let g = Ggx {
            alpha_x: ax,
            alpha_y: ay,
        };
        let proj = integrate_hemisphere(1000, true, |m| g.d(m) * m.z);
        assert!(
            (proj - 1.0).abs() < 1e-3,
            "α = ({ax}, {ay}): ∫D cos = {proj}"
        );
        let wo = dir(60.0, 30.0);
        let vis = integrate_hemisphere(1000, true, |m| {
            if m.dot(wo) > 0.0 {
                g.visible_d(wo, m)
            } else {
                0.0
            }
        });
        assert!((vis - 1.0).abs() < 1e-3, "α = ({ax}, {ay}): ∫D_wo = {vis}");
    }
}

#[test]
fn white_furnace_lambert_and_dielectric() {
    // Lambert at albedo 1: ∫ f cos dω = 1 by quadrature (1000 × 2000 cells, exact for the linear-in-cos θ
    // integrand up to rounding: measured |error| < 1e-6), and each importance-sampled weight
    // is 1 to rounding (f·cos/pdf = (1/π)·cos/(cos/π)): 1e-6.
    let l = ok(Bsdf::lambertian(Vec3::ONE));
    for wo in [dir(0.0, 0.0), dir(60.0, 0.0), dir(89.0, 0.0)] {
        let albedo = integrate_hemisphere(1000, true, |wi| l.eval(wo, wi).x * wi.z);
        assert!((albedo - 1.0).abs() < 1e-3, "{albedo}");
    }
    let mut rng = Rng::new(130);
    for _ in 0..10_000 {
        let s = l.sample(
            dir(50.0, 0.0),
            0.0,
            rng.next_vec2(),
            TransportMode::Radiance,
        );
        if let Some(s) = s {
            assert!((s.weight().x - 1.0).abs() < 1e-6);
        }
    }
    // Smooth dielectric: R + T = 1, so the mean weight carrying importance is 1 from every
    // side and angle, including total internal reflection (each weight is R/R or T/T: 1 to
    // rounding, 1e-6). Carrying radiance, transmission scales by 1/η²: mean = R + T/η².
    let g = ok(Bsdf::dielectric(1.5));
    for wo in [
        dir(0.0, 0.0),
        dir(45.0, 0.0),
        dir(80.0, 0.0),
        flip_z(dir(30.0, 0.0)),
        flip_z(dir(60.0, 0.0)),
    ] {
        let (mut sum, n) = (0.0f64, 100_000);
        let mut sum_rad = 0.0f64;
        for _ in 0..n {
            let uc = rng.next_f32();
            if let Some(s) = g.sample(wo, uc, Vec2::ZERO, TransportMode::Importance) {
                sum += s.weight().x as f64;
            }
            if let Some(s) = g.sample(wo, uc, Vec2::ZERO, TransportMode::Radiance) {
                sum_rad += s.weight().x as f64;
            }
        }
        let albedo = sum / n as f64;
        assert!((albedo - 1.0).abs() < 1e-3, "wo = {wo}: albedo {albedo}");
        // Radiance mode: R + T/η_used², with its binomial noise: each weight is 1 or 1/η²,
        // so σ of the mean ≤ (1 − 1/η²)/2/√n ≈ 9e-4 (η = 1.5); 4σ.
        let r = fresnel_dielectric(wo.z, 1.5) as f64;
        let eta_used: f64 = if wo.z > 0.0 { 1.5 } else { 1.0 / 1.5 };
        let expect = r + (1.0 - r) / (eta_used * eta_used);
        let sigma = (1.0 - 1.0 / (eta_used * eta_used)).abs() / 2.0 / (n as f64).sqrt();
        assert!(
            (sum_rad / n as f64 - expect).abs() < 4.0 * sigma + 1e-6,
            "radiance mode at {wo}"
        );
    }
}

#[test]
fn dielectric_samples_follow_fresnel_and_snell() {
    // The fraction of reflected samples is F(θ) (binomial, 4σ with n = 1e5), reflected
    // directions are mirrors, transmitted ones obey Snell (sin θᵢ = η sin θₜ to 2e-6).
    let g = ok(Bsdf::dielectric(1.5));
    let mut rng = Rng::new(131);
    for wo in [dir(20.0, 30.0), dir(70.0, 0.0), flip_z(dir(30.0, 45.0))] {
        let f = fresnel_dielectric(wo.z, 1.5);
        let n = 100_000;
        let mut reflected = 0;
        for _ in 0..n {
            let Some(s) = g.sample(wo, rng.next_f32(), Vec2::ZERO, TransportMode::Radiance) else {
                panic!("lost a dielectric sample");
            };
            match s.lobe {
                Lobe::SpecularReflection => {
                    reflected += 1;
                    assert_eq!(s.wi, Vec3::new(-wo.x, -wo.y, wo.z));
                }
                Lobe::SpecularTransmission => {
                    assert!(s.wi.z * wo.z < 0.0);
                    let sin_o = (1.0 - wo.z * wo.z).sqrt();
                    let sin_i = (1.0 - s.wi.z * s.wi.z).sqrt();
                    assert!((sin_o - s.eta * sin_i).abs() < 2e-6);
                }
                _ => panic!("unexpected lobe"),
            }
            assert!(s.is_specular());
        }
        let frac = reflected as f32 / n as f32;
        let sigma = (f * (1.0 - f) / n as f32).sqrt();
        assert!(
            (frac - f).abs() < 4.0 * sigma.max(1e-6),
            "{frac} vs F = {f}"
        );
    }
    // Beyond the critical angle from inside: always reflected.
    let wo = flip_z(dir(50.0, 0.0));
    for k in 0..100 {
        let s = g.sample(wo, k as f32 / 100.0, Vec2::ZERO, TransportMode::Radiance);
        assert_eq!(s.map(|s| s.lobe), Some(Lobe::SpecularReflection));
    }
    // No density: eval and pdf vanish.
    assert_eq!(g.eval(wo, -wo), Vec3::ZERO);
    assert_eq!(g.pdf(wo, -wo), 0.0);
}

#[test]
fn mirror_reflects_exactly() {
    let m = ok(Bsdf::mirror(Vec3::new(0.9, 0.5, 0.1)));
    let wo = dir(35.0, 80.0);
    let s = m.sample(wo, 0.3, Vec2::new(0.1, 0.9), TransportMode::Radiance);
    let s = s.unwrap_or_else(|| panic!("no mirror sample"));
    assert_eq!(s.wi, Vec3::new(-wo.x, -wo.y, wo.z));
    // Weight R: (R/cos)·cos/1 to one rounding (6e-8 relative).
    assert!((s.weight() - Vec3::new(0.9, 0.5, 0.1)).abs().max_element() < 1e-7);
    assert!(m.is_specular() && m.pdf(wo, s.wi) == 0.0);
}

#[test]
fn microfacet_energy_loss_vs_roughness() {
    // White furnace for the GGX conductor with F₀ = 1: the directional albedo is ≤ 1 (single
    // scattering loses the energy of multiply-bounced light) and the loss grows with α. The
    // VNDF estimator's weight is G/G₁(ωo) ∈ [0, 1] for every sample, so the estimated albedo
    // cannot exceed 1: ≤ 1 + 1e-3 holds with margin. Each estimate (n = 1e5) is also compared
    // with an independent numpy quadrature (reference/ggx_albedo.py, error < 3e-4) within
    // 4σ + 5e-4, σ the estimate's own standard error (≤ 1.6e-3).
    //
    // Albedo by θo =     0°      60°     80°   (energy loss = 1 − albedo)
    const REFERENCE: [(f32, [f64; 3]); 4] = [
        (0.05, [0.9972, 0.9927, 0.9534]),
        (0.3, [0.8774, 0.8217, 0.8482]),
        (0.6, [0.5915, 0.6427, 0.7787]),
        (1.0, [0.3069, 0.4507, 0.6682]),
    ];
    // (At α = 1 the visible normals are cosine-distributed from the normal, so half of the
    // mirrored directions fall below the horizon: the 0.31 is no bug.)
    let mut rng = Rng::new(140);
    let n = 100_000;
    for (alpha, reference) in REFERENCE {
        let c = ok(Bsdf::conductor(alpha, alpha, Vec3::ONE));
        for (theta, expect) in [0.0f32, 60.0, 80.0].into_iter().zip(reference) {
            let wo = dir(theta, 0.0);
            let (mut s1, mut s2) = (0.0f64, 0.0f64);
            for _ in 0..n {
                if let Some(s) = c.sample(wo, 0.0, rng.next_vec2(), TransportMode::Radiance) {
                    let w = s.weight().x as f64;
                    s1 += w;
                    s2 += w * w;
                }
            }
            let albedo = s1 / n as f64;
            let sigma = ((s2 / n as f64 - albedo * albedo).max(0.0) / n as f64).sqrt();
            assert!(albedo <= 1.0 + 1e-3, "α = {alpha}, θ = {theta}: {albedo}");
            assert!(
                (albedo - expect).abs() < 4.0 * sigma + 5e-4,
                "α = {alpha}, θ = {theta}: {albedo} ± {sigma} vs quadrature {expect}"
            );
        }
    }
}

#[test]
fn bsdf_eval_reciprocal() {
    // f(wo, wi) = f(wi, wo). Lambert exactly; Phong's (r·wi)ⁿ vs (r'·wo)ⁿ differ by the
    // rounding of the dot products (≈ 3u) raised to n = 20: ≤ 20·3u ≈ 3.6e-6 relative; GGX
    // sums Λ in the other order and evaluates Schlick at |wi·wm| instead of |wo·wm|
    // (5(1−c)⁴·δ ≤ 5δ): ≤ 1e-5 relative. Measured worst over the 2 × 2e4 pairs: 5.6e-6.
    let cases = [
        ok(Bsdf::lambertian(Vec3::splat(0.7))),
        ok(Bsdf::phong(Vec3::splat(0.3), Vec3::splat(0.6), 20.0)),
        ok(Bsdf::conductor(0.2, 0.45, Vec3::new(0.9, 0.6, 0.3))),
    ];
    let mut rng = Rng::new(150);
    for b in cases {
        for _ in 0..20_000 {
            let (wo, wi) = (rng.unit_vector(), rng.unit_vector());
            let (a, c) = (b.eval(wo, wi), b.eval(wi, wo));
            let scale = a.abs().max_element().max(1e-30);
            assert!(
                (a - c).abs().max_element() <= 1e-5 * scale,
                "{b:?}: {a} vs {c}"
            );
        }
    }
}

#[test]
fn bsdfs_reject_bad_input() {
    assert!(matches!(
        Bsdf::conductor(-0.1, 0.3, Vec3::ONE),
        Err(LightingError::OutOfRange { .. })
    ));
    assert!(Bsdf::conductor(0.0, 0.3, Vec3::ONE).is_err());
    assert!(Bsdf::conductor(0.3, f32::NAN, Vec3::ONE).is_err());
    assert!(Ggx::new(0.0, 0.3).is_err() && Ggx::new(0.3, 11.0).is_err());
    // A distribution written directly with α = 0 (unchecked fields) is used clamped to
    // MIN_ALPHA: finite values, equal to those of the smallest valid α (was NaN).
    let raw = Ggx {
        alpha_x: 0.0,
        alpha_y: f32::NAN,
    };
    let min = ok(Ggx::new(MIN_ALPHA, MIN_ALPHA));
    for wm in [Vec3::Z, dir(0.01, 30.0), dir(40.0, 70.0)] {
        assert!(raw.d(wm).is_finite() && raw.lambda(wm).is_finite(), "{wm}");
        assert_eq!((raw.d(wm), raw.lambda(wm)), (min.d(wm), min.lambda(wm)));
    }
    let wm = raw.sample_wm(dir(30.0, 0.0), Vec2::splat(0.3));
    assert!(wm.is_finite() && wm.z > 0.0, "{wm}");
    assert!(matches!(
        Bsdf::lambertian(Vec3::new(f32::NAN, 0.0, 0.0)),
        Err(LightingError::InvalidColor { .. })
    ));
    assert!(Bsdf::lambertian(Vec3::splat(1.5)).is_err());
    assert!(Bsdf::phong(Vec3::ONE, Vec3::ONE, 10.0).is_err());
    assert!(Bsdf::phong(Vec3::splat(0.2), Vec3::splat(0.2), -1.0).is_err());
    assert!(Bsdf::dielectric(0.0).is_err());
    assert!(Bsdf::dielectric(f32::INFINITY).is_err());
    assert!(Bsdf::mirror(-Vec3::ONE).is_err());
    // A grazing wo (cos θ = 0) has no sample rather than a NaN one.
    let l = ok(Bsdf::lambertian(Vec3::ONE));
    assert!(
        l.sample(Vec3::X, 0.5, Vec2::splat(0.5), TransportMode::Radiance)
            .is_none()
    );
}
