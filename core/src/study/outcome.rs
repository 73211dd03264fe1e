//! One run of a study and what it gave (a line of a results file), and the statistics of
//! many: per grid point, contour and controller, the mean, median, 95th percentile and worst
//! of every index.

use serde::{Deserialize, Serialize};

use crate::health::Health;
use crate::metrics::Metrics;
use crate::nurbs::ContourPreset;
use crate::scenario::ControllerKind;
use crate::sim;

use super::plan::RunId;
use super::spec::Study;

/// The indices of one run in the paper's units (µm, A, A/s), as study results and the JSON
/// of `xytune sim` and `reproduce` give them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Indices {
    /// ATE, µm.
    pub ate_um: f64,
    /// TESD, µm.
    pub tesd_um: f64,
    /// Largest tracking error, µm.
    pub max_um: f64,
    /// RMS tracking error, µm.
    pub rms_um: f64,
    /// Mean contour error, µm.
    pub contour_mean_um: f64,
    /// Largest contour error, µm.
    pub contour_max_um: f64,
    /// RMS current, A.
    pub effort_a: f64,
    /// Total variation of the commands per second, A/s.
    pub chattering_a_per_s: f64,
}

/// The indices' names, in [`Indices::values`] order.
pub const INDEX_NAMES: [&str; 8] = [
    "ate_um",
    "tesd_um",
    "max_um",
    "rms_um",
    "contour_mean_um",
    "contour_max_um",
    "effort_a",
    "chattering_a_per_s",
];

impl Indices {
    /// Of `m`.
    pub fn of(m: &Metrics) -> Self {
        Indices {
            ate_um: m.ate * 1e6,
            tesd_um: m.tesd * 1e6,
            max_um: m.max * 1e6,
            rms_um: m.rms * 1e6,
            contour_mean_um: m.contour_mean * 1e6,
            contour_max_um: m.contour_max * 1e6,
            effort_a: m.effort,
            chattering_a_per_s: m.chattering,
        }
    }

    /// The values, in [`INDEX_NAMES`] order.
    pub fn values(&self) -> [f64; 8] {
        [
            self.ate_um,
            self.tesd_um,
            self.max_um,
            self.rms_um,
            self.contour_mean_um,
            self.contour_max_um,
            self.effort_a,
            self.chattering_a_per_s,
        ]
    }
}

/// What one run of a study gave: a line of a results file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outcome {
    /// The run's index.
    pub run: u64,
    /// Its grid point.
    pub point: u64,
    /// Its sample.
    pub sample: u32,
    /// Its contour (`None`: the base scenario's own).
    pub contour: Option<ContourPreset>,
    /// Its controller.
    pub controller: ControllerKind,
    /// The values the swept and varied fields took, (path, value).
    pub values: Vec<(String, f64)>,
    /// The indices, when the run could be made.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub indices: Option<Indices>,
    /// Its health state (`ok`, `diverged`, …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub health: Option<String>,
    /// Why the run could not be made (an invalid sampled scenario).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl Study {
    /// Make run `id`: build its scenario, simulate it, score it in the scenario's window.
    pub fn run(&self, id: &RunId) -> Outcome {
        let mut out = Outcome {
            run: id.index,
            point: id.point,
            sample: id.sample,
            contour: id.contour,
            controller: id.controller,
            values: Vec::new(),
            indices: None,
            health: None,
            error: None,
        };
        let made = self.scenario_of(id).and_then(|(s, values)| {
            out.values = values;
            let curve = s
                .contour
                .build()
                .map_err(|e| crate::scenario::ScenarioError {
                    field: "contour".into(),
                    message: e.to_string(),
                })?;
            let trace = sim::run(&s)?;
            let m = Metrics::of_window(&trace, &curve, s.scoring_window()?);
            let h = Health::of(&s, &trace)?;
            Ok((m, h))
        });
        match made {
            Ok((m, h)) => {
                out.indices = Some(Indices::of(&m));
                out.health = Some(h.state.id().to_string());
            }
            Err(e) => out.error = Some(e.to_string()),
        }
        out
    }
}

/// Mean, median, 95th percentile and worst (largest) of one index over a group's runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// Median (the 50th percentile, as [`percentile`]).
    pub median: f64,
    /// 95th percentile (as [`percentile`]).
    pub p95: f64,
    /// Largest.
    pub worst: f64,
}

