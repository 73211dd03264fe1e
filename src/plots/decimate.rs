//! Min/max decimation of a time series to at most two points per pixel column.

/// Points `(t, v)` of the samples of `t` (ascending) and `value(i)` that fall in
/// `[t0, t1]`, reduced to the minimum and maximum sample of each of `columns` equal time
/// buckets (in time order), plus one sample on each side of the window so lines run to the
/// plot edges. Non-finite values are skipped.
///
/// A line through these points covers, in each column, exactly the range of values the
/// samples of that column cover: the segment joining two columns stays inside the range
/// of the two (each one's first and last sample lie within its own minimum and maximum).
pub fn min_max(
    t: &[f64],
    value: impl Fn(usize) -> f64,
    t0: f64,
    t1: f64,
    columns: usize,
) -> Vec<(f64, f64)> {
    let n = t.len();
    if n == 0 || t1 <= t0 {
        return Vec::new();
    }
    let start = t.partition_point(|&x| x < t0).saturating_sub(1);
    let end = (t.partition_point(|&x| x <= t1) + 1).min(n);
    if start >= end {
        return Vec::new();
    }
    let columns = columns.max(1);
    if end - start <= 2 * columns {
        return (start..end)
            .map(|i| (t[i], value(i)))
            .filter(|p| p.1.is_finite())
            .collect();
    }
    // Bucket of a time. Times ascend, so buckets do too: each bucket's end is found by a
    // binary search, and the loop over its samples only compares values.
    let per_time = columns as f64 / (t1 - t0);
    let bucket = |x: f64| ((x - t0) * per_time).floor();
    let mut out = Vec::with_capacity(2 * columns + 2);
    let mut i = start;
    while i < end {
        let b = bucket(t[i]);
        let j = (i + 1 + t[i + 1..end].partition_point(|&x| bucket(x) <= b)).min(end);
        let (mut lo, mut hi) = (i, i);
        let (mut lo_v, mut hi_v) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in i..j {
            let v = value(k);
            if v.is_finite() {
                if v < lo_v {
                    lo_v = v;
                    lo = k;
                }
                if v > hi_v {
                    hi_v = v;
                    hi = k;
                }
            }
        }
        if lo_v <= hi_v {
            let (first, second) = if lo <= hi { (lo, hi) } else { (hi, lo) };
            let at = |k: usize| (t[k], if k == lo { lo_v } else { hi_v });
            out.push(at(first));
            if second != first {
                out.push(at(second));
            }
        }
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_extremes_and_bounds_size() {
        let t: Vec<f64> = (0..10_000).map(|i| i as f64 * 1e-3).collect();
        let v = |i: usize| {
            if i == 5_000 {
                100.0
            } else {
                (i as f64 * 0.01).sin()
            }
        };
        let out = min_max(&t, v, 0.0, 10.0, 400);
        assert!(out.len() <= 2 * 400 + 2, "{} points", out.len());
        // Every column's extremes are kept: the drawn range of each column is the true one.
        let column = |x: f64| ((x - 0.0) * (400.0 / 10.0)).floor() as usize;
        let mut want = vec![(f64::INFINITY, f64::NEG_INFINITY); 400];
        let mut got = want.clone();
        for (i, &x) in t.iter().enumerate() {
            let w = &mut want[column(x)];
            *w = (w.0.min(v(i)), w.1.max(v(i)));
        }
        for &(x, y) in &out {
            let g = &mut got[column(x)];
            *g = (g.0.min(y), g.1.max(y));
        }
        assert_eq!(got, want);
    }

    #[test]
    fn uneven_times_keep_every_columns_extremes_in_time_order() {
        // A log's times need not be evenly spaced: bunched samples, gaps, repeats.
        let t: Vec<f64> = (0..20_000)
            .map(|i| {
                let x = i as f64 / 20_000.0;
                (10.0 * x * x * (3.0 - 2.0 * x) * 1e4).round() / 1e4
            })
            .collect();
        let v = |i: usize| ((i * 7919) % 1000) as f64 - (i % 13) as f64 * 0.5;
        let (t0, t1, cols) = (1.3, 8.7, 300);
        let out = min_max(&t, v, t0, t1, cols);
        assert!(out.windows(2).all(|w| w[0].0 <= w[1].0), "time order");
        // Two points per column, plus a column's worth on each side of the window.
        assert!(out.len() <= 2 * (cols + 2), "{} points", out.len());
        let per = cols as f64 / (t1 - t0);
        let column = |x: f64| ((x - t0) * per).floor() as i64;
        let mut want = std::collections::BTreeMap::new();
        let mut got = std::collections::BTreeMap::new();
        let first = t.partition_point(|&x| x < t0).saturating_sub(1);
        let last = (t.partition_point(|&x| x <= t1) + 1).min(t.len());
        for (i, &x) in t.iter().enumerate().take(last).skip(first) {
            let w = want
                .entry(column(x))
                .or_insert((f64::INFINITY, f64::NEG_INFINITY));
            *w = (w.0.min(v(i)), w.1.max(v(i)));
        }
        for &(x, y) in &out {
            let g = got
                .entry(column(x))
                .or_insert((f64::INFINITY, f64::NEG_INFINITY));
            *g = (g.0.min(y), g.1.max(y));
        }
        assert_eq!(got, want);
    }

    #[test]
    fn short_series_pass_through_and_window_is_respected() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let out = min_max(&t, |i| i as f64, 1.5, 2.5, 100);
        assert_eq!(out, vec![(1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]);
        assert!(min_max(&[], |_| 0.0, 0.0, 1.0, 10).is_empty());
    }
}
