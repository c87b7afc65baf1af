//! Our fixed-point "over" on an RGBA8 target against Mesa llvmpipe's read-backs.
//!
//! The reference, `reference/llvmpipe_blend.bin`, was read back from llvmpipe (Mesa 22.3.6) by
//! `reference/llvmpipe_blend.py` (its docstring gives the command and the layout): 4096 random
//! source and destination pixels, blended with the course's over operator
//! (`glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE, ZERO)`) and with
//! `glBlendFunc(SRC_ALPHA, ONE_MINUS_SRC_ALPHA)`.
//!
//! What it shows. Ours is the exact rounding of the fixed-point definition, one rounding per
//! channel. llvmpipe rounds each of the two products separately, with the approximate
//! normalised multiply `(p + ⌊p/256⌋ + 128) / 256` (`p = x·y`), then adds: its bytes equal that
//! model on every channel, and differ from ours by at most one code (on 18% of the channels
//! here, measured).

use infographe_raster::{BlendEquation, BlendFactor, BlendState};

const DATA: &[u8] = include_bytes!("../reference/llvmpipe_blend.bin");

/// RGBA8 pixels in read-back order.
type Pixels = Vec<[u8; 4]>;

/// Source, destination and the two read-backs, pixel by pixel.
fn reference() -> (Pixels, Pixels, Pixels, Pixels) {
    assert_eq!(&DATA[..8], b"IGLPBLD1", "not a blend file");
    let w = u32::from_le_bytes(DATA[8..12].try_into().unwrap()) as usize;
    let h = u32::from_le_bytes(DATA[12..16].try_into().unwrap()) as usize;
    let n = w * h * 4;
    assert_eq!(DATA.len(), 16 + 4 * n);
    let plane = |k: usize| -> Pixels {
        DATA[16 + k * n..16 + (k + 1) * n]
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect()
    };
    (plane(0), plane(1), plane(2), plane(3))
}

/// llvmpipe's rule (the model its bytes follow): each product `x·y/255` by the approximate
/// normalised multiply, then a saturating add.
fn llvmpipe_model(s: u8, a: u8, d: u8) -> u8 {
    let mul = |x: u8, y: u8| {
        let p = u32::from(x) * u32::from(y);
        (p + (p >> 8) + 128) >> 8
    };
    (mul(s, a) + mul(d, 255 - a)).min(255) as u8
}

#[test]
fn over_is_exact_and_within_one_code_of_llvmpipe() {
    let (src, dst, over, func) = reference();
    // The glBlendFunc state: alpha blended like the colour.
    let blend_func = BlendState {
        src_alpha: BlendFactor::SrcAlpha,
        dst_alpha: BlendFactor::OneMinusSrcAlpha,
        ..BlendState::over()
    };
    assert_eq!(blend_func.alpha_equation, BlendEquation::Add);
    let (mut differ, mut channels) = (0, 0);
    for i in 0..src.len() {
        let (s, d) = (src[i], dst[i]);
        for (state, gl) in [(BlendState::over(), over[i]), (blend_func, func[i])] {
            let ours = state.blend_unorm8(s, d);
            let alpha_blended = state.dst_alpha == BlendFactor::OneMinusSrcAlpha;
            for c in 0..4 {
                channels += 1;
                // The real value of the blend of the codes, ×255.
                let real = if c < 3 || alpha_blended {
                    (f64::from(s[c]) * f64::from(s[3]) + f64::from(d[c]) * f64::from(255 - s[3]))
                        / 255.0
                } else {
                    f64::from(s[3])
                };
                assert!(
                    (f64::from(ours[c]) - real).abs() <= 0.5,
                    "{s:?} {d:?} channel {c}"
                );
                let model = if c < 3 || alpha_blended {
                    llvmpipe_model(s[c], s[3], d[c])
                } else {
                    s[3]
                };
                assert_eq!(gl[c], model, "llvmpipe's rule, {s:?} {d:?} channel {c}");
                assert!(gl[c].abs_diff(ours[c]) <= 1, "{s:?} {d:?} channel {c}");
                differ += usize::from(gl[c] != ours[c]);
            }
        }
    }
    // Measured: 2706 + 3346 of the 2 × 16 384 channels differ by one code; the reference is
    // meaningful only if some do (and the model check above then tells the two rules apart).
    assert!(
        differ > 1000 && differ < channels / 4,
        "{differ} of {channels}"
    );
}
