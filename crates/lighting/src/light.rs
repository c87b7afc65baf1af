//! LES TYPES DE SOURCES DE LUMIÈRE and LES LUMIÈRES SURFACIQUES.
//!
//! | light | defined by (course) | quantity | `sample_li` |
//! | --- | --- | --- | --- |
//! | [`Light::Point`] | "la position seulement" | intensity `I` (W/sr) | delta: `I·att(d)` from the position |
//! | [`Light::Directional`] | "la direction seulement", parallel rays | irradiance `E` on a perpendicular surface | delta: `E` from `−direction` |
//! | [`Light::Spot`] | "la position, la direction et l'intervalle des angles" | `I` × smooth falloff | delta |
//! | [`Light::Ambient`] | the `Iₐ` of the Phong equation | radiance of a uniform environment | uniform sphere |
//! | [`Light::Area`] | "nombre infini de rayons lumineux" | radiance `L` of the surface | a point on the emitter |
//!
//! **Visibility is an input.** [`Light::sample_li`] returns the incident direction and radiance
//! *ignoring occluders* together with the segment a shadow test needs ([`LightSample::point`],
//! [`LightSample::distance`]); the caller multiplies by its visibility (a shadow-map lookup in
//! the rasterizer, a shadow ray in the ray tracer). [`shade_phong`] takes that visibility as a
//! closure, so both renderers evaluate the same equation with the same lights.
//!
//! **Area lights and the Jacobian.** The course rewrites the integral over directions as one
//! over the light's points `p = F(s, t)`; the change of variables carries the Jacobian
//! `dω = cos θ' / r² dA` (θ' the angle at the light between its normal and the direction to the
//! shaded point, `r` the distance), which the course's slide leaves implicit. Sampling a point
//! with area density `p_A` is therefore sampling a direction with solid-angle density
//! `p_ω = p_A · r² / |cos θ'|`, and every [`LightSample::pdf`] here is per steradian.
//! [`AreaSampling`] chooses between uniform-area sampling and sampling the solid angle directly
//! (sphere: the cone of directions it subtends; rectangle: the spherical rectangle of Ureña,
//! Fajardo and King, EGSR 2013), which removes the `r²/cos θ'` factor from the variance.
//!
//! **Local illumination.** The rasterizer's Phong equation has no integral: [`Light::far_field`]
//! replaces an area light by a point at its centre with the emitter's radiant intensity
//! `I(θ') = L·A·cos θ'` (a sphere: `L·πr²`), exact in the limit of a small or distant light.

use glam::{DVec3, Vec2, Vec3};
use std::f32::consts::PI;

use crate::phong::{Phong, PhongTerms};
use crate::sampling::{
    safe_sqrt, sample_uniform_disk_concentric, sample_uniform_sphere, sample_uniform_triangle,
    uniform_sphere_pdf,
};
use crate::{LightingError, check_color, check_direction, check_range, debug_assert_unit};
use infographe_math::geometry::{orthonormal_basis, orthonormal_basis_f64};

/// Distance attenuation `1/(c + l·d + q·d²)` of point and spot lights (the OpenGL fixed
/// pipeline's three coefficients). Physically, light falls off as `1/d²`
/// ([`Attenuation::INVERSE_SQUARE`]); the course's equation uses `Iₚ` as given
/// ([`Attenuation::NONE`]).
///
/// [`Attenuation::new`] validates the coefficients (finite, ≥ 0, not all zero). The fields are
/// public and unchecked when written directly; [`Attenuation::factor`] then returns 0 (no
/// light) where the denominator is not positive, e.g. all coefficients zero, instead of ∞ or
/// NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attenuation {
    /// Constant coefficient `c`.
    pub constant: f32,
    /// Linear coefficient `l`.
    pub linear: f32,
    /// Quadratic coefficient `q`.
    pub quadratic: f32,
}

impl Attenuation {
    /// `1/d²`: the physical law, the default.
    pub const INVERSE_SQUARE: Attenuation = Attenuation {
        constant: 0.0,
        linear: 0.0,
        quadratic: 1.0,
    };
    /// No attenuation: `Iₚ` reaches every point unchanged.
    pub const NONE: Attenuation = Attenuation {
        constant: 1.0,
        linear: 0.0,
        quadratic: 0.0,
    };

    /// Validated coefficients: finite, ≥ 0, not all zero.
    pub fn new(constant: f32, linear: f32, quadratic: f32) -> Result<Self, LightingError> {
        let a = Attenuation {
            constant: check_range("attenuation.constant", constant, 0.0, f32::MAX, "≥ 0")?,
            linear: check_range("attenuation.linear", linear, 0.0, f32::MAX, "≥ 0")?,
            quadratic: check_range("attenuation.quadratic", quadratic, 0.0, f32::MAX, "≥ 0")?,
        };
        if constant + linear + quadratic > 0.0 {
            Ok(a)
        } else {
            Err(LightingError::OutOfRange {
                what: "attenuation",
                value: 0.0,
                expected: "at least one coefficient > 0",
            })
        }
    }

    /// The factor at distance `d`; 0 where the denominator is not positive (or is NaN), which
    /// only unvalidated coefficients can produce (see the type's notes).
    #[inline]
    pub fn factor(&self, d: f32) -> f32 {
        let den = self.constant + d * (self.linear + d * self.quadratic);
        if den > 0.0 { 1.0 / den } else { 0.0 }
    }
}

impl Default for Attenuation {
    fn default() -> Self {
        Attenuation::INVERSE_SQUARE
    }
}

