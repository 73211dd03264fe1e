//! The selected control point as numbers: position (cm, as in the paper's figures) and
//! weight; add and remove points (the core's editing methods keep the knot vector valid).

use leptos::prelude::*;

use crate::contour_edits::{LIMIT, MAX_WEIGHT, NUDGE};
use crate::fields::{format_number, parse_number};
use crate::notice::NoticeKind;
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
    let bad = move |what: &str, msg: String| {
        st.report(
            NoticeKind::Edit,
            format!("{what}: {msg}. The edit was not applied; the last good scenario is kept."),
        );
    };
    let set_coord = move |axis: usize, text: String| {
        let Some((i, x, y, _)) = point.get_untracked() else {
            return;
        };
        let key = format!("contour.points[{i}][{axis}]");
        match parse_number(&text) {
            Err(e) => bad(&key, e),
            Ok(v) if v.abs() > LIMIT => bad(&key, format!("{v} {UNIT} is beyond ±{LIMIT} {UNIT}")),
            Ok(v) => {
                let (nx, ny) = if axis == 0 { (v, y) } else { (x, v) };
                st.move_point(i, nx, ny);
            }
        }
    };
    let set_weight = move |text: String| {
        let Some((i, ..)) = point.get_untracked() else {
            return;
        };
        let key = format!("contour.weights[{i}]");
        match parse_number(&text) {
            Err(e) => bad(&key, e),
            Ok(w) if w <= 0.0 || w > MAX_WEIGHT => bad(
                &key,
                format!("{w} must be positive and at most {MAX_WEIGHT}"),
            ),
            Ok(w) => {
                st.set_point_weight(i, w);
            }
        }
    };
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
                        disabled=move || point.get().is_none()
                        prop:value=move || point.get().map(|p| format_number(p.3)).unwrap_or_default()
                        on:change=move |ev| set_weight(event_target_value(&ev))
                    />
                </label>
            </div>
            <div class="button-row">
                <button
                    type="button"
                    data-testid="point-insert"
                    disabled=move || {
                        point.get().is_none_or(|p| p.0 + 1 >= count.get())
                    }
                    title="Add a point midway to the next one"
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
                <span class="nudge" role="group" aria-label="Nudge the point by 0.5 mm">
                    <button type="button" aria-label="Move left" disabled=move || point.get().is_none() on:click=move |_| nudge(-NUDGE, 0.0)><span aria-hidden="true">"←"</span></button>
                    <button type="button" aria-label="Move down" disabled=move || point.get().is_none() on:click=move |_| nudge(0.0, -NUDGE)><span aria-hidden="true">"↓"</span></button>
                    <button type="button" aria-label="Move up" disabled=move || point.get().is_none() on:click=move |_| nudge(0.0, NUDGE)><span aria-hidden="true">"↑"</span></button>
                    <button type="button" aria-label="Move right" disabled=move || point.get().is_none() on:click=move |_| nudge(NUDGE, 0.0)><span aria-hidden="true">"→"</span></button>
                </span>
            </div>
        </fieldset>
    }
}
