//! `xytune run` and `xytune emulate`: the stage driver and the stage emulator.

use std::io::Write as _;
use std::net::UdpSocket;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicU32};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context as _, Result};
use serde::Serialize;
use xytune_core::control_loop::ControlLoop;
use xytune_core::hw::StageStats;
use xytune_core::presets;
use xytune_core::safety::{SafetyLimits, StopEvent};
use xytune_core::scenario::Scenario;
use xytune_core::supervised::{SetupError, SupervisedLoop};
use xytune_rig::clock::{MockClock, MonotonicClock};
use xytune_rig::emulator::{self, Drive, DriveConfig};
use xytune_rig::link::{HostLink, LinkConfig, LinkStats};
use xytune_rig::realtime::{self, JitterStats};
use xytune_rig::runner::{self, RunOptions, RunReport};
use xytune_rig::udp::{self, UdpTransport};
use xytune_rig::{runlog, simulated_stage};

use crate::commands::{load_scenario, metrics, print_metrics, InvalidInput, MetricsReport};

/// A safety stop exits with this status.
pub const EXIT_SAFETY_STOP: u8 = 3;

/// Arguments of `xytune run`.
#[derive(Debug)]
pub struct RunArgs {
    pub stage: String,
    pub scenario: String,
    pub log: Option<PathBuf>,
    pub json: bool,
    pub limits: Option<PathBuf>,
    pub realtime: bool,
    pub lockstep: bool,
    pub max_overruns: u32,
}

/// Arguments of `xytune emulate`.
#[derive(Debug)]
pub struct EmulateArgs {
    pub listen: String,
    pub scenario: Option<String>,
    pub period_ms: Option<f64>,
    pub watchdog_ms: Option<f64>,
    pub realtime: bool,
}

enum StageArg {
    Sim,
    Udp(String),
}

fn parse_stage(arg: &str) -> Result<StageArg> {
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

fn setup_error(e: SetupError) -> anyhow::Error {
    match e {
        SetupError::Scenario(e) => e.into(),
        SetupError::Limits(e) => InvalidInput(e.to_string()).into(),
    }
}

fn limits_for(s: &Scenario, path: Option<&PathBuf>) -> Result<SafetyLimits> {
    match path {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| InvalidInput(format!("cannot read {}: {e}", p.display())))?;
            let l: SafetyLimits = serde_json::from_str(&text)
                .map_err(|e| InvalidInput(format!("invalid limits in {}: {e}", p.display())))?;
            l.validate().map_err(|e| InvalidInput(e.to_string()))?;
            Ok(l)
        }
        None => {
            let control = ControlLoop::new(s)?;
            Ok(SafetyLimits::for_scenario(s, control.plan()))
        }
    }
}

fn request_realtime() {
    let st = realtime::enable_realtime(80);
    for w in &st.warnings {
        eprintln!("xytune: warning: {w}");
    }
}

/// Ctrl-C presses, counted (first: category 1 stop, second: category 0).
fn operator_presses() -> Arc<AtomicU32> {
    let presses = Arc::new(AtomicU32::new(0));
    #[cfg(unix)]
    {
        let p = Arc::clone(&presses);
        if let Err(e) = ctrlc::set_handler(move || {
            p.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }) {
            eprintln!("xytune: warning: no Ctrl-C handler ({e})");
        }
    }
    presses
}

#[derive(Debug, Serialize)]
struct RunSummary<'a> {
    stage: &'a str,
    completed: bool,
    cycles: u64,
    metrics: MetricsReport,
    jitter: JitterStats,
    stop: Option<StopEvent>,
    stop_message: Option<String>,
    stage_stats: StageCounters,
    link: Option<LinkStats>,
    log: Option<String>,
}

#[derive(Debug, Serialize)]
struct StageCounters {
    commands: u64,
    feedbacks: u64,
    errors: u64,
}

impl From<StageStats> for StageCounters {
    fn from(s: StageStats) -> Self {
        StageCounters {
            commands: s.commands,
            feedbacks: s.feedbacks,
            errors: s.errors,
        }
    }
}

