//! Run timing: control period, plant sub-step and integrator, run length and the random
//! seed; and the scoring window, the samples the indices are computed over.

use leptos::prelude::*;
use xytune_core::integrator::Integrator;

use crate::fields::{RUN, SCORING};
use crate::state::AppState;
use crate::widgets::number_field::NumberField;

/// The run tab.
#[component]
pub fn RunPanel() -> impl IntoView {
    let st = expect_context::<AppState>();
    let steps = move || st.scenario.with(|s| s.steps());
    let integrator = Memo::new(move |_| st.scenario.with(|s| s.integrator));
    let on_integrator = move |ev: leptos::ev::Event| {
        let v = event_target_value(&ev);
        st.edit(|s| {
            s.integrator = Integrator::from_id(&v).unwrap_or(s.integrator);
            Ok(())
        });
    };
    let to_path_end = Memo::new(move |_| st.scenario.with(|s| s.scoring.to_path_end));
    let on_path_end = move |ev: leptos::ev::Event| {
        let on = event_target_checked(&ev);
        let applied = st.edit(|s| {
            s.scoring.to_path_end = on;
            Ok(())
        });
        if !applied {
            // Refused (the banner says why): the box shows the scenario's state again.
            if let Some(el) = ev
                .target()
                .and_then(|t| wasm_bindgen::JsCast::dyn_into::<web_sys::HtmlInputElement>(t).ok())
            {
                el.set_checked(!on);
            }
        }
    };
    view! {
        <div class="panel-body">
            <fieldset>
                <legend>"Timing and seed"</legend>
                <div class="field-grid">
                    {RUN.into_iter().map(|f| view! { <NumberField field=f /> }).collect_view()}
                    <div class="field">
                        <label for="integrator">"Plant integrator"</label>
                        <select id="integrator" data-testid="integrator" on:change=on_integrator>
                            {Integrator::ALL
                                .into_iter()
                                .map(|i| view! {
                                    <option value=i.id() prop:selected=move || integrator.get() == i>
                                        {i.label()}
                                    </option>
                                })
                                .collect_view()}
                        </select>
                    </div>
                </div>
                <p class="hint" data-testid="steps">
                    {move || {
                        let n = steps();
                        let sub = st
                            .scenario
                            .with(|s| s.integrator.substeps(s.control_period, s.substep));
                        format!("{n} control periods, {sub} plant sub-steps per period.")
                    }}
                </p>
            </fieldset>
            <fieldset>
                <legend>"Scoring window"</legend>
                <div class="field-grid">
                    {SCORING.into_iter().map(|f| view! { <NumberField field=f /> }).collect_view()}
                    <div class="field">
                        <label class="check">
                            <input
                                type="checkbox"
                                data-testid="score-to-path-end"
                                prop:checked=move || to_path_end.get()
                                on:change=on_path_end
                            />
                            "Stop at the end of the path"
                        </label>
                    </div>
                </div>
                <p class="hint">
                    "The indices score the samples from this time on, to the end of the run or, \
                     checked, to the time the reference reaches the end of the path: the start \
                     from rest and the stage at rest after the path then count for nothing."
                </p>
            </fieldset>
        </div>
    }
}
