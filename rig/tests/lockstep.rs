//! The stage driver in lockstep on a mock clock: host link → fault injection → in-memory
//! wire → emulated drive (the core's simulated stage), at a 1 ms period, seeded.
//!
//! Outbound frame indices: 0 is the connect frame, 1 the reset frame, and the command of
//! cycle `k` is frame `k + 2`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::sync::atomic::AtomicU32;
use std::sync::Arc;
use std::time::Duration;

use common::{default_limits, scenario, Rig};
use xytune_core::hw::{Command, ErrorKind, Stage as _, StopCategory};
use xytune_core::metrics::Metrics;
use xytune_core::safety::{SafetyState, StopReason};
use xytune_core::sim::Trace;
use xytune_rig::faults::{DirectionFaults, FaultPlan};
use xytune_rig::stage_run::{self, RunOptions};
use xytune_rig::wire;

/// Cycle of the test's fault: 1 s in, at speed on the circle traced in 3 s.
const AT: u64 = 1000;

fn frame_of_cycle(k: u64) -> u64 {
    k + 2
}

fn metrics(s: &xytune_core::scenario::Scenario, trace: &Trace) -> Metrics {
    Metrics::of(trace, &s.contour.build().unwrap())
}

fn loss(outbound: DirectionFaults) -> FaultPlan {
    FaultPlan {
        seed: 7,
        outbound,
        ..FaultPlan::default()
    }
}

#[test]
fn clean_link_matches_the_in_process_simulation() {
    let s = scenario(3.0, 3.0);
    let plain = xytune_core::sim::run(&s).unwrap();
    let mut rig = Rig::new(s.clone(), FaultPlan::default());
    let report = stage_run::run(
        &mut rig.lp,
        &mut rig.stage,
        rig.clock.clone(),
        &RunOptions::new(s.steps()),
    );
    assert_eq!(report.stop, None);
    let (a, b) = (metrics(&s, &plain), metrics(&s, &report.trace));
    // Same plant and controller; the wire rounds positions to 1 nm and the handshake adds
    // two idle periods at rest.
    assert!(
        (a.ate - b.ate).abs() < 0.02 * a.ate + 0.1e-6,
        "{a:?} vs {b:?}"
    );
    assert!(
        (a.max - b.max).abs() < 0.05 * a.max + 1e-6,
        "{a:?} vs {b:?}"
    );
    assert_eq!(report.jitter.worst_us, 0.0, "virtual time has no jitter");
    assert_eq!(rig.link_stats().bad, 0);
}

#[test]
fn isolated_one_percent_loss_does_not_trip() {
    let s = scenario(3.0, 3.0);
    let mut rig = Rig::new(
        s.clone(),
        loss(DirectionFaults {
            loss: 0.01,
            ..Default::default()
        }),
    );
    let (_, stop) = rig.run(s.steps());
    assert_eq!(stop, None);
    let st = rig.link_stats();
    let dropped = rig.faults().outbound().dropped;
    assert!(dropped >= 15, "{dropped} frames lost of {}", s.steps());
    assert_eq!(st.bad, dropped);
    assert!(st.max_error_counter < 10, "{st:?}");
}

#[test]
fn five_percent_random_loss_does_not_trip_over_a_long_run() {
    // 30 000 cycles (30 s) at 5 % loss of the commands. The counter (+2 bad, −1 good,
    // fault at 10) trips on five in a row or on dense clusters; seed 7 has neither.
    let s = scenario(30.0, 30.0);
    let mut rig = Rig::new(
        s.clone(),
        loss(DirectionFaults {
            loss: 0.05,
            ..Default::default()
        }),
    );
    let (_, stop) = rig.run(s.steps());
    assert_eq!(stop, None);
    let st = rig.link_stats();
    let f = st.bad as f64 / s.steps() as f64;
    assert!((0.04..0.06).contains(&f), "loss fraction {f}");
    assert!(st.max_bad_run >= 3, "{st:?}");
}

fn burst_rig(outbound: bool, len: u64) -> Rig {
    let burst = DirectionFaults {
        bursts: vec![(frame_of_cycle(AT), len)],
        ..Default::default()
    };
    let plan = if outbound {
        loss(burst)
    } else {
        FaultPlan {
            seed: 7,
            // Replies are numbered like commands (one per frame applied).
            inbound: burst,
            ..FaultPlan::default()
        }
    };
    Rig::new(scenario(3.0, 3.0), plan)
}

