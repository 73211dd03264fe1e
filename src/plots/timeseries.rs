//! A time plot: several series against time over a window, with axes, drawn with
//! plotters on a canvas sized to devicePixelRatio.

use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use web_sys::HtmlCanvasElement;

use super::axes::Axis;
use super::canvas_size::Surface;
use super::palette::css;
use super::palette::Palette;
use super::strokes::{self, Pen};
use super::transform::{Margins, PixelRect, PlotTransform, Span, TimeWindow};

/// One line of a time plot (already decimated).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Colour.
    pub color: RGBColor,
    /// Dashed (baselines, references).
    pub dashed: bool,
    /// `(t, value)` in display units.
    pub points: Vec<(f64, f64)>,
}

/// Stroke width of every time-plot line, CSS px. One device pixel on a 1× display, where
/// Skia strokes a line no wider than a pixel as a hairline: rasterising in software (no
/// GPU), that is about 3.5 times cheaper than a 2 px stroke of the same path
/// (`node bench/bench-strokes.mjs`), and a run's seven plots hold about 25 000
/// segments. Lines are told apart by colour, dashes and the legend, not by width.
pub const LINE_WIDTH: f64 = 1.0;

/// Margins of every time plot, CSS px.
pub const MARGINS: Margins = Margins {
    left: 60.0,
    right: 14.0,
    top: 10.0,
    bottom: 26.0,
};

/// The plot area of a time plot on `surface`, CSS px.
pub fn area(surface: &Surface) -> PixelRect {
    MARGINS.area(surface.width, surface.height)
}

