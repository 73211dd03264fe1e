//! `xytune preset`: print a preset scenario as JSON.

use std::process::ExitCode;

use anyhow::Result;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::Scenario;

use crate::input::InvalidInput;

/// `xytune preset NAME`.
pub fn print_preset(name: &str) -> Result<ExitCode> {
    let s = preset(name)?;
    println!("{}", s.to_json());
    Ok(ExitCode::SUCCESS)
}

/// A preset scenario by name.
pub fn preset(name: &str) -> Result<Scenario> {
    match name {
        "reproduction" => return Ok(presets::reproduction()),
        "robustness" => return Ok(presets::robustness()),
        "robustness-ccc" => return Ok(presets::robustness_ccc()),
        "paper-switching" => return Ok(presets::paper_switching()),
        _ => {}
    }
    ContourPreset::from_name(name)
        .map(presets::for_contour)
        .ok_or_else(|| {
            InvalidInput(format!(
                "unknown preset {name:?} (expected reproduction, robustness, robustness-ccc, paper-switching, circle, bowknot, heart or star)"
            ))
            .into()
        })
}
