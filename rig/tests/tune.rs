//! The tuner on a deliberately mistuned scenario (issue #16's acceptance test): it must
//! at least halve the objective within 200 evaluations, and give the same result, bit for
//! bit, on one thread and on two.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use xytune_core::presets;
use xytune_core::tune::{FreeParam, Scale, TuneSpec, Tuner};
use xytune_rig::tuning;

/// The reproduction preset (DFCMACSMC on the circle) with c₁ and η a tenth of their
/// values, cut to 1.5 s so that 200 evaluations stay cheap in a debug build.
fn mistuned() -> TuneSpec {
    let mut base = presets::reproduction();
    base.duration = 1.5;
    base.gains.cmac.c1 = 30.0;
    base.gains.cmac.eta = 10.0;
    let free = vec![
        FreeParam::bounded("gains.cmac.c1", Scale::Log, 10.0, 3000.0),
        FreeParam::bounded("gains.cmac.eta", Scale::Log, 1.0, 1000.0),
        FreeParam::bounded("gains.cmac.r1", Scale::Log, 0.05, 5.0),
        FreeParam::bounded("gains.cmac.switching.phi", Scale::Log, 0.015, 1.5),
    ];
    TuneSpec {
        budget: 200,
        seed: 1,
        ..TuneSpec::new(base, free)
    }
}

fn tune_on(threads: usize) -> Tuner {
    let mut tuner = Tuner::new(mistuned()).unwrap();
    let pool = tuning::pool(threads).unwrap();
    assert_eq!(pool.current_num_threads(), threads);
    tuning::run_in_pool(&mut tuner, &pool, |_| {});
    tuner
}

#[test]
fn the_tuner_halves_a_mistuned_objective_with_the_same_result_on_one_and_two_threads() {
    let one = tune_on(1);
    let two = tune_on(2);
    let start = one.history()[0].best;
    let best = one.best().unwrap();
    println!(
        "mistuned ATE {:.4} µm -> tuned {:.4} µm after {} evaluations; gains {:?}",
        start * 1e6,
        best.objective * 1e6,
        one.evaluations(),
        best.candidate.values
    );
    assert_eq!(one.evaluations(), 200);
    assert!(start < 1e-3, "the start point completes: {start}");
    assert!(
        best.objective <= 0.5 * start,
        "{} is not at most half of {}",
        best.objective,
        start
    );
    let other = two.best().unwrap();
    assert_eq!(best.objective.to_bits(), other.objective.to_bits());
    assert_eq!(best.candidate, other.candidate);
    assert_eq!(one.history(), two.history());
}
