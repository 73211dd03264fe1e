//! A tune on the page: the Tune panel's Start and Cancel. The page runs the ask/tell
//! tuner ([`Driver`]: cheap) and sends each generation's candidates to the tuning pool
//! ([`crate::tune_pool`]); the evaluations come back in any order and are told in
//! candidate order. A finished tune applies its best scenario as one step of the undo
//! history (if it beats the scenario as it was, and the scenario was not changed during
//! the tune); a cancelled or failed one leaves the scenario as it was.

use std::sync::Arc;

use leptos::prelude::*;
use xytune_core::scenario::Scenario;
use xytune_core::tune::Evaluation;

use crate::state::AppState;
use crate::tune_pool;
use crate::tuning::{eta_s, extend_curve, Driver, Job, Next, Outcome, TuneSettings};
use crate::worker_client::now_ms;

/// Where the tune is.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// No tune yet.
    Idle,
    /// Start was refused: why.
    Refused(String),
    /// Running.
    Running,
    /// Cancelled: the scenario is as it was.
    Cancelled,
    /// An evaluation failed: why (the scenario is as it was).
    Failed(String),
    /// Finished.
    Done(Box<Summary>),
}

impl Status {
    /// The `data-state` of the panel.
    pub fn id(&self) -> &'static str {
        match self {
            Status::Idle => "idle",
            Status::Refused(_) => "refused",
            Status::Running => "running",
            Status::Cancelled => "cancelled",
            Status::Failed(_) => "failed",
            Status::Done(_) => "done",
        }
    }
}

/// A finished tune.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The objectives before (the scenario tuned) and after (the best candidate).
    pub outcome: Outcome,
    /// The scenario tuned.
    pub base: Scenario,
    /// Whether the tuned scenario was applied.
    pub applied: bool,
}

/// How far the tune is.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProgressView {
    /// Evaluations told.
    pub done: usize,
    /// The budget.
    pub budget: usize,
    /// The best objective so far.
    pub best: Option<f64>,
    /// Seconds left at the rate so far.
    pub eta: Option<f64>,
    /// The best objective against evaluations, where it changes ([`extend_curve`]).
    pub curve: Vec<(f64, f64)>,
    /// Entries of the tuner's history in `curve`.
    pub seen: usize,
    /// Where the evaluations happen (`workers`, `starting`, `page`) and how many workers.
    pub place: (&'static str, usize),
}

/// The Tune panel's running state. `Copy`: signal handles only.
#[derive(Debug, Clone, Copy)]
pub struct TuneSession {
    st: AppState,
    /// The settings being edited.
    pub settings: RwSignal<TuneSettings>,
    /// Where the tune is.
    pub status: RwSignal<Status>,
    /// How far it is.
    pub progress: RwSignal<ProgressView>,
    driver: StoredValue<Option<Driver>>,
    lane: tune_pool::Lane,
    started: StoredValue<f64>,
    spec: StoredValue<Option<Arc<str>>>,
}

impl TuneSession {
    /// A session for the dashboard `st`.
    pub fn new(st: AppState) -> Self {
        TuneSession {
            st,
            settings: RwSignal::new(st.scenario.with_untracked(TuneSettings::new)),
            status: RwSignal::new(Status::Idle),
            progress: RwSignal::new(ProgressView::default()),
            driver: StoredValue::new(None),
            lane: tune_pool::Lane::default(),
            started: StoredValue::new(0.0),
            spec: StoredValue::new(None),
        }
    }

    /// Whether a tune is on.
    pub fn running(&self) -> bool {
        self.status.with(|s| *s == Status::Running)
    }

