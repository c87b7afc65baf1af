//! The mip pyramid: every level, base included, in **one contiguous allocation** (the course's
//! "stocker la pyramide entière comme un seul bloc de mémoire"), level `d` at a known offset.
//!
//! Level sizes follow OpenGL: `w_{d+1} = max(1, ⌊w_d/2⌋)`, down to 1×1, so there are
//! `q + 1 = ⌊log2 max(w, h)⌋ + 1` levels. Downsampling is the exact box filter of the level's
//! footprint, also for odd sizes: an odd row of `n = 2m + 1` texels shrinks to `m` texels each
//! covering `n/m` source texels, i.e. three taps with weights `(m − i)/n`, `m/n`, `(i + 1)/n`
//! (the polyphase box of Nvidia's "non-power-of-two mipmap creation"); even rows use the
//! two-tap average. Each source texel's weights over its outputs sum to `m/n` of the total, so
//! the level mean is preserved exactly (up to rounding) and a constant stays constant.

use crate::texel::{StoredTexel, Texel};

/// One level of a pyramid: size and a view of its texels (row-major, row 0 = `t` near 0).
#[derive(Clone, Copy, Debug)]
pub struct Level<'a, T> {
    /// Width in texels.
    pub width: usize,
    /// Height in texels.
    pub height: usize,
    /// `width × height` texels, row-major.
    pub texels: &'a [T],
}

impl<T: StoredTexel> Level<'_, T> {
    /// The decoded texel at column `i`, row `j` (both in range).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> T::Value {
        self.texels[j * self.width + i].decode()
    }
}

/// Size of level `d` of a `w×h` base.
#[inline]
pub fn level_size(w: usize, h: usize, d: u32) -> (usize, usize) {
    ((w >> d).max(1), (h >> d).max(1))
}

/// Index `q` of the last level of a `w×h` base (`⌊log2 max(w, h)⌋`).
#[inline]
pub fn last_level(w: usize, h: usize) -> u32 {
    usize::BITS - 1 - w.max(h).max(1).leading_zeros()
}

/// One level's size and place in its block, in the forms the fast lookups use (sizes as f32
/// for the texel-space scaling and as i32 for the wrap, so no per-lookup conversion).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LevelInfo {
    /// Width as f32 (exact: sides are at most 2^24).
    pub wf: f32,
    /// Height as f32.
    pub hf: f32,
    /// Width as i32.
    pub w: i32,
    /// Height as i32.
    pub h: i32,
    /// `1/width` (exact for the power-of-two sizes the repeat fast path uses).
    pub inv_wf: f32,
    /// `1/height`.
    pub inv_hf: f32,
    /// Offset of the level's first texel in its block.
    pub offset: usize,
}

impl LevelInfo {
    /// The info of a `w×h` level at `offset` (`w, h ≤ 2^24`).
    pub(crate) fn new(w: usize, h: usize, offset: usize) -> Self {
        Self {
            wf: w as f32,
            hf: h as f32,
            w: w as i32,
            h: h as i32,
            inv_wf: 1.0 / w as f32,
            inv_hf: 1.0 / h as f32,
            offset,
        }
    }
}

/// A whole mip pyramid in one block.
#[derive(Clone, Debug)]
pub struct MipChain<T> {
    data: Vec<T>,
    /// `(width, height, offset)` of each level in `data`.
    levels: Vec<(usize, usize, usize)>,
    /// The same, for the fast lookups.
    info: Vec<LevelInfo>,
    /// The `Fixed8` block kernel's constants of each level (made here once, not per block).
    lanes: Vec<crate::fast::LevelLanes>,
}

/// The box-filter taps of output texel `i` when a row of `n` texels shrinks to `max(1, n/2)`.
#[inline]
fn taps(n: usize, i: usize) -> ([usize; 3], [f32; 3], usize) {
    if n == 1 {
        ([0, 0, 0], [1.0, 0.0, 0.0], 1)
    } else if n % 2 == 0 {
        ([2 * i, 2 * i + 1, 0], [0.5, 0.5, 0.0], 2)
    } else {
        let m = (n / 2) as f32;
        let nf = n as f32;
        let fi = i as f32;
        (
            [2 * i, 2 * i + 1, 2 * i + 2],
            [(m - fi) / nf, m / nf, (fi + 1.0) / nf],
            3,
        )
    }
}

/// One downsampling step from `src` (`w×h`) into `dst` (`max(1,w/2) × max(1,h/2)`),
/// separably: rows first into `tmp`, then columns.
pub(crate) fn downsample<T: Texel>(src: &[T], w: usize, h: usize, dst: &mut [T], tmp: &mut Vec<T>) {
    let (w2, h2) = ((w / 2).max(1), (h / 2).max(1));
    tmp.clear();
    tmp.resize(w2 * h, T::ZERO);
    for j in 0..h {
        let row = &src[j * w..(j + 1) * w];
        for i in 0..w2 {
            let (idx, wt, k) = taps(w, i);
            let mut acc = T::ZERO;
            for t in 0..k {
                acc = acc + row[idx[t]] * wt[t];
            }
            tmp[j * w2 + i] = acc;
        }
    }
    for j in 0..h2 {
        let (idx, wt, k) = taps(h, j);
        let out = &mut dst[j * w2..(j + 1) * w2];
        for (i, o) in out.iter_mut().enumerate() {
            let mut acc = T::ZERO;
            for t in 0..k {
                acc = acc + tmp[idx[t] * w2 + i] * wt[t];
            }
            *o = acc;
        }
    }
}

