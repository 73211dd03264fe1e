//! Why a curve or a knot vector was refused: one variant per validity rule.

/// Which end of the knot vector a clamping error refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KnotEnd {
    /// The first `degree + 1` knots.
    Start,
    /// The last `degree + 1` knots.
    End,
}

impl std::fmt::Display for KnotEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            KnotEnd::Start => f.write_str("first"),
            KnotEnd::End => f.write_str("last"),
        }
    }
}

/// A violated NURBS validity rule. Each message names the offending field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NurbsError {
    /// `degree` is 0.
    #[error("degree = 0 is not allowed (degree must be at least 1)")]
    DegreeZero,
    /// `degree` exceeds [`MAX_DEGREE`](super::MAX_DEGREE).
    #[error("degree = {degree} exceeds the maximum degree {max}")]
    DegreeTooHigh {
        /// The degree given.
        degree: usize,
        /// [`MAX_DEGREE`](super::MAX_DEGREE).
        max: usize,
    },
    /// Fewer than `degree + 1` control points.
    #[error("points has {got} control points; degree {degree} needs at least {min}")]
    TooFewPoints {
        /// The curve degree.
        degree: usize,
        /// `degree + 1`.
        min: usize,
        /// Number of points given (or that would remain).
        got: usize,
    },
    /// More than [`MAX_CONTROL_POINTS`](super::MAX_CONTROL_POINTS) control points.
    #[error("points has {got} control points; at most {max} are allowed")]
    TooManyPoints {
        /// Number of points given (or that would result).
        got: usize,
        /// [`MAX_CONTROL_POINTS`](super::MAX_CONTROL_POINTS).
        max: usize,
    },
    /// `weights.len() != points.len()`.
    #[error("weights has {weights} entries but points has {points} (one weight per point)")]
    WeightCount {
        /// Number of control points.
        points: usize,
        /// Number of weights.
        weights: usize,
    },
    /// `knots.len() != points.len() + degree + 1`.
    #[error("knots has {got} entries, expected {expected} (points + degree + 1)")]
    KnotCount {
        /// `points + degree + 1`.
        expected: usize,
        /// Number of knots given.
        got: usize,
    },
    /// A control-point coordinate is NaN or infinite.
    #[error("points[{index}][{coord}] = {value} is not finite")]
    NonFinitePoint {
        /// Control-point index.
        index: usize,
        /// Coordinate (0 = x, 1 = y).
        coord: usize,
        /// The offending value.
        value: f64,
    },
    /// A weight is NaN or infinite.
    #[error("weights[{index}] = {value} is not finite")]
    NonFiniteWeight {
        /// Weight index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A knot is NaN or infinite.
    #[error("knots[{index}] = {value} is not finite")]
    NonFiniteKnot {
        /// Knot index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A weight is zero or negative.
    #[error("weights[{index}] = {value} must be positive")]
    NonPositiveWeight {
        /// Weight index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// `knots[index] < knots[index - 1]`.
    #[error(
        "knots[{index}] = {value} is less than knots[{prev_index}] = {prev} \
         (knots must be non-decreasing)",
        prev_index = .index - 1
    )]
    DecreasingKnots {
        /// Index of the smaller knot (always ≥ 1).
        index: usize,
        /// `knots[index]`.
        value: f64,
        /// `knots[index - 1]`.
        prev: f64,
    },
    /// One of the `degree + 1` end knots differs from the others.
    #[error(
        "knots[{index}] = {value} differs from knots[{reference}] = {expected} \
         (the {end} degree + 1 = {count} knots must be equal: clamped ends)"
    )]
    NotClamped {
        /// Which end.
        end: KnotEnd,
        /// Index of the offending knot.
        index: usize,
        /// Its value.
        value: f64,
        /// Index of the end knot it should equal (0 or `len - 1`).
        reference: usize,
        /// Value of that end knot.
        expected: f64,
        /// `degree + 1`.
        count: usize,
    },
    /// The parameter domain `[knots[degree], knots[points]]` has zero length.
    #[error(
        "knots span a zero-length domain [{start}, {end}] (the curve would be a single point)"
    )]
    ZeroDomain {
        /// `knots[degree]`.
        start: f64,
        /// `knots[points]`.
        end: f64,
    },
    /// An end knot value is repeated more than `degree + 1` times, so a control point would
    /// have an identically-zero basis function.
    #[error(
        "knots: the {end} knot value {value} is repeated {multiplicity} times; \
         at most degree + 1 = {max} are allowed"
    )]
    EndMultiplicity {
        /// Which end.
        end: KnotEnd,
        /// The repeated end value.
        value: f64,
        /// How many times it appears.
        multiplicity: usize,
        /// `degree + 1`.
        max: usize,
    },
    /// An interior knot value is repeated more than `degree` times (discontinuous curve).
    #[error(
        "knots[{index}] = {value} is repeated {multiplicity} times in the interior; at most \
         degree = {degree} are allowed (the curve would be discontinuous)"
    )]
    InteriorMultiplicity {
        /// Index of the first occurrence.
        index: usize,
        /// The repeated value.
        value: f64,
        /// How many times it appears.
        multiplicity: usize,
        /// The curve degree.
        degree: usize,
    },
    /// An editing operation named a control point that does not exist.
    #[error("points[{index}] does not exist ({what}; the curve has {len} control points)")]
    IndexOutOfRange {
        /// The index given.
        index: usize,
        /// Number of control points.
        len: usize,
        /// What the index was for.
        what: &'static str,
    },
    /// A knot to insert is not strictly inside the domain.
    #[error(
        "a knot can only be inserted strictly inside the domain [{start}, {end}], not at {value}"
    )]
    KnotOutsideDomain {
        /// The knot value given.
        value: f64,
        /// Start of the domain.
        start: f64,
        /// End of the domain.
        end: f64,
    },
    /// A point to add on a polygon edge is not strictly between the edge's ends.
    #[error(
        "a point added on an edge must lie strictly between its ends, not at fraction {value}"
    )]
    EdgeFraction {
        /// The fraction given.
        value: f64,
    },
}
