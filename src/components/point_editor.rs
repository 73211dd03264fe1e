//! The selected control point as numbers: position (cm, as in the paper's figures) and
//! weight; add and remove points (the core's editing methods keep the knot vector valid).

use leptos::prelude::*;

use crate::contour_edits::{LIMIT, MAX_WEIGHT, NUDGE};
use crate::fields::format_number;
use crate::fields::typed::parse_number;
use crate::plots::contour::{PER_METRE, UNIT};
use crate::state::AppState;

/// The point editor.
#[component]
pub fn PointEditor() -> impl IntoView {
    let st = expect_context::<AppState>();
    let count = Memo::new(move |_| st.curve.with(|c| c.points().len()));
    let point = Memo::new(move |_| {
        let i = st.view.selected_point.get()?;
        st.curve.with(|c| {
            let p = c.points().get(i)?;
            Some((
                i,
                p.x * PER_METRE,
                p.y * PER_METRE,
                c.weights().get(i).copied().unwrap_or(1.0),
            ))
        })
    });
    // Why the last value typed in input 0 (x), 1 (y) or 2 (weight) was refused; the
    // input keeps the text, marked, and the point keeps its last valid value.
    let error = RwSignal::new(None::<(usize, String)>);
    Effect::new(move |prev: Option<()>| {
        point.track();
        if prev.is_some() {
            error.set(None);
        }
    });
    let refuse = move |input: usize, msg: String| error.set(Some((input, msg)));
    let invalid = move |input: usize| error.with(|e| e.as_ref().is_some_and(|e| e.0 == input));
    let set_coord = move |axis: usize, text: String| {
        let Some((i, x, y, _)) = point.get_untracked() else {
            return;
        };
        let name = if axis == 0 { "x" } else { "y" };
        match parse_number(&text) {
            Err(e) => refuse(axis, format!("{name}: {e}")),
            Ok(v) if v.abs() > LIMIT => {
                refuse(axis, format!("{name} must be within ±{LIMIT} {UNIT}"))
            }
            Ok(v) => {
                let (nx, ny) = if axis == 0 { (v, y) } else { (x, v) };
                if st.move_point(i, nx, ny) {
                    error.set(None);
                }
            }
        }
    };
    let set_weight = move |text: String| {
        let Some((i, ..)) = point.get_untracked() else {
            return;
        };
        match parse_number(&text) {
            Err(e) => refuse(2, format!("weight: {e}")),
            Ok(w) if w <= 0.0 => refuse(2, "weight must be greater than 0".into()),
            Ok(w) if w > MAX_WEIGHT => refuse(2, format!("weight must be at most {MAX_WEIGHT}")),
            Ok(w) => {
                if st.set_point_weight(i, w) {
                    error.set(None);
                }
            }
        }
    };
    let hint = format!("valid: x and y within ±{LIMIT} {UNIT}; weight above 0, up to {MAX_WEIGHT}");
    let nudge = move |dx: f64, dy: f64| {
        if let Some((i, x, y, _)) = point.get_untracked() {
            st.move_point(i, x + dx, y + dy);
        }
    };

    view! {
        <fieldset class="point-editor">
            <legend>"Control point"</legend>
            <div class="point-grid">
                <label class="field compact-field">
                    <span>"Point"</span>
                    <select
                        data-testid="point-index"
                        on:change=move |ev| {
                            st.view.selected_point.set(event_target_value(&ev).parse::<usize>().ok());
                        }
                    >
                        <option value="" prop:selected=move || point.get().is_none()>
                            "none"
                        </option>
                        {move || {
                            (0..count.get())
                                .map(|i| {
                                    view! {
                                        <option
                                            value=i.to_string()
                                            prop:selected=move || {
                                                st.view.selected_point.get() == Some(i)
                                            }
                                        >
                                            {format!("#{i}")}
                                        </option>
                                    }
                                })
                                .collect_view()
                        }}
                    </select>
                </label>
                <label class="field compact-field">
                    <span>{format!("x ({UNIT})")}</span>
                    <input
                        type="text"
                        inputmode="decimal"
                        data-testid="point-x"
                        aria-describedby="point-msg"
                        aria-invalid=move || invalid(0).to_string()
                        disabled=move || point.get().is_none()
                        prop:value=move || point.get().map(|p| format_number(p.1)).unwrap_or_default()
                        on:change=move |ev| set_coord(0, event_target_value(&ev))
                    />
                </label>
                <label class="field compact-field">
                    <span>{format!("y ({UNIT})")}</span>
                    <input
                        type="text"
                        inputmode="decimal"
                        data-testid="point-y"
                        aria-describedby="point-msg"
                        aria-invalid=move || invalid(1).to_string()
                        disabled=move || point.get().is_none()
                        prop:value=move || point.get().map(|p| format_number(p.2)).unwrap_or_default()
                        on:change=move |ev| set_coord(1, event_target_value(&ev))
                    />
                </label>
                <label class="field compact-field">
                    <span>"weight"</span>
                    <input
                        type="text"
                        inputmode="decimal"
                        data-testid="point-weight"
                        aria-describedby="point-msg"
                        aria-invalid=move || invalid(2).to_string()
                        disabled=move || point.get().is_none()
                        prop:value=move || point.get().map(|p| format_number(p.3)).unwrap_or_default()
                        on:change=move |ev| set_weight(event_target_value(&ev))
                    />
                </label>
            </div>
            <small
                id="point-msg"
                class="hint field-msg"
                class:error=move || error.with(Option::is_some)
                aria-live="polite"
                data-testid="point-msg"
            >
                {move || error.get().map(|e| e.1).unwrap_or_else(|| hint.clone())}
            </small>
            <div class="button-row">
                <button
                    type="button"
                    data-testid="point-insert"
                    disabled=move || {
                        point.get().is_none_or(|p| p.0 + 1 >= count.get())
                    }
                    title="Add a point on the edge to the next one; the curve keeps its shape"
                    on:click=move |_| {
                        if let Some((i, ..)) = point.get_untracked() {
                            st.insert_point_after(i);
                        }
                    }
                >
                    "Insert after"
                </button>
                <button
                    type="button"
                    data-testid="point-remove"
                    disabled=move || point.get().is_none()
                    on:click=move |_| {
                        if let Some((i, ..)) = point.get_untracked() {
                            st.remove_point(i);
                        }
                    }
                >
                    "Remove"
                </button>
                <span class="nudge" role="group" aria-label="Nudge the point by 0.05 cm">
                    <button type="button" aria-label="Move left" disabled=move || point.get().is_none() on:click=move |_| nudge(-NUDGE, 0.0)><span aria-hidden="true">"←"</span></button>
                    <button type="button" aria-label="Move down" disabled=move || point.get().is_none() on:click=move |_| nudge(0.0, -NUDGE)><span aria-hidden="true">"↓"</span></button>
                    <button type="button" aria-label="Move up" disabled=move || point.get().is_none() on:click=move |_| nudge(0.0, NUDGE)><span aria-hidden="true">"↑"</span></button>
                    <button type="button" aria-label="Move right" disabled=move || point.get().is_none() on:click=move |_| nudge(NUDGE, 0.0)><span aria-hidden="true">"→"</span></button>
                </span>
            </div>
        </fieldset>
    }
}
