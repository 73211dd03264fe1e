//! The Tune tab's "Robustness" section: a Monte-Carlo study of the current scenario over a
//! spread of the plant ([`crate::robustness_session`]), each controller's distribution of
//! ATE and of the largest contour error as empirical CDFs, the statistics, "Open" for each
//! controller's worst run, and the results as CSV.

use leptos::html;
use leptos::prelude::*;
use xytune_core::scenario::ControllerKind;

use crate::fields::format_sig;
use crate::io;
use crate::notice::NoticeKind;
use crate::plots::canvas_size;
use crate::plots::palette::{css, Palette};
use crate::plots::timeseries::{self, Series};
use crate::plots::transform::TimeWindow;
use crate::robustness::{cdf_points, csv, spreads, RobustnessSettings, Spread};
use crate::robustness_session::{StudySession, StudyStatus};
use crate::state::AppState;

fn um(v: f64) -> String {
    if v.is_finite() {
        format_sig(v, 3)
    } else {
        "—".into()
    }
}

/// Draw each controller's CDF of `values` (µm) on `canvas`.
fn draw_cdf(
    canvas: NodeRef<html::Canvas>,
    spreads: &[Spread],
    values: fn(&Spread) -> &[f64],
    pal: &Palette,
) {
    let Some(el) = canvas.get_untracked() else {
        return;
    };
    let Some(surf) = canvas_size::fit(&el) else {
        return;
    };
    let all = spreads.iter().flat_map(|s| values(s).iter().copied());
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return;
    }
    let pad = ((hi - lo) * 0.03).max(hi.abs() * 1e-3).max(1e-9);
    let series: Vec<Series> = spreads
        .iter()
        .map(|s| Series {
            color: pal.series[series_of(s.controller)],
            dashed: false,
            points: cdf_points(values(s)),
        })
        .collect();
    if let Err(e) = timeseries::draw(
        &el,
        &surf,
        TimeWindow::new(lo - pad, hi + pad),
        "µm",
        &series,
        pal,
    ) {
        leptos::logging::error!("robustness plot failed: {e}");
    }
}

/// The palette series of a controller (the same in both plots and the legend).
fn series_of(c: ControllerKind) -> usize {
    ControllerKind::ALL
        .iter()
        .position(|k| *k == c)
        .unwrap_or(0)
}

fn text_field(
    ss: StudySession,
    id: &'static str,
    label: &'static str,
    unit: &'static str,
    get: fn(&RobustnessSettings) -> String,
    set: fn(&mut RobustnessSettings, String),
) -> impl IntoView {
    view! {
        <div class="field">
            <label for=id>{label}</label>
            <div class="field-row">
                <div class="field-input">
                    <input
                        id=id
                        type="text"
                        inputmode="decimal"
                        autocomplete="off"
                        data-testid=id
                        prop:value=move || ss.settings.with(get)
                        on:change=move |ev| {
                            let v = event_target_value(&ev);
                            ss.settings.update(|t| set(t, v));
                        }
                    />
                    {(!unit.is_empty()).then(|| view! { <span class="unit">{unit}</span> })}
                </div>
            </div>
        </div>
    }
}

