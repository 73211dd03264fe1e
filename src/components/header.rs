//! The top bar: title, scenario name, contour preset, controller, sharing, files, theme.

use leptos::prelude::*;
use wasm_bindgen::JsCast as _;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::ControllerKind;
use xytune_core::sim::Trace;

use crate::csv::trace_csv;
use crate::history::Step;
use crate::io;
use crate::notice::NoticeKind;
use crate::run::ImportedLog;
use crate::state::{self, AppState};
use crate::theme::Theme;
use crate::url;

/// Load a dropped or picked file: `.csv` is a run log to overlay, anything else a scenario.
pub fn import_file(st: AppState, file: web_sys::File) {
    leptos::task::spawn_local(async move {
        let name = file.name();
        match io::read_text(file).await {
            Err(e) => st.report(NoticeKind::Import, format!("Import failed: {e}.")),
            Ok(text) => {
                if name.to_ascii_lowercase().ends_with(".csv") {
                    match Trace::from_csv(&text) {
                        Ok(trace) if !trace.is_empty() => {
                            st.overlays
                                .imported
                                .set(Some(std::sync::Arc::new(ImportedLog {
                                    name: name.clone(),
                                    trace,
                                })));
                            st.say(format!("Run log {name} is shown over the plots."));
                        }
                        Ok(_) => st.report(
                            NoticeKind::Import,
                            format!("Import failed: {name} has no samples."),
                        ),
                        Err(e) => st.report(
                            NoticeKind::Import,
                            format!("Import failed: {name} is not a run log: {e}."),
                        ),
                    }
                } else if st.load_text(&text, NoticeKind::Import, &format!("The file {name}")) {
                    st.say(format!("Scenario loaded from {name}."));
                }
            }
        }
    });
}

fn copy_to_clipboard(st: AppState, text: String) {
    let Some(nav) = web_sys::window().map(|w| w.navigator()) else {
        return;
    };
    let has_clipboard = js_sys::Reflect::get(&nav, &"clipboard".into())
        .map(|v| v.is_object())
        .unwrap_or(false);
    if !has_clipboard {
        st.say("The clipboard is not available here: copy the link from the box.".into());
        return;
    }
    let promise = nav.clipboard().write_text(&text);
    leptos::task::spawn_local(async move {
        match wasm_bindgen_futures::JsFuture::from(promise).await {
            Ok(_) => st.say("Link copied to the clipboard.".into()),
            Err(_) => st.say("The clipboard refused: copy the link from the box.".into()),
        }
    });
}

/// The Undo or Redo button: off when there is no step to take.
#[component]
fn HistoryButton(step: Step) -> impl IntoView {
    let st = expect_context::<AppState>();
    let (id, label, title, keys) = match step {
        Step::Undo => (
            "undo",
            "Undo",
            "Undo the last change of the scenario (Ctrl+Z)",
            "Control+Z Meta+Z",
        ),
        Step::Redo => (
            "redo",
            "Redo",
            "Redo the change undone last (Ctrl+Shift+Z or Ctrl+Y)",
            "Control+Shift+Z Control+Y Meta+Shift+Z",
        ),
    };
    let possible = move || st.history.with(|h| h.can(step));
    let take = move |_| {
        st.step(step);
    };
    view! {
        <button
            type="button"
            class="ghost"
            data-testid=id
            title=title
            aria-keyshortcuts=keys
            disabled=move || !possible()
            on:click=take
        >
            {label}
        </button>
    }
}

