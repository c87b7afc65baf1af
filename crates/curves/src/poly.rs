//! Polynomial interpolation through n+1 points ("L'INTERPOLATION POLYNOMIALE"), the Runge
//! phenomenon ("PHÉNOMÈNE DE RUNGE") and its Chebyshev fix.
//!
//! - [`Vandermonde`]: the course's method, solve `Σ aₖ xᵢᵏ = yᵢ` for the monomial coefficients.
//!   Kept as the naive reference: the Vandermonde matrix's condition number grows
//!   exponentially with the degree, so do not use it past degree ~15.
//! - [`Barycentric`]: the second (true) barycentric formula of Berrut & Trefethen (SIAM Review
//!   46(3), 2004), `p(x) = Σ wⱼyⱼ/(x−xⱼ) / Σ wⱼ/(x−xⱼ)`, backward stable on good nodes, O(n)
//!   per evaluation after O(n²) (O(n) for Chebyshev points) set-up.
//! - Nodes: [`equispaced`], [`chebyshev_points`] (second kind, the extrema, with the closed
//!   form weights (−1)ʲδⱼ), [`chebyshev_roots`] (first kind).
//! - [`lebesgue_constant`]: Λ = max Σ|ℓⱼ(x)|, the factor by which interpolation can amplify
//!   data errors; Chebyshev Λₙ ≤ (2/π)log(n+1)+1, equispaced Λₙ > 2ⁿ⁻²/n².
//!
//! # Conditioning policy: refuse, with an explicit opt-in
//!
//! High-degree interpolation on badly placed nodes (equispaced, random) is useless: degree-50
//! equispaced interpolation of Runge's function reaches 1e5 and beyond. Building either
//! interpolant therefore checks the certified lower bound
//! `Λₙ ≥ (max|wⱼ| / min|wⱼ|) / (2n²)` (Berrut & Trefethen 2004, §3) and, under the default
//! [`Conditioning::Refuse`] with `max_lebesgue = ` [`DEFAULT_MAX_LEBESGUE`] (1e3), returns
//! [`CurveError::IllConditioned`] when the bound exceeds the limit. The check is cheap (the
//! weights are needed anyway) and never refuses a node set whose Lebesgue constant is below
//! the limit; it can accept node sets whose constant is above it (the bound is loose by ~50×
//! for equispaced nodes, where refusal starts at degree 23, Λ₂₃ ≈ 7e4). Callers who want the
//! Runge phenomenon (demonstrations, benches) pass [`Conditioning::Allow`].

use crate::interp::{Interpolant, validate, validate_nodes};
use crate::{CurveError, Result, Vector};

/// The default largest accepted lower bound on the Lebesgue constant.
pub const DEFAULT_MAX_LEBESGUE: f64 = 1e3;

/// What to do when the nodes make interpolation ill-conditioned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Conditioning {
    /// Refuse with [`CurveError::IllConditioned`] when the certified lower bound on the
    /// Lebesgue constant exceeds `max_lebesgue`.
    Refuse {
        /// The largest accepted lower bound.
        max_lebesgue: f64,
    },
    /// Build the interpolant whatever the nodes (demonstrations of the Runge phenomenon).
    Allow,
}

impl Default for Conditioning {
    fn default() -> Self {
        Self::Refuse {
            max_lebesgue: DEFAULT_MAX_LEBESGUE,
        }
    }
}

/// Runge's function `1/(1 + 25x²)` on [−1, 1], the course's example.
pub fn runge(x: f64) -> f64 {
    1.0 / (1.0 + 25.0 * x * x)
}

/// The derivative of [`runge`], `−50x/(1 + 25x²)²`.
pub fn runge_deriv(x: f64) -> f64 {
    let d = 1.0 + 25.0 * x * x;
    -50.0 * x / (d * d)
}

/// The largest `n` the node generators accept (2²⁴: 128 MiB of nodes); [`try_equispaced`],
/// [`try_chebyshev_points`] and [`try_chebyshev_roots`] refuse more with
/// [`CurveError::TooLarge`].
pub const MAX_NODES: usize = 1 << 24;

/// The largest degree [`Barycentric::chebyshev`] accepts (2¹⁶, Chebfun's default maximum of
/// 65 537 points): its set-up computes the node derivatives in O(n²), ~4·10⁹ operations there.
pub const MAX_CHEBYSHEV_DEGREE: usize = 1 << 16;

fn check_node_count(n: usize, what: &'static str, limit: usize) -> Result<()> {
    if n > limit {
        Err(CurveError::TooLarge {
            what,
            requested: n,
            limit,
        })
    } else {
        Ok(())
    }
}

/// [`equispaced`], refusing `n > MAX_NODES` with [`CurveError::TooLarge`].
pub fn try_equispaced(n: usize, a: f64, b: f64) -> Result<Vec<f64>> {
    check_node_count(n, "equispaced nodes", MAX_NODES)?;
    Ok(equispaced_unchecked(n, a, b))
}

/// [`chebyshev_points`], refusing `n > MAX_NODES` with [`CurveError::TooLarge`].
pub fn try_chebyshev_points(n: usize, a: f64, b: f64) -> Result<Vec<f64>> {
    check_node_count(n, "Chebyshev points", MAX_NODES)?;
    Ok(chebyshev_points_unchecked(n, a, b))
}

