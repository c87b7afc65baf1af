//! Test support (compiled only for `cargo test`): a seeded generator and the χ² goodness-of-fit
//! harness after Mitsuba 3 `python/chi2.py`.
//!
//! The method, step by step as in Mitsuba:
//! 1. draw `N` samples and histogram them in a 2D parameter domain: for directions,
//!    `(φ, cos θ) ∈ [−π, π] × [−1, 1]`, whose area element *is* the solid angle, at resolution
//!    `50 × 101` (the odd count along `cos θ` keeps the horizon `cos θ = 0` inside a cell rather
//!    than on a boundary where rounding decides the side);
//! 2. integrate the claimed pdf over every cell with the trapezoid rule on a `4 × 4` grid of
//!    points (`ires = 4`), times `N`: the expected counts;
//! 3. sort cells by expected count, pool those below 5 until the pool exceeds 5, and compute
//!    Pearson's statistic with `dof = cells − 1`;
//! 4. fail outright if a sample lands outside the domain or in a cell of expected count 0, or if
//!    the histogram or the pdf sums above 1.1;
//! 5. p-value `1 − P(dof/2, χ²/2)` (regularised incomplete gamma), compared with the Šidák
//!    corrected level `1 − (1 − α)^{1/tests}`;
//! 6. on failure, write both tables as a Python file (as Mitsuba's `chi2_data.py`) to the
//!    temporary directory and name it in the panic message.
//!
//! Test code may do I/O; the library never does.

use glam::{Vec2, Vec3};
use infographe_math::random::SplitMix64;
use std::fmt::Write as _;

/// The project's seeded generator ([`infographe_math::random::SplitMix64`]) with the helpers
/// these tests need, so the tests use no `rand` and give the same numbers on every machine.
pub struct Rng(SplitMix64);

impl Rng {
    /// A generator with the given seed. The seed is first scrambled (multiplied by the golden
    /// ratio constant and xored) so that the small seeds 1, 2, 3, ... of the tests start far
    /// apart in the splitmix sequence.
    pub fn new(seed: u64) -> Self {
        Rng(SplitMix64::new(
            seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0xd1b5_4a32_d192_ed03,
        ))
    }

    /// Uniform in `[0, 1)` with 24 random bits (every f32 of the form k·2⁻²⁴).
    pub fn next_f32(&mut self) -> f32 {
        self.0.next_f32()
    }

    /// Two uniforms in `[0, 1)²`.
    pub fn next_vec2(&mut self) -> Vec2 {
        Vec2::new(self.next_f32(), self.next_f32())
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next_f32()
    }

    /// A uniformly distributed unit vector.
    pub fn unit_vector(&mut self) -> Vec3 {
        crate::sampling::sample_uniform_sphere(self.next_vec2())
    }
}

/// The domain a histogram lives in.
#[derive(Clone, Copy, Debug)]
enum Domain {
    /// `(φ, cos θ) ∈ [−π, π] × [−1, 1]`.
    Spherical,
    /// An axis-aligned rectangle of the plane.
    Planar { min: [f64; 2], max: [f64; 2] },
}

impl Domain {
    fn bounds(self) -> ([f64; 2], [f64; 2]) {
        match self {
            Domain::Spherical => ([-std::f64::consts::PI, -1.0], [std::f64::consts::PI, 1.0]),
            Domain::Planar { min, max } => (min, max),
        }
    }
}

/// A histogram of samples, ready to be compared with several claimed densities.
pub struct Chi2Test {
    domain: Domain,
    res: [usize; 2],
    n: usize,
    histogram: Vec<f64>,
    outside: usize,
}

/// The outcome of one comparison.
#[derive(Debug)]
pub struct Chi2Result {
    /// Pearson's statistic after pooling.
    pub statistic: f64,
    /// Degrees of freedom (pooled cells − 1).
    pub dof: usize,
    /// `P(χ²_dof ≥ statistic)`.
    pub p_value: f64,
    /// `∑ expected / N`: the integral of the pdf over the domain by the cell rule.
    pub pdf_sum: f64,
    /// Fraction of the samples that were valid and counted.
    pub histogram_sum: f64,
    /// Reasons for an outright failure (empty if none).
    pub failures: Vec<String>,
    expected: Vec<f64>,
}

