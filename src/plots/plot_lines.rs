//! Which lines each time plot shows, from the run, the pinned baseline and an imported log.

use xytune_core::pid_terms::PidTerms;
use xytune_core::scenario::ControllerKind;
use xytune_core::sim::Trace;

use super::decimate;
use super::palette::Palette;
use super::timeseries::Series;
use super::transform::TimeWindow;
use plotters::style::RGBColor;

/// The time plots of the dashboard.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotKind {
    /// X reference and actual position.
    PositionX,
    /// Y reference and actual position.
    PositionY,
    /// Tracking error.
    Error,
    /// X current command and its terms.
    CurrentX,
    /// Y current command and its terms.
    CurrentY,
    /// Sliding variables.
    Sliding,
    /// The reference's speed along the path.
    RefSpeed,
    /// The magnitude of the reference's acceleration.
    RefAccel,
}

/// Which trace a line comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The current run.
    Run,
    /// The pinned baseline.
    Baseline,
    /// The imported log.
    Log,
}

/// The colour role of a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ink {
    /// The reference.
    Reference,
    /// Data series `n` of the palette.
    Series(usize),
    /// Baseline overlay of the run's series `n`: its colour faded toward the background
    /// (and dashed), so each baseline line is told from the others and matched to its own.
    Baseline(usize),
    /// Log overlay.
    Log,
}

impl Ink {
    /// The colour in `p`.
    pub fn color(self, p: &Palette) -> RGBColor {
        match self {
            Ink::Reference => p.reference,
            Ink::Series(n) => p.series[n % p.series.len()],
            Ink::Baseline(n) => p.faded(p.series[n % p.series.len()]),
            Ink::Log => p.log,
        }
    }
}

/// The controllers a line belongs to (a bit set of [`Family`] bits).
pub type Families = u8;

/// Bits of [`Families`].
#[derive(Debug)]
pub struct Family;

impl Family {
    /// The two CMAC controllers.
    pub const CMAC: Families = 1;
    /// PID + FF.
    pub const PID: Families = 2;
    /// Classic SMC.
    pub const SMC: Families = 4;
    /// Every controller.
    pub const ALL: Families = 7;

    /// The bit of `c`.
    pub fn of(c: ControllerKind) -> Families {
        match c {
            ControllerKind::CmacSmc | ControllerKind::Dfcmacsmc => Family::CMAC,
            ControllerKind::PidFf => Family::PID,
            ControllerKind::Smc => Family::SMC,
        }
    }
}

/// One line of a plot.
#[derive(Debug, Clone, Copy)]
pub struct Line {
    /// Legend text.
    pub label: &'static str,
    /// Which trace.
    pub source: Source,
    /// Its samples in display units.
    pub value: Value,
    /// Colour role.
    pub ink: Ink,
    /// Dashed.
    pub dashed: bool,
    /// The controllers whose runs have this line: a term another controller does not have
    /// is not drawn as a flat zero.
    pub families: Families,
}

const fn line(label: &'static str, source: Source, value: Value, ink: Ink, dashed: bool) -> Line {
    Line {
        label,
        source,
        value,
        ink,
        dashed,
        families: Family::ALL,
    }
}

/// A command term of the run, drawn only for the controllers in `families`.
const fn term(label: &'static str, value: Value, ink: Ink, families: Families) -> Line {
    Line {
        label,
        source: Source::Run,
        value,
        ink,
        dashed: false,
        families,
    }
}

/// What a line plots.
#[derive(Debug, Clone, Copy)]
pub enum Value {
    /// A column of the trace times a unit factor (m → mm, say). Decimation reads the
    /// column directly rather than calling through a function for every sample.
    Column(fn(&Trace) -> &[f64], f64),
    /// The magnitude of the tracking error, µm.
    ErrorUm,
    /// A value derived from samples around `i` (the reference's speed, say).
    Derived(fn(&Trace, usize) -> f64),
    /// PID+FF's term (0: P, 1: I, 2: D) on axis `.0` (0: x), A, replayed from the run
    /// ([`Sources::pid`]); the trace alone holds only their sum.
    Pid(usize, usize),
}

impl Value {
    /// Sample `i` in display units (NaN for a [`Value::Pid`], which is not in the trace).
    pub fn at(self, t: &Trace, i: usize) -> f64 {
        match self {
            Value::Column(column, unit) => column(t)[i] * unit,
            Value::ErrorUm => err_um(t, i),
            Value::Derived(f) => f(t, i),
            Value::Pid(..) => f64::NAN,
        }
    }
}

