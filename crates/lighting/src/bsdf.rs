//! BSDFs with `eval / sample / pdf` (pbrt-v4 naming), in the local shading frame.
//!
//! **Conventions** (see also the crate root): the shading normal is `+z`; `wo` points from the
//! surface toward the viewer / previous vertex, `wi` toward the light / next vertex, both unit
//! and pointing *away* from the surface; `cos θ = w.z`.
//!
//! - [`Bsdf::eval`]`(wo, wi)` is `f(wo, wi)` per steradian, **without** the `|cos θᵢ|` factor;
//!   0 for delta lobes.
//! - [`Bsdf::sample`]`(wo, uc, u, mode)` draws `wi` with the 1D number `uc` (lobe choice) and
//!   the 2D `u` (direction); it returns `f`, the solid-angle `pdf`, and the [`Lobe`]. The Monte
//!   Carlo weight is [`BsdfSample::weight`] `= f·|cos θᵢ|/pdf`. For delta lobes `pdf` is the
//!   discrete probability of the lobe and `f` carries a `1/|cos θᵢ|` so that the same formula
//!   holds (pbrt's convention).
//! - [`Bsdf::pdf`]`(wo, wi)` is the density of `sample` per steradian (0 for delta lobes),
//!   needed for multiple importance sampling.
//!
//! Reflection-only models are two-sided: they reflect on whichever side `wo` is (the lower
//! hemisphere is the mirror image of the upper one), and are zero when `wo` and `wi` are on
//! opposite sides. The dielectric's `eta` is `η_inside/η_outside` with the normal pointing
//! outside.
//!
//! | variant | `f` | sampling |
//! | --- | --- | --- |
//! | [`Bsdf::Lambertian`] | `R/π` | cosine hemisphere |
//! | [`Bsdf::Phong`] | `k_d/π + k_s (n+2)/(2π) cosⁿα`, `α` from the mirror direction | lobe chosen by weight, then cosine / cosine-power lobe |
//! | [`Bsdf::Mirror`] | `R δ(wi − reflect(wo))` | deterministic |
//! | [`Bsdf::Dielectric`] | `F` reflected, `1 − F` refracted (Snell), exact Fresnel | lobe chosen with probability `F` |
//! | [`Bsdf::Conductor`] | GGX `D F G / (4 cos θₒ cos θᵢ)`, Schlick `F` from `F₀` | visible normals (Heitz 2018) |

use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

use crate::frame::{abs_cos_theta, cos_sin_phi, same_hemisphere, tan2_theta};
use crate::optics::{Refraction, fresnel_dielectric, fresnel_schlick, refract};
use crate::sampling::{
    cosine_hemisphere_pdf, cosine_power_lobe_pdf, sample_cosine_hemisphere,
    sample_cosine_power_lobe, sample_uniform_disk_polar,
};
use crate::{LightingError, check_color, check_range};
use infographe_math::geometry::orthonormal_basis;

/// Which quantity a path carries: transmission through an interface scales radiance by
/// `1/η²` (it is compressed into a smaller solid angle) but not importance (Veach 1997 §5.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TransportMode {
    /// Paths traced from the camera carrying radiance (the path tracer's case).
    #[default]
    Radiance,
    /// Paths traced from lights carrying importance (light tracing, photon mapping).
    Importance,
}

/// The kind of lobe a sample came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Lobe {
    /// Diffuse reflection.
    Diffuse,
    /// Glossy reflection (Phong lobe, microfacets).
    Glossy,
    /// Perfect specular reflection (a delta lobe).
    SpecularReflection,
    /// Perfect specular transmission (a delta lobe).
    SpecularTransmission,
}

/// A sampled direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// The sampled unit direction, local frame.
    pub wi: Vec3,
    /// `f(wo, wi)` (for delta lobes including the `1/|cos θᵢ|`, see the module notes).
    pub f: Vec3,
    /// Density per steradian, or the discrete lobe probability for delta lobes.
    pub pdf: f32,
    /// Which lobe.
    pub lobe: Lobe,
    /// The relative index crossed (`η` or `1/η` for a transmission, 1 for a reflection).
    pub eta: f32,
}

impl BsdfSample {
    /// Whether the sample comes from a delta lobe (its pdf is not a density).
    pub fn is_specular(&self) -> bool {
        matches!(
            self.lobe,
            Lobe::SpecularReflection | Lobe::SpecularTransmission
        )
    }

