//! Time laws: how the reference travels along a contour.
//!
//! A [`ReferencePlan`] combines a [`Nurbs`] contour with a [`TimeLaw`] and yields the
//! reference position, velocity and acceleration at any time, from the analytic curve
//! derivatives (chain rule), never by finite differences.
//!
//! * [`TimeLaw::Paper`]: the paper's `u = t/T`, so `ẋ = C'(u)/T`, `ẍ = C''(u)/T²` (for a
//!   domain `[a, b]` other than `[0, 1]`, `u = a + (b - a)·t/T` and the factors scale).
//! * [`TimeLaw::Feedrate`]: the arc length `s(t)` follows a symmetric jerk-limited
//!   (7-segment) S-curve from rest to rest; `u(s)` inverts the arc length (table built once,
//!   then safeguarded Newton on `ds/du = |C'(u)|`). With `T = C'/|C'|`:
//!   `ẋ = T·ṡ` and `ẍ = C''·u̇² + C'·ü = T·s̈ + ṡ²·(C'' − T(T·C''))/|C'|²`
//!   (tangential `s̈` plus the normal, curvature part).
//!
//! Degenerate cases: where `|C'(u)|` is (numerically) zero the tangent is taken from `C''`
//! (the limit direction at a cusp) and the normal term is dropped, so nothing divides by
//! zero. A curve whose control points all coincide has zero arc length: the feed-rate plan
//! is then *zero motion* (duration 0, the single point at rest), not an error; "zero" means
//! an arc length at most 1e-12 times the largest control-point coordinate (rounding level).

use crate::nurbs::Nurbs;
use crate::Vec2;

/// How the reference parameter advances with time.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeLaw {
    /// The paper's law u = t/T over the contour period T (s).
    Paper {
        /// Contour period T in seconds (> 0).
        period: f64,
    },
    /// Constant path speed `feed` (m/s) with acceleration (m/s²) and jerk (m/s³) limits:
    /// S-curve (7-segment jerk-limited, or symmetric with cruise) from rest to rest along
    /// the arc length.
    Feedrate {
        /// Cruise path speed in m/s (> 0). Lower peak if the path is too short.
        feed: f64,
        /// Path acceleration limit in m/s² (> 0).
        accel: f64,
        /// Path jerk limit in m/s³ (> 0).
        jerk: f64,
    },
}

/// Invalid time-law parameters or an unbuildable feed profile.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimeLawError {
    /// A parameter is NaN or infinite.
    #[error("time_law.{field} = {value} must be finite")]
    NonFinite {
        /// Field name (`period`, `feed`, `accel`, `jerk`).
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter is zero or negative.
    #[error("time_law.{field} = {value} must be positive")]
    NonPositive {
        /// Field name (`period`, `feed`, `accel`, `jerk`).
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The S-curve feed profile could not be built (overflowing or non-finite timings).
    #[error("time_law: feed profile cannot be built: {reason}")]
    Profile {
        /// What went wrong.
        reason: String,
    },
}

impl TimeLaw {
    /// Checks that every parameter is finite and positive.
    pub fn validate(&self) -> Result<(), TimeLawError> {
        let check = |field: &'static str, value: f64| {
            if !value.is_finite() {
                Err(TimeLawError::NonFinite { field, value })
            } else if value <= 0.0 {
                Err(TimeLawError::NonPositive { field, value })
            } else {
                Ok(())
            }
        };
        match *self {
            TimeLaw::Paper { period } => check("period", period),
            TimeLaw::Feedrate { feed, accel, jerk } => {
                check("feed", feed)?;
                check("accel", accel)?;
                check("jerk", jerk)
            }
        }
    }
}

/// Reference position (m), velocity (m/s) and acceleration (m/s²) at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Position.
    pub pos: Vec2,
    /// Velocity.
    pub vel: Vec2,
    /// Acceleration.
    pub acc: Vec2,
}

