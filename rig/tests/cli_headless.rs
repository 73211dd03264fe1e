//! The headless commands of `xytune`, run as a user would.

#![allow(clippy::expect_used)]

mod cli;
use cli::{tmp, xytune};

#[test]
fn reproduce_json_has_every_contour_and_controller() {
    let (code, out, err) = xytune(&["reproduce", "--json"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&out).expect("json array");
    assert_eq!(rows.len(), 12);
    for row in &rows {
        for key in ["contour", "controller", "ate_um", "tesd_um", "max_um"] {
            assert!(row.get(key).is_some(), "missing {key} in {row}");
        }
    }
    // The paper's claim under the reproduction conditions, as far as it holds with the
    // converged plant (docs/reproduction.md): DFCMACSMC beats the conventional CMAC SMC on
    // TESD on every contour and on ATE on average, but not on the circle's ATE.
    let get = |contour: &str, ctl: &str, key: &str| {
        rows.iter()
            .find(|r| r["contour"] == contour && r["controller"] == ctl)
            .and_then(|r| r[key].as_f64())
            .expect("row")
    };
    let contours = ["circle", "bowknot", "heart", "star"];
    for contour in contours {
        assert!(
            get(contour, "dfcmacsmc", "tesd_um") < get(contour, "cmac_smc", "tesd_um"),
            "{contour} TESD"
        );
    }
    let mean_ate = |ctl: &str| contours.iter().map(|c| get(c, ctl, "ate_um")).sum::<f64>() / 4.0;
    assert!(mean_ate("dfcmacsmc") < mean_ate("cmac_smc"));
}

#[test]
fn preset_token_and_sim_agree() {
    let (code, json, err) = xytune(&["preset", "heart"]);
    assert_eq!(code, 0, "{err}");
    let file = tmp("heart.json");
    std::fs::write(&file, &json).expect("write");
    let f = file.to_str().expect("utf8");
    let (code, token, _) = xytune(&["token", f]);
    assert_eq!(code, 0);
    let token = token.trim();
    assert!(token.starts_with("xy1."));
    let csv = tmp("heart.csv");
    let csv_arg = csv.to_str().expect("utf8");
    let (code, by_file, err) = xytune(&["sim", "--scenario", f, "--json", "--csv", csv_arg]);
    assert_eq!(code, 0, "{err}");
    let (code, by_token, _) = xytune(&["sim", "--scenario", token, "--json"]);
    assert_eq!(code, 0);
    assert_eq!(
        by_file, by_token,
        "the token and the file give the same run"
    );
    let text = std::fs::read_to_string(&csv).expect("csv");
    let header = text.lines().next().expect("header");
    assert!(header.starts_with("t,xd,yd,x,y,ex,ey,ux,uy"), "{header}");
    assert_eq!(text.lines().count(), 10_001);
}

#[test]
fn invalid_input_exits_2_naming_the_field() {
    let (_, json, _) = xytune(&["preset", "circle"]);
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
    v["plant"]["x"]["mass"] = serde_json::json!(-1.0);
    let file = tmp("bad.json");
    let f = file.to_str().expect("utf8").to_string();
    std::fs::write(&file, v.to_string()).expect("write");
    let (code, _, err) = xytune(&["sim", "--scenario", &f]);
    assert_eq!(code, 2);
    assert!(err.contains("plant.x.mass"), "{err}");
    v["plant"]["x"]["mass"] = serde_json::json!(0.003);
    v["contour"]["knots"][4] = serde_json::json!(0.1);
    std::fs::write(&file, v.to_string()).expect("write");
    let (code, _, err) = xytune(&["sim", "--scenario", &f]);
    assert_eq!(code, 2);
    assert!(err.contains("knots[4]"), "{err}");
    let (code, _, err) = xytune(&["sim", "--scenario", "xy1.not-a-real-token"]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = xytune(&["sim", "--scenario", "/no/such/file.json"]);
    assert_eq!(code, 2, "{err}");
    let (code, _, _) = xytune(&["preset", "nonesuch"]);
    assert_eq!(code, 2);
}

/// A 0.3 s run of the circle preset (300 samples at 1 ms), written to a file.
fn short_circle(name: &str) -> String {
    let (_, json, _) = xytune(&["preset", "circle"]);
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
    v["duration"] = serde_json::json!(0.3);
    let file = tmp(name);
    std::fs::write(&file, v.to_string()).expect("write");
    file.to_str().expect("utf8").to_string()
}

#[test]
fn skip_scores_from_the_given_time_on_as_computed_by_hand() {
    let f = short_circle("skip.json");
    let csv = tmp("skip.csv");
    let csv_arg = csv.to_str().expect("utf8");
    let (code, all, err) = xytune(&["sim", "--scenario", &f, "--json", "--csv", csv_arg]);
    assert_eq!(code, 0, "{err}");
    let (code, skipped, err) = xytune(&["sim", "--scenario", &f, "--json", "--skip", "0.1"]);
    assert_eq!(code, 0, "{err}");
    let all: serde_json::Value = serde_json::from_str(&all).expect("json");
    let skipped: serde_json::Value = serde_json::from_str(&skipped).expect("json");
    assert!(
        all.get("skip_s").is_none(),
        "no window without --skip: {all}"
    );
    assert_eq!(skipped["skip_s"], 0.1);
    assert_eq!(all["samples"], 300);
    assert_eq!(skipped["samples"], 200);
    assert_ne!(skipped["tesd_um"], all["tesd_um"]);

    // By hand from the trace: the rows from t = 0.1 s on.
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect("column");
    let (t, ex, ey, ux, uy) = (col("t"), col("ex"), col("ey"), col("ux"), col("uy"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .filter(|r: &Vec<f64>| r[t] >= 0.1 - 1e-9)
        .collect();
    assert_eq!(rows.len(), 200);
    let k = rows.len() as f64;
    let e: Vec<f64> = rows.iter().map(|r| r[ex].hypot(r[ey])).collect();
    let ate = e.iter().sum::<f64>() / k;
    let tesd = (e.iter().map(|v| (v - ate).powi(2)).sum::<f64>() / k).sqrt();
    let max = e.iter().copied().fold(0.0, f64::max);
    let rms = (e.iter().map(|v| v * v).sum::<f64>() / k).sqrt();
    let effort = (rows
        .iter()
        .map(|r| r[ux] * r[ux] + r[uy] * r[uy])
        .sum::<f64>()
        / k)
        .sqrt();
    let tv: f64 = rows
        .windows(2)
        .map(|w| (w[1][ux] - w[0][ux]).abs() + (w[1][uy] - w[0][uy]).abs())
        .sum();
    let chattering = tv / (rows[rows.len() - 1][t] - rows[0][t]);
    let close = |key: &str, want: f64| {
        let got = skipped[key].as_f64().expect("number");
        assert!(
            (got - want).abs() <= 1e-9 * want.abs(),
            "{key}: {got} vs {want} by hand"
        );
    };
    close("ate_um", ate * 1e6);
    close("tesd_um", tesd * 1e6);
    close("max_um", max * 1e6);
    close("rms_um", rms * 1e6);
    close("effort_a", effort);
    close("chattering_a_per_s", chattering);

    // The text output says the window.
    let (code, text, _) = xytune(&["sim", "--scenario", &f, "--skip", "0.1"]);
    assert_eq!(code, 0);
    assert!(
        text.contains("skipped          0.100 s at the start"),
        "{text}"
    );
    assert!(text.contains("samples            200"), "{text}");
}

#[test]
fn a_bad_skip_exits_2_naming_the_problem() {
    let f = short_circle("bad-skip.json");
    for (value, problem) in [
        ("-0.5", "must not be negative"),
        ("NaN", "must be a finite number of seconds"),
        ("inf", "must be a finite number of seconds"),
        (
            "0.3",
            "must be shorter than the run (0.3 s, last sample at 0.299 s)",
        ),
        ("7", "must be shorter than the run"),
    ] {
        for command in ["sim", "reproduce"] {
            let (code, out, err) = xytune(&[command, "--scenario", &f, "--skip", value]);
            assert_eq!(code, 2, "{command} --skip {value}: {err}");
            assert!(out.is_empty(), "{command} --skip {value}: {out}");
            assert!(
                err.contains("--skip") && err.contains(problem),
                "{command} --skip {value}: {err}"
            );
        }
    }
    let (code, _, err) = xytune(&["sim", "--scenario", &f, "--skip", "soon"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn preset_help_and_errors_name_every_preset() {
    let (_, help, _) = xytune(&["help", "preset"]);
    let (code, _, err) = xytune(&["preset", "nonesuch"]);
    assert_eq!(code, 2);
    let (code, list, _) = xytune(&["preset", "--list"]);
    assert_eq!(code, 0);
    assert_eq!(
        list.lines().collect::<Vec<_>>(),
        xytune_core::presets::NAMES
    );
    for name in xytune_core::presets::NAMES {
        assert!(help.contains(name), "{name} missing from: {help}");
        assert!(err.contains(name), "{name} missing from: {err}");
        let (code, json, _) = xytune(&["preset", name]);
        assert_eq!(code, 0, "{name}");
        assert!(json.contains("\"version\""), "{name}");
    }
}

#[test]
fn sim_gives_the_controller_diagnostics_after_the_indices() {
    let f = short_circle("diag.json");
    let (code, out, err) = xytune(&["sim", "--scenario", &f, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    // The new key comes last, after `samples`: every key before it is where it was.
    let at = |key: &str| out.find(&format!("\n  \"{key}\"")).expect(key);
    assert!(at("samples") < at("diagnostics"), "{out}");
    for axis in ["x", "y"] {
        let d = &v["diagnostics"][axis];
        assert_eq!(d["samples"], 300);
        let n = &d["network"];
        assert_eq!(n["cells_total"], 400);
        assert!(n["visited_e"].as_f64().expect("number") < 0.05, "{n}");
        assert!((n["mean_strength_sq"].as_f64().expect("number") - 6.284).abs() < 1e-3);
        let shares: f64 = d["terms"]
            .as_array()
            .expect("terms")
            .iter()
            .map(|t| t["share"].as_f64().expect("share"))
            .sum();
        assert!((shares - 1.0).abs() < 1e-12, "{d}");
    }
    let (code, text, err) = xytune(&["sim", "--scenario", &f]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("network X   visited"), "{text}");
    assert!(text.contains("terms Y     adaptive"), "{text}");
}

#[test]
fn loop_delay_overrides_the_scenarios_and_a_bad_one_exits_2() {
    let f = short_circle("delay.json");
    let rows = |extra: &[&str]| -> Vec<serde_json::Value> {
        let mut args = vec!["reproduce", "--json", "--scenario", &f];
        args.extend_from_slice(extra);
        let (code, out, err) = xytune(&args);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str(&out).expect("json array")
    };
    let none = rows(&[]);
    assert_eq!(
        none,
        rows(&["--loop-delay", "0"]),
        "0 is the scenario's own"
    );
    let one = rows(&["--loop-delay", "1"]);
    assert_eq!(one.len(), none.len());
    for (a, b) in none.iter().zip(&one) {
        assert_ne!(
            a["ate_um"], b["ate_um"],
            "a delay changes {}",
            a["controller"]
        );
    }
    // The same as a scenario file that holds the delay.
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&f).expect("read")).expect("json");
    v["loop_delay"] = serde_json::json!(1);
    let g = tmp("delay1.json");
    std::fs::write(&g, v.to_string()).expect("write");
    let (_, out, _) = xytune(&[
        "reproduce",
        "--json",
        "--scenario",
        g.to_str().expect("utf8"),
    ]);
    assert_eq!(
        one,
        serde_json::from_str::<Vec<serde_json::Value>>(&out).expect("json")
    );
    for bad in ["--loop-delay=5", "--loop-delay=-1", "--loop-delay=1.5"] {
        let (code, _, err) = xytune(&["reproduce", "--scenario", &f, bad]);
        assert_eq!(code, 2, "{bad:?}: {err}");
        assert!(err.contains("--loop-delay"), "{err}");
    }
}

#[test]
fn sim_scores_the_scenarios_own_window_and_skip_replaces_its_start() {
    // The circle (a 10 s path) run for 12 s, scored from 0.5 s to the end of the path.
    let (_, json, _) = xytune(&["preset", "circle"]);
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
    v["duration"] = serde_json::json!(12.0);
    v["scoring"] = serde_json::json!({ "skip": 0.5, "to_path_end": true });
    let file = tmp("scoring.json");
    std::fs::write(&file, v.to_string()).expect("write");
    let f = file.to_str().expect("utf8");
    let (code, out, err) = xytune(&["sim", "--scenario", f, "--json"]);
    assert_eq!(code, 0, "{err}");
    let own: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(own["skip_s"], 0.5);
    assert_eq!(own["until_s"], 10.0);
    assert_eq!(own["samples"], 9501, "0.5 s to 10 s at 1 ms");
    let (code, out, err) = xytune(&["sim", "--scenario", f, "--json", "--skip", "2"]);
    assert_eq!(code, 0, "{err}");
    let flag: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(flag["skip_s"], 2.0);
    assert_eq!(
        flag["samples"], 8001,
        "--skip replaces the start, the end stays"
    );
    let (code, text, _) = xytune(&["sim", "--scenario", f]);
    assert_eq!(code, 0);
    assert!(
        text.contains("scored to       10.000 s (the end of the path)"),
        "{text}"
    );
    // A skip past the end of the path exits 2 naming it.
    let (code, _, err) = xytune(&["sim", "--scenario", f, "--skip", "11"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--skip 11") && err.contains("the end of the path (10.000 s)"),
        "{err}"
    );
}

#[test]
fn csv_dash_writes_the_trace_to_stdout_alone() {
    let f = short_circle("csv-dash.json");
    let file = tmp("csv-dash.csv");
    let (code, _, err) = xytune(&[
        "sim",
        "--scenario",
        &f,
        "--csv",
        file.to_str().expect("utf8"),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = xytune(&["sim", "--scenario", &f, "--csv", "-"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("t,xd,yd,x,y,"),
        "{}",
        &out[..40.min(out.len())]
    );
    assert_eq!(out, std::fs::read_to_string(&file).expect("csv"));
    assert!(!std::path::Path::new("-").exists(), "no file named -");
}

#[test]
fn an_endless_or_huge_scenario_file_is_refused_after_the_cap() {
    let (code, out, err) = xytune(&["sim", "--scenario", "/dev/zero"]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty());
    assert!(
        err.contains("/dev/zero: larger than 262144 bytes, not read"),
        "{err}"
    );
}

#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    use std::io::{BufRead as _, BufReader};
    use std::process::{Command, Stdio};
    // A 10 s trace (a few MB of CSV, more than a pipe holds), read for one line (`| head -1`).
    let (_, json, _) = xytune(&["preset", "circle"]);
    let file = tmp("pipe.json");
    std::fs::write(&file, json).expect("write");
    let mut child = Command::new(env!("CARGO_BIN_EXE_xytune"))
        .args([
            "sim",
            "--scenario",
            file.to_str().expect("utf8"),
            "--csv",
            "-",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut line)
        .expect("a line");
    assert!(line.starts_with("t,xd,yd"), "{line}");
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.is_empty(), "quiet, no error or panic: {err}");
}

#[test]
fn a_limits_file_with_a_misspelt_key_is_refused_naming_the_closest_one() {
    use xytune_core::control_loop::ControlLoop;
    use xytune_core::safety::SafetyLimits;
    let s = xytune_core::presets::reproduction();
    let limits = SafetyLimits::for_scenario(&s, ControlLoop::new(&s).expect("loop").plan());
    let json = serde_json::to_string(&limits).expect("json");
    let first = json.split('"').nth(1).expect("a key").to_string();
    let typo = format!("{first}x");
    let file = tmp("limits-typo.json");
    std::fs::write(&file, json.replacen(&first, &typo, 1)).expect("write");
    let scenario = short_circle("limits-typo-scenario.json");
    let (code, _, err) = xytune(&[
        "run",
        "--stage",
        "sim",
        "--scenario",
        &scenario,
        "--limits",
        file.to_str().expect("utf8"),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!("unknown field `{typo}`"))
            && err.contains(&format!("did you mean `{first}`?")),
        "{err}"
    );
}
