//! `xytune limits`: the safety limits a run of a scenario uses, as the JSON `--limits`
//! reads; and the reading of a `--limits` file, a partial object over those limits.
//!
//! A limits file holds any of the keys `xytune limits` prints. Objects merge key by key
//! and arrays of the printed length element by element (`brake` is one entry per axis), so
//! `{"brake": [{"hold_current": 0.1}, {}]}` changes one number; anything else given replaces
//! the derived value. An unknown key is refused naming the closest known one, the merged
//! limits are read strictly (`SafetyLimits` denies unknown fields) and validated, and none
//! may be looser than the scenario's own (see [`check_not_looser`]).

use std::path::Path;
use std::process::ExitCode;

use anyhow::Result;
use serde_json::{Map, Value};
use xytune_core::control_loop::ControlLoop;
use xytune_core::safety::SafetyLimits;
use xytune_core::scenario::{with_suggestion, Scenario};

use crate::input::{load_scenario, read_capped, InvalidInput};

/// Largest limits file read, bytes.
const MAX_LIMITS_LEN: usize = 64 * 1024;

/// `xytune limits --scenario S [--limits FILE]`: print the limits a run of `S` uses (with
/// `FILE` merged over them when given) as pretty JSON.
pub fn limits(scenario: &str, file: Option<&Path>) -> Result<ExitCode> {
    let s = load_scenario(scenario)?;
    let l = for_run(&s, file)?;
    crate::report::print_json(&l)?;
    Ok(ExitCode::SUCCESS)
}

/// The limits derived from the scenario ([`SafetyLimits::for_scenario`]).
pub fn derived(s: &Scenario) -> Result<SafetyLimits> {
    let control = ControlLoop::new(s)?;
    Ok(SafetyLimits::for_scenario(s, control.plan()))
}

/// The limits of a run of `s`: the derived ones, with the file at `file` merged over them
/// when given. Every problem with the file is invalid input (exit status 2).
pub fn for_run(s: &Scenario, file: Option<&Path>) -> Result<SafetyLimits> {
    let base = derived(s)?;
    let Some(p) = file else {
        return Ok(base);
    };
    let text = read_capped(p, MAX_LIMITS_LEN)?;
    let l = merged(&base, &text)
        .map_err(|e| InvalidInput(format!("invalid limits in {}: {e}", p.display())))?;
    check_not_looser(s, &l)
        .map_err(|e| InvalidInput(format!("limits in {} refused: {e}", p.display())))?;
    Ok(l)
}

/// `text`, a JSON object of any of the limits' keys, merged over `base`, read strictly and
/// validated. The error names the offending key.
pub fn merged(base: &SafetyLimits, text: &str) -> Result<SafetyLimits, String> {
    let patch: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    if !patch.is_object() {
        return Err(format!(
            "expected a JSON object holding any of the keys `xytune limits` prints, found {}",
            kind(&patch)
        ));
    }
    let mut value = serde_json::to_value(base).map_err(|e| e.to_string())?;
    merge(&mut value, patch, "")?;
    let l: SafetyLimits = serde_path_to_error::deserialize(value).map_err(|e| {
        let inner = e.inner().to_string();
        let inner = if inner.contains("null") && inner.contains("f64") {
            format!("not a finite number ({inner})")
        } else {
            with_suggestion(inner)
        };
        format!("{}: {inner}", e.path())
    })?;
    l.validate().map_err(|e| e.to_string())?;
    Ok(l)
}

/// Merge `patch` into `target`: objects key by key (every key must exist in `target`),
/// arrays of the same length element by element, anything else replaced.
fn merge(target: &mut Value, patch: Value, path: &str) -> Result<(), String> {
    match (target, patch) {
        (Value::Object(t), Value::Object(p)) => {
            for (k, v) in p {
                let here = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match t.get_mut(&k) {
                    Some(slot) => merge(slot, v, &here)?,
                    None => return Err(unknown_key(t, &k, path)),
                }
            }
            Ok(())
        }
        (Value::Array(t), Value::Array(p)) if t.len() == p.len() => {
            for (i, (slot, v)) in t.iter_mut().zip(p).enumerate() {
                merge(slot, v, &format!("{path}[{i}]"))?;
            }
            Ok(())
        }
        (slot, v) => {
            *slot = v;
            Ok(())
        }
    }
}

