//! `xytune token`: print the share token of a scenario.

use std::process::ExitCode;

use anyhow::Result;

use crate::input::load_scenario;

/// `xytune token SCENARIO`: the share token of a scenario file (or a re-encoded token).
pub fn token(scenario: &str) -> Result<ExitCode> {
    let s = load_scenario(scenario)?;
    println!("{}", s.to_token());
    Ok(ExitCode::SUCCESS)
}