/// A light source. Build with the validating constructors ([`Light::point`], ...).
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// Light from a point.
    Point {
        /// Position in world space.
        position: Vec3,
        /// Radiant intensity `I` (per steradian), a linear-sRGB colour.
        intensity: Vec3,
        /// Distance attenuation.
        attenuation: Attenuation,
    },
    /// Parallel rays, "la lumière ponctuelle à l'infinité".
    Directional {
        /// Unit direction in which the light *travels* (from the light toward the scene).
        direction: Vec3,
        /// Irradiance on a surface perpendicular to the rays.
        irradiance: Vec3,
    },
    /// A point light restricted to a cone, with a smooth (smoothstep) edge.
    Spot {
        /// Position in world space.
        position: Vec3,
        /// Unit axis of the cone, pointing away from the light.
        direction: Vec3,
        /// `cos` of the inner angle: full intensity within it.
        cos_inner: f32,
        /// `cos` of the outer angle: no light beyond it.
        cos_outer: f32,
        /// Radiant intensity on the axis.
        intensity: Vec3,
        /// Distance attenuation.
        attenuation: Attenuation,
    },
    /// The ambient term `Iₐ`; for the path tracer, a uniform environment of that radiance.
    Ambient {
        /// Ambient intensity / environment radiance.
        intensity: Vec3,
    },
    /// An emitting surface.
    Area(AreaLight),
}

/// One sampled light contribution at a shaded point, before visibility.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the shaded point toward the light.
    pub wi: Vec3,
    /// Incident radiance along `wi` (area and ambient lights) or, for delta lights, the
    /// intensity arriving at the point (`I·att(d)`, or `E`): the `Iₚ` of the Phong equation.
    pub li: Vec3,
    /// Density of `wi` per steradian; 1 for delta lights (their estimator is `f·li·cos`).
    pub pdf: f32,
    /// Distance to the light point (`f32::INFINITY` for directional and ambient lights).
    pub distance: f32,
    /// The sampled point on the light, the far end of the shadow segment.
    pub point: Option<Vec3>,
    /// The light's surface normal at `point` (area lights).
    pub normal: Option<Vec3>,
    /// Whether the light is a delta distribution (cannot be hit by a ray).
    pub delta: bool,
}

impl LightSample {
    /// The Monte Carlo weight `li / pdf` (for delta lights just `li`), times a visibility in
    /// `[0, 1]` supplied by the renderer.
    pub fn weight(&self, visibility: f32) -> Vec3 {
        if self.pdf > 0.0 {
            self.li * (visibility / self.pdf)
        } else {
            Vec3::ZERO
        }
    }
}

