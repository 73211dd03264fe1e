//! The converged plant integrator (issue #16): halving its step does not move the indices.
//!
//! Two facts are checked, on every preset:
//!
//! * With the encoder's quantisation off (the closed loop is then continuous in the plant
//!   state), halving the exact integrator's step moves every index of every controller on the
//!   reproduction conditions by less than 0.1 %. The Euler plant fails the same check.
//! * As shipped (0.5 µm encoder), one encoder count that flips because the plant moved by a
//!   fraction of a nanometre changes the rest of the run, so an index can move by a few per
//!   cent under *any* perturbation, however small: a relative 10⁻⁹ change of a mass or a
//!   friction does it too. Each index must then move by under 1 % when the step is halved,
//!   or by no more than twice the most that such 10⁻⁹ perturbations move it (the run's own
//!   sensitivity floor, measured here on the same scenario).
//!
//! The always-on tests run the first [`CI_DURATION`] seconds of each run (the start-up
//! transient, where the max errors are, and a stretch of tracking), fast enough for a debug
//! build; the full-length versions, every controller on every preset, are `#[ignore]`d
//! (minutes in debug, seconds in release):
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

/// Run length of the always-on tests, s.
const CI_DURATION: f64 = 2.0;

const NAMES: [&str; 6] = ["ATE", "TESD", "max", "RMS", "contour mean", "contour max"];

fn indices(s: &Scenario) -> [f64; 6] {
    let trace = sim::run(s).expect("run");
    let curve = s.contour.build().expect("contour");
    let m = Metrics::of(&trace, &curve);
    [m.ate, m.tesd, m.max, m.rms, m.contour_mean, m.contour_max]
}

fn change(a: &[f64; 6], b: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| (a[i] - b[i]).abs() / a[i].abs().max(1e-300))
}

fn halved(s: &Scenario) -> Scenario {
    let mut h = s.clone();
    h.substep = s.substep / 2.0;
    h
}

/// The largest relative change of each index under relative 10⁻⁹ changes of each axis's
/// mass and static friction, up and down.
fn sensitivity_floor(s: &Scenario, base: &[f64; 6]) -> [f64; 6] {
    let mut floor = [0.0; 6];
    for axis in 0..2 {
        for stiction in [false, true] {
            for e in [1e-9, -1e-9] {
                let mut p = s.clone();
                let a = if axis == 0 {
                    &mut p.plant.x
                } else {
                    &mut p.plant.y
                };
                if stiction {
                    a.stiction *= 1.0 + e;
                } else {
                    a.mass *= 1.0 + e;
                }
                for (f, c) in floor.iter_mut().zip(change(base, &indices(&p))) {
                    *f = f64::max(*f, c);
                }
            }
        }
    }
    floor
}

/// Whether halving the step moves each index by under 1 %, or by at most twice the
/// sensitivity floor; `Err` names the first index that moves more.
fn converged(s: &Scenario) -> Result<(), String> {
    let base = indices(s);
    let moved = change(&base, &indices(&halved(s)));
    if moved.iter().all(|&m| m < 0.01) {
        return Ok(());
    }
    let floor = sensitivity_floor(s, &base);
    for i in 0..6 {
        if moved[i] >= 0.01 && moved[i] > 2.0 * floor[i] {
            return Err(format!(
                "{} moved {:.3} % with the step halved, its 10⁻⁹ sensitivity floor is {:.3} %",
                NAMES[i],
                moved[i] * 100.0,
                floor[i] * 100.0
            ));
        }
    }
    Ok(())
}

fn unquantised(name: &str, duration: Option<f64>) -> Scenario {
    let mut s = shortened(name, duration);
    s.sensing.resolution = 0.0;
    s
}

/// The preset `name`, its run cut to `duration` if one is given.
fn shortened(name: &str, duration: Option<f64>) -> Scenario {
    let mut s = presets::by_name(name).unwrap();
    if let Some(d) = duration {
        s.duration = d;
    }
    s
}

fn check_unquantised(duration: Option<f64>) {
    for name in REPRODUCTION_CONDITIONS {
        for kind in ControllerKind::ALL {
            let s = unquantised(name, duration).with_controller(kind);
            assert_eq!(s.integrator, Integrator::Exact);
            let moved = change(&indices(&s), &indices(&halved(&s)));
            for (i, m) in moved.iter().enumerate() {
                assert!(
                    *m < 1e-3,
                    "{name} / {}: {} moved {:.4} %",
                    kind.id(),
                    NAMES[i],
                    m * 100.0
                );
            }
        }
    }
}

/// The presets on the reproduction conditions (the paper's plant, no disturbance).
const REPRODUCTION_CONDITIONS: [&str; 5] = ["reproduction", "circle", "bowknot", "heart", "star"];

#[test]
fn without_quantisation_halving_the_step_moves_no_index_by_a_thousandth() {
    check_unquantised(Some(CI_DURATION));
}

#[test]
#[ignore = "minutes in debug; run with --release -- --ignored"]
fn without_quantisation_full_length() {
    check_unquantised(None);
}

#[test]
fn without_quantisation_the_euler_plant_moves_by_more() {
    // The check above can fail: the original integrator moves ATE by percent.
    let mut s = unquantised("reproduction", Some(CI_DURATION));
    s.integrator = Integrator::Euler;
    let moved = change(&indices(&s), &indices(&halved(&s)));
    assert!(moved[0] > 0.01, "Euler moved ATE by only {}", moved[0]);
}

#[test]
fn halving_the_step_is_within_one_percent_or_the_sensitivity_floor_on_every_preset() {
    for name in presets::NAMES {
        let s = shortened(name, Some(CI_DURATION));
        assert_eq!(s.integrator, Integrator::Exact);
        if let Err(e) = converged(&s) {
            panic!("{name}: {e}");
        }
    }
}

#[test]
fn the_euler_plant_fails_the_floor_check() {
    let mut s = shortened("reproduction", Some(CI_DURATION));
    s.integrator = Integrator::Euler;
    assert!(converged(&s).is_err());
}

#[test]
#[ignore = "minutes in debug; run with --release -- --ignored"]
fn every_preset_and_controller_is_within_one_percent_or_the_floor() {
    let mut failed = Vec::new();
    for name in presets::NAMES {
        for kind in ControllerKind::ALL {
            let s = presets::by_name(name).unwrap().with_controller(kind);
            if let Err(e) = converged(&s) {
                failed.push(format!("{name} / {}: {e}", kind.id()));
            }
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}
