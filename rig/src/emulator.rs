//! The drive side of the protocol: the core's simulated stage behind the wire format, with
//! the drive's command watchdog and fault latches. [`Drive`] is a pure state machine fed
//! with datagrams and the time; [`serve`] runs it on a UDP socket in real time (the
//! `xytune emulate` subcommand), and the lockstep tests run it on a mock clock.
//!
//! Timing: every applied command advances the plant by one period (zero-order hold), and
//! the reply carries the position sampled after it. When no command arrives for 1.5
//! periods, the drive advances on its own clock every period, holding the last command (a
//! command arriving after its period was stepped that way is applied without another step)
//! — until the watchdog (no valid command for 5 ms) sets the current to zero, disables both
//! axes and latches a fault that only a reset frame with both axes disabled clears.

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use xytune_core::hw::{Command, Stage as _, AXES};
use xytune_core::sim_stage::SimStage;

use crate::clock::Clock;
use crate::wire::{
    self, CommandFrame, DecodeError, FeedbackFrame, CMD_ENABLE_X, CMD_ENABLE_Y, CMD_RESET,
    CMD_STOP, MAX_FRAME, ST_ENABLED_X, ST_ENABLED_Y, ST_ENCODER_FAULT, ST_FAULT, ST_STOPPED,
    ST_WATCHDOG,
};

/// Drive settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveConfig {
    /// Servo period (the plant advances by this much per step).
    pub period: Duration,
    /// No valid command for longer than this: zero force, disable, latch.
    pub watchdog: Duration,
    /// The drive's own current limit, A.
    pub current_limit: f64,
}

impl DriveConfig {
    /// A drive with `period`, a 5 ms watchdog and a `current_limit` A limit. (At periods
    /// over 1 ms use [`DriveConfig::watchdog_for`].)
    pub fn new(period: Duration, current_limit: f64) -> Self {
        DriveConfig {
            period,
            watchdog: Duration::from_millis(5),
            current_limit,
        }
    }
}

impl DriveConfig {
    /// The watchdog for a servo period: 5 ms, or 5.5 periods when that is longer, so the
    /// drive never trips before the host's error counter could lose the link (5 bad
    /// cycles) plus half a period of jitter.
    pub fn watchdog_for(period: Duration) -> Duration {
        Duration::from_millis(5).max(period.mul_f64(5.5))
    }
}

/// Latched drive faults.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveFault {
    /// The command watchdog expired.
    Watchdog,
    /// The encoder produced a non-finite or out-of-range position.
    Encoder,
}

/// Drive counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct DriveStats {
    /// Datagrams received.
    pub frames: u64,
    /// Commands applied.
    pub applied: u64,
    /// Frames rejected by the CRC.
    pub corrupt: u64,
    /// Frames rejected for length, magic, version, kind or reserved bits.
    pub malformed: u64,
    /// Valid commands not newer than the last applied one (duplicates, reordered).
    pub stale: u64,
    /// Plant steps taken on the drive's own clock.
    pub self_steps: u64,
    /// Commands that arrived after the drive had stepped their period on its own.
    pub late: u64,
    /// Watchdog trips.
    pub watchdog_trips: u64,
    /// Resets honoured.
    pub resets: u64,
    /// Enabling commands ignored because a fault or stop was latched.
    pub ignored_while_latched: u64,
    /// Valid commands from another host refused while a session held the drive.
    pub foreign_refused: u64,
}

/// The drive: a simulated stage behind the wire protocol.
#[derive(Debug, Clone)]
pub struct Drive {
    stage: SimStage,
    config: DriveConfig,
    applied_seq: Option<u32>,
    held: [f64; AXES],
    enable: bool,
    fault: Option<DriveFault>,
    stopped: bool,
    last_valid: Option<Duration>,
    last_step: Duration,
    self_stepping: bool,
    self_steps: u32,
    tick: u32,
    seq: u32,
    fault_time: Option<Duration>,
    stats: DriveStats,
    applied_log: Option<Vec<u32>>,
}

impl Drive {
    /// A drive around `stage` (which must have been built with `config.period`), at time
    /// `now`.
    pub fn new(stage: SimStage, config: DriveConfig, now: Duration) -> Self {
        Drive {
            stage,
            config,
            applied_seq: None,
            held: [0.0; AXES],
            enable: false,
            fault: None,
            stopped: false,
            last_valid: None,
            last_step: now,
            self_stepping: false,
            self_steps: 0,
            tick: 0,
            seq: 0,
            fault_time: None,
            stats: DriveStats::default(),
            applied_log: None,
        }
    }

    /// A new host session (another peer address): forget the last applied sequence
    /// number, so the new host's numbering is accepted. Latches are kept.
    pub fn new_session(&mut self) {
        self.applied_seq = None;
    }

