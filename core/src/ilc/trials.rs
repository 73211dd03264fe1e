//! Runs with trials: the [`Learner`] that scores each trial, guards against divergence and
//! learns the next feed-forward, and [`run`], which drives it over simulated trials. The
//! stage driver drives the same learner over trials on the stage.

use serde::Serialize;

use crate::ilc::{learn, trial_seed, FeedForward, IlcSpec};
use crate::metrics::{Metrics, ScoringWindow};
use crate::nurbs::Nurbs;
use crate::plant::AxisParams;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::{Simulation, Trace};

/// What the learner did after one trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Step {
    /// The feed-forward was updated from this trial.
    Learned,
    /// This trial was worse than the best by more than the guard's margin: learning stopped
    /// and the best trial's feed-forward is kept for the trials left.
    Guarded,
    /// Learning had already stopped; the feed-forward is unchanged.
    Held,
}

/// The state of a series of trials.
#[derive(Debug, Clone)]
pub struct Learner {
    base: Scenario,
    spec: IlcSpec,
    nominal: [AxisParams; 2],
    curve: Nurbs,
    window: ScoringWindow,
    ff: FeedForward,
    best: Option<(usize, FeedForward)>,
    learning: bool,
    guarded_at: Option<usize>,
    history: Vec<Metrics>,
    /// Trials learned before this series (a resumed feed-forward's): seeds continue from it.
    offset: u32,
}

impl Learner {
    /// A series for `scenario` (validated here); without an `ilc` section it is one trial
    /// with no feed-forward.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        let curve = scenario.curve()?;
        let spec = scenario.ilc.unwrap_or(IlcSpec {
            trials: 1,
            ..IlcSpec::default()
        });
        Ok(Learner {
            base: scenario.clone(),
            spec,
            nominal: [*scenario.plant.axis(0), *scenario.plant.axis(1)],
            curve,
            window: scenario.scoring_window()?,
            ff: FeedForward::zeros(scenario.steps()),
            best: None,
            learning: true,
            guarded_at: None,
            history: Vec::new(),
            offset: 0,
        })
    }

    /// Trials in the series.
    pub fn trials(&self) -> u32 {
        self.spec.trials
    }

    /// The next trial's number (0-based), equal to [`Learner::trials`] once all have run.
    pub fn next_trial(&self) -> u32 {
        self.history.len() as u32
    }

    /// Whether every trial has run.
    pub fn done(&self) -> bool {
        self.next_trial() >= self.spec.trials
    }

    /// The scenario of trial `trial`: the series' own with the trial's seed
    /// ([`trial_seed`] of the trial's number counted over every series resumed into this
    /// one), so random forces and encoder noise are drawn afresh.
    pub fn scenario_of(&self, trial: u32) -> Scenario {
        Scenario {
            seed: trial_seed(self.base.seed, self.offset.saturating_add(trial)),
            ..self.base.clone()
        }
    }

    /// The feed-forward the next trial runs with.
    pub fn feedforward(&self) -> &FeedForward {
        &self.ff
    }

    /// Start with `ff` instead of none: a feed-forward saved by an earlier series after
    /// `learned` trials, whose numbering (and so whose seeds) this series continues. It must
    /// have one finite value within the bound per control period of the scenario.
    pub fn resume_from(&mut self, ff: FeedForward, learned: u32) -> Result<(), String> {
        let n = self.base.steps();
        if let Some((axis, u)) = ff.u.iter().enumerate().find(|(_, u)| u.len() != n) {
            return Err(format!(
                "the feed-forward of axis {} has {} values, the scenario {n} control periods",
                ["x", "y"][axis],
                u.len()
            ));
        }
        if ff.u.iter().flatten().any(|v| !v.is_finite()) {
            return Err("the feed-forward holds a non-finite value".into());
        }
        if ff.peak() > self.spec.bound {
            return Err(format!(
                "the feed-forward reaches {} A, over the bound of {} A",
                ff.peak(),
                self.spec.bound
            ));
        }
        self.ff = ff;
        self.offset = learned;
        Ok(())
    }

    /// Score the trial just run (its trace), guard, and learn the next feed-forward.
    pub fn observe(&mut self, trace: &Trace) -> (Metrics, Step) {
        let m = Metrics::of_window(trace, &self.curve, self.window);
        let trial = self.history.len();
        self.history.push(m);
        let best_ate = self.best.as_ref().map(|(i, _)| self.history[*i].ate);
        if best_ate.is_none_or(|b| m.ate < b) {
            self.best = Some((trial, self.ff.clone()));
        }
        let step = if !self.learning {
            Step::Held
        } else if best_ate.is_some_and(|b| m.ate > b * (1.0 + self.spec.guard)) {
            self.learning = false;
            self.guarded_at = Some(trial);
            if let Some((_, ff)) = &self.best {
                self.ff = ff.clone();
            }
            Step::Guarded
        } else {
            let nominal = [&self.nominal[0], &self.nominal[1]];
            self.ff = learn(
                &self.spec,
                &self.ff,
                trace,
                nominal,
                self.base.control_period,
            );
            Step::Learned
        };
        (m, step)
    }

    /// Each trial's indices so far.
    pub fn history(&self) -> &[Metrics] {
        &self.history
    }

    /// The trial with the lowest ATE so far, 0-based.
    pub fn best_trial(&self) -> Option<usize> {
        self.best.as_ref().map(|(i, _)| *i)
    }

    /// The best trial's feed-forward (what a stage should keep).
    pub fn best_feedforward(&self) -> Option<&FeedForward> {
        self.best.as_ref().map(|(_, ff)| ff)
    }

    /// The trial at which the guard stopped learning, if it did.
    pub fn guarded_at(&self) -> Option<usize> {
        self.guarded_at
    }
}

/// A finished series of simulated trials.
#[derive(Debug, Clone)]
pub struct Trials {
    /// Each trial's indices, in order.
    pub metrics: Vec<Metrics>,
    /// What the learner did after each trial.
    pub steps: Vec<Step>,
    /// The last trial's scenario (its seed is the trial's).
    pub last_scenario: Scenario,
    /// The last trial's trace.
    pub last: Trace,
    /// The trial with the lowest ATE, 0-based.
    pub best: usize,
    /// The trial at which the divergence guard stopped learning, if it did.
    pub guarded_at: Option<usize>,
    /// The feed-forward a next trial would run with (the best one's once the guard stopped
    /// learning).
    pub feedforward: FeedForward,
}

/// Simulate every trial of `scenario` (one, without an `ilc` section: then the trace is
/// exactly [`crate::sim::run`]'s).
pub fn run(scenario: &Scenario) -> Result<Trials, ScenarioError> {
    let mut learner = Learner::new(scenario)?;
    let mut last = Trace::default();
    let mut last_scenario = scenario.clone();
    let mut steps = Vec::new();
    while !learner.done() {
        last_scenario = learner.scenario_of(learner.next_trial());
        let mut sim = Simulation::new(&last_scenario)?;
        if scenario.ilc.is_some() {
            sim = sim.with_feedforward(learner.feedforward().clone());
        }
        last = sim.run();
        steps.push(learner.observe(&last).1);
    }
    Ok(Trials {
        steps,
        last_scenario,
        best: learner.best_trial().unwrap_or(0),
        guarded_at: learner.guarded_at(),
        feedforward: learner.feedforward().clone(),
        metrics: learner.history,
        last,
    })
}
