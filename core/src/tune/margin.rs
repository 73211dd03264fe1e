//! Stability margins: how far one plant parameter can move from a scenario's plant before
//! its controller fails, with every gain held.
//!
//! "Fails" is either of two things on the given contours: the tuner's stop rule
//! ([`StopRule`]: a contour error over its limit, by default 1 mm, or the command at the
//! current limit for too many periods), or a mean ATE over the contours more than
//! [`ATE_GROWTH`] times the unchanged plant's (a controller that completes but tracks
//! twice as badly has lost what it was tuned for). The margin is the first failure met
//! walking outwards on a grid from no change to the
//! parameter's far end, refined by bisection between the last grid point that passed and
//! the first that failed. A controller that fails at some change and passes again beyond
//! it is reported at its first failure.

use serde::{Deserialize, Serialize};

use super::evaluate::evaluate;
use super::objective::StopRule;
use super::spec::TuneSpec;
use crate::nurbs::ContourPreset;
use crate::scenario::Scenario;

/// A plant parameter a margin is taken along.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MarginAxis {
    /// Plant mass heavier than the model: mismatch in mass × f, f from 1 up to 10.
    MassUp,
    /// Plant mass lighter than the model: mismatch in mass × f, f from 1 down to 0.1.
    MassDown,
    /// Friction (viscous, Coulomb, static) × f, f from 1 up to 10.
    FrictionUp,
    /// Force constant × f, f from 1 down to 0.1.
    KtDown,
    /// Input backlash per axis + a, a from 0 up to 0.2 A.
    Backlash,
}

impl MarginAxis {
    /// Every axis, in report order.
    pub const ALL: [MarginAxis; 5] = [
        MarginAxis::MassUp,
        MarginAxis::MassDown,
        MarginAxis::FrictionUp,
        MarginAxis::KtDown,
        MarginAxis::Backlash,
    ];

    /// Identifier in JSON.
    pub fn id(self) -> &'static str {
        match self {
            MarginAxis::MassUp => "mass_up",
            MarginAxis::MassDown => "mass_down",
            MarginAxis::FrictionUp => "friction_up",
            MarginAxis::KtDown => "kt_down",
            MarginAxis::Backlash => "backlash",
        }
    }

    /// The change at no change, and at the far end of the search.
    fn ends(self) -> (f64, f64) {
        match self {
            MarginAxis::MassUp | MarginAxis::FrictionUp => (1.0, 10.0),
            MarginAxis::MassDown | MarginAxis::KtDown => (1.0, 0.1),
            MarginAxis::Backlash => (0.0, 0.2),
        }
    }

    /// Whether the search is on a log scale (the multipliers) or a linear one (backlash).
    fn log(self) -> bool {
        !matches!(self, MarginAxis::Backlash)
    }

    /// `base` with the parameter moved by `x` (a multiplier, or amperes of backlash).
    pub fn apply(self, base: &Scenario, x: f64) -> Scenario {
        let mut s = base.clone();
        let m = &mut s.plant.mismatch;
        match self {
            MarginAxis::MassUp | MarginAxis::MassDown => m.mass *= x,
            MarginAxis::FrictionUp => m.friction *= x,
            MarginAxis::KtDown => m.kt *= x,
            MarginAxis::Backlash => {
                s.plant.x.backlash += x;
                s.plant.y.backlash += x;
            }
        }
        s
    }

    /// The point a fraction `t` ∈ [0, 1] of the way from no change to the far end.
    fn at(self, t: f64) -> f64 {
        let (a, b) = self.ends();
        if self.log() {
            a * libm::pow(b / a, t)
        } else {
            a + (b - a) * t
        }
    }
}

/// The margin along one axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Margin {
    /// The axis.
    pub axis: MarginAxis,
    /// The largest change found to pass (a multiplier, or A of backlash); the far end of
    /// the search if nothing failed, the no-change value if the unchanged plant fails.
    pub passes: f64,
    /// The smallest change found to fail, if any.
    pub fails: Option<f64>,
}

/// How many times the unchanged plant's mean ATE a changed plant may reach and pass.
pub const ATE_GROWTH: f64 = 2.0;

/// Grid points of the outward walk (after the no-change point).
const GRID: usize = 8;
/// Bisection steps between the last passing and the first failing grid point.
const BISECT: usize = 6;