/// `xytune run`.
pub fn run(args: &RunArgs) -> Result<ExitCode> {
    let s = load_scenario(&args.scenario)?;
    let stage = parse_stage(&args.stage)?;
    let limits = limits_for(&s, args.limits.as_ref())?;
    let mut lp = SupervisedLoop::new(&s, limits).map_err(setup_error)?;
    if args.lockstep && !matches!(stage, StageArg::Sim) {
        return Err(InvalidInput("--lockstep needs --stage sim".into()).into());
    }
    if args.realtime {
        request_realtime();
    }
    let period = Duration::from_secs_f64(s.control_period);
    let spin = (period / 4).min(Duration::from_micros(500));
    let mut opts = RunOptions::new(s.steps());
    opts.max_overruns = args.max_overruns;
    opts.operator = Some(operator_presses());
    let enable = |lp: &mut SupervisedLoop| {
        lp.enable()
            .map_err(|e| anyhow::anyhow!("cannot enable the supervisor: {e}"))
    };
    let (report, link): (RunReport, Option<LinkStats>) = match &stage {
        StageArg::Sim => {
            let mut st = simulated_stage(&s)?;
            enable(&mut lp)?;
            let r = if args.lockstep {
                runner::run(&mut lp, &mut st, MockClock::new(), &opts)
            } else {
                runner::run(&mut lp, &mut st, MonotonicClock::new(spin), &opts)
            };
            (r, None)
        }
        StageArg::Udp(addr) => {
            let clock = MonotonicClock::new(spin);
            let target = udp::resolve(addr)
                .map_err(|e| InvalidInput(format!("--stage udp://{addr}: {e}")))?;
            let transport = UdpTransport::connect(target, clock)
                .with_context(|| format!("cannot open a UDP socket to {target}"))?;
            let mut link = HostLink::connect(
                transport,
                clock,
                LinkConfig::new(period, s.plant.current_limit),
            )
            .with_context(|| format!("no drive at udp://{target}"))?;
            // Starting a run is the operator's explicit reset: clear latched drive faults
            // with both axes disabled, then enable.
            xytune_core::hw::Stage::reset(&mut link)
                .with_context(|| format!("the drive at {target} refused the reset"))?;
            enable(&mut lp)?;
            let r = runner::run(&mut lp, &mut link, clock, &opts);
            (r, Some(link.link_stats()))
        }
    };
    let m = metrics(&s, &report.trace)?;
    let log_dir = match &args.log {
        Some(root) => {
            let summary = summary(args, &s, &m, &report, link, None);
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
    let summary = summary(args, &s, &m, &report, link, log_dir);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_metrics(&s, &m);
        let j = &report.jitter;
        println!(
            "jitter      {:10.1} µs median, {:.1} µs p99, {:.1} µs worst period error ({} cycles, {} overruns)",
            j.median_us, j.p99_us, j.worst_us, j.cycles, j.overruns
        );
        if let Some(l) = link {
            println!(
                "link        {:10} bad of {} cycles: {} timeouts, {} corrupt, {} stale, {} duplicate; error counter max {}",
                l.bad, l.good + l.bad, l.timeouts, l.corrupt, l.stale, l.duplicates, l.max_error_counter
            );
        }
        if let Some(d) = &summary.log {
            println!("log         {d}");
        }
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

fn summary<'a>(
    args: &'a RunArgs,
    s: &Scenario,
    m: &xytune_core::metrics::Metrics,
    report: &RunReport,
    link: Option<LinkStats>,
    log: Option<String>,
) -> RunSummary<'a> {
    RunSummary {
        stage: &args.stage,
        completed: report.stop.is_none(),
        cycles: report.cycles,
        metrics: MetricsReport::new(s, m),
        jitter: report.jitter,
        stop: report.stop,
        stop_message: report.stop.map(|e| e.to_string()),
        stage_stats: report.stage.into(),
        link,
        log,
    }
}

/// `xytune emulate`.
pub fn emulate(args: &EmulateArgs) -> Result<ExitCode> {
    let mut s = match &args.scenario {
        Some(a) => load_scenario(a)?,
        None => presets::reproduction(),
    };
    if let Some(ms) = args.period_ms {
        s.control_period = ms * 1e-3;
        s.substep = s.substep.min(s.control_period);
        s.validate()?;
    }
    let period = Duration::from_secs_f64(s.control_period);
    let watchdog = match args.watchdog_ms {
        Some(ms) if ms.is_finite() && ms > 0.0 && ms < 1e6 => Duration::from_secs_f64(ms * 1e-3),
        Some(ms) => {
            return Err(InvalidInput(format!("--watchdog-ms {ms}: must be positive")).into())
        }
        None => DriveConfig::watchdog_for(period),
    };
    let stage = simulated_stage(&s)?;
    let mut config = DriveConfig::new(period, s.plant.current_limit);
    config.watchdog = watchdog;
    let socket = UdpSocket::bind(&args.listen)
        .map_err(|e| InvalidInput(format!("--listen {}: {e}", args.listen)))?;
    if args.realtime {
        request_realtime();
    }
    println!("listening on {}", socket.local_addr()?);
    let _ = std::io::stdout().flush();
    let clock = MonotonicClock::new(Duration::ZERO);
    let drive = Drive::new(stage, config, xytune_rig::clock::Clock::now(&clock));
    let stop = Arc::new(AtomicBool::new(false));
    #[cfg(unix)]
    {
        let st = Arc::clone(&stop);
        if let Err(e) =
            ctrlc::set_handler(move || st.store(true, std::sync::atomic::Ordering::Relaxed))
        {
            eprintln!("xytune: warning: no Ctrl-C handler ({e})");
        }
    }
    let drive = emulator::serve(&socket, drive, &clock, &stop)?;
    eprintln!("xytune emulate: {:?}", drive.stats());
    Ok(ExitCode::SUCCESS)
}
