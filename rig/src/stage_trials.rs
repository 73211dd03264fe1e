//! ILC trials on a stage: the core's [`Learner`] driven over stage runs, each through the
//! safety supervisor ([`stage_run::run`]). After each completed trial the learned
//! feed-forward is handed to a saver (the command line writes it atomically); a trial that
//! ends in a safety stop ends the series, is not learned from, and leaves the last saved
//! feed-forward as it was.

use serde::{Deserialize, Serialize};
use xytune_core::hw::Stage;
use xytune_core::ilc::trials::{Learner, Step};
use xytune_core::ilc::FeedForward;
use xytune_core::metrics::Metrics;
use xytune_core::safety::{SafetyLimits, StopEvent};
use xytune_core::scenario::Scenario;
use xytune_core::supervised::{SetupError, SupervisedLoop};

use crate::clock::Clock;
use crate::stage_run::{self, RunOptions, RunReport};

/// The `format` of a saved feed-forward file.
pub const FORMAT: &str = "xytune-ilc-feedforward";

/// A learned feed-forward as saved between trials and read back by `--ilc-from`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedFeedForward {
    /// Always [`FORMAT`].
    pub format: String,
    /// File version, 1.
    pub version: u32,
    /// Control period the values are spaced by, s.
    pub control_period: f64,
    /// Trials completed and learned from to make it (over every series resumed into it).
    pub trials_learned: u32,
    /// Per axis (X first), one current per control period, A.
    pub u: [Vec<f64>; 2],
}

impl SavedFeedForward {
    /// The file for `ff`, learned over `trials_learned` trials at period `control_period`.
    pub fn new(ff: &FeedForward, control_period: f64, trials_learned: u32) -> Self {
        SavedFeedForward {
            format: FORMAT.into(),
            version: 1,
            control_period,
            trials_learned,
            u: ff.u.clone(),
        }
    }

    /// Read a saved file for a series of `scenario`: its format, version and control period
    /// must match (the learner then checks its length, values and bound).
    pub fn from_json(text: &str, scenario: &Scenario) -> Result<Self, String> {
        let saved: SavedFeedForward =
            serde_json::from_str(text).map_err(|e| format!("not a saved feed-forward: {e}"))?;
        if saved.format != FORMAT || saved.version != 1 {
            return Err(format!(
                "format {:?} version {}: this build reads {FORMAT:?} version 1",
                saved.format, saved.version
            ));
        }
        if saved.control_period != scenario.control_period {
            return Err(format!(
                "learned at a control period of {} s, the scenario runs at {} s",
                saved.control_period, scenario.control_period
            ));
        }
        Ok(saved)
    }
}

/// One trial of a series on a stage.
#[derive(Debug)]
pub struct StageTrial {
    /// The trial's scenario (its seed is the trial's).
    pub scenario: Scenario,
    /// The run.
    pub report: RunReport,
    /// Its indices, when it completed (a stopped trial is not scored).
    pub metrics: Option<Metrics>,
    /// What the learner did after it, when it completed.
    pub step: Option<Step>,
}

/// What a series produced.
#[derive(Debug)]
pub struct Series {
    /// Each trial run, in order.
    pub trials: Vec<StageTrial>,
    /// The safety stop that ended the series early, and the trial it happened in.
    pub stop: Option<(u32, StopEvent)>,
}

/// Why a series could not run or go on.
#[derive(Debug, thiserror::Error)]
pub enum SeriesError {
    /// The scenario or the limits are invalid.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// A stage for a trial could not be had.
    #[error("trial {trial}: {message}")]
    Stage {
        /// The trial.
        trial: u32,
        /// What went wrong.
        message: String,
    },
    /// The supervisor refused to enable.
    #[error("trial {trial}: cannot enable the supervisor: {message}")]
    Enable {
        /// The trial.
        trial: u32,
        /// Why.
        message: String,
    },
    /// The learned feed-forward could not be saved.
    #[error("after trial {trial}: cannot save the learned feed-forward: {message}")]
    Save {
        /// The trial.
        trial: u32,
        /// Why.
        message: String,
    },
}

/// Run the trials `learner` has left, each on the stage `stage_for` gives for it (the trial
/// number and its scenario), paced by a clone of `clock`, under `limits`. After each
/// completed trial `save` gets the feed-forward the next trial runs with. A safety stop
/// ends the series; what was learned before it stays saved.
pub fn run_series<S, C, F, W>(
    learner: &mut Learner,
    limits: SafetyLimits,
    mut stage_for: F,
    clock: C,
    opts: &RunOptions,
    mut save: W,
) -> Result<Series, SeriesError>
where
    S: Stage,
    C: Clock + Clone,
    F: FnMut(u32, &Scenario) -> Result<S, String>,
    W: FnMut(u32, &FeedForward) -> Result<(), String>,
{
    let mut series = Series {
        trials: Vec::new(),
        stop: None,
    };
    while !learner.done() {
        let trial = learner.next_trial();
        let scenario = learner.scenario_of(trial);
        let mut lp = SupervisedLoop::new(&scenario, limits)?;
        lp.set_feedforward(learner.feedforward().clone());
        let mut stage =
            stage_for(trial, &scenario).map_err(|message| SeriesError::Stage { trial, message })?;
        lp.enable().map_err(|e| SeriesError::Enable {
            trial,
            message: e.to_string(),
        })?;
        let report = stage_run::run(&mut lp, &mut stage, clock.clone(), opts);
        if let Some(e) = report.stop {
            series.stop = Some((trial, e));
            series.trials.push(StageTrial {
                scenario,
                report,
                metrics: None,
                step: None,
            });
            break;
        }
        let (m, step) = learner.observe(&report.trace);
        save(trial, learner.feedforward())
            .map_err(|message| SeriesError::Save { trial, message })?;
        series.trials.push(StageTrial {
            scenario,
            report,
            metrics: Some(m),
            step: Some(step),
        });
    }
    Ok(series)
}

/// A stage borrowed from a `RefCell` for one trial: the same drive connection for every
/// trial of a series (`stage_for` lends it out again for each).
#[derive(Debug)]
pub struct Borrowed<'a, S>(pub std::cell::RefMut<'a, S>);

impl<S: Stage> Stage for Borrowed<'_, S> {
    type Error = S::Error;
    fn capabilities(&self) -> xytune_core::hw::Capabilities {
        self.0.capabilities()
    }
    fn read_feedback(&mut self) -> Result<xytune_core::hw::Feedback, Self::Error> {
        self.0.read_feedback()
    }
    fn write_command(&mut self, cmd: &xytune_core::hw::Command) -> Result<(), Self::Error> {
        self.0.write_command(cmd)
    }
    fn stop(&mut self, category: xytune_core::hw::StopCategory) -> Result<(), Self::Error> {
        self.0.stop(category)
    }
    fn reset(&mut self) -> Result<(), Self::Error> {
        self.0.reset()
    }
    fn statistics(&self) -> xytune_core::hw::StageStats {
        self.0.statistics()
    }
}
