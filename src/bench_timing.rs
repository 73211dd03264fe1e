//! Benchmark timing: how long the page takes from an edit to its redraw, its metrics and
//! the frame that shows them, and where a run's time went, kept in global arrays that
//! the measurement scripts in `bench/` (and the tests) read. Nothing on the page reads
//! them back: the timing never changes what the page does.

use std::time::Duration;

use leptos::prelude::*;
use wasm_bindgen::JsCast as _;
use wasm_bindgen::JsValue;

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
/// before it (`xytune_core::resume`).
pub const REUSED_GLOBAL: &str = "__xytuneReusedPeriods";
/// Global array of the last redraw durations (from a run handed to the plots to their last
/// draw, on the main thread), ms.
pub const DRAW_TIMINGS_GLOBAL: &str = "__xytuneDrawTimings";
/// Edit to the end of the frame that shows its redraw, ms.
pub const PAINT_TIMINGS_GLOBAL: &str = "__xytunePaintTimings";
/// Where a run in the worker spent its time ([`crate::worker_client::Trip`]: to the worker, in it, back,
/// unpacking), ms, in four global arrays.
pub const TRIP_GLOBALS: [&str; 4] = [
    "__xytuneToWorkerTimings",
    "__xytuneInWorkerTimings",
    "__xytuneFromWorkerTimings",
    "__xytuneUnpackTimings",
];
/// How many durations the globals keep.
pub const MAX_TIMINGS: u32 = 500;

/// `performance.now()` in ms (0 where there is none).
pub fn now_ms() -> f64 {
    crate::worker_client::now_ms()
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
    /// A timer with no edit pending.
    pub(crate) fn new() -> Self {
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
    pub fn listen_for_input(&self) {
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
    pub fn edit_start(&self) -> f64 {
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
