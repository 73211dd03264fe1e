//! Iterative learning control over simulated trials: off changes nothing, trials draw
//! fresh noise, learning removes what repeats and not what does not, and the guard keeps
//! the best trial. Each learning test prints its per-trial figures (`--nocapture`).
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use xytune_core::ilc::trials::{self, Step, Trials};
use xytune_core::ilc::{FeedForward, IlcLaw, IlcSpec};
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_core::sim;

/// The robustness preset on `contour` with `controller`, its band-limited noise off.
fn quiet(contour: ContourPreset, controller: ControllerKind) -> Scenario {
    let mut s = presets::robustness().with_contour(contour);
    s.disturbance.noise_std = [0.0, 0.0];
    s.controller = controller;
    s
}

fn series(mut s: Scenario, spec: IlcSpec) -> Trials {
    s.ilc = Some(spec);
    trials::run(&s).unwrap()
}

/// Print a series' ATE and largest contour error per trial, µm.
fn print(label: &str, t: &Trials) {
    let fmt = |f: fn(&xytune_core::metrics::Metrics) -> f64| {
        t.metrics
            .iter()
            .map(|m| format!("{:7.2}", f(m) * 1e6))
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!("{label:28} ATE µm        {}", fmt(|m| m.ate));
    println!("{label:28} contour max µm {}", fmt(|m| m.contour_max));
}

/// Fraction by which the last trial lowered `f` from the first.
fn drop(t: &Trials, f: fn(&xytune_core::metrics::Metrics) -> f64) -> f64 {
    1.0 - f(t.metrics.last().unwrap()) / f(&t.metrics[0])
}

#[test]
fn without_an_ilc_section_a_run_is_todays() {
    for name in presets::NAMES
        .into_iter()
        .filter(|n| *n != "robustness-ilc")
    {
        let s = presets::by_name(name).unwrap();
        assert!(s.ilc.is_none());
        assert!(!s.to_json().contains("\"ilc\""), "{name}");
        let t = trials::run(&s).unwrap();
        assert_eq!(t.metrics.len(), 1);
        assert_eq!(t.last, sim::run(&s).unwrap(), "{name}");
    }
}

#[test]
fn each_trial_draws_fresh_noise_and_repeats_the_rest() {
    let frozen = IlcSpec {
        trials: 3,
        law: IlcLaw::ModelInverse { fraction: 0.0 },
        ..IlcSpec::default()
    };
    // Noise on: the first trial is today's run, the others differ from it and each other.
    let noisy = presets::robustness();
    let t = series(noisy.clone(), frozen);
    let plain = sim::run(&noisy).unwrap();
    assert_eq!(
        t.metrics[0].ate,
        trials::run(&noisy).unwrap().metrics[0].ate
    );
    let ates: Vec<f64> = t.metrics.iter().map(|m| m.ate).collect();
    assert!(ates[0] != ates[1] && ates[1] != ates[2], "{ates:?}");
    assert_ne!(t.last.x, plain.x);
    // Noise off, nothing learned: every trial is the same run.
    let t = series(quiet(ContourPreset::Circle, ControllerKind::PidFf), frozen);
    assert!(t.metrics.iter().all(|m| *m == t.metrics[0]));
}

#[test]
fn learning_removes_a_repeatable_error() {
    // SMC on the mismatched plant lags by hundreds of µm, and PID+FF without the backlash
    // has no limit cycle: what is left is repeatable, and ILC removes it.
    for contour in ContourPreset::ALL {
        for controller in [ControllerKind::Smc, ControllerKind::PidFf] {
            let mut s = quiet(contour, controller);
            if controller == ControllerKind::PidFf {
                s.plant.x.backlash = 0.0;
                s.plant.y.backlash = 0.0;
            }
            let t = series(s, IlcSpec::default());
            print(&format!("{} {}", contour.name(), controller.id()), &t);
            assert!(
                drop(&t, |m| m.ate) >= 0.8,
                "ATE fell {:.3}",
                drop(&t, |m| m.ate)
            );
            assert!(drop(&t, |m| m.contour_max) >= 0.5);
            for w in t.metrics.windows(2) {
                assert!(
                    w[1].ate <= 1.05 * w[0].ate,
                    "{} then {}",
                    w[0].ate,
                    w[1].ate
                );
            }
            assert_eq!(t.guarded_at, None);
        }
    }
}

#[test]
fn a_limit_cycle_is_not_learned_away() {
    // With the 0.02 A backlash, PID+FF and DFCMACSMC oscillate at about 60 Hz on this
    // preset: a self-excited cycle, not a repeated error. ILC lowers the glitches at the
    // velocity reversals (the contour error's peaks) but leaves the cycle, the ATE's floor.
    for contour in ContourPreset::ALL {
        for controller in [ControllerKind::PidFf, ControllerKind::Dfcmacsmc] {
            let t = series(quiet(contour, controller), IlcSpec::default());
            print(&format!("{} {}", contour.name(), controller.id()), &t);
            let best = &t.metrics[t.best];
            assert!(best.ate <= t.metrics[0].ate);
            assert!(drop(&t, |m| m.ate) < 0.5, "a cycle would not fall by half");
        }
    }
}

#[test]
fn with_the_noise_on_the_learning_is_the_same_and_the_noise_sets_a_floor() {
    // The robustness preset as shipped: its 0.005 N band-limited noise drawn afresh each
    // trial. What the noise leaves is measured by the floor: the same preset with learning
    // frozen (fraction 0), whose trials differ only in their noise.
    for contour in ContourPreset::ALL {
        for controller in [ControllerKind::PidFf, ControllerKind::Dfcmacsmc] {
            let s = presets::robustness()
                .with_contour(contour)
                .with_controller(controller);
            let t = series(s.clone(), IlcSpec::default());
            print(&format!("{} {} noise", contour.name(), controller.id()), &t);
            let frozen = series(
                s,
                IlcSpec {
                    law: IlcLaw::ModelInverse { fraction: 0.0 },
                    ..IlcSpec::default()
                },
            );
            let spread = |f: fn(&xytune_core::metrics::Metrics) -> f64| {
                let v: Vec<f64> = frozen.metrics.iter().map(f).collect();
                (
                    v.iter().copied().fold(f64::INFINITY, f64::min),
                    v.iter().copied().fold(0.0, f64::max),
                )
            };
            let (lo, hi) = spread(|m| m.ate);
            let (clo, chi) = spread(|m| m.contour_max);
            println!(
                "{:28} no learning: ATE {:.2}–{:.2} µm, contour max {:.2}–{:.2} µm over 10 draws",
                format!("{} {} noise", contour.name(), controller.id()),
                lo * 1e6,
                hi * 1e6,
                clo * 1e6,
                chi * 1e6
            );
            // The draws differ: the noise is fresh each trial.
            assert!(hi > lo && chi > clo);
            assert!(t.metrics[t.best].ate <= t.metrics[0].ate);
        }
    }
}

#[test]
fn without_q_a_high_gain_diverges_and_the_guard_keeps_the_best() {
    let spec = IlcSpec {
        trials: 5,
        law: IlcLaw::P { gain: 1e5 },
        lead: 1,
        cutoff: None,
        bound: 2.0,
        guard: 0.2,
    };
    let t = series(quiet(ContourPreset::Circle, ControllerKind::PidFf), spec);
    print("circle pid_ff, P 1e5, no Q", &t);
    assert!(t.metrics[1].ate > 1.2 * t.metrics[0].ate, "it diverges");
    assert_eq!(t.guarded_at, Some(1));
    assert_eq!(t.steps[..3], [Step::Learned, Step::Guarded, Step::Held]);
    assert_eq!(t.best, 0);
    // The best feed-forward (none) is kept: the later trials are the first again.
    assert_eq!(t.feedforward.peak(), 0.0);
    assert_eq!(t.metrics[4], t.metrics[0]);
}

#[test]
fn a_saved_feedforward_must_fit_the_scenario() {
    let mut s = presets::robustness();
    s.ilc = Some(IlcSpec::default());
    let mut l = trials::Learner::new(&s).unwrap();
    let n = s.steps();
    assert!(l
        .resume_from(FeedForward::zeros(n - 1), 0)
        .unwrap_err()
        .contains("axis x"));
    let mut ff = FeedForward::zeros(n);
    ff.u[1][3] = f64::NAN;
    assert!(l.resume_from(ff, 0).unwrap_err().contains("non-finite"));
    let mut ff = FeedForward::zeros(n);
    ff.u[0][3] = 1.5;
    assert!(l.resume_from(ff, 0).unwrap_err().contains("bound"));
    let mut ff = FeedForward::zeros(n);
    ff.u[0][3] = 0.5;
    l.resume_from(ff.clone(), 7).unwrap();
    assert_eq!(l.feedforward(), &ff);
    // The seeds continue from the trials learned before.
    let fresh = trials::Learner::new(&s).unwrap();
    assert_eq!(l.scenario_of(0).seed, fresh.scenario_of(7).seed);
}

#[test]
fn a_bad_ilc_section_is_refused_by_name() {
    let base = presets::robustness();
    let bad = |f: &dyn Fn(&mut IlcSpec)| {
        let mut s = base.clone();
        let mut spec = IlcSpec::default();
        f(&mut spec);
        s.ilc = Some(spec);
        s.validate().unwrap_err().field
    };
    assert_eq!(bad(&|s| s.trials = 0), "ilc.trials");
    assert_eq!(bad(&|s| s.trials = 51), "ilc.trials");
    assert_eq!(bad(&|s| s.cutoff = Some(500.0)), "ilc.cutoff"); // Nyquist at Ts = 1 ms
    assert_eq!(bad(&|s| s.cutoff = Some(f64::NAN)), "ilc.cutoff");
    assert_eq!(bad(&|s| s.bound = 0.0), "ilc.bound");
    assert_eq!(bad(&|s| s.guard = -0.1), "ilc.guard");
    let json = base.to_json().replacen(
        "\"duration\"",
        "\"ilc\": {\"trials\": 3, \"law\": {\"kind\": \"p\", \"gain\": 1.0}, \"lead\": 0, \
         \"cutof\": 50.0, \"bound\": 1.0, \"guard\": 0.2}, \"duration\"",
        1,
    );
    let e = Scenario::from_json(&json).unwrap_err();
    assert!(e.message.contains("cutoff"), "{e}");
}

#[test]
fn the_dashboards_rerun_gives_the_last_trial_and_then_resumes_as_before() {
    let mut rerun = xytune_core::resume::Rerun::new();
    let mut s = quiet(ContourPreset::Heart, ControllerKind::Smc);
    s.duration = 3.0;
    s.ilc = Some(IlcSpec {
        trials: 3,
        ..IlcSpec::default()
    });
    let (trace, resumed) = rerun.run(&s).unwrap();
    assert_eq!(resumed.reused, 0);
    assert_eq!(trace, &trials::run(&s).unwrap().last);
    assert_ne!(trace, &sim::run(&s).unwrap(), "not the first trial");
    // ILC off again: the run of the scenario without it, from the start.
    s.ilc = None;
    let (trace, resumed) = rerun.run(&s).unwrap();
    assert_eq!(resumed.reused, 0);
    assert_eq!(trace, &sim::run(&s).unwrap());
}
