//! The search space: free scenario fields named by their dotted path (as in
//! [`crate::ranges`] and the validator's messages), each searched on a linear or a
//! logarithmic scale between two bounds, mapped from the optimiser's unit box [0, 1]ⁿ.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::error::TuneError;
use crate::ranges::{self, FieldRange};
use crate::scenario::Scenario;

/// How a free field is searched between its bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// value = min + u·(max − min).
    Linear,
    /// value = min·(max/min)^u; needs 0 < min.
    Log,
}

/// A free scenario field. Without `min` / `max` the bound is the field's valid range in
/// [`crate::ranges`]; given, it must lie inside that range (it narrows it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FreeParam {
    /// Dotted path, e.g. `gains.cmac.c1`, `plant.x.mass`, `disturbance.step_force.x`.
    pub path: String,
    /// Linear or logarithmic search.
    pub scale: Scale,
    /// Lower bound (SI), default the valid range's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Upper bound (SI), default the valid range's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
}

impl FreeParam {
    /// `path` searched on `scale` over its whole valid range.
    pub fn new(path: &str, scale: Scale) -> Self {
        FreeParam {
            path: path.into(),
            scale,
            min: None,
            max: None,
        }
    }

    /// `path` searched on `scale` over `[min, max]`.
    pub fn bounded(path: &str, scale: Scale, min: f64, max: f64) -> Self {
        FreeParam {
            path: path.into(),
            scale,
            min: Some(min),
            max: Some(max),
        }
    }

    /// A practical default for `path` in `scenario`: when the field's current value v is
    /// positive and its valid range has no negative values, a log search over a decade on
    /// each side, [v/10, 10·v], cut to the valid range; otherwise a linear search over the
    /// whole valid range. (Most gains' valid ranges span ten decades or more: searched
    /// whole, nearly every candidate is absurd.)
    pub fn suggested(path: &str, scenario: &Scenario) -> Result<Self, TuneError> {
        let range = table_entry(path, scenario)?;
        let v = current_value(path, &scenario_json(scenario))?;
        if v > 0.0 && range.min.value >= 0.0 && !range.integer {
            let lo = (v / 10.0).max(range.min.value);
            let hi = (v * 10.0).min(range.max.value);
            Ok(FreeParam::bounded(path, Scale::Log, lo, hi))
        } else {
            Ok(FreeParam::new(path, Scale::Linear))
        }
    }
}

/// A free field with its bounds resolved against a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dimension {
    /// Dotted path.
    pub path: String,
    /// Linear or logarithmic.
    pub scale: Scale,
    /// Lower bound (SI).
    pub min: f64,
    /// Upper bound (SI).
    pub max: f64,
    /// Whether the field holds a whole number (values are rounded).
    pub integer: bool,
    /// The field's value in the base scenario.
    pub initial: f64,
}

impl Dimension {
    /// The field value at `u` ∈ [0, 1] (clamped), rounded for a whole-number field.
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let v = match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            // The ends exactly, not through exp(log(·)).
            Scale::Log if u == 0.0 => self.min,
            Scale::Log if u == 1.0 => self.max,
            Scale::Log => {
                let (a, b) = (libm::log(self.min), libm::log(self.max));
                libm::exp(a + u * (b - a))
            }
        };
        let v = v.clamp(self.min, self.max);
        if self.integer {
            libm::round(v)
        } else {
            v
        }
    }

    /// The unit coordinate of `value` (clamped to the bounds): the inverse of
    /// [`value`](Self::value) up to rounding.
    pub fn unit(&self, value: f64) -> f64 {
        let v = value.clamp(self.min, self.max);
        let u = match self.scale {
            Scale::Linear => (v - self.min) / (self.max - self.min),
            Scale::Log => {
                let (a, b) = (libm::log(self.min), libm::log(self.max));
                (libm::log(v) - a) / (b - a)
            }
        };
        u.clamp(0.0, 1.0)
    }
}

/// The free fields of a tune, resolved against its base scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpace {
    dims: Vec<Dimension>,
    base: Value,
}

