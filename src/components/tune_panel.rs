//! The Tune tab: choose which gains of the active controller are free and over what
//! range, the objective, the training contours and plants, the budget and the seed;
//! Start runs the tune in the tuning pool ([`crate::tune_session`]) with a progress bar,
//! a plot of the best objective against evaluations, and Cancel. A finished tune shows
//! the objective and the gains before → after, and is one step of the undo history.

use leptos::html;
use leptos::prelude::*;
use xytune_core::nurbs::ContourPreset;
use xytune_core::tune::{objective::COMPLETED_CAP, Aggregate, PlantSet, Scale};

use crate::components::fair_panel::FairSection;
use crate::components::robustness_panel::RobustnessSection;
use crate::fair_session::FairSession;
use crate::fields::{format_number, format_sig, Field};
use crate::plots::canvas_size;
use crate::plots::palette::Palette;
use crate::plots::timeseries::{self, Series};
use crate::plots::transform::TimeWindow;
use crate::state::AppState;
use crate::tune_session::{ProgressView, Status, Summary, TuneSession};
use crate::tuning::{field_of, free_paths, gain_changes, objective_text, GainChoice, INDICES};

fn unit_text(f: &Field) -> &'static str {
    if f.unit.is_empty() {
        "—"
    } else {
        f.unit
    }
}

/// The row of one gain: free or not, its range and scale.
fn gain_row(st: AppState, ts: TuneSession, f: Field) -> impl IntoView {
    let choice = Memo::new(move |_| {
        let s = st.scenario.get();
        ts.settings.with(|t| t.choice(&f, &s))
    });
    let update = move |g: Box<dyn FnOnce(&mut GainChoice)>| {
        let s = st.scenario.get_untracked();
        ts.settings.update(|t| t.update(&f, &s, g));
    };
    let id = format!("tune-{}", f.key.replace('.', "-"));
    let unit = unit_text(&f);
    view! {
        <tr data-testid=format!("tune-row-{}", f.key)>
            <th scope="row">
                <input
                    type="checkbox"
                    id=id.clone()
                    data-testid=format!("tune-free-{}", f.key)
                    prop:checked=move || choice.get().free
                    on:change=move |ev| {
                        let on = event_target_checked(&ev);
                        update(Box::new(move |c| c.free = on));
                    }
                />
                <label for=id>{f.label}</label>
            </th>
            <td>
                <input
                    type="text"
                    inputmode="decimal"
                    class="tune-bound"
                    aria-label=format!("{} minimum ({unit})", f.label)
                    data-testid=format!("tune-min-{}", f.key)
                    prop:value=move || choice.get().min
                    on:change=move |ev| {
                        let v = event_target_value(&ev);
                        update(Box::new(move |c| c.min = v));
                    }
                />
            </td>
            <td>
                <input
                    type="text"
                    inputmode="decimal"
                    class="tune-bound"
                    aria-label=format!("{} maximum ({unit})", f.label)
                    data-testid=format!("tune-max-{}", f.key)
                    prop:value=move || choice.get().max
                    on:change=move |ev| {
                        let v = event_target_value(&ev);
                        update(Box::new(move |c| c.max = v));
                    }
                />
            </td>
            <td>{unit}</td>
            <td>
                <select
                    aria-label=format!("{} search scale", f.label)
                    data-testid=format!("tune-scale-{}", f.key)
                    on:change=move |ev| {
                        let log = event_target_value(&ev) == "log";
                        update(Box::new(move |c| c.scale = if log { Scale::Log } else { Scale::Linear }));
                    }
                >
                    <option value="linear" prop:selected=move || choice.get().scale == Scale::Linear>"linear"</option>
                    <option value="log" prop:selected=move || choice.get().scale == Scale::Log>"log"</option>
                </select>
            </td>
        </tr>
    }
}

/// The progress line: evaluations / budget, best objective, ETA, where they run.
fn progress_text(p: &ProgressView) -> String {
    let best = p.best.map_or_else(|| "—".into(), objective_text);
    let eta = p
        .eta
        .map_or_else(|| "—".into(), |s| format!("{} s", format_sig(s, 2)));
    let place = match p.place {
        ("workers", n) => format!("{n} tuning worker{}", if n == 1 { "" } else { "s" }),
        ("starting", _) => "tuning workers starting".into(),
        _ => "on the page (no worker)".into(),
    };
    format!(
        "{} / {} evaluations · best {best} · ETA {eta} · {place}",
        p.done, p.budget
    )
}

