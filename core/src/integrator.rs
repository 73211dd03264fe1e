//! How the simulated stage integrates the plant of [`crate::plant`] over a control period.
//!
//! Within a control period the applied force `F` of each axis (motor, load, disturbance and
//! coupling: everything but friction) is constant, so between friction events an axis obeys
//! the linear ODE `M·v̇ = F − B·v − F_f·sgn(v)`. Two integrators are offered:
//!
//! * [`Integrator::Euler`], the original: semi-implicit Euler on a fixed sub-step with a
//!   Karnopp stick–slip rule ([`crate::plant::step_axis`]), first order. Its sub-step count is
//!   `ceil(T/h)`, kept bit for bit so scenarios written before the choice existed keep their
//!   runs.
//! * [`Integrator::Exact`]: piecewise-exact integration. On each sub-interval the friction
//!   magnitude `F_f = Stribeck(v)` is held, and the linear ODE is
//!   solved in closed form (the exponential solution, evaluated through `expm1`-style
//!   functions so that `B → 0` loses nothing). A zero-velocity crossing is located
//!   analytically; the axis stops there and the stick/breakaway rule decides the rest of
//!   the sub-interval: `|F| ≤ F_s` stays stuck, otherwise the axis breaks away in the
//!   direction of `F` against the static friction. The only approximation is holding the
//!   Stribeck magnitude over a sub-interval, at its value at the sub-interval's mid-time
//!   (predicted with the magnitude at the start), which is second order in the sub-step;
//!   the magnitude varies little anyway (by `(F_s − F_c)·(v/V_s)²`, 10⁻⁶ N at stage
//!   speeds), so the result barely depends on the sub-step. Its sub-step count
//!   is [`substep_count`], which reads a ratio within rounding of a whole number as that number.
//!
//! `libm` supplies every transcendental function, so native and wasm builds agree to the bit.

use serde::{Deserialize, Serialize};

use crate::plant::{step_axis, AxisParams, AxisState};

/// The plant integration scheme a scenario uses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Semi-implicit Euler with Karnopp stick–slip, first order (scenarios without the field).
    #[default]
    Euler,
    /// Exact integration of the linear part between friction events, with located stops.
    Exact,
}

impl Integrator {
    /// Both integrators, in display order.
    pub const ALL: [Integrator; 2] = [Integrator::Euler, Integrator::Exact];

    /// The identifier used in JSON and on the command line.
    pub fn id(self) -> &'static str {
        match self {
            Integrator::Euler => "euler",
            Integrator::Exact => "exact",
        }
    }

    /// A human-readable name.
    pub fn label(self) -> &'static str {
        match self {
            Integrator::Euler => "Semi-implicit Euler (first order)",
            Integrator::Exact => "Exact between friction events (converged)",
        }
    }

    /// Parse an [`Integrator::id`].
    pub fn from_id(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.id() == s)
    }

    /// Whether this is the default, [`Integrator::Euler`] (which scenarios do not write out).
    pub fn is_euler(&self) -> bool {
        *self == Integrator::Euler
    }

    /// Sub-steps per control `period` for a largest sub-step `substep`: Euler keeps its
    /// original `ceil(T/h)`; the exact integrator uses [`substep_count`].
    pub fn substeps(self, period: f64, substep: f64) -> usize {
        match self {
            Integrator::Euler => ((period / substep).ceil() as usize).max(1),
            Integrator::Exact => substep_count(period, substep),
        }
    }

    /// Advance one axis by `h` under the constant applied force `force`, N.
    pub fn step(self, p: &AxisParams, s: &mut AxisState, force: f64, h: f64) {
        match self {
            Integrator::Euler => step_axis(p, s, force, h),
            Integrator::Exact => step_exact(p, s, force, h),
        }
    }
}

/// The number of sub-steps of at most `substep` that fill `period`: `ceil(period/substep)`,
/// except that a ratio within a few ulps of a whole number counts as that number (1e-3 / 1e-6
/// is 1000.0000000000001 in floating point; it means 1000 sub-steps, not 1001). At least 1.
pub fn substep_count(period: f64, substep: f64) -> usize {
    let ratio = period / substep;
    let nearest = ratio.round();
    let n = if (ratio - nearest).abs() <= 4.0 * f64::EPSILON * nearest {
        nearest
    } else {
        ratio.ceil()
    };
    (n as usize).max(1)
}

/// (1 − e⁻ᶻ)/z for z ≥ 0 (1 at z = 0), accurate to a few ulps for every z.
fn phi1(z: f64) -> f64 {
    if z == 0.0 {
        1.0
    } else {
        -libm::expm1(-z) / z
    }
}

/// (z − 1 + e⁻ᶻ)/z² for z ≥ 0 (½ at z = 0): the series below 0.1, where the closed form
/// cancels, else the closed form (relative error under 2·ulp/z ≤ 20 ulps there).
fn phi2(z: f64) -> f64 {
    if z < 0.1 {
        // Σ (−z)ⁿ/(n+2)!, n = 0..=10: the first term left out is below 10⁻¹⁹.
        let mut term = 0.5;
        let mut sum = 0.5;
        for n in 1..=10 {
            term *= -z / (n as f64 + 2.0);
            sum += term;
        }
        sum
    } else {
        (z + libm::expm1(-z)) / (z * z)
    }
}

/// ln(1 + y)/y for y ≥ 0 (1 at y = 0).
fn log1p_ratio(y: f64) -> f64 {
    if y == 0.0 {
        1.0
    } else {
        libm::log1p(y) / y
    }
}

