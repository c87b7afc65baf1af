//! L'ÉQUATION D'ÉCLAIRAGE (PHONG):
//!
//! ```text
//! I = Iₐ kₐ + Σₚ Iₚ ( k_d (n·lₚ) + k_s (rₚ·v)ⁿ )
//! ```
//!
//! with `n` the unit normal, `lₚ` the unit direction toward light `p`, `rₚ = reflect(lₚ, n)`
//! its mirror direction, `v` the unit direction toward the viewer, and every product of colours
//! component-wise (LUMIÈRES: `I = (I_ar k_ar, I_ag k_ag, I_ab k_ab)`).
//!
//! - Each term is available separately ([`Phong::ambient_term`], [`Phong::diffuse_term`],
//!   [`Phong::specular_term`], collected in [`PhongTerms`]) for the course's
//!   Ambient + Diffuse + Specular = Phong Reflection picture.
//! - Blinn–Phong replaces `(r·v)ⁿ` by `(n·h)ⁿ`, `h = (l + v)/‖l + v‖` ([`SpecularModel`]).
//! - Clamping, as every renderer does: a light behind the surface (`n·l ≤ 0`) contributes
//!   neither diffuse nor specular light, and `(r·v)` is clamped at 0.
//! - [`Phong::brdf`] is the **energy-normalised** BRDF for physically based use:
//!   `f = k_d/π + k_s (n+2)/(2π) (r·v)ⁿ` (Lafortune & Willems 1994), or for Blinn–Phong
//!   `k_s (n+2)(n+4)/(8π(2^{−n/2} + n)) (n·h)ⁿ` (the exact normalisation at normal incidence,
//!   F. Giesen 2009; the popular `(n+8)/(8π)` overshoots by 6.8 % at n = 5 and 6.1 % at n = 20, scipy quadrature). With these
//!   factors each lobe reflects exactly `k` of the light arriving along the normal, so
//!   `k_d + k_s ≤ 1` per channel ([`Phong::is_energy_conserving`]) keeps the albedo ≤ 1.
//!
//! The classic equation is not energy-conserving: its `k_d (n·l)` reflects `π·k_d` in total.
//! The relation is `classic = π · brdf · (n·l)` for the diffuse term.

use glam::Vec3;
use std::f32::consts::{FRAC_1_PI, PI};

use crate::{LightingError, check_color, check_range, debug_assert_unit, optics::reflect};

/// Which specular highlight.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SpecularModel {
    /// `(r·v)ⁿ`, the course's equation.
    #[default]
    Phong,
    /// `(n·h)ⁿ` with the half vector `h`: cheaper with a directional light and viewer, and a
    /// more plausible highlight at grazing angles.
    BlinnPhong,
}

/// The Phong parameter set, shared by the rasterizer (local illumination) and the ray tracer
/// (Whitted, and via [`Phong::brdf`] the path tracer).
///
/// | field | meaning | default |
/// | --- | --- | --- |
/// | `ka` | ambient coefficient (colour) | `(0.1, 0.1, 0.1)` |
/// | `kd` | diffuse coefficient, the surface colour | `(0.7, 0.7, 0.7)` |
/// | `ks` | specular coefficient | `(0.2, 0.2, 0.2)` |
/// | `shininess` | the exponent `n ≥ 0` | `32` |
/// | `model` | [`SpecularModel`] | `Phong` |
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phong {
    /// Ambient coefficient `kₐ`.
    pub ka: Vec3,
    /// Diffuse coefficient `k_d`.
    pub kd: Vec3,
    /// Specular coefficient `k_s`.
    pub ks: Vec3,
    /// Specular exponent `n ≥ 0`.
    pub shininess: f32,
    /// Phong or Blinn–Phong highlight.
    pub model: SpecularModel,
}

impl Default for Phong {
    fn default() -> Self {
        Phong {
            ka: Vec3::splat(0.1),
            kd: Vec3::splat(0.7),
            ks: Vec3::splat(0.2),
            shininess: 32.0,
            model: SpecularModel::Phong,
        }
    }
}

/// The three terms of the equation, kept apart.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhongTerms {
    /// `Iₐ kₐ`.
    pub ambient: Vec3,
    /// `Σₚ Iₚ k_d (n·lₚ)`.
    pub diffuse: Vec3,
    /// `Σₚ Iₚ k_s (rₚ·v)ⁿ`.
    pub specular: Vec3,
}

impl PhongTerms {
    /// Ambient + diffuse + specular: the "Phong Reflection" image.
    pub fn total(&self) -> Vec3 {
        self.ambient + self.diffuse + self.specular
    }
}

