//! Canvas sizing: the backing store is the CSS size × `devicePixelRatio`, so charts stay
//! sharp on high-density screens (plotters-canvas does not do this itself).

use wasm_bindgen::JsCast as _;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement};

/// The size a canvas is drawn at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// CSS width, px.
    pub width: f64,
    /// CSS height, px.
    pub height: f64,
    /// Device pixels per CSS pixel.
    pub dpr: f64,
}

impl Surface {
    /// CSS px → backing-store px.
    pub fn px(&self, css: f64) -> f64 {
        css * self.dpr
    }

    /// CSS px → backing-store px, rounded (plotters takes integers).
    pub fn ipx(&self, css: f64) -> i32 {
        (css * self.dpr).round() as i32
    }

    /// CSS px → backing-store px, rounded, for sizes (at least 1).
    pub fn upx(&self, css: f64) -> u32 {
        (css * self.dpr).round().max(1.0) as u32
    }
}

/// Size `canvas`'s backing store to its CSS box × devicePixelRatio. `None` when the canvas
/// is not laid out (hidden, zero size).
pub fn fit(canvas: &HtmlCanvasElement) -> Option<Surface> {
    let width = f64::from(canvas.client_width());
    let height = f64::from(canvas.client_height());
    if width < 2.0 || height < 2.0 {
        return None;
    }
    let dpr = web_sys::window()
        .map(|w| w.device_pixel_ratio())
        .filter(|d| d.is_finite() && *d > 0.0)
        .unwrap_or(1.0)
        .min(4.0);
    let (bw, bh) = ((width * dpr).round() as u32, (height * dpr).round() as u32);
    if canvas.width() != bw {
        canvas.set_width(bw);
    }
    if canvas.height() != bh {
        canvas.set_height(bh);
    }
    Some(Surface { width, height, dpr })
}

/// The 2-D context of `canvas`.
pub fn context(canvas: &HtmlCanvasElement) -> Option<CanvasRenderingContext2d> {
    canvas
        .get_context("2d")
        .ok()
        .flatten()
        .and_then(|c| c.dyn_into::<CanvasRenderingContext2d>().ok())
}

/// Match `overlay`'s backing store to `surface` and clear it; returns its context scaled
/// to CSS pixels.
pub fn clear_overlay(
    overlay: &HtmlCanvasElement,
    surface: &Surface,
) -> Option<CanvasRenderingContext2d> {
    let (bw, bh) = (
        (surface.width * surface.dpr).round() as u32,
        (surface.height * surface.dpr).round() as u32,
    );
    if overlay.width() != bw {
        overlay.set_width(bw);
    }
    if overlay.height() != bh {
        overlay.set_height(bh);
    }
    let ctx = context(overlay)?;
    let _ = ctx.set_transform(1.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    ctx.clear_rect(0.0, 0.0, f64::from(bw), f64::from(bh));
    let _ = ctx.scale(surface.dpr, surface.dpr);
    Some(ctx)
}

/// A pointer event's position in the canvas's CSS pixels (origin at its top-left corner).
pub fn pointer_in(ev: &web_sys::MouseEvent, el: &HtmlCanvasElement) -> (f64, f64) {
    let r = el.get_bounding_client_rect();
    (
        f64::from(ev.client_x()) - r.left(),
        f64::from(ev.client_y()) - r.top(),
    )
}
