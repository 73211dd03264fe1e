//! The study file: a base scenario, the uncertain fields and their distributions, the sweeps,
//! the contours and controllers, the sample count and the seed. Versioned JSON, validated
//! like a scenario: the first problem found is named by its field.

use serde::{Deserialize, Serialize};

use crate::nurbs::ContourPreset;
use crate::ranges;
use crate::scenario::{ControllerKind, Scenario, ScenarioError};

/// The study format version this build writes and reads.
pub const VERSION: u32 = 1;
/// Most samples a study may draw.
pub const MAX_SAMPLES: u32 = 1_000_000;
/// Most runs (sweep points × samples × contours × controllers) a study may ask for.
pub const MAX_RUNS: u64 = 10_000_000;
/// Most values one sweep may take.
pub const MAX_SWEEP_VALUES: u32 = 1000;
/// Most uncertain fields and most sweeps.
pub const MAX_FIELDS: usize = 32;
/// Largest study file, bytes.
pub const MAX_JSON_LEN: usize = 512 * 1024;

/// A distribution of one uncertain field (of its factor on the base value when
/// [`Uncertain::relative`]). Every distribution is bounded: a sample lies in `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Dist {
    /// Uniform on `[lo, hi]`.
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Normal with `mean` and standard deviation `std`, truncated to `[lo, hi]` (drawn
    /// again until inside, at most 64 times, then clamped).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        std: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Log-uniform on `[lo, hi]`, `lo` > 0: uniform in the logarithm.
    LogUniform {
        /// Lower bound (> 0).
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

impl Dist {
    /// The bounds `(lo, hi)`.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Dist::Uniform { lo, hi }
            | Dist::Normal { lo, hi, .. }
            | Dist::LogUniform { lo, hi } => (lo, hi),
        }
    }
}

/// One uncertain scenario field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uncertain {
    /// The field's path, as in error messages and the range table (`plant.x.mass`).
    pub path: String,
    /// The distribution gives a factor on the base value (true) or the value itself.
    #[serde(default)]
    pub relative: bool,
    /// The distribution.
    pub dist: Dist,
}

/// The values a sweep takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SweepValues {
    /// These values, in this order.
    List {
        /// The values.
        values: Vec<f64>,
    },
    /// `n` values evenly spaced from `from` to `to` (both included).
    Linear {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of values (≥ 2).
        n: u32,
    },
    /// `n` values evenly spaced in the logarithm from `from` to `to` (both > 0, included).
    Log {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of values (≥ 2).
        n: u32,
    },
}

impl SweepValues {
    /// The values, in order.
    pub fn values(&self) -> Vec<f64> {
        match *self {
            SweepValues::List { ref values } => values.clone(),
            // The ends exactly as given; the values between them by the formula.
            SweepValues::Linear { from, to, n } => (0..n)
                .map(|k| match k {
                    0 => from,
                    k if k == n - 1 => to,
                    k => from + (to - from) * f64::from(k) / f64::from(n - 1),
                })
                .collect(),
            SweepValues::Log { from, to, n } => {
                let (a, b) = (libm::log(from), libm::log(to));
                (0..n)
                    .map(|k| match k {
                        0 => from,
                        k if k == n - 1 => to,
                        k => libm::exp(a + (b - a) * f64::from(k) / f64::from(n - 1)),
                    })
                    .collect()
            }
        }
    }

    fn len(&self) -> u64 {
        match self {
            SweepValues::List { values } => values.len() as u64,
            SweepValues::Linear { n, .. } | SweepValues::Log { n, .. } => u64::from(*n),
        }
    }
}

/// One swept scenario field: every run of the study is repeated at each of its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// The field's path.
    pub path: String,
    /// Its values.
    pub values: SweepValues,
}

