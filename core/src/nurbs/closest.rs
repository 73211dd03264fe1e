//! Closest point on the curve to a point (the foot point of the contour error): a global
//! search and a cheap local one around a parameter hint.

use super::curve::Nurbs;
use crate::Vec2;

/// Samples per knot span used by the global [`Nurbs::closest_point`] search.
const CLOSEST_SAMPLES_PER_SPAN: usize = 64;

/// Samples per window used by the local [`Nurbs::closest_point_near`] search.
const NEAR_SAMPLES: usize = 8;

/// Closest-point search state at one parameter: `g = F'·(F - p)`, its derivative, and
/// the distance.
#[derive(Debug, Clone, Copy)]
struct Probe {
    g: f64,
    dg: f64,
    cp: ClosestPoint,
}

/// Result of a closest-point query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoint {
    /// Curve parameter of the foot point.
    pub u: f64,
    /// `F(u)`.
    pub point: Vec2,
    /// Euclidean distance from the query point to `F(u)`.
    pub distance: f64,
}

impl Nurbs {
    fn closest_at(&self, p: Vec2, u: f64) -> ClosestPoint {
        let point = self.eval(u, 0).point;
        ClosestPoint {
            u,
            point,
            distance: (point - p).norm(),
        }
    }

    /// Evaluates the closest-point state at `u` on the polynomial piece of `span`.
    fn probe(&self, span: usize, p: Vec2, u: f64) -> Probe {
        let d = self.eval_span(span, u, 2);
        let r = d.point - p;
        Probe {
            g: d.d1.dot(&r),
            dg: d.d2.dot(&r) + d.d1.norm_squared(),
            cp: ClosestPoint {
                u,
                point: d.point,
                distance: r.norm(),
            },
        }
    }

    /// Minimum of `|F(u) - p|` on `[lo, hi]`, an interval inside one knot span (so `F` is
    /// smooth there), where `g(u) = F'(u)·(F(u) - p)` is half the derivative of the squared
    /// distance. The interval is first bisected `depth` times (a tight turn may hide several
    /// extrema between two samples); then on each piece where `g` goes from negative to
    /// positive, safeguarded Newton (bisection fallback) finds the root; the closest of the
    /// roots and the endpoints wins.
    fn refine_interval(
        &self,
        span: usize,
        p: Vec2,
        lo: Probe,
        hi: Probe,
        depth: u32,
    ) -> ClosestPoint {
        let best_end = if hi.cp.distance < lo.cp.distance {
            hi.cp
        } else {
            lo.cp
        };
        let (ul, uh) = (lo.cp.u, hi.cp.u);
        if uh <= ul {
            return best_end;
        }
        if depth > 0 {
            let mid = self.probe(span, p, 0.5 * (ul + uh));
            let l = self.refine_interval(span, p, lo, mid, depth - 1);
            let r = self.refine_interval(span, p, mid, hi, depth - 1);
            return if r.distance < l.distance { r } else { l };
        }
        if !(lo.g < 0.0 && hi.g > 0.0) {
            return best_end;
        }
        let tol = 4.0 * f64::EPSILON * ul.abs().max(uh.abs()).max(uh - ul);
        let (mut a, mut b) = (ul, uh);
        // Start from the secant root of g.
        let mut u = (ul - lo.g * (uh - ul) / (hi.g - lo.g)).clamp(ul, uh);
        for _ in 0..100 {
            let pr = self.probe(span, p, u);
            if pr.g == 0.0 {
                break;
            }
            if pr.g < 0.0 {
                a = u;
            } else {
                b = u;
            }
            let newton = u - pr.g / pr.dg;
            let next = if pr.dg > 0.0 && newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
            let step = (next - u).abs();
            u = next;
            if step <= tol || b - a <= tol {
                break;
            }
        }
        // The root of g, unless an endpoint is closer. (Distances cannot rank iterates near
        // the root: they are flat to rounding there, so the root is taken as is.)
        let root = self.probe(span, p, u).cp;
        if root.distance <= best_end.distance {
            root
        } else {
            best_end
        }
    }

