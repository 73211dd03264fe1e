//! The subcommands, one file each, and the dispatch of a parsed command line to them.

pub mod emulate;
pub mod excite;
pub mod fair;
pub mod fit;
pub mod frf;
pub mod identlog;
pub mod limits;
pub mod moves;
pub mod preset;
pub mod reproduce;
pub mod run;
pub mod sim;
pub mod stage;
pub mod study;
pub mod token;
pub mod trials;
pub mod tune;

use std::process::ExitCode;

use anyhow::Result;

use crate::cli::{Cli, Command};

/// Run a parsed command line.
pub fn dispatch(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Reproduce {
            json,
            scenario,
            skip,
            loop_delay,
            fair: true,
            budget,
            seed,
            train,
            plants,
            jobs,
        } => fair::fair(&fair::FairArgs {
            scenario,
            budget,
            seed,
            train,
            plants: plants.into(),
            jobs,
            skip,
            loop_delay,
            json,
        }),
        Command::Reproduce {
            json,
            scenario,
            skip,
            loop_delay,
            ..
        } => reproduce::reproduce(scenario.as_deref(), json, skip, loop_delay),
        Command::Sim {
            scenario,
            csv,
            json,
            skip,
        } => sim::sim(&scenario, csv.as_deref(), json, skip),
        Command::Preset { name, list } => match name {
            Some(name) if !list => preset::print_preset(&name),
            _ => preset::print_names(),
        },
        Command::Token { scenario } => token::token(&scenario),
        Command::Emulate(args) => emulate::emulate(&args),
        Command::Run(args) => match args.trials {
            Some(n) => trials::run_trials(&args, n),
            None => run::run(&args),
        },
        Command::Move(args) => moves::move_to(&args),
        Command::Limits { scenario, limits } => limits::limits(&scenario, limits.as_deref()),
        Command::Tune(args) => tune::tune(&args),
        Command::Study(c) => study::study(c),
        Command::Excite(args) => excite::excite(&args),
        Command::Fit(args) => fit::fit(&args),
        Command::Frf(args) => frf::frf(&args),
    }
}
