//! The frequency response from current to velocity: Welch's averaged periodograms over
//! Hann-windowed segments with 50 % overlap, the H1 estimate `H = S_uy / S_uu` and the
//! coherence `γ² = |S_uy|² / (S_uu·S_yy)`; and the response of the linear model
//! `ẍ = b·u − β·ẋ` sampled as a log samples it.

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

/// One frequency of an estimated response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfPoint {
    /// Frequency, Hz.
    pub f: f64,
    /// The H1 estimate, (m/s)/A.
    pub h: Complex64,
    /// Coherence, 0..1.
    pub coherence: f64,
}

/// Welch's H1 estimate and coherence of `y` over `u` with segments of `nseg` samples
/// (50 % overlap, Hann window), sampled every `period` s. Every bin from 1 to nseg/2 − 1;
/// empty when there is less than one segment.
pub fn welch_h1(u: &[f64], y: &[f64], nseg: usize, period: f64) -> Vec<FrfPoint> {
    let n = u.len().min(y.len());
    if nseg < 4 || n < nseg {
        return Vec::new();
    }
    let window: Vec<f64> = (0..nseg)
        .map(|k| 0.5 - 0.5 * libm::cos(std::f64::consts::TAU * k as f64 / nseg as f64))
        .collect();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(nseg);
    let half = nseg / 2;
    let mut suu = vec![0.0; half];
    let mut syy = vec![0.0; half];
    let mut suy = vec![Complex64::new(0.0, 0.0); half];
    let hop = nseg / 2;
    let mut start = 0;
    let mut bu = vec![Complex64::new(0.0, 0.0); nseg];
    let mut by = vec![Complex64::new(0.0, 0.0); nseg];
    while start + nseg <= n {
        let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
        let (su, sy) = (&u[start..start + nseg], &y[start..start + nseg]);
        let (mu, my) = (mean(su), mean(sy));
        for k in 0..nseg {
            bu[k] = Complex64::new((su[k] - mu) * window[k], 0.0);
            by[k] = Complex64::new((sy[k] - my) * window[k], 0.0);
        }
        fft.process(&mut bu);
        fft.process(&mut by);
        for k in 0..half {
            suu[k] += bu[k].norm_sqr();
            syy[k] += by[k].norm_sqr();
            suy[k] += bu[k].conj() * by[k];
        }
        start += hop;
    }
    let df = 1.0 / (nseg as f64 * period);
    (1..half)
        .map(|k| {
            let h = suy[k] / suu[k];
            let den = suu[k] * syy[k];
            FrfPoint {
                f: k as f64 * df,
                h,
                coherence: if den > 0.0 {
                    suy[k].norm_sqr() / den
                } else {
                    0.0
                },
            }
        })
        .collect()
}

/// The response at `f` Hz from the current to the backward-differenced velocity of the
/// linear axis `ẍ = b·u − β·ẋ`, under a zero-order hold of period `period` with the
/// position read before each command acts (as a log records it): the exact discretisation
/// of the axis, times (1 − z⁻¹)/T. At low frequency it tends to b/(jω + β).
pub fn model_response(b: f64, beta: f64, period: f64, f: f64) -> Complex64 {
    let t = period;
    let a = libm::exp(-beta * t);
    // (1 − a)/β and T/β − (1 − a)/β², by their series when β·T is tiny.
    let bt = beta * t;
    let (q1, q2) = if bt.abs() < 1e-6 {
        (t * (1.0 - bt / 2.0), t * t * (0.5 - bt / 6.0))
    } else {
        ((1.0 - a) / beta, t / beta - (1.0 - a) / (beta * beta))
    };
    let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f * t);
    let g1 = b * q1;
    let g2 = b * q2;
    (q1 * g1 / (z - a) + g2) / (z * t)
}

/// Magnitude, dB, and phase, degrees.
pub fn db_deg(h: Complex64) -> (f64, f64) {
    (20.0 * libm::log10(h.norm()), h.arg().to_degrees())
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn model_response_tends_to_the_continuous_one_at_low_frequency() {
        let (b, beta) = (320.0, 33.0);
        let h = model_response(b, beta, 1e-3, 0.5);
        let c = Complex64::new(b, 0.0) / Complex64::new(beta, std::f64::consts::TAU * 0.5);
        assert!((h / c - 1.0).norm() < 5e-3, "{h} vs {c}");
    }

    #[test]
    fn welch_recovers_a_known_filter() {
        // y_k = u_{k-1}: a pure one-sample delay.
        let n = 8192;
        let mut rng = crate::noise::NoiseSource::new(1, 2);
        let u: Vec<f64> = (0..n).map(|_| rng.gaussian()).collect();
        let mut y = vec![0.0; n];
        y[1..].copy_from_slice(&u[..n - 1]);
        let pts = welch_h1(&u, &y, 256, 1e-3);
        for p in &pts[5..100] {
            let want = Complex64::from_polar(1.0, -std::f64::consts::TAU * p.f * 1e-3);
            assert!((p.h - want).norm() < 0.05, "{} Hz: {}", p.f, p.h);
            assert!(p.coherence > 0.95);
        }
    }
}