fn table_view(ss: StudySession, spreads: Vec<Spread>) -> impl IntoView {
    let rows = spreads
        .into_iter()
        .map(|s| {
            let id = s.controller.id();
            let worst = s.worst_run;
            let diverged = if s.diverged > 0 { format!("{} of {}", s.diverged, s.runs) } else { "0".into() };
            view! {
                <tr data-testid=format!("robust-row-{id}") data-p95=s.ate[1].to_string() data-runs=s.runs>
                    <th scope="row">
                        <span class="swatch" style=move || format!("background:{}", css(Palette::of(expect_context::<AppState>().theme.current.get()).series[series_of(s.controller)]))></span>
                        {s.controller.label()}
                    </th>
                    <td>{um(s.ate[0])}</td>
                    <td>{um(s.ate[1])}</td>
                    <td>{um(s.ate[2])}</td>
                    <td>{um(s.contour_max[1])}</td>
                    <td>{um(s.contour_max[2])}</td>
                    <td data-testid=format!("robust-diverged-{id}")>{diverged}</td>
                    <td>
                        <button
                            type="button"
                            data-testid=format!("robust-open-{id}")
                            disabled=worst.is_none()
                            title="Make this controller's worst run (largest ATE) the current scenario: one undoable step"
                            on:click=move |_| {
                                if let Some(r) = worst {
                                    ss.open(r);
                                }
                            }
                        >
                            "Open worst"
                        </button>
                    </td>
                </tr>
            }
        })
        .collect_view();
    view! {
        <div class="table-scroll">
            <table class="fair-table" data-testid="robust-table">
                <caption>"ATE and largest contour error, µm, over the samples"</caption>
                <thead>
                    <tr>
                        <th scope="col">"Controller"</th>
                        <th scope="col">"ATE median"</th>
                        <th scope="col">"p95"</th>
                        <th scope="col">"worst"</th>
                        <th scope="col">"max contour p95"</th>
                        <th scope="col">"worst"</th>
                        <th scope="col">"over 1 mm"</th>
                        <th scope="col"><span class="visually-hidden">"Open"</span></th>
                    </tr>
                </thead>
                <tbody>{rows}</tbody>
            </table>
        </div>
    }
}