fn err_um(t: &Trace, i: usize) -> f64 {
    t.ex[i].hypot(t.ey[i]) * 1e6
}

/// The neighbours of sample `i` for a difference: (i − 1, i + 1) inside the trace, one-sided
/// at its ends; `None` with fewer than two samples.
fn around(t: &Trace, i: usize) -> Option<(usize, usize)> {
    let n = t.len();
    (n >= 2).then(|| (i.saturating_sub(1), (i + 1).min(n - 1)))
}

/// The reference's speed along the path at sample `i`, mm/s: the central difference of the
/// sampled reference (exact to O(Ts²) for a smooth time law).
fn ref_speed(t: &Trace, i: usize) -> f64 {
    let Some((a, b)) = around(t, i) else {
        return 0.0;
    };
    let dt = t.t[b] - t.t[a];
    (t.xd[b] - t.xd[a]).hypot(t.yd[b] - t.yd[a]) / dt * 1e3
}

/// The magnitude of the reference's acceleration at sample `i`, mm/s² (along and across the
/// path): the second difference of the sampled reference, 0 at the trace's ends.
fn ref_accel(t: &Trace, i: usize) -> f64 {
    if i == 0 || i + 1 >= t.len() {
        return 0.0;
    }
    let (h0, h1) = (t.t[i] - t.t[i - 1], t.t[i + 1] - t.t[i]);
    let second = |p: &[f64]| 2.0 * ((p[i + 1] - p[i]) / h1 - (p[i] - p[i - 1]) / h0) / (h0 + h1);
    second(&t.xd).hypot(second(&t.yd)) * 1e3
}

