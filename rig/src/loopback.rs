//! An in-memory wire between the host link and a [`Drive`] on a [`MockClock`], for lockstep
//! tests: frames take a fixed latency each way, the drive runs its watchdog and its own
//! steps at their exact virtual times, and waiting for a reply moves virtual time.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::io;
use std::rc::Rc;
use std::time::Duration;

use crate::clock::{Clock, MockClock};
use crate::emulator::Drive;
use crate::link::Transport;

#[derive(Debug)]
struct Net {
    clock: MockClock,
    drive: Drive,
    latency: Duration,
    to_drive: VecDeque<(Duration, Vec<u8>)>,
    to_host: VecDeque<(Duration, Vec<u8>)>,
    connected: bool,
}

impl Net {
    fn next_drive_event(&self) -> Duration {
        let d = self.drive.next_event();
        match self.to_drive.front() {
            Some((t, _)) => d.min(*t),
            None => d,
        }
    }

    /// Process drive-side events due at or before `t`, in time order.
    fn run_until(&mut self, t: Duration) {
        loop {
            let next = self.next_drive_event();
            if next > t {
                return;
            }
            self.drive_event(next);
        }
    }

    fn drive_event(&mut self, at: Duration) {
        match self.to_drive.front() {
            Some((arrival, _)) if *arrival <= self.drive.next_event() => {
                let Some((arrival, frame)) = self.to_drive.pop_front() else {
                    return;
                };
                if let Some(reply) = self.drive.on_datagram(&frame, arrival) {
                    if self.connected {
                        self.to_host
                            .push_back((arrival + self.latency, reply.to_vec()));
                    }
                }
            }
            _ => self.drive.poll(at),
        }
    }
}

/// The shared in-memory network. Cloning shares it.
#[derive(Debug, Clone)]
pub struct Loopback {
    net: Rc<RefCell<Net>>,
}

impl Loopback {
    /// A network to `drive` with `latency` each way, on `clock`.
    pub fn new(drive: Drive, clock: MockClock, latency: Duration) -> Self {
        Loopback {
            net: Rc::new(RefCell::new(Net {
                clock,
                drive,
                latency,
                to_drive: VecDeque::new(),
                to_host: VecDeque::new(),
                connected: true,
            })),
        }
    }

    /// The host end.
    pub fn transport(&self) -> LoopbackTransport {
        LoopbackTransport { net: self.clone() }
    }

    /// Look at (or change) the drive, after running it up to the present.
    pub fn with_drive<R>(&self, f: impl FnOnce(&mut Drive) -> R) -> R {
        let mut net = self.net.borrow_mut();
        let now = net.clock.now();
        net.run_until(now);
        f(&mut net.drive)
    }

    /// Run the drive side up to the clock's present (watchdog, own steps, deliveries).
    pub fn settle(&self) {
        self.with_drive(|_| ());
    }

    /// Unplug (false) or plug back (true) the cable: while unplugged, frames in either
    /// direction vanish.
    pub fn set_connected(&self, connected: bool) {
        let mut net = self.net.borrow_mut();
        let now = net.clock.now();
        net.run_until(now);
        net.connected = connected;
        if !connected {
            net.to_drive.clear();
            net.to_host.clear();
        }
    }
}

/// The host end of a [`Loopback`].
#[derive(Debug, Clone)]
pub struct LoopbackTransport {
    net: Loopback,
}

impl Transport for LoopbackTransport {
    fn send(&mut self, frame: &[u8]) -> io::Result<()> {
        let mut net = self.net.net.borrow_mut();
        let now = net.clock.now();
        net.run_until(now);
        if net.connected {
            let at = now + net.latency;
            net.to_drive.push_back((at, frame.to_vec()));
        }
        Ok(())
    }

    fn recv(&mut self, buf: &mut [u8], deadline: Duration) -> io::Result<Option<usize>> {
        let mut net = self.net.net.borrow_mut();
        loop {
            let host_at = net.to_host.front().map(|(t, _)| *t);
            let drive_at = net.next_drive_event();
            let now = net.clock.now();
            if let Some(h) = host_at {
                if h <= drive_at && (h <= deadline || h <= now) {
                    net.clock.advance_to(h);
                    let Some((_, frame)) = net.to_host.pop_front() else {
                        continue;
                    };
                    let n = frame.len().min(buf.len());
                    buf[..n].copy_from_slice(&frame[..n]);
                    return Ok(Some(n));
                }
            }
            if drive_at <= deadline {
                net.clock.advance_to(drive_at);
                net.drive_event(drive_at);
                continue;
            }
            net.clock.advance_to(deadline);
            return Ok(None);
        }
    }
}
