//! The host side of the cyclic drive protocol: a [`Stage`] over any datagram [`Transport`].
//!
//! Each `write_command` sends one command frame and waits for its reply until the read
//! deadline (80 % of the period after sending); the next `read_feedback` returns that reply.
//! A cycle without a valid reply in time — lost, late, corrupt, or answering an older
//! command — is a bad cycle: the feedback is the last sample marked stale, and a
//! LinuxCNC-style error counter goes up by 2 (down by 1 per good cycle, never below 0); at
//! 10 the link is lost (latched until [`Stage::reset`]). Five bad cycles in a row lose the
//! link on the fifth; four do not.

use std::io;
use std::time::Duration;

use xytune_core::hw::{
    Capabilities, Command, ErrorKind, Feedback, Stage, StageError, StageStats, StopCategory, AXES,
};

use crate::clock::Clock;
use crate::wire::{
    self, CommandFrame, DecodeError, FeedbackFrame, CMD_ENABLE_X, CMD_ENABLE_Y, CMD_RESET,
    CMD_STOP, MAX_FRAME,
};

/// A datagram link to a drive.
pub trait Transport {
    /// Send one datagram.
    fn send(&mut self, frame: &[u8]) -> io::Result<()>;
    /// Receive one datagram into `buf`, waiting no later than `deadline` (time of the
    /// transport's clock); `Ok(None)` when nothing arrived in time. A datagram already
    /// waiting is returned even when the deadline has passed.
    fn recv(&mut self, buf: &mut [u8], deadline: Duration) -> io::Result<Option<usize>>;
}

impl<T: Transport + ?Sized> Transport for Box<T> {
    fn send(&mut self, frame: &[u8]) -> io::Result<()> {
        (**self).send(frame)
    }
    fn recv(&mut self, buf: &mut [u8], deadline: Duration) -> io::Result<Option<usize>> {
        (**self).recv(buf, deadline)
    }
}

/// Settings of the host link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkConfig {
    /// Control period.
    pub period: Duration,
    /// Read deadline as a fraction of the period (0.8).
    pub read_fraction: f64,
    /// Error-counter increment per bad cycle (2).
    pub bad_cost: u32,
    /// Error-counter decrement per good cycle (1).
    pub good_credit: u32,
    /// Counter value at which the link is lost (10).
    pub fault_at: u32,
    /// The drive's current limit per axis, A.
    pub current_limit: [f64; AXES],
    /// How long [`HostLink::connect`] tries before giving up.
    pub connect_timeout: Duration,
}

impl LinkConfig {
    /// The defaults for `period` and a drive limit of `current_limit` A.
    pub fn new(period: Duration, current_limit: f64) -> Self {
        LinkConfig {
            period,
            read_fraction: 0.8,
            bad_cost: 2,
            good_credit: 1,
            fault_at: 10,
            current_limit: [current_limit; AXES],
            connect_timeout: Duration::from_secs(1),
        }
    }

    /// The read deadline after sending.
    pub fn read_budget(&self) -> Duration {
        self.period.mul_f64(self.read_fraction.clamp(0.0, 1.0))
    }
}

/// Counters of the host link.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct LinkStats {
    /// Command frames sent.
    pub sent: u64,
    /// Cycles with a valid reply in time.
    pub good: u64,
    /// Cycles without one.
    pub bad: u64,
    /// Bad cycles where nothing valid arrived before the deadline.
    pub timeouts: u64,
    /// Frames rejected by the CRC.
    pub corrupt: u64,
    /// Frames of the wrong length, magic, version, kind or reserved bits.
    pub malformed: u64,
    /// Valid frames answering an older command (late or reordered replies).
    pub stale: u64,
    /// Valid frames whose drive sequence number was not new (duplicates).
    pub duplicates: u64,
    /// Transport errors while receiving.
    pub io_errors: u64,
    /// Current error counter.
    pub error_counter: u32,
    /// Highest error counter seen.
    pub max_error_counter: u32,
    /// Longest run of consecutive bad cycles.
    pub max_bad_run: u32,
}

/// A host-link failure, with its kind.
#[derive(Debug, thiserror::Error)]
#[error("{kind:?}: {message}")]
pub struct LinkError {
    /// Kind.
    pub kind: ErrorKind,
    /// Details.
    pub message: String,
}