/// The margin of `scenario`'s gains along `axis`, on `contours` (none: the scenario's
/// own), stopped by `stop`.
pub fn margin(
    scenario: &Scenario,
    contours: &[ContourPreset],
    stop: StopRule,
    axis: MarginAxis,
) -> Margin {
    let mut spec = TuneSpec::new(scenario.clone(), Vec::new());
    spec.contours = contours.to_vec();
    spec.stop = stop;
    let mean_ate = |t: f64| {
        let e = evaluate(&spec, &axis.apply(scenario, axis.at(t)));
        let n = e.runs.len().max(1) as f64;
        e.failure
            .is_none()
            .then(|| e.runs.iter().map(|r| r.metrics.ate).sum::<f64>() / n)
    };
    let no_margin = Margin {
        axis,
        passes: axis.at(0.0),
        fails: Some(axis.at(0.0)),
    };
    let Some(ate0) = mean_ate(0.0) else {
        return no_margin;
    };
    let passes_at = |t: f64| mean_ate(t).is_some_and(|a| a <= ATE_GROWTH * ate0);
    let mut lo = 0.0;
    let mut hi = None;
    for k in 1..=GRID {
        let t = k as f64 / GRID as f64;
        if passes_at(t) {
            lo = t;
        } else {
            hi = Some(t);
            break;
        }
    }
    let Some(mut hi) = hi else {
        return Margin {
            axis,
            passes: axis.at(1.0),
            fails: None,
        };
    };
    for _ in 0..BISECT {
        let mid = 0.5 * (lo + hi);
        if passes_at(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Margin {
        axis,
        passes: axis.at(lo),
        fails: Some(axis.at(hi)),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::presets;

    fn short(mut s: Scenario) -> Scenario {
        // The first fifth of the 10 s traversal.
        s.duration = 2.0;
        s
    }

    #[test]
    fn the_walk_spans_its_ends() {
        for axis in MarginAxis::ALL {
            let (a, b) = axis.ends();
            assert_eq!(axis.at(0.0), a);
            assert!((axis.at(1.0) - b).abs() < 1e-12 * b.abs().max(1.0));
        }
        let s = presets::reproduction();
        assert_eq!(MarginAxis::Backlash.apply(&s, 0.05).plant.x.backlash, 0.05);
        assert_eq!(MarginAxis::KtDown.apply(&s, 0.5).plant.mismatch.kt, 0.5);
    }

    fn mean_ate(s: &Scenario) -> Option<f64> {
        let e = evaluate(&TuneSpec::new(s.clone(), Vec::new()), s);
        e.failure.is_none().then(|| e.runs[0].metrics.ate)
    }

    #[test]
    fn the_margin_brackets_the_first_doubling_of_the_error() {
        // PID+FF on the circle under backlash: the error grows with the play.
        let s =
            short(presets::reproduction().with_controller(crate::scenario::ControllerKind::PidFf));
        let m = margin(&s, &[], StopRule::default(), MarginAxis::Backlash);
        let f = m.fails.expect("0.2 A of play breaks PID+FF");
        // The bracket is tight after the bisection: 0.2 A / 8 / 2⁶.
        assert!(
            f > m.passes && f - m.passes <= 0.2 / 8.0 / 64.0 + 1e-12,
            "{m:?}"
        );
        let ate0 = mean_ate(&s).unwrap();
        let at = |a: f64| mean_ate(&MarginAxis::Backlash.apply(&s, a));
        assert!(at(m.passes).unwrap() <= ATE_GROWTH * ate0, "{m:?}");
        assert!(at(f).is_none_or(|a| a > ATE_GROWTH * ate0), "{m:?}");
        // A tighter stop rule can only shrink it.
        let tight = StopRule {
            contour_limit: 20e-6,
            ..StopRule::default()
        };
        assert!(margin(&s, &[], tight, MarginAxis::Backlash).passes <= m.passes);
    }

    #[test]
    fn a_plant_that_fails_unchanged_has_no_margin() {
        let s = short(presets::reproduction());
        let impossible = StopRule {
            contour_limit: 1e-12,
            ..StopRule::default()
        };
        let m = margin(&s, &[], impossible, MarginAxis::MassUp);
        assert_eq!(m.passes, 1.0);
        assert_eq!(m.fails, Some(1.0));
    }
}
