//! `xytune limits` and `xytune run --limits`, run as a user would, on the simulated stage in
//! lockstep with a 0.3 s circle.

#![allow(clippy::expect_used, clippy::unwrap_used)]

mod cli;
use cli::{tmp, xytune};

use serde_json::{json, Value};
use xytune_core::control_loop::ControlLoop;
use xytune_core::safety::SafetyLimits;
use xytune_core::scenario::Scenario;

/// A 0.3 s run of the circle preset (300 periods of 1 ms), written to `name`.
fn short_circle(name: &str) -> String {
    let (code, json, err) = xytune(&["preset", "circle"]);
    assert_eq!(code, 0, "{err}");
    let mut v: Value = serde_json::from_str(&json).expect("json");
    v["duration"] = json!(0.3);
    let file = tmp(name);
    std::fs::write(&file, v.to_string()).expect("write");
    file.to_str().expect("utf8").to_string()
}

fn scenario(file: &str) -> Scenario {
    Scenario::from_json(&std::fs::read_to_string(file).expect("read")).expect("scenario")
}

/// `text` written to `name`, its path.
fn write(name: &str, text: &str) -> String {
    let file = tmp(name);
    std::fs::write(&file, text).expect("write");
    file.to_str().expect("utf8").to_string()
}

/// `xytune run --stage sim --lockstep --scenario S [--limits L] --log ROOT`: the exit code,
/// stderr and the run directory under `root` (the only one), if any.
fn run_logged(
    scenario: &str,
    limits: Option<&str>,
    root: &str,
) -> (i32, String, Option<std::path::PathBuf>) {
    let _ = std::fs::remove_dir_all(tmp(root));
    let log = tmp(root);
    let log = log.to_str().expect("utf8");
    let mut args = vec![
        "run",
        "--stage",
        "sim",
        "--lockstep",
        "--scenario",
        scenario,
    ];
    if let Some(l) = limits {
        args.extend(["--limits", l]);
    }
    args.extend(["--log", log]);
    let (code, _, err) = xytune(&args);
    let dirs: Vec<_> = std::fs::read_dir(log)
        .map(|d| d.map(|e| e.expect("entry").path()).collect())
        .unwrap_or_default();
    assert!(dirs.len() <= 1, "{dirs:?}");
    (code, err, dirs.into_iter().next())
}

fn summary(dir: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary"))
        .expect("summary json")
}

