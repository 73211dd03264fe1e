//! Over real UDP on 127.0.0.1: `xytune emulate` as a separate process, `xytune run` against
//! it, at a 5 ms period (this VM is not real-time: both ask for SCHED_FIFO, which is
//! ignored with a warning where not permitted).

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::io::{BufRead as _, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use serde_json::Value;
use xytune_core::scenario::Scenario;
use xytune_core::sim::Trace;
use xytune_core::timelaw::TimeLaw;

const BIN: &str = env!("CARGO_BIN_EXE_xytune");

/// One UDP test at a time: they pace real time and must not compete for the two cores.
static SERIAL: Mutex<()> = Mutex::new(());

/// The circle at a 5 ms period, traced once with an S-curve at 60 mm/s (≈2.8 s), on a
/// stage without a stiction peak (static = Coulomb friction) and with PID gains that are
/// well damped at 5 ms: a loop this slow on the paper's 3 g stage otherwise sits in a
/// stick-slip limit cycle, where one late cycle on a loaded VM changes the run.
fn scenario_5ms() -> Scenario {
    let mut s = common::scenario(3.0, 3.2);
    s.time_law = TimeLaw::Feedrate {
        feed: 0.06,
        accel: 0.5,
        jerk: 20.0,
    };
    s.control_period = 5e-3;
    for a in [&mut s.plant.x, &mut s.plant.y] {
        a.stiction = a.coulomb;
    }
    for g in [&mut s.gains.pid_x, &mut s.gains.pid_y] {
        g.kp = 100.0;
        g.ki = 1000.0;
        g.kd = 0.5;
    }
    s.validate().unwrap();
    s
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("xytune-udp-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Kills the child on drop, so a failing test leaves no emulator behind.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn emulator(scenario: &Path) -> (Killed, String) {
    emulator_with(scenario, &[])
}

/// `xytune emulate` of `scenario` with `extra` arguments; the process and its address.
fn emulator_with(scenario: &Path, extra: &[&str]) -> (Killed, String) {
    let mut child = Command::new(BIN)
        .args([
            "emulate",
            "--listen",
            "127.0.0.1:0",
            "--realtime",
            "--scenario",
        ])
        .arg(scenario)
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("unexpected emulator output {line:?}"))
        .to_string();
    (Killed(child), addr)
}

/// `xytune run` on `stage`. This VM is not real-time: it can miss a few 5 ms periods in a
/// row (seen: three in a row in each of five runs one after another), which the default
/// policy (three in a row stop the stage) would turn into a safety stop; these tests are
/// about the transport, so they allow 20 (the stop on overruns has its own lockstep tests).
fn run_args(stage: &str, scenario: &Path) -> Command {
    let mut c = Command::new(BIN);
    c.args([
        "run",
        "--json",
        "--realtime",
        "--max-overruns",
        "20",
        "--stage",
        stage,
        "--scenario",
    ])
    .arg(scenario);
    c
}

fn json_of(out: &std::process::Output) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{e}: stdout {:?} stderr {:?}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

/// Whether the host missed any of its own periods during a run (this VM is not real-time).
fn missed_periods(run: &Value) -> bool {
    run["jitter"]["overruns"].as_u64().unwrap_or(0) > 0
}

/// Whether a UDP run had neither bad cycles nor overruns of the host's own period.
fn clean_run(udp: &Value) -> bool {
    udp["link"]["bad"] == 0 && udp["jitter"]["overruns"] == 0
}

#[test]
fn a_whole_contour_over_udp_matches_the_in_process_simulation() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("contour");
    let s = scenario_5ms();
    let file = dir.join("scenario.json");
    std::fs::write(&file, s.to_json()).unwrap();

    let sim = run_args("sim", &file).arg("--lockstep").output().unwrap();
    assert_eq!(sim.status.code(), Some(0), "{sim:?}");
    let sim = json_of(&sim);

    // This VM is not real-time: a reply the loaded host did not get in 4 ms is a bad
    // cycle, and a period the host itself missed is an overrun (the drive holds the last
    // command longer); both are handled correctly but change the run, and the supervisor
    // stops a run that three overruns in a row, or the overshoot after a long one, make
    // unsafe, as it must. Compare metrics on a completed run with neither bad cycles nor
    // overruns (up to five attempts, each on a fresh emulator); an attempt may only end
    // complete, or in a safety stop after overruns.
    let logs = dir.join("logs");
    let mut completed: Option<Value> = None;
    let mut overrun_stops = 0;
    for attempt in 0..5 {
        let (_emu, addr) = emulator(&file);
        let out = run_args(&format!("udp://{addr}"), &file)
            .arg("--log")
            .arg(&logs)
            .output()
            .unwrap();
        let udp = json_of(&out);
        eprintln!("udp jitter {} link {}", udp["jitter"], udp["link"]);
        if out.status.code() == Some(3) && missed_periods(&udp) {
            eprintln!(
                "attempt {attempt}: stopped after the host missed periods: {}",
                udp["stop_message"]
            );
            assert_eq!(udp["completed"], false);
            overrun_stops += 1;
            continue;
        }
        assert_eq!(out.status.code(), Some(0), "{out:?}");
        eprintln!(
            "attempt {attempt}: sim {}\nudp {}",
            sim["metrics"], udp["metrics"]
        );
        assert_eq!(udp["completed"], true);
        assert_eq!(udp["cycles"].as_u64(), Some(s.steps() as u64));
        assert!(udp["link"]["max_error_counter"].as_u64().unwrap() < 10);
        let clean = clean_run(&udp);
        completed = Some(udp);
        if clean {
            break;
        }
    }
    let udp = completed.unwrap_or_else(|| {
        panic!("all {overrun_stops} attempts stopped on real-time overruns: the host is too loaded")
    });
    let m = |v: &Value, k: &str| v["metrics"][k].as_f64().unwrap();
    if clean_run(&udp) {
        for k in ["ate_um", "rms_um", "contour_mean_um"] {
            let (a, b) = (m(&sim, k), m(&udp, k));
            assert!((a - b).abs() <= 0.2 * a + 1.0, "{k}: sim {a} vs udp {b}");
        }
    } else {
        // No clean run in five attempts: the averages must still agree loosely (a late period
        // puts one spike in the error, which the RMS is made of, so it is not compared).
        for k in ["ate_um", "contour_mean_um"] {
            let (a, b) = (m(&sim, k), m(&udp, k));
            assert!((a - b).abs() <= 0.2 * a + 30.0, "{k}: sim {a} vs udp {b}");
        }
    }

    // The run log: four complete files, the trace in `xytune sim --csv` columns.
    let run_dir = PathBuf::from(udp["log"].as_str().unwrap());
    let mut names: Vec<String> = std::fs::read_dir(&run_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["events.csv", "scenario.token", "summary.json", "trace.csv"]
    );
    let trace =
        Trace::from_csv(&std::fs::read_to_string(run_dir.join("trace.csv")).unwrap()).unwrap();
    assert_eq!(trace.len(), s.steps());
    let token = std::fs::read_to_string(run_dir.join("scenario.token")).unwrap();
    assert_eq!(Scenario::from_token(&token).unwrap(), s);
    let events = std::fs::read_to_string(run_dir.join("events.csv")).unwrap();
    assert!(events.starts_with("cycle,t,kind,detail"));
    assert!(events.contains(",end,completed"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn killing_the_emulator_mid_run_ends_the_run_with_exit_3_within_a_few_cycles() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("kill");
    let file = dir.join("scenario.json");
    let s = scenario_5ms();
    std::fs::write(&file, s.to_json()).unwrap();
    // On this VM the host can miss periods before the kill, and the supervisor may stop
    // the run for that first (overruns, or the overshoot they cause): then try again.
    let mut attempts = 0;
    let (out, v) = loop {
        let (mut emu, addr) = emulator(&file);
        let run = run_args(&format!("udp://{addr}"), &file)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut run = Killed(run);
        std::thread::sleep(Duration::from_millis(1000));
        emu.0.kill().unwrap();
        emu.0.wait().unwrap();
        // Generous bound so a hung driver fails the test instead of hanging it.
        let give_up = Instant::now() + Duration::from_secs(20);
        while run.0.try_wait().unwrap().is_none() {
            assert!(Instant::now() < give_up, "xytune run did not stop");
            std::thread::sleep(Duration::from_millis(10));
        }
        let child = std::mem::replace(
            &mut run.0,
            Command::new(BIN).arg("--version").spawn().unwrap(),
        );
        let out = child.wait_with_output().unwrap();
        let v = json_of(&out);
        attempts += 1;
        if v["stop"]["reason"]["reason"] != "stage" && missed_periods(&v) && attempts < 3 {
            eprintln!(
                "attempt {attempts}: stopped after missed periods: {}",
                v["stop_message"]
            );
            continue;
        }
        break (out, v);
    };
    assert_eq!(out.status.code(), Some(3), "{out:?}");
    assert_eq!(v["completed"], false);
    assert_eq!(v["stop"]["category"], "Cat0", "{}", v["stop_message"]);
    assert_eq!(v["stop"]["reason"]["reason"], "stage");
    assert_eq!(v["stop"]["reason"]["kind"], "link_lost");
    // The stop says what the link said, not only its kind.
    let message = v["stop_message"].as_str().unwrap();
    assert!(message.contains("error counter reached"), "{message}");
    let cycles = v["cycles"].as_u64().unwrap();
    assert!(
        // At least 20 cycles before the kill: on this VM, starting both processes and the
        // handshake can take 600 ms of the 1 s before it.
        (20..s.steps() as u64 - 10).contains(&cycles),
        "stopped mid-run at {cycles}"
    );
    // The stop came on the fifth bad cycle after the last good reply.
    assert_eq!(v["link"]["max_bad_run"], 5);
    assert_eq!(v["stop"]["cycle"].as_u64().unwrap() + 1, cycles);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("safety stop: category 0 stop at cycle"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn invalid_input_exits_2() {
    let out = Command::new(BIN)
        .args(["run", "--stage", "sim", "--scenario", "xy1.notatoken"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let dir = temp_dir("invalid");
    let file = dir.join("s.json");
    std::fs::write(&file, scenario_5ms().to_json()).unwrap();
    let out = Command::new(BIN)
        .args(["run", "--stage", "serial:/dev/ttyS0", "--scenario"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    for n in ["0", "1001", "many"] {
        let out = Command::new(BIN)
            .args(["run", "--stage", "sim", "--max-overruns", n, "--scenario"])
            .arg(&file)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--max-overruns {n}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--max-overruns"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_after_an_aborted_one_approaches_the_start_and_completes() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("approach");
    let s = scenario_5ms();
    let file = dir.join("scenario.json");
    std::fs::write(&file, s.to_json()).unwrap();
    for attempt in 0..3 {
        let (_emu, addr) = emulator(&file);
        let stage = format!("udp://{addr}");
        // A run stopped by Ctrl-C a second in: the stage is left mid-contour.
        let child = run_args(&stage, &file)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1200));
        let _ = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status();
        let first = child.wait_with_output().unwrap();
        assert_eq!(first.status.code(), Some(3), "{first:?}");
        let first = json_of(&first);
        assert_eq!(first["completed"], false);
        // The next run moves to the start, then runs the whole contour.
        let out = run_args(&stage, &file).output().unwrap();
        let run = json_of(&out);
        if out.status.code() == Some(3) && missed_periods(&run) {
            eprintln!("attempt {attempt}: stopped after the host missed periods");
            continue;
        }
        assert_eq!(out.status.code(), Some(0), "{out:?}");
        let a = &run["approach"];
        eprintln!("attempt {attempt}: approach {a}");
        assert!(a["distance_mm"].as_f64().unwrap() > 1.0, "{a}");
        assert!(a["final_error_um"].as_f64().unwrap() < 50.0, "{a}");
        assert_eq!(run["completed"], true);
        assert_eq!(run["cycles"].as_u64(), Some(s.steps() as u64));
        // A jog over UDP: to a point inside the soft limits, then refused outside them.
        let jog = |to: &str| {
            Command::new(BIN)
                .args([
                    "move",
                    "--json",
                    "--realtime",
                    "--stage",
                    &stage,
                    "--to",
                    to,
                ])
                .arg("--scenario")
                .arg(&file)
                .output()
                .unwrap()
        };
        let out = jog("0,-10");
        if out.status.code() == Some(3) {
            eprintln!("attempt {attempt}: the jog stopped: {out:?}");
            continue;
        }
        assert_eq!(out.status.code(), Some(0), "{out:?}");
        let mv = json_of(&out);
        assert_eq!(mv["to_mm"], serde_json::json!([0.0, -10.0]));
        assert!(mv["final_error_um"].as_f64().unwrap() < 50.0, "{mv}");
        let out = jog("0,-500");
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains("outside the soft limits"));
        // ILC trials back to back on the drive: each begins with the move to the start.
        let ilc = dir.join("ilc.json");
        let mut with_ilc = s.clone();
        with_ilc.ilc = Some(xytune_core::ilc::IlcSpec::default());
        std::fs::write(&ilc, with_ilc.to_json()).unwrap();
        let out = run_args(&stage, &ilc)
            .args(["--trials", "2"])
            .output()
            .unwrap();
        if out.status.code() == Some(3) {
            eprintln!("attempt {attempt}: a trial stopped: {out:?}");
            continue;
        }
        assert_eq!(out.status.code(), Some(0), "{out:?}");
        let series = json_of(&out);
        assert_eq!(series["trials"].as_array().unwrap().len(), 2, "{series}");
        let _ = std::fs::remove_dir_all(&dir);
        return;
    }
    panic!("three attempts stopped on real-time overruns: the host is too loaded");
}

#[test]
fn a_second_host_cannot_take_over_an_enabled_drive() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("second-host");
    let s = scenario_5ms();
    let file = dir.join("scenario.json");
    std::fs::write(&file, s.to_json()).unwrap();
    let (_emu, addr) = emulator(&file);
    let stage = format!("udp://{addr}");
    let first = run_args(&stage, &file)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    // While the first run holds the drive, a second host gets no answer at all.
    let second = run_args(&stage, &file).output().unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_ne!(second.status.code(), Some(0), "{err}");
    assert!(err.contains("no drive answered"), "{err}");
    let first = first.wait_with_output().unwrap();
    let run = json_of(&first);
    // The first run is not disturbed by the refused frames: it completes, unless this
    // loaded VM missed its own periods (then the stop names them, not the other host).
    if first.status.code() == Some(3) {
        assert!(missed_periods(&run), "{}", run["stop_message"]);
    } else {
        assert_eq!(first.status.code(), Some(0), "{first:?}");
        assert_eq!(run["completed"], true);
        assert_eq!(run["link"]["bad"], 0, "{}", run["link"]);
    }
    // Once it has ended (drive disabled), another host may start a session.
    let third = run_args(&stage, &file).output().unwrap();
    let third_json = json_of(&third);
    assert!(
        third.status.code() == Some(0) || missed_periods(&third_json),
        "{third:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_emulators_loop_delay_is_checked_and_reported() {
    let out = Command::new(BIN)
        .args(["emulate", "--listen", "127.0.0.1:0", "--loop-delay", "9"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--loop-delay 9") && err.contains("[0, 4]"),
        "{err}"
    );
    // A valid delay is served (it sets the emulated stage's `loop_delay`, whose effect on
    // each controller lockstep_controllers.rs measures).
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("loop-delay");
    let s = common::scenario(3.0, 3.0).with_controller(xytune_core::scenario::ControllerKind::Smc);
    let file = dir.join("scenario.json");
    std::fs::write(&file, s.to_json()).unwrap();
    // `emulator_with` panics unless the emulator prints the address it listens on.
    let (_emu, addr) = emulator_with(&file, &["--loop-delay", "1"]);
    assert!(addr.starts_with("127.0.0.1:"), "{addr}");
    let _ = std::fs::remove_dir_all(&dir);
}
