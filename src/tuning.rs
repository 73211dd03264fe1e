//! The Tune panel's state, pure and browser-free: which gains are free for the active
//! controller and over what range, the rest of the tune's settings, their check into a
//! [`TuneSpec`], and the [`Driver`] that runs the ask/tell [`Tuner`] over evaluations that
//! come back in any order (from a pool of workers) and tells it whole generations in
//! candidate order, so the result does not depend on how many workers there are.

use std::collections::BTreeMap;

use xytune_core::control::Switching;
use xytune_core::nurbs::ContourPreset;
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_core::tune::fair::FairSpec;
use xytune_core::tune::{
    objective::COMPLETED_CAP, Aggregate, Best, Candidate, FreeParam, Index, PlantSet, Progress,
    Scale, TuneSpec, Tuner,
};

use crate::fields::typed::parse_number;
use crate::fields::{self, format_number, Field};

/// Largest budget the panel accepts (evaluations).
pub const MAX_BUDGET: usize = 100_000;

/// The paths of the gains a tune can free for `s`'s controller, in display order.
pub fn free_paths(s: &Scenario) -> Vec<&'static str> {
    match s.controller {
        ControllerKind::Dfcmacsmc | ControllerKind::CmacSmc => {
            let mut v = vec!["gains.cmac.r1", "gains.cmac.c1", "gains.cmac.eta"];
            // Φ exists only with the boundary-layer switching term.
            if matches!(s.gains.cmac.switching, Switching::Boundary { .. }) {
                v.push("gains.cmac.switching.phi");
            }
            v.extend(["gains.cmac.e_range", "gains.cmac.edot_range"]);
            v
        }
        ControllerKind::PidFf => vec![
            "gains.pid_x.kp",
            "gains.pid_x.ki",
            "gains.pid_x.kd",
            "gains.pid_y.kp",
            "gains.pid_y.ki",
            "gains.pid_y.kd",
        ],
        ControllerKind::Smc => vec!["gains.smc.c1", "gains.smc.eta", "gains.smc.phi"],
    }
}

/// The dashboard's field of `path` (label, display unit, reader).
pub fn field_of(path: &str) -> Option<Field> {
    fields::all().into_iter().find(|f| f.key == path)
}

/// The gains a tune can free for `s`'s controller, as the dashboard shows them.
pub fn free_fields(s: &Scenario) -> Vec<Field> {
    free_paths(s).into_iter().filter_map(field_of).collect()
}

/// How one gain takes part in a tune; bounds as typed, in the field's display unit.
#[derive(Debug, Clone, PartialEq)]
pub struct GainChoice {
    /// Whether the tune may change it.
    pub free: bool,
    /// Lower bound, display units (text as typed).
    pub min: String,
    /// Upper bound, display units.
    pub max: String,
    /// Linear or logarithmic search.
    pub scale: Scale,
}

impl GainChoice {
    /// The core's suggestion for `field` in `s` (a decade each side of the value, log;
    /// or the valid range, linear), free.
    pub fn suggested(field: &Field, s: &Scenario) -> Self {
        let (min, max, scale) = match FreeParam::suggested(field.key, s) {
            Ok(p) => (
                p.min.unwrap_or(field.min),
                p.max.unwrap_or(field.max),
                p.scale,
            ),
            Err(_) => (field.min, field.max, Scale::Linear),
        };
        GainChoice {
            free: true,
            min: format_number(min / field.scale),
            max: format_number(max / field.scale),
            scale,
        }
    }
}

/// The performance indices a tune can minimise, with their menu labels.
pub const INDICES: [(Index, &str); 4] = [
    (Index::Ate, "ATE (average tracking error)"),
    (Index::Rms, "RMS tracking error"),
    (Index::ContourMean, "Mean contour error"),
    (Index::ContourMax, "Max contour error"),
];