/// [`chebyshev_roots`], refusing `n > MAX_NODES` with [`CurveError::TooLarge`].
pub fn try_chebyshev_roots(n: usize, a: f64, b: f64) -> Result<Vec<f64>> {
    check_node_count(n, "Chebyshev roots", MAX_NODES)?;
    Ok(chebyshev_roots_unchecked(n, a, b))
}

/// `n + 1` equispaced nodes on `[a, b]`, endpoints exact.
///
/// # Panics
///
/// When `n > MAX_NODES` (`usize::MAX` used to abort on a capacity overflow); see
/// [`try_equispaced`] for the fallible twin.
pub fn equispaced(n: usize, a: f64, b: f64) -> Vec<f64> {
    assert!(n <= MAX_NODES, "equispaced: n = {n} exceeds MAX_NODES");
    equispaced_unchecked(n, a, b)
}

fn equispaced_unchecked(n: usize, a: f64, b: f64) -> Vec<f64> {
    if n == 0 {
        return vec![0.5 * (a + b)];
    }
    (0..=n)
        .map(|j| {
            let t = j as f64 / n as f64;
            a * (1.0 - t) + b * t
        })
        .collect()
}

/// The `n + 1` Chebyshev points of the second kind (the extrema of Tₙ) on `[a, b]`,
/// increasing, endpoints included. Computed as `sin(π(2j−n)/(2n))` so that the set is exactly
/// symmetric (Trefethen, ATAP ch. 2).
///
/// # Panics
///
/// When `n > MAX_NODES`; see [`try_chebyshev_points`].
pub fn chebyshev_points(n: usize, a: f64, b: f64) -> Vec<f64> {
    assert!(
        n <= MAX_NODES,
        "chebyshev_points: n = {n} exceeds MAX_NODES"
    );
    chebyshev_points_unchecked(n, a, b)
}

fn chebyshev_points_unchecked(n: usize, a: f64, b: f64) -> Vec<f64> {
    if n == 0 {
        return vec![0.5 * (a + b)];
    }
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    (0..=n)
        .map(|j| {
            if j == 0 {
                a
            } else if j == n {
                b
            } else {
                let s =
                    (core::f64::consts::PI * (2.0 * j as f64 - n as f64) / (2.0 * n as f64)).sin();
                mid + half * s
            }
        })
        .collect()
}

/// The `n + 1` Chebyshev points of the first kind (the roots of Tₙ₊₁) on `[a, b]`, increasing,
/// endpoints excluded.
///
/// # Panics
///
/// When `n > MAX_NODES`; see [`try_chebyshev_roots`].
pub fn chebyshev_roots(n: usize, a: f64, b: f64) -> Vec<f64> {
    assert!(n <= MAX_NODES, "chebyshev_roots: n = {n} exceeds MAX_NODES");
    chebyshev_roots_unchecked(n, a, b)
}

fn chebyshev_roots_unchecked(n: usize, a: f64, b: f64) -> Vec<f64> {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    let m = (n + 1) as f64;
    (0..=n)
        .map(|j| {
            let s = (core::f64::consts::PI * (2.0 * j as f64 + 1.0 - m) / (2.0 * m)).sin();
            mid + half * s
        })
        .collect()
}

/// Barycentric weights `wⱼ = 1/Πₖ≠ⱼ (xⱼ − xₖ)` for arbitrary distinct nodes, each factor
/// scaled by `4/(b − a)` (the inverse logarithmic capacity of the interval) so that the
/// products neither overflow nor underflow for well-spread nodes; a common scale factor does
/// not change the interpolant.
pub fn barycentric_weights(xs: &[f64]) -> Vec<f64> {
    let n = xs.len();
    if n < 2 {
        return vec![1.0; n];
    }
    let c = 4.0 / (xs[n - 1] - xs[0]);
    (0..n)
        .map(|j| {
            let p: f64 = (0..n)
                .filter(|&k| k != j)
                .map(|k| (xs[j] - xs[k]) * c)
                .product();
            1.0 / p
        })
        .collect()
}

/// The certified lower bound `(max|wⱼ|/min|wⱼ|)/(2n²)` on the Lebesgue constant of the nodes
/// with barycentric weights `w` (n = `w.len() − 1`); 1 for a single node, ∞ when the weights
/// overflowed or underflowed.
pub fn lebesgue_lower_bound(weights: &[f64]) -> f64 {
    if weights.len() < 2 {
        return 1.0;
    }
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for w in weights {
        let a = w.abs();
        lo = lo.min(a);
        hi = hi.max(a);
    }
    if !(lo > 0.0 && hi.is_finite()) {
        return f64::INFINITY;
    }
    let n = (weights.len() - 1) as f64;
    hi / lo / (2.0 * n * n)
}

fn check_conditioning(weights: &[f64], conditioning: Conditioning) -> Result<f64> {
    let bound = lebesgue_lower_bound(weights);
    let degree = weights.len().saturating_sub(1);
    match conditioning {
        // NaN limits or bounds refuse as well.
        Conditioning::Refuse { max_lebesgue }
            if !matches!(
                bound.partial_cmp(&max_lebesgue),
                Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
            ) =>
        {
            Err(CurveError::IllConditioned {
                degree,
                lebesgue_lower_bound: bound,
                limit: max_lebesgue,
            })
        }
        // Even when allowed, weights that overflowed cannot be evaluated.
        _ if bound.is_infinite() => Err(CurveError::IllConditioned {
            degree,
            lebesgue_lower_bound: bound,
            limit: f64::INFINITY,
        }),
        _ => Ok(bound),
    }
}

