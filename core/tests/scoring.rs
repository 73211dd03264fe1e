//! A scenario's scoring window (`scoring`): skipping the start, stopping at the end of the
//! path, refusing a window with nothing in it, and keeping old scenarios' JSON and scores.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use xytune_core::metrics::{Metrics, Scoring, ScoringWindow};
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::Scenario;
use xytune_core::sim;
use xytune_core::timelaw::TimeLaw;

fn metrics(s: &Scenario) -> Metrics {
    let trace = sim::run(s).unwrap();
    Metrics::of_window(
        &trace,
        &s.contour.build().unwrap(),
        s.scoring_window().unwrap(),
    )
}

/// The circle at its 10 s period, run for `duration` seconds.
fn circle(duration: f64) -> Scenario {
    let mut s = presets::reproduction().with_contour(ContourPreset::Circle);
    assert!(matches!(s.time_law, TimeLaw::Paper { period } if period == 10.0));
    s.duration = duration;
    s
}

#[test]
fn stopping_at_the_path_end_scores_a_long_run_as_the_run_of_the_path_alone() {
    let path_only = metrics(&circle(10.0));
    let mut long = circle(30.0);
    let diluted = metrics(&long);
    long.scoring.to_path_end = true;
    let to_end = metrics(&long);
    // The 10 s run's samples are t = 0 … 9.999 s; the path ends at 10 s, one more sample.
    assert_eq!(to_end.samples, path_only.samples + 1);
    let rel = (to_end.ate - path_only.ate).abs() / path_only.ate;
    assert!(
        rel < 1e-3,
        "ATE {} against {} ({rel})",
        to_end.ate,
        path_only.ate
    );
    // At rest after the path, the error falls and the averages with it.
    assert!(
        diluted.ate < 0.8 * to_end.ate,
        "the idle 20 s dilute the ATE: {} against {}",
        diluted.ate,
        to_end.ate
    );
}

#[test]
fn the_window_of_a_scenario_is_its_skip_and_its_path_end() {
    let mut s = circle(30.0);
    assert_eq!(s.scoring_window().unwrap(), ScoringWindow::default());
    s.scoring = Scoring {
        skip: 0.5,
        to_path_end: true,
    };
    assert_eq!(
        s.scoring_window().unwrap(),
        ScoringWindow::skipping(0.5).until(10.0)
    );
    let m = metrics(&s);
    assert_eq!(m.samples, 9501, "0.5 s to 10 s inclusive at 1 ms");
}

#[test]
fn a_window_with_nothing_in_it_is_refused_naming_the_skip() {
    let mut s = circle(30.0);
    for (skip, to_end, says) in [
        (f64::NAN, false, "finite"),
        (-1.0, false, "outside the valid range [0, 10000] s"),
        (30.0, false, "the run's last sample (29.999 s)"),
        (10.5, true, "the end of the path (10.000 s)"),
    ] {
        s.scoring = Scoring {
            skip,
            to_path_end: to_end,
        };
        let e = s.validate().unwrap_err();
        assert_eq!(e.field, "scoring.skip", "{e}");
        assert!(e.message.contains(says), "{skip}: {e}");
    }
    s.scoring = Scoring {
        skip: 10.0,
        to_path_end: true,
    };
    s.validate()
        .expect("the path's last sample alone is a window");
}

#[test]
fn a_scenario_without_scoring_keeps_its_json_and_one_with_it_round_trips() {
    let s = circle(10.0);
    let json = s.to_json();
    assert!(!json.contains("scoring"), "the whole run is not written");
    assert_eq!(Scenario::from_json(&json).unwrap(), s);
    let mut t = s.clone();
    t.scoring = Scoring {
        skip: 1.25,
        to_path_end: true,
    };
    let back = Scenario::from_token(&t.to_token()).unwrap();
    assert_eq!(back, t);
    assert!(t.to_json().contains("\"to_path_end\": true"));
    let typo = t.to_json().replace("to_path_end", "to_path_ends");
    let e = Scenario::from_json(&typo).unwrap_err();
    assert!(e.to_string().contains("to_path_ends"), "{e}");
}
