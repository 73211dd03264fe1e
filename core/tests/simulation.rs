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

/// Cross-coupled contour control on the robustness preset (model mismatch, load steps,
/// noise: the conditions where the axes' errors stop cancelling on the path): it lowers the
/// mean contour error of the paper's controller and of PID + FF, and on the reproduction
/// preset it does no harm. Bad gains are refused by name.
#[test]
fn cross_coupled_contour_control_lowers_the_contour_error() {
    use xytune_core::cross_coupling::CrossCoupling;
    let curve = ContourPreset::Circle.curve();
    for kind in [ControllerKind::Dfcmacsmc, ControllerKind::PidFf] {
        let off = presets::robustness().with_controller(kind);
        let on = presets::robustness_ccc().with_controller(kind);
        assert_eq!(on.gains.ccc, CrossCoupling { kp: 1e4, kd: 200.0 });
        on.validate().expect("valid gains");
        let (a, b) = (sim::run(&off).expect("run"), sim::run(&on).expect("run"));
        let (ma, mb) = (Metrics::of(&a, &curve), Metrics::of(&b, &curve));
        assert!(
            mb.contour_mean < 0.92 * ma.contour_mean,
            "{kind:?}: contour error {:.3} µm with CCC against {:.3} µm without",
            mb.contour_mean * 1e6,
            ma.contour_mean * 1e6
        );
        assert!(b.ux.iter().chain(&b.uy).all(|u| u.is_finite()));
    }
    // Where the errors are already at the encoder's resolution the same gains change
    // nothing much, and they stay stable: on the reproduction heart within 0.1 µm (k_d =
    // 400 /s gives 53 µm there against 1.16 µm, and k_p = 3·10⁴ /s² with k_d = 200 /s,
    // the gains picked under the Euler plant, 2.05 µm).
    let heart = presets::for_contour(ContourPreset::Heart);
    let mut coupled = heart.clone();
    coupled.gains.ccc = presets::robustness_ccc().gains.ccc;
    let curve = ContourPreset::Heart.curve();
    let plain = Metrics::of(&sim::run(&heart).expect("run"), &curve).contour_mean;
    let with = Metrics::of(&sim::run(&coupled).expect("run"), &curve).contour_mean;
    assert!(
        with < plain + 0.1e-6,
        "heart: {:.3} µm with CCC against {:.3} µm",
        with * 1e6,
        plain * 1e6
    );
    let mut bad = presets::reproduction();
    for (kp, kd, field) in [(-1.0, 0.0, "gains.ccc.kp"), (0.0, f64::NAN, "gains.ccc.kd")] {
        bad.gains.ccc = CrossCoupling { kp, kd };
        let e = bad.validate().expect_err("refused");
        assert_eq!(e.field, field, "{e}");
    }
}
