//! The dashboard's state: one `Scenario` signal is the single source of truth; the run
//! (trace, then metrics) follows it, computed off the main thread by [`crate::worker_client`] with
//! edits that arrive during a run coalesced into one next run; editors go through [`AppState::edit`],
//! which validates and never replaces the last good scenario with a bad one. Effects push
//! the scenario outward only: to `localStorage` at once and, debounced, to the URL.

use std::sync::Arc;
use std::time::Duration;

use leptos::prelude::*;
use wasm_bindgen::JsCast as _;
use xytune_core::metrics::Metrics;
use xytune_core::nurbs::{ContourPreset, Nurbs};
use xytune_core::scenario::Scenario;

use crate::bench_timing::{init_timing_globals, now_ms, RedrawTimer};
use crate::history::{Change, History, Step};
use crate::notice::{Notice, NoticeKind};
use crate::plots::transform::{TimeWindow, View};
use crate::run::{record_scores, run_of, simulate, ImportedLog, PaperComparison, Run};
use crate::run_queue::{AfterRun, RunQueue};
use crate::scenario_parse;
use crate::startup::Startup;
use crate::storage::{load_key, save_key, save_stored, session_storage, HISTORY_KEY, THEME_KEY};
use crate::theme::{Theme, ThemeState};
use crate::url;
use crate::worker_client;

/// How long a run may take before the page says that it is updating.
pub const SLOW_RUN: Duration = Duration::from_millis(250);
/// Delay of the URL write after the last edit.
pub const URL_DEBOUNCE: Duration = Duration::from_millis(250);

/// The preset whose contour `s` uses, if it is unedited.
pub fn preset_of(s: &Scenario) -> Option<ContourPreset> {
    ContourPreset::of(&s.contour)
}

/// Whether a run is on, and the queue of runs asked for.
#[derive(Debug, Clone, Copy)]
pub struct RunProgress {
    /// Whether the scenario has changed since the run shown was asked for (a run is on),
    /// or the run shown is not scored yet.
    pub running: RwSignal<bool>,
    /// Whether the run on has taken longer than [`SLOW_RUN`]: only then does the page say
    /// so, so a quick run changes nothing on screen until its plots are drawn.
    pub slow: RwSignal<bool>,
    /// Counts the times a run started with none on (tells a stale [`SLOW_RUN`] timer apart).
    episode: StoredValue<u64>,
    /// Runs asked for, on, and waiting.
    queue: StoredValue<RunQueue<Scenario>>,
}

/// The messages the page shows.
#[derive(Debug, Clone, Copy)]
pub struct Messages {
    /// The error banner.
    pub notice: RwSignal<Option<Notice>>,
    /// A short status line (copied links, undo): polite, not an error.
    pub status: RwSignal<Option<String>>,
}

/// What is shown alongside the current run.
#[derive(Debug, Clone, Copy)]
pub struct Overlays {
    /// The pinned baseline run.
    pub baseline: RwSignal<Option<Arc<Run>>>,
    /// An imported run log.
    pub imported: RwSignal<Option<Arc<ImportedLog>>>,
    /// The last paper comparison.
    pub comparison: RwSignal<Option<Arc<PaperComparison>>>,
}

/// How the plots are looked at: settings of the views, not part of the scenario.
#[derive(Debug, Clone, Copy)]
pub struct ViewState {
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
    /// Bumped when the window is resized (canvases redraw).
    pub layout_tick: RwSignal<u32>,
    /// What sets the top of the path's error colour scale.
    pub error_scale: RwSignal<ScaleLock>,
}

/// What sets the top of the path's error colour scale, so that colours can be compared
/// across runs: each run's own (its 98th percentile), a value locked by the user, or the
/// pinned baseline's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScaleLock {
    /// The run shown's 98th percentile, so every run uses the whole scale.
    Run,
    /// A fixed top, m (the run's scale when the user locked it).
    Locked(f64),
    /// The baseline's 98th percentile (the run's while no baseline is pinned).
    Baseline,
}