/// A y range covering every series (padded), or ±1 when there is nothing to show.
pub fn y_range(series: &[Series]) -> Span {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(_, v) in &s.points {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if lo > hi {
        return Span::new(-1.0, 1.0);
    }
    let unit = (hi.abs().max(lo.abs()) * 0.1).max(1e-9);
    Span::new(lo, hi).padded(0.06, unit)
}

/// Share of the points a steady fit keeps inside the range.
pub const STEADY_QUANTILE: f64 = 0.95;
/// How much taller than the steady part the spikes must be for a steady fit to be used.
pub const SPIKE_RATIO: f64 = 3.0;

/// A y range that fits the steady part of `series` (solid lines only): 1.25 times the
/// [`STEADY_QUANTILE`] of |value|, when the largest |value| is over [`SPIKE_RATIO`] times
/// that; `None` when the full range shows the steady part well enough.
pub fn steady_range(series: &[Series]) -> Option<Span> {
    let mut abs: Vec<f64> = series
        .iter()
        .filter(|s| !s.dashed)
        .flat_map(|s| s.points.iter().map(|p| p.1.abs()))
        .filter(|v| v.is_finite())
        .collect();
    if abs.len() < 20 {
        return None;
    }
    abs.sort_by(f64::total_cmp);
    let q = abs[((abs.len() - 1) as f64 * STEADY_QUANTILE) as usize];
    let max = abs[abs.len() - 1];
    if !(q > 0.0 && max > SPIKE_RATIO * q) {
        return None;
    }
    let full = y_range(series);
    let r = 1.25 * q;
    Some(Span::new(full.lo.max(-r), full.hi.min(r)))
}

/// Clamp every point of `series` into `y`; the times and signs (+1 above, −1 below) of the
/// clamped points, one per run of consecutive clamped points.
pub fn clamp_into(series: &mut [Series], y: Span) -> Vec<(f64, f64)> {
    let mut marks = Vec::new();
    for s in series.iter_mut().filter(|s| !s.dashed) {
        let mut inside = true;
        for p in &mut s.points {
            let side = if p.1 > y.hi {
                1.0
            } else if p.1 < y.lo {
                -1.0
            } else {
                0.0
            };
            if side != 0.0 {
                p.1 = p.1.clamp(y.lo, y.hi);
                if inside {
                    marks.push((p.0, side));
                }
            }
            inside = side == 0.0;
        }
    }
    marks
}

/// Decimals that make tick labels of a `span`-long axis distinct.
pub fn tick_decimals(span: f64) -> usize {
    if !(span.is_finite() && span > 0.0) {
        return 1;
    }
    (1.0 - (span / 5.0).log10().floor()).clamp(0.0, 6.0) as usize
}

/// Draw `series` over `window`, its x axis in `x_unit` (s for time); returns the transform
/// used (CSS px).
pub fn draw(
    canvas: &HtmlCanvasElement,
    surface: &Surface,
    window: TimeWindow,
    x_unit: &str,
    series: &[Series],
    palette: &Palette,
) -> Result<PlotTransform, String> {
    draw_in(canvas, surface, window, x_unit, series, palette, None, &[])
}

/// [`draw`] in the y range `y` (the series' own when `None`), with a marker at the top or
/// bottom edge at each of `clipped` (time, side: +1 above, −1 below).
#[allow(clippy::too_many_arguments)]
pub fn draw_in(
    canvas: &HtmlCanvasElement,
    surface: &Surface,
    window: TimeWindow,
    x_unit: &str,
    series: &[Series],
    palette: &Palette,
    y: Option<Span>,
    clipped: &[(f64, f64)],
) -> Result<PlotTransform, String> {
    let y = y.unwrap_or_else(|| y_range(series));
    let backend = CanvasBackend::with_canvas_object(canvas.clone())
        .ok_or_else(|| "canvas has no 2d context".to_string())?;
    let root = backend.into_drawing_area();
    root.fill(&palette.background).map_err(|e| e.to_string())?;
    let mut chart = super::axes::chart(&root, surface, MARGINS, window.t0..window.t1, y.lo..y.hi)?;
    let xd = tick_decimals(window.span());
    let yd = tick_decimals(y.len());
    let ctx = super::canvas_size::context(canvas)
        .ok_or_else(|| "canvas has no 2d context".to_string())?;
    super::axes::draw(
        &ctx,
        chart.as_coord_spec(),
        Axis {
            labels: 8,
            format: &|v| format!("{v:.xd$}"),
            unit: x_unit,
        },
        Axis {
            labels: 6,
            format: &|v| format!("{v:.yd$}"),
            unit: "",
        },
        surface,
        palette,
    );
    // Dashed series as one stroke each (plotters-canvas strokes every dash on its own),
    // through the chart's own mapping so that they sit on its axes.
    let coords = chart.as_coord_spec().clone();
    // Every line inside the plot area (a zoomed y range leaves some outside it).
    let (xs, ys) = (
        coords.get_x_axis_pixel_range(),
        coords.get_y_axis_pixel_range(),
    );
    ctx.save();
    ctx.begin_path();
    ctx.rect(
        f64::from(xs.start.min(xs.end)),
        f64::from(ys.start.min(ys.end)),
        f64::from((xs.end - xs.start).abs()),
        f64::from((ys.end - ys.start).abs()),
    );
    ctx.clip();
    for s in series {
        if s.dashed {
            strokes::polylines(
                &ctx,
                [s.points.iter().map(|p| super::axes::pixel(&coords, p))],
                &Pen {
                    color: css(s.color),
                    width: f64::from(surface.upx(LINE_WIDTH)),
                    dash: Some((surface.px(6.0), surface.px(4.0))),
                },
            );
        } else {
            let style = s.color.stroke_width(surface.upx(LINE_WIDTH));
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style))
                .map_err(|e| e.to_string())?;
        }
    }
    ctx.restore();
    if !clipped.is_empty() {
        // A small triangle on the edge where a spike leaves the range.
        let a = area(surface);
        let h = surface.px(6.0);
        ctx.set_fill_style_str(&css(palette.spike));
        for &(t, side) in clipped {
            let (px, _) = super::axes::pixel(&coords, &(t, 0.0));
            let edge = if side > 0.0 { a.top } else { a.top + a.height };
            let tip = edge - side * h;
            ctx.begin_path();
            ctx.move_to(px - h * 0.6, tip);
            ctx.line_to(px + h * 0.6, tip);
            ctx.line_to(px, edge);
            ctx.close_path();
            ctx.fill();
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(PlotTransform {
        x: Span::new(window.t0, window.t1),
        y,
        area: area(surface),
    })
}

/// Draw the time cursor on the overlay canvas.
pub fn draw_cursor(
    overlay: &HtmlCanvasElement,
    surface: &Surface,
    transform: &PlotTransform,
    t: Option<f64>,
    palette: &Palette,
) {
    let Some(ctx) = super::canvas_size::clear_overlay(overlay, surface) else {
        return;
    };
    let Some(t) = t else { return };
    if t < transform.x.lo || t > transform.x.hi {
        return;
    }
    let (px, _) = transform.to_pixel(t, 0.0);
    let a = transform.area;
    ctx.set_stroke_style_str(&super::palette::css(palette.cursor));
    ctx.set_line_width(1.5);
    ctx.begin_path();
    ctx.move_to(px, a.top);
    ctx.line_to(px, a.top + a.height);
    ctx.stroke();
}

/// Draw the box of a Shift-drag zoom from `a` to `b` (CSS px) on the overlay, over the
/// cursor already drawn there.
pub fn draw_box(overlay: &HtmlCanvasElement, a: (f64, f64), b: (f64, f64), palette: &Palette) {
    // The overlay was cleared and scaled to CSS px by the cursor's draw.
    let Some(ctx) = super::canvas_size::context(overlay) else {
        return;
    };
    ctx.set_stroke_style_str(&super::palette::css(palette.cursor));
    ctx.set_line_width(1.0);
    ctx.stroke_rect(
        a.0.min(b.0),
        a.1.min(b.1),
        (a.0 - b.0).abs(),
        (a.1 - b.1).abs(),
    );
}

#[cfg(test)]
#[allow(clippy::expect_used)]
mod tests {
    use super::*;

    fn series(values: &[f64]) -> Vec<Series> {
        vec![Series {
            color: RGBColor(0, 0, 0),
            dashed: false,
            points: values
                .iter()
                .enumerate()
                .map(|(i, &v)| (i as f64, v))
                .collect(),
        }]
    }

    #[test]
    fn a_steady_fit_leaves_the_spikes_out_and_marks_each_once() {
        // 1000 samples within ±1 µm, a start spike of 98 µm over three samples, one of −40.
        let mut v: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.7).sin()).collect();
        v[1] = 98.0;
        v[2] = 97.0;
        v[3] = 60.0;
        v[120] = -40.0;
        let mut s = series(&v);
        let y = steady_range(&s).expect("spikes far above the rest");
        assert!(y.hi > 1.0 && y.lo < -1.0, "{y:?}");
        let marks = clamp_into(&mut s, y);
        assert_eq!(marks, vec![(1.0, 1.0), (120.0, -1.0)]);
        assert!(
            y.hi < 1.3 && -y.lo < 1.3,
            "1.25 × the 95th percentile: {y:?}"
        );
        assert!(s[0].points.iter().all(|p| p.1 >= y.lo && p.1 <= y.hi));
        // Without spikes, no steady fit: the full range is as good.
        let calm = series(&v[10..110]);
        assert!(v[10..110].iter().all(|x| x.abs() <= 1.0));
        assert_eq!(steady_range(&calm), None);
    }
}
