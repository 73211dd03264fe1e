//! Editing a curve for the dashboard: remove and move control points, set a weight (adding
//! one, by knot insertion, is in `insert`). Every edit returns a new, validated curve.

use super::curve::Nurbs;
use super::error::NurbsError;
use crate::Vec2;

impl Nurbs {
    /// Removes `points[index]` (UI editor). Refuses with [`NurbsError::TooFewPoints`] if
    /// fewer than `degree + 1` points would remain. Every remaining point keeps its
    /// Greville parameter and the knots are rebuilt from these by averaging (interior knot
    /// `j` = mean of `ξ_j … ξ_{j+degree-1}`, same domain, clamped ends), so the result is
    /// always valid; the shape changes locally (multiple knots become simple ones).
    pub fn with_point_removed(&self, index: usize) -> Result<Nurbs, NurbsError> {
        self.check_index(index, "remove")?;
        let n = self.points().len();
        if n - 1 < self.degree() + 1 {
            return Err(NurbsError::TooFewPoints {
                degree: self.degree(),
                min: self.degree() + 1,
                got: n - 1,
            });
        }
        let mut xi = self.knot_vector().greville();
        let mut points = self.points().to_vec();
        let mut weights = self.weights().to_vec();
        points.remove(index);
        weights.remove(index);
        xi.remove(index);
        let (a, b) = self.domain();
        let knots = averaged_knots(self.degree(), &xi, a, b);
        Nurbs::try_new(self.degree(), points, weights, knots)
    }

    /// `index` must name an existing control point for editing operation `what`.
    fn check_index(&self, index: usize, what: &'static str) -> Result<(), NurbsError> {
        let len = self.points().len();
        if index >= len {
            return Err(NurbsError::IndexOutOfRange { index, len, what });
        }
        Ok(())
    }

    /// Moves `points[index]` to `to` (knots and weights unchanged). `to` must be finite.
    pub fn with_point_moved(&self, index: usize, to: Vec2) -> Result<Nurbs, NurbsError> {
        self.check_index(index, "move")?;
        let mut points = self.points().to_vec();
        points[index] = to;
        Nurbs::try_new(
            self.degree(),
            points,
            self.weights().to_vec(),
            self.knots().to_vec(),
        )
    }

    /// Sets `weights[index] = w` (must be finite and positive; knots unchanged).
    pub fn with_weight(&self, index: usize, w: f64) -> Result<Nurbs, NurbsError> {
        self.check_index(index, "set weight")?;
        let mut weights = self.weights().to_vec();
        weights[index] = w;
        Nurbs::try_new(
            self.degree(),
            self.points().to_vec(),
            weights,
            self.knots().to_vec(),
        )
    }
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