/// Symmetric jerk-limited rest-to-rest profile of the path length `s(t)`.
///
/// Acceleration phase (duration `ta = 2·tj + tc`): jerk `+j` for `tj`, constant
/// acceleration `a_peak = j·tj` for `tc`, jerk `−j` for `tj`; then cruise at `v_peak` for
/// `tv`; the deceleration phase mirrors the acceleration phase.
#[derive(Debug, Clone, PartialEq)]
struct SCurve {
    length: f64,
    jerk: f64,
    v_peak: f64,
    a_peak: f64,
    tj: f64,
    tc: f64,
    ta: f64,
    tv: f64,
    d_acc: f64,
    total: f64,
}

impl SCurve {
    fn new(length: f64, feed: f64, accel: f64, jerk: f64) -> Result<Self, TimeLawError> {
        if !length.is_finite() || length < 0.0 {
            return Err(TimeLawError::Profile {
                reason: format!("path length {length} is not a finite non-negative number"),
            });
        }
        if length == 0.0 {
            return Ok(Self {
                length,
                jerk,
                v_peak: 0.0,
                a_peak: 0.0,
                tj: 0.0,
                tc: 0.0,
                ta: 0.0,
                tv: 0.0,
                d_acc: 0.0,
                total: 0.0,
            });
        }
        let (j, a) = (jerk, accel);
        let a2j = a * a / j; // speed at which the acceleration limit is first reached
        let phase = |v: f64| -> (f64, f64) {
            // (tj, tc) to accelerate from rest to v
            if v >= a2j {
                (a / j, v / a - a / j)
            } else {
                ((v / j).sqrt(), 0.0)
            }
        };
        let (mut tj, mut tc) = phase(feed);
        let mut v_peak = feed;
        let mut ta = 2.0 * tj + tc;
        let mut d_acc = 0.5 * v_peak * ta;
        if 2.0 * d_acc > length {
            // The feed cannot be reached: peak lower, so that 2·d_acc(v) = v·ta(v) = L.
            let v1 = libm::pow(0.5 * length * j.sqrt(), 2.0 / 3.0);
            v_peak = if v1 <= a2j {
                v1
            } else {
                // v²/a + v·a/j = L, numerically stable root.
                2.0 * a * length / (a2j + (a2j * a2j + 4.0 * a * length).sqrt())
            };
            v_peak = v_peak.min(feed);
            (tj, tc) = phase(v_peak);
            ta = 2.0 * tj + tc;
            d_acc = 0.5 * v_peak * ta;
        }
        let tv = ((length - 2.0 * d_acc) / v_peak).max(0.0);
        let total = 2.0 * ta + tv;
        let profile = Self {
            length,
            jerk,
            v_peak,
            a_peak: j * tj,
            tj,
            tc,
            ta,
            tv,
            d_acc,
            total,
        };
        let values = [v_peak, profile.a_peak, tj, tc, ta, tv, d_acc, total];
        if values.iter().any(|x| !x.is_finite()) || total <= 0.0 {
            return Err(TimeLawError::Profile {
                reason: format!(
                    "non-finite timing for length {length} m, feed {feed} m/s, \
                     accel {accel} m/s², jerk {jerk} m/s³"
                ),
            });
        }
        Ok(profile)
    }

    /// `(s, ṡ, s̈)` during the acceleration phase, `tau ∈ [0, ta]`.
    fn accel_phase(&self, tau: f64) -> (f64, f64, f64) {
        let j = self.jerk;
        if tau <= self.tj {
            (j * tau * tau * tau / 6.0, 0.5 * j * tau * tau, j * tau)
        } else if tau <= self.tj + self.tc {
            let t1 = tau - self.tj;
            let v1 = 0.5 * j * self.tj * self.tj;
            let s1 = j * self.tj * self.tj * self.tj / 6.0;
            let ap = self.a_peak;
            (s1 + v1 * t1 + 0.5 * ap * t1 * t1, v1 + ap * t1, ap)
        } else {
            let r = (self.ta - tau).max(0.0);
            (
                self.d_acc - (self.v_peak * r - j * r * r * r / 6.0),
                self.v_peak - 0.5 * j * r * r,
                j * r,
            )
        }
    }

