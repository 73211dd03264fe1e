//! Whole-run properties: determinism, finite outputs, the circle preset geometry.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use proptest::prelude::*;
use xytune_core::control::{AxisMeasurement, AxisReference, Controller as _};
use xytune_core::control_loop::AxisController;
use xytune_core::metrics::Metrics;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::ControllerKind;
use xytune_core::sim;

#[test]
fn same_scenario_twice_gives_a_bit_identical_trace() {
    for kind in ControllerKind::ALL {
        let mut s = presets::for_contour(ContourPreset::Heart).with_controller(kind);
        s.duration = 2.0;
        s.sensing.noise = 0.2e-6;
        s.disturbance.noise_std = [0.01, 0.01];
        s.disturbance.noise_bandwidth = 50.0;
        let a = sim::run(&s).expect("run");
        let b = sim::run(&s).expect("run");
        for (ca, cb) in a.columns().iter().zip(b.columns()) {
            let ba: Vec<u64> = ca.iter().map(|v| v.to_bits()).collect();
            let bb: Vec<u64> = cb.iter().map(|v| v.to_bits()).collect();
            assert_eq!(ba, bb, "{kind:?}");
        }
        s.seed += 1;
        assert_ne!(sim::run(&s).expect("run").x, a.x, "the seed matters");
    }
}

#[test]
fn the_reference_of_the_circle_preset_is_an_exact_circle() {
    let s = presets::for_contour(ContourPreset::Circle);
    let t = sim::run(&s).expect("run");
    for (x, y) in t.xd.iter().zip(&t.yd) {
        assert!((x.hypot(*y) - 0.025).abs() < 1e-12);
    }
}

#[test]
fn every_controller_tracks_every_contour() {
    for p in ContourPreset::ALL {
        for kind in ControllerKind::ALL {
            let s = presets::for_contour(p).with_controller(kind);
            let t = sim::run(&s).expect("run");
            let m = Metrics::of(&t, &p.curve());
            assert!(
                m.ate.is_finite() && m.ate < 200e-6,
                "{p:?} {kind:?}: ATE {} µm",
                m.ate * 1e6
            );
            assert!(t.ux.iter().chain(&t.uy).all(|u| u.is_finite()));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn controller_outputs_are_always_finite(kind in 0usize..4, steps in proptest::collection::vec(
        (-1e-2f64..1e-2, -1.0f64..1.0, -100.0f64..100.0, -1e-2f64..1e-2, -1.0f64..1.0), 1..50)) {
        let s = presets::reproduction().with_controller(ControllerKind::ALL[kind]);
        let mut c = AxisController::for_axis(&s, 0);
        for (pos, vel, acc, mpos, mvel) in steps {
            let out = c.update(&AxisReference { pos, vel, acc }, &AxisMeasurement { pos: mpos, vel: mvel }, 1e-3);
            prop_assert!(out.u.is_finite() && out.s.is_finite());
            prop_assert!(out.adaptive.is_finite() && out.switching.is_finite());
        }
    }
}

#[test]
fn a_trace_survives_the_trip_through_its_columns_and_bad_columns_are_named() {
    let mut s = presets::reproduction();
    s.duration = 0.5;
    let trace = sim::run(&s).unwrap();
    let cols: Vec<Vec<f64>> = trace.columns().iter().map(|c| c.to_vec()).collect();
    assert_eq!(sim::Trace::from_columns(cols.clone()).unwrap(), trace);

    let err = sim::Trace::from_columns(cols[..21].to_vec()).unwrap_err();
    assert!(err.contains("22 columns"), "{err}");
    let mut short = cols.clone();
    short[5].pop();
    let err = sim::Trace::from_columns(short).unwrap_err();
    assert!(err.contains("column ex"), "{err}");
    let mut nan = cols;
    nan[7][3] = f64::NAN;
    let err = sim::Trace::from_columns(nan).unwrap_err();
    assert!(
        err.contains("column ux") && err.contains("non-finite"),
        "{err}"
    );
}