/// `smoothstep(a, b, x)` = `3t² − 2t³`, `t = clamp((x − a)/(b − a))`: C¹ at both ends.
#[inline]
fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    if a == b {
        return if x >= a { 1.0 } else { 0.0 };
    }
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Light {
    /// A point light at `position` with intensity `intensity` and `1/d²` attenuation.
    pub fn point(position: Vec3, intensity: Vec3) -> Result<Self, LightingError> {
        if !position.is_finite() {
            return Err(LightingError::OutOfRange {
                what: "point light position",
                value: f32::NAN,
                expected: "finite coordinates",
            });
        }
        Ok(Light::Point {
            position,
            intensity: check_color("point light intensity", intensity)?,
            attenuation: Attenuation::INVERSE_SQUARE,
        })
    }

    /// A directional light travelling along `direction` (normalised here).
    pub fn directional(direction: Vec3, irradiance: Vec3) -> Result<Self, LightingError> {
        Ok(Light::Directional {
            direction: check_direction("directional light direction", direction)?,
            irradiance: check_color("directional light irradiance", irradiance)?,
        })
    }

    /// A spot light at `position` aimed along `direction`, full intensity within
    /// `inner_deg` of the axis, none beyond `outer_deg`, smooth in between
    /// (`0 ≤ inner ≤ outer ≤ 180`, degrees).
    pub fn spot(
        position: Vec3,
        direction: Vec3,
        inner_deg: f32,
        outer_deg: f32,
        intensity: Vec3,
    ) -> Result<Self, LightingError> {
        let outer = check_range("spot outer angle", outer_deg, 0.0, 180.0, "in [0°, 180°]")?;
        let inner = check_range("spot inner angle", inner_deg, 0.0, outer, "in [0°, outer]")?;
        if !position.is_finite() {
            return Err(LightingError::OutOfRange {
                what: "spot light position",
                value: f32::NAN,
                expected: "finite coordinates",
            });
        }
        Ok(Light::Spot {
            position,
            direction: check_direction("spot direction", direction)?,
            cos_inner: inner.to_radians().cos(),
            cos_outer: outer.to_radians().cos(),
            intensity: check_color("spot intensity", intensity)?,
            attenuation: Attenuation::INVERSE_SQUARE,
        })
    }

    /// An ambient light `Iₐ`.
    pub fn ambient(intensity: Vec3) -> Result<Self, LightingError> {
        Ok(Light::Ambient {
            intensity: check_color("ambient intensity", intensity)?,
        })
    }

    /// The same light with another attenuation (point and spot lights; others unchanged).
    pub fn with_attenuation(mut self, att: Attenuation) -> Self {
        if let Light::Point { attenuation, .. } | Light::Spot { attenuation, .. } = &mut self {
            *attenuation = att;
        }
        self
    }

    /// Whether the light is a delta distribution (point, directional, spot).
    pub fn is_delta(&self) -> bool {
        matches!(
            self,
            Light::Point { .. } | Light::Directional { .. } | Light::Spot { .. }
        )
    }

    /// The spot's angular falloff `smoothstep(cos_outer, cos_inner, cos_theta)`, where
    /// `cos_theta` is the cosine of the angle between the spot's axis and the unit direction
    /// from the light toward the lit point: 1 within the inner cone, 0 beyond the outer one.
    pub fn spot_falloff(cos_inner: f32, cos_outer: f32, cos_theta: f32) -> f32 {
        smoothstep(cos_outer, cos_inner, cos_theta)
    }

    /// Samples the light as seen from `p` with the uniform numbers `u` (ignored by delta
    /// lights). `None` when the light sends nothing toward `p` (behind a one-sided emitter,
    /// outside a spot's cone, zero density).
    pub fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        match self {
            Light::Point {
                position,
                intensity,
                attenuation,
            } => {
                let d = *position - p;
                let dist = d.length();
                (dist > 0.0).then(|| LightSample {
                    wi: d / dist,
                    li: *intensity * attenuation.factor(dist),
                    pdf: 1.0,
                    distance: dist,
                    point: Some(*position),
                    normal: None,
                    delta: true,
                })
            }
            Light::Spot {
                position,
                direction,
                cos_inner,
                cos_outer,
                intensity,
                attenuation,
            } => {
                let d = *position - p;
                let dist = d.length();
                if dist == 0.0 {
                    return None;
                }
                let wi = d / dist;
                let falloff = Light::spot_falloff(*cos_inner, *cos_outer, (-wi).dot(*direction));
                (falloff > 0.0).then(|| LightSample {
                    wi,
                    li: *intensity * (falloff * attenuation.factor(dist)),
                    pdf: 1.0,
                    distance: dist,
                    point: Some(*position),
                    normal: None,
                    delta: true,
                })
            }
            Light::Directional {
                direction,
                irradiance,
            } => Some(LightSample {
                wi: -*direction,
                li: *irradiance,
                pdf: 1.0,
                distance: f32::INFINITY,
                point: None,
                normal: None,
                delta: true,
            }),
            Light::Ambient { intensity } => Some(LightSample {
                wi: sample_uniform_sphere(u),
                li: *intensity,
                pdf: uniform_sphere_pdf(),
                distance: f32::INFINITY,
                point: None,
                normal: None,
                delta: false,
            }),
            Light::Area(a) => a.sample_li(p, u),
        }
    }

    /// The density per steradian with which [`Light::sample_li`] from `p` produces the unit
    /// direction `wi`; 0 for delta lights (a ray never hits them).
    pub fn pdf_li(&self, p: Vec3, wi: Vec3) -> f32 {
        match self {
            Light::Ambient { .. } => uniform_sphere_pdf(),
            Light::Area(a) => a.pdf_li(p, wi),
            _ => 0.0,
        }
    }

    /// The light as a single direction and intensity for local illumination (the Phong
    /// equation): delta lights exactly, area lights in the far-field approximation (see the
    /// module notes), ambient lights not at all (they enter as `Iₐ`).
    pub fn far_field(&self, p: Vec3) -> Option<LightSample> {
        match self {
            Light::Ambient { .. } => None,
            Light::Area(a) => a.far_field(p),
            _ => self.sample_li(p, Vec2::splat(0.5)),
        }
    }

    /// Emitted power (W, per channel), for choosing lights in proportion to it; `None` for
    /// lights of infinite extent (directional, ambient), whose power depends on the scene size.
    pub fn power(&self) -> Option<Vec3> {
        match self {
            Light::Point { intensity, .. } => Some(4.0 * PI * *intensity),
            Light::Spot {
                intensity,
                cos_inner,
                cos_outer,
                ..
            } => {
                // Exactly ∫ falloff dω = 2π ∫ smoothstep(x) dx over x = cos θ: 1 − cos_inner
                // for the full inner cone plus half the ramp's width (smoothstep is symmetric
                // about its midpoint, so it integrates to half), i.e. the solid angle out to
                // the middle of the falloff.
                Some(*intensity * (2.0 * PI * (1.0 - 0.5 * (cos_inner + cos_outer))))
            }
            Light::Area(a) => Some(a.power()),
            _ => None,
        }
    }
}

/// Sums the Phong equation over `lights` at point `p` (unit normal `n`, unit direction to the
/// viewer `v`): ambient lights add to `Iₐ`, the others contribute `Iₚ =` [`Light::far_field`]
/// intensity times `visibility(index, &sample)`. The rasterizer passes a shadow-map lookup, the
/// Whitted ray tracer a shadow ray, a test `|_, _| 1.0`.
pub fn shade_phong(
    phong: &Phong,
    p: Vec3,
    n: Vec3,
    v: Vec3,
    lights: &[Light],
    mut visibility: impl FnMut(usize, &LightSample) -> f32,
) -> PhongTerms {
    let mut terms = PhongTerms::default();
    for (i, light) in lights.iter().enumerate() {
        if let Light::Ambient { intensity } = light {
            terms.ambient += phong.ambient_term(*intensity);
        } else if let Some(s) = light.far_field(p) {
            let vis = visibility(i, &s);
            if vis > 0.0 {
                terms += phong.light_terms(n, s.wi, v, s.li * vis);
            }
        }
    }
    terms
}

// ---------------------------------------------------------------------------------------------
// Area lights

/// How an area light chooses its points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AreaSampling {
    /// Uniform over the area, density converted to solid angle by `r²/|cos θ'|`. Unbiased, but
    /// its estimate has a heavy tail when the shaded point is close to the emitter (the
    /// `1/r²` of the few points next to it): 4e5 samples of a unit sphere from `1.0002 R` read
    /// 0.07 instead of 3.14. Use it to compare strategies, not near emitters.
    Area,
    /// Uniform over the solid angle the emitter subtends (sphere: its cone, computed in f64 so
    /// that it stays exact right down to the surface; rectangle: the spherical rectangle above
    /// 3e-4 sr, area sampling below); disks and meshes fall back to [`AreaSampling::Area`].
    #[default]
    SolidAngle,
}

