//! Seeded fault injection for lockstep tests: [`FaultyTransport`] wraps any [`Transport`]
//! with loss, bursts, link cuts, delay, reordering, duplication and bit flips per direction;
//! [`FaultyStage`] wraps any [`Stage`] with encoder freezes, jumps and NaN positions.

use std::collections::VecDeque;
use std::io;
use std::time::Duration;

use xytune_core::hw::{Capabilities, Command, Feedback, Stage, StageStats, StopCategory, AXES};
use xytune_core::noise::NoiseSource;

use crate::clock::Clock;
use crate::link::Transport;

/// Faults of one direction. Probabilities are per frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DirectionFaults {
    /// Drop a frame.
    pub loss: f64,
    /// Drop frames `start .. start + len` (frame indices of this direction, from 0).
    pub bursts: Vec<(u64, u64)>,
    /// Delay a frame by `delay_by`.
    pub delay: f64,
    /// How long a delayed frame is held.
    pub delay_by: Duration,
    /// Hold a frame back and deliver it after the next one.
    pub reorder: f64,
    /// Deliver a frame twice.
    pub duplicate: f64,
    /// Flip one to three random bits of a frame.
    pub bit_flip: f64,
}

/// Faults of both directions, seeded.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultPlan {
    /// Seed of every random choice.
    pub seed: u64,
    /// Host → drive.
    pub outbound: DirectionFaults,
    /// Drive → host.
    pub inbound: DirectionFaults,
    /// Link cut: nothing passes in either direction from `.0` until `.1` (clock time;
    /// `None` = for good).
    pub cut: Option<(Duration, Option<Duration>)>,
}

/// What was injected, per direction.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct InjectedCounts {
    /// Frames seen.
    pub frames: u64,
    /// Dropped (loss, burst or cut).
    pub dropped: u64,
    /// Delayed.
    pub delayed: u64,
    /// Reordered.
    pub reordered: u64,
    /// Duplicated.
    pub duplicated: u64,
    /// Bit-flipped.
    pub flipped: u64,
}

/// Fault injection between the host link and any transport.
#[derive(Debug)]
pub struct FaultyTransport<T, C> {
    inner: T,
    clock: C,
    plan: FaultPlan,
    rng: NoiseSource,
    out: InjectedCounts,
    inb: InjectedCounts,
    held_out: Vec<(Duration, Vec<u8>)>,
    held_in: Vec<(Duration, Vec<u8>)>,
    reorder_out: Option<Vec<u8>>,
    reorder_in: Option<Vec<u8>>,
    ready_in: VecDeque<Vec<u8>>,
}

impl<T: Transport, C: Clock> FaultyTransport<T, C> {
    /// Wrap `inner` with `plan`, timed by `clock`.
    pub fn new(inner: T, clock: C, plan: FaultPlan) -> Self {
        let rng = NoiseSource::new(plan.seed, 0xFA17);
        FaultyTransport {
            inner,
            clock,
            plan,
            rng,
            out: InjectedCounts::default(),
            inb: InjectedCounts::default(),
            held_out: Vec::new(),
            held_in: Vec::new(),
            reorder_out: None,
            reorder_in: None,
            ready_in: VecDeque::new(),
        }
    }

    /// Counts of host → drive faults injected.
    pub fn outbound(&self) -> InjectedCounts {
        self.out
    }

    /// Counts of drive → host faults injected.
    pub fn inbound(&self) -> InjectedCounts {
        self.inb
    }

    /// Change the plan (e.g. start a cut) from now on.
    pub fn plan_mut(&mut self) -> &mut FaultPlan {
        &mut self.plan
    }

    fn cut_now(&self) -> bool {
        let now = self.clock.now();
        match self.plan.cut {
            Some((from, until)) => now >= from && until.is_none_or(|u| now < u),
            None => false,
        }
    }

    fn chance(&mut self, p: f64) -> bool {
        p > 0.0 && self.rng.uniform() < p
    }

