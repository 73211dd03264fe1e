//! `xytune reproduce`: the paper's Table 2 — four contours × (conventional CMAC SMC,
//! DFCMACSMC, PID+FF).

use std::process::ExitCode;

use anyhow::Result;
use xytune_core::diagnostics::Diagnostics;
use xytune_core::health::Health;
use xytune_core::ilc::trials;
use xytune_core::metrics::{Scoring, ScoringWindow};
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_core::sim;

use crate::input::{load_scenario, skip_window, InvalidInput};
use crate::report::{self, MetricsReport};

/// `xytune reproduce`: run the twelve scenarios from `scenario` (default: the reproduction
/// preset) and print the table (a JSON array with `json`), scored from `skip` seconds on if
/// given.
pub fn reproduce(
    scenario: Option<&str>,
    json: bool,
    skip: Option<f64>,
    loop_delay: Option<u32>,
) -> Result<ExitCode> {
    let base = match scenario {
        Some(s) => load_scenario(s)?,
        None => presets::reproduction(),
    };
    let base = with_loop_delay(base, loop_delay)?;
    let window = skip_window(skip, &base)?;
    let rows = table_rows(&base, window)?;
    if json {
        report::print_json(&rows)?;
    } else {
        report::print_reproduction(&base, &rows, window);
    }
    Ok(ExitCode::SUCCESS)
}

/// One row of a base that learns over ILC trials: every trial run, the row's indices the
/// last trial's, each trial's in `trials`. The trials are scored (and guarded) in the
/// table's window, not the scenario's own, as every row is.
fn ilc_row(s: &Scenario, window: Option<ScoringWindow>) -> Result<MetricsReport> {
    let mut scored = s.clone();
    scored.scoring = Scoring {
        skip: window.map_or(0.0, |w| w.skip),
        to_path_end: false,
    };
    let t = trials::run(&scored)?;
    let last = &t.last_scenario;
    let m = report::metrics(last, &t.last, window.unwrap_or_default())?;
    let d = Diagnostics::of(last, &t.last)?;
    let h = Health::of(last, &t.last)?;
    Ok(MetricsReport::new(last, &m, window)
        .with_diagnostics(d)
        .with_health(&h)
        .with_trials(&t))
}

/// The metrics of `base` with each contour of [`ContourPreset::ALL`] and, for each, the
/// conventional CMAC SMC, DFCMACSMC and PID+FF, in that order, scored in `window`.
fn table_rows(base: &Scenario, window: Option<ScoringWindow>) -> Result<Vec<MetricsReport>> {
    let kinds = [
        ControllerKind::CmacSmc,
        ControllerKind::Dfcmacsmc,
        ControllerKind::PidFf,
    ];
    let jobs: Vec<Scenario> = ContourPreset::ALL
        .into_iter()
        .flat_map(|p| kinds.map(|k| base.clone().with_controller(k).with_contour(p)))
        .collect();
    // The twelve runs are independent: spread them over the cores. Each run is a pure
    // function of its scenario, so the rows do not depend on the thread count.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = jobs.len().div_ceil(threads);
    let results: Vec<Result<MetricsReport>> = std::thread::scope(|scope| {
        let handles: Vec<_> = jobs
            .chunks(chunk)
            .map(|part| {
                scope.spawn(move || {
                    part.iter()
                        .map(|s| {
                            if s.ilc.is_some() {
                                return ilc_row(s, window);
                            }
                            let trace = sim::run(s)?;
                            let m = report::metrics(s, &trace, window.unwrap_or_default())?;
                            let d = Diagnostics::of(s, &trace)?;
                            let h = Health::of(s, &trace)?;
                            Ok(MetricsReport::new(s, &m, window)
                                .with_diagnostics(d)
                                .with_health(&h))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| {
                h.join()
                    .unwrap_or_else(|_| vec![Err(anyhow::anyhow!("a run panicked"))])
            })
            .collect()
    });
    results.into_iter().collect()
}

/// `s` with `--loop-delay` applied, if given (checked: an error names the flag).
pub fn with_loop_delay(mut s: Scenario, loop_delay: Option<u32>) -> Result<Scenario> {
    if let Some(d) = loop_delay {
        if d > xytune_core::ranges::MAX_LOOP_DELAY {
            return Err(InvalidInput(format!(
                "--loop-delay {d}: at most {} control periods",
                xytune_core::ranges::MAX_LOOP_DELAY
            ))
            .into());
        }
        s.loop_delay = d;
    }
    Ok(s)
}
