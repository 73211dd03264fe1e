//! Adding a control point without changing the curve: Boehm's knot insertion (The NURBS
//! Book, §5.2, algorithm A5.1), done in homogeneous coordinates `(w·P, w)` so that it
//! holds for rational curves too.
//!
//! Inserting a knot `u` with `t_k ≤ u < t_{k+1}` replaces the control points
//! `P_{k-p+1} … P_{k-1}` of a degree-`p` curve by `p` new points
//!
//! ```text
//! Q_i^w = α_i·P_i^w + (1 − α_i)·P_{i-1}^w,   α_i = (u − t_i) / (t_{i+p} − t_i),
//! ```
//!
//! each on the control-polygon edge `P_{i-1}–P_i`; the others are kept. The curve, its
//! parametrisation and every existing knot (so every corner and cusp) are unchanged; only
//! rounding differs.

use super::curve::Nurbs;
use super::error::NurbsError;
use super::limits::MAX_CONTROL_POINTS;

impl Nurbs {
    /// The same curve with the knot `u` inserted once: one more control point, the shape
    /// and the parametrisation unchanged (to rounding). `u` must lie strictly inside the
    /// domain, and may equal an existing knot only if that knot is repeated fewer than
    /// `degree` times.
    pub fn with_knot_inserted(&self, u: f64) -> Result<Nurbs, NurbsError> {
        let (start, end) = self.domain();
        if !(u > start && u < end) {
            return Err(NurbsError::KnotOutsideDomain {
                value: u,
                start,
                end,
            });
        }
        let n = self.points().len();
        if n + 1 > MAX_CONTROL_POINTS {
            return Err(NurbsError::TooManyPoints {
                got: n + 1,
                max: MAX_CONTROL_POINTS,
            });
        }
        let p = self.degree();
        let t = self.knots();
        let k = self.knot_vector().span(u);
        let (pts, w) = (self.points(), self.weights());
        let mut points = Vec::with_capacity(n + 1);
        let mut weights = Vec::with_capacity(n + 1);
        for i in 0..=n {
            if i + p <= k {
                points.push(pts[i]);
                weights.push(w[i]);
            } else if i > k {
                points.push(pts[i - 1]);
                weights.push(w[i - 1]);
            } else {
                // k − p + 1 ≤ i ≤ k: t_i ≤ t_k ≤ u < t_{k+1} ≤ t_{i+p}, so the
                // denominator is positive and α ∈ [0, 1).
                let alpha = (u - t[i]) / (t[i + p] - t[i]);
                let (a, b) = (alpha * w[i], (1.0 - alpha) * w[i - 1]);
                let wq = a + b;
                points.push((pts[i] * a + pts[i - 1] * b) / wq);
                weights.push(wq);
            }
        }
        let mut knots = t.to_vec();
        knots.insert(k + 1, u);
        Nurbs::try_new(p, points, weights, knots)
    }

    /// Adds a control point on the control-polygon edge from `points[after]` to
    /// `points[after + 1]` without changing the curve (UI editor: "Insert after"). The knot
    /// inserted is the middle of the longest knot span under the edge's new point, the
    /// interval `[t_j, t_{j+p}]` with `j = after + 1`; the new point is `points[after + 1]`
    /// of the result, and the `degree − 1` points around it move along their edges to keep
    /// the shape (Boehm's corner cutting).
    pub fn with_point_inserted(&self, after: usize) -> Result<Nurbs, NurbsError> {
        let j = self.edge_end(after)?;
        let p = self.degree();
        let t = self.knots();
        let mut best = (j, t[j + 1] - t[j]);
        for m in j + 1..j + p {
            let len = t[m + 1] - t[m];
            if len > best.1 {
                best = (m, len);
            }
        }
        let m = best.0;
        self.with_knot_inserted(0.5 * (t[m] + t[m + 1]))
    }

