//! Run timing: control period, plant sub-step and integrator, run length and the random
//! seed.

use leptos::prelude::*;
use xytune_core::integrator::Integrator;

use crate::fields::RUN;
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
        </div>
    }
}
