//! The supervised control cycle for any [`Stage`]: feedback → controller → safety
//! supervisor → stage. The real-time driver, the lockstep tests and headless runs all call
//! this one loop; it knows nothing of clocks (the caller paces it).
//!
//! Stale feedback (a lost or late frame: `fresh == false`) is extrapolated from the last
//! fresh sample with its velocity estimate, so the controller and the encoder-jump check
//! see a smooth position; adaptation is frozen while feedback is stale, while the output is
//! saturated and while a stop is in progress. A stage error stops the stage (category 0).

use crate::control_loop::{ControlLoop, CycleRecord};
use crate::hw::{Command, ErrorKind, Feedback, Stage, StageError as _, StopCategory, AXES};
use crate::safety::{
    LimitsError, Refused, SafetyLimits, SafetyState, StopEvent, StopReason, Supervisor,
    SupervisorInput,
};
use crate::scenario::{Scenario, ScenarioError};

/// Why a supervised loop could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SetupError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The safety limits are invalid.
    #[error(transparent)]
    Limits(#[from] LimitsError),
}

/// What one supervised cycle did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleOutcome {
    /// The cycle's record; its `command` is what was written to the stage.
    pub record: CycleRecord,
    /// What the controller asked for (after any injected fault).
    pub requested: Command,
    /// Supervisor state after the cycle.
    pub state: SafetyState,
    /// A stop latched or escalated this cycle.
    pub event: Option<StopEvent>,
    /// A stage error met this cycle, if any.
    pub stage_error: Option<ErrorKind>,
    /// Whether the output was clamped.
    pub saturated: bool,
}

/// What the supervisor checks each cycle: a source of commands computed from feedback. The
/// contour [`ControlLoop`] is the usual one; [`crate::ident::excite::Excitation`] (a
/// position hold plus an identification signal) is the other. Whatever the source, the
/// same supervisor, stop handling and stage error handling apply.
pub trait CommandSource {
    /// This cycle's record from `feedback`: the reference the supervisor checks the
    /// following error against, the velocity estimate and the command it asks for.
    fn compute(&mut self, feedback: Feedback) -> CycleRecord;
    /// Freeze (or release) adaptation and integration.
    fn set_frozen(&mut self, frozen: bool);
    /// Control period, s.
    fn period(&self) -> f64;
}

impl CommandSource for ControlLoop {
    fn compute(&mut self, feedback: Feedback) -> CycleRecord {
        ControlLoop::compute(self, feedback)
    }
    fn set_frozen(&mut self, frozen: bool) {
        ControlLoop::set_frozen(self, frozen);
    }
    fn period(&self) -> f64 {
        ControlLoop::period(self)
    }
}

/// Command source + supervisor, cycled on a stage (the contour controller by default).
#[derive(Debug, Clone)]
pub struct SupervisedLoop<C = ControlLoop> {
    control: C,
    supervisor: Supervisor,
    last_fresh: Option<Feedback>,
    /// What the stage's last error said (its `Display`), for logs and stop messages.
    last_error: Option<String>,
    last_velocity: [f64; AXES],
    stale: u32,
    freeze: bool,
}

impl SupervisedLoop {
    /// A loop for `scenario` with `limits`; the supervisor starts disabled.
    pub fn new(scenario: &Scenario, limits: SafetyLimits) -> Result<Self, SetupError> {
        SupervisedLoop::with_source(ControlLoop::new(scenario)?, limits)
    }

    /// A loop with limits derived from the scenario ([`SafetyLimits::for_scenario`]).
    pub fn with_default_limits(scenario: &Scenario) -> Result<Self, SetupError> {
        let control = ControlLoop::new(scenario)?;
        let limits = SafetyLimits::for_scenario(scenario, control.plan());
        Self::new(scenario, limits)
    }

    /// Add the learned feed-forward `ff` to the controller's command from the next cycle on
    /// ([`crate::ilc`]); the supervisor checks the sum like any command.
    pub fn set_feedforward(&mut self, ff: crate::feedforward::FeedForward) {
        self.control.set_feedforward(ff);
    }
}

impl<C: CommandSource> SupervisedLoop<C> {
    /// A loop checking the commands of `control` against `limits`, at its period; the
    /// supervisor starts disabled.
    pub fn with_source(control: C, limits: SafetyLimits) -> Result<Self, SetupError> {
        let supervisor = Supervisor::new(limits, control.period())?;
        Ok(SupervisedLoop {
            control,
            supervisor,
            last_fresh: None,
            last_error: None,
            last_velocity: [0.0; AXES],
            stale: 0,
            freeze: false,
        })
    }

    /// The command source (the control loop).
    pub fn control(&self) -> &C {
        &self.control
    }

