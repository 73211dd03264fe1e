//! `xytune move` on the simulated stage: a jog ends on its target; a target outside the
//! soft limits and a malformed one exit 2 before anything moves; the start is "already
//! there".
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod cli;

use cli::xytune;
use serde_json::Value;

fn circle() -> String {
    let (code, out, _) = xytune(&["preset", "circle"]);
    assert_eq!(code, 0);
    let path = cli::tmp("move-circle.json");
    std::fs::write(&path, out).unwrap();
    path.to_string_lossy().into_owned()
}

fn jog(scenario: &str, to: &str) -> (i32, String, String) {
    xytune(&[
        "move",
        "--stage",
        "sim",
        "--lockstep",
        "--json",
        "--scenario",
        scenario,
        "--to",
        to,
    ])
}

#[test]
fn a_jog_ends_on_its_target() {
    let f = circle();
    let (code, out, err) = jog(&f, "-12.5,7");
    assert_eq!(code, 0, "{err}");
    let r: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        r["from_mm"],
        serde_json::json!([25.0, 0.0]),
        "the contour's start"
    );
    assert_eq!(r["to_mm"], serde_json::json!([-12.5, 7.0]));
    assert!(
        (r["distance_mm"].as_f64().unwrap() - 38.1477).abs() < 1e-3,
        "{r}"
    );
    assert!(r["final_error_um"].as_f64().unwrap() < 5.0, "{r}");
    assert_eq!(r["stop"], Value::Null);
    let (code, out, _) = jog(&f, "25,0");
    assert_eq!(code, 0);
    assert!(out.contains("\"moved\": false"), "{out}");
}

#[test]
fn what_cannot_be_reached_safely_is_refused_before_anything_moves() {
    let f = circle();
    for (to, says) in [
        ("0,-31", "outside the soft limits"),
        ("1e9,0", "outside the soft limits"),
        ("12", "expected X,Y in mm"),
        ("a,b", "expected X,Y in mm"),
        ("nan,0", "expected X,Y in mm"),
    ] {
        let (code, _, err) = jog(&f, to);
        assert_eq!(code, 2, "{to}: {err}");
        assert!(err.contains(says), "{to}: {err}");
    }
}
