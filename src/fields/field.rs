//! One editable number of a scenario ([`Field`]), its slider, and how numbers are shown.

use xytune_core::ranges::FieldRange;
use xytune_core::scenario::Scenario;

/// One editable number of a [`Scenario`].
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// Dotted path, as `Scenario::validate` names it; also the `data-testid` suffix.
    pub key: &'static str,
    /// Label shown next to the input.
    pub label: &'static str,
    /// Unit shown to the user.
    pub unit: &'static str,
    /// SI value of one display unit (display × scale = SI).
    pub scale: f64,
    /// Smallest valid SI value.
    pub min: f64,
    /// Largest valid SI value.
    pub max: f64,
    /// Whether `min` itself is invalid (the value must be greater).
    pub min_exclusive: bool,
    /// Whether the value is a whole number.
    pub integer: bool,
    /// Slider in display units, where a slider helps.
    pub slider: Option<Slider>,
    /// Reads the SI value.
    pub get: fn(&Scenario) -> f64,
    /// Writes the SI value.
    pub set: fn(&mut Scenario, f64),
}

/// A slider's range in display units; logarithmic sliders span decades evenly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slider {
    /// Left end.
    pub lo: f64,
    /// Right end.
    pub hi: f64,
    /// Logarithmic (`lo > 0`).
    pub log: bool,
}

impl Slider {
    /// Positions of the range input (0..=STEPS).
    pub const STEPS: f64 = 1000.0;

    /// The slider position of display value `v` (clamped to the ends).
    pub fn position(&self, v: f64) -> f64 {
        let f = if self.log {
            if v <= self.lo {
                0.0
            } else {
                (v / self.lo).ln() / (self.hi / self.lo).ln()
            }
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        (f.clamp(0.0, 1.0) * Self::STEPS).round()
    }

    /// The display value at slider position `pos`, rounded to 3 significant digits.
    pub fn value(&self, pos: f64) -> f64 {
        let f = (pos / Self::STEPS).clamp(0.0, 1.0);
        let v = if self.log {
            self.lo * (self.hi / self.lo).powf(f)
        } else {
            self.lo + f * (self.hi - self.lo)
        };
        round_sig(v, 3)
    }
}

/// `v` rounded to `digits` significant digits.
pub fn round_sig(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let p = 10f64.powi(digits - 1 - v.abs().log10().floor() as i32);
    (v * p).round() / p
}

impl Field {
    /// A field with its key and valid range from the core's range table.
    pub(super) const fn new(
        range: FieldRange,
        label: &'static str,
        unit: &'static str,
        scale: f64,
        get: fn(&Scenario) -> f64,
        set: fn(&mut Scenario, f64),
    ) -> Field {
        Field {
            key: range.path,
            label,
            unit,
            scale,
            min: range.min.value,
            // No field has a finite open upper bound (a test checks); an unbounded side is
            // the largest finite number.
            max: if range.max.value < f64::MAX {
                range.max.value
            } else {
                f64::MAX
            },
            min_exclusive: range.min.open,
            integer: range.integer,
            slider: None,
            get,
            set,
        }
    }

    pub(super) const fn slider(mut self, lo: f64, hi: f64) -> Field {
        self.slider = Some(Slider { lo, hi, log: false });
        self
    }

    pub(super) const fn log_slider(mut self, lo: f64, hi: f64) -> Field {
        self.slider = Some(Slider { lo, hi, log: true });
        self
    }

    /// The `data-testid` of the field's input.
    pub fn testid(&self) -> String {
        format!("field-{}", self.key)
    }

    /// The value in display units.
    pub fn display_value(&self, s: &Scenario) -> f64 {
        (self.get)(s) / self.scale
    }
}

/// A compact, readable form of `v`: up to 6 significant digits, no trailing zeros,
/// exponent notation for very large or small magnitudes.
pub fn format_number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-4..1e9).contains(&a) {
        let s = format!("{v:.5e}");
        return match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim_zeros(m)),
            None => s,
        };
    }
    let digits = a.log10().floor() as i32;
    let decimals = (5 - digits).clamp(0, 10) as usize;
    trim_zeros(&format!("{v:.decimals$}"))
}

/// `v` with `digits` significant digits (no exponent for everyday magnitudes).
pub fn format_sig(v: f64, digits: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format_number(v);
    }
    let a = v.abs();
    if !(1e-4..1e9).contains(&a) {
        return format!("{v:.*e}", (digits - 1).max(0) as usize);
    }
    let mag = a.log10().floor() as i32;
    let decimals = (digits - 1 - mag).clamp(0, 10) as usize;
    format!("{v:.decimals$}")
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}
