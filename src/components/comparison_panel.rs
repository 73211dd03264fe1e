//! Comparison: pin a run as the baseline (overlaid on the plots, differences of every
//! index), and the paper's one-click comparison of conventional CMAC SMC and DFCMACSMC on
//! the current scenario.

use std::sync::Arc;

use leptos::html;
use leptos::prelude::*;
use xytune_core::scenario::ControllerKind;

use crate::io;
use crate::metric_display::{diverged, format_change, format_percent, improvement, INDICES};
use crate::scenario_diff::differences;

/// Most differences listed under the baseline.
const MAX_DIFFERENCES: usize = 12;
use crate::notice::NoticeKind;
use crate::plots::canvas_size;
use crate::plots::decimate;
use crate::plots::palette::{css, Palette};
use crate::plots::timeseries::{self, Series};
use crate::plots::transform::TimeWindow;
use crate::run::{paper_comparison, PaperComparison};
use crate::state::AppState;

/// The comparison card.
#[component]
pub fn ComparisonPanel() -> impl IntoView {
    let st = expect_context::<AppState>();
    let canvas = NodeRef::<html::Canvas>::new();

    let run_paper = move |_| {
        paper_comparison(&st.scenario.get_untracked(), move |r| match r {
            Ok(c) => st.overlays.comparison.set(Some(Arc::new(c))),
            Err(e) => st.report(
                NoticeKind::Edit,
                format!("The paper comparison failed: {e}."),
            ),
        });
    };
    let outdated = move || {
        let Some(c) = st.overlays.comparison.get() else {
            return false;
        };
        st.scenario.with(|s| {
            s.clone().with_controller(ControllerKind::CmacSmc)
                != c.scenario.clone().with_controller(ControllerKind::CmacSmc)
        })
    };

    Effect::new(move |_| {
        st.view.layout_tick.track();
        let pal = Palette::of(st.theme.current.get());
        let Some(c) = st.overlays.comparison.get() else {
            return;
        };
        // One frame later: the card has un-hidden the canvas by then.
        request_animation_frame(move || draw_paper(canvas, &c, &pal));
    });
    let baseline_view = move || {
        let base = st.overlays.baseline.get()?;
        // Built once per baseline; each row's cells follow the current run's indices.
        let rows = INDICES
            .iter()
            .map(|ix| {
                let b = base.metrics().map(|m| ix.value(&m));
                let base_diverged = diverged(base.health().as_deref());
                let cells = Memo::new(move |_| match (b, st.metrics.get().map(|m| ix.value(&m))) {
                    (Some(b), Some(c)) => (
                        ix.format_value(c),
                        ix.format_delta(c - b),
                        if base_diverged || st.run.with(|r| diverged(r.as_ref().ok().and_then(|r| r.health()).as_deref())) {
                            "— (diverged)".into()
                        } else {
                            format_change(b, c).unwrap_or_else(|| "—".into())
                        },
                        if c < b { "better" } else if c > b { "worse" } else { "" },
                    ),
                    (_, c) => (c.map_or_else(|| "—".into(), |c| ix.format_value(c)), "—".into(), "—".into(), ""),
                });
                let b_text = b.map_or_else(|| "—".into(), |b| ix.format_value(b));
                view! {
                    <tr>
                        <th scope="row">{ix.label}</th>
                        <td>{b_text}</td>
                        <td>{move || cells.get().0}</td>
                        <td class=move || cells.get().3 data-testid=format!("baseline-delta-{}", ix.id)>
                            {move || cells.get().1}
                        </td>
                        <td class=move || cells.get().3>{move || cells.get().2}</td>
                    </tr>
                }
            })
            .collect_view();
        Some(view! {
            <p class="hint" data-testid="baseline-label">
                {format!("Baseline: {} — {}", base.scenario.controller.label(), base.scenario.name)}
            </p>
            {
                let base_scenario = base.scenario.clone();
                move || {
                    let d = st.scenario.with(|s| differences(&base_scenario, s));
                    let n = d.len();
                    let shown: Vec<String> = d.into_iter().take(MAX_DIFFERENCES).collect();
                    view! {
                        <div class="baseline-diff" data-testid="baseline-diff" data-count=n>
                            <span class="hint">
                                {if n == 0 {
                                    "Same scenario as the baseline.".to_string()
                                } else {
                                    format!("Changed since the baseline ({n}):")
                                }}
                            </span>
                            <ul>
                                {shown.into_iter().map(|l| view! { <li>{l}</li> }).collect_view()}
                                {(n > MAX_DIFFERENCES).then(|| view! { <li>{format!("and {} more", n - MAX_DIFFERENCES)}</li> })}
                            </ul>
                        </div>
                    }
                }
            }
            <table class="data-table" data-testid="baseline-table">
                <thead>
                    <tr>
                        <th scope="col">"Index"</th>
                        <th scope="col">"Baseline"</th>
                        <th scope="col">"Current"</th>
                        <th scope="col">"Δ"</th>
                        <th scope="col">"Δ %"</th>
                    </tr>
                </thead>
                <tbody>{rows}</tbody>
            </table>
        })
    };

    let paper_view = move || {
        let c = st.overlays.comparison.get()?;
        let pal = Palette::of(st.theme.current.get());
        // Both are scored before the comparison is handed over. A diverged run is not
        // compared: "improvement" between two failures means nothing.
        let gone: Vec<&str> = [("CMAC SMC", &c.cmac), ("DFCMACSMC", &c.dfc)]
            .into_iter()
            .filter(|(_, r)| diverged(r.health_untracked().as_deref()))
            .map(|(name, _)| name)
            .collect();
        let refused = !gone.is_empty();
        let refusal = refused.then(|| {
            format!(
                "{} diverged (tracking error over 1 mm or still growing): no improvement is claimed.",
                gone.join(" and ")
            )
        });
        let rows = INDICES
            .iter()
            .map(|ix| {
                let a = c.cmac.metrics().map_or(f64::NAN, |m| ix.value(&m));
                let b = c.dfc.metrics().map_or(f64::NAN, |m| ix.value(&m));
                let imp = if refused { None } else { improvement(a, b) };
                let class = match imp {
                    Some(p) if p > 0.0 => "better",
                    Some(p) if p < 0.0 => "worse",
                    _ => "",
                };
                view! {
                    <tr>
                        <th scope="row">{ix.label}</th>
                        <td>{ix.format_value(a)}</td>
                        <td>{ix.format_value(b)}</td>
                        <td class=class data-testid=format!("improve-{}", ix.id)>
                            {imp.map(format_percent).unwrap_or_else(|| if refused { "— (diverged)".into() } else { "—".into() })}
                        </td>
                    </tr>
                }
            })
            .collect_view();
        Some(view! {
            <p class="hint error" data-testid="paper-refusal" hidden=!refused>{refusal}</p>
            <p class="hint stale" hidden=move || !outdated()>
                "The scenario changed since this comparison: run it again to update."
            </p>
            <table class="data-table" data-testid="paper-table">
                <thead>
                    <tr>
                        <th scope="col">"Index"</th>
                        <th scope="col">"CMAC SMC"</th>
                        <th scope="col">"DFCMACSMC"</th>
                        <th scope="col">"Improvement"</th>
                    </tr>
                </thead>
                <tbody>{rows}</tbody>
            </table>
            <div class="legend" aria-hidden="true">
                <span class="legend-item static">
                    <span class="swatch" style=format!("background:{}", css(pal.series[1]))></span>
                    "|E| CMAC SMC (µm)"
                </span>
                <span class="legend-item static">
                    <span class="swatch" style=format!("background:{}", css(pal.series[0]))></span>
                    "|E| DFCMACSMC (µm)"
                </span>
            </div>
        })
    };

    view! {
        <section class="card compare-card" aria-labelledby="compare-title">
            <div class="card-head">
                <h2 id="compare-title">"Comparison"</h2>
                <div class="button-row">
                    <button type="button" data-testid="pin-baseline" on:click=move |_| st.pin_baseline()>
                        "Pin run as baseline"
                    </button>
                    <button
                        type="button"
                        data-testid="clear-baseline"
                        disabled=move || st.overlays.baseline.get().is_none()
                        on:click=move |_| st.overlays.baseline.set(None)
                    >
                        "Clear baseline"
                    </button>
                    <button type="button" class="primary" data-testid="paper-compare" on:click=run_paper>
                        "Paper comparison"
                    </button>
                </div>
            </div>
            <div class="compare-body">
                <div class="compare-col" data-testid="baseline-panel">
                    <h3>"Baseline"</h3>
                    {move || {
                        if st.overlays.baseline.get().is_none() {
                            Some(view! {
                                <p class="hint">"Pin a run to overlay it on the plots and compare every index."</p>
                            })
                        } else {
                            None
                        }
                    }}
                    {baseline_view}
                </div>
                <div class="compare-col" data-testid="paper-panel">
                    <div class="card-head">
                        <h3>"Conventional CMAC SMC vs DFCMACSMC"</h3>
                        <button
                            type="button"
                            class="ghost small"
                            data-testid="png-paper"
                            title="Download the comparison chart as PNG"
                            hidden=move || st.overlays.comparison.get().is_none()
                            on:click=move |_| {
                                if let Some(el) = canvas.get_untracked() {
                                    if let Err(e) = io::save_png(&el, "paper-comparison") {
                                        st.report(NoticeKind::Import, e);
                                    }
                                }
                            }
                        >
                            "PNG"
                        </button>
                    </div>
                    {move || {
                        if st.overlays.comparison.get().is_none() {
                            Some(view! {
                                <p class="hint">"Runs both controllers on the current scenario and reports the improvement of DFCMACSMC."</p>
                            })
                        } else {
                            None
                        }
                    }}
                    {paper_view}
                    <div class="canvas-wrap plot" hidden=move || st.overlays.comparison.get().is_none()>
                        <canvas node_ref=canvas data-testid="paper-canvas" role="img" aria-label="Tracking error of both controllers over time"></canvas>
                    </div>
                </div>
            </div>
        </section>
    }
}

fn draw_paper(canvas: NodeRef<html::Canvas>, c: &PaperComparison, pal: &Palette) {
    let Some(el) = canvas.get_untracked() else {
        return;
    };
    let Some(surf) = canvas_size::fit(&el) else {
        return;
    };
    let tr = [&c.cmac.trace, &c.dfc.trace];
    let end = tr[0].t.last().copied().unwrap_or(1.0);
    let window = TimeWindow::new(tr[0].t.first().copied().unwrap_or(0.0), end);
    let cols = timeseries::area(&surf).width.round() as usize;
    let series: Vec<Series> = tr
        .iter()
        .zip([pal.series[1], pal.series[0]])
        .map(|(t, color)| Series {
            color,
            dashed: false,
            points: decimate::min_max(
                &t.t,
                |i| t.ex[i].hypot(t.ey[i]) * 1e6,
                window.t0,
                window.t1,
                cols,
            ),
        })
        .collect();
    if let Err(e) = timeseries::draw(&el, &surf, window, "s", &series, pal) {
        leptos::logging::error!("comparison plot failed: {e}");
    }
}
