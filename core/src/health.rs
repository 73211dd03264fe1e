//! Whether a run's controller held together: a run's health, replayed from its trace.
//!
//! A tracking error of a few µm and one of 40 mm are both "a number" in the metrics; this
//! module names what went wrong. [`Health::of`] replays the scenario's control loop on the
//! trace's own measured positions (the controllers are deterministic, so the replay's
//! internal state is the run's, bit for bit) and reads, period by period:
//!
//! - **diverged**: the tracking error went over [`DIVERGED_ERROR`] (1 mm, the tuner's
//!   early-stop bound), or it is still growing at the end: the RMS error over the last tenth
//!   of the run over [`GROWTH`] times the RMS over the rest after the first tenth, and over
//!   [`GROWTH_FLOOR`];
//! - **saturating**: a command at the drive's current limit (so the stage got less than
//!   asked) in at least [`FLAG_FRACTION`] of the periods, on either axis;
//! - **weights at bound**: a CMAC network weight reached ±`weight_bound` (the learned term is
//!   clipped, not learned);
//! - **integrator at clamp**: the PID integrator at ±`i_limit` in at least [`FLAG_FRACTION`]
//!   of the periods.
//!
//! The run's [`HealthState`] is the first of these that holds, in that order, or `ok`.

use serde::{Deserialize, Serialize};

use crate::control_loop::AxisController;
use crate::hw::AXES;
use crate::replay::replay;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::Trace;

/// Tracking error over which a run has diverged, m.
pub const DIVERGED_ERROR: f64 = 1e-3;
/// Ratio of the last tenth's RMS error to the rest's over which the error is growing. A
/// contour's own geometry can double the error near its end (the heart's last approach to
/// its cusp, under a period of loop delay: 2.0); an instability grows faster than that.
pub const GROWTH: f64 = 4.0;
/// RMS error of the last tenth below which it is not called growing, m.
pub const GROWTH_FLOOR: f64 = 10e-6;
/// Fraction of the periods at a limit that raises a flag.
pub const FLAG_FRACTION: f64 = 0.01;

/// How a run went, worst first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HealthState {
    /// The error went over 1 mm or is still growing.
    Diverged,
    /// The command sat at the current limit.
    Saturating,
    /// A network weight reached its bound.
    WeightsAtBound,
    /// The PID integrator sat at its clamp.
    IntegratorAtClamp,
    /// None of the above.
    Ok,
}

impl HealthState {
    /// Identifier in JSON and the dashboard.
    pub fn id(self) -> &'static str {
        match self {
            HealthState::Diverged => "diverged",
            HealthState::Saturating => "saturating",
            HealthState::WeightsAtBound => "weights_at_bound",
            HealthState::IntegratorAtClamp => "integrator_at_clamp",
            HealthState::Ok => "ok",
        }
    }

    /// Words for a person.
    pub fn label(self) -> &'static str {
        match self {
            HealthState::Diverged => "diverged",
            HealthState::Saturating => "saturating",
            HealthState::WeightsAtBound => "weights at bound",
            HealthState::IntegratorAtClamp => "integrator at clamp",
            HealthState::Ok => "ok",
        }
    }
}

/// A run's health (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Health {
    /// The worst condition found.
    pub state: HealthState,
    /// Every condition found, worst first (empty: ok).
    pub flags: Vec<HealthState>,
    /// Largest tracking error √(e_x² + e_y²), m.
    pub max_error: f64,
    /// RMS tracking error over the last tenth of the run ÷ over the rest after the first
    /// tenth (NaN for runs under 20 periods).
    pub growth: f64,
    /// Time with a command at the current limit on either axis, s.
    pub saturated_time: f64,
    /// The same as a fraction of the periods.
    pub saturated_fraction: f64,
    /// Largest |network weight| ÷ `weight_bound`, per axis (CMAC controllers only).
    pub weight_use: Option<[f64; AXES]>,
    /// Fraction of the periods with the PID integrator at ±`i_limit`, per axis (PID only).
    pub integrator_clamped: Option<[f64; AXES]>,
}

impl Health {
    /// Whether nothing is flagged.
    pub fn is_ok(&self) -> bool {
        self.state == HealthState::Ok
    }

    /// The health of `trace`, a plain simulation of `scenario`.
    pub fn of(scenario: &Scenario, trace: &Trace) -> Result<Health, ScenarioError> {
        let n = trace.len();
        let limit = scenario.plant.current_limit;
        let mut saturated = 0usize;
        let mut weight_max = [0.0f64; AXES];
        let mut clamped = [0usize; AXES];
        let mut max_error = 0.0f64;
        let lp = replay(scenario, trace, |k, lp| {
            max_error = max_error.max(libm::hypot(trace.ex[k], trace.ey[k]));
            if trace.ux[k].abs() >= limit || trace.uy[k].abs() >= limit {
                saturated += 1;
            }
            for (i, c) in lp.controllers().iter().enumerate() {
                match c {
                    AxisController::Cmac(c) => {
                        let w = c
                            .network()
                            .weights()
                            .iter()
                            .fold(0.0f64, |m, w| m.max(w.abs()));
                        weight_max[i] = weight_max[i].max(w);
                    }
                    AxisController::Pid(p) => {
                        if p.integral().abs() >= p.gains().i_limit {
                            clamped[i] += 1;
                        }
                    }
                    AxisController::Smc(_) => {}
                }
            }
        })?;
        let fraction = |count: usize| count as f64 / n.max(1) as f64;
        let [first, second] = lp.controllers();
        let weight_use = match (first, second) {
            (AxisController::Cmac(a), AxisController::Cmac(_)) => {
                let bound = a.gains().weight_bound;
                Some(weight_max.map(|w| w / bound))
            }
            _ => None,
        };
        let integrator_clamped = match first {
            AxisController::Pid(_) => Some(clamped.map(fraction)),
            _ => None,
        };
        let growth = growth(trace);
        let saturated_fraction = fraction(saturated);
        let mut flags = Vec::new();
        if max_error > DIVERGED_ERROR
            || !max_error.is_finite()
            || (growth > GROWTH && last_tenth_rms(trace) > GROWTH_FLOOR)
        {
            flags.push(HealthState::Diverged);
        }
        if saturated_fraction >= FLAG_FRACTION {
            flags.push(HealthState::Saturating);
        }
        if weight_use.is_some_and(|u| u.iter().any(|&u| u >= 1.0 - 1e-12)) {
            flags.push(HealthState::WeightsAtBound);
        }
        if integrator_clamped.is_some_and(|c| c.iter().any(|&c| c >= FLAG_FRACTION)) {
            flags.push(HealthState::IntegratorAtClamp);
        }
        Ok(Health {
            state: flags.first().copied().unwrap_or(HealthState::Ok),
            flags,
            max_error,
            growth,
            saturated_time: saturated as f64 * scenario.control_period,
            saturated_fraction,
            weight_use,
            integrator_clamped,
        })
    }
}

