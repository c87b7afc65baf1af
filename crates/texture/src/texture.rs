//! `Texture2D`: linear f32 texels (RGBA or one channel) and a lazily built mip pyramid.
//!
//! Orientation: texel row `j = 0` is at `t = 0`, the **bottom** of the picture (OpenGL's
//! convention with the usual "flip on load"): files are stored top row first, so the loaders
//! flip rows. Errors still report file rows (0 = top of the file).
//!
//! The pyramid is built at most once, on the first lookup that needs a level above the base
//! (a [`std::sync::OnceLock`]; magnified or base-level lookups never build it), as one block
//! holding every level including a copy of the base ([`crate::mipmap::MipChain`]). The copy
//! costs one base image of memory and buys uniform addressing of all levels in one block.

use crate::error::{Origin, TextureError};
use crate::fast;
use crate::io::ColorSpace;
use crate::mipmap::{Level, LevelInfo, MipChain, last_level};
use crate::sampler::{self, Levels, Sampler};
use crate::texel::{Srgb8, StoredTexel, Texel, Unorm8};
use glam::{Vec2, Vec4};
use std::sync::OnceLock;

/// Largest accepted side (texel indices are i32 and `2·size` must not overflow; f32
/// coordinates lose texel precision beyond 2^24 anyway).
pub const MAX_SIDE: usize = 1 << 24;

/// Largest accepted texel count `width·height`, 2^31 (32 GiB of RGBA f32 texels, 43 GiB with
/// the pyramid): two sides of [`MAX_SIDE`] would ask for 2^48 texels (4.5 PB), which no
/// machine holds, so such sizes are refused as [`TextureError::TooLarge`] before anything is
/// allocated or multiplied.
pub const MAX_TEXELS: usize = 1 << 31;

/// One image and its lazy pyramid.
#[derive(Debug)]
pub(crate) struct Image<T> {
    width: usize,
    height: usize,
    texels: Vec<T>,
    /// The base level's sizes for the fast lookups (offset 0 in `texels`).
    base: LevelInfo,
    mips: OnceLock<MipChain<T>>,
}

impl<T: StoredTexel> Image<T> {
    /// An image of checked size (`w·h == texels.len()`, sides ≤ [`MAX_SIDE`]).
    fn new(width: usize, height: usize, texels: Vec<T>) -> Self {
        Self {
            width,
            height,
            texels,
            base: LevelInfo::new(width, height, 0),
            mips: OnceLock::new(),
        }
    }

    pub(crate) fn chain(&self) -> &MipChain<T> {
        self.mips
            .get_or_init(|| MipChain::build(&self.texels, self.width, self.height))
    }

    /// The base texels and their [`LevelInfo`] (never builds the pyramid).
    #[inline]
    pub(crate) fn base(&self) -> (&[T], LevelInfo) {
        (&self.texels, self.base)
    }
}

impl<T: Clone> Clone for Image<T> {
    fn clone(&self) -> Self {
        Self {
            width: self.width,
            height: self.height,
            texels: self.texels.clone(),
            base: self.base,
            mips: self.mips.clone(),
        }
    }
}

impl<T: StoredTexel> Levels<T> for Image<T> {
    #[inline]
    fn base_size(&self) -> (usize, usize) {
        (self.width, self.height)
    }
    #[inline]
    fn level(&self, d: u32) -> Level<'_, T> {
        if d == 0 {
            Level {
                width: self.width,
                height: self.height,
                texels: &self.texels,
            }
        } else {
            self.chain().level(d)
        }
    }
    #[inline]
    fn last(&self) -> u32 {
        last_level(self.width, self.height)
    }
}

#[derive(Clone, Debug)]
enum Storage {
    Rgba(Image<Vec4>),
    R(Image<f32>),
    Unorm8(Image<Unorm8>),
    Srgb8(Image<Srgb8>),
}

/// `$body` with `$img` bound to the storage's image, whatever its texel type.
macro_rules! each_image {
    ($storage:expr, $img:ident => $body:expr) => {
        match $storage {
            Storage::Rgba($img) => $body,
            Storage::R($img) => $body,
            Storage::Unorm8($img) => $body,
            Storage::Srgb8($img) => $body,
        }
    };
}

/// How a texture stores its texels (GL's internal format).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TexelFormat {
    /// Four linear f32 channels (`RGBA32F`).
    RgbaF32,
    /// One linear f32 channel (`R32F`).
    RF32,
    /// Four 8-bit unorm channels (`RGBA8`).
    Rgba8Unorm,
    /// Three 8-bit sRGB-encoded colour channels and 8-bit unorm alpha (`SRGB8_ALPHA8`).
    Rgba8Srgb,
}

/// A 2D texture: linear f32 texels (RGBA or one channel) or 8-bit RGBA texels (unorm or
/// sRGB colour), each with its lazy pyramid in the same format.
#[derive(Clone, Debug)]
pub struct Texture2D {
    origin: Origin,
    storage: Storage,
}

/// [`check_size`], then that `found` channel values were given for `channels` per texel (the
/// size is checked first, so that `w·h·channels` cannot overflow).
fn check_layout(
    origin: &Origin,
    width: usize,
    height: usize,
    channels: usize,
    found: usize,
) -> Result<(), TextureError> {
    check_size(origin, width, height)?;
    let expected = width * height * channels;
    if found != expected {
        return Err(TextureError::ChannelCount {
            origin: origin.clone(),
            expected,
            found,
        });
    }
    Ok(())
}

fn check_size(origin: &Origin, width: usize, height: usize) -> Result<(), TextureError> {
    if width == 0 || height == 0 {
        return Err(TextureError::ZeroSize {
            origin: origin.clone(),
            width,
            height,
        });
    }
    if width > MAX_SIDE
        || height > MAX_SIDE
        || width.checked_mul(height).is_none_or(|n| n > MAX_TEXELS)
    {
        return Err(TextureError::TooLarge {
            origin: origin.clone(),
            width,
            height,
        });
    }
    Ok(())
}