/// The shape of an emitter.
#[derive(Clone, Debug, PartialEq)]
pub enum Emitter {
    /// The rectangle `corner + s·edge_u + t·edge_v`, `s, t ∈ [0,1]`, normal
    /// `edge_u × edge_v` normalised.
    Rectangle {
        /// One corner.
        corner: Vec3,
        /// First edge.
        edge_u: Vec3,
        /// Second edge, perpendicular to the first.
        edge_v: Vec3,
    },
    /// A disk.
    Disk {
        /// Centre.
        center: Vec3,
        /// Unit normal (the emitting side).
        normal: Vec3,
        /// Radius.
        radius: f32,
    },
    /// A sphere, emitting outward: a point on or inside it receives nothing (`sample_li` is
    /// `None`, `pdf_li` is 0 there), and so does a point from which it subtends a solid angle
    /// too small for its density to be an f32 (below ~1e-38 sr, e.g. radius 1e-20 at
    /// distance 1: at most `L·Ω` of irradiance is lost).
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
    /// Triangles `[p₀, p₁, p₂]`, each emitting on the side of `(p₁−p₀)×(p₂−p₀)`.
    Mesh(TriangleMesh),
}

/// Triangles with the cumulative area table used to choose one in proportion to its area.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleMesh {
    triangles: Vec<[Vec3; 3]>,
    /// `cdf[i]` = area of triangles `0..=i` / total.
    cdf: Vec<f32>,
    area: f32,
}

impl TriangleMesh {
    /// Builds the area table. Errors on an empty mesh, a non-finite coordinate or a
    /// zero-area triangle (which could never be sampled and would divide by zero).
    pub fn new(triangles: &[[Vec3; 3]]) -> Result<Self, LightingError> {
        if triangles.is_empty() {
            return Err(LightingError::DegenerateEmitter { what: "empty mesh" });
        }
        let mut cdf = Vec::with_capacity(triangles.len());
        let mut total = 0.0f64;
        for t in triangles {
            if !t.iter().all(|p| p.is_finite()) {
                return Err(LightingError::DegenerateEmitter {
                    what: "non-finite mesh vertex",
                });
            }
            let a = infographe_math::geometry::triangle_area(t[0], t[1], t[2]);
            if a.is_nan() || a <= 0.0 {
                return Err(LightingError::DegenerateEmitter {
                    what: "zero-area triangle",
                });
            }
            total += a as f64;
            cdf.push(total);
        }
        Ok(TriangleMesh {
            triangles: triangles.to_vec(),
            cdf: cdf.iter().map(|c| (c / total) as f32).collect(),
            area: total as f32,
        })
    }

    /// The triangles.
    pub fn triangles(&self) -> &[[Vec3; 3]] {
        &self.triangles
    }

    /// Total area.
    pub fn area(&self) -> f32 {
        self.area
    }
}

/// An emitting surface of uniform radiance.
#[derive(Clone, Debug, PartialEq)]
pub struct AreaLight {
    /// The shape.
    pub emitter: Emitter,
    /// Emitted radiance `L` (uniform over the surface and over directions: a Lambertian
    /// emitter).
    pub radiance: Vec3,
    /// Whether both sides emit.
    pub two_sided: bool,
    /// How points are chosen.
    pub sampling: AreaSampling,
}

/// A point on an emitter with its unit normal and area density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// Position.
    pub p: Vec3,
    /// Unit normal (the emitting side).
    pub n: Vec3,
    /// Density per unit area.
    pub pdf_area: f32,
}

/// The solid angle below which spherical-rectangle sampling falls back to area sampling: there
/// its trigonometry loses more digits than the area sampling's variance costs (pbrt-v4 uses the
/// same idea with 3e-4 sr).
const MIN_SPHERICAL_RECT_SR: f32 = 3e-4;

impl AreaLight {
    /// A one-sided rectangle light. The edges must be perpendicular (to 1e-4 relative: a
    /// parallelogram cannot be sampled as a spherical rectangle) and non-zero.
    pub fn rectangle(
        corner: Vec3,
        edge_u: Vec3,
        edge_v: Vec3,
        radiance: Vec3,
    ) -> Result<Self, LightingError> {
        let lu = edge_u.length();
        let lv = edge_v.length();
        if !(corner.is_finite() && lu > 0.0 && lv > 0.0 && lu.is_finite() && lv.is_finite()) {
            return Err(LightingError::DegenerateEmitter {
                what: "rectangle with a zero or non-finite edge",
            });
        }
        if edge_u.dot(edge_v).abs() > 1e-4 * lu * lv {
            return Err(LightingError::DegenerateEmitter {
                what: "rectangle edges are not perpendicular",
            });
        }
        Self::from_emitter(
            Emitter::Rectangle {
                corner,
                edge_u,
                edge_v,
            },
            radiance,
        )
    }

    /// A one-sided disk light.
    pub fn disk(
        center: Vec3,
        normal: Vec3,
        radius: f32,
        radiance: Vec3,
    ) -> Result<Self, LightingError> {
        let radius = check_range("disk radius", radius, f32::MIN_POSITIVE, f32::MAX, "> 0")?;
        let normal = check_direction("disk normal", normal)?;
        if !center.is_finite() {
            return Err(LightingError::DegenerateEmitter {
                what: "non-finite disk centre",
            });
        }
        Self::from_emitter(
            Emitter::Disk {
                center,
                normal,
                radius,
            },
            radiance,
        )
    }

    /// A sphere light.
    pub fn sphere(center: Vec3, radius: f32, radiance: Vec3) -> Result<Self, LightingError> {
        let radius = check_range("sphere radius", radius, f32::MIN_POSITIVE, f32::MAX, "> 0")?;
        if !center.is_finite() {
            return Err(LightingError::DegenerateEmitter {
                what: "non-finite sphere centre",
            });
        }
        Self::from_emitter(Emitter::Sphere { center, radius }, radiance)
    }

