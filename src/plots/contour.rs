//! The contour plot: reference path, control polygon and points, and the actual path
//! coloured by tracking error. Data in the paper's centimetres ([`UNIT`]); equal scale on
//! both axes.

use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use web_sys::HtmlCanvasElement;
use xytune_core::nurbs::Nurbs;
use xytune_core::sim::Trace;

use super::axes::Axis;
use super::palette::{css, error_color, Palette};
use super::strokes::{self, Pen};
use super::surface::Surface;
use super::transform::{fit_equal_aspect, Margins, PixelRect, PlotTransform, Span};

/// Margins of the contour plot, CSS px.
pub const MARGINS: Margins = Margins {
    left: 52.0,
    right: 14.0,
    top: 12.0,
    bottom: 30.0,
};

/// Most segments drawn for the actual path.
pub const MAX_SEGMENTS: usize = 1500;

/// What the contour plot shows.
#[derive(Debug, Clone, Copy)]
pub struct ContourScene<'a> {
    /// The reference contour (m).
    pub curve: &'a Nurbs,
    /// The run whose actual path is drawn.
    pub trace: Option<&'a Trace>,
    /// Colour-scale top: the largest tracking error, m.
    pub error_max: f64,
    /// A pinned baseline's path.
    pub baseline: Option<&'a Trace>,
    /// An imported log's path.
    pub log: Option<&'a Trace>,
    /// Tracking-error magnification of the drawn paths.
    pub exaggeration: f64,
    /// Highlighted control point.
    pub selected: Option<usize>,
    /// Fixed view ranges ([`UNIT`]), e.g. while dragging.
    pub view: Option<(Span, Span)>,
    /// Colours.
    pub palette: &'a Palette,
}

/// The plot area on `surface`.
pub fn area(surface: &Surface) -> PixelRect {
    MARGINS.area(surface.width, surface.height)
}

/// Unit of the contour's coordinates on screen (the paper's figures are in cm).
pub const UNIT: &str = "cm";
/// Screen units per metre.
pub const PER_METRE: f64 = 1e2;

/// Control points in [`UNIT`].
pub fn points_shown(curve: &Nurbs) -> Vec<(f64, f64)> {
    curve
        .points()
        .iter()
        .map(|p| (p.x * PER_METRE, p.y * PER_METRE))
        .collect()
}

/// View ranges ([`UNIT`]) showing the whole curve and its control polygon with equal scale.
pub fn fit_view(curve: &Nurbs, area: PixelRect) -> (Span, Span) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let samples = curve.sample(200);
    for p in samples.iter().chain(curve.points()) {
        x0 = x0.min(p.x * PER_METRE);
        x1 = x1.max(p.x * PER_METRE);
        y0 = y0.min(p.y * PER_METRE);
        y1 = y1.max(p.y * PER_METRE);
    }
    if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
        return (Span::new(-30.0, 30.0), Span::new(-30.0, 30.0));
    }
    let size = (x1 - x0).max(y1 - y0).max(1.0);
    let x = Span::new(x0, x1).padded(0.1 * size / (x1 - x0).max(1e-9), 0.1 * size);
    let y = Span::new(y0, y1).padded(0.1 * size / (y1 - y0).max(1e-9), 0.1 * size);
    fit_equal_aspect(x, y, area)
}

/// Index labels of control points; points that coincide share one label ("0,6") on the
/// first of them (closed contours repeat their first point).
pub fn point_labels(points: &[(f64, f64)]) -> Vec<Option<String>> {
    let mut labels: Vec<Option<String>> = vec![None; points.len()];
    let mut owner: Vec<usize> = (0..points.len()).collect();
    for i in 0..points.len() {
        if let Some(j) = (0..i).find(|&j| {
            owner[j] == j
                && (points[j].0 - points[i].0).abs() < 1e-6
                && (points[j].1 - points[i].1).abs() < 1e-6
        }) {
            owner[i] = j;
        }
    }
    for (i, &o) in owner.iter().enumerate() {
        labels[o] = Some(match labels[o].take() {
            Some(l) => format!("{l},{i}"),
            None => i.to_string(),
        });
    }
    labels
}

/// Point `i` of `trace` in [`UNIT`], with the tracking error magnified `k` times.
pub fn shown_point(trace: &Trace, i: usize, k: f64) -> (f64, f64) {
    (
        (trace.xd[i] + k * (trace.x[i] - trace.xd[i])) * PER_METRE,
        (trace.yd[i] + k * (trace.y[i] - trace.yd[i])) * PER_METRE,
    )
}

