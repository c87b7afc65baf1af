//! Interpolation: time against error, the curves crate's Pareto table.
//!
//! Every method interpolates Runge's function `1/(1+25x²)` on [−1, 1] from n + 1 nodes (n is
//! the polynomial degree, or the number of spline intervals); the error
//! is the maximum over 2001 evaluation points against the function itself, printed (stderr)
//! before criterion times one evaluation. The knob is the method and n; the reference is the
//! analytic function.

use criterion::{Criterion, criterion_group, criterion_main};
use infographe::curves::Interpolant;
use infographe::curves::hermite::CubicHermite;
use infographe::curves::interp::Linear;
use infographe::curves::poly::{
    Barycentric, Conditioning, Vandermonde, chebyshev_points, equispaced, runge, runge_deriv,
};
use infographe::curves::spline::CubicSpline;
use std::hint::black_box;

type Method = Box<dyn Interpolant<f64>>;

fn build(name: &str, n: usize) -> Option<Method> {
    let eq = equispaced(n, -1.0, 1.0);
    let ch = chebyshev_points(n, -1.0, 1.0);
    let f = |xs: &[f64]| xs.iter().map(|&x| runge(x)).collect::<Vec<f64>>();
    Some(match name {
        "barycentric_chebyshev" => Box::new(Barycentric::new(&ch, &f(&ch)).ok()?),
        "barycentric_equispaced" => {
            Box::new(Barycentric::with_conditioning(&eq, &f(&eq), Conditioning::Allow).ok()?)
        }
        "vandermonde_chebyshev" => {
            Box::new(Vandermonde::with_conditioning(&ch, &f(&ch), Conditioning::Allow).ok()?)
        }
        "clamped_spline" => {
            Box::new(CubicSpline::clamped(&eq, &f(&eq), runge_deriv(-1.0), runge_deriv(1.0)).ok()?)
        }
        "natural_spline" => Box::new(CubicSpline::natural(&eq, &f(&eq)).ok()?),
        "catmull_rom" => Box::new(CubicHermite::catmull_rom(&eq, &f(&eq)).ok()?),
        "pchip" => Box::new(CubicHermite::pchip(&eq, &f(&eq)).ok()?),
        "linear" => Box::new(Linear::new(&eq, &f(&eq)).ok()?),
        _ => return None,
    })
}

fn max_error(m: &dyn Interpolant<f64>) -> f64 {
    (0..=2000)
        .map(|i| -1.0 + 2.0 * i as f64 / 2000.0)
        .map(|x| (m.eval(x) - runge(x)).abs())
        // A NaN must show, not be skipped by f64::max.
        .fold(0.0, |a: f64, e| {
            if e.is_nan() || a.is_nan() {
                f64::NAN
            } else {
                a.max(e)
            }
        })
}

const METHODS: [&str; 8] = [
    "barycentric_chebyshev",
    "barycentric_equispaced",
    "vandermonde_chebyshev",
    "clamped_spline",
    "natural_spline",
    "catmull_rom",
    "pchip",
    "linear",
];

fn benches(c: &mut Criterion) {
    let sizes = [8usize, 16, 32, 64, 128];
    eprintln!(
        "\nmax error on Runge's function (2001 points), by degree / intervals n (n + 1 nodes):"
    );
    eprint!("{:<24}", "method");
    for n in sizes {
        eprint!(" {:>10}", format!("n={n}"));
    }
    eprintln!();
    for name in METHODS {
        eprint!("{name:<24}");
        for n in sizes {
            match build(name, n) {
                Some(m) => eprint!(" {:>10.2e}", max_error(m.as_ref())),
                None => eprint!(" {:>10}", "refused"),
            }
        }
        eprintln!();
    }
    let xs: Vec<f64> = (0..1000)
        .map(|i| -1.0 + 2.0 * (i as f64 + 0.5) / 1000.0)
        .collect();
    let mut group = c.benchmark_group("eval_1000_points_n64");
    for name in METHODS {
        let Some(m) = build(name, 64) else { continue };
        group.bench_function(name, |b| {
            b.iter(|| xs.iter().map(|&x| m.eval(black_box(x))).sum::<f64>())
        });
    }
    group.finish();
}

criterion_group! {
    name = curves;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = benches
}
criterion_main!(curves);
