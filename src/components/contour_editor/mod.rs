//! The contour editor: the reference path, its control polygon and points on a canvas;
//! drag points with mouse, pen or touch (pointer events), double-click to add a point, the
//! keyboard to select, move, add and remove; the actual path coloured by tracking error.
//! Wheel, buttons or keys zoom (down to a few µm across, to see the path's error at the
//! scale it has), dragging the background pans, and two fingers pinch and pan together.

use leptos::html;
use leptos::prelude::*;
use xytune_core::Vec2;

use crate::components::point_editor::PointEditor;
use crate::components::time_law::TimeLawEditor;
use crate::fields::format_sig;
use crate::plots::canvas_size::pointer_in;
use crate::plots::canvas_size::{self, Surface};
use crate::plots::contour::{self, ContourScene};
use crate::plots::palette::{error_gradient_css, error_scale, Palette};
use crate::plots::transform::{
    fit_equal_aspect, midpoint, pan_view, pinch_view, zoom_view, PlotTransform, View, ViewLimits,
};
use crate::state::AppState;

/// One nudge of a point (arrow key, nudge button): 0.5 mm, in [`contour::UNIT`].
pub const NUDGE: f64 = 5e-4 * contour::PER_METRE;

/// Largest coordinate a point can be dragged to, in [`contour::UNIT`] (1 m).
pub const LIMIT: f64 = contour::PER_METRE;

/// Limits of the contour plot's zoom, in [`contour::UNIT`]: a side of 2 µm to 4 m, the
/// centre within 2 m of the origin.
pub const VIEW_LIMITS: ViewLimits = ViewLimits {
    min_side: 2e-6 * contour::PER_METRE,
    max_side: 4.0 * contour::PER_METRE,
    reach: 2.0 * LIMIT,
};

/// The width of a view as shown: µm below 1 mm, else cm.
pub fn view_width(view: &View) -> String {
    let cm = view.0.len();
    if cm < 0.1 {
        format!("{} µm wide", format_sig(cm * 1e4, 3))
    } else {
        format!("{} {} wide", format_sig(cm, 3), contour::UNIT)
    }
}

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

/// Distance from `p` to the segment `a`–`b` (any units).
pub fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

/// Move point `i` of the scenario's contour to `(x, y)` in [`contour::UNIT`].
pub fn move_point(st: AppState, i: usize, x: f64, y: f64) -> bool {
    let (x, y) = (
        x.clamp(-LIMIT, LIMIT) / contour::PER_METRE,
        y.clamp(-LIMIT, LIMIT) / contour::PER_METRE,
    );
    st.edit_curve(|c| c.with_point_moved(i, Vec2::new(x, y)))
}

/// Insert a point after `i` (midway to the next); it becomes the selection.
pub fn insert_after(st: AppState, i: usize) -> bool {
    let ok = st.edit_curve(|c| c.with_point_inserted(i));
    if ok {
        st.view.selected_point.set(Some(i + 1));
    }
    ok
}

/// Remove point `i`; the selection moves to its predecessor.
pub fn remove_point(st: AppState, i: usize) -> bool {
    let ok = st.edit_curve(|c| c.with_point_removed(i));
    if ok {
        st.view.selected_point.set(Some(i.saturating_sub(1)));
    }
    ok
}

