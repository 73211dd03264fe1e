//! Grid, axes, tick marks and tick labels of a plotters chart, drawn straight on its canvas.
//!
//! The tick values are plotters' own (`key_points`, as its mesh uses) and the layout is its
//! mesh's (labels two tick lengths from the axis, x labels centred below, y labels
//! right-aligned), but every grid line goes into one stroke, the axes and tick marks into
//! another, and the labels share one font and fill: plotters' mesh formats a colour string
//! and strokes a path for every line, and sets a font for every label, which on a redraw of
//! every plot after every edit was a large part of the page's drawing time.

use plotters::coord::ranged1d::Ranged as _;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::{CoordTranslate as _, Shift};
use plotters::prelude::*;
use web_sys::CanvasRenderingContext2d;

use super::palette::{css, Palette};
use super::strokes::{self, Pen};
use super::surface::Surface;

/// A chart's data → pixel mapping.
pub type Coords = Cartesian2d<RangedCoordf64, RangedCoordf64>;

/// One axis: how many labels at most, and how a value is written.
pub struct Axis<'a> {
    /// Label count hint (plotters' `x_labels`/`y_labels`).
    pub labels: usize,
    /// Label text of a tick value.
    pub format: &'a dyn Fn(f64) -> String,
}

impl std::fmt::Debug for Axis<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Axis")
            .field("labels", &self.labels)
            .finish()
    }
}

/// Tick values of `axis` on the range `spec` (inside the range only).
fn ticks(spec: &RangedCoordf64, labels: usize) -> Vec<f64> {
    let r = spec.range();
    let (lo, hi) = (r.start.min(r.end), r.start.max(r.end));
    spec.key_points(labels)
        .into_iter()
        .filter(|v| *v >= lo && *v <= hi)
        .collect()
}

fn span(r: std::ops::Range<i32>) -> (f64, f64) {
    (f64::from(r.start.min(r.end)), f64::from(r.start.max(r.end)))
}

/// The backing-store pixel of data point `p` under the chart's own mapping `coords`, so
/// that strokes drawn straight on the canvas sit on its axes.
pub fn pixel(coords: &Coords, p: &(f64, f64)) -> (f64, f64) {
    let (x, y) = coords.translate(p);
    (f64::from(x), f64::from(y))
}

/// Draw the grid, the left and bottom axes with tick marks, and the tick labels of the
/// chart mapped by `coords` on `ctx` (backing-store pixels; sizes scaled by `surface`).
pub fn draw(
    ctx: &CanvasRenderingContext2d,
    coords: &Coords,
    x: Axis<'_>,
    y: Axis<'_>,
    surface: &Surface,
    palette: &Palette,
) {
    let (left, right) = span(coords.get_x_axis_pixel_range());
    let (top, bottom) = span(coords.get_y_axis_pixel_range());
    let x_ticks: Vec<(f64, f64)> = ticks(coords.x_spec(), x.labels)
        .into_iter()
        .map(|v| (v, f64::from(coords.translate(&(v, 0.0)).0)))
        .collect();
    let y_ticks: Vec<(f64, f64)> = ticks(coords.y_spec(), y.labels)
        .into_iter()
        .map(|v| (v, f64::from(coords.translate(&(0.0, v)).1)))
        .collect();
    let line = f64::from(surface.upx(1.0));
    // One-pixel lines on pixel centres, as plotters-canvas draws them.
    let c = 0.5 * (line % 2.0);
    let grid = x_ticks
        .iter()
        .map(|&(_, px)| [(px - c, top), (px - c, bottom)])
        .chain(
            y_ticks
                .iter()
                .map(|&(_, py)| [(left, py - c), (right, py - c)]),
        );
    strokes::polylines(
        ctx,
        grid,
        &Pen {
            color: css(palette.grid),
            width: line,
            dash: None,
        },
    );
    let tick = f64::from(surface.ipx(4.0));
    let (ax, ay) = (left - 1.0 - c, bottom + c);
    let axes = [[(ax, top), (ax, bottom)], [(left, ay), (right, ay)]]
        .into_iter()
        .chain(
            x_ticks
                .iter()
                .map(|&(_, px)| [(px - c, bottom), (px - c, bottom + tick)]),
        )
        .chain(
            y_ticks
                .iter()
                .map(|&(_, py)| [(ax - tick, py - c), (ax, py - c)]),
        );
    strokes::polylines(
        ctx,
        axes,
        &Pen {
            color: css(palette.axis),
            width: line,
            dash: None,
        },
    );
    ctx.set_fill_style_str(&css(palette.text));
    ctx.set_font(&format!("{}px sans-serif", surface.px(11.0)));
    let gap = 2.0 * tick;
    ctx.set_text_align("center");
    ctx.set_text_baseline("top");
    for &(v, px) in &x_ticks {
        let _ = ctx.fill_text(&(x.format)(v), px, bottom + gap);
    }
    ctx.set_text_align("end");
    ctx.set_text_baseline("middle");
    for &(v, py) in &y_ticks {
        let _ = ctx.fill_text(&(y.format)(v), left - gap, py);
    }
}

/// The chart of `root` with the margins and label areas of a plot, over `x` × `y`.
pub fn chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    surface: &Surface,
    margins: super::transform::Margins,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> Result<ChartContext<'a, DB, Coords>, String> {
    ChartBuilder::on(root)
        .margin_top(surface.ipx(margins.top))
        .margin_right(surface.ipx(margins.right))
        .x_label_area_size(surface.ipx(margins.bottom))
        .y_label_area_size(surface.ipx(margins.left))
        .build_cartesian_2d(x, y)
        .map_err(|e| e.to_string())
}