// A plot draws its lines in this order, each over the ones before; with every line one
// pixel wide (timeseries::LINE_WIDTH), the line on top is the one seen where they meet. So
// the parts come before the whole (e_x and e_y before |E|, a current's terms before its
// total), the reference before the actual, and the baseline and the log last.
const POSITION_X: [Line; 4] = [
    line(
        "x_d reference",
        Source::Run,
        Value::Column(|t| &t.xd[..], super::contour::PER_METRE),
        Ink::Reference,
        false,
    ),
    line(
        "x actual",
        Source::Run,
        Value::Column(|t| &t.x[..], super::contour::PER_METRE),
        Ink::Series(0),
        false,
    ),
    line(
        "x baseline",
        Source::Baseline,
        Value::Column(|t| &t.x[..], super::contour::PER_METRE),
        Ink::Baseline(0),
        true,
    ),
    line(
        "x log",
        Source::Log,
        Value::Column(|t| &t.x[..], super::contour::PER_METRE),
        Ink::Log,
        true,
    ),
];
const POSITION_Y: [Line; 4] = [
    line(
        "y_d reference",
        Source::Run,
        Value::Column(|t| &t.yd[..], super::contour::PER_METRE),
        Ink::Reference,
        false,
    ),
    line(
        "y actual",
        Source::Run,
        Value::Column(|t| &t.y[..], super::contour::PER_METRE),
        Ink::Series(1),
        false,
    ),
    line(
        "y baseline",
        Source::Baseline,
        Value::Column(|t| &t.y[..], super::contour::PER_METRE),
        Ink::Baseline(1),
        true,
    ),
    line(
        "y log",
        Source::Log,
        Value::Column(|t| &t.y[..], super::contour::PER_METRE),
        Ink::Log,
        true,
    ),
];
const ERROR: [Line; 5] = [
    line(
        "e_x",
        Source::Run,
        Value::Column(|t| &t.ex[..], 1e6),
        Ink::Series(1),
        false,
    ),
    line(
        "e_y",
        Source::Run,
        Value::Column(|t| &t.ey[..], 1e6),
        Ink::Series(2),
        false,
    ),
    line("|E|", Source::Run, Value::ErrorUm, Ink::Series(0), false),
    line(
        "|E| baseline",
        Source::Baseline,
        Value::ErrorUm,
        Ink::Baseline(0),
        true,
    ),
    line("|E| log", Source::Log, Value::ErrorUm, Ink::Log, true),
];
const CURRENT_X: [Line; 10] = [
    term(
        "feed-forward",
        Value::Column(|t| &t.ux_eq[..], 1.0),
        Ink::Series(1),
        Family::PID,
    ),
    term(
        "equivalent",
        Value::Column(|t| &t.ux_eq[..], 1.0),
        Ink::Series(1),
        Family::SMC,
    ),
    term(
        "switching",
        Value::Column(|t| &t.ux_sw[..], 1.0),
        Ink::Series(3),
        Family::CMAC | Family::SMC,
    ),
    term(
        "CMAC",
        Value::Column(|t| &t.ux_ad[..], 1.0),
        Ink::Series(2),
        Family::CMAC,
    ),
    term("P", Value::Pid(0, 0), Ink::Series(2), Family::PID),
    term("I", Value::Pid(0, 1), Ink::Series(3), Family::PID),
    term("D", Value::Pid(0, 2), Ink::Series(4), Family::PID),
    term(
        "cross-coupling",
        Value::Column(|t| &t.ux_fb[..], 1.0),
        Ink::Series(4),
        Family::CMAC | Family::SMC,
    ),
    line(
        "u_x total",
        Source::Run,
        Value::Column(|t| &t.ux[..], 1.0),
        Ink::Series(0),
        false,
    ),
    line(
        "u_x baseline",
        Source::Baseline,
        Value::Column(|t| &t.ux[..], 1.0),
        Ink::Baseline(0),
        true,
    ),
];
const CURRENT_Y: [Line; 10] = [
    term(
        "feed-forward",
        Value::Column(|t| &t.uy_eq[..], 1.0),
        Ink::Series(1),
        Family::PID,
    ),
    term(
        "equivalent",
        Value::Column(|t| &t.uy_eq[..], 1.0),
        Ink::Series(1),
        Family::SMC,
    ),
    term(
        "switching",
        Value::Column(|t| &t.uy_sw[..], 1.0),
        Ink::Series(3),
        Family::CMAC | Family::SMC,
    ),
    term(
        "CMAC",
        Value::Column(|t| &t.uy_ad[..], 1.0),
        Ink::Series(2),
        Family::CMAC,
    ),
    term("P", Value::Pid(1, 0), Ink::Series(2), Family::PID),
    term("I", Value::Pid(1, 1), Ink::Series(3), Family::PID),
    term("D", Value::Pid(1, 2), Ink::Series(4), Family::PID),
    term(
        "cross-coupling",
        Value::Column(|t| &t.uy_fb[..], 1.0),
        Ink::Series(4),
        Family::CMAC | Family::SMC,
    ),
    line(
        "u_y total",
        Source::Run,
        Value::Column(|t| &t.uy[..], 1.0),
        Ink::Series(0),
        false,
    ),
    line(
        "u_y baseline",
        Source::Baseline,
        Value::Column(|t| &t.uy[..], 1.0),
        Ink::Baseline(0),
        true,
    ),
];
const SLIDING: [Line; 4] = [
    term(
        "s_x",
        Value::Column(|t| &t.sx[..], 1e3),
        Ink::Series(0),
        Family::CMAC | Family::SMC,
    ),
    term(
        "s_y",
        Value::Column(|t| &t.sy[..], 1e3),
        Ink::Series(1),
        Family::CMAC | Family::SMC,
    ),
    line(
        "s_x baseline",
        Source::Baseline,
        Value::Column(|t| &t.sx[..], 1e3),
        Ink::Baseline(0),
        true,
    ),
    line(
        "s_y baseline",
        Source::Baseline,
        Value::Column(|t| &t.sy[..], 1e3),
        Ink::Baseline(1),
        true,
    ),
];

impl PlotKind {
    /// All plots, in page order.
    pub const ALL: [PlotKind; 8] = [
        PlotKind::Error,
        PlotKind::PositionX,
        PlotKind::PositionY,
        PlotKind::CurrentX,
        PlotKind::CurrentY,
        PlotKind::Sliding,
        PlotKind::RefSpeed,
        PlotKind::RefAccel,
    ];

