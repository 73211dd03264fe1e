//! The knot vector of a curve, as a type that can only hold a valid one.

use super::error::{KnotEnd, NurbsError};
use super::limits::{MAX_CONTROL_POINTS, MAX_DEGREE};

/// A valid knot vector for a curve of [`KnotVector::degree`] with
/// [`KnotVector::points`] control points: `points + degree + 1` finite, non-decreasing
/// knots with clamped ends, a domain of non-zero length and no interior knot repeated more
/// than `degree` times (the rules of the [module documentation](super)).
///
/// ```
/// use xytune_core::nurbs::{KnotVector, NurbsError};
/// let k = KnotVector::try_new(2, 4, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0])?;
/// assert_eq!(k.domain(), (0.0, 1.0));
/// assert!(KnotVector::try_new(2, 4, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).is_err());
/// # Ok::<(), NurbsError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct KnotVector {
    degree: usize,
    knots: Vec<f64>,
}

impl KnotVector {
    /// Checks `knots` for a curve of `degree` with `points` control points, returning the
    /// first rule violated (in the same order as [`super::Nurbs::try_new`]).
    pub fn try_new(degree: usize, points: usize, knots: Vec<f64>) -> Result<Self, NurbsError> {
        Self::check_sizes(degree, points)?;
        Self::check_count(degree, points, &knots)?;
        Self::check_finite(&knots)?;
        Self::try_clamped(degree, knots)
    }

    /// The degree and number of control points are within the limits and fit together.
    pub(super) fn check_sizes(degree: usize, points: usize) -> Result<(), NurbsError> {
        if degree == 0 {
            return Err(NurbsError::DegreeZero);
        }
        if degree > MAX_DEGREE {
            return Err(NurbsError::DegreeTooHigh {
                degree,
                max: MAX_DEGREE,
            });
        }
        let n = points;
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
        Ok(())
    }

    /// There are `points + degree + 1` knots.
    pub(super) fn check_count(
        degree: usize,
        points: usize,
        knots: &[f64],
    ) -> Result<(), NurbsError> {
        let expected = points + degree + 1;
        if knots.len() != expected {
            return Err(NurbsError::KnotCount {
                expected,
                got: knots.len(),
            });
        }
        Ok(())
    }

    /// Every knot is finite.
    pub(super) fn check_finite(knots: &[f64]) -> Result<(), NurbsError> {
        for (index, &value) in knots.iter().enumerate() {
            if !value.is_finite() {
                return Err(NurbsError::NonFiniteKnot { index, value });
            }
        }
        Ok(())
    }

    /// Checks the shape of knots whose sizes, count and finiteness are already checked:
    /// non-decreasing, clamped ends, non-empty domain, multiplicities.
    pub(super) fn try_clamped(degree: usize, knots: Vec<f64>) -> Result<Self, NurbsError> {
        let n = knots.len() - degree - 1;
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
        Ok(Self { degree, knots })
    }

    /// Wraps knots that are valid by construction (the contour presets' constant tables,
    /// which the unit tests check); the caller re-checks them in debug builds.
    pub(super) fn trusted(degree: usize, knots: Vec<f64>) -> Self {
        Self { degree, knots }
    }

    /// The curve degree the knots are for.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The number of control points the knots are for: `len - degree - 1`.
    pub fn points(&self) -> usize {
        self.knots.len() - self.degree - 1
    }

    /// The knots.
    pub fn as_slice(&self) -> &[f64] {
        &self.knots
    }

    /// Parameter domain `(knots[degree], knots[points])`.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.points()])
    }

    /// Knot span index `i` with `knots[i] ≤ u < knots[i+1]` (last span for `u = end`).
    /// `u` must already be clamped into the domain.
    pub(super) fn span(&self, u: f64) -> usize {
        let n = self.points();
        let p = self.degree;
        if u >= self.knots[n] {
            return n - 1;
        }
        let idx = self.knots[..=n].partition_point(|&k| k <= u);
        idx.saturating_sub(1).clamp(p, n - 1)
    }

    /// Non-empty knot spans `(knots[i], knots[i+1])` of the domain, in order.
    pub fn spans(&self) -> Vec<(f64, f64)> {
        let n = self.points();
        (self.degree..n)
            .filter(|&i| self.knots[i + 1] > self.knots[i])
            .map(|i| (self.knots[i], self.knots[i + 1]))
            .collect()
    }

    /// Greville abscissae `ξ_i = (t_{i+1} + … + t_{i+p}) / p`: one parameter per control
    /// point, strictly increasing for a valid curve.
    pub(super) fn greville(&self) -> Vec<f64> {
        let p = self.degree;
        (0..self.points())
            .map(|i| self.knots[i + 1..=i + p].iter().sum::<f64>() / p as f64)
            .collect()
    }
}
