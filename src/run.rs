//! Finished runs: one simulation of a scenario with its indices (scored after the trace
//! arrives), the paper comparison of two controllers, and an imported run log.

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

use leptos::prelude::*;
use xytune_core::diagnostics::Diagnostics;
use xytune_core::health::Health;
use xytune_core::metrics::Metrics;
use xytune_core::nurbs::Nurbs;
use xytune_core::pid_terms::PidTerms;
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_core::sim::Trace;

use crate::bench_timing::{
    push_timing, METRICS_TIMINGS_GLOBAL, REUSED_GLOBAL, SIM_TIMINGS_GLOBAL, TRIP_GLOBALS,
};
use crate::worker_client::{self, Outcome, Scores};

/// One finished simulation with its indices.
#[derive(Debug)]
pub struct Run {
    /// The scenario that was run.
    pub scenario: Scenario,
    /// The samples.
    pub trace: Trace,
    /// Performance indices and controller diagnostics: `None` for the few ms between the
    /// run's trace and its scores (the worker scores a run while the page draws it).
    pub scores: ArcRwSignal<Option<Scored>>,
    /// The contour.
    pub curve: Nurbs,
    /// Whether the simulation worker computed it.
    pub in_worker: bool,
    /// PID+FF's P, I and D terms, replayed from the trace the first time they are drawn.
    pub pid: std::sync::OnceLock<Option<PidTerms>>,
}

/// What scoring a run gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Scored {
    /// Performance indices.
    pub metrics: Metrics,
    /// Controller diagnostics, when the worker could compute them.
    pub diagnostics: Option<Arc<Diagnostics>>,
    /// Whether the controller held together, when the worker could compute it.
    pub health: Option<Arc<Health>>,
    /// Each ILC trial's indices (empty without ILC); `metrics` are the last one's.
    pub trials: Arc<Vec<Metrics>>,
}

impl Run {
    /// The run's indices, once scored (tracked).
    pub fn metrics(&self) -> Option<Metrics> {
        self.scores.with(|s| s.as_ref().map(|s| s.metrics))
    }

    /// [`Run::metrics`], untracked.
    pub fn metrics_untracked(&self) -> Option<Metrics> {
        self.scores
            .with_untracked(|s| s.as_ref().map(|s| s.metrics))
    }

    /// The run's health, once scored (tracked).
    pub fn health(&self) -> Option<Arc<Health>> {
        self.scores
            .with(|s| s.as_ref().and_then(|s| s.health.clone()))
    }

    /// [`Run::health`], untracked.
    pub fn health_untracked(&self) -> Option<Arc<Health>> {
        self.scores
            .with_untracked(|s| s.as_ref().and_then(|s| s.health.clone()))
    }

    /// PID+FF's P, I and D terms (`None` for another controller), replayed from the trace on
    /// the first call: a few ms for a 10 s run, once.
    pub fn pid_terms(&self) -> Option<&PidTerms> {
        self.pid
            .get_or_init(|| PidTerms::of(&self.scenario, &self.trace).ok().flatten())
            .as_ref()
    }

    /// Each ILC trial's indices, once scored (tracked; empty without ILC).
    pub fn trials(&self) -> Arc<Vec<Metrics>> {
        self.scores
            .with(|s| s.as_ref().map(|s| s.trials.clone()))
            .unwrap_or_default()
    }

    /// The run's controller diagnostics, once scored (tracked).
    pub fn diagnostics(&self) -> Option<Arc<Diagnostics>> {
        self.scores
            .with(|s| s.as_ref().and_then(|s| s.diagnostics.clone()))
    }
}

/// Run `s` and score it, here and now.
pub fn simulate(s: &Scenario) -> Result<Run, String> {
    let (outcome, scores) = worker_client::compute(s)?;
    let run = run_of(s.clone(), Ok(outcome), ArcRwSignal::new(None))?;
    record_scores(&run.scores, Ok(scores))?;
    Ok(run)
}