impl Chi2Test {
    /// Histograms `n` directions from `sample` (a `None` is an invalid sample, which counts
    /// toward `N` but lands in no cell, as a zero-weight sample does in Mitsuba).
    pub fn spherical(n: usize, mut sample: impl FnMut(usize) -> Option<Vec3>) -> Self {
        // Mitsuba: res = 101 along cos θ, int(101 / aspect 2) = 50 along φ.
        let mut t = Chi2Test {
            domain: Domain::Spherical,
            res: [50, 101],
            n,
            histogram: vec![0.0; 50 * 101],
            outside: 0,
        };
        for i in 0..n {
            if let Some(w) = sample(i) {
                if !w.is_finite() || (w.length() - 1.0).abs() > 1e-4 {
                    t.outside += 1;
                    continue;
                }
                let phi = (w.y as f64).atan2(w.x as f64);
                t.add([phi, w.z as f64]);
            }
        }
        t
    }

    /// Histograms `n` points of the rectangle `[min, max]` on a `res × res` grid.
    pub fn planar(
        n: usize,
        min: [f64; 2],
        max: [f64; 2],
        res: usize,
        mut sample: impl FnMut(usize) -> Option<Vec2>,
    ) -> Self {
        let mut t = Chi2Test {
            domain: Domain::Planar { min, max },
            res: [res, res],
            n,
            histogram: vec![0.0; res * res],
            outside: 0,
        };
        for i in 0..n {
            if let Some(p) = sample(i) {
                t.add([p.x as f64, p.y as f64]);
            }
        }
        t
    }

    fn add(&mut self, xy: [f64; 2]) {
        let (lo, hi) = self.domain.bounds();
        let mut idx = [0usize; 2];
        for k in 0..2 {
            let ext = hi[k] - lo[k];
            // Mitsuba's sanity check: a sample more than 1e-4 of the extent outside is an error.
            if !(xy[k] >= lo[k] - 1e-4 * ext && xy[k] <= hi[k] + 1e-4 * ext) {
                self.outside += 1;
                return;
            }
            let f = ((xy[k] - lo[k]) / ext * self.res[k] as f64).floor();
            idx[k] = (f.max(0.0) as usize).min(self.res[k] - 1);
        }
        self.histogram[idx[0] + idx[1] * self.res[0]] += 1.0;
    }

    /// Compares with a density on directions (per steradian).
    pub fn evaluate_sphere(&self, pdf: impl Fn(Vec3) -> f32) -> Chi2Result {
        self.evaluate_param(|x, y| {
            let cos_theta = y.clamp(-1.0, 1.0);
            let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
            let w = Vec3::new(
                (sin_theta * x.cos()) as f32,
                (sin_theta * x.sin()) as f32,
                cos_theta as f32,
            );
            pdf(w) as f64
        })
    }

    /// Compares with a density on the plane (per unit area).
    pub fn evaluate_planar(&self, pdf: impl Fn(Vec2) -> f32) -> Chi2Result {
        self.evaluate_param(|x, y| pdf(Vec2::new(x as f32, y as f32)) as f64)
    }