/// Everything the Tune panel sets.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSettings {
    /// Choices made per gain path; a gain not in here takes [`GainChoice::suggested`].
    pub gains: BTreeMap<String, GainChoice>,
    /// What each run is scored by.
    pub index: Index,
    /// Mean or worst over contours × plants.
    pub aggregate: Aggregate,
    /// The training contours, in [`ContourPreset::ALL`] order.
    pub contours: [bool; 4],
    /// Nominal or robust plants.
    pub plants: PlantSet,
    /// Evaluations, as typed.
    pub budget: String,
    /// The optimiser's seed, as typed.
    pub seed: String,
}

impl TuneSettings {
    /// The defaults for `s`: every gain free over its suggested range, ATE averaged, the
    /// scenario's own contour if it is a preset (else the circle), nominal plant, 200
    /// evaluations, seed 0.
    pub fn new(s: &Scenario) -> Self {
        let own = ContourPreset::of(&s.contour).unwrap_or(ContourPreset::Circle);
        TuneSettings {
            gains: BTreeMap::new(),
            index: Index::Ate,
            aggregate: Aggregate::Mean,
            contours: ContourPreset::ALL.map(|p| p == own),
            plants: PlantSet::Nominal,
            budget: "200".into(),
            seed: "0".into(),
        }
    }

    /// The choice for `field` (the one made, or the suggestion for `s`).
    pub fn choice(&self, field: &Field, s: &Scenario) -> GainChoice {
        self.gains
            .get(field.key)
            .cloned()
            .unwrap_or_else(|| GainChoice::suggested(field, s))
    }

    /// Change the choice for `field`.
    pub fn update(&mut self, field: &Field, s: &Scenario, f: impl FnOnce(&mut GainChoice)) {
        let mut c = self.choice(field, s);
        f(&mut c);
        self.gains.insert(field.key.to_string(), c);
    }

    /// The tune of `base` these settings describe, checked: an error names what is wrong
    /// (no free gain, a bad or empty range, no contour, a bad budget or seed).
    pub fn spec(&self, base: &Scenario) -> Result<TuneSpec, String> {
        let mut free = Vec::new();
        for f in free_fields(base) {
            let c = self.choice(&f, base);
            if !c.free {
                continue;
            }
            let bound = |text: &str, which: &str| {
                parse_number(text)
                    .map(|v| v * f.scale)
                    .map_err(|m| format!("{} {which}: {m}", f.label))
            };
            let (lo, hi) = (bound(&c.min, "minimum")?, bound(&c.max, "maximum")?);
            let unit = |v: f64| format!("{} {}", format_number(v / f.scale), f.unit);
            if lo == hi {
                return Err(format!(
                    "{}: empty range (min = max = {})",
                    f.label,
                    unit(lo)
                ));
            }
            if lo > hi {
                return Err(format!(
                    "{}: the minimum {} is above the maximum {}",
                    f.label,
                    unit(lo),
                    unit(hi)
                ));
            }
            if c.scale == Scale::Log && lo <= 0.0 {
                return Err(format!(
                    "{}: a log scale needs a minimum above 0 (it is {})",
                    f.label,
                    unit(lo)
                ));
            }
            free.push(FreeParam::bounded(f.key, c.scale, lo, hi));
        }
        if free.is_empty() {
            return Err("no gain is free: tick at least one".into());
        }
        let contours = self.train()?;
        let (budget, seed) = self.budget_seed()?;
        let mut spec = TuneSpec::new(base.clone(), free);
        spec.contours = contours;
        spec.plants = self.plants;
        spec.objective.index = self.index;
        spec.objective.aggregate = self.aggregate;
        spec.budget = budget;
        spec.seed = seed;
        // The core's own check (the paths' valid ranges, the base scenario), naming the
        // gain by its path.
        spec.search_space().map_err(|e| e.to_string())?;
        Ok(spec)
    }

