//! The time law: the paper's u = t/T, or a feed-rate schedule (feed, acceleration, jerk).

use leptos::prelude::*;
use xytune_core::timelaw::{ReferencePlan, TimeLaw};

use crate::fields::{format_sig, FEEDRATE, PERIOD};
use crate::state::AppState;
use crate::widgets::number_field::NumberField;

/// The time-law editor.
#[component]
pub fn TimeLawEditor() -> impl IntoView {
    let st = expect_context::<AppState>();
    let is_feed = Memo::new(move |_| {
        st.scenario
            .with(|s| matches!(s.time_law, TimeLaw::Feedrate { .. }))
    });
    let plan = Memo::new(move |_| {
        let law = st.scenario.with(|s| s.time_law.clone());
        st.curve.with(|c| {
            ReferencePlan::new(c.clone(), &law)
                .map(|p| (p.duration(), p.path_length()))
                .map_err(|e| e.to_string())
        })
    });
    let on_kind = move |ev: leptos::ev::Event| {
        let v = event_target_value(&ev);
        st.edit(|s| {
            let length = plan.get_untracked().map(|p| p.1).unwrap_or(0.15);
            s.time_law = match (v.as_str(), &s.time_law) {
                ("feedrate", TimeLaw::Paper { period }) => {
                    // The new law starts at the old one's mean speed, or, said aloud, at
                    // the nearest feed the range allows.
                    let mean = length / period.max(1e-3);
                    let feed = mean.clamp(1e-4, 10.0);
                    if feed != mean {
                        st.say(format!(
                            "The feed starts at {} mm/s, the valid value nearest the paper law's mean speed of {} mm/s.",
                            crate::fields::format_number(feed * 1e3),
                            crate::fields::format_number(mean * 1e3)
                        ));
                    }
                    TimeLaw::Feedrate {
                        feed,
                        accel: 0.2,
                        jerk: 5.0,
                    }
                }
                ("paper", TimeLaw::Feedrate { .. }) => TimeLaw::Paper { period: s.duration },
                _ => return Ok(()),
            };
            Ok(())
        });
    };
    let match_duration = move |_| {
        if let Ok((d, _)) = plan.get_untracked() {
            st.edit(|s| {
                s.duration = (d.max(s.control_period) * 1e3).ceil() / 1e3;
                Ok(())
            });
        }
    };

    view! {
        <fieldset class="time-law">
            <legend>"Time law"</legend>
            <div class="field">
                <label for="time-law-kind">"Traversal"</label>
                <select id="time-law-kind" data-testid="time-law-kind" on:change=on_kind>
                    <option value="paper" prop:selected=move || !is_feed.get()>
                        "Paper: u = t / T"
                    </option>
                    <option value="feedrate" prop:selected=move || is_feed.get()>
                        "Feed-rate scheduled (S-curve)"
                    </option>
                </select>
            </div>
            <NumberField field=PERIOD hidden=Signal::derive(move || is_feed.get()) />
            {FEEDRATE
                .into_iter()
                .map(|f| view! { <NumberField field=f hidden=Signal::derive(move || !is_feed.get()) /> })
                .collect_view()}
            <p class="hint" data-testid="traversal">
                {move || match plan.get() {
                    Ok((d, len)) => {
                        format!(
                            "Path length {} mm, traversed in {} s; the run lasts {} s.",
                            format_sig(len * 1e3, 4),
                            format_sig(d, 4),
                            format_sig(st.scenario.with(|s| s.duration), 4),
                        )
                    }
                    Err(e) => format!("The time law cannot be planned: {e}"),
                }}
            </p>
            <button type="button" data-testid="match-duration" on:click=match_duration>
                "Run length = traversal time"
            </button>
        </fieldset>
    }
}
