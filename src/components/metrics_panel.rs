//! The performance indices of the current run, with differences to the pinned baseline,
//! and its health: a strip that stays in view (sticky) while the gains are edited; the
//! controller diagnostics in their own card.

use leptos::prelude::*;

use crate::fields::format_number;
use crate::metric_display::{controller_lines, diverged, format_change, health_summary, INDICES};
use crate::state::AppState;

/// The metrics card.
#[component]
pub fn MetricsPanel() -> impl IntoView {
    let st = expect_context::<AppState>();
    let shown = st.metrics;
    let summary = move || {
        st.run.with(|r| match r {
            Ok(run) => scored_text(&run.scenario, run.trace.len(), run.metrics()),
            Err(e) => format!("The run failed: {e}"),
        })
    };
    // Whether the controller held together (see `xytune_core::health`).
    let health = Memo::new(move |_| {
        st.run
            .with(|r| r.as_ref().ok().and_then(|run| run.health()))
            .map(|h| health_summary(&h))
    });
    let current_diverged = move || {
        st.run
            .with(|r| r.as_ref().ok().and_then(|run| run.health()))
            .is_some_and(|h| diverged(Some(&h)))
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
            <p
                class="health"
                data-testid="run-health"
                data-state=move || health.get().map_or("pending", |h| h.0)
                title="Diverged: tracking error over 1 mm or still growing at the end. Saturating: the command at the drive's current limit in 1 % of the periods or more. Weights at bound: a network weight reached weight_bound. Integrator at clamp: the PID integrator at its limit in 1 % of the periods or more."
            >
                <span class="health-dot" aria-hidden="true"></span>
                {move || health.get().map_or_else(|| "health: …".to_string(), |h| format!("Health: {}", h.1))}
            </p>
            // A description list: each index's name (dt) and its value with the difference
            // to the baseline (dd), which is how a screen reader pairs them.
            <dl class="metrics-grid" class:updating=move || st.progress.slow.get()>
                {INDICES
                    .iter()
                    .map(|ix| {
                        let value = move || shown.get().map_or_else(|| "—".into(), |m| ix.format(&m));
                        let delta = move || {
                            let base = st.overlays.baseline.get()?;
                            let b = ix.value(&base.metrics()?);
                            let c = ix.value(&shown.get()?);
                            // No improvement is claimed against or for a diverged run.
                            let either = current_diverged() || diverged(base.health().as_deref());
                            let pct = if either {
                                " (diverged)".to_string()
                            } else {
                                format_change(b, c).map(|p| format!(" ({p})")).unwrap_or_default()
                            };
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
                                <dd class="metric-def">{ix.defn}</dd>
                            </div>
                        }
                    })
                    .collect_view()}
            </dl>
        </section>
    }
}

/// What the run's indices score, in words: the error E they are built from and the scoring
/// window with its sample count (`scenario.scoring`).
fn scored_text(
    s: &xytune_core::scenario::Scenario,
    samples: usize,
    m: Option<xytune_core::metrics::Metrics>,
) -> String {
    let run_end = samples.saturating_sub(1) as f64 * s.control_period;
    let window = s.scoring_window().unwrap_or_default();
    let from = window.skip;
    let to = window.until.map_or(run_end, |u| u.min(run_end));
    // The run's own count once it is scored (the strip may still show the last run's
    // indices meanwhile); until then what the window will hold, the samples of the trace.
    let scored = m.map_or(samples, |m| m.samples);
    let whole = if s.scoring.is_whole_run() {
        "the whole run".to_string()
    } else if s.scoring.to_path_end {
        "to the end of the path".to_string()
    } else {
        "to the end of the run".to_string()
    };
    format!(
        "E = √(e_x² + e_y²) over {}–{} s: {whole}, {scored} samples",
        format_number(from),
        format_number(to),
    )
}

/// What the controller did, per axis (see `xytune_core::diagnostics`): under the plots,
/// so that the sticky metrics strip stays short.
#[component]
pub fn ControllerDiagnostics() -> impl IntoView {
    let st = expect_context::<AppState>();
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
    move || {
        controller().map(|c| {
            view! { <section class="card diag-card" aria-label="Controller diagnostics">{c}</section> }
        })
    }
}
