//! Where a tune's candidates are evaluated: a pool of tuning workers, separate from the
//! live simulation worker ([`crate::worker_client`]) so that editing keeps working during
//! a tune. The pool has `min(navigator.hardwareConcurrency − 1, 4)` workers, at least one,
//! each an instance of the simulation worker's binary (it answers `evaluate` requests: see
//! `xytune_worker::evaluation`), started at the first tune. When none can start (the
//! headless component tests serve no worker), or all have failed, the evaluations happen
//! on the page, one per task, so the page still answers input between them (slowly).
//!
//! Evaluation is a pure function of the spec and the candidate (`tune::evaluate`), so it
//! gives the same bits in any worker or on the page: which worker evaluates what, and in
//! which order they come back, does not change a tune (see [`crate::tuning::Driver`]).

use std::cell::RefCell;
use std::collections::{BTreeMap, VecDeque};
use std::rc::Rc;
use std::sync::Arc;
use std::time::Duration;

use leptos::prelude::{GetValue as _, SetValue as _, StoredValue};
use wasm_bindgen::prelude::*;
use web_sys::{MessageEvent, Url, Worker, WorkerOptions, WorkerType};
use xytune_core::tune::{Evaluation, TuneSpec};
use xytune_worker::Message;

/// Most tuning workers.
pub const MAX_WORKERS: usize = 4;
/// How long the pool waits for a worker to load before it evaluates on the page.
pub const START_TIMEOUT: Duration = Duration::from_secs(15);

type Reply = Rc<dyn Fn(usize, Result<Evaluation, String>)>;

/// One evaluation asked for.
struct Job {
    /// The tune it belongs to.
    ticket: u64,
    /// Its number in the tune.
    index: usize,
    /// The tune's spec as JSON, shared by its jobs.
    spec: Arc<str>,
    /// The candidate as JSON.
    scenario: String,
    reply: Reply,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Starting,
    Idle,
    /// Evaluating request `id`.
    Busy(u32),
    Failed,
}

struct Slot {
    worker: Worker,
    state: State,
}

#[derive(Default)]
struct Pool {
    slots: Vec<Slot>,
    started: bool,
    queue: VecDeque<Job>,
    /// Jobs sent to a worker, by request id.
    out: BTreeMap<u32, Job>,
    next_id: u32,
    /// Whether a task evaluating on the page is scheduled.
    local_scheduled: bool,
    /// Cancelled tunes (their replies are dropped).
    cancelled: Vec<u64>,
}

thread_local! {
    static POOL: RefCell<Pool> = RefCell::new(Pool::default());
    static TICKETS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// A ticket no tune on this page has had: the Tune button's tunes and the fair
/// comparison's share the pool, so their tickets (what [`cancel`] drops) must differ.
fn new_ticket() -> u64 {
    TICKETS.with(|t| {
        let n = t.get() + 1;
        t.set(n);
        n
    })
}

/// The pool's size on this machine: `min(hardwareConcurrency − 1, 4)`, at least 1.
pub fn pool_size() -> usize {
    let cores = web_sys::window()
        .map(|w| w.navigator().hardware_concurrency())
        .filter(|c| c.is_finite() && *c >= 1.0)
        .unwrap_or(2.0) as usize;
    cores.saturating_sub(1).clamp(1, MAX_WORKERS)
}

/// Workers that have loaded and not failed.
pub fn workers_ready() -> usize {
    POOL.with_borrow(|p| {
        p.slots
            .iter()
            .filter(|s| matches!(s.state, State::Idle | State::Busy(_)))
            .count()
    })
}

/// Where evaluations happen now: `"workers"`, `"starting"` or `"page"`.
pub fn mode() -> &'static str {
    POOL.with_borrow(|p| {
        if p.slots
            .iter()
            .any(|s| matches!(s.state, State::Idle | State::Busy(_)))
        {
            "workers"
        } else if p.slots.iter().any(|s| s.state == State::Starting) {
            "starting"
        } else {
            "page"
        }
    })
}

