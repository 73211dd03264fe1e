//! Per-axis trajectory-tracking controllers behind one [`Controller`] trait.
//!
//! Conventions (paper eq. 15): `e = x_d − x`, `ė = ẋ_d − ẋ`, sliding variable
//! `s = −(c₁·e + ė)`, so `s < 0` while the axis lags its reference. `b = K_t/M` comes from
//! the controller's nominal model. Every output is broken into its terms so they can be
//! plotted: `u = equivalent + switching + adaptive + feedback`.

use serde::{Deserialize, Serialize};

use crate::cmac::{Basis, Cmac, CmacLayout};
use crate::plant::AxisParams;

/// Reference for one axis at one control instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AxisReference {
    /// Desired position x_d, m.
    pub pos: f64,
    /// Desired velocity ẋ_d, m/s.
    pub vel: f64,
    /// Desired acceleration ẍ_d, m/s².
    pub acc: f64,
}

/// What the controller knows of the axis: measured position and estimated velocity.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AxisMeasurement {
    /// Measured (quantised) position, m.
    pub pos: f64,
    /// Estimated velocity, m/s.
    pub vel: f64,
}

/// One control update, broken into its terms (all in A, except `s`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ControlOutput {
    /// Total current command, A.
    pub u: f64,
    /// Model-based equivalent control (SMC) or feed-forward (PID), A.
    pub equivalent: f64,
    /// Switching (reaching) term, A.
    pub switching: f64,
    /// Learned CMAC term ξᵀθ, A.
    pub adaptive: f64,
    /// Linear feedback: PID's P, I and D, and the cross-coupled contour correction
    /// ([`crate::cross_coupling`]) when it is on, A.
    pub feedback: f64,
    /// Sliding variable s = −(c₁e + ė), m/s.
    pub s: f64,
}

/// A per-axis controller. `update` is called once per control period `dt` (s).
pub trait Controller {
    /// Compute the current command for this period.
    fn update(&mut self, r: &AxisReference, m: &AxisMeasurement, dt: f64) -> ControlOutput;
    /// Forget all internal state (integrators, learned weights).
    fn reset(&mut self);
    /// Freeze (or release) adaptation and integration, for example while feedback is stale
    /// or the output is saturated (anti-windup). The default does nothing.
    fn set_frozen(&mut self, _frozen: bool) {}
}

/// How the reaching term uses the sliding variable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Switching {
    /// The paper's sgn(s).
    Sign,
    /// A boundary layer sat(s/Φ), Φ in m/s.
    Boundary {
        /// Boundary-layer width Φ, m/s.
        phi: f64,
    },
}

impl Switching {
    fn apply(self, s: f64) -> f64 {
        match self {
            Switching::Sign => {
                if s > 0.0 {
                    1.0
                } else if s < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Switching::Boundary { phi } => (s / phi).clamp(-1.0, 1.0),
        }
    }
}

/// Gains of the CMAC sliding-mode controllers; the same struct serves DFCMACSMC and the
/// conventional CMAC SMC. The two share every gain; their networks differ in the basis and in
/// the association (the fuzzy one activates a 5 × 5 neighbourhood per layer, the binary one a
/// single hypercube; see [`crate::cmac`]), so at equal r₁ their effective adaptation gains
/// Σξ² differ (about 1.57× at the origin with the shipped layout).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmacSmcGains {
    /// Sliding-surface slope c₁, 1/s.
    pub c1: f64,
    /// Reaching gain η, m/s² (the switching current is η/b).
    pub eta: f64,
    /// Learning rate r₁ of θ̇ = −r₁·s·b·ξ, A²·s²/m² (θ in A, s in m/s, b in m/(s²·A)). This
    /// crate's r₁ absorbs the paper's factor 2 (eq. 22 writes θ̇ = −2r₁·s·b·ξ), so it is twice
    /// the paper's r₁ in the same units.
    pub r1: f64,
    /// Input scaling: the network sees z = (e / e_range, ė / edot_range) clipped to [−1, 1].
    /// Error range, m.
    pub e_range: f64,
    /// Error-rate range, m/s.
    pub edot_range: f64,
    /// Network structure.
    pub layout: CmacLayout,
    /// sgn(s) or a boundary layer.
    pub switching: Switching,
    /// Bounded adaptation: projection of each weight onto ±bound, A (∞ = off).
    pub weight_bound: f64,
    /// σ-modification: fraction each active weight decays per update (0 = off).
    pub leakage: f64,
}