impl LinkError {
    fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        LinkError {
            kind,
            message: message.into(),
        }
    }
}

impl StageError for LinkError {
    fn kind(&self) -> ErrorKind {
        self.kind
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Reply {
    Good(FeedbackFrame),
    Bad,
}

/// The host side of the drive protocol over transport `T` on clock `C`.
#[derive(Debug)]
pub struct HostLink<T, C> {
    transport: T,
    clock: C,
    config: LinkConfig,
    seq: u32,
    drive_seq: Option<u32>,
    pending: Option<Reply>,
    last: Feedback,
    stop_latched: bool,
    lost: bool,
    last_enable: bool,
    bad_run: u32,
    stats: LinkStats,
    stage_stats: StageStats,
}

impl<T: Transport, C: Clock> HostLink<T, C> {
    /// Open the link: send disabled zero-current frames once per period until the drive
    /// answers (at most `config.connect_timeout`).
    pub fn connect(transport: T, clock: C, config: LinkConfig) -> Result<Self, LinkError> {
        let mut link = HostLink {
            transport,
            clock,
            config,
            seq: 0,
            drive_seq: None,
            pending: None,
            last: Feedback::default(),
            stop_latched: false,
            lost: false,
            last_enable: false,
            bad_run: 0,
            stats: LinkStats::default(),
            stage_stats: StageStats::default(),
        };
        let give_up = link.clock.now() + config.connect_timeout;
        loop {
            let start = link.clock.now();
            if let Reply::Good(f) = link.exchange(CommandFrame::default())? {
                link.accept(&f);
                link.pending = Some(Reply::Good(f));
                return Ok(link);
            }
            if link.clock.now() >= give_up {
                return Err(LinkError::new(
                    ErrorKind::Timeout,
                    format!(
                        "no drive answered within {} ms",
                        config.connect_timeout.as_millis()
                    ),
                ));
            }
            link.clock.sleep_until(start + config.period);
        }
    }

    /// The position in the drive's last good feedback frame (the one `connect` waited for,
    /// before any run), m.
    pub fn last_position(&self) -> [f64; AXES] {
        self.last.pos
    }

    /// Link counters.
    pub fn link_stats(&self) -> LinkStats {
        self.stats
    }

    /// The transport.
    pub fn transport(&self) -> &T {
        &self.transport
    }

    /// The transport, mutably.
    pub fn transport_mut(&mut self) -> &mut T {
        &mut self.transport
    }

    /// Send `frame` with the next sequence number and wait for its reply until the read
    /// deadline.
    fn exchange(&mut self, mut frame: CommandFrame) -> Result<Reply, LinkError> {
        self.seq = self.seq.wrapping_add(1);
        frame.seq = self.seq;
        let bytes = frame.encode();
        let sent_at = self.clock.now();
        self.transport
            .send(&bytes)
            .map_err(|e| LinkError::new(ErrorKind::Other, format!("send: {e}")))?;
        self.stats.sent += 1;
        self.stage_stats.commands += 1;
        let deadline = sent_at + self.config.read_budget();
        let mut buf = [0u8; MAX_FRAME + 1];
        loop {
            let n = match self.transport.recv(&mut buf, deadline) {
                Ok(Some(n)) => n,
                Ok(None) => {
                    self.stats.timeouts += 1;
                    return Ok(Reply::Bad);
                }
                Err(_) => {
                    self.stats.io_errors += 1;
                    if self.clock.now() >= deadline {
                        return Ok(Reply::Bad);
                    }
                    continue;
                }
            };
            match FeedbackFrame::decode(&buf[..n]) {
                Err(DecodeError::Checksum { .. }) => self.stats.corrupt += 1,
                Err(_) => self.stats.malformed += 1,
                Ok(f) if f.echo != self.seq => self.stats.stale += 1,
                Ok(f) if self.drive_seq.is_some_and(|d| !wire::seq_newer(f.seq, d)) => {
                    self.stats.duplicates += 1
                }
                Ok(f) => return Ok(Reply::Good(f)),
            }
        }
    }

    fn accept(&mut self, f: &FeedbackFrame) {
        self.drive_seq = Some(f.seq);
        self.last = Feedback {
            pos: [
                wire::nm_to_position(f.position_nm[0]),
                wire::nm_to_position(f.position_nm[1]),
            ],
            enabled: f.enabled(),
            faulted: f.faulted(),
            fresh: true,
            tick: Some(f.tick),
        };
    }

    fn flags(&self, enable: bool) -> u16 {
        let mut flags = 0;
        if enable {
            flags |= CMD_ENABLE_X | CMD_ENABLE_Y;
        }
        if self.stop_latched {
            flags |= CMD_STOP;
        }
        flags
    }
}

impl<T: Transport, C: Clock> Stage for HostLink<T, C> {
    type Error = LinkError;

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            current_limit: self.config.current_limit,
            resolution: 1e-9,
            simulated: false,
        }
    }

