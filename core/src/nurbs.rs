//! NURBS reference contours.
//!
//! A NURBS curve of degree `k` (order `k + 1`) with control points `D_i`, weights `w_i > 0`
//! and a clamped, non-decreasing knot vector is
//!
//! ```text
//! F(u) = Σ w_i·D_i·N_{i,k}(u) / Σ w_i·N_{i,k}(u)
//! ```
//!
//! where `N_{i,k}` are the Cox–de Boor B-spline basis functions. Positions, first and second
//! derivatives are evaluated analytically (basis-function derivatives plus the quotient
//! rule), never by finite differences. Coordinates are in metres.
//!
//! Validation rules (each violation is one [`NurbsError`] variant):
//!
//! * `1 ≤ degree ≤ MAX_DEGREE`;
//! * `degree + 1 ≤ points ≤ MAX_CONTROL_POINTS`;
//! * one weight per point, every weight finite and `> 0`;
//! * `knots = points + degree + 1`, all finite, non-decreasing;
//! * clamped ends: exactly the first `degree + 1` knots are equal, exactly the last
//!   `degree + 1` knots are equal, and the domain `[knots[degree], knots[points]]` has
//!   non-zero length;
//! * no interior knot repeated more than `degree` times (the curve would be discontinuous).

use crate::Vec2;

/// Largest number of control points accepted (protects against hostile scenario files).
pub const MAX_CONTROL_POINTS: usize = 256;

/// Largest curve degree accepted.
pub const MAX_DEGREE: usize = 7;

/// Fixed-size scratch dimension: `MAX_DEGREE + 1` basis functions per span.
const ORD: usize = MAX_DEGREE + 1;

/// Samples per knot span used by the global [`Nurbs::closest_point`] search.
const CLOSEST_SAMPLES_PER_SPAN: usize = 64;

/// Samples per window used by the local [`Nurbs::closest_point_near`] search.
const NEAR_SAMPLES: usize = 8;

/// serde form stored in scenarios; coordinates in metres.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NurbsSpec {
    /// Curve degree `k` (2 for quadratic). Order is `degree + 1`.
    pub degree: usize,
    /// Control points `D_i` as `[x, y]` in metres.
    pub points: Vec<[f64; 2]>,
    /// Weights `w_i`, one per control point, all `> 0`.
    pub weights: Vec<f64>,
    /// Clamped, non-decreasing knot vector of length `points + degree + 1`.
    pub knots: Vec<f64>,
}

impl NurbsSpec {
    /// Validates the spec and builds the curve.
    pub fn build(&self) -> Result<Nurbs, NurbsError> {
        Nurbs::try_new(
            self.degree,
            self.points.iter().map(|p| Vec2::new(p[0], p[1])).collect(),
            self.weights.clone(),
            self.knots.clone(),
        )
    }
}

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
    /// `degree` exceeds [`MAX_DEGREE`].
    #[error("degree = {degree} exceeds the maximum degree {max}")]
    DegreeTooHigh {
        /// The degree given.
        degree: usize,
        /// [`MAX_DEGREE`].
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
    /// More than [`MAX_CONTROL_POINTS`] control points.
    #[error("points has {got} control points; at most {max} are allowed")]
    TooManyPoints {
        /// Number of points given (or that would result).
        got: usize,
        /// [`MAX_CONTROL_POINTS`].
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
}

/// A validated NURBS curve. Construct with [`Nurbs::try_new`] or [`NurbsSpec::build`].
#[derive(Debug, Clone, PartialEq)]
pub struct Nurbs {
    degree: usize,
    points: Vec<Vec2>,
    weights: Vec<f64>,
    knots: Vec<f64>,
}

/// Position and exact first and second derivatives with respect to the parameter `u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveDerivatives {
    /// `F(u)`.
    pub point: Vec2,
    /// `dF/du`.
    pub d1: Vec2,
    /// `d²F/du²`.
    pub d2: Vec2,
}

/// Closest-point search state at one parameter: `g = F'·(F - p)`, its derivative, and
/// the distance.
#[derive(Debug, Clone, Copy)]
struct Probe {
    g: f64,
    dg: f64,
    cp: ClosestPoint,
}

/// Result of a closest-point query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoint {
    /// Curve parameter of the foot point.
    pub u: f64,
    /// `F(u)`.
    pub point: Vec2,
    /// Euclidean distance from the query point to `F(u)`.
    pub distance: f64,
}

/// Checks every validity rule, returning the first violation.
fn validate(
    degree: usize,
    points: &[Vec2],
    weights: &[f64],
    knots: &[f64],
) -> Result<(), NurbsError> {
    if degree == 0 {
        return Err(NurbsError::DegreeZero);
    }
    if degree > MAX_DEGREE {
        return Err(NurbsError::DegreeTooHigh {
            degree,
            max: MAX_DEGREE,
        });
    }
    let n = points.len();
    if n > MAX_CONTROL_POINTS {
        return Err(NurbsError::TooManyPoints {
            got: n,
            max: MAX_CONTROL_POINTS,
        });
    }
    if n < degree + 1 {
        return Err(NurbsError::TooFewPoints {
            degree,
            min: degree + 1,
            got: n,
        });
    }
    if weights.len() != n {
        return Err(NurbsError::WeightCount {
            points: n,
            weights: weights.len(),
        });
    }
    let expected = n + degree + 1;
    if knots.len() != expected {
        return Err(NurbsError::KnotCount {
            expected,
            got: knots.len(),
        });
    }
    for (index, p) in points.iter().enumerate() {
        for coord in 0..2 {
            if !p[coord].is_finite() {
                return Err(NurbsError::NonFinitePoint {
                    index,
                    coord,
                    value: p[coord],
                });
            }
        }
    }
    for (index, &value) in weights.iter().enumerate() {
        if !value.is_finite() {
            return Err(NurbsError::NonFiniteWeight { index, value });
        }
    }
    for (index, &value) in knots.iter().enumerate() {
        if !value.is_finite() {
            return Err(NurbsError::NonFiniteKnot { index, value });
        }
    }
    for (index, &value) in weights.iter().enumerate() {
        if value <= 0.0 {
            return Err(NurbsError::NonPositiveWeight { index, value });
        }
    }
    for index in 1..knots.len() {
        if knots[index] < knots[index - 1] {
            return Err(NurbsError::DecreasingKnots {
                index,
                value: knots[index],
                prev: knots[index - 1],
            });
        }
    }
    let last = knots.len() - 1;
    for index in 1..=degree {
        if knots[index] != knots[0] {
            return Err(NurbsError::NotClamped {
                end: KnotEnd::Start,
                index,
                value: knots[index],
                reference: 0,
                expected: knots[0],
                count: degree + 1,
            });
        }
    }
    for index in (last - degree..last).rev() {
        if knots[index] != knots[last] {
            return Err(NurbsError::NotClamped {
                end: KnotEnd::End,
                index,
                value: knots[index],
                reference: last,
                expected: knots[last],
                count: degree + 1,
            });
        }
    }
    let (start, end) = (knots[degree], knots[n]);
    // `end - start > 0` also rejects a domain so wide its length overflows to infinity.
    if !(end - start > 0.0 && (end - start).is_finite()) {
        return Err(NurbsError::ZeroDomain { start, end });
    }
    let start_mult = knots.iter().take_while(|&&k| k == start).count();
    if start_mult > degree + 1 {
        return Err(NurbsError::EndMultiplicity {
            end: KnotEnd::Start,
            value: start,
            multiplicity: start_mult,
            max: degree + 1,
        });
    }
    let end_mult = knots.iter().rev().take_while(|&&k| k == end).count();
    if end_mult > degree + 1 {
        return Err(NurbsError::EndMultiplicity {
            end: KnotEnd::End,
            value: end,
            multiplicity: end_mult,
            max: degree + 1,
        });
    }
    let mut i = start_mult;
    while i < knots.len() - end_mult {
        let value = knots[i];
        let multiplicity = knots[i..].iter().take_while(|&&k| k == value).count();
        if multiplicity > degree {
            return Err(NurbsError::InteriorMultiplicity {
                index: i,
                value,
                multiplicity,
                degree,
            });
        }
        i += multiplicity;
    }
    Ok(())
}

/// 10-point Gauss–Legendre nodes on [-1, 1] (positive half; symmetric).
const GL10_X: [f64; 5] = [
    0.148_874_338_981_631_2,
    0.433_395_394_129_247_2,
    0.679_409_568_299_024_4,
    0.865_063_366_688_984_5,
    0.973_906_528_517_171_7,
];
/// 10-point Gauss–Legendre weights matching [`GL10_X`].
const GL10_W: [f64; 5] = [
    0.295_524_224_714_752_9,
    0.269_266_719_309_996_4,
    0.219_086_362_515_982,
    0.149_451_349_150_580_6,
    0.066_671_344_308_688_1,
];

impl Nurbs {
    /// Validates and builds a curve. See the module documentation for the rules.
    pub fn try_new(
        degree: usize,
        points: Vec<Vec2>,
        weights: Vec<f64>,
        knots: Vec<f64>,
    ) -> Result<Self, NurbsError> {
        validate(degree, &points, &weights, &knots)?;
        Ok(Self {
            degree,
            points,
            weights,
            knots,
        })
    }

