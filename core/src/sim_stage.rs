//! The simulated two-axis stage behind the [`Stage`] trait: the plant of [`crate::plant`]
//! with drive current saturation, zero-order hold over the control period, a fixed
//! integration sub-step of the chosen [`Integrator`], cross-axis coupling, disturbances and the encoder.

use core::fmt;
use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::disturbance::{Disturbance, DisturbanceSpec};
use crate::hw::{
    Capabilities, Command, ErrorKind, Feedback, Stage, StageError, StageStats, StopCategory, AXES,
};
use crate::integrator::{ExactStep, Integrator};
use crate::plant::{backlash, step_axis, AxisParams, AxisState, Mismatch};
use crate::sensor::{Encoder, SensingSpec};

/// Everything physical about the stage: the nominal parameters the controller is designed
/// with, and how the simulated plant departs from them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Nominal X axis.
    pub x: AxisParams,
    /// Nominal Y axis.
    pub y: AxisParams,
    /// Simulated plant ÷ nominal model.
    pub mismatch: Mismatch,
    /// Cross-axis coupling: the fraction of each motor's force that also acts on the other
    /// axis (0 = none).
    pub coupling: f64,
    /// Drive current limit (saturation), A.
    pub current_limit: f64,
}

impl PlantSpec {
    /// The paper's stage (section 3.2) with a 3 A drive limit and no mismatch or coupling.
    pub fn paper() -> Self {
        PlantSpec {
            x: AxisParams::PAPER_X,
            y: AxisParams::PAPER_Y,
            mismatch: Mismatch::default(),
            coupling: 0.0,
            current_limit: 3.0,
        }
    }

    /// Nominal parameters of axis `i`.
    pub fn axis(&self, i: usize) -> &AxisParams {
        if i == 0 {
            &self.x
        } else {
            &self.y
        }
    }
}

/// The simulated stage never fails on its own; this error exists for the trait.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SimStageError(pub ErrorKind);

impl fmt::Display for SimStageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "simulated stage error: {:?}", self.0)
    }
}

impl StageError for SimStageError {
    fn kind(&self) -> ErrorKind {
        self.0
    }
}

/// A simulated XY stage.
#[derive(Debug, Clone)]
pub struct SimStage {
    axes: [AxisParams; AXES],
    state: [AxisState; AXES],
    coupling: f64,
    current_limit: f64,
    period: f64,
    substep: f64,
    substeps: usize,
    integrator: Integrator,
    /// The exact integrator's per-axis step (unused under Euler).
    exact: [ExactStep; AXES],
    time: f64,
    disturbance: Disturbance,
    encoder: Encoder,
    resolution: f64,
    enabled: bool,
    stopped: bool,
    faulted: bool,
    stats: StageStats,
    last_force: [f64; AXES],
    /// Commands written and not yet acting, oldest first ([`SimStage::with_loop_delay`]).
    pending: VecDeque<[f64; AXES]>,
    loop_delay: usize,
}