/// Start the pool's workers, once (nothing where no worker can start).
fn start() {
    if POOL.with_borrow(|p| p.started) {
        return;
    }
    POOL.with_borrow_mut(|p| p.started = true);
    for k in 0..pool_size() {
        let Some(worker) = spawn(k) else { break };
        let on_message = Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| {
            on_message(k, ev);
        });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        on_message.forget();
        let on_error = Closure::<dyn FnMut(web_sys::Event)>::new(move |_| fail(k));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        on_error.forget();
        POOL.with_borrow_mut(|p| {
            p.slots.push(Slot {
                worker,
                state: State::Starting,
            });
        });
    }
    let started = POOL.with_borrow(|p| p.slots.len());
    if started > 0 {
        leptos::prelude::set_timeout(
            || {
                let late: Vec<usize> = POOL.with_borrow(|p| {
                    (0..p.slots.len())
                        .filter(|&k| p.slots[k].state == State::Starting)
                        .collect()
                });
                for k in late {
                    leptos::logging::warn!("tuning worker {k} did not load in time");
                    fail(k);
                }
            },
            START_TIMEOUT,
        );
    }
}

/// Evaluate `jobs` (candidate number and scenario) of tune `ticket`, whose spec is
/// `spec`: each result goes to `reply` with its number, in whatever order they finish.
fn submit(
    ticket: u64,
    spec: &Arc<str>,
    jobs: Vec<(usize, String)>,
    reply: Rc<dyn Fn(usize, Result<Evaluation, String>)>,
) {
    start();
    POOL.with_borrow_mut(|p| {
        for (index, scenario) in jobs {
            p.queue.push_back(Job {
                ticket,
                index,
                spec: spec.clone(),
                scenario,
                reply: reply.clone(),
            });
        }
    });
    dispatch();
}

/// One session's claim on the pool (the Tune panel's tune, the fair comparison): the
/// ticket of its run in flight. Closing it drops the run's queued jobs and every reply
/// still to come, so a cancelled run never reaches its session.
#[derive(Debug, Clone, Copy)]
pub struct Lane(StoredValue<u64>);

impl Default for Lane {
    fn default() -> Self {
        Lane(StoredValue::new(0))
    }
}

impl Lane {
    /// Start a run: its ticket, which [`Lane::submit`] takes.
    pub fn open(&self) -> u64 {
        let t = new_ticket();
        self.0.set_value(t);
        t
    }

    /// Drop the run in flight.
    pub fn close(&self) {
        cancel(self.0.get_value());
        self.0.set_value(new_ticket());
    }

    /// Evaluate `jobs` (number and scenario) of run `ticket` under `spec` (JSON); each
    /// result goes to `reply`, in whatever order they finish, while the run is the lane's
    /// (not after [`Lane::close`], nor once the page is gone).
    pub fn submit(
        &self,
        ticket: u64,
        spec: &Arc<str>,
        jobs: impl IntoIterator<Item = (usize, xytune_core::scenario::Scenario)>,
        reply: impl Fn(usize, Result<Evaluation, String>) + 'static,
    ) {
        let lane = self.0;
        let reply = Rc::new(move |index: usize, r: Result<Evaluation, String>| {
            if lane.try_get_value() == Some(ticket) {
                reply(index, r);
            }
        });
        let jobs = jobs
            .into_iter()
            .map(|(i, s)| (i, serde_json::to_string(&s).unwrap_or_default()))
            .collect();
        submit(ticket, spec, jobs, reply);
    }
}

/// Drop tune `ticket`'s jobs: those queued are not evaluated, and the results of those
/// being evaluated are not delivered.
fn cancel(ticket: u64) {
    POOL.with_borrow_mut(|p| {
        p.queue.retain(|j| j.ticket != ticket);
        p.cancelled.push(ticket);
        if p.cancelled.len() > 64 {
            p.cancelled.remove(0);
        }
    });
}

