//! Unit tests of `fields`.

#![allow(clippy::unwrap_used)]

use super::*;
use xytune_core::presets;

#[test]
fn parse_and_format() {
    assert_eq!(parse_number(" 1,5 ").unwrap(), 1.5);
    assert_eq!(parse_number("2e-3").unwrap(), 0.002);
    assert!(parse_number("NaN").is_err());
    assert!(parse_number("inf").is_err());
    assert!(parse_number("abc").is_err());
    assert!(parse_number("").is_err());
    assert_eq!(format_number(0.5), "0.5");
    assert_eq!(format_number(20_000.0), "20000");
    assert_eq!(format_number(1.0 / 3.0), "0.333333");
    assert_eq!(format_number(1e-7), "1e-7");
}

#[test]
fn sliders_round_trip() {
    let sl = Slider {
        lo: 1.0,
        hi: 1000.0,
        log: true,
    };
    assert_eq!(sl.position(1.0), 0.0);
    assert_eq!(sl.position(1000.0), Slider::STEPS);
    assert!((sl.value(sl.position(31.6)) - 31.6).abs() < 0.2);
    assert_eq!(
        sl.position(0.0),
        0.0,
        "zero sits at the left end of a log slider"
    );
    assert_eq!(round_sig(123.456, 3), 123.0);
}

#[test]
fn commit_clamps_and_refuses() {
    let c1 = CMAC[0];
    assert_eq!(c1.commit("60").unwrap(), Committed::Exact(60.0));
    assert_eq!(c1.commit("-5").unwrap(), Committed::Clamped(0.0));
    assert!(c1.commit("NaN").unwrap_err().contains("gains.cmac.c1"));
    let mass = AXIS_X[1];
    assert_eq!(mass.commit("3").unwrap(), Committed::Exact(3e-3));
    assert!(mass.commit("0").is_err(), "mass must be > 0");
}

#[test]
fn every_field_reads_writes_and_its_range_is_valid() {
    let base = presets::reproduction();
    for f in all() {
        let mut s = base.clone();
        if f.key.starts_with("time_law.f") || f.key.starts_with("time_law.a") {
            s.time_law = TimeLaw::Feedrate {
                feed: 0.02,
                accel: 0.2,
                jerk: 5.0,
            };
        }
        if f.key == "gains.cmac.switching.phi" {
            s.gains.cmac.switching = Switching::Boundary { phi: 5e-3 };
        }
        if f.key.starts_with("time_law.j") {
            s.time_law = TimeLaw::Feedrate {
                feed: 0.02,
                accel: 0.2,
                jerk: 5.0,
            };
        }
        if f.key == "substep" || f.key == "duration" {
            // Cross-field limits: substep ≤ Ts and duration ≤ MAX_STEPS·Ts.
            s.control_period = 0.1;
        }
        let v = (f.get)(&s);
        (f.set)(&mut s, v);
        assert_eq!((f.get)(&s), v, "{} round-trips", f.key);
        // The upper end of the range is accepted by the core's validation, unless
        // another field's constraint interferes (checked separately).
        let hi = if f.max > 1e300 { 1e6 } else { f.max };
        let mut t = s.clone();
        (f.set)(&mut t, hi);
        if let Err(e) = t.validate() {
            assert_ne!(e.field, f.key, "{} max {hi} rejected: {e}", f.key);
        }
    }
}

#[test]
fn every_field_takes_its_range_from_the_core_table() {
    let fields = all();
    assert_eq!(fields.len(), xytune_core::ranges::ALL.len());
    for r in xytune_core::ranges::ALL {
        let f = fields
            .iter()
            .find(|f| f.key == r.path)
            .unwrap_or_else(|| panic!("no field for {}", r.path));
        assert_eq!(f.min, r.min.value, "{}", r.path);
        assert_eq!(f.min_exclusive, r.min.open, "{}", r.path);
        assert_eq!(f.integer, r.integer, "{}", r.path);
        if r.max.value.is_finite() {
            assert!(!r.max.open, "{}: a finite open upper bound", r.path);
            assert_eq!(f.max, r.max.value, "{}", r.path);
        } else {
            assert_eq!(f.max, f64::MAX, "{}", r.path);
        }
    }
}

#[test]
fn association_select_names_each_choice_once_default_first() {
    assert_eq!(CMAC_ASSOCIATIONS[0].2, Association::default());
    for (value, _, a) in CMAC_ASSOCIATIONS {
        assert_eq!(association_of(value), Some(a));
        // The option value is the choice's JSON name.
        assert_eq!(serde_json::to_string(&a).unwrap(), format!("\"{value}\""));
    }
    assert_eq!(association_of("all"), None);
}