/// The [`Run`] of `s` from a worker client's outcome, its scores to come in `scores`; records
/// its timings.
pub fn run_of(
    s: Scenario,
    outcome: Result<Outcome, String>,
    scores: ArcRwSignal<Option<Scored>>,
) -> Result<Run, String> {
    let o = outcome?;
    push_timing(SIM_TIMINGS_GLOBAL, o.sim_ms);
    push_timing(REUSED_GLOBAL, o.reused as f64);
    if o.in_worker {
        let t = o.trip;
        for (name, ms) in
            TRIP_GLOBALS
                .iter()
                .zip([t.to_worker, t.in_worker, t.from_worker, t.unpack])
        {
            push_timing(name, ms);
        }
    }
    let curve = s.contour.build().map_err(|e| format!("contour: {e}"))?;
    Ok(Run {
        scenario: s,
        trace: o.trace,
        scores,
        curve,
        in_worker: o.in_worker,
        pid: std::sync::OnceLock::new(),
    })
}

/// Put a run's arrived scores into its `cell`; records their timing.
pub fn record_scores(
    cell: &ArcRwSignal<Option<Scored>>,
    scores: Result<Scores, String>,
) -> Result<(), String> {
    let scores = scores?;
    push_timing(METRICS_TIMINGS_GLOBAL, scores.metrics_ms);
    cell.set(Some(Scored {
        metrics: scores.metrics,
        diagnostics: scores.diagnostics.map(Arc::new),
        health: scores.health.map(|h| Arc::new(*h)),
        trials: Arc::new(scores.trials),
    }));
    Ok(())
}

/// Run `s` through [`worker_client::request`] and hand the run to `done` once it is scored.
fn run_scored(s: Scenario, done: impl FnOnce(Result<Run, String>) + 'static) {
    type Done = Box<dyn FnOnce(Result<Run, String>)>;
    let done: Rc<RefCell<Option<Done>>> = Rc::new(RefCell::new(Some(Box::new(done))));
    let run: Rc<RefCell<Option<Run>>> = Rc::default();
    let cell = ArcRwSignal::new(None);
    let (done2, run2, cell2) = (done.clone(), run.clone(), cell.clone());
    worker_client::request(
        &s.clone(),
        move |o| match run_of(s, o, cell) {
            Ok(r) => *run.borrow_mut() = Some(r),
            Err(e) => {
                if let Some(d) = done.take() {
                    d(Err(e));
                }
            }
        },
        move |scores| {
            let result = record_scores(&cell2, scores).and_then(|()| {
                run2.take()
                    .ok_or_else(|| "a run's scores came without the run".to_string())
            });
            if let Some(d) = done2.take() {
                d(result);
            }
        },
    );
}

/// Run `s` in the worker and hand the scored run to `done` (a run beside the current one, such
/// as ILC's trial 0 to pin as the baseline).
pub fn run_and_score(s: Scenario, done: impl FnOnce(Result<Run, String>) + 'static) {
    run_scored(s, done);
}

/// A trace imported from a run-log CSV, shown over the plots.
#[derive(Debug)]
pub struct ImportedLog {
    /// File name.
    pub name: String,
    /// The samples.
    pub trace: Trace,
}

/// The paper's comparison on one scenario: conventional CMAC SMC versus DFCMACSMC.
#[derive(Debug)]
pub struct PaperComparison {
    /// The scenario both ran on (controller aside).
    pub scenario: Scenario,
    /// Conventional CMAC SMC.
    pub cmac: Arc<Run>,
    /// DFCMACSMC.
    pub dfc: Arc<Run>,
}

/// Run the paper comparison on `s` (both runs through [`worker_client::request`], one after the
/// other) and hand it to `done` once both are scored.
pub fn paper_comparison(
    s: &Scenario,
    done: impl FnOnce(Result<PaperComparison, String>) + 'static,
) {
    let scenario = s.clone();
    let sc = s.clone().with_controller(ControllerKind::CmacSmc);
    let sd = s.clone().with_controller(ControllerKind::Dfcmacsmc);
    run_scored(sc, move |r| match r {
        Ok(cmac) => run_scored(sd, move |r| {
            done(r.map(|dfc| PaperComparison {
                scenario,
                cmac: Arc::new(cmac),
                dfc: Arc::new(dfc),
            }))
        }),
        Err(e) => done(Err(e)),
    });
}