    fn flip(&mut self, frame: &mut [u8]) {
        if frame.is_empty() {
            return;
        }
        let bits = 1 + (self.rng.uniform() * 3.0) as usize;
        let n = frame.len() * 8;
        for _ in 0..bits {
            let bit = ((self.rng.uniform() * n as f64) as usize).min(n - 1);
            frame[bit / 8] ^= 1 << (bit % 8);
        }
    }

    /// Decide the fate of one frame of a direction; `Some(frame)` if it goes on now,
    /// with the extra copies and delays recorded.
    fn mangle(&mut self, outbound: bool, frame: &[u8]) -> Fate {
        let faults = if outbound {
            self.plan.outbound.clone()
        } else {
            self.plan.inbound.clone()
        };
        let counts = if outbound { self.out } else { self.inb };
        let index = counts.frames;
        let mut c = counts;
        c.frames += 1;
        let in_burst = faults
            .bursts
            .iter()
            .any(|&(s, len)| index >= s && index < s + len);
        let fate = if self.cut_now() || in_burst || self.chance(faults.loss) {
            c.dropped += 1;
            Fate::Dropped
        } else {
            let mut f = frame.to_vec();
            if self.chance(faults.bit_flip) {
                self.flip(&mut f);
                c.flipped += 1;
            }
            if self.chance(faults.reorder) {
                c.reordered += 1;
                return self.record(outbound, c, Fate::HoldForNext(f));
            }
            let twice = self.chance(faults.duplicate);
            if twice {
                c.duplicated += 1;
            }
            if self.chance(faults.delay) {
                c.delayed += 1;
                Fate::Delay(self.clock.now() + faults.delay_by, f, twice)
            } else {
                Fate::Now(f, twice)
            }
        };
        self.record(outbound, c, fate)
    }

    fn record(&mut self, outbound: bool, c: InjectedCounts, fate: Fate) -> Fate {
        if outbound {
            self.out = c;
        } else {
            self.inb = c;
        }
        fate
    }

    fn flush_due_sends(&mut self) -> io::Result<()> {
        let now = self.clock.now();
        let mut i = 0;
        while i < self.held_out.len() {
            if self.held_out[i].0 <= now {
                let (_, f) = self.held_out.remove(i);
                self.inner.send(&f)?;
            } else {
                i += 1;
            }
        }
        Ok(())
    }

    fn deliver(&mut self, buf: &mut [u8], f: &[u8]) -> usize {
        let n = f.len().min(buf.len());
        buf[..n].copy_from_slice(&f[..n]);
        n
    }
}

#[derive(Debug)]
enum Fate {
    Dropped,
    Now(Vec<u8>, bool),
    HoldForNext(Vec<u8>),
    Delay(Duration, Vec<u8>, bool),
}

impl<T: Transport, C: Clock> Transport for FaultyTransport<T, C> {
    fn send(&mut self, frame: &[u8]) -> io::Result<()> {
        self.flush_due_sends()?;
        match self.mangle(true, frame) {
            Fate::Dropped => {}
            Fate::Now(f, twice) => {
                self.inner.send(&f)?;
                if twice {
                    self.inner.send(&f)?;
                }
                if let Some(r) = self.reorder_out.take() {
                    self.inner.send(&r)?;
                }
            }
            Fate::HoldForNext(f) => {
                if let Some(r) = self.reorder_out.replace(f) {
                    self.inner.send(&r)?;
                }
            }
            Fate::Delay(at, f, twice) => {
                if twice {
                    self.held_out.push((at, f.clone()));
                }
                self.held_out.push((at, f));
            }
        }
        Ok(())
    }

