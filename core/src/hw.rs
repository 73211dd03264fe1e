//! The stage abstraction, in the manner of embedded-hal: one small trait with an associated
//! error type that has a kind, implemented by the simulated stage (here) and by the real
//! drive transport (in `xytune-rig`), and driven by one generic control loop
//! ([`crate::control_loop`]).
//!
//! Contract: a control cycle is `read_feedback` → controller → supervisor →
//! `write_command`. The command written in cycle k is applied by the stage until the command
//! of cycle k+1 arrives (zero-order hold). A simulated stage advances its plant by one
//! control period inside `write_command`; a real stage runs in real time.
//!
//! Feedback of a lost or late cycle is not an error: the stage returns its last sample with
//! `fresh == false`, and reports an error only when the link or the drive has failed
//! ([`ErrorKind::LinkLost`], [`ErrorKind::DriveFault`], ...).

use core::fmt;

use serde::{Deserialize, Serialize};

/// Index of an axis: 0 = X, 1 = Y.
pub const AXES: usize = 2;

/// What a stage reports each cycle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Feedback {
    /// Measured positions, m.
    pub pos: [f64; AXES],
    /// Whether the drives are enabled (applying current).
    pub enabled: bool,
    /// Whether the drive has latched a fault (watchdog, over-current...); cleared only by
    /// [`Stage::reset`] with both axes disabled.
    pub faulted: bool,
    /// Whether this feedback is new this cycle (false: a repeat of an older sample, e.g. a
    /// lost frame); controllers freeze adaptation on stale feedback.
    pub fresh: bool,
    /// The drive's servo tick at which the position was sampled, where the stage has a
    /// clock of its own (a drive over the wire); `None` for the in-process simulation, whose
    /// samples are one control period apart by construction. The velocity estimate spans
    /// the ticks between two fresh samples, so a host that stalled does not read speed.
    pub tick: Option<u32>,
}

/// A current command for both axes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Command {
    /// Current per axis, A. The transport carries integers, so it must be finite.
    pub current: [f64; AXES],
    /// Enable the drives (false: zero force, drives disabled).
    pub enable: bool,
}

/// Stop categories after IEC 60204-1. Ordered by severity: `Cat0 < Cat1 < Cat2`, so the
/// smaller category is the more severe stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum StopCategory {
    /// Remove force immediately.
    Cat0,
    /// Controlled deceleration, then remove force.
    Cat1,
    /// Controlled deceleration, then hold position with force applied.
    Cat2,
}

impl fmt::Display for StopCategory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = match self {
            StopCategory::Cat0 => 0,
            StopCategory::Cat1 => 1,
            StopCategory::Cat2 => 2,
        };
        write!(f, "category {n}")
    }
}

/// What kind of failure a stage error is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorKind {
    /// No valid reply before the read deadline.
    Timeout,
    /// A frame failed its checksum or was malformed.
    Corrupt,
    /// A stale, duplicated or reordered reply.
    OutOfOrder,
    /// Too many bad cycles in a row: the link is considered lost.
    LinkLost,
    /// The drive reported a latched fault.
    DriveFault,
    /// The request itself was invalid (e.g. a non-finite command).
    InvalidCommand,
    /// Anything else (I/O).
    Other,
}

/// Errors of a [`Stage`] have a kind, so generic code can react without knowing the type.
pub trait StageError: fmt::Debug + fmt::Display {
    /// The kind of this error.
    fn kind(&self) -> ErrorKind;
}

/// What a stage can do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capabilities {
    /// Largest current each drive accepts, A.
    pub current_limit: [f64; AXES],
    /// Encoder resolution, m.
    pub resolution: f64,
    /// Whether the stage runs on the loop's virtual clock (simulation) rather than in real time.
    pub simulated: bool,
}

/// Counters a stage keeps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StageStats {
    /// Commands written.
    pub commands: u64,
    /// Feedback samples read.
    pub feedbacks: u64,
    /// Cycles with an error of any kind.
    pub errors: u64,
}

/// A two-axis stage: the simulated one or real drives behind a transport.
pub trait Stage {
    /// The stage's error type.
    type Error: StageError;
    /// What this stage can do.
    fn capabilities(&self) -> Capabilities;
    /// The feedback for this cycle.
    fn read_feedback(&mut self) -> Result<Feedback, Self::Error>;
    /// Apply a command until the next one.
    fn write_command(&mut self, cmd: &Command) -> Result<(), Self::Error>;
    /// Stop with the given category, latched in the drive until [`Stage::reset`].
    ///
    /// The host performs the controlled deceleration of categories 1 and 2 itself (the
    /// supervisor's braking commands) and calls `stop` when force is to be removed: for
    /// `Cat0` and `Cat1` the stage then applies zero force and ignores enabling commands
    /// until a reset. `Cat2` latches nothing at the drive: the host keeps commanding the
    /// holding current.
    fn stop(&mut self, category: StopCategory) -> Result<(), Self::Error>;
    /// Clear a latched stop or fault; only honoured with both axes disabled.
    fn reset(&mut self) -> Result<(), Self::Error>;
    /// Counters.
    fn statistics(&self) -> StageStats;
}

/// A mutable reference to a stage is a stage (as in embedded-hal), so wrappers can borrow.
impl<S: Stage + ?Sized> Stage for &mut S {
    type Error = S::Error;
    fn capabilities(&self) -> Capabilities {
        (**self).capabilities()
    }
    fn read_feedback(&mut self) -> Result<Feedback, Self::Error> {
        (**self).read_feedback()
    }
    fn write_command(&mut self, cmd: &Command) -> Result<(), Self::Error> {
        (**self).write_command(cmd)
    }
    fn stop(&mut self, category: StopCategory) -> Result<(), Self::Error> {
        (**self).stop(category)
    }
    fn reset(&mut self) -> Result<(), Self::Error> {
        (**self).reset()
    }
    fn statistics(&self) -> StageStats {
        (**self).statistics()
    }
}
