//! Cube maps: six square faces "seen from the origin in six directions" (the course), the
//! direction → (face, s, t) rule of OpenGL 4.6 §8.13 (Table 8.19), seamless filtering across
//! face edges (`TEXTURE_CUBE_MAP_SEAMLESS`), and conversion from an equirectangular map.
//!
//! | major axis | face | `sc` | `tc` | `ma` |
//! |---|---|---|---|---|
//! | +rx | +X (0) | −rz | −ry | rx |
//! | −rx | −X (1) | +rz | −ry | rx |
//! | +ry | +Y (2) | +rx | +rz | ry |
//! | −ry | −Y (3) | +rx | −rz | ry |
//! | +rz | +Z (4) | +rx | −ry | rz |
//! | −rz | −Z (5) | −rx | −ry | rz |
//!
//! `s = ½(sc/|ma| + 1)`, `t = ½(tc/|ma| + 1)`; texel row `j` of a face is at
//! `t = (j + ½)/size` (for cube faces GL's `t` runs *down* the side faces: row 0 is `ry = +1`).
//! Ties between equal magnitudes, which GL leaves to the implementation, go to x, then y.
//!
//! Seamless filtering: a bilinear footprint that leaves a face reads the neighbouring face's
//! texel by *unfolding* the cube across the shared edge (the texel centre one row beyond the
//! edge is the first row of the neighbour, at the same position along the edge); a footprint
//! texel beyond a corner, where only three texels meet, is the average of the other three
//! (GL 4.6 §8.13.1).
//!
//! Equirectangular convention: `s = ½ + atan2(x, −z)/(2π)` (the −z direction, OpenGL's
//! forward, at the centre column), `t = 1 − acos(y)/π` (t = 1, the file's top row, is +y).

use crate::error::TextureError;
use crate::io::{Channels, LoadOptions};
use crate::lod;
use crate::sampler::{Filter, MipFilter, Sampler};
use crate::texture::Texture2D;
use crate::wrap::{WrapMode, floor_index};
use glam::{Vec2, Vec3, Vec4};
use std::path::Path;

/// A face of the cube, in GL order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CubeFace {
    /// `GL_TEXTURE_CUBE_MAP_POSITIVE_X`.
    PosX = 0,
    /// `…_NEGATIVE_X`.
    NegX = 1,
    /// `…_POSITIVE_Y`.
    PosY = 2,
    /// `…_NEGATIVE_Y`.
    NegY = 3,
    /// `…_POSITIVE_Z`.
    PosZ = 4,
    /// `…_NEGATIVE_Z`.
    NegZ = 5,
}

impl CubeFace {
    /// All faces in GL order.
    pub const ALL: [CubeFace; 6] = [
        CubeFace::PosX,
        CubeFace::NegX,
        CubeFace::PosY,
        CubeFace::NegY,
        CubeFace::PosZ,
        CubeFace::NegZ,
    ];

    /// The face's outward axis.
    pub fn normal(self) -> Vec3 {
        face_to_direction(self, 0.0, 0.0)
    }
}

/// `(face, sc, tc, |ma|)` of a direction (Table 8.19), or `None` for zero or non-finite input.
#[inline]
pub fn direction_to_face_sc_tc(r: Vec3) -> Option<(CubeFace, f32, f32, f32)> {
    let a = r.abs();
    if !r.is_finite() || a.max_element() == 0.0 {
        return None;
    }
    Some(if a.x >= a.y && a.x >= a.z {
        if r.x >= 0.0 {
            (CubeFace::PosX, -r.z, -r.y, a.x)
        } else {
            (CubeFace::NegX, r.z, -r.y, a.x)
        }
    } else if a.y >= a.z {
        if r.y >= 0.0 {
            (CubeFace::PosY, r.x, r.z, a.y)
        } else {
            (CubeFace::NegY, r.x, -r.z, a.y)
        }
    } else if r.z >= 0.0 {
        (CubeFace::PosZ, r.x, -r.y, a.z)
    } else {
        (CubeFace::NegZ, -r.x, -r.y, a.z)
    })
}