    /// `(s, ṡ, s̈)` at time `t`; at rest at `0` before the start and at `length` after the end.
    fn state(&self, t: f64) -> (f64, f64, f64) {
        if t.is_nan() || t <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if t >= self.total {
            return (self.length, 0.0, 0.0);
        }
        let (s, v, a) = if t < self.ta {
            self.accel_phase(t)
        } else if t < self.ta + self.tv {
            (self.d_acc + self.v_peak * (t - self.ta), self.v_peak, 0.0)
        } else {
            let (s, v, a) = self.accel_phase(self.total - t);
            (self.length - s, v, -a)
        };
        (s.clamp(0.0, self.length), v.max(0.0), a)
    }
}

/// 5-point Gauss–Legendre nodes on [-1, 1].
const GL5_X: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683,
    0.0,
    0.538_469_310_105_683,
    0.906_179_845_938_664,
];
/// 5-point Gauss–Legendre weights matching [`GL5_X`].
const GL5_W: [f64; 5] = [
    0.236_926_885_056_189_1,
    0.478_628_670_499_366_5,
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
];

/// Table subdivisions per knot span.
const TABLE_PER_SPAN: usize = 32;

/// Cumulative arc-length table `s(u_i)` with a consistent in-cell quadrature.
#[derive(Debug, Clone, PartialEq)]
struct ArcTable {
    u: Vec<f64>,
    s: Vec<f64>,
}

fn speed(curve: &Nurbs, u: f64) -> f64 {
    curve.derivatives(u).d1.norm()
}

/// Arc length on `[a, b]` inside one table cell (5-point Gauss–Legendre).
fn cell_length(curve: &Nurbs, a: f64, b: f64) -> f64 {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    GL5_X
        .iter()
        .zip(GL5_W.iter())
        .map(|(x, w)| w * speed(curve, c + h * x))
        .sum::<f64>()
        * h
}

impl ArcTable {
    fn new(curve: &Nurbs) -> Self {
        let spans = curve.spans();
        let mut u = Vec::with_capacity(spans.len() * TABLE_PER_SPAN + 1);
        let mut s = Vec::with_capacity(spans.len() * TABLE_PER_SPAN + 1);
        let (a0, _) = curve.domain();
        u.push(a0);
        s.push(0.0);
        for (a, b) in spans {
            for k in 1..=TABLE_PER_SPAN {
                let uk = if k == TABLE_PER_SPAN {
                    b
                } else {
                    a + (b - a) * (k as f64 / TABLE_PER_SPAN as f64)
                };
                let prev_u = u[u.len() - 1];
                let prev_s = s[s.len() - 1];
                s.push(prev_s + cell_length(curve, prev_u, uk));
                u.push(uk);
            }
        }
        Self { u, s }
    }

    fn length(&self) -> f64 {
        self.s.last().copied().unwrap_or(0.0)
    }

    /// Parameter `u` with arc length `target` from the start.
    fn param(&self, curve: &Nurbs, target: f64) -> f64 {
        let n = self.u.len();
        let (first, last) = (self.u[0], self.u[n - 1]);
        if target.is_nan() || target <= 0.0 {
            return first;
        }
        if target >= self.length() {
            return last;
        }
        // s[j] <= target < s[j+1], so the cell has positive length.
        let j = self
            .s
            .partition_point(|&x| x <= target)
            .saturating_sub(1)
            .min(n - 2);
        let (u0, u1) = (self.u[j], self.u[j + 1]);
        let (s0, s1) = (self.s[j], self.s[j + 1]);
        let delta = target - s0;
        let ds = s1 - s0;
        if ds <= 0.0 {
            return u0;
        }
        let (mut lo, mut hi) = (u0, u1);
        let mut u = u0 + (u1 - u0) * (delta / ds).clamp(0.0, 1.0);
        let tol_s = 1e-15 * self.length().max(f64::MIN_POSITIVE);
        let tol_u = 4.0 * f64::EPSILON * u1.abs().max(u0.abs()).max(u1 - u0);
        for _ in 0..60 {
            let f = cell_length(curve, u0, u) - delta;
            if f.abs() <= tol_s {
                break;
            }
            if f < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            let d = speed(curve, u);
            let newton = if d > 0.0 { u - f / d } else { f64::NAN };
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let step = (next - u).abs();
            u = next;
            if step <= tol_u || hi - lo <= tol_u {
                break;
            }
        }
        u
    }
}