    fn recv(&mut self, buf: &mut [u8], deadline: Duration) -> io::Result<Option<usize>> {
        loop {
            self.flush_due_sends()?;
            if let Some(f) = self.ready_in.pop_front() {
                return Ok(Some(self.deliver(buf, &f)));
            }
            let now = self.clock.now();
            if let Some(i) = self.held_in.iter().position(|(t, _)| *t <= now) {
                let (_, f) = self.held_in.remove(i);
                return Ok(Some(self.deliver(buf, &f)));
            }
            let next_held = self
                .held_in
                .iter()
                .chain(&self.held_out)
                .map(|(t, _)| *t)
                .min();
            let wait_until = next_held.map_or(deadline, |t| t.min(deadline));
            let mut tmp = [0u8; 256];
            match self.inner.recv(&mut tmp, wait_until)? {
                Some(n) => {
                    let frame = tmp[..n].to_vec();
                    match self.mangle(false, &frame) {
                        Fate::Dropped => {}
                        Fate::Now(f, twice) => {
                            if twice {
                                self.ready_in.push_back(f.clone());
                            }
                            if let Some(r) = self.reorder_in.take() {
                                self.ready_in.push_back(r);
                            }
                            return Ok(Some(self.deliver(buf, &f)));
                        }
                        Fate::HoldForNext(f) => {
                            if let Some(r) = self.reorder_in.replace(f) {
                                self.ready_in.push_back(r);
                            }
                        }
                        Fate::Delay(at, f, twice) => {
                            if twice {
                                self.held_in.push((at, f.clone()));
                            }
                            self.held_in.push((at, f));
                        }
                    }
                }
                None => {
                    if self.clock.now() >= deadline {
                        return Ok(None);
                    }
                }
            }
        }
    }
}

/// Feedback faults at the stage level.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FeedbackFaults {
    /// From this cycle on, keep reporting the position read at that cycle (encoder frozen).
    pub freeze_from: Option<u64>,
    /// At this cycle and after, add this offset to the position, m (encoder jump).
    pub jump: Option<(u64, [f64; AXES])>,
    /// At this cycle, report a NaN position on X.
    pub nan_at: Option<u64>,
}

/// A stage whose feedback lies as `faults` says.
#[derive(Debug)]
pub struct FaultyStage<S> {
    inner: S,
    faults: FeedbackFaults,
    cycle: u64,
    frozen: Option<[f64; AXES]>,
}

impl<S: Stage> FaultyStage<S> {
    /// Wrap `inner`.
    pub fn new(inner: S, faults: FeedbackFaults) -> Self {
        FaultyStage {
            inner,
            faults,
            cycle: 0,
            frozen: None,
        }
    }

    /// The feedback faults, to change them mid-run.
    pub fn faults_mut(&mut self) -> &mut FeedbackFaults {
        &mut self.faults
    }

    /// Cycles (feedback reads) so far.
    pub fn cycles(&self) -> u64 {
        self.cycle
    }

    /// The wrapped stage.
    pub fn inner(&self) -> &S {
        &self.inner
    }

    /// The wrapped stage, mutably.
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.inner
    }
}

impl<S: Stage> Stage for FaultyStage<S> {
    type Error = S::Error;

    fn capabilities(&self) -> Capabilities {
        self.inner.capabilities()
    }

    fn read_feedback(&mut self) -> Result<Feedback, Self::Error> {
        let k = self.cycle;
        self.cycle += 1;
        let mut fb = self.inner.read_feedback()?;
        if let Some(from) = self.faults.freeze_from {
            if k >= from {
                let held = *self.frozen.get_or_insert(fb.pos);
                fb.pos = held;
            }
        }
        if let Some((at, d)) = self.faults.jump {
            if k >= at {
                fb.pos[0] += d[0];
                fb.pos[1] += d[1];
            }
        }
        if self.faults.nan_at == Some(k) {
            fb.pos[0] = f64::NAN;
        }
        Ok(fb)
    }

    fn write_command(&mut self, cmd: &Command) -> Result<(), Self::Error> {
        self.inner.write_command(cmd)
    }

    fn stop(&mut self, category: StopCategory) -> Result<(), Self::Error> {
        self.inner.stop(category)
    }

    fn reset(&mut self) -> Result<(), Self::Error> {
        self.inner.reset()
    }

    fn statistics(&self) -> StageStats {
        self.inner.statistics()
    }
}
