//! A tune's full description: [`TuneSpec`].

use serde::{Deserialize, Serialize};

use super::error::TuneError;
use super::objective::{Objective, StopRule};
use super::plants::PlantSet;
use super::space::{FreeParam, SearchSpace};
use crate::metrics::ScoringWindow;
use crate::nurbs::ContourPreset;
use crate::scenario::Scenario;

/// Everything a tune needs; with its seed it determines the result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneSpec {
    /// The scenario to start from (its free fields' values are the initial mean).
    pub base: Scenario,
    /// The free fields.
    pub free: Vec<FreeParam>,
    /// The contours each candidate runs on; empty: the base scenario's own contour.
    #[serde(default)]
    pub contours: Vec<ContourPreset>,
    /// The plants each candidate runs on.
    #[serde(default)]
    pub plants: PlantSet,
    /// What is minimised.
    #[serde(default)]
    pub objective: Objective,
    /// When a run is stopped as diverged.
    #[serde(default)]
    pub stop: StopRule,
    /// Which samples the indices score (the product's `--skip` rule; default: all).
    #[serde(default)]
    pub window: ScoringWindow,
    /// Evaluations (candidates) in all.
    pub budget: usize,
    /// The optimiser's seed.
    #[serde(default)]
    pub seed: u64,
    /// Initial step size in the unit box (default 0.25).
    #[serde(default = "default_sigma0")]
    pub sigma0: f64,
    /// Candidates per generation (default λ = 4 + ⌊3 ln n⌋).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<usize>,
}

fn default_sigma0() -> f64 {
    0.25
}

impl TuneSpec {
    /// A spec with the defaults: the base's own contour, nominal plant, ATE averaged,
    /// 1 mm / 200-period stop rule, all samples scored, 200 evaluations, seed 0, σ₀ 0.25.
    pub fn new(base: Scenario, free: Vec<FreeParam>) -> Self {
        TuneSpec {
            base,
            free,
            contours: Vec::new(),
            plants: PlantSet::Nominal,
            objective: Objective::default(),
            stop: StopRule::default(),
            window: ScoringWindow::default(),
            budget: 200,
            seed: 0,
            sigma0: default_sigma0(),
            population: None,
        }
    }

    /// Check the spec and resolve its search space.
    pub fn search_space(&self) -> Result<SearchSpace, TuneError> {
        self.base.validate().map_err(TuneError::InvalidBase)?;
        if self.budget == 0 {
            return Err(TuneError::ZeroBudget);
        }
        let setting = |field, message: String| Err(TuneError::Setting { field, message });
        if !(self.sigma0 > 0.0 && self.sigma0 <= 1.0) {
            return setting("sigma0", format!("{} must be in (0, 1]", self.sigma0));
        }
        if matches!(self.population, Some(p) if p < 2) {
            return setting("population", "must be at least 2".into());
        }
        let o = &self.objective;
        for (field, w) in [
            ("objective.effort_weight", o.effort_weight),
            ("objective.chattering_weight", o.chattering_weight),
        ] {
            if !(w.is_finite() && w >= 0.0) {
                return setting(field, format!("{w} must be a finite number ≥ 0"));
            }
        }
        if !(self.stop.contour_limit.is_finite() && self.stop.contour_limit > 0.0) {
            return setting(
                "stop.contour_limit",
                format!("{} m must be positive", self.stop.contour_limit),
            );
        }
        if self.stop.saturation_cycles == 0 {
            return setting("stop.saturation_cycles", "must be at least 1".into());
        }
        if !(self.window.skip.is_finite() && self.window.skip >= 0.0) {
            return setting(
                "window.skip",
                format!("{} s must be finite and ≥ 0", self.window.skip),
            );
        }
        SearchSpace::new(&self.free, &self.base)
    }
}
