//! The contour editor: the reference path, its control polygon and points on a canvas;
//! drag points with mouse, pen or touch (pointer events), double-click to add a point, the
//! keyboard to select, move, add and remove; the actual path coloured by tracking error.
//! Wheel, buttons or keys zoom (down to a few µm across, to see the path's error at the
//! scale it has), dragging the background pans, and two fingers pinch and pan together.
//!
//! [`gestures`] turns input into view changes and contour edits ([`crate::contour_edits`]);
//! [`drawing`] draws the plot and its cursor.

pub mod drawing;
pub mod gestures;

use leptos::prelude::*;

use crate::components::point_editor::PointEditor;
use crate::components::time_law::TimeLawEditor;
use crate::fields::format_sig;
use crate::plots::contour;
use crate::plots::palette::error_gradient_css;
use crate::plots::transform::View;
use crate::state::{AppState, ScaleLock};
use drawing::{draw_on_change, use_error_scale, Canvases};
use gestures::Gestures;

/// The width of a view as shown: µm below 1 mm, else cm.
pub fn view_width(view: &View) -> String {
    let cm = view.0.len();
    if cm < 0.1 {
        format!("{} µm wide", format_sig(cm * 1e4, 3))
    } else {
        format!("{} {} wide", format_sig(cm, 3), contour::UNIT)
    }
}

/// The contour card.
#[component]
pub fn ContourEditor() -> impl IntoView {
    let st = expect_context::<AppState>();
    let canvases = Canvases::new();
    let Canvases {
        canvas, overlay, ..
    } = canvases;
    let scale = use_error_scale(st);
    draw_on_change(st, canvases, scale);
    let g = Gestures::new(st, canvases);
    let hover = g.hover;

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
                    on:pointerdown=move |ev| g.on_down(ev)
                    on:pointermove=move |ev| g.on_move(ev)
                    on:pointerup=move |ev| g.on_up(ev)
                    on:pointercancel=move |ev| g.on_up(ev)
                    on:dblclick=move |ev| g.on_dblclick(ev)
                    on:keydown=move |ev| g.on_key(ev)
                    on:wheel=move |ev| g.on_wheel(ev)
                ></canvas>
                <canvas class="overlay" node_ref=overlay aria-hidden="true"></canvas>
            </div>
            <div class="button-row" role="group" aria-label="Contour zoom">
                <button type="button" data-testid="contour-zoom-in" on:click=move |_| g.zoom(0.5, None) aria-label="Zoom in on the contour">
                    "Zoom in"
                </button>
                <button type="button" data-testid="contour-zoom-out" on:click=move |_| g.zoom(2.0, None) aria-label="Zoom out of the contour">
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
                "Drag a point to move it; double-click the polygon to add one; the wheel zooms and dragging the background pans (on a touch screen, two fingers pinch). Keyboard: [ and ] select, arrows move 0.05 cm (Shift ×10, Alt ÷10), + inserts, Delete removes, i and o zoom, 0 fits."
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
                <ScaleChoice scale=scale />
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
        </section>
    }
}

/// How the colour scale's top is set ([`ScaleLock`]): the run's own, locked at the value
/// shown, or the baseline's.
#[component]
fn ScaleChoice(scale: Memo<Option<f64>>) -> impl IntoView {
    let st = expect_context::<AppState>();
    let mode = move || match st.view.error_scale.get() {
        ScaleLock::Run => "run",
        ScaleLock::Locked(_) => "locked",
        ScaleLock::Baseline => "baseline",
    };
    let on_change = move |ev: leptos::ev::Event| {
        let next = match event_target_value(&ev).as_str() {
            // Locked at the top shown now.
            "locked" => scale
                .get_untracked()
                .map_or(ScaleLock::Run, ScaleLock::Locked),
            "baseline" => ScaleLock::Baseline,
            _ => ScaleLock::Run,
        };
        st.view.error_scale.set(next);
    };
    let no_baseline = move || st.overlays.baseline.with(Option::is_none);
    view! {
        <label class="inline" title="The top of the colour scale: each run's 98th percentile, the value shown now locked for the runs to come, or the pinned baseline's 98th percentile">
            "Scale"
            <select data-testid="error-scale-mode" data-mode=mode on:change=on_change>
                <option value="run" prop:selected=move || mode() == "run">"this run's"</option>
                <option value="locked" prop:selected=move || mode() == "locked">"locked"</option>
                <option value="baseline" prop:selected=move || mode() == "baseline" prop:disabled=no_baseline>
                    "baseline's"
                </option>
            </select>
        </label>
    }
}

/// The contour's control points and its time law, in the editor column (the canvas sits
/// with the results, so that the path and the gains being edited are in view together).
#[component]
pub fn ContourPoints() -> impl IntoView {
    view! {
        <section class="card points-card" aria-labelledby="points-title">
            <div class="card-head">
                <h2 id="points-title">"Control points and time law"</h2>
            </div>
            <PointEditor />
            <TimeLawEditor />
        </section>
    }
}