impl Texture2D {
    /// An RGBA texture from `width·height` linear texels, row 0 at `t = 0`.
    pub fn from_rgba(width: usize, height: usize, texels: Vec<Vec4>) -> Result<Self, TextureError> {
        Self::from_rgba_with_origin(Origin::Memory, width, height, texels)
    }

    /// A one-channel texture from `width·height` values, row 0 at `t = 0`.
    pub fn from_r(width: usize, height: usize, texels: Vec<f32>) -> Result<Self, TextureError> {
        Self::from_r_with_origin(Origin::Memory, width, height, texels)
    }

    /// [`Texture2D::from_rgba`] recording where the texels came from (for error messages).
    pub fn from_rgba_with_origin(
        origin: Origin,
        width: usize,
        height: usize,
        texels: Vec<Vec4>,
    ) -> Result<Self, TextureError> {
        check_layout(&origin, width, height, 4, 4 * texels.len())?;
        for (k, t) in texels.iter().enumerate() {
            for c in 0..4 {
                if !t[c].is_finite() {
                    return Err(non_finite(origin, k, width, height, c, t[c]));
                }
            }
        }
        Ok(Self {
            origin,
            storage: Storage::Rgba(Image::new(width, height, texels)),
        })
    }

    /// [`Texture2D::from_r`] recording where the texels came from.
    pub fn from_r_with_origin(
        origin: Origin,
        width: usize,
        height: usize,
        texels: Vec<f32>,
    ) -> Result<Self, TextureError> {
        check_layout(&origin, width, height, 1, texels.len())?;
        if let Some(k) = texels.iter().position(|v| !v.is_finite()) {
            return Err(non_finite(origin, k, width, height, 0, texels[k]));
        }
        Ok(Self {
            origin,
            storage: Storage::R(Image::new(width, height, texels)),
        })
    }

    /// An RGBA texture from a flat `[r, g, b, a, r, …]` buffer; the length must be `4·w·h`.
    pub fn from_rgba_flat(
        width: usize,
        height: usize,
        values: &[f32],
    ) -> Result<Self, TextureError> {
        check_layout(&Origin::Memory, width, height, 4, values.len())?;
        Self::from_rgba(
            width,
            height,
            values.chunks_exact(4).map(Vec4::from_slice).collect(),
        )
    }

    /// An 8-bit RGBA texture (GL `RGBA8` for [`ColorSpace::Linear`], `SRGB8_ALPHA8` for
    /// [`ColorSpace::Srgb`]) from `width·height` texels `[r, g, b, a]`, row 0 at `t = 0`.
    /// The texels stay 8-bit, and so do the mip levels: each is the quantisation of the box
    /// filter of the decoded level above ([`crate::texel`] gives the decoding and rounding
    /// rules). Every lookup returns exactly what the same lookup returns on an RGBA f32
    /// texture whose levels hold the decoded values of these 8-bit levels.
    pub fn from_rgba8(
        width: usize,
        height: usize,
        texels: Vec<[u8; 4]>,
        encoding: ColorSpace,
    ) -> Result<Self, TextureError> {
        Self::from_rgba8_with_origin(Origin::Memory, width, height, texels, encoding)
    }

    /// [`Texture2D::from_rgba8`] recording where the texels came from.
    pub fn from_rgba8_with_origin(
        origin: Origin,
        width: usize,
        height: usize,
        texels: Vec<[u8; 4]>,
        encoding: ColorSpace,
    ) -> Result<Self, TextureError> {
        check_layout(&origin, width, height, 4, 4 * texels.len())?;
        // Same layout: the maps below reuse the allocation.
        let storage = match encoding {
            ColorSpace::Linear => Storage::Unorm8(Image::new(
                width,
                height,
                texels.into_iter().map(Unorm8).collect(),
            )),
            ColorSpace::Srgb => Storage::Srgb8(Image::new(
                width,
                height,
                texels.into_iter().map(Srgb8).collect(),
            )),
        };
        Ok(Self { origin, storage })
    }

    /// An 8-bit RGBA texture from a function of the texel centre `(s, t)`.
    pub fn from_fn_rgba8(
        width: usize,
        height: usize,
        encoding: ColorSpace,
        f: impl Fn(Vec2) -> [u8; 4],
    ) -> Result<Self, TextureError> {
        Self::from_rgba8(
            width,
            height,
            sample_texel_centres(width, height, f)?,
            encoding,
        )
    }

    /// A texture from a function of the texel centre `(s, t)`.
    pub fn from_fn(
        width: usize,
        height: usize,
        f: impl Fn(Vec2) -> Vec4,
    ) -> Result<Self, TextureError> {
        Self::from_rgba(width, height, sample_texel_centres(width, height, f)?)
    }

    /// A one-channel texture from a function of the texel centre `(s, t)`.
    pub fn from_fn_r(
        width: usize,
        height: usize,
        f: impl Fn(Vec2) -> f32,
    ) -> Result<Self, TextureError> {
        Self::from_r(width, height, sample_texel_centres(width, height, f)?)
    }

    /// Where the texels came from.
    pub fn origin(&self) -> &Origin {
        &self.origin
    }

    /// Base width in texels.
    pub fn width(&self) -> usize {
        each_image!(&self.storage, i => i.width)
    }

    /// Base height in texels.
    pub fn height(&self) -> usize {
        each_image!(&self.storage, i => i.height)
    }

    /// Stored channels: 4 (RGBA) or 1.
    pub fn channels(&self) -> usize {
        match &self.storage {
            Storage::R(_) => 1,
            _ => 4,
        }
    }

    /// The texel storage format.
    pub fn format(&self) -> TexelFormat {
        match &self.storage {
            Storage::Rgba(_) => TexelFormat::RgbaF32,
            Storage::R(_) => TexelFormat::RF32,
            Storage::Unorm8(_) => TexelFormat::Rgba8Unorm,
            Storage::Srgb8(_) => TexelFormat::Rgba8Srgb,
        }
    }