#[derive(Debug, Clone)]
enum PlanKind {
    Paper {
        period: f64,
    },
    Feedrate {
        profile: SCurve,
        table: ArcTable,
        /// Below this `|C'(u)|` the tangent is taken from `C''` (degenerate polygon).
        speed_floor: f64,
    },
}

/// A precomputed reference trajectory: curve + time law.
#[derive(Debug, Clone)]
pub struct ReferencePlan {
    curve: Nurbs,
    law: TimeLaw,
    kind: PlanKind,
}

impl ReferencePlan {
    /// Validates the law and precomputes the plan (for [`TimeLaw::Feedrate`]: the arc-length
    /// table and the S-curve profile).
    pub fn new(curve: Nurbs, law: &TimeLaw) -> Result<Self, TimeLawError> {
        law.validate()?;
        let kind = match *law {
            TimeLaw::Paper { period } => PlanKind::Paper { period },
            TimeLaw::Feedrate { feed, accel, jerk } => {
                let table = ArcTable::new(&curve);
                // A length at rounding level of the coordinates is a degenerate polygon
                // (all control points equal): zero motion.
                let coord_scale = curve
                    .points()
                    .iter()
                    .map(|p| p.x.abs().max(p.y.abs()))
                    .fold(0.0, f64::max);
                let mut length = table.length();
                if length <= 1e-12 * coord_scale {
                    length = 0.0;
                }
                let profile = SCurve::new(length, feed, accel, jerk)?;
                let (a, b) = curve.domain();
                // Zero motion never takes the tangent branch (speeds there are noise).
                let speed_floor = if length > 0.0 {
                    1e-9 * length / (b - a)
                } else {
                    f64::INFINITY
                };
                PlanKind::Feedrate {
                    profile,
                    table,
                    speed_floor,
                }
            }
        };
        Ok(Self {
            curve,
            law: law.clone(),
            kind,
        })
    }

    /// Total duration in seconds. Paper: the period; Feedrate: the profile time (0 for a
    /// zero-length curve).
    pub fn duration(&self) -> f64 {
        match &self.kind {
            PlanKind::Paper { period } => *period,
            PlanKind::Feedrate { profile, .. } => profile.total,
        }
    }

    /// Arc length of the contour used by the plan (metres).
    pub fn path_length(&self) -> f64 {
        match &self.kind {
            PlanKind::Paper { .. } => self.curve.arc_length(),
            PlanKind::Feedrate { profile, .. } => profile.length,
        }
    }

    /// The law this plan was built from.
    pub fn law(&self) -> &TimeLaw {
        &self.law
    }

    /// The contour.
    pub fn curve(&self) -> &Nurbs {
        &self.curve
    }

    /// Curve parameter `u` at time `t` (clamped to the domain; NaN → start).
    pub fn param_at(&self, t: f64) -> f64 {
        let (a, b) = self.curve.domain();
        match &self.kind {
            PlanKind::Paper { period } => {
                if t.is_nan() || t <= 0.0 {
                    a
                } else if t >= *period {
                    b
                } else {
                    (a + (b - a) * (t / period)).clamp(a, b)
                }
            }
            PlanKind::Feedrate { profile, table, .. } => {
                table.param(&self.curve, profile.state(t).0)
            }
        }
    }

