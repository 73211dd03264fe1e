//! `xytune sim` on a scenario that learns over ILC trials: the report's keys are the last
//! trial's, `trials` holds each trial's indices, the CSV is the last trial's trace.
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod cli;

use cli::{tmp, xytune};
use serde_json::Value;

/// The `robustness-ilc` preset shortened to `duration` seconds with `trials` trials.
fn scenario(duration: f64, trials: u32) -> String {
    let (code, out, err) = xytune(&["preset", "robustness-ilc"]);
    assert_eq!(code, 0, "{err}");
    let mut v: Value = serde_json::from_str(&out).unwrap();
    v["duration"] = duration.into();
    v["time_law"]["period"] = duration.into();
    v["ilc"]["trials"] = trials.into();
    let path = tmp(&format!("ilc-{duration}-{trials}.json"));
    std::fs::write(&path, v.to_string()).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn sim_reports_every_trial_and_the_last_ones_indices() {
    let f = scenario(2.0, 4);
    let (code, out, err) = xytune(&["sim", "--scenario", &f, "--json"]);
    assert_eq!(code, 0, "{err}");
    let r: Value = serde_json::from_str(&out).unwrap();
    let trials = r["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 4);
    for (i, t) in trials.iter().enumerate() {
        assert_eq!(t["trial"], i);
        assert!(t["ate_um"].as_f64().unwrap() > 0.0);
        assert!(["learned", "guarded", "held"].contains(&t["after"].as_str().unwrap()));
    }
    // Today's keys are the last trial's.
    assert_eq!(r["ate_um"], trials[3]["ate_um"]);
    assert_eq!(r["contour_max_um"], trials[3]["contour_max_um"]);
    assert_ne!(trials[0]["ate_um"], trials[3]["ate_um"]);
    let best = r["ilc"]["best_trial"].as_u64().unwrap() as usize;
    let ates: Vec<f64> = trials
        .iter()
        .map(|t| t["ate_um"].as_f64().unwrap())
        .collect();
    assert!(ates.iter().all(|a| *a >= ates[best]), "{ates:?}");
    // The text report lists the trials too.
    let (code, text, _) = xytune(&["sim", "--scenario", &f]);
    assert_eq!(code, 0);
    let rows = text
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|w| w.parse::<u32>().is_ok())
        })
        .count();
    assert_eq!(rows, 4, "{text}");
}

#[test]
fn the_csv_is_the_last_trials_trace_and_one_trial_is_todays_run() {
    let one = scenario(2.0, 1);
    let mut plain: Value = serde_json::from_str(&std::fs::read_to_string(&one).unwrap()).unwrap();
    plain.as_object_mut().unwrap().remove("ilc");
    let plain_path = tmp("ilc-off.json");
    std::fs::write(&plain_path, plain.to_string()).unwrap();
    let csv = |f: &str| {
        let (code, out, err) = xytune(&["sim", "--scenario", f, "--csv", "-"]);
        assert_eq!(code, 0, "{err}");
        out
    };
    // One trial learns nothing it runs: it is the run without the section.
    assert_eq!(csv(&one), csv(plain_path.to_str().unwrap()));
    let three = scenario(2.0, 3);
    assert_ne!(csv(&three), csv(&one));
}

