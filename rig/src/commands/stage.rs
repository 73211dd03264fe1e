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