impl<T: StoredTexel> MipChain<T> {
    /// Builds the whole pyramid of a `w×h` base (`w, h ≥ 1`, `base.len() == w·h`), each level
    /// by [`StoredTexel::downsample`] of the one above (8-bit levels from the 8-bit level
    /// above, as GL's `glGenerateMipmap` does in the texture's format).
    pub fn build(base: &[T], w: usize, h: usize) -> Self {
        debug_assert_eq!(base.len(), w * h);
        let q = last_level(w, h);
        let mut levels = Vec::with_capacity(q as usize + 1);
        let mut total = 0;
        for d in 0..=q {
            let (lw, lh) = level_size(w, h, d);
            levels.push((lw, lh, total));
            total += lw * lh;
        }
        // The one block: allocated once at its final size, then filled level by level.
        let mut data = Vec::with_capacity(total);
        data.extend_from_slice(base);
        data.resize(total, base[0]);
        for d in 1..levels.len() {
            let (pw, ph, po) = levels[d - 1];
            let (_, _, o) = levels[d];
            let (head, tail) = data.split_at_mut(o);
            let (lw, lh, _) = levels[d];
            T::downsample(&head[po..po + pw * ph], pw, ph, &mut tail[..lw * lh]);
        }
        let info: Vec<LevelInfo> = levels
            .iter()
            .map(|&(w, h, o)| LevelInfo::new(w, h, o))
            .collect();
        let lanes = crate::fast::level_lanes(&info);
        Self {
            data,
            levels,
            info,
            lanes,
        }
    }

    /// The block and every level's [`LevelInfo`] (at least one level).
    #[inline]
    pub(crate) fn parts(&self) -> (&[T], &[LevelInfo]) {
        (&self.data, &self.info)
    }

    /// The `Fixed8` kernel's constants of each level (as many as [`MipChain::parts`]' infos).
    #[inline]
    pub(crate) fn lanes(&self) -> &[crate::fast::LevelLanes] {
        &self.lanes
    }

    /// Number of levels (`q + 1`).
    pub fn len(&self) -> usize {
        self.levels.len()
    }

    /// Always false: a pyramid has at least its base level.
    pub fn is_empty(&self) -> bool {
        self.levels.is_empty()
    }

