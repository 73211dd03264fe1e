//! Shared set-up of the lockstep tests: the host link over a fault-injecting transport over
//! the in-memory wire to the emulated drive, all on one mock clock.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use xytune_core::control_loop::CycleRecord;
use xytune_core::hw::Command;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::safety::SafetyLimits;
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_core::supervised::{CycleOutcome, SupervisedLoop};
use xytune_core::timelaw::TimeLaw;
use xytune_rig::clock::{Clock as _, MockClock};
use xytune_rig::emulator::{Drive, DriveConfig};
use xytune_rig::faults::{FaultPlan, FaultyStage, FaultyTransport, FeedbackFaults};
use xytune_rig::link::{HostLink, LinkConfig, LinkStats};
use xytune_rig::loopback::{Loopback, LoopbackTransport};
use xytune_rig::simulated_stage;

/// The circle with PID + FF at 1 ms, traced once in `period` s, run for `duration` s.
pub fn scenario(period: f64, duration: f64) -> Scenario {
    let mut s = presets::for_contour(ContourPreset::Circle).with_controller(ControllerKind::PidFf);
    s.time_law = TimeLaw::Paper { period };
    s.duration = duration;
    s
}

/// The host link of the rig.
pub type Link = HostLink<FaultyTransport<LoopbackTransport, MockClock>, MockClock>;
/// The stage the loop drives: the link with feedback faults.
pub type RigStage = FaultyStage<Link>;

/// Everything of one lockstep rig.
pub struct Rig {
    pub scenario: Scenario,
    pub clock: MockClock,
    pub net: Loopback,
    pub stage: RigStage,
    pub lp: SupervisedLoop,
    pub period: Duration,
    t0: Duration,
    k: u64,
}

/// One-way latency of the in-memory wire.
pub const LATENCY: Duration = Duration::from_micros(100);

/// Default limits of a scenario.
pub fn default_limits(s: &Scenario) -> SafetyLimits {
    *SupervisedLoop::with_default_limits(s)
        .unwrap()
        .supervisor()
        .limits()
}

impl Rig {
    /// A connected, reset and enabled rig.
    pub fn new(scenario: Scenario, plan: FaultPlan) -> Rig {
        let limits = default_limits(&scenario);
        Self::with_limits(scenario, plan, limits)
    }

    /// The same with explicit limits.
    pub fn with_limits(scenario: Scenario, plan: FaultPlan, limits: SafetyLimits) -> Rig {
        let clock = MockClock::new();
        let period = Duration::from_secs_f64(scenario.control_period);
        let stage = simulated_stage(&scenario).unwrap();
        let mut drive = Drive::new(
            stage,
            DriveConfig::new(period, scenario.plant.current_limit),
            Duration::ZERO,
        );
        drive.record_applied();
        let net = Loopback::new(drive, clock.clone(), LATENCY);
        let transport = FaultyTransport::new(net.transport(), clock.clone(), plan);
        let mut link = HostLink::connect(
            transport,
            clock.clone(),
            LinkConfig::new(period, scenario.plant.current_limit),
        )
        .unwrap();
        xytune_core::hw::Stage::reset(&mut link).unwrap();
        let mut lp = SupervisedLoop::new(&scenario, limits).unwrap();
        lp.enable().unwrap();
        clock.advance(period);
        let t0 = clock.now();
        Rig {
            scenario,
            clock,
            net,
            stage: FaultyStage::new(link, FeedbackFaults::default()),
            lp,
            period,
            t0,
            k: 0,
        }
    }

    /// Wait for the next cycle's deadline.
    pub fn wait(&mut self) {
        let due = self.t0 + self.period * u32::try_from(self.k).unwrap();
        self.clock.sleep_until(due);
        self.k += 1;
    }

    /// One paced cycle of the supervised loop.
    pub fn cycle(&mut self) -> CycleOutcome {
        self.wait();
        self.lp.cycle(&mut self.stage)
    }

    /// One paced cycle with the controller's command tampered with.
    pub fn cycle_with(&mut self, tamper: impl FnOnce(&mut Command)) -> CycleOutcome {
        self.wait();
        self.lp.cycle_with(&mut self.stage, tamper)
    }

    /// Cycle `n` times; returns the records and the first stop event.
    pub fn run(&mut self, n: usize) -> (Vec<CycleRecord>, Option<xytune_core::safety::StopEvent>) {
        let mut recs = Vec::with_capacity(n);
        let mut stop = None;
        for _ in 0..n {
            let out = self.cycle();
            if let Some(e) = out.event {
                stop.get_or_insert(e);
            }
            recs.push(out.record);
        }
        (recs, stop)
    }

    /// Virtual time now.
    pub fn clock_now(&self) -> Duration {
        self.clock.now()
    }

    /// Cycles run.
    pub fn cycles(&self) -> u64 {
        self.k
    }

    /// The host link.
    pub fn link(&mut self) -> &mut Link {
        self.stage.inner_mut()
    }

    /// Host link counters.
    pub fn link_stats(&self) -> LinkStats {
        self.stage.inner().link_stats()
    }

    /// The fault-injecting transport.
    pub fn faults(&mut self) -> &mut FaultyTransport<LoopbackTransport, MockClock> {
        self.stage.inner_mut().transport_mut()
    }

    /// Inspect the drive (after running it up to now).
    pub fn drive<R>(&self, f: impl FnOnce(&Drive) -> R) -> R {
        self.net.with_drive(|d| f(d))
    }

    /// True plant position and velocity of axis `i`.
    pub fn plant(&self, i: usize) -> (f64, f64) {
        self.drive(|d| {
            let s = d.stage().true_state()[i];
            (s.pos, s.vel)
        })
    }
}
