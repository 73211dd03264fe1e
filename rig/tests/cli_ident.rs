//! `xytune excite`, `xytune fit` and `xytune frf` run as a user would, on the simulated
//! stage in lockstep: parameters hidden in the scenario's true plant are recovered, the
//! frequency response of a mass–damper matches its analytic one, the supervisor stops an
//! excitation that would leave the soft limits, and bad logs are refused naming the
//! problem. Each test prints its figures (`cargo test -- --nocapture`).

#![allow(clippy::expect_used, clippy::unwrap_used)]

mod cli;
use cli::{tmp, xytune};

use serde_json::{json, Value};

/// The reproduction preset as an identification scenario: a 2 s time law (so the derived
/// speed limit is 300 mm/s: the 3 g axis reaches 70 mm/s within a few periods of any
/// current above its breakaway), the encoder at 0.5 µm with 0.2 µm of noise, and on X a
/// Stribeck velocity of 20 mm/s (the paper's 10 m/s is flat at any reachable speed).
fn base(seed: u64) -> Value {
    let (code, text, err) = xytune(&["preset", "reproduction"]);
    assert_eq!(code, 0, "{err}");
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["time_law"]["period"] = json!(2.0);
    v["duration"] = json!(2.0);
    v["sensing"]["resolution"] = json!(5e-7);
    v["sensing"]["noise"] = json!(2e-7);
    v["plant"]["x"]["stribeck_velocity"] = json!(0.02);
    v["seed"] = json!(seed);
    v
}

/// [`base`] with the true X axis hidden from the nominal one: mass ×1.3 and friction ×0.8
/// (`plant.mismatch`), and a constant 0.03 N push (a step disturbance from t = 0) that
/// makes the true load 0.07 N where the nominal says 0.1 N.
fn hidden(seed: u64) -> Value {
    let mut v = base(seed);
    v["plant"]["mismatch"] = json!({"mass": 1.3, "friction": 0.8, "kt": 1.0});
    v["disturbance"]["step_force"] = json!([0.03, 0.0]);
    v["disturbance"]["step_time"] = json!(0.0);
    v
}

fn write(name: &str, v: &Value) -> String {
    let p = tmp(name);
    std::fs::write(&p, v.to_string()).unwrap();
    p.to_str().unwrap().to_string()
}

fn log_dir(name: &str) -> String {
    let p = tmp(name);
    let _ = std::fs::remove_dir_all(&p);
    p.to_str().unwrap().to_string()
}