    /// The Monte Carlo weight `f·|cos θᵢ|/pdf`.
    pub fn weight(&self) -> Vec3 {
        self.f * (abs_cos_theta(self.wi) / self.pdf)
    }
}

/// The GGX (Trowbridge–Reitz) microfacet distribution, anisotropic, as in pbrt-v4
/// `TrowbridgeReitzDistribution`.
///
/// Build with [`Ggx::new`] (or [`Bsdf::conductor`]), which refuses α outside
/// `[`[`MIN_ALPHA`]`, 10]`. The fields are public for reading; a value written into them
/// directly is not checked, and the methods use it clamped to that range (NaN as
/// [`MIN_ALPHA`]), so that `α = 0`, which would divide by zero in `D`, cannot produce NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ggx {
    /// Roughness along the local x axis (`α = roughness²` in the usual artist mapping).
    pub alpha_x: f32,
    /// Roughness along the local y axis.
    pub alpha_y: f32,
}

/// The largest accepted GGX α (a surface rougher than α = 10 is indistinguishable from one
/// at 10 at f32 precision for every angle the tests sample).
const MAX_ALPHA: f32 = 10.0;

impl Ggx {
    /// A validated distribution: both α finite and in `[`[`MIN_ALPHA`]`, 10]`.
    pub fn new(alpha_x: f32, alpha_y: f32) -> Result<Self, LightingError> {
        Ok(Ggx {
            alpha_x: check_range(
                "ggx alpha_x",
                alpha_x,
                MIN_ALPHA,
                MAX_ALPHA,
                "in [1e-3, 10]",
            )?,
            alpha_y: check_range(
                "ggx alpha_y",
                alpha_y,
                MIN_ALPHA,
                MAX_ALPHA,
                "in [1e-3, 10]",
            )?,
        })
    }

    /// The α pair actually used: the fields clamped to `[MIN_ALPHA, MAX_ALPHA]`, NaN as
    /// `MIN_ALPHA` (a no-op for a distribution built by [`Ggx::new`]).
    #[inline]
    fn alphas(&self) -> (f32, f32) {
        // Not `clamp`, which keeps NaN.
        let c = |a: f32| {
            if a >= MIN_ALPHA {
                a.min(MAX_ALPHA)
            } else {
                MIN_ALPHA
            }
        };
        (c(self.alpha_x), c(self.alpha_y))
    }

    /// The normal distribution `D(ωm) = 1/(π αx αy cos⁴θm (1 + tan²θm (cos²φ/αx² + sin²φ/αy²))²)`.
    pub fn d(&self, wm: Vec3) -> f32 {
        let t2 = tan2_theta(wm);
        if !t2.is_finite() {
            return 0.0;
        }
        let (ax, ay) = self.alphas();
        let c4 = wm.z * wm.z * wm.z * wm.z;
        let (c, s) = cos_sin_phi(wm);
        let e = t2 * ((c / ax).powi(2) + (s / ay).powi(2));
        1.0 / (PI * ax * ay * c4 * (1.0 + e) * (1.0 + e))
    }

    /// Smith's `Λ(ω) = (√(1 + α²tan²θ) − 1)/2`, `α² = αx² cos²φ + αy² sin²φ`.
    pub fn lambda(&self, w: Vec3) -> f32 {
        let t2 = tan2_theta(w);
        if !t2.is_finite() {
            return 0.0;
        }
        let (ax, ay) = self.alphas();
        let (c, s) = cos_sin_phi(w);
        let a2 = (c * ax).powi(2) + (s * ay).powi(2);
        ((1.0 + a2 * t2).sqrt() - 1.0) / 2.0
    }

    /// Masking `G₁(ω) = 1/(1 + Λ(ω))`.
    pub fn g1(&self, w: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// Height-correlated masking–shadowing `G(ωo, ωi) = 1/(1 + Λ(ωo) + Λ(ωi))`.
    pub fn g(&self, wo: Vec3, wi: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(wo) + self.lambda(wi))
    }

    /// The distribution of normals visible from `w`: `D_ω(ωm) = G₁(ω)/|cos θ| · D(ωm) · |ω·ωm|`.
    pub fn visible_d(&self, w: Vec3, wm: Vec3) -> f32 {
        self.g1(w) / abs_cos_theta(w) * self.d(wm) * w.dot(wm).abs()
    }

