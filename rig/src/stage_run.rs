//! A stage run: the generic stage driver, a [`SupervisedLoop`] (of any command source: the
//! contour controller or an identification excitation) cycled on any [`Stage`] at
//! absolute deadlines of any [`Clock`] — the monotonic clock for real runs, a mock clock
//! for lockstep tests — with overrun and operator-stop handling, collecting the trace and
//! the events.

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;
use std::time::Duration;

use serde::Serialize;
use xytune_core::hw::{Command, Stage, StageStats, StopCategory};
use xytune_core::safety::{SafetyState, StopEvent, StopReason};
use xytune_core::sim::Trace;
use xytune_core::supervised::{CommandSource, SupervisedLoop};

use crate::clock::Clock;
use crate::realtime::{JitterStats, Pacer};

/// How a run goes.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Control periods to run (the scenario's steps).
    pub steps: usize,
    /// Consecutive overruns that stop the stage (3).
    pub max_overruns: u32,
    /// Operator stop requests (Ctrl-C presses): the first is a category 1 stop, a second
    /// one category 0.
    pub operator: Option<Arc<AtomicU32>>,
}

impl RunOptions {
    /// `steps` cycles, three overruns in a row stop, no operator input.
    pub fn new(steps: usize) -> Self {
        RunOptions {
            steps,
            max_overruns: 3,
            operator: None,
        }
    }
}

/// One entry of a run's event log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunEvent {
    /// Cycle index.
    pub cycle: u64,
    /// Time of the cycle, s.
    pub t: f64,
    /// `start`, `stop`, `overrun`, `operator`, `stage_error`, `end`.
    pub kind: &'static str,
    /// Human-readable details.
    pub detail: String,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// One row per cycle (commands as written to the stage).
    pub trace: Trace,
    /// Events in order.
    pub events: Vec<RunEvent>,
    /// The first safety stop, if any.
    pub stop: Option<StopEvent>,
    /// Timing of the cycles.
    pub jitter: JitterStats,
    /// Cycles run.
    pub cycles: u64,
    /// The stage's counters.
    pub stage: StageStats,
}

/// Run `lp` on `stage` paced by `clock`. The supervisor must already be enabled. Returns
/// after `opts.steps` cycles, or once a safety stop has removed force (a category 1 stop
/// brakes first, beyond the last step if need be).
pub fn run<S: Stage, C: Clock, K: CommandSource>(
    lp: &mut SupervisedLoop<K>,
    stage: &mut S,
    clock: C,
    opts: &RunOptions,
) -> RunReport {
    let period = lp.control().period();
    let mut pacer = Pacer::new(clock, Duration::from_secs_f64(period));
    let mut trace = Trace::with_capacity(opts.steps);
    let mut events = Vec::new();
    let mut stop: Option<StopEvent> = None;
    let mut seen_presses = 0;
    let extra_cap = (1.0 / period).ceil() as usize;
    let mut k: usize = 0;
    let mut last_error = None;
    events.push(RunEvent {
        cycle: 0,
        t: 0.0,
        kind: "start",
        detail: format!("{} cycles of {:.3} ms", opts.steps, period * 1e3),
    });
    loop {
        let braking = matches!(lp.state(), SafetyState::Braking(_));
        if k >= opts.steps && (!braking || k >= opts.steps + extra_cap) {
            break;
        }
        pacer.wait();
        let t = k as f64 * period;
        if let Some(presses) = &opts.operator {
            let n = presses.load(Ordering::Relaxed);
            if n > seen_presses {
                seen_presses = n;
                let cat = if n >= 2 {
                    StopCategory::Cat0
                } else {
                    StopCategory::Cat1
                };
                lp.request_stop(cat, StopReason::Operator);
                events.push(RunEvent {
                    cycle: k as u64,
                    t,
                    kind: "operator",
                    detail: format!("Ctrl-C: {cat} stop requested"),
                });
            }
        }
        let out = lp.cycle(stage);
        trace.push(&out.record);
        if let Some(kind) = out.stage_error {
            if last_error != Some(kind) {
                events.push(RunEvent {
                    cycle: k as u64,
                    t,
                    kind: "stage_error",
                    detail: format!("{kind:?}"),
                });
            }
        }
        last_error = out.stage_error;
        if let Some(e) = out.event {
            stop.get_or_insert(e);
            events.push(RunEvent {
                cycle: e.cycle,
                t: e.cycle as f64 * period,
                kind: "stop",
                detail: e.to_string(),
            });
        }
        let end = pacer.end_cycle();
        if end.overrun {
            events.push(RunEvent {
                cycle: k as u64,
                t,
                kind: "overrun",
                detail: format!("{} in a row", end.in_a_row),
            });
            if end.in_a_row >= opts.max_overruns.max(1) {
                lp.request_stop(
                    StopCategory::Cat0,
                    StopReason::Overrun {
                        count: end.in_a_row,
                    },
                );
            }
        }
        k += 1;
        if matches!(lp.state(), SafetyState::Stopped | SafetyState::Holding) {
            break;
        }
    }
    // A normal end or a stop: leave the drive disabled either way.
    lp.disable();
    let _ = stage.write_command(&Command::default());
    let jitter = pacer.stats();
    events.push(RunEvent {
        cycle: k as u64,
        t: k as f64 * period,
        kind: "end",
        detail: match &stop {
            Some(e) => format!("stopped: {e}"),
            None => "completed".to_string(),
        },
    });
    RunReport {
        trace,
        events,
        stop,
        jitter,
        cycles: k as u64,
        stage: stage.statistics(),
    }
}
