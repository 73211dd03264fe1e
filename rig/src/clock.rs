//! Clocks for the real-time loop, after embassy-time: one small trait with a monotonic
//! implementation for real runs and a mock whose time moves only when told, for lockstep
//! tests.
//!
//! # Contract
//!
//! - [`Clock::now`] is the time since the clock's epoch. It never decreases.
//! - [`Clock::sleep_until`] returns no earlier than its deadline (at once if the deadline has
//!   passed). A real clock may return later: that lateness is the loop's jitter.
//! - Clones share one timeline: a cloned [`MockClock`] sees every [`MockClock::advance`].
//! - A [`MockClock`] never blocks: `sleep_until` moves virtual time to the deadline.

use std::cell::Cell;
use std::rc::Rc;
use std::time::{Duration, Instant};

/// A source of monotonic time that can wait for a deadline.
pub trait Clock {
    /// Time since the clock's epoch.
    fn now(&self) -> Duration;
    /// Return once `now() >= deadline`.
    fn sleep_until(&self, deadline: Duration);
}

/// The host's monotonic clock: sleeps until shortly before a deadline, then spins.
#[derive(Debug, Clone, Copy)]
pub struct MonotonicClock {
    epoch: Instant,
    /// The epoch on CLOCK_MONOTONIC (what `Instant` reads on Linux), for absolute sleeps.
    #[cfg(target_os = "linux")]
    epoch_mono: Duration,
    spin: Duration,
}

impl MonotonicClock {
    /// A clock whose epoch is now and which spins for the last `spin` before a deadline
    /// (the OS sleep overshoots by ~0.1 ms typically and more under load).
    pub fn new(spin: Duration) -> Self {
        MonotonicClock {
            #[cfg(target_os = "linux")]
            epoch_mono: monotonic_now(),
            epoch: Instant::now(),
            spin,
        }
    }
}

/// CLOCK_MONOTONIC now.
#[cfg(target_os = "linux")]
fn monotonic_now() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    #[allow(unsafe_code)]
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe {
        libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts);
    }
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// Sleep until CLOCK_MONOTONIC reads `at`: an absolute deadline (TIMER_ABSTIME), so a late
/// wake-up does not push every later deadline back, retried when a signal interrupts it.
#[cfg(target_os = "linux")]
fn sleep_until_monotonic(at: Duration) {
    let ts = libc::timespec {
        tv_sec: at.as_secs() as libc::time_t,
        tv_nsec: at.subsec_nanos() as libc::c_long,
    };
    loop {
        #[allow(unsafe_code)]
        // SAFETY: `ts` is a valid timespec, the remainder pointer may be null with
        // TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            return;
        }
    }
}

impl Clock for MonotonicClock {
    fn now(&self) -> Duration {
        self.epoch.elapsed()
    }

    fn sleep_until(&self, deadline: Duration) {
        let now = self.now();
        if deadline <= now {
            return;
        }
        let left = deadline - now;
        if left > self.spin {
            #[cfg(target_os = "linux")]
            sleep_until_monotonic(self.epoch_mono + deadline - self.spin);
            #[cfg(not(target_os = "linux"))]
            std::thread::sleep(left - self.spin);
        }
        while self.now() < deadline {
            std::hint::spin_loop();
        }
    }
}

/// Virtual time for lockstep tests. Single-threaded: clones share one `Rc`.
#[derive(Debug, Clone, Default)]
pub struct MockClock {
    now: Rc<Cell<Duration>>,
}

impl MockClock {
    /// A clock at time zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Move virtual time forward by `d`.
    pub fn advance(&self, d: Duration) {
        self.now.set(self.now.get() + d);
    }

    /// Move virtual time to `t` if it is later than now.
    pub fn advance_to(&self, t: Duration) {
        if t > self.now.get() {
            self.now.set(t);
        }
    }
}

impl Clock for MockClock {
    fn now(&self) -> Duration {
        self.now.get()
    }

    fn sleep_until(&self, deadline: Duration) {
        self.advance_to(deadline);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn mock_clock_moves_only_when_told_and_clones_share_time() {
        let c = MockClock::new();
        let d = c.clone();
        assert_eq!(c.now(), Duration::ZERO);
        c.advance(Duration::from_millis(3));
        assert_eq!(d.now(), Duration::from_millis(3));
        d.sleep_until(Duration::from_millis(2));
        assert_eq!(c.now(), Duration::from_millis(3), "never goes back");
        d.sleep_until(Duration::from_millis(5));
        assert_eq!(c.now(), Duration::from_millis(5));
    }

    #[test]
    fn monotonic_clock_never_returns_early() {
        let c = MonotonicClock::new(Duration::from_micros(200));
        let t = c.now() + Duration::from_millis(2);
        c.sleep_until(t);
        assert!(c.now() >= t);
    }
}
