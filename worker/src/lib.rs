//! The protocol between the dashboard and its simulation worker, and the computation both
//! sides can do: simulate a scenario and score it.
//!
//! A request is `{id, scenario}`: the scenario as compact JSON (`float_roundtrip`, so it
//! round-trips exactly; the share token is the same JSON deflated, which costs the page
//! a millisecond or more per edit that the worker would only undo). The reply is `{id, metrics, columns, sim_ms, metrics_ms, reused, received_at,
//! replied_at}`, or `{id, error, received_at, replied_at}`: the trace's columns as
//! transferred `Float64Array`s and the metrics as JSON (`float_roundtrip`), so a run in
//! the worker is bit-identical to one on the page; times are ms since the epoch.

use std::cell::RefCell;

use js_sys::{Array, Float64Array, Object, Reflect};
use wasm_bindgen::{JsCast as _, JsValue};
use xytune_core::metrics::Metrics;
use xytune_core::rerun::Rerun;
use xytune_core::scenario::Scenario;
use xytune_core::sim::Trace;

/// A simulated and scored scenario, with how long each part took (ms).
#[derive(Debug)]
pub struct Computed {
    /// The samples.
    pub trace: Trace,
    /// Performance indices.
    pub metrics: Metrics,
    /// Duration of the simulation, ms.
    pub sim_ms: f64,
    /// Duration of the metrics, ms.
    pub metrics_ms: f64,
    /// Periods taken unchanged from the previous run (see [`compute_with`]).
    pub reused: usize,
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

thread_local! {
    /// The last run of this thread, which the next one continues where it can (an edit of
    /// the contour late in the path re-simulates only from there; see `xytune_core::rerun`).
    static RERUN: RefCell<Rerun> = RefCell::new(Rerun::new());
}

/// Simulate `s` and compute its metrics, here and now; `f` gets the trace, the metrics and
/// the run's figures. The trace is bit-identical to `sim::run(s)`.
pub fn compute_with<R>(
    s: &Scenario,
    f: impl FnOnce(&Trace, Metrics, Figures) -> R,
) -> Result<R, String> {
    let curve = s.contour.build().map_err(|e| format!("contour: {e}"))?;
    RERUN.with_borrow_mut(|rerun| {
        let t0 = now_ms();
        let (trace, resumed) = rerun.run(s).map_err(|e| e.to_string())?;
        let t1 = now_ms();
        let metrics = Metrics::of(trace, &curve);
        let figures = Figures {
            sim_ms: t1 - t0,
            metrics_ms: now_ms() - t1,
            reused: resumed.reused,
        };
        Ok(f(trace, metrics, figures))
    })
}

/// Simulate `s` and compute its metrics, here and now.
pub fn compute(s: &Scenario) -> Result<Computed, String> {
    compute_with(s, |trace, metrics, figures| Computed {
        trace: trace.clone(),
        metrics,
        sim_ms: figures.sim_ms,
        metrics_ms: figures.metrics_ms,
        reused: figures.reused,
    })
}

/// How long a run took, and how much of it came from the run before.
#[derive(Debug, Clone, Copy)]
pub struct Figures {
    /// Duration of the simulation, ms.
    pub sim_ms: f64,
    /// Duration of the metrics, ms.
    pub metrics_ms: f64,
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

fn get(obj: &JsValue, key: &str) -> JsValue {
    Reflect::get(obj, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
}

fn set(obj: &Object, key: &str, value: &JsValue) {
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

/// The worker's answer to a request, and the buffers to transfer with it.
pub fn answer(request: &JsValue) -> (Object, Array) {
    let received = epoch_ms();
    let reply = Object::new();
    set(&reply, "id", &get(request, "id"));
    let transfer = Array::new();
    let outcome = get(request, "scenario")
        .as_string()
        .ok_or_else(|| "the request has no scenario".to_string())
        .and_then(|t| Scenario::from_json(&t).map_err(|e| e.to_string()))
        .and_then(|s| {
            compute_with(&s, |trace, metrics, figures| {
                let columns: Array = trace
                    .columns()
                    .iter()
                    .map(|col| {
                        let a = Float64Array::from(col.as_slice());
                        transfer.push(&a.buffer());
                        JsValue::from(a)
                    })
                    .collect();
                let metrics = serde_json::to_string(&metrics).unwrap_or_default();
                set(&reply, "metrics", &metrics.into());
                set(&reply, "columns", &columns);
                set(&reply, "sim_ms", &figures.sim_ms.into());
                set(&reply, "metrics_ms", &figures.metrics_ms.into());
                set(&reply, "reused", &(figures.reused as f64).into());
            })
        });
    if let Err(e) = outcome {
        set(&reply, "error", &e.into());
    }
    set(&reply, "received_at", &received.into());
    set(&reply, "replied_at", &epoch_ms().into());
    (reply, transfer)
}

/// Whether `data` is the worker's first message, saying it is ready for requests.
pub fn is_ready(data: &JsValue) -> bool {
    get(data, "ready").is_truthy()
}

/// The worker's first message.
pub fn ready() -> Object {
    let msg = Object::new();
    set(&msg, "ready", &JsValue::TRUE);
    msg
}

/// Unpack a reply (`None` if `data` is not one), all at once.
pub fn unpack(data: &JsValue) -> Option<Reply> {
    Unpacking::of(data).map(Unpacking::finish)
}

/// A reply whose trace is still in the message's JavaScript arrays. Copying a long run's
/// columns into this module's memory takes a while (35 MB for a 200 s run), so the page
/// can copy them a few at a time in separate tasks ([`Unpacking::step`]) and keep painting.
#[derive(Debug)]
pub struct Unpacking {
    id: u32,
    received_at: Option<f64>,
    replied_at: Option<f64>,
    /// The metrics and figures, or why there is no run.
    head: Result<Head, String>,
    /// Columns not copied yet, in order.
    arrays: std::vec::IntoIter<Float64Array>,
    /// Columns copied so far.
    columns: Vec<Vec<f64>>,
}

#[derive(Debug)]
struct Head {
    metrics: Metrics,
    sim_ms: f64,
    metrics_ms: f64,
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
                metrics: h.metrics,
                sim_ms: h.sim_ms,
                metrics_ms: h.metrics_ms,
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
    let metrics: Metrics =
        serde_json::from_str(&get(data, "metrics").as_string().unwrap_or_default())
            .map_err(|e| format!("the simulation worker sent bad metrics: {e}"))?;
    let arrays = get(data, "columns")
        .dyn_into::<Array>()
        .map_err(|_| "the simulation worker sent no trace".to_string())?
        .iter()
        .map(|c| c.dyn_into::<Float64Array>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| "the simulation worker sent a bad trace column".to_string())?;
    let head = Head {
        metrics,
        sim_ms: get(data, "sim_ms").as_f64().unwrap_or(0.0),
        metrics_ms: get(data, "metrics_ms").as_f64().unwrap_or(0.0),
        reused: get(data, "reused").as_f64().unwrap_or(0.0) as usize,
    };
    Ok((head, arrays))
}
