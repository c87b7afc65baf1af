//! Blending: the OpenGL blend equation `Out = f(S·s, D·d)` with separate colour and alpha
//! equations and factors ("QUELS MÉLANGES PEUT-ON FAIRE?").
//!
//! The course's over operator is `f₁ = f₂ = ADD`, `s₁ = S.α`, `d₁ = 1 − S.α`, `s₂ = 1`,
//! `d₂ = 0`: `Out.rgb = (1 − S.α)·D.rgb + S.α·S.rgb`, `Out.α = S.α` ([`BlendState::over`]).
//!
//! Float targets blend in f32 ([`BlendState::blend`]); unorm8 targets in exact fixed point on
//! the 8-bit codes ([`BlendState::blend_unorm8`], one rounding per channel, what the OpenGL
//! specification's fixed-point model defines and what an 8-bit GPU blender computes).

use glam::Vec4;

/// The blend equation (`glBlendEquationSeparate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlendEquation {
    /// `S·s + D·d`.
    Add,
    /// `S·s − D·d`.
    Subtract,
    /// `D·d − S·s`.
    ReverseSubtract,
    /// `min(S, D)` (factors ignored, as in OpenGL).
    Min,
    /// `max(S, D)` (factors ignored).
    Max,
}

/// A blend factor (`glBlendFuncSeparate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlendFactor {
    /// 0.
    Zero,
    /// 1.
    One,
    /// The source colour (per channel).
    SrcColor,
    /// 1 − source colour.
    OneMinusSrcColor,
    /// The destination colour.
    DstColor,
    /// 1 − destination colour.
    OneMinusDstColor,
    /// Source alpha.
    SrcAlpha,
    /// 1 − source alpha.
    OneMinusSrcAlpha,
    /// Destination alpha.
    DstAlpha,
    /// 1 − destination alpha.
    OneMinusDstAlpha,
    /// The constant colour.
    ConstantColor,
    /// 1 − constant colour.
    OneMinusConstantColor,
    /// The constant's alpha.
    ConstantAlpha,
    /// 1 − the constant's alpha.
    OneMinusConstantAlpha,
    /// `min(S.α, 1 − D.α)` for colour, 1 for alpha.
    SrcAlphaSaturate,
}

impl BlendEquation {
    /// Every equation.
    pub const ALL: [BlendEquation; 5] = [
        BlendEquation::Add,
        BlendEquation::Subtract,
        BlendEquation::ReverseSubtract,
        BlendEquation::Min,
        BlendEquation::Max,
    ];
}

impl BlendFactor {
    /// Every factor, in declaration order.
    pub const ALL: [BlendFactor; 15] = {
        use BlendFactor::*;
        [
            Zero,
            One,
            SrcColor,
            OneMinusSrcColor,
            DstColor,
            OneMinusDstColor,
            SrcAlpha,
            OneMinusSrcAlpha,
            DstAlpha,
            OneMinusDstAlpha,
            ConstantColor,
            OneMinusConstantColor,
            ConstantAlpha,
            OneMinusConstantAlpha,
            SrcAlphaSaturate,
        ]
    };
}

/// A complete blend state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlendState {
    /// Equation of the colour channels.
    pub color_equation: BlendEquation,
    /// Equation of alpha.
    pub alpha_equation: BlendEquation,
    /// Source factor of colour (`s₁`).
    pub src_color: BlendFactor,
    /// Destination factor of colour (`d₁`).
    pub dst_color: BlendFactor,
    /// Source factor of alpha (`s₂`).
    pub src_alpha: BlendFactor,
    /// Destination factor of alpha (`d₂`).
    pub dst_alpha: BlendFactor,
    /// The constant colour (`glBlendColor`).
    pub constant: Vec4,
}

impl BlendState {
    /// The course's over operator (see the module doc).
    pub fn over() -> Self {
        BlendState {
            color_equation: BlendEquation::Add,
            alpha_equation: BlendEquation::Add,
            src_color: BlendFactor::SrcAlpha,
            dst_color: BlendFactor::OneMinusSrcAlpha,
            src_alpha: BlendFactor::One,
            dst_alpha: BlendFactor::Zero,
            constant: Vec4::ZERO,
        }
    }

