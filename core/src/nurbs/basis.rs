//! Cox–de Boor B-spline basis functions and their derivatives (The NURBS Book, A2.3).

use super::curve::Nurbs;
use super::knots::KnotVector;
use super::limits::MAX_DEGREE;

/// Fixed-size scratch dimension: `MAX_DEGREE + 1` basis functions per span.
pub(super) const ORD: usize = MAX_DEGREE + 1;

impl KnotVector {
    /// Non-zero basis functions on `span` and their derivatives up to order `nd ≤ 2`
    /// (The NURBS Book, algorithm A2.3). `ders[k][j]` is the k-th derivative of
    /// `N_{span-p+j, p}(u)`.
    pub(super) fn basis_ders(&self, span: usize, u: f64, nd: usize) -> [[f64; ORD]; 3] {
        // One copy per degree: the scratch is exactly (p + 1)² and every loop has a
        // constant trip count, which the curve evaluation of each control period and
        // each contour-error sample needs (the arithmetic is the same for every copy).
        match self.degree() {
            1 => self.basis_ders_of::<2>(span, u, nd),
            2 => self.basis_ders_quadratic(span, u, nd),
            3 => self.basis_ders_of::<4>(span, u, nd),
            4 => self.basis_ders_of::<5>(span, u, nd),
            5 => self.basis_ders_of::<6>(span, u, nd),
            6 => self.basis_ders_of::<7>(span, u, nd),
            _ => self.basis_ders_of::<ORD>(span, u, nd),
        }
    }

    /// [`KnotVector::basis_ders_of`] for degree 2 (every preset's), written out: algorithm
    /// A2.3's operations on the same values in the same order, so the same bits (a
    /// property test compares the two), without its index arithmetic and data-dependent
    /// loops, which cost several times its arithmetic.
    pub(super) fn basis_ders_quadratic(&self, span: usize, u: f64, nd: usize) -> [[f64; ORD]; 3] {
        let k = &self.as_slice()[span - 1..=span + 2];
        let (left1, right1) = (u - k[1], k[2] - u);
        let (left2, right2) = (u - k[0], k[3] - u);
        // ndu[j][r] for r < j: knot differences; ndu[r][j] for r ≤ j: the basis values of
        // degree j (A2.3's first part, j = 1 and 2).
        let ndu10 = right1 + left1;
        let temp = 1.0 / ndu10;
        let ndu01 = 0.0 + right1 * temp;
        let ndu11 = left1 * temp;
        let ndu20 = right1 + left2;
        let temp = ndu01 / ndu20;
        let ndu02 = 0.0 + right1 * temp;
        let saved = left2 * temp;
        let ndu21 = right2 + left1;
        let temp = ndu11 / ndu21;
        let ndu12 = saved + right2 * temp;
        let ndu22 = left1 * temp;
        let mut ders = [[0.0; ORD]; 3];
        ders[0][..3].copy_from_slice(&[ndu02, ndu12, ndu22]);
        let nd = nd.min(2);
        if nd == 0 {
            return ders;
        }
        // A2.3's second part, r = 0, 1, 2 and k = 1 (then 2), with ndu[0][0] = 1.
        let a01 = -1.0 / ndu20;
        let d10 = 0.0 + a01 * ndu01;
        let a10 = 1.0 / ndu20;
        let a11 = -1.0 / ndu21;
        let d11 = a10 * ndu01 + a11 * ndu11;
        let a10r2 = 1.0 / ndu21;
        let d12 = a10r2 * ndu11;
        ders[1][..3].copy_from_slice(&[d10 * 2.0, d11 * 2.0, d12 * 2.0]);
        if nd == 1 {
            return ders;
        }
        let d20 = 0.0 + (-a01 / ndu10) * 1.0;
        let d21 = 0.0 + ((a11 - a10) / ndu10) * 1.0;
        let d22 = (a10r2 / ndu10) * 1.0;
        ders[2][..3].copy_from_slice(&[d20 * 2.0, d21 * 2.0, d22 * 2.0]);
        ders
    }

    /// [`KnotVector::basis_ders`] for degree `N − 1`.
    pub(super) fn basis_ders_of<const N: usize>(
        &self,
        span: usize,
        u: f64,
        nd: usize,
    ) -> [[f64; ORD]; 3] {
        let p = N - 1;
        let knots = self.as_slice();
        let mut ndu = [[0.0; N]; N];
        let mut left = [0.0; N];
        let mut right = [0.0; N];
        ndu[0][0] = 1.0;
        for j in 1..=p {
            left[j] = u - knots[span + 1 - j];
            right[j] = knots[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                // Lower triangle: knot differences (never zero on a non-empty span with
                // multiplicities ≤ degree).
                ndu[j][r] = right[r + 1] + left[j - r];
                let temp = ndu[r][j - 1] / ndu[j][r];
                ndu[r][j] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            ndu[j][j] = saved;
        }
        let mut ders = [[0.0; ORD]; 3];
        for j in 0..=p {
            ders[0][j] = ndu[j][p];
        }
        let nd = nd.min(p).min(2);
        if nd == 0 {
            return ders;
        }
        let pi = p as isize;
        let mut a = [[0.0; N]; 2];
        for r in 0..=p {
            let ri = r as isize;
            let (mut s1, mut s2) = (0usize, 1usize);
            a[0][0] = 1.0;
            for k in 1..=nd {
                let ki = k as isize;
                let mut d = 0.0;
                let rk = ri - ki;
                let pk = pi - ki;
                let pk1 = (pk + 1) as usize;
                if ri >= ki {
                    let rku = rk as usize;
                    a[s2][0] = a[s1][0] / ndu[pk1][rku];
                    d = a[s2][0] * ndu[rku][pk as usize];
                }
                let j1: isize = if rk >= -1 { 1 } else { -rk };
                let j2: isize = if ri - 1 <= pk { ki - 1 } else { pi - ri };
                let mut j = j1;
                while j <= j2 {
                    let ju = j as usize;
                    let col = (rk + j) as usize;
                    a[s2][ju] = (a[s1][ju] - a[s1][ju - 1]) / ndu[pk1][col];
                    d += a[s2][ju] * ndu[col][pk as usize];
                    j += 1;
                }
                if ri <= pk {
                    a[s2][k] = -a[s1][k - 1] / ndu[pk1][r];
                    d += a[s2][k] * ndu[r][pk as usize];
                }
                ders[k][r] = d;
                std::mem::swap(&mut s1, &mut s2);
            }
        }
        let mut fac = p as f64;
        for (k, row) in ders.iter_mut().enumerate().take(nd + 1).skip(1) {
            for v in row.iter_mut().take(p + 1) {
                *v *= fac;
            }
            fac *= (p - k) as f64;
        }
        ders
    }
}

impl Nurbs {
    /// All basis functions `N_{i,k}(u)`, one per control point (zeros outside the span).
    pub fn basis(&self, u: f64) -> Vec<f64> {
        let u = self.clamp_u(u);
        let p = self.degree();
        let span = self.knot_vector().span(u);
        let ders = self.knot_vector().basis_ders(span, u, 0);
        let mut out = vec![0.0; self.points().len()];
        for j in 0..=p {
            out[span - p + j] = ders[0][j];
        }
        out
    }
}