    /// Number of mip levels the pyramid has (or will have): `⌊log2 max(w, h)⌋ + 1`.
    pub fn level_count(&self) -> usize {
        last_level(self.width(), self.height()) as usize + 1
    }

    /// Whether the pyramid has been built (by a minified lookup or [`Texture2D::build_mipmaps`]).
    pub fn has_mipmaps(&self) -> bool {
        each_image!(&self.storage, i => i.mips.get().is_some())
    }

    /// Builds the pyramid now (otherwise it is built by the first minified lookup).
    pub fn build_mipmaps(&self) {
        each_image!(&self.storage, i => {
            i.chain();
        })
    }

    /// Size of level `d` (clamped to the last level).
    pub fn level_size(&self, d: u32) -> (usize, usize) {
        let d = d.min(last_level(self.width(), self.height()));
        crate::mipmap::level_size(self.width(), self.height(), d)
    }

    /// GLSL `texelFetch`: texel `(i, j)` of level `d`, or `None` out of range.
    pub fn fetch(&self, d: u32, i: usize, j: usize) -> Option<Vec4> {
        if d > last_level(self.width(), self.height()) {
            return None;
        }
        fn get<T: StoredTexel>(img: &Image<T>, d: u32, i: usize, j: usize) -> Option<Vec4> {
            let l = img.level(d);
            (i < l.width && j < l.height).then(|| l.get(i, j).to_vec4())
        }
        each_image!(&self.storage, img => get(img, d, i, j))
    }

    /// The RGBA8 image, if the texture stores linear RGBA8 (for the fast path's tests).
    #[cfg(test)]
    pub(crate) fn unorm8_image(&self) -> Option<&Image<Unorm8>> {
        match &self.storage {
            Storage::Unorm8(img) => Some(img),
            _ => None,
        }
    }

    /// The RGBA image, if the texture stores RGBA (for the fast path's tests).
    #[cfg(test)]
    pub(crate) fn rgba_image(&self) -> Option<&Image<Vec4>> {
        match &self.storage {
            Storage::Rgba(img) => Some(img),
            _ => None,
        }
    }

    /// For the 8-bit tests: the RGBA f32 texture whose levels (the whole pyramid, built here
    /// if needed) hold the decoded values of this texture's levels; `None` for f32 storage.
    #[cfg(test)]
    pub(crate) fn decoded_reference(&self) -> Option<Texture2D> {
        fn decode<T: StoredTexel<Value = Vec4>>(img: &Image<T>) -> Image<Vec4> {
            let chain = img.chain().map(|t| t.decode());
            let base = chain.level(0).texels.to_vec();
            let out = Image::new(img.width, img.height, base);
            // A fresh OnceLock: `set` cannot fail.
            let _ = out.mips.set(chain);
            out
        }
        let img = match &self.storage {
            Storage::Unorm8(img) => decode(img),
            Storage::Srgb8(img) => decode(img),
            _ => return None,
        };
        Some(Texture2D {
            origin: self.origin.clone(),
            storage: Storage::Rgba(img),
        })
    }

    /// GLSL `textureGrad`: a filtered lookup at `st` with the derivatives of `st` along window
    /// x and y (λ, level choice, anisotropy and EWA per the sampler).
    ///
    /// RGBA textures with a nearest, bilinear or trilinear sampler (no anisotropy) and repeat
    /// on power-of-two sizes or clamp-to-edge take a monomorphised fast path
    /// ([`crate::fast`]) that is bit-identical to [`Texture2D::sample_general`].
    ///
    /// The path is chosen per call; [`Texture2D::bind`] chooses it once for many lookups.
    #[inline]
    pub fn sample(&self, s: &Sampler, st: Vec2, dst_dx: Vec2, dst_dy: Vec2) -> Vec4 {
        let fast = match &self.storage {
            Storage::Rgba(img) => fast::sample(img, s, st, dst_dx, dst_dy),
            Storage::Unorm8(img) => fast::sample(img, s, st, dst_dx, dst_dy),
            Storage::Srgb8(img) => fast::sample(img, s, st, dst_dx, dst_dy),
            Storage::R(_) => None,
        };
        fast.unwrap_or_else(|| self.sample_general(s, st, dst_dx, dst_dy))
    }