#[test]
fn a_bad_ilc_section_exits_2_naming_the_field() {
    let f = scenario(2.0, 3);
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    v["ilc"]["cutoff"] = 900.0.into();
    let bad = tmp("ilc-bad.json");
    std::fs::write(&bad, v.to_string()).unwrap();
    let (code, _, err) = xytune(&["sim", "--scenario", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("ilc.cutoff") && err.contains("Nyquist"),
        "{err}"
    );
}

fn run(args: &[&str]) -> (i32, String, String) {
    let mut all = vec!["run", "--stage", "sim", "--lockstep"];
    all.extend_from_slice(args);
    xytune(&all)
}

#[test]
fn run_trials_saves_the_feedforward_after_each_and_a_resumed_series_continues() {
    let f = scenario(2.0, 10);
    let ff = tmp("ff.json");
    let logs = tmp("trial-logs");
    let _ = std::fs::remove_dir_all(&logs);
    let (code, out, err) = run(&[
        "--scenario",
        &f,
        "--trials",
        "3",
        "--ilc-out",
        ff.to_str().unwrap(),
        "--log",
        logs.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let r: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(r["trials"].as_array().unwrap().len(), 3);
    assert_eq!(r["trials_learned"], 3);
    assert_eq!(
        std::fs::read_dir(&logs).unwrap().count(),
        3,
        "one log per trial"
    );
    let saved: Value = serde_json::from_str(&std::fs::read_to_string(&ff).unwrap()).unwrap();
    assert_eq!(saved["format"], "xytune-ilc-feedforward");
    assert_eq!(saved["trials_learned"], 3);
    assert_eq!(saved["u"][0].as_array().unwrap().len(), 2000);
    // The same series in one go: trials 3 and 4 are the resumed series' 0 and 1.
    let (_, whole, _) = run(&["--scenario", &f, "--trials", "5", "--json"]);
    let whole: Value = serde_json::from_str(&whole).unwrap();
    let ff2 = tmp("ff2.json");
    let (code, out, err) = run(&[
        "--scenario",
        &f,
        "--trials",
        "2",
        "--ilc-from",
        ff.to_str().unwrap(),
        "--ilc-out",
        ff2.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let resumed: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(resumed["trials_learned"], 5);
    for i in 0..2 {
        assert_eq!(resumed["trials"][i]["seed"], whole["trials"][i + 3]["seed"]);
        assert_eq!(
            resumed["trials"][i]["ate_um"],
            whole["trials"][i + 3]["ate_um"]
        );
    }
    // And the simulator's trials are the stage's.
    let (_, sim, _) = xytune(&["sim", "--scenario", &f, "--json"]);
    let sim: Value = serde_json::from_str(&sim).unwrap();
    for i in 0..5 {
        assert_eq!(
            sim["trials"][i]["ate_um"], whole["trials"][i]["ate_um"],
            "trial {i}"
        );
    }
    // A single run (no --trials) takes the saved feed-forward too.
    let (code, _, err) = run(&["--scenario", &f, "--ilc-from", ff2.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn run_trials_refuses_what_it_cannot_do_and_a_safety_stop_ends_the_series() {
    let f = scenario(2.0, 3);
    let (_, plain, _) = xytune(&["preset", "circle"]);
    let plain_path = tmp("plain.json");
    std::fs::write(&plain_path, plain).unwrap();
    let (code, _, err) = run(&["--scenario", plain_path.to_str().unwrap(), "--trials", "2"]);
    assert_eq!(code, 2);
    assert!(err.contains("`ilc` section"), "{err}");
    let (code, _, err) = run(&["--scenario", &f, "--ilc-out", "/tmp/x.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("--trials"), "{err}");
    let (code, _, err) = run(&["--scenario", &f, "--trials", "2", "--ilc-from", &f]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--ilc-from") && err.contains("not a saved feed-forward"),
        "{err}"
    );
    let (code, _, err) = run(&["--scenario", &f, "--trials", "51"]);
    assert_eq!(code, 2, "{err}");
    // A velocity limit the contour exceeds trips the first trial: exit 3, nothing saved.
    let limits = tmp("slow.json");
    std::fs::write(&limits, r#"{"velocity_limit": 0.001}"#).unwrap();
    let ff = tmp("never.json");
    let _ = std::fs::remove_file(&ff);
    let (code, out, err) = run(&[
        "--scenario",
        &f,
        "--trials",
        "3",
        "--limits",
        limits.to_str().unwrap(),
        "--ilc-out",
        ff.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{out}{err}");
    assert!(err.contains("trial 0"), "{err}");
    assert!(!ff.exists());
}

#[test]
fn reproduce_runs_every_trial_of_every_row() {
    let f = scenario(1.0, 3);
    let (code, out, err) = xytune(&["reproduce", "--scenario", &f, "--json"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<Value> = serde_json::from_str(&out).unwrap();
    assert_eq!(rows.len(), 12);
    for r in &rows {
        let t = r["trials"].as_array().unwrap();
        assert_eq!(t.len(), 3, "{r}");
        assert_eq!(r["ate_um"], t[2]["ate_um"], "the row is the last trial");
    }
    // Each row is `sim` of that contour and controller (scored over the whole run, as
    // `reproduce` scores every row).
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    v["controller"] = "pid_ff".into();
    let one = tmp("ilc-pid.json");
    std::fs::write(&one, v.to_string()).unwrap();
    let (_, sim, _) = xytune(&["sim", "--scenario", one.to_str().unwrap(), "--json"]);
    let sim: Value = serde_json::from_str(&sim).unwrap();
    assert_eq!(rows[2]["trials"], sim["trials"]);
    let (code, text, _) = xytune(&["reproduce", "--scenario", &f]);
    assert_eq!(code, 0);
    assert!(
        text.contains("ILC: each row is the last of 3 trials"),
        "{text}"
    );
    // Without the section, no row has trials.
    let (_, plain, _) = xytune(&["reproduce", "--json"]);
    assert!(!plain.contains("\"trials\""));
}
