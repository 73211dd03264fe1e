//! `xytune preset`: print a preset scenario as JSON.

use std::process::ExitCode;

use anyhow::Result;
use xytune_core::presets;
use xytune_core::scenario::Scenario;

use crate::input::InvalidInput;

/// `xytune preset NAME`.
pub fn print_preset(name: &str) -> Result<ExitCode> {
    let s = preset(name)?;
    println!("{}", s.to_json());
    Ok(ExitCode::SUCCESS)
}

/// `xytune preset --list`: the preset names, one a line.
pub fn print_names() -> Result<ExitCode> {
    for name in presets::NAMES {
        println!("{name}");
    }
    Ok(ExitCode::SUCCESS)
}

/// A preset scenario by name.
pub fn preset(name: &str) -> Result<Scenario> {
    presets::by_name(name).ok_or_else(|| {
        let (last, rest) = presets::NAMES.split_last().unwrap_or((&"", &[]));
        InvalidInput(format!(
            "unknown preset {name:?} (expected {} or {last})",
            rest.join(", ")
        ))
        .into()
    })
}