    /// Identifier (test ids, file names).
    pub fn id(self) -> &'static str {
        match self {
            PlotKind::PositionX => "position-x",
            PlotKind::PositionY => "position-y",
            PlotKind::Error => "error",
            PlotKind::CurrentX => "current-x",
            PlotKind::CurrentY => "current-y",
            PlotKind::Sliding => "sliding",
            PlotKind::RefSpeed => "ref-speed",
            PlotKind::RefAccel => "ref-accel",
        }
    }

    /// Title with unit.
    pub fn title(self) -> &'static str {
        match self {
            PlotKind::PositionX => "X position (cm)",
            PlotKind::PositionY => "Y position (cm)",
            PlotKind::Error => "Tracking error (µm)",
            PlotKind::CurrentX => "X current command and terms (A)",
            PlotKind::CurrentY => "Y current command and terms (A)",
            PlotKind::Sliding => "Sliding variable s (mm/s)",
            PlotKind::RefSpeed => "Reference speed along the path (mm/s)",
            PlotKind::RefAccel => "Reference acceleration |a_d| (mm/s²)",
        }
    }

    /// Unit of the values.
    pub fn unit(self) -> &'static str {
        match self {
            PlotKind::PositionX | PlotKind::PositionY => super::contour::UNIT,
            PlotKind::Error => "µm",
            PlotKind::CurrentX | PlotKind::CurrentY => "A",
            PlotKind::Sliding | PlotKind::RefSpeed => "mm/s",
            PlotKind::RefAccel => "mm/s²",
        }
    }

    /// Whether the plot means anything for `c` (PID+FF has no sliding variable).
    pub fn applies_to(self, c: ControllerKind) -> bool {
        self != PlotKind::Sliding || Family::of(c) != Family::PID
    }

    /// The lines, in legend order (see [`Line::families`] for which a run of a given
    /// controller shows).
    pub fn lines(self) -> &'static [Line] {
        match self {
            PlotKind::PositionX => &POSITION_X,
            PlotKind::PositionY => &POSITION_Y,
            PlotKind::Error => &ERROR,
            PlotKind::CurrentX => &CURRENT_X,
            PlotKind::CurrentY => &CURRENT_Y,
            PlotKind::Sliding => &SLIDING,
            PlotKind::RefSpeed => &REF_SPEED,
            PlotKind::RefAccel => &REF_ACCEL,
        }
    }
}

const REF_SPEED: [Line; 2] = [
    line(
        "|v_d|",
        Source::Run,
        Value::Derived(ref_speed),
        Ink::Reference,
        false,
    ),
    line(
        "|v_d| baseline",
        Source::Baseline,
        Value::Derived(ref_speed),
        Ink::Baseline(0),
        true,
    ),
];
const REF_ACCEL: [Line; 2] = [
    line(
        "|a_d|",
        Source::Run,
        Value::Derived(ref_accel),
        Ink::Reference,
        false,
    ),
    line(
        "|a_d| baseline",
        Source::Baseline,
        Value::Derived(ref_accel),
        Ink::Baseline(0),
        true,
    ),
];

/// The traces a plot can draw from.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sources<'a> {
    /// The current run.
    pub run: Option<&'a Trace>,
    /// The pinned baseline.
    pub baseline: Option<&'a Trace>,
    /// The imported log.
    pub log: Option<&'a Trace>,
    /// The current run's controller: lines of other controllers are left out (all shown
    /// when `None`).
    pub controller: Option<ControllerKind>,
    /// The current run's P, I and D terms, when it is a PID+FF run.
    pub pid: Option<&'a PidTerms>,
}

impl<'a> Sources<'a> {
    /// Whether `l` is drawn for these sources' controller.
    pub fn shows(&self, l: &Line) -> bool {
        self.controller
            .is_none_or(|c| l.families & Family::of(c) != 0)
    }

    /// The trace of `s`.
    pub fn get(&self, s: Source) -> Option<&'a Trace> {
        match s {
            Source::Run => self.run,
            Source::Baseline => self.baseline,
            Source::Log => self.log,
        }
    }
}

/// Whether line `i` is hidden in the bit mask `hidden`.
pub fn is_hidden(hidden: u32, i: usize) -> bool {
    i < 32 && hidden & (1 << i) != 0
}

/// The decimated series of `kind` over `window` with `columns` pixel columns.
pub fn series(
    kind: PlotKind,
    sources: &Sources<'_>,
    hidden: u32,
    window: TimeWindow,
    columns: usize,
    palette: &Palette,
) -> Vec<Series> {
    kind.lines()
        .iter()
        .enumerate()
        .filter(|(i, l)| !is_hidden(hidden, *i) && sources.shows(l))
        .filter_map(|(_, l)| {
            let t = sources.get(l.source)?;
            let (t0, t1) = (window.t0, window.t1);
            let points = match l.value {
                Value::Column(column, unit) => {
                    let c = column(t);
                    decimate::min_max(&t.t, |i| c[i] * unit, t0, t1, columns)
                }
                Value::ErrorUm => decimate::min_max(&t.t, |i| err_um(t, i), t0, t1, columns),
                Value::Derived(f) => decimate::min_max(&t.t, |i| f(t, i), t0, t1, columns),
                Value::Pid(axis, term) => {
                    let v = pid_column(sources.pid?, axis, term);
                    decimate::min_max(
                        &t.t,
                        |i| v.get(i).copied().unwrap_or(f64::NAN),
                        t0,
                        t1,
                        columns,
                    )
                }
            };
            Some(Series {
                color: l.ink.color(palette),
                dashed: l.dashed,
                points,
            })
        })
        .collect()
}