    /// The training contours ticked (an error if none is).
    pub fn train(&self) -> Result<Vec<ContourPreset>, String> {
        let contours: Vec<ContourPreset> = ContourPreset::ALL
            .into_iter()
            .zip(self.contours)
            .filter_map(|(p, on)| on.then_some(p))
            .collect();
        if contours.is_empty() {
            return Err("no training contour: tick at least one".into());
        }
        Ok(contours)
    }

    /// The budget and the seed, checked.
    pub fn budget_seed(&self) -> Result<(usize, u64), String> {
        let budget = match self.budget.trim().parse::<usize>() {
            Ok(0) => return Err("budget: must be at least 1 evaluation".into()),
            Ok(b) if b > MAX_BUDGET => {
                return Err(format!("budget: at most {MAX_BUDGET} evaluations"))
            }
            Ok(b) => b,
            Err(_) => {
                return Err(format!(
                    "budget: {:?} is not a whole number of evaluations",
                    self.budget.trim()
                ))
            }
        };
        let seed = self
            .seed
            .trim()
            .parse::<u64>()
            .map_err(|_| format!("seed: {:?} is not a whole number ≥ 0", self.seed.trim()))?;
        Ok((budget, seed))
    }

    /// The fair comparison these settings describe: the budget (per controller), seed,
    /// objective, training contours and plants; the free gains are the comparison's own
    /// ([`xytune_core::tune::fair`]), not the panel's ticks.
    pub fn fair_spec(&self) -> Result<FairSpec, String> {
        let train = self.train()?;
        let (budget, seed) = self.budget_seed()?;
        let mut spec = FairSpec {
            budget,
            seed,
            train,
            plants: self.plants,
            ..FairSpec::default()
        };
        spec.objective.index = self.index;
        spec.objective.aggregate = self.aggregate;
        Ok(spec)
    }
}

/// One evaluation to make: candidate `index` of the tune (or the base, [`BASE`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// The candidate's number, or [`BASE`].
    pub index: usize,
    /// What to evaluate.
    pub scenario: Scenario,
}

/// The job number of the base scenario's own evaluation (the "before" of a tune).
pub const BASE: usize = usize::MAX;

/// A tune in progress: the [`Tuner`], the objectives of the generation out, and the
/// base scenario's objective.
#[derive(Debug, Clone)]
pub struct Driver {
    tuner: Tuner,
    /// The generation out, and the objectives come back so far (by position).
    generation: Vec<Candidate>,
    told: Vec<Option<f64>>,
    base: Option<f64>,
}

/// What a [`Driver`] wants after an evaluation came back.
#[derive(Debug, Clone, PartialEq)]
pub enum Next {
    /// Keep waiting for the evaluations out.
    Wait,
    /// Evaluate these (a new generation).
    Evaluate(Vec<Job>),
    /// The budget is spent and the base evaluated: the tune is over.
    Done,
}

impl Driver {
    /// Start the tune of `spec`: the jobs to send first (the base and the first generation).
    pub fn start(spec: TuneSpec) -> Result<(Self, Vec<Job>), String> {
        let base = spec.base.clone();
        let tuner = Tuner::new(spec).map_err(|e| e.to_string())?;
        let mut d = Driver {
            tuner,
            generation: Vec::new(),
            told: Vec::new(),
            base: None,
        };
        let mut jobs = vec![Job {
            index: BASE,
            scenario: base,
        }];
        jobs.extend(d.ask());
        Ok((d, jobs))
    }

    fn ask(&mut self) -> Vec<Job> {
        self.generation = self.tuner.ask();
        self.told = vec![None; self.generation.len()];
        self.generation
            .iter()
            .map(|c| Job {
                index: c.index,
                scenario: c.scenario.clone(),
            })
            .collect()
    }

    /// The spec.
    pub fn spec(&self) -> &TuneSpec {
        self.tuner.spec()
    }

