//! The stage: both axes' nominal parameters, model mismatch, coupling, drive limit and the
//! encoder (µm in the UI, SI inside).

use leptos::prelude::*;

use crate::fields::{AXIS_X, AXIS_Y, PLANT_OTHER, SENSING};
use crate::widgets::number_field::NumberField;
use crate::widgets::pair_table::PairTable;

/// The plant tab.
#[component]
pub fn PlantPanel() -> impl IntoView {
    view! {
        <div class="panel-body">
            <fieldset>
                <legend>"Nominal axes"</legend>
                <PairTable x=&AXIS_X y=&AXIS_Y caption="Axis parameters" />
                <p class="hint">
                    "Units: mass in g, speeds in mm/s, forces in N. The backlash is a play \
                     (hysteresis) on the drive's input current, in A, as the paper models it: \
                     not a length."
                </p>
            </fieldset>
            <fieldset>
                <legend>"Simulated plant versus model"</legend>
                <div class="field-grid">
                    {PLANT_OTHER.into_iter().map(|f| view! { <NumberField field=f /> }).collect_view()}
                </div>
            </fieldset>
            <fieldset>
                <legend>"Encoder and velocity estimate"</legend>
                <div class="field-grid">
                    {SENSING.into_iter().map(|f| view! { <NumberField field=f /> }).collect_view()}
                </div>
            </fieldset>
        </div>
    }
}
