//! Stress tests of the float toolkit (NUMERICS.md "Float toolkit"): Kahan's difference of
//! products with mixed signs, `M·M⁻¹` residuals with the condition number, rotation drift over
//! 1e6 compositions with and without re-orthonormalisation, and the f32-vs-f64 error of a long
//! composition.
//!
//! Seeded with the crate's own generator (`infographe_math::random::SplitMix64`, no `rand`), so
//! every run draws the same numbers; sized to run in a few seconds with the crate's optimised
//! test profile. Measured numbers are printed to stderr (`cargo test -p
//! infographe-math --test numerics -- --nocapture`) and the margins asserted are written next
//! to each assertion.

use infographe_math::affine::{
    InversePath, affine_inverse, inverse, orthogonality_error, orthonormalize_gram_schmidt,
    orthonormalize_polar, renormalize_quat,
};
use infographe_math::float::{difference_of_products, sum_of_products, ulp};
use infographe_math::glam::{DMat3, DMat4, Mat3, Mat4, Quat, Vec3};

use infographe_math::random::SplitMix64;

/// A random sign.
fn sign(rng: &mut SplitMix64) -> f32 {
    if rng.next_u64() & 1 == 0 { 1.0 } else { -1.0 }
}

/// Log-uniform magnitude 10^U(-8, 8) with a random sign, as f32.
fn log_uniform_f32(rng: &mut SplitMix64) -> f32 {
    sign(rng) * rng.log_uniform(-8.0, 8.0) as f32
}

/// The error of an f32 result against an (almost) exact f64 value, in ulps of the exact value
/// rounded to f32 (fractional, so "< 2 ulp" is a real-number statement).
fn error_ulps(result: f32, exact: f64) -> f64 {
    let e32 = exact as f32;
    if exact == 0.0 {
        return if result == 0.0 { 0.0 } else { f64::INFINITY };
    }
    (f64::from(result) - exact).abs() / f64::from(ulp(e32))
}

#[test]
fn difference_of_products_under_2_ulp_mixed_signs() {
    // 1e5 operand quadruples, log-uniform magnitudes 1e-8..1e8 with independent random signs
    // (pbrt's test never draws mixed signs). Half are drawn independently; half are
    // near-cancelling (c·d within a few ulps of a·b), where the naive form fails. The exact
    // value: with f32 inputs the products are exact in f64 (24 + 24 bits ≤ 53) and the
    // difference is rounded once, a relative error of 2⁻⁵³ — negligible against f32 ulps.
    // Bound: Kahan's algorithm has relative error ≤ 2u (Jeannerod, Louvet & Muller 2013), and
    // 2u·|x| < 2 ulp(x) for every f32 x, so "< 2 ulp" is the proven bound.
    let mut rng = SplitMix64::new(0x00d0_0d1e);
    let n = 100_000;
    let (mut worst_dop, mut worst_sop, mut worst_naive) = (0.0f64, 0.0f64, 0.0f64);
    let mut mixed = 0;
    for i in 0..n {
        let (a, b) = (log_uniform_f32(&mut rng), log_uniform_f32(&mut rng));
        let (c, d) = if i % 2 == 0 {
            (log_uniform_f32(&mut rng), log_uniform_f32(&mut rng))
        } else {
            // c·d ≈ a·b: perturb a and b by a few ulps each, with independent signs flipped
            // in pairs so the product keeps the sign of a·b.
            let s = sign(&mut rng);
            let k = (rng.next_u64() % 8) as i32 - 4;
            let step = |x: f32, k: i32| f32::from_bits((x.to_bits() as i32 + k) as u32);
            (s * step(a, k), s * step(b, -(k / 2)))
        };
        if (a * b).signum() != (c * d).signum() || a.signum() != c.signum() {
            mixed += 1;
        }
        let exact = f64::from(a) * f64::from(b) - f64::from(c) * f64::from(d);
        worst_dop = worst_dop.max(error_ulps(difference_of_products(a, b, c, d), exact));
        worst_naive = worst_naive.max(error_ulps(a * b - c * d, exact));
        let exact_sum = f64::from(a) * f64::from(b) + f64::from(c) * f64::from(d);
        worst_sop = worst_sop.max(error_ulps(sum_of_products(a, b, c, d), exact_sum));
    }
    eprintln!(
        "difference_of_products: worst {worst_dop:.3} ulp, sum_of_products {worst_sop:.3} ulp, \
         naive {worst_naive:.3e} ulp, {mixed} of {n} draws with mixed signs"
    );
    // Measured (seed 0x00d0_0d1e): difference 1.000 ulp, sum 0.995 ulp, naive 2.5e8 ulp,
    // 62 523 of 1e5 draws with mixed signs.
    assert!(mixed > n / 4, "the draw must actually mix signs");
    assert!(worst_dop < 2.0, "difference_of_products {worst_dop} ulp");
    assert!(worst_sop < 2.0, "sum_of_products {worst_sop} ulp");
    assert!(
        worst_naive > 1e3,
        "the cancelling half must defeat the naive formula"
    );
}