/// The Lebesgue function `L(x) = Σ|ℓⱼ(x)| = Σ|wⱼ/(x−xⱼ)| / |Σ wⱼ/(x−xⱼ)|`.
fn lebesgue_function(xs: &[f64], w: &[f64], x: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (xj, wj) in xs.iter().zip(w) {
        let d = x - xj;
        if d == 0.0 {
            return 1.0;
        }
        let c = wj / d;
        num += c.abs();
        den += c;
    }
    num / den.abs()
}

/// The outcome of [`lebesgue_constant_below`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LebesgueCheck {
    /// `Λ ≤ bound` is proven; the largest sample seen (a lower bound on Λ) is carried.
    Below {
        /// The largest Lebesgue-function sample (≤ Λ).
        max_sample: f64,
    },
    /// A sample exceeds the bound: `Λ ≥ value > bound`, proven.
    Exceeded {
        /// The sample value.
        value: f64,
    },
    /// The evaluation budget ran out first (or the weights over/underflowed).
    Undecided,
}

/// Proves `Λ ≤ bound` for the nodes `xs` (over `[x₀, xₙ]`), or disproves it, or gives up
/// after `max_evals` evaluations of the Lebesgue function (see [`LebesgueCheck`]).
///
/// Why it is a proof: on each gap between nodes, `L = Σ σⱼℓⱼ` with fixed signs, a
/// polynomial of degree n with `|L| ≤ Λ` on the whole interval; Bernstein's inequality for
/// the trigonometric polynomial `θ ↦ q(mid + half·cos θ)` gives `|dq/dθ| ≤ n·Λ`, so
/// `L(cos θ)` is `nΛ`-Lipschitz in θ. If Λ were attained in a θ-interval of width Δ whose
/// end samples are at most `m`, then `Λ ≤ m + nΛΔ/2`, i.e. `Λ ≤ m/(1 − nΔ/2)`. Intervals
/// are bisected until that is `≤ bound` for every one. Samples are inflated by `(1 + 4nε)`
/// for the rounding of the n-term sums.
pub fn lebesgue_constant_below(xs: &[f64], bound: f64, max_evals: usize) -> Result<LebesgueCheck> {
    validate_nodes(xs, "Lebesgue constant", 1)?;
    let n = xs.len() - 1;
    let verdict = |value: f64| {
        if value <= bound {
            LebesgueCheck::Below { max_sample: value }
        } else {
            LebesgueCheck::Exceeded { value }
        }
    };
    if n == 0 {
        return Ok(verdict(1.0));
    }
    let w = barycentric_weights(xs);
    if lebesgue_lower_bound(&w).is_infinite() {
        return Ok(LebesgueCheck::Undecided);
    }
    let (a, b) = (xs[0], xs[n]);
    let (mid, half) = (0.5 * a + 0.5 * b, 0.5 * b - 0.5 * a);
    let inflate = 1.0 + 4.0 * n as f64 * f64::EPSILON;
    let l = |theta: f64| {
        let x = (mid + half * theta.cos()).clamp(a, b);
        lebesgue_function(xs, &w, x) * inflate
    };
    // Start from 4 samples per gap (θ spacing π/(4n)).
    let start = 4 * n;
    let d0 = core::f64::consts::PI / start as f64;
    let mut values: Vec<f64> = (0..=start).map(|i| l(i as f64 * d0)).collect();
    let mut evals = values.len();
    let mut max_sample = values.iter().copied().fold(1.0f64, f64::max);
    // NaN samples count as exceeding (`is_le` is false for NaN).
    if !max_sample.partial_cmp(&bound).is_some_and(|o| o.is_le()) {
        return Ok(LebesgueCheck::Exceeded { value: max_sample });
    }
    let mut stack: Vec<(f64, f64, f64, f64)> = (0..start)
        .map(|i| (i as f64 * d0, (i + 1) as f64 * d0, values[i], values[i + 1]))
        .collect();
    values.clear();
    while let Some((t0, t1, v0, v1)) = stack.pop() {
        let slack = n as f64 * (t1 - t0) / 2.0;
        if slack < 1.0 && v0.max(v1) / (1.0 - slack) <= bound {
            continue;
        }
        if evals >= max_evals {
            return Ok(LebesgueCheck::Undecided);
        }
        let tm = 0.5 * (t0 + t1);
        let vm = l(tm);
        evals += 1;
        if !vm.partial_cmp(&bound).is_some_and(|o| o.is_le()) {
            return Ok(LebesgueCheck::Exceeded { value: vm });
        }
        max_sample = max_sample.max(vm);
        stack.push((t0, tm, v0, vm));
        stack.push((tm, t1, vm, v1));
    }
    Ok(LebesgueCheck::Below { max_sample })
}

