//! The time plots and their shared controls: zoom of the time axis and the time cursor.

use leptos::prelude::*;

use crate::components::plot_card::PlotCard;
use crate::fields::format_sig;
use crate::io;
use crate::notice::NoticeKind;
use crate::plots::plot_lines::PlotKind;
use crate::state::AppState;

/// The plots section.
#[component]
pub fn PlotsPanel() -> impl IntoView {
    let st = expect_context::<AppState>();
    let zoom = move |factor: f64| {
        let full = st.full_window();
        let w = st.window();
        let about = st
            .view
            .cursor
            .get_untracked()
            .unwrap_or(0.5 * (w.t0 + w.t1));
        let z = w.zoom(factor, about, full);
        st.view.time_view.set((!z.covers(full)).then_some(z));
    };
    let window_text = move || {
        let w = st.window();
        format!("{} – {} s", format_sig(w.t0, 4), format_sig(w.t1, 4))
    };
    let duration = move || st.full_window().t1;
    let period = move || st.scenario.with(|s| s.control_period);
    let save_contour = move |_| {
        if let Some(el) = web_sys::window().and_then(|w| w.document()).and_then(|d| {
            d.query_selector("[data-testid=contour-canvas]")
                .ok()
                .flatten()
        }) {
            use wasm_bindgen::JsCast as _;
            if let Ok(c) = el.dyn_into::<web_sys::HtmlCanvasElement>() {
                if let Err(e) = io::save_png(&c, "contour") {
                    st.report(NoticeKind::Import, e);
                }
            }
        }
    };
    view! {
        <section class="plots" aria-labelledby="plots-title">
            <div class="plots-toolbar card">
                <h2 id="plots-title">"Signals"</h2>
                <div class="button-row" role="group" aria-label="Time axis zoom">
                    <button type="button" data-testid="zoom-in" on:click=move |_| zoom(0.5) aria-label="Zoom in on the time axis">
                        "Zoom in"
                    </button>
                    <button type="button" data-testid="zoom-out" on:click=move |_| zoom(2.0) aria-label="Zoom out on the time axis">
                        "Zoom out"
                    </button>
                    <button type="button" data-testid="zoom-reset" on:click=move |_| st.view.time_view.set(None)>
                        "Whole run"
                    </button>
                </div>
                <span class="muted" data-testid="time-window">{window_text}</span>
                <label class="cursor-control">
                    <span>"Cursor"</span>
                    <input
                        type="range"
                        data-testid="time-cursor"
                        min="0"
                        max=move || duration().to_string()
                        step=move || period().to_string()
                        prop:value=move || st.view.cursor.get().unwrap_or(0.0).to_string()
                        on:input=move |ev| {
                            st.view.cursor.set(event_target_value(&ev).parse::<f64>().ok());
                        }
                    />
                    <output data-testid="cursor-readout">
                        {move || st.view.cursor.get().map(|t| format!("{} s", format_sig(t, 4))).unwrap_or_else(|| "—".into())}
                    </output>
                </label>
                <button type="button" class="ghost small" data-testid="png-contour" on:click=save_contour>
                    "Contour PNG"
                </button>
            </div>
            <div class="plot-grid">
                {PlotKind::ALL.into_iter().map(|k| view! { <PlotCard kind=k /> }).collect_view()}
            </div>
        </section>
    }
}