/// A study: Monte-Carlo samples of the uncertain fields, at every point of the sweeps' grid,
/// on each contour with each controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Format version, [`VERSION`].
    pub version: u32,
    /// A label for humans.
    pub name: String,
    /// The scenario every run starts from (its contour and controller are replaced by each
    /// run's).
    pub base: Scenario,
    /// The uncertain fields, drawn in this order for every sample.
    #[serde(default)]
    pub vary: Vec<Uncertain>,
    /// The swept fields: the grid is their product, the first sweep the slowest.
    #[serde(default)]
    pub sweep: Vec<Sweep>,
    /// The contours run; none: the base scenario's own contour (which may be any).
    #[serde(default)]
    pub contours: Vec<ContourPreset>,
    /// The controllers run.
    pub controllers: Vec<ControllerKind>,
    /// Monte-Carlo samples per grid point (≥ 1).
    pub samples: u32,
    /// Seed of the samples: sample i is drawn from (seed, i) alone.
    pub seed: u64,
}

fn err(field: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError {
        field: field.into(),
        message: message.into(),
    }
}

/// `path` is a numeric field of every scenario (the range table's), or the error naming it.
fn known_path(field: &str, path: &str) -> Result<ranges::FieldRange, ScenarioError> {
    ranges::by_path(path).ok_or_else(|| {
        err(
            field,
            format!("unknown field path '{path}' (give a numeric field as in error messages, e.g. plant.x.mass)"),
        )
    })
}

fn finite(field: &str, name: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(err(field, format!("{name} {v} is not a finite number")))
    }
}

impl Study {
    /// Number of points of the sweeps' grid (1 without sweeps).
    pub fn points(&self) -> u64 {
        self.sweep
            .iter()
            .fold(1u64, |n, s| n.saturating_mul(s.values.len()))
    }

    /// Number of runs: points × samples × contours × controllers.
    pub fn runs(&self) -> u64 {
        self.points()
            .saturating_mul(u64::from(self.samples))
            .saturating_mul(self.contours.len().max(1) as u64)
            .saturating_mul(self.controllers.len() as u64)
    }

