//! Why and how the supervisor stopped the stage.

use core::fmt;

use serde::Serialize;

use crate::hw::{ErrorKind, StopCategory};

/// Why the supervisor stopped the stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum StopReason {
    /// The controller asked for a NaN or infinite current.
    NonFiniteCommand {
        /// Axis (0 = X).
        axis: usize,
    },
    /// A position or velocity estimate is NaN or infinite.
    NonFiniteFeedback {
        /// Axis (0 = X).
        axis: usize,
    },
    /// The reference is NaN or infinite.
    NonFiniteReference,
    /// A fresh position is too far from its prediction.
    EncoderJump {
        /// Axis (0 = X).
        axis: usize,
        /// Distance from the prediction, m.
        jump: f64,
        /// Allowed distance, m.
        limit: f64,
    },
    /// The drive reported a latched fault.
    DriveFault,
    /// The stage (transport) failed.
    Stage {
        /// The error's kind.
        kind: ErrorKind,
    },
    /// Following error beyond its speed-dependent limit.
    FollowingError {
        /// |x_d − x|, m.
        error: f64,
        /// The limit at this reference speed, m.
        limit: f64,
    },
    /// Estimated speed beyond the limit.
    OverSpeed {
        /// Speed, m/s.
        speed: f64,
        /// Limit, m/s.
        limit: f64,
    },
    /// Position outside a soft limit.
    SoftLimit {
        /// Axis (0 = X).
        axis: usize,
        /// Position, m.
        position: f64,
    },
    /// The braking distance at this speed would cross a soft limit.
    SoftLimitAhead {
        /// Axis (0 = X).
        axis: usize,
        /// Position, m.
        position: f64,
        /// Where a stop begun now would end, m.
        stop_at: f64,
        /// The limit, m.
        limit: f64,
    },
    /// The output was saturated for too long.
    Saturation {
        /// How long, s.
        duration: f64,
    },
    /// The real-time loop missed its deadline too many times in a row.
    Overrun {
        /// Consecutive overruns.
        count: u32,
    },
    /// The operator asked for a stop (Ctrl-C).
    Operator,
    /// The e-stop input.
    EStop,
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ax = |a: &usize| if *a == 0 { 'X' } else { 'Y' };
        match self {
            StopReason::NonFiniteCommand { axis } => {
                write!(f, "non-finite current command on {}", ax(axis))
            }
            StopReason::NonFiniteFeedback { axis } => {
                write!(f, "non-finite position or velocity on {}", ax(axis))
            }
            StopReason::NonFiniteReference => write!(f, "non-finite reference"),
            StopReason::EncoderJump { axis, jump, limit } => write!(
                f,
                "encoder jump on {}: {:.1} µm from the prediction (limit {:.1} µm)",
                ax(axis),
                jump * 1e6,
                limit * 1e6
            ),
            StopReason::DriveFault => write!(f, "drive fault"),
            StopReason::Stage { kind } => write!(f, "stage error: {kind:?}"),
            StopReason::FollowingError { error, limit } => write!(
                f,
                "following error {:.1} µm over the limit {:.1} µm",
                error * 1e6,
                limit * 1e6
            ),
            StopReason::OverSpeed { speed, limit } => write!(
                f,
                "speed {:.1} mm/s over the limit {:.1} mm/s",
                speed * 1e3,
                limit * 1e3
            ),
            StopReason::SoftLimit { axis, position } => write!(
                f,
                "{} at {:.3} mm is outside its soft limits",
                ax(axis),
                position * 1e3
            ),
            StopReason::SoftLimitAhead {
                axis,
                position,
                stop_at,
                limit,
            } => write!(
                f,
                "{} at {:.3} mm would stop at {:.3} mm, beyond the soft limit {:.3} mm",
                ax(axis),
                position * 1e3,
                stop_at * 1e3,
                limit * 1e3
            ),
            StopReason::Saturation { duration } => {
                write!(f, "output saturated for {:.0} ms", duration * 1e3)
            }
            StopReason::Overrun { count } => {
                write!(f, "{count} real-time overruns in a row")
            }
            StopReason::Operator => write!(f, "operator stop"),
            StopReason::EStop => write!(f, "e-stop"),
        }
    }
}

/// A latched stop: its category, its reason and the cycle it happened in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StopEvent {
    /// Stop category.
    pub category: StopCategory,
    /// Why.
    pub reason: StopReason,
    /// Supervisor cycle (0 = the first [`Supervisor::supervise`](super::Supervisor::supervise) call).
    pub cycle: u64,
}

impl fmt::Display for StopEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} stop at cycle {}: {}",
            self.category, self.cycle, self.reason
        )
    }
}
