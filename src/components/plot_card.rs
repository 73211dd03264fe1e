//! One live time plot: canvas + cursor overlay, an HTML legend that toggles lines and shows
//! values at the cursor, PNG download. Wheel zooms the time axis (over the y axis, the y
//! axis), drag pans, Shift-drag zooms to a box (time and y), double-click resets both,
//! hovering moves the time cursor (shared by all plots). The y zoom is the plot's own.

use leptos::html;
use leptos::prelude::*;

use crate::fields::format_sig;
use crate::io;
use crate::notice::NoticeKind;
use crate::plots::canvas_size::pointer_in;
use crate::plots::canvas_size::{self, Surface};
use crate::plots::palette::{css, Palette};
use crate::plots::plot_lines::{self, is_hidden, PlotKind, Source, Sources};
use crate::plots::timeseries;
use crate::plots::transform::{PlotTransform, Span, TimeWindow};
use crate::state::AppState;

#[derive(Debug, Clone, Copy)]
struct Drag {
    x: f64,
    y: f64,
    window: TimeWindow,
    moved: bool,
    /// Shift was down: the drag draws a box to zoom to, instead of panning.
    boxed: bool,
}

/// A box drag shorter than this (CSS px) along an axis leaves that axis as it was.
const MIN_BOX: f64 = 4.0;

