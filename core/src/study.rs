//! Studies: Monte-Carlo robustness and sweeps. A [`Study`] is a base scenario, distributions
//! over some of its fields ([`Uncertain`]), sweeps over others ([`Sweep`]), the contours and
//! controllers to run, N samples and a seed. Every run is a pure function of the study and
//! its index ([`Study::run_id`], [`Study::scenario_of`], [`Study::run`]): sample i is drawn
//! from (seed, i) alone and is the same plant for every contour and controller (common random
//! numbers, so the controllers meet the same stages). [`Summary::of`] gives the statistics of
//! any set of outcomes, in any order, the same.
//!
//! ```
//! use xytune_core::study::{self, Summary};
//!
//! let mut s = study::presets()[0].1.clone();
//! s.base.duration = 0.05; // a short run for the example
//! s.samples = 3;
//! let outcomes: Vec<_> = (0..s.runs()).rev().map(|i| s.run(&s.run_id(i))).collect();
//! let summary = Summary::of(&s, &outcomes);
//! assert_eq!(summary.runs as u64, s.runs());
//! assert_eq!(summary.groups.len(), s.contours.len() * s.controllers.len());
//! ```

mod outcome;
mod plan;
mod spec;

pub use outcome::{percentile, Group, Indices, Outcome, Stats, Summary, INDEX_NAMES};
pub use plan::RunId;
pub use spec::{
    Dist, Study, Sweep, SweepValues, Uncertain, MAX_JSON_LEN, MAX_RUNS, MAX_SAMPLES, VERSION,
};

use crate::nurbs::ContourPreset;
use crate::presets as scenario_presets;
use crate::scenario::ControllerKind;

/// The example studies, by file name (`assets/studies/NAME.json`).
pub fn presets() -> Vec<(&'static str, Study)> {
    let factor = |path: &str| Uncertain {
        path: path.into(),
        relative: true,
        dist: Dist::Uniform { lo: 0.7, hi: 1.3 },
    };
    vec![
        (
            "robustness-mass-friction",
            Study {
                version: VERSION,
                name: "robustness preset, the plant's mass and friction ±30 % (uniform)".into(),
                base: scenario_presets::robustness(),
                vary: vec![
                    factor("plant.mismatch.mass"),
                    factor("plant.mismatch.friction"),
                ],
                sweep: Vec::new(),
                contours: ContourPreset::ALL.to_vec(),
                controllers: ControllerKind::ALL.to_vec(),
                samples: 50,
                seed: 0,
            },
        ),
        (
            "reproduction-c1-sweep",
            Study {
                version: VERSION,
                name: "reproduction preset, c1 from 30 to 3000 1/s, noisy encoder".into(),
                base: scenario_presets::reproduction(),
                vary: vec![Uncertain {
                    path: "sensing.noise".into(),
                    relative: false,
                    dist: Dist::Uniform { lo: 0.0, hi: 1e-6 },
                }],
                sweep: vec![Sweep {
                    path: "gains.cmac.c1".into(),
                    values: SweepValues::Log {
                        from: 30.0,
                        to: 3000.0,
                        n: 5,
                    },
                }],
                contours: vec![ContourPreset::Circle, ContourPreset::Heart],
                controllers: vec![ControllerKind::CmacSmc, ControllerKind::Dfcmacsmc],
                samples: 4,
                seed: 0,
            },
        ),
    ]
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests;
