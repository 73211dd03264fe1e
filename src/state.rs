//! The dashboard's state: one `Scenario` signal is the single source of truth; the run
//! (trace, then metrics) follows it, computed off the main thread by [`crate::worker_client`] with
//! edits that arrive during a run coalesced into one next run; editors go through [`AppState::edit`],
//! which validates and never replaces the last good scenario with a bad one. Effects push
//! the scenario outward only: to `localStorage` at once and, debounced, to the URL.

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;
use std::time::Duration;

use leptos::prelude::*;
use wasm_bindgen::JsCast as _;
use wasm_bindgen::JsValue;
use xytune_core::metrics::Metrics;
use xytune_core::nurbs::{ContourPreset, Nurbs};
use xytune_core::presets;
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_core::sim::Trace;

use crate::history::{Change, History, Step};
use crate::plots::transform::{TimeWindow, View};
use crate::scenario_parse;
use crate::url;
use crate::worker_client::{self, Outcome, Scores};

/// `localStorage` key of the working scenario (JSON).
pub const STORAGE_KEY: &str = "xytune.scenario.v1";
/// `localStorage` key of the explicit theme choice.
pub const THEME_KEY: &str = "xytune.theme";
/// `sessionStorage` key of the undo history: saved when the page is hidden (a reload, say),
/// restored when the tab opens the page again on the same scenario.
pub const HISTORY_KEY: &str = "xytune.history.v1";
/// Global array of the last edit-to-redraw durations, ms.
pub const TIMINGS_GLOBAL: &str = "__xytuneTimings";
/// Global array of the last simulation durations, ms.
pub const SIM_TIMINGS_GLOBAL: &str = "__xytuneSimTimings";
/// Global array of the last metrics durations, ms.
pub const METRICS_TIMINGS_GLOBAL: &str = "__xytuneMetricsTimings";
/// Global array of the last edit-to-metrics-shown durations (the metrics follow the
/// plots: the worker scores a run while the page draws it), ms.
pub const SCORED_TIMINGS_GLOBAL: &str = "__xytuneScoredTimings";
/// Global array of how many periods each of the last runs took unchanged from the run
/// before it (`xytune_core::rerun`).
pub const REUSED_GLOBAL: &str = "__xytuneReusedPeriods";
/// Global array of the last redraw durations (from a run handed to the plots to their last
/// draw, on the main thread), ms.
pub const DRAW_TIMINGS_GLOBAL: &str = "__xytuneDrawTimings";
/// How long a run may take before the page says that it is updating.
pub const SLOW_RUN: Duration = Duration::from_millis(250);
/// Edit to the end of the frame that shows its redraw, ms.
pub const PAINT_TIMINGS_GLOBAL: &str = "__xytunePaintTimings";
/// Where a run in the worker spent its time ([`worker_client::Trip`]: to the worker, in it, back,
/// unpacking), ms, in four global arrays.
pub const TRIP_GLOBALS: [&str; 4] = [
    "__xytuneToWorkerTimings",
    "__xytuneInWorkerTimings",
    "__xytuneFromWorkerTimings",
    "__xytuneUnpackTimings",
];
/// How many durations the globals keep.
pub const MAX_TIMINGS: u32 = 500;
/// Delay of the URL write after the last edit.
pub const URL_DEBOUNCE: Duration = Duration::from_millis(250);

/// Where a message of the error banner comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoticeKind {
    /// A shared link could not be opened.
    Link,
    /// An edit was refused.
    Edit,
    /// A file could not be imported.
    Import,
    /// The saved scenario could not be restored.
    Storage,
}

/// A message for the error banner.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    /// Its origin.
    pub kind: NoticeKind,
    /// What happened and what the page did about it.
    pub text: String,
}

/// Light or dark.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Theme {
    /// Dark text on light backgrounds.
    Light,
    /// Light text on dark backgrounds.
    Dark,
}

impl Theme {
    /// The `data-theme` value.
    pub fn id(self) -> &'static str {
        match self {
            Theme::Light => "light",
            Theme::Dark => "dark",
        }
    }
}

/// The scenario the page opens with and what to tell the user about it.
#[derive(Debug, Clone, PartialEq)]
pub struct Startup {
    /// The scenario to show.
    pub scenario: Scenario,
    /// A message for the banner, if a link or the saved state was rejected.
    pub notice: Option<Notice>,
}

/// The scenario of a first visit and of "reset": the reproduction preset.
pub fn default_scenario() -> Scenario {
    presets::reproduction()
}