    /// The supervisor.
    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
    }

    /// The supervisor's state.
    pub fn state(&self) -> SafetyState {
        self.supervisor.state()
    }

    /// Enable motion (from the disabled state).
    pub fn enable(&mut self) -> Result<(), Refused> {
        self.supervisor.enable()
    }

    /// Clear a latched stop (refused while force is applied or the e-stop is pressed).
    pub fn reset(&mut self) -> Result<(), Refused> {
        self.supervisor.reset()
    }

    /// End a normal run: the next cycles write zero force, disabled.
    pub fn disable(&mut self) {
        self.supervisor.disable();
    }

    /// Ask for a stop at the next cycle.
    pub fn request_stop(&mut self, category: StopCategory, reason: StopReason) {
        self.supervisor.request_stop(category, reason);
    }

    /// What the stage's last error said, with its detail (the link's message, the drive's
    /// status), when there has been one.
    pub fn last_stage_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// The e-stop input level.
    pub fn set_estop(&mut self, pressed: bool) {
        self.supervisor.set_estop(pressed);
    }

    /// One cycle on `stage`.
    pub fn cycle<S: Stage>(&mut self, stage: &mut S) -> CycleOutcome {
        self.cycle_with(stage, |_| {})
    }

    /// One cycle on `stage`, letting `tamper` change the controller's command before the
    /// supervisor sees it (fault injection for tests).
    pub fn cycle_with<S: Stage>(
        &mut self,
        stage: &mut S,
        tamper: impl FnOnce(&mut Command),
    ) -> CycleOutcome {
        let mut stage_error = None;
        let fb = match stage.read_feedback() {
            Ok(fb) => fb,
            Err(e) => {
                stage_error = Some(e.kind());
                self.last_error = Some(e.to_string());
                self.supervisor
                    .request_stop(StopCategory::Cat0, StopReason::Stage { kind: e.kind() });
                Feedback {
                    fresh: false,
                    ..self.last_fresh.unwrap_or_default()
                }
            }
        };
        let fb = self.extrapolate(fb);
        self.control.set_frozen(self.freeze || !fb.fresh);
        let mut record = self.control.compute(fb);
        let mut requested = record.command;
        tamper(&mut requested);
        let v = record.reference.vel;
        let out = self.supervisor.supervise(&SupervisorInput {
            feedback: fb,
            velocity: record.velocity,
            reference: [record.reference.pos[0], record.reference.pos[1]],
            reference_speed: libm::hypot(v[0], v[1]),
            requested,
        });
        if fb.fresh {
            self.last_velocity = record.velocity;
        }
        if let Some(cat) = out.remove_force {
            if let Err(e) = stage.stop(cat) {
                stage_error.get_or_insert(e.kind());
                self.last_error = Some(e.to_string());
            }
        }
        let mut event = out.event;
        if let Err(e) = stage.write_command(&out.command) {
            stage_error.get_or_insert(e.kind());
            self.last_error = Some(e.to_string());
            if out.state.applies_force() {
                self.supervisor
                    .request_stop(StopCategory::Cat0, StopReason::Stage { kind: e.kind() });
                // Take force off now, best effort; the supervisor latches next cycle.
                let _ = stage.stop(StopCategory::Cat0);
                let _ = stage.write_command(&Command::default());
                event = event.or(Some(StopEvent {
                    category: StopCategory::Cat0,
                    reason: StopReason::Stage { kind: e.kind() },
                    cycle: self.supervisor.cycles().saturating_sub(1),
                }));
            }
        }
        self.freeze = out.freeze;
        record.command = out.command;
        CycleOutcome {
            record,
            requested,
            state: self.supervisor.state(),
            event,
            stage_error,
            saturated: out.saturated,
        }
    }

    fn extrapolate(&mut self, fb: Feedback) -> Feedback {
        if fb.fresh {
            self.last_fresh = Some(fb);
            self.stale = 0;
            return fb;
        }
        self.stale = self.stale.saturating_add(1);
        let Some(last) = self.last_fresh else {
            return fb;
        };
        let dt = self.control.period() * f64::from(self.stale);
        let mut pos = last.pos;
        for (p, v) in pos.iter_mut().zip(self.last_velocity) {
            *p += v * dt;
        }
        Feedback {
            pos,
            fresh: false,
            ..fb
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::presets;
    use crate::scenario::ControllerKind;
    use crate::sim_stage::SimStage;

    fn scenario() -> Scenario {
        let mut s = presets::reproduction().with_controller(ControllerKind::PidFf);
        s.duration = 1.0;
        s
    }

    fn stage(s: &Scenario, lp: &SupervisedLoop) -> SimStage {
        crate::sim::stage_at_start(s, lp.control().plan())
    }

    #[test]
    fn supervised_run_matches_the_plain_simulation_when_nothing_trips() {
        let s = scenario();
        let plain = crate::sim::run(&s).unwrap();
        let mut lp = SupervisedLoop::with_default_limits(&s).unwrap();
        let mut st = stage(&s, &lp);
        lp.enable().unwrap();
        for k in 0..s.steps() {
            let out = lp.cycle(&mut st);
            assert_eq!(out.event, None, "cycle {k}");
            assert!((out.record.feedback.pos[0] - plain.x[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn nan_command_stops_category_0_and_the_stage_gets_zero() {
        let s = scenario();
        let mut lp = SupervisedLoop::with_default_limits(&s).unwrap();
        let mut st = stage(&s, &lp);
        lp.enable().unwrap();
        for _ in 0..100 {
            lp.cycle(&mut st);
        }
        let out = lp.cycle_with(&mut st, |c| c.current[1] = f64::NAN);
        let ev = out.event.unwrap();
        assert_eq!(ev.category, StopCategory::Cat0);
        assert_eq!(ev.cycle, 100);
        assert_eq!(out.record.command, Command::default());
        assert!(st.latched());
    }
}