    /// Closest point among sample parameters `us` (sorted, containing every knot inside
    /// their range, so each pair of neighbours lies inside one knot span), refined.
    ///
    /// Candidate intervals between neighbouring samples are (a) those where
    /// `g = F'·(F - p)` goes from negative to positive (a local minimum of the distance is
    /// inside; `g` is evaluated on the interval's own polynomial piece, so one-sided at
    /// knots), all of which are refined, and (b) of the other intervals next to a discrete
    /// local minimum of the sampled distance (a knot sample counts if it is a minimum for
    /// either side), the `keep` with the smallest sampled distance. Refinement is
    /// [`Nurbs::refine_interval`] with `depth` bisections allowed where `g` does not bracket.
    fn closest_among(&self, p: Vec2, us: &[f64], keep: usize, depth: u32) -> ClosestPoint {
        let m = us.len();
        if m < 2 {
            return self.closest_at(p, us.first().copied().unwrap_or(self.domain().0));
        }
        // dist[i] at node i; (span, g_lo, g_hi) for the interval [us[i], us[i+1]].
        let mut dist = Vec::with_capacity(m);
        let mut intervals: Vec<(usize, f64, f64)> = Vec::with_capacity(m - 1);
        let mut prev: Option<(usize, f64)> = None; // (span, g at us[i] on that span)
        for i in 0..m - 1 {
            let span = self.knot_vector().span(0.5 * (us[i] + us[i + 1]));
            let g_lo = match prev {
                Some((s, g)) if s == span => g,
                _ => {
                    let d = self.eval_span(span, us[i], 1);
                    if i == 0 {
                        dist.push((d.point - p).norm());
                    }
                    d.d1.dot(&(d.point - p))
                }
            };
            let d = self.eval_span(span, us[i + 1], 1);
            let r = d.point - p;
            dist.push(r.norm());
            let g_hi = d.d1.dot(&r);
            intervals.push((span, g_lo, g_hi));
            prev = Some((span, g_hi));
        }
        let knot_at = |i: usize| i == 0 || i + 1 == m || intervals[i - 1].0 != intervals[i].0;
        let brackets = |i: usize| intervals[i].1 < 0.0 && intervals[i].2 > 0.0;
        let mut cand: Vec<usize> = Vec::new();
        for i in 0..m {
            let left = i == 0 || dist[i - 1] >= dist[i];
            let right = i + 1 == m || dist[i + 1] >= dist[i];
            if (left && right) || (knot_at(i) && (left || right)) {
                if i > 0 && !brackets(i - 1) {
                    cand.push(i - 1);
                }
                if i + 1 < m && !brackets(i) {
                    cand.push(i);
                }
            }
        }
        cand.sort_unstable();
        cand.dedup();
        let key = |i: usize| dist[i].min(dist[i + 1]);
        cand.sort_by(|&i, &j| key(i).total_cmp(&key(j)));
        cand.truncate(keep);
        // Every bracketing interval holds a local minimum: all are refined (cheap Newton).
        cand.extend((0..m - 1).filter(|&i| brackets(i)));
        let best_node = (0..m)
            .min_by(|&i, &j| dist[i].total_cmp(&dist[j]))
            .unwrap_or(0);
        let mut best = self.closest_at(p, us[best_node]);
        for i in cand {
            let span = intervals[i].0;
            let lo = self.probe(span, p, us[i]);
            let hi = self.probe(span, p, us[i + 1]);
            let c = self.refine_interval(span, p, lo, hi, depth);
            if c.distance < best.distance {
                best = c;
            }
        }
        best
    }

    /// Global closest point: 64 samples per knot span (knots included), then every sample
    /// interval where the distance derivative changes sign, plus the eight best intervals
    /// next to sampled minima, are refined (each split in 16 first), each on its own polynomial piece (safeguarded
    /// Newton with bisection fallback, plus bisection search for minima hidden in tight
    /// turns). Robust to several near-equal candidates, hooks and corners (C0 knots).
    pub fn closest_point(&self, p: Vec2) -> ClosestPoint {
        let spans = self.spans();
        let mut us = Vec::with_capacity(spans.len() * CLOSEST_SAMPLES_PER_SPAN + 1);
        for (si, &(a, b)) in spans.iter().enumerate() {
            let start = if si == 0 { 0 } else { 1 };
            for k in start..=CLOSEST_SAMPLES_PER_SPAN {
                us.push(if k == CLOSEST_SAMPLES_PER_SPAN {
                    b
                } else {
                    a + (b - a) * (k as f64 / CLOSEST_SAMPLES_PER_SPAN as f64)
                });
            }
        }
        self.closest_among(p, &us, 8, 4)
    }

    /// Local closest point in `[u_hint - window, u_hint + window] ∩ domain`: 8 equal steps
    /// plus the knots inside the window, then the same candidate refinement as
    /// [`Nurbs::closest_point`] (one bisection level). Cheap enough for a per-sample contour
    /// error. A negative window is used by magnitude; a zero window returns the (clamped)
    /// hint; a NaN hint or window falls back to [`Nurbs::closest_point`].
    pub fn closest_point_near(&self, p: Vec2, u_hint: f64, window: f64) -> ClosestPoint {
        if u_hint.is_nan() || window.is_nan() {
            return self.closest_point(p);
        }
        let (a, b) = self.domain();
        let w = window.abs();
        let h = u_hint.clamp(a, b);
        let lo = (h - w).max(a);
        let hi = (h + w).min(b);
        if hi <= lo {
            return self.closest_at(p, h);
        }
        let mut us: Vec<f64> = (0..=NEAR_SAMPLES)
            .map(|k| {
                if k == NEAR_SAMPLES {
                    hi
                } else {
                    lo + (hi - lo) * (k as f64 / NEAR_SAMPLES as f64)
                }
            })
            .collect();
        us.extend(self.knots().iter().copied().filter(|&k| k > lo && k < hi));
        us.sort_by(f64::total_cmp);
        us.dedup();
        self.closest_among(p, &us, us.len(), 1)
    }
}