/// The paper's DFCMACSMC (Gaussian basis) or its conventional CMAC SMC baseline (binary).
#[derive(Debug, Clone)]
pub struct CmacSmc {
    gains: CmacSmcGains,
    b: f64,
    net: Cmac,
    frozen: bool,
}

impl CmacSmc {
    /// A controller for an axis whose nominal model is `nominal`.
    pub fn new(gains: CmacSmcGains, basis: Basis, nominal: &AxisParams) -> Self {
        CmacSmc {
            gains,
            b: nominal.gain(),
            net: Cmac::new(gains.layout, basis),
            frozen: false,
        }
    }

    /// The network (for inspection in tests and the UI).
    pub fn network(&self) -> &Cmac {
        &self.net
    }

    /// The gains.
    pub fn gains(&self) -> &CmacSmcGains {
        &self.gains
    }
}

impl Controller for CmacSmc {
    fn update(&mut self, r: &AxisReference, m: &AxisMeasurement, dt: f64) -> ControlOutput {
        let g = &self.gains;
        let e = r.pos - m.pos;
        let edot = r.vel - m.vel;
        let s = -(g.c1 * e + edot);
        let z = [e / g.e_range, edot / g.edot_range];
        self.net.associate(z);
        let switching = -g.eta * g.switching.apply(s) / self.b;
        // θ̇ = −r₁·s·b·ξ, integrated over one period (explicit Euler), and applied in this
        // period's output so the learned term carries no extra sample of delay.
        let adaptive = if self.frozen {
            self.net.output()
        } else {
            self.net
                .adapt_and_output(-g.r1 * s * self.b * dt, g.weight_bound, g.leakage)
        };
        ControlOutput {
            u: adaptive + switching,
            switching,
            adaptive,
            s,
            ..Default::default()
        }
    }

    fn reset(&mut self) {
        self.net.reset();
    }

    fn set_frozen(&mut self, frozen: bool) {
        self.frozen = frozen;
    }
}

/// PID with velocity and acceleration feed-forward (LinuxCNC's FF1/FF2) and friction
/// feed-forward.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidGains {
    /// Proportional gain, A/m.
    pub kp: f64,
    /// Integral gain, A/(m·s).
    pub ki: f64,
    /// Derivative gain, A·s/m.
    pub kd: f64,
    /// Velocity feed-forward FF1, A·s/m.
    pub ff1: f64,
    /// Acceleration feed-forward FF2, A·s²/m.
    pub ff2: f64,
    /// Friction feed-forward: current added in the direction of the reference velocity, A.
    /// The direction is smoothed: `ff_friction · clamp(ẋ_d / ff_friction_velocity, −1, 1)`.
    pub ff_friction: f64,
    /// Boundary layer of the friction feed-forward's direction, m/s: below this reference
    /// speed the feed-forward is proportional to it, above it is the full `ff_friction`.
    /// Scenarios written before the field existed read as [`FF_FRICTION_VELOCITY`].
    #[serde(default = "default_ff_friction_velocity")]
    pub ff_friction_velocity: f64,
    /// Constant bias current (load compensation), A.
    pub bias: f64,
    /// Integrator clamp, A.
    pub i_limit: f64,
}

/// The friction feed-forward's boundary layer before it was a field, 0.1 mm/s (also the
/// classic SMC's, which smooths its model friction's direction the same way).
pub const FF_FRICTION_VELOCITY: f64 = 1e-4;

fn default_ff_friction_velocity() -> f64 {
    FF_FRICTION_VELOCITY
}

