//! The performance indices as the dashboard shows them: label, unit and format. Errors are
//! shown in µm, currents in A.

use xytune_core::diagnostics::Diagnostics;
use xytune_core::health::{Health, HealthState};
use xytune_core::metrics::Metrics;

/// How one index is shown.
#[derive(Debug, Clone, Copy)]
pub struct Index {
    /// Short id (used in `data-testid="metric-<id>"`).
    pub id: &'static str,
    /// Label.
    pub label: &'static str,
    /// What it measures.
    pub help: &'static str,
    /// Its definition in a few words, shown under the value (E: the tracking error).
    pub defn: &'static str,
    /// Display unit.
    pub unit: &'static str,
    /// Display value per SI value.
    pub scale: f64,
    /// Decimals shown.
    pub decimals: usize,
    /// The SI value.
    pub get: fn(&Metrics) -> f64,
}

impl Index {
    /// The value in display units.
    pub fn value(&self, m: &Metrics) -> f64 {
        (self.get)(m) * self.scale
    }

    /// `"12.34 µm"`.
    pub fn format(&self, m: &Metrics) -> String {
        self.format_value(self.value(m))
    }

    /// A display value with its unit.
    pub fn format_value(&self, v: f64) -> String {
        let d = self.decimals;
        format!("{v:.d$} {}", self.unit)
    }

    /// A signed difference in display units, `"+1.20 µm"`.
    pub fn format_delta(&self, d: f64) -> String {
        let n = self.decimals;
        let sign = if d > 0.0 {
            "+"
        } else if d < 0.0 {
            "−"
        } else {
            "±"
        };
        format!("{sign}{:.n$} {}", d.abs(), self.unit)
    }
}

/// Every index, in display order.
pub const INDICES: [Index; 8] = [
    Index {
        id: "ate",
        label: "ATE",
        help: "Average tracking error: mean of √(eₓ² + e_y²)",
        defn: "mean E",
        unit: "µm",
        scale: 1e6,
        decimals: 2,
        get: |m| m.ate,
    },
    Index {
        id: "tesd",
        label: "TESD",
        help: "Tracking error standard deviation",
        defn: "std. dev. of E",
        unit: "µm",
        scale: 1e6,
        decimals: 2,
        get: |m| m.tesd,
    },
    Index {
        id: "max",
        label: "Max error",
        help: "Largest tracking error",
        defn: "largest E",
        unit: "µm",
        scale: 1e6,
        decimals: 2,
        get: |m| m.max,
    },
    Index {
        id: "rms",
        label: "RMS error",
        help: "Root mean square of the tracking error",
        defn: "RMS of E",
        unit: "µm",
        scale: 1e6,
        decimals: 2,
        get: |m| m.rms,
    },
    Index {
        id: "contour-mean",
        label: "Contour error",
        help: "Mean distance from the actual position to the nearest point of the path",
        defn: "mean distance to path",
        unit: "µm",
        scale: 1e6,
        decimals: 2,
        get: |m| m.contour_mean,
    },
    Index {
        id: "contour-max",
        label: "Max contour error",
        help: "Largest distance from the actual position to the path",
        defn: "largest distance to path",
        unit: "µm",
        scale: 1e6,
        decimals: 2,
        get: |m| m.contour_max,
    },
    Index {
        id: "effort",
        label: "Effort",
        help: "RMS of the current command vector",
        defn: "RMS of |u|",
        unit: "A",
        scale: 1.0,
        decimals: 3,
        get: |m| m.effort,
    },
    Index {
        id: "chattering",
        label: "Chattering",
        help: "Total variation of the current commands per second",
        defn: "Σ|Δu| per second",
        unit: "A/s",
        scale: 1.0,
        decimals: 1,
        get: |m| m.chattering,
    },
];

/// `"+12.3 %"` for a percentage.
pub fn format_percent(p: f64) -> String {
    let sign = if p > 0.0 {
        "+"
    } else if p < 0.0 {
        "−"
    } else {
        "±"
    };
    format!("{sign}{:.1} %", p.abs())
}

/// The change from `base` to `new` as a person reads it best: a percentage up to a doubling
/// or a halving ("+43.2 %", "−12.0 %"), a ratio beyond ("×12.4", "×0.031"); `None` when
/// `base` is zero or either is not finite.
pub fn format_change(base: f64, new: f64) -> Option<String> {
    let p = improvement(base, new)?;
    let ratio = new / base;
    Some(if (0.5..=2.0).contains(&ratio) {
        format_percent(-p)
    } else {
        format!("×{}", crate::fields::format_sig(ratio, 3))
    })
}

/// Improvement of `new` over `base` in percent (positive = `new` is lower, i.e. better).
pub fn improvement(base: f64, new: f64) -> Option<f64> {
    (base.abs() > f64::MIN_POSITIVE && base.is_finite() && new.is_finite())
        .then(|| (base - new) / base * 100.0)
}

/// A run's health as the metrics strip shows it: the state's words, and what was measured.
pub fn health_summary(h: &Health) -> (&'static str, String) {
    let mut why = vec![format!("largest error {}", format_length_um(h.max_error))];
    if h.saturated_time > 0.0 {
        why.push(format!(
            "{} s at the current limit",
            crate::fields::format_sig(h.saturated_time, 3)
        ));
    }
    if let Some(u) = h.weight_use {
        why.push(format!(
            "weights at {:.0} % of their bound",
            u[0].max(u[1]) * 100.0
        ));
    }
    if let Some(c) = h.integrator_clamped {
        let c = c[0].max(c[1]);
        if c > 0.0 {
            why.push(format!("integrator clamped {:.1} % of the time", c * 100.0));
        }
    }
    let state = if h.flags.is_empty() {
        "ok".to_string()
    } else {
        h.flags
            .iter()
            .map(|f| f.label())
            .collect::<Vec<_>>()
            .join(", ")
    };
    (h.state.id(), format!("{state}: {}", why.join(" · ")))
}

fn format_length_um(m: f64) -> String {
    if m >= 1e-3 {
        format!("{} mm", crate::fields::format_sig(m * 1e3, 3))
    } else {
        format!("{} µm", crate::fields::format_sig(m * 1e6, 3))
    }
}

/// Whether a run's health says it diverged (a run not yet scored has not).
pub fn diverged(h: Option<&Health>) -> bool {
    h.is_some_and(|h| h.state == HealthState::Diverged)
}

/// The metrics panel's "Controller" block, one entry per axis: the axis' id (`"x"`, `"y"`),
/// its label, the network's line (CMAC controllers only) and the terms' line.
pub fn controller_lines(
    d: &Diagnostics,
) -> Vec<(&'static str, &'static str, Option<String>, String)> {
    [("x", "X"), ("y", "Y")]
        .into_iter()
        .zip(d.axes())
        .map(|((id, label), a)| (id, label, a.network_summary(), a.terms_summary()))
        .collect()
}
