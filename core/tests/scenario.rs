//! Scenario JSON and token round-trips, and validation of every bad case of SPEC §6.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use proptest::prelude::*;
use xytune_core::integrator::Integrator;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::{ControllerKind, Scenario, MAX_TOKEN_LEN};

fn field_of(s: &Scenario) -> String {
    match s.validate() {
        Ok(()) => "(valid)".into(),
        Err(e) => e.field,
    }
}

#[test]
fn presets_are_valid_and_round_trip() {
    for p in ContourPreset::ALL {
        for kind in ControllerKind::ALL {
            let s = presets::for_contour(p).with_controller(kind);
            s.validate().expect("preset valid");
            assert_eq!(Scenario::from_json(&s.to_json()).expect("json"), s);
            assert_eq!(Scenario::from_token(&s.to_token()).expect("token"), s);
        }
    }
}

#[test]
fn token_is_url_safe_and_compact() {
    let t = presets::reproduction().to_token();
    assert!(t.starts_with("xy1."));
    assert!(
        t[4..]
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_'),
        "{t}"
    );
    assert!(t.len() < 2000, "token is {} chars", t.len());
}

#[test]
fn rejects_non_finite_numbers_naming_the_field() {
    let mut s = presets::reproduction();
    s.plant.x.mass = f64::NAN;
    assert_eq!(field_of(&s), "plant.x.mass");
    // Through JSON, NaN serialises as null, which the loader rejects.
    let err = Scenario::from_json(&s.to_json()).expect_err("NaN rejected");
    assert!(
        err.to_string().contains("mass") || err.field.contains("mass"),
        "{err}"
    );
    let mut s = presets::reproduction();
    s.gains.cmac.r1 = f64::INFINITY;
    assert_eq!(field_of(&s), "gains.cmac.r1");
    let mut s = presets::reproduction();
    s.contour.points[3][1] = f64::NAN;
    assert_eq!(field_of(&s), "contour");
    assert!(s.validate().expect_err("bad").message.contains("points[3]"));
}

#[test]
fn rejects_wrong_knot_counts_and_decreasing_knots() {
    let mut s = presets::reproduction();
    s.contour.knots.pop();
    let e = s.validate().expect_err("knot count");
    assert_eq!(e.field, "contour");
    assert!(e.message.contains("knot"), "{e}");
    let mut s = presets::reproduction();
    s.contour.knots[4] = 0.1; // after 0.25
    let e = s.validate().expect_err("decreasing");
    assert!(e.message.contains("knots[4]"), "{e}");
}

#[test]
fn rejects_non_positive_weights() {
    let mut s = presets::reproduction();
    s.contour.weights[2] = 0.0;
    let e = s.validate().expect_err("weight");
    assert!(e.message.contains("weights[2]"), "{e}");
    s.contour.weights[2] = -1.0;
    assert!(s.validate().is_err());
}

#[test]
fn rejects_out_of_range_gains_and_timing() {
    type Edit = Box<dyn Fn(&mut Scenario)>;
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(|s| s.gains.cmac.c1 = -1.0), "gains.cmac.c1"),
        (
            Box::new(|s| s.gains.cmac.layout.layers = 0),
            "gains.cmac.layout.layers",
        ),
        (
            Box::new(|s| s.gains.cmac.layout.blocks = 10_000),
            "gains.cmac.layout.blocks",
        ),
        (Box::new(|s| s.gains.pid_x.kp = -5.0), "gains.pid_x.kp"),
        (Box::new(|s| s.gains.smc.phi = 0.0), "gains.smc.phi"),
        (Box::new(|s| s.plant.y.kt = 0.0), "plant.y.kt"),
        (Box::new(|s| s.plant.x.stiction = 0.1), "plant.x.stiction"),
        (Box::new(|s| s.control_period = 0.0), "control_period"),
        (Box::new(|s| s.substep = 2e-3), "substep"),
        (Box::new(|s| s.substep = 0.999e-6), "substep"),
        (
            Box::new(|s| s.gains.pid_y.ff_friction_velocity = 0.0),
            "gains.pid_y.ff_friction_velocity",
        ),
        (Box::new(|s| s.duration = 1e9), "duration"),
        (
            Box::new(|s| s.sensing.resolution = -1e-6),
            "sensing.resolution",
        ),
    ];
    for (edit, field) in cases {
        let mut s = presets::reproduction();
        edit(&mut s);
        assert_eq!(field_of(&s), field);
    }
}

#[test]
fn a_thousand_sub_steps_per_period_are_accepted_a_thousand_and_one_are_not() {
    // 1e-3 / 1e-6 is 1000.0000000000001 in floating point: it still means 1000 sub-steps.
    let mut s = presets::reproduction();
    s.integrator = Integrator::Exact;
    s.substep = 1e-6;
    assert_eq!(field_of(&s), "(valid)");
    s.substep = 0.9999e-6;
    assert_eq!(field_of(&s), "substep");
    // Euler keeps its original ceil(T/h) count, 1001 here, so it still refuses 1e-6.
    s.integrator = Integrator::Euler;
    s.substep = 1e-6;
    let e = s.validate().expect_err("1001 Euler sub-steps");
    assert_eq!(e.field, "substep");
    assert!(e.message.contains("1000 sub-steps"), "{e}");
    s.substep = 1.01e-6;
    assert_eq!(field_of(&s), "(valid)");
}