/// The Lebesgue constant `Λ = max over [x₀, xₙ] of Σ|ℓⱼ(x)|` of the nodes `xs`.
///
/// Each gap between consecutive nodes is sampled at 8 interior points and the best sample is
/// refined by 40 golden-section steps (the bracket shrinks to 0.618⁴⁰ ≈ 4e-9 of the gap;
/// near a smooth maximum the value is then correct to ~1e-17 relative, far below rounding). The
/// result is a lower bound on the true maximum up to rounding. Cost O(n²·48).
pub fn lebesgue_constant(xs: &[f64]) -> Result<f64> {
    validate_nodes(xs, "Lebesgue constant", 1)?;
    if xs.len() == 1 {
        return Ok(1.0);
    }
    let w = barycentric_weights(xs);
    if lebesgue_lower_bound(&w).is_infinite() {
        return Err(CurveError::IllConditioned {
            degree: xs.len() - 1,
            lebesgue_lower_bound: f64::INFINITY,
            limit: f64::INFINITY,
        });
    }
    let l = |x: f64| lebesgue_function(xs, &w, x);
    let mut best = 1.0f64;
    const SAMPLES: usize = 8;
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    for g in xs.windows(2) {
        let (a, b) = (g[0], g[1]);
        let h = (b - a) / (SAMPLES + 1) as f64;
        let mut k_best = 1;
        let mut v_best = f64::NEG_INFINITY;
        for k in 1..=SAMPLES {
            let v = l(a + k as f64 * h);
            if v > v_best {
                v_best = v;
                k_best = k;
            }
        }
        // Golden-section search on the bracket around the best sample.
        let (mut lo, mut hi) = (a + (k_best - 1) as f64 * h, a + (k_best + 1) as f64 * h);
        let mut x1 = hi - INV_PHI * (hi - lo);
        let mut x2 = lo + INV_PHI * (hi - lo);
        let (mut f1, mut f2) = (l(x1), l(x2));
        for _ in 0..40 {
            if f1 < f2 {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + INV_PHI * (hi - lo);
                f2 = l(x2);
            } else {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - INV_PHI * (hi - lo);
                f1 = l(x1);
            }
        }
        best = best.max(v_best).max(f1).max(f2);
    }
    Ok(best)
}

/// Polynomial interpolation by the second barycentric formula (Berrut & Trefethen 2004).
#[derive(Debug, Clone, PartialEq)]
pub struct Barycentric<V> {
    xs: Vec<f64>,
    ys: Vec<V>,
    weights: Vec<f64>,
    /// p'(xⱼ), from the differentiation matrix: p' has degree n − 1, so interpolating these
    /// values with the same weights *is* p', and stays stable next to the nodes where the
    /// direct formula Σwⱼ(p − yⱼ)/(x − xⱼ)² cancels catastrophically.
    dys: Vec<V>,
    lebesgue_lower_bound: f64,
}

impl<V: Vector> Barycentric<V> {
    /// The interpolating polynomial of degree ≤ n through the n+1 points, under the default
    /// [`Conditioning`] policy (refuses ill-conditioned node sets, see the module docs).
    pub fn new(xs: &[f64], ys: &[V]) -> Result<Self> {
        Self::with_conditioning(xs, ys, Conditioning::default())
    }

    /// As [`Barycentric::new`] with an explicit conditioning policy.
    pub fn with_conditioning(xs: &[f64], ys: &[V], conditioning: Conditioning) -> Result<Self> {
        validate(xs, ys, "polynomial interpolation", 1)?;
        let weights = barycentric_weights(xs);
        let lebesgue_lower_bound = check_conditioning(&weights, conditioning)?;
        let dys = node_derivatives(xs, ys, &weights);
        Ok(Self {
            xs: xs.to_vec(),
            ys: ys.to_vec(),
            weights,
            dys,
            lebesgue_lower_bound,
        })
    }

    /// Interpolates `f` at the n+1 Chebyshev points of the second kind on `[a, b]`, with the
    /// closed-form weights `(−1)ʲδⱼ` (δ = ½ at the ends, 1 inside), O(n) set-up. Always well
    /// conditioned (Λₙ ≤ (2/π)log(n+1)+1). Degrees above [`MAX_CHEBYSHEV_DEGREE`] are
    /// [`CurveError::TooLarge`].
    pub fn chebyshev(n: usize, a: f64, b: f64, f: impl Fn(f64) -> V) -> Result<Self> {
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(CurveError::InvalidArgument(
                "Chebyshev interval must be finite with a < b",
            ));
        }
        check_node_count(n, "Chebyshev degree", MAX_CHEBYSHEV_DEGREE)?;
        let xs = chebyshev_points_unchecked(n, a, b);
        let ys: Vec<V> = xs.iter().map(|&x| f(x)).collect();
        validate(&xs, &ys, "Chebyshev interpolation", 1)?;
        let weights: Vec<f64> = (0..=n)
            .map(|j| {
                let s = if j % 2 == 0 { 1.0 } else { -1.0 };
                if n > 0 && (j == 0 || j == n) {
                    0.5 * s
                } else {
                    s
                }
            })
            .collect();
        let lebesgue_lower_bound = lebesgue_lower_bound(&weights);
        let dys = node_derivatives(&xs, &ys, &weights);
        Ok(Self {
            xs,
            ys,
            weights,
            dys,
            lebesgue_lower_bound,
        })
    }

    /// The nodes.
    pub fn nodes(&self) -> &[f64] {
        &self.xs
    }

    /// The barycentric weights (up to a common factor).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The certified lower bound on the nodes' Lebesgue constant (see the module docs); a
    /// caller who chose [`Conditioning::Allow`] can warn with it.
    pub fn lebesgue_lower_bound(&self) -> f64 {
        self.lebesgue_lower_bound
    }

    /// The polynomial degree bound n.
    pub fn degree(&self) -> usize {
        self.xs.len() - 1
    }
}

/// p'(xᵢ) = Σⱼ≠ᵢ (wⱼ/wᵢ)(yⱼ − yᵢ)/(xᵢ − xⱼ), the rows of the differentiation matrix
/// (Berrut & Trefethen 2004, §9), O(n²).
fn node_derivatives<V: Vector>(xs: &[f64], ys: &[V], w: &[f64]) -> Vec<V> {
    let n = xs.len();
    (0..n)
        .map(|i| {
            (0..n).filter(|&j| j != i).fold(V::zero(), |acc, j| {
                let dij = w[j] / w[i] / (xs[i] - xs[j]);
                acc.plus_scaled(ys[j].minus(ys[i]), dij)
            })
        })
        .collect()
}