    /// A one-sided triangle-mesh light.
    pub fn mesh(triangles: &[[Vec3; 3]], radiance: Vec3) -> Result<Self, LightingError> {
        Self::from_emitter(Emitter::Mesh(TriangleMesh::new(triangles)?), radiance)
    }

    fn from_emitter(emitter: Emitter, radiance: Vec3) -> Result<Self, LightingError> {
        Ok(AreaLight {
            emitter,
            radiance: check_color("area light radiance", radiance)?,
            two_sided: false,
            sampling: AreaSampling::default(),
        })
    }

    /// The same light with another sampling strategy.
    pub fn with_sampling(mut self, sampling: AreaSampling) -> Self {
        self.sampling = sampling;
        self
    }

    /// The same light emitting on both sides (a sphere emits outward only, whatever this says).
    pub fn two_sided(mut self, two_sided: bool) -> Self {
        self.two_sided = two_sided;
        self
    }

    /// Wraps it as a [`Light`].
    pub fn into_light(self) -> Light {
        Light::Area(self)
    }

    /// Surface area.
    pub fn area(&self) -> f32 {
        match &self.emitter {
            Emitter::Rectangle { edge_u, edge_v, .. } => edge_u.cross(*edge_v).length(),
            Emitter::Disk { radius, .. } => PI * radius * radius,
            Emitter::Sphere { radius, .. } => 4.0 * PI * radius * radius,
            Emitter::Mesh(m) => m.area,
        }
    }

    /// Emitted power `π·L·A` (twice that if two-sided).
    pub fn power(&self) -> Vec3 {
        let sides = if self.two_sided && !matches!(self.emitter, Emitter::Sphere { .. }) {
            2.0
        } else {
            1.0
        };
        self.radiance * (PI * self.area() * sides)
    }

    /// Radiance leaving the emitter point of normal `n` in unit direction `w`.
    #[inline]
    pub fn le(&self, n: Vec3, w: Vec3) -> Vec3 {
        let c = n.dot(w);
        let sphere = matches!(self.emitter, Emitter::Sphere { .. });
        if c > 0.0 || (self.two_sided && !sphere && c < 0.0) {
            self.radiance
        } else {
            Vec3::ZERO
        }
    }

    /// A uniformly distributed point of the surface (density `1/A`).
    pub fn sample_area(&self, u: Vec2) -> SurfacePoint {
        let pdf_area = 1.0 / self.area();
        match &self.emitter {
            Emitter::Rectangle {
                corner,
                edge_u,
                edge_v,
            } => SurfacePoint {
                p: *corner + u.x * *edge_u + u.y * *edge_v,
                n: edge_u.cross(*edge_v).normalize(),
                pdf_area,
            },
            Emitter::Disk {
                center,
                normal,
                radius,
            } => {
                let d = sample_uniform_disk_concentric(u) * *radius;
                let (b1, b2) = orthonormal_basis(*normal);
                SurfacePoint {
                    p: *center + d.x * b1 + d.y * b2,
                    n: *normal,
                    pdf_area,
                }
            }
            Emitter::Sphere { center, radius } => {
                let n = sample_uniform_sphere(u);
                SurfacePoint {
                    p: *center + *radius * n,
                    n,
                    pdf_area,
                }
            }
            Emitter::Mesh(m) => {
                // Choose a triangle by area with u.x, then reuse the remainder of u.x so that
                // the pair stays uniform on the chosen triangle.
                let i = m.cdf.partition_point(|&c| c <= u.x).min(m.cdf.len() - 1);
                let lo = if i == 0 { 0.0 } else { m.cdf[i - 1] };
                let span = m.cdf[i] - lo;
                let ux = if span > 0.0 {
                    ((u.x - lo) / span).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
                } else {
                    0.5
                };
                let t = m.triangles[i];
                let b = sample_uniform_triangle(Vec2::new(ux, u.y));
                SurfacePoint {
                    p: b[0] * t[0] + b[1] * t[1] + b[2] * t[2],
                    n: (t[1] - t[0]).cross(t[2] - t[0]).normalize(),
                    pdf_area,
                }
            }
        }
    }

