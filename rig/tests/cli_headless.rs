//! The headless commands of `xytune`, run as a user would.

#![allow(clippy::expect_used)]

use std::process::Command;

fn xytune(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_xytune"))
        .args(args)
        .output()
        .expect("run xytune");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("xytune-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir.join(name)
}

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
    // The paper's claim under the reproduction conditions: DFCMACSMC beats the
    // conventional CMAC SMC on ATE and TESD on every contour.
    for contour in ["circle", "bowknot", "heart", "star"] {
        let get = |ctl: &str, key: &str| {
            rows.iter()
                .find(|r| r["contour"] == contour && r["controller"] == ctl)
                .and_then(|r| r[key].as_f64())
                .expect("row")
        };
        for key in ["ate_um", "tesd_um"] {
            assert!(
                get("dfcmacsmc", key) < get("cmac_smc", key),
                "{contour} {key}"
            );
        }
    }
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

#[test]
fn preset_help_and_errors_name_every_preset() {
    let (_, help, _) = xytune(&["help", "preset"]);
    let (code, _, err) = xytune(&["preset", "nonesuch"]);
    assert_eq!(code, 2);
    for name in xytune_core::presets::NAMES {
        assert!(help.contains(name), "{name} missing from: {help}");
        assert!(err.contains(name), "{name} missing from: {err}");
        let (code, json, _) = xytune(&["preset", name]);
        assert_eq!(code, 0, "{name}");
        assert!(json.contains("\"version\""), "{name}");
    }
}