fn rms(trace: &Trace, range: std::ops::Range<usize>) -> f64 {
    let n = range.len();
    let sum: f64 = range
        .map(|k| trace.ex[k] * trace.ex[k] + trace.ey[k] * trace.ey[k])
        .sum();
    (sum / n.max(1) as f64).sqrt()
}

fn last_tenth_rms(trace: &Trace) -> f64 {
    let n = trace.len();
    rms(trace, n - n / 10..n)
}

/// RMS error over the last tenth ÷ over the second to the ninth tenths.
fn growth(trace: &Trace) -> f64 {
    let n = trace.len();
    if n < 20 {
        return f64::NAN;
    }
    let tenth = n / 10;
    rms(trace, n - tenth..n) / rms(trace, tenth..n - tenth)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use crate::health::*;
    use crate::presets;
    use crate::scenario::ControllerKind;
    use crate::sim;

    fn health(s: &Scenario) -> Health {
        Health::of(s, &sim::run(s).unwrap()).unwrap()
    }

    fn short(kind: ControllerKind) -> Scenario {
        let mut s = presets::reproduction().with_controller(kind);
        s.duration = 2.0;
        s
    }

    #[test]
    fn the_presets_run_ok() {
        for kind in ControllerKind::ALL {
            let h = health(&short(kind));
            assert_eq!(h.state, HealthState::Ok, "{kind:?}: {h:?}");
            // The start-from-rest spike is the largest error (about 0.1 mm).
            assert!(h.max_error < 0.2e-3, "{kind:?}: {}", h.max_error);
            assert_eq!(
                h.weight_use.is_some(),
                matches!(kind, ControllerKind::CmacSmc | ControllerKind::Dfcmacsmc)
            );
            assert_eq!(
                h.integrator_clamped.is_some(),
                kind == ControllerKind::PidFf
            );
        }
    }

    #[test]
    fn one_period_of_delay_diverges_the_shipped_cmac_gains_and_saturates() {
        let mut s = short(ControllerKind::Dfcmacsmc);
        s.loop_delay = 1;
        let h = health(&s);
        assert_eq!(h.state, HealthState::Diverged, "{h:?}");
        assert!(h.max_error > DIVERGED_ERROR);
        assert!(h.flags.contains(&HealthState::Saturating), "{h:?}");
        assert!(h.saturated_time > 0.0);
    }

    #[test]
    fn a_tight_weight_bound_is_flagged() {
        let mut s = short(ControllerKind::CmacSmc);
        s.gains.cmac.weight_bound = 1e-3;
        let h = health(&s);
        assert!(h.flags.contains(&HealthState::WeightsAtBound), "{h:?}");
        assert!(h.weight_use.unwrap().iter().any(|&u| u >= 1.0 - 1e-12));
        // With room to spare it is not.
        let ok = health(&short(ControllerKind::CmacSmc));
        assert!(ok.weight_use.unwrap().iter().all(|&u| u < 1.0), "{ok:?}");
    }

    #[test]
    fn a_tight_integrator_clamp_is_flagged() {
        let mut s = short(ControllerKind::PidFf);
        s.gains.pid_x.i_limit = 1e-4;
        let h = health(&s);
        assert_eq!(h.state, HealthState::IntegratorAtClamp, "{h:?}");
        assert!(h.integrator_clamped.unwrap()[0] > 0.5);
        assert!(h.integrator_clamped.unwrap()[1] < FLAG_FRACTION);
    }

    #[test]
    fn a_current_limit_below_what_the_contour_needs_saturates() {
        let mut s = short(ControllerKind::PidFf);
        s.plant.current_limit = 0.12; // the load alone needs 0.104 A
        let h = health(&s);
        assert!(h.flags.contains(&HealthState::Saturating), "{h:?}");
        assert!(h.saturated_fraction >= FLAG_FRACTION);
    }

    #[test]
    fn growth_compares_the_end_with_the_middle() {
        let mut t = Trace::default();
        for k in 0..100 {
            let e = if k >= 90 { 1e-4 } else { 1e-6 };
            t.t.push(k as f64);
            t.ex.push(e);
            t.ey.push(0.0);
        }
        assert!((growth(&t) - 100.0).abs() < 1e-9, "{}", growth(&t));
        t.truncate(10);
        assert!(growth(&t).is_nan());
    }
}