    /// The nearest intersection `(t, point, unit normal)` of the ray `o + t·d` (`d` unit,
    /// `t > 0`) with the emitter, or `None`.
    pub fn intersect(&self, o: Vec3, d: Vec3) -> Option<(f32, Vec3, Vec3)> {
        match &self.emitter {
            Emitter::Rectangle {
                corner,
                edge_u,
                edge_v,
            } => {
                let n = edge_u.cross(*edge_v).normalize();
                let denom = d.dot(n);
                if denom == 0.0 {
                    return None;
                }
                let t = (*corner - o).dot(n) / denom;
                if t.is_nan() || t <= 0.0 {
                    return None;
                }
                let q = o + t * d - *corner;
                let s = q.dot(*edge_u) / edge_u.length_squared();
                let r = q.dot(*edge_v) / edge_v.length_squared();
                ((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&r)).then(|| (t, o + t * d, n))
            }
            Emitter::Disk {
                center,
                normal,
                radius,
            } => {
                let denom = d.dot(*normal);
                if denom == 0.0 {
                    return None;
                }
                let t = (*center - o).dot(*normal) / denom;
                let hit = o + t * d;
                (t > 0.0 && (hit - *center).length_squared() <= radius * radius)
                    .then_some((t, hit, *normal))
            }
            Emitter::Sphere { center, radius } => {
                // Ray Tracing Gems ch. 7: the discriminant from the distance of the centre to
                // the ray line keeps its digits for small spheres far away.
                let f = o - *center;
                let b = -f.dot(d);
                let perp = f + b * d;
                let disc = radius * radius - perp.length_squared();
                if disc < 0.0 {
                    return None;
                }
                let c = f.length_squared() - radius * radius;
                let q = b + disc.sqrt().copysign(b);
                let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q) };
                let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
                let t = if t0 > 0.0 { t0 } else { t1 };
                if t.is_nan() || t <= 0.0 {
                    return None;
                }
                let hit = o + t * d;
                Some((t, hit, (hit - *center) / *radius))
            }
            Emitter::Mesh(m) => {
                let mut best: Option<(f32, Vec3, Vec3)> = None;
                for tri in &m.triangles {
                    if let Some(t) = intersect_triangle(o, d, tri)
                        && best.is_none_or(|b| t < b.0)
                    {
                        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize();
                        best = Some((t, o + t * d, n));
                    }
                }
                best
            }
        }
    }

    /// Whether spherical (solid-angle) sampling is used from `p`, and the data it needs.
    fn solid_angle_rect(&self, p: Vec3) -> Option<SphericalRectangle> {
        if self.sampling != AreaSampling::SolidAngle {
            return None;
        }
        if let Emitter::Rectangle {
            corner,
            edge_u,
            edge_v,
        } = &self.emitter
        {
            let sr = SphericalRectangle::new(p, *corner, *edge_u, *edge_v)?;
            (sr.solid_angle >= MIN_SPHERICAL_RECT_SR).then_some(sr)
        } else {
            None
        }
    }

    /// The cone a sphere subtends from `p`, in f64, when `p` is outside it (`None` for
    /// other emitters, and for a point on or inside the sphere, which the outward emission
    /// never reaches).
    fn sphere_view(&self, p: Vec3) -> Option<SphereView> {
        if let Emitter::Sphere { center, radius } = &self.emitter {
            SphereView::new(p, *center, *radius)
        } else {
            None
        }
    }

    /// See [`Light::sample_li`].
    pub fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        if let Emitter::Sphere { .. } = &self.emitter {
            return self.sample_sphere(p, u);
        }
        // Solid-angle strategy of the rectangle.
        if let Some(sr) = self.solid_angle_rect(p) {
            let y = sr.sample(u);
            let d = y - p;
            let dist = d.length();
            if dist.is_nan() || dist <= 0.0 {
                return None;
            }
            let wi = d / dist;
            let n = sr.normal;
            let li = self.le(n, -wi);
            if li == Vec3::ZERO {
                return None;
            }
            return Some(LightSample {
                wi,
                li,
                pdf: 1.0 / sr.solid_angle,
                distance: dist,
                point: Some(y),
                normal: Some(n),
                delta: false,
            });
        }
        // Area sampling with the Jacobian r²/|cos θ'|.
        let s = self.sample_area(u);
        let d = s.p - p;
        let dist2 = d.length_squared();
        let dist = dist2.sqrt();
        if dist.is_nan() || dist <= 0.0 {
            return None;
        }
        let wi = d / dist;
        let cos_light = s.n.dot(-wi).abs();
        if cos_light == 0.0 {
            return None;
        }
        let li = self.le(s.n, -wi);
        if li == Vec3::ZERO {
            return None;
        }
        Some(LightSample {
            wi,
            li,
            pdf: s.pdf_area * dist2 / cos_light,
            distance: dist,
            point: Some(s.p),
            normal: Some(s.n),
            delta: false,
        })
    }

    /// [`AreaLight::sample_li`] for a sphere, in f64 (see [`SphereView`]).
    fn sample_sphere(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        let view = self.sphere_view(p)?;
        let wi = match self.sampling {
            AreaSampling::SolidAngle => view.sample_cone(u),
            AreaSampling::Area => {
                // A uniform point of the sphere; the far half of the sphere hides behind the
                // near one, so a point on it is refused (its direction is also that of a
                // point in front, which is the one a shadow ray would reach).
                let n = sample_uniform_sphere(u).as_dvec3();
                let y = view.center + view.radius * n;
                if n.dot(view.p - y) <= 0.0 {
                    return None;
                }
                (y - view.p).normalize()
            }
        };
        // The point, normal and density all follow from the returned f32 direction, so that
        // `pdf_li(p, wi)` gives exactly the same density (MIS needs the pair consistent).
        let wi = wi.as_vec3().normalize();
        let hit = view.hit(wi)?;
        let pdf = self.sphere_pdf(&view, &hit);
        (pdf.is_finite() && pdf > 0.0 && self.radiance != Vec3::ZERO).then(|| LightSample {
            wi,
            li: self.radiance,
            pdf,
            distance: hit.t as f32,
            point: Some(hit.point.as_vec3()),
            normal: Some(hit.normal.as_vec3().normalize()),
            delta: false,
        })
    }

    /// The density per steradian of the direction of `hit` for the sphere's strategy.
    fn sphere_pdf(&self, view: &SphereView, hit: &SphereHit) -> f32 {
        match self.sampling {
            AreaSampling::SolidAngle => {
                (1.0 / (std::f64::consts::TAU * view.one_minus_cos_max)) as f32
            }
            AreaSampling::Area => {
                let area = 4.0 * std::f64::consts::PI * view.radius * view.radius;
                (hit.t * hit.t / (hit.cos_light * area)) as f32
            }
        }
    }

    /// See [`Light::pdf_li`]: the density of `wi` for the strategy in use; 0 if the ray from
    /// `p` along `wi` misses the emitter. (For a mesh, the density of the nearest point hit,
    /// which is the one a BSDF-sampled ray finds: the right one for MIS.)
    pub fn pdf_li(&self, p: Vec3, wi: Vec3) -> f32 {
        debug_assert_unit("pdf_li direction", wi);
        if let Emitter::Sphere { .. } = &self.emitter {
            return match self.sphere_view(p).and_then(|v| v.hit(wi).map(|h| (v, h))) {
                Some((view, hit)) if self.radiance != Vec3::ZERO => {
                    let pdf = self.sphere_pdf(&view, &hit);
                    if pdf.is_finite() { pdf } else { 0.0 }
                }
                _ => 0.0,
            };
        }
        let Some((t, _, n)) = self.intersect(p, wi) else {
            return 0.0;
        };
        // The back of a one-sided emitter sends nothing, and `sample_li` never returns it.
        if self.le(n, -wi) == Vec3::ZERO {
            return 0.0;
        }
        if let Some(sr) = self.solid_angle_rect(p) {
            return 1.0 / sr.solid_angle;
        }
        let cos_light = n.dot(wi).abs();
        if cos_light == 0.0 {
            return 0.0;
        }
        t * t / (cos_light * self.area())
    }

    /// See [`Light::far_field`].
    pub fn far_field(&self, p: Vec3) -> Option<LightSample> {
        let (c, n) = match &self.emitter {
            Emitter::Rectangle {
                corner,
                edge_u,
                edge_v,
            } => (
                *corner + 0.5 * (*edge_u + *edge_v),
                Some(edge_u.cross(*edge_v).normalize()),
            ),
            Emitter::Disk { center, normal, .. } => (*center, Some(*normal)),
            Emitter::Sphere { center, .. } => (*center, None),
            Emitter::Mesh(m) => {
                // Area-weighted centroid and normal.
                let mut c = Vec3::ZERO;
                let mut an = Vec3::ZERO;
                for t in &m.triangles {
                    let cr = (t[1] - t[0]).cross(t[2] - t[0]);
                    c += (t[0] + t[1] + t[2]) / 3.0 * (0.5 * cr.length());
                    an += 0.5 * cr;
                }
                (c / m.area, an.try_normalize())
            }
        };
        let d = c - p;
        let dist = d.length();
        if dist.is_nan() || dist <= 0.0 {
            return None;
        }
        let wi = d / dist;
        let intensity = match (&self.emitter, n) {
            (Emitter::Sphere { radius, .. }, _) => self.radiance * (PI * radius * radius),
            (_, Some(n)) => {
                let cos = n.dot(-wi);
                let cos = if self.two_sided {
                    cos.abs()
                } else {
                    cos.max(0.0)
                };
                self.radiance * (self.area() * cos)
            }
            (_, None) => Vec3::ZERO,
        };
        (intensity != Vec3::ZERO).then(|| LightSample {
            wi,
            li: intensity / (dist * dist),
            pdf: 1.0,
            distance: dist,
            point: Some(c),
            normal: n,
            delta: true,
        })
    }
}