#[test]
fn inverse_residuals_with_condition_number() {
    // Random f32 4×4 matrices with entries U(-1, 1): M·M⁻¹ − I against κ∞. Theory: the
    // residual of a backward-stable inverse is ≲ c·κ·u; NUMERICS.md asks 1e-4 for random
    // matrices. Measured below; asserted: residual ≤ 1e-4 whenever κ∞ ≤ 1e3 (which is most
    // random matrices), and residual ≤ 8·κ·u for all f32-path results.
    let mut rng = SplitMix64::new(7);
    let u = f64::from(f32::EPSILON) / 2.0;
    let (mut worst_well, mut worst_ratio, mut worst_glam_well) = (0.0f64, 0.0f64, 0.0f64);
    let (mut count_well, mut fallbacks, mut max_kappa) = (0, 0, 0.0f64);
    let residual = |m: Mat4, inv: Mat4| {
        let r = m.as_dmat4() * inv.as_dmat4() - DMat4::IDENTITY;
        r.abs().to_cols_array().into_iter().fold(0.0, f64::max)
    };
    for _ in 0..20_000 {
        let m = Mat4::from_cols_array(&std::array::from_fn(|_| rng.signed() as f32));
        let Ok(inv) = inverse(m) else { continue };
        max_kappa = max_kappa.max(inv.condition);
        if inv.path != InversePath::F32 {
            fallbacks += 1;
            continue;
        }
        let res = residual(m, inv.matrix);
        worst_ratio = worst_ratio.max(res / (inv.condition * u));
        if inv.condition <= 1e3 {
            count_well += 1;
            worst_well = worst_well.max(res);
            worst_glam_well = worst_glam_well.max(residual(m, m.inverse()));
        }
    }
    eprintln!(
        "general inverse: {count_well} matrices with κ∞ ≤ 1e3, worst residual {worst_well:.2e} \
         (glam's inverse {worst_glam_well:.2e}); worst residual/(κ·u) {worst_ratio:.2}; \
         {fallbacks} f64 fallbacks (κ > 1e5); max κ {max_kappa:.2e}"
    );
    // Measured (seed 7): 19 823 of 2e4 matrices have κ∞ ≤ 1e3, worst residual 2.5e-5 (glam's
    // own inverse 4.1e-5), worst residual/(κ·u) 1.10, 2 f64 fallbacks, max κ∞ 5.1e5. The
    // asserted 8·κ·u leaves a factor 7 over the measurement.
    assert!(count_well > 10_000);
    assert!(worst_well <= 1e-4, "{worst_well}");
    assert!(worst_ratio <= 8.0, "{worst_ratio}");

    // Affine matrices: random rotation·scale (scales 10^U(-1, 1)) plus translation.
    let mut worst_affine = 0.0f64;
    let mut worst_affine_kappa = 0.0f64;
    for _ in 0..20_000 {
        let axis = rng.unit_vector_f32();
        let angle = (rng.signed() * std::f64::consts::PI) as f32;
        let scale = Vec3::new(
            10f64.powf(rng.signed()) as f32,
            10f64.powf(rng.signed()) as f32,
            10f64.powf(rng.signed()) as f32,
        );
        let t = Vec3::new(
            rng.signed() as f32,
            rng.signed() as f32,
            rng.signed() as f32,
        ) * 10.0;
        let m = Mat4::from_scale_rotation_translation(scale, Quat::from_axis_angle(axis, angle), t);
        let Ok(inv) = affine_inverse(m) else {
            panic!("well-conditioned affine matrix refused")
        };
        worst_affine_kappa = worst_affine_kappa.max(inv.condition);
        let res = residual(m, inv.matrix);
        // The translation column of the residual scales with |t| ≤ 17: relative to that.
        worst_affine = worst_affine.max(res / (1.0 + f64::from(t.length())));
    }
    eprintln!(
        "affine inverse: worst residual/(1+|t|) {worst_affine:.2e}, max κ∞ {worst_affine_kappa:.1}"
    );
    // κ∞ ≤ 100·3 (scales 0.1..10, norm-equivalence factor 3): ≤ 300 κ·u·c with c ~ 4 is 7e-5.
    // Measured: 2.3e-7 with max κ∞ 177 (the adjugate of a rotation·scale is very accurate).
    assert!(worst_affine <= 1e-4, "{worst_affine}");
}

