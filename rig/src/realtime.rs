//! The real-time side of a run: absolute deadlines on a [`Clock`], overrun counting, jitter
//! statistics, and (on Linux, where permitted) `SCHED_FIFO` with locked memory.
//!
//! Cycle `k` is due at `t0 + k·T`. The pacer sleeps until shortly before the deadline and
//! spins the rest (see [`crate::clock::MonotonicClock`]); a cycle whose work ends after the
//! next deadline is an overrun, and the next cycle starts at once (late) rather than being
//! skipped, so the cycle count stays the time base.

use std::time::Duration;

use serde::Serialize;

use crate::clock::Clock;

/// Start-time errors of a run's cycles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct JitterStats {
    /// Cycles measured.
    pub cycles: u64,
    /// Median |actual period − T|, µs.
    pub median_us: f64,
    /// 99th percentile of |actual period − T|, µs.
    pub p99_us: f64,
    /// 99.9th percentile of |actual period − T|, µs.
    pub p999_us: f64,
    /// Largest |actual period − T|, µs.
    pub worst_us: f64,
    /// Median lateness of a cycle start after its deadline, µs.
    pub lateness_median_us: f64,
    /// Largest lateness, µs.
    pub lateness_worst_us: f64,
    /// Cycles whose work ended after the next deadline.
    pub overruns: u64,
    /// Longest run of consecutive overruns.
    pub max_overrun_run: u32,
}

/// What [`Pacer::end_cycle`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CycleEnd {
    /// This cycle overran.
    pub overrun: bool,
    /// Consecutive overruns so far.
    pub in_a_row: u32,
}

/// Paces cycles at absolute deadlines and records their timing.
#[derive(Debug)]
pub struct Pacer<C> {
    clock: C,
    period: Duration,
    t0: Option<Duration>,
    k: u64,
    last_start: Option<Duration>,
    period_errors: Vec<f64>,
    lateness: Vec<f64>,
    overruns: u64,
    in_a_row: u32,
    max_run: u32,
}

impl<C: Clock> Pacer<C> {
    /// A pacer of period `period` on `clock`.
    pub fn new(clock: C, period: Duration) -> Self {
        Pacer {
            clock,
            period,
            t0: None,
            k: 0,
            last_start: None,
            period_errors: Vec::new(),
            lateness: Vec::new(),
            overruns: 0,
            in_a_row: 0,
            max_run: 0,
        }
    }

    /// Room for `cycles` cycles' timing, so the run's cycles allocate nothing.
    pub fn with_capacity(mut self, cycles: usize) -> Self {
        self.period_errors.reserve(cycles);
        self.lateness.reserve(cycles);
        self
    }

    /// The clock.
    pub fn clock(&self) -> &C {
        &self.clock
    }

    fn deadline(&self, k: u64) -> Duration {
        let t0 = self.t0.unwrap_or_default();
        t0 + self
            .period
            .saturating_mul(u32::try_from(k).unwrap_or(u32::MAX))
    }

    /// Wait for the start of the next cycle (the first returns at once and sets `t0`).
    pub fn wait(&mut self) {
        let start = match self.t0 {
            None => {
                let now = self.clock.now();
                self.t0 = Some(now);
                now
            }
            Some(_) => {
                let due = self.deadline(self.k);
                self.clock.sleep_until(due);
                let now = self.clock.now();
                self.lateness
                    .push(now.saturating_sub(due).as_secs_f64() * 1e6);
                now
            }
        };
        if let Some(prev) = self.last_start {
            let actual = start.saturating_sub(prev).as_secs_f64();
            self.period_errors
                .push((actual - self.period.as_secs_f64()).abs() * 1e6);
        }
        self.last_start = Some(start);
    }

    /// Mark the end of the cycle's work.
    pub fn end_cycle(&mut self) -> CycleEnd {
        self.k += 1;
        let overrun = self.clock.now() > self.deadline(self.k);
        if overrun {
            self.overruns += 1;
            self.in_a_row += 1;
            self.max_run = self.max_run.max(self.in_a_row);
        } else {
            self.in_a_row = 0;
        }
        CycleEnd {
            overrun,
            in_a_row: self.in_a_row,
        }
    }

    /// Statistics so far.
    pub fn stats(&self) -> JitterStats {
        let (median_us, p99_us, worst_us) = summary(&self.period_errors);
        let p999_us = percentile(&self.period_errors, 0.999);
        let (lateness_median_us, _, lateness_worst_us) = summary(&self.lateness);
        JitterStats {
            cycles: self.k,
            median_us,
            p99_us,
            p999_us,
            worst_us,
            lateness_median_us,
            lateness_worst_us,
            overruns: self.overruns,
            max_overrun_run: self.max_run,
        }
    }
}