    /// This texture with sampler `s` bound to it (a GL texture unit): the lookup path
    /// (fast kind and wrap pair, or the general path) is resolved here once, so that each
    /// [`BoundTexture::sample`] / [`BoundTexture::sample_quad`] only dispatches on one small
    /// integer. Results are bit-identical to [`Texture2D::sample`] with the same sampler.
    pub fn bind(&self, s: &Sampler) -> BoundTexture<'_> {
        let fast = match &self.storage {
            Storage::Rgba(img) => fast::plan(img, s).map(|p| (fast::FastImage::F32(img), p)),
            Storage::Unorm8(img) => fast::plan(img, s).map(|p| (fast::FastImage::Unorm8(img), p)),
            Storage::Srgb8(img) => fast::plan(img, s).map(|p| (fast::FastImage::Srgb8(img), p)),
            Storage::R(_) => None,
        };
        BoundTexture {
            texture: self,
            sampler: *s,
            fast,
        }
    }

    /// [`Texture2D::sample`] for the four pixels of a 2×2 quad that share the derivatives
    /// `dst_dx`, `dst_dy` (coarse derivatives, as llvmpipe computes them): the result equals
    /// four [`Texture2D::sample`] calls bit for bit, but λ and the level choice are computed
    /// once. Order of `st` is the caller's; the results come back in the same order.
    #[inline]
    pub fn sample_quad(&self, s: &Sampler, st: [Vec2; 4], dst_dx: Vec2, dst_dy: Vec2) -> [Vec4; 4] {
        let fast = match &self.storage {
            Storage::Rgba(img) => fast::sample_quad(img, s, st, dst_dx, dst_dy),
            Storage::Unorm8(img) => fast::sample_quad(img, s, st, dst_dx, dst_dy),
            Storage::Srgb8(img) => fast::sample_quad(img, s, st, dst_dx, dst_dy),
            Storage::R(_) => None,
        };
        fast.unwrap_or_else(|| st.map(|p| self.sample_general(s, p, dst_dx, dst_dy)))
    }

    /// The general lookup every sampler state goes through when the fast path does not apply:
    /// the reference [`Texture2D::sample`]'s fast path is tested against (and the baseline of
    /// the benches).
    pub fn sample_general(&self, s: &Sampler, st: Vec2, dst_dx: Vec2, dst_dy: Vec2) -> Vec4 {
        each_image!(&self.storage, img => {
            sampler::sample_grad(img, s, st, dst_dx, dst_dy).to_vec4()
        })
    }

    /// GLSL `textureLod`: λ_base given explicitly (the sampler's bias and clamps still apply);
    /// isotropic.
    pub fn sample_lod(&self, s: &Sampler, st: Vec2, lod: f32) -> Vec4 {
        let lambda = crate::lod::apply_lod_params(lod, &s.lod);
        each_image!(&self.storage, img => sampler::filter_lambda(img, s, st, lambda).to_vec4())
    }

    /// The filter of one chosen level (the course's "minification on a chosen level").
    pub fn sample_level(&self, s: &Sampler, st: Vec2, level: u32, filter: sampler::Filter) -> Vec4 {
        each_image!(&self.storage, img => {
            sampler::filter_level(&img.level(level), s, st, filter).to_vec4()
        })
    }

    /// One-channel lookup (the red channel of [`Texture2D::sample`]), for height maps.
    pub fn sample_r(&self, s: &Sampler, st: Vec2, dst_dx: Vec2, dst_dy: Vec2) -> f32 {
        each_image!(&self.storage, img => {
            sampler::sample_grad(img, s, st, dst_dx, dst_dy).to_vec4().x
        })
    }

    /// The mean of the base level (f64 accumulation), e.g. the limit of extreme minification.
    pub fn mean(&self) -> Vec4 {
        fn mean_of<T: StoredTexel>(texels: &[T]) -> Vec4 {
            let mut acc = [0.0f64; 4];
            for t in texels {
                let v = t.decode().to_vec4();
                for c in 0..4 {
                    acc[c] += v[c] as f64;
                }
            }
            let n = texels.len() as f64;
            Vec4::from_array(acc.map(|a| (a / n) as f32))
        }
        each_image!(&self.storage, img => mean_of(&img.texels))
    }
}

/// A [`Texture2D`] with a [`Sampler`] bound to it, from [`Texture2D::bind`]: the per-draw
/// setup of a lookup (which fast path, if any) done once. Cheap to copy; borrow it into
/// fragment shaders.
#[derive(Clone, Copy, Debug)]
pub struct BoundTexture<'a> {
    texture: &'a Texture2D,
    sampler: Sampler,
    fast: Option<(fast::FastImage<'a>, fast::Plan)>,
}

impl BoundTexture<'_> {
    /// The texture.
    pub fn texture(&self) -> &Texture2D {
        self.texture
    }

    /// The bound sampler.
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }

    /// Whether the lookups take the fast path (for the tests).
    #[cfg(test)]
    pub(crate) fn is_fast(&self) -> bool {
        self.fast.is_some()
    }

    /// [`Texture2D::sample`] with the bound sampler (bit-identical).
    #[inline]
    pub fn sample(&self, st: Vec2, dst_dx: Vec2, dst_dy: Vec2) -> Vec4 {
        match self.fast {
            Some((img, p)) => img.run(p, &self.sampler, st, dst_dx, dst_dy),
            None => self
                .texture
                .sample_general(&self.sampler, st, dst_dx, dst_dy),
        }
    }

    /// [`Texture2D::sample_quad`] with the bound sampler (bit-identical): four points of a 2×2
    /// quad sharing the derivatives, λ computed once.
    #[inline]
    pub fn sample_quad(&self, st: [Vec2; 4], dst_dx: Vec2, dst_dy: Vec2) -> [Vec4; 4] {
        match self.fast {
            Some((img, p)) => img.run_quad(p, &self.sampler, st, dst_dx, dst_dy),
            None => st.map(|q| {
                self.texture
                    .sample_general(&self.sampler, q, dst_dx, dst_dy)
            }),
        }
    }

    /// The lookups of a 4×4 pixel block, for a rasterizer that shades blocks in SoA form:
    /// `s`, `t` row-major in the block (pixel `k` at column `k % 4`, row `k / 4`), one
    /// derivative pair per 2×2 quad, quad `q` being the pixels
    /// `[[0, 1, 4, 5], [2, 3, 6, 7], [8, 9, 12, 13], [10, 11, 14, 15]][q]`; returns the colours
    /// as `[R, G, B, A]`, each row-major like the input.
    ///
    /// Bit-identical to [`BoundTexture::sample_quad`] on each quad (points in the order
    /// above), hence to [`Texture2D::sample`] per pixel. `mask` bit `k` marks pixel `k`
    /// active: a quad with no active pixel is skipped and its colours are 0; the other pixels
    /// of a quad with at least one active pixel are looked up too (GL's helper pixels).
    ///
    /// λ and the level choice are made once per quad, the coordinate arithmetic, the texel
    /// decoding and the blends run with the quad's four pixels in the SSE lanes.
    #[inline]
    pub fn sample_block(
        &self,
        s: &[f32; 16],
        t: &[f32; 16],
        dst_dx: &[Vec2; 4],
        dst_dy: &[Vec2; 4],
        mask: u16,
    ) -> [[f32; 16]; 4] {
        let mut out = [[0.0f32; 16]; 4];
        match self.fast {
            Some((img, p)) => {
                img.run_block(p, &self.sampler, (s, t), dst_dx, dst_dy, mask, &mut out);
            }
            None => {
                for (q, px) in fast::BLOCK_QUADS.iter().enumerate() {
                    if px.iter().all(|&k| mask & (1 << k) == 0) {
                        continue;
                    }
                    for &k in px {
                        let v = self.texture.sample_general(
                            &self.sampler,
                            Vec2::new(s[k], t[k]),
                            dst_dx[q],
                            dst_dy[q],
                        );
                        for c in 0..4 {
                            out[c][k] = v[c];
                        }
                    }
                }
            }
        }
        out
    }

    /// [`sample_block`](Self::sample_block) as RGBA8 codes, when every result of the bound
    /// lookup is one: the 8-bit filter ([`FilterPrecision::Fixed8`](crate::FilterPrecision))
    /// on an RGBA8 linear texture. One little-endian word per pixel (R in the low byte),
    /// row-major, 0 for the pixels of quads with no active pixel; `None` for every other
    /// texture and sampler.
    ///
    /// Code `c` stands for exactly the `c/255` (correctly rounded) that `sample_block`
    /// returns, so a rasterizer storing to an RGBA8 target can take the codes as they are:
    /// decoding them and encoding again gives them back.
    #[inline]
    pub fn sample_block_rgba8(
        &self,
        s: &[f32; 16],
        t: &[f32; 16],
        dst_dx: &[Vec2; 4],
        dst_dy: &[Vec2; 4],
        mask: u16,
    ) -> Option<[u32; 16]> {
        let (img, p) = self.fast?;
        img.run_block_codes(p, &self.sampler, (s, t), dst_dx, dst_dy, mask)
    }
}