    /// Samples a visible normal from `w` (`w.z > 0`): Heitz, "Sampling the GGX Distribution of
    /// Visible Normals", JCGT 7(4), 2018, in the form of pbrt-v4 `Sample_wm`.
    pub fn sample_wm(&self, w: Vec3, u: Vec2) -> Vec3 {
        // Transform w to the hemispherical configuration (the distribution stretched to α = 1).
        let (ax, ay) = self.alphas();
        let mut wh = Vec3::new(ax * w.x, ay * w.y, w.z).normalize();
        if wh.z < 0.0 {
            wh = -wh;
        }
        // Find an orthonormal basis for the visible-normal sampling.
        let t1 = if wh.z < 0.99999 {
            Vec3::Z.cross(wh).normalize()
        } else {
            Vec3::X
        };
        let t2 = wh.cross(t1);
        // Generate uniformly distributed points on the unit disk, warped to the visible half.
        let mut p = sample_uniform_disk_polar(u);
        let h = (1.0 - p.x * p.x).max(0.0).sqrt();
        let t = (1.0 + wh.z) / 2.0;
        p.y = (1.0 - t) * h + t * p.y;
        // Reproject onto the hemisphere and transform back to the ellipsoid configuration.
        let pz = (1.0 - p.length_squared()).max(0.0).sqrt();
        let nh = p.x * t1 + p.y * t2 + pz * wh;
        Vec3::new(ax * nh.x, ay * nh.y, nh.z.max(1e-6)).normalize()
    }
}

/// A BSDF. Build with the validating constructors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bsdf {
    /// Ideal diffuse reflection `R/π`.
    Lambertian {
        /// Albedo `R ∈ [0, 1]³`.
        reflectance: Vec3,
    },
    /// The energy-normalised Phong BRDF (Lafortune & Willems 1994): the physically based
    /// reading of the course's equation, same parameters as [`crate::Phong`].
    Phong {
        /// `k_d`.
        diffuse: Vec3,
        /// `k_s`.
        specular: Vec3,
        /// `n ≥ 0`.
        exponent: f32,
    },
    /// Perfect mirror.
    Mirror {
        /// Reflectance `R`.
        reflectance: Vec3,
    },
    /// Smooth dielectric interface (glass, water): exact Fresnel, Snell refraction.
    Dielectric {
        /// `η_inside/η_outside` (1.5 for glass in air).
        eta: f32,
    },
    /// Rough conductor: GGX microfacets with visible-normal sampling, Schlick Fresnel.
    Conductor {
        /// The microfacet distribution.
        distribution: Ggx,
        /// Reflectance at normal incidence (the metal's colour).
        f0: Vec3,
    },
}

/// The smallest accepted GGX α: below it `D` overflows f32 near the peak; use
/// [`Bsdf::Mirror`] for smooth metal.
pub const MIN_ALPHA: f32 = 1e-3;

/// The mean of the three channels: the lobe-selection weight.
fn mean(c: Vec3) -> f32 {
    (c.x + c.y + c.z) / 3.0
}

