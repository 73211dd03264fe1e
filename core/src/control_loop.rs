//! The one generic control loop: reference → feedback → controller → command, for any
//! [`Stage`]. The simulator, the stage driver and the tests all run this code.

use std::sync::Arc;

use crate::cmac::Basis;
use crate::control::{
    AxisMeasurement, AxisReference, CmacSmc, ControlOutput, Controller, PidFf, Smc,
};
use crate::cross_coupling::{ContourState, CrossCoupling};
use crate::feedforward::FeedForward;
use crate::hw::{Command, Feedback, Stage, AXES};
use crate::scenario::{ControllerKind, Scenario, ScenarioError};
use crate::sensor::VelocityTracker;
use crate::timelaw::{Reference, ReferencePlan};

/// Any of the per-axis controllers (an enum rather than a trait object keeps the loop
/// allocation-free and `Clone`). A run holds one per axis and never moves them in its
/// loop, so the CMAC variant's size (its membership scratch inline, which is measurably
/// faster in wasm than behind a `Box`) costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AxisController {
    /// DFCMACSMC or conventional CMAC SMC.
    Cmac(CmacSmc),
    /// PID + feed-forward.
    Pid(PidFf),
    /// Classic SMC.
    Smc(Smc),
}

impl Controller for AxisController {
    fn update(&mut self, r: &AxisReference, m: &AxisMeasurement, dt: f64) -> ControlOutput {
        match self {
            AxisController::Cmac(c) => c.update(r, m, dt),
            AxisController::Pid(c) => c.update(r, m, dt),
            AxisController::Smc(c) => c.update(r, m, dt),
        }
    }
    fn reset(&mut self) {
        match self {
            AxisController::Cmac(c) => c.reset(),
            AxisController::Pid(c) => c.reset(),
            AxisController::Smc(c) => c.reset(),
        }
    }
    fn set_frozen(&mut self, frozen: bool) {
        match self {
            AxisController::Cmac(c) => c.set_frozen(frozen),
            AxisController::Pid(c) => c.set_frozen(frozen),
            AxisController::Smc(c) => c.set_frozen(frozen),
        }
    }
}

impl AxisController {
    /// The controller of axis `axis` (0 = X) that `scenario` asks for.
    pub fn for_axis(scenario: &Scenario, axis: usize) -> Self {
        let nominal = scenario.plant.axis(axis);
        let g = &scenario.gains;
        match scenario.controller {
            ControllerKind::Dfcmacsmc => {
                AxisController::Cmac(CmacSmc::new(g.cmac, Basis::Gaussian, nominal))
            }
            ControllerKind::CmacSmc => {
                AxisController::Cmac(CmacSmc::new(g.cmac, Basis::Binary, nominal))
            }
            ControllerKind::PidFf => {
                AxisController::Pid(PidFf::new(if axis == 0 { g.pid_x } else { g.pid_y }))
            }
            ControllerKind::Smc => AxisController::Smc(Smc::new(g.smc, nominal)),
        }
    }
}

/// What one cycle did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleRecord {
    /// Cycle time, s.
    pub t: f64,
    /// The reference at this time.
    pub reference: Reference,
    /// Curve parameter of the reference (a hint for the contour error).
    pub param: f64,
    /// What the stage reported.
    pub feedback: Feedback,
    /// Estimated velocities, m/s.
    pub velocity: [f64; AXES],
    /// The controller's outputs, term by term.
    pub output: [ControlOutput; AXES],
    /// The command written to the stage.
    pub command: Command,
}

/// The loop's state: reference plan, controllers and velocity estimators.
#[derive(Debug, Clone)]
pub struct ControlLoop {
    plan: ReferencePlan,
    controllers: [AxisController; AXES],
    velocity: VelocityTracker,
    period: f64,
    cycle: u64,
    /// Cross-coupled contour control and each axis' nominal b = K_t/M, when it is on.
    coupling: Option<(CrossCoupling, [f64; AXES])>,
    /// A learned feed-forward ([`crate::ilc`]), added to the command period by period.
    feedforward: Option<Arc<FeedForward>>,
}

impl ControlLoop {
    /// The axes' controllers, X first (their state after the cycles computed so far).
    pub fn controllers(&self) -> &[AxisController; AXES] {
        &self.controllers
    }