/// The second barycentric formula on values `ys`.
fn barycentric_eval<V: Vector>(xs: &[f64], ys: &[V], w: &[f64], x: f64) -> V {
    let mut num = V::zero();
    let mut den = 0.0;
    for ((xj, yj), wj) in xs.iter().zip(ys).zip(w) {
        let d = x - xj;
        // At a node the formula is 0/0: return the datum, which also makes the interpolant
        // reproduce the data exactly. A weight/distance overflow means x is a node to
        // working precision.
        if d == 0.0 {
            return *yj;
        }
        let c = wj / d;
        if !c.is_finite() {
            return *yj;
        }
        num = num.plus_scaled(*yj, c);
        den += c;
    }
    num.div_by(den)
}

impl<V: Vector> Interpolant<V> for Barycentric<V> {
    fn eval(&self, x: f64) -> V {
        barycentric_eval(&self.xs, &self.ys, &self.weights, x)
    }

    fn deriv(&self, x: f64) -> V {
        barycentric_eval(&self.xs, &self.dys, &self.weights, x)
    }

    fn domain(&self) -> (f64, f64) {
        (self.xs[0], self.xs[self.xs.len() - 1])
    }
}

/// The course's polynomial interpolation: solve the Vandermonde system `Σₖ aₖ xᵢᵏ = yᵢ` for the
/// monomial coefficients `a₀ … aₙ` (Gaussian elimination with partial pivoting), evaluate by
/// Horner. Exponentially ill-conditioned; kept as the naive reference for [`Barycentric`].
#[derive(Debug, Clone, PartialEq)]
pub struct Vandermonde<V> {
    coefficients: Vec<V>,
    domain: (f64, f64),
}

impl<V: Vector> Vandermonde<V> {
    /// Solves for the coefficients under the default [`Conditioning`] policy.
    pub fn new(xs: &[f64], ys: &[V]) -> Result<Self> {
        Self::with_conditioning(xs, ys, Conditioning::default())
    }

    /// As [`Vandermonde::new`] with an explicit conditioning policy (the check is on the
    /// nodes, as for [`Barycentric`]; the Vandermonde matrix adds its own ill-conditioning).
    pub fn with_conditioning(xs: &[f64], ys: &[V], conditioning: Conditioning) -> Result<Self> {
        validate(xs, ys, "polynomial interpolation", 1)?;
        check_conditioning(&barycentric_weights(xs), conditioning)?;
        let n = xs.len();
        // Row-major n×n matrix of powers; the right-hand side carries the vector values.
        let mut m: Vec<f64> = Vec::with_capacity(n * n);
        for &x in xs {
            let mut p = 1.0;
            for _ in 0..n {
                m.push(p);
                p *= x;
            }
        }
        let mut rhs = ys.to_vec();
        for col in 0..n {
            let pivot = (col..n)
                .max_by(|&a, &b| m[a * n + col].abs().total_cmp(&m[b * n + col].abs()))
                .unwrap_or(col);
            if m[pivot * n + col] == 0.0 || !m[pivot * n + col].is_finite() {
                return Err(CurveError::Singular);
            }
            if pivot != col {
                for k in 0..n {
                    m.swap(pivot * n + k, col * n + k);
                }
                rhs.swap(pivot, col);
            }
            let d = m[col * n + col];
            for row in col + 1..n {
                let f = m[row * n + col] / d;
                if f != 0.0 {
                    for k in col..n {
                        m[row * n + k] -= f * m[col * n + k];
                    }
                    rhs[row] = rhs[row].plus_scaled(rhs[col], -f);
                }
            }
        }
        let mut coefficients = vec![V::zero(); n];
        for row in (0..n).rev() {
            let mut acc = rhs[row];
            for k in row + 1..n {
                acc = acc.plus_scaled(coefficients[k], -m[row * n + k]);
            }
            coefficients[row] = acc.div_by(m[row * n + row]);
        }
        if coefficients.iter().any(|c| !c.is_finite_value()) {
            return Err(CurveError::Singular);
        }
        Ok(Self {
            coefficients,
            domain: (xs[0], xs[n - 1]),
        })
    }

    /// The monomial coefficients `a₀ … aₙ` of `a₀ + a₁x + … + aₙxⁿ`.
    pub fn coefficients(&self) -> &[V] {
        &self.coefficients
    }
}

impl<V: Vector> Interpolant<V> for Vandermonde<V> {
    fn eval(&self, x: f64) -> V {
        self.coefficients
            .iter()
            .rev()
            .fold(V::zero(), |acc, c| acc.scaled(x).plus(*c))
    }

    fn deriv(&self, x: f64) -> V {
        let n = self.coefficients.len();
        (1..n).rev().fold(V::zero(), |acc, k| {
            acc.scaled(x).plus_scaled(self.coefficients[k], k as f64)
        })
    }

