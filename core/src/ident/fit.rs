//! The output-error fit of one axis: the parameters of
//! `ẍ = b·u − β·ẋ − f(ẋ) − l` (per unit mass: b = K_t/M, β = B/M, the Stribeck friction
//! f with Coulomb and static levels F_c/M, F_s/M and velocity V_s, the load F_L/M) that
//! make the model, driven by the logged current, reproduce the logged velocity (the
//! backward difference of the encoder positions, as the model's own positions are
//! differenced). The model is simulated like the simulated stage: the current held over
//! each period, the plant's semi-implicit Euler with Karnopp stick–slip on a sub-step.
//!
//! From current and position alone only the ratios to the mass are identified: K_t and M
//! scale together. [`AxisFit::physical`] turns the ratios into forces with the mass the
//! nominal K_t implies, M = K_t,nominal / b.
//!
//! The solver is the MINPACK-style Levenberg–Marquardt of the `levenberg-marquardt` crate
//! over parameters scaled by their starting values (logarithmically for the positive ones);
//! the Jacobian is by central differences.
//! Standard errors come from that Jacobian at the optimum: cov = σ²·(JᵀJ)⁻¹ with σ² the
//! residual variance. They assume white residuals, which the closed-loop, quantised data
//! do not quite give, so read them as a lower bound.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra034::{DMatrix, DVector, Dyn, Owned};

use crate::integrator::{ExactStep, Integrator};
use crate::plant::{step_axis, AxisParams, AxisState};

/// Names of the fitted parameters, in [`Ratios::to_vec`] order.
pub const NAMES: [&str; 6] = [
    "b",
    "viscous_per_mass",
    "coulomb_per_mass",
    "stiction_per_mass",
    "stribeck_velocity",
    "load_per_mass",
];

/// The identifiable parameters of one axis, per unit mass. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ratios {
    /// b = K_t/M, m/s²/A.
    pub b: f64,
    /// B/M, 1/s.
    pub viscous: f64,
    /// F_c/M, m/s².
    pub coulomb: f64,
    /// F_s/M, m/s².
    pub stiction: f64,
    /// V_s, m/s.
    pub stribeck_velocity: f64,
    /// F_L/M, m/s².
    pub load: f64,
}

impl Ratios {
    /// The ratios of an axis.
    pub fn of(p: &AxisParams) -> Self {
        Ratios {
            b: p.kt / p.mass,
            viscous: p.viscous / p.mass,
            coulomb: p.coulomb / p.mass,
            stiction: p.stiction / p.mass,
            stribeck_velocity: p.stribeck_velocity,
            load: p.load / p.mass,
        }
    }

    /// As a vector, [`NAMES`] order.
    pub fn to_vec(self) -> [f64; 6] {
        [
            self.b,
            self.viscous,
            self.coulomb,
            self.stiction,
            self.stribeck_velocity,
            self.load,
        ]
    }

    /// From a vector in [`NAMES`] order.
    pub fn from_vec(v: &[f64]) -> Self {
        let g = |i: usize| v.get(i).copied().unwrap_or(0.0);
        Ratios {
            b: g(0),
            viscous: g(1),
            coulomb: g(2),
            stiction: g(3),
            stribeck_velocity: g(4),
            load: g(5),
        }
    }

    /// The axis with these ratios and mass `mass` (K_t = b·M), backlash `backlash`.
    pub fn physical(&self, mass: f64, backlash: f64) -> AxisParams {
        AxisParams {
            kt: self.b * mass,
            mass,
            viscous: self.viscous * mass,
            load: self.load * mass,
            coulomb: self.coulomb * mass,
            stiction: self.stiction * mass,
            stribeck_velocity: self.stribeck_velocity,
            backlash,
        }
    }