/// Mirror image of a local direction through the surface plane.
#[inline]
fn flip_z(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

impl Bsdf {
    /// `R/π`, `R` in `[0, 1]³`.
    pub fn lambertian(reflectance: Vec3) -> Result<Self, LightingError> {
        let reflectance = check_reflectance("lambertian reflectance", reflectance)?;
        Ok(Bsdf::Lambertian { reflectance })
    }

    /// Normalised Phong; `k_d + k_s ≤ 1` per channel is required (energy conservation).
    pub fn phong(diffuse: Vec3, specular: Vec3, exponent: f32) -> Result<Self, LightingError> {
        let diffuse = check_reflectance("phong diffuse", diffuse)?;
        let specular = check_reflectance("phong specular", specular)?;
        let exponent = check_range("phong exponent", exponent, 0.0, 1e6, "in [0, 1e6]")?;
        if (diffuse + specular).max_element() > 1.0 {
            return Err(LightingError::OutOfRange {
                what: "phong kd + ks",
                value: (diffuse + specular).max_element(),
                expected: "≤ 1 in every channel (energy conservation)",
            });
        }
        Ok(Bsdf::Phong {
            diffuse,
            specular,
            exponent,
        })
    }

    /// Perfect mirror of reflectance `R ∈ [0, 1]³`.
    pub fn mirror(reflectance: Vec3) -> Result<Self, LightingError> {
        Ok(Bsdf::Mirror {
            reflectance: check_reflectance("mirror reflectance", reflectance)?,
        })
    }

    /// Smooth dielectric of relative index `eta ∈ (0, 10]`.
    pub fn dielectric(eta: f32) -> Result<Self, LightingError> {
        let eta = check_range("dielectric eta", eta, 1e-3, 10.0, "in (0, 10]")?;
        Ok(Bsdf::Dielectric { eta })
    }

    /// GGX conductor; `alpha ≥` [`MIN_ALPHA`] (isotropic when both are equal).
    pub fn conductor(alpha_x: f32, alpha_y: f32, f0: Vec3) -> Result<Self, LightingError> {
        Ok(Bsdf::Conductor {
            distribution: Ggx::new(alpha_x, alpha_y)?,
            f0: check_reflectance("ggx f0", f0)?,
        })
    }

    /// Whether every lobe is a delta (no `eval`, no `pdf`): such surfaces need no light
    /// sampling and skip the direct-lighting stage.
    pub fn is_specular(&self) -> bool {
        matches!(self, Bsdf::Mirror { .. } | Bsdf::Dielectric { .. })
    }

    /// `f(wo, wi)`, local frame, without the cosine.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self {
            Bsdf::Mirror { .. } | Bsdf::Dielectric { .. } => Vec3::ZERO,
            _ if !same_hemisphere(wo, wi) => Vec3::ZERO,
            Bsdf::Lambertian { reflectance } => *reflectance * FRAC_1_PI,
            Bsdf::Phong {
                diffuse,
                specular,
                exponent,
            } => {
                let r = Vec3::new(-wo.x, -wo.y, wo.z);
                let c = r.dot(wi);
                let lobe = if c > 0.0 {
                    (exponent + 2.0) * 0.5 * FRAC_1_PI * c.min(1.0).powf(*exponent)
                } else {
                    0.0
                };
                *diffuse * FRAC_1_PI + *specular * lobe
            }
            Bsdf::Conductor { distribution, f0 } => {
                let (wo, wi) = if wo.z < 0.0 {
                    (flip_z(wo), flip_z(wi))
                } else {
                    (wo, wi)
                };
                let (co, ci) = (wo.z, wi.z);
                if co == 0.0 || ci == 0.0 {
                    return Vec3::ZERO;
                }
                let Some(wm) = (wo + wi).try_normalize() else {
                    return Vec3::ZERO;
                };
                let f = fresnel_schlick(*f0, wo.dot(wm).abs());
                f * (distribution.d(wm) * distribution.g(wo, wi) / (4.0 * co * ci))
            }
        }
    }

    /// The density of [`Bsdf::sample`] per steradian (0 for delta lobes).
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            Bsdf::Mirror { .. } | Bsdf::Dielectric { .. } => 0.0,
            _ if !same_hemisphere(wo, wi) => 0.0,
            Bsdf::Lambertian { .. } => cosine_hemisphere_pdf(abs_cos_theta(wi)),
            Bsdf::Phong {
                diffuse,
                specular,
                exponent,
            } => {
                let ps = phong_specular_probability(*diffuse, *specular);
                let r = Vec3::new(-wo.x, -wo.y, wo.z);
                let lobe = cosine_power_lobe_pdf(r.dot(wi).min(1.0), *exponent);
                (1.0 - ps) * cosine_hemisphere_pdf(abs_cos_theta(wi)) + ps * lobe
            }
            Bsdf::Conductor { distribution, .. } => {
                let (wo, wi) = if wo.z < 0.0 {
                    (flip_z(wo), flip_z(wi))
                } else {
                    (wo, wi)
                };
                let Some(mut wm) = (wo + wi).try_normalize() else {
                    return 0.0;
                };
                if wm.z < 0.0 {
                    wm = -wm;
                }
                let d = wo.dot(wm).abs();
                if d == 0.0 {
                    return 0.0;
                }
                distribution.visible_d(wo, wm) / (4.0 * d)
            }
        }
    }

    /// Samples `wi` given `wo` (see the module notes). `None` when the sample is lost (a
    /// reflected direction below the horizon, a grazing `wo`, a black lobe).
    pub fn sample(&self, wo: Vec3, uc: f32, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        match self {
            Bsdf::Lambertian { reflectance } => {
                let mut wi = sample_cosine_hemisphere(u);
                if wo.z < 0.0 {
                    wi.z = -wi.z;
                }
                let pdf = cosine_hemisphere_pdf(abs_cos_theta(wi));
                (pdf > 0.0).then(|| BsdfSample {
                    wi,
                    f: *reflectance * FRAC_1_PI,
                    pdf,
                    lobe: Lobe::Diffuse,
                    eta: 1.0,
                })
            }
            Bsdf::Phong {
                diffuse,
                specular,
                exponent,
            } => {
                let ps = phong_specular_probability(*diffuse, *specular);
                let (mut wi, lobe) = if uc < ps {
                    // A direction around the mirror direction of wo (taken on wo's side).
                    let r = Vec3::new(-wo.x, -wo.y, wo.z.abs());
                    let l = sample_cosine_power_lobe(u, *exponent);
                    let (b1, b2) = orthonormal_basis(r);
                    (b1 * l.x + b2 * l.y + r * l.z, Lobe::Glossy)
                } else {
                    (sample_cosine_hemisphere(u), Lobe::Diffuse)
                };
                if wo.z < 0.0 {
                    wi.z = -wi.z;
                }
                if !same_hemisphere(wo, wi) {
                    return None;
                }
                let pdf = self.pdf(wo, wi);
                (pdf > 0.0).then(|| BsdfSample {
                    wi,
                    f: self.eval(wo, wi),
                    pdf,
                    lobe,
                    eta: 1.0,
                })
            }
            Bsdf::Mirror { reflectance } => {
                let wi = Vec3::new(-wo.x, -wo.y, wo.z);
                Some(BsdfSample {
                    wi,
                    f: *reflectance / abs_cos_theta(wi),
                    pdf: 1.0,
                    lobe: Lobe::SpecularReflection,
                    eta: 1.0,
                })
            }
            Bsdf::Dielectric { eta } => sample_dielectric(*eta, wo, uc, mode),
            Bsdf::Conductor { distribution, .. } => {
                let flip = wo.z < 0.0;
                let wo_up = if flip { flip_z(wo) } else { wo };
                let wm = distribution.sample_wm(wo_up, u);
                let wi_up = -wo_up + 2.0 * wo_up.dot(wm) * wm;
                if wi_up.z <= 0.0 {
                    return None;
                }
                let wi = if flip { flip_z(wi_up) } else { wi_up };
                let pdf = self.pdf(wo, wi);
                (pdf > 0.0 && pdf.is_finite()).then(|| BsdfSample {
                    wi,
                    f: self.eval(wo, wi),
                    pdf,
                    lobe: Lobe::Glossy,
                    eta: 1.0,
                })
            }
        }
    }
}

