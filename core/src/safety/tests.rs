//! Unit tests of `safety`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use crate::presets;

fn limits() -> SafetyLimits {
    let s = presets::reproduction();
    let plan = crate::control_loop::ControlLoop::new(&s)
        .unwrap()
        .plan()
        .clone();
    SafetyLimits::for_scenario(&s, &plan)
}

fn running() -> Supervisor {
    let mut s = Supervisor::new(limits(), 1e-3).unwrap();
    s.enable().unwrap();
    s
}

fn input(pos: [f64; 2], current: [f64; 2]) -> SupervisorInput {
    SupervisorInput {
        feedback: Feedback {
            pos,
            enabled: true,
            faulted: false,
            fresh: true,
            tick: None,
        },
        velocity: [0.0; 2],
        reference: pos,
        reference_speed: 0.0,
        requested: Command {
            current,
            enable: true,
        },
    }
}

#[test]
fn derived_limits_are_valid() {
    let l = limits();
    l.validate().unwrap();
    assert_eq!(l.current_limit, [3.0, 3.0]);
    assert!(l.soft_min[0] < -0.025 && l.soft_max[0] > 0.025);
}

#[test]
fn non_finite_command_is_a_category_0_stop_not_a_bound() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut s = running();
        let out = s.supervise(&input([0.0; 2], [bad, 0.1]));
        assert_eq!(out.command.current, [0.0, 0.0]);
        assert!(!out.command.enable);
        assert_eq!(out.state, SafetyState::Stopped);
        assert_eq!(out.remove_force, Some(StopCategory::Cat0));
        let ev = out.event.unwrap();
        assert_eq!(ev.category, StopCategory::Cat0);
        assert_eq!(ev.reason, StopReason::NonFiniteCommand { axis: 0 });
    }
}

#[test]
fn huge_finite_command_is_clamped_and_slewed() {
    let mut s = running();
    let out = s.supervise(&input([0.0; 2], [1e300, -1e300]));
    assert!(out.saturated);
    assert_eq!(out.state, SafetyState::Running);
    // One period of slew from zero is the full 3 A here (3 A per ms).
    assert_eq!(out.command.current, [3.0, -3.0]);
    let out = s.supervise(&input([0.0; 2], [-1e300, 0.0]));
    assert_eq!(out.command.current, [0.0, 0.0], "slew: 3 A per cycle");
}

#[test]
fn saturation_held_over_200_ms_stops() {
    let mut s = running();
    let mut stopped_at = None;
    for k in 0..400 {
        let out = s.supervise(&input([0.0; 2], [10.0, 0.0]));
        if let Some(ev) = out.event {
            assert!(matches!(ev.reason, StopReason::Saturation { .. }));
            assert_eq!(ev.category, StopCategory::Cat1);
            stopped_at = Some(k);
            break;
        }
    }
    assert_eq!(stopped_at, Some(200));
}

#[test]
fn nan_position_is_category_0_in_the_same_cycle() {
    let mut s = running();
    s.supervise(&input([0.0; 2], [0.1, 0.1]));
    let out = s.supervise(&input([f64::NAN, 0.0], [0.1, 0.1]));
    assert_eq!(out.event.unwrap().category, StopCategory::Cat0);
    assert_eq!(out.command.current, [0.0; 2]);
}

#[test]
fn encoder_jump_is_category_0() {
    let mut s = running();
    s.supervise(&input([0.0; 2], [0.0; 2]));
    let mut i = input([5e-3, 0.0], [0.0; 2]);
    i.reference = [5e-3, 0.0];
    let out = s.supervise(&i);
    let ev = out.event.unwrap();
    assert_eq!(ev.category, StopCategory::Cat0);
    assert!(matches!(ev.reason, StopReason::EncoderJump { axis: 0, .. }));
}

#[test]
fn latched_until_reset_and_enable() {
    let mut s = running();
    s.set_estop(true);
    let out = s.supervise(&input([0.0; 2], [1.0, 1.0]));
    assert_eq!(out.event.unwrap().reason, StopReason::EStop);
    assert_eq!(s.reset(), Err(Refused::EStopPressed));
    s.set_estop(false);
    for _ in 0..10 {
        let out = s.supervise(&input([0.0; 2], [1.0, 1.0]));
        assert_eq!(out.command.current, [0.0; 2]);
        assert!(!out.command.enable);
    }
    s.reset().unwrap();
    let out = s.supervise(&input([0.0; 2], [1.0, 1.0]));
    assert_eq!(out.state, SafetyState::Disabled);
    assert!(!out.command.enable);
    s.enable().unwrap();
    let out = s.supervise(&input([0.0; 2], [1.0, 1.0]));
    assert!(out.command.enable && out.command.current[0] > 0.0);
}