/// `(face, (s, t))` of a direction.
#[inline]
pub fn direction_to_face(r: Vec3) -> Option<(CubeFace, Vec2)> {
    let (f, sc, tc, ma) = direction_to_face_sc_tc(r)?;
    Some((f, Vec2::new(0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0))))
}

/// The point of face `f` at face coordinates `(sc, tc)` ∈ [−1, 1]² (so `|ma| = 1`), the
/// inverse of the table.
#[inline]
pub fn face_to_direction(f: CubeFace, sc: f32, tc: f32) -> Vec3 {
    match f {
        CubeFace::PosX => Vec3::new(1.0, -tc, -sc),
        CubeFace::NegX => Vec3::new(-1.0, -tc, sc),
        CubeFace::PosY => Vec3::new(sc, 1.0, tc),
        CubeFace::NegY => Vec3::new(sc, -1.0, -tc),
        CubeFace::PosZ => Vec3::new(sc, -tc, 1.0),
        CubeFace::NegZ => Vec3::new(-sc, -tc, -1.0),
    }
}

/// Six square faces of equal size, each with its own lazy mip pyramid.
#[derive(Clone, Debug)]
pub struct CubeMap {
    size: usize,
    faces: [Texture2D; 6],
}

impl CubeMap {
    /// A cube map from six faces in GL order (+X, −X, +Y, −Y, +Z, −Z), all `n × n`.
    ///
    /// **Row order.** A face's texel row `j` is at `t = (j + ½)/n`, and on a cube face GL's
    /// `t` runs *down*: on the four side faces row 0 is `ry = +1`, the top as seen from the
    /// centre (the table in the module notes). That is the order of a face image's rows *in
    /// the file* (top row first). The [`crate::io`] loaders and [`Texture2D`] itself use the
    /// opposite convention for 2D textures (row 0 = the bottom of the picture, so they flip
    /// rows on load): a face loaded from a file with them is upside down here, and its rows
    /// must be reversed before it is passed to `new`. [`CubeMap::from_fn`] and
    /// [`CubeMap::from_equirect`] build their faces in the cube convention already.
    pub fn new(faces: [Texture2D; 6]) -> Result<Self, TextureError> {
        let size = faces[0].width();
        for (k, f) in faces.iter().enumerate() {
            if f.width() != size || f.height() != size {
                return Err(TextureError::CubeFaceSize {
                    face: k,
                    width: f.width(),
                    height: f.height(),
                    expected: size,
                });
            }
        }
        Ok(Self { size, faces })
    }

    /// A cube map whose texels are `f(direction of the texel centre)` (direction normalized).
    pub fn from_fn(size: usize, f: impl Fn(Vec3) -> Vec4) -> Result<Self, TextureError> {
        let face = |face: CubeFace| {
            Texture2D::from_fn(size, size, |st| {
                f(face_to_direction(face, 2.0 * st.x - 1.0, 2.0 * st.y - 1.0).normalize())
            })
        };
        Self::new([
            face(CubeFace::PosX)?,
            face(CubeFace::NegX)?,
            face(CubeFace::PosY)?,
            face(CubeFace::NegY)?,
            face(CubeFace::PosZ)?,
            face(CubeFace::NegZ)?,
        ])
    }