/// Decide the opening scenario: a valid link wins, then the saved scenario, then the
/// default. A rejected link or saved scenario is explained, naming the problem.
pub fn resolve_startup(link_token: Option<&str>, stored_json: Option<&str>) -> Startup {
    let (fallback, fallback_name, stored_err) =
        match stored_json.map(scenario_parse::parse_scenario) {
            Some(Ok(s)) => (s, "your last saved scenario", None),
            Some(Err(e)) => (default_scenario(), "the default scenario", Some(e)),
            None => (default_scenario(), "the default scenario", None),
        };
    match link_token {
        Some(tok) => match scenario_parse::parse_scenario(tok) {
            Ok(scenario) => Startup {
                scenario,
                notice: None,
            },
            Err(e) => Startup {
                scenario: fallback,
                notice: Some(Notice {
                    kind: NoticeKind::Link,
                    text: format!(
                        "The shared link could not be opened: {e}. Showing {fallback_name} instead."
                    ),
                }),
            },
        },
        None => Startup {
            scenario: fallback,
            notice: stored_err.map(|e| Notice {
                kind: NoticeKind::Storage,
                text: format!(
                    "The saved scenario could not be restored: {e}. Showing the default scenario."
                ),
            }),
        },
    }
}

/// One finished simulation with its indices.
#[derive(Debug)]
pub struct Run {
    /// The scenario that was run.
    pub scenario: Scenario,
    /// The samples.
    pub trace: Trace,
    /// Performance indices: `None` for the few ms between the run's trace and its scores
    /// (the worker scores a run while the page draws it).
    pub scores: ArcRwSignal<Option<Metrics>>,
    /// The contour.
    pub curve: Nurbs,
    /// Whether the simulation worker computed it.
    pub in_worker: bool,
}

impl Run {
    /// The run's indices, once scored (tracked).
    pub fn metrics(&self) -> Option<Metrics> {
        self.scores.get()
    }

    /// [`Run::metrics`], untracked.
    pub fn metrics_untracked(&self) -> Option<Metrics> {
        self.scores.get_untracked()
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
    scores: ArcRwSignal<Option<Metrics>>,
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
    })
}

