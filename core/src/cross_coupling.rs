//! Cross-coupled contour control (Koren 1980), an option beyond the paper (SPEC §3).
//!
//! Per-axis controllers each chase their own axis' reference; what machining cares about
//! is the distance from the path, which depends on both axes together. Cross-coupled
//! control estimates that contour error from both axes' errors and feeds it back to both:
//! with `e = x_d − x` and the path's unit tangent `t = ẋ_d/|ẋ_d|` at the reference point,
//! the contour error is the error's normal component `ε = n·e`, `n = (−t_y, t_x)`, and a
//! PD law asks for the acceleration `a = k_p·ε + k_d·ε̇` along `n` (`ε̇ ≈ n·ė`, the tangent's
//! rotation neglected). Each axis gets its share `n_i·a` as a current through its nominal
//! `b = K_t/M`. It is added to whichever per-axis controller runs (the same for every
//! controller kind, so comparisons stay fair), and it is off with both gains zero — then the
//! loop does not touch the commands at all, so runs without it are bit for bit the runs
//! before it existed.

use serde::{Deserialize, Serialize};

/// Slowest reference speed with a defined tangent, m/s: below it (at rest, at the start
/// of a feed-rate law) there is no path direction and no correction.
pub const MIN_SPEED: f64 = 1e-9;

/// Gains of the cross-coupled contour controller (both zero = off).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossCoupling {
    /// Proportional gain k_p on the contour error, 1/s² (m/s² per m).
    pub kp: f64,
    /// Derivative gain k_d on its rate, 1/s (m/s² per m/s).
    pub kd: f64,
}

/// The inputs of one correction (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContourState {
    /// Reference position, m.
    pub pos_ref: [f64; 2],
    /// Reference velocity, m/s.
    pub vel_ref: [f64; 2],
    /// Measured position, m.
    pub pos: [f64; 2],
    /// Estimated velocity, m/s.
    pub vel: [f64; 2],
}

impl CrossCoupling {
    /// Whether the controller is off (both gains zero).
    pub fn is_off(&self) -> bool {
        self.kp == 0.0 && self.kd == 0.0
    }

    /// The contour error estimate ε = n·e, m (positive when the stage lies to the right of
    /// the direction of travel), or `None` without a path direction.
    pub fn contour_error(x: &ContourState) -> Option<f64> {
        let n = normal(x.vel_ref)?;
        Some(across(n, x.pos_ref, x.pos))
    }

    /// The correction currents of the two axes, A, for nominal `b = K_t/M` per axis
    /// (N/(A·kg)); zero without a path direction.
    pub fn correction(&self, x: &ContourState, b: [f64; 2]) -> [f64; 2] {
        let Some(n) = normal(x.vel_ref) else {
            return [0.0; 2];
        };
        let eps = across(n, x.pos_ref, x.pos);
        let eps_dot = across(n, x.vel_ref, x.vel);
        let a = self.kp * eps + self.kd * eps_dot;
        [n[0] * a / b[0], n[1] * a / b[1]]
    }
}

/// The component of `reference − actual` along `n`.
fn across(n: [f64; 2], reference: [f64; 2], actual: [f64; 2]) -> f64 {
    n[0] * (reference[0] - actual[0]) + n[1] * (reference[1] - actual[1])
}

/// The unit normal (−t_y, t_x) of the direction `v`, if it has one.
fn normal(v: [f64; 2]) -> Option<[f64; 2]> {
    // libm's, as everywhere in the core: std's is the platform's, not the same bits in wasm.
    let speed = libm::hypot(v[0], v[1]);
    (speed.is_finite() && speed > MIN_SPEED).then(|| [-v[1] / speed, v[0] / speed])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(pos: [f64; 2], vel: [f64; 2]) -> ContourState {
        // Travelling along +x at 1 cm/s through the origin.
        ContourState {
            pos_ref: [0.0, 0.0],
            vel_ref: [0.01, 0.0],
            pos,
            vel,
        }
    }

    #[test]
    fn the_correction_pushes_across_the_path_towards_it() {
        let c = CrossCoupling { kp: 100.0, kd: 0.0 };
        let b = [320.0, 340.0];
        // 10 µm below the path (right of travel): pushed up, in y only.
        let x = state([0.0, -1e-5], [0.01, 0.0]);
        assert_eq!(CrossCoupling::contour_error(&x), Some(1e-5));
        let u = c.correction(&x, b);
        assert_eq!(u[0], 0.0);
        assert!((u[1] - 100.0 * 1e-5 / 340.0).abs() < 1e-18, "{u:?}");
        // Behind on the path (a tangential error): no contour error, no correction.
        let behind = state([-1e-3, 0.0], [0.01, 0.0]);
        assert_eq!(CrossCoupling::contour_error(&behind), Some(0.0));
        assert_eq!(c.correction(&behind, b), [0.0, 0.0]);
        // On a diagonal path the push shares out over both axes, each through its own b.
        let diag = ContourState {
            pos_ref: [0.0, 0.0],
            vel_ref: [0.01, 0.01],
            pos: [1e-5, -1e-5],
            vel: [0.01, 0.01],
        };
        let u = c.correction(&diag, b);
        let eps = CrossCoupling::contour_error(&diag).unwrap_or(f64::NAN);
        assert!((eps - 2f64.sqrt() * 1e-5).abs() < 1e-18);
        assert!(u[0] < 0.0 && u[1] > 0.0, "back towards the path: {u:?}");
        assert!(
            (u[0] * b[0] + u[1] * b[1]).abs() < 1e-15,
            "normal to the path"
        );
    }

    #[test]
    fn the_derivative_term_damps_the_normal_velocity_and_rest_has_no_direction() {
        let c = CrossCoupling { kp: 0.0, kd: 50.0 };
        // On the path but drifting down at 1 mm/s: pushed up.
        let u = c.correction(&state([0.0, 0.0], [0.01, -1e-3]), [1.0, 1.0]);
        assert!((u[1] - 50.0 * 1e-3).abs() < 1e-15 && u[0] == 0.0, "{u:?}");
        let at_rest = ContourState {
            vel_ref: [0.0, 0.0],
            ..state([0.0, -1e-5], [0.0, 0.0])
        };
        assert_eq!(CrossCoupling::contour_error(&at_rest), None);
        assert_eq!(c.correction(&at_rest, [1.0, 1.0]), [0.0, 0.0]);
        let nan = ContourState {
            vel_ref: [f64::NAN, 0.0],
            ..at_rest
        };
        assert_eq!(c.correction(&nan, [1.0, 1.0]), [0.0, 0.0]);
        assert!(CrossCoupling::default().is_off());
        assert!(!c.is_off());
    }
}
