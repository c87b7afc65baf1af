//! Typed errors: bad input data is reported, never panicked on.

/// Everything that can go wrong when building or querying a curve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurveError {
    /// The abscissae and the values have different lengths.
    #[error("{xs} abscissae but {ys} values")]
    LengthMismatch {
        /// Number of abscissae.
        xs: usize,
        /// Number of values.
        ys: usize,
    },
    /// The method needs more data points than it was given.
    #[error("{method} needs at least {needed} points, got {got}")]
    TooFewPoints {
        /// The method that refused.
        method: &'static str,
        /// Minimum number of points.
        needed: usize,
        /// Number of points given.
        got: usize,
    },
    /// An abscissa (or a 2D position) is NaN or infinite.
    #[error("abscissa {index} is not finite")]
    NonFiniteX {
        /// Index of the offending point.
        index: usize,
    },
    /// A value (ordinate, tangent, control point) is NaN or infinite.
    #[error("value {index} is not finite")]
    NonFiniteValue {
        /// Index of the offending value.
        index: usize,
    },
    /// The abscissae are not increasing.
    #[error("abscissae not increasing at index {index}: {prev} then {next}")]
    NotSorted {
        /// Index of the first abscissa smaller than its predecessor.
        index: usize,
        /// The predecessor.
        prev: f64,
        /// The offending abscissa.
        next: f64,
    },
    /// Two abscissae (or two 2D positions) are equal.
    #[error("duplicate abscissa {x} at index {index}")]
    Duplicate {
        /// Index of the second copy.
        index: usize,
        /// The repeated abscissa (first coordinate for 2D positions).
        x: f64,
    },
    /// Polynomial interpolation on these nodes amplifies data errors by more than the policy
    /// allows (see [`crate::poly::Conditioning`]).
    #[error(
        "degree-{degree} interpolation refused: Lebesgue constant ≥ {lebesgue_lower_bound:.3e} exceeds the limit {limit:.3e}; use Chebyshev nodes or Conditioning::Allow"
    )]
    IllConditioned {
        /// Polynomial degree (number of nodes − 1).
        degree: usize,
        /// A certified lower bound on the Lebesgue constant of the nodes.
        lebesgue_lower_bound: f64,
        /// The policy's limit.
        limit: f64,
    },
    /// An intermediate quantity overflowed: abscissae too close together for the data's
    /// slopes (e.g. a rise of 1 over a subnormal gap).
    #[error("{0} overflowed: abscissae too close for the data")]
    Overflow(&'static str),
    /// A linear system is singular to working precision.
    #[error("singular system")]
    Singular,
    /// The geometry is degenerate (collinear points for a plane or a triangulation, a vertical
    /// line asked for its slope, ...).
    #[error("degenerate geometry: {0}")]
    Degenerate(&'static str),
    /// An argument is out of its domain (non-positive accuracy, ...).
    #[error("invalid argument: {0}")]
    InvalidArgument(&'static str),
    /// The abscissae span `xₙ − x₀` overflows f64: piece widths and evaluations would be
    /// infinite.
    #[error("abscissa span {first} .. {last} overflows f64")]
    SpanOverflow {
        /// The first abscissa.
        first: f64,
        /// The last abscissa.
        last: f64,
    },
    /// A 2D position lies outside the range the triangulation accepts: every non-zero
    /// coordinate must satisfy `MIN ≤ |c| ≤ MAX` (spade's exact-predicate limits,
    /// [`crate::scattered::MIN_COORDINATE`] = 2⁻¹⁴² and [`crate::scattered::MAX_COORDINATE`]
    /// = 2²⁰¹).
    #[error(
        "position {index} has a coordinate {value:e} outside the accepted range: 0 or {min:e} ≤ |c| ≤ {max:e}"
    )]
    CoordinateOutOfRange {
        /// Index of the offending position.
        index: usize,
        /// The offending coordinate.
        value: f64,
        /// The smallest accepted non-zero magnitude.
        min: f64,
        /// The largest accepted magnitude.
        max: f64,
    },
    /// A function the algorithm sampled (a curve, its speed) returned NaN or ±∞.
    #[error("the curve is not finite at parameter {t}")]
    NonFiniteAt {
        /// The parameter where it was sampled.
        t: f64,
    },
    /// An adaptive algorithm spent its evaluation budget before meeting the accuracy; the
    /// best estimate so far is carried.
    #[error(
        "accuracy not reached within {evaluations} evaluations: estimate {estimate}, error estimate {error_estimate:e}"
    )]
    NotConverged {
        /// The best estimate reached.
        estimate: f64,
        /// Its heuristic error estimate (sum of the unresolved refinement differences).
        error_estimate: f64,
        /// The evaluations spent.
        evaluations: usize,
    },
    /// The output would exceed a size limit (points of a polyline, pixels of a canvas, nodes).
    #[error("{what}: {requested} exceeds the limit {limit}")]
    TooLarge {
        /// What was too large.
        what: &'static str,
        /// The size asked for, or reached when the work was stopped.
        requested: usize,
        /// The limit.
        limit: usize,
    },
}