/// Everything the components share. `Copy`: it holds only signal handles.
#[derive(Debug, Clone, Copy)]
pub struct AppState {
    /// The working scenario: always valid.
    pub scenario: RwSignal<Scenario>,
    /// The contour of the scenario.
    pub curve: Memo<Nurbs>,
    /// The latest run shown: of the scenario, or of an earlier one while
    /// [`RunProgress::running`].
    pub run: RwSignal<Result<Arc<Run>, String>>,
    /// The indices to show: the run shown's, or for the few ms between its trace and its
    /// scores, those shown before (so that they do not blink on every drag step); `None`
    /// when the run failed.
    pub metrics: Memo<Option<Metrics>>,
    /// Whether a run is on.
    pub progress: RunProgress,
    /// The error banner and the status line.
    pub messages: Messages,
    /// The baseline, the imported log and the paper comparison.
    pub overlays: Overlays,
    /// Time window, cursor, selected point and contour zoom.
    pub view: ViewState,
    /// Light or dark.
    pub theme: ThemeState,
    /// The share token of the scenario as last written to the URL.
    pub share_token: RwSignal<String>,
    /// The Tune tab's robustness study, part of the share link when not the default.
    pub robustness: RwSignal<crate::robustness::RobustnessSettings>,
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
        AppState {
            scenario,
            curve,
            run,
            metrics,
            progress: RunProgress {
                running: RwSignal::new(false),
                slow: RwSignal::new(false),
                episode: StoredValue::new(0),
                queue: StoredValue::new(RunQueue::default()),
            },
            messages: Messages {
                notice: RwSignal::new(startup.notice),
                status: RwSignal::new(None),
            },
            overlays: Overlays {
                baseline: RwSignal::new(None),
                imported: RwSignal::new(None),
                comparison: RwSignal::new(None),
            },
            view: ViewState {
                time_view: RwSignal::new(None),
                cursor: RwSignal::new(None),
                selected_point: RwSignal::new(None),
                frozen_view: RwSignal::new(None),
                contour_view: RwSignal::new(None),
                exaggeration: RwSignal::new(1.0),
                layout_tick: RwSignal::new(0),
                error_scale: RwSignal::new(ScaleLock::Run),
            },
            theme: ThemeState::new(),
            share_token: RwSignal::new(token),
            robustness: RwSignal::new(crate::robustness::RobustnessSettings::default()),
            timer: RedrawTimer::new(),
            history: RwSignal::new(History::default()),
        }
    }

    /// Apply `change` to a copy of the scenario; if it succeeds and the result validates,
    /// it becomes the scenario. Otherwise the banner says why and nothing changes.
    pub fn edit(&self, change: impl FnOnce(&mut Scenario) -> Result<(), String>) -> bool {
        match self.try_edit(change) {
            Ok(()) => true,
            Err(msg) => {
                self.report(
                    NoticeKind::Edit,
                    format!("{msg}. The edit was not applied; the last good scenario is kept."),
                );
                false
            }
        }
    }

    /// [`AppState::edit`] without the banner: why the edit was refused, for the caller to
    /// show (a field shows it under itself).
    pub fn try_edit(
        &self,
        change: impl FnOnce(&mut Scenario) -> Result<(), String>,
    ) -> Result<(), String> {
        let mut next = self.scenario.get_untracked();
        change(&mut next)?;
        next.validate().map_err(|e| e.to_string())?;
        self.commit(next, Some(Change::Edit));
        Ok(())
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
        self.view.selected_point.set(None);
        self.view.frozen_view.set(None);
        self.view.contour_view.set(None);
        self.commit(next, Some(Change::Replacement));
        Ok(())
    }

    /// Make a tune's result the scenario, as one step of the history of its own (undo
    /// brings back the scenario tuned), if it validates. The view is kept: a tune changes
    /// gains, not the contour.
    pub fn apply_tuned(&self, next: Scenario) -> Result<(), String> {
        next.validate().map_err(|e| e.to_string())?;
        self.commit(next, Some(Change::Replacement));
        Ok(())
    }

    /// The URL fragment of `token` with the robustness study, when it is not the default.
    pub fn fragment(&self, token: &str) -> String {
        // Only a study the panel would start: settings being typed are not shared.
        let study = self.robustness.with_untracked(|r| {
            r.to_param()
                .filter(|p| crate::robustness::RobustnessSettings::from_param(p).is_ok())
        });
        url::fragment_with(token, study.as_deref())
    }

    /// Take the robustness study of the page's link (`&r=…`), if it has one; one that
    /// cannot be read is named in the banner and the study keeps its settings.
    fn read_study_link(&self) {
        let Some(r) = url::param_from_fragment(&url::current_fragment(), url::STUDY_KEY) else {
            return;
        };
        match crate::robustness::RobustnessSettings::from_param(&r) {
            Ok(t) => {
                if self.robustness.with_untracked(|now| *now != t) {
                    self.robustness.set(t);
                }
            }
            Err(e) => self.report(
                NoticeKind::Link,
                format!("The link's robustness study (r={r}) cannot be read: {e}. The Tune tab keeps its own."),
            ),
        }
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
        if self.view.frozen_view.get_untracked().is_some() {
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
            .view
            .selected_point
            .get_untracked()
            .is_some_and(|i| i >= points)
        {
            self.view.selected_point.set(None);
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
            .messages
            .notice
            .with_untracked(|n| n.as_ref().is_some_and(|n| n.kind == NoticeKind::Edit))
        {
            self.messages.notice.set(None);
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
        let generation = self.progress.queue.with_value(RunQueue::next_generation);
        self.timer.mark_edit(t0, generation);
        self.scenario.set(next.clone());
        self.start_run(generation, next);
    }

    /// Ask for run `generation` of `s`: now if none is on, else once the one on is done
    /// (replacing any run still waiting: only the newest scenario matters).
    fn start_run(&self, generation: u64, s: Scenario) {
        let now = self
            .progress
            .queue
            .try_update_value(|q| q.request(generation, s))
            .flatten();
        if !self.progress.running.get_untracked() {
            self.progress.running.set(true);
            let episode = self.progress.episode.try_update_value(|e| {
                *e += 1;
                *e
            });
            let st = *self;
            set_timeout(
                move || {
                    if st.progress.running.try_get_untracked() == Some(true)
                        && st.progress.episode.try_get_value() == episode
                    {
                        st.progress.slow.set(true);
                    }
                },
                SLOW_RUN,
            );
        }
        if let Some((generation, s)) = now {
            self.send_run(generation, s);
        }
    }

    /// Start run `generation` of `s` (the queue has it on).
    fn send_run(&self, generation: u64, s: Scenario) {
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
        let Some(next) = self
            .progress
            .queue
            .try_update_value(|q| q.finish_run(generation, scored))
        else {
            return; // the app is gone
        };
        // An older run is still shown while a newer one is on: the plots follow a drag.
        self.run.set(run.map(Arc::new));
        self.timer.mark_shown(generation);
        match next {
            AfterRun::Send(g, s) => self.send_run(g, s),
            AfterRun::Idle => self.idle(),
            AfterRun::AwaitScores => {} // idle once scored
        }
    }

    /// The scores of run `generation` came (and are in its run) or could not be read.
    fn finish_scores(&self, generation: u64, scored: Result<(), String>) {
        self.timer.mark_scored(generation);
        let Some(arrived) = self
            .progress
            .queue
            .try_update_value(|q| q.finish_scores(generation))
        else {
            return; // the app is gone
        };
        if let Err(e) = scored {
            // A run without its indices is not shown as if it had the last ones.
            if arrived.shown {
                self.run.set(Err(format!("the run has no metrics: {e}")));
            }
            self.report(NoticeKind::Edit, format!("The run has no metrics: {e}."));
        }
        if arrived.idle {
            self.idle();
        }
    }

    /// No run on and the one shown scored.
    fn idle(&self) {
        self.progress.running.set(false);
        if self.progress.slow.get_untracked() {
            self.progress.slow.set(false);
        }
    }

    /// Show `text` in the error banner.
    pub fn report(&self, kind: NoticeKind, text: String) {
        self.messages.notice.set(Some(Notice::new(kind, text)));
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
                if self.messages.notice.get_untracked().is_none() {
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
        self.messages.status.set(Some(text));
    }

    /// Load a scenario from a share token or JSON text (link or file); on failure the
    /// banner explains and the current scenario stays.
    pub fn load_text(&self, input: &str, kind: NoticeKind, what: &str) -> bool {
        match scenario_parse::parse_scenario(input).and_then(|s| self.replace(s)) {
            Ok(()) => {
                if self
                    .messages
                    .notice
                    .with_untracked(|n| n.as_ref().is_some_and(|n| n.kind == kind))
                {
                    self.messages.notice.set(None);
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
            self.overlays.baseline.set(Some(run));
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
        self.view
            .time_view
            .get()
            .map(|w| w.within(full))
            .unwrap_or(full)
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

        // The link's robustness study, read before the fragment is first written.
        st.read_study_link();
        // The URL fragment, debounced so typing or dragging does not flood replaceState.
        let mut write_url = debounce(URL_DEBOUNCE, move |()| {
            let token = st.scenario.with_untracked(Scenario::to_token);
            url::write_fragment(&st.fragment(&token));
            st.share_token.set(token);
        });
        Effect::new(move |prev: Option<()>| {
            st.scenario.track();
            st.robustness.track();
            if prev.is_none() {
                // Opening the page writes the fragment at once.
                let token = st.scenario.with_untracked(Scenario::to_token);
                url::write_fragment(&st.fragment(&token));
                st.share_token.set(token);
            } else {
                write_url(());
            }
        });

        // The theme on <html data-theme>.
        if let Some(saved) = load_key(THEME_KEY) {
            st.theme.choice.set(match saved.as_str() {
                "dark" => Some(Theme::Dark),
                "light" => Some(Theme::Light),
                _ => None,
            });
        }
        if let Some(mq) = web_sys::window()
            .and_then(|w| w.match_media("(prefers-color-scheme: dark)").ok())
            .flatten()
        {
            st.theme.system_dark.set(mq.matches());
            let cb = wasm_bindgen::closure::Closure::<dyn Fn(web_sys::MediaQueryListEvent)>::new(
                move |e: web_sys::MediaQueryListEvent| st.theme.system_dark.set(e.matches()),
            );
            let _ = mq.add_event_listener_with_callback("change", cb.as_ref().unchecked_ref());
            cb.forget();
        }
        Effect::new(move |_| {
            let theme = st.theme.current.get();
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
            st.read_study_link();
        });
        // A canvas that changes size (layout, not only the window) redraws.
        crate::plots::canvas_size::on_resize(move || {
            st.view.layout_tick.update(|n| *n = n.wrapping_add(1));
        });
        let resize = window_event_listener(leptos::ev::resize, move |_| {
            st.view.layout_tick.update(|n| *n = n.wrapping_add(1));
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
        self.theme.choice.set(Some(theme));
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
pub fn in_text_field(ev: &web_sys::KeyboardEvent) -> bool {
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
