//! The validated curve (control points, weights, knot vector) and its serde form.

use super::error::NurbsError;
use super::knots::KnotVector;
use crate::Vec2;

/// serde form stored in scenarios; coordinates in metres.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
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

/// A validated NURBS curve. Construct with [`Nurbs::try_new`] or [`NurbsSpec::build`].
#[derive(Debug, Clone, PartialEq)]
pub struct Nurbs {
    points: Vec<Vec2>,
    weights: Vec<f64>,
    knots: KnotVector,
}

impl Nurbs {
    /// Validates and builds a curve. See the module documentation for the rules; the first
    /// rule violated is returned.
    pub fn try_new(
        degree: usize,
        points: Vec<Vec2>,
        weights: Vec<f64>,
        knots: Vec<f64>,
    ) -> Result<Self, NurbsError> {
        let n = points.len();
        KnotVector::check_sizes(degree, n)?;
        if weights.len() != n {
            return Err(NurbsError::WeightCount {
                points: n,
                weights: weights.len(),
            });
        }
        KnotVector::check_count(degree, n, &knots)?;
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
        KnotVector::check_finite(&knots)?;
        for (index, &value) in weights.iter().enumerate() {
            if value <= 0.0 {
                return Err(NurbsError::NonPositiveWeight { index, value });
            }
        }
        let knots = KnotVector::try_clamped(degree, knots)?;
        Ok(Self {
            points,
            weights,
            knots,
        })
    }

    /// The curve of a spec that is valid by construction (a contour preset's table); the
    /// caller re-checks it in debug builds.
    pub(super) fn from_trusted_spec(spec: NurbsSpec) -> Self {
        Self {
            points: spec.points.iter().map(|p| Vec2::new(p[0], p[1])).collect(),
            weights: spec.weights,
            knots: KnotVector::trusted(spec.degree, spec.knots),
        }
    }

    /// The serde form of this curve.
    pub fn to_spec(&self) -> NurbsSpec {
        NurbsSpec {
            degree: self.degree(),
            points: self.points.iter().map(|p| [p.x, p.y]).collect(),
            weights: self.weights.clone(),
            knots: self.knots().to_vec(),
        }
    }

    /// Curve degree.
    pub fn degree(&self) -> usize {
        self.knots.degree()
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
        self.knots.as_slice()
    }

    /// Knot vector, as its checked type.
    pub fn knot_vector(&self) -> &KnotVector {
        &self.knots
    }

    /// Parameter domain `(knots[degree], knots[points])`; `(0, 1)` for the presets.
    pub fn domain(&self) -> (f64, f64) {
        self.knots.domain()
    }

    /// Non-empty knot spans `(knots[i], knots[i+1])` of the domain, in order.
    pub fn spans(&self) -> Vec<(f64, f64)> {
        self.knots.spans()
    }

    /// Clamps `u` into the domain; NaN maps to the domain start.
    pub(super) fn clamp_u(&self, u: f64) -> f64 {
        let (a, b) = self.domain();
        if u.is_nan() {
            a
        } else {
            u.clamp(a, b)
        }
    }
}
