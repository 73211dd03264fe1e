//! Every controller through the supervised stage path, lockstep over the emulated drive,
//! with each fault case that applies: the stop category reached and the time to stop, as a
//! table (`--nocapture` prints it), and the paper's CMAC controllers' adaptation frozen
//! while the supervisor stops the stage.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{default_limits, scenario, Rig};
use xytune_core::control_loop::AxisController;
use xytune_core::hw::StopCategory;
use xytune_core::safety::{SafetyState, StopEvent, StopReason};
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_rig::faults::{DirectionFaults, FaultPlan};

/// Cycle of each fault: 1 s in, at speed on the circle traced in 3 s.
const AT: u64 = 1000;

/// The lockstep circle with controller `kind`.
fn with(kind: ControllerKind) -> Scenario {
    scenario(3.0, 3.0).with_controller(kind)
}

fn burst(len: u64) -> FaultPlan {
    FaultPlan {
        seed: 7,
        outbound: DirectionFaults {
            // The command of cycle k is frame k + 2 (connect and reset come first).
            bursts: vec![(AT + 2, len)],
            ..Default::default()
        },
        ..FaultPlan::default()
    }
}

/// Run `rig` `n` cycles; the first stop.
fn first_stop(rig: &mut Rig, n: usize) -> Option<StopEvent> {
    rig.run(n).1
}

/// One fault case on one controller: the stop it ends in, if any.
fn case(name: &str, kind: ControllerKind) -> Option<StopEvent> {
    let s = with(kind);
    match name {
        "five lost commands" => first_stop(&mut Rig::new(s, burst(5)), 2000),
        "one percent bit flips" => {
            let plan = FaultPlan {
                seed: 7,
                outbound: DirectionFaults {
                    bit_flip: 0.01,
                    ..Default::default()
                },
                ..FaultPlan::default()
            };
            first_stop(&mut Rig::new(s, plan), 2000)
        }
        "cut link" => {
            let mut rig = Rig::new(s, FaultPlan::default());
            rig.run(AT as usize);
            rig.net.set_connected(false);
            rig.run(50).1
        }
        "encoder jump 2 mm" => {
            let mut rig = Rig::new(s, FaultPlan::default());
            rig.stage.faults_mut().jump = Some((AT, [0.0, 2e-3]));
            first_stop(&mut rig, 2000)
        }
        "encoder frozen" => {
            let mut rig = Rig::new(s, FaultPlan::default());
            rig.stage.faults_mut().freeze_from = Some(AT);
            first_stop(&mut rig, 2000)
        }
        "soft limit at speed" => {
            let mut limits = default_limits(&s);
            limits.soft_max[1] = 15e-3;
            limits.decel = 1.0;
            first_stop(&mut Rig::with_limits(s, FaultPlan::default(), limits), 2000)
        }
        "one period of loop delay" => {
            let mut s = s;
            s.loop_delay = 1;
            first_stop(&mut Rig::new(s, FaultPlan::default()), 3000)
        }
        other => panic!("no case {other}"),
    }
}

const CASES: [&str; 7] = [
    "five lost commands",
    "one percent bit flips",
    "cut link",
    "encoder jump 2 mm",
    "encoder frozen",
    "soft limit at speed",
    "one period of loop delay",
];

#[test]
fn each_fault_on_each_controller_stops_as_it_must() {
    println!(
        "| fault | {} |",
        ControllerKind::ALL.map(|k| k.id()).join(" | ")
    );
    println!("|---|{}", "---|".repeat(ControllerKind::ALL.len()));
    for name in CASES {
        let mut cells = Vec::new();
        for kind in ControllerKind::ALL {
            let stop = case(name, kind);
            // Faults injected at AT: the time from the fault; the others, from the start.
            let from_fault = !matches!(name, "soft limit at speed" | "one period of loop delay");
            cells.push(match &stop {
                Some(e) if from_fault => {
                    format!("{}, {} ms after the fault", e.category, e.cycle - AT)
                }
                Some(e) => format!("{} at {} ms: {}", e.category, e.cycle, e.reason),
                None => "none: completed".into(),
            });
            let expected: Option<StopCategory> = match name {
                "five lost commands" | "cut link" | "encoder jump 2 mm" => Some(StopCategory::Cat0),
                "encoder frozen" | "soft limit at speed" => Some(StopCategory::Cat1),
                _ => None,
            };
            match (name, expected, &stop) {
                (_, Some(cat), Some(e)) => {
                    assert_eq!(e.category, cat, "{name}, {}: {e}", kind.id())
                }
                (_, Some(_), None) => panic!("{name}, {}: no stop", kind.id()),
                ("one percent bit flips", None, Some(e)) => {
                    panic!(
                        "{name}, {}: bit flips are rejected, not a stop: {e}",
                        kind.id()
                    )
                }
                _ => {}
            }
            if let (Some(e), "five lost commands" | "cut link") = (&stop, name) {
                assert_eq!(
                    e.reason,
                    StopReason::Stage {
                        kind: xytune_core::hw::ErrorKind::LinkLost
                    }
                );
                assert_eq!(
                    e.cycle,
                    AT + 5,
                    "{name}, {}: on the fifth bad cycle",
                    kind.id()
                );
            }
            if let (Some(e), "encoder jump 2 mm") = (&stop, name) {
                assert_eq!(e.cycle, AT, "in the same cycle");
            }
            if let (Some(e), "encoder frozen") = (&stop, name) {
                assert!(e.cycle - AT <= 10, "{name}, {}: {e}", kind.id());
            }
        }
        println!("| {name} | {} |", cells.join(" | "));
    }
}

/// The largest |θ| change of either axis's CMAC between two states of the loop.
fn weights(rig: &Rig) -> Vec<f64> {
    rig.lp
        .control()
        .controllers()
        .iter()
        .flat_map(|c| match c {
            AxisController::Cmac(c) => c.network().weights().to_vec(),
            _ => Vec::new(),
        })
        .collect()
}

#[test]
fn the_cmac_controllers_stop_adapting_while_the_supervisor_stops_the_stage() {
    for kind in [ControllerKind::Dfcmacsmc, ControllerKind::CmacSmc] {
        // A frozen encoder at speed: category 1, braking, then force off.
        let mut rig = Rig::new(with(kind), FaultPlan::default());
        rig.stage.faults_mut().freeze_from = Some(AT);
        let mut stopped_at = None;
        let mut at_stop = Vec::new();
        for _ in 0..2000 {
            let out = rig.cycle();
            if out.event.is_some() && stopped_at.is_none() {
                stopped_at = Some(rig.cycles());
                at_stop = weights(&rig);
            }
            if matches!(rig.lp.state(), SafetyState::Stopped) {
                break;
            }
        }
        assert!(
            stopped_at.is_some(),
            "{}: the frozen encoder trips",
            kind.id()
        );
        assert!(!at_stop.is_empty());
        rig.run(200);
        assert_eq!(
            weights(&rig),
            at_stop,
            "{}: no weight moves after the stop",
            kind.id()
        );
    }
}
