//! `xytune`: headless runs of xytune scenarios and the native XY-stage driver.
//!
//! [`cli`] parses the command line, [`commands`] holds one file per subcommand, reading
//! their inputs through [`input`] and printing through [`report`]; [`host`] is what the
//! stage commands ask of the host process.

mod cli;
mod commands;
mod host;
mod input;
mod report;

use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    host::default_sigpipe();
    let cli = cli::Cli::parse();
    match commands::dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("xytune: {e:#}");
            ExitCode::from(input::exit_code(&e))
        }
    }
}