/// A time plot card.
#[component]
pub fn PlotCard(kind: PlotKind) -> impl IntoView {
    let st = expect_context::<AppState>();
    let canvas = NodeRef::<html::Canvas>::new();
    let overlay = NodeRef::<html::Canvas>::new();
    let transform = StoredValue::new(None::<PlotTransform>);
    let surf = StoredValue::new(None::<Surface>);
    let hidden = RwSignal::new(0u32);
    let drag = StoredValue::new(None::<Drag>);
    // The tracking error fits its steady part by default (the start-from-rest and
    // reversal spikes would set the scale); `fit_all` shows every sample.
    let fit_all = RwSignal::new(false);
    let clipped = RwSignal::new(None::<(usize, f64)>);
    // The y range the user zoomed to (`None`: fit the lines, or their steady part).
    let y_view = RwSignal::new(None::<Span>);

    let draw_overlay = move || {
        let (Some(el), Some(s), Some(t)) = (
            overlay.get_untracked(),
            surf.get_value(),
            transform.get_value(),
        ) else {
            return;
        };
        let pal = Palette::of(st.theme.current.get_untracked());
        timeseries::draw_cursor(&el, &s, &t, st.view.cursor.get_untracked(), &pal);
    };

    Effect::new(move |_| {
        let Some(el) = canvas.get() else { return };
        st.view.layout_tick.track();
        let pal = Palette::of(st.theme.current.get());
        let Some(s) = canvas_size::fit(&el) else {
            return;
        };
        let run = st.run.get();
        let base = st.overlays.baseline.get();
        let log = st.overlays.imported.get();
        let window = st.window();
        let hid = hidden.get();
        let sources = Sources {
            run: run.as_ref().ok().map(|r| &r.trace),
            baseline: base.as_deref().map(|b| &b.trace),
            log: log.as_deref().map(|l| &l.trace),
            controller: run.as_ref().ok().map(|r| r.scenario.controller),
            pid: run.as_ref().ok().and_then(|r| r.pid_terms()),
        };
        let cols = timeseries::area(&s).width.round().max(1.0) as usize;
        let mut series = plot_lines::series(kind, &sources, hid, window, cols, &pal);
        let zoomed = y_view.get();
        let steady = zoomed.or_else(|| {
            (kind == PlotKind::Error && !fit_all.get())
                .then(|| timeseries::steady_range(&series))
                .flatten()
        });
        let marks = match steady {
            Some(y) => {
                let top = series
                    .iter()
                    .filter(|s| !s.dashed)
                    .flat_map(|s| s.points.iter().map(|p| p.1.abs()))
                    .fold(0.0f64, f64::max);
                let mut marks = timeseries::clamp_into(&mut series, y);
                // One marker per spike, whichever lines it is on.
                marks.sort_by(|a, b| a.0.total_cmp(&b.0));
                let near = window.span() * 0.01;
                marks.dedup_by(|a, b| a.1 == b.1 && (a.0 - b.0).abs() < near);
                clipped.set(Some((marks.len(), top)));
                marks
            }
            None => {
                clipped.set(None);
                Vec::new()
            }
        };
        match timeseries::draw_in(&el, &s, window, "s", &series, &pal, steady, &marks) {
            Ok(t) => {
                // The ranges drawn, for tests and scripts.
                let _ = el.set_attribute(
                    "data-view",
                    &format!("{},{},{},{}", t.x.lo, t.x.hi, t.y.lo, t.y.hi),
                );
                transform.set_value(Some(t));
                surf.set_value(Some(s));
            }
            Err(e) => leptos::logging::error!("{} plot failed: {e}", kind.id()),
        }
        draw_overlay();
        st.timer.mark_drawn();
    });
    Effect::new(move |_| {
        st.view.cursor.track();
        draw_overlay();
    });

    let time_at = move |px: f64| transform.get_value().map(|t| t.to_data(px, 0.0).0);
    let on_wheel = move |ev: leptos::ev::WheelEvent| {
        let Some(el) = canvas.get_untracked() else {
            return;
        };
        ev.prevent_default();
        let (px, _) = pointer_in(&ev, &el);
        let Some(about) = time_at(px) else { return };
        let factor = if ev.delta_y() > 0.0 { 1.25 } else { 0.8 };
        if let Some(t) = transform.get_value() {
            let (px, py) = pointer_in(&ev, &el);
            if px < t.area.left {
                // Over the y axis: zoom y about the value under the pointer.
                y_view.set(Some(t.y.zoom(factor, t.to_data(px, py).1)));
                return;
            }
        }
        let full = st.full_window();
        let w = st.window().zoom(factor, about, full);
        st.view.time_view.set((!w.covers(full)).then_some(w));
    };
    let on_down = move |ev: leptos::ev::PointerEvent| {
        let Some(el) = canvas.get_untracked() else {
            return;
        };
        if ev.button() != 0 {
            return;
        }
        let (px, py) = pointer_in(&ev, &el);
        drag.set_value(Some(Drag {
            x: px,
            y: py,
            window: st.window(),
            moved: false,
            boxed: ev.shift_key(),
        }));
        let _ = el.set_pointer_capture(ev.pointer_id());
    };
    let on_move = move |ev: leptos::ev::PointerEvent| {
        let Some(el) = canvas.get_untracked() else {
            return;
        };
        let (px, py) = pointer_in(&ev, &el);
        match drag.get_value() {
            Some(d) if d.boxed => {
                if d.moved || (px - d.x).abs() > 3.0 || (py - d.y).abs() > 3.0 {
                    drag.set_value(Some(Drag { moved: true, ..d }));
                    draw_overlay();
                    if let Some(o) = overlay.get_untracked() {
                        let pal = Palette::of(st.theme.current.get_untracked());
                        timeseries::draw_box(&o, (d.x, d.y), (px, py), &pal);
                    }
                }
            }
            Some(d) => {
                let dx = px - d.x;
                if d.moved || dx.abs() > 3.0 {
                    drag.set_value(Some(Drag { moved: true, ..d }));
                    if let Some(t) = transform.get_value() {
                        let full = st.full_window();
                        let dt = -dx * d.window.span() / t.area.width;
                        let w = d.window.pan(dt, full);
                        st.view.time_view.set((!w.covers(full)).then_some(w));
                    }
                }
            }
            None => {
                if let Some(t) = transform.get_value() {
                    if t.area.contains(px, py) {
                        st.view.cursor.set(time_at(px));
                    }
                }
            }
        }
    };
    let on_up = move |ev: leptos::ev::PointerEvent| {
        let Some(el) = canvas.get_untracked() else {
            return;
        };
        if let Some(d) = drag.get_value() {
            let (px, py) = pointer_in(&ev, &el);
            if !d.moved {
                st.view.cursor.set(time_at(px));
            } else if let (true, Some(t)) = (d.boxed, transform.get_value()) {
                let (a, b) = (t.to_data(d.x, d.y), t.to_data(px, py));
                if (px - d.x).abs() >= MIN_BOX {
                    let full = st.full_window();
                    let w = TimeWindow::new(a.0.min(b.0), a.0.max(b.0)).within(full);
                    st.view.time_view.set((!w.covers(full)).then_some(w));
                }
                if (py - d.y).abs() >= MIN_BOX {
                    y_view.set(Some(Span::new(a.1, b.1)));
                }
                draw_overlay();
            }
        }
        drag.set_value(None);
        let _ = el.release_pointer_capture(ev.pointer_id());
    };
    let on_key = move |ev: leptos::ev::KeyboardEvent| {
        let full = st.full_window();
        let w = st.window();
        let c = st
            .view
            .cursor
            .get_untracked()
            .unwrap_or(0.5 * (w.t0 + w.t1));
        let step = w.span() / if ev.shift_key() { 10.0 } else { 100.0 };
        match ev.key().as_str() {
            "ArrowLeft" => st.view.cursor.set(Some((c - step).max(full.t0))),
            "ArrowRight" => st.view.cursor.set(Some((c + step).min(full.t1))),
            "+" | "=" => {
                let z = w.zoom(0.5, c, full);
                st.view.time_view.set((!z.covers(full)).then_some(z));
            }
            "-" => {
                let z = w.zoom(2.0, c, full);
                st.view.time_view.set((!z.covers(full)).then_some(z));
            }
            "0" | "Home" => {
                st.view.time_view.set(None);
                y_view.set(None);
            }
            _ => return,
        }
        ev.prevent_default();
    };
    let save = move |_| {
        if let Some(el) = canvas.get_untracked() {
            if let Err(e) = io::save_png(&el, kind.id()) {
                st.report(NoticeKind::Import, e);
            }
        }
    };

    // Which traces there are: the legend's items change with these, not with every run
    // (rebuilt on every drag step, its buttons cost script time and lost keyboard focus).
    let present = Memo::new(move |_| {
        (
            st.run.with(|r| r.is_ok()),
            st.overlays.baseline.with(Option::is_some),
            st.overlays.imported.with(Option::is_some),
        )
    });
    // The controller of the run shown: its lines only (the memo changes only when the
    // controller does, so a drag does not rebuild the legend).
    let controller = Memo::new(move |_| {
        st.run
            .with(|r| r.as_ref().ok().map(|r| r.scenario.controller))
    });
    let legend = move || {
        let pal = Palette::of(st.theme.current.get());
        let (run_ok, base_ok, log_ok) = present.get();
        let hid = hidden.get();
        let shows = Sources {
            controller: controller.get(),
            ..Sources::default()
        };
        kind.lines()
            .iter()
            .enumerate()
            .filter(move |(_, l)| shows.shows(l))
            .filter(|(_, l)| match l.source {
                Source::Run => run_ok,
                Source::Baseline => base_ok,
                Source::Log => log_ok,
            })
            .map(|(i, l)| {
                let on = !is_hidden(hid, i);
                // The value at the time cursor: it reads the traces only while there is a
                // cursor, so a new run without one changes nothing here.
                let value = move || {
                    let t = st.view.cursor.get()?;
                    let run = st.run.get();
                    let base = st.overlays.baseline.get();
                    let log = st.overlays.imported.get();
                    let sources = Sources {
                        run: run.as_ref().ok().map(|r| &r.trace),
                        baseline: base.as_deref().map(|b| &b.trace),
                        log: log.as_deref().map(|l| &l.trace),
                        controller: None,
                        pid: run.as_ref().ok().and_then(|r| r.pid_terms()),
                    };
                    let v = plot_lines::value_at(l, &sources, t)?;
                    let text = if v.abs() < 1e-6 {
                        "0".to_string()
                    } else {
                        format_sig(v, 4)
                    };
                    Some(view! { <span class="legend-value">{text}</span> })
                };
                let swatch = format!("background:{}", css(l.ink.color(&pal)));
                view! {
                    <button
                        type="button"
                        class="legend-item"
                        class:off=!on
                        aria-pressed=on.to_string()
                        title=if on { "Hide this line" } else { "Show this line" }
                        on:click=move |_| hidden.update(|h| *h ^= 1 << i)
                    >
                        <span class="swatch" class:dashed=l.dashed style=swatch></span>
                        <span>{l.label}</span>
                        {value}
                    </button>
                }
            })
            .collect_view()
    };

    let id = kind.id();
    view! {
        <section
            class="card plot-card"
            aria-labelledby=format!("plot-title-{id}")
            data-testid=format!("plot-card-{id}")
            hidden=move || controller.get().is_some_and(|c| !kind.applies_to(c))
        >
            <div class="card-head">
                <h3 id=format!("plot-title-{id}")>{kind.title()}</h3>
                <button
                    type="button"
                    class="ghost small"
                    data-testid=format!("yfit-{id}")
                    title="Fit the y axis to the lines again"
                    hidden=move || y_view.with(Option::is_none)
                    on:click=move |_| y_view.set(None)
                >
                    "Fit y"
                </button>
                <button
                    type="button"
                    class="ghost small"
                    data-testid=format!("png-{id}")
                    title="Download this plot as PNG"
                    on:click=save
                >
                    "PNG"
                </button>
            </div>
            <div class="legend">{legend}</div>
            {(kind == PlotKind::Error)
                .then(|| {
                    view! {
                        <p class="hint fit-line">
                            <button
                                type="button"
                                class="ghost small"
                                data-testid="error-fit"
                                aria-pressed=move || fit_all.get().to_string()
                                on:click=move |_| fit_all.update(|f| *f = !*f)
                            >
                                {move || if fit_all.get() { "Fit the steady part" } else { "Show every sample" }}
                            </button>
                            <span data-testid="error-clipped">
                                {move || match clipped.get() {
                                    Some((n, _)) if y_view.with(Option::is_some) => format!(
                                        "Zoomed in y: {n} excursion{} outside it (▲).",
                                        if n == 1 { "" } else { "s" },
                                    ),
                                    Some((n, top)) => format!(
                                        "Scaled to the steady part: {n} spike{} above it (▲, largest {} µm).",
                                        if n == 1 { "" } else { "s" },
                                        format_sig(top, 3)
                                    ),
                                    None if fit_all.get() => "Every sample in range.".to_string(),
                                    None => "Every sample in range (no spikes to leave out).".to_string(),
                                }}
                            </span>
                        </p>
                    }
                })}
            <div class="canvas-wrap plot">
                <canvas
                    node_ref=canvas
                    data-testid=format!("plot-{id}")
                    tabindex="0"
                    role="img"
                    aria-label=format!(
                        "{}: wheel or + and - zoom the time axis, the wheel over the y axis zooms it, drag pans, Shift-drag zooms to a box, arrows move the cursor, 0 or a double-click resets",
                        kind.title()
                    )
                    on:wheel=on_wheel
                    on:pointerdown=on_down
                    on:pointermove=on_move
                    on:pointerup=on_up
                    on:pointercancel=move |_| drag.set_value(None)
                    on:dblclick=move |_| {
                        st.view.time_view.set(None);
                        y_view.set(None);
                    }
                    on:keydown=on_key
                ></canvas>
                <canvas class="overlay" node_ref=overlay aria-hidden="true"></canvas>
            </div>
        </section>
    }
}
