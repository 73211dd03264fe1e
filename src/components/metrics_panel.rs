//! The performance indices of the current run, with differences to the pinned baseline.

use leptos::prelude::*;

use crate::fields::format_sig;
use crate::metric_display::{controller_lines, format_percent, improvement, INDICES};
use crate::state::AppState;

/// The metrics card.
#[component]
pub fn MetricsPanel() -> impl IntoView {
    let st = expect_context::<AppState>();
    let shown = st.metrics;
    let summary = move || {
        st.run.with(|r| match r {
            Ok(run) => format!(
                "{} · {} samples · {} s",
                run.scenario.controller.label(),
                run.trace.len(),
                format_sig(run.scenario.duration, 4)
            ),
            Err(e) => format!("The run failed: {e}"),
        })
    };
    // Whether the network is doing anything, per axis (see `xytune_core::diagnostics`).
    let controller = move || {
        let d = st
            .run
            .with(|r| r.as_ref().ok().and_then(|run| run.diagnostics()))?;
        let axes = controller_lines(&d)
            .into_iter()
            .map(|(id, label, network, terms)| {
                view! {
                    <div class="diag-axis" data-testid=format!("diagnostics-{id}")>
                        <span class="diag-name">{label}</span>
                        {network.map(|n| view! { <span class="diag-line">"network " {n}</span> })}
                        <span class="diag-line">"terms " {terms}</span>
                    </div>
                }
            })
            .collect_view();
        Some(view! {
            <div class="diagnostics" data-testid="controller-diagnostics"
                title="Visited share of the network's input range (z = e/e_range, ė/edot_range), distinct hypercubes activated, mean effective adaptation gain Σξ², samples outside the boundary layer, and each term's share of the summed RMS of the command terms">
                <h3 class="diag-title">"Controller"</h3>
                {axes}
            </div>
        })
    };
    view! {
        <section class="card metrics-card" aria-labelledby="metrics-title">
            <div class="card-head">
                <h2 id="metrics-title">"Performance"</h2>
                <span class="muted" data-testid="run-summary">{summary}</span>
                <span
                    class="run-status"
                    class:slow=move || st.progress.slow.get()
                    data-testid="run-status"
                    data-running=move || st.progress.running.get().to_string()
                    data-runner=move || {
                        st.run.with(|r| match r {
                            Ok(run) if run.in_worker => "worker",
                            _ => "page",
                        })
                    }
                >
                    {move || st.progress.slow.get().then_some("updating…")}
                </span>
            </div>
            // A description list: each index's name (dt) and its value with the difference
            // to the baseline (dd), which is how a screen reader pairs them.
            <dl class="metrics-grid" class:updating=move || st.progress.slow.get()>
                {INDICES
                    .iter()
                    .map(|ix| {
                        let value = move || shown.get().map_or_else(|| "—".into(), |m| ix.format(&m));
                        let delta = move || {
                            let b = ix.value(&st.overlays.baseline.get()?.metrics()?);
                            let c = ix.value(&shown.get()?);
                            let pct = improvement(b, c).map(|p| format!(" ({})", format_percent(-p))).unwrap_or_default();
                            let class = if c < b { "delta better" } else if c > b { "delta worse" } else { "delta" };
                            Some(view! {
                                <span class=class data-testid=format!("delta-{}", ix.id)>
                                    {format!("{}{pct} vs baseline", ix.format_delta(c - b))}
                                </span>
                            })
                        };
                        // Full precision for tools and tests (the text is rounded).
                        let exact = move || shown.get().map(|m| ix.value(&m).to_string()).unwrap_or_default();
                        view! {
                            <div class="metric" title=ix.help>
                                <dt class="metric-label">{ix.label}</dt>
                                <dd>
                                    <span class="metric-value" data-testid=format!("metric-{}", ix.id) data-value=exact>
                                        {value}
                                    </span>
                                    {delta}
                                </dd>
                            </div>
                        }
                    })
                    .collect_view()}
            </dl>
            {controller}
        </section>
    }
}
