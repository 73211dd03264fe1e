//! Many line segments in few canvas calls.
//!
//! plotters-canvas strokes every element on its own: per dash of a dashed series and per
//! element of a series it formats the colour as a string, hands it to JavaScript, builds
//! a path and strokes it. For the contour plot's error-coloured path (up to
//! [`super::contour::MAX_SEGMENTS`] pieces whose colour can change at every one) and its
//! dashed control polygon that was most of the plot's drawing time. Here a pen is set once
//! and any number of polylines go into one path and one stroke; dashes come from the
//! canvas's own `setLineDash`. Coordinates are backing-store pixels, as plotters'
//! `backend_coord` gives them, so these strokes sit exactly on the plotters-drawn axes.

use js_sys::Array;
use wasm_bindgen::JsValue;
use web_sys::CanvasRenderingContext2d;

/// How a stroke looks.
#[derive(Debug, Clone, PartialEq)]
pub struct Pen {
    /// CSS colour.
    pub color: String,
    /// Line width, backing-store px.
    pub width: f64,
    /// Dash and gap lengths, backing-store px (`None`: solid).
    pub dash: Option<(f64, f64)>,
}

/// Stroke `polylines` (each a sequence of backing-store pixel points; one with fewer than
/// two points draws nothing) as one path with `pen`. Leaves the context's dash solid.
pub fn polylines<P, L>(ctx: &CanvasRenderingContext2d, polylines: P, pen: &Pen)
where
    P: IntoIterator<Item = L>,
    L: IntoIterator<Item = (f64, f64)>,
{
    ctx.begin_path();
    let mut any = false;
    for line in polylines {
        let mut points = line.into_iter();
        let Some((x, y)) = points.next() else {
            continue;
        };
        ctx.move_to(x, y);
        for (x, y) in points {
            ctx.line_to(x, y);
            any = true;
        }
    }
    if !any {
        return;
    }
    ctx.set_stroke_style_str(&pen.color);
    ctx.set_line_width(pen.width);
    if let Some((on, off)) = pen.dash {
        let _ = ctx.set_line_dash(&Array::of2(&on.into(), &off.into()));
    }
    ctx.stroke();
    if pen.dash.is_some() {
        let _ = ctx.set_line_dash(&JsValue::from(Array::new()));
    }
}
