//! What `xytune run` and `xytune run --trials` share: the `--stage` argument, the drive over
//! UDP, setup errors, the safety-stop exit status and reading a saved feed-forward.

use std::path::Path;
use std::time::Duration;

use anyhow::{Context as _, Result};
use xytune_core::ilc::trials::Learner;
use xytune_core::ilc::FeedForward;
use xytune_core::scenario::Scenario;
use xytune_core::supervised::SetupError;
use xytune_rig::clock::MonotonicClock;
use xytune_rig::link::{HostLink, LinkConfig};
use xytune_rig::stage_trials::SavedFeedForward;
use xytune_rig::udp::{self, UdpTransport};

use crate::input::{read_capped, InvalidInput};
use crate::report::MoveReport;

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

/// Largest saved feed-forward read, bytes (two axes of the longest run, as JSON).
const MAX_FEEDFORWARD_LEN: usize = 32 * 1024 * 1024;

/// Start `learner` (a series of `s`) from the feed-forward saved in `path`; the trials it
/// was learned over.
pub(crate) fn resume(learner: &mut Learner, s: &Scenario, path: &Path) -> Result<u32> {
    let text = read_capped(path, MAX_FEEDFORWARD_LEN)?;
    let bad = |e: String| InvalidInput(format!("--ilc-from {}: {e}", path.display()));
    let saved = SavedFeedForward::from_json(&text, s).map_err(bad)?;
    learner
        .resume_from(FeedForward { u: saved.u }, saved.trials_learned)
        .map_err(bad)?;
    Ok(saved.trials_learned)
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

/// Move `stage`, found at `from`, to `to` (m) with `s`'s controller under `limits`, paced by
/// `clock`: `None` when it is already there. A target or a stage outside the soft limits is
/// refused before anything moves (exit status 2).
pub(crate) fn move_stage<S: xytune_core::hw::Stage, C: xytune_rig::clock::Clock>(
    s: &Scenario,
    stage: &mut S,
    from: [f64; 2],
    to: [f64; 2],
    limits: xytune_core::safety::SafetyLimits,
    clock: C,
    opts: &xytune_rig::stage_run::RunOptions,
) -> Result<Option<MoveReport>> {
    let Some(mv) = xytune_core::approach::approach(s, from, to, &limits)
        .map_err(|e| InvalidInput(format!("cannot move there safely: {e}")))?
    else {
        return Ok(None);
    };
    let mut lp = xytune_core::supervised::SupervisedLoop::new(&mv, limits).map_err(setup_error)?;
    lp.enable()
        .map_err(|e| anyhow::anyhow!("cannot enable the supervisor: {e}"))?;
    // The move is not the run: it is not streamed into the run's log.
    let opts = xytune_rig::stage_run::RunOptions {
        steps: mv.steps(),
        log: None,
        ..opts.clone()
    };
    let r = xytune_rig::stage_run::run(&mut lp, stage, clock, &opts);
    let t = &r.trace;
    let final_error_um = match (t.ex.last(), t.ey.last()) {
        (Some(x), Some(y)) if r.stop.is_none() => x.hypot(*y) * 1e6,
        _ => f64::NAN,
    };
    Ok(Some(MoveReport {
        from_mm: from.map(|v| v * 1e3),
        to_mm: to.map(|v| v * 1e3),
        distance_mm: (to[0] - from[0]).hypot(to[1] - from[1]) * 1e3,
        duration_s: mv.duration,
        final_error_um,
        stop: r.stop_message.clone(),
    }))
}

/// What `xytune run` (and `run --trials`) asks of the host and the run: SCHED_FIFO, locked
/// memory and the CPU on a real clock, as the flags say; options for a run of `s` (its
/// steps, the overrun policy, Ctrl-C/SIGTERM/SIGHUP as operator stops); and how long the
/// clock spins before each deadline.
pub(crate) fn run_options(
    args: &crate::cli::RunArgs,
    s: &Scenario,
) -> (xytune_rig::stage_run::RunOptions, Duration) {
    if !args.lockstep {
        crate::host::prepare_realtime(args.no_realtime, args.cpu);
    }
    let period = Duration::from_secs_f64(s.control_period);
    let spin = (period / 4).min(Duration::from_micros(500));
    let mut opts = xytune_rig::stage_run::RunOptions::new(s.steps());
    opts.max_overruns = args.max_overruns;
    opts.operator = Some(crate::host::operator_presses());
    (opts, spin)
}
