//! The protocol between the dashboard and its simulation worker, and the computation both
//! sides can do: simulate a scenario and score it.
//!
//! A request is `{id, scenario}`: the scenario as compact JSON (`float_roundtrip`, so it
//! round-trips exactly; the share token is the same JSON deflated, which costs the page
//! a millisecond or more per edit that the worker would only undo).
//!
//! The worker answers in two messages, so that the page draws the run while the worker
//! scores it:
//! 1. the run: `{kind: "run", id, columns, sim_ms, reused, received_at, replied_at}`, or
//!    `{kind: "run", id, error, received_at, replied_at}`: the trace's columns as
//!    transferred `Float64Array`s, so a run in the worker is bit-identical to one on the
//!    page; times are ms since the epoch;
//! 2. after a run (not after an error), its scores: `{kind: "scores", id, metrics,
//!    diagnostics, metrics_ms}`, the metrics and the controller diagnostics as JSON
//!    (`float_roundtrip`).
//!
//! The same binary evaluates the candidates of a tune for the dashboard's tuning pool:
//! `{kind: "evaluate", ...}` requests, answered by `{kind: "evaluation", ...}` (see
//! [`evaluation`]).

use std::cell::RefCell;

use js_sys::{Array, Float64Array, Object, Reflect};
use wasm_bindgen::{JsCast as _, JsValue};
use xytune_core::diagnostics::Diagnostics;
use xytune_core::health::Health;
use xytune_core::metrics::Metrics;
use xytune_core::resume::Rerun;
use xytune_core::scenario::Scenario;
use xytune_core::sim::Trace;
use xytune_core::tune::Evaluation;

pub mod evaluation;
pub use evaluation::{evaluate_request, evaluate_texts};

/// A simulated scenario, with how long it took (ms).
#[derive(Debug)]
pub struct Computed {
    /// The samples.
    pub trace: Trace,
    /// Duration of the simulation, ms.
    pub sim_ms: f64,
    /// Periods taken unchanged from the previous run (see [`compute_with`]).
    pub reused: usize,
}

/// The scores of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scores {
    /// Performance indices.
    pub metrics: Metrics,
    /// Controller diagnostics (`None` if they could not be computed or read).
    pub diagnostics: Option<Diagnostics>,
    /// Whether the controller held together (`None` if it could not be computed or read).
    pub health: Option<Box<Health>>,
    /// Duration of the metrics, ms.
    pub metrics_ms: f64,
    /// Each ILC trial's indices, the last one's being `metrics` (empty without ILC).
    pub trials: Vec<Metrics>,
}

/// A reply unpacked on the page.
#[derive(Debug)]
pub struct Reply {
    /// The request it answers.
    pub id: u32,
    /// The run, or why there is none.
    pub outcome: Result<Computed, String>,
    /// When the worker started on the request and when it replied ([`epoch_ms`]).
    pub received_at: Option<f64>,
    /// See `received_at`.
    pub replied_at: Option<f64>,
}

/// One of the worker's messages, read on the page.
#[derive(Debug)]
pub enum Message {
    /// The worker has loaded and takes requests.
    Ready,
    /// A run (or why there is none), its trace still to be copied.
    Run(Unpacking),
    /// The scores of run `id`, or why they could not be read (boxed: they are the largest
    /// message, and rare beside the runs).
    Scores(u32, Box<Result<Scores, String>>),
    /// The evaluation of tuning candidate `id`, or why there is none.
    Evaluation(u32, Result<Evaluation, String>),
}

thread_local! {
    /// The last run of this thread, which the next one continues where it can (an edit of
    /// the contour late in the path re-simulates only from there; see `xytune_core::resume`).
    static RERUN: RefCell<Rerun> = RefCell::new(Rerun::new());
}

/// Simulate `s`, hand the trace and the run's figures to `f`, then score the run: `f`'s
/// result and the scores. The trace is bit-identical to `sim::run(s)`.
pub fn compute_with<R>(
    s: &Scenario,
    f: impl FnOnce(&Trace, Figures) -> R,
) -> Result<(R, Scores), String> {
    let curve = s.contour.build().map_err(|e| format!("contour: {e}"))?;
    RERUN.with_borrow_mut(|rerun| {
        let t0 = now_ms();
        let (trace, resumed) = rerun.run(s).map_err(|e| e.to_string())?;
        let figures = Figures {
            sim_ms: now_ms() - t0,
            reused: resumed.reused,
        };
        let r = f(trace, figures);
        let t1 = now_ms();
        let window = s.scoring_window().map_err(|e| e.to_string())?;
        let metrics = Metrics::of_window(trace, &curve, window);
        let diagnostics = Diagnostics::of(s, trace).ok();
        let health = Health::of(s, trace).ok().map(Box::new);
        Ok((
            r,
            Scores {
                metrics,
                diagnostics,
                health,
                metrics_ms: now_ms() - t1,
                trials: rerun.trials().to_vec(),
            },
        ))
    })
}