    /// A loop for `scenario` (validated here).
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        let curve = scenario.curve()?;
        let plan = ReferencePlan::new(curve, &scenario.time_law).map_err(|e| ScenarioError {
            field: "time_law".into(),
            message: e.to_string(),
        })?;
        let ts = scenario.control_period;
        let cutoff = scenario.sensing.velocity_cutoff;
        Ok(ControlLoop {
            plan,
            controllers: [
                AxisController::for_axis(scenario, 0),
                AxisController::for_axis(scenario, 1),
            ],
            velocity: VelocityTracker::new(cutoff, ts),
            period: ts,
            cycle: 0,
            coupling: (!scenario.gains.ccc.is_off()).then(|| {
                let b = |i: usize| scenario.plant.axis(i).gain();
                (scenario.gains.ccc, [b(0), b(1)])
            }),
            feedforward: None,
        })
    }

    /// Add `ff` to the command from the next cycle on, indexed by cycle number (the loop's
    /// equivalent / feed-forward term carries it).
    pub fn set_feedforward(&mut self, ff: FeedForward) {
        self.feedforward = Some(Arc::new(ff));
    }

    /// The reference plan.
    pub fn plan(&self) -> &ReferencePlan {
        &self.plan
    }

    /// Replace the reference plan, keeping the controllers' and estimators' state.
    pub(crate) fn set_plan(&mut self, plan: ReferencePlan) {
        self.plan = plan;
    }

    /// The reference plan, taken out of the loop.
    pub(crate) fn into_plan(self) -> ReferencePlan {
        self.plan
    }

    /// Control period, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Cycles run so far.
    pub fn cycles(&self) -> u64 {
        self.cycle
    }

    /// Freeze or release adaptation in both axes.
    pub fn set_frozen(&mut self, frozen: bool) {
        self.controllers
            .iter_mut()
            .for_each(|c| c.set_frozen(frozen));
    }

    /// Read feedback and compute this cycle's command, without writing it (the caller,
    /// or [`ControlLoop::cycle`], passes it through the supervisor and to the stage).
    pub fn compute(&mut self, feedback: Feedback) -> CycleRecord {
        let t = self.cycle as f64 * self.period;
        let reference = self.plan.sample(t);
        let mut output = [ControlOutput::default(); AXES];
        // A stale sample (lost frame) holds the estimate; see [`VelocityTracker`].
        let velocity = self.velocity.update(&feedback);
        for i in 0..AXES {
            let r = AxisReference {
                pos: reference.pos[i],
                vel: reference.vel[i],
                acc: reference.acc[i],
            };
            let m = AxisMeasurement {
                pos: feedback.pos[i],
                vel: velocity[i],
            };
            output[i] = self.controllers[i].update(&r, &m, self.period);
        }
        // Off, the commands are left exactly as the per-axis controllers made them.
        if let Some((ccc, b)) = &self.coupling {
            let du = ccc.correction(
                &ContourState {
                    pos_ref: [reference.pos[0], reference.pos[1]],
                    vel_ref: [reference.vel[0], reference.vel[1]],
                    pos: feedback.pos,
                    vel: velocity,
                },
                *b,
            );
            for (o, d) in output.iter_mut().zip(du) {
                o.feedback += d;
                o.u += d;
            }
        }
        // Off, nothing is added (not even a zero, which would turn a −0 into a +0).
        if let Some(ff) = &self.feedforward {
            let k = self.cycle as usize;
            for (axis, o) in output.iter_mut().enumerate() {
                let v = ff.at(axis, k);
                o.equivalent += v;
                o.u += v;
            }
        }
        self.cycle += 1;
        CycleRecord {
            t,
            reference,
            param: self.plan.param_at(t),
            feedback,
            velocity,
            output,
            command: Command {
                current: [output[0].u, output[1].u],
                enable: true,
            },
        }
    }

    /// One full cycle on `stage` with no supervisor.
    pub fn cycle<S: Stage>(&mut self, stage: &mut S) -> Result<CycleRecord, S::Error> {
        let fb = stage.read_feedback()?;
        let rec = self.compute(fb);
        stage.write_command(&rec.command)?;
        Ok(rec)
    }
}