/// Put a run's arrived scores into its `cell`; records their timing.
fn record_scores(
    cell: &ArcRwSignal<Option<Metrics>>,
    scores: Result<Scores, String>,
) -> Result<(), String> {
    let scores = scores?;
    push_timing(METRICS_TIMINGS_GLOBAL, scores.metrics_ms);
    cell.set(Some(scores.metrics));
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

/// Improvement of `new` over `base` in percent (positive = `new` is lower, i.e. better).
pub fn improvement(base: f64, new: f64) -> Option<f64> {
    (base.abs() > f64::MIN_POSITIVE && base.is_finite() && new.is_finite())
        .then(|| (base - new) / base * 100.0)
}

/// The preset whose contour `s` uses, if it is unedited.
pub fn preset_of(s: &Scenario) -> Option<ContourPreset> {
    ContourPreset::ALL
        .into_iter()
        .find(|p| p.spec() == s.contour)
}

/// `performance.now()` in ms (0 where there is none).
pub fn now_ms() -> f64 {
    worker_client::now_ms()
}

/// Append `ms` to the global array `name` (created on first use), keeping the last
/// [`MAX_TIMINGS`].
pub fn push_timing(name: &str, ms: f64) {
    let Some(w) = web_sys::window() else { return };
    let key = JsValue::from_str(name);
    let arr = match js_sys::Reflect::get(&w, &key)
        .ok()
        .and_then(|v| v.dyn_into::<js_sys::Array>().ok())
    {
        Some(a) => a,
        None => {
            let a = js_sys::Array::new();
            let _ = js_sys::Reflect::set(&w, &key, &a);
            a
        }
    };
    arr.push(&JsValue::from_f64(ms));
    while arr.length() > MAX_TIMINGS {
        arr.shift();
    }
}

/// Make sure the timing globals exist (empty) so a benchmark can read them at once.
pub fn init_timing_globals() {
    let Some(w) = web_sys::window() else { return };
    for name in [
        TIMINGS_GLOBAL,
        SIM_TIMINGS_GLOBAL,
        METRICS_TIMINGS_GLOBAL,
        SCORED_TIMINGS_GLOBAL,
        REUSED_GLOBAL,
        DRAW_TIMINGS_GLOBAL,
        PAINT_TIMINGS_GLOBAL,
    ] {
        let key = JsValue::from_str(name);
        let exists = js_sys::Reflect::get(&w, &key)
            .map(|v| v.is_instance_of::<js_sys::Array>())
            .unwrap_or(false);
        if !exists {
            let _ = js_sys::Reflect::set(&w, &key, &js_sys::Array::new());
        }
    }
}

/// Edit-to-redraw timing: an edit marks its start and the run it asks for; every canvas
/// draw marks its end; once a run that includes the edit is shown, the duration from the
/// edit to the last draw that run caused goes to `window.__xytuneTimings`.
#[derive(Debug, Clone, Copy)]
pub struct RedrawTimer {
    /// Start time and run generation of the oldest edit not yet redrawn.
    pending: StoredValue<Option<(f64, u64)>>,
    /// The same for the oldest edit whose metrics are not shown yet.
    pending_scores: StoredValue<Option<(f64, u64)>>,
    last_draw: StoredValue<f64>,
    /// When the last run was handed to the plots.
    shown_at: StoredValue<f64>,
    /// `timeStamp` of the last input event (pointer, key, field, wheel, drop) seen.
    input_at: StoredValue<f64>,
}

/// Input events whose `timeStamp` starts an edit's clock.
const INPUT_EVENTS: [&str; 8] = [
    "pointerdown",
    "pointermove",
    "keydown",
    "input",
    "change",
    "click",
    "wheel",
    "drop",
];

impl RedrawTimer {
    fn new() -> Self {
        RedrawTimer {
            pending: StoredValue::new(None),
            pending_scores: StoredValue::new(None),
            last_draw: StoredValue::new(0.0),
            shown_at: StoredValue::new(0.0),
            input_at: StoredValue::new(f64::NEG_INFINITY),
        }
    }

    /// Note every input event's time stamp (in the capture phase, before any handler of
    /// the page has run), so that an edit is timed from the event that caused it.
    fn listen_for_input(&self) {
        let Some(w) = web_sys::window() else { return };
        let this = *self;
        let note = wasm_bindgen::closure::Closure::<dyn FnMut(web_sys::Event)>::new(
            move |ev: web_sys::Event| {
                this.input_at.try_set_value(ev.time_stamp());
            },
        );
        for name in INPUT_EVENTS {
            let _ = w.add_event_listener_with_callback_and_bool(
                name,
                note.as_ref().unchecked_ref(),
                true,
            );
        }
        note.forget();
    }

    /// When the edit being committed now began: the input event being handled (if one
    /// is, within the last second), else now.
    fn edit_start(&self) -> f64 {
        let now = now_ms();
        match self.input_at.try_get_value() {
            Some(at) if at <= now && now - at < 1000.0 => at,
            _ => now,
        }
    }

    /// An edit at `t0` (ms) asked for run `generation`.
    pub fn mark_edit(&self, t0: f64, generation: u64) {
        for pending in [self.pending, self.pending_scores] {
            if pending.try_get_value() == Some(None) {
                pending.try_set_value(Some((t0, generation)));
            }
        }
    }

    /// The scores of run `generation` have just been handed to the metrics panel.
    pub fn mark_scored(&self, generation: u64) {
        let Some(Some((t0, g))) = self.pending_scores.try_get_value() else {
            return;
        };
        if g <= generation {
            self.pending_scores.try_set_value(None);
            // After the effects (microtasks) that write the new values.
            set_timeout(
                move || push_timing(SCORED_TIMINGS_GLOBAL, now_ms() - t0),
                Duration::ZERO,
            );
        }
    }

    /// Run `generation` has just been handed to the plots.
    pub fn mark_shown(&self, generation: u64) {
        self.shown_at.try_set_value(now_ms());
        let this = *self;
        // Effects run as microtasks, so a zero timeout runs after the whole redraw.
        set_timeout(move || this.flush(generation), Duration::ZERO);
    }

    /// A canvas has just been drawn.
    pub fn mark_drawn(&self) {
        self.last_draw.try_set_value(now_ms());
    }

    fn flush(&self, shown: u64) {
        let Some(Some((t0, generation))) = self.pending.try_get_value() else {
            return;
        };
        let Some(end) = self.last_draw.try_get_value() else {
            return;
        };
        if generation <= shown && end >= t0 {
            push_timing(TIMINGS_GLOBAL, end - t0);
            if let Some(at) = self.shown_at.try_get_value() {
                push_timing(DRAW_TIMINGS_GLOBAL, (end - at).max(0.0));
            }
            self.pending.try_set_value(None);
            // The frame with the new plots: the browser paints (and, without a GPU,
            // rasterises the canvases) after the next animation-frame callbacks, so a
            // task queued from one runs once that frame is produced.
            request_animation_frame(move || {
                set_timeout(
                    move || push_timing(PAINT_TIMINGS_GLOBAL, now_ms() - t0),
                    Duration::ZERO,
                );
            });
        }
    }
}

/// The runs of the scenario: the newest asked for, whether one is on, and the one waiting.
#[derive(Debug, Default)]
struct RunQueue {
    latest: u64,
    in_flight: bool,
    waiting: Option<(u64, Scenario)>,
    /// The generation of the run shown while its scores are still to come.
    unscored: Option<u64>,
}

/// Everything the components share. `Copy`: it holds only signal handles.
#[derive(Debug, Clone, Copy)]
pub struct AppState {
    /// The working scenario: always valid.
    pub scenario: RwSignal<Scenario>,
    /// The contour of the scenario.
    pub curve: Memo<Nurbs>,
    /// The latest run shown: of the scenario, or of an earlier one while [`AppState::running`].
    pub run: RwSignal<Result<Arc<Run>, String>>,
    /// The indices to show: the run shown's, or for the few ms between its trace and its
    /// scores, those shown before (so that they do not blink on every drag step); `None`
    /// when the run failed.
    pub metrics: Memo<Option<Metrics>>,
    /// Whether the scenario has changed since the run shown was asked for (a run is on),
    /// or the run shown is not scored yet.
    pub running: RwSignal<bool>,
    /// Whether the run on has taken longer than [`SLOW_RUN`]: only then does the page say
    /// so, so a quick run changes nothing on screen until its plots are drawn.
    pub slow: RwSignal<bool>,
    /// Counts the times a run started with none on (tells a stale [`SLOW_RUN`] timer apart).
    episode: StoredValue<u64>,
    /// Runs asked for, on, and waiting.
    queue: StoredValue<RunQueue>,
    /// The error banner.
    pub notice: RwSignal<Option<Notice>>,
    /// A short status line (clamped values, copied links): polite, not an error.
    pub status: RwSignal<Option<String>>,
    /// The pinned baseline run.
    pub baseline: RwSignal<Option<Arc<Run>>>,
    /// An imported run log.
    pub imported: RwSignal<Option<Arc<ImportedLog>>>,
    /// The last paper comparison.
    pub comparison: RwSignal<Option<Arc<PaperComparison>>>,
    /// Visible time window of the time plots (`None` = the whole run).
    pub time_view: RwSignal<Option<TimeWindow>>,
    /// Time cursor, s.
    pub cursor: RwSignal<Option<f64>>,
    /// Selected control point.
    pub selected_point: RwSignal<Option<usize>>,
    /// Contour view ranges frozen while a point is dragged (cm).
    pub frozen_view: RwSignal<Option<View>>,
    /// The contour plot's zoom: the view ranges the user chose (cm; `None` = fit the
    /// contour). A view setting, not part of the scenario: a new scenario fits again.
    pub contour_view: RwSignal<Option<View>>,
    /// Tracking-error exaggeration of the actual path on the contour plot.
    pub exaggeration: RwSignal<f64>,
    /// Explicit theme choice (`None` = follow the system).
    pub theme_choice: RwSignal<Option<Theme>>,
    /// Whether the system prefers dark.
    pub system_dark: RwSignal<bool>,
    /// The theme in effect.
    pub theme: Memo<Theme>,
    /// Bumped when the window is resized (canvases redraw).
    pub layout_tick: RwSignal<u32>,
    /// The share token of the scenario as last written to the URL.
    pub share_token: RwSignal<String>,
    /// Edit-to-redraw timing.
    pub timer: RedrawTimer,
    /// Undo and redo of scenario changes.
    pub history: RwSignal<History>,
}

impl AppState {
    /// Signals and memos for `startup` (no effects; see [`AppState::install_effects`]).
    pub fn new(startup: Startup) -> Self {
        let token = startup.scenario.to_token();
        let scenario = RwSignal::new(startup.scenario);
        let curve = Memo::new(move |_| {
            scenario.with(|s| {
                s.contour
                    .build()
                    .unwrap_or_else(|_| ContourPreset::Circle.curve())
            })
        });
        // The first run happens here, so the page never shows a scenario without its run.
        let run = RwSignal::new(scenario.with_untracked(|s| simulate(s).map(Arc::new)));
        let metrics = Memo::new(move |prev: Option<&Option<Metrics>>| {
            run.with(|r| match r {
                Ok(run) => run.metrics().or_else(|| prev.copied().flatten()),
                Err(_) => None,
            })
        });
        let theme_choice = RwSignal::new(None);
        let system_dark = RwSignal::new(false);
        let theme = Memo::new(move |_| {
            theme_choice.get().unwrap_or(if system_dark.get() {
                Theme::Dark
            } else {
                Theme::Light
            })
        });
        AppState {
            scenario,
            curve,
            run,
            metrics,
            running: RwSignal::new(false),
            slow: RwSignal::new(false),
            episode: StoredValue::new(0),
            queue: StoredValue::new(RunQueue::default()),
            notice: RwSignal::new(startup.notice),
            status: RwSignal::new(None),
            baseline: RwSignal::new(None),
            imported: RwSignal::new(None),
            comparison: RwSignal::new(None),
            time_view: RwSignal::new(None),
            cursor: RwSignal::new(None),
            selected_point: RwSignal::new(None),
            frozen_view: RwSignal::new(None),
            contour_view: RwSignal::new(None),
            exaggeration: RwSignal::new(1.0),
            theme_choice,
            system_dark,
            theme,
            layout_tick: RwSignal::new(0),
            share_token: RwSignal::new(token),
            timer: RedrawTimer::new(),
            history: RwSignal::new(History::default()),
        }
    }

    /// Apply `change` to a copy of the scenario; if it succeeds and the result validates,
    /// it becomes the scenario. Otherwise the banner says why and nothing changes.
    pub fn edit(&self, change: impl FnOnce(&mut Scenario) -> Result<(), String>) -> bool {
        let mut next = self.scenario.get_untracked();
        if let Err(msg) = change(&mut next) {
            self.report(
                NoticeKind::Edit,
                format!("{msg}. The edit was not applied."),
            );
            return false;
        }
        match next.validate() {
            Ok(()) => {
                self.commit(next, Some(Change::Edit));
                true
            }
            Err(e) => {
                self.report(
                    NoticeKind::Edit,
                    format!("{e}. The edit was not applied; the last good scenario is kept."),
                );
                false
            }
        }
    }

    /// Edit the contour through one of the `Nurbs` editing methods (knots stay valid).
    pub fn edit_curve(
        &self,
        change: impl FnOnce(&Nurbs) -> Result<Nurbs, xytune_core::nurbs::NurbsError>,
    ) -> bool {
        self.edit(|s| {
            let curve = s.contour.build().map_err(|e| format!("contour: {e}"))?;
            let next = change(&curve).map_err(|e| format!("contour: {e}"))?;
            s.contour = next.to_spec();
            Ok(())
        })
    }

    /// Replace the whole scenario (preset, reset, import, link), if it validates.
    pub fn replace(&self, next: Scenario) -> Result<(), String> {
        next.validate().map_err(|e| e.to_string())?;
        self.selected_point.set(None);
        self.frozen_view.set(None);
        self.contour_view.set(None);
        self.commit(next, Some(Change::Replacement));
        Ok(())
    }

    /// Go back one step of [`AppState::history`]; false when there is none, or while a
    /// point is dragged (the drag's next move would make a new step at once).
    pub fn undo(&self) -> bool {
        self.step(Step::Undo)
    }

    /// Redo the step undone last; false when there is none, or while a point is dragged.
    pub fn redo(&self) -> bool {
        self.step(Step::Redo)
    }

    /// Take one step through the history (see [`AppState::undo`], [`AppState::redo`]).
    pub fn step(&self, step: Step) -> bool {
        if self.frozen_view.get_untracked().is_some() {
            return false;
        }
        let current = self.scenario.get_untracked();
        let to = self
            .history
            .try_update(|h| h.step(step, &current))
            .flatten();
        self.restore(to, step.done())
    }

    /// Make `s` (from the history: it was valid) the scenario, without recording it.
    fn restore(&self, s: Option<Scenario>, done: &str) -> bool {
        let Some(s) = s else {
            return false;
        };
        let points = s.contour.points.len();
        if self
            .selected_point
            .get_untracked()
            .is_some_and(|i| i >= points)
        {
            self.selected_point.set(None);
        }
        self.say(format!("{done}: {}.", s.name));
        self.commit(s, None);
        true
    }

    /// Every change from now until [`AppState::end_gesture`] is one step of the history.
    pub fn begin_gesture(&self) {
        self.history.update_untracked(History::begin_gesture);
    }

    /// See [`AppState::begin_gesture`].
    pub fn end_gesture(&self) {
        self.history.update_untracked(History::end_gesture);
    }

    /// Make `next` the scenario and run it, recording the change in the history as
    /// `record` (`None` for undo and redo themselves).
    fn commit(&self, next: Scenario, record: Option<Change>) {
        if self
            .notice
            .with_untracked(|n| n.as_ref().is_some_and(|n| n.kind == NoticeKind::Edit))
        {
            self.notice.set(None);
        }
        if self.scenario.with_untracked(|s| *s == next) {
            return;
        }
        if let Some(change) = record {
            let now = now_ms();
            self.scenario.with_untracked(|before| {
                self.history
                    .update(|h| h.record(before, &next, now, change));
            });
        }
        let t0 = self.timer.edit_start();
        let generation = self.queue.with_value(|q| q.latest) + 1;
        self.timer.mark_edit(t0, generation);
        self.scenario.set(next.clone());
        self.start_run(generation, next);
    }

    /// Ask for run `generation` of `s`: now if none is on, else once the one on is done
    /// (replacing any run still waiting: only the newest scenario matters).
    fn start_run(&self, generation: u64, s: Scenario) {
        let busy = self.queue.try_update_value(|q| {
            q.latest = generation;
            if q.in_flight {
                q.waiting = Some((generation, s.clone()));
            }
            q.in_flight
        });
        if !self.running.get_untracked() {
            self.running.set(true);
            let episode = self.episode.try_update_value(|e| {
                *e += 1;
                *e
            });
            let st = *self;
            set_timeout(
                move || {
                    if st.running.try_get_untracked() == Some(true)
                        && st.episode.try_get_value() == episode
                    {
                        st.slow.set(true);
                    }
                },
                SLOW_RUN,
            );
        }
        if busy == Some(false) {
            self.send_run(generation, s);
        }
    }

    fn send_run(&self, generation: u64, s: Scenario) {
        self.queue.update_value(|q| q.in_flight = true);
        let st = *self;
        let cell = ArcRwSignal::new(None);
        let scores = cell.clone();
        worker_client::request(
            &s.clone(),
            move |outcome| st.finish_run(generation, run_of(s, outcome, cell)),
            move |r| st.finish_scores(generation, record_scores(&scores, r)),
        );
    }

    fn finish_run(&self, generation: u64, run: Result<Run, String>) {
        let scored = run
            .as_ref()
            .map_or(true, |r| r.metrics_untracked().is_some());
        let Some(next) = self.queue.try_update_value(|q| {
            q.in_flight = false;
            q.unscored = (!scored).then_some(generation);
            q.waiting.take()
        }) else {
            return; // the app is gone
        };
        // An older run is still shown while a newer one is on: the plots follow a drag.
        self.run.set(run.map(Arc::new));
        self.timer.mark_shown(generation);
        match next {
            Some((g, s)) => self.send_run(g, s),
            None if scored => self.idle(),
            None => {} // idle once scored
        }
    }

    /// The scores of run `generation` came (and are in its run) or could not be read.
    fn finish_scores(&self, generation: u64, scored: Result<(), String>) {
        self.timer.mark_scored(generation);
        let Some((shown, idle)) = self.queue.try_update_value(|q| {
            let shown = q.unscored == Some(generation);
            if shown {
                q.unscored = None;
            }
            (shown, shown && !q.in_flight)
        }) else {
            return; // the app is gone
        };
        if let Err(e) = scored {
            // A run without its indices is not shown as if it had the last ones.
            if shown {
                self.run.set(Err(format!("the run has no metrics: {e}")));
            }
            self.report(NoticeKind::Edit, format!("The run has no metrics: {e}."));
        }
        if idle {
            self.idle();
        }
    }

    /// No run on and the one shown scored.
    fn idle(&self) {
        self.running.set(false);
        if self.slow.get_untracked() {
            self.slow.set(false);
        }
    }

    /// Show `text` in the error banner.
    pub fn report(&self, kind: NoticeKind, text: String) {
        self.notice.set(Some(Notice { kind, text }));
    }

    /// Restore the undo history that a reload of this tab kept ([`AppState::keep_history`]),
    /// if it leads to the scenario the page opened with (not after opening a link, say).
    /// A broken one is dropped, and the banner says so unless it already has a message.
    fn restore_history(&self) {
        let Some(store) = session_storage() else {
            return;
        };
        let Some(text) = store.get_item(HISTORY_KEY).ok().flatten() else {
            return;
        };
        let _ = store.remove_item(HISTORY_KEY);
        match self.scenario.with_untracked(|s| History::restore(&text, s)) {
            Ok(Some(h)) => self.history.set(h),
            Ok(None) => {}
            Err(e) => {
                if self.notice.get_untracked().is_none() {
                    self.report(
                        NoticeKind::Storage,
                        format!("The undo history could not be restored: {e}. Undo starts afresh."),
                    );
                }
            }
        }
    }

    /// Keep the undo history in this tab's `sessionStorage` for a reload.
    fn keep_history(&self) {
        let Some(store) = session_storage() else {
            return;
        };
        let text = self.history.with_untracked(|h| {
            (h.can_undo() || h.can_redo()).then(|| self.scenario.with_untracked(|s| h.to_json(s)))
        });
        let Some(text) = text else {
            let _ = store.remove_item(HISTORY_KEY);
            return;
        };
        if let Err(e) = store.set_item(HISTORY_KEY, &text) {
            leptos::logging::warn!("could not keep the undo history for a reload: {e:?}");
        }
    }

    /// Show a non-error status line.
    pub fn say(&self, text: String) {
        self.status.set(Some(text));
    }

    /// Load a scenario from a share token or JSON text (link or file); on failure the
    /// banner explains and the current scenario stays.
    pub fn load_text(&self, input: &str, kind: NoticeKind, what: &str) -> bool {
        match scenario_parse::parse_scenario(input).and_then(|s| self.replace(s)) {
            Ok(()) => {
                if self
                    .notice
                    .with_untracked(|n| n.as_ref().is_some_and(|n| n.kind == kind))
                {
                    self.notice.set(None);
                }
                true
            }
            Err(e) => {
                self.report(
                    kind,
                    format!("{what} could not be opened: {e}. The current scenario is kept."),
                );
                false
            }
        }
    }

    /// Pin the current run as the baseline.
    pub fn pin_baseline(&self) {
        if let Ok(run) = self.run.get_untracked() {
            self.baseline.set(Some(run));
        }
    }

    /// The whole-run time window of the current trace.
    pub fn full_window(&self) -> TimeWindow {
        self.run.with_untracked(|r| match r {
            Ok(run) if run.trace.len() > 1 => TimeWindow::new(
                run.trace.t.first().copied().unwrap_or(0.0),
                run.trace.t.last().copied().unwrap_or(1.0),
            ),
            _ => TimeWindow::new(0.0, 1.0),
        })
    }

    /// The visible time window (the whole run unless zoomed).
    pub fn window(&self) -> TimeWindow {
        let full = self.full_window();
        self.time_view.get().map(|w| w.within(full)).unwrap_or(full)
    }

    /// Effects that push state outward: storage, URL, theme; and the window listeners.
    pub fn install_effects(&self) {
        let st = *self;
        init_timing_globals();
        st.timer.listen_for_input();
        worker_client::start();

        // Saved at once on every change: nothing is lost on reload.
        Effect::new(move |_| {
            st.scenario.with(save_stored);
        });
        // The undo history, kept across a reload of the tab.
        st.restore_history();
        let hide = window_event_listener(leptos::ev::pagehide, move |_| st.keep_history());

        // The URL fragment, debounced so typing or dragging does not flood replaceState.
        let mut write_url = debounce(URL_DEBOUNCE, move |()| {
            let token = st.scenario.with_untracked(Scenario::to_token);
            url::write_token(&token);
            st.share_token.set(token);
        });
        Effect::new(move |prev: Option<()>| {
            st.scenario.track();
            if prev.is_none() {
                // Opening the page writes the fragment at once.
                let token = st.scenario.with_untracked(Scenario::to_token);
                url::write_token(&token);
                st.share_token.set(token);
            } else {
                write_url(());
            }
        });

        // The theme on <html data-theme>.
        if let Some(saved) = load_key(THEME_KEY) {
            st.theme_choice.set(match saved.as_str() {
                "dark" => Some(Theme::Dark),
                "light" => Some(Theme::Light),
                _ => None,
            });
        }
        if let Some(mq) = web_sys::window()
            .and_then(|w| w.match_media("(prefers-color-scheme: dark)").ok())
            .flatten()
        {
            st.system_dark.set(mq.matches());
            let cb = wasm_bindgen::closure::Closure::<dyn Fn(web_sys::MediaQueryListEvent)>::new(
                move |e: web_sys::MediaQueryListEvent| st.system_dark.set(e.matches()),
            );
            let _ = mq.add_event_listener_with_callback("change", cb.as_ref().unchecked_ref());
            cb.forget();
        }
        Effect::new(move |_| {
            let theme = st.theme.get();
            if let Some(root) = web_sys::window()
                .and_then(|w| w.document())
                .and_then(|d| d.document_element())
            {
                let _ = root.set_attribute("data-theme", theme.id());
            }
        });

        // A link pasted into the address bar of an open page.
        let hash = window_event_listener(leptos::ev::hashchange, move |_| {
            if let Some(tok) = url::token_from_fragment(&url::current_fragment()) {
                if tok != st.share_token.get_untracked() {
                    st.load_text(&tok, NoticeKind::Link, "The shared link");
                }
            }
        });
        // A canvas that changes size (layout, not only the window) redraws.
        crate::plots::canvas_size::on_resize(move || {
            st.layout_tick.update(|n| *n = n.wrapping_add(1));
        });
        let resize = window_event_listener(leptos::ev::resize, move |_| {
            st.layout_tick.update(|n| *n = n.wrapping_add(1));
        });
        // Ctrl+Z (⌘Z) undoes, Ctrl+Shift+Z (⌘⇧Z) or Ctrl+Y redoes, except in a text field,
        // where they undo the typing as usual. (⌘Y is the browser's history on macOS.)
        let keys = window_event_listener(leptos::ev::keydown, move |ev| {
            if !(ev.ctrl_key() || ev.meta_key()) || ev.alt_key() || in_text_field(&ev) {
                return;
            }
            let done = match shortcut_letter(&ev) {
                Some('z') if !ev.shift_key() => st.undo(),
                Some('z') => st.redo(),
                Some('y') if ev.ctrl_key() && !ev.shift_key() => st.redo(),
                _ => return,
            };
            if done {
                ev.prevent_default();
            }
        });
        on_cleanup(move || {
            hide.remove();
            hash.remove();
            resize.remove();
            keys.remove();
        });
    }

    /// Choose light or dark explicitly (remembered).
    pub fn set_theme(&self, theme: Theme) {
        self.theme_choice.set(Some(theme));
        save_key(THEME_KEY, theme.id());
    }
}

/// The letter of a shortcut: the key's, or on a layout whose key there is not a Latin
/// letter (Cyrillic, Greek...), the letter of the key's place on a US keyboard.
fn shortcut_letter(ev: &web_sys::KeyboardEvent) -> Option<char> {
    let key = ev.key();
    let mut chars = key.chars();
    match (chars.next(), chars.next()) {
        (Some(c), None) if c.is_ascii_alphabetic() => Some(c.to_ascii_lowercase()),
        _ => ev
            .code()
            .strip_prefix("Key")
            .and_then(|l| l.chars().next())
            .map(|c| c.to_ascii_lowercase()),
    }
}

/// Whether `ev` is aimed at a field that edits text (its own undo applies there).
fn in_text_field(ev: &web_sys::KeyboardEvent) -> bool {
    use wasm_bindgen::JsCast as _;
    let Some(el) = ev
        .target()
        .and_then(|t| t.dyn_into::<web_sys::Element>().ok())
    else {
        return false;
    };
    match el.tag_name().as_str() {
        "TEXTAREA" => true,
        "INPUT" => el.dyn_ref::<web_sys::HtmlInputElement>().is_some_and(|i| {
            matches!(
                i.type_().as_str(),
                "text" | "search" | "url" | "tel" | "email" | "password" | "number"
            )
        }),
        _ => el
            .dyn_ref::<web_sys::HtmlElement>()
            .is_some_and(|h| h.is_content_editable()),
    }
}

/// The opening scenario of this page: the URL fragment, else `localStorage`, else default.
pub fn startup_from_environment() -> Startup {
    let token = url::token_from_fragment(&url::current_fragment());
    let stored = load_key(STORAGE_KEY);
    resolve_startup(token.as_deref(), stored.as_deref())
}

fn storage() -> Option<web_sys::Storage> {
    web_sys::window()?.local_storage().ok()?
}

fn session_storage() -> Option<web_sys::Storage> {
    web_sys::window()?.session_storage().ok()?
}

fn load_key(key: &str) -> Option<String> {
    storage()?.get_item(key).ok()?
}

fn save_key(key: &str, value: &str) {
    if let Some(s) = storage() {
        if let Err(e) = s.set_item(key, value) {
            leptos::logging::warn!("could not save {key}: {e:?}");
        }
    }
}

/// Save the working scenario.
pub fn save_stored(s: &Scenario) {
    save_key(STORAGE_KEY, &s.to_json());
}

/// Forget the saved scenario.
pub fn clear_stored() {
    if let Some(s) = storage() {
        let _ = s.remove_item(STORAGE_KEY);
    }
}