#[test]
fn limits_output_round_trips_through_run_limits_to_the_same_run() {
    let f = short_circle("roundtrip.json");
    let (code, printed, err) = xytune(&["limits", "--scenario", &f]);
    assert_eq!(code, 0, "{err}");
    // What is printed is the derived limits, read strictly.
    let s = scenario(&f);
    let want = SafetyLimits::for_scenario(&s, ControlLoop::new(&s).expect("loop").plan());
    let read: SafetyLimits = serde_json::from_str(&printed).expect("strict SafetyLimits");
    assert_eq!(read, want);
    // The share token is read as the file is.
    let (code, token, _) = xytune(&["token", &f]);
    assert_eq!(code, 0);
    let (code, by_token, err) = xytune(&["limits", "--scenario", token.trim()]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(by_token, printed);

    let l = write("roundtrip-limits.json", &printed);
    let (code, err, derived_dir) = run_logged(&f, None, "roundtrip-derived");
    assert_eq!(code, 0, "{err}");
    let (code, err, file_dir) = run_logged(&f, Some(&l), "roundtrip-file");
    assert_eq!(code, 0, "{err}");
    let (derived_dir, file_dir) = (derived_dir.expect("a run"), file_dir.expect("a run"));
    let printed: Value = serde_json::from_str(&printed).expect("json");
    assert_eq!(summary(&derived_dir)["limits"], printed);
    assert_eq!(summary(&file_dir)["limits"], printed);
    assert_eq!(
        summary(&derived_dir)["metrics"],
        summary(&file_dir)["metrics"]
    );
    let trace = |d: &std::path::Path| std::fs::read(d.join("trace.csv")).expect("trace");
    assert_eq!(trace(&derived_dir), trace(&file_dir), "the same run");
}

#[test]
fn a_partial_file_changes_only_its_keys() {
    let f = short_circle("partial.json");
    let (code, printed, err) = xytune(&["limits", "--scenario", &f]);
    assert_eq!(code, 0, "{err}");
    let mut want: Value = serde_json::from_str(&printed).expect("json");
    let l = write(
        "partial-limits.json",
        r#"{"velocity_limit": 0.5, "brake": [{}, {"hold_current": 0.2}], "estop_category": "Cat1"}"#,
    );
    let (code, err, dir) = run_logged(&f, Some(&l), "partial");
    assert_eq!(code, 0, "{err}");
    let used = summary(&dir.expect("a run"))["limits"].clone();
    assert_ne!(used, want, "the file changed something");
    want["velocity_limit"] = json!(0.5);
    want["brake"][1]["hold_current"] = json!(0.2);
    want["estop_category"] = json!("Cat1");
    assert_eq!(used, want, "and nothing else");
    // `xytune limits --limits` shows the same merge.
    let (code, shown, err) = xytune(&["limits", "--scenario", &f, "--limits", &l]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(serde_json::from_str::<Value>(&shown).expect("json"), want);
}

#[test]
fn an_unknown_key_is_refused_naming_it_and_the_closest_spelling() {
    let f = short_circle("unknown.json");
    for (text, typo, known) in [
        (r#"{"velocity_limt": 1}"#, "velocity_limt", "velocity_limit"),
        (
            r#"{"brake": [{"hold_curent": 0.1}, {}]}"#,
            "hold_curent",
            "hold_current",
        ),
    ] {
        let l = write("unknown-limits.json", text);
        let (code, err, dir) = run_logged(&f, Some(&l), "unknown");
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains(&format!("unknown field `{typo}`"))
                && err.contains(&format!("did you mean `{known}`?")),
            "{err}"
        );
        assert!(dir.is_none(), "no run");
    }
}

#[test]
fn a_current_limit_above_the_scenarios_is_refused_naming_both_values() {
    let f = short_circle("current.json");
    let plant = scenario(&f).plant.current_limit;
    assert_eq!(plant, 3.0, "the circle preset's drive limit");
    let above = write("current-above.json", r#"{"current_limit": [3.0, 5.0]}"#);
    let (code, err, dir) = run_logged(&f, Some(&above), "current-above");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("current_limit[1] = 5 A")
            && err.contains("plant.current_limit = 3 A")
            && err.contains("current-above.json"),
        "{err}"
    );
    assert!(dir.is_none(), "no run");
    let (code, _, err) = xytune(&["limits", "--scenario", &f, "--limits", &above]);
    assert_eq!(code, 2, "{err}");
    // A whole file, as `xytune limits` prints it, with the limit raised: refused too.
    let (_, printed, _) = xytune(&["limits", "--scenario", &f]);
    let mut whole: Value = serde_json::from_str(&printed).expect("json");
    whole["current_limit"][0] = json!(3.5);
    let whole = write("current-whole.json", &whole.to_string());
    let (code, err, _) = run_logged(&f, Some(&whole), "current-whole");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("current_limit[0] = 3.5 A"), "{err}");
    // At or below the scenario's, accepted and used.
    let within = write("current-within.json", r#"{"current_limit": [3.0, 2.5]}"#);
    let (code, err, dir) = run_logged(&f, Some(&within), "current-within");
    assert!(
        code == 0 || code == 3,
        "runs (a stop is the run's business): {err}"
    );
    assert_eq!(
        summary(&dir.expect("a run"))["limits"]["current_limit"],
        json!([3.0, 2.5])
    );
}

#[test]
fn bad_values_exit_2_naming_the_field() {
    let f = short_circle("bad.json");
    for (text, field) in [
        (r#"{"slew_rate": -1}"#, "slew_rate"),
        (r#"{"saturation_time": 0}"#, "saturation_time"),
        (r#"{"decel": "fast"}"#, "decel"),
        (r#"{"current_limit": [1.0]}"#, "current_limit"),
        (r#"{"soft_max": [-1.0, 1.0]}"#, "soft_min"),
        ("[1, 2]", "expected a JSON object"),
        ("{\"decel\": ", "EOF"),
    ] {
        let l = write("bad-limits.json", text);
        let (code, err, dir) = run_logged(&f, Some(&l), "bad");
        assert_eq!(code, 2, "{text}: {err}");
        assert!(err.contains(field), "{text}: {err}");
        assert!(dir.is_none(), "no run");
    }
}

#[test]
fn the_summary_records_the_limits_the_command_line_and_the_version() {
    let f = short_circle("summary.json");
    let l = write("summary-limits.json", r#"{"slew_rate": 4000}"#);
    let root = tmp("summary-log");
    let _ = std::fs::remove_dir_all(&root);
    let root = root.to_str().expect("utf8");
    let args = [
        "run",
        "--stage",
        "sim",
        "--lockstep",
        "--scenario",
        &f,
        "--limits",
        &l,
        "--log",
        root,
        "--json",
    ];
    let (code, out, err) = xytune(&args);
    assert_eq!(code, 0, "{err}");
    let dir = std::fs::read_dir(root)
        .expect("log root")
        .next()
        .expect("a run")
        .expect("entry")
        .path();
    let s = summary(&dir);
    let stdout: Value = serde_json::from_str(&out).expect("--json");
    for key in [
        "stage",
        "completed",
        "cycles",
        "metrics",
        "jitter",
        "stop",
        "stop_message",
        "stage_stats",
        "link",
        "log",
        "version",
        "command_line",
        "limits",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}: {s}");
        assert!(stdout.get(key).is_some(), "--json lacks {key}");
    }
    assert_eq!(s["version"], env!("CARGO_PKG_VERSION"));
    let line: Vec<&str> = s["command_line"]
        .as_array()
        .expect("array")
        .iter()
        .map(|a| a.as_str().expect("string"))
        .collect();
    assert!(line[0].ends_with("xytune"), "{line:?}");
    assert_eq!(line[1..], args);
    let used: SafetyLimits = serde_json::from_value(s["limits"].clone()).expect("limits");
    assert_eq!(used.slew_rate, 4000.0);
    assert_eq!(s["limits"], stdout["limits"]);
}
