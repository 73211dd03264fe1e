//! `xytune sim`: run one scenario and print its metrics.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context as _, Result};
use xytune_core::diagnostics::Diagnostics;
use xytune_core::health::Health;
use xytune_core::ilc::trials;
use xytune_core::sim::{self, Trace};

use crate::input::{load_scenario, scoring_window};
use crate::report::{self, MetricsReport};

/// `xytune sim`: run `scenario`, write its trace to `csv` if given, print its metrics (as
/// JSON with `json`), scored from `skip` seconds on if given. A scenario with an `ilc`
/// section runs all its trials: the trace and the indices are the last trial's, and the
/// report adds each trial's indices.
pub fn sim(scenario: &str, csv: Option<&Path>, json: bool, skip: Option<f64>) -> Result<ExitCode> {
    let mut s = load_scenario(scenario)?;
    let window = scoring_window(skip, &s)?;
    let mut series = None;
    let trace = if s.ilc.is_some() {
        // The trials are scored (and guarded) in the window the report uses.
        if let Some(w) = window {
            s.scoring.skip = w.skip;
        }
        let t = trials::run(&s)?;
        s = t.last_scenario.clone();
        let trace = t.last.clone();
        series = Some(t);
        trace
    } else {
        sim::run(&s)?
    };
    let m = report::metrics(&s, &trace, window.unwrap_or_default())?;
    let csv_to_stdout = csv.is_some_and(|p| p == Path::new("-"));
    match csv {
        Some(_) if csv_to_stdout => {
            // `--csv -`: stdout is the CSV alone; the indices are not printed.
            use std::io::Write as _;
            let bytes = xytune_rig::runlog::trace_csv(&trace)?;
            std::io::stdout()
                .write_all(&bytes)
                .context("cannot write the CSV to stdout")?;
            return Ok(ExitCode::SUCCESS);
        }
        Some(path) => write_csv(path, &trace)?,
        None => {}
    }
    let d = Diagnostics::of(&s, &trace)?;
    let h = Health::of(&s, &trace)?;
    if json {
        let mut r = MetricsReport::new(&s, &m, window)
            .with_diagnostics(d)
            .with_health(&h);
        if let Some(t) = &series {
            r = r.with_trials(t);
        }
        report::print_json(&r)?;
    } else {
        if let Some(t) = &series {
            report::print_trials(t);
        }
        report::print_metrics(&s, &m, window);
        report::print_health(&h);
        report::print_diagnostics(&d);
    }
    Ok(ExitCode::SUCCESS)
}

fn write_csv(path: &Path, trace: &Trace) -> Result<()> {
    let bytes = xytune_rig::runlog::trace_csv(trace)?;
    xytune_rig::runlog::write_atomic(path, &bytes)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
