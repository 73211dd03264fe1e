//! The contour plot: reference path, control polygon and points, and the actual path
//! coloured by tracking error. Data in the paper's centimetres ([`UNIT`]); equal scale on
//! both axes.

use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use web_sys::HtmlCanvasElement;
use xytune_core::nurbs::Nurbs;
use xytune_core::sim::Trace;

use super::axes::Axis;
use super::canvas_size::Surface;
use super::palette::{css, error_color, Palette};
use super::strokes::{self, Pen};
use super::transform::{fit_equal_aspect, Margins, PixelRect, PlotTransform, Span, View};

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
    /// Fixed view ranges ([`UNIT`]): the user's zoom, or the view frozen while a point is
    /// dragged (`None`: fit the contour).
    pub view: Option<View>,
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
pub fn fit_view(curve: &Nurbs, area: PixelRect) -> View {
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

/// Whether the segment `a`–`b` may cross `view` (its bounding box meets the view).
fn may_cross(view: &View, a: (f64, f64), b: (f64, f64)) -> bool {
    a.0.max(b.0) >= view.0.lo
        && a.0.min(b.0) <= view.0.hi
        && a.1.max(b.1) >= view.1.lo
        && a.1.min(b.1) <= view.1.hi
}

/// Whether `p` lies in `view` (edges included).
fn in_view(view: &View, p: (f64, f64)) -> bool {
    may_cross(view, p, p)
}

/// Samples per knot span of the reference before it is refined where it is in view.
const REFERENCE_COARSE: usize = 64;
/// Length of a drawn piece of the reference in view, backing-store px (about: a coarse
/// piece is divided in equal steps of the curve parameter).
const REFERENCE_PIECE: f64 = 2.0;

/// The reference contour in `view` as polylines in [`UNIT`], `per_unit` backing-store
/// pixels per unit: every knot span is sampled from its start to its end (so a corner at
/// a knot, as the heart and the star have, is a vertex and not cut off by a chord), then
/// each coarse piece that may be in view is refined into pieces of about
/// [`REFERENCE_PIECE`] px. A piece's arc stays within about its chord's length of the
/// chord, so the view is grown by that length for the test. The rest is left out.
pub fn reference_in(curve: &Nurbs, view: &View, per_unit: f64) -> Vec<Vec<(f64, f64)>> {
    let at = |u: f64| {
        let p = curve.point(u);
        (p.x * PER_METRE, p.y * PER_METRE)
    };
    let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for (a, b) in curve.spans() {
        let mut u0 = a;
        let mut p0 = at(a);
        for k in 1..=REFERENCE_COARSE {
            let u1 = if k == REFERENCE_COARSE {
                b
            } else {
                a + (b - a) * (k as f64 / REFERENCE_COARSE as f64)
            };
            let p1 = at(u1);
            let len = (p1.0 - p0.0).hypot(p1.1 - p0.1);
            let grown = (
                Span::new(view.0.lo - len, view.0.hi + len),
                Span::new(view.1.lo - len, view.1.hi + len),
            );
            if may_cross(&grown, p0, p1) {
                let n = (len * per_unit / REFERENCE_PIECE).ceil();
                let n = if n.is_finite() {
                    n.clamp(1.0, 4096.0) as usize
                } else {
                    1
                };
                if !open {
                    lines.push(vec![p0]);
                }
                if let Some(line) = lines.last_mut() {
                    for j in 1..=n {
                        line.push(if j == n {
                            p1
                        } else {
                            at(u0 + (u1 - u0) * (j as f64 / n as f64))
                        });
                    }
                }
                open = true;
            } else {
                open = false;
            }
            u0 = u1;
            p0 = p1;
        }
    }
    lines
}

/// Samples of `trace` between the drawn points: at most [`MAX_SEGMENTS`] over the samples
/// that lie in `view`, so that a zoomed-in view draws its part of the path in full detail.
fn step_in(trace: &Trace, k: f64, view: &View) -> usize {
    let visible = (0..trace.len())
        .filter(|&i| in_view(view, shown_point(trace, i, k)))
        .count();
    visible.div_ceil(MAX_SEGMENTS).max(1)
}

/// One drawn segment of a trace's path: samples `i..=j`, from `a` to `b` ([`UNIT`]);
/// `joined` when it continues the segment before it (none was left out between them).
#[derive(Debug, Clone, Copy)]
struct Segment {
    i: usize,
    j: usize,
    a: (f64, f64),
    b: (f64, f64),
    joined: bool,
}

/// The segments of the path of `trace` in `view`: every [`step_in`]-th sample and the
/// last, without the segments that lie wholly outside the view.
fn segments_in(trace: &Trace, k: f64, view: &View) -> Vec<Segment> {
    let n = trace.len();
    let step = step_in(trace, k, view);
    let mut out = Vec::new();
    let mut joined = false;
    let mut i = 0;
    while i + 1 < n {
        let j = (i + step).min(n - 1);
        let (a, b) = (shown_point(trace, i, k), shown_point(trace, j, k));
        if may_cross(view, a, b) {
            out.push(Segment { i, j, a, b, joined });
            joined = true;
        } else {
            joined = false;
        }
        i = j;
    }
    out
}

/// The path of `trace` in `view`, as polylines (see [`segments_in`]).
fn path_of(trace: &Trace, k: f64, view: &View) -> Vec<Vec<(f64, f64)>> {
    let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
    for s in segments_in(trace, k, view) {
        match lines.last_mut() {
            Some(line) if s.joined => line.push(s.b),
            _ => lines.push(vec![s.a, s.b]),
        }
    }
    lines
}

/// Colour levels of the error-coloured actual path.
pub const ERROR_LEVELS: usize = 32;

/// The actual path in `view` in at most [`MAX_SEGMENTS`] segments (see [`segments_in`]), each
/// given the colour level of the largest tracking error it covers (relative to
/// `error_max`, in [`ERROR_LEVELS`] levels, 0 the smallest), with consecutive segments of
/// one level joined into one polyline; segments wholly outside the view are left out.
/// [`draw`] strokes all polylines of a level as one path.
pub fn error_runs(t: &Trace, k: f64, error_max: f64, view: &View) -> Vec<(Vec<(f64, f64)>, usize)> {
    let emax = error_max.max(f64::MIN_POSITIVE);
    let top = (ERROR_LEVELS - 1) as f64;
    let mut runs: Vec<(Vec<(f64, f64)>, usize)> = Vec::new();
    for s in segments_in(t, k, view) {
        let e = (s.i..=s.j)
            .map(|m| t.ex[m].hypot(t.ey[m]))
            .fold(0.0, f64::max);
        let x = e / emax;
        let level = if x.is_finite() {
            (x.clamp(0.0, 1.0) * top).round() as usize
        } else {
            0
        };
        match runs.last_mut() {
            Some((points, l)) if s.joined && *l == level => points.push(s.b),
            _ => runs.push((vec![s.a, s.b], level)),
        }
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
    // A given view keeps one scale on both axes on this canvas too (it may have resized).
    let (xr, yr) = match scene.view {
        Some((x, y)) => fit_equal_aspect(x, y, plot_area),
        None => fit_view(scene.curve, plot_area),
    };
    let backend = CanvasBackend::with_canvas_object(canvas.clone())
        .ok_or_else(|| "canvas has no 2d context".to_string())?;
    let root = backend.into_drawing_area();
    root.fill(&pal.background).map_err(|e| e.to_string())?;
    let mut chart = super::axes::chart(&root, surface, MARGINS, xr.lo..xr.hi, yr.lo..yr.hi)?;
    let dec = super::timeseries::tick_decimals(xr.len());
    let fmt = move |v: f64| format!("{v:.dec$}");

    let ctx = super::canvas_size::context(canvas)
        .ok_or_else(|| "canvas has no 2d context".to_string())?;
    super::axes::draw(
        &ctx,
        chart.as_coord_spec(),
        Axis {
            labels: 7,
            format: &fmt,
            unit: UNIT,
        },
        Axis {
            labels: 7,
            format: &fmt,
            unit: "",
        },
        surface,
        pal,
    );
    // Everything from here on stays inside the plot area (a zoomed view cuts the path).
    let (cx, cy) = chart.plotting_area().get_pixel_range();
    ctx.save();
    ctx.begin_path();
    ctx.rect(
        f64::from(cx.start),
        f64::from(cy.start),
        f64::from(cx.end - cx.start),
        f64::from(cy.end - cy.start),
    );
    ctx.clip();
    // A new path: plotters' strokes add to the current one, which still holds the rect.
    ctx.begin_path();
    let drawn = draw_data(&mut chart, &ctx, surface, scene, (xr, yr));
    ctx.restore();
    drawn?;
    root.present().map_err(|e| e.to_string())?;
    Ok(PlotTransform {
        x: xr,
        y: yr,
        area: plot_area,
    })
}

/// The scene's paths and points on `chart` (already clipped to its plot area) in `view`.
fn draw_data(
    chart: &mut ChartContext<'_, CanvasBackend, super::axes::Coords>,
    ctx: &web_sys::CanvasRenderingContext2d,
    surface: &Surface,
    scene: &ContourScene<'_>,
    view: View,
) -> Result<(), String> {
    let pal = scene.palette;
    // The chart's own data → pixel mapping, so that these strokes sit on its axes.
    let coords = chart.as_coord_spec().clone();
    let px = |p: &(f64, f64)| super::axes::pixel(&coords, p);
    let poly = points_shown(scene.curve);
    strokes::polylines(
        ctx,
        [poly.iter().map(px)],
        &Pen {
            color: css(pal.polygon),
            width: f64::from(surface.upx(1.0)),
            dash: Some((surface.px(5.0), surface.px(4.0))),
        },
    );
    // Backing-store pixels per data unit (equal on both axes).
    let per_unit = surface.px(area(surface).width) / view.0.len();
    let reference = reference_in(scene.curve, &view, per_unit);
    // Straight on the canvas: plotters' elements clamp every point into the plot area,
    // which in a zoomed view would run the parts out of view along its edges.
    strokes::polylines(
        ctx,
        reference.iter().map(|line| line.iter().map(px)),
        &Pen {
            color: css(pal.reference),
            width: f64::from(surface.upx(5.0)),
            dash: None,
        },
    );

    let k = scene.exaggeration;
    for (trace, color) in [(scene.baseline, pal.baseline), (scene.log, pal.log)] {
        if let Some(t) = trace {
            strokes::polylines(
                ctx,
                path_of(t, k, &view).iter().map(|line| line.iter().map(px)),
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
        let runs = error_runs(t, k, scene.error_max, &view);
        // One stroke per colour level, the larger errors drawn over the smaller.
        let mut levels: [Vec<usize>; ERROR_LEVELS] = std::array::from_fn(|_| Vec::new());
        for (i, (_, level)) in runs.iter().enumerate() {
            levels[*level].push(i);
        }
        for (level, members) in levels.iter().enumerate() {
            strokes::polylines(
                ctx,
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
        // Only the points in view (plotters would draw the others on the view's edge).
        if !in_view(&view, p) {
            continue;
        }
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
    Ok(())
}

/// Draw the cursor markers (reference and actual position at the cursor time).
pub fn draw_cursor(
    overlay: &HtmlCanvasElement,
    surface: &Surface,
    transform: &PlotTransform,
    marks: Option<((f64, f64), (f64, f64))>,
    palette: &Palette,
) {
    let Some(ctx) = super::canvas_size::clear_overlay(overlay, surface) else {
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

    /// 5000 samples of an arc of radius 2.5 cm (1 mrad apart) with a smooth radial error
    /// of about 1 µm and one spike of 40 µm at sample 2500.
    fn arc_with_a_spike() -> Trace {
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
        t
    }

    #[test]
    fn error_runs_cover_the_path_once_and_join_equal_levels() {
        let t = arc_with_a_spike();
        let everything = (Span::new(-10.0, 10.0), Span::new(-10.0, 10.0));
        let runs = error_runs(&t, 1.0, 4e-5, &everything);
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

    #[test]
    fn a_zoomed_view_draws_its_part_of_the_path_in_full_detail() {
        let t = arc_with_a_spike();
        // About 0.4 cm of the arc around the spike (samples ~2420..2580).
        let (cx, cy) = shown_point(&t, 2500, 1.0);
        let view = (Span::new(cx - 0.2, cx + 0.2), Span::new(cy - 0.2, cy + 0.2));
        let runs = error_runs(&t, 1.0, 4e-5, &view);
        let drawn: Vec<(f64, f64)> = runs.iter().flat_map(|(p, _)| p.iter().copied()).collect();
        // Every sample in the view is a drawn point (step 1), and the spike is among them.
        for i in 0..t.len() {
            let p = shown_point(&t, i, 1.0);
            if in_view(&view, p) {
                assert!(drawn.contains(&p), "sample {i} in the view is drawn");
            }
        }
        let segments: usize = runs.iter().map(|(p, _)| p.len() - 1).sum();
        // 0.4 cm of arc is 160 samples, its diagonal 230: not the 4999 of the whole arc.
        assert!(
            segments < 300,
            "the rest of the arc is left out: {segments} segments"
        );
        assert!(
            runs.iter().any(|(_, l)| *l == ERROR_LEVELS - 1),
            "spike shown"
        );
        // Each drawn segment meets the view.
        for (p, _) in &runs {
            for w in p.windows(2) {
                assert!(may_cross(&view, w[0], w[1]));
            }
        }
        // The same for an overlay, as polylines; a view away from the path draws nothing.
        let lines = path_of(&t, 1.0, &view);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].len(), segments + 1);
        let away = (Span::new(50.0, 51.0), Span::new(50.0, 51.0));
        assert!(path_of(&t, 1.0, &away).is_empty());
        assert!(error_runs(&t, 1.0, 4e-5, &away).is_empty());
    }

    #[test]
    fn the_reference_keeps_its_corners_and_is_fine_where_zoomed_in() {
        use xytune_core::nurbs::ContourPreset;
        let heart = ContourPreset::Heart.curve();
        // The heart's double knot at u = 0.5 is a corner: a vertex of every drawing of it.
        let corner = heart.point(0.5);
        let corner = (corner.x * PER_METRE, corner.y * PER_METRE);
        let whole = (Span::new(-4.0, 4.0), Span::new(-4.0, 4.0));
        let lines = reference_in(&heart, &whole, 60.0);
        let points: Vec<(f64, f64)> = lines.iter().flatten().copied().collect();
        assert!(points.contains(&corner), "the corner is drawn");
        assert!(
            points.len() < 3000,
            "{} points for the whole heart",
            points.len()
        );
        // 100 µm around the corner at 400 px across: pieces of at most 2 px there.
        let view = (
            Span::new(corner.0 - 0.005, corner.0 + 0.005),
            Span::new(corner.1 - 0.005, corner.1 + 0.005),
        );
        let per_unit = 400.0 / 0.01;
        let lines = reference_in(&heart, &view, per_unit);
        assert!(lines.iter().flatten().any(|&p| p == corner));
        for line in &lines {
            for w in line.windows(2) {
                if in_view(&view, w[0]) || in_view(&view, w[1]) {
                    let d = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) * per_unit;
                    // Equal steps of the parameter, so about the piece length, not exactly.
                    assert!(d <= REFERENCE_PIECE * 1.1, "a {d:.2} px piece in view");
                }
            }
        }
        let n: usize = lines.iter().map(Vec::len).sum();
        // The coarse pieces that meet the view (here four, about 2000 px long) are refined.
        assert!(
            n < 20_000,
            "only the part near the view is refined: {n} points"
        );
    }
}