    /// Additive blending `S + D` (the coverage-count state of the fill-rule tests).
    pub fn additive() -> Self {
        BlendState {
            color_equation: BlendEquation::Add,
            alpha_equation: BlendEquation::Add,
            src_color: BlendFactor::One,
            dst_color: BlendFactor::One,
            src_alpha: BlendFactor::One,
            dst_alpha: BlendFactor::One,
            constant: Vec4::ZERO,
        }
    }

    /// Whether this is the over operator's state (any constant).
    #[inline]
    pub fn is_over(&self) -> bool {
        let o = BlendState::over();
        self.color_equation == o.color_equation
            && self.alpha_equation == o.alpha_equation
            && self.src_color == o.src_color
            && self.dst_color == o.dst_color
            && self.src_alpha == o.src_alpha
            && self.dst_alpha == o.dst_alpha
    }

    /// Whether an opaque source (`S.α = 1`) makes the result exactly `S` (for finite `D`), so
    /// that blending can be skipped: both equations ADD, source factors in {ONE, SRC_ALPHA},
    /// destination factors in {ZERO, ONE_MINUS_SRC_ALPHA}.
    pub fn opaque_passes_source(&self) -> bool {
        use BlendFactor::*;
        let s_ok = |f| matches!(f, One | SrcAlpha);
        let d_ok = |f| matches!(f, Zero | OneMinusSrcAlpha);
        self.color_equation == BlendEquation::Add
            && self.alpha_equation == BlendEquation::Add
            && s_ok(self.src_color)
            && s_ok(self.src_alpha)
            && d_ok(self.dst_color)
            && d_ok(self.dst_alpha)
    }

    /// The blended value of source `s` over destination `d`.
    #[inline]
    pub fn blend(&self, s: Vec4, d: Vec4) -> Vec4 {
        if self.is_over() {
            return blend_over(s, d);
        }
        let c = self.constant;
        let rgb_factor = |f: BlendFactor| -> Vec4 {
            match f {
                BlendFactor::Zero => Vec4::ZERO,
                BlendFactor::One => Vec4::ONE,
                BlendFactor::SrcColor => s,
                BlendFactor::OneMinusSrcColor => Vec4::ONE - s,
                BlendFactor::DstColor => d,
                BlendFactor::OneMinusDstColor => Vec4::ONE - d,
                BlendFactor::SrcAlpha => Vec4::splat(s.w),
                BlendFactor::OneMinusSrcAlpha => Vec4::splat(1.0 - s.w),
                BlendFactor::DstAlpha => Vec4::splat(d.w),
                BlendFactor::OneMinusDstAlpha => Vec4::splat(1.0 - d.w),
                BlendFactor::ConstantColor => c,
                BlendFactor::OneMinusConstantColor => Vec4::ONE - c,
                BlendFactor::ConstantAlpha => Vec4::splat(c.w),
                BlendFactor::OneMinusConstantAlpha => Vec4::splat(1.0 - c.w),
                BlendFactor::SrcAlphaSaturate => {
                    let f = fmin(s.w, 1.0 - d.w);
                    Vec4::new(f, f, f, 1.0)
                }
            }
        };
        let eq = |e: BlendEquation, sf: Vec4, df: Vec4| -> Vec4 {
            match e {
                BlendEquation::Add => s * sf + d * df,
                BlendEquation::Subtract => s * sf - d * df,
                BlendEquation::ReverseSubtract => d * df - s * sf,
                BlendEquation::Min => Vec4::from_array(std::array::from_fn(|i| fmin(s[i], d[i]))),
                BlendEquation::Max => Vec4::from_array(std::array::from_fn(|i| fmax(s[i], d[i]))),
            }
        };
        let rgb = eq(
            self.color_equation,
            rgb_factor(self.src_color),
            rgb_factor(self.dst_color),
        );
        let a = eq(
            self.alpha_equation,
            rgb_factor(self.src_alpha),
            rgb_factor(self.dst_alpha),
        );
        Vec4::new(rgb.x, rgb.y, rgb.z, a.w)
    }
}

