//! What a candidate costs: each run of a candidate (contours × plants) scored by an index,
//! plus optional effort and chattering terms, aggregated by the mean or the worst; a run
//! that diverges stops early with a penalty. The computation is [`super::evaluate`].

use serde::{Deserialize, Serialize};

use super::plants::PlantVariant;
use crate::metrics::Metrics;
use crate::nurbs::ContourPreset;

/// The largest objective a candidate whose every run completed can have (a completed
/// candidate's objective is capped here; no stage comes near it: it is 1000 km of error).
pub const COMPLETED_CAP: f64 = 1e6;
/// A candidate stopped early costs between 2 and 3 × [`COMPLETED_CAP`]: 3× when it failed
/// at once, towards 2× the later it failed.
pub const EARLY_STOP_BASE: f64 = 2.0 * COMPLETED_CAP;
/// A candidate that is not a valid scenario costs 4 × [`COMPLETED_CAP`].
pub const INVALID_PENALTY: f64 = 4.0 * COMPLETED_CAP;

/// The performance index each run is scored by (see [`Metrics`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Index {
    /// Average tracking error ATE, the paper's index.
    #[default]
    Ate,
    /// RMS tracking error.
    Rms,
    /// Mean contour error.
    ContourMean,
    /// Largest contour error.
    ContourMax,
}

impl Index {
    /// Every index, in menu order.
    pub const ALL: [Index; 4] = [
        Index::Ate,
        Index::Rms,
        Index::ContourMean,
        Index::ContourMax,
    ];

    /// The identifier used in JSON and on the command line.
    pub fn id(self) -> &'static str {
        match self {
            Index::Ate => "ate",
            Index::Rms => "rms",
            Index::ContourMean => "contour_mean",
            Index::ContourMax => "contour_max",
        }
    }

    /// The index's value in `m`, m.
    pub fn of(self, m: &Metrics) -> f64 {
        match self {
            Index::Ate => m.ate,
            Index::Rms => m.rms,
            Index::ContourMean => m.contour_mean,
            Index::ContourMax => m.contour_max,
        }
    }
}

/// How the runs' scores combine into the candidate's objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aggregate {
    /// Their mean.
    #[default]
    Mean,
    /// The largest.
    Worst,
}

/// What a tune minimises. A run's score is `index + effort_weight · effort +
/// chattering_weight · chattering`, where effort is the RMS current (A, [`Metrics::effort`])
/// and chattering the RMS of the command's change from one control period to the next
/// (A), both over the scored samples; the weights are in m/A (0 = off).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Objective {
    /// The index.
    pub index: Index,
    /// Mean or worst over contours × plants.
    pub aggregate: Aggregate,
    /// Weight of the effort term, m/A.
    #[serde(default)]
    pub effort_weight: f64,
    /// Weight of the chattering term, m/A.
    #[serde(default)]
    pub chattering_weight: f64,
}

/// When a run is stopped as diverged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StopRule {
    /// A contour error above this stops the run, m.
    pub contour_limit: f64,
    /// A command at the current limit on either axis for this many consecutive control
    /// periods stops the run.
    pub saturation_cycles: u32,
}

impl Default for StopRule {
    /// 1 mm of contour error; 200 periods saturated.
    fn default() -> Self {
        StopRule {
            contour_limit: 1e-3,
            saturation_cycles: 200,
        }
    }
}

/// Why a candidate got a penalty instead of a score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Failure {
    /// The candidate (or one of its plant variants) is not a valid scenario.
    Invalid {
        /// The validator's message, naming the field.
        message: String,
    },
    /// A run's contour error went over the limit.
    ContourError {
        /// Which run (index into contours × plants).
        run: usize,
        /// The control period at which it stopped.
        cycle: u64,
    },
    /// A run's command stayed at the current limit too long.
    Saturated {
        /// Which run.
        run: usize,
        /// The control period at which it stopped.
        cycle: u64,
    },
    /// A run's command or position became non-finite, or its score is not a number.
    NonFinite {
        /// Which run.
        run: usize,
        /// The control period at which it stopped.
        cycle: u64,
    },
}

/// The score of one completed run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunScore {
    /// The contour (None: the base scenario's own contour).
    pub contour: Option<ContourPreset>,
    /// The plant.
    pub plant: PlantVariant,
    /// Every index over the scored samples.
    pub metrics: Metrics,
    /// RMS of the command's period-to-period change, A.
    pub chattering_rms: f64,
    /// The run's score (index plus the weighted terms), m.
    pub score: f64,
}

/// What evaluating one candidate gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// The value the tuner minimises: the aggregated score, or a penalty.
    pub objective: f64,
    /// The runs that completed, in contours × plants order (all of them unless failed).
    pub runs: Vec<RunScore>,
    /// Why the candidate got a penalty, if it did.
    pub failure: Option<Failure>,
    /// Control periods simulated.
    pub cycles: u64,
}