/// The `q` quantile of `v` (nearest rank; 0 for none).
pub fn percentile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let i = ((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1;
    s[i]
}

/// Median, 99th percentile (nearest rank) and maximum of `v`.
pub fn summary(v: &[f64]) -> (f64, f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let rank = |q: f64| {
        let i = ((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1;
        s[i]
    };
    (rank(0.5), rank(0.99), s[s.len() - 1])
}

/// What [`enable_realtime`] obtained.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RealtimeStatus {
    /// `SCHED_FIFO` at the asked priority.
    pub fifo: bool,
    /// Memory locked (no page faults in the loop).
    pub locked: bool,
    /// Warnings for what was refused.
    pub warnings: Vec<String>,
}

/// Ask for `SCHED_FIFO` at `priority` and lock all memory. Refusals (EPERM without
/// CAP_SYS_NICE / CAP_IPC_LOCK or an rlimit) become warnings: the run goes on without.
pub fn enable_realtime(priority: i32) -> RealtimeStatus {
    let mut status = RealtimeStatus {
        fifo: false,
        locked: false,
        warnings: Vec::new(),
    };
    match os::set_fifo_and_lock(priority) {
        Ok((fifo, lock)) => {
            match fifo {
                Ok(()) => status.fifo = true,
                Err(e) => status
                    .warnings
                    .push(format!("SCHED_FIFO refused ({e}); running unprivileged")),
            }
            match lock {
                Ok(()) => status.locked = true,
                Err(e) => status
                    .warnings
                    .push(format!("mlockall refused ({e}); memory not locked")),
            }
        }
        Err(msg) => status.warnings.push(msg),
    }
    status
}

/// Pin this process to CPU `cpu` (`sched_setaffinity`).
pub fn pin_to_cpu(cpu: usize) -> Result<(), String> {
    os::pin(cpu)
}

#[cfg(target_os = "linux")]
mod os {
    use std::io;

    /// `sched_setscheduler(0, SCHED_FIFO, priority)` and `mlockall(MCL_CURRENT | MCL_FUTURE)`.
    ///
    /// Safety: both calls take plain values and a pointer to a local, fully initialised
    /// `sched_param`; they change only this process's scheduling and paging, and report
    /// failure through their return value and errno, which are read at once.
    #[allow(unsafe_code)]
    pub fn set_fifo_and_lock(priority: i32) -> Result<(io::Result<()>, io::Result<()>), String> {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: see the function's docs; `param` outlives the call.
        let fifo = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
        let fifo = if fifo == 0 {
            Ok(())
        } else {
            Err(io::Error::last_os_error())
        };
        // SAFETY: no pointers; affects only this process's memory residency.
        let lock = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        let lock = if lock == 0 {
            Ok(())
        } else {
            Err(io::Error::last_os_error())
        };
        Ok((fifo, lock))
    }

    /// `sched_setaffinity(0, …)` to the one CPU `cpu`.
    #[allow(unsafe_code)]
    pub fn pin(cpu: usize) -> Result<(), String> {
        let online = std::thread::available_parallelism().map_or(1, |n| n.get());
        if cpu >= online || cpu >= libc::CPU_SETSIZE as usize {
            return Err(format!(
                "CPU {cpu} does not exist here (CPUs 0 to {})",
                online - 1
            ));
        }
        // SAFETY: a zeroed cpu_set_t is a valid empty set; CPU_SET writes inside it for an
        // index below CPU_SETSIZE (checked above); sched_setaffinity reads `size_of` bytes
        // of it and reports failure through its return value.
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(cpu, &mut set);
            if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
                return Err(format!(
                    "pinning to CPU {cpu} refused ({})",
                    io::Error::last_os_error()
                ));
            }
        }
        Ok(())
    }
}

#[cfg(not(target_os = "linux"))]
mod os {
    use std::io;

    pub fn set_fifo_and_lock(_priority: i32) -> Result<(io::Result<()>, io::Result<()>), String> {
        Err("real-time scheduling is only supported on Linux; running without".into())
    }

    pub fn pin(_cpu: usize) -> Result<(), String> {
        Err("CPU pinning is only supported on Linux".into())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::clock::MockClock;

    #[test]
    fn summary_of_known_values() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(summary(&v), (50.0, 99.0, 100.0));
        assert_eq!(summary(&[]), (0.0, 0.0, 0.0));
        let w: Vec<f64> = (1..=1000).map(f64::from).collect();
        assert_eq!(percentile(&w, 0.999), 999.0);
        assert_eq!(percentile(&w, 0.5), 500.0);
    }

    #[test]
    fn on_a_mock_clock_periods_are_exact_and_overruns_counted() {
        let clock = MockClock::new();
        let mut p = Pacer::new(clock.clone(), Duration::from_millis(1));
        for k in 0..10 {
            p.wait();
            if (4..7).contains(&k) {
                clock.advance(Duration::from_micros(1200));
            }
            let end = p.end_cycle();
            assert_eq!(end.overrun, (4..7).contains(&k), "cycle {k}");
        }
        let s = p.stats();
        assert_eq!(s.overruns, 3);
        assert_eq!(s.max_overrun_run, 3);
        assert_eq!(s.cycles, 10);
        assert!(s.median_us < 1e-6);
    }
}
