//! `xytune run`: a scenario's contour on a stage in real time, with its controller and the
//! safety supervisor.

use std::io::Write as _;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context as _, Result};
use xytune_core::ilc::trials::Learner;
use xytune_core::metrics::ScoringWindow;
use xytune_core::scenario::Scenario;
use xytune_core::supervised::{SetupError, SupervisedLoop};
use xytune_rig::clock::{MockClock, MonotonicClock};
use xytune_rig::link::{HostLink, LinkConfig, LinkStats};
use xytune_rig::stage_run::{self, RunOptions, RunReport};
use xytune_rig::udp::{self, UdpTransport};
use xytune_rig::{runlog, simulated_stage};

use crate::cli::RunArgs;
use crate::host;
use crate::input::{load_scenario, InvalidInput};
use crate::report::{self, Provenance, RunSummary};

/// A safety stop exits with this status.
pub const EXIT_SAFETY_STOP: u8 = 3;

pub(crate) enum StageArg {
    Sim,
    Udp(String),
}

pub(crate) fn parse_stage(arg: &str) -> Result<StageArg> {
    if arg == "sim" {
        return Ok(StageArg::Sim);
    }
    if let Some(addr) = arg.strip_prefix("udp://") {
        if !addr.is_empty() {
            return Ok(StageArg::Udp(addr.to_string()));
        }
    }
    Err(InvalidInput(format!(
        "--stage {arg:?}: expected `sim` or `udp://HOST:PORT`"
    ))
    .into())
}

pub(crate) fn setup_error(e: SetupError) -> anyhow::Error {
    match e {
        SetupError::Scenario(e) => e.into(),
        SetupError::Limits(e) => InvalidInput(e.to_string()).into(),
    }
}

/// The drive at `addr` over UDP, reset (the operator's explicit reset: latched faults
/// cleared with both axes disabled), ready to enable.
pub(crate) fn connect_udp(
    addr: &str,
    s: &Scenario,
    clock: MonotonicClock,
) -> Result<HostLink<UdpTransport<MonotonicClock>, MonotonicClock>> {
    let period = Duration::from_secs_f64(s.control_period);
    let target =
        udp::resolve(addr).map_err(|e| InvalidInput(format!("--stage udp://{addr}: {e}")))?;
    let transport = UdpTransport::connect(target, clock)
        .with_context(|| format!("cannot open a UDP socket to {target}"))?;
    let mut link = HostLink::connect(
        transport,
        clock,
        LinkConfig::new(period, s.plant.current_limit),
    )
    .with_context(|| format!("no drive at udp://{target}"))?;
    xytune_core::hw::Stage::reset(&mut link)
        .with_context(|| format!("the drive at {target} refused the reset"))?;
    Ok(link)
}

/// `xytune run`: exit status 0 when done, 3 on a safety stop.
pub fn run(args: &RunArgs) -> Result<ExitCode> {
    if let Some(trials) = args.trials {
        return super::trials::run_trials(args, trials);
    }
    if args.ilc_out.is_some() {
        return Err(InvalidInput("--ilc-out needs --trials".into()).into());
    }
    let s = load_scenario(&args.scenario)?;
    let stage = parse_stage(&args.stage)?;
    let limits = super::limits::for_run(&s, args.limits.as_deref())?;
    let mut lp = SupervisedLoop::new(&s, limits).map_err(setup_error)?;
    if let Some(path) = &args.ilc_from {
        let mut learner = Learner::new(&with_ilc(&s)).map_err(anyhow::Error::from)?;
        super::trials::resume(&mut learner, &s, path)?;
        lp.set_feedforward(learner.feedforward().clone());
    }
    if args.lockstep && !matches!(stage, StageArg::Sim) {
        return Err(InvalidInput("--lockstep needs --stage sim".into()).into());
    }
    if args.realtime {
        host::request_realtime();
    }
    let period = Duration::from_secs_f64(s.control_period);
    let spin = (period / 4).min(Duration::from_micros(500));
    let mut opts = RunOptions::new(s.steps());
    opts.max_overruns = args.max_overruns;
    opts.operator = Some(host::operator_presses());
    let enable = |lp: &mut SupervisedLoop| {
        lp.enable()
            .map_err(|e| anyhow::anyhow!("cannot enable the supervisor: {e}"))
    };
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
            enable(&mut lp)?;
            let r = stage_run::run(&mut lp, &mut link, clock, &opts);
            (r, Some(link.link_stats()))
        }
    };
    let m = report::metrics(&s, &report.trace, ScoringWindow::default())?;
    let provenance = Provenance::of_this_process(limits);
    let log_dir = match &args.log {
        Some(root) => {
            let summary = RunSummary::new(&args.stage, &s, &m, &report, link, None)
                .with_provenance(&provenance);
            let json = serde_json::to_string_pretty(&summary)?;
            let dir =
                runlog::write_run_log(root, &s.to_token(), &report.trace, &report.events, &json)
                    .with_context(|| {
                        format!("cannot write the run log under {}", root.display())
                    })?;
            Some(dir.display().to_string())
        }
        None => None,
    };
    let summary =
        RunSummary::new(&args.stage, &s, &m, &report, link, log_dir).with_provenance(&provenance);
    if args.json {
        report::print_json(&summary)?;
    } else {
        report::print_run(&s, &m, &report, &summary);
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

/// `s` with an `ilc` section, so that a feed-forward saved by a series can be checked
/// against it: its own, or one bounded by the plant's current limit when it has none.
pub(crate) fn with_ilc(s: &Scenario) -> Scenario {
    let mut s = s.clone();
    let bound = s.plant.current_limit;
    s.ilc.get_or_insert_with(|| xytune_core::ilc::IlcSpec {
        bound,
        ..Default::default()
    });
    s
}
