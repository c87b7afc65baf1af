//! Indexed triangle meshes with per-vertex normals and UVs, and their BVH.
//!
//! At a hit the barycentric coordinates of the watertight test interpolate the vertex
//! attributes (the course: "il faut calculer les coordonnées barycentriques pour chaque point
//! d'intersection"; the same weights the rasterizer interpolates with): the shading normal
//! `normalize(b0·n0 + b1·n1 + b2·n2)`, flipped if needed onto the side of the geometric
//! normal, and the UV `b0·uv0 + b1·uv1 + b2·uv2`.
//!
//! Bad input is reported, not crashed on: indices out of range and non-finite positions are
//! errors; **degenerate triangles** (zero area, repeated vertices) are dropped from the BVH
//! and counted in [`MeshGeometry::skipped_degenerate`] (they have no normal and no ray can
//! hit them: the watertight test's `det` is 0 there).

use glam::{Vec2, Vec3};
use infographe_math::geometry::cross;

use crate::bvh::{BuildQuality, Bvh, SlabRay, closer};
use crate::bvh8::{Closest, ClosestOut, Isa, NodeFormat, TriangleBvh8};
use crate::error::RaytraceError;
use crate::ray::{Ray, SurfaceHit};
use crate::triangle::{TriangleHit, TriangleRay, intersect_triangle_arrays, triangle_hit_point};

/// Rays per call of the 8-wide traversal in [`MeshGeometry::occluded_many`] (a small buffer
/// on the stack; the per-slice setup is already negligible at this size).
const CHUNK: usize = 64;

/// Rays per call of the closest-hit slice traversal, which writes its results in place: the
/// chunk's output (24 bytes a ray) stays in the first-level cache between its filling and its
/// overwriting, and the interleaved walks of large trees drain once per chunk.
const CHUNK_DIRECT: usize = 1024;

/// An indexed triangle mesh; triangles wound counter-clockwise seen from the front, so
/// that `(p1 − p0) × (p2 − p0)` is the outward normal.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Optional per-vertex normals (same length as `positions`).
    pub normals: Option<Vec<Vec3>>,
    /// Optional per-vertex texture coordinates (same length as `positions`).
    pub uvs: Option<Vec<Vec2>>,
    /// Triangles as vertex indices.
    pub indices: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// A mesh of positions and triangles only.
    pub fn new(positions: Vec<Vec3>, indices: Vec<[u32; 3]>) -> Self {
        Self {
            positions,
            normals: None,
            uvs: None,
            indices,
        }
    }

    /// Checks indices, attribute lengths and finiteness.
    ///
    /// # Errors
    /// [`RaytraceError::InvalidMesh`] naming the first problem found.
    pub fn validate(&self) -> Result<(), RaytraceError> {
        let n = self.positions.len();
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(RaytraceError::InvalidMesh(format!(
                "position {i} is not finite"
            )));
        }
        if let Some(ns) = &self.normals
            && ns.len() != n
        {
            return Err(RaytraceError::InvalidMesh(format!(
                "{} normals for {n} positions",
                ns.len()
            )));
        }
        if let Some(uvs) = &self.uvs
            && uvs.len() != n
        {
            return Err(RaytraceError::InvalidMesh(format!(
                "{} uvs for {n} positions",
                uvs.len()
            )));
        }
        for (t, tri) in self.indices.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(RaytraceError::InvalidMesh(format!(
                    "triangle {t} uses vertex {i} of {n}"
                )));
            }
        }
        Ok(())
    }

    /// One step of 1:4 midpoint subdivision (positions only; normals and UVs are dropped).
    /// Edge midpoints are shared between the two triangles of an edge, so a closed mesh stays
    /// closed (and watertight for the ray test). Used to build the million-triangle benchmark
    /// mesh from the bunny.
    pub fn subdivide_midpoint(&self) -> TriangleMesh {
        let mut positions = self.positions.clone();
        let mut midpoints = std::collections::HashMap::new();
        let mut mid = |a: u32, b: u32, positions: &mut Vec<Vec3>| -> u32 {
            let key = (a.min(b), a.max(b));
            *midpoints.entry(key).or_insert_with(|| {
                positions.push(0.5 * (positions[a as usize] + positions[b as usize]));
                (positions.len() - 1) as u32
            })
        };
        let mut indices = Vec::with_capacity(self.indices.len() * 4);
        for &[a, b, c] in &self.indices {
            let (ab, bc, ca) = (
                mid(a, b, &mut positions),
                mid(b, c, &mut positions),
                mid(c, a, &mut positions),
            );
            indices.extend_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        TriangleMesh::new(positions, indices)
    }

    /// The three vertex positions of triangle `t`.
    pub fn triangle(&self, t: usize) -> [Vec3; 3] {
        self.indices[t].map(|i| self.positions[i as usize])
    }
}