/// The contour card.
#[component]
pub fn ContourEditor() -> impl IntoView {
    let st = expect_context::<AppState>();
    let canvas = NodeRef::<html::Canvas>::new();
    let overlay = NodeRef::<html::Canvas>::new();
    let transform = StoredValue::new(None::<PlotTransform>);
    let surf = StoredValue::new(None::<Surface>);
    // The pointer dragging a point, and the point.
    let dragging = StoredValue::new(None::<(i32, usize)>);
    let panning = StoredValue::new(None::<Pan>);
    let touches = StoredValue::new(Touches::new());
    let pinching = StoredValue::new(None::<Pinch>);
    let hover = RwSignal::new(false);

    let scale = Memo::new(move |_| {
        st.run.with(|r| match r {
            Ok(run) => Some(error_scale(
                run.trace
                    .ex
                    .iter()
                    .zip(&run.trace.ey)
                    .map(|(x, y)| x.hypot(*y)),
                0.98,
            )),
            Err(_) => None,
        })
    });
    let draw_overlay = move || {
        let (Some(el), Some(s), Some(t)) = (
            overlay.get_untracked(),
            surf.get_value(),
            transform.get_value(),
        ) else {
            return;
        };
        let pal = Palette::of(st.theme.current.get_untracked());
        let k = st.view.exaggeration.get_untracked();
        let marks = st.view.cursor.get_untracked().and_then(|c| {
            st.run.with_untracked(|r| {
                let run = r.as_ref().ok()?;
                let tr = &run.trace;
                if tr.is_empty() {
                    return None;
                }
                let i =
                    tr.t.partition_point(|&x| x <= c)
                        .saturating_sub(1)
                        .min(tr.len() - 1);
                Some((
                    (tr.xd[i] * contour::PER_METRE, tr.yd[i] * contour::PER_METRE),
                    contour::shown_point(tr, i, k),
                ))
            })
        });
        contour::draw_cursor(&el, &s, &t, marks, &pal);
    };

    Effect::new(move |_| {
        let Some(el) = canvas.get() else { return };
        st.view.layout_tick.track();
        let pal = Palette::of(st.theme.current.get());
        let Some(s) = canvas_size::fit(&el) else {
            return;
        };
        let run = st.run.get();
        let baseline = st.overlays.baseline.get();
        let log = st.overlays.imported.get();
        let selected = st.view.selected_point.get();
        let view = st.view.frozen_view.get().or(st.view.contour_view.get());
        let k = st.view.exaggeration.get();
        st.curve.with(|curve| {
            let trace = run.as_ref().ok().map(|r| &r.trace);
            let error_max = scale.get().unwrap_or(1e-9);
            let scene = ContourScene {
                curve,
                trace,
                error_max,
                baseline: baseline.as_deref().map(|b| &b.trace),
                log: log.as_deref().map(|l| &l.trace),
                exaggeration: k,
                selected,
                view,
                palette: &pal,
            };
            match contour::draw(&el, &s, &scene) {
                Ok(t) => {
                    let handles: Vec<String> = contour::points_shown(curve)
                        .iter()
                        .map(|&(x, y)| {
                            let (px, py) = t.to_pixel(x, y);
                            format!("{px:.1},{py:.1}")
                        })
                        .collect();
                    let _ = el.set_attribute("data-handles", &handles.join(";"));
                    // The view drawn (cm), for tests and scripts.
                    let _ = el.set_attribute(
                        "data-view",
                        &format!("{},{},{},{}", t.x.lo, t.x.hi, t.y.lo, t.y.hi),
                    );
                    transform.set_value(Some(t));
                    surf.set_value(Some(s));
                }
                Err(e) => leptos::logging::error!("contour plot failed: {e}"),
            }
        });
        draw_overlay();
        st.timer.mark_drawn();
    });
    Effect::new(move |_| {
        st.view.cursor.track();
        draw_overlay();
    });

    let hit = move |px: f64, py: f64, radius: f64| -> Option<usize> {
        let t = transform.get_value()?;
        st.curve
            .with_untracked(|c| t.hit(&contour::points_shown(c), px, py, radius))
    };
    // The view as it is now: the last drawn transform, with the chosen view if that changed
    // since (wheel events can come faster than redraws).
    let current = move || -> Option<PlotTransform> {
        let t = transform.get_value()?;
        Some(match st.view.contour_view.get_untracked() {
            Some((x, y)) => {
                let (x, y) = fit_equal_aspect(x, y, t.area);
                PlotTransform { x, y, area: t.area }
            }
            None => t,
        })
    };
    // Zoom by `factor` about `about` (data; default the view's centre). Not while a point
    // is dragged: its view is frozen so that the point stays under the pointer.
    let zoom = move |factor: f64, about: Option<(f64, f64)>| {
        let Some(t) = current() else {
            return;
        };
        if dragging.get_value().is_some() {
            return;
        }
        let about = about.unwrap_or((t.x.mid(), t.y.mid()));
        st.view
            .contour_view
            .set(Some(zoom_view((t.x, t.y), factor, about, VIEW_LIMITS)));
    };
    let on_wheel = move |ev: leptos::ev::WheelEvent| {
        let (Some(el), Some(t)) = (canvas.get_untracked(), current()) else {
            return;
        };
        // Only vertical wheel movement zooms (a sideways scroll is left to the page).
        if ev.delta_y() == 0.0 || ev.delta_y().is_nan() {
            return;
        }
        ev.prevent_default();
        let (px, py) = pointer_in(&ev, &el);
        let factor = if ev.delta_y() > 0.0 { 1.25 } else { 0.8 };
        zoom(factor, Some(t.to_data(px, py)));
    };
    let on_down = move |ev: leptos::ev::PointerEvent| {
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
            if let ([a, b], None, Some(t)) = (&fingers[..], dragging.get_value(), current()) {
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
        if let Some(i) = hit(px, py, radius) {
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
        } else if let Some(t) = current() {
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
    };
    let on_move = move |ev: leptos::ev::PointerEvent| {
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
                    move_point(st, i, x, y);
                }
            }
            None => {
                if ev.pointer_type() == "mouse" {
                    let over = hit(px, py, 10.0).is_some();
                    if hover.get_untracked() != over {
                        hover.set(over);
                    }
                }
            }
        }
    };
    let on_up = move |ev: leptos::ev::PointerEvent| {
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
    };
    let on_dblclick = move |ev: leptos::ev::MouseEvent| {
        let (Some(el), Some(t)) = (canvas.get_untracked(), transform.get_value()) else {
            return;
        };
        let (px, py) = pointer_in(&ev, &el);
        if hit(px, py, 10.0).is_some() {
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
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((i, _)) = best {
            let (x, y) = t.to_data(px, py);
            // Added and placed: one step of the history.
            st.begin_gesture();
            if insert_after(st, i) {
                move_point(st, i + 1, x, y);
            }
            st.end_gesture();
        }
    };
    let on_key = move |ev: leptos::ev::KeyboardEvent| {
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
                zoom(0.5, None);
                true
            }
            "o" => {
                zoom(2.0, None);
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
                        move_point(st, i, x + dx, y + dy);
                    }
                    true
                }
                None => false,
            },
            "Delete" | "Backspace" => {
                if let Some(i) = sel {
                    remove_point(st, i);
                }
                sel.is_some()
            }
            "Insert" | "+" => {
                if let Some(i) = sel {
                    insert_after(st, i.min(n.saturating_sub(2)));
                }
                sel.is_some()
            }
            _ => false,
        };
        if handled {
            ev.prevent_default();
        }
    };

    let count = move || st.curve.with(|c| c.points().len());
    let max_err = move || match scale.get() {
        Some(s) => format!("≥ {} µm", format_sig(s * 1e6, 3)),
        None => "—".into(),
    };

    view! {
        <section class="card contour-card" aria-labelledby="contour-title">
            <div class="card-head">
                <h2 id="contour-title">"Contour"</h2>
                <span class="muted" data-testid="point-count">
                    {move || format!("{} control points", count())}
                </span>
                <span class="muted" data-testid="contour-unit">{format!("x, y in {}", contour::UNIT)}</span>
            </div>
            <div class="canvas-wrap square">
                <canvas
                    data-testid="contour-canvas"
                    node_ref=canvas
                    class="contour-canvas"
                    class:grab=move || hover.get()
                    tabindex="0"
                    role="application"
                    aria-roledescription="contour editor"
                    aria-label="Contour editor: reference path, control polygon and control points"
                    aria-describedby="contour-help"
                    on:pointerdown=on_down
                    on:pointermove=on_move
                    on:pointerup=on_up
                    on:pointercancel=on_up
                    on:dblclick=on_dblclick
                    on:keydown=on_key
                    on:wheel=on_wheel
                ></canvas>
                <canvas class="overlay" node_ref=overlay aria-hidden="true"></canvas>
            </div>
            <div class="button-row" role="group" aria-label="Contour zoom">
                <button type="button" data-testid="contour-zoom-in" on:click=move |_| zoom(0.5, None) aria-label="Zoom in on the contour">
                    "Zoom in"
                </button>
                <button type="button" data-testid="contour-zoom-out" on:click=move |_| zoom(2.0, None) aria-label="Zoom out of the contour">
                    "Zoom out"
                </button>
                <button
                    type="button"
                    data-testid="contour-fit"
                    on:click=move |_| st.view.contour_view.set(None)
                    prop:disabled=move || st.view.contour_view.with(Option::is_none)
                >
                    "Fit"
                </button>
                <span class="muted" data-testid="contour-view">
                    {move || st.view.contour_view.get().map(|v| view_width(&v)).unwrap_or_else(|| "whole contour".into())}
                </span>
            </div>
            <p id="contour-help" class="hint">
                "Drag a point to move it; double-click the polygon to add one; the wheel zooms and dragging the background pans (on a touch screen, two fingers pinch). Keyboard: [ and ] select, arrows move 0.5 mm (Shift ×10, Alt ÷10), + inserts, Delete removes, i and o zoom, 0 fits."
            </p>
            <div class="contour-legend">
                <div
                    class="colorbar"
                    title="Colour of the actual path: tracking error; the top colour is the 98th percentile and above"
                >
                    <span>"0"</span>
                    <span class="bar" style=format!("background:{}", error_gradient_css())></span>
                    <span data-testid="error-scale">{max_err}</span>
                </div>
                <label class="inline">
                    "Error ×"
                    <select
                        data-testid="exaggeration"
                        on:change=move |ev| {
                            if let Ok(k) = event_target_value(&ev).parse::<f64>() {
                                st.view.exaggeration.set(k);
                            }
                        }
                    >
                        {[1.0, 10.0, 100.0, 1000.0]
                            .into_iter()
                            .map(|k| {
                                view! {
                                    <option
                                        value=k.to_string()
                                        prop:selected=move || st.view.exaggeration.get() == k
                                    >
                                        {format!("{k}")}
                                    </option>
                                }
                            })
                            .collect_view()}
                    </select>
                </label>
            </div>
            <PointEditor />
            <TimeLawEditor />
        </section>
    }
}
