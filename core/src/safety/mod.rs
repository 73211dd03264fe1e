//! The safety supervisor: a pure state machine run every control cycle after the
//! controller and before the stage, shared by the simulator, the stage driver and the tests.
//!
//! Each cycle it checks, in this order:
//!
//! 1. the feedback: positions and velocity estimates finite, no drive fault, no encoder
//!    jump (a fresh sample far from where the last one and its velocity predict) —
//!    category 0 in the same cycle;
//! 2. the requested command: **finite first** (Rust's `f64::clamp` and `max`/`min` pass a NaN
//!    through or turn it into a bound, and `NaN as i32` is 0, so a non-finite command must
//!    stop the stage rather than become full force or zero) — category 0;
//! 3. the motion, on fresh samples only (a stale sample is an extrapolation, not a
//!    measurement; the link's error counter bounds how many there can be): speed limit, a
//!    following-error limit that grows with the reference speed, soft position limits with
//!    a braking look-ahead — category 1;
//! 4. the output: current clamp and slew limit; saturation held longer than
//!    [`SafetyLimits::saturation_time`] — category 1.
//!
//! Stops are latched until [`Supervisor::reset`], which is refused while force is applied
//! or an e-stop is pressed; after a reset the supervisor is [`SafetyState::Disabled`] and
//! nothing moves until an explicit [`Supervisor::enable`]. Category 1 brakes along the
//! velocity with a ramp at [`SafetyLimits::decel`] and then removes force; category 2 brakes
//! the same way and then holds position. A more severe stop escalates a latched one.
//!
//! Whatever its inputs, the output command is finite and within the current limit.

mod limits;
mod stop;

pub use limits::{AxisBrake, LimitsError, SafetyLimits};
pub use stop::{StopEvent, StopReason};

use crate::hw::{Command, Feedback, StopCategory, AXES};

/// Where the supervisor is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SafetyState {
    /// No force; waiting for [`Supervisor::enable`].
    Disabled,
    /// Commands pass (clamped and slew-limited).
    Running,
    /// A category 1 or 2 stop is braking.
    Braking(StopCategory),
    /// A category 2 stop holds position.
    Holding,
    /// Force removed; latched until [`Supervisor::reset`].
    Stopped,
}

impl SafetyState {
    /// Whether the output may apply force.
    pub fn applies_force(self) -> bool {
        matches!(
            self,
            SafetyState::Running | SafetyState::Braking(_) | SafetyState::Holding
        )
    }
}

/// What the supervisor sees in one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupervisorInput {
    /// The stage's feedback (stale samples have `fresh == false`).
    pub feedback: Feedback,
    /// Estimated velocity, m/s.
    pub velocity: [f64; AXES],
    /// Reference position, m.
    pub reference: [f64; AXES],
    /// Reference speed |ẋ_d|, m/s.
    pub reference_speed: f64,
    /// What the controller asks for.
    pub requested: Command,
}

/// What the supervisor decided in one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupervisorOutput {
    /// The command to write: finite and within the current limit, always.
    pub command: Command,
    /// State after this cycle.
    pub state: SafetyState,
    /// Whether the request was clamped (saturated) on any axis.
    pub saturated: bool,
    /// Whether adaptation should be frozen next cycle (stale feedback, saturated output,
    /// or not running).
    pub freeze: bool,
    /// A stop latched or escalated this cycle.
    pub event: Option<StopEvent>,
    /// Force was removed this cycle with this category: tell the stage
    /// ([`crate::hw::Stage::stop`]).
    pub remove_force: Option<StopCategory>,
}

/// Why [`Supervisor::reset`] or [`Supervisor::enable`] was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Refused {
    /// Reset only with force removed.
    #[error("reset refused: force is still applied")]
    ForceApplied,
    /// Reset refused while the e-stop is pressed.
    #[error("reset refused: the e-stop is pressed")]
    EStopPressed,
    /// Enable only from the disabled state (after a reset).
    #[error("enable refused: the supervisor is not disabled (reset a latched stop first)")]
    NotDisabled,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Brake {
    v0: [f64; AXES],
    ramp: f64,
    elapsed: f64,
    still_cycles: u32,
}

/// The supervisor's state. See the module docs.
#[derive(Debug, Clone)]
pub struct Supervisor {
    limits: SafetyLimits,
    period: f64,
    state: SafetyState,
    latched: Option<StopEvent>,
    pending: Option<(StopCategory, StopReason)>,
    pending_remove: Option<StopCategory>,
    estop: bool,
    cycle: u64,
    last_output: [f64; AXES],
    saturated_cycles: u32,
    last_fresh: Option<([f64; AXES], [f64; AXES])>,
    since_fresh: u32,
    brake: Option<Brake>,
    hold_at: [f64; AXES],
}