    fn read_feedback(&mut self) -> Result<Feedback, Self::Error> {
        if self.lost {
            return Err(LinkError::new(ErrorKind::LinkLost, "link lost (latched)"));
        }
        match self.pending.take() {
            Some(Reply::Good(f)) => {
                self.accept(&f);
                self.stats.good += 1;
                self.bad_run = 0;
                self.stats.error_counter = self
                    .stats
                    .error_counter
                    .saturating_sub(self.config.good_credit);
                self.stage_stats.feedbacks += 1;
                Ok(self.last)
            }
            Some(Reply::Bad) | None => {
                self.stats.bad += 1;
                self.stage_stats.errors += 1;
                self.bad_run += 1;
                self.stats.max_bad_run = self.stats.max_bad_run.max(self.bad_run);
                self.stats.error_counter += self.config.bad_cost;
                self.stats.max_error_counter =
                    self.stats.max_error_counter.max(self.stats.error_counter);
                if self.stats.error_counter >= self.config.fault_at {
                    self.lost = true;
                    return Err(LinkError::new(
                        ErrorKind::LinkLost,
                        format!(
                            "error counter reached {} after {} bad cycles in a row",
                            self.stats.error_counter, self.bad_run
                        ),
                    ));
                }
                Ok(Feedback {
                    fresh: false,
                    ..self.last
                })
            }
        }
    }

    fn write_command(&mut self, cmd: &Command) -> Result<(), Self::Error> {
        let mut current_ua = [0i32; AXES];
        if cmd.enable {
            for (i, (ua, a)) in current_ua.iter_mut().zip(cmd.current).enumerate() {
                let lim = self.config.current_limit[i];
                let a = if a.is_finite() { a.clamp(-lim, lim) } else { a };
                *ua = wire::current_to_ua(i, a)
                    .map_err(|e| LinkError::new(ErrorKind::InvalidCommand, e.to_string()))?;
            }
        }
        self.last_enable = cmd.enable;
        let frame = CommandFrame {
            seq: 0,
            current_ua,
            flags: self.flags(cmd.enable),
        };
        self.pending = Some(self.exchange(frame)?);
        Ok(())
    }

    fn stop(&mut self, category: StopCategory) -> Result<(), Self::Error> {
        if category != StopCategory::Cat2 {
            self.stop_latched = true;
        }
        Ok(())
    }

    fn reset(&mut self) -> Result<(), Self::Error> {
        if self.last_enable {
            return Err(LinkError::new(
                ErrorKind::InvalidCommand,
                "reset refused: disable both axes first",
            ));
        }
        let frame = CommandFrame {
            seq: 0,
            current_ua: [0; AXES],
            flags: CMD_RESET,
        };
        match self.exchange(frame)? {
            Reply::Good(f) if !f.faulted() && f.status & wire::ST_STOPPED == 0 => {
                self.accept(&f);
                self.pending = Some(Reply::Good(f));
                self.stop_latched = false;
                self.lost = false;
                self.bad_run = 0;
                self.stats.error_counter = 0;
                Ok(())
            }
            Reply::Good(f) => {
                self.accept(&f);
                Err(LinkError::new(
                    ErrorKind::DriveFault,
                    format!("the drive kept its latch (status {:#06x})", f.status),
                ))
            }
            Reply::Bad => Err(LinkError::new(
                ErrorKind::Timeout,
                "no reply to the reset frame",
            )),
        }
    }

    fn statistics(&self) -> StageStats {
        self.stage_stats
    }
}