impl From<&infographe_texture::mesh::TriangleMesh> for TriangleMesh {
    /// The project's shared mesh type (validated by its constructors) as a ray-tracing mesh:
    /// positions, indices, and normals and UVs when present.
    fn from(m: &infographe_texture::mesh::TriangleMesh) -> Self {
        let opt = |v: &[Vec3]| (!v.is_empty()).then(|| v.to_vec());
        Self {
            positions: m.positions().to_vec(),
            normals: opt(m.normals()),
            uvs: (!m.uvs().is_empty()).then(|| m.uvs().to_vec()),
            indices: m.indices().to_vec(),
        }
    }
}

/// A mesh ready for ray queries: its triangles gathered in BVH leaf order (no indirection in
/// the hot loop) and its BVH.
#[derive(Debug, Clone)]
pub struct MeshGeometry {
    /// The mesh as given.
    pub mesh: TriangleMesh,
    /// The BVH over the non-degenerate triangles.
    pub bvh: Bvh,
    /// The same tree collapsed 8-wide with triangle batches (the fast path for rays with
    /// finite `1/d`); boxed to keep `MeshGeometry` small inside enums.
    bvh8: Box<TriangleBvh8>,
    /// The instruction set [`TriangleBvh8`] runs with (detected at construction).
    isa: Isa,
    /// Triangle vertices in BVH slot order: `packed[slot] = (p0, p1, p2)`.
    packed: Vec<[[f32; 3]; 3]>,
    /// Original triangle index of each slot.
    slot_triangle: Vec<u32>,
    /// How many zero-area triangles were left out.
    pub skipped_degenerate: usize,
}

/// A mesh hit before the full [`SurfaceHit`] is built: enough for visibility and for the
/// benchmarks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshHit {
    /// Ray parameter and barycentrics.
    pub hit: TriangleHit,
    /// Original triangle index.
    pub triangle: u32,
}

impl From<Closest> for MeshHit {
    /// The 8-wide traversal's closest hit as a mesh hit (its primitive is the triangle index).
    #[inline]
    fn from(c: Closest) -> Self {
        MeshHit {
            hit: TriangleHit {
                t: c.t,
                b0: c.b[0],
                b1: c.b[1],
                b2: c.b[2],
            },
            triangle: c.prim,
        }
    }
}

/// The slice API's results written in place: the traversal's closest hit as a mesh hit, a
/// miss (`prim == u32::MAX`) as `None`, and an untraced ray as the impossible hit
/// `triangle == u32::MAX` (the tree's miss index, never a triangle's).
impl ClosestOut for Option<MeshHit> {
    #[inline(always)]
    fn traced(c: Closest) -> Self {
        (c.prim != u32::MAX).then(|| MeshHit::from(c))
    }
    const UNTRACED: Self = Some(MeshHit {
        hit: TriangleHit {
            t: 0.0,
            b0: 0.0,
            b1: 0.0,
            b2: 0.0,
        },
        triangle: u32::MAX,
    });
}

impl MeshGeometry {
    /// Validates the mesh and builds its BVH with the default quality.
    pub fn new(mesh: TriangleMesh) -> Result<Self, RaytraceError> {
        Self::with_quality(mesh, BuildQuality::default())
    }

    /// Validates the mesh and builds its BVH with the given quality.
    ///
    /// # Errors
    /// As [`TriangleMesh::validate`].
    pub fn with_quality(mesh: TriangleMesh, quality: BuildQuality) -> Result<Self, RaytraceError> {
        Self::with_format(mesh, quality, NodeFormat::Exact)
    }

