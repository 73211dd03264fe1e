//! Where a simulation runs: in a dedicated Web Worker that loads this same wasm module, so
//! that the page keeps answering input however long a scenario takes; in the calling
//! thread when no worker can be started (headless component tests, which have no page to
//! load the module from, or a browser without module workers).
//!
//! The worker gets the scenario as its share token (which round-trips exactly) and
//! answers with the trace's columns as transferred `Float64Array`s and the metrics as
//! JSON (`float_roundtrip`), so a run in the worker is bit-identical to one on the page.

use std::cell::RefCell;
use std::collections::BTreeMap;

use js_sys::{Array, Float64Array, Object, Reflect};
use wasm_bindgen::prelude::*;
use web_sys::{
    Blob, BlobPropertyBag, DedicatedWorkerGlobalScope, MessageEvent, Url, Worker, WorkerOptions,
    WorkerType,
};
use xytune_core::metrics::Metrics;
use xytune_core::scenario::Scenario;
use xytune_core::sim::{self, Trace};

/// A finished simulation: its trace and metrics, and how long each took (ms).
#[derive(Debug)]
pub struct Outcome {
    /// The samples.
    pub trace: Trace,
    /// Performance indices.
    pub metrics: Metrics,
    /// Duration of the simulation, ms.
    pub sim_ms: f64,
    /// Duration of the metrics, ms.
    pub metrics_ms: f64,
    /// Whether the simulation worker computed it (else the calling thread did).
    pub in_worker: bool,
    /// Where the time of a run in the worker went, ms (zero for a run in this thread).
    pub trip: Trip,
}

/// The legs of a run's trip through the worker, ms.
#[derive(Debug, Clone, Copy, Default)]
pub struct Trip {
    /// From posting the request to the worker starting on it.
    pub to_worker: f64,
    /// In the worker: decoding the request, the run, its metrics, packing the reply.
    pub in_worker: f64,
    /// From the worker posting the reply to this thread starting on it.
    pub from_worker: f64,
    /// Unpacking the reply here.
    pub unpack: f64,
}

/// Simulate `s` and compute its metrics, here and now.
pub fn compute(s: &Scenario) -> Result<Outcome, String> {
    let curve = s.contour.build().map_err(|e| format!("contour: {e}"))?;
    let t0 = now_ms();
    let trace = sim::run(s).map_err(|e| e.to_string())?;
    let t1 = now_ms();
    let metrics = Metrics::of(&trace, &curve);
    Ok(Outcome {
        trace,
        metrics,
        sim_ms: t1 - t0,
        metrics_ms: now_ms() - t1,
        in_worker: false,
        trip: Trip::default(),
    })
}

/// `performance.now()` in ms, on the page or in a worker (0 where there is none).
pub fn now_ms() -> f64 {
    performance().map_or(0.0, |p| p.now())
}

/// Milliseconds since the epoch, comparable between the page and the worker (each has
/// its own `performance.now()` origin).
fn epoch_ms() -> f64 {
    performance().map_or(0.0, |p| p.time_origin() + p.now())
}

fn performance() -> Option<web_sys::Performance> {
    Reflect::get(&js_sys::global(), &JsValue::from_str("performance"))
        .ok()
        .filter(|p| !p.is_undefined())
        .map(|p| p.unchecked_into::<web_sys::Performance>())
}

type Done = Box<dyn FnOnce(Result<Outcome, String>)>;

enum Mode {
    /// No worker yet: runs happen in the calling thread.
    Local,
    /// The worker is loading the module.
    Starting(Worker),
    /// The worker answers requests.
    Ready(Worker),
    /// The worker failed: runs happen in the calling thread from now on.
    Failed,
}

struct Runner {
    mode: Mode,
    next_id: u32,
    /// Requests sent to the worker and not answered yet, by id (in sending order), with
    /// when each was posted ([`epoch_ms`]).
    waiting: BTreeMap<u32, (Scenario, Done, f64)>,
}

thread_local! {
    static RUNNER: RefCell<Runner> = const {
        RefCell::new(Runner { mode: Mode::Local, next_id: 0, waiting: BTreeMap::new() })
    };
}

/// Whether runs go to the worker.
pub fn in_worker() -> bool {
    RUNNER.with_borrow(|r| matches!(r.mode, Mode::Ready(_)))
}

