//! External disturbance forces: a step, a sine and band-limited noise, per axis.

use leptos::prelude::*;

use crate::fields::{Field, DISTURBANCE};
use crate::widgets::number_field::NumberField;
use crate::widgets::pair_table::PairTable;

const PAIR_X: [Field; 3] = [DISTURBANCE[0], DISTURBANCE[3], DISTURBANCE[6]];
const PAIR_Y: [Field; 3] = [DISTURBANCE[1], DISTURBANCE[4], DISTURBANCE[7]];

/// The disturbance tab.
#[component]
pub fn DisturbancePanel() -> impl IntoView {
    view! {
        <div class="panel-body">
            <fieldset>
                <legend>"Forces per axis"</legend>
                <PairTable x=&PAIR_X y=&PAIR_Y caption="Disturbance forces" />
            </fieldset>
            <fieldset>
                <legend>"Timing and spectrum"</legend>
                <div class="field-grid">
                    <NumberField field=DISTURBANCE[2] />
                    <NumberField field=DISTURBANCE[5] />
                    <NumberField field=DISTURBANCE[8] />
                </div>
            </fieldset>
        </div>
    }
}
