//! The laws of reflection and refraction (LA PHYSIQUE DE LA RÉFLEXION SPÉCULAIRE, "la loi de
//! Snell-Descartes") and the Fresnel reflectance.
//!
//! Conventions: `n` is the unit normal; `wi` a unit direction pointing *away* from the surface
//! (toward where the light comes from), as everywhere in this crate. `eta` is the **relative**
//! index `η = η_t/η_i` across the interface in the direction of `n`: for glass in air with `n`
//! pointing out into the air, `η = 1.5`. When `wi` is on the side opposite `n` (inside the
//! glass) the functions flip to `1/η` themselves.

use glam::Vec3;

use crate::debug_assert_unit;

/// Mirror reflection of `wo` about `n`: `r = −wo + 2(wo·n)n` (both unit, `wo` pointing away
/// from the surface, so `r` does too and `r·n = wo·n`). For the Phong term `rₚ` with `lₚ`
/// toward the light, this is `reflect(lₚ, n)`.
#[inline]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    debug_assert_unit("reflect: direction", wo);
    debug_assert_unit("reflect: normal", n);
    -wo + 2.0 * wo.dot(n) * n
}

/// The result of refracting a direction at an interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Refraction {
    /// The transmitted direction (unit, pointing away from the surface on the other side) and
    /// the relative index actually used (`η` or `1/η` when leaving the medium).
    Transmitted {
        /// The refracted direction.
        wt: Vec3,
        /// The relative index of refraction crossed.
        eta: f32,
    },
    /// Snell–Descartes has no solution: `sin θₜ = sin θᵢ/η > 1`, all light is reflected.
    TotalInternalReflection,
}

/// Snell–Descartes refraction `η_i sin θ_i = η_t sin θ_t` of `wi` through the interface with
/// normal `n` and relative index `eta` (see the module notes), in vector form
/// `wt = −wi/η + (cos θᵢ/η − cos θₜ) n` (pbrt-v4 `Refract`).
pub fn refract(wi: Vec3, n: Vec3, eta: f32) -> Refraction {
    debug_assert_unit("refract: direction", wi);
    debug_assert_unit("refract: normal", n);
    let mut cos_i = n.dot(wi);
    let (mut eta, mut n) = (eta, n);
    // Coming from the other side: the interface is crossed the other way.
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return Refraction::TotalInternalReflection;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Refraction::Transmitted {
        wt: -wi / eta + (cos_i / eta - cos_t) * n,
        eta,
    }
}

/// The critical angle in radians, `asin(1/η)` for light inside the denser medium (`η > 1`);
/// `None` when `η ≤ 1` (no total internal reflection from that side).
pub fn critical_angle(eta: f32) -> Option<f32> {
    (eta > 1.0).then(|| (1.0 / eta).asin())
}

/// Exact Fresnel reflectance of a dielectric interface for unpolarised light: the mean of the
/// squared amplitude coefficients
/// `r∥ = (η cos θᵢ − cos θₜ)/(η cos θᵢ + cos θₜ)`, `r⊥ = (cos θᵢ − η cos θₜ)/(cos θᵢ + η cos θₜ)`.
/// `cos_i` is `wi·n`, negative when `wi` is on the inner side (then `η` is inverted). Returns 1
/// under total internal reflection.
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let mut cos_i = cos_i.clamp(-1.0, 1.0);
    let mut eta = eta;
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    (r_parl * r_parl + r_perp * r_perp) / 2.0
}

/// Reflectance at normal incidence of an interface of relative index `η`: `((η−1)/(η+1))²`.
pub fn f0_from_eta(eta: f32) -> f32 {
    let r = (eta - 1.0) / (eta + 1.0);
    r * r
}

