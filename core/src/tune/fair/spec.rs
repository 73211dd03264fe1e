//! The contenders of the fair comparison, what their tunes share, and the ablation.

use serde::{Deserialize, Serialize};

use crate::cmac::Association;
use crate::metrics::ScoringWindow;
use crate::nurbs::ContourPreset;
use crate::scenario::{ControllerKind, Scenario};
use crate::tune::objective::Objective;
use crate::tune::plants::PlantSet;
use crate::tune::space::FreeParam;
use crate::tune::spec::TuneSpec;
use crate::tune::TuneError;

/// The free gains of both CMAC controllers: r₁, c₁, η, Φ and the network's input scaling.
pub const CMAC_FREE: [&str; 6] = [
    "gains.cmac.r1",
    "gains.cmac.c1",
    "gains.cmac.eta",
    "gains.cmac.switching.phi",
    "gains.cmac.e_range",
    "gains.cmac.edot_range",
];

/// The free gains of PID + FF: the three feedback gains of each axis (the feed-forward
/// comes from the nominal model, as the CMAC controllers' b does).
pub const PID_FREE: [&str; 6] = [
    "gains.pid_x.kp",
    "gains.pid_x.ki",
    "gains.pid_x.kd",
    "gains.pid_y.kp",
    "gains.pid_y.ki",
    "gains.pid_y.kd",
];

/// A controller in the fair comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Contender {
    /// The conventional CMAC SMC (binary basis), tuned.
    CmacSmc,
    /// DFCMACSMC (Gaussian basis, the 5 × 5 neighbourhood), tuned.
    Dfcmacsmc,
    /// DFCMACSMC with the paper's association as written (eq. 12: one Gaussian-weighted
    /// cell per layer, the binary network's cells), tuned.
    DfcmacsmcActive,
    /// PID + FF, tuned.
    PidFf,
}

impl Contender {
    /// The tuned contenders, in table order.
    pub const ALL: [Contender; 4] = [
        Contender::CmacSmc,
        Contender::Dfcmacsmc,
        Contender::DfcmacsmcActive,
        Contender::PidFf,
    ];

    /// Identifier in JSON.
    pub fn id(self) -> &'static str {
        match self {
            Contender::CmacSmc => "cmac_smc",
            Contender::Dfcmacsmc => "dfcmacsmc",
            Contender::DfcmacsmcActive => "dfcmacsmc_active",
            Contender::PidFf => "pid_ff",
        }
    }

    /// Row label.
    pub fn label(self) -> &'static str {
        match self {
            Contender::CmacSmc => "CMAC SMC",
            Contender::Dfcmacsmc => "DFCMACSMC",
            Contender::DfcmacsmcActive => "DFCMACSMC, association as written",
            Contender::PidFf => "PID+FF",
        }
    }

    /// The controller it runs.
    pub fn controller(self) -> ControllerKind {
        match self {
            Contender::CmacSmc => ControllerKind::CmacSmc,
            Contender::Dfcmacsmc | Contender::DfcmacsmcActive => ControllerKind::Dfcmacsmc,
            Contender::PidFf => ControllerKind::PidFf,
        }
    }

    /// The paths it is tuned over.
    pub fn free_paths(self) -> &'static [&'static str] {
        match self {
            Contender::CmacSmc | Contender::Dfcmacsmc | Contender::DfcmacsmcActive => &CMAC_FREE,
            Contender::PidFf => &PID_FREE,
        }
    }

    /// `base` running this contender (the CMAC contenders with their association).
    pub fn scenario(self, base: &Scenario) -> Scenario {
        let mut s = base.clone().with_controller(self.controller());
        s.gains.cmac.layout.association = match self {
            Contender::DfcmacsmcActive => Association::Active,
            _ => Association::Neighbourhood,
        };
        s
    }
}

/// What every contender's tune shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FairSpec {
    /// Evaluations per contender.
    pub budget: usize,
    /// The optimiser's seed (the same for every contender).
    pub seed: u64,
    /// The contours tuned on; the others are held out.
    pub train: Vec<ContourPreset>,
    /// The plants tuned on.
    pub plants: PlantSet,
    /// What is minimised.
    pub objective: Objective,
    /// Which samples are scored.
    pub window: ScoringWindow,
    /// The optimiser's initial step in the unit box (every contender's). The default 0.1 is
    /// a fifth of a decade on the suggested two-decade boxes: a local refinement of the
    /// start; at 0.25 most first candidates of the CMAC controllers diverge.
    #[serde(default = "default_sigma0")]
    pub sigma0: f64,
}

