//! Colours of the charts for each theme, and the tracking-error colour map.

use plotters::style::RGBColor;

use crate::theme::Theme;

/// Colours a chart is drawn with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Palette {
    /// Canvas background.
    pub background: RGBColor,
    /// Axis lines and tick labels.
    pub axis: RGBColor,
    /// Grid lines.
    pub grid: RGBColor,
    /// Axis captions.
    pub text: RGBColor,
    /// Reference (desired) curves.
    pub reference: RGBColor,
    /// Control polygon.
    pub polygon: RGBColor,
    /// Control point fill.
    pub point: RGBColor,
    /// Selected control point.
    pub selected: RGBColor,
    /// The time cursor.
    pub cursor: RGBColor,
    /// Markers of spikes outside a plot's range.
    pub spike: RGBColor,
    /// Baseline overlays.
    pub baseline: RGBColor,
    /// Imported-log overlays.
    pub log: RGBColor,
    /// Data series, in legend order.
    pub series: [RGBColor; 6],
}

impl Palette {
    /// The palette of `theme`.
    pub fn of(theme: Theme) -> Palette {
        match theme {
            Theme::Light => Palette {
                background: RGBColor(255, 255, 255),
                axis: RGBColor(75, 85, 99),
                grid: RGBColor(229, 231, 235),
                text: RGBColor(55, 65, 81),
                reference: RGBColor(100, 116, 139),
                polygon: RGBColor(156, 163, 175),
                point: RGBColor(37, 99, 235),
                selected: RGBColor(234, 88, 12),
                cursor: RGBColor(219, 39, 119),
                spike: RGBColor(198, 40, 40),
                baseline: RGBColor(120, 120, 120),
                log: RGBColor(147, 51, 234),
                series: [
                    RGBColor(37, 99, 235),
                    RGBColor(217, 119, 6),
                    RGBColor(5, 150, 105),
                    RGBColor(220, 38, 38),
                    RGBColor(124, 58, 237),
                    RGBColor(8, 145, 178),
                ],
            },
            Theme::Dark => Palette {
                background: RGBColor(17, 24, 39),
                axis: RGBColor(156, 163, 175),
                grid: RGBColor(45, 55, 72),
                text: RGBColor(209, 213, 219),
                reference: RGBColor(148, 163, 184),
                polygon: RGBColor(107, 114, 128),
                point: RGBColor(96, 165, 250),
                selected: RGBColor(251, 146, 60),
                cursor: RGBColor(244, 114, 182),
                spike: RGBColor(248, 113, 113),
                baseline: RGBColor(160, 160, 160),
                log: RGBColor(192, 132, 252),
                series: [
                    RGBColor(96, 165, 250),
                    RGBColor(251, 191, 36),
                    RGBColor(52, 211, 153),
                    RGBColor(248, 113, 113),
                    RGBColor(167, 139, 250),
                    RGBColor(34, 211, 238),
                ],
            },
        }
    }
}

impl Palette {
    /// `c` 45 % of the way to the background: a baseline's version of a run's colour.
    pub fn faded(&self, c: RGBColor) -> RGBColor {
        let mix =
            |a: u8, b: u8| (f64::from(a) + 0.45 * (f64::from(b) - f64::from(a))).round() as u8;
        let bg = self.background;
        RGBColor(mix(c.0, bg.0), mix(c.1, bg.1), mix(c.2, bg.2))
    }
}

/// CSS `rgb()` of a colour (for legends drawn in HTML).
pub fn css(c: RGBColor) -> String {
    format!("rgb({},{},{})", c.0, c.1, c.2)
}

/// Colour of a tracking error at `x` of the colour scale, `x` in [0, 1]: blue (small)
/// through cyan, green and yellow to red (the top of the scale and beyond). Readable on
/// light and dark backgrounds.
pub fn error_color(x: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [59.0, 102.0, 214.0]),
        (0.3, [24.0, 178.0, 204.0]),
        (0.55, [72.0, 190.0, 96.0]),
        (0.78, [242.0, 196.0, 36.0]),
        (1.0, [226.0, 62.0, 48.0]),
    ];
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut out = STOPS[STOPS.len() - 1].1;
    for w in STOPS.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if x <= b {
            let f = (x - a) / (b - a);
            out = [
                ca[0] + f * (cb[0] - ca[0]),
                ca[1] + f * (cb[1] - ca[1]),
                ca[2] + f * (cb[2] - ca[2]),
            ];
            break;
        }
    }
    RGBColor(out[0] as u8, out[1] as u8, out[2] as u8)
}

/// The top of the error colour scale for errors `e`: their `q`-quantile (so a few spikes
/// do not wash out the rest), at least a nanometre.
pub fn error_scale(e: impl Iterator<Item = f64>, q: f64) -> f64 {
    let mut v: Vec<f64> = e.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 1e-9;
    }
    let k = ((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    let (_, kth, _) = v.select_nth_unstable_by(k, f64::total_cmp);
    kth.max(1e-9)
}

/// A CSS linear gradient of the error colour map (for the colour bar).
pub fn error_gradient_css() -> String {
    let stops: Vec<String> = (0..=10)
        .map(|i| {
            let x = i as f64 / 10.0;
            format!("{} {}%", css(error_color(x)), i * 10)
        })
        .collect();
    format!("linear-gradient(to right, {})", stops.join(", "))
}
