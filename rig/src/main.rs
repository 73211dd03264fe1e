//! `xytune`: headless runs of xytune scenarios and the native XY-stage driver.

mod cli;
mod commands;
mod drive;

use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match commands::dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("xytune: {e:#}");
            ExitCode::from(commands::exit_code(&e))
        }
    }
}
