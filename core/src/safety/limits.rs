//! The supervisor's limits and each axis's braking model, from a scenario.

use serde::{Deserialize, Serialize};

use crate::hw::{StopCategory, AXES};
use crate::scenario::Scenario;
use crate::timelaw::ReferencePlan;

/// Braking and holding model of one axis, from its nominal parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisBrake {
    /// Current per unit acceleration, M/K_t, A·s²/m.
    pub current_per_accel: f64,
    /// Current that balances the constant load, F_L/K_t, A.
    pub hold_current: f64,
}

/// The limits the supervisor enforces. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetyLimits {
    /// Largest current command per axis, A.
    pub current_limit: [f64; AXES],
    /// Largest rate of change of a current command, A/s.
    pub slew_rate: f64,
    /// Saturation (a request beyond the current limit) held longer than this stops, s.
    pub saturation_time: f64,
    /// Following-error limit at standstill, m.
    pub following_error_min: f64,
    /// Growth of the following-error limit with the reference speed, s:
    /// limit = `following_error_min` + `following_error_lag` · |ẋ_d|.
    pub following_error_lag: f64,
    /// Largest estimated speed (vector norm), m/s.
    pub velocity_limit: f64,
    /// Lower soft position limit per axis, m.
    pub soft_min: [f64; AXES],
    /// Upper soft position limit per axis, m.
    pub soft_max: [f64; AXES],
    /// Braking deceleration of category 1 and 2 stops and of the look-ahead, m/s².
    pub decel: f64,
    /// Look-ahead allowance for detection and actuation delay, s.
    pub reaction_time: f64,
    /// Time constant of the braking velocity loop and the holding loop, s.
    pub brake_time_constant: f64,
    /// A braking axis slower than this counts as stopped, m/s.
    pub still_speed: f64,
    /// Time allowed beyond the braking ramp before force is removed anyway, s.
    pub brake_timeout: f64,
    /// Largest distance between a fresh position and its prediction, m.
    pub encoder_jump: f64,
    /// Category of an e-stop.
    pub estop_category: StopCategory,
    /// Nominal braking model per axis.
    pub brake: [AxisBrake; AXES],
}

/// Why a [`SafetyLimits`] is unusable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("safety limits: {field}: {message}")]
pub struct LimitsError {
    /// The offending field.
    pub field: &'static str,
    /// What is wrong.
    pub message: String,
}

impl SafetyLimits {
    /// Limits derived from a scenario and its reference plan: the drive's current limit,
    /// a full-scale swing per millisecond, 200 ms of saturation, a following error of
    /// 200 µm plus max(2 ms, 2·Ts) of lag, 3× the peak reference speed (at least +50 mm/s),
    /// soft limits 10 % of the span (at least 5 mm) outside the contour's bounding box,
    /// braking at half the weakest axis's net acceleration.
    pub fn for_scenario(s: &Scenario, plan: &ReferencePlan) -> Self {
        let ts = s.control_period;
        let limit = s.plant.current_limit;
        let mut lo = [f64::INFINITY; AXES];
        let mut hi = [f64::NEG_INFINITY; AXES];
        let mut v_peak: f64 = 0.0;
        let duration = plan.duration().max(0.0);
        let n = 2000;
        for k in 0..=n {
            let r = plan.sample(duration * k as f64 / n as f64);
            // A degenerate plan may produce non-finite samples (the supervisor stops on
            // them at run time); the limits use the finite ones and stay finite.
            for i in 0..AXES {
                if r.pos[i].is_finite() {
                    lo[i] = lo[i].min(r.pos[i].clamp(-1e6, 1e6));
                    hi[i] = hi[i].max(r.pos[i].clamp(-1e6, 1e6));
                }
            }
            let v = r.vel.norm();
            if v.is_finite() {
                v_peak = v_peak.max(v.min(1e6));
            }
        }
        let mut brake = [AxisBrake {
            current_per_accel: 0.0,
            hold_current: 0.0,
        }; AXES];
        let mut a_net = f64::INFINITY;
        for (i, b) in brake.iter_mut().enumerate() {
            let p = s.plant.axis(i);
            b.current_per_accel = p.mass / p.kt;
            b.hold_current = p.load / p.kt;
            a_net = a_net.min((p.kt * limit - p.load.abs() - p.stiction) / p.mass);
        }
        let decel = (0.5 * a_net).max(0.1);
        let tau = (3.0 * ts).max(2e-3);
        let mut soft_min = [0.0; AXES];
        let mut soft_max = [0.0; AXES];
        for i in 0..AXES {
            let (l, h) = if lo[i].is_finite() && hi[i].is_finite() {
                (lo[i], hi[i])
            } else {
                (0.0, 0.0)
            };
            let margin = (0.1 * (h - l)).max(5e-3);
            soft_min[i] = l - margin;
            soft_max[i] = h + margin;
        }
        let velocity_limit = (3.0 * v_peak).max(v_peak + 50e-3);
        let a_max = brake
            .iter()
            .map(|b| limit / b.current_per_accel)
            .fold(0.0, f64::max);
        SafetyLimits {
            current_limit: [limit; AXES],
            slew_rate: limit / 1e-3,
            saturation_time: 0.2,
            following_error_min: 200e-6,
            following_error_lag: (2.0 * ts).max(2e-3),
            velocity_limit,
            soft_min,
            soft_max,
            decel,
            reaction_time: 2.0 * ts + tau,
            brake_time_constant: tau,
            still_speed: (2.0 * s.sensing.resolution / ts).max(1e-3),
            brake_timeout: (20.0 * ts).max(0.05),
            encoder_jump: (0.5 * a_max * ts * ts + 0.5 * velocity_limit * ts)
                .max(50.0 * s.sensing.resolution)
                .max(100e-6),
            estop_category: StopCategory::Cat0,
            brake,
        }
    }

    /// Check every limit is finite and sensible.
    pub fn validate(&self) -> Result<(), LimitsError> {
        let bad = |field: &'static str, v: f64| LimitsError {
            field,
            message: format!("{v} must be finite and positive"),
        };
        let positive = [
            ("slew_rate", self.slew_rate),
            ("saturation_time", self.saturation_time),
            ("following_error_min", self.following_error_min),
            ("velocity_limit", self.velocity_limit),
            ("decel", self.decel),
            ("brake_time_constant", self.brake_time_constant),
            ("still_speed", self.still_speed),
            ("brake_timeout", self.brake_timeout),
            ("encoder_jump", self.encoder_jump),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(field, v));
            }
        }
        for (field, v) in [
            ("following_error_lag", self.following_error_lag),
            ("reaction_time", self.reaction_time),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(LimitsError {
                    field,
                    message: format!("{v} must be finite and not negative"),
                });
            }
        }
        for i in 0..AXES {
            if !(self.current_limit[i].is_finite() && self.current_limit[i] > 0.0) {
                return Err(bad("current_limit", self.current_limit[i]));
            }
            let (lo, hi) = (self.soft_min[i], self.soft_max[i]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(LimitsError {
                    field: "soft_min",
                    message: format!("axis {i}: [{lo}, {hi}] is not a finite interval"),
                });
            }
            let b = self.brake[i];
            if !(b.current_per_accel.is_finite() && b.current_per_accel > 0.0) {
                return Err(bad("brake.current_per_accel", b.current_per_accel));
            }
            if !b.hold_current.is_finite() {
                return Err(bad("brake.hold_current", b.hold_current));
            }
        }
        Ok(())
    }
}
