//! `xytune emulate`: the simulated stage served behind the UDP drive protocol.

use std::io::Write as _;
use std::net::UdpSocket;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Result;
use xytune_core::presets;
use xytune_rig::clock::MonotonicClock;
use xytune_rig::emulator::{self, Drive, DriveConfig};
use xytune_rig::simulated_stage;

use crate::cli::EmulateArgs;
use crate::host;
use crate::input::{load_scenario, InvalidInput};

/// `xytune emulate`: serve until Ctrl-C.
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
    if let Some(n) = args.loop_delay {
        s.loop_delay = n;
        s.validate()
            .map_err(|e| InvalidInput(format!("--loop-delay {n}: {}", e.message)))?;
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
        host::request_realtime();
    }
    println!("listening on {}", socket.local_addr()?);
    let _ = std::io::stdout().flush();
    let clock = MonotonicClock::new(Duration::ZERO);
    let drive = Drive::new(stage, config, xytune_rig::clock::Clock::now(&clock));
    let stop = host::stop_flag();
    let drive = emulator::serve(&socket, drive, &clock, &stop)?;
    eprintln!("xytune emulate: {:?}", drive.stats());
    Ok(ExitCode::SUCCESS)
}
