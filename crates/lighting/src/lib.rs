//! # infographe-lighting
//!
//! The course's lighting chapters as a library, shared by the rasterizer and the ray tracer:
//!
//! - [`light`]: LES TYPES DE SOURCES DE LUMIÈRE: point, directional, spot (smooth falloff),
//!   ambient, and area lights (rectangle, disk, sphere, triangle mesh) with point sampling and
//!   the solid-angle ↔ area Jacobian `cos θ' / r²` ("intégrer sur les points de la lumière").
//!   Visibility is always an *input*: the rasterizer passes a shadow-map lookup, the ray tracer
//!   a shadow ray, and both get the same numbers otherwise.
//! - [`phong`]: L'ÉQUATION D'ÉCLAIRAGE `Iₐkₐ + Σₚ Iₚ (k_d (n·lₚ) + k_s (rₚ·v)ⁿ)`, each term
//!   separately (the Ambient / Diffuse / Specular picture), Blinn–Phong, and the energy
//!   normalisation for physically based use.
//! - [`material`]: one parameter set ([`Material`]) that both renderers read, and
//!   [`estimate_direct`], the next-event estimate `f·Lᵢ·|cos θᵢ|·V/pdf` both can call with their
//!   own visibility (the rasterizer's classic equation is [`shade_phong`]).
//! - [`shading`]: QUAND UTILISER UN MODÈLE D'ÉCLAIRAGE? as a value ([`ShadingFrequency`]).
//! - [`optics`]: mirror reflection, Snell–Descartes refraction with total internal reflection,
//!   exact dielectric Fresnel and Schlick's approximation.
//! - [`bsdf`]: [`Bsdf`] with `eval / sample / pdf` (pbrt naming): Lambertian, normalised Phong,
//!   perfect mirror, smooth dielectric, GGX microfacet conductor with visible-normal sampling.
//! - [`sampling`]: the warps as pbrt-style triads `sample_x(u)`, `x_pdf(..)`, `invert_x(..)`.
//!
//! ## Conventions (written once)
//!
//! - Colours are linear-sRGB [`glam::Vec3`] in f32; a coloured light on a coloured surface is
//!   the component-wise product (the course's "La lumière bleue sur la surface rouge?" is
//!   `(0,0,1)·(1,0,0) = (0,0,0)`: black).
//! - Every direction handed to a shading function is a **unit** vector (the course's "il faut
//!   toujours normaliser les vecteurs en shading"); this is checked by `debug_assert!` in the hot
//!   functions, and constructors that take user data return [`LightingError`] instead.
//! - BSDFs work in the **local shading frame** ([`ShadingFrame`]): the shading normal is `+z`,
//!   `cos θ = w.z`. `wo` points from the surface toward the viewer (or the previous path vertex),
//!   `wi` from the surface toward the light (or the next vertex); both point *away* from the
//!   surface. `f(wo, wi)` excludes the cosine factor; a sample's weight is
//!   `f · |cos θᵢ| / pdf`.
//! - Densities are with respect to solid angle for directions and to area for points, and each
//!   function says which. Delta distributions (mirror, glass, point lights) are flagged and
//!   have `eval = 0`, `pdf = 0` outside their `sample`.
//! - No randomness inside: every sampling routine takes its uniform numbers `u ∈ [0,1)ᵏ` as
//!   arguments, so that renders are reproducible bit for bit whatever the thread count.

pub use glam;

pub mod bsdf;
pub mod frame;
pub mod light;
pub mod material;
pub mod optics;
pub mod phong;
pub mod sampling;
pub mod shading;

#[cfg(test)]
mod testing;

pub use bsdf::{Bsdf, BsdfSample, Ggx, Lobe, TransportMode};
pub use frame::ShadingFrame;
pub use light::{AreaLight, AreaSampling, Attenuation, Emitter, Light, LightSample, shade_phong};
pub use material::{Material, ShadingPoint, estimate_direct};
pub use phong::{Phong, PhongTerms, SpecularModel};
pub use shading::ShadingFrequency;

/// Errors from constructing lights, materials and BSDFs out of user data: bad input is
/// reported, never turned into NaN further down the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum LightingError {
    /// A normal or direction of zero (or non-finite) length was given where a direction is
    /// needed.
    #[error("zero-length or non-finite {what}: a direction is needed")]
    ZeroDirection {
        /// Which argument was at fault.
        what: &'static str,
    },
    /// A colour has a NaN, infinite or negative component.
    #[error("invalid colour for {what}: {value:?} (components must be finite and ≥ 0)")]
    InvalidColor {
        /// Which argument was at fault.
        what: &'static str,
        /// The offending colour.
        value: [f32; 3],
    },
    /// A scalar parameter is outside its documented range (negative exponent or roughness,
    /// cone angles out of order, non-positive radius, ...).
    #[error("{what} = {value} is out of range: {expected}")]
    OutOfRange {
        /// Which parameter was at fault.
        what: &'static str,
        /// The offending value.
        value: f32,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A triangle (or rectangle) of an emitter has zero area, so it cannot be sampled.
    #[error("degenerate emitter geometry: {what}")]
    DegenerateEmitter {
        /// What is degenerate.
        what: &'static str,
    },
}

/// Checks that a colour is usable: finite, non-negative components.
pub fn check_color(what: &'static str, c: glam::Vec3) -> Result<glam::Vec3, LightingError> {
    if c.is_finite() && c.min_element() >= 0.0 {
        Ok(c)
    } else {
        Err(LightingError::InvalidColor {
            what,
            value: c.to_array(),
        })
    }
}

/// Normalises a user-supplied direction, refusing zero-length and non-finite vectors.
pub fn check_direction(what: &'static str, v: glam::Vec3) -> Result<glam::Vec3, LightingError> {
    let len = v.length();
    if v.is_finite() && len.is_finite() && len > 0.0 {
        let n = v / len;
        // A subnormal vector can have a finite non-zero length yet overflow on division.
        if n.is_finite() {
            return Ok(n);
        }
    }
    Err(LightingError::ZeroDirection { what })
}

/// Checks that a scalar is finite and in `[lo, hi]`.
pub(crate) fn check_range(
    what: &'static str,
    value: f32,
    lo: f32,
    hi: f32,
    expected: &'static str,
) -> Result<f32, LightingError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(LightingError::OutOfRange {
            what,
            value,
            expected,
        })
    }
}

/// `debug_assert!` that a direction is unit length. The tolerance is 1e-3 relative: a vector
/// normalised in f32 is within a few ulps of 1 (≈ 1e-7), and one interpolated across a
/// triangle and *not* renormalised is off by up to tens of percent, so 1e-3 separates
/// "normalised, with rounding" from "forgot to normalise" with margin on both sides.
#[inline]
#[track_caller]
pub(crate) fn debug_assert_unit(what: &str, v: glam::Vec3) {
    debug_assert!(
        (v.length_squared() - 1.0).abs() <= 2e-3,
        "{what} must be normalised (il faut toujours normaliser), got {v:?} of length {}",
        v.length()
    );
}
