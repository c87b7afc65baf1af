//! Spectrum → XYZ: time against error for the integration grid (the colour crate's knob).
//!
//! The 1 nm sum over the CIE 1931 table is the reference; the CIE 015 practice of summing every
//! 5th or 10th sample is faster and less accurate. Before timing, the relative error of each
//! grid against 1 nm is printed (stderr) for a 3000 K blackbody (smooth) and D65 (spiky).

use criterion::{Criterion, criterion_group, criterion_main};
use infographe::color::{Illuminant, Observer, Spectrum, Xyz};
use std::hint::black_box;

fn relative_error(a: Xyz, reference: Xyz) -> f64 {
    let d = [
        (a.x - reference.x),
        (a.y - reference.y),
        (a.z - reference.z),
    ];
    let r = reference
        .x
        .abs()
        .max(reference.y.abs())
        .max(reference.z.abs());
    d.iter().fold(0.0f64, |m, x| m.max(x.abs())) / r
}

fn benches(c: &mut Criterion) {
    let blackbody = Spectrum::blackbody(3000.0).expect("a valid temperature");
    let d65 = Illuminant::D65.spectrum().clone();
    let observer = Observer::Cie1931;
    eprintln!("\nspectrum → XYZ relative error against the 1 nm sum:");
    eprintln!("{:>6} {:>14} {:>14}", "grid", "3000 K", "D65");
    for step in [1usize, 5, 10] {
        let e = |s: &Spectrum| {
            let reference = observer
                .tristimulus_every(s, 1)
                .expect("1 nm divides the grid");
            relative_error(
                observer
                    .tristimulus_every(s, step)
                    .expect("step divides 470"),
                reference,
            )
        };
        eprintln!("{:>4}nm {:>14.2e} {:>14.2e}", step, e(&blackbody), e(&d65));
    }
    let mut group = c.benchmark_group("spectrum_to_xyz");
    for step in [1usize, 5, 10] {
        group.bench_function(format!("blackbody_3000K_{step}nm"), |b| {
            b.iter(|| black_box(observer.tristimulus_every(black_box(&blackbody), step)))
        });
    }
    group.finish();
}

criterion_group! {
    name = spectrum;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = benches
}
criterion_main!(spectrum);