impl std::ops::Add for PhongTerms {
    type Output = PhongTerms;
    fn add(self, o: PhongTerms) -> PhongTerms {
        PhongTerms {
            ambient: self.ambient + o.ambient,
            diffuse: self.diffuse + o.diffuse,
            specular: self.specular + o.specular,
        }
    }
}

impl std::ops::AddAssign for PhongTerms {
    fn add_assign(&mut self, o: PhongTerms) {
        *self = *self + o;
    }
}

impl Phong {
    /// A validated parameter set: colours finite and ≥ 0, `shininess` finite and ≥ 0.
    pub fn new(ka: Vec3, kd: Vec3, ks: Vec3, shininess: f32) -> Result<Self, LightingError> {
        Ok(Phong {
            ka: check_color("ka", ka)?,
            kd: check_color("kd", kd)?,
            ks: check_color("ks", ks)?,
            shininess: check_range("shininess", shininess, 0.0, f32::MAX, "finite and ≥ 0")?,
            model: SpecularModel::Phong,
        })
    }

    /// The same parameters with another highlight model.
    pub fn with_model(mut self, model: SpecularModel) -> Self {
        self.model = model;
        self
    }

    /// Re-validates a parameter set built field by field.
    pub fn validate(&self) -> Result<(), LightingError> {
        Phong::new(self.ka, self.kd, self.ks, self.shininess).map(|_| ())
    }

    /// `Iₐ kₐ`.
    #[inline]
    pub fn ambient_term(&self, ambient: Vec3) -> Vec3 {
        ambient * self.ka
    }

    /// `I k_d max(0, n·l)` (CALCULER LA RÉFLEXION DIFFUSE). `n`, `l` unit.
    #[inline]
    pub fn diffuse_term(&self, n: Vec3, l: Vec3, light: Vec3) -> Vec3 {
        debug_assert_unit("normal n", n);
        debug_assert_unit("light direction l", l);
        light * self.kd * n.dot(l).max(0.0)
    }

    /// `I k_s max(0, r·v)ⁿ` (or `(n·h)ⁿ`), zero when the light is behind the surface.
    /// `n`, `l`, `v` unit.
    #[inline]
    pub fn specular_term(&self, n: Vec3, l: Vec3, v: Vec3, light: Vec3) -> Vec3 {
        debug_assert_unit("view direction v", v);
        if n.dot(l) <= 0.0 {
            return Vec3::ZERO;
        }
        light * self.ks * self.highlight(n, l, v)
    }

    /// The highlight factor `max(0, r·v)ⁿ` or `max(0, n·h)ⁿ`.
    #[inline]
    fn highlight(&self, n: Vec3, l: Vec3, v: Vec3) -> f32 {
        let c = match self.model {
            SpecularModel::Phong => reflect(l, n).dot(v),
            SpecularModel::BlinnPhong => {
                let h = l + v;
                let len = h.length();
                // l = −v exactly: the half vector is undefined and the light is behind anyway.
                if len == 0.0 { 0.0 } else { n.dot(h) / len }
            }
        };
        // 0⁰ = 1 would light the back of the lobe for n = 0; a clamped zero stays zero.
        if c <= 0.0 {
            0.0
        } else {
            c.min(1.0).powf(self.shininess)
        }
    }

    /// Diffuse and specular terms of one light of intensity `light` arriving from `l`.
    pub fn light_terms(&self, n: Vec3, l: Vec3, v: Vec3, light: Vec3) -> PhongTerms {
        PhongTerms {
            ambient: Vec3::ZERO,
            diffuse: self.diffuse_term(n, l, light),
            specular: self.specular_term(n, l, v, light),
        }
    }

    /// The whole equation `Iₐkₐ + Σₚ Iₚ (k_d (n·lₚ) + k_s (rₚ·v)ⁿ)` for lights given as
    /// `(lₚ, Iₚ)` pairs (unit direction toward the light, intensity arriving at the point,
    /// visibility already applied).
    pub fn illuminate(
        &self,
        n: Vec3,
        v: Vec3,
        ambient: Vec3,
        lights: impl IntoIterator<Item = (Vec3, Vec3)>,
    ) -> PhongTerms {
        let mut t = PhongTerms {
            ambient: self.ambient_term(ambient),
            ..PhongTerms::default()
        };
        for (l, i) in lights {
            t += self.light_terms(n, l, v, i);
        }
        t
    }