    /// [`Self::with_quality`] with the 8-wide tree's child boxes stored as `format` says (the
    /// hits are the same bits in every format; see [`TriangleBvh8`]).
    ///
    /// # Errors
    /// As [`TriangleMesh::validate`].
    pub fn with_format(
        mesh: TriangleMesh,
        quality: BuildQuality,
        format: NodeFormat,
    ) -> Result<Self, RaytraceError> {
        mesh.validate()?;
        let mut kept = Vec::with_capacity(mesh.indices.len());
        let mut bounds = Vec::with_capacity(mesh.indices.len());
        let mut skipped = 0;
        for t in 0..mesh.indices.len() {
            let [a, b, c] = mesh.triangle(t);
            if cross(b - a, c - a) == Vec3::ZERO {
                skipped += 1;
                continue;
            }
            kept.push(t as u32);
            // Min/max of the vertices are exact: no widening needed.
            bounds.push((a.min(b).min(c), a.max(b).max(c)));
        }
        let bvh = Bvh::build(&bounds, quality);
        // Re-map leaf slots straight to triangles, then gather the vertices in slot order.
        let slot_triangle: Vec<u32> = bvh.primitives.iter().map(|&k| kept[k as usize]).collect();
        let packed: Vec<[[f32; 3]; 3]> = slot_triangle
            .iter()
            .map(|&t| mesh.triangle(t as usize).map(|p| p.to_array()))
            .collect();
        let mut bvh = bvh;
        bvh.primitives = (0..slot_triangle.len() as u32).collect();
        let tris: Vec<(u32, [[f32; 3]; 3])> = slot_triangle
            .iter()
            .copied()
            .zip(packed.iter().copied())
            .collect();
        let bvh8 = Box::new(TriangleBvh8::build_with_format(&bvh, &tris, format));
        Ok(Self {
            mesh,
            bvh,
            bvh8,
            isa: Isa::detect(),
            packed,
            slot_triangle,
            skipped_degenerate: skipped,
        })
    }

    /// Depths of the binary and 8-wide trees (statistics).
    pub fn depths(&self) -> (usize, usize) {
        (self.bvh.depth, self.bvh8.depth())
    }

    /// Node and leaf-batch counts of the 8-wide tree (statistics).
    pub fn wide_sizes(&self) -> (usize, usize) {
        self.bvh8.sizes()
    }

    /// The SAH cost of the 8-wide tree ([`TriangleBvh8::sah_cost`], statistics).
    pub fn wide_sah_cost(&self) -> f64 {
        self.bvh8.sah_cost()
    }

    /// The number of triangles in the BVH.
    pub fn triangle_count(&self) -> usize {
        self.packed.len()
    }

    /// Closest hit on `(0, t_max]` through the BVH (ties: smaller triangle index).
    #[inline]
    pub fn intersect_fast(&self, ray: &Ray, t_max: f32) -> Option<MeshHit> {
        self.intersect_fast_isa(ray, t_max, self.isa)
    }

    /// [`Self::intersect_fast`] with the 8-wide traversal compiled for `isa` ([`Isa::detect`]
    /// gives the best this CPU runs): both versions give the same bits, which tests check.
    #[inline]
    pub fn intersect_fast_isa(&self, ray: &Ray, t_max: f32, isa: Isa) -> Option<MeshHit> {
        if !ray.is_valid() {
            return None;
        }
        if self.bvh8.fits_stack()
            && let Some(hit) = self.bvh8.closest(isa, ray, t_max)
        {
            return hit.map(MeshHit::from);
        }
        let tr = TriangleRay::new(ray);
        let mut best: Option<MeshHit> = None;
        let (mut best_t, mut best_tri) = (f32::INFINITY, u32::MAX);
        let leaf = |slot: u32, t_max: &mut f32| {
            if let Some(h) = intersect_triangle_arrays(&tr, &self.packed[slot as usize], *t_max) {
                let tri = self.slot_triangle[slot as usize];
                if closer(h.t, tri, best_t, best_tri) {
                    (best_t, best_tri) = (h.t, tri);
                    *t_max = h.t;
                    best = Some(MeshHit {
                        hit: h,
                        triangle: tri,
                    });
                }
            }
        };
        self.bvh
            .traverse_closest(&SlabRay::new(ray.origin, ray.direction), t_max, leaf);
        best
    }

