//! Where a simulation runs: in the dedicated Web Worker `xytune-worker` (its own wasm
//! binary, optimised for speed; see `worker/`), so that the page keeps answering input
//! however long a scenario takes; in the calling thread when no worker can be started
//! (headless component tests, which serve no worker, or a browser without module
//! workers).
//!
//! The protocol (the scenario as exact JSON; the trace's columns as transferred
//! `Float64Array`s, then the metrics as JSON in a second message) is in the worker
//! crate's library, so a run in the worker is bit-identical to one on the page. A run
//! reaches its caller before its scores: the page draws it while the worker scores it.

use std::cell::RefCell;
use std::collections::BTreeMap;

use wasm_bindgen::prelude::*;
use web_sys::{MessageEvent, Url, Worker, WorkerOptions, WorkerType};
use xytune_core::scenario::Scenario;
use xytune_core::sim::Trace;
use xytune_worker::{epoch_ms, Computed, Message, Unpacking};
pub use xytune_worker::{now_ms, Scores};

/// A finished simulation: its trace and how long it took (ms). Its [`Scores`] follow.
#[derive(Debug)]
pub struct Outcome {
    /// The samples.
    pub trace: Trace,
    /// Duration of the simulation, ms.
    pub sim_ms: f64,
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
    /// In the worker: decoding the request, the run, packing the reply.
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
            sim_ms: c.sim_ms,
            reused: c.reused,
            in_worker,
            trip: Trip::default(),
        }
    }
}

/// Simulate `s` and score it, here and now.
pub fn compute(s: &Scenario) -> Result<(Outcome, Scores), String> {
    xytune_worker::compute(s).map(|(c, scores)| (Outcome::of(c, false), scores))
}

type Done = Box<dyn FnOnce(Result<Outcome, String>)>;
type Scored = Box<dyn FnOnce(Result<Scores, String>)>;

/// A request posted to the worker and not answered yet.
struct Waiting {
    scenario: Scenario,
    done: Done,
    scored: Scored,
    /// When it was posted ([`epoch_ms`]).
    posted: f64,
    /// Its scores, if they came while its run was still being unpacked.
    scores: Option<Result<Scores, String>>,
}

/// Hand a run and then its scores to their callbacks (no scores after an error).
fn deliver(outcome: Result<(Outcome, Scores), String>, done: Done, scored: Scored) {
    match outcome {
        Ok((o, scores)) => {
            done(Ok(o));
            scored(Ok(scores));
        }
        Err(e) => done(Err(e)),
    }
}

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
    /// Requests sent to the worker whose run has not come yet, by id (in sending order).
    waiting: BTreeMap<u32, Waiting>,
    /// Runs handed over whose scores have not come yet, by id.
    scoring: BTreeMap<u32, (Scenario, Scored)>,
}

thread_local! {
    static RUNNER: RefCell<Runner> = const {
        RefCell::new(Runner {
            mode: Mode::Local,
            next_id: 0,
            waiting: BTreeMap::new(),
            scoring: BTreeMap::new(),
        })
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

/// Run `s`: hand the outcome to `done`, then (after a run, not after an error) its scores
/// to `scored`; later, from the worker, or at once in this thread when there is no worker.
pub fn request(
    s: &Scenario,
    done: impl FnOnce(Result<Outcome, String>) + 'static,
    scored: impl FnOnce(Result<Scores, String>) + 'static,
) {
    let (done, scored): (Done, Scored) = (Box::new(done), Box::new(scored));
    let sent = RUNNER.with_borrow_mut(|r| {
        let Mode::Ready(worker) = &r.mode else {
            return Err((done, scored));
        };
        let id = r.next_id;
        if worker.post_message(&xytune_worker::request(id, s)).is_err() {
            return Err((done, scored));
        }
        r.next_id = r.next_id.wrapping_add(1);
        let waiting = Waiting {
            scenario: s.clone(),
            done,
            scored,
            posted: epoch_ms(),
            scores: None,
        };
        r.waiting.insert(id, waiting);
        Ok(())
    });
    if let Err((done, scored)) = sent {
        deliver(compute(s), done, scored);
    }
}

/// The worker failed to load or crashed: run what it still owed here, and stop using it.
fn fail() {
    let (waiting, scoring) = RUNNER.with_borrow_mut(|r| {
        if let Mode::Starting(w) | Mode::Ready(w) = &r.mode {
            w.terminate();
        }
        r.mode = Mode::Failed;
        (
            std::mem::take(&mut r.waiting),
            std::mem::take(&mut r.scoring),
        )
    });
    leptos::logging::warn!("the simulation worker failed; simulating on the page");
    for (_, (s, scored)) in scoring {
        scored(compute(&s).map(|(_, scores)| scores));
    }
    for (_, w) in waiting {
        deliver(compute(&w.scenario), w.done, w.scored);
    }
}

/// Samples of a reply's trace copied per task: a default run's (22 columns of 10 000) in
/// one go; a long run's over several tasks, so that the page keeps painting meanwhile.
pub const COPY_PER_TASK: usize = 400_000;

fn on_message(ev: MessageEvent) {
    let arrived = epoch_ms();
    match xytune_worker::read(&ev.data()) {
        Some(Message::Ready) => RUNNER.with_borrow_mut(|r| {
            if let Mode::Starting(w) = std::mem::replace(&mut r.mode, Mode::Local) {
                r.mode = Mode::Ready(w);
            }
        }),
        Some(Message::Run(unpacking)) => unpack_in_steps(unpacking, arrived),
        Some(Message::Scores(id, scores)) => {
            let scores = *scores;
            // A long run's scores can come while its trace is still being unpacked.
            let scored = RUNNER.with_borrow_mut(|r| match r.waiting.get_mut(&id) {
                Some(w) => {
                    w.scores = Some(scores);
                    None
                }
                None => r.scoring.remove(&id).map(|(_, scored)| (scored, scores)),
            });
            if let Some((scored, scores)) = scored {
                scored(scores);
            }
        }
        // Evaluations go to the tuning pool's workers only (`crate::tune_pool`).
        Some(Message::Evaluation(..)) | None => {}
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
    let Some(w) = RUNNER.with_borrow_mut(|r| r.waiting.remove(&reply.id)) else {
        return;
    };
    let received = reply.received_at.unwrap_or(arrived);
    let replied = reply.replied_at.unwrap_or(arrived);
    let outcome = reply.outcome.map(|c| Outcome {
        trip: Trip {
            to_worker: received - w.posted,
            in_worker: replied - received,
            from_worker: arrived - replied,
            unpack: epoch_ms() - arrived,
        },
        ..Outcome::of(c, true)
    });
    let ok = outcome.is_ok();
    match (ok, w.scores) {
        (true, Some(scores)) => {
            (w.done)(outcome);
            (w.scored)(scores);
        }
        (true, None) => {
            RUNNER.with_borrow_mut(|r| r.scoring.insert(reply.id, (w.scenario, w.scored)));
            (w.done)(outcome);
        }
        (false, _) => (w.done)(outcome),
    }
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