fn path_of(trace: &Trace, k: f64) -> Vec<(f64, f64)> {
    let n = trace.len();
    let step = n.div_ceil(MAX_SEGMENTS).max(1);
    let mut v: Vec<(f64, f64)> = (0..n)
        .step_by(step)
        .map(|i| shown_point(trace, i, k))
        .collect();
    if n > 0 && !(n - 1).is_multiple_of(step) {
        v.push(shown_point(trace, n - 1, k));
    }
    v
}

/// Colour levels of the error-coloured actual path.
pub const ERROR_LEVELS: usize = 32;

/// The actual path in at most [`MAX_SEGMENTS`] segments, each given the colour level of
/// the largest tracking error it covers (relative to `error_max`, in [`ERROR_LEVELS`]
/// levels, 0 the smallest), with consecutive segments of one level joined into one
/// polyline. [`draw`] strokes all polylines of a level as one path.
pub fn error_runs(t: &Trace, k: f64, error_max: f64) -> Vec<(Vec<(f64, f64)>, usize)> {
    let n = t.len();
    let step = n.div_ceil(MAX_SEGMENTS).max(1);
    let emax = error_max.max(f64::MIN_POSITIVE);
    let top = (ERROR_LEVELS - 1) as f64;
    let mut runs: Vec<(Vec<(f64, f64)>, usize)> = Vec::new();
    let mut i = 0;
    while i + 1 < n {
        let j = (i + step).min(n - 1);
        let e = (i..=j).map(|m| t.ex[m].hypot(t.ey[m])).fold(0.0, f64::max);
        let x = e / emax;
        let level = if x.is_finite() {
            (x.clamp(0.0, 1.0) * top).round() as usize
        } else {
            0
        };
        match runs.last_mut() {
            Some((points, l)) if *l == level => points.push(shown_point(t, j, k)),
            _ => runs.push((vec![shown_point(t, i, k), shown_point(t, j, k)], level)),
        }
        i = j;
    }
    runs
}

/// The colour of error level `level` of [`error_runs`].
pub fn level_color(level: usize) -> RGBColor {
    error_color(level as f64 / (ERROR_LEVELS - 1) as f64)
}

/// Draw the scene; returns the transform used (CSS px ↔ [`UNIT`]).
pub fn draw(
    canvas: &HtmlCanvasElement,
    surface: &Surface,
    scene: &ContourScene<'_>,
) -> Result<PlotTransform, String> {
    let pal = scene.palette;
    let plot_area = area(surface);
    let (xr, yr) = scene
        .view
        .unwrap_or_else(|| fit_view(scene.curve, plot_area));
    let backend = CanvasBackend::with_canvas_object(canvas.clone())
        .ok_or_else(|| "canvas has no 2d context".to_string())?;
    let root = backend.into_drawing_area();
    root.fill(&pal.background).map_err(|e| e.to_string())?;
    let mut chart = super::axes::chart(&root, surface, MARGINS, xr.lo..xr.hi, yr.lo..yr.hi)?;
    let dec = super::timeseries::tick_decimals(xr.len());
    let fmt = move |v: f64| format!("{v:.dec$}");

    let ctx =
        super::surface::context(canvas).ok_or_else(|| "canvas has no 2d context".to_string())?;
    super::axes::draw(
        &ctx,
        chart.as_coord_spec(),
        Axis {
            labels: 7,
            format: &fmt,
        },
        Axis {
            labels: 7,
            format: &fmt,
        },
        surface,
        pal,
    );
    // The chart's own data → pixel mapping, so that these strokes sit on its axes.
    let coords = chart.as_coord_spec().clone();
    let px = |p: &(f64, f64)| super::axes::pixel(&coords, p);
    let poly = points_shown(scene.curve);
    strokes::polylines(
        &ctx,
        [poly.iter().map(px)],
        &Pen {
            color: css(pal.polygon),
            width: f64::from(surface.upx(1.0)),
            dash: Some((surface.px(5.0), surface.px(4.0))),
        },
    );
    let reference: Vec<(f64, f64)> = scene
        .curve
        .sample(600)
        .iter()
        .map(|p| (p.x * PER_METRE, p.y * PER_METRE))
        .collect();
    chart
        .draw_series(LineSeries::new(
            reference,
            pal.reference.stroke_width(surface.upx(5.0)),
        ))
        .map_err(|e| e.to_string())?;

    let k = scene.exaggeration;
    for (trace, color) in [(scene.baseline, pal.baseline), (scene.log, pal.log)] {
        if let Some(t) = trace {
            strokes::polylines(
                &ctx,
                [path_of(t, k).iter().map(px)],
                &Pen {
                    color: css(color),
                    width: f64::from(surface.upx(1.5)),
                    dash: Some((surface.px(6.0), surface.px(3.0))),
                },
            );
        }
    }

    if let Some(t) = scene.trace {
        let width = f64::from(surface.upx(2.5));
        let runs = error_runs(t, k, scene.error_max);
        // One stroke per colour level, the larger errors drawn over the smaller.
        let mut levels: [Vec<usize>; ERROR_LEVELS] = std::array::from_fn(|_| Vec::new());
        for (i, (_, level)) in runs.iter().enumerate() {
            levels[*level].push(i);
        }
        for (level, members) in levels.iter().enumerate() {
            strokes::polylines(
                &ctx,
                members.iter().map(|&i| runs[i].0.iter().map(px)),
                &Pen {
                    color: css(level_color(level)),
                    width,
                    dash: None,
                },
            );
        }
    }

    let r = surface.ipx(4.5);
    let rs = surface.ipx(7.0);
    let label_font = ("sans-serif", surface.px(10.0))
        .into_font()
        .color(&pal.text);
    let labels = point_labels(&poly);
    for (i, &p) in poly.iter().enumerate() {
        let sel = scene.selected == Some(i);
        let (radius, fill) = if sel {
            (rs, pal.selected)
        } else {
            (r, pal.point)
        };
        chart
            .draw_series(std::iter::once(Circle::new(p, radius, fill.filled())))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(std::iter::once(Circle::new(
                p,
                radius,
                pal.background.stroke_width(surface.upx(1.5)),
            )))
            .map_err(|e| e.to_string())?;
        if let Some(Some(label)) = labels.get(i) {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(p)
                        + Text::new(
                            label.clone(),
                            (surface.ipx(7.0), -surface.ipx(16.0)),
                            label_font.clone(),
                        ),
                ))
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(PlotTransform {
        x: xr,
        y: yr,
        area: plot_area,
    })
}