    /// The normalisation factor of the specular lobe (see the module notes).
    pub fn specular_normalization(&self) -> f32 {
        let n = self.shininess;
        match self.model {
            SpecularModel::Phong => (n + 2.0) / (2.0 * PI),
            SpecularModel::BlinnPhong => {
                (n + 2.0) * (n + 4.0) / (8.0 * PI * ((-n / 2.0).exp2() + n))
            }
        }
    }

    /// The energy-normalised BRDF `f(l, v)` (per steradian, without the cosine), zero when `l`
    /// or `v` is below the surface. `n`, `l`, `v` unit.
    pub fn brdf(&self, n: Vec3, l: Vec3, v: Vec3) -> Vec3 {
        debug_assert_unit("normal n", n);
        if n.dot(l) <= 0.0 || n.dot(v) <= 0.0 {
            return Vec3::ZERO;
        }
        self.kd * FRAC_1_PI + self.ks * (self.specular_normalization() * self.highlight(n, l, v))
    }

    /// Whether `k_d + k_s ≤ 1` in every channel, which with [`Phong::brdf`]'s normalisation
    /// keeps the reflected energy at or below the incident one.
    pub fn is_energy_conserving(&self) -> bool {
        (self.kd + self.ks).max_element() <= 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{integrate_axisymmetric, integrate_sphere};

    #[test]
    fn phong_course_colour_examples() {
        // LUMIÈRES: I = (I_ar k_ar, I_ag k_ag, I_ab k_ab); exact products of 0s and 1s.
        let red = Phong::new(Vec3::X, Vec3::X, Vec3::ZERO, 1.0).unwrap_or_default();
        let white = Phong::new(Vec3::ONE, Vec3::ONE, Vec3::ZERO, 1.0).unwrap_or_default();
        let blue = Vec3::Z;
        // "La lumière bleue sur la surface blanche?" Blue.
        assert_eq!(white.ambient_term(blue), blue);
        // "La lumière bleue sur la surface rouge?" Black.
        assert_eq!(red.ambient_term(blue), Vec3::ZERO);
        // Light (1,1,1) on k_d = (1,0,0) along the normal: (1,0,0); at 60°: n·l = ½ → (½,0,0).
        assert_eq!(red.diffuse_term(Vec3::Z, Vec3::Z, Vec3::ONE), Vec3::X);
        let l60 = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
        let d = red.diffuse_term(Vec3::Z, l60, Vec3::ONE);
        // cos 60° in f32 is 0.5 to within 1 ulp of the sine/cosine (6e-8).
        assert!((d - Vec3::new(0.5, 0.0, 0.0)).abs().max_element() < 1e-7);
        // Behind the surface: nothing.
        assert_eq!(red.diffuse_term(Vec3::Z, -Vec3::Z, Vec3::ONE), Vec3::ZERO);
    }

    #[test]
    fn phong_terms_hand_computed() {
        // n = z, light from l = (−1,0,1)/√2 with I = (1,1,1), viewer at v = (1,0,1)/√2: the
        // mirror direction r = v, so (r·v)ⁿ = 1 and the specular term is k_s exactly;
        // diffuse k_d·cos 45° = k_d/√2; ambient Iₐkₐ. Hand values, f32 roundings ≤ 2e-7.
        let p = Phong::new(
            Vec3::new(0.1, 0.2, 0.3),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.5, 0.5, 0.5),
            10.0,
        )
        .unwrap_or_default();
        let l = Vec3::new(-1.0, 0.0, 1.0).normalize();
        let v = Vec3::new(1.0, 0.0, 1.0).normalize();
        let t = p.illuminate(Vec3::Z, v, Vec3::splat(0.5), [(l, Vec3::ONE)]);
        let close = |a: Vec3, b: Vec3| (a - b).abs().max_element() < 2e-7;
        assert!(
            close(t.ambient, Vec3::new(0.05, 0.1, 0.15)),
            "{:?}",
            t.ambient
        );
        assert!(close(
            t.diffuse,
            Vec3::new(std::f32::consts::FRAC_1_SQRT_2, 0.0, 0.0)
        ));
        // The highlight raises r·v (≈ 3 roundings, relative error ≤ 3u = 1.8e-7) to n = 10,
        // which multiplies the relative error by n: 1.8e-6 bound on the specular term.
        assert!(
            (t.specular - Vec3::splat(0.5)).abs().max_element() < 1.8e-6,
            "{:?}",
            t.specular
        );
        assert!(close(t.total(), t.ambient + t.diffuse + t.specular));
        // Viewer moved to the normal: r·v = cos 45°, so the highlight is 0.5·(1/√2)¹⁰ = 1/64.
        let t = p.illuminate(Vec3::Z, Vec3::Z, Vec3::ZERO, [(l, Vec3::ONE)]);
        let s = t.specular - Vec3::splat(0.5 / 32.0);
        assert!(s.abs().max_element() < 1.8e-6 / 32.0, "{:?}", t.specular);
        // Blinn–Phong, same configuration: h = normalize(l + z) is 22.5° from n:
        // (cos 22.5°)¹⁰ = 0.4542…; computed in f64 here as the reference.
        let b = p.with_model(SpecularModel::BlinnPhong);
        let t = b.illuminate(Vec3::Z, Vec3::Z, Vec3::ZERO, [(l, Vec3::ONE)]);
        let expect = 0.5 * (22.5f64.to_radians().cos()).powi(10);
        assert!(
            (t.specular.x as f64 - expect).abs() < 1e-6,
            "{:?}",
            t.specular
        );
    }