/// The `q`-quantile of `sorted` (ascending, not empty) by linear interpolation between the
/// order statistics at (n − 1)·q (Hyndman and Fan's type 7, as numpy's default).
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

impl Stats {
    /// Of `values` (not empty).
    pub fn of(values: &[f64]) -> Stats {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Stats {
            mean: values.iter().sum::<f64>() / values.len() as f64,
            median: percentile(&v, 0.5),
            p95: percentile(&v, 0.95),
            worst: v[v.len() - 1],
        }
    }
}

/// The statistics of one grid point, contour and controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Group {
    /// The grid point.
    pub point: u64,
    /// The sweeps' values there.
    pub at: Vec<(String, f64)>,
    /// The contour (`None`: the base scenario's own).
    pub contour: Option<ContourPreset>,
    /// The controller.
    pub controller: ControllerKind,
    /// Runs that gave indices.
    pub runs: usize,
    /// Runs that could not be made.
    pub failed: usize,
    /// Runs whose health was not `ok`, by state, in name order.
    pub unhealthy: Vec<(String, usize)>,
    /// Each index's statistics, in [`INDEX_NAMES`] order (with its name).
    pub indices: Vec<(String, Stats)>,
    /// The run of the largest ATE.
    pub worst_run: Option<u64>,
}

/// A study's summary: one [`Group`] per grid point, contour and controller that has runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The study's name.
    pub study: String,
    /// Distinct runs summarised.
    pub runs: usize,
    /// Runs the study has.
    pub of: u64,
    /// The groups, in run order (grid point, then contour, then controller as the study
    /// lists them).
    pub groups: Vec<Group>,
}

impl Summary {
    /// The summary of `outcomes` (any order, duplicates of a run counted once: the copy that
    /// comes first in run order).
    pub fn of(study: &Study, outcomes: &[Outcome]) -> Summary {
        let mut sorted: Vec<&Outcome> = outcomes.iter().collect();
        sorted.sort_by_key(|o| o.run);
        sorted.dedup_by_key(|o| o.run);
        let runs = sorted.len();
        let mut groups = Vec::new();
        let contours: Vec<Option<ContourPreset>> = if study.contours.is_empty() {
            vec![None]
        } else {
            study.contours.iter().copied().map(Some).collect()
        };
        for point in 0..study.points() {
            for &contour in &contours {
                for &controller in &study.controllers {
                    let mine: Vec<&&Outcome> = sorted
                        .iter()
                        .filter(|o| {
                            o.point == point && o.contour == contour && o.controller == controller
                        })
                        .collect();
                    if mine.is_empty() {
                        continue;
                    }
                    groups.push(group(study, point, contour, controller, &mine));
                }
            }
        }
        Summary {
            study: study.name.clone(),
            runs,
            of: study.runs(),
            groups,
        }
    }
}

fn group(
    study: &Study,
    point: u64,
    contour: Option<ContourPreset>,
    controller: ControllerKind,
    runs: &[&&Outcome],
) -> Group {
    let made: Vec<(u64, Indices)> = runs
        .iter()
        .filter_map(|o| o.indices.map(|i| (o.run, i)))
        .collect();
    let mut unhealthy: Vec<(String, usize)> = Vec::new();
    for o in runs {
        if let Some(h) = o.health.as_deref().filter(|h| *h != "ok") {
            match unhealthy.iter_mut().find(|(s, _)| s == h) {
                Some(e) => e.1 += 1,
                None => unhealthy.push((h.to_string(), 1)),
            }
        }
    }
    unhealthy.sort();
    let indices = if made.is_empty() {
        Vec::new()
    } else {
        INDEX_NAMES
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let v: Vec<f64> = made.iter().map(|(_, i)| i.values()[k]).collect();
                (name.to_string(), Stats::of(&v))
            })
            .collect()
    };
    // The first of the largest, in run order.
    let worst_run = made
        .iter()
        .fold(None::<(u64, f64)>, |w, &(r, i)| match w {
            Some((_, a)) if a >= i.ate_um => w,
            _ => Some((r, i.ate_um)),
        })
        .map(|w| w.0);
    Group {
        point,
        at: study.point_values(point),
        contour,
        controller,
        runs: made.len(),
        failed: runs.len() - made.len(),
        unhealthy,
        indices,
        worst_run,
    }
}
