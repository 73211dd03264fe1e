//! Which lines each time plot shows, from the run, the pinned baseline and an imported log.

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
    /// Baseline overlay.
    Baseline,
    /// Log overlay.
    Log,
}

impl Ink {
    /// The colour in `p`.
    pub fn color(self, p: &Palette) -> RGBColor {
        match self {
            Ink::Reference => p.reference,
            Ink::Series(n) => p.series[n % p.series.len()],
            Ink::Baseline => p.baseline,
            Ink::Log => p.log,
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
    /// Sample `i` in display units.
    pub value: fn(&Trace, usize) -> f64,
    /// Colour role.
    pub ink: Ink,
    /// Stroke width, CSS px.
    pub width: f64,
    /// Dashed.
    pub dashed: bool,
}

const fn line(
    label: &'static str,
    source: Source,
    value: fn(&Trace, usize) -> f64,
    ink: Ink,
    width: f64,
    dashed: bool,
) -> Line {
    Line {
        label,
        source,
        value,
        ink,
        width,
        dashed,
    }
}

fn err_um(t: &Trace, i: usize) -> f64 {
    t.ex[i].hypot(t.ey[i]) * 1e6
}

const POSITION_X: [Line; 4] = [
    line(
        "x_d reference",
        Source::Run,
        |t, i| t.xd[i] * 1e3,
        Ink::Reference,
        2.5,
        false,
    ),
    line(
        "x actual",
        Source::Run,
        |t, i| t.x[i] * 1e3,
        Ink::Series(0),
        1.5,
        false,
    ),
    line(
        "x baseline",
        Source::Baseline,
        |t, i| t.x[i] * 1e3,
        Ink::Baseline,
        1.2,
        true,
    ),
    line(
        "x log",
        Source::Log,
        |t, i| t.x[i] * 1e3,
        Ink::Log,
        1.2,
        true,
    ),
];
const POSITION_Y: [Line; 4] = [
    line(
        "y_d reference",
        Source::Run,
        |t, i| t.yd[i] * 1e3,
        Ink::Reference,
        2.5,
        false,
    ),
    line(
        "y actual",
        Source::Run,
        |t, i| t.y[i] * 1e3,
        Ink::Series(1),
        1.5,
        false,
    ),
    line(
        "y baseline",
        Source::Baseline,
        |t, i| t.y[i] * 1e3,
        Ink::Baseline,
        1.2,
        true,
    ),
    line(
        "y log",
        Source::Log,
        |t, i| t.y[i] * 1e3,
        Ink::Log,
        1.2,
        true,
    ),
];
const ERROR: [Line; 5] = [
    line("|E|", Source::Run, err_um, Ink::Series(0), 1.6, false),
    line(
        "e_x",
        Source::Run,
        |t, i| t.ex[i] * 1e6,
        Ink::Series(1),
        1.0,
        false,
    ),
    line(
        "e_y",
        Source::Run,
        |t, i| t.ey[i] * 1e6,
        Ink::Series(2),
        1.0,
        false,
    ),
    line(
        "|E| baseline",
        Source::Baseline,
        err_um,
        Ink::Baseline,
        1.2,
        true,
    ),
    line("|E| log", Source::Log, err_um, Ink::Log, 1.2, true),
];
const CURRENT_X: [Line; 6] = [
    line(
        "u_x total",
        Source::Run,
        |t, i| t.ux[i],
        Ink::Series(0),
        1.5,
        false,
    ),
    line(
        "equivalent / FF",
        Source::Run,
        |t, i| t.ux_eq[i],
        Ink::Series(1),
        1.0,
        false,
    ),
    line(
        "switching",
        Source::Run,
        |t, i| t.ux_sw[i],
        Ink::Series(3),
        1.0,
        false,
    ),
    line(
        "CMAC",
        Source::Run,
        |t, i| t.ux_ad[i],
        Ink::Series(2),
        1.0,
        false,
    ),
    line(
        "feedback",
        Source::Run,
        |t, i| t.ux_fb[i],
        Ink::Series(4),
        1.0,
        false,
    ),
    line(
        "u_x baseline",
        Source::Baseline,
        |t, i| t.ux[i],
        Ink::Baseline,
        1.2,
        true,
    ),
];
const CURRENT_Y: [Line; 6] = [
    line(
        "u_y total",
        Source::Run,
        |t, i| t.uy[i],
        Ink::Series(0),
        1.5,
        false,
    ),
    line(
        "equivalent / FF",
        Source::Run,
        |t, i| t.uy_eq[i],
        Ink::Series(1),
        1.0,
        false,
    ),
    line(
        "switching",
        Source::Run,
        |t, i| t.uy_sw[i],
        Ink::Series(3),
        1.0,
        false,
    ),
    line(
        "CMAC",
        Source::Run,
        |t, i| t.uy_ad[i],
        Ink::Series(2),
        1.0,
        false,
    ),
    line(
        "feedback",
        Source::Run,
        |t, i| t.uy_fb[i],
        Ink::Series(4),
        1.0,
        false,
    ),
    line(
        "u_y baseline",
        Source::Baseline,
        |t, i| t.uy[i],
        Ink::Baseline,
        1.2,
        true,
    ),
];
const SLIDING: [Line; 4] = [
    line(
        "s_x",
        Source::Run,
        |t, i| t.sx[i] * 1e3,
        Ink::Series(0),
        1.2,
        false,
    ),
    line(
        "s_y",
        Source::Run,
        |t, i| t.sy[i] * 1e3,
        Ink::Series(1),
        1.2,
        false,
    ),
    line(
        "s_x baseline",
        Source::Baseline,
        |t, i| t.sx[i] * 1e3,
        Ink::Baseline,
        1.0,
        true,
    ),
    line(
        "s_y baseline",
        Source::Baseline,
        |t, i| t.sy[i] * 1e3,
        Ink::Baseline,
        1.0,
        true,
    ),
];

impl PlotKind {
    /// All plots, in page order.
    pub const ALL: [PlotKind; 6] = [
        PlotKind::PositionX,
        PlotKind::PositionY,
        PlotKind::Error,
        PlotKind::CurrentX,
        PlotKind::CurrentY,
        PlotKind::Sliding,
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
        }
    }

    /// Title with unit.
    pub fn title(self) -> &'static str {
        match self {
            PlotKind::PositionX => "X position (mm)",
            PlotKind::PositionY => "Y position (mm)",
            PlotKind::Error => "Tracking error (µm)",
            PlotKind::CurrentX => "X current command and terms (A)",
            PlotKind::CurrentY => "Y current command and terms (A)",
            PlotKind::Sliding => "Sliding variable s (mm/s)",
        }
    }