/// Start the worker, if this page can (its module and wasm are found through the
/// `modulepreload` and `preload` links trunk writes). Until it has loaded, and if it
/// cannot start, runs happen in the calling thread.
pub fn start() {
    if RUNNER.with_borrow(|r| !matches!(r.mode, Mode::Local)) {
        return;
    }
    let Some(worker) = spawn() else { return };
    let on_message = Closure::<dyn FnMut(MessageEvent)>::new(on_message);
    worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    on_message.forget();
    let on_error = Closure::<dyn FnMut(web_sys::Event)>::new(|_| fail());
    worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
    on_error.forget();
    RUNNER.with_borrow_mut(|r| r.mode = Mode::Starting(worker));
}

/// Run `s` and hand the outcome to `done`: later, from the worker, or at once in this
/// thread when there is no worker.
pub fn request(s: &Scenario, done: impl FnOnce(Result<Outcome, String>) + 'static) {
    let done: Done = Box::new(done);
    let sent = RUNNER.with_borrow_mut(|r| {
        let Mode::Ready(worker) = &r.mode else {
            return Err(done);
        };
        let id = r.next_id;
        let msg = Object::new();
        let _ = Reflect::set(&msg, &"id".into(), &id.into());
        let _ = Reflect::set(&msg, &"token".into(), &s.to_token().into());
        if worker.post_message(&msg).is_err() {
            return Err(done);
        }
        r.next_id = r.next_id.wrapping_add(1);
        r.waiting.insert(id, (s.clone(), done, epoch_ms()));
        Ok(())
    });
    if let Err(done) = sent {
        done(compute(s));
    }
}

/// The worker failed to load or crashed: run what it still owed here, and stop using it.
fn fail() {
    let owed = RUNNER.with_borrow_mut(|r| {
        if let Mode::Starting(w) | Mode::Ready(w) = &r.mode {
            w.terminate();
        }
        r.mode = Mode::Failed;
        std::mem::take(&mut r.waiting)
    });
    leptos::logging::warn!("the simulation worker failed; simulating on the page");
    for (_, (s, done, _)) in owed {
        done(compute(&s));
    }
}

fn on_message(ev: MessageEvent) {
    let arrived = epoch_ms();
    let data = ev.data();
    if Reflect::get(&data, &"ready".into()).is_ok_and(|v| v.is_truthy()) {
        RUNNER.with_borrow_mut(|r| {
            if let Mode::Starting(w) = std::mem::replace(&mut r.mode, Mode::Local) {
                r.mode = Mode::Ready(w);
            }
        });
        return;
    }
    let Some(id) = Reflect::get(&data, &"id".into())
        .ok()
        .and_then(|v| v.as_f64())
    else {
        return;
    };
    let Some((_, done, posted)) = RUNNER.with_borrow_mut(|r| r.waiting.remove(&(id as u32))) else {
        return;
    };
    let reply = decode_reply(&data).map(|mut o| {
        let stamp = |key| get(&data, key).as_f64().unwrap_or(arrived);
        let (received, replied) = (stamp("received_at"), stamp("replied_at"));
        o.trip = Trip {
            to_worker: received - posted,
            in_worker: replied - received,
            from_worker: arrived - replied,
            unpack: epoch_ms() - arrived,
        };
        o
    });
    done(reply);
}

fn get(obj: &JsValue, key: &str) -> JsValue {
    Reflect::get(obj, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
}

fn decode_reply(data: &JsValue) -> Result<Outcome, String> {
    if let Some(e) = get(data, "error").as_string() {
        return Err(e);
    }
    let metrics: Metrics =
        serde_json::from_str(&get(data, "metrics").as_string().unwrap_or_default())
            .map_err(|e| format!("the simulation worker sent bad metrics: {e}"))?;
    let columns = get(data, "columns")
        .dyn_into::<Array>()
        .map_err(|_| "the simulation worker sent no trace".to_string())?
        .iter()
        .map(|c| c.dyn_into::<Float64Array>().map(|a| a.to_vec()))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| "the simulation worker sent a bad trace column".to_string())?;
    let trace = Trace::from_columns(columns)
        .map_err(|e| format!("the simulation worker sent a bad trace: {e}"))?;
    Ok(Outcome {
        trace,
        metrics,
        sim_ms: get(data, "sim_ms").as_f64().unwrap_or(0.0),
        metrics_ms: get(data, "metrics_ms").as_f64().unwrap_or(0.0),
        in_worker: true,
        trip: Trip::default(),
    })
}