    /// Start a tune of the current scenario with the settings (refused with a message if
    /// they are bad, or a tune is on).
    pub fn start(&self) {
        if self.status.with_untracked(|s| *s == Status::Running) {
            return;
        }
        let base = self.st.scenario.get_untracked();
        let started = self
            .settings
            .with_untracked(|t| t.spec(&base))
            .and_then(Driver::start);
        let (driver, jobs) = match started {
            Ok(d) => d,
            Err(e) => {
                self.status.set(Status::Refused(e));
                return;
            }
        };
        let ticket = self.lane.open();
        let spec = tune_pool::spec_json(driver.spec());
        let (_, budget) = driver.evaluations();
        self.driver.set_value(Some(driver));
        self.spec.set_value(Some(spec));
        self.started.set_value(now_ms());
        self.progress.set(ProgressView {
            budget,
            place: (tune_pool::mode(), tune_pool::workers_ready()),
            ..ProgressView::default()
        });
        self.status.set(Status::Running);
        self.send(ticket, jobs);
    }

    /// Cancel the tune on: the scenario stays as it was.
    pub fn cancel(&self) {
        if self.status.with_untracked(|s| *s != Status::Running) {
            return;
        }
        self.stop();
        self.status.set(Status::Cancelled);
    }

    fn stop(&self) {
        self.lane.close();
        self.driver.set_value(None);
        self.spec.set_value(None);
    }

    fn send(&self, ticket: u64, jobs: Vec<Job>) {
        let Some(spec) = self.spec.get_value() else {
            return;
        };
        let me = *self;
        let jobs = jobs.into_iter().map(|j| (j.index, j.scenario));
        self.lane.submit(ticket, &spec, jobs, move |index, r| {
            me.receive(ticket, index, r)
        });
    }

    /// Evaluation `index` of tune `ticket` came back (the lane drops those of a closed run).
    fn receive(&self, ticket: u64, index: usize, r: Result<Evaluation, String>) {
        let next = match r {
            Ok(e) => self
                .driver
                .try_update_value(|d| d.as_mut().map(|d| d.record(index, e.objective)))
                .flatten()
                .unwrap_or_else(|| Err("the tune is gone".into())),
            Err(e) => Err(e),
        };
        match next {
            Err(e) => {
                self.stop();
                self.status.set(Status::Failed(e));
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
        let place = (tune_pool::mode(), tune_pool::workers_ready());
        let progress = self.progress;
        self.driver.with_value(|d| {
            let Some(d) = d.as_ref() else { return };
            let (done, budget) = d.evaluations();
            let history = d.history();
            progress.update(|v| {
                let seen = v.seen.min(history.len());
                extend_curve(&mut v.curve, &history[seen..]);
                v.seen = history.len();
                v.done = done;
                v.budget = budget;
                v.best = d.best().map(|b| b.objective);
                v.eta = eta_s(elapsed, done, budget);
                v.place = place;
            });
        });
    }

    fn finish(&self) {
        let done = self.driver.with_value(|d| {
            d.as_ref()
                .and_then(|d| d.outcome().map(|o| (o, d.spec().base.clone())))
        });
        self.stop();
        let Some((outcome, base)) = done else {
            self.status
                .set(Status::Failed("the tune ended without a result".into()));
            return;
        };
        // Applied only onto the scenario it was tuned from: an edit made during the tune
        // is not overwritten (the panel offers to apply it anyway).
        let unchanged = self.st.scenario.with_untracked(|s| *s == base);
        let applied = match &outcome.tuned {
            Some(tuned) if unchanged => self.apply(tuned.clone()),
            _ => false,
        };
        self.status.set(Status::Done(Box::new(Summary {
            outcome,
            base,
            applied,
        })));
    }

    fn apply(&self, tuned: Scenario) -> bool {
        match self.st.apply_tuned(tuned) {
            Ok(()) => true,
            Err(e) => {
                self.status.set(Status::Failed(format!(
                    "the tuned scenario is invalid: {e}"
                )));
                false
            }
        }
    }

    /// Apply the finished tune's scenario now (after the scenario changed during the tune).
    pub fn apply_anyway(&self) {
        let Status::Done(mut summary) = self.status.get_untracked() else {
            return;
        };
        let Some(tuned) = summary.outcome.tuned.clone() else {
            return;
        };
        if self.apply(tuned) {
            summary.applied = true;
            self.status.set(Status::Done(summary));
        }
    }
}
