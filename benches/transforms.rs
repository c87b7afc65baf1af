//! Transform benches: time *and* error.
//!
//! - `inverse/*`: inverting 1024 random `Tr·Rot·Scale` transforms (scales log-uniform in
//!   [1e-2, 1e2], so that the matrices are moderately ill-conditioned) by
//!   1. the closed-form inverse of the expression (`Transform::inverse`, then the f32
//!      evaluation: allocation and trigonometry included),
//!   2. the compiled structured fast path (`Trs::inverse_mat4`: transpose, reciprocals, one
//!      matrix–vector product),
//!   3. glam's general `Mat4::inverse` of the f32 matrix,
//!   4. glam's `DMat4::inverse` of the f64 matrix, rounded to f32.
//!
//!   Before timing, the error of each against the f64 closed-form reference is printed (to
//!   stderr): the largest entry error in units of f32 ulps of the largest entry of the inverse.
//! - `compose/*`: building the matrix of a three-factor product, from the expression vs with
//!   glam directly.
//! - `points/*`: transforming 1M points by an affine matrix: glam `Vec3A` (SIMD) vs `Vec3` vs a
//!   scalar loop over `[f32; 3]`.
//!
//! Run with `cargo bench --bench transforms`; the README's performance section quotes it.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use glam::{DMat4, Mat4, Vec3, Vec3A};
use infographe::math::Transform;
use infographe::math::random::SplitMix64;
use infographe::math::transform::Trs;
use std::hint::black_box;

fn random_trs(rng: &mut SplitMix64) -> Transform {
    let mut log_scale = || 10f64.powf(rng.uniform(-2.0, 2.0));
    let s = Transform::scale(log_scale(), log_scale(), log_scale());
    let t = Transform::tr(
        rng.uniform(-100.0, 100.0),
        rng.uniform(-100.0, 100.0),
        rng.uniform(-100.0, 100.0),
    );
    let axis = [
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0) + 2.0,
    ];
    let r = Transform::rot(rng.uniform(-180.0, 180.0), axis[0], axis[1], axis[2])
        .expect("non-zero axis");
    t * r * s
}

/// One way of inverting the i-th input.
type InverseMethod<'a> = Box<dyn Fn(usize) -> Mat4 + 'a>;

/// Largest entry error of `approx` against `reference`, in f32 ulps of the largest entry.
fn ulps_error(approx: Mat4, reference: DMat4) -> f64 {
    let scale = reference
        .abs()
        .to_cols_array()
        .iter()
        .fold(0.0f64, |m, &x| m.max(x));
    let ulp = f64::from(f32::EPSILON) * scale;
    let diff = approx.as_dmat4() - reference;
    diff.abs()
        .to_cols_array()
        .iter()
        .fold(0.0f64, |m, &x| m.max(x))
        / ulp
}

fn inverse_benches(c: &mut Criterion) {
    let mut rng = SplitMix64::new(2026);
    let transforms: Vec<Transform> = (0..1024).map(|_| random_trs(&mut rng)).collect();
    let f32_mats: Vec<Mat4> = transforms.iter().map(Transform::to_mat4).collect();
    let f64_mats: Vec<DMat4> = transforms.iter().map(Transform::to_dmat4).collect();
    let references: Vec<DMat4> = transforms
        .iter()
        .map(|t| t.inverse().expect("invertible").to_dmat4())
        .collect();

    // Error first: the price tag of each method.
    let compiled: Vec<Trs> = transforms
        .iter()
        .map(|t| t.to_trs().expect("Tr·Rot·Scale compiles"))
        .collect();
    let methods: [(&str, InverseMethod); 4] = [
        (
            "expression inverse (f32 eval)",
            Box::new(|i| transforms[i].inverse().expect("invertible").to_mat4()),
        ),
        (
            "compiled Trs::inverse_mat4 (f32)",
            Box::new(|i| compiled[i].inverse_mat4().expect("invertible")),
        ),
        (
            "glam Mat4::inverse (f32)",
            Box::new(|i| f32_mats[i].inverse()),
        ),
        (
            "glam DMat4::inverse (f64 → f32)",
            Box::new(|i| f64_mats[i].inverse().as_mat4()),
        ),
    ];
    eprintln!("\ninverse error vs the f64 closed-form reference (1024 Tr·Rot·Scale, scales 1e±2):");
    eprintln!("{:<36} {:>14} {:>14}", "method", "mean ulps", "max ulps");
    for (name, f) in &methods {
        let errors: Vec<f64> = (0..transforms.len())
            .map(|i| ulps_error(f(i), references[i]))
            .collect();
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        let max = errors.iter().fold(0.0f64, |m, &x| m.max(x));
        eprintln!("{name:<36} {mean:>14.2} {max:>14.2}");
    }

    let mut group = c.benchmark_group("inverse");
    group.bench_function("expression_inverse", |b| {
        b.iter(|| {
            for t in &transforms {
                black_box(t.inverse().expect("invertible").to_mat4());
            }
        })
    });
    group.bench_function("compiled_trs_f32", |b| {
        b.iter(|| {
            for t in &compiled {
                black_box(black_box(t).inverse_mat4().expect("invertible"));
            }
        })
    });
    group.bench_function("glam_mat4_inverse_f32", |b| {
        b.iter(|| {
            for m in &f32_mats {
                black_box(black_box(m).inverse());
            }
        })
    });
    group.bench_function("glam_dmat4_inverse_f64", |b| {
        b.iter(|| {
            for m in &f64_mats {
                black_box(black_box(m).inverse().as_mat4());
            }
        })
    });
    group.finish();
}

