//! The Tune tab's "Fair comparison" on the page: every controller tuned with the Tune
//! panel's budget, seed, objective, training contours and plants, from the current
//! scenario, then scored on the four contours (the steps of `xytune reproduce --fair`,
//! [`crate::fair::FairDriver`]). The batches go to the tuning pool
//! ([`crate::tune_pool`]), so the page stays responsive. The scenario is never changed by
//! the comparison itself: a row's "Apply" makes its scenario one undoable step.

use std::sync::Arc;

use leptos::prelude::*;
use xytune_core::scenario::Scenario;
use xytune_core::tune::fair::{FairSpec, FairTable, Job, Phase, Row};
use xytune_core::tune::Evaluation;

use crate::fair::{fair_name, FairDriver, Next};
use crate::state::AppState;
use crate::tune_pool;
use crate::tuning::eta_s;
use crate::worker_client::now_ms;

/// Where the comparison is.
#[derive(Debug, Clone, PartialEq)]
pub enum FairStatus {
    /// None yet.
    Idle,
    /// Start was refused: why.
    Refused(String),
    /// Running.
    Running,
    /// Cancelled.
    Cancelled,
    /// An evaluation failed: why.
    Failed(String),
    /// Finished: the table, and the scenario it was run from.
    Done(Box<(FairTable, Scenario)>),
}

impl FairStatus {
    /// The `data-state` of the section.
    pub fn id(&self) -> &'static str {
        match self {
            FairStatus::Idle => "idle",
            FairStatus::Refused(_) => "refused",
            FairStatus::Running => "running",
            FairStatus::Cancelled => "cancelled",
            FairStatus::Failed(_) => "failed",
            FairStatus::Done(_) => "done",
        }
    }
}

/// How far the comparison is.
#[derive(Debug, Clone, PartialEq)]
pub struct FairProgress {
    /// Evaluations told.
    pub done: usize,
    /// In all.
    pub total: usize,
    /// What it is doing.
    pub phase: Phase,
    /// Seconds left at the rate so far.
    pub eta: Option<f64>,
    /// The best objective of the contender being tuned.
    pub best: Option<f64>,
}

impl Default for FairProgress {
    fn default() -> Self {
        FairProgress {
            done: 0,
            total: 0,
            phase: Phase::Done,
            eta: None,
            best: None,
        }
    }
}

/// The fair comparison's running state. `Copy`: signal handles only.
#[derive(Debug, Clone, Copy)]
pub struct FairSession {
    st: AppState,
    /// Where it is.
    pub status: RwSignal<FairStatus>,
    /// How far.
    pub progress: RwSignal<FairProgress>,
    /// Why the last "Apply" could not be made (whether a row is applied is read off the
    /// current scenario).
    pub apply_error: RwSignal<Option<String>>,
    driver: StoredValue<Option<FairDriver>>,
    base: StoredValue<Option<Scenario>>,
    lane: tune_pool::Lane,
    started: StoredValue<f64>,
}

impl FairSession {
    /// A session for the dashboard `st`.
    pub fn new(st: AppState) -> Self {
        FairSession {
            st,
            status: RwSignal::new(FairStatus::Idle),
            progress: RwSignal::new(FairProgress::default()),
            apply_error: RwSignal::new(None),
            driver: StoredValue::new(None),
            base: StoredValue::new(None),
            lane: tune_pool::Lane::default(),
            started: StoredValue::new(0.0),
        }
    }

    /// Whether it is running.
    pub fn running(&self) -> bool {
        self.status.with(|s| *s == FairStatus::Running)
    }