/// The spec as the JSON the workers read.
pub fn spec_json(spec: &TuneSpec) -> Arc<str> {
    serde_json::to_string(spec).unwrap_or_default().into()
}

/// Hand queued jobs to idle workers; with no worker alive, evaluate on the page.
fn dispatch() {
    let local = POOL.with_borrow_mut(|p| {
        let Pool {
            slots,
            queue,
            out,
            next_id,
            ..
        } = p;
        for slot in slots.iter_mut().filter(|s| s.state == State::Idle) {
            let Some(job) = queue.pop_front() else { break };
            let id = *next_id;
            *next_id = next_id.wrapping_add(1);
            let msg = xytune_worker::evaluate_request(id, &job.spec, &job.scenario);
            if slot.worker.post_message(&msg).is_ok() {
                slot.state = State::Busy(id);
                out.insert(id, job);
            } else {
                queue.push_front(job);
                slot.state = State::Failed;
                slot.worker.terminate();
            }
        }
        let alive = slots.iter().any(|s| s.state != State::Failed);
        let go = !alive && !queue.is_empty() && !p.local_scheduled;
        if go {
            p.local_scheduled = true;
        }
        go
    });
    if local {
        leptos::prelude::set_timeout(evaluate_one_here, Duration::ZERO);
    }
}

/// Evaluate the next queued job on the page, then yield to the event loop.
fn evaluate_one_here() {
    let job = POOL.with_borrow_mut(|p| {
        p.local_scheduled = false;
        p.queue.pop_front()
    });
    if let Some(job) = job {
        let result = xytune_worker::evaluate_texts(&job.spec, &job.scenario);
        deliver(job, result);
    }
    dispatch();
}

fn deliver(job: Job, result: Result<Evaluation, String>) {
    let cancelled = POOL.with_borrow(|p| p.cancelled.contains(&job.ticket));
    if !cancelled {
        (job.reply)(job.index, result);
    }
}

fn on_message(k: usize, ev: MessageEvent) {
    match xytune_worker::read(&ev.data()) {
        Some(Message::Ready) => POOL.with_borrow_mut(|p| {
            if let Some(s) = p.slots.get_mut(k).filter(|s| s.state == State::Starting) {
                s.state = State::Idle;
            }
        }),
        Some(Message::Evaluation(id, result)) => {
            let job = POOL.with_borrow_mut(|p| {
                if let Some(s) = p.slots.get_mut(k).filter(|s| s.state == State::Busy(id)) {
                    s.state = State::Idle;
                }
                p.out.remove(&id)
            });
            if let Some(job) = job {
                deliver(job, result);
            }
        }
        _ => return,
    }
    dispatch();
}

/// Worker `k` failed: its job goes back to the front of the queue.
fn fail(k: usize) {
    POOL.with_borrow_mut(|p| {
        let Some(slot) = p.slots.get_mut(k) else {
            return;
        };
        if let State::Busy(id) = slot.state {
            if let Some(job) = p.out.remove(&id) {
                p.queue.push_front(job);
            }
        }
        slot.state = State::Failed;
        slot.worker.terminate();
    });
    dispatch();
}

/// Tuning worker `k`, from the simulation worker's script (`<meta name="xytune-worker">`).
fn spawn(k: usize) -> Option<Worker> {
    let doc = web_sys::window()?.document()?;
    let script = doc
        .query_selector("meta[name=xytune-worker]")
        .ok()??
        .get_attribute("content")?;
    let url = Url::new_with_base(&script, &doc.base_uri().ok()??).ok()?;
    let options = WorkerOptions::new();
    options.set_type(WorkerType::Module);
    options.set_name(&format!("xytune-tuning-{k}"));
    Worker::new_with_options(&url.href(), &options).ok()
}