impl Supervisor {
    /// A supervisor for control period `period` (s), starting [`SafetyState::Disabled`].
    pub fn new(limits: SafetyLimits, period: f64) -> Result<Self, LimitsError> {
        limits.validate()?;
        if !(period.is_finite() && period > 0.0) {
            return Err(LimitsError {
                field: "period",
                message: format!("{period} s must be finite and positive"),
            });
        }
        Ok(Supervisor {
            limits,
            period,
            state: SafetyState::Disabled,
            latched: None,
            pending: None,
            pending_remove: None,
            estop: false,
            cycle: 0,
            last_output: [0.0; AXES],
            saturated_cycles: 0,
            last_fresh: None,
            since_fresh: 0,
            brake: None,
            hold_at: [0.0; AXES],
        })
    }

    /// The limits.
    pub fn limits(&self) -> &SafetyLimits {
        &self.limits
    }

    /// The current state.
    pub fn state(&self) -> SafetyState {
        self.state
    }

    /// The latched stop, if any (kept until [`Supervisor::reset`]).
    pub fn latched(&self) -> Option<&StopEvent> {
        self.latched.as_ref()
    }

    /// Cycles supervised so far.
    pub fn cycles(&self) -> u64 {
        self.cycle
    }

    /// Go from [`SafetyState::Disabled`] to [`SafetyState::Running`].
    pub fn enable(&mut self) -> Result<(), Refused> {
        if self.state != SafetyState::Disabled || self.estop {
            return Err(Refused::NotDisabled);
        }
        self.state = SafetyState::Running;
        self.saturated_cycles = 0;
        Ok(())
    }

    /// End a normal run: remove force without a stop event.
    pub fn disable(&mut self) {
        if self.state.applies_force() {
            self.state = if self.latched.is_some() {
                SafetyState::Stopped
            } else {
                SafetyState::Disabled
            };
            self.brake = None;
        }
        self.last_output = [0.0; AXES];
    }

    /// Clear a latched stop. Refused while force is applied or the e-stop is pressed.
    /// Afterwards the supervisor is disabled: nothing moves until [`Supervisor::enable`].
    pub fn reset(&mut self) -> Result<(), Refused> {
        if self.estop {
            return Err(Refused::EStopPressed);
        }
        if self.state.applies_force() {
            return Err(Refused::ForceApplied);
        }
        self.state = SafetyState::Disabled;
        self.latched = None;
        self.pending = None;
        self.pending_remove = None;
        self.brake = None;
        self.saturated_cycles = 0;
        self.last_output = [0.0; AXES];
        Ok(())
    }

    /// The e-stop input level. Pressing it stops with
    /// [`SafetyLimits::estop_category`]; releasing it does nothing: the stop stays latched.
    pub fn set_estop(&mut self, pressed: bool) {
        if pressed && !self.estop {
            self.request_stop(self.limits.estop_category, StopReason::EStop);
        }
        self.estop = pressed;
    }

    /// Ask for a stop, applied at the next [`Supervisor::supervise`].
    pub fn request_stop(&mut self, category: StopCategory, reason: StopReason) {
        match self.pending {
            Some((c, _)) if c <= category => {}
            _ => self.pending = Some((category, reason)),
        }
    }

    /// Latch a stop now; returns the event if it latched or escalated.
    fn trip(&mut self, category: StopCategory, reason: StopReason) -> Option<StopEvent> {
        let event = StopEvent {
            category,
            reason,
            cycle: self.cycle,
        };
        let escalate = match self.state {
            SafetyState::Disabled | SafetyState::Stopped => {
                // Already without force: record the first reason only.
                if self.latched.is_none() {
                    self.latched = Some(event);
                    self.state = SafetyState::Stopped;
                    return Some(event);
                }
                return None;
            }
            SafetyState::Running => true,
            SafetyState::Braking(c) => category < c,
            SafetyState::Holding => category < StopCategory::Cat2,
        };
        if !escalate {
            return None;
        }
        self.latched = Some(event);
        self.state = match (category, self.state) {
            (StopCategory::Cat0, _) => {
                self.brake = None;
                self.pending_remove = Some(StopCategory::Cat0);
                SafetyState::Stopped
            }
            (c, SafetyState::Holding) => {
                self.pending_remove = Some(c);
                SafetyState::Stopped
            }
            (c, SafetyState::Running) => {
                self.brake = None;
                SafetyState::Braking(c)
            }
            // Braking already: keep the ramp, change what happens at its end.
            (c, _) => SafetyState::Braking(c),
        };
        Some(event)
    }

