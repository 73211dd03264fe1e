//! Excitation signals: current offsets, A, sample by sample at the control period. Each is
//! a pure function of its spec and the scenario's seed.

use serde::{Deserialize, Serialize};

use crate::noise::NoiseSource;

/// Which signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SignalKind {
    /// A periodic sum of equal-amplitude sines on every line of the period's frequency grid
    /// inside the band, with random phases from the seed, scaled to the peak amplitude.
    Multisine,
    /// A logarithmic sweep from the band's low to its high edge over the duration.
    Chirp,
    /// Random levels in [−A, A], each held for a random time between 1/(2·f_high) and
    /// 1/(2·f_low).
    Steps,
}

/// An excitation: what the summary of an excitation log records.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignalSpec {
    /// The signal.
    pub signal: SignalKind,
    /// Lowest frequency, Hz.
    pub f_low: f64,
    /// Highest frequency, Hz.
    pub f_high: f64,
    /// Peak current, A.
    pub amplitude: f64,
    /// Duration, s.
    pub duration: f64,
    /// Multisine period in samples (also the FRF's Welch segment length).
    pub period_samples: usize,
    /// The seed of the phases and levels.
    pub seed: u64,
}

impl SignalSpec {
    /// A spec for sampling period `ts`: the multisine period is the smallest power of two
    /// number of samples whose grid spacing is at most `f_low`/2 (at least 256).
    pub fn new(
        signal: SignalKind,
        band: (f64, f64),
        amplitude: f64,
        duration: f64,
        ts: f64,
        seed: u64,
    ) -> Result<Self, String> {
        let (f_low, f_high) = band;
        if !(f_low.is_finite() && f_high.is_finite() && f_low > 0.0 && f_low < f_high) {
            return Err(format!(
                "band {f_low}-{f_high} Hz: need 0 < low < high, both finite"
            ));
        }
        let nyquist = 0.5 / ts;
        if f_high >= nyquist {
            return Err(format!(
                "band {f_low}-{f_high} Hz: the high edge must be below the Nyquist frequency {nyquist} Hz"
            ));
        }
        if !(amplitude.is_finite() && amplitude > 0.0) {
            return Err(format!(
                "amplitude {amplitude} A must be finite and positive"
            ));
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(format!("duration {duration} s must be finite and positive"));
        }
        let mut n = 256usize;
        while (n as f64 * ts) < 2.0 / f_low && n < (1 << 20) {
            n *= 2;
        }
        Ok(SignalSpec {
            signal,
            f_low,
            f_high,
            amplitude,
            duration,
            period_samples: n,
            seed,
        })
    }

    /// The whole signal at sampling period `ts`: `duration / ts` samples, A.
    pub fn samples(&self, ts: f64) -> Vec<f64> {
        let n = (self.duration / ts).round() as usize;
        match self.signal {
            SignalKind::Multisine => self.multisine(ts, n),
            SignalKind::Chirp => self.chirp(ts, n),
            SignalKind::Steps => self.steps(ts, n),
        }
    }

    /// The frequency lines of the multisine, Hz.
    pub fn lines(&self, ts: f64) -> Vec<f64> {
        let f0 = 1.0 / (self.period_samples as f64 * ts);
        let k0 = (self.f_low / f0).ceil() as usize;
        let k1 = (self.f_high / f0).floor() as usize;
        (k0.max(1)..=k1).map(|k| k as f64 * f0).collect()
    }

    fn multisine(&self, ts: f64, n: usize) -> Vec<f64> {
        let mut rng = NoiseSource::new(self.seed, 0x1DE7);
        let lines: Vec<(f64, f64)> = self
            .lines(ts)
            .into_iter()
            .map(|f| (f, std::f64::consts::TAU * rng.uniform()))
            .collect();
        let np = self.period_samples;
        let period: Vec<f64> = (0..np)
            .map(|k| {
                let t = k as f64 * ts;
                lines
                    .iter()
                    .map(|&(f, ph)| libm::cos(std::f64::consts::TAU * f * t + ph))
                    .sum()
            })
            .collect();
        let peak = period.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = if peak > 0.0 {
            self.amplitude / peak
        } else {
            0.0
        };
        (0..n).map(|k| period[k % np] * scale).collect()
    }

    fn chirp(&self, ts: f64, n: usize) -> Vec<f64> {
        let t_end = self.duration;
        let ratio = self.f_high / self.f_low;
        let l = libm::log(ratio);
        (0..n)
            .map(|k| {
                let t = k as f64 * ts;
                // Phase of f(t) = f_low · ratio^(t/T): 2π f_low T/ln(ratio) · (ratio^(t/T) − 1).
                let phase = std::f64::consts::TAU * self.f_low * t_end / l
                    * (libm::exp(l * t / t_end) - 1.0);
                self.amplitude * libm::sin(phase)
            })
            .collect()
    }

    fn steps(&self, ts: f64, n: usize) -> Vec<f64> {
        let mut rng = NoiseSource::new(self.seed, 0x57E9);
        let (short, long) = (0.5 / self.f_high, 0.5 / self.f_low);
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            let level = self.amplitude * (2.0 * rng.uniform() - 1.0);
            let hold = short + (long - short) * rng.uniform();
            let len = ((hold / ts).round() as usize).max(1);
            out.extend(std::iter::repeat_n(level, len.min(n - out.len())));
        }
        out
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn multisine_is_periodic_peak_scaled_and_seeded() {
        let s = SignalSpec::new(SignalKind::Multisine, (2.0, 100.0), 0.3, 3.0, 1e-3, 7).unwrap();
        assert_eq!(s.period_samples, 1024);
        let u = s.samples(1e-3);
        assert_eq!(u.len(), 3000);
        let peak = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!((peak - 0.3).abs() < 1e-12);
        assert_eq!(u[5], u[5 + 1024]);
        let other = SignalSpec { seed: 8, ..s }.samples(1e-3);
        assert_ne!(u, other);
        let lines = s.lines(1e-3);
        assert!(lines[0] >= 2.0 && *lines.last().unwrap() <= 100.0);
    }

    #[test]
    fn bad_band_and_amplitude_are_refused() {
        let k = SignalKind::Chirp;
        assert!(SignalSpec::new(k, (5.0, 2.0), 0.1, 1.0, 1e-3, 0).is_err());
        assert!(SignalSpec::new(k, (5.0, 600.0), 0.1, 1.0, 1e-3, 0).is_err());
        assert!(SignalSpec::new(k, (5.0, 50.0), f64::NAN, 1.0, 1e-3, 0).is_err());
    }

    #[test]
    fn steps_stay_within_the_amplitude() {
        let s = SignalSpec::new(SignalKind::Steps, (2.0, 20.0), 0.4, 2.0, 1e-3, 3).unwrap();
        let u = s.samples(1e-3);
        assert_eq!(u.len(), 2000);
        assert!(u.iter().all(|v| v.abs() <= 0.4));
    }
}
