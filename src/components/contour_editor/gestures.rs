//! The contour editor's gestures: drag a point with mouse, pen or touch (pointer events),
//! double-click to add one, the wheel to zoom, drag the background to pan, two fingers to
//! pinch and pan together; and the keyboard. Edits go through the contour edit methods of
//! [`AppState`] (`crate::contour_edits`).

use leptos::prelude::*;

use super::drawing::Canvases;
use crate::contour_edits::{LIMIT, NUDGE};
use crate::plots::canvas_size::pointer_in;
use crate::plots::contour;
use crate::plots::transform::{
    fit_equal_aspect, midpoint, pan_view, pinch_view, zoom_view, PlotTransform, View, ViewLimits,
};
use crate::state::AppState;

/// Limits of the contour plot's zoom, in [`contour::UNIT`]: a side of 2 µm to 4 m, the
/// centre within 2 m of the origin.
pub const VIEW_LIMITS: ViewLimits = ViewLimits {
    min_side: 2e-6 * contour::PER_METRE,
    max_side: 4.0 * contour::PER_METRE,
    reach: 2.0 * LIMIT,
};

/// A pan of the view by dragging the background: where it started.
#[derive(Debug, Clone, Copy)]
struct Pan {
    /// The pointer that pans.
    id: i32,
    px: f64,
    py: f64,
    view: View,
    /// Data units per CSS pixel.
    scale: f64,
    moved: bool,
}

/// A two-finger pinch of the view: the fingers and the view when the second came down.
#[derive(Debug, Clone, Copy)]
struct Pinch {
    ids: [i32; 2],
    from: [(f64, f64); 2],
    view: View,
    /// Data units per CSS pixel.
    scale: f64,
    /// The data point under the fingers' midpoint.
    anchor: (f64, f64),
}

/// Where each finger on the canvas is now (pointer id, CSS pixels).
type Touches = Vec<(i32, (f64, f64))>;

/// The position of finger `id`, if it is down.
fn touch_at(touches: &Touches, id: i32) -> Option<(f64, f64)> {
    touches.iter().find(|t| t.0 == id).map(|t| t.1)
}

/// How far from the control polygon a double-click may be and still add a point, CSS px.
pub const POLYGON_REACH: f64 = 6.0;

/// Distance from `p` to the segment `a`–`b` (any units) and the fraction of the way from
/// `a` to `b` of the segment's point nearest to `p`.
pub fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        // The nearest point of the segment, not of its line: a projection onto the
        // segment, not a change of any value.
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy), t)
}

/// The state of the editor's gestures. `Copy`: it holds only handles.
#[derive(Debug, Clone, Copy)]
pub struct Gestures {
    st: AppState,
    canvases: Canvases,
    /// The pointer dragging a point, and the point.
    dragging: StoredValue<Option<(i32, usize)>>,
    panning: StoredValue<Option<Pan>>,
    touches: StoredValue<Touches>,
    pinching: StoredValue<Option<Pinch>>,
    /// Whether the mouse is over a point (the canvas shows a grab cursor).
    pub hover: RwSignal<bool>,
}

impl Gestures {
    /// No gesture on, for the editor drawn on `canvases`.
    pub fn new(st: AppState, canvases: Canvases) -> Self {
        Gestures {
            st,
            canvases,
            dragging: StoredValue::new(None),
            panning: StoredValue::new(None),
            touches: StoredValue::new(Touches::new()),
            pinching: StoredValue::new(None),
            hover: RwSignal::new(false),
        }
    }

    /// The control point within `radius` CSS px of `(px, py)`, if any.
    fn hit(&self, px: f64, py: f64, radius: f64) -> Option<usize> {
        let Gestures {
            st,
            canvases: Canvases { transform, .. },
            ..
        } = *self;
        let t = transform.get_value()?;
        st.curve
            .with_untracked(|c| t.hit(&contour::points_shown(c), px, py, radius))
    }

    /// The view as it is now: the last drawn transform, with the chosen view if that changed
    /// since (wheel events can come faster than redraws).
    fn current(&self) -> Option<PlotTransform> {
        let Gestures {
            st,
            canvases: Canvases { transform, .. },
            ..
        } = *self;
        let t = transform.get_value()?;
        Some(match st.view.contour_view.get_untracked() {
            Some((x, y)) => {
                let (x, y) = fit_equal_aspect(x, y, t.area);
                PlotTransform { x, y, area: t.area }
            }
            None => t,
        })
    }

    /// Zoom by `factor` about `about` (data; default the view's centre). Not while a point
    /// is dragged: its view is frozen so that the point stays under the pointer.
    pub fn zoom(&self, factor: f64, about: Option<(f64, f64)>) {
        let Gestures { st, dragging, .. } = *self;
        let Some(t) = self.current() else {
            return;
        };
        if dragging.get_value().is_some() {
            return;
        }
        let about = about.unwrap_or((t.x.mid(), t.y.mid()));
        st.view
            .contour_view
            .set(Some(zoom_view((t.x, t.y), factor, about, VIEW_LIMITS)));
    }