    /// The serde form of this curve.
    pub fn to_spec(&self) -> NurbsSpec {
        NurbsSpec {
            degree: self.degree,
            points: self.points.iter().map(|p| [p.x, p.y]).collect(),
            weights: self.weights.clone(),
            knots: self.knots.clone(),
        }
    }

    /// Curve degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Control points (metres).
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// Weights, one per control point.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Knot vector.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Parameter domain `(knots[degree], knots[points])`; `(0, 1)` for the presets.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.points.len()])
    }

    /// Clamps `u` into the domain; NaN maps to the domain start.
    fn clamp_u(&self, u: f64) -> f64 {
        let (a, b) = self.domain();
        if u.is_nan() {
            a
        } else {
            u.clamp(a, b)
        }
    }

    /// Knot span index `i` with `knots[i] ≤ u < knots[i+1]` (last span for `u = end`).
    /// `u` must already be clamped into the domain.
    fn span(&self, u: f64) -> usize {
        let n = self.points.len();
        let p = self.degree;
        if u >= self.knots[n] {
            return n - 1;
        }
        let idx = self.knots[..=n].partition_point(|&k| k <= u);
        idx.saturating_sub(1).clamp(p, n - 1)
    }

    /// Non-zero basis functions on `span` and their derivatives up to order `nd ≤ 2`
    /// (The NURBS Book, algorithm A2.3). `ders[k][j]` is the k-th derivative of
    /// `N_{span-p+j, p}(u)`.
    fn basis_ders(&self, span: usize, u: f64, nd: usize) -> [[f64; ORD]; 3] {
        // One copy per degree: the scratch is exactly (p + 1)² and every loop has a
        // constant trip count, which the curve evaluation of each control period and
        // each contour-error sample needs (the arithmetic is the same for every copy).
        match self.degree {
            1 => self.basis_ders_of::<2>(span, u, nd),
            2 => self.basis_ders_quadratic(span, u, nd),
            3 => self.basis_ders_of::<4>(span, u, nd),
            4 => self.basis_ders_of::<5>(span, u, nd),
            5 => self.basis_ders_of::<6>(span, u, nd),
            6 => self.basis_ders_of::<7>(span, u, nd),
            _ => self.basis_ders_of::<ORD>(span, u, nd),
        }
    }

    /// [`Nurbs::basis_ders_of`] for degree 2 (every preset's), written out: algorithm
    /// A2.3's operations on the same values in the same order, so the same bits (a
    /// property test compares the two), without its index arithmetic and data-dependent
    /// loops, which cost several times its arithmetic.
    fn basis_ders_quadratic(&self, span: usize, u: f64, nd: usize) -> [[f64; ORD]; 3] {
        let k = &self.knots[span - 1..=span + 2];
        let (left1, right1) = (u - k[1], k[2] - u);
        let (left2, right2) = (u - k[0], k[3] - u);
        // ndu[j][r] for r < j: knot differences; ndu[r][j] for r ≤ j: the basis values of
        // degree j (A2.3's first part, j = 1 and 2).
        let ndu10 = right1 + left1;
        let temp = 1.0 / ndu10;
        let ndu01 = 0.0 + right1 * temp;
        let ndu11 = left1 * temp;
        let ndu20 = right1 + left2;
        let temp = ndu01 / ndu20;
        let ndu02 = 0.0 + right1 * temp;
        let saved = left2 * temp;
        let ndu21 = right2 + left1;
        let temp = ndu11 / ndu21;
        let ndu12 = saved + right2 * temp;
        let ndu22 = left1 * temp;
        let mut ders = [[0.0; ORD]; 3];
        ders[0][..3].copy_from_slice(&[ndu02, ndu12, ndu22]);
        let nd = nd.min(2);
        if nd == 0 {
            return ders;
        }
        // A2.3's second part, r = 0, 1, 2 and k = 1 (then 2), with ndu[0][0] = 1.
        let a01 = -1.0 / ndu20;
        let d10 = 0.0 + a01 * ndu01;
        let a10 = 1.0 / ndu20;
        let a11 = -1.0 / ndu21;
        let d11 = a10 * ndu01 + a11 * ndu11;
        let a10r2 = 1.0 / ndu21;
        let d12 = a10r2 * ndu11;
        ders[1][..3].copy_from_slice(&[d10 * 2.0, d11 * 2.0, d12 * 2.0]);
        if nd == 1 {
            return ders;
        }
        let d20 = 0.0 + (-a01 / ndu10) * 1.0;
        let d21 = 0.0 + ((a11 - a10) / ndu10) * 1.0;
        let d22 = (a10r2 / ndu10) * 1.0;
        ders[2][..3].copy_from_slice(&[d20 * 2.0, d21 * 2.0, d22 * 2.0]);
        ders
    }

    /// [`Nurbs::basis_ders`] for degree `N − 1`.
    fn basis_ders_of<const N: usize>(&self, span: usize, u: f64, nd: usize) -> [[f64; ORD]; 3] {
        let p = N - 1;
        let knots = &self.knots;
        let mut ndu = [[0.0; N]; N];
        let mut left = [0.0; N];
        let mut right = [0.0; N];
        ndu[0][0] = 1.0;
        for j in 1..=p {
            left[j] = u - knots[span + 1 - j];
            right[j] = knots[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                // Lower triangle: knot differences (never zero on a non-empty span with
                // multiplicities ≤ degree).
                ndu[j][r] = right[r + 1] + left[j - r];
                let temp = ndu[r][j - 1] / ndu[j][r];
                ndu[r][j] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            ndu[j][j] = saved;
        }
        let mut ders = [[0.0; ORD]; 3];
        for j in 0..=p {
            ders[0][j] = ndu[j][p];
        }
        let nd = nd.min(p).min(2);
        if nd == 0 {
            return ders;
        }
        let pi = p as isize;
        let mut a = [[0.0; N]; 2];
        for r in 0..=p {
            let ri = r as isize;
            let (mut s1, mut s2) = (0usize, 1usize);
            a[0][0] = 1.0;
            for k in 1..=nd {
                let ki = k as isize;
                let mut d = 0.0;
                let rk = ri - ki;
                let pk = pi - ki;
                let pk1 = (pk + 1) as usize;
                if ri >= ki {
                    let rku = rk as usize;
                    a[s2][0] = a[s1][0] / ndu[pk1][rku];
                    d = a[s2][0] * ndu[rku][pk as usize];
                }
                let j1: isize = if rk >= -1 { 1 } else { -rk };
                let j2: isize = if ri - 1 <= pk { ki - 1 } else { pi - ri };
                let mut j = j1;
                while j <= j2 {
                    let ju = j as usize;
                    let col = (rk + j) as usize;
                    a[s2][ju] = (a[s1][ju] - a[s1][ju - 1]) / ndu[pk1][col];
                    d += a[s2][ju] * ndu[col][pk as usize];
                    j += 1;
                }
                if ri <= pk {
                    a[s2][k] = -a[s1][k - 1] / ndu[pk1][r];
                    d += a[s2][k] * ndu[r][pk as usize];
                }
                ders[k][r] = d;
                std::mem::swap(&mut s1, &mut s2);
            }
        }
        let mut fac = p as f64;
        for (k, row) in ders.iter_mut().enumerate().take(nd + 1).skip(1) {
            for v in row.iter_mut().take(p + 1) {
                *v *= fac;
            }
            fac *= (p - k) as f64;
        }
        ders
    }

    /// Rational evaluation with `nd ≤ 2` derivatives at a clamped `u`.
    fn eval(&self, u: f64, nd: usize) -> CurveDerivatives {
        self.eval_span(self.span(u), u, nd)
    }

    /// Rational evaluation using the polynomial piece of knot span `span` (also valid at
    /// the span's right end, giving left-hand limits there).
    fn eval_span(&self, span: usize, u: f64, nd: usize) -> CurveDerivatives {
        let p = self.degree;
        let ders = self.basis_ders(span, u, nd);
        let mut a = [Vec2::zeros(); 3];
        let mut w = [0.0; 3];
        let nd = nd.min(2);
        for j in 0..=p {
            let i = span - p + j;
            let wi = self.weights[i];
            let pw = self.points[i] * wi;
            for ((ak, wk), dk) in a.iter_mut().zip(w.iter_mut()).zip(ders.iter()).take(nd + 1) {
                *ak += pw * dk[j];
                *wk += wi * dk[j];
            }
        }
        // w[0] > 0: positive weights and a partition of unity on the span.
        let c0 = a[0] / w[0];
        let c1 = (a[1] - c0 * w[1]) / w[0];
        let c2 = (a[2] - c1 * (2.0 * w[1]) - c0 * w[2]) / w[0];
        CurveDerivatives {
            point: c0,
            d1: c1,
            d2: c2,
        }
    }

    /// Curve point `F(u)`; `u` is clamped into the domain (NaN → start).
    pub fn point(&self, u: f64) -> Vec2 {
        self.eval(self.clamp_u(u), 0).point
    }

    /// `F(u)`, `F'(u)`, `F''(u)`: exact rational derivatives with respect to `u` (clamped
    /// into the domain). At an interior knot the right-hand derivative is returned (the
    /// left-hand one at the domain end).
    pub fn derivatives(&self, u: f64) -> CurveDerivatives {
        self.eval(self.clamp_u(u), 2)
    }

    /// All basis functions `N_{i,k}(u)`, one per control point (zeros outside the span).
    pub fn basis(&self, u: f64) -> Vec<f64> {
        let u = self.clamp_u(u);
        let p = self.degree;
        let span = self.span(u);
        let ders = self.basis_ders(span, u, 0);
        let mut out = vec![0.0; self.points.len()];
        for j in 0..=p {
            out[span - p + j] = ders[0][j];
        }
        out
    }

    /// Non-empty knot spans `(knots[i], knots[i+1])` of the domain, in order.
    pub fn spans(&self) -> Vec<(f64, f64)> {
        let n = self.points.len();
        (self.degree..n)
            .filter(|&i| self.knots[i + 1] > self.knots[i])
            .map(|i| (self.knots[i], self.knots[i + 1]))
            .collect()
    }

    fn closest_at(&self, p: Vec2, u: f64) -> ClosestPoint {
        let point = self.eval(u, 0).point;
        ClosestPoint {
            u,
            point,
            distance: (point - p).norm(),
        }
    }

    /// Evaluates the closest-point state at `u` on the polynomial piece of `span`.
    fn probe(&self, span: usize, p: Vec2, u: f64) -> Probe {
        let d = self.eval_span(span, u, 2);
        let r = d.point - p;
        Probe {
            g: d.d1.dot(&r),
            dg: d.d2.dot(&r) + d.d1.norm_squared(),
            cp: ClosestPoint {
                u,
                point: d.point,
                distance: r.norm(),
            },
        }
    }

    /// Minimum of `|F(u) - p|` on `[lo, hi]`, an interval inside one knot span (so `F` is
    /// smooth there), where `g(u) = F'(u)·(F(u) - p)` is half the derivative of the squared
    /// distance. The interval is first bisected `depth` times (a tight turn may hide several
    /// extrema between two samples); then on each piece where `g` goes from negative to
    /// positive, safeguarded Newton (bisection fallback) finds the root; the closest of the
    /// roots and the endpoints wins.
    fn refine_interval(
        &self,
        span: usize,
        p: Vec2,
        lo: Probe,
        hi: Probe,
        depth: u32,
    ) -> ClosestPoint {
        let best_end = if hi.cp.distance < lo.cp.distance {
            hi.cp
        } else {
            lo.cp
        };
        let (ul, uh) = (lo.cp.u, hi.cp.u);
        if uh <= ul {
            return best_end;
        }
        if depth > 0 {
            let mid = self.probe(span, p, 0.5 * (ul + uh));
            let l = self.refine_interval(span, p, lo, mid, depth - 1);
            let r = self.refine_interval(span, p, mid, hi, depth - 1);
            return if r.distance < l.distance { r } else { l };
        }
        if !(lo.g < 0.0 && hi.g > 0.0) {
            return best_end;
        }
        let tol = 4.0 * f64::EPSILON * ul.abs().max(uh.abs()).max(uh - ul);
        let (mut a, mut b) = (ul, uh);
        // Start from the secant root of g.
        let mut u = (ul - lo.g * (uh - ul) / (hi.g - lo.g)).clamp(ul, uh);
        for _ in 0..100 {
            let pr = self.probe(span, p, u);
            if pr.g == 0.0 {
                break;
            }
            if pr.g < 0.0 {
                a = u;
            } else {
                b = u;
            }
            let newton = u - pr.g / pr.dg;
            let next = if pr.dg > 0.0 && newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
            let step = (next - u).abs();
            u = next;
            if step <= tol || b - a <= tol {
                break;
            }
        }
        // The root of g, unless an endpoint is closer. (Distances cannot rank iterates near
        // the root: they are flat to rounding there, so the root is taken as is.)
        let root = self.probe(span, p, u).cp;
        if root.distance <= best_end.distance {
            root
        } else {
            best_end
        }
    }

    /// Closest point among sample parameters `us` (sorted, containing every knot inside
    /// their range, so each pair of neighbours lies inside one knot span), refined.
    ///
    /// Candidate intervals between neighbouring samples are (a) those where
    /// `g = F'·(F - p)` goes from negative to positive (a local minimum of the distance is
    /// inside; `g` is evaluated on the interval's own polynomial piece, so one-sided at
    /// knots), all of which are refined, and (b) of the other intervals next to a discrete
    /// local minimum of the sampled distance (a knot sample counts if it is a minimum for
    /// either side), the `keep` with the smallest sampled distance. Refinement is
    /// [`Nurbs::refine_interval`] with `depth` bisections allowed where `g` does not bracket.
    fn closest_among(&self, p: Vec2, us: &[f64], keep: usize, depth: u32) -> ClosestPoint {
        let m = us.len();
        if m < 2 {
            return self.closest_at(p, us.first().copied().unwrap_or(self.domain().0));
        }
        // dist[i] at node i; (span, g_lo, g_hi) for the interval [us[i], us[i+1]].
        let mut dist = Vec::with_capacity(m);
        let mut intervals: Vec<(usize, f64, f64)> = Vec::with_capacity(m - 1);
        let mut prev: Option<(usize, f64)> = None; // (span, g at us[i] on that span)
        for i in 0..m - 1 {
            let span = self.span(0.5 * (us[i] + us[i + 1]));
            let g_lo = match prev {
                Some((s, g)) if s == span => g,
                _ => {
                    let d = self.eval_span(span, us[i], 1);
                    if i == 0 {
                        dist.push((d.point - p).norm());
                    }
                    d.d1.dot(&(d.point - p))
                }
            };
            let d = self.eval_span(span, us[i + 1], 1);
            let r = d.point - p;
            dist.push(r.norm());
            let g_hi = d.d1.dot(&r);
            intervals.push((span, g_lo, g_hi));
            prev = Some((span, g_hi));
        }
        let knot_at = |i: usize| i == 0 || i + 1 == m || intervals[i - 1].0 != intervals[i].0;
        let brackets = |i: usize| intervals[i].1 < 0.0 && intervals[i].2 > 0.0;
        let mut cand: Vec<usize> = Vec::new();
        for i in 0..m {
            let left = i == 0 || dist[i - 1] >= dist[i];
            let right = i + 1 == m || dist[i + 1] >= dist[i];
            if (left && right) || (knot_at(i) && (left || right)) {
                if i > 0 && !brackets(i - 1) {
                    cand.push(i - 1);
                }
                if i + 1 < m && !brackets(i) {
                    cand.push(i);
                }
            }
        }
        cand.sort_unstable();
        cand.dedup();
        let key = |i: usize| dist[i].min(dist[i + 1]);
        cand.sort_by(|&i, &j| key(i).total_cmp(&key(j)));
        cand.truncate(keep);
        // Every bracketing interval holds a local minimum: all are refined (cheap Newton).
        cand.extend((0..m - 1).filter(|&i| brackets(i)));
        let best_node = (0..m)
            .min_by(|&i, &j| dist[i].total_cmp(&dist[j]))
            .unwrap_or(0);
        let mut best = self.closest_at(p, us[best_node]);
        for i in cand {
            let span = intervals[i].0;
            let lo = self.probe(span, p, us[i]);
            let hi = self.probe(span, p, us[i + 1]);
            let c = self.refine_interval(span, p, lo, hi, depth);
            if c.distance < best.distance {
                best = c;
            }
        }
        best
    }

    /// Global closest point: 64 samples per knot span (knots included), then every sample
    /// interval where the distance derivative changes sign, plus the eight best intervals
    /// next to sampled minima, are refined (each split in 16 first), each on its own polynomial piece (safeguarded
    /// Newton with bisection fallback, plus bisection search for minima hidden in tight
    /// turns). Robust to several near-equal candidates, hooks and corners (C0 knots).
    pub fn closest_point(&self, p: Vec2) -> ClosestPoint {
        let spans = self.spans();
        let mut us = Vec::with_capacity(spans.len() * CLOSEST_SAMPLES_PER_SPAN + 1);
        for (si, &(a, b)) in spans.iter().enumerate() {
            let start = if si == 0 { 0 } else { 1 };
            for k in start..=CLOSEST_SAMPLES_PER_SPAN {
                us.push(if k == CLOSEST_SAMPLES_PER_SPAN {
                    b
                } else {
                    a + (b - a) * (k as f64 / CLOSEST_SAMPLES_PER_SPAN as f64)
                });
            }
        }
        self.closest_among(p, &us, 8, 4)
    }

    /// Local closest point in `[u_hint - window, u_hint + window] ∩ domain`: 8 equal steps
    /// plus the knots inside the window, then the same candidate refinement as
    /// [`Nurbs::closest_point`] (one bisection level). Cheap enough for a per-sample contour
    /// error. A negative window is used by magnitude; a zero window returns the (clamped)
    /// hint; a NaN hint or window falls back to [`Nurbs::closest_point`].
    pub fn closest_point_near(&self, p: Vec2, u_hint: f64, window: f64) -> ClosestPoint {
        if u_hint.is_nan() || window.is_nan() {
            return self.closest_point(p);
        }
        let (a, b) = self.domain();
        let w = window.abs();
        let h = u_hint.clamp(a, b);
        let lo = (h - w).max(a);
        let hi = (h + w).min(b);
        if hi <= lo {
            return self.closest_at(p, h);
        }
        let mut us: Vec<f64> = (0..=NEAR_SAMPLES)
            .map(|k| {
                if k == NEAR_SAMPLES {
                    hi
                } else {
                    lo + (hi - lo) * (k as f64 / NEAR_SAMPLES as f64)
                }
            })
            .collect();
        us.extend(self.knots.iter().copied().filter(|&k| k > lo && k < hi));
        us.sort_by(f64::total_cmp);
        us.dedup();
        self.closest_among(p, &us, us.len(), 1)
    }

    /// `n` points equally spaced in `u`, endpoints included (`n = 1` gives the start point).
    pub fn sample(&self, n: usize) -> Vec<Vec2> {
        let (a, b) = self.domain();
        match n {
            0 => Vec::new(),
            1 => vec![self.point(a)],
            _ => (0..n)
                .map(|k| {
                    let u = if k + 1 == n {
                        b
                    } else {
                        a + (b - a) * (k as f64 / (n - 1) as f64)
                    };
                    self.eval(u, 0).point
                })
                .collect(),
        }
    }

    /// Path speed `|F'(u)|`.
    fn speed(&self, u: f64) -> f64 {
        self.eval(u, 1).d1.norm()
    }

    /// 10-point Gauss–Legendre integral of the speed on `[a, b]` (inside one span).
    fn gl10(&self, a: f64, b: f64) -> f64 {
        let c = 0.5 * (a + b);
        let h = 0.5 * (b - a);
        let mut s = 0.0;
        for (x, w) in GL10_X.iter().zip(GL10_W.iter()) {
            s += w * (self.speed(c - h * x) + self.speed(c + h * x));
        }
        s * h
    }

    /// Adaptive Gauss–Legendre (whole vs. halves) on `[a, b]` inside one span, until the
    /// two estimates agree to `tol` (absolute) or the depth runs out.
    fn adaptive_length(&self, a: f64, b: f64, whole: f64, tol: f64, depth: u32) -> f64 {
        let m = 0.5 * (a + b);
        let l = self.gl10(a, m);
        let r = self.gl10(m, b);
        let halves = l + r;
        if depth == 0 || (halves - whole).abs() <= tol {
            halves
        } else {
            self.adaptive_length(a, m, l, 0.5 * tol, depth - 1)
                + self.adaptive_length(m, b, r, 0.5 * tol, depth - 1)
        }
    }

    /// Arc length of the curve between parameters `u0` and `u1` (clamped into the domain;
    /// negative if `u1 < u0`). Gauss–Legendre per knot span, adaptively subdivided to
    /// ~1e-14 relative (with an absolute floor at rounding level of the coordinates, so a
    /// degenerate polygon costs no more than a few evaluations).
    pub fn arc_length_between(&self, u0: f64, u1: f64) -> f64 {
        let (u0, u1) = (self.clamp_u(u0), self.clamp_u(u1));
        if u1 < u0 {
            return -self.arc_length_between(u1, u0);
        }
        let coord_scale = self
            .points
            .iter()
            .map(|p| p.x.abs().max(p.y.abs()))
            .fold(0.0, f64::max);
        let floor = 1e-14 * coord_scale + f64::MIN_POSITIVE;
        let mut total = 0.0;
        for (a, b) in self.spans() {
            let (lo, hi) = (a.max(u0), b.min(u1));
            if hi > lo {
                let whole = self.gl10(lo, hi);
                let tol = (1e-14 * whole).max(floor * (hi - lo) / (b - a));
                total += self.adaptive_length(lo, hi, whole, tol, 16);
            }
        }
        total
    }

    /// Total arc length (metres): Gauss–Legendre per knot span, adaptively subdivided until
    /// successive estimates agree to ~1e-14 relative.
    pub fn arc_length(&self) -> f64 {
        let (a, b) = self.domain();
        self.arc_length_between(a, b)
    }

    /// Greville abscissae `ξ_i = (t_{i+1} + … + t_{i+p}) / p`: one parameter per control
    /// point, strictly increasing for a valid curve.
    fn greville(&self) -> Vec<f64> {
        let p = self.degree;
        (0..self.points.len())
            .map(|i| self.knots[i + 1..=i + p].iter().sum::<f64>() / p as f64)
            .collect()
    }

    /// Clamped knot vector for `xi.len()` control points from per-point parameters `xi`
    /// by the averaging rule (The NURBS Book eq. 9.8): the ends are `degree + 1` copies of
    /// the domain ends, interior knot `j` is the mean of `xi[j..j+degree]`.
    fn averaged_knots(degree: usize, xi: &[f64], a: f64, b: f64) -> Vec<f64> {
        let n = xi.len();
        let mut knots = Vec::with_capacity(n + degree + 1);
        knots.extend(std::iter::repeat_n(a, degree + 1));
        for j in 1..n.saturating_sub(degree) {
            let m = xi[j..j + degree].iter().sum::<f64>() / degree as f64;
            knots.push(m.clamp(a, b));
        }
        knots.extend(std::iter::repeat_n(b, degree + 1));
        knots
    }

    /// Adds a control point midway between `points[after]` and `points[after + 1]` with the
    /// mean of their weights (UI editor).
    ///
    /// Knot rule: every control point keeps its Greville parameter `ξ_i` of the current
    /// knot vector, the new point gets `(ξ_after + ξ_after+1) / 2`, and the new knot vector
    /// is rebuilt from these parameters by averaging (interior knot `j` = mean of
    /// `ξ_j … ξ_{j+degree-1}`) with the same domain and clamped ends. The averaged interior
    /// knots are strictly increasing, so the result is always valid (multiple knots of the
    /// original, e.g. corners, become simple knots). The curve shape changes locally.
    pub fn with_point_inserted(&self, after: usize) -> Result<Nurbs, NurbsError> {
        let n = self.points.len();
        if after + 1 >= n {
            return Err(NurbsError::IndexOutOfRange {
                index: after,
                len: n,
                what: "insert after needs a following point",
            });
        }
        if n + 1 > MAX_CONTROL_POINTS {
            return Err(NurbsError::TooManyPoints {
                got: n + 1,
                max: MAX_CONTROL_POINTS,
            });
        }
        let mut xi = self.greville();
        let mut points = self.points.clone();
        let mut weights = self.weights.clone();
        points.insert(after + 1, (points[after] + points[after + 1]) * 0.5);
        weights.insert(after + 1, 0.5 * (weights[after] + weights[after + 1]));
        xi.insert(after + 1, 0.5 * (xi[after] + xi[after + 1]));
        let (a, b) = self.domain();
        let knots = Self::averaged_knots(self.degree, &xi, a, b);
        Nurbs::try_new(self.degree, points, weights, knots)
    }

    /// Removes `points[index]` (UI editor). Refuses with [`NurbsError::TooFewPoints`] if
    /// fewer than `degree + 1` points would remain. Knots are rebuilt by the same Greville
    /// averaging rule as [`Nurbs::with_point_inserted`] (the removed point's parameter is
    /// dropped).
    pub fn with_point_removed(&self, index: usize) -> Result<Nurbs, NurbsError> {
        self.check_index(index, "remove")?;
        let n = self.points.len();
        if n - 1 < self.degree + 1 {
            return Err(NurbsError::TooFewPoints {
                degree: self.degree,
                min: self.degree + 1,
                got: n - 1,
            });
        }
        let mut xi = self.greville();
        let mut points = self.points.clone();
        let mut weights = self.weights.clone();
        points.remove(index);
        weights.remove(index);
        xi.remove(index);
        let (a, b) = self.domain();
        let knots = Self::averaged_knots(self.degree, &xi, a, b);
        Nurbs::try_new(self.degree, points, weights, knots)
    }

    /// `index` must name an existing control point for editing operation `what`.
    fn check_index(&self, index: usize, what: &'static str) -> Result<(), NurbsError> {
        let len = self.points.len();
        if index >= len {
            return Err(NurbsError::IndexOutOfRange { index, len, what });
        }
        Ok(())
    }

    /// Moves `points[index]` to `to` (knots and weights unchanged). `to` must be finite.
    pub fn with_point_moved(&self, index: usize, to: Vec2) -> Result<Nurbs, NurbsError> {
        self.check_index(index, "move")?;
        let mut points = self.points.clone();
        points[index] = to;
        Nurbs::try_new(
            self.degree,
            points,
            self.weights.clone(),
            self.knots.clone(),
        )
    }

    /// Sets `weights[index] = w` (must be finite and positive; knots unchanged).
    pub fn with_weight(&self, index: usize, w: f64) -> Result<Nurbs, NurbsError> {
        self.check_index(index, "set weight")?;
        let mut weights = self.weights.clone();
        weights[index] = w;
        Nurbs::try_new(
            self.degree,
            self.points.clone(),
            weights,
            self.knots.clone(),
        )
    }
}