#[test]
fn four_consecutive_lost_frames_do_not_trip() {
    for outbound in [true, false] {
        let mut rig = burst_rig(outbound, 4);
        let (_, stop) = rig.run(2000);
        assert_eq!(stop, None, "outbound {outbound}");
        let st = rig.link_stats();
        assert_eq!(st.max_bad_run, 4);
        assert_eq!(st.max_error_counter, 8);
        // Four lost commands leave exactly 5 ms between valid ones: the watchdog holds.
        assert_eq!(rig.drive(|d| d.stats().watchdog_trips), 0);
    }
}

#[test]
fn five_consecutive_lost_frames_trip_on_the_fifth() {
    for outbound in [true, false] {
        let mut rig = burst_rig(outbound, 5);
        let (_, stop) = rig.run(2000);
        let e = stop.expect("must trip");
        // Commands of cycles AT..AT+4 are lost; their replies are read at AT+1..AT+5.
        assert_eq!(e.cycle, AT + 5, "outbound {outbound}");
        assert_eq!(e.category, StopCategory::Cat0);
        assert_eq!(
            e.reason,
            StopReason::Stage {
                kind: ErrorKind::LinkLost
            }
        );
        assert_eq!(rig.lp.state(), SafetyState::Stopped);
    }
}

#[test]
fn link_cut_at_speed_zeroes_force_within_the_watchdog_and_nothing_moves_until_reset_and_enable() {
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    rig.run(AT as usize);
    let (_, v) = rig.plant(1);
    assert!(v.abs() > 0.02, "moving at speed: {v} m/s");
    let cut_at = rig.clock_now();
    rig.net.set_connected(false);
    let last_valid = rig.drive(|d| d.last_valid()).unwrap();
    let (_, stop) = rig.run(20);
    let e = stop.unwrap();
    assert_eq!(e.category, StopCategory::Cat0);
    assert_eq!(e.cycle, AT + 5, "host: link lost on the fifth bad cycle");
    let fault_at = rig.drive(|d| d.fault_time()).unwrap();
    let limit = Duration::from_millis(5) + rig.period;
    assert!(
        fault_at - cut_at <= limit,
        "force removed {:?} after the cut",
        fault_at - cut_at
    );
    assert_eq!(
        fault_at - last_valid,
        Duration::from_millis(5),
        "no valid command for 5 ms"
    );
    assert_eq!(rig.drive(|d| d.applied_current()), [0.0, 0.0]);
    // Coast to rest with zero force.
    rig.run(300);
    let rest = [rig.plant(0).0, rig.plant(1).0];
    // The link returns; the host keeps the latched stop, and even a rogue enabling command
    // is ignored by the drive's latch.
    rig.net.set_connected(true);
    rig.run(100);
    for _ in 0..20 {
        rig.wait();
        rig.link()
            .write_command(&Command {
                current: [1.0, 1.0],
                enable: true,
            })
            .unwrap();
    }
    assert!(rig.drive(|d| d.stats().ignored_while_latched) >= 20);
    assert_eq!([rig.plant(0).0, rig.plant(1).0], rest, "nothing moved");
    // Reset (both axes disabled): still nothing moves until enabled.
    rig.wait();
    rig.link().write_command(&Command::default()).unwrap();
    rig.link().reset().unwrap();
    rig.lp.reset().unwrap();
    rig.run(50);
    assert_eq!(
        [rig.plant(0).0, rig.plant(1).0],
        rest,
        "reset alone moves nothing"
    );
    assert_eq!(rig.lp.state(), SafetyState::Disabled);
    // Enable: the drive applies current again.
    for _ in 0..5 {
        rig.wait();
        rig.link()
            .write_command(&Command {
                current: [1.0, 0.0],
                enable: true,
            })
            .unwrap();
    }
    assert_eq!(rig.drive(|d| d.applied_current()), [1.0, 0.0]);
    assert!(rig.plant(0).0 > rest[0], "moves once reset and enabled");
}

