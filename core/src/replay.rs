//! A run's control loop, run again on the trace's own measured positions. The controllers
//! are deterministic, so after each period their state is the run's, bit for bit: what the
//! trace does not hold (a network's weights, an integrator, PID's separate terms) can be
//! read off them ([`crate::health`], [`crate::pid_terms`]).

use crate::control_loop::ControlLoop;
use crate::hw::Feedback;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::Trace;

/// Replay `trace`, a plain simulation of `scenario`: `period(k, loop)` after period k's
/// update; the loop as the last period left it.
pub fn replay(
    scenario: &Scenario,
    trace: &Trace,
    mut period: impl FnMut(usize, &ControlLoop),
) -> Result<ControlLoop, ScenarioError> {
    let mut lp = ControlLoop::new(scenario)?;
    for k in 0..trace.len() {
        lp.compute(Feedback {
            pos: [trace.x[k], trace.y[k]],
            enabled: true,
            faulted: false,
            fresh: true,
            tick: None,
        });
        period(k, &lp);
    }
    Ok(lp)
}
