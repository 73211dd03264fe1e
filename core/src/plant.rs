//! The two-axis PMSM stage (SPEC §1, paper eq. 1–4).
//!
//! Each axis obeys `M·ẍ + B·ẋ + F_f(ẋ) = K_t·w(u) + F_u` with Stribeck friction `F_f`, an input
//! backlash `w`, a constant load, optional disturbances and a cross-axis coupling. This
//! module's integrator, [`step_axis`], is the original one ([`crate::integrator`] chooses
//! between it and the exact integrator): semi-implicit (symplectic) Euler on a fixed
//! sub-step, first order, with a Karnopp-style stick–slip treatment: an axis at rest stays at rest while the net applied
//! force is within the static friction, and a moving axis whose friction would reverse its
//! velocity inside a sub-step stops exactly at zero instead of chattering through it.

use serde::{Deserialize, Serialize};

/// Physical parameters of one axis. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisParams {
    /// Force constant K_t, N/A.
    pub kt: f64,
    /// Moving mass M, kg.
    pub mass: f64,
    /// Viscous friction B, N·s/m (the paper's K_v·ẋ is folded in here).
    pub viscous: f64,
    /// Constant load F_L, N. It acts against the positive direction (like gravity on an
    /// inclined axis), so a controller must hold a steady current to counter it.
    pub load: f64,
    /// Coulomb friction F_c, N.
    pub coulomb: f64,
    /// Static (breakaway) friction F_s, N.
    pub stiction: f64,
    /// Stribeck velocity V_s, m/s.
    pub stribeck_velocity: f64,
    /// Input backlash (play) width in A: the effective current lags the command by up to
    /// half this width on each reversal. 0 turns it off.
    pub backlash: f64,
}

impl AxisParams {
    /// The paper's X axis (section 3.2).
    pub const PAPER_X: AxisParams = AxisParams {
        kt: 0.96,
        mass: 3.0e-3,
        viscous: 0.10,
        load: 0.1,
        coulomb: 0.15,
        stiction: 0.24,
        stribeck_velocity: 10.0,
        backlash: 0.0,
    };
    /// The paper's Y axis (section 3.2).
    pub const PAPER_Y: AxisParams = AxisParams {
        kt: 0.96,
        mass: 2.8e-3,
        viscous: 0.12,
        load: 0.1,
        coulomb: 0.15,
        stiction: 0.20,
        stribeck_velocity: 5.0,
        backlash: 0.0,
    };

    /// Magnitude of the sliding friction at speed `v` (Stribeck curve), N.
    pub fn stribeck(&self, v: f64) -> f64 {
        let r = v / self.stribeck_velocity;
        self.coulomb + (self.stiction - self.coulomb) * exp_neg(r * r)
    }

    /// The same axis with mass, friction and force constant scaled (model mismatch).
    pub fn scaled(&self, m: &Mismatch) -> AxisParams {
        AxisParams {
            kt: self.kt * m.kt,
            mass: self.mass * m.mass,
            viscous: self.viscous * m.friction,
            coulomb: self.coulomb * m.friction,
            stiction: self.stiction * m.friction,
            ..*self
        }
    }

    /// The nominal control gain b = K_t / M (paper eq. 4, b = g·c), 1/(kg/N·A).
    pub fn gain(&self) -> f64 {
        self.kt / self.mass
    }
}

/// Below this argument [`exp_neg`] sums the series instead of calling libm.
const SERIES_LIMIT: f64 = 1.0 / 512.0;

/// e⁻ˣ for x ≥ 0. A tracking stage moves far below its Stribeck velocity, so the friction
/// curve is nearly always evaluated at a tiny x: there the Taylor series to x⁵ is exact to
/// rounding (the first term left out, x⁶/720 < 8·10⁻²⁰, is under half an ulp of the
/// result), and it costs a few multiplications instead of a libm call (a fifth of a
/// simulation's time, 10 sub-steps × 2 axes per period).
///
/// The series is summed by Estrin's scheme, (1 − x) + x²·((½ − x/6) + x²·(1/24 − x/120)):
/// the friction is on the sub-step's critical path, and this is half as deep as Horner's.
pub fn exp_neg(x: f64) -> f64 {
    if (0.0..=SERIES_LIMIT).contains(&x) {
        let x2 = x * x;
        let low = 1.0 - x;
        let mid = 0.5 - x * (1.0 / 6.0);
        let high = 1.0 / 24.0 - x * (1.0 / 120.0);
        low + x2 * (mid + x2 * high)
    } else {
        libm::exp(-x)
    }
}