    /// The unit-mass axis the simulation integrates.
    fn unit_axis(&self) -> AxisParams {
        AxisParams {
            kt: self.b,
            mass: 1.0,
            viscous: self.viscous,
            load: self.load,
            coulomb: self.coulomb.abs(),
            stiction: self.stiction.abs(),
            stribeck_velocity: self.stribeck_velocity.abs().max(1e-9),
            backlash: 0.0,
        }
    }
}

/// The fit's first starting point: the nominal axis `nominal`, except V_s, which starts at
/// the RMS of the measured speed (the backward differences of `x` over `period`): a
/// nominal Stribeck velocity far above any speed the excitation reaches (the paper's
/// 10 m/s) would leave the solver on a flat curve.
pub fn nominal_start(nominal: &AxisParams, x: &[f64], period: f64) -> Ratios {
    let mut start = Ratios::of(nominal);
    let v = velocity(x, period);
    let rms = (v.iter().map(|a| a * a).sum::<f64>() / v.len().max(1) as f64).sqrt();
    if rms > 0.0 && rms.is_finite() {
        start.stribeck_velocity = rms;
    }
    start
}

/// How the model is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Control period, s.
    pub period: f64,
    /// Integration sub-steps per period.
    pub substeps: usize,
    /// The integrator (the scenario's, so that a simulated log is modelled as simulated).
    pub integrator: Integrator,
}

/// Positions of the model from rest at `x0`, driven by `u` held over each period: entry k
/// is the position before `u[k]` acts (as the log records it), `u.len()` entries.
/// `s.substeps` must be the integrator's count for the period (as
/// [`Integrator::substeps`] gives it).
pub fn simulate(r: &Ratios, u: &[f64], x0: f64, s: Sampling) -> Vec<f64> {
    let p = r.unit_axis();
    let n = s.substeps.max(1);
    let h = s.period / n as f64;
    let mut st = AxisState {
        pos: x0,
        stuck: true,
        ..AxisState::default()
    };
    let mut out = Vec::with_capacity(u.len());
    let exact = ExactStep::new(&p, h);
    for &uk in u {
        out.push(st.pos);
        let force = p.kt * uk - p.load;
        for _ in 0..n {
            match s.integrator {
                Integrator::Euler => step_axis(&p, &mut st, force, h),
                Integrator::Exact => exact.advance(&p, &mut st, force),
            }
        }
    }
    out
}

/// Backward differences of `x` over `period` (the first is 0), m/s.
pub fn velocity(x: &[f64], period: f64) -> Vec<f64> {
    let mut v = Vec::with_capacity(x.len());
    v.push(0.0);
    v.extend(x.windows(2).map(|w| (w[1] - w[0]) / period));
    v
}

/// One axis's fit.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisFit {
    /// The estimates.
    pub estimate: Ratios,
    /// Their standard errors, [`NAMES`] order (infinite when the data do not identify one).
    pub std_error: [f64; 6],
    /// 100·(1 − NRMSE) of the velocity on the held-out segment, %.
    pub fit_percent: f64,
    /// RMS of the velocity residual over the fitted segment, m/s.
    pub residual_rms: f64,
    /// Samples fitted (the first ones) and held out (the rest).
    pub fitted: usize,
    /// Samples held out.
    pub held_out: usize,
    /// The solver's iterations (residual evaluations).
    pub evaluations: usize,
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct FitError(pub String);

/// Which parameters are positive and solved for as log(θ/θ₀): all but the load, whose
/// sign depends on the axis's inclination. A non-physical optimum (a negative viscous
/// coefficient trading off against a Stribeck curve) is then out of reach.
const POSITIVE: [bool; 6] = [true, true, true, true, true, false];

struct Problem<'a> {
    u: &'a [f64],
    v: &'a [f64],
    x0: f64,
    sampling: Sampling,
    scale: [f64; 6],
    p: DVector<f64>,
    evaluations: std::cell::Cell<usize>,
}

