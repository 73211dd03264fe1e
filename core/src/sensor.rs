//! Sensing: encoder quantisation and noise, and the drive-style velocity estimate.

use serde::{Deserialize, Serialize};

use crate::noise::NoiseSource;

/// How positions are measured and velocities estimated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensingSpec {
    /// Encoder resolution, m (0.5 µm = 5e-7). 0 = ideal.
    pub resolution: f64,
    /// Standard deviation of position noise before quantisation, m.
    pub noise: f64,
    /// Corner frequency of the first-order filter on the differenced position, Hz
    /// (0 = raw backward difference).
    pub velocity_cutoff: f64,
}

impl Default for SensingSpec {
    fn default() -> Self {
        SensingSpec {
            resolution: 5e-7,
            noise: 0.0,
            velocity_cutoff: 0.0,
        }
    }
}

/// The encoder of one or more axes: quantises (noisy) true positions.
#[derive(Debug, Clone)]
pub struct Encoder {
    spec: SensingSpec,
    noise: NoiseSource,
}

impl Encoder {
    /// An encoder whose noise stream is derived from `seed`.
    pub fn new(spec: SensingSpec, seed: u64) -> Self {
        Encoder {
            spec,
            noise: NoiseSource::new(seed, 0xE4C0),
        }
    }

    /// The measured value of true position `x`, m.
    pub fn measure(&mut self, x: f64) -> f64 {
        let noisy = if self.spec.noise > 0.0 {
            x + self.noise.gaussian() * self.spec.noise
        } else {
            x
        };
        quantise(noisy, self.spec.resolution)
    }
}

/// Round `x` to the nearest multiple of `resolution` (no-op for resolution ≤ 0).
pub fn quantise(x: f64, resolution: f64) -> f64 {
    if resolution > 0.0 {
        (x / resolution).round() * resolution
    } else {
        x
    }
}

/// Velocity from successive measured positions, as a drive computes it: backward difference
/// over the control period, optionally low-pass filtered.
#[derive(Debug, Clone, Copy)]
pub struct VelocityEstimator {
    alpha: f64,
    last: Option<f64>,
    vel: f64,
}

impl VelocityEstimator {
    /// An estimator sampled every `dt` s with first-order corner `cutoff` Hz (0 = none).
    pub fn new(cutoff: f64, dt: f64) -> Self {
        let alpha = if cutoff > 0.0 {
            1.0 - libm::exp(-std::f64::consts::TAU * cutoff * dt)
        } else {
            1.0
        };
        VelocityEstimator {
            alpha,
            last: None,
            vel: 0.0,
        }
    }

    /// Feed the position measured this period; returns the velocity estimate, m/s.
    pub fn update(&mut self, pos: f64, dt: f64) -> f64 {
        if let Some(prev) = self.last {
            let raw = (pos - prev) / dt;
            self.vel += self.alpha * (raw - self.vel);
        }
        self.last = Some(pos);
        self.vel
    }

    /// Forget history (after a stop or a feedback gap).
    pub fn reset(&mut self) {
        self.last = None;
        self.vel = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantisation_rounds_to_resolution() {
        assert!((quantise(1.26e-6, 5e-7) - 1.5e-6).abs() < 1e-18);
        assert!((quantise(-0.24e-6, 5e-7)).abs() < 1e-18);
        assert_eq!(quantise(0.123, 0.0), 0.123);
    }

    #[test]
    fn velocity_of_a_ramp_is_its_slope() {
        let mut v = VelocityEstimator::new(0.0, 1e-3);
        let mut last = 0.0;
        for k in 0..10 {
            last = v.update(0.01 * k as f64 * 1e-3, 1e-3);
        }
        assert!((last - 0.01).abs() < 1e-12);
        let mut f = VelocityEstimator::new(100.0, 1e-3);
        for k in 0..1000 {
            last = f.update(0.01 * k as f64 * 1e-3, 1e-3);
        }
        assert!((last - 0.01).abs() < 1e-9);
    }
}

/// Both axes' velocity estimates from the feedback of each control cycle, as a loop keeps
/// them: a stale sample (a lost frame) holds the estimate, the next fresh one is
/// differenced over the whole gap, and where the stage counts its own servo ticks
/// ([`Feedback::tick`](crate::hw::Feedback::tick)) the gap is the ticks between the two
/// samples, so a host that stalled for three periods differences over three ticks, not
/// one. The contour loop and the identification's excitation share it.
#[derive(Debug, Clone)]
pub struct VelocityTracker {
    estimators: [VelocityEstimator; 2],
    period: f64,
    stale: u32,
    last_tick: Option<u32>,
    velocity: [f64; 2],
}

impl VelocityTracker {
    /// Estimates at period `period`, s, low-passed at `cutoff` Hz (0 = none).
    pub fn new(cutoff: f64, period: f64) -> Self {
        VelocityTracker {
            estimators: [VelocityEstimator::new(cutoff, period); 2],
            period,
            stale: 0,
            last_tick: None,
            velocity: [0.0; 2],
        }
    }

    /// This cycle's estimates from `feedback`.
    pub fn update(&mut self, feedback: &crate::hw::Feedback) -> [f64; 2] {
        let mut gap = self.period * (f64::from(self.stale) + 1.0);
        // A tick count that did not move keeps the host's gap.
        if let (true, Some(t), Some(l)) = (feedback.fresh, feedback.tick, self.last_tick) {
            let ticks = t.wrapping_sub(l);
            if (1..=1000).contains(&ticks) {
                gap = self.period * f64::from(ticks);
            }
        }
        if feedback.fresh {
            if feedback.tick.is_some() {
                self.last_tick = feedback.tick;
            }
            for (v, (e, p)) in self
                .velocity
                .iter_mut()
                .zip(self.estimators.iter_mut().zip(feedback.pos))
            {
                *v = e.update(p, gap);
            }
            self.stale = 0;
        } else {
            self.stale = self.stale.saturating_add(1);
        }
        self.velocity
    }
}
