//! xytune-rig: the native stage driver and headless runs.
//!
//! The generic driver ([`stage_run::run`]) cycles the core's supervised control loop on any
//! [`xytune_core::hw::Stage`] at absolute deadlines of any [`clock::Clock`]. Two stages: the
//! core's simulated stage, and [`link::HostLink`], the host side of a cyclic UDP drive
//! protocol ([`wire`], docs/wire-protocol.md) whose drive side, [`emulator::Drive`], puts
//! the simulated stage behind the same protocol. Lockstep tests run it all on a
//! [`clock::MockClock`] over [`loopback`] with [`faults`] injected.

pub mod clock;
pub mod emulator;
pub mod fair_figures;
pub mod faults;
pub mod figures;
pub mod link;
pub mod loopback;
pub mod paper;
pub mod realtime;
pub mod runlog;
pub mod stage_run;
pub mod stage_trials;
pub mod tuning;
pub mod udp;
pub mod wire;

/// The simulated stage of `scenario`, at rest at the start of its reference (as
/// `xytune sim` starts it).
pub use xytune_core::sim::simulated_stage;
