//! What the commands read — scenarios from a file or a share token — and the invalid-input
//! error, which exits with status 2.

use std::path::Path;

use anyhow::{Context as _, Result};
use xytune_core::metrics::ScoringWindow;
use xytune_core::scenario::{Scenario, ScenarioError};

/// Invalid input (a scenario, a token, a file) exits with this status.
pub const EXIT_INVALID: u8 = 2;

/// Exit status for an error: 2 for invalid input, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    if e.chain()
        .any(|c| c.is::<ScenarioError>() || c.is::<InvalidInput>())
    {
        EXIT_INVALID
    } else {
        1
    }
}

/// A bad argument or file that is not a scenario error.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InvalidInput(pub String);

/// The text of the file at `path`, read up to `cap` bytes: a larger file (or an endless one,
/// `/dev/zero`) is refused after reading one byte past the cap, naming the cap.
pub fn read_capped(path: &Path, cap: usize) -> Result<String> {
    use std::io::Read as _;
    let file = std::fs::File::open(path)
        .map_err(|e| InvalidInput(format!("cannot read {}: {e}", path.display())))?;
    let mut bytes = Vec::new();
    file.take(cap as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| InvalidInput(format!("cannot read {}: {e}", path.display())))?;
    if bytes.len() > cap {
        return Err(InvalidInput(format!(
            "{}: larger than {cap} bytes, not read",
            path.display()
        ))
        .into());
    }
    String::from_utf8(bytes)
        .map_err(|_| InvalidInput(format!("{}: not UTF-8 text", path.display())).into())
}

/// A scenario from a file path or a share token.
pub fn load_scenario(arg: &str) -> Result<Scenario> {
    let path = Path::new(arg);
    if path.exists() {
        let text = read_capped(path, xytune_core::scenario::MAX_JSON_LEN)?;
        Scenario::from_token_or_json(&text).with_context(|| format!("invalid scenario in {arg}"))
    } else if arg.trim_start().starts_with('{') || arg.starts_with("xy") {
        Scenario::from_token_or_json(arg).context("invalid scenario token")
    } else {
        Err(InvalidInput(format!("{arg}: no such file, and not a share token")).into())
    }
}

/// The scoring window of a run of `s`: the scenario's own ([`Scenario::scoring_window`]),
/// its skip replaced by `--skip SECONDS` when given; `None` when neither says anything (the
/// whole run). The skip is checked as [`skip_window`] does, then against the end of the
/// path when the scenario stops scoring there.
pub fn scoring_window(skip: Option<f64>, s: &Scenario) -> Result<Option<ScoringWindow>> {
    let flag = skip_window(skip, s)?;
    if flag.is_none() && s.scoring.is_whole_run() {
        return Ok(None);
    }
    let mut scored = s.clone();
    if let Some(w) = flag {
        scored.scoring.skip = w.skip;
    }
    let window = scored.scoring_window().map_err(|e| match skip {
        Some(skip) => InvalidInput(format!("--skip {skip}: {}", e.message)),
        None => InvalidInput(e.to_string()),
    })?;
    Ok(Some(window))
}

/// The scoring window of `--skip SECONDS` alone for runs of `s` (the scenario's own
/// scoring is not read: `tune` and `reproduce` score every contour they run in the
/// same window), `None` without the flag. The skip must be finite, not negative, and leave
/// at least the run's last sample scored.
pub fn skip_window(skip: Option<f64>, s: &Scenario) -> Result<Option<ScoringWindow>> {
    let Some(skip) = skip else {
        return Ok(None);
    };
    if !skip.is_finite() {
        return Err(
            InvalidInput(format!("--skip {skip}: must be a finite number of seconds")).into(),
        );
    }
    if skip < 0.0 {
        return Err(InvalidInput(format!("--skip {skip}: must not be negative")).into());
    }
    // −0 is 0: print it so.
    let window = ScoringWindow::skipping(skip + 0.0);
    let steps = s.steps();
    let last = steps.saturating_sub(1) as f64 * s.control_period;
    if steps == 0 || !window.admits(last) {
        return Err(InvalidInput(format!(
            "--skip {skip}: must be shorter than the run ({} s, last sample at {last} s)",
            s.duration
        ))
        .into());
    }
    Ok(Some(window))
}
