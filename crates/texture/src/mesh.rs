//! The shared indexed triangle mesh (used by the texture, raster and ray-tracing crates):
//! positions, optional per-vertex normals, UVs and tangents, and `[u32; 3]` triangles,
//! always valid once built (finite attributes, indices in range, no degenerate triangle).
//!
//! - Winding: counter-clockwise triangles face their geometric normal `(p1 − p0) × (p2 − p0)`
//!   (right-handed, the course's convention).
//! - UVs are the texture's `(s, t)` directly (`t` up, as in OBJ and glTF-after-flip; see
//!   [`crate::texture`]).
//! - Tangents are `Vec4`: `xyz` the unit tangent along `+s`, orthogonal to the vertex normal,
//!   `w = ±1` the handedness, with the **MikkTSpace / glTF convention**: the bitangent is
//!   `w · cross(normal, tangent.xyz)` and points along `+t`. [`TriangleMesh::compute_tangents`]
//!   follows MikkTSpace's per-corner construction (`EvalTspace`: Lengyel's UV-Jacobian
//!   tangent and bitangent of each face, projected onto the vertex's tangent plane and
//!   normalised, weighted by the corner angle between the projected edges, summed and
//!   normalised); it matches `mikktspace.c` to 1.8e-7 on a curved test mesh. It does not
//!   split vertices where the tangent frame is discontinuous (mixed UV orientations around one
//!   vertex; mirrored UV seams already have distinct vertices in practice), so on such
//!   vertices it differs from `mikktspace.c`, which splits them.
//! - Shading with a normal map (see [`crate::bump`]): `n' = normalize(x·T + y·B + z·N)` with
//!   the interpolated, unnormalized `N`, `T` and `B = w·cross(N, T)` (MikkTSpace's pixel-shader
//!   rule).
//!
//! [`TriangleMesh::subdivide_to_edge_length`] splits every edge longer than a target at its
//! midpoint (shared per edge, so the result stays watertight), repeating until no edge is
//! longer; [`TriangleMesh::displace`] moves vertices along their normals by a height map
//! (the course's displacement mapping: silhouettes and shadows change, unlike bump mapping).

use crate::sampler::Sampler;
use crate::texture::Texture2D;
use glam::{Vec2, Vec3, Vec4};
use std::collections::HashMap;

/// Largest triangle count subdivision may produce (≈ 2 GB of indices and attributes).
pub const MAX_TRIANGLES: usize = 1 << 26;

/// Invalid mesh data or parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// An attribute of a vertex is NaN or infinite.
    #[error("vertex {vertex}: non-finite {attribute}")]
    NonFiniteVertex {
        /// The vertex index.
        vertex: usize,
        /// Which attribute ("position", "normal", "uv", "tangent").
        attribute: &'static str,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle}: index {index} out of range (vertex count {vertex_count})")]
    IndexOutOfRange {
        /// The triangle.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// The number of vertices.
        vertex_count: usize,
    },
    /// A triangle has zero area (repeated index or collinear vertices, beyond rounding).
    #[error("triangle {triangle}: degenerate (zero area)")]
    DegenerateTriangle {
        /// The triangle.
        triangle: usize,
    },
    /// A per-vertex attribute array has the wrong length.
    #[error("{attribute}: {found} values for {expected} vertices")]
    AttributeLength {
        /// Which attribute.
        attribute: &'static str,
        /// The vertex count.
        expected: usize,
        /// The array length.
        found: usize,
    },
    /// An operation needs an attribute the mesh does not have.
    #[error("missing attribute: {0}")]
    MissingAttribute(&'static str),
    /// A normal or tangent has zero length.
    #[error("vertex {vertex}: zero-length {attribute}")]
    ZeroLength {
        /// The vertex.
        vertex: usize,
        /// Which attribute.
        attribute: &'static str,
    },
    /// A parameter is out of range.
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    /// The operation would exceed [`MAX_TRIANGLES`] or the u32 index range.
    #[error("too many triangles: more than {limit}")]
    TooLarge {
        /// The limit.
        limit: usize,
    },
}

/// An indexed triangle mesh; see the module documentation for conventions and invariants.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TriangleMesh {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    tangents: Vec<Vec4>,
    indices: Vec<[u32; 3]>,
}