/// The probability of choosing the Phong specular lobe: proportional to the mean `k_s`.
fn phong_specular_probability(kd: Vec3, ks: Vec3) -> f32 {
    let (d, s) = (mean(kd), mean(ks));
    if d + s > 0.0 { s / (d + s) } else { 0.5 }
}

/// Reflectances must be finite and in `[0, 1]`.
fn check_reflectance(what: &'static str, c: Vec3) -> Result<Vec3, LightingError> {
    let c = check_color(what, c)?;
    if c.max_element() > 1.0 {
        return Err(LightingError::InvalidColor {
            what,
            value: c.to_array(),
        });
    }
    Ok(c)
}

/// pbrt-v4 `DielectricBxDF::Sample_f` for the smooth case.
fn sample_dielectric(eta: f32, wo: Vec3, uc: f32, mode: TransportMode) -> Option<BsdfSample> {
    let r = fresnel_dielectric(wo.z, eta);
    let t = 1.0 - r;
    if uc < r / (r + t) {
        // Specular reflection, chosen with probability R.
        let wi = Vec3::new(-wo.x, -wo.y, wo.z);
        Some(BsdfSample {
            wi,
            f: Vec3::splat(r / abs_cos_theta(wi)),
            pdf: r / (r + t),
            lobe: Lobe::SpecularReflection,
            eta: 1.0,
        })
    } else {
        // Specular transmission, chosen with probability T.
        match refract(wo, Vec3::Z, eta) {
            Refraction::Transmitted { wt, eta: used } => {
                let mut ft = t / abs_cos_theta(wt);
                if mode == TransportMode::Radiance {
                    ft /= used * used;
                }
                Some(BsdfSample {
                    wi: wt,
                    f: Vec3::splat(ft),
                    pdf: t / (r + t),
                    lobe: Lobe::SpecularTransmission,
                    eta: used,
                })
            }
            // F = 1 under total internal reflection, so this branch has probability 0.
            Refraction::TotalInternalReflection => None,
        }
    }
}

#[cfg(test)]
mod tests;
