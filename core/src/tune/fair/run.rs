//! The whole fair comparison as one ask/tell driver, [`FairRun`], so that the command line
//! (`xytune reproduce --fair`, a rayon pool) and the dashboard (its "Fair comparison"
//! button, a pool of web workers) run the same steps and get the same bits: each
//! contender's tune in [`Contender::ALL`] order, then the ablation, then one scoring
//! evaluation of every row on all four contours.
//!
//! ```
//! use xytune_core::tune::evaluate;
//! use xytune_core::tune::fair::{FairRun, FairSpec};
//! use xytune_core::presets;
//!
//! let mut base = presets::reproduction();
//! base.duration = 0.02; // a short run for the example
//! let spec = FairSpec { budget: 2, ..FairSpec::default() };
//! let mut run = FairRun::new(spec, &base).unwrap();
//! while !run.is_done() {
//!     let jobs = run.ask();
//!     // Anywhere, in any order; told back in job order.
//!     let evals: Vec<_> = jobs.iter().map(|j| evaluate(run.spec(), &j.scenario)).collect();
//!     run.tell(&evals).unwrap();
//! }
//! let table = run.outcome().unwrap();
//! assert_eq!(table.rows.len(), 5); // four tuned contenders and the ablation
//! assert_eq!(table.rows[0].scores.len(), 4); // every row on the four contours
//! ```

use serde::{Deserialize, Serialize};

use super::spec::{ablation, Contender, FairSpec};
use crate::diagnostics::Diagnostics;
use crate::nurbs::ContourPreset;
use crate::scenario::Scenario;
use crate::sim;
use crate::tune::objective::{Evaluation, Failure, StopRule};
use crate::tune::{PlantSet, TuneError, TuneSpec, Tuner};

/// The id of the ablation row.
pub const ABLATION: &str = "ablation";

/// One evaluation the run wants: `scenario` under [`FairRun::spec`].
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// Its number within the batch asked (the position to tell its result at).
    pub index: usize,
    /// What to evaluate.
    pub scenario: Scenario,
}

/// Where the run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Tuning this contender.
    Tune(Contender),
    /// Scoring every row on the four contours.
    Score,
    /// Finished: see [`FairRun::outcome`].
    Done,
}

/// A gain before and after the tune (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainChange {
    /// Dotted path.
    pub path: String,
    /// Value at the start.
    pub start: f64,
    /// Value tuned.
    pub tuned: f64,
}

/// A row's score on one contour (SI: m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContourScore {
    /// The contour.
    pub contour: ContourPreset,
    /// Not among the training contours.
    pub held_out: bool,
    /// ATE, m (NaN if the run could not be scored).
    pub ate: f64,
    /// TESD, m.
    pub tesd: f64,
    /// Largest contour error, m.
    pub contour_max: f64,
}

/// One row of the fair table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// `cmac_smc`, `dfcmacsmc`, `dfcmacsmc_active`, `pid_ff` or [`ABLATION`].
    pub id: String,
    /// Row label.
    pub label: String,
    /// The free gains before and after tuning (the ablation: r₁ before and after scaling).
    pub gains: Vec<GainChange>,
    /// The training objective of the start point (`None` for the ablation, not tuned).
    pub objective_start: Option<f64>,
    /// The training objective of the tuned point (`None` for the ablation).
    pub objective_tuned: Option<f64>,
    /// The row's scenario (tuned; for the ablation, the scaled one).
    pub scenario: Scenario,
    /// Scores on each contour, in [`ContourPreset::ALL`] order (empty until scored).
    pub scores: Vec<ContourScore>,
    /// Why the scoring run stopped, if it did (a non-finite state or an invalid scenario);
    /// the contours after it read NaN.
    pub failure: Option<Failure>,
}

impl Row {
    /// Mean ATE over the contours scored, m.
    pub fn average_ate(&self) -> f64 {
        mean(self.scores.iter().map(|c| c.ate))
    }

    /// Mean TESD over the contours scored, m.
    pub fn average_tesd(&self) -> f64 {
        mean(self.scores.iter().map(|c| c.tesd))
    }
}

fn mean(v: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = v.len();
    v.sum::<f64>() / n as f64
}

/// A finished fair comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FairTable {
    /// What every tune shared.
    pub spec: FairSpec,
    /// The ablation's r₁ multiplier: DFCMACSMC's mean Σξ² over the binary network's.
    pub gain_ratio: f64,
    /// The tuned contenders in [`Contender::ALL`] order, then the ablation.
    pub rows: Vec<Row>,
}