    /// One cycle: check `input` and return the command to write.
    pub fn supervise(&mut self, input: &SupervisorInput) -> SupervisorOutput {
        let mut event = None;
        let note = |e: Option<StopEvent>, ev: &mut Option<StopEvent>| {
            if e.is_some() {
                *ev = e;
            }
        };
        if let Some((c, r)) = self.pending.take() {
            note(self.trip(c, r), &mut event);
        }
        if self.estop && self.latched.is_none() {
            note(
                self.trip(self.limits.estop_category, StopReason::EStop),
                &mut event,
            );
        }
        let fb = &input.feedback;
        if let Some(reason) = self.check_feedback(input) {
            note(self.trip(StopCategory::Cat0, reason), &mut event);
        }
        let mut saturated = false;
        let command = match self.state {
            SafetyState::Disabled | SafetyState::Stopped => self.zero(),
            SafetyState::Running => {
                if let Some(reason) = self.check_request(input) {
                    note(self.trip(StopCategory::Cat0, reason), &mut event);
                } else if let Some(reason) = input
                    .feedback
                    .fresh
                    .then(|| self.check_motion(input))
                    .flatten()
                {
                    note(self.trip(StopCategory::Cat1, reason), &mut event);
                }
                match self.state {
                    SafetyState::Running => {
                        let (cmd, sat) = self.shape(input.requested.current);
                        saturated = sat;
                        self.saturated_cycles = if sat {
                            self.saturated_cycles.saturating_add(1)
                        } else {
                            0
                        };
                        if self.saturated_cycles > self.saturation_cycles() {
                            let duration = f64::from(self.saturated_cycles) * self.period;
                            note(
                                self.trip(StopCategory::Cat1, StopReason::Saturation { duration }),
                                &mut event,
                            );
                            self.stop_output(input)
                        } else {
                            cmd
                        }
                    }
                    _ => self.stop_output(input),
                }
            }
            SafetyState::Braking(_) | SafetyState::Holding => self.stop_output(input),
        };
        // Track the last good sample for the encoder-jump prediction.
        if fb.fresh && fb.pos.iter().chain(&input.velocity).all(|v| v.is_finite()) {
            self.last_fresh = Some((fb.pos, input.velocity));
            self.since_fresh = 0;
        } else {
            self.since_fresh = self.since_fresh.saturating_add(1);
        }
        self.cycle += 1;
        let state = self.state;
        SupervisorOutput {
            command,
            state,
            saturated,
            freeze: saturated || !fb.fresh || state != SafetyState::Running,
            event,
            remove_force: self.pending_remove.take(),
        }
    }

    /// Saturated cycles allowed before a stop.
    fn saturation_cycles(&self) -> u32 {
        let n = (self.limits.saturation_time / self.period).round();
        if n >= f64::from(u32::MAX) {
            u32::MAX
        } else {
            n as u32
        }
    }

    fn zero(&mut self) -> Command {
        self.last_output = [0.0; AXES];
        Command {
            current: [0.0; AXES],
            enable: false,
        }
    }

    fn check_feedback(&self, input: &SupervisorInput) -> Option<StopReason> {
        let fb = &input.feedback;
        for axis in 0..AXES {
            if !fb.pos[axis].is_finite() || !input.velocity[axis].is_finite() {
                return Some(StopReason::NonFiniteFeedback { axis });
            }
        }
        if !self.state.applies_force() {
            return None;
        }
        if fb.faulted {
            return Some(StopReason::DriveFault);
        }
        if fb.fresh {
            if let Some((pos, vel)) = self.last_fresh {
                let n = f64::from(self.since_fresh) + 1.0;
                let limit = self.limits.encoder_jump * n;
                for axis in 0..AXES {
                    let predicted = pos[axis] + vel[axis] * self.period * n;
                    let jump = (fb.pos[axis] - predicted).abs();
                    if jump > limit {
                        return Some(StopReason::EncoderJump { axis, jump, limit });
                    }
                }
            }
        }
        None
    }

    fn check_request(&self, input: &SupervisorInput) -> Option<StopReason> {
        if let Some(axis) = (0..AXES).find(|&i| !input.requested.current[i].is_finite()) {
            return Some(StopReason::NonFiniteCommand { axis });
        }
        if !input.reference.iter().all(|v| v.is_finite()) || !input.reference_speed.is_finite() {
            return Some(StopReason::NonFiniteReference);
        }
        None
    }