/// The four reference contours; coordinates given in cm in the table, stored in metres (×0.01).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ContourPreset {
    /// Radius 2.5 cm circle centred at the origin (7-point square control polygon).
    Circle,
    /// Figure-of-eight "bowknot" through the origin.
    Bowknot,
    /// Heart shape.
    Heart,
    /// Star with two C0 corners (double knots at 0.1 and 0.8).
    Star,
}

/// Knots shared by the circle, bowknot and heart presets.
const SEVEN_POINT_KNOTS: [f64; 10] = [0.0, 0.0, 0.0, 0.25, 0.5, 0.5, 0.75, 1.0, 1.0, 1.0];

impl ContourPreset {
    /// All presets, in menu order.
    pub const ALL: [ContourPreset; 4] = [
        ContourPreset::Circle,
        ContourPreset::Bowknot,
        ContourPreset::Heart,
        ContourPreset::Star,
    ];

    /// Lower-case name, same as the serde form: "circle", "bowknot", "heart", "star".
    pub fn name(self) -> &'static str {
        match self {
            ContourPreset::Circle => "circle",
            ContourPreset::Bowknot => "bowknot",
            ContourPreset::Heart => "heart",
            ContourPreset::Star => "star",
        }
    }

    /// Inverse of [`ContourPreset::name`] (exact, lower-case match).
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == s)
    }

    /// The preset as a spec (degree 2, metres).
    pub fn spec(self) -> NurbsSpec {
        let (cm, weights, knots): (&[[f64; 2]], &[f64], &[f64]) = match self {
            ContourPreset::Circle => (
                &[
                    [2.5, 0.0],
                    [2.5, 2.5],
                    [-2.5, 2.5],
                    [-2.5, 0.0],
                    [-2.5, -2.5],
                    [2.5, -2.5],
                    [2.5, 0.0],
                ],
                &[1.0, 0.5, 0.5, 1.0, 0.5, 0.5, 1.0],
                &SEVEN_POINT_KNOTS,
            ),
            ContourPreset::Bowknot => (
                &[
                    [0.0, 0.0],
                    [-1.5, -1.5],
                    [-1.5, 1.5],
                    [0.0, 0.0],
                    [1.5, -1.5],
                    [1.5, 1.5],
                    [0.0, 0.0],
                ],
                &[1.0, 2.5, 2.5, 1.0, 2.5, 2.5, 1.0],
                &SEVEN_POINT_KNOTS,
            ),
            ContourPreset::Heart => (
                &[
                    [0.0, -2.5],
                    [3.0, 0.5],
                    [1.5, 3.0],
                    [0.0, 1.2],
                    [-1.5, 3.0],
                    [-3.0, 0.5],
                    [0.0, -2.5],
                ],
                &[1.0, 1.5, 1.5, 1.0, 1.5, 1.5, 1.0],
                &SEVEN_POINT_KNOTS,
            ),
            ContourPreset::Star => (
                &[
                    [0.0, 6.0],
                    [-0.5, 6.0],
                    [-1.5, 4.0],
                    [-4.0, 4.0],
                    [-2.0, 2.0],
                    [-2.5, 0.0],
                    [0.0, 1.5],
                    [2.5, 0.0],
                    [2.0, 2.0],
                    [4.0, 4.0],
                    [1.5, 4.0],
                    [0.5, 6.0],
                    [0.0, 6.0],
                ],
                &[1.0; 13],
                &[
                    0.0, 0.0, 0.0, 0.1, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.8, 1.0, 1.0, 1.0,
                ],
            ),
        };
        NurbsSpec {
            degree: 2,
            points: cm.iter().map(|p| [p[0] * 0.01, p[1] * 0.01]).collect(),
            weights: weights.to_vec(),
            knots: knots.to_vec(),
        }
    }

    /// The preset curve. The preset tables are constants proven valid by the unit tests
    /// (`presets_build`), so this constructs the curve directly from [`ContourPreset::spec`]
    /// without a fallible path (validation is re-checked in debug builds).
    pub fn curve(self) -> Nurbs {
        let spec = self.spec();
        let curve = Nurbs {
            degree: spec.degree,
            points: spec.points.iter().map(|p| Vec2::new(p[0], p[1])).collect(),
            weights: spec.weights,
            knots: spec.knots,
        };
        debug_assert!(
            validate(curve.degree, &curve.points, &curve.weights, &curve.knots).is_ok(),
            "preset {} is invalid",
            self.name()
        );
        curve
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn base() -> (usize, Vec<Vec2>, Vec<f64>, Vec<f64>) {
        (
            2,
            vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(0.0, 1.0),
            ],
            vec![1.0; 4],
            vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0],
        )
    }

    fn err(degree: usize, pts: Vec<Vec2>, w: Vec<f64>, k: Vec<f64>) -> NurbsError {
        Nurbs::try_new(degree, pts, w, k).unwrap_err()
    }

    fn line_points(n: usize) -> Vec<Vec2> {
        (0..n)
            .map(|i| Vec2::new(i as f64, (i * i) as f64))
            .collect()
    }

    /// Interior knots of the presets and of `c`, for avoiding derivative jumps.
    fn near_knot(c: &Nurbs, u: f64, h: f64) -> bool {
        c.knots().iter().any(|k| (k - u).abs() < 3.0 * h)
    }

    #[test]
    fn presets_build_and_names_round_trip() {
        for p in ContourPreset::ALL {
            let built = p.spec().build().unwrap();
            assert_eq!(built, p.curve(), "{}", p.name());
            assert_eq!(ContourPreset::from_name(p.name()), Some(p));
            let json = serde_json::to_string(&p).unwrap();
            assert_eq!(json, format!("\"{}\"", p.name()));
            let back: ContourPreset = serde_json::from_str(&json).unwrap();
            assert_eq!(back, p);
            let spec_json = serde_json::to_string(&p.spec()).unwrap();
            let spec: NurbsSpec = serde_json::from_str(&spec_json).unwrap();
            assert_eq!(spec, p.spec());
            assert_eq!(built.to_spec(), p.spec());
            assert_eq!(built.domain(), (0.0, 1.0));
        }
        assert_eq!(ContourPreset::from_name("Circle"), None);
        assert_eq!(ContourPreset::from_name("square"), None);
    }

    #[test]
    fn presets_are_clamped() {
        for p in ContourPreset::ALL {
            let c = p.curve();
            let first = c.points()[0];
            let last = c.points()[c.points().len() - 1];
            assert!((c.point(0.0) - first).norm() < 1e-15, "{}", p.name());
            assert!((c.point(1.0) - last).norm() < 1e-15, "{}", p.name());
            // Clamping of the parameter.
            assert_eq!(c.point(-3.0), c.point(0.0));
            assert_eq!(c.point(7.0), c.point(1.0));
            assert_eq!(c.point(f64::NAN), c.point(0.0));
        }
    }

    #[test]
    fn circle_preset_is_exact() {
        let c = ContourPreset::Circle.curve();
        let mut worst: f64 = 0.0;
        for k in 0..=20_000 {
            let u = k as f64 / 20_000.0;
            let d = c.derivatives(u);
            worst = worst.max((d.point.norm() - 0.025).abs());
            // The velocity is tangent: perpendicular to the radius.
            assert!(d.point.dot(&d.d1).abs() < 1e-15, "u = {u}");
        }
        assert!(worst < 1e-12, "worst radius error {worst}");
        for p in c.sample(1001) {
            assert!((p.norm() - 0.025).abs() < 1e-12);
        }
        // Quarter points land on the axes (the parameterisation is not uniform in angle,
        // but symmetric).
        assert!((c.point(0.25) - Vec2::new(0.0, 0.025)).norm() < 1e-15);
        assert!((c.point(0.5) - Vec2::new(-0.025, 0.0)).norm() < 1e-15);
        assert!((c.point(0.75) - Vec2::new(0.0, -0.025)).norm() < 1e-15);
    }

    #[test]
    fn circle_with_textbook_weights_is_not_a_circle() {
        // Replacing 0.5 by √2/2 breaks it: the square-polygon circle needs w = 1/2.
        let mut spec = ContourPreset::Circle.spec();
        for w in &mut spec.weights {
            if *w == 0.5 {
                *w = std::f64::consts::FRAC_1_SQRT_2;
            }
        }
        let c = spec.build().unwrap();
        let worst = c
            .sample(1001)
            .iter()
            .map(|p| (p.norm() - 0.025).abs())
            .fold(0.0, f64::max);
        assert!(worst > 1e-4, "{worst}");
    }

    fn check_derivatives_fd(c: &Nurbs, n: usize) {
        let (a, b) = c.domain();
        let h = 1e-6 * (b - a);
        let scale = c
            .points()
            .iter()
            .map(|p| p.norm())
            .fold(0.0, f64::max)
            .max(1e-300)
            / (b - a);
        for k in 1..n {
            let u = a + (b - a) * k as f64 / n as f64 + 0.123_456 * (b - a) / n as f64;
            if u >= b || near_knot(c, u, h) {
                continue;
            }
            let d = c.derivatives(u);
            let dm = c.derivatives(u - h);
            let dp = c.derivatives(u + h);
            let fd1 = (dp.point - dm.point) / (2.0 * h);
            let fd2 = (dp.d1 - dm.d1) / (2.0 * h);
            let tol1 = 1e-6 * d.d1.norm().max(scale);
            let tol2 = 1e-5 * d.d2.norm().max(scale);
            assert!(
                (fd1 - d.d1).norm() <= tol1,
                "d1 at u={u}: {fd1} vs {}",
                d.d1
            );
            assert!(
                (fd2 - d.d2).norm() <= tol2,
                "d2 at u={u}: {fd2} vs {}",
                d.d2
            );
            assert_eq!(d.point, c.point(u));
        }
    }

    #[test]
    fn derivatives_match_finite_differences_on_presets() {
        for p in ContourPreset::ALL {
            check_derivatives_fd(&p.curve(), 500);
        }
    }

    #[test]
    fn every_degree_has_a_partition_of_unity_and_true_derivatives() {
        // Each degree has its own copy of the basis algorithm: check them all.
        for degree in 1..=MAX_DEGREE {
            let n = degree + 4;
            let pts = (0..n)
                .map(|i| {
                    let a = i as f64 * 0.9;
                    Vec2::new(a.cos() * (1.0 + 0.1 * i as f64), a.sin())
                })
                .collect();
            let weights = (0..n).map(|i| 1.0 + 0.3 * (i % 3) as f64).collect();
            let inner = n - degree - 1;
            let knots = (0..=degree)
                .map(|_| 0.0)
                .chain((1..=inner).map(|i| i as f64 / (inner + 1) as f64))
                .chain((0..=degree).map(|_| 1.0))
                .collect();
            let c = Nurbs::try_new(degree, pts, weights, knots).unwrap();
            for k in 0..=40 {
                let b = c.basis(k as f64 / 40.0);
                assert!(
                    (b.iter().sum::<f64>() - 1.0).abs() < 1e-14,
                    "degree {degree}"
                );
                assert!(b.iter().all(|&x| x >= 0.0));
                assert!(b.iter().filter(|&&x| x != 0.0).count() <= degree + 1);
            }
            check_derivatives_fd(&c, 200);
        }
    }

    #[test]
    fn degree_one_is_a_polyline() {
        let pts = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 2.0),
        ];
        let c = Nurbs::try_new(1, pts, vec![1.0; 3], vec![0.0, 0.0, 0.5, 1.0, 1.0]).unwrap();
        assert!((c.point(0.25) - Vec2::new(0.5, 0.0)).norm() < 1e-15);
        assert!((c.point(0.75) - Vec2::new(1.0, 1.0)).norm() < 1e-15);
        let d = c.derivatives(0.75);
        assert!((d.d1 - Vec2::new(0.0, 4.0)).norm() < 1e-12);
        assert_eq!(d.d2, Vec2::zeros());
        assert!((c.arc_length() - 3.0).abs() < 1e-13);
        assert_eq!(c.basis(0.5), vec![0.0, 1.0, 0.0]);
    }

    #[test]
    fn basis_has_one_entry_per_point() {
        let c = ContourPreset::Star.curve();
        let b = c.basis(0.33);
        assert_eq!(b.len(), 13);
        assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert_eq!(b.iter().filter(|&&x| x != 0.0).count(), 3);
        // At the C0 knot the curve interpolates control point 2.
        assert!((c.point(0.1) - c.points()[2]).norm() < 1e-15);
        assert!((c.point(0.8) - c.points()[10]).norm() < 1e-15);
    }

    #[test]
    fn every_error_variant() {
        let (p, pts, w, k) = base();
        assert!(Nurbs::try_new(p, pts.clone(), w.clone(), k.clone()).is_ok());

        assert_eq!(
            err(0, pts.clone(), w.clone(), k.clone()),
            NurbsError::DegreeZero
        );
        assert_eq!(
            err(8, pts.clone(), w.clone(), k.clone()),
            NurbsError::DegreeTooHigh { degree: 8, max: 7 }
        );
        assert_eq!(
            err(
                2,
                pts[..2].to_vec(),
                vec![1.0; 2],
                vec![0.0, 0.0, 0.0, 1.0, 1.0]
            ),
            NurbsError::TooFewPoints {
                degree: 2,
                min: 3,
                got: 2
            }
        );
        let many = line_points(257);
        let many_knots = {
            let mut v = vec![0.0; 3];
            v.extend((1..255).map(|i| i as f64));
            v.extend([255.0; 3]);
            v
        };
        assert_eq!(
            err(2, many, vec![1.0; 257], many_knots),
            NurbsError::TooManyPoints { got: 257, max: 256 }
        );
        assert_eq!(
            err(2, pts.clone(), vec![1.0; 3], k.clone()),
            NurbsError::WeightCount {
                points: 4,
                weights: 3
            }
        );
        let e = err(2, pts.clone(), w.clone(), k[..6].to_vec());
        assert_eq!(
            e,
            NurbsError::KnotCount {
                expected: 7,
                got: 6
            }
        );
        assert_eq!(
            e.to_string(),
            "knots has 6 entries, expected 7 (points + degree + 1)"
        );
        let mut bad = pts.clone();
        bad[1].y = f64::NAN;
        let e = err(2, bad, w.clone(), k.clone());
        assert!(matches!(
            e,
            NurbsError::NonFinitePoint {
                index: 1,
                coord: 1,
                ..
            }
        ));
        assert_eq!(e.to_string(), "points[1][1] = NaN is not finite");
        let mut bw = w.clone();
        bw[2] = f64::INFINITY;
        assert_eq!(
            err(2, pts.clone(), bw, k.clone()),
            NurbsError::NonFiniteWeight {
                index: 2,
                value: f64::INFINITY
            }
        );
        let mut bk = k.clone();
        bk[3] = f64::NAN;
        assert!(matches!(
            err(2, pts.clone(), w.clone(), bk),
            NurbsError::NonFiniteKnot { index: 3, .. }
        ));
        let mut bw = w.clone();
        bw[0] = 0.0;
        let e = err(2, pts.clone(), bw, k.clone());
        assert_eq!(
            e,
            NurbsError::NonPositiveWeight {
                index: 0,
                value: 0.0
            }
        );
        assert_eq!(e.to_string(), "weights[0] = 0 must be positive");
        let mut bw = w.clone();
        bw[3] = -2.0;
        assert!(matches!(
            err(2, pts.clone(), bw, k.clone()),
            NurbsError::NonPositiveWeight { index: 3, .. }
        ));
        let e = err(
            2,
            line_points(5),
            vec![1.0; 5],
            vec![0.0, 0.0, 0.0, 0.5, 0.2, 1.0, 1.0, 1.0],
        );
        assert_eq!(
            e,
            NurbsError::DecreasingKnots {
                index: 4,
                value: 0.2,
                prev: 0.5
            }
        );
        assert_eq!(
            e.to_string(),
            "knots[4] = 0.2 is less than knots[3] = 0.5 (knots must be non-decreasing)"
        );
        let e = err(
            2,
            pts.clone(),
            w.clone(),
            vec![0.0, 0.0, 0.1, 0.5, 1.0, 1.0, 1.0],
        );
        assert!(matches!(
            e,
            NurbsError::NotClamped {
                end: KnotEnd::Start,
                index: 2,
                ..
            }
        ));
        assert_eq!(
            e.to_string(),
            "knots[2] = 0.1 differs from knots[0] = 0 (the first degree + 1 = 3 knots must be \
             equal: clamped ends)"
        );
        assert!(matches!(
            err(
                2,
                pts.clone(),
                w.clone(),
                vec![0.0, 0.0, 0.0, 0.5, 0.9, 1.0, 1.0]
            ),
            NurbsError::NotClamped {
                end: KnotEnd::End,
                index: 4,
                reference: 6,
                ..
            }
        ));
        assert_eq!(
            err(2, pts.clone(), w.clone(), vec![0.5; 7]),
            NurbsError::ZeroDomain {
                start: 0.5,
                end: 0.5
            }
        );
        assert_eq!(
            err(
                2,
                pts.clone(),
                w.clone(),
                vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0]
            ),
            NurbsError::EndMultiplicity {
                end: KnotEnd::Start,
                value: 0.0,
                multiplicity: 4,
                max: 3
            }
        );
        assert!(matches!(
            err(
                2,
                pts.clone(),
                w.clone(),
                vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]
            ),
            NurbsError::EndMultiplicity {
                end: KnotEnd::End,
                multiplicity: 4,
                ..
            }
        ));
        let e = err(
            2,
            line_points(6),
            vec![1.0; 6],
            vec![0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0],
        );
        assert_eq!(
            e,
            NurbsError::InteriorMultiplicity {
                index: 3,
                value: 0.5,
                multiplicity: 3,
                degree: 2
            }
        );
        assert!(e.to_string().contains("discontinuous"));
        let c = Nurbs::try_new(p, pts, w, k).unwrap();
        assert!(matches!(
            c.with_point_moved(4, Vec2::zeros()),
            Err(NurbsError::IndexOutOfRange {
                index: 4,
                len: 4,
                ..
            })
        ));
        assert!(matches!(
            c.with_point_inserted(3),
            Err(NurbsError::IndexOutOfRange { index: 3, .. })
        ));
        assert!(matches!(
            c.with_point_removed(9),
            Err(NurbsError::IndexOutOfRange { index: 9, .. })
        ));
        assert!(matches!(
            c.with_weight(9, 1.0),
            Err(NurbsError::IndexOutOfRange { index: 9, .. })
        ));
        assert!(matches!(
            c.with_weight(1, -1.0),
            Err(NurbsError::NonPositiveWeight { index: 1, .. })
        ));
        assert!(matches!(
            c.with_point_moved(1, Vec2::new(f64::INFINITY, 0.0)),
            Err(NurbsError::NonFinitePoint {
                index: 1,
                coord: 0,
                ..
            })
        ));
        // Removing down to degree + 1 = 3 points is fine, below is refused.
        let c3 = c.with_point_removed(1).unwrap();
        assert_eq!(c3.points().len(), 3);
        assert_eq!(
            c3.with_point_removed(0),
            Err(NurbsError::TooFewPoints {
                degree: 2,
                min: 3,
                got: 2
            })
        );
    }

    #[test]
    fn spec_with_too_many_points_rejected_before_other_checks() {
        let spec = NurbsSpec {
            degree: 2,
            points: vec![[0.0, 0.0]; 10_000],
            weights: vec![],
            knots: vec![],
        };
        assert_eq!(
            spec.build(),
            Err(NurbsError::TooManyPoints {
                got: 10_000,
                max: MAX_CONTROL_POINTS
            })
        );
    }

    #[test]
    fn closest_point_on_curve_is_zero_distance() {
        for p in ContourPreset::ALL {
            let c = p.curve();
            for k in 0..=97 {
                let u = k as f64 / 97.0;
                let q = c.point(u);
                let cp = c.closest_point(q);
                assert!(cp.distance < 1e-12, "{} u={u}: {}", p.name(), cp.distance);
                assert!((cp.point - c.point(cp.u)).norm() < 1e-18);
            }
            // Corner points of the star, exactly at the knots.
            let cp = c.closest_point(c.point(0.1));
            assert!(cp.distance < 1e-12);
        }
    }

    #[test]
    fn closest_point_tricky_curves() {
        // Sharp corner: the samples descend straight through the knot.
        let sharp = Nurbs::try_new(
            1,
            vec![
                Vec2::new(0.0, -0.134_413_394_860_999_37),
                Vec2::new(0.0, 0.866_514_467_148_433_3),
                Vec2::new(0.152_592_291_418_781_25, 0.0),
                Vec2::new(0.0, 0.0),
            ],
            vec![3.450_042_136_097_172, 4.695_988_312_709_349, 0.1, 0.1],
            vec![
                0.0,
                0.0,
                0.070_562_710_215_826_11,
                0.092_279_612_054_196_48,
                0.1,
                0.1,
            ],
        )
        .unwrap();
        let q = sharp.point(0.070_070_549_640_325_95);
        assert!(sharp.closest_point(q).distance < 1e-12);
        assert!(sharp.closest_point_near(q, 0.07, 0.01).distance < 1e-12);
        // Tight turn: a local maximum of the distance between two samples.
        let turn = Nurbs::try_new(
            3,
            [
                [0.144_199_052_636_912_3, 0.085_984_125_692_387_03],
                [0.0, 0.944_714_792_191_032_5],
                [0.780_482_336_209_202_3, 0.731_167_865_456_002_5],
                [-0.444_737_576_951_496_46, -0.487_258_038_685_517_4],
                [0.0, 0.0],
                [0.0, 0.0],
            ]
            .iter()
            .map(|p| Vec2::new(p[0], p[1]))
            .collect(),
            vec![
                4.467_743_003_713_807_5,
                2.687_593_399_829_377,
                1.040_427_072_598_505_4,
                3.822_856_472_559_600_6,
                0.1,
                0.1,
            ],
            vec![
                0.0,
                0.0,
                0.0,
                0.0,
                0.063_809_717_058_434_02,
                0.063_809_717_058_434_02,
                0.1,
                0.1,
                0.1,
                0.1,
            ],
        )
        .unwrap();
        let q = turn.point(0.028_863_773_397_396_81);
        assert!(turn.closest_point(q).distance < 1e-12);
        // Hook at the end, near-cusp tip, and branches retracing a line with a very
        // uneven parameterisation.
        type Case<'a> = (usize, &'a [[f64; 2]], &'a [f64], &'a [f64], f64);
        let cases: [Case; 3] = [
            (
                2,
                &[
                    [0.911_431_200_272_323_3, 0.203_157_983_395_099_86],
                    [-0.280_748_704_522_730_1, -0.532_973_341_683_267_3],
                    [-0.239_078_457_965_411_05, -0.497_492_834_875_799_87],
                ],
                &[2.687_597_779_342_116, 0.834_662_530_393_031, 0.1],
                &[0.0, 0.0, 0.0, 0.1, 0.1, 0.1],
                0.097_586_836_732_399_45,
            ),
            (
                2,
                &[
                    [0.088_910_543_276_523_53, 0.415_051_803_542_650_64],
                    [-0.650_356_120_106_872_5, -0.597_480_751_976_364_1],
                    [-0.090_824_403_396_700_93, 0.173_864_986_773_210_8],
                    [0.0, 0.0],
                    [0.0, 0.0],
                    [0.0, 0.0],
                    [0.0, 0.0],
                ],
                &[
                    0.966_689_286_816_712_7,
                    2.909_782_234_716_369,
                    2.974_576_369_968_682_7,
                    0.1,
                    0.1,
                    0.1,
                    0.1,
                ],
                &[
                    0.0,
                    0.0,
                    0.0,
                    0.037_303_380_737_654_28,
                    0.037_303_380_737_654_28,
                    0.069_141_805_017_452_55,
                    0.081_111_052_660_686_66,
                    0.1,
                    0.1,
                    0.1,
                ],
                0.015_376_463_797_424_175,
            ),
            (
                3,
                &[
                    [0.0, 0.0],
                    [0.586_633_363_284_416_2, -0.877_986_039_575_855_4],
                    [0.0, 0.0],
                    [0.0, 0.615_510_097_389_571_7],
                    [0.0, -0.656_481_426_678_504_5],
                    [0.0, 0.0],
                    [0.0, 0.0],
                    [0.0, 0.0],
                    [0.0, 0.0],
                    [0.0, 0.0],
                    [0.0, 0.0],
                ],
                &[
                    1.288_459_178_595_909,
                    4.315_130_998_411_313_5,
                    4.334_541_464_459_247,
                    4.090_216_224_362_333,
                    0.1,
                    0.1,
                    0.1,
                    0.1,
                    0.1,
                    0.1,
                    0.1,
                ],
                &[
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    0.011_228_542_652_213_128,
                    0.041_747_785_181_408_98,
                    0.041_747_785_181_408_98,
                    0.041_747_785_181_408_98,
                    0.081_007_251_097_364_06,
                    0.081_007_251_097_364_06,
                    0.081_007_251_097_364_06,
                    0.1,
                    0.1,
                    0.1,
                    0.1,
                ],
                0.041_535_345_069_804_7,
            ),
        ];
        for (degree, pts, w, k, u) in cases {
            let c = Nurbs::try_new(
                degree,
                pts.iter().map(|p| Vec2::new(p[0], p[1])).collect(),
                w.to_vec(),
                k.to_vec(),
            )
            .unwrap();
            let q = c.point(u);
            assert!(c.closest_point(q).distance < 1e-12, "u = {u}");
        }
    }

    #[test]
    fn closest_point_off_circle() {
        let c = ContourPreset::Circle.curve();
        for k in 0..50 {
            let th = k as f64 * 0.1371;
            let q = Vec2::new(th.cos(), th.sin()) * 0.03;
            let cp = c.closest_point(q);
            assert!((cp.distance - 0.005).abs() < 1e-12, "{}", cp.distance);
            assert!((cp.point - q * (0.025 / 0.03)).norm() < 1e-12);
            let inside = q * (0.02 / 0.03);
            assert!((c.closest_point(inside).distance - 0.005).abs() < 1e-12);
        }
    }

    #[test]
    fn closest_point_near_agrees_with_global() {
        for p in ContourPreset::ALL {
            let c = p.curve();
            for k in 1..60 {
                let u = k as f64 / 60.0 + 0.003;
                let d = c.derivatives(u);
                let normal = Vec2::new(-d.d1.y, d.d1.x).normalize();
                let q = d.point + normal * 2e-4;
                let g = c.closest_point(q);
                let l = c.closest_point_near(q, u + 0.01, 0.05);
                assert!(
                    (g.distance - l.distance).abs() < 1e-12,
                    "{} u={u}: {} vs {}",
                    p.name(),
                    g.distance,
                    l.distance
                );
                assert!(l.distance <= 2e-4 + 1e-12);
            }
        }
        let c = ContourPreset::Circle.curve();
        let q = Vec2::new(0.03, 0.0);
        assert!((c.closest_point_near(q, f64::NAN, 0.1).distance - 0.005).abs() < 1e-12);
        let z = c.closest_point_near(q, 0.3, 0.0);
        assert_eq!(z.u, 0.3);
    }

    #[test]
    fn arc_lengths() {
        let c = ContourPreset::Circle.curve();
        let l = c.arc_length();
        let exact = 2.0 * std::f64::consts::PI * 0.025;
        assert!((l - exact).abs() <= 1e-9 * exact, "{l} vs {exact}");
        assert!((l - exact).abs() <= 1e-13, "{l} vs {exact}");
        let half = c.arc_length_between(0.0, 0.5);
        assert!((half - exact / 2.0).abs() < 1e-14);
        assert!((c.arc_length_between(0.5, 0.0) + half).abs() < 1e-15);
        for p in ContourPreset::ALL {
            let c = p.curve();
            let l = c.arc_length();
            // Polyline of dense samples is a lower bound, converging from below.
            let pts = c.sample(200_001);
            let poly: f64 = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
            assert!(poly <= l * (1.0 + 1e-12));
            assert!((l - poly) / l < 1e-8, "{}: {l} vs {poly}", p.name());
            let split = c.arc_length_between(0.0, 0.37) + c.arc_length_between(0.37, 1.0);
            assert!((split - l).abs() <= 1e-13 * l);
        }
    }

    #[test]
    fn sample_counts() {
        let c = ContourPreset::Heart.curve();
        assert!(c.sample(0).is_empty());
        assert_eq!(c.sample(1), vec![c.point(0.0)]);
        let s = c.sample(5);
        assert_eq!(s.len(), 5);
        assert_eq!(s[0], c.point(0.0));
        assert_eq!(s[2], c.point(0.5));
        assert_eq!(s[4], c.point(1.0));
    }

    #[test]
    fn editing_keeps_valid_curves() {
        let c = ContourPreset::Star.curve();
        let ins = c.with_point_inserted(5).unwrap();
        assert_eq!(ins.points().len(), 14);
        assert_eq!(ins.points()[6], (c.points()[5] + c.points()[6]) * 0.5);
        assert_eq!(ins.domain(), c.domain());
        let rem = c.with_point_removed(0).unwrap();
        assert_eq!(rem.points().len(), 12);
        assert_eq!(rem.points()[0], c.points()[1]);
        let mv = c.with_point_moved(3, Vec2::new(0.1, 0.2)).unwrap();
        assert_eq!(mv.points()[3], Vec2::new(0.1, 0.2));
        assert_eq!(mv.knots(), c.knots());
        let w = c.with_weight(3, 2.0).unwrap();
        assert_eq!(w.weights()[3], 2.0);
        // Degree 1: averaging reproduces Greville = knots.
        let poly = Nurbs::try_new(
            1,
            line_points(3),
            vec![1.0; 3],
            vec![0.0, 0.0, 0.5, 1.0, 1.0],
        )
        .unwrap();
        let p2 = poly.with_point_inserted(0).unwrap();
        assert_eq!(p2.knots(), &[0.0, 0.0, 0.25, 0.5, 1.0, 1.0]);
        let full =
            (0..MAX_CONTROL_POINTS).fold(poly, |acc, _| acc.with_point_inserted(0).unwrap_or(acc));
        assert_eq!(full.points().len(), MAX_CONTROL_POINTS);
        assert!(matches!(
            full.with_point_inserted(0),
            Err(NurbsError::TooManyPoints { .. })
        ));
    }

    /// Random valid curves: degree 1..=5, up to degree + 8 points, random interior knots
    /// with multiplicities up to the degree, random domain.
    fn curve_strategy() -> impl Strategy<Value = Nurbs> {
        (1usize..=5)
            .prop_flat_map(|p| (Just(p), p + 1..=p + 8))
            .prop_flat_map(|(p, n)| {
                let interior = n - p - 1;
                (
                    Just(p),
                    prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0), n),
                    prop::collection::vec(0.1f64..5.0, n),
                    prop::collection::vec((0.05f64..1.0, 1usize..=p), interior + 1),
                    -10.0f64..10.0,
                    0.1f64..10.0,
                )
            })
            .prop_map(|(p, pts, ws, gaps, a, len)| {
                let n = pts.len();
                let interior = n - p - 1;
                let mut cum = Vec::new();
                let mut acc = 0.0;
                let mut gi = 0;
                while cum.len() < interior {
                    acc += gaps[gi].0;
                    for _ in 0..gaps[gi].1 {
                        if cum.len() < interior {
                            cum.push(acc);
                        }
                    }
                    gi += 1;
                }
                let total = acc + gaps[gi].0;
                let mut knots = vec![a; p + 1];
                knots.extend(cum.iter().map(|c| a + len * c / total));
                knots.extend(vec![a + len; p + 1]);
                Nurbs::try_new(
                    p,
                    pts.into_iter().map(|(x, y)| Vec2::new(x, y)).collect(),
                    ws,
                    knots,
                )
                .unwrap()
            })
    }

    proptest! {
        // No regression files: the interesting shrunk cases are unit tests above.
        #![proptest_config(ProptestConfig {
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        #[test]
        fn prop_quadratic_basis_is_the_general_algorithm_to_the_bit(
            c in curve_strategy().prop_filter("quadratic", |c| c.degree() == 2),
            t in 0.0f64..=1.0,
            nd in 0usize..=2,
        ) {
            let (a, b) = c.domain();
            // Inside the domain, at its ends, and at every knot (a span's left end).
            let mut us = vec![a + (b - a) * t, a, b];
            us.extend(c.knots().iter().copied());
            for u in us {
                let span = c.span(u);
                let fast = c.basis_ders_quadratic(span, u, nd);
                let general = c.basis_ders_of::<3>(span, u, nd);
                prop_assert_eq!(fast.map(|r| r.map(f64::to_bits)), general.map(|r| r.map(f64::to_bits)));
            }
        }

        #[test]
        fn prop_partition_of_unity(c in curve_strategy(), t in 0.0f64..=1.0) {
            let (a, b) = c.domain();
            let u = a + (b - a) * t;
            let basis = c.basis(u);
            prop_assert_eq!(basis.len(), c.points().len());
            prop_assert!(basis.iter().all(|&x| x >= -1e-15));
            prop_assert!((basis.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }

        #[test]
        fn prop_clamped_ends(c in curve_strategy()) {
            let (a, b) = c.domain();
            let n = c.points().len();
            prop_assert!((c.point(a) - c.points()[0]).norm() < 1e-12);
            prop_assert!((c.point(b) - c.points()[n - 1]).norm() < 1e-12);
        }

        #[test]
        fn prop_weight_scaling_invariance(
            c in curve_strategy(),
            scale in 1e-3f64..1e3,
            t in 0.0f64..=1.0,
        ) {
            let (a, b) = c.domain();
            let u = a + (b - a) * t;
            let scaled = Nurbs::try_new(
                c.degree(),
                c.points().to_vec(),
                c.weights().iter().map(|w| w * scale).collect(),
                c.knots().to_vec(),
            ).unwrap();
            let d0 = c.derivatives(u);
            let d1 = scaled.derivatives(u);
            prop_assert!((d0.point - d1.point).norm() < 1e-12);
            prop_assert!((d0.d1 - d1.d1).norm() < 1e-9 * (1.0 + d0.d1.norm()));
        }

        #[test]
        fn prop_derivatives_match_fd(c in curve_strategy()) {
            check_derivatives_fd(&c, 37);
        }

        #[test]
        fn prop_insert_builds(c in curve_strategy(), pick in 0usize..1000) {
            let n = c.points().len();
            let after = pick % (n - 1);
            let ins = c.with_point_inserted(after).unwrap();
            prop_assert_eq!(ins.points().len(), n + 1);
            prop_assert_eq!(ins.domain(), c.domain());
            prop_assert_eq!(ins.points()[after + 1], (c.points()[after] + c.points()[after + 1]) * 0.5);
            prop_assert!(ins.to_spec().build().is_ok());
            // And back down.
            let back = ins.with_point_removed(after + 1).unwrap();
            prop_assert_eq!(back.points(), c.points());
        }

        #[test]
        fn prop_remove_refuses_below_min(c in curve_strategy(), pick in 0usize..1000) {
            let n = c.points().len();
            let index = pick % n;
            match c.with_point_removed(index) {
                Ok(r) => {
                    prop_assert!(n > c.degree() + 1);
                    prop_assert_eq!(r.points().len(), n - 1);
                    prop_assert!(r.to_spec().build().is_ok());
                }
                Err(e) => {
                    prop_assert_eq!(n, c.degree() + 1);
                    prop_assert_eq!(e, NurbsError::TooFewPoints {
                        degree: c.degree(), min: c.degree() + 1, got: n - 1
                    });
                }
            }
        }

        #[test]
        fn prop_closest_point_of_curve_point(c in curve_strategy(), t in 0.0f64..=1.0) {
            let (a, b) = c.domain();
            let q = c.point(a + (b - a) * t);
            prop_assert!(c.closest_point(q).distance < 1e-9);
        }
    }
}