impl Problem<'_> {
    fn ratios(&self, p: &DVector<f64>) -> Ratios {
        let v: Vec<f64> = (0..6)
            .map(|i| {
                if POSITIVE[i] {
                    // Bounded, so that no trial step overflows: e^±40 spans any plant.
                    self.scale[i] * libm::exp(p[i].clamp(-40.0, 40.0))
                } else {
                    self.scale[i] * p[i]
                }
            })
            .collect();
        Ratios::from_vec(&v)
    }

    fn residual_at(&self, p: &DVector<f64>) -> DVector<f64> {
        self.evaluations.set(self.evaluations.get() + 1);
        let xm = simulate(&self.ratios(p), self.u, self.x0, self.sampling);
        let vm = velocity(&xm, self.sampling.period);
        DVector::from_iterator(self.v.len(), vm.iter().zip(self.v).map(|(a, b)| a - b))
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.p.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.residual_at(&self.p);
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.p.len();
        let mut j = DMatrix::zeros(self.v.len(), n);
        for i in 0..n {
            // A relative step wide enough to average over the stick–slip switching.
            let h = if POSITIVE[i] {
                1e-3
            } else {
                1e-3 * self.p[i].abs().max(1e-2)
            };
            let mut hi = self.p.clone();
            let mut lo = self.p.clone();
            hi[i] += h;
            lo[i] -= h;
            let col = (self.residual_at(&hi) - self.residual_at(&lo)) / (2.0 * h);
            j.set_column(i, &col);
        }
        j.iter().all(|v| v.is_finite()).then_some(j)
    }
}

/// A starting point by equation error: least squares of the differenced velocity on
/// `[u, −ẋ, −sign ẋ, −1]` over the samples where the axis moves the same way over three
/// periods, giving b, B/M, a Coulomb level and the load. F_s/M starts at the Coulomb level
/// times the nominal F_s/F_c ratio (at least 1.2), V_s at `fallback.stribeck_velocity`.
/// `None` when the data hold too little motion (fewer than 50 such samples), or the least
/// squares give a non-physical b. A non-positive viscous estimate falls back to the nominal.
pub fn equation_error_start(
    u: &[f64],
    x: &[f64],
    period: f64,
    fallback: &Ratios,
) -> Option<Ratios> {
    let v = velocity(x, period);
    let mut rows: Vec<[f64; 4]> = Vec::new();
    let mut target = Vec::new();
    let floor = 4.0
        * (x.windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .filter(|d| *d > 0.0)
            .fold(f64::INFINITY, f64::min))
        / period;
    for k in 2..v.len().saturating_sub(1) {
        let (a, b, c) = (v[k - 1], v[k], v[k + 1]);
        let same =
            (a > floor && b > floor && c > floor) || (a < -floor && b < -floor && c < -floor);
        if !same {
            continue;
        }
        // v[k] is the mean velocity over period k−1, v[k+1] over period k: their difference
        // spans the two periods' currents.
        let uk = 0.5 * (u[k - 1] + u[k]);
        rows.push([uk, -x_mid(b, c), -b.signum(), -1.0]);
        target.push((c - b) / period);
    }
    if rows.len() < 50 {
        return None;
    }
    let a = DMatrix::from_fn(rows.len(), 4, |i, j| rows[i][j]);
    let y = DVector::from_vec(target);
    let sol = a.svd(true, true).solve(&y, 1e-12).ok()?;
    if !(sol[0].is_finite() && sol[0] > 0.0) {
        return None;
    }
    let ratio = (fallback.stiction / fallback.coulomb).max(1.2);
    let fc = sol[2].abs();
    Some(Ratios {
        b: sol[0],
        viscous: if sol[1] > 0.0 {
            sol[1]
        } else {
            fallback.viscous
        },
        coulomb: fc,
        stiction: fc * ratio,
        stribeck_velocity: fallback.stribeck_velocity,
        load: sol[3],
    })
}

fn x_mid(a: f64, b: f64) -> f64 {
    0.5 * (a + b)
}