/// One distribution's plot: `title`, a PNG button (saved as `file`), the canvas
/// (`robust-cdf-{id}`, of `what`).
fn cdf_block(
    canvas: NodeRef<html::Canvas>,
    title: &'static str,
    id: &'static str,
    what: &'static str,
    file: &'static str,
    save: impl Fn(NodeRef<html::Canvas>, &'static str) + Copy + 'static,
) -> impl IntoView {
    view! {
        <div>
            <div class="card-head">
                <h4>{title}</h4>
                <button type="button" class="ghost small" data-testid=format!("robust-png-{id}") on:click=move |_| save(canvas, file)>"PNG"</button>
            </div>
            <div class="canvas-wrap plot">
                <canvas
                    node_ref=canvas
                    data-testid=format!("robust-cdf-{id}")
                    role="img"
                    aria-label=format!("Empirical CDF of {what} of each controller over the plants")
                ></canvas>
            </div>
        </div>
    }
}

/// The robustness study of the current scenario.
#[component]
pub fn RobustnessSection() -> impl IntoView {
    let st = expect_context::<AppState>();
    let ss = StudySession::new(st);
    let ate_canvas = NodeRef::<html::Canvas>::new();
    let cmax_canvas = NodeRef::<html::Canvas>::new();
    let spread = Memo::new(move |_| {
        let study = ss.study.get()?;
        ss.samples
            .with(|v| (!v.is_empty()).then(|| spreads(&study, v)))
    });
    // Redrawn once per frame however many runs arrive in it (the pool can deliver dozens).
    let frame_pending = StoredValue::new(false);
    Effect::new(move |_| {
        st.view.layout_tick.track();
        st.theme.current.track();
        spread.track();
        if frame_pending.get_value() {
            return;
        }
        frame_pending.set_value(true);
        request_animation_frame(move || {
            frame_pending.set_value(false);
            let pal = Palette::of(st.theme.current.get_untracked());
            if let Some(sp) = spread.get_untracked() {
                draw_cdf(ate_canvas, &sp, |s| &s.ate_sorted, &pal);
                draw_cdf(cmax_canvas, &sp, |s| &s.contour_max_sorted, &pal);
            }
        });
    });
    let status_text = move || match ss.status.get() {
        StudyStatus::Idle => String::new(),
        StudyStatus::Refused(e) => format!("Not started: {e}."),
        StudyStatus::Running => "Running…".into(),
        StudyStatus::Cancelled => "Cancelled: the runs made so far are shown.".into(),
        StudyStatus::Done => "Done. The scenario is unchanged until you open a run.".into(),
    };
    let done = move || ss.samples.with(Vec::len);
    let progress_text = move || {
        let eta = ss
            .eta
            .get()
            .map_or_else(|| "—".into(), |s| format!("{} s", format_sig(s, 2)));
        format!("{} / {} runs · ETA {eta}", done(), ss.total())
    };
    let save = move |canvas: NodeRef<html::Canvas>, name: &'static str| {
        if let Some(el) = canvas.get_untracked() {
            if let Err(e) = io::save_png(&el, name) {
                st.report(NoticeKind::Import, e);
            }
        }
    };
    let export = move |_| {
        let text = ss
            .study
            .with_untracked(|s| s.as_ref().map(|s| ss.samples.with_untracked(|v| csv(s, v))));
        if let Some(text) = text {
            if let Err(e) = io::download_text("robustness.csv", "text/csv", &text) {
                st.report(NoticeKind::Import, e);
            }
        }
    };
    let controllers = ControllerKind::ALL
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let id = format!("robust-controller-{}", c.id());
            view! {
                <label class="check">
                    <input
                        type="checkbox"
                        data-testid=id
                        prop:checked=move || ss.settings.with(|t| t.controllers[i])
                        on:change=move |ev| {
                            let on = event_target_checked(&ev);
                            ss.settings.update(|t| t.controllers[i] = on);
                        }
                    />
                    {c.label()}
                </label>
            }
        })
        .collect_view();
    let legend = move || {
        let pal = Palette::of(st.theme.current.get());
        spread.get().map(|sp| {
            sp.iter()
                .map(|s| {
                    let style = format!("background:{}", css(pal.series[series_of(s.controller)]));
                    view! {
                        <span class="legend-item">
                            <span class="swatch" style=style></span>
                            <span>{s.controller.label()}</span>
                        </span>
                    }
                })
                .collect_view()
        })
    };
    let open_error = move || ss.open_error.get();
    view! {
        <section class="robust-section" aria-labelledby="robust-heading" data-testid="robust-section" data-state=move || ss.status.get().id()>
            <h3 id="robust-heading">"Robustness"</h3>
            <p class="hint">
                "Runs the current scenario on N plants drawn uniformly within ± the spreads of the simulated plant's mass, friction and force constant over the controllers' model (plant.mismatch.*), with each controller chosen; every controller meets the same plants. The same study runs natively: xytune study run (docs/studies.md)."
            </p>
            <div class="field-grid">
                {text_field(ss, "robust-mass", "Mass ±", "%", |t| t.mass.clone(), |t, v| t.mass = v)}
                {text_field(ss, "robust-friction", "Friction ±", "%", |t| t.friction.clone(), |t, v| t.friction = v)}
                {text_field(ss, "robust-kt", "K_t ±", "%", |t| t.kt.clone(), |t, v| t.kt = v)}
                {text_field(ss, "robust-samples", "Samples N", "", |t| t.samples.clone(), |t, v| t.samples = v)}
            </div>
            <div class="check-row" role="group" aria-label="Controllers of the study">{controllers}</div>
            <div class="button-row">
                <button type="button" class="primary" data-testid="robust-start" disabled=move || ss.running() on:click=move |_| ss.start()>
                    "Run study"
                </button>
                <button type="button" data-testid="robust-cancel" disabled=move || !ss.running() on:click=move |_| ss.cancel()>
                    "Cancel"
                </button>
                <button type="button" data-testid="robust-csv" disabled=move || done() == 0 on:click=export>
                    "Export CSV"
                </button>
            </div>
            <p class="tune-status" class:error=move || matches!(ss.status.get(), StudyStatus::Refused(_)) data-testid="robust-status" data-state=move || ss.status.get().id() role="status">
                {status_text}
            </p>
            <div class="tune-progress" hidden=move || ss.total() == 0>
                <progress
                    data-testid="robust-progress"
                    aria-label="Robustness study progress"
                    max=move || ss.total().max(1)
                    prop:value=done
                    data-done=done
                ></progress>
                <p class="hint" data-testid="robust-progress-text">{progress_text}</p>
            </div>
            <p class="tune-status error" role="alert" hidden=move || open_error().is_none()>{open_error}</p>
            <div hidden=move || spread.with(Option::is_none)>
                <div class="legend">{legend}</div>
                <div class="robust-plots">
                    {cdf_block(ate_canvas, "ATE (µm): fraction of plants at or below", "ate", "the ATE", "robustness-ate", save)}
                    {cdf_block(cmax_canvas, "Largest contour error (µm)", "contour", "the largest contour error", "robustness-contour-max", save)}
                </div>
                {move || spread.get().map(|sp| table_view(ss, sp))}
            </div>
        </section>
    }
}
