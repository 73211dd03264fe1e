//! The converged plant integrator (issue #16): halving its step moves every index by under
//! 1 % on every preset. The always-on tests run the presets' first seconds; the full-length
//! check over every controller is `#[ignore]`d (it takes minutes in debug):
//!
//! ```text
//! cargo test --release -p xytune-core --test convergence -- --ignored
//! ```
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use xytune_core::integrator::Integrator;
use xytune_core::metrics::Metrics;
use xytune_core::presets;
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_core::sim;

fn indices(s: &Scenario) -> [(&'static str, f64); 6] {
    let trace = sim::run(s).expect("run");
    let curve = s.contour.build().expect("contour");
    let m = Metrics::of(&trace, &curve);
    [
        ("ATE", m.ate),
        ("TESD", m.tesd),
        ("max", m.max),
        ("RMS", m.rms),
        ("contour mean", m.contour_mean),
        ("contour max", m.contour_max),
    ]
}

/// The largest relative change of any index when the sub-step is halved, and its name.
fn worst_change(s: &Scenario) -> (f64, &'static str) {
    let mut half = s.clone();
    half.substep = s.substep / 2.0;
    let (a, b) = (indices(s), indices(&half));
    a.iter()
        .zip(&b)
        .map(|((name, x), (_, y))| ((x - y).abs() / x.abs().max(1e-300), *name))
        .fold((0.0, ""), |w, c| if c.0 > w.0 { c } else { w })
}

fn check(s: &Scenario, label: &str) {
    assert_eq!(s.integrator, Integrator::Exact, "{label}");
    let (worst, index) = worst_change(s);
    assert!(
        worst < 0.01,
        "{label}: halving the sub-step moves {index} by {:.3} %",
        worst * 100.0
    );
}

#[test]
fn halving_the_step_moves_no_index_by_one_percent_on_any_preset() {
    for name in presets::NAMES {
        let mut s = presets::by_name(name).unwrap();
        // The first 1.5 s: the start-up transient (where the max errors are) and a good
        // stretch of tracking, fast enough for a debug build.
        s.duration = 1.5;
        check(&s, name);
    }
}

#[test]
fn the_euler_plant_fails_the_same_check() {
    // The check can fail: the original integrator is not converged at 0.1 ms.
    let mut s = presets::reproduction();
    s.integrator = Integrator::Euler;
    s.duration = 1.5;
    let (worst, index) = worst_change(&s);
    assert!(worst > 0.01, "Euler moved {index} by only {worst}");
}

#[test]
#[ignore = "minutes in debug; run with --release -- --ignored"]
fn full_length_every_preset_and_controller() {
    for name in presets::NAMES {
        for kind in ControllerKind::ALL {
            let s = presets::by_name(name).unwrap().with_controller(kind);
            check(&s, &format!("{name} / {}", kind.id()));
        }
    }
}