impl SearchSpace {
    /// Resolve `free` against `base`: every path must name a numeric field of the
    /// scenario with an entry in [`crate::ranges`], each at most once, with a non-empty
    /// range inside the valid one (and above 0 for a log scale).
    pub fn new(free: &[FreeParam], base: &Scenario) -> Result<Self, TuneError> {
        if free.is_empty() {
            return Err(TuneError::NoFreeParams);
        }
        let json = scenario_json(base);
        let mut dims: Vec<Dimension> = Vec::with_capacity(free.len());
        for p in free {
            if dims.iter().any(|d| d.path == p.path) {
                return Err(TuneError::DuplicatePath(p.path.clone()));
            }
            dims.push(resolve(p, base, &json)?);
        }
        Ok(SearchSpace { dims, base: json })
    }

    /// The resolved fields, in the order given.
    pub fn dimensions(&self) -> &[Dimension] {
        &self.dims
    }

    /// Number of free fields.
    pub fn len(&self) -> usize {
        self.dims.len()
    }

    /// Whether there is no free field (never, once built).
    pub fn is_empty(&self) -> bool {
        self.dims.is_empty()
    }

    /// The base scenario's point in the unit box.
    pub fn initial_unit(&self) -> Vec<f64> {
        self.dims.iter().map(|d| d.unit(d.initial)).collect()
    }

    /// The base scenario's values, each clamped to its bounds (exactly: not through the
    /// unit box, whose log mapping can round).
    pub fn initial_values(&self) -> Vec<f64> {
        self.dims
            .iter()
            .map(|d| {
                let v = d.initial.clamp(d.min, d.max);
                if d.integer {
                    libm::round(v)
                } else {
                    v
                }
            })
            .collect()
    }

    /// The field values at `unit` (each coordinate clamped to [0, 1]).
    pub fn values(&self, unit: &[f64]) -> Vec<f64> {
        self.dims
            .iter()
            .zip(unit)
            .map(|(d, u)| d.value(*u))
            .collect()
    }

    /// The base scenario with the free fields set to `values` (through its JSON form, not
    /// validated: [`super::evaluate`] validates).
    pub fn scenario_with(&self, values: &[f64]) -> Result<Scenario, TuneError> {
        let mut json = self.base.clone();
        for (d, v) in self.dims.iter().zip(values) {
            let slot = node_mut(&mut json, &d.path)
                .ok_or_else(|| TuneError::NotInScenario(d.path.clone()))?;
            *slot = if d.integer && *v >= 0.0 {
                Value::from(*v as u64)
            } else {
                serde_json::Number::from_f64(*v)
                    .map(Value::Number)
                    .ok_or_else(|| TuneError::Field {
                        path: d.path.clone(),
                        message: format!("{v} is not a finite number"),
                    })?
            };
        }
        serde_json::from_value(json).map_err(|e| TuneError::Field {
            path: self
                .dims
                .iter()
                .map(|d| d.path.as_str())
                .collect::<Vec<_>>()
                .join(","),
            message: e.to_string(),
        })
    }
}

fn scenario_json(s: &Scenario) -> Value {
    // Plain data with finite floats always serialises.
    serde_json::to_value(s).unwrap_or(Value::Null)
}

/// The table entry of `path`; the error says whether the path is unknown, names a
/// non-numeric field, or a field this scenario does not have (another variant).
fn table_entry(path: &str, scenario: &Scenario) -> Result<FieldRange, TuneError> {
    match ranges::by_path(path) {
        Some(r) => Ok(r),
        None => match node(&scenario_json(scenario), path) {
            Some(v) if !v.is_number() => Err(TuneError::NotNumeric(path.into())),
            Some(_) => Err(TuneError::NotTunable(path.into())),
            None => Err(TuneError::UnknownPath(path.into())),
        },
    }
}

fn current_value(path: &str, json: &Value) -> Result<f64, TuneError> {
    let v = node(json, path).ok_or_else(|| TuneError::NotInScenario(path.into()))?;
    v.as_f64().ok_or_else(|| TuneError::NotNumeric(path.into()))
}