#[derive(Debug, Clone)]
enum Stage {
    Tune { k: usize, tuner: Box<Tuner> },
    Score { asked: bool },
    Done,
}

/// The fair comparison of one base scenario, ask/tell.
#[derive(Debug, Clone)]
pub struct FairRun {
    spec: FairSpec,
    specs: Vec<TuneSpec>,
    scoring: TuneSpec,
    stage: Stage,
    rows: Vec<Row>,
    gain_ratio: f64,
}

impl FairRun {
    /// The fair comparison of `base` under `spec`. Every contender's tune is checked now,
    /// so a base that cannot be compared (no boundary layer to tune Φ, an invalid field)
    /// is refused before anything runs.
    pub fn new(spec: FairSpec, base: &Scenario) -> Result<Self, TuneError> {
        if spec.train.is_empty() {
            return Err(TuneError::Setting {
                field: "train",
                message: "no training contour".into(),
            });
        }
        let specs = Contender::ALL
            .iter()
            .map(|&c| {
                let s = spec.tune_spec(c, base)?;
                s.search_space()?;
                Ok(s)
            })
            .collect::<Result<Vec<_>, TuneError>>()?;
        let tuner = Tuner::new(specs[0].clone())?;
        Ok(FairRun {
            scoring: scoring_spec(&spec, base),
            spec,
            specs,
            stage: Stage::Tune {
                k: 0,
                tuner: Box::new(tuner),
            },
            rows: Vec::new(),
            gain_ratio: f64::NAN,
        })
    }

    /// What the run shares.
    pub fn fair_spec(&self) -> &FairSpec {
        &self.spec
    }

    /// Where it is.
    pub fn phase(&self) -> Phase {
        match &self.stage {
            Stage::Tune { k, .. } => Phase::Tune(Contender::ALL[*k]),
            Stage::Score { .. } => Phase::Score,
            Stage::Done => Phase::Done,
        }
    }

    /// Whether it is finished.
    pub fn is_done(&self) -> bool {
        matches!(self.stage, Stage::Done)
    }

    /// The spec the jobs of the batch out are evaluated under: the current contender's
    /// tune, or (scoring) all four contours on the nominal plant, never stopped early.
    pub fn spec(&self) -> &TuneSpec {
        match &self.stage {
            Stage::Tune { tuner, .. } => tuner.spec(),
            _ => &self.scoring,
        }
    }

    /// The tuner of the contender being tuned.
    pub fn tuner(&self) -> Option<&Tuner> {
        match &self.stage {
            Stage::Tune { tuner, .. } => Some(tuner),
            _ => None,
        }
    }

    /// Evaluations told so far, and in all (every contender's budget, then one per row).
    pub fn evaluations(&self) -> (usize, usize) {
        let budget = self.spec.budget;
        let rows = Contender::ALL.len() + 1;
        let total = Contender::ALL.len() * budget + rows;
        let done = match &self.stage {
            Stage::Tune { k, tuner } => k * budget + tuner.evaluations(),
            Stage::Score { .. } => Contender::ALL.len() * budget,
            Stage::Done => total,
        };
        (done, total)
    }

    /// The next batch to evaluate (empty when a batch is out or the run is done).
    pub fn ask(&mut self) -> Vec<Job> {
        match &mut self.stage {
            Stage::Tune { tuner, .. } => tuner
                .ask()
                .into_iter()
                .enumerate()
                .map(|(index, c)| Job {
                    index,
                    scenario: c.scenario,
                })
                .collect(),
            Stage::Score { asked } if !*asked => {
                *asked = true;
                self.rows
                    .iter()
                    .enumerate()
                    .map(|(index, r)| Job {
                        index,
                        scenario: r.scenario.clone(),
                    })
                    .collect()
            }
            _ => Vec::new(),
        }
    }

