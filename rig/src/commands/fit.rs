//! `xytune fit`: one axis's model fitted to an excitation log by output error
//! ([`xytune_core::ident::fit`]), each estimate with its standard error, the fit on the
//! held-out last quarter and the residual; `--out` writes the axis as a scenario fragment
//! (`{"plant": {"x": {...}}}`), or with `--apply-to` a whole scenario with that axis
//! replaced.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context as _, Result};
use serde::Serialize;
use xytune_core::ident::fit::{fit_axis, nominal_start, AxisFit, Ratios, Sampling, NAMES};
use xytune_core::plant::{AxisParams, Mismatch};

use super::identlog::{self, axis_name};
use crate::cli::FitArgs;
use crate::input::{load_scenario, read_capped, InvalidInput};

/// The share of the log fitted; the rest is held out.
pub const FIT_SHARE: f64 = 0.75;

/// A standard error above this share of its estimate marks the estimate as not identified
/// by the data (for V_s, say, when the excitation never reaches speeds near it).
pub const POORLY_IDENTIFIED: f64 = 0.25;

/// Periods of the lowest excited frequency a log must hold to be fitted.
pub const MIN_PERIODS: f64 = 4.0;

const UNITS: [&str; 6] = ["m/s²/A", "1/s", "m/s²", "m/s²", "m/s", "m/s²"];

/// A fit of one axis of a log, with the nominal axis it started from.
#[derive(Debug, Clone)]
pub struct LogFit {
    /// The axis, 0 = X.
    pub axis: usize,
    /// The nominal axis (the scenario's plant).
    pub nominal: AxisParams,
    /// The fit.
    pub fit: AxisFit,
    /// The fitted axis in forces, with M = K_t,nominal / b and the nominal backlash.
    pub physical: AxisParams,
}

/// Fit axis `axis` (default: the excited one) of the log in `dir`.
pub fn fit_log(dir: &Path, axis: Option<usize>) -> Result<LogFit> {
    let log = identlog::read(dir)?;
    let axis = axis.unwrap_or_else(|| log.excited_axis());
    let (u, x) = log.axis_data(dir, axis, MIN_PERIODS)?;
    let s = &log.scenario;
    let nominal = *s.plant.axis(axis);
    let sampling = Sampling {
        period: s.control_period,
        substeps: s.integrator.substeps(s.control_period, s.substep),
        integrator: s.integrator,
    };
    let start = nominal_start(&nominal, &x, s.control_period);
    let fit = fit_axis(&u, &x, sampling, &start, FIT_SHARE)
        .map_err(|e| InvalidInput(format!("log {}: fit failed: {e}", dir.display())))?;
    let mass = nominal.kt / fit.estimate.b;
    Ok(LogFit {
        axis,
        nominal,
        physical: fit.estimate.physical(mass, nominal.backlash),
        fit,
    })
}

#[derive(Debug, Serialize)]
struct Estimate {
    name: &'static str,
    value: f64,
    std_error: f64,
    unit: &'static str,
    nominal: f64,
    /// Whether the data pin it down: a finite standard error under a quarter of the value.
    identified: bool,
}

#[derive(Debug, Serialize)]
struct FitOut {
    axis: &'static str,
    estimates: Vec<Estimate>,
    /// The axis in the scenario's units, M from the nominal K_t.
    plant: AxisParams,
    fit_percent: f64,
    residual_rms: f64,
    fitted_samples: usize,
    held_out_samples: usize,
    /// Model simulations the solver ran (both starts, Jacobians included).
    solver_evaluations: usize,
    notes: Vec<String>,
}

fn notes(f: &LogFit) -> Vec<String> {
    vec![
        format!(
            "K_t and M are not identified separately from current and position: only b = K_t/M is; M = {:.6e} kg assumes the nominal K_t = {} N/A, and the forces are scaled by it",
            f.physical.mass, f.nominal.kt
        ),
        format!(
            "backlash is not identified (the model has none); plant.json keeps the nominal {} A",
            f.nominal.backlash
        ),
        "standard errors assume white residuals (read them as a lower bound)".to_string(),
    ]
}