/// √diag(σ²·(JᵀJ)⁻¹) in the parameters θ, from the Jacobian `j` in the solver's p, with
/// dθ/dp = `slope(i)`. A parameter the residual does not depend on (its column vanishes:
/// a friction level driven to zero, say) gets an infinite error and is left out of the
/// inverse, so that it does not take the others' errors with it.
fn std_errors(j: &DMatrix<f64>, sigma2: f64, slope: impl Fn(usize) -> f64) -> [f64; 6] {
    let norms: Vec<f64> = (0..6).map(|i| j.column(i).norm()).collect();
    let top = norms.iter().cloned().fold(0.0, f64::max);
    let keep: Vec<usize> = (0..6).filter(|&i| norms[i] > 1e-9 * top).collect();
    let mut out = [f64::INFINITY; 6];
    if keep.is_empty() {
        return out;
    }
    let sub = DMatrix::from_fn(j.nrows(), keep.len(), |r, c| j[(r, keep[c])]);
    let Some(inv) = (sub.transpose() * &sub).try_inverse() else {
        return out;
    };
    for (c, &i) in keep.iter().enumerate() {
        let var = sigma2 * inv[(c, c)];
        if var.is_finite() && var >= 0.0 {
            out[i] = var.sqrt() * slope(i);
        }
    }
    out
}

