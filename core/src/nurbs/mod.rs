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
//!
//! The rules on the knots alone are those of [`KnotVector`], a type that can only hold a
//! valid knot vector. Modules: `curve` (the curve and its serde form), `knots`, `basis`
//! (basis functions), `eval` (point and derivatives), `closest` (closest point for the
//! contour error), `length` (arc length), `edit` and `insert` (the dashboard's edits; `insert` adds a point by Boehm's knot
//! insertion, keeping the curve), `contour_preset`
//! (the paper's four contours) and `error`.

mod basis;
mod closest;
mod contour_preset;
mod curve;
mod edit;
mod error;
mod eval;
mod insert;
mod knots;
mod length;
mod limits;

pub use closest::ClosestPoint;
pub use contour_preset::ContourPreset;
pub use curve::{Nurbs, NurbsSpec};
pub use error::{KnotEnd, NurbsError};
pub use eval::CurveDerivatives;
pub use knots::KnotVector;
pub use limits::{MAX_CONTROL_POINTS, MAX_DEGREE};

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;
