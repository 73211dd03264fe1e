//! `xytune run`: a scenario's contour on a stage in real time, with its controller and the
//! safety supervisor.

use std::io::Write as _;
use std::process::ExitCode;

use anyhow::Result;
use xytune_core::ilc::trials::Learner;
use xytune_core::metrics::ScoringWindow;
use xytune_core::supervised::SupervisedLoop;
use xytune_rig::clock::{MockClock, MonotonicClock};
use xytune_rig::link::LinkStats;
use xytune_rig::runlog::RunLog;
use xytune_rig::simulated_stage;
use xytune_rig::stage_run::{self, RunReport};

use super::stage::{
    connect_udp, move_stage, parse_stage, resume, run_options, setup_error, with_ilc, StageArg,
    EXIT_SAFETY_STOP,
};
use crate::cli::RunArgs;
use crate::input::{load_scenario, InvalidInput};
use crate::report::{self, Provenance, RunSummary};

/// `xytune run`: exit status 0 when done, 3 on a safety stop.
pub fn run(args: &RunArgs) -> Result<ExitCode> {
    if args.ilc_out.is_some() {
        return Err(InvalidInput("--ilc-out needs --trials".into()).into());
    }
    let s = load_scenario(&args.scenario)?;
    let stage = parse_stage(&args.stage)?;
    let limits = super::limits::for_run(&s, args.limits.as_deref())?;
    let mut lp = SupervisedLoop::new(&s, limits).map_err(setup_error)?;
    if let Some(path) = &args.ilc_from {
        let mut learner = Learner::new(&with_ilc(&s)).map_err(anyhow::Error::from)?;
        resume(&mut learner, &s, path)?;
        lp.set_feedforward(learner.feedforward().clone());
    }
    if args.lockstep && !matches!(stage, StageArg::Sim) {
        return Err(InvalidInput("--lockstep needs --stage sim".into()).into());
    }
    let (mut opts, spin) = run_options(args, &s);
    // The log directory is made before anything moves: a path that cannot be written is
    // refused here (exit 2), not found after the run. The run streams into it as it goes.
    let log = match &args.log {
        Some(root) => Some(RunLog::create(root, &s.to_token()).map_err(|e| {
            InvalidInput(format!(
                "--log {}: cannot create the run log there: {e}",
                root.display()
            ))
        })?),
        None => None,
    };
    let stream = match &log {
        Some(l) => Some(l.stream().map_err(|e| {
            InvalidInput(format!(
                "--log: cannot start the log in {}: {e}",
                l.dir().display()
            ))
        })?),
        None => None,
    };
    opts.log = stream.as_ref().and_then(|s| s.sender());
    let enable = |lp: &mut SupervisedLoop| {
        lp.enable()
            .map_err(|e| anyhow::anyhow!("cannot enable the supervisor: {e}"))
    };
    let mut approach = None;
    let (report, link): (RunReport, Option<LinkStats>) = match &stage {
        StageArg::Sim => {
            let mut st = simulated_stage(&s)?;
            enable(&mut lp)?;
            let r = if args.lockstep {
                stage_run::run(&mut lp, &mut st, MockClock::new(), &opts)
            } else {
                stage_run::run(&mut lp, &mut st, MonotonicClock::new(spin), &opts)
            };
            (r, None)
        }
        StageArg::Udp(addr) => {
            let clock = MonotonicClock::new(spin);
            let mut link = connect_udp(addr, &s, clock)?;
            // The supervised start: from wherever the stage is to the contour's start.
            let start = lp.control().plan().sample(0.0).pos;
            let from = link.last_position();
            approach = move_stage(
                &s,
                &mut link,
                from,
                [start[0], start[1]],
                limits,
                clock,
                &opts,
            )?;
            if let Some(stop) = approach.as_ref().and_then(|a| a.stop.clone()) {
                eprintln!("xytune: safety stop during the approach to the contour's start: {stop}");
                return Ok(ExitCode::from(EXIT_SAFETY_STOP));
            }
            enable(&mut lp)?;
            let r = stage_run::run(&mut lp, &mut link, clock, &opts);
            (r, Some(link.link_stats()))
        }
    };
    opts.log = None;
    let streamed = stream.map(|s| s.close());
    let m = report::metrics(&s, &report.trace, ScoringWindow::default())?;
    let provenance = Provenance::of_this_process(limits);
    let log_dir = log.as_ref().map(|l| l.dir().display().to_string());
    let summary = RunSummary::new(&args.stage, &s, &m, &report, link, log_dir)
        .with_provenance(&provenance)
        .with_approach(approach.clone());
    // A log that cannot be finished is reported, and never hides a safety stop's status.
    let mut log_failed = None;
    if let Some(l) = &log {
        let json = serde_json::to_string_pretty(&summary)?;
        if let Err(e) = l.finish(&report.trace, &report.events, &json) {
            log_failed = Some(format!(
                "cannot write the run log in {}: {e}",
                l.dir().display()
            ));
        }
        if let Some(Err(e)) = &streamed {
            eprintln!("xytune: warning: the log stream stopped early: {e}");
        }
        if report.log_dropped > 0 {
            eprintln!(
                "xytune: warning: the log stream had no room for {} rows and events (the final files have them all)",
                report.log_dropped
            );
        }
    }
    if args.json {
        report::print_json(&summary)?;
    } else {
        report::print_run(&s, &m, &report, &summary);
    }
    let _ = std::io::stdout().flush();
    if let Some(e) = &log_failed {
        eprintln!("xytune: {e}");
    }
    match (report.stop, &report.stop_message) {
        (Some(e), message) => {
            let message = message.clone().unwrap_or_else(|| e.to_string());
            eprintln!("xytune: safety stop: {message}");
            Ok(ExitCode::from(EXIT_SAFETY_STOP))
        }
        (None, _) if log_failed.is_some() => Ok(ExitCode::FAILURE),
        (None, _) => Ok(ExitCode::SUCCESS),
    }
}