    /// Whether a host's session holds the drive at `now`: the drive is enabled and its
    /// watchdog has not expired. While it does, no other host may take it over.
    pub fn session_held(&self, now: Duration) -> bool {
        self.enable
            && self
                .last_valid
                .is_some_and(|t| now.saturating_sub(t) <= self.config.watchdog)
    }

    /// Count a valid command refused because another host's session holds the drive.
    pub fn refuse_foreign(&mut self) {
        self.stats.foreign_refused += 1;
    }

    /// Keep the sequence number of every applied command (for tests).
    pub fn record_applied(&mut self) {
        self.applied_log = Some(Vec::new());
    }

    /// Sequence numbers applied so far, if recording.
    pub fn applied_log(&self) -> Option<&[u32]> {
        self.applied_log.as_deref()
    }

    /// The simulated stage.
    pub fn stage(&self) -> &SimStage {
        &self.stage
    }

    /// Counters.
    pub fn stats(&self) -> DriveStats {
        self.stats
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<DriveFault> {
        self.fault
    }

    /// When the watchdog last tripped (drive clock).
    pub fn fault_time(&self) -> Option<Duration> {
        self.fault_time
    }

    /// When the last valid command arrived.
    pub fn last_valid(&self) -> Option<Duration> {
        self.last_valid
    }

    /// Whether a fault or stop is latched.
    pub fn latched(&self) -> bool {
        self.fault.is_some() || self.stopped
    }

    /// The current the plant is being driven with now, A.
    pub fn applied_current(&self) -> [f64; AXES] {
        if self.live() {
            self.held
        } else {
            [0.0; AXES]
        }
    }

    fn live(&self) -> bool {
        self.enable && !self.latched()
    }

    /// The next time [`Drive::poll`] has something to do.
    pub fn next_event(&self) -> Duration {
        let step = self.next_self_step();
        match self.watchdog_expiry() {
            Some(w) => step.min(w + Duration::from_nanos(1)),
            None => step,
        }
    }

    fn next_self_step(&self) -> Duration {
        let p = self.config.period;
        if self.self_stepping {
            self.last_step + p
        } else {
            self.last_step + p + p / 2
        }
    }

    fn watchdog_expiry(&self) -> Option<Duration> {
        match self.last_valid {
            Some(t) if self.live() => Some(t + self.config.watchdog),
            _ => None,
        }
    }

    /// Run the watchdog and the drive's own steps up to `now`.
    pub fn poll(&mut self, now: Duration) {
        loop {
            let step_at = self.next_self_step();
            if let Some(w) = self.watchdog_expiry() {
                if w < now && w < step_at {
                    self.trip_watchdog(w);
                    continue;
                }
            }
            if step_at > now {
                return;
            }
            self.step(step_at);
            self.self_stepping = true;
            self.self_steps = self.self_steps.saturating_add(1);
            self.stats.self_steps += 1;
        }
    }

    fn trip_watchdog(&mut self, at: Duration) {
        self.fault = Some(DriveFault::Watchdog);
        self.fault_time = Some(at);
        self.enable = false;
        self.held = [0.0; AXES];
        self.stats.watchdog_trips += 1;
    }

    fn step(&mut self, at: Duration) {
        let cmd = Command {
            current: self.applied_current(),
            enable: self.live(),
        };
        // The simulated stage only errs on non-finite currents, which integers cannot be.
        let _ = self.stage.write_command(&cmd);
        self.last_step = at;
        self.tick = self.tick.wrapping_add(1);
    }

    /// Handle one datagram received at `now`; returns the reply to send, if any.
    pub fn on_datagram(&mut self, bytes: &[u8], now: Duration) -> Option<[u8; wire::FEEDBACK_LEN]> {
        self.poll(now);
        self.stats.frames += 1;
        let frame = match CommandFrame::decode(bytes) {
            Ok(f) => f,
            Err(DecodeError::Checksum { .. }) => {
                self.stats.corrupt += 1;
                return None;
            }
            Err(_) => {
                self.stats.malformed += 1;
                return None;
            }
        };
        if self
            .applied_seq
            .is_some_and(|last| !wire::seq_newer(frame.seq, last))
        {
            // A duplicate or an older, reordered command: never applied.
            self.stats.stale += 1;
            return None;
        }
        // Commands the host sent since the last applied one that never arrived (lost);
        // the drive's own steps stood in for them. More own steps than lost commands means
        // this command is late, not lost: its period was already stepped, so apply it
        // without stepping again (the plant never runs ahead of real time).
        let missing = self
            .applied_seq
            .map_or(0, |last| frame.seq.wrapping_sub(last).saturating_sub(1));
        let late = self.self_steps > missing;
        self.apply(&frame, now);
        if late {
            self.stats.late += 1;
        } else {
            self.step(now);
        }
        self.self_stepping = false;
        self.self_steps = 0;
        Some(self.feedback(frame.seq).encode())
    }

    fn apply(&mut self, f: &CommandFrame, now: Duration) {
        self.applied_seq = Some(f.seq);
        if let Some(log) = &mut self.applied_log {
            log.push(f.seq);
        }
        self.stats.applied += 1;
        self.last_valid = Some(now);
        let any_enable = f.flags & (CMD_ENABLE_X | CMD_ENABLE_Y) != 0;
        if f.flags & CMD_RESET != 0 && !any_enable && self.latched() {
            self.fault = None;
            self.stopped = false;
            self.stats.resets += 1;
        }
        if f.flags & CMD_STOP != 0 {
            self.stopped = true;
        }
        let want = f.enabled();
        if want && self.latched() {
            self.stats.ignored_while_latched += 1;
        }
        self.enable = want && !self.latched();
        let lim = self.config.current_limit;
        for (h, ua) in self.held.iter_mut().zip(f.current_ua) {
            *h = wire::ua_to_current(ua).clamp(-lim, lim);
        }
        if !self.enable {
            self.held = [0.0; AXES];
        }
    }

    fn feedback(&mut self, echo: u32) -> FeedbackFrame {
        let pos = self
            .stage
            .read_feedback()
            .map(|f| f.pos)
            .unwrap_or_default();
        let mut nm = [0i64; AXES];
        for (i, (n, p)) in nm.iter_mut().zip(pos).enumerate() {
            match wire::position_to_nm(i, p) {
                Ok(v) => *n = v,
                Err(_) => {
                    self.fault = Some(DriveFault::Encoder);
                    self.enable = false;
                }
            }
        }
        let mut status = 0;
        if self.live() {
            status |= ST_ENABLED_X | ST_ENABLED_Y;
        }
        match self.fault {
            Some(DriveFault::Watchdog) => status |= ST_FAULT | ST_WATCHDOG,
            Some(DriveFault::Encoder) => status |= ST_FAULT | ST_ENCODER_FAULT,
            None => {}
        }
        if self.stopped {
            status |= ST_STOPPED;
        }
        self.seq = self.seq.wrapping_add(1);
        FeedbackFrame {
            seq: self.seq,
            echo,
            position_nm: nm,
            status,
            tick: self.tick,
        }
    }
}

/// What the drive does with a datagram from `src`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Admit {
    /// The session's own host (or an invalid frame, which the drive rejects anyway).
    Same,
    /// A valid command from another host while no session holds the drive: a new session.
    New,
    /// A valid command from another host while a session holds the drive: refused.
    Refused,
}