/// A random rotation by at most `max_angle` radians about a random axis, in f32.
fn small_rotation(rng: &mut SplitMix64, max_angle: f64) -> (Mat3, Quat) {
    let axis = rng.unit_vector_f32();
    let angle = (rng.signed() * max_angle) as f32;
    (
        Mat3::from_axis_angle(axis, angle),
        Quat::from_axis_angle(axis, angle),
    )
}

#[test]
fn rotation_drift_over_a_million_compositions() {
    // 1e6 random rotations of up to 0.05 rad composed in f32. NUMERICS.md reports ~1.3e-3
    // (matrix, max|MᵀM − I|) and ~8e-4 (|‖q‖ − 1|) without re-orthonormalisation. With the
    // crate's policy (renormalise every step) the quaternion norm stays within a couple of ulps
    // of 1 and the matrix within a few ulps of orthogonal.
    let n = 1_000_000;
    let mut rng = SplitMix64::new(2024);
    let (mut m, mut q) = (Mat3::IDENTITY, Quat::IDENTITY);
    let (mut m_gs, mut q_n) = (Mat3::IDENTITY, Quat::IDENTITY);
    let mut worst_qn = 0.0f64;
    let mut worst_gs = 0.0f64;
    for i in 0..n {
        let (r, rq) = small_rotation(&mut rng, 0.05);
        m = r * m;
        q = rq * q;
        m_gs = orthonormalize_gram_schmidt(r * m_gs).unwrap_or(Mat3::NAN);
        q_n = renormalize_quat(rq * q_n).unwrap_or(Quat::NAN);
        worst_qn = worst_qn.max((f64::from(q_n.length()) - 1.0).abs());
        if i % 1000 == 0 {
            worst_gs = worst_gs.max(orthogonality_error(m_gs));
        }
    }
    let drift_m = orthogonality_error(m);
    let drift_q = (f64::from(q.length()) - 1.0).abs();
    // The polar policy, measured on a shorter run (it costs ~3 matrix products per step).
    let mut rng = SplitMix64::new(2024);
    let mut m_polar = Mat3::IDENTITY;
    let mut worst_polar = 0.0f64;
    for _ in 0..100_000 {
        let (r, _) = small_rotation(&mut rng, 0.05);
        m_polar = orthonormalize_polar(r * m_polar).unwrap_or(Mat3::NAN);
        worst_polar = worst_polar.max(orthogonality_error(m_polar));
    }
    let eps = f64::from(f32::EPSILON);
    eprintln!(
        "drift after {n} f32 compositions: matrix {drift_m:.2e}, quaternion norm {drift_q:.2e}; \
         renormalised quaternion worst |‖q‖−1| {worst_qn:.2e} ({:.2} ε), Gram–Schmidt worst \
         {worst_gs:.2e} ({:.2} ε), polar (1e5 steps) worst {worst_polar:.2e} ({:.2} ε)",
        worst_qn / eps,
        worst_gs / eps,
        worst_polar / eps
    );
    // Measured (seed 2024, angles ≤ 0.05 rad): matrix drift 4.9e-4, quaternion norm drift
    // 1.6e-4 — the same order as NUMERICS.md's 1.3e-3 / 8e-4 (which depend on the angle
    // distribution). Asserted window: within a factor ~10 of those figures either way.
    assert!((1e-4..1e-2).contains(&drift_m), "{drift_m}");
    assert!((1e-5..1e-2).contains(&drift_q), "{drift_q}");
    // With renormalisation: a normalised f32 quaternion's norm is within one rounding of the
    // division and one of the length itself: ≤ 2 ε. Measured: 1.00 ε (one ulp above 1).
    assert!(worst_qn <= 2.0 * eps, "{worst_qn}");
    // The orthonormalised matrices, MᵀM − I computed in f64 from the f32 entries: each column
    // norm carries the normalisation's two roundings, doubled by squaring, and z = x × y the
    // cross product's: ≤ 8 ε. Measured: Gram–Schmidt 4.51 ε, polar (1e5 steps) 2.38 ε.
    assert!(worst_gs <= 8.0 * eps, "{worst_gs}");
    assert!(worst_polar <= 8.0 * eps, "{worst_polar}");
}

