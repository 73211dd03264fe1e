//! External disturbances on each axis: a step, a sine and band-limited noise, all forces in N.

use serde::{Deserialize, Serialize};

use crate::noise::NoiseSource;

/// Disturbance description for both axes (index 0 = X, 1 = Y). All zero = none.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Step force added from `step_time` on, N.
    pub step_force: [f64; 2],
    /// Time of the step, s.
    pub step_time: f64,
    /// Sine force amplitude, N.
    pub sine_amplitude: [f64; 2],
    /// Sine frequency, Hz.
    pub sine_frequency: f64,
    /// Standard deviation of the band-limited noise force, N.
    pub noise_std: [f64; 2],
    /// Bandwidth (first-order low-pass corner) of the noise force, Hz.
    pub noise_bandwidth: f64,
}

/// The disturbance generator: deterministic given the spec and the seed.
#[derive(Debug, Clone)]
pub struct Disturbance {
    spec: DisturbanceSpec,
    noise: NoiseSource,
    filtered: [f64; 2],
    alpha: f64,
    gain: f64,
}

impl Disturbance {
    /// A generator updated every `dt` seconds (the control period: disturbances are
    /// held constant over a period, like the command).
    pub fn new(spec: DisturbanceSpec, seed: u64, dt: f64) -> Self {
        let wc = std::f64::consts::TAU * spec.noise_bandwidth.max(0.0);
        let alpha = 1.0 - libm::exp(-wc * dt);
        // Scale white noise so the filtered process has the requested standard deviation.
        let gain = if alpha > 0.0 {
            ((2.0 - alpha) / alpha).sqrt()
        } else {
            0.0
        };
        Disturbance {
            spec,
            noise: NoiseSource::new(seed, 0xD157),
            filtered: [0.0; 2],
            alpha,
            gain,
        }
    }

    /// Forces on X and Y at time `t`, N. Call once per period, in time order.
    pub fn sample(&mut self, t: f64) -> [f64; 2] {
        let s = &self.spec;
        let mut f = [0.0; 2];
        let phase = std::f64::consts::TAU * s.sine_frequency * t;
        for (i, fi) in f.iter_mut().enumerate() {
            if t >= s.step_time {
                *fi += s.step_force[i];
            }
            *fi += s.sine_amplitude[i] * libm::sin(phase);
            if s.noise_std[i] > 0.0 && self.alpha > 0.0 {
                let w = self.noise.gaussian() * s.noise_std[i] * self.gain;
                self.filtered[i] += self.alpha * (w - self.filtered[i]);
                *fi += self.filtered[i];
            }
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_and_sine() {
        let spec = DisturbanceSpec {
            step_force: [0.05, -0.02],
            step_time: 1.0,
            sine_amplitude: [0.01, 0.0],
            sine_frequency: 1.0,
            ..Default::default()
        };
        let mut d = Disturbance::new(spec, 1, 1e-3);
        let f0 = d.sample(0.5);
        assert!(f0[0].abs() < 1e-15 && f0[1] == 0.0, "{f0:?}");
        let f = d.sample(1.25);
        assert!((f[0] - 0.06).abs() < 1e-12 && (f[1] + 0.02).abs() < 1e-12);
    }

    #[test]
    fn band_limited_noise_has_the_requested_std() {
        let spec = DisturbanceSpec {
            noise_std: [0.01, 0.02],
            noise_bandwidth: 20.0,
            ..Default::default()
        };
        let mut d = Disturbance::new(spec, 3, 1e-3);
        let xs: Vec<[f64; 2]> = (0..200_000).map(|k| d.sample(k as f64 * 1e-3)).collect();
        for (i, want) in [0.01, 0.02].iter().enumerate() {
            let var = xs.iter().map(|f| f[i] * f[i]).sum::<f64>() / xs.len() as f64;
            assert!(
                (var.sqrt() / want - 1.0).abs() < 0.1,
                "axis {i}: {}",
                var.sqrt()
            );
        }
    }
}
