//! Blending: the OpenGL blend equation `Out = f(S·s, D·d)` with separate colour and alpha
//! equations and factors ("QUELS MÉLANGES PEUT-ON FAIRE?").
//!
//! The course's over operator is `f₁ = f₂ = ADD`, `s₁ = S.α`, `d₁ = 1 − S.α`, `s₂ = 1`,
//! `d₂ = 0`: `Out.rgb = (1 − S.α)·D.rgb + S.α·S.rgb`, `Out.α = S.α` ([`BlendState::over`]).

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