/// φ₁ = ∫₀ᵗ e^{−ks} ds and φ₂ = ∫₀ᵗ φ₁ for one decay rate `k` and duration `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Phis {
    t: f64,
    p1: f64,
    p2: f64,
}

impl Phis {
    fn new(k: f64, t: f64) -> Self {
        let z = k * t;
        Phis {
            t,
            p1: t * phi1(z),
            p2: t * t * phi2(z),
        }
    }
}

/// State after `t` of `v̇ = a − k·v` from velocity `v0`: (Δx, v). Exact, with `k ≥ 0` (B/M)
/// and `a` the acceleration at zero speed ((F − σ·F_f)/M).
fn linear_motion(v0: f64, a: f64, k: f64, t: f64) -> (f64, f64) {
    motion(v0, a, k, &Phis::new(k, t))
}

/// [`linear_motion`] over the duration `f.t` of precomputed `f`.
fn motion(v0: f64, a: f64, k: f64, f: &Phis) -> (f64, f64) {
    // v(t) = v0·e^{−kt} + a·(1 − e^{−kt})/k = v0 + (a − k·v0)·φ₁,
    // x(t) − x0 = v0·φ₁ + a·φ₂.
    (v0 * f.p1 + a * f.p2, v0 + (a - k * v0) * f.p1)
}

/// [`motion`] over `t`, from `cached` when `t` is its duration.
fn motion_over(v0: f64, a: f64, k: f64, t: f64, cached: &Phis) -> (f64, f64) {
    if t == cached.t {
        motion(v0, a, k, cached)
    } else {
        linear_motion(v0, a, k, t)
    }
}

/// Time for `v̇ = a − k·v` to bring `v0` to rest, when `a` opposes `v0` (it then always does).
fn stop_time(v0: f64, a: f64, k: f64) -> f64 {
    // v(τ) = 0 ⇔ e^{−kτ} = a/(a − k·v0) ⇔ τ = ln(1 + k·v0/(−a))/k = (−v0/a)·L(−k·v0/a).
    let t0 = -v0 / a;
    t0 * log1p_ratio(k * t0)
}

/// Advance one axis by `h` under the constant applied force `force` (everything except
/// friction), N: the exact integrator (see the module documentation).
pub fn step_exact(p: &AxisParams, s: &mut AxisState, force: f64, h: f64) {
    ExactStep::new(p, h).advance(p, s, force);
}

/// The exact integrator's step `h` for one axis, with the exponential integrals of a whole
/// and a half step computed once (bit for bit what [`step_exact`] computes each time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactStep {
    k: f64,
    full: Phis,
    half: Phis,
}

impl ExactStep {
    /// Steps of `h` for the axis `p`.
    pub fn new(p: &AxisParams, h: f64) -> Self {
        let k = p.viscous / p.mass;
        ExactStep {
            k,
            full: Phis::new(k, h),
            half: Phis::new(k, 0.5 * h),
        }
    }

    /// Advance the axis `p` (the one this step was made for) by one step under the
    /// constant applied force `force`, N.
    pub fn advance(&self, p: &AxisParams, s: &mut AxisState, force: f64) {
        let k = self.k;
        let mut left = self.full.t;
        // At most two pieces: a located stop ends the first; a breakaway after it
        // accelerates away from zero speed (the force then exceeds F_s ≥ F_f) and cannot
        // stop again.
        for _ in 0..2 {
            let (sigma, start_friction) = if s.vel == 0.0 {
                if force.abs() <= p.stiction {
                    s.stuck = true;
                    return;
                }
                // Breakaway: the friction at zero speed is the static value, opposing the
                // force.
                (force.signum(), p.stiction)
            } else {
                (s.vel.signum(), p.stribeck(s.vel))
            };
            s.stuck = false;
            let friction = self.midpoint_friction(p, s.vel, force, sigma, start_friction, left);
            let a = (force - sigma * friction) / p.mass;
            if a * sigma < 0.0 {
                let tau = stop_time(s.vel, a, k);
                if tau < left {
                    let (dx, _) = linear_motion(s.vel, a, k, tau);
                    s.pos += dx;
                    s.vel = 0.0;
                    left -= tau;
                    continue;
                }
            }
            let (dx, v) = motion_over(s.vel, a, k, left, &self.full);
            s.pos += dx;
            // Rounding may leave a stop that falls at the very end a hair across zero.
            s.vel = if v * sigma < 0.0 { 0.0 } else { v };
            return;
        }
    }

    /// The Stribeck magnitude held over a moving piece of at most `left` that starts at
    /// `v0` in direction `sigma`: the curve's value at the piece's mid-time, predicted with
    /// the magnitude at its start (`start_friction`). This makes the hold second order in
    /// the step.
    fn midpoint_friction(
        &self,
        p: &AxisParams,
        v0: f64,
        force: f64,
        sigma: f64,
        start_friction: f64,
        left: f64,
    ) -> f64 {
        let a = (force - sigma * start_friction) / p.mass;
        let end = if a * sigma < 0.0 {
            stop_time(v0, a, self.k).min(left)
        } else {
            left
        };
        let (_, v_mid) = motion_over(v0, a, self.k, 0.5 * end, &self.half);
        // Within the piece the velocity keeps its sign; rounding aside.
        let v_mid = if v_mid * sigma < 0.0 { 0.0 } else { v_mid };
        p.stribeck(v_mid)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests;