    /// Reference at time `t`. Before the start (`t < 0`, or NaN) the start point at rest,
    /// after the end (`t > duration`) the end point at rest.
    pub fn sample(&self, t: f64) -> Reference {
        let (a, b) = self.curve.domain();
        let rest = |u: f64| Reference {
            pos: self.curve.point(u),
            vel: Vec2::zeros(),
            acc: Vec2::zeros(),
        };
        match &self.kind {
            PlanKind::Paper { period } => {
                if t.is_nan() || t < 0.0 {
                    return rest(a);
                }
                if t > *period {
                    return rest(b);
                }
                let u = self.param_at(t);
                let d = self.curve.derivatives(u);
                let k = (b - a) / period;
                Reference {
                    pos: d.point,
                    vel: d.d1 * k,
                    acc: d.d2 * (k * k),
                }
            }
            PlanKind::Feedrate {
                profile,
                table,
                speed_floor,
            } => {
                let (s, sd, sdd) = profile.state(t);
                let u = table.param(&self.curve, s);
                let d = self.curve.derivatives(u);
                let sp = d.d1.norm();
                let sp2 = sp * sp;
                if sp > *speed_floor && sp2 > 0.0 {
                    let tangent = d.d1 / sp;
                    let mut normal = (d.d2 - tangent * tangent.dot(&d.d2)) / sp2;
                    if !(normal.x.is_finite() && normal.y.is_finite()) {
                        normal = Vec2::zeros();
                    }
                    Reference {
                        pos: d.point,
                        vel: tangent * sd,
                        acc: tangent * sdd + normal * (sd * sd),
                    }
                } else {
                    // Degenerate tangent: limit direction from C'' (cusp), or none at all.
                    let n2 = d.d2.norm();
                    let tangent = if n2 > 0.0 && n2.is_finite() {
                        d.d2 / n2
                    } else {
                        Vec2::zeros()
                    };
                    Reference {
                        pos: d.point,
                        vel: tangent * sd,
                        acc: tangent * sdd,
                    }
                }
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::nurbs::ContourPreset;

    fn feed_plan(p: ContourPreset, feed: f64, accel: f64, jerk: f64) -> ReferencePlan {
        ReferencePlan::new(p.curve(), &TimeLaw::Feedrate { feed, accel, jerk }).unwrap()
    }

    fn finite(r: &Reference) -> bool {
        [r.pos, r.vel, r.acc]
            .iter()
            .all(|v| v.x.is_finite() && v.y.is_finite())
    }

    #[test]
    fn validation_messages() {
        let e = TimeLaw::Feedrate {
            feed: -1.0,
            accel: 1.0,
            jerk: 1.0,
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.to_string(), "time_law.feed = -1 must be positive");
        let e = TimeLaw::Paper { period: f64::NAN }.validate().unwrap_err();
        assert_eq!(e.to_string(), "time_law.period = NaN must be finite");
        assert_eq!(
            TimeLaw::Paper { period: 0.0 }.validate(),
            Err(TimeLawError::NonPositive {
                field: "period",
                value: 0.0
            })
        );
        assert_eq!(
            TimeLaw::Feedrate {
                feed: 1.0,
                accel: 0.0,
                jerk: 1.0
            }
            .validate(),
            Err(TimeLawError::NonPositive {
                field: "accel",
                value: 0.0
            })
        );
        assert_eq!(
            TimeLaw::Feedrate {
                feed: 1.0,
                accel: 1.0,
                jerk: f64::INFINITY
            }
            .validate(),
            Err(TimeLawError::NonFinite {
                field: "jerk",
                value: f64::INFINITY
            })
        );
        let curve = ContourPreset::Circle.curve();
        assert!(ReferencePlan::new(curve.clone(), &TimeLaw::Paper { period: -2.0 }).is_err());
        // Timings that overflow are a profile error, not NaN.
        let e = ReferencePlan::new(
            curve,
            &TimeLaw::Feedrate {
                feed: 1e-320,
                accel: 1.0,
                jerk: 1.0,
            },
        )
        .unwrap_err();
        assert!(matches!(e, TimeLawError::Profile { .. }), "{e}");
    }

    #[test]
    fn serde_shape() {
        let law = TimeLaw::Feedrate {
            feed: 0.05,
            accel: 0.5,
            jerk: 10.0,
        };
        let json = serde_json::to_string(&law).unwrap();
        assert_eq!(
            json,
            r#"{"kind":"feedrate","feed":0.05,"accel":0.5,"jerk":10.0}"#
        );
        let back: TimeLaw = serde_json::from_str(&json).unwrap();
        assert_eq!(back, law);
        let p: TimeLaw = serde_json::from_str(r#"{"kind":"paper","period":10}"#).unwrap();
        assert_eq!(p, TimeLaw::Paper { period: 10.0 });
    }

    #[test]
    fn paper_law() {
        for preset in ContourPreset::ALL {
            let plan =
                ReferencePlan::new(preset.curve(), &TimeLaw::Paper { period: 10.0 }).unwrap();
            assert_eq!(plan.duration(), 10.0);
            assert_eq!(plan.param_at(5.0), 0.5);
            assert_eq!(plan.param_at(2.5), 0.25);
            assert_eq!(plan.sample(5.0).pos, plan.curve().point(0.5));
            let h = 1e-5;
            for k in 1..200 {
                let t = k as f64 * 0.05 + 0.0123;
                let u = t / 10.0;
                if plan.curve().knots().iter().any(|kn| (kn - u).abs() < 1e-5) {
                    continue;
                }
                let r = plan.sample(t);
                let fd_v = (plan.sample(t + h).pos - plan.sample(t - h).pos) / (2.0 * h);
                let fd_a = (plan.sample(t + h).vel - plan.sample(t - h).vel) / (2.0 * h);
                let d = plan.curve().derivatives(u);
                assert!((r.vel - d.d1 / 10.0).norm() < 1e-15);
                assert!((fd_v - r.vel).norm() <= 1e-7 * r.vel.norm().max(1e-3));
                assert!((fd_a - r.acc).norm() <= 1e-6 * r.acc.norm().max(1e-3));
            }
            let start = plan.sample(-1.0);
            assert_eq!(start.pos, plan.curve().point(0.0));
            assert_eq!(start.vel, Vec2::zeros());
            let end = plan.sample(10.5);
            assert_eq!(end.pos, plan.curve().point(1.0));
            assert_eq!(end.acc, Vec2::zeros());
            assert!(finite(&plan.sample(f64::NAN)));
        }
    }

    fn check_feed(plan: &ReferencePlan, feed: f64, accel: f64, check_fd: bool) {
        let total = plan.duration();
        assert!(total > 0.0);
        let curve = plan.curve();
        // Rest at both ends and the end of the curve is reached.
        let s0 = plan.sample(0.0);
        assert_eq!(s0.vel, Vec2::zeros());
        assert_eq!(s0.pos, curve.point(0.0));
        let s1 = plan.sample(total);
        assert_eq!(s1.vel, Vec2::zeros());
        assert_eq!(s1.acc, Vec2::zeros());
        assert_eq!(plan.param_at(total), 1.0);
        assert_eq!(s1.pos, curve.point(1.0));
        assert_eq!(plan.sample(total + 1.0).pos, curve.point(1.0));
        assert_eq!(plan.sample(-1.0).vel, Vec2::zeros());
        let n = 4000;
        let h = total * 1e-6;
        let mut last_u = 0.0;
        for k in 0..=n {
            let t = total * k as f64 / n as f64;
            let r = plan.sample(t);
            assert!(finite(&r));
            let u = plan.param_at(t);
            assert!(u >= last_u, "u must be monotone");
            last_u = u;
            let speed = r.vel.norm();
            assert!(speed <= feed * (1.0 + 1e-12), "{speed} > {feed}");
            if speed > 0.0 {
                let tangential = r.acc.dot(&r.vel) / speed;
                assert!(tangential.abs() <= accel * (1.0 + 1e-9), "{tangential}");
            }
            if check_fd && k > 0 && k < n {
                let near_knot = curve.knots().iter().any(|kn| (kn - u).abs() < 1e-4);
                if !near_knot {
                    let fd = (plan.sample(t + h).pos - plan.sample(t - h).pos) / (2.0 * h);
                    assert!(
                        (fd - r.vel).norm() <= 1e-5 * feed,
                        "t={t}: fd {fd} vs {}",
                        r.vel
                    );
                    let fda = (plan.sample(t + h).vel - plan.sample(t - h).vel) / (2.0 * h);
                    assert!(
                        (fda - r.acc).norm() <= 1e-4 * r.acc.norm().max(accel),
                        "t={t}: fd {fda} vs {}",
                        r.acc
                    );
                }
            }
        }
    }

    #[test]
    fn feedrate_with_cruise() {
        let (feed, accel, jerk) = (0.05, 0.5, 10.0);
        for preset in [
            ContourPreset::Circle,
            ContourPreset::Bowknot,
            ContourPreset::Heart,
        ] {
            let plan = feed_plan(preset, feed, accel, jerk);
            let length = plan.curve().arc_length();
            assert!((plan.path_length() - length).abs() < 1e-12 * length);
            // ta = v/a + a/j = 0.15 s, d_acc = v·ta/2.
            let ta = feed / accel + accel / jerk;
            let expected = 2.0 * ta + (length - feed * ta) / feed;
            assert!((plan.duration() - expected).abs() < 1e-12);
            for k in 0..=100 {
                let t = ta + (plan.duration() - 2.0 * ta) * k as f64 / 100.0;
                let v = plan.sample(t).vel.norm();
                assert!((v - feed).abs() <= 1e-6 * feed, "{v}");
            }
            check_feed(&plan, feed, accel, true);
        }
    }

    #[test]
    fn feedrate_circle_centripetal() {
        // In cruise the acceleration is the centripetal v²/r towards the centre.
        let plan = feed_plan(ContourPreset::Circle, 0.05, 0.5, 10.0);
        for k in 1..20 {
            let t = 0.2 + k as f64 * 0.1;
            let r = plan.sample(t);
            let expected = -r.pos / r.pos.norm() * (0.05 * 0.05 / 0.025);
            assert!(
                (r.acc - expected).norm() < 1e-9,
                "{} vs {}",
                r.acc,
                expected
            );
        }
    }

    #[test]
    fn feedrate_peak_lower_when_path_short() {
        // Star ≈ 0.35 m; feed 10 m/s is unreachable with 1 m/s², 5 m/s³.
        let plan = feed_plan(ContourPreset::Star, 10.0, 1.0, 5.0);
        let peak = (0..=2000)
            .map(|k| plan.sample(plan.duration() * k as f64 / 2000.0).vel.norm())
            .fold(0.0, f64::max);
        assert!(peak < 10.0 && peak > 0.1, "{peak}");
        check_feed(&plan, 10.0, 1.0, false);
        // No constant-acceleration segment either (a²/j large).
        let plan = feed_plan(ContourPreset::Heart, 10.0, 100.0, 5.0);
        check_feed(&plan, 10.0, 100.0, false);
        // Feed reachable but jerk limited (v·j < a²): triangular acceleration + cruise.
        let plan = feed_plan(ContourPreset::Circle, 0.02, 1.0, 10.0);
        let mid = plan.sample(0.5 * plan.duration()).vel.norm();
        assert!((mid - 0.02).abs() < 1e-9 * 0.02);
        check_feed(&plan, 0.02, 1.0, true);
    }

    #[test]
    fn s_curve_profile_is_consistent() {
        for &(l, v, a, j) in &[
            (1.0, 0.5, 2.0, 10.0),
            (1.0, 0.5, 2.0, 1.0),
            (0.01, 0.5, 2.0, 10.0),
            (0.01, 0.5, 0.2, 1000.0),
            (3.0, 10.0, 1.0, 1.0),
        ] {
            let p = SCurve::new(l, v, a, j).unwrap();
            let n = 10_000;
            let dt = p.total / n as f64;
            let mut prev = p.state(0.0);
            for k in 1..=n {
                let t = k as f64 * dt;
                let s = p.state(t);
                assert!(s.0 >= prev.0 - 1e-15);
                assert!(s.1 <= v * (1.0 + 1e-12) && s.1 >= 0.0);
                assert!(s.2.abs() <= a * (1.0 + 1e-12));
                // Trapezoid integration of the velocity matches s.
                assert!((s.0 - prev.0 - 0.5 * (s.1 + prev.1) * dt).abs() < 1e-6 * l.max(dt));
                // Jerk-limited: acceleration changes by at most j·dt.
                assert!((s.2 - prev.2).abs() <= j * dt * (1.0 + 1e-9) + 1e-12);
                prev = s;
            }
            assert_eq!(p.state(p.total).0, l);
            let mid = p.state(0.5 * p.total);
            assert!((mid.0 - 0.5 * l).abs() < 1e-12 * l);
        }
    }

    #[test]
    fn degenerate_polygon_is_zero_motion() {
        let pts = vec![Vec2::new(0.01, 0.02); 4];
        let curve = Nurbs::try_new(
            2,
            pts,
            vec![1.0; 4],
            vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0],
        )
        .unwrap();
        let plan = ReferencePlan::new(
            curve.clone(),
            &TimeLaw::Feedrate {
                feed: 0.05,
                accel: 0.5,
                jerk: 10.0,
            },
        )
        .unwrap();
        assert_eq!(plan.duration(), 0.0);
        for t in [-1.0, 0.0, 0.5, 3.0, f64::NAN] {
            let r = plan.sample(t);
            assert!(finite(&r));
            assert_eq!(r.pos, Vec2::new(0.01, 0.02));
            assert_eq!(r.vel, Vec2::zeros());
            assert!(plan.param_at(t).is_finite());
        }
        let paper = ReferencePlan::new(curve, &TimeLaw::Paper { period: 2.0 }).unwrap();
        for k in 0..=20 {
            let r = paper.sample(k as f64 * 0.1);
            assert!(finite(&r));
            assert!(r.vel.norm() < 1e-15);
        }
    }

    #[test]
    fn zero_speed_cusp_has_no_nan() {
        // Repeated control point: |C'(0.5)| = 0 at the knot.
        let pts = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(0.01, 0.0),
            Vec2::new(0.01, 0.0),
            Vec2::new(0.01, 0.01),
        ];
        let curve = Nurbs::try_new(
            2,
            pts,
            vec![1.0; 4],
            vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0],
        )
        .unwrap();
        assert!(curve.derivatives(0.5).d1.norm() < 1e-15);
        let plan = ReferencePlan::new(
            curve,
            &TimeLaw::Feedrate {
                feed: 0.01,
                accel: 0.1,
                jerk: 1.0,
            },
        )
        .unwrap();
        let total = plan.duration();
        for k in 0..=5000 {
            let t = total * k as f64 / 5000.0;
            let r = plan.sample(t);
            assert!(finite(&r), "t = {t}: {r:?}");
            assert!(r.vel.norm() <= 0.01 * (1.0 + 1e-12));
        }
        // Exactly at the cusp.
        let t_cusp = (0..=100_000)
            .map(|k| total * k as f64 / 100_000.0)
            .min_by(|a, b| {
                (plan.param_at(*a) - 0.5)
                    .abs()
                    .total_cmp(&(plan.param_at(*b) - 0.5).abs())
            })
            .unwrap();
        assert!(finite(&plan.sample(t_cusp)));
        assert_eq!(plan.param_at(total), 1.0);
    }
}
