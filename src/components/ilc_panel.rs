//! Iterative learning control in the controller tab: turn it on, pick the law and its
//! gains, and see each trial's indices against the trial (the plots show the last trial).

use std::sync::Arc;

use leptos::prelude::*;
use xytune_core::ilc::{IlcLaw, IlcSpec};
use xytune_core::metrics::Metrics;

use crate::fields::{format_number, ILC, ILC_CUTOFF, ILC_FRACTION, ILC_GAIN};
use crate::notice::NoticeKind;
use crate::state::AppState;
use crate::widgets::number_field::NumberField;

/// The ILC fieldset.
#[component]
pub fn IlcPanel() -> impl IntoView {
    let st = expect_context::<AppState>();
    let spec = Memo::new(move |_| st.scenario.with(|s| s.ilc));
    let on = move || spec.get().is_some();
    let p_type = Memo::new(move |_| matches!(spec.get().map(|i| i.law), Some(IlcLaw::P { .. })));
    let q_on = Memo::new(move |_| spec.get().is_some_and(|i| i.cutoff.is_some()));
    let on_toggle = move |ev: leptos::ev::Event| {
        let checked = event_target_checked(&ev);
        st.edit(|s| {
            s.ilc = checked.then(IlcSpec::default);
            Ok(())
        });
    };
    let on_law = move |ev: leptos::ev::Event| {
        let v = event_target_value(&ev);
        st.edit(|s| {
            if let Some(ilc) = s.ilc.as_mut() {
                ilc.law = match (v.as_str(), ilc.law) {
                    ("p", IlcLaw::ModelInverse { .. }) => IlcLaw::P { gain: 1e3 },
                    ("model_inverse", IlcLaw::P { .. }) => IlcLaw::ModelInverse { fraction: 0.5 },
                    (_, law) => law,
                };
            }
            Ok(())
        });
    };
    let on_q = move |ev: leptos::ev::Event| {
        let checked = event_target_checked(&ev);
        st.edit(|s| {
            if let Some(ilc) = s.ilc.as_mut() {
                ilc.cutoff = checked.then_some(ilc.cutoff.unwrap_or(50.0));
            }
            Ok(())
        });
    };
    let trials = Memo::new(move |_| {
        st.run
            .with(|r| r.as_ref().ok().map(|run| run.trials()))
            .unwrap_or_default()
    });
    let pin_first = move |_| {
        let mut s = st.scenario.get_untracked();
        // Trial 0 is the run without ILC, to the bit.
        s.ilc = None;
        crate::run::run_and_score(s, move |r| match r {
            Ok(run) => st.overlays.baseline.set(Some(Arc::new(run))),
            Err(e) => st.report(
                NoticeKind::Edit,
                format!("Trial 0 could not be run: {e}. The baseline is kept."),
            ),
        });
    };
    view! {
        <fieldset data-testid="ilc">
            <legend>"Iterative learning control (ILC)"</legend>
            <p class="hint">
                "Learns a feed-forward from trial to trial of the same contour: u_ff ← Q(u_ff + L·e), bounded. Random forces and encoder noise are drawn afresh each trial. The plots show the last trial."
            </p>
            <label class="check">
                <input type="checkbox" data-testid="ilc-on" prop:checked=on on:change=on_toggle />
                "Learn over repeated trials"
            </label>
            <div class="field-grid" hidden=move || !on()>
                {ILC.into_iter().map(|f| view! { <NumberField field=f /> }).collect_view()}
                <div class="field">
                    <label for="ilc-law">"Learning law"</label>
                    <select id="ilc-law" data-testid="ilc-law" on:change=on_law>
                        <option value="model_inverse" prop:selected=move || !p_type.get()>
                            "Loop inverse (P̂⁻¹ + the controller's effort)"
                        </option>
                        <option value="p" prop:selected=move || p_type.get()>"P-type"</option>
                    </select>
                </div>
                <NumberField field=ILC_FRACTION hidden=Signal::derive(move || p_type.get()) />
                <NumberField field=ILC_GAIN hidden=Signal::derive(move || !p_type.get()) />
                <label class="check">
                    <input type="checkbox" data-testid="ilc-q" prop:checked=move || q_on.get() on:change=on_q />
                    "Zero-phase Q filter"
                </label>
                <NumberField field=ILC_CUTOFF hidden=Signal::derive(move || !q_on.get()) />
            </div>
            <div hidden=move || !on() || trials.get().is_empty()>
                <TrialsPlot trials=trials />
                <button type="button" data-testid="ilc-pin-first" on:click=pin_first>
                    "Pin trial 0 (no learning) as the baseline"
                </button>
            </div>
        </fieldset>
    }
}

