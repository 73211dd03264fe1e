//! `xytune tune` run as a user would: bad input exits 2 naming the problem; a small tune
//! writes a scenario that `xytune sim` accepts.

#![allow(clippy::expect_used)]

mod cli;
use cli::{tmp, xytune};

/// The reproduction preset cut to `seconds`, written to a file.
fn short_scenario(name: &str, seconds: f64) -> String {
    let (code, json, err) = xytune(&["preset", "reproduction"]);
    assert_eq!(code, 0, "{err}");
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
    v["duration"] = serde_json::json!(seconds);
    let file = tmp(name);
    std::fs::write(&file, v.to_string()).expect("write");
    file.to_str().expect("utf8").to_string()
}

#[test]
fn bad_input_exits_2_naming_the_problem() {
    let s = short_scenario("bad.json", 0.1);
    let cases: [(&[&str], &str); 9] = [
        (
            &["--free", "gains.cmac.nonesuch"],
            "gains.cmac.nonesuch: unknown field",
        ),
        (&["--free", "gains.cmac"], "gains.cmac: not a number"),
        (
            &["--free", "gains.cmac.c1=5..5"],
            "gains.cmac.c1: empty range",
        ),
        (
            &["--free", "gains.cmac.c1=9..5"],
            "gains.cmac.c1: inverted range",
        ),
        (
            &["--free", "gains.cmac.r1:log"],
            "gains.cmac.r1: a log scale needs min > 0",
        ),
        (
            &["--free", "gains.cmac.c1:cubic"],
            "unknown scale \"cubic\"",
        ),
        (&["--free", "gains.cmac.c1=a..5"], "\"a\" is not a number"),
        (
            &["--train", "circle,square"],
            "--train: unknown contour \"square\"",
        ),
        (&["--budget", "0"], "--budget 0"),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["tune", "--scenario", &s];
        for flag in ["--free", "--train", "--budget"] {
            if !extra.contains(&flag) {
                args.extend(match flag {
                    "--free" => ["--free", "gains.cmac.c1"],
                    "--train" => ["--train", "circle"],
                    _ => ["--budget", "3"],
                });
            }
        }
        args.extend(extra);
        let (code, out, err) = xytune(&args);
        assert_eq!(code, 2, "{args:?}: {out} {err}");
        assert!(
            err.contains(expected),
            "{args:?}: {err:?} lacks {expected:?}"
        );
    }
    let (code, _, err) = xytune(&[
        "tune",
        "--scenario",
        &s,
        "--free",
        "gains.cmac.c1",
        "--budget",
        "3",
        "--train",
        "circle",
        "--validate",
        "heart,nope",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--validate: unknown contour \"nope\""),
        "{err}"
    );
}

#[test]
fn a_small_tune_writes_a_scenario_that_sim_accepts() {
    let s = short_scenario("small.json", 0.3);
    let out = tmp("tuned.json");
    let out_s = out.to_str().expect("utf8");
    let (code, json, err) = xytune(&[
        "tune",
        "--scenario",
        &s,
        "--free",
        "gains.cmac.c1,gains.cmac.eta=10..1000",
        "--budget",
        "9",
        "--train",
        "circle",
        "--validate",
        "star",
        "--plants",
        "robust",
        "--jobs",
        "2",
        "--json",
        "--out",
        out_s,
    ]);
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value = serde_json::from_str(&json).expect("json report");
    assert_eq!(report["evaluations"], 9);
    assert_eq!(report["plants"], "robust");
    let contours = report["contours"].as_array().expect("contours");
    assert_eq!(contours.len(), 2);
    assert_eq!(contours[0]["contour"], "circle");
    assert_eq!(contours[0]["held_out"], false);
    assert_eq!(contours[1]["held_out"], true);
    for key in ["before_um", "after_um"] {
        assert!(report["train"][key].as_f64().is_some(), "{report}");
        assert!(report["validation"][key].as_f64().is_some(), "{report}");
    }
    // The best is never worse than the start on the training contours.
    assert!(report["train"]["after_um"].as_f64() <= report["train"]["before_um"].as_f64());
    let free = report["free"].as_array().expect("free");
    assert_eq!(free[0]["path"], "gains.cmac.c1");
    assert_eq!(free[0]["before"], 300.0);
    assert_eq!(free[1]["scale"], "log");
    assert_eq!(free[1]["min"], 10.0);
    // The tuned scenario: the whole scenario, with the tuned values, as `sim` reads it.
    let tuned: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("out")).expect("out json");
    assert_eq!(tuned["gains"]["cmac"]["c1"], free[0]["after"]);
    assert_eq!(tuned["gains"]["cmac"]["eta"], free[1]["after"]);
    assert_eq!(tuned["duration"], 0.3);
    let (code, _, err) = xytune(&["sim", "--scenario", out_s]);
    assert_eq!(code, 0, "{err}");
}
