//! Native tuning: a [`Tuner`]'s candidates evaluated in a rayon pool.
//!
//! The pool only changes where candidates are evaluated: every evaluation is a pure
//! function of the spec and the candidate, and the tuner takes the values in candidate
//! order, so a tune gives the same result, bit for bit, on any number of threads.

use rayon::prelude::*;
use xytune_core::scenario::Scenario;
use xytune_core::tune::{evaluate, Evaluation, TuneSpec, Tuner};

/// Run `tuner` to the end of its budget, each generation evaluated in `pool`;
/// `progress` is called after each generation is told.
pub fn run_in_pool(tuner: &mut Tuner, pool: &rayon::ThreadPool, mut progress: impl FnMut(&Tuner)) {
    let spec = tuner.spec().clone();
    while !tuner.is_done() {
        let candidates = tuner.ask();
        let values: Vec<f64> = pool.install(|| {
            candidates
                .par_iter()
                .map(|c| evaluate(&spec, &c.scenario).objective)
                .collect()
        });
        // One value per candidate asked, in order: tell cannot refuse them.
        if tuner.tell(&values).is_err() {
            break;
        }
        progress(tuner);
    }
}

/// Evaluate each `(spec, scenario)` pair in `pool`, results in order.
pub fn evaluate_all(pool: &rayon::ThreadPool, jobs: &[(TuneSpec, Scenario)]) -> Vec<Evaluation> {
    pool.install(|| jobs.par_iter().map(|(spec, s)| evaluate(spec, s)).collect())
}

/// A pool of `threads` threads (0: one per core).
pub fn pool(threads: usize) -> Result<rayon::ThreadPool, rayon::ThreadPoolBuildError> {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build()
}