/// A sphere as seen from a point outside it, in f64.
///
/// In f32 the cone's geometry cancels close to the surface: with `d = R(1 + ε)`,
/// `cos θ_max = √(1 − R²/d²) ≈ √(2ε)` comes from `1 − R²/d²` computed with an absolute error
/// of an ulp, and pbrt-v4's construction of the point through the angle α at the centre
/// (`sin α = √(1 − cos²α)`, `cos α ≈ 1`) multiplies that error by `R/(d − R)`: the review
/// measured directions whose cosine was off by 0.76 from the sampled one at `d = 1.0001 R`
/// (irradiance +29 %). Here `d² − R²` is exact to an ulp of `d²` in f64 (products of f32 are
/// exact in f64), `1 − cos θ_max = sin²θ_max/(1 + cos θ_max)` has no cancellation, the
/// returned direction *is* the sampled one, and the point is the ray's near intersection
/// `t = (d² − R²)/(d cos θ + √(R² − d² sin²θ))` (the product of the roots over the larger one,
/// without cancellation). The relative error of the density is then a few f64 ulps divided by
/// `ε`: at `ε = 2⁻²³` (the smallest gap an f32 position can leave next to `R = 1`) that is
/// ~1e-9, so cone sampling stays exact to f32 right down to the surface.
struct SphereView {
    p: DVec3,
    center: DVec3,
    radius: f64,
    /// `d² − R²`, `d` the distance from `p` to the centre.
    gap: f64,
    /// `1 − cos θ_max`.
    one_minus_cos_max: f64,
    /// `cos θ_max`.
    cos_max: f64,
    /// Unit vector from `p` to the centre, and a basis completing it.
    axis: DVec3,
    b1: DVec3,
    b2: DVec3,
}

/// Where a direction from [`SphereView::p`] meets the sphere first.
struct SphereHit {
    t: f64,
    point: DVec3,
    normal: DVec3,
    /// `cos θ'` between the normal and the direction back to `p`, `> 0`.
    cos_light: f64,
}

impl SphereView {
    fn new(p: Vec3, center: Vec3, radius: f32) -> Option<Self> {
        let (p, center, radius) = (p.as_dvec3(), center.as_dvec3(), radius as f64);
        let v = center - p;
        let d2 = v.length_squared();
        let r2 = radius * radius;
        let gap = d2 - r2;
        if !(gap > 0.0 && d2.is_finite()) {
            return None;
        }
        let sin2_max = r2 / d2;
        let cos_max = (gap / d2).sqrt();
        let axis = v / d2.sqrt();
        let (b1, b2) = orthonormal_basis_f64(axis);
        Some(SphereView {
            p,
            center,
            radius,
            gap,
            one_minus_cos_max: sin2_max / (1.0 + cos_max),
            cos_max,
            axis,
            b1,
            b2,
        })
    }

