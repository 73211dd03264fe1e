//! The supervised start: a jerk-limited straight move from wherever the stage is to a
//! target (the contour's start before a run, or any point for a jog), run by the same
//! control loop and supervisor as a contour. The move is itself a scenario: the run's own,
//! with a two-point line for its contour and the S-curve feed-rate law for its time law, so
//! nothing about it is new to the loop, the supervisor or the logs.

use crate::nurbs::NurbsSpec;
use crate::safety::SafetyLimits;
use crate::scenario::Scenario;
use crate::timelaw::TimeLaw;

/// Closer than this to the target, no move is made, m.
pub const ALREADY_THERE: f64 = 2e-6;
/// The move's top speed as a fraction of the supervisor's velocity limit.
pub const SPEED_SHARE: f64 = 0.5;
/// Top speed of a move, at most, m/s.
pub const MAX_SPEED: f64 = 0.02;
/// Acceleration of a move, m/s².
pub const ACCEL: f64 = 0.1;
/// Jerk of a move, m/s³.
pub const JERK: f64 = 2.0;
/// Time held at the target after the move, for the axes to settle, s.
pub const SETTLE: f64 = 0.3;

/// Why a move is refused before it starts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ApproachError {
    /// A position is not a finite number.
    #[error("the {what} position ({x}, {y}) m is not finite")]
    NotFinite {
        /// `stage` or `target`.
        what: &'static str,
        /// X, m.
        x: f64,
        /// Y, m.
        y: f64,
    },
    /// A position is outside the soft limits (a straight move between two points inside
    /// them stays inside: the box is convex).
    #[error(
        "the {what} position ({x_mm:.3}, {y_mm:.3}) mm is outside the soft limits \
         [{min_x_mm:.3}, {max_x_mm:.3}] × [{min_y_mm:.3}, {max_y_mm:.3}] mm"
    )]
    OutsideSoftLimits {
        /// `stage` or `target`.
        what: &'static str,
        /// X, mm.
        x_mm: f64,
        /// Y, mm.
        y_mm: f64,
        /// Soft minimum X, mm.
        min_x_mm: f64,
        /// Soft maximum X, mm.
        max_x_mm: f64,
        /// Soft minimum Y, mm.
        min_y_mm: f64,
        /// Soft maximum Y, mm.
        max_y_mm: f64,
    },
    /// The move's scenario is invalid (for example, longer than a run may be).
    #[error("the move cannot be planned: {0}")]
    Plan(String),
}

/// The move of `base`'s stage from `from` to `to` (m) under `limits`, as a scenario to run
/// with those limits; `None` when the stage is already within [`ALREADY_THERE`] of `to`.
/// The move keeps `base`'s plant, controller and gains, learns nothing across runs (no
/// ILC), and is scored over its whole length.
pub fn approach(
    base: &Scenario,
    from: [f64; 2],
    to: [f64; 2],
    limits: &SafetyLimits,
) -> Result<Option<Scenario>, ApproachError> {
    for (what, p) in [("stage", from), ("target", to)] {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(ApproachError::NotFinite {
                what,
                x: p[0],
                y: p[1],
            });
        }
        let inside = (0..2).all(|i| p[i] >= limits.soft_min[i] && p[i] <= limits.soft_max[i]);
        if !inside {
            return Err(ApproachError::OutsideSoftLimits {
                what,
                x_mm: p[0] * 1e3,
                y_mm: p[1] * 1e3,
                min_x_mm: limits.soft_min[0] * 1e3,
                max_x_mm: limits.soft_max[0] * 1e3,
                min_y_mm: limits.soft_min[1] * 1e3,
                max_y_mm: limits.soft_max[1] * 1e3,
            });
        }
    }
    if (to[0] - from[0]).hypot(to[1] - from[1]) < ALREADY_THERE {
        return Ok(None);
    }
    let feed = (SPEED_SHARE * limits.velocity_limit).min(MAX_SPEED);
    let mut s = base.clone();
    s.name = format!("move to ({:.3}, {:.3}) mm", to[0] * 1e3, to[1] * 1e3);
    s.contour = NurbsSpec {
        degree: 1,
        points: vec![from, to],
        weights: vec![1.0, 1.0],
        knots: vec![0.0, 0.0, 1.0, 1.0],
    };
    s.time_law = TimeLaw::Feedrate {
        feed,
        accel: ACCEL,
        jerk: JERK,
    };
    s.ilc = None;
    s.scoring = Default::default();
    // The plan's length, then the settling time, in whole periods.
    s.duration = 1.0;
    let plan = crate::control_loop::ControlLoop::new(&s)
        .map_err(|e| ApproachError::Plan(e.to_string()))?;
    let ts = s.control_period;
    s.duration = ((plan.plan().duration() + SETTLE) / ts).ceil() * ts;
    s.validate()
        .map_err(|e| ApproachError::Plan(e.to_string()))?;
    Ok(Some(s))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::presets;
    use crate::sim;

    fn limits(s: &Scenario) -> SafetyLimits {
        let lp = crate::control_loop::ControlLoop::new(s).unwrap();
        SafetyLimits::for_scenario(s, lp.plan())
    }

    #[test]
    fn a_move_ends_at_rest_on_its_target_within_the_limits() {
        let s = presets::reproduction();
        let l = limits(&s);
        let (from, to) = ([0.01, -0.012], [0.025, 0.0]);
        let m = approach(&s, from, to, &l).unwrap().expect("a move");
        let plan = crate::control_loop::ControlLoop::new(&m).unwrap();
        let p = plan.plan();
        assert_eq!(p.sample(0.0).pos, crate::Vec2::new(from[0], from[1]));
        let end = p.sample(p.duration());
        assert!((end.pos - crate::Vec2::new(to[0], to[1])).norm() < 1e-12);
        assert!(end.vel.norm() < 1e-9, "at rest at the end");
        let n = 1000;
        let peak = (0..=n)
            .map(|k| p.sample(p.duration() * k as f64 / n as f64).vel.norm())
            .fold(0.0, f64::max);
        assert!(peak <= SPEED_SHARE * l.velocity_limit + 1e-12, "{peak}");
        assert!(m.duration >= p.duration() + SETTLE - 1e-9);
        // The simulated move tracks it (the stage starts where the move does).
        let t = sim::run(&m).unwrap();
        let (ex, ey) = (t.ex.last().unwrap(), t.ey.last().unwrap());
        assert!(ex.hypot(*ey) < 5e-6, "{ex} {ey}");
    }

    #[test]
    fn no_move_when_there_and_refusals_name_the_problem() {
        let s = presets::reproduction();
        let l = limits(&s);
        assert_eq!(
            approach(&s, [0.025, 0.0], [0.025 + 1e-6, 0.0], &l),
            Ok(None)
        );
        let e = approach(&s, [0.05, 0.0], [0.025, 0.0], &l).unwrap_err();
        assert!(
            e.to_string()
                .contains("stage position (50.000, 0.000) mm is outside"),
            "{e}"
        );
        let e = approach(&s, [0.0, 0.0], [0.0, -0.5], &l).unwrap_err();
        assert!(matches!(
            e,
            ApproachError::OutsideSoftLimits { what: "target", .. }
        ));
        let e = approach(&s, [f64::NAN, 0.0], [0.0, 0.0], &l).unwrap_err();
        assert!(matches!(e, ApproachError::NotFinite { what: "stage", .. }));
    }
}