/// Multipliers from the controller's nominal model to the simulated plant (1 = exact model).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mismatch {
    /// Plant mass ÷ nominal mass.
    pub mass: f64,
    /// Plant friction (viscous, Coulomb, static) ÷ nominal.
    pub friction: f64,
    /// Plant force constant ÷ nominal.
    pub kt: f64,
}

impl Default for Mismatch {
    fn default() -> Self {
        Mismatch {
            mass: 1.0,
            friction: 1.0,
            kt: 1.0,
        }
    }
}

/// Mechanical state of one axis.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AxisState {
    /// Position, m.
    pub pos: f64,
    /// Velocity, m/s.
    pub vel: f64,
    /// Effective current after the backlash, A.
    pub current: f64,
    /// Whether the axis is stuck by static friction.
    pub stuck: bool,
}

/// Play operator: the output follows the input once the input has moved `width/2` away.
pub fn backlash(prev_out: f64, input: f64, width: f64) -> f64 {
    let half = 0.5 * width.max(0.0);
    if input > prev_out + half {
        input - half
    } else if input < prev_out - half {
        input + half
    } else {
        prev_out
    }
}

/// Advance one axis by a sub-step `h` under applied force `force` (motor + load +
/// disturbance + coupling, everything except friction), N. Semi-implicit Euler with
/// Karnopp stick–slip.
pub fn step_axis(p: &AxisParams, s: &mut AxisState, force: f64, h: f64) {
    let v = s.vel;
    // (new velocity, distance travelled in this sub-step)
    let (v_new, dx) = if v == 0.0 {
        if force.abs() <= p.stiction {
            s.stuck = true;
            (0.0, 0.0)
        } else {
            // Breakaway: friction at zero speed is the static value, opposing the force.
            s.stuck = false;
            let net = force - p.stiction * force.signum();
            let vn = net / p.mass * h;
            (vn, vn * h)
        }
    } else {
        s.stuck = false;
        let fr = p.stribeck(v) * v.signum();
        let a = (force - p.viscous * v - fr) / p.mass;
        let candidate = v + a * h;
        // `candidate.signum() != v.signum()`, without forming the signs: a NaN, or
        // different sign bits.
        let reversed = candidate.is_nan()
            || v.is_nan()
            || candidate.is_sign_negative() != v.is_sign_negative();
        if reversed || candidate == 0.0 {
            // Friction would carry the axis through zero speed within this sub-step: it
            // stops exactly at zero after τ = −v/a, having covered v·τ/2; the next
            // sub-step decides between sticking and breakaway.
            let tau = (-v / a).clamp(0.0, h);
            (0.0, 0.5 * v * tau)
        } else {
            (candidate, candidate * h)
        }
    };
    s.vel = v_new;
    s.pos += dx;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_exponential_agrees_with_libm_to_an_ulp() {
        // Dense over the series range, including its edge, then beyond it.
        let mut worst = 0.0f64;
        for k in 0..=100_000 {
            let x = SERIES_LIMIT * k as f64 / 100_000.0;
            let want = libm::exp(-x);
            worst = worst.max((exp_neg(x) - want).abs() / f64::EPSILON);
        }
        assert!(worst <= 1.0, "{worst} ulp");
        for x in [SERIES_LIMIT * 1.0001, 0.01, 0.5, 3.0, 800.0] {
            assert_eq!(exp_neg(x), libm::exp(-x));
        }
        assert!(exp_neg(f64::NAN).is_nan());
    }

    fn frictionless() -> AxisParams {
        AxisParams {
            viscous: 0.0,
            load: 0.0,
            coulomb: 0.0,
            stiction: 0.0,
            ..AxisParams::PAPER_X
        }
    }

    fn run(p: &AxisParams, force: f64, t: f64, h: f64) -> AxisState {
        let mut s = AxisState::default();
        let n = (t / h).round() as usize;
        for _ in 0..n {
            step_axis(p, &mut s, force, h);
        }
        s
    }

    #[test]
    fn frictionless_axis_under_constant_force_matches_closed_form() {
        let p = frictionless();
        let (f, t) = (0.01, 0.2);
        let exact = 0.5 * f / p.mass * t * t;
        let s = run(&p, f, t, 1e-4);
        // Semi-implicit Euler on constant acceleration: x_n = a t²/2 + a t h/2 exactly.
        let predicted = exact + 0.5 * f / p.mass * t * 1e-4;
        assert!(
            (s.pos - predicted).abs() < 1e-12,
            "{} vs {}",
            s.pos,
            predicted
        );
        assert!((s.vel - f / p.mass * t).abs() < 1e-9);
    }

    #[test]
    fn halving_the_substep_halves_the_error_first_order() {
        // Viscous axis under constant force: x(t) = v∞ (t − τ (1 − e^{−t/τ})), τ = M/B.
        let p = AxisParams {
            viscous: 0.1,
            ..frictionless()
        };
        let (f, t) = (0.01, 0.05);
        let tau = p.mass / p.viscous;
        let vinf = f / p.viscous;
        let exact = vinf * (t - tau * (1.0 - (-t / tau).exp()));
        let e1 = (run(&p, f, t, 2e-4).pos - exact).abs();
        let e2 = (run(&p, f, t, 1e-4).pos - exact).abs();
        let e3 = (run(&p, f, t, 5e-5).pos - exact).abs();
        for ratio in [e1 / e2, e2 / e3] {
            assert!(
                (1.8..2.2).contains(&ratio),
                "ratio {ratio} ({e1}, {e2}, {e3})"
            );
        }
    }

    #[test]
    fn below_stiction_nothing_moves_above_it_breaks_away() {
        let p = AxisParams::PAPER_X;
        let held = run(&p, 0.239, 0.5, 1e-4);
        assert_eq!(held.pos, 0.0);
        assert_eq!(held.vel, 0.0);
        assert!(held.stuck);
        let moving = run(&p, 0.26, 0.05, 1e-4);
        assert!(moving.vel > 0.0 && moving.pos > 0.0);
        assert!(!moving.stuck);
    }

    #[test]
    fn decelerating_axis_stops_without_chatter() {
        // Coast from 5 mm/s with no drive: friction stops it; the velocity never changes sign.
        let p = AxisParams::PAPER_X;
        let mut s = AxisState {
            vel: 5e-3,
            ..Default::default()
        };
        let mut sign_changes = 0;
        let mut prev = s.vel;
        for _ in 0..20_000 {
            step_axis(&p, &mut s, 0.0, 1e-4);
            if s.vel * prev < 0.0 {
                sign_changes += 1;
            }
            if s.vel != 0.0 {
                prev = s.vel;
            }
        }
        assert_eq!(sign_changes, 0);
        assert_eq!(s.vel, 0.0);
        assert!(s.stuck);
        // Stopping distance ≈ v²/(2 F_s/M) since V_s ≫ v.
        let expect = 5e-3f64.powi(2) / (2.0 * p.stiction / p.mass);
        assert!(
            (s.pos - expect).abs() < 0.05 * expect + 1e-9,
            "{} vs {expect}",
            s.pos
        );
    }

    #[test]
    fn oscillating_force_around_zero_speed_does_not_chatter() {
        // A force that alternates within ±F_s every sub-step must never move the axis.
        let p = AxisParams::PAPER_Y;
        let mut s = AxisState::default();
        for k in 0..10_000 {
            let f = if k % 2 == 0 { 0.19 } else { -0.19 };
            step_axis(&p, &mut s, f, 1e-4);
        }
        assert_eq!(s.pos, 0.0);
    }

    #[test]
    fn backlash_is_a_play_operator() {
        assert_eq!(backlash(0.0, 0.04, 0.1), 0.0);
        assert!((backlash(0.0, 0.2, 0.1) - 0.15).abs() < 1e-15);
        assert!((backlash(0.15, 0.1, 0.1) - 0.15).abs() < 1e-15);
        assert!((backlash(0.15, -0.1, 0.1) - -0.05).abs() < 1e-15);
        assert_eq!(backlash(0.3, 0.7, 0.0), 0.7);
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// A held input leaves the play operator where its first step put it, to the bit:
        /// the simulated stage applies it once per control period, not once per sub-step.
        #[test]
        fn backlash_is_idempotent_for_a_held_input(
            prev in -1e3f64..1e3,
            input in prop_oneof![-1e3f64..1e3, any::<f64>()],
            width in prop_oneof![0.0f64..10.0, any::<f64>()],
        ) {
            let once = backlash(prev, input, width);
            let twice = backlash(once, input, width);
            prop_assert_eq!(once.to_bits(), twice.to_bits());
        }
    }
}
