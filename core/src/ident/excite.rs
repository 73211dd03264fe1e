//! The command source of an excitation run: a low-bandwidth PID position hold on both axes,
//! designed from the nominal model, plus the excitation signal on one axis. The supervised
//! loop ([`crate::supervised::SupervisedLoop::with_source`]) checks it like any controller.
//!
//! The hold point is the first fresh position the stage reports (the axis stays where it
//! was enabled). In the cycle record the excitation is the `equivalent` term (the trace's
//! `ux_eq` / `uy_eq`) and the hold, PID plus the nominal load's balancing current, the
//! `feedback` term (`ux_fb` / `uy_fb`); the reference is the hold point at rest.

use crate::control::ControlOutput;
use crate::control_loop::CycleRecord;
use crate::hw::{Command, Feedback, AXES};
use crate::ident::signal::SignalSpec;
use crate::plant::AxisParams;
use crate::scenario::Scenario;
use crate::sensor::VelocityTracker;
use crate::supervised::CommandSource;
use crate::timelaw::Reference;
use crate::Vec2;

/// Closed-loop bandwidth of the position hold, Hz.
pub const HOLD_BANDWIDTH: f64 = 3.0;

/// A PID hold of one axis: u = k_p·e + k_i·∫e − k_d·ẋ + F_L/K_t with e = x₀ − x. The
/// integral takes up what the nominal load balance misses, so the axis is not pushed to
/// one side (where it would move one way only, and the load could not be told from the
/// friction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldGains {
    /// Position gain, A/m.
    pub kp: f64,
    /// Integral gain, A/(m·s).
    pub ki: f64,
    /// Velocity gain, A·s/m.
    pub kd: f64,
    /// The nominal load's balancing current, A.
    pub bias: f64,
}

impl HoldGains {
    /// A triple pole at `bandwidth` Hz for the nominal axis `p` (ẍ = b·u).
    pub fn from_nominal(p: &AxisParams, bandwidth: f64) -> Self {
        let w = std::f64::consts::TAU * bandwidth;
        let b = p.gain();
        HoldGains {
            kp: 3.0 * w * w / b,
            ki: w * w * w / b,
            kd: 3.0 * w / b,
            bias: p.load / p.kt,
        }
    }
}

/// Hold on both axes plus an excitation on one.
#[derive(Debug, Clone)]
pub struct Excitation {
    axis: usize,
    signal: Vec<f64>,
    hold: [HoldGains; AXES],
    velocity: VelocityTracker,
    centre: Option<[f64; AXES]>,
    integral: [f64; AXES],
    frozen: bool,
    period: f64,
    cycle: u64,
}

impl Excitation {
    /// The excitation `spec` on axis `axis` (0 = X) of `scenario`, held by its nominal
    /// model at [`HOLD_BANDWIDTH`].
    pub fn new(scenario: &Scenario, axis: usize, spec: &SignalSpec) -> Self {
        let ts = scenario.control_period;
        let cutoff = scenario.sensing.velocity_cutoff;
        Excitation {
            axis: axis.min(AXES - 1),
            signal: spec.samples(ts),
            hold: [0, 1].map(|i| HoldGains::from_nominal(scenario.plant.axis(i), HOLD_BANDWIDTH)),
            velocity: VelocityTracker::new(cutoff, ts),
            centre: None,
            integral: [0.0; AXES],
            frozen: false,
            period: ts,
            cycle: 0,
        }
    }

    /// Cycles the excitation lasts.
    pub fn steps(&self) -> usize {
        self.signal.len()
    }

    /// The hold point, once the first fresh feedback has set it.
    pub fn centre(&self) -> Option<[f64; AXES]> {
        self.centre
    }
}

impl CommandSource for Excitation {
    fn compute(&mut self, feedback: Feedback) -> CycleRecord {
        let t = self.cycle as f64 * self.period;
        if self.centre.is_none() && feedback.fresh {
            self.centre = Some(feedback.pos);
        }
        let centre = self.centre.unwrap_or(feedback.pos);
        let velocity = self.velocity.update(&feedback);
        let mut output = [ControlOutput::default(); AXES];
        for i in 0..AXES {
            let h = self.hold[i];
            let e = centre[i] - feedback.pos[i];
            if !self.frozen {
                self.integral[i] += e * self.period;
            }
            let hold = h.kp * e + h.ki * self.integral[i] - h.kd * velocity[i] + h.bias;
            let excitation = if i == self.axis {
                self.signal.get(self.cycle as usize).copied().unwrap_or(0.0)
            } else {
                0.0
            };
            output[i] = ControlOutput {
                u: hold + excitation,
                equivalent: excitation,
                feedback: hold,
                ..ControlOutput::default()
            };
        }
        self.cycle += 1;
        CycleRecord {
            t,
            reference: Reference {
                pos: Vec2::new(centre[0], centre[1]),
                vel: Vec2::zeros(),
                acc: Vec2::zeros(),
            },
            param: 0.0,
            feedback,
            velocity,
            output,
            command: Command {
                current: [output[0].u, output[1].u],
                enable: true,
            },
        }
    }

    fn set_frozen(&mut self, frozen: bool) {
        self.frozen = frozen;
    }

    fn period(&self) -> f64 {
        self.period
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::ident::signal::SignalKind;
    use crate::safety::SafetyLimits;
    use crate::supervised::SupervisedLoop;

    #[test]
    fn the_supervisor_runs_the_excitation_and_the_other_axis_holds() {
        let s = crate::presets::reproduction();
        let spec = SignalSpec::new(SignalKind::Multisine, (5.0, 50.0), 0.02, 0.5, 1e-3, 3).unwrap();
        let source = Excitation::new(&s, 0, &spec);
        let n = source.steps();
        let plan = crate::control_loop::ControlLoop::new(&s).unwrap();
        let mut limits = SafetyLimits::for_scenario(&s, plan.plan());
        limits.following_error_min = 0.01;
        let mut lp = SupervisedLoop::with_source(source, limits).unwrap();
        let mut st = crate::sim::stage_at(&s, [0.0, 0.0]);
        lp.enable().unwrap();
        let signal = spec.samples(1e-3);
        for (k, want) in signal.iter().enumerate().take(n) {
            let out = lp.cycle(&mut st);
            assert_eq!(out.event, None, "cycle {k}");
            // The excitation is logged as its own term, the command is hold + excitation.
            assert_eq!(out.record.output[0].equivalent, *want);
            let o = out.record.output[0];
            assert_eq!(out.requested.current[0], o.feedback + o.equivalent);
            assert_eq!(out.record.output[1].equivalent, 0.0);
            assert!(out.record.feedback.pos[1].abs() < 1e-5);
        }
        assert_eq!(lp.control().centre(), Some([0.0, 0.0]));
    }
}