fn resolve(p: &FreeParam, base: &Scenario, json: &Value) -> Result<Dimension, TuneError> {
    let range = table_entry(&p.path, base)?;
    let initial = current_value(&p.path, json)?;
    let field = |message: String| TuneError::Field {
        path: p.path.clone(),
        message,
    };
    for (name, b) in [("min", p.min), ("max", p.max)] {
        if let Some(v) = b {
            if !v.is_finite() {
                return Err(field(format!("{name} {v} is not a finite number")));
            }
            if !(range.contains(v) || v == range.min.value || v == range.max.value) {
                return Err(field(format!(
                    "{name} {v} is outside the valid range: {}",
                    range.check(v).err().unwrap_or_default()
                )));
            }
        }
    }
    let min = p.min.unwrap_or(range.min.value);
    let max = p.max.unwrap_or(range.max.value);
    if !min.is_finite() || !max.is_finite() {
        return Err(field(format!(
            "the valid range [{min}, {max}] is unbounded: give min and max"
        )));
    }
    if min > max {
        return Err(TuneError::InvertedRange {
            path: p.path.clone(),
            min,
            max,
        });
    }
    if min == max {
        return Err(TuneError::EmptyRange {
            path: p.path.clone(),
            value: min,
        });
    }
    if p.scale == Scale::Log && min <= 0.0 {
        return Err(TuneError::LogTouchesZero {
            path: p.path.clone(),
            min,
        });
    }
    Ok(Dimension {
        path: p.path.clone(),
        scale: p.scale,
        min,
        max,
        integer: range.integer,
        initial,
    })
}

/// The JSON node at a dotted path; `.x` / `.y` index a two-element array (as
/// `disturbance.step_force.x` names `step_force[0]`).
pub(crate) fn node<'a>(root: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(root, |v, key| match v {
        Value::Object(m) => m.get(key),
        Value::Array(a) => a.get(axis_index(key)?),
        _ => None,
    })
}

pub(crate) fn node_mut<'a>(root: &'a mut Value, path: &str) -> Option<&'a mut Value> {
    path.split('.').try_fold(root, |v, key| match v {
        Value::Object(m) => m.get_mut(key),
        Value::Array(a) => a.get_mut(axis_index(key)?),
        _ => None,
    })
}