    /// Unit of the values.
    pub fn unit(self) -> &'static str {
        match self {
            PlotKind::PositionX | PlotKind::PositionY => "mm",
            PlotKind::Error => "µm",
            PlotKind::CurrentX | PlotKind::CurrentY => "A",
            PlotKind::Sliding => "mm/s",
        }
    }

    /// The lines, in legend order.
    pub fn lines(self) -> &'static [Line] {
        match self {
            PlotKind::PositionX => &POSITION_X,
            PlotKind::PositionY => &POSITION_Y,
            PlotKind::Error => &ERROR,
            PlotKind::CurrentX => &CURRENT_X,
            PlotKind::CurrentY => &CURRENT_Y,
            PlotKind::Sliding => &SLIDING,
        }
    }
}

/// The traces a plot can draw from.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sources<'a> {
    /// The current run.
    pub run: Option<&'a Trace>,
    /// The pinned baseline.
    pub baseline: Option<&'a Trace>,
    /// The imported log.
    pub log: Option<&'a Trace>,
}

impl<'a> Sources<'a> {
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
        .filter(|(i, _)| !is_hidden(hidden, *i))
        .filter_map(|(_, l)| {
            let t = sources.get(l.source)?;
            let points =
                decimate::min_max(&t.t, |i| (l.value)(t, i), window.t0, window.t1, columns);
            Some(Series {
                color: l.ink.color(palette),
                width: l.width,
                dashed: l.dashed,
                points,
            })
        })
        .collect()
}

/// Value of line `l` at time `t` (nearest earlier sample).
pub fn value_at(l: &Line, trace: &Trace, t: f64) -> Option<f64> {
    if trace.is_empty() {
        return None;
    }
    let i = trace.t.partition_point(|&x| x <= t).saturating_sub(1);
    let v = (l.value)(trace, i.min(trace.len() - 1));
    v.is_finite().then_some(v)
}