/// Fit the model to current `u` and encoder positions `x` (one axis, one row per period),
/// from `start` (the nominal model) and from the equation-error start
/// ([`equation_error_start`]), keeping the better. The first `fit_share` of the samples
/// are fitted, the rest held out for the fit percentage.
pub fn fit_axis(
    u: &[f64],
    x: &[f64],
    sampling: Sampling,
    start: &Ratios,
    fit_share: f64,
) -> Result<AxisFit, FitError> {
    let n_fit = ((u.len() as f64 * fit_share.clamp(0.1, 1.0)) as usize)
        .max(50)
        .min(u.len());
    let mut results = vec![fit_from(u, x, sampling, start, fit_share)];
    if let Some(s2) = equation_error_start(&u[..n_fit], &x[..n_fit], sampling.period, start) {
        results.push(fit_from(u, x, sampling, &s2, fit_share));
    }
    let evaluations: usize = results.iter().flatten().map(|f| f.evaluations).sum();
    let mut first_error = None;
    let mut best: Option<AxisFit> = None;
    for r in results {
        match r {
            Ok(f) => {
                if best
                    .as_ref()
                    .is_none_or(|b| f.residual_rms < b.residual_rms)
                {
                    best = Some(f);
                }
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    match best {
        Some(b) => Ok(AxisFit { evaluations, ..b }),
        None => Err(first_error.unwrap_or(FitError("no fit".into()))),
    }
}

/// [`fit_axis`] from one starting point.
pub fn fit_from(
    u: &[f64],
    x: &[f64],
    sampling: Sampling,
    start: &Ratios,
    fit_share: f64,
) -> Result<AxisFit, FitError> {
    if u.len() != x.len() || u.len() < 100 {
        return Err(FitError(format!(
            "need at least 100 samples of current and position of equal length, got {} and {}",
            u.len(),
            x.len()
        )));
    }
    let n_fit = ((u.len() as f64 * fit_share.clamp(0.1, 1.0)) as usize).max(50);
    let v_all = velocity(x, sampling.period);
    let first = start.to_vec();
    let scale: [f64; 6] = std::array::from_fn(|i| match (POSITIVE[i], first[i].abs() > 1e-12) {
        (true, true) => first[i].abs(),
        (true, false) => 1e-6,
        (false, true) => first[i],
        (false, false) => 1.0,
    });
    let p0 = DVector::from_fn(6, |i, _| {
        if POSITIVE[i] {
            0.0
        } else {
            first[i] / scale[i]
        }
    });
    let problem = Problem {
        u: &u[..n_fit],
        v: &v_all[..n_fit],
        x0: x[0],
        sampling,
        scale,
        p: p0,
        evaluations: std::cell::Cell::new(0),
    };
    let (problem, report) = LevenbergMarquardt::new()
        // At most 20·(n + 1) residual evaluations besides the Jacobians: the stick–slip
        // optimum is reached in far fewer when the start is good, and a bad start is cut short.
        .with_patience(20)
        .minimize(problem);
    if !report.objective_function.is_finite() {
        return Err(FitError(format!(
            "the solver failed: {:?}",
            report.termination
        )));
    }
    // The friction levels and V_s enter by magnitude (V_s squared): report them positive.
    let mut estimate = problem.ratios(&problem.p);
    estimate.coulomb = estimate.coulomb.abs();
    estimate.stiction = estimate.stiction.abs();
    estimate.stribeck_velocity = estimate.stribeck_velocity.abs();
    let r = problem.residual_at(&problem.p);
    let m = r.len();
    let ssr = r.norm_squared();
    if !ssr.is_finite() {
        return Err(FitError(format!(
            "the solver ended on a model that does not simulate ({:?})",
            report.termination
        )));
    }
    let sigma2 = ssr / (m.saturating_sub(6).max(1)) as f64;
    let est_vec = estimate.to_vec();
    let std_error = match problem.jacobian() {
        Some(j) => std_errors(&j, sigma2, |i| {
            // dθ/dp: θ for a log-scaled parameter, the scale for the load.
            if POSITIVE[i] {
                est_vec[i].abs()
            } else {
                scale[i].abs()
            }
        }),
        None => [f64::INFINITY; 6],
    };
    let xm = simulate(&estimate, u, x[0], sampling);
    let vm = velocity(&xm, sampling.period);
    let held = &v_all[n_fit..];
    let fit_percent = if held.len() > 1 {
        let mean = held.iter().sum::<f64>() / held.len() as f64;
        let err: f64 = held
            .iter()
            .zip(&vm[n_fit..])
            .map(|(a, b)| (a - b).powi(2))
            .sum();
        let spread: f64 = held.iter().map(|a| (a - mean).powi(2)).sum();
        100.0 * (1.0 - (err / spread.max(f64::MIN_POSITIVE)).sqrt())
    } else {
        f64::NAN
    };
    Ok(AxisFit {
        estimate,
        std_error,
        fit_percent,
        residual_rms: (ssr / m as f64).sqrt(),
        fitted: n_fit,
        held_out: u.len() - n_fit,
        evaluations: problem.evaluations.get(),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn noiseless_model_data_are_fitted_back() {
        let truth = Ratios {
            b: 250.0,
            viscous: 30.0,
            coulomb: 40.0,
            stiction: 60.0,
            stribeck_velocity: 0.01,
            load: 20.0,
        };
        let s = Sampling {
            period: 1e-3,
            substeps: 10,
            integrator: Integrator::Euler,
        };
        let u: Vec<f64> = (0..2000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                0.35 * (libm::sin(std::f64::consts::TAU * 7.0 * t)
                    + 0.5 * libm::sin(std::f64::consts::TAU * 23.0 * t))
                    + 0.08
            })
            .collect();
        let x = simulate(&truth, &u, 0.0, s);
        let start = Ratios {
            b: 200.0,
            viscous: 40.0,
            coulomb: 30.0,
            stiction: 50.0,
            stribeck_velocity: 0.015,
            load: 25.0,
        };
        let f = fit_axis(&u, &x, s, &start, 0.75).unwrap();
        let (e, t) = (f.estimate.to_vec(), truth.to_vec());
        for i in 0..6 {
            assert!(
                (e[i] / t[i] - 1.0).abs() < 1e-3,
                "{}: {} vs {}",
                NAMES[i],
                e[i],
                t[i]
            );
        }
        assert!(f.fit_percent > 99.0, "{}", f.fit_percent);
    }
}
