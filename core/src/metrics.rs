//! Performance indices over a trace (SPEC §4, paper eq. 35–36) and more.

use serde::{Deserialize, Serialize};

use crate::nurbs::Nurbs;
use crate::sim::Trace;

/// Summary of a run. Errors in m, currents in A.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Average tracking error ATE = (1/K) Σ E(k), E(k) = √(e_x² + e_y²), m.
    pub ate: f64,
    /// Tracking error standard deviation TESD = √((1/K) Σ (E(k) − ATE)²), m.
    pub tesd: f64,
    /// Largest E(k), m.
    pub max: f64,
    /// RMS of E(k), m.
    pub rms: f64,
    /// Mean contour error (distance to the nearest point of the path), m.
    pub contour_mean: f64,
    /// Largest contour error, m.
    pub contour_max: f64,
    /// Control effort: RMS of the current vector √(u_x² + u_y²), A.
    pub effort: f64,
    /// Chattering index: total variation of the commands per second, Σ|Δu|/T, A/s.
    pub chattering: f64,
    /// Number of samples K.
    pub samples: usize,
}

/// Which samples of a trace the indices score: all of them but those of the first
/// [`skip`](Self::skip) seconds, so that the start from rest, which dominates TESD, can be
/// left out, and, with [`until`](Self::until), none after that time, so that a stage at
/// rest after the end of the path does not dilute the averages. The default scores every
/// sample.
///
/// A sample at time t is scored when skip − 1 ns ≤ t − t₀ ≤ until + 1 ns (t₀: the trace's
/// first sample), the nanosecond absorbing the rounding of t = k·Tₛ.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ScoringWindow {
    /// Seconds skipped from the start of the run, s (finite, ≥ 0).
    pub skip: f64,
    /// Last scored time after the start, s; `None` scores to the end of the run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<f64>,
}

/// What part of a run a scenario's indices score, as the user states it: the
/// [`ScoringWindow`] of one scenario once the path's end time is known
/// ([`Scenario::scoring_window`](crate::scenario::Scenario::scoring_window)). The default,
/// the whole run, is what every scenario written before the choice existed scores.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scoring {
    /// Seconds skipped from the start of the run, s (finite, ≥ 0, shorter than what is
    /// scored).
    pub skip: f64,
    /// Stop scoring when the reference reaches the end of the path (the time law's
    /// duration), instead of at the end of the run.
    pub to_path_end: bool,
}

impl Scoring {
    /// Whether this is the default, which scores the whole run.
    pub fn is_whole_run(&self) -> bool {
        *self == Scoring::default()
    }
}

impl ScoringWindow {
    /// Tolerance on sample times, s.
    const TIME_TOLERANCE: f64 = 1e-9;

    /// A window that skips the first `seconds` of the run.
    pub fn skipping(seconds: f64) -> Self {
        ScoringWindow {
            skip: seconds,
            until: None,
        }
    }

    /// This window, scoring no sample later than `seconds` after the start.
    pub fn until(self, seconds: f64) -> Self {
        ScoringWindow {
            until: Some(seconds),
            ..self
        }
    }

    /// Index of the first scored sample of the sample times `t` (sorted ascending);
    /// `t.len()` when none is scored.
    ///
    /// ```
    /// use xytune_core::metrics::ScoringWindow;
    /// let t = [0.0, 0.5, 1.0, 1.5];
    /// assert_eq!(ScoringWindow::default().first(&t), 0);
    /// assert_eq!(ScoringWindow::skipping(1.0).first(&t), 2);
    /// assert_eq!(ScoringWindow::skipping(2.0).first(&t), 4);
    /// ```
    pub fn first(&self, t: &[f64]) -> usize {
        let Some(&t0) = t.first() else {
            return 0;
        };
        t.partition_point(|&ti| !self.started(ti - t0))
    }

    /// One past the index of the last scored sample of the sample times `t` (sorted
    /// ascending): `t.len()` without [`until`](Self::until).
    ///
    /// ```
    /// use xytune_core::metrics::ScoringWindow;
    /// let t = [0.0, 0.5, 1.0, 1.5];
    /// assert_eq!(ScoringWindow::default().end(&t), 4);
    /// assert_eq!(ScoringWindow::default().until(1.0).end(&t), 3);
    /// assert_eq!(ScoringWindow::skipping(0.5).until(0.7).end(&t), 2);
    /// ```
    pub fn end(&self, t: &[f64]) -> usize {
        let Some(&t0) = t.first() else {
            return 0;
        };
        t.partition_point(|&ti| !self.ended(ti - t0))
    }

    /// The scored index range of the sample times `t`: [`first`](Self::first) to
    /// [`end`](Self::end), empty when no sample is scored.
    pub fn range(&self, t: &[f64]) -> std::ops::Range<usize> {
        let end = self.end(t);
        self.first(t).min(end)..end
    }