    /// Job `index` gave `objective` (in any order). A whole generation back is told to the
    /// tuner in candidate order.
    pub fn record(&mut self, index: usize, objective: f64) -> Result<Next, String> {
        if index == BASE {
            self.base = Some(objective);
        } else {
            let first = self.generation.first().map_or(0, |c| c.index);
            let slot = index
                .checked_sub(first)
                .and_then(|k| self.told.get_mut(k))
                .ok_or_else(|| format!("evaluation {index} is not of the generation out"))?;
            *slot = Some(objective);
            if self.told.iter().all(Option::is_some) {
                let values: Vec<f64> = self.told.iter().flatten().copied().collect();
                self.tuner.tell(&values).map_err(|e| e.to_string())?;
                self.generation.clear();
                self.told.clear();
                if !self.tuner.is_done() {
                    return Ok(Next::Evaluate(self.ask()));
                }
            }
        }
        Ok(if self.is_done() {
            Next::Done
        } else {
            Next::Wait
        })
    }

    /// Whether the budget is spent and the base evaluated.
    pub fn is_done(&self) -> bool {
        self.tuner.is_done() && self.base.is_some()
    }

    /// Evaluations told, and the budget.
    pub fn evaluations(&self) -> (usize, usize) {
        (self.tuner.evaluations(), self.tuner.spec().budget)
    }

    /// The best candidate told so far.
    pub fn best(&self) -> Option<&Best> {
        self.tuner.best()
    }

    /// The best objective after each evaluation told.
    pub fn history(&self) -> &[Progress] {
        self.tuner.history()
    }

    /// The base scenario's objective, once evaluated.
    pub fn base_objective(&self) -> Option<f64> {
        self.base
    }

    /// The result, once done: the tuned scenario if it is better than the base.
    pub fn outcome(&self) -> Option<Outcome> {
        let before = self.base?;
        let best = self.best()?;
        Some(Outcome {
            before,
            after: best.objective,
            tuned: (best.objective < before).then(|| best.candidate.scenario.clone()),
        })
    }
}

/// How a finished tune came out.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The base scenario's objective.
    pub before: f64,
    /// The best candidate's.
    pub after: f64,
    /// The best candidate's scenario, if it is better than the base.
    pub tuned: Option<Scenario>,
}

/// An objective as text: µm for a score, or what a penalty means.
pub fn objective_text(v: f64) -> String {
    if v < COMPLETED_CAP {
        format!("{} µm", fields::format_sig(v * 1e6, 4))
    } else if v < 4.0 * COMPLETED_CAP {
        "diverged (penalty)".into()
    } else {
        "invalid (penalty)".into()
    }
}

/// Extend the best-so-far curve `curve` (`(evaluations, best)`) with `new` points of the
/// tuner's history, keeping only where the best changes: a step at each improvement, and
/// the last evaluation. The curve stays short however long the tune.
pub fn extend_curve(curve: &mut Vec<(f64, f64)>, new: &[Progress]) {
    for p in new {
        let n = p.evaluations as f64;
        match curve.last().copied() {
            None => curve.push((n, p.best)),
            Some((_, b)) if b == p.best => {
                // The same best: move the curve's end along.
                if curve.len() >= 2 && curve[curve.len() - 2].1 == b {
                    curve.pop();
                }
                curve.push((n, b));
            }
            Some((_, b)) => {
                curve.push((n, b));
                curve.push((n, p.best));
            }
        }
    }
}

/// Seconds left at the rate so far (`None` before the first evaluation).
pub fn eta_s(elapsed_ms: f64, done: usize, budget: usize) -> Option<f64> {
    (done > 0).then(|| elapsed_ms / 1000.0 / done as f64 * budget.saturating_sub(done) as f64)
}

/// The gains that differ between `before` and `after`: label, unit and both values in
/// display units.
pub fn gain_changes(before: &Scenario, after: &Scenario) -> Vec<(Field, f64, f64)> {
    free_fields(before)
        .into_iter()
        .map(|f| (f, f.display_value(before), f.display_value(after)))
        .filter(|(_, a, b)| a != b)
        .collect()
}

#[cfg(test)]
#[path = "tuning_tests.rs"]
mod tests;