    /// [`Self::intersect_fast`] of every ray of `rays` (same results, in order), with one
    /// dispatch and one traversal setup per slice instead of per ray: the form to use for
    /// bundles of rays (Embree's `rtcIntersect1M`, embreex's `run`, are the same idea).
    pub fn intersect_many(&self, rays: &[Ray], t_max: f32, out: &mut Vec<Option<MeshHit>>) {
        out.clear();
        out.reserve(rays.len());
        if !self.bvh8.fits_stack() {
            out.extend(rays.iter().map(|r| self.intersect_fast(r, t_max)));
            return;
        }
        // The traversal writes the results in place, a chunk at a time (so that the slots it
        // overwrites were just filled and are in the cache); the rays it does not trace
        // (infinite 1/d) are marked and traced by the binary traversal afterwards, as
        // `intersect_fast` does.
        for chunk in rays.chunks(CHUNK_DIRECT) {
            let start = out.len();
            out.resize(start + chunk.len(), None);
            let dst = &mut out[start..];
            if self.bvh8.closest_many(self.isa, chunk, t_max, dst) > 0 {
                for (o, r) in dst.iter_mut().zip(chunk) {
                    if matches!(o, Some(h) if h.triangle == u32::MAX) {
                        *o = self.intersect_fast(r, t_max);
                    }
                }
            }
        }
    }

    /// [`Self::occluded`] of every ray of `rays`, as [`Self::intersect_many`].
    pub fn occluded_many(&self, rays: &[Ray], t_max: f32, out: &mut Vec<bool>) {
        out.clear();
        out.reserve(rays.len());
        if !self.bvh8.fits_stack() {
            out.extend(rays.iter().map(|r| self.occluded(r, t_max)));
            return;
        }
        let mut buf = [None; CHUNK];
        for (k, chunk) in rays.chunks(CHUNK).enumerate() {
            let buf = &mut buf[..chunk.len()];
            self.bvh8.occluded_many(self.isa, chunk, t_max, buf);
            for (i, r) in buf.iter().enumerate() {
                out.push(r.unwrap_or_else(|| self.occluded(&rays[k * CHUNK + i], t_max)));
            }
        }
    }

    /// Closest hit by testing every triangle (the reference for the BVH; same tie rule).
    pub fn intersect_brute_force(&self, ray: &Ray, t_max: f32) -> Option<MeshHit> {
        if !ray.is_valid() {
            return None;
        }
        let tr = TriangleRay::new(ray);
        let mut best: Option<MeshHit> = None;
        let mut t_best = t_max;
        for (slot, p) in self.packed.iter().enumerate() {
            if let Some(h) = intersect_triangle_arrays(&tr, p, t_best) {
                let tri = self.slot_triangle[slot];
                let (bt, bi) = best.map_or((f32::INFINITY, u32::MAX), |b| (b.hit.t, b.triangle));
                if closer(h.t, tri, bt, bi) {
                    t_best = h.t;
                    best = Some(MeshHit {
                        hit: h,
                        triangle: tri,
                    });
                }
            }
        }
        best
    }

