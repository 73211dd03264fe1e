//! Every entry of the range table, through `Scenario::from_json` on a preset with that one
//! field changed: a closed bound is accepted, an open one rejected, values just outside
//! each bound are rejected (naming the field), values just inside accepted.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use serde_json::Value;
use xytune_core::presets;
use xytune_core::ranges::{self, FieldRange};
use xytune_core::scenario::Scenario;
use xytune_core::timelaw::TimeLaw;

/// The next representable value above `v` (finite `v`).
fn up(v: f64) -> f64 {
    if v == 0.0 {
        f64::from_bits(1)
    } else if v > 0.0 {
        f64::from_bits(v.to_bits() + 1)
    } else {
        f64::from_bits(v.to_bits() - 1)
    }
}

/// The next representable value below `v` (finite `v`).
fn down(v: f64) -> f64 {
    -up(-v)
}

/// The preset with the other fields `path` depends on set so that only `path` decides.
fn base_for(path: &str) -> Scenario {
    let mut s = presets::reproduction();
    if matches!(path, "time_law.feed" | "time_law.accel" | "time_law.jerk") {
        s.time_law = TimeLaw::Feedrate {
            feed: 0.02,
            accel: 0.2,
            jerk: 5.0,
        };
    }
    if path == "scoring.skip" {
        // The longest run, to admit the largest skip.
        s.control_period = 0.1;
        s.substep = 1e-3;
        s.duration = ranges::DURATION.max.value;
    }
    if path == "substep" || path == "duration" {
        // The longest period allows both fields' widest range.
        s.control_period = 0.1;
        s.substep = 1e-3;
    }
    if let Some(field) = path.strip_prefix("ilc.") {
        let mut ilc = xytune_core::ilc::IlcSpec::default();
        if field == "law.gain" {
            ilc.law = xytune_core::ilc::IlcLaw::P { gain: 1.0 };
        }
        if field == "cutoff" {
            // The shortest period, for the highest Nyquist frequency.
            s.control_period = ranges::CONTROL_PERIOD.min.value;
            s.substep = s.control_period;
            s.duration = 1.0;
        }
        s.ilc = Some(ilc);
    }
    for axis in [&mut s.plant.x, &mut s.plant.y] {
        // stiction ≥ coulomb: free each of the two from the other.
        if path.ends_with(".stiction") {
            axis.coulomb = 0.0;
        }
        if path.ends_with(".coulomb") {
            axis.stiction = 1e3;
        }
    }
    s
}

/// `v` at `path` of `json` (`.x` / `.y` index a two-element array).
fn set(json: &mut Value, path: &str, v: Value) {
    let mut at = json;
    for seg in path.split('.') {
        at = match (at, seg) {
            (Value::Array(a), "x") => &mut a[0],
            (Value::Array(a), "y") => &mut a[1],
            (Value::Object(o), k) => o.get_mut(k).unwrap_or_else(|| panic!("{path}: no {k}")),
            (other, k) => panic!("{path}: {k} in {other}"),
        };
    }
    *at = v;
}

/// JSON of `v` for the entry: an integer for integer fields where one exists.
fn number(r: &FieldRange, v: f64) -> Value {
    if r.integer && v.fract() == 0.0 && v >= 0.0 && v < u64::MAX as f64 {
        Value::from(v as u64)
    } else if r.integer && v.fract() == 0.0 && v < 0.0 {
        Value::from(v as i64)
    } else {
        Value::from(v)
    }
}

fn load(r: &FieldRange, v: Value) -> Result<Scenario, String> {
    let s = base_for(r.path);
    s.validate().expect("the base scenario is valid");
    let mut json = serde_json::to_value(&s).unwrap();
    if !r.path.contains('.') && json.get(r.path).is_none() {
        // A top-level field not written at its default (loop_delay).
        json[r.path] = Value::Null;
    }
    if r.path.starts_with("scoring.") && json.get("scoring").is_none() {
        // Not written when it scores the whole run.
        json["scoring"] = serde_json::json!({ "skip": 0.0, "to_path_end": false });
    }
    set(&mut json, r.path, v.clone());
    if let (true, Some(ts)) = (r.path == "control_period", v.as_f64()) {
        // Sub-step and run length follow the period (at most it; at most MAX_STEPS of it).
        set(&mut json, "substep", Value::from(ts));
        set(&mut json, "duration", Value::from(ts * 100.0));
    }
    match Scenario::from_json(&json.to_string()) {
        Ok(s) => Ok(s),
        Err(e) => {
            assert_eq!(e.field, r.path, "{} = {v}: {e}", r.path);
            assert!(e.to_string().contains(r.path), "{e}");
            Err(e.to_string())
        }
    }
}