/// `xytune excite --stage sim --lockstep` with `extra` arguments; its exit code and stderr.
fn excite(scenario: &str, log: &str, extra: &[&str]) -> (i32, String) {
    let mut args = vec![
        "excite",
        "--stage",
        "sim",
        "--lockstep",
        "--scenario",
        scenario,
        "--log",
        log,
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = xytune(&args);
    (code, err)
}

const FRICTION_RUN: [&str; 10] = [
    "--axis",
    "x",
    "--signal",
    "multisine",
    "--band",
    "10-60",
    "--amplitude",
    "0.28",
    "--duration",
    "4",
];

/// Excite `axis` of the scenarios `scenario(seed)` for seeds 1–3 with `run`, fit, print
/// each estimate's error against `truth` (name, value, tolerance) and fail on any beyond
/// its tolerance.
fn recover(
    axis: &str,
    scenario: impl Fn(u64) -> Value,
    run: &[&str],
    truth: [(&str, f64, f64); 6],
    mass: f64,
) {
    let mut failures = Vec::new();
    for seed in [1u64, 2, 3] {
        let sc = write(&format!("hidden-{axis}-{seed}.json"), &scenario(seed));
        let log = log_dir(&format!("hidden-{axis}-{seed}"));
        let t0 = std::time::Instant::now();
        let (code, err) = excite(&sc, &log, run);
        assert_eq!(code, 0, "{err}");
        let (code, out, err) = xytune(&["fit", "--log", &log, "--json"]);
        assert_eq!(code, 0, "{err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["axis"], axis);
        let est = v["estimates"].as_array().unwrap();
        println!(
            "axis {axis}, seed {seed}: fit {:.2} % on the held-out quarter, residual {:.3e} m/s, {} simulations, {:.1} s",
            v["fit_percent"].as_f64().unwrap(),
            v["residual_rms"].as_f64().unwrap(),
            v["solver_evaluations"],
            t0.elapsed().as_secs_f64()
        );
        for (name, want, tol) in truth {
            let e = est.iter().find(|e| e["name"] == name).unwrap();
            let got = e["value"].as_f64().unwrap();
            let rel = got / want - 1.0;
            println!(
                "  {name:<18} {got:>12.5e} (true {want:.5e}, se {:.2e}): error {:+.3} % (tolerance {:.0} %)",
                e["std_error"].as_f64().unwrap(),
                100.0 * rel,
                100.0 * tol
            );
            if rel.abs() > tol {
                failures.push(format!(
                    "axis {axis}, seed {seed}: {name} off by {:+.2} %",
                    100.0 * rel
                ));
            }
        }
        // M from the nominal K_t: the true mass, since K_t is not mismatched here.
        let m = v["plant"]["mass"].as_f64().unwrap();
        println!("  mass (nominal K_t) {m:.5e} kg, true {mass:.5e} kg");
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn hidden_parameters_are_recovered_over_three_seeds() {
    // The true X axis: K_t 0.96 N/A, M 3.9 g, B 0.08 N·s/m, F_c 0.12 N, F_s 0.192 N,
    // V_s 20 mm/s, F_L 0.07 N.
    let m = 0.003 * 1.3;
    let truth = [
        ("b", 0.96 / m, 0.05),
        ("viscous_per_mass", 0.1 * 0.8 / m, 0.05),
        ("coulomb_per_mass", 0.15 * 0.8 / m, 0.10),
        ("stiction_per_mass", 0.24 * 0.8 / m, 0.25),
        ("stribeck_velocity", 0.02, 0.25),
        ("load_per_mass", (0.1 - 0.03) / m, 0.10),
    ];
    recover("x", hidden, &FRICTION_RUN, truth, m);
}

#[test]
fn hidden_y_axis_with_other_plant_values_is_recovered() {
    // Y's plant values changed outright (B 0.2 N·s/m, V_s 15 mm/s), then mass ×1.3 and
    // friction ×0.8, and a 0.02 N pull making the true load 0.12 N: M 3.64 g, B 0.16 N·s/m,
    // F_c 0.12 N, F_s 0.16 N.
    let scenario = |seed| {
        let mut v = hidden(seed);
        v["plant"]["y"]["stribeck_velocity"] = json!(0.015);
        v["plant"]["y"]["viscous"] = json!(0.2);
        v["disturbance"]["step_force"] = json!([0.0, -0.02]);
        v
    };
    let m = 0.0028 * 1.3;
    let truth = [
        ("b", 0.96 / m, 0.05),
        ("viscous_per_mass", 0.2 * 0.8 / m, 0.05),
        ("coulomb_per_mass", 0.15 * 0.8 / m, 0.10),
        ("stiction_per_mass", 0.2 * 0.8 / m, 0.25),
        ("stribeck_velocity", 0.015, 0.25),
        ("load_per_mass", (0.1 + 0.02) / m, 0.10),
    ];
    let run = [
        "--axis",
        "y",
        "--signal",
        "multisine",
        "--band",
        "10-60",
        "--amplitude",
        "0.26",
        "--duration",
        "4",
    ];
    recover("y", scenario, &run, truth, m);
}

#[test]
fn fitted_axis_applies_to_a_scenario_that_sim_runs() {
    let sc = write("apply.json", &hidden(1));
    let log = log_dir("apply");
    let (code, err) = excite(&sc, &log, &FRICTION_RUN);
    assert_eq!(code, 0, "{err}");
    let frag = tmp("apply-plant.json");
    let whole = tmp("apply-scenario.json");
    let (code, out, err) = xytune(&["fit", "--log", &log, "--out", frag.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("not identified separately"), "{out}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&frag).unwrap()).unwrap();
    assert!(v["plant"]["x"]["mass"].as_f64().unwrap() > 0.0);
    let (code, _, err) = xytune(&[
        "fit",
        "--log",
        &log,
        "--apply-to",
        &sc,
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = xytune(&["sim", "--scenario", whole.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn mass_damper_frequency_response_matches_the_analytic_one() {
    // Friction, load and backlash off on X; no mismatch: the stage is the nominal model.
    let mut v = base(11);
    for k in ["coulomb", "stiction", "load", "backlash"] {
        v["plant"]["x"][k] = json!(0.0);
    }
    let sc = write("linear.json", &v);
    let log = log_dir("linear");
    let (code, err) = excite(
        &sc,
        &log,
        &[
            "--axis",
            "x",
            "--signal",
            "multisine",
            "--band",
            "1-120",
            "--amplitude",
            "0.02",
            "--duration",
            "10",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = xytune(&["frf", "--log", &log, "--json"]);
    assert_eq!(code, 0, "{err}");
    let r: Value = serde_json::from_str(&out).unwrap();
    let (mut db, mut deg, mut coh, mut n) = (0.0f64, 0.0f64, 1.0f64, 0);
    for row in r["rows"].as_array().unwrap() {
        let f = row["f_hz"].as_f64().unwrap();
        if !(2.0..=100.0).contains(&f) {
            continue;
        }
        n += 1;
        let d = row["mag_db"].as_f64().unwrap() - row["model_mag_db"].as_f64().unwrap();
        let mut p = row["phase_deg"].as_f64().unwrap() - row["model_phase_deg"].as_f64().unwrap();
        p = (p + 180.0).rem_euclid(360.0) - 180.0;
        db = db.max(d.abs());
        deg = deg.max(p.abs());
        coh = coh.min(row["coherence"].as_f64().unwrap());
    }
    println!("2–100 Hz, {n} lines: worst |ΔdB| {db:.3}, worst |Δphase| {deg:.3}°, least coherence {coh:.4}");
    assert!(n > 90);
    assert!(db < 1.0 && deg < 5.0 && coh > 0.95);
    let (code, out, _) = xytune(&["frf", "--log", &log, "--csv"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("f_hz,mag_db,phase_deg,coherence,model_mag_db,model_phase_deg"));
    // Beside the fitted model instead of the nominal: the fit of this log is linear too.
    let plant = tmp("linear-plant.json");
    let (code, _, err) = xytune(&["fit", "--log", &log, "--out", plant.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = xytune(&[
        "frf",
        "--log",
        &log,
        "--json",
        "--model",
        plant.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let r: Value = serde_json::from_str(&out).unwrap();
    println!(
        "fitted model: b = {:.4e} m/s²/A, B/M = {:.4e} 1/s (nominal 3.2e2, 3.333e1)",
        r["b"].as_f64().unwrap(),
        r["viscous_per_mass"].as_f64().unwrap()
    );
    assert!((r["b"].as_f64().unwrap() / 320.0 - 1.0).abs() < 0.01);
}

#[test]
fn supervisor_stops_an_excitation_that_would_leave_the_soft_limits() {
    let sc = write("trip.json", &hidden(1));
    // Soft limits 1 mm either side of the middle (tighter than derived, so accepted).
    let lim = tmp("trip-limits.json");
    std::fs::write(
        &lim,
        r#"{"soft_min": [-0.001, -0.001], "soft_max": [0.001, 0.001]}"#,
    )
    .unwrap();
    let log = log_dir("trip");
    let (code, err) = excite(
        &sc,
        &log,
        &[
            "--axis",
            "x",
            "--signal",
            "multisine",
            "--band",
            "1-3",
            "--amplitude",
            "0.3",
            "--duration",
            "4",
            "--limits",
            lim.to_str().unwrap(),
        ],
    );
    println!("{}", err.trim());
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("soft limit"), "{err}");
    let events = std::fs::read_to_string(format!("{log}/events.csv")).unwrap();
    assert!(events.contains("stop"), "{events}");
    let trace = std::fs::read_to_string(format!("{log}/trace.csv")).unwrap();
    let worst = trace
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse::<f64>().unwrap().abs())
        .fold(0.0, f64::max);
    println!(
        "largest |x| {:.3} mm against the 1 mm soft limit",
        worst * 1e3
    );
    assert!(worst < 1e-3);
    // With the derived limits the same kind of push trips too (here on speed, first).
    let log = log_dir("trip-derived");
    let (code, err) = excite(
        &sc,
        &log,
        &[
            "--axis",
            "x",
            "--signal",
            "multisine",
            "--band",
            "0.5-2",
            "--amplitude",
            "1.0",
            "--duration",
            "4",
        ],
    );
    println!("{}", err.trim());
    assert_eq!(code, 3, "{err}");
}

/// A good friction log, copied to `name` with `edit` applied to its trace.
fn edited_log(name: &str, edit: impl Fn(&str) -> String) -> String {
    let src = log_dir("good-src");
    if !std::path::Path::new(&format!("{src}/summary.json")).exists() {
        let sc = write("good.json", &hidden(2));
        let (code, err) = excite(&sc, &src, &FRICTION_RUN);
        assert_eq!(code, 0, "{err}");
    }
    let dst = log_dir(name);
    std::fs::create_dir_all(&dst).unwrap();
    for f in ["scenario.token", "summary.json", "events.csv"] {
        std::fs::copy(format!("{src}/{f}"), format!("{dst}/{f}")).unwrap();
    }
    let trace = std::fs::read_to_string(format!("{src}/trace.csv")).unwrap();
    std::fs::write(format!("{dst}/trace.csv"), edit(&trace)).unwrap();
    dst
}

fn refused(args: &[&str], needle: &str) {
    let (code, _, err) = xytune(args);
    println!("{:?} → {code}: {}", args[0], err.trim());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(needle), "{needle:?} not in {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_logs_exit_2_naming_the_problem() {
    // One source log for every case (built once, in this test).
    let _ = std::fs::remove_dir_all(tmp("good-src"));
    // A column missing: drop `ux`.
    let log = edited_log("no-ux", |t| {
        t.lines()
            .map(|l| {
                let mut c: Vec<&str> = l.split(',').collect();
                c.remove(7);
                c.join(",")
            })
            .collect::<Vec<_>>()
            .join("\n")
    });
    refused(&["fit", "--log", &log], "lacks the column \"ux\"");
    refused(&["frf", "--log", &log], "lacks the column \"ux\"");
    // A NaN in the positions.
    let log = edited_log("nan", |t| {
        t.lines()
            .enumerate()
            .map(|(i, l)| {
                if i == 500 {
                    let mut c: Vec<String> = l.split(',').map(String::from).collect();
                    c[3] = "NaN".into();
                    c.join(",")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    });
    refused(&["fit", "--log", &log], "column \"x\": non-finite value");
    // Too short for the band: 0.2 s of a 10–60 Hz run.
    let log = edited_log("short", |t| {
        t.lines().take(201).collect::<Vec<_>>().join("\n")
    });
    refused(&["fit", "--log", &log], "too short for its band");
    // Saturated: a tenth of the current at the 3 A limit.
    let log = edited_log("saturated", |t| {
        t.lines()
            .enumerate()
            .map(|(i, l)| {
                if i > 0 && i % 10 == 0 {
                    let mut c: Vec<String> = l.split(',').map(String::from).collect();
                    c[7] = "3e0".into();
                    c.join(",")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    });
    refused(&["fit", "--log", &log], "saturated at the 3 A limit");
    // The other axis.
    let log = edited_log("other", |t| t.to_string());
    refused(
        &["fit", "--log", &log, "--axis", "y"],
        "axis y was not excited",
    );
    // Not a log at all.
    refused(
        &["fit", "--log", &tmp("nowhere").to_string_lossy()],
        "cannot read",
    );
}

#[test]
fn bad_excitation_arguments_exit_2() {
    let sc = write("args.json", &base(1));
    let log = log_dir("args");
    let cases: [(&[&str], &str); 4] = [
        (
            &[
                "--axis",
                "x",
                "--signal",
                "chirp",
                "--band",
                "60-10",
                "--amplitude",
                "0.1",
                "--duration",
                "1",
            ],
            "need 0 < low < high",
        ),
        (
            &[
                "--axis",
                "x",
                "--signal",
                "chirp",
                "--band",
                "ten",
                "--amplitude",
                "0.1",
                "--duration",
                "1",
            ],
            "expected F1-F2",
        ),
        (
            &[
                "--axis",
                "x",
                "--signal",
                "chirp",
                "--band",
                "5-50",
                "--amplitude",
                "9",
                "--duration",
                "1",
            ],
            "above the current limit",
        ),
        (
            &[
                "--axis",
                "x",
                "--signal",
                "chirp",
                "--band",
                "5-50",
                "--amplitude",
                "0.1",
                "--duration",
                "0",
            ],
            "duration",
        ),
    ];
    for (extra, needle) in cases {
        let (code, err) = excite(&sc, &log, extra);
        println!("{extra:?} → {code}: {}", err.trim());
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(needle), "{needle:?} not in {err}");
    }
}
