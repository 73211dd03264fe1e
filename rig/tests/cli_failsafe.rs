//! `xytune run` fails safe: SIGTERM and SIGHUP stop it as Ctrl-C does (category 1, the log
//! closed); a killed run leaves the rows and events it had streamed; a log path that cannot
//! be written is refused before anything moves. Real time on the simulated stage (signals
//! need a run that lasts).
#![cfg(unix)]
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod cli;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_xytune");

fn circle() -> PathBuf {
    let (code, out, _) = cli::xytune(&["preset", "circle"]);
    assert_eq!(code, 0);
    let path = cli::tmp("failsafe-circle.json");
    std::fs::write(&path, out).unwrap();
    path
}

/// Start a real-time run of the circle logging under `logs`, send `signal` a second in, and
/// return its exit status and JSON summary (`None` when it printed none).
fn signalled(signal: &str, logs: &Path) -> (Option<i32>, Option<Value>) {
    let _ = std::fs::remove_dir_all(logs);
    let child = Command::new(BIN)
        .args([
            "run",
            "--stage",
            "sim",
            "--realtime",
            "--max-overruns",
            "1000",
            "--json",
        ])
        .arg("--scenario")
        .arg(circle())
        .arg("--log")
        .arg(logs)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    let sent = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    (out.status.code(), serde_json::from_slice(&out.stdout).ok())
}

fn run_dir(logs: &Path) -> PathBuf {
    let dirs: Vec<PathBuf> = std::fs::read_dir(logs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(dirs.len(), 1, "{dirs:?}");
    dirs[0].clone()
}

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

#[test]
fn sigterm_and_sighup_stop_as_ctrl_c_does_and_close_the_log() {
    for signal in ["TERM", "HUP"] {
        let logs = cli::tmp(&format!("failsafe-{signal}"));
        let (code, summary) = signalled(signal, &logs);
        assert_eq!(code, Some(3), "SIG{signal}");
        let summary = summary.expect("a summary");
        assert_eq!(summary["completed"], false);
        let stop = summary["stop_message"].as_str().unwrap();
        assert!(
            stop.contains("category 1") && stop.contains("operator"),
            "{stop}"
        );
        let dir = run_dir(&logs);
        assert_eq!(
            names(&dir),
            ["events.csv", "scenario.token", "summary.json", "trace.csv"],
            "SIG{signal}: closed, the partial files gone"
        );
        let events = std::fs::read_to_string(dir.join("events.csv")).unwrap();
        assert!(events.contains("SIGTERM or SIGHUP"), "{events}");
        assert!(
            events.contains(",stop,") && events.contains(",end,stopped"),
            "{events}"
        );
    }
}

#[test]
fn a_killed_run_leaves_what_it_had_streamed() {
    let logs = cli::tmp("failsafe-KILL");
    let (code, summary) = signalled("KILL", &logs);
    assert_eq!(code, None, "killed by the signal");
    assert!(summary.is_none());
    let dir = run_dir(&logs);
    assert_eq!(
        names(&dir),
        ["events.partial.csv", "scenario.token", "trace.partial.csv"]
    );
    let rows = std::fs::read_to_string(dir.join("trace.partial.csv")).unwrap();
    let n = rows.lines().count();
    // Flushed every 100 rows: most of the second that ran is there.
    assert!(n > 500, "{n} lines");
    assert!(rows.starts_with("t,xd,yd,x,y,ex,ey,ux,uy"));
    let events = std::fs::read_to_string(dir.join("events.partial.csv")).unwrap();
    assert!(events.contains(",start,"), "{events}");
}

#[test]
fn a_log_path_that_cannot_be_written_is_refused_before_anything_moves() {
    let file = circle();
    let blocker = cli::tmp("failsafe-not-a-dir");
    std::fs::write(&blocker, "a file").unwrap();
    let (code, out, err) = cli::xytune(&[
        "run",
        "--stage",
        "sim",
        "--lockstep",
        "--scenario",
        file.to_str().unwrap(),
        "--log",
        blocker.join("logs").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot create the run log"), "{err}");
    assert!(out.is_empty(), "nothing ran: {out}");
}
