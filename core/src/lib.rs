//! xytune-core: the pure numerics of xytune.
//!
//! A two-axis PMSM stage model, NURBS reference contours, cerebellar model articulation
//! controllers (CMAC, here "cerebellar" networks, not the cipher) inside sliding-mode
//! controllers, performance metrics, scenarios and a deterministic simulation runner.
//! No I/O, no clocks, no web-sys: the browser, the command line and the stage driver all
//! call the same code. SI units throughout (m, s, kg, N, A).

pub mod approach;
pub mod cmac;
pub mod control;
pub mod control_loop;
pub mod cross_coupling;
pub mod diagnostics;
pub mod disturbance;
pub mod feedforward;
pub mod health;
pub mod hw;
pub mod ident;
pub mod ilc;
pub mod integrator;
pub mod metrics;
pub mod noise;
pub mod nurbs;
pub mod pid_terms;
pub mod plant;
pub mod presets;
pub mod ranges;
pub mod replay;
pub mod resume;
pub mod safety;
pub mod scenario;
pub mod sensor;
pub mod sim;
pub mod sim_stage;
pub mod study;
pub mod supervised;
pub mod timelaw;
pub mod tune;

/// A 2-D vector in metres (or m/s, m/s², depending on context).
pub type Vec2 = nalgebra::Vector2<f64>;
