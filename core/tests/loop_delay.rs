//! The loop delay (`loop_delay`, control periods): what it does to the stage, and that a
//! scenario without it keeps its JSON and its run.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use xytune_core::hw::{Command, Stage as _, StopCategory};
use xytune_core::presets;
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_core::sim::{self, simulated_stage};

fn command(i: f64) -> Command {
    Command {
        current: [i, -i],
        enable: true,
    }
}

/// Positions after writing `currents` one period each to a stage with `delay`.
fn positions(delay: u32, currents: &[f64]) -> Vec<[f64; 2]> {
    let mut s = presets::reproduction().with_controller(ControllerKind::PidFf);
    s.loop_delay = delay;
    s.sensing.resolution = 1e-12; // read the position, not the encoder's steps
    let mut st = simulated_stage(&s).unwrap();
    currents
        .iter()
        .map(|&i| {
            st.write_command(&command(i)).unwrap();
            st.read_feedback().unwrap().pos
        })
        .collect()
}

#[test]
fn a_delayed_stage_applies_each_command_that_many_periods_later() {
    let currents = [0.8, -0.3, 1.2, 0.0, 0.5, 0.5, -1.0, 0.2];
    let now = positions(0, &currents);
    for d in 1..=3u32 {
        let d_us = d as usize;
        let mut shifted = vec![0.0; d_us];
        shifted.extend_from_slice(&currents[..currents.len() - d_us]);
        // The delayed stage's path under the commands is the ideal stage's under the same
        // commands written d periods later (zero current before the first).
        assert_eq!(positions(d, &currents), positions(0, &shifted), "delay {d}");
        assert_ne!(positions(d, &currents), now, "delay {d} changes the run");
    }
}

#[test]
fn a_stop_drops_the_commands_in_flight() {
    let mut s = presets::reproduction();
    s.loop_delay = 2;
    let mut a = simulated_stage(&s).unwrap();
    let mut b = simulated_stage(&s).unwrap();
    for st in [&mut a, &mut b] {
        st.write_command(&command(2.0)).unwrap();
        st.write_command(&command(2.0)).unwrap();
    }
    a.stop(StopCategory::Cat0).unwrap();
    // After the stop, whatever is written, no force: the stage coasts like one that never
    // had the two commands act (both were in flight).
    let mut idle = simulated_stage(&s).unwrap();
    for _ in 0..2 {
        idle.write_command(&command(0.0)).unwrap();
    }
    for _ in 0..5 {
        a.write_command(&command(2.0)).unwrap();
        idle.write_command(&command(0.0)).unwrap();
        assert_eq!(a.true_state()[0].pos, idle.true_state()[0].pos);
    }
    // Without the stop they act.
    b.write_command(&command(2.0)).unwrap();
    assert_ne!(b.true_state()[0].pos, idle.true_state()[0].pos);
}

#[test]
fn without_a_delay_the_field_is_not_written_and_old_files_read_as_zero() {
    let s = presets::reproduction();
    assert_eq!(s.loop_delay, 0);
    let json = s.to_json();
    assert!(!json.contains("loop_delay"), "not written when 0");
    let back = Scenario::from_json(&json).unwrap();
    assert_eq!(back, s);
    let mut d = s.clone();
    d.loop_delay = 1;
    let json = d.to_json();
    assert!(json.contains("\"loop_delay\": 1"), "{json}");
    assert_eq!(Scenario::from_json(&json).unwrap().loop_delay, 1);
    // A delay changes the run; none keeps it bit for bit.
    let mut short = s.clone();
    short.duration = 0.5;
    let mut delayed = short.clone();
    delayed.loop_delay = 1;
    assert_eq!(
        sim::run(&short).unwrap(),
        sim::run(&back_short(&short)).unwrap()
    );
    assert_ne!(sim::run(&short).unwrap().x, sim::run(&delayed).unwrap().x);
}

fn back_short(s: &Scenario) -> Scenario {
    Scenario::from_json(&s.to_json()).unwrap()
}

#[test]
fn a_delay_beyond_the_limit_or_not_an_integer_is_refused_by_name() {
    let mut s = presets::reproduction();
    s.loop_delay = xytune_core::ranges::MAX_LOOP_DELAY + 1;
    assert_eq!(s.validate().unwrap_err().field, "loop_delay");
    let json = presets::reproduction().to_json().replacen(
        "\"duration\"",
        "\"loop_delay\": 1.5,\n  \"duration\"",
        1,
    );
    let err = Scenario::from_json(&json).unwrap_err();
    assert!(err.to_string().contains("loop_delay"), "{err}");
}