impl SimStage {
    /// A stage at rest at `start` (m), integrated with sub-step ≤ `substep` inside each
    /// control `period`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        plant: &PlantSpec,
        disturbance: DisturbanceSpec,
        sensing: SensingSpec,
        period: f64,
        substep: f64,
        seed: u64,
        start: [f64; AXES],
    ) -> Self {
        let integrator = Integrator::Euler;
        let substeps = integrator.substeps(period, substep);
        let axes = [
            plant.x.scaled(&plant.mismatch),
            plant.y.scaled(&plant.mismatch),
        ];
        let h = period / substeps as f64;
        let mut state = [AxisState::default(); AXES];
        for (s, p) in state.iter_mut().zip(start) {
            s.pos = p;
            s.stuck = true;
        }
        SimStage {
            axes,
            exact: axes.map(|a| ExactStep::new(&a, h)),
            state,
            coupling: plant.coupling,
            current_limit: plant.current_limit,
            period,
            substep,
            substeps,
            integrator,
            time: 0.0,
            disturbance: Disturbance::new(disturbance, seed, period),
            encoder: Encoder::new(sensing, seed),
            resolution: sensing.resolution,
            enabled: true,
            stopped: false,
            faulted: false,
            stats: StageStats::default(),
            last_force: [0.0; AXES],
            pending: VecDeque::new(),
            loop_delay: 0,
        }
    }

    /// The same stage with a loop delay of `periods` control periods: a command written
    /// acts from the `periods`-th period after it (0, the default: at once). Until then the
    /// drive applies the commands written before it, and zero current before the first.
    pub fn with_loop_delay(mut self, periods: u32) -> Self {
        self.loop_delay = periods as usize;
        self.pending = std::iter::repeat_n([0.0; AXES], self.loop_delay).collect();
        self
    }

    /// The loop delay, control periods.
    pub fn loop_delay(&self) -> u32 {
        self.loop_delay as u32
    }

    /// The same stage integrated by `integrator` (a new stage uses [`Integrator::Euler`]).
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self.substeps = integrator.substeps(self.period, self.substep);
        let h = self.period / self.substeps as f64;
        self.exact = self.axes.map(|a| ExactStep::new(&a, h));
        self
    }

    /// The plant integrator.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Sub-steps per control period.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// True mechanical state (not visible to controllers).
    pub fn true_state(&self) -> &[AxisState; AXES] {
        &self.state
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// External disturbance force applied during the last period, N.
    pub fn last_disturbance(&self) -> [f64; AXES] {
        self.last_force
    }

    /// Whether a stop or a fault is latched (zero force until [`Stage::reset`]).
    pub fn latched(&self) -> bool {
        self.stopped || self.faulted
    }

    fn advance(&mut self, current: [f64; AXES]) {
        let h = self.period / self.substeps as f64;
        let dist = self.disturbance.sample(self.time);
        self.last_force = dist;
        // The command is held over the period, and the play operator is idempotent for a
        // held input (its output is then within half the width of it), so the effective
        // current, and with it every force but friction, is the same in every sub-step.
        let mut motor = [0.0; AXES];
        for i in 0..AXES {
            let st = &mut self.state[i];
            st.current = backlash(st.current, current[i], self.axes[i].backlash);
            motor[i] = self.axes[i].kt * st.current;
        }
        let force: [f64; AXES] = std::array::from_fn(|i| {
            motor[i] - self.axes[i].load + dist[i] + self.coupling * motor[1 - i]
        });
        match self.integrator {
            Integrator::Euler => {
                for _ in 0..self.substeps {
                    for ((p, st), f) in self.axes.iter().zip(&mut self.state).zip(force) {
                        step_axis(p, st, f, h);
                    }
                }
            }
            Integrator::Exact => {
                for _ in 0..self.substeps {
                    for (((p, st), f), x) in self
                        .axes
                        .iter()
                        .zip(&mut self.state)
                        .zip(force)
                        .zip(&self.exact)
                    {
                        x.advance(p, st, f);
                    }
                }
            }
        }
        self.time += self.period;
    }
}

impl Stage for SimStage {
    type Error = SimStageError;

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            current_limit: [self.current_limit; AXES],
            resolution: self.resolution,
            simulated: true,
        }
    }

    fn read_feedback(&mut self) -> Result<Feedback, Self::Error> {
        self.stats.feedbacks += 1;
        let pos = [
            self.encoder.measure(self.state[0].pos),
            self.encoder.measure(self.state[1].pos),
        ];
        Ok(Feedback {
            pos,
            enabled: self.enabled && !self.latched(),
            faulted: self.faulted,
            fresh: true,
            tick: None,
        })
    }

    fn write_command(&mut self, cmd: &Command) -> Result<(), Self::Error> {
        self.stats.commands += 1;
        let live = cmd.enable && !self.latched();
        self.enabled = cmd.enable;
        let mut current = [0.0; AXES];
        if live {
            for (c, want) in current.iter_mut().zip(cmd.current) {
                if !want.is_finite() {
                    // The drive refuses a non-finite command outright: zero force and a
                    // latched fault, cleared only by a reset with the axes disabled.
                    self.faulted = true;
                    self.stats.errors += 1;
                    self.pending.iter_mut().for_each(|c| *c = [0.0; AXES]);
                    self.advance([0.0; AXES]);
                    return Err(SimStageError(ErrorKind::InvalidCommand));
                }
                *c = want.clamp(-self.current_limit, self.current_limit);
            }
        }
        if self.loop_delay > 0 {
            self.pending.push_back(current);
            current = self.pending.pop_front().unwrap_or([0.0; AXES]);
            if self.latched() {
                current = [0.0; AXES];
            }
        }
        self.advance(current);
        Ok(())
    }

    fn stop(&mut self, category: StopCategory) -> Result<(), Self::Error> {
        // Category 1 and 2 decelerations are commanded by the supervisor; the host calls
        // stop when force is to be removed (0, 1). Category 2 holds under host control.
        if category != StopCategory::Cat2 {
            self.stopped = true;
            // Commands still in flight are dropped with the force.
            self.pending.iter_mut().for_each(|c| *c = [0.0; AXES]);
        }
        Ok(())
    }

    fn reset(&mut self) -> Result<(), Self::Error> {
        if self.enabled && self.latched() {
            // Only honoured with the axes disabled (the last command had enable = false).
            return Err(SimStageError(ErrorKind::InvalidCommand));
        }
        self.stopped = false;
        self.faulted = false;
        Ok(())
    }

    fn statistics(&self) -> StageStats {
        self.stats
    }
}