#[test]
fn f32_vs_f64_chain_error() {
    // A chain of 1e5 affine steps (random rotation, scale within 1 ± 1e-3, translation ≤ 1e-2)
    // composed in f32 and, from the same f32 factors widened exactly, in f64. The f64 product
    // is the reference (its own error is ~1e-9 of f32's). Worst-case analysis bounds the
    // relative error by n·γ₃·κ ≈ 1e5 · 1.8e-7 ≈ 1.8e-2; random rounding errors grow like √n,
    // so expect ~ √1e5 · 1e-7 ≈ 3e-5. Asserted: below the worst-case bound, and above 1e-7 so
    // the test would notice if the "f32" chain were silently computed in f64.
    let n = 100_000;
    let mut rng = SplitMix64::new(31337);
    let (mut m32, mut m64) = (Mat4::IDENTITY, DMat4::IDENTITY);
    let mut worst = 0.0f64;
    let mut checkpoints = Vec::new();
    for i in 1..=n {
        let axis = rng.unit_vector_f32();
        let angle = (rng.signed() * 0.1) as f32;
        let s = 1.0 + (rng.signed() * 1e-3) as f32;
        let t = Vec3::new(
            rng.signed() as f32,
            rng.signed() as f32,
            rng.signed() as f32,
        ) * 1e-2;
        let step = Mat4::from_scale_rotation_translation(
            Vec3::splat(s),
            Quat::from_axis_angle(axis, angle),
            t,
        );
        m32 = step * m32;
        m64 = step.as_dmat4() * m64;
        if i % 10_000 == 0 {
            let scale = m64.abs().to_cols_array().into_iter().fold(0.0, f64::max);
            let err = (m32.as_dmat4() - m64)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f64::max)
                / scale;
            worst = worst.max(err);
            checkpoints.push((i, err));
        }
    }
    let summary: Vec<String> = checkpoints
        .iter()
        .map(|(i, e)| format!("{i}: {e:.1e}"))
        .collect();
    eprintln!(
        "f32 vs f64 chain, relative max-entry error after k steps: {}",
        summary.join(", ")
    );
    // Measured (seed 31337): 4.6e-6 after 1e4 steps, at most 1.6e-5 over the run, not growing
    // monotonically (the errors are random and the random scale walk reshapes them) — far
    // below the worst case and ~√n·u as expected.
    let gamma3 = 3.0 * f64::from(f32::EPSILON) / 2.0;
    assert!(worst < f64::from(n) * gamma3, "{worst}");
    assert!(worst > 1e-7, "{worst}");
    // The orthogonality of the linear part tells the same story in a basis-free way.
    let l = DMat3::from_mat4(m32.as_dmat4());
    let s2 = (l.transpose() * l).x_axis.x;
    eprintln!(
        "chain: f32 linear part orthogonality error (after removing s²) {:.2e}",
        (l.transpose() * l * (1.0 / s2) - DMat3::IDENTITY)
            .abs()
            .to_cols_array()
            .into_iter()
            .fold(0.0, f64::max)
    );
}