/// serde's message for an unknown key, with the closest known one.
fn unknown_key(known: &Map<String, Value>, key: &str, path: &str) -> String {
    let expected: Vec<String> = known.keys().map(|k| format!("`{k}`")).collect();
    let message = with_suggestion(format!(
        "unknown field `{key}`, expected one of {}",
        expected.join(", ")
    ));
    if path.is_empty() {
        message
    } else {
        format!("{path}: {message}")
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Refuse limits looser than the scenario's own. Of the derived limits only the current
/// limit is a physical one (the drive's, `plant.current_limit`, which the simulated plant
/// and the drive link also clamp at); the others are margins around the contour (soft
/// limits, speed, following error) or models (braking), which a file may move either way.
pub fn check_not_looser(s: &Scenario, l: &SafetyLimits) -> Result<(), String> {
    let plant = s.plant.current_limit;
    for (i, &c) in l.current_limit.iter().enumerate() {
        if c > plant {
            return Err(format!(
                "current_limit[{i}] = {c} A is above the scenario's plant.current_limit = {plant} A"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    // Not `super::*`: the layout check reads `super` as the parent of this file's module.
    use crate::commands::limits::{check_not_looser, derived, merged};
    use xytune_core::safety::SafetyLimits;
    use xytune_core::scenario::Scenario;

    fn base() -> (Scenario, SafetyLimits) {
        let s = xytune_core::presets::reproduction();
        let l = derived(&s).unwrap();
        (s, l)
    }

    #[test]
    fn an_empty_object_is_the_derived_limits() {
        let (_, b) = base();
        assert_eq!(merged(&b, "{}").unwrap(), b);
    }

    #[test]
    fn a_partial_object_changes_only_its_keys_nested_ones_included() {
        let (_, b) = base();
        let l = merged(
            &b,
            r#"{"slew_rate": 1234.5, "brake": [{"hold_current": 0.25}, {}], "soft_max": [0.5, 0.6]}"#,
        )
        .unwrap();
        let mut want = b;
        want.slew_rate = 1234.5;
        want.brake[0].hold_current = 0.25;
        want.soft_max = [0.5, 0.6];
        assert_eq!(l, want);
        assert_ne!(l, b);
    }

    #[test]
    fn unknown_keys_are_named_with_the_closest_spelling_at_any_depth() {
        let (_, b) = base();
        let e = merged(&b, r#"{"slew_rat": 1}"#).unwrap_err();
        assert!(
            e.contains("unknown field `slew_rat`") && e.contains("did you mean `slew_rate`?"),
            "{e}"
        );
        let e = merged(&b, r#"{"brake": [{"hold_curent": 0.1}, {}]}"#).unwrap_err();
        assert!(
            e.starts_with("brake[0]: unknown field `hold_curent`")
                && e.contains("did you mean `hold_current`?"),
            "{e}"
        );
    }

    #[test]
    fn bad_values_name_their_field() {
        let (_, b) = base();
        for (text, field) in [
            (r#"{"slew_rate": -1}"#, "slew_rate"),
            (r#"{"decel": 0}"#, "decel"),
            (r#"{"decel": "fast"}"#, "decel"),
            (r#"{"velocity_limit": null}"#, "velocity_limit"),
            (r#"{"current_limit": [1.0]}"#, "current_limit"),
            (r#"{"current_limit": 1.0}"#, "current_limit"),
            (r#"{"estop_category": "Cat9"}"#, "estop_category"),
            (
                r#"{"brake": [{"current_per_accel": -1}, {}]}"#,
                "current_per_accel",
            ),
        ] {
            let e = merged(&b, text).unwrap_err();
            assert!(e.contains(field), "{text}: {e}");
        }
        let e = merged(&b, "[1, 2]").unwrap_err();
        assert!(e.contains("expected a JSON object"), "{e}");
    }

    #[test]
    fn only_a_current_limit_above_the_plants_is_refused() {
        let (s, b) = base();
        assert_eq!(check_not_looser(&s, &b), Ok(()));
        let mut l = b;
        l.current_limit[1] = s.plant.current_limit + 0.5;
        let e = check_not_looser(&s, &l).unwrap_err();
        assert!(e.contains("current_limit[1]"), "{e}");
        l.current_limit[1] = s.plant.current_limit * 0.5;
        l.velocity_limit *= 10.0;
        assert_eq!(check_not_looser(&s, &l), Ok(()));
    }
}