/// Reserves `w·h` texels, reporting an allocation the system refuses as
/// [`TextureError::TooLarge`] instead of aborting.
/// `f` at every texel centre `((i + ½)/w, (j + ½)/h)`, row by row, with the size checked and
/// the memory reserved fallibly first.
fn sample_texel_centres<T>(
    width: usize,
    height: usize,
    f: impl Fn(Vec2) -> T,
) -> Result<Vec<T>, TextureError> {
    check_size(&Origin::Memory, width, height)?;
    let mut texels = Vec::new();
    reserve(&mut texels, width, height)?;
    for j in 0..height {
        for i in 0..width {
            let st = Vec2::new(
                (i as f32 + 0.5) / width as f32,
                (j as f32 + 0.5) / height as f32,
            );
            texels.push(f(st));
        }
    }
    Ok(texels)
}

fn reserve<T>(v: &mut Vec<T>, width: usize, height: usize) -> Result<(), TextureError> {
    v.try_reserve_exact(width * height)
        .map_err(|_| TextureError::TooLarge {
            origin: Origin::Memory,
            width,
            height,
        })
}

fn non_finite(
    origin: Origin,
    k: usize,
    width: usize,
    height: usize,
    channel: usize,
    value: f32,
) -> TextureError {
    let (x, row) = (k % width, k / width);
    // Stored rows are bottom-up; report the file's row (top = 0) for loaded files.
    let y = match origin {
        Origin::File(_) => height - 1 - row,
        Origin::Memory => row,
    };
    TextureError::NonFiniteTexel {
        origin,
        x,
        y,
        channel,
        value,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::{Anisotropy, Filter, MipFilter};
    use crate::wrap::WrapMode;

    fn ramp() -> Texture2D {
        // 4×2 texture whose red channel is the texel index i + 10·j.
        Texture2D::from_rgba(
            4,
            2,
            (0..8)
                .map(|k| Vec4::new((k % 4 + 10 * (k / 4)) as f32, 0.0, 0.0, 1.0))
                .collect(),
        )
        .unwrap()
    }

    #[test]
    fn texture_nearest_picks_containing_texel() {
        let t = ramp();
        let s = Sampler::nearest();
        let z = Vec2::ZERO;
        assert_eq!(t.sample(&s, Vec2::new(0.0, 0.0), z, z).x, 0.0);
        assert_eq!(t.sample(&s, Vec2::new(0.26, 0.6), z, z).x, 11.0);
        assert_eq!(t.sample(&s, Vec2::new(0.99, 0.49), z, z).x, 3.0);
        // Repeat: s = 1.1 is s = 0.1.
        assert_eq!(t.sample(&s, Vec2::new(1.1, 0.2), z, z).x, 0.0);
    }

    #[test]
    fn texture_bilinear_interpolates_between_centres() {
        let t = ramp();
        let s = Sampler::bilinear().with_wrap(WrapMode::ClampToEdge);
        let z = Vec2::ZERO;
        // Centre of texel (1,0) is s = 1.5/4; halfway to texel (2,0) → 1.5.
        let v = t.sample(&s, Vec2::new(2.0 / 4.0, 0.25), z, z).x;
        assert!((v - 1.5).abs() < 1e-6, "{v}");
        // Vertically halfway between rows 0 and 1 at texel column 0: (0 + 10)/2.
        let v = t.sample(&s, Vec2::new(0.5 / 4.0, 0.5), z, z).x;
        assert!((v - 5.0).abs() < 1e-6, "{v}");
        // Repeat wraps the right neighbour to column 0: at s = 1 (edge) → (3 + 0)/2.
        let r = Sampler::bilinear();
        let v = t.sample(&r, Vec2::new(1.0, 0.25), z, z).x;
        assert!((v - 1.5).abs() < 1e-6, "{v}");
    }

    #[test]
    fn texture_border_colour_outside() {
        let t = ramp();
        let mut s = Sampler::nearest().with_wrap(WrapMode::ClampToBorder);
        s.border = Vec4::new(7.0, 6.0, 5.0, 4.0);
        let z = Vec2::ZERO;
        assert_eq!(t.sample(&s, Vec2::new(-0.01, 0.5), z, z), s.border);
        assert_eq!(t.sample(&s, Vec2::new(0.5, 1.0), z, z), s.border);
        assert_eq!(t.sample(&s, Vec2::new(0.5, 0.1), z, z).x, 2.0);
    }

    #[test]
    fn texture_mips_built_lazily_only_for_minification() {
        let t = Texture2D::from_fn(64, 64, |st| Vec4::splat(st.x)).unwrap();
        let s = Sampler::trilinear();
        let small = Vec2::new(0.5 / 64.0, 0.0);
        t.sample(&s, Vec2::splat(0.3), small, small.perp());
        assert!(!t.has_mipmaps(), "magnification must not build the pyramid");
        let big = Vec2::new(4.0 / 64.0, 0.0);
        t.sample(&s, Vec2::splat(0.3), big, big.perp());
        assert!(t.has_mipmaps());
    }

    #[test]
    fn texture_constant_under_every_filter_and_lambda() {
        // Every filter is a convex combination of texels (weights sum to 1 up to a few f32
        // roundings, ≤ 8 ulp of 1 measured), so a constant stays constant to 1e-6.
        let c = Vec4::new(0.25, 0.5, 0.75, 1.0);
        let t = Texture2D::from_fn(61, 37, |_| c).unwrap();
        let samplers = [
            Sampler::nearest(),
            Sampler::bilinear(),
            Sampler {
                mip: MipFilter::Nearest,
                ..Sampler::bilinear()
            },
            Sampler {
                min: Filter::Nearest,
                mip: MipFilter::Nearest,
                ..Sampler::bilinear()
            },
            Sampler::trilinear(),
            Sampler::anisotropic(16),
            Sampler::ewa(8.0),
        ];
        for s in samplers {
            for wrap in [
                WrapMode::Repeat,
                WrapMode::MirroredRepeat,
                WrapMode::ClampToEdge,
            ] {
                let s = s.with_wrap(wrap);
                for e in -6..=10 {
                    for aniso in [1.0f32, 4.0, 100.0] {
                        let d = 2f32.powi(e) / 61.0;
                        let dx = Vec2::new(d * aniso, d * 0.3);
                        let dy = Vec2::new(-d * 0.2, d);
                        let v = t.sample(&s, Vec2::new(0.37, 0.81), dx, dy);
                        assert!((v - c).abs().max_element() < 1e-6, "{s:?} e={e} {v}");
                        let v = t.sample_lod(&s, Vec2::new(0.9, 0.1), e as f32 * 0.7);
                        assert!((v - c).abs().max_element() < 1e-6, "{s:?} lod {v}");
                    }
                }
            }
        }
    }

    #[test]
    fn texture_rejects_bad_buffers() {
        assert!(matches!(
            Texture2D::from_r(0, 5, vec![]),
            Err(TextureError::ZeroSize { .. })
        ));
        assert!(matches!(
            Texture2D::from_r(2, 2, vec![0.0; 3]),
            Err(TextureError::ChannelCount {
                expected: 4,
                found: 3,
                ..
            })
        ));
        assert!(matches!(
            Texture2D::from_rgba_flat(2, 1, &[0.0; 6]),
            Err(TextureError::ChannelCount {
                expected: 8,
                found: 6,
                ..
            })
        ));
        let e = Texture2D::from_r(2, 2, vec![0.0, 1.0, f32::NAN, 0.0]).unwrap_err();
        assert!(
            matches!(
                e,
                TextureError::NonFiniteTexel {
                    x: 0,
                    y: 1,
                    channel: 0,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().starts_with("<memory>"), "{e}");
    }

    #[test]
    fn texture_single_channel_reads_as_red() {
        let t = Texture2D::from_r(2, 2, vec![0.5; 4]).unwrap();
        let v = t.sample(
            &Sampler::bilinear(),
            Vec2::splat(0.5),
            Vec2::ZERO,
            Vec2::ZERO,
        );
        assert_eq!(v, Vec4::new(0.5, 0.0, 0.0, 1.0));
        assert_eq!(t.channels(), 1);
        assert_eq!(t.fetch(1, 0, 0), Some(Vec4::new(0.5, 0.0, 0.0, 1.0)));
        assert_eq!(t.fetch(2, 0, 0), None);
    }

    #[test]
    fn texture_checker_extreme_minification_converges_to_mean() {
        // At λ ≥ q every mipmapped filter reads the 1×1 level, the exact box mean of the base
        // (odd sizes included) up to f32 summation error (~1e-6 here), far inside 1/255.
        for (w, h, checks) in [(256usize, 256usize, 16u32), (300, 200, 7)] {
            let t = Texture2D::from_fn(w, h, |st| {
                crate::procedural::checkerboard(
                    st,
                    checks,
                    Vec4::ONE,
                    Vec4::new(0.0, 0.0, 0.0, 1.0),
                )
            })
            .unwrap();
            let mean = t.mean();
            let samplers = [
                Sampler {
                    mip: MipFilter::Nearest,
                    ..Sampler::nearest()
                },
                Sampler::trilinear(),
                Sampler::anisotropic(16),
                Sampler::ewa(8.0),
            ];
            for s in samplers {
                for k in 0..10 {
                    let st = Vec2::new(k as f32 * 0.173, k as f32 * 0.311);
                    let d = 2f32.powi(k % 3) * 8.0;
                    let v = t.sample(&s, st, Vec2::new(d, 0.1), Vec2::new(-0.2, d * 0.5));
                    assert!(
                        (v - mean).abs().max_element() < 1.0 / 255.0,
                        "{s:?} {v} vs {mean}"
                    );
                }
            }
        }
    }

    #[test]
    fn texture_checker_intermediate_minification_converges_to_mean() {
        // Below λ = q the levels are not the mean by construction: a level-k texel averages a
        // box of about 2^k texels of checks that do not align with it (periods 5.07 and
        // 4.9 × 3.3 texels here). The checker is ½ + 2·c(x)·c(y) with c a ±½ square wave,
        // whose integral over any interval is at most a quarter period, so a B × B box (B in
        // texels) deviates from the mean by at most 2(p_x/4)(p_y/4)/B². At λ = q − 3 the
        // boxes are B = 64 (512²) and ≈ 33 (300×200): bounds 7.8e-4 and 1.8e-3, below 1/255;
        // at q − 4 on 300×200 (B ≈ 16.7) the bound is 7.3e-3, beyond 1/255 (measured 7.9e-3,
        // the odd-size filter's weights are not exactly a box), so λ stops at q − 3. Every
        // filter blends such texels with convex weights, so each lookup is within 1/255 of
        // the mean. Measured worst over the three filters: 1.2e-7 at q − 1, 1.9e-4 at q − 2,
        // 8.6e-4 at q − 3.
        for (w, h, checks) in [(512usize, 512usize, 101u32), (300, 200, 61)] {
            let t = Texture2D::from_fn(w, h, |st| {
                crate::procedural::checkerboard(
                    st,
                    checks,
                    Vec4::ONE,
                    Vec4::new(0.0, 0.0, 0.0, 1.0),
                )
            })
            .unwrap();
            let mean = t.mean();
            let q = t.level_count() as i32 - 1;
            for back in 1..=3 {
                let lambda = (q - back) as f32 + 0.37;
                // Texel-space footprint 2^λ: isotropic for trilinear, 4:1 for the probes (their
                // λ is log2(P_max/N) = log2(4·2^λ/4)), and a minor axis of 2^λ for EWA.
                let iso = 2f32.powf(lambda);
                let cases = [
                    (Sampler::trilinear(), Vec2::new(iso / w as f32, 0.0)),
                    (
                        Sampler::anisotropic(16),
                        Vec2::new(4.0 * iso / w as f32, 0.0),
                    ),
                    (Sampler::ewa(8.0), Vec2::new(2.0 * iso / w as f32, 0.0)),
                ];
                for (s, dx) in cases {
                    let dy = Vec2::new(0.0, iso / h as f32);
                    for k in 0..200 {
                        let st = Vec2::new(
                            (k as f32 * 0.618_034).fract(),
                            (k as f32 * 0.414_214).fract(),
                        );
                        let v = t.sample(&s, st, dx, dy);
                        let err = (v - mean).abs().max_element();
                        assert!(
                            err < 1.0 / 255.0,
                            "{w}×{h} λ = {lambda} {s:?}: {v} vs {mean}"
                        );
                    }
                }
                let v = t.sample_lod(&Sampler::trilinear(), Vec2::new(0.3, 0.6), lambda);
                assert!(
                    (v - mean).abs().max_element() < 1.0 / 255.0,
                    "textureLod {v}"
                );
            }
        }
    }

    #[test]
    fn texture_lod_bias_and_clamps_shift_levels() {
        // Distinct levels: a fine checker (level 0) averages to grey from level 4 on, so any
        // λ change below 4 is visible. The bias adds to λ; min/max clamp it (GL eq. 8.6).
        let t = crate::procedural::checkerboard_texture(64, 32, Vec4::ONE, Vec4::ZERO).unwrap();
        let st = Vec2::new(0.3, 0.7);
        let plain = Sampler::trilinear();
        let biased = Sampler {
            lod: crate::lod::LodParams {
                bias: 1.5,
                ..Default::default()
            },
            ..plain
        };
        assert_eq!(
            t.sample_lod(&biased, st, 0.25),
            t.sample_lod(&plain, st, 1.75)
        );
        let clamped = Sampler {
            lod: crate::lod::LodParams {
                bias: 0.0,
                min_lod: 0.5,
                max_lod: 1.25,
            },
            ..plain
        };
        assert_eq!(
            t.sample_lod(&clamped, st, -3.0),
            t.sample_lod(&plain, st, 0.5)
        );
        assert_eq!(
            t.sample_lod(&clamped, st, 9.0),
            t.sample_lod(&plain, st, 1.25)
        );
        assert_ne!(
            t.sample_lod(&plain, st, 0.5),
            t.sample_lod(&plain, st, 1.25)
        );
    }

    #[test]
    fn texture_is_send_and_sync() {
        // Shared read-only between render threads; the lazy pyramid is a OnceLock.
        fn check<T: Send + Sync>() {}
        check::<Texture2D>();
        check::<crate::cube::CubeMap>();
    }

    #[test]
    fn texture_ewa_with_max_lod_clamp_stays_bounded() {
        // max_lod = 0 forces a 4096-texel-wide ellipse onto level 0: the guard falls back to
        // trilinear instead of summing ~10^7 texels; the result is still a texel average.
        let t = crate::procedural::checkerboard_texture(256, 16, Vec4::ONE, Vec4::ZERO).unwrap();
        let s = Sampler {
            lod: crate::lod::LodParams {
                max_lod: 0.0,
                ..Default::default()
            },
            ..Sampler::ewa(8.0)
        };
        let v = t.sample(
            &s,
            Vec2::splat(0.5),
            Vec2::new(16.0, 0.0),
            Vec2::new(0.0, 16.0),
        );
        // λ = 0 is magnification for this sampler: the fallback is level-0 bilinear exactly.
        let expect = t.sample_level(&s, Vec2::splat(0.5), 0, Filter::Linear);
        assert_eq!(v, expect);
    }

    #[test]
    fn texture_anisotropy_clamped_and_degenerate_footprint_bounded() {
        // `max = u32::MAX` used to overflow `n + 1` (a debug panic; 4e9 probes in release).
        // The clamp makes it exactly the 64-probe lookup, which for this degenerate footprint
        // (dy = 0, P_min = 0) is the extension's limit: N = 64 probes spread over the major
        // axis at λ = log2(P_max/N) = log2(32/64) = −1, i.e. level-0 bilinear at each probe.
        let t = crate::procedural::checkerboard_texture(64, 8, Vec4::ONE, Vec4::ZERO).unwrap();
        assert_eq!(
            Sampler::anisotropic(u32::MAX).anisotropy,
            Anisotropy::Probes { max: 64 }
        );
        let raw = Sampler {
            anisotropy: Anisotropy::Probes { max: u32::MAX },
            ..Sampler::trilinear()
        };
        let (st, dx) = (Vec2::splat(0.5), Vec2::new(0.5, 0.0));
        let v = t.sample(&raw, st, dx, Vec2::ZERO);
        let mut expect = Vec4::ZERO;
        for k in 1..=64 {
            let probe = st + dx * (k as f32 / 65.0 - 0.5);
            expect += t.sample_level(&raw, probe, 0, Filter::Linear);
        }
        expect *= 1.0 / 64.0;
        // Same terms in the same order: only the final product may round differently.
        assert!((v - expect).abs().max_element() < 1e-6, "{v} vs {expect}");
        assert_eq!(v, t.sample(&Sampler::anisotropic(64), st, dx, Vec2::ZERO));
        // EWA's eccentricity bound is clamped the same way, NaN reading as 1.
        for (max, used) in [
            (f32::INFINITY, 64.0),
            (f32::NAN, 1.0),
            (0.0, 1.0),
            (8.0, 8.0),
        ] {
            let Anisotropy::Ewa { max: m, .. } = Sampler::ewa(max).anisotropy else {
                panic!("not EWA");
            };
            assert_eq!(m, used, "ewa({max})");
        }
    }

    #[test]
    fn texture_ewa_infinite_lod_reads_last_level() {
        // min_lod = max_lod = ∞ used to overflow the level index (`il + 1` with il = u32::MAX):
        // a debug panic, NaN in release. At λ ≥ q pbrt returns the last level's texel.
        let t = crate::procedural::checkerboard_texture(64, 8, Vec4::ONE, Vec4::ZERO).unwrap();
        let q = t.level_count() as u32 - 1;
        let last = t.fetch(q, 0, 0).unwrap();
        for (lo, hi) in [
            (f32::INFINITY, f32::INFINITY),
            (7.5, 1e30),
            (f32::NAN, f32::INFINITY),
        ] {
            let s = Sampler {
                lod: crate::lod::LodParams {
                    bias: 0.0,
                    min_lod: lo,
                    max_lod: hi,
                },
                ..Sampler::ewa(8.0)
            };
            let v = t.sample(
                &s,
                Vec2::splat(0.5),
                Vec2::new(0.01, 0.0),
                Vec2::new(0.0, 0.01),
            );
            // A NaN min_lod is ignored (GL leaves it undefined): λ = log2(0.64) clamped to 0,
            // the base level, a finite texel average.
            if lo.is_nan() {
                assert!(v.is_finite() && v.min_element() >= 0.0, "{v}");
            } else {
                assert_eq!(v, last, "[{lo}, {hi}]");
            }
        }
        // −∞ clamps read the base level (λ is clamped to ≥ 0 before the level choice).
        let s = Sampler {
            lod: crate::lod::LodParams {
                bias: 0.0,
                min_lod: f32::NEG_INFINITY,
                max_lod: f32::NEG_INFINITY,
            },
            ..Sampler::ewa(8.0)
        };
        let v = t.sample(
            &s,
            Vec2::splat(0.3),
            Vec2::new(0.1, 0.0),
            Vec2::new(0.0, 0.1),
        );
        assert!(v.is_finite(), "{v}");
    }

    #[test]
    fn texture_nan_coordinates_read_as_zero() {
        // Every filter maps a NaN coordinate to 0 (nearest always did, through floor_index;
        // the others returned NaN colours).
        let t = ramp();
        let samplers = [
            Sampler::nearest(),
            Sampler::bilinear(),
            Sampler::trilinear(),
            Sampler::anisotropic(8),
            Sampler::ewa(8.0),
        ];
        let (dx, dy) = (Vec2::new(0.6, 0.0), Vec2::new(0.0, 0.3));
        for s in samplers {
            for (st, zeroed) in [
                (Vec2::new(f32::NAN, 0.3), Vec2::new(0.0, 0.3)),
                (Vec2::new(0.7, f32::NAN), Vec2::new(0.7, 0.0)),
                (Vec2::NAN, Vec2::ZERO),
            ] {
                let v = t.sample(&s, st, dx, dy);
                assert!(v.is_finite(), "{s:?} at {st}: {v}");
                assert_eq!(v, t.sample(&s, zeroed, dx, dy), "{s:?} at {st}");
                assert_eq!(t.sample_lod(&s, st, 0.7), t.sample_lod(&s, zeroed, 0.7));
                assert_eq!(
                    t.sample_level(&s, st, 1, Filter::Linear),
                    t.sample_level(&s, zeroed, 1, Filter::Linear)
                );
            }
        }
    }

    #[test]
    fn texture_rejects_sizes_beyond_max_texels() {
        // `4·w·h` used to be computed before the size check (a debug overflow panic), and two
        // sides of 2^24 passed the check and asked the allocator for 4.5 PB. Both are now
        // TooLarge before anything is multiplied or allocated.
        let too_large =
            |r: Result<Texture2D, TextureError>| matches!(r, Err(TextureError::TooLarge { .. }));
        assert!(too_large(Texture2D::from_rgba_flat(usize::MAX / 2, 3, &[])));
        assert!(too_large(Texture2D::from_rgba_flat(
            usize::MAX,
            usize::MAX,
            &[]
        )));
        assert!(too_large(Texture2D::from_fn(MAX_SIDE, MAX_SIDE, |_| {
            Vec4::ONE
        })));
        // 2^16 × 2^16 = 2^32 texels: each side is allowed, the product is not.
        assert!(too_large(Texture2D::from_fn_r(1 << 16, 1 << 16, |_| 0.0)));
        assert!(too_large(Texture2D::from_r(1 << 16, 1 << 16, Vec::new())));
        // At the limit the size passes and the (empty) buffer is what is wrong.
        assert!(matches!(
            Texture2D::from_r(1 << 16, 1 << 15, Vec::new()),
            Err(TextureError::ChannelCount { .. })
        ));
    }
}
