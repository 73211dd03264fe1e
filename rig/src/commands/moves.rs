//! `xytune move`: the stage to a point (jog, park), through the supervisor.

use std::process::ExitCode;
use std::time::Duration;

use anyhow::Result;
use xytune_rig::clock::{MockClock, MonotonicClock};
use xytune_rig::simulated_stage;
use xytune_rig::stage_run::RunOptions;

use super::stage::{connect_udp, move_stage, parse_stage, StageArg, EXIT_SAFETY_STOP};
use crate::cli::MoveArgs;
use crate::host;
use crate::input::{load_scenario, InvalidInput};
use crate::report;

/// `X,Y` in mm as metres.
fn parse_target(text: &str) -> Result<[f64; 2]> {
    let bad = || {
        InvalidInput(format!(
            "--to {text:?}: expected X,Y in mm, e.g. --to 12.5,-3"
        ))
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [x, y] = parts.as_slice() else {
        return Err(bad().into());
    };
    let mm = |v: &str| v.parse::<f64>().ok().filter(|v| v.is_finite());
    match (mm(x), mm(y)) {
        (Some(x), Some(y)) => Ok([x * 1e-3, y * 1e-3]),
        _ => Err(bad().into()),
    }
}

/// `xytune move`: exit status 0 when there (or already there), 3 on a safety stop.
pub fn move_to(args: &MoveArgs) -> Result<ExitCode> {
    let s = load_scenario(&args.scenario)?;
    let to = parse_target(&args.to)?;
    let stage = parse_stage(&args.stage)?;
    if args.lockstep && !matches!(stage, StageArg::Sim) {
        return Err(InvalidInput("--lockstep needs --stage sim".into()).into());
    }
    let limits = super::limits::for_run(&s, args.limits.as_deref())?;
    if !args.lockstep {
        host::prepare_realtime(args.no_realtime, None);
    }
    let period = Duration::from_secs_f64(s.control_period);
    let spin = (period / 4).min(Duration::from_micros(500));
    let mut opts = RunOptions::new(0);
    opts.operator = Some(host::operator_presses());
    let report = match &stage {
        StageArg::Sim => {
            let mut st = simulated_stage(&s)?;
            let from = xytune_core::control_loop::ControlLoop::new(&s)?
                .plan()
                .sample(0.0)
                .pos;
            let from = [from[0], from[1]];
            if args.lockstep {
                move_stage(&s, &mut st, from, to, limits, MockClock::new(), &opts)?
            } else {
                move_stage(
                    &s,
                    &mut st,
                    from,
                    to,
                    limits,
                    MonotonicClock::new(spin),
                    &opts,
                )?
            }
        }
        StageArg::Udp(addr) => {
            let clock = MonotonicClock::new(spin);
            let mut link = connect_udp(addr, &s, clock)?;
            let from = link.last_position();
            move_stage(&s, &mut link, from, to, limits, clock, &opts)?
        }
    };
    let Some(report) = report else {
        if args.json {
            report::print_json(&serde_json::json!({ "moved": false }))?;
        } else {
            println!("already there: nothing moved");
        }
        return Ok(ExitCode::SUCCESS);
    };
    if args.json {
        report::print_json(&report)?;
    } else {
        report::print_move("move", &report);
    }
    match &report.stop {
        Some(stop) => {
            eprintln!("xytune: safety stop during the move: {stop}");
            Ok(ExitCode::from(EXIT_SAFETY_STOP))
        }
        None => Ok(ExitCode::SUCCESS),
    }
}
