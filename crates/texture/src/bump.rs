//! Bump mapping and normal mapping: perturb the shading normal only (the geometry, hence the
//! silhouette and the shadows, stay unchanged — see [`crate::mesh::TriangleMesh::displace`]
//! for the real thing).
//!
//! **Bump mapping**, the course's construction: the original surface `O(u)`, lengthened or
//! shortened along its normal by the bump function `B(u)`, gives the new surface
//! `O'(u) = O(u) + B(u)·N(u)`; its normal is `N'(u) = O'_s × O'_t` with
//! `O'_s = O_s + B_s·N (+ B·N_s)`. The `B·N_s` term is dropped (Blinn 1978: small bumps), and
//! `B_s`, `B_t` come from central finite differences of the height map one texel apart:
//! `B_s ≈ (h(s + Δs) − h(s − Δs)) / (2Δs)`, `Δs = 1/w` (error `O(Δs²)` for smooth maps).
//!
//! **Normal mapping**: a tangent-space normal map stores `n_t = 2c − 1` in linear RGB (load it
//! with [`crate::io::ColorSpace::Linear`]), OpenGL/glTF orientation: red along `+s`, green
//! along `+t`, blue along the normal. With the MikkTSpace frame of [`crate::mesh`]:
//! `B = w·(N × T)`, `n = normalize(n_t.x·T + n_t.y·B + n_t.z·N)` using the interpolated,
//! unnormalized `N` and `T`.

use crate::error::TextureError;
use crate::sampler::Sampler;
use crate::texture::Texture2D;
use glam::{Vec2, Vec3, Vec4};

/// `(B_s, B_t)`: central differences of the height map's red channel at `st`, one level-0
/// texel apart, read at level 0 through `sampler` (its wrap modes decide the edges).
pub fn height_gradient(height: &Texture2D, sampler: &Sampler, st: Vec2) -> Vec2 {
    let (ds, dt) = (1.0 / height.width() as f32, 1.0 / height.height() as f32);
    let h = |p: Vec2| height.sample_lod(sampler, p, 0.0).x;
    Vec2::new(
        (h(st + Vec2::new(ds, 0.0)) - h(st - Vec2::new(ds, 0.0))) / (2.0 * ds),
        (h(st + Vec2::new(0.0, dt)) - h(st - Vec2::new(0.0, dt))) / (2.0 * dt),
    )
}

/// The bumped world-space normal: `N' = (O_s + B_s·N) × (O_t + B_t·N)`, normalized and on the
/// side of `n`. `dp_ds`, `dp_dt` are the surface derivatives `O_s`, `O_t`; `n` the (unit or
/// not) geometric/shading normal; `scale` multiplies the heights.
pub fn bump_normal(dp_ds: Vec3, dp_dt: Vec3, n: Vec3, grad: Vec2, scale: f32) -> Vec3 {
    let nn = n.normalize_or_zero();
    let os = dp_ds + nn * (scale * grad.x);
    let ot = dp_dt + nn * (scale * grad.y);
    let np = os.cross(ot);
    let np = if np.dot(nn) < 0.0 { -np } else { np };
    np.try_normalize().unwrap_or(nn)
}

/// The bumped normal in tangent space for a unit, orthonormal `(O_s, O_t, N)` frame:
/// `normalize(−scale·B_s, −scale·B_t, 1)` (the previous function with `O_s = x̂`, `O_t = ŷ`).
pub fn bump_normal_tangent(grad: Vec2, scale: f32) -> Vec3 {
    Vec3::new(-scale * grad.x, -scale * grad.y, 1.0).normalize()
}

/// Bakes a height map into a tangent-space normal map (encoded `0.5·n + 0.5`, linear, alpha 1),
/// with heights in units of the `s` and `t` axes times `scale`.
pub fn height_to_normal_map(
    height: &Texture2D,
    sampler: &Sampler,
    scale: f32,
) -> Result<Texture2D, TextureError> {
    Texture2D::from_fn(height.width(), height.height(), |st| {
        encode_normal(bump_normal_tangent(
            height_gradient(height, sampler, st),
            scale,
        ))
    })
}

/// `0.5·n + 0.5` with alpha 1.
pub fn encode_normal(n: Vec3) -> Vec4 {
    (n * 0.5 + Vec3::splat(0.5)).extend(1.0)
}

/// `2c − 1` (RGB of a normal-map texel; not renormalized, filtering shortens it).
pub fn decode_normal(c: Vec4) -> Vec3 {
    c.truncate() * 2.0 - Vec3::ONE
}