    fn evaluate_param(&self, pdf: impl Fn(f64, f64) -> f64) -> Chi2Result {
        // Expected counts: trapezoid rule on ires × ires points per cell (Mitsuba ires = 4),
        // the points nudged 1e-4 of a spacing inside the cell as Mitsuba does.
        const IRES: usize = 4;
        let (lo, hi) = self.domain.bounds();
        let cell = [
            (hi[0] - lo[0]) / self.res[0] as f64,
            (hi[1] - lo[1]) / self.res[1] as f64,
        ];
        let spacing = [cell[0] / (IRES - 1) as f64, cell[1] / (IRES - 1) as f64];
        let mut expected = vec![0.0; self.res[0] * self.res[1]];
        let mut failures = Vec::new();
        for cy in 0..self.res[1] {
            for cx in 0..self.res[0] {
                let mut sum = 0.0;
                for sy in 0..IRES {
                    for sx in 0..IRES {
                        let x = lo[0]
                            + cx as f64 * cell[0]
                            + (sx as f64 + 1e-4) * (1.0 - 2e-4) * spacing[0];
                        let y = lo[1]
                            + cy as f64 * cell[1]
                            + (sy as f64 + 1e-4) * (1.0 - 2e-4) * spacing[1];
                        let wx = if sx == 0 || sx == IRES - 1 { 0.5 } else { 1.0 };
                        let wy = if sy == 0 || sy == IRES - 1 { 0.5 } else { 1.0 };
                        sum += wx * wy * pdf(x, y);
                    }
                }
                let e = sum * spacing[0] * spacing[1] * self.n as f64;
                if e.is_nan() || e < 0.0 {
                    failures.push(format!("cell ({cx}, {cy}) has negative or NaN pdf {e}"));
                }
                expected[cx + cy * self.res[0]] = e;
            }
        }
        let pdf_sum = expected.iter().sum::<f64>() / self.n as f64;
        let histogram_sum = self.histogram.iter().sum::<f64>() / self.n as f64;
        if self.outside > 0 {
            failures.push(format!(
                "{} samples outside the domain (or not unit)",
                self.outside
            ));
        }
        if pdf_sum > 1.1 {
            failures.push(format!("pdf integrates to {pdf_sum} > 1.1"));
        }
        if histogram_sum > 1.1 {
            failures.push(format!("histogram sums to {histogram_sum} > 1.1"));
        }
        for (i, (&o, &e)) in self.histogram.iter().zip(&expected).enumerate() {
            if e == 0.0 && o > 0.0 {
                failures.push(format!("{o} samples in cell {i} of expected frequency 0"));
                break;
            }
        }
        let (statistic, dof) = pooled_chi2(&self.histogram, &expected, 5.0);
        if dof < 1 {
            failures.push("too few degrees of freedom".into());
        }
        let p_value = if dof >= 1 {
            chi2_survival(statistic, dof as f64)
        } else {
            0.0
        };
        Chi2Result {
            statistic,
            dof,
            p_value,
            pdf_sum,
            histogram_sum,
            failures,
            expected,
        }
    }

    /// Runs the test on directions at level α Šidák-corrected for `tests` tests; panics with a
    /// data dump on rejection.
    pub fn check_sphere(
        &self,
        name: &str,
        pdf: impl Fn(Vec3) -> f32,
        alpha: f64,
        tests: u32,
    ) -> Chi2Result {
        let r = self.evaluate_sphere(pdf);
        self.conclude(name, r, alpha, tests)
    }

    /// Runs the test on the plane (see [`Chi2Test::check_sphere`]).
    pub fn check_planar(
        &self,
        name: &str,
        pdf: impl Fn(Vec2) -> f32,
        alpha: f64,
        tests: u32,
    ) -> Chi2Result {
        let r = self.evaluate_planar(pdf);
        self.conclude(name, r, alpha, tests)
    }

    fn conclude(&self, name: &str, r: Chi2Result, alpha: f64, tests: u32) -> Chi2Result {
        let level = 1.0 - (1.0 - alpha).powf(1.0 / tests as f64);
        if !r.failures.is_empty() || r.p_value.is_nan() || r.p_value < level {
            let path = self.dump(name, &r.expected);
            panic!(
                "χ² test '{name}' rejected: p = {:e} < {level:e} (χ² = {:.1}, dof = {}), \
                 pdf sum {:.6}, histogram sum {:.6}, failures {:?}; tables in {}",
                r.p_value, r.statistic, r.dof, r.pdf_sum, r.histogram_sum, r.failures, path
            );
        }
        r
    }

    /// Writes `pdf=[[..]]` and `histogram=[[..]]` as a Python file, as Mitsuba does.
    fn dump(&self, name: &str, expected: &[f64]) -> String {
        let mut s = String::new();
        for (label, table) in [("pdf", expected), ("histogram", &self.histogram[..])] {
            let _ = write!(s, "{label}=[");
            for y in 0..self.res[1] {
                s.push('[');
                for x in 0..self.res[0] {
                    let _ = write!(s, "{},", table[x + y * self.res[0]]);
                }
                s.push_str("],");
            }
            s.push_str("]\n");
        }
        let path = std::env::temp_dir().join(format!("chi2_data_{name}.py"));
        match std::fs::write(&path, s) {
            Ok(()) => path.display().to_string(),
            Err(e) => format!("(could not write {}: {e})", path.display()),
        }
    }
}