/// Draw the cursor markers (reference and actual position at the cursor time).
pub fn draw_cursor(
    overlay: &HtmlCanvasElement,
    surface: &Surface,
    transform: &PlotTransform,
    marks: Option<((f64, f64), (f64, f64))>,
    palette: &Palette,
) {
    let Some(ctx) = super::surface::clear_overlay(overlay, surface) else {
        return;
    };
    let Some((reference, actual)) = marks else {
        return;
    };
    ctx.set_line_width(2.0);
    ctx.set_stroke_style_str(&super::palette::css(palette.cursor));
    for (p, radius) in [(reference, 9.0), (actual, 4.0)] {
        let (px, py) = transform.to_pixel(p.0, p.1);
        ctx.begin_path();
        let _ = ctx.arc(px, py, radius, 0.0, std::f64::consts::TAU);
        ctx.stroke();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coincident_points_share_a_label() {
        let l = point_labels(&[(0.0, 0.0), (1.0, 0.0), (0.0, 0.0)]);
        assert_eq!(l, vec![Some("0,2".into()), Some("1".into()), None]);
    }

    #[test]
    fn error_runs_cover_the_path_once_and_join_equal_levels() {
        let mut t = Trace::default();
        for i in 0..5000 {
            let th = i as f64 * 1e-3;
            // A smooth error with one spike: a few runs, not thousands of segments.
            let e = if i == 2500 {
                4e-5
            } else {
                1e-6 * (1.0 + th.sin())
            };
            t.t.push(th);
            t.xd.push(0.025 * th.cos());
            t.yd.push(0.025 * th.sin());
            t.x.push(0.025 * th.cos() + e);
            t.y.push(0.025 * th.sin());
            t.ex.push(e);
            t.ey.push(0.0);
        }
        let runs = error_runs(&t, 1.0, 4e-5);
        assert!(runs.len() < 40, "{} runs", runs.len());
        // Consecutive runs share their end point, and together they span the whole path.
        for w in runs.windows(2) {
            assert_eq!(w[0].0.last(), w[1].0.first());
            assert_ne!(w[0].1, w[1].1, "equal levels are joined");
        }
        assert_eq!(runs[0].0[0], shown_point(&t, 0, 1.0));
        assert_eq!(
            runs.last().and_then(|r| r.0.last()).copied(),
            Some(shown_point(&t, 4999, 1.0))
        );
        // The spike's segment has the top colour.
        assert!(runs.iter().any(|(_, l)| *l == ERROR_LEVELS - 1));
        assert_eq!(level_color(ERROR_LEVELS - 1), error_color(1.0));
        let segments: usize = runs.iter().map(|(p, _)| p.len() - 1).sum();
        assert_eq!(
            segments,
            4999usize.div_ceil(5000usize.div_ceil(MAX_SEGMENTS))
        );
    }
}
