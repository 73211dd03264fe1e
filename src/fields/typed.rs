//! Reading a number a person typed, strictly: one plain decimal or exponent notation
//! (`12`, `-0.5`, `2e-3`), nothing else. Ambiguous text — a comma (decimal mark or
//! thousands separator?), spaces or other separators inside, two points — and NaN,
//! infinities and overflow are refused with a message, never guessed at or clamped.
//! A value outside its field's range is refused too, in the words of the field's label.

use super::{format_number, Field};

/// Parse text typed by a person: an optional sign (`+`, `-` or `−`), digits with at most
/// one decimal point, an optional exponent. Surrounding spaces are ignored.
pub fn parse_number(text: &str) -> Result<f64, String> {
    let t = text.trim();
    if t.is_empty() {
        return Err("the field is empty; type a number".into());
    }
    if t.contains(',') {
        return Err(format!(
            "“{t}” has a comma; write decimals with a point (1.5) and no thousands separator (1000)"
        ));
    }
    if t.chars()
        .any(|c| c.is_whitespace() || c == '_' || c == '\'')
    {
        return Err(format!(
            "“{t}” has a separator inside; write the number without spaces (1000)"
        ));
    }
    let ascii = t.replace('−', "-");
    let lower = ascii.to_ascii_lowercase();
    let bare = lower.trim_start_matches(['+', '-']);
    if bare.starts_with("nan") || bare.starts_with("inf") {
        return Err(format!("“{t}” is not a finite number"));
    }
    if !is_plain_number(&ascii) {
        return Err(format!("“{t}” is not a number"));
    }
    match ascii.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("“{t}” is too large")),
        Err(_) => Err(format!("“{t}” is not a number")),
    }
}

/// `[+-]? (digits [. digits?] | . digits) ([eE] [+-]? digits)?`
fn is_plain_number(s: &str) -> bool {
    let s = s.strip_prefix(['+', '-']).unwrap_or(s);
    let (mantissa, exponent) = match s.find(['e', 'E']) {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (s, None),
    };
    let digits = |x: &str| !x.is_empty() && x.bytes().all(|b| b.is_ascii_digit());
    let mantissa_ok = match mantissa.split_once('.') {
        None => digits(mantissa),
        Some((int, frac)) => {
            (digits(int) && (frac.is_empty() || digits(frac))) || (int.is_empty() && digits(frac))
        }
    };
    let exponent_ok = exponent.is_none_or(|e| digits(e.strip_prefix(['+', '-']).unwrap_or(e)));
    mantissa_ok && exponent_ok
}

impl Field {
    /// `v` display units as text with the unit, e.g. "100000 1/s".
    fn with_unit(&self, v: f64) -> String {
        let n = format_number(v);
        if self.unit.is_empty() {
            n
        } else {
            format!("{n} {}", self.unit)
        }
    }

    /// Read text typed in display units and check it against the field's range; the SI
    /// value, or why it is refused, in the words of the field's visible label ("Surface
    /// slope c₁ must be at most 100000 1/s"). Nothing is clamped or rounded, except that
    /// a bound typed as shown (display units) is the bound itself despite the rounding of
    /// the unit conversion.
    pub fn check(&self, text: &str) -> Result<f64, String> {
        let v = parse_number(text).map_err(|m| format!("{}: {m}", self.label))?;
        if self.integer && v.fract() != 0.0 {
            return Err(format!("{} must be a whole number", self.label));
        }
        let mut si = v * self.scale;
        if !si.is_finite() {
            return Err(format!("{}: “{}” is too large", self.label, text.trim()));
        }
        for bound in [self.min, self.max] {
            if (si - bound).abs() <= 1e-12 * bound.abs() {
                si = bound;
            }
        }
        let (lo, hi) = (self.min / self.scale, self.max / self.scale);
        if self.min_exclusive && si <= self.min {
            return Err(format!(
                "{} must be greater than {}",
                self.label,
                self.with_unit(lo)
            ));
        }
        if si < self.min {
            return Err(format!(
                "{} must be at least {}",
                self.label,
                self.with_unit(lo)
            ));
        }
        if si > self.max {
            return Err(format!(
                "{} must be at most {}",
                self.label,
                self.with_unit(hi)
            ));
        }
        Ok(si)
    }

    /// The valid range in words for the hint under the input, before any error:
    /// "0 to 100000 1/s", "above 0, up to 3600 s", "at least 0 N", "above 0 g".
    pub fn range_hint(&self) -> String {
        let lo = format_number(self.min / self.scale);
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let whole = if self.integer { ", whole" } else { "" };
        match (self.max >= 1e300, self.min_exclusive) {
            (true, true) => format!("above {lo}{unit}{whole}"),
            (true, false) => format!("at least {lo}{unit}{whole}"),
            (false, open) => {
                let hi = format_number(self.max / self.scale);
                if open {
                    format!("above {lo}, up to {hi}{unit}{whole}")
                } else {
                    format!("{lo} to {hi}{unit}{whole}")
                }
            }
        }
    }
}