    fn check_motion(&self, input: &SupervisorInput) -> Option<StopReason> {
        let l = &self.limits;
        let pos = input.feedback.pos;
        let v = input.velocity;
        let speed = libm::hypot(v[0], v[1]);
        if speed > l.velocity_limit {
            return Some(StopReason::OverSpeed {
                speed,
                limit: l.velocity_limit,
            });
        }
        let error = libm::hypot(input.reference[0] - pos[0], input.reference[1] - pos[1]);
        let limit = l.following_error_min + l.following_error_lag * input.reference_speed.abs();
        if error > limit {
            return Some(StopReason::FollowingError { error, limit });
        }
        for axis in 0..AXES {
            let x = pos[axis];
            if x < l.soft_min[axis] || x > l.soft_max[axis] {
                return Some(StopReason::SoftLimit { axis, position: x });
            }
            let d = self.stopping_distance(v, axis);
            if v[axis] > 0.0 && x + d >= l.soft_max[axis] {
                return Some(StopReason::SoftLimitAhead {
                    axis,
                    position: x,
                    stop_at: x + d,
                    limit: l.soft_max[axis],
                });
            }
            if v[axis] < 0.0 && x - d <= l.soft_min[axis] {
                return Some(StopReason::SoftLimitAhead {
                    axis,
                    position: x,
                    stop_at: x - d,
                    limit: l.soft_min[axis],
                });
            }
        }
        None
    }

    /// Distance axis `axis` travels if a stop began now: the reaction allowance at the
    /// present speed plus the ramp along the velocity at `decel`.
    pub fn stopping_distance(&self, v: [f64; AXES], axis: usize) -> f64 {
        let speed = libm::hypot(v[0], v[1]);
        let va = v[axis].abs();
        va * self.limits.reaction_time + va * speed / (2.0 * self.limits.decel)
    }

    /// Clamp and slew-limit a finite request; returns the command and whether it was
    /// clamped.
    fn shape(&mut self, want: [f64; AXES]) -> (Command, bool) {
        let mut out = [0.0; AXES];
        let mut saturated = false;
        let step = self.limits.slew_rate * self.period;
        for i in 0..AXES {
            let lim = self.limits.current_limit[i];
            // Only finite values reach here; keep the guard so the output is finite anyway.
            let w = if want[i].is_finite() { want[i] } else { 0.0 };
            if w.abs() > lim {
                saturated = true;
            }
            let clamped = w.clamp(-lim, lim);
            let prev = self.last_output[i];
            let slewed = clamped.clamp(prev - step, prev + step);
            out[i] = if slewed.is_finite() {
                slewed.clamp(-lim, lim)
            } else {
                0.0
            };
        }
        self.last_output = out;
        (
            Command {
                current: out,
                enable: true,
            },
            saturated,
        )
    }

    /// The braking or holding output of a latched category 1 or 2 stop.
    fn stop_output(&mut self, input: &SupervisorInput) -> Command {
        let l = self.limits;
        let v = input.velocity;
        let pos = input.feedback.pos;
        let tau = l.brake_time_constant;
        match self.state {
            SafetyState::Braking(category) => {
                let period = self.period;
                let b = self.brake.get_or_insert_with(|| {
                    let speed = libm::hypot(v[0], v[1]);
                    Brake {
                        v0: v,
                        // At least two periods: the ramp's deceleration is applied for whole
                        // periods, and must not reverse the motion within one.
                        ramp: (speed / l.decel).max(2.0 * period),
                        elapsed: 0.0,
                        still_cycles: 0,
                    }
                });
                let t = b.elapsed;
                let frac = if b.ramp > 0.0 {
                    (1.0 - t / b.ramp).max(0.0)
                } else {
                    0.0
                };
                let mut want = [0.0; AXES];
                for i in 0..AXES {
                    let a_r = if t < b.ramp { -b.v0[i] / b.ramp } else { 0.0 };
                    let v_r = b.v0[i] * frac;
                    want[i] = l.brake[i].current_per_accel * (a_r + (v_r - v[i]) / tau)
                        + l.brake[i].hold_current;
                }
                b.elapsed += self.period;
                let speed = libm::hypot(v[0], v[1]);
                if t >= b.ramp && speed < l.still_speed {
                    b.still_cycles += 1;
                } else {
                    b.still_cycles = 0;
                }
                let done = b.still_cycles >= 2 || t >= b.ramp + l.brake_timeout;
                if done {
                    self.brake = None;
                    if category == StopCategory::Cat2 {
                        self.state = SafetyState::Holding;
                        self.hold_at = pos;
                    } else {
                        self.state = SafetyState::Stopped;
                        self.pending_remove = Some(category);
                        return self.zero();
                    }
                }
                self.shape(want).0
            }
            SafetyState::Holding => {
                let w = 1.0 / tau;
                let mut want = [0.0; AXES];
                for i in 0..AXES {
                    want[i] = l.brake[i].current_per_accel
                        * (w * w * (self.hold_at[i] - pos[i]) - 2.0 * w * v[i])
                        + l.brake[i].hold_current;
                }
                self.shape(want).0
            }
            _ => self.zero(),
        }
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;
