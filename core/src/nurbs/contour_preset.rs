//! The four reference contours of the paper: circle, bowknot, heart and star.

use super::curve::{Nurbs, NurbsSpec};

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
        let curve = Nurbs::from_trusted_spec(self.spec());
        debug_assert!(
            Nurbs::try_new(
                curve.degree(),
                curve.points().to_vec(),
                curve.weights().to_vec(),
                curve.knots().to_vec()
            )
            .is_ok(),
            "preset {} is invalid",
            self.name()
        );
        curve
    }

    /// The preset whose contour `spec` is, exactly (an edited contour is none).
    pub fn of(spec: &NurbsSpec) -> Option<ContourPreset> {
        Self::ALL.into_iter().find(|p| p.spec() == *spec)
    }
}
