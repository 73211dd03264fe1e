//! xytune-rig: the native stage driver and headless runs.
//!
//! The generic driver ([`runner::run`]) cycles the core's supervised control loop on any
//! [`xytune_core::hw::Stage`] at absolute deadlines of any [`clock::Clock`]. Two stages: the
//! core's simulated stage, and [`link::HostLink`], the host side of a cyclic UDP drive
//! protocol ([`wire`], docs/wire-protocol.md) whose drive side, [`emulator::Drive`], puts
//! the simulated stage behind the same protocol. Lockstep tests run it all on a
//! [`clock::MockClock`] over [`loopback`] with [`faults`] injected.

pub mod clock;
pub mod emulator;
pub mod faults;
pub mod link;
pub mod loopback;
pub mod realtime;
pub mod runlog;
pub mod runner;
pub mod udp;
pub mod wire;

use xytune_core::scenario::{Scenario, ScenarioError};
use xytune_core::sim_stage::SimStage;
use xytune_core::timelaw::ReferencePlan;

/// The simulated stage of `scenario`, at rest at the start of its reference (as
/// `xytune sim` starts it).
pub fn simulated_stage(scenario: &Scenario) -> Result<SimStage, ScenarioError> {
    scenario.validate()?;
    let err = |field: &str, e: String| ScenarioError {
        field: field.into(),
        message: e,
    };
    let curve = scenario
        .contour
        .build()
        .map_err(|e| err("contour", e.to_string()))?;
    let plan = ReferencePlan::new(curve, &scenario.time_law)
        .map_err(|e| err("time_law", e.to_string()))?;
    let start = plan.sample(0.0).pos;
    Ok(SimStage::new(
        &scenario.plant,
        scenario.disturbance,
        scenario.sensing,
        scenario.control_period,
        scenario.substep,
        scenario.seed,
        [start[0], start[1]],
    ))
}