/// `xytune fit`.
pub fn fit(args: &FitArgs) -> Result<ExitCode> {
    let f = fit_log(&args.log, args.axis.map(|a| a.index()))?;
    let est = f.fit.estimate.to_vec();
    let nom = Ratios::of(&f.nominal).to_vec();
    let estimates: Vec<Estimate> = (0..6)
        .map(|i| Estimate {
            name: NAMES[i],
            value: est[i],
            std_error: f.fit.std_error[i],
            unit: UNITS[i],
            nominal: nom[i],
            identified: f.fit.std_error[i].is_finite()
                && f.fit.std_error[i] < POORLY_IDENTIFIED * est[i].abs(),
        })
        .collect();
    let name = axis_name(f.axis);
    if let Some(out) = &args.out {
        let json = match &args.apply_to {
            Some(sc) => {
                let mut s = load_scenario(sc)?;
                if f.axis == 0 {
                    s.plant.x = f.physical;
                } else {
                    s.plant.y = f.physical;
                }
                s.plant.mismatch = Mismatch::default();
                s.validate()?;
                serde_json::to_string_pretty(&s)?
            }
            None => {
                serde_json::to_string_pretty(&serde_json::json!({ "plant": { name: f.physical } }))?
            }
        };
        std::fs::write(out, format!("{json}\n"))
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    let out = FitOut {
        axis: name,
        estimates,
        plant: f.physical,
        fit_percent: f.fit.fit_percent,
        residual_rms: f.fit.residual_rms,
        fitted_samples: f.fit.fitted,
        held_out_samples: f.fit.held_out,
        solver_evaluations: f.fit.evaluations,
        notes: notes(&f),
    };
    if args.json {
        crate::report::print_json(&out)?;
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "axis {name}: output-error fit on {} samples, {} held out ({} model simulations)",
        out.fitted_samples, out.held_out_samples, out.solver_evaluations
    );
    println!(
        "{:<20} {:>14} {:>12} {:>14}  unit",
        "parameter", "estimate", "std error", "nominal"
    );
    for e in &out.estimates {
        println!(
            "{:<20} {:>14.6e} {:>12.3e} {:>14.6e}  {}{}",
            e.name,
            e.value,
            e.std_error,
            e.nominal,
            e.unit,
            if e.identified {
                ""
            } else {
                "  (not identified by these data: the standard error is over a quarter of the value)"
            }
        );
    }
    let p = &out.plant;
    println!(
        "with K_t = {} N/A (nominal): mass {:.6e} kg, viscous {:.6e} N·s/m, coulomb {:.6e} N, stiction {:.6e} N, stribeck_velocity {:.6e} m/s, load {:.6e} N",
        p.kt, p.mass, p.viscous, p.coulomb, p.stiction, p.stribeck_velocity, p.load
    );
    println!(
        "fit on the held-out last {:.0} %: {:.2} %   residual RMS (velocity): {:.4e} m/s",
        100.0 * (1.0 - FIT_SHARE),
        out.fit_percent,
        out.residual_rms
    );
    for n in &out.notes {
        println!("note: {n}");
    }
    Ok(ExitCode::SUCCESS)
}

/// Axis `axis` of a plant fragment `{"plant": {"x": {...}}}` (as `--out` writes) or of a
/// whole scenario.
pub fn read_plant_axis(path: &Path, axis: usize) -> Result<AxisParams> {
    let text = read_capped(path, 1024 * 1024)?;
    let bad = |m: String| InvalidInput(format!("{}: {m}", path.display()));
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let name = axis_name(axis);
    let a = v
        .get("plant")
        .and_then(|p| p.get(name))
        .ok_or_else(|| bad(format!("no plant.{name}")))?;
    let p: AxisParams =
        serde_json::from_value(a.clone()).map_err(|e| bad(format!("plant.{name}: {e}")))?;
    Ok(p)
}