fn default_sigma0() -> f64 {
    0.1
}

impl Default for FairSpec {
    /// 200 evaluations, seed 0, trained on the circle and the heart, nominal plant, mean
    /// ATE, every sample scored, σ₀ = 0.1.
    fn default() -> Self {
        FairSpec {
            budget: 200,
            seed: 0,
            train: vec![ContourPreset::Circle, ContourPreset::Heart],
            plants: PlantSet::Nominal,
            objective: Objective::default(),
            window: ScoringWindow::default(),
            sigma0: default_sigma0(),
        }
    }
}

impl FairSpec {
    /// The tune of `contender` from `base`. Each free field is searched on
    /// [`FreeParam::suggested`]'s bounds for `base` (a decade either side of its value, on a
    /// log scale), which depend only on `base`: the two CMAC contenders get the same box.
    pub fn tune_spec(&self, contender: Contender, base: &Scenario) -> Result<TuneSpec, TuneError> {
        let start = contender.scenario(base);
        let free = contender
            .free_paths()
            .iter()
            .map(|p| FreeParam::suggested(p, &start))
            .collect::<Result<Vec<_>, _>>()?;
        let mut spec = TuneSpec::new(start, free);
        spec.budget = self.budget;
        spec.seed = self.seed;
        spec.contours = self.train.clone();
        spec.plants = self.plants;
        spec.objective = self.objective;
        spec.window = self.window;
        spec.sigma0 = self.sigma0;
        Ok(spec)
    }

    /// Whether `contour` was held out of training.
    pub fn held_out(&self, contour: ContourPreset) -> bool {
        !self.train.contains(&contour)
    }
}

/// The ablation: the conventional CMAC controller with the tuned DFCMACSMC's gains and its
/// r₁ multiplied by `gain_ratio` (DFCMACSMC's mean Σξ² over the binary network's), so the
/// two networks adapt with the same effective gain and differ only in their basis.
pub fn ablation(tuned_dfcmacsmc: &Scenario, gain_ratio: f64) -> Scenario {
    let mut s = tuned_dfcmacsmc
        .clone()
        .with_controller(ControllerKind::CmacSmc);
    s.gains.cmac.r1 *= gain_ratio;
    s
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use crate::presets;
    use crate::tune::fair::spec::*;

    #[test]
    fn both_cmac_contenders_get_the_same_box_and_start() {
        let base = presets::reproduction();
        let fair = FairSpec::default();
        let a = fair.tune_spec(Contender::CmacSmc, &base).unwrap();
        let b = fair.tune_spec(Contender::Dfcmacsmc, &base).unwrap();
        let c = fair.tune_spec(Contender::DfcmacsmcActive, &base).unwrap();
        assert_eq!(a.free, b.free);
        assert_eq!(a.free, c.free);
        assert_eq!(a.base.gains, b.base.gains);
        let mut written = c.base.gains;
        assert_eq!(written.cmac.layout.association, Association::Active);
        written.cmac.layout.association = Association::Neighbourhood;
        assert_eq!(written, b.base.gains);
        assert_eq!(a.budget, b.budget);
        assert_eq!(a.seed, b.seed);
        assert_eq!(a.base.controller, ControllerKind::CmacSmc);
        assert_eq!(b.base.controller, ControllerKind::Dfcmacsmc);
        let p = fair.tune_spec(Contender::PidFf, &base).unwrap();
        assert_eq!(p.free.len(), a.free.len());
        for spec in [a, b, p] {
            spec.search_space().unwrap();
        }
    }

    #[test]
    fn held_out_contours_are_the_untrained_ones() {
        let fair = FairSpec::default();
        assert!(!fair.held_out(ContourPreset::Circle));
        assert!(fair.held_out(ContourPreset::Star));
    }

    #[test]
    fn ablation_scales_only_r1_and_the_controller() {
        let dfc = presets::reproduction();
        let abl = ablation(&dfc, 1.5);
        assert_eq!(abl.controller, ControllerKind::CmacSmc);
        assert_eq!(abl.gains.cmac.r1, dfc.gains.cmac.r1 * 1.5);
        let mut back = abl.clone();
        back.gains.cmac.r1 = dfc.gains.cmac.r1;
        back.controller = dfc.controller;
        assert_eq!(back, dfc);
    }
}