    /// The evaluations of the batch asked, in job order.
    pub fn tell(&mut self, evaluations: &[Evaluation]) -> Result<(), TuneError> {
        match &mut self.stage {
            Stage::Tune { k, tuner } => {
                let values: Vec<f64> = evaluations.iter().map(|e| e.objective).collect();
                tuner.tell(&values)?;
                if !tuner.is_done() {
                    return Ok(());
                }
                let k = *k;
                let row = tuned_row(Contender::ALL[k], tuner)?;
                self.rows.push(row);
                if k + 1 < Contender::ALL.len() {
                    let next = Tuner::new(self.specs[k + 1].clone())?;
                    self.stage = Stage::Tune {
                        k: k + 1,
                        tuner: Box::new(next),
                    };
                } else {
                    self.add_ablation()?;
                    self.stage = Stage::Score { asked: false };
                }
                Ok(())
            }
            Stage::Score { asked: true } => {
                if evaluations.len() != self.rows.len() {
                    return Err(TuneError::TellMismatch {
                        expected: self.rows.len(),
                        got: evaluations.len(),
                    });
                }
                for (row, e) in self.rows.iter_mut().zip(evaluations) {
                    row.scores = contour_scores(&self.spec, e);
                    row.failure = e.failure.clone();
                }
                self.stage = Stage::Done;
                Ok(())
            }
            _ => Err(TuneError::NothingAsked),
        }
    }

    /// The rows so far (tuned contenders; once scoring is done, with their scores).
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// The table, once done.
    pub fn outcome(&self) -> Option<FairTable> {
        self.is_done().then(|| FairTable {
            spec: self.spec.clone(),
            gain_ratio: self.gain_ratio,
            rows: self.rows.clone(),
        })
    }

    fn add_ablation(&mut self) -> Result<(), TuneError> {
        let dfc = self
            .rows
            .iter()
            .find(|r| r.id == Contender::Dfcmacsmc.id())
            .map(|r| r.scenario.clone())
            .ok_or_else(|| fair_error("no DFCMACSMC row".into()))?;
        self.gain_ratio = adaptation_gain_ratio(&dfc)?;
        let abl = ablation(&dfc, self.gain_ratio);
        self.rows.push(Row {
            id: ABLATION.into(),
            label: format!("CMAC SMC at DFCMACSMC's gains, r1 x{:.3}", self.gain_ratio),
            gains: vec![GainChange {
                path: "gains.cmac.r1".into(),
                start: dfc.gains.cmac.r1,
                tuned: abl.gains.cmac.r1,
            }],
            objective_start: None,
            objective_tuned: None,
            scenario: abl,
            scores: Vec::new(),
            failure: None,
        });
        Ok(())
    }
}

fn fair_error(message: String) -> TuneError {
    TuneError::Setting {
        field: "fair",
        message,
    }
}

fn tuned_row(c: Contender, tuner: &Tuner) -> Result<Row, TuneError> {
    let first = tuner.history().first().map(|p| p.best);
    let best = tuner
        .best()
        .ok_or_else(|| fair_error(format!("{}: the tune evaluated nothing", c.label())))?;
    let gains = tuner
        .space()
        .dimensions()
        .iter()
        .zip(tuner.space().initial_values())
        .zip(&best.candidate.values)
        .map(|((d, start), &tuned)| GainChange {
            path: d.path.clone(),
            start,
            tuned,
        })
        .collect();
    Ok(Row {
        id: c.id().into(),
        label: c.label().into(),
        gains,
        objective_start: first,
        objective_tuned: Some(best.objective),
        scenario: best.candidate.scenario.clone(),
        scores: Vec::new(),
        failure: None,
    })
}

/// The spec every row is scored under: all four contours, the nominal plant, the fair
/// spec's window, and a stop rule that never stops a finite run (so a diverging row is
/// scored to the end, as `xytune reproduce` would run it).
pub fn scoring_spec(spec: &FairSpec, base: &Scenario) -> TuneSpec {
    let mut s = TuneSpec::new(base.clone(), Vec::new());
    s.contours = ContourPreset::ALL.to_vec();
    s.plants = PlantSet::Nominal;
    s.objective = spec.objective;
    s.window = spec.window;
    s.stop = StopRule {
        contour_limit: f64::MAX,
        saturation_cycles: u32::MAX,
    };
    s
}

/// A scoring evaluation's runs as one score per contour (NaN for any it did not reach).
pub fn contour_scores(spec: &FairSpec, e: &Evaluation) -> Vec<ContourScore> {
    ContourPreset::ALL
        .iter()
        .map(|&p| {
            let m = e
                .runs
                .iter()
                .find(|r| r.contour == Some(p))
                .map(|r| r.metrics);
            ContourScore {
                contour: p,
                held_out: spec.held_out(p),
                ate: m.map_or(f64::NAN, |m| m.ate),
                tesd: m.map_or(f64::NAN, |m| m.tesd),
                contour_max: m.map_or(f64::NAN, |m| m.contour_max),
            }
        })
        .collect()
}

