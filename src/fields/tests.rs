//! Unit tests of `fields`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::typed::parse_number;
use super::*;
use xytune_core::presets;

#[test]
fn parse_and_format() {
    assert_eq!(parse_number(" 1.5 ").unwrap(), 1.5);
    assert_eq!(parse_number("2e-3").unwrap(), 0.002);
    assert_eq!(parse_number("-.5").unwrap(), -0.5);
    assert_eq!(parse_number("+3.").unwrap(), 3.0);
    assert_eq!(parse_number("−7E+2").unwrap(), -700.0);
    assert_eq!(format_number(0.5), "0.5");
    assert_eq!(format_number(20_000.0), "20000");
    assert_eq!(format_number(1.0 / 3.0), "0.333333");
    assert_eq!(format_number(1e-7), "1e-7");
}

#[test]
fn ambiguous_and_non_numbers_are_refused() {
    for (text, why) in [
        ("1,000", "comma"),
        ("1,5", "comma"),
        ("1 000", "separator"),
        ("1\u{202f}000", "separator"),
        ("1_000", "separator"),
        ("1.2.3", "not a number"),
        ("", "empty"),
        ("   ", "empty"),
        ("NaN", "not a finite number"),
        ("-nan", "not a finite number"),
        ("inf", "not a finite number"),
        ("-Infinity", "not a finite number"),
        ("1e400", "too large"),
        ("abc", "not a number"),
        ("0x10", "not a number"),
        ("1e", "not a number"),
        ("e5", "not a number"),
        (".", "not a number"),
        ("--1", "not a number"),
        ("5m", "not a number"),
    ] {
        let e = parse_number(text).expect_err(text);
        assert!(e.contains(why), "{text:?}: {e}");
    }
}

#[test]
fn out_of_range_values_are_refused_in_the_labels_words() {
    let c1 = CMAC[0];
    assert_eq!(c1.check("60").unwrap(), 60.0);
    assert_eq!(
        c1.check("-5").unwrap_err(),
        "Surface slope c₁ must be at least 0 1/s"
    );
    assert_eq!(
        c1.check("1e12").unwrap_err(),
        format!(
            "Surface slope c₁ must be at most {} 1/s",
            format_number(c1.max)
        )
    );
    assert_eq!(
        c1.check("NaN").unwrap_err(),
        "Surface slope c₁: “NaN” is not a finite number"
    );
    let kp = PID_X[0];
    let e = kp.check("1,000").unwrap_err();
    assert!(e.starts_with("Kp: “1,000” has a comma"), "{e}");
    let ff1 = PID_X[3];
    let e = ff1.check("-5000").unwrap_err();
    assert!(e.starts_with("Velocity FF1 must be at least -"), "{e}");
    let mass = AXIS_X[1];
    assert_eq!(mass.check("3").unwrap(), 3e-3);
    assert_eq!(
        mass.check("0").unwrap_err(),
        "Moving mass M must be greater than 0 g"
    );
    let layers = CMAC[5];
    assert_eq!(
        layers.check("1.5").unwrap_err(),
        "Layers must be a whole number"
    );
    assert_eq!(layers.check("4").unwrap(), 4.0);
    // The error range's bounds typed in µm are the bounds, despite 1e-6 rounding.
    let e_range = CMAC[3];
    let hi = format_number(e_range.max / e_range.scale);
    assert_eq!(e_range.check(&hi).unwrap(), e_range.max, "{hi}");
}

#[test]
fn every_fields_bounds_as_shown_are_accepted_and_beyond_refused() {
    for f in all() {
        let lo = f.min / f.scale;
        if f.min_exclusive {
            assert!(f.check(&format_number(lo)).is_err(), "{}", f.key);
        } else {
            assert_eq!(f.check(&format_number(lo)), Ok(f.min), "{}", f.key);
            let below = lo - lo.abs().max(1.0);
            assert!(f.check(&format!("{below:e}")).is_err(), "{} {below}", f.key);
        }
        if f.max < 1e300 {
            let hi = f.max / f.scale;
            let text = format_number(hi);
            // format_number keeps 6 significant digits; use the bound itself if exact.
            if parse_number(&text).unwrap() == hi {
                assert_eq!(f.check(&text), Ok(f.max), "{}", f.key);
            }
            let above = hi + hi.abs().max(1.0);
            assert!(f.check(&format!("{above:e}")).is_err(), "{} {above}", f.key);
        }
        assert!(!f.range_hint().is_empty());
    }
    assert_eq!(
        AXIS_X[1].range_hint(),
        format!("above 0, up to {} g", format_number(AXIS_X[1].max / 1e-3))
    );
    assert_eq!(
        CMAC[5].range_hint(),
        format!("1 to {}, whole", format_number(CMAC[5].max))
    );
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
        if f.key.starts_with("ilc.") {
            s.ilc = Some(xytune_core::ilc::IlcSpec::default());
        }
        if f.key == "ilc.law.gain" {
            s.ilc = Some(xytune_core::ilc::IlcSpec {
                law: xytune_core::ilc::IlcLaw::P { gain: 1e3 },
                ..Default::default()
            });
        }
        if f.key == "ilc.cutoff" {
            // The highest cut-off needs the shortest period (Nyquist).
            s.control_period = xytune_core::ranges::CONTROL_PERIOD.min.value;
            s.substep = s.control_period;
            s.duration = 1.0;
        }
        if f.key == "scoring.skip" {
            // The skip must leave some of the run scored: the longest run.
            s.control_period = 0.1;
            s.duration = xytune_core::ranges::DURATION.max.value;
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