    /// Start the comparison of the current scenario under `spec` (or refuse, naming why).
    pub fn start(&self, spec: Result<FairSpec, String>) {
        if self.status.with_untracked(|s| *s == FairStatus::Running) {
            return;
        }
        let base = self.st.scenario.get_untracked();
        let (driver, jobs) = match spec.and_then(|spec| FairDriver::start(spec, &base)) {
            Ok(d) => d,
            Err(e) => {
                self.status.set(FairStatus::Refused(e));
                return;
            }
        };
        let ticket = self.lane.open();
        let (done, total) = driver.evaluations();
        let phase = driver.phase();
        self.driver.set_value(Some(driver));
        self.base.set_value(Some(base));
        self.started.set_value(now_ms());
        self.apply_error.set(None);
        self.progress.set(FairProgress {
            done,
            total,
            phase,
            ..FairProgress::default()
        });
        self.status.set(FairStatus::Running);
        self.send(ticket, jobs);
    }

    /// Stop the comparison on.
    pub fn cancel(&self) {
        if self.status.with_untracked(|s| *s != FairStatus::Running) {
            return;
        }
        self.stop();
        self.status.set(FairStatus::Cancelled);
    }

    fn stop(&self) {
        self.lane.close();
        self.driver.set_value(None);
    }

    fn send(&self, ticket: u64, jobs: Vec<Job>) {
        let Some(spec) = self
            .driver
            .with_value(|d| d.as_ref().map(|d| tune_pool::spec_json(d.spec())))
        else {
            return;
        };
        let spec: Arc<str> = spec;
        let me = *self;
        let jobs = jobs.into_iter().map(|j| (j.index, j.scenario));
        self.lane.submit(ticket, &spec, jobs, move |index, r| {
            me.receive(ticket, index, r)
        });
    }

    fn receive(&self, ticket: u64, index: usize, r: Result<Evaluation, String>) {
        let next = r.and_then(|e| {
            self.driver
                .try_update_value(|d| d.as_mut().map(|d| d.record(index, e)))
                .flatten()
                .unwrap_or_else(|| Err("the comparison is gone".into()))
        });
        match next {
            Err(e) => {
                self.stop();
                self.status.set(FairStatus::Failed(e));
            }
            Ok(next) => {
                self.show_progress();
                match next {
                    Next::Wait => {}
                    Next::Evaluate(jobs) => self.send(ticket, jobs),
                    Next::Done => self.finish(),
                }
            }
        }
    }

    fn show_progress(&self) {
        let elapsed = now_ms() - self.started.get_value();
        let progress = self.progress;
        self.driver.with_value(|d| {
            let Some(d) = d.as_ref() else { return };
            let (done, total) = d.evaluations();
            progress.set(FairProgress {
                done,
                total,
                phase: d.phase(),
                eta: eta_s(elapsed, done, total),
                best: d.history().last().map(|p| p.best),
            });
        });
    }

    fn finish(&self) {
        let table = self
            .driver
            .with_value(|d| d.as_ref().and_then(|d| d.outcome()));
        let base = self.base.get_value();
        self.stop();
        match table.zip(base) {
            Some(done) => self.status.set(FairStatus::Done(Box::new(done))),
            None => self.status.set(FairStatus::Failed(
                "the comparison ended without a table".into(),
            )),
        }
    }

    /// Row `row`'s scenario as "Apply" makes it current: named for what it is, the base's
    /// name with the row's label.
    pub fn row_scenario(&self, row: &Row) -> Scenario {
        let mut s = row.scenario.clone();
        let base = self
            .base
            .get_value()
            .map_or_else(|| s.name.clone(), |b| b.name);
        s.name = fair_name(&base, &row.label);
        s
    }

    /// Make row `id`'s scenario the current one, as one undoable step.
    pub fn apply(&self, id: &str) {
        let row = self.status.with_untracked(|s| match s {
            FairStatus::Done(t) => t.0.rows.iter().find(|r| r.id == id).cloned(),
            _ => None,
        });
        let Some(row) = row else { return };
        let error = self
            .st
            .apply_tuned(self.row_scenario(&row))
            .err()
            .map(|e| format!("{}: its scenario is invalid: {e}", row.label));
        self.apply_error.set(error);
    }
}