/// The session rule: the drive answers only `peer` while `held` (enabled, watchdog not
/// expired); a valid command from another address starts a new session only once it is not.
pub fn admit(peer: Option<SocketAddr>, src: SocketAddr, valid: bool, held: bool) -> Admit {
    if peer == Some(src) || !valid {
        Admit::Same
    } else if held {
        Admit::Refused
    } else {
        Admit::New
    }
}

/// Serve `drive` on `socket` in real time until `stop` is set. Prints nothing; returns
/// the drive for its statistics.
pub fn serve<C: Clock>(
    socket: &UdpSocket,
    mut drive: Drive,
    clock: &C,
    stop: &AtomicBool,
) -> io::Result<Drive> {
    socket.set_nonblocking(true)?;
    let mut buf = [0u8; MAX_FRAME + 1];
    let granularity = Duration::from_micros(50);
    let mut peer: Option<SocketAddr> = None;
    while !stop.load(Ordering::Relaxed) {
        match socket.recv_from(&mut buf) {
            Ok((n, src)) => {
                let now = clock.now();
                let valid = CommandFrame::decode(&buf[..n]).is_ok();
                match admit(peer, src, valid, drive.session_held(now)) {
                    Admit::Same => {}
                    Admit::New => {
                        peer = Some(src);
                        drive.new_session();
                    }
                    Admit::Refused => {
                        // One host per drive: no reply, nothing applied, counted.
                        drive.refuse_foreign();
                        continue;
                    }
                }
                if let Some(reply) = drive.on_datagram(&buf[..n], now) {
                    // A host that went away is the watchdog's business, not an error here.
                    let _ = socket.send_to(&reply, src);
                }
                continue;
            }
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::ConnectionRefused
                        | io::ErrorKind::ConnectionReset
                        | io::ErrorKind::Interrupted
                ) => {}
            Err(e) => return Err(e),
        }
        let now = clock.now();
        drive.poll(now);
        let next = drive.next_event();
        let wait = next.saturating_sub(now).min(granularity);
        std::thread::sleep(wait.max(Duration::from_micros(10)));
    }
    Ok(drive)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use xytune_core::presets;

    fn drive() -> Drive {
        let s = presets::reproduction();
        let stage = crate::simulated_stage(&s).unwrap();
        Drive::new(
            stage,
            DriveConfig::new(Duration::from_millis(1), 3.0),
            Duration::ZERO,
        )
    }

    #[test]
    fn one_host_holds_an_enabled_drive_until_it_disables_or_its_watchdog_expires() {
        let a: SocketAddr = "127.0.0.1:4000".parse().unwrap();
        let b: SocketAddr = "127.0.0.1:4001".parse().unwrap();
        assert_eq!(admit(None, a, true, false), Admit::New);
        assert_eq!(admit(Some(a), a, true, true), Admit::Same);
        assert_eq!(admit(Some(a), b, true, true), Admit::Refused);
        assert_eq!(
            admit(Some(a), b, false, true),
            Admit::Same,
            "garbage is rejected as such"
        );
        assert_eq!(admit(Some(a), b, true, false), Admit::New);
        // The drive's side: enabled and fed, the session holds; past the watchdog it does not.
        let mut d = drive();
        let ms = Duration::from_millis;
        assert!(!d.session_held(ms(0)), "not enabled");
        d.on_datagram(&cmd(1, 0, CMD_ENABLE_X | CMD_ENABLE_Y), ms(1));
        assert!(d.session_held(ms(2)));
        assert!(d.session_held(ms(6)));
        assert!(!d.session_held(ms(7)), "the watchdog (5 ms) has expired");
        d.on_datagram(&cmd(2, 0, 0), ms(3));
        assert!(!d.session_held(ms(4)), "disabled by its host");
        d.refuse_foreign();
        assert_eq!(d.stats().foreign_refused, 1);
    }

    fn cmd(seq: u32, ua: i32, flags: u16) -> [u8; wire::COMMAND_LEN] {
        CommandFrame {
            seq,
            current_ua: [ua, 0],
            flags,
        }
        .encode()
    }

    const EN: u16 = CMD_ENABLE_X | CMD_ENABLE_Y;
    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn watchdog_latches_until_a_reset_with_both_axes_disabled() {
        let mut d = drive();
        assert!(d.on_datagram(&cmd(1, 500_000, EN), MS).is_some());
        assert_eq!(d.applied_current(), [0.5, 0.0]);
        d.poll(MS * 7);
        assert_eq!(d.fault(), Some(DriveFault::Watchdog));
        assert_eq!(d.fault_time(), Some(MS * 6));
        assert_eq!(d.applied_current(), [0.0, 0.0]);
        // Enabling and reset-with-enable are both ignored.
        let r = d
            .on_datagram(&cmd(2, 500_000, EN | CMD_RESET), MS * 8)
            .unwrap();
        let f = FeedbackFrame::decode(&r).unwrap();
        assert!(f.faulted() && !f.enabled());
        assert_eq!(f.echo, 2);
        // Reset with both disabled clears; the next enabling command applies.
        let r = d.on_datagram(&cmd(3, 0, CMD_RESET), MS * 9).unwrap();
        assert!(!FeedbackFrame::decode(&r).unwrap().faulted());
        d.on_datagram(&cmd(4, 250_000, EN), MS * 10).unwrap();
        assert_eq!(d.applied_current(), [0.25, 0.0]);
    }

    #[test]
    fn older_or_repeated_commands_are_never_applied() {
        let mut d = drive();
        d.on_datagram(&cmd(10, 100_000, EN), MS).unwrap();
        assert!(d.on_datagram(&cmd(10, 900_000, EN), MS * 2).is_none());
        assert!(d.on_datagram(&cmd(9, 900_000, EN), MS * 2).is_none());
        assert_eq!(d.applied_current(), [0.1, 0.0]);
        assert_eq!(d.stats().stale, 2);
        let mut bad = cmd(11, 900_000, EN);
        bad[9] ^= 0x10;
        assert!(d.on_datagram(&bad, MS * 2).is_none());
        assert_eq!(d.stats().corrupt, 1);
        assert_eq!(d.applied_current(), [0.1, 0.0]);
    }

    #[test]
    fn the_stop_flag_latches_zero_force() {
        let mut d = drive();
        d.on_datagram(&cmd(1, 100_000, EN), MS).unwrap();
        let r = d.on_datagram(&cmd(2, 0, CMD_STOP), MS * 2).unwrap();
        assert!(FeedbackFrame::decode(&r).unwrap().status & ST_STOPPED != 0);
        d.on_datagram(&cmd(3, 100_000, EN), MS * 3).unwrap();
        assert_eq!(d.applied_current(), [0.0, 0.0]);
        assert_eq!(d.stats().ignored_while_latched, 1);
    }
}