    fn domain(&self) -> (f64, f64) {
        self.domain
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{assert_close, load};

    fn max_error(p: &impl Interpolant<f64>, f: impl Fn(f64) -> f64, samples: usize) -> f64 {
        (0..=samples)
            .map(|k| {
                let x = -1.0 + 2.0 * k as f64 / samples as f64;
                (p.eval(x) - f(x)).abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn barycentric_matches_scipy() {
        let r = load();
        for set in ["A", "C"] {
            let (xs, ys) = (r.data(set, "x"), r.data(set, "y"));
            let p = Barycentric::new(xs, ys).unwrap();
            let case = format!("barycentric_{set}");
            for &(x, y, _) in r.evals(&case) {
                assert_close(&case, x, p.eval(x), y);
            }
        }
    }

    #[test]
    fn chebyshev_constructor_matches_general_weights() {
        // The closed-form weights (−1)ʲδⱼ and the O(n²) products describe the same polynomial;
        // both evaluations are backward stable on these nodes (Λ₂₀ ≈ 2.9), so they agree to a
        // few ulp of the values (≤ 1): 1e-14.
        let p = Barycentric::chebyshev(20, -1.0, 1.0, runge).unwrap();
        let q = Barycentric::new(
            p.nodes(),
            &p.nodes().iter().map(|&x| runge(x)).collect::<Vec<_>>(),
        )
        .unwrap();
        for k in 0..=100 {
            let x = -1.0 + 0.02 * k as f64 + 1e-3;
            assert!((p.eval(x) - q.eval(x)).abs() < 1e-14, "{x}");
        }
    }

    #[test]
    fn polynomials_reproduce_data_at_nodes() {
        let xs = chebyshev_points(12, -2.0, 3.0);
        let ys: Vec<f64> = xs.iter().map(|x| (x * 1.3).sin() + 2.0).collect();
        let b = Barycentric::new(&xs, &ys).unwrap();
        let v = Vandermonde::new(&xs, &ys).unwrap();
        for (x, y) in xs.iter().zip(&ys) {
            // The barycentric form returns the datum itself at a node.
            assert_eq!(b.eval(*x), *y);
            // Vandermonde: cond(V) for 13 Chebyshev nodes on [−2, 3] is ~1e6 (measured: the
            // node residuals are ≤ 3e-13), so 1e-10 leaves a 300× margin.
            assert!((v.eval(*x) - y).abs() < 1e-10, "{x}");
        }
    }

    #[test]
    fn polynomials_interpolate_vector_values() {
        // Points (DVec2) interpolate componentwise: bit-identical to two scalar interpolants.
        let xs = [0.0, 0.5, 1.5, 2.0];
        let pts = [
            glam::DVec2::new(0.0, 1.0),
            glam::DVec2::new(1.0, -1.0),
            glam::DVec2::new(2.0, 0.5),
            glam::DVec2::new(3.0, 3.0),
        ];
        let p = Barycentric::new(&xs, &pts).unwrap();
        let px = Barycentric::new(&xs, &pts.map(|p| p.x)).unwrap();
        let py = Barycentric::new(&xs, &pts.map(|p| p.y)).unwrap();
        for x in [0.1, 0.7, 1.9, 2.5] {
            assert_eq!(p.eval(x), glam::DVec2::new(px.eval(x), py.eval(x)));
        }
    }

    #[test]
    fn vandermonde_is_exponentially_worse_than_barycentric() {
        // Runge's function on 101 Chebyshev points: the barycentric error is the
        // interpolation error ≈ ρ⁻¹⁰⁰ ≈ 2.4e-9 (ρ ≈ 1.22, see the convergence test), while the
        // monomial coefficients grow like 5ᵏ and cancel: the Vandermonde solve stalls near 1e-3.
        let p = Barycentric::chebyshev(100, -1.0, 1.0, runge).unwrap();
        let ys: Vec<f64> = p.nodes().iter().map(|&x| runge(x)).collect();
        let v = Vandermonde::with_conditioning(p.nodes(), &ys, Conditioning::Allow).unwrap();
        let eb = max_error(&p, runge, 2000);
        let ev = max_error(&v, runge, 2000);
        // Measured: eb ≈ 2.3e-9, ev ≈ 2.3e-3 (a million times worse).
        assert!(eb < 1e-8, "barycentric {eb:e}");
        assert!(ev > 1e4 * eb, "vandermonde {ev:e} vs barycentric {eb:e}");
    }

    #[test]
    fn derivative_matches_analytic() {
        // d/dx of the degree-30 Chebyshev interpolant of sin(3x): the interpolation error of
        // sin(3x) at degree 30 is ~3³¹/(2³⁰·31!) ≈ 1e-25, so the derivative error is rounding
        // amplified by the differentiation (≈ n² ε ≈ 2e-13): 1e-11.
        let f = |x: f64| (3.0 * x).sin();
        let p = Barycentric::chebyshev(30, -1.0, 1.0, f).unwrap();
        for k in 0..=40 {
            let x = -1.0 + 0.05 * k as f64;
            let d = p.deriv(x);
            assert!((d - 3.0 * (3.0 * x).cos()).abs() < 1e-11, "{x}: {d}");
        }
        let v = Vandermonde::new(&[0.0, 1.0, 2.0], &[1.0f64, 2.0, 5.0]).unwrap();
        // x² + 1 exactly: coefficients are small integers recovered to rounding.
        assert!((v.deriv(1.5) - 3.0).abs() < 1e-13);
    }

    #[test]
    fn lebesgue_constant_small_cases_are_exact() {
        // Two nodes: linear interpolation, Λ = 1. Three nodes −1, 0, 1: Λ = 5/4 at x = ±1/2.
        // The golden-section refinement locates the maximum within 4e-9 of the gap, where
        // the quadratic loss is ~1e-17: 1e-12 is generous.
        assert!((lebesgue_constant(&[-1.0, 1.0]).unwrap() - 1.0).abs() < 1e-12);
        assert!((lebesgue_constant(&[-1.0, 0.0, 1.0]).unwrap() - 1.25).abs() < 1e-12);
    }

    #[test]
    fn lebesgue_constant_chebyshev_bound_holds_to_degree_1000() {
        // Certified, not estimated: lebesgue_constant_below proves Λₙ ≤ (2/π)log(n+1)+1 by
        // a Lipschitz (Bernstein) argument with adaptive bisection, which refines only near
        // each gap's maximum (~π²/(2√g) intervals per gap for a relative room g below the
        // bound). Each certificate costs ~22n evaluations of O(n) (measured: 22 241 at
        // n = 1000), so all n ≤ 1000 would be ~7e9 operations, minutes in the unoptimised
        // test profile (this crate has no opt-level override). Tested: every n ≤ 128, then
        // 200, 256, 400, 500, 700 and 1000 (~1 s).
        let mut ns: Vec<usize> = (1..=128).collect();
        ns.extend([200, 256, 400, 500, 700, 1000]);
        for n in ns {
            let xs = chebyshev_points(n, -1.0, 1.0);
            let bound = 2.0 / core::f64::consts::PI * ((n + 1) as f64).ln() + 1.0;
            // Measured ≤ 23n evaluations (n = 1000: 22 241); the budget is 100n.
            let check = lebesgue_constant_below(&xs, bound, 100 * n).unwrap();
            let LebesgueCheck::Below { max_sample } = check else {
                panic!("n = {n}: Λ ≤ {bound} not proven: {check:?}");
            };
            // Not vacuous: the samples (lower bounds on Λ) come close to the bound. Measured
            // gaps run from 0.449 (n = 2, Λ = 5/4 exactly) down to 0.038 (n = 1000,
            // Λ = 5.3601); 0.5 leaves room for the samples' own shortfall below Λ.
            assert!(
                max_sample >= bound - 0.5,
                "n = {n}: {max_sample} vs {bound}"
            );
        }
        // A node set that breaks the bound is caught: equispaced degree 20 (Λ ≈ 1.1e4).
        let eq = lebesgue_constant_below(&equispaced(20, -1.0, 1.0), 3.0, 10_000).unwrap();
        assert!(matches!(eq, LebesgueCheck::Exceeded { value } if value > 3.0));
    }

    #[test]
    fn lebesgue_constant_equispaced_grows_like_2_to_the_n() {
        for n in 1..=30 {
            let l = lebesgue_constant(&equispaced(n, -1.0, 1.0)).unwrap();
            let lower = 2f64.powi(n as i32 - 2) / (n * n) as f64;
            assert!(l > lower, "n = {n}: Λ = {l} ≤ {lower}");
        }
    }

    #[test]
    fn lebesgue_lower_bound_is_certified() {
        // The weight-ratio bound used by the conditioning policy never exceeds the measured
        // constant, on equispaced, Chebyshev and clustered random nodes.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [1, 2, 3, 5, 8, 13, 21, 30] {
            let mut random: Vec<f64> = (0..=n).map(|_| 2.0 * uniform() - 1.0).collect();
            random.sort_by(f64::total_cmp);
            for xs in [
                equispaced(n, -1.0, 1.0),
                chebyshev_points(n, -1.0, 1.0),
                random,
            ] {
                let lb = lebesgue_lower_bound(&barycentric_weights(&xs));
                let l = lebesgue_constant(&xs).unwrap();
                assert!(lb <= l, "n = {n}: bound {lb} > Λ {l}");
            }
        }
    }

    #[test]
    fn runge_equispaced_degree_50_explodes_and_is_refused_by_default() {
        let xs = equispaced(50, -1.0, 1.0);
        let ys: Vec<f64> = xs.iter().map(|&x| runge(x)).collect();
        match Barycentric::new(&xs, &ys) {
            Err(CurveError::IllConditioned {
                degree,
                lebesgue_lower_bound,
                limit,
            }) => {
                assert_eq!(degree, 50);
                assert!(lebesgue_lower_bound > limit);
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
        assert!(matches!(
            Vandermonde::new(&xs, &ys),
            Err(CurveError::IllConditioned { .. })
        ));
        let p = Barycentric::with_conditioning(&xs, &ys, Conditioning::Allow).unwrap();
        let worst = max_error(&p, runge, 4000);
        assert!(worst > 1e5, "max error {worst:e}");
    }

    #[test]
    fn conditioning_policy_thresholds_are_as_documented() {
        // The module docs promise: equispaced accepted up to degree 22, refused from 23;
        // Chebyshev accepted at degree 1000.
        let eq = |n: usize| {
            let xs = equispaced(n, -1.0, 1.0);
            Barycentric::new(&xs, &xs.clone())
        };
        assert!(eq(22).is_ok());
        assert!(matches!(
            eq(23),
            Err(CurveError::IllConditioned { degree: 23, .. })
        ));
        let xs = chebyshev_points(1000, -1.0, 1.0);
        let p = Barycentric::new(&xs, &xs).unwrap();
        assert!(p.lebesgue_lower_bound() < 1.0);
        // A user limit applies too.
        let strict = Conditioning::Refuse { max_lebesgue: 1.0 };
        let xs = equispaced(10, -1.0, 1.0);
        assert!(Barycentric::with_conditioning(&xs, &xs, strict).is_err());
    }

    #[test]
    fn chebyshev_interpolation_of_runge_converges_geometrically() {
        // Runge's function is analytic inside the Bernstein ellipse through its poles ±i/5,
        // ρ = 1/5 + √(1 + 1/25) ≈ 1.2198, so the error decays like ρ⁻ⁿ: from n = 40 to 80 by
        // ρ⁻⁴⁰ ≈ 3.5e-4. With simple poles on the ellipse the error is K·ρ⁻ⁿ·(1 + O(1/n)) for
        // even n, so e80/(e40·ρ⁻⁴⁰) → 1: measured 0.9957 (e40 = 3.399e-4, e80 = 1.196e-7).
        // Assert it within 5% of 1 (an O(1/n) correction of ~1/40 with margin), both ways.
        let rho = 0.2 + (1.0f64 + 0.04).sqrt();
        let err = |n| {
            max_error(
                &Barycentric::chebyshev(n, -1.0, 1.0, runge).unwrap(),
                runge,
                2000,
            )
        };
        let (e40, e80) = (err(40), err(80));
        let ratio = e80 / (e40 * rho.powi(-40));
        assert!((0.95..1.05).contains(&ratio), "{e40:e} → {e80:e}: {ratio}");
        assert!(e80 < 1e-6);
        // The course's picture: at degree 9 the Chebyshev fix beats equispaced nodes.
        let xs = equispaced(9, -1.0, 1.0);
        let ys: Vec<f64> = xs.iter().map(|&x| runge(x)).collect();
        let eq9 = max_error(&Barycentric::new(&xs, &ys).unwrap(), runge, 2000);
        // At degree 9 (10 nodes, none at the peak x = 0) both miss the peak by about 0.3
        // (measured: Chebyshev 0.319, equispaced 0.300): the fix shows at the ends, not in
        // the max norm. At degree 10 it shows everywhere (measured 0.132 vs 1.916).
        assert!(eq9 > 0.25 && err(9) > 0.25);
        let xs = equispaced(10, -1.0, 1.0);
        let ys: Vec<f64> = xs.iter().map(|&x| runge(x)).collect();
        let eq10 = max_error(&Barycentric::new(&xs, &ys).unwrap(), runge, 2000);
        assert!(
            err(10) < 0.1 * eq10,
            "Chebyshev {} vs equispaced {eq10}",
            err(10)
        );
    }

    #[test]
    fn nodes_have_the_documented_shape() {
        let c = chebyshev_points(8, -1.0, 1.0);
        assert_eq!((c[0], c[8]), (-1.0, 1.0));
        for j in 0..=8 {
            // Exact symmetry from the sine form.
            assert_eq!(c[j], -c[8 - j]);
            // Agreement with −cos(jπ/n) to rounding (≤ 2 ulp of 1).
            assert!((c[j] + (j as f64 * core::f64::consts::PI / 8.0).cos()).abs() < 5e-16);
        }
        let r = chebyshev_roots(4, 0.0, 2.0);
        assert!(r.iter().all(|&x| x > 0.0 && x < 2.0));
        assert_eq!(equispaced(4, 1.0, 3.0), vec![1.0, 1.5, 2.0, 2.5, 3.0]);
    }

    #[test]
    fn node_counts_have_a_documented_maximum() {
        // usize::MAX used to panic (capacity overflow in 0..=n).
        for n in [MAX_CHEBYSHEV_DEGREE + 1, usize::MAX] {
            assert!(matches!(
                Barycentric::chebyshev(n, -1.0, 1.0, |x| x),
                Err(CurveError::TooLarge {
                    limit: MAX_CHEBYSHEV_DEGREE,
                    ..
                })
            ));
        }
        for n in [MAX_NODES + 1, usize::MAX] {
            for r in [
                try_equispaced(n, 0.0, 1.0),
                try_chebyshev_points(n, 0.0, 1.0),
                try_chebyshev_roots(n, 0.0, 1.0),
            ] {
                assert!(matches!(
                    r,
                    Err(CurveError::TooLarge {
                        limit: MAX_NODES,
                        ..
                    })
                ));
            }
        }
        assert_eq!(
            try_equispaced(4, 0.0, 1.0).unwrap(),
            equispaced(4, 0.0, 1.0)
        );
        assert_eq!(
            try_chebyshev_points(7, -2.0, 3.0).unwrap(),
            chebyshev_points(7, -2.0, 3.0)
        );
        assert_eq!(
            try_chebyshev_roots(7, -2.0, 3.0).unwrap(),
            chebyshev_roots(7, -2.0, 3.0)
        );
    }

    #[test]
    fn polynomials_reject_bad_input() {
        assert!(matches!(
            Barycentric::<f64>::new(&[], &[]),
            Err(CurveError::TooFewPoints { .. })
        ));
        assert!(matches!(
            Barycentric::new(&[0.0, 0.0], &[1.0, 2.0]),
            Err(CurveError::Duplicate { .. })
        ));
        assert!(matches!(
            Vandermonde::new(&[1.0, 0.0], &[1.0, 2.0]),
            Err(CurveError::NotSorted { .. })
        ));
        assert!(matches!(
            Barycentric::new(&[0.0, 1.0], &[1.0, f64::NAN]),
            Err(CurveError::NonFiniteValue { index: 1 })
        ));
        assert!(Barycentric::chebyshev(5, 1.0, 1.0, |x| x).is_err());
        assert!(lebesgue_constant(&[0.0, f64::NAN]).is_err());
    }
}
