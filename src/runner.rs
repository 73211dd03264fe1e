//! Where a simulation runs: in the dedicated Web Worker `xytune-worker` (its own wasm
//! binary, optimised for speed; see `worker/`), so that the page keeps answering input
//! however long a scenario takes; in the calling thread when no worker can be started
//! (headless component tests, which serve no worker, or a browser without module
//! workers).
//!
//! The protocol (the scenario as exact JSON; the trace's columns as transferred
//! `Float64Array`s and the metrics as JSON) is in the worker crate's library, so a run
//! in the worker is bit-identical to one on the page.

use std::cell::RefCell;
use std::collections::BTreeMap;

use wasm_bindgen::prelude::*;
use web_sys::{MessageEvent, Url, Worker, WorkerOptions, WorkerType};
use xytune_core::metrics::Metrics;
use xytune_core::scenario::Scenario;
use xytune_core::sim::Trace;
pub use xytune_worker::now_ms;
use xytune_worker::{epoch_ms, Computed, Unpacking};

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
    /// Periods taken unchanged from the previous run of the same thread.
    pub reused: usize,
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
    /// Unpacking the reply here (a long run's over several tasks: [`COPY_PER_TASK`]).
    pub unpack: f64,
}

impl Outcome {
    fn of(c: Computed, in_worker: bool) -> Self {
        Outcome {
            trace: c.trace,
            metrics: c.metrics,
            sim_ms: c.sim_ms,
            metrics_ms: c.metrics_ms,
            reused: c.reused,
            in_worker,
            trip: Trip::default(),
        }
    }
}

/// Simulate `s` and compute its metrics, here and now.
pub fn compute(s: &Scenario) -> Result<Outcome, String> {
    xytune_worker::compute(s).map(|c| Outcome::of(c, false))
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
        if worker.post_message(&xytune_worker::request(id, s)).is_err() {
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

/// Samples of a reply's trace copied per task: a default run's (22 columns of 10 000) in
/// one go; a long run's over several tasks, so that the page keeps painting meanwhile.
pub const COPY_PER_TASK: usize = 400_000;

fn on_message(ev: MessageEvent) {
    let arrived = epoch_ms();
    let data = ev.data();
    if xytune_worker::is_ready(&data) {
        RUNNER.with_borrow_mut(|r| {
            if let Mode::Starting(w) = std::mem::replace(&mut r.mode, Mode::Local) {
                r.mode = Mode::Ready(w);
            }
        });
        return;
    }
    if let Some(unpacking) = Unpacking::of(&data) {
        unpack_in_steps(unpacking, arrived);
    }
}

/// Copy the reply's trace [`COPY_PER_TASK`] samples per task, then hand it over.
fn unpack_in_steps(mut unpacking: Unpacking, arrived: f64) {
    if unpacking.samples_left() > COPY_PER_TASK {
        unpacking.step(COPY_PER_TASK);
        leptos::prelude::set_timeout(
            move || unpack_in_steps(unpacking, arrived),
            std::time::Duration::ZERO,
        );
        return;
    }
    let reply = unpacking.finish();
    let Some((_, done, posted)) = RUNNER.with_borrow_mut(|r| r.waiting.remove(&reply.id)) else {
        return;
    };
    let received = reply.received_at.unwrap_or(arrived);
    let replied = reply.replied_at.unwrap_or(arrived);
    done(reply.outcome.map(|c| Outcome {
        trip: Trip {
            to_worker: received - posted,
            in_worker: replied - received,
            from_worker: arrived - replied,
            unpack: epoch_ms() - arrived,
        },
        ..Outcome::of(c, true)
    }));
}

/// The worker, from the script that `<meta name="xytune-worker">` names (trunk's loader
/// shim for the worker binary, next to the page). Only the page trunk builds has it;
/// elsewhere runs stay in this thread.
fn spawn() -> Option<Worker> {
    let doc = web_sys::window()?.document()?;
    let script = doc
        .query_selector("meta[name=xytune-worker]")
        .ok()??
        .get_attribute("content")?;
    let url = Url::new_with_base(&script, &doc.base_uri().ok()??).ok()?;
    let options = WorkerOptions::new();
    options.set_type(WorkerType::Module);
    options.set_name("xytune-simulation");
    Worker::new_with_options(&url.href(), &options).ok()
}
