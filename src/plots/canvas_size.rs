//! Canvas sizing: the backing store is the CSS size × `devicePixelRatio`, so charts stay
//! sharp on high-density screens (plotters-canvas does not do this itself).

use std::cell::RefCell;
use std::rc::Rc;

use js_sys::{Array, Reflect};
use wasm_bindgen::prelude::*;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, ResizeObserver, ResizeObserverEntry};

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

/// Property of a canvas element holding its CSS content size `[w, h]` as its
/// `ResizeObserver` last reported it.
const SIZE_KEY: &str = "__xytuneCssSize";

thread_local! {
    /// Called when an observed canvas changes size (the app redraws its canvases).
    static ON_RESIZE: RefCell<Option<Rc<dyn Fn()>>> = const { RefCell::new(None) };
}

/// Call `f` whenever a canvas drawn through [`fit`] changes size.
pub fn on_resize(f: impl Fn() + 'static) {
    ON_RESIZE.with_borrow_mut(|slot| *slot = Some(Rc::new(f)));
}

/// The CSS size of `canvas`: from its `ResizeObserver` once that has reported, so that a
/// redraw does not force a synchronous layout of the page (reading `clientWidth` after
/// the DOM changed does); from `clientWidth`/`clientHeight` the first time, when the
/// observer is attached.
fn css_size(canvas: &HtmlCanvasElement) -> (f64, f64) {
    let key = JsValue::from_str(SIZE_KEY);
    if let Ok(v) = Reflect::get(canvas, &key) {
        if let Ok(a) = v.dyn_into::<Array>() {
            if let (Some(w), Some(h)) = (a.get(0).as_f64(), a.get(1).as_f64()) {
                return (w, h);
            }
        }
    }
    let size = (
        f64::from(canvas.client_width()),
        f64::from(canvas.client_height()),
    );
    let on_change = Closure::<dyn FnMut(Array)>::new(move |entries: Array| {
        for e in entries.iter() {
            let Ok(e) = e.dyn_into::<ResizeObserverEntry>() else {
                continue;
            };
            let r = e.content_rect();
            let now = Array::of2(&r.width().into(), &r.height().into());
            let target = e.target();
            let before = Reflect::get(&target, &JsValue::from_str(SIZE_KEY)).ok();
            let changed = before
                .and_then(|b| b.dyn_into::<Array>().ok())
                .is_none_or(|b| b.get(0) != now.get(0) || b.get(1) != now.get(1));
            let _ = Reflect::set(&target, &JsValue::from_str(SIZE_KEY), &now);
            if changed {
                if let Some(f) = ON_RESIZE.with_borrow(Clone::clone) {
                    f();
                }
            }
        }
    });
    if let Ok(observer) = ResizeObserver::new(on_change.as_ref().unchecked_ref()) {
        observer.observe(canvas);
        // Seed the size read now, so that the observer's first report is not a change.
        let _ = Reflect::set(canvas, &key, &Array::of2(&size.0.into(), &size.1.into()));
    }
    on_change.forget();
    size
}

/// Size `canvas`'s backing store to its CSS box × devicePixelRatio. `None` when the canvas
/// is not laid out (hidden, zero size).
pub fn fit(canvas: &HtmlCanvasElement) -> Option<Surface> {
    let (width, height) = css_size(canvas);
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
