//! Evaluation of the curve: point and exact first and second derivatives (basis-function
//! derivatives plus the quotient rule, never finite differences), and equal-parameter
//! samples.

use super::curve::Nurbs;
use crate::Vec2;

/// Position and exact first and second derivatives with respect to the parameter `u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveDerivatives {
    /// `F(u)`.
    pub point: Vec2,
    /// `dF/du`.
    pub d1: Vec2,
    /// `d²F/du²`.
    pub d2: Vec2,
}

impl Nurbs {
    /// Rational evaluation with `nd ≤ 2` derivatives at a clamped `u`.
    pub(super) fn eval(&self, u: f64, nd: usize) -> CurveDerivatives {
        self.eval_span(self.knot_vector().span(u), u, nd)
    }

    /// Rational evaluation using the polynomial piece of knot span `span` (also valid at
    /// the span's right end, giving left-hand limits there).
    pub(super) fn eval_span(&self, span: usize, u: f64, nd: usize) -> CurveDerivatives {
        let p = self.degree();
        let ders = self.knot_vector().basis_ders(span, u, nd);
        let mut a = [Vec2::zeros(); 3];
        let mut w = [0.0; 3];
        let nd = nd.min(2);
        for j in 0..=p {
            let i = span - p + j;
            let wi = self.weights()[i];
            let pw = self.points()[i] * wi;
            for ((ak, wk), dk) in a.iter_mut().zip(w.iter_mut()).zip(ders.iter()).take(nd + 1) {
                *ak += pw * dk[j];
                *wk += wi * dk[j];
            }
        }
        // w[0] > 0: positive weights and a partition of unity on the span.
        let c0 = a[0] / w[0];
        let c1 = (a[1] - c0 * w[1]) / w[0];
        let c2 = (a[2] - c1 * (2.0 * w[1]) - c0 * w[2]) / w[0];
        CurveDerivatives {
            point: c0,
            d1: c1,
            d2: c2,
        }
    }

    /// Curve point `F(u)`; `u` is clamped into the domain (NaN → start).
    pub fn point(&self, u: f64) -> Vec2 {
        self.eval(self.clamp_u(u), 0).point
    }

    /// `F(u)`, `F'(u)`, `F''(u)`: exact rational derivatives with respect to `u` (clamped
    /// into the domain). At an interior knot the right-hand derivative is returned (the
    /// left-hand one at the domain end).
    pub fn derivatives(&self, u: f64) -> CurveDerivatives {
        self.eval(self.clamp_u(u), 2)
    }

    /// `n` points equally spaced in `u`, endpoints included (`n = 1` gives the start point).
    pub fn sample(&self, n: usize) -> Vec<Vec2> {
        let (a, b) = self.domain();
        match n {
            0 => Vec::new(),
            1 => vec![self.point(a)],
            _ => (0..n)
                .map(|k| {
                    let u = if k + 1 == n {
                        b
                    } else {
                        a + (b - a) * (k as f64 / (n - 1) as f64)
                    };
                    self.eval(u, 0).point
                })
                .collect(),
        }
    }
}
