//! Run timing: control period, plant sub-step, run length and the random seed.

use leptos::prelude::*;

use crate::fields::{format_sig, RUN};
use crate::state::AppState;
use crate::widgets::number_field::NumberField;

/// The run tab.
#[component]
pub fn RunPanel() -> impl IntoView {
    let st = expect_context::<AppState>();
    let steps = move || st.scenario.with(|s| s.steps());
    view! {
        <div class="panel-body">
            <fieldset>
                <legend>"Timing and seed"</legend>
                <div class="field-grid">
                    {RUN.into_iter().map(|f| view! { <NumberField field=f /> }).collect_view()}
                </div>
                <p class="hint" data-testid="steps">
                    {move || {
                        let n = steps();
                        let sub = st.scenario.with(|s| (s.control_period / s.substep).ceil());
                        format!(
                            "{n} control periods, {} plant sub-steps per period.",
                            format_sig(sub, 3)
                        )
                    }}
                </p>
            </fieldset>
        </div>
    }
}