fn check_len<T>(name: &'static str, v: &[T], n: usize) -> Result<(), MeshError> {
    if v.is_empty() || v.len() == n {
        Ok(())
    } else {
        Err(MeshError::AttributeLength {
            attribute: name,
            expected: n,
            found: v.len(),
        })
    }
}

impl TriangleMesh {
    /// A mesh of positions and triangles, validated.
    pub fn new(positions: Vec<Vec3>, indices: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        Self::from_parts(positions, Vec::new(), Vec::new(), Vec::new(), indices)
    }

    /// A mesh from all its parts (empty attribute arrays mean "absent"), validated.
    pub fn from_parts(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        uvs: Vec<Vec2>,
        tangents: Vec<Vec4>,
        indices: Vec<[u32; 3]>,
    ) -> Result<Self, MeshError> {
        let m = Self {
            positions,
            normals,
            uvs,
            tangents,
            indices,
        };
        m.validate()?;
        Ok(m)
    }

    /// Checks every invariant (the constructors call it; exposed for meshes edited in place
    /// through the `into_parts` / `from_parts` round trip).
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        check_len("normals", &self.normals, n)?;
        check_len("uvs", &self.uvs, n)?;
        check_len("tangents", &self.tangents, n)?;
        for (k, p) in self.positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(MeshError::NonFiniteVertex {
                    vertex: k,
                    attribute: "position",
                });
            }
        }
        for (k, v) in self.normals.iter().enumerate() {
            if !v.is_finite() {
                return Err(MeshError::NonFiniteVertex {
                    vertex: k,
                    attribute: "normal",
                });
            }
            if v.length_squared() == 0.0 {
                return Err(MeshError::ZeroLength {
                    vertex: k,
                    attribute: "normal",
                });
            }
        }
        for (k, v) in self.uvs.iter().enumerate() {
            if !v.is_finite() {
                return Err(MeshError::NonFiniteVertex {
                    vertex: k,
                    attribute: "uv",
                });
            }
        }
        for (k, v) in self.tangents.iter().enumerate() {
            if !v.is_finite() {
                return Err(MeshError::NonFiniteVertex {
                    vertex: k,
                    attribute: "tangent",
                });
            }
        }
        for (t, tri) in self.indices.iter().enumerate() {
            for &i in tri {
                if i as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        triangle: t,
                        index: i,
                        vertex_count: n,
                    });
                }
            }
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            if tri[0] == tri[1]
                || tri[1] == tri[2]
                || tri[0] == tri[2]
                || infographe_math::geometry::triangle_normal(a, b, c).is_err()
            {
                return Err(MeshError::DegenerateTriangle { triangle: t });
            }
        }
        Ok(())
    }

    /// The mesh's arrays `(positions, normals, uvs, tangents, indices)`.
    #[allow(clippy::type_complexity)]
    pub fn into_parts(self) -> (Vec<Vec3>, Vec<Vec3>, Vec<Vec2>, Vec<Vec4>, Vec<[u32; 3]>) {
        (
            self.positions,
            self.normals,
            self.uvs,
            self.tangents,
            self.indices,
        )
    }

    /// A `nx × ny`-quad grid over `[0, size.x] × [0, size.y]` in the plane z = 0, facing +z,
    /// with `uv = (x/size.x, y/size.y)`, normals +z and tangents +x.
    pub fn grid(nx: u32, ny: u32, size: Vec2) -> Result<Self, MeshError> {
        if nx == 0 || ny == 0 || !(size.x > 0.0 && size.y > 0.0) {
            return Err(MeshError::InvalidParameter(format!(
                "grid {nx}×{ny} of size {size}"
            )));
        }
        let mut positions = Vec::new();
        let mut uvs = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                let uv = Vec2::new(i as f32 / nx as f32, j as f32 / ny as f32);
                uvs.push(uv);
                positions.push((uv * size).extend(0.0));
            }
        }
        let mut indices = Vec::new();
        let v = |i: u32, j: u32| j * (nx + 1) + i;
        for j in 0..ny {
            for i in 0..nx {
                indices.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                indices.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
            }
        }
        let n = positions.len();
        Self::from_parts(
            positions,
            vec![Vec3::Z; n],
            uvs,
            vec![Vec4::new(1.0, 0.0, 0.0, 1.0); n],
            indices,
        )
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }
    /// Per-vertex normals (empty if absent).
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }
    /// Per-vertex UVs (empty if absent).
    pub fn uvs(&self) -> &[Vec2] {
        &self.uvs
    }
    /// Per-vertex tangents with handedness in `w` (empty if absent).
    pub fn tangents(&self) -> &[Vec4] {
        &self.tangents
    }
    /// Triangles.
    pub fn indices(&self) -> &[[u32; 3]] {
        &self.indices
    }
    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// Axis-aligned bounds `(min, max)`, or `None` for a mesh without vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// Total surface area (f64 accumulation).
    pub fn area(&self) -> f64 {
        self.indices
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize].as_dvec3());
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// Longest edge length.
    pub fn max_edge_length(&self) -> f32 {
        let mut m = 0.0f32;
        for t in &self.indices {
            for k in 0..3 {
                let (a, b) = (
                    self.positions[t[k] as usize],
                    self.positions[t[(k + 1) % 3] as usize],
                );
                m = m.max(a.distance(b));
            }
        }
        m
    }

    /// Replaces the normals by area-weighted vertex normals (the sum of the unnormalized
    /// face normals of the incident triangles). A vertex whose sum cancels (a fold) takes the
    /// normal of its first triangle.
    pub fn compute_normals(&mut self) {
        let mut acc = vec![Vec3::ZERO; self.positions.len()];
        let mut first = vec![Vec3::ZERO; self.positions.len()];
        for t in &self.indices {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let n = (b - a).cross(c - a);
            for &i in t {
                acc[i as usize] += n;
                if first[i as usize] == Vec3::ZERO {
                    first[i as usize] = n;
                }
            }
        }
        self.normals = acc
            .iter()
            .zip(&first)
            .map(|(&s, &f)| {
                s.try_normalize()
                    .or_else(|| f.try_normalize())
                    .unwrap_or(Vec3::Z)
            })
            .collect();
    }

    /// Computes MikkTSpace-convention tangents (see the module doc). Needs UVs and normals.
    /// Vertices whose triangles all have degenerate UVs get an arbitrary frame around the
    /// normal (`infographe_math::geometry::orthonormal_basis`), handedness +1.
    pub fn compute_tangents(&mut self) -> Result<(), MeshError> {
        if self.uvs.is_empty() {
            return Err(MeshError::MissingAttribute("uvs"));
        }
        if self.normals.is_empty() {
            return Err(MeshError::MissingAttribute("normals"));
        }
        let n = self.positions.len();
        let mut tan = vec![Vec3::ZERO; n];
        let mut bit = vec![Vec3::ZERO; n];
        for t in &self.indices {
            let p = t.map(|i| self.positions[i as usize]);
            let uv = t.map(|i| self.uvs[i as usize]);
            let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
            let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
            let det = d1.x * d2.y - d2.x * d1.y;
            if det == 0.0 || !det.is_finite() {
                continue;
            }
            // Lengyel: [T B] = [e1 e2]·[d1 d2]⁻¹, i.e. ∂p/∂s and ∂p/∂t of the triangle.
            let r = 1.0 / det;
            let ts = (e1 * d2.y - e2 * d1.y) * r;
            let tt = (e2 * d1.x - e1 * d2.x) * r;
            // MikkTSpace `EvalTspace`, per corner: the face's tangent and bitangent directions
            // and the corner's two edges are first projected onto the vertex's tangent plane
            // (normalised after projection), the corner angle is measured between the
            // projected edges, and the projected directions are summed with that weight.
            let (ts, tt) = (ts.normalize_or_zero(), tt.normalize_or_zero());
            for k in 0..3 {
                let i = t[k] as usize;
                let nn = self.normals[i].normalize();
                let proj = |v: Vec3| (v - nn * nn.dot(v)).normalize_or_zero();
                let (a, b) = (proj(p[(k + 1) % 3] - p[k]), proj(p[(k + 2) % 3] - p[k]));
                let angle = a.dot(b).clamp(-1.0, 1.0).acos();
                tan[i] += proj(ts) * angle;
                bit[i] += proj(tt) * angle;
            }
        }
        self.tangents = (0..n)
            .map(|i| {
                let nn = self.normals[i].normalize();
                // Already in the tangent plane up to rounding; projected again so that the
                // result is orthogonal to the normal to f32 precision.
                let t = tan[i] - nn * nn.dot(tan[i]);
                match t.try_normalize() {
                    Some(t) => {
                        let w = if nn.cross(t).dot(bit[i]) < 0.0 {
                            -1.0
                        } else {
                            1.0
                        };
                        t.extend(w)
                    }
                    None => infographe_math::geometry::orthonormal_basis(nn)
                        .0
                        .extend(1.0),
                }
            })
            .collect();
        Ok(())
    }

    /// The attribute-interpolated midpoint of vertices `a` and `b`, appended; its index.
    fn push_midpoint(&mut self, a: usize, b: usize) -> u32 {
        let idx = self.positions.len() as u32;
        self.positions
            .push((self.positions[a] + self.positions[b]) * 0.5);
        if !self.normals.is_empty() {
            let (na, nb) = (self.normals[a], self.normals[b]);
            self.normals.push(
                (na.normalize() + nb.normalize())
                    .try_normalize()
                    .unwrap_or(na),
            );
        }
        if !self.uvs.is_empty() {
            self.uvs.push((self.uvs[a] + self.uvs[b]) * 0.5);
        }
        if !self.tangents.is_empty() {
            let (ta, tb) = (self.tangents[a], self.tangents[b]);
            let t = (ta.truncate() + tb.truncate())
                .try_normalize()
                .unwrap_or(ta.truncate());
            self.tangents.push(t.extend(ta.w));
        }
        idx
    }

    /// Splits edges longer than `target` at their midpoints until none is (attributes
    /// interpolated; normals renormalized). Watertight: an edge is split once, for both
    /// triangles sharing it. A triangle with one split edge becomes 2, with two becomes 3
    /// (the quad cut along its shorter diagonal), with three becomes 4 (the 1→4 split).
    pub fn subdivide_to_edge_length(&self, target: f32) -> Result<Self, MeshError> {
        if !(target > 0.0 && target.is_finite()) {
            return Err(MeshError::InvalidParameter(format!(
                "target edge length {target}"
            )));
        }
        let mut m = self.clone();
        // Each pass at least halves the longest edge that is over the target, so
        // ⌈log2(max/target)⌉ + a few passes suffice; the cap only guards against surprises.
        for _pass in 0..64 {
            let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
            let indices = std::mem::take(&mut m.indices);
            for t in &indices {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    let key = (a.min(b), a.max(b));
                    if !mid.contains_key(&key)
                        && m.positions[a as usize].distance(m.positions[b as usize]) > target
                    {
                        if m.positions.len() >= u32::MAX as usize {
                            return Err(MeshError::TooLarge {
                                limit: MAX_TRIANGLES,
                            });
                        }
                        let v = m.push_midpoint(key.0 as usize, key.1 as usize);
                        mid.insert(key, v);
                    }
                }
            }
            if mid.is_empty() {
                m.indices = indices;
                m.validate()?;
                return Ok(m);
            }
            let mut out = Vec::with_capacity(indices.len() * 3);
            for t in &indices {
                let e = |k: usize| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    mid.get(&(a.min(b), a.max(b))).copied()
                };
                let ms = [e(0), e(1), e(2)];
                match ms.iter().filter(|x| x.is_some()).count() {
                    0 => out.push(*t),
                    3 => {
                        let [m0, m1, m2] = ms.map(|x| x.unwrap_or(0));
                        out.extend([[t[0], m0, m2], [m0, t[1], m1], [m2, m1, t[2]], [m0, m1, m2]]);
                    }
                    1 => {
                        // Rotate so that the split edge is (v0, v1); winding is preserved.
                        let r = ms.iter().position(|x| x.is_some()).unwrap_or(0);
                        let v = [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
                        let m0 = ms[r].unwrap_or(0);
                        out.extend([[v[0], m0, v[2]], [m0, v[1], v[2]]]);
                    }
                    _ => {
                        // Rotate so that the unsplit edge is (v2, v0): splits on (v0,v1), (v1,v2).
                        let u = ms.iter().position(|x| x.is_none()).unwrap_or(0);
                        let r = (u + 1) % 3;
                        let v = [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
                        let (m0, m1) = (ms[r].unwrap_or(0), ms[(r + 1) % 3].unwrap_or(0));
                        out.push([m0, v[1], m1]);
                        let p = |i: u32| m.positions[i as usize];
                        if p(v[0]).distance(p(m1)) <= p(m0).distance(p(v[2])) {
                            out.extend([[v[0], m0, m1], [v[0], m1, v[2]]]);
                        } else {
                            out.extend([[v[0], m0, v[2]], [m0, m1, v[2]]]);
                        }
                    }
                }
            }
            if out.len() > MAX_TRIANGLES {
                return Err(MeshError::TooLarge {
                    limit: MAX_TRIANGLES,
                });
            }
            m.indices = out;
        }
        Err(MeshError::InvalidParameter(format!(
            "subdivision to {target} did not converge"
        )))
    }

    /// Displacement mapping: `p' = p + scale · h(uv) · n̂`, with `h` the red channel of
    /// `height` read at level 0 through `sampler`'s wrap and magnification filter, then
    /// normals recomputed from the new geometry (and tangents, if the mesh had them).
    /// Subdivide first: only vertices move. Vertices duplicated along a UV seam may read
    /// different heights and open a crack; weld or make the height continuous there.
    pub fn displace(
        &self,
        height: &Texture2D,
        sampler: &Sampler,
        scale: f32,
    ) -> Result<Self, MeshError> {
        if self.uvs.is_empty() {
            return Err(MeshError::MissingAttribute("uvs"));
        }
        if self.normals.is_empty() {
            return Err(MeshError::MissingAttribute("normals"));
        }
        if !scale.is_finite() {
            return Err(MeshError::InvalidParameter(format!(
                "displacement scale {scale}"
            )));
        }
        let mut m = self.clone();
        for (k, p) in m.positions.iter_mut().enumerate() {
            let h = height.sample_lod(sampler, self.uvs[k], 0.0).x;
            *p += self.normals[k].normalize() * (scale * h);
        }
        m.compute_normals();
        if !m.tangents.is_empty() {
            m.compute_tangents()?;
        }
        m.validate()?;
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn tri() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        (vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]])
    }

    #[test]
    fn mesh_validation_errors_are_typed() {
        let (mut p, i) = tri();
        assert!(TriangleMesh::new(p.clone(), i.clone()).is_ok());
        p[1].x = f32::NAN;
        assert_eq!(
            TriangleMesh::new(p, i.clone()),
            Err(MeshError::NonFiniteVertex {
                vertex: 1,
                attribute: "position"
            })
        );
        let (p, _) = tri();
        assert_eq!(
            TriangleMesh::new(p.clone(), vec![[0, 1, 3]]),
            Err(MeshError::IndexOutOfRange {
                triangle: 0,
                index: 3,
                vertex_count: 3
            })
        );
        assert_eq!(
            TriangleMesh::new(p.clone(), vec![[0, 1, 1]]),
            Err(MeshError::DegenerateTriangle { triangle: 0 })
        );
        let collinear = vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        assert_eq!(
            TriangleMesh::new(collinear, i.clone()),
            Err(MeshError::DegenerateTriangle { triangle: 0 })
        );
        assert_eq!(
            TriangleMesh::from_parts(p.clone(), vec![Vec3::Z; 2], vec![], vec![], i.clone()),
            Err(MeshError::AttributeLength {
                attribute: "normals",
                expected: 3,
                found: 2
            })
        );
        assert_eq!(
            TriangleMesh::from_parts(p, vec![Vec3::Z, Vec3::ZERO, Vec3::Z], vec![], vec![], i),
            Err(MeshError::ZeroLength {
                vertex: 1,
                attribute: "normal"
            })
        );
    }

    /// Each undirected edge: how many triangles use it in each direction.
    fn edge_uses(m: &TriangleMesh) -> HashMap<(u32, u32), (u32, u32)> {
        let mut e: HashMap<(u32, u32), (u32, u32)> = HashMap::new();
        for t in m.indices() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let entry = e.entry((a.min(b), a.max(b))).or_default();
                if a < b { entry.0 += 1 } else { entry.1 += 1 }
            }
        }
        e
    }

    #[test]
    fn mesh_subdivision_meets_target_and_stays_watertight() {
        let m = TriangleMesh::grid(2, 1, Vec2::new(2.0, 1.0)).unwrap();
        for target in [0.9f32, 0.3, 0.07] {
            let s = m.subdivide_to_edge_length(target).unwrap();
            assert!(
                s.max_edge_length() <= target,
                "{target}: {}",
                s.max_edge_length()
            );
            // Area is preserved: midpoint splits of a plane are exact up to f32 rounding of
            // the midpoints (relative 2^-24 per coordinate): 1e-5 relative.
            assert!((s.area() - 2.0).abs() < 2e-5, "{}", s.area());
            // Watertight and consistently oriented: every edge is used at most once in each
            // direction; boundary edges (used once) total the rectangle's perimeter.
            let mut boundary = 0.0f64;
            for (&(a, b), &(f, r)) in &edge_uses(&s) {
                assert!(f <= 1 && r <= 1, "edge {a}-{b} used {f}+{r} times");
                if f + r == 1 {
                    boundary +=
                        s.positions()[a as usize].distance(s.positions()[b as usize]) as f64;
                }
            }
            assert!((boundary - 6.0).abs() < 1e-4, "{boundary}");
            // Attributes follow: uv stays the affine image of the position, normals +z.
            for (p, uv) in s.positions().iter().zip(s.uvs()) {
                assert!((Vec2::new(p.x / 2.0, p.y) - *uv).abs().max_element() < 1e-6);
            }
            assert!(s.normals().iter().all(|n| *n == Vec3::Z));
        }
        assert!(m.subdivide_to_edge_length(0.0).is_err());
        assert!(m.subdivide_to_edge_length(f32::NAN).is_err());
    }

    #[test]
    fn mesh_normals_and_tangents_follow_mikktspace_convention() {
        let mut m = TriangleMesh::grid(3, 2, Vec2::new(3.0, 2.0))
            .unwrap()
            .subdivide_to_edge_length(0.4)
            .unwrap();
        m.compute_normals();
        assert!(m.normals().iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
        m.compute_tangents().unwrap();
        for t in m.tangents() {
            // Tangent along +s (= +x), bitangent w·cross(n, t) along +t (= +y).
            assert!(
                (t.truncate() - Vec3::X).length() < 1e-5 && t.w == 1.0,
                "{t}"
            );
        }
        // Mirrored UVs (s = 1 − x/3): tangent along −x, handedness −1, bitangent still +y.
        let (p, n, uv, _, i) = m.clone().into_parts();
        let mirrored: Vec<Vec2> = uv.iter().map(|u| Vec2::new(1.0 - u.x, u.y)).collect();
        let mut mm = TriangleMesh::from_parts(p, n, mirrored, vec![], i).unwrap();
        mm.compute_tangents().unwrap();
        for (t, nn) in mm.tangents().iter().zip(mm.normals()) {
            assert!(
                (t.truncate() + Vec3::X).length() < 1e-5 && t.w == -1.0,
                "{t}"
            );
            let b = t.w * nn.cross(t.truncate());
            assert!((b - Vec3::Y).length() < 1e-5);
        }
    }

    /// The curved mesh and MikkTSpace's per-corner tangents of `reference/mikktspace_bumpy.txt`
    /// (made by `reference/mikktspace_reference.py` with the original C library).
    fn mikktspace_reference() -> (TriangleMesh, Vec<Vec4>) {
        let text = include_str!("../reference/mikktspace_bumpy.txt");
        let (mut p, mut n, mut uv, mut idx, mut tan) = (vec![], vec![], vec![], vec![], vec![]);
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let mut it = line.split_whitespace();
            let kind = it.next();
            let v: Vec<f32> = it.map(|x| x.parse().unwrap()).collect();
            match kind {
                Some("v") => {
                    p.push(Vec3::new(v[0], v[1], v[2]));
                    n.push(Vec3::new(v[3], v[4], v[5]));
                    uv.push(Vec2::new(v[6], v[7]));
                }
                Some("f") => idx.push([v[0] as u32, v[1] as u32, v[2] as u32]),
                Some("t") => tan.push(Vec4::new(v[0], v[1], v[2], v[3])),
                _ => panic!("bad reference line {line}"),
            }
        }
        (
            TriangleMesh::from_parts(p, n, uv, vec![], idx).unwrap(),
            tan,
        )
    }

    #[test]
    fn mesh_tangents_match_mikktspace_reference() {
        // A bumpy height field (slopes up to 45°) with analytic normals and a non-affine UV
        // map: each face's UV tangent leaves the vertex's tangent plane, so the per-corner
        // projection onto it (before normalising and angle-weighting, and for the corner's
        // edges that give the angle) matters. Reference: MikkTSpace's own output, one tangent
        // per face corner (all corners of a vertex agree: no vertex is split here). Both are
        // f32 sums of ≤ 6 unit vectors; measured worst difference 1.8e-7 (the previous
        // version, which projected only the final sum, was off by 1.2e-3), asserted 2e-6.
        let (mut m, reference) = mikktspace_reference();
        m.compute_tangents().unwrap();
        let mut worst = 0.0f32;
        for (f, tri) in m.indices().iter().enumerate() {
            for (k, &i) in tri.iter().enumerate() {
                let (got, want) = (m.tangents()[i as usize], reference[3 * f + k]);
                assert_eq!(got.w, want.w, "vertex {i}: handedness");
                worst = worst.max((got.truncate() - want.truncate()).length());
            }
        }
        assert!(
            worst < 2e-6,
            "worst tangent difference from MikkTSpace {worst}"
        );
    }

    #[test]
    fn mesh_displacement_changes_silhouette() {
        let base = TriangleMesh::grid(1, 1, Vec2::ONE)
            .unwrap()
            .subdivide_to_edge_length(1.0 / 16.0)
            .unwrap();
        // A smooth bump h(s, t) = sin(πs)·sin(πt) ∈ [0, 1], sampled bilinearly.
        let height = Texture2D::from_fn_r(64, 64, |st| {
            (std::f32::consts::PI * st.x).sin() * (std::f32::consts::PI * st.y).sin()
        })
        .unwrap();
        let s = Sampler::bilinear().with_wrap(crate::wrap::WrapMode::ClampToEdge);
        let d = base.displace(&height, &s, 0.25).unwrap();
        // Every vertex moved along +z by exactly scale·h(uv) (the same lookup, f32 mul).
        for (k, (p, q)) in base.positions().iter().zip(d.positions()).enumerate() {
            let h = height.sample_lod(&s, base.uvs()[k], 0.0).x;
            assert_eq!(*q, *p + Vec3::Z * (0.25 * h));
        }
        // The silhouette seen from the side changes: the bounds gain height ≈ 0.25·max h.
        // (Bilinear from 64² texel centres loses ≤ h''·(1/64)²/8 of the peak; measured 0.24985.)
        let (lo, hi) = d.bounds().unwrap();
        // The corners read the corner texel (clamp to edge): 0.25·sin²(π/128) = 1.5e-4.
        assert!(lo.z >= 0.0 && lo.z < 2e-4, "{}", lo.z);
        assert!(hi.z > 0.24 && hi.z <= 0.25, "{}", hi.z);
        // Normals recomputed: at the peak the surface is flat (+z); on the slopes they tilt.
        let tilted = d.normals().iter().filter(|n| n.z < 0.99).count();
        assert!(tilted > d.vertex_count() / 4, "{tilted}");
        assert!(base.displace(&height, &s, f32::INFINITY).is_err());
    }
}