    /// The wheel zooms about the pointer.
    pub fn on_wheel(&self, ev: leptos::ev::WheelEvent) {
        let Gestures {
            canvases: Canvases { canvas, .. },
            ..
        } = *self;
        let (Some(el), Some(t)) = (canvas.get_untracked(), self.current()) else {
            return;
        };
        // Only vertical wheel movement zooms (a sideways scroll is left to the page).
        if ev.delta_y() == 0.0 || ev.delta_y().is_nan() {
            return;
        }
        ev.prevent_default();
        let (px, py) = pointer_in(&ev, &el);
        let factor = if ev.delta_y() > 0.0 { 1.25 } else { 0.8 };
        self.zoom(factor, Some(t.to_data(px, py)));
    }

    /// A pointer goes down: on a point it takes it (one step of the history until it is
    /// let go), on the background it pans; a second finger pinches.
    pub fn on_down(&self, ev: leptos::ev::PointerEvent) {
        let Gestures {
            st,
            canvases: Canvases {
                canvas, transform, ..
            },
            dragging,
            panning,
            touches,
            pinching,
            ..
        } = *self;
        let Some(el) = canvas.get_untracked() else {
            return;
        };
        if ev.button() != 0 {
            return;
        }
        let (px, py) = pointer_in(&ev, &el);
        if ev.pointer_type() == "touch" {
            touches.update_value(|t| {
                // The first finger of a gesture starts afresh (a finger whose lifting was
                // never reported is forgotten).
                if ev.is_primary() {
                    t.clear();
                }
                t.push((ev.pointer_id(), (px, py)));
            });
            let fingers = touches.get_value();
            // A second finger pinches the view (unless the first is dragging a point).
            if let ([a, b], None, Some(t)) = (&fingers[..], dragging.get_value(), self.current()) {
                ev.prevent_default();
                panning.set_value(None);
                let from = [a.1, b.1];
                let mid = midpoint(from);
                pinching.set_value(Some(Pinch {
                    ids: [a.0, b.0],
                    from,
                    view: (t.x, t.y),
                    scale: t.x_per_pixel(),
                    anchor: t.to_data(mid.0, mid.1),
                }));
                let _ = el.set_pointer_capture(ev.pointer_id());
                return;
            }
            if fingers.len() > 1 {
                return;
            }
        }
        // One drag or pan at a time (a pen while a mouse drags, say).
        if dragging.get_value().is_some() || panning.get_value().is_some() {
            return;
        }
        let radius = if ev.pointer_type() == "mouse" {
            10.0
        } else {
            22.0
        };
        if let Some(i) = self.hit(px, py, radius) {
            ev.prevent_default();
            let _ = el.focus();
            st.view.selected_point.set(Some(i));
            dragging.set_value(Some((ev.pointer_id(), i)));
            // The whole drag is one step of the history.
            st.begin_gesture();
            if let Some(t) = transform.get_value() {
                st.view.frozen_view.set(Some((t.x, t.y)));
            }
            let _ = el.set_pointer_capture(ev.pointer_id());
        } else if let Some(t) = self.current() {
            // The background: a drag pans the view.
            panning.set_value(Some(Pan {
                id: ev.pointer_id(),
                px,
                py,
                view: (t.x, t.y),
                scale: t.x_per_pixel(),
                moved: false,
            }));
            let _ = el.set_pointer_capture(ev.pointer_id());
        }
    }

    /// A pointer moves: the pinch, pan or dragged point follows; a mouse over a point
    /// shows the grab cursor.
    pub fn on_move(&self, ev: leptos::ev::PointerEvent) {
        let Gestures {
            st,
            canvases: Canvases {
                canvas, transform, ..
            },
            dragging,
            panning,
            touches,
            pinching,
            hover,
            ..
        } = *self;
        let Some(el) = canvas.get_untracked() else {
            return;
        };
        let (px, py) = pointer_in(&ev, &el);
        if ev.pointer_type() == "touch" {
            let id = ev.pointer_id();
            touches.update_value(|t| {
                t.iter_mut()
                    .filter(|t| t.0 == id)
                    .for_each(|t| t.1 = (px, py))
            });
        }
        if let Some(p) = pinching.get_value() {
            let fingers = touches.get_value();
            if let (Some(a), Some(b)) = (touch_at(&fingers, p.ids[0]), touch_at(&fingers, p.ids[1]))
            {
                let v = pinch_view(p.view, p.scale, p.anchor, p.from, [a, b], VIEW_LIMITS);
                st.view.contour_view.set(Some(v));
            }
            return;
        }
        if let Some(p) = panning.get_value().filter(|p| p.id == ev.pointer_id()) {
            let (dx, dy) = (px - p.px, py - p.py);
            if p.moved || dx.hypot(dy) > 3.0 {
                panning.set_value(Some(Pan { moved: true, ..p }));
                let v = pan_view(p.view, -dx * p.scale, dy * p.scale, VIEW_LIMITS);
                st.view.contour_view.set(Some(v));
            }
            return;
        }
        match dragging.get_value() {
            Some((id, i)) => {
                // Only the pointer that took the point moves it.
                if id != ev.pointer_id() {
                    return;
                }
                if let Some(t) = transform.get_value() {
                    let (x, y) = t.to_data(px, py);
                    st.move_point(i, x, y);
                }
            }
            None => {
                if ev.pointer_type() == "mouse" {
                    let over = self.hit(px, py, 10.0).is_some();
                    if hover.get_untracked() != over {
                        hover.set(over);
                    }
                }
            }
        }
    }