    /// Resamples an equirectangular (latitude–longitude) map into `size²` faces: each cube
    /// texel is the box average of `k × k` bilinear lookups at sub-texel directions, with
    /// `k = ⌈w/(4·size)⌉` (clamped to 1…8) so that the sub-samples are no farther apart than
    /// the equirect texels at the equator. (Derivative-driven mip lookups were tried first:
    /// the isotropic λ near the poles, where one cube texel spans a large range of `s`,
    /// blurred the rows in `t` too, errors of 0.15 on a smooth map.)
    pub fn from_equirect(equirect: &Texture2D, size: usize) -> Result<Self, TextureError> {
        let sampler = Sampler {
            wrap_s: WrapMode::Repeat,
            wrap_t: WrapMode::ClampToEdge,
            ..Sampler::bilinear()
        };
        let to_st = |d: Vec3| {
            let d = d.normalize();
            Vec2::new(
                0.5 + d.x.atan2(-d.z) / std::f32::consts::TAU,
                1.0 - d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI,
            )
        };
        let k = equirect.width().div_ceil(4 * size.max(1)).clamp(1, 8);
        let h = 2.0 / size as f32;
        let face = |face: CubeFace| {
            Texture2D::from_fn(size, size, |st| {
                let (sc, tc) = (2.0 * st.x - 1.0, 2.0 * st.y - 1.0);
                let mut acc = Vec4::ZERO;
                for b in 0..k {
                    for a in 0..k {
                        let oa = ((a as f32 + 0.5) / k as f32 - 0.5) * h;
                        let ob = ((b as f32 + 0.5) / k as f32 - 0.5) * h;
                        let p = to_st(face_to_direction(face, sc + oa, tc + ob));
                        acc += equirect.sample(&sampler, p, Vec2::ZERO, Vec2::ZERO);
                    }
                }
                acc / (k * k) as f32
            })
        };
        Self::new([
            face(CubeFace::PosX)?,
            face(CubeFace::NegX)?,
            face(CubeFace::PosY)?,
            face(CubeFace::NegY)?,
            face(CubeFace::PosZ)?,
            face(CubeFace::NegZ)?,
        ])
    }

    /// Loads an equirectangular OpenEXR (or PNG/JPEG, sRGB-decoded) file and converts it.
    pub fn from_equirect_file(path: impl AsRef<Path>, size: usize) -> Result<Self, TextureError> {
        let t = crate::io::load_with(
            path,
            LoadOptions {
                channels: Channels::Rgba,
                ..Default::default()
            },
        )?;
        Self::from_equirect(&t, size)
    }

    /// Face size in texels.
    pub fn size(&self) -> usize {
        self.size
    }

    /// A face.
    pub fn face(&self, f: CubeFace) -> &Texture2D {
        &self.faces[f as usize]
    }

    /// Texel `(i, j)` of face `f` at level `d`, following the seams when `(i, j)` is one texel
    /// outside the face; `None` beyond a corner.
    fn seamless_texel(&self, f: CubeFace, d: u32, i: i32, j: i32) -> Option<Vec4> {
        let (n, _) = self.faces[0].level_size(d);
        let ni = n as i32;
        let inside = |k: i32| (0..ni).contains(&k);
        match (inside(i), inside(j)) {
            (true, true) => self.faces[f as usize].fetch(d, i as usize, j as usize),
            (false, false) => None,
            _ => {
                let sc = 2.0 * (i as f32 + 0.5) / n as f32 - 1.0;
                let tc = 2.0 * (j as f32 + 0.5) / n as f32 - 1.0;
                let excess = (sc.abs() - 1.0).max(tc.abs() - 1.0);
                // Unfold across the edge: from the edge point, go `excess` into the neighbour.
                let p = face_to_direction(f, sc.clamp(-1.0, 1.0), tc.clamp(-1.0, 1.0))
                    - f.normal() * excess;
                let (g, st) = direction_to_face(p)?;
                let ii = floor_index(st.x * n as f32).clamp(0, ni - 1) as usize;
                let jj = floor_index(st.y * n as f32).clamp(0, ni - 1) as usize;
                self.faces[g as usize].fetch(d, ii, jj)
            }
        }
    }