    /// Level `d`, clamped to the last level.
    #[inline]
    pub fn level(&self, d: u32) -> Level<'_, T> {
        let (w, h, o) = self.levels[(d as usize).min(self.levels.len() - 1)];
        Level {
            width: w,
            height: h,
            texels: &self.data[o..o + w * h],
        }
    }

    /// The same pyramid with every texel mapped by `f` (the 8-bit tests' decoded reference).
    #[cfg(test)]
    pub(crate) fn map<U>(&self, f: impl Fn(T) -> U) -> MipChain<U> {
        MipChain {
            data: self.data.iter().map(|&t| f(t)).collect(),
            levels: self.levels.clone(),
            info: self.info.clone(),
            lanes: self.lanes.clone(),
        }
    }

    /// The whole block (all levels, base first), for inspection and tests.
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mipchain_sizes_follow_gl_and_fill_one_block() {
        let base = vec![1.0f32; 37 * 10];
        let m = MipChain::build(&base, 37, 10);
        let sizes: Vec<_> = (0..m.len() as u32)
            .map(|d| (m.level(d).width, m.level(d).height))
            .collect();
        assert_eq!(
            sizes,
            vec![(37, 10), (18, 5), (9, 2), (4, 1), (2, 1), (1, 1)]
        );
        assert_eq!(
            m.as_slice().len(),
            sizes.iter().map(|(w, h)| w * h).sum::<usize>()
        );
        assert_eq!(last_level(37, 10), 5);
        assert_eq!(last_level(1, 1), 0);
        assert_eq!(last_level(4096, 4096), 12);
        // Consecutive levels are adjacent in the block.
        let l1 = m.level(1);
        assert_eq!(l1.texels.as_ptr(), m.as_slice()[370..].as_ptr());
    }

    #[test]
    fn mipchain_preserves_mean_for_odd_sizes() {
        // Odd widths use the 3-tap box: each level's mean equals the base mean. Tolerance:
        // each level sums ~n f32 products, error ≲ n·2^-24 relative per level; 1e-5 covers
        // 6 levels of a 37×23 ramp with values ≤ 1 (measured worst ≈ 1e-7).
        let (w, h) = (37usize, 23usize);
        let base: Vec<f32> = (0..w * h)
            .map(|k| ((k * 7919) % 101) as f32 / 100.0)
            .collect();
        let mean0 = base.iter().map(|&v| v as f64).sum::<f64>() / (w * h) as f64;
        let m = MipChain::build(&base, w, h);
        for d in 0..m.len() as u32 {
            let l = m.level(d);
            let mean = l.texels.iter().map(|&v| v as f64).sum::<f64>() / l.texels.len() as f64;
            assert!((mean - mean0).abs() < 1e-5, "level {d}: {mean} vs {mean0}");
        }
    }

    #[test]
    fn mipchain_constant_stays_constant() {
        // Weights of each output sum to 1 in f32 with error ≤ 3 roundings (~2e-7 relative).
        let base = vec![0.7f32; 45 * 33];
        let m = MipChain::build(&base, 45, 33);
        for &v in m.as_slice() {
            assert!((v - 0.7).abs() < 4e-7, "{v}");
        }
    }

    /// The code nearest to linear `v` in the channel's encoding, by brute force over all 256
    /// codes (the colour crate's f64 OETF for sRGB), an exact tie going to the even code
    /// (it happens: the box of codes 127 and 128 is exactly ½ = 127.5/255): the quantisation
    /// rule, independently.
    fn nearest_code(v: f32, srgb: bool) -> u8 {
        let target = if srgb {
            infographe_color::rgb::srgb_encode(v as f64) * 255.0
        } else {
            v as f64 * 255.0
        };
        (0..=255u8)
            .min_by(|&a, &b| {
                (a as f64 - target)
                    .abs()
                    .total_cmp(&(b as f64 - target).abs())
                    .then((a % 2).cmp(&(b % 2)))
            })
            .unwrap()
    }

    #[test]
    fn mipchain_rgba8_levels_quantise_the_box_of_the_level_above() {
        // An even-sized level shrinks by the two-tap box in both directions: the row sums
        // `t·½ + t'·½` first, then the column sum of those, in f32 (the f32 pyramid's exact
        // operations), then each channel is rounded to its nearest code. Level d + 1 of an
        // 8-bit pyramid must be that of the *decoded 8-bit* level d.
        use crate::texel::{Srgb8, StoredTexel, Unorm8};
        let (w, h) = (16usize, 8usize);
        let bytes: Vec<[u8; 4]> = (0..w * h)
            .map(|k| {
                let x = (k as u32).wrapping_mul(2_654_435_761).to_le_bytes();
                [x[0], x[1], x[2], x[3]]
            })
            .collect();
        fn check<T: StoredTexel<Value = glam::Vec4>>(chain: &MipChain<T>, srgb: bool) {
            for d in 0..chain.len() as u32 - 1 {
                let (a, b) = (chain.level(d), chain.level(d + 1));
                for j in 0..b.height {
                    for i in 0..b.width {
                        let (i2, j2) = (2 * i, 2 * j.min(a.height / 2));
                        let (x1, y1) = ((i2 + 1).min(a.width - 1), (j2 + 1).min(a.height - 1));
                        let (t00, t10) = (a.get(i2, j2), a.get(x1, j2));
                        let (t01, t11) = (a.get(i2, y1), a.get(x1, y1));
                        // Rows of one texel (the 1-row levels of 16×8) keep their single row.
                        let r0 = t00 * 0.5 + t10 * 0.5;
                        let r1 = t01 * 0.5 + t11 * 0.5;
                        let v = if a.height == 1 {
                            r0
                        } else {
                            r0 * 0.5 + r1 * 0.5
                        };
                        let got = b.get(i, j);
                        for c in 0..4 {
                            let code = nearest_code(v[c], srgb && c < 3);
                            let want = if srgb && c < 3 {
                                crate::texel::SRGB8_TO_LINEAR[code as usize]
                            } else {
                                crate::texel::unorm8_to_f32(code)
                            };
                            assert_eq!(got[c], want, "level {} ({i}, {j}) channel {c}", d + 1);
                        }
                    }
                }
            }
        }
        let unorm: Vec<Unorm8> = bytes.iter().map(|&b| Unorm8(b)).collect();
        check(&MipChain::build(&unorm, w, h), false);
        let srgb: Vec<Srgb8> = bytes.iter().map(|&b| Srgb8(b)).collect();
        check(&MipChain::build(&srgb, w, h), true);
        // A constant 8-bit texture stays the same code at every level (decode then quantise
        // is the identity on codes, and the box of equal values is that value).
        let flat = vec![Srgb8([200, 13, 77, 128]); 12 * 7];
        let m = MipChain::build(&flat, 12, 7);
        assert!(m.as_slice().iter().all(|&t| t == flat[0]));
    }

    #[test]
    fn taps_odd_weights_sum_to_one() {
        for n in [3usize, 5, 7, 101] {
            for i in 0..n / 2 {
                let (_, w, k) = taps(n, i);
                let s: f32 = w[..k].iter().sum();
                assert!((s - 1.0).abs() < 1e-6);
            }
        }
    }
}