/// Schlick's approximation `F₀ + (1 − F₀)(1 − cos θ)⁵`, component-wise for coloured (metal)
/// `F₀`. `cos_theta` is clamped to `[0, 1]`. For dielectrics seen from the denser side, the
/// caller must pass `cos θₜ` (Schlick's formula does not know about total internal reflection).
pub fn fresnel_schlick(f0: Vec3, cos_theta: f32) -> Vec3 {
    let m = (1.0 - cos_theta.clamp(0.0, 1.0)).powi(5);
    f0 + (Vec3::ONE - f0) * m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::Rng;

    #[test]
    fn reflect_preserves_angle_and_plane() {
        // |r| = 1, r·n = wo·n, and r, wo, n coplanar: each to a few f32 roundings (1e-6).
        let mut rng = Rng::new(21);
        for _ in 0..10_000 {
            let n = rng.unit_vector();
            let wo = rng.unit_vector();
            let r = reflect(wo, n);
            assert!((r.length() - 1.0).abs() < 1e-6);
            assert!((r.dot(n) - wo.dot(n)).abs() < 1e-6);
            assert!(r.cross(wo).dot(n).abs() < 1e-6);
        }
        // The course picture: light at 45° in the xz plane reflects to the mirror side.
        let l = Vec3::new(-1.0, 0.0, 1.0).normalize();
        let r = reflect(l, Vec3::Z);
        assert!((r - Vec3::new(1.0, 0.0, 1.0).normalize()).length() < 1e-7);
    }

    #[test]
    fn refract_obeys_snell() {
        // η_i sin θ_i = η_t sin θ_t, the transmitted ray on the other side, coplanar, unit. Each
        // quantity is a few roundings from exact: 2e-6 absolute on unit-sized values.
        let mut rng = Rng::new(22);
        for _ in 0..10_000 {
            let n = rng.unit_vector();
            let wi = rng.unit_vector();
            let eta = rng.range(1.0, 2.5);
            match refract(wi, n, eta) {
                Refraction::Transmitted { wt, eta: used } => {
                    let sin_i = wi.cross(n).length();
                    let sin_t = wt.cross(n).length();
                    assert!(
                        (sin_i - used * sin_t).abs() < 2e-6,
                        "{sin_i} vs {used}·{sin_t}"
                    );
                    assert!(wi.dot(n) * wt.dot(n) <= 0.0, "same side");
                    assert!((wt.length() - 1.0).abs() < 2e-6);
                    assert!(wi.cross(wt).dot(n).abs() < 2e-6);
                    // Reversibility: refracting back gives wi. cos θ = √(1 − sin²θ) loses digits
                    // as θ → 90° (its derivative 1/(2 cos θ) blows up), so the round trip is only
                    // checked where both rays are at least 0.1 from grazing: there the error
                    // bound is ≈ 10 roundings × 1/(2·0.1) ≈ 3e-6 (measured: errors above 3e-6 occur).
                    if wt.dot(n).abs() > 0.1 && wi.dot(n).abs() > 0.1 {
                        match refract(wt, n, eta) {
                            Refraction::Transmitted { wt: back, .. } => {
                                assert!((back - wi).length() < 5e-6, "{back} vs {wi}");
                            }
                            Refraction::TotalInternalReflection => panic!("reverse path blocked"),
                        }
                    }
                }
                Refraction::TotalInternalReflection => {
                    // Only from inside, beyond the critical angle.
                    assert!(wi.dot(n) < 0.0);
                    let sin_i = wi.cross(n).length();
                    assert!(sin_i * eta >= 1.0 - 1e-6);
                }
            }
        }
    }

    #[test]
    fn fresnel_dielectric_known_values() {
        // Normal incidence: F = ((η−1)/(η+1))² = 0.04 for η = 1.5 (exactly 1/25).
        assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-7);
        // Brewster's angle tan θ_B = η: r∥ = 0, so F = r⊥²/2. At η = 1.5, cos θ_B = 1/√(1+η²),
        // r⊥ = (cos θᵢ − η cos θₜ)/(…), and θₜ = 90° − θ_B: F = ½((1−η²)/(1+η²))² = 0.073964…
        let cos_b = 1.0 / (1.0f32 + 1.5 * 1.5).sqrt();
        let expect = 0.5 * ((1.0f32 - 2.25) / (1.0 + 2.25)).powi(2);
        assert!((fresnel_dielectric(cos_b, 1.5) - expect).abs() < 1e-6);
        // Grazing incidence reflects everything; beyond the critical angle from inside, too.
        assert!((fresnel_dielectric(1e-7, 1.5) - 1.0).abs() < 1e-5);
        let crit = critical_angle(1.5).unwrap_or(0.0);
        assert!((fresnel_dielectric(-(crit + 1e-3).cos(), 1.5) - 1.0).abs() == 0.0);
        assert!(fresnel_dielectric(-(crit - 1e-2).cos(), 1.5) < 1.0);
        // Reciprocity: F seen from outside at θᵢ equals F from inside at θₜ (Stokes relations).
        // Near grazing incidence θₜ approaches the critical angle, where F(cos θ) has an
        // infinite slope (a square root of 1 − η² sin²θ): one ulp of cos θₜ then moves F by
        // ~1e-6 (measured 2.5e-6 at cos θᵢ = 0.05), so the check starts at cos θᵢ = 0.1.
        for k in 2..20 {
            let cos_i = k as f32 / 20.0;
            if let Refraction::Transmitted { wt, .. } = refract(
                Vec3::new((1.0 - cos_i * cos_i).sqrt(), 0.0, cos_i),
                Vec3::Z,
                1.5,
            ) {
                let a = fresnel_dielectric(cos_i, 1.5);
                let b = fresnel_dielectric(wt.z, 1.5);
                // Both are computed from the same angles with ~10 roundings: 1e-6.
                assert!((a - b).abs() < 1e-6, "{a} vs {b}");
            }
        }
    }

    #[test]
    fn fresnel_schlick_error_vs_exact() {
        // Schlick's approximation at η = 1.5 from outside: exact at 0° and 90°, and the largest
        // absolute error over θ is 0.03569 at θ ≈ 85.0° (numpy, f64, 1e5 angles), so the f32
        // maximum over 1000 angles must lie in [0.0350, 0.0360].
        let f0 = Vec3::splat(f0_from_eta(1.5));
        let mut worst = 0f32;
        for k in 0..=1000 {
            let cos_i = k as f32 / 1000.0;
            let e = (fresnel_schlick(f0, cos_i).x - fresnel_dielectric(cos_i, 1.5)).abs();
            worst = worst.max(e);
        }
        assert!(
            (0.035..0.036).contains(&worst),
            "worst Schlick error {worst}"
        );
        assert!((fresnel_schlick(f0, 1.0).x - 0.04).abs() < 1e-7);
        assert_eq!(fresnel_schlick(f0, 0.0), Vec3::ONE);
    }
}
