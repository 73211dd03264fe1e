//! What the commands read — scenarios from a file or a share token — and the invalid-input
//! error, which exits with status 2.

use std::path::Path;

use anyhow::{Context as _, Result};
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

/// A scenario from a file path or a share token.
pub fn load_scenario(arg: &str) -> Result<Scenario> {
    let path = Path::new(arg);
    if path.exists() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InvalidInput(format!("cannot read {arg}: {e}")))?;
        Scenario::from_token_or_json(&text).with_context(|| format!("invalid scenario in {arg}"))
    } else if arg.trim_start().starts_with('{') || arg.starts_with("xy") {
        Scenario::from_token_or_json(arg).context("invalid scenario token")
    } else {
        Err(InvalidInput(format!("{arg}: no such file, and not a share token")).into())
    }
}