/// The header and toolbar.
#[component]
pub fn Header() -> impl IntoView {
    let st = expect_context::<AppState>();
    let preset = Memo::new(move |_| st.scenario.with(state::preset_of));
    let kind = Memo::new(move |_| st.scenario.with(|s| s.controller));
    let name = Memo::new(move |_| st.scenario.with(|s| s.name.clone()));
    let link = move || {
        st.robustness.track();
        url::link_with(&url::current_base(), &st.fragment(&st.share_token.get()))
    };

    let on_preset = move |ev: leptos::ev::Event| {
        if let Some(p) = ContourPreset::from_name(&event_target_value(&ev)) {
            st.view.selected_point.set(None);
            st.view.frozen_view.set(None);
            st.view.contour_view.set(None);
            st.edit(|s| {
                *s = s.clone().with_contour(p);
                Ok(())
            });
        }
    };
    let on_kind = move |ev: leptos::ev::Event| {
        if let Some(k) = ControllerKind::from_id(&event_target_value(&ev)) {
            st.edit(|s| {
                let preset = state::preset_of(s);
                *s = s.clone().with_controller(k);
                if let Some(p) = preset {
                    s.name = format!("{} — {}", p.name(), k.id());
                }
                Ok(())
            });
        }
    };
    let copy_link = move |_| {
        let token = st.scenario.with_untracked(|s| s.to_token());
        let fragment = st.fragment(&token);
        url::write_fragment(&fragment);
        st.share_token.set(token);
        copy_to_clipboard(st, url::link_with(&url::current_base(), &fragment));
        if let Some(input) = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.get_element_by_id("share-url"))
            .and_then(|e| e.dyn_into::<web_sys::HtmlInputElement>().ok())
        {
            input.select();
        }
    };
    let export_json = move |_| {
        let (json, name) = st
            .scenario
            .with_untracked(|s| (s.to_json(), file_stem(&s.name)));
        if let Err(e) = io::download_text(&format!("{name}.json"), "application/json", &json) {
            st.report(NoticeKind::Import, format!("Export failed: {e}."));
        }
    };
    let export_csv = move |_| {
        let r = st.run.get_untracked();
        match r {
            Ok(run) => {
                let text = trace_csv(&run.trace);
                let name = file_stem(&run.scenario.name);
                if let Err(e) = io::download_text(&format!("{name}.csv"), "text/csv", &text) {
                    st.report(NoticeKind::Import, format!("Export failed: {e}."));
                }
            }
            Err(e) => st.report(NoticeKind::Import, format!("Nothing to export: {e}.")),
        }
    };
    let on_import = move |ev: leptos::ev::Event| {
        if let Some(f) = io::picked_file(&ev) {
            import_file(st, f);
        }
    };
    let reset = move |_| {
        let p = preset.get_untracked().unwrap_or(ContourPreset::Circle);
        if st.replace(presets::for_contour(p)).is_ok() {
            st.messages.notice.set(None);
            st.view.time_view.set(None);
            st.say(format!("Reset to the {} preset.", p.name()));
        }
    };
    let toggle_theme = move |_| {
        let next = match st.theme.current.get_untracked() {
            Theme::Light => Theme::Dark,
            Theme::Dark => Theme::Light,
        };
        st.set_theme(next);
    };
    let on_name = move |ev: leptos::ev::Event| {
        let v = event_target_value(&ev);
        st.edit(|s| {
            s.name = v.trim().to_string();
            Ok(())
        });
    };

    view! {
        <header class="topbar">
            <div class="brand">
                <svg class="logo" viewBox="0 0 32 32" aria-hidden="true">
                    <rect x="2" y="2" width="28" height="28" rx="7" class="logo-bg"></rect>
                    <path d="M8 22 C 12 8, 20 8, 24 22" class="logo-path"></path>
                    <circle cx="16" cy="11.6" r="2.6" class="logo-dot"></circle>
                </svg>
                <div class="brand-text">
                    <h1 class="brand-name">"xytune"</h1>
                    <span class="brand-sub">"XY-stage controller tuning"</span>
                </div>
            </div>
            <label class="scenario-name">
                <span class="visually-hidden">"Scenario name"</span>
                <input
                    type="text"
                    data-testid="scenario-name"
                    maxlength="200"
                    prop:value=move || name.get()
                    on:change=on_name
                />
            </label>
            <div class="topbar-actions">
                <HistoryButton step=Step::Undo />
                <HistoryButton step=Step::Redo />
                <button
                    type="button"
                    class="danger"
                    data-testid="reset"
                    title="Return to the preset of the current contour (reproduction conditions)"
                    on:click=reset
                >
                    "Reset"
                </button>
                <button
                    type="button"
                    class="ghost"
                    data-testid="theme-toggle"
                    aria-pressed=move || (st.theme.current.get() == Theme::Dark).to_string()
                    title="Toggle light and dark theme"
                    on:click=toggle_theme
                >
                    {move || if st.theme.current.get() == Theme::Dark { "☀ Light" } else { "☾ Dark" }}
                </button>
            </div>
        </header>
        <nav class="toolbar" aria-label="Scenario">
            <div class="tool-group">
                <label for="preset-select">"Contour"</label>
                <select id="preset-select" data-testid="preset-select" on:change=on_preset>
                    // Always there (hidden while a preset is shown), so that the select keeps
                    // its width and the page does not shift on the first edit of a contour.
                    <option
                        value="custom"
                        disabled=true
                        prop:hidden=move || preset.get().is_some()
                        prop:selected=move || preset.get().is_none()
                    >
                        "custom"
                    </option>
                    {ContourPreset::ALL
                        .iter()
                        .map(|&p| {
                            view! {
                                <option value=p.name() prop:selected=move || preset.get() == Some(p)>
                                    {p.name()}
                                </option>
                            }
                        })
                        .collect_view()}
                </select>
            </div>
            <div class="tool-group">
                <label for="controller-kind">"Controller"</label>
                <select id="controller-kind" data-testid="controller-kind" on:change=on_kind>
                    {ControllerKind::ALL
                        .iter()
                        .map(|&k| {
                            view! {
                                <option value=k.id() prop:selected=move || kind.get() == k>
                                    {k.label()}
                                </option>
                            }
                        })
                        .collect_view()}
                </select>
            </div>
            <div class="tool-group share">
                <button type="button" class="primary" data-testid="share-link" on:click=copy_link>
                    "Copy link"
                </button>
                <label class="visually-hidden" for="share-url">"Share link"</label>
                <input
                    id="share-url"
                    type="text"
                    readonly=true
                    data-testid="share-url"
                    prop:value=link
                    on:focus=|ev| {
                        if let Some(i) = ev
                            .target()
                            .and_then(|t| t.dyn_into::<web_sys::HtmlInputElement>().ok())
                        {
                            i.select();
                        }
                    }
                />
            </div>
            <div class="tool-group files">
                <button type="button" data-testid="export-json" on:click=export_json>
                    "Export JSON"
                </button>
                <label class="button file-button">
                    "Import JSON"
                    <input
                        type="file"
                        class="visually-hidden"
                        accept=".json,application/json"
                        data-testid="import-json"
                        on:change=on_import
                    />
                </label>
                <button type="button" data-testid="export-csv" on:click=export_csv>
                    "Export CSV"
                </button>
                <label class="button file-button">
                    "Import log CSV"
                    <input
                        type="file"
                        class="visually-hidden"
                        accept=".csv,text/csv"
                        data-testid="import-csv"
                        on:change=on_import
                    />
                </label>
                {move || {
                    st.overlays.imported
                        .get()
                        .map(|log| {
                            view! {
                                <button
                                    type="button"
                                    class="chip"
                                    data-testid="clear-log"
                                    title="Remove the imported log from the plots"
                                    on:click=move |_| st.overlays.imported.set(None)
                                >
                                    {format!("log: {} ✕", log.name)}
                                </button>
                            }
                        })
                }}
            </div>
        </nav>
    }
}

/// A file name from a scenario name.
pub fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    let s = s
        .split('-')
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join("-");
    if s.is_empty() {
        "xytune-scenario".into()
    } else {
        format!("xytune-{s}")
    }
}