/// PID + FF controller.
#[derive(Debug, Clone)]
pub struct PidFf {
    gains: PidGains,
    integral: f64,
    frozen: bool,
    /// The last update's P, I and D terms, A.
    last: [f64; 3],
}

impl PidFf {
    /// The integrator's state, A (within ±`i_limit`).
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// The gains.
    pub fn gains(&self) -> &PidGains {
        &self.gains
    }

    /// The last update's proportional, integral and derivative terms, A: their sum, in this
    /// order, is the update's [`ControlOutput::feedback`] bit for bit.
    pub fn terms(&self) -> [f64; 3] {
        self.last
    }

    /// A PID controller with zero integrator.
    pub fn new(gains: PidGains) -> Self {
        PidFf {
            gains,
            integral: 0.0,
            frozen: false,
            last: [0.0; 3],
        }
    }

    /// Feed-forward gains from a nominal model: FF1 = B/K_t, FF2 = M/K_t, friction and load
    /// from the nominal friction and load.
    pub fn feedforward_from(nominal: &AxisParams) -> (f64, f64, f64, f64) {
        (
            nominal.viscous / nominal.kt,
            nominal.mass / nominal.kt,
            nominal.coulomb / nominal.kt,
            nominal.load / nominal.kt,
        )
    }
}

impl Controller for PidFf {
    fn update(&mut self, r: &AxisReference, m: &AxisMeasurement, dt: f64) -> ControlOutput {
        let g = &self.gains;
        let e = r.pos - m.pos;
        let edot = r.vel - m.vel;
        if !self.frozen {
            self.integral = (self.integral + g.ki * e * dt).clamp(-g.i_limit, g.i_limit);
        }
        self.last = [g.kp * e, self.integral, g.kd * edot];
        let feedback = self.last[0] + self.last[1] + self.last[2];
        let dir = friction_direction(r.vel, g.ff_friction_velocity);
        let equivalent = g.ff1 * r.vel + g.ff2 * r.acc + g.ff_friction * dir + g.bias;
        ControlOutput {
            u: feedback + equivalent,
            equivalent,
            feedback,
            s: -(edot + e),
            ..Default::default()
        }
    }

    fn reset(&mut self) {
        self.integral = 0.0;
        self.last = [0.0; 3];
    }

    fn set_frozen(&mut self, frozen: bool) {
        self.frozen = frozen;
    }
}

/// Smooth sign of a reference velocity for friction feed-forward: ±1 beyond `boundary`
/// (m/s), linear inside.
fn friction_direction(v: f64, boundary: f64) -> f64 {
    (v / boundary).clamp(-1.0, 1.0)
}

/// Gains of the classic model-based sliding-mode controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmcGains {
    /// Sliding-surface slope c₁, 1/s.
    pub c1: f64,
    /// Reaching gain η, m/s².
    pub eta: f64,
    /// Boundary-layer width Φ, m/s.
    pub phi: f64,
}

/// Classic SMC: `u = u_eq − η·sat(s/Φ)/b`, with the equivalent control of eq. 18 computed
/// from the nominal model (friction and load from the reference velocity's direction).
#[derive(Debug, Clone)]
pub struct Smc {
    gains: SmcGains,
    nominal: AxisParams,
}

impl Smc {
    /// A controller for an axis whose nominal model is `nominal`.
    pub fn new(gains: SmcGains, nominal: &AxisParams) -> Self {
        Smc {
            gains,
            nominal: *nominal,
        }
    }
}

impl Controller for Smc {
    fn update(&mut self, r: &AxisReference, m: &AxisMeasurement, _dt: f64) -> ControlOutput {
        let g = &self.gains;
        let n = &self.nominal;
        let e = r.pos - m.pos;
        let edot = r.vel - m.vel;
        let s = -(g.c1 * e + edot);
        let b = n.gain();
        // u_eq = (c₁ė + ẍ_d − f(x))/b with f = −(B ẋ + F_f + F_L)/M.
        let friction = n.stribeck(r.vel) * friction_direction(r.vel, FF_FRICTION_VELOCITY);
        let f = -(n.viscous * m.vel + friction + n.load) / n.mass;
        let equivalent = (g.c1 * edot + r.acc - f) / b;
        let switching = -g.eta * Switching::Boundary { phi: g.phi }.apply(s) / b;
        ControlOutput {
            u: equivalent + switching,
            equivalent,
            switching,
            s,
            ..Default::default()
        }
    }