/// Pearson's statistic with Mitsuba's pooling: cells sorted by expected count, those below
/// `threshold` accumulated until the pool exceeds it. Returns `(χ², dof)`.
pub fn pooled_chi2(obs: &[f64], exp: &[f64], threshold: f64) -> (f64, usize) {
    let mut order: Vec<usize> = (0..exp.len()).collect();
    order.sort_by(|&a, &b| exp[a].total_cmp(&exp[b]));
    let (mut chsq, mut pooled_obs, mut pooled_exp) = (0.0, 0.0, 0.0);
    let mut dof = 0usize;
    for i in order {
        let (o, e) = (obs[i], exp[i]);
        if e == 0.0 && o == 0.0 {
            continue;
        }
        if e < threshold {
            pooled_obs += o;
            pooled_exp += e;
            if pooled_exp > threshold {
                chsq += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
                pooled_obs = 0.0;
                pooled_exp = 0.0;
                dof += 1;
            }
        } else {
            chsq += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pooled_exp > 0.0 || pooled_obs > 0.0 {
        chsq += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
        dof += 1;
    }
    (chsq, dof.saturating_sub(1))
}

/// `ln Γ(x)` for `x > 0`, Lanczos (g = 7, 9 terms), relative error ≈ 1e-15.
pub fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x)Γ(1−x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    let t = x + 7.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised upper incomplete gamma `Q(a, x) = 1 − P(a, x)`, by the series for `P` when
/// `x < a + 1` and Lentz's continued fraction for `Q` otherwise (Numerical Recipes §6.2), so
/// that small tail probabilities keep their digits.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let ln_pre = -x + a * x.ln() - ln_gamma(a);
    if x < a + 1.0 {
        let (mut sum, mut term, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..100_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        1.0 - sum * ln_pre.exp()
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..100_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        ln_pre.exp() * h
    }
}

/// `P(χ²_k ≥ x)`.
pub fn chi2_survival(x: f64, k: f64) -> f64 {
    gamma_q(k / 2.0, x / 2.0)
}

/// The RMS relative density error a χ² test of `n` samples with `dof` degrees of freedom at
/// level `alpha` detects with probability 0.99. Under an alternative density `p(1 + δ)`, the
/// statistic is non-central χ² with non-centrality `λ = n·E_p[δ²]`, mean `k + λ` and variance
/// `2(k + 2λ)`; with the normal approximation, power 0.99 needs
/// `k + λ − 2.326·√(2(k + 2λ)) = c_α`, `c_α` the critical value. Solved for λ, then
/// `rms = √(λ/n)`.
pub fn chi2_detectable_rms(n: usize, dof: usize, alpha: f64) -> f64 {
    let k = dof as f64;
    // Critical value by bisection on the survival function.
    let (mut lo, mut hi) = (0.0, k + 100.0 * (2.0 * k).sqrt() + 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if chi2_survival(mid, k) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let c = 0.5 * (lo + hi);
    let (mut lo, mut hi) = (0.0, 1e9);
    for _ in 0..200 {
        let lam = 0.5 * (lo + hi);
        if k + lam - 2.326 * (2.0 * (k + 2.0 * lam)).sqrt() < c {
            lo = lam;
        } else {
            hi = lam;
        }
    }
    (0.5 * (lo + hi) / n as f64).sqrt()
}

/// `∫ f dω` over the unit sphere by the midpoint rule on an `n × n` grid in `(φ, cos θ)`.
pub fn integrate_sphere(n: usize, f: impl Fn(Vec3) -> f32) -> f64 {
    let mut sum = 0.0;
    for j in 0..n {
        let z = -1.0 + (j as f64 + 0.5) * 2.0 / n as f64;
        let s = (1.0 - z * z).max(0.0).sqrt();
        for i in 0..n {
            let phi = (i as f64 + 0.5) * std::f64::consts::TAU / n as f64;
            let w = Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, z as f32);
            sum += f(w) as f64;
        }
    }
    sum * (2.0 / n as f64) * (std::f64::consts::TAU / n as f64)
}

/// `∫ f dω` over one hemisphere (`upper`: `z ≥ 0`) by the midpoint rule on `n` cells in
/// `cos θ ∈ [0, 1]` and `2n` in φ: the same points as [`integrate_sphere`]`(2n, ..)` has there,
/// at half the cost, for integrands that vanish on the other side.
pub fn integrate_hemisphere(n: usize, upper: bool, f: impl Fn(Vec3) -> f32) -> f64 {
    let sign = if upper { 1.0 } else { -1.0 };
    let mut sum = 0.0;
    for j in 0..n {
        let z = (j as f64 + 0.5) / n as f64;
        let s = (1.0 - z * z).max(0.0).sqrt();
        for i in 0..2 * n {
            let phi = (i as f64 + 0.5) * std::f64::consts::TAU / (2 * n) as f64;
            let w = Vec3::new(
                (s * phi.cos()) as f32,
                (s * phi.sin()) as f32,
                (sign * z) as f32,
            );
            sum += f(w) as f64;
        }
    }
    sum * (1.0 / n as f64) * (std::f64::consts::TAU / (2 * n) as f64)
}

/// `∫ f dω` over the sphere for an integrand symmetric about `+z`: `2π ∫ f(θ) d(cos θ)` by the
/// midpoint rule on `n` cells, evaluated at `φ = 0`.
pub fn integrate_axisymmetric(n: usize, f: impl Fn(Vec3) -> f32) -> f64 {
    let mut sum = 0.0;
    for j in 0..n {
        let z = -1.0 + (j as f64 + 0.5) * 2.0 / n as f64;
        let s = (1.0 - z * z).max(0.0).sqrt();
        sum += f(Vec3::new(s as f32, 0.0, z as f32)) as f64;
    }
    sum * (2.0 / n as f64) * std::f64::consts::TAU
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_gamma_matches_factorials() {
        // Γ(n) = (n−1)!, Γ(½) = √π; Lanczos g = 7 is good to ~1e-15 relative, 1e-12 leaves room.
        assert!((ln_gamma(10.0) - 362_880f64.ln()).abs() < 1e-12);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-12);
        // ln Γ(2500.5) = 17061.03394900727 (Python math.lgamma).
        assert!((ln_gamma(2500.5) - 17_061.033_949_007_27).abs() < 1e-10 * 17_061.0);
    }

    #[test]
    fn chi2_survival_matches_closed_forms() {
        // k = 2: P(χ² ≥ x) = e^{−x/2} exactly; k = 1: erfc(√(x/2)), here at x = 3.841459 the
        // 95 % quantile. Both branches of gamma_q are exercised (x < a + 1 and x ≥ a + 1).
        for x in [0.1, 1.0, 3.0, 10.0, 50.0] {
            let q = chi2_survival(x, 2.0);
            assert!(
                (q / (-x / 2.0f64).exp() - 1.0).abs() < 1e-10,
                "x = {x}: {q}"
            );
        }
        assert!((chi2_survival(3.841_459, 1.0) - 0.05).abs() < 1e-6);
        // Large dof (as in the histogram tests): the median of χ²_k is ≈ k(1 − 2/(9k))³.
        let k: f64 = 3000.0;
        let median = k * (1.0 - 2.0 / (9.0 * k)).powi(3);
        assert!((chi2_survival(median, k) - 0.5).abs() < 1e-3);
    }

    #[test]
    fn pooled_chi2_pools_small_cells() {
        // Ten cells of expected 1 pool into two cells of 5+ (after 6 cells the pool is 6 > 5,
        // the remaining 4 form the final pool), plus one big cell: 3 cells → dof 2.
        let mut exp = vec![1.0; 10];
        exp.push(100.0);
        let mut obs = exp.clone();
        obs[10] = 110.0;
        let (chsq, dof) = pooled_chi2(&obs, &exp, 5.0);
        assert_eq!(dof, 2);
        assert!((chsq - 1.0).abs() < 1e-12);
    }
}