    /// A pointer is lifted or cancelled: its pinch, pan or drag ends.
    pub fn on_up(&self, ev: leptos::ev::PointerEvent) {
        let Gestures {
            st,
            canvases: Canvases { canvas, .. },
            dragging,
            panning,
            touches,
            pinching,
            ..
        } = *self;
        let id = ev.pointer_id();
        touches.update_value(|t| t.retain(|t| t.0 != id));
        // Lifting either finger ends a pinch; the other does nothing until it is lifted.
        if pinching.get_value().is_some_and(|p| p.ids.contains(&id)) {
            pinching.set_value(None);
            if let Some(el) = canvas.get_untracked() {
                let _ = el.release_pointer_capture(id);
            }
        }
        if panning.get_value().is_some_and(|p| p.id == id) {
            panning.set_value(None);
            if let Some(el) = canvas.get_untracked() {
                let _ = el.release_pointer_capture(id);
            }
        }
        if dragging.get_value().is_some_and(|(d, _)| d == id) {
            dragging.set_value(None);
            st.view.frozen_view.set(None);
            st.end_gesture();
            if let Some(el) = canvas.get_untracked() {
                let _ = el.release_pointer_capture(id);
            }
        }
    }

    /// A double-click near the control polygon adds a point there.
    pub fn on_dblclick(&self, ev: leptos::ev::MouseEvent) {
        let Gestures {
            st,
            canvases: Canvases {
                canvas, transform, ..
            },
            ..
        } = *self;
        let (Some(el), Some(t)) = (canvas.get_untracked(), transform.get_value()) else {
            return;
        };
        let (px, py) = pointer_in(&ev, &el);
        if self.hit(px, py, 10.0).is_some() {
            return;
        }
        let pts = st.curve.with_untracked(contour::points_shown);
        let best = pts
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let a = t.to_pixel(w[0].0, w[0].1);
                let b = t.to_pixel(w[1].0, w[1].1);
                (i, segment_distance((px, py), a, b))
            })
            .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0));
        match best {
            // The fraction along the edge on screen is the fraction in the plane: the view
            // maps the plane affinely.
            Some((i, (d, fraction))) if d <= POLYGON_REACH => {
                st.insert_point_on_edge(i, fraction);
            }
            _ => st.say(format!(
                "Double-click on the control polygon (within {POLYGON_REACH} px of its dashed lines) to add a point there."
            )),
        }
    }

    /// The keyboard selects, moves, adds and removes points, and zooms.
    pub fn on_key(&self, ev: leptos::ev::KeyboardEvent) {
        let Gestures { st, .. } = *self;
        let n = st.curve.with_untracked(|c| c.points().len());
        if n == 0 {
            return;
        }
        let sel = st.view.selected_point.get_untracked();
        // Shift ×10, Alt ÷10.
        let step = if ev.shift_key() {
            NUDGE * 10.0
        } else if ev.alt_key() {
            NUDGE / 10.0
        } else {
            NUDGE
        };
        let handled = match ev.key().as_str() {
            "]" | "PageDown" | "n" => {
                st.view
                    .selected_point
                    .set(Some(sel.map(|i| (i + 1) % n).unwrap_or(0)));
                true
            }
            "[" | "PageUp" | "p" => {
                st.view
                    .selected_point
                    .set(Some(sel.map(|i| (i + n - 1) % n).unwrap_or(n - 1)));
                true
            }
            "Escape" => {
                st.view.selected_point.set(None);
                true
            }
            // Not with Ctrl or Meta: Ctrl+0 and the like are the browser's.
            "i" | "o" | "0" if ev.ctrl_key() || ev.meta_key() => false,
            "i" => {
                self.zoom(0.5, None);
                true
            }
            "o" => {
                self.zoom(2.0, None);
                true
            }
            "0" => {
                st.view.contour_view.set(None);
                true
            }
            k @ ("ArrowLeft" | "ArrowRight" | "ArrowUp" | "ArrowDown") => match sel {
                Some(i) => {
                    let (dx, dy) = match k {
                        "ArrowLeft" => (-step, 0.0),
                        "ArrowRight" => (step, 0.0),
                        "ArrowUp" => (0.0, step),
                        _ => (0.0, -step),
                    };
                    if let Some(&(x, y)) = st.curve.with_untracked(contour::points_shown).get(i) {
                        st.move_point(i, x + dx, y + dy);
                    }
                    true
                }
                None => false,
            },
            "Delete" | "Backspace" => {
                if let Some(i) = sel {
                    st.remove_point(i);
                }
                sel.is_some()
            }
            "Insert" | "+" => {
                if let Some(i) = sel {
                    st.insert_point_after(i.min(n.saturating_sub(2)));
                }
                sel.is_some()
            }
            _ => false,
        };
        if handled {
            ev.prevent_default();
        }
    }
}
