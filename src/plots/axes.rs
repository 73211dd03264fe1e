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

use super::canvas_size::Surface;
use super::palette::{css, Palette};
use super::strokes::{self, Pen};

/// A chart's data → pixel mapping.
pub type Coords = Cartesian2d<RangedCoordf64, RangedCoordf64>;

/// One axis: how many labels at most, and how a value is written.
pub struct Axis<'a> {
    /// Label count hint (plotters' `x_labels`/`y_labels`).
    pub labels: usize,
    /// Label text of a tick value.
    pub format: &'a dyn Fn(f64) -> String,
    /// Unit written after the last tick label ("" for none: the plots' y axes state theirs
    /// in the title).
    pub unit: &'a str,
}

impl Axis<'_> {
    /// The label of tick value `v`; the last one (`last`) carries the unit, "8.0 s".
    pub fn label(&self, v: f64, last: bool) -> String {
        let text = (self.format)(v);
        if last && !self.unit.is_empty() {
            format!("{text} {}", self.unit)
        } else {
            text
        }
    }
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
/// that strokes drawn straight on the canvas sit on its axes: plotters' own arithmetic
/// (`RangedCoordf64::map`), in f64. Inside the chart the result is plotters' pixel to the
/// bit; far outside it (a zoomed contour's path runs far off the canvas) plotters' i32
/// would overflow, and this keeps going in a straight line.
pub fn pixel(coords: &Coords, p: &(f64, f64)) -> (f64, f64) {
    let (xr, yr) = (coords.get_x_range(), coords.get_y_range());
    // The pixel ends of each axis, in plotters' orientation (the data range's start first).
    let (x0, y0) = coords.translate(&(xr.start, yr.start));
    let (x1, y1) = coords.translate(&(xr.end, yr.end));
    (
        map(p.0, (xr.start, xr.end), (x0, x1)),
        map(p.1, (yr.start, yr.end), (y0, y1)),
    )
}

/// `RangedCoordf64::map` of plotters 0.3 without the final conversion to i32.
#[allow(clippy::float_cmp)]
fn map(v: f64, range: (f64, f64), limit: (i32, i32)) -> f64 {
    if range.1 == range.0 {
        return f64::from((limit.1 - limit.0) / 2);
    }
    let logic = (v - range.0) / (range.1 - range.0);
    let actual = limit.1 - limit.0;
    if actual == 0 {
        return f64::from(limit.1);
    }
    if logic.is_infinite() {
        return f64::from(if logic.is_sign_positive() {
            limit.1
        } else {
            limit.0
        });
    }
    if actual > 0 {
        f64::from(limit.0) + (f64::from(actual) * logic + 1e-3).floor()
    } else {
        f64::from(limit.0) + (f64::from(actual) * logic - 1e-3).ceil()
    }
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
    for (i, &(v, px)) in x_ticks.iter().enumerate() {
        let _ = ctx.fill_text(&x.label(v, i + 1 == x_ticks.len()), px, bottom + gap);
    }
    ctx.set_text_align("end");
    ctx.set_text_baseline("middle");
    for (i, &(v, py)) in y_ticks.iter().enumerate() {
        let _ = ctx.fill_text(&y.label(v, i + 1 == y_ticks.len()), left - gap, py);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_tick_label_carries_the_unit() {
        let f = |v: f64| format!("{v:.1}");
        let time = Axis {
            labels: 8,
            format: &f,
            unit: "s",
        };
        assert_eq!(time.label(8.0, true), "8.0 s");
        assert_eq!(time.label(6.0, false), "6.0");
        let bare = Axis {
            labels: 8,
            format: &f,
            unit: "",
        };
        assert_eq!(bare.label(8.0, true), "8.0");
    }

    /// A chart's mapping as plotters builds it: y pixels run bottom to top.
    fn coords() -> Coords {
        // A reversed pixel range on purpose: plotters' y runs from the bottom up.
        let y_pixels = std::ops::Range {
            start: 434,
            end: 12,
        };
        Cartesian2d::new(-3.0..3.0, -2.5..4.5, (52..486, y_pixels))
    }

    #[test]
    fn pixel_is_plotters_mapping_inside_and_keeps_going_far_outside() {
        let c = coords();
        for i in 0..=200 {
            for j in 0..=50 {
                let p = (
                    -3.5 + 7.0 * f64::from(i) / 200.0,
                    -3.0 + 8.0 * f64::from(j) / 50.0,
                );
                let (x, y) = c.translate(&p);
                assert_eq!(pixel(&c, &p), (f64::from(x), f64::from(y)), "{p:?}");
            }
        }
        // Where plotters' i32 arithmetic would overflow, the mapping stays a straight line.
        let far = pixel(&c, &(3e9, -3e9));
        let farther = pixel(&c, &(6e9, -6e9));
        assert!(far.0 > 1e11 && far.1 > 1e11, "{far:?}");
        assert!((farther.0 / far.0 - 2.0).abs() < 1e-6 && (farther.1 / far.1 - 2.0).abs() < 1e-6);
    }
}