/// DFCMACSMC's mean effective adaptation gain Σξ² over its run on the circle (both axes'
/// mean), divided by the binary network's (one cell per layer at strength 1: Σξ² = layers).
pub fn adaptation_gain_ratio(dfc: &Scenario) -> Result<f64, TuneError> {
    let on = dfc.clone().with_contour(ContourPreset::Circle);
    let trace = sim::run(&on).map_err(TuneError::InvalidBase)?;
    let d = Diagnostics::of(&on, &trace).map_err(TuneError::InvalidBase)?;
    let layers = on.gains.cmac.layout.layers as f64;
    let g: Vec<f64> = d
        .axes()
        .iter()
        .filter_map(|a| a.network.as_ref().map(|n| n.mean_strength_sq))
        .collect();
    if g.is_empty() {
        return Err(fair_error(
            "DFCMACSMC's run has no network diagnostics".into(),
        ));
    }
    Ok(g.iter().sum::<f64>() / g.len() as f64 / layers)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use crate::metrics::Metrics;
    use crate::presets;
    use crate::tune::evaluate;
    use crate::tune::fair::run::*;

    fn short() -> Scenario {
        let mut s = presets::reproduction();
        s.duration = 0.05;
        s
    }

    fn drive(run: &mut FairRun) -> Vec<Phase> {
        let mut phases = Vec::new();
        while !run.is_done() {
            phases.push(run.phase());
            let jobs = run.ask();
            assert!(!jobs.is_empty());
            let evals: Vec<_> = jobs
                .iter()
                .map(|j| evaluate(run.spec(), &j.scenario))
                .collect();
            run.tell(&evals).unwrap();
        }
        phases.dedup();
        phases
    }

    #[test]
    fn it_tunes_each_contender_in_turn_then_scores_every_row() {
        let spec = FairSpec {
            budget: 3,
            ..FairSpec::default()
        };
        let mut run = FairRun::new(spec, &short()).unwrap();
        assert_eq!(run.evaluations(), (0, 4 * 3 + 5));
        let phases = drive(&mut run);
        let mut expected: Vec<Phase> = Contender::ALL.iter().map(|&c| Phase::Tune(c)).collect();
        expected.push(Phase::Score);
        assert_eq!(phases, expected);
        assert_eq!(run.evaluations(), (17, 17));
        let t = run.outcome().unwrap();
        let ids: Vec<&str> = t.rows.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "cmac_smc",
                "dfcmacsmc",
                "dfcmacsmc_active",
                "pid_ff",
                ABLATION
            ]
        );
        for r in &t.rows {
            assert_eq!(r.scores.len(), 4);
            assert!(r.average_ate().is_finite(), "{}", r.id);
            let held: Vec<bool> = r.scores.iter().map(|c| c.held_out).collect();
            assert_eq!(held, [false, true, false, true]); // circle, bowknot, heart, star
        }
        assert!(t.gain_ratio > 1.0, "{}", t.gain_ratio);
        let abl = &t.rows[4];
        assert_eq!(
            abl.scenario.gains.cmac.r1,
            t.rows[1].scenario.gains.cmac.r1 * t.gain_ratio
        );
    }

    #[test]
    fn a_score_is_what_a_whole_run_of_the_row_gives() {
        let fair = FairSpec::default();
        let s = short();
        let e = evaluate(&scoring_spec(&fair, &s), &s);
        let scores = contour_scores(&fair, &e);
        for c in scores {
            let on = s.clone().with_contour(c.contour);
            let curve = on.contour.build().unwrap();
            let m = Metrics::of_window(&sim::run(&on).unwrap(), &curve, fair.window);
            assert_eq!(c.ate.to_bits(), m.ate.to_bits(), "{:?}", c.contour);
            assert_eq!(c.tesd.to_bits(), m.tesd.to_bits());
            assert_eq!(c.contour_max.to_bits(), m.contour_max.to_bits());
        }
    }

    #[test]
    fn a_base_that_cannot_be_compared_is_refused_before_anything_runs() {
        let mut s = short();
        s.gains.cmac.switching = crate::control::Switching::Sign;
        let err = FairRun::new(FairSpec::default(), &s).unwrap_err();
        assert!(err.to_string().contains("switching.phi"), "{err}");
        let none = FairSpec {
            train: Vec::new(),
            ..FairSpec::default()
        };
        assert!(FairRun::new(none, &short()).is_err());
    }

    #[test]
    fn telling_out_of_turn_is_refused() {
        let spec = FairSpec {
            budget: 1,
            ..FairSpec::default()
        };
        let mut run = FairRun::new(spec, &short()).unwrap();
        assert!(run.tell(&[]).is_err());
    }
}