    /// `true` when something blocks the ray on `(0, t_max]` (any hit, early exit).
    #[inline]
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.occluded_isa(ray, t_max, self.isa)
    }

    /// [`Self::occluded`] with the traversal compiled for `isa`, as [`Self::intersect_fast_isa`].
    #[inline]
    pub fn occluded_isa(&self, ray: &Ray, t_max: f32, isa: Isa) -> bool {
        if !ray.is_valid() {
            return false;
        }
        if self.bvh8.fits_stack()
            && let Some(hit) = self.bvh8.occluded(isa, ray, t_max)
        {
            return hit;
        }
        let tr = TriangleRay::new(ray);
        let leaf = |slot: u32| {
            intersect_triangle_arrays(&tr, &self.packed[slot as usize], t_max).is_some()
        };
        self.bvh
            .traverse_any(&SlabRay::new(ray.origin, ray.direction), t_max, leaf)
    }

    /// The full surface record of a mesh hit: point with error bound, geometric and shading
    /// normals, interpolated UV.
    pub fn surface_hit(&self, h: &MeshHit) -> SurfaceHit {
        let m = &self.mesh;
        let idx = m.indices[h.triangle as usize];
        let [p0, p1, p2] = idx.map(|i| m.positions[i as usize]);
        let point = triangle_hit_point(&h.hit, p0, p1, p2);
        let n = cross(p1 - p0, p2 - p0).normalize();
        let b = Vec3::new(h.hit.b0, h.hit.b1, h.hit.b2);
        let shading_normal = match &m.normals {
            Some(ns) => {
                let [n0, n1, n2] = idx.map(|i| ns[i as usize]);
                let s = b.x * n0 + b.y * n1 + b.z * n2;
                match s.try_normalize() {
                    // Keep the shading normal on the geometric normal's side.
                    Some(s) if s.dot(n) < 0.0 => -s,
                    Some(s) => s,
                    None => n,
                }
            }
            None => n,
        };
        let uv = match &m.uvs {
            Some(uvs) => {
                let [u0, u1, u2] = idx.map(|i| uvs[i as usize]);
                b.x * u0 + b.y * u1 + b.z * u2
            }
            None => Vec2::new(b.y, b.z),
        };
        SurfaceHit {
            t: h.hit.t,
            point,
            normal: n,
            shading_normal,
            uv,
            barycentric: b,
            primitive: h.triangle,
            instance: 0,
        }
    }

    /// Closest hit as a full surface record.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        self.intersect_fast(ray, t_max)
            .map(|h| self.surface_hit(&h))
    }

    /// Conservative bounds of the whole mesh (`None` when empty).
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.bvh
            .nodes
            .first()
            .map(|n| (Vec3::from(n.min), Vec3::from(n.max)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{SplitMix, uv_sphere};

    /// Both compiled versions of the 8-wide traversal: the portable one and the best this
    /// CPU runs (the AVX2 one here; on a CPU without AVX2 both entries test the same code).
    fn isas() -> [Isa; 2] {
        [Isa::Portable, Isa::detect()]
    }

    #[test]
    fn uv_sphere_is_wound_outward() {
        let (p, t) = uv_sphere(Vec3::ZERO, 1.0, 8, 12);
        for tri in &t {
            let [a, b, c] = tri.map(|i| p[i as usize]);
            let n = cross(b - a, c - a);
            assert!(n.dot(a + b + c) > 0.0);
        }
    }

    #[test]
    fn mesh_rejects_bad_indices_and_nan() {
        let m = TriangleMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 3]]);
        assert!(matches!(
            MeshGeometry::new(m),
            Err(RaytraceError::InvalidMesh(_))
        ));
        let m = TriangleMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::NAN], vec![[0, 1, 2]]);
        assert!(MeshGeometry::new(m).is_err());
        let mut m = TriangleMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]);
        m.normals = Some(vec![Vec3::Z]);
        assert!(MeshGeometry::new(m).is_err());
    }

    #[test]
    fn mesh_degenerate_triangles_skipped_and_counted() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(2.0, 0.0, 0.0)];
        let m = TriangleMesh::new(p, vec![[0, 1, 2], [0, 1, 3], [2, 2, 1]]);
        let g = MeshGeometry::new(m).unwrap();
        assert_eq!((g.triangle_count(), g.skipped_degenerate), (1, 2));
        // Rays at the degenerate ones give no hit and no NaN.
        let r = Ray::new(Vec3::new(1.5, 0.0, 1.0), Vec3::NEG_Z);
        assert!(g.intersect(&r, f32::INFINITY).is_none());
    }

    #[test]
    fn mesh_interpolates_normals_and_uvs_barycentrically() {
        let mut m = TriangleMesh::new(
            vec![
                Vec3::ZERO,
                Vec3::new(2.0, 0.0, 0.0),
                Vec3::new(0.0, 2.0, 0.0),
            ],
            vec![[0, 1, 2]],
        );
        m.normals = Some(vec![Vec3::Z, Vec3::new(1.0, 0.0, 1.0).normalize(), Vec3::Z]);
        m.uvs = Some(vec![Vec2::ZERO, Vec2::X, Vec2::Y]);
        let g = MeshGeometry::new(m).unwrap();
        let h = g
            .intersect(&Ray::new(Vec3::new(0.5, 1.0, 3.0), Vec3::NEG_Z), 10.0)
            .unwrap();
        // b = (0.25, 0.25, 0.5), all exact in binary.
        assert_eq!(h.barycentric, Vec3::new(0.25, 0.25, 0.5));
        assert_eq!(h.uv, Vec2::new(0.25, 0.5));
        let expect = (0.75 * Vec3::Z + 0.25 * Vec3::new(1.0, 0.0, 1.0).normalize()).normalize();
        assert!((h.shading_normal - expect).length() < 1e-6);
        assert_eq!(h.normal, Vec3::Z);
    }

    /// Closed-mesh watertightness: rays from interior points toward random directions, toward
    /// vertices and toward points on shared edges, mesh translated to `offset`.
    fn watertight_misses(offset: Vec3, n_rays: usize, seed: u64) -> (usize, usize) {
        let (mut p, t) = uv_sphere(Vec3::ZERO, 1.0, 24, 32);
        for q in &mut p {
            *q += offset;
        }
        let g = MeshGeometry::new(TriangleMesh::new(p.clone(), t.clone())).unwrap();
        let mut rng = SplitMix::new(seed);
        let (mut bvh_miss, mut brute_miss) = (0, 0);
        for i in 0..n_rays {
            // Interior origin: within half the radius of the centre (the centre itself is
            // representable near offset only to ulp(offset), which is still inside).
            let o = offset + 0.5 * rng.f32() * rng.unit_vector();
            let d = match i % 3 {
                0 => rng.unit_vector(),
                1 => p[(rng.next_u64() % p.len() as u64) as usize] - o,
                _ => {
                    let tri = t[(rng.next_u64() % t.len() as u64) as usize];
                    let (a, b) = (p[tri[0] as usize], p[tri[1] as usize]);
                    let s = rng.f32();
                    a + s * (b - a) - o
                }
            };
            let ray = Ray::new(o, d);
            let brute = g.intersect_brute_force(&ray, f32::INFINITY);
            // Both compiled traversals, and both must agree with brute force hit for hit.
            for isa in isas() {
                let fast = g.intersect_fast_isa(&ray, f32::INFINITY, isa);
                assert_eq!(fast, brute, "{isa:?}, offset {offset}");
                assert_eq!(g.occluded_isa(&ray, f32::INFINITY, isa), brute.is_some());
                bvh_miss += usize::from(fast.is_none());
            }
            brute_miss += usize::from(brute.is_none());
        }
        (bvh_miss, brute_miss)
    }

    #[test]
    fn mesh_watertight_no_misses_from_inside() {
        for offset in [
            Vec3::ZERO,
            Vec3::new(1e3, -1e3, 1e3),
            Vec3::new(1e5, 1e5, -1e5),
        ] {
            assert_eq!(
                watertight_misses(offset, 20_000, 42),
                (0, 0),
                "offset {offset}"
            );
        }
    }

    #[test]
    fn mesh_bvh_equals_brute_force_on_random_soup() {
        // 2000 random triangles in a cube, many overlapping; 5000 rays: identical t bits and
        // triangle (ties broken by the smaller index in both). Also moved to 3·10⁴, where the
        // AVX2 slab test's fused `b·inv − o·inv` cancels most (its slack, `bvh8`'s
        // `FMA_SLACK_REL`, is what keeps it conservative there).
        for offset in [Vec3::ZERO, Vec3::new(3e4, -3e4, 3e4)] {
            random_soup_equals_brute_force(offset);
        }
    }

    fn random_soup_equals_brute_force(offset: Vec3) {
        let mut rng = SplitMix::new(9);
        let mut p = Vec::new();
        let mut t = Vec::new();
        for k in 0..2000u32 {
            let c = offset + rng.vector(10.0);
            for _ in 0..3 {
                p.push(c + rng.vector(1.0));
            }
            t.push([3 * k, 3 * k + 1, 3 * k + 2]);
        }
        // Exact duplicates to force ties.
        for k in 0..50u32 {
            t.push(t[k as usize]);
        }
        let g = MeshGeometry::new(TriangleMesh::new(p, t)).unwrap();
        let mut hits = 0;
        for _ in 0..5000 {
            // Every fourth ray axis-parallel (infinite 1/d: the binary traversal's path).
            let mut d = rng.unit_vector() * rng.log_uniform(0.1, 10.0);
            if rng.f32() < 0.25 {
                d = Vec3::new(d.x, 0.0, 0.0);
            }
            let ray = Ray::new(offset + rng.vector(15.0), d);
            let t_max = if rng.f32() < 0.3 {
                rng.f32() * 20.0
            } else {
                f32::INFINITY
            };
            let b = g.intersect_brute_force(&ray, t_max);
            for isa in isas() {
                assert_eq!(
                    g.intersect_fast_isa(&ray, t_max, isa),
                    b,
                    "{isa:?} {offset}"
                );
                assert_eq!(g.occluded_isa(&ray, t_max, isa), b.is_some(), "{isa:?}");
            }
            hits += usize::from(b.is_some());
        }
        assert!(hits > 700, "{hits} {offset}");
    }

    #[test]
    fn mesh_bunny_bvh8_equals_brute_force() {
        // The embedded bunny: rays aimed at vertices (shared by ~6 triangles each, the tie
        // rule's hardest case) and random rays from around it.
        let g = MeshGeometry::new(crate::testing::bunny()).unwrap();
        assert_eq!((g.triangle_count(), g.skipped_degenerate), (3674, 0));
        let (lo, hi) = g.bounds().unwrap();
        let mut rng = SplitMix::new(4);
        let mut rays = Vec::new();
        for k in 0..4000 {
            let o = 0.5 * (lo + hi) + (hi - lo) * rng.vector(1.0);
            let d = if k % 2 == 0 {
                g.mesh.positions[(rng.next_u64() % g.mesh.positions.len() as u64) as usize] - o
            } else {
                rng.unit_vector()
            };
            let ray = Ray::new(o, d);
            let b = g.intersect_brute_force(&ray, f32::INFINITY);
            for isa in isas() {
                assert_eq!(g.intersect_fast_isa(&ray, f32::INFINITY, isa), b, "{isa:?}");
                assert_eq!(g.occluded_isa(&ray, f32::INFINITY, isa), b.is_some());
            }
            rays.push(ray);
        }
        // The slice API: the same answers, including the rays it hands back to the binary
        // traversal (axis-parallel: infinite 1/d) and invalid ones, across chunk boundaries.
        let c = 0.5 * (lo + hi);
        rays.insert(100, Ray::new(c - Vec3::X, Vec3::X));
        rays.insert(200, Ray::new(c, Vec3::ZERO));
        rays.insert(300, Ray::new(c - Vec3::Y, Vec3::new(0.0, 1.0, 0.0)));
        let (mut many, mut occ) = (Vec::new(), Vec::new());
        g.intersect_many(&rays, f32::INFINITY, &mut many);
        g.occluded_many(&rays, f32::INFINITY, &mut occ);
        assert_eq!(many.len(), rays.len());
        for ((r, m), o) in rays.iter().zip(&many).zip(&occ) {
            let b = g.intersect_brute_force(r, f32::INFINITY);
            assert_eq!(*m, b);
            assert_eq!(*o, b.is_some());
        }
        assert!(many[100].is_some() && many[200].is_none() && many[300].is_some());
    }

    #[test]
    fn mesh_subdivided_sphere_stays_watertight() {
        let (p, t) = uv_sphere(Vec3::new(1e3, 0.0, 0.0), 1.0, 6, 8);
        let g = MeshGeometry::new(
            TriangleMesh::new(p, t)
                .subdivide_midpoint()
                .subdivide_midpoint(),
        )
        .unwrap();
        assert_eq!(g.triangle_count(), 16 * (2 * 8 * 6 - 2 * 8));
        let mut rng = SplitMix::new(8);
        for _ in 0..5000 {
            let o = Vec3::new(1e3, 0.0, 0.0) + 0.3 * rng.vector(1.0);
            assert!(
                g.intersect_fast(&Ray::new(o, rng.unit_vector()), f32::INFINITY)
                    .is_some()
            );
        }
    }
    #[test]
    fn mesh_from_shared_texture_mesh_keeps_attributes() {
        let mut grid =
            infographe_texture::mesh::TriangleMesh::grid(3, 2, Vec2::new(2.0, 1.0)).unwrap();
        grid.compute_normals();
        let m = TriangleMesh::from(&grid);
        assert_eq!(m.indices.len(), grid.triangle_count());
        assert_eq!(m.normals.as_ref().map(Vec::len), Some(grid.vertex_count()));
        let g = MeshGeometry::new(m).unwrap();
        assert_eq!(g.skipped_degenerate, 0);
    }
}
