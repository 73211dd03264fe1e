//! The Tune tab's "Fair comparison" section: runs `xytune reproduce --fair` on the current
//! scenario ([`crate::fair_session`]) with the panel's budget, seed, objective, training
//! contours and plants, and shows every controller's ATE on the four contours (held-out
//! ones starred), the ablation, and an "Apply" per row.

use leptos::prelude::*;
use xytune_core::nurbs::ContourPreset;
use xytune_core::tune::fair::{FairTable, Row, ABLATION};

use crate::fair::phase_text;
use crate::fair_session::{FairProgress, FairSession, FairStatus};
use crate::fields::format_sig;
use crate::tune_session::TuneSession;
use crate::tuning::objective_text;

fn um(v: f64) -> String {
    if v.is_finite() {
        format_sig(v * 1e6, 3)
    } else {
        "—".into()
    }
}

fn progress_text(p: &FairProgress) -> String {
    let eta = p
        .eta
        .map_or_else(|| "—".into(), |s| format!("{} s", format_sig(s, 2)));
    let best = p
        .best
        .map_or_else(String::new, |b| format!(" · best {}", objective_text(b)));
    format!(
        "{} / {} evaluations · {}{best} · ETA {eta}",
        p.done,
        p.total,
        phase_text(p.phase)
    )
}

/// A row's label short enough for the side panel's table (the full one is its tooltip).
fn short_label(r: &Row, ratio: f64) -> String {
    match r.id.as_str() {
        "dfcmacsmc_active" => "DFCMACSMC, eq. 12".into(),
        ABLATION => format!("Ablation: CMAC, r₁ ×{}", format_sig(ratio, 3)),
        _ => r.label.clone(),
    }
}

fn row_view(fs: FairSession, r: Row, ratio: f64) -> impl IntoView {
    let id = r.id.clone();
    // "Applied" while the current scenario is this row's.
    let st = expect_context::<crate::state::AppState>();
    let mine = fs.row_scenario(&r);
    let applied = Memo::new(move |_| st.scenario.with(|s| *s == mine));
    let failed = r
        .failure
        .as_ref()
        .map(|_| "the scoring run stopped: a state went non-finite or the scenario is invalid");
    view! {
        <tr data-testid=format!("fair-row-{}", r.id) data-ate=r.average_ate().to_string()>
            <th scope="row" title=failed.map_or_else(|| r.label.clone(), |f| format!("{}: {f}", r.label))>
                {short_label(&r, ratio)}
            </th>
            {r
                .scores
                .iter()
                .map(|c| {
                    view! {
                        <td title=format!("TESD {} µm, max contour error {} µm", um(c.tesd), um(c.contour_max))>
                            {um(c.ate)}
                        </td>
                    }
                })
                .collect_view()}
            <td data-testid=format!("fair-average-{}", r.id)>
                <strong>{um(r.average_ate())}</strong>
                {format!(" / {}", um(r.average_tesd()))}
            </td>
            <td>
                <button
                    type="button"
                    data-testid=format!("fair-apply-{}", r.id)
                    disabled=applied
                    on:click=move |_| fs.apply(&id)
                >
                    {move || if applied.get() { "Applied" } else { "Apply" }}
                </button>
            </td>
        </tr>
    }
}

