//! A table of X/Y parameter pairs, one row per parameter, each cell a [`NumberField`]
//! (the plant, controller and disturbance tabs share it). Under each row one line shows
//! the valid range, or why a value typed in either cell was refused.

use leptos::prelude::*;

use crate::fields::Field;
use crate::widgets::number_field::{message_id, NumberField};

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
                    let (ex, ey) = (RwSignal::new(None::<String>), RwSignal::new(None::<String>));
                    let msg_id = message_id(fx);
                    let hint = format!("valid: {}", fx.range_hint());
                    let text = move || {
                        let parts: Vec<String> = [("X", ex), ("Y", ey)]
                            .into_iter()
                            .filter_map(|(axis, e)| e.get().map(|m| format!("{axis} axis: {m}")))
                            .collect();
                        if parts.is_empty() { hint.clone() } else { parts.join("; ") }
                    };
                    view! {
                        <div class="pair-row">
                            <span class="pair-label">
                                {fx.label}
                                <span class="unit">{unit.clone()}</span>
                            </span>
                            <NumberField
                                field=*fx
                                compact=true
                                label=format!("X axis: {name}")
                                error=ex
                                described_by=msg_id.clone()
                            />
                            <NumberField
                                field=*fy
                                compact=true
                                label=format!("Y axis: {name}")
                                error=ey
                                described_by=msg_id.clone()
                            />
                            <small
                                id=msg_id.clone()
                                class="hint row-msg"
                                class:error=move || ex.with(Option::is_some) || ey.with(Option::is_some)
                                aria-live="polite"
                                data-testid=format!("msg-{}", fx.key)
                            >
                                {text}
                            </small>
                        </div>
                    }
                })
                .collect_view()}
        </div>
    }
}