/// The MikkTSpace normal-map rule: `normalize(n_t.x·T + n_t.y·w·(N × T) + n_t.z·N)` with
/// the interpolated (unnormalized) normal `n` and tangent `t` (`w = t.w` the handedness).
/// Falls back to `n` if the result has zero length.
pub fn normal_from_map(n_t: Vec3, n: Vec3, t: Vec4) -> Vec3 {
    let tt = t.truncate();
    let b = t.w * n.cross(tt);
    (tt * n_t.x + b * n_t.y + n * n_t.z)
        .try_normalize()
        .unwrap_or(n.normalize_or_zero())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wrap::WrapMode;

    fn clamp() -> Sampler {
        Sampler::bilinear().with_wrap(WrapMode::ClampToEdge)
    }

    #[test]
    fn bump_linear_ramp_gives_exact_tilt() {
        // h = a·s: bilinear reconstruction of a linear function is exact between texel
        // centres, so the central difference is a up to f32 rounding (1e-4 relative).
        let a = 0.75;
        let h = Texture2D::from_fn_r(32, 32, |st| a * st.x).unwrap();
        let g = height_gradient(&h, &clamp(), Vec2::new(0.4, 0.6));
        assert!((g - Vec2::new(a, 0.0)).length() < 1e-4, "{g}");
        // The surface z = scale·a·x has normal (−scale·a, 0, 1)/‖·‖.
        let scale = 2.0;
        let expect = Vec3::new(-scale * a, 0.0, 1.0).normalize();
        let n = bump_normal(Vec3::X, Vec3::Y, Vec3::Z, g, scale);
        assert!((n - expect).length() < 1e-4, "{n}");
        assert!((bump_normal_tangent(g, scale) - expect).length() < 1e-4);
    }

    #[test]
    fn bump_sinusoid_second_order_accurate() {
        // h = sin(2πs)/(2π): B_s = cos(2πs). Central differences one texel apart (Δ = 1/256)
        // err by (2π)²Δ²/6 ≈ 1e-4 relative, plus the bilinear reconstruction of the texels
        // (≤ h''Δ²/8 ≈ 1e-4 absolute, divided by 2Δ → ~1e-2·Δ); bound 2e-3, measured 1.7e-4.
        let tau = std::f32::consts::TAU;
        let h = Texture2D::from_fn_r(256, 4, |st| (tau * st.x).sin() / tau).unwrap();
        let s = Sampler::bilinear();
        let mut worst = 0.0f32;
        for k in 0..50 {
            let st = Vec2::new(k as f32 / 50.0 + 0.003, 0.5);
            let g = height_gradient(&h, &s, st);
            worst = worst.max((g.x - (tau * st.x).cos()).abs());
        }
        assert!(worst < 2e-3, "{worst}");
    }

    #[test]
    fn normal_map_round_trip_and_handedness() {
        // A flat map texel (0.5, 0.5, 1) returns the normal.
        let n = Vec3::new(0.0, 0.0, 2.0);
        let t = Vec4::new(3.0, 0.0, 0.0, 1.0);
        let flat = normal_from_map(decode_normal(Vec4::new(0.5, 0.5, 1.0, 1.0)), n, t);
        assert!((flat - Vec3::Z).length() < 1e-6);
        // Tilt towards +t: green > ½ bends the normal along B = w·(N × T) = +y (w = 1) …
        let c = encode_normal(Vec3::new(0.0, 0.6, 0.8));
        let up = normal_from_map(
            decode_normal(c),
            n.normalize(),
            t.truncate().normalize().extend(1.0),
        );
        assert!((up - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-6, "{up}");
        // … and along −y for a mirrored frame (w = −1).
        let down = normal_from_map(decode_normal(c), Vec3::Z, Vec4::new(1.0, 0.0, 0.0, -1.0));
        assert!((down - Vec3::new(0.0, -0.6, 0.8)).length() < 1e-6, "{down}");
    }

    #[test]
    fn normal_map_baked_from_height_matches_bump() {
        // Normal mapping with the baked map equals bump mapping at texel centres (the baked
        // value is the same computation; encode/decode in f32 loses ≤ 2 ulp).
        let h = crate::procedural::perlin_texture(64, 4, 11).unwrap();
        let s = Sampler::bilinear();
        let nm = height_to_normal_map(&h, &s, 0.05).unwrap();
        for (i, j) in [(3usize, 5usize), (30, 40), (63, 0)] {
            let st = Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 64.0);
            let bump = bump_normal_tangent(height_gradient(&h, &s, st), 0.05);
            let mapped = normal_from_map(
                decode_normal(nm.fetch(0, i, j).unwrap()),
                Vec3::Z,
                Vec4::new(1.0, 0.0, 0.0, 1.0),
            );
            assert!((bump - mapped).length() < 1e-6, "{bump} {mapped}");
        }
        // The bumped normals actually vary (the map is not flat).
        let varied = (0..64)
            .filter(|&i| decode_normal(nm.fetch(0, i, 7).unwrap()).z < 0.999)
            .count();
        assert!(varied > 16, "{varied}");
    }
}