fn table_view(fs: FairSession, t: FairTable) -> impl IntoView {
    let header = ContourPreset::ALL
        .iter()
        .map(|&p| {
            let star = if t.spec.held_out(p) { "*" } else { "" };
            view! { <th scope="col">{format!("{}{star}", p.name())}</th> }
        })
        .collect_view();
    let best = t
        .rows
        .iter()
        .filter(|r| r.average_ate().is_finite())
        .min_by(|a, b| a.average_ate().total_cmp(&b.average_ate()))
        .map(|r| r.label.clone())
        .unwrap_or_else(|| "none (every row failed)".into());
    let ratio = format_sig(t.gain_ratio, 4);
    view! {
        <div class="fair-result" data-testid="fair-result">
            <div class="table-scroll">
                <table class="fair-table" data-testid="fair-table">
                    <caption>"ATE µm (* held out of training); average ATE / TESD µm"</caption>
                    <thead>
                        <tr>
                            <th scope="col">"Controller"</th>
                            {header}
                            <th scope="col">"average"</th>
                            <th scope="col"><span class="visually-hidden">"Apply"</span></th>
                        </tr>
                    </thead>
                    <tbody>{t.rows.into_iter().map(|r| row_view(fs, r, t.gain_ratio)).collect_view()}</tbody>
                </table>
            </div>
            <p class="hint" data-testid="fair-verdict">
                {format!("Lowest average ATE: {best}. The ablation runs the conventional CMAC at DFCMACSMC's tuned gains with r₁ ×{ratio}, DFCMACSMC's effective adaptation gain Σξ² over the binary network's, so only the basis differs. Stability margins: xytune reproduce --fair --scenario FILE.")}
            </p>
        </div>
    }
}

/// The fair comparison `fs`, under the Tune panel whose settings `ts` holds.
#[component]
pub fn FairSection(ts: TuneSession, fs: FairSession) -> impl IntoView {
    let running = move || fs.running();
    let status_text = move || match fs.status.get() {
        FairStatus::Idle => String::new(),
        FairStatus::Refused(e) => format!("Not started: {e}."),
        FairStatus::Running => "Comparing…".into(),
        FairStatus::Cancelled => "Cancelled.".into(),
        FairStatus::Failed(e) => format!("The comparison failed: {e}."),
        FairStatus::Done(_) => "Done. The scenario is unchanged until you apply a row.".into(),
    };
    let apply_error = move || fs.apply_error.get();
    view! {
        <section class="fair-section" aria-labelledby="fair-heading">
            <h3 id="fair-heading">"Fair comparison"</h3>
            <p class="hint">
                "Tunes each controller — CMAC SMC, DFCMACSMC, DFCMACSMC with the paper's association as written, PID+FF — from this scenario with the same optimiser, the budget (per controller), seed, objective, training contours and plants set above; the three CMAC controllers over the same six gains (r₁, c₁, η, Φ, e range, ė range), PID+FF over its six, each a decade either side of its value. Then scores each on the four contours."
            </p>
            <div class="button-row">
                <button
                    type="button"
                    class="primary"
                    data-testid="fair-start"
                    disabled=move || running() || ts.running()
                    on:click=move |_| fs.start(ts.settings.with_untracked(|t| t.fair_spec()))
                >
                    "Fair comparison"
                </button>
                <button type="button" data-testid="fair-cancel" disabled=move || !running() on:click=move |_| fs.cancel()>
                    "Cancel"
                </button>
            </div>
            <p
                class="tune-status"
                class:error=move || matches!(fs.status.get(), FairStatus::Refused(_) | FairStatus::Failed(_))
                data-testid="fair-status"
                data-state=move || fs.status.get().id()
                role="status"
            >
                {status_text}
            </p>
            <div class="tune-progress" hidden=move || fs.progress.with(|p| p.total == 0)>
                <progress
                    data-testid="fair-progress"
                    aria-label="Fair comparison progress"
                    max=move || fs.progress.with(|p| p.total.max(1))
                    prop:value=move || fs.progress.with(|p| p.done)
                    data-done=move || fs.progress.with(|p| p.done)
                ></progress>
                <p class="hint" data-testid="fair-progress-text">{move || fs.progress.with(progress_text)}</p>
            </div>
            <p class="tune-status error" role="alert" hidden=move || apply_error().is_none()>
                {apply_error}
            </p>
            {move || match fs.status.get() {
                FairStatus::Done(d) => Some(table_view(fs, d.0)),
                _ => None,
            }}
        </section>
    }
}
