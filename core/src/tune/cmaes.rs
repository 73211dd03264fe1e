//! A compact ask/tell CMA-ES: the (μ/μ_w, λ)-CMA-ES of Hansen's "The CMA Evolution
//! Strategy: A Tutorial" (2016) and its reference `purecma.py`, with rank-one and rank-μ
//! covariance updates and cumulative step-size adaptation (CSA).
//!
//! The caller drives it: [`Cmaes::ask`] gives one generation of λ points, the caller
//! evaluates them however it likes (in parallel threads, in web workers) and hands the
//! values back in the same order to [`Cmaes::tell`]. Only the ranks of the values are used.
//!
//! Deterministic: the normal samples come from [`NoiseSource`] (xoshiro256++ and a
//! Box–Muller transform through `libm`), every other transcendental function is `libm`'s
//! and the eigendecomposition (`nalgebra::SymmetricEigen`) uses only +, −, ×, ÷ and √,
//! so a seed gives the same points, bit for bit, natively and in wasm.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::noise::NoiseSource;

/// The stream of [`NoiseSource`] the optimiser samples from (apart from the scenarios').
const STREAM: u64 = 0x00C3_A5E5;

/// The default population size for `n` dimensions, λ = 4 + ⌊3 ln n⌋.
pub fn default_population(n: usize) -> usize {
    4 + (3.0 * libm::log(n.max(1) as f64)).floor() as usize
}

/// The strategy's state.
#[derive(Debug, Clone)]
pub struct Cmaes {
    n: usize,
    lambda: usize,
    weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    pc: DVector<f64>,
    ps: DVector<f64>,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    inv_sqrt_c: DMatrix<f64>,
    generation: u64,
    rng: NoiseSource,
    asked: Vec<DVector<f64>>,
}