#[test]
fn replies_later_than_the_read_deadline_count_as_errors() {
    // Within the deadline: 0.1 + 0.5 + 0.1 ms < 0.8 ms.
    let mut rig = Rig::new(
        scenario(3.0, 3.0),
        FaultPlan {
            seed: 3,
            inbound: DirectionFaults {
                delay: 1.0,
                delay_by: Duration::from_micros(500),
                ..Default::default()
            },
            ..FaultPlan::default()
        },
    );
    let (_, stop) = rig.run(500);
    assert_eq!(stop, None);
    assert_eq!(rig.link_stats().bad, 0);
    // Past it: every reply arrives after 1.1 ms, each cycle is bad, the fifth trips.
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    rig.run(AT as usize);
    rig.faults().plan_mut().inbound = DirectionFaults {
        delay: 1.0,
        delay_by: Duration::from_micros(900),
        ..Default::default()
    };
    let (_, stop) = rig.run(10);
    let e = stop.unwrap();
    assert_eq!(e.cycle, AT + 5);
    assert_eq!(
        e.reason,
        StopReason::Stage {
            kind: ErrorKind::LinkLost
        }
    );
    let st = rig.link_stats();
    assert_eq!(st.bad, 5, "bad cycles before the link was lost: {st:?}");
    assert!(st.timeouts >= 5, "{st:?}");
    assert!(st.stale >= 4, "late replies discarded on arrival: {st:?}");
}

#[test]
fn late_replies_in_a_window_trip_exactly_like_losses() {
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    rig.run(AT as usize);
    rig.faults().plan_mut().inbound = DirectionFaults {
        delay: 1.0,
        delay_by: Duration::from_micros(900),
        ..Default::default()
    };
    let (_, stop) = rig.run(3);
    assert_eq!(stop, None);
    rig.faults().plan_mut().inbound = DirectionFaults::default();
    let (_, stop) = rig.run(100);
    assert_eq!(stop, None);
    let st = rig.link_stats();
    assert_eq!(st.bad, 3, "late replies are bad cycles: {st:?}");
    assert!(
        st.stale >= 2,
        "and are discarded when they do arrive: {st:?}"
    );
    assert_eq!(st.max_error_counter, 6);
}

#[test]
fn reordered_or_duplicated_frames_never_apply_an_older_command() {
    let both = DirectionFaults {
        reorder: 0.02,
        duplicate: 0.02,
        ..Default::default()
    };
    let s = scenario(3.0, 3.0);
    let mut rig = Rig::new(
        s.clone(),
        FaultPlan {
            seed: 11,
            outbound: both.clone(),
            inbound: both,
            ..FaultPlan::default()
        },
    );
    let (_, stop) = rig.run(s.steps());
    assert_eq!(stop, None);
    let log = rig.drive(|d| d.applied_log().unwrap().to_vec());
    assert!(
        log.windows(2).all(|w| wire::seq_newer(w[1], w[0])),
        "applied sequence numbers only increase"
    );
    let drive = rig.drive(|d| d.stats());
    let out = rig.faults().outbound();
    let inb = rig.faults().inbound();
    assert!(out.reordered > 10 && out.duplicated > 10, "{out:?}");
    assert!(inb.reordered > 10 && inb.duplicated > 10, "{inb:?}");
    assert!(
        drive.stale >= out.reordered + out.duplicated - 2,
        "older and repeated commands rejected: {drive:?} {out:?}"
    );
    let st = rig.link_stats();
    // A duplicated reply's second copy answers an older command by the time it is read.
    assert!(st.stale + st.duplicates >= inb.duplicated, "{st:?} {inb:?}");
}

#[test]
fn one_percent_bit_flips_are_all_rejected_by_the_checksum_without_a_trip() {
    let flips = DirectionFaults {
        bit_flip: 0.01,
        ..Default::default()
    };
    let s = scenario(3.0, 3.0);
    let mut rig = Rig::new(
        s.clone(),
        FaultPlan {
            seed: 5,
            outbound: flips.clone(),
            inbound: flips,
            ..FaultPlan::default()
        },
    );
    let (_, stop) = rig.run(s.steps());
    assert_eq!(stop, None);
    let out = rig.faults().outbound();
    let inb = rig.faults().inbound();
    assert!(out.flipped >= 15 && inb.flipped >= 15, "{out:?} {inb:?}");
    let drive = rig.drive(|d| d.stats());
    assert_eq!(drive.corrupt, out.flipped, "every flipped command rejected");
    assert_eq!(drive.malformed, 0);
    let st = rig.link_stats();
    assert_eq!(st.corrupt, inb.flipped, "every flipped reply rejected");
    assert_eq!(st.malformed, 0);
    assert_eq!(st.bad, out.flipped + inb.flipped);
}