    /// Seamless nearest or bilinear lookup on level `d`.
    fn filter_level(&self, f: CubeFace, st: Vec2, d: u32, filter: Filter) -> Vec4 {
        let (n, _) = self.faces[0].level_size(d);
        let (u, v) = (st.x * n as f32, st.y * n as f32);
        match filter {
            Filter::Nearest => {
                let c = |x: f32| floor_index(x).clamp(0, n as i32 - 1);
                self.seamless_texel(f, d, c(u), c(v)).unwrap_or(Vec4::ZERO)
            }
            Filter::Linear => {
                let (uu, vv) = (u - 0.5, v - 0.5);
                let (i0, j0) = (floor_index(uu), floor_index(vv));
                let (a, b) = (
                    (uu - i0 as f32).clamp(0.0, 1.0),
                    (vv - j0 as f32).clamp(0.0, 1.0),
                );
                let mut t = [
                    self.seamless_texel(f, d, i0, j0),
                    self.seamless_texel(f, d, i0 + 1, j0),
                    self.seamless_texel(f, d, i0, j0 + 1),
                    self.seamless_texel(f, d, i0 + 1, j0 + 1),
                ];
                // A corner: the missing texel is the average of the three that exist.
                if let Some(k) = t.iter().position(Option::is_none) {
                    let sum: Vec4 = t.iter().flatten().copied().sum();
                    t[k] = Some(sum / 3.0);
                }
                let [t00, t10, t01, t11] = t.map(|x| x.unwrap_or(Vec4::ZERO));
                (t00 * (1.0 - a) + t10 * a) * (1.0 - b) + (t01 * (1.0 - a) + t11 * a) * b
            }
        }
    }

    /// Lookup at an explicit λ (GLSL `textureLod`); mag/min/mip filters and LOD clamps from
    /// the sampler, wrap modes and anisotropy ignored (cube maps are seamless and isotropic).
    /// NaN components of `dir` read as 0 (as NaN coordinates of a 2D lookup do), an infinite
    /// direction as its limit (the infinite components as ±1, the others 0); the zero
    /// direction, which has no face, reads transparent black.
    pub fn sample_lod(&self, s: &Sampler, dir: Vec3, lod: f32) -> Vec4 {
        let Some((f, st)) = direction_to_face(sanitize_direction(dir)) else {
            return Vec4::ZERO;
        };
        let lambda = lod::apply_lod_params(lod, &s.lod);
        if lambda <= s.switch_over() {
            return self.filter_level(f, st, 0, s.mag);
        }
        let q = crate::mipmap::last_level(self.size, self.size);
        match s.mip {
            MipFilter::None => self.filter_level(f, st, 0, s.min),
            MipFilter::Nearest => self.filter_level(f, st, lod::nearest_level(lambda, q), s.min),
            MipFilter::Linear => {
                let (d1, d2, fr) = lod::linear_levels(lambda, q);
                let a = self.filter_level(f, st, d1, s.min);
                if d1 == d2 || fr == 0.0 {
                    a
                } else {
                    a * (1.0 - fr) + self.filter_level(f, st, d2, s.min) * fr
                }
            }
        }
    }

    /// Lookup with the window derivatives of the direction (GLSL `textureGrad` on a cube):
    /// λ from the derivatives of `(s, t)` on the selected face, `∂s/∂x = ½(∂sc/∂x·|ma| −
    /// sc·∂|ma|/∂x)/ma²` (GL 4.6 eq. 8.4). Non-finite directions as in
    /// [`CubeMap::sample_lod`]; NaN derivatives give the base level.
    pub fn sample(&self, s: &Sampler, dir: Vec3, ddir_dx: Vec3, ddir_dy: Vec3) -> Vec4 {
        let dir = sanitize_direction(dir);
        let Some((f, sc, tc, ma)) = direction_to_face_sc_tc(dir) else {
            return Vec4::ZERO;
        };
        // sc, tc, ma are signed linear functions of the direction: differentiate the same way.
        let d = |dd: Vec3| {
            let (_, dsc, dtc, _) = linear_parts(f, dd);
            let dma = match f {
                CubeFace::PosX | CubeFace::NegX => dd.x * dir.x.signum(),
                CubeFace::PosY | CubeFace::NegY => dd.y * dir.y.signum(),
                CubeFace::PosZ | CubeFace::NegZ => dd.z * dir.z.signum(),
            };
            Vec2::new(
                0.5 * (dsc * ma - sc * dma) / (ma * ma),
                0.5 * (dtc * ma - tc * dma) / (ma * ma),
            )
        };
        let l = lod::lambda(
            d(ddir_dx),
            d(ddir_dy),
            self.size,
            self.size,
            &lod::LodParams::default(),
        );
        self.sample_lod(s, dir, l)
    }
}

