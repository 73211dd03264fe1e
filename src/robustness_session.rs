//! The robustness study on the page: the runs of [`crate::robustness`]'s study go to the
//! tuning pool ([`crate::tune_pool`]) as evaluations of their scenarios, with progress,
//! Cancel and, when done, each controller's spread. The scenario is never changed by the
//! study itself: "Open" makes a controller's worst run the current scenario, one undoable
//! step.

use std::sync::Arc;

use leptos::prelude::*;
use xytune_core::scenario::Scenario;
use xytune_core::study::Study;
use xytune_core::tune::Evaluation;

use crate::robustness::{scoring_spec, RobustnessSettings, Sample};
use crate::state::AppState;
use crate::tune_pool;
use crate::tuning::eta_s;
use crate::worker_client::now_ms;

/// Where the study is.
#[derive(Debug, Clone, PartialEq)]
pub enum StudyStatus {
    /// None yet.
    Idle,
    /// Start was refused: why.
    Refused(String),
    /// Running.
    Running,
    /// Cancelled.
    Cancelled,
    /// Every run is in.
    Done,
}

impl StudyStatus {
    /// The `data-state` of the section.
    pub fn id(&self) -> &'static str {
        match self {
            StudyStatus::Idle => "idle",
            StudyStatus::Refused(_) => "refused",
            StudyStatus::Running => "running",
            StudyStatus::Cancelled => "cancelled",
            StudyStatus::Done => "done",
        }
    }
}

/// The study's running state. `Copy`: signal handles only.
#[derive(Debug, Clone, Copy)]
pub struct StudySession {
    st: AppState,
    /// What the panel sets (the dashboard's, part of the share link).
    pub settings: RwSignal<RobustnessSettings>,
    /// Where it is.
    pub status: RwSignal<StudyStatus>,
    /// The study run (or last run).
    pub study: RwSignal<Option<Arc<Study>>>,
    /// The results in so far.
    pub samples: RwSignal<Vec<Sample>>,
    /// Seconds left at the rate so far.
    pub eta: RwSignal<Option<f64>>,
    /// Why the last "Open" could not be made.
    pub open_error: RwSignal<Option<String>>,
    lane: tune_pool::Lane,
    started: StoredValue<f64>,
}

impl StudySession {
    /// A session for the dashboard `st`.
    pub fn new(st: AppState) -> Self {
        StudySession {
            st,
            settings: st.robustness,
            status: RwSignal::new(StudyStatus::Idle),
            study: RwSignal::new(None),
            samples: RwSignal::new(Vec::new()),
            eta: RwSignal::new(None),
            open_error: RwSignal::new(None),
            lane: tune_pool::Lane::default(),
            started: StoredValue::new(0.0),
        }
    }

    /// Whether it is running.
    pub fn running(&self) -> bool {
        self.status.with(|s| *s == StudyStatus::Running)
    }

    /// Runs in all, of the study on.
    pub fn total(&self) -> u64 {
        self.study.with(|s| s.as_ref().map_or(0, |s| s.runs()))
    }

    /// Start the study of the current scenario (or refuse, naming why).
    pub fn start(&self) {
        if self.running() {
            return;
        }
        let base = self.st.scenario.get_untracked();
        let made = self
            .settings
            .with_untracked(|t| t.study(&base))
            .and_then(|s| {
                let spec = scoring_spec(&s)?;
                Ok((s, spec))
            });
        let (study, spec) = match made {
            Ok(m) => m,
            Err(e) => {
                self.status.set(StudyStatus::Refused(e));
                return;
            }
        };
        let study = Arc::new(study);
        let ticket = self.lane.open();
        self.samples.set(Vec::new());
        self.eta.set(None);
        self.open_error.set(None);
        self.started.set_value(now_ms());
        self.study.set(Some(study.clone()));
        self.status.set(StudyStatus::Running);
        // Every run's scenario; one that cannot be built is a result now, not a job.
        let mut jobs = Vec::new();
        let mut unmade = Vec::new();
        for i in 0..study.runs() {
            match study.scenario_of(&study.run_id(i)) {
                Ok((s, _)) => jobs.push((i as usize, s)),
                Err(_) => unmade.push(Sample::of(&study, i, None)),
            }
        }
        self.samples.set(unmade);
        let spec = tune_pool::spec_json(&spec);
        let me = *self;
        self.lane
            .submit(ticket, &spec, jobs, move |index, r| me.receive(index, r));
        self.check_done();
    }

    /// Stop the study on (the runs in so far stay shown).
    pub fn cancel(&self) {
        if !self.running() {
            return;
        }
        self.lane.close();
        self.status.set(StudyStatus::Cancelled);
    }

    fn receive(&self, index: usize, r: Result<Evaluation, String>) {
        let Some(study) = self.study.get_untracked() else {
            return;
        };
        let m = r.ok().and_then(|e| e.runs.first().map(|r| r.metrics));
        self.samples
            .update(|v| v.push(Sample::of(&study, index as u64, m.as_ref())));
        let done = self.samples.with_untracked(Vec::len);
        let total = study.runs() as usize;
        self.eta
            .set(eta_s(now_ms() - self.started.get_value(), done, total));
        self.check_done();
    }

    fn check_done(&self) {
        let total = self.total() as usize;
        if self.running() && self.samples.with_untracked(Vec::len) >= total {
            self.lane.close();
            self.status.set(StudyStatus::Done);
        }
    }

    /// The scenario of run `run`, named for what it is.
    pub fn run_scenario(&self, run: u64) -> Option<Scenario> {
        let study = self.study.get_untracked()?;
        let id = study.run_id(run);
        let (mut s, values) = study.scenario_of(&id).ok()?;
        let what: Vec<String> = values
            .iter()
            .map(|(p, v)| {
                format!(
                    "{} ×{}",
                    p.trim_start_matches("plant.mismatch."),
                    crate::fields::format_sig(*v, 3)
                )
            })
            .collect();
        s.name = format!(
            "{} — worst of {} ({})",
            study.base.name,
            id.controller.id(),
            what.join(", ")
        );
        Some(s)
    }

    /// Make run `run`'s scenario the current one, as one undoable step.
    pub fn open(&self, run: u64) {
        let error = match self.run_scenario(run) {
            Some(s) => self.st.apply_tuned(s).err(),
            None => Some("the study is gone".into()),
        };
        self.open_error.set(error);
    }
}