#[test]
fn frozen_encoder_while_moving_trips_on_following_error_within_a_few_ms() {
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    rig.stage.faults_mut().freeze_from = Some(AT);
    let (_, stop) = rig.run(2000);
    let e = stop.unwrap();
    assert!(matches!(e.reason, StopReason::FollowingError { .. }), "{e}");
    assert_eq!(e.category, StopCategory::Cat1);
    assert!(
        e.cycle - AT <= 8,
        "tripped {} ms after the freeze",
        e.cycle - AT
    );
}

#[test]
fn encoder_jump_is_category_0_in_the_same_cycle() {
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    rig.stage.faults_mut().jump = Some((AT, [0.0, 2e-3]));
    let (_, stop) = rig.run(2000);
    let e = stop.unwrap();
    assert_eq!(e.cycle, AT);
    assert_eq!(e.category, StopCategory::Cat0);
    assert!(
        matches!(e.reason, StopReason::EncoderJump { axis: 1, .. }),
        "{e}"
    );
}

#[test]
fn nan_position_is_category_0_in_the_same_cycle() {
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    rig.stage.faults_mut().nan_at = Some(AT);
    let (recs, stop) = rig.run(1100);
    let e = stop.unwrap();
    assert_eq!(e.cycle, AT);
    assert_eq!(e.category, StopCategory::Cat0);
    assert_eq!(e.reason, StopReason::NonFiniteFeedback { axis: 0 });
    assert_eq!(recs[AT as usize].command, Command::default());
}

#[test]
fn nan_or_infinite_command_is_category_0_and_a_huge_finite_one_is_clamped() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
        rig.run(AT as usize);
        let out = rig.cycle_with(|c| c.current[0] = bad);
        let e = out.event.unwrap();
        assert_eq!(e.cycle, AT);
        assert_eq!(e.category, StopCategory::Cat0);
        assert_eq!(out.record.command, Command::default());
        assert_eq!(rig.drive(|d| d.applied_current()), [0.0, 0.0]);
        assert!(rig.drive(|d| d.latched()), "the drive latched the stop");
    }
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    rig.run(AT as usize);
    let out = rig.cycle_with(|c| c.current = [1e12, -1e300]);
    assert_eq!(out.event, None);
    assert!(out.saturated);
    let lim = rig.scenario.plant.current_limit;
    assert!(out.record.command.current.iter().all(|c| c.abs() <= lim));
    let applied = rig.drive(|d| d.applied_current());
    assert!(applied.iter().all(|c| c.abs() <= lim), "{applied:?}");
}

#[test]
fn approaching_a_soft_limit_at_speed_stops_inside_it() {
    // The circle starts at (25, 0) mm and climbs; put Y's upper soft limit at 15 mm and
    // brake gently (1 m/s², ~1 mm of ramp at ~50 mm/s) so the look-ahead must start early.
    let s = scenario(3.0, 3.0);
    let mut limits = default_limits(&s);
    limits.soft_max[1] = 15e-3;
    limits.decel = 1.0;
    let mut rig = Rig::with_limits(s, FaultPlan::default(), limits);
    let (recs, stop) = rig.run(1500);
    let e = stop.unwrap();
    assert_eq!(e.category, StopCategory::Cat1);
    let StopReason::SoftLimitAhead {
        axis,
        position,
        stop_at,
        limit,
    } = e.reason
    else {
        panic!("{e}");
    };
    assert_eq!(axis, 1);
    assert!(stop_at >= limit && position < limit - 0.5e-3, "{e}");
    let v_at_trip = recs[e.cycle as usize].velocity[1];
    assert!(v_at_trip > 0.03, "at speed: {v_at_trip} m/s");
    assert_eq!(
        rig.lp.state(),
        SafetyState::Stopped,
        "braked, then force removed"
    );
    rig.run(200);
    let (y, vy) = rig.plant(1);
    assert!(y < 15e-3, "stopped inside the limit: {y}");
    assert_eq!(vy, 0.0);
    let peak = recs
        .iter()
        .map(|r| r.feedback.pos[1])
        .fold(f64::MIN, f64::max);
    assert!(peak < 15e-3, "never crossed: {peak}");
}

