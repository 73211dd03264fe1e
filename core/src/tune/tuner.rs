//! The ask/tell driver: [`Tuner`].

use serde::{Deserialize, Serialize};

use super::cmaes::{self, Cmaes};
use super::error::TuneError;
use super::objective::{COMPLETED_CAP, INVALID_PENALTY};
use super::space::SearchSpace;
use super::spec::TuneSpec;
use crate::scenario::Scenario;

/// Weight of the squared distance to the unit box in the repair penalty.
const REPAIR_WEIGHT: f64 = 10.0;

/// One candidate of a generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Its number among all evaluations of the tune, from 0.
    pub index: usize,
    /// Its point in the unit box (after repair).
    pub unit: Vec<f64>,
    /// The free fields' values, in [`TuneSpec::free`] order.
    pub values: Vec<f64>,
    /// The base scenario with those values: what [`evaluate`](super::evaluate) runs.
    pub scenario: Scenario,
}

/// The best candidate so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Best {
    /// The candidate.
    pub candidate: Candidate,
    /// Its objective.
    pub objective: f64,
}

/// One point of the best-so-far curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Evaluations told so far.
    pub evaluations: usize,
    /// The best objective among them.
    pub best: f64,
}

/// An ask/tell tune in progress.
#[derive(Debug, Clone)]
pub struct Tuner {
    spec: TuneSpec,
    space: SearchSpace,
    es: Cmaes,
    pending: Vec<(Vec<f64>, Candidate)>,
    evaluations: usize,
    failures: usize,
    best: Option<Best>,
    history: Vec<Progress>,
}

impl Tuner {
    /// A tune of `spec` (checked: see [`TuneSpec::search_space`]).
    pub fn new(spec: TuneSpec) -> Result<Self, TuneError> {
        let space = spec.search_space()?;
        let start = space.initial_unit();
        // Setting the base's own values must give a scenario back.
        space.scenario_with(&space.values(&start))?;
        let lambda = spec
            .population
            .unwrap_or_else(|| cmaes::default_population(space.len()));
        let es = Cmaes::new(&start, spec.sigma0, lambda, spec.seed);
        Ok(Tuner {
            spec,
            space,
            es,
            pending: Vec::new(),
            evaluations: 0,
            failures: 0,
            best: None,
            history: Vec::new(),
        })
    }

    /// The spec.
    pub fn spec(&self) -> &TuneSpec {
        &self.spec
    }

    /// The resolved free fields.
    pub fn space(&self) -> &SearchSpace {
        &self.space
    }

    /// Candidates per generation.
    pub fn population(&self) -> usize {
        self.es.population()
    }

    /// The next generation to evaluate (fewer than the population if the budget runs out
    /// within it; none once it has). Asking again before [`tell`](Self::tell) gives the
    /// same candidates.
    ///
    /// The first generation is a single candidate, the start point (the base scenario's
    /// values, clamped to the bounds), so the best is never worse than the start and the
    /// history starts at its objective; the optimiser's generations follow.
    pub fn ask(&mut self) -> Vec<Candidate> {
        if self.pending.is_empty() && !self.is_done() {
            let left = self.spec.budget - self.evaluations;
            let points = if self.evaluations == 0 {
                vec![self.space.initial_unit()]
            } else {
                self.es.ask()
            };
            self.pending = points
                .into_iter()
                .take(left)
                .enumerate()
                .map(|(k, raw)| {
                    let index = self.evaluations + k;
                    let values = if index == 0 {
                        self.space.initial_values()
                    } else {
                        self.space.values(&raw)
                    };
                    let candidate = self.candidate(index, &raw, values);
                    (raw, candidate)
                })
                .collect();
        }
        self.pending.iter().map(|(_, c)| c.clone()).collect()
    }

    /// The candidate at the optimiser's point `raw` (clamped into the unit box), whose
    /// field values are `values`.
    fn candidate(&self, index: usize, raw: &[f64], values: Vec<f64>) -> Candidate {
        let unit: Vec<f64> = raw.iter().map(|u| u.clamp(0.0, 1.0)).collect();
        // Cannot fail once `new` has set the same fields; if it did, the candidate is made
        // invalid (a negative duration) so that it gets the invalid penalty.
        let scenario = self.space.scenario_with(&values).unwrap_or_else(|_| {
            let mut s = self.spec.base.clone();
            s.duration = -1.0;
            s
        });
        Candidate {
            index,
            unit,
            values,
            scenario,
        }
    }

    /// The objectives of the last [`ask`](Self::ask)'s candidates, in its order (NaN counts
    /// as an invalid candidate).
    pub fn tell(&mut self, objectives: &[f64]) -> Result<(), TuneError> {
        if self.pending.is_empty() {
            return Err(TuneError::NothingAsked);
        }
        if objectives.len() != self.pending.len() {
            return Err(TuneError::TellMismatch {
                expected: self.pending.len(),
                got: objectives.len(),
            });
        }
        let pending = std::mem::take(&mut self.pending);
        // The start point is not one of the optimiser's; a generation cut short by the
        // budget is the last one and need not be told.
        let full = pending.len() == self.es.population() && pending[0].1.index > 0;
        let mut told = Vec::with_capacity(pending.len());
        for ((raw, candidate), f) in pending.into_iter().zip(objectives) {
            let f = if f.is_nan() { INVALID_PENALTY } else { *f };
            let d2: f64 = raw
                .iter()
                .zip(&candidate.unit)
                .map(|(r, u)| (r - u) * (r - u))
                .sum();
            told.push(f * (1.0 + REPAIR_WEIGHT * d2));
            self.evaluations += 1;
            if f >= COMPLETED_CAP {
                self.failures += 1;
            }
            if self.best.as_ref().is_none_or(|b| f < b.objective) {
                self.best = Some(Best {
                    candidate,
                    objective: f,
                });
            }
            let best = self.best.as_ref().map_or(f, |b| b.objective);
            self.history.push(Progress {
                evaluations: self.evaluations,
                best,
            });
        }
        if full {
            self.es.tell(&told);
        }
        Ok(())
    }

    /// The best candidate told so far.
    pub fn best(&self) -> Option<&Best> {
        self.best.as_ref()
    }

    /// Evaluations told so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Evaluations told so far whose objective is a penalty (at least
    /// [`COMPLETED_CAP`]: stopped early or invalid).
    pub fn failures(&self) -> usize {
        self.failures
    }

    /// The best objective after each evaluation.
    pub fn history(&self) -> &[Progress] {
        &self.history
    }

    /// Whether the budget is spent.
    pub fn is_done(&self) -> bool {
        self.evaluations >= self.spec.budget
    }

    /// The optimiser's current step size (unit-box units).
    pub fn sigma(&self) -> f64 {
        self.es.sigma()
    }
}