/// A module worker from a small blob script that imports this page's module, instantiates
/// its wasm and calls [`xytune_worker_main`].
fn spawn() -> Option<Worker> {
    let window = web_sys::window()?;
    let doc = window.document()?;
    let href = |sel: &str| -> Option<String> {
        let rel = doc.query_selector(sel).ok()??.get_attribute("href")?;
        Some(
            Url::new_with_base(&rel, &window.location().href().ok()?)
                .ok()?
                .href(),
        )
    };
    let js = href("link[rel=modulepreload][href$='.js']")?;
    let wasm = href("link[rel=preload][href$='.wasm']")?;
    // The first message is the page's compiled module, so the worker instantiates it
    // instead of fetching and compiling the wasm again; the URL is the fallback. (If the
    // worker cannot start at all, it never says it is ready and runs stay on the page.)
    let source = format!(
        "import init, {{ xytune_worker_main }} from {js:?};\n\
         self.onmessage = async (e) => {{\n\
           await init({{ module_or_path: e.data instanceof WebAssembly.Module ? e.data : {wasm:?} }});\n\
           xytune_worker_main();\n\
         }};\n"
    );
    let bag = BlobPropertyBag::new();
    bag.set_type("text/javascript");
    let blob = Blob::new_with_str_sequence_and_options(&Array::of1(&source.into()), &bag).ok()?;
    let url = Url::create_object_url_with_blob(&blob).ok()?;
    let options = WorkerOptions::new();
    options.set_type(WorkerType::Module);
    options.set_name("xytune-simulation");
    let worker = Worker::new_with_options(&url, &options).ok()?;
    worker.post_message(&wasm_bindgen::module()).ok()?;
    Some(worker)
}

/// The worker's side: answer each `{id, token}` with `{id, metrics, columns, sim_ms,
/// metrics_ms, received_at, replied_at}` or `{id, error, …}` (times in ms since the epoch). Called by the worker's script once the module is
/// loaded; the page's `main` does not mount the app there (a worker has no window).
#[wasm_bindgen]
pub fn xytune_worker_main() {
    let scope: DedicatedWorkerGlobalScope = js_sys::global().unchecked_into();
    let reply_to = scope.clone();
    let handler = Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| {
        let received = epoch_ms();
        let data = ev.data();
        let reply = Object::new();
        let _ = Reflect::set(&reply, &"id".into(), &get(&data, "id"));
        let transfer = Array::new();
        let outcome = get(&data, "token")
            .as_string()
            .ok_or_else(|| "the request has no scenario".to_string())
            .and_then(|t| Scenario::from_token(&t).map_err(|e| e.to_string()))
            .and_then(|s| compute(&s));
        match outcome {
            Ok(o) => {
                let columns: Array = o
                    .trace
                    .columns()
                    .iter()
                    .map(|c| {
                        let a = Float64Array::from(c.as_slice());
                        transfer.push(&a.buffer());
                        JsValue::from(a)
                    })
                    .collect();
                let metrics = serde_json::to_string(&o.metrics).unwrap_or_default();
                let _ = Reflect::set(&reply, &"metrics".into(), &metrics.into());
                let _ = Reflect::set(&reply, &"columns".into(), &columns);
                let _ = Reflect::set(&reply, &"sim_ms".into(), &o.sim_ms.into());
                let _ = Reflect::set(&reply, &"metrics_ms".into(), &o.metrics_ms.into());
            }
            Err(e) => {
                let _ = Reflect::set(&reply, &"error".into(), &e.into());
            }
        }
        let _ = Reflect::set(&reply, &"received_at".into(), &received.into());
        let _ = Reflect::set(&reply, &"replied_at".into(), &epoch_ms().into());
        let _ = reply_to.post_message_with_transfer(&reply, &transfer);
    });
    scope.set_onmessage(Some(handler.as_ref().unchecked_ref()));
    handler.forget();
    let ready = Object::new();
    let _ = Reflect::set(&ready, &"ready".into(), &JsValue::TRUE);
    let _ = scope.post_message(&ready);
}