#[test]
fn estop_release_never_restarts_motion() {
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    rig.run(AT as usize);
    rig.lp.set_estop(true);
    let out = rig.cycle();
    assert_eq!(out.event.unwrap().reason, StopReason::EStop);
    rig.run(300);
    let rest = [rig.plant(0).0, rig.plant(1).0];
    assert!(rig.lp.reset().is_err(), "no reset while pressed");
    rig.lp.set_estop(false);
    let (recs, stop) = rig.run(300);
    assert_eq!(stop, None);
    assert!(recs.iter().all(|r| r.command == Command::default()));
    assert_eq!(
        [rig.plant(0).0, rig.plant(1).0],
        rest,
        "release moves nothing"
    );
    rig.lp.reset().unwrap();
    let (recs, _) = rig.run(100);
    assert!(
        recs.iter().all(|r| !r.command.enable),
        "reset moves nothing"
    );
    assert_eq!([rig.plant(0).0, rig.plant(1).0], rest);
    rig.lp.enable().unwrap();
    let out = rig.cycle();
    assert!(
        out.record.command.enable,
        "only an explicit enable restarts"
    );
}

/// A stage that takes `extra` of virtual time in its writes during `slow` cycles.
struct SlowStage<S> {
    inner: S,
    clock: xytune_rig::clock::MockClock,
    k: u64,
    slow: std::ops::Range<u64>,
    extra: Duration,
}

impl<S: xytune_core::hw::Stage> xytune_core::hw::Stage for SlowStage<S> {
    type Error = S::Error;
    fn capabilities(&self) -> xytune_core::hw::Capabilities {
        self.inner.capabilities()
    }
    fn read_feedback(&mut self) -> Result<xytune_core::hw::Feedback, Self::Error> {
        self.inner.read_feedback()
    }
    fn write_command(&mut self, cmd: &Command) -> Result<(), Self::Error> {
        if self.slow.contains(&self.k) {
            self.clock.advance(self.extra);
        }
        self.k += 1;
        self.inner.write_command(cmd)
    }
    fn stop(&mut self, c: StopCategory) -> Result<(), Self::Error> {
        self.inner.stop(c)
    }
    fn reset(&mut self) -> Result<(), Self::Error> {
        self.inner.reset()
    }
    fn statistics(&self) -> xytune_core::hw::StageStats {
        self.inner.statistics()
    }
}

#[test]
fn three_overruns_in_a_row_stop_the_stage_two_do_not() {
    for (slow, trips) in [(500..502, false), (500..503, true)] {
        let s = scenario(3.0, 1.0);
        let mut rig = Rig::new(s.clone(), FaultPlan::default());
        let clock = rig.clock.clone();
        let mut stage = SlowStage {
            inner: &mut rig.stage,
            clock: clock.clone(),
            k: 0,
            slow: slow.clone(),
            extra: Duration::from_micros(1100),
        };
        let report = stage_run::run(&mut rig.lp, &mut stage, clock, &RunOptions::new(s.steps()));
        // The cycle after the slow ones may still start late and overrun once more.
        assert!(report.jitter.max_overrun_run as u64 >= slow.end - slow.start);
        match report.stop {
            Some(e) => {
                assert!(trips);
                assert_eq!(e.reason, StopReason::Overrun { count: 3 });
                assert_eq!(e.category, StopCategory::Cat0);
            }
            None => {
                assert!(!trips);
                assert_eq!(report.jitter.max_overrun_run, 2);
            }
        }
    }
}

