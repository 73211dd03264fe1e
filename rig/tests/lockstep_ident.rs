//! An excitation over the wire protocol: the hold-plus-excitation source cycled by
//! `stage_run::run` on the host link, over the in-memory wire to the emulated drive, on one
//! mock clock, then fitted. What `xytune excite --stage udp://…` does, in virtual time.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use xytune_core::hw::Stage as _;
use xytune_core::ident::excite::Excitation;
use xytune_core::ident::fit::{fit_axis, nominal_start, Ratios, Sampling, NAMES};
use xytune_core::ident::signal::{SignalKind, SignalSpec};
use xytune_core::plant::Mismatch;
use xytune_core::presets;
use xytune_core::safety::SafetyLimits;
use xytune_core::supervised::SupervisedLoop;
use xytune_core::timelaw::TimeLaw;
use xytune_rig::clock::MockClock;
use xytune_rig::emulator::{Drive, DriveConfig};
use xytune_rig::link::{HostLink, LinkConfig};
use xytune_rig::loopback::Loopback;
use xytune_rig::stage_run::{self, RunOptions};

#[test]
fn excitation_over_the_wire_is_fitted_like_the_in_process_one() {
    let mut s = presets::reproduction();
    s.time_law = TimeLaw::Paper { period: 2.0 };
    s.duration = 2.0;
    s.sensing.noise = 2e-7;
    s.plant.x.stribeck_velocity = 0.02;
    s.plant.mismatch = Mismatch {
        mass: 1.3,
        friction: 0.8,
        kt: 1.0,
    };
    s.disturbance.step_force = [0.03, 0.0];
    s.disturbance.step_time = 0.0;
    let spec =
        SignalSpec::new(SignalKind::Multisine, (10.0, 60.0), 0.28, 4.0, 1e-3, s.seed).unwrap();
    let control = xytune_core::control_loop::ControlLoop::new(&s).unwrap();
    let mut limits = SafetyLimits::for_scenario(&s, control.plan());
    limits.following_error_min = 0.5 * (limits.soft_max[0] - limits.soft_min[0]);
    let centre = [0, 1].map(|i| 0.5 * (limits.soft_min[i] + limits.soft_max[i]));

    let clock = MockClock::new();
    let period = Duration::from_secs_f64(s.control_period);
    let stage = xytune_core::sim::stage_at(&s, centre);
    let drive = Drive::new(
        stage,
        DriveConfig::new(period, s.plant.current_limit),
        Duration::ZERO,
    );
    let net = Loopback::new(drive, clock.clone(), Duration::from_micros(100));
    let mut link = HostLink::connect(
        net.transport(),
        clock.clone(),
        LinkConfig::new(period, s.plant.current_limit),
    )
    .unwrap();
    link.reset().unwrap();
    let source = Excitation::new(&s, 0, &spec);
    let steps = source.steps();
    let mut lp = SupervisedLoop::with_source(source, limits).unwrap();
    lp.enable().unwrap();
    clock.advance(period);
    let report = stage_run::run(&mut lp, &mut link, clock.clone(), &RunOptions::new(steps));
    assert_eq!(report.stop, None, "{:?}", report.events);
    assert_eq!(report.trace.len(), steps);

    let t = &report.trace;
    let sampling = Sampling {
        period: s.control_period,
        substeps: s.integrator.substeps(s.control_period, s.substep),
        integrator: s.integrator,
    };
    let start = nominal_start(&s.plant.x, &t.x, s.control_period);
    let f = fit_axis(&t.ux, &t.x, sampling, &start, 0.75).unwrap();
    let m = 0.003 * 1.3;
    let truth = Ratios {
        b: 0.96 / m,
        viscous: 0.08 / m,
        coulomb: 0.12 / m,
        stiction: 0.192 / m,
        stribeck_velocity: 0.02,
        load: 0.07 / m,
    }
    .to_vec();
    let tol = [0.05, 0.05, 0.10, 0.25, 0.25, 0.10];
    println!(
        "over the wire: fit {:.2} % held out, residual {:.3e} m/s",
        f.fit_percent, f.residual_rms
    );
    let est = f.estimate.to_vec();
    for i in 0..6 {
        let rel = est[i] / truth[i] - 1.0;
        println!("  {:<18} error {:+.3} %", NAMES[i], 100.0 * rel);
        assert!(rel.abs() < tol[i], "{}: {:+.2} %", NAMES[i], 100.0 * rel);
    }
}