/// What a finished tune found.
fn summary_view(ts: TuneSession, s: Summary) -> impl IntoView {
    let o = &s.outcome;
    let verdict = match (&o.tuned, s.applied) {
        (Some(_), true) => "Applied as one step: undo brings the gains back.".to_string(),
        (Some(_), false) => {
            "The scenario changed during the tune, so the result was not applied.".to_string()
        }
        (None, _) => "No candidate beat the current gains: the scenario is unchanged.".into(),
    };
    let changes = o
        .tuned
        .as_ref()
        .map(|t| gain_changes(&s.base, t))
        .unwrap_or_default();
    let can_apply = o.tuned.is_some() && !s.applied;
    view! {
        <div class="tune-result" data-testid="tune-result">
            <p>
                "Objective: "
                <span data-testid="tune-before" data-value=o.before.to_string()>{objective_text(o.before)}</span>
                " → "
                <span data-testid="tune-after" data-value=o.after.to_string()>{objective_text(o.after)}</span>
            </p>
            <ul class="tune-changes" data-testid="tune-changes">
                {changes
                    .into_iter()
                    .map(|(f, a, b)| {
                        view! {
                            <li>
                                {format!(
                                    "{}: {} → {} {}",
                                    f.label,
                                    format_number(a),
                                    format_number(b),
                                    f.unit,
                                )}
                            </li>
                        }
                    })
                    .collect_view()}
            </ul>
            <p class="hint" data-testid="tune-verdict">{verdict}</p>
            <button type="button" data-testid="tune-apply" hidden=!can_apply on:click=move |_| ts.apply_anyway()>
                "Apply the tuned gains"
            </button>
        </div>
    }
}

fn draw_curve(canvas: NodeRef<html::Canvas>, p: &ProgressView, pal: &Palette) {
    let Some(el) = canvas.get_untracked() else {
        return;
    };
    let Some(surf) = canvas_size::fit(&el) else {
        return;
    };
    let points: Vec<(f64, f64)> = p
        .curve
        .iter()
        .filter(|(_, v)| *v < COMPLETED_CAP)
        .map(|&(n, v)| (n, v * 1e6))
        .collect();
    let series = [Series {
        color: pal.series[0],
        dashed: false,
        points,
    }];
    let window = TimeWindow::new(0.0, (p.budget as f64).max(1.0));
    if let Err(e) = timeseries::draw(&el, &surf, window, "evals", &series, pal) {
        leptos::logging::error!("tune plot failed: {e}");
    }
}

