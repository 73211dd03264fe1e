//! A numeric input for one scenario field: display unit, valid range, clamping, a slider
//! where it helps, ArrowUp/ArrowDown steps. Bad input shows the error banner and leaves
//! the scenario untouched.

use leptos::html;
use leptos::prelude::*;

use crate::fields::{format_number, Committed, Field, Slider};
use crate::notice::NoticeKind;
use crate::state::AppState;

/// One step of ArrowUp/ArrowDown for `field` at display value `v`.
fn step_of(field: &Field, v: f64) -> f64 {
    if field.integer {
        return 1.0;
    }
    if let Some(sl) = field.slider.filter(|sl| !sl.log) {
        return (sl.hi - sl.lo) / 100.0;
    }
    let a = v.abs();
    if a > 0.0 {
        10f64.powf(a.log10().floor() - 1.0)
    } else {
        0.1
    }
}

/// The input of `field`. `compact` drops the visible label (tables of X/Y pairs) and uses
/// `label` as its accessible name instead.
#[component]
pub fn NumberField(
    field: Field,
    #[prop(optional)] compact: bool,
    #[prop(optional, into)] label: Option<String>,
    #[prop(optional, into)] hidden: Option<Signal<bool>>,
) -> impl IntoView {
    let st = expect_context::<AppState>();
    let id = format!("f-{}", field.key.replace('.', "-"));
    let hint_id = format!("{id}-hint");
    let input_ref = NodeRef::<html::Input>::new();
    let invalid = RwSignal::new(false);
    let value = Memo::new(move |_| st.scenario.with(|s| field.display_value(s)));
    let hidden = move || hidden.map(|h| h.get()).unwrap_or(false);

    let show_current = move || {
        if let Some(el) = input_ref.get_untracked() {
            el.set_value(&format_number(value.get_untracked()));
        }
    };
    let apply = move |si: f64| -> bool {
        let ok = st.edit(|s| {
            (field.set)(s, si);
            Ok(())
        });
        invalid.set(!ok);
        ok
    };
    let commit = move |raw: String| match field.commit(&raw) {
        Err(msg) => {
            invalid.set(true);
            st.report(
                NoticeKind::Edit,
                format!("{msg}. The edit was not applied; the last good scenario is kept."),
            );
        }
        Ok(c) => {
            if apply(c.value()) {
                if let Committed::Clamped(v) = c {
                    st.say(format!(
                        "{} was clamped to the valid range: {} {}",
                        field.label,
                        format_number(v / field.scale),
                        field.unit
                    ));
                }
                show_current();
            }
        }
    };
    let on_key = move |ev: leptos::ev::KeyboardEvent| {
        let dir = match ev.key().as_str() {
            "ArrowUp" => 1.0,
            "ArrowDown" => -1.0,
            _ => return,
        };
        ev.prevent_default();
        let v = value.get_untracked();
        let mut step = step_of(&field, v);
        if ev.shift_key() {
            step *= 10.0;
        }
        let next = format_number(v + dir * step);
        commit(next);
    };

    let slider = field.slider.map(|sl| {
        view! {
            <input
                type="range"
                class="slider"
                min="0"
                max=Slider::STEPS
                step="1"
                tabindex="-1"
                aria-hidden="true"
                title=if sl.log { "logarithmic scale" } else { "" }
                data-testid=format!("slider-{}", field.key)
                prop:value=move || sl.position(value.get()).to_string()
                on:input=move |ev| {
                    if let Ok(pos) = event_target_value(&ev).parse::<f64>() {
                        let v = sl.value(pos);
                        let v = if field.integer { v.round() } else { v };
                        if apply(v * field.scale) {
                            show_current();
                        }
                    }
                }
            />
        }
    });
    let unit = (!field.unit.is_empty()).then(|| view! { <span class="unit">{field.unit}</span> });
    let label_text = label.unwrap_or_else(|| field.label.to_string());
    let title = format!(
        "{} — valid {} {}",
        field.label,
        field.range_text(),
        field.unit
    );

    if compact {
        view! {
            <div class="cell" class:invalid=move || invalid.get() hidden=hidden>
                <input
                    id=id
                    node_ref=input_ref
                    type="text"
                    inputmode="decimal"
                    autocomplete="off"
                    spellcheck="false"
                    title=title
                    aria-label=label_text
                    aria-invalid=move || invalid.get().to_string()
                    data-testid=field.testid()
                    prop:value=move || format_number(value.get())
                    on:change=move |ev| commit(event_target_value(&ev))
                    on:keydown=on_key
                />
                {unit}
            </div>
        }
        .into_any()
    } else {
        view! {
            <div class="field" class:invalid=move || invalid.get() hidden=hidden>
                <label for=id.clone()>{label_text}</label>
                <div class="field-row">
                    <div class="field-input">
                        <input
                            id=id
                            node_ref=input_ref
                            type="text"
                            inputmode="decimal"
                            autocomplete="off"
                            spellcheck="false"
                            aria-describedby=hint_id.clone()
                            aria-invalid=move || invalid.get().to_string()
                            data-testid=field.testid()
                            prop:value=move || format_number(value.get())
                            on:change=move |ev| commit(event_target_value(&ev))
                            on:keydown=on_key
                        />
                        {unit}
                    </div>
                    {slider}
                </div>
                <small id=hint_id class="hint">
                    {format!("valid {} {}", field.range_text(), field.unit)}
                </small>
            </div>
        }
        .into_any()
    }
}