fn axis_index(key: &str) -> Option<usize> {
    match key {
        "x" => Some(0),
        "y" => Some(1),
        _ => key.parse().ok(),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use crate::control::Switching;
    use crate::presets;
    use crate::tune::space::*;

    fn space(free: &[FreeParam]) -> Result<SearchSpace, TuneError> {
        SearchSpace::new(free, &presets::reproduction())
    }

    #[test]
    fn path_errors_name_the_path() {
        let base = presets::reproduction();
        let cases: [(FreeParam, &str); 8] = [
            (
                FreeParam::new("gains.cmac.nonesuch", Scale::Linear),
                "unknown",
            ),
            (FreeParam::new("controller", Scale::Linear), "not a number"),
            (FreeParam::new("gains.cmac", Scale::Linear), "not a number"),
            (FreeParam::new("version", Scale::Linear), "no valid range"),
            (
                FreeParam::bounded("gains.cmac.c1", Scale::Linear, 5.0, 5.0),
                "empty",
            ),
            (
                FreeParam::bounded("gains.cmac.c1", Scale::Linear, 9.0, 5.0),
                "inverted",
            ),
            (
                FreeParam::bounded("gains.cmac.c1", Scale::Log, 0.0, 5.0),
                "log",
            ),
            (
                FreeParam::bounded("gains.cmac.c1", Scale::Linear, -1.0, 5.0),
                "outside",
            ),
        ];
        for (p, words) in cases {
            let e = SearchSpace::new(std::slice::from_ref(&p), &base).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(&p.path), "{msg}");
            assert!(msg.contains(words), "{msg} lacks {words:?}");
        }
        // Log over the whole valid range of a field whose range starts at 0.
        let e = space(&[FreeParam::new("gains.cmac.r1", Scale::Log)]).unwrap_err();
        assert!(matches!(e, TuneError::LogTouchesZero { .. }), "{e}");
        // phi exists only with a boundary layer.
        let mut sign = base.clone();
        sign.gains.cmac.switching = Switching::Sign;
        let e = SearchSpace::new(
            &[FreeParam::new("gains.cmac.switching.phi", Scale::Linear)],
            &sign,
        )
        .unwrap_err();
        assert!(matches!(e, TuneError::NotInScenario(_)), "{e}");
        let p = FreeParam::new("gains.cmac.c1", Scale::Linear);
        assert!(matches!(
            space(&[p.clone(), p]).unwrap_err(),
            TuneError::DuplicatePath(_)
        ));
        assert!(matches!(space(&[]).unwrap_err(), TuneError::NoFreeParams));
        let e = space(&[FreeParam::new("gains.cmac.weight_bound", Scale::Linear)]).unwrap_err();
        assert!(e.to_string().contains("unbounded"), "{e}");
    }

    #[test]
    fn linear_and_log_mappings_round_trip() {
        let s = space(&[
            FreeParam::bounded("gains.cmac.c1", Scale::Linear, 10.0, 1000.0),
            FreeParam::bounded("gains.cmac.r1", Scale::Log, 1e-3, 10.0),
        ])
        .unwrap();
        let [c1, r1] = s.dimensions() else { panic!() };
        assert_eq!(c1.value(0.0), 10.0);
        assert_eq!(c1.value(1.0), 1000.0);
        assert!((c1.value(0.5) - 505.0).abs() < 1e-12);
        assert!((r1.value(0.25) - 1e-2).abs() < 1e-15);
        assert!((r1.value(0.5) - 0.1).abs() < 1e-15);
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            for d in [c1, r1] {
                assert!((d.unit(d.value(u)) - u).abs() < 1e-12, "{} {u}", d.path);
            }
        }
        // Outside the box is clamped to the bounds.
        assert_eq!(r1.value(-0.5), 1e-3);
        assert_eq!(r1.value(7.0), 10.0);
        // The base scenario's values are the initial point.
        let u0 = s.initial_unit();
        assert!((c1.value(u0[0]) - 300.0).abs() < 1e-9);
        assert!((r1.value(u0[1]) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn values_land_in_the_scenario_by_path() {
        let s = space(&[
            FreeParam::bounded("gains.cmac.switching.phi", Scale::Log, 1e-3, 1.0),
            FreeParam::bounded("plant.x.mass", Scale::Linear, 1e-3, 1e-2),
            FreeParam::bounded("disturbance.step_force.y", Scale::Linear, -1.0, 1.0),
            FreeParam::new("gains.cmac.layout.blocks", Scale::Linear),
        ])
        .unwrap();
        let sc = s.scenario_with(&[0.01, 0.005, 0.25, 7.0]).unwrap();
        assert_eq!(sc.gains.cmac.switching, Switching::Boundary { phi: 0.01 });
        assert_eq!(sc.plant.x.mass, 0.005);
        assert_eq!(sc.disturbance.step_force, [0.0, 0.25]);
        assert_eq!(sc.gains.cmac.layout.blocks, 7);
        assert!(s.dimensions()[3].integer);
        assert_eq!(s.dimensions()[3].value(0.5).fract(), 0.0);
        sc.validate().unwrap();
    }

    #[test]
    fn the_suggested_range_is_a_decade_each_side_inside_the_valid_range() {
        let base = presets::reproduction();
        let p = FreeParam::suggested("gains.cmac.r1", &base).unwrap();
        assert_eq!(
            p,
            FreeParam::bounded("gains.cmac.r1", Scale::Log, 0.05, 5.0)
        );
        let p = FreeParam::suggested("plant.mismatch.mass", &base).unwrap();
        assert_eq!(p.min, Some(0.1));
        // A field at 0, and a field that can be negative: linear over the valid range.
        let p = FreeParam::suggested("gains.ccc.kp", &base).unwrap();
        assert_eq!(p, FreeParam::new("gains.ccc.kp", Scale::Linear));
        assert!(FreeParam::suggested("nonesuch", &base).is_err());
    }
}
