//! A study's runs: the index of a run names its grid point, sample, contour and controller;
//! its scenario is a pure function of the study and that index, so any shard, any thread,
//! any machine builds the same one.

use serde_json::Value;

use crate::noise::NoiseSource;
use crate::nurbs::ContourPreset;
use crate::scenario::{ControllerKind, Scenario, ScenarioError};

use super::spec::{Dist, Study};

/// Where run `index` sits in the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunId {
    /// The run's index, 0 to [`Study::runs`] − 1.
    pub index: u64,
    /// The point of the sweeps' grid.
    pub point: u64,
    /// The Monte-Carlo sample.
    pub sample: u32,
    /// The contour: a preset, or `None` for the base scenario's own (a study that lists no
    /// contours).
    pub contour: Option<ContourPreset>,
    /// The controller.
    pub controller: ControllerKind,
}

/// Stream of the samples' random numbers (apart from the scenarios' own noise streams).
const SAMPLE_STREAM: u64 = 0x5757_4459;

impl Study {
    /// The run of `index` (< [`Study::runs`]): the controller varies fastest, then the
    /// contour, the sample, and the grid point slowest.
    pub fn run_id(&self, index: u64) -> RunId {
        let k = self.controllers.len() as u64;
        let c = self.contours.len().max(1) as u64;
        let n = u64::from(self.samples);
        RunId {
            index,
            controller: self.controllers[(index % k) as usize],
            contour: self.contours.get(((index / k) % c) as usize).copied(),
            sample: ((index / (k * c)) % n) as u32,
            point: index / (k * c * n),
        }
    }

    /// The sweeps' values at grid point `point`, as (path, value).
    pub fn point_values(&self, point: u64) -> Vec<(String, f64)> {
        let mut rest = point;
        let mut out: Vec<(String, f64)> = self
            .sweep
            .iter()
            .rev()
            .map(|s| {
                let v = s.values.values();
                let n = v.len() as u64;
                let at = v[(rest % n) as usize];
                rest /= n;
                (s.path.clone(), at)
            })
            .collect();
        out.reverse();
        out
    }

    /// The uncertain fields' draws of sample `sample`: the factor or the value, as the
    /// distribution gives it, from (seed, sample) alone.
    pub fn sample_draws(&self, sample: u32) -> Vec<f64> {
        let mut rng =
            NoiseSource::new(self.seed ^ SAMPLE_STREAM, u64::from(sample).wrapping_add(1));
        self.vary.iter().map(|u| draw(&u.dist, &mut rng)).collect()
    }

    /// The scenario of run `id` and the values its varied and swept fields took (path,
    /// value), or why it is not a valid scenario (a sample can break a cross-field rule,
    /// static friction below Coulomb friction, say: that run is reported, not hidden).
    pub fn scenario_of(&self, id: &RunId) -> Result<(Scenario, Vec<(String, f64)>), ScenarioError> {
        let on = match id.contour {
            Some(p) => self.base.clone().with_contour(p),
            None => self.base.clone(),
        };
        let base = on.with_controller(id.controller);
        let mut json = serde_json::to_value(&base).unwrap_or_default();
        let mut values = self.point_values(id.point);
        for (path, v) in &values {
            set(&mut json, path, *v)?;
        }
        for (u, d) in self.vary.iter().zip(self.sample_draws(id.sample)) {
            let v = if u.relative {
                let at = crate::tune::space::node(&json, &u.path)
                    .and_then(Value::as_f64)
                    .ok_or_else(|| not_in(&u.path))?;
                at * d
            } else {
                d
            };
            set(&mut json, &u.path, v)?;
            values.push((u.path.clone(), v));
        }
        let s: Scenario = serde_json::from_value(json).map_err(|e| ScenarioError {
            field: "(sample)".into(),
            message: e.to_string(),
        })?;
        s.validate()?;
        Ok((s, values))
    }
}

fn not_in(path: &str) -> ScenarioError {
    ScenarioError {
        field: path.into(),
        message: "not a number in the scenario".into(),
    }
}

fn set(json: &mut Value, path: &str, v: f64) -> Result<(), ScenarioError> {
    let slot = crate::tune::space::node_mut(json, path).ok_or_else(|| not_in(path))?;
    let integer = crate::ranges::by_path(path).is_some_and(|r| r.integer);
    *slot = if integer && v >= 0.0 {
        Value::from(v.round() as u64)
    } else {
        serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| ScenarioError {
                field: path.into(),
                message: format!("{v} is not a finite number"),
            })?
    };
    Ok(())
}

/// One draw of `d`.
fn draw(d: &Dist, rng: &mut NoiseSource) -> f64 {
    match *d {
        Dist::Uniform { lo, hi } => lo + (hi - lo) * rng.uniform(),
        Dist::LogUniform { lo, hi } => {
            let (a, b) = (libm::log(lo), libm::log(hi));
            libm::exp(a + (b - a) * rng.uniform()).clamp(lo, hi)
        }
        Dist::Normal { mean, std, lo, hi } => {
            for _ in 0..64 {
                let v = mean + std * rng.gaussian();
                if (lo..=hi).contains(&v) {
                    return v;
                }
            }
            (mean).clamp(lo, hi)
        }
    }
}
