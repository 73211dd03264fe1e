//! A table of X/Y parameter pairs, one row per parameter, each cell a [`NumberField`]
//! (the plant, controller and disturbance tabs share it).

use leptos::prelude::*;

use crate::fields::Field;
use crate::widgets::number_field::NumberField;

/// A table of X/Y pairs: one row per parameter.
#[component]
pub fn PairTable(
    x: &'static [Field],
    y: &'static [Field],
    #[prop(optional, into)] caption: Option<String>,
) -> impl IntoView {
    view! {
        <div class="pair-table" role="group" aria-label=caption.clone().unwrap_or_default()>
            <div class="pair-head" aria-hidden="true">
                <span></span>
                <span>"X axis"</span>
                <span>"Y axis"</span>
            </div>
            {x.iter()
                .zip(y)
                .map(|(fx, fy)| {
                    let unit = if fx.unit.is_empty() {
                        String::new()
                    } else {
                        format!(" ({})", fx.unit)
                    };
                    let name = format!("{}{unit}", fx.label);
                    view! {
                        <div class="pair-row">
                            <span
                                class="pair-label"
                                title=format!("valid {} {}", fx.range_text(), fx.unit)
                            >
                                {fx.label}
                                <span class="unit">{unit.clone()}</span>
                            </span>
                            <NumberField field=*fx compact=true label=format!("X axis: {name}") />
                            <NumberField field=*fy compact=true label=format!("Y axis: {name}") />
                        </div>
                    }
                })
                .collect_view()}
        </div>
    }
}