    /// Whether a sample `elapsed` seconds after the first one is scored.
    ///
    /// ```
    /// use xytune_core::metrics::ScoringWindow;
    /// assert!(ScoringWindow::skipping(1.0).admits(1.0));
    /// assert!(!ScoringWindow::skipping(1.0).admits(0.999));
    /// assert!(!ScoringWindow::skipping(1.0).until(2.0).admits(2.001));
    /// ```
    pub fn admits(&self, elapsed: f64) -> bool {
        self.started(elapsed) && !self.ended(elapsed)
    }

    fn started(&self, elapsed: f64) -> bool {
        elapsed >= self.skip - Self::TIME_TOLERANCE
    }

    fn ended(&self, elapsed: f64) -> bool {
        self.until
            .is_some_and(|u| elapsed > u + Self::TIME_TOLERANCE)
    }
}

impl Metrics {
    /// Compute every index of `trace`; `curve` gives the contour error.
    pub fn of(trace: &Trace, curve: &Nurbs) -> Metrics {
        Metrics::of_window(trace, curve, ScoringWindow::default())
    }

    /// Compute every index over the samples of `trace` in `window`; `curve` gives the
    /// contour error. [`samples`](Self::samples) counts the scored samples, and the
    /// chattering index divides by the time they span. With the default window this is
    /// [`Metrics::of`].
    pub fn of_window(trace: &Trace, curve: &Nurbs, window: ScoringWindow) -> Metrics {
        let scored = window.range(&trace.t);
        let (i0, i1) = (scored.start, scored.end);
        let k = i1 - i0;
        if k == 0 {
            return Metrics::default();
        }
        let kf = k as f64;
        let (ex, ey) = (&trace.ex[i0..i1], &trace.ey[i0..i1]);
        let (ux, uy) = (&trace.ux[i0..i1], &trace.uy[i0..i1]);
        let e: Vec<f64> = ex
            .iter()
            .zip(ey)
            .map(|(x, y)| libm::hypot(*x, *y))
            .collect();
        let ate = e.iter().sum::<f64>() / kf;
        let tesd = (e.iter().map(|v| (v - ate).powi(2)).sum::<f64>() / kf).sqrt();
        let max = e.iter().copied().fold(0.0, f64::max);
        let rms = (e.iter().map(|v| v * v).sum::<f64>() / kf).sqrt();
        let (lo, hi) = curve.domain();
        let search = 0.05 * (hi - lo);
        let mut c_sum = 0.0;
        let mut c_max: f64 = 0.0;
        for i in i0..i1 {
            let p = crate::Vec2::new(trace.x[i], trace.y[i]);
            let d = contour_distance(curve, p, trace.param[i], search);
            c_sum += d;
            c_max = c_max.max(d);
        }
        let effort = (ux.iter().zip(uy).map(|(a, b)| a * a + b * b).sum::<f64>() / kf).sqrt();
        let tv: f64 = [ux, uy]
            .iter()
            .map(|u| u.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>())
            .sum();
        let span = (trace.t[i1 - 1] - trace.t[i0]).max(f64::MIN_POSITIVE);
        Metrics {
            ate,
            tesd,
            max,
            rms,
            contour_mean: c_sum / kf,
            contour_max: c_max,
            effort,
            chattering: tv / span,
            samples: k,
        }
    }
}