impl Cmaes {
    /// A strategy starting at `mean` with step size `sigma` (> 0), population `lambda`
    /// (at least 2; [`default_population`] is the usual choice) and `seed`.
    pub fn new(mean: &[f64], sigma: f64, lambda: usize, seed: u64) -> Self {
        let n = mean.len().max(1);
        let lambda = lambda.max(2);
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| libm::log((lambda as f64 + 1.0) / 2.0) - libm::log(i as f64))
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let nf = n as f64;
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let c1 = 2.0 / ((nf + 1.3) * (nf + 1.3) + mueff);
        let cmu =
            (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0) * (nf + 2.0) + mueff));
        let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let mut m = DVector::zeros(n);
        for (slot, v) in m.iter_mut().zip(mean) {
            *slot = *v;
        }
        Cmaes {
            n,
            lambda,
            weights,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
            mean: m,
            sigma,
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            inv_sqrt_c: DMatrix::identity(n, n),
            generation: 0,
            rng: NoiseSource::new(seed, STREAM),
            asked: Vec::new(),
        }
    }

    /// Population size λ.
    pub fn population(&self) -> usize {
        self.lambda
    }

    /// The current mean.
    pub fn mean(&self) -> &[f64] {
        self.mean.as_slice()
    }

    /// The current step size σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Generations told so far.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// One generation: λ points x = m + σ·B·D·z, z ~ N(0, I). Asking again before
    /// [`tell`](Self::tell) draws a new generation in place of the old one.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        self.asked = (0..self.lambda)
            .map(|_| {
                let z = DVector::from_fn(self.n, |_, _| self.rng.gaussian());
                let y = &self.b * self.d.component_mul(&z);
                &self.mean + y * self.sigma
            })
            .collect();
        self.asked.iter().map(|x| x.as_slice().to_vec()).collect()
    }

    /// The values of the points of the last [`ask`](Self::ask), in its order (lower is
    /// better; NaN ranks last). Updates mean, evolution paths, covariance and step size.
    /// Ignored (returns `false`) if the lengths do not match.
    pub fn tell(&mut self, values: &[f64]) -> bool {
        if values.len() != self.asked.len() || values.is_empty() {
            return false;
        }
        let mut order: Vec<usize> = (0..values.len()).collect();
        let key = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
        order.sort_by(|&a, &b| key(values[a]).total_cmp(&key(values[b])));
        let old = self.mean.clone();
        let mut mean = DVector::zeros(self.n);
        for (w, &i) in self.weights.iter().zip(&order) {
            mean += &self.asked[i] * *w;
        }
        self.mean = mean;
        self.generation += 1;
        let step = (&self.mean - &old) / self.sigma;
        let cs = self.cs;
        self.ps = &self.ps * (1.0 - cs)
            + &self.inv_sqrt_c * &step * (cs * (2.0 - cs) * self.mueff).sqrt();
        let ps_norm = self.ps.norm();
        let decay = 1.0 - libm::pow(1.0 - cs, 2.0 * self.generation as f64);
        let hsig = ps_norm / decay.max(f64::MIN_POSITIVE).sqrt() / self.chi_n
            < 1.4 + 2.0 / (self.n as f64 + 1.0);
        let cc = self.cc;
        let h = if hsig { 1.0 } else { 0.0 };
        self.pc = &self.pc * (1.0 - cc) + &step * (h * (cc * (2.0 - cc) * self.mueff).sqrt());
        let mut rank_mu = DMatrix::zeros(self.n, self.n);
        for (w, &i) in self.weights.iter().zip(&order) {
            let y = (&self.asked[i] - &old) / self.sigma;
            rank_mu += &y * y.transpose() * *w;
        }
        let rank_one = &self.pc * self.pc.transpose();
        let c_old = self.c.clone();
        self.c = &c_old * (1.0 - self.c1 - self.cmu)
            + (rank_one + &c_old * ((1.0 - h) * cc * (2.0 - cc))) * self.c1
            + rank_mu * self.cmu;
        self.sigma *= libm::exp((cs / self.damps) * (ps_norm / self.chi_n - 1.0));
        self.decompose();
        self.asked.clear();
        true
    }

    /// B, D and C^(−1/2) from C (made exactly symmetric first; eigenvalues floored).
    fn decompose(&mut self) {
        let sym = (&self.c + self.c.transpose()) * 0.5;
        self.c = sym.clone();
        let eig = SymmetricEigen::new(sym);
        self.b = eig.eigenvectors;
        self.d = eig.eigenvalues.map(|l| l.max(1e-300).sqrt());
        let inv = DMatrix::from_diagonal(&self.d.map(|d| 1.0 / d));
        self.inv_sqrt_c = &self.b * inv * self.b.transpose();
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use crate::tune::cmaes::*;

    fn minimise(
        f: impl Fn(&[f64]) -> f64,
        x0: &[f64],
        sigma: f64,
        evals: usize,
        seed: u64,
    ) -> (f64, Vec<f64>) {
        let mut es = Cmaes::new(x0, sigma, default_population(x0.len()), seed);
        let mut best = (f64::INFINITY, x0.to_vec());
        let mut used = 0;
        while used < evals {
            let xs = es.ask();
            let fs: Vec<f64> = xs.iter().map(|x| f(x)).collect();
            for (x, v) in xs.iter().zip(&fs) {
                if *v < best.0 {
                    best = (*v, x.clone());
                }
            }
            used += xs.len();
            assert!(es.tell(&fs));
        }
        best
    }

    fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum()
    }

    #[test]
    fn default_population_follows_the_formula() {
        assert_eq!(default_population(1), 4);
        assert_eq!(default_population(2), 6);
        assert_eq!(default_population(4), 8);
        assert_eq!(default_population(10), 10);
    }

    #[test]
    fn converges_on_the_sphere() {
        let (f, x) = minimise(sphere, &[3.0, -2.0, 1.0, 4.0, -1.5], 1.0, 3000, 1);
        assert!(f < 1e-12, "{f} at {x:?}");
    }

    #[test]
    fn converges_on_rosenbrock() {
        // The banana valley needs the covariance to learn its curved direction.
        let (f, x) = minimise(rosenbrock, &[-1.0, 1.5, 0.5, -0.5], 0.5, 12_000, 3);
        assert!(f < 1e-8, "{f} at {x:?}");
        for v in &x {
            assert!((v - 1.0).abs() < 1e-3, "{x:?}");
        }
    }

    #[test]
    fn same_seed_same_points_other_seed_other_points() {
        let run = |seed| minimise(rosenbrock, &[0.0, 0.0, 0.0], 0.3, 600, seed);
        let (a, xa) = run(9);
        let (b, xb) = run(9);
        assert_eq!(a.to_bits(), b.to_bits());
        assert_eq!(xa, xb);
        let (c, _) = run(10);
        assert_ne!(a.to_bits(), c.to_bits());
    }

    #[test]
    fn a_mismatched_tell_is_refused() {
        let mut es = Cmaes::new(&[0.0, 0.0], 0.3, 6, 1);
        assert!(!es.tell(&[1.0; 6]), "nothing asked yet");
        let xs = es.ask();
        assert_eq!(xs.len(), 6);
        assert!(!es.tell(&[1.0; 5]));
        assert!(es.tell(&[1.0, 2.0, f64::NAN, 0.5, 3.0, 4.0]));
        assert_eq!(es.generation(), 1);
    }
}
