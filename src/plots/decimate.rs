//! Min/max decimation of a time series to about two points per pixel column.

/// Points `(t, v)` of the samples of `t` (ascending) and `value(i)` that fall in
/// `[t0, t1]`, reduced to the first, minimum, maximum and last sample of each of `columns`
/// equal time buckets (in time order), plus one sample on each side of the window so lines
/// run to the plot edges. Non-finite values are skipped.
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
    let width = (t1 - t0) / columns as f64;
    let mut out = Vec::with_capacity(4 * columns + 2);
    let mut i = start;
    while i < end {
        // The bucket's end time, computed once: one division per pixel column, not per
        // sample. Sample i always belongs to its bucket, so the loop always advances.
        let bucket_end = t0 + (((t[i] - t0) / width).floor() + 1.0) * width;
        let mut j = i;
        let (mut lo, mut hi) = (i, i);
        let (mut lo_v, mut hi_v) = (f64::INFINITY, f64::NEG_INFINITY);
        while j < end && (j == i || t[j] < bucket_end) {
            let v = value(j);
            if v.is_finite() {
                if v < lo_v {
                    lo_v = v;
                    lo = j;
                }
                if v > hi_v {
                    hi_v = v;
                    hi = j;
                }
            }
            j += 1;
        }
        let last = j - 1;
        let mut idx = [i, lo, hi, last];
        idx.sort_unstable();
        let mut prev = usize::MAX;
        for k in idx {
            if k != prev {
                let v = value(k);
                if v.is_finite() {
                    out.push((t[k], v));
                }
                prev = k;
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
        assert!(out.len() <= 4 * 400 + 2, "{} points", out.len());
        assert!(out.iter().any(|p| p.1 == 100.0), "the spike survives");
        assert!(out.windows(2).all(|w| w[0].0 <= w[1].0), "time order");
    }

    #[test]
    fn short_series_pass_through_and_window_is_respected() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let out = min_max(&t, |i| i as f64, 1.5, 2.5, 100);
        assert_eq!(out, vec![(1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]);
        assert!(min_max(&[], |_| 0.0, 0.0, 1.0, 10).is_empty());
    }
}