fn accepted(r: &FieldRange, v: Value) {
    if let Err(e) = load(r, v.clone()) {
        panic!("{} = {v} rejected: {e}", r.path);
    }
}

fn rejected(r: &FieldRange, v: Value) {
    assert!(load(r, v.clone()).is_err(), "{} = {v} accepted", r.path);
}

#[test]
fn every_entry_accepts_its_range_and_rejects_just_outside() {
    for r in ranges::ALL.iter() {
        let (lo, hi) = (r.min.value, r.max.value);
        let step = |v: f64, dir: f64| {
            if r.integer {
                v + dir
            } else if dir > 0.0 {
                up(v)
            } else {
                down(v)
            }
        };
        // The lower bound.
        assert!(lo.is_finite(), "{}", r.path);
        if r.min.open {
            rejected(r, number(r, lo));
        } else {
            accepted(r, number(r, lo));
        }
        rejected(r, number(r, step(lo, -1.0)));
        // Just inside; substep's lower end is also a thousandth of the control period.
        if r.path != "substep" {
            accepted(r, number(r, step(lo, 1.0)));
        }
        // The upper bound (an infinite one is checked below: JSON has no infinity).
        if hi.is_finite() {
            let at = if r.integer && hi >= u64::MAX as f64 {
                Value::from(u64::MAX)
            } else {
                number(r, hi)
            };
            if r.max.open {
                rejected(r, at);
            } else {
                accepted(r, at);
            }
            let beyond = if r.integer && hi >= u64::MAX as f64 {
                Value::from(up(hi)) // no u64 beyond: a float is refused as a seed
            } else {
                number(r, step(hi, 1.0))
            };
            rejected(r, beyond);
            let inside = if r.integer && hi >= u64::MAX as f64 {
                Value::from(u64::MAX - 1)
            } else {
                number(r, step(hi, -1.0))
            };
            accepted(r, inside);
        }
    }
}

#[test]
fn infinite_upper_bounds() {
    let open_above: Vec<&str> = ranges::ALL
        .iter()
        .filter(|r| r.max.value.is_infinite())
        .map(|r| r.path)
        .collect();
    assert_eq!(open_above, ["gains.cmac.weight_bound"]);
    let mut s = presets::reproduction();
    s.gains.cmac.weight_bound = f64::INFINITY;
    assert_eq!(s.validate(), Ok(()));
    s.gains.cmac.weight_bound = f64::NAN;
    assert_eq!(s.validate().unwrap_err().field, "gains.cmac.weight_bound");
}

#[test]
fn the_table_has_every_numeric_field_once() {
    let mut paths: Vec<&str> = ranges::ALL.iter().map(|r| r.path).collect();
    paths.sort_unstable();
    let n = paths.len();
    paths.dedup();
    assert_eq!(paths.len(), n, "duplicate paths");
    for r in ranges::ALL.iter() {
        assert_eq!(ranges::by_path(r.path), Some(*r));
        assert!(r.min.value <= r.max.value, "{}", r.path);
    }
    assert_eq!(ranges::by_path("gains.cmac.nonesuch"), None);
}

#[test]
fn non_finite_values_are_refused_by_name() {
    for r in ranges::ALL.iter().filter(|r| !r.integer) {
        assert_eq!(
            r.check(f64::NAN).unwrap_err(),
            if r.max.value.is_infinite() {
                format!("NaN {} must be positive", r.unit)
            } else {
                "NaN is not a finite number".to_string()
            },
            "{}",
            r.path
        );
    }
}