    fn reset(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmac_gains() -> CmacSmcGains {
        CmacSmcGains {
            c1: 50.0,
            eta: 10.0,
            r1: 1.0,
            e_range: 1e-4,
            edot_range: 1e-2,
            layout: CmacLayout::default(),
            switching: Switching::Sign,
            weight_bound: f64::INFINITY,
            leakage: 0.0,
        }
    }

    #[test]
    fn lagging_axis_pushes_forward_and_learns_forward() {
        for basis in [Basis::Binary, Basis::Gaussian] {
            let mut c = CmacSmc::new(cmac_gains(), basis, &AxisParams::PAPER_X);
            let r = AxisReference {
                pos: 1e-5,
                vel: 0.0,
                acc: 0.0,
            };
            let m = AxisMeasurement::default();
            let first = c.update(&r, &m, 1e-3);
            assert!(first.s < 0.0);
            assert!(first.switching > 0.0);
            let later = c.update(&r, &m, 1e-3);
            assert!(later.adaptive > first.adaptive, "θ grows while x lags x_d");
            assert!((later.u - later.adaptive - later.switching).abs() < 1e-15);
        }
    }

    #[test]
    fn frozen_controller_does_not_learn() {
        let mut c = CmacSmc::new(cmac_gains(), Basis::Gaussian, &AxisParams::PAPER_X);
        c.set_frozen(true);
        let r = AxisReference {
            pos: 1e-5,
            ..Default::default()
        };
        c.update(&r, &AxisMeasurement::default(), 1e-3);
        assert!(c.network().weights().iter().all(|&w| w == 0.0));
    }

    #[test]
    fn boundary_layer_is_linear_inside() {
        let b = Switching::Boundary { phi: 2.0 };
        assert_eq!(b.apply(1.0), 0.5);
        assert_eq!(b.apply(-5.0), -1.0);
        assert_eq!(Switching::Sign.apply(0.0), 0.0);
    }

    #[test]
    fn pid_integrator_is_clamped() {
        let g = PidGains {
            kp: 0.0,
            ki: 1e6,
            kd: 0.0,
            ff1: 0.0,
            ff2: 0.0,
            ff_friction: 0.0,
            ff_friction_velocity: FF_FRICTION_VELOCITY,
            bias: 0.0,
            i_limit: 0.5,
        };
        let mut c = PidFf::new(g);
        let r = AxisReference {
            pos: 1.0,
            ..Default::default()
        };
        for _ in 0..100 {
            c.update(&r, &AxisMeasurement::default(), 1e-3);
        }
        assert_eq!(c.update(&r, &AxisMeasurement::default(), 1e-3).u, 0.5);
    }

    #[test]
    fn smc_equivalent_control_cancels_the_nominal_model() {
        // On the surface with zero error, u = u_eq = (M ẍ_d + B ẋ + F_f + F_L)/K_t.
        let p = AxisParams::PAPER_X;
        let mut c = Smc::new(
            SmcGains {
                c1: 10.0,
                eta: 1.0,
                phi: 1e-3,
            },
            &p,
        );
        let r = AxisReference {
            pos: 0.0,
            vel: 0.01,
            acc: 0.5,
        };
        let m = AxisMeasurement {
            pos: 0.0,
            vel: 0.01,
        };
        let out = c.update(&r, &m, 1e-3);
        let expect = (p.mass * 0.5 + p.viscous * 0.01 + p.stribeck(0.01) + p.load) / p.kt;
        assert!((out.u - expect).abs() < 1e-12, "{} vs {expect}", out.u);
    }
}
