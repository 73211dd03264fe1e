//! `xytune excite`: one axis excited through the safety supervisor, logged like a run.
//!
//! The command source is [`Excitation`] (a position hold on both axes plus the signal on
//! one), cycled by the same [`stage_run::run`] and [`SupervisedLoop`] as `xytune run`. The
//! limits are the run's (`--limits` merged over the derived ones) with one change: the
//! following-error limit at standstill is widened to half the soft-limit span, since an
//! excited axis is meant to leave its hold point; the soft limits, speed, saturation and
//! slew checks and the watchdog are those of a run. With `--stage sim` the stage starts at
//! rest in the middle of the soft limits.

use std::io::Write as _;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context as _, Result};
use xytune_core::ident::excite::{Excitation, HOLD_BANDWIDTH};
use xytune_core::ident::signal::{SignalKind, SignalSpec};
use xytune_core::safety::SafetyLimits;
use xytune_core::supervised::SupervisedLoop;
use xytune_rig::clock::{MockClock, MonotonicClock};
use xytune_rig::runlog;
use xytune_rig::stage_run::{self, RunOptions, RunReport};

use super::identlog::{axis_name, ExciteSummary};
use super::stage::{connect_udp, parse_stage, setup_error, StageArg, EXIT_SAFETY_STOP};
use crate::cli::{ExciteArgs, SignalArg};
use crate::host;
use crate::input::{load_scenario, InvalidInput};

/// Parse `F1-F2` (Hz).
pub fn parse_band(arg: &str) -> Result<(f64, f64)> {
    let bad = || InvalidInput(format!("--band {arg:?}: expected F1-F2 in Hz, e.g. 2-100"));
    let (a, b) = arg.split_once('-').ok_or_else(bad)?;
    let a: f64 = a.trim().parse().map_err(|_| bad())?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    Ok((a, b))
}

/// The limits of an excitation: the run's, with the standstill following-error limit
/// widened to half the soft-limit span of the widest axis.
pub fn excitation_limits(mut l: SafetyLimits) -> SafetyLimits {
    let span = (0..2)
        .map(|i| l.soft_max[i] - l.soft_min[i])
        .fold(0.0, f64::max);
    l.following_error_min = l.following_error_min.max(0.5 * span);
    l
}

/// `xytune excite`: exit status 0 when done, 3 on a safety stop, 2 on invalid input.
pub fn excite(args: &ExciteArgs) -> Result<ExitCode> {
    let s = load_scenario(&args.scenario)?;
    let stage = parse_stage(&args.stage)?;
    if args.lockstep && !matches!(stage, StageArg::Sim) {
        return Err(InvalidInput("--lockstep needs --stage sim".into()).into());
    }
    let band = parse_band(&args.band)?;
    let kind = match args.signal {
        SignalArg::Multisine => SignalKind::Multisine,
        SignalArg::Chirp => SignalKind::Chirp,
        SignalArg::Steps => SignalKind::Steps,
    };
    let spec = SignalSpec::new(
        kind,
        band,
        args.amplitude,
        args.duration,
        s.control_period,
        s.seed,
    )
    .map_err(|e| InvalidInput(format!("excitation: {e}")))?;
    if spec.amplitude > s.plant.current_limit {
        return Err(InvalidInput(format!(
            "--amplitude {} A is above the current limit {} A",
            spec.amplitude, s.plant.current_limit
        ))
        .into());
    }
    let axis = args.axis.index();
    prepare_log_dir(&args.log)?;
    let limits = excitation_limits(super::limits::for_run(&s, args.limits.as_deref())?);
    let source = Excitation::new(&s, axis, &spec);
    let steps = source.steps();
    let mut lp = SupervisedLoop::with_source(source, limits).map_err(setup_error)?;
    let period = Duration::from_secs_f64(s.control_period);
    let spin = (period / 4).min(Duration::from_micros(500));
    if !args.lockstep {
        host::prepare_realtime(args.no_realtime, None);
    }
    let mut opts = RunOptions::new(steps);
    opts.max_overruns = args.max_overruns;
    opts.operator = Some(host::operator_presses());
    let enable = |lp: &mut SupervisedLoop<Excitation>| {
        lp.enable()
            .map_err(|e| anyhow::anyhow!("cannot enable the supervisor: {e}"))
    };
    let report: RunReport = match &stage {
        StageArg::Sim => {
            let centre = [0, 1].map(|i| 0.5 * (limits.soft_min[i] + limits.soft_max[i]));
            let mut st = xytune_core::sim::stage_at(&s, centre);
            enable(&mut lp)?;
            if args.lockstep {
                stage_run::run(&mut lp, &mut st, MockClock::new(), &opts)
            } else {
                stage_run::run(&mut lp, &mut st, MonotonicClock::new(spin), &opts)
            }
        }
        StageArg::Udp(addr) => {
            let clock = MonotonicClock::new(spin);
            let mut link = connect_udp(addr, &s, clock)?;
            enable(&mut lp)?;
            stage_run::run(&mut lp, &mut link, clock, &opts)
        }
    };
    let summary = ExciteSummary {
        kind: "excitation".into(),
        stage: args.stage.clone(),
        axis: axis_name(axis).into(),
        signal: spec,
        hold_bandwidth_hz: HOLD_BANDWIDTH,
        centre: lp.control().centre(),
        cycles: report.cycles,
        stop: report.stop.map(|e| e.to_string()),
        current_limit: limits.current_limit,
        limits,
    };
    let json = serde_json::to_string_pretty(&summary)?;
    runlog::write_log_into(
        &args.log,
        &s.to_token(),
        &report.trace,
        &report.events,
        &json,
    )
    .with_context(|| format!("cannot write the log into {}", args.log.display()))?;
    if args.json {
        crate::report::print_json(&summary)?;
    } else {
        println!(
            "excited axis {} with a {:?} of {} A peak over {}-{} Hz for {} s: {} cycles; log in {}",
            summary.axis,
            kind,
            spec.amplitude,
            spec.f_low,
            spec.f_high,
            spec.duration,
            report.cycles,
            args.log.display()
        );
    }
    let _ = std::io::stdout().flush();
    match report.stop {
        Some(e) => {
            eprintln!("xytune: safety stop: {e}");
            Ok(ExitCode::from(EXIT_SAFETY_STOP))
        }
        None => Ok(ExitCode::SUCCESS),
    }
}

/// Create `dir`, or accept it if it exists and is empty.
fn prepare_log_dir(dir: &std::path::Path) -> Result<()> {
    if dir.exists() {
        let mut entries = std::fs::read_dir(dir)
            .map_err(|e| InvalidInput(format!("--log {}: {e}", dir.display())))?;
        if entries.next().is_some() {
            return Err(InvalidInput(format!(
                "--log {}: the directory is not empty",
                dir.display()
            ))
            .into());
        }
        Ok(())
    } else {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the log directory {}", dir.display()))
    }
}