/// Distance from `p` to the curve, searching near parameter `hint` (the reference's):
/// Newton's method on (C(u) − p)·C'(u) = 0 from the hint, which converges in a few steps
/// when the point tracks the reference; the robust windowed search otherwise.
///
/// Newton stops once its step δ is below 10⁻⁷ of the domain, and that last step is not
/// evaluated again: C(u + δ) is taken as the second-order Taylor expansion from the last
/// evaluation, off by about |C‴|·δ³/6 (far below 10⁻¹⁵ m on the presets), and the
/// distance is stationary at the nearest point, which is within about δ² of u + δ. That is
/// two curve evaluations per sample of a tracking run instead of four.
pub fn contour_distance(curve: &Nurbs, p: crate::Vec2, hint: f64, window: f64) -> f64 {
    let (lo, hi) = curve.domain();
    let mut u = hint.clamp(lo, hi);
    for _ in 0..6 {
        let d = curve.derivatives(u);
        let r = d.point - p;
        let g1 = r.dot(&d.d1);
        let g2 = d.d1.dot(&d.d1) + r.dot(&d.d2);
        if g2.is_nan() || g2 <= 0.0 {
            break;
        }
        let next = (u - g1 / g2).clamp(lo, hi);
        let du = next - u;
        u = next;
        if du.abs() < 1e-7 * (hi - lo) {
            if (u - hint).abs() <= window && u > lo && u < hi {
                return (r + d.d1 * du + d.d2 * (0.5 * du * du)).norm();
            }
            break;
        }
    }
    curve.closest_point_near(p, hint, window).distance
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nurbs::ContourPreset;

    #[test]
    fn ate_and_tesd_of_known_errors() {
        // E = 3, 4, 5 (as 3-4-5 pairs): ATE = 4, TESD = √(2/3).
        let mut t = Trace::default();
        for (i, (ex, ey)) in [(3.0, 0.0), (0.0, 4.0), (3.0, 4.0)].into_iter().enumerate() {
            t.t.push(i as f64);
            t.ex.push(ex);
            t.ey.push(ey);
            t.x.push(0.025);
            t.y.push(0.0);
            t.ux.push(i as f64);
            t.uy.push(0.0);
            t.param.push(0.0);
        }
        let m = Metrics::of(&t, &ContourPreset::Circle.curve());
        assert!((m.ate - 4.0).abs() < 1e-12);
        assert!((m.tesd - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(m.max, 5.0);
        assert!((m.rms - (50.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!(
            m.contour_max < 1e-9,
            "points on the circle have no contour error"
        );
        assert!((m.chattering - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_scoring_window_skips_the_start_and_scores_the_rest_by_hand() {
        // Samples every 0.5 s; E = 10 (the start from rest), then 3, 4, 5; commands 0, 4,
        // 5, 7. Skipping 0.5 s leaves E = 3, 4, 5 (ATE 4, TESD √(2/3), max 5,
        // RMS √(50/3)), commands 4, 5, 7 (effort √(90/3), chattering (1 + 2) / 1 s).
        let mut t = Trace::default();
        let rows = [
            (10.0, 0.0, 0.0),
            (3.0, 0.0, 4.0),
            (0.0, 4.0, 5.0),
            (3.0, 4.0, 7.0),
        ];
        for (i, (ex, ey, u)) in rows.into_iter().enumerate() {
            t.t.push(i as f64 * 0.5);
            t.ex.push(ex);
            t.ey.push(ey);
            t.x.push(0.025);
            t.y.push(0.0);
            t.ux.push(u);
            t.uy.push(0.0);
            t.param.push(0.0);
        }
        let c = ContourPreset::Circle.curve();
        let all = Metrics::of(&t, &c);
        let zero = Metrics::of_window(&t, &c, ScoringWindow::skipping(0.0));
        assert_eq!(all, zero, "skipping nothing is the unwindowed computation");
        assert_eq!(all.samples, 4);
        assert_eq!(all.max, 10.0);
        let m = Metrics::of_window(&t, &c, ScoringWindow::skipping(0.5));
        assert_ne!(m.tesd, all.tesd);
        assert_eq!(m.samples, 3);
        assert!((m.ate - 4.0).abs() < 1e-12);
        assert!((m.tesd - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(m.max, 5.0);
        assert!((m.rms - (50.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((m.effort - 30.0f64.sqrt()).abs() < 1e-12);
        assert!((m.chattering - 3.0).abs() < 1e-12);
        assert!(m.contour_max < 1e-9);
        // A skip a hair past a sample time, within the nanosecond tolerance, keeps it.
        let near = Metrics::of_window(&t, &c, ScoringWindow::skipping(0.5 + 1e-12));
        assert_eq!(near, m);
        // Nothing left to score: every index is zero.
        let none = Metrics::of_window(&t, &c, ScoringWindow::skipping(2.0));
        assert_eq!(none, Metrics::default());
    }

    #[test]
    fn newton_contour_distance_agrees_with_the_robust_search() {
        for preset in ContourPreset::ALL {
            let c = preset.curve();
            for k in 1..200 {
                let u = k as f64 / 200.0;
                let d = c.derivatives(u);
                let n = crate::Vec2::new(-d.d1.y, d.d1.x).normalize();
                let p = d.point + n * 3e-5;
                let fast = contour_distance(&c, p, u, 0.05);
                let slow = c.closest_point_near(p, u, 0.05).distance;
                assert!(
                    (fast - slow).abs() < 1e-9,
                    "{preset:?} u={u}: {fast} vs {slow}"
                );
            }
        }
    }

    #[test]
    fn two_evaluation_newton_matches_a_fully_converged_one() {
        // Points that lag or lead the reference along the path and sit off it (up to
        // 50 µm), and points on it: the Taylor-closed Newton must agree with Newton run to
        // machine precision and evaluated there, to 10⁻¹⁴ m.
        let converged = |c: &Nurbs, p: crate::Vec2, mut u: f64| {
            for _ in 0..50 {
                let d = c.derivatives(u);
                let r = d.point - p;
                u -= r.dot(&d.d1) / (d.d1.dot(&d.d1) + r.dot(&d.d2));
            }
            (c.point(u) - p).norm()
        };
        for preset in ContourPreset::ALL {
            let c = preset.curve();
            for k in 1..100 {
                let u = k as f64 / 100.0 + 0.0013;
                let d = c.derivatives(u);
                let t = d.d1.normalize();
                let n = crate::Vec2::new(-t.y, t.x);
                for (along, off) in [(5e-5, 0.0), (-2e-5, 3e-6), (1e-6, -4e-5), (0.0, 0.0)] {
                    let p = d.point + t * along + n * off;
                    let fast = contour_distance(&c, p, u, 0.05);
                    let exact = converged(&c, p, u);
                    assert!(
                        (fast - exact).abs() < 1e-14,
                        "{preset:?} u={u} ({along}, {off}): {fast} vs {exact}"
                    );
                }
            }
        }
    }
}