    /// Check every field; the first problem found is returned, naming its field.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.version != VERSION {
            return Err(err(
                "version",
                format!(
                    "unknown study version {} (this build reads version {VERSION})",
                    self.version
                ),
            ));
        }
        if self.name.len() > 200 {
            return Err(err("name", "longer than 200 characters"));
        }
        self.base
            .validate()
            .map_err(|e| err(format!("base.{}", e.field), e.message))?;
        if self.samples == 0 || self.samples > MAX_SAMPLES {
            return Err(err(
                "samples",
                format!("{} must be 1 to {MAX_SAMPLES}", self.samples),
            ));
        }
        for (name, n, all) in [
            ("contours", self.contours.len(), ContourPreset::ALL.len()),
            (
                "controllers",
                self.controllers.len(),
                ControllerKind::ALL.len(),
            ),
        ] {
            if n == 0 && name == "controllers" {
                return Err(err(name, "give at least one"));
            }
            if n > all {
                return Err(err(name, "one is given twice"));
            }
        }
        for (i, c) in self.contours.iter().enumerate() {
            if self.contours[..i].contains(c) {
                return Err(err(
                    format!("contours[{i}]"),
                    format!("{} is given twice", c.name()),
                ));
            }
        }
        for (i, c) in self.controllers.iter().enumerate() {
            if self.controllers[..i].contains(c) {
                return Err(err(
                    format!("controllers[{i}]"),
                    format!("{} is given twice", c.id()),
                ));
            }
        }
        if self.vary.len() > MAX_FIELDS || self.sweep.len() > MAX_FIELDS {
            return Err(err(
                "vary",
                format!("at most {MAX_FIELDS} fields each in vary and sweep"),
            ));
        }
        for (i, u) in self.vary.iter().enumerate() {
            self.check_uncertain(i, u)?;
        }
        for (i, s) in self.sweep.iter().enumerate() {
            self.check_sweep(i, s)?;
        }
        let runs = self.runs();
        if runs > MAX_RUNS {
            return Err(err(
                "samples",
                format!(
                    "{runs} runs (points × samples × contours × controllers) is over {MAX_RUNS}"
                ),
            ));
        }
        Ok(())
    }

    fn check_uncertain(&self, i: usize, u: &Uncertain) -> Result<(), ScenarioError> {
        let field = format!("vary[{i}]");
        let range = known_path(&format!("{field}.path"), &u.path)?;
        if self.vary[..i].iter().any(|o| o.path == u.path)
            || self.sweep.iter().any(|s| s.path == u.path)
        {
            return Err(err(
                format!("{field}.path"),
                format!("{} is varied twice", u.path),
            ));
        }
        let dist = format!("{field}.dist");
        let (lo, hi) = u.dist.bounds();
        finite(&dist, "lo", lo)?;
        finite(&dist, "hi", hi)?;
        if lo > hi {
            return Err(err(&dist, format!("lo {lo} is above hi {hi}")));
        }
        match u.dist {
            Dist::Normal { mean, std, .. } => {
                finite(&dist, "mean", mean)?;
                finite(&dist, "std", std)?;
                if std <= 0.0 {
                    return Err(err(&dist, format!("std {std} must be positive")));
                }
            }
            Dist::LogUniform { .. } if lo <= 0.0 => {
                return Err(err(
                    &dist,
                    format!("lo {lo} must be positive for a log-uniform"),
                ));
            }
            _ => {}
        }
        // Both ends must be valid values of the field (for a factor: times the base value).
        let base = self.base_value(&u.path)?;
        for end in [lo, hi] {
            let v = if u.relative { base * end } else { end };
            range
                .check(v)
                .map_err(|m| err(&dist, format!("{} at this bound: {m}", u.path)))?;
        }
        Ok(())
    }

    fn check_sweep(&self, i: usize, s: &Sweep) -> Result<(), ScenarioError> {
        let field = format!("sweep[{i}]");
        let range = known_path(&format!("{field}.path"), &s.path)?;
        if self.sweep[..i].iter().any(|o| o.path == s.path) {
            return Err(err(
                format!("{field}.path"),
                format!("{} is swept twice", s.path),
            ));
        }
        let vfield = format!("{field}.values");
        match s.values {
            SweepValues::List { ref values } => {
                if values.is_empty() || values.len() > MAX_SWEEP_VALUES as usize {
                    return Err(err(&vfield, format!("give 1 to {MAX_SWEEP_VALUES} values")));
                }
            }
            SweepValues::Linear { from, to, n } | SweepValues::Log { from, to, n } => {
                finite(&vfield, "from", from)?;
                finite(&vfield, "to", to)?;
                if !(2..=MAX_SWEEP_VALUES).contains(&n) {
                    return Err(err(
                        &vfield,
                        format!("n {n} must be 2 to {MAX_SWEEP_VALUES}"),
                    ));
                }
                if matches!(s.values, SweepValues::Log { .. }) && (from <= 0.0 || to <= 0.0) {
                    return Err(err(&vfield, "a log sweep needs from and to above 0"));
                }
            }
        }
        for v in s.values.values() {
            finite(&vfield, "value", v)?;
            range
                .check(v)
                .map_err(|m| err(&vfield, format!("{}: {m}", s.path)))?;
        }
        Ok(())
    }

    /// The base scenario's value of `path`.
    pub(crate) fn base_value(&self, path: &str) -> Result<f64, ScenarioError> {
        let json = serde_json::to_value(&self.base).unwrap_or_default();
        crate::tune::space::node(&json, path)
            .and_then(serde_json::Value::as_f64)
            .ok_or_else(|| err(path, "not a number in the base scenario"))
    }

    /// Parse and validate a JSON study.
    pub fn from_json(text: &str) -> Result<Self, ScenarioError> {
        if text.len() > MAX_JSON_LEN {
            return Err(err("(file)", format!("larger than {MAX_JSON_LEN} bytes")));
        }
        let de = &mut serde_json::Deserializer::from_str(text);
        let s: Study = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
            let path = e.path().to_string();
            err(
                if path == "." {
                    "(json)".to_string()
                } else {
                    path
                },
                e.inner().to_string(),
            )
        })?;
        de.end()
            .map_err(|e| err("(json)", format!("trailing characters: {e}")))?;
        s.validate()?;
        Ok(s)
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        // Plain data with finite floats always serialises.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}
