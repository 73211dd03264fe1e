//! The tuner: CMA-ES over free scenario fields, scoring each candidate on a set of
//! contours × plants. Pure and deterministic: a [`TuneSpec`] (which holds the seed)
//! determines every candidate and the result.
//!
//! The caller drives it, ask/tell style, so candidates can be evaluated anywhere — in a
//! rayon pool natively, in a pool of web workers in the browser:
//!
//! ```
//! use xytune_core::tune::{evaluate, FreeParam, Scale, TuneSpec, Tuner};
//! use xytune_core::presets;
//!
//! let mut base = presets::reproduction();
//! base.duration = 0.05; // a short run for the example
//! let mut spec = TuneSpec::new(base, vec![FreeParam::bounded("gains.cmac.c1", Scale::Log, 30.0, 3000.0)]);
//! spec.budget = 12;
//! let mut tuner = Tuner::new(spec.clone()).unwrap();
//! while !tuner.is_done() {
//!     let candidates = tuner.ask();
//!     // Evaluate in any order, on any thread; hand the values back in candidate order.
//!     let values: Vec<f64> = candidates.iter().map(|c| evaluate(&spec, &c.scenario).objective).collect();
//!     tuner.tell(&values).unwrap();
//! }
//! assert_eq!(tuner.evaluations(), 12);
//! let best = tuner.best().unwrap();
//! assert!(best.objective <= tuner.history()[0].best);
//! ```
//!
//! **Search space** ([`space`]): each free field is a coordinate of the unit box [0, 1]ⁿ,
//! mapped linearly or logarithmically to its bounds. The search starts at the base
//! scenario's values with step size [`TuneSpec::sigma0`] (unit-box units). A sample
//! outside the box is repaired by clamping each coordinate to [0, 1]: the clamped point
//! is what is evaluated (and what [`Candidate::unit`] holds), and the optimiser is told its
//! value times (1 + 10·d²), d the Euclidean distance from the sample to the box, so the
//! search is pulled back inside without the value's scale mattering (CMA-ES uses ranks).
//!
//! **Objective** ([`objective`]): see [`evaluate`]; penalties in [`objective::COMPLETED_CAP`].

pub mod cmaes;
mod error;
mod evaluate;
pub mod fair;
pub mod margin;
pub mod objective;
pub mod plants;
pub mod space;
mod spec;
mod tuner;

pub use error::TuneError;
pub use evaluate::{chattering_rms, evaluate, runs_of};
pub use objective::{Aggregate, Evaluation, Failure, Index, Objective, RunScore, StopRule};
pub use plants::{PlantSet, PlantVariant};
pub use space::{Dimension, FreeParam, Scale, SearchSpace};
pub use spec::TuneSpec;
pub use tuner::{Best, Candidate, Progress, Tuner};

#[cfg(test)]
mod tests;
