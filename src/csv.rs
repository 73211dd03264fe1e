//! The trace as CSV (header = `Trace::COLUMNS`), the inverse of `Trace::from_csv`.

use std::fmt::Write as _;
use xytune_core::sim::Trace;

/// CSV text of `trace`: a header row, then one row per control period, values in SI.
pub fn trace_csv(trace: &Trace) -> String {
    let cols = trace.columns();
    let mut out = String::with_capacity(trace.len() * 22 * 14 + 200);
    out.push_str(&Trace::COLUMNS.join(","));
    out.push('\n');
    for i in 0..trace.len() {
        for (k, c) in cols.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            let _ = write!(out, "{}", c.get(i).copied().unwrap_or(0.0));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips() {
        let mut s = xytune_core::presets::reproduction();
        s.duration = 0.05;
        let t = xytune_core::sim::run(&s).unwrap();
        let text = trace_csv(&t);
        assert!(text.starts_with("t,xd,yd,x,y,ex,ey,ux,uy"));
        assert_eq!(Trace::from_csv(&text).unwrap(), t);
    }
}