/// Width and height of the trials plot, CSS pixels, its margin and the room above for the
/// legend.
const W: f64 = 320.0;
const H: f64 = 170.0;
const PAD: f64 = 28.0;
const TOP: f64 = 40.0;

/// ATE and the largest contour error against the trial, each scaled to its own largest
/// value (stated on the plot), with the figures in a table beside it.
#[component]
fn TrialsPlot(trials: Memo<Arc<Vec<Metrics>>>) -> impl IntoView {
    let series = move |f: fn(&Metrics) -> f64| {
        let t = trials.get();
        let top = t.iter().map(f).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        let n = t.len().max(2) - 1;
        t.iter()
            .enumerate()
            .map(|(i, m)| {
                let x = PAD + (W - 2.0 * PAD) * i as f64 / n as f64;
                let y = H - PAD - (H - PAD - TOP) * f(m) / top;
                format!("{x:.1},{y:.1}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let top = move |f: fn(&Metrics) -> f64| {
        format_number(trials.get().iter().map(f).fold(0.0, f64::max) * 1e6)
    };
    let label = move || {
        let t = trials.get();
        match (t.first(), t.last()) {
            (Some(a), Some(b)) => format!(
                "ATE from {} to {} µm, largest contour error from {} to {} µm over {} trials",
                format_number(a.ate * 1e6),
                format_number(b.ate * 1e6),
                format_number(a.contour_max * 1e6),
                format_number(b.contour_max * 1e6),
                t.len()
            ),
            _ => String::new(),
        }
    };
    view! {
        <svg
            class="ilc-plot"
            data-testid="ilc-trials-plot"
            role="img"
            aria-label=label
            viewBox=format!("0 0 {W} {H}")
            width=W
            height=H
        >
            <line x1=PAD y1=H - PAD x2=W - PAD y2=H - PAD class="axis" />
            <line x1=PAD y1=TOP x2=PAD y2=H - PAD class="axis" />
            <polyline class="ate" points=move || series(|m| m.ate) />
            <polyline class="cmax" points=move || series(|m| m.contour_max) />
            <text x=PAD y=12.0 class="ate">
                {move || format!("— ATE, 0 to {} µm", top(|m| m.ate))}
            </text>
            <text x=PAD y=28.0 class="cmax">
                {move || format!("- - largest contour error, 0 to {} µm", top(|m| m.contour_max))}
            </text>
            <text x=PAD y=H - 8.0>"trial 0"</text>
            <text x=W - PAD y=H - 8.0 text-anchor="end">
                {move || format!("trial {}", trials.get().len().saturating_sub(1))}
            </text>
        </svg>
        <table class="ilc-table" data-testid="ilc-trials">
            <caption>"Each trial's indices"</caption>
            <thead>
                <tr><th scope="col">"trial"</th><th scope="col">"ATE, µm"</th><th scope="col">"contour max, µm"</th></tr>
            </thead>
            <tbody>
                {move || {
                    trials
                        .get()
                        .iter()
                        .enumerate()
                        .map(|(i, m)| view! {
                            <tr>
                                <td>{i}</td>
                                <td data-value=(m.ate * 1e6).to_string()>{format_number(m.ate * 1e6)}</td>
                                <td data-value=(m.contour_max * 1e6).to_string()>
                                    {format_number(m.contour_max * 1e6)}
                                </td>
                            </tr>
                        })
                        .collect_view()
                }}
            </tbody>
        </table>
    }
}