/// Simulate `s` and score it, here and now.
pub fn compute(s: &Scenario) -> Result<(Computed, Scores), String> {
    compute_with(s, |trace, figures| Computed {
        trace: trace.clone(),
        sim_ms: figures.sim_ms,
        reused: figures.reused,
    })
}

/// How long a run took, and how much of it came from the run before.
#[derive(Debug, Clone, Copy)]
pub struct Figures {
    /// Duration of the simulation, ms.
    pub sim_ms: f64,
    /// Periods taken unchanged from the previous run.
    pub reused: usize,
}

/// `performance.now()` in ms, on the page or in a worker (0 where there is none).
pub fn now_ms() -> f64 {
    performance().map_or(0.0, |p| p.now())
}

/// Milliseconds since the epoch, comparable between the page and the worker (each has
/// its own `performance.now()` origin).
pub fn epoch_ms() -> f64 {
    performance().map_or(0.0, |p| p.time_origin() + p.now())
}

fn performance() -> Option<web_sys::Performance> {
    Reflect::get(&js_sys::global(), &JsValue::from_str("performance"))
        .ok()
        .filter(|p| !p.is_undefined())
        .map(|p| p.unchecked_into::<web_sys::Performance>())
}

pub(crate) fn get(obj: &JsValue, key: &str) -> JsValue {
    Reflect::get(obj, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
}

pub(crate) fn set(obj: &Object, key: &str, value: &JsValue) {
    let _ = Reflect::set(obj, &JsValue::from_str(key), value);
}

/// The request to run `s`, numbered `id`.
pub fn request(id: u32, s: &Scenario) -> Object {
    let msg = Object::new();
    set(&msg, "id", &id.into());
    set(
        &msg,
        "scenario",
        &serde_json::to_string(s).unwrap_or_default().into(),
    );
    msg
}

/// Answer a request: `post` gets each message of the answer with the buffers to transfer
/// with it, first the run (at once when the simulation ends), then its scores.
pub fn answer(request: &JsValue, mut post: impl FnMut(Object, Array)) {
    if evaluation::is_evaluate(request) {
        post(evaluation::answer_evaluate(request), Array::new());
        return;
    }
    let received = epoch_ms();
    let id = get(request, "id");
    let reply = Object::new();
    set(&reply, "kind", &"run".into());
    set(&reply, "id", &id);
    let scored = get(request, "scenario")
        .as_string()
        .ok_or_else(|| "the request has no scenario".to_string())
        .and_then(|t| Scenario::from_json(&t).map_err(|e| e.to_string()))
        .and_then(|s| {
            compute_with(&s, |trace, figures| {
                let transfer = Array::new();
                let columns: Array = trace
                    .columns()
                    .iter()
                    .map(|col| {
                        let a = Float64Array::from(col.as_slice());
                        transfer.push(&a.buffer());
                        JsValue::from(a)
                    })
                    .collect();
                set(&reply, "columns", &columns);
                set(&reply, "sim_ms", &figures.sim_ms.into());
                set(&reply, "reused", &(figures.reused as f64).into());
                set(&reply, "received_at", &received.into());
                set(&reply, "replied_at", &epoch_ms().into());
                post(reply.clone(), transfer);
            })
        });
    match scored {
        Ok(((), scores)) => {
            let msg = Object::new();
            set(&msg, "kind", &"scores".into());
            set(&msg, "id", &id);
            let metrics = serde_json::to_string(&scores.metrics).unwrap_or_default();
            set(&msg, "metrics", &metrics.into());
            if let Some(d) = &scores.diagnostics {
                let d = serde_json::to_string(d).unwrap_or_default();
                set(&msg, "diagnostics", &d.into());
            }
            if let Some(h) = &scores.health {
                let h = serde_json::to_string(h).unwrap_or_default();
                set(&msg, "health", &h.into());
            }
            set(&msg, "metrics_ms", &scores.metrics_ms.into());
            if !scores.trials.is_empty() {
                let t = serde_json::to_string(&scores.trials).unwrap_or_default();
                set(&msg, "trials", &t.into());
            }
            post(msg, Array::new());
        }
        Err(e) => {
            set(&reply, "error", &e.into());
            set(&reply, "received_at", &received.into());
            set(&reply, "replied_at", &epoch_ms().into());
            post(reply, Array::new());
        }
    }
}

/// Read one of the worker's messages (`None` if `data` is none of them).
pub fn read(data: &JsValue) -> Option<Message> {
    if get(data, "ready").is_truthy() {
        return Some(Message::Ready);
    }
    match get(data, "kind").as_string()?.as_str() {
        "run" => Unpacking::of(data).map(Message::Run),
        "scores" => {
            let id = get(data, "id").as_f64()? as u32;
            let metrics = get(data, "metrics").as_string().unwrap_or_default();
            let scores = serde_json::from_str(&metrics)
                .map(|metrics| Scores {
                    metrics,
                    diagnostics: get(data, "diagnostics")
                        .as_string()
                        .and_then(|d| serde_json::from_str(&d).ok()),
                    health: get(data, "health")
                        .as_string()
                        .and_then(|h| serde_json::from_str(&h).ok()),
                    metrics_ms: get(data, "metrics_ms").as_f64().unwrap_or(0.0),
                    trials: get(data, "trials")
                        .as_string()
                        .and_then(|t| serde_json::from_str(&t).ok())
                        .unwrap_or_default(),
                })
                .map_err(|e| format!("the simulation worker sent bad metrics: {e}"));
            Some(Message::Scores(id, Box::new(scores)))
        }
        "evaluation" => evaluation::read_evaluation(data).map(|(id, e)| Message::Evaluation(id, e)),
        _ => None,
    }
}

/// The worker's first message.
pub fn ready() -> Object {
    let msg = Object::new();
    set(&msg, "ready", &JsValue::TRUE);
    msg
}

/// Unpack a run reply (`None` if `data` is not one), all at once.
pub fn unpack(data: &JsValue) -> Option<Reply> {
    match read(data)? {
        Message::Run(u) => Some(u.finish()),
        _ => None,
    }
}

/// A reply whose trace is still in the message's JavaScript arrays. Copying a long run's
/// columns into this module's memory takes a while (35 MB for a 200 s run), so the page
/// can copy them a few at a time in separate tasks ([`Unpacking::step`]) and keep painting.
#[derive(Debug)]
pub struct Unpacking {
    id: u32,
    received_at: Option<f64>,
    replied_at: Option<f64>,
    /// The run's figures, or why there is no run.
    head: Result<Head, String>,
    /// Columns not copied yet, in order.
    arrays: std::vec::IntoIter<Float64Array>,
    /// Columns copied so far.
    columns: Vec<Vec<f64>>,
}

#[derive(Debug)]
struct Head {
    sim_ms: f64,
    reused: usize,
}

impl Unpacking {
    /// Start unpacking `data` (`None` if it is not a reply).
    pub fn of(data: &JsValue) -> Option<Self> {
        let id = get(data, "id").as_f64()? as u32;
        let (head, arrays) = match head_and_arrays(data) {
            Ok((head, arrays)) => (Ok(head), arrays),
            Err(e) => (Err(e), Vec::new()),
        };
        Some(Unpacking {
            id,
            received_at: get(data, "received_at").as_f64(),
            replied_at: get(data, "replied_at").as_f64(),
            head,
            arrays: arrays.into_iter(),
            columns: Vec::new(),
        })
    }

    /// Samples still to copy.
    pub fn samples_left(&self) -> usize {
        self.arrays
            .as_slice()
            .iter()
            .map(|a| a.length() as usize)
            .sum()
    }

    /// Copy whole columns until at least `budget` samples (and at least one column) have
    /// been copied, or none are left.
    pub fn step(&mut self, budget: usize) {
        let mut copied = 0;
        while copied < budget.max(1) {
            let Some(a) = self.arrays.next() else { break };
            copied += a.length() as usize;
            self.columns.push(a.to_vec());
        }
    }

    /// Copy what is left and assemble the reply.
    pub fn finish(mut self) -> Reply {
        self.step(usize::MAX);
        let columns = self.columns;
        let outcome = self.head.and_then(|h| {
            let trace = Trace::from_columns(columns)
                .map_err(|e| format!("the simulation worker sent a bad trace: {e}"))?;
            Ok(Computed {
                trace,
                sim_ms: h.sim_ms,
                reused: h.reused,
            })
        });
        Reply {
            id: self.id,
            outcome,
            received_at: self.received_at,
            replied_at: self.replied_at,
        }
    }
}

fn head_and_arrays(data: &JsValue) -> Result<(Head, Vec<Float64Array>), String> {
    if let Some(e) = get(data, "error").as_string() {
        return Err(e);
    }
    let arrays = get(data, "columns")
        .dyn_into::<Array>()
        .map_err(|_| "the simulation worker sent no trace".to_string())?
        .iter()
        .map(|c| c.dyn_into::<Float64Array>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| "the simulation worker sent a bad trace column".to_string())?;
    let head = Head {
        sim_ms: get(data, "sim_ms").as_f64().unwrap_or(0.0),
        reused: get(data, "reused").as_f64().unwrap_or(0.0) as usize,
    };
    Ok((head, arrays))
}