    /// A direction uniform in the cone: `1 − cos θ = u₀ (1 − cos θ_max)`, `φ = 2πu₁`.
    fn sample_cone(&self, u: Vec2) -> DVec3 {
        let omc = u.x as f64 * self.one_minus_cos_max;
        let cos_theta = 1.0 - omc;
        let sin_theta = (omc * (2.0 - omc)).max(0.0).sqrt();
        let (sin_phi, cos_phi) = (std::f64::consts::TAU * u.y as f64).sin_cos();
        sin_theta * cos_phi * self.b1 + sin_theta * sin_phi * self.b2 + cos_theta * self.axis
    }

    /// The near intersection of the ray from `p` along the unit `wi`, `None` if it misses
    /// (or grazes: a tangent direction has no density).
    fn hit(&self, wi: Vec3) -> Option<SphereHit> {
        let w = wi.as_dvec3().normalize();
        let v = self.center - self.p;
        let along = w.dot(v);
        // `d² sin²θ` from the cross product, without the cancellation of `d² − along²`.
        let perp2 = w.cross(v).length_squared();
        let disc = self.radius * self.radius - perp2;
        if !(along > 0.0 && disc > 0.0 && w.dot(self.axis) >= self.cos_max) {
            return None;
        }
        let root = disc.sqrt();
        let t = self.gap / (along + root);
        let point = self.p + t * w;
        Some(SphereHit {
            t,
            point,
            normal: (point - self.center) / self.radius,
            cos_light: root / self.radius,
        })
    }
}

/// Ray–triangle intersection (Möller–Trumbore; adequate for `pdf_li`, whose rays come from
/// sampled directions and never aim at shared edges on purpose). Returns `t > 0`.
fn intersect_triangle(o: Vec3, d: Vec3, tri: &[Vec3; 3]) -> Option<f32> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = o - tri[0];
    let b1 = tv.dot(pv) * inv;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let qv = tv.cross(e1);
    let b2 = d.dot(qv) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    let t = e2.dot(qv) * inv;
    (t > 0.0).then_some(t)
}

/// Ureña, Fajardo, King, "An Area-Preserving Parametrization for Spherical Rectangles"
/// (EGSR 2013): the rectangle as seen from a point, sampled uniformly in solid angle.
struct SphericalRectangle {
    o: Vec3,
    x: Vec3,
    y: Vec3,
    z: Vec3,
    z0: f32,
    x0: f32,
    x1: f32,
    y0: f32,
    y1: f32,
    b0: f32,
    b1: f32,
    k: f32,
    solid_angle: f32,
    /// The emitter's own normal (`edge_u × edge_v`), for emission.
    normal: Vec3,
}

impl SphericalRectangle {
    fn new(o: Vec3, corner: Vec3, edge_u: Vec3, edge_v: Vec3) -> Option<Self> {
        let exl = edge_u.length();
        let eyl = edge_v.length();
        let x = edge_u / exl;
        let y = edge_v / eyl;
        let normal = x.cross(y);
        let mut z = normal;
        let d = corner - o;
        let mut z0 = d.dot(z);
        // Flip z so that the rectangle is at negative z0 (the paper's convention).
        if z0 > 0.0 {
            z = -z;
            z0 = -z0;
        }
        if z0 == 0.0 {
            return None;
        }
        let x0 = d.dot(x);
        let y0 = d.dot(y);
        let x1 = x0 + exl;
        let y1 = y0 + eyl;
        let v00 = Vec3::new(x0, y0, z0);
        let v01 = Vec3::new(x0, y1, z0);
        let v10 = Vec3::new(x1, y0, z0);
        let v11 = Vec3::new(x1, y1, z0);
        let n0 = v00.cross(v10).try_normalize()?;
        let n1 = v10.cross(v11).try_normalize()?;
        let n2 = v11.cross(v01).try_normalize()?;
        let n3 = v01.cross(v00).try_normalize()?;
        let g0 = (-n0.dot(n1)).clamp(-1.0, 1.0).acos();
        let g1 = (-n1.dot(n2)).clamp(-1.0, 1.0).acos();
        let g2 = (-n2.dot(n3)).clamp(-1.0, 1.0).acos();
        let g3 = (-n3.dot(n0)).clamp(-1.0, 1.0).acos();
        let k = 2.0 * PI - g2 - g3;
        let solid_angle = g0 + g1 - k;
        (solid_angle > 0.0).then_some(SphericalRectangle {
            o,
            x,
            y,
            z,
            z0,
            x0,
            x1,
            y0,
            y1,
            b0: n0.z,
            b1: n2.z,
            k,
            solid_angle,
            normal,
        })
    }

    fn sample(&self, u: Vec2) -> Vec3 {
        // Compute the x coordinate: invert the solid angle of the sub-rectangle [x0, xu].
        let au = u.x * self.solid_angle + self.k;
        let fu = (au.cos() * self.b0 - self.b1) / au.sin();
        let cu = (1.0 / (fu * fu + self.b0 * self.b0).sqrt())
            .copysign(fu)
            .clamp(-1.0, 1.0);
        let xu = (-(cu * self.z0) / safe_sqrt(1.0 - cu * cu)).clamp(self.x0, self.x1);
        // Then y, uniformly in the projected height h.
        let d = (xu * xu + self.z0 * self.z0).sqrt();
        let h0 = self.y0 / (d * d + self.y0 * self.y0).sqrt();
        let h1 = self.y1 / (d * d + self.y1 * self.y1).sqrt();
        let hv = h0 + u.y * (h1 - h0);
        let hv2 = hv * hv;
        let yv = if hv2 < 1.0 - 1e-6 {
            (hv * d / (1.0 - hv2).sqrt()).clamp(self.y0, self.y1)
        } else {
            self.y1
        };
        self.o + xu * self.x + yv * self.y + self.z0 * self.z
    }
}

#[cfg(test)]
mod tests;