/// The tune tab.
#[component]
pub fn TunePanel() -> impl IntoView {
    let st = expect_context::<AppState>();
    let ts = TuneSession::new(st);
    let fs = FairSession::new(st);
    let canvas = NodeRef::<html::Canvas>::new();
    let paths = Memo::new(move |_| st.scenario.with(free_paths));
    let running = move || ts.running();
    let busy = move || ts.running() || fs.running();
    let set = move |f: Box<dyn FnOnce(&mut crate::tuning::TuneSettings)>| ts.settings.update(f);

    // At most one redraw per frame, however fast the evaluations come back.
    let frame_pending = StoredValue::new(false);
    Effect::new(move |_| {
        st.view.layout_tick.track();
        st.theme.current.track();
        ts.progress.track();
        if frame_pending.get_value() {
            return;
        }
        frame_pending.set_value(true);
        request_animation_frame(move || {
            frame_pending.set_value(false);
            let pal = Palette::of(st.theme.current.get_untracked());
            ts.progress.with_untracked(|p| {
                if p.budget > 0 {
                    draw_curve(canvas, p, &pal);
                }
            });
        });
    });

    let status_text = move || match ts.status.get() {
        Status::Idle => String::new(),
        Status::Refused(e) => format!("Not started: {e}."),
        Status::Running => "Tuning…".into(),
        Status::Cancelled => "Cancelled: the scenario is as it was.".into(),
        Status::Failed(e) => format!("The tune failed: {e}. The scenario is as it was."),
        Status::Done(_) => "Done.".into(),
    };

    view! {
        <div class="panel-body tune-panel">
            <p class="hint">
                "Searches the free gains (CMA-ES) for the lowest objective over the training contours and plants, on this scenario's run length. Evaluations run in background workers; editing keeps working."
            </p>
            <table class="tune-gains">
                <caption>"Free gains and their search ranges"</caption>
                <thead>
                    <tr>
                        <th scope="col">"Gain"</th>
                        <th scope="col">"Min"</th>
                        <th scope="col">"Max"</th>
                        <th scope="col">"Unit"</th>
                        <th scope="col">"Scale"</th>
                    </tr>
                </thead>
                <tbody>
                    {move || {
                        paths
                            .get()
                            .into_iter()
                            .filter_map(field_of)
                            .map(|f| gain_row(st, ts, f))
                            .collect_view()
                    }}
                </tbody>
            </table>
            <div class="field-grid">
                <div class="field">
                    <label for="tune-index">"Objective"</label>
                    <select
                        id="tune-index"
                        data-testid="tune-index"
                        on:change=move |ev| {
                            let v = event_target_value(&ev);
                            if let Some((ix, _)) = INDICES.iter().find(|(ix, _)| ix.id() == v) {
                                let ix = *ix;
                                set(Box::new(move |t| t.index = ix));
                            }
                        }
                    >
                        {INDICES
                            .iter()
                            .map(|&(ix, label)| {
                                view! {
                                    <option value=ix.id() prop:selected=move || ts.settings.with(|t| t.index == ix)>
                                        {label}
                                    </option>
                                }
                            })
                            .collect_view()}
                    </select>
                </div>
                <div class="field">
                    <label for="tune-aggregate">"Over contours × plants"</label>
                    <select
                        id="tune-aggregate"
                        data-testid="tune-aggregate"
                        on:change=move |ev| {
                            let worst = event_target_value(&ev) == "worst";
                            set(Box::new(move |t| t.aggregate = if worst { Aggregate::Worst } else { Aggregate::Mean }));
                        }
                    >
                        <option value="mean" prop:selected=move || ts.settings.with(|t| t.aggregate == Aggregate::Mean)>"mean"</option>
                        <option value="worst" prop:selected=move || ts.settings.with(|t| t.aggregate == Aggregate::Worst)>"worst"</option>
                    </select>
                </div>
                <div class="field">
                    <label for="tune-plants">"Plants"</label>
                    <select
                        id="tune-plants"
                        data-testid="tune-plants"
                        on:change=move |ev| {
                            let robust = event_target_value(&ev) == "robust";
                            set(Box::new(move |t| t.plants = if robust { PlantSet::Robust } else { PlantSet::Nominal }));
                        }
                    >
                        <option value="nominal" prop:selected=move || ts.settings.with(|t| t.plants == PlantSet::Nominal)>"nominal"</option>
                        <option value="robust" prop:selected=move || ts.settings.with(|t| t.plants == PlantSet::Robust)>
                            "robust (nominal + 7 variants)"
                        </option>
                    </select>
                </div>
                <div class="field">
                    <label for="tune-budget">"Budget (evaluations)"</label>
                    <input
                        type="text"
                        inputmode="numeric"
                        id="tune-budget"
                        data-testid="tune-budget"
                        prop:value=move || ts.settings.with(|t| t.budget.clone())
                        on:change=move |ev| {
                            let v = event_target_value(&ev);
                            set(Box::new(move |t| t.budget = v));
                        }
                    />
                </div>
                <div class="field">
                    <label for="tune-seed">"Seed"</label>
                    <input
                        type="text"
                        inputmode="numeric"
                        id="tune-seed"
                        data-testid="tune-seed"
                        prop:value=move || ts.settings.with(|t| t.seed.clone())
                        on:change=move |ev| {
                            let v = event_target_value(&ev);
                            set(Box::new(move |t| t.seed = v));
                        }
                    />
                </div>
            </div>
            <fieldset>
                <legend>"Training contours"</legend>
                <div class="check-row">
                    {ContourPreset::ALL
                        .into_iter()
                        .enumerate()
                        .map(|(i, p)| {
                            let id = format!("tune-contour-{}", p.name());
                            view! {
                                <span class="check">
                                    <input
                                        type="checkbox"
                                        id=id.clone()
                                        data-testid=id.clone()
                                        prop:checked=move || ts.settings.with(|t| t.contours[i])
                                        on:change=move |ev| {
                                            let on = event_target_checked(&ev);
                                            set(Box::new(move |t| t.contours[i] = on));
                                        }
                                    />
                                    <label for=id>{p.name()}</label>
                                </span>
                            }
                        })
                        .collect_view()}
                </div>
            </fieldset>
            <div class="button-row">
                <button type="button" class="primary" data-testid="tune-start" disabled=busy on:click=move |_| ts.start()>
                    "Start"
                </button>
                <button type="button" data-testid="tune-cancel" disabled=move || !running() on:click=move |_| ts.cancel()>
                    "Cancel"
                </button>
            </div>
            <p
                class="tune-status"
                class:error=move || matches!(ts.status.get(), Status::Refused(_) | Status::Failed(_))
                data-testid="tune-status"
                data-state=move || ts.status.get().id()
                role="status"
            >
                {status_text}
            </p>
            <div class="tune-progress" hidden=move || ts.progress.with(|p| p.budget == 0)>
                <progress
                    data-testid="tune-progress"
                    aria-label="Tune progress"
                    max=move || ts.progress.with(|p| p.budget.max(1))
                    prop:value=move || ts.progress.with(|p| p.done)
                    data-done=move || ts.progress.with(|p| p.done)
                ></progress>
                <p class="hint" data-testid="tune-progress-text">{move || ts.progress.with(progress_text)}</p>
                <div class="canvas-wrap plot">
                    <canvas
                        node_ref=canvas
                        data-testid="tune-canvas"
                        role="img"
                        aria-label="Best objective (µm) against evaluations"
                    ></canvas>
                </div>
            </div>
            {move || match ts.status.get() {
                Status::Done(s) => Some(summary_view(ts, *s)),
                _ => None,
            }}
            <FairSection ts=ts fs=fs />
            <RobustnessSection />
        </div>
    }
}
