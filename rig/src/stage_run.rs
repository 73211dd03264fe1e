//! A stage run: the generic stage driver, a [`SupervisedLoop`] (of any command source: the
//! contour controller or an identification excitation) cycled on any [`Stage`] at
//! absolute deadlines of any [`Clock`] — the monotonic clock for real runs, a mock clock
//! for lockstep tests — with overrun and operator-stop handling, collecting the trace and
//! the events.

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::SyncSender;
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
    /// Where each cycle's row and each event are streamed as they happen (a bounded
    /// channel, never waited on: a full one drops the item and counts it; see
    /// [`crate::runlog::RunLog::stream`]).
    pub log: Option<SyncSender<LogItem>>,
}

/// What a run streams to its log while it runs.
#[derive(Debug, Clone)]
pub enum LogItem {
    /// One cycle's trace row, in [`Trace::COLUMNS`] order.
    Row([f64; 22]),
    /// One event.
    Event(RunEvent),
}

impl RunOptions {
    /// `steps` cycles, three overruns in a row stop, no operator input.
    pub fn new(steps: usize) -> Self {
        RunOptions {
            steps,
            max_overruns: 3,
            operator: None,
            log: None,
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
    /// `start`, `status` (the drive's enabled and fault flags changed), `bad_cycles` (a run
    /// of cycles without fresh feedback ended), `stop`, `overrun`, `operator`,
    /// `stage_error`, `end`.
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
    /// The first stop in words, with the stage's own detail when a stage error caused it
    /// (the link's message, the drive's status).
    pub stop_message: Option<String>,
    /// Timing of the cycles.
    pub jitter: JitterStats,
    /// Cycles run.
    pub cycles: u64,
    /// The stage's counters.
    pub stage: StageStats,
    /// Rows and events the log stream had no room for (0 without a stream).
    pub log_dropped: u64,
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
    // Everything a run's cycles write is allocated here, for the steps and a category 1
    // stop's braking beyond them: the cycles themselves allocate nothing (a test counts).
    let extra_cap = (1.0 / period).ceil() as usize;
    let mut pacer =
        Pacer::new(clock, Duration::from_secs_f64(period)).with_capacity(opts.steps + extra_cap);
    let mut trace = Trace::with_capacity(opts.steps + extra_cap);
    let mut events = Vec::with_capacity(64);
    let mut stop: Option<StopEvent> = None;
    let mut seen_presses = 0;
    let mut k: usize = 0;
    let mut last_error = None;
    let mut stop_message: Option<String> = None;
    let mut bad_run: u32 = 0;
    let mut last_status: Option<(bool, bool)> = None;
    let mut log = Stream {
        tx: opts.log.as_ref(),
        dropped: 0,
    };
    log.event(
        &mut events,
        RunEvent {
            cycle: 0,
            t: 0.0,
            kind: "start",
            detail: format!("{} cycles of {:.3} ms", opts.steps, period * 1e3),
        },
    );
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
                log.event(
                    &mut events,
                    RunEvent {
                        cycle: k as u64,
                        t,
                        kind: "operator",
                        detail: format!(
                            "operator (Ctrl-C, SIGTERM or SIGHUP): {cat} stop requested"
                        ),
                    },
                );
            }
        }
        let out = lp.cycle(stage);
        trace.push(&out.record);
        log.row(Trace::row_of(&out.record));
        // Bad cycles (no fresh feedback) as runs: where each starts and how long it was;
        // and every change of the drive's reported status.
        let fb = out.record.feedback;
        if !fb.fresh {
            bad_run += 1;
        } else {
            if bad_run > 0 {
                log.event(
                    &mut events,
                    RunEvent {
                        cycle: k as u64,
                        t,
                        kind: "bad_cycles",
                        detail: format!("{bad_run} cycle(s) without fresh feedback, ending here"),
                    },
                );
                bad_run = 0;
            }
            let status = (fb.enabled, fb.faulted);
            if last_status != Some(status) {
                log.event(
                    &mut events,
                    RunEvent {
                        cycle: k as u64,
                        t,
                        kind: "status",
                        detail: format!(
                            "drive {}{}",
                            if fb.enabled { "enabled" } else { "disabled" },
                            if fb.faulted { ", fault latched" } else { "" }
                        ),
                    },
                );
                last_status = Some(status);
            }
        }
        if let Some(kind) = out.stage_error {
            if last_error != Some(kind) {
                log.event(
                    &mut events,
                    RunEvent {
                        cycle: k as u64,
                        t,
                        kind: "stage_error",
                        detail: match lp.last_stage_error() {
                            Some(m) => format!("{kind:?}: {m}"),
                            None => format!("{kind:?}"),
                        },
                    },
                );
            }
        }
        last_error = out.stage_error;
        if let Some(e) = out.event {
            let detail = stop_detail(&e, lp.last_stage_error());
            if stop.is_none() {
                stop = Some(e);
                stop_message = Some(detail.clone());
            }
            log.event(
                &mut events,
                RunEvent {
                    cycle: e.cycle,
                    t: e.cycle as f64 * period,
                    kind: "stop",
                    detail,
                },
            );
        }
        let end = pacer.end_cycle();
        if end.overrun {
            log.event(
                &mut events,
                RunEvent {
                    cycle: k as u64,
                    t,
                    kind: "overrun",
                    detail: format!("{} in a row", end.in_a_row),
                },
            );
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
    log.event(
        &mut events,
        RunEvent {
            cycle: k as u64,
            t: k as f64 * period,
            kind: "end",
            detail: match &stop {
                Some(e) => format!("stopped: {e}"),
                None => "completed".to_string(),
            },
        },
    );
    RunReport {
        trace,
        events,
        stop,
        stop_message,
        jitter,
        cycles: k as u64,
        stage: stage.statistics(),
        log_dropped: log.dropped,
    }
}

/// `e` in words; a stop the stage's error caused also says what the stage said.
fn stop_detail(e: &StopEvent, stage_error: Option<&str>) -> String {
    match (&e.reason, stage_error) {
        (StopReason::Stage { .. }, Some(m)) => format!("{e} ({m})"),
        _ => e.to_string(),
    }
}

/// The run's side of its log stream.
struct Stream<'a> {
    tx: Option<&'a SyncSender<LogItem>>,
    dropped: u64,
}

impl Stream<'_> {
    fn send(&mut self, item: LogItem) {
        if let Some(tx) = self.tx {
            if tx.try_send(item).is_err() {
                self.dropped += 1;
            }
        }
    }

    fn row(&mut self, row: [f64; 22]) {
        if self.tx.is_some() {
            self.send(LogItem::Row(row));
        }
    }

    /// Record `e` in `events` and stream it.
    fn event(&mut self, events: &mut Vec<RunEvent>, e: RunEvent) {
        if self.tx.is_some() {
            self.send(LogItem::Event(e.clone()));
        }
        events.push(e);
    }
}