    #[test]
    fn phong_brdf_normalised() {
        // With r along the normal, the cosine-weighted integral of each lobe is exactly k:
        // ∫ (n+2)/(2π) cosⁿθ cos θ dω = 1, and the exact Blinn–Phong factor likewise (its
        // derivation integrates cosⁿ(θ/2) cos θ). With v on the normal both lobes are symmetric
        // about it, so the integral is 1D: 2π ∫ f cos θ d(cos θ), midpoint rule on 1e5 cells.
        // Its error for the sharpest lobe (n = 100, f'' ≈ n² near the peak) is
        // ≈ h²/24·∫|f''| ≈ (2e-5)²/24 · 1e4 ≈ 2e-7, far under the issue's 1e-3.
        for model in [SpecularModel::Phong, SpecularModel::BlinnPhong] {
            for n in [0.0, 1.0, 5.0, 20.0, 100.0] {
                let p = Phong::new(Vec3::ZERO, Vec3::ZERO, Vec3::ONE, n)
                    .unwrap_or_default()
                    .with_model(model);
                let albedo =
                    integrate_axisymmetric(100_000, |l| p.brdf(Vec3::Z, l, Vec3::Z).x * l.z);
                assert!((albedo - 1.0).abs() < 1e-3, "{model:?} n = {n}: {albedo}");
            }
        }
        // Lambert: ∫ k_d/π cos θ dω = k_d.
        let p = Phong::new(Vec3::ZERO, Vec3::splat(0.6), Vec3::ZERO, 1.0).unwrap_or_default();
        let albedo = integrate_axisymmetric(100_000, |l| p.brdf(Vec3::Z, l, Vec3::Z).x * l.z);
        assert!((albedo - 0.6).abs() < 1e-3);
    }

    #[test]
    fn phong_brdf_conserves_energy_off_normal() {
        // Away from normal incidence part of the lobe falls below the horizon, so the albedo
        // of an energy-conserving parameter set (k_d + k_s = 1) is at most 1 (+ the 1e-3
        // integration tolerance derived above) at every viewing angle.
        for model in [SpecularModel::Phong, SpecularModel::BlinnPhong] {
            let p = Phong::new(Vec3::ZERO, Vec3::splat(0.5), Vec3::splat(0.5), 8.0)
                .unwrap_or_default()
                .with_model(model);
            assert!(p.is_energy_conserving());
            for deg in [0.0f32, 30.0, 60.0, 85.0] {
                let v = Vec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos());
                let albedo = integrate_sphere(1000, |l| p.brdf(Vec3::Z, l, v).x * l.z.max(0.0));
                assert!(albedo <= 1.0 + 1e-3, "{model:?} at {deg}°: {albedo}");
            }
        }
    }

    #[test]
    fn phong_rejects_bad_input() {
        assert!(matches!(
            Phong::new(Vec3::ZERO, Vec3::ONE, Vec3::ONE, -1.0),
            Err(LightingError::OutOfRange { .. })
        ));
        assert!(matches!(
            Phong::new(Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::ONE, 1.0),
            Err(LightingError::InvalidColor { .. })
        ));
        assert!(Phong::new(Vec3::ZERO, Vec3::ONE, -Vec3::ONE, 1.0).is_err());
        assert!(Phong::new(Vec3::ZERO, Vec3::ONE, Vec3::ONE, f32::INFINITY).is_err());
        let mut p = Phong::default();
        p.kd.y = f32::NAN;
        assert!(p.validate().is_err());
    }
}