#[test]
fn category_2_brakes_then_holds() {
    let mut s = running();
    s.request_stop(StopCategory::Cat2, StopReason::Operator);
    let mut i = input([0.0; 2], [0.0; 2]);
    i.velocity = [0.01, 0.0];
    let out = s.supervise(&i);
    assert_eq!(out.state, SafetyState::Braking(StopCategory::Cat2));
    let hold = s.limits().brake[0].hold_current;
    assert!(
        out.command.current[0] < hold,
        "brakes against the motion (below the load's holding current)"
    );
    i.velocity = [0.0; 2];
    let mut state = out.state;
    for _ in 0..10 {
        state = s.supervise(&i).state;
    }
    assert_eq!(state, SafetyState::Holding);
    assert_eq!(s.reset(), Err(Refused::ForceApplied));
    s.disable();
    s.reset().unwrap();
}

mod properties {
    use super::*;
    use crate::noise::NoiseSource;
    use proptest::prelude::*;
    use std::sync::OnceLock;

    fn shared_limits() -> SafetyLimits {
        static L: OnceLock<SafetyLimits> = OnceLock::new();
        *L.get_or_init(limits)
    }

    /// A cheap stream of awkward numbers: mostly plausible values, with NaN, ±∞,
    /// ±f64::MAX, subnormals and arbitrary bit patterns mixed in.
    struct Wild(NoiseSource);

    impl Wild {
        fn next(&mut self) -> f64 {
            let u = self.0.uniform();
            let k = (u * 16.0) as u32;
            let r = self.0.uniform() * 2.0 - 1.0;
            match k {
                0..=6 => 0.05 * r,
                7..=9 => 10.0 * r,
                10 => f64::NAN,
                11 => f64::INFINITY * r.signum(),
                12 => f64::MAX * r.signum(),
                13 => f64::MIN_POSITIVE * 0.5 * r,
                14 => f64::from_bits((self.0.uniform() * u64::MAX as f64) as u64),
                _ => 1e6 * r,
            }
        }
        fn flag(&mut self, p: f64) -> bool {
            self.0.uniform() < p
        }
    }

    /// Random inputs per case; cases come from XYTUNE_SAFETY_CASES (default 10 000, so
    /// 1 000 000 supervisor inputs per run).
    const STEPS: usize = 100;

    fn cases() -> u32 {
        std::env::var("XYTUNE_SAFETY_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(10_000)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

        /// Whatever the feedback, reference, request and operator actions, the output
        /// is finite, within the current limit, and zero whenever it is disabled.
        #[test]
        fn output_is_always_finite_and_within_limits(seed in any::<u64>(), calm in 0.0..1.0f64) {
            let l = shared_limits();
            let mut w = Wild(NoiseSource::new(seed, 7));
            let mut s = Supervisor::new(l, 1e-3).unwrap();
            let _ = s.enable();
            for _ in 0..STEPS {
                // `calm` of the steps reuse plausible values so stops are reached by
                // motion checks too, not only by non-finite inputs.
                let mut v = || if w.flag(calm) { 0.01 * (w.0.uniform() - 0.5) } else { w.next() };
                let pos = [v(), v()];
                let vel = [v(), v()];
                let reference = [v(), v()];
                let speed = v();
                let cmd = [v(), v()];
                let fresh = w.flag(0.9);
                let faulted = w.flag(0.01);
                match (w.0.uniform() * 64.0) as u32 {
                    0 => { let _ = s.reset(); }
                    1 => { let _ = s.enable(); }
                    2 => s.request_stop(StopCategory::Cat1, StopReason::Operator),
                    3 => s.request_stop(StopCategory::Cat2, StopReason::Operator),
                    4 => s.set_estop(fresh),
                    5 => s.disable(),
                    _ => {}
                }
                let out = s.supervise(&SupervisorInput {
                    feedback: Feedback { pos, enabled: true, faulted, fresh, tick: None },
                    velocity: vel,
                    reference,
                    reference_speed: speed,
                    requested: Command { current: cmd, enable: true },
                });
                for i in 0..2 {
                    let c = out.command.current[i];
                    prop_assert!(c.is_finite(), "non-finite output {}", c);
                    prop_assert!(c.abs() <= l.current_limit[i], "{} beyond the limit", c);
                }
                if !out.command.enable {
                    prop_assert_eq!(out.command.current, [0.0; 2]);
                }
                if !out.state.applies_force() {
                    prop_assert!(!out.command.enable);
                }
            }
        }
    }
}