    /// Adds a control point on the edge from `points[after]` to `points[after + 1]`, at
    /// `fraction` (strictly between 0 and 1) of the way along it, without changing the
    /// curve (UI editor: a double-click on the polygon). The new point is
    /// `points[after + 1]` of the result.
    pub fn with_point_inserted_on_edge(
        &self,
        after: usize,
        fraction: f64,
    ) -> Result<Nurbs, NurbsError> {
        let j = self.edge_end(after)?;
        if !(fraction > 0.0 && fraction < 1.0) {
            return Err(NurbsError::EdgeFraction { value: fraction });
        }
        let (w0, w1) = (self.weights()[j - 1], self.weights()[j]);
        // The projected point (α·w₁·P₁ + (1−α)·w₀·P₀) / (α·w₁ + (1−α)·w₀) lies at
        // `fraction` of P₀–P₁ for this α.
        let alpha = fraction * w0 / (fraction * w0 + (1.0 - fraction) * w1);
        let t = self.knots();
        let p = self.degree();
        self.with_knot_inserted(t[j] + alpha * (t[j + p] - t[j]))
    }

    /// `after + 1` if `points[after]–points[after + 1]` is an edge of the polygon.
    fn edge_end(&self, after: usize) -> Result<usize, NurbsError> {
        let n = self.points().len();
        if after + 1 >= n {
            return Err(NurbsError::IndexOutOfRange {
                index: after,
                len: n,
                what: "insert after needs a following point",
            });
        }
        Ok(after + 1)
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::nurbs::ContourPreset;
    use crate::Vec2;

    /// Largest distance between `a` and `b` at `samples + 1` evenly spaced parameters of
    /// their (common) domain, metres.
    fn max_gap(a: &Nurbs, b: &Nurbs, samples: usize) -> f64 {
        let (u0, u1) = a.domain();
        assert_eq!(b.domain(), (u0, u1));
        (0..=samples)
            .map(|i| {
                let u = u0 + (u1 - u0) * i as f64 / samples as f64;
                (a.point(u) - b.point(u)).norm()
            })
            .fold(0.0, f64::max)
    }

    /// Every interior knot value of `c` with its multiplicity.
    fn multiplicities(c: &Nurbs) -> Vec<(f64, usize)> {
        let (a, b) = c.domain();
        let mut out: Vec<(f64, usize)> = Vec::new();
        for &k in c.knots().iter().filter(|&&k| k > a && k < b) {
            match out.last_mut() {
                Some((v, m)) if *v == k => *m += 1,
                _ => out.push((k, 1)),
            }
        }
        out
    }

    /// The knot vector is clamped, non-decreasing, with interior multiplicities ≤ degree,
    /// and holds every knot of `before` at least as often.
    fn check_knots(before: &Nurbs, after: &Nurbs) {
        let (k, p) = (after.knots(), after.degree());
        assert!(k.windows(2).all(|w| w[0] <= w[1]), "non-decreasing: {k:?}");
        let (a, b) = after.domain();
        assert!(
            k[..=p].iter().all(|&x| x == a) && k[p + 1] > a,
            "clamped start {k:?}"
        );
        let n = k.len();
        assert!(
            k[n - p - 1..].iter().all(|&x| x == b) && k[n - p - 2] < b,
            "clamped end"
        );
        let m_after = multiplicities(after);
        assert!(m_after.iter().all(|&(_, m)| m <= p), "{m_after:?}");
        for (v, m) in multiplicities(before) {
            let kept = m_after.iter().find(|x| x.0 == v).map_or(0, |x| x.1);
            assert!(kept >= m, "knot {v} kept ×{m}: {k:?}");
        }
    }

    #[test]
    fn inserting_a_point_keeps_every_preset_curve() {
        let mut worst: f64 = 0.0;
        for preset in ContourPreset::ALL {
            let c = preset.curve();
            for after in 0..c.points().len() - 1 {
                let ins = c.with_point_inserted(after).unwrap();
                assert_eq!(ins.points().len(), c.points().len() + 1);
                check_knots(&c, &ins);
                let gap = max_gap(&c, &ins, 10_000);
                assert!(gap < 1e-12, "{preset:?} after {after}: {gap:e} m");
                worst = worst.max(gap);
                // The new point is on the edge it was added to.
                let (p0, p1, q) = (
                    c.points()[after],
                    c.points()[after + 1],
                    ins.points()[after + 1],
                );
                let f = (q - p0).dot(&(p1 - p0)) / (p1 - p0).norm_squared();
                assert!(f > 0.0 && f < 1.0, "{preset:?} after {after}: at {f}");
                assert!(((p0 + (p1 - p0) * f) - q).norm() < 1e-12);
                // On an edge, at a chosen fraction.
                for fraction in [0.1, 0.5, 0.93] {
                    let on = c.with_point_inserted_on_edge(after, fraction).unwrap();
                    check_knots(&c, &on);
                    let gap = max_gap(&c, &on, 10_000);
                    assert!(
                        gap < 1e-12,
                        "{preset:?} edge {after} at {fraction}: {gap:e} m"
                    );
                    worst = worst.max(gap);
                    let want = p0 + (p1 - p0) * fraction;
                    assert!((on.points()[after + 1] - want).norm() < 1e-12);
                }
            }
            // Several insertions in a row.
            let many = (0..5).fold(c.clone(), |acc, i| acc.with_point_inserted(i).unwrap());
            check_knots(&c, &many);
            assert!(max_gap(&c, &many, 10_000) < 1e-12, "{preset:?} ×5");
        }
        println!("largest gap over every preset and insertion: {worst:e} m");
    }

    #[test]
    fn the_hearts_cusp_keeps_its_double_knot() {
        let c = ContourPreset::Heart.curve();
        assert!(multiplicities(&c).contains(&(0.5, 2)), "{:?}", c.knots());
        let cusp = c.point(0.5);
        for after in 0..c.points().len() - 1 {
            let ins = c.with_point_inserted(after).unwrap();
            assert!(
                multiplicities(&ins).contains(&(0.5, 2)),
                "{:?}",
                ins.knots()
            );
            assert!((ins.point(0.5) - cusp).norm() < 1e-15);
            // A cusp: the tangent turns by more than 90° across u = 0.5.
            let (d0, d1) = (
                ins.derivatives(0.5 - 1e-9).d1,
                ins.derivatives(0.5 + 1e-9).d1,
            );
            assert!(d0.dot(&d1) < 0.0, "after {after}: {d0:?} {d1:?}");
        }
    }

    #[test]
    fn rational_weights_and_existing_knots() {
        let c = Nurbs::try_new(
            2,
            vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(0.0, 1.0),
            ],
            vec![1.0, 3.0, 0.5, 1.0],
            vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0],
        )
        .unwrap();
        for u in [0.1, 0.5, 0.77] {
            let ins = c.with_knot_inserted(u).unwrap();
            assert!(max_gap(&c, &ins, 10_000) < 1e-12, "u = {u}");
        }
        // 0.5 twice is the most a degree-2 curve can hold.
        let twice = c.with_knot_inserted(0.5).unwrap();
        assert!(matches!(
            twice.with_knot_inserted(0.5),
            Err(NurbsError::InteriorMultiplicity { .. })
        ));
        for u in [0.0, 1.0, -0.1, f64::NAN] {
            assert!(matches!(
                c.with_knot_inserted(u),
                Err(NurbsError::KnotOutsideDomain { .. })
            ));
        }
        assert!(matches!(
            c.with_point_inserted_on_edge(0, 1.0),
            Err(NurbsError::EdgeFraction { .. })
        ));
        assert!(matches!(
            c.with_point_inserted(3),
            Err(NurbsError::IndexOutOfRange { .. })
        ));
        // The new point lands at the fraction asked for, weights notwithstanding.
        let on = c.with_point_inserted_on_edge(1, 0.25).unwrap();
        assert!((on.points()[2] - Vec2::new(1.0, 0.25)).norm() < 1e-12);
    }
}
