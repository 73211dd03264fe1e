//! The PID+FF controller's proportional, integral and derivative terms over a run, per axis:
//! the trace holds only their sum (`u_fb`), so they are [replayed](crate::replay) from it:
//! each period's terms are the run's, and P + I + D is the trace's feedback term bit for bit
//! (with cross-coupled contour control off; on, the feedback also holds its correction).

use crate::control_loop::AxisController;
use crate::hw::AXES;
use crate::replay::replay;
use crate::scenario::{ControllerKind, Scenario, ScenarioError};
use crate::sim::Trace;

/// The P, I and D terms of every period, per axis, A.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PidTerms {
    /// Proportional term K_p·e.
    pub p: [Vec<f64>; AXES],
    /// Integral term (the integrator's state after the period's update).
    pub i: [Vec<f64>; AXES],
    /// Derivative term K_d·ė.
    pub d: [Vec<f64>; AXES],
}

impl PidTerms {
    /// The terms of `trace`, a run of `scenario`; `None` unless its controller is PID+FF.
    pub fn of(scenario: &Scenario, trace: &Trace) -> Result<Option<PidTerms>, ScenarioError> {
        if scenario.controller != ControllerKind::PidFf {
            return Ok(None);
        }
        let n = trace.len();
        let mut out = PidTerms::default();
        for v in out.p.iter_mut().chain(&mut out.i).chain(&mut out.d) {
            v.reserve_exact(n);
        }
        replay(scenario, trace, |_, lp| {
            for (a, c) in lp.controllers().iter().enumerate() {
                let [p, i, d] = match c {
                    AxisController::Pid(c) => c.terms(),
                    _ => [0.0; 3],
                };
                out.p[a].push(p);
                out.i[a].push(i);
                out.d[a].push(d);
            }
        })?;
        Ok(Some(out))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use crate::nurbs::ContourPreset;
    use crate::pid_terms::PidTerms;
    use crate::presets;
    use crate::scenario::ControllerKind;
    use crate::sim;

    #[test]
    fn p_plus_i_plus_d_is_the_runs_feedback_bit_for_bit() {
        for contour in [ContourPreset::Circle, ContourPreset::Heart] {
            let mut s = presets::reproduction()
                .with_contour(contour)
                .with_controller(ControllerKind::PidFf);
            s.duration = 2.0;
            s.loop_delay = 1;
            let trace = sim::run(&s).unwrap();
            let t = PidTerms::of(&s, &trace).unwrap().expect("a PID run");
            for (a, fb) in [&trace.ux_fb, &trace.uy_fb].into_iter().enumerate() {
                assert_eq!(t.p[a].len(), trace.len());
                for (k, f) in fb.iter().enumerate() {
                    let sum = t.p[a][k] + t.i[a][k] + t.d[a][k];
                    assert_eq!(
                        sum.to_bits(),
                        f.to_bits(),
                        "{contour:?} axis {a} period {k}"
                    );
                }
                // Each term does something: not one of them carries the whole sum.
                for (name, v) in [("P", &t.p[a]), ("I", &t.i[a]), ("D", &t.d[a])] {
                    assert!(
                        v.iter().any(|x| x.abs() > 1e-6),
                        "{contour:?} {name} is flat"
                    );
                }
            }
        }
    }

    #[test]
    fn other_controllers_have_no_pid_terms() {
        let s = presets::reproduction();
        let mut short = s.clone();
        short.duration = 0.05;
        let trace = sim::run(&short).unwrap();
        assert_eq!(PidTerms::of(&short, &trace).unwrap(), None);
    }
}
