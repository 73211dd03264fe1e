//! Seeded random numbers: a run is a pure function of its scenario, so every random
//! source is a xoshiro256++ stream seeded from the scenario's seed.

use rand_xoshiro::rand_core::{Rng as _, SeedableRng as _};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A deterministic stream of uniform and Gaussian numbers.
#[derive(Debug, Clone)]
pub struct NoiseSource {
    rng: Xoshiro256PlusPlus,
    spare: Option<f64>,
}

impl NoiseSource {
    /// A stream from `seed`; `stream` separates independent sources of one scenario.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mixed = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        NoiseSource {
            rng: Xoshiro256PlusPlus::seed_from_u64(mixed),
            spare: None,
        }
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal (Box–Muller, both values used).
    pub fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        let r = (-2.0 * libm::log(u1)).sqrt();
        let (s, c) = libm::sincos(std::f64::consts::TAU * u2);
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_and_sane_moments() {
        let mut a = NoiseSource::new(7, 1);
        let mut b = NoiseSource::new(7, 1);
        let xs: Vec<f64> = (0..20_000).map(|_| a.gaussian()).collect();
        let ys: Vec<f64> = (0..20_000).map(|_| b.gaussian()).collect();
        assert_eq!(xs, ys);
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
        assert_ne!(
            NoiseSource::new(7, 2).uniform(),
            NoiseSource::new(7, 1).uniform()
        );
    }
}
