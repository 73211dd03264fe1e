//! A numeric input for one scenario field: display unit, valid range shown under it, a
//! slider where it helps, ArrowUp/ArrowDown steps. Typed text is read strictly
//! ([`Field::check`]); refused text stays in the input, marked invalid, with the reason
//! under it in the field's own words, and the scenario keeps its last valid value. Nothing
//! is clamped. Escape in the input puts the current value back.

use leptos::html;
use leptos::prelude::*;

use crate::fields::{format_number, Field, Slider};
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

/// The message of a refused edit of `field`, in its label's words: the core names the
/// field by its path, which the label replaces.
fn refusal(field: &Field, core_message: &str) -> String {
    match core_message
        .strip_prefix(field.key)
        .and_then(|m| m.strip_prefix(": "))
    {
        Some(m) => format!("{}: {m}", field.label),
        None => format!("{}: not applied, {core_message}", field.label),
    }
}

/// The id of the message line under `field`'s input (hint, or why a value was refused).
pub fn message_id(field: &Field) -> String {
    format!("f-{}-msg", field.key.replace('.', "-"))
}

/// The input of `field`. `compact` drops the visible label (tables of X/Y pairs) and uses
/// `label` as its accessible name instead; a compact field shows its message in `error`,
/// which its table draws under the row as the element `described_by`.
#[component]
pub fn NumberField(
    field: Field,
    #[prop(optional)] compact: bool,
    #[prop(optional, into)] label: Option<String>,
    #[prop(optional, into)] hidden: Option<Signal<bool>>,
    #[prop(optional)] error: Option<RwSignal<Option<String>>>,
    #[prop(optional, into)] described_by: Option<String>,
) -> impl IntoView {
    let st = expect_context::<AppState>();
    let id = format!("f-{}", field.key.replace('.', "-"));
    let msg_id = described_by.unwrap_or_else(|| message_id(&field));
    let input_ref = NodeRef::<html::Input>::new();
    let error = error.unwrap_or_else(|| RwSignal::new(None));
    let invalid = move || error.with(Option::is_some);
    let value = Memo::new(move |_| st.scenario.with(|s| field.display_value(s)));
    let hidden = move || hidden.map(|h| h.get()).unwrap_or(false);
    // A new value from elsewhere (undo, a preset, a link) replaces refused text.
    Effect::new(move |prev: Option<f64>| {
        let v = value.get();
        if prev.is_some() {
            error.set(None);
        }
        v
    });

    let show_current = move || {
        if let Some(el) = input_ref.get_untracked() {
            el.set_value(&format_number(value.get_untracked()));
        }
    };
    let apply = move |si: f64| -> bool {
        match st.try_edit(|s| {
            (field.set)(s, si);
            Ok(())
        }) {
            Ok(()) => {
                error.set(None);
                true
            }
            Err(e) => {
                error.set(Some(refusal(&field, &e)));
                false
            }
        }
    };
    let commit = move |raw: String| match field.check(&raw) {
        Err(msg) => error.set(Some(msg)),
        Ok(si) => {
            if apply(si) {
                show_current();
            }
        }
    };
    let on_key = move |ev: leptos::ev::KeyboardEvent| {
        let dir = match ev.key().as_str() {
            "ArrowUp" => 1.0,
            "ArrowDown" => -1.0,
            "Escape" => {
                if invalid() {
                    ev.stop_propagation();
                    error.set(None);
                    show_current();
                }
                return;
            }
            _ => return,
        };
        ev.prevent_default();
        let v = value.get_untracked();
        let mut step = step_of(&field, v);
        if ev.shift_key() {
            step *= 10.0;
        }
        let next = format_number(v + dir * step);
        if let Some(el) = input_ref.get_untracked() {
            el.set_value(&next);
        }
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
                aria-label=format!("{} slider{}", field.label, if sl.log { ", logarithmic" } else { "" })
                aria-valuetext=move || format!("{} {}", format_number(value.get()), field.unit)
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
    let title = format!("{} — valid: {}", field.label, field.range_hint());

    if compact {
        view! {
            <div class="cell" class:invalid=invalid hidden=hidden>
                <input
                    id=id
                    node_ref=input_ref
                    type="text"
                    inputmode="decimal"
                    autocomplete="off"
                    spellcheck="false"
                    title=title
                    aria-label=label_text
                    aria-describedby=msg_id
                    aria-invalid=move || invalid().to_string()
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
        let hint = format!("valid: {}", field.range_hint());
        view! {
            <div class="field" class:invalid=invalid hidden=hidden>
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
                            aria-describedby=msg_id.clone()
                            aria-invalid=move || invalid().to_string()
                            data-testid=field.testid()
                            prop:value=move || format_number(value.get())
                            on:change=move |ev| commit(event_target_value(&ev))
                            on:keydown=on_key
                        />
                        {unit}
                    </div>
                    {slider}
                </div>
                <small
                    id=msg_id
                    class="hint field-msg"
                    class:error=invalid
                    aria-live="polite"
                    data-testid=format!("msg-{}", field.key)
                >
                    {move || error.get().unwrap_or_else(|| hint.clone())}
                </small>
            </div>
        }
        .into_any()
    }
}
