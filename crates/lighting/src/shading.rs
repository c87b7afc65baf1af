//! QUAND UTILISER UN MODÈLE D'ÉCLAIRAGE? — the shading frequency as a value the rasterizer
//! reads: where the illumination equation is evaluated and what is interpolated.
//!
//! | frequency | course | illumination evaluated | normal used | interpolated across the triangle |
//! | --- | --- | --- | --- | --- |
//! | [`ShadingFrequency::Flat`] | "par polygone, l'ombrage plat" | once per face | the face normal | nothing: one colour |
//! | [`ShadingFrequency::Gouraud`] | "par sommet, l'ombrage de Gouraud" | per vertex | vertex normals | the colours (specular highlights inside a face are lost) |
//! | [`ShadingFrequency::Phong`] | "par pixel/fragment, l'ombrage de Phong" | per fragment | interpolated normals, **renormalised** | normals (and positions) |
//!
//! The ray tracer always shades at the hit point, which is `Phong` frequency (the course: "Pour
//! les maillages de triangles: interpoler l'information par sommets — Phong shading!").

/// Where the illumination equation is evaluated (see the module table).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ShadingFrequency {
    /// Once per polygon with the face normal.
    Flat,
    /// Once per vertex; the resulting colours are interpolated.
    Gouraud,
    /// Once per fragment with the interpolated, renormalised normal.
    #[default]
    Phong,
}

/// The unit at which lighting is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EvaluatedPer {
    /// One evaluation per face.
    Face,
    /// One evaluation per vertex.
    Vertex,
    /// One evaluation per fragment (pixel sample).
    Fragment,
}

impl ShadingFrequency {
    /// All three, in the order of the course's picture.
    pub const ALL: [ShadingFrequency; 3] = [
        ShadingFrequency::Flat,
        ShadingFrequency::Gouraud,
        ShadingFrequency::Phong,
    ];

    /// Where the illumination equation runs.
    pub fn evaluated_per(self) -> EvaluatedPer {
        match self {
            ShadingFrequency::Flat => EvaluatedPer::Face,
            ShadingFrequency::Gouraud => EvaluatedPer::Vertex,
            ShadingFrequency::Phong => EvaluatedPer::Fragment,
        }
    }

    /// Whether the rasterizer must interpolate vertex normals as varyings (and renormalise them
    /// per fragment: interpolation shortens unit vectors).
    pub fn interpolates_normals(self) -> bool {
        matches!(self, ShadingFrequency::Phong)
    }

    /// Whether the rasterizer interpolates lit colours across the face.
    pub fn interpolates_colors(self) -> bool {
        matches!(self, ShadingFrequency::Gouraud)
    }

    /// Whether per-vertex normals are read at all (flat shading uses the face normal only).
    pub fn uses_vertex_normals(self) -> bool {
        !matches!(self, ShadingFrequency::Flat)
    }

    /// The number of evaluations of the illumination equation for a triangle that covers
    /// `fragments` fragments: 1, 3 or `fragments` (a vertex shared by several triangles is
    /// counted once per triangle here; an indexed mesh shares it).
    pub fn evaluations_per_triangle(self, fragments: usize) -> usize {
        match self {
            ShadingFrequency::Flat => 1,
            ShadingFrequency::Gouraud => 3,
            ShadingFrequency::Phong => fragments,
        }
    }

    /// The course's name for it.
    pub fn course_name(self) -> &'static str {
        match self {
            ShadingFrequency::Flat => "l'ombrage plat (par polygone)",
            ShadingFrequency::Gouraud => "l'ombrage de Gouraud (par sommet)",
            ShadingFrequency::Phong => "l'ombrage de Phong (par pixel/fragment)",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shading_frequency_reads_like_the_course() {
        use ShadingFrequency::*;
        assert_eq!(Flat.evaluated_per(), EvaluatedPer::Face);
        assert_eq!(Gouraud.evaluated_per(), EvaluatedPer::Vertex);
        assert_eq!(Phong.evaluated_per(), EvaluatedPer::Fragment);
        // Exactly one of the three interpolates colours, exactly one interpolates normals.
        assert_eq!(
            ALL_INTERP
                .iter()
                .filter(|f| f.interpolates_colors())
                .count(),
            1
        );
        assert_eq!(
            ALL_INTERP
                .iter()
                .filter(|f| f.interpolates_normals())
                .count(),
            1
        );
        assert!(!Flat.uses_vertex_normals() && Gouraud.uses_vertex_normals());
        assert_eq!(Gouraud.evaluations_per_triangle(500), 3);
        assert_eq!(Phong.evaluations_per_triangle(500), 500);
        assert!(Gouraud.course_name().contains("Gouraud"));
    }

    const ALL_INTERP: [ShadingFrequency; 3] = ShadingFrequency::ALL;
}