impl BlendState {
    /// The blend of an 8-bit unorm target, in fixed point (OpenGL 4.6 §17.3.6.1: the
    /// destination, source and constant components of a fixed-point buffer are "taken to be
    /// fixed-point values", and the computation runs "as if carried out in floating point" with
    /// at least the buffer's precision). `s`, `d` and the constant are codes `k/255`; every
    /// factor is then a code too, the equation's value `x/255²` is computed exactly in integers
    /// and rounded once to the nearest code ([`div255_round`]; no ties, 255 being odd), clamped
    /// to [0, 1].
    pub fn blend_unorm8(&self, s: [u8; 4], d: [u8; 4]) -> [u8; 4] {
        if self.is_over() {
            return u32::to_le_bytes(over_unorm8(u32::from_le_bytes(s), u32::from_le_bytes(d)));
        }
        let k = crate::color::ColorFormat::Rgba8Unorm.encode8(self.constant);
        let (s32, d32, k32) = (s.map(u32::from), d.map(u32::from), k.map(u32::from));
        let factor = |f: BlendFactor, ch: usize| -> u32 {
            let (sa, da, ka) = (s32[3], d32[3], k32[3]);
            match f {
                BlendFactor::Zero => 0,
                BlendFactor::One => 255,
                BlendFactor::SrcColor => s32[ch],
                BlendFactor::OneMinusSrcColor => 255 - s32[ch],
                BlendFactor::DstColor => d32[ch],
                BlendFactor::OneMinusDstColor => 255 - d32[ch],
                BlendFactor::SrcAlpha => sa,
                BlendFactor::OneMinusSrcAlpha => 255 - sa,
                BlendFactor::DstAlpha => da,
                BlendFactor::OneMinusDstAlpha => 255 - da,
                BlendFactor::ConstantColor => k32[ch],
                BlendFactor::OneMinusConstantColor => 255 - k32[ch],
                BlendFactor::ConstantAlpha => ka,
                BlendFactor::OneMinusConstantAlpha => 255 - ka,
                BlendFactor::SrcAlphaSaturate if ch < 3 => sa.min(255 - da),
                BlendFactor::SrcAlphaSaturate => 255,
            }
        };
        let mut out = [0u8; 4];
        for ch in 0..4 {
            let (e, sf, df) = if ch < 3 {
                (self.color_equation, self.src_color, self.dst_color)
            } else {
                (self.alpha_equation, self.src_alpha, self.dst_alpha)
            };
            let (sv, dv) = (s32[ch] * factor(sf, ch), d32[ch] * factor(df, ch));
            let x = match e {
                BlendEquation::Add => (sv + dv).min(255 * 255),
                BlendEquation::Subtract => sv.saturating_sub(dv),
                BlendEquation::ReverseSubtract => dv.saturating_sub(sv),
                BlendEquation::Min => 255 * s32[ch].min(d32[ch]),
                BlendEquation::Max => 255 * s32[ch].max(d32[ch]),
            };
            out[ch] = div255_round(x) as u8;
        }
        out
    }
}

/// `round(x / 255)` for `0 ≤ x ≤ 255²`, exactly (a test checks every `x`): with
/// `y = x + 128`, `(y + ⌊y/256⌋) / 256` is the classic division-free form. No value is a
/// tie, 255 being odd.
#[inline(always)]
pub fn div255_round(x: u32) -> u32 {
    let y = x + 128;
    (y + (y >> 8)) >> 8
}

/// The over operator on packed unorm8 RGBA (R in the low byte), in fixed point:
/// `round((S·S.α + D·(255 − S.α)) / 255)` per colour channel, `S.α` for alpha — what
/// [`BlendState::blend_unorm8`] computes for [`BlendState::over`].
#[inline(always)]
pub fn over_unorm8(s: u32, d: u32) -> u32 {
    let a = s >> 24;
    let mut out = s & 0xFF00_0000;
    for ch in 0..3 {
        let (sc, dc) = ((s >> (8 * ch)) & 255, (d >> (8 * ch)) & 255);
        out |= div255_round(sc * a + dc * (255 - a)) << (8 * ch);
    }
    out
}

