//! What `xytune excite` writes beside the trace and what `xytune fit` and `xytune frf`
//! read back: the excitation summary, and the checks that refuse a log unfit to identify
//! from (exit status 2, naming the problem).

use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};
use xytune_core::ident::signal::SignalSpec;
use xytune_core::safety::SafetyLimits;
use xytune_core::scenario::Scenario;
use xytune_core::sim::Trace;

use crate::input::{read_capped, InvalidInput};

/// Largest trace read, bytes.
const MAX_TRACE_LEN: usize = 256 * 1024 * 1024;

/// A share of samples at the current limit above this makes a log saturated.
pub const SATURATED_SHARE: f64 = 0.02;

/// The summary.json of an excitation log.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExciteSummary {
    /// Always `excitation`.
    pub kind: String,
    /// The `--stage` argument.
    pub stage: String,
    /// The excited axis, `x` or `y`.
    pub axis: String,
    /// The signal: kind, band, amplitude, duration, multisine period, seed.
    pub signal: SignalSpec,
    /// Bandwidth of the position hold, Hz.
    pub hold_bandwidth_hz: f64,
    /// The hold point, m.
    pub centre: Option<[f64; 2]>,
    /// Cycles run.
    pub cycles: u64,
    /// The safety stop, if one ended the run.
    pub stop: Option<String>,
    /// The supervisor's current limit per axis, A.
    pub current_limit: [f64; 2],
    /// The limits the supervisor enforced (as `xytune limits` prints them).
    pub limits: SafetyLimits,
}

/// An excitation log read back.
#[derive(Debug, Clone)]
pub struct ExciteLog {
    /// Its summary.
    pub summary: ExciteSummary,
    /// The scenario it ran (its plant is the nominal model).
    pub scenario: Scenario,
    /// The trace.
    pub trace: Trace,
}

/// Axis name.
pub fn axis_name(i: usize) -> &'static str {
    if i == 0 {
        "x"
    } else {
        "y"
    }
}

/// Read the log in `dir`.
pub fn read(dir: &Path) -> Result<ExciteLog> {
    let d = dir.display();
    let bad = |m: String| anyhow::Error::from(InvalidInput(format!("log {d}: {m}")));
    let summary_text = read_capped(&dir.join("summary.json"), 1024 * 1024)?;
    let summary: ExciteSummary = serde_json::from_str(&summary_text)
        .map_err(|e| bad(format!("summary.json is not an excitation summary: {e}")))?;
    if summary.kind != "excitation" {
        return Err(bad(format!(
            "summary.json is of a {:?} run, not an excitation",
            summary.kind
        )));
    }
    let token = read_capped(
        &dir.join("scenario.token"),
        xytune_core::scenario::MAX_JSON_LEN,
    )?;
    let scenario = Scenario::from_token_or_json(token.trim())
        .map_err(|e| bad(format!("scenario.token: {e}")))?;
    let text = read_capped(&dir.join("trace.csv"), MAX_TRACE_LEN)?;
    let trace = Trace::from_csv(&text).map_err(|e| bad(format!("trace.csv: {e}")))?;
    Ok(ExciteLog {
        summary,
        scenario,
        trace,
    })
}

impl ExciteLog {
    /// The excited axis's index.
    pub fn excited_axis(&self) -> usize {
        usize::from(self.summary.axis == "y")
    }

    /// Check the log can identify `axis`: it was excited, not stopped, long enough for its
    /// band (`periods_of_f_low` periods of the lowest frequency) and not saturated. Returns
    /// the current and the encoder position of that axis.
    pub fn axis_data(
        &self,
        dir: &Path,
        axis: usize,
        periods_of_f_low: f64,
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        let d = dir.display();
        let bad = |m: String| anyhow::Error::from(InvalidInput(format!("log {d}: {m}")));
        let name = axis_name(axis);
        let (u, x, excitation) = if axis == 0 {
            (&self.trace.ux, &self.trace.x, &self.trace.ux_eq)
        } else {
            (&self.trace.uy, &self.trace.y, &self.trace.uy_eq)
        };
        if axis != self.excited_axis() || excitation.iter().all(|v| *v == 0.0) {
            return Err(bad(format!(
                "axis {name} was not excited in this log (it excites axis {}); run `xytune excite --axis {name}`",
                self.summary.axis
            )));
        }
        if let Some(stop) = &self.summary.stop {
            return Err(bad(format!(
                "the excitation was ended by a safety stop ({stop}); not used"
            )));
        }
        let ts = self.scenario.control_period;
        let have = u.len() as f64 * ts;
        let need = periods_of_f_low / self.summary.signal.f_low;
        if have < need || u.len() < 400 {
            return Err(bad(format!(
                "too short for its band: {have} s ({} samples) of data, need at least {need} s ({periods_of_f_low} periods of the lowest frequency, {} Hz) and 400 samples",
                u.len(),
                self.summary.signal.f_low
            )));
        }
        let limit = self.summary.current_limit[axis].min(self.scenario.plant.current_limit);
        let at_limit = u.iter().filter(|v| v.abs() >= 0.999 * limit).count();
        let share = at_limit as f64 / u.len() as f64;
        if share > SATURATED_SHARE {
            return Err(bad(format!(
                "the current of axis {name} is saturated at the {limit} A limit in {:.1} % of the samples (more than {:.0} %): the model would be fitted to a clipped input",
                100.0 * share,
                100.0 * SATURATED_SHARE
            )));
        }
        Ok((u.clone(), x.clone()))
    }
}