#[test]
fn old_scenarios_read_as_euler_with_the_old_feed_forward_boundary() {
    // A scenario written before the integrator and ff_friction_velocity fields existed.
    let mut v: serde_json::Value =
        serde_json::from_str(&presets::reproduction().to_json()).expect("json");
    let o = v.as_object_mut().expect("object");
    o.remove("integrator");
    for pid in ["pid_x", "pid_y"] {
        o["gains"][pid]
            .as_object_mut()
            .expect("pid")
            .remove("ff_friction_velocity");
    }
    let s = Scenario::from_json(&v.to_string()).expect("old scenario");
    assert_eq!(s.integrator, Integrator::Euler);
    assert_eq!(s.gains.pid_x.ff_friction_velocity, 1e-4);
    // An Euler scenario writes no integrator key, so its JSON and token are unchanged.
    assert!(!s.to_json().contains("integrator"));
    assert!(presets::reproduction()
        .to_json()
        .contains("\"integrator\": \"exact\""));
}

#[test]
fn rejects_oversized_arrays_and_tokens() {
    let mut s = presets::reproduction();
    let n = 100_000;
    s.contour.points = vec![[0.0, 0.0]; n];
    s.contour.weights = vec![1.0; n];
    s.contour.knots = (0..n + 3).map(|i| i as f64).collect();
    let e = Scenario::from_json(&s.to_json()).expect_err("too big");
    assert!(!e.to_string().is_empty());
    let long = format!("xy1.{}", "A".repeat(MAX_TOKEN_LEN + 1));
    assert_eq!(
        Scenario::from_token(&long).expect_err("long").field,
        "token"
    );
    let mut s = presets::reproduction();
    s.contour.points = vec![[0.0, 0.0]; 300];
    s.contour.weights = vec![1.0; 300];
    s.contour.knots = (0..303).map(|i| i as f64).collect();
    assert_eq!(field_of(&s), "contour");
}

#[test]
fn rejects_unknown_versions_and_corrupt_tokens() {
    let mut s = presets::reproduction();
    s.version = 7;
    assert_eq!(field_of(&s), "version");
    assert!(Scenario::from_json(&s.to_json()).is_err());
    let good = presets::reproduction().to_token();
    for bad in [
        "xy9.AAAA".to_string(),
        "hello".to_string(),
        "xy1.@@@@".to_string(),
        good[..good.len() / 2].to_string(),
        format!("xy1.{}", "A".repeat(64)),
        String::new(),
    ] {
        let e = Scenario::from_token(&bad).expect_err("corrupt token rejected");
        assert_eq!(e.field, "token", "{bad}: {e}");
    }
}

#[test]
fn json_errors_name_missing_fields() {
    let mut v: serde_json::Value =
        serde_json::from_str(&presets::reproduction().to_json()).expect("json");
    v.as_object_mut().expect("object").remove("seed");
    let e = Scenario::from_json(&v.to_string()).expect_err("missing");
    assert_eq!(e.field, "seed", "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn json_and_token_round_trip(seed in any::<u64>(), c1 in 0.0f64..1e4, r1 in 0.0f64..100.0,
                                 res in 0.0f64..1e-5, period in 0.5f64..60.0, kind in 0usize..4,
                                 contour in 0usize..4) {
        let mut s = presets::for_contour(ContourPreset::ALL[contour])
            .with_controller(ControllerKind::ALL[kind]);
        s.seed = seed;
        s.gains.cmac.c1 = c1;
        s.gains.cmac.r1 = r1;
        s.sensing.resolution = res;
        s.time_law = xytune_core::timelaw::TimeLaw::Paper { period };
        prop_assert_eq!(&Scenario::from_json(&s.to_json()).expect("json"), &s);
        prop_assert_eq!(&Scenario::from_token(&s.to_token()).expect("token"), &s);
    }

    #[test]
    fn garbage_tokens_never_panic(body in "[A-Za-z0-9_-]{0,300}") {
        let _ = Scenario::from_token(&format!("xy1.{body}"));
    }
}

#[test]
fn association_defaults_when_absent_and_a_bad_one_is_named() {
    use xytune_core::cmac::Association;
    let s = presets::reproduction();
    let json = s.to_json();
    // The default is left out, so every old file and token keeps its exact text.
    assert!(!json.contains("association"), "{json}");
    assert_eq!(
        Scenario::from_json(&json)
            .unwrap()
            .gains
            .cmac
            .layout
            .association,
        Association::Neighbourhood
    );
    let mut active = s.clone();
    active.gains.cmac.layout.association = Association::Active;
    let text = active.to_json();
    assert!(text.contains("\"association\""), "{text}");
    assert_eq!(Scenario::from_json(&text).unwrap(), active);
    assert_eq!(Scenario::from_token(&active.to_token()).unwrap(), active);
    let bad = text.replace("\"active\"", "\"everything\"");
    let e = Scenario::from_json(&bad).expect_err("unknown association");
    assert_eq!(e.field, "gains.cmac.layout.association", "{e}");
    assert!(e.message.contains("active"), "{e}");
}
