//! Arc length of the curve: Gauss–Legendre quadrature of the path speed per knot span.

use super::curve::Nurbs;

/// 10-point Gauss–Legendre nodes on [-1, 1] (positive half; symmetric).
const GL10_X: [f64; 5] = [
    0.148_874_338_981_631_2,
    0.433_395_394_129_247_2,
    0.679_409_568_299_024_4,
    0.865_063_366_688_984_5,
    0.973_906_528_517_171_7,
];
/// 10-point Gauss–Legendre weights matching [`GL10_X`].
const GL10_W: [f64; 5] = [
    0.295_524_224_714_752_9,
    0.269_266_719_309_996_4,
    0.219_086_362_515_982,
    0.149_451_349_150_580_6,
    0.066_671_344_308_688_1,
];

impl Nurbs {
    /// Path speed `|F'(u)|`.
    fn speed(&self, u: f64) -> f64 {
        self.eval(u, 1).d1.norm()
    }

    /// 10-point Gauss–Legendre integral of the speed on `[a, b]` (inside one span).
    fn gl10(&self, a: f64, b: f64) -> f64 {
        let c = 0.5 * (a + b);
        let h = 0.5 * (b - a);
        let mut s = 0.0;
        for (x, w) in GL10_X.iter().zip(GL10_W.iter()) {
            s += w * (self.speed(c - h * x) + self.speed(c + h * x));
        }
        s * h
    }

    /// Adaptive Gauss–Legendre (whole vs. halves) on `[a, b]` inside one span, until the
    /// two estimates agree to `tol` (absolute) or the depth runs out.
    fn adaptive_length(&self, a: f64, b: f64, whole: f64, tol: f64, depth: u32) -> f64 {
        let m = 0.5 * (a + b);
        let l = self.gl10(a, m);
        let r = self.gl10(m, b);
        let halves = l + r;
        if depth == 0 || (halves - whole).abs() <= tol {
            halves
        } else {
            self.adaptive_length(a, m, l, 0.5 * tol, depth - 1)
                + self.adaptive_length(m, b, r, 0.5 * tol, depth - 1)
        }
    }

    /// Arc length of the curve between parameters `u0` and `u1` (clamped into the domain;
    /// negative if `u1 < u0`). Gauss–Legendre per knot span, adaptively subdivided to
    /// ~1e-14 relative (with an absolute floor at rounding level of the coordinates, so a
    /// degenerate polygon costs no more than a few evaluations).
    pub fn arc_length_between(&self, u0: f64, u1: f64) -> f64 {
        let (u0, u1) = (self.clamp_u(u0), self.clamp_u(u1));
        if u1 < u0 {
            return -self.arc_length_between(u1, u0);
        }
        let coord_scale = self
            .points()
            .iter()
            .map(|p| p.x.abs().max(p.y.abs()))
            .fold(0.0, f64::max);
        let floor = 1e-14 * coord_scale + f64::MIN_POSITIVE;
        let mut total = 0.0;
        for (a, b) in self.spans() {
            let (lo, hi) = (a.max(u0), b.min(u1));
            if hi > lo {
                let whole = self.gl10(lo, hi);
                let tol = (1e-14 * whole).max(floor * (hi - lo) / (b - a));
                total += self.adaptive_length(lo, hi, whole, tol, 16);
            }
        }
        total
    }

    /// Total arc length (metres): Gauss–Legendre per knot span, adaptively subdivided until
    /// successive estimates agree to ~1e-14 relative.
    pub fn arc_length(&self) -> f64 {
        let (a, b) = self.domain();
        self.arc_length_between(a, b)
    }
}