#[test]
fn operator_stop_is_category_1_and_brakes_to_rest() {
    let s = scenario(3.0, 3.0);
    let mut rig = Rig::new(s.clone(), FaultPlan::default());
    rig.run(AT as usize);
    let presses = Arc::new(AtomicU32::new(1));
    let mut opts = RunOptions::new(s.steps());
    opts.operator = Some(presses);
    let report = stage_run::run(&mut rig.lp, &mut rig.stage, rig.clock.clone(), &opts);
    let e = report.stop.unwrap();
    assert_eq!(e.reason, StopReason::Operator);
    assert_eq!(e.category, StopCategory::Cat1);
    assert!(
        report.cycles < 100,
        "braked within {} cycles",
        report.cycles
    );
    rig.run(50);
    assert_eq!(rig.plant(0).1, 0.0);
    assert_eq!(rig.plant(1).1, 0.0);
}

#[test]
fn a_late_command_is_applied_without_a_second_step_and_nothing_trips() {
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    let (before, _) = rig.run(AT as usize);
    // The host stalls: its next command leaves 1.7 periods after the last one (0.7 ms
    // late), arriving after the drive has stepped that period on its own (at 1.5 periods).
    rig.clock.advance(Duration::from_micros(1500));
    let (after, stop) = rig.run(500);
    assert_eq!(stop, None);
    let d = rig.drive(|d| d.stats());
    assert_eq!(d.self_steps, 1);
    assert_eq!(d.late, 1, "{d:?}");
    // One plant step per host cycle: the drive's tick count equals the commands applied
    // (two handshake frames included) minus the late one, plus its own step.
    assert_eq!(d.applied, before.len() as u64 + after.len() as u64 + 2);
    let v = after
        .iter()
        .map(|r| r.velocity[1].abs())
        .fold(0.0, f64::max);
    assert!(v < 0.1, "no velocity spike: {v}");
}

#[test]
fn a_host_stall_of_several_periods_is_not_read_as_speed() {
    let mut rig = Rig::new(scenario(3.0, 3.0), FaultPlan::default());
    let (before, _) = rig.run(AT as usize);
    let v_before = before.last().unwrap().velocity[1];
    // The host stalls three and a half periods: the drive steps on its own meanwhile, and
    // the next fresh sample is three ticks after the last.
    rig.clock.advance(Duration::from_micros(3500));
    let (after, stop) = rig.run(5);
    assert_eq!(stop, None, "no over-speed, no following error");
    let steps = rig.drive(|d| d.stats()).self_steps;
    assert!(steps >= 3, "the drive stepped {steps} periods on its own");
    let jump = after
        .windows(2)
        .find(|w| w[1].feedback.tick.unwrap() - w[0].feedback.tick.unwrap() > 1)
        .map(|w| w[1])
        .expect("a sample several ticks after the one before");
    let ticks = jump.feedback.tick.unwrap() - after[0].feedback.tick.unwrap();
    println!(
        "before the stall {v_before:.4} m/s; the sample {ticks} ticks later reads {:.4} m/s",
        jump.velocity[1]
    );
    // Differenced over one host period it would read about three times the speed.
    assert!(
        jump.velocity[1].abs() < 1.5 * v_before.abs() + 1e-3,
        "{} m/s against {v_before} m/s before the stall",
        jump.velocity[1]
    );
}

#[test]
fn the_event_log_records_bad_cycles_and_status_changes() {
    let s = scenario(3.0, 3.0);
    let mut rig = Rig::new(s.clone(), burst_rig_plan(3));
    let report = stage_run::run(
        &mut rig.lp,
        &mut rig.stage,
        rig.clock.clone(),
        &RunOptions::new(2000),
    );
    assert_eq!(report.stop, None);
    let kinds: Vec<(&str, &str)> = report
        .events
        .iter()
        .map(|e| (e.kind, e.detail.as_str()))
        .collect();
    assert!(
        kinds.contains(&(
            "bad_cycles",
            "3 cycle(s) without fresh feedback, ending here"
        )),
        "{kinds:?}"
    );
    assert!(
        kinds
            .iter()
            .any(|(k, d)| *k == "status" && d.starts_with("drive enabled")),
        "{kinds:?}"
    );
}

/// Lose `len` commands from cycle AT on.
fn burst_rig_plan(len: u64) -> FaultPlan {
    loss(DirectionFaults {
        bursts: vec![(frame_of_cycle(AT), len)],
        ..Default::default()
    })
}