/// [`over_unorm8`] of 16 packed pixels (a block whose source colours differ).
#[inline(always)]
pub fn over_unorm8_16(s: &[u32; 16], d: &[u32; 16]) -> [u32; 16] {
    std::array::from_fn(|t| over_unorm8(s[t], d[t]))
}

/// `min` as one comparison (`a < b ? a : b`): defined for NaN operands alike on every target
/// (what SIMD `min` instructions compute).
#[inline]
#[allow(clippy::float_cmp)]
fn fmin(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// `max` as one comparison (`a > b ? a : b`).
#[inline]
fn fmax(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// The over operator, `S.α·S + (1 − S.α)·D` for colour and `S.α` for alpha, with the same
/// operations as [`BlendState::blend`]'s general path (so the same bits).
#[inline]
pub fn blend_over(s: Vec4, d: Vec4) -> Vec4 {
    let rgb = s * Vec4::splat(s.w) + d * Vec4::splat(1.0 - s.w);
    let a = s * Vec4::ONE + d * Vec4::ZERO;
    Vec4::new(rgb.x, rgb.y, rgb.z, a.w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn div255_identity_holds_for_every_u16() {
        // The lanes' `pmulhuw` form of `div255_round`'s last step: with `y = 256h + l`, both
        // sides are `h` plus 1 exactly when `l + h ≥ 256`.
        for y in 0..=u32::from(u16::MAX) {
            assert_eq!((y + (y >> 8)) >> 8, (257 * y) >> 16, "{y}");
        }
    }

    #[test]
    fn div255_round_is_exact_for_every_product() {
        // Every value a blend of two codes can produce, against the f64 quotient (no ties:
        // x/255 = k + ½ would need 255 | 2x).
        for x in 0..=255 * 255u32 {
            assert_eq!(
                div255_round(x),
                (f64::from(x) / 255.0).round() as u32,
                "{x}"
            );
        }
    }

    /// The fixed-point blend's definition evaluated in f64 on the decoded codes (the spec's
    /// "as if in floating point"), rounded to the nearest code. The real value 255·r is
    /// x/255 for an integer x, at least 1/510 from any half, so f64 rounding (~1e-13 here)
    /// cannot move it across one.
    fn blend_unorm8_reference(st: &BlendState, s: [u8; 4], d: [u8; 4]) -> [u8; 4] {
        let f = |b: u8| f64::from(b) / 255.0;
        let (s, d) = (s.map(f), d.map(f));
        let k = crate::color::ColorFormat::Rgba8Unorm
            .encode8(st.constant)
            .map(f);
        let factor = |fc: BlendFactor, ch: usize| match fc {
            BlendFactor::Zero => 0.0,
            BlendFactor::One => 1.0,
            BlendFactor::SrcColor => s[ch],
            BlendFactor::OneMinusSrcColor => 1.0 - s[ch],
            BlendFactor::DstColor => d[ch],
            BlendFactor::OneMinusDstColor => 1.0 - d[ch],
            BlendFactor::SrcAlpha => s[3],
            BlendFactor::OneMinusSrcAlpha => 1.0 - s[3],
            BlendFactor::DstAlpha => d[3],
            BlendFactor::OneMinusDstAlpha => 1.0 - d[3],
            BlendFactor::ConstantColor => k[ch],
            BlendFactor::OneMinusConstantColor => 1.0 - k[ch],
            BlendFactor::ConstantAlpha => k[3],
            BlendFactor::OneMinusConstantAlpha => 1.0 - k[3],
            BlendFactor::SrcAlphaSaturate if ch < 3 => s[3].min(1.0 - d[3]),
            BlendFactor::SrcAlphaSaturate => 1.0,
        };
        std::array::from_fn(|ch| {
            let (e, sf, df) = if ch < 3 {
                (st.color_equation, st.src_color, st.dst_color)
            } else {
                (st.alpha_equation, st.src_alpha, st.dst_alpha)
            };
            let (sv, dv) = (s[ch] * factor(sf, ch), d[ch] * factor(df, ch));
            let r = match e {
                BlendEquation::Add => sv + dv,
                BlendEquation::Subtract => sv - dv,
                BlendEquation::ReverseSubtract => dv - sv,
                BlendEquation::Min => s[ch].min(d[ch]),
                BlendEquation::Max => s[ch].max(d[ch]),
            };
            (255.0 * r.clamp(0.0, 1.0)).round() as u8
        })
    }

    #[test]
    fn blend_unorm8_equals_f64_definition() {
        let (factors, equations) = (BlendFactor::ALL, BlendEquation::ALL);
        let mut r = infographe_math::random::SplitMix64::new(3);
        let mut byte = || (r.next_u64() % 256) as u8;
        // Every factor pair and equation, with the over state (its fast formula) among them.
        let mut states = vec![BlendState::over()];
        for (i, &e) in equations.iter().enumerate() {
            for &sf in &factors {
                for &df in &factors {
                    states.push(BlendState {
                        color_equation: e,
                        alpha_equation: equations[(i + 2) % 5],
                        src_color: sf,
                        dst_color: df,
                        src_alpha: df,
                        dst_alpha: sf,
                        constant: Vec4::new(0.3, 0.6, 0.9, 0.45),
                    });
                }
            }
        }
        for st in &states {
            for _ in 0..20 {
                let (s, d) = (
                    [byte(), byte(), byte(), byte()],
                    [byte(), byte(), byte(), byte()],
                );
                assert_eq!(
                    st.blend_unorm8(s, d),
                    blend_unorm8_reference(st, s, d),
                    "{st:?} {s:?} {d:?}"
                );
            }
        }
        // The over formula on every source alpha and colour byte against one destination set.
        let over = BlendState::over();
        for a in 0..=255u8 {
            for c in [0u8, 1, 127, 128, 254, 255] {
                let (s, d) = ([c, 255 - c, a, a], [200, 3, 77, 9]);
                assert_eq!(over.blend_unorm8(s, d), blend_unorm8_reference(&over, s, d));
            }
        }
    }

    #[test]
    fn over_unorm8_course_example() {
        // The course's example on an 8-bit target: S = (1, 1, 0) with α = 0.7 quantises to
        // α = 178 (255·0.7 = 178.4999…), D = (0, 0, 1): colour = (178, 178, 77), α = 178.
        let s = crate::color::ColorFormat::Rgba8Unorm.encode8(Vec4::new(1.0, 1.0, 0.0, 0.7));
        assert_eq!(s, [255, 255, 0, 178]);
        let o = BlendState::over().blend_unorm8(s, [0, 0, 255, 255]);
        assert_eq!(o, [178, 178, 77, 178]);
    }

    #[test]
    fn over_course_example() {
        // "(1 − 0.7)·(0,0,1) + 0.7·(1,1,0) = (0.7, 0.7, 0.3)", Out.α = S.α.
        let s = Vec4::new(1.0, 1.0, 0.0, 0.7);
        let d = Vec4::new(0.0, 0.0, 1.0, 1.0);
        let o = BlendState::over().blend(s, d);
        // Each channel is one product plus one product in f32: ≤ 1.5 ulp of 1 from the
        // decimal value 0.3 = 1 − 0.7 (itself rounded), so 2e-7 bounds it.
        for (got, want) in o.to_array().iter().zip([0.7f32, 0.7, 0.3, 0.7]) {
            assert!((got - want).abs() < 2e-7, "{o:?}");
        }
    }

    #[test]
    fn blend_equations_match_definitions() {
        let s = Vec4::new(0.25, 0.5, 0.75, 0.5);
        let d = Vec4::new(0.5, 0.25, 1.0, 0.75);
        let mut st = BlendState::additive();
        // Dyadic inputs make every product and sum exact: equality is exact.
        assert_eq!(st.blend(s, d), s + d);
        st.color_equation = BlendEquation::Subtract;
        st.alpha_equation = BlendEquation::Subtract;
        assert_eq!(st.blend(s, d), s - d);
        st.color_equation = BlendEquation::ReverseSubtract;
        st.alpha_equation = BlendEquation::ReverseSubtract;
        assert_eq!(st.blend(s, d), d - s);
        st.color_equation = BlendEquation::Min;
        st.alpha_equation = BlendEquation::Min;
        st.src_color = BlendFactor::Zero;
        assert_eq!(st.blend(s, d), s.min(d));
        st.color_equation = BlendEquation::Max;
        st.alpha_equation = BlendEquation::Max;
        assert_eq!(st.blend(s, d), s.max(d));
    }

    #[test]
    fn blend_factors_match_definitions() {
        let s = Vec4::new(0.25, 0.5, 0.75, 0.5);
        let d = Vec4::new(0.5, 0.25, 1.0, 0.75);
        let c = Vec4::new(0.125, 0.25, 0.5, 0.25);
        let one = Vec4::ONE;
        let cases = [
            (BlendFactor::Zero, Vec4::ZERO),
            (BlendFactor::One, one),
            (BlendFactor::SrcColor, s),
            (BlendFactor::OneMinusSrcColor, one - s),
            (BlendFactor::DstColor, d),
            (BlendFactor::OneMinusDstColor, one - d),
            (BlendFactor::SrcAlpha, Vec4::splat(s.w)),
            (BlendFactor::OneMinusSrcAlpha, Vec4::splat(1.0 - s.w)),
            (BlendFactor::DstAlpha, Vec4::splat(d.w)),
            (BlendFactor::OneMinusDstAlpha, Vec4::splat(1.0 - d.w)),
            (BlendFactor::ConstantColor, c),
            (BlendFactor::OneMinusConstantColor, one - c),
            (BlendFactor::ConstantAlpha, Vec4::splat(c.w)),
            (BlendFactor::OneMinusConstantAlpha, Vec4::splat(1.0 - c.w)),
            (
                BlendFactor::SrcAlphaSaturate,
                Vec4::new(0.25, 0.25, 0.25, 1.0),
            ),
        ];
        for (f, want) in cases {
            let st = BlendState {
                color_equation: BlendEquation::Add,
                alpha_equation: BlendEquation::Add,
                src_color: f,
                dst_color: BlendFactor::Zero,
                src_alpha: f,
                dst_alpha: BlendFactor::Zero,
                constant: c,
            };
            // Dyadic values: exact products.
            assert_eq!(st.blend(s, d), s * want, "{f:?}");
        }
    }

    #[test]
    fn over_fast_path_equals_general_formula() {
        // The general path with the over factors, written out, against `blend` (which takes
        // the fast path): bit-identical for random inputs.
        let mut z = 1u64;
        let mut r = || {
            z = crate::sample::splitmix64(z);
            (z >> 40) as f32 / (1u64 << 24) as f32
        };
        for _ in 0..1000 {
            let s = Vec4::new(r(), r(), r(), r());
            let d = Vec4::new(r(), r(), r(), r());
            let mut general = BlendState::over();
            // The general dispatch with equal factors: alpha's source factor ConstantAlpha with
            // a constant alpha of 1 instead of ONE, so `is_over` is false.
            general.src_alpha = BlendFactor::ConstantAlpha;
            general.constant = Vec4::ONE;
            assert_eq!(
                BlendState::over().blend(s, d).to_array().map(f32::to_bits),
                general.blend(s, d).to_array().map(f32::to_bits)
            );
        }
    }

    #[test]
    fn opaque_skip_is_exact() {
        let st = BlendState::over();
        assert!(st.opaque_passes_source());
        assert!(!BlendState::additive().opaque_passes_source());
        for (s, d) in [
            (Vec4::new(0.3, 0.9, 0.1, 1.0), Vec4::new(0.7, 0.2, 0.5, 0.4)),
            (
                Vec4::new(1e-3, 2.5, 0.0, 1.0),
                Vec4::new(7.0, 0.0, 1.0, 1.0),
            ),
        ] {
            assert_eq!(st.blend(s, d), s);
        }
    }
}
