//! Wrap modes: what texel an out-of-range integer texel coordinate reads.
//!
//! The functions are the integer ones of OpenGL 4.6 §8.14.2 (Table 8.20), applied to the
//! texel index *after* `⌊u⌋` (nearest) or `⌊u − ½⌋` and `+1` (linear), exactly as the spec
//! orders them. That order matters: with repeat, the two texels of a bilinear lookup at the
//! right edge are `size − 1` and `0` (tiling, the course's "tiled texture map"); with
//! clamp-to-edge both are `size − 1`.

/// How texel coordinates outside `[0, size)` are resolved.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum WrapMode {
    /// `GL_REPEAT`: `i mod size` (tiling).
    #[default]
    Repeat,
    /// `GL_MIRRORED_REPEAT`: `(size − 1) − mirror((i mod 2·size) − size)`.
    MirroredRepeat,
    /// `GL_CLAMP_TO_EDGE`: `clamp(i, 0, size − 1)`.
    ClampToEdge,
    /// `GL_CLAMP_TO_BORDER`: indices outside `[0, size)` read the sampler's border colour.
    ClampToBorder,
}

/// GL's `mirror(a)`: `a` for `a ≥ 0`, `−(1 + a)` otherwise.
#[inline]
fn mirror(a: i32) -> i32 {
    if a >= 0 { a } else { -(1 + a) }
}

/// Resolves texel index `i` for a level of `size` texels; `None` means "the border colour".
///
/// `size` must be at least 1 (textures reject zero sizes at construction).
#[inline]
pub fn wrap_index(mode: WrapMode, i: i32, size: i32) -> Option<i32> {
    debug_assert!(size >= 1);
    match mode {
        // In-range indices (the common case) skip the integer division.
        WrapMode::Repeat if (0..size).contains(&i) => Some(i),
        // Power-of-two sizes: two's complement makes `i & (size − 1)` the Euclidean remainder
        // for every i, without the ~25-cycle integer division.
        WrapMode::Repeat if size & (size - 1) == 0 => Some(i & (size - 1)),
        WrapMode::Repeat => Some(i.rem_euclid(size)),
        WrapMode::MirroredRepeat => {
            // 2·size cannot overflow: sizes are at most 2^24.
            Some((size - 1) - mirror(i.rem_euclid(2 * size) - size))
        }
        WrapMode::ClampToEdge => Some(i.clamp(0, size - 1)),
        WrapMode::ClampToBorder => (0..size).contains(&i).then_some(i),
    }
}

/// `⌊x⌋` as a texel index, saturating far outside the range any texture uses (NaN → 0), so
/// that wild coordinates never overflow the `+1` of a bilinear footprint.
///
/// Written with a truncating conversion instead of `f32::floor`, which on baseline x86-64
/// (no SSE4.1 `roundss`) is a libm call: measured 20 → 14 ns per level-0 nearest lookup.
#[inline]
pub(crate) fn floor_index(x: f32) -> i32 {
    // ±2^30 leaves room for `i + 1` and for `2·size` arithmetic in every wrap mode; NaN
    // passes the clamp and converts to 0.
    const LIM: f32 = (1u32 << 30) as f32;
    let c = x.clamp(-LIM, LIM);
    let i = c as i32;
    if (i as f32) > c { i - 1 } else { i }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_repeat_tiles() {
        let got: Vec<_> = (-5..9)
            .map(|i| wrap_index(WrapMode::Repeat, i, 4).unwrap())
            .collect();
        assert_eq!(got, vec![3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0]);
    }

    #[test]
    fn wrap_mirrored_repeat_reflects_with_edge_texel_doubled() {
        // GL's mirrored repeat repeats the edge texel: ... 1 0 | 0 1 2 3 | 3 2 1 0 | 0 ...
        let got: Vec<_> = (-5..13)
            .map(|i| wrap_index(WrapMode::MirroredRepeat, i, 4).unwrap())
            .collect();
        assert_eq!(
            got,
            vec![3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0, 1, 2, 3, 3]
        );
    }

    #[test]
    fn wrap_clamp_to_edge_and_border() {
        let edge: Vec<_> = (-2..6)
            .map(|i| wrap_index(WrapMode::ClampToEdge, i, 4).unwrap())
            .collect();
        assert_eq!(edge, vec![0, 0, 0, 1, 2, 3, 3, 3]);
        let border: Vec<_> = (-2..6)
            .map(|i| wrap_index(WrapMode::ClampToBorder, i, 4))
            .collect();
        assert_eq!(
            border,
            vec![None, None, Some(0), Some(1), Some(2), Some(3), None, None]
        );
    }

    #[test]
    fn wrap_size_one_and_extreme_indices() {
        for mode in [
            WrapMode::Repeat,
            WrapMode::MirroredRepeat,
            WrapMode::ClampToEdge,
        ] {
            for i in [i32::MIN / 4, -1, 0, 1, 1 << 30] {
                assert_eq!(wrap_index(mode, i, 1), Some(0), "{mode:?} {i}");
            }
        }
        assert_eq!(floor_index(f32::NAN), 0);
        assert_eq!(floor_index(1e30), 1 << 30);
        assert_eq!(floor_index(-1e30), -(1 << 30));
        assert_eq!(floor_index(-0.5), -1);
        for x in [
            -3.0f32,
            -2.5,
            -1e-30,
            -0.0,
            0.0,
            0.99,
            1.0,
            7.5,
            1e7 + 1.0,
            -1e7 - 1.0,
        ] {
            assert_eq!(floor_index(x), x.floor() as i32, "{x}");
        }
    }
}