/// NaN components as 0; an infinite direction as its limit (infinite components ±1, the
/// others 0), so that every lookup reads a defined texel.
#[inline]
fn sanitize_direction(d: Vec3) -> Vec3 {
    let d = Vec3::select(d.is_nan_mask(), Vec3::ZERO, d);
    if d.is_finite() {
        d
    } else {
        Vec3::select(d.is_finite_mask(), Vec3::ZERO, d.signum())
    }
}

/// `(face, sc, tc, ma)` of a vector using face `f`'s row of the table (no face selection).
fn linear_parts(f: CubeFace, r: Vec3) -> (CubeFace, f32, f32, f32) {
    match f {
        CubeFace::PosX => (f, -r.z, -r.y, r.x),
        CubeFace::NegX => (f, r.z, -r.y, r.x),
        CubeFace::PosY => (f, r.x, r.z, r.y),
        CubeFace::NegY => (f, r.x, -r.z, r.y),
        CubeFace::PosZ => (f, r.x, -r.y, r.z),
        CubeFace::NegZ => (f, -r.x, -r.y, r.z),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic directions, with some on ties and near edges.
    fn directions() -> Vec<Vec3> {
        let mut v = Vec::new();
        let mut x = 0x1234_5678u32;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32 * 2.0 - 1.0
        };
        for _ in 0..4000 {
            v.push(Vec3::new(rnd(), rnd(), rnd()));
        }
        v
    }

    #[test]
    fn cube_direction_maps_per_gl_table() {
        // The table as data: (axis, sign) → face, and (axis, sign) of sc and tc.
        type Row = (usize, f32, CubeFace, (usize, f32), (usize, f32));
        let table: [Row; 6] = [
            (0, 1.0, CubeFace::PosX, (2, -1.0), (1, -1.0)),
            (0, -1.0, CubeFace::NegX, (2, 1.0), (1, -1.0)),
            (1, 1.0, CubeFace::PosY, (0, 1.0), (2, 1.0)),
            (1, -1.0, CubeFace::NegY, (0, 1.0), (2, -1.0)),
            (2, 1.0, CubeFace::PosZ, (0, 1.0), (1, -1.0)),
            (2, -1.0, CubeFace::NegZ, (0, -1.0), (1, -1.0)),
        ];
        for r in directions() {
            let a = r.abs();
            // Strictly largest axis only (ties are implementation-defined in GL).
            let Some(axis) = (0..3).find(|&k| (0..3).all(|m| m == k || a[k] > a[m])) else {
                continue;
            };
            let sign = r[axis].signum();
            let row = table
                .iter()
                .find(|row| row.0 == axis && row.1 == sign)
                .unwrap();
            let (f, st) = direction_to_face(r).unwrap();
            assert_eq!(f, row.2, "{r}");
            let ma = a[axis];
            let s = 0.5 * (row.3.1 * r[row.3.0] / ma + 1.0);
            let t = 0.5 * (row.4.1 * r[row.4.0] / ma + 1.0);
            assert_eq!(st, Vec2::new(s, t), "{r}");
            // Round trip through the face point.
            let p = face_to_direction(f, 2.0 * st.x - 1.0, 2.0 * st.y - 1.0);
            // |p − r/ma| ≤ a few ulp of 1 from the ½(x + 1) and back (2^-22 measured bound).
            assert!(
                (p - r / ma).abs().max_element() < 4.0 * f32::EPSILON,
                "{p} {r}"
            );
        }
        assert!(direction_to_face(Vec3::ZERO).is_none());
        assert!(direction_to_face(Vec3::new(f32::NAN, 0.0, 1.0)).is_none());
        // Ties: documented order x, then y.
        assert_eq!(
            direction_to_face(Vec3::new(1.0, 1.0, 1.0)).unwrap().0,
            CubeFace::PosX
        );
        assert_eq!(
            direction_to_face(Vec3::new(0.0, -1.0, 1.0)).unwrap().0,
            CubeFace::NegY
        );
    }

    fn smooth(d: Vec3) -> Vec4 {
        Vec4::new(d.x * 0.5 + 0.5, d.y * 0.5 + 0.5, d.z * 0.5 + 0.5, 1.0)
    }

    #[test]
    fn cube_seams_continuous() {
        let n = 16;
        let cube = CubeMap::from_fn(n, smooth).unwrap();
        let s = Sampler::bilinear();
        let mut worst = 0.0f32;
        // Every pair of faces sharing an edge: points on the edge, nudged 1e-4 into each side.
        for f in CubeFace::ALL {
            for k in 0..=40 {
                let along = -1.0 + 2.0 * k as f32 / 40.0 * 0.999;
                for (sc, tc, perp) in [
                    (1.0, along, (1.0, 0.0)),
                    (-1.0, along, (-1.0, 0.0)),
                    (along, 1.0, (0.0, 1.0)),
                    (along, -1.0, (0.0, -1.0)),
                ] {
                    let edge = face_to_direction(f, sc, tc);
                    // The in-plane direction across the edge.
                    let out = face_to_direction(f, perp.0, perp.1) - f.normal();
                    // Points 1e-4 on either side of the edge: inside f, and inside the
                    // neighbour (whose plane is perpendicular, reached along −normal).
                    let a = cube.sample_lod(&s, edge - out * 1e-4, 0.0);
                    let b = cube.sample_lod(&s, edge - f.normal() * 1e-4, 0.0);
                    worst = worst.max((a - b).abs().max_element());
                }
            }
        }
        // The two sides blend the same texels with weights that differ by the 2e-4 step over a
        // texel of 2/16: ≤ 2e-4·16/2 · (texel difference ≤ 0.1) ≈ 2e-4; measured 3.6e-5.
        assert!(worst < 1e-3, "seam jump {worst}");
        // A per-face clamp-to-edge lookup would jump by about half a texel's change (~0.05).
    }

    #[test]
    fn cube_bilinear_matches_function_including_corners() {
        let n = 32;
        let cube = CubeMap::from_fn(n, smooth).unwrap();
        let s = Sampler::bilinear();
        let mut worst = 0.0f32;
        for r in directions() {
            let v = cube.sample_lod(&s, r, 0.0);
            worst = worst.max((v - smooth(r.normalize())).abs().max_element());
        }
        // Bilinear error of the normalized direction (|f''| up to ~2 per face unit² near the
        // face corners) over a texel of h = 2/32: h²/8·|f''| ≈ 1e-3, and the corner average
        // of three adds about as much; measured worst 2.95e-3 (near corners). Bound 6e-3.
        assert!(worst < 6e-3, "worst {worst}");
    }

    #[test]
    fn cube_from_equirect_and_exr() {
        let (w, h) = (256, 128);
        // Equirect of the smooth function: texel (s, t) → direction per the module's convention.
        let dir = |st: Vec2| {
            let phi = (st.x - 0.5) * std::f32::consts::TAU;
            let theta = (1.0 - st.y) * std::f32::consts::PI;
            Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                -theta.sin() * phi.cos(),
            )
        };
        let eq = Texture2D::from_fn(w, h, |st| smooth(dir(st))).unwrap();
        let cube = CubeMap::from_equirect(&eq, 32).unwrap();
        let s = Sampler::bilinear();
        let mut worst = 0.0f32;
        for r in directions().into_iter().take(1000) {
            let e = (cube.sample_lod(&s, r, 0.0) - smooth(r.normalize()))
                .abs()
                .max_element();
            worst = worst.max(e);
        }
        // Two resamplings (equirect texels of 2π/256 rad, box-averaged into cube texels of
        // ~1/16 rad, then bilinear) of a smooth function: measured worst 2.8e-3.
        assert!(worst < 1e-2, "equirect → cube {worst}");

        let path = std::env::temp_dir().join(format!(
            "infographe-texture-{}-equirect.exr",
            std::process::id()
        ));
        exr::prelude::write_rgb_file(&path, w, h, |x, y| {
            let c = eq.fetch(0, x, h - 1 - y).unwrap();
            (c.x, c.y, c.z)
        })
        .unwrap();
        let cube2 = CubeMap::from_equirect_file(&path, 32).unwrap();
        let a = cube2.face(CubeFace::PosY).fetch(0, 3, 5).unwrap();
        let b = cube.face(CubeFace::PosY).fetch(0, 3, 5).unwrap();
        assert!((a - b).abs().max_element() < 1e-6);
        let e = CubeMap::from_equirect_file(path.with_extension("missing.exr"), 8).unwrap_err();
        assert!(e.to_string().contains("missing.exr"));
    }

    #[test]
    fn cube_rejects_mismatched_faces_and_constant_stays_constant() {
        let f = || Texture2D::from_fn(8, 8, |_| Vec4::splat(0.3)).unwrap();
        let odd = Texture2D::from_fn(8, 4, |_| Vec4::ONE).unwrap();
        let e = CubeMap::new([f(), f(), f(), odd, f(), f()]).unwrap_err();
        assert!(matches!(e, TextureError::CubeFaceSize { face: 3, .. }));
        let cube = CubeMap::new([f(), f(), f(), f(), f(), f()]).unwrap();
        for r in directions().into_iter().take(300) {
            for s in [Sampler::nearest(), Sampler::trilinear()] {
                let v = cube.sample(&s, r, Vec3::new(0.3, 0.0, 0.1), Vec3::new(0.0, 0.2, 0.0));
                // Convex combinations of 0.3 (corner averages included): f32 rounding only.
                assert!((v - Vec4::splat(0.3)).abs().max_element() < 1e-6, "{v}");
            }
        }
    }

    #[test]
    fn cube_non_finite_directions_read_defined_texels() {
        // NaN components read as 0 (the 2D samplers' rule), infinite directions as their
        // limit; they used to read transparent black whatever the map held.
        let cube = CubeMap::from_fn(8, |d| d.extend(1.0) * 0.5 + Vec4::splat(0.5)).unwrap();
        let (dx, dy) = (Vec3::new(0.01, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.01));
        for s in [Sampler::nearest(), Sampler::trilinear()] {
            for (r, same) in [
                (Vec3::new(f32::NAN, 1.0, 0.2), Vec3::new(0.0, 1.0, 0.2)),
                (Vec3::new(0.3, f32::NAN, -1.0), Vec3::new(0.3, 0.0, -1.0)),
                (Vec3::new(f32::INFINITY, 2.0, 0.0), Vec3::X),
                (
                    Vec3::new(f32::INFINITY, f32::NEG_INFINITY, 1.0),
                    Vec3::new(1.0, -1.0, 0.0),
                ),
            ] {
                let v = cube.sample(&s, r, dx, dy);
                assert!(v.is_finite() && v.w == 1.0, "{s:?} {r}: {v}");
                assert_eq!(v, cube.sample(&s, same, dx, dy), "{s:?} {r}");
                assert_eq!(cube.sample_lod(&s, r, 0.5), cube.sample_lod(&s, same, 0.5));
            }
            // The zero direction has no face: documented transparent black.
            assert_eq!(cube.sample(&s, Vec3::ZERO, dx, dy), Vec4::ZERO);
            assert_eq!(cube.sample(&s, Vec3::NAN, dx, dy), Vec4::ZERO);
        }
    }
}