fn compose_benches(c: &mut Criterion) {
    let mut rng = SplitMix64::new(7);
    let transforms: Vec<Transform> = (0..1024).map(|_| random_trs(&mut rng)).collect();
    let factors: Vec<[Mat4; 3]> = transforms
        .iter()
        .map(|t| {
            let f = t.factors();
            [f[0].to_mat4(), f[1].to_mat4(), f[2].to_mat4()]
        })
        .collect();
    let mut group = c.benchmark_group("compose");
    group.bench_function("expression_to_mat4", |b| {
        b.iter(|| {
            for t in &transforms {
                black_box(black_box(t).to_mat4());
            }
        })
    });
    group.bench_function("glam_product_of_3", |b| {
        b.iter(|| {
            for [a, m, s] in &factors {
                black_box(*black_box(a) * *m * *s);
            }
        })
    });
    group.finish();
}

fn point_benches(c: &mut Criterion) {
    const N: usize = 1 << 20;
    let mut rng = SplitMix64::new(11);
    let m = random_trs(&mut rng).to_mat4();
    let pts3: Vec<Vec3> = (0..N)
        .map(|_| {
            Vec3::new(
                rng.uniform(-1.0, 1.0) as f32,
                rng.uniform(-1.0, 1.0) as f32,
                rng.uniform(-1.0, 1.0) as f32,
            )
        })
        .collect();
    let pts3a: Vec<Vec3A> = pts3.iter().map(|&p| p.into()).collect();
    let arrays: Vec<[f32; 3]> = pts3.iter().map(|p| p.to_array()).collect();
    let cols = m.to_cols_array();

    let mut group = c.benchmark_group("points_1M");
    group.sample_size(20);
    group.bench_function("vec3a_simd", |b| {
        b.iter_batched_ref(
            || pts3a.clone(),
            |pts| pts.iter_mut().for_each(|p| *p = m.transform_point3a(*p)),
            BatchSize::LargeInput,
        )
    });
    group.bench_function("vec3", |b| {
        b.iter_batched_ref(
            || pts3.clone(),
            |pts| pts.iter_mut().for_each(|p| *p = m.transform_point3(*p)),
            BatchSize::LargeInput,
        )
    });
    group.bench_function("scalar_arrays", |b| {
        b.iter_batched_ref(
            || arrays.clone(),
            |pts| {
                for p in pts.iter_mut() {
                    let [x, y, z] = *p;
                    *p = [
                        cols[0] * x + cols[4] * y + cols[8] * z + cols[12],
                        cols[1] * x + cols[5] * y + cols[9] * z + cols[13],
                        cols[2] * x + cols[6] * y + cols[10] * z + cols[14],
                    ];
                }
            },
            BatchSize::LargeInput,
        )
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = inverse_benches, compose_benches, point_benches
}
criterion_main!(benches);