/// The samples of PID term `term` (0: P, 1: I, 2: D) on `axis`.
fn pid_column(p: &PidTerms, axis: usize, term: usize) -> &[f64] {
    let of = match term {
        0 => &p.p,
        1 => &p.i,
        _ => &p.d,
    };
    &of[axis.min(of.len() - 1)]
}

/// Value of line `l` of `sources` at time `t` (nearest earlier sample).
pub fn value_at(l: &Line, sources: &Sources<'_>, t: f64) -> Option<f64> {
    let trace = sources.get(l.source)?;
    if trace.is_empty() {
        return None;
    }
    let i = trace
        .t
        .partition_point(|&x| x <= t)
        .saturating_sub(1)
        .min(trace.len() - 1);
    let v = match l.value {
        Value::Pid(axis, term) => *pid_column(sources.pid?, axis, term).get(i)?,
        other => other.at(trace, i),
    };
    v.is_finite().then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(kind: PlotKind, c: ControllerKind) -> Vec<&'static str> {
        let s = Sources {
            controller: Some(c),
            ..Sources::default()
        };
        kind.lines()
            .iter()
            .filter(|l| s.shows(l))
            .map(|l| l.label)
            .collect()
    }

    #[test]
    fn a_circles_reference_speed_and_acceleration_are_r_omega_and_r_omega_squared() {
        let (r, w, ts) = (0.025, std::f64::consts::TAU / 10.0, 1e-3);
        let mut t = Trace::default();
        for k in 0..2000 {
            let tk = k as f64 * ts;
            t.t.push(tk);
            t.xd.push(r * (w * tk).cos());
            t.yd.push(r * (w * tk).sin());
        }
        for i in [1, 500, 1998] {
            let v = ref_speed(&t, i);
            let a = ref_accel(&t, i);
            assert!((v / (r * w * 1e3) - 1.0).abs() < 1e-6, "{i}: {v} mm/s");
            assert!((a / (r * w * w * 1e3) - 1.0).abs() < 1e-5, "{i}: {a} mm/s²");
        }
        // One-sided at the ends; no acceleration there.
        assert!((ref_speed(&t, 0) / (r * w * 1e3) - 1.0).abs() < 1e-3);
        assert_eq!(ref_accel(&t, 0), 0.0);
        assert_eq!(ref_accel(&t, 1999), 0.0);
    }

    #[test]
    fn each_baseline_line_has_its_own_colour_faded_from_its_run_line() {
        for theme in [crate::theme::Theme::Light, crate::theme::Theme::Dark] {
            let p = Palette::of(theme);
            for kind in PlotKind::ALL {
                let base: Vec<RGBColor> = kind
                    .lines()
                    .iter()
                    .filter(|l| l.source == Source::Baseline)
                    .map(|l| l.ink.color(&p))
                    .collect();
                let run: Vec<RGBColor> = kind
                    .lines()
                    .iter()
                    .filter(|l| l.source == Source::Run)
                    .map(|l| l.ink.color(&p))
                    .collect();
                for (i, c) in base.iter().enumerate() {
                    assert!(!base[..i].contains(c), "{}: two baselines alike", kind.id());
                    assert!(
                        !run.contains(c),
                        "{}: a baseline like a run line",
                        kind.id()
                    );
                    assert_ne!(*c, p.background, "{}", kind.id());
                }
            }
        }
    }

    #[test]
    fn each_controller_shows_its_own_terms_only() {
        use ControllerKind::*;
        assert_eq!(
            labels(PlotKind::CurrentX, PidFf),
            ["feed-forward", "P", "I", "D", "u_x total", "u_x baseline"]
        );
        for c in [CmacSmc, Dfcmacsmc] {
            assert_eq!(
                labels(PlotKind::CurrentY, c),
                [
                    "switching",
                    "CMAC",
                    "cross-coupling",
                    "u_y total",
                    "u_y baseline"
                ]
            );
        }
        assert_eq!(
            labels(PlotKind::CurrentX, Smc),
            [
                "equivalent",
                "switching",
                "cross-coupling",
                "u_x total",
                "u_x baseline"
            ]
        );
        assert!(!PlotKind::Sliding.applies_to(PidFf));
        assert!(PlotKind::Sliding.applies_to(Dfcmacsmc));
        // Without a run every line is listed (the legend before the first run).
        assert_eq!(
            PlotKind::CurrentX
                .lines()
                .iter()
                .filter(|l| Sources::default().shows(l))
                .count(),
            10
        );
    }
}
